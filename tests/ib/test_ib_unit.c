/* IB unit tests: kernel moments, adjointness, force conservation, bitwise
 * thread independence, capacity/bad-input errors.
 *
 * Tolerances: the moment sums are exact identities of the kernels, so they
 * hold to the round-off of a 4-term double sum, 1e-14. Adjointness and
 * conservation compare two sums of ~1e4..1e5 products in different orders:
 * 1e-12 relative in double; in float every addition into the stored field
 * rounds to 2^-24 relative, and a cell receives tens of additions, so 1e-5.
 */
#include "ib.h"
#include "delta.h"
#include "cp_test.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double urand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static double (*const phis[3])(double) = {cp_delta_peskin4, cp_delta_roma3,
                                          cp_delta_linear2};

static void test_moments(void)
{
    unsigned long long s = 1;
    for (int k = 0; k < 3; k++) {
        const int S = cp_ib_kernel_width((cp_ib_kernel)k);
        double e0 = 0, e1 = 0, e0w = 0, e1w = 0;
        for (int r = 0; r < 10000; r++) {
            /* interior of a 20-cell wall axis, and periodic wrap */
            double X = 3.0 + 14.0 * urand(&s);
            int id[4];
            double w[4];
            cp_delta_stencil(phis[k], S, X, 20, 0, id, w);
            double m0 = 0, m1 = 0;
            for (int i = 0; i < S; i++) {
                m0 += w[i];
                m1 += (id[i] + 0.5 - X) * w[i];
            }
            e0 = fmax(e0, fabs(m0 - 1));
            e1 = fmax(e1, fabs(m1));
            /* within two cells of a wall: renormalised zeroth moment */
            double Xw = 2.0 * urand(&s);
            if (r & 1) Xw = 20.0 - Xw;
            cp_delta_stencil(phis[k], S, Xw, 20, 0, id, w);
            m0 = 0;
            for (int i = 0; i < S; i++) {
                m0 += w[i];
                if (id[i] < 0 || id[i] >= 20) m0 = 1e9;
            }
            e0w = fmax(e0w, fabs(m0 - 1));
            /* periodic across the wrap: first moment in the wrapped frame */
            double Xp = -1.0 + 2.0 * urand(&s);
            cp_delta_stencil(phis[k], S, Xp, 20, 1, id, w);
            m1 = 0;
            for (int i = 0; i < S; i++) {
                double ci = id[i] + 0.5;
                double Xq = Xp < 0 ? Xp + 20 : Xp;
                double d = ci - Xq;
                if (d > 10) d -= 20;
                if (d < -10) d += 20;
                m1 += d * w[i];
            }
            e1w = fmax(e1w, fabs(m1));
        }
        const char *nm = cp_ib_kernel_name((cp_ib_kernel)k);
        cp_check(e0 <= 1e-14, "%s: max |sum phi - 1| = %.2e interior (tol 1e-14, exact identity)", nm, e0);
        cp_check(e1 <= 1e-14, "%s: max |sum r phi| = %.2e interior (tol 1e-14, exact identity)", nm, e1);
        cp_check(e0w <= 1e-14, "%s: max |sum phi - 1| = %.2e within 2 cells of a wall after renormalisation (only the zeroth moment holds there)", nm, e0w);
        cp_check(e1w <= 1e-14, "%s: max |sum r phi| = %.2e across a periodic wrap (tol 1e-14)", nm, e1w);
    }
    /* Peskin 4-point: sum phi^2 = 3/8 for any shift (a defining property) */
    double e2 = 0;
    for (int r = 0; r < 1000; r++) {
        double X = 5 + urand(&s), q = 0;
        int id[4];
        double w[4];
        cp_delta_stencil(cp_delta_peskin4, 4, X, 20, 0, id, w);
        for (int i = 0; i < 4; i++) q += w[i] * w[i];
        e2 = fmax(e2, fabs(q - 0.375));
    }
    cp_check(e2 <= 1e-14, "peskin4: max |sum phi^2 - 3/8| = %.2e (tol 1e-14)", e2);
    /* Peskin 4-point: the even-odd condition (even cells and odd cells each
     * carry 1/2) in the interior and, by the parity renormalisation, at a
     * wall cut too (it keeps the lattice's checkerboard decoupled:
     * delta.h, tests/step/test_step_checkerboard.c); tol 1e-14, an exact
     * identity up to the rounding of 2-term sums */
    double eo = 0, eow = 0;
    for (int r = 0; r < 10000; r++) {
        double X = (r & 1) ? 3.0 + 14.0 * urand(&s) : 2.2 * urand(&s);
        if (r % 4 == 2) X = 20.0 - X;
        if (r < 3) X = 0.5 * r; /* on the wall face, half and one cell off it */
        int id[4];
        double w[4], even = 0;
        int cut = cp_delta_stencil(cp_delta_peskin4, 4, X, 20, 0, id, w) < 4;
        for (int i = 0; i < 4; i++)
            if (!(id[i] & 1)) even += w[i];
        if (cut) eow = fmax(eow, fabs(even - 0.5));
        else eo = fmax(eo, fabs(even - 0.5));
    }
    cp_check(eo <= 1e-14, "peskin4: max |sum over even cells - 1/2| = %.2e interior (tol 1e-14)", eo);
    cp_check(eow <= 1e-14, "peskin4: max |sum over even cells - 1/2| = %.2e where a wall cuts the stencil (tol 1e-14)", eow);
    /* the peskin4 stencil's shared-root weights (fast path) against the
     * kernel evaluated point by point (exact path); tolerance: a few
     * roundings of numbers below 1 (each path rounds its sqrt argument and
     * its sums differently), 1e-15 */
    double ep = 0;
    for (int r = 0; r < 100000; r++) {
        double X = 3 + 14 * urand(&s);
        if (r < 4) X = 5.5 + 0.5 * r; /* t = 0 and cells on the support edge */
        int id[4];
        double w[4];
        cp_delta_stencil(cp_delta_peskin4, 4, X, 20, 0, id, w);
        for (int i = 0; i < 4; i++)
            ep = fmax(ep, fabs(w[i] - cp_delta_peskin4(id[i] + 0.5 - X)));
    }
    cp_check(ep <= 1e-15, "peskin4: shared-root stencil weights vs phi(r) point by point: max |diff| = %.2e over 1e5 positions (tol 1e-15)", ep);
}

