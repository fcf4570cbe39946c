/* sweep.c — chemopost sweep (see sweep.h and driver/README.md, "Sweeps").
 *
 * A sweep file names a base scenario and what to vary; every case is the base
 * with a list of overrides, run as a child process `chemopost run BASE --set
 * ... --output DIR/cases/NAME` of this same program. Separate processes
 * because (1) cases in parallel need them anyway (the run loop, its signal
 * flag and OpenMP's thread pool are per process), (2) a case that crashes or
 * runs out of memory cannot take the sweep down, (3) each case's stdout and
 * stderr go to its own log with no interleaving, and (4) the run's own
 * SIGINT/SIGTERM checkpointing is reused unchanged.
 */
#define _DEFAULT_SOURCE /* flock */
#include "sweep.h"

#include "clock.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>

#include "checkpoint.h"
#include "scenario.h"
#include "scenario_ini.h"
#include "sim.h"

#ifndef CP_VERSION_STRING
#define CP_VERSION_STRING "unknown"
#endif

enum { EXIT_BAD_INPUT = 1, EXIT_USAGE = 2, EXIT_CASES = 3, EXIT_IO = 4 };

#define PYTHON "/usr/bin/python3"
/* how long a new sweep waits for the runs of a killed one to checkpoint and exit */
#define LOCK_WAIT_S 60.0

/* ---- small helpers ----------------------------------------------------------- */
static char *xstrdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

static char *xprintf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static char *xprintf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0) return NULL;
    char *s = malloc((size_t)n + 1);
    if (!s) return NULL;
    va_start(ap, fmt);
    vsnprintf(s, (size_t)n + 1, fmt, ap);
    va_end(ap);
    return s;
}

/* growing string */
typedef struct {
    char *s;
    size_t n, cap;
} sbuf;

static void sb_add(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_add(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (k < 0) return;
    if (b->n + (size_t)k + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (cap < b->n + (size_t)k + 1) cap *= 2;
        char *p = realloc(b->s, cap);
        if (!p) return;
        b->s = p;
        b->cap = cap;
    }
    va_start(ap, fmt);
    vsnprintf(b->s + b->n, (size_t)k + 1, fmt, ap);
    va_end(ap);
    b->n += (size_t)k;
}

/* list of strings */
typedef struct {
    char **v;
    int n, cap;
} strv;

static int sv_push(strv *l, char *s)
{
    if (!s) return -1;
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 8;
        char **p = realloc(l->v, (size_t)cap * sizeof *p);
        if (!p) { free(s); return -1; }
        l->v = p;
        l->cap = cap;
    }
    l->v[l->n++] = s;
    return 0;
}

static void sv_free(strv *l)
{
    for (int i = 0; i < l->n; i++) free(l->v[i]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    sbuf b = {0};
    char buf[4096];
    size_t k;
    sb_add(&b, "%s", "");
    while ((k = fread(buf, 1, sizeof buf, f)) > 0) sb_add(&b, "%.*s", (int)k, buf);
    fclose(f);
    return b.s;
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n' || s[n - 1] == '\r'))
        s[--n] = 0;
    return s;
}



static int mkdir_p(const char *path)
{
    char *p = xstrdup(path);
    if (!p) return -1;
    for (char *q = p + 1; *q; q++) {
        if (*q != '/') continue;
        *q = 0;
        if (mkdir(p, 0777) != 0 && errno != EEXIST) { free(p); return -1; }
        *q = '/';
    }
    int rc = mkdir(p, 0777) != 0 && errno != EEXIST ? -1 : 0;
    free(p);
    return rc;
}

/* write text to path atomically: path.tmp, fsync, rename */
static int write_atomic(const char *path, const char *text)
{
    char *tmp = xprintf("%s.tmp", path);
    if (!tmp) return -1;
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    int rc = -1;
    if (fd >= 0) {
        size_t n = strlen(text), off = 0;
        while (off < n) {
            ssize_t w = write(fd, text + off, n - off);
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) break;
            off += (size_t)w;
        }
        if (off == n && fsync(fd) == 0) rc = 0;
        if (close(fd) != 0) rc = -1;
        if (rc == 0 && rename(tmp, path) != 0) rc = -1;
    }
    if (rc != 0) {
        int e = errno;
        unlink(tmp);
        errno = e;
    }
    free(tmp);
    return rc;
}

static int file_exists(const char *path) { return access(path, F_OK) == 0; }

/* ---- the sweep --------------------------------------------------------------- */
typedef struct {
    char *target; /* "post passive.kappa_b", "post *.kappa_b", "run.duration" */
    char *value;
    int line;
} sw_entry;

typedef struct {
    char *name, *title;
    sw_entry *e;
    int ne, line;
} sw_panel;

typedef struct {
    char *target;
    char **v;
    int nv, line;
} sw_vary;

typedef struct {
    char name[CP_NAME_MAX];
    double x, y;            /* anchor, m */
    char enzyme[CP_NAME_MAX]; /* "" = passive */
} sw_post;

/* the analysis of one passive post of a finished case */
typedef struct {
    int post; /* index into the case's posts */
    char label[32], rule[64];
    double f_mHz, df_mHz, peak_share, n_extrema, decay_ratio, amp_max, h_end, wall_gap_end;
    double tail[8]; /* the TAIL_KEYS attributes, in order */
} sw_result;

/* The further /analysis attributes the end-state rules read (driver/CLASSIFY.md),
 * kept as the last summary columns so that tests/analysis/analysis_reclassify
 * can re-judge a summary without the case files. */
static const char *const TAIL_KEYS[8] = {"drift_end", "n_swings", "t_onset_s", "amp_tail",
                                         "sustain", "growth_tail", "decay_cycle",
                                         "peak_share_window"};

typedef enum { CASE_NEW = 0, CASE_PARTIAL, CASE_RUNNING, CASE_DONE, CASE_FAILED, CASE_STOPPED } sw_state;

typedef struct {
    char name[200];
    char panel[400];
    int ipanel, n1, n2; /* n1 = n2 = INT_MIN-ish if no sites: has_site */
    int has_site;
    strv ovr; /* the overrides of this case, in order */
    uint64_t hash;
    sw_post *posts;
    int nposts;
    double size[3];
    long steps;
    double cells;
    /* state */
    sw_state state;
    int attempts, restarted;
    pid_t pid;
    double t_start, wall_s;
    char reason[640];
    sw_result *res;
    int nres;
} sw_case;

