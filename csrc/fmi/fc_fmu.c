/*
 * fc_fmu.c: the thin FMI 2.0 co-simulation layer around the fricomp core.
 *
 * One source for both FMUs; the build (src/fricomp/fmu.py) generates
 * fc_fmu_model.h, which selects the model (FC_FMU_CONTROLLER or FC_FMU_PLANT),
 * holds the configuration the FMU was built with (the bytes of the core's config
 * struct, so every field the importer cannot see keeps its built value), the
 * variable table (value reference -> member of fc_fmu_data_t) and the GUID.
 * modelDescription.xml is generated from the same table, so the two cannot
 * disagree. Everything per sample is the core's own code: fc_controller_step for
 * the controller, fc_plant_step and fc_sensor_measure for the plant.
 *
 * Unlike the core, this layer uses the host: the importer's memory and logger
 * callbacks and vsnprintf for messages. Every error is logged with the name of
 * the variable at fault, whatever the logging switch says.
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fricomp/fricomp.h" /* resolved beside this file in an FMU's sources/, by -I csrc in the build */

/* ---- the model data: parameters, inputs, outputs and the core's state ---- */

#include "fc_fmu_kind.h" /* generated: #define FC_FMU_CONTROLLER 1 or FC_FMU_PLANT 1 */

typedef struct {
#if defined(FC_FMU_CONTROLLER)
    fc_controller_config_t cfg;
    int32_t use_trained_params;                     /* load the parameters baked in at build time */
    fc_real_t reference;                            /* input w_d [rad/s] */
    fc_real_t measured;                             /* input w [rad/s] */
    fc_real_t feedforward;                          /* input added to T1 + T2 before saturation [N·m] */
    int32_t learning;                               /* input: online learning allowed */
    fc_real_t torque, t1, t2, nni_output, jacobian; /* outputs */
    int32_t faults;                                 /* output: FC_FAULT_* bits */
    int32_t phase;                                  /* output: fc_phase_t (self-commissioning; 0 when off) */
    int32_t commission_reason;                      /* output: fc_commission_reason_t */
    fc_controller_t core;
#else
    fc_plant_config_t cfg;
    fc_sensor_config_t sensor_cfg;
    fc_real_t integration_period; /* longest fc_plant_step inside one communication step [s] */
    fc_real_t torque;             /* input T [N·m] */
    fc_real_t load;               /* input T_d [N·m] */
    fc_real_t velocity, position, friction, applied_torque, measured; /* outputs */
    int32_t stuck;                                                    /* output: 1 while stiction holds the shaft */
    int32_t plant_faults;                                             /* output: FC_PLANT_FAULT_* bits (divergence) */
    fc_plant_t core;
    fc_sensor_t sensor;
#endif
} fc_fmu_data_t;

typedef enum { FMU_REAL, FMU_INT32, FMU_UINT32, FMU_ENUM, FMU_BOOL } fmu_type_t;
typedef enum { FMU_PARAMETER, FMU_INPUT, FMU_OUTPUT } fmu_causality_t;

typedef struct {
    fmi2ValueReference vr;
    fmu_type_t type;
    size_t offset;
    fmu_causality_t causality;
    const char *name;
    const char *member; /* the member of fc_fmu_data_t it sets, as written in offsetof ("cfg.pi.kp") */
} fmu_var_t;

#include "fc_fmu_model.h" /* generated: FMU_GUID, FMU_VARS, FMU_CONFIG_BYTES, ... */

typedef char fmu_enum_is_int[(sizeof(fc_controller_kind_t) == sizeof(int32_t)) ? 1 : -1];

/* ---- instance ---- */

typedef enum { ST_INSTANTIATED, ST_INITIALISING, ST_STEPPING, ST_TERMINATED, ST_ERROR } fmu_phase_t;

typedef struct {
    fmu_phase_t phase;
    fmi2Real time;
    fc_fmu_data_t d;
} fmu_state_t;

typedef struct {
    fmi2CallbackFunctions cb;
    char name[128];
    int logging;
    fmu_state_t s;
    fc_fmu_data_t start; /* the start values, to name a rejected parameter */
} fmu_t;

#define FMU_STATE_MAGIC 0x66634d55u /* "fcMU" */

/* FNV-1a over a serialised state's body: fmi2DeSerializeFMUstate refuses bytes that were
   changed after fmi2SerializeFMUstate (a state holds array indices and counters that the
   core trusts; a corrupted one made fmi2DoStep read out of bounds) */
