/*
 * Tests of the NFN learning laws of fc_controller.c (fc_nfc_law_t): validation,
 * the paper law as the default, and for each of the other laws the exact weight
 * step w_k += eta_c * s_o * g * phi_k(k-1) with the teaching signal g the law
 * defines (recomputed here from the controller's own outputs), the NLMS
 * normalisation, no learning while the gain is not identified, the sign of the
 * gain, and what reset and restart do with the gain.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fricomp.h"
#include "check.h"

#ifdef FC_USE_FLOAT
#define TOL_STEP 1e-6
#define VARIANT "float"
#else
#define TOL_STEP 1e-13
#define VARIANT "double"
#endif

static fc_controller_config_t nf_config(int32_t law, double gain)
{
    fc_controller_config_t cfg = fc_controller_default_config();
    cfg.kind = FC_CONTROLLER_NEUROFUZZY;
    cfg.neurofuzzy.law = law;
    cfg.neurofuzzy.gain = (fc_real_t)gain;
    cfg.neurofuzzy.sign_at_rest_from_error = 1;
    cfg.neurofuzzy.sign_deadband = (fc_real_t)0.005;
    cfg.neurofuzzy.nfn.output_scale = (fc_real_t)1.5; /* s_o != 1, so a missing factor shows */
    return cfg;
}

static fc_status_t status_of(fc_controller_config_t cfg)
{
    fc_controller_t c;
    return fc_controller_init(&c, &cfg);
}

static void test_validation(void)
{
    fc_controller_config_t ok = nf_config(FC_NFC_LAW_HYBRID, 0.05), c;
    fc_controller_config_t d = fc_controller_default_config();
    CHECK(d.neurofuzzy.law == FC_NFC_LAW_INDIRECT); /* the paper's law is the default */
    CHECK(d.neurofuzzy.gain == 0 && d.neurofuzzy.normalise == 0);
    CHECK_STATUS(status_of(ok), FC_OK);
    c = ok;
    c.neurofuzzy.law = -1;
    CHECK_STATUS(status_of(c), FC_ERR_CONTROLLER);
    c = ok;
    c.neurofuzzy.law = FC_NFC_LAW_HYBRID + 1;
    CHECK_STATUS(status_of(c), FC_ERR_CONTROLLER);
    c = ok;
    c.neurofuzzy.gain = NAN;
    CHECK_STATUS(status_of(c), FC_ERR_NONFINITE);
    c = ok;
    c.neurofuzzy.gain = INFINITY;
    CHECK_STATUS(status_of(c), FC_ERR_NONFINITE);
    c = ok;
    c.neurofuzzy.gain = -1;
    CHECK_STATUS(status_of(c), FC_OK); /* a sign, checked by the law */
    c = ok;
    c.neurofuzzy.normalise = -1;
    CHECK_STATUS(status_of(c), FC_ERR_LIMIT);
    c = ok;
    c.neurofuzzy.normalise = NAN;
    CHECK_STATUS(status_of(c), FC_ERR_NONFINITE);
    CHECK(d.neurofuzzy.rest_sign_level == 1 && d.neurofuzzy.low_speed_velocity == 0); /* paper inputs */
    c = ok;
    c.neurofuzzy.rest_sign_level = 0;
    CHECK_STATUS(status_of(c), FC_ERR_LIMIT);
    c = ok;
    c.neurofuzzy.rest_sign_level = INFINITY;
    CHECK_STATUS(status_of(c), FC_ERR_NONFINITE);
    c = ok;
    c.neurofuzzy.low_speed_velocity = -1;
    CHECK_STATUS(status_of(c), FC_ERR_LIMIT);
    c = ok;
    c.neurofuzzy.low_speed_velocity = NAN;
    CHECK_STATUS(status_of(c), FC_ERR_NONFINITE);
    CHECK(d.neurofuzzy.rest_gain == 0);
    c = ok;
    c.neurofuzzy.rest_gain = -1;
    CHECK_STATUS(status_of(c), FC_ERR_LIMIT);
    c = ok;
    c.neurofuzzy.rest_gain = NAN;
    CHECK_STATUS(status_of(c), FC_ERR_NONFINITE);
}

