"""Access to the compiled C core and its status codes (internal)."""

from __future__ import annotations

try:
    from fricomp._core import ffi, lib
except ImportError as exc:  # pragma: no cover - only when the package was not built
    raise ImportError(
        "fricomp's C core (fricomp._core) is not built; install the package with "
        "`pip install .` (or run `make install`), which compiles csrc/fricomp/*.c"
    ) from exc

__all__ = ["ffi", "lib", "CoreError", "check", "status_name", "real_dtype"]


class CoreError(ValueError):
    """The C core rejected a configuration; ``status`` is the core's status name."""

    def __init__(self, what: str, status: int):
        self.status = status_name(status)
        super().__init__(f"{what}: rejected by the C core ({self.status})")


def status_name(status: int) -> str:
    return ffi.string(lib.fc_status_name(status)).decode()


def check(status: int, what: str) -> None:
    """Raise CoreError unless ``status`` is FC_OK."""
    if status != lib.FC_OK:
        raise CoreError(what, status)


def real_dtype():
    import numpy as np

    return np.float64 if lib.fc_real_size() == 8 else np.float32
