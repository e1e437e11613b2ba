#include "fc_pi.h"
#include "fc_math.h"

fc_pi_config_t fc_pi_default_config(void)
{
    fc_pi_config_t cfg;
    cfg.kp = 4;
    cfg.ki = 2;
    cfg.output_limit = 10;
    cfg.anti_windup = 1;
    return cfg;
}

#define F(name, rule) FC_FIELD(FC_PATH_PI, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

fc_status_t fc_pi_validate(const fc_pi_config_t *cfg, const char **field)
{
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(cfg->kp))
        return fc_reject(field, FIN("kp"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->ki))
        return fc_reject(field, FIN("ki"), FC_ERR_NONFINITE);
    if (FC_ISNAN_OR_NEG_INF(cfg->output_limit))
        return fc_reject(field, F("output_limit", "must be a number > 0 (inf = none)"), FC_ERR_NONFINITE);
    if (cfg->kp < 0)
        return fc_reject(field, F("kp", "must be >= 0"), FC_ERR_GAIN);
    if (cfg->ki < 0)
        return fc_reject(field, F("ki", "must be >= 0"), FC_ERR_GAIN);
    if (!(cfg->output_limit > 0))
        return fc_reject(field, F("output_limit", "must be > 0"), FC_ERR_LIMIT);
    return FC_OK;
}

fc_status_t fc_pi_init(fc_pi_t *pi, const fc_pi_config_t *cfg)
{
    fc_status_t st;
    if (!pi || !cfg)
        return FC_ERR_NULL;
    st = fc_pi_validate(cfg, 0);
    if (st != FC_OK)
        return st;
    pi->cfg = *cfg;
    fc_pi_reset(pi);
    return FC_OK;
}

void fc_pi_reset(fc_pi_t *pi)
{
    pi->integral = 0;
}

fc_real_t fc_pi_candidate(const fc_pi_t *pi, fc_real_t error, fc_real_t period)
{
    /* I(k) = I(k-1) + Ts e(k)   (backward Euler) */
    return pi->integral + period * error;
}

fc_real_t fc_pi_output(const fc_pi_t *pi, fc_real_t error, fc_real_t integral)
{
    /* T1 = Kp e + Ki I */
    return pi->cfg.kp * error + pi->cfg.ki * integral;
}

void fc_pi_commit(fc_pi_t *pi, fc_real_t error, fc_real_t candidate, fc_real_t command)
{
    int saturated = command > pi->cfg.output_limit || command < -pi->cfg.output_limit;
    /* An overflowing error (finite w_d and w of opposite sign near DBL_MAX) gives an
     * infinite candidate and, with Kp = 0, a NaN command that no comparison flags as
     * saturated: never store a non-finite integral, it would pin T1 at NaN for good. */
    if (!FC_ISFINITE(candidate))
        return;
    if (pi->cfg.anti_windup && saturated && error * command > 0)
        return;
    pi->integral = candidate;
}

fc_real_t fc_pi_saturate(const fc_pi_t *pi, fc_real_t command)
{
    if (!FC_ISFINITE(command))
        return 0;
    return fc_clamp(command, -pi->cfg.output_limit, pi->cfg.output_limit);
}
