/*
 * The validators name the rejected field: table-driven, one row per check. Each row
 * makes one member of a valid fc_sim_config_t invalid and expects fc_sim_validate to
 * report that member's path and the status fc_sim_init returns; the validator of the
 * struct the member sits in must report the tail of the same path, fc_field_rule a
 * requirement, and a NULL field pointer must be accepted everywhere.
 *
 * Built like the other C tests (double, float, ASan+UBSan) by tests/c/Makefile.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fricomp.h"
#include "check.h"

typedef fc_sim_config_t cfg_t;

/* -DFC_NO_FIELD_TEXT (the "notext" variant): the same statuses, every field and rule reported as "" */
#ifdef FC_NO_FIELD_TEXT
#define SHOWN(text) ((void)(text), "")
#else
#define SHOWN(text) (text)
#endif

/* a neuro-fuzzy controller, and friction models made valid before one member is broken */
static void nf(cfg_t *c)
{
    c->controller.kind = FC_CONTROLLER_NEUROFUZZY;
}
static void model(cfg_t *c, fc_friction_model_t m)
{
    fc_friction_config_t *f = &c->plant.friction;
    f->model = m;
    f->positive.coulomb = (fc_real_t)0.3;
    f->positive.breakaway = (fc_real_t)0.5;
    f->negative = f->positive;
}
static void armature(cfg_t *c)
{
    c->plant.armature.mode = FC_ARMATURE_CURRENT_PI;
}

#define BIG_COUNTS ((fc_real_t)8589934592.0) /* 2^33 */

