/* rft.h — elasto-hydrodynamic filament (resistive-force theory), paper eqs (9)-(13).
 *
 * An inextensible elastic filament X(s, t), 0 <= s <= L, clamped at s = 0
 * (X(0) = anchor, X_s(0) = z-hat) and free at s = L, in a background flow
 * U(x) with local drag:
 *     X_t - U(X) = M0 [I + (zeta - 1) X_s X_s] . f_e,
 *     f_e = -B X_ssss + (T X_s)_s,
 * the tension T from its own equation with a length penalty alpha. Equations,
 * derivation, discretisation and stability: kernels/RFT.md.
 *
 * Units: the solver works in the caller's units, whatever they are, as long
 * as they are consistent: positions and L in one length unit, B (force x
 * length^2), M0 (velocity per force per length), dt, and the flow callback's
 * x and u in the same units. Two helpers fill them:
 *   cp_rft_params_si            SI: L [m], B [N m^2], eta [Pa s], eps = a/L;
 *   cp_rft_params_dimensionless paper eq (12): L = B = 1, M0 = 1/eta~, so time
 *                               is in 1/gamma_dot and velocity in gamma_dot L.
 * The computation is in double whatever CP_REAL is.
 *
 * Threads: one cp_rft is used by one thread at a time; distinct objects are
 * independent (no globals), so filaments may be stepped in parallel if the
 * flow callback is thread-safe.
 */
#ifndef CP_RFT_H
#define CP_RFT_H

#include "cp_common.h"

/* Background velocity u at point x (caller's units). Must not fail; a point
 * outside the flow's domain gets whatever the flow defines (the built-in grid
 * returns 0 inside walls). */
typedef void (*cp_rft_flow_fn)(void *ctx, const double x[3], double u[3]);

/* Limits of cp_rft_params.n (centreline points). */
#define CP_RFT_N_MIN 5
#define CP_RFT_N_MAX 100000

/* The RFT filament that names the same physical post as chemopost's 5-bead
 * chain of the paper's shape (l0 = 1.75 dx, bead 0 at 1 dx, L = 8 dx,
 * peskin4 IB) with bending stiffness kappa_b: B = this factor x kappa_b,
 * with the filament's own M0 = ln(e/eps^2)/(8 pi eta) (eps = 1.3 dx / L).
 * Measured (RFT.md, "The bead chain as an RFT filament"): the filament gives
 * the coupled post's static deflection in the same undisturbed floor-to-
 * ceiling flow of a 1 mm chamber with B = 0.456 kappa_b (48 x 48 cells,
 * periodic; 0.485 at 24 x 24, ~0.446 extrapolated to an isolated post). It
 * is the chain's bending factor (0.92-1.06 by the load's shape) over its
 * drag per length (2.14 / M0): only M0 B enters the filament's shape. */
#define CP_RFT_CHAIN_BENDING_FACTOR 0.45

typedef struct {
    int n;             /* centreline points including both ends, CP_RFT_N_MIN
                        * .. CP_RFT_N_MAX                                     */
    double length;     /* L                                                   */
    double bending;    /* B, flexural rigidity                                */
    double mobility;   /* M0, perpendicular mobility (1 / zeta_perp)          */
    double zeta;       /* parallel / perpendicular mobility ratio             */
    double alpha;      /* length penalty in eq (13), per elastic time         */
    double dt;         /* time step; 0 selects cp_rft_dt_max(p) / 2. Accuracy:
                        * keep U_max dt <= 0.1 ds for a 1e-4 length (RFT.md) */
    double anchor[3];  /* X(0); the clamp tangent is +z                       */
    int corrector;     /* passes re-evaluating tension, mobility and flow on
                        * the predicted X^{n+1} (0: none)                     */
    cp_rft_flow_fn flow; /* NULL: fluid at rest                               */
    void *flow_ctx;
} cp_rft_params;

/* Defaults: n = 41, L = B = M0 = 1, zeta = 2, alpha = 1e4, dt = 0 (auto),
 * anchor at the origin, no flow. */
void cp_rft_params_default(cp_rft_params *p);

/* Perpendicular mobility of a slender body, M0 = ln(e / eps^2) / (8 pi eta). */
double cp_rft_mobility(double eta, double eps);

/* Set L, B and M0 (from eta and eps = a/L) in SI units. Errors: CP_ERR_PARAM
 * naming the value (non-positive, non-finite, eps outside (0, 1)). */
cp_status cp_rft_params_si(cp_rft_params *p, double L, double B, double eta,
                           double eps, cp_msg *msg);

/* Paper eq (12): L = B = 1, M0 = 1/eta_tilde, eta_tilde = gamma_dot L^4/(M0 B).
 * Time is then in units of 1/gamma_dot, velocities in gamma_dot L, tension in
 * B/L^2. Errors: CP_ERR_PARAM if eta_tilde is not positive and finite. */
