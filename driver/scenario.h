/* scenario.h — a scenario in SI units, read from an INI file (+ overrides),
 * validated before any step runs, and the lattice parameters derived from it.
 *
 * Every quantity carries its unit in the value ("nu = 1e-6 m^2/s"); lengths
 * of the discretisation may also be given in cells ("anchor_height = 1 cells").
 * Coordinates: the chamber spans [0, Lx] x [0, Ly] x [0, Lz] with walls on the
 * faces; the floor is z = 0, gravity points to -z.
 *
 * Sections and keys ("*" = required, otherwise the default shown):
 *
 * [domain]
 *   size*      Lx x Ly x Lz, one unit for all ("4 x 4 x 1 mm", "40 x 40 x 10 cells")
 *              or one each ("4 mm x 4 mm x 1 mm"); each a whole number of dx
 *   dx*        cell size                                       "100 um"
 *   boundary   per axis x y z: walls | periodic                "walls walls walls"
 * [fluid]
 *   nu*        kinematic viscosity                             "1e-6 m^2/s"
 *   rho0*      density of the solvent                          "1000 kg/m^3"
 *   g          gravitational acceleration (along -z)           "9.81 m/s^2"
 *   dt | tau   exactly one: time step "1.67e-3 s" or relaxation time "1.0";
 *              tau = 1/2 + 3 nu dt / dx^2
 *   collision  bgk | trt                                       bgk
 *   magic      TRT magic parameter Lambda (trt only)           0.1875 (= 3/16)
 * [species NAME]     (zero or more)
 *   D*         diffusivity                                     "1.4e-9 m^2/s"
 *   beta*      solutal expansion coefficient (1/rho0) drho/dC  "2e-4 1/mM"
 *   C0*        initial (background) concentration             "50 mM"
 *   initial    uniform | gaussian                              uniform
 *   centre, width, amplitude   (gaussian only, all required):
 *              C = C0 + amplitude exp(-|r - centre|^2 / (2 width^2)),
 *              centre "2 mm, 2 mm, 0.5 mm", width "0.3 mm", amplitude "10 mM"
 * [enzyme NAME]      (zero or more)
 *   reactant*  species consumed                                H2O2
 *   product    species produced (optional)                     none
 *   r_m*       S r_m, the maximum rate per coated bead         "1e-10 mol/s"
 *   K_M*       Michaelis constant                              "37.5 mM"
 *   Which posts carry the enzyme is said by each post's 'coating'.
 * [post NAME]        (zero or more) one post
 *   x*, y*     anchor position on the floor                    "2 mm"
 *   kappa_b*   bending stiffness                               "0.057 pN mm^2"
 *   beads      number of beads N (>= 2)                        5
 *   length     L = anchor_height + (N - 1) bond; give length or bond (or both,
 *              if they agree)
 *   bond       bond length l0                                  1.75 cells
 *   anchor_height  height d of the first bead                  1 cells
 *   radius     hydrodynamic radius a of a bead                 1.3 cells
 *   k_s        stretching stiffness of a bond ("0 N/m" = let the post module
 *              choose one stiff enough for < 1 % strain)        0 N/m
 *   coating    none | an enzyme name                           none
 *   tilt       initial tilt of the straight post from the vertical, a
 *              seed for symmetry-breaking instabilities ("1 deg";
 *              at most 45 deg): a post on a mirror line of the scene
 *              otherwise leaves it only through round-off    0 deg
 *   tilt_azimuth  direction of the tilt on the floor, counter-clockwise
 *              from +x ("135 deg" = toward -x, +y)           0 deg
 * [array NAME]       (zero or more) an nx x ny lattice of posts named NAME.i.j,
 *                    i = 1..nx along x, j = 1..ny along y
 *   origin*    anchor of post (1,1): "x, y"                    "0.4 mm, 0.4 mm"
 *   spacing*   distance between neighbours: "dx, dy"           "0.8 mm, 0.8 mm"
 *   count*     "nx x ny"                                       "5 x 5"
 *   any [post] key except x, y: shared by all posts of the array
 *   override.I.J.KEY = value   a post key for post (I, J) only, e.g.
 *              override.3.3.coating = CAT; override.I.J.x/y move that post
 * [body_force]
 *   force_density  constant force per volume "fx, fy, fz"      "0, 0, 0 N/m^3"
 * [run]
 *   duration*  physical time to simulate                       "1 h"
 *   output_interval    tip positions and scalars every          "10 s"
 *   snapshot_interval  full fields every (0 s = never)          0 s
 *   checkpoint_interval                       (0 s = never)     0 s
 *   threads    OpenMP threads (0 = OpenMP's default)            0
 *   output     output file prefix                               "chemopost"
 * [analysis]
 *   transient  time skipped before spectra and classification   0 s
 *   velocity_scale  expected flow speed, used only for the derived Ma, Re,
 *              Pe (no default: those numbers are omitted without it)
 * [numerics]
 *   ib_kernel  peskin4 | roma3 | linear2 (IB delta kernel)      peskin4
 *   chemistry_every  chemistry (enzymes, FTCS) every k steps    1
 *   lbm_kernel  populations | moments: the fluid kept as 19         populations
 *              populations, or (BGK at tau = 1 only, kernels/lbm_tau1.h)
 *              as moments; tau within 1 % of 1 in nu (CP_SIM_TAU1_NU_TOL) is
 *              run at tau = 1 exactly and info prints the change of nu
 *   ib_every   IB forces, bead update (and with them the force field,
 *              buoyancy included) every k steps                1
 *   stokes_scale  Stokes-limit time scaling s >= 1: nu -> nu/s and every
 *              force (buoyancy, body force, bending, a given k_s) -> force/s,
 *              so dt -> s dt at the same tau; D and rates keep their physical
 *              values. Needs [analysis] velocity_scale; refused when
 *              Re = s U H / nu > CP_STOKES_RE_MAX                  1
 *
 * Errors name "file:line:", the key, and the nearest valid key or the limit.
 */
