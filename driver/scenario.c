#include "scenario.h"
#include "posts.h"

#include <ctype.h>
#include <math.h>
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

/* ---- the schema: section types and their keys ------------------------------- */

#define POST_KEYS "kappa_b", "beads", "length", "bond", "anchor_height", "radius", "k_s", "coating", \
                  "tilt", "tilt_azimuth"

static const char *const domain_keys[] = {"size", "dx", "boundary"};
static const char *const fluid_keys[] = {"nu", "rho0", "g", "dt", "tau", "collision", "magic"};
static const char *const species_keys[] = {"D", "beta", "C0", "initial", "centre", "width", "amplitude"};
static const char *const enzyme_keys[] = {"reactant", "product", "r_m", "K_M"};
static const char *const post_keys[] = {"x", "y", POST_KEYS};
static const char *const array_keys[] = {"origin", "spacing", "count", POST_KEYS};
static const char *const body_keys[] = {"force_density"};
static const char *const run_keys[] = {"duration", "output_interval", "snapshot_interval",
                                       "checkpoint_interval", "threads", "output"};
static const char *const analysis_keys[] = {"transient", "velocity_scale"};
static const char *const numerics_keys[] = {"ib_kernel", "chemistry_every",
                                            "lbm_kernel",
                                            "stokes_scale",
                                            "ib_every",
};

#define KEYS(a) a, (int)(sizeof a / sizeof a[0])
static const struct {
    const char *type;
    int named;
    int required;
    const char *const *keys;
    int n_keys;
} schema[] = {
    {"domain", 0, 1, KEYS(domain_keys)},     {"fluid", 0, 1, KEYS(fluid_keys)},
    {"species", 1, 0, KEYS(species_keys)},   {"enzyme", 1, 0, KEYS(enzyme_keys)},
    {"post", 1, 0, KEYS(post_keys)},         {"array", 1, 0, KEYS(array_keys)},
    {"body_force", 0, 0, KEYS(body_keys)},   {"run", 0, 1, KEYS(run_keys)},
    {"analysis", 0, 0, KEYS(analysis_keys)}, {"numerics", 0, 0, KEYS(numerics_keys)},
};
#define N_SCHEMA ((int)(sizeof schema / sizeof schema[0]))

static int schema_find(const char *type)
{
    for (int i = 0; i < N_SCHEMA; i++)
        if (strcmp(schema[i].type, type) == 0) return i;
    return -1;
}

static int key_in(const char *key, const char *const *keys, int n)
{
    for (int i = 0; i < n; i++)
        if (strcmp(keys[i], key) == 0) return 1;
    return 0;
}

/* Words a researcher may write for a key, mapped to the key, so that the
 * message can say "did you mean 'nu'?" where spelling distance cannot. */
static const struct {
    const char *type, *word, *key;
} aliases[] = {
    {"fluid", "viscosity", "nu"},          {"fluid", "kinematic_viscosity", "nu"},
    {"fluid", "density", "rho0"},          {"fluid", "rho", "rho0"},
    {"fluid", "gravity", "g"},             {"fluid", "timestep", "dt"},
    {"fluid", "time_step", "dt"},          {"fluid", "omega", "tau"},
    {"species", "diffusivity", "D"},       {"species", "diffusion", "D"},
    {"species", "expansion", "beta"},      {"species", "concentration", "C0"},
    {"enzyme", "substrate", "reactant"},   {"enzyme", "rate", "r_m"},
    {"enzyme", "Km", "K_M"},               {"enzyme", "vmax", "r_m"},
    {"post", "stiffness", "kappa_b"},      {"post", "bending", "kappa_b"},
    {"post", "enzyme", "coating"},         {"post", "height", "length"},
    {"post", "n_beads", "beads"},          {"post", "a", "radius"},
    {"array", "stiffness", "kappa_b"},     {"array", "enzyme", "coating"},
    {"array", "n", "count"},               {"run", "time", "duration"},
    {"run", "t_end", "duration"},          {"run", "prefix", "output"},
    {"run", "file", "output"},             {"analysis", "skip", "transient"},
};

static const char *alias_of(const char *type, const char *word)
{
    for (size_t i = 0; i < sizeof aliases / sizeof aliases[0]; i++)
        if (strcmp(aliases[i].type, type) == 0 && strcasecmp(aliases[i].word, word) == 0)
            return aliases[i].key;
    return NULL;
}

/* ---- builder: entry lookup and value parsing with located messages ----------- */

typedef struct {
    const cp_ini *ini;
    cp_ini_entry *entries; /* == ini->entries; "used" marks are ours to set */
    cp_scenario *s;
    cp_msg *msg;
} builder;

static void section_label(const cp_ini *ini, int sec, char *buf, size_t n)
{
    const cp_ini_section *x = &ini->sections[sec];
    snprintf(buf, n, "[%s%s%s]", x->type, x->name[0] ? " " : "", x->name);
}

