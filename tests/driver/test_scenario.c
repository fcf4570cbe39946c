/* test_scenario.c — INI scenarios: the shipped default.ini, derived numbers,
 * overrides, arrays, and an expect-error test for every check the loader
 * makes (message text checked, including file:line).
 * Usage: test_scenario DIR   (DIR = driver/scenarios) */
#include "cp_test.h"
#include "scenario.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* A small valid scene: 40 x 40 x 10 cells, water, no species, no posts. */
#define BASE_DOMAIN "[domain]\nsize = 40 x 40 x 10 cells\ndx = 100 um\n"
#define BASE_FLUID "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ndt = 1.67e-3 s\n"
#define BASE_RUN "[run]\nduration = 60 s\n"
#define BASE BASE_DOMAIN BASE_FLUID BASE_RUN
#define CHEM "[species H2O2]\nD = 1.4e-9 m^2/s\nbeta = 2e-4 1/mM\nC0 = 50 mM\n" \
             "[enzyme CAT]\nreactant = H2O2\nr_m = 1e-10 mol/s\nK_M = 37.5 mM\n"

static cp_scenario *load(const char *text, const char *const *ov, int n, cp_status *st, cp_msg *m)
{
    cp_scenario *s = NULL;
    *st = cp_scenario_load_string(text, "scen.ini", ov, n, &s, m);
    return s;
}

/* text must fail with code and a message containing needle */
static void expect_error(const char *what, const char *text, const char *const *ov, int n,
                         cp_status code, const char *needle)
{
    cp_msg m = {{0}};
    cp_status st;
    cp_scenario *s = load(text, ov, n, &st, &m);
    cp_check_error(st, code, &m, needle, what);
    cp_check(s == NULL, "%s: no scenario returned on error", what);
    cp_scenario_destroy(&s);
}