cp_status cp_rft_params_dimensionless(cp_rft_params *p, double eta_tilde,
                                      cp_msg *msg);

/* Elastic relaxation time L^4 / (M0 B) of p (caller's time unit). */
double cp_rft_elastic_time(const cp_rft_params *p);

/* Largest time step the scheme tolerates for p: the length penalty is
 * explicit, 2 / (3 alpha M0 B / L^4) (RFT.md); +inf for alpha = 0. Flow
 * gradients add a limit ~ 1/|grad U| that is only detected while stepping. */
double cp_rft_dt_max(const cp_rft_params *p);

typedef struct cp_rft cp_rft;

/* Create a straight filament along +z from the anchor. Checks every
 * parameter; a dt above cp_rft_dt_max is refused with CP_ERR_UNSTABLE.
 * Errors: CP_ERR_PARAM, CP_ERR_UNSTABLE, CP_ERR_NOMEM, with a message. */
cp_status cp_rft_create(cp_rft **out, const cp_rft_params *p, cp_msg *msg);

/* Free everything and set *r = NULL. Safe on NULL. */
void cp_rft_destroy(cp_rft **r);

/* Replace the shape by x[3n] (xyz per point). x[0..2] must be the anchor
 * (to 1e-12 L) and the polygon length within 1 % of L; the history is reset
 * (the next step is first order). Errors: CP_ERR_PARAM. */
cp_status cp_rft_set_shape(cp_rft *r, const double *x, cp_msg *msg);

/* Replace the background flow (NULL: at rest); the shape is kept. */
void cp_rft_set_flow(cp_rft *r, cp_rft_flow_fn flow, void *ctx);

/* Advance one time step (BDF2, first step BDF1; RFT.md). Errors:
 * CP_ERR_UNSTABLE when the result is non-finite or the length error exceeds
 * 1e-2 (the filament is then frozen and further steps return CP_ERR_STATE). */
cp_status cp_rft_step(cp_rft *r, cp_msg *msg);

/* Advance nsteps steps; stops at the first error. */
cp_status cp_rft_run(cp_rft *r, long nsteps, cp_msg *msg);

/* --- outputs (valid until the next step) ------------------------------- */
int cp_rft_n(const cp_rft *r);
double cp_rft_dt(const cp_rft *r);
double cp_rft_time(const cp_rft *r);
long cp_rft_steps(const cp_rft *r);
/* positions, 3n values, point i at [3i .. 3i+2], s_i = i L/(n-1) */
const double *cp_rft_positions(const cp_rft *r);
/* tension T(s_i) at the start of the last step, n values (T[n-1] = 0) */
const double *cp_rft_tension(const cp_rft *r);
void cp_rft_tip(const cp_rft *r, double tip[3]);
/* polygon length sum |X_{i+1} - X_i| (what the penalty holds at L) */
double cp_rft_length(const cp_rft *r);

/* --- built-in background flows (pass the struct as ctx) ---------------- */

/* u = u0 everywhere. */
typedef struct { double u[3]; } cp_rft_uniform;
void cp_rft_flow_uniform(void *ctx, const double x[3], double u[3]);

/* Linear shear over a wall at z = z0: u = (rate (z - z0), 0, 0). */
typedef struct { double rate, z0; } cp_rft_shear;
void cp_rft_flow_shear(void *ctx, const double x[3], double u[3]);

/* A cell-centred velocity grid (e.g. a chemopost snapshot), SoA in C order
 * with x fastest: cell (i, j, k) at i + nx (j + ny k), centre at
 * origin + (i + 1/2, j + 1/2, k + 1/2) dx. The box is closed by no-slip walls
 * on its six faces (origin and origin + n dx): trilinear interpolation
 * between cell centres, and between a wall (u = 0) and the first centre;
 * u = 0 outside the box. Give either the double arrays or the float ones. */
typedef struct {
    int nx, ny, nz;
    double dx;
    double origin[3];
    const double *ux, *uy, *uz;   /* double fields, or NULL           */
    const float *uxf, *uyf, *uzf; /* float fields if the above are NULL */
} cp_rft_grid;

/* Check sizes, dx, origin and that exactly one complete set of arrays is
 * given. Errors: CP_ERR_PARAM. */
cp_status cp_rft_grid_check(const cp_rft_grid *g, cp_msg *msg);

/* Interpolated velocity at x (g must pass cp_rft_grid_check). */
void cp_rft_grid_sample(const cp_rft_grid *g, const double x[3], double u[3]);

/* Flow callback over a cp_rft_grid passed as ctx. */
void cp_rft_flow_grid(void *ctx, const double x[3], double u[3]);

#endif
