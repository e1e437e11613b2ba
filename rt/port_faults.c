/**
 * @file port_faults.c
 * @brief fc_port.h around the simulated motor of port_sim.c, with faults
 *        injected on purpose: the port that tests every stop of the loop.
 *
 *     make -C rt faults      ->  rt/build/fricomp_rt_faults
 *     rt/build/fricomp_rt_faults --device 'faults:read_fail=every:2'
 *
 * --device is "faults" (the simulated motor, no fault) or "faults:" and a comma
 * list of key=value:
 *
 *   read_fail=S        the encoder read fails (returns -1)
 *   freeze=S           the read returns the count of the last read before the
 *                      fault began (a stuck encoder or a frozen bus frame)
 *   glitch=S           the read returns the count + glitch_counts (one bad frame;
 *                      the true position is not changed)
 *   delay=S            the read sleeps delay_us first (a slow bus)
 *   write_fail=S       the torque write fails (returns -1; the torque is not applied)
 *   heartbeat_fail=S   fc_port_heartbeat fails
 *   glitch_counts=G    default 100000, |G| <= 1e15
 *   delay_us=D         default 2000, at most 1e7 (10 s)
 *   torque_sign=-1     the motor turns the other way (a swapped motor lead): run-away
 *   friction=0         the linear plant alone (port_sim's sim:nofriction)
 *   scale=S, lag=T, torque_delay=N   the simulated motor's torque scale, current-loop lag
 *                      and transport delay (port_sim's scale, lag and delay items)
 *   open_fail=1        fc_port_open fails
 *   seed=N             of the ratio schedules (default 1)
 *   clock=sim          the loop runs on this port's simulated clock (fc_port_clock), not
 *                      CLOCK_MONOTONIC: time advances only by the loop's sleeps to its
 *                      deadlines and by the delays above, so a deadline is missed exactly
 *                      when a delay makes it late, whatever the machine's load (default real)
 *
 * A schedule S says which calls of that function are hit, by their index from 0
 * (the loop's first read, before its first sample, is read 0; sample k makes read
 * k + 1, write k and heartbeat k; the loop's final 0 N·m is one more write):
 *
 *   never | every:N (indices N-1, 2N-1, ...) | ratio:R (each with probability R,
 *   seeded) | at:K (K and every later one) | at:K+M (K .. K+M-1)
 *
 * fc_port_close prints one line to stderr with what happened, so a test can see
 * that the run ended on 0 N·m and closed the port:
 *
 *   port_faults: closed: reads 101 (failed 0, frozen 0, glitched 0, delayed 0), writes 101 (failed 0),
 *   heartbeats 100 (failed 0), last torque 0 N*m
 *
 * A test port, not a production one: it sleeps with nanosleep (so it is POSIX,
 * not plain C99) and prints in close.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <stdlib.h>
#include <time.h>

/* the simulated motor, under other names: this file is the port, port_sim.c its plant */
#define fc_port_open sim_port_open
#define fc_port_read_count sim_port_read_count
#define fc_port_write_torque sim_port_write_torque
#define fc_port_close sim_port_close
#include "port_sim.c"
#undef fc_port_open
#undef fc_port_read_count
#undef fc_port_write_torque
#undef fc_port_close

int fc_port_open(const fc_port_config_t *cfg);
int fc_port_read_count(int64_t *count);
int fc_port_write_torque(double torque);
void fc_port_close(void);
int fc_port_heartbeat(uint32_t beat);
int fc_port_clock(const fc_port_config_t *cfg, fc_port_clock_t *clock);

typedef enum { SCHED_NEVER, SCHED_EVERY, SCHED_RATIO, SCHED_AT } faults_kind_t;

typedef struct {
    faults_kind_t kind;
    int64_t a, b; /* every: N; at: K, M (M < 0: for ever) */
    double ratio;
    fc_rng_t rng;
} faults_sched_t;

