#include "fc_controller.h"
#include "fc_math.h"

#define FC_CONTROLLER_IS_BASELINE(kind)                                                                                \
    ((kind) == FC_CONTROLLER_COULOMB_FF || (kind) == FC_CONTROLLER_LUGRE_OBSERVER ||                                   \
     (kind) == FC_CONTROLLER_FRIEDLAND_PARK)

fc_controller_config_t fc_controller_default_config(void)
{
    fc_controller_config_t cfg;
    cfg.kind = FC_CONTROLLER_PI;
    cfg.period = FC_R(0.001);
    cfg.pi = fc_pi_default_config();
    cfg.dither = 0;
    cfg.dither_seed = 1;
    cfg.neurofuzzy.nfn = fc_nfn_default_config(3, 3, 2);
    cfg.neurofuzzy.nni = fc_nni_default_config();
    cfg.neurofuzzy.learn_nfn = 1;
    cfg.neurofuzzy.learn_nni = 1;
    cfg.neurofuzzy.jacobian_min = -INFINITY;
    cfg.neurofuzzy.jacobian_max = INFINITY;
    cfg.neurofuzzy.sign_deadband = 0;
    cfg.neurofuzzy.sign_at_rest_from_error = 0;
    cfg.neurofuzzy.error_from_plant = 0;
    cfg.neurofuzzy.commission = fc_commission_default_config();
    cfg.neurofuzzy.plausibility = fc_plausibility_default_config();
    cfg.neurofuzzy.rest_sign_level = 1;
    cfg.neurofuzzy.low_speed_velocity = 0;
    cfg.neurofuzzy.law = FC_NFC_LAW_INDIRECT;
    cfg.neurofuzzy.gain = 0;
    cfg.neurofuzzy.normalise = 0;
    cfg.neurofuzzy.rest_gain = 0;
    cfg.neurofuzzy.rest_samples = 0;
    cfg.neurofuzzy.hold_deadband = 0;
    cfg.neurofuzzy.reference_direction = 0;
    cfg.neurofuzzy.viscous_rate = 0;
    cfg.neurofuzzy.viscous_limit = 0;
    cfg.neurofuzzy.tuned_period = 0;
    cfg.neurofuzzy.tuned_torque_limit = 0;
    cfg.neurofuzzy.tuned_latency = 0;
    cfg.neurofuzzy.lag_lead = 0;
    cfg.baseline = fc_baseline_default_config();
    return cfg;
}

#define F(name, rule) FC_FIELD(FC_PATH_NFC, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

