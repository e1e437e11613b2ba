/*
 * Test-only expf for the bit-exact comparison of the target and the host builds.
 *
 * The float core calls one libm function on the neuro-fuzzy path, expf (memberships
 * and the NNI's tanh). newlib's expf (Cortex-M4F: the fdlibm code) and glibc's differ
 * in the last bit for some arguments, and a closed loop with stiction amplifies one
 * bit into a different trajectory. Compiled with -include refmath.h, the core calls
 * this one on both sides instead: exp in double from +, -, *, and a bit pattern for
 * 2^k (IEEE-754 double arithmetic is exact-rounded on both: SSE2 on the host, libgcc's
 * soft double on the M4), rounded once to float. So any difference left comes from
 * the core's own float arithmetic or the compiler, which is what the test checks.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

float fc_ref_expf(float xf)
{
    double x = xf, r, p;
    uint64_t u;
    double scale;
    int k, i;
    if (xf != xf)
        return xf;
    if (xf > 88.7228394f)
        return INFINITY;
    if (xf < -104.0f)
        return 0.0f;
    /* x = k ln2 + r, |r| <= ln2 / 2, with ln2 split (Cody-Waite) so k ln2 is exact */
    k = (int)(x * 1.4426950408889634 + (x >= 0 ? 0.5 : -0.5));
    r = (x - k * 6.93147180369123816490e-01) - k * 1.90821492927058770002e-10;
    /* e^r by Taylor to degree 13: remainder < 1e-17 relative for |r| <= 0.35 */
    p = 1.0;
    for (i = 13; i >= 1; --i)
        p = 1.0 + p * r / i;
    u = (uint64_t)(k + 1023) << 52;
    memcpy(&scale, &u, sizeof scale);
    return (float)(p * scale);
}
