/*
 * libFuzzer harness: the core's init + step on arbitrary configurations.
 *
 * The input bytes are a list of edits applied to the defaults (fc_sim_default_config),
 * so a field added to the core later starts at its default and the harness keeps
 * compiling; edits reach it anyway through the raw-offset edit below. Each edit sets a
 * named field (a real, an int or one element of an array) to a value chosen for
 * trouble: 0, -0, +-inf, NaN, the largest and smallest reals, denormals, raw bit
 * patterns, powers of two or ten around the default. Then a bounded number of samples
 * runs, through fc_sim (plant + sensor + controller) or through fc_controller alone
 * with fuzzed measurements (garbage from a sensor), with fuzzed reference and load;
 * optionally with self-commissioning and the plausibility checks on, their phases
 * shortened so that a run goes through them.
 *
 * Properties (a violation aborts, which libFuzzer reports as a crash):
 *   - init returns FC_OK or one of the documented error codes (fc_status_name knows it);
 *   - the validator (fc_sim_validate, fc_controller_validate) returns the status of init and,
 *     on an error, names a field with a requirement (fc_field_rule);
 *   - every torque command is finite and |T| <= the configured output_limit;
 *   - fc_sim_reset gives back exactly the first run (same torques, bit for bit; mode M_RERUN);
 *   - no undefined behaviour, no out-of-bounds access (ASan + UBSan, float-cast-overflow).
 *
 * Built by tests/fuzz/Makefile in double and in float (-DFC_USE_FLOAT).
 */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fricomp.h"

#ifdef FC_USE_FLOAT
#define REAL_MAX FLT_MAX
#define REAL_MIN FLT_MIN
#define REAL_TRUE_MIN 1.40129846e-45
#else
#define REAL_MAX DBL_MAX
#define REAL_MIN DBL_MIN
#define REAL_TRUE_MIN 4.9406564584124654e-324
#endif

#define MAX_SAMPLES 32
/* plant sub-steps per input, a stiction model's counted twice (a sub-step that
 * crosses w = 0 costs up to 62 RK4 steps of bisection): keeps an execution near
 * 0.1 ms under the sanitizers, so that 10^7 take hours, not days, on a shared machine.
 * The paper plant (10 sub-steps) still runs 10 samples with stiction and 20 without. */
#define WORK_BUDGET 200

typedef struct {
    const uint8_t *p;
    size_t n;
} reader_t;

static uint8_t take_u8(reader_t *r)
{
    uint8_t v = 0;
    if (r->n) {
        v = *r->p++;
        --r->n;
    }
    return v;
}

static void take_bytes(reader_t *r, void *dst, size_t len)
{
    size_t k = len < r->n ? len : r->n;
    memset(dst, 0, len);
    memcpy(dst, r->p, k);
    r->p += k;
    r->n -= k;
}

/* double -> fc_real_t without the undefined out-of-range conversion to float */
static fc_real_t to_real(double x)
{
    if (isnan(x))
        return (fc_real_t)NAN;
    if (x > REAL_MAX)
        return (fc_real_t)INFINITY;
    if (x < -REAL_MAX)
        return (fc_real_t)-INFINITY;
    return (fc_real_t)x;
}

static fc_real_t decode_real(reader_t *r, fc_real_t cur)
{
    uint8_t tag = take_u8(r);
    int8_t b;
    fc_real_t raw;
    switch (tag % 16) {
    case 0:
        return 0;
    case 1:
        return (fc_real_t)-0.0;
    case 2:
        return (fc_real_t)INFINITY;
    case 3:
        return (fc_real_t)-INFINITY;
    case 4:
        return (fc_real_t)NAN;
    case 5:
        return (fc_real_t)REAL_MAX;
    case 6:
        return (fc_real_t)-REAL_MAX;
    case 7:
        return (fc_real_t)(tag & 16 ? -REAL_TRUE_MIN : REAL_TRUE_MIN);
    case 8:
        return (fc_real_t)(tag & 16 ? -REAL_MIN : REAL_MIN);
    case 9:
        take_bytes(r, &raw, sizeof raw);
        return raw;
    case 10:
        b = (int8_t)take_u8(r);
        return to_real(ldexp((double)cur, b));
    case 11:
        return -cur;
    case 12:
        return (fc_real_t)(int8_t)take_u8(r);
    case 13:
        b = (int8_t)take_u8(r);
        return to_real((tag & 16 ? -1.0 : 1.0) * pow(10.0, b / 4.0));
    case 14:
        return tag & 16 ? (fc_real_t)nextafter((double)cur, INFINITY) : (fc_real_t)nextafter((double)cur, -INFINITY);
    default:
        b = (int8_t)take_u8(r);
        return to_real((double)cur * (1.0 + b / 32.0));
    }
}

