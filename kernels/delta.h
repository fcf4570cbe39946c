/* delta.h — regularised delta kernels of the immersed boundary, in 1-D.
 *
 * A 3-D kernel is the tensor product phi(rx) phi(ry) phi(rz) of one of these
 * 1-D functions. Three kernels, chosen by name once at setup (ib.h):
 *   peskin4  Peskin's 4-point cosine-free kernel, support |r| < 2 (4 cells);
 *            sum phi = 1, sum r phi = 0, sum phi^2 = 3/8 for every shift;
 *   roma3    Roma, Peskin & Berger's 3-point kernel, |r| < 1.5 (3 cells);
 *            sum phi = 1, sum r phi = 0, sum phi^2 = 1/2;
 *   linear2  the hat 1 - |r|, |r| < 1 (2 cells): trilinear interpolation.
 *
 * Coordinates: lattice units (dx = 1), origin on the wall face (or on the low
 * face of cell 0 on a periodic axis), so cell i has its centre at i + 0.5 and
 * a bead at X sees cell i at distance r = i + 0.5 - X.
 *
 * Walls: where the support crosses a wall the cells outside are dropped and
 * the remaining 1-D weights renormalised to sum to 1, so spreading conserves
 * force and interpolation stays the exact adjoint of spreading. There only the
 * zeroth moment holds; the first moment is lost (a one-sided kernel). peskin4
 * renormalises its even and its odd cells to 1/2 each instead, keeping its
 * even-odd condition at the wall: the D3Q19 lattice in a bounce-back box
 * carries the checkerboard j_z = A (-1)^(z + n) (uniform in x and y) as an
 * exact, undamped eigenmode at any tau (its populations stay at equilibrium,
 * bounce-back maps it onto itself), and a stencil that sees it lets stiff
 * anchor springs pump it: with one-sum renormalisation the Fig. 8A array's
 * 25 anchors made it grow e-fold every ~5 min until the Re watchdog stopped
 * the run (issue 18; tests/step/test_step_checkerboard.c). A bead
 * on a wall axis is clamped to [0, n] for the stencil only (the steric wall
 * force of posts.h keeps beads well inside). Periodic axes wrap.
 *
 * Everything here is static inline: ib.c instantiates one stencil routine per
 * kernel with the width a compile-time constant.
 */
#ifndef CP_DELTA_H
#define CP_DELTA_H

#include <math.h>

#define CP_DELTA_MAX_WIDTH 4

/* max(0, v) for a square root's argument (round-off can make it -1e-17):
 * fmax is a libm call here (its NaN rule), this is one compare; both give
 * +0 for NaN and for v <= 0, and a signed zero cannot change the sums below
 * (each adds it to a number >= 1). */
static inline double cp_delta_pos(double v) { return v > 0.0 ? v : 0.0; }

/* a * b + c, rounded once where the machine has FMA. The peskin4 stencil
 * below writes its multiply-adds out with it, so that ib.c's 4-bead vector
 * form can repeat them exactly (with contraction left to the compiler the
 * scalar form's rounding would be whatever it chose). */
static inline double cp_delta_madd(double a, double b, double c)
{
#ifdef __FMA__
    return __builtin_fma(a, b, c);
#else
    return a * b + c;
#endif
}

static inline double cp_delta_peskin4(double r)
{
    r = fabs(r);
    if (r < 1.0) return 0.125 * (3.0 - 2.0 * r + sqrt(cp_delta_pos(1.0 + 4.0 * r - 4.0 * r * r)));
    if (r < 2.0) return 0.125 * (5.0 - 2.0 * r - sqrt(cp_delta_pos(-7.0 + 12.0 * r - 4.0 * r * r)));
    return 0.0;
}

static inline double cp_delta_roma3(double r)
{
    r = fabs(r);
    if (r < 0.5) return (1.0 + sqrt(cp_delta_pos(1.0 - 3.0 * r * r))) / 3.0;
    if (r < 1.5) {
        const double s = 1.0 - r;
        return (5.0 - 3.0 * r - sqrt(cp_delta_pos(1.0 - 3.0 * s * s))) / 6.0;
    }
    return 0.0;
}