/* X(name, statements breaking one member, expected path, expected status) */
#define CASES(X)                                                                                                       \
    X(plant_inertia_nan, c->plant.inertia = NAN, "plant.inertia", FC_ERR_NONFINITE)                                    \
    X(plant_inertia_zero, c->plant.inertia = 0, "plant.inertia", FC_ERR_INERTIA)                                       \
    X(plant_damping, c->plant.damping = -1, "plant.damping", FC_ERR_DAMPING)                                           \
    X(plant_damping_inf, c->plant.damping = INFINITY, "plant.damping", FC_ERR_NONFINITE)                               \
    X(plant_w0, c->plant.initial_velocity = NAN, "plant.initial_velocity", FC_ERR_NONFINITE)                           \
    X(plant_limit_neginf, c->plant.torque_limit = -INFINITY, "plant.torque_limit", FC_ERR_NONFINITE)                   \
    X(plant_limit_zero, c->plant.torque_limit = 0, "plant.torque_limit", FC_ERR_LIMIT)                                 \
    X(plant_substeps_0, c->plant.substeps = 0, "plant.substeps", FC_ERR_SUBSTEPS)                                      \
    X(plant_substeps_max, c->plant.substeps = FC_MAX_SUBSTEPS + 1, "plant.substeps", FC_ERR_SUBSTEPS)                  \
    X(plant_lag_neg, c->plant.torque_lag = -1, "plant.torque_lag", FC_ERR_ACTUATOR)                                    \
    X(plant_lag_nan, c->plant.torque_lag = NAN, "plant.torque_lag", FC_ERR_NONFINITE)                                  \
    X(plant_delay_neg, c->plant.delay = -1, "plant.delay", FC_ERR_ACTUATOR)                                            \
    X(plant_delay_max, c->plant.delay = FC_MAX_DELAY + 1, "plant.delay", FC_ERR_ACTUATOR)                              \
    X(arm_mode, c->plant.armature.mode = (fc_armature_mode_t)7, "plant.armature.mode", FC_ERR_ACTUATOR)                \
    X(arm_lag, (armature(c), c->plant.torque_lag = (fc_real_t)0.001), "plant.torque_lag", FC_ERR_ACTUATOR)             \
    X(arm_l, (armature(c), c->plant.armature.inductance = 0), "plant.armature.inductance", FC_ERR_ACTUATOR)            \
    X(arm_l_nan, (armature(c), c->plant.armature.inductance = NAN), "plant.armature.inductance", FC_ERR_NONFINITE)     \
    X(arm_r, (armature(c), c->plant.armature.resistance = -1), "plant.armature.resistance", FC_ERR_ACTUATOR)           \
    X(arm_r_nan, (armature(c), c->plant.armature.resistance = NAN), "plant.armature.resistance", FC_ERR_NONFINITE)     \
    X(arm_kt, (armature(c), c->plant.armature.torque_constant = 0), "plant.armature.torque_constant", FC_ERR_ACTUATOR) \
    X(arm_kt_nan, (armature(c), c->plant.armature.torque_constant = NAN), "plant.armature.torque_constant",            \
      FC_ERR_NONFINITE)                                                                                                \
    X(arm_ke, (armature(c), c->plant.armature.emf_constant = -1), "plant.armature.emf_constant", FC_ERR_ACTUATOR)      \
    X(arm_ke_nan, (armature(c), c->plant.armature.emf_constant = NAN), "plant.armature.emf_constant",                  \
      FC_ERR_NONFINITE)                                                                                                \
    X(arm_v, (armature(c), c->plant.armature.voltage_limit = 0), "plant.armature.voltage_limit", FC_ERR_ACTUATOR)      \
    X(arm_v_nan, (armature(c), c->plant.armature.voltage_limit = NAN), "plant.armature.voltage_limit",                 \
      FC_ERR_NONFINITE)                                                                                                \
    X(arm_kp, (armature(c), c->plant.armature.current_kp = -1), "plant.armature.current_kp", FC_ERR_ACTUATOR)          \
    X(arm_kp_nan, (armature(c), c->plant.armature.current_kp = NAN), "plant.armature.current_kp", FC_ERR_NONFINITE)    \
    X(arm_ki, (armature(c), c->plant.armature.current_ki = -1), "plant.armature.current_ki", FC_ERR_ACTUATOR)          \
    X(arm_ki_nan, (armature(c), c->plant.armature.current_ki = NAN), "plant.armature.current_ki", FC_ERR_NONFINITE)    \
    X(fr_model, c->plant.friction.model = (fc_friction_model_t)99, "plant.friction.model", FC_ERR_FRICTION_MODEL)      \
    X(fr_coulomb, (model(c, FC_FRICTION_COULOMB), c->plant.friction.positive.coulomb = -1),                            \
      "plant.friction.positive.coulomb", FC_ERR_FRICTION_PARAM)                                                        \
    X(fr_viscous, (model(c, FC_FRICTION_COULOMB), c->plant.friction.positive.viscous = -1),                            \
      "plant.friction.positive.viscous", FC_ERR_FRICTION_PARAM)                                                        \
    X(fr_viscous_nan, (model(c, FC_FRICTION_COULOMB), c->plant.friction.positive.viscous = NAN),                       \
      "plant.friction.positive.viscous", FC_ERR_NONFINITE)                                                             \
    X(fr_breakaway, (model(c, FC_FRICTION_STRIBECK), c->plant.friction.positive.breakaway = (fc_real_t)0.1),           \
      "plant.friction.positive.breakaway", FC_ERR_FRICTION_PARAM)                                                      \
    X(fr_breakaway_nan, (model(c, FC_FRICTION_STRIBECK), c->plant.friction.positive.breakaway = NAN),                  \
      "plant.friction.positive.breakaway", FC_ERR_NONFINITE)                                                           \
    X(fr_ws, (model(c, FC_FRICTION_STRIBECK), c->plant.friction.positive.stribeck_velocity = 0),                       \
      "plant.friction.positive.stribeck_velocity", FC_ERR_FRICTION_PARAM)                                              \
    X(fr_ws_nan, (model(c, FC_FRICTION_STRIBECK), c->plant.friction.positive.stribeck_velocity = NAN),                 \
      "plant.friction.positive.stribeck_velocity", FC_ERR_NONFINITE)                                                   \
    X(fr_delta, (model(c, FC_FRICTION_STRIBECK), c->plant.friction.positive.stribeck_exponent = 0),                    \
      "plant.friction.positive.stribeck_exponent", FC_ERR_FRICTION_PARAM)                                              \
    X(fr_delta_nan, (model(c, FC_FRICTION_STRIBECK), c->plant.friction.positive.stribeck_exponent = NAN),              \
      "plant.friction.positive.stribeck_exponent", FC_ERR_NONFINITE)                                                   \
    X(fr_coulomb_nan, (model(c, FC_FRICTION_STRIBECK), c->plant.friction.positive.coulomb = NAN),                      \
      "plant.friction.positive.coulomb", FC_ERR_NONFINITE)                                                             \
    X(fr_neg_breakaway, (model(c, FC_FRICTION_ASYMMETRIC), c->plant.friction.negative.breakaway = 0),                  \
      "plant.friction.negative.breakaway", FC_ERR_FRICTION_PARAM)                                                      \
    X(fr_neg_coulomb, (model(c, FC_FRICTION_ASYMMETRIC), c->plant.friction.negative.coulomb = -1),                     \
      "plant.friction.negative.coulomb", FC_ERR_FRICTION_PARAM)                                                        \
    X(fr_neg_viscous, (model(c, FC_FRICTION_ASYMMETRIC), c->plant.friction.negative.viscous = NAN),                    \
      "plant.friction.negative.viscous", FC_ERR_NONFINITE)                                                             \
    X(fr_neg_ws, (model(c, FC_FRICTION_ASYMMETRIC), c->plant.friction.negative.stribeck_velocity = -1),                \
      "plant.friction.negative.stribeck_velocity", FC_ERR_FRICTION_PARAM)                                              \
    X(fr_neg_delta, (model(c, FC_FRICTION_ASYMMETRIC), c->plant.friction.negative.stribeck_exponent = -1),             \
      "plant.friction.negative.stribeck_exponent", FC_ERR_FRICTION_PARAM)                                              \
    X(fr_lugre_s0, (model(c, FC_FRICTION_LUGRE), c->plant.friction.stiffness = 0), "plant.friction.stiffness",         \
      FC_ERR_FRICTION_PARAM)                                                                                           \
    X(fr_lugre_s0_nan, (model(c, FC_FRICTION_LUGRE), c->plant.friction.stiffness = NAN), "plant.friction.stiffness",   \
      FC_ERR_NONFINITE)                                                                                                \
    X(fr_lugre_s1, (model(c, FC_FRICTION_LUGRE), c->plant.friction.damping = -1), "plant.friction.damping",            \
      FC_ERR_FRICTION_PARAM)                                                                                           \
    X(fr_lugre_s1_nan, (model(c, FC_FRICTION_LUGRE), c->plant.friction.damping = NAN), "plant.friction.damping",       \
      FC_ERR_NONFINITE)                                                                                                \
    X(fr_lugre_fc, (model(c, FC_FRICTION_LUGRE), c->plant.friction.positive.coulomb = 0),                              \
      "plant.friction.positive.coulomb", FC_ERR_FRICTION_PARAM)                                                        \
    X(fr_dahl_alpha, (model(c, FC_FRICTION_DAHL), c->plant.friction.dahl_exponent = (fc_real_t)0.5),                   \
      "plant.friction.dahl_exponent", FC_ERR_FRICTION_PARAM)                                                           \
    X(fr_dahl_alpha_nan, (model(c, FC_FRICTION_DAHL), c->plant.friction.dahl_exponent = NAN),                          \
      "plant.friction.dahl_exponent", FC_ERR_NONFINITE)                                                                \
    X(fr_dahl_s0, (model(c, FC_FRICTION_DAHL), c->plant.friction.stiffness = -1), "plant.friction.stiffness",          \
      FC_ERR_FRICTION_PARAM)                                                                                           \
    X(fr_dahl_fc, (model(c, FC_FRICTION_DAHL), c->plant.friction.positive.coulomb = 0),                                \
      "plant.friction.positive.coulomb", FC_ERR_FRICTION_PARAM)                                                        \
    X(fr_tanh, (model(c, FC_FRICTION_TANH), c->plant.friction.tanh_velocity = 0), "plant.friction.tanh_velocity",      \
      FC_ERR_FRICTION_PARAM)                                                                                           \
    X(fr_tanh_nan, (model(c, FC_FRICTION_TANH), c->plant.friction.tanh_velocity = NAN),                                \
      "plant.friction.tanh_velocity", FC_ERR_NONFINITE)                                                                \
    X(fr_table_size, (model(c, FC_FRICTION_TABLE), c->plant.friction.table_size = 1), "plant.friction.table_size",     \
      FC_ERR_TABLE)                                                                                                    \
    X(fr_table_size_max, (model(c, FC_FRICTION_TABLE), c->plant.friction.table_size = FC_TABLE_MAX + 1),               \
      "plant.friction.table_size", FC_ERR_TABLE)                                                                       \
    X(fr_table_v_order, (model(c, FC_FRICTION_TABLE), c->plant.friction.table_velocity[1] = 0),                        \
      "plant.friction.table_velocity", FC_ERR_TABLE)                                                                   \
    X(fr_table_v0, (model(c, FC_FRICTION_TABLE), c->plant.friction.table_velocity[0] = (fc_real_t)0.5),                \
      "plant.friction.table_velocity", FC_ERR_TABLE)                                                                   \
    X(fr_table_v_nan, (model(c, FC_FRICTION_TABLE), c->plant.friction.table_velocity[1] = NAN),                        \
      "plant.friction.table_velocity", FC_ERR_NONFINITE)                                                               \
    X(fr_table_t, (model(c, FC_FRICTION_TABLE), c->plant.friction.table_torque[1] = -1),                               \
      "plant.friction.table_torque", FC_ERR_TABLE)                                                                     \
    X(fr_table_t_nan, (model(c, FC_FRICTION_TABLE), c->plant.friction.table_torque[0] = NAN),                          \
      "plant.friction.table_torque", FC_ERR_NONFINITE)                                                                 \
    X(fr_table_viscous, (model(c, FC_FRICTION_TABLE), c->plant.friction.positive.viscous = -1),                        \
      "plant.friction.positive.viscous", FC_ERR_FRICTION_PARAM)                                                        \
    X(sensor_kind, c->sensor.kind = (fc_sensor_kind_t)5, "sensor.kind", FC_ERR_SENSOR)                                 \
    X(sensor_cpr_low, c->sensor.counts_per_rev = 0, "sensor.counts_per_rev", FC_ERR_SENSOR)                            \
    X(sensor_cpr_high, c->sensor.counts_per_rev = BIG_COUNTS, "sensor.counts_per_rev", FC_ERR_SENSOR)                  \
    X(sensor_cpr_nan, c->sensor.counts_per_rev = NAN, "sensor.counts_per_rev", FC_ERR_NONFINITE)                       \
    X(sensor_noise, c->sensor.noise_std = -1, "sensor.noise_std", FC_ERR_SENSOR)                                       \
    X(sensor_noise_nan, c->sensor.noise_std = INFINITY, "sensor.noise_std", FC_ERR_NONFINITE)                          \
    X(ctl_kind, c->controller.kind = (fc_controller_kind_t)99, "controller.kind", FC_ERR_CONTROLLER)                   \
    X(ctl_period, c->controller.period = 0, "controller.period", FC_ERR_PERIOD)                                        \
    X(ctl_period_nan, c->controller.period = NAN, "controller.period", FC_ERR_NONFINITE)                               \
    X(ctl_dither, c->controller.dither = -1, "controller.dither", FC_ERR_LIMIT)                                        \
    X(ctl_dither_nan, c->controller.dither = NAN, "controller.dither", FC_ERR_NONFINITE)                               \
    X(pi_kp, c->controller.pi.kp = -1, "controller.pi.kp", FC_ERR_GAIN)                                                \
    X(pi_kp_nan, c->controller.pi.kp = NAN, "controller.pi.kp", FC_ERR_NONFINITE)                                      \
    X(pi_ki, c->controller.pi.ki = -1, "controller.pi.ki", FC_ERR_GAIN)                                                \
    X(pi_ki_nan, c->controller.pi.ki = INFINITY, "controller.pi.ki", FC_ERR_NONFINITE)                                 \
    X(pi_limit, c->controller.pi.output_limit = 0, "controller.pi.output_limit", FC_ERR_LIMIT)                         \
    X(pi_limit_nan, c->controller.pi.output_limit = NAN, "controller.pi.output_limit", FC_ERR_NONFINITE)               \
    X(nf_jmin_nan, (nf(c), c->controller.neurofuzzy.jacobian_min = NAN), "controller.neurofuzzy.jacobian_min",         \
      FC_ERR_NONFINITE)                                                                                                \
    X(nf_jmax_nan, (nf(c), c->controller.neurofuzzy.jacobian_max = NAN), "controller.neurofuzzy.jacobian_max",         \
      FC_ERR_NONFINITE)                                                                                                \
    X(nf_jmin, (nf(c), c->controller.neurofuzzy.jacobian_min = 2, c->controller.neurofuzzy.jacobian_max = 1),          \
      "controller.neurofuzzy.jacobian_min", FC_ERR_LIMIT)                                                              \
    X(nf_jmax_zero, (nf(c), c->controller.neurofuzzy.jacobian_max = 0), "controller.neurofuzzy.jacobian_max",          \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_jmax_neginf, (nf(c), c->controller.neurofuzzy.jacobian_max = -INFINITY),                                      \
      "controller.neurofuzzy.jacobian_max", FC_ERR_LIMIT)                                                              \
    X(nf_deadband, (nf(c), c->controller.neurofuzzy.sign_deadband = -1), "controller.neurofuzzy.sign_deadband",        \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_deadband_nan, (nf(c), c->controller.neurofuzzy.sign_deadband = NAN), "controller.neurofuzzy.sign_deadband",   \
      FC_ERR_NONFINITE)                                                                                                \
    X(nf_gain, (nf(c), c->controller.neurofuzzy.gain = INFINITY), "controller.neurofuzzy.gain", FC_ERR_NONFINITE)      \
    X(nf_normalise, (nf(c), c->controller.neurofuzzy.normalise = -1), "controller.neurofuzzy.normalise", FC_ERR_LIMIT) \
    X(nf_normalise_nan, (nf(c), c->controller.neurofuzzy.normalise = NAN), "controller.neurofuzzy.normalise",          \
      FC_ERR_NONFINITE)                                                                                                \
    X(nf_rest_level, (nf(c), c->controller.neurofuzzy.rest_sign_level = 0), "controller.neurofuzzy.rest_sign_level",   \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_rest_level_nan, (nf(c), c->controller.neurofuzzy.rest_sign_level = NAN),                                      \
      "controller.neurofuzzy.rest_sign_level", FC_ERR_NONFINITE)                                                       \
    X(nf_low_speed, (nf(c), c->controller.neurofuzzy.low_speed_velocity = -1),                                         \
      "controller.neurofuzzy.low_speed_velocity", FC_ERR_LIMIT)                                                        \
    X(nf_low_speed_nan, (nf(c), c->controller.neurofuzzy.low_speed_velocity = NAN),                                    \
      "controller.neurofuzzy.low_speed_velocity", FC_ERR_NONFINITE)                                                    \
    X(nf_rest_gain, (nf(c), c->controller.neurofuzzy.rest_gain = -1), "controller.neurofuzzy.rest_gain", FC_ERR_LIMIT) \
    X(nf_rest_gain_nan, (nf(c), c->controller.neurofuzzy.rest_gain = NAN), "controller.neurofuzzy.rest_gain",          \
      FC_ERR_NONFINITE)                                                                                                \
    X(nf_rest_samples, (nf(c), c->controller.neurofuzzy.rest_samples = -1), "controller.neurofuzzy.rest_samples",      \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_hold_deadband, (nf(c), c->controller.neurofuzzy.hold_deadband = -1), "controller.neurofuzzy.hold_deadband",   \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_hold_deadband_nan, (nf(c), c->controller.neurofuzzy.hold_deadband = NAN),                                     \
      "controller.neurofuzzy.hold_deadband", FC_ERR_NONFINITE)                                                         \
    X(nf_viscous_rate, (nf(c), c->controller.neurofuzzy.viscous_rate = -1), "controller.neurofuzzy.viscous_rate",      \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_viscous_rate_inf, (nf(c), c->controller.neurofuzzy.viscous_rate = INFINITY),                                  \
      "controller.neurofuzzy.viscous_rate", FC_ERR_NONFINITE)                                                          \
    X(nf_viscous_limit, (nf(c), c->controller.neurofuzzy.viscous_limit = -1), "controller.neurofuzzy.viscous_limit",   \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_viscous_limit_nan, (nf(c), c->controller.neurofuzzy.viscous_limit = NAN),                                     \
      "controller.neurofuzzy.viscous_limit", FC_ERR_NONFINITE)                                                         \
    X(nf_tuned_latency, (nf(c), c->controller.neurofuzzy.tuned_latency = -1), "controller.neurofuzzy.tuned_latency",   \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_tuned_latency_nan, (nf(c), c->controller.neurofuzzy.tuned_latency = NAN),                                     \
      "controller.neurofuzzy.tuned_latency", FC_ERR_NONFINITE)                                                         \
    X(nf_tuned_latency_small, (nf(c), c->controller.neurofuzzy.tuned_latency = 1e-9),                                  \
      "controller.neurofuzzy.tuned_latency", FC_ERR_LIMIT)                                                             \
    X(nf_lag_lead, (nf(c), c->controller.neurofuzzy.lag_lead = -0.1), "controller.neurofuzzy.lag_lead", FC_ERR_LIMIT)  \
    X(nf_lag_lead_big, (nf(c), c->controller.neurofuzzy.lag_lead = 1.5), "controller.neurofuzzy.lag_lead",             \
      FC_ERR_LIMIT)                                                                                                    \
    X(nf_lag_lead_nan, (nf(c), c->controller.neurofuzzy.lag_lead = NAN), "controller.neurofuzzy.lag_lead",             \
      FC_ERR_NONFINITE)                                                                                                \
    X(nf_law, (nf(c), c->controller.neurofuzzy.law = 9), "controller.neurofuzzy.law", FC_ERR_CONTROLLER)               \
    X(nfn_terms, (nf(c), c->controller.neurofuzzy.nfn.terms[1] = FC_NFN_MAX_TERMS + 1),                                \
      "controller.neurofuzzy.nfn.terms", FC_ERR_SIZE)                                                                  \
    X(nfn_terms_0, (nf(c), c->controller.neurofuzzy.nfn.terms[2] = 0), "controller.neurofuzzy.nfn.terms", FC_ERR_SIZE) \
    X(nfn_scale, (nf(c), c->controller.neurofuzzy.nfn.input_scale[2] = 0), "controller.neurofuzzy.nfn.input_scale",    \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_scale_nan, (nf(c), c->controller.neurofuzzy.nfn.input_scale[0] = NAN),                                       \
      "controller.neurofuzzy.nfn.input_scale", FC_ERR_NONFINITE)                                                       \
    X(nfn_out, (nf(c), c->controller.neurofuzzy.nfn.output_scale = 0), "controller.neurofuzzy.nfn.output_scale",       \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_out_nan, (nf(c), c->controller.neurofuzzy.nfn.output_scale = NAN), "controller.neurofuzzy.nfn.output_scale", \
      FC_ERR_NONFINITE)                                                                                                \
    X(nfn_centre, (nf(c), c->controller.neurofuzzy.nfn.centre[0][0] = 10), "controller.neurofuzzy.nfn.centre",         \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_centre_nan, (nf(c), c->controller.neurofuzzy.nfn.centre[1][2] = NAN), "controller.neurofuzzy.nfn.centre",    \
      FC_ERR_NONFINITE)                                                                                                \
    X(nfn_width, (nf(c), c->controller.neurofuzzy.nfn.width[0][1] = (fc_real_t)0.01),                                  \
      "controller.neurofuzzy.nfn.width", FC_ERR_LIMIT)                                                                 \
    X(nfn_width_nan, (nf(c), c->controller.neurofuzzy.nfn.width[2][1] = NAN), "controller.neurofuzzy.nfn.width",       \
      FC_ERR_NONFINITE)                                                                                                \
    X(nfn_weight, (nf(c), c->controller.neurofuzzy.nfn.weight[3] = 1000), "controller.neurofuzzy.nfn.weight",          \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_weight_nan, (nf(c), c->controller.neurofuzzy.nfn.weight[17] = NAN), "controller.neurofuzzy.nfn.weight",      \
      FC_ERR_NONFINITE)                                                                                                \
    X(nfn_rate_w, (nf(c), c->controller.neurofuzzy.nfn.rate_weight = -1), "controller.neurofuzzy.nfn.rate_weight",     \
      FC_ERR_RATE)                                                                                                     \
    X(nfn_rate_w_nan, (nf(c), c->controller.neurofuzzy.nfn.rate_weight = NAN),                                         \
      "controller.neurofuzzy.nfn.rate_weight", FC_ERR_NONFINITE)                                                       \
    X(nfn_rate_c, (nf(c), c->controller.neurofuzzy.nfn.rate_centre = -1), "controller.neurofuzzy.nfn.rate_centre",     \
      FC_ERR_RATE)                                                                                                     \
    X(nfn_rate_c_nan, (nf(c), c->controller.neurofuzzy.nfn.rate_centre = NAN),                                         \
      "controller.neurofuzzy.nfn.rate_centre", FC_ERR_NONFINITE)                                                       \
    X(nfn_rate_s, (nf(c), c->controller.neurofuzzy.nfn.rate_width = -1), "controller.neurofuzzy.nfn.rate_width",       \
      FC_ERR_RATE)                                                                                                     \
    X(nfn_rate_s_nan, (nf(c), c->controller.neurofuzzy.nfn.rate_width = NAN), "controller.neurofuzzy.nfn.rate_width",  \
      FC_ERR_NONFINITE)                                                                                                \
    X(nfn_floor, (nf(c), c->controller.neurofuzzy.nfn.width_floor = 0), "controller.neurofuzzy.nfn.width_floor",       \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_floor_neg, (nf(c), c->controller.neurofuzzy.nfn.width_floor = -1), "controller.neurofuzzy.nfn.width_floor",  \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_floor_nan, (nf(c), c->controller.neurofuzzy.nfn.width_floor = NAN), "controller.neurofuzzy.nfn.width_floor", \
      FC_ERR_NONFINITE)                                                                                                \
    X(nfn_wlimit, (nf(c), c->controller.neurofuzzy.nfn.weight_limit = 0), "controller.neurofuzzy.nfn.weight_limit",    \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_wlimit_neg, (nf(c), c->controller.neurofuzzy.nfn.weight_limit = -1),                                         \
      "controller.neurofuzzy.nfn.weight_limit", FC_ERR_LIMIT)                                                          \
    X(nfn_wlimit_nan, (nf(c), c->controller.neurofuzzy.nfn.weight_limit = NAN),                                        \
      "controller.neurofuzzy.nfn.weight_limit", FC_ERR_NONFINITE)                                                      \
    X(nfn_climit, (nf(c), c->controller.neurofuzzy.nfn.centre_limit = 0), "controller.neurofuzzy.nfn.centre_limit",    \
      FC_ERR_LIMIT)                                                                                                    \
    X(nfn_climit_nan, (nf(c), c->controller.neurofuzzy.nfn.centre_limit = NAN),                                        \
      "controller.neurofuzzy.nfn.centre_limit", FC_ERR_NONFINITE)                                                      \
    X(nni_hidden, (nf(c), c->controller.neurofuzzy.nni.hidden = 0), "controller.neurofuzzy.nni.hidden", FC_ERR_SIZE)   \
    X(nni_hidden_max, (nf(c), c->controller.neurofuzzy.nni.hidden = FC_NNI_MAX_HIDDEN + 1),                            \
      "controller.neurofuzzy.nni.hidden", FC_ERR_SIZE)                                                                 \
    X(nni_rate, (nf(c), c->controller.neurofuzzy.nni.rate = -1), "controller.neurofuzzy.nni.rate", FC_ERR_RATE)        \
    X(nni_rate_nan, (nf(c), c->controller.neurofuzzy.nni.rate = NAN), "controller.neurofuzzy.nni.rate",                \
      FC_ERR_NONFINITE)                                                                                                \
    X(nni_ts, (nf(c), c->controller.neurofuzzy.nni.torque_scale = 0), "controller.neurofuzzy.nni.torque_scale",        \
      FC_ERR_LIMIT)                                                                                                    \
    X(nni_ts_nan, (nf(c), c->controller.neurofuzzy.nni.torque_scale = NAN), "controller.neurofuzzy.nni.torque_scale",  \
      FC_ERR_NONFINITE)                                                                                                \
    X(nni_ws, (nf(c), c->controller.neurofuzzy.nni.velocity_scale = -1), "controller.neurofuzzy.nni.velocity_scale",   \
      FC_ERR_LIMIT)                                                                                                    \
    X(nni_ws_nan, (nf(c), c->controller.neurofuzzy.nni.velocity_scale = NAN),                                          \
      "controller.neurofuzzy.nni.velocity_scale", FC_ERR_NONFINITE)                                                    \
    X(nni_range, (nf(c), c->controller.neurofuzzy.nni.init_range = -1), "controller.neurofuzzy.nni.init_range",        \
      FC_ERR_LIMIT)                                                                                                    \
    X(nni_range_nan, (nf(c), c->controller.neurofuzzy.nni.init_range = NAN), "controller.neurofuzzy.nni.init_range",   \
      FC_ERR_NONFINITE)                                                                                                \
    X(cm_enable, (nf(c), c->controller.neurofuzzy.commission.enable = 2), "controller.neurofuzzy.commission.enable",   \
      FC_ERR_LIMIT)                                                                                                    \
    X(cm_excite, (nf(c), c->controller.neurofuzzy.commission.excite_time = 0),                                         \
      "controller.neurofuzzy.commission.excite_time", FC_ERR_LIMIT)                                                    \
    X(cm_excite_max, (nf(c), c->controller.neurofuzzy.commission.excite_time = 2 * (fc_real_t)FC_COMMISSION_TIME_MAX), \
      "controller.neurofuzzy.commission.excite_time", FC_ERR_LIMIT)                                                    \
    X(cm_amplitude, (nf(c), c->controller.neurofuzzy.commission.excite_amplitude = -1),                                \
      "controller.neurofuzzy.commission.excite_amplitude", FC_ERR_LIMIT)                                               \
    X(cm_hold, (nf(c), c->controller.neurofuzzy.commission.excite_hold = 0),                                           \
      "controller.neurofuzzy.commission.excite_hold", FC_ERR_LIMIT)                                                    \
    X(cm_dither, (nf(c), c->controller.neurofuzzy.commission.excite_dither = -1),                                      \
      "controller.neurofuzzy.commission.excite_dither", FC_ERR_LIMIT)                                                  \
    X(cm_learn, (nf(c), c->controller.neurofuzzy.commission.learn_time = -1),                                          \
      "controller.neurofuzzy.commission.learn_time", FC_ERR_LIMIT)                                                     \
    X(cm_learn_max, (nf(c), c->controller.neurofuzzy.commission.learn_time = 2 * (fc_real_t)FC_COMMISSION_TIME_MAX),   \
      "controller.neurofuzzy.commission.learn_time", FC_ERR_LIMIT)                                                     \
    X(cm_floor, (nf(c), c->controller.neurofuzzy.commission.floor_fraction = -1),                                      \
      "controller.neurofuzzy.commission.floor_fraction", FC_ERR_LIMIT)                                                 \
    X(cm_horizon, (nf(c), c->controller.neurofuzzy.commission.horizon_time = 0),                                       \
      "controller.neurofuzzy.commission.horizon_time", FC_ERR_LIMIT)                                                   \
    X(cm_gain_min, (nf(c), c->controller.neurofuzzy.commission.gain_min = 0),                                          \
      "controller.neurofuzzy.commission.gain_min", FC_ERR_LIMIT)                                                       \
    X(cm_gain_max, (nf(c), c->controller.neurofuzzy.commission.gain_max = (fc_real_t)1e-4),                            \
      "controller.neurofuzzy.commission.gain_max", FC_ERR_LIMIT)                                                       \
    X(cm_uncertainty, (nf(c), c->controller.neurofuzzy.commission.max_gain_uncertainty = 0),                           \
      "controller.neurofuzzy.commission.max_gain_uncertainty", FC_ERR_LIMIT)                                           \
    X(cm_torque_std, (nf(c), c->controller.neurofuzzy.commission.min_torque_std = -1),                                 \
      "controller.neurofuzzy.commission.min_torque_std", FC_ERR_LIMIT)                                                 \
    X(cm_moving, (nf(c), c->controller.neurofuzzy.commission.moving_velocity = -1),                                    \
      "controller.neurofuzzy.commission.moving_velocity", FC_ERR_LIMIT)                                                \
    X(cm_fraction, (nf(c), c->controller.neurofuzzy.commission.min_moving_fraction = 2),                               \
      "controller.neurofuzzy.commission.min_moving_fraction", FC_ERR_LIMIT)                                            \
    X(cm_runaway, (nf(c), c->controller.neurofuzzy.commission.runaway_factor = 0),                                     \
      "controller.neurofuzzy.commission.runaway_factor", FC_ERR_LIMIT)                                                 \
    X(cm_runaway_time, (nf(c), c->controller.neurofuzzy.commission.runaway_time = NAN),                                \
      "controller.neurofuzzy.commission.runaway_time", FC_ERR_NONFINITE)                                               \
    X(cm_retune, (nf(c), c->controller.neurofuzzy.commission.retune_radius = 1),                                       \
      "controller.neurofuzzy.commission.retune_radius", FC_ERR_LIMIT)                                                  \
    X(cm_retune_nan, (nf(c), c->controller.neurofuzzy.commission.retune_radius = NAN),                                 \
      "controller.neurofuzzy.commission.retune_radius", FC_ERR_NONFINITE)                                              \
    X(pl_enable, (nf(c), c->controller.neurofuzzy.plausibility.enable = 3),                                            \
      "controller.neurofuzzy.plausibility.enable", FC_ERR_LIMIT)                                                       \
    X(pl_accel, (nf(c), c->controller.neurofuzzy.plausibility.max_acceleration = 0),                                   \
      "controller.neurofuzzy.plausibility.max_acceleration", FC_ERR_LIMIT)                                             \
    X(pl_accel_nan, (nf(c), c->controller.neurofuzzy.plausibility.max_acceleration = NAN),                             \
      "controller.neurofuzzy.plausibility.max_acceleration", FC_ERR_NONFINITE)                                         \
    X(pl_velocity, (nf(c), c->controller.neurofuzzy.plausibility.max_velocity = -1),                                   \
      "controller.neurofuzzy.plausibility.max_velocity", FC_ERR_LIMIT)                                                 \
    X(pl_margin, (nf(c), c->controller.neurofuzzy.plausibility.accel_margin = (fc_real_t)0.5),                         \
      "controller.neurofuzzy.plausibility.accel_margin", FC_ERR_LIMIT)                                                 \
    X(pl_frozen, (nf(c), c->controller.neurofuzzy.plausibility.frozen_time = 2 * (fc_real_t)FC_COMMISSION_TIME_MAX),   \
      "controller.neurofuzzy.plausibility.frozen_time", FC_ERR_LIMIT)                                                  \
    X(pl_frozen_fraction, (nf(c), c->controller.neurofuzzy.plausibility.frozen_torque_fraction = 0),                   \
      "controller.neurofuzzy.plausibility.frozen_torque_fraction", FC_ERR_LIMIT)                                       \
    X(pl_sign_time, (nf(c), c->controller.neurofuzzy.plausibility.sign_time = 0),                                      \
      "controller.neurofuzzy.plausibility.sign_time", FC_ERR_LIMIT)                                                    \
    X(pl_threshold, (nf(c), c->controller.neurofuzzy.plausibility.sign_threshold = 1),                                 \
      "controller.neurofuzzy.plausibility.sign_threshold", FC_ERR_LIMIT)                                               \
    X(pl_threshold_low, (nf(c), c->controller.neurofuzzy.plausibility.sign_threshold = -1),                            \
      "controller.neurofuzzy.plausibility.sign_threshold", FC_ERR_LIMIT)                                               \
    X(pl_sign_velocity, (nf(c), c->controller.neurofuzzy.plausibility.sign_velocity = -1),                             \
      "controller.neurofuzzy.plausibility.sign_velocity", FC_ERR_LIMIT)                                                \
    X(pl_sign_fraction, (nf(c), c->controller.neurofuzzy.plausibility.sign_torque_fraction = 1),                       \
      "controller.neurofuzzy.plausibility.sign_torque_fraction", FC_ERR_LIMIT)                                         \
    X(pl_hold, (nf(c), c->controller.neurofuzzy.plausibility.hold_samples = -1),                                       \
      "controller.neurofuzzy.plausibility.hold_samples", FC_ERR_LIMIT)                                                 \
    X(pl_hold_max, (nf(c), c->controller.neurofuzzy.plausibility.hold_samples = FC_PLAUSIBILITY_HOLD_MAX + 1),         \
      "controller.neurofuzzy.plausibility.hold_samples", FC_ERR_LIMIT)                                                 \
    X(pl_stand_in, (nf(c), c->controller.neurofuzzy.plausibility.stand_in_time = -1),                                  \
      "controller.neurofuzzy.plausibility.stand_in_time", FC_ERR_LIMIT)                                                \
    X(pl_stand_in_max, (nf(c), c->controller.neurofuzzy.plausibility.stand_in_time = 2),                               \
      "controller.neurofuzzy.plausibility.stand_in_time", FC_ERR_LIMIT)                                                \
    X(pl_stand_in_nan, (nf(c), c->controller.neurofuzzy.plausibility.stand_in_time = NAN),                             \
      "controller.neurofuzzy.plausibility.stand_in_time", FC_ERR_NONFINITE)                                            \
    X(pl_stall_factor, (nf(c), c->controller.neurofuzzy.plausibility.stall_factor = -1),                               \
      "controller.neurofuzzy.plausibility.stall_factor", FC_ERR_LIMIT)                                                 \
    X(pl_stall_factor_inf, (nf(c), c->controller.neurofuzzy.plausibility.stall_factor = INFINITY),                     \
      "controller.neurofuzzy.plausibility.stall_factor", FC_ERR_NONFINITE)                                             \
    X(pl_stall_time, (nf(c), c->controller.neurofuzzy.plausibility.stall_time = 0),                                    \
      "controller.neurofuzzy.plausibility.stall_time", FC_ERR_LIMIT)                                                   \
    X(pl_stall_time_max, (nf(c), c->controller.neurofuzzy.plausibility.stall_time = 2e6),                              \
      "controller.neurofuzzy.plausibility.stall_time", FC_ERR_LIMIT)                                                   \
    X(pl_stall_time_nan, (nf(c), c->controller.neurofuzzy.plausibility.stall_time = NAN),                              \
      "controller.neurofuzzy.plausibility.stall_time", FC_ERR_NONFINITE)                                               \
    X(pl_residual_factor, (nf(c), c->controller.neurofuzzy.plausibility.residual_factor = -1),                         \
      "controller.neurofuzzy.plausibility.residual_factor", FC_ERR_LIMIT)                                              \
    X(pl_residual_factor_nan, (nf(c), c->controller.neurofuzzy.plausibility.residual_factor = NAN),                    \
      "controller.neurofuzzy.plausibility.residual_factor", FC_ERR_NONFINITE)                                          \
    X(ff_coulomb, (c->controller.kind = FC_CONTROLLER_COULOMB_FF, c->controller.baseline.coulomb_ff.coulomb = -1),     \
      "controller.baseline.coulomb_ff.coulomb", FC_ERR_LIMIT)                                                          \
    X(ff_deadband, (c->controller.kind = FC_CONTROLLER_COULOMB_FF, c->controller.baseline.coulomb_ff.deadband = NAN),  \
      "controller.baseline.coulomb_ff.deadband", FC_ERR_NONFINITE)                                                     \
    X(ff_source,                                                                                                       \
      (c->controller.kind = FC_CONTROLLER_COULOMB_FF,                                                                  \
       c->controller.baseline.coulomb_ff.sign_source = (fc_velocity_source_t)7),                                       \
      "controller.baseline.coulomb_ff.sign_source", FC_ERR_CONTROLLER)                                                 \
    X(lg_s0, (c->controller.kind = FC_CONTROLLER_LUGRE_OBSERVER, c->controller.baseline.lugre.stiffness = 0),          \
      "controller.baseline.lugre.stiffness", FC_ERR_FRICTION_PARAM)                                                    \
    X(lg_fs, (c->controller.kind = FC_CONTROLLER_LUGRE_OBSERVER, c->controller.baseline.lugre.breakaway = 0),          \
      "controller.baseline.lugre.breakaway", FC_ERR_FRICTION_PARAM)                                                    \
    X(lg_gain, (c->controller.kind = FC_CONTROLLER_LUGRE_OBSERVER, c->controller.baseline.lugre.gain = -1),            \
      "controller.baseline.lugre.gain", FC_ERR_GAIN)                                                                   \
    X(lg_viscous, (c->controller.kind = FC_CONTROLLER_LUGRE_OBSERVER, c->controller.baseline.lugre.viscous = NAN),     \
      "controller.baseline.lugre.viscous", FC_ERR_NONFINITE)                                                           \
    X(lg_source,                                                                                                       \
      (c->controller.kind = FC_CONTROLLER_LUGRE_OBSERVER,                                                              \
       c->controller.baseline.lugre.velocity_source = (fc_velocity_source_t)9),                                        \
      "controller.baseline.lugre.velocity_source", FC_ERR_CONTROLLER)                                                  \
    X(fp_gain, (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK, c->controller.baseline.friedland_park.gain = 0),    \
      "controller.baseline.friedland_park.gain", FC_ERR_GAIN)                                                          \
    X(fp_exponent,                                                                                                     \
      (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK, c->controller.baseline.friedland_park.exponent = -1),        \
      "controller.baseline.friedland_park.exponent", FC_ERR_GAIN)                                                      \
    X(fp_inertia,                                                                                                      \
      (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK, c->controller.baseline.friedland_park.inertia = 0),          \
      "controller.baseline.friedland_park.inertia", FC_ERR_INERTIA)                                                    \
    X(fp_damping,                                                                                                      \
      (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK, c->controller.baseline.friedland_park.damping = -1),         \
      "controller.baseline.friedland_park.damping", FC_ERR_DAMPING)                                                    \
    X(fp_estimate,                                                                                                     \
      (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK,                                                              \
       c->controller.baseline.friedland_park.initial_estimate = 20),                                                   \
      "controller.baseline.friedland_park.initial_estimate", FC_ERR_LIMIT)                                             \
    X(fp_limit,                                                                                                        \
      (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK, c->controller.baseline.friedland_park.estimate_limit = NAN), \
      "controller.baseline.friedland_park.estimate_limit", FC_ERR_NONFINITE)                                           \
    X(fp_floor,                                                                                                        \
      (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK, c->controller.baseline.friedland_park.velocity_floor = 0),   \
      "controller.baseline.friedland_park.velocity_floor", FC_ERR_LIMIT)                                               \
    X(fp_deadband,                                                                                                     \
      (c->controller.kind = FC_CONTROLLER_FRIEDLAND_PARK, c->controller.baseline.friedland_park.deadband = -1),        \
      "controller.baseline.friedland_park.deadband", FC_ERR_LIMIT)                                                     \
    X(stiff_bristles, (model(c, FC_FRICTION_LUGRE), c->plant.friction.stiffness = (fc_real_t)1e14),                    \
      "plant.friction.stiffness", FC_ERR_STIFF)                                                                        \
    X(stiff_tanh, (model(c, FC_FRICTION_TANH), c->plant.friction.tanh_velocity = (fc_real_t)1e-12),                    \
      "plant.friction.tanh_velocity", FC_ERR_STIFF)                                                                    \
    X(stiff_armature, (armature(c), c->plant.armature.inductance = (fc_real_t)1e-12), "plant.armature.inductance",     \
      FC_ERR_STIFF)                                                                                                    \
    X(stiff_damping, c->plant.damping = (fc_real_t)1e9, "controller.period", FC_ERR_STIFF)

