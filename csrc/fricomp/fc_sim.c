#include "fc_sim.h"
#include "fc_math.h"

fc_sim_config_t fc_sim_default_config(void)
{
    fc_sim_config_t cfg;
    cfg.plant = fc_plant_default_config();
    cfg.sensor = fc_sensor_default_config();
    cfg.controller = fc_controller_default_config();
    return cfg;
}

fc_status_t fc_sim_validate(const fc_sim_config_t *cfg, const char **field)
{
    fc_status_t st;
    const char *f = 0;
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    st = fc_plant_validate(&cfg->plant, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_PLANT, FC_PATH_SIM), st);
    st = fc_sensor_validate(&cfg->sensor, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_SENSOR, FC_PATH_SIM), st);
    st = fc_controller_validate(&cfg->controller, &f);
    if (st != FC_OK)
        return fc_reject(field, FC_WIDEN(f, FC_PATH_CONTROLLER, FC_PATH_SIM), st);
    st = fc_plant_validate_period(&cfg->plant, cfg->controller.period, &f);
    if (st != FC_OK)
        return fc_reject(
            field,
            f ? FC_WIDEN(f, FC_PATH_PLANT, FC_PATH_SIM)
              : FC_FIELD(FC_PATH_SIM, "controller.period",
                         "too long for the plant integrator with " FC_STR(FC_MAX_SUBSTEPS) " RK4 sub-steps"),
            st);
    return FC_OK;
}

fc_status_t fc_sim_init(fc_sim_t *sim, const fc_sim_config_t *cfg)
{
    fc_status_t st;
    if (!sim || !cfg)
        return FC_ERR_NULL;
    st = fc_plant_init(&sim->plant, &cfg->plant);
    if (st != FC_OK)
        return st;
    st = fc_sensor_init(&sim->sensor, &cfg->sensor, sim->plant.position);
    if (st != FC_OK)
        return st;
    st = fc_controller_init(&sim->controller, &cfg->controller);
    if (st != FC_OK)
        return st;
    st = fc_plant_check_period(&sim->plant, fc_controller_config(&sim->controller)->period);
    if (st != FC_OK)
        return st;
    sim->samples = 0;
    sim->fault_sample = -1;
    return FC_OK;
}

void fc_sim_restart(fc_sim_t *sim)
{
    fc_plant_reset(&sim->plant);
    fc_sensor_reset(&sim->sensor, sim->plant.position);
    fc_controller_restart(&sim->controller);
    sim->samples = 0;
    sim->fault_sample = -1;
}

void fc_sim_reset(fc_sim_t *sim)
{
    fc_sim_restart(sim);
    fc_controller_reset(&sim->controller);
}

fc_real_t fc_sim_feedforward(const fc_sim_t *sim, fc_real_t reference, fc_real_t measured)
{
    const fc_controller_t *c = &sim->controller;
    if (!fc_controller_needs_feedforward(c))
        return 0;
    return fc_plant_oracle_friction(&sim->plant, fc_controller_pi_preview(c, reference, measured));
}

/* dw(k+1)/dT(k) of the true plant: central difference on two copies of its state.
 * At rest under stiction it is 0 until the perturbed torque breaks away, which is
 * the physical truth the NNI's smooth estimate is compared with. */
static fc_real_t fc_sim_sensitivity(const fc_plant_t *plant, fc_real_t torque, fc_real_t load, fc_real_t dt)
{
    fc_plant_t up = *plant, down = *plant;
    fc_real_t delta = FC_R(1e-4) * (FC_R(1.0) + FC_FABS(torque));
    fc_real_t tu = fc_plant_step(&up, torque + delta, load, dt);
    fc_real_t td = fc_plant_step(&down, torque - delta, load, dt);
    return tu > td ? (up.velocity - down.velocity) / (tu - td) : 0;
}

static fc_status_t fc_sim_loop(fc_sim_t *sim, int32_t n, const fc_real_t *reference, const fc_real_t *torque_in,
                               const fc_real_t *load, const fc_sim_outputs_t *out)
{
    fc_real_t dt;
    int32_t k;
    if (!sim || (!reference && !torque_in) || !out)
        return FC_ERR_NULL;
    dt = fc_controller_config(&sim->controller)->period;
    if (n < 0)
        return FC_ERR_SIZE;
    for (k = 0; k < n; ++k) {
        fc_real_t td = load ? load[k] : 0;
        fc_real_t w = sim->plant.velocity, th = sim->plant.position;
        fc_real_t y = fc_sensor_measure(&sim->sensor, th, w, dt);
        fc_real_t t = torque_in ? torque_in[k]
                                : fc_controller_step_ff(&sim->controller, reference[k], y,
                                                        fc_sim_feedforward(sim, reference[k], y), 0);
        if (out->true_jacobian)
            out->true_jacobian[k] = fc_sim_sensitivity(&sim->plant, t, td, dt);
        fc_plant_step(&sim->plant, t, td, dt);
        if (sim->plant.faults && sim->fault_sample < 0)
            sim->fault_sample = sim->samples;
        if (out->velocity)
            out->velocity[k] = w;
        if (out->measured)
            out->measured[k] = y;
        if (out->position)
            out->position[k] = th;
        if (out->torque)
            out->torque[k] = torque_in ? sim->plant.applied_torque : t;
        if (out->friction)
            out->friction[k] = sim->plant.friction_torque;
        if (!torque_in) {
            const fc_controller_t *c = &sim->controller;
            if (out->t1)
                out->t1[k] = fc_controller_t1(c);
            if (out->t2)
                out->t2[k] = fc_controller_t2(c);
            if (out->nni_output)
                out->nni_output[k] = fc_controller_nni_output(c);
            if (out->jacobian)
                out->jacobian[k] = fc_controller_jacobian(c);
            if (out->faults)
                out->faults[k] = fc_controller_faults(c);
            if (out->phase)
                out->phase[k] = (int32_t)fc_controller_phase(c);
        } else {
            /* open loop: no controller, its signals are defined as 0 */
            if (out->t1)
                out->t1[k] = 0;
            if (out->t2)
                out->t2[k] = 0;
            if (out->nni_output)
                out->nni_output[k] = 0;
            if (out->jacobian)
                out->jacobian[k] = 0;
            if (out->faults)
                out->faults[k] = 0;
            if (out->phase)
                out->phase[k] = FC_PHASE_NONE;
        }
        ++sim->samples;
    }
    return FC_OK;
}

fc_status_t fc_sim_run(fc_sim_t *sim, int32_t n, const fc_real_t *reference, const fc_real_t *load,
                       const fc_sim_outputs_t *out)
{
    if (!reference)
        return FC_ERR_NULL;
    return fc_sim_loop(sim, n, reference, 0, load, out);
}

fc_status_t fc_sim_open_loop(fc_sim_t *sim, int32_t n, const fc_real_t *torque, const fc_real_t *load,
                             const fc_sim_outputs_t *out)
{
    if (!torque)
        return FC_ERR_NULL;
    return fc_sim_loop(sim, n, 0, torque, load, out);
}
