#include "lbm_reference.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double ref_urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

cp_lbm *ref_random_lattice(const cp_lbm_params *p, unsigned *seed)
{
    cp_lbm *l;
    cp_msg m;
    if (cp_lbm_create(&l, p, &m) != CP_OK) { printf("%s\n", m.text); exit(2); }
    size_t n = l->ncells;
    cp_real *rho = malloc(n * sizeof *rho), *u[3];
    for (int a = 0; a < 3; a++) u[a] = malloc(n * sizeof(cp_real));
    if (!rho || !u[0] || !u[1] || !u[2]) { printf("out of memory\n"); exit(2); }
    for (size_t c = 0; c < n; c++) {
        rho[c] = (cp_real)(1 + 0.01 * (ref_urand(seed) - 0.5));
        for (int a = 0; a < 3; a++) u[a][c] = (cp_real)(0.02 * (ref_urand(seed) - 0.5));
    }
    cp_lbm_init_equilibrium(l, rho, u[0], u[1], u[2]);
    free(rho);
    for (int a = 0; a < 3; a++) free(u[a]);
    return l;
}

static const int CX[19] = {0, 1, -1, 0, 0, 0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 0, 0, 0, 0};
static const int CY[19] = {0, 0, 0, 1, -1, 0, 0, 1, -1, -1, 1, 0, 0, 0, 0, 1, -1, 1, -1};
static const int CZ[19] = {0, 0, 0, 0, 0, 1, -1, 0, 0, 0, 0, 1, -1, -1, 1, 1, -1, -1, 1};

static double weight(int i)
{
    int n = abs(CX[i]) + abs(CY[i]) + abs(CZ[i]);
    return n == 0 ? 1.0 / 3 : n == 1 ? 1.0 / 18 : 1.0 / 36;
}

static int opposite(int i)
{
    for (int j = 0; j < 19; j++)
        if (CX[j] == -CX[i] && CY[j] == -CY[i] && CZ[j] == -CZ[i]) return j;
    return -1;
}

void ref_create(ref_lbm *r, const cp_lbm *l)
{
    r->nx = l->nx; r->ny = l->ny; r->nz = l->nz;
    for (int a = 0; a < 3; a++) { r->periodic[a] = l->periodic[a]; r->body[a] = l->body_force[a]; }
    r->omega_plus = l->omega_plus;
    r->omega_minus = l->omega_minus;
    size_t n = l->ncells;
    r->f = calloc(n * 19, sizeof(double));
    r->fnew = calloc(n * 19, sizeof(double));
    r->fx = l->use_force_field ? l->fx : NULL;
    r->fy = l->use_force_field ? l->fy : NULL;
    r->fz = l->use_force_field ? l->fz : NULL;
    /* the stencil tables of the tests must agree with kernels/d3q19.h */
    for (size_t c = 0; c < n; c++) {
        double g[CP_Q];
        cp_lbm_get_cell(l, c, g);
        for (int i = 0; i < 19; i++) {
            /* map kernel direction i to the reference's own numbering */
            int j;
            for (j = 0; j < 19; j++)
                if (CX[j] == cp_d3q19_cx[i] && CY[j] == cp_d3q19_cy[i] && CZ[j] == cp_d3q19_cz[i]) break;
            r->f[c * 19 + j] = g[i] + weight(j);
        }
    }
}

void ref_destroy(ref_lbm *r)
{
    free(r->f);
    free(r->fnew);
}

void ref_step(ref_lbm *r)
{
    const int nx = r->nx, ny = r->ny, nz = r->nz;
    for (int z = 0; z < nz; z++)
        for (int y = 0; y < ny; y++)
            for (int x = 0; x < nx; x++) {
                size_t c = (size_t)x + nx * ((size_t)y + (size_t)ny * z);
                double *f = r->f + c * 19;
                double F[3] = {r->body[0], r->body[1], r->body[2]};
                if (r->fx) { F[0] = r->fx[c]; F[1] = r->fy[c]; F[2] = r->fz[c]; }
                double rho = 0, u[3] = {0, 0, 0};
                for (int i = 0; i < 19; i++) {
                    rho += f[i];
                    u[0] += CX[i] * f[i];
                    u[1] += CY[i] * f[i];
                    u[2] += CZ[i] * f[i];
                }
                for (int a = 0; a < 3; a++) u[a] = (u[a] + 0.5 * F[a]) / rho;
                double feq[19], S[19], post[19];
                double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                for (int i = 0; i < 19; i++) {
                    double cu = CX[i] * u[0] + CY[i] * u[1] + CZ[i] * u[2];
                    feq[i] = weight(i) * rho * (1 + 3 * cu + 4.5 * cu * cu - 1.5 * uu);
                    double cF = CX[i] * F[0] + CY[i] * F[1] + CZ[i] * F[2];
                    double uF = u[0] * F[0] + u[1] * F[1] + u[2] * F[2];
                    S[i] = weight(i) * (3 * (cF - uF) + 9 * cu * cF);
                }
                for (int i = 0; i < 19; i++) {
                    int o = opposite(i);
                    double fp = 0.5 * (f[i] + f[o]), fm = 0.5 * (f[i] - f[o]);
                    double ep = 0.5 * (feq[i] + feq[o]), em = 0.5 * (feq[i] - feq[o]);
                    double sp = 0.5 * (S[i] + S[o]), sm = 0.5 * (S[i] - S[o]);
                    post[i] = f[i] - r->omega_plus * (fp - ep) - r->omega_minus * (fm - em)
                              + (1 - 0.5 * r->omega_plus) * sp + (1 - 0.5 * r->omega_minus) * sm;
                }
                for (int i = 0; i < 19; i++) {
                    int d[3] = {x + CX[i], y + CY[i], z + CZ[i]};
                    int n[3] = {nx, ny, nz}, wall = 0;
                    for (int a = 0; a < 3; a++) {
                        if (d[a] < 0 || d[a] >= n[a]) {
                            if (r->periodic[a]) d[a] = (d[a] + n[a]) % n[a];
                            else wall = 1;
                        }
                    }
                    if (wall) r->fnew[c * 19 + opposite(i)] = post[i];
                    else r->fnew[((size_t)d[0] + nx * ((size_t)d[1] + (size_t)ny * d[2])) * 19 + i] = post[i];
                }
            }
    double *t = r->f; r->f = r->fnew; r->fnew = t;
}
