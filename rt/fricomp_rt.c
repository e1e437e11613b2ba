/**
 * @file fricomp_rt.c
 * @brief The real-time velocity loop around the unchanged fricomp core.
 *
 * Per sample k, at the absolute deadline t0 + k Ts (CLOCK_MONOTONIC,
 * clock_nanosleep TIMER_ABSTIME, so the schedule never drifts):
 *
 *   1. count(k) = fc_port_read_count()
 *   2. w(k) = 2 pi (count(k) - count(k-1)) / (cpr Ts)      (the paper: the encoder
 *      position differentiated over the period; over g Ts if the g-1 readings
 *      before failed)
 *   3. T(k) = fc_controller_step(w_d(k), w(k))              (the core: PI + compensator,
 *      saturation, faults)
 *   4. fc_port_write_torque(T(k))
 *
 * A sample that starts late runs at once and the next deadline stays on the
 * grid; a start more than one period after its deadline is a deadline miss.
 * Timing goes into fixed histograms and the optional log into a static array:
 * the loop does no I/O, no allocation and no system call but the clock and
 * the port's.
 *
 * This is the only file of the project that reads a clock; it is built with
 * -D_POSIX_C_SOURCE=200809L (see rt/Makefile).
 */
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "fc_port.h"
#include "fricomp.h"
#include "params_json.h"

#define RT_TWO_PI 6.283185307179586
#define RT_LOG_MAX 300000           /* logged samples at most: 5 min at 1 kHz */
#define RT_HIST_BINS 200000         /* timing histogram bins (see rt_hist_t) */
#define RT_MAX_READ_FAILURES 3      /* consecutive failed encoder reads that stop the run */
#define RT_LEVEL_HOLD 0.5           /* s, hold time of the "levels" excitation */
/* the plant the stability warning is about: the paper's motor, eq. (13) */
#define RT_PAPER_J 0.0143
#define RT_PAPER_B 0.9385

/* ------------------------------------------------------------------ options */

typedef enum { REF_STEP, REF_SINE, REF_LEVELS } rt_reference_t;

typedef struct {
    double rate, seconds, amplitude, frequency, step_time, cpr;
    double kp, ki, torque_limit, dither, jacobian_min;
    int neurofuzzy, learn_nfn, learn_nni, priority;
    rt_reference_t reference;
    const char *log_path, *params_path, *save_params_path, *device;
} rt_options_t;

static const char *rt_prog = "fricomp_rt";

static void rt_usage(FILE *f)
{
    fprintf(f,
            "usage: fricomp_rt [options]\n"
            "  --rate HZ             control rate, 1..50000 (default 1000)\n"
            "  --seconds S           run length (default 5); Ctrl-C stops early\n"
            "  --controller K        pi | neurofuzzy (default pi)\n"
            "  --reference R         step | sine | levels (default step)\n"
            "  --amplitude A         reference amplitude [rad/s] (default 1)\n"
            "  --frequency F         sine frequency [Hz] (default 0.25)\n"
            "  --step-time T         step instant [s] (default 0)\n"
            "  --cpr N               encoder counts/rev after quadrature (default 1048576 = 2^20)\n"
            "  --kp KP --ki KI       PI gains [N*m/(rad/s)], [N*m/rad] (default 4, 2: the paper)\n"
            "  --torque-limit T      |torque| limit [N*m] (default 10)\n"
            "  --dither D            uniform torque dither +-D [N*m] (default 0)\n"
            "  --learn L             both | nni | nfn | none: online learning (default both)\n"
            "  --jacobian-min J      floor of dw/dT in the NFN update [(rad/s)/(N*m)] (default none)\n"
            "  --params FILE         load neuro-fuzzy parameters (JSON of save_params)\n"
            "  --save-params FILE    write the learned parameters after the run\n"
            "  --log FILE.csv        log every sample (written after the run, at most %d samples)\n"
            "  --priority P          SCHED_FIFO priority 1..99, 0 = do not ask (default 80)\n"
            "  --device STR          passed to the port (sim: sim | sim:nofriction)\n",
            RT_LOG_MAX);
}

static void rt_bad(const char *option, const char *value, const char *why)
{
    fprintf(stderr, "%s: %s: invalid value '%s' (%s)\n", rt_prog, option, value, why);
    exit(2);
}

