/*
 * Self-commissioning and plausibility (fc_commission.h) on a plant written here,
 * independently of fc_plant.c: J dw/dt = T_a - B w - friction - load, with a
 * first-order actuator lag on the command, an integer delay of whole periods,
 * Stribeck friction with stiction (stick-slip handled by a zero-crossing rule),
 * and an ideal or an encoder measurement (quantised position differentiated over
 * the period) with Gaussian noise. Semi-implicit Euler with 20 sub-steps.
 *
 * Run with an argument "survey" it prints the identification over a grid of the
 * issue-7 family instead of testing (for docs/commissioning.md).
 */
#include <stdlib.h>
#include <string.h>

#include "check.h"

#ifdef FC_USE_FLOAT
#define VARIANT "float"
#else
#define VARIANT "double"
#endif

typedef struct {
    double j, b, fc, fs, ws, load, tau, limit, cpr, noise, sign;
    double load_step, load_step_time, t, asym; /* a load step at load_step_time; negative-side friction x asym */
    int delay;
    int stuck_sensor;
    /* state */
    double w, theta, ta, queue[4];
    long long last_count;
    fc_rng_t rng;
} test_plant_t;

static void plant_init(test_plant_t *p, double j, double b, double fc, double fs)
{
    memset(p, 0, sizeof *p);
    p->j = j;
    p->b = b;
    p->fc = fc;
    p->fs = fs;
    p->ws = 0.05;
    p->limit = 10;
    p->sign = 1;
    fc_rng_seed(&p->rng, 99);
}

static double plant_friction(const test_plant_t *p, double w)
{
    double s = w > 0 ? 1 : -1, k = w < 0 && p->asym > 0 ? p->asym : 1;
    return s * k * (p->fc + (p->fs - p->fc) * exp(-(w / p->ws) * (w / p->ws)));
}

/* one control period with command u */
static void plant_step(test_plant_t *p, double u, double ts)
{
    const int sub = 20;
    double h = ts / sub, cmd;
    int i;
    u = u > p->limit ? p->limit : (u < -p->limit ? -p->limit : u);
    /* delay: the command of period k acts from period k + delay */
    for (i = 3; i > 0; --i)
        p->queue[i] = p->queue[i - 1];
    p->queue[0] = u;
    cmd = p->sign * p->queue[p->delay];
    p->t += ts;
    for (i = 0; i < sub; ++i) {
        double drive, wn, fs = p->fs * (p->asym > 0 && p->w <= 0 ? p->asym : 1);
        p->ta = p->tau > 0 ? p->ta + (cmd - p->ta) * (1 - exp(-h / p->tau)) : cmd;
        drive = p->ta - p->load - (p->load_step_time > 0 && p->t >= p->load_step_time ? p->load_step : 0);
        if (p->w == 0 && fabs(drive) <= fs) {
            continue; /* stuck */
        }
        {
            double f = p->w == 0 ? (drive > 0 ? p->fs : -fs) : plant_friction(p, p->w);
            wn = (p->j * p->w + h * (drive - f)) / (p->j + h * p->b);
        }
        if (p->w != 0 && (wn > 0) != (p->w > 0) && fabs(drive) <= fs)
            wn = 0; /* crossed zero and the drive cannot break away: stick */
        p->theta += 0.5 * (p->w + wn) * h;
        p->w = wn;
    }
}

static double plant_measure(test_plant_t *p, double ts)
{
    double y;
    if (p->stuck_sensor)
        return 0;
    if (p->cpr > 0) {
        long long c = (long long)floor(p->theta * p->cpr / 6.283185307179586);
        y = (double)(c - p->last_count) * 6.283185307179586 / (p->cpr * ts);
        p->last_count = c;
    } else
        y = p->w;
    if (p->noise > 0)
        y += p->noise * (double)fc_rng_normal(&p->rng);
    return y;
}

static fc_controller_config_t nf_config(void)
{
    fc_controller_config_t cc = fc_controller_default_config();
    cc.kind = FC_CONTROLLER_NEUROFUZZY;
    cc.neurofuzzy.sign_at_rest_from_error = 1;
    cc.neurofuzzy.sign_deadband = (fc_real_t)0.005;
    cc.neurofuzzy.commission.enable = 1;
    cc.neurofuzzy.plausibility.enable = 1;
    return cc;
}

/* runs n samples of reference r(t) = amplitude sin(2 pi 0.25 t) on plant p */
static void run(fc_controller_t *c, test_plant_t *p, long n, double amplitude, double ts)
{
    long k;
    for (k = 0; k < n; ++k) {
        double y = plant_measure(p, ts);
        double r = amplitude * sin(6.283185307179586 * 0.25 * (double)k * ts);
        double u = (double)fc_controller_step(c, (fc_real_t)r, (fc_real_t)y);
        plant_step(p, u, ts);
    }
}

static const double TS = 0.001;
static const double PJ = 0.0143, PB = 0.9385;

static void test_config_validation(void)
{
    fc_controller_t c;
    fc_controller_config_t cc = nf_config();
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    cc.neurofuzzy.commission.excite_time = 0;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_LIMIT);
    cc = nf_config();
    cc.neurofuzzy.commission.gain_max = cc.neurofuzzy.commission.gain_min;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_LIMIT);
    cc = nf_config();
    cc.neurofuzzy.commission.excite_dither = NAN;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_NONFINITE);
    cc = nf_config();
    cc.neurofuzzy.commission.min_moving_fraction = (fc_real_t)1.5;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_LIMIT);
    cc = nf_config();
    cc.neurofuzzy.commission.enable = 2;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_LIMIT);
    cc = nf_config();
    cc.neurofuzzy.plausibility.max_acceleration = 0;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_LIMIT);
    cc = nf_config();
    cc.neurofuzzy.plausibility.max_velocity = NAN;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_NONFINITE);
    cc = nf_config();
    cc.neurofuzzy.plausibility.sign_threshold = -1;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_LIMIT);
    cc = nf_config();
    cc.neurofuzzy.plausibility.hold_samples = -1;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_ERR_LIMIT);
    /* times over a tiny period: counts saturate instead of overflowing (a fuzz finding, UBSan) */
    cc = nf_config();
    cc.period = (fc_real_t)1e-30;
    cc.neurofuzzy.commission.excite_time = (fc_real_t)1e6;
    cc.neurofuzzy.commission.learn_time = (fc_real_t)1e6;
    cc.neurofuzzy.plausibility.frozen_time = (fc_real_t)1e6;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    {
        int k;
        for (k = 0; k < 100; ++k)
            CHECK(isfinite((double)fc_controller_step(&c, 0, (fc_real_t)0.5)));
        CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
        CHECK(isfinite((double)fc_controller_commission_time_left(&c)));
        CHECK(fc_controller_commission_progress(&c) >= 0 && fc_controller_commission_progress(&c) < 1);
    }
    /* defaults: the paper path has neither */
    cc = fc_controller_default_config();
    CHECK(cc.neurofuzzy.commission.enable == 0);
    CHECK(cc.neurofuzzy.plausibility.enable == 0);
    cc.kind = FC_CONTROLLER_NEUROFUZZY;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    CHECK(fc_controller_phase(&c) == FC_PHASE_NONE);
    CHECK(fc_controller_commission_progress(&c) == 0);
    CHECK(isnan(fc_controller_identified_gain(&c)));
    cc.kind = FC_CONTROLLER_PI;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    CHECK(fc_controller_phase(&c) == FC_PHASE_NONE);
    CHECK(fc_controller_identification(&c) == NULL);
    CHECK_STATUS(fc_controller_recommission(&c), FC_ERR_CONTROLLER);
    CHECK_STATUS(fc_controller_recommission(NULL), FC_ERR_NULL);
    CHECK(strcmp(fc_phase_name(FC_PHASE_FAILED), "FC_PHASE_FAILED") == 0);
    CHECK(strcmp(fc_commission_reason_name(FC_COMMISSION_NOT_MOVING), "FC_COMMISSION_NOT_MOVING") == 0);
}

