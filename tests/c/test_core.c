/*
 * Tests of the fricomp C core, compiled against the real sources (no copies):
 * configuration validation, stiction, saturation, the encoder, the noise
 * generator, the PI discretisation and anti-windup, and the controller's
 * non-finite guarantees. Self-contained: a few assert macros, no framework.
 *
 * Built three times by tests/c/Makefile: double, float (-DFC_USE_FLOAT), and
 * double under AddressSanitizer + UndefinedBehaviorSanitizer.
 *
 * Tolerances: TOL_EXACT is for quantities computed by a handful of flops
 * (PI outputs, integrals): 1e-12 in double, 1e-5 in float (a few float ulps of
 * values around 1-10). TOL_INT is for "is an integer multiple of" checks after
 * a division by the resolution: 1e-9 in double, 1e-3 in float. TOL_SETTLE is for
 * a state after 10^4 RK4 sub-steps (rounding accumulates): 1e-9 in double, 1e-4
 * in float (measured 1.8e-5 for the settled velocity 2.13 rad/s).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fricomp.h"
#include "check.h"

#ifdef FC_USE_FLOAT
#define TOL_EXACT 1e-5
#define TOL_INT 1e-3
#define TOL_SETTLE 1e-4
#define VARIANT "float"
#else
#define TOL_EXACT 1e-12
#define TOL_INT 1e-9
#define TOL_SETTLE 1e-9
#define VARIANT "double"
#endif

static const fc_real_t TS = (fc_real_t)0.001; /* the project's control period [s] */

/* ---------- configuration helpers ---------- */

static fc_friction_config_t stribeck(double fc, double fs)
{
    fc_friction_config_t f = fc_friction_default_config();
    f.model = FC_FRICTION_STRIBECK;
    f.positive.coulomb = (fc_real_t)fc;
    f.positive.breakaway = (fc_real_t)fs;
    f.positive.stribeck_velocity = (fc_real_t)0.05;
    f.negative = f.positive;
    return f;
}

static fc_status_t plant_status(fc_plant_config_t cfg)
{
    fc_plant_t p;
    return fc_plant_init(&p, &cfg);
}

static fc_status_t friction_status(fc_friction_config_t f)
{
    return fc_friction_validate(&f, NULL);
}

static fc_status_t sensor_status(fc_sensor_config_t cfg)
{
    fc_sensor_t s;
    return fc_sensor_init(&s, &cfg, 0);
}

static fc_status_t pi_status(fc_pi_config_t cfg)
{
    fc_pi_t pi;
    return fc_pi_init(&pi, &cfg);
}

static fc_status_t nni_status(fc_nni_config_t cfg)
{
    fc_nni_t n;
    return fc_nni_init(&n, &cfg);
}

static fc_status_t nfn_status(fc_nfn_config_t cfg)
{
    fc_nfn_t n;
    return fc_nfn_init(&n, &cfg);
}

static fc_status_t controller_status(fc_controller_config_t cfg)
{
    fc_controller_t c;
    return fc_controller_init(&c, &cfg);
}