/* A first-order motor with Coulomb friction, enough to move the NFN through its rules. */
typedef struct {
    double w;
} motor_t;

static double motor_step(motor_t *m, double torque)
{
    double s = m->w > 0 ? 1.0 : (m->w < 0 ? -1.0 : 0.0);
    m->w = 0.9365 * m->w + 0.0677 * (torque - 0.3 * s);
    return m->w;
}

/* Runs n samples and checks every weight step from sample 3 on against the law's
 * g; `rest` forces the measurement to 0 (the shaft at rest) on every sample. */
static void check_steps_scaled(int32_t law, double gain, double normalise, int rest, int n, double rest_gain,
                               double scale)
{
    fc_controller_config_t cfg = nf_config(law, gain);
    fc_controller_t c;
    motor_t m = {0};
    double w = 0, worst = 0, moved = 0;
    int k, j;
    cfg.neurofuzzy.normalise = (fc_real_t)normalise;
    cfg.neurofuzzy.rest_gain = (fc_real_t)rest_gain;
    if (scale != 1) /* tuned at another period: every step of these laws times period / tuned_period */
        cfg.neurofuzzy.tuned_period = (fc_real_t)(1e-3 / scale);
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    for (k = 0; k < n; ++k) {
        fc_real_t before[FC_NFN_MAX_RULES], phi[FC_NFN_MAX_RULES];
        double ref = sin(2 * 3.14159265358979 * 0.5 * k * 1e-3), meas = rest ? 0.0 : w, e, g, energy = 0;
        const int rules = c.nfc.nfn.rules;
        const double so = c.nfc.nfn.cfg.output_scale, eta = c.nfc.nfn.cfg.rate_weight;
        const int saturated = c.nfc.saturated; /* T(k-1) hit the limit: sample k teaches nothing */
        memcpy(before, c.nfc.nfn.weight, sizeof before);
        memcpy(phi, c.nfc.trace.phi, sizeof phi); /* the activations that produced T(k-1) */
        w = motor_step(&m, fc_controller_step(&c, (fc_real_t)ref, (fc_real_t)meas));
        if (k < 2)
            continue; /* the NNI's history is not full yet: no update */
        e = ref - meas;
        if (law == FC_NFC_LAW_SIGN)
            g = ref - c.nfc.nni_output; /* e_c = w_d - w-hat (eq. 9) */
        else if (law == FC_NFC_LAW_NORMALISED)
            g = (ref - c.nfc.nni_output) / fabs(gain);
        else if (law == FC_NFC_LAW_FEEDBACK_ERROR || fabs(meas) > 0.005)
            g = c.t1;
        else
            /* hybrid at rest: the PI's proportional part, rest_gain beyond the dead band */
            g = (rest_gain > 0 && fabs(e) > c.cfg.neurofuzzy.sign_deadband ? rest_gain : c.cfg.pi.kp) * e;
        if (gain < 0)
            g = -g;
        if (gain == 0 || saturated)
            g = 0;
        for (j = 0; j < rules; ++j)
            energy += phi[j] * phi[j];
        if (normalise > 0)
            g /= normalise + so * so * energy;
        g *= scale;
        for (j = 0; j < rules; ++j) {
            double step = c.nfc.nfn.weight[j] - before[j], expected = eta * so * g * phi[j];
            double err = fabs(step - expected) / (1e-3 + fabs(expected));
            if (fabs(c.nfc.nfn.weight[j]) >= c.nfc.nfn.cfg.weight_limit)
                continue; /* projected: with the gain's sign wrong for this motor the weights run away */
            if (err > worst)
                worst = err;
            moved += fabs(step);
        }
    }
    CHECK(worst <= TOL_STEP * 1e3);
    if (gain == 0)
        CHECK(moved == 0); /* not identified: the NFN does not learn */
    else
        CHECK(moved > 0);
    if (worst > TOL_STEP * 1e3)
        printf("  law %d gain %g normalise %g rest %d: worst relative step error %.3g\n", (int)law, gain, normalise,
               rest, worst);
}