/* The paper plant: the phases in order, at the documented times, and the gain near the truth. */
static void test_phases_paper_plant(void)
{
    static fc_controller_t c;
    test_plant_t p;
    fc_controller_config_t cc = nf_config();
    const fc_identification_t *id;
    double a = exp(-PB * TS / PJ), truth = (1 - a) / PB; /* dw(k+1)/dT(k), ZOH */
    long k, excite = 10000;
    int saw_t2_excite = 0;
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
    CHECK_NEAR(fc_controller_commission_time_left(&c), 30.0, 1e-3);
    for (k = 0; k < excite - 1; ++k) {
        double y = plant_measure(&p, TS);
        /* a reference the controller must ignore while it excites */
        double u = (double)fc_controller_step(&c, (fc_real_t)100.0, (fc_real_t)y);
        if (fc_controller_t2(&c) != 0)
            saw_t2_excite = 1;
        plant_step(&p, u, TS);
    }
    CHECK(saw_t2_excite == 0);
    CHECK(fabs(p.w) < 5); /* it tracked its own levels, not 100 rad/s */
    CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
    CHECK_NEAR(fc_controller_commission_progress(&c), (double)(excite - 1) / 30000.0, 1e-6);
    run(&c, &p, 1, 1.0, TS);
    CHECK(fc_controller_phase(&c) == FC_PHASE_LEARN);
    CHECK(fc_controller_commission_reason(&c) == FC_COMMISSION_OK);
    CHECK((fc_controller_faults(&c) & FC_FAULT_IDENTIFICATION) == 0);
    id = fc_controller_identification(&c);
    CHECK(id->valid == 1);
    CHECK(id->peak_lag == 1);
    CHECK(fabs(id->gain / truth - 1) < 0.25);
    CHECK(id->horizon_gain > id->gain);
    CHECK(id->nni_jacobian > 0);
    CHECK_NEAR(fc_controller_jacobian_floor(&c), 0.8 * id->gain, 1e-6);
    CHECK_NEAR(fc_controller_commission_time_left(&c), 20.0, 1e-3);
    run(&c, &p, 20000, 1.0, TS);
    CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
    CHECK(fc_controller_commission_progress(&c) == 1);
    CHECK(fc_controller_commission_time_left(&c) == 0);
    /* normal operation raised no plausibility flag */
    CHECK((fc_controller_faults(&c) & ~(uint32_t)FC_FAULT_SATURATED) == 0);
    /* restart keeps the phase, the identification and the floor */
    {
        fc_real_t floor = fc_controller_jacobian_floor(&c), gain = fc_controller_identified_gain(&c);
        fc_controller_restart(&c);
        CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
        CHECK(fc_controller_jacobian_floor(&c) == floor);
        CHECK(fc_controller_identified_gain(&c) == gain);
    }
    /* recommission starts over with the weights kept */
    {
        fc_nfc_params_t before, after;
        fc_controller_get_params(&c, &before);
        CHECK_STATUS(fc_controller_recommission(&c), FC_OK);
        fc_controller_get_params(&c, &after);
        CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
        CHECK(isnan(fc_controller_identified_gain(&c)));
        CHECK(fc_controller_jacobian_floor(&c) == -INFINITY);
        CHECK(memcmp(before.weight, after.weight, sizeof before.weight) == 0);
        /* loading parameters skips it */
        CHECK_STATUS(fc_controller_set_params(&c, &before), FC_OK);
        CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
    }
    /* reset: untrained again, so it commissions again */
    fc_controller_reset(&c);
    CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
    CHECK(fc_controller_faults(&c) == 0);
}

/* restart during the excitation starts the excitation over */
static void test_restart_in_excitation(void)
{
    static fc_controller_t c;
    test_plant_t p;
    fc_controller_config_t cc = nf_config();
    plant_init(&p, PJ, PB, 0.3, 0.5);
    fc_controller_init(&c, &cc);
    run(&c, &p, 3000, 1.0, TS);
    CHECK_NEAR(fc_controller_commission_time_left(&c), 27.0, 1e-3);
    fc_controller_restart(&c);
    CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
    CHECK_NEAR(fc_controller_commission_time_left(&c), 30.0, 1e-3);
}

/* Runs the untrained controller on p at period ts, reference 0, until the excitation ends or
 * n samples; returns the samples stepped. */
static long excite(fc_controller_t *c, test_plant_t *p, long n, double ts)
{
    long k;
    for (k = 0; k < n && fc_controller_phase(c) == FC_PHASE_EXCITE; ++k) {
        double y = plant_measure(p, ts);
        double u = (double)fc_controller_step(c, 0, (fc_real_t)y);
        plant_step(p, u, ts);
    }
    return k;
}

/* A fresh controller of cc on the paper plant with J x jf, a 2 ms lag and `delay` periods of delay, run
 * through its excitation at period ts; returns the samples stepped. */
static long excite_lagged(fc_controller_t *c, const fc_controller_config_t *cc, double jf, int delay, double ts)
{
    test_plant_t p;
    plant_init(&p, jf * PJ, PB, 0.3, 0.5);
    p.tau = 0.002;
    p.delay = delay;
    CHECK_STATUS(fc_controller_init(c, cc), FC_OK);
    return excite(c, &p, 5000, ts);
}

/* At 50 Hz with a period of delay the configured PI (Kp = 4) oscillates beyond the run-away
 * speed in both directions under the excitation: the excitation starts again, gains a step
 * lower each time (the PI's integral and the NNI started over), until the loop holds; then it
 * identifies as on any plant. With the retune off it fails as before, at once. */
static void test_oscillating_runaway_is_retried(void)
{
    static fc_controller_t c;
    fc_controller_config_t cc = nf_config();
    const double ts = 0.02, step = 0.7071067811865476;
    const fc_identification_t *id;
    long k;
    cc.period = (fc_real_t)ts;
    k = excite_lagged(&c, &cc, 1, 1, ts);
    id = fc_controller_identification(&c);
    CHECK(fc_controller_phase(&c) == FC_PHASE_LEARN);
    CHECK(fc_controller_commission_reason(&c) == FC_COMMISSION_OK);
    CHECK(id->retries >= 1 && id->retries <= 4);
    /* each retry one step, the final retune perhaps more; never below 1/4 */
    CHECK(id->pi_scale <= pow(step, id->retries) * (1 + 1e-6) && id->pi_scale >= 0.249);
    CHECK_NEAR(c.pi.cfg.kp, cc.pi.kp * id->pi_scale, 1e-6);
    CHECK_NEAR(c.pi.cfg.ki, cc.pi.ki * id->pi_scale, 1e-6);
    /* each failed attempt is given up once the oscillation holds (0.2-0.3 s here, not the first second
     * of banging between the torque limits it took before); the last one takes the whole excitation */
    CHECK(k * ts > 10 && k * ts < 10 + 0.5 * id->retries);
    CHECK(id->gain > 0 && id->peak_lag >= 2); /* the delay seen: at least FC_ARX_TORQUE_LAGS samples examined */
    CHECK(id->horizon == FC_ARX_TORQUE_LAGS);
    /* the answer comes a period late: 2 samples to half the peak, the pace it sets (tuned_latency) recorded */
    CHECK_NEAR(id->latency, 2 * ts, 1e-6);
    CHECK(c.nfc.latency == id->latency);
    /* reset starts over with the configured gains */
    fc_controller_reset(&c);
    CHECK(c.pi.cfg.kp == cc.pi.kp && fc_controller_identification(&c)->retries == 0);
    /* the retune off: no retry, RUNAWAY within the first two seconds, the configured PI */
    cc.neurofuzzy.commission.retune_radius = 0;
    k = excite_lagged(&c, &cc, 1, 1, ts);
    id = fc_controller_identification(&c);
    CHECK(fc_controller_phase(&c) == FC_PHASE_FAILED);
    CHECK(fc_controller_commission_reason(&c) == FC_COMMISSION_RUNAWAY);
    CHECK(id->retries == 0 && k * ts < 2);
    CHECK((fc_controller_faults(&c) & FC_FAULT_IDENTIFICATION) != 0 && c.pi.cfg.kp == cc.pi.kp);
    /* too light for even 1/4 of the gains: four retries, then RUNAWAY and the configured PI */
    cc.neurofuzzy.commission.retune_radius = (fc_real_t)0.97;
    k = excite_lagged(&c, &cc, 0.2, 2, ts);
    id = fc_controller_identification(&c);
    CHECK(fc_controller_phase(&c) == FC_PHASE_FAILED);
    CHECK(fc_controller_commission_reason(&c) == FC_COMMISSION_RUNAWAY);
    CHECK(id->retries == 4 && id->pi_scale == 1 && c.pi.cfg.kp == cc.pi.kp);
    CHECK(k * ts < 5 * 0.5);
}