typedef struct {
    long nb;
    double *x, *y, *z, *F[3], *U[3];
} beads;

static beads make_beads(long nb, const int n[3], const int per[3], double wallband,
                        unsigned long long seed)
{
    beads b;
    b.nb = nb;
    b.x = malloc(nb * sizeof(double));
    b.y = malloc(nb * sizeof(double));
    b.z = malloc(nb * sizeof(double));
    for (int a = 0; a < 3; a++) {
        b.F[a] = malloc(nb * sizeof(double));
        b.U[a] = malloc(nb * sizeof(double));
    }
    double *p[3] = {b.x, b.y, b.z};
    for (long i = 0; i < nb; i++) {
        for (int a = 0; a < 3; a++) {
            double u = urand(&seed);
            if (per[a]) p[a][i] = -n[a] + 3.0 * n[a] * u; /* exercises wrapping */
            else if (i % 4 == 0) /* a quarter within wallband of a wall */
                p[a][i] = (u < 0.5) ? 2 * u * wallband : n[a] - 2 * (u - 0.5) * wallband;
            else p[a][i] = n[a] * u;
            b.F[a][i] = urand(&seed) - 0.5;
        }
    }
    return b;
}

static void free_beads(beads *b)
{
    free(b->x); free(b->y); free(b->z);
    for (int a = 0; a < 3; a++) { free(b->F[a]); free(b->U[a]); }
}