static void test_default(const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/default.ini", dir);
    cp_msg m = {{0}};
    cp_scenario *s = NULL;
    if (!cp_check_ok(cp_scenario_load(path, NULL, 0, &s, &m), &m, "default.ini loads")) return;

    cp_check(s->n[0] == 40 && s->n[1] == 40 && s->n[2] == 10, "default: 40 x 40 x 10 cells (%d %d %d)",
             s->n[0], s->n[1], s->n[2]);
    cp_check(!s->periodic[0] && !s->periodic[1] && !s->periodic[2], "default: walls on all faces");
    cp_check(s->n_species == 1 && s->n_enzymes == 1 && s->n_posts == 2,
             "default: 1 species, 1 enzyme, 2 posts (%d %d %d)", s->n_species, s->n_enzymes, s->n_posts);
    /* tau = 1/2 + 3 nu dt / dx^2 = 0.5 + 3e-6 * 1.67e-3 / 1e-8 = 1.001 exactly as the paper's
     * numbers give it (the paper calls it 1); relative 1e-12 = round-off of 3 products */
    cp_check_rel(s->tau, 1.001, 1e-12, "default: tau = 1.001");
    cp_check_rel(s->dt_unscaled, 1.67e-3, 1e-12, "default: dt = 1.67e-3 s before stokes_scale");
    cp_check_rel(s->dt, 3.34e-3, 1e-12, "default: the run's dt = stokes_scale 2 x 1.67e-3 s");
    cp_check_rel(s->nu, 1e-6, 1e-12, "default: nu");
    cp_check_rel(s->g, 9.81, 1e-12, "default: g");
    /* the main job's fast path: stokes_scale 2, so the step is 2 dt = 3.34e-3 s */
    cp_check(s->steps == 2155689, "default: steps = round(7200 / 3.34e-3) = 2155689 (%ld)", s->steps);
    cp_check(s->output_every == 2994, "default: output every round(10 / 3.34e-3) = 2994 steps (%ld)",
             s->output_every);
    int a = cp_scenario_find_post(s, "active"), p = cp_scenario_find_post(s, "passive");
    cp_check(a >= 0 && p >= 0, "default: posts 'active' and 'passive' exist");
    if (a >= 0 && p >= 0) {
        const cp_post *A = &s->posts[a], *P = &s->posts[p];
        cp_check_rel(A->x, 2e-3, 1e-12, "active post x = 2 mm");
        cp_check_rel(A->length, 0.8e-3, 1e-12, "active post L = 0.8 mm");
        cp_check_rel(A->bond, 1.75e-4, 1e-12, "bond 1.75 dx");
        cp_check_rel(A->anchor_height, 1e-4, 1e-12, "anchor height 1 dx");
        cp_check_rel(A->radius, 1.3e-4, 1e-12, "radius 1.3 dx");
        /* the paper's 0.057 pN mm^2 x the fitted factor F = 46 (CALIBRATION.md) */
        cp_check_rel(A->kappa_b, 2.622e-18, 1e-12, "kappa_b = 2.622 pN mm^2 = 2.622e-18 N m^2");
        cp_check_rel(P->tilt, 2.0 * 3.14159265358979323846 / 180.0, 1e-12, "passive post tilt 2 deg");
        cp_check_rel(A->tilt + 1.0, 1.0, 1e-15, "active post upright (no tilt)");
        cp_check(A->beads == 5, "5 beads");
        cp_check(A->enzyme == cp_scenario_find_enzyme(s, "CAT"), "active post coated with CAT");
        cp_check(P->enzyme == -1, "passive post uncoated");
        cp_check_rel(P->x, 3.3333e-3, 1e-12, "passive post x = 3.3333 mm");
    }
    const cp_species *h = &s->species[0];
    cp_check(strcmp(h->name, "H2O2") == 0, "species H2O2");
    cp_check_rel(h->C0, 50.0, 1e-12, "C0 = 50 mM = 50 mol/m^3");
    cp_check_rel(h->D, 1.4e-9, 1e-12, "D = 1.4e-9 m^2/s");
    /* the calibrated values (driver/scenarios/CALIBRATION.md) */
    cp_check_rel(h->beta, 1.67e-4, 1e-12, "beta = 1.67e-4 1/mM = 1.67e-4 m^3/mol");
    cp_check_rel(s->enzymes[0].K_M, 500.0, 1e-12, "K_M = 500 mM");
    cp_check_rel(s->enzymes[0].r_m, 9.41e-11, 1e-12, "S r_m = 9.41e-11 mol/s");
    cp_check(s->enzymes[0].reactant == 0 && s->enzymes[0].product == -1, "CAT: H2O2 -> (implicit)");

    cp_derived_list d = {0};
    if (cp_check_ok(cp_scenario_derive(s, &d, &m), &m, "default: derived numbers")) {
        cp_check_rel(cp_derived_get(&d, "tau"), 1.001, 1e-12, "derived tau");
        cp_check_rel(cp_derived_get(&d, "nu_lattice"), 0.501 / 3, 1e-12, "derived nu_lattice = (tau - 1/2)/3");
        /* default.ini runs the fast path stokes_scale S = 2 (nu/S, forces/S, dt x S):
         * every lattice number below is the unscaled one times S (Gr and Re are
         * those of the scaled flow; Re_unscaled is the physical one) */
        const double S = 2.0, dts = S * 1.67e-3;
        cp_check_rel(cp_derived_get(&d, "D_lattice.H2O2"), 1.4e-9 * dts / 1e-8, 1e-12,
                     "derived D dt/dx^2 = 2 x 2.338e-4");
        cp_check_rel(cp_derived_get(&d, "Gr.H2O2"), S * 81.9135, 1e-12, "derived Gr = 2 x 81.9135");
        cp_check_rel(cp_derived_get(&d, "Ma"), 5e-6 * dts / 1e-4 * sqrt(3.0), 1e-12,
                     "derived Ma = U dt/dx sqrt(3)");
        cp_check_rel(cp_derived_get(&d, "Re"), S * 5e-6 * 1e-3 / 1e-6, 1e-12, "derived Re = S U H / nu = 1e-2");
        cp_check_rel(cp_derived_get(&d, "Re_unscaled"), 5e-6 * 1e-3 / 1e-6, 1e-12,
                     "derived Re_unscaled = U H / nu = 5e-3");
        cp_check_rel(cp_derived_get(&d, "Pe.H2O2"), 5e-6 * 1e-3 / 1.4e-9, 1e-12, "derived Pe = U H / D");
        cp_check_rel(cp_derived_get(&d, "g_lattice"), 9.81 / S * dts * dts / 1e-4, 1e-12,
                     "derived g dt^2/dx (g / S)");
        cp_check_rel(cp_derived_get(&d, "t_half.CAT"), 1.6e-8 * (500.0 * log(2.0) + 25.0) / (5 * 9.41e-11), 1e-12,
                     "derived well-mixed t_half (CAT)");
        cp_check(cp_derived_get(&d, "posts") == 2 && cp_derived_get(&d, "species") == 1,
                 "derived counts: 2 posts, 1 species");
        cp_scenario_print(s, &d, stdout);
    }
    cp_derived_list_free(&d);
    cp_scenario_destroy(&s);
    cp_check(s == NULL, "destroy nulls the pointer");

    /* overrides change values as if written in the file */
    const char *ov[] = {"post passive.kappa_b=0.035 pN mm^2", "run.duration=60s",
                        "analysis.transient = 10 s", "numerics.chemistry_every=4",
                        "body_force.force_density=0, 0, -1e-3 N/m^3"};
    if (cp_check_ok(cp_scenario_load(path, ov, 5, &s, &m), &m, "default.ini with overrides")) {
        cp_check_rel(s->posts[cp_scenario_find_post(s, "passive")].kappa_b, 0.035e-18, 1e-12,
                     "override: passive kappa_b = 0.035 pN mm^2");
        cp_check_rel(s->posts[cp_scenario_find_post(s, "active")].kappa_b, 2.622e-18, 1e-12,
                     "override leaves the other post alone");
        cp_check_rel(s->duration, 60.0, 1e-12, "override: duration = 60 s");
        cp_check(s->chemistry_every == 4, "override: chemistry_every = 4");
        cp_check_rel(s->force_density[2], -1e-3, 1e-12, "override creates [body_force]");
    }
    cp_scenario_destroy(&s);

    const char *bad_key[] = {"fluid.viscosity=2e-6 m^2/s"};
    cp_check_error(cp_scenario_load(path, bad_key, 1, &s, &m), CP_ERR_PARAM, &m,
                   "override 'fluid.viscosity=2e-6 m^2/s': unknown key 'viscosity' in [fluid]; did you mean 'nu'?",
                   "override of an unknown key");
    const char *bad_post[] = {"post pasive.kappa_b=0.035 pN mm^2"};
    cp_check_error(cp_scenario_load(path, bad_post, 1, &s, &m), CP_ERR_PARAM, &m,
                   "there is no [post pasive]", "override of a missing post");
    cp_check(strstr(m.text, "did you mean 'passive'?") != NULL, "  ... suggests 'passive': %s", m.text);
    const char *bad_unit[] = {"run.duration=60"};
    cp_check_error(cp_scenario_load(path, bad_unit, 1, &s, &m), CP_ERR_PARAM, &m,
                   "override 'run.duration=60': [run] duration = 60: missing unit: write '60 min', not '60'",
                   "override with a missing unit");
    cp_check_error(cp_scenario_load("/nonexistent/scen.ini", NULL, 0, &s, &m), CP_ERR_IO, &m,
                   "cannot read '/nonexistent/scen.ini': No such file", "unreadable file");
}

