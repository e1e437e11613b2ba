/**
 * @file rt_safety.c
 * @brief The loop's safety supervisor (see rt_safety.h). Plain C99, no clock,
 *        no heap: every decision is a function of the samples handed in.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rt_safety.h"

#define RT_TWO_PI 6.283185307179586
#define RT_FLAG_LATE 1u
#define RT_FLAG_FAILED 2u

static int rt_safety_bad(char *err, size_t n, const char *field, double value, const char *why)
{
    if (err && n)
        snprintf(err, n, "%s = %g: %s", field, value, why);
    return -1;
}

int rt_safety_init(rt_safety_t *s, const rt_safety_config_t *c, int64_t initial_count, char *err, size_t n)
{
    if (!s || !c)
        return rt_safety_bad(err, n, "config", 0, "missing");
    if (!(c->period > 0) || !isfinite(c->period))
        return rt_safety_bad(err, n, "period", c->period, "must be > 0 and finite");
    if (!(c->counts_per_rev >= 1) || !isfinite(c->counts_per_rev))
        return rt_safety_bad(err, n, "counts_per_rev", c->counts_per_rev, "must be >= 1");
    if (!(c->max_velocity > 0))
        return rt_safety_bad(err, n, "max_velocity", c->max_velocity, "must be > 0 (INFINITY: no trip)");
    if (!(c->speed_window >= 0) || !isfinite(c->speed_window))
        return rt_safety_bad(err, n, "speed_window", c->speed_window, "must be >= 0");
    if (c->max_misses < 0)
        return rt_safety_bad(err, n, "max_misses", (double)c->max_misses, "must be >= 0 (0: no limit)");
    if (c->max_read_failures < 0)
        return rt_safety_bad(err, n, "max_read_failures", (double)c->max_read_failures, "must be >= 0 (0: no limit)");
    if (!(c->max_miss_ratio >= 0 && c->max_miss_ratio <= 1))
        return rt_safety_bad(err, n, "max_miss_ratio", c->max_miss_ratio, "must be in [0, 1]");
    if (!(c->max_read_failure_ratio >= 0 && c->max_read_failure_ratio <= 1))
        return rt_safety_bad(err, n, "max_read_failure_ratio", c->max_read_failure_ratio, "must be in [0, 1]");
    if (c->window < 1 || c->window > RT_SAFETY_WINDOW_MAX)
        return rt_safety_bad(err, n, "window", (double)c->window, "must be 1..1048576 samples");
    if (!(c->stall_time >= 0) || !isfinite(c->stall_time))
        return rt_safety_bad(err, n, "stall_time", c->stall_time, "must be >= 0 (0: no stall check)");
    if (!(c->torque_limit > 0))
        return rt_safety_bad(err, n, "torque_limit", c->torque_limit, "must be > 0");

    memset(s, 0, sizeof *s);
    s->cfg = *c;
    /* the window is speed_window, or longer on a coarse encoder: one count over the window
     * (2 pi / (cpr n Ts)) at most a quarter of the limit, so that quantisation never trips it */
    s->speed_n = (int64_t)llround(c->speed_window / c->period);
    if (isfinite(c->max_velocity)) {
        double quantum = 4 * RT_TWO_PI / (c->counts_per_rev * c->max_velocity * c->period);
        if (quantum > (double)s->speed_n)
            s->speed_n = quantum < RT_SAFETY_SPEED_MAX ? (int64_t)ceil(quantum) : RT_SAFETY_SPEED_MAX;
    }
    if (s->speed_n < 1)
        s->speed_n = 1;
    if (s->speed_n > RT_SAFETY_SPEED_MAX - 1)
        s->speed_n = RT_SAFETY_SPEED_MAX - 1;
    s->stall_n = c->stall_time > 0 ? (int64_t)ceil(c->stall_time / c->period - 1e-9) : 0;
    if (c->stall_time > 0 && s->stall_n < 1)
        s->stall_n = 1;
    /* a ratio R stops when the window holds more than floor(R W) events; R = 1 never does */
    s->miss_limit = (int64_t)floor(c->max_miss_ratio * (double)c->window + 1e-9);
    s->fail_limit = (int64_t)floor(c->max_read_failure_ratio * (double)c->window + 1e-9);
    s->initial_count = s->last_good_count = s->stall_count = initial_count;
    s->last_good_k = -1;
    s->trip_k = -1;
    return 0;
}

/* the flags of the sample leaving the window drop out of its counts */
static void rt_safety_window(rt_safety_t *s, unsigned flags)
{
    int64_t i = s->k % s->cfg.window;
    if (s->k >= s->cfg.window) {
        if (s->flags[i] & RT_FLAG_LATE)
            --s->misses_in_window;
        if (s->flags[i] & RT_FLAG_FAILED)
            --s->fails_in_window;
    }
    s->flags[i] = (uint8_t)flags;
    if (flags & RT_FLAG_LATE)
        ++s->misses_in_window;
    if (flags & RT_FLAG_FAILED)
        ++s->fails_in_window;
}

static rt_stop_t rt_safety_trip(rt_safety_t *s, rt_stop_t r, double value)
{
    s->trip_k = s->k;
    s->trip_value = value;
    return r;
}