static void test_adjoint_and_conservation(cp_ib_kernel k, const int n[3],
                                          const int per[3], long nb)
{
    cp_ib_params p;
    cp_ib_params_default(&p);
    p.nx = n[0]; p.ny = n[1]; p.nz = n[2];
    for (int a = 0; a < 3; a++) p.periodic[a] = per[a];
    p.kernel = k;
    p.max_beads = nb;
    cp_ib *ib;
    cp_msg m;
    if (!cp_check_ok(cp_ib_create(&ib, &p, &m), &m, "cp_ib_create")) return;
    beads b = make_beads(nb, n, per, 2.0, 7 + k);
    cp_check_ok(cp_ib_set_positions(ib, nb, b.x, b.y, b.z), &m, "set_positions");
    size_t nc = (size_t)n[0] * n[1] * n[2];
    cp_real *u[3], *f[3];
    unsigned long long s = 99;
    for (int a = 0; a < 3; a++) {
        u[a] = malloc(nc * sizeof(cp_real));
        f[a] = calloc(nc, sizeof(cp_real));
        for (size_t c = 0; c < nc; c++) u[a][c] = (cp_real)(urand(&s) - 0.5);
    }
    cp_ib_spread_vec(ib, b.F[0], b.F[1], b.F[2], f[0], f[1], f[2]);
    cp_ib_interp_vec(ib, u[0], u[1], u[2], b.U[0], b.U[1], b.U[2]);
    double lhs = 0, rhs = 0, scale = 0, tot_f[3] = {0, 0, 0}, tot_b[3] = {0, 0, 0};
    double absb[3] = {0, 0, 0};
    for (int a = 0; a < 3; a++) {
        for (size_t c = 0; c < nc; c++) {
            lhs += (double)f[a][c] * u[a][c];
            scale += fabs((double)f[a][c] * u[a][c]);
            tot_f[a] += f[a][c];
        }
        for (long i = 0; i < nb; i++) {
            rhs += b.F[a][i] * b.U[a][i];
            tot_b[a] += b.F[a][i];
            absb[a] += fabs(b.F[a][i]);
        }
    }
    char what[200];
    snprintf(what, sizeof what,
             "%s %dx%dx%d per=(%d,%d,%d) %ld beads: <spread F, u> = <F, interp u> "
             "(rel. to sum |f u|; tol 1e-12 double / 1e-5 float: summation order)",
             cp_ib_kernel_name(k), n[0], n[1], n[2], per[0], per[1], per[2], nb);
    cp_check_abs(lhs / scale, rhs / scale, CP_TOL(1e-12, 1e-5), what);
    for (int a = 0; a < 3; a++) {
        snprintf(what, sizeof what,
                 "%s: total spread force %c equals total bead force (rel. to sum |F|, tol 1e-12 / 1e-5)",
                 cp_ib_kernel_name(k), "xyz"[a]);
        cp_check_abs(tot_f[a] / absb[a], tot_b[a] / absb[a], CP_TOL(1e-12, 1e-5), what);
    }
    /* scalar routines equal the x component of the vector ones */
    cp_real *g = calloc(nc, sizeof(cp_real));
    double *o = malloc(nb * sizeof(double));
    cp_ib_spread_scalar(ib, b.F[0], g);
    cp_ib_interp_scalar(ib, u[0], o);
    cp_check(memcmp(g, f[0], nc * sizeof(cp_real)) == 0 &&
                 memcmp(o, b.U[0], nb * sizeof(double)) == 0,
             "%s: scalar spread/interp bitwise equal to the vector x component",
             cp_ib_kernel_name(k));
    free(g); free(o);
    for (int a = 0; a < 3; a++) { free(u[a]); free(f[a]); }
    free_beads(&b);
    cp_ib_destroy(&ib);
}

/* spread field for a given thread count, called inside a parallel region
 * (inside = 1) or from serial code */
