"""The parameter file: one format, enforced identically by the Python and the C reader.

A seeded mutator makes >= 3000 variants of a few valid files (keys deleted or added, types
changed, wrong shapes, values beyond the controller's limits, NaN/Infinity tokens, huge and
tiny numbers, strings for numbers, escapes, truncation, repeated keys, garbage and
non-UTF-8 bytes, nesting, size limits). Every variant is read by

- ``fricomp.params.read`` (Python) and ``rt/build/params_check`` (the C reader of
  ``fricomp_rt``, built under ASan + UBSan, one process for all files), file level;
- the same two, loading into each controller ``fricomp_rt --params`` loads into: the
  recommended one of ``--controller neurofuzzy`` (NFN 1, 1, 2; ``--load-recommended``) and the
  default neuro-fuzzy one of ``--commission off`` (NFN 3, 3, 2; ``--load-default``), where the
  C core's ``fc_controller_check_params`` judges the sizes and limits;
- jsonschema with ``schema_for`` of each controller: the exact schema, from the C limits;

Files of both formats are mutated: /2 (what the writers write, with the section
``commissioning``) and /1 (the weights only, still read).

and all must agree on every file; every refusal must be a single line.
"""

from __future__ import annotations

import copy
import json
import math
import os
import random
import re
import shutil
import subprocess
from pathlib import Path

import jsonschema
import pytest

import fricomp as fc
from fricomp import params
from fricomp._c import ffi, lib

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "rt" / "build" / "params_check"
COUNT = 3000
SEED = 20261214

pytestmark = pytest.mark.skipif(
    shutil.which("make") is None or shutil.which("cc") is None, reason="needs make and a C compiler"
)


@pytest.fixture(scope="module")
def checker():
    subprocess.run(
        ["make", "-C", str(ROOT / "rt"), "--quiet", "params-check"], check=True, capture_output=True, text=True
    )
    assert CHECK.exists()
    return CHECK


def c_verdicts(checker, paths, load=None) -> list[tuple[bool, str]]:
    """(accepted, reason) of the C reader for each file, one process for all of them; `load`:
    None (read only), "default" or "recommended" (the controller it is loaded into)."""
    args = [str(checker)] + ([f"--load-{load}"] if load else []) + ["-"]
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0", UBSAN_OPTIONS="print_stacktrace=1")
    proc = subprocess.run(
        args, input="".join(f"{p}\n" for p in paths), capture_output=True, text=True, env=env, timeout=300
    )
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr[-3000:]
    lines = proc.stdout.split("\n")[:-1]
    assert len(lines) == len(paths)
    return [(line == "ok", line.partition("\t")[2]) for line in lines]


def default_controller():
    """The controller of params_check --load-default (fricomp_rt --commission off):
    fc_controller_default_config of the neuro-fuzzy kind."""
    return _controller(lib.fc_controller_default_config())


def recommended_controller():
    """The controller of params_check --load-recommended (fricomp_rt --controller neurofuzzy):
    fc_controller_recommended_config, the one presets.neurofuzzy_controller is built from."""
    return _controller(lib.fc_controller_recommended_config(1))


def _controller(config):
    ctrl = ffi.new("fc_controller_t *")
    cfg = ffi.new("fc_controller_config_t *", config)
    cfg.kind = lib.FC_CONTROLLER_NEUROFUZZY
    assert lib.fc_controller_init(ctrl, cfg) == lib.FC_OK
    return ctrl


CONTROLLERS = {"default": default_controller, "recommended": recommended_controller}


def py_verdict(path, ctrl=None) -> tuple[bool, str]:
    """(accepted, reason) of the Python reader: load_params is read + check_against."""
    try:
        d = params.read(path)
        if ctrl is not None:
            params.check_against(ctrl, d)
    except params.ParamsError as err:
        return False, str(err)
    return True, ""


def py_load_verdict(read_verdict, path, ctrl) -> tuple[bool, str]:
    """py_verdict(path, ctrl) for a file whose read verdict is known (saves reading it twice)."""
    return py_verdict(path, ctrl) if read_verdict[0] else read_verdict


# ---- valid files to start from ----


