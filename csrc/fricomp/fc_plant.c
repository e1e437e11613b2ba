#include "fc_plant.h"
#include "fc_math.h"

/* The rare paths are kept out of line so the paper's path in fc_plant_step stays as small as it was. */
#if defined(__GNUC__)
#define FC_NOINLINE __attribute__((noinline))
#define FC_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define FC_NOINLINE
#define FC_ALWAYS_INLINE inline
#endif

/* Bisection iterations when locating a zero crossing of w inside one RK4 step:
 * enough to reach the precision of fc_real_t from any step size. */
#ifdef FC_USE_FLOAT
#define FC_CROSSING_ITERATIONS 30
#else
#define FC_CROSSING_ITERATIONS 60
#endif
/* A sub-step can contain at most a stop, a breakaway and one more stop;
 * this bounds the loop against pathological parameter sets. */
#define FC_MAX_EVENTS_PER_SUBSTEP 8

typedef struct {
    fc_real_t position, velocity, bristle;
} fc_plant_state_t;

/* Relative size below which a friction term is lost in the rounding of fc_real_t. */
#ifdef FC_USE_FLOAT
#define FC_NEGLIGIBLE FC_R(1e-8)
#else
#define FC_NEGLIGIBLE FC_R(1e-17)
#endif

/* The speed from which a memoryless model is F + F_v w on the side of `direction`
 * (0 for every speed, < 0 for never), and that F. */
static fc_real_t fc_linear_speed(const fc_friction_config_t *f, int direction)
{
    const fc_friction_side_t *s = (f->model == FC_FRICTION_ASYMMETRIC && direction < 0) ? &f->negative : &f->positive;
    switch (f->model) {
    case FC_FRICTION_NONE:
    case FC_FRICTION_COULOMB:
        return 0;
    case FC_FRICTION_STRIBECK:
    case FC_FRICTION_ASYMMETRIC:
        if (s->breakaway <= s->coulomb)
            return 0;
        /* (F_s - F_c) exp(-(w/w_s)^delta) <= eps F_s */
        return s->stribeck_velocity *
               FC_POW((fc_real_t)log((double)((s->breakaway - s->coulomb) / (FC_NEGLIGIBLE * s->breakaway))),
                      FC_R(1.0) / s->stribeck_exponent);
    case FC_FRICTION_TABLE:
        return f->table_velocity[f->table_size - 1];
    case FC_FRICTION_TANH:
        /* 1 - tanh(x) < 2 exp(-2x) */
        return f->tanh_velocity * FC_R(0.5) * (fc_real_t)log((double)(FC_R(2.0) / FC_NEGLIGIBLE));
    default:
        return -1;
    }
}

static fc_real_t fc_linear_force(const fc_friction_config_t *f, int direction)
{
    const fc_friction_side_t *s = (f->model == FC_FRICTION_ASYMMETRIC && direction < 0) ? &f->negative : &f->positive;
    switch (f->model) {
    case FC_FRICTION_NONE:
        return 0;
    case FC_FRICTION_TABLE:
        return f->table_torque[f->table_size - 1];
    default:
        return s->coulomb;
    }
}

static fc_real_t fc_side_viscous(const fc_friction_config_t *f, int side)
{
    if (f->model == FC_FRICTION_NONE)
        return 0;
    return (f->model == FC_FRICTION_ASYMMETRIC && side == 1) ? f->negative.viscous : f->positive.viscous;
}

/* A stable RK4 sub-step keeps lambda h at most this (RK4's real-axis limit is 2.78). */
#define FC_STIFF_STEP FC_R(1.0)

#ifdef FC_USE_FLOAT
#define FC_EXPM1 expm1f
#define FC_CEIL ceilf
#else
#define FC_EXPM1 expm1
#define FC_CEIL ceil
#endif

/* Sub-steps that keep lambda h <= FC_STIFF_STEP for a rate bound lambda [1/s] over dt. */
static int32_t fc_stiff_substeps(fc_real_t lambda, fc_real_t dt)
{
    fc_real_t n = FC_CEIL(lambda * dt / FC_STIFF_STEP);
    /* both ends clamped before the conversion: a negative or NaN product (a dt <= 0 given
     * to fc_plant_step) must not reach an out-of-range float -> int cast (UB) */
    if (!(n >= FC_R(1.0)))
        return 1;
    return !(n < (fc_real_t)FC_MAX_SUBSTEPS) ? FC_MAX_SUBSTEPS : (int32_t)n;
}

/* The period-dependent constants of the exact solution, recomputed only when dt changes. */
static void fc_plant_cache(fc_plant_t *p, fc_real_t dt)
{
    int side;
    int32_t n = fc_stiff_substeps(p->stiff_rate, dt);
    p->cached_substeps = n > p->cfg.substeps ? n : p->cfg.substeps;
    if (p->cfg.torque_lag > 0) {
        /* RK4 samples the lag's e^{-t/tau} at 0, h/2 and h: h <= tau/4 keeps that quadrature
         * to ~1e-6 of the torque's transient (a lag much faster than the sub-step is otherwise
         * integrated as if its impulse were 12 % larger) */
        int32_t nl = fc_stiff_substeps(FC_R(4.0) * FC_STIFF_STEP / p->cfg.torque_lag, dt);
        if (nl > p->cached_substeps)
            p->cached_substeps = nl;
        p->lag_decay = FC_EXP(-dt / p->cfg.torque_lag);
        p->lag_h = -1;
    }
    for (side = 0; side < 2; ++side) {
        fc_real_t k = p->cfg.damping + fc_side_viscous(&p->cfg.friction, side);
        p->decay[side] = FC_EXP(-k * dt / p->cfg.inertia);
        p->inv_k[side] = k > 0 ? FC_R(1.0) / k : 0;
        p->lag[side] = k > 0 ? p->cfg.inertia / k * (FC_R(1.0) - p->decay[side]) : 0;
    }
    p->cached_dt = dt;
}

/* One whole period by the exact solution of the linear ODE, if it stays in the
 * affine region; returns 0 (state untouched) otherwise. */
