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
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fc_port.h"
#include "fricomp.h"
#include "params_json.h"
#include "rt_safety.h"

#define RT_TWO_PI 6.283185307179586
#if defined(__has_feature)
#if __has_feature(address_sanitizer) /* clang's spelling of __SANITIZE_ADDRESS__ */
#define RT_CLANG_ASAN 1
#endif
#endif
#ifndef RT_CLANG_ASAN
#define RT_CLANG_ASAN 0
#endif
#define RT_LOG_MAX 300000   /* logged samples at most: 5 min at 1 kHz */
#define RT_HIST_BINS 200000 /* timing histogram bins (see rt_hist_t) */
#define RT_RATE_MAX 1e6     /* Hz: a bound on the option only; the start-up check decides */
#define RT_TRIAL_TIME 0.05  /* s, the start-up timing trial */
/* ns: the trial's period at most (the latency it measures does not depend on the period,
 * so a slow rate need not wait long) */
#define RT_TRIAL_PERIOD_MAX 1000000
#define RT_TRIAL_MAX 50000    /* trial samples at most (RT_TRIAL_TIME at 1 MHz) */
#define RT_TRIAL_ATTEMPTS 3   /* a rate is refused only if every attempt failed: load spikes pass */
#define RT_STEP_LOAD_MAX 0.5  /* the controller step may take this fraction of Ts at most */
#define RT_SPEED_WINDOW 0.005 /* s, averaging of the over-speed velocity */
#define RT_LEVEL_HOLD 0.5     /* s, hold time of the "levels" excitation */
/* the plant the stability warning is about: the paper's motor, eq. (13) */
#define RT_PAPER_J 0.0143
#define RT_PAPER_B 0.9385

/* ------------------------------------------------------------------ options */

typedef enum { REF_STEP, REF_SINE, REF_LEVELS } rt_reference_t;

typedef struct {
    double rate, seconds, amplitude, frequency, step_time, cpr;
    double kp, ki, torque_limit, dither, jacobian_min;
    int neurofuzzy, learn_nfn, learn_nni, priority;
    /* self-commissioning (fc_commission.h): -1 = default (on for neurofuzzy), 0 off, 1 on */
    int commission, plausibility;
    double excite_time, learn_time;
    /* the safety supervisor (rt_safety.h); max_velocity NAN = derived from the amplitude */
    double max_velocity, max_miss_ratio, max_read_failure_ratio, safety_window, stall_time;
    int64_t max_misses, max_read_failures;
    rt_reference_t reference;
    const char *log_path, *params_path, *save_params_path, *device;
} rt_options_t;

static const char *rt_prog = "fricomp_rt";

static void rt_usage(FILE *f)
{
    fprintf(f,
            "usage: fricomp_rt [options]\n"
            "  --rate HZ             control rate (default 1000); refused at start-up if this machine cannot keep it\n"
            "  --seconds S           run length (default 5); Ctrl-C stops early\n"
            "  --controller K        pi | neurofuzzy (default pi); neurofuzzy is the core's recommended configuration\n"
            "                        (fc_controller_recommended_config: NFN 1 1 2, hybrid law, self-commissioning;\n"
            "                        with --commission off the paper's: NFN 3 3 2, indirect law)\n"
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
            "  --commission on|off   neurofuzzy: identify, check, learn, then compensate by itself (default on;\n"
            "                        skipped when --params loads trained parameters)\n"
            "  --excite-time S       commissioning: excitation on its own reference + dither (default 10)\n"
            "  --learn-time S        commissioning: learning on --reference before compensating (default 20)\n"
            "  --plausibility on|off neurofuzzy: implausible readings are flagged and not learned (default on)\n"
            "  --params FILE         load neuro-fuzzy parameters (JSON of save_params); a /2 file also brings\n"
            "                        the gain, PI gains, Jacobian floor and plausibility bound commissioning\n"
            "                        left (--kp, --ki, --jacobian-min given here win over the file's)\n"
            "  --save-params FILE    write the learned parameters after the run\n"
            "  --log FILE.csv        log every sample (written after the run, at most %d samples)\n"
            "  --priority P          SCHED_FIFO priority 1..99, 0 = do not ask (default 80)\n"
            "  --device STR          passed to the port (sim: sim | sim:ITEM,... of nofriction, scale=S (the\n"
            "                        drive's torques / the paper motor's), delay=N periods, lag=T s)\n"
            "safety (every stop writes 0 N*m, closes the port and exits with the status of its reason):\n"
            "  --max-velocity W      over-speed trip [rad/s] on the encoder's velocity over %g ms\n"
            "                        (default 2 |amplitude| + 2)\n"
            "  --max-misses N        stop after N deadline misses in a row, 0 = never (default 10)\n"
            "  --max-miss-ratio R    stop above R x window misses in the window, 1 = never (default 0.05)\n"
            "  --max-read-failures N stop after N failed encoder reads in a row, 0 = never (default 3)\n"
            "  --max-read-failure-ratio R  as --max-miss-ratio, for failed reads (default 0.01)\n"
            "  --safety-window S     the window of both ratios [s] (default 1)\n"
            "  --stall-time S        stop when the torque sits at the limit for S s and the encoder does not\n"
            "                        move, 0 = never (default 1)\n"
            "exit status: 0 done, 1 port failure, 2 invalid option, 3 rate refused at start-up, 4 over-speed,\n"
            "  5 deadline misses, 6 encoder read failures, 7 stall, 8 an output file not written,\n"
            "  128 + n stopped by signal n (130 SIGINT, 143 SIGTERM)\n",
            RT_LOG_MAX, RT_SPEED_WINDOW * 1e3);
}

/* Exit status, one per class of stop (docs/realtime.md, section 5); a signal n gives 128 + n. */
enum {
    RT_EXIT_DONE = 0,      /* the whole --seconds ran */
    RT_EXIT_PORT = 1,      /* the port did not open, gave no first reading, or a write or heartbeat failed */
    RT_EXIT_USAGE = 2,     /* an invalid option or parameter file */
    RT_EXIT_STARTUP = 3,   /* the start-up check refused the rate */
    RT_EXIT_OVERSPEED = 4, /* over-speed trip */
    RT_EXIT_DEADLINE = 5,  /* deadline-miss policy */
    RT_EXIT_ENCODER = 6,   /* encoder read failures */
    RT_EXIT_STALL = 7,     /* torque at the limit, encoder not moving */
    RT_EXIT_OUTPUT = 8     /* --log or --save-params not written */
};