static void test_small_scenes(void)
{
    cp_msg m = {{0}};
    cp_status st;

    /* least scene: counts tell that nothing beyond the fluid is built */
    cp_scenario *s = load(BASE, NULL, 0, &st, &m);
    if (cp_check_ok(st, &m, "minimal scene loads")) {
        cp_check(s->n_posts == 0 && s->n_species == 0 && s->n_enzymes == 0 && !s->posts && !s->species,
                 "minimal scene: no posts, no species, nothing allocated");
        cp_check(s->output_every == lround(10 / 1.67e-3), "default output interval 10 s");
        cp_check(s->collision == CP_COLLIDE_BGK && s->ib_kernel == CP_IB_PESKIN4, "defaults bgk, peskin4");
        char buf[512] = "";
        FILE *f = fmemopen(buf, sizeof buf, "w");
        if (f) {
            cp_scenario_print(s, NULL, f);
            fclose(f);
        }
        cp_check(strstr(buf, "no posts: no IB") && strstr(buf, "no species"), "summary says: %s", buf);
    }
    cp_scenario_destroy(&s);

    /* tau given instead of dt; size in mm with one unit; periodic axes; TRT */
    s = load("[domain]\nsize = 4 x 2 x 1 mm\ndx = 100 um\nboundary = periodic periodic walls\n"
             "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ntau = 0.8\ncollision = trt\nmagic = 0.25\n"
             BASE_RUN, NULL, 0, &st, &m);
    if (cp_check_ok(st, &m, "tau-given scene loads")) {
        cp_check_rel(s->dt, 0.3 * 1e-8 / 3e-6, 1e-12, "dt = (tau - 1/2) dx^2 / (3 nu) = 1e-3 s");
        cp_check(s->n[0] == 40 && s->n[1] == 20 && s->n[2] == 10, "4 x 2 x 1 mm = 40 x 20 x 10 cells");
        cp_check(s->periodic[0] && s->periodic[1] && !s->periodic[2], "periodic x, y; walls z");
        cp_check(s->collision == CP_COLLIDE_TRT && s->magic == 0.25, "trt with magic 0.25");
    }
    cp_scenario_destroy(&s);

    /* an array of posts with a per-post override */
    s = load(BASE CHEM "[array grid]\norigin = 0.4 mm, 0.4 mm\nspacing = 0.8 mm, 0.8 mm\ncount = 5 x 4\n"
             "kappa_b = 0.17 pN mm^2\nlength = 0.8 mm\noverride.3.2.coating = CAT\n"
             "override.5.4.kappa_b = 0.5 pN mm^2\n", NULL, 0, &st, &m);
    if (cp_check_ok(st, &m, "array scene loads")) {
        cp_check(s->n_posts == 20, "5 x 4 array = 20 posts (%d)", s->n_posts);
        int c = cp_scenario_find_post(s, "grid.3.2"), l = cp_scenario_find_post(s, "grid.5.4");
        cp_check(c >= 0 && l >= 0, "posts named grid.I.J");
        if (c >= 0 && l >= 0) {
            cp_check_rel(s->posts[c].x, 0.4e-3 + 2 * 0.8e-3, 1e-12, "grid.3.2 x = origin + 2 spacing");
            cp_check_rel(s->posts[c].y, 0.4e-3 + 1 * 0.8e-3, 1e-12, "grid.3.2 y = origin + 1 spacing");
            cp_check(s->posts[c].enzyme == 0, "grid.3.2 coated (override)");
            cp_check_rel(s->posts[l].kappa_b, 0.5e-18, 1e-12, "grid.5.4 kappa_b overridden");
            cp_check_rel(s->posts[0].kappa_b, 0.17e-18, 1e-12, "grid.1.1 shares kappa_b");
            cp_check(s->posts[0].enzyme == -1, "grid.1.1 passive");
        }
    }
    cp_scenario_destroy(&s);
    const char *ov_arr[] = {"array grid.override.1.1.coating=CAT"};
    s = load(BASE CHEM "[array grid]\norigin = 0.4 mm, 0.4 mm\nspacing = 0.8 mm, 0.8 mm\ncount = 2 x 2\n"
             "kappa_b = 0.17 pN mm^2\nlength = 0.8 mm\n", ov_arr, 1, &st, &m);
    if (cp_check_ok(st, &m, "array member override from the command line"))
        cp_check(s->posts[0].enzyme == 0, "grid.1.1 coated by the override");
    cp_scenario_destroy(&s);

    /* gaussian initial condition */
    s = load(BASE "[species U]\nD = 1.38e-9 m^2/s\nbeta = -1e-4 1/mM\nC0 = 0 mM\ninitial = gaussian\n"
             "centre = 2, 2, 0.5 mm\nwidth = 3 cells\namplitude = 10 mM\n", NULL, 0, &st, &m);
    if (cp_check_ok(st, &m, "gaussian species loads")) {
        cp_check_rel(s->species[0].centre[2], 0.5e-3, 1e-12, "centre z = 0.5 mm (shared unit)");
        cp_check_rel(s->species[0].width, 3e-4, 1e-12, "width 3 cells = 0.3 mm");
        cp_check(s->species[0].beta < 0, "negative beta allowed (urease)");
    }
    cp_scenario_destroy(&s);
}