rt_stop_t rt_safety_sample(rt_safety_t *s, int late, int read_ok, int64_t count, double last_torque)
{
    const rt_safety_config_t *c = &s->cfg;
    rt_stop_t r = RT_STOP_NONE;
    double value = 0;
    int saturated = fabs(last_torque) >= c->torque_limit * (1 - 1e-9);

    rt_safety_window(s, (late ? RT_FLAG_LATE : 0u) | (read_ok ? 0u : RT_FLAG_FAILED));
    s->miss_streak = late ? s->miss_streak + 1 : 0;
    s->fail_streak = read_ok ? 0 : s->fail_streak + 1;

    if (read_ok) {
        /* over-speed: w = 2 pi (count(k) - count(j)) / (cpr (k - j) Ts), j the last good
         * read as of sample k - speed_n (the first reading before the loop counts as j = -1) */
        int64_t jref = s->k - s->speed_n, ref_count = s->initial_count, ref_k = -1;
        if (jref >= 0) {
            ref_count = s->good_count[jref % RT_SAFETY_SPEED_MAX];
            ref_k = s->good_k[jref % RT_SAFETY_SPEED_MAX];
        }
        s->speed =
            fabs((double)(count - ref_count)) * RT_TWO_PI / (c->counts_per_rev * c->period * (double)(s->k - ref_k));
        if (s->speed > s->peak_speed)
            s->peak_speed = s->speed;
        s->last_good_count = count;
        s->last_good_k = s->k;
        /* stall: saturated torque over the last period and the count not moved since the stall began */
        if (saturated && count == s->stall_count)
            ++s->stall_samples;
        else {
            s->stall_samples = 0;
            s->stall_count = count;
        }
    } else if (!saturated) {
        s->stall_samples = 0; /* an unknown count under a torque below the limit ends a stall */
    }
    s->good_count[s->k % RT_SAFETY_SPEED_MAX] = s->last_good_count;
    s->good_k[s->k % RT_SAFETY_SPEED_MAX] = s->last_good_k;

    if (c->max_misses > 0 && s->miss_streak >= c->max_misses)
        r = RT_STOP_DEADLINE_MISSES, value = (double)s->miss_streak;
    else if (s->misses_in_window > s->miss_limit)
        r = RT_STOP_DEADLINE_MISS_RATIO, value = (double)s->misses_in_window;
    else if (c->max_read_failures > 0 && s->fail_streak >= c->max_read_failures)
        r = RT_STOP_READ_FAILURES, value = (double)s->fail_streak;
    else if (s->fails_in_window > s->fail_limit)
        r = RT_STOP_READ_FAILURE_RATIO, value = (double)s->fails_in_window;
    else if (read_ok && s->speed > c->max_velocity)
        r = RT_STOP_OVERSPEED, value = s->speed;
    else if (s->stall_n > 0 && s->stall_samples >= s->stall_n)
        r = RT_STOP_STALL, value = (double)s->stall_samples * c->period;
    if (r != RT_STOP_NONE)
        rt_safety_trip(s, r, value);
    ++s->k;
    return r;
}

const char *rt_stop_name(rt_stop_t r)
{
    switch (r) {
    case RT_STOP_NONE:
        return "none";
    case RT_STOP_DEADLINE_MISSES:
        return "deadline-misses";
    case RT_STOP_DEADLINE_MISS_RATIO:
        return "deadline-miss-ratio";
    case RT_STOP_READ_FAILURES:
        return "read-failures";
    case RT_STOP_READ_FAILURE_RATIO:
        return "read-failure-ratio";
    case RT_STOP_OVERSPEED:
        return "over-speed";
    case RT_STOP_STALL:
        return "stall";
    }
    return "unknown";
}

void rt_safety_describe(const rt_safety_t *s, rt_stop_t r, char *buf, size_t size)
{
    const rt_safety_config_t *c = &s->cfg;
    double t = (double)s->trip_k * c->period, window_s = (double)c->window * c->period;
    switch (r) {
    case RT_STOP_DEADLINE_MISSES:
        snprintf(buf, size,
                 "%.0f samples in a row started more than one period late (--max-misses %lld), at t = %.6g s",
                 s->trip_value, (long long)c->max_misses, t);
        break;
    case RT_STOP_DEADLINE_MISS_RATIO:
        snprintf(buf, size,
                 "%.0f of the last %lld samples (%.6g s) started more than one period late, above "
                 "--max-miss-ratio %g, at t = %.6g s",
                 s->trip_value, (long long)c->window, window_s, c->max_miss_ratio, t);
        break;
    case RT_STOP_READ_FAILURES:
        snprintf(buf, size, "the encoder failed to read %.0f times in a row (--max-read-failures %lld), at t = %.6g s",
                 s->trip_value, (long long)c->max_read_failures, t);
        break;
    case RT_STOP_READ_FAILURE_RATIO:
        snprintf(buf, size,
                 "the encoder failed to read %.0f times in the last %lld samples (%.6g s), above "
                 "--max-read-failure-ratio %g, at t = %.6g s",
                 s->trip_value, (long long)c->window, window_s, c->max_read_failure_ratio, t);
        break;
    case RT_STOP_OVERSPEED:
        snprintf(buf, size,
                 "|w| = %.6g rad/s (the encoder over the last %.6g s) above --max-velocity %g rad/s, at "
                 "t = %.6g s",
                 s->trip_value, (double)s->speed_n * c->period, c->max_velocity, t);
        break;
    case RT_STOP_STALL:
        snprintf(buf, size,
                 "the torque sat at the limit %g N*m for %.6g s while the encoder did not move (a frozen "
                 "encoder or a blocked shaft; --stall-time %g s), at t = %.6g s",
                 c->torque_limit, s->trip_value, c->stall_time, t);
        break;
    default:
        snprintf(buf, size, "no stop");
    }
}
