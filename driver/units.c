#include "units.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---- quantities ----------------------------------------------------------- */

static const struct {
    cp_dim dim;
    const char *name, *example, *unit;
} quantities[CP_Q_COUNT_] = {
    [CP_Q_NUMBER] = {{0, 0, 0, 0, 0}, "a plain number", "0.6", ""},
    [CP_Q_LENGTH] = {{1, 0, 0, 0, 0}, "a length", "0.8 mm", "mm"},
    [CP_Q_TIME] = {{0, 0, 1, 0, 0}, "a time", "30 min", "min"},
    [CP_Q_FREQUENCY] = {{0, 0, -1, 0, 0}, "a frequency", "1.6 mHz", "mHz"},
    [CP_Q_VELOCITY] = {{1, 0, -1, 0, 0}, "a velocity", "5 um/s", "um/s"},
    [CP_Q_ACCELERATION] = {{1, 0, -2, 0, 0}, "an acceleration", "9.81 m/s^2", "m/s^2"},
    [CP_Q_DIFFUSIVITY] = {{2, 0, -1, 0, 0}, "a diffusivity or kinematic viscosity", "1e-6 m^2/s", "m^2/s"},
    [CP_Q_DENSITY] = {{-3, 1, 0, 0, 0}, "a mass density", "1000 kg/m^3", "kg/m^3"},
    [CP_Q_MASS] = {{0, 1, 0, 0, 0}, "a mass", "1 mg", "mg"},
    [CP_Q_FORCE] = {{1, 1, -2, 0, 0}, "a force", "1 pN", "pN"},
    [CP_Q_FORCE_DENSITY] = {{-2, 1, -2, 0, 0}, "a force density", "1e-3 N/m^3", "N/m^3"},
    [CP_Q_STIFFNESS] = {{0, 1, -2, 0, 0}, "a spring constant", "1 uN/m", "N/m"},
    [CP_Q_BENDING] = {{3, 1, -2, 0, 0}, "a bending stiffness", "0.057 pN mm^2", "pN mm^2"},
    [CP_Q_CONCENTRATION] = {{-3, 0, 0, 1, 0}, "a concentration", "50 mM", "mM"},
    [CP_Q_INV_CONCENTRATION] = {{3, 0, 0, -1, 0}, "a per-concentration coefficient", "0.2 1/M", "1/M"},
    [CP_Q_AMOUNT] = {{0, 0, 0, 1, 0}, "an amount of substance", "1 nmol", "nmol"},
    [CP_Q_RATE] = {{0, 0, -1, 1, 0}, "a molar rate", "1e-10 mol/s", "mol/s"},
    [CP_Q_ANGLE] = {{0, 0, 0, 0, 0}, "an angle", "2 deg", "deg"},
};

static int q_ok(cp_quantity q) { return q >= 0 && q < CP_Q_COUNT_; }

cp_dim cp_quantity_dim(cp_quantity q)
{
    cp_dim zero = {0, 0, 0, 0, 0};
    return q_ok(q) ? quantities[q].dim : zero;
}
const char *cp_quantity_name(cp_quantity q) { return q_ok(q) ? quantities[q].name : "?"; }
const char *cp_quantity_example(cp_quantity q) { return q_ok(q) ? quantities[q].example : "?"; }
const char *cp_quantity_example_unit(cp_quantity q) { return q_ok(q) ? quantities[q].unit : "?"; }

int cp_dim_equal(cp_dim a, cp_dim b)
{
    return a.m == b.m && a.kg == b.kg && a.s == b.s && a.mol == b.mol &&
           a.cell == b.cell;
}