/* Fail at entry e: "file:12: [fluid] nu = 1e-6: <text>". */
static cp_status entry_fail(builder *b, const cp_ini_entry *e, cp_status code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static cp_status entry_fail(builder *b, const cp_ini_entry *e, cp_status code, const char *fmt, ...)
{
    char where[300], sec[120], text[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    cp_ini_where(b->ini, e, where, sizeof where);
    section_label(b->ini, e->section, sec, sizeof sec);
    return cp_fail(b->msg, code, "%s%s %s = %s: %s", where, sec, e->key, e->value, text);
}

/* Fail at the header of section sec: "file:5: [post a]: <text>". */
static cp_status section_fail(builder *b, int sec, cp_status code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static cp_status section_fail(builder *b, int sec, cp_status code, const char *fmt, ...)
{
    char where[300], lab[120], text[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    cp_ini_where_section(b->ini, sec, where, sizeof where);
    section_label(b->ini, sec, lab, sizeof lab);
    return cp_fail(b->msg, code, "%s%s %s", where, lab, text);
}

static cp_ini_entry *entry(builder *b, int sec, const char *key)
{
    if (sec < 0) return NULL;
    for (int i = 0; i < b->ini->n_entries; i++) {
        cp_ini_entry *e = &b->entries[i];
        if (e->section == sec && strcmp(e->key, key) == 0) {
            e->used = 1;
            return e;
        }
    }
    return NULL;
}

static cp_status missing(builder *b, int sec, const char *key, const char *example)
{
    return section_fail(b, sec, CP_ERR_PARAM, "is missing the required key '%s' (e.g. '%s = %s')",
                        key, key, example);
}

/* Re-prefix the units module's message with the entry's location. */
static cp_status wrap(builder *b, const cp_ini_entry *e, cp_status st)
{
    if (st == CP_OK) return st;
    char tmp[sizeof b->msg->text];
    snprintf(tmp, sizeof tmp, "%s", b->msg->text);
    return entry_fail(b, e, st, "%s", tmp);
}

static cp_status parse_q(builder *b, const cp_ini_entry *e, cp_quantity q, double *out)
{
    return wrap(b, e, cp_units_parse(e->value, q, out, b->msg));
}

static cp_status parse_len(builder *b, const cp_ini_entry *e, double *out)
{
    return wrap(b, e, cp_units_parse_length(e->value, b->s->dx, out, b->msg));
}

/* Optional or required quantity: *out keeps def when the key is absent. */
static cp_status get_q(builder *b, int sec, const char *key, cp_quantity q, int required,
                       double def, double *out)
{
    cp_ini_entry *e = entry(b, sec, key);
    *out = def;
    if (!e) return required ? missing(b, sec, key, cp_quantity_example(q)) : CP_OK;
    return parse_q(b, e, q, out);
}

static cp_status parse_long(builder *b, const cp_ini_entry *e, long lo, long hi, long *out)
{
    const char *p = e->value;
    char *end;
    errno = 0;
    long v = strtol(p, &end, 10);
    while (*end == ' ' || *end == '\t') end++;
    if (end == p || *end != '\0' || errno)
        return entry_fail(b, e, CP_ERR_PARAM, "expected a whole number");
    if (v < lo || v > hi)
        return entry_fail(b, e, CP_ERR_PARAM, "must lie in [%ld, %ld]", lo, hi);
    *out = v;
    return CP_OK;
}

static cp_status get_int(builder *b, int sec, const char *key, long lo, long hi, int def, int *out)
{
    cp_ini_entry *e = entry(b, sec, key);
    *out = def;
    if (!e) return CP_OK;
    long v;
    CP_TRY(parse_long(b, e, lo, hi, &v));
    *out = (int)v;
    return CP_OK;
}

static cp_status parse_choice(builder *b, const cp_ini_entry *e, const char *const *ch, int n,
                              int *out)
{
    for (int i = 0; i < n; i++)
        if (strcmp(e->value, ch[i]) == 0) {
            *out = i;
            return CP_OK;
        }
    char list[200] = "";
    for (int i = 0; i < n; i++) {
        size_t l = strlen(list);
        snprintf(list + l, sizeof list - l, "%s%s", i ? (i == n - 1 ? " or " : ", ") : "", ch[i]);
    }
    const char *near = cp_nearest_word(e->value, ch, n);
    return entry_fail(b, e, CP_ERR_PARAM, "unknown choice; write %s%s%s%s", list,
                      near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "");
}

static cp_status get_choice(builder *b, int sec, const char *key, const char *const *ch, int n,
                            int def, int *out)
{
    cp_ini_entry *e = entry(b, sec, key);
    *out = def;
    return e ? parse_choice(b, e, ch, n, out) : CP_OK;
}

/* Split value at any of the separator characters into at most max parts;
 * returns the number of parts or -1 if there are more. */
static int split(const char *v, const char *seps, char parts[][96], int max)
{
    int n = 0;
    const char *p = v;
    for (;;) {
        size_t len = 0;
        /* '×' (C3 97) separates like 'x' */
        while (p[len] && !strchr(seps, p[len]) &&
               !((unsigned char)p[len] == 0xC3 && (unsigned char)p[len + 1] == 0x97 && strchr(seps, 'x')))
            len++;
        if (n == max) return -1;
        /* without the blanks around a separator, so that messages quote
         * '1e400 cells', not '1e400  cells' */
        const char *q = p;
        size_t ql = len;
        while (ql && (*q == ' ' || *q == '\t')) q++, ql--;
        while (ql && (q[ql - 1] == ' ' || q[ql - 1] == '\t')) ql--;
        snprintf(parts[n++], 96, "%.*s", (int)ql, q);
        if (!p[len]) break;
        p += len + ((unsigned char)p[len] == 0xC3 ? 2 : 1);
    }
    return n;
}

/* Text after the leading number of s (its unit), blank-trimmed at the front. */
static const char *unit_text(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    if (*s == '+' || *s == '-') s++;
    while (isdigit((unsigned char)*s) || *s == '.') s++;
    if ((*s == 'e' || *s == 'E') &&
        (isdigit((unsigned char)s[1]) || ((s[1] == '-' || s[1] == '+') && isdigit((unsigned char)s[2])))) {
        s += 2;
        while (isdigit((unsigned char)*s)) s++;
    }
    while (*s == ' ' || *s == '\t') s++;
    return s;
}

/* A vector of exactly n components "a, b, c" (sep ",") or "a x b x c"
 * (sep "x"). A unit written only on the last component applies to all;
 * otherwise each component carries its own. q == CP_Q_LENGTH accepts
 * cells. */
static cp_status parse_vec(builder *b, const cp_ini_entry *e, const char *sep, int n,
                           cp_quantity q, double *out)
{
    char parts[4][96];
    int k = split(e->value, sep, parts, 4);
    if (k != n)
        return entry_fail(b, e, CP_ERR_PARAM, "expected %d components separated by '%s', e.g. '%s%s%s%s%s'",
                          n, sep, cp_quantity_example(q), sep[0] == 'x' ? " x " : ", ",
                          cp_quantity_example(q), n == 3 ? (sep[0] == 'x' ? " x " : ", ") : "",
                          n == 3 ? cp_quantity_example(q) : "");
    const char *last_unit = unit_text(parts[n - 1]);
    for (int i = 0; i < n; i++) {
        char buf[400];
        const char *u = unit_text(parts[i]);
        if (*u == '\0' && *last_unit != '\0' && i < n - 1)
            snprintf(buf, sizeof buf, "%s %s", parts[i], last_unit);
        else
            snprintf(buf, sizeof buf, "%s", parts[i]);
        cp_status st = q == CP_Q_LENGTH ? cp_units_parse_length(buf, b->s->dx, &out[i], b->msg)
                                        : cp_units_parse(buf, q, &out[i], b->msg);
        if (st != CP_OK) {
            char tmp[sizeof b->msg->text];
            snprintf(tmp, sizeof tmp, "%s", b->msg->text);
            return entry_fail(b, e, st, "component %d: %s", i + 1, tmp);
        }
    }
    return CP_OK;
}

/* A name usable in post names, overrides and HDF5 paths. */
static cp_status check_name(builder *b, int sec, const char *name)
{
    size_t n = strlen(name);
    if (n >= CP_NAME_MAX - 8)
        return section_fail(b, sec, CP_ERR_PARAM, "name is longer than %d characters", CP_NAME_MAX - 9);
    for (size_t i = 0; i < n; i++)
        if (!(isalnum((unsigned char)name[i]) || name[i] == '_' || name[i] == '-'))
            return section_fail(b, sec, CP_ERR_PARAM,
                                "name may contain only letters, digits, '_' and '-'");
    if (strcmp(name, "none") == 0)
        return section_fail(b, sec, CP_ERR_PARAM, "'none' is reserved (it means 'no enzyme')");
    return CP_OK;
}

/* ---- pass 1: sections and keys are known ----------------------------------------- */

/* For [array] keys "override.I.J.KEY": I, J and KEY. Returns 0 if not of that form. */
static int parse_override_key(const char *key, int *i, int *j, const char **sub)
{
    if (strncmp(key, "override.", 9) != 0) return 0;
    const char *p = key + 9;
    char *end;
    long a = strtol(p, &end, 10);
    if (end == p || *end != '.') return -1;
    p = end + 1;
    long c = strtol(p, &end, 10);
    if (end == p || *end != '.' || !end[1]) return -1;
    *i = (int)a;
    *j = (int)c;
    *sub = end + 1;
    return 1;
}

static cp_status check_schema(builder *b)
{
    const cp_ini *ini = b->ini;
    const char *types[N_SCHEMA];
    for (int i = 0; i < N_SCHEMA; i++) types[i] = schema[i].type;
    if (ini->n_sections == 0)
        return cp_fail(b->msg, CP_ERR_PARAM, "%s: no [section] in it: the file is empty or only "
                       "comments; a scenario needs at least [domain], [fluid] and [run]", ini->file);
    for (int s = 0; s < ini->n_sections; s++) {
        const cp_ini_section *x = &ini->sections[s];
        int k = schema_find(x->type);
        if (k < 0) {
            const char *near = cp_nearest_word(x->type, types, N_SCHEMA);
            char where[300];
            cp_ini_where_section(ini, s, where, sizeof where);
            if (near)
                return cp_fail(b->msg, CP_ERR_PARAM, "%sunknown section [%s]; did you mean [%s]?",
                               where, x->type, near);
            return cp_fail(b->msg, CP_ERR_PARAM,
                           "%sunknown section [%s]; sections are domain, fluid, species NAME, "
                           "enzyme NAME, post NAME, array NAME, body_force, run, analysis, numerics",
                           where, x->type);
        }
        if (schema[k].named && !x->name[0])
            return section_fail(b, s, CP_ERR_PARAM, "needs a name: write [%s NAME], e.g. [%s %s]",
                                x->type, x->type,
                                k == schema_find("species") ? "H2O2" : k == schema_find("enzyme") ? "CAT" : "p1");
        if (!schema[k].named && x->name[0])
            return section_fail(b, s, CP_ERR_PARAM, "takes no name: write [%s]", x->type);
        if (schema[k].named) CP_TRY(check_name(b, s, x->name));
    }
    for (int i = 0; i < ini->n_entries; i++) {
        const cp_ini_entry *e = &ini->entries[i];
        const cp_ini_section *x = &ini->sections[e->section];
        int k = schema_find(x->type);
        int oi, oj;
        const char *sub;
        if (strcmp(x->type, "array") == 0) {
            int r = parse_override_key(e->key, &oi, &oj, &sub);
            if (r < 0)
                return entry_fail(b, e, CP_ERR_PARAM,
                                  "a per-post override is written 'override.I.J.KEY', e.g. "
                                  "'override.2.3.coating = CAT'");
            if (r > 0) {
                if (!key_in(sub, post_keys, (int)(sizeof post_keys / sizeof *post_keys))) {
                    const char *near = cp_nearest_word(sub, post_keys, (int)(sizeof post_keys / sizeof *post_keys));
                    return entry_fail(b, e, CP_ERR_PARAM, "unknown post key '%s'%s%s%s", sub,
                                      near ? "; did you mean '" : "", near ? near : "", near ? "'?" : "");
                }
                continue;
            }
        }
        if (key_in(e->key, schema[k].keys, schema[k].n_keys)) continue;
        char where[300], lab[120], list[400] = "";
        cp_ini_where(ini, e, where, sizeof where);
        section_label(ini, e->section, lab, sizeof lab);
        const char *near = alias_of(x->type, e->key);
        if (!near) near = cp_nearest_word(e->key, schema[k].keys, schema[k].n_keys);
        if (near)
            return cp_fail(b->msg, CP_ERR_PARAM, "%sunknown key '%s' in %s; did you mean '%s'?",
                           where, e->key, lab, near);
        for (int j = 0; j < schema[k].n_keys; j++) {
            size_t l = strlen(list);
            snprintf(list + l, sizeof list - l, "%s%s", j ? ", " : "", schema[k].keys[j]);
        }
        return cp_fail(b->msg, CP_ERR_PARAM, "%sunknown key '%s' in %s; valid keys: %s", where,
                       e->key, lab, list);
    }
    for (int k = 0; k < N_SCHEMA; k++) {
        if (!schema[k].required) continue;
        int found = 0;
        for (int s = 0; s < ini->n_sections; s++)
            if (strcmp(ini->sections[s].type, schema[k].type) == 0) found = 1;
        if (!found)
            return cp_fail(b->msg, CP_ERR_PARAM, "%s: missing section [%s]", ini->file,
                           schema[k].type);
    }
    return CP_OK;
}

/* Most posts in one scene. The overlap check below is quadratic (1e4 posts:
 * 5e7 pairs, a fraction of a second), and unbounded counts (1024 arrays of
 * 1000 x 1000) would ask for 1e9 post records. With nx, ny <= 1000 and
 * nx ny <= 1e4, "NAME.I.J" needs at most 6 digits and so fits CP_NAME_MAX
 * for a name of up to CP_NAME_MAX - 9 characters (check_name). */
#define CP_POSTS_MAX 10000

/* ---- pass 2: section by section ----------------------------------------------------- */

static int only_section(const cp_ini *ini, const char *type)
{
    return cp_ini_find_section(ini, type, "");
}

static cp_status build_domain(builder *b)
{
    cp_scenario *s = b->s;
    int sec = only_section(b->ini, "domain");
    CP_TRY(get_q(b, sec, "dx", CP_Q_LENGTH, 1, 0, &s->dx));
    cp_ini_entry *e = entry(b, sec, "dx");
    if (!(s->dx > 0)) return entry_fail(b, e, CP_ERR_PARAM, "the cell size must be > 0");

    e = entry(b, sec, "size");
    if (!e) return missing(b, sec, "size", "4 mm x 4 mm x 1 mm");
    CP_TRY(parse_vec(b, e, "x", 3, CP_Q_LENGTH, s->size));

    static const char *const bnames[] = {"walls", "periodic", "wall"};
    int per[3] = {0, 0, 0};
    e = entry(b, sec, "boundary");
    if (e) {
        char parts[4][96];
        char tmp[200];
        snprintf(tmp, sizeof tmp, "%s", e->value);
        /* words separated by blanks */
        int n = 0;
        for (char *tok = strtok(tmp, " \t"); tok; tok = strtok(NULL, " \t")) {
            if (n == 3) { n = 4; break; }
            snprintf(parts[n++], 96, "%s", tok);
        }
        if (n != 1 && n != 3)
            return entry_fail(b, e, CP_ERR_PARAM, "write one word per axis x y z, e.g. "
                              "'walls walls walls' or 'periodic periodic walls' (or one for all)");
        for (int i = 0; i < n; i++) {
            int c = -1;
            for (int j = 0; j < 3; j++)
                if (strcmp(parts[i], bnames[j]) == 0) c = j;
            if (c < 0)
                return entry_fail(b, e, CP_ERR_PARAM, "unknown boundary '%s'; write walls or periodic",
                                  parts[i]);
            per[i] = c == 1;
        }
        if (n == 1) per[1] = per[2] = per[0];
    }
    const char axis[3] = {'x', 'y', 'z'};
    e = entry(b, sec, "size");
    for (int i = 0; i < 3; i++) {
        s->periodic[i] = per[i];
        double cells = s->size[i] / s->dx;
        if (!(s->size[i] > 0))
            return entry_fail(b, e, CP_ERR_PARAM, "L%c = %g m must be > 0", axis[i], s->size[i]);
        /* before lround: beyond the range of long (or infinite, from "1e308 mm")
         * its result is unspecified, and inf - n compares as "whole" */
        if (!(cells <= 100000.5))
            return entry_fail(b, e, CP_ERR_PARAM, "L%c = %g mm is %.4g cells of dx = %g um; the "
                              "limit is 100000 per axis", axis[i], s->size[i] * 1e3, cells, s->dx * 1e6);
        long n = lround(cells);
        if (fabs(cells - (double)n) > 1e-6 * fmax(1.0, cells))
            return entry_fail(b, e, CP_ERR_PARAM,
                              "L%c = %g mm is not a whole number of cells (%.6g x dx = %g um)",
                              axis[i], s->size[i] * 1e3, cells, s->dx * 1e6);
        if (n > 100000) return entry_fail(b, e, CP_ERR_PARAM, "%ld cells along %c is too many", n, axis[i]);
        if (!per[i] && n < 2)
            return entry_fail(b, e, CP_ERR_PARAM, "%ld cell along %c: walls need at least 2", n, axis[i]);
        s->n[i] = (int)n;
    }
    return CP_OK;
}

static cp_status build_fluid(builder *b)
{
    cp_scenario *s = b->s;
    int sec = only_section(b->ini, "fluid");
    CP_TRY(get_q(b, sec, "nu", CP_Q_DIFFUSIVITY, 1, 0, &s->nu));
    cp_ini_entry *enu = entry(b, sec, "nu");
    if (!(s->nu > 0)) return entry_fail(b, enu, CP_ERR_PARAM, "the viscosity must be > 0");
    CP_TRY(get_q(b, sec, "rho0", CP_Q_DENSITY, 1, 0, &s->rho0));
    if (!(s->rho0 > 0)) return entry_fail(b, entry(b, sec, "rho0"), CP_ERR_PARAM, "must be > 0");
    CP_TRY(get_q(b, sec, "g", CP_Q_ACCELERATION, 0, 9.81, &s->g));
    if (s->g < 0)
        return entry_fail(b, entry(b, sec, "g"), CP_ERR_PARAM,
                          "g is the magnitude (gravity points to -z); must be >= 0");

    /* [numerics] stokes_scale s: nu -> nu/s (forces -> force/s in sim.c), so
     * the step is s times longer at the same tau; read here because dt and
     * every limit checked below depend on it */
    {
        int nsec = only_section(b->ini, "numerics");
        CP_TRY(get_q(b, nsec, "stokes_scale", CP_Q_NUMBER, 0, 1.0, &s->stokes_scale));
        cp_ini_entry *es = entry(b, nsec, "stokes_scale");
        if (!(s->stokes_scale >= 1 && s->stokes_scale <= 1e6))
            return entry_fail(b, es, CP_ERR_PARAM,
                              "must lie in [1, 1e6] (1 = no scaling; s > 1 divides nu and every "
                              "force by s and multiplies dt by s)");
    }
    cp_ini_entry *edt = entry(b, sec, "dt"), *etau = entry(b, sec, "tau");
    const double dx2 = s->dx * s->dx;
    if (edt && etau)
        return entry_fail(b, etau, CP_ERR_PARAM,
                          "give dt or tau, not both (tau = 1/2 + 3 nu dt/dx^2 fixes one by the other)");
    if (!edt && !etau)
        return section_fail(b, sec, CP_ERR_PARAM,
                            "needs 'dt' (e.g. 'dt = 1.67e-3 s') or 'tau' (e.g. 'tau = 1')");
    if (edt) {
        CP_TRY(parse_q(b, edt, CP_Q_TIME, &s->dt));
        if (!(s->dt > 0)) return entry_fail(b, edt, CP_ERR_PARAM, "the time step must be > 0");
        s->tau = 0.5 + 3.0 * s->nu * s->dt / dx2;
        /* each of nu, dt, dx is finite, but the product can overflow (nu =
         * 1e308 m^2/s) and dx^2 underflow; inf would pass every margin below */
        if (!isfinite(s->tau))
            return entry_fail(b, edt, CP_ERR_PARAM,
                              "tau = 1/2 + 3 nu dt/dx^2 overflows (nu = %g m^2/s, dx = %g m)",
                              s->nu, s->dx);
        if (!(s->tau > 0.5))
            return entry_fail(b, edt, CP_ERR_UNSTABLE,
                              "tau = 1/2 + 3 nu dt/dx^2 = %.9g must exceed 1/2; raise nu or dt",
                              s->tau);
    } else {
        CP_TRY(parse_q(b, etau, CP_Q_NUMBER, &s->tau));
        if (!(s->tau > 0.5))
            return entry_fail(b, etau, CP_ERR_UNSTABLE,
                              "tau = %g must exceed 1/2 (tau = 1/2 + 3 nu dt/dx^2); raise tau, or "
                              "give dt instead and raise nu or dt", s->tau);
        s->dt = (s->tau - 0.5) * dx2 / (3.0 * s->nu);
    }
    /* Stokes-limit scaling: the model fluid has nu/s, the same tau, dt s times
     * longer; s->nu stays the physical viscosity */
    s->dt_unscaled = s->dt;
    s->dt *= s->stokes_scale;
    static const char *const coll[] = {"bgk", "trt"};
    int c;
    CP_TRY(get_choice(b, sec, "collision", coll, 2, 0, &c));
    s->collision = c == 1 ? CP_COLLIDE_TRT : CP_COLLIDE_BGK;
    /* BGK loses stability and accuracy as tau -> 1/2 (TRT stays usable):
     * keep a margin and say what would pass */
    const double bgk_min = 0.51;
    if (s->collision == CP_COLLIDE_BGK && s->tau < bgk_min) {
        double dt_min = (bgk_min - 0.5) * dx2 / (3.0 * s->nu); /* unscaled dt */
        return entry_fail(b, edt ? edt : etau, CP_ERR_UNSTABLE,
                          "tau = %.10g is below the BGK stability margin %.2f; raise nu or dt "
                          "(dt >= %.4g s passes) or use collision = trt", s->tau, bgk_min, dt_min);
    }
    cp_ini_entry *em = entry(b, sec, "magic");
    s->magic = 3.0 / 16.0;
    if (em) {
        if (s->collision != CP_COLLIDE_TRT)
            return entry_fail(b, em, CP_ERR_PARAM, "the magic parameter applies to collision = trt only");
        CP_TRY(parse_q(b, em, CP_Q_NUMBER, &s->magic));
        if (!(s->magic > 0)) return entry_fail(b, em, CP_ERR_PARAM, "must be > 0");
    }
    return cp_lattice_units_init(&s->lu, s->dx, s->dt, s->rho0, b->msg);
}

/* Sections of one type in file order. */
static int count_sections(const cp_ini *ini, const char *type)
{
    int n = 0;
    for (int i = 0; i < ini->n_sections; i++)
        if (strcmp(ini->sections[i].type, type) == 0) n++;
    return n;
}

static cp_status build_species(builder *b)
{
    cp_scenario *s = b->s;
    const cp_ini *ini = b->ini;
    int n = count_sections(ini, "species");
    if (n == 0) return CP_OK; /* no chemistry in this scene */
    s->species = calloc((size_t)n, sizeof *s->species);
    if (!s->species) return cp_fail(b->msg, CP_ERR_NOMEM, "out of memory");
    for (int sec = 0; sec < ini->n_sections; sec++) {
        if (strcmp(ini->sections[sec].type, "species") != 0) continue;
        cp_species *sp = &s->species[s->n_species++];
        snprintf(sp->name, sizeof sp->name, "%s", ini->sections[sec].name);
        CP_TRY(get_q(b, sec, "D", CP_Q_DIFFUSIVITY, 1, 0, &sp->D));
        cp_ini_entry *eD = entry(b, sec, "D");
        if (!(sp->D > 0)) return entry_fail(b, eD, CP_ERR_PARAM, "the diffusivity must be > 0");
        /* explicit FTCS in 3-D: D dt/dx^2 <= 1/6 */
        double fo = sp->D * s->dt / (s->dx * s->dx);
        if (fo > 1.0 / 6.0)
            return entry_fail(b, eD, CP_ERR_UNSTABLE,
                              "diffusion number D dt/dx^2 = %.4g exceeds 1/6 (explicit 3-D limit); "
                              "lower dt to at most %.4g s or coarsen dx%s",
                              fo, s->dx * s->dx / (6.0 * sp->D) / s->stokes_scale,
                              s->stokes_scale > 1 ? " (dt before [numerics] stokes_scale)" : "");
        CP_TRY(get_q(b, sec, "beta", CP_Q_INV_CONCENTRATION, 1, 0, &sp->beta));
        CP_TRY(get_q(b, sec, "C0", CP_Q_CONCENTRATION, 1, 0, &sp->C0));
        if (sp->C0 < 0) return entry_fail(b, entry(b, sec, "C0"), CP_ERR_PARAM, "must be >= 0");
        static const char *const init[] = {"uniform", "gaussian"};
        int k;
        CP_TRY(get_choice(b, sec, "initial", init, 2, 0, &k));
        sp->initial = k == 1 ? CP_INITIAL_GAUSSIAN : CP_INITIAL_UNIFORM;
        cp_ini_entry *ec = entry(b, sec, "centre"), *ew = entry(b, sec, "width"),
                     *ea = entry(b, sec, "amplitude");
        if (sp->initial == CP_INITIAL_UNIFORM) {
            cp_ini_entry *extra = ec ? ec : ew ? ew : ea;
            if (extra)
                return entry_fail(b, extra, CP_ERR_PARAM, "applies to initial = gaussian only");
            continue;
        }
        if (!ec) return missing(b, sec, "centre", "2 mm, 2 mm, 0.5 mm");
        if (!ew) return missing(b, sec, "width", "0.3 mm");
        if (!ea) return missing(b, sec, "amplitude", "10 mM");
        CP_TRY(parse_vec(b, ec, ",", 3, CP_Q_LENGTH, sp->centre));
        CP_TRY(parse_len(b, ew, &sp->width));
        if (!(sp->width > 0)) return entry_fail(b, ew, CP_ERR_PARAM, "must be > 0");
        CP_TRY(parse_q(b, ea, CP_Q_CONCENTRATION, &sp->amplitude));
        if (sp->C0 + sp->amplitude < 0)
            return entry_fail(b, ea, CP_ERR_PARAM, "C0 + amplitude < 0 gives negative concentrations");
    }
    return CP_OK;
}

/* Refuse a scene whose fields would not fit in this machine's physical
 * memory, before anything is allocated: the D3Q19 lattice (cp_lbm_bytes)
 * plus two cp_real arrays per species (concentration and its update). A
 * scene that swaps runs orders of magnitude slower, and one beyond
 * overcommit dies in the first touch with no message. */
static cp_status check_memory(builder *b)
{
    const cp_scenario *s = b->s;
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = s->n[0];
    p.ny = s->n[1];
    p.nz = s->n[2];
    const double cells = (double)s->n[0] * s->n[1] * s->n[2];
    const double lattice = (double)cp_lbm_bytes(&p);
    const double species = 2.0 * s->n_species * cells * sizeof(cp_real);
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page <= 0) return CP_OK; /* unknown here: the allocation will tell */
    const double have = (double)pages * (double)page;
    if (lattice + species <= have) return CP_OK;
    return entry_fail(b, entry(b, only_section(b->ini, "domain"), "size"), CP_ERR_NOMEM,
                      "%d x %d x %d cells need %.0f bytes (%.3g GiB: lattice %.3g GiB + %d species "
                      "x 2 fields %.3g GiB), more than this machine's physical memory of %.0f "
                      "bytes (%.3g GiB); coarsen dx or shrink the domain",
                      s->n[0], s->n[1], s->n[2], lattice + species, (lattice + species) / 1073741824.0,
                      lattice / 1073741824.0, s->n_species, species / 1073741824.0, have,
                      have / 1073741824.0);
}

static cp_status species_ref(builder *b, cp_ini_entry *e, int *out)
{
    const cp_scenario *s = b->s;
    int k = cp_scenario_find_species(s, e->value);
    if (k >= 0) {
        *out = k;
        return CP_OK;
    }
    const char *names[256] = {0};
    int n = 0;
    for (int i = 0; i < s->n_species && n < 256; i++) names[n++] = s->species[i].name;
    const char *near = cp_nearest_word(e->value, names, n);
    if (near) return entry_fail(b, e, CP_ERR_PARAM, "no species '%s'; did you mean '%s'?", e->value, near);
    return entry_fail(b, e, CP_ERR_PARAM, "no species '%s' (add a [species %s] section)%s", e->value,
                      e->value, n ? "" : "; this scenario has no species");
}

static cp_status build_enzymes(builder *b)
{
    cp_scenario *s = b->s;
    const cp_ini *ini = b->ini;
    int n = count_sections(ini, "enzyme");
    if (n == 0) return CP_OK;
    s->enzymes = calloc((size_t)n, sizeof *s->enzymes);
    if (!s->enzymes) return cp_fail(b->msg, CP_ERR_NOMEM, "out of memory");
    for (int sec = 0; sec < ini->n_sections; sec++) {
        if (strcmp(ini->sections[sec].type, "enzyme") != 0) continue;
        cp_scenario_enzyme *ez = &s->enzymes[s->n_enzymes++];
        snprintf(ez->name, sizeof ez->name, "%s", ini->sections[sec].name);
        cp_ini_entry *e = entry(b, sec, "reactant");
        if (!e) return missing(b, sec, "reactant", "H2O2");
        CP_TRY(species_ref(b, e, &ez->reactant));
        ez->product = -1;
        e = entry(b, sec, "product");
        if (e && strcmp(e->value, "none") != 0) {
            CP_TRY(species_ref(b, e, &ez->product));
            if (ez->product == ez->reactant)
                return entry_fail(b, e, CP_ERR_PARAM, "the product must differ from the reactant");
        }
        CP_TRY(get_q(b, sec, "r_m", CP_Q_RATE, 1, 0, &ez->r_m));
        if (ez->r_m < 0) return entry_fail(b, entry(b, sec, "r_m"), CP_ERR_PARAM, "must be >= 0");
        CP_TRY(get_q(b, sec, "K_M", CP_Q_CONCENTRATION, 1, 0, &ez->K_M));
        if (!(ez->K_M > 0)) return entry_fail(b, entry(b, sec, "K_M"), CP_ERR_PARAM, "must be > 0");
    }
    return CP_OK;
}

/* Post keys of section sec; for an array member (i, j >= 1) an entry
 * "override.i.j.key" wins over the shared "key". */
static cp_ini_entry *post_entry(builder *b, int sec, int i, int j, const char *key)
{
    if (i > 0) {
        char k[128];
        snprintf(k, sizeof k, "override.%d.%d.%s", i, j, key);
        cp_ini_entry *e = entry(b, sec, k);
        if (e) return e;
    }
    return entry(b, sec, key);
}

/* The optional initial tilt (a seed for symmetry breaking) and its direction.
 * The kernel refuses a tilt above CP_POSTS_TILT_MAX too; refusing it here
 * names the file and line. */
static cp_status parse_tilt(builder *b, int sec, int i, int j, cp_post *p)
{
    p->tilt = 0.0;
    p->tilt_azimuth = 0.0;
    cp_ini_entry *e = post_entry(b, sec, i, j, "tilt");
    if (e) {
        CP_TRY(parse_q(b, e, CP_Q_ANGLE, &p->tilt));
        if (!(p->tilt >= 0 && p->tilt <= CP_POSTS_TILT_MAX))
            return entry_fail(b, e, CP_ERR_PARAM,
                              "must lie in [0 deg, 45 deg] (a seed is meant to be small)");
    }
    e = post_entry(b, sec, i, j, "tilt_azimuth");
    if (e) CP_TRY(parse_q(b, e, CP_Q_ANGLE, &p->tilt_azimuth));
    return CP_OK;
}

/* Fill one post from section sec (a [post] when i == 0, an [array] member
 * otherwise, whose anchor (x, y) comes in unless overridden). */
static cp_status build_post(builder *b, int sec, int i, int j, double x, double y, cp_post *p)
{
    const cp_scenario *s = b->s;
    const char *sname = b->ini->sections[sec].name;
    if (i > 0)
        snprintf(p->name, sizeof p->name, "%s.%d.%d", sname, i, j);
    else
        snprintf(p->name, sizeof p->name, "%s", sname);
    cp_ini_entry *e;
    p->x = x;
    p->y = y;
    e = post_entry(b, sec, i, j, "x");
    if (e) CP_TRY(parse_len(b, e, &p->x));
    else if (i == 0) return missing(b, sec, "x", "2 mm");
    e = post_entry(b, sec, i, j, "y");
    if (e) CP_TRY(parse_len(b, e, &p->y));
    else if (i == 0) return missing(b, sec, "y", "2 mm");

    e = post_entry(b, sec, i, j, "kappa_b");
    if (!e) return missing(b, sec, "kappa_b", "0.057 pN mm^2");
    CP_TRY(parse_q(b, e, CP_Q_BENDING, &p->kappa_b));
    if (!(p->kappa_b > 0)) return entry_fail(b, e, CP_ERR_PARAM, "must be > 0");

    p->beads = 5;
    e = post_entry(b, sec, i, j, "beads");
    if (e) {
        long v;
        CP_TRY(parse_long(b, e, 2, 1000, &v));
        p->beads = (int)v;
    }
    p->anchor_height = s->dx; /* paper: first bead one cell above the floor */
    e = post_entry(b, sec, i, j, "anchor_height");
    if (e) {
        CP_TRY(parse_len(b, e, &p->anchor_height));
        if (!(p->anchor_height > 0)) return entry_fail(b, e, CP_ERR_PARAM, "must be > 0");
    }
    p->radius = 1.3 * s->dx; /* paper: a ~ 1.3 dx */
    e = post_entry(b, sec, i, j, "radius");
    if (e) {
        CP_TRY(parse_len(b, e, &p->radius));
        if (!(p->radius > 0)) return entry_fail(b, e, CP_ERR_PARAM, "must be > 0");
    }
    cp_ini_entry *el = post_entry(b, sec, i, j, "length"), *eb = post_entry(b, sec, i, j, "bond");
    p->bond = 1.75 * s->dx; /* paper: 1.75 dx */
    if (eb) {
        CP_TRY(parse_len(b, eb, &p->bond));
        if (!(p->bond > 0)) return entry_fail(b, eb, CP_ERR_PARAM, "must be > 0");
    }
    if (el) {
        CP_TRY(parse_len(b, el, &p->length));
        double bond = (p->length - p->anchor_height) / (p->beads - 1);
        if (!(bond > 0))
            return entry_fail(b, el, CP_ERR_PARAM, "length must exceed anchor_height = %g m",
                              p->anchor_height);
        if (eb && fabs(bond - p->bond) > 1e-9 * p->bond)
            return entry_fail(b, el, CP_ERR_PARAM,
                              "disagrees with bond: anchor_height + (beads - 1) bond = %g mm; "
                              "give one of length and bond", (p->anchor_height + (p->beads - 1) * p->bond) * 1e3);
        p->bond = bond;
    }
    p->length = p->anchor_height + (p->beads - 1) * p->bond;
    p->k_s = 0;
    e = post_entry(b, sec, i, j, "k_s");
    if (e) {
        CP_TRY(parse_q(b, e, CP_Q_STIFFNESS, &p->k_s));
        if (p->k_s < 0) return entry_fail(b, e, CP_ERR_PARAM, "must be >= 0 (0 = chosen by the post module)");
    }
    CP_TRY(parse_tilt(b, sec, i, j, p));
    p->enzyme = -1;
    e = post_entry(b, sec, i, j, "coating");
    if (e && strcmp(e->value, "none") != 0) {
        p->enzyme = cp_scenario_find_enzyme(s, e->value);
        if (p->enzyme < 0) {
            const char *names[256] = {0};
            int n = 0;
            for (int k = 0; k < s->n_enzymes && n < 256; k++) names[n++] = s->enzymes[k].name;
            const char *near = cp_nearest_word(e->value, names, n);
            return entry_fail(b, e, CP_ERR_PARAM, "no enzyme '%s'%s%s%s (write none or an [enzyme] name)",
                              e->value, near ? "; did you mean '" : "", near ? near : "", near ? "'?" : "");
        }
    }

    /* in the chamber */
    const double L[2] = {s->size[0], s->size[1]};
    const double c[2] = {p->x, p->y};
    const char ax[2] = {'x', 'y'};
    for (int d = 0; d < 2; d++) {
        cp_ini_entry *ex = post_entry(b, sec, i, j, d == 0 ? "x" : "y");
        char what[80];
        snprintf(what, sizeof what, "post '%s'", p->name);
        if (!(c[d] >= 0 && c[d] <= L[d]) || (s->periodic[d] && c[d] >= L[d])) {
            const char *fmt = "%s: anchor %c = %g mm lies outside the chamber [0, %g mm]";
            return ex ? entry_fail(b, ex, CP_ERR_PARAM, fmt, what, ax[d], c[d] * 1e3, L[d] * 1e3)
                      : section_fail(b, sec, CP_ERR_PARAM, fmt, what, ax[d], c[d] * 1e3, L[d] * 1e3);
        }
        if (!s->periodic[d] && (c[d] < p->radius || c[d] > L[d] - p->radius)) {
            const char *fmt = "%s: anchor %c = %g mm is closer than its radius a = %g mm to a wall "
                              "(needs a <= %c <= L%c - a)";
            return ex ? entry_fail(b, ex, CP_ERR_PARAM, fmt, what, ax[d], c[d] * 1e3, p->radius * 1e3, ax[d], ax[d])
                      : section_fail(b, sec, CP_ERR_PARAM, fmt, what, ax[d], c[d] * 1e3, p->radius * 1e3, ax[d], ax[d]);
        }
    }
    if (!(p->length < s->size[2])) {
        const char *fmt = "post '%s' is taller than the chamber: L = d + (N - 1) bond = %g mm >= Lz = %g mm";
        return el ? entry_fail(b, el, CP_ERR_PARAM, fmt, p->name, p->length * 1e3, s->size[2] * 1e3)
                  : section_fail(b, sec, CP_ERR_PARAM, fmt, p->name, p->length * 1e3, s->size[2] * 1e3);
    }
    return CP_OK;
}

static cp_status build_post_list(builder *b, int counts[][2], int *post_sec);

static cp_status build_posts(builder *b)
{
    cp_scenario *s = b->s;
    const cp_ini *ini = b->ini;
    /* first the array counts, to size the table */
    int total = 0;
    int counts[1024][2];
    int na = 0;
    for (int sec = 0; sec < ini->n_sections; sec++) {
        const char *t = ini->sections[sec].type;
        if (strcmp(t, "post") == 0 && ++total > CP_POSTS_MAX)
            return section_fail(b, sec, CP_ERR_PARAM, "is post number %d; the limit is %d posts",
                                total, CP_POSTS_MAX);
        if (strcmp(t, "array") != 0) continue;
        if (na == 1024) return section_fail(b, sec, CP_ERR_PARAM, "more than 1024 arrays");
        cp_ini_entry *e = entry(b, sec, "count");
        if (!e) return missing(b, sec, "count", "5 x 5");
        char parts[4][96];
        long v[2];
        if (split(e->value, "x", parts, 4) != 2)
            return entry_fail(b, e, CP_ERR_PARAM, "write 'nx x ny', e.g. '5 x 5'");
        for (int k = 0; k < 2; k++) {
            char *end;
            v[k] = strtol(parts[k], &end, 10);
            while (*end == ' ') end++;
            if (end == parts[k] || *end || v[k] < 1 || v[k] > 1000)
                return entry_fail(b, e, CP_ERR_PARAM, "counts must be whole numbers in [1, 1000]");
        }
        counts[na][0] = (int)v[0];
        counts[na][1] = (int)v[1];
        na++;
        total += (int)(v[0] * v[1]);
        if (total > CP_POSTS_MAX)
            return entry_fail(b, e, CP_ERR_PARAM, "brings the number of posts to %d; the limit is %d",
                              total, CP_POSTS_MAX);
    }
    if (total == 0) return CP_OK; /* no posts: no IB */
    s->posts = calloc((size_t)total, sizeof *s->posts);
    int *post_sec = malloc((size_t)total * sizeof *post_sec); /* for messages */
    if (!s->posts || !post_sec) {
        free(post_sec);
        return cp_fail(b->msg, CP_ERR_NOMEM, "out of memory");
    }
    cp_status st = build_post_list(b, counts, post_sec);
    free(post_sec);
    return st;
}

/* Expand [post] and [array] sections into s->posts (sized by the caller),
 * then check that no two posts overlap. */
static cp_status build_post_list(builder *b, int counts[][2], int *post_sec)
{
    cp_scenario *s = b->s;
    const cp_ini *ini = b->ini;
    int ia = 0;
    for (int sec = 0; sec < ini->n_sections; sec++) {
        const char *t = ini->sections[sec].type;
        if (strcmp(t, "post") == 0) {
            post_sec[s->n_posts] = sec;
            CP_TRY(build_post(b, sec, 0, 0, 0, 0, &s->posts[s->n_posts++]));
            continue;
        }
        if (strcmp(t, "array") != 0) continue;
        int nx = counts[ia][0], ny = counts[ia][1];
        ia++;
        double origin[2], spacing[2];
        cp_ini_entry *e = entry(b, sec, "origin");
        if (!e) return missing(b, sec, "origin", "0.4 mm, 0.4 mm");
        CP_TRY(parse_vec(b, e, ",", 2, CP_Q_LENGTH, origin));
        e = entry(b, sec, "spacing");
        if (!e) return missing(b, sec, "spacing", "0.8 mm, 0.8 mm");
        CP_TRY(parse_vec(b, e, ",", 2, CP_Q_LENGTH, spacing));
        /* overrides must name members that exist */
        for (int k = 0; k < ini->n_entries; k++) {
            const cp_ini_entry *o = &ini->entries[k];
            int oi, oj;
            const char *sub;
            if (o->section == sec && parse_override_key(o->key, &oi, &oj, &sub) > 0 &&
                (oi < 1 || oi > nx || oj < 1 || oj > ny))
                return entry_fail(b, o, CP_ERR_PARAM, "post (%d, %d) is not in this %d x %d array "
                                  "(i = 1..%d along x, j = 1..%d along y)", oi, oj, nx, ny, nx, ny);
        }
        for (int j = 1; j <= ny; j++)
            for (int i = 1; i <= nx; i++) {
                post_sec[s->n_posts] = sec;
                CP_TRY(build_post(b, sec, i, j, origin[0] + (i - 1) * spacing[0],
                                  origin[1] + (j - 1) * spacing[1], &s->posts[s->n_posts++]));
            }
    }
    /* no two posts overlap: anchors at least a_i + a_j apart (minimum image
     * across periodic axes) */
    for (int p = 0; p < s->n_posts; p++)
        for (int q = p + 1; q < s->n_posts; q++) {
            const cp_post *A = &s->posts[p], *B = &s->posts[q];
            double d[2] = {B->x - A->x, B->y - A->y};
            for (int k = 0; k < 2; k++)
                if (s->periodic[k]) d[k] -= s->size[k] * round(d[k] / s->size[k]);
            double r = hypot(d[0], d[1]), lim = A->radius + B->radius;
            if (r < lim)
                return section_fail(b, post_sec[q], CP_ERR_PARAM,
                                    "posts '%s' and '%s' overlap: anchors %.4g mm apart, closer "
                                    "than a + a = %.4g mm", A->name, B->name, r * 1e3, lim * 1e3);
        }
    return CP_OK;
}

static cp_status interval(builder *b, int sec, const char *key, double def, double *t, long *steps)
{
    CP_TRY(get_q(b, sec, key, CP_Q_TIME, 0, def, t));
    cp_ini_entry *e = entry(b, sec, key);
    *steps = 0;
    if (*t < 0) return entry_fail(b, e, CP_ERR_PARAM, "must be >= 0 (0 = never)");
    if (*t == 0) return CP_OK;
    if (*t < b->s->dt)
        return entry_fail(b, e, CP_ERR_PARAM, "is shorter than the time step dt = %g s", b->s->dt);
    /* lround is unspecified beyond the range of long (x86 gives LONG_MIN, a
     * negative interval); same bound as the run's step count */
    if (*t / b->s->dt > 9e15)
        return entry_fail(b, e, CP_ERR_PARAM, "is %.4g time steps of dt = %g s; the limit is 9e15",
                          *t / b->s->dt, b->s->dt);
    /* rounded to whole steps; the derived list shows the step count */
    *steps = lround(*t / b->s->dt);
    return CP_OK;
}

static cp_status build_run(builder *b)
{
    cp_scenario *s = b->s;
    int sec = only_section(b->ini, "run");
    CP_TRY(get_q(b, sec, "duration", CP_Q_TIME, 1, 0, &s->duration));
    cp_ini_entry *e = entry(b, sec, "duration");
    if (!(s->duration >= s->dt))
        return entry_fail(b, e, CP_ERR_PARAM, "must be at least one time step dt = %g s", s->dt);
    if (s->duration / s->dt > 9e15) return entry_fail(b, e, CP_ERR_PARAM, "too many steps");
    s->steps = lround(s->duration / s->dt);
    CP_TRY(interval(b, sec, "output_interval", 10.0, &s->output_interval, &s->output_every));
    if (s->output_every == 0)
        return entry_fail(b, entry(b, sec, "output_interval"), CP_ERR_PARAM, "must be > 0");
    CP_TRY(interval(b, sec, "snapshot_interval", 0.0, &s->snapshot_interval, &s->snapshot_every));
    CP_TRY(interval(b, sec, "checkpoint_interval", 0.0, &s->checkpoint_interval, &s->checkpoint_every));
    CP_TRY(get_int(b, sec, "threads", 0, 4096, 0, &s->threads));
    snprintf(s->output, sizeof s->output, "chemopost");
    e = entry(b, sec, "output");
    if (e) {
        if (!e->value[0] || strlen(e->value) >= sizeof s->output)
            return entry_fail(b, e, CP_ERR_PARAM, "needs a file prefix of 1..255 characters");
        snprintf(s->output, sizeof s->output, "%s", e->value);
    }

    sec = only_section(b->ini, "analysis");
    CP_TRY(get_q(b, sec, "transient", CP_Q_TIME, 0, 0.0, &s->transient));
    if (s->transient < 0 || s->transient >= s->duration)
        return entry_fail(b, entry(b, sec, "transient"), CP_ERR_PARAM,
                          "must lie in [0, duration = %g s)", s->duration);
    CP_TRY(get_q(b, sec, "velocity_scale", CP_Q_VELOCITY, 0, 0.0, &s->velocity_scale));
    if (s->velocity_scale < 0)
        return entry_fail(b, entry(b, sec, "velocity_scale"), CP_ERR_PARAM, "must be > 0");
    /* FTCS central advection keeps every neighbour weight >= 0 (positivity,
     * no wiggles) only for the cell Peclet number U dx / D <= 2 */
    for (int j = 0; j < s->n_species && s->velocity_scale > 0; j++) {
        double pe = s->velocity_scale * s->dx / s->species[j].D;
        if (pe > 2)
            return entry_fail(b, entry(b, sec, "velocity_scale"), CP_ERR_UNSTABLE,
                              "cell Peclet number U dx / D = %.4g of species %s exceeds 2 (central "
                              "advection of the FTCS update loses positivity); refine dx to at most "
                              "%.4g m or raise D to at least %.4g m^2/s", pe, s->species[j].name,
                              2 * s->species[j].D / s->velocity_scale,
                              s->velocity_scale * s->dx / 2);
    }

    sec = only_section(b->ini, "numerics");
    static const char *const ker[] = {"peskin4", "roma3", "linear2"}; /* cp_ib_kernel order */
    int k;
    CP_TRY(get_choice(b, sec, "ib_kernel", ker, 3, 0, &k));
    s->ib_kernel = (cp_ib_kernel)k;
    CP_TRY(get_int(b, sec, "chemistry_every", 1, 1000000, 1, &s->chemistry_every));
    static const char *const lbmk[] = {"populations", "moments"};
    CP_TRY(get_choice(b, sec, "lbm_kernel", lbmk, 2, 0, &s->lbm_kernel));
    CP_TRY(get_int(b, sec, "ib_every", 1, 1000000, 1, &s->ib_every));
    /* the scaled flow must stay Stokes-like: Re = s U H / nu <= CP_STOKES_RE_MAX */
    if (s->stokes_scale > 1) {
        cp_ini_entry *es = entry(b, sec, "stokes_scale");
        if (!(s->velocity_scale > 0))
            return entry_fail(b, es, CP_ERR_PARAM,
                              "needs [analysis] velocity_scale (the expected mean flow speed) to "
                              "check that Re = s U H / nu stays <= %g", CP_STOKES_RE_MAX);
        double re = s->stokes_scale * s->velocity_scale * s->size[2] / s->nu;
        if (re > CP_STOKES_RE_MAX)
            return entry_fail(b, es, CP_ERR_UNSTABLE,
                              "Re = s U H / nu = %.4g exceeds %g (U = velocity_scale %g m/s, H = "
                              "%g m): the scaled flow is no longer Stokes-like; stokes_scale <= "
                              "%.4g passes", re, CP_STOKES_RE_MAX, s->velocity_scale, s->size[2],
                              CP_STOKES_RE_MAX * s->nu / (s->velocity_scale * s->size[2]));
    }

    sec = only_section(b->ini, "body_force");
    e = entry(b, sec, "force_density");
    if (e) CP_TRY(parse_vec(b, e, ",", 3, CP_Q_FORCE_DENSITY, s->force_density));
    return CP_OK;
}

cp_status cp_scenario_create(const cp_ini *ini, cp_scenario **out, cp_msg *msg)
{
    *out = NULL;
    cp_scenario *s = calloc(1, sizeof *s);
    if (!s) return cp_fail(msg, CP_ERR_NOMEM, "out of memory");
    snprintf(s->source, sizeof s->source, "%s", ini->file);
    for (int i = 0; i < ini->n_entries; i++) ini->entries[i].used = 0;
    builder b = {.ini = ini, .entries = ini->entries, .s = s, .msg = msg};
    cp_status st = check_schema(&b);
    if (st == CP_OK) st = build_domain(&b);
    if (st == CP_OK) st = build_fluid(&b);
    if (st == CP_OK) st = build_species(&b);
    if (st == CP_OK) st = check_memory(&b);
    if (st == CP_OK) st = build_enzymes(&b);
    if (st == CP_OK) st = build_posts(&b);
    if (st == CP_OK) st = build_run(&b);
    /* every entry must have been read: a key that has no effect is a mistake
     * the user should hear about */
    for (int i = 0; st == CP_OK && i < ini->n_entries; i++)
        if (!ini->entries[i].used)
            st = entry_fail(&b, &ini->entries[i], CP_ERR_PARAM,
                            "this key has no effect with the other settings; remove it");
    if (st != CP_OK) {
        cp_scenario_destroy(&s);
        return st;
    }
    *out = s;
    return CP_OK;
}

static cp_status load(cp_ini *ini, const char *const *ov, int n, cp_scenario **out, cp_msg *msg)
{
    cp_status st = CP_OK;
    for (int i = 0; i < n && st == CP_OK; i++) st = cp_ini_apply_override(ini, ov[i], msg);
    if (st == CP_OK) st = cp_scenario_create(ini, out, msg);
    cp_ini_destroy(&ini);
    return st;
}

cp_status cp_scenario_load(const char *path, const char *const *overrides, int n,
                           cp_scenario **out, cp_msg *msg)
{
    cp_ini *ini;
    *out = NULL;
    CP_TRY(cp_ini_read_file(path, &ini, msg));
    return load(ini, overrides, n, out, msg);
}

cp_status cp_scenario_load_string(const char *text, const char *name,
                                  const char *const *overrides, int n, cp_scenario **out,
                                  cp_msg *msg)
{
    cp_ini *ini;
    *out = NULL;
    CP_TRY(cp_ini_read_string(text, name, &ini, msg));
    return load(ini, overrides, n, out, msg);
}

void cp_scenario_destroy(cp_scenario **ps)
{
    if (!ps || !*ps) return;
    free((*ps)->species);
    free((*ps)->enzymes);
    free((*ps)->posts);
    free(*ps);
    *ps = NULL;
}

int cp_scenario_find_post(const cp_scenario *s, const char *name)
{
    for (int i = 0; i < s->n_posts; i++)
        if (strcmp(s->posts[i].name, name) == 0) return i;
    return -1;
}

int cp_scenario_find_species(const cp_scenario *s, const char *name)
{
    for (int i = 0; i < s->n_species; i++)
        if (strcmp(s->species[i].name, name) == 0) return i;
    return -1;
}

int cp_scenario_find_enzyme(const cp_scenario *s, const char *name)
{
    for (int i = 0; i < s->n_enzymes; i++)
        if (strcmp(s->enzymes[i].name, name) == 0) return i;
    return -1;
}
