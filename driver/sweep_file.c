/* sweep_file.c — reading a sweep file: its sections, the sites, panels and
 * [vary] lists, and the cases they expand to, each checked as a scenario
 * before anything runs (driver/README.md, "Sweeps"). */
#include "sweep_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checkpoint.h"
#include "scenario.h"
#include "scenario_ini.h"
#include "sim.h"

static const char *const SECTIONS[] = {"sweep", "sites", "set", "vary", "panel"};
static const char *const SWEEP_KEYS[] = {"base", "post", "title", "output"};
static const char *const SITE_KEYS[] = {"n1", "n2", "exclude", "where", "origin", "spacing",
                                        "divisions"};
#define NELEM(a) ((int)(sizeof(a) / sizeof((a)[0])))

static cp_status fail_at(cp_msg *m, const cp_sweep *s, int line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static cp_status fail_at(cp_msg *m, const cp_sweep *s, int line, const char *fmt, ...)
{
    char text[448];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    if (line > 0) return cp_fail(m, CP_ERR_PARAM, "%s:%d: %s", s->path, line, text);
    return cp_fail(m, CP_ERR_PARAM, "%s: %s", s->path, text);
}

static void sweep_free(cp_sweep *s)
{
    free(s->path);
    free(s->text);
    free(s->base);
    free(s->base_text);
    free(s->post);
    free(s->title);
    free(s->output);
    free(s->origin);
    free(s->sites);
    for (int i = 0; i < s->nfixed; i++) { free(s->fixed[i].target); free(s->fixed[i].value); }
    free(s->fixed);
    for (int p = 0; p < s->npanels; p++) {
        for (int i = 0; i < s->panels[p].ne; i++) {
            free(s->panels[p].e[i].target);
            free(s->panels[p].e[i].value);
        }
        free(s->panels[p].e);
        free(s->panels[p].name);
        free(s->panels[p].title);
    }
    free(s->panels);
    for (int i = 0; i < s->nvary; i++) {
        for (int k = 0; k < s->vary[i].nv; k++) free(s->vary[i].v[k]);
        free(s->vary[i].v);
        free(s->vary[i].target);
    }
    free(s->vary);
    sv_free(&s->cli);
    for (int c = 0; c < s->ncases; c++) {
        sv_free(&s->cases[c].ovr);
        free(s->cases[c].posts);
        free(s->cases[c].res);
    }
    free(s->cases);
    cp_ini_destroy(&s->ini);
    cp_ini_destroy(&s->base_ini);
    free(s);
}

void cp_sweep_destroy(cp_sweep **s)
{
    if (!s || !*s) return;
    sweep_free(*s);
    *s = NULL;
}

int cp_sweep_cases(const cp_sweep *s) { return s->ncases; }
const char *cp_sweep_case_name(const cp_sweep *s, int i) { return s->cases[i].name; }

/* integers "a..b" or "a, b, c" */
static int parse_ints(const char *text, int **out, int *n)
{
    *out = NULL;
    *n = 0;
    char *t = sw_strdup(text), *save = NULL;
    if (!t) return -1;
    int cap = 0;
    for (char *tok = strtok_r(t, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        tok = sw_trim(tok);
        char *end;
        long a = strtol(tok, &end, 10), b = a;
        if (end == tok) goto bad;
        end = sw_trim(end);
        if (strncmp(end, "..", 2) == 0) {
            char *e2;
            b = strtol(end + 2, &e2, 10);
            if (e2 == end + 2 || *sw_trim(e2)) goto bad;
        } else if (*end) {
            goto bad;
        }
        if (b < a || a < -1000 || b > 1000) goto bad;
        for (long v = a; v <= b; v++) {
            if (*n == cap) {
                cap = cap ? 2 * cap : 16;
                int *p = realloc(*out, (size_t)cap * sizeof *p);
                if (!p) goto bad;
                *out = p;
            }
            (*out)[(*n)++] = (int)v;
        }
    }
    free(t);
    return *n > 0 ? 0 : -1;
bad:
    free(t);
    free(*out);
    *out = NULL;
    *n = 0;
    return -1;
}

/* Split "TYPE[ NAME].KEY" at its first '.': type, name ("" if none), key. */
static int split_target(const char *target, char *type, char *name, char *key, size_t n)
{
    const char *dot = strchr(target, '.');
    if (!dot || dot == target || !dot[1]) return -1;
    char head[256];
    size_t hl = (size_t)(dot - target);
    if (hl >= sizeof head) return -1;
    memcpy(head, target, hl);
    head[hl] = 0;
    char *h = sw_trim(head);
    char *sp = strchr(h, ' ');
    if (sp) {
        *sp = 0;
        snprintf(name, n, "%s", sw_trim(sp + 1));
    } else {
        name[0] = 0;
    }
    snprintf(type, n, "%s", h);
    snprintf(key, n, "%s", dot + 1);
    sw_trim(key);
    return 0;
}

/* Expand one entry into overrides "TARGET=VALUE" pushed onto out: a section
 * name '*' stands for every section of that type in the base scenario. */
static cp_status expand(const cp_sweep *s, const char *target, const char *value, int line,
                        const char *where, strv *out, cp_msg *m)
{
    char type[256], name[256], key[256];
    if (split_target(target, type, name, key, sizeof type) != 0)
        return fail_at(m, s, line, "%s '%s': a scenario key is written SECTION.KEY or "
                       "'SECTION NAME.KEY' (e.g. run.duration, post passive.kappa_b, "
                       "post *.kappa_b)", where, target);
    if (strcmp(name, "*") != 0) {
        if (sv_push(out, sw_printf("%s=%s", target, value)) != 0)
            return cp_fail(m, CP_ERR_NOMEM, "out of memory");
        return CP_OK;
    }
    int found = 0;
    for (int i = 0; i < s->base_ini->n_sections; i++) {
        const cp_ini_section *sec = &s->base_ini->sections[i];
        if (strcmp(sec->type, type) != 0 || !sec->name[0]) continue;
        if (sv_push(out, sw_printf("%s %s.%s=%s", type, sec->name, key, value)) != 0)
            return cp_fail(m, CP_ERR_NOMEM, "out of memory");
        found++;
    }
    if (!found)
        return fail_at(m, s, line, "%s '%s': the base scenario %s has no [%s NAME] section for "
                       "'*' to stand for", where, target, s->base, type);
    return CP_OK;
}

/* load + derive + setup checks of the base with overrides; error text in m */
static cp_status try_scenario(const cp_sweep *s, const strv *ovr, cp_scenario **out, cp_msg *m)
{
    cp_scenario *sc = NULL;
    cp_status st = cp_scenario_load(s->base, (const char *const *)ovr->v, ovr->n, &sc, m);
    if (st != CP_OK) return st;
    cp_derived_list dl;
    memset(&dl, 0, sizeof dl);
    st = cp_scenario_derive(sc, &dl, m);
    cp_derived_list_free(&dl);
    if (st == CP_OK) {
        cp_sim_params p;
        st = cp_sim_params_make(sc, &p, m);
        if (st == CP_OK) {
            FILE *devnull = fopen("/dev/null", "w");
            st = cp_sim_check(sc, &p, devnull ? devnull : stderr, m);
            if (devnull) fclose(devnull);
            cp_sim_params_free(&p);
        }
    }
    if (st != CP_OK || !out) cp_scenario_destroy(&sc);
    else *out = sc;
    return st;
}

static cp_status parse_entries(cp_sweep *s, int sec, sw_entry **out, int *n, const char *skip,
                               cp_msg *m)
{
    for (int i = 0; i < s->ini->n_entries; i++) {
        cp_ini_entry *e = &s->ini->entries[i];
        if (e->section != sec || (skip && strcmp(e->key, skip) == 0)) continue;
        sw_entry *p = realloc(*out, (size_t)(*n + 1) * sizeof *p);
        if (!p) return cp_fail(m, CP_ERR_NOMEM, "out of memory");
        *out = p;
        p[*n].target = sw_strdup(e->key);
        p[*n].value = sw_strdup(e->value);
        p[*n].line = e->line;
        (*n)++;
        e->used = 1;
    }
    return CP_OK;
}

static const cp_ini_entry *find_entry(const cp_sweep *s, int sec, const char *key)
{
    for (int i = 0; i < s->ini->n_entries; i++) {
        const cp_ini_entry *e = &s->ini->entries[i];
        if (e->section == sec && strcmp(e->key, key) == 0) return e;
    }
    return NULL;
}

/* the file: sections, keys, the base, the sites */
/* the sections: known types, panel names; *isweep, *isites their indices (-1: none) */
static cp_status check_sections(cp_sweep *s, int *isweep_out, int *isites_out, cp_msg *m)
{
    int isweep = -1, isites = -1;
    for (int i = 0; i < s->ini->n_sections; i++) {
        const cp_ini_section *sec = &s->ini->sections[i];
        int known = -1;
        for (int k = 0; k < NELEM(SECTIONS); k++)
            if (strcmp(sec->type, SECTIONS[k]) == 0) known = k;
        if (known < 0) {
            const char *near = cp_nearest_word(sec->type, SECTIONS, NELEM(SECTIONS));
            char sug[96] = "";
            if (near) snprintf(sug, sizeof sug, " (did you mean [%s]?)", near);
            return fail_at(m, s, sec->line, "unknown section [%s]%s; a sweep file has [sweep], "
                           "[sites], [set], [vary] and [panel NAME] sections", sec->type, sug);
        }
        if (known == 4 && !sec->name[0])
            return fail_at(m, s, sec->line, "[panel] needs a name: [panel NAME] (NAME goes into "
                           "the case names)");
        if (known != 4 && sec->name[0])
            return fail_at(m, s, sec->line, "[%s %s]: [%s] takes no name", sec->type, sec->name,
                           sec->type);
        if (known == 4) {
            for (const char *c = sec->name; *c; c++)
                if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                      (*c >= '0' && *c <= '9') || *c == '-' || *c == '+'))
                    return fail_at(m, s, sec->line, "[panel %s]: a panel name may hold letters, "
                                   "digits, '-' and '+' only (it becomes part of file names)",
                                   sec->name);
        }
        if (known == 0) isweep = i;
        if (known == 1) isites = i;
    }
    *isweep_out = isweep;
    *isites_out = isites;
    if (isweep < 0) return fail_at(m, s, 0, "no [sweep] section (it names the base scenario: "
                                   "[sweep] base = ../default.ini)");
    return CP_OK;
}