void cp_dim_format(cp_dim d, char *buf, size_t n)
{
    const int e[5] = {d.kg, d.m, d.s, d.mol, d.cell};
    const char *sym[5] = {"kg", "m", "s", "mol", "cells"};
    size_t len = 0;
    if (n == 0) return;
    buf[0] = '\0';
    for (int i = 0; i < 5; i++) {
        if (e[i] == 0) continue;
        int w = e[i] == 1 ? snprintf(buf + len, n - len, "%s%s", len ? " " : "", sym[i])
                          : snprintf(buf + len, n - len, "%s%s^%d", len ? " " : "", sym[i], e[i]);
        if (w < 0 || (size_t)w >= n - len) return;
        len += (size_t)w;
    }
    if (len == 0) snprintf(buf, n, "1");
}

/* The quantity with dimension d, for "got '0.8 kg' (a mass)"; NULL if none. */
static const char *dim_name(cp_dim d)
{
    if (d.cell == 1 && d.m == 0 && d.kg == 0 && d.s == 0 && d.mol == 0)
        return "a length in cells";
    for (int q = 0; q < CP_Q_COUNT_; q++)
        if (cp_dim_equal(quantities[q].dim, d)) return quantities[q].name;
    return NULL;
}

/* ---- units ---------------------------------------------------------------- */

static const struct {
    const char *sym;
    double si;
    cp_dim dim;
    int prefixable;
} bases[] = {
    {"m", 1.0, {1, 0, 0, 0, 0}, 1},
    {"g", 1e-3, {0, 1, 0, 0, 0}, 1},
    {"s", 1.0, {0, 0, 1, 0, 0}, 1},
    {"min", 60.0, {0, 0, 1, 0, 0}, 0},
    {"h", 3600.0, {0, 0, 1, 0, 0}, 0},
    {"mol", 1.0, {0, 0, 0, 1, 0}, 1},
    {"M", 1000.0, {-3, 0, 0, 1, 0}, 1}, /* molar: mol/L */
    {"L", 1e-3, {3, 0, 0, 0, 0}, 1},
    {"N", 1.0, {1, 1, -2, 0, 0}, 1},
    {"Pa", 1.0, {-1, 1, -2, 0, 0}, 1},
    {"Hz", 1.0, {0, 0, -1, 0, 0}, 1},
    {"rad", 1.0, {0, 0, 0, 0, 0}, 1},
    {"deg", 0.017453292519943295, {0, 0, 0, 0, 0}, 0}, /* pi / 180 */
    {"cells", 1.0, {0, 0, 0, 0, 1}, 0},
    {"cell", 1.0, {0, 0, 0, 0, 1}, 0},
};
#define N_BASES (sizeof bases / sizeof bases[0])

static const struct {
    const char *sym;
    double f;
} prefixes[] = {
    {"p", 1e-12}, {"n", 1e-9}, {"u", 1e-6}, {"\xc2\xb5", 1e-6} /* µ micro sign */,
    {"\xce\xbc", 1e-6} /* μ Greek mu */, {"m", 1e-3}, {"c", 1e-2}, {"k", 1e3}, {"M", 1e6},
};
#define N_PREFIXES (sizeof prefixes / sizeof prefixes[0])

#define KNOWN_UNITS "known units: m g s min h mol M(=mol/L) L N Pa Hz cells, " \
                    "with prefixes p n u/µ m c k M, products 'a b' or 'a*b', " \
                    "'a/b' and powers 'a^2', 'a^-1'"

static int base_find(const char *s, size_t n)
{
    for (size_t i = 0; i < N_BASES; i++)
        if (strlen(bases[i].sym) == n && strncmp(bases[i].sym, s, n) == 0) return (int)i;
    return -1;
}

/* Look up one unit symbol (without exponent): bare base first, then
 * prefix + prefixable base. */
static int symbol_lookup(const char *s, size_t n, double *f, cp_dim *d)
{
    int b = base_find(s, n);
    if (b >= 0) {
        *f = bases[b].si;
        *d = bases[b].dim;
        return 1;
    }
    for (size_t p = 0; p < N_PREFIXES; p++) {
        size_t pl = strlen(prefixes[p].sym);
        if (n <= pl || strncmp(s, prefixes[p].sym, pl) != 0) continue;
        b = base_find(s + pl, n - pl);
        if (b >= 0 && bases[b].prefixable) {
            *f = prefixes[p].f * bases[b].si;
            *d = bases[b].dim;
            return 1;
        }
    }
    return 0;
}