/* ---------- validation ---------- */

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_plant_validation(void)
{
    fc_plant_config_t ok = fc_plant_default_config(), c;
    fc_plant_t p;
    CHECK_STATUS(plant_status(ok), FC_OK);
    CHECK_STATUS(fc_plant_init(NULL, &ok), FC_ERR_NULL);
    CHECK_STATUS(fc_plant_init(&p, NULL), FC_ERR_NULL);

    c = ok; c.inertia = 0; CHECK_STATUS(plant_status(c), FC_ERR_INERTIA);
    c = ok; c.inertia = -1; CHECK_STATUS(plant_status(c), FC_ERR_INERTIA);
    c = ok; c.damping = (fc_real_t)-1e-9; CHECK_STATUS(plant_status(c), FC_ERR_DAMPING);
    c = ok; c.damping = 0; CHECK_STATUS(plant_status(c), FC_OK); /* B = 0 is allowed */
    c = ok; c.substeps = 0; CHECK_STATUS(plant_status(c), FC_ERR_SUBSTEPS);
    c = ok; c.substeps = -3; CHECK_STATUS(plant_status(c), FC_ERR_SUBSTEPS);
    c = ok; c.substeps = FC_MAX_SUBSTEPS + 1; CHECK_STATUS(plant_status(c), FC_ERR_SUBSTEPS);
    c = ok; c.substeps = FC_MAX_SUBSTEPS; CHECK_STATUS(plant_status(c), FC_OK);
    c = ok; c.substeps = 1; CHECK_STATUS(plant_status(c), FC_OK);
    c = ok; c.torque_limit = 0; CHECK_STATUS(plant_status(c), FC_ERR_LIMIT);
    c = ok; c.torque_limit = -1; CHECK_STATUS(plant_status(c), FC_ERR_LIMIT);
    c = ok; c.torque_limit = INFINITY; CHECK_STATUS(plant_status(c), FC_OK); /* documented "none" */
    c = ok; c.torque_limit = -INFINITY; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.torque_limit = NAN; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.inertia = NAN; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.inertia = INFINITY; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.damping = NAN; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.damping = INFINITY; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.initial_velocity = NAN; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.initial_velocity = -INFINITY; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    /* the plant forwards the friction validator's status */
    c = ok; c.friction.model = (fc_friction_model_t)99; CHECK_STATUS(plant_status(c), FC_ERR_FRICTION_MODEL);
    c = ok; c.friction = stribeck(0.5, 0.3); CHECK_STATUS(plant_status(c), FC_ERR_FRICTION_PARAM);
}
/* clang-format on */

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_friction_validation(void)
{
    fc_friction_config_t ok = stribeck(0.3, 0.5), f;
    int i;
    CHECK_STATUS(friction_status(ok), FC_OK);
    CHECK_STATUS(fc_friction_validate(NULL, NULL), FC_ERR_NULL);
    f = fc_friction_default_config(); CHECK_STATUS(friction_status(f), FC_OK);
    f = ok; f.model = (fc_friction_model_t)8; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_MODEL);
    f = ok; f.model = (fc_friction_model_t)-1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_MODEL);

    /* Stribeck: F_s >= F_c, w_s > 0, delta > 0, F_c >= 0, F_v >= 0, all finite */
    f = stribeck(0.5, 0.3); CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = stribeck(0.3, 0.3); CHECK_STATUS(friction_status(f), FC_OK); /* F_s = F_c allowed */
    f = ok; f.positive.coulomb = -(fc_real_t)0.1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.positive.viscous = -(fc_real_t)0.1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.positive.stribeck_velocity = 0; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.positive.stribeck_exponent = 0; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.positive.coulomb = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    f = ok; f.positive.breakaway = INFINITY; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    f = ok; f.positive.stribeck_velocity = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    f = ok; f.positive.stribeck_exponent = INFINITY; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    f = ok; f.positive.viscous = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);

    /* Coulomb needs no Stribeck parameters */
    f = fc_friction_default_config(); f.model = FC_FRICTION_COULOMB; f.positive.coulomb = (fc_real_t)0.3;
    f.positive.stribeck_velocity = 0; CHECK_STATUS(friction_status(f), FC_OK);
    f.positive.coulomb = -1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);

    /* Asymmetric: the negative side is checked too */
    f = ok; f.model = FC_FRICTION_ASYMMETRIC; CHECK_STATUS(friction_status(f), FC_OK);
    f.negative.breakaway = (fc_real_t)0.1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f.negative.breakaway = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);

    /* LuGre: F_c > 0, sigma0 > 0, sigma1 >= 0 */
    f = ok; f.model = FC_FRICTION_LUGRE; CHECK_STATUS(friction_status(f), FC_OK);
    f.positive.coulomb = 0; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.model = FC_FRICTION_LUGRE; f.stiffness = 0; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.model = FC_FRICTION_LUGRE; f.damping = -1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.model = FC_FRICTION_LUGRE; f.stiffness = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    f = ok; f.model = FC_FRICTION_LUGRE; f.damping = INFINITY; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    f = ok; f.model = FC_FRICTION_LUGRE; f.positive.breakaway = (fc_real_t)0.1;
    CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);

    /* Dahl: F_c > 0, sigma0 > 0, alpha >= 1 */
    f = ok; f.model = FC_FRICTION_DAHL; CHECK_STATUS(friction_status(f), FC_OK);
    f.dahl_exponent = (fc_real_t)0.5; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f.dahl_exponent = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    f = ok; f.model = FC_FRICTION_DAHL; f.stiffness = -1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f = ok; f.model = FC_FRICTION_DAHL; f.positive.coulomb = 0; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);

    /* tanh: epsilon > 0 */
    f = ok; f.model = FC_FRICTION_TANH; CHECK_STATUS(friction_status(f), FC_OK);
    f.tanh_velocity = 0; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
    f.tanh_velocity = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);

    /* table: 2..FC_TABLE_MAX points, v[0] = 0, strictly increasing, torques >= 0, finite */
    {
        fc_friction_config_t t = fc_friction_default_config();
        t.model = FC_FRICTION_TABLE;
        t.table_size = 3;
        t.table_velocity[0] = 0; t.table_velocity[1] = (fc_real_t)0.1; t.table_velocity[2] = 1;
        t.table_torque[0] = (fc_real_t)0.5; t.table_torque[1] = (fc_real_t)0.3; t.table_torque[2] = (fc_real_t)0.3;
        CHECK_STATUS(friction_status(t), FC_OK);
        f = t; f.table_size = 1; CHECK_STATUS(friction_status(f), FC_ERR_TABLE);
        f = t; f.table_size = 0; CHECK_STATUS(friction_status(f), FC_ERR_TABLE);
        f = t; f.table_size = FC_TABLE_MAX + 1; CHECK_STATUS(friction_status(f), FC_ERR_TABLE);
        f = t; f.table_size = FC_TABLE_MAX; /* default velocities 0,1,2,... are increasing */
        for (i = 3; i < FC_TABLE_MAX; ++i) { f.table_velocity[i] = (fc_real_t)i; f.table_torque[i] = (fc_real_t)0.3; }
        CHECK_STATUS(friction_status(f), FC_OK);
        f = t; f.table_velocity[0] = (fc_real_t)0.01; CHECK_STATUS(friction_status(f), FC_ERR_TABLE);
        f = t; f.table_velocity[2] = (fc_real_t)0.1; CHECK_STATUS(friction_status(f), FC_ERR_TABLE);   /* equal */
        f = t; f.table_velocity[2] = (fc_real_t)0.05; CHECK_STATUS(friction_status(f), FC_ERR_TABLE);  /* decreasing */
        f = t; f.table_torque[1] = -(fc_real_t)0.1; CHECK_STATUS(friction_status(f), FC_ERR_TABLE);
        f = t; f.table_torque[2] = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
        f = t; f.table_velocity[1] = INFINITY; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
        f = t; f.positive.viscous = -1; CHECK_STATUS(friction_status(f), FC_ERR_FRICTION_PARAM);
        f = t; f.positive.viscous = NAN; CHECK_STATUS(friction_status(f), FC_ERR_NONFINITE);
    }
}
/* clang-format on */

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_sensor_validation(void)
{
    fc_sensor_config_t ok = fc_sensor_default_config(), c;
    fc_sensor_t s;
    ok.kind = FC_SENSOR_ENCODER;
    CHECK_STATUS(sensor_status(ok), FC_OK);
    CHECK_STATUS(fc_sensor_init(NULL, &ok, 0), FC_ERR_NULL);
    CHECK_STATUS(fc_sensor_init(&s, NULL, 0), FC_ERR_NULL);
    c = ok; c.counts_per_rev = 0; CHECK_STATUS(sensor_status(c), FC_ERR_SENSOR);
    c = ok; c.counts_per_rev = (fc_real_t)0.5; CHECK_STATUS(sensor_status(c), FC_ERR_SENSOR);
    c = ok; c.counts_per_rev = -4096; CHECK_STATUS(sensor_status(c), FC_ERR_SENSOR);
    c = ok; c.counts_per_rev = NAN; CHECK_STATUS(sensor_status(c), FC_ERR_NONFINITE);
    c = ok; c.counts_per_rev = INFINITY; CHECK_STATUS(sensor_status(c), FC_ERR_NONFINITE);
    c = ok; c.noise_std = -(fc_real_t)0.01; CHECK_STATUS(sensor_status(c), FC_ERR_SENSOR);
    c = ok; c.noise_std = NAN; CHECK_STATUS(sensor_status(c), FC_ERR_NONFINITE);
    c = ok; c.kind = (fc_sensor_kind_t)2; CHECK_STATUS(sensor_status(c), FC_ERR_SENSOR);
    /* the encoder's upper bound: 2^32 counts/rev, beyond which counts overflow int64 */
    c = ok; c.counts_per_rev = (fc_real_t)FC_MAX_COUNTS_PER_REV; CHECK_STATUS(sensor_status(c), FC_OK);
    c = ok; c.counts_per_rev = (fc_real_t)FC_MAX_COUNTS_PER_REV * 2; CHECK_STATUS(sensor_status(c), FC_ERR_SENSOR);
    c = ok; c.counts_per_rev = (fc_real_t)1e30; CHECK_STATUS(sensor_status(c), FC_ERR_SENSOR);
    {   /* a position far beyond the counter's range saturates (no undefined conversion, UBSan checks) */
        fc_sensor_t enc;
        c = ok; c.counts_per_rev = (fc_real_t)FC_MAX_COUNTS_PER_REV;
        CHECK_STATUS(fc_sensor_init(&enc, &c, (fc_real_t)1e30), FC_OK);
        CHECK(fc_is_finite(fc_sensor_measure(&enc, (fc_real_t)-1e30, 0, (fc_real_t)1e-3)));
        CHECK(fc_is_finite(fc_sensor_measure(&enc, NAN, 0, (fc_real_t)1e-3)));
    }
}
/* clang-format on */

/* ---------- actuator: validation, delay, lag, divergence, stiffness ---------- */

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_actuator_validation(void)
{
    fc_plant_config_t ok = fc_plant_default_config(), c;
    c = ok; c.torque_lag = (fc_real_t)-1e-6; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.torque_lag = NAN; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.torque_lag = INFINITY; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.torque_lag = (fc_real_t)1e-9; CHECK_STATUS(plant_status(c), FC_OK);
    c = ok; c.delay = -1; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.delay = FC_MAX_DELAY + 1; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.delay = FC_MAX_DELAY; CHECK_STATUS(plant_status(c), FC_OK);
    c = ok; c.armature.mode = (fc_armature_mode_t)3; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.armature.mode = FC_ARMATURE_CURRENT_PI; CHECK_STATUS(plant_status(c), FC_OK);
    c.torque_lag = (fc_real_t)1e-3; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR); /* lag or circuit */
    c = ok; c.armature.mode = FC_ARMATURE_VOLTAGE; CHECK_STATUS(plant_status(c), FC_OK);
    c.armature.inductance = 0; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.armature.mode = FC_ARMATURE_VOLTAGE; c.armature.torque_constant = 0;
    CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.armature.mode = FC_ARMATURE_VOLTAGE; c.armature.resistance = -1; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.armature.mode = FC_ARMATURE_VOLTAGE; c.armature.emf_constant = -1; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.armature.mode = FC_ARMATURE_CURRENT_PI; c.armature.current_kp = -1; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c = ok; c.armature.mode = FC_ARMATURE_CURRENT_PI; c.armature.current_ki = NAN; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    c = ok; c.armature.mode = FC_ARMATURE_CURRENT_PI; c.armature.voltage_limit = INFINITY; CHECK_STATUS(plant_status(c), FC_OK);
    c.armature.voltage_limit = 0; CHECK_STATUS(plant_status(c), FC_ERR_ACTUATOR);
    c.armature.voltage_limit = -INFINITY; CHECK_STATUS(plant_status(c), FC_ERR_NONFINITE);
    /* an armature switched off is not checked: its fields only matter when it is on */
    c = ok; c.armature.inductance = -1; CHECK_STATUS(plant_status(c), FC_OK);
}
/* clang-format on */

