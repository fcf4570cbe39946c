/* reclassify.c — re-judge the rows of stored summary CSVs (a sweep's
 * summary.csv or driver/plot/summarise_runs.py's table) with the classifier's
 * own rules (cp_classify_metrics), from the metrics the CSV holds.
 *
 * Usage: analysis_reclassify FILE.csv...           report
 *        analysis_reclassify --check FILE.csv...   CTest: a PASS/FAIL line per
 *            file (no decided row disagrees with its stored label) and per row
 *            that has an `expect` column (same, changed or open), then the
 *            "N passed, N failed" summary
 *
 * Older summaries lack metrics the rules need (the tail envelope, the growth
 * and decay per cycle, the onset; their peak_share is the whole window's).
 * Such a metric is not guessed: every row is classified for values of each
 * missing metric on both sides of every threshold that reads it, and the row
 * counts as DECIDED only if all those give the same class and rule. The rules
 * are threshold comparisons, so this enumerates every path they can take. One
 * fact is taken from the stored rule: rules 1-3 and their metrics did not
 * change, so a stored 'still' or 'drift' fixes which side of `drift` the
 * missing drift_end lies.
 *
 * Prints one line per passive row: DECIDED (same or CHANGED, with the old and
 * new label) or OPEN (the classes still possible), and a summary per file.
 * Exit 1 if a decided row disagrees with its stored label (the CSV is stale),
 * 2 on a usage or read error, else 0. */
#include "analysis.h"
#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXF 64
#define LINE 8192

/* Split one CSV line (no embedded newlines) into at most MAXF fields, in
 * place; "" inside quotes is a quote. Returns the field count. */
static int split_csv(char *s, char **f)
{
    int n = 0;
    char *w = s;
    while (n < MAXF) {
        f[n++] = w;
        int q = 0;
        for (;; s++) {
            if (*s == '"') {
                if (q && s[1] == '"') { *w++ = '"'; s++; }
                else q = !q;
            } else if ((*s == ',' && !q) || *s == '\0' || *s == '\n' || *s == '\r') {
                break;
            } else {
                *w++ = *s;
            }
        }
        char end = *s;
        *w++ = '\0';
        if (end != ',') break;
        s++;
    }
    return n;
}

typedef struct {
    char *hdr[MAXF];
    int nh;
} header;

/* The value of column name in row f, or NULL if the CSV has no such column. */
static const char *col(const header *h, char **f, int nf, const char *name)
{
    for (int i = 0; i < h->nh && i < nf; i++)
        if (strcmp(h->hdr[i], name) == 0) return f[i];
    return NULL;
}

/* A stored number; NAN for a missing column or an empty field. */
static double num(const header *h, char **f, int nf, const char *name, int *have)
{
    const char *v = col(h, f, nf, name);
    *have = v != NULL && *v != '\0';
    return *have ? strtod(v, NULL) : NAN;
}

/* The metrics the rules read, and for each missing one its candidates. */
enum { M_DRIFT, M_TAIL, M_GROWTH, M_SUSTAIN, M_DECAY, M_SHARE, M_COUNT };

typedef struct {
    int n;
    double v[3];
} cands;

/* Both sides of every threshold on that metric (defaults; NAN where the
 * measurement can be undefined). */
static cands side_values(int k, const double *th)
{
    switch (k) {
    case M_DRIFT: return (cands){2, {0.0, 2 * th[CP_TH_DRIFT] + 1}};
    case M_TAIL: return (cands){2, {0.0, 2 * th[CP_TH_STILL_AMP] + 1}};
    case M_GROWTH: return (cands){3, {NAN, 1.0, 2 * th[CP_TH_GROW]}};
    case M_SUSTAIN: return (cands){2, {0.0, 1.0}};
    case M_DECAY: return (cands){3, {NAN, 0.5 * th[CP_TH_DAMPED_DECAY], 1.0}};
    default: return (cands){2, {0.0, 1.0}};
    }
}

static double *slot(cp_post_metrics *m, int k)
{
    double *p[M_COUNT] = {&m->drift_end, &m->amp_tail, &m->growth_tail, &m->sustain,
                          &m->decay_cycle, &m->peak_share};
    return p[k];
}

/* Classify m for every combination of the missing metrics; *open = 1 if
 * they disagree. Records each distinct outcome in seen[] (by mode). */
static void enumerate(cp_post_metrics m, const int *miss, int k, const double *th,
                      cp_post_class *first, int *count, int *open, int *seen)
{
    if (k == M_COUNT) {
        cp_post_class c;
        cp_classify_metrics(&m, th, &c);
        seen[c.mode] = 1;
        if (*count == 0) *first = c;
        else if (c.mode != first->mode || strcmp(c.rule, first->rule) != 0) *open = 1;
        (*count)++;
        return;
    }
    if (!miss[k]) {
        enumerate(m, miss, k + 1, th, first, count, open, seen);
        return;
    }
    cands c = side_values(k, th);
    for (int i = 0; i < c.n; i++) {
        *slot(&m, k) = c.v[i];
        enumerate(m, miss, k + 1, th, first, count, open, seen);
    }
}

/* Fill the metrics of one row; marks what is missing. Returns 0 for a row
 * without a class to re-judge (an active post, a failed case). */