/* [sweep]: base (read here), post, title, output */
static cp_status parse_sweep_section(cp_sweep *s, int isweep, cp_msg *m)
{
    cp_msg m2;
    for (int i = 0; i < s->ini->n_entries; i++) {
        cp_ini_entry *e = &s->ini->entries[i];
        if (e->section != isweep) continue;
        int k = -1;
        for (int j = 0; j < NELEM(SWEEP_KEYS); j++)
            if (strcmp(e->key, SWEEP_KEYS[j]) == 0) k = j;
        if (k < 0) {
            const char *near = cp_nearest_word(e->key, SWEEP_KEYS, NELEM(SWEEP_KEYS));
            return fail_at(m, s, e->line, "[sweep] unknown key '%s'%s%s%s (keys: base, post, "
                           "title, output)", e->key, near ? " (did you mean '" : "",
                           near ? near : "", near ? "'?)" : "");
        }
        e->used = 1;
    }
    const cp_ini_entry *eb = find_entry(s, isweep, "base");
    if (!eb || !eb->value[0])
        return fail_at(m, s, s->ini->sections[isweep].line, "[sweep] needs 'base = SCENARIO.ini' "
                       "(relative to the sweep file)");
    if (eb->value[0] == '/') {
        s->base = sw_strdup(eb->value);
    } else {
        const char *slash = strrchr(s->path, '/');
        s->base = slash ? sw_printf("%.*s/%s", (int)(slash - s->path), s->path, eb->value)
                        : sw_strdup(eb->value);
    }
    s->base_text = sw_read_text(s->base);
    if (!s->base_text)
        return fail_at(m, s, eb->line, "[sweep] base = %s: cannot read '%s': %s", eb->value,
                       s->base, strerror(errno));
    if (cp_ini_read_file(s->base, &s->base_ini, &m2) != CP_OK)
        return fail_at(m, s, eb->line, "[sweep] base: %s", m2.text);
    const cp_ini_entry *e;
    if ((e = find_entry(s, isweep, "title"))) s->title = sw_strdup(e->value);
    if ((e = find_entry(s, isweep, "output"))) s->output = sw_strdup(e->value);
    if ((e = find_entry(s, isweep, "post"))) {
        s->post = sw_strdup(e->value);
        if (cp_ini_find_section(s->base_ini, "post", s->post) < 0) {
            const char *names[256];
            int nn = 0;
            for (int i = 0; i < s->base_ini->n_sections && nn < 256; i++)
                if (strcmp(s->base_ini->sections[i].type, "post") == 0)
                    names[nn++] = s->base_ini->sections[i].name;
            const char *near = cp_nearest_word(s->post, names, nn);
            sbuf b = {0};
            for (int i = 0; i < nn; i++) sb_add(&b, "%s%s", i ? ", " : "", names[i]);
            cp_status st = fail_at(m, s, e->line, "[sweep] post = %s: the base scenario %s has "
                                   "no [post %s]%s%s%s (its posts: %s)", s->post, s->base, s->post,
                                   near ? "; did you mean '" : "", near ? near : "",
                                   near ? "'?" : "", b.s ? b.s : "none");
            free(b.s);
            return st;
        }
    }
    return CP_OK;
}