static void test_delay(void)
{
    fc_plant_config_t cfg = fc_plant_default_config();
    fc_plant_t a, b;
    const fc_real_t dt = (fc_real_t)1e-3;
    int k, n = 3, same = 1;
    fc_real_t wa[200];
    cfg.friction = stribeck(0.3, 0.5);
    CHECK_STATUS(fc_plant_init(&a, &cfg), FC_OK);
    cfg.delay = n;
    CHECK_STATUS(fc_plant_init(&b, &cfg), FC_OK);
    for (k = 0; k < 200; ++k) {
        fc_real_t t = (fc_real_t)(0.9 * sin(0.05 * k));
        wa[k] = a.velocity;
        fc_plant_step(&a, t, 0, dt);
        if (k >= n && b.velocity != wa[k - n])
            same = 0;
        if (k < n && (b.velocity != 0 || fc_plant_step(&b, t, 0, dt) != 0))
            same = 0;
        else if (k >= n)
            fc_plant_step(&b, t, 0, dt);
    }
    CHECK(same); /* the delayed plant is the same plant n samples later, bit for bit */
    fc_plant_reset(&b);
    CHECK(b.delay_line[0] == 0 && b.delay_head == 0);
}

static void test_torque_lag(void)
{
    fc_plant_config_t cfg = fc_plant_default_config();
    fc_plant_t p;
    const fc_real_t dt = (fc_real_t)1e-3, tau = (fc_real_t)3.3e-3, T = 1;
    double J = cfg.inertia, B = cfg.damping, t = 0.05, winf, c, a, w;
    int k;
    /* frictionless: w(t) = T/B + A e^{-Bt/J} + C e^{-t/tau}, C = -T/(B - J/tau), A = -T/B - C */
    cfg.torque_lag = tau;
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    for (k = 0; k < 50; ++k)
        fc_plant_step(&p, T, 0, dt);
    winf = T / B;
    c = -T / (B - J / tau);
    a = -winf - c;
    w = winf + a * exp(-B * t / J) + c * exp(-t / tau);
    CHECK_NEAR(p.velocity, w, TOL_EXACT * 10);
    CHECK_NEAR(p.shaft_torque, T * (1 - exp(-t / tau)), TOL_EXACT * 10);
    /* with stiction: T(t) = 1 - e^{-t/tau} reaches F_s = 0.5 at tau ln 2 = 2.29 ms, inside period 3 */
    cfg.friction = stribeck(0.3, 0.5);
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    fc_plant_step(&p, T, 0, dt);
    fc_plant_step(&p, T, 0, dt);
    CHECK(p.stuck && p.velocity == 0 && p.shaft_torque < (fc_real_t)0.5);
    CHECK_NEAR(p.friction_torque, p.shaft_torque, TOL_EXACT); /* static friction balances the shaft torque */
    fc_plant_step(&p, T, 0, dt);
    CHECK(!p.stuck && p.velocity > 0);
    /* and it has moved only for the ~0.71 ms after the breakaway: w < (T(3ms) - F_c) 0.71 ms / J */
    CHECK(p.velocity < (fc_real_t)((1 - exp(-3.0e-3 / 3.3e-3) - 0.3) * 0.75e-3 / J));
}

static void test_divergence(void)
{
    fc_plant_config_t cfg = fc_plant_default_config();
    fc_plant_t p;
    fc_sim_config_t sc = fc_sim_default_config();
    fc_sim_t sim;
    fc_real_t torque[50], w[50];
    fc_sim_outputs_t out;
    int k, finite = 1;
    /* no torque limit, no damping: 1e30 N·m takes w beyond FC_MAX_SPEED in one period */
    cfg.torque_limit = INFINITY;
    cfg.damping = 0;
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    fc_plant_step(&p, 1, 0, (fc_real_t)1e-3);
    CHECK(p.faults == 0);
    fc_plant_step(&p, (fc_real_t)1e30, 0, (fc_real_t)1e-3);
    CHECK(p.faults == FC_PLANT_FAULT_RUNAWAY && p.fault_signal == FC_PLANT_SIGNAL_VELOCITY);
    CHECK(fc_is_finite(p.velocity) && p.velocity < 1); /* held at its last finite state */
    fc_plant_step(&p, 1, 0, (fc_real_t)1e-3);
    CHECK(p.faults == FC_PLANT_FAULT_RUNAWAY && p.velocity < 1); /* sticky, plant frozen */
    fc_plant_reset(&p);
    CHECK(p.faults == 0 && p.fault_signal == FC_PLANT_SIGNAL_NONE);
    /* a non-finite state: T - T_d overflows */
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
#ifdef FC_USE_FLOAT
    fc_plant_step(&p, (fc_real_t)-3e38, (fc_real_t)3e38, (fc_real_t)1e-3);
#else
    fc_plant_step(&p, -1.7e308, 1.7e308, 1e-3);
#endif
    CHECK(p.faults & FC_PLANT_FAULT_NONFINITE);
    CHECK(p.velocity == 0);
    /* the closed-loop simulation reports the sample */
    sc.plant.torque_limit = INFINITY;
    sc.plant.damping = 0;
    sc.controller.pi.output_limit = INFINITY;
    CHECK_STATUS(fc_sim_init(&sim, &sc), FC_OK);
    for (k = 0; k < 50; ++k)
        torque[k] = k == 20 ? (fc_real_t)1e30 : 1;
    out = (fc_sim_outputs_t){0};
    out.velocity = w;
    CHECK_STATUS(fc_sim_open_loop(&sim, 50, torque, NULL, &out), FC_OK);
    CHECK(sim.fault_sample == 20 && sim.plant.faults == FC_PLANT_FAULT_RUNAWAY);
    for (k = 0; k < 50; ++k)
        finite = finite && fc_is_finite(w[k]);
    CHECK(finite && w[49] == w[21]);
    fc_sim_restart(&sim);
    CHECK(sim.fault_sample == -1 && sim.plant.faults == 0);
}