static void rt_bad(const char *option, const char *value, const char *why)
{
    fprintf(stderr, "%s: %s: invalid value '%s' (%s)\n", rt_prog, option, value, why);
    exit(RT_EXIT_USAGE);
}

/* Whether two paths name one file: the same text, or one existing file (a link or another spelling). */
static int rt_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    if (strcmp(a, b) == 0)
        return 1;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/* An output file the run writes at its end: not a directory, in a directory it may create files in
 * (both writers put a temporary file beside it and rename it into place). */
static void rt_check_output(const char *option, const char *path)
{
    struct stat st;
    char dir[4096];
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) : 0;
    if (!path[0])
        rt_bad(option, path, "must name a file");
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        rt_bad(option, path, "is a directory");
    if (n >= sizeof dir)
        rt_bad(option, path, "the path is too long");
    if (!slash)
        strcpy(dir, ".");
    else if (n == 0)
        strcpy(dir, "/");
    else {
        memcpy(dir, path, n);
        dir[n] = 0;
    }
    if (access(dir, W_OK | X_OK) != 0) {
        char why[sizeof dir + 160];
        snprintf(why, sizeof why, "cannot write in %s: %.120s", dir, strerror(errno));
        rt_bad(option, path, why);
    }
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

/* The numeric options of type double: the member each sets, its range and the words of its
 * refusal. RT_ANY takes [lo, hi], RT_ABOVE (lo, hi], RT_WHOLE the whole numbers in [lo, hi].
 * The options that set the controller's configuration (--kp ... --learn-time) are bounded here
 * only as far as this program needs; their limits are the C core's (rt_core_refusal). */
typedef enum { RT_ANY, RT_ABOVE, RT_WHOLE } rt_number_kind_t;

typedef struct {
    const char *name;
    size_t offset; /* of the double in rt_options_t */
    double lo, hi;
    rt_number_kind_t kind;
    const char *why;
} rt_number_option_t;

#define RT_MEMBER(m) offsetof(rt_options_t, m)
static const rt_number_option_t rt_number_options[] = {
    {"--rate", RT_MEMBER(rate), 1, RT_RATE_MAX, RT_ANY, "a rate in Hz, 1..1e6"},
    {"--seconds", RT_MEMBER(seconds), 0, 1e7, RT_ABOVE, "a duration in s, > 0"},
    {"--amplitude", RT_MEMBER(amplitude), -1e6, 1e6, RT_ANY, "a velocity in rad/s"},
    {"--frequency", RT_MEMBER(frequency), 0, 1e6, RT_ABOVE, "a frequency in Hz, > 0"},
    {"--step-time", RT_MEMBER(step_time), 0, 1e7, RT_ANY, "a time in s, >= 0"},
    {"--cpr", RT_MEMBER(cpr), 1, 1e15, RT_WHOLE, "a whole number of counts per revolution, >= 1"},
    {"--kp", RT_MEMBER(kp), -1e6, 1e6, RT_ANY, "a gain <= 1e6"},
    {"--ki", RT_MEMBER(ki), -1e6, 1e6, RT_ANY, "a gain <= 1e6"},
    {"--torque-limit", RT_MEMBER(torque_limit), -1e6, 1e6, RT_ANY, "a torque in N*m, <= 1e6"},
    {"--dither", RT_MEMBER(dither), -1e6, 1e6, RT_ANY, "a torque in N*m, <= 1e6"},
    {"--excite-time", RT_MEMBER(excite_time), -1e7, 1e7, RT_ANY, "a duration in s"},
    {"--learn-time", RT_MEMBER(learn_time), -1e7, 1e7, RT_ANY, "a duration in s"},
    {"--jacobian-min", RT_MEMBER(jacobian_min), -1e9, 1e9, RT_ANY, "a number in (rad/s)/(N*m)"},
    {"--max-velocity", RT_MEMBER(max_velocity), 0, 1e12, RT_ABOVE, "a velocity in rad/s, > 0"},
    {"--max-miss-ratio", RT_MEMBER(max_miss_ratio), 0, 1, RT_ANY, "a fraction 0..1, 1 = no limit"},
    {"--max-read-failure-ratio", RT_MEMBER(max_read_failure_ratio), 0, 1, RT_ANY, "a fraction 0..1, 1 = no limit"},
    {"--safety-window", RT_MEMBER(safety_window), 0, 1e7, RT_ABOVE, "a duration in s, > 0"},
    {"--stall-time", RT_MEMBER(stall_time), 0, 1e7, RT_ANY, "a duration in s, >= 0, 0 = no stall check"},
};
#define RT_N_NUMBER_OPTIONS (sizeof rt_number_options / sizeof rt_number_options[0])

/* The text given for each numeric option (NULL: the default), for refusals that name it. */
static const char *rt_number_given[RT_N_NUMBER_OPTIONS];

/* The controller members the options set, as fc_controller_validate names them. */
static const struct {
    const char *field, *option;
} rt_core_options[] = {
    {"pi.kp", "--kp"},
    {"pi.ki", "--ki"},
    {"pi.output_limit", "--torque-limit"},
    {"dither", "--dither"},
    {"period", "--rate"},
    {"neurofuzzy.jacobian_min", "--jacobian-min"},
    {"neurofuzzy.commission.excite_time", "--excite-time"},
    {"neurofuzzy.commission.learn_time", "--learn-time"},
};

/* A configuration the C core refuses: one line naming the option that set the member, its value
 * and the core's rule (fc_field_rule), exit 2. */
