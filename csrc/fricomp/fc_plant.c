#include "fc_plant.h"
#include "fc_math.h"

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
    case FC_FRICTION_NONE: return 0;
    case FC_FRICTION_TABLE: return f->table_torque[f->table_size - 1];
    default: return s->coulomb;
    }
}

static fc_real_t fc_side_viscous(const fc_friction_config_t *f, int side)
{
    if (f->model == FC_FRICTION_NONE)
        return 0;
    return (f->model == FC_FRICTION_ASYMMETRIC && side == 1) ? f->negative.viscous : f->positive.viscous;
}

/* The period-dependent constants of the exact solution, recomputed only when dt changes. */
static void fc_plant_cache(fc_plant_t *p, fc_real_t dt)
{
    int side;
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
static int fc_plant_exact_step(fc_plant_t *p, fc_real_t u, fc_real_t dt)
{
    const fc_friction_config_t *f = &p->cfg.friction;
    const fc_real_t w0 = p->velocity;
    const int direction = w0 < 0 ? -1 : 1, side = w0 < 0 ? 1 : 0;
    const fc_real_t limit = p->linear_speed[side];
    fc_real_t force, drive, w1, theta1;
    if (p->stuck || limit < 0 || (f->model != FC_FRICTION_NONE && (fc_real_t)direction * w0 <= limit))
        return 0;
    if (dt != p->cached_dt)
        fc_plant_cache(p, dt);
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
        return 0;  /* leaves the affine region (or reverses): integrate it properly */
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
    return cfg;
}

fc_status_t fc_plant_init(fc_plant_t *plant, const fc_plant_config_t *cfg)
{
    if (!plant || !cfg)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(cfg->inertia) || !FC_ISFINITE(cfg->damping) || !FC_ISFINITE(cfg->initial_velocity) ||
        FC_ISNAN_OR_NEG_INF(cfg->torque_limit))
        return FC_ERR_NONFINITE;
    if (cfg->inertia <= 0)
        return FC_ERR_INERTIA;
    if (cfg->damping < 0)
        return FC_ERR_DAMPING;
    if (!(cfg->torque_limit > 0))
        return FC_ERR_LIMIT;
    if (cfg->substeps < 1 || cfg->substeps > FC_MAX_SUBSTEPS)
        return FC_ERR_SUBSTEPS;
    {
        fc_status_t st = fc_friction_validate(&cfg->friction);
        if (st != FC_OK)
            return st;
    }
    plant->cfg = *cfg;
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
    plant->velocity = plant->cfg.initial_velocity;
    plant->position = 0;
    plant->bristle = 0;
    plant->stuck = fc_friction_has_stiction(&plant->cfg.friction) && plant->velocity == 0;
    plant->friction_torque = 0;
    plant->applied_torque = 0;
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
static void fc_substep_stiction(fc_plant_t *p, fc_plant_state_t *s, fc_real_t u, fc_real_t h)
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
            *s = next;  /* moving: fc_plant_step logs the friction once, at the end of the period */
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

fc_real_t fc_plant_step(fc_plant_t *plant, fc_real_t torque, fc_real_t load, fc_real_t dt)
{
    const fc_friction_config_t *f = &plant->cfg.friction;
    fc_real_t applied = FC_ISFINITE(torque) ? fc_clamp(torque, -plant->cfg.torque_limit, plant->cfg.torque_limit) : 0;
    fc_real_t u = applied - (FC_ISFINITE(load) ? load : 0);
    fc_real_t h = dt / (fc_real_t)plant->cfg.substeps;
    fc_plant_state_t s;
    int32_t i;
    plant->applied_torque = applied;
    if (fc_plant_exact_step(plant, u, dt))
        return applied;
    if (plant->stuck && u <= fc_friction_breakaway(f, 1) && u >= -fc_friction_breakaway(f, -1)) {
        /* held by stiction for the whole period: u is constant over it (zero-order hold) */
        plant->friction_torque = u;
        return applied;
    }
    s.position = plant->position;
    s.velocity = plant->velocity;
    s.bristle = plant->bristle;
    if (fc_friction_has_stiction(f)) {
        for (i = 0; i < plant->cfg.substeps; ++i)
            fc_substep_stiction(plant, &s, u, h);
        if (!plant->stuck)  /* (a stuck shaft's static friction was set when it stuck) */
            plant->friction_torque = fc_friction_kinetic(f, s.velocity, s.velocity > 0 ? 1 : -1);
    } else {
        for (i = 0; i < plant->cfg.substeps; ++i)
            fc_rk4(plant, &s, u, 1, h, &s);
        plant->friction_torque = fc_friction_is_dynamic(f) ? fc_friction_dynamic(f, s.bristle, s.velocity)
                                                           : fc_friction_kinetic(f, s.velocity, 1);
    }
    plant->position = s.position;
    plant->velocity = s.velocity;
    plant->bristle = s.bristle;
    plant->applied_torque = applied;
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