static void check_steps_rest_gain(int32_t law, double gain, double normalise, int rest, int n, double rest_gain)
{
    check_steps_scaled(law, gain, normalise, rest, n, rest_gain, 1);
}

static void check_steps(int32_t law, double gain, double normalise, int rest, int n)
{
    check_steps_rest_gain(law, gain, normalise, rest, n, 0);
}

static void test_weight_steps(void)
{
    check_steps_rest_gain(FC_NFC_LAW_HYBRID, 0.05, 0, 1, 500, 12.0);
    check_steps(FC_NFC_LAW_SIGN, 0.05, 0, 0, 3000);
    check_steps(FC_NFC_LAW_SIGN, -0.05, 0, 0, 3000);
    check_steps(FC_NFC_LAW_NORMALISED, 0.05, 0, 0, 3000);
    check_steps(FC_NFC_LAW_FEEDBACK_ERROR, 0.05, 0, 0, 3000);
    check_steps(FC_NFC_LAW_FEEDBACK_ERROR, -0.05, 0, 0, 3000);
    check_steps(FC_NFC_LAW_FEEDBACK_ERROR, 0.05, 0.5, 0, 3000);
    check_steps(FC_NFC_LAW_HYBRID, 0.05, 0, 0, 3000);
    check_steps(FC_NFC_LAW_HYBRID, 0.05, 0, 1, 500);
    check_steps(FC_NFC_LAW_HYBRID, 0.05, 0.2, 1, 500);
    check_steps(FC_NFC_LAW_HYBRID, 0, 0, 0, 3000);
    check_steps(FC_NFC_LAW_FEEDBACK_ERROR, 0, 0, 0, 3000);
}

static void test_gain_reset_and_restart(void)
{
    fc_controller_config_t cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    fc_controller_t c;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.gain == cfg.neurofuzzy.gain);
    c.nfc.gain = (fc_real_t)0.02; /* as commissioning would set it */
    fc_controller_restart(&c);
    CHECK(c.nfc.gain == (fc_real_t)0.02); /* a new run keeps what was identified */
    fc_controller_reset(&c);
    CHECK(c.nfc.gain == cfg.neurofuzzy.gain); /* back to the configuration */
}

/* The third NFN input: rest_sign_level * sgn(e) at rest, sgn(w) (1 + max(0, 1 - |w|/v)) moving slowly. */
static void test_direction_input(void)
{
    fc_controller_config_t cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    fc_controller_t c;
    cfg.neurofuzzy.rest_sign_level = 2;
    cfg.neurofuzzy.low_speed_velocity = (fc_real_t)0.1;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    fc_controller_step(&c, (fc_real_t)-0.5, 0); /* at rest, e < 0 */
    CHECK_NEAR(c.nfc.trace.x[2], -2.0, 1e-6);
    fc_controller_step(&c, 0, (fc_real_t)0.05); /* moving slowly forwards: 1 + (1 - 0.5) */
    CHECK_NEAR(c.nfc.trace.x[2], 1.5, 1e-6);
    fc_controller_step(&c, 0, (fc_real_t)-0.3); /* at speed backwards */
    CHECK_NEAR(c.nfc.trace.x[2], -1.0, 1e-6);
}

/* A saturated command says nothing about the torque missing: the new laws skip the sample after it. */
static void test_no_learning_after_saturation(void)
{
    fc_controller_config_t cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    fc_controller_t c;
    fc_real_t before[FC_NFN_MAX_RULES];
    int k, moved = 0;
    cfg.pi.output_limit = (fc_real_t)0.01; /* every command of a 1 rad/s error saturates */
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    memcpy(before, c.nfc.nfn.weight, sizeof before);
    for (k = 0; k < 200; ++k)
        fc_controller_step(&c, 1, (fc_real_t)(k % 2 ? 0.2 : 0.0));
    for (k = 0; k < c.nfc.nfn.rules; ++k)
        moved |= c.nfc.nfn.weight[k] != before[k];
    CHECK(c.nfc.saturated == 1);
    CHECK(moved == 0);
}

