/**
 * @file fc_nfn.h
 * @brief The neuro-fuzzy network of eq. (8) and its indirect learning law, eqs. (9)-(12).
 *
 * Inputs @f$x = [e/s_1,\ I/s_2,\ \mathrm{sgn}(w)/s_3]@f$ (e [rad/s], I = integral of
 * e [rad], sgn with an optional dead band). Input i has n_i Gaussian terms
 * @f$\mu_{ij} = \exp(-(x_i - m_{ij})^2/\sigma_{ij}^2)@f$; the rule layer is the full
 * grid of terms, rule k multiplying one term of each input,
 * @f$\phi_k = \prod_i \mu_{i,j_i(k)}@f$ (membership-to-rule weights fixed at 1);
 * the output is @f$T_2 = s_o \sum_k w_k \phi_k@f$.
 *
 * Rule index: k = j_0 + n_0 (j_1 + n_1 j_2) (input 0 varies fastest).
 *
 * Learning (the correct gradients; see docs/learning.md for the paper's typos):
 * with g = eta_p * e_c * dw-hat/dT,
 * @f$w_k \mathrel{+}= \eta_c g\, s_o \phi_k@f$,
 * @f$m_{ij} \mathrel{+}= \eta_m g\, s_o \sum_{k\ni(i,j)} w_k\phi_k \cdot 2(x_i-m_{ij})/\sigma_{ij}^2@f$,
 * @f$\sigma_{ij} \mathrel{+}= \eta_\sigma g\, s_o \sum_{k\ni(i,j)} w_k\phi_k \cdot 2(x_i-m_{ij})^2/\sigma_{ij}^3@f$,
 * all evaluated at the activations cached by the forward pass that produced the torque.
 */
#ifndef FC_NFN_H
#define FC_NFN_H

#include "fc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int32_t terms[FC_NFN_INPUTS];                      /**< terms per input, 1..FC_NFN_MAX_TERMS */
    fc_real_t input_scale[FC_NFN_INPUTS];              /**< s_i, > 0 (units of e, I, sgn) */
    fc_real_t output_scale;                            /**< s_o [N·m], > 0 */
    fc_real_t centre[FC_NFN_INPUTS][FC_NFN_MAX_TERMS]; /**< initial m_ij (scaled units) */
    fc_real_t width[FC_NFN_INPUTS][FC_NFN_MAX_TERMS];  /**< initial sigma_ij (scaled units), >= width_floor */
    fc_real_t weight[FC_NFN_MAX_RULES];                /**< initial w_k [-] */
    fc_real_t rate_weight;                             /**< eta_c, >= 0; paper 0.015 */
    fc_real_t rate_centre;                             /**< eta_m, >= 0; paper 0.01 */
    fc_real_t rate_width;                              /**< eta_sigma, >= 0; paper 0.012 */
    fc_real_t width_floor;                             /**< sigma floor, > 0 */
    fc_real_t weight_limit;                            /**< projection |w_k| <= limit, > 0 */
    fc_real_t centre_limit;                            /**< projection |m_ij| <= limit (scaled units), > 0 */
} fc_nfn_config_t;

/** The settings the NFN's per-sample code reads: fc_nfn_config_t without the initial
 *  parameters, which stay in the caller's configuration (stored once: fc_nfn_reset takes
 *  them from there). Same member names as in fc_nfn_config_t. */
typedef struct {
    int32_t terms[FC_NFN_INPUTS];
    fc_real_t input_scale[FC_NFN_INPUTS];
    fc_real_t output_scale;
    fc_real_t rate_weight;
    fc_real_t rate_centre;
    fc_real_t rate_width;
    fc_real_t width_floor;
    fc_real_t weight_limit;
    fc_real_t centre_limit;
} fc_nfn_settings_t;

/** NFN state (private to the core: the controller's getters and fc_controller_get_params read it). */
typedef struct {
    fc_nfn_settings_t cfg;
    int32_t rules; /**< product of terms */
    fc_real_t centre[FC_NFN_INPUTS][FC_NFN_MAX_TERMS];
    fc_real_t width[FC_NFN_INPUTS][FC_NFN_MAX_TERMS];
    fc_real_t weight[FC_NFN_MAX_RULES];
    fc_real_t inv_input_scale[FC_NFN_INPUTS]; /**< 1/s_i (derived at init) */
} fc_nfn_t;

/** Activations of one forward pass, kept so the update can be paired with it. */
typedef struct {
    fc_real_t x[FC_NFN_INPUTS];                    /**< scaled inputs */
    fc_real_t mu[FC_NFN_INPUTS][FC_NFN_MAX_TERMS]; /**< memberships */
    fc_real_t inv_width[FC_NFN_INPUTS]
                       [FC_NFN_MAX_TERMS]; /**< 1/sigma_ij of that pass (saves the update its divisions) */
    fc_real_t phi[FC_NFN_MAX_RULES];       /**< rule activations */
    fc_real_t output;                      /**< T2 [N·m] */
} fc_nfn_trace_t;

/**
 * Default layout for the given terms: centres evenly on [-1, 1] (0 for one
 * term), widths equal to the spacing (1 for one term), weights 0, scales 1,
 * paper learning rates, floor 0.05, limits 100 and 3.
 */
fc_nfn_config_t fc_nfn_default_config(int32_t terms0, int32_t terms1, int32_t terms2);

/** Checks `cfg`; on an error names the member in `field` (fc_types.h, "validator reports"; field may be NULL).
 *  @return FC_OK, FC_ERR_NULL, FC_ERR_NONFINITE, FC_ERR_SIZE, FC_ERR_RATE or FC_ERR_LIMIT. */
fc_status_t fc_nfn_validate(const fc_nfn_config_t *cfg, const char **field);

/** fc_nfn_validate, then copies `cfg` and resets the parameters to it. @return as fc_nfn_validate. */
fc_status_t fc_nfn_init(fc_nfn_t *nfn, const fc_nfn_config_t *cfg);
/** Back to the initial centres, widths and weights of `cfg`, the configuration fc_nfn_init was given. */
void fc_nfn_reset(fc_nfn_t *nfn, const fc_nfn_config_t *cfg);

/** Forward pass for physical inputs (e, I, sgn); fills `trace`, returns T2 [N·m]. */
fc_real_t fc_nfn_forward(const fc_nfn_t *nfn, const fc_real_t inputs[FC_NFN_INPUTS], fc_nfn_trace_t *trace);

/**
 * Gradient of T2 with respect to every parameter at `trace`, into caller arrays
 * laid out like the parameters (d_weight[rules], d_centre/d_width[3][MAX_TERMS]).
 */
void fc_nfn_gradient(const fc_nfn_t *nfn, const fc_nfn_trace_t *trace, fc_real_t d_weight[FC_NFN_MAX_RULES],
                     fc_real_t d_centre[FC_NFN_INPUTS][FC_NFN_MAX_TERMS],
                     fc_real_t d_width[FC_NFN_INPUTS][FC_NFN_MAX_TERMS]);

/**
 * One indirect-learning step: every parameter p moves by eta_p * g * dT2/dp at
 * `trace`, where g = e_c * dw-hat/dT; then the floor and the projections apply.
 */
void fc_nfn_learn(fc_nfn_t *nfn, const fc_nfn_trace_t *trace, fc_real_t g);

/** 1 when every parameter is finite. */
int fc_nfn_is_finite(const fc_nfn_t *nfn);

#ifdef __cplusplus
}
#endif

#endif