static void spread_with_threads(cp_ib *ib, beads *b, int nthreads, int inside,
                                cp_real *f[3], size_t nc)
{
    for (int a = 0; a < 3; a++) memset(f[a], 0, nc * sizeof(cp_real));
    omp_set_num_threads(nthreads);
    if (inside) {
#pragma omp parallel
        {
            cp_ib_set_positions(ib, b->nb, b->x, b->y, b->z);
            cp_ib_spread_vec(ib, b->F[0], b->F[1], b->F[2], f[0], f[1], f[2]);
            cp_ib_interp_vec(ib, f[0], f[1], f[2], b->U[0], b->U[1], b->U[2]);
        }
    } else {
        cp_ib_set_positions(ib, b->nb, b->x, b->y, b->z);
        cp_ib_spread_vec(ib, b->F[0], b->F[1], b->F[2], f[0], f[1], f[2]);
        cp_ib_interp_vec(ib, f[0], f[1], f[2], b->U[0], b->U[1], b->U[2]);
    }
}

static void test_bitwise(const int n[3], const int per[3], long nb)
{
    cp_ib_params p;
    cp_ib_params_default(&p);
    p.nx = n[0]; p.ny = n[1]; p.nz = n[2];
    for (int a = 0; a < 3; a++) p.periodic[a] = per[a];
    p.max_beads = nb;
    cp_ib *ib;
    cp_msg m;
    if (!cp_check_ok(cp_ib_create(&ib, &p, &m), &m, "cp_ib_create")) return;
    int nt[3], ncol;
    cp_ib_tiling(ib, nt, &ncol);
    beads b = make_beads(nb, n, per, 2.0, 12345);
    size_t nc = (size_t)n[0] * n[1] * n[2];
    cp_real *f1[3], *f2[3];
    for (int a = 0; a < 3; a++) {
        f1[a] = malloc(nc * sizeof(cp_real));
        f2[a] = malloc(nc * sizeof(cp_real));
    }
    double *u1 = malloc(nb * sizeof(double));
    spread_with_threads(ib, &b, 1, 0, f1, nc);
    memcpy(u1, b.U[0], nb * sizeof(double));
    const int cases[3][2] = {{2, 1}, {2, 0}, {3, 1}};
    for (int q = 0; q < 3; q++) {
        spread_with_threads(ib, &b, cases[q][0], cases[q][1], f2, nc);
        int same = 1;
        for (int a = 0; a < 3; a++)
            same = same && memcmp(f1[a], f2[a], nc * sizeof(cp_real)) == 0;
        same = same && memcmp(u1, b.U[0], nb * sizeof(double)) == 0;
        cp_check(same,
                 "%dx%dx%d per=(%d,%d,%d), %ld beads, tiles %dx%dx%d in %d colours: "
                 "spread field and interpolation bitwise identical, 1 thread vs %d "
                 "threads (%s a parallel region)",
                 n[0], n[1], n[2], per[0], per[1], per[2], nb, nt[0], nt[1], nt[2],
                 ncol, cases[q][0], cases[q][1] ? "inside" : "outside");
    }
    omp_set_num_threads(2);
    for (int a = 0; a < 3; a++) { free(f1[a]); free(f2[a]); }
    free(u1);
    free_beads(&b);
    cp_ib_destroy(&ib);
}

static void test_errors(void)
{
    cp_ib_kernel k;
    cp_msg m;
    cp_check_error(cp_ib_kernel_from_name("cubic", &k, &m), CP_ERR_PARAM, &m,
                   "unknown IB delta kernel 'cubic'", "unknown kernel name");
    cp_check(cp_ib_kernel_from_name("roma3", &k, &m) == CP_OK && k == CP_IB_ROMA3,
             "kernel by name: roma3");
    cp_ib_params p;
    cp_ib_params_default(&p);
    p.nx = 0;
    cp_ib *ib;
    cp_check_error(cp_ib_create(&ib, &p, &m), CP_ERR_PARAM, &m, "nx = 0",
                   "zero grid size refused");
    cp_ib_params_default(&p);
    p.nx = p.ny = p.nz = 8;
    p.max_beads = 2;
    cp_check_ok(cp_ib_create(&ib, &p, &m), &m, "create 8^3");
    double x[3] = {1, 2, 3}, y[3] = {1, 2, NAN};
    cp_check(cp_ib_set_positions(ib, 3, x, x, x) == CP_ERR_PARAM,
             "set_positions beyond capacity refused");
    cp_check(cp_ib_set_positions(ib, 2, x, y + 1, x) == CP_ERR_UNSTABLE,
             "non-finite bead position reported as CP_ERR_UNSTABLE");
    cp_ib_destroy(&ib);
    cp_check(ib == NULL, "destroy nulls the pointer");
}

