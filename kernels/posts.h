/* posts.h — flexible posts as bead chains: forces, energy, update, checks.
 *
 * A post is a chain of N >= 2 beads tethered to the floor. Bead 0 is held by
 * a stiff anchor spring at (x0, y0, d); bonds are harmonic (rest length l0,
 * stiffness k_s); bending is a discrete Kirchhoff rod,
 *   E_b = (kappa_b / l0) sum_i (1 - t_i . t_{i+1}),  t_i unit bond tangents,
 * with the clamp term (kappa_b / l0)(1 - z . t_0) against the fixed vertical
 * tangent at the base. Steric repulsion is the repulsive branch of a Morse
 * potential, U = eps (1 - exp(alpha (r0 - r)))^2 for r < r0: bead-bead
 * (beads of different posts, and beads of one post two or more bonds apart)
 * with r0 = 2a, found with a neighbour list; bead-wall with r0 = a on each wall
 * of each axis that has walls. Bead 0 is exempt from the floor: it sits at
 * d (the paper: d = dx < a) where the anchor, not the wall, holds it.
 * kernels/POSTS.md gives the default constants and why they are safe.
 *
 * Coordinates: lattice units, origin on the wall face (or the low face of
 * cell 0 on a periodic axis), cell i centred at i + 0.5, as in ib.h. Bead
 * positions are kept unwrapped on periodic axes (bonds never straddle the
 * wrap); the cell list and the IB wrap them where needed.
 *
 * Coupling (DESIGN "One coupled time step"): the force of every bead
 * (elastic + steric + anchor) is what the post exerts on the fluid,
 * F_IB = sum of bead forces, spread with cp_ib_spread_vec; beads move with the
 * interpolated fluid velocity, r += dt U(r) (paper eq. 1), plus an optional
 * mobility term dt M F, M = 1/(6 pi eta a), off by default.
 *
 * Threads: cp_posts_forces and cp_posts_advance work-share with orphaned
 * "omp for"/"omp single" and end with a barrier; call them from all threads
 * of a parallel region or serially. Results do not depend on the thread
 * count (every bead's force is summed by one thread in a fixed order).
 */
#ifndef CP_POSTS_H
#define CP_POSTS_H

#include "cp_common.h"

/* Coating of a post: none, catalase, urease; values >= CP_COAT_USER are
 * enzyme ids defined by the chemistry. */
enum { CP_COAT_NONE = 0, CP_COAT_CAT = 1, CP_COAT_UR = 2, CP_COAT_USER = 3 };

typedef struct {
    double x0, y0;   /* anchor position on the floor                      */
    double d;        /* anchor height of bead 0 (paper: 1)                */
    int nbeads;      /* N >= 2 (paper: 5)                                 */
    double l0;       /* bond rest length (paper: 1.75)                    */
    double a;        /* bead radius = hydrodynamic radius (paper: 1.3)    */
    double kappa_b;  /* bending stiffness B (force x length^2)            */
    double k_s;      /* stretching stiffness (force / length); 0: default */
    int coating;     /* CP_COAT_*                                         */
    double tilt;     /* initial tilt of the straight chain from the vertical,
                        radians, pivoting on bead 0 (0: upright; at most
                        CP_POSTS_TILT_MAX). A seed for symmetry-breaking
                        instabilities: an upright post on a mirror line of
                        the scene stays on it to round-off otherwise.     */
    double tilt_azimuth; /* direction of that tilt in the floor plane,
                        radians counter-clockwise from +x                 */
} cp_post_spec;

/* Largest initial tilt accepted (radians, 45 degrees): a seed is meant to be
 * small; a larger one would start the chain far from any state it can reach. */
#define CP_POSTS_TILT_MAX 0.7853981633974483

