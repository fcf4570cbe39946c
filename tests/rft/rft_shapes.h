/* rft_shapes.h — initial shapes for the filament tests. */
#ifndef RFT_SHAPES_H
#define RFT_SHAPES_H

#include <math.h>

/* beta_1 L of the first clamped-free beam mode: root of cos b cosh b = -1 */
static double rft_beta1(void)
{
    double b = 1.875;
    for (int k = 0; k < 50; ++k) { /* Newton on f = cos b cosh b + 1 */
        double f = cos(b) * cosh(b) + 1.0, fp = -sin(b) * cosh(b) + cos(b) * sinh(b);
        b -= f / fp;
    }
    return b;
}

/* slope w'(s) of the first mode w = cosh bs - cos bs - sig (sinh bs - sin bs), L = 1 */
static double rft_mode1_slope(double s, double b)
{
    double sig = (cosh(b) + cos(b)) / (sinh(b) + sin(b));
    return b * (sinh(b * s) + sin(b * s) - sig * (cosh(b * s) - cos(b * s)));
}

/* Inextensible shape with tangent angle theta(s) = amp * w'(s/L) in the xz
 * plane (tip deflection ~ 2 amp L), points at exact arclength s_i = i L/(n-1)
 * from x0; Simpson quadrature of (sin theta, cos theta). */
static void rft_mode1_shape(int n, double L, const double x0[3], double amp, double *x)
{
    const double b = rft_beta1(), ds = L / (n - 1);
    const int sub = 32;
    double px = x0[0], pz = x0[2];
    x[0] = x0[0]; x[1] = x0[1]; x[2] = x0[2];
    for (int i = 1; i < n; ++i) {
        double h = ds / sub, sx = 0, sz = 0;
        for (int k = 0; k <= sub; ++k) {
            double s = (i - 1) * ds + k * h;
            double th = amp * rft_mode1_slope(s / L, b);
            double wgt = (k == 0 || k == sub) ? 1.0 : (k % 2 ? 4.0 : 2.0);
            sx += wgt * sin(th);
            sz += wgt * cos(th);
        }
        px += sx * h / 3.0;
        pz += sz * h / 3.0;
        x[3 * i] = px; x[3 * i + 1] = x0[1]; x[3 * i + 2] = pz;
    }
}

#endif