/* Runs the untrained controller on p, reference 0, through its excitation (at most n samples); counts the samples
 * the command sat at the torque limit. */
static long excite_saturated(fc_controller_t *c, test_plant_t *p, long n, long *saturated)
{
    long k;
    const double limit = (double)c->cfg.pi.output_limit;
    *saturated = 0;
    for (k = 0; k < n && fc_controller_phase(c) == FC_PHASE_EXCITE; ++k) {
        double y = plant_measure(p, TS);
        double u = (double)fc_controller_step(c, 0, (fc_real_t)y);
        *saturated += fabs(u) >= limit * (1 - 1e-9);
        plant_step(p, u, TS);
    }
    return k;
}

/* The PI's output banging between the torque limits within the run-away speed (a shaft so light that Kp Ts / J
 * > 2) restarts the excitation a step lower after two retune windows of it (tests/test_plant_audit.py has a plant
 * on which the fit does not see it; on this one the retune does): either way it is calmed within a second. A loop
 * that saturates one way, then the other, only at the excitation's level changes (a heavy shaft under a small torque
 * limit), or under a dither larger than a small torque limit (T1 itself does not change limit), keeps its gains. */
static void test_banging_loop_is_retried(void)
{
    static fc_controller_t c;
    test_plant_t p;
    fc_controller_config_t cc = nf_config();
    const fc_identification_t *id;
    long k, saturated;
    plant_init(&p, 0.1 * PJ, PB, 0.3, 0.5);
    p.noise = 0.002;
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    k = excite_saturated(&c, &p, 12000, &saturated);
    id = fc_controller_identification(&c);
    CHECK(fc_controller_phase(&c) == FC_PHASE_LEARN && id->pi_scale < 1);
    CHECK(saturated < 1000 && k * TS <= 10 + 0.6 * id->retries);
    /* the heavy shaft under a 2 N·m limit: saturated at the level changes, both ways, no retry */
    cc.pi.output_limit = 2;
    plant_init(&p, 3 * PJ, PB, 0.3, 0.5);
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    k = excite_saturated(&c, &p, 12000, &saturated);
    CHECK(saturated > 250 && k == 10000);
    CHECK(fc_controller_phase(&c) == FC_PHASE_LEARN && fc_controller_identification(&c)->retries == 0);
    /* the dither (1 N·m) swings a saturated command across a 0.4 N·m limit at random: T1 does not, no retry */
    cc.pi.output_limit = (fc_real_t)0.4;
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    k = excite_saturated(&c, &p, 12000, &saturated);
    CHECK(saturated > 5000 && k == 10000);
    CHECK(fc_controller_commission_reason(&c) == FC_COMMISSION_NOT_MOVING);
    CHECK(fc_controller_identification(&c)->retries == 0);
}

/* A reading frozen during the excitation (a stuck encoder, a frozen bus frame, at a non-zero speed): the
 * excitation stops once it has lasted FC_COMMISSION_FROZEN_FACTOR x frozen_time with the command moving, FAILED
 * with IMPLAUSIBLE. Before, it went on driving the motor blind to the end of its 10 s and then failed RUNAWAY
 * (most samples unusable), or NONFINITE when the freeze came late. A healthy excitation is not stopped. */
static void test_frozen_measurement_stops_the_excitation(void)
{
    static fc_controller_t c;
    fc_controller_config_t cc = nf_config();
    const double ts = 0.001, freeze[2] = {2.0, 7.5}, value[2] = {0.3, -1.0};
    int i;
    for (i = 0; i < 2; ++i) {
        test_plant_t p;
        long k;
        plant_init(&p, PJ, PB, 0.3, 0.5);
        CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
        for (k = 0; k < 12000 && fc_controller_phase(&c) == FC_PHASE_EXCITE; ++k) {
            double y = plant_measure(&p, ts);
            double u = (double)fc_controller_step(&c, 0, (fc_real_t)(k * ts >= freeze[i] ? value[i] : y));
            plant_step(&p, u, ts);
        }
        CHECK(fc_controller_phase(&c) == FC_PHASE_FAILED);
        CHECK(fc_controller_commission_reason(&c) == FC_COMMISSION_IMPLAUSIBLE);
        CHECK((fc_controller_faults(&c) & FC_FAULT_FROZEN_MEASUREMENT) != 0);
        CHECK((fc_controller_faults(&c) & FC_FAULT_IDENTIFICATION) != 0);
        /* 0.5 s of freeze (10 x 50 ms), counted from the first sample the command had moved enough */
        CHECK(k * ts > freeze[i] + 0.5 && k * ts < freeze[i] + 0.8);
        CHECK(c.pi.cfg.kp == cc.pi.kp); /* an untrusted model retunes nothing */
    }
    /* the same plant, nothing frozen: the whole excitation, then LEARN */
    {
        test_plant_t p;
        long k;
        plant_init(&p, PJ, PB, 0.3, 0.5);
        CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
        k = excite(&c, &p, 12000, ts);
        CHECK(fc_controller_phase(&c) == FC_PHASE_LEARN && k == 10000);
        CHECK((fc_controller_faults(&c) & FC_FAULT_FROZEN_MEASUREMENT) == 0);
        /* an excitation too short to fit (10 samples, no residual yet) is NO_EXCITATION, not NONFINITE */
        cc.neurofuzzy.commission.excite_time = (fc_real_t)0.01;
        plant_init(&p, PJ, PB, 0.3, 0.5);
        CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
        k = excite(&c, &p, 100, ts);
        CHECK(fc_controller_phase(&c) == FC_PHASE_FAILED && k == 10);
        CHECK(fc_controller_commission_reason(&c) == FC_COMMISSION_NO_EXCITATION);
    }
}

static long g_excited; /* samples the last commission() excited for */