/* The viscous feedforward: b(k) = clamp(b(k-1) + viscous_rate * g * w_d(k-1)) while moving, and
 * T2 = NFN + b * w_d(k); b unchanged at rest, kept by restart, zeroed by reset, and off (0) at rate 0. */
static void test_viscous_feedforward(void)
{
    fc_controller_config_t cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    fc_controller_t c;
    motor_t m = {0};
    double w = 0, worst = 0, ref_past = 0, worst_t2 = 0;
    const double rate = 2e-3, limit = 0.5;
    int k, moved_steps = 0, rest_steps_changed = 0;
    cfg.neurofuzzy.viscous_rate = (fc_real_t)rate;
    cfg.neurofuzzy.viscous_limit = (fc_real_t)limit;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    for (k = 0; k < 4000; ++k) {
        double ref = sin(2 * 3.14159265358979 * 0.5 * k * 1e-3), meas = w, g, expected;
        double before = fc_controller_viscous(&c);
        const int saturated = c.nfc.saturated;
        w = motor_step(&m, fc_controller_step(&c, (fc_real_t)ref, (fc_real_t)meas));
        /* T2 = the NFN's output + b * w_d(k), with the b after this sample's update */
        {
            double t2 = c.nfc.trace.output + fc_controller_viscous(&c) * ref;
            double err = fabs(c.t2 - t2);
            if (err > worst_t2)
                worst_t2 = err;
        }
        if (k < 2) {
            ref_past = ref;
            continue;
        }
        if (fabs(meas) > 0.005 && !saturated) {
            g = c.t1;
            expected = before + rate * g * ref_past;
            expected = expected < 0 ? 0 : (expected > limit ? limit : expected);
            if (fabs(fc_controller_viscous(&c) - expected) > worst)
                worst = fabs(fc_controller_viscous(&c) - expected);
            ++moved_steps;
        } else if (fc_controller_viscous(&c) != before)
            ++rest_steps_changed;
        ref_past = ref;
    }
    CHECK(worst <= TOL_STEP * 10);
    CHECK(worst_t2 <= TOL_STEP * 10);
    CHECK(moved_steps > 1000);
    CHECK(rest_steps_changed == 0);
    CHECK(fc_controller_viscous(&c) > 0 && fc_controller_viscous(&c) <= limit);
    {
        double b = fc_controller_viscous(&c);
        fc_controller_restart(&c);
        CHECK(fc_controller_viscous(&c) == b); /* learned: a new run keeps it */
        fc_controller_reset(&c);
        CHECK(fc_controller_viscous(&c) == 0);
    }
    /* rate 0 (the paper's and the default config's): b stays 0 */
    cfg.neurofuzzy.viscous_rate = 0;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    m.w = w = 0;
    for (k = 0; k < 2000; ++k)
        w = motor_step(&m, fc_controller_step(&c, (fc_real_t)sin(3.14159265358979 * k * 1e-3), (fc_real_t)w));
    CHECK(fc_controller_viscous(&c) == 0);
}

/* hold_deadband: a reference at rest gives T2 = 0 whatever the measurement, and teaches nothing */
static void test_hold_at_rest(void)
{
    fc_controller_config_t cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    fc_controller_t c;
    fc_real_t before[FC_NFN_MAX_RULES];
    uint32_t state = 12345u;
    int k, nonzero = 0, j, changed = 0;
    cfg.neurofuzzy.hold_deadband = (fc_real_t)1e-3;
    cfg.neurofuzzy.rest_gain = 400;
    for (j = 0; j < FC_NFN_MAX_RULES; ++j)
        cfg.neurofuzzy.nfn.weight[j] = (fc_real_t)0.4;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    memcpy(before, c.nfc.nfn.weight, sizeof before);
    for (k = 0; k < 3000; ++k) {
        double noise;
        state = state * 1664525u + 1013904223u;
        noise = 0.04 * ((double)(state >> 8) / 16777216.0 - 0.5); /* +-0.02 rad/s, beyond sign_deadband */
        fc_controller_step(&c, (fc_real_t)(k % 2 ? 5e-4 : 0.0), (fc_real_t)noise);
        nonzero += c.t2 != 0;
    }
    for (j = 0; j < c.nfc.nfn.rules; ++j)
        changed += c.nfc.nfn.weight[j] != before[j];
    CHECK(nonzero == 0);
    CHECK(changed == 0);
    fc_controller_step(&c, (fc_real_t)0.5, 0);
    CHECK(fabs(c.t2) > 0.05); /* the reference moves: compensation again */
}