static FC_ALWAYS_INLINE int fc_plant_exact_step(fc_plant_t *p, fc_real_t u, fc_real_t dt)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    const fc_real_t w0 = p->velocity;
    const int direction = w0 < 0 ? -1 : 1, side = w0 < 0 ? 1 : 0;
    const fc_real_t limit = p->linear_speed[side];
    fc_real_t force, drive, w1, theta1;
    if (p->stuck || limit < 0 || (f->model != FC_FRICTION_NONE && (fc_real_t)direction * w0 <= limit))
        return 0;
    force = (fc_real_t)direction * fc_linear_force(f, direction);
    /* J w' = drive - k w, drive = u - direction F, k = B + F_v */
    drive = u - force;
    if (p->inv_k[side] > 0) {
        /* w(t) = w_inf + (w0 - w_inf) e^{-t/tau};  theta(t) = theta0 + w_inf t + (w0 - w_inf) tau (1 - e^{-t/tau}) */
        fc_real_t winf = drive * p->inv_k[side];
        w1 = winf + (w0 - winf) * p->decay[side];
        theta1 = p->position + winf * dt + (w0 - winf) * p->lag[side];
    } else {
        fc_real_t acc = drive / p->cfg.inertia;
        w1 = w0 + acc * dt;
        theta1 = p->position + w0 * dt + FC_R(0.5) * acc * dt * dt;
    }
    if (f->model != FC_FRICTION_NONE && (fc_real_t)direction * w1 <= limit)
        return 0; /* leaves the affine region (or reverses): integrate it properly */
    p->velocity = w1;
    p->position = theta1;
    p->friction_torque = force + fc_side_viscous(f, side) * w1;
    return 1;
}

/* The exact step with the torque lag: J w' = drive + d0 e^{-t/tau} - k w, where
 * drive = T_c - T_d - direction F and d0 = T(0) - T_c. Returns 0 (state untouched)
 * when the period may leave the affine region or the solution is ill-conditioned. */
static int fc_plant_exact_lag(fc_plant_t *p, fc_real_t net, fc_real_t d0, fc_real_t dt)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    const fc_real_t w0 = p->velocity, tau = p->cfg.torque_lag, eb = p->lag_decay;
    const int direction = w0 < 0 ? -1 : 1, side = w0 < 0 ? 1 : 0;
    const fc_real_t limit = p->linear_speed[side];
    const fc_real_t one_minus_eb = -FC_EXPM1(-dt / tau);
    fc_real_t force, drive, w1, theta1, slope0, slope1;
    if (p->stuck || limit < 0 || (f->model != FC_FRICTION_NONE && (fc_real_t)direction * w0 <= limit))
        return 0;
    force = (fc_real_t)direction * fc_linear_force(f, direction);
    drive = net - force;
    if (p->inv_k[side] > 0) {
        /* w(t) = w_inf + A e^{-kt/J} + C e^{-t/tau}, C (k - J/tau) = d0, A = w0 - w_inf - C */
        const fc_real_t k = FC_R(1.0) / p->inv_k[side], jb = p->cfg.inertia / tau;
        fc_real_t winf, c, a;
        if (FC_FABS(k - jb) < FC_R(1e-2) * (k + jb))
            return 0; /* k/J close to 1/tau: A and C nearly cancel, let RK4 do it */
        winf = drive * p->inv_k[side];
        c = d0 / (k - jb);
        a = w0 - winf - c;
        w1 = winf + a * p->decay[side] + c * eb;
        theta1 = p->position + winf * dt + a * p->lag[side] + c * tau * one_minus_eb;
        /* J dw/dt = -k A e^{-kt/J} - (J/tau) C e^{-t/tau} at both ends */
        slope0 = -k * a - jb * c;
        slope1 = -k * a * p->decay[side] - jb * c * eb;
    } else {
        /* k = 0: J w' = drive + d0 e^{-t/tau} */
        w1 = w0 + (drive * dt + d0 * tau * one_minus_eb) * p->inv_inertia;
        theta1 = p->position + w0 * dt +
                 (FC_R(0.5) * drive * dt * dt + d0 * tau * (dt - tau * one_minus_eb)) * p->inv_inertia;
        slope0 = drive + d0;
        slope1 = drive + d0 * eb;
    }
    if (f->model != FC_FRICTION_NONE) {
        /* dw/dt changes sign at most once: the same sign at both ends makes w monotone */
        if ((slope0 < 0 && slope1 > 0) || (slope0 > 0 && slope1 < 0) || (fc_real_t)direction * w1 <= limit)
            return 0;
    }
    p->velocity = w1;
    p->position = theta1;
    p->friction_torque = force + fc_side_viscous(f, side) * w1;
    return 1;
}

fc_plant_config_t fc_plant_default_config(void)
{
    fc_plant_config_t cfg;
    cfg.inertia = FC_R(0.0143);
    cfg.damping = FC_R(0.9385);
    cfg.torque_limit = 10;
    cfg.substeps = 10;
    cfg.initial_velocity = 0;
    cfg.friction = fc_friction_default_config();
    cfg.torque_lag = 0;
    cfg.delay = 0;
    cfg.armature.mode = FC_ARMATURE_OFF;
    cfg.armature.inductance = FC_R(2e-3);
    cfg.armature.resistance = 1;
    cfg.armature.torque_constant = FC_R(0.5);
    cfg.armature.emf_constant = FC_R(0.5);
    cfg.armature.voltage_limit = 48;
    cfg.armature.current_kp = FC_R(6.283185307179586); /* 2 pi 500 Hz x L */
    cfg.armature.current_ki = FC_R(3141.592653589793); /* 2 pi 500 Hz x R */
    return cfg;
}

#define F(name, rule) FC_FIELD(FC_PATH_PLANT, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