static int commission(test_plant_t *p, fc_controller_config_t cc, fc_commission_reason_t *reason)
{
    static fc_controller_t c;
    long k;
    if (fc_controller_init(&c, &cc) != FC_OK)
        return -1;
    for (k = 0; k < 10000 && fc_controller_phase(&c) == FC_PHASE_EXCITE; ++k) {
        double y = plant_measure(p, TS);
        double u = (double)fc_controller_step(&c, 0, (fc_real_t)y);
        plant_step(p, u, TS);
    }
    g_excited = k;
    *reason = fc_controller_commission_reason(&c);
    if (fc_controller_phase(&c) == FC_PHASE_FAILED) {
        /* a failed controller is a PI: T2 = 0 and the fault is set, for good */
        int ok = (fc_controller_faults(&c) & FC_FAULT_IDENTIFICATION) != 0;
        for (k = 0; k < 2000; ++k) {
            double y = plant_measure(p, TS);
            double u = (double)fc_controller_step(&c, (fc_real_t)sin((double)k * 0.00157), (fc_real_t)y);
            if (fc_controller_t2(&c) != 0 || fc_controller_phase(&c) != FC_PHASE_FAILED)
                ok = 0;
            plant_step(p, u, TS);
        }
        return ok ? 0 : -2;
    }
    return fc_controller_phase(&c) == FC_PHASE_LEARN ? 1 : -3;
}

/* Plants whose gain cannot be identified end in PI with the named reason. */
static void test_unidentifiable(void)
{
    test_plant_t p;
    fc_controller_config_t cc = nf_config();
    fc_commission_reason_t r;
    /* torque sign inverted: runs away at once */
    plant_init(&p, PJ, PB, 0.3, 0.5);
    p.sign = -1;
    CHECK(commission(&p, cc, &r) == 0);
    CHECK(r == FC_COMMISSION_RUNAWAY);
    CHECK(g_excited < 1000); /* stopped within the first second: one way only, no retry */
    /* inverted with a torque limit too small to run away: the fitted sign says it */
    plant_init(&p, PJ, PB, 0.03, 0.05);
    p.sign = -1;
    cc.pi.output_limit = (fc_real_t)1.0;
    CHECK(commission(&p, cc, &r) == 0);
    CHECK(r == FC_COMMISSION_GAIN_SIGN);
    CHECK(g_excited <= 2000); /* the early sign check, not the end of the excitation */
    /* torque limit below breakaway: never moves */
    cc = nf_config();
    cc.pi.output_limit = (fc_real_t)0.4;
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK(commission(&p, cc, &r) == 0);
    CHECK(r == FC_COMMISSION_NOT_MOVING);
    /* sensor stuck at 0 */
    cc = nf_config();
    plant_init(&p, PJ, PB, 0.3, 0.5);
    p.stuck_sensor = 1;
    CHECK(commission(&p, cc, &r) == 0);
    CHECK(r == FC_COMMISSION_NOT_MOVING);
    /* zero excitation */
    cc.neurofuzzy.commission.excite_amplitude = 0;
    cc.neurofuzzy.commission.excite_dither = 0;
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK(commission(&p, cc, &r) == 0);
    CHECK(r == FC_COMMISSION_NO_EXCITATION);
    /* a gain outside the configured bounds */
    cc = nf_config();
    cc.neurofuzzy.commission.gain_min = 50;
    cc.neurofuzzy.commission.gain_max = 100;
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK(commission(&p, cc, &r) == 0);
    CHECK(r == FC_COMMISSION_GAIN_RANGE);
}

/* One member of the issue-7 family; returns commission()'s code and the identification. */
static int family_member(double jf, double bf, double ff, double tau, int delay, double cpr, double noise, double load,
                         fc_identification_t *out, fc_commission_reason_t *reason)
{
    static fc_controller_t c;
    test_plant_t p;
    fc_controller_config_t cc = nf_config();
    long k;
    plant_init(&p, PJ * jf, PB * bf, 0.3 * ff, 0.5 * ff);
    p.tau = tau;
    p.delay = delay;
    p.cpr = cpr;
    p.noise = noise;
    p.load = load;
    fc_controller_init(&c, &cc);
    for (k = 0; k < 10000; ++k) {
        double y = plant_measure(&p, TS);
        double u = (double)fc_controller_step(&c, 0, (fc_real_t)y);
        plant_step(&p, u, TS);
    }
    *out = *fc_controller_identification(&c);
    *reason = fc_controller_commission_reason(&c);
    return fc_controller_phase(&c) == FC_PHASE_LEARN;
}

static const double J_F[] = {0.5, 1, 3}, B_F[] = {0.3, 1, 2}, F_F[] = {0.5, 1.5}, TAU[] = {0, 0.002, 0.005};
static const int DELAY[] = {0, 2};
static const double CPR[] = {0, 16384, 1048576};

static void test_family(int survey)
{
    int i, j, f, t, d, s, passed = 0, total = 0;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            for (f = 0; f < 2; ++f)
                for (t = 0; t < 3; ++t)
                    for (d = 0; d < 2; ++d)
                        for (s = 0; s < 3; ++s) {
                            fc_identification_t id;
                            fc_commission_reason_t r;
                            double noise = CPR[s] == 0 ? 0.002 : 0, load = f == 0 ? 0.5 * 0.15 : 0;
                            int ok;
                            /* survey: everything; test: a thinned grid (time) */
                            if (!survey && ((i + j + f + t + d + s) % 4) != 0)
                                continue;
                            ok = family_member(J_F[i], B_F[j], F_F[f], TAU[t], DELAY[d], CPR[s], noise, load, &id, &r);
                            ++total;
                            passed += ok;
                            if (survey || !ok)
                                printf("J x%.1f B x%.1f F x%.1f tau %.0f ms delay %d cpr %.0f: %s gain %.4g (+-%.2g) "
                                       "lag %d horizon %.4g nni %.4g torque_std %.3g moving %.2f res %.3g\n",
                                       J_F[i], B_F[j], F_F[f], TAU[t] * 1e3, DELAY[d], CPR[s],
                                       ok ? "ok" : fc_commission_reason_name(r), (double)id.gain, (double)id.gain_std,
                                       (int)id.peak_lag, (double)id.horizon_gain, (double)id.nni_jacobian,
                                       (double)id.torque_std, (double)id.moving_fraction, (double)id.residual_std);
                        }
    printf("family: %d of %d identified\n", passed, total);
    CHECK(passed == total);
}

/* The survey of docs/commissioning.md: n seeded random members of the issue-7 family
 * (J x0.5-3, B x0.3-2, friction levels +-50 %, w_s x0.5-2, asymmetry +-30 %, lag 0-5 ms,
 * delay 0-2, ideal sensor with noise or an encoder of 2^14-2^20 counts/rev with noise,
 * a load step up to half the Coulomb level during the excitation), each also made
 * unidentifiable in four ways; prints the pass/fail counts per kind and every miss. */
