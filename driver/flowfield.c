/* flowfield.c — one snapshot's velocity field from a chemopost run file. */
#include "flowfield.h"
#include "output.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dirent.h>
#include <unistd.h>

#include <hdf5.h>

/* the innermost HDF5 error description (the concrete cause) */
typedef struct {
    char text[200];
    int got;
} ff_reason;

static herr_t ff_walk(unsigned n, const H5E_error2_t *e, void *data)
{
    (void)n;
    ff_reason *r = data;
    if (!r->got && e->desc && e->desc[0]) {
        snprintf(r->text, sizeof r->text, "%s", e->desc);
        r->got = 1;
    }
    return 0;
}

static cp_status ff_fail(cp_msg *msg, const char *path, const char *what, int h5)
{
    ff_reason r = {{0}, 0};
    if (h5) {
        H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, ff_walk, &r);
        H5Eclear2(H5E_DEFAULT);
    }
    return cp_fail(msg, CP_ERR_IO, "flow file '%s': %s%s%s", path, what, r.got ? " (HDF5: " : "",
                   r.got ? r.text : "");
}

/* The attribute name of obj as n doubles (any numeric type); 0 ok, -1 missing
 * or of another shape. */
static int attr_doubles(hid_t obj, const char *name, int n, double *v)
{
    if (H5Aexists(obj, name) <= 0) return -1;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) return -1;
    int ok = -1;
    hid_t sp = H5Aget_space(a), t = H5Aget_type(a);
    if (sp >= 0 && t >= 0) {
        H5T_class_t c = H5Tget_class(t);
        hssize_t np = H5Sget_simple_extent_npoints(sp);
        if ((c == H5T_INTEGER || c == H5T_FLOAT) && np == n &&
            H5Aread(a, H5T_NATIVE_DOUBLE, v) >= 0)
            ok = 0;
    }
    if (t >= 0) H5Tclose(t);
    if (sp >= 0) H5Sclose(sp);
    H5Aclose(a);
    return ok;
}

void cp_flowfield_free(cp_flowfield *f)
{
    if (!f) return;
    free(f->ux);
    free(f->uy);
    free(f->uz);
    free(f->ids);
    memset(f, 0, sizeof *f);
}

/* The snapshot folder of run file path (PREFIX.fields, as driver/output.c names it). */
static void snap_dir(const char *path, char *out, size_t n)
{
    cp_output_sibling(path, ".fields", out, n);
}

/* 1 if name is NNNNNN (six digits) followed by suffix; *v its number */
static int snap_name(const char *name, const char *suffix, long *v)
{
    for (int i = 0; i < 6; i++)
        if (name[i] < '0' || name[i] > '9') return 0;
    if (strcmp(name + 6, suffix) != 0) return 0;
    *v = strtol(name, NULL, 10);
    return 1;
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

typedef struct {
    long *v;
    long n, cap;
    int oom;
} snap_set;

static void set_add(snap_set *s, long v)
{
    if (s->n == s->cap) {
        long cap = s->cap ? 2 * s->cap : 64;
        long *p = realloc(s->v, (size_t)cap * sizeof *p);
        if (!p) { s->oom = 1; return; }
        s->v = p;
        s->cap = cap;
    }
    s->v[s->n++] = v;
}

/* The snapshot numbers: the members NNNNNN of /fields (external links to the
 * snapshot files, or groups in older and hand-made files) and the snapshot
 * files PREFIX.fields/NNNNNN.h5 themselves, sorted and unique. The files
 * count too: a SIGKILL can tear the run file's /fields (1 of 410 kills
 * measured, tests/output/test_output_kill.c), never a complete snapshot file. */
static cp_status scan_fields(hid_t file, const char *path, snap_set *set, cp_msg *msg)
{
    memset(set, 0, sizeof *set);
    char dir[4200];
    snap_dir(path, dir, sizeof dir);
    DIR *d = opendir(dir);
    /* With a snapshot folder, its files are the list and /fields is not read:
     * HDF5 1.10 can crash (not fail) listing a /fields group torn by a kill
     * (a segfault in H5Lget_name_by_idx, tests/output/test_output_kill.c). */
    int have_group = !d && H5Lexists(file, "fields", H5P_DEFAULT) > 0;
    hid_t g = have_group ? H5Gopen2(file, "fields", H5P_DEFAULT) : -1;
    H5G_info_t gi;
    if (g >= 0 && H5Gget_info(g, &gi) >= 0) {
        for (hsize_t i = 0; i < gi.nlinks; i++) {
            char name[64];
            ssize_t k = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name,
                                           H5P_DEFAULT);
            long v;
            if (k == 6 && snap_name(name, "", &v)) set_add(set, v);
        }
    }
    if (g >= 0) H5Gclose(g);
    H5Eclear2(H5E_DEFAULT);
    if (d) {
        for (struct dirent *e; (e = readdir(d));) {
            long v;
            if (snap_name(e->d_name, ".h5", &v)) set_add(set, v);
        }
        closedir(d);
    }
    if (set->oom) {
        free(set->v);
        memset(set, 0, sizeof *set);
        return cp_fail(msg, CP_ERR_NOMEM, "flow file '%s': out of memory listing the snapshots", path);
    }
    if (set->n) {
        qsort(set->v, (size_t)set->n, sizeof *set->v, cmp_long);
        long k = 1;
        for (long i = 1; i < set->n; i++)
            if (set->v[i] != set->v[k - 1]) set->v[k++] = set->v[i];
        set->n = k;
        return CP_OK;
    }
    free(set->v);
    set->v = NULL;
    if (!have_group && !d)
        return ff_fail(msg, path, "no /fields group and no snapshot folder: the run wrote no "
                       "snapshots (set [run] snapshot_interval)", 0);
    return ff_fail(msg, path, "/fields and the snapshot folder hold no snapshot NNNNNN", 0);
}