static int32_t decode_int(reader_t *r, int32_t cur)
{
    uint8_t tag = take_u8(r);
    int32_t raw;
    switch (tag % 8) {
    case 0:
        return 0;
    case 1:
        return 1;
    case 2:
        return -1;
    case 3:
        return INT32_MAX;
    case 4:
        return INT32_MIN;
    case 5:
        return (int8_t)take_u8(r);
    case 6:
        take_bytes(r, &raw, sizeof raw);
        return raw;
    default: {
        int64_t v = (int64_t)cur + (int8_t)take_u8(r);
        return v > INT32_MAX ? INT32_MAX : (v < INT32_MIN ? INT32_MIN : (int32_t)v);
    }
    }
}

/* ---- the fields an edit can set, by name (raw-offset edits reach the others) ---- */
enum { F_REAL, F_INT };
typedef struct {
    size_t offset;
    int type;
    int count; /* array elements (1 for a scalar) */
} field_t;

/* the field table, several fields a line */
/* clang-format off */
#define SIMR(m) { offsetof(fc_sim_config_t, m), F_REAL, 1 }
#define SIMI(m) { offsetof(fc_sim_config_t, m), F_INT, 1 }
#define SIMRA(m, n) { offsetof(fc_sim_config_t, m), F_REAL, n }
#define SIMIA(m, n) { offsetof(fc_sim_config_t, m), F_INT, n }
#define SIDE(s) SIMR(plant.friction.s.coulomb), SIMR(plant.friction.s.breakaway), \
    SIMR(plant.friction.s.stribeck_velocity), SIMR(plant.friction.s.stribeck_exponent), SIMR(plant.friction.s.viscous)

