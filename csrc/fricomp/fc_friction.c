#include "fc_friction.h"
#include "fc_math.h"

fc_friction_config_t fc_friction_default_config(void)
{
    fc_friction_config_t cfg;
    int32_t i;
    cfg.model = FC_FRICTION_NONE;
    cfg.positive.coulomb = 0;
    cfg.positive.breakaway = 0;
    cfg.positive.stribeck_velocity = FC_R(0.05);
    cfg.positive.stribeck_exponent = 2;
    cfg.positive.viscous = 0;
    cfg.negative = cfg.positive;
    cfg.stiffness = 100;
    cfg.damping = FC_R(0.3);
    cfg.dahl_exponent = 1;
    cfg.tanh_velocity = FC_R(0.05);
    cfg.table_size = 2;
    for (i = 0; i < FC_TABLE_MAX; ++i) {
        cfg.table_velocity[i] = (fc_real_t)i;
        cfg.table_torque[i] = 0;
    }
    return cfg;
}

#define F(name, rule) FC_FIELD(FC_PATH_FRICTION, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)
#define SIDE(negative, name, rule) ((negative) ? F("negative." name, rule) : F("positive." name, rule))

static fc_status_t fc_side_validate(const fc_friction_side_t *s, int negative, int needs_stribeck, const char **field)
{
    if (!FC_ISFINITE(s->coulomb))
        return fc_reject(field, SIDE(negative, "coulomb", FC_FINITE_RULE), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(s->breakaway))
        return fc_reject(field, SIDE(negative, "breakaway", FC_FINITE_RULE), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(s->stribeck_velocity))
        return fc_reject(field, SIDE(negative, "stribeck_velocity", FC_FINITE_RULE), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(s->stribeck_exponent))
        return fc_reject(field, SIDE(negative, "stribeck_exponent", FC_FINITE_RULE), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(s->viscous))
        return fc_reject(field, SIDE(negative, "viscous", FC_FINITE_RULE), FC_ERR_NONFINITE);
    if (s->coulomb < 0)
        return fc_reject(field, SIDE(negative, "coulomb", "must be >= 0"), FC_ERR_FRICTION_PARAM);
    if (s->viscous < 0)
        return fc_reject(field, SIDE(negative, "viscous", "must be >= 0"), FC_ERR_FRICTION_PARAM);
    if (!needs_stribeck)
        return FC_OK;
    if (s->breakaway < s->coulomb)
        return fc_reject(field, SIDE(negative, "breakaway", "must be >= coulomb"), FC_ERR_FRICTION_PARAM);
    if (s->stribeck_velocity <= 0)
        return fc_reject(field, SIDE(negative, "stribeck_velocity", "must be > 0"), FC_ERR_FRICTION_PARAM);
    if (s->stribeck_exponent <= 0)
        return fc_reject(field, SIDE(negative, "stribeck_exponent", "must be > 0"), FC_ERR_FRICTION_PARAM);
    return FC_OK;
}

static fc_status_t fc_table_validate(const fc_friction_config_t *cfg, const char **field)
{
    int32_t i;
    if (!FC_ISFINITE(cfg->positive.viscous))
        return fc_reject(field, FIN("positive.viscous"), FC_ERR_NONFINITE);
    if (cfg->positive.viscous < 0)
        return fc_reject(field, F("positive.viscous", "must be >= 0"), FC_ERR_FRICTION_PARAM);
    if (cfg->table_size < 2)
        return fc_reject(field, F("table_size", "must be >= 2"), FC_ERR_TABLE);
    if (cfg->table_size > FC_TABLE_MAX)
        return fc_reject(field, F("table_size", "must be <= " FC_STR(FC_TABLE_MAX)), FC_ERR_TABLE);
    for (i = 0; i < cfg->table_size; ++i) {
        if (!FC_ISFINITE(cfg->table_velocity[i]))
            return fc_reject(field, FIN("table_velocity"), FC_ERR_NONFINITE);
        if (!FC_ISFINITE(cfg->table_torque[i]))
            return fc_reject(field, FIN("table_torque"), FC_ERR_NONFINITE);
        if (cfg->table_torque[i] < 0)
            return fc_reject(field, F("table_torque", "must be >= 0"), FC_ERR_TABLE);
        if (i > 0 && cfg->table_velocity[i] <= cfg->table_velocity[i - 1])
            return fc_reject(field, F("table_velocity", "must be strictly increasing"), FC_ERR_TABLE);
    }
    return cfg->table_velocity[0] == 0 ? FC_OK : fc_reject(field, F("table_velocity", "must start at 0"), FC_ERR_TABLE);
}