static void rt_core_refusal(fc_status_t st, const char *field)
{
    size_t i, j;
    for (i = 0; field && i < sizeof rt_core_options / sizeof rt_core_options[0]; ++i) {
        if (strcmp(field, rt_core_options[i].field) != 0)
            continue;
        for (j = 0; j < RT_N_NUMBER_OPTIONS; ++j)
            if (strcmp(rt_number_options[j].name, rt_core_options[i].option) == 0)
                break;
        fprintf(stderr, "%s: %s: invalid value '%s' (%s, %s)\n", rt_prog, rt_core_options[i].option,
                j < RT_N_NUMBER_OPTIONS && rt_number_given[j] ? rt_number_given[j] : "its default",
                fc_field_rule(field), fc_status_name(st));
        exit(RT_EXIT_USAGE);
    }
    fprintf(stderr, "%s: controller rejected the options: %s %s (%s)\n", rt_prog, field ? field : "",
            field ? fc_field_rule(field) : "", fc_status_name(st));
    exit(RT_EXIT_USAGE);
}

/* Sets the double option `option` from `value` and returns 1, or returns 0 if it is none of them. */
static int rt_number_option(rt_options_t *o, const char *option, const char *value)
{
    size_t j;
    for (j = 0; j < RT_N_NUMBER_OPTIONS; ++j) {
        const rt_number_option_t *n = &rt_number_options[j];
        double x;
        if (strcmp(option, n->name) != 0)
            continue;
        x = rt_number(option, value, n->lo, n->hi, n->why);
        if ((n->kind == RT_ABOVE && !(x > n->lo)) || (n->kind == RT_WHOLE && x != floor(x)))
            rt_bad(option, value, n->why);
        *(double *)(void *)((char *)o + n->offset) = x;
        rt_number_given[j] = value;
        return 1;
    }
    return 0;
}

/* 1 when the numeric option was given on the command line (not its default). */
static int rt_given(const char *option)
{
    size_t j;
    for (j = 0; j < RT_N_NUMBER_OPTIONS; ++j)
        if (strcmp(rt_number_options[j].name, option) == 0)
            return rt_number_given[j] != NULL;
    return 0;
}

static int64_t rt_count(const char *option, const char *value)
{
    double x = rt_number(option, value, 0, 1e15, "a whole number >= 0, 0 = no limit");
    if (x != floor(x))
        rt_bad(option, value, "a whole number >= 0, 0 = no limit");
    return (int64_t)x;
}

/* The options that take a text value (the numeric ones are rt_number_options). */
static const char *const rt_text_options[] = {
    "--controller", "--reference", "--learn",       "--commission", "--plausibility", "--priority",
    "--log",        "--params",    "--save-params", "--device",     "--max-misses",   "--max-read-failures",
};

/* 1 when `a` is the name of an option (every option takes a value). */
static int rt_known_option(const char *a)
{
    size_t j;
    for (j = 0; j < RT_N_NUMBER_OPTIONS; ++j)
        if (strcmp(rt_number_options[j].name, a) == 0)
            return 1;
    for (j = 0; j < sizeof rt_text_options / sizeof rt_text_options[0]; ++j)
        if (strcmp(rt_text_options[j], a) == 0)
            return 1;
    return 0;
}

static void rt_parse(int argc, char **argv, rt_options_t *o)
{
    int i, j;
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
    o->commission = o->plausibility = -1;
    o->excite_time = (double)fc_commission_default_config().excite_time;
    o->learn_time = (double)fc_commission_default_config().learn_time;
    o->neurofuzzy = 0;
    o->learn_nfn = o->learn_nni = 1;
    o->priority = 80;
    o->reference = REF_STEP;
    o->log_path = o->params_path = o->save_params_path = o->device = NULL;
    o->max_velocity = NAN;
    o->max_misses = 10;
    o->max_miss_ratio = 0.05;
    o->max_read_failures = 3;
    o->max_read_failure_ratio = 0.01;
    o->safety_window = 1;
    o->stall_time = 1;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i], *v;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            rt_usage(stdout);
            exit(0);
        }
        if (strncmp(a, "--", 2) != 0) {
            fprintf(stderr, "%s: %s: unexpected argument (options start with --; see --help)\n", rt_prog, a);
            exit(RT_EXIT_USAGE);
        }
        if (!rt_known_option(a)) { /* named as unknown wherever it is, the last argument too */
            fprintf(stderr, "%s: %s: unknown option (see --help)\n", rt_prog, a);
            exit(RT_EXIT_USAGE);
        }
        /* no value, or the next option where the value should be (--log --seconds 2) */
        if (i + 1 >= argc || rt_known_option(argv[i + 1])) {
            fprintf(stderr, "%s: %s: missing value\n", rt_prog, a);
            exit(RT_EXIT_USAGE);
        }
        v = argv[++i];
        /* every option takes one value, so the options so far are argv[1], argv[3], ... */
        for (j = 1; j + 1 < i; j += 2)
            if (strcmp(argv[j], a) == 0) { /* the last one silently won */
                fprintf(stderr, "%s: %s: given more than once ('%s', then '%s')\n", rt_prog, a, argv[j + 1], v);
                exit(RT_EXIT_USAGE);
            }
        if (rt_number_option(o, a, v))
            continue;
        if (strcmp(a, "--controller") == 0) {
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
        } else if (strcmp(a, "--learn") == 0) {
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
        } else if (strcmp(a, "--commission") == 0 || strcmp(a, "--plausibility") == 0) {
            int on = strcmp(v, "on") == 0;
            if (!on && strcmp(v, "off") != 0)
                rt_bad(a, v, "on or off");
            *(a[2] == 'c' ? &o->commission : &o->plausibility) = on;
        } else if (strcmp(a, "--priority") == 0) {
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
        else if (strcmp(a, "--max-misses") == 0)
            o->max_misses = rt_count(a, v);
        else if (strcmp(a, "--max-read-failures") == 0)
            o->max_read_failures = rt_count(a, v);
        else {
            fprintf(stderr, "%s: %s: unknown option (see --help)\n", rt_prog, a);
            exit(RT_EXIT_USAGE);
        }
    }
    if (!o->neurofuzzy && (o->commission == 1 || o->plausibility == 1))
        rt_bad(o->commission == 1 ? "--commission" : "--plausibility", "on", "needs --controller neurofuzzy");
    /* a neuro-fuzzy controller is never run untrained by accident: it commissions itself */
    o->commission = o->neurofuzzy && o->commission != 0;
    o->plausibility = o->neurofuzzy && o->plausibility != 0;
    if (isnan(o->max_velocity)) { /* twice the fastest reference plus a margin: a shaft beyond it runs away */
        double fastest = fabs(o->amplitude), excite = (double)fc_commission_default_config().excite_amplitude;
        o->max_velocity = 2 * (o->commission && excite > fastest ? excite : fastest) + 2;
    }
    if (llround(o->safety_window * o->rate) > RT_SAFETY_WINDOW_MAX) {
        char v[64];
        snprintf(v, sizeof v, "%g", o->safety_window);
        rt_bad("--safety-window", v, "at most 1048576 samples at this --rate");
    }
    if (!o->neurofuzzy) {
        if (o->params_path)
            rt_bad("--params", o->params_path, "needs --controller neurofuzzy");
        if (o->save_params_path)
            rt_bad("--save-params", o->save_params_path, "needs --controller neurofuzzy");
    }
    /* the outputs are written after the run: what would stop them is refused before the motor turns */
    if (o->log_path && o->params_path && rt_same_file(o->log_path, o->params_path))
        rt_bad("--log", o->log_path, "is the --params file: the log would overwrite it");
    if (o->log_path && o->save_params_path && rt_same_file(o->log_path, o->save_params_path))
        rt_bad("--log", o->log_path, "is also the --save-params file: one output would overwrite the other");
    if (o->log_path)
        rt_check_output("--log", o->log_path);
    if (o->save_params_path)
        rt_check_output("--save-params", o->save_params_path);
}

