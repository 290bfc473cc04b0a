#include "skein_rng.h"

static uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

uint64_t skein_rng_u64(uint64_t seed, uint64_t stream, uint64_t counter)
{
    /* the key is mixed once so that nearby seeds/streams give unrelated sequences */
    uint64_t key = mix64(seed * 0x9E3779B97F4A7C15ULL + mix64(stream + 0x632BE59BD9B4E019ULL));
    return mix64(key + (counter + 1) * 0x9E3779B97F4A7C15ULL);
}

double skein_rng_uniform(uint64_t seed, uint64_t stream, uint64_t counter)
{
    return (double)(skein_rng_u64(seed, stream, counter) >> 11) * (1.0 / 9007199254740992.0);
}
