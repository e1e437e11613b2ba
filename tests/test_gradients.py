"""Every gradient of the learning laws against central finite differences.

The analytic gradients live in the C core (fc_nfn_gradient, fc_nfn_learn,
fc_nni_learn, fc_nni_jacobian); here they are compared with central differences
of the C forward passes. Tolerance: relative 1e-6 (double; step 1e-6 gives a
truncation error ~1e-12 and a rounding error ~1e-10 on O(1) values).
"""

import numpy as np
import pytest

from fricomp._c import ffi, lib

RTOL, ATOL, STEP = 1e-6, 1e-9, 1e-6


def make_nfn(terms=(3, 3, 2), seed=0, output_scale=1.7):
    rng = np.random.default_rng(seed)
    cfg = ffi.new("fc_nfn_config_t *", lib.fc_nfn_default_config(*terms))
    cfg.output_scale = output_scale
    cfg.input_scale[0], cfg.input_scale[1] = 0.8, 1.3
    rules = int(np.prod(terms))
    for k in range(rules):
        cfg.weight[k] = rng.uniform(-1, 1)
    for i in range(3):
        for j in range(terms[i]):
            cfg.centre[i][j] += rng.uniform(-0.2, 0.2)
            cfg.width[i][j] *= rng.uniform(0.7, 1.3)
    cfg.weight_limit, cfg.centre_limit, cfg.width_floor = 1e6, 1e6, 1e-6
    nfn = ffi.new("fc_nfn_t *")
    assert lib.fc_nfn_init(nfn, cfg) == lib.FC_OK
    return nfn, rules


def t2(nfn, x):
    tr = ffi.new("fc_nfn_trace_t *")
    return lib.fc_nfn_forward(nfn, x, tr), tr


def nfn_params(nfn, rules):
    """(label, getter, setter) for every learned parameter of the NFN."""
    out = [(f"w{k}", ("weight", k)) for k in range(rules)]
    for i in range(3):
        for j in range(nfn.cfg.terms[i]):
            out.append((f"m{i}{j}", ("centre", i, j)))
            out.append((f"s{i}{j}", ("width", i, j)))
    return out


def get(nfn, path):
    arr = getattr(nfn, path[0])
    return arr[path[1]] if len(path) == 2 else arr[path[1]][path[2]]


def put(nfn, path, value):
    arr = getattr(nfn, path[0])
    if len(path) == 2:
        arr[path[1]] = value
    else:
        arr[path[1]][path[2]] = value


def fd(nfn, path, x):
    p0 = get(nfn, path)
    put(nfn, path, p0 + STEP)
    up, _ = t2(nfn, x)
    put(nfn, path, p0 - STEP)
    down, _ = t2(nfn, x)
    put(nfn, path, p0)
    return (up - down) / (2 * STEP)


INPUTS = [(0.3, -0.4, 1.0), (-0.7, 0.9, -1.0), (0.05, 0.1, 0.0), (1.4, -1.2, 1.0)]


@pytest.mark.parametrize("terms", [(3, 3, 2), (2, 2, 2), (3, 3, 3), (5, 4, 1)], ids=str)
@pytest.mark.parametrize("x", INPUTS, ids=lambda x: "x=" + ",".join(map(str, x)))
def test_nfn_gradient_matches_finite_differences(terms, x):
    nfn, rules = make_nfn(terms)
    _, tr = t2(nfn, x)
    dw = ffi.new("fc_real_t[]", lib.FC_NFN_MAX_RULES)
    dm = ffi.new(f"fc_real_t[3][{lib.FC_NFN_MAX_TERMS}]")
    ds = ffi.new(f"fc_real_t[3][{lib.FC_NFN_MAX_TERMS}]")
    lib.fc_nfn_gradient(nfn, tr, dw, dm, ds)
    analytic = {"weight": lambda p: dw[p[1]], "centre": lambda p: dm[p[1]][p[2]], "width": lambda p: ds[p[1]][p[2]]}
    for label, path in nfn_params(nfn, rules):
        np.testing.assert_allclose(analytic[path[0]](path), fd(nfn, path, x), rtol=RTOL, atol=ATOL, err_msg=label)