static void test_stiffness(void)
{
    fc_plant_config_t cfg = fc_plant_default_config();
    fc_plant_t p;
    fc_sim_config_t sc = fc_sim_default_config();
    fc_sim_t sim;
    int k;
    cfg.friction = fc_friction_default_config();
    cfg.friction.model = FC_FRICTION_LUGRE;
    cfg.friction.positive.coulomb = (fc_real_t)0.3;
    cfg.friction.positive.breakaway = (fc_real_t)0.5;
    /* paper-like bristles: integrable with the configured 10 sub-steps */
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    CHECK_STATUS(fc_plant_check_period(&p, (fc_real_t)1e-3), FC_OK);
    CHECK_STATUS(fc_plant_check_period(&p, 0), FC_ERR_PERIOD);
    CHECK_STATUS(fc_plant_check_period(&p, NAN), FC_ERR_PERIOD);
    /* sigma0 = 1e5: sliding at ~1.8 rad/s the bristles relax at sigma0 |w| / F_c = 6e5 /s,
     * which needs ~600 sub-steps per ms, taken automatically (10 would diverge) */
    cfg.friction.stiffness = (fc_real_t)1e5;
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    CHECK_STATUS(fc_plant_check_period(&p, (fc_real_t)1e-3), FC_OK);
    for (k = 0; k < 300; ++k)
        fc_plant_step(&p, (fc_real_t)(k < 150 ? 0.4 : 2.0), 0, (fc_real_t)1e-3);
    CHECK(p.faults == 0 && fc_is_finite(p.velocity));
    /* steady state (2 - F_c)/B, reached after 150 ms >> J/B = 15 ms */
    CHECK_NEAR(p.velocity, (2 - 0.3) / cfg.damping, 1e-3);
    /* sigma0 = 1e14: beyond FC_MAX_SUBSTEPS at 1 kHz, refused */
    cfg.friction.stiffness = (fc_real_t)1e14;
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    CHECK_STATUS(fc_plant_check_period(&p, (fc_real_t)1e-3), FC_ERR_STIFF);
    sc.plant = cfg;
    CHECK_STATUS(fc_sim_init(&sim, &sc), FC_ERR_STIFF);
    CHECK(strcmp(fc_status_name(FC_ERR_STIFF), "FC_ERR_STIFF") == 0);
    CHECK(strcmp(fc_status_name(FC_ERR_ACTUATOR), "FC_ERR_ACTUATOR") == 0);
}

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_pi_validation(void)
{
    fc_pi_config_t ok = fc_pi_default_config(), c;
    fc_pi_t pi;
    CHECK_STATUS(pi_status(ok), FC_OK);
    CHECK_STATUS(fc_pi_init(NULL, &ok), FC_ERR_NULL);
    CHECK_STATUS(fc_pi_init(&pi, NULL), FC_ERR_NULL);
    c = ok; c.kp = -1; CHECK_STATUS(pi_status(c), FC_ERR_GAIN);
    c = ok; c.ki = -(fc_real_t)0.5; CHECK_STATUS(pi_status(c), FC_ERR_GAIN);
    c = ok; c.kp = 0; c.ki = 0; CHECK_STATUS(pi_status(c), FC_OK);
    c = ok; c.kp = NAN; CHECK_STATUS(pi_status(c), FC_ERR_NONFINITE);
    c = ok; c.ki = INFINITY; CHECK_STATUS(pi_status(c), FC_ERR_NONFINITE);
    c = ok; c.output_limit = 0; CHECK_STATUS(pi_status(c), FC_ERR_LIMIT);
    c = ok; c.output_limit = -1; CHECK_STATUS(pi_status(c), FC_ERR_LIMIT);
    c = ok; c.output_limit = NAN; CHECK_STATUS(pi_status(c), FC_ERR_NONFINITE);
    c = ok; c.output_limit = -INFINITY; CHECK_STATUS(pi_status(c), FC_ERR_NONFINITE);
    c = ok; c.output_limit = INFINITY; CHECK_STATUS(pi_status(c), FC_OK);
}
/* clang-format on */

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_controller_validation(void)
{
    fc_controller_config_t ok = fc_controller_default_config(), c;
    CHECK_STATUS(controller_status(ok), FC_OK);
    CHECK_STATUS(fc_controller_init(NULL, &ok), FC_ERR_NULL);
    c = ok; c.period = 0; CHECK_STATUS(controller_status(c), FC_ERR_PERIOD);
    c = ok; c.period = -(fc_real_t)0.001; CHECK_STATUS(controller_status(c), FC_ERR_PERIOD);
    c = ok; c.period = NAN; CHECK_STATUS(controller_status(c), FC_ERR_NONFINITE);
    c = ok; c.period = INFINITY; CHECK_STATUS(controller_status(c), FC_ERR_NONFINITE);
    c = ok; c.kind = (fc_controller_kind_t)99; CHECK_STATUS(controller_status(c), FC_ERR_CONTROLLER);
    c = ok; c.dither = -1; CHECK_STATUS(controller_status(c), FC_ERR_LIMIT);
    c = ok; c.dither = NAN; CHECK_STATUS(controller_status(c), FC_ERR_NONFINITE);
    c = ok; c.pi.kp = -4; CHECK_STATUS(controller_status(c), FC_ERR_GAIN);
    c = ok; c.pi.output_limit = 0; CHECK_STATUS(controller_status(c), FC_ERR_LIMIT);
    /* the network settings are checked only for the neuro-fuzzy kind */
    c = ok; c.neurofuzzy.nni.hidden = 0; CHECK_STATUS(controller_status(c), FC_OK);
    c.kind = FC_CONTROLLER_NEUROFUZZY; CHECK_STATUS(controller_status(c), FC_ERR_SIZE);
    c = ok; c.kind = FC_CONTROLLER_NEUROFUZZY; CHECK_STATUS(controller_status(c), FC_OK);
    c.neurofuzzy.nfn.rate_width = -1; CHECK_STATUS(controller_status(c), FC_ERR_RATE);
    c = ok; c.kind = FC_CONTROLLER_NEUROFUZZY; c.neurofuzzy.sign_deadband = -1;
    CHECK_STATUS(controller_status(c), FC_ERR_LIMIT);
    c = ok; c.kind = FC_CONTROLLER_NEUROFUZZY; c.neurofuzzy.jacobian_min = 1; c.neurofuzzy.jacobian_max = 0;
    CHECK_STATUS(controller_status(c), FC_ERR_LIMIT);
    c = ok; c.kind = FC_CONTROLLER_NEUROFUZZY; c.neurofuzzy.jacobian_max = NAN;
    CHECK_STATUS(controller_status(c), FC_ERR_NONFINITE);
}
/* clang-format on */

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_nni_validation(void)
{
    fc_nni_config_t ok = fc_nni_default_config(), c;
    CHECK_STATUS(nni_status(ok), FC_OK);
    CHECK_STATUS(fc_nni_init(NULL, &ok), FC_ERR_NULL);
    c = ok; c.hidden = 0; CHECK_STATUS(nni_status(c), FC_ERR_SIZE);
    c = ok; c.hidden = -1; CHECK_STATUS(nni_status(c), FC_ERR_SIZE);
    c = ok; c.hidden = FC_NNI_MAX_HIDDEN + 1; CHECK_STATUS(nni_status(c), FC_ERR_SIZE);
    c = ok; c.hidden = FC_NNI_MAX_HIDDEN; CHECK_STATUS(nni_status(c), FC_OK);
    c = ok; c.rate = -(fc_real_t)0.001; CHECK_STATUS(nni_status(c), FC_ERR_RATE);
    c = ok; c.rate = 0; CHECK_STATUS(nni_status(c), FC_OK);
    c = ok; c.rate = NAN; CHECK_STATUS(nni_status(c), FC_ERR_NONFINITE);
    c = ok; c.torque_scale = 0; CHECK_STATUS(nni_status(c), FC_ERR_LIMIT);
    c = ok; c.velocity_scale = -1; CHECK_STATUS(nni_status(c), FC_ERR_LIMIT);
    c = ok; c.velocity_scale = INFINITY; CHECK_STATUS(nni_status(c), FC_ERR_NONFINITE);
    c = ok; c.init_range = -(fc_real_t)0.1; CHECK_STATUS(nni_status(c), FC_ERR_LIMIT);
    c = ok; c.init_range = NAN; CHECK_STATUS(nni_status(c), FC_ERR_NONFINITE);
}
/* clang-format on */

