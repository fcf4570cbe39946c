/* band.h — banded LU with partial pivoting (no LAPACK), for the small implicit
 * systems of the filament solver (rft.c): n up to a few thousand, bandwidth ~8.
 *
 * Storage, row-wise with room for the fill-in of row interchanges: entry
 * (i, j) of the n x n matrix, -kl <= j - i <= ku + kl, lives at
 *     ab[i * ld + (j - i + kl)],   ld = cp_band_ld(kl, ku) = 2 kl + ku + 1.
 * The caller zeroes ab (cp_alloc does) and fills the band -kl <= j-i <= ku;
 * the extra kl slots per row must be zero on entry.
 */
#ifndef CP_BAND_H
#define CP_BAND_H

#include "cp_common.h"

/* Row length of the storage for kl sub- and ku super-diagonals. */
static inline int cp_band_ld(int kl, int ku) { return 2 * kl + ku + 1; }

/* Pointer to entry (i, j) in storage ab (no bounds check beyond CP_ASSERT). */
static inline double *cp_band_at(double *ab, int kl, int ku, int i, int j)
{
    CP_ASSERT(j - i >= -kl && j - i <= ku + kl);
    return ab + (size_t)i * (size_t)cp_band_ld(kl, ku) + (size_t)(j - i + kl);
}

/* Factor in place, P A = L U (row interchanges recorded in piv[0..n-1]).
 * Errors: CP_ERR_PARAM (n < 1, kl/ku < 0), CP_ERR_UNSTABLE (a zero or
 * non-finite pivot: the matrix is singular or the input has blown up). */
cp_status cp_band_factor(int n, int kl, int ku, double *restrict ab,
                         int *restrict piv, cp_msg *msg);

/* Solve A x = b with the factors from cp_band_factor; b is overwritten by x. */
void cp_band_solve(int n, int kl, int ku, const double *restrict ab,
                   const int *restrict piv, double *restrict b);

#endif