static uint32_t fmu_state_checksum(const unsigned char *bytes, size_t size)
{
    uint32_t h = 2166136261u;
    size_t i;
    for (i = 0; i < size; ++i)
        h = (h ^ bytes[i]) * 16777619u;
    return h;
}

static void fmu_log(const fmu_t *m, fmi2Status status, const char *category, const char *fmt, ...)
{
    char msg[512], escaped[1024];
    size_t i, j = 0;
    va_list ap;
    if (!m || !m->cb.logger)
        return;
    if (status == fmi2OK && !m->logging)
        return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* the message goes as the format itself (importers such as FMPy read no variadic
     * arguments), with '%' doubled so a printf-style logger prints it unchanged */
    for (i = 0; msg[i] && j + 2 < sizeof escaped; ++i) {
        if (msg[i] == '%')
            escaped[j++] = '%';
        escaped[j++] = msg[i];
    }
    escaped[j] = 0;
    m->cb.logger(m->cb.componentEnvironment, m->name, status, category, escaped);
}

static fmi2Status fmu_fail(fmu_t *m, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fmu_log(m, fmi2Error, "logStatusError", "%s", msg);
    return fmi2Error;
}

static const fmu_var_t *fmu_find(fmi2ValueReference vr)
{
    /* value references are the table indices (the generator numbers them so) */
    size_t n = sizeof FMU_VARS / sizeof FMU_VARS[0];
    return vr < n && FMU_VARS[vr].vr == vr ? &FMU_VARS[vr] : 0;
}

static void *fmu_field(fc_fmu_data_t *d, const fmu_var_t *v)
{
    return (char *)d + v->offset;
}

static void fmu_defaults(fc_fmu_data_t *d)
{
    memset(d, 0, sizeof *d);
    memcpy(&d->cfg, FMU_CONFIG_BYTES, sizeof d->cfg);
#if defined(FC_FMU_CONTROLLER)
    d->use_trained_params = FMU_HAS_PARAMS;
    d->learning = 1;
#else
    memcpy(&d->sensor_cfg, FMU_SENSOR_BYTES, sizeof d->sensor_cfg);
    d->integration_period = FMU_INTEGRATION_PERIOD;
#endif
}

static const char *fmu_type_name(fmu_type_t t)
{
    return t == FMU_REAL ? "Real" : t == FMU_BOOL ? "Boolean" : "Integer";
}

/* ---- the model: initialise and step ---- */

#if defined(FC_FMU_CONTROLLER)
#if FMU_HAS_PARAMS
static fc_nfc_params_t fmu_trained_params(void)
{
    fc_nfc_params_t p;
    memcpy(&p, FMU_PARAMS_BYTES, sizeof p);
    return p;
}
#endif

static fc_status_t fmu_model_init(fc_fmu_data_t *d)
{
    fc_status_t st;
    if (d->cfg.kind == FC_CONTROLLER_ORACLE)
        return FC_ERR_CONTROLLER; /* its T2 is the true friction, which a controller FMU cannot know */
    st = fc_controller_init(&d->core, &d->cfg);
#if !FMU_HAS_PARAMS
    if (st == FC_OK && d->use_trained_params)
        st = FC_ERR_PARAMS; /* none were baked in at build time */
#else
    if (st == FC_OK && d->use_trained_params) {
        fc_nfc_params_t p = fmu_trained_params();
        st = fc_controller_set_params(&d->core, &p);
    }
#endif
    d->torque = d->t1 = d->t2 = d->nni_output = d->jacobian = 0;
    d->faults = 0;
    d->phase = st == FC_OK ? (int32_t)fc_controller_phase(&d->core) : 0;
    d->commission_reason = 0;
    return st;
}