static double rt_number(const char *option, const char *value, double lo, double hi, const char *why)
{
    char *end;
    double x;
    errno = 0;
    x = strtod(value, &end);
    if (end == value || *end != 0 || errno == ERANGE || !isfinite(x) || x < lo || x > hi)
        rt_bad(option, value, why);
    return x;
}

static void rt_parse(int argc, char **argv, rt_options_t *o)
{
    int i;
    o->rate = 1000;
    o->seconds = 5;
    o->amplitude = 1;
    o->frequency = 0.25;
    o->step_time = 0;
    o->cpr = 1048576.0;
    o->kp = 4;
    o->ki = 2;
    o->torque_limit = 10;
    o->dither = 0;
    o->jacobian_min = -INFINITY;
    o->neurofuzzy = 0;
    o->learn_nfn = o->learn_nni = 1;
    o->priority = 80;
    o->reference = REF_STEP;
    o->log_path = o->params_path = o->save_params_path = o->device = NULL;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *v;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            rt_usage(stdout);
            exit(0);
        }
        if (strncmp(a, "--", 2) != 0) {
            fprintf(stderr, "%s: %s: unexpected argument (options start with --; see --help)\n", rt_prog, a);
            exit(2);
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "%s: %s: missing value\n", rt_prog, a);
            exit(2);
        }
        v = argv[++i];
        if (strcmp(a, "--rate") == 0)
            o->rate = rt_number(a, v, 1, 50000, "a rate in Hz, 1..50000");
        else if (strcmp(a, "--seconds") == 0) {
            o->seconds = rt_number(a, v, 0, 1e7, "a duration in s, > 0");
            if (!(o->seconds > 0))
                rt_bad(a, v, "a duration in s, > 0");
        } else if (strcmp(a, "--controller") == 0) {
            if (strcmp(v, "pi") == 0)
                o->neurofuzzy = 0;
            else if (strcmp(v, "neurofuzzy") == 0)
                o->neurofuzzy = 1;
            else
                rt_bad(a, v, "pi or neurofuzzy");
        } else if (strcmp(a, "--reference") == 0) {
            if (strcmp(v, "step") == 0)
                o->reference = REF_STEP;
            else if (strcmp(v, "sine") == 0)
                o->reference = REF_SINE;
            else if (strcmp(v, "levels") == 0)
                o->reference = REF_LEVELS;
            else
                rt_bad(a, v, "step, sine or levels");
        } else if (strcmp(a, "--amplitude") == 0)
            o->amplitude = rt_number(a, v, -1e6, 1e6, "a velocity in rad/s");
        else if (strcmp(a, "--frequency") == 0) {
            o->frequency = rt_number(a, v, 0, 1e6, "a frequency in Hz, > 0");
            if (!(o->frequency > 0))
                rt_bad(a, v, "a frequency in Hz, > 0");
        } else if (strcmp(a, "--step-time") == 0)
            o->step_time = rt_number(a, v, 0, 1e7, "a time in s, >= 0");
        else if (strcmp(a, "--cpr") == 0) {
            o->cpr = rt_number(a, v, 1, 1e15, "a whole number of counts per revolution, >= 1");
            if (o->cpr != floor(o->cpr))
                rt_bad(a, v, "a whole number of counts per revolution, >= 1");
        } else if (strcmp(a, "--kp") == 0)
            o->kp = rt_number(a, v, 0, 1e6, "a gain >= 0");
        else if (strcmp(a, "--ki") == 0)
            o->ki = rt_number(a, v, 0, 1e6, "a gain >= 0");
        else if (strcmp(a, "--torque-limit") == 0) {
            o->torque_limit = rt_number(a, v, 0, 1e6, "a torque in N*m, > 0");
            if (!(o->torque_limit > 0))
                rt_bad(a, v, "a torque in N*m, > 0");
        } else if (strcmp(a, "--dither") == 0)
            o->dither = rt_number(a, v, 0, 1e6, "a torque in N*m, >= 0");
        else if (strcmp(a, "--learn") == 0) {
            if (strcmp(v, "both") == 0)
                o->learn_nfn = o->learn_nni = 1;
            else if (strcmp(v, "nni") == 0)
                o->learn_nfn = 0, o->learn_nni = 1;
            else if (strcmp(v, "nfn") == 0)
                o->learn_nfn = 1, o->learn_nni = 0;
            else if (strcmp(v, "none") == 0)
                o->learn_nfn = o->learn_nni = 0;
            else
                rt_bad(a, v, "both, nni, nfn or none");
        } else if (strcmp(a, "--jacobian-min") == 0)
            o->jacobian_min = rt_number(a, v, -1e9, 1e9, "a number in (rad/s)/(N*m)");
        else if (strcmp(a, "--priority") == 0) {
            double p = rt_number(a, v, 0, 99, "an integer 0..99");
            if (p != floor(p))
                rt_bad(a, v, "an integer 0..99");
            o->priority = (int)p;
        } else if (strcmp(a, "--log") == 0)
            o->log_path = v;
        else if (strcmp(a, "--params") == 0)
            o->params_path = v;
        else if (strcmp(a, "--save-params") == 0)
            o->save_params_path = v;
        else if (strcmp(a, "--device") == 0)
            o->device = v;
        else {
            fprintf(stderr, "%s: %s: unknown option (see --help)\n", rt_prog, a);
            exit(2);
        }
    }
    if (!o->neurofuzzy) {
        if (o->params_path)
            rt_bad("--params", o->params_path, "needs --controller neurofuzzy");
        if (o->save_params_path)
            rt_bad("--save-params", o->save_params_path, "needs --controller neurofuzzy");
    }
}

