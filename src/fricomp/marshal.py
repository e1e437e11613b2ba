"""Marshalling of the Python configuration objects into the C core's structs (internal).

The layer just above the binding (:mod:`fricomp._c`). Each configuration class carries
one table, a :class:`Struct`: for every Python field the C member(s) it fills, and for
enums, booleans and arrays what the Python value must look like. One routine,
:func:`fill`, writes any object through its table; the numeric type of a member (real
or integer, and the integer's range) is the C member's own, read from the compiled
core's headers. Python checks only type and shape here: a wrong one raises
:class:`FieldError` naming the field and value, never a silent truncation or a sentinel
for the C to reject. Value limits are the C core's (its validators name the failing
member); :func:`raise_for` turns such a C member path back into the Python field.
"""

from __future__ import annotations

import dataclasses
import inspect
import numbers
import operator
import re
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fricomp._c import CoreError, ffi, lib, status_name
from fricomp._c import validate as c_validate

__all__ = [
    "FieldError",
    "Member",
    "Struct",
    "fill",
    "new",
    "read",
    "real",
    "validate",
    "raise_for",
    "named",
    "same_named",
    "c_fields",
    "c_member_type",
    "row_for",
    "c_constants",
    "c_enum",
]


def _show(value: Any) -> str:
    """A value for a one-line message: numpy scalars as plain numbers, long reprs cut."""
    if isinstance(value, np.generic):
        value = value.item()
    elif isinstance(value, np.ndarray):
        value = value.tolist()
    text = " ".join(repr(value).split())
    return text if len(text) <= 80 else text[:77] + "..."


class FieldError(CoreError):
    """A configuration field is refused: ``str(err)`` is one line, ``field: problem, got value``.

    A :class:`fricomp.CoreError`, so code that catches the core's rejections catches it too.
    For a C rejection the text carries the status after the problem:
    ``plant.inertia: must be > 0 (FC_ERR_INERTIA), got 0.0``.

    Attributes
    ----------
    field : str
        The Python attribute path from the object the caller built, e.g. ``plant.substeps``,
        ``controller.nfn.widths[1]``.
    problem : str
        What is wrong, e.g. ``must be an integer``, or the C core's rule (``must be > 0``).
    value : object
        The offending value.
    status : str or None
        The C core's status name when the C core refused the value, None for a type or shape error.
    """

    def __init__(self, field: str, problem: str, value: Any, status: str | None = None):
        self.field = field
        self.problem = problem
        self.value = value
        self.status = status  # type: ignore[assignment]
        said = f"{problem} ({status})" if status else problem
        ValueError.__init__(self, " ".join(f"{field}: {said}, got {_show(value)}".split()))


# ----------------------------------------------------------------------------- tables

BOOL = "bool"


@dataclass(frozen=True)
class Member:
    """One Python field of a table and the C member(s) it fills.

    Parameters
    ----------
    attr : str
        The Python attribute, dotted for one of a nested object (``model.coulomb``).
    c : str or tuple of str, optional
        The C member path(s), dotted (default: ``attr``). Several when one Python value
        fills more than one member (a Coulomb level is also its breakaway level).
    kind : {None, "bool"}
        ``bool``: True/False into an integer member. None: the C member's own type decides
        (real, integer, nested struct, array).
    choices : mapping, optional
        For an enum member: Python name -> C value; ``what`` names the set in messages.
    shape : tuple or callable, optional
        For an array member: the lengths per level, each an int, None (any length that the
        C array holds), or a sequence of ints (the lengths of the rows, a ragged level);
        a callable gets the object and returns that tuple.
    length : bool, default False
        The member holds ``len()`` of the Python value (the size of an array filled by another row).
    table : Struct, optional
        For a nested struct whose value is not filled through its own class's table.
    default : callable, optional
        For a nested struct: ``default(value)`` gives the C struct the value is written
        over, also when the value is None (without it: the value's table's default, if any,
        else the struct the member already holds).
    """

    attr: str
    c: str | tuple[str, ...] | None = None
    kind: str | None = None
    choices: Mapping[str, int] | None = None
    what: str = ""
    shape: tuple | Callable[[Any], tuple] | None = None
    length: bool = False
    table: Struct | None = None
    default: Callable[[Any], Any] | None = None

    @property
    def members(self) -> tuple[str, ...]:
        if self.c is None:
            return (self.attr,)
        return (self.c,) if isinstance(self.c, str) else tuple(self.c)


