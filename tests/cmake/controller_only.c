/*
 * A firmware-style user of the installed core: only fc_controller.h, the
 * controller stepped against a motor written here (J dw/dt = T - B w - Tc sgn(w),
 * explicit Euler with 10 sub-steps), no fc_sim. Checks that the precision the
 * consumer sees is the library's, that every torque is finite and within the
 * limit, and that the PI brings the speed to the reference.
 */
#include <math.h>
#include <stdio.h>

#include "fc_controller.h"

static int passed, failed;
#define CHECK(cond)                                                                                                    \
    do {                                                                                                               \
        if (cond) {                                                                                                    \
            ++passed;                                                                                                  \
        } else {                                                                                                       \
            ++failed;                                                                                                  \
            printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                                                     \
        }                                                                                                              \
    } while (0)

int main(void)
{
    static fc_controller_t ctrl; /* static: the state is kilobytes, as on an MCU */
    fc_controller_config_t cfg = fc_controller_default_config();
    const double J = 0.0143, B = 0.9385, Tc = 0.2, reference = 2.0; /* the paper's motor */
    double w = 0.0, max_abs_torque = 0.0;
    int all_finite = 1, k, i;

#ifdef CONSUMER_EXPECTS_FLOAT
    CHECK(sizeof(fc_real_t) == 4);
#else
    CHECK(sizeof(fc_real_t) == 8);
#endif
    CHECK((int)sizeof(fc_real_t) == fc_real_size());
    CHECK(fc_controller_init(&ctrl, &cfg) == FC_OK);

    for (k = 0; k < 10000; ++k) { /* 10 s at the default 1 kHz: a few integral time constants (Kp + B) / Ki */
        double torque = (double)fc_controller_step(&ctrl, (fc_real_t)reference, (fc_real_t)w);
        double h = (double)cfg.period / 10.0;
        all_finite = all_finite && isfinite(torque);
        if (fabs(torque) > max_abs_torque)
            max_abs_torque = fabs(torque);
        for (i = 0; i < 10; ++i) {
            double friction = w > 0 ? Tc : (w < 0 ? -Tc : 0.0);
            w += h * (torque - B * w - friction) / J;
        }
    }
    CHECK(all_finite);
    CHECK(max_abs_torque <= (double)cfg.pi.output_limit * (1.0 + 1e-6));
    CHECK(fabs(w - reference) < 0.01 * reference);

    printf("controller_only (%s): %d passed, %d failed\n", sizeof(fc_real_t) == 4 ? "float" : "double", passed, failed);
    return failed ? 1 : 0;
}
