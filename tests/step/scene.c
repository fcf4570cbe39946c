#include "scene.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void scene_spec_default(scene_spec *p)
{
    memset(p, 0, sizeof *p);
    p->nx = 40; p->ny = 40; p->nz = 10;
    p->tau = 1.0;
    cp_coupled_params_default(&p->cp);
}

void scene_add_post(scene_spec *p, double x, double y, int coating)
{
    cp_post_spec *s = &p->post[p->nposts++];
    cp_post_spec_default(s);
    s->x0 = x;
    s->y0 = y;
    s->coating = coating;
}

static void die(const char *what, const cp_msg *m)
{
    printf("scene: %s: %s\n", what, m->text);
    exit(2);
}

void scene_build(scene *sc, const scene_spec *p)
{
    memset(sc, 0, sizeof *sc);
    cp_msg m;
    cp_lbm_params lp;
    cp_lbm_params_default(&lp);
    lp.nx = p->nx; lp.ny = p->ny; lp.nz = p->nz;
    for (int a = 0; a < 3; a++) lp.periodic[a] = p->periodic[a];
    lp.tau = p->tau;
    if (cp_lbm_create(&sc->lbm, &lp, &m) != CP_OK) die("lattice", &m);
    if (p->nposts > 0) {
        cp_posts_params pp;
        cp_posts_params_default(&pp);
        pp.nx = p->nx; pp.ny = p->ny; pp.nz = p->nz;
        for (int a = 0; a < 3; a++) pp.periodic[a] = p->periodic[a];
        pp.dt = p->cp.k_ib;
        pp.eta = (p->tau - 0.5) / 3.0;
        if (cp_posts_create(&sc->posts, &pp, p->nposts, p->post, &m) != CP_OK) die("posts", &m);
        cp_ib_params ip;
        cp_ib_params_default(&ip);
        ip.nx = p->nx; ip.ny = p->ny; ip.nz = p->nz;
        for (int a = 0; a < 3; a++) ip.periodic[a] = p->periodic[a];
        ip.max_beads = sc->posts->nbeads;
        if (cp_ib_create(&sc->ib, &ip, &m) != CP_OK) die("ib", &m);
    }
    if (p->nspecies > 0) {
        cp_ard_params ap;
        cp_ard_params_default(&ap);
        ap.nx = p->nx; ap.ny = p->ny; ap.nz = p->nz;
        for (int a = 0; a < 3; a++) ap.periodic[a] = p->periodic[a];
        ap.dt = p->cp.k_chem;
        ap.nspecies = p->nspecies;
        for (int j = 0; j < p->nspecies; j++) ap.sp[j] = p->sp[j];
        if (cp_ard_create(&sc->ard, &ap, &m) != CP_OK) die("species", &m);
    }
    if (cp_coupled_create(&sc->s, &p->cp, sc->lbm, sc->posts, sc->ib, sc->ard, p->nenz,
                          p->enz, &m) != CP_OK)
        die("coupled", &m);
}

void scene_destroy(scene *sc)
{
    cp_coupled_destroy(&sc->s);
    cp_ard_destroy(&sc->ard);
    cp_ib_destroy(&sc->ib);
    cp_posts_destroy(&sc->posts);
    cp_lbm_destroy(&sc->lbm);
}
