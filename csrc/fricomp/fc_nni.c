#include "fc_nni.h"
#include "fc_math.h"

/* tanh(x) = 1 - 2 / (exp(2x) + 1): one exp and one division, about three times
 * cheaper than the C library's tanh on x86-64 glibc (bench/bench_step.py) and
 * exact to a few ulp in absolute terms, which is what the network needs; the
 * limits are right too (exp overflows to inf -> 1, underflows to 0 -> -1). */
static fc_real_t fc_fast_tanh(fc_real_t x)
{
    return FC_R(1.0) - FC_R(2.0) / (FC_EXP(FC_R(2.0) * x) + FC_R(1.0));
}

fc_nni_config_t fc_nni_default_config(void)
{
    fc_nni_config_t cfg;
    cfg.hidden = 5;
    cfg.rate = FC_R(0.015);
    cfg.use_bias = 0;
    cfg.torque_scale = 1;
    cfg.velocity_scale = 1;
    cfg.init_range = FC_R(0.5);
    cfg.seed = 1;
    return cfg;
}

#define F(name, rule) FC_FIELD(FC_PATH_NNI, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

fc_status_t fc_nni_validate(const fc_nni_config_t *cfg, const char **field)
{
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(cfg->rate))
        return fc_reject(field, FIN("rate"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->torque_scale))
        return fc_reject(field, FIN("torque_scale"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->velocity_scale))
        return fc_reject(field, FIN("velocity_scale"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->init_range))
        return fc_reject(field, FIN("init_range"), FC_ERR_NONFINITE);
    if (cfg->hidden < 1)
        return fc_reject(field, F("hidden", "must be >= 1"), FC_ERR_SIZE);
    if (cfg->hidden > FC_NNI_MAX_HIDDEN)
        return fc_reject(field, F("hidden", "must be <= " FC_STR(FC_NNI_MAX_HIDDEN)), FC_ERR_SIZE);
    if (cfg->rate < 0)
        return fc_reject(field, F("rate", "must be >= 0"), FC_ERR_RATE);
    if (cfg->torque_scale <= 0)
        return fc_reject(field, F("torque_scale", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->velocity_scale <= 0)
        return fc_reject(field, F("velocity_scale", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->init_range < 0)
        return fc_reject(field, F("init_range", "must be >= 0"), FC_ERR_LIMIT);
    return FC_OK;
}

fc_status_t fc_nni_init(fc_nni_t *nni, const fc_nni_config_t *cfg)
{
    fc_status_t st;
    if (!nni || !cfg)
        return FC_ERR_NULL;
    st = fc_nni_validate(cfg, 0);
    if (st != FC_OK)
        return st;
    nni->cfg = *cfg;
    /* the step multiplies by these instead of dividing by the scales */
    nni->inv_scale[0] = nni->inv_scale[1] = FC_R(1.0) / cfg->torque_scale;
    nni->inv_scale[2] = nni->inv_scale[3] = FC_R(1.0) / cfg->velocity_scale;
    fc_nni_reset(nni);
    return FC_OK;
}

void fc_nni_reset(fc_nni_t *nni)
{
    fc_rng_t rng;
    int32_t m, l;
    fc_rng_seed(&rng, nni->cfg.seed);
    for (m = 0; m < FC_NNI_MAX_HIDDEN; ++m) {
        for (l = 0; l < FC_NNI_INPUTS; ++l)
            nni->v[m][l] = 0;
        nni->w[m] = 0;
        nni->b[m] = 0;
        nni->h[m] = 0;
    }
    for (m = 0; m < nni->cfg.hidden; ++m) {
        for (l = 0; l < FC_NNI_INPUTS; ++l)
            nni->v[m][l] = nni->cfg.init_range * (2 * fc_rng_uniform(&rng) - 1);
        nni->w[m] = nni->cfg.init_range * (2 * fc_rng_uniform(&rng) - 1);
    }
    nni->bo = 0;
    for (l = 0; l < FC_NNI_INPUTS; ++l)
        nni->x[l] = 0;
    nni->output = 0;
}

fc_real_t fc_nni_forward(fc_nni_t *nni, const fc_real_t inputs[FC_NNI_INPUTS])
{
    fc_real_t y = nni->bo;
    int32_t m;
    nni->x[0] = inputs[0] * nni->inv_scale[0];
    nni->x[1] = inputs[1] * nni->inv_scale[1];
    nni->x[2] = inputs[2] * nni->inv_scale[2];
    nni->x[3] = inputs[3] * nni->inv_scale[3];
    for (m = 0; m < nni->cfg.hidden; ++m) {
        /* h_m = tanh(sum_l v_lm x_l + b_m)   (eq. 3) */
        fc_real_t net = nni->b[m] + nni->v[m][0] * nni->x[0] + nni->v[m][1] * nni->x[1] + nni->v[m][2] * nni->x[2] +
                        nni->v[m][3] * nni->x[3];
        nni->h[m] = fc_fast_tanh(net);
        y += nni->w[m] * nni->h[m];
    }
    nni->output = y * nni->cfg.velocity_scale;
    return nni->output;
}

fc_real_t fc_nni_input_jacobian(const fc_nni_t *nni, int32_t input)
{
    /* d w-hat / d u_l = (s_w / s_l) sum_m w_m (1 - h_m^2) v_lm */
    fc_real_t j = 0;
    int32_t m;
    for (m = 0; m < nni->cfg.hidden; ++m)
        j += nni->w[m] * (FC_R(1.0) - nni->h[m] * nni->h[m]) * nni->v[m][input];
    return j * nni->cfg.velocity_scale * nni->inv_scale[input];
}

fc_real_t fc_nni_jacobian(const fc_nni_t *nni)
{
    return fc_nni_input_jacobian(nni, 0);
}

void fc_nni_learn(fc_nni_t *nni, fc_real_t target, fc_real_t rate)
{
    /* error in scaled units: e~ = (w(k) - w-hat(k)) / s_w   (eq. 4) */
    fc_real_t e = (target - nni->output) * nni->inv_scale[2];
    fc_real_t g = rate * e;
    int32_t m, l;
    for (m = 0; m < nni->cfg.hidden; ++m) {
        /* eq. (6), corrected: v_lm += eta e x_l (1 - h_m^2) w_m, with the w_m before its own update */
        fc_real_t delta = g * nni->w[m] * (FC_R(1.0) - nni->h[m] * nni->h[m]);
        for (l = 0; l < FC_NNI_INPUTS; ++l)
            nni->v[m][l] += delta * nni->x[l];
        if (nni->cfg.use_bias)
            nni->b[m] += delta;
        /* eq. (5): w_m += eta e h_m */
        nni->w[m] += g * nni->h[m];
    }
    if (nni->cfg.use_bias)
        nni->bo += g;
}

int fc_nni_is_finite(const fc_nni_t *nni)
{
    int32_t m, l;
    fc_real_t sum = nni->bo;
    /* a sum of products is non-finite iff some term is (or overflows): one test instead of 31 */
    for (m = 0; m < nni->cfg.hidden; ++m) {
        sum += nni->w[m] + nni->b[m];
        for (l = 0; l < FC_NNI_INPUTS; ++l)
            sum += nni->v[m][l];
    }
    return FC_ISFINITE(sum) ? 1 : 0;
}