static void survey_random(int n, double excite_time)
{
    fc_rng_t rng;
    int i, v, ok[5] = {0}, right_reason[5] = {0};
    static const char *kind[5] = {"identifiable", "torque inverted", "limit below breakaway", "sensor stuck at 0",
                                  "no excitation"};
    static const fc_commission_reason_t expect[5] = {FC_COMMISSION_OK, FC_COMMISSION_RUNAWAY, FC_COMMISSION_NOT_MOVING,
                                                     FC_COMMISSION_NOT_MOVING, FC_COMMISSION_NO_EXCITATION};
    double tmax = 0;
    int slow = 0, alarmed = 0;
    long flagged = 0;
    uint32_t flag_bits = 0;
    fc_rng_seed(&rng, 2026);
    for (i = 0; i < n; ++i) {
        double jf = 0.5 + 2.5 * (double)fc_rng_uniform(&rng), bf = 0.3 + 1.7 * (double)fc_rng_uniform(&rng);
        double ff = 0.5 + (double)fc_rng_uniform(&rng), wsf = 0.5 + 1.5 * (double)fc_rng_uniform(&rng);
        double asym = 0.7 + 0.6 * (double)fc_rng_uniform(&rng), tau = 0.005 * (double)fc_rng_uniform(&rng);
        int delay = (int)(3 * (double)fc_rng_uniform(&rng)) % 3;
        int enc = fc_rng_uniform(&rng) < 0.67;
        double cpr = enc ? pow(2, 14 + floor(7 * (double)fc_rng_uniform(&rng))) : 0;
        double noise = enc ? 0.001 * (double)fc_rng_uniform(&rng) : 0.005 * (double)fc_rng_uniform(&rng);
        double step = 0.5 * 0.3 * ff * (double)fc_rng_uniform(&rng), step_time = 1 + 8 * (double)fc_rng_uniform(&rng);
        for (v = 0; v < 5; ++v) {
            static fc_controller_t c;
            test_plant_t p;
            fc_controller_config_t cc = nf_config();
            fc_commission_reason_t r;
            long k;
            int passed;
            plant_init(&p, PJ * jf, PB * bf, 0.3 * ff, 0.5 * ff);
            p.ws = 0.05 * wsf;
            p.asym = asym;
            p.tau = tau;
            p.delay = delay;
            p.cpr = cpr;
            p.noise = noise;
            p.load_step = step;
            p.load_step_time = step_time;
            cc.neurofuzzy.commission.excite_time = (fc_real_t)excite_time;
            /* the default's lead on the identified actuator lag: the plausibility checks run on the led loop */
            cc.neurofuzzy.lag_lead = fc_controller_recommended_config(1).neurofuzzy.lag_lead;
            if (v == 1)
                p.sign = -1;
            if (v == 2) {
                cc.pi.output_limit = (fc_real_t)(0.9 * 0.5 * ff * (asym < 1 ? asym : 1));
                p.limit = (double)cc.pi.output_limit;
                p.load_step = 0;
            }
            if (v == 3)
                p.stuck_sensor = 1;
            if (v == 4)
                cc.neurofuzzy.commission.excite_amplitude = cc.neurofuzzy.commission.excite_dither = 0;
            fc_controller_init(&c, &cc);
            for (k = 0; fc_controller_phase(&c) == FC_PHASE_EXCITE; ++k) {
                double y = plant_measure(&p, TS);
                double u = (double)fc_controller_step(&c, 0, (fc_real_t)y);
                plant_step(&p, u, TS);
            }
            if (v == 1 && (double)k * TS > tmax)
                tmax = (double)k * TS;
            if (v == 1 && (double)k * TS > 2)
                ++slow;
            r = fc_controller_commission_reason(&c);
            passed = v == 0 ? fc_controller_phase(&c) == FC_PHASE_LEARN : fc_controller_phase(&c) == FC_PHASE_FAILED;
            ok[v] += passed;
            right_reason[v] += r == expect[v];
            if (v == 0 && fc_controller_phase(&c) == FC_PHASE_LEARN) {
                /* false alarms of the plausibility checks on a sound sensor: 20 s of the
                 * 0.25 Hz sine and 20 s of a 0.05 Hz triangle, both +-1 rad/s */
                long q;
                for (q = 0; q < 40000; ++q) {
                    double t = (double)q * TS, ph = t * 0.05 - floor(t * 0.05);
                    double ref = q < 20000 ? sin(6.283185307179586 * 0.25 * t) : (ph < 0.5 ? 4 * ph - 1 : 3 - 4 * ph);
                    double y = plant_measure(&p, TS);
                    double u = (double)fc_controller_step(&c, (fc_real_t)ref, (fc_real_t)y);
                    uint32_t fl = fc_controller_plausibility_flags(&c);
                    plant_step(&p, u, TS);
                    flagged += fl != 0;
                    if (fl) {
                        flag_bits |= fl;
                        printf("member %d: plausibility 0x%x at %.3f s of the sine + triangle, reading %.4g rad/s\n", i,
                               (unsigned)fl, t, y);
                    }
                }
                if (fc_controller_faults(&c) & ~(uint32_t)FC_FAULT_SATURATED)
                    ++alarmed;
            }
            if (!passed || r != expect[v])
                printf("member %d (%s): J x%.2f B x%.2f F x%.2f ws x%.2f asym %.2f lag %.1f ms delay %d cpr %.0f "
                       "noise %.4f load step %.3f: %s after %.3g s, %s, gain %.4g +- %.2g\n",
                       i, kind[v], jf, bf, ff, wsf, asym, tau * 1e3, delay, cpr, noise, p.load_step,
                       fc_phase_name(fc_controller_phase(&c)), (double)k * TS, fc_commission_reason_name(r),
                       (double)fc_controller_identification(&c)->gain,
                       (double)fc_controller_identification(&c)->gain_std);
        }
    }
    printf("survey: %d random members, excitation %.3g s\n", n, excite_time);
    for (v = 0; v < 5; ++v)
        printf("  %-22s %s %d of %d (reason %s in %d)\n", kind[v], v == 0 ? "identified" : "refused   ", ok[v], n,
               fc_commission_reason_name(expect[v]), right_reason[v]);
    printf("  torque inverted: the excitation stopped after %.3g s at most (%d of %d after more than 2 s)\n", tmax,
           slow, n);
    printf("  plausibility on the identified members, 40 s of sine + triangle each: %d of %d members flagged, "
           "%ld of %ld samples (bits 0x%x)\n",
           alarmed, ok[0], flagged, 40000L * ok[0], (unsigned)flag_bits);
}

static void test_loaded_is_the_trained(fc_controller_t *trained, const fc_controller_config_t *cfg,
                                       const test_plant_t *plant);

/* stuck samples (|r| > 0.01 and |w| <= 0.01) of n samples of the 0.25 Hz sine on p */
static long run_stuck(fc_controller_t *c, test_plant_t *p, long n)
{
    long k, stuck = 0;
    for (k = 0; k < n; ++k) {
        double y = plant_measure(p, TS);
        double r = sin(6.283185307179586 * 0.25 * (double)k * TS);
        double u = (double)fc_controller_step(c, (fc_real_t)r, (fc_real_t)y);
        if (fabs(r) > 0.01 && fabs(p->w) <= 0.01)
            ++stuck;
        plant_step(p, u, TS);
    }
    return stuck;
}

/* fc_controller_recommended_config: stepped with nothing else done on a plant that is
 * not the paper's (heavier, a current-loop lag, a delay, an encoder), it commissions
 * itself in 30 s and then sticks far less than the PI; the default config stays the paper's. */
static void test_recommended(void)
{
    fc_controller_t c;
    fc_controller_config_t rec = fc_controller_recommended_config(3), def = fc_controller_default_config();
    test_plant_t p;
    long pi_stuck, nf_stuck;
    CHECK(def.kind == FC_CONTROLLER_PI && def.neurofuzzy.law == FC_NFC_LAW_INDIRECT &&
          def.neurofuzzy.commission.enable == 0 && def.neurofuzzy.nfn.terms[0] == 3);
    CHECK(rec.kind == FC_CONTROLLER_NEUROFUZZY && rec.neurofuzzy.law == FC_NFC_LAW_HYBRID);
    CHECK(rec.neurofuzzy.commission.enable == 1 && rec.neurofuzzy.plausibility.enable == 1);
    CHECK(rec.dither_seed == 3 && rec.neurofuzzy.nni.seed == 3);
    CHECK(rec.neurofuzzy.nfn.terms[0] == 1 && rec.neurofuzzy.nfn.terms[1] == 1 && rec.neurofuzzy.nfn.terms[2] == 2);
    plant_init(&p, 2 * PJ, 0.7 * PB, 0.3, 0.5);
    p.tau = 0.002;
    p.delay = 1;
    p.cpr = 65536;
    p.noise = 0.001;
    CHECK_STATUS(fc_controller_init(&c, &def), FC_OK);
    pi_stuck = run_stuck(&c, &p, 8000);
    plant_init(&p, 2 * PJ, 0.7 * PB, 0.3, 0.5);
    p.tau = 0.002;
    p.delay = 1;
    p.cpr = 65536;
    p.noise = 0.001;
    CHECK_STATUS(fc_controller_init(&c, &rec), FC_OK);
    CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
    CHECK_NEAR(fc_controller_commission_time_left(&c), 30.0, 1e-3);
    run_stuck(&c, &p, 10000);
    CHECK(fc_controller_phase(&c) == FC_PHASE_LEARN);
    run_stuck(&c, &p, 20000);
    CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
    nf_stuck = run_stuck(&c, &p, 8000);
    printf("  recommended config, J x2 B x0.7 lag 2 ms delay 1 2^16: stuck %ld ms (PI %ld ms) over 8 s\n", nf_stuck,
           pi_stuck);
    CHECK(pi_stuck > 200);
    CHECK(nf_stuck < pi_stuck / 5);
    CHECK((fc_controller_faults(&c) & ~(uint32_t)FC_FAULT_SATURATED) == 0);
    test_loaded_is_the_trained(&c, &rec, &p);
}