/* ------------------------------------------------------------------ time */

static int64_t rt_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static volatile sig_atomic_t rt_stop;

static void rt_on_signal(int sig)
{
    (void)sig;
    rt_stop = 1;
}

/* Sleeps until the absolute CLOCK_MONOTONIC time t [ns]; returns early only on a stop request. */
static void rt_sleep_until(int64_t t)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(t / 1000000000);
    ts.tv_nsec = (long)(t % 1000000000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
        if (rt_stop)
            return;
}

/* Timing histogram: RT_HIST_BINS bins of `width` ns from 0, an overflow count,
 * and the exact maximum. Quantiles are bin centres (or the maximum when they
 * fall in the overflow), so they are exact to width/2. */
typedef struct {
    uint32_t bin[RT_HIST_BINS];
    int64_t width, count, overflow, max;
} rt_hist_t;

static rt_hist_t rt_period_hist, rt_compute_hist, rt_latency_hist;

static void rt_hist_init(rt_hist_t *h, int64_t range)
{
    memset(h->bin, 0, sizeof h->bin); /* also faults every page in before the loop */
    h->width = range / RT_HIST_BINS > 0 ? range / RT_HIST_BINS : 1;
    h->count = h->overflow = 0;
    h->max = 0;
}

static void rt_hist_add(rt_hist_t *h, int64_t x)
{
    int64_t i = (x < 0 ? 0 : x) / h->width;
    if (i < RT_HIST_BINS)
        ++h->bin[i];
    else
        ++h->overflow;
    if (x > h->max || h->count == 0)
        h->max = x;
    ++h->count;
}

/* q-quantile [ns] */
static double rt_hist_quantile(const rt_hist_t *h, double q)
{
    int64_t target = (int64_t)ceil(q * (double)h->count), seen = 0, i;
    if (target < 1)
        target = 1;
    for (i = 0; i < RT_HIST_BINS; ++i) {
        seen += h->bin[i];
        if (seen >= target)
            return ((double)i + 0.5) * (double)h->width;
    }
    return (double)h->max;
}

/* ------------------------------------------------------------------ stability */

/* Largest root magnitude of z^2 + c1 z + c0. */
static double rt_radius2(double c1, double c0)
{
    double disc = c1 * c1 - 4 * c0;
    if (disc >= 0) {
        double r1 = fabs((-c1 + sqrt(disc)) / 2), r2 = fabs((-c1 - sqrt(disc)) / 2);
        return r1 > r2 ? r1 : r2;
    }
    return sqrt(c0);
}

/* Largest root magnitude of z^3 + c2 z^2 + c1 z + c0: a real root r by
 * bisection inside the Cauchy bound, then the quadratic left by deflation. */