/* Length of the symbol character at p: ASCII letters, µ (C2 B5), μ (CE BC);
 * 0 for anything else (so that ² = C2 B2 ends a symbol). */
static int symbol_char(const char *p)
{
    const unsigned char *u = (const unsigned char *)p;
    if (isalpha(u[0])) return 1;
    if ((u[0] == 0xC2 && u[1] == 0xB5) || (u[0] == 0xCE && u[1] == 0xBC)) return 2;
    return 0;
}

static void dim_add(cp_dim *a, cp_dim b, int k)
{
    a->m += k * b.m;
    a->kg += k * b.kg;
    a->s += k * b.s;
    a->mol += k * b.mol;
    a->cell += k * b.cell;
}

/* Parse UNIT (the text after the number) into an SI factor and dimension. */
static cp_status unit_parse(const char *u, const char *whole, double *factor,
                            cp_dim *dim, cp_msg *msg)
{
    const char *p = u;
    double f = 1.0;
    cp_dim d = {0, 0, 0, 0, 0};
    int sign = 1, first = 1, need_term = 0;

    for (;;) {
        while (*p == ' ' || *p == '\t') p++;
        if (*p == '\0') {
            if (need_term)
                return cp_fail(msg, CP_ERR_PARAM,
                               "unit in '%s' ends with an operator; %s", whole, KNOWN_UNITS);
            break;
        }
        if (!first && !need_term) {
            /* between terms: an operator or (implicitly) a product */
            if (*p == '*' || *p == '/') {
                sign = *p == '/' ? -1 : 1;
                p++;
                need_term = 1;
                continue;
            }
            sign = 1;
        }
        /* a term */
        double tf;
        cp_dim td;
        const char *t0 = p;
        if (first && *p == '1' && !isdigit((unsigned char)p[1]) && p[1] != '.') {
            p++; /* the numeral 1 of "1/mM" */
            tf = 1.0;
            td = (cp_dim){0, 0, 0, 0, 0};
        } else {
            for (int k; (k = symbol_char(p)) > 0;) p += k;
            if (p == t0) {
                if (*p == '#' || *p == ';')
                    return cp_fail(msg, CP_ERR_PARAM,
                                   "unexpected '%c' in '%s' (an inline comment needs a "
                                   "space before ';')", *p, whole);
                return cp_fail(msg, CP_ERR_PARAM,
                               "unexpected '%c' in unit of '%s'; %s", *p, whole, KNOWN_UNITS);
            }
            if (!symbol_lookup(t0, (size_t)(p - t0), &tf, &td))
                return cp_fail(msg, CP_ERR_PARAM, "unknown unit '%.*s' in '%s'; %s",
                               (int)(p - t0), t0, whole, KNOWN_UNITS);
        }
        int e = 1;
        if (*p == '^') {
            p++;
            char *end;
            long v = strtol(p, &end, 10);
            if (end == p || v == 0 || v < -9 || v > 9)
                return cp_fail(msg, CP_ERR_PARAM,
                               "bad exponent after '%.*s^' in '%s': write e.g. 'm^2' or 's^-1'",
                               (int)(p - 1 - t0), t0, whole);
            e = (int)v;
            p = end;
        } else if ((unsigned char)p[0] == 0xC2 && ((unsigned char)p[1] == 0xB2 || (unsigned char)p[1] == 0xB3)) {
            e = (unsigned char)p[1] == 0xB2 ? 2 : 3; /* ² ³ */
            p += 2;
        }
        f *= pow(tf, sign * e);
        dim_add(&d, td, sign * e);
        first = 0;
        need_term = 0;
        sign = 1;
        if (*p != '\0' && *p != ' ' && *p != '\t' && *p != '*' && *p != '/')
            return cp_fail(msg, CP_ERR_PARAM, "unexpected '%c' in unit of '%s'; %s", *p,
                           whole, KNOWN_UNITS);
    }
    *factor = f;
    *dim = d;
    return CP_OK;
}