#ifndef CP_SCENARIO_H
#define CP_SCENARIO_H

#include <stdio.h>

#include "cp_common.h"
#include "lbm.h"
#include "ib.h"
#include "units.h"
#include "scenario_ini.h"

#define CP_NAME_MAX 48

/* Largest Reynolds number s U H / nu that [numerics] stokes_scale accepts
 * (U = the mean flow speed: [analysis] velocity_scale at setup, the measured
 * mean |u| at run time). The inertial terms are O(Re) relative to the viscous
 * ones; tests/limits/test_stokes_scale measures a flow-field error of
 * 0.04 (s - 1) Re_1 with Re_1 from the largest speed, which is ~7 times the
 * mean in the fig1 scene: at Re = 0.1 (mean) the flow differs by ~3 % from
 * the unscaled one, the order of the 2 % target of issue 8 (perf/RESULTS.md
 * has what that does to the observables). */
#define CP_STOKES_RE_MAX 0.1

typedef enum { CP_INITIAL_UNIFORM = 0, CP_INITIAL_GAUSSIAN = 1 } cp_initial;

typedef struct {
    char name[CP_NAME_MAX];
    double D;         /* m^2/s   */
    double beta;      /* m^3/mol */
    double C0;        /* mol/m^3 */
    cp_initial initial;
    double centre[3]; /* m (gaussian)       */
    double width;     /* m (gaussian)       */
    double amplitude; /* mol/m^3 (gaussian) */
} cp_species;

typedef struct {
    char name[CP_NAME_MAX];
    int reactant;     /* index into species            */
    int product;      /* index into species, -1 = none */
    double r_m;       /* S r_m per bead, mol/s         */
    double K_M;       /* mol/m^3                       */
} cp_scenario_enzyme;

typedef struct {
    char name[CP_NAME_MAX]; /* "passive", or "grid.2.3" for array members */
    double x, y;            /* anchor, m                                  */
    int beads;              /* N                                          */
    double bond;            /* l0, m                                      */
    double anchor_height;   /* d, m                                       */
    double length;          /* L = d + (N - 1) l0, m                      */
    double radius;          /* a, m                                       */
    double kappa_b;         /* N m^2                                      */
    double k_s;             /* N/m; 0 = chosen by the post module         */
    int enzyme;             /* index into enzymes, -1 = passive           */
    double tilt;            /* initial tilt from the vertical, rad        */
    double tilt_azimuth;    /* its direction, rad counter-clockwise from +x */
} cp_post;