static void test_errors(void)
{
    /* line numbers: BASE_DOMAIN is lines 1-3, [fluid] line 4, nu line 5 */
    expect_error("unknown key with a suggestion",
                 BASE_DOMAIN "[fluid]\nviscosity = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ndt = 1.67e-3 s\n" BASE_RUN,
                 NULL, 0, CP_ERR_PARAM, "scen.ini:5: unknown key 'viscosity' in [fluid]; did you mean 'nu'?");
    expect_error("misspelt key", BASE_DOMAIN "[fluid]\nnu = 1e-6 m^2/s\nrh0 = 1000 kg/m^3\ndt = 1.67e-3 s\n" BASE_RUN,
                 NULL, 0, CP_ERR_PARAM, "scen.ini:6: unknown key 'rh0' in [fluid]; did you mean 'rho0'?");
    expect_error("duplicate empty section", BASE "[run]\n", NULL, 0, CP_ERR_PARAM, "duplicate section [run]");
    expect_error("unknown key lists valid keys", BASE_DOMAIN BASE_FLUID "[run]\nduration = 1 h\nzzzzzzzz = 3\n",
                 NULL, 0, CP_ERR_PARAM, "scen.ini:10: unknown key 'zzzzzzzz' in [run]; valid keys: duration,");
    expect_error("unknown section", BASE "[fluidd]\nnu = 1e-6 m^2/s\n", NULL, 0, CP_ERR_PARAM,
                 "scen.ini:10: unknown section [fluidd]; did you mean [fluid]?");
    expect_error("empty unknown section", BASE "[bodyforce]\n", NULL, 0, CP_ERR_PARAM,
                 "scen.ini:10: unknown section [bodyforce]; did you mean [body_force]?");
    expect_error("missing unit", BASE_DOMAIN "[fluid]\nnu = 1e-6\nrho0 = 1000 kg/m^3\ndt = 1.67e-3 s\n" BASE_RUN,
                 NULL, 0, CP_ERR_PARAM, "scen.ini:5: [fluid] nu = 1e-6: missing unit: write '1e-6 m^2/s', not '1e-6'");
    expect_error("wrong dimension", BASE_DOMAIN "[fluid]\nnu = 1e-6 m/s\nrho0 = 1000 kg/m^3\ndt = 1.67e-3 s\n" BASE_RUN,
                 NULL, 0, CP_ERR_PARAM, "expected a diffusivity or kinematic viscosity (e.g. '1e-6 m^2/s'), got '1e-6 m/s'");
    expect_error("tau = 1/2", BASE_DOMAIN "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ntau = 0.5\n" BASE_RUN,
                 NULL, 0, CP_ERR_UNSTABLE, "scen.ini:7: [fluid] tau = 0.5: tau = 0.5 must exceed 1/2");
    expect_error("tau < 1/2", BASE_DOMAIN "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ntau = 0.3\n" BASE_RUN,
                 NULL, 0, CP_ERR_UNSTABLE, "must exceed 1/2");
    expect_error("duplicate empty section [fluid]", BASE "[fluid]\n", NULL, 0, CP_ERR_PARAM, "duplicate section [fluid] (first at line 4)");
    expect_error("both dt and tau", BASE_DOMAIN BASE_FLUID "tau = 1\n" BASE_RUN, NULL, 0, CP_ERR_PARAM,
                 "give dt or tau, not both");
    expect_error("duplicate section", BASE_DOMAIN BASE_FLUID BASE_RUN "[fluid]\nnu = 2e-6 m^2/s\n", NULL, 0,
                 CP_ERR_PARAM, "scen.ini:10: duplicate section [fluid] (first at line 4)");
    expect_error("duplicate named section", BASE CHEM "[species H2O2]\nD = 1e-9 m^2/s\n", NULL, 0, CP_ERR_PARAM,
                 "duplicate section [species H2O2] (first at line 10)");
    expect_error("duplicate key", BASE_DOMAIN "[fluid]\nnu = 1e-6 m^2/s\nnu = 2e-6 m^2/s\n", NULL, 0, CP_ERR_PARAM,
                 "scen.ini:6: duplicate key 'nu' in [fluid] (first at line 5)");
    expect_error("missing required key", BASE_DOMAIN "[fluid]\nrho0 = 1000 kg/m^3\ndt = 1.67e-3 s\n" BASE_RUN,
                 NULL, 0, CP_ERR_PARAM, "scen.ini:4: [fluid] is missing the required key 'nu'");
    expect_error("missing section", BASE_DOMAIN BASE_FLUID, NULL, 0, CP_ERR_PARAM, "missing section [run]");
    expect_error("diffusion number", BASE "[species X]\nD = 1e-6 m^2/s\nbeta = 0 1/M\nC0 = 1 mM\n", NULL, 0,
                 CP_ERR_UNSTABLE, "diffusion number D dt/dx^2 = 0.167 exceeds 1/6");
    expect_error("size not whole cells", "[domain]\nsize = 4.05 mm x 4 mm x 1 mm\ndx = 100 um\n" BASE_FLUID BASE_RUN,
                 NULL, 0, CP_ERR_PARAM, "Lx = 4.05 mm is not a whole number of cells (40.5 x dx = 100 um)");
    expect_error("size with two components", "[domain]\nsize = 4 mm x 4 mm\ndx = 100 um\n" BASE_FLUID BASE_RUN,
                 NULL, 0, CP_ERR_PARAM, "expected 3 components");

#define POST(name, x, y) "[post " name "]\nx = " x "\ny = " y "\nkappa_b = 0.057 pN mm^2\nlength = 0.8 mm\n"
    expect_error("post outside the chamber", BASE POST("p", "4.5 mm", "2 mm"), NULL, 0, CP_ERR_PARAM,
                 "scen.ini:11: [post p] x = 4.5 mm: post 'p': anchor x = 4.5 mm lies outside the chamber [0, 4 mm]");
    expect_error("post at a wall", BASE POST("p", "2 mm", "0.1 mm"), NULL, 0, CP_ERR_PARAM,
                 "scen.ini:12: [post p] y = 0.1 mm: post 'p': anchor y = 0.1 mm is closer than its radius a = 0.13 mm to a wall");
    expect_error("overlapping posts", BASE POST("p", "2 mm", "2 mm") POST("q", "2.2 mm", "2 mm"), NULL, 0,
                 CP_ERR_PARAM, "scen.ini:15: [post q] posts 'p' and 'q' overlap: anchors 0.2 mm apart, closer than a + a = 0.26 mm");
    expect_error("post taller than the chamber", BASE "[post p]\nx = 2 mm\ny = 2 mm\nkappa_b = 0.057 pN mm^2\nlength = 1.2 mm\n",
                 NULL, 0, CP_ERR_PARAM, "post 'p' is taller than the chamber: L = d + (N - 1) bond = 1.2 mm >= Lz = 1 mm");
    expect_error("length and bond disagree", BASE "[post p]\nx = 2 mm\ny = 2 mm\nkappa_b = 0.057 pN mm^2\n"
                 "length = 0.8 mm\nbond = 2 cells\n", NULL, 0, CP_ERR_PARAM, "disagrees with bond");
    expect_error("enzyme names a missing species", BASE "[species H2O2]\nD = 1.4e-9 m^2/s\nbeta = 2e-4 1/mM\nC0 = 50 mM\n"
                 "[enzyme CAT]\nreactant = H202\nr_m = 1e-10 mol/s\nK_M = 37.5 mM\n", NULL, 0, CP_ERR_PARAM,
                 "scen.ini:15: [enzyme CAT] reactant = H202: no species 'H202'; did you mean 'H2O2'?");
    expect_error("enzyme without species", BASE "[enzyme UR]\nreactant = urea\nr_m = 1e-10 mol/s\nK_M = 3 mM\n",
                 NULL, 0, CP_ERR_PARAM, "no species 'urea' (add a [species urea] section); this scenario has no species");
    expect_error("coating names a missing enzyme", BASE CHEM POST("p", "2 mm", "2 mm") "coating = CTA\n", NULL, 0,
                 CP_ERR_PARAM, "no enzyme 'CTA'; did you mean 'CAT'?");
    expect_error("array override outside the array", BASE CHEM "[array g]\norigin = 1 mm, 1 mm\nspacing = 1 mm, 1 mm\n"
                 "count = 2 x 2\nkappa_b = 0.1 pN mm^2\nlength = 0.8 mm\noverride.3.1.coating = CAT\n", NULL, 0,
                 CP_ERR_PARAM, "post (3, 1) is not in this 2 x 2 array");
    expect_error("array override of an unknown key", BASE "[array g]\norigin = 1 mm, 1 mm\nspacing = 1 mm, 1 mm\n"
                 "count = 2 x 2\nkappa_b = 0.1 pN mm^2\noverride.1.1.kapa_b = 1 pN mm^2\n", NULL, 0, CP_ERR_PARAM,
                 "unknown post key 'kapa_b'; did you mean 'kappa_b'?");
    expect_error("key with no effect", BASE_DOMAIN BASE_FLUID "magic = 0.25\n" BASE_RUN, NULL, 0, CP_ERR_PARAM,
                 "the magic parameter applies to collision = trt only");
    expect_error("gaussian without width", BASE "[species X]\nD = 1e-9 m^2/s\nbeta = 0 1/M\nC0 = 1 mM\n"
                 "initial = gaussian\ncentre = 1, 1, 0.5 mm\namplitude = 1 mM\n", NULL, 0, CP_ERR_PARAM,
                 "is missing the required key 'width'");
    expect_error("bad choice", BASE_DOMAIN BASE_FLUID "collision = bkg\n" BASE_RUN, NULL, 0, CP_ERR_PARAM,
                 "unknown choice; write bgk or trt (did you mean 'bgk'?)");
    expect_error("transient past the end", BASE "[analysis]\ntransient = 2 min\n", NULL, 0, CP_ERR_PARAM,
                 "must lie in [0, duration = 60 s)");
    expect_error("interval below dt", BASE "output_interval = 1 ms\n", NULL, 0, CP_ERR_PARAM,
                 "is shorter than the time step");
    expect_error("key before any section", "nu = 1e-6 m^2/s\n" BASE, NULL, 0, CP_ERR_PARAM,
                 "scen.ini:1: key 'nu' comes before any [section]");
    expect_error("indented continuation", BASE_DOMAIN "[fluid]\nnu = 1e-6 m^2/s\n  rho0 = 1000 kg/m^3\n", NULL, 0,
                 CP_ERR_PARAM, "scen.ini:6: this line is indented, so it is read as a continuation of 'nu'");
    expect_error("syntax error", BASE "this line has no equals sign\n", NULL, 0, CP_ERR_PARAM,
                 "scen.ini:10: cannot read 'this line has no equals sign'");
    expect_error("unnamed species", BASE "[species]\nD = 1e-9 m^2/s\n", NULL, 0, CP_ERR_PARAM,
                 "scen.ini:10: [species] needs a name");
    expect_error("named fluid", BASE "[numerics water]\n", NULL, 0, CP_ERR_PARAM, "takes no name");

    /* inih reads lines of up to 200 bytes; a longer one must not be cut silently */
    char longline[600];
    snprintf(longline, sizeof longline, BASE "; %0250d\n", 0);
    expect_error("line too long", longline, NULL, 0, CP_ERR_PARAM, "scen.ini:10: line is longer than");

    /* Windows line ends read like Unix ones */
    {
        cp_msg m = {{0}};
        cp_status st;
        cp_scenario *s = load("[domain]\r\nsize = 40 x 40 x 10 cells\r\ndx = 100 um\r\n[fluid]\r\n"
                              "nu = 1e-6 m^2/s\r\nrho0 = 1000 kg/m^3\r\ndt = 1.67e-3 s\r\n[run]\r\n"
                              "duration = 60 s ; one minute\r\n", NULL, 0, &st, &m);
        if (cp_check_ok(st, &m, "CRLF file with an inline comment loads"))
            cp_check_rel(s->duration, 60.0, 1e-12, "CRLF: duration = 60 s");
        cp_scenario_destroy(&s);
    }

    /* override syntax */
    const char *bad[][2] = {
        {"fluid.nu", "no '='"},
        {"fluid=1e-6 m^2/s", "bad override 'fluid=1e-6 m^2/s'"},
        {"fluid.=1e-6 m^2/s", "empty key"},
        {"fluid.nu=", "empty value"},
        {"post .x=1 mm", "empty section name"},
        {"post p x=1 mm", "no '.' before the key"},
        {".nu=1", "bad override"},
        {"fluid.n u=1", "key has a space"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char what[120];
        snprintf(what, sizeof what, "bad override syntax '%s'", bad[i][0]);
        expect_error(what, BASE, &bad[i][0], 1, CP_ERR_PARAM, bad[i][1]);
    }
    const char *unk[] = {"fluid.viscosity=1e-6 m^2/s"};
    expect_error("override of an unknown key", BASE, unk, 1, CP_ERR_PARAM,
                 "override 'fluid.viscosity=1e-6 m^2/s': unknown key 'viscosity' in [fluid]; did you mean 'nu'?");
    const char *unks[] = {"fluidd.nu=1e-6 m^2/s"};
    expect_error("override of an unknown section", BASE, unks, 1, CP_ERR_PARAM,
                 "override 'fluidd.nu=1e-6 m^2/s': unknown section [fluidd]; did you mean [fluid]?");
    const char *tau[] = {"fluid.dt=1e-12 s"};
    expect_error("override to an unstable tau", BASE, tau, 1, CP_ERR_UNSTABLE,
                 "override 'fluid.dt=1e-12 s': [fluid] dt = 1e-12 s: tau = 0.5000000003 is below the BGK stability margin 0.51; "
                 "raise nu or dt (dt >= 3.333e-05 s passes)");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s SCENARIO_DIR\n", argv[0]);
        return 2;
    }
    test_default(argv[1]);
    test_small_scenes();
    test_errors();
    return cp_test_finish();
}
