/* synth.h — deterministic noise for the synthetic signals of the analysis
 * tests (xorshift64* + Box-Muller: the same numbers on every machine). */
#ifndef CP_TEST_SYNTH_H
#define CP_TEST_SYNTH_H

#include <math.h>
#include <stdint.h>

typedef struct {
    uint64_t s;
} synth_rng;

static inline double synth_uniform(synth_rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    uint64_t v = r->s * 2685821657736338717ull;
    return ((double)(v >> 11) + 0.5) * (1.0 / 9007199254740992.0); /* (0, 1) */
}

/* standard normal deviate */
static inline double synth_gauss(synth_rng *r)
{
    double u = synth_uniform(r), v = synth_uniform(r);
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

#endif