static fc_status_t fc_actuator_validate(const fc_plant_config_t *cfg, const char **field)
{
    const fc_armature_config_t *a = &cfg->armature;
    if (!FC_ISFINITE(cfg->torque_lag))
        return fc_reject(field, FIN("torque_lag"), FC_ERR_NONFINITE);
    if (cfg->torque_lag < 0)
        return fc_reject(field, F("torque_lag", "must be >= 0"), FC_ERR_ACTUATOR);
    if (cfg->delay < 0)
        return fc_reject(field, F("delay", "must be >= 0"), FC_ERR_ACTUATOR);
    if (cfg->delay > FC_MAX_DELAY)
        return fc_reject(field, F("delay", "must be <= " FC_STR(FC_MAX_DELAY)), FC_ERR_ACTUATOR);
    if (a->mode == FC_ARMATURE_OFF)
        return FC_OK;
    if (a->mode != FC_ARMATURE_CURRENT_PI && a->mode != FC_ARMATURE_VOLTAGE)
        return fc_reject(field, F("armature.mode", "unknown armature mode"), FC_ERR_ACTUATOR);
    if (!FC_ISFINITE(a->inductance))
        return fc_reject(field, FIN("armature.inductance"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(a->resistance))
        return fc_reject(field, FIN("armature.resistance"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(a->torque_constant))
        return fc_reject(field, FIN("armature.torque_constant"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(a->emf_constant))
        return fc_reject(field, FIN("armature.emf_constant"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(a->current_kp))
        return fc_reject(field, FIN("armature.current_kp"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(a->current_ki))
        return fc_reject(field, FIN("armature.current_ki"), FC_ERR_NONFINITE);
    if (FC_ISNAN_OR_NEG_INF(a->voltage_limit))
        return fc_reject(field, F("armature.voltage_limit", "must be a number > 0 (inf = none)"), FC_ERR_NONFINITE);
    /* the lag is the current loop the circuit replaces: one or the other */
    if (cfg->torque_lag > 0)
        return fc_reject(field, F("torque_lag", "must be 0 with the armature circuit"), FC_ERR_ACTUATOR);
    if (!(a->inductance > 0))
        return fc_reject(field, F("armature.inductance", "must be > 0"), FC_ERR_ACTUATOR);
    if (a->resistance < 0)
        return fc_reject(field, F("armature.resistance", "must be >= 0"), FC_ERR_ACTUATOR);
    if (!(a->torque_constant > 0))
        return fc_reject(field, F("armature.torque_constant", "must be > 0"), FC_ERR_ACTUATOR);
    if (a->emf_constant < 0)
        return fc_reject(field, F("armature.emf_constant", "must be >= 0"), FC_ERR_ACTUATOR);
    if (!(a->voltage_limit > 0))
        return fc_reject(field, F("armature.voltage_limit", "must be > 0"), FC_ERR_ACTUATOR);
    if (a->current_kp < 0)
        return fc_reject(field, F("armature.current_kp", "must be >= 0"), FC_ERR_ACTUATOR);
    if (a->current_ki < 0)
        return fc_reject(field, F("armature.current_ki", "must be >= 0"), FC_ERR_ACTUATOR);
    return FC_OK;
}

#define FC_STIFF_RULE(what)                                                                                            \
    what " for the plant integrator at this period even with " FC_STR(FC_MAX_SUBSTEPS) " RK4 sub-steps"

/* Bounds of the fastest mode (see "Stiffness" in fc_plant.h): the speed-independent rate [1/s], its
 * growth with |w| into *per_speed, and in *member the report naming the member whose term dominates
 * it (NULL when that is the damping B + F_v (+ sigma_1) over J: then the period is what to change). */
static fc_real_t fc_plant_stiff_rate(const fc_plant_config_t *c, fc_real_t *per_speed, const char **member)
{
    const fc_friction_config_t *f = &c->friction;
    fc_real_t viscous = f->model == FC_FRICTION_NONE ? 0 : f->positive.viscous;
    fc_real_t damping, lambda, term, largest;
    *per_speed = 0;
    if (f->model == FC_FRICTION_ASYMMETRIC && f->negative.viscous > viscous)
        viscous = f->negative.viscous;
    damping = c->damping + viscous + (f->model == FC_FRICTION_LUGRE ? f->damping : 0);
    lambda = largest = damping / c->inertia;
    *member = 0;
    if (fc_friction_is_dynamic(f)) {
        fc_real_t alpha = f->model == FC_FRICTION_DAHL ? f->dahl_exponent : FC_R(1.0);
        term = FC_SQRT(f->stiffness / c->inertia);
        lambda += term;
        if (term >= largest) {
            largest = term;
            *member = F("friction.stiffness", FC_STIFF_RULE("too stiff"));
        }
        /* d(dz/dt)/dz while sliding: sigma0 |w| / g (LuGre, g >= F_c); Dahl alpha 2^(alpha-1) sigma0 |w| / F_c */
        *per_speed = alpha * FC_POW(FC_R(2.0), alpha - 1) * f->stiffness / f->positive.coulomb;
    }
    if (f->model == FC_FRICTION_TANH) {
        term = f->positive.coulomb / (f->tanh_velocity * c->inertia);
        lambda += term;
        if (term >= largest) {
            largest = term;
            *member = F("friction.tanh_velocity", FC_STIFF_RULE("too small"));
        }
    }
    if (c->armature.mode != FC_ARMATURE_OFF) {
        const fc_armature_config_t *a = &c->armature;
        fc_real_t kp = a->mode == FC_ARMATURE_CURRENT_PI ? a->current_kp : 0;
        fc_real_t ki = a->mode == FC_ARMATURE_CURRENT_PI ? a->current_ki : 0;
        /* x4: the electrical transient follows every command change, so the sub-step is
         * set for accuracy (lambda h <= 1/4), not only for stability, as for the lag */
        term = FC_R(4.0) * ((a->resistance + kp) / a->inductance + FC_SQRT(ki / a->inductance) +
                            FC_SQRT(a->torque_constant * a->emf_constant / (a->inductance * c->inertia)));
        lambda += term;
        if (term >= largest) {
            largest = term;
            *member = F("armature.inductance", FC_STIFF_RULE("too small"));
        }
    }
    return lambda;
}

static void fc_plant_stiffness(fc_plant_t *p)
{
    const char *member;
    p->stiff_rate = fc_plant_stiff_rate(&p->cfg, &p->stiff_rate_per_speed, &member);
}

fc_status_t fc_plant_check_period(const fc_plant_t *plant, fc_real_t dt)
{
    if (!plant)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(dt) || !(dt > 0))
        return FC_ERR_PERIOD;
    if (!(plant->stiff_rate * dt / (fc_real_t)FC_MAX_SUBSTEPS <= FC_STIFF_STEP))
        return FC_ERR_STIFF;
    return FC_OK;
}

fc_status_t fc_plant_validate(const fc_plant_config_t *cfg, const char **field)
{
    fc_status_t st;
    const char *f = 0;
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(cfg->inertia))
        return fc_reject(field, FIN("inertia"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->damping))
        return fc_reject(field, FIN("damping"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->initial_velocity))
        return fc_reject(field, FIN("initial_velocity"), FC_ERR_NONFINITE);
    if (FC_ISNAN_OR_NEG_INF(cfg->torque_limit))
        return fc_reject(field, F("torque_limit", "must be a number > 0 (inf = none)"), FC_ERR_NONFINITE);
    if (cfg->inertia <= 0)
        return fc_reject(field, F("inertia", "must be > 0"), FC_ERR_INERTIA);
    if (cfg->damping < 0)
        return fc_reject(field, F("damping", "must be >= 0"), FC_ERR_DAMPING);
    if (!(cfg->torque_limit > 0))
        return fc_reject(field, F("torque_limit", "must be > 0"), FC_ERR_LIMIT);
    if (cfg->substeps < 1)
        return fc_reject(field, F("substeps", "must be >= 1"), FC_ERR_SUBSTEPS);
    if (cfg->substeps > FC_MAX_SUBSTEPS)
        return fc_reject(field, F("substeps", "must be <= " FC_STR(FC_MAX_SUBSTEPS)), FC_ERR_SUBSTEPS);
    st = fc_friction_validate(&cfg->friction, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_FRICTION, FC_PATH_PLANT), st);
    return fc_actuator_validate(cfg, field);
}

fc_status_t fc_plant_validate_period(const fc_plant_config_t *cfg, fc_real_t dt, const char **field)
{
    fc_real_t per_speed;
    const char *member;
    fc_status_t st = fc_plant_validate(cfg, field);
    if (st != FC_OK)
        return st;
    if (!FC_ISFINITE(dt) || !(dt > 0))
        return FC_ERR_PERIOD;
    /* the test of fc_plant_check_period, on the rate fc_plant_init derives */
    if (!(fc_plant_stiff_rate(cfg, &per_speed, &member) * dt / (fc_real_t)FC_MAX_SUBSTEPS <= FC_STIFF_STEP))
        return fc_reject(field, member, FC_ERR_STIFF);
    return FC_OK;
}

fc_status_t fc_plant_init(fc_plant_t *plant, const fc_plant_config_t *cfg)
{
    fc_status_t st;
    if (!plant || !cfg)
        return FC_ERR_NULL;
    st = fc_plant_validate(cfg, 0);
    if (st != FC_OK)
        return st;
    plant->cfg = *cfg;
    plant->has_actuator = cfg->torque_lag > 0 || cfg->armature.mode != FC_ARMATURE_OFF;
    fc_plant_stiffness(plant);
    plant->general = plant->has_actuator || plant->stiff_rate_per_speed > 0;
    plant->command_limit = cfg->armature.mode == FC_ARMATURE_VOLTAGE ? cfg->armature.voltage_limit : cfg->torque_limit;
    plant->linear_speed[0] = fc_linear_speed(&cfg->friction, 1);
    plant->linear_speed[1] = fc_linear_speed(&cfg->friction, -1);
    plant->cached_dt = -1;
    plant->inv_inertia = FC_R(1.0) / cfg->inertia;
    {
        /* The RK4 sub-steps near zero speed evaluate the Stribeck curve four times each;
         * with its constants at hand and delta = 2 (the usual Gaussian curve) it is one
         * exp, no call and no division. Other models take the general path. */
        const fc_friction_config_t *f = &cfg->friction;
        const fc_friction_side_t *sides[2];
        int side;
        sides[0] = &f->positive;
        sides[1] = f->model == FC_FRICTION_ASYMMETRIC ? &f->negative : &f->positive;
        plant->gaussian_stribeck = (f->model == FC_FRICTION_STRIBECK || f->model == FC_FRICTION_ASYMMETRIC) &&
                                   sides[0]->stribeck_exponent == 2 && sides[1]->stribeck_exponent == 2;
        for (side = 0; side < 2; ++side) {
            plant->curve[side][0] = sides[side]->coulomb;
            plant->curve[side][1] = sides[side]->breakaway - sides[side]->coulomb;
            plant->curve[side][2] = FC_R(1.0) / sides[side]->stribeck_velocity;
            plant->curve[side][3] = sides[side]->viscous;
        }
    }
    fc_plant_reset(plant);
    return FC_OK;
}

void fc_plant_reset(fc_plant_t *plant)
{
    int32_t i;
    plant->velocity = plant->cfg.initial_velocity;
    plant->position = 0;
    plant->bristle = 0;
    plant->stuck = fc_friction_has_stiction(&plant->cfg.friction) && plant->velocity == 0;
    plant->friction_torque = 0;
    plant->applied_torque = 0;
    plant->shaft_torque = 0;
    plant->current = 0;
    plant->current_integral = 0;
    plant->faults = 0;
    plant->fault_signal = FC_PLANT_SIGNAL_NONE;
    plant->delay_head = 0;
    for (i = 0; i < FC_MAX_DELAY; ++i)
        plant->delay_line[i] = 0;
}

/* Derivatives of (theta, w, z). For stiction models the kinetic branch of
 * `direction` is used, so the flow is smooth up to and through w = 0 and the
 * crossing can be located on it. */
static void fc_plant_rate(const fc_plant_t *p, const fc_plant_state_t *s, fc_real_t u, int direction,
                          fc_plant_state_t *ds)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    fc_real_t tf;
    ds->position = s->velocity;
    ds->bristle = 0;
    if (p->gaussian_stribeck) {
        /* T_f = d [F_c + (F_s - F_c) exp(-(w/w_s)^2)] + F_v w on the branch of `direction` */
        const fc_real_t *c = p->curve[direction < 0 ? 1 : 0];
        fc_real_t r = s->velocity * c[2];
        tf = (fc_real_t)direction * (c[0] + c[1] * FC_EXP(-r * r)) + c[3] * s->velocity;
    } else if (fc_friction_is_dynamic(f)) {
        ds->bristle = fc_friction_state_rate(f, s->bristle, s->velocity);
        tf = fc_friction_dynamic(f, s->bristle, s->velocity);
    } else if (f->model == FC_FRICTION_NONE) {
        tf = 0;
    } else {
        tf = fc_friction_kinetic(f, s->velocity, direction);
    }
    /* J dw/dt = -B w + T - T_d - T_f   (eq. 1) */
    ds->velocity = (u - p->cfg.damping * s->velocity - tf) * p->inv_inertia;
}

static void fc_rk4(const fc_plant_t *p, const fc_plant_state_t *s, fc_real_t u, int direction, fc_real_t h,
                   fc_plant_state_t *out)
{
    fc_plant_state_t k1, k2, k3, k4, t;
    fc_real_t hh = h * FC_R(0.5);
    fc_plant_rate(p, s, u, direction, &k1);
    t.position = s->position + hh * k1.position;
    t.velocity = s->velocity + hh * k1.velocity;
    t.bristle = s->bristle + hh * k1.bristle;
    fc_plant_rate(p, &t, u, direction, &k2);
    t.position = s->position + hh * k2.position;
    t.velocity = s->velocity + hh * k2.velocity;
    t.bristle = s->bristle + hh * k2.bristle;
    fc_plant_rate(p, &t, u, direction, &k3);
    t.position = s->position + h * k3.position;
    t.velocity = s->velocity + h * k3.velocity;
    t.bristle = s->bristle + h * k3.bristle;
    fc_plant_rate(p, &t, u, direction, &k4);
    /* x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4) */
    out->position = s->position + h / 6 * (k1.position + 2 * k2.position + 2 * k3.position + k4.position);
    out->velocity = s->velocity + h / 6 * (k1.velocity + 2 * k2.velocity + 2 * k3.velocity + k4.velocity);
    out->bristle = s->bristle + h / 6 * (k1.bristle + 2 * k2.bristle + 2 * k3.bristle + k4.bristle);
}

/* One sub-step of length h for a stiction model: stick/slip decided exactly at w = 0. */
static FC_ALWAYS_INLINE void fc_substep_stiction(fc_plant_t *p, fc_plant_state_t *s, fc_real_t u, fc_real_t h)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    fc_real_t remaining = h;
    int events;
    for (events = 0; events < FC_MAX_EVENTS_PER_SUBSTEP && remaining > 0; ++events) {
        int direction;
        fc_plant_state_t next;
        if (p->stuck) {
            /* At rest static friction balances u up to the breakaway level of each side. */
            if (u <= fc_friction_breakaway(f, 1) && u >= -fc_friction_breakaway(f, -1)) {
                p->friction_torque = u;
                return;
            }
            p->stuck = 0;
            s->velocity = 0;
            direction = u > 0 ? 1 : -1;
        } else {
            direction = s->velocity > 0 ? 1 : -1;
        }
        fc_rk4(p, s, u, direction, remaining, &next);
        if (next.velocity * (fc_real_t)direction > 0) {
            *s = next; /* moving: fc_plant_step logs the friction once, at the end of the period */
            return;
        }
        /* w reaches 0 inside the step: bisect for the crossing time on the RK4 flow. */
        {
            fc_real_t lo = 0, hi = remaining;
            int i;
            for (i = 0; i < FC_CROSSING_ITERATIONS; ++i) {
                fc_real_t mid = FC_R(0.5) * (lo + hi);
                fc_rk4(p, s, u, direction, mid, &next);
                if (next.velocity * (fc_real_t)direction > 0)
                    lo = mid;
                else
                    hi = mid;
            }
            fc_rk4(p, s, u, direction, hi, &next);
            s->position = next.position;
            s->velocity = 0;
            remaining -= hi;
            p->stuck = 1;
            p->friction_torque = fc_clamp(u, -fc_friction_breakaway(f, -1), fc_friction_breakaway(f, 1));
        }
    }
}