@dataclass(frozen=True)
class Struct:
    """The table of one C struct: its type name and the :class:`Member` rows that fill it."""

    ctype: str
    members: tuple[Member, ...]
    default: Callable[[Any], Any] | None = None

    def __post_init__(self):
        # every C member named must exist: a renamed C field fails at import, not at run time.
        # The plan resolves each row once (its C members' parent path, name and type), so that
        # fill does no type lookups per call: a Simulation is built in sweeps thousands of times; the writer
        # generated from the plan assigns the common values straight (_compile).
        t = ffi.typeof(self.ctype)
        plan = tuple(
            (m, tuple((tuple(c.split(".")[:-1]), c.split(".")[-1], _member_type(t, c)) for c in m.members))
            for m in self.members
        )
        object.__setattr__(self, "plan", plan)
        object.__setattr__(self, "writer", _compile(plan, tuple(_fast_kind(m, targets) for m, targets in plan)))

    def extend(self, *members: Member, ctype: str | None = None, default=None) -> Struct:
        """This table with more rows (a subclass's fields)."""
        return Struct(ctype or self.ctype, self.members + members, default or self.default)


def named(*names: str, prefix: str = "", booleans: Sequence[str] = ()) -> tuple[Member, ...]:
    """Rows for Python fields named as their C members (under ``prefix``); ``booleans`` among them are bools."""
    return tuple(Member(n, prefix + n, kind=BOOL if n in booleans else None) for n in names)


def same_named(ctype: str, booleans: Sequence[str] = ()) -> tuple[Member, ...]:
    """Rows for a struct whose Python fields are named as all its C members."""
    return named(*c_fields(ctype), booleans=booleans)


def _fast_kind(m: Member, targets) -> type | None:
    """The Python type (float, int, bool) that a row writes as it is, with no conversion or check: a plain
    attribute into real (integer) C members. fill takes a value of exactly that type straight to the C members
    (most rows, most values); any other value, or row, goes the checking path."""
    if m.choices is not None or m.length or not m.attr.isidentifier() or m.kind not in (None, BOOL):
        return None
    if not all(name.isidentifier() and all(p.isidentifier() for p in head) for head, name, _ in targets):
        return None
    kinds = {t.cname in ("double", "float") if t.kind == "primitive" else None for _, _, t in targets}
    if kinds == {True} and m.kind is None:
        return float
    if kinds == {False} and all(t.cname not in ("char", "_Bool") for _, _, t in targets):
        return bool if m.kind == BOOL else int  # True/False as they are into an integer member: 1/0
    return None


def _member_type(ctype, path: str):
    t = ctype
    for part in path.split("."):
        t = dict(t.fields)[part].type
    return t


def c_member_type(ctype: str, path: str):
    """The cffi type of the member ``path`` (dotted) of the C struct ``ctype``."""
    return _member_type(ffi.typeof(ctype), path)


def row_for(cls: type, c_path: str) -> Member | None:
    """The row that fills the C member ``c_path`` of ``cls``'s struct: in ``cls``'s table, a subclass's
    (another controller kind's members) or a nested object's; None when no table fills it."""
    for c in [cls, *_subclasses(cls)]:
        table = getattr(c, "C_TABLE", None)
        found = _row_in(c, table, c_path) if table is not None else None
        if found is not None:
            return found
    return None


def _subclasses(cls: type) -> list:
    out: list[type] = []
    subclasses: list[type] = type.__subclasses__(cls)
    for sub in subclasses:
        out += [sub, *_subclasses(sub)]
    return out


