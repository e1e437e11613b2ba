"""The neuro-fuzzy parameter file, format ``fricomp-neurofuzzy-params/2``: read, check, write.

Format /2 holds the learned weights (``nni``, ``nfn``) and what commissioning left in the
controller (``commissioning``: the plant gain the learning law uses, the retuned PI gains, the
Jacobian floor, the plausibility bound, the learned viscous feedforward, the learning law's pace
``latency`` and the actuator ``lag`` the command's lead was set for, both optional; ``null`` for
"none"), so that a controller loading
the file is the one that was trained, learning included. Format /1 (the weights only) is still
read: loading it keeps the controller's own commissioning values. The writers write /2 for a
set with the section (every set :meth:`~fricomp.ControllerRuntime.get_params` gives) and /1 for
one without (a /1 file read back).

The format is the JSON Schema shipped beside this module (``schemas/params.schema.json``)
plus the cross-field rules listed in it under ``x-fricomp-rules``. Whether a file loads into
a given controller (its sizes, and the limits the learning law's projection keeps weights,
centres and widths in) is decided by the C core, ``fc_controller_check_params``, which
names the refused value; :func:`schema_for` turns those C limits into the exact schema of
one controller. ``rt/params_json.c`` accepts exactly the same files
(``tests/test_params_file.py`` checks both readers on mutated files).

Every refusal is a :class:`ParamsError`, one line ``key: problem, got value`` that names
the JSON path of the value (``nfn.weights[3]``), prefixed by the file when one was read.
"""

from __future__ import annotations

import copy
import functools
import json
import math
import os
import stat
from importlib import resources
from typing import Any

from fricomp._c import ffi, lib, real_dtype

__all__ = [
    "FORMAT",
    "FORMAT_1",
    "MAX_BYTES",
    "ParamsError",
    "schema",
    "schema_for",
    "parse",
    "read",
    "validate",
    "dumps",
    "write",
    "from_c",
    "to_c",
    "check_against",
    "without_commissioning",
]


_MISSING = object()


class ParamsError(ValueError):
    """A parameter set or file is refused. ``str(err)`` is one line naming the value's JSON path.

    Parameters
    ----------
    key : str
        JSON path of the value, e.g. ``nfn.weights[3]``; empty for the text as a whole.
    problem : str
        What is wrong, e.g. ``must be a number``.
    value : object, optional
        The refused value, shown after ``got``.
    file : path, optional
        The file read, shown first.
    """

    def __init__(self, key: str, problem: str, value: Any = _MISSING, file=None):
        self.key, self.problem, self.file = key, problem, file
        self.value = None if value is _MISSING else value
        self._has_value = value is not _MISSING
        text = f"{key}: {problem}" if key else problem
        if self._has_value:
            text += f", got {_show(value)}"
        super().__init__(" ".join((f"{file}: {text}" if file is not None else text).split()))

    def in_file(self, file) -> ParamsError:
        """The same error, prefixed with the file it came from."""
        return ParamsError(self.key, self.problem, self.value if self._has_value else _MISSING, file=file)


@functools.cache
def schema() -> dict:
    """The JSON Schema of the format (a fresh copy each call is not needed: do not modify it)."""
    text = resources.files("fricomp").joinpath("schemas/params.schema.json").read_text(encoding="utf-8")
    return json.loads(text)


FORMAT: str  # what get_params gives and the writers write: "fricomp-neurofuzzy-params/2"
FORMAT_1: str  # the weights only, still read: "fricomp-neurofuzzy-params/1"
FORMAT, FORMAT_1 = schema()["properties"]["format"]["enum"]
MAX_BYTES: int = schema()["x-fricomp-max-bytes"]
# the commissioning values whose infinity a file writes as null: the one each stands for
_NONE_IS = {"jacobian_floor": -math.inf, "max_velocity_step": math.inf}
_COMMISSIONING = ("plant_gain", "pi_kp", "pi_ki", "jacobian_floor", "max_velocity_step", "viscous", "latency", "lag")
# optional in a file, with the value a file written before the field stands for (latency: no pace set; lag: no lead)
_ABSENT_IS = {"latency": 0.0, "lag": 0.0}


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        text = ascii(value)
        return text if len(text) <= 40 else text[:37] + "..."
    if isinstance(value, (list, tuple)):
        return f"an array of {len(value)}"
    if isinstance(value, dict):
        return f"an object of {len(value)} keys"
    return ascii(value)[:40]


def _key(path) -> str:
    out = ""
    for p in path:
        if not isinstance(p, int) and not (p.isascii() and p.isprintable()):
            p = ascii(p)  # a key of the file shown safely: escapes, never a control character
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


