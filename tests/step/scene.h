/* scene.h — build a coupled scene (lattice + posts + species + enzymes) for
 * the tests of the coupled step, in lattice units. */
#ifndef TEST_SCENE_H
#define TEST_SCENE_H

#include "step.h"

typedef struct {
    int nx, ny, nz, periodic[3];
    double tau;
    int nposts;
    cp_post_spec post[8];
    int nspecies;
    cp_ard_species sp[4];
    int nenz;
    cp_enzyme enz[4];
    cp_coupled_params cp;
} scene_spec;

typedef struct {
    cp_lbm *lbm;
    cp_posts *posts;
    cp_ib *ib;
    cp_ard *ard;
    cp_coupled *s;
} scene;

/* paper-like defaults: 40x40x10 walls, tau = 1, no posts, no species */
void scene_spec_default(scene_spec *p);
/* a post of the paper's shape at (x, y) with a coating */
void scene_add_post(scene_spec *p, double x, double y, int coating);
/* build; exits with the message on failure */
void scene_build(scene *sc, const scene_spec *p);
void scene_destroy(scene *sc);
#endif