def random_params(
    rng: random.Random, hidden: int, use_bias: bool, terms: list[int], limits=(100.0, 3.0, 0.05), commissioning=True
):
    """A valid set of these sizes within these limits: format /2 with commissioning values, else /1."""
    wl, cl, floor = limits
    rules = terms[0] * terms[1] * terms[2]

    def real(lo, hi):
        return rng.uniform(lo, hi)

    d = {
        "format": params.FORMAT if commissioning else params.FORMAT_1,
        "nni": {
            "hidden": hidden,
            "use_bias": use_bias,
            "v": [[real(-3, 3) for _ in range(4)] for _ in range(hidden)],
            "b": [real(-1, 1) if use_bias else 0.0 for _ in range(hidden)],
            "w": [real(-2, 2) for _ in range(hidden)],
            "bo": real(-1, 1) if use_bias else 0.0,
        },
        "nfn": {
            "terms": terms,
            "centres": [[real(-cl, cl) for _ in range(t)] for t in terms],
            "widths": [[real(floor, 2) for _ in range(t)] for t in terms],
            "weights": [real(-wl, wl) for _ in range(rules)],
        },
    }
    if commissioning:
        d["commissioning"] = {
            "plant_gain": rng.choice([0.0, real(0.001, 50), real(-5, 5)]),
            "pi_kp": rng.choice([0.0, real(0.01, 20)]),
            "pi_ki": rng.choice([0.0, real(0.01, 50)]),
            "jacobian_floor": rng.choice([None, real(-1, 40)]),
            "max_velocity_step": rng.choice([None, real(1e-3, 10)]),
            "viscous": rng.choice([0.0, 0.0, real(0, 5)]),  # within the recommended limit (5); 0 for the default
        }
    return d


def base_files(rng: random.Random) -> list[dict]:
    d = params.from_c(_get(default_controller()))
    r = params.from_c(_get(recommended_controller()))
    return [
        random_params(rng, d["nni"]["hidden"], d["nni"]["use_bias"], d["nfn"]["terms"]),  # loads into the default
        random_params(rng, d["nni"]["hidden"], d["nni"]["use_bias"], d["nfn"]["terms"], commissioning=False),
        d,
        params.without_commissioning(d),
        r,
        # loads into the recommended controller (its weight limit is 2)
        random_params(rng, r["nni"]["hidden"], r["nni"]["use_bias"], r["nfn"]["terms"], (2.0, 3.0, 0.05)),
        random_params(rng, r["nni"]["hidden"], r["nni"]["use_bias"], r["nfn"]["terms"], (2.0, 3.0, 0.05), False),
        random_params(rng, 3, True, [2, 1, 4]),
        random_params(rng, 16, False, [5, 5, 5], commissioning=False),
        random_params(rng, 16, False, [5, 5, 5]),
        random_params(rng, 1, True, [1, 1, 1]),
    ]


def _get(ctrl):
    p = ffi.new("fc_nfc_params_t *")
    assert lib.fc_controller_get_params(ctrl, p) == lib.FC_OK
    return p


def serialize(rng: random.Random, d) -> str:
    style = rng.randrange(4)
    if style == 0:
        return json.dumps(d, indent=1)
    if style == 1:
        return json.dumps(d, separators=(",", ":"))
    if style == 2:
        return json.dumps(d, indent="\t", sort_keys=True) + "\r\n"
    return "  \n" + json.dumps(d, indent=3, separators=(" ,", " : ")) + "\n\n"


# ---- the mutator ----


def _containers(node, path=()):
    yield path, node
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        if isinstance(v, (dict, list)):
            yield from _containers(v, path + (k,))


def _leaves(node, path=()):
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        if isinstance(v, (dict, list)):
            yield from _leaves(v, path + (k,))
        else:
            yield path + (k,), v


def _at(node, path):
    for k in path:
        node = node[k]
    return node


ODD_VALUES = [
    None,
    True,
    False,
    "1e3",
    "5",
    "",
    "nan",
    [],
    {},
    [1.0],
    {"x": 1},
    0,
    -0.0,
    1e300,
    -1e308,
    1e-320,
    5e-324,
    2.5,
    5.9,
    5.0,
    100.0,
    100.00000000000001,
    -100.0,
    2.0,
    2.0000000000000004,
    3.0,
    3.0000000000000004,
    0.05,
    0.049999999999999996,
    16,
    17,
    0,
    -1,
    6,
    1e15,
    2**53 + 1,
    10**30,
]


def mutate_structure(rng: random.Random, d) -> object:
    d = json.loads(json.dumps(d))
    try:
        return _mutate_structure(rng, d)
    except (KeyError, IndexError, TypeError, AttributeError):  # a part an earlier mutation removed
        return d


