/**
 * @file fc_sim.h
 * @brief Closed-loop simulation of a whole run in C: reference and load arrays in,
 *        signal arrays out, no per-sample call from the host language.
 *
 * Sample k at t = k Ts: the sensor measures the plant, the controller computes
 * T(k) from w_d(k) and the measurement, and the plant is integrated over
 * [k Ts, (k+1) Ts) with T(k) and T_d(k) held. Output index k holds the values at t = k Ts.
 */
#ifndef FC_SIM_H
#define FC_SIM_H

#include "fc_controller.h"
#include "fc_plant.h"
#include "fc_sensor.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    fc_plant_config_t plant;
    fc_sensor_config_t sensor;
    fc_controller_config_t controller; /**< its period is the sample period */
} fc_sim_config_t;

typedef struct {
    fc_plant_t plant;
    fc_sensor_t sensor;
    fc_controller_t controller;
    int64_t samples;      /**< samples run since init/reset */
    int64_t fault_sample; /**< first sample whose period faulted the plant (diverged), -1: none */
} fc_sim_t;

/** Output arrays of length n; any may be NULL. */
typedef struct {
    fc_real_t *velocity;      /**< true w(k) [rad/s] */
    fc_real_t *measured;      /**< sensor output [rad/s] */
    fc_real_t *position;      /**< theta(k) [rad] */
    fc_real_t *torque;        /**< T(k) commanded [N·m] */
    fc_real_t *t1;            /**< PI part [N·m] */
    fc_real_t *t2;            /**< compensation [N·m] */
    fc_real_t *friction;      /**< friction torque over the period, at its end [N·m] */
    fc_real_t *nni_output;    /**< w-hat(k) [rad/s] (neuro-fuzzy only) */
    fc_real_t *jacobian;      /**< NNI dw-hat(k)/dT(k-1) (neuro-fuzzy only) */
    fc_real_t *true_jacobian; /**< plant dw(k)/dT(k-1) by a central difference on a copy of the plant */
    uint32_t *faults;         /**< controller fault bits after sample k */
    int32_t *phase;           /**< controller phase (fc_phase_t) after sample k */
} fc_sim_outputs_t;

fc_sim_config_t fc_sim_default_config(void);

/**
 * Checks `cfg` as fc_sim_init would; on an error names the member by its path in `field`, e.g.
 * "controller.neurofuzzy.nfn.terms" or, for FC_ERR_STIFF, the member whose term dominates the
 * stiffness bound ("plant.friction.stiffness") or "controller.period" (fc_types.h, "validator
 * reports"; field may be NULL).
 * @return as fc_sim_init.
 */
fc_status_t fc_sim_validate(const fc_sim_config_t *cfg, const char **field);

/** @return FC_OK or the first error of the plant, sensor or controller, or
 *          FC_ERR_STIFF when the plant cannot be integrated at the controller's period. */
fc_status_t fc_sim_init(fc_sim_t *sim, const fc_sim_config_t *cfg);

/** Plant, sensor and controller back to their initial state (learning lost). */
void fc_sim_reset(fc_sim_t *sim);

/** Plant and sensor back to rest, controller restarted with its learned parameters kept. */
void fc_sim_restart(fc_sim_t *sim);

/**
 * Runs n samples, continuing from the current state. A diverging plant
 * (plant.faults != 0) does not stop the run: the plant holds its last finite
 * state, and fault_sample records the sample at which it diverged.
 * @param reference w_d, n values (required)
 * @param load      T_d, n values, or NULL for none
 * @return FC_OK, FC_ERR_NULL or FC_ERR_SIZE (n < 0)
 */
fc_status_t fc_sim_run(fc_sim_t *sim, int32_t n, const fc_real_t *reference, const fc_real_t *load,
                       const fc_sim_outputs_t *out);

/**
 * The feed-forward torque the controller takes this sample (fc_controller_step_ff): for
 * FC_CONTROLLER_ORACLE the plant's true friction at its true state in the direction the PI
 * part of (reference, measured) pushes (fc_plant_oracle_friction); 0 for every other kind.
 * The controller does not know the plant; this loop does.
 */
fc_real_t fc_sim_feedforward(const fc_sim_t *sim, fc_real_t reference, fc_real_t measured);

/**
 * Open-loop run: the torque array drives the plant (saturated), for
 * identification data and plant-accuracy tests. Outputs as above; the controller
 * signals (t1, t2, nni_output, jacobian, faults) are written as 0.
 */
fc_status_t fc_sim_open_loop(fc_sim_t *sim, int32_t n, const fc_real_t *torque, const fc_real_t *load,
                             const fc_sim_outputs_t *out);

#ifdef __cplusplus
}
#endif

#endif
