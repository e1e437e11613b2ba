"""Sweeps of independent cases that scale out: all local cores, or a Dask cluster, resumable.

A sweep is a list of *specs* (JSON-ready dicts, each with a unique ``"id"``) and a
*case function* ``fn(spec) -> dict`` defined at module level (so it pickles). A
case must be a pure function of its spec, seeds included, so the numbers do not
depend on which process, machine or backend computed them, nor in which order.

Backends:

* ``workers=1``: in this process, one case after another;
* ``workers=N > 1`` (default: every local core): ``concurrent.futures.ProcessPoolExecutor``;
* ``scheduler="tcp://host:8786"``: the cases are submitted to that Dask
  distributed scheduler (its workers need fricomp installed); a
  ``dask.distributed.Client`` or ``LocalCluster`` object may be given instead.

Every finished case is appended to the results file at once as one JSON line
``{"id": ..., "spec": ..., "result": ...}`` and flushed. A sweep that is killed
therefore leaves every finished case on disk; run it again with the same file
and it computes only the cases whose id is not there. A torn last line (the
kill hit mid-write) is dropped on resume, duplicate ids (two sweeps run into the
same file) are read once, lines of other sweeps are kept but ignored. Floats go
through ``json`` as ``repr``, which round-trips exactly.

Examples
--------
>>> import tempfile, os
>>> from fricomp.sweep import run_sweep, _square
>>> path = os.path.join(tempfile.mkdtemp(), "cases.jsonl")
>>> specs = [{"id": f"x{i}", "x": i} for i in range(4)]
>>> out = run_sweep(specs, _square, path, workers=1, progress=False)
>>> [r["y"] for r in out.results]
[0, 1, 4, 9]
>>> run_sweep(specs, _square, path, workers=1, progress=False).computed   # all on disk already
0
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from fricomp._io import output_directory
from fricomp.errors import UsageError

__all__ = [
    "run_sweep",
    "SweepOutcome",
    "read_results",
    "spec_id",
    "default_workers",
    "code_fingerprint",
    "StateFileError",
    "copy_records",
    "add_common_sweep_arguments",
    "check_sweep_arguments",
    "sweep_state_file",
    "run_cli_sweep",
]

DASK_CONNECT_TIMEOUT = "10s"  # how long to try reaching a scheduler given by address
WORKERS_PER_CORE = 4  # --workers above this many per core only forks processes that wait for a core


def default_workers() -> int:
    """The cores this process may use (``os.sched_getaffinity`` where available)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def spec_id(spec: dict) -> str:
    """A stable id for a spec without one: the first 16 hex digits of the SHA-256 of its canonical JSON."""
    body = {k: v for k, v in spec.items() if k != "id"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()[:16]


def code_fingerprint() -> str:
    """16 hex digits naming the code that computes cases: the compiled core and fricomp's Python sources.

    A resumable results file named with it is never resumed by different code
    (a case is a pure function of its spec *and* of the code).
    """
    import glob

    import fricomp
    import fricomp._core

    root = os.path.dirname(os.path.abspath(fricomp.__file__))
    h = hashlib.sha256()
    for path in [fricomp._core.__file__] + sorted(glob.glob(os.path.join(root, "**", "*.py"), recursive=True)):
        h.update(os.path.relpath(path, root).encode() + b"\0")
        with open(path, "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()[:16]


class StateFileError(ValueError):
    """A results file holds a line that no sweep wrote (``str(err)`` names the file and the line)."""

    def __init__(self, path, lineno: int):
        self.path = str(path)
        self.lineno = lineno
        super().__init__(
            f"{path}: line {lineno} is not a sweep record; not resuming from a file this code did not write"
        )


def _square(spec: dict) -> dict:  # for the docstring example and tests
    return {"y": spec["x"] ** 2}


@dataclass
class SweepOutcome:
    """What :func:`run_sweep` returns.

    Attributes
    ----------
    results : list of dict
        The case results, in the order of the specs.
    computed : int
        Cases computed by this call.
    reused : int
        Cases found in the results file and not recomputed.
    """

    results: list
    computed: int
    reused: int


def read_results(path) -> dict:
    """The finished cases in a results file, ``{id: {"spec", "result"}}``, and repair a torn tail.

    A last line without its newline, or one that is not valid JSON, is what a
    kill mid-write leaves; it is cut off the file so appends start on a clean
    line. The first record of an id wins.
    """
    done: dict = {}
    if not os.path.exists(path):
        return done
    with open(path, "rb") as fh:
        data = fh.read()
    good_end = 0
    pos = 0
    while pos < len(data):
        nl = data.find(b"\n", pos)
        if nl < 0:
            break  # torn: no newline
        line = data[pos:nl]
        try:
            rec = json.loads(line)
            ok = isinstance(rec, dict) and "id" in rec and "result" in rec
        except ValueError:
            ok = False
        if not ok:
            if data.find(b"\n", nl + 1) < 0 and not data[nl + 1 :].strip():
                break  # a damaged last line: drop it like a torn one
            raise StateFileError(path, data.count(b"\n", 0, pos) + 1)
        done.setdefault(rec["id"], rec)
        good_end = nl + 1
        pos = nl + 1
    if good_end < len(data):
        with open(path, "r+b") as fh:
            fh.truncate(good_end)
    return done


class _Writer:
    """Appends records; the file is opened at the first one, so a sweep that computes nothing creates nothing."""

    def __init__(self, path):
        self.path = path
        self.fh = None

    def write(self, spec: dict, result: dict) -> None:
        if self.fh is None:
            self.fh = open(self.path, "a", encoding="utf-8")
        self.fh.write(json.dumps({"id": spec["id"], "spec": spec, "result": result}) + "\n")
        self.fh.flush()
        os.fsync(self.fh.fileno())

    def close(self) -> None:
        if self.fh is not None:
            self.fh.close()


def _die_with_parent() -> None:
    """Pool-worker initializer: end this worker when the process that started it dies.

    A pool's own shutdown stops its workers, but a SIGKILL of the main process runs
    no Python code; Linux's PR_SET_PDEATHSIG makes the kernel send SIGKILL to the
    worker then. Elsewhere a daemon thread polls the parent pid.
    """
    import signal

    parent = os.getppid()
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0:
            if os.getppid() != parent:  # the parent died before prctl took effect
                os._exit(1)
            return
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass
    import threading
    import time

    def watch() -> None:  # pragma: no cover - not Linux
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()  # pragma: no cover - not Linux


def _iter_local(fn, todo, workers):
    if workers <= 1:
        for spec in todo:
            yield spec, fn(spec)
        return
    # never more processes than cases: a fork start method starts every worker at once
    with cf.ProcessPoolExecutor(max_workers=min(workers, len(todo)), initializer=_die_with_parent) as pool:
        futures = {pool.submit(fn, spec): spec for spec in todo}
        try:
            for fut in cf.as_completed(futures):
                yield futures[fut], fut.result()
        except BaseException:
            for f in futures:
                f.cancel()
            raise


def _run_chunk(fn, specs):
    return [fn(spec) for spec in specs]


def _iter_dask(fn, todo, scheduler):
    from dask.distributed import Client, as_completed

    own = isinstance(scheduler, str)
    if own:
        try:
            client = Client(scheduler, timeout=DASK_CONNECT_TIMEOUT)
        except ValueError as exc:  # not an address (no port, unknown protocol): the user's, not a bug
            raise UsageError(f"scheduler {scheduler!r}: {exc}") from None
    elif isinstance(scheduler, Client):
        client = scheduler
    else:  # a cluster object (LocalCluster, ...)
        client = Client(scheduler)
        own = True
    try:
        # tasks of a few cases each: a Dask task costs about a millisecond of scheduling, a case ~10-100 ms
        nworkers = max(1, len(client.scheduler_info().get("workers", {})))
        size = max(1, min(8, len(todo) // (4 * nworkers)))
        chunks = [todo[i : i + size] for i in range(0, len(todo), size)]
        # explicit keys: pure=False would do, but these name the cases in the dashboard
        futures = [
            client.submit(_run_chunk, fn, chunk, key=f"fricomp-{chunk[0]['id']}-{len(chunk)}", pure=False)
            for chunk in chunks
        ]
        by_key = {f.key: c for f, c in zip(futures, chunks, strict=True)}
        for fut in as_completed(futures):
            yield from zip(by_key[fut.key], fut.result(), strict=True)
            fut.release()
    finally:
        if own:
            client.close()


def run_sweep(
    specs: Iterable[dict],
    fn: Callable[[dict], dict],
    path,
    *,
    workers: int | None = None,
    scheduler=None,
    progress: bool = True,
    description: str = "sweep",
) -> SweepOutcome:
    """Run every spec not yet in the results file ``path`` and return all results.

    Parameters
    ----------
    specs : iterable of dict
        JSON-ready case descriptions; each needs a unique ``"id"`` (see :func:`spec_id`).
    fn : callable
        ``fn(spec) -> dict`` (JSON-ready), importable at module level.
    path : str or path-like
        Results file (JSON lines), appended to; created if missing.
    workers : int, optional
        Local processes; default every core. 1 runs in this process.
    scheduler : str or dask Client/cluster, optional
        Run on Dask instead (``"tcp://host:8786"``); ``workers`` is then ignored.
    progress : bool, default True
        A tqdm bar on stderr.
    description : str
        Label of the bar.

    Returns
    -------
    SweepOutcome
    """
    from fricomp.progress import Progress

    specs = list(specs)
    ids = [s["id"] for s in specs]
    if len(set(ids)) != len(ids):
        raise ValueError("sweep: spec ids are not unique")
    done = read_results(path)
    todo = [s for s in specs if s["id"] not in done]
    reused = len(specs) - len(todo)
    results = {i: done[i]["result"] for i in ids if i in done}
    workers = default_workers() if workers is None else max(1, int(workers))
    writer = _Writer(path)
    try:
        with Progress(description, enabled=progress, delay=0.5, unit="case") as bar:
            bar.total = len(specs)
            bar.update(reused)
            if todo:
                it = _iter_dask(fn, todo, scheduler) if scheduler is not None else _iter_local(fn, todo, workers)
                for spec, res in it:
                    writer.write(spec, res)
                    results[spec["id"]] = res
                    bar.update(1)
    finally:
        writer.close()
    return SweepOutcome([results[i] for i in ids], computed=len(todo), reused=reused)


def copy_records(src, dst, ids) -> None:
    """Copy from the results file ``src`` to ``dst`` only the records whose id is in ``ids``, once each,
    in the order they finished."""
    seen = set()
    with open(src, encoding="utf-8") as fin, open(dst, "w", encoding="utf-8") as fout:
        for line in fin:
            rec = json.loads(line)
            if rec["id"] in ids and rec["id"] not in seen:
                seen.add(rec["id"])
                fout.write(line)


# --------------------------------------------------------------------------- the sweeps' CLI flow
# shared by ``fricomp bench`` and ``fricomp montecarlo`` (their add_cli and _cmd_* functions)


def add_common_sweep_arguments(p) -> None:
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="local processes (default: every core; 1 = in this process)",
    )
    p.add_argument(
        "--scheduler", default=None, metavar="ADDR", help="run on a Dask distributed scheduler, e.g. tcp://host:8786"
    )
    p.add_argument(
        "--fresh", action="store_true", help="ignore the results of an interrupted run instead of resuming it"
    )


def check_sweep_arguments(args, error) -> None:
    if args.workers is not None and args.workers < 1:
        raise error(f"--workers: must be >= 1, got {args.workers}")
    most = WORKERS_PER_CORE * default_workers()
    if args.workers is not None and args.workers > most:
        raise error(f"--workers: must be <= {most} ({WORKERS_PER_CORE} per core of this machine), got {args.workers}")
    if args.scheduler is not None:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise error("--scheduler: needs dask[distributed] (pip install 'fricomp[dask]')") from None


def sweep_state_file(target: Path, fresh: bool = False) -> Path:
    """The resumable results file of the run into ``target``: ``.<name>.<code>.cases.jsonl`` beside it.

    ``<code>`` is :func:`fricomp.sweep.code_fingerprint`, so an interrupted run is
    resumed only by the same code. ``fresh`` removes every earlier state file of ``target``.
    """
    if fresh:
        _remove_state_files(target)
    return target.parent / f".{target.name}.{code_fingerprint()}.cases.jsonl"


def _remove_state_files(target: Path) -> None:
    for old in target.parent.glob(f".{target.name}.*.cases.jsonl"):
        old.unlink(missing_ok=True)


def run_cli_sweep(args, target: Path, body, what: str) -> int:
    """The shared CLI flow: state file beside the target, temp dir renamed into place, one-line errors."""
    check_sweep_arguments(args, UsageError)
    created = []  # parents made here for the state file, removed again if nothing was computed
    parent = target.parent
    while not parent.exists():
        created.append(parent)
        parent = parent.parent
    target.parent.mkdir(parents=True, exist_ok=True)
    state = sweep_state_file(target, args.fresh)
    try:
        with output_directory(target) as tmp:
            try:
                outcome = body(tmp, state)  # writes tmp/cases.jsonl from the state file
            except StateFileError as exc:
                raise UsageError(
                    f"{exc.path}: line {exc.lineno} is not a sweep record, so the interrupted "
                    f"run cannot be resumed; run again with --fresh to start over"
                ) from None
    except BaseException as exc:
        if not state.exists():
            for d in created:  # deepest first
                try:
                    d.rmdir()
                except OSError:
                    break
        if isinstance(exc, OSError) and args.scheduler is not None and not isinstance(exc, FileNotFoundError):
            raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
        raise
    _remove_state_files(target)  # this one, and any left by other code
    if not args.quiet:
        print(f"wrote {target} ({outcome.computed} cases computed, {outcome.reused} resumed from an earlier run)")
    return 0