/* the lists of [sites] */
typedef struct {
    int *n1, *n2, nn1, nn2, (*ex)[2], nex;
    const char *where;
    int where_line;
} site_lists;

/* one key of [sites] */
static cp_status parse_site_key(cp_sweep *s, cp_ini_entry *q, site_lists *L, cp_msg *m)
{
    cp_status st = CP_OK;
    int *nn1 = &L->nn1, *nn2 = &L->nn2;
    if (strcmp(q->key, "n1") == 0 || strcmp(q->key, "n2") == 0) {
        int **dst = q->key[1] == '1' ? &L->n1 : &L->n2, *cnt = q->key[1] == '1' ? nn1 : nn2;
        free(*dst);
        if (parse_ints(q->value, dst, cnt) != 0)
            st = fail_at(m, s, q->line, "[sites] %s = %s: write a range 'a..b' or a list "
                         "'a, b, c' of whole numbers in [-1000, 1000]", q->key, q->value);
    } else if (strcmp(q->key, "exclude") == 0) {
        char *t = sw_strdup(q->value), *save = NULL;
        for (char *tok = strtok_r(t, ",", &save); tok && st == CP_OK;
             tok = strtok_r(NULL, ",", &save)) {
            int a, b;
            char extra;
            if (sscanf(tok, " %d %d %c", &a, &b, &extra) != 2) {
                st = fail_at(m, s, q->line, "[sites] exclude = %s: write pairs 'n1 n2' "
                             "separated by commas, e.g. '0 0, 4 4'", q->value);
                break;
            }
            int (*p)[2] = realloc(L->ex, (size_t)(L->nex + 1) * sizeof *p);
            if (!p) { st = cp_fail(m, CP_ERR_NOMEM, "out of memory"); break; }
            L->ex = p;
            L->ex[L->nex][0] = a;
            L->ex[L->nex][1] = b;
            L->nex++;
        }
        free(t);
    } else if (strcmp(q->key, "where") == 0) {
        static const char *const W[] = {"all", "n1>n2", "n1<n2", "n1>=n2", "n1<=n2"};
        int ok = 0;
        for (int k = 0; k < NELEM(W); k++) ok |= strcmp(q->value, W[k]) == 0;
        if (!ok)
            st = fail_at(m, s, q->line, "[sites] where = %s: use all, n1>n2, n1<n2, "
                         "n1>=n2 or n1<=n2 (no spaces)", q->value);
        L->where = q->value;
        L->where_line = q->line;
    } else if (strcmp(q->key, "origin") == 0) {
        if (strcmp(q->value, "centre") != 0 && strcmp(q->value, "center") != 0)
            s->origin = sw_strdup(q->value);
    } else if (strcmp(q->key, "spacing") == 0) {
        cp_msg mu;
        if (cp_units_parse(q->value, CP_Q_LENGTH, &s->spacing, &mu) != CP_OK ||
            !(s->spacing > 0))
            st = fail_at(m, s, q->line, "[sites] spacing = %s: %s", q->value,
                         s->spacing > 0 || mu.text[0] == 0 ? "must be a length > 0 "
                         "(e.g. '0.4444 mm')" : mu.text);
    } else if (strcmp(q->key, "divisions") == 0) {
        char *end;
        long d = strtol(q->value, &end, 10);
        if (*end || d < 1 || d > 10000)
            st = fail_at(m, s, q->line, "[sites] divisions = %s: a whole number >= 1 "
                         "(spacing = chamber side / divisions; the paper's 9)", q->value);
        s->divisions = (int)d;
    } else {
        const char *near = cp_nearest_word(q->key, SITE_KEYS, NELEM(SITE_KEYS));
        st = fail_at(m, s, q->line, "[sites] unknown key '%s'%s%s%s (keys: n1, n2, "
                     "exclude, where, origin, spacing, divisions)", q->key,
                     near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "");
    }
    return st;
}