static fmi2Status fmu_model_step(fmu_t *m, fmi2Real h)
{
    fc_fmu_data_t *d = &m->s.d;
    fc_real_t period = d->cfg.period;
    if (!(fabs(h - period) <= 1e-9 * period))
        return fmu_fail(m,
                        "fmi2DoStep: communicationStepSize = %.17g s refused: this controller runs at its "
                        "fixed period %.17g s (parameter period)",
                        h, (double)period);
    fc_controller_set_learning(&d->core, d->learning && d->cfg.neurofuzzy.learn_nfn,
                               d->learning && d->cfg.neurofuzzy.learn_nni);
    d->torque = fc_controller_step_extra(&d->core, d->reference, d->measured, d->feedforward);
    d->t1 = fc_controller_t1(&d->core);
    d->t2 = fc_controller_t2(&d->core);
    d->nni_output = fc_controller_nni_output(&d->core);
    d->jacobian = fc_controller_jacobian(&d->core);
    d->faults = (int32_t)fc_controller_faults(&d->core);
    d->phase = (int32_t)fc_controller_phase(&d->core);
    d->commission_reason = (int32_t)fc_controller_commission_reason(&d->core);
    return fmi2OK;
}
#else
static void fmu_plant_outputs(fc_fmu_data_t *d, fc_real_t period)
{
    d->velocity = d->core.velocity;
    d->position = d->core.position;
    d->friction = d->core.friction_torque;
    d->applied_torque = d->core.applied_torque;
    d->stuck = d->core.stuck;
    d->plant_faults = (int32_t)d->core.faults;
    d->measured = fc_sensor_measure(&d->sensor, d->core.position, d->core.velocity, period);
}

static fc_status_t fmu_model_init(fc_fmu_data_t *d)
{
    fc_status_t st;
    if (!(d->integration_period > 0) || !isfinite((double)d->integration_period))
        return FC_ERR_PERIOD;
    st = fc_plant_init(&d->core, &d->cfg);
    if (st == FC_OK) /* as fc_sim_init does with the control period: a stiff plant is refused */
        st = fc_plant_check_period(&d->core, d->integration_period);
    if (st == FC_OK)
        st = fc_sensor_init(&d->sensor, &d->sensor_cfg, d->core.position);
    if (st == FC_OK)
        fmu_plant_outputs(d, d->integration_period);
    return st;
}

static fmi2Status fmu_model_step(fmu_t *m, fmi2Real h)
{
    fc_fmu_data_t *d = &m->s.d;
    double pieces = ceil(h / d->integration_period * (1 - 1e-12));
    int64_t n, k;
    if (!(h > 0) || !isfinite(h))
        return fmu_fail(m, "fmi2DoStep: communicationStepSize = %.17g s must be > 0", h);
    if (!(pieces <= 1e9))
        return fmu_fail(m,
                        "fmi2DoStep: communicationStepSize = %.17g s is more than 1e9 integration periods "
                        "of %.17g s",
                        h, (double)d->integration_period);
    n = pieces < 1 ? 1 : (int64_t)pieces;
    for (k = 0; k < n; ++k)
        fc_plant_step(&d->core, d->torque, d->load, (fc_real_t)(h / (double)n));
    fmu_plant_outputs(d, (fc_real_t)h);
    return fmi2OK;
}
#endif

/* The member of fc_fmu_data_t the C core's validators name ("cfg.pi.kp", NULL if none) and the rule it
 * failed, into buf: the core owns the limits and names the field (fc_types.h, "validator reports"). */
static const char *fmu_core_member(const fc_fmu_data_t *d, char *buf, size_t size, const char **rule)
{
    const char *field = 0, *prefix = "cfg.";
    fc_status_t st;
#if defined(FC_FMU_CONTROLLER)
    st = fc_controller_validate(&d->cfg, &field);
#else
    st = fc_plant_validate_period(&d->cfg, d->integration_period, &field);
    if (st == FC_OK) {
        st = fc_sensor_validate(&d->sensor_cfg, &field);
        prefix = "sensor_cfg.";
    } else if (!field) { /* the period itself: not finite and > 0, or too long for the plant's stiffness */
        *rule = st == FC_ERR_STIFF ? "too long for the plant integrator's sub-steps" : "must be > 0";
        return "integration_period";
    }
#endif
    if (st == FC_OK || !field)
        return 0;
    *rule = fc_field_rule(field);
    snprintf(buf, size, "%s%s", prefix, field);
    return buf;
}

/* The parameter that sets `member`, if one does. */
static const fmu_var_t *fmu_var_of(const char *member)
{
    size_t i, n = sizeof FMU_VARS / sizeof FMU_VARS[0];
    for (i = 0; member && i < n; ++i)
        if (FMU_VARS[i].causality == FMU_PARAMETER && strcmp(FMU_VARS[i].member, member) == 0)
            return &FMU_VARS[i];
    return 0;
}

