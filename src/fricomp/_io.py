"""Atomic file and directory writes: an output is complete or absent, never half-written (internal)."""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from fricomp.errors import UsageError

__all__ = ["atomic_open", "atomic_write_text", "output_directory", "refuse_inputs_inside"]


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextmanager
def atomic_open(path, newline=None):
    """Open a temporary file beside ``path`` for writing text; rename it onto ``path`` on success.

    mkstemp creates 0600 files; outputs are meant to be shared, so the usual umask
    permissions are set before the rename.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
            yield fh
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path, text: str) -> None:
    with atomic_open(path, newline="") as fh:
        fh.write(text)


# --------------------------------------------------------------------------- atomic output directories


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def _clean_stale(target: Path) -> None:
    """Remove what a killed run into ``target`` left beside it.

    Temporary directories are named ``.<target>.<pid>.<random>.partial`` (and
    ``.old`` for the previous result while it is being replaced); those of a pid
    that is no longer alive are left-overs. A left-over ``.old`` with no
    ``target`` is the previous result of a run killed mid-replace: it is put back.
    """
    import glob

    stem = f".{target.name}."
    for d in sorted(target.parent.glob(glob.escape(stem) + "*")):
        kind = d.suffix
        if kind not in (".partial", ".old") or not d.is_dir() or d.is_symlink():
            continue
        pid = d.name[len(stem) :].split(".", 1)[0]
        if not pid.isdigit() or _pid_alive(int(pid)):
            continue
        if kind == ".old" and not (target.exists() or target.is_symlink()):
            os.rename(d, target)
        else:
            shutil.rmtree(d, ignore_errors=True)


def _replace_directory(new: Path, target: Path) -> None:
    """Move the finished ``new`` to ``target``; a previous ``target`` is removed only once ``new`` is in place."""
    if not (target.exists() or target.is_symlink()):
        os.rename(new, target)
        return
    if target.is_symlink() or not target.is_dir():
        raise UsageError(f"{target}: exists and is not a directory; not replacing it")
    backup = Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}.", suffix=".old", dir=target.parent))
    os.rmdir(backup)  # only its unique name is wanted
    os.rename(target, backup)
    try:
        os.rename(new, target)
    except BaseException:
        os.rename(backup, target)
        raise
    shutil.rmtree(backup, ignore_errors=True)


def refuse_inputs_inside(target, inputs) -> None:
    """Raise UsageError when an input file lies inside ``target``: replacing ``target`` would delete it."""
    where = Path(target).resolve()
    for path in inputs:
        if path is None:
            continue
        resolved = Path(path).resolve()
        if resolved == where or where in resolved.parents:
            raise UsageError(
                f"--out: the output {target} holds the input {path}, which writing it would delete; "
                "choose another --out or move the input"
            )


@contextmanager
def output_directory(target, inputs=()):
    """A fresh temporary directory beside ``target`` that becomes ``target`` when the block succeeds.

    On an exception the temporary directory, and any parent this call created,
    are removed, and an existing ``target`` is untouched. What a killed earlier
    run left beside ``target`` is cleaned up first (:func:`_clean_stale`). ``inputs``
    (paths the run reads) must not lie inside ``target`` (:func:`refuse_inputs_inside`).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> with output_directory(root / "a" / "b") as tmp:
    ...     _ = (tmp / "x.txt").write_text("done")
    >>> (root / "a" / "b" / "x.txt").read_text()
    'done'
    """
    target = Path(target)
    refuse_inputs_inside(target, inputs)
    missing = []
    parent = target.parent
    while not parent.exists():
        missing.append(parent)
        parent = parent.parent
    try:
        for d in reversed(missing):
            d.mkdir()
        _clean_stale(target)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}.", suffix=".partial", dir=target.parent))
    except BaseException:
        _remove_empty(missing)
        raise
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes it private; the result is ordinary output
        _replace_directory(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        _remove_empty(missing)
        raise


def _remove_empty(dirs) -> None:
    for d in dirs:  # deepest first
        try:
            d.rmdir()
        except OSError:
            break