static const field_t FIELDS[] = {
    SIMR(plant.inertia), SIMR(plant.damping), SIMR(plant.torque_limit), SIMI(plant.substeps),
    SIMR(plant.initial_velocity), SIMI(plant.friction.model), SIDE(positive), SIDE(negative),
    SIMR(plant.friction.stiffness), SIMR(plant.friction.damping), SIMR(plant.friction.dahl_exponent),
    SIMR(plant.friction.tanh_velocity), SIMI(plant.friction.table_size),
    SIMRA(plant.friction.table_velocity, FC_TABLE_MAX), SIMRA(plant.friction.table_torque, FC_TABLE_MAX),
    SIMR(plant.torque_lag), SIMI(plant.delay), SIMI(plant.armature.mode), SIMR(plant.armature.inductance),
    SIMR(plant.armature.resistance), SIMR(plant.armature.torque_constant), SIMR(plant.armature.emf_constant),
    SIMR(plant.armature.voltage_limit), SIMR(plant.armature.current_kp), SIMR(plant.armature.current_ki),
    SIMI(sensor.kind), SIMR(sensor.counts_per_rev), SIMR(sensor.noise_std), SIMI(sensor.seed),
    SIMI(controller.kind), SIMR(controller.period), SIMR(controller.pi.kp), SIMR(controller.pi.ki),
    SIMR(controller.pi.output_limit), SIMI(controller.pi.anti_windup), SIMR(controller.dither),
    SIMI(controller.dither_seed),
    SIMIA(controller.neurofuzzy.nfn.terms, FC_NFN_INPUTS),
    SIMRA(controller.neurofuzzy.nfn.input_scale, FC_NFN_INPUTS), SIMR(controller.neurofuzzy.nfn.output_scale),
    SIMRA(controller.neurofuzzy.nfn.centre, FC_NFN_INPUTS * FC_NFN_MAX_TERMS),
    SIMRA(controller.neurofuzzy.nfn.width, FC_NFN_INPUTS * FC_NFN_MAX_TERMS),
    SIMRA(controller.neurofuzzy.nfn.weight, FC_NFN_MAX_RULES),
    SIMR(controller.neurofuzzy.nfn.rate_weight), SIMR(controller.neurofuzzy.nfn.rate_centre),
    SIMR(controller.neurofuzzy.nfn.rate_width), SIMR(controller.neurofuzzy.nfn.width_floor),
    SIMR(controller.neurofuzzy.nfn.weight_limit), SIMR(controller.neurofuzzy.nfn.centre_limit),
    SIMI(controller.neurofuzzy.nni.hidden), SIMR(controller.neurofuzzy.nni.rate),
    SIMI(controller.neurofuzzy.nni.use_bias), SIMR(controller.neurofuzzy.nni.torque_scale),
    SIMR(controller.neurofuzzy.nni.velocity_scale), SIMR(controller.neurofuzzy.nni.init_range),
    SIMI(controller.neurofuzzy.nni.seed),
    SIMI(controller.neurofuzzy.learn_nfn), SIMI(controller.neurofuzzy.learn_nni),
    SIMR(controller.neurofuzzy.jacobian_min), SIMR(controller.neurofuzzy.jacobian_max),
    SIMR(controller.neurofuzzy.sign_deadband), SIMI(controller.neurofuzzy.sign_at_rest_from_error),
    SIMI(controller.neurofuzzy.error_from_plant),
    SIMI(controller.neurofuzzy.law), SIMR(controller.neurofuzzy.gain), SIMR(controller.neurofuzzy.normalise),
    SIMI(controller.neurofuzzy.commission.enable), SIMR(controller.neurofuzzy.commission.excite_time),
    SIMR(controller.neurofuzzy.commission.excite_amplitude), SIMR(controller.neurofuzzy.commission.excite_hold),
    SIMR(controller.neurofuzzy.commission.excite_dither), SIMR(controller.neurofuzzy.commission.learn_time),
    SIMR(controller.neurofuzzy.commission.floor_fraction), SIMR(controller.neurofuzzy.commission.horizon_time),
    SIMR(controller.neurofuzzy.commission.gain_min), SIMR(controller.neurofuzzy.commission.gain_max),
    SIMR(controller.neurofuzzy.commission.max_gain_uncertainty), SIMR(controller.neurofuzzy.commission.min_torque_std),
    SIMR(controller.neurofuzzy.commission.moving_velocity), SIMR(controller.neurofuzzy.commission.min_moving_fraction),
    SIMR(controller.neurofuzzy.commission.runaway_factor), SIMR(controller.neurofuzzy.commission.runaway_time),
    SIMI(controller.neurofuzzy.plausibility.enable), SIMR(controller.neurofuzzy.plausibility.max_acceleration),
    SIMR(controller.neurofuzzy.plausibility.accel_margin), SIMR(controller.neurofuzzy.plausibility.max_velocity),
    SIMR(controller.neurofuzzy.plausibility.frozen_time), SIMR(controller.neurofuzzy.plausibility.frozen_torque_fraction),
    SIMR(controller.neurofuzzy.plausibility.sign_time), SIMR(controller.neurofuzzy.plausibility.sign_threshold),
    SIMR(controller.neurofuzzy.plausibility.sign_velocity), SIMR(controller.neurofuzzy.plausibility.sign_torque_fraction),
    SIMI(controller.neurofuzzy.plausibility.hold_samples), SIMR(controller.neurofuzzy.plausibility.stand_in_time),
    SIMR(controller.neurofuzzy.plausibility.stall_factor), SIMR(controller.neurofuzzy.plausibility.stall_time),
    SIMR(controller.neurofuzzy.plausibility.residual_factor),
    SIMR(controller.baseline.coulomb_ff.coulomb), SIMI(controller.baseline.coulomb_ff.sign_source),
    SIMR(controller.baseline.coulomb_ff.deadband),
    SIMR(controller.baseline.lugre.coulomb), SIMR(controller.baseline.lugre.breakaway),
    SIMR(controller.baseline.lugre.stribeck_velocity), SIMR(controller.baseline.lugre.stribeck_exponent),
    SIMR(controller.baseline.lugre.stiffness), SIMR(controller.baseline.lugre.damping),
    SIMR(controller.baseline.lugre.viscous), SIMR(controller.baseline.lugre.gain),
    SIMI(controller.baseline.lugre.velocity_source),
    SIMR(controller.baseline.friedland_park.gain), SIMR(controller.baseline.friedland_park.exponent),
    SIMR(controller.baseline.friedland_park.inertia), SIMR(controller.baseline.friedland_park.damping),
    SIMR(controller.baseline.friedland_park.initial_estimate),
    SIMR(controller.baseline.friedland_park.estimate_limit),
    SIMR(controller.baseline.friedland_park.velocity_floor), SIMR(controller.baseline.friedland_park.deadband),
    /* appended, so that the corpus's field indices keep naming the fields they named */
    SIMR(controller.neurofuzzy.rest_gain), SIMI(controller.neurofuzzy.rest_samples),
    SIMR(controller.neurofuzzy.rest_sign_level), SIMR(controller.neurofuzzy.low_speed_velocity),
    SIMR(controller.neurofuzzy.viscous_rate), SIMR(controller.neurofuzzy.viscous_limit),
    SIMR(controller.neurofuzzy.hold_deadband), SIMI(controller.neurofuzzy.reference_direction),
    SIMR(controller.neurofuzzy.tuned_period), SIMR(controller.neurofuzzy.tuned_torque_limit),
    SIMR(controller.neurofuzzy.tuned_latency), SIMR(controller.neurofuzzy.lag_lead),
};
#define NFIELDS (sizeof FIELDS / sizeof FIELDS[0])
/* clang-format on */