def _row_in(cls: type, table: Struct, c_path: str) -> Member | None:
    for m, targets in table.plan:  # type: ignore[attr-defined]
        for c, (_, _, t) in zip(m.members, targets, strict=True):
            if c == c_path:
                return m
            if t.kind == "struct" and c_path.startswith(c + "."):
                sub, rest = _hint(cls, m.attr), c_path[len(c) + 1 :]
                found = _row_in(sub, m.table, rest) if m.table is not None else row_for(sub, rest)
                if found is not None:
                    return found
    return None


# ----------------------------------------------------------------------------- fill


def table_of(obj) -> Struct:
    table = getattr(type(obj), "C_TABLE", None)
    if table is None:
        raise TypeError(f"{type(obj).__name__} has no C table")
    return table


def new(obj, path: str, table: Struct | None = None):
    """A new C struct (``ffi.new``) filled from ``obj``; ``path`` names ``obj`` in messages."""
    table = table or table_of(obj)
    cfg = ffi.new(table.ctype + " *", table.default(obj)) if table.default else ffi.new(table.ctype + " *")
    fill(obj, cfg, path, table)
    return cfg


def fill(obj, cfg, path: str, table: Struct | None = None) -> None:
    """Write ``obj`` into the C struct ``cfg`` through its table (a :class:`FieldError` for a wrong type or shape)."""
    table = table or table_of(obj)
    table.writer(obj, cfg, path, table, _fill_row)  # type: ignore[attr-defined]


def _compile(plan, fast) -> Callable:
    """The table's fill routine, generated once from its rows (as dataclasses generates ``__init__``).

    A row in ``fast`` (a plain attribute into real, or integer, C members) is one straight assignment when the
    value has exactly that Python type (most rows, most values): nothing to convert or check. Every other row,
    or value, goes through :func:`_fill_row`, the checking path, in the table's order (a nested struct's
    default is written before the rows that fill its members).
    """
    heads = sorted({head for (m, targets), f in zip(plan, fast, strict=True) if f for head, _, _ in targets if head})
    names = {(): "cfg", **{head: f"p{k}" for k, head in enumerate(heads)}}
    lines = ["def writer(obj, cfg, path, table, slow):"]
    lines += [f"    p{k} = cfg.{'.'.join(head)}" for k, head in enumerate(heads)]
    for i, ((m, targets), f) in enumerate(zip(plan, fast, strict=True)):
        if f is None:
            lines.append(f"    slow(obj, cfg, path, table, {i})")
            continue
        lines += [f"    v = obj.{m.attr}", f"    if type(v) is {f.__name__}:", "        try:"]
        lines += [f"            {names[head]}.{name} = v" for head, name, _ in targets]
        lines += ["        except OverflowError:", f"            slow(obj, cfg, path, table, {i})"]
        lines += ["    else:", f"        slow(obj, cfg, path, table, {i})"]
    lines.append("    return None")
    namespace: dict = {}
    exec("\n".join(lines), namespace)  # noqa: S102 - the names are the tables' own (checked identifiers)
    return namespace["writer"]


def _fill_row(obj, cfg, path: str, table: Struct, i: int) -> None:
    """Write row ``i`` of ``table``, checking the value's type and shape (a :class:`FieldError` names it)."""
    m, targets = table.plan[i]  # type: ignore[attr-defined]
    value = getattr(obj, m.attr) if "." not in m.attr else _get(obj, m.attr, path)
    where = f"{path}.{m.attr}" if path else m.attr
    if m.length:
        if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
            raise FieldError(where, "must be a sequence", value)
        value = len(value)
    for head, name, t in targets:
        parent = cfg
        for part in head:
            parent = getattr(parent, part)
        if t.kind == "struct":
            sub = m.table or (_table_for(obj, m.attr, value, where, t.cname) if value is not None else None)
            if m.default is not None:
                setattr(parent, name, m.default(value))
            elif sub is not None and sub.default is not None:
                setattr(parent, name, sub.default(value))
            if value is not None:
                fill(value, getattr(parent, name), where, sub)
        elif t.kind == "array":
            if value is not None:
                _fill_array(getattr(parent, name), value, _shape(m.shape, obj), where)
        else:
            _set(parent, name, _convert(value, m, t, where), value, where, t)