def _mutate_structure(rng: random.Random, d) -> object:
    op = rng.randrange(12)
    containers = list(_containers(d))
    leaves = list(_leaves(d))
    if op == 0:  # delete a key or an element
        path, node = rng.choice(containers)
        if node:
            key = rng.choice(list(node)) if isinstance(node, dict) else rng.randrange(len(node))
            del node[key]
    elif op == 1:  # an unknown key
        path, node = rng.choice([c for c in containers if isinstance(c[1], dict)])
        node[rng.choice(["extra", "Hidden", "weight", "v ", "nni", "FORMAT", "x" * 40])] = rng.choice(ODD_VALUES)
    elif op in (2, 3):  # a value of another type or beyond a limit
        path, _ = rng.choice(leaves)
        _at(d, path[:-1])[path[-1]] = rng.choice(ODD_VALUES)
    elif op == 4:  # a container's value replaced
        path, _ = rng.choice(containers[1:])
        _at(d, path[:-1])[path[-1]] = rng.choice(ODD_VALUES)
    elif op == 5:  # one element more in an array
        path, node = rng.choice([c for c in containers if isinstance(c[1], list)])
        node.append(json.loads(json.dumps(rng.choice(node))) if node and rng.random() < 0.7 else 0.5)
    elif op == 6:  # an element wrapped or an array flattened
        path, node = rng.choice([c for c in containers if isinstance(c[1], list) and c[1]])
        i = rng.randrange(len(node))
        node[i] = [node[i]] if rng.random() < 0.5 else (node[i][0] if isinstance(node[i], list) and node[i] else {})
    elif op == 7:  # another valid size, the arrays changed to match (loads only where the sizes fit)
        hidden = rng.randint(1, 16)
        terms = [rng.randint(1, 5) for _ in range(3)]
        return random_params(rng, hidden, rng.random() < 0.5, terms)
    elif op == 8:  # a count changed, the arrays not
        if rng.random() < 0.5:
            d["nni"]["hidden"] = rng.choice([0, 1, 4, 6, 16, 17, 5.0, 5.5, -5])
        else:
            d["nfn"]["terms"][rng.randrange(3)] = rng.choice([0, 1, 2, 4, 5, 6, 2.0, 3.5])
    elif op == 9:  # biases without use_bias, or the reverse
        d["nni"]["use_bias"] = not d["nni"]["use_bias"]
        if rng.random() < 0.5:
            d["nni"]["b"] = [rng.uniform(-1, 1) for _ in d["nni"]["b"]]
    elif op == 11:  # the commissioning section: dropped, added to /1, the format flipped, values at its limits
        which = rng.randrange(4)
        if which == 0:
            d.pop("commissioning", None)
        elif which == 1:
            d["commissioning"] = {
                "plant_gain": 0.5,
                "pi_kp": 4.0,
                "pi_ki": 2.0,
                "jacobian_floor": None,
                "max_velocity_step": None,
                "viscous": 0.0,
            }
        elif which == 2:
            d["format"] = params.FORMAT_1 if d["format"] == params.FORMAT else params.FORMAT
        elif "commissioning" in d:
            key = rng.choice(list(d["commissioning"]))
            d["commissioning"][key] = rng.choice(
                [
                    None,
                    0.0,
                    -0.0,
                    -5e-324,
                    5e-324,
                    -1.0,
                    5.0,
                    5.000000000000001,
                    1e300,
                    -1e300,
                    1e-300,
                    True,
                    "0",
                    [0.0],
                    {},
                ]
            )
    else:  # values at and just beyond the projection limits of the default and the recommended controller
        field, limit = rng.choice([("weights", 100.0), ("weights", 2.0), ("centres", 3.0), ("widths", 0.05)])
        target = d["nfn"][field]
        if field == "weights":
            k = rng.randrange(len(target))
            target[k] = rng.choice(
                [limit, -limit, math.nextafter(limit, math.inf), -math.nextafter(limit, math.inf), 1e300]
            )
        else:
            row = rng.randrange(len(target))
            if target[row]:
                j = rng.randrange(len(target[row]))
                below = math.nextafter(limit, -math.inf)
                target[row][j] = rng.choice([limit, -limit, math.nextafter(limit, math.inf), below, -below, 0.0])
    return d


