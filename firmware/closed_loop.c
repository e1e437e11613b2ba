/*
 * A recorded closed-loop run, built twice from the same source: for the Cortex-M4F
 * (run under QEMU, output through semihosting) and for the host, both with
 * -DFC_USE_FLOAT. `make -C firmware test` compares the two outputs.
 *
 * The run: the paper plant (J = 0.0143, B = 0.9385, T_max = 10 N·m, 10 RK4 sub-steps)
 * with Stribeck friction (F_c = 0.3, F_s = 0.5 N·m, w_s = 0.05 rad/s) and stiction, a
 * 4096-count encoder plus seeded Gaussian noise, 1 kHz, a trapezoidal reference of
 * +-1 rad/s (reversals through standstill, where friction matters). Two controllers:
 * the PI alone and the neuro-fuzzy controller learning online from its initial
 * weights, SAMPLES samples each. Every torque is printed as its IEEE-754 bit pattern,
 * so the comparison can be exact.
 *
 * Then the same neuro-fuzzy controller is replayed without the plant (fc_controller
 * alone on the recorded measurements) and must give the same torques: the sequence a
 * firmware's timer interrupt would run. On the target the stack is painted before
 * each part and scanned after it: the high-water mark of fc_sim_run, of
 * fc_controller_init and of the controller steps is printed ("stack" lines).
 *
 * Output lines: "T <controller> <k> <hex bits>", then "checksum <controller> <hex>",
 * "stack <part> <bytes>" (target only), "result ok|FAIL <why>". Exit 0 when ok.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fricomp.h"

#ifndef SAMPLES
#define SAMPLES 4000
#endif

static fc_real_t g_ref[SAMPLES], g_torque[SAMPLES], g_measured[SAMPLES];
static fc_sim_t g_sim;
static fc_controller_t g_ctrl;
static fc_nfc_params_t g_params;

#ifdef FC_TARGET
#include "stack_paint.h"
#define STACK_BEGIN() uintptr_t stack_ref_ = paint_stack()
#define STACK_END(part) printf("stack %s %lu\n", part, (unsigned long)stack_used(stack_ref_))
#else
#define STACK_BEGIN() (void)0
#define STACK_END(part) (void)0
#endif

static uint32_t bits(fc_real_t x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

/* FNV-1a over the torque bit patterns: one line that says whether two runs agree */
static uint32_t checksum(const fc_real_t *x, int n)
{
    uint32_t h = 2166136261u;
    int k, b;
    for (k = 0; k < n; ++k) {
        uint32_t u = bits(x[k]);
        for (b = 0; b < 4; ++b) {
            h ^= (u >> (8 * b)) & 0xFFu;
            h *= 16777619u;
        }
    }
    return h;
}

/* +-1 rad/s trapezoid, 4 s period: ramps of 0.5 s through zero, holds of 1.5 s.
 * Only +, *, / on exact values: no libm in the input, so both builds see the same. */
static void make_reference(void)
{
    int k;
    for (k = 0; k < SAMPLES; ++k) {
        int m = k % 4000;
        fc_real_t r;
        if (m < 250)
            r = (fc_real_t)m / 250;
        else if (m < 1750)
            r = 1;
        else if (m < 2250)
            r = 1 - (fc_real_t)(m - 1750) / 250;
        else if (m < 3750)
            r = -1;
        else
            r = -1 + (fc_real_t)(m - 3750) / 250;
        g_ref[k] = r;
    }
}

static fc_sim_config_t scenario(fc_controller_kind_t kind)
{
    fc_sim_config_t cfg = fc_sim_default_config();
    cfg.plant.friction.model = FC_FRICTION_STRIBECK;
    cfg.plant.friction.positive.coulomb = (fc_real_t)0.3;
    cfg.plant.friction.positive.breakaway = (fc_real_t)0.5;
    cfg.plant.friction.positive.stribeck_velocity = (fc_real_t)0.05;
    cfg.plant.friction.positive.stribeck_exponent = 2;
    cfg.sensor.kind = FC_SENSOR_ENCODER;
    cfg.sensor.counts_per_rev = 4096;
    cfg.sensor.noise_std = (fc_real_t)0.002;
    cfg.sensor.seed = 7;
    cfg.controller.kind = kind;
    /* the project preset's extensions (docs/learning.md), a fixed Jacobian floor in place
     * of the one pre-training would identify */
    cfg.controller.neurofuzzy.jacobian_min = 20;
    cfg.controller.neurofuzzy.sign_deadband = (fc_real_t)0.005;
    cfg.controller.neurofuzzy.sign_at_rest_from_error = 1;
    return cfg;
}

