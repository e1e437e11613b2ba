#include "fc_types.h"
#include <math.h>

int fc_is_finite(fc_real_t x)
{
    return isfinite(x) ? 1 : 0;
}

const char *fc_field_rule(const char *field)
{
    /* the rule follows the name's NUL in the same literal (FC_FIELD in fc_math.h) */
    if (!field)
        return 0;
#ifdef FC_NO_FIELD_TEXT
    return ""; /* every field is "" in this build */
#endif
    while (*field)
        ++field;
    return field + 1;
}

int fc_real_size(void)
{
    return (int)sizeof(fc_real_t);
}

const char *fc_status_name(fc_status_t status)
{
    switch (status) {
    case FC_OK:
        return "FC_OK";
    case FC_ERR_NULL:
        return "FC_ERR_NULL";
    case FC_ERR_NONFINITE:
        return "FC_ERR_NONFINITE";
    case FC_ERR_PERIOD:
        return "FC_ERR_PERIOD";
    case FC_ERR_INERTIA:
        return "FC_ERR_INERTIA";
    case FC_ERR_DAMPING:
        return "FC_ERR_DAMPING";
    case FC_ERR_SUBSTEPS:
        return "FC_ERR_SUBSTEPS";
    case FC_ERR_FRICTION_MODEL:
        return "FC_ERR_FRICTION_MODEL";
    case FC_ERR_FRICTION_PARAM:
        return "FC_ERR_FRICTION_PARAM";
    case FC_ERR_TABLE:
        return "FC_ERR_TABLE";
    case FC_ERR_SENSOR:
        return "FC_ERR_SENSOR";
    case FC_ERR_LIMIT:
        return "FC_ERR_LIMIT";
    case FC_ERR_GAIN:
        return "FC_ERR_GAIN";
    case FC_ERR_CONTROLLER:
        return "FC_ERR_CONTROLLER";
    case FC_ERR_SIZE:
        return "FC_ERR_SIZE";
    case FC_ERR_RATE:
        return "FC_ERR_RATE";
    case FC_ERR_PARAMS:
        return "FC_ERR_PARAMS";
    case FC_ERR_ACTUATOR:
        return "FC_ERR_ACTUATOR";
    case FC_ERR_STIFF:
        return "FC_ERR_STIFF";
    }
    return "FC_ERR_UNKNOWN";
}