/* one invalid value per line reads as a table */
/* clang-format off */
static void test_nfn_validation(void)
{
    fc_nfn_config_t ok = fc_nfn_default_config(3, 3, 2), c;
    CHECK_STATUS(nfn_status(ok), FC_OK);
    CHECK_STATUS(fc_nfn_init(NULL, &ok), FC_ERR_NULL);
    c = ok; c.terms[0] = 0; CHECK_STATUS(nfn_status(c), FC_ERR_SIZE);
    c = ok; c.terms[2] = FC_NFN_MAX_TERMS + 1; CHECK_STATUS(nfn_status(c), FC_ERR_SIZE);
    c = ok; c.terms[1] = -2; CHECK_STATUS(nfn_status(c), FC_ERR_SIZE);
    c = fc_nfn_default_config(FC_NFN_MAX_TERMS, FC_NFN_MAX_TERMS, FC_NFN_MAX_TERMS);
    CHECK_STATUS(nfn_status(c), FC_OK);
    c = fc_nfn_default_config(1, 1, 1); CHECK_STATUS(nfn_status(c), FC_OK);
    c = ok; c.rate_weight = -(fc_real_t)0.01; CHECK_STATUS(nfn_status(c), FC_ERR_RATE);
    c = ok; c.rate_centre = -(fc_real_t)0.01; CHECK_STATUS(nfn_status(c), FC_ERR_RATE);
    c = ok; c.rate_width = -(fc_real_t)0.01; CHECK_STATUS(nfn_status(c), FC_ERR_RATE);
    c = ok; c.rate_weight = NAN; CHECK_STATUS(nfn_status(c), FC_ERR_NONFINITE);
    c = ok; c.rate_width = INFINITY; CHECK_STATUS(nfn_status(c), FC_ERR_NONFINITE);
    c = ok; c.width_floor = 0; CHECK_STATUS(nfn_status(c), FC_ERR_LIMIT);
    c = ok; c.output_scale = 0; CHECK_STATUS(nfn_status(c), FC_ERR_LIMIT);
    c = ok; c.input_scale[1] = 0; CHECK_STATUS(nfn_status(c), FC_ERR_LIMIT);
    c = ok; c.input_scale[1] = NAN; CHECK_STATUS(nfn_status(c), FC_ERR_NONFINITE);
    c = ok; c.width[0][1] = (fc_real_t)0.01; CHECK_STATUS(nfn_status(c), FC_ERR_LIMIT); /* below the floor */
    c = ok; c.centre[2][0] = 10; CHECK_STATUS(nfn_status(c), FC_ERR_LIMIT);   /* beyond the projection */
    c = ok; c.centre[2][0] = NAN; CHECK_STATUS(nfn_status(c), FC_ERR_NONFINITE);
    c = ok; c.weight[17] = 1000; CHECK_STATUS(nfn_status(c), FC_ERR_LIMIT);
    c = ok; c.weight[17] = NAN; CHECK_STATUS(nfn_status(c), FC_ERR_NONFINITE);
    c = ok; c.weight[18] = NAN; CHECK_STATUS(nfn_status(c), FC_OK); /* rule 18 does not exist for 3x3x2 */
}
/* clang-format on */

static void test_status_names(void)
{
    CHECK(strcmp(fc_status_name(FC_OK), "FC_OK") == 0);
    CHECK(strcmp(fc_status_name(FC_ERR_PARAMS), "FC_ERR_PARAMS") == 0);
    CHECK(strcmp(fc_status_name((fc_status_t)-99), "FC_ERR_UNKNOWN") == 0);
    CHECK(fc_real_size() == (int)sizeof(fc_real_t));
    CHECK(fc_is_finite(1) && !fc_is_finite(NAN) && !fc_is_finite(INFINITY));
}

/* ---------- plant behaviour ---------- */

static fc_plant_t make_plant(fc_friction_config_t f)
{
    fc_plant_config_t cfg = fc_plant_default_config();
    fc_plant_t p;
    cfg.friction = f;
    memset(&p, 0, sizeof p);
    if (fc_plant_init(&p, &cfg) != FC_OK)
        printf("make_plant: init failed\n");
    return p;
}

/* Runs n control periods with net torque u; returns 1 if w stayed exactly 0. */
static int stays_at_rest(fc_plant_t *p, fc_real_t torque, fc_real_t load, int n)
{
    int k, rest = 1;
    for (k = 0; k < n; ++k) {
        fc_plant_step(p, torque, load, TS);
        if (p->velocity != 0 || !p->stuck)
            rest = 0;
    }
    return rest;
}

static void test_stiction(void)
{
    fc_friction_config_t f = stribeck(0.3, 0.5);
    fc_plant_t p;
    int k;

    /* |u| below, and exactly at, breakaway: the shaft does not move; static friction = u */
    p = make_plant(f);
    CHECK(p.stuck == 1);
    CHECK(stays_at_rest(&p, (fc_real_t)0.49, 0, 200));
    CHECK_NEAR(p.friction_torque, 0.49, TOL_EXACT);
    CHECK(p.position == 0);
    CHECK(stays_at_rest(&p, (fc_real_t)0.5, 0, 50));
    CHECK(stays_at_rest(&p, (fc_real_t)-0.5, 0, 50));
    CHECK_NEAR(p.friction_torque, -0.5, TOL_EXACT);
    CHECK_NEAR(fc_plant_friction_now(&p, (fc_real_t)0.2), 0.2, TOL_EXACT);
    CHECK_NEAR(fc_plant_friction_now(&p, (fc_real_t)0.9), 0.5, TOL_EXACT);

    /* the net torque counts: T = 0.9 against a load of 0.45 still sticks */
    CHECK(stays_at_rest(&p, (fc_real_t)0.9, (fc_real_t)0.45, 50));

    /* just above: breaks away in the direction of u */
    p = make_plant(f);
    fc_plant_step(&p, (fc_real_t)0.51, 0, TS);
    CHECK(p.velocity > 0 && !p.stuck);
    p = make_plant(f);
    fc_plant_step(&p, (fc_real_t)-0.51, 0, TS);
    CHECK(p.velocity < 0 && !p.stuck);
    p = make_plant(f);
    fc_plant_step(&p, (fc_real_t)1.0, (fc_real_t)0.45, TS); /* u = 0.55 */
    CHECK(p.velocity > 0);

    /* moving at Coulomb level, then released below F_c: it stops and stays stopped at w = 0 exactly */
    p = make_plant(f);
    for (k = 0; k < 300; ++k)
        fc_plant_step(&p, (fc_real_t)0.8, 0, TS);
    CHECK(p.velocity > 0.3);
    for (k = 0; k < 300; ++k)
        fc_plant_step(&p, (fc_real_t)0.1, 0, TS);
    CHECK(p.velocity == 0 && p.stuck);
    CHECK_NEAR(p.friction_torque, 0.1, TOL_EXACT);
    /* while moving the recorded friction is the kinetic value F_c + (F_s - F_c) exp(-(w/w_s)^2) */
    p = make_plant(f);
    for (k = 0; k < 300; ++k)
        fc_plant_step(&p, (fc_real_t)0.8, 0, TS);
    {
        double w = (double)p.velocity, r = w / 0.05;
        CHECK_NEAR(p.friction_torque, 0.3 + 0.2 * exp(-r * r), 10 * TOL_EXACT);
    }

    /* a strong reversal passes through zero without sticking */
    p = make_plant(f);
    for (k = 0; k < 100; ++k)
        fc_plant_step(&p, 2, 0, TS);
    for (k = 0; k < 200; ++k)
        fc_plant_step(&p, -2, 0, TS);
    CHECK(p.velocity < -0.5 && !p.stuck);

    /* asymmetric: F_s+ = 0.5, F_s- = 0.35 */
    {
        fc_friction_config_t a = stribeck(0.3, 0.5);
        a.model = FC_FRICTION_ASYMMETRIC;
        a.negative.coulomb = (fc_real_t)0.2;
        a.negative.breakaway = (fc_real_t)0.35;
        CHECK_NEAR(fc_friction_breakaway(&a, 1), 0.5, TOL_EXACT);
        CHECK_NEAR(fc_friction_breakaway(&a, -1), 0.35, TOL_EXACT);
        p = make_plant(a);
        CHECK(stays_at_rest(&p, (fc_real_t)0.45, 0, 100));  /* below F_s+ */
        CHECK(stays_at_rest(&p, (fc_real_t)-0.34, 0, 100)); /* below F_s- */
        fc_plant_step(&p, (fc_real_t)-0.40, 0, TS);         /* above F_s-, below F_s+ in size */
        CHECK(p.velocity < 0);
        p = make_plant(a);
        fc_plant_step(&p, (fc_real_t)0.40, 0, TS);
        CHECK(p.velocity == 0);
        /* steady friction uses the side of the motion */
        CHECK_NEAR(fc_friction_steady(&a, 10), 0.3, 1e-6);
        CHECK_NEAR(fc_friction_steady(&a, -10), -0.2, 1e-6);
    }

    /* Coulomb: stiction at F_c */
    {
        fc_friction_config_t c = fc_friction_default_config();
        c.model = FC_FRICTION_COULOMB;
        c.positive.coulomb = (fc_real_t)0.3;
        p = make_plant(c);
        CHECK(stays_at_rest(&p, (fc_real_t)0.29, 0, 100));
        fc_plant_step(&p, (fc_real_t)0.31, 0, TS);
        CHECK(p.velocity > 0);
    }

    /* table: stiction at torque[0] */
    {
        fc_friction_config_t t = fc_friction_default_config();
        t.model = FC_FRICTION_TABLE;
        t.table_size = 3;
        t.table_velocity[0] = 0;
        t.table_velocity[1] = (fc_real_t)0.1;
        t.table_velocity[2] = 1;
        t.table_torque[0] = (fc_real_t)0.5;
        t.table_torque[1] = (fc_real_t)0.3;
        t.table_torque[2] = (fc_real_t)0.4;
        CHECK_NEAR(fc_friction_breakaway(&t, -1), 0.5, TOL_EXACT);
        /* linear interpolation, constant beyond the last point, odd in w */
        CHECK_NEAR(fc_friction_kinetic(&t, (fc_real_t)0.05, 1), 0.4, TOL_INT);
        CHECK_NEAR(fc_friction_kinetic(&t, (fc_real_t)0.55, 1), 0.35, TOL_INT);
        CHECK_NEAR(fc_friction_kinetic(&t, (fc_real_t)-0.55, -1), -0.35, TOL_INT);
        CHECK_NEAR(fc_friction_kinetic(&t, 5, 1), 0.4, TOL_EXACT);
        p = make_plant(t);
        CHECK(stays_at_rest(&p, (fc_real_t)-0.49, 0, 100));
        fc_plant_step(&p, (fc_real_t)-0.51, 0, TS);
        CHECK(p.velocity < 0);
    }

    /* models without stiction move under any torque */
    {
        fc_friction_config_t l = stribeck(0.3, 0.5);
        l.model = FC_FRICTION_LUGRE;
        p = make_plant(l);
        CHECK(p.stuck == 0);
        fc_plant_step(&p, (fc_real_t)0.1, 0, TS);
        CHECK(p.velocity > 0); /* pre-sliding: the bristles deflect */
        CHECK_NEAR(fc_friction_breakaway(&l, 1), 0, 0);
    }
}