/* Weights of the NFN differ between two parameter sets. */
static int nfn_weights_differ(const fc_nfc_params_t *a, const fc_nfc_params_t *b)
{
    return memcmp(a->weight, b->weight, sizeof a->weight) != 0;
}

/* The parameters of a commissioned controller, loaded into a fresh one of the same configuration,
 * give the controller that was trained: the same torques, sample for sample, as the original after
 * restart on the same plant state, and it keeps learning (the hybrid law needs the identified gain).
 * Without the commissioning values (a /1 file) the loaded one runs the configured PI with gain 0
 * and its NFN never learns again: the failure this carries over. */
static void test_loaded_is_the_trained(fc_controller_t *trained, const fc_controller_config_t *cfg,
                                       const test_plant_t *plant)
{
    static fc_controller_t loaded, old_style;
    fc_nfc_params_t p, before, after, old_params;
    const fc_identification_t *id = fc_controller_identification(trained);
    test_plant_t pa = *plant, pb = *plant, pc = *plant;
    long k, differ = 0;
    CHECK_STATUS(fc_controller_get_params(trained, &p), FC_OK);
    CHECK(p.has_commissioning == 1);
    CHECK(p.plant_gain == id->gain && p.plant_gain > 0);
    CHECK_NEAR(p.pi_kp, cfg->pi.kp * id->pi_scale, 1e-6 * cfg->pi.kp);
    CHECK_NEAR(p.pi_ki, cfg->pi.ki * id->pi_scale, 1e-6 * cfg->pi.ki);
    CHECK(p.jacobian_floor == fc_controller_jacobian_floor(trained) && p.jacobian_floor > 0);
    CHECK(p.max_velocity_step == id->max_velocity_step && isfinite((double)p.max_velocity_step));
    CHECK_STATUS(fc_controller_init(&loaded, cfg), FC_OK);
    CHECK_STATUS(fc_controller_set_params(&loaded, &p), FC_OK);
    CHECK(fc_controller_phase(&loaded) == FC_PHASE_COMPENSATE);
    CHECK(fc_controller_jacobian_floor(&loaded) == p.jacobian_floor);
    CHECK(isnan(fc_controller_identified_gain(&loaded))); /* it identified nothing itself */
    CHECK_STATUS(fc_controller_get_params(&loaded, &before), FC_OK);
    CHECK(before.plant_gain == p.plant_gain && before.pi_kp == p.pi_kp && before.pi_ki == p.pi_ki);
    CHECK(before.jacobian_floor == p.jacobian_floor && before.max_velocity_step == p.max_velocity_step);
    CHECK(!nfn_weights_differ(&before, &p));
    fc_controller_restart(trained);
    for (k = 0; k < 8000; ++k) {
        double ya = plant_measure(&pa, TS), yb = plant_measure(&pb, TS);
        double r = sin(6.283185307179586 * 0.25 * (double)k * TS);
        fc_real_t ua = fc_controller_step(trained, (fc_real_t)r, (fc_real_t)ya);
        fc_real_t ub = fc_controller_step(&loaded, (fc_real_t)r, (fc_real_t)yb);
        differ += ua != ub;
        plant_step(&pa, ua, TS);
        plant_step(&pb, ub, TS);
    }
    CHECK(differ == 0);
    printf("  loaded into a fresh controller: gain %.4g, PI x %.4g, floor %.4g; %ld of 8000 torques differ\n",
           (double)p.plant_gain, (double)id->pi_scale, (double)p.jacobian_floor, differ);
    CHECK_STATUS(fc_controller_get_params(&loaded, &after), FC_OK);
    CHECK(nfn_weights_differ(&before, &after)); /* it learns */
    /* the same weights without the commissioning values: gain 0, so the hybrid law learns nothing */
    old_params = p;
    old_params.has_commissioning = 0;
    old_params.plant_gain = 12345; /* ignored without has_commissioning */
    CHECK_STATUS(fc_controller_init(&old_style, cfg), FC_OK);
    CHECK_STATUS(fc_controller_set_params(&old_style, &old_params), FC_OK);
    run_stuck(&old_style, &pc, 8000);
    CHECK_STATUS(fc_controller_get_params(&old_style, &after), FC_OK);
    CHECK(after.plant_gain == 0 && after.pi_kp == cfg->pi.kp);
    CHECK(!nfn_weights_differ(&old_params, &after));
    /* reset and recommission go back to the configuration */
    fc_controller_reset(&loaded);
    CHECK_STATUS(fc_controller_get_params(&loaded, &after), FC_OK);
    CHECK(after.plant_gain == cfg->neurofuzzy.gain && after.pi_kp == cfg->pi.kp && after.pi_ki == cfg->pi.ki);
    CHECK(after.jacobian_floor == cfg->neurofuzzy.jacobian_min && after.max_velocity_step == INFINITY);
    CHECK_STATUS(fc_controller_set_params(&loaded, &p), FC_OK);
    CHECK_STATUS(fc_controller_recommission(&loaded), FC_OK);
    CHECK_STATUS(fc_controller_get_params(&loaded, &after), FC_OK);
    CHECK(after.plant_gain == cfg->neurofuzzy.gain && after.pi_kp == cfg->pi.kp && after.pi_ki == cfg->pi.ki);
    CHECK(after.jacobian_floor == cfg->neurofuzzy.jacobian_min && after.max_velocity_step == INFINITY);
}

/* A spike of the reading, or a dropout (NaN), within stand_in_time: the controller acts on the last
 * plausible reading -- the same command as on that reading itself -- and keeps compensating; beyond it a
 * dropout gives 0 N·m; during the excitation a dropout pauses it */