typedef struct {
    int nx, ny, nz;         /* chamber in cells                             */
    int periodic[3];        /* 1: periodic axis (no wall force on it)       */
    double dt;              /* time step of the bead update (lattice: 1)    */
    double eta;             /* dynamic viscosity rho nu (tau = 1: 1/6)      */
    double k_anchor;        /* anchor spring; 0: default                    */
    double morse_eps;       /* bead-bead Morse depth; 0: default            */
    double morse_alpha;     /* bead-bead Morse steepness; 0: default        */
    double wall_eps;        /* bead-wall Morse depth; 0: default            */
    double wall_alpha;      /* bead-wall Morse steepness; 0: default        */
    double f_design;        /* largest steric force a scene should need;
                               sets the Morse stiffness the dt check uses
                               (0: default)                                 */
    int use_mobility;       /* 1: add dt M F to the fluid velocity          */
    int no_fluid;           /* 1: overdamped beads without fluid (tests):
                               the stability check then uses M alone        */
    double skin;            /* steric neighbour list: pairs within r0 + skin
                               are listed; rebuilt once a bead has moved
                               skin/2 (0: default CP_POSTS_SKIN; < 0: no
                               skin, rebuilt whenever a bead moved). The
                               forces do not depend on it (cp_posts_forces) */
} cp_posts_params;

/* Defaults (see POSTS.md for the reasoning). */
#define CP_POSTS_K_STRETCH 2.0   /* bond stiffness                        */
#define CP_POSTS_K_ANCHOR 0.5    /* anchor spring                         */
#define CP_POSTS_MORSE_EPS 0.02  /* Morse depth (bead-bead and wall)      */
#define CP_POSTS_MORSE_ALPHA 2.0 /* Morse steepness, 1/length             */
#define CP_POSTS_F_DESIGN 0.02   /* 2x the largest drag of a paper scene  */
/* Neighbour-list skin (lattice units). The paper's beads move ~1e-4 dx per
 * step, so a rebuild comes every few thousand steps; a wider skin lists more
 * pairs that are then rejected every step (POSTS.md, "Neighbour list"). */
#define CP_POSTS_SKIN 0.5
/* Neighbour-list capacity per bead on average; a build that needs more
 * falls back to the cell walk for that evaluation (same forces up to the
 * order of additions). */
#define CP_POSTS_NL_PER_BEAD 32
/* Overdamped explicit update r += dt M F (no fluid, or the mobility term):
 * stable for lambda M dt < 2 (lambda the largest eigenvalue of the
 * stiffness); we refuse above half of that. */
#define CP_POSTS_STAB_LIMIT 1.0
/* Beads moving with the fluid: lambda M dt^2 <= this (M the Stokes mobility,
 * dt the steps between bead updates); measured blow-ups lie at 10-44, see
 * POSTS.md "Setup checks". */
#define CP_POSTS_STAB_LIMIT_FLUID 4.0

void cp_posts_params_default(cp_posts_params *p);
void cp_post_spec_default(cp_post_spec *s); /* the paper's post at (0, 0) */

/* Stable-dt margins computed at create, one per spring. lambda is the bound
 * on that spring's stiffness eigenvalue, dt_max the largest dt that passes
 * the check for it alone; the scene passes if the sum of lambdas passes. */
typedef struct {
    double mobility;      /* effective mobility used by the check          */
    double lambda_stretch, lambda_bend, lambda_anchor, lambda_morse,
        lambda_wall, lambda_total;
    double dt_stretch, dt_bend, dt_anchor, dt_morse, dt_wall, dt_total;
    double number;        /* the scene's stability number: its criterion's
                             left side over its limit (<= 1 passes)         */
    double morse_overlap; /* bead-bead overlap at f_design (lattice units) */
    double wall_overlap;  /* bead-wall overlap at f_design                 */
} cp_posts_stability;