static void test_saturation(void)
{
    fc_plant_config_t cfg = fc_plant_default_config();
    fc_plant_t p;
    fc_real_t applied;
    cfg.torque_limit = 2;
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    applied = fc_plant_step(&p, 100, 0, TS);
    CHECK_NEAR(applied, 2, 0);
    CHECK_NEAR(p.applied_torque, 2, 0);
    applied = fc_plant_step(&p, -100, 0, TS);
    CHECK_NEAR(applied, -2, 0);
    applied = fc_plant_step(&p, (fc_real_t)1.5, 0, TS);
    CHECK_NEAR(applied, 1.5, 0);
    /* a non-finite torque is applied as 0 (and a non-finite load ignored) */
    applied = fc_plant_step(&p, NAN, 0, TS);
    CHECK_NEAR(applied, 0, 0);
    applied = fc_plant_step(&p, INFINITY, NAN, TS);
    CHECK_NEAR(applied, 0, 0);
    CHECK(isfinite(p.velocity) && isfinite(p.position));
    /* saturated, the velocity settles at T_max / B (no friction) */
    {
        int k;
        CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
        for (k = 0; k < 1000; ++k)
            fc_plant_step(&p, 50, 0, TS);
        CHECK_NEAR(p.velocity, 2 / 0.9385, TOL_SETTLE);
    }
    /* no limit at all */
    cfg.torque_limit = INFINITY;
    CHECK_STATUS(fc_plant_init(&p, &cfg), FC_OK);
    applied = fc_plant_step(&p, (fc_real_t)1e6, 0, TS);
    CHECK_NEAR(applied, 1e6, 0);
}

static void test_linear_plant_exact(void)
{
    /* No friction, constant T: w(t) = T/B (1 - exp(-B t / J)); RK4 with h = 0.1 ms
     * is accurate to ~1e-12 here (h B/J = 0.0066, local error ~ (hB/J)^5/120). */
    fc_plant_t p = make_plant(fc_friction_default_config());
    int k;
    for (k = 0; k < 50; ++k)
        fc_plant_step(&p, 1, 0, TS);
    {
        double t = 50 * 0.001, a = 0.9385 / 0.0143;
        double w = (1 - exp(-a * t)) / 0.9385;
        double th = (t - (1 - exp(-a * t)) / a) / 0.9385;
#ifdef FC_USE_FLOAT
        CHECK_NEAR(p.velocity, w, 1e-5);
        CHECK_NEAR(p.position, th, 1e-6);
#else
        CHECK_NEAR(p.velocity, w, 1e-11);
        CHECK_NEAR(p.position, th, 1e-12);
#endif
    }
    /* reset returns to the initial state */
    fc_plant_reset(&p);
    CHECK(p.velocity == 0 && p.position == 0 && p.bristle == 0);
}

/* ---------- sensor ---------- */

static void test_encoder(void)
{
    fc_sensor_config_t sc = fc_sensor_default_config();
    fc_sensor_t s;
    fc_plant_t p = make_plant(fc_friction_default_config());
    const double resolution = 2 * 3.141592653589793 / (1000.0 * 0.001); /* 2 pi / (cpr Ts) */
    double sum = 0, max_err = 0;
    int k, all_multiples = 1, moved = 0;
    sc.kind = FC_SENSOR_ENCODER;
    sc.counts_per_rev = 1000;
    CHECK_STATUS(fc_sensor_init(&s, &sc, p.position), FC_OK);
    for (k = 0; k < 2000; ++k) {
        fc_real_t y = fc_sensor_measure(&s, p.position, p.velocity, TS);
        double q = (double)y / resolution;
        if (fabs(q - floor(q + 0.5)) > TOL_INT)
            all_multiples = 0;
        if (y != 0)
            moved = 1;
        sum += (double)y * 0.001;
        /* a difference quotient of a quantised angle is within one count per period of the mean velocity */
        if (k > 0 && fabs((double)y - (double)p.velocity) > max_err)
            max_err = fabs((double)y - (double)p.velocity);
        fc_plant_step(&p, (fc_real_t)(10 * sin(0.005 * k)), 0, TS);
    }
    CHECK(all_multiples);
    CHECK(moved);
    /* the integral of the measured velocity is the quantised angle: within one count of the truth */
    {
        fc_real_t y_last = fc_sensor_measure(&s, p.position, p.velocity, TS);
        sum += (double)y_last * 0.001;
        CHECK(fabs(sum - (double)p.position) <= 2 * 3.141592653589793 / 1000 + 1e-3 * fabs((double)p.position));
    }
    /* at rest on a count boundary the encoder reads exactly 0 */
    CHECK_STATUS(fc_sensor_init(&s, &sc, (fc_real_t)0.1), FC_OK);
    CHECK(fc_sensor_measure(&s, (fc_real_t)0.1, 0, TS) == 0);
    /* the ideal sensor passes the true velocity through */
    sc.kind = FC_SENSOR_IDEAL;
    CHECK_STATUS(fc_sensor_init(&s, &sc, 0), FC_OK);
    CHECK(fc_sensor_measure(&s, 5, (fc_real_t)1.25, TS) == (fc_real_t)1.25);
}