/* reference_direction: a shaft moving against the reference gets the reference's direction, one moving with
 * it (or a reference inside the hold band) its own; off, the shaft's sign everywhere (the paper's input) */
static void test_reference_direction(void)
{
    fc_controller_config_t cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    fc_controller_t c;
    int32_t on;
    cfg.neurofuzzy.hold_deadband = (fc_real_t)1e-3;
    for (on = 0; on <= 1; ++on) {
        cfg.neurofuzzy.reference_direction = on;
        CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
        fc_controller_step(&c, (fc_real_t)0.2, (fc_real_t)-0.05); /* moving backwards, asked forwards */
        CHECK_NEAR(c.nfc.trace.x[2], on ? 1.0 : -1.0, 1e-6);
        fc_controller_step(&c, (fc_real_t)-0.2, (fc_real_t)0.05); /* and the other way round */
        CHECK_NEAR(c.nfc.trace.x[2], on ? -1.0 : 1.0, 1e-6);
        fc_controller_step(&c, (fc_real_t)0.2, (fc_real_t)0.05); /* with the reference: its own sign */
        CHECK_NEAR(c.nfc.trace.x[2], 1.0, 1e-6);
        fc_controller_step(&c, (fc_real_t)-0.2, (fc_real_t)-0.3);
        CHECK_NEAR(c.nfc.trace.x[2], -1.0, 1e-6);
        fc_controller_step(&c, (fc_real_t)5e-4, (fc_real_t)-0.05); /* reference held: T2 = 0 either way */
        CHECK(c.t2 == 0);
        fc_controller_step(&c, (fc_real_t)0.2, (fc_real_t)0.001); /* at rest: sgn(e) as before */
        CHECK_NEAR(c.nfc.trace.x[2], 1.0, 1e-6);
    }
}

/* tuned_period: the teaching steps times period / tuned_period, rest_samples times tuned_period / period */
static void test_tuned_period(void)
{
    fc_controller_config_t cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    fc_controller_t c;
    check_steps_scaled(FC_NFC_LAW_HYBRID, 0.05, 0, 0, 3000, 0, 4);
    check_steps_scaled(FC_NFC_LAW_HYBRID, 0.05, 0, 1, 500, 12.0, 0.1);
    check_steps_scaled(FC_NFC_LAW_FEEDBACK_ERROR, -0.05, 0.5, 0, 3000, 0, 10);
    check_steps_scaled(FC_NFC_LAW_SIGN, 0.05, 0, 0, 3000, 0, 2.5);
    cfg.neurofuzzy.rest_samples = 10;
    cfg.neurofuzzy.tuned_period = (fc_real_t)1e-3;
    cfg.period = (fc_real_t)1e-2; /* the paper's 100 Hz: 10 samples tuned at 1 kHz wait 1 */
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rest_samples == 1);
    CHECK_NEAR(c.nfc.rate_scale, 10.0, 1e-6);
    cfg.period = (fc_real_t)5e-4;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rest_samples == 20);
    cfg.period = (fc_real_t)0.1; /* 0.1 sample rounds to 0: a wait configured stays at least one */
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rest_samples == 1);
    cfg.neurofuzzy.rest_samples = 0;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rest_samples == 0);
    cfg.neurofuzzy.rest_samples = 2000000000; /* x 1000 is beyond int32: the wait saturates, it never ends */
    cfg.neurofuzzy.tuned_period = (fc_real_t)1e-3;
    cfg.period = (fc_real_t)1e-6;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rest_samples == INT32_MAX);
    cfg.period = (fc_real_t)1e-2;
    cfg.neurofuzzy.tuned_period = 0; /* per sample as given */
    cfg.neurofuzzy.rest_samples = 7;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rest_samples == 7 && c.nfc.rate_scale == 1);
    /* the recommended controller at its own 1 kHz: exactly the settings it was measured with */
    cfg = fc_controller_recommended_config(1);
    CHECK(cfg.neurofuzzy.tuned_period == cfg.period);
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rate_scale == 1 && c.nfc.rest_samples == cfg.neurofuzzy.rest_samples);
    cfg.period = (fc_real_t)1e-2;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(c.nfc.rest_samples == 1);
    /* validation: finite, >= 0, within 1000 x of the period */
    cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    cfg.neurofuzzy.tuned_period = (fc_real_t)-1e-3;
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_period = (fc_real_t)NAN;
    CHECK_STATUS(status_of(cfg), FC_ERR_NONFINITE);
    cfg.neurofuzzy.tuned_period = (fc_real_t)INFINITY;
    CHECK_STATUS(status_of(cfg), FC_ERR_NONFINITE);
    cfg.neurofuzzy.tuned_period = (fc_real_t)1.001; /* period 1 ms */
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_period = (fc_real_t)0.999e-6;
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_period = (fc_real_t)1e-6 * (fc_real_t)1.001;
    CHECK_STATUS(status_of(cfg), FC_OK);
    cfg.neurofuzzy.tuned_period = (fc_real_t)0.999;
    CHECK_STATUS(status_of(cfg), FC_OK);
}