typedef struct cp_posts {
    int nposts;
    long nbeads;
    cp_posts_params par;
    /* per post */
    cp_post_spec *spec;
    long *first;            /* nposts + 1: beads of post p are first[p]..   */
    /* per bead, SoA */
    double *x, *y, *z;      /* positions                                    */
    double *fx, *fy, *fz;   /* forces of the last cp_posts_forces          */
    double *ux, *uy, *uz;   /* fluid velocity at beads (filled by caller)  */
    int *post_of;           /* post of each bead                           */
    /* bead-bead cell list (built inside cp_posts_forces) */
    int ncell[3];
    double cell_w[3];
    int *cell_start;        /* ncells + 1                                  */
    long *cell_beads;       /* nbeads, sorted by cell, stable              */
    int *bead_cell;         /* nbeads                                      */
    int *cell_nbr;          /* ncells x 27: the cells a bead of cell c
                               searches, in search order (fixed at create) */
    int *cell_nnbr;         /* ncells: how many of those 27 are used       */
    double rcut;            /* 2 a_max + skin: the cell width's lower bound */
    /* steric neighbour list (Verlet list with a skin; cp_posts_forces):
     * bead b's candidates are nl_j[nl_start[b] .. nl_start[b+1]), in
     * increasing bead index: every pair (bonded neighbours excluded) that
     * was closer than r0 + skin at the positions x_ref of the last build */
    long *nl_start;         /* nbeads + 1                                  */
    int *nl_j;              /* nl_cap                                      */
    long nl_cap;
    long nl_nb;             /* beads of the last build (0: none valid)     */
    double *x_ref, *y_ref, *z_ref; /* positions at the last build         */
    long nl_builds;         /* builds so far (diagnostic, tests)           */
    int nl_ok;              /* the last build fitted; 0: cell walk instead */
    cp_posts_stability stab;
} cp_posts;

/* Validate the scene and create the posts, straight, vertical unless tilted
 * (cp_post_spec.tilt).
 * Errors (CP_ERR_PARAM, message names post, value and limit): N < 2,
 * non-finite or non-positive l0, a, d; negative or non-finite stiffness;
 * overlapping anchors (closer than a_p + a_q); anchor outside the chamber or
 * closer than a to a side wall; a post taller than the chamber (tip above
 * nz - a/2); CP_ERR_UNSTABLE if the dt check fails (names the spring and the
 * largest dt that passes); CP_ERR_NOMEM. */
cp_status cp_posts_create(cp_posts **out, const cp_posts_params *p, int nposts,
                          const cp_post_spec *specs, cp_msg *msg);

/* Check a scene without creating it (the same checks as create). */
cp_status cp_posts_check(const cp_posts_params *p, int nposts,
                         const cp_post_spec *specs, cp_posts_stability *stab,
                         cp_msg *msg);

void cp_posts_destroy(cp_posts **ps);

/* All bead forces at the current positions into ps->fx/fy/fz: stretching,
 * bending (with clamp), anchor, bead-bead and bead-wall Morse. These are the
 * forces the posts exert on the fluid. Work-shared, ends with a barrier.
 * Bead-bead pairs come from the neighbour list, rebuilt (cell list, one
 * thread) when a bead has moved more than skin/2 since the last build, the
 * bead count changed, or never built; each bead sums its pairs in increasing
 * partner index, so the forces are the same whenever the list was built
 * (and for any skin), and for any thread count. (A build that overflows the
 * list's capacity, a pile-up of beads, falls back to the cell walk for that
 * evaluation: the same pairs, added in cell order.) */
void cp_posts_forces(cp_posts *ps);

/* Advance: r += dt (u + M F) with u = ps->ux/uy/uz (the caller interpolates
 * them, e.g. cp_ib_interp_vec) and M F only when use_mobility (or no_fluid,
 * where u is ignored). Uses the forces of the last cp_posts_forces.
 * Work-shared, ends with a barrier. */
void cp_posts_advance(cp_posts *ps);

/* cp_posts_forces for ONE thread (inside an "omp single" holding the whole
 * phase, or serial code): no work-sharing, no barrier, the same result bit
 * for bit. The coupled step uses it for few beads (params.alone_below in
 * step.h). */
void cp_posts_forces_alone(cp_posts *ps);
/* Advance beads [b0, b1) only (one thread's share of a fused bead update). */
void cp_posts_advance_span(cp_posts *ps, long b0, long b1);

/* Total potential energy of the current positions (elastic + anchor +
 * steric). Serial, fixed order. */
double cp_posts_energy(const cp_posts *ps);

/* Sum of the forces external to fluid + posts at the current positions: the
 * anchor springs and the wall steric forces (into ext[3]). The elastic and
 * bead-bead forces sum to zero, so sum(F_bead) = ext. Serial. */
void cp_posts_external_force(const cp_posts *ps, double ext[3]);

#endif /* CP_POSTS_H */