/* Why snapshot gname cannot be opened, into what: a run file's /fields/NNNNNN
 * is an external link to its snapshot file PREFIX.fields/NNNNNN.h5, which HDF5
 * looks for next to the run file (driver/README.md "Output files"). */
static void snap_open_why(hid_t file, const char *gname, char *what, size_t n)
{
    H5L_info_t li;
    char val[1200];
    const char *target = NULL, *obj = NULL;
    unsigned flags = 0;
    if (H5Lget_info(file, gname, &li, H5P_DEFAULT) >= 0 && li.type == H5L_TYPE_EXTERNAL &&
        li.u.val_size <= sizeof val && H5Lget_val(file, gname, val, sizeof val, H5P_DEFAULT) >= 0 &&
        H5Lunpack_elink_val(val, li.u.val_size, &flags, &target, &obj) >= 0 && target)
        snprintf(what, n, "cannot open snapshot /%s: its snapshot file '%s' (relative to the run "
                 "file's folder; a run file moves with its PREFIX.fields folder) is missing or "
                 "unreadable", gname, target);
    else snprintf(what, n, "cannot open snapshot /%s", gname);
}

/* As snap_open_why, without touching the run file's /fields when the snapshot
 * folder exists (a torn /fields can crash HDF5: scan_fields). */
static void snap_fail_why(hid_t file, const char *path, long idx, const char *gname, char *what,
                          size_t n)
{
    char dir[4200];
    snap_dir(path, dir, sizeof dir);
    DIR *d = opendir(dir);
    if (!d) {
        snap_open_why(file, gname, what, n);
        return;
    }
    closedir(d);
    snprintf(what, n, "cannot open snapshot /%s: its snapshot file '%s/%06ld.h5' is missing, "
             "truncated or damaged", gname, dir, idx);
}

