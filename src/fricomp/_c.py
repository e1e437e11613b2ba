"""Access to the compiled C core and its status codes (internal)."""

from __future__ import annotations

from typing import NamedTuple

try:
    from fricomp._core import ffi, lib
except ImportError as exc:  # pragma: no cover - only when the package was not built
    raise ImportError(
        "fricomp's C core (fricomp._core) is not built; install the package with "
        "`pip install .` (or run `make install`), which compiles csrc/fricomp/*.c"
    ) from exc

__all__ = ["ffi", "lib", "CoreError", "check", "status_name", "real_dtype", "FieldReport", "validate"]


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


class FieldReport(NamedTuple):
    """What a C validator said: ``status`` (FC_OK = 0), the rejected member's ``field`` path and the
    ``rule`` it failed, both ``None`` when the status names no field (FC_OK, FC_ERR_NULL)."""

    status: int
    field: str | None
    rule: str | None


def validate(validator, *args) -> FieldReport:
    """Call a C validator ``fc_<x>_validate(*args, &field)`` (e.g. ``validate(lib.fc_sim_validate, cfg)``).

    The C core owns every limit: ``field`` is the member's path from the struct validated
    (``"controller.neurofuzzy.nfn.terms"`` from fc_sim_validate, ``"positive.coulomb"`` from
    fc_friction_validate; arrays without an index) and ``rule`` the requirement it failed
    (``"must be <= 5"``), both written once in the C source (see "validator reports" in fc_types.h).
    """
    out = ffi.new("const char **")
    status = validator(*args, out)
    if out[0] == ffi.NULL:
        return FieldReport(status, None, None)
    return FieldReport(status, ffi.string(out[0]).decode(), ffi.string(lib.fc_field_rule(out[0])).decode())


def real_dtype():
    import numpy as np

    return np.float64 if lib.fc_real_size() == 8 else np.float32
