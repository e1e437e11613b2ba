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
 * --device: NULL, "" or "sim" (the preset above), "sim:nofriction" (the linear
 * plant alone).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fc_port.h"
#include "fricomp.h"

static fc_plant_t sim_plant;
static double sim_period;
static double sim_counts_per_rev;
static int sim_open;

int fc_port_open(const fc_port_config_t *cfg)
{
    fc_plant_config_t pc = fc_plant_default_config();
    fc_status_t st;
    int friction = 1;
    if (!cfg || !(cfg->period > 0) || !(cfg->counts_per_rev >= 1))
        return -1;
    if (cfg->device && cfg->device[0] && strcmp(cfg->device, "sim") != 0) {
        if (strcmp(cfg->device, "sim:nofriction") == 0) {
            friction = 0;
        } else {
            fprintf(stderr, "port_sim: unknown --device '%s' (sim, sim:nofriction)\n", cfg->device);
            return -1;
        }
    }
    pc.inertia = 0.0143;
    pc.damping = 0.9385;
    pc.torque_limit = 10.0;
    pc.substeps = 10;
    pc.initial_velocity = 0;
    if (friction) {
        pc.friction.model = FC_FRICTION_STRIBECK;
        pc.friction.positive.coulomb = 0.3;
        pc.friction.positive.breakaway = 0.5;
        pc.friction.positive.stribeck_velocity = 0.05;
        pc.friction.positive.stribeck_exponent = 2.0;
        pc.friction.positive.viscous = 0;
        pc.friction.negative = pc.friction.positive;
    }
    st = fc_plant_init(&sim_plant, &pc);
    if (st != FC_OK) {
        fprintf(stderr, "port_sim: plant rejected: %s\n", fc_status_name(st));
        return -1;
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