/* ------------------------------------------------------------------ time */

static fc_port_clock_t rt_port_clock; /* the port's time base (fc_port_clock), when it gave one */

static int64_t rt_now(void)
{
    struct timespec ts;
    if (rt_port_clock.now)
        return rt_port_clock.now();
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static volatile sig_atomic_t rt_stop; /* the signal number that asked to stop, 0 = none */

static void rt_on_signal(int sig)
{
    rt_stop = sig;
}

/* Sleeps until the absolute CLOCK_MONOTONIC time t [ns]; returns early only on a stop request.
 * A deadline already past returns at once without the system call, which costs tens of
 * microseconds on some virtual machines even when it does not sleep. */
static void rt_sleep_until(int64_t t)
{
    struct timespec ts;
    if (rt_port_clock.sleep_until) {
        rt_port_clock.sleep_until(t);
        return;
    }
    if (rt_now() >= t)
        return;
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
        snprintf(tail, sizeof tail, "stable only for Ts < %.2f ms, above %.0f Hz: %s", elimit * 1e3, ceil(1 / elimit),
                 re < 1 ? "stable here, but lightly damped (it rings)" : "unstable here too");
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
    int32_t latency_ns, compute_ns, phase;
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
    printf("controller faults: 0x%x%s%s%s%s%s%s%s%s\n", (unsigned)f,
           f & FC_FAULT_NONFINITE_INPUT ? " NONFINITE_INPUT" : "",
           f & FC_FAULT_NONFINITE_STATE ? " NONFINITE_STATE" : "", f & FC_FAULT_SATURATED ? " SATURATED" : "",
           f & FC_FAULT_IDENTIFICATION ? " IDENTIFICATION" : "",
           f & FC_FAULT_IMPLAUSIBLE_ACCELERATION ? " IMPLAUSIBLE_ACCELERATION" : "",
           f & FC_FAULT_IMPLAUSIBLE_VELOCITY ? " IMPLAUSIBLE_VELOCITY" : "",
           f & FC_FAULT_FROZEN_MEASUREMENT ? " FROZEN_MEASUREMENT" : "",
           f & FC_FAULT_SIGN_INCONSISTENT ? " SIGN_INCONSISTENT" : "");
}

/* Writes the log into a temporary file beside path and renames it into place: a failed write
 * (a full disk) leaves no half log and an earlier file of that name untouched. */
static int rt_write_log(const char *path, int64_t n, double ts)
{
    char tmp[4096 + 8];
    FILE *f;
    int64_t k;
    int ok, fd, saved;
    mode_t mask;
    if (strlen(path) > 4096) {
        errno = ENAMETOOLONG;
        return -1;
    }
    snprintf(tmp, sizeof tmp, "%s.XXXXXX", path);
    fd = mkstemp(tmp);
    if (fd < 0)
        return -1;
    mask = umask(0); /* mkstemp makes 0600; the log gets the usual permissions */
    umask(mask);
    f = fdopen(fd, "w");
    if (!f || fchmod(fd, 0666 & ~mask) != 0) {
        saved = errno;
        if (f)
            fclose(f);
        else
            close(fd);
        unlink(tmp);
        errno = saved;
        return -1;
    }
    fputs("t,reference,velocity,torque,t1,t2,latency_us,compute_us,phase\n", f);
    for (k = 0; k < n; ++k) {
        const rt_record_t *r = &rt_log[k];
        fprintf(f, "%.9g,%.17g,%.17g,%.17g,%.17g,%.17g,%.3f,%.3f,%d\n", (double)k * ts, r->reference, r->velocity,
                r->torque, r->t1, r->t2, r->latency_ns * 1e-3, r->compute_ns * 1e-3, (int)r->phase);
    }
    ok = !ferror(f);
    ok = fclose(f) == 0 && ok;
    if (ok && rename(tmp, path) == 0)
        return 0;
    saved = errno;
    unlink(tmp);
    errno = saved;
    return -1;
}

/* ------------------------------------------------------------------ start-up check */

/* What the start-up check measured, for the refusal line and the report. */
typedef struct {
    double step_median_ns, step_max_ns; /* controller step, per call: median and max of batch means */
    int64_t trial_period_ns, trial_n;   /* the timing trial: its sleep and samples */
    int64_t trial_late;                 /* wake-ups later than the run's Ts */
    double latency_median_ns, latency_max_ns;
    int attempts; /* trials made (a pass ends them) */
    int refused;  /* 0 kept; 1 step too slow; 2 step + wake-up longer than Ts;
                   * 3 more late wake-ups than --max-miss-ratio allows */
} rt_startup_t;

#define RT_STEP_BATCHES 21
#define RT_STEP_BATCH 50

static fc_controller_t rt_scratch; /* a copy of the controller: the check never touches the real one */
static int32_t rt_trial_latency[RT_TRIAL_MAX];

static int rt_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int rt_cmp_i32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return x < y ? -1 : x > y;
}

/* One scratch controller step on the reference and a measurement that keep the
 * learning laws busy (error nonzero, the sign changing). */
