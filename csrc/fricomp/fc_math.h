/* Internal: math.h functions at the precision of fc_real_t. Not part of the API. */
#ifndef FC_MATH_H
#define FC_MATH_H
#include <math.h>
#include "fc_types.h"

#ifdef FC_USE_FLOAT
#define FC_EXP expf
#define FC_TANH tanhf
#define FC_FABS fabsf
#define FC_SQRT sqrtf
#define FC_POW powf
#define FC_LOG logf
#define FC_FLOOR floorf
#define FC_R(x) (x##f)
#else
#define FC_EXP exp
#define FC_TANH tanh
#define FC_FABS fabs
#define FC_SQRT sqrt
#define FC_POW pow
#define FC_LOG log
#define FC_FLOOR floor
#define FC_R(x) (x)
#endif

#define FC_TWO_PI FC_R(6.283185307179586)
#define FC_ISFINITE(x) isfinite(x)
/* NaN, or -inf: what a limit documented as "INFINITY = none" must not be */
#define FC_ISNAN_OR_NEG_INF(x) (isnan(x) || (isinf(x) && (x) < 0))

/* Validator reports (see "validator reports" in fc_types.h). FC_FIELD(FC_PATH_X, "name", "must be > 0")
 * is the member's name: the tail, past the prefix, of its one path literal, which carries after the
 * name's NUL the requirement the member failed (fc_field_rule), written next to the check it states.
 * FC_WIDEN turns the report of the validator of a nested struct (prefix `inner`) into one seen from
 * the enclosing struct (prefix `outer`, a prefix of `inner`): the same literal, a longer tail. */
#ifdef FC_NO_FIELD_TEXT
/* A target that prints nothing: no names or rules in flash (about 16 kB for the whole core on a
 * Cortex-M4F, fc_types.h); the validators return the same statuses and report every field as "". */
#define FC_FIELD(prefix, name, rule) ("")
#define FC_WIDEN(field, inner, outer) (field)
#else
#define FC_FIELD(prefix, name, rule) ((prefix name "\0" rule) + (sizeof(prefix) - 1))
#define FC_WIDEN(field, inner, outer) ((field) - (sizeof(inner) - sizeof(outer)))
#endif
#define FC_STR_(x) #x
#define FC_STR(x) FC_STR_(x) /* "8" for FC_MAX_DELAY: a bound's value in a rule */
#define FC_FINITE_RULE "must be finite"

/* Sets `field` (if field is not NULL) and returns status: `return fc_reject(field, F("kp", ...), FC_ERR_GAIN);` */
static inline fc_status_t fc_reject(const char **field, const char *name, fc_status_t status)
{
    if (field)
        *field = name;
    return status;
}

static inline fc_real_t fc_sgn(fc_real_t x)
{
    return (x > 0) ? FC_R(1.0) : ((x < 0) ? FC_R(-1.0) : FC_R(0.0));
}
static inline fc_real_t fc_clamp(fc_real_t x, fc_real_t lo, fc_real_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}
#endif
