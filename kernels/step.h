/* step.h — the coupled time step: fluid, posts, chemistry, buoyancy.
 *
 * One step n -> n+1 (lattice units, dt = 1), in this order:
 *
 *  1. Force field (when IB or chemistry is due this step, else the previous
 *     field is kept): set to the lattice's constant body force (zero in
 *     most scenes) plus the buoyancy of C^n, in one pass (cp_ard_set_force;
 *     without species only the body force; with few beads only fz, and fx,
 *     fy are reset at the cells of the last spread); then the posts' bead forces at
 *     r^n (stretching, bending with clamp, anchor, Morse bead-bead and
 *     bead-wall) spread on top with the delta kernel.
 *  2. Enzymes (when chemistry is due): C^n interpolated at every coated bead,
 *     Michaelis-Menten rate S r_m C/(K_M + C) per bead, spread with the same
 *     kernel as a sink of the reactant and, where modelled, a source of the
 *     product.
 *  3. LBM: one fused stream-collide with Guo forcing of that field; the
 *     sweep writes rho^n and u^n (with the half-force correction, so u^n
 *     already contains the IB force of step 1: this is what makes the IB
 *     no-slip condition consistent). With cp_coupled_use_moments the tau = 1
 *     moment kernel (lbm_tau1.h) does this step and writes the same arrays.
 *  4. Chemistry (when due): FTCS C^{n+k} = C^n + k dt [transport by u^n +
 *     sources]; positivity limiting, with the product corrected so that
 *     what is produced equals what was consumed.
 *  5. Beads (when IB is due): u^n interpolated at r^n,
 *     r^{n+k} = r^n + k dt u^n(r^n) (+ k dt M F with the optional mobility);
 *     the IB stencils are rebuilt at the new positions.
 *
 * Everything is evaluated at time n (fully explicit), so the order of 1-2
 * and of 4-5 does not matter; DESIGN.md lists the FTCS update before the
 * sweep (with the velocity of the previous step); here it uses u^n from this
 * step's sweep instead, one step less lag for the same cost.
 *
 * Sub-cycling (numerics: chemistry every k_chem steps, IB every k_ib steps,
 * both 1 by default): the skipped steps reuse the previous force field; a due
 * chemistry step advances by k_chem dt, a due IB step moves beads by
 * k_ib dt. The parts are optional: no posts -> no IB, no species -> no FTCS
 * and no buoyancy (nothing of them is allocated).
 *
 * Threading: cp_coupled_step work-shares every phase inside the caller's
 * parallel region (all threads must call it), or runs serially outside one;
 * cp_coupled_run opens one region for many steps. With few beads (fewer
 * than params.alone_below, CP_COUPLED_ALONE_BELOW = 64 by default) one
 * thread does the bead forces, the spread and the enzymes inside one
 * "omp single", and the bead update likewise, without a barrier at its end
 * (the other threads start the next step's force-field pass meanwhile):
 * about five barriers per step instead of about twenty, the same arithmetic.
 * cp_coupled_run therefore counts steps per thread; cp_coupled_step ends
 * with a barrier. Results are bitwise identical for any thread count.
 */
#ifndef CP_STEP_H
#define CP_STEP_H

#include "cp_common.h"
#include "lbm.h"
#include "lbm_tau1.h"
#include "ib.h"
#include "posts.h"
#include "ard.h"

#define CP_MAX_ENZYMES 8

typedef struct {
    int coating;    /* posts with this coating (CP_COAT_*) carry the enzyme */
    int reactant;   /* species index consumed                              */
    int product;    /* species index produced, or -1 (products implicit)   */
    double rate;    /* S r_m per bead: amount per step (lattice units)     */
    double K_M;     /* Michaelis constant (lattice concentration)          */
} cp_enzyme;

typedef struct {
    int k_chem;       /* chemistry every k_chem steps (>= 1)               */
    int k_ib;         /* IB and bead update every k_ib steps (>= 1)        */
    int freeze_posts; /* 1: beads never move (forces still act)          */
    int timing;       /* 1: accumulate per-phase wall time (see t_phase)  */
    long alone_below; /* fewer beads than this: one thread does the IB,
                         posts and enzyme phases (see Threading; < 0 ->
                         CP_COUPLED_ALONE_BELOW; 0: never)               */
} cp_coupled_params;

/* Measured (perf/RESULTS.md, "Few-beads phases"), 2 threads, paper box: one
 * thread alone is 5 % faster per step at 10 beads, 5 % slower at 125. */