/* The first parameter whose start value, put back, changes the core's verdict: the one to name
 * when the core names a member no single parameter sets (an array element, trained parameters). */
static const fmu_var_t *fmu_culprit(const fmu_t *m, fc_status_t status)
{
    size_t i, n = sizeof FMU_VARS / sizeof FMU_VARS[0];
    for (i = 0; i < n; ++i) {
        const fmu_var_t *v = &FMU_VARS[i];
        size_t size = v->type == FMU_REAL ? sizeof(fc_real_t) : sizeof(int32_t);
        fc_fmu_data_t *trial;
        fc_status_t st;
        if (v->causality != FMU_PARAMETER)
            continue;
        if (!memcmp((const char *)&m->s.d + v->offset, (const char *)&m->start + v->offset, size))
            continue;
        trial = (fc_fmu_data_t *)m->cb.allocateMemory(1, sizeof *trial);
        if (!trial)
            return 0;
        *trial = m->s.d;
        memcpy((char *)trial + v->offset, (const char *)&m->start + v->offset, size);
        st = fmu_model_init(trial);
        m->cb.freeMemory(trial);
        if (st != status)
            return v;
    }
    return 0;
}

static void fmu_describe(const fmu_t *m, const fmu_var_t *v, char *buf, size_t size)
{
    const void *p = (const char *)&m->s.d + v->offset;
    if (v->type == FMU_REAL)
        snprintf(buf, size, "%.17g", (double)*(const fc_real_t *)p);
    else if (v->type == FMU_UINT32)
        snprintf(buf, size, "%lu", (unsigned long)*(const uint32_t *)p);
    else
        snprintf(buf, size, "%ld", (long)*(const int32_t *)p);
}

/* ---- FMI functions ---- */

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}
const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[])
{
    (void)n;
    (void)categories;
    if (!c)
        return fmi2Error;
    ((fmu_t *)c)->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    fmu_t probe, *m;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory)
        return 0;
    memset(&probe, 0, sizeof probe);
    probe.cb = *functions;
    snprintf(probe.name, sizeof probe.name, "%s", instanceName ? instanceName : "");
    if (!instanceName || !instanceName[0]) {
        fmu_fail(&probe, "fmi2Instantiate: instanceName is empty");
        return 0;
    }
    if (fmuType != fmi2CoSimulation) {
        fmu_fail(&probe, "fmi2Instantiate: fmuType = %d refused: this FMU is for co-simulation only", (int)fmuType);
        return 0;
    }
    if (!fmuGUID || strcmp(fmuGUID, FMU_GUID) != 0) {
        fmu_fail(&probe, "fmi2Instantiate: fmuGUID = %s does not match this FMU's %s", fmuGUID ? fmuGUID : "(null)",
                 FMU_GUID);
        return 0;
    }
    m = (fmu_t *)functions->allocateMemory(1, sizeof *m);
    if (!m) {
        fmu_fail(&probe, "fmi2Instantiate: out of memory");
        return 0;
    }
    *m = probe;
    m->logging = loggingOn ? 1 : 0;
    fmu_defaults(&m->start);
    m->s.d = m->start;
    m->s.phase = ST_INSTANTIATED;
    m->s.time = 0;
    /* the built-in start values are checked by the build; a check here keeps a damaged binary from running */
    {
        fc_fmu_data_t *trial = (fc_fmu_data_t *)functions->allocateMemory(1, sizeof *trial);
        fc_status_t st = FC_ERR_NULL;
        if (trial) {
            *trial = m->start;
            st = fmu_model_init(trial);
            functions->freeMemory(trial);
        }
        if (st != FC_OK) {
            fmu_fail(m, "fmi2Instantiate: the built-in start values are rejected by the C core (%s)",
                     fc_status_name(st));
            functions->freeMemory(m);
            return 0;
        }
    }
    return m;
}