static fc_status_t fc_nfc_validate(const fc_nfc_config_t *cfg, const char **field)
{
    fc_status_t st;
    const char *f = 0;
    if (isnan(cfg->jacobian_min))
        return fc_reject(field, F("jacobian_min", "must not be NaN"), FC_ERR_NONFINITE);
    if (isnan(cfg->jacobian_max))
        return fc_reject(field, F("jacobian_max", "must not be NaN"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->sign_deadband))
        return fc_reject(field, FIN("sign_deadband"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->gain))
        return fc_reject(field, FIN("gain"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->normalise))
        return fc_reject(field, FIN("normalise"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->rest_sign_level))
        return fc_reject(field, FIN("rest_sign_level"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->low_speed_velocity))
        return fc_reject(field, FIN("low_speed_velocity"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->rest_gain))
        return fc_reject(field, FIN("rest_gain"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->hold_deadband))
        return fc_reject(field, FIN("hold_deadband"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->viscous_rate))
        return fc_reject(field, FIN("viscous_rate"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->viscous_limit))
        return fc_reject(field, FIN("viscous_limit"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->tuned_period))
        return fc_reject(field, FIN("tuned_period"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->tuned_torque_limit))
        return fc_reject(field, FIN("tuned_torque_limit"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->tuned_latency))
        return fc_reject(field, FIN("tuned_latency"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->lag_lead))
        return fc_reject(field, FIN("lag_lead"), FC_ERR_NONFINITE);
    if (cfg->jacobian_min > cfg->jacobian_max)
        return fc_reject(field, F("jacobian_min", "must be <= jacobian_max"), FC_ERR_LIMIT);
    /* the plant's dw/dT is positive: a ceiling at or below 0 stops or inverts every indirect step */
    if (!(cfg->jacobian_max > 0))
        return fc_reject(field, F("jacobian_max", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->sign_deadband < 0)
        return fc_reject(field, F("sign_deadband", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->normalise < 0)
        return fc_reject(field, F("normalise", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->rest_sign_level <= 0)
        return fc_reject(field, F("rest_sign_level", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->low_speed_velocity < 0)
        return fc_reject(field, F("low_speed_velocity", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->rest_gain < 0)
        return fc_reject(field, F("rest_gain", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->rest_samples < 0)
        return fc_reject(field, F("rest_samples", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->hold_deadband < 0)
        return fc_reject(field, F("hold_deadband", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->viscous_rate < 0)
        return fc_reject(field, F("viscous_rate", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->viscous_limit < 0)
        return fc_reject(field, F("viscous_limit", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->tuned_period < 0)
        return fc_reject(field, F("tuned_period", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->tuned_torque_limit < 0)
        return fc_reject(field, F("tuned_torque_limit", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->tuned_latency < 0)
        return fc_reject(field, F("tuned_latency", "must be >= 0"), FC_ERR_LIMIT);
    if (cfg->lag_lead < 0 || cfg->lag_lead > 1)
        return fc_reject(field, F("lag_lead", "must be within [0, 1]"), FC_ERR_LIMIT);
    st = fc_commission_validate(&cfg->commission, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_COMMISSION, FC_PATH_NFC), st);
    st = fc_plausibility_validate(&cfg->plausibility, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_PLAUSIBILITY, FC_PATH_NFC), st);
    if (cfg->law < FC_NFC_LAW_INDIRECT || cfg->law > FC_NFC_LAW_HYBRID)
        return fc_reject(field, F("law", "unknown learning law"), FC_ERR_CONTROLLER);
    st = fc_nfn_validate(&cfg->nfn, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_NFN, FC_PATH_NFC), st);
    st = fc_nni_validate(&cfg->nni, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_NNI, FC_PATH_NFC), st);
    return FC_OK;
}

#undef F
#define F(name, rule) FC_FIELD(FC_PATH_CONTROLLER, name, rule)

/* 1 when every setting tuned_torque_limit rescales (fc_nfc_scale_torque) stays valid: finite, the NFN's weight
 * bound, the NNI's torque scale and the Jacobian's ceiling > 0 (a denormal x s < 1 is 0), commissioning's gain
 * bounds apart (the other rules are kept by monotone rounding) */
static int32_t fc_nfc_torque_scalable(const fc_nfc_config_t *n, fc_real_t output_limit)
{
    const fc_real_t s = output_limit / n->tuned_torque_limit;
    const fc_real_t gain_min = n->commission.gain_min / s, gain_max = n->commission.gain_max / s;
    const fc_real_t ts = n->nni.torque_scale * s;
    return FC_ISFINITE(n->nfn.weight_limit * s) && n->nfn.weight_limit * s > 0 && FC_ISFINITE(n->rest_gain * s) &&
           FC_ISFINITE(n->viscous_limit * s) && FC_ISFINITE(ts) && ts > 0 &&
           FC_ISFINITE(n->commission.excite_dither * s) && FC_ISFINITE(n->commission.min_torque_std * s) &&
           FC_ISFINITE(n->gain / s) && !isnan(n->jacobian_min / s) && n->jacobian_max / s > 0 &&
           FC_ISFINITE(gain_min) && FC_ISFINITE(gain_max) && gain_min > 0 && gain_max > gain_min;
}

fc_status_t fc_controller_validate(const fc_controller_config_t *cfg, const char **field)
{
    fc_status_t st;
    const char *f = 0;
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    if (cfg->kind != FC_CONTROLLER_PI && cfg->kind != FC_CONTROLLER_NEUROFUZZY && cfg->kind != FC_CONTROLLER_ORACLE &&
        !FC_CONTROLLER_IS_BASELINE(cfg->kind))
        return fc_reject(field, F("kind", "unknown controller kind"), FC_ERR_CONTROLLER);
    if (!FC_ISFINITE(cfg->period))
        return fc_reject(field, FIN("period"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->dither))
        return fc_reject(field, FIN("dither"), FC_ERR_NONFINITE);
    if (cfg->period <= 0)
        return fc_reject(field, F("period", "must be > 0"), FC_ERR_PERIOD);
    if (cfg->dither < 0)
        return fc_reject(field, F("dither", "must be >= 0"), FC_ERR_LIMIT);
    st = fc_pi_validate(&cfg->pi, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_PI, FC_PATH_CONTROLLER), st);
    if (cfg->kind == FC_CONTROLLER_NEUROFUZZY) {
        st = fc_nfc_validate(&cfg->neurofuzzy, &f);
        if (st != FC_OK)
            return fc_reject(field, FC_WIDEN(f, FC_PATH_NFC, FC_PATH_CONTROLLER), st);
        /* the rescaled steps stay within 1000 x of the tuned ones: a finite step (the wait saturates in int32) */
        if (cfg->neurofuzzy.tuned_period > 0 &&
            (cfg->neurofuzzy.tuned_period > 1000 * cfg->period || cfg->period > 1000 * cfg->neurofuzzy.tuned_period))
            return fc_reject(field, F("neurofuzzy.tuned_period", "must be 0 or within 1000 x of period"), FC_ERR_LIMIT);
        /* a latency is at most FC_COMMISSION_HORIZON_MAX periods: the pace's factor stays within 1e6 */
        if (cfg->neurofuzzy.tuned_latency > 0 && cfg->neurofuzzy.tuned_latency < FC_R(1e-3) * cfg->period)
            return fc_reject(field, F("neurofuzzy.tuned_latency", "must be 0 or >= period / 1000"), FC_ERR_LIMIT);
        if (cfg->neurofuzzy.tuned_torque_limit > 0 &&
            (cfg->neurofuzzy.tuned_torque_limit > FC_R(1e6) * cfg->pi.output_limit ||
             cfg->pi.output_limit > FC_R(1e6) * cfg->neurofuzzy.tuned_torque_limit))
            return fc_reject(field, F("neurofuzzy.tuned_torque_limit", "must be 0 or within 1e6 x of pi.output_limit"),
                             FC_ERR_LIMIT);
        if (cfg->neurofuzzy.tuned_torque_limit > 0 && !fc_nfc_torque_scalable(&cfg->neurofuzzy, cfg->pi.output_limit))
            return fc_reject(field, F("neurofuzzy.tuned_torque_limit", "rescales a torque setting out of its range"),
                             FC_ERR_LIMIT);
    }
    if (FC_CONTROLLER_IS_BASELINE(cfg->kind)) {
        st = fc_baseline_validate((fc_baseline_kind_t)(cfg->kind - FC_CONTROLLER_COULOMB_FF), &cfg->baseline, &f);
        if (st != FC_OK)
            return fc_reject(field, FC_WIDEN(f, FC_PATH_BASELINE, FC_PATH_CONTROLLER), st);
    }
    return FC_OK;
}

#undef F
#undef FIN

/* The learning law's pace at this period (tuned_period), for a loop that answers `latency` [s] late
 * (tuned_latency; 0 = not identified): the teaching steps' factor and the rest wait. */
static void fc_nfc_pace(fc_nfc_t *n, const fc_nfc_config_t *cfg, fc_real_t period, fc_real_t latency)
{
    fc_real_t tuned = cfg->tuned_period, waits;
    n->rate_scale = 1;
    n->rest_samples = cfg->rest_samples;
    n->latency = latency > 0 && FC_ISFINITE(latency) ? latency : 0;
    if (!(tuned > 0))
        return;
    /* a later answer than the pace was chosen for: as if tuned at a proportionally longer period (the teaching
     * acts on a loop that shows its effect only latency later; faster, it overshoots) */
    if (cfg->tuned_latency > 0 && n->latency > cfg->tuned_latency)
        tuned *= n->latency / cfg->tuned_latency;
    /* exactly 1 and rest_samples at the tuned period: the recommended controller at 1 kHz is bit for bit the
     * one its settings were measured with */
    waits = (fc_real_t)cfg->rest_samples * tuned / period;
    n->rate_scale = period / tuned;
    /* up to 1e9 x rest_samples: saturated at INT32_MAX (a wait that never ends, as rest_count saturates) */
    n->rest_samples = waits < FC_R(2147483647.0) ? (int32_t)FC_FLOOR(waits + FC_R(0.5)) : INT32_MAX;
    if (cfg->rest_samples >= 1 && n->rest_samples < 1)
        n->rest_samples = 1;
}

/* the lead's a beyond which a lag's cancellation would mostly amplify the sensor's noise */
#define FC_NFC_LEAD_MAX FC_R(3.0)
/* the lead's term at most this x the torque limit: a shaft's kick moves T1 by a fraction of a N·m a sample, a reading
 * that drops out (believed once the stand-ins are spent) by Kp x the speed, which the lead would multiply */
#define FC_NFC_LEAD_BOUND FC_R(0.1)

/* The command's lead for an actuator lag of `lag` [s] (lag_lead; 0 = none identified). */
static void fc_nfc_set_lead(fc_nfc_t *n, const fc_nfc_config_t *cfg, fc_real_t period, fc_real_t lag)
{
    fc_real_t a = 0;
    n->lag = lag > 0 && FC_ISFINITE(lag) ? lag : 0;
    if (cfg->lag_lead > 0 && n->lag > 0)
        a = cfg->lag_lead * n->lag / period;
    n->lead = a < FC_NFC_LEAD_MAX ? a : FC_NFC_LEAD_MAX;
}

/* Initialises a validated configuration (fc_nfc_validate). */
static fc_status_t fc_nfc_init(fc_nfc_t *n, const fc_nfc_config_t *cfg, fc_real_t period)
{
    fc_status_t st;
    st = fc_nfn_init(&n->nfn, &cfg->nfn);
    if (st != FC_OK)
        return st;
    st = fc_nni_init(&n->nni, &cfg->nni);
    if (st != FC_OK)
        return st;
    /* the settings stay in the controller's cfg.neurofuzzy (stored once); only what changes at run time is state */
    n->learn_nfn = cfg->learn_nfn ? 1 : 0;
    n->learn_nni = cfg->learn_nni ? 1 : 0;
    n->jacobian_floor = cfg->jacobian_min;
    fc_nfc_pace(n, cfg, period, 0);
    fc_nfc_set_lead(n, cfg, period, 0);
    return FC_OK;
}

static void fc_nfc_restart(fc_nfc_t *n)
{
    n->history = 0;
    n->torque_past[0] = n->torque_past[1] = 0;
    n->velocity_past[0] = n->velocity_past[1] = 0;
    n->nni_output = 0;
    n->jacobian = 0;
    n->rest_count = 0;
    n->saturated = 0;
    n->trace.output = 0;
    n->reference_past = 0;
    n->held = 0;
    n->nni_ready = 0;
    n->lead_prev = 0;
    n->lead_primed = 0;
}

/* tuned_torque_limit: the torque-valued settings rescaled to this drive's torque limit (fc_nfc_config_t) */
static void fc_nfc_scale_torque(fc_nfc_config_t *n, fc_real_t output_limit)
{
    fc_real_t s;
    int32_t j;
    if (n->tuned_torque_limit <= 0)
        return;
    s = output_limit / n->tuned_torque_limit;
    n->nfn.weight_limit *= s;
    for (j = 0; j < FC_NFN_MAX_RULES; ++j)
        n->nfn.weight[j] *= s;
    n->rest_gain *= s;
    n->viscous_limit *= s;
    n->nni.torque_scale *= s;
    n->commission.excite_dither *= s;
    n->commission.min_torque_std *= s;
    n->gain /= s;
    n->jacobian_min /= s;
    n->jacobian_max /= s;
    n->commission.gain_min /= s;
    n->commission.gain_max /= s;
    n->tuned_torque_limit = output_limit; /* what is stored is this drive's: initialising from it scales by 1 */
}

fc_status_t fc_controller_init(fc_controller_t *c, const fc_controller_config_t *given)
{
    fc_status_t st;
    const fc_controller_config_t *cfg;
    if (!c || !given)
        return FC_ERR_NULL;
    st = fc_controller_validate(given, 0);
    if (st != FC_OK)
        return st;
    /* the settings are stored once, in c->cfg, and everything below initialises from them: rescaled in place
     * there, not in a copy on the stack (a firmware's init may run on a small one) */
    c->cfg = *given;
    cfg = &c->cfg;
    if (cfg->kind == FC_CONTROLLER_NEUROFUZZY && cfg->neurofuzzy.tuned_torque_limit > 0) {
        fc_nfc_scale_torque(&c->cfg.neurofuzzy, cfg->pi.output_limit);
        st = fc_controller_validate(cfg, 0); /* a guard: fc_nfc_torque_scalable accepted the rescaled settings */
        if (st != FC_OK)
            return st;
    }
    st = fc_pi_init(&c->pi, &cfg->pi);
    if (st != FC_OK)
        return st;
    if (cfg->kind == FC_CONTROLLER_NEUROFUZZY) {
        st = fc_nfc_init(&c->nfc, &cfg->neurofuzzy, cfg->period);
        if (st != FC_OK)
            return st;
        fc_commission_init(&c->nfc.comm, &cfg->neurofuzzy.commission, &cfg->neurofuzzy.plausibility, cfg->period,
                           cfg->pi.output_limit, cfg->dither_seed);
    }
    if (FC_CONTROLLER_IS_BASELINE(cfg->kind)) {
        st = fc_baseline_init(&c->baseline, (fc_baseline_kind_t)(cfg->kind - FC_CONTROLLER_COULOMB_FF), &cfg->baseline,
                              cfg->period);
        if (st != FC_OK)
            return st;
    }
    fc_controller_reset(c);
    return FC_OK;
}

void fc_controller_restart(fc_controller_t *c)
{
    fc_pi_reset(&c->pi);
    fc_rng_seed(&c->dither_rng, c->cfg.dither_seed);
    if (c->cfg.kind == FC_CONTROLLER_NEUROFUZZY) {
        fc_nfc_restart(&c->nfc);
        fc_commission_restart(&c->nfc.comm);
    }
    if (FC_CONTROLLER_IS_BASELINE(c->cfg.kind))
        fc_baseline_restart(&c->baseline);
    c->t1 = c->t2 = c->torque = 0;
}

void fc_controller_reset(fc_controller_t *c)
{
    if (c->cfg.kind == FC_CONTROLLER_NEUROFUZZY) {
        fc_nni_reset(&c->nfc.nni);
        fc_nfn_reset(&c->nfc.nfn, &c->cfg.neurofuzzy.nfn);
        c->nfc.jacobian_floor = c->cfg.neurofuzzy.jacobian_min;
        c->pi.cfg = c->cfg.pi;                                          /* undo a commissioning's retune */
        fc_nfc_pace(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, 0);     /* and its pace */
        fc_nfc_set_lead(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, 0); /* and its lead */
        fc_commission_init(&c->nfc.comm, &c->cfg.neurofuzzy.commission, &c->cfg.neurofuzzy.plausibility, c->cfg.period,
                           c->cfg.pi.output_limit, c->cfg.dither_seed);
        c->nfc.gain = c->cfg.neurofuzzy.gain;
        c->nfc.viscous = 0;
    }
    if (FC_CONTROLLER_IS_BASELINE(c->cfg.kind))
        fc_baseline_reset(&c->baseline);
    c->faults = FC_FAULT_NONE;
    c->compensating = 1;
    fc_controller_restart(c);
}

/* The teaching signal g of fc_nfn_learn for sample k (fc_nfc_law_t): the paper's
 * e_c times the clamped Jacobian, or one of the laws that need only the identified
 * gain (its sign, or its size to turn e_c into a torque), optionally NLMS-normalised
 * by the activations that produced T(k-1). */
static fc_real_t fc_nfc_teaching(const fc_nfc_t *n, const fc_nfc_config_t *cfg, fc_real_t ec, fc_real_t jac,
                                 fc_real_t t1, fc_real_t t1p, fc_real_t e, int32_t moving)
{
    fc_real_t g, energy = 0;
    int32_t k;
    if (cfg->law == FC_NFC_LAW_INDIRECT)
        return ec * fc_clamp(jac, n->jacobian_floor, cfg->jacobian_max);
    if (n->gain == 0 || n->saturated)
        return 0; /* not identified; or the last command saturated: T1 is then not the torque missing */
    if (cfg->law == FC_NFC_LAW_SIGN)
        g = n->gain > 0 ? ec : -ec;
    else if (cfg->law == FC_NFC_LAW_NORMALISED)
        g = ec / n->gain;
    else if (cfg->law == FC_NFC_LAW_FEEDBACK_ERROR || moving)
        g = n->gain > 0 ? t1 : -t1;
    else {
        /* at rest: the PI's proportional part, or rest_gain * e once stuck for rest_samples with an
         * error beyond the at-rest dead band (within it the error is the sensor's noise around a
         * reference at rest, not a breakaway to learn: both directions' levels would grow on it) */
        if (cfg->rest_gain > 0 && n->rest_count > n->rest_samples && FC_FABS(e) > cfg->sign_deadband)
            t1p = cfg->rest_gain * e;
        g = n->gain > 0 ? t1p : -t1p;
    }
    if (cfg->normalise > 0) {
        const fc_real_t so = n->nfn.cfg.output_scale;
        for (k = 0; k < n->nfn.rules; ++k)
            energy += n->trace.phi[k] * n->trace.phi[k];
        g /= cfg->normalise + so * so * energy;
    }
    return g * n->rate_scale; /* tuned_period: as fast per second at any control period */
}

/* The NNI's inputs for w-hat(k): [T(k-1), T(k-2), w(k-1), w(k-2)] */
static void fc_nfc_regressors(const fc_nfc_t *n, fc_real_t x[FC_NNI_INPUTS])
{
    x[0] = n->torque_past[0];
    x[1] = n->torque_past[1];
    x[2] = n->velocity_past[0];
    x[3] = n->velocity_past[1];
}

/* The neuro-fuzzy compensation for sample k: first learn from w(k) what T(k-1)
 * did (NNI and NFN, eqs. 4-12, paired with the activations that produced T(k-1)),
 * then evaluate the NFN for T2(k). Returns NaN if a parameter became non-finite. */
static fc_real_t fc_nfc_compensate(fc_nfc_t *n, const fc_nfc_config_t *cfg, fc_real_t reference, fc_real_t measured,
                                   fc_real_t error, fc_real_t integral, fc_real_t t1, fc_real_t t1p, int32_t learn_nfn,
                                   int32_t learn_nni)
{
    const int32_t moving = FC_FABS(measured) > cfg->sign_deadband;
    const int32_t holding = cfg->hold_deadband > 0 && FC_FABS(reference) <= cfg->hold_deadband;
    fc_real_t in[FC_NFN_INPUTS], t2;
    if (moving)
        n->rest_count = 0;
    else if (n->rest_count < INT32_MAX)
        ++n->rest_count;
    if (n->history >= 2) {
        fc_real_t x[FC_NNI_INPUTS];
        fc_real_t estimate, jac;
        fc_nfc_regressors(n, x);
        estimate = n->nni_ready ? n->nni.output : fc_nni_forward(&n->nni, x);
        n->nni_ready = 0;
        jac = fc_nni_jacobian(&n->nni);
        /* A non-finite NNI weight always reaches the estimate or the Jacobian (NaN and
         * inf propagate through every product and tanh here), and one in the NFN
         * reaches T2, which the caller checks: no per-parameter scan is needed. */
        if (!FC_ISFINITE(estimate) || !FC_ISFINITE(jac))
            return NAN;
        if (learn_nni)
            fc_nni_learn(&n->nni, measured, cfg->nni.rate);
        /* held: T(k-1) had no T2 (nothing to correct), or both are at rest now (nothing to learn) */
        if (learn_nfn && !n->held && !holding) {
            /* e_c(k) = w_d(k) - w-hat(k)   (eq. 9) */
            fc_real_t ec = reference - (cfg->error_from_plant ? measured : estimate);
            fc_real_t g = fc_nfc_teaching(n, cfg, ec, jac, t1, t1p, error, moving);
            fc_nfn_learn(&n->nfn, &n->trace, g);
            /* the viscous part of what the PI supplies goes to b, not into the NFN's levels; at rest
             * g is the breakaway's, which w_d(k-1) ~ 0 would barely move anyway */
            if (cfg->viscous_rate > 0 && moving && cfg->law >= FC_NFC_LAW_FEEDBACK_ERROR)
                n->viscous = fc_clamp(n->viscous + cfg->viscous_rate * g * n->reference_past, 0, cfg->viscous_limit);
        }
        n->nni_output = estimate;
        n->jacobian = jac;
    }
    in[0] = error;
    in[1] = integral;
    if (moving) {
        in[2] = fc_sgn(measured);
        if (cfg->low_speed_velocity > 0) {
            fc_real_t slow = 1 - FC_FABS(measured) / cfg->low_speed_velocity;
            in[2] *= 1 + (slow > 0 ? slow : 0);
        }
    } else
        in[2] = cfg->sign_at_rest_from_error ? cfg->rest_sign_level * fc_sgn(error) : 0;
    if (cfg->reference_direction && moving && !holding && fc_sgn(measured) != fc_sgn(reference))
        in[2] = fc_sgn(reference);
    n->reference_past = reference;
    n->held = holding;
    t2 = fc_nfn_forward(&n->nfn, in, &n->trace);
    if (holding)
        return FC_ISFINITE(t2) ? 0 : t2; /* a non-finite NFN still switches the compensation off */
    /* b stays 0 without viscous_rate: the paper's T2 is the NFN's output alone, bit for bit */
    if (n->viscous != 0)
        return t2 + n->viscous * reference;
    return t2;
}

static void fc_nfc_record(fc_nfc_t *n, fc_real_t torque, fc_real_t measured)
{
    n->torque_past[1] = n->torque_past[0];
    n->torque_past[0] = torque;
    n->velocity_past[1] = n->velocity_past[0];
    n->velocity_past[0] = measured;
    if (n->history < 2)
        ++n->history;
}

/* What the phase allows this sample: bit 0 NFN learns, bit 1 NNI learns, bit 2 T2 applied. */
static int32_t fc_nfc_permits(fc_controller_t *c, fc_real_t *measured)
{
    fc_commission_t *m = &c->nfc.comm;
    int32_t allow = (c->nfc.learn_nfn ? 1 : 0) | (c->nfc.learn_nni ? 2 : 0) | 4;
    fc_real_t predicted = NAN, sensitivity = c->nfc.gain;
    uint32_t flags;
    c->nfc.nni_ready = 0;
    if (m->pcfg.enable && m->pcfg.residual_factor > 0 && c->nfc.history >= 2 && m->phase != FC_PHASE_EXCITE &&
        m->phase != FC_PHASE_FAILED) {
        /* the sudden-stop check needs this sample's w-hat(k) before the reading is used: the forward pass
         * fc_nfc_compensate would run on the same regressors and weights, done once */
        fc_real_t x[FC_NNI_INPUTS], nni_gain;
        fc_nfc_regressors(&c->nfc, x);
        predicted = fc_nni_forward(&c->nfc.nni, x);
        c->nfc.nni_ready = 1;
        /* the NNI's own answer to a torque change can be a few times the plant's, or of the wrong sign: what it
         * mispredicts while the plant has not answered yet scales with the larger */
        nni_gain = FC_FABS(fc_nni_input_jacobian(&c->nfc.nni, 0)) + FC_FABS(fc_nni_input_jacobian(&c->nfc.nni, 1));
        if (nni_gain > sensitivity)
            sensitivity = nni_gain;
    }
    flags = fc_plausibility_check(m, measured, c->torque, predicted, sensitivity, c->nfc.latency);
    c->faults |= flags;
    if (m->phase == FC_PHASE_EXCITE)
        /* identification: the NNI learns, the NFN waits, no T2; the NNI learns what the fit does (a single
         * 1e300 reading, learned, made its weights non-finite and switched the compensation off for good) */
        allow = fc_commission_unusable(m, *measured) ? 0 : 2;
    else if (m->phase == FC_PHASE_FAILED)
        allow = 0; /* an untrusted model is neither learned nor used */
    else if (m->phase == FC_PHASE_LEARN)
        allow |= 1 | 2;
    if (fc_commission_suspended(m))
        allow &= 4; /* implausible: nothing learned from it */
    if (fc_commission_withheld(m))
        allow = 0; /* ... and no T2 on a reading the controller doubts but acts on */
    return allow;
}

/* After the torque of an excitation sample: feed the fit, and on its end the checks. */
static void fc_nfc_retune(fc_controller_t *c, int32_t final)
{
    fc_real_t scale = fc_commission_retune(&c->nfc.comm, c->pi.cfg.kp, final);
    c->pi.cfg.kp *= scale;
    c->pi.cfg.ki *= scale;
}

static void fc_nfc_commission_after(fc_controller_t *c, fc_real_t measured, fc_real_t torque, fc_real_t t1,
                                    fc_real_t dither)
{
    fc_commission_t *m = &c->nfc.comm;
    if (m->phase == FC_PHASE_EXCITE) {
        int32_t changed = fc_commission_record(m, measured, torque, t1, dither, c->nfc.jacobian);
        /* a loop that oscillates under its own excitation is retuned as soon as the fit shows it,
         * not only at the end */
        if (!changed && fc_commission_retune_due(m))
            fc_nfc_retune(c, 0);
        if (changed == 2) {
            /* it ran away both ways: the excitation starts again from scratch under gentler gains,
             * the PI's integral and the NNI's weights with it (they learned the oscillation) */
            c->pi.cfg.kp = c->cfg.pi.kp * m->ident.pi_scale;
            c->pi.cfg.ki = c->cfg.pi.ki * m->ident.pi_scale;
            fc_pi_reset(&c->pi);
            fc_nni_reset(&c->nfc.nni);
        } else if (changed) {
            if (m->phase == FC_PHASE_FAILED) {
                c->faults |= FC_FAULT_IDENTIFICATION;
                /* an untrusted model retunes nothing: the configured PI */
                c->pi.cfg = c->cfg.pi;
                m->ident.pi_scale = 1;
            } else {
                /* a loop close to oscillating gets gentler PI gains before anything learns on it */
                fc_nfc_retune(c, 1);
                c->nfc.gain = m->ident.gain; /* what the learning laws other than INDIRECT read */
                fc_nfc_pace(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, m->ident.latency);
                fc_nfc_set_lead(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, m->ident.lag);
            }
            if (m->phase != FC_PHASE_FAILED && m->cfg.floor_fraction > 0) {
                /* today's protocol rule, in the controller: floor the NFN update's
                 * Jacobian at a fraction of the identified gain */
                fc_real_t floor = m->cfg.floor_fraction * m->ident.gain;
                fc_real_t max = c->cfg.neurofuzzy.jacobian_max;
                c->nfc.jacobian_floor = floor < max ? floor : max;
            }
        }
    } else
        fc_commission_tick(m);
}

static fc_real_t fc_controller_step_inputs(fc_controller_t *c, fc_real_t reference, fc_real_t measured,
                                           int32_t has_feedforward, fc_real_t feedforward, fc_real_t extra);

fc_real_t fc_controller_step(fc_controller_t *c, fc_real_t reference, fc_real_t measured)
{
    return fc_controller_step_inputs(c, reference, measured, 0, 0, 0);
}

fc_real_t fc_controller_step_extra(fc_controller_t *c, fc_real_t reference, fc_real_t measured, fc_real_t extra)
{
    return fc_controller_step_inputs(c, reference, measured, 0, 0, extra);
}

fc_real_t fc_controller_step_ff(fc_controller_t *c, fc_real_t reference, fc_real_t measured, fc_real_t feedforward,
                                fc_real_t extra)
{
    return fc_controller_step_inputs(c, reference, measured, 1, feedforward, extra);
}

fc_real_t fc_controller_pi_preview(const fc_controller_t *c, fc_real_t reference, fc_real_t measured)
{
    fc_real_t e = reference - measured;
    return fc_pi_output(&c->pi, e, fc_pi_candidate(&c->pi, e, c->cfg.period));
}

int32_t fc_controller_needs_feedforward(const fc_controller_t *c)
{
    return c->cfg.kind == FC_CONTROLLER_ORACLE;
}

static fc_real_t fc_controller_step_inputs(fc_controller_t *c, fc_real_t reference, fc_real_t measured,
                                           int32_t has_feedforward, fc_real_t feedforward, fc_real_t extra)
{
    fc_real_t e, integral, t1, t2 = 0, command, torque, dither = c->cfg.dither, drawn = 0;
    int32_t nf = c->cfg.kind == FC_CONTROLLER_NEUROFUZZY, allow = 0;
    if (FC_ISFINITE(reference) && nf)
        allow = fc_nfc_permits(c, &measured); /* a missing or implausible reading may be stood in for */
    if (!FC_ISFINITE(reference) || !FC_ISFINITE(measured)) {
        /* nothing sensible can be computed: command zero torque and say so */
        c->faults |= FC_FAULT_NONFINITE_INPUT;
        c->t1 = c->t2 = c->torque = 0;
        return 0;
    }
    if (c->cfg.kind == FC_CONTROLLER_ORACLE && !has_feedforward) {
        /* the oracle without its T2 would be a PI under another name: refuse, say so */
        c->faults |= FC_FAULT_NO_FEEDFORWARD;
        c->t1 = c->t2 = c->torque = 0;
        return 0;
    }
    if (nf) {
        if (c->nfc.comm.phase == FC_PHASE_EXCITE) {
            /* auto-tune: the controller's own reference and dither replace the caller's */
            reference = fc_commission_reference(&c->nfc.comm);
            dither = c->nfc.comm.cfg.excite_dither;
        }
    }
    e = reference - measured;
    integral = fc_pi_candidate(&c->pi, e, c->cfg.period);
    t1 = fc_pi_output(&c->pi, e, integral);
    if (c->compensating) {
        if (nf) {
            t2 = fc_nfc_compensate(&c->nfc, &c->cfg.neurofuzzy, reference, measured, e, integral, t1, c->pi.cfg.kp * e,
                                   allow & 1, (allow >> 1) & 1);
            if (!(allow & 4) && FC_ISFINITE(t2))
                t2 = 0;
        } else if (c->cfg.kind == FC_CONTROLLER_ORACLE) {
            if (FC_ISFINITE(feedforward))
                t2 = feedforward;
            else
                c->faults |= FC_FAULT_NONFINITE_INPUT; /* the caller's input, not our state: T2 = 0 this sample */
        } else if (FC_CONTROLLER_IS_BASELINE(c->cfg.kind))
            t2 = fc_baseline_step(&c->baseline, reference, measured);
        if (!FC_ISFINITE(t2)) {
            c->faults |= FC_FAULT_NONFINITE_STATE;
            c->compensating = 0;
            t2 = 0;
        }
    }
    command = t1 + t2;
    if (!FC_ISFINITE(extra))
        c->faults |= FC_FAULT_NONFINITE_INPUT; /* ignored, and said so */
    else if (extra != 0)
        command += extra;
    if (dither > 0) {
        drawn = dither * (2 * fc_rng_uniform(&c->dither_rng) - 1);
        command += drawn;
    }
    if (nf && c->nfc.lead > 0 && c->nfc.comm.phase != FC_PHASE_EXCITE && c->nfc.comm.phase != FC_PHASE_FAILED) {
        /* lag_lead: the identified actuator lag partly cancelled; the first sample of a run has no past */
        if (c->nfc.lead_primed) {
            const fc_real_t bound = FC_NFC_LEAD_BOUND * c->pi.cfg.output_limit;
            command += fc_clamp(c->nfc.lead * (t1 - c->nfc.lead_prev), -bound, bound);
        }
        c->nfc.lead_prev = t1;
        c->nfc.lead_primed = 1;
    }
    torque = fc_pi_saturate(&c->pi, command);
    if (torque != command)
        c->faults |= FC_FAULT_SATURATED;
    if (nf)
        c->nfc.saturated = torque != command;
    fc_pi_commit(&c->pi, e, integral, command);
    if (nf) {
        fc_nfc_record(&c->nfc, torque, measured);
        if (c->nfc.comm.phase != FC_PHASE_NONE)
            fc_nfc_commission_after(c, measured, torque, t1, drawn);
    }
    if (FC_CONTROLLER_IS_BASELINE(c->cfg.kind))
        fc_baseline_record(&c->baseline, torque, measured);
    c->t1 = t1;
    c->t2 = t2;
    c->torque = torque;
    return torque;
}

void fc_controller_set_learning(fc_controller_t *c, int32_t learn_nfn, int32_t learn_nni)
{
    c->nfc.learn_nfn = learn_nfn ? 1 : 0;
    c->nfc.learn_nni = learn_nni ? 1 : 0;
}

uint32_t fc_controller_faults(const fc_controller_t *c)
{
    return c->faults;
}

fc_status_t fc_controller_recommission(fc_controller_t *c)
{
    if (!c)
        return FC_ERR_NULL;
    if (c->cfg.kind != FC_CONTROLLER_NEUROFUZZY)
        return FC_ERR_CONTROLLER;
    c->nfc.jacobian_floor = c->cfg.neurofuzzy.jacobian_min;
    c->nfc.gain = c->cfg.neurofuzzy.gain;
    c->pi.cfg = c->cfg.pi;
    fc_nfc_pace(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, 0);
    fc_nfc_set_lead(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, 0);
    c->faults &= ~(uint32_t)FC_FAULT_IDENTIFICATION;
    fc_commission_start(&c->nfc.comm);
    fc_controller_restart(c);
    return FC_OK;
}

#define FC_NF(c) ((c)->cfg.kind == FC_CONTROLLER_NEUROFUZZY)

fc_phase_t fc_controller_phase(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.comm.phase : FC_PHASE_NONE;
}

fc_commission_reason_t fc_controller_commission_reason(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.comm.reason : FC_COMMISSION_OK;
}

fc_real_t fc_controller_commission_progress(const fc_controller_t *c)
{
    return FC_NF(c) ? fc_commission_progress(&c->nfc.comm) : 0;
}

fc_real_t fc_controller_commission_time_left(const fc_controller_t *c)
{
    return FC_NF(c) ? fc_commission_time_left(&c->nfc.comm) : 0;
}

const fc_identification_t *fc_controller_identification(const fc_controller_t *c)
{
    return FC_NF(c) ? &c->nfc.comm.ident : 0;
}

fc_real_t fc_controller_identified_gain(const fc_controller_t *c)
{
    return FC_NF(c) && c->nfc.comm.ident.valid ? c->nfc.comm.ident.gain : NAN;
}

uint32_t fc_controller_plausibility_flags(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.comm.plaus.flags : 0;
}

fc_real_t fc_controller_nni_output(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.nni_output : 0;
}

fc_real_t fc_controller_jacobian(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.jacobian : 0;
}

fc_real_t fc_controller_viscous(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.viscous : 0;
}

fc_real_t fc_controller_jacobian_floor(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.jacobian_floor : -INFINITY;
}

const fc_controller_config_t *fc_controller_config(const fc_controller_t *c)
{
    return &c->cfg;
}

const fc_nfn_trace_t *fc_controller_nfn_trace(const fc_controller_t *c)
{
    return FC_NF(c) ? &c->nfc.trace : 0;
}

int32_t fc_controller_nfn_rules(const fc_controller_t *c)
{
    return FC_NF(c) ? c->nfc.nfn.rules : 0;
}

fc_real_t fc_controller_baseline_estimate(const fc_controller_t *c)
{
    return FC_CONTROLLER_IS_BASELINE(c->cfg.kind) ? c->baseline.estimate : 0;
}

fc_real_t fc_controller_t1(const fc_controller_t *c)
{
    return c->t1;
}

fc_real_t fc_controller_t2(const fc_controller_t *c)
{
    return c->t2;
}

fc_real_t fc_controller_torque(const fc_controller_t *c)
{
    return c->torque;
}

void fc_controller_clear_faults(fc_controller_t *c)
{
    c->faults = FC_FAULT_NONE;
}

fc_status_t fc_controller_get_params(const fc_controller_t *c, fc_nfc_params_t *p)
{
    int32_t i, j;
    if (!c || !p)
        return FC_ERR_NULL;
    if (c->cfg.kind != FC_CONTROLLER_NEUROFUZZY)
        return FC_ERR_CONTROLLER;
    p->hidden = c->nfc.nni.cfg.hidden;
    p->use_bias = c->nfc.nni.cfg.use_bias;
    for (i = 0; i < FC_NNI_MAX_HIDDEN; ++i) {
        for (j = 0; j < FC_NNI_INPUTS; ++j)
            p->nni_v[i][j] = c->nfc.nni.v[i][j];
        p->nni_b[i] = c->nfc.nni.b[i];
        p->nni_w[i] = c->nfc.nni.w[i];
    }
    p->nni_bo = c->nfc.nni.bo;
    for (i = 0; i < FC_NFN_INPUTS; ++i) {
        p->terms[i] = c->nfc.nfn.cfg.terms[i];
        for (j = 0; j < FC_NFN_MAX_TERMS; ++j) {
            p->centre[i][j] = c->nfc.nfn.centre[i][j];
            p->width[i][j] = c->nfc.nfn.width[i][j];
        }
    }
    for (j = 0; j < FC_NFN_MAX_RULES; ++j)
        p->weight[j] = c->nfc.nfn.weight[j];
    p->has_commissioning = 1;
    p->plant_gain = c->nfc.gain;
    p->pi_kp = c->pi.cfg.kp;
    p->pi_ki = c->pi.cfg.ki;
    p->jacobian_floor = c->nfc.jacobian_floor;
    p->max_velocity_step = c->nfc.comm.ident.max_velocity_step;
    p->viscous = c->nfc.viscous;
    p->latency = c->nfc.latency;
    p->lag = c->nfc.lag;
    return FC_OK;
}

fc_status_t fc_controller_params_shape(const fc_controller_t *c, fc_nfc_params_shape_t *s)
{
    int32_t i;
    if (!c || !s)
        return FC_ERR_NULL;
    if (c->cfg.kind != FC_CONTROLLER_NEUROFUZZY)
        return FC_ERR_CONTROLLER;
    s->hidden = c->nfc.nni.cfg.hidden;
    s->use_bias = c->nfc.nni.cfg.use_bias;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        s->terms[i] = c->nfc.nfn.cfg.terms[i];
    s->weight_limit = c->nfc.nfn.cfg.weight_limit;
    s->centre_limit = c->nfc.nfn.cfg.centre_limit;
    s->width_floor = c->nfc.nfn.cfg.width_floor;
    return FC_OK;
}

/* Records the first refusal; returns 1 when x was refused. NaN fails every comparison. */
static int fc_params_refuse(fc_params_fault_t *f, fc_params_fault_kind_t kind, const char *field, int32_t i0,
                            int32_t i1, fc_real_t x, fc_real_t low, fc_real_t high)
{
    f->kind = kind;
    f->field = field;
    f->index[0] = i0;
    f->index[1] = i1;
    f->value = x;
    f->low = low;
    f->high = high;
    return 1;
}

static int fc_params_value(fc_params_fault_t *f, const char *field, int32_t i0, int32_t i1, fc_real_t x, fc_real_t low,
                           fc_real_t high)
{
    if (!FC_ISFINITE(x))
        return fc_params_refuse(f, FC_PARAMS_NONFINITE, field, i0, i1, x, low, high);
    if (!(x >= low && x <= high))
        return fc_params_refuse(f, FC_PARAMS_RANGE, field, i0, i1, x, low, high);
    return 0;
}

static int fc_params_size(fc_params_fault_t *f, const char *field, int32_t i0, int32_t given, int32_t configured)
{
    if (given == configured)
        return 0;
    return fc_params_refuse(f, FC_PARAMS_MISMATCH, field, i0, -1, (fc_real_t)given, (fc_real_t)configured,
                            (fc_real_t)configured);
}

fc_status_t fc_controller_check_params(const fc_controller_t *c, const fc_nfc_params_t *p, fc_params_fault_t *fault)
{
    fc_params_fault_t local, *f = fault ? fault : &local;
    fc_nfc_params_shape_t s;
    fc_real_t bias_max;
    int32_t i, j, rules = 1, bad = 0;
    f->kind = FC_PARAMS_OK;
    f->field = 0;
    if (!c || !p)
        return FC_ERR_NULL;
    if (fc_controller_params_shape(c, &s) != FC_OK)
        return FC_ERR_CONTROLLER;
    /* biases are fixed at 0 without use_bias: a file that sets them would be silently changed */
    bias_max = s.use_bias ? INFINITY : 0;
    bad = fc_params_size(f, "nni.hidden", -1, p->hidden, s.hidden) ||
          fc_params_size(f, "nni.use_bias", -1, p->use_bias, s.use_bias);
    for (i = 0; i < FC_NFN_INPUTS && !bad; ++i) {
        bad = fc_params_size(f, "nfn.terms", i, p->terms[i], s.terms[i]);
        rules *= s.terms[i];
    }
    for (i = 0; i < s.hidden && !bad; ++i)
        for (j = 0; j < FC_NNI_INPUTS && !bad; ++j)
            bad = fc_params_value(f, "nni.v", i, j, p->nni_v[i][j], -INFINITY, INFINITY);
    for (i = 0; i < s.hidden && !bad; ++i)
        bad = fc_params_value(f, "nni.b", i, -1, p->nni_b[i], -bias_max, bias_max);
    for (i = 0; i < s.hidden && !bad; ++i)
        bad = fc_params_value(f, "nni.w", i, -1, p->nni_w[i], -INFINITY, INFINITY);
    if (!bad)
        bad = fc_params_value(f, "nni.bo", -1, -1, p->nni_bo, -bias_max, bias_max);
    /* the ranges the projection of fc_nfn_learn keeps the parameters in */
    for (i = 0; i < FC_NFN_INPUTS && !bad; ++i)
        for (j = 0; j < s.terms[i] && !bad; ++j)
            bad = fc_params_value(f, "nfn.centres", i, j, p->centre[i][j], -s.centre_limit, s.centre_limit);
    for (i = 0; i < FC_NFN_INPUTS && !bad; ++i)
        for (j = 0; j < s.terms[i] && !bad; ++j)
            bad = fc_params_value(f, "nfn.widths", i, j, p->width[i][j], s.width_floor, INFINITY);
    for (j = 0; j < rules && !bad; ++j)
        bad = fc_params_value(f, "nfn.weights", j, -1, p->weight[j], -s.weight_limit, s.weight_limit);
    if (p->has_commissioning && !bad) {
        /* the limits of the configuration these values stand for: neurofuzzy.gain, fc_pi_validate */
        const fc_real_t jmax = c->cfg.neurofuzzy.jacobian_max, step = p->max_velocity_step;
        bad = fc_params_value(f, "commissioning.plant_gain", -1, -1, p->plant_gain, -INFINITY, INFINITY) ||
              fc_params_value(f, "commissioning.pi_kp", -1, -1, p->pi_kp, 0, INFINITY) ||
              fc_params_value(f, "commissioning.pi_ki", -1, -1, p->pi_ki, 0, INFINITY) ||
              fc_params_value(f, "commissioning.viscous", -1, -1, p->viscous, 0, c->cfg.neurofuzzy.viscous_limit) ||
              fc_params_value(f, "commissioning.latency", -1, -1, p->latency, 0, INFINITY) ||
              fc_params_value(f, "commissioning.lag", -1, -1, p->lag, 0, INFINITY);
        /* -INFINITY is "no floor" (the paper's); +INFINITY would make every update infinite */
        if (!bad && p->jacobian_floor != -INFINITY)
            bad = fc_params_value(f, "commissioning.jacobian_floor", -1, -1, p->jacobian_floor, -INFINITY, jmax);
        /* INFINITY is "no bound"; 0 would flag every sample implausible */
        if (!bad && step != INFINITY) {
            if (!FC_ISFINITE(step))
                bad = fc_params_refuse(f, FC_PARAMS_NONFINITE, "commissioning.max_velocity_step", -1, -1, step, 0,
                                       INFINITY);
            else if (!(step > 0))
                bad = fc_params_refuse(f, FC_PARAMS_NOT_POSITIVE, "commissioning.max_velocity_step", -1, -1, step, 0,
                                       INFINITY);
        }
    }
    return bad ? FC_ERR_PARAMS : FC_OK;
}

fc_status_t fc_controller_set_params(fc_controller_t *c, const fc_nfc_params_t *p)
{
    fc_status_t st = fc_controller_check_params(c, p, 0);
    int32_t i, j;
    if (st != FC_OK)
        return st;
    /* checked first, so nothing below can fail and a refused set changes nothing */
    for (i = 0; i < p->hidden; ++i) {
        for (j = 0; j < FC_NNI_INPUTS; ++j)
            c->nfc.nni.v[i][j] = p->nni_v[i][j];
        c->nfc.nni.b[i] = p->nni_b[i];
        c->nfc.nni.w[i] = p->nni_w[i];
    }
    c->nfc.nni.bo = p->nni_bo;
    for (i = 0; i < FC_NFN_INPUTS; ++i)
        for (j = 0; j < p->terms[i]; ++j) {
            c->nfc.nfn.centre[i][j] = p->centre[i][j];
            c->nfc.nfn.width[i][j] = p->width[i][j];
        }
    for (j = 0; j < c->nfc.nfn.rules; ++j)
        c->nfc.nfn.weight[j] = p->weight[j];
    if (p->has_commissioning) {
        /* what commissioning left (fc_nfc_commission_after), so that the loaded controller is the trained one */
        c->nfc.gain = p->plant_gain;
        c->pi.cfg.kp = p->pi_kp;
        c->pi.cfg.ki = p->pi_ki;
        c->nfc.jacobian_floor = p->jacobian_floor;
        c->nfc.comm.ident.max_velocity_step = p->max_velocity_step;
        c->nfc.viscous = p->viscous;
        fc_nfc_pace(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, p->latency);
        fc_nfc_set_lead(&c->nfc, &c->cfg.neurofuzzy, c->cfg.period, p->lag);
    }
    /* trained parameters: no commissioning needed (FC_PHASE_NONE stays NONE) */
    fc_commission_skip(&c->nfc.comm);
    c->faults &= ~(uint32_t)FC_FAULT_IDENTIFICATION;
    return FC_OK;
}