#define DEFINE_CASE(name, statements, path, status)                                                                    \
    static void break_##name(cfg_t *c)                                                                                 \
    {                                                                                                                  \
        statements;                                                                                                    \
    }
CASES(DEFINE_CASE)

typedef struct {
    const char *name;
    void (*apply)(cfg_t *);
    const char *path;
    fc_status_t status;
} case_t;

#define ROW(name, statements, path, status) {#name, break_##name, path, status},
static const case_t g_cases[] = {CASES(ROW)};

static int starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* The validator of the struct at `prefix` reports the path's tail. */
static void check_tail(const case_t *k, const cfg_t *c, const char *prefix, fc_status_t st, const char *field)
{
    const char *tail = SHOWN(k->path + strlen(prefix));
    if (st != k->status || !field || strcmp(field, tail) != 0) {
        ++g_failed;
        printf("FAIL %s: validator of %s gave %s \"%s\", expected %s \"%s\"\n", k->name, prefix, fc_status_name(st),
               field ? field : "(null)", fc_status_name(k->status), tail);
    } else {
        ++g_passed;
    }
    (void)c;
}

static void run_case(const case_t *k)
{
    cfg_t c = fc_sim_default_config();
    fc_sim_t sim;
    const char *field = "unset";
    fc_status_t st;
    k->apply(&c);
    st = fc_sim_validate(&c, &field);
    if (st != k->status || !field || strcmp(field, SHOWN(k->path)) != 0) {
        ++g_failed;
        printf("FAIL %s: fc_sim_validate gave %s \"%s\", expected %s \"%s\"\n", k->name, fc_status_name(st),
               field ? field : "(null)", fc_status_name(k->status), k->path);
        return;
    }
    ++g_passed;
    /* the init reports the same status, and a NULL field pointer is fine */
    CHECK_STATUS(fc_sim_init(&sim, &c), k->status);
    CHECK_STATUS(fc_sim_validate(&c, NULL), k->status);
    CHECK_STATUS(fc_env_validate(&c, FC_ENV_ADD_TO_CONTROLLER, &field), k->status);
    CHECK(field && strcmp(field, SHOWN(k->path)) == 0);
    /* a requirement follows the name */
    {
        const char *rule = fc_field_rule(field);
        CHECK(rule && (starts_with(rule, "must") || starts_with(rule, "unknown") || starts_with(rule, "too") ||
                       strcmp(rule, SHOWN("-")) == 0));
    }
    if (k->status == FC_ERR_STIFF) {
        if (starts_with(k->path, FC_PATH_PLANT)) {
            st = fc_plant_validate_period(&c.plant, c.controller.period, &field);
            check_tail(k, &c, FC_PATH_PLANT, st, field);
        } else {
            CHECK_STATUS(fc_plant_validate_period(&c.plant, c.controller.period, &field), FC_ERR_STIFF);
            CHECK(field == NULL);
        }
        return;
    }
    if (starts_with(k->path, FC_PATH_FRICTION)) {
        st = fc_friction_validate(&c.plant.friction, &field);
        check_tail(k, &c, FC_PATH_FRICTION, st, field);
        CHECK_STATUS(fc_friction_validate(&c.plant.friction, NULL), k->status);
    }
    if (starts_with(k->path, FC_PATH_PLANT)) {
        st = fc_plant_validate(&c.plant, &field);
        check_tail(k, &c, FC_PATH_PLANT, st, field);
        st = fc_plant_validate_period(&c.plant, c.controller.period, &field);
        check_tail(k, &c, FC_PATH_PLANT, st, field);
        CHECK_STATUS(fc_plant_validate(&c.plant, NULL), k->status);
    }
    if (starts_with(k->path, FC_PATH_SENSOR)) {
        st = fc_sensor_validate(&c.sensor, &field);
        check_tail(k, &c, FC_PATH_SENSOR, st, field);
        CHECK_STATUS(fc_sensor_validate(&c.sensor, NULL), k->status);
    }
    if (starts_with(k->path, FC_PATH_CONTROLLER)) {
        st = fc_controller_validate(&c.controller, &field);
        check_tail(k, &c, FC_PATH_CONTROLLER, st, field);
        CHECK_STATUS(fc_controller_validate(&c.controller, NULL), k->status);
    }
    if (starts_with(k->path, FC_PATH_PI)) {
        st = fc_pi_validate(&c.controller.pi, &field);
        check_tail(k, &c, FC_PATH_PI, st, field);
    }
    if (starts_with(k->path, FC_PATH_NFN)) {
        st = fc_nfn_validate(&c.controller.neurofuzzy.nfn, &field);
        check_tail(k, &c, FC_PATH_NFN, st, field);
        CHECK_STATUS(fc_nfn_validate(&c.controller.neurofuzzy.nfn, NULL), k->status);
    }
    if (starts_with(k->path, FC_PATH_NNI)) {
        st = fc_nni_validate(&c.controller.neurofuzzy.nni, &field);
        check_tail(k, &c, FC_PATH_NNI, st, field);
    }
    if (starts_with(k->path, FC_PATH_COMMISSION)) {
        st = fc_commission_validate(&c.controller.neurofuzzy.commission, &field);
        check_tail(k, &c, FC_PATH_COMMISSION, st, field);
    }
    if (starts_with(k->path, FC_PATH_PLAUSIBILITY)) {
        st = fc_plausibility_validate(&c.controller.neurofuzzy.plausibility, &field);
        check_tail(k, &c, FC_PATH_PLAUSIBILITY, st, field);
    }
    if (starts_with(k->path, FC_PATH_BASELINE)) {
        fc_baseline_kind_t kind = (fc_baseline_kind_t)(c.controller.kind - FC_CONTROLLER_COULOMB_FF);
        st = fc_baseline_validate(kind, &c.controller.baseline, &field);
        check_tail(k, &c, FC_PATH_BASELINE, st, field);
    }
}

