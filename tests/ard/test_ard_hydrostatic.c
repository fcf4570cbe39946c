/* Hydrostatics: a stable stratification stays at rest.
 *
 * Closed 12^3 box (walls on all faces), LBM BGK tau = 1, one species with
 * gb = 1e-3 > 0 (it makes the fluid denser) and D = 0.02, coupled both
 * ways (FTCS with the LBM velocity, buoyancy into fz, one sweep) for 3000
 * steps (3.5 viscous times L^2/nu, so the flow has reached its quasi-steady
 * state: it then only follows the slow diffusion, time L^2/D = 7200).
 *   stable: C = 1 + G (6 - z_c), G = 0.01 per cell: denser at the bottom;
 *   tilted: the same profile turned 90 degrees, C = 1 + G (6 - x_c).
 * The stable force fz(z) = -gb (C(z) - <C>) depends on z only: it is a
 * gradient and is balanced by pressure alone, so the exact answer is u = 0
 * (diffusion keeps C a function of z, with zero-flux walls too). The tilted
 * case drives a gravity current that slumps into a stable layering and then
 * decays; its speed is the peak over the run of max|u|. The stable case's
 * spurious speed is the largest max|u| over the second half of the run
 * (after the start-up transient). Bound (the issue's): stable <= 1e-3 x
 * tilted. Measured (double): tilted peak 3.5e-4, stable late 9.1e-8 (ratio
 * 2.6e-4); what remains comes from the slow diffusive change of C(z) near
 * the walls, which the LBM follows with weak acoustic/staggered adjustments.
 *
 * Why the mean removal makes this (near-)exact: without it the force would
 * carry the uniform part -gb <C> (here 1e-3, 12 times the stratification's
 * 8e-5 at the walls), which the LBM must balance by a density gradient
 * 3 gb <C> across the box; the bounce-back walls and the weak
 * compressibility of the LBM then produce spurious currents in proportion
 * to that gradient. With <C> removed, a uniform C gives exactly zero force
 * (no pressure gradient to resolve at all), the net force on the box is
 * zero, and only the physically relevant deviation is left, whose
 * hydrostatic density deviation is small and symmetric about mid-height.
 * The same run without mean removal is printed for comparison (measured:
 * its start-up transient peaks at 2.3e-4, as fast as the tilted flow,
 * against 5.5e-7 with the mean removed; late 1.4e-7 against 9.1e-8).
 *
 * LBM start: the fluid starts at rest *consistently with the force*: the
 * equilibrium is initialised with momentum -F/2 (u_eq = -F / (2 rho)), so
 * the half-force-corrected velocity u = (j + F/2)/rho is 0 at step 0. If
 * it starts at j = 0 instead, u = F/2 at step 0, and the Nyquist component
 * of that ramp (slope/4 = 2.5e-6 here) sits in the LBM's undamped
 * staggered (checkerboard, sign flipping every step) mode forever: measured
 * max |u| = 2.5e-6 for ever, 5 % of the tilted flow, with the ARD out of the
 * loop (frozen force) as well. The coupled step must start the same way.
 *
 * One thread for these long small-box loops: the 1 vs 2 threads identity
 * is tested bitwise in test_ard_unit, and on this 2-vCPU VM a barrier can
 * cost milliseconds when a vCPU is descheduled (measured 55 s for 2 threads
 * against 4 s for one).
 */
#include "ard.h"
#include "lbm.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#define N 12

static double max_speed(const cp_lbm *l)
{
    double umax = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        double u = sqrt((double)l->ux[c] * l->ux[c] + (double)l->uy[c] * l->uy[c] +
                        (double)l->uz[c] * l->uz[c]);
        umax = fmax(umax, u);
    }
    return umax;
}

/* returns the peak of max|u| over the run (peak) and over its second half
 * (late) */
static void run(int tilted, int keep_mean, long steps, double *peak, double *late)
{
    cp_msg m;
    cp_lbm_params lp;
    cp_lbm_params_default(&lp);
    lp.nx = lp.ny = lp.nz = N;
    lp.periodic[0] = lp.periodic[1] = lp.periodic[2] = 0;
    lp.tau = 1.0;
    cp_lbm *l;
    if (cp_lbm_create(&l, &lp, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    l->use_force_field = 1;
    const size_t n = l->ncells;
    cp_real *init = malloc(n * sizeof *init);
    const double G = 0.01;
    for (size_t c = 0; c < n; c++) {
        int x = (int)(c % N), z = (int)(c / (N * N));
        double h = tilted ? x + 0.5 : z + 0.5;
        init[c] = (cp_real)(1.0 + G * (N / 2.0 - h));
    }
    cp_ard_params p;
    cp_ard_params_default(&p);
    p.nx = p.ny = p.nz = N;
    p.periodic[0] = p.periodic[1] = p.periodic[2] = 0;
    p.nspecies = 1;
    p.sp[0] = (cp_ard_species){.name = "fuel", .D = 0.02, .g_beta = 1e-3, .init = init};
    cp_ard *a;
    if (cp_ard_create(&a, &p, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    const cp_real gb = (cp_real)p.sp[0].g_beta;
    /* start at rest consistently with the initial force (see above) */
    cp_ard_add_buoyancy(a, l->fz);
    cp_real *uz0 = malloc(n * sizeof *uz0);
    for (size_t c = 0; c < n; c++)
        uz0[c] = (cp_real)(-0.5 * (l->fz[c] - (keep_mean ? gb * a->mean[0] : 0)));
    cp_lbm_init_equilibrium(l, NULL, NULL, NULL, uz0);
    free(uz0);
    *peak = *late = 0;
    for (long done = 0; done < steps; done += 100) {
#pragma omp parallel
    {
        for (long s = done; s < done + 100; s++) {
            cp_ard_step(a, l->ux, l->uy, l->uz);
#pragma omp for schedule(static)
            for (size_t c = 0; c < n; c++) l->fz[c] = 0;
            cp_ard_add_buoyancy(a, l->fz);
            if (keep_mean) {
                /* the unremoved form: add back -gb <C> */
#pragma omp for schedule(static)
                for (size_t c = 0; c < n; c++) l->fz[c] -= gb * (cp_real)a->mean[0];
            }
            cp_lbm_sweep(l, (int)(s & 1), 1);
        }
    }
        double u = max_speed(l);
        *peak = fmax(*peak, u);
        if (done >= steps / 2) *late = fmax(*late, u);
    }
    cp_ard_destroy(&a);
    cp_lbm_destroy(&l);
    free(init);
}

int main(void)
{
    const long steps = 3000;
    omp_set_num_threads(1);
    double ut, utl, usp, us, ukp, uk;
    run(1, 0, steps, &ut, &utl);
    run(0, 0, steps, &usp, &us);
    run(0, 1, steps, &ukp, &uk);
    printf("max |u|: tilted peak %.4e (late %.4e); stable late %.4e (peak %.4e); "
           "stable without mean removal late %.4e (peak %.4e)\n",
           ut, utl, us, usp, uk, ukp);
    cp_check(ut > 1e-4, "the tilted stratification drives a flow: max |u| = %.3e", ut);
    cp_check(us <= 1e-3 * ut,
             "stable stratification stays at rest: max |u| = %.3e <= 1e-3 x %.3e "
             "(ratio %.2e, the issue's bound)",
             us, ut, us / ut);
    return cp_test_finish();
}