/* The paper's ideal actuator: u = T - T_d constant over the period. */
static FC_ALWAYS_INLINE void fc_plant_advance_ideal(fc_plant_t *plant, fc_real_t u, fc_real_t dt, int32_t substeps)
{
    const fc_friction_config_t *f = &plant->cfg.friction;
    fc_real_t h = dt / (fc_real_t)substeps;
    fc_plant_state_t s;
    int32_t i;
    if (fc_plant_exact_step(plant, u, dt))
        return;
    if (plant->stuck && u <= fc_friction_breakaway(f, 1) && u >= -fc_friction_breakaway(f, -1)) {
        /* held by stiction for the whole period: u is constant over it (zero-order hold) */
        plant->friction_torque = u;
        return;
    }
    s.position = plant->position;
    s.velocity = plant->velocity;
    s.bristle = plant->bristle;
    if (fc_friction_has_stiction(f)) {
        for (i = 0; i < substeps; ++i)
            fc_substep_stiction(plant, &s, u, h);
        if (!plant->stuck) /* (a stuck shaft's static friction was set when it stuck) */
            plant->friction_torque = fc_friction_kinetic(f, s.velocity, s.velocity > 0 ? 1 : -1);
    } else {
        for (i = 0; i < substeps; ++i)
            fc_rk4(plant, &s, u, 1, h, &s);
        plant->friction_torque = fc_friction_is_dynamic(f) ? fc_friction_dynamic(f, s.bristle, s.velocity)
                                                           : fc_friction_kinetic(f, s.velocity, 1);
    }
    plant->position = s.position;
    plant->velocity = s.velocity;
    plant->bristle = s.bristle;
}

