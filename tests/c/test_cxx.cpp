/*
 * The public headers from C++ (tests/c/Makefile builds this with $(CXX) -std=c++11 and -std=c++17,
 * -Wall -Wextra -Werror -pedantic, and links it against the core compiled by $(CC) as C99): every
 * header parses as C++ and declares the core's functions extern "C", so a C++ firmware or
 * application links them. Without the guards the link fails (undefined fc_controller_init(...)).
 */
#include "fc_types.h"
#include "fc_rng.h"
#include "fc_pi.h"
#include "fc_nni.h"
#include "fc_nfn.h"
#include "fc_baselines.h"
#include "fc_commission.h"
#include "fc_controller.h"
#include "fc_recommended.h"
#include "fc_friction.h"
#include "fc_plant.h"
#include "fc_sensor.h"
#include "fc_sim.h"
#include "fc_env.h"
#include "fricomp.h"
#include "check.h"

static fc_controller_t ctrl; // static: kilobytes, as on an MCU

int main()
{
    fc_controller_config_t cfg = fc_controller_recommended_config(1);
    const char *field = 0;
    fc_nfc_params_t params;
    double worst = 0, w = 0;
    CHECK((int)sizeof(fc_real_t) == fc_real_size());
    cfg.pi.output_limit = 2;
    CHECK_STATUS(fc_controller_validate(&cfg, &field), FC_OK);
    CHECK_STATUS(fc_controller_init(&ctrl, &cfg), FC_OK);
    for (int k = 0; k < 3000; ++k) {
        double t = (double)fc_controller_step(&ctrl, (fc_real_t)((k / 500) % 2 ? -1 : 1), (fc_real_t)w);
        worst = fabs(t) > worst ? fabs(t) : worst;
        w += (t - 0.9385 * w) * (0.001 / 0.0143);
    }
    CHECK(worst > 0 && worst <= 2);
    CHECK(fc_controller_phase(&ctrl) == FC_PHASE_EXCITE);
    CHECK_STATUS(fc_controller_get_params(&ctrl, &params), FC_OK);
    CHECK_STATUS(fc_controller_set_params(&ctrl, &params), FC_OK);
    CHECK(fc_controller_phase(&ctrl) == FC_PHASE_COMPENSATE);
    cfg.period = 0;
    CHECK_STATUS(fc_controller_validate(&cfg, &field), FC_ERR_PERIOD);
    CHECK(field != 0 && fc_field_rule(field) != 0);
    {
        static fc_sim_t sim; // the simulator's headers too
        fc_sim_config_t scfg = fc_sim_default_config();
        CHECK_STATUS(fc_sim_init(&sim, &scfg), FC_OK);
    }
    return check_summary(sizeof(fc_real_t) == 4 ? "test_cxx (float)" : "test_cxx (double)");
}