fc_status_t fc_friction_validate(const fc_friction_config_t *cfg, const char **field)
{
    fc_status_t st;
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    switch (cfg->model) {
    case FC_FRICTION_NONE:
        return FC_OK;
    case FC_FRICTION_COULOMB:
        return fc_side_validate(&cfg->positive, 0, 0, field);
    case FC_FRICTION_STRIBECK:
        return fc_side_validate(&cfg->positive, 0, 1, field);
    case FC_FRICTION_ASYMMETRIC:
        st = fc_side_validate(&cfg->positive, 0, 1, field);
        return st != FC_OK ? st : fc_side_validate(&cfg->negative, 1, 1, field);
    case FC_FRICTION_LUGRE:
        st = fc_side_validate(&cfg->positive, 0, 1, field);
        if (st != FC_OK)
            return st;
        if (!FC_ISFINITE(cfg->stiffness))
            return fc_reject(field, FIN("stiffness"), FC_ERR_NONFINITE);
        if (!FC_ISFINITE(cfg->damping))
            return fc_reject(field, FIN("damping"), FC_ERR_NONFINITE);
        if (cfg->stiffness <= 0)
            return fc_reject(field, F("stiffness", "must be > 0"), FC_ERR_FRICTION_PARAM);
        if (cfg->damping < 0)
            return fc_reject(field, F("damping", "must be >= 0"), FC_ERR_FRICTION_PARAM);
        /* g(w) >= F_c must stay > 0 for the bristle equation to be defined */
        if (cfg->positive.coulomb <= 0)
            return fc_reject(field, F("positive.coulomb", "must be > 0 (the bristle model divides by it)"),
                             FC_ERR_FRICTION_PARAM);
        return FC_OK;
    case FC_FRICTION_DAHL:
        st = fc_side_validate(&cfg->positive, 0, 0, field);
        if (st != FC_OK)
            return st;
        if (!FC_ISFINITE(cfg->stiffness))
            return fc_reject(field, FIN("stiffness"), FC_ERR_NONFINITE);
        if (!FC_ISFINITE(cfg->dahl_exponent))
            return fc_reject(field, FIN("dahl_exponent"), FC_ERR_NONFINITE);
        if (cfg->stiffness <= 0)
            return fc_reject(field, F("stiffness", "must be > 0"), FC_ERR_FRICTION_PARAM);
        if (cfg->dahl_exponent < 1)
            return fc_reject(field, F("dahl_exponent", "must be >= 1"), FC_ERR_FRICTION_PARAM);
        if (cfg->positive.coulomb <= 0)
            return fc_reject(field, F("positive.coulomb", "must be > 0 (the bristle model divides by it)"),
                             FC_ERR_FRICTION_PARAM);
        return FC_OK;
    case FC_FRICTION_TANH:
        st = fc_side_validate(&cfg->positive, 0, 0, field);
        if (st != FC_OK)
            return st;
        if (!FC_ISFINITE(cfg->tanh_velocity))
            return fc_reject(field, FIN("tanh_velocity"), FC_ERR_NONFINITE);
        return cfg->tanh_velocity > 0 ? FC_OK
                                      : fc_reject(field, F("tanh_velocity", "must be > 0"), FC_ERR_FRICTION_PARAM);
    case FC_FRICTION_TABLE:
        return fc_table_validate(cfg, field);
    }
    return fc_reject(field, F("model", "unknown friction model"), FC_ERR_FRICTION_MODEL);
}

int fc_friction_is_dynamic(const fc_friction_config_t *cfg)
{
    return cfg->model == FC_FRICTION_LUGRE || cfg->model == FC_FRICTION_DAHL;
}

int fc_friction_has_stiction(const fc_friction_config_t *cfg)
{
    return cfg->model == FC_FRICTION_COULOMB || cfg->model == FC_FRICTION_STRIBECK ||
           cfg->model == FC_FRICTION_ASYMMETRIC || cfg->model == FC_FRICTION_TABLE;
}

static const fc_friction_side_t *fc_side(const fc_friction_config_t *cfg, int direction)
{
    return (cfg->model == FC_FRICTION_ASYMMETRIC && direction < 0) ? &cfg->negative : &cfg->positive;
}

/* g(|w|) = F_c + (F_s - F_c) exp(-|w/w_s|^delta): the Stribeck magnitude curve */
static fc_real_t fc_stribeck_magnitude(const fc_friction_side_t *s, fc_real_t speed)
{
    fc_real_t r = speed / s->stribeck_velocity;
    fc_real_t p = (s->stribeck_exponent == 2) ? r * r : FC_POW(r, s->stribeck_exponent);
    return s->coulomb + (s->breakaway - s->coulomb) * FC_EXP(-p);
}