/* ---- actuator dynamics: torque lag or armature circuit ---- */

/* Mechanical state plus the actuator's: `drive` is T - T_c for the lag (known in
 * closed form, d(t) = d(0) e^{-t/tau}) and the current i for the armature;
 * `integral` the drive's current-PI state [V]. */
typedef struct {
    fc_plant_state_t m;
    fc_real_t drive, integral;
} fc_act_state_t;

/* What is held over the period: the command (T_c [N·m], or V [V] in voltage mode) and the load. */
typedef struct {
    fc_real_t command, load, current_reference;
} fc_act_input_t;

/* Net shaft torque T(t) - T_d at a state. */
static fc_real_t fc_act_net(const fc_plant_t *p, const fc_act_input_t *in, const fc_act_state_t *s)
{
    if (p->cfg.armature.mode == FC_ARMATURE_OFF)
        return in->command + s->drive - in->load;
    return p->cfg.armature.torque_constant * s->drive - in->load;
}

static int fc_act_holds(const fc_plant_t *p, fc_real_t u)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    return u <= fc_friction_breakaway(f, 1) && u >= -fc_friction_breakaway(f, -1);
}

/* exp(-h/2tau), exp(-h/tau): from the cache for the regular sub-step, else computed. */
static void fc_lag_factors(const fc_plant_t *p, fc_real_t h, fc_real_t *eh2, fc_real_t *eh)
{
    if (h == p->lag_h) {
        *eh2 = p->lag_eh2;
        *eh = p->lag_eh;
    } else {
        *eh2 = FC_EXP(-FC_R(0.5) * h / p->cfg.torque_lag);
        *eh = *eh2 * *eh2;
    }
}