/* tuned_torque_limit: the torque-valued settings rescaled by pi.output_limit / tuned_torque_limit, stored so */
static void test_tuned_torque_limit(void)
{
    fc_controller_config_t cfg = fc_controller_recommended_config(1), stored;
    fc_controller_t c, again;
    const double s = 8;
    CHECK(cfg.neurofuzzy.tuned_torque_limit == cfg.pi.output_limit);
    cfg.neurofuzzy.nfn.weight[0] = (fc_real_t)0.25;
    cfg.neurofuzzy.gain = (fc_real_t)0.04;
    cfg.neurofuzzy.jacobian_max = (fc_real_t)2;
    cfg.pi.output_limit *= (fc_real_t)s;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    stored = *fc_controller_config(&c);
    CHECK(stored.neurofuzzy.tuned_torque_limit == cfg.pi.output_limit);
    CHECK(stored.neurofuzzy.nfn.weight_limit == cfg.neurofuzzy.nfn.weight_limit * (fc_real_t)s);
    CHECK(stored.neurofuzzy.nfn.weight[0] == (fc_real_t)(0.25 * s) && c.nfc.nfn.weight[0] == (fc_real_t)(0.25 * s));
    CHECK(c.nfc.nfn.cfg.weight_limit == stored.neurofuzzy.nfn.weight_limit);
    CHECK(stored.neurofuzzy.rest_gain == cfg.neurofuzzy.rest_gain * (fc_real_t)s);
    CHECK(stored.neurofuzzy.viscous_limit == cfg.neurofuzzy.viscous_limit * (fc_real_t)s);
    CHECK(stored.neurofuzzy.nni.torque_scale == cfg.neurofuzzy.nni.torque_scale * (fc_real_t)s);
    CHECK(stored.neurofuzzy.commission.excite_dither == cfg.neurofuzzy.commission.excite_dither * (fc_real_t)s);
    CHECK(stored.neurofuzzy.commission.min_torque_std == cfg.neurofuzzy.commission.min_torque_std * (fc_real_t)s);
    CHECK(stored.neurofuzzy.gain == cfg.neurofuzzy.gain / (fc_real_t)s && c.nfc.gain == stored.neurofuzzy.gain);
    CHECK(stored.neurofuzzy.jacobian_max == cfg.neurofuzzy.jacobian_max / (fc_real_t)s);
    CHECK(stored.neurofuzzy.commission.gain_min == cfg.neurofuzzy.commission.gain_min / (fc_real_t)s);
    CHECK(stored.neurofuzzy.commission.gain_max == cfg.neurofuzzy.commission.gain_max / (fc_real_t)s);
    CHECK(c.nfc.comm.cfg.excite_dither == stored.neurofuzzy.commission.excite_dither);
    /* what is stored initialises another controller to the same: it is not rescaled twice */
    CHECK_STATUS(fc_controller_init(&again, &stored), FC_OK);
    CHECK(memcmp(fc_controller_config(&again), &stored, sizeof stored) == 0);
    /* a reset keeps the rescaled settings */
    fc_controller_reset(&c);
    CHECK(c.nfc.nfn.weight[0] == (fc_real_t)(0.25 * s) && c.nfc.gain == stored.neurofuzzy.gain);
    /* off: as given */
    cfg.neurofuzzy.tuned_torque_limit = 0;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(fc_controller_config(&c)->neurofuzzy.nfn.weight_limit == cfg.neurofuzzy.nfn.weight_limit);
    /* validation: finite, >= 0, within 1e6 x of the limit, and nothing rescaled out of its range */
    cfg = fc_controller_recommended_config(1);
    cfg.neurofuzzy.tuned_torque_limit = -1;
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_torque_limit = (fc_real_t)NAN;
    CHECK_STATUS(status_of(cfg), FC_ERR_NONFINITE);
    cfg.neurofuzzy.tuned_torque_limit = (fc_real_t)INFINITY;
    CHECK_STATUS(status_of(cfg), FC_ERR_NONFINITE);
    cfg.neurofuzzy.tuned_torque_limit = cfg.pi.output_limit * (fc_real_t)1.01e6;
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_torque_limit = cfg.pi.output_limit / (fc_real_t)1.01e6;
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_torque_limit = cfg.pi.output_limit / (fc_real_t)0.99e6;
    CHECK_STATUS(status_of(cfg), FC_OK);
    cfg.neurofuzzy.tuned_torque_limit = cfg.pi.output_limit * (fc_real_t)5.5;                 /* s < 1 */
    cfg.neurofuzzy.nfn.weight_limit = (fc_real_t)(sizeof(fc_real_t) == 4 ? 1e-45 : 4.9e-324); /* x s is 0 */
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_torque_limit = cfg.pi.output_limit / (fc_real_t)0.99e6;
    cfg.neurofuzzy.nfn.weight_limit = (fc_real_t)(sizeof(fc_real_t) == 4 ? 1e38 : 1e305); /* finite; x 1e6 not */
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    {
        const char *field = 0;
        CHECK_STATUS(fc_controller_validate(&cfg, &field), FC_ERR_LIMIT);
#ifndef FC_NO_FIELD_TEXT
        CHECK(field && strcmp(field, "neurofuzzy.tuned_torque_limit") == 0);
#endif
    }
}

