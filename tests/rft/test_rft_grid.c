/* The cell-centred grid interpolator: exact for fields linear in each
 * coordinate between cell centres, linear from u = 0 on a wall face to the
 * first centre, 0 outside; float and double arrays agree; the filament in a
 * grid shear flow follows the analytic shear exactly. */
#include "rft.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

enum { NX = 6, NY = 5, NZ = 8 };

int main(void)
{
    cp_msg m = {""};
    const double dx = 0.25, org[3] = {-0.75, -0.5, 0.0};
    static double ux[NX * NY * NZ], uy[NX * NY * NZ], uz[NX * NY * NZ];
    static float fx[NX * NY * NZ], fy[NX * NY * NZ], fz[NX * NY * NZ];
    /* u = (a(x), b(y), c(z)) products: trilinear-exact inside the centres */
    for (int k = 0; k < NZ; ++k)
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i) {
                double x = org[0] + (i + 0.5) * dx, y = org[1] + (j + 0.5) * dx, z = org[2] + (k + 0.5) * dx;
                int c = i + NX * (j + NY * k);
                ux[c] = 1.0 + 0.3 * x + 0.7 * y * z + x * y * z;
                uy[c] = -y + 3.0 * z;
                uz[c] = 0.25 * x * z;
                fx[c] = (float)ux[c]; fy[c] = (float)uy[c]; fz[c] = (float)uz[c];
            }
    cp_rft_grid g = {NX, NY, NZ, dx, {org[0], org[1], org[2]}, ux, uy, uz, NULL, NULL, NULL};
    cp_check_ok(cp_rft_grid_check(&g, &m), &m, "double grid");
    cp_rft_grid gf = g;
    gf.ux = gf.uy = gf.uz = NULL;
    gf.uxf = fx; gf.uyf = fy; gf.uzf = fz;
    cp_check_ok(cp_rft_grid_check(&gf, &m), &m, "float grid");

    /* inside the hull of centres: exact to round-off */
    double emax = 0, fmaxd = 0;
    unsigned s = 1;
    for (int t = 0; t < 2000; ++t) {
        double p[3], u[3], v[3];
        for (int c = 0; c < 3; ++c) {
            s = s * 1103515245u + 12345u;
            double f = ((s >> 8) & 0xffff) / 65535.0;
            int n = c == 0 ? NX : c == 1 ? NY : NZ;
            p[c] = org[c] + (0.5 + f * (n - 1)) * dx;
        }
        cp_rft_grid_sample(&g, p, u);
        cp_rft_grid_sample(&gf, p, v);
        double ex[3] = {1.0 + 0.3 * p[0] + 0.7 * p[1] * p[2] + p[0] * p[1] * p[2], -p[1] + 3.0 * p[2], 0.25 * p[0] * p[2]};
        for (int c = 0; c < 3; ++c) {
            emax = fmax(emax, fabs(u[c] - ex[c]));
            fmaxd = fmax(fmaxd, fabs(u[c] - v[c]));
        }
    }
    cp_check(emax < 1e-13, "trilinear field reproduced between centres to %.2e (round-off, tol 1e-13)", emax);
    /* float storage: relative rounding 6e-8 of |u| <= 5 */
    cp_check(fmaxd < 5e-7, "float arrays agree with double to %.2e (float rounding, tol 5e-7)", fmaxd);

    /* walls: u = 0 on the faces, linear from the face to the first centre */
    double u[3], p[3] = {org[0] + 2.5 * dx, org[1] + 2.5 * dx, org[2]};
    cp_rft_grid_sample(&g, p, u);
    cp_check(u[0] == 0.0 && u[1] == 0.0 && u[2] == 0.0, "u = 0 on the wall face z = 0 (%g %g %g)", u[0], u[1], u[2]);
    p[2] = org[2] + 0.25 * dx; /* halfway between wall and first centre */
    double uc[3], pc[3] = {p[0], p[1], org[2] + 0.5 * dx};
    cp_rft_grid_sample(&g, p, u);
    cp_rft_grid_sample(&g, pc, uc);
    cp_check(fabs(u[0] - 0.5 * uc[0]) < 1e-14 && fabs(u[1] - 0.5 * uc[1]) < 1e-14,
             "halfway to the wall: half the first-centre velocity (%.6g vs %.6g)", u[0], 0.5 * uc[0]);
    p[2] = org[2] + NZ * dx; /* top face */
    cp_rft_grid_sample(&g, p, u);
    cp_check(u[0] == 0.0 && u[1] == 0.0, "u = 0 on the top face");
    p[0] = org[0] - 0.01; p[2] = 0.5;
    cp_rft_grid_sample(&g, p, u);
    cp_check(u[0] == 0.0 && u[1] == 0.0 && u[2] == 0.0, "u = 0 outside the box");

    /* bad grids */
    cp_rft_grid b = g; b.nz = 0;
    cp_check_error(cp_rft_grid_check(&b, &m), CP_ERR_PARAM, &m, "1 per axis", "zero cells refused");
    b = g; b.dx = -1;
    cp_check_error(cp_rft_grid_check(&b, &m), CP_ERR_PARAM, &m, "dx = -1", "negative dx refused");
    b = g; b.uyf = fy;
    cp_check_error(cp_rft_grid_check(&b, &m), CP_ERR_PARAM, &m, "3 double and 1 float", "mixed arrays refused");

    /* a linear shear u_x = z sampled on a grid with its floor at z = 0 is
     * reproduced exactly below the last centre (the wall-to-centre segment is
     * linear too), so a filament in it follows the analytic shear to round-off */
    {
        enum { GX = 24, GY = 4, GZ = 12 }; /* x from -0.5 to 2.5: the tip stays inside */
        static double sx[GX * GY * GZ], sy[GX * GY * GZ], sz[GX * GY * GZ];
        const double h = 0.125, go[3] = {-0.5, -0.25, 0.0};
        for (int k = 0; k < GZ; ++k)
            for (int j = 0; j < GY; ++j)
                for (int i = 0; i < GX; ++i) sx[i + GX * (j + GY * k)] = go[2] + (k + 0.5) * h;
        cp_rft_grid sg = {GX, GY, GZ, h, {go[0], go[1], go[2]}, sx, sy, sz, NULL, NULL, NULL};
        cp_rft_shear sh = {1.0, 0.0};
        cp_rft_params p1;
        cp_rft_params_default(&p1);
        cp_check_ok(cp_rft_params_dimensionless(&p1, 100.0, &m), &m, "eta~ = 100");
        p1.dt = 1e-3;
        cp_rft_params p2 = p1;
        p1.flow = cp_rft_flow_shear; p1.flow_ctx = &sh;
        p2.flow = cp_rft_flow_grid; p2.flow_ctx = &sg;
        cp_rft *r1 = NULL, *r2 = NULL;
        cp_check_ok(cp_rft_create(&r1, &p1, &m), &m, "analytic shear");
        cp_check_ok(cp_rft_create(&r2, &p2, &m), &m, "grid shear");
        cp_check_ok(cp_rft_run(r1, 2000, &m), &m, "analytic shear run");
        cp_check_ok(cp_rft_run(r2, 2000, &m), &m, "grid shear run");
        double t1[3], t2[3];
        cp_rft_tip(r1, t1);
        cp_rft_tip(r2, t2);
        double d = fabs(t1[0] - t2[0]) + fabs(t1[1] - t2[1]) + fabs(t1[2] - t2[2]);
        printf("tip after t = 2/gamma_dot: (%.6f, %.6f, %.6f)\n", t1[0], t1[1], t1[2]);
        cp_check(d < 1e-10, "grid shear = analytic shear: tips differ by %.2e (round-off, tol 1e-10)", d);
        cp_check(t1[0] > 0.05, "the filament bends downstream (tip x = %.4f)", t1[0]);
        cp_rft_destroy(&r1);
        cp_rft_destroy(&r2);
    }
    return cp_test_finish();
}
