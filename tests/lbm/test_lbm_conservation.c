/* Closed box (walls on all faces) with a random force field: bounce-back and
 * the collision conserve mass exactly, so the total drifts only by round-off:
 * <= 1e-12 relative over 10^4 steps in double (each step adds ~1e-16 per
 * cell, a random walk over 10^4 steps stays orders below); in float the
 * shifted populations keep ~1e-7 of |f - w| ~ 1e-3, so 1e-8 relative.
 * A fluid at rest with no force stays exactly at rest: shifted populations
 * are exactly zero at rest and every operation maps zero to zero. */
#include "lbm.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(void)
{
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = 12; p.ny = 10; p.nz = 8;
    p.periodic[0] = p.periodic[1] = p.periodic[2] = 0;
    p.tau = 0.8;
    cp_lbm *l;
    cp_msg m;
    if (cp_lbm_create(&l, &p, &m) != CP_OK) { printf("%s\n", m.text); return 2; }

    /* at rest, no force: exactly zero */
    cp_lbm_run(l, 1000, 1);
    double gmax = 0;
    for (int i = 0; i < CP_Q; i++)
        for (size_t c = 0; c < l->ncells; c++) gmax = fmax(gmax, fabs((double)l->f[i][c]));
    double umax = 0;
    for (size_t c = 0; c < l->ncells; c++) umax = fmax(umax, fabs((double)l->ux[c]) + fabs((double)l->uy[c]) + fabs((double)l->uz[c]));
    cp_check(gmax == 0 && umax == 0, "rest state, no force, 1000 steps: max |f - w| = %.3e, max |u| = %.3e (expect exactly 0)", gmax, umax);

    /* random force field */
    unsigned s = 99;
    l->use_force_field = 1;
    for (size_t c = 0; c < l->ncells; c++) {
        s = s * 1664525u + 1013904223u; l->fx[c] = (cp_real)(1e-5 * ((s >> 8) / 16777216.0 - 0.5));
        s = s * 1664525u + 1013904223u; l->fy[c] = (cp_real)(1e-5 * ((s >> 8) / 16777216.0 - 0.5));
        s = s * 1664525u + 1013904223u; l->fz[c] = (cp_real)(1e-5 * ((s >> 8) / 16777216.0 - 0.5));
    }
    double m0 = cp_lbm_mass(l);
    cp_lbm_run(l, 10001, 1); /* odd count: the mass is also read in swapped order */
    double m1 = cp_lbm_mass(l);
    cp_check_rel(m1, m0, CP_TOL(1e-12, 1e-8), "closed box, random force, 10^4 steps: total mass");
    cp_lbm_compute_moments(l);
    umax = 0;
    for (size_t c = 0; c < l->ncells; c++) umax = fmax(umax, fabs((double)l->ux[c]));
    cp_check(umax > 1e-7 && isfinite(umax), "the random force does drive a flow (max |ux| = %.3e)", umax);
    cp_lbm_destroy(&l);
    return cp_test_finish();
}