void fmi2FreeInstance(fmi2Component c)
{
    fmu_t *m = (fmu_t *)c;
    if (m)
        m->cb.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    fmu_t *m = (fmu_t *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!m)
        return fmi2Error;
    if (m->s.phase != ST_INSTANTIATED)
        return fmu_fail(m, "fmi2SetupExperiment: only allowed after fmi2Instantiate");
    if (!isfinite(startTime))
        return fmu_fail(m, "fmi2SetupExperiment: startTime = %g is not finite", startTime);
    m->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    fmu_t *m = (fmu_t *)c;
    if (!m)
        return fmi2Error;
    if (m->s.phase != ST_INSTANTIATED)
        return fmu_fail(m, "fmi2EnterInitializationMode: only allowed after fmi2Instantiate or fmi2Reset");
    m->s.phase = ST_INITIALISING;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    fmu_t *m = (fmu_t *)c;
    fc_status_t st;
    if (!m)
        return fmi2Error;
    if (m->s.phase != ST_INITIALISING)
        return fmu_fail(m, "fmi2ExitInitializationMode: only allowed in initialization mode");
    st = fmu_model_init(&m->s.d);
    if (st != FC_OK) {
        char member[160];
        const char *rule = 0;
        const fmu_var_t *v = fmu_var_of(fmu_core_member(&m->s.d, member, sizeof member, &rule));
        m->s.phase = ST_ERROR;
        if (v && rule) {
            char value[64];
            fmu_describe(m, v, value, sizeof value);
            return fmu_fail(m, "fmi2ExitInitializationMode: %s = %s rejected by the C core (%s: %s)", v->name, value,
                            fc_status_name(st), rule);
        }
        v = fmu_culprit(m, st);
        if (v) {
            char value[64];
            fmu_describe(m, v, value, sizeof value);
            return fmu_fail(m, "fmi2ExitInitializationMode: %s = %s rejected by the C core (%s)", v->name, value,
                            fc_status_name(st));
        }
        return fmu_fail(m, "fmi2ExitInitializationMode: the parameters are rejected by the C core (%s)",
                        fc_status_name(st));
    }
    m->s.phase = ST_STEPPING;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    fmu_t *m = (fmu_t *)c;
    if (!m)
        return fmi2Error;
    m->s.phase = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fmu_t *m = (fmu_t *)c;
    if (!m)
        return fmi2Error;
    m->s.d = m->start;
    m->s.phase = ST_INSTANTIATED;
    m->s.time = 0;
    return fmi2OK;
}

/* ---- get/set ---- */

static fmi2Status fmu_lookup(fmu_t *m, const char *fn, fmi2ValueReference vr, fmu_type_t want, const fmu_var_t **out)
{
    const fmu_var_t *v = fmu_find(vr);
    int ok;
    if (!v)
        return fmu_fail(m, "%s: unknown value reference %u", fn, (unsigned)vr);
    ok = want == FMU_REAL   ? v->type == FMU_REAL
         : want == FMU_BOOL ? v->type == FMU_BOOL
                            : (v->type == FMU_INT32 || v->type == FMU_UINT32 || v->type == FMU_ENUM);
    if (!ok)
        return fmu_fail(m, "%s: %s is a %s variable", fn, v->name, fmu_type_name(v->type));
    *out = v;
    return fmi2OK;
}

static fmi2Status fmu_may_set(fmu_t *m, const char *fn, const fmu_var_t *v)
{
    if (m->s.phase == ST_ERROR || m->s.phase == ST_TERMINATED)
        return fmu_fail(m, "%s: %s: the instance is %s", fn, v->name,
                        m->s.phase == ST_ERROR ? "in the error state" : "terminated");
    if (v->causality == FMU_OUTPUT)
        return fmu_fail(m, "%s: %s is an output and cannot be set", fn, v->name);
    if (v->causality == FMU_PARAMETER && m->s.phase == ST_STEPPING)
        return fmu_fail(m, "%s: %s is a fixed parameter: set it before fmi2ExitInitializationMode", fn, v->name);
    return fmi2OK;
}

/* The values of nvr variables of FMI type `want` (FMU_REAL, FMU_INT32 for every integer
 * kind, FMU_BOOL) into value, an array of the matching fmi2 type. */
static fmi2Status fmu_get(fmi2Component c, const char *fn, fmu_type_t want, const fmi2ValueReference vr[], size_t nvr,
                          void *value)
{
    fmu_t *m = (fmu_t *)c;
    size_t i;
    if (!m || (nvr && (!vr || !value)))
        return fmi2Error;
    for (i = 0; i < nvr; ++i) {
        const fmu_var_t *v = 0;
        const void *f;
        if (fmu_lookup(m, fn, vr[i], want, &v) != fmi2OK)
            return fmi2Error;
        f = fmu_field(&m->s.d, v);
        if (want == FMU_REAL)
            ((fmi2Real *)value)[i] = (fmi2Real) * (const fc_real_t *)f;
        else if (want == FMU_BOOL)
            ((fmi2Boolean *)value)[i] = *(const int32_t *)f ? fmi2True : fmi2False;
        else
            ((fmi2Integer *)value)[i] = (fmi2Integer) * (const int32_t *)f;
    }
    return fmi2OK;
}