/* tuned_latency: a loop that answers later than the pace was chosen for is paced as if tuned at
 * tuned_period x latency / tuned_latency; the pace travels with the parameters; reset and recommission undo it */
static void test_tuned_latency(void)
{
    static fc_controller_t c;
    fc_controller_config_t cfg = fc_controller_recommended_config(1);
    fc_nfc_params_t p;
    fc_params_fault_t f;
    cfg.period = (fc_real_t)0.01; /* the paper's 100 Hz: x10 per sample, a rest wait of 1 sample (10 ms) */
    CHECK(cfg.neurofuzzy.tuned_latency == (fc_real_t)0.01 && cfg.neurofuzzy.rest_samples == 10);
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK_NEAR(c.nfc.rate_scale, 10.0, 1e-5);
    CHECK(c.nfc.rest_samples == 1 && c.nfc.latency == 0);
    CHECK_STATUS(fc_controller_get_params(&c, &p), FC_OK);
    CHECK(p.latency == 0);
    /* a response 30 ms late (two periods of delay): as if tuned at 3 ms */
    p.latency = (fc_real_t)0.03;
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    CHECK_NEAR(c.nfc.rate_scale, 10.0 / 3.0, 1e-5);
    CHECK(c.nfc.rest_samples == 3);
    CHECK_STATUS(fc_controller_get_params(&c, &p), FC_OK);
    CHECK_NEAR(p.latency, 0.03, 1e-7);
    /* within tuned_latency: the pace of tuned_period alone */
    p.latency = (fc_real_t)0.008;
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    CHECK_NEAR(c.nfc.rate_scale, 10.0, 1e-5);
    CHECK(c.nfc.rest_samples == 1 && c.nfc.latency == p.latency);
    /* reset and recommission undo it */
    p.latency = (fc_real_t)0.05;
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    CHECK_NEAR(c.nfc.rate_scale, 2.0, 1e-5);
    CHECK(c.nfc.rest_samples == 5);
    CHECK_STATUS(fc_controller_recommission(&c), FC_OK);
    CHECK_NEAR(c.nfc.rate_scale, 10.0, 1e-5);
    CHECK(c.nfc.rest_samples == 1 && c.nfc.latency == 0);
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    fc_controller_reset(&c);
    CHECK_NEAR(c.nfc.rate_scale, 10.0, 1e-5);
    CHECK(c.nfc.rest_samples == 1 && c.nfc.latency == 0);
    /* off: the latency is kept (and saved) but paces nothing */
    cfg.neurofuzzy.tuned_latency = 0;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    CHECK_NEAR(c.nfc.rate_scale, 10.0, 1e-5);
    CHECK(c.nfc.rest_samples == 1 && c.nfc.latency == p.latency);
    /* the recommended controller at its own 1 kHz on a loop within 10 ms: exactly as measured */
    cfg = fc_controller_recommended_config(1);
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&c, &p), FC_OK);
    p.latency = (fc_real_t)0.006;
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_OK);
    CHECK(c.nfc.rate_scale == 1 && c.nfc.rest_samples == cfg.neurofuzzy.rest_samples);
    /* a parameter set's latency: finite, >= 0, refused by name */
    p.latency = (fc_real_t)-1e-3;
    CHECK_STATUS(fc_controller_check_params(&c, &p, &f), FC_ERR_PARAMS);
    CHECK(f.kind == FC_PARAMS_RANGE && f.field && strcmp(f.field, "commissioning.latency") == 0);
    p.latency = (fc_real_t)NAN;
    CHECK_STATUS(fc_controller_set_params(&c, &p), FC_ERR_PARAMS);
    CHECK(c.nfc.rate_scale == 1); /* a refused set changes nothing */
    /* validation: finite, >= 0, 0 or >= period / 1000 */
    cfg = nf_config(FC_NFC_LAW_HYBRID, 0.05);
    cfg.neurofuzzy.tuned_latency = (fc_real_t)-1e-3;
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    cfg.neurofuzzy.tuned_latency = (fc_real_t)NAN;
    CHECK_STATUS(status_of(cfg), FC_ERR_NONFINITE);
    cfg.neurofuzzy.tuned_latency = (fc_real_t)INFINITY;
    CHECK_STATUS(status_of(cfg), FC_ERR_NONFINITE);
    cfg.neurofuzzy.tuned_latency = (fc_real_t)0.999e-6; /* period 1 ms */
    CHECK_STATUS(status_of(cfg), FC_ERR_LIMIT);
    {
        const char *field = 0;
        CHECK_STATUS(fc_controller_validate(&cfg, &field), FC_ERR_LIMIT);
#ifndef FC_NO_FIELD_TEXT
        CHECK(field && strcmp(field, "neurofuzzy.tuned_latency") == 0);
#endif
    }
    cfg.neurofuzzy.tuned_latency = (fc_real_t)1.001e-6;
    CHECK_STATUS(status_of(cfg), FC_OK);
    cfg.neurofuzzy.tuned_latency = (fc_real_t)1e6;
    CHECK_STATUS(status_of(cfg), FC_OK);
}

int main(void)
{
    test_validation();
    test_weight_steps();
    test_gain_reset_and_restart();
    test_direction_input();
    test_no_learning_after_saturation();
    test_viscous_feedforward();
    test_hold_at_rest();
    test_reference_direction();
    test_tuned_period();
    test_tuned_torque_limit();
    test_tuned_latency();
    printf("variant: %s\n", VARIANT);
    return check_summary("test_learning (" VARIANT ")");
}