/* enum fields are stored as int-sized objects by every compiler the project uses */
typedef char enum_is_int32[sizeof(fc_controller_kind_t) == sizeof(int32_t) ? 1 : -1];

static void apply_edit(reader_t *r, fc_sim_config_t *cfg)
{
    uint8_t op = take_u8(r);
    unsigned char *base = (unsigned char *)cfg;
    if (op >= 0xF0) {
        /* raw edit at any aligned offset of the whole configuration: reaches fields this
         * file does not name (added by later core versions) and mixed-type bit patterns */
        uint16_t off;
        take_bytes(r, &off, sizeof off);
        if (op & 1) {
            size_t o = (off % (sizeof *cfg / sizeof(fc_real_t))) * sizeof(fc_real_t);
            fc_real_t cur, v;
            memcpy(&cur, base + o, sizeof cur);
            v = decode_real(r, cur);
            memcpy(base + o, &v, sizeof v);
        } else {
            size_t o = (off % (sizeof *cfg / sizeof(int32_t))) * sizeof(int32_t);
            int32_t cur, v;
            memcpy(&cur, base + o, sizeof cur);
            v = decode_int(r, cur);
            memcpy(base + o, &v, sizeof v);
        }
        return;
    }
    {
        const field_t *f = &FIELDS[op % NFIELDS];
        size_t o = f->offset;
        if (f->count > 1)
            o += (size_t)(take_u8(r) % f->count) * (f->type == F_REAL ? sizeof(fc_real_t) : sizeof(int32_t));
        if (f->type == F_REAL) {
            fc_real_t cur, v;
            memcpy(&cur, base + o, sizeof cur);
            v = decode_real(r, cur);
            memcpy(base + o, &v, sizeof v);
        } else {
            int32_t cur, v;
            memcpy(&cur, base + o, sizeof cur);
            v = decode_int(r, cur);
            memcpy(base + o, &v, sizeof v);
        }
    }
}

/* a reference, load or measurement signal of n samples */
static void make_signal(reader_t *r, fc_real_t *x, int n, fc_real_t scale)
{
    uint8_t shape = take_u8(r);
    fc_real_t amp = decode_real(r, scale);
    int at = take_u8(r), k;
    for (k = 0; k < n; ++k) {
        switch (shape % 5) {
        case 0:
            x[k] = amp;
            break; /* constant */
        case 1:
            x[k] = k >= at ? amp : 0;
            break; /* step at sample `at` */
        case 2:
            x[k] = ((k / (at + 1)) & 1) ? -amp : amp;
            break; /* square wave */
        case 3:
            x[k] = decode_real(r, amp);
            break; /* sample by sample */
        default:
            x[k] = 0;
            break;
        }
    }
}