def _get(obj, attr: str, path: str | None = None):
    """``obj.<attr>`` (dotted); with ``path``, a nested object of the wrong type is a :class:`FieldError`."""
    owner, done = obj, path
    for part in attr.split("."):
        try:
            value = getattr(owner, part)
        except AttributeError:
            if path is None or owner is obj:
                raise
            raise FieldError(done or "", f"must be {_annotation(obj, attr.split('.')[0])}", owner) from None
        done = f"{done}.{part}" if done else part
        owner = value
    return owner


def _annotation(obj, attr: str) -> str:
    """What ``obj`` declares for ``attr`` (a dataclass field, else an argument of its class), for a message."""
    declared: Any = None
    if dataclasses.is_dataclass(obj):
        declared = next((f.type for f in dataclasses.fields(obj) if f.name == attr), None)
    else:
        param = inspect.signature(type(obj)).parameters.get(attr)
        declared = None if param is None else param.annotation
    if declared is None or declared is inspect.Parameter.empty:
        return "a fricomp configuration object"
    name = declared if isinstance(declared, str) else getattr(declared, "__name__", str(declared))
    optional = name.endswith(" | None")
    name = name.removesuffix(" | None")
    article = "an" if name[:1] in "AEIOU" else "a"
    return f"{article} {name}" + (" or None" if optional else "")


def _table_for(obj, attr: str, value, where: str, ctype: str) -> Struct:
    table = getattr(type(value), "C_TABLE", None)
    if table is None or table.ctype != ctype:
        raise FieldError(where, f"must be {_annotation(obj, attr)}", value)
    return table


def _parent(cfg, member: str):
    *head, name = member.split(".")
    for part in head:
        cfg = getattr(cfg, part)
    return cfg, name


def _shape(shape, obj) -> tuple:
    return shape(obj) if callable(shape) else tuple(shape or (None,))


def _is_integer(value) -> bool:
    return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, (bool, np.bool_))


def _unwrap(value):
    """A 0-d numpy array (``np.array(0.02)``, ``x.sum()`` of a masked array...) as its scalar."""
    return value[()] if isinstance(value, np.ndarray) and value.ndim == 0 else value


def _convert(value, m: Member, t, where: str):
    value = _unwrap(value)
    if m.kind == BOOL:
        if isinstance(value, (bool, np.bool_)) or (_is_integer(value) and value in (0, 1)):
            return 1 if value else 0
        raise FieldError(where, "must be True or False", value)
    if m.choices is not None:
        if isinstance(value, str) and value in m.choices:
            return m.choices[value]
        raise FieldError(where, f"unknown {m.what or 'name'} ({', '.join(m.choices)})", value)
    return _scalar(value, t.cname, where)


def _scalar(value, cname: str, where: str):
    """``value`` as the C type ``cname`` wants it: a float for a real, an int for an integer (never truncated)."""
    kind = type(value)
    if kind is float or kind is int:  # the common case, without the numbers ABCs
        return (
            float(value)
            if cname in ("double", "float")
            else (value if kind is int else _scalar_slow(value, cname, where))
        )
    return _scalar_slow(value, cname, where)


def real(value, where: str) -> float:
    """``value`` as a float for a real argument (``period``...): a number, numpy scalars and 0-d arrays
    included, never a bool or a string (a :class:`FieldError` naming ``where``)."""
    return _scalar(value, "double", where)


def _scalar_slow(value, cname: str, where: str):
    value = _unwrap(value)
    if cname in ("double", "float"):
        if isinstance(value, (numbers.Real, np.floating, np.integer)) and not isinstance(value, (bool, np.bool_)):
            try:
                return float(value)
            except OverflowError:
                pass
        raise FieldError(where, "must be a number", value)
    if _is_integer(value):
        return operator.index(value)
    raise FieldError(where, "must be an integer", value)