/* Armature derivatives; direction 0 = shaft held at rest (w = 0, mechanics frozen). */
static void fc_armature_rate(const fc_plant_t *p, const fc_act_input_t *in, const fc_act_state_t *s, int direction,
                             fc_act_state_t *ds)
{
    const fc_armature_config_t *a = &p->cfg.armature;
    fc_real_t w = direction ? s->m.velocity : 0, i = s->drive, v;
    if (a->mode == FC_ARMATURE_VOLTAGE) {
        v = in->command;
        ds->integral = 0;
    } else {
        /* V = sat(kp e + x), dx/dt = ki e unless saturated and e pushes further (conditional integration) */
        fc_real_t e = in->current_reference - i, vu = a->current_kp * e + s->integral;
        v = fc_clamp(vu, -a->voltage_limit, a->voltage_limit);
        ds->integral = (v != vu && vu * e > 0) ? 0 : a->current_ki * e;
    }
    /* L di/dt = V - R i - K_e w */
    ds->drive = (v - a->resistance * i - a->emf_constant * w) / a->inductance;
    if (direction) {
        fc_plant_rate(p, &s->m, a->torque_constant * i - in->load, direction, &ds->m);
    } else {
        ds->m.position = 0;
        ds->m.velocity = 0;
        ds->m.bristle = 0;
    }
}

static void fc_act_axpy(const fc_act_state_t *s, fc_real_t h, const fc_act_state_t *k, fc_act_state_t *out)
{
    out->m.position = s->m.position + h * k->m.position;
    out->m.velocity = s->m.velocity + h * k->m.velocity;
    out->m.bristle = s->m.bristle + h * k->m.bristle;
    out->drive = s->drive + h * k->drive;
    out->integral = s->integral + h * k->integral;
}

/* One RK4 step of length h on the branch of `direction` (0: held at rest). */
static void fc_rk4_act(const fc_plant_t *p, const fc_act_input_t *in, const fc_act_state_t *s, int direction,
                       fc_real_t h, fc_act_state_t *out)
{
    fc_real_t hh = h * FC_R(0.5);
    if (p->cfg.armature.mode == FC_ARMATURE_OFF) {
        /* torque lag: the stage torques from the closed form of d(t) */
        fc_real_t eh2, eh, net = in->command - in->load, d = s->drive;
        fc_plant_state_t k1, k2, k3, k4, t;
        fc_lag_factors(p, h, &eh2, &eh);
        out->drive = d * eh;
        out->integral = 0;
        if (!direction) {
            out->m = s->m;
            return;
        }
        fc_plant_rate(p, &s->m, net + d, direction, &k1);
        t.position = s->m.position + hh * k1.position;
        t.velocity = s->m.velocity + hh * k1.velocity;
        t.bristle = s->m.bristle + hh * k1.bristle;
        fc_plant_rate(p, &t, net + d * eh2, direction, &k2);
        t.position = s->m.position + hh * k2.position;
        t.velocity = s->m.velocity + hh * k2.velocity;
        t.bristle = s->m.bristle + hh * k2.bristle;
        fc_plant_rate(p, &t, net + d * eh2, direction, &k3);
        t.position = s->m.position + h * k3.position;
        t.velocity = s->m.velocity + h * k3.velocity;
        t.bristle = s->m.bristle + h * k3.bristle;
        fc_plant_rate(p, &t, net + d * eh, direction, &k4);
        out->m.position = s->m.position + h / 6 * (k1.position + 2 * k2.position + 2 * k3.position + k4.position);
        out->m.velocity = s->m.velocity + h / 6 * (k1.velocity + 2 * k2.velocity + 2 * k3.velocity + k4.velocity);
        out->m.bristle = s->m.bristle + h / 6 * (k1.bristle + 2 * k2.bristle + 2 * k3.bristle + k4.bristle);
    } else {
        fc_act_state_t k1, k2, k3, k4, t, r;
        fc_armature_rate(p, in, s, direction, &k1);
        fc_act_axpy(s, hh, &k1, &t);
        fc_armature_rate(p, in, &t, direction, &k2);
        fc_act_axpy(s, hh, &k2, &t);
        fc_armature_rate(p, in, &t, direction, &k3);
        fc_act_axpy(s, h, &k3, &t);
        fc_armature_rate(p, in, &t, direction, &k4);
        r.m.position = k1.m.position + 2 * k2.m.position + 2 * k3.m.position + k4.m.position;
        r.m.velocity = k1.m.velocity + 2 * k2.m.velocity + 2 * k3.m.velocity + k4.m.velocity;
        r.m.bristle = k1.m.bristle + 2 * k2.m.bristle + 2 * k3.m.bristle + k4.m.bristle;
        r.drive = k1.drive + 2 * k2.drive + 2 * k3.drive + k4.drive;
        r.integral = k1.integral + 2 * k2.integral + 2 * k3.integral + k4.integral;
        fc_act_axpy(s, h / 6, &r, out);
    }
}