/* the sites n1 x n2 that exclude and where leave, each once */
static cp_status expand_sites(cp_sweep *s, const site_lists *L, cp_msg *m)
{
    cp_status st = CP_OK;
    const int *n1 = L->n1, *n2 = L->n2, nn1 = L->nn1, nn2 = L->nn2, nex = L->nex;
    int(*ex)[2] = L->ex;
    const char *where = L->where;
    for (int a = 0; st == CP_OK && a < nn1; a++)
        for (int b = 0; b < nn2; b++) {
            int i1 = n1[a], i2 = n2[b], keep = 1;
            for (int k = 0; k < nex; k++) keep &= !(ex[k][0] == i1 && ex[k][1] == i2);
            if (!strcmp(where, "n1>n2")) keep &= i1 > i2;
            if (!strcmp(where, "n1<n2")) keep &= i1 < i2;
            if (!strcmp(where, "n1>=n2")) keep &= i1 >= i2;
            if (!strcmp(where, "n1<=n2")) keep &= i1 <= i2;
            for (int k = 0; k < s->nsites; k++)
                keep &= !(s->sites[k][0] == i1 && s->sites[k][1] == i2);
            if (!keep) continue;
            int (*p)[2] = realloc(s->sites, (size_t)(s->nsites + 1) * sizeof *p);
            if (!p) { st = cp_fail(m, CP_ERR_NOMEM, "out of memory"); break; }
            s->sites = p;
            s->sites[s->nsites][0] = i1;
            s->sites[s->nsites][1] = i2;
            s->nsites++;
        }
    return st;
}

/* [sites]: n1, n2, exclude, where, origin, spacing or divisions */
static cp_status parse_sites(cp_sweep *s, int isites, cp_msg *m)
{
    s->has_sites = 1;
    s->site_line = s->ini->sections[isites].line;
    if (!s->post)
        return fail_at(m, s, s->site_line, "[sites] moves a post: name it in [sweep] "
                       "(post = passive)");
    s->divisions = 9;
    site_lists L = {.where = "all"};
    cp_status st = CP_OK;
    for (int i = 0; i < s->ini->n_entries && st == CP_OK; i++) {
        cp_ini_entry *q = &s->ini->entries[i];
        if (q->section != isites) continue;
        q->used = 1;
        st = parse_site_key(s, q, &L, m);
    }
    if (st == CP_OK && s->spacing > 0 && find_entry(s, isites, "divisions"))
        st = fail_at(m, s, find_entry(s, isites, "divisions")->line, "[sites]: give spacing "
                     "or divisions, not both");
    if (st == CP_OK && (!L.nn1 || !L.nn2))
        st = fail_at(m, s, s->site_line, "[sites] needs n1 and n2 (e.g. n1 = 0..4)");
    if (st == CP_OK) st = expand_sites(s, &L, m);
    free(L.n1);
    free(L.n2);
    free(L.ex);
    if (st != CP_OK) return st;
    if (s->nsites == 0)
        return fail_at(m, s, L.where_line ? L.where_line : s->site_line,
                       "[sites]: no site is left after exclude and where");
    return CP_OK;
}

