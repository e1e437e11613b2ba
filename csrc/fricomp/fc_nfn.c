#include "fc_nfn.h"
#include "fc_math.h"

/* Memberships below exp(-cutoff) are set to exactly 0. Learned widths can shrink
 * towards the floor, and then far terms give memberships whose products (the rule
 * activations, products of three factors) can be subnormal numbers, which cost
 * tens to hundreds of cycles per operation on x86 instead of a few. With each
 * factor >= exp(-cutoff), every product of three is normal or exactly 0, and
 * nothing of a size the network could use is lost. */
#ifdef FC_USE_FLOAT
#define FC_MU_CUTOFF FC_R(27.0) /* exp(-27) = 1.9e-12; its cube is above FLT_MIN */
#else
#define FC_MU_CUTOFF FC_R(230.0) /* exp(-230) = 1.3e-100; its cube is above DBL_MIN */
#endif

fc_nfn_config_t fc_nfn_default_config(int32_t terms0, int32_t terms1, int32_t terms2)
{
    fc_nfn_config_t cfg;
    int32_t i, j, t[FC_NFN_INPUTS];
    t[0] = terms0;
    t[1] = terms1;
    t[2] = terms2;
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        cfg.terms[i] = t[i];
        cfg.input_scale[i] = 1;
        for (j = 0; j < FC_NFN_MAX_TERMS; ++j) {
            if (t[i] > 1) {
                /* evenly on [-1, 1]; width = spacing, so neighbours cross at exp(-1/4) */
                fc_real_t spacing = FC_R(2.0) / (fc_real_t)(t[i] - 1);
                cfg.centre[i][j] = -1 + spacing * (fc_real_t)j;
                cfg.width[i][j] = spacing;
            } else {
                cfg.centre[i][j] = 0;
                cfg.width[i][j] = 1;
            }
        }
    }
    for (j = 0; j < FC_NFN_MAX_RULES; ++j)
        cfg.weight[j] = 0;
    cfg.output_scale = 1;
    cfg.rate_weight = FC_R(0.015);
    cfg.rate_centre = FC_R(0.01);
    cfg.rate_width = FC_R(0.012);
    cfg.width_floor = FC_R(0.05);
    cfg.weight_limit = 100;
    cfg.centre_limit = 3;
    return cfg;
}

#define F(name, rule) FC_FIELD(FC_PATH_NFN, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

/* The checks run in the order that decides the status of a configuration with several faults;
 * a member compared with an invalid bound names the bound. */
