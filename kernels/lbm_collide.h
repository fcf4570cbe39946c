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
    /* moments of the pre-collision populations */
    cp_r drho = 0, jx = 0, jy = 0, jz = 0;
#define CP_X_MOM(i, o, cx, cy, cz, w)                                          \
    drho += g[i];                                                              \
    if (cx) jx += (cp_r)(cx) * g[i];                                           \
    if (cy) jy += (cp_r)(cy) * g[i];                                           \
    if (cz) jz += (cp_r)(cz) * g[i];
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

    /* rest population */
    {
        const cp_r w0 = (cp_r)CP_W0;
        const cp_r e0 = w0 * (drho - rho * usq15);
        g[0] = g[0] - wp * (g[0] - e0) + kp * (w0 * (-uF3));
    }
    /* opposite pairs (i, o): handle each pair once, from its odd index */
#define CP_X_PAIR(i, o, cx, cy, cz, w)                                         \
    if ((i) & 1) {                                                             \
        const cp_r wi = (cp_r)(w);                                             \
        const cp_r cu = (cp_r)(cx) * ux + (cp_r)(cy) * uy + (cp_r)(cz) * uz;   \
        const cp_r cF = (cp_r)(cx) * Fx + (cp_r)(cy) * Fy + (cp_r)(cz) * Fz;   \
        const cp_r ep = wi * (drho + rho * ((cp_r)4.5 * cu * cu - usq15));     \
        const cp_r em = wi * rho * (cp_r)3 * cu;                               \
        const cp_r sp = wi * ((cp_r)9 * cu * cF - uF3);                        \
        const cp_r sm = wi * (cp_r)3 * cF;                                     \
        const cp_r gp = (cp_r)0.5 * (g[i] + g[o]);                             \
        const cp_r gm = (cp_r)0.5 * (g[i] - g[o]);                             \
        const cp_r dp = -wp * (gp - ep) + kp * sp;                             \
        const cp_r dm = -wm * (gm - em) + km * sm;                             \
        g[i] = g[i] + dp + dm;                                                 \
        g[o] = g[o] + dp - dm;                                                 \
    }
    CP_D3Q19_LIST(CP_X_PAIR)
#undef CP_X_PAIR
}

#endif /* CP_LBM_COLLIDE_H */
