/*
 * Tests of the baseline compensators (csrc/fricomp/fc_baselines.c) through their
 * own API and through the controller: validation status codes, the equations
 * on hand-computed samples, the LuGre observer's exact integrator against the
 * closed-form solution, Friedland-Park convergence in closed loop, restart/reset
 * semantics, and finiteness of the torque under extreme and non-finite inputs.
 * Self-contained, built in the same three variants as test_core.c.
 *
 * Tolerances: TOL_EXACT for a handful of flops (1e-12 double, 1e-5 float);
 * TOL_ODE for the observer after 1000 exponential-integrator steps against the
 * closed form (1e-9 double, 1e-4 float).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fricomp.h"
#include "check.h"

#ifdef FC_USE_FLOAT
#define TOL_EXACT 1e-5
#define TOL_ODE 1e-4
#define VARIANT "float"
#else
#define TOL_EXACT 1e-12
#define TOL_ODE 1e-9
#define VARIANT "double"
#endif

static fc_baseline_t g_b;

static fc_status_t init_kind(fc_baseline_kind_t kind, const fc_baseline_config_t *cfg)
{
    return fc_baseline_init(&g_b, kind, cfg, (fc_real_t)0.001);
}

static void test_validation(void)
{
    fc_baseline_config_t d = fc_baseline_default_config(), c;
    CHECK_STATUS(init_kind(FC_BASELINE_COULOMB_FF, &d), FC_OK);
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &d), FC_OK);
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &d), FC_OK);
    CHECK_STATUS(fc_baseline_init(NULL, FC_BASELINE_COULOMB_FF, &d, (fc_real_t)0.001), FC_ERR_NULL);
    CHECK_STATUS(fc_baseline_init(&g_b, FC_BASELINE_COULOMB_FF, NULL, (fc_real_t)0.001), FC_ERR_NULL);
    CHECK_STATUS(fc_baseline_init(&g_b, (fc_baseline_kind_t)7, &d, (fc_real_t)0.001), FC_ERR_CONTROLLER);
    CHECK_STATUS(fc_baseline_init(&g_b, FC_BASELINE_COULOMB_FF, &d, 0), FC_ERR_PERIOD);
    CHECK_STATUS(fc_baseline_init(&g_b, FC_BASELINE_COULOMB_FF, &d, (fc_real_t)NAN), FC_ERR_NONFINITE);

    /* (c) */
    c = d;
    c.coulomb_ff.coulomb = -0.1f;
    CHECK_STATUS(init_kind(FC_BASELINE_COULOMB_FF, &c), FC_ERR_LIMIT);
    c = d;
    c.coulomb_ff.coulomb = (fc_real_t)INFINITY;
    CHECK_STATUS(init_kind(FC_BASELINE_COULOMB_FF, &c), FC_ERR_NONFINITE);
    c = d;
    c.coulomb_ff.deadband = -1;
    CHECK_STATUS(init_kind(FC_BASELINE_COULOMB_FF, &c), FC_ERR_LIMIT);
    c = d;
    c.coulomb_ff.sign_source = (fc_velocity_source_t)5;
    CHECK_STATUS(init_kind(FC_BASELINE_COULOMB_FF, &c), FC_ERR_CONTROLLER);
    /* settings of the other baselines are not looked at */
    c = d;
    c.lugre.coulomb = -1;
    c.friedland_park.inertia = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_COULOMB_FF, &c), FC_OK);

    /* (d) */
    c = d;
    c.lugre.coulomb = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_FRICTION_PARAM);
    c = d;
    c.lugre.breakaway = 0.1f;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_FRICTION_PARAM);
    c = d;
    c.lugre.stiffness = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_FRICTION_PARAM);
    c = d;
    c.lugre.stribeck_velocity = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_FRICTION_PARAM);
    c = d;
    c.lugre.damping = -1;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_FRICTION_PARAM);
    c = d;
    c.lugre.gain = -1;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_GAIN);
    c = d;
    c.lugre.stiffness = (fc_real_t)NAN;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_NONFINITE);
    c = d;
    c.lugre.velocity_source = (fc_velocity_source_t)-1;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &c), FC_ERR_CONTROLLER);

    /* (e) */
    c = d;
    c.friedland_park.gain = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_GAIN);
    c = d;
    c.friedland_park.exponent = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_GAIN);
    c = d;
    c.friedland_park.inertia = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_INERTIA);
    c = d;
    c.friedland_park.damping = -0.5f;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_DAMPING);
    c = d;
    c.friedland_park.estimate_limit = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_LIMIT);
    c = d;
    c.friedland_park.estimate_limit = (fc_real_t)INFINITY;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_OK);
    c = d;
    c.friedland_park.initial_estimate = 11;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_LIMIT);
    c = d;
    c.friedland_park.initial_estimate = -0.1f;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_LIMIT);
    c = d;
    c.friedland_park.velocity_floor = 0;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_LIMIT);
    c = d;
    c.friedland_park.gain = (fc_real_t)INFINITY;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &c), FC_ERR_NONFINITE);
}

