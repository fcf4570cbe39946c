/* lbm_collide.h — the D3Q19 collision of one cell, as an inline helper.
 *
 * Works on shifted populations g_i = f_i - w_i (rho0 = 1). The collision is
 * written in TRT form on the 9 opposite pairs plus rest:
 *   g_i' = g_i - w+ (g_i^+ - e_i^+) - w- (g_i^- - e_i^-)
 *              + (1 - w+/2) S_i^+ + (1 - w-/2) S_i^-
 * with e^+/- the even/odd parts of the equilibrium and S^+/- those of Guo's
 * forcing term S_i = w_i [3 (c_i - u) + 9 (c_i.u) c_i] . F. BGK is the case
 * w- = w+ (then the expression reduces term by term to the BGK update).
 * u = (sum c_i g_i + F/2) / rho is the half-force corrected velocity.
 * Every direction is spelled out by the X-macro list of d3q19.h, so the
 * compiler sees straight-line code and vectorises the loop around it.
 */
#ifndef CP_LBM_COLLIDE_H
#define CP_LBM_COLLIDE_H

#include "cp_common.h"
#include "d3q19.h"

typedef cp_real cp_r;

static inline __attribute__((always_inline)) void
cp_collide_cell(cp_r g[CP_Q], const cp_r wp, const cp_r wm, const cp_r Fx,
                const cp_r Fy, const cp_r Fz, cp_r *rho_out, cp_r *ux_out,
                cp_r *uy_out, cp_r *uz_out)
{
    /* Pair sums s = g_i + g_o and differences d = g_i - g_o (i odd, o = i+1)
     * carry everything: the moments are sums of them, and the even/odd
     * (TRT) parts of the update act on s and d separately. */
    cp_r s[CP_Q], d[CP_Q]; /* indexed by the odd member of each pair */
#define CP_X_SD(i, o, cx, cy, cz, w)                                           \
    if ((i) & 1) {                                                             \
        s[i] = g[i] + g[o];                                                    \
        d[i] = g[i] - g[o];                                                    \
    }
    CP_D3Q19_LIST(CP_X_SD)
#undef CP_X_SD
    cp_r drho = g[0], jx = 0, jy = 0, jz = 0;
#define CP_X_MOM(i, o, cx, cy, cz, w)                                          \
    if ((i) & 1) {                                                             \
        drho += s[i];                                                          \
        if (cx) jx += (cp_r)(cx) * d[i];                                       \
        if (cy) jy += (cp_r)(cy) * d[i];                                       \
        if (cz) jz += (cp_r)(cz) * d[i];                                       \
    }
    CP_D3Q19_LIST(CP_X_MOM)
#undef CP_X_MOM
    const cp_r rho = (cp_r)1 + drho;
    const cp_r inv = (cp_r)1 / rho;
    const cp_r ux = (jx + (cp_r)0.5 * Fx) * inv;
    const cp_r uy = (jy + (cp_r)0.5 * Fy) * inv;
    const cp_r uz = (jz + (cp_r)0.5 * Fz) * inv;
    *rho_out = rho;
    *ux_out = ux;
    *uy_out = uy;
    *uz_out = uz;

    const cp_r usq15 = (cp_r)1.5 * (ux * ux + uy * uy + uz * uz);
    const cp_r uF3 = (cp_r)3 * (ux * Fx + uy * Fy + uz * Fz);
    const cp_r kp = (cp_r)1 - (cp_r)0.5 * wp; /* forcing prefactor, even part */
    const cp_r km = (cp_r)1 - (cp_r)0.5 * wm; /* forcing prefactor, odd part  */
    /* The update of a pair, with e^+/- and S^+/- written out:
     *   s' = (1-w+)/2 s + w [w+ (drho - rho u2) - k+ uF3]
     *                   + cu [4.5 w+ w rho cu + 9 k+ w cF]
     *   d' = (1-w-)/2 d + 3 w- w rho cu + 3 k- w cF
     *   g_i' = s' + d',  g_o' = s' - d'
     * The bracketed per-cell factors depend only on the weight class. */
    const cp_r base = wp * (drho - rho * usq15) - kp * uF3;
    const cp_r ap = (cp_r)0.5 * ((cp_r)1 - wp), am = (cp_r)0.5 * ((cp_r)1 - wm);
    const cp_r W1 = (cp_r)CP_W1, W2 = (cp_r)CP_W2;
    const cp_r t1 = W1 * base, t2 = W2 * base;
    const cp_r b1 = ((cp_r)4.5 * W1) * wp * rho, b2 = ((cp_r)4.5 * W2) * wp * rho;
    const cp_r c1 = (cp_r)9 * W1 * kp, c2 = (cp_r)9 * W2 * kp;
    const cp_r e1 = ((cp_r)3 * W1) * wm * rho, e2 = ((cp_r)3 * W2) * wm * rho;
    const cp_r h1 = (cp_r)3 * W1 * km, h2 = (cp_r)3 * W2 * km;

    g[0] = ((cp_r)1 - wp) * g[0] + (cp_r)CP_W0 * base;
#define CP_X_PAIR(i, o, cx, cy, cz, w)                                         \
    if ((i) & 1) {                                                             \
        const int diag = ((cx) != 0) + ((cy) != 0) + ((cz) != 0) == 2;         \
        const cp_r cu = (cp_r)(cx) * ux + (cp_r)(cy) * uy + (cp_r)(cz) * uz;   \
        const cp_r cF = (cp_r)(cx) * Fx + (cp_r)(cy) * Fy + (cp_r)(cz) * Fz;   \
        const cp_r sp = ap * s[i] + (diag ? t2 : t1) +                         \
                        cu * ((diag ? b2 : b1) * cu + (diag ? c2 : c1) * cF);  \
        const cp_r dm = am * d[i] + (diag ? e2 : e1) * cu + (diag ? h2 : h1) * cF; \
        g[i] = sp + dm;                                                        \
        g[o] = sp - dm;                                                        \
    }
    CP_D3Q19_LIST(CP_X_PAIR)
#undef CP_X_PAIR
}

#endif /* CP_LBM_COLLIDE_H */