static void test_noise(void)
{
    fc_sensor_config_t sc = fc_sensor_default_config();
    fc_sensor_t a, b, c;
    int k, same = 1, differs = 0;
    double sum = 0, sumsq = 0;
    const int n = 20000;
    sc.noise_std = (fc_real_t)0.1;
    sc.seed = 7;
    CHECK_STATUS(fc_sensor_init(&a, &sc, 0), FC_OK);
    CHECK_STATUS(fc_sensor_init(&b, &sc, 0), FC_OK);
    sc.seed = 8;
    CHECK_STATUS(fc_sensor_init(&c, &sc, 0), FC_OK);
    for (k = 0; k < n; ++k) {
        fc_real_t ya = fc_sensor_measure(&a, 0, 1, TS);
        fc_real_t yb = fc_sensor_measure(&b, 0, 1, TS);
        fc_real_t yc = fc_sensor_measure(&c, 0, 1, TS);
        if (ya != yb)
            same = 0;
        if (ya != yc)
            differs = 1;
        sum += (double)ya - 1;
        sumsq += ((double)ya - 1) * ((double)ya - 1);
    }
    CHECK(same);    /* same seed, same stream */
    CHECK(differs); /* other seed, other stream */
    /* mean within 4 standard errors (0.1/sqrt(n) = 7e-4), std within 3 % */
    CHECK_NEAR(sum / n, 0, 4 * 0.1 / sqrt((double)n));
    CHECK_NEAR(sqrt(sumsq / n), 0.1, 0.003);
    /* reset re-seeds: the stream starts over */
    {
        fc_real_t first, again;
        fc_sensor_reset(&b, 0);
        sc.seed = 7;
        CHECK_STATUS(fc_sensor_init(&a, &sc, 0), FC_OK);
        first = fc_sensor_measure(&a, 0, 0, TS);
        again = fc_sensor_measure(&b, 0, 0, TS);
        CHECK(first == again);
    }
}

/* ---------- PI ---------- */

static void test_pi(void)
{
    fc_pi_config_t cfg = fc_pi_default_config();
    fc_pi_t pi;
    fc_real_t cand;
    int k;
    CHECK_STATUS(fc_pi_init(&pi, &cfg), FC_OK);
    /* I(k) = I(k-1) + Ts e(k), T1 = Kp e + Ki I */
    cand = fc_pi_candidate(&pi, 1, TS);
    CHECK_NEAR(cand, 0.001, TOL_EXACT);
    CHECK_NEAR(fc_pi_output(&pi, 1, cand), 4.002, TOL_EXACT);
    fc_pi_commit(&pi, 1, cand, (fc_real_t)4.002);
    CHECK_NEAR(pi.integral, 0.001, TOL_EXACT);
    for (k = 0; k < 99; ++k) {
        cand = fc_pi_candidate(&pi, (fc_real_t)0.5, TS);
        fc_pi_commit(&pi, (fc_real_t)0.5, cand, fc_pi_output(&pi, (fc_real_t)0.5, cand));
    }
    CHECK_NEAR(pi.integral, 0.001 + 99 * 0.0005, 100 * TOL_EXACT);
    fc_pi_reset(&pi);
    CHECK(pi.integral == 0);

    /* conditional integration: saturated and e pushing further into the limit -> hold */
    fc_pi_commit(&pi, 5, (fc_real_t)0.005, 20);
    CHECK(pi.integral == 0);
    fc_pi_commit(&pi, -5, (fc_real_t)-0.005, -20);
    CHECK(pi.integral == 0);
    /* saturated but e pulling back out of the limit -> integrate (unwinding) */
    pi.integral = 100;
    fc_pi_commit(&pi, (fc_real_t)-0.1, (fc_real_t)99.9999, 199);
    CHECK_NEAR(pi.integral, 99.9999, 1e-4);
    /* not saturated -> integrate */
    fc_pi_reset(&pi);
    fc_pi_commit(&pi, 1, (fc_real_t)0.001, (fc_real_t)9.99);
    CHECK_NEAR(pi.integral, 0.001, TOL_EXACT);
    /* anti-windup off -> always integrate */
    cfg.anti_windup = 0;
    CHECK_STATUS(fc_pi_init(&pi, &cfg), FC_OK);
    fc_pi_commit(&pi, 5, (fc_real_t)0.005, 20);
    CHECK_NEAR(pi.integral, 0.005, TOL_EXACT);

    /* saturation */
    CHECK(fc_pi_saturate(&pi, 12) == 10);
    CHECK(fc_pi_saturate(&pi, -12) == -10);
    CHECK(fc_pi_saturate(&pi, 3) == 3);
    CHECK(fc_pi_saturate(&pi, NAN) == 0);
    CHECK(fc_pi_saturate(&pi, INFINITY) == 0);
}

static void test_controller_pi(void)
{
    fc_controller_config_t cfg = fc_controller_default_config();
    fc_controller_t c;
    fc_real_t t;
    int k;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    t = fc_controller_step(&c, 1, 0);
    CHECK_NEAR(t, 4.002, TOL_EXACT); /* Kp e + Ki Ts e */
    CHECK_NEAR(c.pi.integral, 0.001, TOL_EXACT);
    t = fc_controller_step(&c, 1, (fc_real_t)0.5);
    CHECK_NEAR(t, 4 * 0.5 + 2 * (0.001 + 0.0005), TOL_EXACT);

    /* saturation with anti-windup: the integral does not grow while pinned */
    fc_controller_reset(&c);
    for (k = 0; k < 1000; ++k) {
        t = fc_controller_step(&c, 10, 0); /* Kp e = 40 > 10 */
        if (t != 10)
            break;
    }
    CHECK(k == 1000);
    CHECK(c.pi.integral == 0);
    CHECK(fc_controller_faults(&c) & FC_FAULT_SATURATED);
    fc_controller_clear_faults(&c);
    CHECK(fc_controller_faults(&c) == FC_FAULT_NONE);

    /* without anti-windup it winds up: I = n Ts e */
    cfg.pi.anti_windup = 0;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    for (k = 0; k < 1000; ++k)
        fc_controller_step(&c, 10, 0);
#ifdef FC_USE_FLOAT
    CHECK_NEAR(c.pi.integral, 10.0, 1e-3);
#else
    CHECK_NEAR(c.pi.integral, 10.0, 1e-9);
#endif
}

static int finite_and_limited(fc_real_t t, fc_real_t limit)
{
    return isfinite(t) && t <= limit && t >= -limit;
}

/* One step of any kind; the oracle gets its feed-forward from the plant, as fc_sim does. */
static fc_real_t oracle_step(fc_controller_t *c, fc_real_t reference, fc_real_t measured, const fc_plant_t *p)
{
    if (!fc_controller_needs_feedforward(c))
        return fc_controller_step(c, reference, measured);
    return fc_controller_step_ff(c, reference, measured,
                                 fc_plant_oracle_friction(p, fc_controller_pi_preview(c, reference, measured)), 0);
}

/* The controller does not know the plant: the oracle's T2 is its feed-forward input, and
 * without one it is refused (0 N·m and a fault), never a PI under another name. */
static void test_controller_feedforward(void)
{
    fc_controller_config_t cfg = fc_controller_default_config();
    fc_controller_t c, pi;
    fc_real_t t, t1;
    int k;
    cfg.kind = FC_CONTROLLER_ORACLE;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK(fc_controller_needs_feedforward(&c) == 1);
    CHECK(fc_controller_step(&c, 1, 0) == 0);
    CHECK(fc_controller_faults(&c) == FC_FAULT_NO_FEEDFORWARD);
    CHECK(fc_controller_t1(&c) == 0 && fc_controller_t2(&c) == 0 && c.pi.integral == 0);
    CHECK(fc_controller_step_extra(&c, 1, 0, (fc_real_t)0.5) == 0);
    CHECK(fc_controller_faults(&c) == FC_FAULT_NO_FEEDFORWARD);
    fc_controller_clear_faults(&c);
    /* with it: T2 is the feed-forward, T1 the PI part the preview announced */
    t1 = fc_controller_pi_preview(&c, 1, 0);
    CHECK_NEAR(t1, 4.002, TOL_EXACT);
    CHECK(c.pi.integral == 0); /* the preview changes nothing */
    t = fc_controller_step_ff(&c, 1, 0, (fc_real_t)0.25, (fc_real_t)0.5);
    CHECK(fc_controller_t1(&c) == t1);
    CHECK(fc_controller_t2(&c) == (fc_real_t)0.25);
    CHECK(t == t1 + (fc_real_t)0.25 + (fc_real_t)0.5);
    CHECK(fc_controller_faults(&c) == 0);
    /* a non-finite feed-forward is a bad input: T2 = 0 that sample, the next one is used again */
    t = fc_controller_step_ff(&c, 1, 0, NAN, 0);
    CHECK(isfinite(t) && fc_controller_t2(&c) == 0);
    CHECK(fc_controller_faults(&c) == FC_FAULT_NONFINITE_INPUT);
    fc_controller_step_ff(&c, 1, 0, (fc_real_t)-0.125, 0);
    CHECK(fc_controller_t2(&c) == (fc_real_t)-0.125);
    /* the other kinds compute their own T2 and never read it */
    cfg.kind = FC_CONTROLLER_PI;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    CHECK_STATUS(fc_controller_init(&pi, &cfg), FC_OK);
    CHECK(fc_controller_needs_feedforward(&c) == 0);
    for (k = 0; k < 50; ++k) {
        fc_real_t r = (fc_real_t)sin(0.1 * k), y = (fc_real_t)(0.3 * cos(0.07 * k));
        CHECK(fc_controller_step_ff(&c, r, y, (fc_real_t)3.0, 0) == fc_controller_step(&pi, r, y));
    }
    CHECK(fc_controller_faults(&c) == 0);
}