static void rt_scratch_step(int64_t i, double amplitude)
{
    double r = (amplitude != 0 ? amplitude : 1) * ((i & 64) ? 1 : -1);
    (void)fc_controller_step(&rt_scratch, (fc_real_t)r, (fc_real_t)(0.5 * r));
}

/* Measures the controller step time and the timer's wake-up latency on this machine
 * at this rate, before the port is opened: the motor never sees a rate that cannot be
 * kept. The trial (50 ms) sleeps min(Ts, 1 ms) from now to an absolute deadline, as the
 * loop does, measures how late it woke, and runs the scratch step: each wake-up is
 * measured on its own, so one stall of the machine is one late sample, not a burst,
 * and its median says what the timer can do. */
static void rt_startup_check(const fc_controller_t *ctrl, const rt_options_t *o, int64_t period_ns, rt_startup_t *r)
{
    double batch[RT_STEP_BATCHES];
    int b, attempt;
    int64_t i, trial_max;
    memset(r, 0, sizeof *r);
    rt_scratch = *ctrl;
    for (b = 0; b < RT_STEP_BATCHES; ++b) {
        int64_t t = rt_now();
        for (i = 0; i < RT_STEP_BATCH; ++i)
            rt_scratch_step(b * RT_STEP_BATCH + i, o->amplitude);
        batch[b] = (double)(rt_now() - t) / RT_STEP_BATCH;
    }
    qsort(batch, RT_STEP_BATCHES, sizeof batch[0], rt_cmp_double);
    r->step_median_ns = batch[RT_STEP_BATCHES / 2];
    r->step_max_ns = batch[RT_STEP_BATCHES - 1];
    if (r->step_median_ns > RT_STEP_LOAD_MAX * (double)period_ns) {
        r->refused = 1;
        return;
    }
    r->trial_period_ns = period_ns < RT_TRIAL_PERIOD_MAX ? period_ns : RT_TRIAL_PERIOD_MAX;
    r->trial_n = (int64_t)(RT_TRIAL_TIME * 1e9) / r->trial_period_ns;
    if (r->trial_n > RT_TRIAL_MAX)
        r->trial_n = RT_TRIAL_MAX;
    trial_max = r->trial_n;
    for (attempt = 1; attempt <= RT_TRIAL_ATTEMPTS && !rt_stop; ++attempt) {
        int64_t limit, n = trial_max, trial_end = rt_now() + (int64_t)(RT_TRIAL_TIME * 1e9);
        r->attempts = attempt;
        r->trial_late = 0;
        /* 50 ms of wall time at most: where a wake-up costs more than the period, fewer samples */
        for (i = 0; i < n && (i == 0 || rt_now() < trial_end); ++i) {
            int64_t deadline = rt_now() + r->trial_period_ns, lat;
            rt_sleep_until(deadline);
            lat = rt_now() - deadline;
            rt_scratch_step(i, o->amplitude);
            rt_trial_latency[i] = (int32_t)(lat < INT32_MAX ? lat : INT32_MAX);
            r->trial_late += lat > period_ns;
        }
        r->trial_n = i;
        qsort(rt_trial_latency, (size_t)r->trial_n, sizeof rt_trial_latency[0], rt_cmp_i32);
        r->latency_median_ns = rt_trial_latency[r->trial_n / 2];
        r->latency_max_ns = rt_trial_latency[r->trial_n - 1];
        /* the run's miss ratio, applied to the trial's wake-ups as if they were the window */
        limit = (int64_t)floor(o->max_miss_ratio * (double)r->trial_n + 1e-9);
        if (r->latency_median_ns + r->step_median_ns > (double)period_ns)
            r->refused = 2;
        else if (r->trial_late > limit)
            r->refused = 3;
        else
            r->refused = 0;
        if (!r->refused)
            return;
    }
}

static void rt_startup_refusal(const rt_options_t *o, const rt_startup_t *r, double ts)
{
    char why[400];
    if (r->refused == 1)
        snprintf(why, sizeof why,
                 "the controller step takes %.3g us (median), more than %.0f %% of the period "
                 "Ts = %.3g us, and the port's read and write need the rest",
                 r->step_median_ns * 1e-3, RT_STEP_LOAD_MAX * 100, ts * 1e6);
    else
        snprintf(why, sizeof why,
                 "in a %.0f ms trial (%d attempts) the timer woke %.3g us late (median; max %.3g us)"
                 " and the controller step takes %.3g us: %s (%lld of %lld wake-ups later than Ts = %.3g us)",
                 RT_TRIAL_TIME * 1e3, r->attempts, r->latency_median_ns * 1e-3, r->latency_max_ns * 1e-3,
                 r->step_median_ns * 1e-3,
                 r->refused == 2 ? "together more than the period"
                                 : "more late wake-ups than --max-miss-ratio allows, the run would be stopped",
                 (long long)r->trial_late, (long long)r->trial_n, ts * 1e6);
    fprintf(stderr,
            "%s: --rate %g: refused, this machine cannot keep it: %s. The port was not opened "
            "(exit %d, stop startup-rate).\n",
            rt_prog, o->rate, why, RT_EXIT_STARTUP);
}

/* ------------------------------------------------------------------ the stop */

/* Why the run ended: a name for scripts, a sentence for people, and the exit status. */
typedef struct {
    const char *name;
    char detail[400];
    int exit_code;
} rt_end_t;

static void rt_end(rt_end_t *e, const char *name, int exit_code, const char *detail)
{
    e->name = name;
    e->exit_code = exit_code;
    snprintf(e->detail, sizeof e->detail, "%s", detail);
}

static int rt_exit_of(rt_stop_t r)
{
    switch (r) {
    case RT_STOP_OVERSPEED:
        return RT_EXIT_OVERSPEED;
    case RT_STOP_DEADLINE_MISSES:
    case RT_STOP_DEADLINE_MISS_RATIO:
        return RT_EXIT_DEADLINE;
    case RT_STOP_READ_FAILURES:
    case RT_STOP_READ_FAILURE_RATIO:
        return RT_EXIT_ENCODER;
    case RT_STOP_STALL:
        return RT_EXIT_STALL;
    case RT_STOP_NONE:
        break;
    }
    return RT_EXIT_DONE;
}