def _set(parent, name, converted, value, where: str, t) -> None:
    try:
        if isinstance(name, int):
            parent[name] = converted
        else:
            setattr(parent, name, converted)
    except OverflowError:
        raise FieldError(where, f"out of the range of the C core's {t.cname}", value) from None


def _fill_array(dst, value, shape: tuple, where: str) -> None:
    """Write a (possibly ragged) sequence into a C array, checking each level's length.

    ``shape[0]`` is this level's length (None: any); a sequence at ``shape[1]`` gives the
    length of each row. A length the C array cannot hold is left to the C core: the size
    field that implies it (``terms``, ``table_size``) is what its validator refuses, by name.
    """
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise FieldError(where, "must be a sequence", value)
    n, rest = shape[0], shape[1:]
    if n is not None and not (_is_integer(n) and 0 <= n <= len(dst)):
        return  # an invalid or oversized length: the C core refuses its size field
    if n is not None and len(value) != n:
        raise FieldError(where, f"must have {n} values", value)
    if len(value) > len(dst):
        return  # more than the C array holds: refused by the C core through its size field
    item = ffi.typeof(dst).item
    if rest:
        rows = rest[0] if isinstance(rest[0], (Sequence, np.ndarray)) else None
        for i, v in enumerate(value):
            _fill_array(dst[i], v, (rows[i] if rows is not None else rest[0], *rest[1:]), f"{where}[{i}]")
        return
    fast = float if item.cname in ("double", "float") else int
    for i, v in enumerate(value):
        if type(v) is fast:  # as fill's fast path: the value as it is, no conversion to check
            try:
                dst[i] = v
                continue
            except OverflowError:
                pass
        _set(dst, i, _scalar(v, item.cname, f"{where}[{i}]"), v, f"{where}[{i}]", item)


# ----------------------------------------------------------------------------- read


def read(cls: type, cfg, path: str = "", table: Struct | None = None):
    """The ``cls`` object that :func:`fill` would write as the C struct ``cfg``: fill reversed, through the same table.

    ``cls`` is a dataclass with a table (or ``table`` given). A row whose Python attribute is a class constant
    (``kind_id``, ``model_id``) picks the class: ``cls`` or its subclass whose constants the C values match,
    so ``read(Controller, cfg)`` gives the controller of ``cfg.kind``. A field whose default is None stays None
    when the C struct holds what fill writes for None (the core's default layout, the default armature).
    Arrays are tuples, as :mod:`fricomp.config` makes them. A C value no ``cls`` can hold (an unknown enum
    value, two members one field fills that differ) is a :class:`ValueError` naming ``path``.
    """
    if isinstance(cfg, ffi.CData) and ffi.typeof(cfg).kind == "pointer":
        cfg = cfg[0]
    if table is None:
        cls = _read_class(cls, cfg, path)
    rows: Struct = table or cls.C_TABLE  # type: ignore[attr-defined]
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    values: dict[str, Any] = {}
    nested: dict[str, dict] = {}
    lengths: dict[str, int] = {}
    partial = _Partial(cls, values)
    for m, targets in rows.plan:  # type: ignore[attr-defined]
        if m.length:
            lengths[m.attr] = int(_c_member(cfg, targets[0]))
    for m, targets in rows.plan:  # type: ignore[attr-defined]
        top, _, rest = m.attr.partition(".")
        where = f"{path}.{m.attr}" if path else m.attr
        if m.length:
            continue
        if top in fields and not rest and fields[top].default is None and _unset(rows, m, cfg, targets[0], partial):
            values[top] = None
            continue
        got = [_read_member(cls, m, cfg, target, partial, lengths, where) for target in targets]
        if any(not _same(g, got[0]) for g in got[1:]):
            shown = ", ".join(f"{c} = {_show(g)}" for c, g in zip(m.members, got, strict=True))
            raise ValueError(f"{where}: one field fills {shown}: they must be equal")
        value = got[0]
        if top not in fields:
            if rest or not hasattr(cls, top):
                raise ValueError(f"{where}: {cls.__name__} has no field {top!r}")
            if not _same(value, getattr(cls, top)):
                raise ValueError(f"{where}: {_show(value)} is not {cls.__name__}'s ({_show(getattr(cls, top))})")
            continue
        if rest:
            _put(nested.setdefault(top, {}), rest, value)
            continue
        values[top] = value
    for top, kwargs in nested.items():
        values[top] = _build(_hint(cls, top), kwargs)
    return cls(**values)


