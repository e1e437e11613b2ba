"""Registry of the experiments ``fricomp run NAME`` knows.

An experiment is a :class:`~fricomp.experiments.common.Experiment`: a ``name``,
a one-line ``description``, the ``output`` directory relative to the output
root (``"paper/fig5"``), and ``run(out_dir, progress) -> dict``.

Writing one
-----------
1. Create ``fricomp/experiments/<module>.py`` ending in::

       EXPERIMENT = Experiment(name="paper-fig6", description="...", output="paper/fig6", run=run)

   where ``run(out_dir: pathlib.Path, progress: fricomp.progress.Progress) -> dict``
   writes its files into ``out_dir`` (it exists and is empty; the CLI moves it into
   place only when ``run`` returns, so never write anywhere else) and returns its
   metrics (JSON-able; the CLI does not write them, ``run`` writes its own
   ``metrics.json``). Report work in samples: ``progress.total += n`` for what is
   coming and ``progress.update(k)`` as it is done; ``common.simulate`` does both.
   Raise ``fricomp.config.ConfigError`` for a user error.
2. Add one line below: ``_register("<module>")``.

``paper`` is composite: it runs every registered ``paper-fig*`` experiment whose
output is ``paper/<sub>`` into ``<out_dir>/<sub>`` and writes a ``metrics.json``
holding each one's metrics.

Examples
--------
>>> from fricomp.experiments import EXPERIMENTS
>>> EXPERIMENTS["paper-fig5"].output
'paper/fig5'
>>> "paper" in EXPERIMENTS
True
"""

from __future__ import annotations

import importlib
from pathlib import Path, PurePosixPath

from fricomp.experiments.common import Experiment, write_json
from fricomp.progress import Progress

__all__ = ["EXPERIMENTS", "Experiment", "register", "paper_parts"]

EXPERIMENTS: dict[str, Experiment] = {}


def register(experiment: Experiment) -> Experiment:
    """Add an experiment to the registry (a name may be registered once)."""
    if experiment.name in EXPERIMENTS:
        raise ValueError(f"experiment {experiment.name!r} is registered twice")
    EXPERIMENTS[experiment.name] = experiment
    return experiment


def _register(module: str) -> None:
    register(importlib.import_module(f"{__name__}.{module}").EXPERIMENT)


def paper_parts() -> list[tuple[str, Experiment]]:
    """The registered parts of ``paper``: (sub-directory, experiment), in figure order."""
    parts = []
    for exp in EXPERIMENTS.values():
        path = PurePosixPath(exp.output)
        if exp.name.startswith("paper-fig") and path.parent == PurePosixPath("paper"):
            parts.append((path.name, exp))
    return sorted(parts, key=lambda p: (len(p[0]), p[0]))  # fig5 < fig6 < fig8 < fig10


def _run_paper(out_dir: Path, progress: Progress) -> dict:
    results = {}
    for sub, exp in paper_parts():
        target = out_dir / sub
        target.mkdir()
        progress.set_description(exp.name)
        results[sub] = exp.run(target, progress)
    write_json(out_dir / "metrics.json", results)
    return results


_register("paper_fig5")
_register("paper_fig6")
_register("paper_fig8")

register(
    Experiment(
        name="paper",
        description="All of the paper's figures (every registered paper-fig*) into paper/",
        output="paper",
        run=_run_paper,
    )
)
