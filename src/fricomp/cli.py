"""The ``fricomp`` command line.

Usage::

    fricomp list                              # experiments and shipped configs
    fricomp run paper-fig5 [--out DIR]        # one registered experiment -> DIR/paper/fig5/
    fricomp run paper                         # every paper figure        -> DIR/paper/
    fricomp simulate paper.toml               # a scenario file (or a shipped name) -> DIR/simulate/paper/
    fricomp --help | fricomp SUBCOMMAND --help

``--out DIR`` (default ``out``) and ``--quiet`` go before or after the subcommand.
A user error (bad config, unknown experiment, missing file, bad argument) prints
one line ``fricomp: error: ...`` on stderr and exits with status 2 (3 when the
simulation diverged: a non-finite signal is never written). Every run is
written into a temporary directory beside its target and renamed into place
only once complete, so a failed run leaves neither partial output nor a damaged
previous result.

Examples
--------
>>> from fricomp.cli import main
>>> main(["list"])  # doctest: +ELLIPSIS
experiments (fricomp run NAME):
  paper ...
0
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
import textwrap
import tomllib
from pathlib import Path

from fricomp._io import output_directory
from fricomp.errors import UsageError

__all__ = ["main", "output_directory", "EXIT_USAGE", "EXIT_DIVERGED"]

EXIT_USAGE = 2
EXIT_DIVERGED = 3  # the run was valid but the simulation diverged: nothing is written


class DivergedError(Exception):
    """The simulated signals stopped being finite numbers (exit status 3, nothing written)."""


class _StoreOnce(argparse._StoreAction):
    """argparse's ``store``, but an option given twice on one command level is refused: the last
    one silently won (``--period 0.001 ... --period 0.002``). ``--out`` and ``--quiet`` before and
    after the subcommand are two levels, and the one after still overrides the one before."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = f"_fricomp_given_{self.dest}"
        if given in vars(namespace):
            said = ""
            if self.type in (None, int, float):  # as typed (--memory-budget holds bytes, not the GiB given)
                said = f" ({vars(namespace)[given]!r}, then {values!r})"
            parser.error(f"argument {option_string}: given more than once{said}")
        setattr(namespace, given, values)
        super().__call__(parser, namespace, values, option_string)


class _Parser(argparse.ArgumentParser):
    """argparse, but errors are raised (and reported in one line by ``main``) instead of printed with usage;
    a single-valued option given twice is refused (:class:`_StoreOnce`)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.register("action", None, _StoreOnce)  # the default action of add_argument
        self.register("action", "store", _StoreOnce)

    def error(self, message):
        raise UsageError(f"{message} (see '{self.prog} --help')")


def _build_parser() -> argparse.ArgumentParser:
    common = _Parser(add_help=False)
    # SUPPRESS: given after the subcommand it overrides the value before it, absent it leaves it alone
    common.add_argument("--out", metavar="DIR", default=argparse.SUPPRESS, help="output root directory (default: out)")
    common.add_argument(
        "--quiet", "-q", action="store_true", default=argparse.SUPPRESS, help="no progress bar and no summary on stdout"
    )

    parser = _Parser(
        prog="fricomp",
        description="Friction compensation of DC motor drives: run the paper's "
        "experiments or simulate a TOML scenario.",
        epilog="Outputs go to DIR/paper/..., "
        "DIR/simulate/<config>/. Exit status 2 on a user error, 3 when a simulation diverged.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    parser.add_argument("--out", metavar="DIR", default="out", help="output root directory (default: out)")
    parser.add_argument(
        "--quiet", "-q", action="store_true", default=False, help="no progress bar and no summary on stdout"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser(
        "run",
        parents=[common],
        help="run a registered experiment (see 'fricomp list')",
        description="Run a registered experiment into DIR/<its output>, e.g. "
        "'paper-fig5' into DIR/paper/fig5/, 'paper' (every figure) into DIR/paper/.",
    )
    p.add_argument("name", metavar="NAME", help="experiment name, e.g. paper-fig5 or paper")
    p.set_defaults(handler=_cmd_run)

    p = sub.add_parser(
        "simulate",
        parents=[common],
        help="simulate a TOML scenario",
        description="Simulate a TOML scenario (a path, or the name of a shipped config such "
        "as 'paper') into DIR/simulate/<config name>/: <controller>.csv, metrics.json, "
        "response.png and a copy of the config. The schema is in fricomp.config's docstring.",
    )
    p.add_argument("config", metavar="CONFIG", help="scenario file (.toml) or shipped config name")
    p.add_argument(
        "--memory-budget",
        metavar="GIB",
        type=_gibibytes,
        default=None,
        help=f"memory the run may hold, checked before it starts (default: {_default_budget_gib():g} GiB)",
    )
    p.set_defaults(handler=_cmd_simulate)

    p = sub.add_parser(
        "list",
        parents=[common],
        help="list experiments and shipped configs",
        description="List the registered experiments and the shipped example configs.",
    )
    p.set_defaults(handler=_cmd_list)

    p = sub.add_parser(
        "fmu",
        parents=[common],
        help="build an FMI 2.0 co-simulation FMU of the controller or plant",
        description="Build an FMI 2.0 co-simulation FMU (modelDescription.xml, the binary for this "
        "platform compiled from the C core, its sources) for Simulink, OpenModelica, FMPy... "
        "--out FILE.fmu names the file; a directory gets fricomp_<model>.fmu. See docs/fmi.md.",
    )
    p.add_argument("model", metavar="MODEL", choices=("controller", "plant"), help="controller or plant")
    p.add_argument(
        "--preset",
        metavar="NAME",
        default=None,
        help="controller: pi (default), paper_neurofuzzy, neurofuzzy, coulomb_ff, lugre_observer, "
        "friedland_park; plant: the paper plant with friction none, coulomb, stribeck (default), lugre, "
        "dahl or asymmetric",
    )
    p.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        dest="sets",
        help="start value of an FMU parameter (repeatable), e.g. --set pi.kp=3 or --set plant.inertia=0.02",
    )
    p.add_argument(
        "--period",
        type=float,
        default=None,
        metavar="S",
        help="controller: control period = the fixed step (default 0.001); plant: integration period",
    )
    p.add_argument(
        "--params",
        metavar="FILE",
        default=None,
        help="controller: trained neuro-fuzzy parameters (JSON of save_params) to bake in",
    )
    p.add_argument(
        "--pretrain",
        action="store_true",
        help="controller: pre-train the NNI on the paper plant (fricomp.protocol) and bake in the "
        "parameters and the Jacobian floor it sets",
    )
    p.set_defaults(handler=_cmd_fmu)

    from fricomp import bench, montecarlo  # the sweeps: fricomp bench, fricomp montecarlo

    for sweep in (bench, montecarlo):
        sweep.add_cli(sub, parents=[common])
    return parser


def _default_budget_gib() -> float:
    from fricomp.config import DEFAULT_MEMORY_BUDGET

    return DEFAULT_MEMORY_BUDGET / 2**30


def _gibibytes(text: str) -> int:
    """``--memory-budget`` in GiB (a float), as bytes."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of GiB, got {text!r}") from None
    if not (value > 0 and value < 2**20):  # also refuses nan and inf
        raise argparse.ArgumentTypeError(f"must be > 0 and < 1048576 GiB, got {text!r}")
    return int(value * 2**30)