/* Group obj of HDF5 file sp, or -1 if sp is not readable or obj not there. */
static hid_t open_file_group(const char *sp, const char *obj)
{
    if (access(sp, R_OK) != 0) return -1;
    hid_t sf = H5Fopen(sp, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (sf < 0) return -1;
    hid_t g = H5Gopen2(sf, obj, H5P_DEFAULT);
    H5Fclose(sf); /* weak close: the group keeps the file open */
    return g;
}

/* The group of snapshot idx (gname = "fields/NNNNNN"). The snapshot file
 * PREFIX.fields/NNNNNN.h5 when it exists: the run file's /fields is then not
 * touched (a kill can tear it, and HDF5 may crash on it; scan_fields).
 * Otherwise (older and hand-made files) a group of the run file is opened
 * there, and an external link's file relative to the run file's folder only:
 * HDF5 itself would fall back on the current directory when the file is not
 * next to the run file, and could read another run's snapshot of that name. */
static hid_t open_snapshot(hid_t file, const char *path, long idx, const char *gname)
{
    H5L_info_t li;
    char val[1200], sp[8600], dir[4200];
    const char *target = NULL, *obj = NULL;
    snap_dir(path, dir, sizeof dir);
    snprintf(sp, sizeof sp, "%s/%06ld.h5", dir, idx);
    if (access(sp, R_OK) == 0) return open_file_group(sp, gname);
    int have = H5Lexists(file, "fields", H5P_DEFAULT) > 0 && H5Lexists(file, gname, H5P_DEFAULT) > 0 &&
               H5Lget_info(file, gname, &li, H5P_DEFAULT) >= 0;
    H5Eclear2(H5E_DEFAULT);
    if (!have) return -1; /* no snapshot file and no member of /fields */
    if (li.type != H5L_TYPE_EXTERNAL) return H5Gopen2(file, gname, H5P_DEFAULT);
    unsigned flags = 0;
    if (!(li.u.val_size <= sizeof val && H5Lget_val(file, gname, val, sizeof val, H5P_DEFAULT) >= 0 &&
          H5Lunpack_elink_val(val, li.u.val_size, &flags, &target, &obj) >= 0 && target && obj))
        return -1; /* an external link that cannot be read */
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (target[0] == '/') snprintf(sp, sizeof sp, "%s", target);
    else if (slash) snprintf(sp, sizeof sp, "%.*s/%s", (int)(slash - dir), dir, target);
    else snprintf(sp, sizeof sp, "%s", target);
    H5Eclear2(H5E_DEFAULT);
    return open_file_group(sp, obj);
}

static cp_status read_u(hid_t file, const char *path, cp_flowfield *f, cp_msg *msg)
{
    char gname[32], what[4800];
    snprintf(gname, sizeof gname, "fields/%06ld", f->snapshot);
    hid_t g = open_snapshot(file, path, f->snapshot, gname);
    if (g < 0) {
        H5Eclear2(H5E_DEFAULT);
        snap_fail_why(file, path, f->snapshot, gname, what, sizeof what);
        return ff_fail(msg, path, what, 0);
    }
    double v;
    f->time = attr_doubles(g, "time", 1, &v) == 0 ? v : NAN;
    f->step = attr_doubles(g, "step", 1, &v) == 0 ? (long)v : -1;
    if (H5Lexists(g, "u", H5P_DEFAULT) <= 0) {
        H5Gclose(g);
        snprintf(what, sizeof what, "snapshot /%s has no velocity dataset u", gname);
        return ff_fail(msg, path, what, 1);
    }
    hid_t d = H5Dopen2(g, "u", H5P_DEFAULT);
    H5Gclose(g);
    if (d < 0) {
        snprintf(what, sizeof what, "cannot open /%s/u", gname);
        return ff_fail(msg, path, what, 1);
    }
    hid_t sp = H5Dget_space(d), t = H5Dget_type(d);
    int rank = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    hsize_t dims[4] = {0, 0, 0, 0};
    H5T_class_t cls = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
    if (t >= 0) H5Tclose(t);
    if (rank == 4) H5Sget_simple_extent_dims(sp, dims, NULL);
    if (sp >= 0) H5Sclose(sp);
    if (rank != 4 || cls != H5T_FLOAT || dims[0] != (hsize_t)f->n[2] ||
        dims[1] != (hsize_t)f->n[1] || dims[2] != (hsize_t)f->n[0] || dims[3] != 3) {
        H5Dclose(d);
        if (rank != 4)
            snprintf(what, sizeof what, "/%s/u has rank %d, not 4 ([nz][ny][nx][3])", gname, rank);
        else if (cls != H5T_FLOAT)
            snprintf(what, sizeof what, "/%s/u is not floating point", gname);
        else
            snprintf(what, sizeof what,
                     "/%s/u is [%llu][%llu][%llu][%llu], but the root attribute cells = %d x %d x "
                     "%d needs [%d][%d][%d][3]", gname, (unsigned long long)dims[0],
                     (unsigned long long)dims[1], (unsigned long long)dims[2],
                     (unsigned long long)dims[3], f->n[0], f->n[1], f->n[2], f->n[2], f->n[1],
                     f->n[0]);
        return ff_fail(msg, path, what, rank < 0);
    }
    const size_t nc = (size_t)f->n[0] * (size_t)f->n[1] * (size_t)f->n[2];
    double *buf = malloc(3 * nc * sizeof *buf);
    f->ux = malloc(nc * sizeof *f->ux);
    f->uy = malloc(nc * sizeof *f->uy);
    f->uz = malloc(nc * sizeof *f->uz);
    if (!buf || !f->ux || !f->uy || !f->uz) {
        free(buf);
        H5Dclose(d);
        return cp_fail(msg, CP_ERR_NOMEM, "flow file '%s': out of memory for %zu cells", path, nc);
    }
    herr_t e = H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    H5Dclose(d);
    if (e < 0) {
        free(buf);
        snprintf(what, sizeof what, "reading /%s/u failed: truncated or damaged file", gname);
        return ff_fail(msg, path, what, 1);
    }
    double umax2 = 0;
    for (size_t c = 0; c < nc; c++) {
        const double *q = buf + 3 * c;
        if (!isfinite(q[0]) || !isfinite(q[1]) || !isfinite(q[2]) || fabs(q[0]) > 1e6 ||
            fabs(q[1]) > 1e6 || fabs(q[2]) > 1e6) {
            size_t i = c % (size_t)f->n[0], j = (c / (size_t)f->n[0]) % (size_t)f->n[1],
                   k = c / ((size_t)f->n[0] * (size_t)f->n[1]);
            snprintf(what, sizeof what, "/%s/u at cell (%zu, %zu, %zu) is (%g, %g, %g) m/s: "
                     "damaged file or a blown-up run", gname, i, j, k, q[0], q[1], q[2]);
            free(buf);
            return ff_fail(msg, path, what, 0);
        }
        f->ux[c] = q[0];
        f->uy[c] = q[1];
        f->uz[c] = q[2];
        double s = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
        if (s > umax2) umax2 = s;
    }
    f->u_max = sqrt(umax2);
    free(buf);
    return CP_OK;
}

cp_status cp_flowfield_read(const char *path, long snapshot, cp_flowfield *f, cp_msg *msg)
{
    if (!f || !path) return cp_fail(msg, CP_ERR_PARAM, "flow file: no path or output");
    memset(f, 0, sizeof *f);
    FILE *probe = fopen(path, "rb");
    if (!probe) return cp_fail(msg, CP_ERR_IO, "flow file '%s': %s", path, strerror(errno));
    fclose(probe);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    if (H5Fis_hdf5(path) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return ff_fail(msg, path, "not an HDF5 file (no HDF5 signature: damaged or another "
                       "format)", 0);
    }
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0)
        return ff_fail(msg, path, "cannot open as HDF5: truncated or damaged file", 1);
    cp_status st = CP_OK;
    double cells[3], dx, origin[3], size[3];
    char what[200];
    if (attr_doubles(file, "cells", 3, cells) != 0 || attr_doubles(file, "dx", 1, &dx) != 0) {
        st = ff_fail(msg, path, "not a chemopost run file: no root attributes cells [3] and dx",
                     1);
        goto done;
    }
    for (int a = 0; a < 3; a++) {
        if (!(cells[a] >= 1 && cells[a] <= 65536) || cells[a] != floor(cells[a])) {
            snprintf(what, sizeof what, "root attribute cells = %g x %g x %g is not a lattice size",
                     cells[0], cells[1], cells[2]);
            st = ff_fail(msg, path, what, 0);
            goto done;
        }
        f->n[a] = (int)cells[a];
    }
    if ((double)f->n[0] * f->n[1] * f->n[2] > 1e9) {
        st = ff_fail(msg, path, "root attribute cells: more than 1e9 cells", 0);
        goto done;
    }
    if (!(dx > 0) || !isfinite(dx)) {
        snprintf(what, sizeof what, "root attribute dx = %g m is not a positive length", dx);
        st = ff_fail(msg, path, what, 0);
        goto done;
    }
    f->dx = dx;
    if (attr_doubles(file, "origin", 3, origin) != 0) origin[0] = origin[1] = origin[2] = 0;
    for (int a = 0; a < 3; a++) {
        if (!isfinite(origin[a])) {
            st = ff_fail(msg, path, "root attribute origin is not finite", 0);
            goto done;
        }
        f->origin[a] = origin[a];
    }
    if (attr_doubles(file, "size", 3, size) == 0) {
        for (int a = 0; a < 3; a++)
            if (!(fabs(size[a] - f->n[a] * dx) <= 1e-9 * size[a])) {
                snprintf(what, sizeof what, "root attributes disagree: size = %g x %g x %g m but "
                         "cells x dx = %g x %g x %g m", size[0], size[1], size[2], f->n[0] * dx,
                         f->n[1] * dx, f->n[2] * dx);
                st = ff_fail(msg, path, what, 0);
                goto done;
            }
    }
    snap_set set;
    if ((st = scan_fields(file, path, &set, msg)) != CP_OK) goto done;
    long count = set.n, last = set.v[set.n - 1];
    f->n_snapshots = count;
    f->snapshot = snapshot < 0 ? last : snapshot;
    int found = bsearch(&f->snapshot, set.v, (size_t)set.n, sizeof *set.v, cmp_long) != NULL;
    f->ids = set.v;
    if (!found) {
        snprintf(what, sizeof what, "no snapshot %06ld (the file has %ld, the last is %06ld)",
                 f->snapshot, count, last);
        st = ff_fail(msg, path, what, 0);
        goto done;
    }
    st = read_u(file, path, f, msg);
done:
    if (H5Fclose(file) < 0 && st == CP_OK) st = ff_fail(msg, path, "closing failed", 1);
    if (st != CP_OK) {
        cp_flowfield_free(f);
        H5Eclear2(H5E_DEFAULT);
    }
    return st;
}