/* Sets nvr variables of FMI type `want` from value (as fmu_get). Every value is checked
 * before any is stored: a refused call changes nothing. */
static fmi2Status fmu_set(fmi2Component c, const char *fn, fmu_type_t want, const fmi2ValueReference vr[], size_t nvr,
                          const void *value)
{
    fmu_t *m = (fmu_t *)c;
    size_t i;
    if (!m || (nvr && (!vr || !value)))
        return fmi2Error;
    for (i = 0; i < nvr; ++i) {
        const fmu_var_t *v = 0;
        if (fmu_lookup(m, fn, vr[i], want, &v) != fmi2OK || fmu_may_set(m, fn, v) != fmi2OK)
            return fmi2Error;
        if (want == FMU_REAL) {
            fmi2Real x = ((const fmi2Real *)value)[i];
            if (isnan(x) || (v->causality == FMU_INPUT && !isfinite(x)))
                return fmu_fail(m, "%s: %s = %g refused: not a finite number", fn, v->name, x);
        } else if (want == FMU_INT32 && v->type == FMU_UINT32 && ((const fmi2Integer *)value)[i] < 0) {
            return fmu_fail(m, "%s: %s = %d refused: must be >= 0", fn, v->name, (int)((const fmi2Integer *)value)[i]);
        }
    }
    for (i = 0; i < nvr; ++i) {
        const fmu_var_t *v = fmu_find(vr[i]);
        void *f = fmu_field(&m->s.d, v);
        if (want == FMU_REAL)
            *(fc_real_t *)f = (fc_real_t)((const fmi2Real *)value)[i];
        else if (want == FMU_BOOL)
            *(int32_t *)f = ((const fmi2Boolean *)value)[i] ? 1 : 0;
        else if (v->type == FMU_UINT32)
            *(uint32_t *)f = (uint32_t)((const fmi2Integer *)value)[i];
        else
            *(int32_t *)f = (int32_t)((const fmi2Integer *)value)[i];
    }
    return fmi2OK;
}