static int row_metrics(const header *h, char **f, int nf, cp_post_metrics *m, int *miss)
{
    const char *label = col(h, f, nf, "label"), *rule = col(h, f, nf, "rule");
    const char *st = col(h, f, nf, "status");
    if (!label || !rule || !*rule || (st && strcmp(st, "done") != 0)) return 0;
    int have, new_layout;
    memset(m, 0, sizeof *m);
    m->h_end = num(h, f, nf, "h_end", &have);
    m->wall_gap_end = num(h, f, nf, "wall_gap_end", &have);
    m->amp_max = num(h, f, nf, "amp_max", &have);
    double ne = num(h, f, nf, "n_extrema", &have);
    m->n_extrema = have && ne > 0 ? (size_t)ne : 0;
    double ns = num(h, f, nf, "n_swings", &have);
    m->n_swings = have ? (size_t)ns : (m->n_extrema > 1 ? m->n_extrema - 1 : 0);
    m->n_cycles = 0.5 * (double)m->n_swings;
    /* peak_share meant the whole window before the onset column existed */
    num(h, f, nf, "t_onset_s", &new_layout);
    const char *names[M_COUNT] = {"drift_end", "amp_tail", "growth_tail", "sustain",
                                  "decay_cycle", "peak_share"};
    for (int k = 0; k < M_COUNT; k++) {
        *slot(m, k) = num(h, f, nf, names[k], &have);
        miss[k] = !have && !(k == M_GROWTH || k == M_DECAY ? new_layout : 0);
        if (k == M_SHARE && !new_layout) miss[k] = 1;
    }
    if (miss[M_DRIFT] && (!strcmp(rule, "still") || !strcmp(rule, "drift"))) {
        m->drift_end = !strcmp(rule, "still") ? 0.0 : 1.0;
        miss[M_DRIFT] = 0;
    }
    if (m->n_swings < 2) { m->decay_cycle = NAN; miss[M_DECAY] = 0; }
    return 1;
}

typedef struct {
    int rows, same, changed, open, expected_changes;
} tally;

typedef enum { J_SKIP, J_SAME, J_CHANGED, J_OPEN } judged;
static const char *const JUDGED[] = {"skip", "same", "changed", "open"};

static judged judge_row(const header *h, char **f, int nf, const double *th, tally *t)
{
    cp_post_metrics m;
    int miss[M_COUNT];
    if (!row_metrics(h, f, nf, &m, miss)) return J_SKIP;
    const char *label = col(h, f, nf, "label"), *rule = col(h, f, nf, "rule");
    const char *name = col(h, f, nf, "case");
    if (!name) name = col(h, f, nf, "run");
    const char *post = col(h, f, nf, "post");
    cp_post_class first;
    int count = 0, open = 0, seen[CP_MODE_COUNT_] = {0};
    enumerate(m, miss, 0, th, &first, &count, &open, seen);
    t->rows++;
    if (open) {
        t->open++;
        printf("OPEN     %s %s: stored %s (%s); possible:", name ? name : "?", post ? post : "?",
               label, rule);
        for (int k = 0; k < CP_MODE_COUNT_; k++)
            if (seen[k]) printf(" [%s]", cp_mode_name((cp_mode)k));
        printf("\n");
        return J_OPEN;
    }
    if (strcmp(cp_mode_name(first.mode), label) == 0 && strcmp(first.rule, rule) == 0) {
        t->same++;
        return J_SAME;
    }
    t->changed++;
    printf("CHANGED  %s %s: stored %s (%s), rules now %s (%s)\n", name ? name : "?",
           post ? post : "?", label, rule, cp_mode_name(first.mode), first.rule);
    return J_CHANGED;
}

static int one_file(const char *path, const double *th, int check, int *stale)
{
    FILE *fp = fopen(path, "r");
    if (!fp) {
        fprintf(stderr, "analysis_reclassify: cannot open %s\n", path);
        return 2;
    }
    static char hline[LINE], line[LINE];
    header h;
    if (!fgets(hline, sizeof hline, fp)) {
        fclose(fp);
        fprintf(stderr, "analysis_reclassify: %s is empty\n", path);
        return 2;
    }
    h.nh = split_csv(hline, h.hdr);
    tally t = {0, 0, 0, 0, 0};
    while (fgets(line, sizeof line, fp)) {
        char *f[MAXF];
        int nf = split_csv(line, f);
        judged j = judge_row(&h, f, nf, th, &t);
        const char *want = col(&h, f, nf, "expect"), *name = col(&h, f, nf, "case");
        if (check && want && j != J_SKIP)
            cp_check(strcmp(want, JUDGED[j]) == 0, "%s row %s: %s, expected %s", path,
                     name ? name : "?", JUDGED[j], want);
        t.expected_changes += j == J_CHANGED && want && strcmp(want, "changed") == 0;
    }
    fclose(fp);
    printf("%s: %d rows judged: %d decided and unchanged, %d decided and changed, %d open "
           "(need metrics the file does not hold)\n", path, t.rows, t.same, t.changed, t.open);
    if (check)
        cp_check(t.changed == t.expected_changes, "%s: no decided row disagrees with its stored "
                 "label (%d decided, %d changed, %d open)", path, t.same + t.changed,
                 t.changed - t.expected_changes, t.open);
    *stale |= t.changed > t.expected_changes;
    return 0;
}

int main(int argc, char **argv)
{
    int check = argc > 1 && strcmp(argv[1], "--check") == 0;
    if (argc < 2 + check) {
        fprintf(stderr, "usage: analysis_reclassify [--check] FILE.csv...\n");
        return 2;
    }
    double th[CP_TH_COUNT_];
    cp_classify_thresholds_default(th);
    int stale = 0;
    for (int i = 1 + check; i < argc; i++)
        if (one_file(argv[i], th, check, &stale)) {
            if (check) cp_check(0, "read %s", argv[i]);
            else return 2;
        }
    if (check) return cp_test_finish();
    return stale ? 1 : 0;
}