/* [set], [vary], [panel NAME] */
static cp_status parse_lists(cp_sweep *s, cp_msg *m)
{
    for (int i = 0; i < s->ini->n_sections; i++) {
        const cp_ini_section *sec = &s->ini->sections[i];
        if (strcmp(sec->type, "set") == 0) {
            CP_TRY(parse_entries(s, i, &s->fixed, &s->nfixed, NULL, m));
        } else if (strcmp(sec->type, "panel") == 0) {
            sw_panel *p = realloc(s->panels, (size_t)(s->npanels + 1) * sizeof *p);
            if (!p) return cp_fail(m, CP_ERR_NOMEM, "out of memory");
            s->panels = p;
            sw_panel *q = &p[s->npanels++];
            memset(q, 0, sizeof *q);
            q->name = sw_strdup(sec->name);
            q->line = sec->line;
            const cp_ini_entry *t = find_entry(s, i, "title");
            q->title = sw_strdup(t ? t->value : sec->name);
            CP_TRY(parse_entries(s, i, &q->e, &q->ne, "title", m));
        } else if (strcmp(sec->type, "vary") == 0) {
            for (int k = 0; k < s->ini->n_entries; k++) {
                cp_ini_entry *e2 = &s->ini->entries[k];
                if (e2->section != i) continue;
                sw_vary *p = realloc(s->vary, (size_t)(s->nvary + 1) * sizeof *p);
                if (!p) return cp_fail(m, CP_ERR_NOMEM, "out of memory");
                s->vary = p;
                sw_vary *v = &p[s->nvary++];
                memset(v, 0, sizeof *v);
                v->target = sw_strdup(e2->key);
                v->line = e2->line;
                /* split at '|' by hand: strtok would skip empty values */
                char *t = sw_strdup(e2->value);
                for (char *tok = t, *bar; tok; tok = bar ? bar + 1 : NULL) {
                    bar = strchr(tok, '|');
                    if (bar) *bar = 0;
                    char **pv = realloc(v->v, (size_t)(v->nv + 1) * sizeof *pv);
                    if (!pv) { free(t); return cp_fail(m, CP_ERR_NOMEM, "out of memory"); }
                    v->v = pv;
                    v->v[v->nv++] = sw_strdup(sw_trim(tok));
                }
                free(t);
                for (int k2 = 0; k2 < v->nv; k2++)
                    if (!v->v[k2][0])
                        return fail_at(m, s, v->line, "[vary] %s: value %d of '%s' is empty "
                                       "(values are separated by '|')", v->target, k2 + 1,
                                       e2->value);
                e2->used = 1;
            }
        }
    }
    for (int i = 0; i < s->npanels; i++)
        for (int j = 0; j < i; j++)
            if (strcmp(s->panels[i].name, s->panels[j].name) == 0)
                return fail_at(m, s, s->panels[i].line, "[panel %s] appears twice",
                               s->panels[i].name);
    return CP_OK;
}

static cp_status parse_file(cp_sweep *s, cp_msg *m)
{
    cp_msg m2;
    if (cp_ini_read_file(s->path, &s->ini, &m2) != CP_OK) {
        cp_fail(m, CP_ERR_PARAM, "%s", m2.text);
        return sw_file_exists(s->path) ? CP_ERR_PARAM : CP_ERR_IO;
    }
    s->text = sw_read_text(s->path);
    if (!s->text) return cp_fail(m, CP_ERR_IO, "cannot read '%s': %s", s->path, strerror(errno));
    int isweep = -1, isites = -1;
    CP_TRY(check_sections(s, &isweep, &isites, m));
    CP_TRY(parse_sweep_section(s, isweep, m));
    if (isites >= 0) CP_TRY(parse_sites(s, isites, m));
    return parse_lists(s, m);
}

/* The sweep entry behind the override that a scenario error names
 * ("override 'X': ..."): its line (0 if none) and "[section] key = value". */