/* ---- the time-dependent flow ---------------------------------------------- */

void cp_flowseq_free(cp_flowseq *s)
{
    if (!s) return;
    cp_flowfield_free(&s->a);
    cp_flowfield_free(&s->b);
    free(s->path);
    free(s->times);
    free(s->ids);
    memset(s, 0, sizeof *s);
}

static void seq_grid(const cp_flowfield *f, cp_rft_grid *g)
{
    memset(g, 0, sizeof *g);
    g->nx = f->n[0];
    g->ny = f->n[1];
    g->nz = f->n[2];
    g->dx = f->dx;
    for (int a = 0; a < 3; a++) g->origin[a] = f->origin[a];
    g->ux = f->ux;
    g->uy = f->uy;
    g->uz = f->uz;
}

/* load the pair (k, k+1) */
static cp_status seq_load(cp_flowseq *s, long k, cp_msg *msg)
{
    if (k == s->k) return CP_OK;
    cp_status st;
    if (s->k >= 0 && k == s->k + 1) { /* the usual step forward: b becomes a */
        cp_flowfield_free(&s->a);
        s->a = s->b;
        memset(&s->b, 0, sizeof s->b);
    } else {
        cp_flowfield_free(&s->a);
        cp_flowfield_free(&s->b);
        s->k = -1;
        if ((st = cp_flowfield_read(s->path, s->ids[k], &s->a, msg)) != CP_OK) return st;
    }
    s->k = -1;
    if ((st = cp_flowfield_read(s->path, s->ids[k + 1], &s->b, msg)) != CP_OK) return st;
    if (s->a.time != s->times[k] || s->b.time != s->times[k + 1])
        return cp_fail(msg, CP_ERR_IO, "flow file '%s': snapshot %06ld or %06ld changed since it was "
                       "opened (time %g s, was %g s)", s->path, s->ids[k], s->ids[k + 1], s->b.time,
                       s->times[k + 1]);
    seq_grid(&s->a, &s->ga);
    seq_grid(&s->b, &s->gb);
    s->k = k;
    return CP_OK;
}