static int run(const char *name, fc_controller_kind_t kind)
{
    fc_sim_config_t cfg = scenario(kind);
    fc_sim_outputs_t out;
    fc_status_t st;
    int k;
    memset(&out, 0, sizeof out);
    out.torque = g_torque;
    out.measured = g_measured;
    st = fc_sim_init(&g_sim, &cfg);
    if (st != FC_OK) {
        printf("result FAIL fc_sim_init(%s): %s\n", name, fc_status_name(st));
        return 1;
    }
    {
        STACK_BEGIN();
        st = fc_sim_run(&g_sim, SAMPLES, g_ref, NULL, &out);
        STACK_END(kind == FC_CONTROLLER_PI ? "fc_sim_run(pi)" : "fc_sim_run(neurofuzzy)");
    }
    if (st != FC_OK) {
        printf("result FAIL fc_sim_run(%s): %s\n", name, fc_status_name(st));
        return 1;
    }
    for (k = 0; k < SAMPLES; ++k) {
        if (!fc_is_finite(g_torque[k]) || g_torque[k] > cfg.controller.pi.output_limit ||
            g_torque[k] < -cfg.controller.pi.output_limit) {
            printf("result FAIL %s: torque %d out of range\n", name, k);
            return 1;
        }
        printf("T %s %d %08lx\n", name, k, (unsigned long)bits(g_torque[k]));
    }
    printf("checksum %s %08lx\n", name, (unsigned long)checksum(g_torque, SAMPLES));
    return 0;
}

/* the firmware's view: fc_controller alone, fed the measurements recorded above */
static int replay_controller(void)
{
    fc_controller_config_t cfg = scenario(FC_CONTROLLER_NEUROFUZZY).controller;
    fc_status_t st;
    int k, bad = -1;
    {
        STACK_BEGIN();
        st = fc_controller_init(&g_ctrl, &cfg);
        STACK_END("fc_controller_init(neurofuzzy)");
    }
    if (st != FC_OK) {
        printf("result FAIL fc_controller_init: %s\n", fc_status_name(st));
        return 1;
    }
    {
        STACK_BEGIN();
        for (k = 0; k < SAMPLES; ++k)
            if (fc_controller_step(&g_ctrl, g_ref[k], g_measured[k]) != g_torque[k] && bad < 0)
                bad = k;
        STACK_END("fc_controller_step(neurofuzzy)");
    }
    if (bad >= 0) {
        printf("result FAIL the controller alone differs from the closed loop at sample %d\n", bad);
        return 1;
    }
    fc_controller_get_params(&g_ctrl, &g_params);
    {
        STACK_BEGIN();
        st = fc_controller_set_params(&g_ctrl, &g_params);
        STACK_END("fc_controller_set_params");
    }
    if (st != FC_OK) {
        printf("result FAIL fc_controller_set_params: %s\n", fc_status_name(st));
        return 1;
    }
    return 0;
}

#ifdef PROBE_EXPF
/* expf on arguments like those of the run (memberships exp(-d^2), the NNI's exp(2x)),
 * printed so that compare.py can count where the two C libraries differ */
static void probe_expf(void)
{
    uint32_t state = 12345u;
    int i;
    for (i = 0; i < PROBE_EXPF; ++i) {
        float x;
        state = state * 1664525u + 1013904223u;
        x = -20.0f + 25.0f * (float)(state >> 8) / 16777216.0f;
        printf("E %d %08lx %08lx\n", i, (unsigned long)bits(x), (unsigned long)bits(expf(x)));
    }
}
#endif

int main(void)
{
    int bad;
#ifdef PROBE_EXPF
    probe_expf();
#endif
    make_reference();
    printf("closed_loop: %d samples, fc_real_t of %d bytes\n", SAMPLES, fc_real_size());
    bad = run("pi", FC_CONTROLLER_PI);
    bad = bad || run("neurofuzzy", FC_CONTROLLER_NEUROFUZZY);
    bad = bad || replay_controller();
    if (!bad)
        printf("result ok\n");
    return bad;
}