static void fail(const char *what, int k, double value)
{
    fprintf(stderr, "core_fuzz: %s at sample %d (value %.17g)\n", what, k, value);
    abort();
}

static void check_status(fc_status_t st)
{
    if (st != FC_OK && (st >= 0 || strcmp(fc_status_name(st), "FC_ERR_UNKNOWN") == 0))
        fail("init returned an undocumented status", -1, (double)st);
}

/* st and field: what the validator returned and reported (called before, not as an argument:
 * the order in which arguments are evaluated is unspecified) */
static void check_validator(fc_status_t init_status, fc_status_t st, const char *field)
{
    if (st != init_status)
        fail("the validator and init returned different statuses", -1, (double)st);
    if (st == FC_OK ? field != NULL : (field == NULL || !*field || !*fc_field_rule(field)))
        fail("the validator's field report is wrong", -1, (double)st);
}

static void check_torque(fc_real_t t, fc_real_t limit, int k)
{
    if (!isfinite(t))
        fail("non-finite torque", k, (double)t);
    if (fabs((double)t) > (double)limit)
        fail("torque beyond output_limit", k, (double)t);
}

/* the modes, from the first byte */
enum {
    M_CONTROLLER_ONLY = 1, /* fc_controller_step with fuzzed measurements instead of fc_sim */
    M_ALL_OUTPUTS = 2,     /* every fc_sim output, the plant sensitivity included */
    M_SET_PARAMS = 4,      /* load edited learned parameters before the run */
    M_MIDWAY = 8,          /* freeze learning, clear faults and restart half-way */
    M_LOAD = 16,           /* a load torque signal */
    M_RERUN = 32,          /* fc_sim_reset and run again: must give the same torques */
    M_COMMISSION = 64,     /* self-commissioning and plausibility checks on, with phases short
                              enough to pass through within the run */
    M_RECOMMENDED = 128    /* the controller starts from fc_controller_recommended_config (the
                              default a user gets: hybrid law, rest teaching, viscous feedforward)
                              instead of the paper's, whatever the kind byte says */
};

static void edit_params(reader_t *r, fc_controller_t *c)
{
    fc_nfc_params_t p;
    int k, edits = take_u8(r) % 8;
    if (fc_controller_get_params(c, &p) != FC_OK)
        return;
    for (k = 0; k < edits; ++k) {
        uint16_t off;
        size_t o;
        take_bytes(r, &off, sizeof off);
        if (off & 1) {
            fc_real_t cur, v;
            o = ((size_t)(off >> 1) % (sizeof p / sizeof(fc_real_t))) * sizeof(fc_real_t);
            memcpy(&cur, (unsigned char *)&p + o, sizeof cur);
            v = decode_real(r, cur);
            memcpy((unsigned char *)&p + o, &v, sizeof v);
        } else {
            int32_t cur, v;
            o = ((size_t)(off >> 1) % (sizeof p / sizeof(int32_t))) * sizeof(int32_t);
            memcpy(&cur, (unsigned char *)&p + o, sizeof cur);
            v = decode_int(r, cur);
            memcpy((unsigned char *)&p + o, &v, sizeof v);
        }
    }
    {
        fc_status_t st = fc_controller_set_params(c, &p);
        if (st != FC_OK && st != FC_ERR_PARAMS)
            fail("set_params returned an unexpected status", -1, (double)st);
    }
}

static fc_sim_t g_sim; /* 5-10 KB each: static, not on the fuzzer's stack */
static fc_controller_t g_ctrl;
static fc_plant_t g_truth;