/* the few-beads team path (each thread adds into its own slab of planes,
 * across y, or across z when nz > ny) gives the tiled result bit for bit */
static void test_slab_path(const int n[3], const char *what)
{
    const int per[3] = {0, 0, 0};
    const long nb = 200;
    beads b = make_beads(nb, n, per, 2.0, 77);
    size_t nc = (size_t)n[0] * n[1] * n[2];
    cp_real *f[2][3];
    for (int v = 0; v < 2; v++) {
        cp_ib_params p;
        cp_ib_params_default(&p);
        p.nx = n[0]; p.ny = n[1]; p.nz = n[2];
        p.periodic[0] = p.periodic[1] = p.periodic[2] = 0;
        p.max_beads = nb;
        p.slab_below = v == 0 ? 1000 : 0;
        cp_ib *ib;
        cp_msg m;
        cp_ib_create(&ib, &p, &m);
        for (int a = 0; a < 3; a++) f[v][a] = calloc(nc, sizeof(cp_real));
        omp_set_num_threads(2);
#pragma omp parallel
        {
            cp_ib_set_positions(ib, nb, b.x, b.y, b.z);
            cp_ib_spread_vec(ib, b.F[0], b.F[1], b.F[2], f[v][0], f[v][1], f[v][2]);
        }
        cp_ib_destroy(&ib);
    }
    int same = 1;
    for (int a = 0; a < 3; a++) same = same && memcmp(f[0][a], f[1][a], nc * sizeof(cp_real)) == 0;
    cp_check(same, "200 beads, %s: slab spread of the few-beads path bitwise equal to the tiled parallel path", what);
    for (int v = 0; v < 2; v++)
        for (int a = 0; a < 3; a++) free(f[v][a]);
    free_beads(&b);
}

/* The x-run fast path (four x cells as one vector, ib.c) against the
 * general form: a bead whose x stencil is one run and the same bead moved
 * by `shift` cells across the periodic x wrap (its cells 38, 39, 0, 1: the
 * general form), with the field moved along, have the same weights and
 * see the same values in the same lanes, so interpolation and spreading
 * must agree bit for bit (tolerance 0: both forms round each lane's
 * multiply-add once and add the lanes in the same order). 64 random
 * fractional positions in x, y, z; every kernel. */
/* The stencils of beads bound four at a time (the 4-bead vector form of
 * peskin4 on AVX + FMA machines; lanes at a wall cut, a periodic wrap or a
 * non-finite position are redone one by one) against the same beads bound
 * one at a time (the scalar form): interpolation and spread must agree bit
 * for bit. Beads anywhere, also outside the box on periodic axes and at the
 * walls, with a few non-finite ones. */