NUMBER_TOKENS = [
    "NaN",
    "Infinity",
    "-Infinity",
    "nan",
    "inf",
    "1e999",
    "-1e400",
    "1" + "0" * 400,
    "1e-400",
    "4.9e-324",
    "0." + "0" * 300 + "1",
    "0.1" + "0" * 200 + "1",
    "01",
    "1.",
    ".5",
    "+1",
    "1e",
    "1e+",
    "0x10",
    "1_000",
    "- 1",
    "-",
    "--1",
    "1.5e3",
    "1E3",
    "1e-3",
    "-0",
    "-0.0",
    "5.0",
    "5e0",
    "50e-1",
    "2.5",
    "0.5e1",
    "true",
    "false",
    "null",
    "True",
    "nul",
    "tru",
    "truex",
    '"1"',
    "[]",
    "{}",
    "1 2",
    "1,",
    "1]",
    '"\\u0031"',
]
STRING_TOKENS = [
    '"fricomp-neurofuzzy-params/1"',
    '"fricomp-neurofuzzy-params/3"',
    '"fricomp-neurofuzzy-params/2 "',
    '"fricomp-neurofuzzy-params\\/2"',
    '"fricomp-neurofuzzy-params/\\u0032"',
    '"fricomp-neurofuzzy-params/"',
    '"fricomp\\u002dneurofuzzy-params/1"',
    '"fricomp-neurofuzzy-params\\/1"',
    '"\\u0066ricomp-neurofuzzy-params/1"',
    '"fricomp-neurofuzzy-params/2"',
    '"fricomp-neurofuzzy-params/1 "',
    '"FRICOMP-NEUROFUZZY-PARAMS/1"',
    '"fricomp-neurofuzzy-params/1\\u0000"',
    '"fricomp\\x2dneurofuzzy-params/1"',
    '"fricomp\\u002Dneurofuzzy-params/1"',
    '"fricomp-neurofuzzy-params/1\\ud800"',
    '"\\u12"',
    '"\\U0041"',
    '"\u00e9"',
    '"\t"',
    "'fricomp-neurofuzzy-params/1'",
    '"fricomp-neurofuzzy-params/1',
]
KEY_FORMS = {  # valid spellings of a key (escapes) and invalid ones
    '"nni"': [
        '"\\u006e\\u006e\\u0069"',
        '"n\\u006ei"',
        '"\\u006E\\u006Ei"',
        '"nni\\u0000"',
        '"nn\\i"',
        '"NNI"',
        '"nni" ',
        "nni",
        "'nni'",
        '"n\tni"',
        '"nni\\n"',
    ],
    '"weights"': ['"weight\\u0073"', '"w\\u0065ights"', '"weights\\/"', '"weights"' * 2, '"weights\\"'],
    '"hidden"': ['"hidde\\u006e"', '"hidden\\u0020"', '"hid\\u0000den"'],
    '"format"': ['"\\u0066ormat"', '"format\\b"'],
    '"commissioning"': ['"commissionin\\u0067"', '"Commissioning"', '"commissioning "', '"nni"'],
    '"jacobian_floor"': ['"jacobian\\u005ffloor"', '"jacobian_min"', '"max_velocity_step"'],
}
SNIPPETS = [
    ",",
    ":",
    "[",
    "]",
    "{",
    "}",
    '"',
    "\\",
    "//c\n",
    "/*c*/",
    ",,",
    "\x00",
    "\x0b",
    "\x0c",
    "\xa0",
    "\u2028",
    "\ufeff",
    "\x7f",
    " ",
    "\t",
    "\r\n",
    "x",
    "\u00e9",
    "\U0001f600",
]
BAD_BYTES = [
    b"\xff",
    b"\xfe",
    b"\xc0\x80",
    b"\xc1\xbf",
    b"\xed\xa0\x80",
    b"\xed\xbf\xbf",
    b"\xf4\x90\x80\x80",
    b"\xf5\x80\x80\x80",
    b"\xe2\x82",
    b"\xf0\x9f\x98",
    b"\x80",
    b"\xc3",
    b"\xe0\x80\xaf",
    b"\xf0\x80\x80\xaf",
    b"\xef\xbb\xbf",
    b"\xc3\xa9",
    b"\xe2\x80\xa8",
    b"\xf0\x9f\x98\x80",
    b"\xf4\x8f\xbf\xbf",
    b"\xee\x80\x80",
]


