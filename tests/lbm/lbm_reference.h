/* lbm_reference.h — a plain, obviously-correct D3Q19 for equivalence tests:
 * two arrays (array of structures, double precision, unshifted f), collide
 * then push to the neighbour, half-way bounce-back by reflecting into the
 * cell itself. No AA pattern, no vectorisation, no shifting. */
#ifndef LBM_REFERENCE_H
#define LBM_REFERENCE_H

#include "lbm.h"

typedef struct {
    int nx, ny, nz, periodic[3];
    double omega_plus, omega_minus;
    double *f, *fnew; /* f[c*19 + i] */
    const cp_real *fx, *fy, *fz; /* force field or NULL */
    double body[3];
} ref_lbm;

/* copy geometry/relaxation from l and the current populations of l */
void ref_create(ref_lbm *r, const cp_lbm *l);
void ref_destroy(ref_lbm *r);
void ref_step(ref_lbm *r);

/* The tests' shared set-up: a uniform pseudo-random number in [0, 1) (LCG,
 * the same sequence on every platform) and a lattice created from p and
 * initialised at equilibrium with rho = 1 +- 0.005, |u_a| <= 0.01 drawn from
 * it. Exits with status 2 if the lattice cannot be created. */
double ref_urand(unsigned *seed);
cp_lbm *ref_random_lattice(const cp_lbm_params *p, unsigned *seed);
#endif
