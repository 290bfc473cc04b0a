/* Counter-based random numbers: a pure function of (seed, stream, counter), so results never
 * depend on call order, thread count or how a run was split by checkpoints. SplitMix64
 * finaliser (Steele, Lea & Flood 2014) applied to a Weyl sequence keyed by seed and stream. */
#ifndef SKEIN_RNG_H
#define SKEIN_RNG_H

#include <stdint.h>

/* 64 random bits for the given key and counter. */
uint64_t skein_rng_u64(uint64_t seed, uint64_t stream, uint64_t counter);

/* Uniform double in [0, 1) with 53 random bits. */
double skein_rng_uniform(uint64_t seed, uint64_t stream, uint64_t counter);

#endif