/* The oracle's torque from the plant: friction at the true state; at rest under stiction the
 * breakaway level in the direction the PI pushes (the set-valued friction's exact cancellation). */
static void test_plant_oracle_friction(void)
{
    fc_plant_t p = make_plant(stribeck(0.3, 0.5));
    fc_friction_config_t lugre = stribeck(0.3, 0.5);
    CHECK(p.velocity == 0);
    CHECK_NEAR(fc_plant_oracle_friction(&p, 2), 0.5, TOL_EXACT);
    CHECK_NEAR(fc_plant_oracle_friction(&p, (fc_real_t)-0.01), -0.5, TOL_EXACT);
    CHECK(fc_plant_oracle_friction(&p, 0) == 0);
    p.velocity = (fc_real_t)2.0; /* sliding: the kinetic value, whatever the PI does */
    p.stuck = 0;
    CHECK_NEAR(fc_plant_oracle_friction(&p, -3), (double)fc_friction_kinetic(&p.cfg.friction, 2, 1), TOL_EXACT);
    CHECK(fc_plant_oracle_friction(&p, -3) == fc_plant_friction_now(&p, -3));
    lugre.model = FC_FRICTION_LUGRE;
    p = make_plant(lugre); /* dynamic: the bristle state's friction, also at rest */
    p.bristle = (fc_real_t)1e-4;
    CHECK(fc_plant_oracle_friction(&p, 1) == fc_plant_friction_now(&p, 1));
    CHECK(fc_plant_oracle_friction(&p, 1) != 0 && fc_plant_oracle_friction(&p, 1) == fc_plant_oracle_friction(&p, -1));
}

static void test_controller_nonfinite(void)
{
    static const double bad[] = {0, 1, -1, 1e30, -1e30, 1e300, NAN, INFINITY, -INFINITY};
    const int nbad = (int)(sizeof bad / sizeof bad[0]);
    fc_controller_kind_t kinds[3];
    int kk, i, j, ok = 1;
    kinds[0] = FC_CONTROLLER_PI;
    kinds[1] = FC_CONTROLLER_NEUROFUZZY;
    kinds[2] = FC_CONTROLLER_ORACLE;
    for (kk = 0; kk < 3; ++kk) {
        fc_controller_config_t cfg = fc_controller_default_config();
        fc_controller_t c;
        fc_plant_t p = make_plant(stribeck(0.3, 0.5));
        cfg.kind = kinds[kk];
        cfg.dither = (fc_real_t)0.01;
        CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
        /* every pair of awkward reference/measurement values, in sequence so the state sees them all */
        for (i = 0; i < nbad; ++i)
            for (j = 0; j < nbad; ++j) {
                fc_real_t t = oracle_step(&c, (fc_real_t)bad[i], (fc_real_t)bad[j], &p);
                if (!finite_and_limited(t, cfg.pi.output_limit))
                    ok = 0;
                if (!isfinite(c.t1) && !isfinite(t))
                    ok = 0;
            }
        CHECK(ok);
        CHECK(fc_controller_faults(&c) & FC_FAULT_NONFINITE_INPUT);
        /* and it still works on ordinary inputs afterwards */
        for (i = 0; i < 100; ++i) {
            fc_real_t t = oracle_step(&c, (fc_real_t)sin(0.01 * i), 0, &p);
            if (!finite_and_limited(t, cfg.pi.output_limit))
                ok = 0;
        }
        CHECK(ok);
        CHECK(isfinite(c.pi.integral));
    }
    /* an error that overflows (finite inputs of opposite sign near the largest value)
     * must not poison the integral, also with Kp = 0 where the command is NaN */
    {
        fc_controller_config_t cfg = fc_controller_default_config();
        fc_controller_t c;
        const fc_real_t huge = (fc_real_t)(sizeof(fc_real_t) == 4 ? 3e38 : 1e308);
        cfg.pi.kp = 0;
        CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
        CHECK(finite_and_limited(fc_controller_step(&c, huge, -huge), cfg.pi.output_limit));
        CHECK(isfinite(c.pi.integral));
        CHECK_NEAR(fc_controller_step(&c, 1, 0), 2 * (double)c.pi.integral, TOL_EXACT);
        CHECK(fc_controller_step(&c, 1, 0) > 0);
    }
    /* a NaN measurement alone: zero torque, fault raised, integral untouched */
    {
        fc_controller_config_t cfg = fc_controller_default_config();
        fc_controller_t c;
        CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
        fc_controller_step(&c, 1, 0);
        CHECK(fc_controller_step(&c, 1, NAN) == 0);
        CHECK(fc_controller_step(&c, NAN, 0) == 0);
        CHECK(fc_controller_step(&c, -INFINITY, 0) == 0);
        CHECK_NEAR(c.pi.integral, 0.001, TOL_EXACT);
        CHECK(fc_controller_faults(&c) & FC_FAULT_NONFINITE_INPUT);
    }
}

static void test_sim_open_loop_matches_plant(void)
{
    /* fc_sim_open_loop must give the same trajectory as stepping the plant by hand */
    fc_sim_config_t cfg = fc_sim_default_config();
    fc_sim_t sim;
    fc_plant_t p;
    fc_real_t torque[200], vel[200];
    fc_sim_outputs_t out;
    int k, same = 1;
    cfg.plant.friction = stribeck(0.3, 0.5);
    CHECK_STATUS(fc_sim_init(&sim, &cfg), FC_OK);
    p = make_plant(cfg.plant.friction);
    for (k = 0; k < 200; ++k)
        torque[k] = (fc_real_t)(0.8 * sin(0.05 * k));
    memset(&out, 0, sizeof out);
    out.velocity = vel;
    CHECK_STATUS(fc_sim_open_loop(&sim, 200, torque, NULL, &out), FC_OK);
    for (k = 0; k < 200; ++k) {
        if (vel[k] != p.velocity) /* output k is the state at t = k Ts, before the step */
            same = 0;
        fc_plant_step(&p, torque[k], 0, TS);
    }
    CHECK(same);
    CHECK_STATUS(fc_sim_open_loop(&sim, -1, torque, NULL, &out), FC_ERR_SIZE);
    CHECK_STATUS(fc_sim_open_loop(&sim, 1, NULL, NULL, &out), FC_ERR_NULL);
}

int main(void)
{
    test_status_names();
    test_plant_validation();
    test_friction_validation();
    test_sensor_validation();
    test_actuator_validation();
    test_delay();
    test_torque_lag();
    test_divergence();
    test_stiffness();
    test_pi_validation();
    test_controller_validation();
    test_nni_validation();
    test_nfn_validation();
    test_stiction();
    test_saturation();
    test_linear_plant_exact();
    test_encoder();
    test_noise();
    test_pi();
    test_controller_pi();
    test_controller_nonfinite();
    test_controller_feedforward();
    test_plant_oracle_friction();
    test_sim_open_loop_matches_plant();
    printf("variant: %s (sizeof(fc_real_t) = %d)\n", VARIANT, fc_real_size());
    return check_summary("test_core (" VARIANT ")");
}
