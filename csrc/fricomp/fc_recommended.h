/**
 * @file fc_recommended.h
 * @brief The recommended neuro-fuzzy controller for a plant that is not the paper's.
 *
 * fc_controller_default_config() and fc_sim_default_config() stay the paper's
 * configuration (the tests, the fuzz harnesses and the paper preset rely on it).
 * This is the configuration that self-commissions and learns across the drives
 * family of docs/benchmark.md (docs/learning.md, "Learning that holds across
 * plants", measures every choice): kind FC_CONTROLLER_NEUROFUZZY, the paper's PI
 * and NNI; self-commissioning on (10 s of its own excitation and identification,
 * then 20 s of learning on the caller's reference: 30 s of plant time) and the
 * plausibility checks on; the hybrid feedback-error law (FC_NFC_LAW_HYBRID) with
 * rest teaching 100 Kp e after 10 periods stuck (beyond the at-rest dead band); an NFN (1, 1, 2): one wide term on
 * e and on I (input scales 3 rad/s, 3 rad) and two narrow direction terms (width 1
 * at -1 and +1), weights bounded by +-2 N·m, rates 3.3e-4 / 2.2e-4 / 2.64e-4 per N·m
 * of teaching torque; sgn(e) as the direction input at rest, "at rest" meaning
 * |w| <= 0.005 rad/s. fricomp.presets.neurofuzzy_controller is built from it, and
 * rt/fricomp_rt uses it for --controller neurofuzzy.
 */
#ifndef FC_RECOMMENDED_H
#define FC_RECOMMENDED_H

#include "fc_controller.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FC_RECOMMENDED_NFN_TERMS_E 1        /**< terms on e */
#define FC_RECOMMENDED_NFN_TERMS_I 1        /**< terms on I */
#define FC_RECOMMENDED_NFN_TERMS_SGN 2      /**< terms on the direction */
#define FC_RECOMMENDED_REST_GAIN_FACTOR 100 /**< rest_gain = this x Kp */

/**
 * The recommended configuration at the paper's period (1 ms) and PI; `seed`
 * seeds the NNI's initial weights, the dither and the excitation (dither_seed).
 * Change the period, the PI or the torque limit in the result as the drive needs.
 */
fc_controller_config_t fc_controller_recommended_config(uint32_t seed);

#ifdef __cplusplus
}
#endif

#endif
