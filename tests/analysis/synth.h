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

/* Envelope of a motion that starts from rest and saturates: a logistic,
 * 1 / (1 + e^{-(s - s_mid)/tau}); tau <= 0 means none (always 1). It is
 * below 1 % until s_mid - 4.6 tau and above 99 % from s_mid + 4.6 tau. */
static inline double synth_logistic(double s, double s_mid, double tau)
{
    return tau > 0 ? 1.0 / (1.0 + exp(-(s - s_mid) / tau)) : 1.0;
}

/* A limit-cycle waveform of phase p: the fundamental plus a second and a
 * third harmonic of relative amplitudes a2, a3 (fixed phases, so the shape
 * is lopsided like a real tip-height trace and, for a2 >~ 0.25, has extra
 * extrema per cycle). */
static inline double synth_cycle(double p, double a2, double a3)
{
    return sin(p) + a2 * sin(2.0 * p + 0.7) + a3 * sin(3.0 * p + 1.9);
}

#endif
