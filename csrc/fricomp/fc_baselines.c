#include "fc_baselines.h"
#include "fc_math.h"

fc_baseline_config_t fc_baseline_default_config(void)
{
    fc_baseline_config_t cfg;
    cfg.coulomb_ff.coulomb = FC_R(0.3);
    cfg.coulomb_ff.sign_source = FC_VELOCITY_REFERENCE;
    cfg.coulomb_ff.deadband = 0;
    cfg.lugre.coulomb = FC_R(0.3);
    cfg.lugre.breakaway = FC_R(0.5);
    cfg.lugre.stribeck_velocity = FC_R(0.05);
    cfg.lugre.stribeck_exponent = FC_R(2.0);
    cfg.lugre.stiffness = FC_R(100.0);
    cfg.lugre.damping = FC_R(0.3);
    cfg.lugre.viscous = 0;
    cfg.lugre.gain = FC_R(1.0);
    cfg.lugre.velocity_source = FC_VELOCITY_MEASURED;
    cfg.friedland_park.gain = FC_R(0.05);
    cfg.friedland_park.exponent = FC_R(2.0);
    cfg.friedland_park.inertia = FC_R(0.0143);
    cfg.friedland_park.damping = FC_R(0.9385);
    cfg.friedland_park.initial_estimate = 0;
    cfg.friedland_park.estimate_limit = FC_R(10.0);
    cfg.friedland_park.velocity_floor = FC_R(0.001);
    cfg.friedland_park.deadband = 0;
    return cfg;
}

static int fc_source_ok(fc_velocity_source_t s)
{
    return s == FC_VELOCITY_REFERENCE || s == FC_VELOCITY_MEASURED;
}

#define F(name, rule) FC_FIELD(FC_PATH_BASELINE, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

static fc_status_t fc_coulomb_ff_validate(const fc_coulomb_ff_config_t *c, const char **field)
{
    if (!fc_source_ok(c->sign_source))
        return fc_reject(field, F("coulomb_ff.sign_source", "unknown velocity source"), FC_ERR_CONTROLLER);
    if (!FC_ISFINITE(c->coulomb))
        return fc_reject(field, FIN("coulomb_ff.coulomb"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->deadband))
        return fc_reject(field, FIN("coulomb_ff.deadband"), FC_ERR_NONFINITE);
    if (c->coulomb < 0)
        return fc_reject(field, F("coulomb_ff.coulomb", "must be >= 0"), FC_ERR_LIMIT);
    if (c->deadband < 0)
        return fc_reject(field, F("coulomb_ff.deadband", "must be >= 0"), FC_ERR_LIMIT);
    return FC_OK;
}

static fc_status_t fc_lugre_observer_validate(const fc_lugre_observer_config_t *c, const char **field)
{
    if (!fc_source_ok(c->velocity_source))
        return fc_reject(field, F("lugre.velocity_source", "unknown velocity source"), FC_ERR_CONTROLLER);
    if (!FC_ISFINITE(c->coulomb))
        return fc_reject(field, FIN("lugre.coulomb"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->breakaway))
        return fc_reject(field, FIN("lugre.breakaway"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->stribeck_velocity))
        return fc_reject(field, FIN("lugre.stribeck_velocity"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->stribeck_exponent))
        return fc_reject(field, FIN("lugre.stribeck_exponent"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->stiffness))
        return fc_reject(field, FIN("lugre.stiffness"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->damping))
        return fc_reject(field, FIN("lugre.damping"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->viscous))
        return fc_reject(field, FIN("lugre.viscous"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->gain))
        return fc_reject(field, FIN("lugre.gain"), FC_ERR_NONFINITE);
    /* g(v) >= F_c > 0 keeps sigma0 |v| / g(v) finite */
    if (!(c->coulomb > 0))
        return fc_reject(field, F("lugre.coulomb", "must be > 0"), FC_ERR_FRICTION_PARAM);
    if (c->breakaway < c->coulomb)
        return fc_reject(field, F("lugre.breakaway", "must be >= coulomb"), FC_ERR_FRICTION_PARAM);
    if (!(c->stribeck_velocity > 0))
        return fc_reject(field, F("lugre.stribeck_velocity", "must be > 0"), FC_ERR_FRICTION_PARAM);
    if (!(c->stribeck_exponent > 0))
        return fc_reject(field, F("lugre.stribeck_exponent", "must be > 0"), FC_ERR_FRICTION_PARAM);
    if (!(c->stiffness > 0))
        return fc_reject(field, F("lugre.stiffness", "must be > 0"), FC_ERR_FRICTION_PARAM);
    if (c->damping < 0)
        return fc_reject(field, F("lugre.damping", "must be >= 0"), FC_ERR_FRICTION_PARAM);
    if (c->viscous < 0)
        return fc_reject(field, F("lugre.viscous", "must be >= 0"), FC_ERR_FRICTION_PARAM);
    if (c->gain < 0)
        return fc_reject(field, F("lugre.gain", "must be >= 0"), FC_ERR_GAIN);
    return FC_OK;
}