typedef struct {
    /* [domain] */
    int n[3];            /* cells per axis           */
    double size[3];      /* m                        */
    double dx;           /* m                        */
    int periodic[3];
    /* [fluid] */
    double nu, rho0, g;  /* m^2/s, kg/m^3, m/s^2     */
    double dt;           /* s: the step of the run (stokes_scale x dt_unscaled) */
    double dt_unscaled;  /* s (given or from tau)    */
    double stokes_scale; /* [numerics] s >= 1; nu stays physical, the model has nu/s */
    double tau;          /* lattice relaxation time  */
    cp_collision collision;
    double magic;
    /* chemistry and posts; counts of 0 mean "not in this scene" */
    int n_species, n_enzymes, n_posts;
    cp_species *species;
    cp_scenario_enzyme *enzymes;
    cp_post *posts;
    /* [body_force] */
    double force_density[3]; /* N/m^3 */
    /* [run] */
    double duration, output_interval, snapshot_interval, checkpoint_interval; /* s */
    long steps;                 /* round(duration / dt)              */
    long output_every, snapshot_every, checkpoint_every; /* steps; 0 = never */
    int threads;
    char output[256];
    /* [analysis] */
    double transient;      /* s */
    double velocity_scale; /* m/s; 0 = not given */
    /* [numerics] */
    cp_ib_kernel ib_kernel;   /* kernels/ib.h: peskin4, roma3, linear2 */
    int chemistry_every;
    int lbm_kernel;           /* 0 populations, 1 moments (kernels/lbm_tau1.h) */
    int ib_every;
    /* units */
    cp_lattice_units lu;
    char source[256];      /* file the scenario came from */
} cp_scenario;

/* Build a scenario from raw INI entries (after overrides). Checks every
 * section, key, unit and limit. Errors: CP_ERR_PARAM / CP_ERR_UNSTABLE with
 * "file:line: ..." naming the key and the nearest valid key or the limit;
 * *out is NULL on error. */
cp_status cp_scenario_create(const cp_ini *ini, cp_scenario **out, cp_msg *msg);

/* Read path, apply the n overrides in order ("section.key=value", see
 * scenario_ini.h), build the scenario. Errors: those of cp_ini_read_file,
 * cp_ini_apply_override and cp_scenario_create. */
cp_status cp_scenario_load(const char *path, const char *const *overrides, int n,
                           cp_scenario **out, cp_msg *msg);

/* Same from INI text in memory; name appears in messages. */
cp_status cp_scenario_load_string(const char *text, const char *name,
                                  const char *const *overrides, int n,
                                  cp_scenario **out, cp_msg *msg);

/* Free the scenario and set *s to NULL (NULL is fine). */
void cp_scenario_destroy(cp_scenario **s);

/* Index of the post / species / enzyme called name, or -1. */
int cp_scenario_find_post(const cp_scenario *s, const char *name);
int cp_scenario_find_species(const cp_scenario *s, const char *name);
int cp_scenario_find_enzyme(const cp_scenario *s, const char *name);

/* A derived number, for the start-up printout and HDF5 attributes. */
typedef struct {
    char name[96];   /* "tau", "D_lattice.H2O2", "Gr.H2O2", ...   */
    double value;
    char unit[24];   /* "1" for dimensionless, "s", "m/s", ...     */
    char about[120]; /* one line: what it is or how it was computed */
} cp_derived;

typedef struct {
    cp_derived *items;
    int n, cap;
    /* Warnings (not errors): numbers close to a limit, in sentences. */
    char (*warnings)[200];
    int n_warnings, cap_warnings;
} cp_derived_list;

/* Compute the derived numbers of s into list (which must be zeroed or
 * freed before). Errors: CP_ERR_NOMEM. */
cp_status cp_scenario_derive(const cp_scenario *s, cp_derived_list *list, cp_msg *msg);

/* The value of the derived number called name, or NaN. */
double cp_derived_get(const cp_derived_list *list, const char *name);

/* Free the list's storage (the struct itself is the caller's). */
void cp_derived_list_free(cp_derived_list *list);

/* Print a human summary: counts ("2 posts, 1 species, 1 enzyme" — "no posts:
 * no IB" when empty), then the derived numbers and warnings. */
void cp_scenario_print(const cp_scenario *s, const cp_derived_list *list, FILE *out);

#endif /* CP_SCENARIO_H */