class _Partial:
    """The object being read, as far as it is read: for a row's shape (``n.terms``, ``n.rules``) and the default."""

    def __init__(self, cls: type, values: dict):
        self._cls, self._values = cls, values

    def __getattr__(self, name: str):
        if name in self._values:
            return self._values[name]
        attr = inspect.getattr_static(self._cls, name)
        if isinstance(attr, property):
            return attr.fget(self)  # type: ignore[misc]
        if inspect.isfunction(attr):
            return attr.__get__(self)
        return getattr(self._cls, name)  # a class constant or a field's default


def _read_class(cls: type, cfg, path: str) -> type:
    """The class that declares ``cfg``'s constants: ``cls``, or the subclass that sets them to ``cfg``'s values
    (``NoFriction`` for ``Friction`` and model 0; a subclass that only inherits them is not picked)."""
    ctype = ffi.typeof(cfg).cname

    def declares(c: type, inherited: bool) -> bool:
        table = getattr(c, "C_TABLE", None)
        if table is None or table.ctype != ctype or not dataclasses.is_dataclass(c):
            return False
        own = any(m.attr in vars(c) for m in table.members if _is_constant(c, m.attr))
        return (inherited or own) and _constants_match(c, table, cfg)

    def search(c: type, inherited: bool) -> type | None:
        subclasses: list[type] = type.__subclasses__(c)
        for sub in subclasses:
            found = search(sub, False)
            if found is not None:
                return found
        return c if declares(c, inherited) else None

    found = search(cls, True)
    if found is None:
        raise ValueError(f"{path or ctype}: no {cls.__name__} holds this {ctype}")
    return found


def _is_constant(cls: type, attr: str) -> bool:
    """A row of a class constant (``kind_id``), not of a field."""
    return "." not in attr and attr not in {f.name for f in dataclasses.fields(cls)} and hasattr(cls, attr)


def _constants_match(cls: type, table: Struct, cfg) -> bool:
    for m, targets in table.plan:  # type: ignore[attr-defined]
        if _is_constant(cls, m.attr):
            want = getattr(cls, m.attr)
            try:
                got = _read_member(cls, m, cfg, targets[0], None, {}, m.attr)
            except ValueError:
                return False
            if not _same(got, want):
                return False
    return True


def _c_member(cfg, target):
    head, name, _ = target
    for part in head:
        cfg = getattr(cfg, part)
    return getattr(cfg, name)


def _read_member(cls: type, m: Member, cfg, target, partial, lengths: dict, where: str):
    """The Python value of one C member of a row (``target`` from the table's plan)."""
    t = target[2]
    raw = _c_member(cfg, target)
    if t.kind == "struct":
        sub = _hint(cls, m.attr)
        return read(sub, raw, where, m.table) if m.table is not None else read(sub, raw, where)
    if t.kind == "array":
        shape = list(_shape(m.shape, partial))
        if m.attr in lengths:
            shape[0] = lengths[m.attr]
        return _read_array(raw, tuple(shape), where)
    if m.kind == BOOL:
        return bool(raw)
    if m.choices is not None:
        names = [k for k, v in m.choices.items() if v == raw]
        if not names:
            raise ValueError(f"{where}: {raw!r} is no {m.what or 'name'} ({', '.join(m.choices)})")
        return names[0]
    return float(raw) if t.cname in ("double", "float") else int(raw)