@pytest.mark.parametrize("x", INPUTS, ids=lambda x: "x=" + ",".join(map(str, x)))
def test_nfn_learn_step_is_gradient_descent(x):
    """fc_nfn_learn moves each parameter by eta_p * g * dT2/dp (at the traced activations)."""
    nfn, rules = make_nfn()
    _, tr = t2(nfn, x)
    rates = {"weight": nfn.cfg.rate_weight, "centre": nfn.cfg.rate_centre, "width": nfn.cfg.rate_width}
    params = nfn_params(nfn, rules)
    before = {label: get(nfn, path) for label, path in params}
    grads = {label: fd(nfn, path, x) for label, path in params}
    g = 1e-3
    lib.fc_nfn_learn(nfn, tr, g)
    for label, path in params:
        step = (get(nfn, path) - before[label]) / (rates[path[0]] * g)
        np.testing.assert_allclose(step, grads[label], rtol=1e-5, atol=1e-8, err_msg=label)


def make_nni(use_bias, torque_scale=1.0, velocity_scale=1.0, seed=3):
    cfg = ffi.new("fc_nni_config_t *", lib.fc_nni_default_config())
    cfg.use_bias = use_bias
    cfg.torque_scale = torque_scale
    cfg.velocity_scale = velocity_scale
    cfg.seed = seed
    cfg.init_range = 0.8
    nni = ffi.new("fc_nni_t *")
    assert lib.fc_nni_init(nni, cfg) == lib.FC_OK
    if use_bias:
        for m in range(cfg.hidden):
            nni.b[m] = 0.1 * (m - 2)
        nni.bo = 0.05
    return nni


NNI_X = [(0.5, 0.4, 0.3, 0.2), (-1.2, 0.8, -0.9, 1.1), (2.0, 2.1, 1.5, 1.4)]


def nni_params(nni):
    h = nni.cfg.hidden
    out = [("w", m) for m in range(h)] + [("v", m, i) for m in range(h) for i in range(4)]
    if nni.cfg.use_bias:
        out += [("b", m) for m in range(h)] + [("bo",)]
    return out


def nni_get(nni, p):
    if p[0] == "bo":
        return nni.bo
    arr = getattr(nni, p[0])
    return arr[p[1]] if len(p) == 2 else arr[p[1]][p[2]]


def nni_put(nni, p, v):
    if p[0] == "bo":
        nni.bo = v
        return
    arr = getattr(nni, p[0])
    if len(p) == 2:
        arr[p[1]] = v
    else:
        arr[p[1]][p[2]] = v


@pytest.mark.parametrize("use_bias,ts,vs", [(0, 1.0, 1.0), (1, 2.0, 0.5)], ids=["paper-form", "bias+scaled"])
@pytest.mark.parametrize("x", NNI_X, ids=lambda x: "x=" + ",".join(map(str, x)))
def test_nni_learn_step_is_gradient_descent(use_bias, ts, vs, x):
    """fc_nni_learn (eqs. 5-6, corrected) moves each weight by eta * e~ * d(w-hat/s_w)/dp."""
    nni = make_nni(use_bias, ts, vs)
    params = nni_params(nni)
    grads = {}
    for p in params:
        p0 = nni_get(nni, p)
        nni_put(nni, p, p0 + STEP)
        up = lib.fc_nni_forward(nni, x)
        nni_put(nni, p, p0 - STEP)
        down = lib.fc_nni_forward(nni, x)
        nni_put(nni, p, p0)
        grads[p] = (up - down) / (2 * STEP) / vs
    y = lib.fc_nni_forward(nni, x)
    before = {p: nni_get(nni, p) for p in params}
    delta, rate = 1e-3, 0.015
    lib.fc_nni_learn(nni, y + vs * delta, rate)  # scaled error e~ = delta
    for p in params:
        np.testing.assert_allclose(
            (nni_get(nni, p) - before[p]) / (rate * delta), grads[p], rtol=1e-5, atol=1e-8, err_msg=str(p)
        )


@pytest.mark.parametrize("use_bias,ts,vs", [(0, 1.0, 1.0), (1, 2.0, 0.5)], ids=["paper-form", "bias+scaled"])
@pytest.mark.parametrize("x", NNI_X, ids=lambda x: "x=" + ",".join(map(str, x)))
def test_nni_input_jacobians(use_bias, ts, vs, x):
    nni = make_nni(use_bias, ts, vs)
    for i in range(4):
        xp, xm = list(x), list(x)
        xp[i] += STEP
        xm[i] -= STEP
        num = (lib.fc_nni_forward(nni, xp) - lib.fc_nni_forward(nni, xm)) / (2 * STEP)
        lib.fc_nni_forward(nni, x)
        np.testing.assert_allclose(lib.fc_nni_input_jacobian(nni, i), num, rtol=RTOL, atol=ATOL, err_msg=f"input {i}")
    np.testing.assert_allclose(lib.fc_nni_jacobian(nni), lib.fc_nni_input_jacobian(nni, 0))