static inline double cp_delta_linear2(double r)
{
    r = fabs(r);
    return r < 1.0 ? 1.0 - r : 0.0;
}

/* First cell of the width-S support of a bead at X: the S cells whose
 * centres lie within S/2 of X, i.e. i0 = floor(X + 1/2 - S/2). */
static inline int cp_delta_first_cell(double X, int S)
{
    return (int)floor(X + 0.5 - 0.5 * S);
}

/* 1-D stencil of width S at position X on an axis of n cells: writes S cell
 * indices idx[] (all valid, 0..n-1) and weights w[] summing to 1. On a wall
 * axis cells beyond the walls get weight 0 (their index is clamped to a valid
 * cell so that loops can run the full width) and the rest are renormalised
 * (peskin4: each parity to 1/2).
 * phi is one of the functions above; X must be finite. Returns the number of
 * support cells inside the domain (S, or fewer at a wall). */
static inline int cp_delta_stencil(double (*phi)(double), int S, double X,
                                   int n, int periodic, int *idx, double *w)
{
    if (periodic) {
        X = cp_delta_madd(-(double)n, floor(X / n), X);
        if (X >= n) X -= n; /* round-off of the line above */
    } else {
        X = X < 0.0 ? 0.0 : (X > n ? (double)n : X);
    }
    const int i0 = cp_delta_first_cell(X, S);
    int kept = 0, dropped = 0;
    double sum = 0.0;
    /* peskin4: the four distances are 1 + t, t, 1 - t, 2 - t (t in [0, 1))
     * and all four branches share the root q = sqrt(1 + 4t - 4t^2): one
     * square root instead of four, and the weights sum to 1 exactly up to
     * the rounding of the four sums (the q terms cancel) */
    double w4[CP_DELTA_MAX_WIDTH] = {0.0, 0.0, 0.0, 0.0};
    const int shared = phi == cp_delta_peskin4 && S == 4;
    if (shared) {
        const double t = X - (double)i0 - 1.5;
        const double q = sqrt(cp_delta_pos(cp_delta_madd(-4.0 * t, t, cp_delta_madd(4.0, t, 1.0))));
        const double lo = cp_delta_madd(-2.0, t, 3.0), hi = cp_delta_madd(2.0, t, 1.0);
        w4[0] = 0.125 * (lo - q);
        w4[1] = 0.125 * (lo + q);
        w4[2] = 0.125 * (hi + q);
        w4[3] = 0.125 * (hi - q);
    }
    for (int k = 0; k < S; k++) {
        int i = i0 + k;
        double wk = shared ? w4[k] : phi(i + 0.5 - X);
        if (periodic) {
            i %= n;
            if (i < 0) i += n;
        } else if (i < 0 || i >= n) {
            i = i < 0 ? 0 : n - 1;
            wk = 0.0;
            dropped = 1;
            kept--;
        }
        kept++;
        idx[k] = i;
        w[k] = wk;
        sum += wk;
    }
    if (dropped && shared) {
        /* peskin4's even-odd condition (the weights on even and on odd
         * cells sum to 1/2 each) is what keeps the lattice's checkerboard
         * (-1)^i out of the interpolated velocity and out of the spread
         * force. The lattice carries such a mode undamped (see the header),
         * so a cut stencil renormalises each parity to 1/2 on its own:
         * still a partition of unity, and the mode stays decoupled. Both
         * parities keep a cell: X is clamped to [0, n], so at most the two
         * cells beyond a wall drop out. */
        double even = 0.0, odd = 0.0;
        for (int k = 0; k < S; k++) {
            if ((i0 + k) & 1) odd += w[k];
            else even += w[k];
        }
        for (int k = 0; k < S; k++) w[k] *= 0.5 / (((i0 + k) & 1) ? odd : even);
    } else if (dropped) {
        const double inv = 1.0 / sum;
        for (int k = 0; k < S; k++) w[k] *= inv;
    }
    return kept;
}

#endif /* CP_DELTA_H */
