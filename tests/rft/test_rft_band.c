/* Banded LU against a dense Gaussian elimination written here; a matrix that
 * needs row interchanges; a singular matrix is reported, not divided by. */
#include "band.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static double rnd(unsigned *s) { *s = *s * 1103515245u + 12345u; return ((*s >> 8) & 0xffff) / 65536.0 - 0.5; }

/* dense reference with partial pivoting; a is n x n row-major, destroyed */
static void dense_solve(int n, double *a, double *b)
{
    for (int k = 0; k < n; ++k) {
        int p = k;
        for (int r = k + 1; r < n; ++r) if (fabs(a[r * n + k]) > fabs(a[p * n + k])) p = r;
        for (int j = 0; j < n; ++j) { double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t; }
        double t = b[k]; b[k] = b[p]; b[p] = t;
        for (int r = k + 1; r < n; ++r) {
            double l = a[r * n + k] / a[k * n + k];
            for (int j = k; j < n; ++j) a[r * n + j] -= l * a[k * n + j];
            b[r] -= l * b[k];
        }
    }
    for (int i = n - 1; i >= 0; --i) {
        double s = b[i];
        for (int j = i + 1; j < n; ++j) s -= a[i * n + j] * b[j];
        b[i] = s / a[i * n + i];
    }
}

static double max_diff(int n, int kl, int ku, int zero_diag, unsigned seed, cp_msg *m, cp_status *st)
{
    const int ld = cp_band_ld(kl, ku);
    double *ab = calloc((size_t)n * ld, sizeof *ab), *dense = calloc((size_t)n * n, sizeof *dense);
    double *b = malloc(n * sizeof *b), *b2 = malloc(n * sizeof *b2);
    int *piv = malloc(n * sizeof *piv);
    unsigned s = seed;
    for (int i = 0; i < n; ++i) {
        for (int j = i - kl; j <= i + ku; ++j) {
            if (j < 0 || j >= n) continue;
            double v = rnd(&s);
            if (i == j) v = zero_diag ? 0.0 : v + 0.1; /* weak diagonal: pivoting happens */
            *cp_band_at(ab, kl, ku, i, j) = v;
            dense[i * n + j] = v;
        }
        b[i] = b2[i] = rnd(&s);
    }
    double d = NAN;
    if ((*st = cp_band_factor(n, kl, ku, ab, piv, m)) == CP_OK) {
        cp_band_solve(n, kl, ku, ab, piv, b);
        dense_solve(n, dense, b2);
        d = 0;
        for (int i = 0; i < n; ++i) d = fmax(d, fabs(b[i] - b2[i]) / (1.0 + fabs(b2[i])));
    }
    free(ab); free(dense); free(b); free(b2); free(piv);
    return d;
}

int main(void)
{
    cp_msg m = {""};
    cp_status st;
    const int cases[4][2] = {{8, 8}, {1, 1}, {3, 5}, {0, 2}};
    for (int c = 0; c < 4; ++c) {
        double d = max_diff(120, cases[c][0], cases[c][1], 0, 7u + c, &m, &st);
        cp_check_ok(st, &m, "random banded factor");
        /* both are backward stable eliminations of the same matrix: their
         * solutions agree to ~cond * eps; 1e-8 allows cond up to ~1e7 */
        cp_check(d < 1e-8, "kl = %d, ku = %d: banded = dense solve to %.2e (tol 1e-8)", cases[c][0], cases[c][1], d);
    }
    double d = max_diff(60, 2, 2, 1, 99u, &m, &st);
    cp_check_ok(st, &m, "zero diagonal (needs row interchanges)");
    cp_check(d < 1e-8, "zero diagonal: banded = dense solve to %.2e (tol 1e-8)", d);

    double ab[3 * 4] = {0}; /* 3 x 3 tridiagonal, all zero: singular */
    int piv[3];
    cp_check_error(cp_band_factor(3, 1, 1, ab, piv, &m), CP_ERR_UNSTABLE, &m, "pivot 0 of 3", "singular matrix reported");
    cp_check_error(cp_band_factor(0, 1, 1, ab, piv, &m), CP_ERR_PARAM, &m, "n = 0", "n = 0 refused");
    return cp_test_finish();
}