/* The heartbeat is optional: a port that defines no fc_port_heartbeat links, and
 * the weak reference is then NULL (GCC and Clang; see fc_port.h). */
#pragma weak fc_port_heartbeat
#pragma weak fc_port_clock

int main(int argc, char **argv)
{
    static fc_controller_t ctrl;
    static fc_nfc_params_t params;
    static rt_safety_t safety;
    rt_options_t o;
    fc_controller_config_t cc;
    fc_port_config_t pc;
    rt_safety_config_t sc;
    rt_startup_t check;
    rt_end_t end;
    fc_status_t st;
    fc_rng_t level_rng;
    struct sigaction sa;
    char err[256], sched_note[160], lock_note[160], line[400];
    int64_t period_ns, n, k, t0, prev_start = 0, count = 0, last_count, misses = 0, read_failures = 0, gap = 1;
    int64_t level_block = -1, jac_from, jac_n = 0, done = 0, beats = 0;
    double ts, level = 0, jac_sum = 0, reference = 0, velocity = 0, torque = 0, last_torque = 0;
    int exit_code, logging, have_heartbeat = fc_port_heartbeat != NULL, final_write_failed;

    rt_parse(argc, argv, &o);
    period_ns = (int64_t)llround(1e9 / o.rate);
    ts = (double)period_ns * 1e-9; /* the controller's period is exactly the schedule's */
    n = (int64_t)llround(o.seconds * o.rate);
    if (n < 1)
        n = 1;
    logging = o.log_path != NULL;
    if (logging && n > RT_LOG_MAX) {
        fprintf(stderr,
                "%s: --seconds: %g s at %g Hz is %lld samples, more than the log holds (%d); shorten the "
                "run or drop --log\n",
                rt_prog, o.seconds, o.rate, (long long)n, RT_LOG_MAX);
        return RT_EXIT_USAGE;
    }

    /* the controller: the core's recommended configuration (fc_recommended.h, the one
     * fricomp.presets.neurofuzzy_controller is built from: self-commissioning, the hybrid
     * learning law, NFN (1, 1, 2), sgn(e) at rest), with the options on top. With
     * --commission off the paper's configuration (fc_controller_default_config: the
     * indirect law, NFN (3, 3, 2)), whose Jacobian floor the hand-run procedure of
     * docs/realtime.md passes with --jacobian-min: the hybrid law learns only with the gain
     * commissioning identifies. */
    if (o.neurofuzzy && !o.commission) {
        cc = fc_controller_default_config();
        cc.neurofuzzy.sign_at_rest_from_error = 1; /* an encoder at standstill reads exactly 0 */
        cc.neurofuzzy.sign_deadband = (fc_real_t)0.005;
    } else
        cc = fc_controller_recommended_config(1);
    cc.kind = o.neurofuzzy ? FC_CONTROLLER_NEUROFUZZY : FC_CONTROLLER_PI;
    cc.period = (fc_real_t)ts;
    cc.pi.kp = (fc_real_t)o.kp;
    cc.pi.ki = (fc_real_t)o.ki;
    cc.pi.output_limit = (fc_real_t)o.torque_limit;
    cc.dither = (fc_real_t)o.dither;
    cc.neurofuzzy.learn_nfn = o.learn_nfn;
    cc.neurofuzzy.learn_nni = o.learn_nni;
    cc.neurofuzzy.jacobian_min = (fc_real_t)o.jacobian_min;
    cc.neurofuzzy.commission.enable = o.commission;
    cc.neurofuzzy.commission.excite_time = (fc_real_t)o.excite_time;
    cc.neurofuzzy.commission.learn_time = (fc_real_t)o.learn_time;
    cc.neurofuzzy.plausibility.enable = o.plausibility;
    {
        /* and as a neuro-fuzzy controller too: an option the PI does not use is still refused */
        fc_controller_config_t nf = cc;
        const char *field;
        nf.kind = FC_CONTROLLER_NEUROFUZZY;
        st = fc_controller_validate(&cc, &field);
        if (st == FC_OK)
            st = fc_controller_validate(&nf, &field);
        if (st != FC_OK)
            rt_core_refusal(st, field);
    }
    st = fc_controller_init(&ctrl, &cc);
    if (st != FC_OK) {
        fprintf(stderr, "%s: controller rejected the options: %s\n", rt_prog, fc_status_name(st));
        return RT_EXIT_USAGE;
    }
    if (o.params_path) {
        /* a /2 file brings the PI gains and the Jacobian floor commissioning left; an option
         * given on the command line says otherwise on purpose, and wins */
        if (fc_rt_params_read(o.params_path, &params, err, sizeof err) != 0)
            rt_bad("--params", o.params_path, err); /* names the value: sizes, type */
        if (params.has_commissioning) {
            if (rt_given("--kp"))
                params.pi_kp = cc.pi.kp;
            if (rt_given("--ki"))
                params.pi_ki = cc.pi.ki;
            if (rt_given("--jacobian-min"))
                params.jacobian_floor = cc.neurofuzzy.jacobian_min;
        }
        if (fc_rt_params_apply(&ctrl, &params, err, sizeof err) != 0)
            rt_bad("--params", o.params_path, err); /* the controller's limits */
        if (params.has_commissioning) {             /* the stability warning below is about the gains in force */
            o.kp = (double)params.pi_kp;
            o.ki = (double)params.pi_ki;
        }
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
#if defined(__SANITIZE_ADDRESS__) || RT_CLANG_ASAN
    /* AddressSanitizer maps terabytes of shadow memory: locking it all would exhaust RAM */
    snprintf(lock_note, sizeof lock_note, "not locked (an AddressSanitizer build)");
#else
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
        snprintf(lock_note, sizeof lock_note, "locked (mlockall)");
    else
        snprintf(lock_note, sizeof lock_note, "not locked (mlockall: %s)", strerror(errno));
#endif
    /* fault every page the loop touches in now, not in the loop */
    rt_hist_init(&rt_period_hist, period_ns * 4 > 20000000 ? period_ns * 4 : 20000000);
    rt_hist_init(&rt_compute_hist, period_ns * 4 > 20000000 ? period_ns * 4 : 20000000);
    rt_hist_init(&rt_latency_hist, period_ns * 4 > 20000000 ? period_ns * 4 : 20000000);
    if (logging)
        memset(rt_log, 0, (size_t)n * sizeof rt_log[0]);
    memset(&safety, 0, sizeof safety);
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
    if (fc_port_clock == NULL || fc_port_clock(&pc, &rt_port_clock) != 1 || !rt_port_clock.now ||
        !rt_port_clock.sleep_until)
        memset(&rt_port_clock, 0, sizeof rt_port_clock); /* CLOCK_MONOTONIC (half a clock is none) */

    /* before the port opens: can this machine keep the rate at all? */
    rt_startup_check(&ctrl, &o, period_ns, &check);
    if (rt_stop) {
        fprintf(stderr,
                "%s: stopped by %s during the start-up check; the port was not opened (exit %d, stop "
                "signal)\n",
                rt_prog, rt_stop == SIGINT ? "SIGINT" : "SIGTERM", 128 + (int)rt_stop);
        return 128 + (int)rt_stop;
    }
    if (check.refused) {
        rt_startup_refusal(&o, &check, ts);
        return RT_EXIT_STARTUP;
    }

    {
        const int opened = fc_port_open(&pc);
        if (opened == FC_PORT_BAD_DEVICE) {
            /* the port refused --device (it said why): a user error, as any invalid option */
            fprintf(stderr, "%s: --device refused by the port (exit %d, stop port-open)\n", rt_prog, RT_EXIT_USAGE);
            fc_port_close();
            return RT_EXIT_USAGE;
        }
        if (opened != 0) {
            fprintf(stderr, "%s: the port did not open (exit %d, stop port-open)\n", rt_prog, RT_EXIT_PORT);
            fc_port_close();
            return RT_EXIT_PORT;
        }
    }
    if (fc_port_read_count(&last_count) != 0) {
        fprintf(stderr, "%s: the port gave no initial encoder reading (exit %d, stop port-no-reading)\n", rt_prog,
                RT_EXIT_PORT);
        fc_port_write_torque(0);
        fc_port_close();
        return RT_EXIT_PORT;
    }
    sc.period = ts;
    sc.counts_per_rev = o.cpr;
    sc.max_velocity = o.max_velocity;
    sc.speed_window = RT_SPEED_WINDOW;
    sc.max_misses = o.max_misses;
    sc.max_miss_ratio = o.max_miss_ratio;
    sc.max_read_failures = o.max_read_failures;
    sc.max_read_failure_ratio = o.max_read_failure_ratio;
    sc.window = llround(o.safety_window * o.rate) > 0 ? llround(o.safety_window * o.rate) : 1;
    sc.stall_time = o.stall_time;
    sc.torque_limit = o.torque_limit;
    if (rt_safety_init(&safety, &sc, last_count, err, sizeof err) != 0) {
        fprintf(stderr, "%s: the safety supervisor rejected its settings: %s\n", rt_prog, err);
        fc_port_write_torque(0);
        fc_port_close();
        return RT_EXIT_USAGE;
    }
    rt_end(&end, "completed", RT_EXIT_DONE, "the whole run");

    /* ---------------- the timed loop: no I/O, no allocation ---------------- */
    t0 = rt_now() + period_ns;
    for (k = 0; k < n && !rt_stop; ++k) {
        int64_t deadline = t0 + k * period_ns, start, stop_at, latency;
        rt_stop_t why;
        int read_ok, late;
        const char *port_stop = NULL;
        rt_sleep_until(deadline);
        if (rt_stop)
            break;
        start = rt_now();
        latency = start - deadline;
        late = latency > period_ns;
        misses += late;
        if (k > 0)
            rt_hist_add(&rt_period_hist, start - prev_start);
        prev_start = start;

        read_ok = fc_port_read_count(&count) == 0;
        if (read_ok) {
            /* w(k) = 2 pi (count(k) - count(k-g)) / (cpr g Ts), as fc_sensor.c for g = 1 */
            velocity = (double)(count - last_count) * RT_TWO_PI / (o.cpr * (ts * (double)gap));
            last_count = count;
            gap = 1;
        } else {
            velocity = NAN; /* the core commands 0 N*m and raises FC_FAULT_NONFINITE_INPUT */
            ++read_failures;
            ++gap;
        }
        why = rt_safety_sample(&safety, late, read_ok, count, last_torque);
        reference = rt_reference_at(&o, (double)k * ts, &level_rng, &level, &level_block);
        /* a sample that trips is not handed to the controller: what tripped it (a glitch,
         * a run-away) must not be learned, and --save-params saves the networks before it */
        torque =
            why == RT_STOP_NONE ? (double)fc_controller_step(&ctrl, (fc_real_t)reference, (fc_real_t)velocity) : 0.0;
        if (fc_port_write_torque(torque) != 0)
            port_stop = "write-failed";
        else if (have_heartbeat && fc_port_heartbeat((uint32_t)beats) != 0)
            port_stop = "heartbeat-failed";
        else if (have_heartbeat)
            ++beats;
        last_torque = torque;
        stop_at = rt_now();

        rt_hist_add(&rt_latency_hist, latency);
        rt_hist_add(&rt_compute_hist, stop_at - start);
        if (o.neurofuzzy && k >= jac_from) {
            jac_sum += (double)fc_controller_jacobian(&ctrl);
            ++jac_n;
        }
        if (logging) {
            rt_record_t *r = &rt_log[k];
            r->reference = reference;
            r->velocity = velocity;
            r->torque = torque;
            r->t1 = (double)fc_controller_t1(&ctrl);
            r->t2 = (double)fc_controller_t2(&ctrl);
            r->phase = (int32_t)fc_controller_phase(&ctrl);
            r->latency_ns = (int32_t)(latency < INT32_MAX ? latency : INT32_MAX);
            r->compute_ns = (int32_t)(stop_at - start < INT32_MAX ? stop_at - start : INT32_MAX);
        }
        done = k + 1;
        if (why != RT_STOP_NONE) {
            rt_safety_describe(&safety, why, line, sizeof line);
            rt_end(&end, rt_stop_name(why), rt_exit_of(why), line);
            break;
        }
        if (port_stop) {
            snprintf(line, sizeof line, "the port's %s failed at t = %.6g s",
                     port_stop[0] == 'w' ? "torque write" : "heartbeat", (double)k * ts);
            rt_end(&end, port_stop, RT_EXIT_PORT, line);
            break;
        }
    }
    /* ---------------- end of the timed loop ---------------- */
    final_write_failed = fc_port_write_torque(0) != 0;
    fc_port_close();
    if (rt_stop) {
        snprintf(line, sizeof line, "%s at t = %.6g s", rt_stop == SIGINT ? "SIGINT" : "SIGTERM", (double)done * ts);
        rt_end(&end, "signal", 128 + (int)rt_stop, line);
    }

    /* report */
    printf("fricomp_rt: %s controller, %s reference (amplitude %g rad/s), %g Hz (Ts = %g ms), %lld of %lld samples"
           ", cpr %.0f\n",
           o.neurofuzzy ? "neurofuzzy" : "pi",
           o.reference == REF_STEP ? "step" : (o.reference == REF_SINE ? "sine" : "levels"), o.amplitude, o.rate,
           ts * 1e3, (long long)done, (long long)n, o.cpr);
    printf("scheduling: %s\n", sched_note);
    printf("memory: %s\n", lock_note);
    printf("start-up check: controller step %.3f us (median, %.2f %% of Ts; max %.3f us); trial %lld samples at "
           "%g us: wake-up latency median %.3f us, max %.3f us, %lld later than Ts (attempt %d): rate kept\n",
           check.step_median_ns * 1e-3, 100 * check.step_median_ns / (double)period_ns, check.step_max_ns * 1e-3,
           (long long)check.trial_n, (double)check.trial_period_ns * 1e-3, check.latency_median_ns * 1e-3,
           check.latency_max_ns * 1e-3, (long long)check.trial_late, check.attempts);
    printf("safety: --max-velocity %g rad/s (over %g ms), --max-misses %lld, --max-miss-ratio %g, "
           "--max-read-failures %lld, --max-read-failure-ratio %g, --safety-window %g s (%lld samples), "
           "--stall-time %g s\n",
           o.max_velocity, (double)safety.speed_n * ts * 1e3, (long long)o.max_misses, o.max_miss_ratio,
           (long long)o.max_read_failures, o.max_read_failure_ratio, o.safety_window, (long long)sc.window,
           o.stall_time);
    if (rt_port_clock.now)
        printf("clock: the port's (fc_port_clock), not CLOCK_MONOTONIC\n");
    if (have_heartbeat)
        printf("heartbeat: %lld beats (fc_port_heartbeat)\n", (long long)beats);
    else
        printf("heartbeat: none (the port defines no fc_port_heartbeat)\n");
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
    printf("peak |w| over %g ms: %.6g rad/s\n", (double)safety.speed_n * ts * 1e3, safety.peak_speed);
    rt_print_faults(fc_controller_faults(&ctrl));
    printf("last sample: reference %.6g rad/s, velocity %.6g rad/s, torque %.6g N*m\n", reference, velocity, torque);
    if (o.neurofuzzy && jac_n > 0)
        printf("identified dw/dT (NNI, mean over the last 20 %%): %.6g (rad/s)/(N*m); 0.8 of it: --jacobian-min %.6g\n",
               jac_sum / (double)jac_n, 0.8 * jac_sum / (double)jac_n);
    if (o.neurofuzzy) {
        const fc_identification_t *id = fc_controller_identification(&ctrl);
        printf("commissioning: %s, phase %s (%s), %.6g s left; identified gain %.6g (rad/s)/(N*m) at lag %d, "
               "horizon gain %.6g, NNI %.6g; Jacobian floor %.6g; PI gains x %.3g (%d excitations started again "
               "after a run-away both ways)\n",
               o.commission ? "on" : "off", fc_phase_name(fc_controller_phase(&ctrl)),
               fc_commission_reason_name(fc_controller_commission_reason(&ctrl)),
               (double)fc_controller_commission_time_left(&ctrl), (double)id->gain, (int)id->peak_lag,
               (double)id->horizon_gain, (double)id->nni_jacobian, (double)fc_controller_jacobian_floor(&ctrl),
               (double)id->pi_scale, (int)id->retries);
        printf("actuator lag %.6g s identified (the PI's part led by lag_lead %.3g x lag / period)\n", (double)id->lag,
               (double)fc_controller_config(&ctrl)->neurofuzzy.lag_lead);
        if (o.params_path) /* this run identified nothing: what the file brought instead */
            printf("parameters: %s, %s\n", o.params_path,
                   params.has_commissioning ? "with what commissioning found"
                                            : "format /1: the weights only (the loop's own gain, PI and floor kept)");
        if (o.params_path && params.has_commissioning)
            printf("  loaded: plant gain %.6g (rad/s)/(N*m), Kp %.6g, Ki %.6g, Jacobian floor %.6g, plausibility "
                   "bound %.6g rad/s per sample, viscous %.6g N*m*s/rad, actuator lag %.6g s\n",
                   (double)params.plant_gain, (double)params.pi_kp, (double)params.pi_ki, (double)params.jacobian_floor,
                   (double)params.max_velocity_step, (double)params.viscous, (double)params.lag);
    }
    printf("final command: 0 N*m written%s, port closed\n",
           final_write_failed ? " (the write FAILED: the port's close must zero the drive)" : "");
    printf("stop: %s: %s\n", end.name, end.detail);
    exit_code = end.exit_code;

    if (logging && rt_write_log(o.log_path, done, ts) != 0) {
        fprintf(stderr, "%s: --log: cannot write '%s': %s\n", rt_prog, o.log_path, strerror(errno));
        if (exit_code == RT_EXIT_DONE)
            exit_code = RT_EXIT_OUTPUT;
    }
    if (o.save_params_path) {
        if (fc_controller_get_params(&ctrl, &params) != FC_OK ||
            fc_rt_params_write(o.save_params_path, &params, err, sizeof err) != 0) {
            fprintf(stderr, "%s: --save-params: '%s': %s\n", rt_prog, o.save_params_path, err);
            if (exit_code == RT_EXIT_DONE)
                exit_code = RT_EXIT_OUTPUT;
        }
    }
    printf("exit status: %d\n", exit_code);
    fflush(stdout);
    return exit_code;
}