cp_status cp_flowseq_open(const char *path, cp_flowseq *s, cp_msg *msg)
{
    if (!s || !path) return cp_fail(msg, CP_ERR_PARAM, "flow file: no path or output");
    memset(s, 0, sizeof *s);
    s->k = -1;
    cp_flowfield f;
    cp_status st = cp_flowfield_read(path, -1, &f, msg); /* the last one, and the list */
    if (st != CP_OK) return st;
    const long n = f.n_snapshots;
    long *ids = f.ids;
    f.ids = NULL;
    cp_flowfield_free(&f);
    if (n < 2) {
        free(ids);
        return cp_fail(msg, CP_ERR_IO, "flow file '%s': %ld snapshot; a time-dependent flow needs at "
                       "least two (set [run] snapshot_interval)", path, n);
    }
    s->ids = ids;
    s->path = malloc(strlen(path) + 1);
    s->times = malloc((size_t)n * sizeof *s->times);
    if (!s->path || !s->times) {
        cp_flowseq_free(s);
        return cp_fail(msg, CP_ERR_NOMEM, "flow file '%s': out of memory", path);
    }
    strcpy(s->path, path);
    s->n = n;
    /* every snapshot once: checked, its time, the largest |u| */
    for (long k = 0; k < n; k++) {
        if ((st = cp_flowfield_read(path, ids[k], &f, msg)) != CP_OK) {
            cp_flowseq_free(s);
            return st;
        }
        const double tk = f.time, um = f.u_max;
        const long nk = f.n_snapshots;
        cp_flowfield_free(&f);
        if (nk != n) {
            cp_flowseq_free(s);
            return cp_fail(msg, CP_ERR_IO, "flow file '%s' changed while it was read (%ld snapshots, "
                           "then %ld)", path, n, nk);
        }
        if (!isfinite(tk)) {
            const long id = ids[k]; /* ids is freed with s */
            cp_flowseq_free(s);
            return cp_fail(msg, CP_ERR_IO, "flow file '%s': snapshot %06ld has no time attribute: a "
                           "time-dependent flow needs the time of every snapshot", path, id);
        }
        if (k > 0 && !(tk > s->times[k - 1])) {
            const double tp = s->times[k - 1];
            const long id = ids[k], idp = ids[k - 1];
            cp_flowseq_free(s);
            return cp_fail(msg, CP_ERR_IO, "flow file '%s': snapshot %06ld at t = %.9g s does not "
                           "follow snapshot %06ld at t = %.9g s: the times must increase", path,
                           id, tk, idp, tp);
        }
        s->times[k] = tk;
        if (um > s->u_max || k == 0) {
            s->u_max = um;
            s->u_max_time = tk;
        }
    }
    if ((st = seq_load(s, 0, msg)) != CP_OK) {
        cp_flowseq_free(s);
        return st;
    }
    s->t = s->times[0];
    s->w = 0;
    return CP_OK;
}

