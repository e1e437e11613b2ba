/**
 * @file port_sim.c
 * @brief fc_port.h implemented by a simulated motor, so that fricomp_rt runs
 *        (and is tested) on any PC without a drive.
 *
 * The motor is the core's own fc_plant_t at the paper preset: J = 0.0143 kg·m²,
 * B = 0.9385 N·m·s/rad (eq. 13), T_max = 10 N·m, Stribeck friction with
 * stiction F_c = 0.3 N·m, F_s = 0.5 N·m, w_s = 0.05 rad/s, delta = 2
 * (src/fricomp/presets.py), 10 RK4 sub-steps per period. The encoder count is
 * count = floor(theta cpr / 2 pi), the same quantiser as fc_sensor.c.
 *
 * Time step: every fc_port_write_torque advances the plant by the NOMINAL
 * period Ts given at open, not by the real time elapsed since the last call.
 * Why:
 *  - the port stays plain C99 without a clock, like the core: time is an input,
 *    and the loop alone owns the clock;
 *  - a run is deterministic and equal, sample for sample, to the core's offline
 *    closed loop fc_sim with an ENCODER sensor of the same resolution, so a test
 *    can check the loop's plumbing (counts -> velocity -> controller -> torque)
 *    exactly against an independent path (tests/test_realtime.py does);
 *  - the price: scheduling jitter does not disturb this motor. A real motor
 *    holds a late torque command longer, and its velocity, differentiated over
 *    the nominal Ts, is then off by the ratio of the true interval to Ts. The
 *    loop measures and reports that jitter instead (deadline misses, period
 *    statistics), and docs/control-rate.md gives the margins it eats into.
 *
 * --device: NULL, "" or "sim" (the preset above), or "sim:" and a comma list of
 *
 *   nofriction    the linear plant alone (also friction=0)
 *   scale=S       a drive with S x the torques: J, B, the friction levels and the torque
 *                 limit x S (S > 0), so that --torque-limit, --kp and --ki x S control
 *                 it as the nominal one (bit for bit when S is a power of 2)
 *   delay=N       the torque command applied N periods late (0..FC_MAX_DELAY)
 *   lag=T         a first-order current-loop lag of T s (>= 0)
 *
 * e.g. "sim:scale=8,lag=0.002,delay=1". A bad item is one line on stderr and open fails.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fc_port.h"
#include "fricomp.h"

static fc_plant_t sim_plant;
static double sim_period;
static double sim_counts_per_rev;
static int sim_open;

static int sim_bad(const char *item, const char *why)
{
    fprintf(stderr, "port_sim: --device: %s: %s\n", item, why);
    return -1;
}

#define SIM_NOT_AN_ITEM "not an item of the simulated motor (nofriction, friction=0|1, scale=S, delay=N, lag=T)"

/* key=value refused: both named */
static int sim_bad_value(const char *key, const char *value, const char *why)
{
    fprintf(stderr, "port_sim: --device: %s=%s: %s\n", key, value, why);
    return -1;
}

static int sim_real(const char *s, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(s, &end);
    return end == s || *end || errno || !isfinite(*out) ? -1 : 0;
}

