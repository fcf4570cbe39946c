/* d3q19.h — the D3Q19 stencil: the only place its numbers are written.
 *
 * CP_D3Q19_LIST(X) expands X(index, opposite, cx, cy, cz, weight) for each of
 * the 19 velocities. Index 0 is rest; opposite directions are paired so that
 * opp(i) = i + 1 for odd i and i - 1 for even i > 0 (the TRT kernels and the
 * AA pattern use the pairs).
 */
#ifndef CP_D3Q19_H
#define CP_D3Q19_H

#define CP_Q 19

#define CP_W0 (1.0 / 3.0)
#define CP_W1 (1.0 / 18.0)
#define CP_W2 (1.0 / 36.0)

/* X(i, opp, cx, cy, cz, w) */
#define CP_D3Q19_LIST(X)                                                       \
    X(0, 0, 0, 0, 0, CP_W0)                                                    \
    X(1, 2, 1, 0, 0, CP_W1)                                                    \
    X(2, 1, -1, 0, 0, CP_W1)                                                   \
    X(3, 4, 0, 1, 0, CP_W1)                                                    \
    X(4, 3, 0, -1, 0, CP_W1)                                                   \
    X(5, 6, 0, 0, 1, CP_W1)                                                    \
    X(6, 5, 0, 0, -1, CP_W1)                                                   \
    X(7, 8, 1, 1, 0, CP_W2)                                                    \
    X(8, 7, -1, -1, 0, CP_W2)                                                  \
    X(9, 10, 1, -1, 0, CP_W2)                                                  \
    X(10, 9, -1, 1, 0, CP_W2)                                                  \
    X(11, 12, 1, 0, 1, CP_W2)                                                  \
    X(12, 11, -1, 0, -1, CP_W2)                                                \
    X(13, 14, 1, 0, -1, CP_W2)                                                 \
    X(14, 13, -1, 0, 1, CP_W2)                                                 \
    X(15, 16, 0, 1, 1, CP_W2)                                                  \
    X(16, 15, 0, -1, -1, CP_W2)                                                \
    X(17, 18, 0, 1, -1, CP_W2)                                                 \
    X(18, 17, 0, -1, 1, CP_W2)

/* Tables generated from the list, for code that loops over directions. */
#define CP_X_OPP(i, o, x, y, z, w) o,
#define CP_X_CX(i, o, x, y, z, w) x,
#define CP_X_CY(i, o, x, y, z, w) y,
#define CP_X_CZ(i, o, x, y, z, w) z,
#define CP_X_W(i, o, x, y, z, w) w,
static const int cp_d3q19_opp[CP_Q] = {CP_D3Q19_LIST(CP_X_OPP)};
static const int cp_d3q19_cx[CP_Q] = {CP_D3Q19_LIST(CP_X_CX)};
static const int cp_d3q19_cy[CP_Q] = {CP_D3Q19_LIST(CP_X_CY)};
static const int cp_d3q19_cz[CP_Q] = {CP_D3Q19_LIST(CP_X_CZ)};
static const double cp_d3q19_w[CP_Q] = {CP_D3Q19_LIST(CP_X_W)};
#undef CP_X_OPP
#undef CP_X_CX
#undef CP_X_CY
#undef CP_X_CZ
#undef CP_X_W

#endif /* CP_D3Q19_H */
