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
#define FC_FLOOR floorf
#define FC_R(x) (x##f)
#else
#define FC_EXP exp
#define FC_TANH tanh
#define FC_FABS fabs
#define FC_SQRT sqrt
#define FC_POW pow
#define FC_FLOOR floor
#define FC_R(x) (x)
#endif

#define FC_TWO_PI FC_R(6.283185307179586)
#define FC_ISFINITE(x) isfinite(x)
/* NaN, or -inf: what a limit documented as "INFINITY = none" must not be */
#define FC_ISNAN_OR_NEG_INF(x) (isnan(x) || (isinf(x) && (x) < 0))

static inline fc_real_t fc_sgn(fc_real_t x)
{
    return (x > 0) ? FC_R(1.0) : ((x < 0) ? FC_R(-1.0) : FC_R(0.0));
}
static inline fc_real_t fc_clamp(fc_real_t x, fc_real_t lo, fc_real_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}
#endif