static void run_sim(reader_t *r, const fc_sim_config_t *cfg, int mode, int n, const fc_real_t *ref,
                    const fc_real_t *load)
{
    static fc_real_t torque[2][MAX_SAMPLES], buf[9][MAX_SAMPLES];
    static uint32_t faults[MAX_SAMPLES];
    fc_sim_outputs_t out;
    int pass, k, half = n / 2, params_loaded = 0;
    fc_status_t st = fc_sim_init(&g_sim, cfg);
    const char *field = "unset";
    fc_status_t vst;
    check_status(st);
    vst = fc_sim_validate(cfg, &field);
    check_validator(st, vst, field);
    if (st != FC_OK)
        return;
    if (mode & M_SET_PARAMS) {
        edit_params(r, &g_sim.controller);
        params_loaded = 1;
    }
    for (pass = 0; pass < 2; ++pass) {
        memset(&out, 0, sizeof out);
        out.torque = torque[pass];
        if (mode & M_ALL_OUTPUTS) {
            out.velocity = buf[0];
            out.measured = buf[1];
            out.position = buf[2];
            out.t1 = buf[3];
            out.t2 = buf[4];
            out.friction = buf[5];
            out.nni_output = buf[6];
            out.jacobian = buf[7];
            out.true_jacobian = buf[8];
            out.faults = faults;
        }
        if (mode & M_MIDWAY) {
            if (fc_sim_run(&g_sim, half, ref, load, &out) != FC_OK)
                fail("fc_sim_run failed", 0, 0);
            fc_controller_set_learning(&g_sim.controller, 0, 1);
            fc_controller_clear_faults(&g_sim.controller);
            fc_sim_restart(&g_sim);
            out.torque = torque[pass] + half; /* the other outputs are overwritten: only T is compared */
            if (fc_sim_run(&g_sim, n - half, ref + half, load ? load + half : NULL, &out) != FC_OK)
                fail("fc_sim_run failed", half, 0);
            fc_controller_set_learning(&g_sim.controller, cfg->controller.neurofuzzy.learn_nfn,
                                       cfg->controller.neurofuzzy.learn_nni);
        } else if (fc_sim_run(&g_sim, n, ref, load, &out) != FC_OK) {
            fail("fc_sim_run failed", 0, 0);
        }
        for (k = 0; k < n; ++k)
            check_torque(torque[pass][k], cfg->controller.pi.output_limit, k);
        if (params_loaded || !(mode & M_RERUN))
            return; /* a reset goes back to the configured parameters, not the loaded ones */
        fc_sim_reset(&g_sim);
    }
    if (memcmp(torque[0], torque[1], (size_t)n * sizeof torque[0][0]) != 0) {
        for (k = 0; k < n && torque[0][k] == torque[1][k]; ++k)
            ;
        fail("fc_sim_reset did not reproduce the first run", k, (double)torque[1][k]);
    }
}