def _version() -> str:
    from fricomp import __version__

    return __version__


# --------------------------------------------------------------------------- commands


def _progress(args, description: str):
    from fricomp.progress import Progress

    return Progress(description, enabled=not args.quiet)


def _say(args, text: str) -> None:
    if not args.quiet:
        print(text)


def _cmd_list(args) -> int:
    from fricomp import config
    from fricomp.experiments import EXPERIMENTS

    print("experiments (fricomp run NAME):")
    width = max(len(n) for n in EXPERIMENTS)
    for name, exp in sorted(EXPERIMENTS.items()):
        print(f"  {name:<{width}}  {exp.description}")
    print("shipped configs (fricomp simulate NAME):")
    shipped = config.shipped_configs()
    width = max((len(n) for n in shipped), default=0)
    for name, path in shipped.items():
        try:
            description = tomllib.loads(path.read_text(encoding="utf-8")).get("description", "")
        except (OSError, tomllib.TOMLDecodeError) as exc:
            description = f"(unreadable: {exc})"
        print(f"  {name:<{width}}  {description}")
    return 0


def _cmd_run(args) -> int:
    from fricomp.experiments import EXPERIMENTS

    exp = EXPERIMENTS.get(args.name)
    if exp is None:
        raise UsageError(f"run: unknown experiment {args.name!r} (known: {', '.join(sorted(EXPERIMENTS))})")
    target = Path(args.out) / exp.output
    with output_directory(target) as tmp, _progress(args, exp.name) as bar:
        exp.run(tmp, bar)
    _say(args, f"wrote {target}")
    return 0


