#include "band.h"

#include <math.h>

cp_status cp_band_factor(int n, int kl, int ku, double *restrict ab,
                         int *restrict piv, cp_msg *msg)
{
    if (n < 1 || kl < 0 || ku < 0)
        return cp_fail(msg, CP_ERR_PARAM, "banded factor: n = %d, kl = %d, ku = %d (need n >= 1, kl, ku >= 0)", n, kl, ku);
    const int ld = cp_band_ld(kl, ku);
#define A(i, j) ab[(size_t)(i) * (size_t)ld + (size_t)((j) - (i) + kl)]
    for (int k = 0; k < n; ++k) {
        const int rlast = k + kl < n - 1 ? k + kl : n - 1;
        const int clast = k + kl + ku < n - 1 ? k + kl + ku : n - 1;
        int p = k;
        double amax = fabs(A(k, k));
        for (int r = k + 1; r <= rlast; ++r)
            if (fabs(A(r, k)) > amax) { amax = fabs(A(r, k)); p = r; }
        if (!(amax > 0.0) || !isfinite(amax))
            return cp_fail(msg, CP_ERR_UNSTABLE, "banded factor: pivot %d of %d is %g (singular or non-finite matrix)", k, n, amax);
        piv[k] = p;
        if (p != k) /* row p has no entries left of column k (eliminated) */
            for (int j = k; j <= clast; ++j) {
                double t = A(k, j); A(k, j) = A(p, j); A(p, j) = t;
            }
        const double inv = 1.0 / A(k, k);
        for (int r = k + 1; r <= rlast; ++r) {
            const double l = A(r, k) * inv;
            A(r, k) = l; /* multiplier kept where the eliminated entry was */
            if (l != 0.0)
                for (int j = k + 1; j <= clast; ++j) A(r, j) -= l * A(k, j);
        }
    }
    return CP_OK;
#undef A
}

void cp_band_solve(int n, int kl, int ku, const double *restrict ab,
                   const int *restrict piv, double *restrict b)
{
    const int ld = cp_band_ld(kl, ku);
#define A(i, j) ab[(size_t)(i) * (size_t)ld + (size_t)((j) - (i) + kl)]
    /* the same interchanges and eliminations, in the same order, as the factor */
    for (int k = 0; k < n; ++k) {
        const int p = piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
        const int rlast = k + kl < n - 1 ? k + kl : n - 1;
        for (int r = k + 1; r <= rlast; ++r) b[r] -= A(r, k) * b[k];
    }
    for (int i = n - 1; i >= 0; --i) {
        const int clast = i + kl + ku < n - 1 ? i + kl + ku : n - 1;
        double s = b[i];
        for (int j = i + 1; j <= clast; ++j) s -= A(i, j) * b[j];
        b[i] = s / A(i, i);
    }
#undef A
}