#define CP_COUPLED_ALONE_BELOW 64

/* Phases timed when params.timing is set (CP_PHASE_BUOY: the force-field
 * reset with the buoyancy; CP_PHASE_IB: bead forces and their spreading;
 * seconds, thread 0's clock; every
 * phase ends with a barrier, so these are the team's times). */
enum { CP_PHASE_IB = 0, CP_PHASE_BUOY, CP_PHASE_ENZ, CP_PHASE_LBM, CP_PHASE_FTCS,
       CP_PHASE_BEADS, CP_NPHASES };

typedef struct cp_coupled {
    cp_lbm *lbm;      /* required                                          */
    cp_tau1 *tau1;    /* NULL: population sweeps; else the tau = 1 moment
                         kernel bound to lbm does step 3 (it writes the same
                         rho/u arrays). Not owned; cp_coupled_use_moments */
    cp_posts *posts;  /* NULL: no posts                                    */
    cp_ib *ib;        /* NULL iff posts is NULL                            */
    cp_ard *ard;      /* NULL: no species                                  */
    int nenz;
    cp_enzyme enz[CP_MAX_ENZYMES];
    int k_chem, k_ib, freeze_posts, timing;
    int alone;        /* the IB/posts/enzyme phases run on one thread      */
    double t_phase[CP_NPHASES];
    double t_split;   /* (timing) end of the IB part of a phase run alone  */
    long step;        /* coupled steps taken                               */
    /* per bead scratch (posts only) */
    double *cbead;    /* concentration interpolated at beads              */
    double *rbead;    /* reaction rate per bead                           */
    int *enz_of_bead; /* enzyme index per bead, -1 if none                */
    long *coated;     /* the ncoated beads with an enzyme, ascending      */
    long ncoated;
    double *prev;     /* 3 x nbeads: positions before the last bead update, so
                         a blow-up can be reported with the cell it came from */
    int has_product[CP_ARD_MAX_SPECIES];
    /* running totals of the reactions (amount, fixed order) */
    double consumed[CP_ARD_MAX_SPECIES];
    double produced[CP_ARD_MAX_SPECIES];
    int force_valid;  /* the force field holds this step's forces         */
    int footprint_valid; /* few beads: fx, fy equal the body force except at
                         the cells of the IB's saved footprint (the last
                         spread); 0 at creation (and so after a restore):
                         the first force pass rewrites them whole          */
    cp_status status; /* first run-time failure (e.g. non-finite bead)    */
    cp_msg msg;
} cp_coupled;

void cp_coupled_params_default(cp_coupled_params *p);

/* Bind the parts (not owned: the caller destroys them after the coupled
 * object). Checks that their sizes agree, that the posts fit the IB
 * capacity, that the enzymes name existing species, that ard->dt == k_chem
 * and posts' dt == k_ib, and the reaction step of every enzyme.
 * Errors: CP_ERR_PARAM, CP_ERR_UNSTABLE, CP_ERR_NOMEM with messages. */
cp_status cp_coupled_create(cp_coupled **out, const cp_coupled_params *p,
                            cp_lbm *lbm, cp_posts *posts, cp_ib *ib,
                            cp_ard *ard, int nenz, const cp_enzyme *enz,
                            cp_msg *msg);
void cp_coupled_destroy(cp_coupled **s);

/* Step 3 with the tau = 1 moment kernel t (bound to s->lbm) instead of the
 * population sweep; NULL switches back. Errors: CP_ERR_PARAM (t is bound to
 * another lattice). */
cp_status cp_coupled_use_moments(cp_coupled *s, cp_tau1 *t, cp_msg *msg);

/* One coupled step (see the top of this file). All threads of a region, or
 * serially. A run-time failure (non-finite bead position) is recorded in
 * s->status / s->msg; the caller checks it (cp_coupled_check). */
void cp_coupled_step(cp_coupled *s);

/* nsteps coupled steps inside one parallel region. */
void cp_coupled_run(cp_coupled *s, long nsteps);

/* Run-time watchdog: s->status, then non-finite values, |u| above the Mach
 * bound, |u| dx / nu above CP_LBM_CELL_RE_MAX (the fastest cell), density
 * outside [rho_min, rho_max] in the moment arrays of the last
 * sweep, negative or non-finite concentrations. The message names step,
 * cell (x, y, z) and value. Serial; cost: one pass over the moments. */
cp_status cp_coupled_check(const cp_coupled *s, double rho_min, double rho_max,
                           cp_msg *msg);

#endif /* CP_STEP_H */