/* Scan a decimal number at p: returns its length (0 if none). Written out
 * so that strtod's extras (hex, "nan", "inf", locale) never get in. */
static size_t number_scan(const char *p)
{
    const char *q = p;
    int digits = 0;
    if (*q == '+' || *q == '-') q++;
    while (isdigit((unsigned char)*q)) q++, digits++;
    if (*q == '.') {
        q++;
        while (isdigit((unsigned char)*q)) q++, digits++;
    }
    if (!digits) return 0;
    if (*q == 'e' || *q == 'E') {
        const char *r = q + 1;
        if (*r == '+' || *r == '-') r++;
        if (isdigit((unsigned char)*r)) {
            while (isdigit((unsigned char)*r)) r++;
            q = r;
        }
    }
    return (size_t)(q - p);
}

/* Split text into number and unit; *num_len gives the number's text. */
static cp_status value_split(const char *text, double *num, const char **unit,
                             size_t *num_len, const char **num_start, cp_msg *msg)
{
    const char *p = text ? text : "";
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\0') return cp_fail(msg, CP_ERR_PARAM, "empty value");
    const char *s = p;
    if (*s == '+' || *s == '-') s++;
    if (strncasecmp(s, "nan", 3) == 0 || strncasecmp(s, "inf", 3) == 0)
        return cp_fail(msg, CP_ERR_PARAM, "'%s' is not a finite number", text);
    size_t n = number_scan(p);
    if (n == 0)
        return cp_fail(msg, CP_ERR_PARAM,
                       "'%s' does not start with a number (write e.g. '0.8 mm')", text);
    char buf[64];
    if (n >= sizeof buf) return cp_fail(msg, CP_ERR_PARAM, "number too long in '%s'", text);
    memcpy(buf, p, n);
    buf[n] = '\0';
    double v = strtod(buf, NULL);
    if (!isfinite(v)) return cp_fail(msg, CP_ERR_PARAM, "'%s' is not a finite number", text);
    *num = v;
    *unit = p + n;
    *num_len = n;
    *num_start = p;
    return CP_OK;
}

cp_status cp_units_parse_any(const char *text, double *si, cp_dim *dim, cp_msg *msg)
{
    double v, f;
    const char *unit, *ns;
    size_t nl;
    CP_TRY(value_split(text, &v, &unit, &nl, &ns, msg));
    CP_TRY(unit_parse(unit, text, &f, dim, msg));
    *si = v * f;
    if (!isfinite(*si))
        return cp_fail(msg, CP_ERR_PARAM, "'%s' overflows in SI units", text);
    return CP_OK;
}