fc_status_t fc_nfn_validate(const fc_nfn_config_t *cfg, const char **field)
{
    int32_t i, j, rules = 1;
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        if (cfg->terms[i] < 1)
            return fc_reject(field, F("terms", "must be >= 1"), FC_ERR_SIZE);
        if (cfg->terms[i] > FC_NFN_MAX_TERMS)
            return fc_reject(field, F("terms", "must be <= " FC_STR(FC_NFN_MAX_TERMS)), FC_ERR_SIZE);
        rules *= cfg->terms[i];
    }
    if (!FC_ISFINITE(cfg->output_scale))
        return fc_reject(field, FIN("output_scale"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->rate_weight))
        return fc_reject(field, FIN("rate_weight"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->rate_centre))
        return fc_reject(field, FIN("rate_centre"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->rate_width))
        return fc_reject(field, FIN("rate_width"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->width_floor))
        return fc_reject(field, FIN("width_floor"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->weight_limit))
        return fc_reject(field, FIN("weight_limit"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->centre_limit))
        return fc_reject(field, FIN("centre_limit"), FC_ERR_NONFINITE);
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        if (!FC_ISFINITE(cfg->input_scale[i]))
            return fc_reject(field, FIN("input_scale"), FC_ERR_NONFINITE);
        if (cfg->input_scale[i] <= 0)
            return fc_reject(field, F("input_scale", "must be > 0"), FC_ERR_LIMIT);
        for (j = 0; j < cfg->terms[i]; ++j) {
            if (!FC_ISFINITE(cfg->centre[i][j]))
                return fc_reject(field, FIN("centre"), FC_ERR_NONFINITE);
            if (!FC_ISFINITE(cfg->width[i][j]))
                return fc_reject(field, FIN("width"), FC_ERR_NONFINITE);
            /* width == floor is valid: the learning projection clamps the widths to the floor */
            if (cfg->width[i][j] < cfg->width_floor)
                return fc_reject(field,
                                 cfg->width_floor > 0 ? F("width", "must be >= width_floor")
                                                      : F("width_floor", "must be > 0"),
                                 FC_ERR_LIMIT);
            if (FC_FABS(cfg->centre[i][j]) > cfg->centre_limit)
                return fc_reject(field,
                                 cfg->centre_limit > 0 ? F("centre", "must be within +-centre_limit")
                                                       : F("centre_limit", "must be > 0"),
                                 FC_ERR_LIMIT);
        }
    }
    for (j = 0; j < rules; ++j) {
        if (!FC_ISFINITE(cfg->weight[j]))
            return fc_reject(field, FIN("weight"), FC_ERR_NONFINITE);
        if (FC_FABS(cfg->weight[j]) > cfg->weight_limit)
            return fc_reject(field,
                             cfg->weight_limit > 0 ? F("weight", "must be within +-weight_limit")
                                                   : F("weight_limit", "must be > 0"),
                             FC_ERR_LIMIT);
    }
    if (cfg->rate_weight < 0)
        return fc_reject(field, F("rate_weight", "must be >= 0"), FC_ERR_RATE);
    if (cfg->rate_centre < 0)
        return fc_reject(field, F("rate_centre", "must be >= 0"), FC_ERR_RATE);
    if (cfg->rate_width < 0)
        return fc_reject(field, F("rate_width", "must be >= 0"), FC_ERR_RATE);
    if (cfg->output_scale <= 0)
        return fc_reject(field, F("output_scale", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->width_floor <= 0)
        return fc_reject(field, F("width_floor", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->weight_limit <= 0)
        return fc_reject(field, F("weight_limit", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->centre_limit <= 0)
        return fc_reject(field, F("centre_limit", "must be > 0"), FC_ERR_LIMIT);
    return FC_OK;
}

fc_status_t fc_nfn_init(fc_nfn_t *nfn, const fc_nfn_config_t *cfg)
{
    int32_t i, rules = 1;
    fc_status_t st;
    if (!nfn || !cfg)
        return FC_ERR_NULL;
    st = fc_nfn_validate(cfg, 0);
    if (st != FC_OK)
        return st;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        rules *= cfg->terms[i];
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        nfn->cfg.terms[i] = cfg->terms[i];
        nfn->cfg.input_scale[i] = cfg->input_scale[i];
        nfn->inv_input_scale[i] = FC_R(1.0) / cfg->input_scale[i];
    }
    nfn->cfg.output_scale = cfg->output_scale;
    nfn->cfg.rate_weight = cfg->rate_weight;
    nfn->cfg.rate_centre = cfg->rate_centre;
    nfn->cfg.rate_width = cfg->rate_width;
    nfn->cfg.width_floor = cfg->width_floor;
    nfn->cfg.weight_limit = cfg->weight_limit;
    nfn->cfg.centre_limit = cfg->centre_limit;
    nfn->rules = rules;
    fc_nfn_reset(nfn, cfg);
    return FC_OK;
}

void fc_nfn_reset(fc_nfn_t *nfn, const fc_nfn_config_t *cfg)
{
    int32_t i, j;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        for (j = 0; j < FC_NFN_MAX_TERMS; ++j) {
            nfn->centre[i][j] = cfg->centre[i][j];
            nfn->width[i][j] = cfg->width[i][j];
        }
    for (j = 0; j < FC_NFN_MAX_RULES; ++j)
        nfn->weight[j] = j < nfn->rules ? cfg->weight[j] : 0;
}

fc_real_t fc_nfn_forward(const fc_nfn_t *nfn, const fc_real_t inputs[FC_NFN_INPUTS], fc_nfn_trace_t *tr)
{
    const int32_t n0 = nfn->cfg.terms[0], n1 = nfn->cfg.terms[1], n2 = nfn->cfg.terms[2];
    int32_t i, j, j0, j1, j2, k = 0;
    fc_real_t sum = 0;
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        tr->x[i] = inputs[i] * nfn->inv_input_scale[i];
        for (j = 0; j < nfn->cfg.terms[i]; ++j) {
            /* mu_ij = exp(-(x_i - m_ij)^2 / sigma_ij^2) */
            fc_real_t inv = FC_R(1.0) / nfn->width[i][j];
            fc_real_t d = (tr->x[i] - nfn->centre[i][j]) * inv;
            tr->inv_width[i][j] = inv;
            tr->mu[i][j] = d * d < FC_MU_CUTOFF ? FC_EXP(-d * d) : 0;
        }
    }
    /* phi_k = prod_i mu_{i, j_i(k)},  T2 = s_o sum_k w_k phi_k   (eq. 8, w_jk = 1) */
    for (j2 = 0; j2 < n2; ++j2)
        for (j1 = 0; j1 < n1; ++j1) {
            fc_real_t p12 = tr->mu[2][j2] * tr->mu[1][j1];
            for (j0 = 0; j0 < n0; ++j0, ++k) {
                tr->phi[k] = p12 * tr->mu[0][j0];
                sum += nfn->weight[k] * tr->phi[k];
            }
        }
    tr->output = nfn->cfg.output_scale * sum;
    return tr->output;
}

