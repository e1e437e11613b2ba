/*
 * The firmware of docs/firmware.md reduced to its core: one static neuro-fuzzy
 * controller, init once, then one fc_controller_step per period, as a timer interrupt
 * would call it. The motor is a crude model in this file (J dw/dt = T - B w - F_c sgn(w),
 * explicit Euler), so the link holds only what a controller firmware links.
 * bench/bench_footprint.py reads the flash and RAM of the core from this program's link
 * map, and the stack high-water mark of the steps from its output under QEMU.
 */
#include <stdint.h>
#include <stdio.h>

#include "fc_recommended.h"

#define STEPS 4000

static fc_controller_t ctrl; /* static: no heap, sizeof(fc_controller_t) of RAM */

#include "stack_paint.h"

int main(void)
{
    /* the recommended controller (fc_recommended.h), its commissioning shortened so that
     * the STEPS run through every phase: excitation, learning, compensation */
    fc_controller_config_t cfg = fc_controller_recommended_config(1);
    float w = 0, worst = 0;
    uintptr_t ref;
    uint32_t used;
    int k;
    cfg.period = 0.001f;
    cfg.neurofuzzy.commission.excite_time = 1.5f;
    cfg.neurofuzzy.commission.learn_time = 1.0f;
    if (fc_controller_init(&ctrl, &cfg) != FC_OK) {
        printf("result FAIL fc_controller_init\n");
        return 1;
    }
    ref = paint_stack();
    for (k = 0; k < STEPS; ++k) {
        float wd = (k / 1000) % 2 ? -1.0f : 1.0f;
        float t = fc_controller_step(&ctrl, wd, w);
        float f = w > 0 ? 0.3f : (w < 0 ? -0.3f : 0.0f);
        w += (t - 0.9385f * w - f) * (0.001f / 0.0143f);
        if (t > worst || -t > worst)
            worst = t > 0 ? t : -t;
    }
    used = stack_used(ref);
    printf("stack fc_controller_step(neurofuzzy,alone) %lu\n", (unsigned long)used);
    printf("sizeof fc_controller_t %lu\n", (unsigned long)sizeof(fc_controller_t));
    printf("phase %s\n", fc_phase_name(fc_controller_phase(&ctrl)));
    if (fc_controller_phase(&ctrl) != FC_PHASE_COMPENSATE) {
        printf("result FAIL commissioning did not reach FC_PHASE_COMPENSATE\n");
        return 1;
    }
    if (!(worst <= cfg.pi.output_limit)) {
        printf("result FAIL torque beyond the limit\n");
        return 1;
    }
    printf("result ok\n");
    return 0;
}