def _read_array(src, shape: tuple, where: str) -> tuple:
    n, rest = shape[0], shape[1:]
    n = len(src) if n is None else n
    if not (_is_integer(n) and 0 <= n <= len(src)):
        raise ValueError(f"{where}: {n!r} values do not fit its C array of {len(src)}")
    cname = ffi.typeof(src).item.cname
    out: list[Any] = []
    for i in range(n):
        if rest or ffi.typeof(src).item.kind == "array":
            row = (rest or (None,))[0]
            row = row[i] if isinstance(row, (Sequence, np.ndarray)) else row
            out.append(_read_array(src[i], (row, *rest[1:]), f"{where}[{i}]"))
        else:
            out.append(float(src[i]) if cname in ("double", "float") else int(src[i]))
    return tuple(out)


def _unset(table: Struct, m: Member, cfg, target, partial) -> bool:
    """Whether a row's C member holds what fill writes for None: ``m.default(None)``, else what the table's
    default struct holds there (fill writes nothing)."""
    _, _, t = target
    if m.default is not None:
        base = ffi.new(t.cname + " *", m.default(None))[0]
    else:
        whole = ffi.new(table.ctype + " *", table.default(partial)) if table.default else ffi.new(table.ctype + " *")
        base = _c_member(whole[0], target)
    return _same(_c_member(cfg, target), base)


def _same(a, b) -> bool:
    """Equal values (NaN equal to NaN), C structs compared member by member."""
    if isinstance(a, ffi.CData) or isinstance(b, ffi.CData):
        a, b = (_leaves(x) if isinstance(x, ffi.CData) else x for x in (a, b))
        if not isinstance(a, list) or not isinstance(b, list):
            return False
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, tuple) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def _leaves(cdata) -> list:
    if not isinstance(cdata, ffi.CData):
        return [cdata]  # an array's number
    t = ffi.typeof(cdata)
    if t.kind == "struct":
        return [x for name, _ in t.fields for x in _leaves(getattr(cdata, name))]
    if t.kind == "array":
        return [x for i in range(t.length) for x in _leaves(cdata[i])]
    return [cdata]


def _put(kwargs: dict, attr: str, value) -> None:
    head, _, rest = attr.partition(".")
    if rest:
        _put(kwargs.setdefault(head, {}), rest, value)
    else:
        kwargs[head] = value


def _build(cls: type, kwargs: dict):
    """``cls(**kwargs)``, the nested dicts (rows ``model.coulomb``) built as their fields' classes."""
    return cls(**{k: _build(_hint(cls, k), v) if isinstance(v, dict) else v for k, v in kwargs.items()})


def _hint(cls: type, attr: str) -> type:
    """The class ``cls`` declares for the field ``attr`` (``X | None`` gives X)."""
    hint = typing.get_type_hints(cls).get(attr.split(".")[0])
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if args and typing.get_origin(hint) in (typing.Union, types.UnionType):
        hint = args[0]
    if not isinstance(hint, type):
        raise TypeError(f"{cls.__name__}.{attr} declares no class to read")
    return hint


# ----------------------------------------------------------------------------- C rejections


def validate(fn, cfg, obj, path: str, *args, what: str | None = None, table: Struct | None = None) -> None:
    """Run the C core's validator ``fn(cfg, *args, &field)`` on ``obj``'s struct and :func:`raise_for` its verdict."""
    report = c_validate(fn, cfg, *args)
    if report.status != lib.FC_OK:
        raise_for(report.status, report.field, obj, path, cfg, what=what, rule=report.rule, table=table)