static void test_controller_dispatch(void)
{
    fc_controller_t c;
    fc_controller_config_t cfg = fc_controller_default_config();
    cfg.kind = FC_CONTROLLER_COULOMB_FF;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    cfg.kind = FC_CONTROLLER_LUGRE_OBSERVER;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    cfg.kind = FC_CONTROLLER_FRIEDLAND_PARK;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    cfg.kind = (fc_controller_kind_t)6;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_ERR_CONTROLLER);
    cfg.kind = FC_CONTROLLER_LUGRE_OBSERVER;
    cfg.baseline.lugre.coulomb = -1;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_ERR_FRICTION_PARAM);
}

static void test_coulomb_ff(void)
{
    fc_controller_t c;
    fc_controller_config_t cfg = fc_controller_default_config();
    fc_real_t t;
    cfg.kind = FC_CONTROLLER_COULOMB_FF;
    cfg.baseline.coulomb_ff.coulomb = (fc_real_t)0.25;
    cfg.baseline.coulomb_ff.deadband = (fc_real_t)0.01;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    /* reference sign (default): breaks away although the shaft is at rest */
    t = fc_controller_step(&c, (fc_real_t)0.5, 0);
    CHECK_NEAR(c.t2, 0.25, TOL_EXACT);
    CHECK_NEAR(t, c.t1 + 0.25, TOL_EXACT);
    fc_controller_step(&c, (fc_real_t)-0.5, (fc_real_t)0.3);
    CHECK_NEAR(c.t2, -0.25, TOL_EXACT);
    fc_controller_step(&c, (fc_real_t)0.005, (fc_real_t)0.3); /* inside the dead band */
    CHECK_NEAR(c.t2, 0, 0);
    /* measured sign */
    cfg.baseline.coulomb_ff.sign_source = FC_VELOCITY_MEASURED;
    CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
    fc_controller_step(&c, (fc_real_t)0.5, 0);
    CHECK_NEAR(c.t2, 0, 0);
    fc_controller_step(&c, (fc_real_t)0.5, (fc_real_t)-0.2);
    CHECK_NEAR(c.t2, -0.25, TOL_EXACT);
}

/* k = 0 and v held: dẑ/dt = v - lambda ẑ has ẑ(t) = (v/lambda)(1 - e^{-lambda t}) and
 * F̂ = sigma0 ẑ + sigma1 dẑ/dt + sigma2 v -> g(v) sgn(v) + sigma2 v. */
static void test_lugre_observer_ode(void)
{
    fc_baseline_config_t d = fc_baseline_default_config();
    const double v = 0.04, ts = 0.001;
    double g, lambda, zk, expected;
    int k;
    d.lugre.gain = 0;
    d.lugre.viscous = (fc_real_t)0.1;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &d), FC_OK);
    g = 0.3 + 0.2 * exp(-pow(v / 0.05, 2.0));
    lambda = 100.0 * v / g;
    for (k = 0; k < 1000; ++k) {
        fc_real_t f = fc_baseline_step(&g_b, (fc_real_t)v, (fc_real_t)v);
        zk = (v / lambda) * (1 - exp(-lambda * ts * k));
        expected = 100.0 * zk + 0.3 * (v - lambda * zk) + 0.1 * v;
        if (k == 1 || k == 10 || k == 999)
            CHECK_NEAR(f, expected, TOL_ODE);
    }
    CHECK_NEAR(g_b.estimate, g + 0.1 * v, 1e-3);
    /* a velocity error drives ẑ: with w below w_d (e < 0) the estimate rises */
    d.lugre.gain = 1;
    CHECK_STATUS(init_kind(FC_BASELINE_LUGRE_OBSERVER, &d), FC_OK);
    for (k = 0; k < 100; ++k)
        fc_baseline_step(&g_b, (fc_real_t)0.5, 0);
    CHECK(g_b.z > 0);
    CHECK(g_b.z <= 10 * 0.5 / 100.0 + TOL_EXACT); /* the documented bound */
    /* huge but finite input: the exact integrator stays bounded */
    for (k = 0; k < 100; ++k)
        CHECK(isfinite(fc_baseline_step(&g_b, (fc_real_t)1e30, (fc_real_t)-1e30)));
}