static fc_status_t fc_friedland_park_validate(const fc_friedland_park_config_t *c, const char **field)
{
    if (!FC_ISFINITE(c->gain))
        return fc_reject(field, FIN("friedland_park.gain"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->exponent))
        return fc_reject(field, FIN("friedland_park.exponent"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->inertia))
        return fc_reject(field, FIN("friedland_park.inertia"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->damping))
        return fc_reject(field, FIN("friedland_park.damping"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->initial_estimate))
        return fc_reject(field, FIN("friedland_park.initial_estimate"), FC_ERR_NONFINITE);
    if (isnan(c->estimate_limit))
        return fc_reject(field, F("friedland_park.estimate_limit", "must be a number > 0 (inf = none)"),
                         FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->velocity_floor))
        return fc_reject(field, FIN("friedland_park.velocity_floor"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(c->deadband))
        return fc_reject(field, FIN("friedland_park.deadband"), FC_ERR_NONFINITE);
    if (!(c->gain > 0))
        return fc_reject(field, F("friedland_park.gain", "must be > 0"), FC_ERR_GAIN);
    if (!(c->exponent > 0))
        return fc_reject(field, F("friedland_park.exponent", "must be > 0"), FC_ERR_GAIN);
    if (!(c->inertia > 0))
        return fc_reject(field, F("friedland_park.inertia", "must be > 0"), FC_ERR_INERTIA);
    if (c->damping < 0)
        return fc_reject(field, F("friedland_park.damping", "must be >= 0"), FC_ERR_DAMPING);
    if (!(c->estimate_limit > 0))
        return fc_reject(field, F("friedland_park.estimate_limit", "must be > 0"), FC_ERR_LIMIT);
    if (!(c->velocity_floor > 0))
        return fc_reject(field, F("friedland_park.velocity_floor", "must be > 0"), FC_ERR_LIMIT);
    if (c->deadband < 0)
        return fc_reject(field, F("friedland_park.deadband", "must be >= 0"), FC_ERR_LIMIT);
    if (c->initial_estimate < 0)
        return fc_reject(field, F("friedland_park.initial_estimate", "must be >= 0"), FC_ERR_LIMIT);
    if (c->initial_estimate > c->estimate_limit)
        return fc_reject(field, F("friedland_park.initial_estimate", "must be <= estimate_limit"), FC_ERR_LIMIT);
    return FC_OK;
}

fc_status_t fc_baseline_validate(fc_baseline_kind_t kind, const fc_baseline_config_t *cfg, const char **field)
{
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    if (kind == FC_BASELINE_COULOMB_FF)
        return fc_coulomb_ff_validate(&cfg->coulomb_ff, field);
    if (kind == FC_BASELINE_LUGRE_OBSERVER)
        return fc_lugre_observer_validate(&cfg->lugre, field);
    if (kind == FC_BASELINE_FRIEDLAND_PARK)
        return fc_friedland_park_validate(&cfg->friedland_park, field);
    return FC_ERR_CONTROLLER;
}

fc_status_t fc_baseline_init(fc_baseline_t *b, fc_baseline_kind_t kind, const fc_baseline_config_t *cfg,
                             fc_real_t period)
{
    fc_status_t st;
    if (!b || !cfg)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(period))
        return FC_ERR_NONFINITE;
    if (period <= 0)
        return FC_ERR_PERIOD;
    st = fc_baseline_validate(kind, cfg, 0);
    if (st != FC_OK)
        return st;
    b->kind = kind;
    b->cfg = *cfg;
    b->period = period;
    fc_baseline_reset(b);
    return FC_OK;
}

void fc_baseline_reset(fc_baseline_t *b)
{
    b->history = 0;
    b->velocity_past = 0;
    b->torque_past = 0;
    b->estimate = 0;
    b->z = 0;
    if (b->kind == FC_BASELINE_FRIEDLAND_PARK) {
        /* â(0) = z(0) - k |w(0)|^mu with w taken as 0 before the first sample */
        b->z = b->cfg.friedland_park.initial_estimate;
        b->estimate = b->cfg.friedland_park.initial_estimate;
    }
}

void fc_baseline_restart(fc_baseline_t *b)
{
    b->history = 0;
    b->velocity_past = 0;
    b->torque_past = 0;
    if (b->kind == FC_BASELINE_FRIEDLAND_PARK) {
        b->z = b->estimate; /* the learned â is kept; w = 0 at rest */
    } else {
        b->z = 0; /* the LuGre bristles start relaxed with the plant */
        b->estimate = 0;
    }
}

static fc_real_t fc_deadband_sgn(fc_real_t v, fc_real_t deadband)
{
    return FC_FABS(v) <= deadband ? 0 : fc_sgn(v);
}

/* (c) T2 = F̂_c sgn(v_s) */
static fc_real_t fc_coulomb_ff_step(const fc_coulomb_ff_config_t *c, fc_real_t reference, fc_real_t measured)
{
    fc_real_t v = c->sign_source == FC_VELOCITY_REFERENCE ? reference : measured;
    return c->coulomb * fc_deadband_sgn(v, c->deadband);
}