/* "sim" or "sim:item,...": the motor's friction, torque scale, delay and lag (the file comment) */
static int sim_parse(const char *device, int *friction, double *scale, int *delay, double *lag)
{
    char spec[256], *item, *next;
    unsigned seen = 0;
    *friction = 1;
    *scale = 1;
    *delay = 0;
    *lag = 0;
    if (!device || !device[0] || strcmp(device, "sim") == 0)
        return 0;
    if (strncmp(device, "sim:", 4) != 0)
        return sim_bad(device, "expected sim or sim:item,... (nofriction, friction=0|1, scale=S, delay=N, lag=T)");
    if (strlen(device + 4) >= sizeof spec)
        return sim_bad(device, "too long");
    strcpy(spec, device + 4);
    for (item = spec; item; item = next) {
        static const char *const keys[] = {"friction", "scale", "delay", "lag"};
        char *eq;
        unsigned k;
        next = strchr(item, ',');
        if (next)
            *next++ = 0;
        eq = strchr(item, '=');
        const char *v = eq ? eq + 1 : "";
        double x;
        if (eq)
            *eq = 0;
        /* an item given twice (nofriction counts as friction) would silently keep the last */
        for (k = 0; k < sizeof keys / sizeof keys[0]; ++k)
            if (strcmp(item, keys[k]) == 0 || (k == 0 && strcmp(item, "nofriction") == 0)) {
                if (seen & (1u << k))
                    return sim_bad(keys[k], "given more than once");
                seen |= 1u << k;
            }
        if (!eq && strcmp(item, "nofriction") == 0)
            *friction = 0;
        else if (eq && strcmp(item, "friction") == 0 && (strcmp(v, "0") == 0 || strcmp(v, "1") == 0))
            *friction = v[0] == '1';
        else if (eq && strcmp(item, "friction") == 0)
            return sim_bad_value("friction", v, "must be 0 or 1");
        else if (eq && strcmp(item, "scale") == 0) {
            /* the scaled torque limit must stay finite: beyond 1e300 it became inf, "no limit", silently */
            if (sim_real(v, &x) != 0 || !(x > 0) || !(x <= 1e300))
                return sim_bad_value("scale", v,
                                     "must be a number > 0 and <= 1e300 (the drive's torques / the paper motor's)");
            *scale = x;
        } else if (eq && strcmp(item, "delay") == 0) {
            if (sim_real(v, &x) != 0 || x != floor(x) || x < 0 || x > FC_MAX_DELAY) {
                fprintf(stderr, "port_sim: --device: delay=%s: must be an integer in [0, %d] periods\n", v,
                        FC_MAX_DELAY);
                return -1;
            }
            *delay = (int)x;
        } else if (eq && strcmp(item, "lag") == 0) {
            if (sim_real(v, &x) != 0 || x < 0)
                return sim_bad_value("lag", v, "must be a time constant >= 0 [s]");
            *lag = x;
        } else
            return eq ? sim_bad_value(item, v, SIM_NOT_AN_ITEM) : sim_bad(item, SIM_NOT_AN_ITEM);
    }
    return 0;
}

int fc_port_open(const fc_port_config_t *cfg)
{
    fc_plant_config_t pc = fc_plant_default_config();
    fc_status_t st;
    int friction, delay;
    double scale, lag;
    const char *field = NULL;
    if (!cfg || !(cfg->period > 0) || !(cfg->counts_per_rev >= 1))
        return -1;
    if (sim_parse(cfg->device, &friction, &scale, &delay, &lag) != 0)
        return FC_PORT_BAD_DEVICE;
    pc.inertia = 0.0143 * scale;
    pc.damping = 0.9385 * scale;
    pc.torque_limit = 10.0 * scale;
    pc.substeps = 10;
    pc.initial_velocity = 0;
    pc.delay = delay;
    pc.torque_lag = lag;
    if (friction) {
        pc.friction.model = FC_FRICTION_STRIBECK;
        pc.friction.positive.coulomb = 0.3 * scale;
        pc.friction.positive.breakaway = 0.5 * scale;
        pc.friction.positive.stribeck_velocity = 0.05;
        pc.friction.positive.stribeck_exponent = 2.0;
        pc.friction.positive.viscous = 0;
        pc.friction.negative = pc.friction.positive;
    }
    /* the core's own rules (a lag or a scale it cannot integrate), named */
    st = fc_plant_validate_period(&pc, cfg->period, &field);
    if (st == FC_OK)
        st = fc_plant_init(&sim_plant, &pc);
    if (st != FC_OK) {
        fprintf(stderr, "port_sim: plant rejected: %s%s%s\n", fc_status_name(st), field ? ": " : "",
                field ? field : "");
        return FC_PORT_BAD_DEVICE; /* a scale or lag of --device that the core cannot integrate */
    }
    sim_period = cfg->period;
    sim_counts_per_rev = cfg->counts_per_rev;
    sim_open = 1;
    return 0;
}

int fc_port_read_count(int64_t *count)
{
    if (!sim_open || !count)
        return -1;
    /* count = floor(theta cpr / 2 pi), as fc_sensor.c */
    *count = (int64_t)floor(sim_plant.position * sim_counts_per_rev / 6.283185307179586);
    return 0;
}

int fc_port_write_torque(double torque)
{
    if (!sim_open)
        return -1;
    /* zero-order hold over one nominal period (see the file comment) */
    fc_plant_step(&sim_plant, torque, 0, sim_period);
    return 0;
}

void fc_port_close(void)
{
    sim_open = 0;
}