def _number_spans(text: str):
    return [m.span() for m in re.finditer(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?", text)]


def mutate_text(rng: random.Random, text: str) -> bytes:
    op = rng.randrange(12)
    if op == 0:  # a number token replaced
        spans = _number_spans(text)
        a, b = rng.choice(spans)
        text = text[:a] + rng.choice(NUMBER_TOKENS) + text[b:]
    elif op == 1:  # the format string
        m = re.search(r'"fricomp-neurofuzzy-params/[12]"', text)
        if m:  # (a structural mutation may have taken it)
            text = text[: m.start()] + rng.choice(STRING_TOKENS) + text[m.end() :]
    elif op == 2:  # a key spelled otherwise
        key = rng.choice([k for k in KEY_FORMS if k in text])
        text = text.replace(key, rng.choice(KEY_FORMS[key]), 1)
    elif op == 3:  # truncated
        text = text[: rng.randrange(len(text))]
    elif op == 4:  # a repeated key: a member's text copied after itself
        members = list(re.finditer(r'"(\w+)"\s*:\s*(-?[\d.eE+-]+|true|false|"[^"]*")', text))
        if members:
            m = rng.choice(members)
            text = text[: m.end()] + ", " + m.group(0) + text[m.end() :]
    elif op == 5:  # a snippet inserted or a character deleted
        i = rng.randrange(len(text))
        text = (
            text[:i] + (rng.choice(SNIPPETS) if rng.random() < 0.7 else "") + text[i + 1 if rng.random() < 0.5 else i :]
        )
    elif op == 6:  # bytes that are not UTF-8 (and some that are)
        data = text.encode()
        i = rng.randrange(len(data) + 1)
        return data[:i] + rng.choice(BAD_BYTES) + data[i:]
    elif op == 7:  # a value nested
        spans = _number_spans(text)
        a, b = rng.choice(spans)
        depth = rng.choice([1, 2, 3, 8, 100, 3000])
        text = text[:a] + "[" * depth + text[a:b] + "]" * depth + text[b:]
    elif op == 8:  # text around the object
        text = (
            rng.choice(["", "\ufeff", " ", "[", "{}", "// x\n"])
            + text
            + rng.choice(["", "{}", ",", "x", " \n", "\x00", "]"])
        )
    elif op == 9:  # size limits: padded to exactly the limit or one byte beyond
        data = text.encode()
        pad = params.MAX_BYTES - len(data) + rng.choice([0, 1, -1, 1000])
        i = data.rfind(b"}")
        return data[:i] + b" " * max(pad, 0) + data[i:]
    elif op == 10:  # random garbage bytes
        data = bytearray(text.encode())
        for _ in range(rng.randint(1, 4)):
            data[rng.randrange(len(data))] = rng.randrange(256)
        return bytes(data)
    else:  # separators: a comma or colon dropped or doubled
        seps = [i for i, c in enumerate(text) if c in ",:"]
        i = rng.choice(seps)
        text = text[:i] + rng.choice(["", ",,", "::", ";", ", ,"]) + text[i + 1 :]
    return text.encode("utf-8", "surrogatepass")


def mutants(count: int, seed: int):
    """(name, bytes) of `count` variants: one to three mutations, structural and textual."""
    rng = random.Random(seed)
    bases = base_files(rng)
    for k in range(count):
        d = rng.choice(bases)
        kinds = []
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            if rng.random() < 0.5:
                d = mutate_structure(rng, d)
                kinds.append("s")
        text = serialize(rng, d)
        data = text.encode()
        if rng.random() < 0.6 or not kinds:
            data = mutate_text(rng, text)
            kinds.append("t")
        yield f"{k:05d}-{''.join(kinds)}.json", data


# ---- the tests ----


def test_python_and_c_readers_accept_exactly_the_same_files(checker, tmp_path, capsys):
    paths = []
    for name, data in mutants(COUNT, SEED):
        path = tmp_path / name
        path.write_bytes(data)
        paths.append(path)
    counts, file_ok, read = {}, [], []
    for load in (None, "default", "recommended"):
        c = c_verdicts(checker, paths, load=load)
        if load:
            ctrl = CONTROLLERS[load]()
            py = [py_load_verdict(r, p, ctrl) for r, p in zip(read, paths)]
        else:
            py = read = [py_verdict(p) for p in paths]
        disagree = [(p.name, a, b) for p, a, b in zip(paths, py, c) if a[0] != b[0]]
        assert not disagree, f"{len(disagree)} files judged differently, e.g. {disagree[:5]}"
        for (ok_py, why_py), (_, why_c) in zip(py, c):
            if not ok_py:  # a clean one-line refusal from both
                assert why_py and "\n" not in why_py and "Traceback" not in why_py
                assert why_c and "\n" not in why_c and "\r" not in why_c
        counts[load or "file"] = sum(ok for ok, _ in py)
        if not load:
            file_ok = [ok for ok, _ in py]
            formats = [params.read(p)["format"] for p, ok in zip(paths, file_ok) if ok]
        else:  # the exact schema of the controller, from its C limits, agrees on every well-formed file
            validator = jsonschema.Draft202012Validator(params.schema_for(ctrl))
            for p, (ok, _), well_formed in zip(paths, py, file_ok):
                if well_formed:
                    assert validator.is_valid(params.read(p)) == ok, p.name
    assert 0 < counts["default"] < counts["file"] < len(paths)
    assert 0 < counts["recommended"] < counts["file"]
    # both formats are read, and each is refused in some mutants
    assert formats.count(params.FORMAT) > 100 and formats.count(params.FORMAT_1) > 100
    with capsys.disabled():
        print(
            f"\n  params files: {len(paths)} mutants; file level {counts['file']} accepted "
            f"({formats.count(params.FORMAT)} /2, {formats.count(params.FORMAT_1)} /1), "
            f"{len(paths) - counts['file']} refused; loading into the default controller {counts['default']} "
            f"and into the recommended one {counts['recommended']} accepted; Python and C agree on all"
        )


def test_valid_spellings_are_accepted_by_both(checker, tmp_path):
    """Escapes in keys and strings, any white space, counts as 5.0, exponents, key order, -0, null."""
    ctrl = default_controller()
    d = params.from_c(_get(ctrl))
    text = json.dumps(d, indent=2)
    assert '"jacobian_floor": null' in text and '"max_velocity_step": null' in text
    variants = {
        "escapes": text.replace('"nni"', '"\\u006e\\u006Ei"')
        .replace('"format"', '"\\u0066ormat"')
        .replace("params/2", "params\\/2")
        .replace('"commissioning"', '"commissionin\\u0067"'),
        "format-1": json.dumps(params.without_commissioning(d), indent=2).replace("params/1", "params\\/1"),
        "counts-as-reals": text.replace('"hidden": 5', '"hidden": 5.0').replace('"terms": [\n   3', '"terms": [3e0'),
        "compact": json.dumps(d, separators=(",", ":")),
        "reordered": json.dumps(
            {
                "commissioning": dict(reversed(list(d["commissioning"].items()))),
                "nfn": d["nfn"],
                "nni": dict(reversed(list(d["nni"].items()))),
                "format": d["format"],
            }
        ),
        "null-spaced": text.replace('"jacobian_floor": null', '"jacobian_floor"  :\n null \t'),
        "floor-set": text.replace('"jacobian_floor": null', '"jacobian_floor": -1e300').replace(
            '"max_velocity_step": null', '"max_velocity_step": 5e-324'
        ),
        "whitespace": "\r\n\t " + json.dumps(d, indent="\t") + "\t\r\n",
        "tiny": text.replace('"bo": 0.0', '"bo": 1e-400'),
        "long-number": text.replace('"bo": 0.0', '"bo": 0.' + "0" * 300),
    }
    paths = []
    for name, t in variants.items():
        (tmp_path / name).write_text(t)
        paths.append(tmp_path / name)
    assert [py_verdict(p, ctrl) for p in paths] == [(True, "")] * len(paths)
    assert all(ok for ok, _ in c_verdicts(checker, paths, load="default")), c_verdicts(checker, paths, "default")


@pytest.mark.parametrize(
    "change, where",
    [
        (lambda t: t.replace('"hidden": 5', '"hidden": 5.9'), "nni.hidden: must be an integer, got 5.9"),
        (lambda t: t.replace('"hidden": 5', '"hidden": "5"'), "nni.hidden: must be an integer, got"),
        (lambda t: t.replace('"terms": [', '"terms": [true, '), "nfn.terms: must have 3 values, got 4"),
        (lambda t: t.replace('"bo": 0.0', '"bo": "1e3"'), "nni.bo: must be a number"),
        (lambda t: t.replace('"bo": 0.0', '"bo": NaN'), "not JSON: NaN is not JSON"),
        (lambda t: t.replace('"bo": 0.0', '"bo": 1e999'), "beyond the double range"),
        (lambda t: t.replace('"bo": 0.0', '"bo": 0.0, "extra": 1'), "nni.extra: not a field of the format"),
        (lambda t: t.replace('"bo": 0.0', '"bo": 0.0, "bo": 0.0'), "twice"),
        (
            lambda t: t.replace("params/2", "params/3"),
            'format: must be "fricomp-neurofuzzy-params/2" or "fricomp-neurofuzzy-params/1"',
        ),
        (lambda t: t.replace("params/2", "params/1"), "commissioning: not a field of the format"),
        (lambda t: re.sub(r',\s*"commissioning": \{[^}]*\}', "", t), "commissioning: missing"),
        (lambda t: t.replace('"pi_kp": 4.0', '"pi_kp": null'), "commissioning.pi_kp: must be a number, got null"),
        (
            lambda t: t.replace('"jacobian_floor": null', '"jacobian_floor": "none"'),
            "commissioning.jacobian_floor: must be a number or null",
        ),
        (
            lambda t: t.replace('"pi_ki": 2.0', '"pi_ki": 2.0, "pi_scale": 1'),
            "commissioning.pi_scale: not a field of the format",
        ),
        (lambda t: '"x"', "must be an object"),
        (lambda t: "", "JSON"),
    ],
    ids=[
        "hidden-5.9",
        "hidden-string",
        "terms-4",
        "string-number",
        "nan",
        "huge",
        "extra-key",
        "repeated-key",
        "format",
        "section-in-1",
        "section-missing",
        "kp-null",
        "floor-string",
        "section-extra-key",
        "string",
        "empty",
    ],
)
def test_refusals_name_the_path(checker, tmp_path, change, where):
    path = tmp_path / "bad.json"
    path.write_text(change(json.dumps(params.from_c(_get(default_controller())), indent=1)))
    ok, why = py_verdict(path)
    ((c_ok, c_why),) = c_verdicts(checker, [path])
    assert not ok and not c_ok
    assert where in why and str(path) in why
    assert where.split(":")[0] in c_why  # the same path (C words the reason its own way)


@pytest.mark.parametrize(
    "key, value, python, c",
    [
        ("pi_kp", -1.0, "must be >= 0.0, as the PI's gains, got -1.0", "must be >= 0, as the PI's gains, got -1"),
        ("pi_ki", -5e-324, "must be >= 0.0, as the PI's gains, got -5e-324", "got -5e-324"),
        ("max_velocity_step", 0.0, "must be > 0 or null (no bound), got 0.0", "must be > 0 or null (no bound), got 0"),
        ("max_velocity_step", -2.5, "must be > 0 or null (no bound), got -2.5", "got -2.5"),
        ("viscous", -1.0, "must be within [0.0, ", "got -1"),
    ],
)
def test_commissioning_values_beyond_the_limits_are_refused_on_load(checker, tmp_path, key, value, python, c):
    """Both readers name the commissioning value the C core refuses, in both controllers fricomp_rt loads into."""
    for load, make in CONTROLLERS.items():
        ctrl = make()
        d = params.from_c(_get(ctrl))
        d["commissioning"][key] = value
        path = tmp_path / f"{load}.json"
        params.write(path, d)
        assert py_verdict(path) == (True, "")  # a valid file: the limits are the controller's
        ok, why = py_verdict(path, ctrl)
        ((c_ok, c_why),) = c_verdicts(checker, [path], load=load)
        assert not ok and not c_ok
        assert why.startswith(f"commissioning.{key}: {python}") and why.endswith(f"got {value!r}"), why
        assert c_why.startswith(f"commissioning.{key}: ") and c_why.endswith(c), c_why


def test_the_jacobian_floor_is_bounded_by_the_controllers_jacobian_max(tmp_path):
    nf = fc.NeuroFuzzyController(jacobian_max=40.0)
    rt = fc.ControllerRuntime(nf, period=0.001)
    d = rt.get_params()
    d["commissioning"]["jacobian_floor"] = 40.0  # the largest accepted
    rt.set_params(d)
    assert rt.get_params()["commissioning"]["jacobian_floor"] == 40.0
    d["commissioning"]["jacobian_floor"] = 40.5
    with pytest.raises(
        fc.ParamsError,
        match=r"^commissioning\.jacobian_floor: must be <= 40\.0, the controller's jacobian_max, or null \(no floor\), "
        r"got 40\.5$",
    ):
        rt.set_params(d)
    assert params.schema_for(rt._controller_ptr())["properties"]["commissioning"]["properties"]["jacobian_floor"] == {
        "type": ["number", "null"],
        "maximum": 40.0,
    }


def test_huge_values_and_limits_are_refused_on_load(tmp_path):
    rt = fc.ControllerRuntime(fc.NeuroFuzzyController(), period=0.001)
    d = rt.get_params()
    d["nfn"]["weights"][2] = 1e300
    path = tmp_path / "w.json"
    path.write_text(json.dumps(d))
    before = rt.get_params()
    with pytest.raises(
        fc.ParamsError,
        match=r"w\.json: nfn\.weights\[2\]: must be within \[-100\.0, 100\.0\], "
        r"the controller's projection limit, got 1e\+300$",
    ):
        rt.load_params(path)
    assert rt.get_params() == before


def test_special_files_are_refused_unread(checker, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    missing = tmp_path / "missing.json"
    paths = [fifo, tmp_path, missing]
    py = [py_verdict(p) for p in paths]
    c = c_verdicts(checker, paths)
    assert [ok for ok, _ in py] == [ok for ok, _ in c] == [False] * 3
    assert "not a regular file" in py[0][1] and "not a regular file" in c[0][1]
    assert "cannot open" in py[2][1] and "cannot open" in c[2][1]


def test_writers_write_the_schema_and_read_back_exactly(checker, tmp_path):
    """Python's save_params and the C writer (fricomp_rt --save-params) write files the schema
    accepts, that both readers read back to the same numbers."""
    rng = random.Random(7)
    validator = jsonschema.Draft202012Validator(params.schema())
    for k, d in enumerate(base_files(rng)):
        py_file, c_file = tmp_path / f"py{k}.json", tmp_path / f"c{k}.json"
        params.write(py_file, d)
        validator.validate(json.loads(py_file.read_text()))
        proc = subprocess.run([str(checker), "--write", str(c_file), str(py_file)], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        validator.validate(json.loads(c_file.read_text()))
        assert params.read(c_file) == params.read(py_file) == params.validate(d)
        assert json.loads(c_file.read_text())["format"] == d["format"]  # /2 with the section, /1 without
        assert oct(c_file.stat().st_mode & 0o777) == oct(py_file.stat().st_mode & 0o777)


def test_python_writes_strict_json_and_nothing_on_refusal(tmp_path):
    path = tmp_path / "p.json"
    d = params.from_c(_get(default_controller()))
    params.write(path, d)
    good = path.read_text()
    for bad in (math.nan, math.inf):
        d["nni"]["w"][1] = bad
        with pytest.raises(fc.ParamsError, match=r"^nni\.w\[1\]: must be finite; nothing written"):
            params.write(path, d)
        assert path.read_text() == good
    d = params.from_c(_get(default_controller()))
    for key in ("plant_gain", "jacobian_floor"):  # null is "none"; an infinity is not written
        e = copy.deepcopy(d)
        e["commissioning"][key] = -math.inf
        with pytest.raises(fc.ParamsError, match=rf"^commissioning\.{key}: must be finite; nothing written"):
            params.write(path, e)
        assert path.read_text() == good
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left


def _schema_from_the_c_limits(schema: dict) -> dict:
    """The schema with every number it states rewritten from the C constants that own it."""
    s = copy.deepcopy(schema)
    nni, nfn = s["properties"]["nni"]["properties"], s["properties"]["nfn"]["properties"]
    nni["hidden"]["maximum"] = lib.FC_NNI_MAX_HIDDEN
    for key in ("v", "b", "w"):
        nni[key]["maxItems"] = lib.FC_NNI_MAX_HIDDEN
    nni["v"]["items"]["minItems"] = nni["v"]["items"]["maxItems"] = lib.FC_NNI_INPUTS
    nfn["terms"]["minItems"] = nfn["terms"]["maxItems"] = lib.FC_NFN_INPUTS
    nfn["terms"]["items"]["maximum"] = lib.FC_NFN_MAX_TERMS
    nfn["weights"]["maxItems"] = lib.FC_NFN_MAX_RULES
    per_input = s["$defs"]["per_input"]
    per_input["minItems"] = per_input["maxItems"] = lib.FC_NFN_INPUTS
    per_input["items"]["maxItems"] = lib.FC_NFN_MAX_TERMS
    # the byte limit belongs to the file readers: rt/params_json.h (C) is its source
    header = (ROOT / "rt" / "params_json.h").read_text()
    s["x-fricomp-max-bytes"] = int(re.search(r"#define FC_RT_PARAMS_MAX_BYTES (\d+)", header).group(1))
    return s


def test_schema_maxima_are_the_core_capacities():
    """The schema file writes its limits out (a JSON Schema cannot include a C header, and other
    tools read the file as it is); the C constants are their source, and this regenerates every
    one of them from C and compares."""
    assert params.schema() == _schema_from_the_c_limits(params.schema())
    assert params.MAX_BYTES == params.schema()["x-fricomp-max-bytes"]
    jsonschema.Draft202012Validator.check_schema(params.schema())
    jsonschema.Draft202012Validator.check_schema(params.schema_for(default_controller()))