/* Shared body of cp_units_parse and cp_units_parse_length. */
static cp_status parse_expect(const char *text, cp_quantity q, double dx, int allow_cells,
                              double *si, cp_msg *msg)
{
    double v, f;
    const char *unit, *ns;
    size_t nl;
    cp_dim d;
    if (!q_ok(q)) return cp_fail(msg, CP_ERR_PARAM, "bad quantity code %d", (int)q);
    if (value_split(text, &v, &unit, &nl, &ns, msg) != CP_OK) {
        char tmp[sizeof msg->text];
        snprintf(tmp, sizeof tmp, "%s", msg ? msg->text : "");
        return cp_fail(msg, CP_ERR_PARAM, "%s; expected %s (e.g. '%s')", tmp,
                       quantities[q].name, quantities[q].example);
    }
    CP_TRY(unit_parse(unit, text, &f, &d, msg));
    const char *u = unit;
    while (*u == ' ' || *u == '\t') u++;
    cp_dim want = quantities[q].dim;
    int no_unit = *u == '\0';
    /* an angle is dimensionless, but '2' could mean degrees or radians */
    if (no_unit && (q == CP_Q_ANGLE || !cp_dim_equal(want, d)))
        return cp_fail(msg, CP_ERR_PARAM, "missing unit: write '%.*s %s', not '%.*s' (%s)",
                       (int)nl, ns, quantities[q].unit, (int)nl, ns, quantities[q].name);
    if (allow_cells && q == CP_Q_LENGTH && cp_dim_equal(d, (cp_dim){0, 0, 0, 0, 1})) {
        if (!(dx > 0))
            return cp_fail(msg, CP_ERR_PARAM,
                           "'%s' is in cells, but the cell size dx is not known here", text);
        *si = v * f * dx;
        if (!isfinite(*si)) /* as below: a huge count of large cells overflows too */
            return cp_fail(msg, CP_ERR_PARAM, "'%s' overflows in SI units (dx = %g m)", text, dx);
        return CP_OK;
    }
    if (!cp_dim_equal(want, d)) {
        const char *got = dim_name(d);
        char ds[64];
        cp_dim_format(d, ds, sizeof ds);
        if (d.cell != 0 && q == CP_Q_LENGTH)
            return cp_fail(msg, CP_ERR_PARAM, "'%s': a length in cells is not accepted here; "
                           "expected %s (e.g. '%s')", text, quantities[q].name,
                           quantities[q].example);
        return cp_fail(msg, CP_ERR_PARAM, "expected %s (e.g. '%s'), got '%s' (%s%s%s)",
                       quantities[q].name, quantities[q].example, text, got ? got : "unit ",
                       got ? ", " : "", ds);
    }
    *si = v * f;
    if (!isfinite(*si))
        return cp_fail(msg, CP_ERR_PARAM, "'%s' overflows in SI units", text);
    return CP_OK;
}

cp_status cp_units_parse(const char *text, cp_quantity q, double *si, cp_msg *msg)
{
    return parse_expect(text, q, 0.0, 0, si, msg);
}

cp_status cp_units_parse_length(const char *text, double dx, double *si, cp_msg *msg)
{
    return parse_expect(text, CP_Q_LENGTH, dx, 1, si, msg);
}

/* ---- lattice units -------------------------------------------------------- */

cp_status cp_lattice_units_init(cp_lattice_units *u, double dx, double dt, double rho0,
                                cp_msg *msg)
{
    if (!(isfinite(dx) && dx > 0))
        return cp_fail(msg, CP_ERR_PARAM, "lattice units: dx = %g m must be > 0", dx);
    if (!(isfinite(dt) && dt > 0))
        return cp_fail(msg, CP_ERR_PARAM, "lattice units: dt = %g s must be > 0", dt);
    if (!(isfinite(rho0) && rho0 > 0))
        return cp_fail(msg, CP_ERR_PARAM, "lattice units: rho0 = %g kg/m^3 must be > 0", rho0);
    u->dx = dx;
    u->dt = dt;
    u->rho0 = rho0;
    return CP_OK;
}

double cp_lattice_units_scale(const cp_lattice_units *u, cp_dim d)
{
    /* mass unit rho0 dx^3, amount unit (1 mol/m^3) dx^3; a cell is already
     * a lattice length, so it scales by 1. */
    return pow(u->dx, d.m + 3 * d.kg + 3 * d.mol) * pow(u->dt, d.s) * pow(u->rho0, d.kg);
}

double cp_units_to_lattice(const cp_lattice_units *u, cp_quantity q, double si)
{
    return si / cp_lattice_units_scale(u, cp_quantity_dim(q));
}

double cp_units_to_si(const cp_lattice_units *u, cp_quantity q, double lat)
{
    return lat * cp_lattice_units_scale(u, cp_quantity_dim(q));
}
