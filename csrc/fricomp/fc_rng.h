/**
 * @file fc_rng.h
 * @brief A tiny seeded generator (splitmix64) so every random signal in the core
 *        -- sensor noise, dither, weight initialisation -- is reproducible from a
 *        seed on any platform, independent of the C library's rand().
 */
#ifndef FC_RNG_H
#define FC_RNG_H

#include "fc_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint64_t state;
    int32_t has_spare; /**< Box-Muller produces normals in pairs */
    fc_real_t spare;
} fc_rng_t;

void fc_rng_seed(fc_rng_t *rng, uint64_t seed);
/** Uniform on [0, 1). */
fc_real_t fc_rng_uniform(fc_rng_t *rng);
/** Standard normal (Box-Muller). */
fc_real_t fc_rng_normal(fc_rng_t *rng);

#ifdef __cplusplus
}
#endif

#endif
