/* lbm_collide_body.h — the text of the D3Q19 collision, included inside
 * cp_collide_cell (CP_T = cp_r, one cell) and cp_collide_vec (CP_T = cp_rv,
 * a vector of cells) in lbm_collide.h: one text, so both forms do the same
 * operations in the same order. It uses the enclosing function's parameters
 * g, wp, wm, Fx, Fy, Fz, rho_out, ux_out, uy_out, uz_out; the rates and
 * weights are scalars (cp_r), the per-cell values CP_T. Not a header of its
 * own: no include guard, no declarations outside a function. */
    /* Pair sums s = g_i + g_o and differences d = g_i - g_o (i odd, o = i+1)
     * carry everything: the moments are sums of them, and the even/odd
     * (TRT) parts of the update act on s and d separately. */
    CP_T s[CP_Q], d[CP_Q]; /* indexed by the odd member of each pair */
#define CP_X_SD(i, o, cx, cy, cz, w)                                           \
    if ((i) & 1) {                                                             \
        s[i] = g[i] + g[o];                                                    \
        d[i] = g[i] - g[o];                                                    \
    }
    CP_D3Q19_LIST(CP_X_SD)
#undef CP_X_SD
    /* Balanced sums: the moments head the collision's dependency chain
     * (sums -> 1/rho -> u -> every update), and a left-to-right chain of
     * nine adds is three times deeper than this tree. */
    const CP_T drho = ((g[0] + s[1]) + (s[3] + s[5])) +
                      (((s[7] + s[9]) + (s[11] + s[13])) + (s[15] + s[17]));
    const CP_T jx = ((d[1] + d[7]) + (d[9] + d[11])) + d[13];
    const CP_T jy = ((d[3] + d[7]) - (d[9] - d[15])) + d[17];
    const CP_T jz = ((d[5] + d[11]) - (d[13] - d[15])) - d[17];
    const CP_T rho = (cp_r)1 + drho;
    const CP_T inv = (cp_r)1 / rho;
    const CP_T ux = (jx + (cp_r)0.5 * Fx) * inv;
    const CP_T uy = (jy + (cp_r)0.5 * Fy) * inv;
    const CP_T uz = (jz + (cp_r)0.5 * Fz) * inv;
    *rho_out = rho;
    *ux_out = ux;
    *uy_out = uy;
    *uz_out = uz;

    const CP_T usq15 = (cp_r)1.5 * (ux * ux + uy * uy + uz * uz);
    const CP_T uF3 = (cp_r)3 * (ux * Fx + uy * Fy + uz * Fz);
    const cp_r kp = (cp_r)1 - (cp_r)0.5 * wp; /* forcing prefactor, even part */
    const cp_r km = (cp_r)1 - (cp_r)0.5 * wm; /* forcing prefactor, odd part  */
    /* The update of a pair, with e^+/- and S^+/- written out:
     *   s' = (1-w+)/2 s + w [w+ (drho - rho u2) - k+ uF3]
     *                   + cu [4.5 w+ w rho cu + 9 k+ w cF]
     *   d' = (1-w-)/2 d + 3 w- w rho cu + 3 k- w cF
     *   g_i' = s' + d',  g_o' = s' - d'
     * The bracketed per-cell factors depend only on the weight class. */
    const CP_T base = wp * (drho - rho * usq15) - kp * uF3;
    const cp_r ap = (cp_r)0.5 * ((cp_r)1 - wp), am = (cp_r)0.5 * ((cp_r)1 - wm);
    const cp_r W1 = (cp_r)CP_W1, W2 = (cp_r)CP_W2;
    const CP_T t1 = W1 * base, t2 = W2 * base;
    const CP_T b1 = ((cp_r)4.5 * W1) * wp * rho, b2 = ((cp_r)4.5 * W2) * wp * rho;
    const cp_r c1 = (cp_r)9 * W1 * kp, c2 = (cp_r)9 * W2 * kp;
    const CP_T e1 = ((cp_r)3 * W1) * wm * rho, e2 = ((cp_r)3 * W2) * wm * rho;
    const cp_r h1 = (cp_r)3 * W1 * km, h2 = (cp_r)3 * W2 * km;

    g[0] = ((cp_r)1 - wp) * g[0] + (cp_r)CP_W0 * base;
#define CP_X_PAIR(i, o, cx, cy, cz, w)                                         \
    if ((i) & 1) {                                                             \
        const int diag = ((cx) != 0) + ((cy) != 0) + ((cz) != 0) == 2;         \
        const CP_T cu = (cp_r)(cx) * ux + (cp_r)(cy) * uy + (cp_r)(cz) * uz;   \
        const CP_T cF = (cp_r)(cx) * Fx + (cp_r)(cy) * Fy + (cp_r)(cz) * Fz;   \
        const CP_T sp = ap * s[i] + (diag ? t2 : t1) +                         \
                        cu * ((diag ? b2 : b1) * cu + (diag ? c2 : c1) * cF);  \
        const CP_T dm = am * d[i] + (diag ? e2 : e1) * cu + (diag ? h2 : h1) * cF; \
        g[i] = sp + dm;                                                        \
        g[o] = sp - dm;                                                        \
    }
    CP_D3Q19_LIST(CP_X_PAIR)
#undef CP_X_PAIR
