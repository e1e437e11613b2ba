"""Marshalling of the Python configuration objects into the C core's structs (internal).

The layer just above the binding (:mod:`fricomp._c`): it knows the C structs' fields and
constants, and nothing of the model objects built on it.
"""

from __future__ import annotations

from fricomp._c import ffi, lib

__all__ = ["c_fields", "fill_fields", "c_constants", "c_enum"]


def c_fields(ctype) -> tuple:
    """The field names of a C struct (a type name or a ctype), in declaration order (from the core's headers)."""
    t = ffi.typeof(ctype) if isinstance(ctype, str) else ctype
    return tuple(name for name, _ in t.fields)


def fill_fields(obj, cfg) -> None:
    for name in c_fields(ffi.typeof(cfg)):
        value = getattr(obj, name)
        setattr(cfg, name, int(value) if isinstance(value, bool) else value)


def c_constants(prefix: str) -> dict:
    """``{NAME: value}`` of the C core's constants ``<prefix>NAME`` as cffi exports them (the C owns the values)."""
    return {n[len(prefix) :]: int(getattr(lib, n)) for n in dir(lib) if n.startswith(prefix)}


def c_enum(type_name: str, prefix: str) -> dict:
    """The members of the C enum ``type_name``, prefix stripped; empty when this core has no such type."""
    try:
        elements = ffi.typeof(type_name).relements
    except ffi.error:
        return {}
    return {k[len(prefix) :]: int(v) for k, v in sorted(elements.items(), key=lambda kv: kv[1])}