/* this FMU has no String variables: a call with nvr > 0 names no variable it has */
static fmi2Status fmu_no_strings(fmi2Component c, const char *fn, size_t nvr)
{
    return nvr ? fmu_fail((fmu_t *)c, "%s: this FMU has no String variables", fn) : fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    return fmu_get(c, "fmi2GetReal", FMU_REAL, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    return fmu_get(c, "fmi2GetInteger", FMU_INT32, vr, nvr, value);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    return fmu_get(c, "fmi2GetBoolean", FMU_BOOL, vr, nvr, value);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    (void)vr;
    (void)value;
    return fmu_no_strings(c, "fmi2GetString", nvr);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    return fmu_set(c, "fmi2SetReal", FMU_REAL, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    return fmu_set(c, "fmi2SetInteger", FMU_INT32, vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    return fmu_set(c, "fmi2SetBoolean", FMU_BOOL, vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    (void)vr;
    (void)value;
    return fmu_no_strings(c, "fmi2SetString", nvr);
}

/* ---- FMU state: the whole core state is a fixed-size struct without pointers ---- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    fmu_t *m = (fmu_t *)c;
    fmu_state_t *s;
    if (!m || !state)
        return fmi2Error;
    s = *state ? (fmu_state_t *)*state : (fmu_state_t *)m->cb.allocateMemory(1, sizeof *s);
    if (!s)
        return fmu_fail(m, "fmi2GetFMUstate: out of memory");
    *s = m->s;
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    fmu_t *m = (fmu_t *)c;
    if (!m || !state)
        return fmi2Error;
    m->s = *(const fmu_state_t *)state;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    fmu_t *m = (fmu_t *)c;
    if (!m || !state)
        return fmi2Error;
    if (*state)
        m->cb.freeMemory(*state);
    *state = 0;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    (void)state;
    if (!c || !size)
        return fmi2Error;
    *size = sizeof(uint32_t) * 3 + sizeof(fmu_state_t);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    uint32_t head[3];
    if (!c || !state || !bytes)
        return fmi2Error;
    if (size < sizeof head + sizeof(fmu_state_t))
        return fmu_fail((fmu_t *)c, "fmi2SerializeFMUstate: size = %lu is too small", (unsigned long)size);
    head[0] = FMU_STATE_MAGIC;
    head[1] = (uint32_t)sizeof(fmu_state_t);
    head[2] = fmu_state_checksum((const unsigned char *)state, sizeof(fmu_state_t));
    memcpy(bytes, head, sizeof head);
    memcpy(bytes + sizeof head, state, sizeof(fmu_state_t));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    fmu_t *m = (fmu_t *)c;
    uint32_t head[3];
    fmu_state_t *s;
    if (!m || !bytes || !state)
        return fmi2Error;
    if (size != sizeof head + sizeof(fmu_state_t))
        return fmu_fail(m, "fmi2DeSerializeFMUstate: size = %lu is not this FMU's state size", (unsigned long)size);
    memcpy(head, bytes, sizeof head);
    if (head[0] != FMU_STATE_MAGIC || head[1] != sizeof(fmu_state_t))
        return fmu_fail(m, "fmi2DeSerializeFMUstate: the bytes are not a state of this FMU");
    if (head[2] != fmu_state_checksum((const unsigned char *)bytes + sizeof head, sizeof(fmu_state_t)))
        return fmu_fail(m, "fmi2DeSerializeFMUstate: the bytes were changed after fmi2SerializeFMUstate "
                           "(checksum mismatch)");
    s = *state ? (fmu_state_t *)*state : (fmu_state_t *)m->cb.allocateMemory(1, sizeof *s);
    if (!s)
        return fmu_fail(m, "fmi2DeSerializeFMUstate: out of memory");
    memcpy(s, bytes + sizeof head, sizeof *s);
    *state = s;
    return fmi2OK;
}

/* The error of an optional FMI function this FMU does not provide (its capability flag says so). */
static fmi2Status fmu_not_provided(fmi2Component c, const char *fn)
{
    return fmu_fail((fmu_t *)c, "%s: not provided by this FMU", fn);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return fmu_not_provided(c, "fmi2GetDirectionalDerivative");
}

/* ---- co-simulation ---- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fmu_fail((fmu_t *)c, "fmi2SetRealInputDerivatives: not provided by this FMU (inputs are held)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fmu_not_provided(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmu_t *m = (fmu_t *)c;
    fmi2Status st;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!m)
        return fmi2Error;
    if (m->s.phase != ST_STEPPING)
        return fmu_fail(m, "fmi2DoStep: only allowed after fmi2ExitInitializationMode");
    if (!isfinite(currentCommunicationPoint))
        return fmu_fail(m, "fmi2DoStep: currentCommunicationPoint = %g is not finite", currentCommunicationPoint);
    st = fmu_model_step(m, communicationStepSize);
    if (st == fmi2OK)
        m->s.time = currentCommunicationPoint + communicationStepSize;
    return st;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return fmu_fail((fmu_t *)c, "fmi2CancelStep: doStep never runs asynchronously in this FMU");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    if (!c || !value)
        return fmi2Error;
    *value = fmi2OK;
    return fmi2OK;
}

/* The instance when fn is asked for status kind `provided`, the one kind it answers;
 * NULL (after logging which kind it answers when asked another) otherwise. */
static fmu_t *fmu_status_query(fmi2Component c, const char *fn, fmi2StatusKind s, fmi2StatusKind provided,
                               const char *provided_name, const void *value)
{
    fmu_t *m = (fmu_t *)c;
    if (!m || !value)
        return 0;
    if (s != provided) {
        fmu_fail(m, "%s: only %s is provided", fn, provided_name);
        return 0;
    }
    return m;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    fmu_t *m = fmu_status_query(c, "fmi2GetRealStatus", s, fmi2LastSuccessfulTime, "fmi2LastSuccessfulTime", value);
    if (!m)
        return fmi2Error;
    *value = m->s.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return fmu_not_provided(c, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    if (!fmu_status_query(c, "fmi2GetBooleanStatus", s, fmi2Terminated, "fmi2Terminated", value))
        return fmi2Error;
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return fmu_not_provided(c, "fmi2GetStringStatus");
}
