"""Property: whatever a mutated shipped scenario holds, `fricomp simulate` ends cleanly.

Hypothesis mutates the shipped configs (values swapped for hostile ones, keys
deleted or added, reference files that are FIFOs, devices, directories, not
UTF-8 or too long) and runs each through the CLI, in this process. Every mutant
must end as either

* exit 0 with every number in the CSV and metrics.json finite, or
* exit 2 (bad input) or 3 (the simulation diverged) with exactly one line
  ``fricomp: error: ...`` on stderr, no traceback, and nothing written;

and no numpy RuntimeWarning may be raised on the way. The memory budget is set
low (``--memory-budget``) so every accepted run is short; the budget check
itself is what refuses the long ones.

``FRICOMP_MUTANTS=2000`` runs 2000 mutants instead of the CI's few dozen, and
``FRICOMP_MUTANTS_REPORT=path.json`` writes the outcome counts there.
"""

from __future__ import annotations

import collections
import contextlib
import io
import json
import math
import os
import shutil
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
tomli_w = pytest.importorskip("tomli_w")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st

from fricomp import cli, config  # noqa: E402

EXAMPLES = int(os.environ.get("FRICOMP_MUTANTS", "40"))
BUDGET_GIB = "0.01"  # about 46 000 samples: every accepted run is short
SHIPPED = {name: tomllib.loads(path.read_text(encoding="utf-8")) for name, path in config.shipped_configs().items()}
OUTCOMES: collections.Counter = collections.Counter()

# every key name the schema knows, so added keys are often meaningful, not only unknown
KNOWN_KEYS = sorted(
    {
        "inertia",
        "damping",
        "torque_limit",
        "initial_velocity",
        "model",
        "coulomb",
        "breakaway",
        "stribeck_velocity",
        "stiffness",
        "exponent",
        "viscous",
        "velocity_scale",
        "velocity",
        "torque",
        "kind",
        "counts_per_rev",
        "noise_std",
        "seed",
        "dither",
        "dither_seed",
        "learn_nfn",
        "learn_nni",
        "jacobian_min",
        "jacobian_max",
        "sign_deadband",
        "sign_at_rest_from_error",
        "error_from_plant",
        "duration",
        "excitation",
        "amplitude",
        "jacobian_floor_fraction",
        "frequency",
        "start",
        "stop",
        "step_time",
        "values",
        "file",
        "column",
        "period",
        "rate_hz",
        "substeps",
        "csv",
        "plot",
        "metrics",
        "columns",
        "kp",
        "ki",
        "output_limit",
        "anti_windup",
        "terms",
        "hidden",
        "rate",
        "use_bias",
        "offset",
        "slope",
        "positive",
        "negative",
        "torque_lag",
        "delay",
        "no_such_key",
    }
)
WORDS = [
    "pi",
    "neurofuzzy",
    "oracle",
    "none",
    "coulomb",
    "stribeck",
    "asymmetric",
    "lugre",
    "dahl",
    "tanh",
    "table",
    "step",
    "sine",
    "sine_step",
    "square",
    "triangle",
    "ramp",
    "array",
    "ideal",
    "encoder",
    "levels",
    "chirp",
    "auto",
    "tracking",
    "",
    "ref.csv",
    "t",
    "velocity",
]
HOSTILE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(
        [
            0,
            -1,
            1,
            2,
            3,
            1000,
            2**31,
            2**63 - 1,
            -(2**63),
            0.0,
            -0.0,
            1e308,
            -1e308,
            5e-324,
            1e-9,
            1e300,
            0.3,
            0.5,
            1.0,
            1e6,
            -1e6,
            1e-3,
            0.05,
            30.0,
        ]
    ),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.booleans(),
    st.sampled_from(WORDS),
    st.text(max_size=6),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.lists(st.integers(min_value=-3, max_value=8), max_size=4),
    st.builds(dict),  # a fresh empty table each time (st.just({}) would share one)
)
SPECIAL_FILES = [
    "fifo",
    "/dev/zero",
    "/dev/null",
    "dir",
    "notutf8.csv",
    "nul.csv",
    "long.csv",
    "text.csv",
    "empty.csv",
    "missing.csv",
    "twocols.csv",
    "good.csv",
]