static double rt_radius3(double c2, double c1, double c0)
{
    double m = 1 + fmax(fabs(c2), fmax(fabs(c1), fabs(c0))), lo = -m, hi = m, r, q;
    int i;
    for (i = 0; i < 200; ++i) { /* p(-m) < 0 < p(m) */
        double mid = 0.5 * (lo + hi);
        if (((mid + c2) * mid + c1) * mid + c0 < 0)
            lo = mid;
        else
            hi = mid;
    }
    r = 0.5 * (lo + hi);
    q = rt_radius2(c2 + r, c1 + r * (c2 + r));
    return fabs(r) > q ? fabs(r) : q;
}

/* Spectral radius of the sampled PI loop on the paper's motor under a ZOH,
 * a = exp(-B Ts / J), b = (1 - a) / B, K1 = Kp + Ki Ts.
 * encoder = 0, the velocity sampled at t = k Ts (docs/control-rate.md):
 *   (z - 1)(z - a) + b (K1 z - Kp) = 0.
 * encoder = 1, the velocity differentiated from the position over the period
 * (what this loop measures: the mean velocity over [(k-1) Ts, k Ts]),
 * y(k+1) = c w(k) + d T(k), c = tau (1 - a) / Ts, d = (1 - c) / B, tau = J / B:
 *   z (z - a)(z - 1) + (d z + c b - d a)(K1 z - Kp) = 0. */
static double rt_loop_radius(double ts, double kp, double ki, int encoder)
{
    double a = exp(-RT_PAPER_B * ts / RT_PAPER_J), b = (1 - a) / RT_PAPER_B, k1 = kp + ki * ts;
    double c, d, e;
    if (!encoder)
        return rt_radius2(b * k1 - 1 - a, a - b * kp);
    c = (RT_PAPER_J / RT_PAPER_B) * (1 - a) / ts;
    d = (1 - c) / RT_PAPER_B;
    e = c * b - d * a;
    return rt_radius3(d * k1 - (1 + a), a + e * k1 - d * kp, -e * kp);
}

