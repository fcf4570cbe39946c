/* sim.h — a scenario (SI) turned into the kernels' objects (lattice units):
 * the one place where the driver converts a scene to lattice parameters, the
 * setup checks of `chemopost info`, and the checkpoint of a running scene.
 *
 * Conversion (all through units.h, cp_units_to_lattice):
 *   lattice   sizes, periodic flags, tau, collision, magic; body force
 *             density N/m^3 -> lattice force density;
 *   posts     anchor x/dx, y/dx, N, l0/dx, d/dx, a/dx, kappa_b (N m^2) and
 *             k_s (N/m, 0 = the module's default) in lattice units; coating
 *             CP_COAT_CAT for an enzyme named CAT/catalase, CP_COAT_UR for
 *             UR/urease, else CP_COAT_USER + enzyme index; eta = (tau-1/2)/3;
 *             bead dt = k_ib;
 *   species   D dt/dx^2; g_beta = (g dt^2/dx) beta (1 mol/m^3) (rho0 = 1);
 *             concentrations in mol/m^3 = mM, the lattice unit; gaussian
 *             initial field with centre/dx and width/dx; a source field for
 *             every species an enzyme consumes or produces;
 *   enzymes   rate per bead per step r_m dt / (dx^3 1 mol/m^3), K_M in mM;
 *   numerics  IB kernel; chemistry_every -> k_chem; ib_every -> k_ib;
 *             stokes_scale s: the scenario's dt is already s dt_unscaled,
 *             and every physical force is divided by s here: body force,
 *             buoyancy (g/s), kappa_b and a given k_s. The posts module's
 *             own constraint springs (default k_s, anchor, Morse: lattice
 *             units) are not scaled: under the s times larger lattice forces
 *             their strain grows by s (scaling them would multiply every
 *             spring's explicit-update eigenvalue by s, and the default
 *             stretching spring passes only with margin 2). D and the enzyme
 *             rates keep their physical values, so D dt/dx^2 and r_m dt grow
 *             by s and the setup checks see the scaled step.
 *             lbm_kernel = moments: the tau = 1 moment kernel
 *             (kernels/lbm_tau1.h) does the fluid step. It needs tau = 1 exactly: a scenario whose tau
 *             changes nu_lattice = (tau - 1/2)/3 by at most CP_SIM_TAU1_NU_TOL
 *             when set to 1 runs at tau = 1 (the posts' eta follows), a
 *             larger change is refused naming the dt that gives tau = 1.
 */
#ifndef CP_SIM_H
#define CP_SIM_H

#include <stdio.h>

#include "cp_common.h"
#include "scenario.h"
#include "step.h"

/* Largest relative change of the lattice viscosity accepted when a scenario
 * with lbm_kernel = moments is run at tau = 1 exactly: 1 %. A Stokes flow's
 * speed scales as 1/nu, so the flow changes by as much; the paper's own
 * dt = 1.67 ms rounds tau to 1.001 (-0.2 % in nu). */
#define CP_SIM_TAU1_NU_TOL 0.01

typedef struct {
    cp_lbm_params lp;
    int lbm_kernel;            /* scenario.h: 0 populations, 1 moments   */
    double tau_scenario;       /* the scenario's tau (lp.tau may be 1)   */
    cp_posts_params pp;
    cp_post_spec *specs;       /* n_posts                               */
    cp_ib_params ip;
    cp_ard_params ap;
    int nenz;
    cp_enzyme enz[CP_MAX_ENZYMES];
    cp_coupled_params cp;
    double u_init[3];          /* initial velocity -F/(2 rho) (lattice)  */
} cp_sim_params;

typedef struct {
    const cp_scenario *sc;     /* not owned                              */
    cp_sim_params par;
    cp_lbm *lbm;
    cp_tau1 *tau1;             /* lbm_kernel = moments, else NULL        */
    cp_posts *posts;
    cp_ib *ib;
    cp_ard *ard;
    cp_coupled *cpl;
} cp_sim;

/* Lattice parameters of scenario s into p (allocates p->specs; free with
 * cp_sim_params_free). Errors: CP_ERR_PARAM (too many enzymes or species for
 * the kernels), CP_ERR_NOMEM. */
cp_status cp_sim_params_make(const cp_scenario *s, cp_sim_params *p, cp_msg *msg);
void cp_sim_params_free(cp_sim_params *p);

/* Every setup check without allocating a field: lattice (sizes, tau margin,
 * TRT magic), posts (cp_posts_check: the spring margins), diffusion number
 * and reaction fraction per species/enzyme, memory estimate. Prints one line
 * per check to out (NULL: silent). Returns the first failure (its message
 * in msg), having still printed every check. */
cp_status cp_sim_check(const cp_scenario *s, const cp_sim_params *p, FILE *out,
                       cp_msg *msg);

/* Run-time check of [numerics] stokes_scale s > 1 (nothing to check at s = 1):
 * the model flow's Reynolds number Re = <|u|> H / nu_model (mean speed over
 * the cells, H = chamber height, the definition of the setup check with
 * velocity_scale) must stay <= CP_STOKES_RE_MAX. Error CP_ERR_UNSTABLE names
 * the step, time, the fastest cell and the largest s that would pass. (The
 * cell Reynolds bound of every run is in the kernels' watchdog,
 * cp_coupled_check.) */
cp_status cp_sim_check_reynolds(const cp_sim *sim, cp_msg *msg);

/* Largest cell Peclet number max_k |u_k| dx / D over cells, axes and species
 * (0 without species); *cell gets the cell index. Above 2 the FTCS update's
 * central advection is no longer positive (it stays stable: the run warns). */
double cp_sim_peclet(const cp_sim *sim, size_t *cell);

/* Bytes the run allocates (lattice, species, posts, IB estimate). */
double cp_sim_bytes(const cp_sim_params *p);

/* Create every object of the scene and initialise the lattice at
 * equilibrium with u = -F/(2 rho) (the constant body force's half-force
 * correction, so that the first moments give u = 0). Errors: those of the
 * kernels' create functions, message prefixed with the part. */
cp_status cp_sim_create(cp_sim *sim, const cp_scenario *s, cp_msg *msg);
void cp_sim_destroy(cp_sim *sim);

/* Counters of the output that a checkpoint carries along. */
typedef struct {
    long rows, frames, snapshots;
} cp_sim_counts;

/* Write the complete state (populations with their step parity, or the
 * moment kernel's drho and j, force
 * field, species, bead positions, coupled counters and reaction totals,
 * output counts) to path atomically. hash_text identifies the scenario.
 * Errors: CP_ERR_IO naming the file. */
cp_status cp_sim_save(const cp_sim *sim, const char *path, const char *hash_text,
                      const cp_sim_counts *counts, cp_msg *msg);

/* Restore what cp_sim_save wrote into a freshly created sim (same
 * scenario: the checkpoint refuses another hash_text). Errors: CP_ERR_IO
 * (damaged file), CP_ERR_PARAM (other scenario or shapes). */
cp_status cp_sim_restore(cp_sim *sim, const char *path, const char *hash_text,
                         cp_sim_counts *counts, cp_msg *msg);

#endif /* CP_SIM_H */
