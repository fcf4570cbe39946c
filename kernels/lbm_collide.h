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
#define CP_T cp_r
#include "lbm_collide_body.h"
#undef CP_T
}

/* A 64-byte vector of cells (GCC vector extension; 8 doubles or 16
 * floats): the vector sweeps of lbm.c collide whole vectors. */
typedef cp_real cp_rv __attribute__((vector_size(64)));
#define CP_RV_LANES ((int)(sizeof(cp_rv) / sizeof(cp_real)))

static inline __attribute__((always_inline)) void
cp_collide_vec(cp_rv g[CP_Q], const cp_r wp, const cp_r wm, const cp_rv Fx,
               const cp_rv Fy, const cp_rv Fz, cp_rv *rho_out, cp_rv *ux_out,
               cp_rv *uy_out, cp_rv *uz_out)
{
#define CP_T cp_rv
#include "lbm_collide_body.h"
#undef CP_T
}

#endif /* CP_LBM_COLLIDE_H */