struct cp_sweep {
    char *path, *text, *base, *base_text, *post, *title, *output;
    cp_ini *ini, *base_ini;
    int has_sites, nsites, (*sites)[2];
    int site_line;
    int divisions;
    double spacing; /* m; 0 = Lx / divisions */
    char *origin;   /* NULL = centre */
    sw_entry *fixed;
    int nfixed;
    sw_panel *panels;
    int npanels;
    sw_vary *vary;
    int nvary;
    strv cli;
    sw_case *cases;
    int ncases;
    uint64_t hash;
};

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
    char *t = xstrdup(text), *save = NULL;
    if (!t) return -1;
    int cap = 0;
    for (char *tok = strtok_r(t, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        tok = trim(tok);
        char *end;
        long a = strtol(tok, &end, 10), b = a;
        if (end == tok) goto bad;
        end = trim(end);
        if (strncmp(end, "..", 2) == 0) {
            char *e2;
            b = strtol(end + 2, &e2, 10);
            if (e2 == end + 2 || *trim(e2)) goto bad;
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
    char *h = trim(head);
    char *sp = strchr(h, ' ');
    if (sp) {
        *sp = 0;
        snprintf(name, n, "%s", trim(sp + 1));
    } else {
        name[0] = 0;
    }
    snprintf(type, n, "%s", h);
    snprintf(key, n, "%s", dot + 1);
    trim(key);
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
        if (sv_push(out, xprintf("%s=%s", target, value)) != 0)
            return cp_fail(m, CP_ERR_NOMEM, "out of memory");
        return CP_OK;
    }
    int found = 0;
    for (int i = 0; i < s->base_ini->n_sections; i++) {
        const cp_ini_section *sec = &s->base_ini->sections[i];
        if (strcmp(sec->type, type) != 0 || !sec->name[0]) continue;
        if (sv_push(out, xprintf("%s %s.%s=%s", type, sec->name, key, value)) != 0)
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
        p[*n].target = xstrdup(e->key);
        p[*n].value = xstrdup(e->value);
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
static cp_status parse_file(cp_sweep *s, cp_msg *m)
{
    cp_msg m2;
    if (cp_ini_read_file(s->path, &s->ini, &m2) != CP_OK) {
        cp_fail(m, CP_ERR_PARAM, "%s", m2.text);
        return file_exists(s->path) ? CP_ERR_PARAM : CP_ERR_IO;
    }
    s->text = read_text(s->path);
    if (!s->text) return cp_fail(m, CP_ERR_IO, "cannot read '%s': %s", s->path, strerror(errno));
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
    if (isweep < 0) return fail_at(m, s, 0, "no [sweep] section (it names the base scenario: "
                                   "[sweep] base = ../default.ini)");
    /* [sweep] */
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
        s->base = xstrdup(eb->value);
    } else {
        const char *slash = strrchr(s->path, '/');
        s->base = slash ? xprintf("%.*s/%s", (int)(slash - s->path), s->path, eb->value)
                        : xstrdup(eb->value);
    }
    s->base_text = read_text(s->base);
    if (!s->base_text)
        return fail_at(m, s, eb->line, "[sweep] base = %s: cannot read '%s': %s", eb->value,
                       s->base, strerror(errno));
    if (cp_ini_read_file(s->base, &s->base_ini, &m2) != CP_OK)
        return fail_at(m, s, eb->line, "[sweep] base: %s", m2.text);
    const cp_ini_entry *e;
    if ((e = find_entry(s, isweep, "title"))) s->title = xstrdup(e->value);
    if ((e = find_entry(s, isweep, "output"))) s->output = xstrdup(e->value);
    if ((e = find_entry(s, isweep, "post"))) {
        s->post = xstrdup(e->value);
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
    /* [sites] */
    if (isites >= 0) {
        s->has_sites = 1;
        s->site_line = s->ini->sections[isites].line;
        if (!s->post)
            return fail_at(m, s, s->site_line, "[sites] moves a post: name it in [sweep] "
                           "(post = passive)");
        s->divisions = 9;
        int *n1 = NULL, *n2 = NULL, nn1 = 0, nn2 = 0, (*ex)[2] = NULL, nex = 0;
        const char *where = "all";
        int where_line = 0;
        cp_status st = CP_OK;
        for (int i = 0; i < s->ini->n_entries && st == CP_OK; i++) {
            cp_ini_entry *q = &s->ini->entries[i];
            if (q->section != isites) continue;
            q->used = 1;
            if (strcmp(q->key, "n1") == 0 || strcmp(q->key, "n2") == 0) {
                int **dst = q->key[1] == '1' ? &n1 : &n2, *cnt = q->key[1] == '1' ? &nn1 : &nn2;
                free(*dst);
                if (parse_ints(q->value, dst, cnt) != 0)
                    st = fail_at(m, s, q->line, "[sites] %s = %s: write a range 'a..b' or a list "
                                 "'a, b, c' of whole numbers in [-1000, 1000]", q->key, q->value);
            } else if (strcmp(q->key, "exclude") == 0) {
                char *t = xstrdup(q->value), *save = NULL;
                for (char *tok = strtok_r(t, ",", &save); tok && st == CP_OK;
                     tok = strtok_r(NULL, ",", &save)) {
                    int a, b;
                    char extra;
                    if (sscanf(tok, " %d %d %c", &a, &b, &extra) != 2) {
                        st = fail_at(m, s, q->line, "[sites] exclude = %s: write pairs 'n1 n2' "
                                     "separated by commas, e.g. '0 0, 4 4'", q->value);
                        break;
                    }
                    int (*p)[2] = realloc(ex, (size_t)(nex + 1) * sizeof *p);
                    if (!p) { st = cp_fail(m, CP_ERR_NOMEM, "out of memory"); break; }
                    ex = p;
                    ex[nex][0] = a;
                    ex[nex][1] = b;
                    nex++;
                }
                free(t);
            } else if (strcmp(q->key, "where") == 0) {
                static const char *const W[] = {"all", "n1>n2", "n1<n2", "n1>=n2", "n1<=n2"};
                int ok = 0;
                for (int k = 0; k < NELEM(W); k++) ok |= strcmp(q->value, W[k]) == 0;
                if (!ok)
                    st = fail_at(m, s, q->line, "[sites] where = %s: use all, n1>n2, n1<n2, "
                                 "n1>=n2 or n1<=n2 (no spaces)", q->value);
                where = q->value;
                where_line = q->line;
            } else if (strcmp(q->key, "origin") == 0) {
                if (strcmp(q->value, "centre") != 0 && strcmp(q->value, "center") != 0)
                    s->origin = xstrdup(q->value);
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
        }
        if (st == CP_OK && s->spacing > 0 && find_entry(s, isites, "divisions"))
            st = fail_at(m, s, find_entry(s, isites, "divisions")->line, "[sites]: give spacing "
                         "or divisions, not both");
        if (st == CP_OK && (!nn1 || !nn2))
            st = fail_at(m, s, s->site_line, "[sites] needs n1 and n2 (e.g. n1 = 0..4)");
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
        free(n1);
        free(n2);
        free(ex);
        if (st != CP_OK) return st;
        if (s->nsites == 0)
            return fail_at(m, s, where_line ? where_line : s->site_line,
                           "[sites]: no site is left after exclude and where");
    }
    /* [set], [vary], [panel NAME] */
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
            q->name = xstrdup(sec->name);
            q->line = sec->line;
            const cp_ini_entry *t = find_entry(s, i, "title");
            q->title = xstrdup(t ? t->value : sec->name);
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
                v->target = xstrdup(e2->key);
                v->line = e2->line;
                /* split at '|' by hand: strtok would skip empty values */
                char *t = xstrdup(e2->value);
                for (char *tok = t, *bar; tok; tok = bar ? bar + 1 : NULL) {
                    bar = strchr(tok, '|');
                    if (bar) *bar = 0;
                    char **pv = realloc(v->v, (size_t)(v->nv + 1) * sizeof *pv);
                    if (!pv) { free(t); return cp_fail(m, CP_ERR_NOMEM, "out of memory"); }
                    v->v = pv;
                    v->v[v->nv++] = xstrdup(trim(tok));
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
        for (int k = 0; k < fixed.n; k++) sv_push(&o, xstrdup(fixed.v[k]));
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
            for (int j = 0; j < fixed.n; j++) sv_push(&o, xstrdup(fixed.v[j]));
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
    cp_msg m2;
    int c = 0;
    for (int p = 0; p < npan; p++)
        for (int comb = 0; comb < ncomb; comb++)
            for (int si = 0; si < nsite; si++, c++) {
                sw_case *k = &s->cases[c];
                k->ipanel = p;
                /* name and panel label */
                sbuf nm = {0}, pl = {0};
                if (s->npanels) {
                    sb_add(&nm, "%s", s->panels[p].name);
                    sb_add(&pl, "%s", s->panels[p].title);
                }
                int idx[64] = {0}, r = comb;
                for (int v = s->nvary - 1; v >= 0; v--) {
                    idx[v < 64 ? v : 63] = r % s->vary[v].nv;
                    r /= s->vary[v].nv;
                }
                if (s->nvary) {
                    sb_add(&nm, "%sv%d", nm.n ? "_" : "", comb + 1);
                    for (int v = 0; v < s->nvary && v < 64; v++)
                        sb_add(&pl, "%s%s = %s", pl.n ? ", " : "", short_key(s->vary[v].target),
                               s->vary[v].v[idx[v]]);
                }
                if (s->has_sites) {
                    k->has_site = 1;
                    k->n1 = s->sites[si][0];
                    k->n2 = s->sites[si][1];
                    sb_add(&nm, "%sn1=%d_n2=%d", nm.n ? "_" : "", k->n1, k->n2);
                }
                if (!nm.n) sb_add(&nm, "case");
                snprintf(k->name, sizeof k->name, "%s", nm.s);
                snprintf(k->panel, sizeof k->panel, "%s", pl.s ? pl.s : "");
                free(nm.s);
                free(pl.s);
                /* overrides: [set], panel, vary, (site), command line */
                cp_status st = CP_OK;
                for (int i = 0; i < s->nfixed && st == CP_OK; i++)
                    st = expand(s, s->fixed[i].target, s->fixed[i].value, s->fixed[i].line,
                                "[set]", &k->ovr, m);
                if (s->npanels)
                    for (int i = 0; i < s->panels[p].ne && st == CP_OK; i++)
                        st = expand(s, s->panels[p].e[i].target, s->panels[p].e[i].value,
                                    s->panels[p].e[i].line, "[panel]", &k->ovr, m);
                for (int v = 0; v < s->nvary && v < 64 && st == CP_OK; v++)
                    st = expand(s, s->vary[v].target, s->vary[v].v[idx[v]], s->vary[v].line,
                                "[vary]", &k->ovr, m);
                if (st != CP_OK) return st;
                cp_scenario *sc = NULL;
                if (s->has_sites) {
                    strv pre = {0};
                    for (int i = 0; i < k->ovr.n; i++) sv_push(&pre, xstrdup(k->ovr.v[i]));
                    for (int i = 0; i < s->cli.n; i++) sv_push(&pre, xstrdup(s->cli.v[i]));
                    st = cp_scenario_load(s->base, (const char *const *)pre.v, pre.n, &sc, &m2);
                    sv_free(&pre);
                    if (st != CP_OK)
                        return fail_at(m, s, 0, "case %s: %s", k->name, m2.text);
                    double ox = sc->size[0] / 2, oy = sc->size[1] / 2;
                    if (s->origin) {
                        char *t = xstrdup(s->origin), *comma = strchr(t, ',');
                        cp_status a = CP_ERR_PARAM, b = CP_ERR_PARAM;
                        if (comma) {
                            *comma = 0;
                            a = cp_units_parse_length(trim(t), sc->dx, &ox, &m2);
                            if (a == CP_OK) b = cp_units_parse_length(trim(comma + 1), sc->dx, &oy, &m2);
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
                    sv_push(&k->ovr, xprintf("post %s.x=%.12g mm", s->post, x * 1e3));
                    sv_push(&k->ovr, xprintf("post %s.y=%.12g mm", s->post, y * 1e3));
                }
                for (int i = 0; i < s->cli.n; i++) sv_push(&k->ovr, xstrdup(s->cli.v[i]));
                if (try_scenario(s, &k->ovr, &sc, &m2) != CP_OK) {
                    char desc[640];
                    int line = blame(s, m2.text, desc, sizeof desc);
                    if (line && k->has_site)
                        return fail_at(m, s, line, "case %s (site n1 = %d, n2 = %d): %s: %s",
                                       k->name, k->n1, k->n2, desc, m2.text);
                    if (line)
                        return fail_at(m, s, line, "case %s: %s: %s", k->name, desc, m2.text);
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
                        snprintf(k->posts[q].enzyme, CP_NAME_MAX, "%s",
                                 sc->enzymes[sc->posts[q].enzyme].name);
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
            }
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
    s->path = xstrdup(path);
    for (int i = 0; i < n; i++) sv_push(&s->cli, xstrdup(sets[i]));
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

/* ---- the output folder ------------------------------------------------------- */
typedef struct {
    cp_sweep *s;
    char *dir, *cases_dir, *exe;
    int jobs, threads, no_plot, dry_run, allow_changed, retry_failed;
} sw_run;

static char *case_path(const sw_run *r, const sw_case *k, const char *ext)
{
    return xprintf("%s/%s%s", r->cases_dir, k->name, ext);
}

/* first line "hash HEX" of a marker file, or 0 */
static uint64_t marker_hash(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char line[256];
    unsigned long long h = 0;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "hash %llx", &h) == 1) break;
    fclose(f);
    return (uint64_t)h;
}

static void marker_reason(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    buf[0] = 0;
    if (!f) return;
    char line[512];
    while (fgets(line, sizeof line, f))
        if (strncmp(line, "reason ", 7) == 0) {
            snprintf(buf, n, "%s", trim(line + 7));
            break;
        }
    fclose(f);
}

/* ---- results: /analysis/NAME of a case's run file ------------------------------ */
static int attr_str(hid_t g, const char *name, char *buf, size_t n)
{
    buf[0] = 0;
    if (H5Aexists(g, name) <= 0) return -1;
    hid_t a = H5Aopen(g, name, H5P_DEFAULT);
    if (a < 0) return -1;
    hid_t t = H5Aget_type(a);
    int rc = -1;
    if (H5Tget_class(t) == H5T_STRING) {
        if (H5Tis_variable_str(t) > 0) {
            char *v = NULL;
            hid_t mt = H5Tcopy(H5T_C_S1);
            H5Tset_size(mt, H5T_VARIABLE);
            H5Tset_cset(mt, H5Tget_cset(t)); /* HDF5 does not convert ASCII <-> UTF-8 */
            if (H5Aread(a, mt, &v) >= 0 && v) {
                snprintf(buf, n, "%s", v);
                rc = 0;
            }
            if (v) H5free_memory(v);
            H5Tclose(mt);
        } else {
            size_t sz = H5Tget_size(t);
            char *v = calloc(sz + 1, 1);
            if (v && H5Aread(a, t, v) >= 0) {
                snprintf(buf, n, "%s", v);
                rc = 0;
            }
            free(v);
        }
    }
    H5Tclose(t);
    H5Aclose(a);
    return rc;
}

static double attr_f64(hid_t g, const char *name)
{
    double v = NAN;
    if (H5Aexists(g, name) <= 0) return NAN;
    hid_t a = H5Aopen(g, name, H5P_DEFAULT);
    if (a < 0) return NAN;
    if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) v = NAN;
    H5Aclose(a);
    return v;
}

/* Read the analysis of every passive post of case k; 0 if all are there. */
static int read_results(const sw_run *r, sw_case *k, char *why, size_t nwhy)
{
    free(k->res);
    k->res = NULL;
    k->nres = 0;
    char *path = case_path(r, k, ".h5");
    H5E_auto2_t func;
    void *data;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    int rc = 0;
    if (f < 0) {
        snprintf(why, nwhy, "cannot open %s as HDF5", path);
        rc = -1;
    }
    k->res = calloc((size_t)k->nposts + 1, sizeof *k->res);
    for (int q = 0; rc == 0 && q < k->nposts; q++) {
        if (k->posts[q].enzyme[0]) continue;
        char gp[CP_NAME_MAX + 16];
        snprintf(gp, sizeof gp, "analysis/%s", k->posts[q].name);
        hid_t g = H5Lexists(f, "analysis", H5P_DEFAULT) > 0 &&
                  H5Lexists(f, gp, H5P_DEFAULT) > 0 ? H5Gopen2(f, gp, H5P_DEFAULT) : -1;
        sw_result *x = &k->res[k->nres];
        memset(x, 0, sizeof *x);
        x->post = q;
        if (g < 0 || attr_str(g, "label", x->label, sizeof x->label) != 0) {
            snprintf(why, nwhy, "%s has no /%s label (the run did not reach its analysis)", path, gp);
            rc = -1;
            if (g >= 0) H5Gclose(g);
            break;
        }
        attr_str(g, "rule", x->rule, sizeof x->rule);
        x->f_mHz = attr_f64(g, "f_mHz");
        x->df_mHz = attr_f64(g, "resolution_mHz");
        x->peak_share = attr_f64(g, "peak_share");
        x->n_extrema = attr_f64(g, "n_extrema");
        x->decay_ratio = attr_f64(g, "decay_ratio");
        x->amp_max = attr_f64(g, "amp_max");
        x->h_end = attr_f64(g, "h_end");
        x->wall_gap_end = attr_f64(g, "wall_gap_end");
        for (int i = 0; i < 8; i++) x->tail[i] = attr_f64(g, TAIL_KEYS[i]);
        H5Gclose(g);
        k->nres++;
    }
    if (f >= 0) H5Fclose(f);
    H5Eset_auto2(H5E_DEFAULT, func, data);
    free(path);
    return rc;
}

/* ---- the summary: CSV and HDF5, rewritten atomically ----------------------------- */
#define NCOLS 28
static const char *const COLS[NCOLS] = {
    "case", "x", "y", "label", "frequency_mHz", "unit", "panel", "df_mHz", "rule", "post",
    "file", "status", "n1", "n2", "peak_share", "n_extrema", "decay_ratio", "amp_max", "h_end",
    "wall_gap_end", /* then TAIL_KEYS */ "drift_end", "n_swings", "t_onset_s", "amp_tail",
    "sustain", "growth_tail", "decay_cycle", "peak_share_window"};
/* 1 = numeric column */
static const int NUMERIC[NCOLS] = {0, 1, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1,
                                   1, 1, 1, 1, 1, 1, 1, 1};

typedef struct {
    char *v[NCOLS]; /* as text */
    double d[NCOLS];
} sw_row;

static void num_text(char *buf, size_t n, double v)
{
    if (isfinite(v)) snprintf(buf, n, "%.6g", v);
    else if (isinf(v)) snprintf(buf, n, "%s", v > 0 ? "inf" : "-inf");
    else buf[0] = 0;
}

static void row_set(sw_row *w, int c, const char *text) { w->v[c] = xstrdup(text ? text : ""); }
static void row_num(sw_row *w, int c, double v)
{
    char b[40];
    num_text(b, sizeof b, v);
    w->v[c] = xstrdup(b);
    w->d[c] = v;
}

static int build_rows(const sw_run *r, sw_row **out)
{
    const cp_sweep *s = r->s;
    int cap = 16, n = 0;
    sw_row *rows = calloc((size_t)cap, sizeof *rows);
    const int npan = s->npanels ? s->npanels : 1;
#define NEWROW()                                                                  \
    do {                                                                          \
        if (n == cap) {                                                           \
            cap *= 2;                                                             \
            sw_row *p_ = realloc(rows, (size_t)cap * sizeof *rows);               \
            if (!p_) return n;                                                    \
            rows = p_;                                                            \
        }                                                                         \
        memset(&rows[n], 0, sizeof rows[n]);                                      \
        for (int c_ = 0; c_ < NCOLS; c_++) rows[n].d[c_] = NAN;                   \
    } while (0)
    for (int p = 0; p < npan; p++) {
        /* active posts of the panel, once each, from its first case */
        const sw_case *first = NULL;
        for (int c = 0; c < s->ncases && !first; c++)
            if (s->cases[c].ipanel == p) first = &s->cases[c];
        for (int q = 0; first && q < first->nposts; q++) {
            const sw_post *pp = &first->posts[q];
            if (!pp->enzyme[0]) continue;
            NEWROW();
            char nm[CP_NAME_MAX + 16];
            snprintf(nm, sizeof nm, "active %s", pp->name);
            row_set(&rows[n], 0, nm);
            row_num(&rows[n], 1, pp->x * 1e3);
            row_num(&rows[n], 2, pp->y * 1e3);
            row_set(&rows[n], 3, pp->enzyme);
            row_num(&rows[n], 4, NAN);
            row_set(&rows[n], 5, "mm");
            row_set(&rows[n], 6, first->panel);
            row_num(&rows[n], 7, NAN);
            row_set(&rows[n], 8, "");
            row_set(&rows[n], 9, pp->name);
            row_set(&rows[n], 10, "");
            row_set(&rows[n], 11, "active");
            row_num(&rows[n], 12, NAN);
            row_num(&rows[n], 13, NAN);
            for (int c = 14; c < NCOLS; c++) row_num(&rows[n], c, NAN);
            n++;
        }
        for (int c = 0; c < s->ncases; c++) {
            const sw_case *k = &s->cases[c];
            if (k->ipanel != p || (k->state != CASE_DONE && k->state != CASE_FAILED)) continue;
            char file[256];
            snprintf(file, sizeof file, "cases/%s.h5", k->name);
            for (int q = 0; q < k->nposts; q++) {
                if (k->posts[q].enzyme[0]) continue;
                const sw_result *x = NULL;
                for (int i = 0; k->state == CASE_DONE && i < k->nres; i++)
                    if (k->res[i].post == q) x = &k->res[i];
                NEWROW();
                sw_row *w = &rows[n];
                row_set(w, 0, k->name);
                row_num(w, 1, k->posts[q].x * 1e3);
                row_num(w, 2, k->posts[q].y * 1e3);
                row_set(w, 3, x ? x->label : "none");
                row_num(w, 4, x ? x->f_mHz : NAN);
                row_set(w, 5, "mm");
                row_set(w, 6, k->panel);
                row_num(w, 7, x ? x->df_mHz : NAN);
                row_set(w, 8, x ? x->rule : k->reason);
                row_set(w, 9, k->posts[q].name);
                row_set(w, 10, file);
                row_set(w, 11, k->state == CASE_DONE ? "done" : "failed");
                row_num(w, 12, k->has_site ? k->n1 : NAN);
                row_num(w, 13, k->has_site ? k->n2 : NAN);
                row_num(w, 14, x ? x->peak_share : NAN);
                row_num(w, 15, x ? x->n_extrema : NAN);
                row_num(w, 16, x ? x->decay_ratio : NAN);
                row_num(w, 17, x ? x->amp_max : NAN);
                row_num(w, 18, x ? x->h_end : NAN);
                row_num(w, 19, x ? x->wall_gap_end : NAN);
                for (int i = 0; i < 8; i++) row_num(w, 20 + i, x ? x->tail[i] : NAN);
                n++;
            }
        }
    }
#undef NEWROW
    *out = rows;
    return n;
}

static void csv_field(sbuf *b, const char *v)
{
    if (strpbrk(v, ",\"\n")) {
        sb_add(b, "\"");
        for (const char *c = v; *c; c++) sb_add(b, *c == '"' ? "\"\"" : "%c", *c);
        sb_add(b, "\"");
    } else {
        sb_add(b, "%s", v);
    }
}

static int write_h5(const sw_run *r, const char *path, sw_row *rows, int n)
{
    char *tmp = xprintf("%s.tmp", path);
    hid_t f = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    int rc = f < 0 ? -1 : 0;
    hsize_t dim = (hsize_t)n;
    hid_t sp = H5Screate_simple(1, &dim, NULL);
    hid_t st = H5Tcopy(H5T_C_S1);
    H5Tset_size(st, H5T_VARIABLE);
    H5Tset_cset(st, H5T_CSET_UTF8);
    hid_t g = rc == 0 ? H5Gcreate2(f, "summary", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) : -1;
    if (g < 0) rc = -1;
    const char **sv = calloc((size_t)n + 1, sizeof *sv);
    double *dv = calloc((size_t)n + 1, sizeof *dv);
    for (int c = 0; rc == 0 && c < NCOLS; c++) {
        hid_t d;
        if (NUMERIC[c]) {
            for (int i = 0; i < n; i++) dv[i] = rows[i].d[c];
            d = H5Dcreate2(g, COLS[c], H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            if (d < 0 || (n && H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, dv) < 0))
                rc = -1;
        } else {
            for (int i = 0; i < n; i++) sv[i] = rows[i].v[c];
            d = H5Dcreate2(g, COLS[c], st, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            if (d < 0 || (n && H5Dwrite(d, st, H5S_ALL, H5S_ALL, H5P_DEFAULT, sv) < 0)) rc = -1;
        }
        if (d >= 0) H5Dclose(d);
    }
    /* attributes: where the table came from */
    struct { const char *k, *v; } attrs[6];
    char hash[32];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)r->s->hash);
    sbuf cols = {0};
    for (int c = 0; c < NCOLS; c++) sb_add(&cols, "%s%s", c ? "," : "", COLS[c]);
    attrs[0].k = "sweep_file"; attrs[0].v = r->s->path;
    attrs[1].k = "base"; attrs[1].v = r->s->base;
    attrs[2].k = "sweep_hash"; attrs[2].v = hash;
    attrs[3].k = "columns"; attrs[3].v = cols.s;
    attrs[4].k = "unit"; attrs[4].v = "x, y in mm; frequency_mHz, df_mHz in mHz; amp_max, "
                                      "h_end, wall_gap_end as in driver/CLASSIFY.md";
    attrs[5].k = "chemopost_version"; attrs[5].v = CP_VERSION_STRING;
    hid_t s1 = H5Screate(H5S_SCALAR);
    for (int i = 0; rc == 0 && i < 6; i++) {
        hid_t a = H5Acreate2(g, attrs[i].k, st, s1, H5P_DEFAULT, H5P_DEFAULT);
        if (a < 0 || H5Awrite(a, st, &attrs[i].v) < 0) rc = -1;
        if (a >= 0) H5Aclose(a);
    }
    H5Sclose(s1);
    free(cols.s);
    free(sv);
    free(dv);
    if (g >= 0) H5Gclose(g);
    H5Tclose(st);
    H5Sclose(sp);
    if (f >= 0 && H5Fclose(f) < 0) rc = -1;
    if (rc == 0) {
        int fd = open(tmp, O_RDONLY);
        if (fd >= 0) { fsync(fd); close(fd); }
        if (rename(tmp, path) != 0) rc = -1;
    }
    if (rc != 0) unlink(tmp);
    free(tmp);
    return rc;
}

static int write_summary(const sw_run *r)
{
    sw_row *rows = NULL;
    int n = build_rows(r, &rows);
    sbuf b = {0};
    for (int c = 0; c < NCOLS; c++) sb_add(&b, "%s%s", c ? "," : "", COLS[c]);
    sb_add(&b, "\n");
    for (int i = 0; i < n; i++) {
        for (int c = 0; c < NCOLS; c++) {
            if (c) sb_add(&b, ",");
            csv_field(&b, rows[i].v[c] ? rows[i].v[c] : "");
        }
        sb_add(&b, "\n");
    }
    char *csv = xprintf("%s/summary.csv", r->dir), *h5 = xprintf("%s/summary.h5", r->dir);
    H5E_auto2_t func;
    void *data;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    int rc = write_atomic(csv, b.s);
    if (rc == 0) rc = write_h5(r, h5, rows, n);
    H5Eset_auto2(H5E_DEFAULT, func, data);
    if (rc != 0) fprintf(stderr, "chemopost sweep: cannot write %s / %s: %s\n", csv, h5, strerror(errno));
    for (int i = 0; i < n; i++)
        for (int c = 0; c < NCOLS; c++) free(rows[i].v[c]);
    free(rows);
    free(b.s);
    free(csv);
    free(h5);
    return rc;
}

/* ---- running the cases ---------------------------------------------------------- */
static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) { g_stop = sig; }

/* remove what a previous attempt of k left */
static void clear_case(const sw_run *r, const sw_case *k)
{
    static const char *const ext[] = {".h5", ".xmf", ".ckpt", ".done", ".failed", ".start"};
    for (int i = 0; i < NELEM(ext); i++) {
        char *p = case_path(r, k, ext[i]);
        unlink(p);
        free(p);
    }
    /* its snapshot files PREFIX.fields/NNNNNN.h5 (and .tmp), then the folder */
    char *d = case_path(r, k, ".fields");
    DIR *dir = opendir(d);
    if (dir) {
        for (struct dirent *e; (e = readdir(dir));) {
            size_t L = strlen(e->d_name);
            if (e->d_name[0] == '.' || !((L > 3 && strcmp(e->d_name + L - 3, ".h5") == 0) ||
                                         (L > 7 && strcmp(e->d_name + L - 7, ".h5.tmp") == 0)))
                continue;
            char *f = xprintf("%s/%s", d, e->d_name);
            unlink(f);
            free(f);
        }
        closedir(dir);
        rmdir(d);
    }
    free(d);
}

static int mark(const sw_run *r, const sw_case *k, const char *ext, int code, const char *reason)
{
    char *p = case_path(r, k, ext);
    char *t = xprintf("chemopost sweep case %s\nhash %016llx\nexit %d\nwall_s %.3f\nreason %s\n",
                      k->name, (unsigned long long)k->hash, code, k->wall_s, reason ? reason : "");
    int rc = p && t ? write_atomic(p, t) : -1;
    free(p);
    free(t);
    return rc;
}

static pid_t start_case(sw_run *r, sw_case *k, int restart)
{
    strv av = {0};
    sv_push(&av, xstrdup(r->exe));
    sv_push(&av, xstrdup("run"));
    sv_push(&av, xstrdup(r->s->base));
    for (int i = 0; i < k->ovr.n; i++) {
        sv_push(&av, xstrdup("--set"));
        sv_push(&av, xstrdup(k->ovr.v[i]));
    }
    sv_push(&av, xstrdup("--output"));
    sv_push(&av, case_path(r, k, ""));
    sv_push(&av, xstrdup("--threads"));
    sv_push(&av, xprintf("%d", r->threads));
    sv_push(&av, xstrdup("--no-plot"));
    if (restart) {
        sv_push(&av, xstrdup("--restart"));
        sv_push(&av, case_path(r, k, ".ckpt"));
    }
    char **argvv = calloc((size_t)av.n + 1, sizeof *argvv);
    for (int i = 0; i < av.n; i++) argvv[i] = av.v[i];
    /* the log: a header with the command, then the run's output */
    char *logp = case_path(r, k, ".log");
    int fd = open(logp, O_WRONLY | O_CREAT | O_APPEND, 0666);
    free(logp);
    if (fd < 0) {
        free(argvv);
        sv_free(&av);
        return -1;
    }
    {
        time_t now = time(NULL);
        char ts[64];
        strftime(ts, sizeof ts, "%Y-%m-%d %H:%M:%S UTC", gmtime(&now));
        sbuf b = {0};
        sb_add(&b, "=== chemopost sweep: case %s, %s, %s\n===", k->name, ts,
               restart ? "continued from its checkpoint" : "fresh start");
        for (int i = 0; i < av.n; i++)
            sb_add(&b, strchr(av.v[i], ' ') ? " '%s'" : " %s", av.v[i]);
        sb_add(&b, "\n");
        if (write(fd, b.s, b.n) < 0) {}
        free(b.s);
    }
    fflush(stdout);
    fflush(stderr);
    const pid_t parent = getpid();
    pid_t pid = fork();
    if (pid == 0) {
        /* the run checkpoints and exits if the sweep dies (SIGKILL, crash) */
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent) _exit(143);
        int nul = open("/dev/null", O_RDONLY);
        if (nul >= 0) dup2(nul, 0);
        dup2(fd, 1);
        dup2(fd, 2);
        char env[32];
        snprintf(env, sizeof env, "%d", r->threads);
        setenv("OMP_NUM_THREADS", env, 1);
        execv(r->exe, argvv);
        dprintf(2, "chemopost sweep: cannot run %s: %s\n", r->exe, strerror(errno));
        _exit(127);
    }
    close(fd);
    free(argvv);
    sv_free(&av);
    return pid;
}

static int count_state(const cp_sweep *s, sw_state st)
{
    int n = 0;
    for (int c = 0; c < s->ncases; c++) n += s->cases[c].state == st;
    return n;
}

static void result_text(const sw_case *k, char *buf, size_t n)
{
    sbuf b = {0};
    for (int i = 0; i < k->nres; i++) {
        const sw_result *x = &k->res[i];
        sb_add(&b, "%s%s %s", i ? "; " : "", k->posts[x->post].name, x->label);
        if (isfinite(x->f_mHz)) sb_add(&b, ", f = %.4g mHz", x->f_mHz);
    }
    snprintf(buf, n, "%s", b.s ? b.s : "no passive post");
    free(b.s);
}

/* initial state of each case from its files */
static void scan_cases(sw_run *r, int verbose)
{
    cp_sweep *s = r->s;
    for (int c = 0; c < s->ncases; c++) {
        sw_case *k = &s->cases[c];
        char *done = case_path(r, k, ".done"), *failed = case_path(r, k, ".failed"),
             *ck = case_path(r, k, ".ckpt"), *start = case_path(r, k, ".start");
        k->state = CASE_NEW;
        char why[512];
        if (file_exists(done) && marker_hash(done) == k->hash) {
            if (read_results(r, k, why, sizeof why) == 0) {
                k->state = CASE_DONE;
            } else if (verbose) {
                printf("note: case %s was marked done but %s: running it again\n", k->name, why);
            }
        } else if (file_exists(failed) && marker_hash(failed) == k->hash) {
            if (!r->retry_failed) { /* else: NEW, from the start */
                k->state = CASE_FAILED;
                marker_reason(failed, k->reason, sizeof k->reason);
            }
        } else if (file_exists(ck) && marker_hash(start) == k->hash) {
            k->state = CASE_PARTIAL;
        }
        free(done);
        free(failed);
        free(ck);
        free(start);
    }
}

static void plot_summary(const sw_run *r)
{
    if (access(PYTHON, X_OK) != 0) {
        printf("note: %s not found: no state diagram (install python3-matplotlib python3-h5py; "
               "then chemopost plot --sweep %s/summary.csv)\n", PYTHON, r->dir);
        return;
    }
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        execl(PYTHON, PYTHON, "-c", "import matplotlib, h5py, numpy", (char *)NULL);
        _exit(127);
    }
    int status = 1;
    while (pid > 0 && waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (pid < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        printf("note: %s with matplotlib, h5py and numpy not found: no state diagram (draw it "
               "later with chemopost plot --sweep %s/summary.csv)\n", PYTHON, r->dir);
        return;
    }
    const sw_case *k = &r->s->cases[0];
    char *csv = xprintf("%s/summary.csv", r->dir), *ch = xprintf("%.6g,%.6g", k->size[0] * 1e3,
                                                                   k->size[1] * 1e3);
    const char *slash = strrchr(r->s->path, '/');
    char *title = r->s->title ? xstrdup(r->s->title) : xprintf("chemopost sweep %s",
                                                                slash ? slash + 1 : r->s->path);
    fflush(stdout);
    pid = fork();
    if (pid == 0) {
        execl(r->exe, r->exe, "plot", "--sweep", csv, "--out", r->dir, "--chamber", ch,
              "--title", title, (char *)NULL);
        _exit(127);
    }
    while (pid > 0 && waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (pid < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        printf("note: the state-diagram plot failed (status %d); the summary is complete\n",
               WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    free(csv);
    free(ch);
    free(title);
}

static int lock_dir(const sw_run *r)
{
    char *p = xprintf("%s/sweep.lock", r->dir);
    /* not close-on-exec: the runs hold the lock too, so that a new sweep
     * waits for the runs of a killed one to checkpoint and exit */
    int fd = open(p, O_RDWR | O_CREAT, 0666);
    free(p);
    if (fd < 0) return -1;
    double t0 = cp_wall();
    int said = 0;
    while (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK && errno != EINTR) { close(fd); return -1; }
        if (cp_wall() - t0 > LOCK_WAIT_S) {
            close(fd);
            errno = EWOULDBLOCK;
            return -2;
        }
        if (!said) {
            printf("waiting: another chemopost sweep, or the runs of a stopped one, still use %s "
                   "(up to %.0f s)\n", r->dir, LOCK_WAIT_S);
            fflush(stdout);
            said = 1;
        }
        struct timespec ts = {0, 200000000};
        nanosleep(&ts, NULL);
        if (g_stop) { close(fd); return -3; }
    }
    return fd;
}

/* the sweep's identity file: refuse to mix cases of a changed sweep */
static int check_identity(const sw_run *r)
{
    char *idp = xprintf("%s/sweep.hash", r->dir), *cp = xprintf("%s/sweep.ini", r->dir);
    uint64_t old = marker_hash(idp);
    int rc = 0;
    if (file_exists(idp) && old != r->s->hash) {
        if (!r->allow_changed) {
            fprintf(stderr, "chemopost sweep: %s holds the cases of a different sweep (hash %016llx; "
                    "now %016llx: the sweep file %s, its base %s or the --set options changed; the "
                    "old sweep file is %s).\n  Use another --output, or --allow-changed to keep the "
                    "cases whose own scenario and overrides are unchanged and rerun the others.\n",
                    r->dir, (unsigned long long)old, (unsigned long long)r->s->hash, r->s->path,
                    r->s->base, cp);
            rc = EXIT_BAD_INPUT;
        } else {
            printf("note: the sweep changed (hash %016llx -> %016llx): cases whose scenario and "
                   "overrides are unchanged are kept, the others run again (--allow-changed)\n",
                   (unsigned long long)old, (unsigned long long)r->s->hash);
        }
    }
    if (rc == 0) {
        char *t = xprintf("chemopost sweep %s\nhash %016llx\nbase %s\n", r->s->path,
                          (unsigned long long)r->s->hash, r->s->base);
        if (write_atomic(idp, t) != 0 || write_atomic(cp, r->s->text) != 0) {
            fprintf(stderr, "chemopost sweep: cannot write %s: %s\n", idp, strerror(errno));
            rc = EXIT_IO;
        }
        free(t);
    }
    free(idp);
    free(cp);
    return rc;
}

static void print_plan(const sw_run *r)
{
    const cp_sweep *s = r->s;
    double cu = 0;
    for (int c = 0; c < s->ncases; c++) cu += s->cases[c].cells * (double)s->cases[c].steps;
    int ncomb = 1;
    for (int v = 0; v < s->nvary; v++) ncomb *= s->vary[v].nv;
    printf("sweep %s: %d case%s (%d panel%s x %d combination%s of [vary] x %d site%s), base %s\n",
           s->path, s->ncases, s->ncases == 1 ? "" : "s", s->npanels ? s->npanels : 1,
           s->npanels > 1 ? "s" : "", ncomb, ncomb > 1 ? "s" : "", s->has_sites ? s->nsites : 1,
           s->has_sites && s->nsites > 1 ? "s" : "", s->base);
    printf("  %.4g G cell updates in all; %d job%s at once, %d thread%s each; output %s\n",
           cu / 1e9, r->jobs, r->jobs == 1 ? "" : "s", r->threads, r->threads == 1 ? "" : "s",
           r->dir);
}

static int run_sweep(sw_run *r)
{
    cp_sweep *s = r->s;
    if (mkdir_p(r->cases_dir) != 0) {
        fprintf(stderr, "chemopost sweep: output folder '%s': %s\n", r->cases_dir, strerror(errno));
        return EXIT_IO;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    int lock = lock_dir(r);
    if (lock < 0) {
        if (lock == -3) return g_stop == SIGINT ? 130 : 143;
        fprintf(stderr, "chemopost sweep: %s: %s\n", r->dir, lock == -2 ?
                "another chemopost sweep is using this folder (sweep.lock is held)" : strerror(errno));
        return EXIT_IO;
    }
    int rc = check_identity(r);
    if (rc) { close(lock); return rc; }
    scan_cases(r, 1);
    print_plan(r);
    int ndone = count_state(s, CASE_DONE), nfail = count_state(s, CASE_FAILED),
        npart = count_state(s, CASE_PARTIAL);
    if (ndone || nfail || npart)
        printf("  resuming: %d done, %d failed (kept%s), %d to continue from a checkpoint, %d new\n",
               ndone, nfail, nfail ? "; --retry-failed runs them again" : "", npart,
               s->ncases - ndone - nfail - npart);
    write_summary(r);
    const int total_todo = s->ncases - ndone - nfail;
    int finished_now = 0, next = 0, running = 0, forwarded = 0;
    double t0 = cp_wall(), busy = 0;
    while (1) {
        while (!g_stop && running < r->jobs && next < s->ncases) {
            sw_case *k = &s->cases[next++];
            if (k->state != CASE_NEW && k->state != CASE_PARTIAL) continue;
            int restart = k->state == CASE_PARTIAL;
            if (!restart) clear_case(r, k);
            k->wall_s = 0;
            mark(r, k, ".start", 0, "started");
            k->pid = start_case(r, k, restart);
            if (k->pid < 0) {
                fprintf(stderr, "chemopost sweep: cannot start case %s: %s\n", k->name, strerror(errno));
                k->state = CASE_STOPPED;
                continue;
            }
            k->restarted = restart;
            k->attempts++;
            k->state = CASE_RUNNING;
            k->t_start = cp_wall();
            running++;
            printf("[%*d/%d] %s: started%s (log %s/%s.log)\n", (int)log10(s->ncases) + 1, next,
                   s->ncases, k->name, restart ? ", continued from its checkpoint" : "",
                   r->cases_dir, k->name);
            fflush(stdout);
        }
        if (running == 0) break;
        if (g_stop && !forwarded) {
            for (int c = 0; c < s->ncases; c++)
                if (s->cases[c].state == CASE_RUNNING) /* a run checkpoints on INT / TERM only */
                    kill(s->cases[c].pid, g_stop == SIGINT ? SIGINT : SIGTERM);
            printf("chemopost sweep: %s: stopping %d running case%s (each writes its checkpoint)\n",
                   g_stop == SIGINT ? "SIGINT" : g_stop == SIGHUP ? "SIGHUP" : "SIGTERM", running,
                   running == 1 ? "" : "s");
            fflush(stdout);
            forwarded = 1;
        }
        int status;
        pid_t pid = waitpid(-1, &status, WNOHANG);
        if (pid == 0 || (pid < 0 && errno == EINTR)) {
            struct timespec ts = {0, 50000000};
            nanosleep(&ts, NULL);
            continue;
        }
        if (pid < 0) break;
        sw_case *k = NULL;
        for (int c = 0; c < s->ncases && !k; c++)
            if (s->cases[c].state == CASE_RUNNING && s->cases[c].pid == pid) k = &s->cases[c];
        if (!k) continue;
        running--;
        k->wall_s = cp_wall() - k->t_start;
        busy += k->wall_s;
        int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        char dur[32], why[512], res[700];
        cp_fmt_duration(k->wall_s, dur, sizeof dur);
        const char *what = NULL;
        if (code == 0) {
            if (read_results(r, k, why, sizeof why) == 0) {
                k->state = CASE_DONE;
                mark(r, k, ".done", 0, "finished");
                result_text(k, res, sizeof res);
                what = "done";
            } else {
                k->state = CASE_FAILED;
                snprintf(k->reason, sizeof k->reason, "exit 0 but %s", why);
                mark(r, k, ".failed", code, k->reason);
                what = "FAILED";
            }
        } else if (code == 130 || code == 143 || g_stop) {
            /* stopped (by us, whatever its exit status: e.g. a sanitizer's report turns 143
             * into 1): the next sweep continues it from its checkpoint, or afresh */
            k->state = CASE_STOPPED;
            what = "stopped";
            snprintf(res, sizeof res, "exit %d; the next chemopost sweep continues it", code);
        } else if (k->restarted && code != 3 && k->attempts < 2 && !g_stop) {
            /* the checkpoint or the run file could not be continued: start afresh */
            printf("%*s  %s: could not be continued (exit %d, see its log): starting afresh\n",
                   (int)log10(s->ncases) + 1, "", k->name, code);
            k->state = CASE_NEW;
            clear_case(r, k);
            next = (int)(k - s->cases) < next ? (int)(k - s->cases) : next;
            continue;
        } else if (WIFSIGNALED(status)) {
            k->state = CASE_STOPPED;
            what = "killed";
            snprintf(res, sizeof res, "by signal %d; the next chemopost sweep continues it",
                     WTERMSIG(status));
        } else {
            k->state = CASE_FAILED;
            snprintf(k->reason, sizeof k->reason, "run exit %d (%s; see cases/%s.log)", code,
                     code == 3 ? "the run became unstable" : code == 1 ? "bad scenario" :
                     code == 4 ? "I/O error" : "error", k->name);
            mark(r, k, ".failed", code, k->reason);
            what = "FAILED";
        }
        if (k->state == CASE_FAILED) snprintf(res, sizeof res, "%s", k->reason);
        finished_now += k->state == CASE_DONE || k->state == CASE_FAILED;
        int left = total_todo - finished_now;
        char eta[48] = "";
        if (finished_now && left > 0 && !g_stop) {
            char e[32];
            double per = (cp_wall() - t0) / finished_now;
            cp_fmt_duration(per * left, e, sizeof e);
            snprintf(eta, sizeof eta, ", ETA %s", e);
        }
        printf("[%*d/%d] %s: %s in %s: %s (%d running, %d left%s)\n", (int)log10(s->ncases) + 1,
               count_state(s, CASE_DONE) + count_state(s, CASE_FAILED), s->ncases, k->name, what,
               dur, res, running, left, eta);
        fflush(stdout);
        if (k->state == CASE_DONE || k->state == CASE_FAILED) write_summary(r);
    }
    write_summary(r);
    ndone = count_state(s, CASE_DONE);
    nfail = count_state(s, CASE_FAILED);
    int nstop = s->ncases - ndone - nfail;
    char el[32];
    cp_fmt_duration(cp_wall() - t0, el, sizeof el);
    const double span = cp_wall() - t0;
    printf("summary: %s/summary.csv and %s/summary.h5: %d done, %d failed, %d not finished "
           "(this session: %d case%s in %s wall, %.1f cases per hour, %.2f cases busy on "
           "average)\n", r->dir, r->dir, ndone, nfail, nstop, finished_now,
           finished_now == 1 ? "" : "s", el, span > 0 ? finished_now * 3600.0 / span : 0.0,
           span > 0 ? busy / span : 0.0);
    if (g_stop) {
        printf("stopped by %s: rerun the same command to continue (finished cases are kept, "
               "stopped ones continue from their checkpoints)\n",
               g_stop == SIGINT ? "SIGINT" : g_stop == SIGHUP ? "SIGHUP" : "SIGTERM");
        close(lock);
        return g_stop == SIGINT ? 130 : 143;
    }
    if (!r->no_plot && ndone) plot_summary(r);
    close(lock);
    if (nfail || nstop) return EXIT_CASES;
    return 0;
}

static void sweep_usage(FILE *f)
{
    fprintf(f,
            "usage: chemopost sweep SWEEP.ini [--jobs N] [--threads N] [--output DIR] [--dry-run]\n"
            "                       [--set SECTION.KEY=VALUE]... [--allow-changed] [--retry-failed]\n"
            "                       [--no-plot]\n");
}

int cp_sweep_main(int argc, char **argv, const char *exe)
{
    sw_run r;
    memset(&r, 0, sizeof r);
    const char *path = NULL, *outdir = NULL;
    strv sets = {0};
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int needs = !strcmp(a, "--jobs") || !strcmp(a, "--threads") || !strcmp(a, "--output") ||
                    !strcmp(a, "--set");
        if (needs && i + 1 >= argc) {
            fprintf(stderr, "chemopost sweep: option %s needs a value\n", a);
            sweep_usage(stderr);
            sv_free(&sets);
            return EXIT_USAGE;
        }
        if (!strcmp(a, "--jobs") || !strcmp(a, "--threads")) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 4096) {
                fprintf(stderr, "chemopost sweep: %s '%s' must be a whole number >= 1\n", a, argv[i]);
                sv_free(&sets);
                return EXIT_USAGE;
            }
            if (a[2] == 'j') r.jobs = (int)v;
            else r.threads = (int)v;
        } else if (!strcmp(a, "--output")) {
            outdir = argv[++i];
        } else if (!strcmp(a, "--set")) {
            sv_push(&sets, xstrdup(argv[++i]));
        } else if (!strncmp(a, "--set=", 6)) {
            sv_push(&sets, xstrdup(a + 6));
        } else if (!strcmp(a, "--dry-run")) {
            r.dry_run = 1;
        } else if (!strcmp(a, "--no-plot")) {
            r.no_plot = 1;
        } else if (!strcmp(a, "--allow-changed")) {
            r.allow_changed = 1;
        } else if (!strcmp(a, "--retry-failed")) {
            r.retry_failed = 1;
        } else if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            sweep_usage(stdout);
            sv_free(&sets);
            return 0;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "chemopost sweep: unknown option '%s'\n", a);
            sweep_usage(stderr);
            sv_free(&sets);
            return EXIT_USAGE;
        } else if (!path) {
            path = a;
        } else {
            fprintf(stderr, "chemopost sweep: unexpected argument '%s': one sweep file only\n", a);
            sv_free(&sets);
            return EXIT_USAGE;
        }
    }
    if (!path) {
        fprintf(stderr, "chemopost sweep: no sweep file given\n");
        sweep_usage(stderr);
        sv_free(&sets);
        return EXIT_USAGE;
    }
    cp_msg m;
    cp_status st = cp_sweep_load(path, (const char *const *)sets.v, sets.n, &r.s, &m);
    sv_free(&sets);
    if (st != CP_OK) {
        fprintf(stderr, "chemopost sweep: %s\n", m.text);
        return st == CP_ERR_IO ? EXIT_BAD_INPUT : EXIT_BAD_INPUT;
    }
    /* jobs x threads: by default one single-thread case per core (measured) */
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1) cores = 1;
    if (!r.threads) r.threads = r.jobs ? (int)(cores / r.jobs > 0 ? cores / r.jobs : 1)
                                       : CP_SWEEP_DEFAULT_THREADS;
    if (!r.jobs) r.jobs = (int)(cores / r.threads > 0 ? cores / r.threads : 1);
    if (outdir) {
        r.dir = xstrdup(outdir);
    } else if (r.s->output) {
        r.dir = xstrdup(r.s->output);
    } else {
        const char *b = strrchr(path, '/');
        b = b ? b + 1 : path;
        const char *dot = strrchr(b, '.');
        r.dir = xprintf("out/%.*s", dot ? (int)(dot - b) : (int)strlen(b), b);
    }
    size_t dl = strlen(r.dir);
    while (dl > 1 && r.dir[dl - 1] == '/') r.dir[--dl] = 0;
    r.cases_dir = xprintf("%s/cases", r.dir);
    r.exe = xstrdup(exe);
    int rc;
    if (r.dry_run) {
        print_plan(&r);
        scan_cases(&r, 0);
        static const char *const names[] = {"new", "partial", "running", "done", "failed", "stopped"};
        for (int c = 0; c < r.s->ncases; c++) {
            const sw_case *k = &r.s->cases[c];
            printf("  %-28s %-10s %ld steps  panel '%s'\n", k->name, names[k->state], k->steps,
                   k->panel);
            for (int i = 0; i < k->ovr.n; i++) printf("      --set '%s'\n", k->ovr.v[i]);
        }
        rc = 0;
    } else {
        rc = run_sweep(&r);
    }
    cp_sweep_destroy(&r.s);
    free(r.dir);
    free(r.cases_dir);
    free(r.exe);
    return rc;
}