enum { F_READ, F_FREEZE, F_GLITCH, F_DELAY, F_WRITE, F_BEAT, F_COUNT };
static const char *const faults_keys[F_COUNT] = {"read_fail", "freeze",     "glitch",
                                                 "delay",     "write_fail", "heartbeat_fail"};

static faults_sched_t faults_sched[F_COUNT];
static int64_t faults_glitch = 100000, faults_delay_us = 2000, faults_seed = 1;
static double faults_sign = 1, faults_last_torque = 0;
static int faults_open_fail = 0, faults_in_freeze = 0, faults_friction = 1, faults_sim_clock = 0;
static int faults_parsed = 0, faults_parse_status = 0; /* the --device string is parsed once */
static int64_t faults_now_ns = 0;                      /* the simulated clock (clock=sim) */
static int64_t faults_hold = 0, faults_last_count = 0;
static int64_t n_read, n_write, n_beat, n_read_failed, n_frozen, n_glitched, n_delayed, n_write_failed, n_beat_failed;

static int faults_hit(faults_sched_t *s, int64_t i)
{
    switch (s->kind) {
    case SCHED_NEVER:
        return 0;
    case SCHED_EVERY:
        return (i + 1) % s->a == 0;
    case SCHED_RATIO:
        return (double)fc_rng_uniform(&s->rng) < s->ratio;
    case SCHED_AT:
        return i >= s->a && (s->b < 0 || i - s->a < s->b); /* not a + b: at:K+M may overflow */
    }
    return 0;
}

static int faults_bad(const char *item, const char *why)
{
    fprintf(stderr, "port_faults: --device: '%s': %s\n", item, why);
    return -1;
}

/* The largest |glitch_counts| and delay_us: a count + glitch and the simulated clock's ns stay far
 * from int64's range (an overflow there was undefined behaviour). */
#define FAULTS_GLITCH_MAX 1000000000000000LL
#define FAULTS_DELAY_US_MAX 10000000LL