/* (d) LuGre observer, Canudas de Wit et al. 1995, sec. V. */
static fc_real_t fc_lugre_observer_step(fc_baseline_t *b, fc_real_t reference, fc_real_t measured)
{
    const fc_lugre_observer_config_t *c = &b->cfg.lugre;
    fc_real_t v = c->velocity_source == FC_VELOCITY_MEASURED ? measured : reference;
    fc_real_t e = measured - reference; /* e = w - w_d */
    fc_real_t av = FC_FABS(v);
    /* g(v) = F_c + (F_s - F_c) exp(-|v/w_s|^delta) >= F_c > 0 */
    fc_real_t g =
        c->coulomb + (c->breakaway - c->coulomb) * FC_EXP(-FC_POW(av / c->stribeck_velocity, c->stribeck_exponent));
    fc_real_t lambda = c->stiffness * av / g; /* >= 0 [1/s] */
    fc_real_t drive = v - c->gain * e;        /* [rad/s] */
    /* dẑ/dt = v - sigma0 |v| ẑ / g(v) - k e */
    fc_real_t zdot = drive - lambda * b->z;
    /* F̂ = sigma0 ẑ + sigma1 dẑ/dt + sigma2 v */
    fc_real_t estimate = c->stiffness * b->z + c->damping * zdot + c->viscous * v;
    /* exact solution of dẑ/dt = drive - lambda ẑ over Ts (v, e held):
     * ẑ <- ẑ e^{-lambda Ts} + drive (1 - e^{-lambda Ts}) / lambda */
    fc_real_t x = lambda * b->period;
    if (x > FC_R(1e-6)) {
        fc_real_t decay = FC_EXP(-x);
        b->z = b->z * decay + drive * (1 - decay) / lambda;
    } else {
        b->z += b->period * zdot;
    }
    /* while v = 0 (lambda = 0) a persistent error makes ẑ grow linearly (the -k e term acts
     * like an integrator); keep |ẑ| <= 10 F_s / sigma0, ten times the largest steady state */
    {
        fc_real_t zmax = 10 * c->breakaway / c->stiffness;
        b->z = fc_clamp(b->z, -zmax, zmax);
    }
    b->estimate = estimate;
    return estimate;
}

/* (e) Friedland-Park reduced-order observer of the Coulomb level. */
static fc_real_t fc_friedland_park_step(fc_baseline_t *b, fc_real_t measured)
{
    const fc_friedland_park_config_t *c = &b->cfg.friedland_park;
    fc_real_t ahat;
    if (b->history) {
        /* z(k) = z(k-1) + Ts k mu |w|^{mu-1} [u - B w - â sgn(w)] sgn(w) / J, at sample k-1 */
        fc_real_t w = b->velocity_past;
        fc_real_t s = fc_sgn(w);
        if (s != 0) {
            fc_real_t aw = FC_FABS(w);
            fc_real_t base = c->exponent < 1 && aw < c->velocity_floor ? c->velocity_floor : aw;
            fc_real_t rate = c->gain * c->exponent * FC_POW(base, c->exponent - 1) / c->inertia;
            fc_real_t step = fc_clamp(rate * b->period, 0, 1);                          /* no Euler overshoot */
            fc_real_t innovation = (b->torque_past - c->damping * w) * s - b->estimate; /* [N·m] */
            b->z += step * innovation;
        }
    }
    /* â = z - k |w|^mu, projected onto [0, limit] (z moved with it): a Coulomb level is >= 0 */
    {
        fc_real_t shift = c->gain * FC_POW(FC_FABS(measured), c->exponent);
        if (!FC_ISFINITE(shift) || !FC_ISFINITE(b->z)) {
            b->z = b->estimate; /* keep the last good estimate (shift overflowed) */
            ahat = b->estimate;
        } else {
            ahat = b->z - shift;
            if (ahat > c->estimate_limit || ahat < 0) {
                ahat = fc_clamp(ahat, 0, c->estimate_limit);
                b->z = ahat + shift;
            }
        }
    }
    b->estimate = ahat;
    /* T2 = â sgn(w) */
    return ahat * fc_deadband_sgn(measured, c->deadband);
}

fc_real_t fc_baseline_step(fc_baseline_t *b, fc_real_t reference, fc_real_t measured)
{
    if (!FC_ISFINITE(reference) || !FC_ISFINITE(measured))
        return 0;
    switch (b->kind) {
    case FC_BASELINE_COULOMB_FF:
        return fc_coulomb_ff_step(&b->cfg.coulomb_ff, reference, measured);
    case FC_BASELINE_LUGRE_OBSERVER:
        return fc_lugre_observer_step(b, reference, measured);
    case FC_BASELINE_FRIEDLAND_PARK:
        return fc_friedland_park_step(b, measured);
    }
    return 0;
}

void fc_baseline_record(fc_baseline_t *b, fc_real_t applied_torque, fc_real_t measured)
{
    b->torque_past = FC_ISFINITE(applied_torque) ? applied_torque : 0;
    b->velocity_past = FC_ISFINITE(measured) ? measured : 0;
    b->history = 1;
}