static int blame(const cp_sweep *s, const char *text, char *desc, size_t n)
{
    desc[0] = 0;
    const char *p = strstr(text, "override '");
    if (!p) return 0;
    p += 10;
    const char *q = strstr(p, "': ");
    if (!q) return 0;
    char ov[640];
    snprintf(ov, sizeof ov, "%.*s", (int)(q - p), p);
    cp_msg dummy;
    int line = 0;
    strv t = {0};
    for (int i = 0; i < s->nfixed && !line; i++) {
        expand(s, s->fixed[i].target, s->fixed[i].value, 0, "", &t, &dummy);
        for (int k = 0; k < t.n && !line; k++)
            if (strcmp(t.v[k], ov) == 0) {
                line = s->fixed[i].line;
                snprintf(desc, n, "[set] %s = %s", s->fixed[i].target, s->fixed[i].value);
            }
        sv_free(&t);
    }
    for (int pn = 0; pn < s->npanels && !line; pn++)
        for (int i = 0; i < s->panels[pn].ne && !line; i++) {
            const sw_entry *e = &s->panels[pn].e[i];
            expand(s, e->target, e->value, 0, "", &t, &dummy);
            for (int k = 0; k < t.n && !line; k++)
                if (strcmp(t.v[k], ov) == 0) {
                    line = e->line;
                    snprintf(desc, n, "[panel %s] %s = %s", s->panels[pn].name, e->target, e->value);
                }
            sv_free(&t);
        }
    for (int v = 0; v < s->nvary && !line; v++)
        for (int j = 0; j < s->vary[v].nv && !line; j++) {
            expand(s, s->vary[v].target, s->vary[v].v[j], 0, "", &t, &dummy);
            for (int k = 0; k < t.n && !line; k++)
                if (strcmp(t.v[k], ov) == 0) {
                    line = s->vary[v].line;
                    snprintf(desc, n, "[vary] %s value %d '%s'", s->vary[v].target, j + 1,
                             s->vary[v].v[j]);
                }
            sv_free(&t);
        }
    if (!line && s->has_sites && s->post) {
        char px[CP_NAME_MAX + 16], py[CP_NAME_MAX + 16];
        snprintf(px, sizeof px, "post %s.x=", s->post);
        snprintf(py, sizeof py, "post %s.y=", s->post);
        if (!strncmp(ov, px, strlen(px)) || !strncmp(ov, py, strlen(py))) {
            line = s->site_line;
            snprintf(desc, n, "[sites] the site of post %s", s->post);
        }
    }
    return line;
}

/* Check the entries before the cases, so that a bad key or value is reported
 * at its own line: [set] as a whole, each panel as a whole (its entries may
 * only make sense together, e.g. length and bond), each [vary] value with
 * the [set] entries. */
static cp_status check_entries(cp_sweep *s, cp_msg *m)
{
    strv fixed = {0};
    cp_status st = CP_OK;
    cp_msg m2;
    char desc[640];
    for (int i = 0; i < s->nfixed && st == CP_OK; i++)
        st = expand(s, s->fixed[i].target, s->fixed[i].value, s->fixed[i].line, "[set]", &fixed, m);
    if (st == CP_OK && s->nfixed && try_scenario(s, &fixed, NULL, &m2) != CP_OK) {
        int line = blame(s, m2.text, desc, sizeof desc);
        st = line ? fail_at(m, s, line, "%s: %s", desc, m2.text)
                  : fail_at(m, s, s->fixed[0].line, "[set]: %s", m2.text);
    }
    for (int p = 0; p < s->npanels && st == CP_OK; p++) {
        strv o = {0};
        for (int k = 0; k < fixed.n; k++) sv_push(&o, sw_strdup(fixed.v[k]));
        char where[96];
        snprintf(where, sizeof where, "[panel %s]", s->panels[p].name);
        for (int i = 0; i < s->panels[p].ne && st == CP_OK; i++)
            st = expand(s, s->panels[p].e[i].target, s->panels[p].e[i].value,
                        s->panels[p].e[i].line, where, &o, m);
        if (st == CP_OK && try_scenario(s, &o, NULL, &m2) != CP_OK) {
            int line = blame(s, m2.text, desc, sizeof desc);
            st = line ? fail_at(m, s, line, "%s: %s", desc, m2.text)
                      : fail_at(m, s, s->panels[p].line, "[panel %s]: %s", s->panels[p].name,
                                m2.text);
        }
        sv_free(&o);
    }
    for (int v = 0; v < s->nvary && st == CP_OK; v++)
        for (int k = 0; k < s->vary[v].nv && st == CP_OK; k++) {
            strv o = {0};
            for (int j = 0; j < fixed.n; j++) sv_push(&o, sw_strdup(fixed.v[j]));
            st = expand(s, s->vary[v].target, s->vary[v].v[k], s->vary[v].line, "[vary]", &o, m);
            if (st == CP_OK && try_scenario(s, &o, NULL, &m2) != CP_OK)
                st = fail_at(m, s, s->vary[v].line, "[vary] %s: value %d '%s': %s",
                             s->vary[v].target, k + 1, s->vary[v].v[k], m2.text);
            sv_free(&o);
        }
    sv_free(&fixed);
    return st;
}

/* the last component of a target, for panel labels: "post *.kappa_b" -> kappa_b */
static const char *short_key(const char *target)
{
    const char *d = strrchr(target, '.');
    return d ? d + 1 : target;
}