static fc_real_t fc_table_magnitude(const fc_friction_config_t *cfg, fc_real_t speed)
{
    int32_t i, n = cfg->table_size;
    if (speed >= cfg->table_velocity[n - 1])
        return cfg->table_torque[n - 1];
    for (i = 1; i < n; ++i) {
        if (speed < cfg->table_velocity[i]) {
            fc_real_t v0 = cfg->table_velocity[i - 1], v1 = cfg->table_velocity[i];
            fc_real_t f0 = cfg->table_torque[i - 1], f1 = cfg->table_torque[i];
            return f0 + (f1 - f0) * (speed - v0) / (v1 - v0);
        }
    }
    return cfg->table_torque[n - 1];
}

fc_real_t fc_friction_breakaway(const fc_friction_config_t *cfg, int direction)
{
    const fc_friction_side_t *s = fc_side(cfg, direction);
    switch (cfg->model) {
    case FC_FRICTION_COULOMB:
        return s->coulomb;
    case FC_FRICTION_STRIBECK:
    case FC_FRICTION_ASYMMETRIC:
        return s->breakaway;
    case FC_FRICTION_TABLE:
        return cfg->table_torque[0];
    default:
        return 0;
    }
}

fc_real_t fc_friction_kinetic(const fc_friction_config_t *cfg, fc_real_t w, int direction)
{
    const fc_friction_side_t *s = fc_side(cfg, direction);
    fc_real_t d = direction > 0 ? FC_R(1.0) : FC_R(-1.0);
    fc_real_t speed = FC_FABS(w);
    switch (cfg->model) {
    case FC_FRICTION_COULOMB:
        return d * s->coulomb + s->viscous * w;
    case FC_FRICTION_STRIBECK:
    case FC_FRICTION_ASYMMETRIC:
        return d * fc_stribeck_magnitude(s, speed) + s->viscous * w;
    case FC_FRICTION_TABLE:
        return d * fc_table_magnitude(cfg, speed) + s->viscous * w;
    case FC_FRICTION_TANH:
        return s->coulomb * FC_TANH(w / cfg->tanh_velocity) + s->viscous * w;
    default:
        return 0;
    }
}

fc_real_t fc_friction_state_rate(const fc_friction_config_t *cfg, fc_real_t z, fc_real_t w)
{
    const fc_friction_side_t *s = &cfg->positive;
    if (cfg->model == FC_FRICTION_LUGRE) {
        /* dz/dt = w - sigma0 |w| z / g(w) */
        return w - cfg->stiffness * FC_FABS(w) * z / fc_stribeck_magnitude(s, FC_FABS(w));
    }
    if (cfg->model == FC_FRICTION_DAHL) {
        /* dF/dt = sigma0 w |1 - sgn(w) F/Fc|^alpha sgn(1 - sgn(w) F/Fc), F = sigma0 z */
        fc_real_t f = cfg->stiffness * z;
        fc_real_t r = FC_R(1.0) - fc_sgn(w) * f / s->coulomb;
        fc_real_t shape = (cfg->dahl_exponent == 1) ? r : fc_sgn(r) * FC_POW(FC_FABS(r), cfg->dahl_exponent);
        return w * shape;
    }
    return 0;
}

fc_real_t fc_friction_dynamic(const fc_friction_config_t *cfg, fc_real_t z, fc_real_t w)
{
    const fc_friction_side_t *s = &cfg->positive;
    if (cfg->model == FC_FRICTION_LUGRE)
        return cfg->stiffness * z + cfg->damping * fc_friction_state_rate(cfg, z, w) + s->viscous * w;
    if (cfg->model == FC_FRICTION_DAHL)
        return cfg->stiffness * z + s->viscous * w;
    return 0;
}

fc_real_t fc_friction_steady(const fc_friction_config_t *cfg, fc_real_t w)
{
    const fc_friction_side_t *s = fc_side(cfg, w < 0 ? -1 : 1);
    if (w == 0 && cfg->model != FC_FRICTION_TANH)
        return 0;
    switch (cfg->model) {
    case FC_FRICTION_LUGRE:
        /* steady state: z = sgn(w) g(w) / sigma0, so T_f = sgn(w) g(w) + F_v w */
        return fc_sgn(w) * fc_stribeck_magnitude(s, FC_FABS(w)) + s->viscous * w;
    case FC_FRICTION_DAHL:
        return fc_sgn(w) * s->coulomb + s->viscous * w;
    default:
        return fc_friction_kinetic(cfg, w, w < 0 ? -1 : 1);
    }
}