static void test_stand_in(void)
{
    static fc_controller_t c, twin;
    test_plant_t p;
    fc_controller_config_t cc = nf_config();
    double y, ref = 0.5;
    long k, stand_in;
    uint32_t before;
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    stand_in = (long)c.nfc.comm.stand_in_samples;
    CHECK(stand_in == 5);
    for (k = 0; k < 100; ++k)
        plant_step(&p, (double)fc_controller_step(&c, 0, (fc_real_t)plant_measure(&p, TS)), TS);
    CHECK(fc_controller_phase(&c) == FC_PHASE_EXCITE);
    CHECK(fc_controller_step(&c, 0, NAN) == 0); /* the excitation is never stood in for */
    run(&c, &p, 31000, 1.0, TS);
    CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
    y = plant_measure(&p, TS);
    plant_step(&p, (double)fc_controller_step(&c, (fc_real_t)ref, (fc_real_t)y), TS);
    before = fc_controller_faults(&c);
    CHECK((before & FC_FAULT_IMPLAUSIBLE_ACCELERATION) == 0);
    {
        const fc_real_t spikes[] = {(fc_real_t)1e6, (fc_real_t)-40.0, NAN, INFINITY, (fc_real_t)1e30};
        int i;
        for (i = 0; i < 5; ++i) {
            fc_real_t u, expect;
            twin = c; /* the same controller, given the reading it stands in with (and not learning from it) */
            fc_controller_set_learning(&twin, 0, 0);
            expect = fc_controller_step(&twin, (fc_real_t)ref, c.nfc.comm.plaus.last_velocity);
            u = fc_controller_step(&c, (fc_real_t)ref, spikes[i]);
            CHECK(isfinite(u) && fabs(u) < 10);
            CHECK_NEAR(u, expect, 1e-9 + 1e-6 * fabs(expect));
            CHECK(fc_controller_t2(&c) != 0); /* compensation goes on with the stand-in */
            plant_step(&p, (double)u, TS);
        }
    }
    CHECK(fc_controller_faults(&c) & FC_FAULT_IMPLAUSIBLE_ACCELERATION);
    CHECK(fc_controller_faults(&c) & FC_FAULT_NONFINITE_INPUT);
    CHECK(fc_controller_step(&c, (fc_real_t)ref, NAN) == 0); /* the sixth in a row: 0 N·m */
    for (k = 0; k < 3; ++k)
        plant_step(&p, (double)fc_controller_step(&c, (fc_real_t)ref, (fc_real_t)1e6), TS);
    CHECK(fc_controller_torque(&c) == -10);       /* a run of spikes beyond stand_in_time is believed */
    CHECK(fc_controller_t2(&c) == 0);             /* ... with no T2 on it */
    cc.neurofuzzy.plausibility.stand_in_time = 0; /* off: as before the stand-in */
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    CHECK(c.nfc.comm.stand_in_samples == 0);
}

/* A huge finite reading during the excitation, before any bound is identified, stays out of the NNI's
 * learning as out of the fit: learned, a 1e300 (or, in float, a 1e30) reading made the NNI's weights
 * non-finite and switched the compensation off for good. */
static void test_huge_reading_while_exciting(void)
{
    static fc_controller_t c, clean;
    test_plant_t p, q;
    fc_controller_config_t cc = nf_config();
#ifdef FC_USE_FLOAT
    const fc_real_t huge[] = {(fc_real_t)1e30, (fc_real_t)-1e30, (fc_real_t)1e38, (fc_real_t)3e4};
#else
    const fc_real_t huge[] = {1e300, -1e300, 1e30, 3e4};
#endif
    long k;
    int i;
    for (i = 0; i < 4; ++i) {
        plant_init(&p, PJ, PB, 0.3, 0.5);
        plant_init(&q, PJ, PB, 0.3, 0.5);
        CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
        CHECK_STATUS(fc_controller_init(&clean, &cc), FC_OK);
        for (k = 0; k < 31000; ++k) {
            fc_real_t y = (fc_real_t)plant_measure(&p, TS);
            if (k >= 2000 + 1000 * i && k < 2003 + 1000 * i)
                y = huge[i];
            plant_step(&p, (double)fc_controller_step(&c, 0, y), TS);
            plant_step(&q, (double)fc_controller_step(&clean, 0, (fc_real_t)plant_measure(&q, TS)), TS);
        }
        CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
        CHECK((fc_controller_faults(&c) & (FC_FAULT_NONFINITE_STATE | FC_FAULT_IDENTIFICATION)) == 0);
        CHECK(fc_controller_phase(&clean) == FC_PHASE_COMPENSATE);
        CHECK_NEAR(fc_controller_identified_gain(&c), fc_controller_identified_gain(&clean),
                   0.02 * fc_controller_identified_gain(&clean));
    }
}

static double weight_change(const fc_controller_t *a, const fc_controller_t *b)
{
    double most = 0;
    int32_t k;
    for (k = 0; k < a->nfc.nfn.rules; ++k)
        if (fabs((double)(a->nfc.nfn.weight[k] - b->nfc.nfn.weight[k])) > most)
            most = fabs((double)(a->nfc.nfn.weight[k] - b->nfc.nfn.weight[k]));
    return most;
}

/* A reading stuck at 0 while the shaft turns (a dropout that is not NaN): once it has read rest for
 * stall_time under a torque beyond stall_factor x the breakaway torques seen, it is FROZEN_MEASUREMENT,
 * T2 is withheld and nothing is learned; with the check off the rest teaching pumps the levels. */
static void test_stall(void)
{
    static fc_controller_t c, before, off;
    test_plant_t p, q;
    fc_controller_config_t cc = nf_config();
    long k, flagged_at = -1;
    cc.neurofuzzy.plausibility.residual_factor = 0; /* the stall check alone (test_sudden_stop: the first sample) */
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    run(&c, &p, 33000, 1.0, TS); /* commissioned; at 33 s the sine is at its peak */
    CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
    CHECK((fc_controller_faults(&c) & FC_FAULT_FROZEN_MEASUREMENT) == 0); /* no false alarm at the reversals */
    CHECK(c.nfc.comm.plaus.break_torque[0] > 0 && c.nfc.comm.plaus.break_torque[1] > 0);
    CHECK(c.nfc.comm.plaus.break_torque[0] < 2 && c.nfc.comm.plaus.break_torque[1] < 2);
    before = c;
    off = c;
    off.nfc.comm.pcfg.stall_factor = 0;
    q = p;
    for (k = 0; k < 100; ++k) {
        double r = sin(6.283185307179586 * 0.25 * (double)(33000 + k) * TS);
        plant_step(&p, (double)fc_controller_step(&c, (fc_real_t)r, 0), TS);
        plant_step(&q, (double)fc_controller_step(&off, (fc_real_t)r, 0), TS);
        if (flagged_at < 0 && (fc_controller_plausibility_flags(&c) & FC_FAULT_FROZEN_MEASUREMENT))
            flagged_at = k;
        if (flagged_at >= 0)
            CHECK(fc_controller_t2(&c) == 0);
    }
    CHECK(flagged_at >= 10 && flagged_at <= 12); /* stall_time 10 ms */
    CHECK((fc_controller_faults(&off) & FC_FAULT_FROZEN_MEASUREMENT) == 0);
    CHECK(weight_change(&c, &before) < 0.2 * weight_change(&off, &before));
    printf("  100 ms reading 0 at 1 rad/s: flagged after %ld ms; largest NFN weight change %.3g (check off %.3g)\n",
           flagged_at, weight_change(&c, &before), weight_change(&off, &before));
}

/* The same dropout, 10 ms of 0 from a shaft at 1 rad/s, ends before stall_time: the sudden stop the NNI's
 * prediction cannot explain is IMPLAUSIBLE_ACCELERATION at its first sample and the last plausible reading
 * stands in for stand_in_time, so the torque holds and the shaft keeps tracking; with residual_factor 0 the
 * PI and T2 push on the 0 for all 10 ms. The true speed comes back unflagged by this check (not at rest). */