/* One sub-step of a stiction model under a time-varying shaft torque: a stuck
 * shaft breaks away at the located instant T(t) - T_d leaves the static band, a
 * moving one sticks at the located zero crossing if the torque there is inside it. */
static void fc_substep_act(fc_plant_t *p, const fc_act_input_t *in, fc_act_state_t *s, fc_real_t h)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    fc_real_t remaining = h;
    int events;
    for (events = 0; events < FC_MAX_EVENTS_PER_SUBSTEP && remaining > 0; ++events) {
        int direction;
        fc_act_state_t next;
        if (p->stuck) {
            fc_real_t u = fc_act_net(p, in, s);
            if (fc_act_holds(p, u)) {
                fc_rk4_act(p, in, s, 0, remaining, &next);
                if (fc_act_holds(p, fc_act_net(p, in, &next))) {
                    *s = next;
                    p->friction_torque = fc_act_net(p, in, s);
                    return;
                }
                { /* the torque leaves the band inside the step: bisect for the instant */
                    fc_real_t lo = 0, hi = remaining;
                    int i;
                    for (i = 0; i < FC_CROSSING_ITERATIONS; ++i) {
                        fc_real_t mid = FC_R(0.5) * (lo + hi);
                        fc_rk4_act(p, in, s, 0, mid, &next);
                        if (fc_act_holds(p, fc_act_net(p, in, &next)))
                            lo = mid;
                        else
                            hi = mid;
                    }
                    fc_rk4_act(p, in, s, 0, hi, &next);
                    *s = next;
                    remaining -= hi;
                    u = fc_act_net(p, in, s);
                }
            }
            p->stuck = 0;
            s->m.velocity = 0;
            direction = u > 0 ? 1 : -1;
        } else if (s->m.velocity != 0) {
            direction = s->m.velocity > 0 ? 1 : -1;
        } else {
            /* broke away exactly at the end of the previous sub-step */
            direction = fc_act_net(p, in, s) > 0 ? 1 : -1;
        }
        if (!(remaining > 0))
            return;
        fc_rk4_act(p, in, s, direction, remaining, &next);
        if (next.m.velocity * (fc_real_t)direction > 0) {
            *s = next;
            return;
        }
        { /* w reaches 0 inside the step: bisect for the crossing time on the RK4 flow */
            fc_real_t lo = 0, hi = remaining;
            int i;
            for (i = 0; i < FC_CROSSING_ITERATIONS; ++i) {
                fc_real_t mid = FC_R(0.5) * (lo + hi);
                fc_rk4_act(p, in, s, direction, mid, &next);
                if (next.m.velocity * (fc_real_t)direction > 0)
                    lo = mid;
                else
                    hi = mid;
            }
            fc_rk4_act(p, in, s, direction, hi, &next);
            *s = next;
            s->m.velocity = 0;
            remaining -= hi;
            p->stuck = 1;
            p->friction_torque =
                fc_clamp(fc_act_net(p, in, s), -fc_friction_breakaway(f, -1), fc_friction_breakaway(f, 1));
        }
    }
}

static void fc_plant_advance_actuator(fc_plant_t *p, fc_real_t applied, fc_real_t load, fc_real_t dt, int32_t substeps)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    const int lag = p->cfg.armature.mode == FC_ARMATURE_OFF;
    fc_real_t h = dt / (fc_real_t)substeps;
    fc_act_input_t in;
    fc_act_state_t s;
    int32_t i;
    in.command = applied;
    in.load = load;
    in.current_reference = lag ? 0 : applied / p->cfg.armature.torque_constant;
    s.m.position = p->position;
    s.m.velocity = p->velocity;
    s.m.bristle = p->bristle;
    s.drive = lag ? p->shaft_torque - applied : p->current;
    s.integral = p->current_integral;
    if (lag) {
        fc_real_t d_end = s.drive * p->lag_decay;
        if (fc_plant_exact_lag(p, applied - load, s.drive, dt)) {
            p->shaft_torque = applied + d_end;
            return;
        }
        /* T(t) is monotone over the period: held at both ends means held throughout */
        if (p->stuck && fc_act_holds(p, applied + s.drive - load) && fc_act_holds(p, applied + d_end - load)) {
            p->shaft_torque = applied + d_end;
            p->friction_torque = p->shaft_torque - load;
            return;
        }
        if (h != p->lag_h) {
            p->lag_h = h;
            p->lag_eh2 = FC_EXP(-FC_R(0.5) * h / p->cfg.torque_lag);
            p->lag_eh = p->lag_eh2 * p->lag_eh2;
        }
    }
    if (fc_friction_has_stiction(f)) {
        for (i = 0; i < substeps; ++i)
            fc_substep_act(p, &in, &s, h);
        if (!p->stuck)
            p->friction_torque = fc_friction_kinetic(f, s.m.velocity, s.m.velocity > 0 ? 1 : -1);
    } else {
        for (i = 0; i < substeps; ++i)
            fc_rk4_act(p, &in, &s, 1, h, &s);
        p->friction_torque = fc_friction_is_dynamic(f) ? fc_friction_dynamic(f, s.m.bristle, s.m.velocity)
                                                       : fc_friction_kinetic(f, s.m.velocity, 1);
    }
    p->position = s.m.position;
    p->velocity = s.m.velocity;
    p->bristle = s.m.bristle;
    if (lag) {
        p->shaft_torque = applied + s.drive;
    } else {
        p->current = s.drive;
        p->current_integral = s.integral;
        p->shaft_torque = p->cfg.armature.torque_constant * s.drive;
    }
}

/* A step that left the state non-finite or beyond FC_MAX_SPEED: name it, and put
 * the last finite state back (a diverged plant holds it until reset). */
