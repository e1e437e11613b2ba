/**
 * @file fc_pi.h
 * @brief The linear part T1 of the controller, eq. (7): @f$T_1 = K_p e + K_i I@f$.
 *
 * The integral is the time integral of the error in rad, discretised by backward
 * Euler, @f$I(k) = I(k-1) + T_s e(k)@f$, so K_i is in N·m/rad and its meaning
 * does not change with the control rate. The same I is the NFN's second input.
 * Anti-windup by conditional integration: while the total command is saturated
 * and the error would drive it further into the limit, I is not advanced.
 */
#ifndef FC_PI_H
#define FC_PI_H

#include "fc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    fc_real_t kp;           /**< K_p [N·m/(rad/s)], >= 0; paper 4 */
    fc_real_t ki;           /**< K_i [N·m/rad], >= 0; paper 2 */
    fc_real_t output_limit; /**< |T| limit of the whole command [N·m], > 0 */
    int32_t anti_windup;    /**< 1 = conditional integration (default), 0 = none */
} fc_pi_config_t;

typedef struct {
    fc_pi_config_t cfg;
    fc_real_t integral; /**< I [rad] */
} fc_pi_t;

/** Paper gains K_p = 4, K_i = 2, limit 10 N·m, anti-windup on. */
fc_pi_config_t fc_pi_default_config(void);

/** Checks `cfg`; on an error names the member in `field` (fc_types.h, "validator reports"; field may be NULL).
 *  @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_GAIN or FC_ERR_LIMIT. */
fc_status_t fc_pi_validate(const fc_pi_config_t *cfg, const char **field);

/** fc_pi_validate, then copies `cfg`. @return as fc_pi_validate. */
fc_status_t fc_pi_init(fc_pi_t *pi, const fc_pi_config_t *cfg);
void fc_pi_reset(fc_pi_t *pi);

/** Candidate integral I(k-1) + Ts e(k) [rad] (not yet committed). */
fc_real_t fc_pi_candidate(const fc_pi_t *pi, fc_real_t error, fc_real_t period);

/** T1 for error e and integral value I [N·m]. */
fc_real_t fc_pi_output(const fc_pi_t *pi, fc_real_t error, fc_real_t integral);

/**
 * Commits the candidate integral unless anti-windup holds it: holds when
 * the unsaturated command `command` exceeds the limit and e has its sign.
 */
void fc_pi_commit(fc_pi_t *pi, fc_real_t error, fc_real_t candidate, fc_real_t command);

/** Clamps to +-output_limit; a non-finite command gives 0. */
fc_real_t fc_pi_saturate(const fc_pi_t *pi, fc_real_t command);

#ifdef __cplusplus
}
#endif

#endif