def _plot_scenario(scenario, res, title: str, path: Path) -> None:
    from fricomp import plots

    fig, (ax_w, ax_t) = plots.plt.subplots(2, 1, figsize=(8, 5.5), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    if scenario.sensor.kind != "ideal" or scenario.sensor.noise_std > 0:  # behind the true velocity
        ax_w.plot(res.t, res.measured, color="0.6", lw=0.5, alpha=0.6, label="measured")
    ax_w.plot(res.t, res.reference, "k--", lw=1, label="reference")
    ax_w.plot(res.t, res.velocity, color="C0", lw=1.2, label=f"velocity ({res.controller})")
    ax_w.set_ylabel("velocity [rad/s]")
    ax_w.set_title(textwrap.fill(title, 90), fontsize=9)
    ax_t.plot(res.t, res.torque, lw=1, label="command T")
    if res.controller != "pi":
        ax_t.plot(res.t, res.t2, lw=1, label="compensation T2")
    if scenario.plant.friction.name != "none":
        ax_t.plot(res.t, res.friction, lw=1, label="friction T_f")
    if scenario.load is not None:
        ax_t.plot(res.t, res.load, lw=1, label="load T_d")
    ax_t.set_ylabel("torque [N·m]")
    ax_t.set_xlabel("time [s]")
    for ax in (ax_w, ax_t):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    plots.save(fig, path)


def _cmd_simulate(args) -> int:
    from fricomp import config
    from fricomp.experiments import common

    # every check happens here, before anything is created
    scenario = config.load(args.config, memory_budget=args.memory_budget)
    source = scenario.source
    assert source is not None  # config.load records the file it read
    target = Path(args.out) / "simulate" / source.stem
    # the reference file must survive the replacement of the target (the scenario is copied into it)
    with output_directory(target, inputs=(scenario.reference_file,)) as tmp, _progress(args, source.stem) as bar:
        res = scenario.run(progress=bar)
        if res.diverged:  # the core's plant fault: a non-finite or runaway state
            raise DivergedError(
                f"{source.name}: the simulation diverged: the plant's {res.divergence_signal} "
                f"ran away at t = {res.divergence_time:.6g} s; nothing written"
            )
        bad = res.first_nonfinite()
        if bad is not None:  # exit 0 means every number written is finite
            signal, k = bad
            raise DivergedError(
                f"{source.name}: the simulation diverged: {signal} is not finite from "
                f"t = {res.t[k]:.6g} s (sample {k}); nothing written"
            )
        name = scenario.controller.name
        if scenario.output.csv:
            common.write_csv(res, tmp / f"{name}.csv", columns=scenario.output.columns)
        metrics = scenario.metrics(res)
        overflow = [k for k, v in metrics.items() if isinstance(v, float) and math.isinf(v)]
        if overflow:
            raise DivergedError(
                f"{source.name}: the run left the range of floating point: metric "
                f"{overflow[0]} is infinite (max error {metrics.get('max_error', math.nan):.3g} "
                f"rad/s); nothing written"
            )
        common.write_json(
            tmp / "metrics.json",
            {
                "config": source.name,
                "controller": name,
                "metrics_kind": scenario.metrics_kind,
                "period": scenario.period,
                "duration": scenario.duration,
                "samples": scenario.samples,
                "metrics": metrics,
            },
        )
        if scenario.output.plot:
            _plot_scenario(scenario, res, f"{source.stem}: {scenario.description or name}", tmp / "response.png")
        shutil.copyfile(source, tmp / source.name)
    _say(args, f"wrote {target}")
    return 0


def _cmd_fmu(args) -> int:
    from fricomp import fmu

    out = Path(args.out)
    if out.suffix != ".fmu":
        out = out / f"fricomp_{args.model}.fmu"
    if args.params is not None and Path(args.params).resolve() == out.resolve():
        raise UsageError(f"fmu: --out {out} is the --params file; writing the FMU would destroy it")
    try:
        if args.model == "controller":
            preset = "pi" if args.preset is None else args.preset  # --preset '' is refused, not the default
            controller, params = fmu.controller_preset(preset), args.params
            if args.pretrain:
                from fricomp import presets, protocol
                from fricomp.controllers import NeuroFuzzyController

                if not isinstance(controller, NeuroFuzzyController):
                    raise UsageError(f"fmu: --pretrain needs a neuro-fuzzy preset, not {preset!r}")
                if params is not None:
                    raise UsageError("fmu: give --params or --pretrain, not both")
                sim, _ = protocol.pretrained_simulation(
                    controller, presets.paper_plant(), presets.paper_sensor(), args.period or presets.PERIOD
                )
                controller, params = sim.controller, sim.get_params()
            fmu.build_controller(out, controller, period=args.period, params=params, sets=args.sets)
        else:
            for name in ("params", "pretrain"):
                if getattr(args, name):
                    raise UsageError(f"fmu: --{name} is for the controller FMU")
            fmu.build_plant(out, args.preset, integration_period=args.period, sets=args.sets)
    except fmu.FmuError as exc:
        raise UsageError(str(exc)) from None
    _say(args, f"wrote {out}")
    return 0


# --------------------------------------------------------------------------- entry point


def _error(message: str) -> int:
    print("fricomp: error: " + " ".join(str(message).split()), file=sys.stderr)
    return EXIT_USAGE


def main(argv=None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 user error, 3 the simulation diverged).

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.
    """
    # figures go to files: the command line needs no display, whatever the environment says
    os.environ["MPLBACKEND"] = "Agg"
    from fricomp._c import CoreError
    from fricomp.config import ConfigError

    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        if args.out == "":  # Path("") is the current directory: never what was meant
            raise UsageError(f"--out: must name a directory, got {args.out!r}")
        return args.handler(args)
    except UsageError as exc:
        return _error(str(exc))
    except DivergedError as exc:
        _error(str(exc))
        return EXIT_DIVERGED
    except ConfigError as exc:
        source = getattr(args, "config", None)
        return _error(f"{source}: {exc}" if source and exc.key != "config" else str(exc))
    except CoreError as exc:  # normally caught as a ConfigError while loading; this is the backstop
        from fricomp.config import core_error_message

        return _error(core_error_message(exc))
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        return _error(f"{where}{exc.strerror or exc}")
    except KeyboardInterrupt:
        print("fricomp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