static int faults_int_in(const char *s, int64_t lo, int64_t hi, int64_t *out)
{
    char *end;
    long long v;
    errno = 0;
    v = strtoll(s, &end, 10);
    if (end == s || *end || errno || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static int faults_int(const char *s, int64_t lo, int64_t *out)
{
    return faults_int_in(s, lo, INT64_MAX, out);
}

static int faults_parse_sched(const char *v, faults_sched_t *s)
{
    char *end;
    if (strcmp(v, "never") == 0) {
        s->kind = SCHED_NEVER;
        return 0;
    }
    if (strncmp(v, "every:", 6) == 0) {
        s->kind = SCHED_EVERY;
        return faults_int(v + 6, 1, &s->a);
    }
    if (strncmp(v, "ratio:", 6) == 0) {
        s->kind = SCHED_RATIO;
        errno = 0;
        s->ratio = strtod(v + 6, &end);
        return end == v + 6 || *end || errno || !(s->ratio >= 0 && s->ratio <= 1) ? -1 : 0;
    }
    if (strncmp(v, "at:", 3) == 0) {
        char buf[64];
        const char *plus = strchr(v + 3, '+');
        s->kind = SCHED_AT;
        s->b = -1;
        if (!plus)
            return faults_int(v + 3, 0, &s->a);
        if ((size_t)(plus - (v + 3)) >= sizeof buf)
            return -1;
        memcpy(buf, v + 3, (size_t)(plus - (v + 3)));
        buf[plus - (v + 3)] = 0;
        return faults_int(buf, 0, &s->a) || faults_int(plus + 1, 1, &s->b) ? -1 : 0;
    }
    return -1;
}

/* the simulated motor's items (port_sim.c) that this port passes on: "scale=...,lag=..." */
static char faults_motor[160];

/* key=value appended to faults_motor; -1 when too long */
static int faults_motor_item(const char *key, const char *v)
{
    size_t n = strlen(faults_motor);
    int w = snprintf(faults_motor + n, sizeof faults_motor - n, ",%s=%s", key, v);
    return w < 0 || (size_t)w >= sizeof faults_motor - n ? -1 : 0;
}

/* "faults" or "faults:key=value,...": the settings above, and whether the plant has friction */
static int faults_parse(const char *device, int *friction)
{
    char spec[512], *item, *save = NULL;
    const char *seen[64]; /* the keys so far: one given twice would silently keep the last */
    int i, n_seen = 0;
    for (i = 0; i < F_COUNT; ++i)
        faults_sched[i].kind = SCHED_NEVER;
    *friction = 1;
    faults_motor[0] = 0;
    if (!device || !device[0] || strcmp(device, "faults") == 0)
        return 0;
    if (strncmp(device, "faults:", 7) != 0)
        return faults_bad(device, "expected faults or faults:key=value,...");
    if (strlen(device + 7) >= sizeof spec)
        return faults_bad(device, "too long");
    strcpy(spec, device + 7);
    for (item = strtok_r(spec, ",", &save); item; item = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(item, '=');
        const char *v;
        if (!eq)
            return faults_bad(item, "expected key=value");
        *eq = 0;
        v = eq + 1;
        for (i = 0; i < n_seen; ++i)
            if (strcmp(seen[i], item) == 0)
                return faults_bad(item, "given more than once");
        if (n_seen < (int)(sizeof seen / sizeof seen[0]))
            seen[n_seen++] = item;
        for (i = 0; i < F_COUNT; ++i)
            if (strcmp(item, faults_keys[i]) == 0)
                break;
        if (i < F_COUNT) {
            if (faults_parse_sched(v, &faults_sched[i]) != 0)
                return faults_bad(v, "a schedule: never, every:N, ratio:R, at:K or at:K+M");
        } else if (strcmp(item, "glitch_counts") == 0) {
            if (faults_int_in(v, -FAULTS_GLITCH_MAX, FAULTS_GLITCH_MAX, &faults_glitch) != 0)
                return faults_bad(v, "glitch_counts: an integer, |G| <= 1e15");
        } else if (strcmp(item, "delay_us") == 0) {
            if (faults_int_in(v, 0, FAULTS_DELAY_US_MAX, &faults_delay_us) != 0)
                return faults_bad(v, "delay_us: an integer 0..1e7 (10 s)");
        } else if (strcmp(item, "seed") == 0) {
            if (faults_int(v, 0, &faults_seed) != 0)
                return faults_bad(v, "seed: an integer >= 0");
        } else if (strcmp(item, "torque_sign") == 0) {
            if (strcmp(v, "1") != 0 && strcmp(v, "-1") != 0)
                return faults_bad(v, "torque_sign: 1 or -1");
            faults_sign = atof(v);
        } else if (strcmp(item, "clock") == 0) {
            if (strcmp(v, "real") != 0 && strcmp(v, "sim") != 0)
                return faults_bad(v, "clock: real or sim");
            faults_sim_clock = v[0] == 's';
        } else if (strcmp(item, "scale") == 0 || strcmp(item, "lag") == 0 || strcmp(item, "torque_delay") == 0) {
            /* checked by port_sim when the port opens */
            if (faults_motor_item(item[0] == 't' ? "delay" : item, v) != 0)
                return faults_bad(item, "the motor's items are too long together");
        } else if (strcmp(item, "friction") == 0 || strcmp(item, "open_fail") == 0) {
            if (strcmp(v, "0") != 0 && strcmp(v, "1") != 0)
                return faults_bad(v, "0 or 1");
            if (item[0] == 'f')
                *friction = v[0] == '1';
            else
                faults_open_fail = v[0] == '1';
        } else {
            return faults_bad(
                item,
                "unknown key (read_fail, freeze, glitch, delay, write_fail, heartbeat_fail, "
                "glitch_counts, delay_us, torque_sign, friction, scale, lag, torque_delay, open_fail, seed, clock)");
        }
    }
    for (i = 0; i < F_COUNT; ++i)
        fc_rng_seed(&faults_sched[i].rng, (uint64_t)faults_seed * 1000003u + (uint64_t)i);
    return 0;
}

/* Parses --device on the first call (fc_port_clock or fc_port_open), so a bad one is reported once. */
static int faults_setup(const fc_port_config_t *cfg)
{
    if (!faults_parsed) {
        faults_parsed = 1;
        faults_parse_status = faults_parse(cfg->device, &faults_friction);
    }
    return faults_parse_status;
}

static int64_t faults_clock_now(void)
{
    return faults_now_ns;
}

static void faults_clock_sleep_until(int64_t t)
{
    if (t > faults_now_ns)
        faults_now_ns = t;
}

int fc_port_clock(const fc_port_config_t *cfg, fc_port_clock_t *clock)
{
    if (!cfg || !clock || faults_setup(cfg) != 0 || !faults_sim_clock)
        return 0; /* a bad --device fails at fc_port_open */
    clock->now = faults_clock_now;
    clock->sleep_until = faults_clock_sleep_until;
    return 1;
}

int fc_port_open(const fc_port_config_t *cfg)
{
    fc_port_config_t base;
    if (!cfg || faults_setup(cfg) != 0)
        return FC_PORT_BAD_DEVICE;
    if (faults_open_fail) {
        fprintf(stderr, "port_faults: open fails on purpose (open_fail=1)\n");
        return -1;
    }
    {
        char device[200];
        base = *cfg;
        snprintf(device, sizeof device, "sim:friction=%d%s", faults_friction ? 1 : 0, faults_motor);
        base.device = device;
        return sim_port_open(&base);
    }
}

int fc_port_read_count(int64_t *count)
{
    int64_t i = n_read++, c;
    if (faults_hit(&faults_sched[F_DELAY], i)) {
        struct timespec d;
        d.tv_sec = (time_t)(faults_delay_us / 1000000);
        d.tv_nsec = (long)(faults_delay_us % 1000000) * 1000;
        if (faults_sim_clock)
            faults_now_ns += faults_delay_us * 1000;
        else
            while (nanosleep(&d, &d) != 0 && errno == EINTR) {
            }
        ++n_delayed;
    }
    if (faults_hit(&faults_sched[F_READ], i)) {
        ++n_read_failed;
        return -1;
    }
    if (sim_port_read_count(&c) != 0)
        return -1;
    if (faults_hit(&faults_sched[F_FREEZE], i)) {
        if (!faults_in_freeze)
            faults_hold = faults_last_count;
        faults_in_freeze = 1;
        c = faults_hold;
        ++n_frozen;
    } else {
        faults_in_freeze = 0;
    }
    if (faults_hit(&faults_sched[F_GLITCH], i)) {
        c += faults_glitch;
        ++n_glitched;
    }
    faults_last_count = c;
    *count = c;
    return 0;
}

int fc_port_write_torque(double torque)
{
    int64_t i = n_write++;
    faults_last_torque = torque;
    if (faults_hit(&faults_sched[F_WRITE], i)) {
        ++n_write_failed;
        return -1;
    }
    return sim_port_write_torque(faults_sign * torque);
}

int fc_port_heartbeat(uint32_t beat)
{
    (void)beat;
    if (faults_hit(&faults_sched[F_BEAT], n_beat++)) {
        ++n_beat_failed;
        return -1;
    }
    return 0;
}

void fc_port_close(void)
{
    sim_port_close();
    fprintf(stderr,
            "port_faults: closed: reads %lld (failed %lld, frozen %lld, glitched %lld, delayed %lld), "
            "writes %lld (failed %lld), heartbeats %lld (failed %lld), last torque %.17g N*m\n",
            (long long)n_read, (long long)n_read_failed, (long long)n_frozen, (long long)n_glitched,
            (long long)n_delayed, (long long)n_write, (long long)n_write_failed, (long long)n_beat,
            (long long)n_beat_failed, faults_last_torque);
}