/* closed loop on a Coulomb plant: â converges to the true level (within 5 %) */
static void test_friedland_park_converges(void)
{
    fc_sim_t sim;
    fc_sim_config_t cfg = fc_sim_default_config();
    fc_sim_outputs_t out;
    fc_real_t r[1000];
    int k, block;
    memset(&out, 0, sizeof out);
    cfg.plant.friction.model = FC_FRICTION_COULOMB;
    cfg.plant.friction.positive.coulomb = (fc_real_t)0.3;
    cfg.plant.friction.positive.breakaway = (fc_real_t)0.3;
    cfg.controller.kind = FC_CONTROLLER_FRIEDLAND_PARK;
    CHECK_STATUS(fc_sim_init(&sim, &cfg), FC_OK);
    for (block = 0; block < 8; ++block) {
        for (k = 0; k < 1000; ++k)
            r[k] = (fc_real_t)sin(6.283185307179586 * 0.25 * (block * 1000 + k) * 0.001);
        CHECK_STATUS(fc_sim_run(&sim, 1000, r, NULL, &out), FC_OK);
    }
    CHECK_NEAR(sim.controller.baseline.estimate, 0.3, 0.015);
    /* restart keeps the learned level; reset goes back to â(0) = 0 */
    fc_controller_restart(&sim.controller);
    CHECK_NEAR(sim.controller.baseline.estimate, 0.3, 0.015);
    fc_controller_reset(&sim.controller);
    CHECK_NEAR(sim.controller.baseline.estimate, 0, 0);
}

/* one hand-computed Friedland-Park update */
static void test_friedland_park_sample(void)
{
    fc_baseline_config_t d = fc_baseline_default_config();
    double rate, expect_z;
    fc_real_t t2;
    d.friedland_park.initial_estimate = (fc_real_t)0.1;
    CHECK_STATUS(init_kind(FC_BASELINE_FRIEDLAND_PARK, &d), FC_OK);
    t2 = fc_baseline_step(&g_b, 1, (fc_real_t)0.5); /* â = z - k|w|^mu = 0.1 - 0.05 * 0.25 */
    CHECK_NEAR(t2, 0.1 - 0.0125, TOL_EXACT);
    fc_baseline_record(&g_b, 2, (fc_real_t)0.5);
    t2 = fc_baseline_step(&g_b, 1, (fc_real_t)0.6);
    rate = 0.05 * 2 * 0.5 / 0.0143 * 0.001;
    expect_z = 0.1 + rate * ((2 - 0.9385 * 0.5) - (0.1 - 0.0125));
    CHECK_NEAR(g_b.z, expect_z, TOL_EXACT);
    CHECK_NEAR(t2, expect_z - 0.05 * 0.36, TOL_EXACT);
    /* negative velocity: T2 = -â */
    t2 = fc_baseline_step(&g_b, -1, (fc_real_t)-0.6);
    CHECK(t2 <= 0);
}

/* random and extreme inputs through the controller: the torque is always finite and limited */
static void test_finite_torque(void)
{
    static const double values[] = {0,    1e-300, -1e-300, 1,      -1,  1e3,      -1e3,
                                    1e30, -1e30,  1e300,   -1e300, NAN, INFINITY, -INFINITY};
    const int nv = (int)(sizeof values / sizeof values[0]);
    fc_controller_kind_t kinds[3] = {FC_CONTROLLER_COULOMB_FF, FC_CONTROLLER_LUGRE_OBSERVER,
                                     FC_CONTROLLER_FRIEDLAND_PARK};
    int kk, i, j, bad = 0;
    for (kk = 0; kk < 3; ++kk) {
        fc_controller_t c;
        fc_controller_config_t cfg = fc_controller_default_config();
        cfg.kind = kinds[kk];
        cfg.baseline.friedland_park.estimate_limit = (fc_real_t)INFINITY;
        cfg.baseline.friedland_park.exponent = (fc_real_t)0.5;
        CHECK_STATUS(fc_controller_init(&c, &cfg), FC_OK);
        for (i = 0; i < nv; ++i)
            for (j = 0; j < nv; ++j) {
                fc_real_t t = fc_controller_step(&c, (fc_real_t)values[i], (fc_real_t)values[(j * 7 + i) % nv]);
                if (!isfinite(t) || fabs((double)t) > 10)
                    ++bad;
            }
    }
    CHECK(bad == 0);
}

int main(void)
{
    test_validation();
    test_controller_dispatch();
    test_coulomb_ff();
    test_lugre_observer_ode();
    test_friedland_park_sample();
    test_friedland_park_converges();
    test_finite_torque();
    return check_summary("test_baselines (" VARIANT ")");
}