static void test_grouped_stencils(const int n[3], const int per[3])
{
    const size_t nc = (size_t)n[0] * n[1] * n[2];
    const long nb = 403; /* not a multiple of 4: a scalar tail too */
    unsigned long long seed = 777;
    double *pos = malloc(3 * nb * sizeof(double)), *F = malloc(3 * nb * sizeof(double));
    double *o = malloc(6 * nb * sizeof(double));
    cp_real *u[3], *g[2][3];
    for (int a = 0; a < 3; a++) {
        u[a] = malloc(nc * sizeof(cp_real));
        for (size_t c = 0; c < nc; c++) u[a][c] = (cp_real)(urand(&seed) - 0.5);
        for (int v = 0; v < 2; v++) g[v][a] = calloc(nc, sizeof(cp_real));
    }
    for (long b = 0; b < nb; b++)
        for (int a = 0; a < 3; a++) {
            /* periodic: up to a box outside it; walls: up to a cell beyond */
            double span = per[a] ? 3.0 * n[a] : n[a] + 2.0, off = per[a] ? -n[a] : -1.0;
            pos[a * nb + b] = off + span * urand(&seed);
            F[a * nb + b] = urand(&seed) - 0.5;
        }
    pos[0 * nb + 5] = NAN;
    pos[2 * nb + 10] = INFINITY;
    for (int k = 0; k < 3; k++) {
        for (int v = 0; v < 2; v++) {
            cp_ib_params p;
            cp_ib_params_default(&p);
            p.nx = n[0]; p.ny = n[1]; p.nz = n[2];
            for (int a = 0; a < 3; a++) p.periodic[a] = per[a];
            p.kernel = (cp_ib_kernel)k;
            p.max_beads = nb;
            cp_ib *ib;
            cp_msg m;
            cp_ib_create(&ib, &p, &m);
            if (v == 0) {
                cp_ib_stencil_span(ib, 0, nb, pos, pos + nb, pos + 2 * nb);
            } else {
                for (long b = 0; b < nb; b++)
                    cp_ib_stencil_span(ib, b, b + 1, pos, pos + nb, pos + 2 * nb);
            }
            cp_ib_bin(ib, nb);
            double *ov = o + 3 * nb * v;
            cp_ib_interp_vec_span(ib, 0, nb, u[0], u[1], u[2], ov, ov + nb, ov + 2 * nb);
            for (int a = 0; a < 3; a++) memset(g[v][a], 0, nc * sizeof(cp_real));
            cp_ib_spread_vec_alone(ib, F, F + nb, F + 2 * nb, g[v][0], g[v][1], g[v][2]);
            cp_ib_destroy(&ib);
        }
        int same = memcmp(o, o + 3 * nb, 3 * nb * sizeof(double)) == 0;
        for (int a = 0; a < 3; a++) same &= memcmp(g[0][a], g[1][a], nc * sizeof(cp_real)) == 0;
        cp_check(same, "%s, %dx%dx%d (periodic %d%d%d): %ld beads bound four at a time and one "
                 "at a time interpolate and spread bitwise alike",
                 cp_ib_kernel_name((cp_ib_kernel)k), n[0], n[1], n[2], per[0], per[1], per[2], nb);
    }
    for (int a = 0; a < 3; a++) {
        free(u[a]);
        free(g[0][a]);
        free(g[1][a]);
    }
    free(pos);
    free(F);
    free(o);
}