static void test_sudden_stop(void)
{
    static fc_controller_t c, off;
    test_plant_t p, q;
    fc_controller_config_t cc = nf_config();
    double torque0, most = 0, most_off = 0;
    long k;
    plant_init(&p, PJ, PB, 0.3, 0.5);
    CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
    run(&c, &p, 33000, 1.0, TS);
    CHECK(fc_controller_phase(&c) == FC_PHASE_COMPENSATE);
    CHECK((fc_controller_faults(&c) & FC_FAULT_IMPLAUSIBLE_ACCELERATION) == 0); /* no false alarm before */
    off = c;
    off.nfc.comm.pcfg.residual_factor = 0;
    q = p;
    torque0 = (double)fc_controller_torque(&c);
    for (k = 0; k < 100; ++k) {
        double r = sin(6.283185307179586 * 0.25 * (double)(33000 + k) * TS);
        double y = k < 10 ? 0 : plant_measure(&p, TS), yq = k < 10 ? 0 : plant_measure(&q, TS);
        double u = (double)fc_controller_step(&c, (fc_real_t)r, (fc_real_t)y);
        plant_step(&p, u, TS);
        plant_step(&q, (double)fc_controller_step(&off, (fc_real_t)r, (fc_real_t)yq), TS);
        if (k == 0)
            CHECK(fc_controller_plausibility_flags(&c) & FC_FAULT_IMPLAUSIBLE_ACCELERATION);
        if (k < 5) /* stand_in_time 5 ms: the torque of the shaft tracking at 1 rad/s */
            CHECK_NEAR(u, torque0, 0.05);
        if (k >= 10)
            CHECK((fc_controller_plausibility_flags(&c) & FC_FAULT_FROZEN_MEASUREMENT) == 0);
        if (fabs(p.w - r) > most)
            most = fabs(p.w - r);
        if (fabs(q.w - r) > most_off)
            most_off = fabs(q.w - r);
    }
    CHECK(most < 0.5 * most_off);
    CHECK(fabs(p.w - sin(6.283185307179586 * 0.25 * 33.1)) < 0.1); /* tracking again */
    printf("  10 ms reading 0 at 1 rad/s: largest speed error %.3g rad/s (residual check off %.3g)\n", most, most_off);
}

/* lag_lead: the actuator lag the dither shows (fc_identification_t.lag), on this file's plant, and the lead the
 * controller puts on T1 for it; restored from the parameters, undone by recommission. */
static void test_lag_and_lead(void)
{
    static fc_controller_t c, loaded;
    static const double taus[] = {0, 0.002, 0.004};
    static const int delays[] = {0, 1};
    fc_controller_config_t cc = nf_config();
    fc_nfc_params_t params;
    int i, d, e;
    CHECK(cc.neurofuzzy.lag_lead == 0); /* off but in the recommended configuration */
    CHECK_NEAR(fc_controller_recommended_config(1).neurofuzzy.lag_lead, 0.5, 0);
    cc.neurofuzzy.lag_lead = (fc_real_t)0.5;
    for (e = 0; e < 2; ++e)
        for (i = 0; i < 3; ++i)
            for (d = 0; d < 2; ++d) {
                test_plant_t p;
                const fc_identification_t *id;
                double lag, want_lead;
                plant_init(&p, PJ, PB, 0.3, 0.5);
                p.tau = taus[i];
                p.delay = delays[d];
                p.noise = e ? 0 : 0.002;
                p.cpr = e ? 262144.0 : 0; /* a 2^18 encoder: the period's mean, not the period's end */
                CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
                excite(&c, &p, 20000, TS);
                CHECK(fc_controller_phase(&c) == FC_PHASE_LEARN);
                id = fc_controller_identification(&c);
                lag = (double)id->lag;
                if (getenv("FC_TEST_VERBOSE"))
                    printf("%s tau %.1f ms delay %d: lag %.2f ms latency %.1f ms\n", e ? "2^18" : "ideal",
                           taus[i] * 1e3, delays[d], lag * 1e3, (double)id->latency * 1e3);
                /* no lag where there is none (neither a delay of whole periods nor an encoder's mean over the
                 * period is one); where there is, 0.85-1.25 x it (2 ms: 1.75-2, 4 ms: 3.5-4.25; over the drives
                 * family with fine encoders or none, 0.7-1.3 x in 80 % of the cases, docs/learning.md tenth
                 * round; the ninth round's fit over all 16 lags found 2.25-2.5 and 4.75-5.75 here) */
                if (taus[i] == 0)
                    CHECK(lag <= 0.25e-3);
                else
                    CHECK(lag >= 0.85 * taus[i] && lag <= 1.25 * taus[i]);
                want_lead = (double)cc.neurofuzzy.lag_lead * lag / TS;
                CHECK_NEAR(c.nfc.lead, want_lead < 3 ? want_lead : 3, 1e-6);
            }
    /* the lead on T1 (the last plant: 4 ms, a period of delay): the command is T1 + T2 + the clamped
     * lead x (T1 - T1 of the last sample) */
    {
        test_plant_t p;
        double t1_prev = 0, bound = 0.1 * (double)cc.pi.output_limit;
        int k, checked = 0;
        plant_init(&p, PJ, PB, 0.3, 0.5);
        p.tau = 0.004;
        p.delay = 1;
        p.noise = 0.002;
        CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
        excite(&c, &p, 20000, TS);
        CHECK(c.nfc.lead > 0.5 && c.nfc.lag > 0.002);
        for (k = 0; k < 2000; ++k) {
            double y = plant_measure(&p, TS), r = sin(6.283185307179586 * 0.25 * (double)k * TS);
            double u = (double)fc_controller_step(&c, (fc_real_t)r, (fc_real_t)y);
            double t1 = (double)fc_controller_t1(&c), t2 = (double)fc_controller_t2(&c);
            double lead = (double)c.nfc.lead * (t1 - t1_prev);
            lead = lead > bound ? bound : lead < -bound ? -bound : lead;
            if (k > 0 && fabs(t1 + t2 + lead) < (double)cc.pi.output_limit) {
                CHECK_NEAR(u, t1 + t2 + lead, 1e-4);
                ++checked;
            }
            t1_prev = t1;
            plant_step(&p, u, TS);
        }
        CHECK(checked > 1900);
        /* the parameters carry the lag: a controller loading them leads as this one does */
        CHECK_STATUS(fc_controller_get_params(&c, &params), FC_OK);
        CHECK_NEAR(params.lag, c.nfc.lag, 0);
        CHECK_STATUS(fc_controller_init(&loaded, &cc), FC_OK);
        CHECK_STATUS(fc_controller_set_params(&loaded, &params), FC_OK);
        CHECK_NEAR(loaded.nfc.lead, c.nfc.lead, 0);
        /* a negative lag is refused */
        params.lag = -1e-3;
        CHECK_STATUS(fc_controller_set_params(&loaded, &params), FC_ERR_PARAMS);
        /* recommission and reset undo it; lag_lead 0 never leads */
        CHECK_STATUS(fc_controller_recommission(&c), FC_OK);
        CHECK(c.nfc.lead == 0 && c.nfc.lag == 0);
        cc.neurofuzzy.lag_lead = 0;
        CHECK_STATUS(fc_controller_init(&c, &cc), FC_OK);
        plant_init(&p, PJ, PB, 0.3, 0.5);
        p.tau = 0.004;
        excite(&c, &p, 20000, TS);
        CHECK(fc_controller_identification(&c)->lag > 0 && c.nfc.lead == 0);
    }
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "survey") == 0) {
        /* survey [members [excitation s]] */
        survey_random(argc > 2 ? atoi(argv[2]) : 200, argc > 3 ? atof(argv[3]) : 10.0);
        return 0;
    }
    if (argc > 1 && strcmp(argv[1], "grid") == 0) {
        test_family(1);
        return 0;
    }
    test_config_validation();
    test_phases_paper_plant();
    test_restart_in_excitation();
    test_oscillating_runaway_is_retried();
    test_banging_loop_is_retried();
    test_frozen_measurement_stops_the_excitation();
    test_stand_in();
    test_huge_reading_while_exciting();
    test_stall();
    test_sudden_stop();
    test_lag_and_lead();
    test_unidentifiable();
    test_family(0);
    test_recommended();
    return check_summary("test_commission (" VARIANT ")");
}
