#include "fc_commission.h"
#include "fc_math.h"

#define FC_ARX_P0 FC_R(1000.0)                  /* initial covariance of the fit (scaled units): a vague prior */
#define FC_COMMISSION_SIGN_CHECK FC_R(0.5)      /* [s] period of the early sign check during the excitation */
#define FC_COMMISSION_RETUNE_CHECK FC_R(0.25)   /* [s] period of the retune's check during the excitation */
#define FC_COMMISSION_SAMPLES_MAX 1e15          /* 31 700 years at 1 MHz */
#define FC_RETUNE_STEP FC_R(0.7071067811865476) /* 1/sqrt(2): one step of the PI gains' retune */
#define FC_RETUNE_SCALE_MIN FC_R(0.249)         /* 1/sqrt(2)^4 = 1/4 is the last step */
/* a step must move the slowest mode inward by this fraction of (1 - retune_radius) at least: a mode
 * that a 1/sqrt(2) lower Kp moves by less is not the PI loop's (a cogging torque's, a resonance's) */
#define FC_RETUNE_MIN_MOVE FC_R(0.1)

fc_commission_config_t fc_commission_default_config(void)
{
    fc_commission_config_t c;
    c.enable = 0;
    c.excite_time = 10;
    c.excite_amplitude = FC_R(1.5);
    c.excite_hold = FC_R(0.5);
    c.excite_dither = 1;
    c.learn_time = 20;
    c.floor_fraction = FC_R(0.8);
    c.horizon_time = FC_R(0.02);
    c.gain_min = FC_R(1e-3);
    c.gain_max = FC_R(1e3);
    c.max_gain_uncertainty = FC_R(0.5);
    c.min_torque_std = FC_R(0.05);
    c.moving_velocity = FC_R(0.05);
    c.min_moving_fraction = FC_R(0.3);
    c.runaway_factor = 4;
    c.runaway_time = FC_R(0.1);
    c.retune_radius = FC_R(0.97);
    return c;
}

/* the stall check's "at rest": within a tenth of the moving speed (0.005 rad/s by default, 2.5 sigma of the
 * preset's noise); a shaft creeping at 0.045 rad/s under its level is moving (LuGre's presliding) */
#define FC_STALL_REST_FRACTION FC_R(0.1)

fc_plausibility_config_t fc_plausibility_default_config(void)
{
    fc_plausibility_config_t c;
    c.enable = 0;
    c.max_acceleration = INFINITY;
    c.accel_margin = 2;
    c.max_velocity = INFINITY;
    c.frozen_time = FC_R(0.05);
    c.frozen_torque_fraction = FC_R(0.2);
    c.sign_time = FC_R(0.2);
    c.sign_threshold = FC_R(-0.5);
    c.sign_velocity = FC_R(0.2);
    c.sign_torque_fraction = FC_R(0.1);
    c.hold_samples = 3;
    c.stand_in_time = FC_R(0.005);
    c.stall_factor = 3;
    c.stall_time = FC_R(0.01);
    c.residual_factor = 8;
    return c;
}

#define F(name, rule) FC_FIELD(FC_PATH_COMMISSION, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

