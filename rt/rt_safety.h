/**
 * @file rt_safety.h
 * @brief The safety supervisor of the real-time loop: decides, once per
 *        sample, whether the run must stop, and why.
 *
 * Plain C99 without a clock, like the core: the loop hands it what it measured
 * for sample k (was the start late, did the encoder read, the count, the torque
 * applied over the last period) and gets back a named stop reason or none.
 * Every check can be switched off on its own (see each field).
 *
 * Checks, in the order they are made each sample:
 *  - deadline misses: stop at max_misses late starts in a row, or when more
 *    than max_miss_ratio x window of the last window samples started late;
 *  - encoder reads: the same two rules for failed reads (max_read_failures,
 *    max_read_failure_ratio over the same window);
 *  - over-speed: |w| > max_velocity, w the velocity of the encoder averaged
 *    over the last speed_window seconds (a window, so that a coarse encoder's
 *    quantisation does not trip it; a count that jumps still does);
 *  - stall: the torque applied sat at the limit for stall_time seconds while
 *    the count did not change at all (a frozen encoder or a blocked shaft).
 */
#ifndef RT_SAFETY_H
#define RT_SAFETY_H

#include <stddef.h>
#include <stdint.h>

#define RT_SAFETY_WINDOW_MAX 1048576 /* samples in the ratio window at most (1 s at 1 MHz) */
#define RT_SAFETY_SPEED_MAX 8192     /* samples in the over-speed window at most */

/** Why the supervisor stops a run (RT_STOP_NONE: it does not). */
typedef enum {
    RT_STOP_NONE = 0,
    RT_STOP_DEADLINE_MISSES,     /**< max_misses late starts in a row */
    RT_STOP_DEADLINE_MISS_RATIO, /**< too many late starts in the window */
    RT_STOP_READ_FAILURES,       /**< max_read_failures failed reads in a row */
    RT_STOP_READ_FAILURE_RATIO,  /**< too many failed reads in the window */
    RT_STOP_OVERSPEED,           /**< |w| above max_velocity */
    RT_STOP_STALL                /**< torque at the limit, encoder not moving */
} rt_stop_t;

typedef struct {
    double period;                 /**< Ts [s], > 0 */
    double counts_per_rev;         /**< encoder counts per revolution, >= 1 */
    double max_velocity;           /**< [rad/s] > 0; INFINITY = no over-speed trip */
    double speed_window;           /**< [s] averaging of the over-speed velocity, >= 0 (at least one sample; longer
                                    *   on a coarse encoder, so that one count is at most max_velocity / 4) */
    int64_t max_misses;            /**< late starts in a row that stop, >= 0; 0 = no limit */
    double max_miss_ratio;         /**< [0, 1]; late starts in the window above ratio x window stop; 1 = no limit */
    int64_t max_read_failures;     /**< failed reads in a row that stop, >= 0; 0 = no limit */
    double max_read_failure_ratio; /**< [0, 1], as max_miss_ratio for failed reads; 1 = no limit */
    int64_t window;                /**< [samples] of both ratios, 1..RT_SAFETY_WINDOW_MAX */
    double stall_time;             /**< [s] >= 0; 0 = no stall check */
    double torque_limit;           /**< [N·m] > 0, the limit the stall check compares with */
} rt_safety_config_t;

/** State: private by convention; sized at compile time (about 1.2 MB: make it static). */
typedef struct {
    rt_safety_config_t cfg;
    int64_t speed_n, stall_n, miss_limit, fail_limit;
    int64_t k; /* samples seen */
    int64_t miss_streak, fail_streak, misses_in_window, fails_in_window;
    uint8_t flags[RT_SAFETY_WINDOW_MAX];     /* bit 0 late, bit 1 read failed, of sample k mod window */
    int64_t good_count[RT_SAFETY_SPEED_MAX]; /* last good count as of sample j (j mod RT_SAFETY_SPEED_MAX) */
    int64_t good_k[RT_SAFETY_SPEED_MAX];     /* ... and the sample it was read at */
    int64_t initial_count, last_good_count, last_good_k;
    int64_t stall_samples, stall_count;
    double speed;      /* the last windowed |w| [rad/s] */
    double peak_speed; /* max of it over the run */
    int64_t trip_k;    /* sample of the stop, -1 if none */
    double trip_value; /* the figure that tripped */
} rt_safety_t;

/**
 * Checks cfg and starts the supervisor from the encoder's first reading.
 * @return 0, or -1 with a one-line reason in err (naming the field).
 */
int rt_safety_init(rt_safety_t *s, const rt_safety_config_t *cfg, int64_t initial_count, char *err, size_t err_size);

/**
 * One sample.
 * @param late         1 if sample k started more than one period after its deadline
 * @param read_ok      1 if the encoder read succeeded
 * @param count        the count read (ignored when !read_ok)
 * @param last_torque  [N·m] the torque written at sample k-1 (0 before the first)
 * @return the reason to stop now, or RT_STOP_NONE
 */
rt_stop_t rt_safety_sample(rt_safety_t *s, int late, int read_ok, int64_t count, double last_torque);

/** Short stable name of a reason ("over-speed", ...), for the report and scripts. */
const char *rt_stop_name(rt_stop_t r);

/** One sentence on why the supervisor stopped (the figure, the limit, the sample time). */
void rt_safety_describe(const rt_safety_t *s, rt_stop_t r, char *buf, size_t size);

#endif /* RT_SAFETY_H */