def raise_for(
    status: int,
    c_field: str | None,
    obj,
    path: str,
    cfg=None,
    *,
    what: str | None = None,
    rule: str | None = None,
    table: Struct | None = None,
) -> None:
    """Raise for a C rejection of ``obj``'s struct ``cfg``; ``c_field`` is the C member path the core named.

    This is the one place a C member path becomes a Python field: through the tables (the
    reverse of :func:`fill`), a :class:`FieldError` ``<path>.<python field>: <rule> (FC_ERR_X),
    got <value>``, the rule being the C core's (``fc_field_rule``). A member no table fills is
    named by its C path. The value is the Python one, or the C one where the Python field is
    None (a default the C core filled in). Without a member name: the plain
    :class:`fricomp.CoreError` ``<what>: rejected by the C core (FC_ERR_X)``.
    """
    if status == lib.FC_OK:
        return
    name = status_name(status)
    problem = rule or "rejected by the C core"
    if not c_field:
        raise CoreError(what or path, status)
    found = _search(obj, table or table_of(obj), c_field, path)
    field, value, owner = found if found is not None else (f"{path}.{c_field}" if path else c_field, None, None)
    if value is None and cfg is not None:
        value = _c_value(cfg, c_field)
    field, value, problem = _element(field, value, problem, owner)
    raise FieldError(field, problem, value, name)


_RULE = re.compile(r"must be (>=|<=|>|<) (\S+)")
_HOLDS = {">=": operator.ge, "<=": operator.le, ">": operator.gt, "<": operator.lt}


def _element(field: str, value: Any, rule: str, owner: Any) -> tuple[str, Any, str]:
    """Field, value and rule as the caller wrote them: a bound that is another field gets its value
    (``must be >= coulomb (0.3)``), and for an array, which the C core names without an index,
    the first element that breaks the rule (``controller.nfn.widths[0][1]``)."""
    m = _RULE.fullmatch(rule)
    if m is None:
        return field, value, rule
    bound: Any = m.group(2)
    try:
        bound = float(bound)
    except ValueError:  # a sibling field: "must be >= width_floor"
        bound = getattr(owner, bound, None)
        if not isinstance(bound, (int, float)) or isinstance(bound, bool):
            return field, value, rule
        rule = f"{rule} ({bound:g})"
    holds = _HOLDS[m.group(1)]

    def first(k: str, v: Any) -> tuple[str, Any] | None:
        if isinstance(v, (list, tuple, np.ndarray)):
            return next((f for i, x in enumerate(v) if (f := first(f"{k}[{i}]", x)) is not None), None)
        try:
            return None if holds(v, bound) else (k, v)
        except TypeError:
            return None

    field, value = first(field, value) or (field, value)
    return field, value, rule


def _c_value(cfg, c_field: str):
    try:
        parent, member = _parent(cfg, c_field)
        value = getattr(parent, member)
    except (AttributeError, TypeError):
        return None
    if isinstance(value, ffi.CData) and ffi.typeof(value).kind == "array":
        return [list(v) if isinstance(v, ffi.CData) else v for v in value]
    return value


def _search(obj, table: Struct, c_field: str, path: str):
    for m in table.members:
        where = f"{path}.{m.attr}" if path else m.attr
        head, _, _ = m.attr.rpartition(".")
        owner = _get(obj, head) if head else obj  # whose field it is (a sibling may bound it)
        for member in m.members:
            if c_field == member:
                return where, _get(obj, m.attr), owner
            if c_field.startswith(member + "."):
                value = _get(obj, m.attr)
                sub = m.table or getattr(type(value), "C_TABLE", None)
                if value is None or sub is None:
                    return where, None, owner
                found = _search(value, sub, c_field[len(member) + 1 :], where)
                if found is not None:
                    return found  # else a later row may fill it (the simulation's period)
    return None


# ----------------------------------------------------------------------------- C constants


def c_fields(ctype) -> tuple:
    """The field names of a C struct (a type name or a ctype), in declaration order (from the core's headers)."""
    t = ffi.typeof(ctype) if isinstance(ctype, str) else ctype
    return tuple(name for name, _ in t.fields)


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


def c_choices(type_name: str, prefix: str) -> dict:
    """A C enum as Python choices: ``{lower-case name: value}`` in the order of the values."""
    return {k.lower(): v for k, v in c_enum(type_name, prefix).items()}