# ---- JSON text -> Python values (RFC 8259 only) ----


class _Refused(Exception):
    def __init__(self, message: str):
        super().__init__(message)


def _number(text: str) -> float:
    x = float(text)  # every JSON number as a double, like strtod in the C reader
    if not math.isfinite(x):
        raise _Refused(f"the number {text[:24]} is beyond the double range")
    return x


def _constant(name: str):
    raise _Refused(f"{name} is not JSON (numbers must be finite)")


def _object(pairs):
    out = {}
    for k, v in pairs:
        if k in out:
            raise _Refused(f"the key {_show(k)} appears twice in an object")
        out[k] = v
    return out


def parse(data: bytes) -> dict:
    """A parameter set from the bytes of a file, checked against the format (not a controller)."""
    if len(data) > MAX_BYTES:
        raise ParamsError("", f"larger than {MAX_BYTES} bytes, not a parameter file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParamsError("", f"not UTF-8 text (byte {exc.start})") from None
    try:
        value = json.loads(
            text, parse_float=_number, parse_int=_number, parse_constant=_constant, object_pairs_hook=_object
        )
    except json.JSONDecodeError as exc:
        raise ParamsError("", f"not JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    except _Refused as exc:
        raise ParamsError("", f"not JSON: {exc}") from None
    except RecursionError:
        raise ParamsError("", "not JSON: nested too deeply") from None
    return validate(value)


def read(path) -> dict:
    """:func:`parse` of a file: only a regular file is read (a FIFO or a device is refused unread)."""
    if not isinstance(path, (str, bytes, os.PathLike)):  # None, a number: os.open's TypeError named no file
        raise ParamsError("", f"cannot open: the file name must be a path, got {path!r}"[:200])
    try:
        return _read(path)
    except ParamsError as err:
        raise err.in_file(path) from None


def _read(path) -> dict:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ParamsError("", f"cannot open: {exc.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ParamsError("", "not a regular file")
        if info.st_size > MAX_BYTES:
            raise ParamsError("", f"larger than {MAX_BYTES} bytes, not a parameter file")
        chunks, size = [], 0
        while size <= MAX_BYTES:
            chunk = os.read(fd, MAX_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise ParamsError("", f"cannot read: {exc.strerror}") from None
    finally:
        os.close(fd)
    return parse(b"".join(chunks))


# ---- the format ----

_TYPES = {
    "number": "a number",
    "integer": "an integer",
    "boolean": "true or false",
    "array": "an array",
    "object": "an object",
    "string": "a string",
    "null": "null",
}


def _schema_error(err) -> ParamsError:
    """One line from the first violation jsonschema reports."""
    path, kind, want, got = list(err.absolute_path), err.validator, err.validator_value, err.instance
    if kind == "required":
        missing = next(k for k in want if k not in got)
        return ParamsError(_key(path + [missing]), "missing")
    if kind == "additionalProperties":
        known = set(err.schema.get("properties", {}))
        extra = sorted(k for k in got if k not in known)[0]
        return ParamsError(_key(path + [extra]), "not a field of the format")
    if kind == "type":
        want = " or ".join(str(_TYPES.get(t, t)) for t in want) if isinstance(want, list) else _TYPES.get(want, want)
        return ParamsError(_key(path), f"must be {want}", got)
    if kind == "const":
        return ParamsError(_key(path), f"must be {json.dumps(want)}", got)
    if kind == "enum":
        return ParamsError(_key(path), "must be " + " or ".join(json.dumps(w) for w in want), got)
    if kind == "not":  # format /1 with the section of /2
        return ParamsError(_key(path + ["commissioning"]), f"not a field of the format {FORMAT_1}")
    if kind in ("minItems", "maxItems"):
        lo, hi = err.schema.get("minItems", 0), err.schema.get("maxItems")
        count = f"{lo}" if lo == hi else f"{lo} to {hi}"
        return ParamsError(_key(path), f"must have {count} values, got {len(got)}")
    if kind in ("minimum", "maximum"):
        return ParamsError(_key(path), f"must be within [{err.schema['minimum']}, {err.schema['maximum']}]", got)
    return ParamsError(_key(path), err.message.split("\n")[0][:80])  # pragma: no cover


def _inline(node, defs: dict):
    """The schema with its local $refs replaced by their targets: resolving a $ref per value made
    validation ten times slower."""
    if isinstance(node, dict):
        if "$ref" in node:
            return _inline(defs[node["$ref"].rsplit("/", 1)[1]], defs)
        return {k: _inline(v, defs) for k, v in node.items() if k != "$defs"}
    if isinstance(node, list):
        return [_inline(v, defs) for v in node]
    return node


@functools.cache
def _validator():
    import jsonschema

    return jsonschema.Draft202012Validator(_inline(schema(), schema()["$defs"]))


def _check_schema(value) -> None:
    err = next(_validator().iter_errors(value), None)  # the first in schema order: stops early
    if err is not None:
        raise _schema_error(err)


def _plain(value):
    """numpy values as the Python ones JSON holds (an array as a list, a scalar or 0-d array as its
    number, np.bool_ as bool, which the format then refuses where a number belongs)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):
        return value.tolist()
    return value


def validate(value) -> dict:
    """``value`` checked against the format; returns a copy with counts as int and values as float.

    numpy arrays and scalars in a dict are taken as the lists and numbers they hold."""
    value = _plain(value)
    _check_schema(value)
    nni, nfn = value["nni"], value["nfn"]
    hidden = int(nni["hidden"])
    for name in ("v", "b", "w"):
        if len(nni[name]) != hidden:
            raise ParamsError(f"nni.{name}", f"must have {hidden} rows (nni.hidden), got {len(nni[name])}")
    terms = [int(t) for t in nfn["terms"]]
    for name in ("centres", "widths"):
        for i, row in enumerate(nfn[name]):
            if len(row) != terms[i]:
                raise ParamsError(f"nfn.{name}[{i}]", f"must have {terms[i]} values (nfn.terms[{i}]), got {len(row)}")
    rules = terms[0] * terms[1] * terms[2]
    if len(nfn["weights"]) != rules:
        raise ParamsError(
            "nfn.weights", f"must have {rules} values (the product of nfn.terms), got {len(nfn['weights'])}"
        )
    out = {
        "format": value["format"],
        "nni": {
            "hidden": hidden,
            "use_bias": nni["use_bias"],
            "v": [[float(x) for x in row] for row in nni["v"]],
            "b": [float(x) for x in nni["b"]],
            "w": [float(x) for x in nni["w"]],
            "bo": float(nni["bo"]),
        },
        "nfn": {
            "terms": terms,
            "centres": [[float(x) for x in row] for row in nfn["centres"]],
            "widths": [[float(x) for x in row] for row in nfn["widths"]],
            "weights": [float(x) for x in nfn["weights"]],
        },
    }
    if "commissioning" in value:
        c = value["commissioning"]
        c = {**_ABSENT_IS, **c}
        out["commissioning"] = {k: None if c[k] is None else float(c[k]) for k in _COMMISSIONING}
    return out


def without_commissioning(params: dict) -> dict:
    """The weights of ``params`` alone, as format /1: loading them keeps the controller's own plant
    gain, PI gains, Jacobian floor and plausibility bound (e.g. a loop whose floor was set apart)."""
    d = validate(params)
    d.pop("commissioning", None)
    d["format"] = FORMAT_1
    return d


def dumps(params: dict) -> str:
    """The file text of a parameter set: strict JSON (a non-finite value is refused), floats exact."""
    d = validate(params)
    for key, x in _values(d):
        if not math.isfinite(x):
            raise ParamsError(key, "must be finite; nothing written", x)
    return json.dumps(d, indent=1, allow_nan=False) + "\n"


def write(path, params: dict) -> None:
    """Writes a parameter set atomically: the file is complete or untouched."""
    from fricomp._io import atomic_write_text

    text = dumps(params)
    if not isinstance(path, (str, bytes, os.PathLike)):  # None, a number: os.stat's TypeError named no file
        raise ParamsError("", f"cannot write: the file name must be a path, got {path!r}"[:200])
    if not str(path):
        raise ParamsError("", "cannot write: the file name is empty")
    if os.path.isdir(path):  # the temporary file would go beside it, into its parent
        raise ParamsError("", "cannot write: is a directory", file=path)
    try:
        atomic_write_text(path, text)
    except OSError as exc:  # the message names the file asked for, not the temporary one
        raise ParamsError("", f"cannot write: {exc.strerror or exc}", file=path) from None


def _values(d: dict):
    nni, nfn = d["nni"], d["nfn"]
    for m, row in enumerate(nni["v"]):
        for i, x in enumerate(row):
            yield f"nni.v[{m}][{i}]", x
    for name in ("b", "w"):
        for m, x in enumerate(nni[name]):
            yield f"nni.{name}[{m}]", x
    yield "nni.bo", nni["bo"]
    for name in ("centres", "widths"):
        for i, row in enumerate(nfn[name]):
            for j, x in enumerate(row):
                yield f"nfn.{name}[{i}][{j}]", x
    for k, x in enumerate(nfn["weights"]):
        yield f"nfn.weights[{k}]", x
    for name, x in d.get("commissioning", {}).items():
        if x is not None:  # null: none, the infinity a file cannot write
            yield f"commissioning.{name}", x


# ---- C struct <-> dict, and the controller's own check ----


def from_c(p) -> dict:
    """The dict of an ``fc_nfc_params_t``: format /2 with its commissioning values, /1 without."""
    h = int(p.hidden)
    terms = [int(p.terms[i]) for i in range(lib.FC_NFN_INPUTS)]
    rules = terms[0] * terms[1] * terms[2]
    out = {
        "format": FORMAT if p.has_commissioning else FORMAT_1,
        "nni": {
            "hidden": h,
            "use_bias": bool(p.use_bias),
            "v": [[float(p.nni_v[m][i]) for i in range(lib.FC_NNI_INPUTS)] for m in range(h)],
            "b": [float(p.nni_b[m]) for m in range(h)],
            "w": [float(p.nni_w[m]) for m in range(h)],
            "bo": float(p.nni_bo),
        },
        "nfn": {
            "terms": terms,
            "centres": [[float(p.centre[i][j]) for j in range(terms[i])] for i in range(lib.FC_NFN_INPUTS)],
            "widths": [[float(p.width[i][j]) for j in range(terms[i])] for i in range(lib.FC_NFN_INPUTS)],
            "weights": [float(p.weight[k]) for k in range(rules)],
        },
    }
    if p.has_commissioning:
        values = {k: float(getattr(p, k)) for k in _COMMISSIONING}
        out["commissioning"] = {k: None if x == _NONE_IS.get(k) else x for k, x in values.items()}
    return out


@functools.cache
def _real_max() -> float:
    import numpy as np

    return float(np.finfo(real_dtype()).max)


def _real(x: float) -> float:
    # beyond the core's precision (a float build) the value becomes inf, which the C check names,
    # rather than what an out-of-range conversion happens to give
    return x if abs(x) <= _real_max() or not math.isfinite(x) else math.copysign(math.inf, x)


def to_c(params: dict):
    """An ``fc_nfc_params_t`` of a parameter set (checked against the format, not a controller)."""
    return _to_c(validate(params))


def _to_c(d: dict):
    nni, nfn = d["nni"], d["nfn"]
    p = ffi.new("fc_nfc_params_t *")
    p.hidden = nni["hidden"]
    p.use_bias = 1 if nni["use_bias"] else 0
    for m in range(nni["hidden"]):
        for i in range(lib.FC_NNI_INPUTS):
            p.nni_v[m][i] = _real(nni["v"][m][i])
        p.nni_b[m] = _real(nni["b"][m])
        p.nni_w[m] = _real(nni["w"][m])
    p.nni_bo = _real(nni["bo"])
    for i in range(lib.FC_NFN_INPUTS):
        p.terms[i] = nfn["terms"][i]
        for j in range(nfn["terms"][i]):
            p.centre[i][j] = _real(nfn["centres"][i][j])
            p.width[i][j] = _real(nfn["widths"][i][j])
    for k, w in enumerate(nfn["weights"]):
        p.weight[k] = _real(w)
    if "commissioning" in d:
        p.has_commissioning = 1
        for k, x in d["commissioning"].items():
            setattr(p, k, _NONE_IS[k] if x is None else _real(x))
    return p


def _fault_error(f, d: dict) -> ParamsError:
    """The one line for what fc_controller_check_params refused (the value as the file has it)."""
    field = ffi.string(f.field).decode()
    index = [int(i) for i in f.index if i >= 0]
    key = field + "".join(f"[{i}]" for i in index)
    node: Any = d
    for part in field.split("."):
        node = node[part]
    for i in index:
        node = node[i]
    lo, hi = float(f.low), float(f.high)
    if f.kind == lib.FC_PARAMS_MISMATCH:
        want = ("true" if lo else "false") if field == "nni.use_bias" else int(lo)
        return ParamsError(key, f"must be {want} as the controller is configured", node)
    none = {
        "commissioning.jacobian_floor": " or null (no floor)",
        "commissioning.max_velocity_step": " or null (no bound)",
    }
    if f.kind == lib.FC_PARAMS_NONFINITE:
        return ParamsError(key, "must be finite in the core's precision" + none.get(field, ""), node)
    if f.kind == lib.FC_PARAMS_NOT_POSITIVE:
        return ParamsError(key, "must be > 0" + none.get(field, ""), node)
    if field == "commissioning.jacobian_floor":
        return ParamsError(key, f"must be <= {hi!r}, the controller's jacobian_max, or null (no floor)", node)
    if field == "commissioning.viscous":
        return ParamsError(key, f"must be within [{lo!r}, {hi!r}], the controller's viscous_limit", node)
    if field == "commissioning.latency":
        return ParamsError(key, f"must be >= {lo!r}, a response latency [s]", node)
    if field == "commissioning.lag":
        return ParamsError(key, f"must be >= {lo!r}, an actuator lag [s]", node)
    if field.startswith("commissioning."):
        return ParamsError(key, f"must be >= {lo!r}, as the PI's gains", node)
    if lo == hi == 0:
        return ParamsError(key, "must be 0 without nni.use_bias", node)
    if math.isinf(hi):
        return ParamsError(key, f"must be >= {lo!r}, the controller's width floor", node)
    return ParamsError(key, f"must be within [{lo!r}, {hi!r}], the controller's projection limit", node)


def check_against(controller_ptr, params: dict):
    """``params`` as an ``fc_nfc_params_t`` that the controller accepts, else :class:`ParamsError`."""
    d = validate(params)
    p = _to_c(d)
    fault = ffi.new("fc_params_fault_t *")
    status = lib.fc_controller_check_params(controller_ptr, p, fault)
    if status == lib.FC_ERR_PARAMS:
        raise _fault_error(fault, d)
    if status == lib.FC_ERR_CONTROLLER:
        raise ParamsError("controller", "has no learned parameters (not the neuro-fuzzy kind)")
    if status != lib.FC_OK:  # pragma: no cover - NULL pointers cannot come from here
        raise ParamsError("controller", f"rejected by the C core ({status})")
    return p


def schema_for(controller_ptr) -> dict:
    """The exact schema of the files this controller loads: its sizes and its limits, read from C."""
    s = ffi.new("fc_nfc_params_shape_t *")
    if lib.fc_controller_params_shape(controller_ptr, s) != lib.FC_OK:
        raise ParamsError("controller", "has no learned parameters (not the neuro-fuzzy kind)")
    h, terms = int(s.hidden), [int(t) for t in s.terms]
    bias = {"type": "number"} if s.use_bias else {"type": "number", "minimum": 0, "maximum": 0}
    real = {"type": "number"}

    def rows(n: int, item: dict) -> dict:
        return {"type": "array", "minItems": n, "maxItems": n, "items": item}

    def per_input(item: dict) -> dict:
        return {
            "type": "array",
            "prefixItems": [rows(t, item) for t in terms],
            "minItems": len(terms),
            "maxItems": len(terms),
        }

    out = copy.deepcopy(schema())
    out["$id"] = out["$id"] + ":controller"
    nni, nfn = out["properties"]["nni"]["properties"], out["properties"]["nfn"]["properties"]
    cfg = lib.fc_controller_config(controller_ptr)
    jmax = float(cfg.neurofuzzy.jacobian_max)
    # the limits of fc_controller_check_params, which are those of the configuration the values stand for
    out["properties"]["commissioning"]["properties"].update(
        plant_gain=real,
        pi_kp={"type": "number", "minimum": 0},
        pi_ki={"type": "number", "minimum": 0},
        jacobian_floor={"type": ["number", "null"], **({"maximum": jmax} if math.isfinite(jmax) else {})},
        max_velocity_step={"type": ["number", "null"], "exclusiveMinimum": 0},
        viscous={"type": "number", "minimum": 0, "maximum": float(cfg.neurofuzzy.viscous_limit)},
        latency={"type": "number", "minimum": 0},
        lag={"type": "number", "minimum": 0},
    )
    nni.update(
        hidden={"const": h},
        use_bias={"const": bool(s.use_bias)},
        v=rows(h, rows(lib.FC_NNI_INPUTS, real)),
        b=rows(h, bias),
        w=rows(h, real),
        bo=bias,
    )
    nfn.update(
        terms={"const": terms},
        centres=per_input({"type": "number", "minimum": -float(s.centre_limit), "maximum": float(s.centre_limit)}),
        widths=per_input({"type": "number", "minimum": float(s.width_floor)}),
        weights=rows(
            terms[0] * terms[1] * terms[2],
            {"type": "number", "minimum": -float(s.weight_limit), "maximum": float(s.weight_limit)},
        ),
    )
    return out