static void test_x_run_path(void)
{
    const int n[3] = {40, 12, 10};
    const size_t nc = (size_t)n[0] * n[1] * n[2];
    const int shift = 10;
    unsigned long long seed = 4242;
    cp_real *u[3], *us[3], *g[3], *gs[3];
    for (int a = 0; a < 3; a++) {
        u[a] = malloc(nc * sizeof(cp_real));
        us[a] = malloc(nc * sizeof(cp_real));
        g[a] = malloc(nc * sizeof(cp_real));
        gs[a] = malloc(nc * sizeof(cp_real));
        for (size_t c = 0; c < nc; c++) u[a][c] = (cp_real)(urand(&seed) - 0.5);
        /* us(x) = u(x + shift): a bead at X - shift in us sees what X sees in u */
        for (size_t c = 0; c < nc; c++) {
            size_t x = c % (size_t)n[0], r = c / (size_t)n[0];
            us[a][c] = u[a][r * (size_t)n[0] + (x + shift) % (size_t)n[0]];
        }
    }
    for (int k = 0; k < 3; k++) {
        int interp_same = 1, spread_same = 1, runs = 0;
        for (int t = 0; t < 64; t++) {
            /* a fraction with few bits, so X and X - shift have the same one */
            double fr[3];
            for (int a = 0; a < 3; a++) fr[a] = floor(urand(&seed) * 64) / 64;
            double x[2] = {shift + 0.5 + fr[0], 0.5 + fr[0]};
            double y = 4 + fr[1], z = 4 + fr[2];
            double F[3] = {urand(&seed) - 0.5, urand(&seed) - 0.5, urand(&seed) - 0.5};
            double o[2][3];
            for (int v = 0; v < 2; v++) {
                cp_ib_params p;
                cp_ib_params_default(&p);
                p.nx = n[0]; p.ny = n[1]; p.nz = n[2];
                p.periodic[0] = 1; p.periodic[1] = p.periodic[2] = 0;
                p.kernel = (cp_ib_kernel)k;
                p.max_beads = 1;
                cp_ib *ib;
                cp_msg m;
                cp_ib_create(&ib, &p, &m);
                cp_ib_set_positions(ib, 1, &x[v], &y, &z);
                cp_real *const *fld = v == 0 ? u : us;
                cp_ib_interp_vec(ib, fld[0], fld[1], fld[2], &o[v][0], &o[v][1], &o[v][2]);
                cp_real *const *out = v == 0 ? g : gs;
                for (int a = 0; a < 3; a++) memset(out[a], 0, nc * sizeof(cp_real));
                cp_ib_spread_vec(ib, &F[0], &F[1], &F[2], out[0], out[1], out[2]);
                cp_ib_destroy(&ib);
            }
            /* the bead at shift + 0.5 + fr has cells shift-1 .. shift+2 (one run) */
            runs += k == CP_IB_PESKIN4;
            interp_same &= memcmp(o[0], o[1], sizeof o[0]) == 0;
            for (int a = 0; a < 3; a++)
                for (size_t c = 0; c < nc; c++) {
                    size_t x0 = c % (size_t)n[0], r = c / (size_t)n[0];
                    spread_same &= memcmp(&gs[a][c], &g[a][r * (size_t)n[0] + (x0 + shift) % (size_t)n[0]],
                                          sizeof(cp_real)) == 0;
                }
        }
        cp_check(interp_same && spread_same,
                 "%s: a bead and its copy across the periodic x wrap (x-run form vs the general "
                 "form%s) interpolate and spread bitwise alike, 64 positions",
                 cp_ib_kernel_name((cp_ib_kernel)k), runs ? "" : "; width < 4: one form");
    }
    for (int a = 0; a < 3; a++) {
        free(u[a]);
        free(us[a]);
        free(g[a]);
        free(gs[a]);
    }
}

int main(void)
{
    test_x_run_path();
    {
        const int ng[3] = {40, 40, 10}, wg[3] = {0, 0, 0}, pg[3] = {1, 1, 0};
        test_grouped_stencils(ng, wg);
        test_grouped_stencils(ng, pg);
    }
    test_moments();
    const int n1[3] = {40, 40, 10}, w1[3] = {0, 0, 0};
    const int n2[3] = {24, 20, 18}, p2[3] = {1, 1, 1};
    const int n3[3] = {13, 9, 16}, p3[3] = {1, 0, 1};
    for (int k = 0; k < 3; k++) {
        test_adjoint_and_conservation((cp_ib_kernel)k, n1, w1, 4000);
        test_adjoint_and_conservation((cp_ib_kernel)k, n2, p2, 4000);
        test_adjoint_and_conservation((cp_ib_kernel)k, n3, p3, 1000);
    }
    test_bitwise(n1, w1, 5000);
    test_bitwise(n2, p2, 20000);
    const int n4[3] = {13, 12, 30}, p4[3] = {1, 1, 0};
    test_bitwise(n4, p4, 3000);
    test_errors();
    {
        const int ny_slabs[3] = {40, 40, 10}, nz_slabs[3] = {12, 10, 30};
        test_slab_path(ny_slabs, "40x40x10 (y slabs)");
        test_slab_path(nz_slabs, "12x10x30 (z slabs)");
    }
    return cp_test_finish();
}
