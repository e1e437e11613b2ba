#include "fc_env.h"
#include "fc_math.h"

static void fc_env_measure(fc_env_t *env)
{
    fc_sim_t *sim = &env->sim;
    env->measured_past = env->measured;
    env->measured = fc_sensor_measure(&sim->sensor, sim->plant.position, sim->plant.velocity,
                                      fc_controller_config(&sim->controller)->period);
}

fc_status_t fc_env_validate(const fc_sim_config_t *cfg, int32_t mode, const char **field)
{
    if (field)
        *field = 0;
    if (!cfg)
        return FC_ERR_NULL;
    if (mode != FC_ENV_ADD_TO_CONTROLLER && mode != FC_ENV_WHOLE_TORQUE)
        return FC_ERR_CONTROLLER;
    return fc_sim_validate(cfg, field);
}

fc_status_t fc_env_init(fc_env_t *env, const fc_sim_config_t *cfg, int32_t mode)
{
    fc_status_t st;
    if (!env || !cfg)
        return FC_ERR_NULL;
    if (mode != FC_ENV_ADD_TO_CONTROLLER && mode != FC_ENV_WHOLE_TORQUE)
        return FC_ERR_CONTROLLER;
    st = fc_sim_init(&env->sim, cfg);
    if (st != FC_OK)
        return st;
    env->mode = mode;
    env->measured = 0;
    fc_env_measure(env);
    env->measured_past = env->measured;
    env->error_integral = 0;
    env->torque_past = 0;
    return FC_OK;
}

void fc_env_step(fc_env_t *env, fc_real_t reference, fc_real_t action, fc_real_t load, fc_env_sample_t *out)
{
    fc_sim_t *sim = &env->sim;
    fc_controller_t *c = &sim->controller;
    fc_real_t dt = fc_controller_config(c)->period, t;
    if (env->mode == FC_ENV_WHOLE_TORQUE) {
        t = FC_ISFINITE(action) ? action : 0;
        out->t1 = out->t2 = 0;
    } else {
        t = fc_controller_step_ff(c, reference, env->measured, fc_sim_feedforward(sim, reference, env->measured),
                                  action);
        out->t1 = fc_controller_t1(c);
        out->t2 = fc_controller_t2(c);
    }
    if (FC_ISFINITE(reference))
        env->error_integral += dt * (reference - env->measured);
    t = fc_plant_step(&sim->plant, t, load, dt);
    ++sim->samples;
    env->torque_past = t;
    fc_env_measure(env);
    out->velocity = sim->plant.velocity;
    out->measured = env->measured;
    out->position = sim->plant.position;
    out->torque = t;
    out->friction = sim->plant.friction_torque;
    out->faults = fc_controller_faults(c);
}

fc_status_t fc_env_step_many(fc_env_t *envs, int32_t count, const fc_real_t *reference, const fc_real_t *action,
                             const fc_real_t *load, fc_env_sample_t *out)
{
    int32_t i;
    if (!envs || !reference || !action || !out)
        return FC_ERR_NULL;
    if (count < 0)
        return FC_ERR_SIZE;
    for (i = 0; i < count; ++i)
        fc_env_step(&envs[i], reference[i], action[i], load ? load[i] : 0, &out[i]);
    return FC_OK;
}