/* case k's name and panel label; idx = its value of each [vary] list */
static void name_case(const cp_sweep *s, sw_case *k, int p, int comb, const int *idx)
{
    sbuf nm = {0}, pl = {0};
    if (s->npanels) {
        sb_add(&nm, "%s", s->panels[p].name);
        sb_add(&pl, "%s", s->panels[p].title);
    }
    if (s->nvary) {
        sb_add(&nm, "%sv%d", nm.n ? "_" : "", comb + 1);
        for (int v = 0; v < s->nvary && v < 64; v++)
            sb_add(&pl, "%s%s = %s", pl.n ? ", " : "", short_key(s->vary[v].target),
                   s->vary[v].v[idx[v]]);
    }
    if (k->has_site) sb_add(&nm, "%sn1=%d_n2=%d", nm.n ? "_" : "", k->n1, k->n2);
    if (!nm.n) sb_add(&nm, "case");
    snprintf(k->name, sizeof k->name, "%s", nm.s);
    snprintf(k->panel, sizeof k->panel, "%s", pl.s ? pl.s : "");
    free(nm.s);
    free(pl.s);
}

/* the moving post's anchor of case k: origin + (n1, n2) x spacing, as two overrides */
static cp_status site_overrides(const cp_sweep *s, sw_case *k, cp_msg *m)
{
    cp_msg m2;
    cp_scenario *sc = NULL;
    strv pre = {0};
    for (int i = 0; i < k->ovr.n; i++) sv_push(&pre, sw_strdup(k->ovr.v[i]));
    for (int i = 0; i < s->cli.n; i++) sv_push(&pre, sw_strdup(s->cli.v[i]));
    cp_status st = cp_scenario_load(s->base, (const char *const *)pre.v, pre.n, &sc, &m2);
    sv_free(&pre);
    if (st != CP_OK) return fail_at(m, s, 0, "case %s: %s", k->name, m2.text);
    double ox = sc->size[0] / 2, oy = sc->size[1] / 2;
    if (s->origin) {
        char *t = sw_strdup(s->origin), *comma = strchr(t, ',');
        cp_status a = CP_ERR_PARAM, b = CP_ERR_PARAM;
        if (comma) {
            *comma = 0;
            a = cp_units_parse_length(sw_trim(t), sc->dx, &ox, &m2);
            if (a == CP_OK) b = cp_units_parse_length(sw_trim(comma + 1), sc->dx, &oy, &m2);
        }
        free(t);
        if (a != CP_OK || b != CP_OK) {
            cp_scenario_destroy(&sc);
            return fail_at(m, s, find_entry(s, cp_ini_find_section(s->ini, "sites", ""),
                                            "origin")->line,
                           "[sites] origin = %s: write 'centre' or 'x, y' with "
                           "units (e.g. '2 mm, 2 mm')%s%s", s->origin,
                           comma ? ": " : "", comma ? m2.text : "");
        }
    }
    double dxs = s->spacing > 0 ? s->spacing : sc->size[0] / s->divisions;
    double dys = s->spacing > 0 ? s->spacing : sc->size[1] / s->divisions;
    double x = ox + k->n1 * dxs, y = oy + k->n2 * dys;
    cp_scenario_destroy(&sc);
    sv_push(&k->ovr, sw_printf("post %s.x=%.12g mm", s->post, x * 1e3));
    sv_push(&k->ovr, sw_printf("post %s.y=%.12g mm", s->post, y * 1e3));
    return CP_OK;
}

/* build case k's scenario (every check of a run), keep its posts, size and steps,
 * and its identity hash; an error names the sweep file's line that caused it */
static cp_status check_case(const cp_sweep *s, sw_case *k, cp_msg *m)
{
    cp_msg m2;
    cp_scenario *sc = NULL;
    if (try_scenario(s, &k->ovr, &sc, &m2) != CP_OK) {
        char desc[640];
        int line = blame(s, m2.text, desc, sizeof desc);
        if (line && k->has_site)
            return fail_at(m, s, line, "case %s (site n1 = %d, n2 = %d): %s: %s",
                           k->name, k->n1, k->n2, desc, m2.text);
        if (line) return fail_at(m, s, line, "case %s: %s: %s", k->name, desc, m2.text);
        if (s->has_sites)
            return fail_at(m, s, s->site_line, "case %s (site n1 = %d, n2 = %d): %s",
                           k->name, k->n1, k->n2, m2.text);
        return fail_at(m, s, 0, "case %s: %s", k->name, m2.text);
    }
    k->nposts = sc->n_posts;
    k->posts = calloc((size_t)sc->n_posts + 1, sizeof *k->posts);
    if (!k->posts) { cp_scenario_destroy(&sc); return cp_fail(m, CP_ERR_NOMEM, "out of memory"); }
    for (int q = 0; q < sc->n_posts; q++) {
        snprintf(k->posts[q].name, CP_NAME_MAX, "%s", sc->posts[q].name);
        k->posts[q].x = sc->posts[q].x;
        k->posts[q].y = sc->posts[q].y;
        if (sc->posts[q].enzyme >= 0)
            snprintf(k->posts[q].enzyme, CP_NAME_MAX, "%s", sc->enzymes[sc->posts[q].enzyme].name);
    }
    for (int a = 0; a < 3; a++) k->size[a] = sc->size[a];
    k->steps = sc->steps;
    k->cells = (double)sc->n[0] * sc->n[1] * sc->n[2];
    cp_scenario_destroy(&sc);
    /* the case's identity: base text and its overrides */
    sbuf h = {0};
    sb_add(&h, "%s\n; chemopost sweep case overrides:\n", s->base_text);
    for (int i = 0; i < k->ovr.n; i++) sb_add(&h, "; %s\n", k->ovr.v[i]);
    k->hash = cp_checkpoint_hash_text(h.s);
    free(h.s);
    return CP_OK;
}