/* Largest stable period in (lo, hi] by bisection (the radius grows with Ts here). */
static double rt_stable_limit(double lo, double hi, double kp, double ki, int encoder)
{
    int i;
    for (i = 0; i < 60; ++i) {
        double mid = 0.5 * (lo + hi);
        if (rt_loop_radius(mid, kp, ki, encoder) < 1)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

static void rt_warn_stability(const rt_options_t *o, double ts)
{
    double r = rt_loop_radius(ts, o->kp, o->ki, 0), re = rt_loop_radius(ts, o->kp, o->ki, 1), limit, elimit;
    char tail[160];
    if (r < 1 || rt_loop_radius(1e-6, o->kp, o->ki, 0) >= 1)
        return;
    limit = rt_stable_limit(1e-6, ts, o->kp, o->ki, 0);
    if (rt_loop_radius(1e-6, o->kp, o->ki, 1) >= 1)
        snprintf(tail, sizeof tail, "unstable too");
    else {
        elimit = rt_stable_limit(1e-6, 1.0, o->kp, o->ki, 1);
        snprintf(tail, sizeof tail, "stable only for Ts < %.2f ms, above %.0f Hz: %s", elimit * 1e3,
                 ceil(1 / elimit), re < 1 ? "stable here, but lightly damped (it rings)" : "unstable here too");
    }
    fprintf(stderr,
            "%s: warning: --rate %g: Kp = %g, Ki = %g is unstable at Ts = %g ms on the paper's motor "
            "(J = %g, B = %g, zero-order hold) with the velocity sampled: pole of magnitude %.3f, stable only for "
            "Ts < %.2f ms, above %.0f Hz (docs/control-rate.md). This loop differentiates the encoder over the "
            "period (the paper's measurement: the mean velocity of the period), which is %s. Running anyway.\n",
            rt_prog, o->rate, o->kp, o->ki, ts * 1e3, RT_PAPER_J, RT_PAPER_B, r, limit * 1e3, ceil(1 / limit), tail);
}

/* ------------------------------------------------------------------ the run */

typedef struct {
    double reference, velocity, torque, t1, t2;
    int32_t latency_ns, compute_ns;
} rt_record_t;

static rt_record_t rt_log[RT_LOG_MAX];

static double rt_reference_at(const rt_options_t *o, double t, fc_rng_t *rng, double *level, int64_t *block)
{
    if (o->reference == REF_STEP)
        return t >= o->step_time - 1e-12 ? o->amplitude : 0;
    if (o->reference == REF_SINE)
        return o->amplitude * sin(RT_TWO_PI * o->frequency * t);
    /* levels: seeded uniform levels in +-amplitude, each held RT_LEVEL_HOLD s (NNI pre-training excitation) */
    if ((int64_t)floor(t / RT_LEVEL_HOLD + 1e-9) != *block) {
        *block = (int64_t)floor(t / RT_LEVEL_HOLD + 1e-9);
        *level = o->amplitude * (2 * (double)fc_rng_uniform(rng) - 1);
    }
    return *level;
}

static void rt_print_faults(uint32_t f)
{
    if (f == FC_FAULT_NONE) {
        printf("controller faults: none\n");
        return;
    }
    printf("controller faults: 0x%x%s%s%s\n", (unsigned)f, f & FC_FAULT_NONFINITE_INPUT ? " NONFINITE_INPUT" : "",
           f & FC_FAULT_NONFINITE_STATE ? " NONFINITE_STATE" : "", f & FC_FAULT_SATURATED ? " SATURATED" : "");
}

static int rt_write_log(const char *path, int64_t n, double ts)
{
    FILE *f = fopen(path, "w");
    int64_t k;
    int ok;
    if (!f)
        return -1;
    fputs("t,reference,velocity,torque,t1,t2,latency_us,compute_us\n", f);
    for (k = 0; k < n; ++k) {
        const rt_record_t *r = &rt_log[k];
        fprintf(f, "%.9g,%.17g,%.17g,%.17g,%.17g,%.17g,%.3f,%.3f\n", (double)k * ts, r->reference, r->velocity,
                r->torque, r->t1, r->t2, r->latency_ns * 1e-3, r->compute_ns * 1e-3);
    }
    ok = !ferror(f);
    return fclose(f) == 0 && ok ? 0 : -1;
}

int main(int argc, char **argv)
{
    static fc_controller_t ctrl;
    static fc_nfc_params_t params;
    rt_options_t o;
    fc_controller_config_t cc;
    fc_port_config_t pc;
    fc_status_t st;
    fc_rng_t level_rng;
    struct sigaction sa;
    char err[256], sched_note[160], lock_note[160];
    int64_t period_ns, n, k, t0, prev_start = 0, count, last_count, misses = 0, read_failures = 0, gap = 1;
    int64_t level_block = -1, jac_from, jac_n = 0, done = 0;
    double ts, level = 0, jac_sum = 0, reference = 0, velocity = 0, torque = 0;
    int read_streak = 0, exit_code = 0, logging;
    const char *stop_reason = NULL;

    rt_parse(argc, argv, &o);
    period_ns = (int64_t)llround(1e9 / o.rate);
    ts = (double)period_ns * 1e-9; /* the controller's period is exactly the schedule's */
    n = (int64_t)llround(o.seconds * o.rate);
    if (n < 1)
        n = 1;
    logging = o.log_path != NULL;
    if (logging && n > RT_LOG_MAX) {
        fprintf(stderr, "%s: --seconds: %g s at %g Hz is %lld samples, more than the log holds (%d); shorten the "
                        "run or drop --log\n", rt_prog, o.seconds, o.rate, (long long)n, RT_LOG_MAX);
        return 2;
    }

    /* the controller: the core's defaults (paper gains at the project preset) with the options on top */
    cc = fc_controller_default_config();
    cc.kind = o.neurofuzzy ? FC_CONTROLLER_NEUROFUZZY : FC_CONTROLLER_PI;
    cc.period = (fc_real_t)ts;
    cc.pi.kp = (fc_real_t)o.kp;
    cc.pi.ki = (fc_real_t)o.ki;
    cc.pi.output_limit = (fc_real_t)o.torque_limit;
    cc.dither = (fc_real_t)o.dither;
    cc.neurofuzzy.learn_nfn = o.learn_nfn;
    cc.neurofuzzy.learn_nni = o.learn_nni;
    cc.neurofuzzy.jacobian_min = (fc_real_t)o.jacobian_min;
    /* as the project preset (fricomp.presets.neurofuzzy_controller): at rest the NFN's
     * direction input is sgn(e), since an encoder at standstill reads exactly 0 */
    cc.neurofuzzy.sign_at_rest_from_error = 1;
    cc.neurofuzzy.sign_deadband = (fc_real_t)0.005;
    st = fc_controller_init(&ctrl, &cc);
    if (st != FC_OK) {
        fprintf(stderr, "%s: controller rejected the options: %s\n", rt_prog, fc_status_name(st));
        return 2;
    }
    if (o.params_path) {
        if (fc_rt_params_read(o.params_path, &params, err, sizeof err) != 0)
            rt_bad("--params", o.params_path, err);
        st = fc_controller_set_params(&ctrl, &params);
        if (st != FC_OK)
            rt_bad("--params", o.params_path,
                   "sizes do not match the controller (NNI 5 hidden, no bias, NFN terms 3 3 2) or a width is "
                   "below the floor: FC_ERR_PARAMS");
    }
    rt_warn_stability(&o, ts);

    /* real-time privileges, if permitted: reported, never required */
    if (o.priority > 0) {
        struct sched_param sp;
        sp.sched_priority = o.priority;
        if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0)
            snprintf(sched_note, sizeof sched_note, "SCHED_FIFO priority %d", o.priority);
        else
            snprintf(sched_note, sizeof sched_note, "SCHED_OTHER (SCHED_FIFO not permitted: %s)", strerror(errno));
    } else {
        snprintf(sched_note, sizeof sched_note, "SCHED_OTHER (--priority 0)");
    }
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
        snprintf(lock_note, sizeof lock_note, "locked (mlockall)");
    else
        snprintf(lock_note, sizeof lock_note, "not locked (mlockall: %s)", strerror(errno));
    /* fault every page the loop touches in now, not in the loop */
    rt_hist_init(&rt_period_hist, period_ns * 4 > 20000000 ? period_ns * 4 : 20000000);
    rt_hist_init(&rt_compute_hist, period_ns * 4 > 20000000 ? period_ns * 4 : 20000000);
    rt_hist_init(&rt_latency_hist, period_ns * 4 > 20000000 ? period_ns * 4 : 20000000);
    if (logging)
        memset(rt_log, 0, (size_t)n * sizeof rt_log[0]);
    fc_rng_seed(&level_rng, 1);
    jac_from = n - n / 5; /* identified dw/dT: mean over the last 20 % */

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = rt_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    pc.period = ts;
    pc.counts_per_rev = o.cpr;
    pc.device = o.device;
    if (fc_port_open(&pc) != 0) {
        fprintf(stderr, "%s: the port did not open\n", rt_prog);
        fc_port_close();
        return 1;
    }
    if (fc_port_read_count(&last_count) != 0) {
        fprintf(stderr, "%s: the port gave no initial encoder reading\n", rt_prog);
        fc_port_close();
        return 1;
    }

    /* ---------------- the timed loop: no I/O, no allocation ---------------- */
    t0 = rt_now() + period_ns;
    for (k = 0; k < n && !rt_stop; ++k) {
        int64_t deadline = t0 + k * period_ns, start, end, latency;
        rt_sleep_until(deadline);
        if (rt_stop)
            break;
        start = rt_now();
        latency = start - deadline;
        if (latency > period_ns)
            ++misses;
        if (k > 0)
            rt_hist_add(&rt_period_hist, start - prev_start);
        prev_start = start;

        if (fc_port_read_count(&count) == 0) {
            /* w(k) = 2 pi (count(k) - count(k-g)) / (cpr g Ts), as fc_sensor.c for g = 1 */
            velocity = (double)(count - last_count) * RT_TWO_PI / (o.cpr * (ts * (double)gap));
            last_count = count;
            gap = 1;
            read_streak = 0;
        } else {
            velocity = NAN; /* the core commands 0 N*m and raises FC_FAULT_NONFINITE_INPUT */
            ++read_failures;
            ++gap;
            if (++read_streak >= RT_MAX_READ_FAILURES)
                stop_reason = "the encoder failed to read 3 times in a row";
        }
        reference = rt_reference_at(&o, (double)k * ts, &level_rng, &level, &level_block);
        torque = (double)fc_controller_step(&ctrl, (fc_real_t)reference, (fc_real_t)velocity, NULL);
        if (stop_reason)
            torque = 0;
        if (fc_port_write_torque(torque) != 0 && !stop_reason)
            stop_reason = "the torque write failed";
        end = rt_now();

        rt_hist_add(&rt_latency_hist, latency);
        rt_hist_add(&rt_compute_hist, end - start);
        if (o.neurofuzzy && k >= jac_from) {
            jac_sum += (double)ctrl.nfc.jacobian;
            ++jac_n;
        }
        if (logging) {
            rt_record_t *r = &rt_log[k];
            r->reference = reference;
            r->velocity = velocity;
            r->torque = torque;
            r->t1 = (double)ctrl.t1;
            r->t2 = (double)ctrl.t2;
            r->latency_ns = (int32_t)(latency < INT32_MAX ? latency : INT32_MAX);
            r->compute_ns = (int32_t)(end - start < INT32_MAX ? end - start : INT32_MAX);
        }
        done = k + 1;
        if (stop_reason)
            break;
    }
    /* ---------------- end of the timed loop ---------------- */
    fc_port_write_torque(0);
    fc_port_close();
    if (rt_stop && !stop_reason)
        stop_reason = "stopped by a signal";

    /* report */
    printf("fricomp_rt: %s controller, %s reference (amplitude %g rad/s), %g Hz (Ts = %g ms), %lld of %lld samples"
           ", cpr %.0f\n",
           o.neurofuzzy ? "neurofuzzy" : "pi",
           o.reference == REF_STEP ? "step" : (o.reference == REF_SINE ? "sine" : "levels"), o.amplitude, o.rate,
           ts * 1e3, (long long)done, (long long)n, o.cpr);
    printf("scheduling: %s\n", sched_note);
    printf("memory: %s\n", lock_note);
    printf("timing [us]           median         p99         max\n");
    if (rt_period_hist.count > 0)
        printf("period         %12.3f %11.3f %11.3f\n", rt_hist_quantile(&rt_period_hist, 0.5) * 1e-3,
               rt_hist_quantile(&rt_period_hist, 0.99) * 1e-3, (double)rt_period_hist.max * 1e-3);
    if (rt_compute_hist.count > 0) {
        printf("compute        %12.3f %11.3f %11.3f\n", rt_hist_quantile(&rt_compute_hist, 0.5) * 1e-3,
               rt_hist_quantile(&rt_compute_hist, 0.99) * 1e-3, (double)rt_compute_hist.max * 1e-3);
        printf("latency        %12.3f %11.3f %11.3f\n", rt_hist_quantile(&rt_latency_hist, 0.5) * 1e-3,
               rt_hist_quantile(&rt_latency_hist, 0.99) * 1e-3, (double)rt_latency_hist.max * 1e-3);
    }
    printf("(period: between sample starts; compute: read + controller + write; latency: start after deadline)\n");
    printf("deadline misses: %lld of %lld samples (start more than one period late)\n", (long long)misses,
           (long long)done);
    printf("encoder read failures: %lld\n", (long long)read_failures);
    rt_print_faults(fc_controller_faults(&ctrl));
    printf("last sample: reference %.6g rad/s, velocity %.6g rad/s, torque %.6g N*m\n", reference, velocity, torque);
    if (o.neurofuzzy && jac_n > 0)
        printf("identified dw/dT (NNI, mean over the last 20 %%): %.6g (rad/s)/(N*m); 0.8 of it: --jacobian-min %.6g\n",
               jac_sum / (double)jac_n, 0.8 * jac_sum / (double)jac_n);
    if (stop_reason) {
        printf("stopped early: %s\n", stop_reason);
        if (!rt_stop)
            exit_code = 1;
    }
    fflush(stdout);

    if (logging && rt_write_log(o.log_path, done, ts) != 0) {
        fprintf(stderr, "%s: --log: cannot write '%s': %s\n", rt_prog, o.log_path, strerror(errno));
        exit_code = 1;
    }
    if (o.save_params_path) {
        if (fc_controller_get_params(&ctrl, &params) != FC_OK ||
            fc_rt_params_write(o.save_params_path, &params, err, sizeof err) != 0) {
            fprintf(stderr, "%s: --save-params: '%s': %s\n", rt_prog, o.save_params_path, err);
            exit_code = 1;
        }
    }
    return exit_code;
}