/* Valid configurations: FC_OK and a NULL field, for every kind and model the table breaks. */
static void test_valid(void)
{
    static const fc_friction_model_t models[] = {FC_FRICTION_NONE,       FC_FRICTION_COULOMB, FC_FRICTION_STRIBECK,
                                                 FC_FRICTION_ASYMMETRIC, FC_FRICTION_LUGRE,   FC_FRICTION_DAHL,
                                                 FC_FRICTION_TANH,       FC_FRICTION_TABLE};
    size_t i;
    int kind;
    for (i = 0; i < sizeof models / sizeof models[0]; ++i)
        for (kind = FC_CONTROLLER_PI; kind <= FC_CONTROLLER_FRIEDLAND_PARK; ++kind) {
            cfg_t c = fc_sim_default_config();
            const char *field = "unset";
            model(&c, models[i]);
            c.controller.kind = (fc_controller_kind_t)kind;
            CHECK_STATUS(fc_sim_validate(&c, &field), FC_OK);
            CHECK(field == NULL);
        }
    {
        cfg_t c = fc_sim_default_config();
        const char *field = "unset";
        armature(&c);
        CHECK_STATUS(fc_sim_validate(&c, &field), FC_OK);
        CHECK(field == NULL);
        /* a width at the floor is valid: the learning projection clamps the widths to it */
        nf(&c);
        c.controller.neurofuzzy.nfn.width[0][0] = c.controller.neurofuzzy.nfn.width_floor;
        CHECK_STATUS(fc_sim_validate(&c, &field), FC_OK);
    }
}

static void test_null(void)
{
    const char *field = "unset";
    cfg_t c = fc_sim_default_config();
    CHECK_STATUS(fc_sim_validate(NULL, &field), FC_ERR_NULL);
    CHECK(field == NULL);
    CHECK_STATUS(fc_plant_validate(NULL, NULL), FC_ERR_NULL);
    CHECK_STATUS(fc_controller_validate(NULL, NULL), FC_ERR_NULL);
    CHECK_STATUS(fc_env_validate(&c, 7, &field), FC_ERR_CONTROLLER);
    CHECK(field == NULL);
    CHECK_STATUS(fc_baseline_validate((fc_baseline_kind_t)9, &c.controller.baseline, &field), FC_ERR_CONTROLLER);
    CHECK(field == NULL);
    CHECK(fc_field_rule(NULL) == NULL);
}

int main(void)
{
    size_t i;
    for (i = 0; i < sizeof g_cases / sizeof g_cases[0]; ++i)
        run_case(&g_cases[i]);
    test_valid();
    test_null();
    printf("test_validate: %d cases\n", (int)(sizeof g_cases / sizeof g_cases[0]));
    return check_summary("test_validate");
}
