/**
 * @file fc_sensor.h
 * @brief Velocity measurement: ideal, or an incremental encoder whose quantised
 *        position is differentiated over the control period (the paper's set-up:
 *        "angular velocity has been calculated from this position measurement by
 *        differentiation"), plus optional seeded Gaussian noise.
 *
 * Encoder: count(k) = floor(theta(k) * cpr / 2 pi),
 * @f$\hat w(k) = 2\pi\,(count(k) - count(k-1)) / (cpr\,T_s)@f$,
 * so the velocity resolution is 2 pi / (cpr Ts).
 */
#ifndef FC_SENSOR_H
#define FC_SENSOR_H

#include "fc_rng.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_SENSOR_IDEAL = 0,  /**< the true velocity */
    FC_SENSOR_ENCODER = 1 /**< differentiated quantised position */
} fc_sensor_kind_t;

typedef struct {
    fc_sensor_kind_t kind;
    fc_real_t counts_per_rev; /**< encoder counts per revolution after quadrature, 1..FC_MAX_COUNTS_PER_REV */
    fc_real_t noise_std;      /**< std of additive Gaussian velocity noise [rad/s], >= 0 */
    uint32_t seed;            /**< noise seed */
} fc_sensor_config_t;

typedef struct {
    fc_sensor_config_t cfg;
    fc_rng_t rng;
    int64_t last_count;
} fc_sensor_t;

/** Ideal sensor, no noise, 4096 counts/rev when switched to ENCODER. */
fc_sensor_config_t fc_sensor_default_config(void);

/** Checks `cfg`; on an error names the member in `field` (fc_types.h, "validator reports"; field may be NULL).
 *  @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE or FC_ERR_SENSOR. */
fc_status_t fc_sensor_validate(const fc_sensor_config_t *cfg, const char **field);

/** fc_sensor_validate, then copies `cfg` and references the encoder at `position`. @return as fc_sensor_validate. */
fc_status_t fc_sensor_init(fc_sensor_t *sensor, const fc_sensor_config_t *cfg, fc_real_t position);

/** Re-seeds the noise and re-references the encoder at `position`. */
void fc_sensor_reset(fc_sensor_t *sensor, fc_real_t position);

/** Measured velocity [rad/s] at true (position, velocity), `period` [s] after the last call. */
fc_real_t fc_sensor_measure(fc_sensor_t *sensor, fc_real_t position, fc_real_t velocity, fc_real_t period);

#ifdef __cplusplus
}
#endif

#endif
