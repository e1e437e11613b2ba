/**
 * @file fc_env.h
 * @brief One closed-loop sample at a time with an external torque: the stepping
 *        of a learning environment (Gymnasium) and of batches of plants in one call.
 *
 * The sample order is fc_sim_run's: the measurement y(k) is taken at t = k Ts
 * (here at the end of the previous step, so the caller can show it to an agent
 * before it acts), the command T(k) is computed and the plant is integrated over
 * [k Ts, (k+1) Ts). With FC_ENV_ADD_TO_CONTROLLER the external torque a(k) is added
 * to the controller's T1 + T2 before its saturation (fc_controller_step_ff, with the oracle's
 * feed-forward from fc_sim_feedforward); with
 * FC_ENV_WHOLE_TORQUE a(k) is the whole command (the plant saturates it) and the
 * controller is not stepped. Run with a(k) = 0 in the first mode, the samples are
 * those of fc_sim_run.
 */
#ifndef FC_ENV_H
#define FC_ENV_H

#include "fc_sim.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_ENV_ADD_TO_CONTROLLER = 0, /**< T = sat(T1 + T2 + a) */
    FC_ENV_WHOLE_TORQUE = 1       /**< T = a (saturated by the plant) */
} fc_env_mode_t;

typedef struct {
    fc_sim_t sim;
    int32_t mode;             /**< fc_env_mode_t */
    fc_real_t measured;       /**< y(k): the measurement of the coming sample [rad/s] */
    fc_real_t measured_past;  /**< y(k-1) [rad/s] */
    fc_real_t error_integral; /**< sum of Ts (w_d - y) over the past samples [rad] */
    fc_real_t torque_past;    /**< T(k-1) applied [N·m] */
} fc_env_t;

/** What one sample produced; velocities and position at t = (k+1) Ts. */
typedef struct {
    fc_real_t velocity; /**< true w(k+1) [rad/s] (for the reward; not an observation) */
    fc_real_t measured; /**< y(k+1) [rad/s] */
    fc_real_t position; /**< theta(k+1) [rad] */
    fc_real_t torque;   /**< T(k) applied [N·m] */
    fc_real_t t1;       /**< PI part of T(k) (0 in FC_ENV_WHOLE_TORQUE) [N·m] */
    fc_real_t t2;       /**< built-in compensator's part (0 in FC_ENV_WHOLE_TORQUE) [N·m] */
    fc_real_t friction; /**< friction torque at the end of the period [N·m] */
    uint32_t faults;    /**< controller fault bits */
} fc_env_sample_t;

/** FC_ERR_CONTROLLER (`field` NULL) for a bad mode, else fc_sim_validate (field may be NULL). */
fc_status_t fc_env_validate(const fc_sim_config_t *cfg, int32_t mode, const char **field);

/** fc_sim_init, then the first measurement y(0). @return as fc_sim_init, or FC_ERR_CONTROLLER for a bad mode. */
fc_status_t fc_env_init(fc_env_t *env, const fc_sim_config_t *cfg, int32_t mode);

/**
 * One sample with reference w_d(k), external torque a(k) and load T_d(k).
 * A non-finite a(k) counts as 0 (and sets FC_FAULT_NONFINITE_INPUT in the first mode).
 */
void fc_env_step(fc_env_t *env, fc_real_t reference, fc_real_t action, fc_real_t load, fc_env_sample_t *out);

/**
 * fc_env_step on `count` environments in one call: element i uses reference[i],
 * action[i], load[i] (load may be NULL) and writes out[i].
 * @return FC_OK, FC_ERR_NULL or FC_ERR_SIZE (count < 0)
 */
fc_status_t fc_env_step_many(fc_env_t *envs, int32_t count, const fc_real_t *reference, const fc_real_t *action,
                             const fc_real_t *load, fc_env_sample_t *out);

#ifdef __cplusplus
}
#endif

#endif
