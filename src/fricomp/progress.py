"""Progress reporting for long runs, and chunked simulation so a bar can move.

Experiments receive a :class:`Progress` and report the work they do in samples:
``progress.total += n`` when they know what is coming, ``progress.update(k)`` as
it is done. The CLI's ``Progress`` draws a tqdm bar on stderr that appears only
when a run lasts more than ``delay`` seconds; ``Progress(enabled=False)`` (the
default everywhere outside the CLI, and ``--quiet``) only counts.

Examples
--------
>>> import fricomp as fc
>>> from fricomp.progress import Progress, run_chunked
>>> sim = fc.Simulation(fc.Plant(friction=fc.friction.Stribeck()), fc.PIController())
>>> with Progress(enabled=False) as bar:
...     res = run_chunked(sim, fc.reference.step(2.0, 0.001), progress=bar, chunk=500)
>>> bar.n, bar.total, res.t.size
(2000, 2000, 2000)
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, NoReturn

import numpy as np

from fricomp.result import Result
from fricomp.signals import SIGNALS

if TYPE_CHECKING:
    from tqdm import tqdm

__all__ = ["Progress", "run_chunked", "concatenate", "CHUNK"]

PLAIN_EVERY = 30.0
"""Seconds between the plain progress lines written when stderr is not a terminal."""

CHUNK = 50_000
"""Samples per call into the C core in :func:`run_chunked` (50 s at 1 kHz: well under a second of work)."""


class Progress:
    """A counter of done work, optionally drawn as a tqdm bar on stderr.

    Parameters
    ----------
    description : str, default ""
        Label in front of the bar.
    enabled : bool, default False
        Draw a bar at all (the CLI passes ``not --quiet``).
    delay : float, default 2.0
        Seconds before the bar first appears, so quick runs print nothing.
    unit : str, default "sample"
    """

    def __init__(self, description: str = "", enabled: bool = False, delay: float = 2.0, unit: str = "sample"):
        self.n = 0
        self._total = 0
        # tqdm[NoReturn]: a bar without an iterable, advanced by update()
        self._bar: _PlainLines | tqdm[NoReturn] | None = None
        if enabled and not _is_terminal(sys.stderr):
            # a log file gets a plain line now and then, not a flood of carriage-return redraws
            self._bar = _PlainLines(description, unit, delay)
        elif enabled:
            from tqdm import tqdm

            # k/M scaling suits sample counts; case counts stay integers ("25/90", not "25.0/90.0")
            self._bar = tqdm(
                total=0,
                desc=description or None,
                unit=unit,
                unit_scale=(unit == "sample"),
                delay=delay,
                file=sys.stderr,
                dynamic_ncols=True,
                leave=False,
            )

    @property
    def total(self) -> int:
        """Work expected so far; experiments add to it (``progress.total += n``)."""
        return self._total

    @total.setter
    def total(self, value: int) -> None:
        self._total = int(value)
        if self._bar is not None:
            self._bar.total = self._total  # no refresh(): it would draw the bar before `delay`

    def update(self, n: int = 1) -> None:
        """``n`` more units done."""
        self.n += int(n)
        if self._bar is not None:
            self._bar.update(int(n))

    def set_description(self, text: str) -> None:
        if self._bar is not None:
            # no refresh: a refresh would draw the bar before its start-up delay has passed
            self._bar.set_description_str(text, refresh=False)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _is_terminal(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # replaced or closed streams
        return False


class _PlainLines:
    """What :class:`Progress` draws when stderr is not a terminal: ``description: n/total unit`` every ``every`` s."""

    def __init__(self, description: str, unit: str, delay: float, every: float | None = None):
        import time

        every = PLAIN_EVERY if every is None else every
        self._clock = time.monotonic
        self.desc = description or "progress"
        self.unit = unit
        self.total = 0
        self.n = 0
        self.every = every
        self._next = self._clock() + max(delay, every)

    def update(self, n: int) -> None:
        self.n += n
        now = self._clock()
        if now >= self._next:
            self._next = now + self.every
            print(f"{self.desc}: {self.n}/{self.total} {self.unit}s", file=sys.stderr, flush=True)

    def set_description_str(self, text: str, refresh: bool = False) -> None:
        self.desc = text

    def close(self) -> None:
        pass


def concatenate(parts: list[Result]) -> Result:
    """One Result from consecutive runs of the same simulation (t restarts from the first part's t[0])."""
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    last = parts[-1]
    drive = np.concatenate([p.reference for p in parts])
    # recomputed rather than concatenated: k·Ts exactly, as one uninterrupted run would give
    t = first.t[0] + first.period * np.arange(drive.size)

    def joined(name):
        return None if getattr(first, name) is None else np.concatenate([getattr(p, name) for p in parts])

    return Result(
        t=t,
        reference=drive,
        load=joined("load"),
        faults=joined("faults"),
        phase=joined("phase"),
        controller=first.controller,
        open_loop=first.open_loop,
        unknown=first.unknown,
        # the plant's fault bits are sticky: the last part holds those of the whole run
        plant_faults=last.plant_faults,
        divergence_signal=last.divergence_signal,
        divergence_time=last.divergence_time,
        **{name: joined(name) for name in SIGNALS},
    )


def run_chunked(
    simulation, reference, load=None, progress: Progress | None = None, chunk: int | None = None, **run_kw
) -> Result:
    """``simulation.run`` in chunks of ``chunk`` samples, advancing ``progress``.

    The result is the same as one call (``Simulation.run`` continues its state);
    ``progress.total`` grows by the number of samples.

    Parameters
    ----------
    simulation : fricomp.Simulation
    reference : array_like
        w_d(k) [rad/s].
    load : array_like or float, optional
        T_d(k) [N·m].
    progress : Progress, optional
    chunk : int, default CHUNK
    **run_kw
        Passed to ``Simulation.run`` (e.g. ``true_jacobian=True``).
    """
    reference = np.asarray(reference, dtype=float)
    n = reference.size
    chunk = CHUNK if chunk is None else max(1, int(chunk))
    if load is not None:
        load = np.broadcast_to(np.asarray(load, dtype=float), (n,))
    if progress is not None:
        progress.total += n
    parts = []
    for lo in range(0, max(n, 1), chunk):
        hi = min(n, lo + chunk)
        parts.append(simulation.run(reference[lo:hi], None if load is None else load[lo:hi], **run_kw))
        if progress is not None:
            progress.update(hi - lo)
    return concatenate(parts)