static FC_NOINLINE void fc_plant_diverged(fc_plant_t *plant, const fc_act_state_t *before, fc_real_t tf0, fc_real_t ts0,
                                          int32_t stuck0)
{
    int finite = FC_ISFINITE(plant->velocity) && FC_ISFINITE(plant->position) && FC_ISFINITE(plant->current) &&
                 FC_ISFINITE(plant->bristle);
    plant->fault_signal = !FC_ISFINITE(plant->velocity)   ? FC_PLANT_SIGNAL_VELOCITY
                          : !FC_ISFINITE(plant->current)  ? FC_PLANT_SIGNAL_CURRENT
                          : !FC_ISFINITE(plant->bristle)  ? FC_PLANT_SIGNAL_BRISTLE
                          : !FC_ISFINITE(plant->position) ? FC_PLANT_SIGNAL_POSITION
                                                          : FC_PLANT_SIGNAL_VELOCITY;
    plant->faults |= finite ? FC_PLANT_FAULT_RUNAWAY : FC_PLANT_FAULT_NONFINITE;
    plant->position = before->m.position;
    plant->velocity = before->m.velocity;
    plant->bristle = before->m.bristle;
    plant->current = before->drive;
    plant->current_integral = before->integral;
    plant->friction_torque = tf0;
    plant->shaft_torque = ts0;
    plant->stuck = stuck0;
}

/* Everything but the paper's ideal actuator at a known period: new period, actuator
 * dynamics, speed-dependent sub-steps, a diverged plant. */
static FC_NOINLINE void fc_plant_step_general(fc_plant_t *plant, fc_real_t applied, fc_real_t td, fc_real_t dt)
{
    int32_t substeps;
    fc_act_state_t before;
    fc_real_t tf0 = plant->friction_torque, ts0 = plant->shaft_torque;
    int32_t stuck0 = plant->stuck;
    if (plant->faults)
        return; /* diverged: held until reset */
    if (dt != plant->cached_dt)
        fc_plant_cache(plant, dt);
    substeps = plant->cached_substeps;
    if (plant->stiff_rate_per_speed > 0) {
        /* sliding bristles relax at sigma0 |w| / F_c: bound |w| over the period by its largest change */
        fc_real_t speed = FC_FABS(plant->velocity) +
                          dt *
                              (FC_FABS(applied) + FC_FABS(plant->shaft_torque) + FC_FABS(td) +
                               plant->cfg.friction.positive.breakaway + plant->cfg.friction.positive.coulomb) *
                              plant->inv_inertia;
        int32_t n = fc_stiff_substeps(plant->stiff_rate + plant->stiff_rate_per_speed * speed, dt);
        if (n > substeps)
            substeps = n;
    }
    before.m.position = plant->position;
    before.m.velocity = plant->velocity;
    before.m.bristle = plant->bristle;
    before.drive = plant->current;
    before.integral = plant->current_integral;
    if (plant->has_actuator) {
        fc_plant_advance_actuator(plant, applied, td, dt, substeps);
    } else {
        fc_plant_advance_ideal(plant, applied - td, dt, substeps);
        plant->shaft_torque = applied;
    }
    if (!(FC_FABS(plant->velocity) <= (fc_real_t)FC_MAX_SPEED) || !FC_ISFINITE(plant->position) ||
        !FC_ISFINITE(plant->current) || !FC_ISFINITE(plant->bristle))
        fc_plant_diverged(plant, &before, tf0, ts0, stuck0);
}

fc_real_t fc_plant_step(fc_plant_t *plant, fc_real_t torque, fc_real_t load, fc_real_t dt)
{
    const fc_real_t limit = plant->command_limit;
    fc_real_t applied = FC_ISFINITE(torque) ? fc_clamp(torque, -limit, limit) : 0;
    fc_real_t td = FC_ISFINITE(load) ? load : 0;
    if (plant->cfg.delay > 0) {
        /* FIFO of n commands: this one acts n calls from now */
        fc_real_t oldest = plant->delay_line[plant->delay_head];
        plant->delay_line[plant->delay_head] = applied;
        plant->delay_head = plant->delay_head + 1 == plant->cfg.delay ? 0 : plant->delay_head + 1;
        applied = oldest;
    }
    plant->applied_torque = applied;
    if (plant->general || plant->faults || dt != plant->cached_dt) {
        fc_plant_step_general(plant, applied, td, dt);
    } else {
        /* the paper's plant: ideal actuator, sub-steps fixed for this period */
        const fc_real_t w0 = plant->velocity, th0 = plant->position, tf0 = plant->friction_torque;
        const int32_t stuck0 = plant->stuck;
        fc_plant_advance_ideal(plant, applied - td, dt, plant->cached_substeps);
        plant->shaft_torque = applied;
        if (!(FC_FABS(plant->velocity) <= (fc_real_t)FC_MAX_SPEED) || !FC_ISFINITE(plant->position)) {
            fc_act_state_t before;
            before.m.position = th0;
            before.m.velocity = w0;
            before.m.bristle = plant->bristle = 0; /* memoryless models only on this path */
            before.drive = before.integral = 0;
            plant->current = plant->current_integral = 0;
            fc_plant_diverged(plant, &before, tf0, applied, stuck0);
        }
    }
    return applied;
}

fc_real_t fc_plant_friction_now(const fc_plant_t *plant, fc_real_t net_torque)
{
    const fc_friction_config_t *f = &plant->cfg.friction;
    if (fc_friction_is_dynamic(f))
        return fc_friction_dynamic(f, plant->bristle, plant->velocity);
    if (fc_friction_has_stiction(f) && (plant->stuck || plant->velocity == 0))
        return fc_clamp(net_torque, -fc_friction_breakaway(f, -1), fc_friction_breakaway(f, 1));
    return fc_friction_kinetic(f, plant->velocity, plant->velocity < 0 ? -1 : 1);
}

fc_real_t fc_plant_oracle_friction(const fc_plant_t *plant, fc_real_t pi_torque)
{
    const fc_friction_config_t *f = &plant->cfg.friction;
    if (fc_friction_has_stiction(f) && plant->velocity == 0) {
        int d = pi_torque > 0 ? 1 : (pi_torque < 0 ? -1 : 0);
        return d == 0 ? 0 : (fc_real_t)d * fc_friction_breakaway(f, d);
    }
    return fc_plant_friction_now(plant, pi_torque);
}
