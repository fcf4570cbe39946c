/* Momentum balance of posts coupled with the LBM, no external body force.
 *
 * The bead forces (elastic + steric + anchor) are spread into the fluid; the
 * elastic and bead-bead forces are internal to fluid + posts and sum to zero,
 * so the total fluid momentum J = sum_c sum_i c_i f_i changes by exactly the
 * time integral of the forces external to fluid + posts: the anchor springs
 * and the bead-wall steric forces (Guo forcing adds F per step; streaming in
 * a periodic box conserves J). The lattice is periodic on all axes, so no
 * bounce-back wall exchanges momentum with the fluid; in the second case the
 * posts see steric walls at z = 0 and z = nz (the fluid does not), so that
 * the wall forces enter the balance.
 * Tolerance: J and the force sums are sums of ~1e4 terms; in double 1e-10
 * of the integrated |force|; in float the spread adds into a float field
 * (2^-24 relative per addition) and the populations are float: 1e-4.
 */
#include "ib.h"
#include "lbm.h"
#include "posts.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>

static void momentum(const cp_lbm *l, double J[3])
{
    J[0] = J[1] = J[2] = 0;
    for (size_t c = 0; c < l->ncells; c++) {
        double g[CP_Q];
        cp_lbm_get_cell(l, c, g);
        for (int i = 0; i < CP_Q; i++) {
            J[0] += cp_d3q19_cx[i] * g[i];
            J[1] += cp_d3q19_cy[i] * g[i];
            J[2] += cp_d3q19_cz[i] * g[i];
        }
    }
}

static void run(int z_walls)
{
    const int nx = 24, ny = 24, nz = 16;
    cp_lbm_params lp;
    cp_lbm_params_default(&lp);
    lp.nx = nx; lp.ny = ny; lp.nz = nz;
    cp_lbm *l;
    cp_msg m;
    if (!cp_check_ok(cp_lbm_create(&l, &lp, &m), &m, "lattice")) return;
    l->use_force_field = 1;

    cp_posts_params pp;
    cp_posts_params_default(&pp);
    pp.nx = nx; pp.ny = ny; pp.nz = nz;
    pp.periodic[0] = pp.periodic[1] = 1;
    pp.periodic[2] = z_walls ? 0 : 1;
    cp_post_spec s[3];
    for (int q = 0; q < 3; q++) cp_post_spec_default(&s[q]);
    s[0].x0 = 6; s[0].y0 = 6;
    s[1].x0 = 12; s[1].y0 = 12;
    s[2].x0 = 18; s[2].y0 = 5; s[2].kappa_b = 1e-3;
    cp_posts *ps;
    if (!cp_check_ok(cp_posts_create(&ps, &pp, 3, s, &m), &m, "posts")) return;
    /* post 0 displaced from its anchor, post 1 lying on the floor (its
     * beads within the floor's steric range), post 2 tilted */
    for (long b = ps->first[0]; b < ps->first[1]; b++) ps->x[b] += 0.3;
    for (int i = 1; i < 5; i++) {
        ps->x[ps->first[1] + i] = s[1].x0 + 1.75 * i;
        ps->z[ps->first[1] + i] = 1.0;
    }
    for (int i = 1; i < 5; i++) {
        ps->x[ps->first[2] + i] = s[2].x0 + 0.9 * i;
        ps->z[ps->first[2] + i] = s[2].d + 1.5 * i;
    }
    cp_ib_params ip;
    cp_ib_params_default(&ip);
    ip.nx = nx; ip.ny = ny; ip.nz = nz;
    ip.max_beads = ps->nbeads;
    cp_ib *ib;
    if (!cp_check_ok(cp_ib_create(&ib, &ip, &m), &m, "ib")) return;

    double J0[3], J1[3], ext_int[3] = {0, 0, 0}, bead_int[3] = {0, 0, 0},
                         field_int[3] = {0, 0, 0}, absint = 0, wall_int = 0;
    momentum(l, J0);
    const long nsteps = 400;
    const size_t nc = l->ncells;
#pragma omp parallel
    for (long st = 0; st < nsteps; st++) {
        cp_ib_set_positions(ib, ps->nbeads, ps->x, ps->y, ps->z);
        cp_ib_interp_vec(ib, l->ux, l->uy, l->uz, ps->ux, ps->uy, ps->uz);
        cp_posts_forces(ps);
#pragma omp for schedule(static)
        for (size_t c = 0; c < nc; c++) l->fx[c] = l->fy[c] = l->fz[c] = 0;
        cp_ib_spread_vec(ib, ps->fx, ps->fy, ps->fz, l->fx, l->fy, l->fz);
#pragma omp single
        {
            double ext[3];
            cp_posts_external_force(ps, ext);
            for (int a = 0; a < 3; a++) ext_int[a] += ext[a];
            absint += fabs(ext[0]) + fabs(ext[1]) + fabs(ext[2]);
            for (long b = 0; b < ps->nbeads; b++) {
                bead_int[0] += ps->fx[b];
                bead_int[1] += ps->fy[b];
                bead_int[2] += ps->fz[b];
            }
            for (size_t c = 0; c < nc; c++) {
                field_int[0] += l->fx[c];
                field_int[1] += l->fy[c];
                field_int[2] += l->fz[c];
            }
            /* the wall part alone: external minus anchor */
            double an[3] = {0, 0, 0};
            for (int q = 0; q < 3; q++) {
                long b0 = ps->first[q];
                an[0] -= ps->par.k_anchor * (ps->x[b0] - ps->spec[q].x0);
                an[1] -= ps->par.k_anchor * (ps->y[b0] - ps->spec[q].y0);
                an[2] -= ps->par.k_anchor * (ps->z[b0] - ps->spec[q].d);
            }
            wall_int += fabs(ext[2] - an[2]);
        }
        cp_lbm_sweep(l, (int)(st & 1), 1);
        cp_posts_advance(ps);
    }
    l->step = nsteps;
    momentum(l, J1);
    const char *tag = z_walls ? "anchors + steric walls" : "anchors only";
    for (int a = 0; a < 3; a++) {
        char w[200];
        snprintf(w, sizeof w,
                 "%s: fluid momentum change %c = time integral of external forces "
                 "(relative to the integrated |F_ext| %.3g; tol 1e-10 / 1e-4)",
                 tag, "xyz"[a], absint);
        cp_check_abs((J1[a] - J0[a]) / absint, ext_int[a] / absint, CP_TOL(1e-10, 1e-4), w);
        snprintf(w, sizeof w, "%s: integrated bead force %c = external force (tol 1e-12)", tag,
                 "xyz"[a]);
        cp_check_abs(bead_int[a] / absint, ext_int[a] / absint, 1e-12, w);
        snprintf(w, sizeof w, "%s: integrated spread field %c = bead force (tol 1e-12 / 1e-5)",
                 tag, "xyz"[a]);
        cp_check_abs(field_int[a] / absint, bead_int[a] / absint, CP_TOL(1e-12, 1e-5), w);
    }
    if (z_walls)
        cp_check(wall_int > 0.01 * absint,
                 "the wall forces take part: integrated |F_wall,z| = %.3g of %.3g", wall_int,
                 absint);
    cp_ib_destroy(&ib);
    cp_posts_destroy(&ps);
    cp_lbm_destroy(&l);
}

int main(void)
{
    omp_set_num_threads(2);
    run(0);
    run(1);
    return cp_test_finish();
}
