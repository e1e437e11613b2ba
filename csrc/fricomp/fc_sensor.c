#include "fc_sensor.h"
#include "fc_math.h"

fc_sensor_config_t fc_sensor_default_config(void)
{
    fc_sensor_config_t cfg;
    cfg.kind = FC_SENSOR_IDEAL;
    cfg.counts_per_rev = 4096;
    cfg.noise_std = 0;
    cfg.seed = 1;
    return cfg;
}

/* A count beyond +-2^61 (2^29 revolutions at the largest counts_per_rev) is held
 * there: a real counter would wrap, and converting it to int64 would be undefined;
 * 2^61, not 2^62, so that the difference of two held counts fits an int64 as well. */
#define FC_COUNT_LIMIT FC_R(2305843009213693952.0)

static int64_t fc_encoder_count(const fc_sensor_t *s, fc_real_t position)
{
    fc_real_t count = FC_FLOOR(position * s->cfg.counts_per_rev / FC_TWO_PI);
    if (!(count < FC_COUNT_LIMIT))
        count = FC_ISNAN_OR_NEG_INF(count) ? 0 : FC_COUNT_LIMIT;
    else if (!(count > -FC_COUNT_LIMIT))
        count = -FC_COUNT_LIMIT;
    return (int64_t)count;
}

#define F(name, rule) FC_FIELD(FC_PATH_SENSOR, name, rule)
#define FIN(name) F(name, FC_FINITE_RULE)

fc_status_t fc_sensor_validate(const fc_sensor_config_t *cfg, const char **field)
{
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    if (!FC_ISFINITE(cfg->counts_per_rev))
        return fc_reject(field, FIN("counts_per_rev"), FC_ERR_NONFINITE);
    if (!FC_ISFINITE(cfg->noise_std))
        return fc_reject(field, FIN("noise_std"), FC_ERR_NONFINITE);
    if (cfg->kind != FC_SENSOR_IDEAL && cfg->kind != FC_SENSOR_ENCODER)
        return fc_reject(field, F("kind", "unknown sensor kind"), FC_ERR_SENSOR);
    if (cfg->counts_per_rev < 1)
        return fc_reject(field, F("counts_per_rev", "must be >= 1"), FC_ERR_SENSOR);
    if (cfg->counts_per_rev > (fc_real_t)FC_MAX_COUNTS_PER_REV)
        return fc_reject(field, F("counts_per_rev", "must be <= " FC_STR(FC_MAX_COUNTS_PER_REV)), FC_ERR_SENSOR);
    if (cfg->noise_std < 0)
        return fc_reject(field, F("noise_std", "must be >= 0"), FC_ERR_SENSOR);
    return FC_OK;
}

fc_status_t fc_sensor_init(fc_sensor_t *sensor, const fc_sensor_config_t *cfg, fc_real_t position)
{
    fc_status_t st;
    if (!sensor || !cfg)
        return FC_ERR_NULL;
    st = fc_sensor_validate(cfg, 0);
    if (st != FC_OK)
        return st;
    sensor->cfg = *cfg;
    fc_sensor_reset(sensor, position);
    return FC_OK;
}

void fc_sensor_reset(fc_sensor_t *sensor, fc_real_t position)
{
    fc_rng_seed(&sensor->rng, sensor->cfg.seed);
    sensor->last_count = fc_encoder_count(sensor, position);
}

fc_real_t fc_sensor_measure(fc_sensor_t *sensor, fc_real_t position, fc_real_t velocity, fc_real_t period)
{
    fc_real_t w = velocity;
    if (sensor->cfg.kind == FC_SENSOR_ENCODER) {
        int64_t count = fc_encoder_count(sensor, position);
        /* backward difference of the quantised angle over one period */
        w = (fc_real_t)(count - sensor->last_count) * FC_TWO_PI / (sensor->cfg.counts_per_rev * period);
        sensor->last_count = count;
    }
    if (sensor->cfg.noise_std > 0)
        w += sensor->cfg.noise_std * fc_rng_normal(&sensor->rng);
    return w;
}
