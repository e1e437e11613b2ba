#include "fc_rng.h"
#include <math.h>

void fc_rng_seed(fc_rng_t *rng, uint64_t seed)
{
    /* Mixing the seed once keeps seeds 0, 1, 2 ... from giving correlated streams. */
    rng->state = seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
    rng->has_spare = 0;
    rng->spare = 0;
}

static uint64_t fc_rng_next(fc_rng_t *rng)
{
    /* splitmix64 (Steele, Lea, Flood 2014) */
    uint64_t z = (rng->state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

fc_real_t fc_rng_uniform(fc_rng_t *rng)
{
    /* top 53 bits -> [0, 1) in double; a float build rounds, so clamp below 1 */
#ifdef FC_USE_FLOAT
    /* the same float as rounding the exact double below (one rounding of the 53-bit integer, then an exact
     * power-of-two scale), without double arithmetic: a single-precision FPU does that in software */
    fc_real_t r = (fc_real_t)(fc_rng_next(rng) >> 11) * (1.0f / 9007199254740992.0f);
#else
    double u = (double)(fc_rng_next(rng) >> 11) * (1.0 / 9007199254740992.0);
    fc_real_t r = (fc_real_t)u;
#endif
    return r < (fc_real_t)1 ? r : (fc_real_t)0.99999994;
}

fc_real_t fc_rng_normal(fc_rng_t *rng)
{
    fc_real_t u1, u2, radius, angle;
    if (rng->has_spare) {
        rng->has_spare = 0;
        return rng->spare;
    }
    do {
        u1 = fc_rng_uniform(rng);
    } while (u1 <= (fc_real_t)0);
    u2 = fc_rng_uniform(rng);
    /* Box-Muller: r = sqrt(-2 ln u1), angle = 2 pi u2 */
    radius = (fc_real_t)sqrt(-2.0 * log((double)u1));
    angle = (fc_real_t)(6.283185307179586 * (double)u2);
    rng->spare = radius * (fc_real_t)sin((double)angle);
    rng->has_spare = 1;
    return radius * (fc_real_t)cos((double)angle);
}