static void run_controller(reader_t *r, const fc_sim_config_t *cfg, int mode, int n, const fc_real_t *ref)
{
    static fc_real_t meas[MAX_SAMPLES], ext[MAX_SAMPLES];
    const fc_plant_t *truth = NULL;
    int k;
    fc_status_t st = fc_controller_init(&g_ctrl, &cfg->controller);
    const char *field = "unset";
    fc_status_t vst;
    check_status(st);
    vst = fc_controller_validate(&cfg->controller, &field);
    check_validator(st, vst, field);
    if (st != FC_OK)
        return;
    if (fc_plant_init(&g_truth, &cfg->plant) == FC_OK)
        truth = &g_truth; /* the oracle's feed-forward: the friction of a plant at rest */
    if (mode & M_SET_PARAMS)
        edit_params(r, &g_ctrl);
    make_signal(r, meas, n, 1);
    make_signal(r, ext, n, 1); /* read last: the inputs before it keep their meaning */
    for (k = 0; k < n; ++k) {
        fc_real_t t;
        if ((mode & M_MIDWAY) && k == n / 2) {
            fc_controller_set_learning(&g_ctrl, 1, 0);
            fc_controller_restart(&g_ctrl);
        }
        if (truth) /* the oracle's feed-forward as fc_sim computes it; an outer torque on top */
            t = fc_controller_step_ff(
                &g_ctrl, ref[k], meas[k],
                fc_plant_oracle_friction(truth, fc_controller_pi_preview(&g_ctrl, ref[k], meas[k])), ext[k]);
        else if (k & 1) /* fuzzed feed-forward and outer torque (NaN, huge, ...) */
            t = fc_controller_step_ff(&g_ctrl, ref[k], meas[k], ext[k], k % 3 ? 0 : ext[k]);
        else /* no feed-forward: an oracle is refused (0 N·m), the other kinds step as usual */
            t = fc_controller_step(&g_ctrl, ref[k], meas[k]);
        check_torque(t, cfg->controller.pi.output_limit, k);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static fc_real_t ref[MAX_SAMPLES], load[MAX_SAMPLES];
    reader_t r;
    fc_sim_config_t cfg = fc_sim_default_config();
    int mode, n, edits, k, substeps, cost;
    r.p = data;
    r.n = size;
    mode = take_u8(&r);
    n = 1 + take_u8(&r) % MAX_SAMPLES;
    edits = take_u8(&r) % 32;
    /* the fuzzer's cheap way to the neuro-fuzzy controller and a friction model */
    cfg.controller.kind = (fc_controller_kind_t)(take_u8(&r) % 6);
    cfg.plant.friction.model = (fc_friction_model_t)(take_u8(&r) % 8);
    if (mode & M_RECOMMENDED)
        cfg.controller = fc_controller_recommended_config(1u + mode);
    if (mode & M_COMMISSION) {
        cfg.controller.neurofuzzy.commission.enable = 1;
        cfg.controller.neurofuzzy.commission.excite_time = (fc_real_t)0.03;
        cfg.controller.neurofuzzy.commission.excite_hold = (fc_real_t)0.005;
        cfg.controller.neurofuzzy.commission.horizon_time = (fc_real_t)0.005;
        cfg.controller.neurofuzzy.commission.learn_time = (fc_real_t)0.01;
        cfg.controller.neurofuzzy.commission.runaway_time = (fc_real_t)0.005;
        cfg.controller.neurofuzzy.plausibility.enable = 1;
        cfg.controller.neurofuzzy.plausibility.frozen_time = (fc_real_t)0.005;
        cfg.controller.neurofuzzy.plausibility.sign_time = (fc_real_t)0.005;
    }
    for (k = 0; k < edits; ++k)
        apply_edit(&r, &cfg);
    substeps =
        cfg.plant.substeps < 1 ? 1 : (cfg.plant.substeps > FC_MAX_SUBSTEPS ? FC_MAX_SUBSTEPS : cfg.plant.substeps);
    {
        /* the plant raises its own sub-steps for stiff bristles and fast lags (and more
         * while sliding): budget from what it will really take, or one stiff input runs
         * for seconds (a libFuzzer timeout, not a finding) */
        static fc_plant_t probe;
        if (fc_plant_init(&probe, &cfg.plant) == FC_OK && cfg.controller.period > 0) {
            double dt = (double)cfg.controller.period;
            double need = (double)probe.stiff_rate * dt;
            if (probe.stiff_rate_per_speed > 0 || !(need < (double)FC_MAX_SUBSTEPS))
                need = FC_MAX_SUBSTEPS;
            if (cfg.plant.torque_lag > 0) {
                double lag = 4.0 * dt / (double)cfg.plant.torque_lag;
                need = lag > need ? (lag < FC_MAX_SUBSTEPS ? lag : FC_MAX_SUBSTEPS) : need;
            }
            if (need > substeps)
                substeps = (int)need + 1 > FC_MAX_SUBSTEPS ? FC_MAX_SUBSTEPS : (int)need + 1;
        }
    }
    cost = substeps * (mode & M_ALL_OUTPUTS ? 3 : 1) * (mode & M_RERUN ? 2 : 1) *
           (fc_friction_has_stiction(&cfg.plant.friction) ? 2 : 1);
    if (!(mode & M_CONTROLLER_ONLY) && n * cost > WORK_BUDGET)
        n = WORK_BUDGET / cost > 0 ? WORK_BUDGET / cost : 1;
    make_signal(&r, ref, n, 1);
    if (mode & M_LOAD)
        make_signal(&r, load, n, (fc_real_t)0.1);
    if (mode & M_CONTROLLER_ONLY)
        run_controller(&r, &cfg, mode, n, ref);
    else
        run_sim(&r, &cfg, mode, n, ref, mode & M_LOAD ? load : NULL);
    return 0;
}
