/* Force-included (-include refmath.h) into the "ref" variant: after <math.h> (whose
 * include guard keeps the core's own #include from re-declaring expf), every expf the
 * core calls is fc_ref_expf of refmath.c. */
#include <math.h>
float fc_ref_expf(float x);
#define expf fc_ref_expf