def _paths(d: dict, prefix=()):
    """(path, is_table) for every key of a nested dict."""
    for k, v in d.items():
        yield prefix + (k,), isinstance(v, dict)
        if isinstance(v, dict):
            yield from _paths(v, prefix + (k,))


def _get(d: dict, path):
    for k in path:
        d = d[k]
    return d


@st.composite
def mutants(draw):
    name = draw(st.sampled_from(sorted(SHIPPED)))
    data = json.loads(json.dumps(SHIPPED[name]))  # a deep copy
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        paths = list(_paths(data))
        op = draw(st.sampled_from(["set", "set", "set", "delete", "add", "add", "file"]))
        if op == "file":
            data["reference"] = {"kind": "array", "file": draw(st.sampled_from(SPECIAL_FILES))}
            if draw(st.booleans()) and isinstance(data.get("simulation"), dict):
                data["simulation"].pop("duration", None)
            continue
        if not paths:
            continue
        path, _ = draw(st.sampled_from(paths))
        parent = _get(data, path[:-1])
        if op == "set":
            parent[path[-1]] = draw(HOSTILE)
        elif op == "delete":
            del parent[path[-1]]
        else:
            tables = [()] + [p for p, is_table in paths if is_table]
            where = _get(data, draw(st.sampled_from(tables)))
            where[draw(st.sampled_from(KNOWN_KEYS))] = draw(HOSTILE)
    return name, data


def _make_files(d: Path) -> None:
    os.mkfifo(d / "fifo")
    (d / "dir").mkdir()
    (d / "notutf8.csv").write_bytes(b"0.0\n\xff\xfe\n")
    (d / "nul.csv").write_bytes(b"0.0\n\x00\n")
    (d / "long.csv").write_bytes(b"0.5\n" * 60_000)  # more samples than the budget holds
    (d / "text.csv").write_text("w\n0.0\nfast\n")
    (d / "empty.csv").write_text("")
    (d / "twocols.csv").write_text("1,2\n3,4\n")
    (d / "good.csv").write_text("w\n" + "\n".join(str(0.5 * math.sin(k / 100)) for k in range(3000)) + "\n")


def _finite_csv(path: Path) -> bool:
    rows = path.read_text().splitlines()[1:]
    values = np.array([float(x) for r in rows for x in r.split(",")]) if rows else np.zeros(0)
    return bool(np.all(np.isfinite(values)))


def _finite_json(value) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(_finite_json(v) for v in value.values())
    if isinstance(value, list):
        return all(_finite_json(v) for v in value)
    return True


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("mutants")
    _make_files(d)
    yield d
    report = os.environ.get("FRICOMP_MUTANTS_REPORT")
    if report:
        Path(report).write_text(json.dumps(dict(OUTCOMES), indent=1, sort_keys=True) + "\n")


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(mutant=mutants())
def test_a_mutated_scenario_ends_as_one_clean_line_or_a_finite_run(workdir, mutant):
    name, data = mutant
    try:
        text = tomli_w.dumps(data)
    except (TypeError, ValueError):  # not expressible in TOML (e.g. an empty array of tables)
        hypothesis.assume(False)
    path = workdir / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    out = workdir / "out"
    shutil.rmtree(out, ignore_errors=True)
    err = io.StringIO()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no numpy warning may precede the result
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            status = cli.main(["simulate", str(path), "--out", str(out), "-q", "--memory-budget", BUDGET_GIB])
    stderr = err.getvalue()
    target = out / "simulate" / name
    if status == 0:
        OUTCOMES["finite run"] += 1
        assert stderr == ""
        for csv_file in target.glob("*.csv"):
            assert _finite_csv(csv_file), f"non-finite number in {csv_file.name}:\n{text}"
        metrics = json.loads((target / "metrics.json").read_text(), parse_constant=lambda c: float(c))
        assert _finite_json(metrics), f"non-finite metric:\n{text}"
    else:
        OUTCOMES[f"exit {status}"] += 1
        assert status in (cli.EXIT_USAGE, cli.EXIT_DIVERGED), stderr
        assert stderr.startswith("fricomp: error: ") and stderr.count("\n") == 1, stderr
        assert "Traceback" not in stderr
        assert not target.exists()
        leftovers = list((out / "simulate").glob(".*")) if (out / "simulate").exists() else []
        assert leftovers == []
