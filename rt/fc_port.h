/**
 * @file fc_port.h
 * @brief The hardware port of the real-time loop: the only place where
 *        `fricomp_rt` meets a motor.
 *
 * A port is one C file that implements the four functions below for one drive
 * (a DAQ card, an EtherCAT slave, a serial amplifier, or the simulated motor of
 * port_sim.c). It is bound at link time: `make -C rt PORT=port_mydaq.c` builds
 * the loop around it. The loop calls nothing else, never touches hardware
 * directly and never passes the port a clock: time is the loop's business, the
 * physical I/O is the port's (a port may only offer the loop a time base of its
 * own, fc_port_clock below).
 *
 * Call sequence, from one thread:
 *
 *     fc_port_clock(&cfg, &clock)                 once, if the port defines it
 *     fc_port_open(&cfg)                          once, before the loop
 *     repeat every period Ts:
 *         fc_port_read_count(&count)              start of sample k
 *         fc_port_write_torque(torque)            end of sample k
 *         fc_port_heartbeat(beat)                 after the write, if the port defines it
 *     fc_port_close()                             once, also after any error
 *
 * Rules for an implementation:
 *
 * - read and write are called inside the timed loop: no blocking waits longer
 *   than a small fraction of Ts, no heap allocation, no printing. open and
 *   close run outside it and may do all of these.
 * - The count is the encoder position in counts after quadrature, as a signed
 *   64-bit number that does not wrap: a port whose hardware counter has 16 or
 *   32 bits extends it (add the signed difference of successive raw readings).
 * - The torque is in N·m at the motor shaft. Converting it to the amplifier's
 *   units (volts, amperes, a PWM duty) and clamping it to the amplifier's range
 *   is the port's business; the loop has already limited it to --torque-limit.
 * - close must leave the drive at zero torque (write 0, then disable the
 *   amplifier if it has an enable line), whatever state the loop ended in.
 *   The loop itself writes 0 N·m before it calls close, on every stop.
 */
#ifndef FC_PORT_H
#define FC_PORT_H

#include <stdint.h>

/** What the loop tells the port when it opens it. */
typedef struct {
    double period;         /**< control period Ts [s] the loop will run at, > 0 */
    double counts_per_rev; /**< encoder counts per revolution (after quadrature) the loop assumes, >= 1 */
    const char *device;    /**< the --device string, meaning defined by the port (NULL when not given) */
} fc_port_config_t;

/** fc_port_open's value for a --device string the port refuses (a user error, not a drive failure). */
#define FC_PORT_BAD_DEVICE (-2)

/**
 * Opens the drive: connect, configure the encoder and the amplifier, command
 * zero torque, enable. May print a one-line diagnostic to stderr on failure.
 * @return 0 on success; FC_PORT_BAD_DEVICE when the --device string is refused
 *         (the loop then exits 2, as for any invalid option); another negative
 *         value on any other failure (the loop then exits 1).
 */
int fc_port_open(const fc_port_config_t *cfg);

/**
 * Reads the encoder position.
 * @param count  [counts], written on success only
 * @return 0 on success, a negative value when no valid reading was obtained
 *         (the loop then treats the velocity of this sample as unknown).
 */
int fc_port_read_count(int64_t *count);

/**
 * Applies the torque command until the next call.
 * @param torque  [N·m], finite, |torque| <= the loop's torque limit
 * @return 0 on success, a negative value on failure (the loop then stops).
 */
int fc_port_write_torque(double torque);

/** Commands zero torque and releases the drive. Safe to call after a failed open. */
void fc_port_close(void);

/**
 * OPTIONAL. Tells an external watchdog that the loop is alive: toggle a GPIO
 * line, write the beat to the drive's watchdog register, kick a hardware timer.
 * The watchdog, not this program, must then disable the amplifier when the beats
 * stop (the process hung, died or was killed), which no code in the process can.
 *
 * Called once per sample, after a successful fc_port_write_torque, with
 * beat = 0, 1, 2, ... (the number of earlier beats, wrapping at 2^32). Same rules
 * as read and write: fast, no blocking, no allocation, no printing.
 *
 * A port without a watchdog simply does not define it: the loop declares it a weak
 * symbol (`#pragma weak`, GCC and Clang) and then never calls it; its report says
 * "heartbeat: none".
 * @return 0 on success, a negative value on failure (the loop then stops with
 *         reason heartbeat-failed, exit status 1).
 */
int fc_port_heartbeat(uint32_t beat);

/** A time base: what the loop schedules, measures and sleeps on. */
typedef struct {
    int64_t (*now)(void);           /**< monotonic time [ns] */
    void (*sleep_until)(int64_t t); /**< returns once now() >= t [ns] */
} fc_port_clock_t;

/**
 * OPTIONAL. Gives the loop the port's own time base instead of CLOCK_MONOTONIC,
 * for every deadline, latency, timing figure and the start-up check: a bus with
 * a clock of its own, or a simulated clock that makes a test of the deadline
 * rules independent of the machine's load (port_faults.c's `clock=sim`, in which
 * only the port's injected delays take time).
 *
 * Called once, before the start-up check and fc_port_open, with the same cfg.
 * Weak like fc_port_heartbeat: a port without it leaves it out.
 * @return 1 when *clock was filled (both members non-NULL), 0 to leave the loop
 *         on CLOCK_MONOTONIC.
 */
int fc_port_clock(const fc_port_config_t *cfg, fc_port_clock_t *clock);

#endif /* FC_PORT_H */
