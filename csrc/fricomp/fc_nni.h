/**
 * @file fc_nni.h
 * @brief The neural-network identifier of eqs. (3)-(6): a 4-H-1 network with
 *        tanh hidden units that predicts the motor velocity one sample ahead.
 *
 * Inputs (series-parallel mode, measured signals):
 * @f$x = [T(k-1)/s_T,\ T(k-2)/s_T,\ w(k-1)/s_w,\ w(k-2)/s_w]@f$,
 * output @f$\hat w(k) = s_w \sum_m w_m \tanh(\sum_l v_{lm} x_l + b_m) + s_w b_o@f$.
 *
 * The paper's exact form is s_T = s_w = 1 and no biases (use_bias = 0). The
 * scales and biases are documented extensions; the learning law is the same
 * gradient descent on @f$E = \tfrac12 (w(k) - \hat w(k))^2@f$ (eqs. 5-6, with the
 * paper's typo in (6) -- w for v -- corrected), taken in scaled units:
 * @f$w_m \leftarrow w_m + \eta\,\tilde e\,h_m@f$,
 * @f$v_{lm} \leftarrow v_{lm} + \eta\,\tilde e\,w_m (1 - h_m^2) x_l@f$,
 * @f$\tilde e = (w(k) - \hat w(k))/s_w@f$.
 */
#ifndef FC_NNI_H
#define FC_NNI_H

#include "fc_rng.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int32_t hidden;           /**< hidden units, 1..FC_NNI_MAX_HIDDEN; paper 5 */
    fc_real_t rate;           /**< eta [-], >= 0; paper 0.015 */
    int32_t use_bias;         /**< 1 adds hidden and output biases (extension) */
    fc_real_t torque_scale;   /**< s_T [N·m], > 0; 1 = paper's raw signals */
    fc_real_t velocity_scale; /**< s_w [rad/s], > 0; 1 = paper's raw signals */
    fc_real_t init_range;     /**< initial weights uniform in +-init_range, >= 0 */
    uint32_t seed;            /**< weight-initialisation seed */
} fc_nni_config_t;

typedef struct {
    fc_nni_config_t cfg;
    fc_real_t v[FC_NNI_MAX_HIDDEN][FC_NNI_INPUTS]; /**< input-to-hidden weights v_lm (row m) */
    fc_real_t b[FC_NNI_MAX_HIDDEN];                /**< hidden biases b_m (0 unless use_bias) */
    fc_real_t w[FC_NNI_MAX_HIDDEN];                /**< hidden-to-output weights w_m */
    fc_real_t bo;                                  /**< output bias (0 unless use_bias) */
    /* cache of the last forward pass */
    fc_real_t x[FC_NNI_INPUTS];         /**< scaled inputs */
    fc_real_t h[FC_NNI_MAX_HIDDEN];     /**< tanh activations */
    fc_real_t output;                   /**< w-hat [rad/s] */
    fc_real_t inv_scale[FC_NNI_INPUTS]; /**< 1/s_T, 1/s_T, 1/s_w, 1/s_w (derived at init) */
} fc_nni_t;

/** Paper form: 5 hidden, eta = 0.015, no bias, unit scales, init +-0.5, seed 1. */
fc_nni_config_t fc_nni_default_config(void);

/** Checks `cfg`; on an error names the member in `field` (fc_types.h, "validator reports"; field may be NULL).
 *  @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_SIZE, FC_ERR_RATE or FC_ERR_LIMIT. */
fc_status_t fc_nni_validate(const fc_nni_config_t *cfg, const char **field);

/** fc_nni_validate, then copies `cfg` and initialises the weights from the seed.
 *  @return as fc_nni_validate. */
fc_status_t fc_nni_init(fc_nni_t *nni, const fc_nni_config_t *cfg);

/** Re-draws the initial weights from the seed. */
void fc_nni_reset(fc_nni_t *nni);

/**
 * Forward pass; caches the activations.
 * @param inputs [T(k-1), T(k-2), w(k-1), w(k-2)] in physical units
 * @return w-hat(k) [rad/s]
 */
fc_real_t fc_nni_forward(fc_nni_t *nni, const fc_real_t inputs[FC_NNI_INPUTS]);

/**
 * Jacobian of the cached forward pass with respect to the newest torque,
 * @f$\partial\hat w(k)/\partial T(k-1) = (s_w/s_T)\sum_m w_m (1-h_m^2) v_{1m}@f$
 * [(rad/s)/(N·m)].
 */
fc_real_t fc_nni_jacobian(const fc_nni_t *nni);

/** Jacobian of the cached forward pass with respect to physical input `input` (0..3). */
fc_real_t fc_nni_input_jacobian(const fc_nni_t *nni, int32_t input);

/** One gradient step towards `target` = w(k) [rad/s] at the cached forward pass, with rate `rate`. */
void fc_nni_learn(fc_nni_t *nni, fc_real_t target, fc_real_t rate);

/** 1 when every weight is finite. */
int fc_nni_is_finite(const fc_nni_t *nni);

#ifdef __cplusplus
}
#endif

#endif
