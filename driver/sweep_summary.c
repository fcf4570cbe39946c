/* sweep_summary.c — a sweep's output folder: the case files' paths and
 * markers, each finished case's /analysis results, and the summary table
 * (summary.csv and summary.h5, rewritten atomically after every case). */
#include "sweep_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <hdf5.h>

/* The further /analysis attributes the end-state rules read (driver/CLASSIFY.md),
 * kept as the last summary columns so that tests/analysis/analysis_reclassify
 * can re-judge a summary without the case files. */
static const char *const TAIL_KEYS[8] = {"drift_end", "n_swings", "t_onset_s", "amp_tail",
                                         "sustain", "growth_tail", "decay_cycle",
                                         "peak_share_window"};

char *case_path(const sw_run *r, const sw_case *k, const char *ext)
{
    return sw_printf("%s/%s%s", r->cases_dir, k->name, ext);
}

/* first line "hash HEX" of a marker file, or 0 */
uint64_t marker_hash(const char *path)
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

void marker_reason(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    buf[0] = 0;
    if (!f) return;
    char line[512];
    while (fgets(line, sizeof line, f))
        if (strncmp(line, "reason ", 7) == 0) {
            snprintf(buf, n, "%s", sw_trim(line + 7));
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
int read_results(const sw_run *r, sw_case *k, char *why, size_t nwhy)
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

static void row_set(sw_row *w, int c, const char *text) { w->v[c] = sw_strdup(text ? text : ""); }
static void row_num(sw_row *w, int c, double v)
{
    char b[40];
    num_text(b, sizeof b, v);
    w->v[c] = sw_strdup(b);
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
    char *tmp = sw_printf("%s.tmp", path);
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

int write_summary(const sw_run *r)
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
    char *csv = sw_printf("%s/summary.csv", r->dir), *h5 = sw_printf("%s/summary.h5", r->dir);
    H5E_auto2_t func;
    void *data;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    int rc = sw_write_atomic(csv, b.s);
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