cp_status cp_flowseq_set_time(cp_flowseq *s, double t, cp_msg *msg)
{
    const double t0 = s->times[0], t1 = s->times[s->n - 1], tol = 1e-9 * (t1 - t0);
    if (!(t >= t0 - tol && t <= t1 + tol))
        return cp_fail(msg, CP_ERR_PARAM, "flow file '%s': t = %.9g s lies outside its snapshots' "
                       "times [%.9g, %.9g] s", s->path, t, t0, t1);
    if (t < t0) t = t0;
    if (t > t1) t = t1;
    /* the pair (k, k+1) with t_k <= t <= t_{k+1}: search from the loaded one */
    long k = s->k >= 0 ? s->k : 0;
    while (k + 2 < s->n && t > s->times[k + 1]) k++;
    while (k > 0 && t < s->times[k]) k--;
    cp_status st = seq_load(s, k, msg);
    if (st != CP_OK) return st;
    s->t = t;
    s->w = (t - s->times[k]) / (s->times[k + 1] - s->times[k]);
    return CP_OK;
}

void cp_flowseq_sample(void *ctx, const double x[3], double u[3])
{
    const cp_flowseq *s = ctx;
    double ua[3], ub[3];
    cp_rft_grid_sample(&s->ga, x, ua);
    cp_rft_grid_sample(&s->gb, x, ub);
    for (int c = 0; c < 3; c++) u[c] = ua[c] + s->w * (ub[c] - ua[c]);
}