/* Each check in the order that decides the status of a configuration with several faults. */
fc_status_t fc_commission_validate(const fc_commission_config_t *c, const char **field)
{
    if (field)
        *field = 0;
    if (!c)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(c->excite_time))
        return fc_reject(field, FIN("excite_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->excite_amplitude))
        return fc_reject(field, FIN("excite_amplitude"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->excite_hold))
        return fc_reject(field, FIN("excite_hold"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->excite_dither))
        return fc_reject(field, FIN("excite_dither"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->learn_time))
        return fc_reject(field, FIN("learn_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->floor_fraction))
        return fc_reject(field, FIN("floor_fraction"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->horizon_time))
        return fc_reject(field, FIN("horizon_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->gain_min))
        return fc_reject(field, FIN("gain_min"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->gain_max))
        return fc_reject(field, FIN("gain_max"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->max_gain_uncertainty))
        return fc_reject(field, FIN("max_gain_uncertainty"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->min_torque_std))
        return fc_reject(field, FIN("min_torque_std"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->moving_velocity))
        return fc_reject(field, FIN("moving_velocity"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->min_moving_fraction))
        return fc_reject(field, FIN("min_moving_fraction"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->runaway_factor))
        return fc_reject(field, FIN("runaway_factor"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->runaway_time))
        return fc_reject(field, FIN("runaway_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->retune_radius))
        return fc_reject(field, FIN("retune_radius"), FC_ERR_NONFINITE);
    /* upper bounds keep the sample counts within int64 at any period and the times meaningful */
    if (c->excite_time <= 0)
        return fc_reject(field, F("excite_time", "must be > 0"), FC_ERR_LIMIT);
    if (c->excite_time > (fc_real_t)FC_COMMISSION_TIME_MAX)
        return fc_reject(field, F("excite_time", "must be <= " FC_STR(FC_COMMISSION_TIME_MAX)), FC_ERR_LIMIT);
    if (c->excite_amplitude < 0)
        return fc_reject(field, F("excite_amplitude", "must be >= 0"), FC_ERR_LIMIT);
    if (c->excite_hold <= 0)
        return fc_reject(field, F("excite_hold", "must be > 0"), FC_ERR_LIMIT);
    if (c->excite_dither < 0)
        return fc_reject(field, F("excite_dither", "must be >= 0"), FC_ERR_LIMIT);
    if (c->learn_time < 0)
        return fc_reject(field, F("learn_time", "must be >= 0"), FC_ERR_LIMIT);
    if (c->learn_time > (fc_real_t)FC_COMMISSION_TIME_MAX)
        return fc_reject(field, F("learn_time", "must be <= " FC_STR(FC_COMMISSION_TIME_MAX)), FC_ERR_LIMIT);
    if (c->floor_fraction < 0)
        return fc_reject(field, F("floor_fraction", "must be >= 0"), FC_ERR_LIMIT);
    if (c->horizon_time <= 0)
        return fc_reject(field, F("horizon_time", "must be > 0"), FC_ERR_LIMIT);
    if (c->gain_min <= 0)
        return fc_reject(field, F("gain_min", "must be > 0"), FC_ERR_LIMIT);
    if (c->gain_max <= c->gain_min)
        return fc_reject(field, F("gain_max", "must be > gain_min"), FC_ERR_LIMIT);
    if (c->max_gain_uncertainty <= 0)
        return fc_reject(field, F("max_gain_uncertainty", "must be > 0"), FC_ERR_LIMIT);
    if (c->min_torque_std < 0)
        return fc_reject(field, F("min_torque_std", "must be >= 0"), FC_ERR_LIMIT);
    if (c->moving_velocity < 0)
        return fc_reject(field, F("moving_velocity", "must be >= 0"), FC_ERR_LIMIT);
    if (c->min_moving_fraction < 0)
        return fc_reject(field, F("min_moving_fraction", "must be >= 0"), FC_ERR_LIMIT);
    if (c->min_moving_fraction > 1)
        return fc_reject(field, F("min_moving_fraction", "must be <= 1"), FC_ERR_LIMIT);
    if (c->runaway_factor <= 0)
        return fc_reject(field, F("runaway_factor", "must be > 0"), FC_ERR_LIMIT);
    if (c->runaway_time <= 0)
        return fc_reject(field, F("runaway_time", "must be > 0"), FC_ERR_LIMIT);
    if (c->retune_radius < 0)
        return fc_reject(field, F("retune_radius", "must be >= 0"), FC_ERR_LIMIT);
    if (c->retune_radius >= 1)
        return fc_reject(field, F("retune_radius", "must be < 1"), FC_ERR_LIMIT);
    if (c->enable != 0 && c->enable != 1)
        return fc_reject(field, F("enable", "must be 0 or 1"), FC_ERR_LIMIT);
    return FC_OK;
}

#undef F
#define F(name, rule) FC_FIELD(FC_PATH_PLAUSIBILITY, name, rule)

fc_status_t fc_plausibility_validate(const fc_plausibility_config_t *c, const char **field)
{
    if (field)
        *field = 0;
    if (!c)
        return FC_ERR_NULL;
    if (isnan(c->max_acceleration))
        return fc_reject(field, F("max_acceleration", "must be a number > 0 (inf = none)"), FC_ERR_NONFINITE);
    if (isnan(c->max_velocity))
        return fc_reject(field, F("max_velocity", "must be a number > 0 (inf = none)"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->accel_margin))
        return fc_reject(field, FIN("accel_margin"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->frozen_time))
        return fc_reject(field, FIN("frozen_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->frozen_torque_fraction))
        return fc_reject(field, FIN("frozen_torque_fraction"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->sign_time))
        return fc_reject(field, FIN("sign_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->sign_threshold))
        return fc_reject(field, FIN("sign_threshold"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->sign_velocity))
        return fc_reject(field, FIN("sign_velocity"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->sign_torque_fraction))
        return fc_reject(field, FIN("sign_torque_fraction"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->stand_in_time))
        return fc_reject(field, FIN("stand_in_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->stall_factor))
        return fc_reject(field, FIN("stall_factor"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->stall_time))
        return fc_reject(field, FIN("stall_time"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->residual_factor))
        return fc_reject(field, FIN("residual_factor"), FC_ERR_NONFINITE);
    if (c->max_acceleration <= 0)
        return fc_reject(field, F("max_acceleration", "must be > 0"), FC_ERR_LIMIT);
    if (c->max_velocity <= 0)
        return fc_reject(field, F("max_velocity", "must be > 0"), FC_ERR_LIMIT);
    if (c->accel_margin < 1)
        return fc_reject(field, F("accel_margin", "must be >= 1"), FC_ERR_LIMIT);
    if (c->frozen_time <= 0)
        return fc_reject(field, F("frozen_time", "must be > 0"), FC_ERR_LIMIT);
    if (c->frozen_time > (fc_real_t)FC_COMMISSION_TIME_MAX)
        return fc_reject(field, F("frozen_time", "must be <= " FC_STR(FC_COMMISSION_TIME_MAX)), FC_ERR_LIMIT);
    if (c->frozen_torque_fraction <= 0)
        return fc_reject(field, F("frozen_torque_fraction", "must be > 0"), FC_ERR_LIMIT);
    if (c->sign_time <= 0)
        return fc_reject(field, F("sign_time", "must be > 0"), FC_ERR_LIMIT);
    if (c->sign_threshold <= -1)
        return fc_reject(field, F("sign_threshold", "must be > -1"), FC_ERR_LIMIT);
    if (c->sign_threshold >= 1)
        return fc_reject(field, F("sign_threshold", "must be < 1"), FC_ERR_LIMIT);
    if (c->sign_velocity < 0)
        return fc_reject(field, F("sign_velocity", "must be >= 0"), FC_ERR_LIMIT);
    if (c->sign_torque_fraction < 0)
        return fc_reject(field, F("sign_torque_fraction", "must be >= 0"), FC_ERR_LIMIT);
    if (c->sign_torque_fraction >= 1)
        return fc_reject(field, F("sign_torque_fraction", "must be < 1"), FC_ERR_LIMIT);
    if (c->stall_factor < 0)
        return fc_reject(field, F("stall_factor", "must be >= 0"), FC_ERR_LIMIT);
    if (c->stall_time <= 0)
        return fc_reject(field, F("stall_time", "must be > 0"), FC_ERR_LIMIT);
    if (c->stall_time > (fc_real_t)FC_COMMISSION_TIME_MAX)
        return fc_reject(field, F("stall_time", "must be <= " FC_STR(FC_COMMISSION_TIME_MAX)), FC_ERR_LIMIT);
    if (c->residual_factor < 0)
        return fc_reject(field, F("residual_factor", "must be >= 0"), FC_ERR_LIMIT);
    if (c->hold_samples < 0)
        return fc_reject(field, F("hold_samples", "must be >= 0"), FC_ERR_LIMIT);
    if (c->hold_samples > FC_PLAUSIBILITY_HOLD_MAX)
        return fc_reject(field, F("hold_samples", "must be <= " FC_STR(FC_PLAUSIBILITY_HOLD_MAX)), FC_ERR_LIMIT);
    if (c->stand_in_time < 0)
        return fc_reject(field, F("stand_in_time", "must be >= 0"), FC_ERR_LIMIT);
    if (c->stand_in_time > (fc_real_t)FC_PLAUSIBILITY_STAND_IN_MAX)
        return fc_reject(field, F("stand_in_time", "must be <= " FC_STR(FC_PLAUSIBILITY_STAND_IN_MAX)), FC_ERR_LIMIT);
    if (c->enable != 0 && c->enable != 1)
        return fc_reject(field, F("enable", "must be 0 or 1"), FC_ERR_LIMIT);
    return FC_OK;
}
#undef F
#undef FIN

/* Samples in `seconds`, at least 1 and at most FC_COMMISSION_SAMPLES_MAX: the
 * validators bound the times but not the period, and the conversion of a larger
 * double to int64 is undefined (the cap also keeps every sum of counts in range). */
static int64_t fc_samples(fc_real_t seconds, fc_real_t period)
{
#ifdef FC_USE_FLOAT
    /* The same count without double arithmetic, which a single-precision FPU does in software (the
     * excitation calls this every sample): n is a whole float; no float is 1e15, the least one above it
     * is 1000000054099968, so n >= 1e15 exactly when n >= that; and n goes to int64 in two 32-bit halves
     * (exact: n < 2^50), as a float-to-int64 conversion is a double-precision library routine there. */
    const float n = FC_FLOOR(seconds / period + FC_R(0.5));
    float high;
    if (!(n >= 1))
        return 1;
    if (n >= 1000000054099968.0f)
        return (int64_t)FC_COMMISSION_SAMPLES_MAX;
    high = FC_FLOOR(n * (1.0f / 4294967296.0f));
    return (int64_t)(uint32_t)high * 4294967296 + (int64_t)(uint32_t)(n - high * 4294967296.0f);
#else
    double n = FC_FLOOR(seconds / period + FC_R(0.5));
    if (!(n >= 1))
        return 1;
    return n >= FC_COMMISSION_SAMPLES_MAX ? (int64_t)FC_COMMISSION_SAMPLES_MAX : (int64_t)n;
#endif
}

void fc_commission_init(fc_commission_t *m, const fc_commission_config_t *cfg, const fc_plausibility_config_t *pcfg,
                        fc_real_t period, fc_real_t torque_limit, uint32_t seed)
{
    m->cfg = *cfg;
    m->pcfg = *pcfg;
    m->period = period;
    m->torque_limit = torque_limit;
    m->seed = seed;
    m->excite_samples = fc_samples(cfg->excite_time, period);
    m->learn_samples = cfg->learn_time > 0 ? fc_samples(cfg->learn_time, period) : 0;
    m->hold_samples = fc_samples(cfg->excite_hold, period);
    m->second_samples = fc_samples(1, period);
    m->runaway_samples = fc_samples(cfg->runaway_time, period);
    m->sign_check_samples = fc_samples(FC_COMMISSION_SIGN_CHECK, period);
    m->frozen_samples = fc_samples(pcfg->frozen_time, period);
    m->retune_samples = fc_samples(FC_COMMISSION_RETUNE_CHECK, period);
    m->stand_in_samples = pcfg->stand_in_time > 0 ? fc_samples(pcfg->stand_in_time, period) : 0;
    m->stall_samples = fc_samples(pcfg->stall_time, period);
    m->residual_samples = fc_samples(FC_PLAUSIBILITY_RESIDUAL_TIME, period);
    /* the fit runs in units where torque and velocity are O(1) (conditioning, float builds) */
    m->u_scale = FC_ISFINITE(torque_limit) ? torque_limit : FC_R(10.0);
    m->y_scale = cfg->excite_amplitude > FC_R(0.1) ? cfg->excite_amplitude : FC_R(0.1);
    fc_plausibility_restart(m);
    if (cfg->enable)
        fc_commission_start(m);
    else {
        fc_identification_t *id = &m->ident;
        m->phase = FC_PHASE_NONE;
        m->reason = FC_COMMISSION_OK;
        m->done = 0;
        id->valid = 0;
        id->gain = id->gain_std = id->one_step_gain = id->horizon_gain = id->nni_jacobian = NAN;
        id->torque_std = id->velocity_std = id->moving_fraction = id->residual_std = NAN;
        id->peak_lag = id->horizon = 0;
        id->max_velocity_step = INFINITY;
        id->loop_radius = id->retuned_radius = id->latency = id->lag = NAN;
        id->pi_scale = 1;
        id->retries = 0;
    }
}

static void fc_commission_begin_excitation(fc_commission_t *m)
{
    int32_t i, j;
    /* a stream apart from the dither's, from the same seed */
    fc_rng_seed(&m->level_rng, (uint64_t)m->seed ^ 0x5eed1e7e15ULL);
    m->block = -1;
    m->level = 0;
    m->done = 0;
    for (i = 0; i < FC_ARX_PARAMS; ++i) {
        m->theta[i] = 0;
        for (j = 0; j < FC_ARX_PARAMS; ++j)
            m->p[i][j] = i == j ? FC_ARX_P0 : 0;
    }
    for (i = 0; i < FC_ARX_TORQUE_LAGS; ++i)
        m->u_past[i] = 0;
    m->y_past[0] = m->y_past[1] = 0;
    m->history = 0;
    m->skip = 0;
    m->fit_n = m->stat_n = m->moving_n = m->runaway_n = m->runaway_total = m->implausible_total = m->jac_n = 0;
    m->runaway_signs = 0;
    m->saturated_total = m->saturated_flips = 0;
    m->saturated_sign = m->bang_windows = 0;
    m->res_sum2 = m->t_mean = m->t_m2 = m->w_mean = m->w_m2 = m->tw = m->jac_sum = 0;
    for (i = 0; i < FC_LAG_LAGS; ++i)
        m->dither_past[i] = 0;
    for (i = 0; i <= FC_LAG_LAGS; ++i)
        m->r_dw[i] = m->r_td[i] = 0;
    m->dw2 = m->d2 = m->w_prev = 0;
    m->lag_n = 0;
    m->lag_next = -1;
    m->lag_gg = 0;
    /* never read before fc_lag_begin and fc_lag_fit_next write them; zeroed so that an excitation started again
     * holds nothing of the last one */
    for (i = 0; i <= FC_LAG_LAGS; ++i)
        m->lag_g[i] = 0;
    for (i = 0; i <= FC_LAG_STEPS; ++i)
        m->lag_sse[i] = 0;
}

void fc_commission_start(fc_commission_t *m)
{
    fc_identification_t *id = &m->ident;
    m->phase = FC_PHASE_EXCITE;
    m->reason = FC_COMMISSION_OK;
    id->valid = 0;
    id->gain = id->gain_std = id->one_step_gain = id->horizon_gain = id->nni_jacobian = NAN;
    id->torque_std = id->velocity_std = id->moving_fraction = id->residual_std = NAN;
    id->peak_lag = id->horizon = 0;
    id->max_velocity_step = INFINITY;
    id->loop_radius = id->retuned_radius = id->latency = id->lag = NAN;
    id->pi_scale = 1;
    id->retries = 0;
    fc_commission_begin_excitation(m);
}

void fc_commission_restart(fc_commission_t *m)
{
    if (m->phase == FC_PHASE_EXCITE)
        fc_commission_begin_excitation(m);
    fc_plausibility_restart(m);
}

void fc_commission_skip(fc_commission_t *m)
{
    if (m->phase != FC_PHASE_NONE) {
        m->phase = FC_PHASE_COMPENSATE;
        m->reason = FC_COMMISSION_OK;
    }
}

fc_real_t fc_commission_reference(fc_commission_t *m)
{
    int64_t b = m->done / m->hold_samples;
    if (b != m->block) {
        m->block = b;
        m->level = m->cfg.excite_amplitude * (2 * fc_rng_uniform(&m->level_rng) - 1);
    }
    return m->level;
}

/* One recursive least-squares step (no forgetting) on the scaled regressor phi
 * and target z: v = P phi, K = v / (1 + phi' v), theta += K (z - phi' theta),
 * P -= v v' / (1 + phi' v) (a symmetric update). Returns the a-priori error. */
static fc_real_t fc_rls_update(fc_commission_t *m, const fc_real_t phi[FC_ARX_PARAMS], fc_real_t z)
{
    fc_real_t v[FC_ARX_PARAMS], denom = 1, pred = 0, err;
    int32_t i, j;
    for (i = 0; i < FC_ARX_PARAMS; ++i) {
        fc_real_t s = 0;
        for (j = 0; j < FC_ARX_PARAMS; ++j)
            s += m->p[i][j] * phi[j];
        v[i] = s;
        denom += phi[i] * s;
        pred += phi[i] * m->theta[i];
    }
    err = z - pred;
    for (i = 0; i < FC_ARX_PARAMS; ++i) {
        m->theta[i] += v[i] * err / denom;
        for (j = 0; j < FC_ARX_PARAMS; ++j)
            m->p[i][j] -= v[i] * v[j] / denom;
    }
    return err;
}

/* The impulse response of the fitted ARX, h(i) = a1 h(i-1) + a2 h(i-2) + b_i with
 * a1 = c1 + 1 + c2, a2 = -c2 (the difference form), its peak over the horizon and
 * the gradient of the peak with respect to theta, carried along by the same
 * recursion (dh/da1 = h(i-1) + a1 dh(i-1)/da1 + a2 dh(i-2)/da1, ...). Scaled units. */
static void fc_arx_response(const fc_commission_t *m, int32_t horizon, fc_real_t *peak, int32_t *peak_lag,
                            fc_real_t *one_step, fc_real_t *sum, fc_real_t grad[FC_ARX_PARAMS],
                            fc_real_t sum_grad[FC_ARX_PARAMS])
{
    const fc_real_t a1 = m->theta[0] + 1 + m->theta[1], a2 = -m->theta[1];
    fc_real_t h1 = 0, h2 = 0;           /* h(i-1), h(i-2) */
    fc_real_t s1[8] = {0}, s2[8] = {0}; /* d h / d (a1, a2, b1..b6) at i-1, i-2 */
    int32_t i, j;
    *peak = -INFINITY;
    *peak_lag = 0;
    *sum = 0;
    *one_step = 0;
    for (j = 0; j < FC_ARX_PARAMS; ++j)
        grad[j] = sum_grad[j] = 0;
    for (i = 1; i <= horizon; ++i) {
        fc_real_t h = a1 * h1 + a2 * h2 + (i <= FC_ARX_TORQUE_LAGS ? m->theta[1 + i] : 0);
        fc_real_t s[8];
        s[0] = h1 + a1 * s1[0] + a2 * s2[0];
        s[1] = h2 + a1 * s1[1] + a2 * s2[1];
        for (j = 2; j < 8; ++j)
            s[j] = a1 * s1[j] + a2 * s2[j] + (i == j - 1 ? 1 : 0);
        if (i == 1)
            *one_step = h;
        *sum += h;
        sum_grad[0] += s[0];
        sum_grad[1] += s[0] - s[1];
        for (j = 2; j < 8; ++j)
            sum_grad[j] += s[j];
        if (h > *peak) {
            *peak = h;
            *peak_lag = i;
            /* theta = (c1, c2, b1..b6, f, d): d/dc1 = d/da1, d/dc2 = d/da1 - d/da2 */
            grad[0] = s[0];
            grad[1] = s[0] - s[1];
            for (j = 2; j < 8; ++j)
                grad[j] = s[j];
        }
        h2 = h1;
        h1 = h;
        for (j = 0; j < 8; ++j) {
            s2[j] = s1[j];
            s1[j] = s[j];
        }
    }
}

/* The first i at which the impulse response h(i) reaches half its peak (the horizon if none does). */
static int32_t fc_arx_rise(const fc_commission_t *m, int32_t horizon, fc_real_t peak)
{
    const fc_real_t a1 = m->theta[0] + 1 + m->theta[1], a2 = -m->theta[1];
    fc_real_t h1 = 0, h2 = 0;
    int32_t i;
    for (i = 1; i <= horizon; ++i) {
        const fc_real_t h = a1 * h1 + a2 * h2 + (i <= FC_ARX_TORQUE_LAGS ? m->theta[1 + i] : 0);
        if (h >= FC_R(0.5) * peak)
            return i;
        h2 = h1;
        h1 = h;
    }
    return horizon;
}

static int32_t fc_commission_horizon(const fc_commission_t *m)
{
    int64_t horizon = fc_samples(m->cfg.horizon_time, m->period);
    /* at least the fit's own torque lags: at a slow rate horizon_time is a sample or two, and a
     * delay of a period or two then leaves the whole response beyond it (GAIN_SIGN on a good plant) */
    if (horizon < FC_ARX_TORQUE_LAGS)
        horizon = FC_ARX_TORQUE_LAGS;
    return horizon > FC_COMMISSION_HORIZON_MAX ? FC_COMMISSION_HORIZON_MAX : (int32_t)horizon;
}

/* g' P g: the variance factor of a linearised function of theta with gradient g */
static fc_real_t fc_quadratic(const fc_commission_t *m, const fc_real_t g[FC_ARX_PARAMS])
{
    fc_real_t q = 0;
    int32_t i, j;
    for (i = 0; i < FC_ARX_PARAMS; ++i)
        for (j = 0; j < FC_ARX_PARAMS; ++j)
            q += g[i] * m->p[i][j] * g[j];
    return q > 0 ? q : 0;
}

/* The residual variance of the fit so far (scaled units); NAN before enough samples. */
static fc_real_t fc_commission_residual_var(const fc_commission_t *m)
{
    return m->fit_n > FC_ARX_PARAMS ? m->res_sum2 / (fc_real_t)(m->fit_n - FC_ARX_PARAMS) : NAN;
}

#define FC_LAG_DELAYS 5         /* delays of 0..4 periods between the dither and the lag */
#define FC_LAG_SELECT FC_R(2.0) /* a longer lag must fit better by more than this x one increment's variance */
/* the fit's window: the delay and this many samples after it. The lag shows in the rise; the decay after it is
 * the shaft's under friction (stops and reversals erase a pulse's effect, about linearly, not exponentially), off
 * every model of the grid, and fitted over all 16 lags it traded the lag for the decay's shape: up to 2.75 ms of
 * lag found on lagless plants (bench/lag_fit.py; docs/learning.md, tenth round) */
#define FC_LAG_WINDOW 10
#define FC_LAG_MIN_SAMPLES 1000
#define FC_LAG_SUBSTEPS 8  /* of a period, in the model's response */
#define FC_LAG_SIMULATED 3 /* periods of it simulated: the pulse and the mean's first period after it */

/* Ends the dither's correlations: the open-loop response g(1..FC_LAG_LAGS) they give (fc_commission_lag), or
 * lag_gg = NAN when there is none to fit (too few samples, a non-finite sum). */
static void fc_lag_begin(fc_commission_t *m)
{
    fc_real_t a[FC_LAG_LAGS + 1], gg = 0;
    int32_t i, j;
    m->lag_next = 0;
    m->lag_g[0] = a[0] = 0;
    if (m->lag_n < FC_LAG_MIN_SAMPLES || !(m->r_td[0] > 0) || !(m->d2 > 0)) {
        m->lag_gg = NAN;
        return;
    }
    for (i = 1; i <= FC_LAG_LAGS; ++i) {
        fc_real_t r = m->r_dw[i];
        for (j = 1; j < i; ++j)
            r -= a[j] * m->r_td[i - j];
        a[i] = r / m->r_td[0];
        m->lag_g[i] = m->lag_g[i - 1] + a[i];
        gg += m->lag_g[i] * m->lag_g[i];
    }
    m->lag_gg = FC_ISFINITE(gg) ? gg : NAN;
}

/* The best residual of the grid's next lag, tau = lag_next / 4 periods, over the decays, the delays and the two
 * readings (fc_commission_lag). */
static void fc_lag_fit_next(fc_commission_t *m)
{
    /* the mechanical decay rates tried [1/s]: B / J of the family and beyond */
    static const fc_real_t decay[] = {0,  8,   16,  24,  32,  40,  50,  60,  70,  80,
                                      95, 110, 125, 140, 160, 180, 205, 235, 270, 320};
    const fc_real_t hs = FC_R(1.0) / (fc_real_t)FC_LAG_SUBSTEPS; /* the model's substep [periods] */
    const int32_t t = m->lag_next++;
    const fc_real_t tau = (fc_real_t)t / FC_R(4.0); /* [periods] */
    const fc_real_t ph = t > 0 ? FC_EXP(-hs / tau) : 0, pp = t > 0 ? FC_EXP(-FC_R(1.0) / tau) : 0;
    const fc_real_t *g = m->lag_g;
    fc_real_t best = INFINITY, gg[FC_LAG_LAGS + 1];
    int32_t i, q, d;
    gg[0] = 0; /* gg[n]: sum of g(i)^2 over i = 1..n, the window's total */
    for (i = 1; i <= FC_LAG_LAGS; ++i)
        gg[i] = gg[i - 1] + g[i] * g[i];
    for (q = 0; q < (int32_t)(sizeof decay / sizeof decay[0]); ++q) {
        const fc_real_t qh = FC_EXP(-decay[q] * m->period * hs), qp = FC_EXP(-decay[q] * m->period);
        /* h[0]: the velocity at each period's end, h[1]: its mean over the period; ta the lagged torque,
         * w the velocity, th its integral (units of the pulse and the period; G takes the scale) */
        fc_real_t h[2][FC_LAG_LAGS + 1], ta = 0, w = 0, th = 0, th_prev = 0;
        int32_t v, s;
        h[0][0] = h[1][0] = 0;
        for (i = 1; i <= FC_LAG_LAGS; ++i) {
            const fc_real_t u = i == 1 ? FC_R(1.0) : FC_R(0.0);
            if (i > FC_LAG_SIMULATED) {
                /* after the pulse both are sums of p^i and q^i (p, q the lag's and the decay's poles over a
                 * period), whose recursion this is (also for p = q) */
                for (v = 0; v < 2; ++v)
                    h[v][i] = (pp + qp) * h[v][i - 1] - pp * qp * h[v][i - 2];
                continue;
            }
            for (s = 0; s < FC_LAG_SUBSTEPS; ++s) {
                /* the lagged torque's integral over the substep is exact for the held input; the decay
                 * over a substep (at most 0.04 at 1 kHz) is taken by the trapezoid */
                const fc_real_t area = u * hs + (ta - u) * tau * (1 - ph);
                const fc_real_t w_new = w * qh + area * (1 + qh) / 2;
                ta = u + (ta - u) * ph;
                th += hs * (w + w_new) / 2;
                w = w_new;
            }
            h[0][i] = w;
            h[1][i] = th - th_prev;
            th_prev = th;
        }
        for (v = 0; v < 2; ++v)
            for (d = 0; d < FC_LAG_DELAYS; ++d) {
                const int32_t n = d + FC_LAG_WINDOW < FC_LAG_LAGS ? d + FC_LAG_WINDOW : FC_LAG_LAGS;
                fc_real_t hg = 0, hh = 0, sse;
                for (i = 1 + d; i <= n; ++i) {
                    hg += h[v][i - d] * g[i];
                    hh += h[v][i - d] * h[v][i - d];
                }
                if (!(hh > 0))
                    continue;
                sse = gg[n] - hg * hg / hh; /* the residual of the least-squares G over the window */
                if (sse < best)
                    best = sse;
            }
    }
    m->lag_sse[t] = best;
}

/* The actuator lag [s] the dither shows. Deconvolving its correlations gives the open-loop velocity response
 * g(i) to a torque impulse, i = 1..FC_LAG_LAGS (E[dw(k) d(k-i)] = sum_j a(j) E[T(k-j) d(k-i)], a the increments
 * of g, causal: a forward substitution). The ARX fit's own response is biased on a coarse encoder (the PI feeds
 * its quantisation noise back into the regressors); this one is not, only noisier. Then a grid fit of
 * g(i) = G h(i - delay), h the continuous plant's response to a one-period torque pulse (the zero-order hold)
 * through a lag tau and a mechanical decay, read at the period's end (an instantaneous reading) or as the
 * period's mean (an encoder's count difference). The shortest lag whose best fit is within FC_LAG_SELECT x the
 * variance of one increment's estimate of the best of all is the answer: no lag unless the data show one.
 * (A discrete lag's response, h(1) = 1 - p with p = exp(-Ts / tau), rises sooner than the held torque's
 * through the same tau, h(1) = 1 - (tau / Ts) (1 - p); fitted with it, the best lag came out 1-1.9 x too long,
 * and a threshold on the whole response's variance, large enough to hide that, found none through a 2^14 or
 * 2^15 encoder: docs/learning.md, ninth round.) 0 = none shown, or too few samples. */
static fc_real_t fc_commission_lag(fc_commission_t *m)
{
    fc_real_t best_sse = INFINITY, noise;
    int32_t t;
    if (m->lag_next < 0)
        fc_lag_begin(m);
    if (!FC_ISFINITE(m->lag_gg))
        return 0;
    while (m->lag_next <= FC_LAG_STEPS) /* what the last samples of an excitation cut short left */
        fc_lag_fit_next(m);
    for (t = 0; t <= FC_LAG_STEPS; ++t)
        if (m->lag_sse[t] < best_sse)
            best_sse = m->lag_sse[t];
    /* each increment a(i) is estimated with a variance of about mean(dw^2) / sum(d^2) */
    noise = FC_LAG_SELECT * (m->dw2 / (fc_real_t)m->lag_n) / m->d2;
    for (t = 0; t <= FC_LAG_STEPS; ++t)
        if (m->lag_sse[t] <= best_sse + noise)
            return (fc_real_t)t / FC_R(4.0) * m->period;
    return 0;
}

/* Whether the torque did work on the shaft over the excitation: sum T w above FC_SIGN_CORRELATION x its bound
 * sqrt(sum T^2 sum w^2). The fitted response's second opinion before a wiring fault is named. The fit regresses on a
 * speed that the PI feeds back into the torque, and through a coarse encoder that feedback of the quantisation noise
 * biased it to a significantly negative response on a heavy plant wired the right way round (J x 8.6 through a
 * 2^14 encoder; docs/learning.md); there the torque's work was +0.70 of its bound. Torque wired the wrong way round
 * drives the shaft against itself: -0.68 or below on every reversed plant tried (heavy, damped, lagged, delayed,
 * coarsely read), as for a passive plant the torque it gets, not the one commanded, does the work. */
#define FC_SIGN_CORRELATION FC_R(0.1)
static int32_t fc_torque_drives_shaft(const fc_commission_t *m)
{
    const fc_real_t n = (fc_real_t)m->stat_n, tt = m->t_m2 + n * m->t_mean * m->t_mean,
                    ww = m->w_m2 + n * m->w_mean * m->w_mean;
    return m->tw > FC_SIGN_CORRELATION * FC_SQRT(tt * ww);
}

static fc_commission_reason_t fc_commission_evaluate(fc_commission_t *m)
{
    fc_identification_t *id = &m->ident;
    const fc_commission_config_t *c = &m->cfg;
    fc_real_t peak, one, sum, grad[FC_ARX_PARAMS], sum_grad[FC_ARX_PARAMS], var, res_var,
        unit = m->y_scale / m->u_scale;
    int32_t lag, horizon = fc_commission_horizon(m);
    id->horizon = horizon;
    id->torque_std = m->stat_n > 1 ? FC_SQRT(m->t_m2 / (fc_real_t)(m->stat_n - 1)) : 0;
    id->velocity_std = m->stat_n > 1 ? FC_SQRT(m->w_m2 / (fc_real_t)(m->stat_n - 1)) : 0;
    id->moving_fraction = m->stat_n > 0 ? (fc_real_t)m->moving_n / (fc_real_t)m->stat_n : 0;
    id->nni_jacobian = m->jac_n > 0 ? m->jac_sum / (fc_real_t)m->jac_n : NAN;
    res_var = fc_commission_residual_var(m);
    id->residual_std = FC_SQRT(res_var) * m->y_scale;
    fc_arx_response(m, horizon, &peak, &lag, &one, &sum, grad, sum_grad);
    var = fc_quadratic(m, grad);
    id->gain = peak * unit;
    id->peak_lag = lag;
    id->latency = (fc_real_t)fc_arx_rise(m, horizon, peak) * m->period;
    id->lag = fc_commission_lag(m);
    id->one_step_gain = one * unit;
    id->horizon_gain = sum * unit;
    id->gain_std = FC_SQRT(var * res_var) * unit;
    /* most samples unusable: beyond the run-away speed (in bursts shorter than runaway_time), or
     * flagged by the plausibility checks (a frozen or garbage measurement) */
    if (2 * m->stat_n < m->done)
        return m->implausible_total > m->runaway_total ? FC_COMMISSION_IMPLAUSIBLE : FC_COMMISSION_RUNAWAY;
    /* too short an excitation to fit (no residual yet) is too little excitation, not a non-finite fit */
    if (!(id->torque_std >= c->min_torque_std) || m->stat_n < 2 || m->fit_n <= FC_ARX_PARAMS)
        return FC_COMMISSION_NO_EXCITATION;
    if (!(id->moving_fraction >= c->min_moving_fraction))
        return FC_COMMISSION_NOT_MOVING;
    if (!FC_ISFINITE(id->gain) || !FC_ISFINITE(id->horizon_gain) || !FC_ISFINITE(id->gain_std) ||
        !FC_ISFINITE(id->residual_std) || !FC_ISFINITE(id->nni_jacobian))
        return FC_COMMISSION_NONFINITE;
    if (!(id->gain > 0) || !(id->horizon_gain > 0))
        /* a shaft that followed the torque is not wired the wrong way round: the fit is what failed */
        return fc_torque_drives_shaft(m) ? FC_COMMISSION_GAIN_UNCERTAIN : FC_COMMISSION_GAIN_SIGN;
    if (id->horizon_gain < c->gain_min || id->horizon_gain > c->gain_max)
        return FC_COMMISSION_GAIN_RANGE;
    if (id->gain_std > c->max_gain_uncertainty * id->gain)
        return FC_COMMISSION_GAIN_UNCERTAIN;
    /* the largest velocity change one sample can show: the torque swinging over its
     * whole range through the peak response, with a margin, plus measurement noise */
    id->max_velocity_step = m->pcfg.accel_margin * 2 * m->torque_limit * id->gain + 10 * id->residual_std;
    if (FC_ISFINITE(m->pcfg.max_acceleration))
        id->max_velocity_step = m->pcfg.max_acceleration * m->period;
    return FC_COMMISSION_OK;
}

static void fc_commission_finish(fc_commission_t *m, fc_commission_reason_t reason)
{
    m->reason = reason;
    if (reason == FC_COMMISSION_OK) {
        m->ident.valid = 1;
        m->phase = m->learn_samples > 0 ? FC_PHASE_LEARN : FC_PHASE_COMPENSATE;
    } else {
        m->ident.valid = 0;
        m->phase = FC_PHASE_FAILED;
    }
}

/* The excitation starts again from scratch a retune step lower (return 2), or, the steps spent, fails RUNAWAY
 * (return 1): the PI loop oscillates. */
static int32_t fc_commission_retry(fc_commission_t *m, int32_t restart)
{
    if (restart) {
        m->ident.pi_scale *= FC_RETUNE_STEP;
        ++m->ident.retries;
        fc_commission_begin_excitation(m);
        return 2;
    }
    fc_commission_evaluate(m);
    fc_commission_finish(m, FC_COMMISSION_RUNAWAY);
    return 1;
}

/* another retune step is left (a drive's auto-tune tries again with gentler gains rather than give up) */
static int32_t fc_commission_can_retry(const fc_commission_t *m)
{
    return m->cfg.retune_radius > 0 && m->ident.pi_scale * FC_RETUNE_STEP >= FC_RETUNE_SCALE_MIN;
}

/* the run-away speed: the excitation gives up beyond it, and leaves what is beyond it out of the fit */
static fc_real_t fc_commission_runaway_speed(const fc_commission_config_t *c)
{
    return c->runaway_factor * (c->excite_amplitude + c->moving_velocity);
}

int32_t fc_commission_record(fc_commission_t *m, fc_real_t measured, fc_real_t torque, fc_real_t loop_torque,
                             fc_real_t dither, fc_real_t nni_jacobian)
{
    const fc_commission_config_t *c = &m->cfg;
    fc_real_t runaway = fc_commission_runaway_speed(c);
    int32_t i, usable;
    ++m->done;
    if (FC_ISFINITE(m->torque_limit) && FC_FABS(loop_torque) >= m->torque_limit) {
        const int32_t sign = loop_torque > 0 ? 1 : -1;
        ++m->saturated_total;
        if (m->saturated_sign == -sign)
            ++m->saturated_flips;
        m->saturated_sign = sign;
    }
    if (fc_commission_retune_due(m)) {
        /* T1 banging from one torque limit to the other within the run-away speed: the PI loop oscillates (a
         * light shaft whose gain is too high for the rate, Kp Ts / J above 2), which the fit may not see (the
         * torque follows sgn(w), the Coulomb term's regressor) and the run-away speed never catches; retried
         * with gentler gains as a run-away both ways is, when it banged through two windows and the retune
         * between them did not step (fc_commission_retune resets the count when it does) */
        const int64_t window = m->retune_samples;
        const int32_t banging = 4 * m->saturated_total > window &&
                                m->saturated_flips * m->second_samples >= FC_COMMISSION_BANG_RATE * window;
        m->bang_windows = banging ? m->bang_windows + 1 : 0;
        m->saturated_total = m->saturated_flips = 0;
        if (m->bang_windows >= 2)
            return fc_commission_retry(m, fc_commission_can_retry(m));
    }
    if (FC_FABS(measured) > runaway) {
        int32_t restart;
        ++m->runaway_total;
        m->runaway_signs |= measured > 0 ? 1u : 2u;
        /* both ways: the PI loop oscillates (an inverted torque runs away one way) */
        restart = m->runaway_signs == 3u && fc_commission_can_retry(m);
        /* beyond the run-away speed for runaway_time on end, or (in bursts) for a quarter of the
         * time after the first second; an oscillation that can be retried is retried as soon as
         * it holds a quarter of twice runaway_time, not after a second banging between the torque
         * limits at each step of the gains */
        if (++m->runaway_n >= m->runaway_samples ||
            (m->done >= (restart ? 2 * m->runaway_samples : m->second_samples) && 4 * m->runaway_total > m->done))
            return fc_commission_retry(m, restart);
    } else
        m->runaway_n = 0;
    /* a sample the plausibility checks flagged, or beyond the run-away speed, and
     * the lags that hold it afterwards, stay out of the fit and the statistics */
    usable = !(m->plaus.flags || FC_FABS(measured) > runaway);
    if (m->plaus.flags) {
        ++m->implausible_total;
        /* a reading frozen for long while the command moves: the excitation would go on driving the
         * motor blind (the real shaft may be at the torque limit's speed); no fit can come of it */
        if ((m->plaus.flags & FC_FAULT_FROZEN_MEASUREMENT) &&
            m->plaus.frozen_count >= FC_COMMISSION_FROZEN_FACTOR * m->frozen_samples) {
            fc_commission_evaluate(m);
            fc_commission_finish(m, FC_COMMISSION_IMPLAUSIBLE);
            return 1;
        }
    }
    if (!usable)
        m->skip = FC_ARX_TORQUE_LAGS + 2;
    else if (m->skip > 0)
        --m->skip;
    if (usable && m->skip == 0) {
        /* the fit has settled: after 1 s, or the second half of a shorter excitation */
        const int32_t settled =
            m->done > (m->excite_samples / 2 < m->second_samples ? m->excite_samples / 2 : m->second_samples);
        fc_real_t d;
        ++m->stat_n;
        /* Welford's running mean and sum of squared deviations */
        d = torque - m->t_mean;
        m->t_mean += d / (fc_real_t)m->stat_n;
        m->t_m2 += d * (torque - m->t_mean);
        m->tw += torque * measured;
        d = measured - m->w_mean;
        m->w_mean += d / (fc_real_t)m->stat_n;
        m->w_m2 += d * (measured - m->w_mean);
        if (FC_FABS(measured) > c->moving_velocity)
            ++m->moving_n;
        if (m->done > m->excite_samples - m->excite_samples / 5 && FC_ISFINITE(nni_jacobian)) {
            m->jac_sum += nni_jacobian;
            ++m->jac_n;
        }
        if (m->history >= FC_ARX_TORQUE_LAGS + 1) {
            fc_real_t phi[FC_ARX_PARAMS], y = measured / m->y_scale, err;
            phi[0] = m->y_past[0];
            phi[1] = m->y_past[0] - m->y_past[1];
            for (i = 0; i < FC_ARX_TORQUE_LAGS; ++i)
                phi[2 + i] = m->u_past[i];
            phi[8] = fc_sgn(m->y_past[0]);
            phi[9] = 1;
            err = fc_rls_update(m, phi, y - m->y_past[0]);
            /* the residual once the fit has settled */
            if (settled) {
                m->res_sum2 += err * err;
                ++m->fit_n;
            }
        }
        /* the dither's correlations, over the same settled samples (and the same gaps) as the residual: what it
         * drew is independent of everything before it, so E[dw(k) d(k-i)] and E[T(k) d(k-i)] carry the open-loop
         * response however the PI feeds the sensor's noise back into T (fc_commission_lag) */
        if (m->history >= FC_ARX_TORQUE_LAGS + 1 && m->lag_next < 0 && settled) {
            const fc_real_t dw = measured - m->w_prev;
            m->r_td[0] += torque * dither;
            for (i = 0; i < FC_LAG_LAGS; ++i) {
                m->r_dw[1 + i] += dw * m->dither_past[i];
                m->r_td[1 + i] += torque * m->dither_past[i];
            }
            m->dw2 += dw * dw;
            m->d2 += dither * dither;
            ++m->lag_n;
        }
    }
    /* shift the histories (every sample, so the lags stay aligned in time) */
    for (i = FC_LAG_LAGS - 1; i > 0; --i)
        m->dither_past[i] = m->dither_past[i - 1];
    m->dither_past[0] = FC_ISFINITE(dither) ? dither : 0;
    m->w_prev = measured;
    for (i = FC_ARX_TORQUE_LAGS - 1; i > 0; --i)
        m->u_past[i] = m->u_past[i - 1];
    m->u_past[0] = torque / m->u_scale;
    m->y_past[1] = m->y_past[0];
    m->y_past[0] = measured / m->y_scale;
    if (usable) {
        if (m->history < FC_ARX_TORQUE_LAGS + 1)
            ++m->history;
    } else
        m->history = 0;
    /* the fit of the lag, one lag of its grid a sample over the excitation's last FC_LAG_STEPS + 2 samples:
     * all at once it made the sample that ends the excitation about 15 x longer (docs/firmware.md) */
    if (m->done >= m->excite_samples - (FC_LAG_STEPS + 2)) {
        if (m->lag_next < 0)
            fc_lag_begin(m);
        else if (m->lag_next <= FC_LAG_STEPS && FC_ISFINITE(m->lag_gg))
            fc_lag_fit_next(m);
    }
    if (m->done >= m->excite_samples) {
        fc_commission_finish(m, fc_commission_evaluate(m));
        return 1;
    }
    /* Every FC_COMMISSION_SIGN_CHECK s from then on: a response that is already
     * negative beyond three standard errors (torque wired the wrong way round, but
     * too weak or too damped to run away) stops the excitation at once. */
    if (m->done >= m->sign_check_samples && m->done % m->sign_check_samples == 0) {
        fc_real_t peak, one, sum, grad[FC_ARX_PARAMS], sum_grad[FC_ARX_PARAMS], res_var = fc_commission_residual_var(m);
        int32_t lag;
        fc_arx_response(m, fc_commission_horizon(m), &peak, &lag, &one, &sum, grad, sum_grad);
        if (FC_ISFINITE(res_var) && sum + 3 * FC_SQRT(fc_quadratic(m, sum_grad) * res_var) < 0 &&
            !fc_torque_drives_shaft(m)) {
            fc_commission_evaluate(m);
            fc_commission_finish(m, FC_COMMISSION_GAIN_SIGN);
            return 1;
        }
    }
    return 0;
}

#define FC_LOOP_SAMPLES 300 /* power iteration: 150 samples to settle on the slowest mode, 150 to measure it */

fc_real_t fc_commission_loop_radius(const fc_commission_t *m, fc_real_t kp)
{
    /* the difference form in scaled units: dy(k+1) = c1 y(k) + c2 (y(k) - y(k-1)) + sum b_i u(k+1-i),
     * u(k) = -kp (y_scale / u_scale) y(k); the state (y(k), y(k-1), u(k-1..k-6)) is renormalised
     * every sample and the logarithms of the factors summed over the second half */
    const fc_real_t c1 = m->theta[0], c2 = m->theta[1], g = kp * m->y_scale / m->u_scale;
    fc_real_t y0 = 1, y1 = 0, u[FC_ARX_TORQUE_LAGS] = {0}, growth = 0;
    int32_t k, i;
    for (k = 0; k < FC_LOOP_SAMPLES; ++k) {
        fc_real_t dy, s;
        for (i = FC_ARX_TORQUE_LAGS - 1; i > 0; --i)
            u[i] = u[i - 1];
        u[0] = -g * y0;
        dy = c1 * y0 + c2 * (y0 - y1);
        for (i = 0; i < FC_ARX_TORQUE_LAGS; ++i)
            dy += m->theta[2 + i] * u[i];
        y1 = y0;
        y0 += dy;
        s = FC_FABS(y0) > FC_FABS(y1) ? FC_FABS(y0) : FC_FABS(y1);
        for (i = 0; i < FC_ARX_TORQUE_LAGS; ++i)
            if (FC_FABS(u[i]) > s)
                s = FC_FABS(u[i]);
        if (!FC_ISFINITE(s))
            return INFINITY;
        if (s == 0)
            return 0;
        y0 /= s;
        y1 /= s;
        for (i = 0; i < FC_ARX_TORQUE_LAGS; ++i)
            u[i] /= s;
        if (k >= FC_LOOP_SAMPLES / 2)
            growth += FC_LOG(s);
    }
    return FC_EXP(growth / (fc_real_t)(FC_LOOP_SAMPLES - FC_LOOP_SAMPLES / 2));
}

int32_t fc_commission_retune_due(const fc_commission_t *m)
{
    /* a loop banging between the torque limits shows in the fit within a quarter of a second; waiting
     * for the first second (as the sign check does) kept it saturated for a second or more */
    const int64_t every = m->retune_samples;
    return m->phase == FC_PHASE_EXCITE && m->done >= every && m->done % every == 0;
}

fc_real_t fc_commission_retune(fc_commission_t *m, fc_real_t kp, int32_t final)
{
    fc_identification_t *id = &m->ident;
    const fc_real_t step = FC_RETUNE_STEP;
    /* during the excitation only a loop the fit shows growing (an early fit with little torque
     * information reads as the open loop, whose slowest pole is just inside 1) */
    fc_real_t scale = 1, r, limit = final ? m->cfg.retune_radius : 1;
    if (m->cfg.retune_radius <= 0)
        return 1;
    r = fc_commission_loop_radius(m, kp);
    if (final)
        id->loop_radius = id->pi_scale == 1 ? r : fc_commission_loop_radius(m, kp / id->pi_scale);
    id->retuned_radius = r;
    while (r > limit && id->pi_scale * scale * step >= FC_RETUNE_SCALE_MIN) {
        /* only a step that brings the slowest mode inward: a loop that is slow rather than close to
         * oscillating (a heavy inertia: a real pole near 1) gets slower still with a lower Kp */
        fc_real_t lower = fc_commission_loop_radius(m, scale * step * kp);
        if (!(lower < r - FC_RETUNE_MIN_MOVE * (1 - m->cfg.retune_radius)))
            break;
        scale *= step;
        r = lower;
        if (!final)
            break; /* one step per check: the next check sees the loop with it */
    }
    id->pi_scale *= scale;
    id->retuned_radius = r;
    if (scale < 1)
        m->bang_windows = 0; /* the gains just moved: the next window shows whether that calmed the loop */
    return scale;
}

int32_t fc_commission_tick(fc_commission_t *m)
{
    if (m->phase != FC_PHASE_LEARN)
        return 0;
    if (++m->done >= m->excite_samples + m->learn_samples) {
        m->phase = FC_PHASE_COMPENSATE;
        return 1;
    }
    return 0;
}

void fc_plausibility_restart(fc_commission_t *m)
{
    fc_plausibility_t *p = &m->plaus;
    p->have_last = 0;
    p->last_velocity = 0;
    p->since_last = 0;
    p->frozen_count = 0;
    p->frozen_value = p->frozen_torque0 = p->frozen_torque_dev = 0;
    p->sign_avg = 1;
    p->suspend = p->withhold = 0;
    p->stood_in = 0;
    p->clean = 0;
    p->flags = 0;
    p->still = p->stalled = p->moving = 0;
    p->break_candidate = 0;
    p->break_way = 0;
    p->stick_torque[0] = p->stick_torque[1] = 0;
    p->break_torque[0] = p->break_torque[1] = 0;
    p->residual_ms = 0;
    p->residual_n = 0;
    p->torque_prev = p->torque_swing = 0;
    p->swing_latency = NAN; /* NaN != any latency: the decay is computed on the first check */
    p->swing_decay = 0;
}

uint32_t fc_plausibility_check(fc_commission_t *m, fc_real_t *measured, fc_real_t last_torque, fc_real_t predicted,
                               fc_real_t gain, fc_real_t latency)
{
    const fc_plausibility_config_t *c = &m->pcfg;
    fc_plausibility_t *p = &m->plaus;
    uint32_t f = 0;
    int32_t stood_in = 0;
    const fc_real_t w = *measured;
    fc_real_t step = m->ident.max_velocity_step, residual = NAN;
    if (!c->enable)
        return 0;
    if (!FC_ISFINITE(w)) {
        /* a reading that did not come (NaN, inf): the last plausible one stands in for a few samples, as a
         * drive holds its last good value, so that a dropout of a sample or two does not cut the torque;
         * never during the excitation, whose every sample must be measured (it pauses instead) */
        if (m->phase == FC_PHASE_EXCITE || !p->have_last || p->stood_in >= m->stand_in_samples)
            return FC_FAULT_NONFINITE_INPUT;
        ++p->stood_in;
        p->clean = 0;
        if (p->since_last < 1000000000)
            ++p->since_last;
        *measured = p->last_velocity;
        p->suspend = c->hold_samples + 1;
        if (p->withhold > 0)
            --p->withhold;
        p->flags = FC_FAULT_NONFINITE_INPUT;
        return FC_FAULT_NONFINITE_INPUT;
    }
    if (!FC_ISFINITE(step) && FC_ISFINITE(c->max_acceleration))
        step = c->max_acceleration * m->period;
    /* speed and acceleration: against the last plausible reading, allowing the
     * largest change the torque could have produced in the samples since */
    if (FC_FABS(w) > c->max_velocity)
        f |= FC_FAULT_IMPLAUSIBLE_VELOCITY;
    if (p->have_last && FC_ISFINITE(step) && FC_FABS(w - p->last_velocity) > (fc_real_t)p->since_last * step)
        f |= FC_FAULT_IMPLAUSIBLE_ACCELERATION;
    /* a sudden stop: the acceleration bound allows the torque's whole range, so a moving shaft that reads 0 (a
     * dropout that is not NaN) passes it from 1 rad/s on the paper's motor. A reading at rest where the NNI's
     * one-step prediction is not is checked against what the prediction misses on a healthy reading: its usual
     * residual plus what it does not model, friction up to the breakaway torque and torque changes older than its
     * regressors. Only a stop: a reading that leaves rest may be the true speed coming back after a dropout the
     * model, predicting from the readings it was given, came to follow, and must not be stood in for by them.
     * The regressors are what the controller went on (stand-ins, or readings believed after stand_in_time), so
     * the bound does not grow with the samples since the last plausible reading. */
    if (c->residual_factor > 0 && m->phase != FC_PHASE_EXCITE && m->phase != FC_PHASE_FAILED) {
        const fc_real_t brk = p->break_torque[0] > p->break_torque[1] ? p->break_torque[0] : p->break_torque[1];
        const fc_real_t r = w - predicted;
        if (latency != p->swing_latency) { /* exp once per identified latency, not per sample */
            p->swing_latency = latency;
            p->swing_decay = FC_EXP(-m->period / (latency > m->period ? latency : m->period));
        }
        p->torque_swing = p->torque_swing * p->swing_decay + FC_FABS(last_torque - p->torque_prev);
        if (p->residual_n >= m->residual_samples && brk > 0 && FC_ISFINITE(r) && gain > 0 && FC_ISFINITE(gain)) {
            const fc_real_t tight =
                c->residual_factor * FC_SQRT(p->residual_ms) + c->accel_margin * gain * (2 * brk + p->torque_swing);
            if (FC_FABS(w) <= FC_STALL_REST_FRACTION * m->cfg.moving_velocity && FC_FABS(r) > tight)
                f |= FC_FAULT_IMPLAUSIBLE_ACCELERATION;
        }
        residual = r;
    }
    p->torque_prev = last_torque;
    if (f == 0 || !p->have_last) {
        if (f == 0) {
            p->last_velocity = w;
            p->have_last = 1;
            /* the stand-ins' budget refills after as long a run of plausible readings as it lasts: a dropout
             * longer than it, believed (and so, to the model, plausible) before the true reading came back,
             * must not have that return stood in for by the dropout's value */
            if (p->clean < m->stand_in_samples)
                ++p->clean;
            if (p->clean >= m->stand_in_samples)
                p->stood_in = 0;
        }
        p->since_last = 1;
    } else {
        if (p->since_last < 1000000000)
            ++p->since_last;
        /* a spike of the encoder's count or of the link would reach the PI's proportional term at once
         * (a sample at the torque limit): the last plausible reading stands in for it; a run of them
         * longer than stand_in_time is believed (a real shock the bound did not foresee) */
        p->clean = 0;
        if (p->stood_in < m->stand_in_samples) {
            ++p->stood_in;
            *measured = p->last_velocity;
            stood_in = 1;
        }
    }
    /* frozen: the identical non-zero reading while the command moved */
    if (w != 0 && w == p->frozen_value) {
        fc_real_t dev = FC_FABS(last_torque - p->frozen_torque0);
        if (p->frozen_count < FC_COMMISSION_FROZEN_FACTOR * m->frozen_samples)
            ++p->frozen_count;
        if (dev > p->frozen_torque_dev)
            p->frozen_torque_dev = dev;
        if (p->frozen_count >= m->frozen_samples && p->frozen_torque_dev >= c->frozen_torque_fraction * m->torque_limit)
            f |= FC_FAULT_FROZEN_MEASUREMENT;
    } else {
        p->frozen_value = w;
        p->frozen_count = 0;
        p->frozen_torque0 = last_torque;
        p->frozen_torque_dev = 0;
    }
    /* stalled: at rest under a torque well beyond the breakaway torques the shaft has shown that way, for
     * stall_time; friction holds a shaft up to its breakaway torque, so what holds it beyond is the sensor (a
     * dropout reading 0, on which the rest teaching pumped the level to its limit in 10-40 ms) or a locked
     * rotor. A breakaway torque is the largest the shaft stood under, in readings nothing doubted, through a
     * stick of stall_time or more that ended in stall_time of readings moving that way before the next stick
     * (not the spring-back of LuGre's bristles, not the end of a fault). */
    if (c->stall_factor > 0 && m->phase != FC_PHASE_EXCITE && m->phase != FC_PHASE_FAILED) {
        const int32_t still = FC_FABS(w) <= FC_STALL_REST_FRACTION * m->cfg.moving_velocity, way = last_torque > 0;
        const int32_t latched = p->stalled > m->stall_samples;
        fc_real_t bound;
        if (still) {
            if (p->still == 0)
                p->stick_torque[0] = p->stick_torque[1] = 0;
            if (f == 0 && p->suspend == 0 && FC_FABS(last_torque) > p->stick_torque[way])
                p->stick_torque[way] = FC_FABS(last_torque);
            if ((int64_t)p->still + 1 >= m->stall_samples)
                p->break_candidate = 0; /* a new stick: the last one's departure did not become motion */
        } else if (f != 0 || (p->break_candidate > 0 && (w > 0) != p->break_way))
            p->break_candidate = 0; /* doubted, or going back: a spring-back */
        else if (p->still >= m->stall_samples) {
            p->break_way = w > 0; /* left rest after a stick: a candidate until it has moved that way */
            p->break_candidate = p->stick_torque[p->break_way];
            p->moving = 0;
        }
        /* stall_time of readings that way, not necessarily in a row: a coarse encoder reads 0 between counts */
        if (p->break_candidate > 0 && !still && (p->moving += p->moving < INT32_MAX) >= m->stall_samples) {
            if (p->break_candidate > p->break_torque[p->break_way])
                p->break_torque[p->break_way] = p->break_candidate;
            p->break_candidate = 0;
        }
        p->still = still ? p->still + (p->still < INT32_MAX) : 0;
        /* once flagged, it lasts while the reading stays near rest (within moving_velocity: a locked rotor's noise)
         * under more than the breakaway torque (T2, withheld, is no longer in the torque) */
        bound = latched ? p->break_torque[way] : c->stall_factor * p->break_torque[way];
        if ((latched ? FC_FABS(w) <= m->cfg.moving_velocity : still) && p->break_torque[way] > 0 &&
            FC_FABS(last_torque) > bound)
            p->stalled += p->stalled < INT32_MAX;
        else
            p->stalled = 0;
        if (p->stalled > m->stall_samples)
            f |= FC_FAULT_FROZEN_MEASUREMENT;
    }
    /* sign: with a positive gain a large torque and the speed it holds agree in
     * sign, except briefly while reversing; a running average tells them apart */
    if (m->phase != FC_PHASE_EXCITE && m->phase != FC_PHASE_FAILED && FC_FABS(w) > c->sign_velocity &&
        FC_FABS(last_torque) > c->sign_torque_fraction * m->torque_limit && !(f & FC_FAULT_IMPLAUSIBLE_ACCELERATION)) {
        fc_real_t alpha = m->period / c->sign_time;
        p->sign_avg += (alpha < 1 ? alpha : 1) * (fc_sgn(w) * fc_sgn(last_torque) - p->sign_avg);
    }
    if (p->sign_avg < c->sign_threshold)
        f |= FC_FAULT_SIGN_INCONSISTENT;
    /* the residual's RMS learns from readings nothing doubted, whose regressors nothing doubted either */
    if (f == 0 && p->suspend == 0 && FC_ISFINITE(residual)) {
        if (p->residual_n < m->residual_samples)
            ++p->residual_n;
        p->residual_ms += (residual * residual - p->residual_ms) / (fc_real_t)p->residual_n;
    }
    /* learning waits until the NNI's regressors are clear of the sample; T2 is withheld only when the
     * controller acts on a reading it doubts (a stand-in is the last plausible one) */
    if (f)
        p->suspend = c->hold_samples + 1;
    else if (p->suspend > 0)
        --p->suspend;
    if (f && !(stood_in && (f & ~(uint32_t)(FC_FAULT_IMPLAUSIBLE_ACCELERATION | FC_FAULT_IMPLAUSIBLE_VELOCITY)) == 0))
        p->withhold = c->hold_samples + 1;
    else if (p->withhold > 0)
        --p->withhold;
    p->flags = f;
    return f;
}

int32_t fc_commission_suspended(const fc_commission_t *m)
{
    return m->plaus.suspend > 0;
}

int32_t fc_commission_unusable(const fc_commission_t *m, fc_real_t measured)
{
    return m->phase == FC_PHASE_EXCITE && (m->skip > 0 || !(FC_FABS(measured) <= fc_commission_runaway_speed(&m->cfg)));
}

int32_t fc_commission_withheld(const fc_commission_t *m)
{
    return m->plaus.withhold > 0;
}

fc_real_t fc_commission_progress(const fc_commission_t *m)
{
    int64_t total = m->excite_samples + m->learn_samples;
    if (m->phase == FC_PHASE_NONE)
        return 0;
    if (m->phase == FC_PHASE_COMPENSATE || m->phase == FC_PHASE_FAILED)
        return 1;
    return (fc_real_t)m->done / (fc_real_t)total;
}

fc_real_t fc_commission_time_left(const fc_commission_t *m)
{
    if (m->phase != FC_PHASE_EXCITE && m->phase != FC_PHASE_LEARN)
        return 0;
    return (fc_real_t)(m->excite_samples + m->learn_samples - m->done) * m->period;
}

const char *fc_phase_name(fc_phase_t phase)
{
    switch (phase) {
    case FC_PHASE_NONE:
        return "FC_PHASE_NONE";
    case FC_PHASE_EXCITE:
        return "FC_PHASE_EXCITE";
    case FC_PHASE_LEARN:
        return "FC_PHASE_LEARN";
    case FC_PHASE_COMPENSATE:
        return "FC_PHASE_COMPENSATE";
    case FC_PHASE_FAILED:
        return "FC_PHASE_FAILED";
    }
    return "FC_PHASE_UNKNOWN";
}

const char *fc_commission_reason_name(fc_commission_reason_t reason)
{
    switch (reason) {
    case FC_COMMISSION_OK:
        return "FC_COMMISSION_OK";
    case FC_COMMISSION_NO_EXCITATION:
        return "FC_COMMISSION_NO_EXCITATION";
    case FC_COMMISSION_NOT_MOVING:
        return "FC_COMMISSION_NOT_MOVING";
    case FC_COMMISSION_RUNAWAY:
        return "FC_COMMISSION_RUNAWAY";
    case FC_COMMISSION_NONFINITE:
        return "FC_COMMISSION_NONFINITE";
    case FC_COMMISSION_GAIN_SIGN:
        return "FC_COMMISSION_GAIN_SIGN";
    case FC_COMMISSION_GAIN_RANGE:
        return "FC_COMMISSION_GAIN_RANGE";
    case FC_COMMISSION_GAIN_UNCERTAIN:
        return "FC_COMMISSION_GAIN_UNCERTAIN";
    case FC_COMMISSION_IMPLAUSIBLE:
        return "FC_COMMISSION_IMPLAUSIBLE";
    }
    return "FC_COMMISSION_UNKNOWN";
}