/* case k = panel p x [vary] combination comb x site si: its overrides, in order
 * [set], panel, [vary], site, command line; then checked */
static cp_status make_case(const cp_sweep *s, sw_case *k, int p, int comb, int si, cp_msg *m)
{
    k->ipanel = p;
    int idx[64] = {0}, r = comb;
    for (int v = s->nvary - 1; v >= 0; v--) {
        idx[v < 64 ? v : 63] = r % s->vary[v].nv;
        r /= s->vary[v].nv;
    }
    if (s->has_sites) {
        k->has_site = 1;
        k->n1 = s->sites[si][0];
        k->n2 = s->sites[si][1];
    }
    name_case(s, k, p, comb, idx);
    cp_status st = CP_OK;
    for (int i = 0; i < s->nfixed && st == CP_OK; i++)
        st = expand(s, s->fixed[i].target, s->fixed[i].value, s->fixed[i].line, "[set]",
                    &k->ovr, m);
    if (s->npanels)
        for (int i = 0; i < s->panels[p].ne && st == CP_OK; i++)
            st = expand(s, s->panels[p].e[i].target, s->panels[p].e[i].value,
                        s->panels[p].e[i].line, "[panel]", &k->ovr, m);
    for (int v = 0; v < s->nvary && v < 64 && st == CP_OK; v++)
        st = expand(s, s->vary[v].target, s->vary[v].v[idx[v]], s->vary[v].line, "[vary]",
                    &k->ovr, m);
    if (st != CP_OK) return st;
    if (s->has_sites) CP_TRY(site_overrides(s, k, m));
    for (int i = 0; i < s->cli.n; i++) sv_push(&k->ovr, sw_strdup(s->cli.v[i]));
    return check_case(s, k, m);
}

static cp_status build_cases(cp_sweep *s, cp_msg *m)
{
    const int npan = s->npanels ? s->npanels : 1;
    int ncomb = 1;
    for (int v = 0; v < s->nvary; v++) {
        if (ncomb > 100000 / s->vary[v].nv)
            return fail_at(m, s, s->vary[v].line, "[vary]: more than 100000 combinations");
        ncomb *= s->vary[v].nv;
    }
    const int nsite = s->has_sites ? s->nsites : 1;
    const long total = (long)npan * ncomb * nsite;
    if (total > 100000) return fail_at(m, s, 0, "%ld cases: more than 100000", total);
    s->cases = calloc((size_t)total, sizeof *s->cases);
    if (!s->cases) return cp_fail(m, CP_ERR_NOMEM, "out of memory");
    s->ncases = (int)total;
    int c = 0;
    for (int p = 0; p < npan; p++)
        for (int comb = 0; comb < ncomb; comb++)
            for (int si = 0; si < nsite; si++, c++)
                CP_TRY(make_case(s, &s->cases[c], p, comb, si, m));
    for (int i = 0; i < s->ncases; i++)
        for (int j = 0; j < i; j++)
            if (strcmp(s->cases[i].name, s->cases[j].name) == 0)
                return fail_at(m, s, 0, "two cases are both called '%s'", s->cases[i].name);
    return CP_OK;
}

cp_status cp_sweep_load(const char *path, const char *const *sets, int n, cp_sweep **out,
                        cp_msg *msg)
{
    *out = NULL;
    cp_sweep *s = calloc(1, sizeof *s);
    if (!s) return cp_fail(msg, CP_ERR_NOMEM, "out of memory");
    s->path = sw_strdup(path);
    for (int i = 0; i < n; i++) sv_push(&s->cli, sw_strdup(sets[i]));
    cp_status st = parse_file(s, msg);
    if (st == CP_OK) {
        /* the command-line overrides on their own */
        cp_msg m2;
        if (s->cli.n && try_scenario(s, &s->cli, NULL, &m2) != CP_OK)
            st = cp_fail(msg, CP_ERR_PARAM, "--set: %s", m2.text);
    }
    if (st == CP_OK) st = check_entries(s, msg);
    if (st == CP_OK) st = build_cases(s, msg);
    if (st != CP_OK) {
        sweep_free(s);
        return st;
    }
    sbuf h = {0};
    sb_add(&h, "%s\n; base %s:\n%s\n; --set:\n", s->text, s->base, s->base_text);
    for (int i = 0; i < s->cli.n; i++) sb_add(&h, "; %s\n", s->cli.v[i]);
    s->hash = cp_checkpoint_hash_text(h.s);
    free(h.s);
    *out = s;
    return CP_OK;
}