/* A_ij = sum over the rules that use term j of input i of w_k phi_k */
static void fc_nfn_rule_sums(const fc_nfn_t *nfn, const fc_nfn_trace_t *tr,
                             fc_real_t a[FC_NFN_INPUTS][FC_NFN_MAX_TERMS])
{
    const int32_t n0 = nfn->cfg.terms[0], n1 = nfn->cfg.terms[1], n2 = nfn->cfg.terms[2];
    int32_t i, j, j0, j1, j2, k = 0;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        for (j = 0; j < FC_NFN_MAX_TERMS; ++j)
            a[i][j] = 0;
    for (j2 = 0; j2 < n2; ++j2)
        for (j1 = 0; j1 < n1; ++j1)
            for (j0 = 0; j0 < n0; ++j0, ++k) {
                fc_real_t wp = nfn->weight[k] * tr->phi[k];
                a[0][j0] += wp;
                a[1][j1] += wp;
                a[2][j2] += wp;
            }
}

void fc_nfn_gradient(const fc_nfn_t *nfn, const fc_nfn_trace_t *tr, fc_real_t d_weight[FC_NFN_MAX_RULES],
                     fc_real_t d_centre[FC_NFN_INPUTS][FC_NFN_MAX_TERMS],
                     fc_real_t d_width[FC_NFN_INPUTS][FC_NFN_MAX_TERMS])
{
    fc_real_t a[FC_NFN_INPUTS][FC_NFN_MAX_TERMS];
    const fc_real_t so = nfn->cfg.output_scale;
    int32_t i, j, k;
    fc_nfn_rule_sums(nfn, tr, a);
    for (k = 0; k < FC_NFN_MAX_RULES; ++k)
        d_weight[k] = k < nfn->rules ? so * tr->phi[k] : 0;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        for (j = 0; j < FC_NFN_MAX_TERMS; ++j) {
            if (j < nfn->cfg.terms[i]) {
                fc_real_t s = nfn->width[i][j], d = tr->x[i] - nfn->centre[i][j];
                /* dT2/dm = s_o A 2 (x - m) / s^2 ;  dT2/dsigma = s_o A 2 (x - m)^2 / s^3 */
                d_centre[i][j] = so * a[i][j] * 2 * d / (s * s);
                d_width[i][j] = so * a[i][j] * 2 * d * d / (s * s * s);
            } else {
                d_centre[i][j] = 0;
                d_width[i][j] = 0;
            }
        }
}

void fc_nfn_learn(fc_nfn_t *nfn, const fc_nfn_trace_t *tr, fc_real_t g)
{
    const fc_nfn_settings_t *c = &nfn->cfg;
    const int32_t n0 = c->terms[0], n1 = c->terms[1], n2 = c->terms[2];
    const fc_real_t so = c->output_scale;
    const fc_real_t gm = c->rate_centre * g * so * 2, gs = c->rate_width * g * so * 2, gw = c->rate_weight * g * so;
    fc_real_t a[FC_NFN_INPUTS][FC_NFN_MAX_TERMS] = {{0}};
    int32_t i, j, j0, j1, j2, k = 0;
    /* one pass over the rules: the sums A_ij use each weight before it moves, then
     * w_k += eta_c g s_o phi_k with the projection |w_k| <= limit */
    for (j2 = 0; j2 < n2; ++j2)
        for (j1 = 0; j1 < n1; ++j1)
            for (j0 = 0; j0 < n0; ++j0, ++k) {
                fc_real_t wp = nfn->weight[k] * tr->phi[k];
                a[0][j0] += wp;
                a[1][j1] += wp;
                a[2][j2] += wp;
                nfn->weight[k] = fc_clamp(nfn->weight[k] + gw * tr->phi[k], -c->weight_limit, c->weight_limit);
            }
    if (c->rate_centre > 0 || c->rate_width > 0) {
        for (i = 0; i < FC_NFN_INPUTS; ++i)
            for (j = 0; j < c->terms[i]; ++j) {
                /* the trace's 1/sigma is that of the current widths: nothing moved them since */
                fc_real_t inv = tr->inv_width[i][j], d = tr->x[i] - nfn->centre[i][j];
                fc_real_t q = a[i][j] * d * inv * inv;
                fc_real_t s = nfn->width[i][j] + gs * q * d * inv;
                nfn->centre[i][j] = fc_clamp(nfn->centre[i][j] + gm * q, -c->centre_limit, c->centre_limit);
                nfn->width[i][j] = s > c->width_floor ? s : c->width_floor;
            }
    }
}

int fc_nfn_is_finite(const fc_nfn_t *nfn)
{
    fc_real_t sum = 0;
    int32_t i, j, k;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        for (j = 0; j < nfn->cfg.terms[i]; ++j)
            sum += nfn->centre[i][j] + nfn->width[i][j];
    for (k = 0; k < nfn->rules; ++k)
        sum += nfn->weight[k];
    return FC_ISFINITE(sum) ? 1 : 0;
}
