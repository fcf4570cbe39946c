/* output.c — the HDF5 run file, its H5MD particle data and the XDMF index.
 * Layout: output.h and driver/README.md. HDF5 never prints: its automatic
 * error stack printing is off and each failure becomes a cp_status whose
 * message names the file, the operation and HDF5's innermost reason. */
#include "output.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>

#ifndef CP_VERSION_STRING
#define CP_VERSION_STRING "unknown"
#endif

#define PATH_MAX_ 4096
/* at most this share of the wall time goes to publishing rows (cp_output_append_row) */
#define PUBLISH_SHARE 0.02

struct cp_output {
    char path[PATH_MAX_], xmf[PATH_MAX_ + 8], h5name[PATH_MAX_];
    /* the snapshot files: folder PREFIX.fields next to the run file (snapdir) and
     * its name relative to the run file's folder (snapname), used by the
     * external links /fields/NNNNNN and by the XDMF index */
    char snapdir[PATH_MAX_ + 8], snapname[PATH_MAX_ + 8];
    hid_t file;
    int n[3];
    double dx, origin[3];
    /* time series */
    int ncols;
    hid_t *cols;  /* one dataset per column */
    long rows;
    /* posts / H5MD */
    int n_posts, n_beads;
    int *beads;
    char (*post_names)[CP_NAME_MAX];
    hid_t pos_value, pos_step, pos_time;
    long frames;
    /* snapshots and the XDMF text of each */
    long snaps;
    char **snap_xml;
    long cap_snaps;
    /* The file lives in memory (HDF5's core driver, no backing store) and is
     * never written in place on disk: publish() writes its whole image to
     * PATH.tmp, fsyncs it and renames it over PATH, so a kill at any moment
     * leaves the previous image or the new one (driver/README.md, crash
     * consistency). */
    char tmp[PATH_MAX_ + 16], mem[PATH_MAX_ + 16]; /* PATH.tmp; the label of the file in memory */
    void *img;          /* the image buffer, reused */
    size_t img_cap;
    int publishable;    /* the file is complete enough to be published (not a failed create/rebuild) */
    int published;      /* PATH holds an image of this run (the first publish prunes old snapshots) */
    int dirty;          /* changed since the last publish */
    double t_pub, pub_cost; /* end and duration (s) of the last publish, for the row policy */
    long pub_rows, pub_frames; /* counts in the image on disk */
    long lost; /* snapshots of the checkpoint unreadable at a restart */
};

static cp_status publish(cp_output *o, long keep, cp_msg *msg);
static double now_s(void);
static int fsync_path(const char *path);
static void prune_snapshots(const cp_output *o, long keep);

/* ---- HDF5 errors -> cp_status ---------------------------------------------- */
typedef struct {
    char text[256];
    int got;
} h5_reason;

static herr_t h5_walk(unsigned n, const H5E_error2_t *e, void *data)
{
    h5_reason *r = data;
    if (!r->got && e->desc && e->desc[0]) { /* the innermost: the concrete cause */
        snprintf(r->text, sizeof r->text, "%s", e->desc);
        r->got = 1;
    }
    return 0;
}

static cp_status h5_fail(cp_msg *msg, const char *file, const char *what)
{
    h5_reason r = {{0}, 0};
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk, &r);
    H5Eclear2(H5E_DEFAULT);
    return cp_fail(msg, CP_ERR_IO, "run file '%s': %s failed%s%s", file, what,
                   r.got ? ": " : "", r.got ? r.text : "");
}

/* An automatic error handler that records the innermost reason of the first
 * failing HDF5 call (later successful calls, such as the closes after a
 * failed H5Dwrite, clear the error stack before h5_fail could read it). */
static herr_t h5_record(hid_t stack, void *data)
{
    h5_reason *r = data;
    if (!r->got) H5Ewalk2(stack, H5E_WALK_UPWARD, h5_walk, r);
    return 0;
}

/* h5_fail with the reason recorded by h5_record when the stack has none */
static cp_status h5_fail_rec(cp_msg *msg, const char *file, const char *what, const h5_reason *rec)
{
    h5_reason r = {{0}, 0};
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk, &r);
    H5Eclear2(H5E_DEFAULT);
    if (!r.got && rec && rec->got) r = *rec;
    return cp_fail(msg, CP_ERR_IO, "run file '%s': %s failed%s%s", file, what,
                   r.got ? ": " : "", r.got ? r.text : "");
}

#define CP_H5(expr, what)                                                    \
    do {                                                                       \
        if ((expr) < 0) return h5_fail(msg, o->path, what);                    \
    } while (0)

/* ---- small attribute helpers (0 ok, <0 HDF5 error) -------------------------- */
static hid_t str_type(void)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
}

static herr_t attr_write(hid_t obj, const char *name, hid_t ftype, hid_t mtype, int rank,
                         const hsize_t *dims, const void *buf)
{
    hid_t sp = rank ? H5Screate_simple(rank, dims, NULL) : H5Screate(H5S_SCALAR);
    if (sp < 0) return -1;
    hid_t a = H5Acreate2(obj, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = a < 0 ? -1 : H5Awrite(a, mtype, buf);
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    return e;
}

static herr_t attr_str(hid_t obj, const char *name, const char *s)
{
    hid_t t = str_type();
    const char *p = s ? s : "";
    herr_t e = attr_write(obj, name, t, t, 0, NULL, &p);
    H5Tclose(t);
    return e;
}

static herr_t attr_strs(hid_t obj, const char *name, int n, const char *const *s)
{
    hid_t t = str_type();
    hsize_t d = (hsize_t)n;
    herr_t e = attr_write(obj, name, t, t, 1, &d, s);
    H5Tclose(t);
    return e;
}

static herr_t attr_f64(hid_t obj, const char *name, double v)
{
    return attr_write(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, NULL, &v);
}

static herr_t attr_i64(hid_t obj, const char *name, long long v)
{
    return attr_write(obj, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, 0, NULL, &v);
}

static herr_t attr_ints(hid_t obj, const char *name, int n, const int *v)
{
    hsize_t d = (hsize_t)n;
    return attr_write(obj, name, H5T_STD_I32LE, H5T_NATIVE_INT, n ? 1 : 0, &d, v);
}

/* an empty, chunked, extendible dataset: dims[0] = 0 of unlimited */
static hid_t extendible(hid_t loc, const char *name, hid_t ftype, int rank, const hsize_t *inner,
                        hsize_t chunk_rows)
{
    hsize_t dims[4] = {0}, maxd[4] = {H5S_UNLIMITED}, chunk[4] = {chunk_rows};
    for (int i = 1; i < rank; i++) dims[i] = maxd[i] = chunk[i] = inner[i - 1];
    hid_t sp = H5Screate_simple(rank, dims, maxd);
    hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
    hid_t d = -1;
    if (sp >= 0 && pl >= 0 && H5Pset_chunk(pl, rank, chunk) >= 0)
        d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
    if (pl >= 0) H5Pclose(pl);
    if (sp >= 0) H5Sclose(sp);
    return d;
}

/* append one record (rank-1 inner dims) at row `at` */
static herr_t append(hid_t d, hid_t mtype, int rank, const hsize_t *inner, hsize_t at,
                     const void *buf)
{
    hsize_t dims[4] = {at + 1}, start[4] = {at}, count[4] = {1};
    for (int i = 1; i < rank; i++) { dims[i] = count[i] = inner[i - 1]; start[i] = 0; }
    if (H5Dset_extent(d, dims) < 0) return -1;
    hid_t fs = H5Dget_space(d);
    hid_t ms = H5Screate_simple(rank, count, NULL);
    herr_t e = (fs < 0 || ms < 0) ? -1
               : H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
    if (e >= 0) e = H5Dwrite(d, mtype, ms, fs, H5P_DEFAULT, buf);
    if (ms >= 0) H5Sclose(ms);
    if (fs >= 0) H5Sclose(fs);
    return e;
}

static herr_t write_full(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                         const hsize_t *dims, const void *buf)
{
    hid_t sp = H5Screate_simple(rank, dims, NULL);
    if (sp < 0) return -1;
    hid_t d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = d < 0 ? -1 : H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    if (d >= 0) H5Dclose(d);
    H5Sclose(sp);
    return e;
}

/* ---- writability probe ------------------------------------------------------ */
static void dir_of(const char *path, char *dir, size_t n)
{
    snprintf(dir, n, "%s", path);
    char *s = strrchr(dir, '/');
    if (!s) snprintf(dir, n, ".");
    else if (s == dir) dir[1] = 0;
    else *s = 0;
}

cp_status cp_output_check_writable(const char *path, cp_msg *msg)
{
    if (!path || !path[0]) return cp_fail(msg, CP_ERR_PARAM, "output: empty file name");
    if (strlen(path) >= PATH_MAX_ - 64)
        return cp_fail(msg, CP_ERR_PARAM, "output: path longer than %d characters", PATH_MAX_ - 64);
    char dir[PATH_MAX_], probe[PATH_MAX_ + 64];
    dir_of(path, dir, sizeof dir);
    struct stat st;
    if (stat(dir, &st) != 0)
        return cp_fail(msg, CP_ERR_IO, "output folder '%s' for '%s' is not usable: %s", dir, path,
                       strerror(errno));
    if (!S_ISDIR(st.st_mode))
        return cp_fail(msg, CP_ERR_IO, "output folder '%s' for '%s' is not a folder", dir, path);
    snprintf(probe, sizeof probe, "%s/.chemopost-probe-%ld", dir, (long)getpid());
    int fd = open(probe, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0)
        return cp_fail(msg, CP_ERR_IO, "cannot write into output folder '%s' (for '%s'): %s", dir,
                       path, strerror(errno));
    char block[4096] = {0};
    ssize_t k = write(fd, block, sizeof block);
    int err = k == (ssize_t)sizeof block ? 0 : (k < 0 ? errno : ENOSPC);
    if (close(fd) != 0 && !err) err = errno;
    unlink(probe);
    if (err)
        return cp_fail(msg, CP_ERR_IO, "cannot write into output folder '%s' (for '%s'): %s", dir,
                       path, strerror(err));
    return CP_OK;
}

/* First HDF5 call of a writer. H5dont_atexit: HDF5 1.10.8 segfaults in its atexit
 * termination (H5F__close_cb) when an H5Fclose had failed (disk full), which turned exit 4
 * into a SIGSEGV (tests/run/test_faults.py diskfull). Every writer closes its file itself
 * and every append is flushed, so nothing is lost by skipping that termination. No-op once
 * the library is initialised. Then: no automatic error stack printing. */
static void h5_start(void)
{
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/* The file format: HDF5 1.8 objects unless latest (see README, crash consistency) */
static hid_t file_access(int latest)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (latest) H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    else H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18);
    return fapl;
}

/* The run file's access: in memory (core driver, 1 MiB increments, no backing
 * store): nothing reaches the disk but the whole images publish() writes. */
static hid_t run_file_access(int latest)
{
    hid_t fapl = file_access(latest);
    H5Pset_fapl_core(fapl, (size_t)1 << 20, 0);
    return fapl;
}

/* links of the root group in creation order (for viewers that list them so) */
static hid_t file_create(void)
{
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_link_creation_order(fcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
    return fcpl;
}

/* ---- create ---------------------------------------------------------------- */
static cp_status write_root(cp_output *o, const cp_output_info *in, cp_msg *msg)
{
    char date[64];
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &tm);
    unsigned maj, min, rel;
    H5get_libversion(&maj, &min, &rel);
    char h5v[32];
    snprintf(h5v, sizeof h5v, "%u.%u.%u", maj, min, rel);
    CP_H5(attr_str(o->file, "chemopost_version", CP_VERSION_STRING), "writing attributes");
    CP_H5(attr_str(o->file, "precision", CP_REAL_NAME), "writing attributes");
    CP_H5(attr_i64(o->file, "threads", in->threads), "writing attributes");
    CP_H5(attr_str(o->file, "created", date), "writing attributes");
    CP_H5(attr_str(o->file, "hdf5_version", h5v), "writing attributes");
    CP_H5(attr_str(o->file, "scenario", in->scenario_text), "writing the scenario text");
    CP_H5(attr_str(o->file, "scenario_source", in->scenario_source), "writing attributes");
    hsize_t three = 3;
    double size[3] = {in->n[0] * in->dx, in->n[1] * in->dx, in->n[2] * in->dx};
    CP_H5(attr_write(o->file, "cells", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &three, in->n),
            "writing attributes");
    CP_H5(attr_f64(o->file, "dx", in->dx), "writing attributes");
    CP_H5(attr_write(o->file, "origin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &three,
                       in->origin), "writing attributes");
    CP_H5(attr_write(o->file, "size", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &three, size),
            "writing attributes");

    hid_t g = H5Gcreate2(o->file, "parameters", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    CP_H5(g, "creating /parameters");
    for (int i = 0; i < in->n_params; i++) {
        const cp_derived *p = &in->params[i];
        char nm[160];
        if (!p->name[0] || strchr(p->name, '/')) continue;
        if (H5Aexists(g, p->name) > 0) continue; /* first wins */
        herr_t e = attr_f64(g, p->name, p->value);
        snprintf(nm, sizeof nm, "%s.unit", p->name);
        if (e >= 0) e = attr_str(g, nm, p->unit);
        snprintf(nm, sizeof nm, "%s.description", p->name);
        if (e >= 0) e = attr_str(g, nm, p->about);
        if (e < 0) {
            H5Gclose(g);
            return h5_fail(msg, o->path, "writing /parameters");
        }
    }
    H5Gclose(g);
    return CP_OK;
}

static cp_status write_h5md(cp_output *o, const cp_output_info *in, cp_msg *msg)
{
    hid_t h = H5Gcreate2(o->file, "h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    CP_H5(h, "creating /h5md");
    int version[2] = {1, 1};
    herr_t e = attr_ints(h, "version", 2, version);
    hid_t a = H5Gcreate2(h, "author", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char *author = in->author ? in->author : getenv("USER");
    if (e >= 0) e = a < 0 ? -1 : attr_str(a, "name", author && author[0] ? author : "unknown");
    if (a >= 0) H5Gclose(a);
    hid_t c = H5Gcreate2(h, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (e >= 0) e = c < 0 ? -1 : attr_str(c, "name", "chemopost");
    if (e >= 0) e = attr_str(c, "version", CP_VERSION_STRING);
    if (c >= 0) H5Gclose(c);
    H5Gclose(h);
    CP_H5(e, "writing /h5md");

    hid_t P = H5Gcreate2(o->file, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t g = P < 0 ? -1 : H5Gcreate2(P, "posts", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (P >= 0) H5Gclose(P);
    CP_H5(g, "creating /particles/posts");
    /* box: a closed chamber has no periodic axis; edges are its size */
    hid_t b = H5Gcreate2(g, "box", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char *bnd[3];
    for (int i = 0; i < 3; i++) bnd[i] = in->periodic[i] ? "periodic" : "none";
    double edges[3] = {in->n[0] * in->dx, in->n[1] * in->dx, in->n[2] * in->dx};
    hsize_t three = 3, nb = (hsize_t)o->n_beads;
    int dim = 3;
    e = b < 0 ? -1 : attr_write(b, "dimension", H5T_STD_I32LE, H5T_NATIVE_INT, 0, NULL, &dim);
    if (e >= 0) e = attr_strs(b, "boundary", 3, bnd);
    if (e >= 0) e = write_full(b, "edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &three, edges);
    if (b >= 0) H5Gclose(b);
    /* time-independent per-bead data: species = post index, id, radius */
    int *species = malloc((size_t)o->n_beads * sizeof *species);
    long long *id = malloc((size_t)o->n_beads * sizeof *id);
    if (!species || !id) {
        free(species);
        free(id);
        H5Gclose(g);
        return cp_fail(msg, CP_ERR_NOMEM, "output: out of memory");
    }
    for (int p = 0, k = 0; p < o->n_posts; p++)
        for (int j = 0; j < o->beads[p]; j++, k++) {
            species[k] = p;
            id[k] = k;
        }
    if (e >= 0) e = write_full(g, "species", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &nb, species);
    if (e >= 0) e = write_full(g, "id", H5T_STD_I64LE, H5T_NATIVE_LLONG, 1, &nb, id);
    free(species);
    free(id);
    if (e >= 0) e = write_full(g, "radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &nb,
                               in->bead_radius);
    if (e >= 0) {
        hid_t r = H5Dopen2(g, "radius", H5P_DEFAULT);
        e = r < 0 ? -1 : attr_str(r, "unit", "m");
        if (r >= 0) H5Dclose(r);
    }
    const char **names = malloc((size_t)o->n_posts * sizeof *names);
    if (names) {
        for (int p = 0; p < o->n_posts; p++) names[p] = o->post_names[p];
        if (e >= 0) e = attr_strs(g, "post_names", o->n_posts, names);
        free(names);
    }
    if (e >= 0) e = attr_ints(g, "beads_per_post", o->n_posts, o->beads);
    /* position: H5MD explicit time-dependent element */
    hid_t pg = e < 0 ? -1 : H5Gcreate2(g, "position", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    CP_H5(pg, "writing /particles/posts");
    hsize_t inner[2] = {(hsize_t)o->n_beads, 3};
    hsize_t rows = (hsize_t)(4096 / (o->n_beads * 3) + 1);
    o->pos_value = extendible(pg, "value", H5T_IEEE_F64LE, 3, inner, rows);
    o->pos_step = extendible(pg, "step", H5T_STD_I64LE, 1, NULL, 512);
    o->pos_time = extendible(pg, "time", H5T_IEEE_F64LE, 1, NULL, 512);
    e = (o->pos_value < 0 || o->pos_step < 0 || o->pos_time < 0) ? -1 : 0;
    if (e >= 0) e = attr_str(o->pos_value, "unit", "m");
    if (e >= 0) e = attr_str(o->pos_time, "unit", "s");
    H5Gclose(pg);
    CP_H5(e, "creating /particles/posts/position");
    return CP_OK;
}

void cp_output_sibling(const char *path, const char *suffix, char *out, size_t n)
{
    size_t L = strlen(path);
    if (L > 3 && strcmp(path + L - 3, ".h5") == 0)
        snprintf(out, n, "%.*s%s", (int)(L - 3), path, suffix);
    else if (L > 5 && strcmp(path + L - 5, ".hdf5") == 0)
        snprintf(out, n, "%.*s%s", (int)(L - 5), path, suffix);
    else snprintf(out, n, "%s%s", path, suffix);
}

static cp_status write_xmf(cp_output *o, cp_msg *msg);

/* the temporary names a killed writer can leave: PATH.tmp (publish) and those
 * of earlier versions (.creating.tmp, .restart.tmp); never read, removed */
static void unlink_leftovers(const char *path)
{
    static const char *const ext[] = {".tmp", ".creating.tmp", ".restart.tmp"};
    for (int i = 0; i < 3; i++) {
        char p[PATH_MAX_ + 32];
        snprintf(p, sizeof p, "%s%s", path, ext[i]);
        unlink(p);
    }
}

/* A new output object for path: names, geometry and the posts of in (their
 * bead counts must be >= 1). The file itself is the caller's to open. */
static cp_status output_new(const char *path, const cp_output_info *in, cp_output **out,
                            cp_msg *msg)
{
    *out = NULL;
    cp_output *o = calloc(1, sizeof *o);
    if (!o) return cp_fail(msg, CP_ERR_NOMEM, "output: out of memory");
    o->file = o->pos_value = o->pos_step = o->pos_time = -1;
    snprintf(o->path, sizeof o->path, "%s", path);
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp", path);
    snprintf(o->mem, sizeof o->mem, "%s.inmemory", path);
    cp_output_sibling(path, ".xmf", o->xmf, sizeof o->xmf);
    const char *base = strrchr(path, '/');
    snprintf(o->h5name, sizeof o->h5name, "%s", base ? base + 1 : path);
    cp_output_sibling(path, ".fields", o->snapdir, sizeof o->snapdir);
    base = strrchr(o->snapdir, '/');
    snprintf(o->snapname, sizeof o->snapname, "%s", base ? base + 1 : o->snapdir);
    memcpy(o->n, in->n, sizeof o->n);
    memcpy(o->origin, in->origin, sizeof o->origin);
    o->dx = in->dx;
    o->n_posts = in->n_posts;
    if (o->n_posts > 0) {
        o->beads = malloc((size_t)o->n_posts * sizeof *o->beads);
        o->post_names = calloc((size_t)o->n_posts, sizeof *o->post_names);
        if (!o->beads || !o->post_names) {
            cp_output_close(&o, NULL);
            return cp_fail(msg, CP_ERR_NOMEM, "output: out of memory");
        }
        for (int p = 0; p < o->n_posts; p++) {
            if (in->beads[p] < 1) {
                cp_output_close(&o, NULL);
                return cp_fail(msg, CP_ERR_PARAM, "output: post %d has %d beads", p, in->beads[p]);
            }
            o->beads[p] = in->beads[p];
            o->n_beads += in->beads[p];
            if (in->post_names && in->post_names[p])
                snprintf(o->post_names[p], CP_NAME_MAX, "%s", in->post_names[p]);
            else snprintf(o->post_names[p], CP_NAME_MAX, "post%d", p);
        }
    }
    *out = o;
    return CP_OK;
}

cp_status cp_output_create(cp_output **out, const char *path, const cp_output_info *in,
                           cp_msg *msg)
{
    *out = NULL;
    if (!in) return cp_fail(msg, CP_ERR_PARAM, "output: no info");
    for (int i = 0; i < 3; i++)
        if (in->n[i] < 1)
            return cp_fail(msg, CP_ERR_PARAM, "output: lattice size %d x %d x %d is empty",
                           in->n[0], in->n[1], in->n[2]);
    if (!(in->dx > 0)) return cp_fail(msg, CP_ERR_PARAM, "output: dx = %g m must be > 0", in->dx);
    if (in->n_posts < 0 || (in->n_posts > 0 && (!in->beads || !in->bead_radius)))
        return cp_fail(msg, CP_ERR_PARAM, "output: %d posts need beads[] and bead_radius[]",
                       in->n_posts);
    CP_TRY(cp_output_check_writable(path, msg));
    h5_start();

    cp_output *o;
    CP_TRY(output_new(path, in, &o, msg));

    hid_t fapl = run_file_access(in->libver_latest), fcpl = file_create();
    unlink_leftovers(path);
    o->file = H5Fcreate(o->mem, H5F_ACC_TRUNC, fcpl, fapl); /* in memory: the name is a label */
    H5Pclose(fapl);
    H5Pclose(fcpl);
    cp_status s = o->file < 0 ? h5_fail(msg, path, "creating the file (in memory)") : CP_OK;
    if (s == CP_OK) s = write_root(o, in, msg);
    if (s == CP_OK && o->n_posts > 0) s = write_h5md(o, in, msg);
    if (s == CP_OK) s = write_xmf(o, msg);
    if (s != CP_OK) {
        cp_output_close(&o, NULL); /* not publishable: nothing reaches the disk */
        return s;
    }
    o->publishable = o->dirty = 1; /* PATH is replaced by the first publish */
    *out = o;
    return CP_OK;
}

/* ---- time series ------------------------------------------------------------ */
cp_status cp_output_define_timeseries(cp_output *o, const cp_output_column *cols, int n,
                                      cp_msg *msg)
{
    if (!o) return cp_fail(msg, CP_ERR_STATE, "output: NULL");
    if (o->cols) return cp_fail(msg, CP_ERR_STATE, "output: time series already declared");
    if (n < 1 || !cols) return cp_fail(msg, CP_ERR_PARAM, "output: no time-series columns");
    const char **names = malloc((size_t)n * sizeof *names);
    o->cols = malloc((size_t)n * sizeof *o->cols);
    if (!names || !o->cols) {
        free(names);
        return cp_fail(msg, CP_ERR_NOMEM, "output: out of memory");
    }
    for (int i = 0; i < n; i++) {
        const char *nm = cols[i].name;
        int bad = !nm || !nm[0] || strchr(nm, '/') || strcmp(nm, ".") == 0;
        for (int j = 0; !bad && j < i; j++) bad = strcmp(names[j], nm) == 0;
        if (bad) {
            free(names);
            free(o->cols);
            o->cols = NULL;
            return cp_fail(msg, CP_ERR_PARAM,
                           "output: time-series column %d name '%s' is empty, has '/' or repeats",
                           i, nm ? nm : "(null)");
        }
        names[i] = nm;
    }
    hid_t g = H5Gcreate2(o->file, "timeseries", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t e = g < 0 ? -1 : attr_strs(g, "columns", n, names);
    free(names);
    o->ncols = 0;
    for (int i = 0; e >= 0 && i < n; i++) {
        o->cols[i] = extendible(g, cols[i].name, H5T_IEEE_F64LE, 1, NULL, 512);
        if (o->cols[i] < 0) { e = -1; break; }
        o->ncols++;
        e = attr_str(o->cols[i], "unit", cols[i].unit ? cols[i].unit : "1");
        if (e >= 0) e = attr_str(o->cols[i], "description", cols[i].description);
        if (e >= 0) e = attr_i64(o->cols[i], "column", i);
    }
    if (g >= 0) H5Gclose(g);
    CP_H5(e, "creating /timeseries");
    o->dirty = 1;
    return CP_OK;
}

cp_status cp_output_append_row(cp_output *o, const double *values, cp_msg *msg)
{
    if (!o || !o->cols)
        return cp_fail(msg, CP_ERR_STATE, "output: append_row before define_timeseries");
    for (int i = 0; i < o->ncols; i++)
        CP_H5(append(o->cols[i], H5T_NATIVE_DOUBLE, 1, NULL, (hsize_t)o->rows, &values[i]),
                "appending a time-series row");
    o->rows++;
    o->dirty = 1;
    /* Published now unless that would spend more than PUBLISH_SHARE of the wall
     * time since the last publish (each one rewrites the whole file: publishing
     * every row of a long run with rows every few milliseconds, as in the tests,
     * would cost O(rows^2)); the rows held back are the segment a kill can lose. */
    if (o->published && now_s() - o->t_pub < o->pub_cost / PUBLISH_SHARE) return CP_OK;
    return publish(o, o->snaps, msg);
}

cp_status cp_output_write_beads(cp_output *o, long step, double time, const double *pos,
                                cp_msg *msg)
{
    if (!o || o->n_posts == 0)
        return cp_fail(msg, CP_ERR_STATE, "output: bead positions written but the run has no posts");
    hsize_t inner[2] = {(hsize_t)o->n_beads, 3};
    long long st = step;
    CP_H5(append(o->pos_value, H5T_NATIVE_DOUBLE, 3, inner, (hsize_t)o->frames, pos),
            "appending bead positions");
    CP_H5(append(o->pos_step, H5T_NATIVE_LLONG, 1, NULL, (hsize_t)o->frames, &st),
            "appending bead positions");
    CP_H5(append(o->pos_time, H5T_NATIVE_DOUBLE, 1, NULL, (hsize_t)o->frames, &time),
            "appending bead positions");
    o->frames++;
    o->dirty = 1;
    return CP_OK;
}

cp_status cp_output_flush(cp_output *o, cp_msg *msg)
{
    if (!o) return cp_fail(msg, CP_ERR_STATE, "output: NULL");
    return publish(o, o->snaps, msg);
}

long cp_output_rows(const cp_output *o) { return o ? o->rows : 0; }
long cp_output_snapshots(const cp_output *o) { return o ? o->snaps : 0; }
long cp_output_frames(const cp_output *o) { return o ? o->frames : 0; }
long cp_output_lost_snapshots(const cp_output *o) { return o ? o->lost : 0; }
long cp_output_published_rows(const cp_output *o) { return o ? o->pub_rows : 0; }
const char *cp_output_xdmf_path(const cp_output *o) { return o ? o->xmf : NULL; }
const char *cp_output_snapshot_dir(const cp_output *o) { return o ? o->snapdir : NULL; }

/* ---- snapshots and XDMF ------------------------------------------------------ */
/* growable string */
typedef struct {
    char *s;
    size_t n, cap;
    int oom;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    if (b->oom) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        size_t room = b->cap - b->n;
        int k = vsnprintf(b->s ? b->s + b->n : NULL, room, fmt, ap);
        va_end(ap);
        if (k < 0) { b->oom = 1; return; }
        if ((size_t)k < room) { b->n += (size_t)k; return; }
        size_t cap = (b->cap + (size_t)k + 1) * 2;
        char *p = realloc(b->s, cap);
        if (!p) { b->oom = 1; return; }
        b->s = p;
        b->cap = cap;
    }
}

/* XML-escape the few characters a name may hold */
static const char *xesc(const char *in, char *buf, size_t n)
{
    size_t k = 0;
    for (; *in && k + 7 < n; in++) {
        const char *r = *in == '&' ? "&amp;" : *in == '<' ? "&lt;" : *in == '>' ? "&gt;"
                        : *in == '"' ? "&quot;" : NULL;
        if (r) { memcpy(buf + k, r, strlen(r)); k += strlen(r); }
        else buf[k++] = *in;
    }
    buf[k] = 0;
    return buf;
}

static cp_status write_xmf(cp_output *o, cp_msg *msg)
{
    char tmp[PATH_MAX_ + 16];
    snprintf(tmp, sizeof tmp, "%s.tmp", o->xmf);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return cp_fail(msg, CP_ERR_IO, "XDMF file '%s': cannot create: %s", tmp, strerror(errno));
    fprintf(f, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
               "<Xdmf Version=\"2.0\">\n <Domain>\n"
               "  <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for (long i = 0; i < o->snaps; i++)
        if (o->snap_xml[i]) fputs(o->snap_xml[i], f); /* NULL: lost (reopen) */
    fprintf(f, "  </Grid>\n </Domain>\n</Xdmf>\n");
    int err = ferror(f) ? EIO : 0;
    if (fflush(f) != 0 && !err) err = errno;
    if (fsync(fileno(f)) != 0 && !err && errno != EINVAL) err = errno;
    if (fclose(f) != 0 && !err) err = errno;
    if (err) {
        unlink(tmp);
        return cp_fail(msg, CP_ERR_IO, "XDMF file '%s': writing failed: %s", tmp, strerror(err));
    }
    if (rename(tmp, o->xmf) != 0) {
        err = errno;
        unlink(tmp);
        return cp_fail(msg, CP_ERR_IO, "XDMF file: renaming '%s' to '%s' failed: %s", tmp, o->xmf,
                       strerror(err));
    }
    return CP_OK;
}

/* the XDMF grid of snapshot idx */
static char *snap_xml(const cp_output *o, long idx, double time, const cp_output_field *f, int nf,
                      const char *file_ref)
{
    sbuf b = {0};
    char e1[256], e2[PATH_MAX_ * 2], e3[PATH_MAX_ * 2];
    const char *h5 = xesc(o->h5name, e2, sizeof e2);
    const char *sd = xesc(file_ref, e3, sizeof e3); /* the fields and beads: the snapshot's file */
    int nx = o->n[0], ny = o->n[1], nz = o->n[2];
    sb_printf(&b, "   <Grid Name=\"snapshot_%06ld\" GridType=\"Collection\" "
                  "CollectionType=\"Spatial\">\n    <Time Value=\"%.17g\"/>\n", idx, time);
    sb_printf(&b, "    <Grid Name=\"fluid\" GridType=\"Uniform\">\n"
                  "     <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"%d %d %d\"/>\n"
                  "     <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
                  "      <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
                  "Format=\"XML\">%.17g %.17g %.17g</DataItem>\n"
                  "      <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
                  "Format=\"XML\">%.17g %.17g %.17g</DataItem>\n     </Geometry>\n",
              nz, ny, nx, o->origin[2] + 0.5 * o->dx, o->origin[1] + 0.5 * o->dx,
              o->origin[0] + 0.5 * o->dx, o->dx, o->dx, o->dx);
    for (int i = 0; i < nf; i++) {
        const char *nm = xesc(f[i].name, e1, sizeof e1);
        int prec = f[i].dtype == CP_OUT_F32 ? 4 : 8;
        if (f[i].ncomp == 3)
            sb_printf(&b, "     <Attribute Name=\"%s\" AttributeType=\"Vector\" Center=\"Node\">\n"
                          "      <DataItem Dimensions=\"%d %d %d 3\" NumberType=\"Float\" "
                          "Precision=\"%d\" Format=\"HDF\">%s:/fields/%06ld/%s</DataItem>\n"
                          "     </Attribute>\n", nm, nz, ny, nx, prec, sd, idx, nm);
        else
            sb_printf(&b, "     <Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                          "      <DataItem Dimensions=\"%d %d %d\" NumberType=\"Float\" "
                          "Precision=\"%d\" Format=\"HDF\">%s:/fields/%06ld/%s</DataItem>\n"
                          "     </Attribute>\n", nm, nz, ny, nx, prec, sd, idx, nm);
    }
    sb_printf(&b, "    </Grid>\n");
    for (int p = 0, off = 0; p < o->n_posts; off += o->beads[p], p++) {
        int nb = o->beads[p];
        sb_printf(&b, "    <Grid Name=\"%s\" GridType=\"Uniform\">\n"
                      "     <Topology TopologyType=\"Polyline\" NodesPerElement=\"%d\" "
                      "NumberOfElements=\"1\"/>\n"
                      "     <Geometry GeometryType=\"XYZ\">\n"
                      "      <DataItem ItemType=\"HyperSlab\" Dimensions=\"%d 3\" "
                      "Type=\"HyperSlab\">\n"
                      "       <DataItem Dimensions=\"3 2\" NumberType=\"Int\" Format=\"XML\">"
                      "%d 0 1 1 %d 3</DataItem>\n"
                      "       <DataItem Dimensions=\"%d 3\" NumberType=\"Float\" Precision=\"8\" "
                      "Format=\"HDF\">%s:/fields/%06ld/bead_position</DataItem>\n"
                      "      </DataItem>\n     </Geometry>\n"
                      "     <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                      "      <DataItem ItemType=\"HyperSlab\" Dimensions=\"%d\" "
                      "Type=\"HyperSlab\">\n"
                      "       <DataItem Dimensions=\"3 1\" NumberType=\"Int\" Format=\"XML\">"
                      "%d 1 %d</DataItem>\n"
                      "       <DataItem Dimensions=\"%d\" NumberType=\"Float\" Precision=\"8\" "
                      "Format=\"HDF\">%s:/particles/posts/radius</DataItem>\n"
                      "      </DataItem>\n     </Attribute>\n    </Grid>\n",
                  xesc(o->post_names[p], e1, sizeof e1), nb, nb, off, nb, o->n_beads, sd, idx,
                  nb, off, nb, o->n_beads, h5);
    }
    sb_printf(&b, "   </Grid>\n");
    if (b.oom) {
        free(b.s);
        return NULL;
    }
    return b.s;
}

/* ---- snapshot files ----------------------------------------------------------
 * Snapshot k is a file of its own, PREFIX.fields/NNNNNN.h5, holding the group
 * /fields/NNNNNN (the names of the run file, so a reader may open either); the
 * run file's /fields/NNNNNN is an external link to it. The file is written as
 * NNNNNN.h5.tmp, closed, fsynced, renamed and the folder fsynced, and never
 * written again: a kill leaves it complete or absent (a .tmp at most), which
 * HDF5 cannot promise for groups inside one file (a SIGKILL can tear a
 * multi-page metadata write, driver/README.md crash consistency). */

/* write the group /fields/NNNNNN of one snapshot into file fh */
static herr_t snap_contents(const cp_output *o, hid_t fh, long idx, long step, double time,
                            const cp_output_field *f, int nf, const double *bead_pos, int *oom)
{
    char name[32];
    snprintf(name, sizeof name, "%06ld", idx);
    if (attr_str(fh, "run_file", o->h5name) < 0 || attr_i64(fh, "snapshot", idx) < 0) return -1;
    hid_t F = H5Gcreate2(fh, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t g = F < 0 ? -1 : H5Gcreate2(F, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (F >= 0) H5Gclose(F);
    if (g < 0) return -1;
    herr_t e = attr_f64(g, "time", time);
    if (e >= 0) e = attr_str(g, "time_unit", "s");
    if (e >= 0) e = attr_i64(g, "step", step);
    size_t nc = (size_t)o->n[0] * (size_t)o->n[1] * (size_t)o->n[2];
    for (int i = 0; e >= 0 && i < nf; i++) {
        hsize_t dims[4] = {(hsize_t)o->n[2], (hsize_t)o->n[1], (hsize_t)o->n[0], 3};
        int f32 = f[i].dtype == CP_OUT_F32;
        hid_t ft = f32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
        hid_t mt = f32 ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE;
        size_t es = f32 ? sizeof(float) : sizeof(double);
        if (f[i].ncomp == 1) {
            e = write_full(g, f[i].name, ft, mt, 3, dims, f[i].data[0]);
        } else {
            /* interleave the three component arrays into [nz][ny][nx][3] */
            char *buf = malloc(3 * nc * es);
            if (!buf) {
                *oom = i + 1;
                e = -1;
                break;
            }
            for (int c = 0; c < 3; c++) {
                const char *src = f[i].data[c];
                for (size_t k = 0; k < nc; k++) memcpy(buf + (3 * k + (size_t)c) * es, src + k * es, es);
            }
            e = write_full(g, f[i].name, ft, mt, 4, dims, buf);
            free(buf);
        }
        if (e >= 0) {
            hid_t d = H5Dopen2(g, f[i].name, H5P_DEFAULT);
            e = d < 0 ? -1 : attr_str(d, "unit", f[i].unit ? f[i].unit : "1");
            if (d >= 0) H5Dclose(d);
        }
    }
    if (e >= 0 && o->n_posts > 0) {
        hsize_t bd[2] = {(hsize_t)o->n_beads, 3};
        e = write_full(g, "bead_position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 2, bd, bead_pos);
        if (e >= 0) {
            hid_t d = H5Dopen2(g, "bead_position", H5P_DEFAULT);
            e = d < 0 ? -1 : attr_str(d, "unit", "m");
            if (d >= 0) H5Dclose(d);
        }
    }
    H5Gclose(g);
    return e;
}

static void snap_file_path(const cp_output *o, long idx, char *out, size_t n)
{
    snprintf(out, n, "%s/%06ld.h5", o->snapdir, idx);
}

/* Snapshot idx as the file PREFIX.fields/NNNNNN.h5, atomically (see above).
 * On failure nothing of it is left: the .tmp is unlinked. */
static cp_status write_snap_file(cp_output *o, long idx, long step, double time,
                                 const cp_output_field *f, int nf, const double *bead_pos,
                                 cp_msg *msg)
{
    char fin[PATH_MAX_ + 32], tmp[PATH_MAX_ + 40], what[PATH_MAX_ + 80];
    snap_file_path(o, idx, fin, sizeof fin);
    snprintf(tmp, sizeof tmp, "%s.tmp", fin);
    if (mkdir(o->snapdir, 0777) == 0) {
        char dir[PATH_MAX_];
        dir_of(o->path, dir, sizeof dir); /* the folder of the run file and of PREFIX.fields */
        fsync_path(dir); /* the new folder's entry; some file systems refuse fsync on folders */
    } else if (errno != EEXIST) {
        return cp_fail(msg, CP_ERR_IO, "run file '%s': cannot create the snapshot folder '%s': %s",
                       o->path, o->snapdir, strerror(errno));
    }
    struct stat st;
    if (stat(o->snapdir, &st) != 0 || !S_ISDIR(st.st_mode))
        return cp_fail(msg, CP_ERR_IO, "run file '%s': the snapshot folder '%s' is not a folder",
                       o->path, o->snapdir);
    hid_t fapl = file_access(0);
    H5Pset_fclose_degree(fapl, H5F_CLOSE_SEMI); /* H5Fclose fails if an object stayed open */
    h5_reason rec = {{0}, 0};
    H5Eset_auto2(H5E_DEFAULT, h5_record, &rec);
    hid_t fh = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    snprintf(what, sizeof what, "writing snapshot file '%s'", tmp);
    int oom = 0;
    herr_t e = fh < 0 ? -1 : snap_contents(o, fh, idx, step, time, f, nf, bead_pos, &oom);
    if (e >= 0 && H5Fflush(fh, H5F_SCOPE_LOCAL) < 0) e = -1;
    cp_status s = CP_OK;
    if (oom) s = cp_fail(msg, CP_ERR_NOMEM, "output: out of memory for field '%s'", f[oom - 1].name);
    else if (e < 0) s = h5_fail_rec(msg, o->path, what, &rec);
    if (fh >= 0 && H5Fclose(fh) < 0 && s == CP_OK) s = h5_fail_rec(msg, o->path, what, &rec);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    H5Eclear2(H5E_DEFAULT);
    if (s == CP_OK) {
        int err = fsync_path(tmp);
        if (err) s = cp_fail(msg, CP_ERR_IO, "run file '%s': syncing snapshot file '%s' failed: %s",
                             o->path, tmp, strerror(err));
    }
    if (s == CP_OK && rename(tmp, fin) != 0)
        s = cp_fail(msg, CP_ERR_IO, "run file '%s': renaming snapshot file '%s' to '%s' failed: %s",
                    o->path, tmp, fin, strerror(errno));
    if (s != CP_OK) {
        unlink(tmp); /* (disk full, say) no partial snapshot file is left */
        return s;
    }
    fsync_path(o->snapdir); /* the rename; some file systems refuse fsync on folders */
    return CP_OK;
}

/* Remove the snapshot files numbered >= keep and any NNNNNN.h5.tmp from the
 * folder: those of a run that was replaced (create) or of the part of a run
 * after its checkpoint (reopen). Other files are left alone; a failed unlink
 * only leaves a file no link and no XDMF entry refers to. */
static void prune_snapshots(const cp_output *o, long keep)
{
    DIR *d = opendir(o->snapdir);
    if (!d) return;
    int removed = 0;
    for (struct dirent *e; (e = readdir(d));) {
        const char *nm = e->d_name;
        int digits = 0;
        while (digits < 6 && nm[digits] >= '0' && nm[digits] <= '9') digits++;
        if (digits != 6) continue;
        int tmp = strcmp(nm + 6, ".h5.tmp") == 0;
        if (!tmp && strcmp(nm + 6, ".h5") != 0) continue;
        if (!tmp && strtol(nm, NULL, 10) < keep) continue;
        char p[PATH_MAX_ + 300];
        snprintf(p, sizeof p, "%s/%s", o->snapdir, nm);
        if (unlink(p) == 0) removed = 1;
    }
    closedir(d);
    if (removed) fsync_path(o->snapdir);
}

/* the external link /fields/NNNNNN -> PREFIX.fields/NNNNNN.h5:/fields/NNNNNN in
 * file (relative: the run file and its folder move together) */
static herr_t snap_link(const cp_output *o, hid_t file, long idx)
{
    char name[32], target[PATH_MAX_ + 32], obj[48];
    snprintf(name, sizeof name, "%06ld", idx);
    snprintf(target, sizeof target, "%s/%06ld.h5", o->snapname, idx);
    snprintf(obj, sizeof obj, "/fields/%06ld", idx);
    hid_t F = H5Lexists(file, "fields", H5P_DEFAULT) > 0
                  ? H5Gopen2(file, "fields", H5P_DEFAULT)
                  : H5Gcreate2(file, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (F < 0) return -1;
    herr_t e = H5Lcreate_external(target, obj, F, name, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(F);
    return e;
}

cp_status cp_output_snapshot(cp_output *o, long step, double time, const cp_output_field *f,
                             int nf, const double *bead_pos, cp_msg *msg)
{
    if (!o) return cp_fail(msg, CP_ERR_STATE, "output: NULL");
    if (o->n_posts > 0 && !bead_pos)
        return cp_fail(msg, CP_ERR_PARAM, "output: snapshot needs the bead positions");
    for (int i = 0; i < nf; i++) {
        const char *nm = f[i].name;
        if (!nm || !nm[0] || strchr(nm, '/') || strcmp(nm, "bead_position") == 0 ||
            (f[i].ncomp != 1 && f[i].ncomp != 3) || !f[i].data[0] ||
            (f[i].ncomp == 3 && (!f[i].data[1] || !f[i].data[2])))
            return cp_fail(msg, CP_ERR_PARAM,
                           "output: snapshot field %d ('%s') needs a name without '/', ncomp 1 "
                           "or 3 and that many arrays", i, nm ? nm : "(null)");
    }
    if (o->snaps == o->cap_snaps) {
        long cap = o->cap_snaps ? 2 * o->cap_snaps : 64;
        char **p = realloc(o->snap_xml, (size_t)cap * sizeof *p);
        if (!p) return cp_fail(msg, CP_ERR_NOMEM, "output: out of memory");
        o->snap_xml = p;
        o->cap_snaps = cap;
    }
    CP_TRY(write_snap_file(o, o->snaps, step, time, f, nf, bead_pos, msg));
    if (snap_link(o, o->file, o->snaps) < 0) {
        char what[PATH_MAX_ + 64];
        snprintf(what, sizeof what, "linking snapshot file '%s/%06ld.h5'", o->snapdir, o->snaps);
        return h5_fail(msg, o->path, what);
    }
    o->dirty = 1;
    cp_status ps = publish(o, o->snaps + 1, msg);
    if (ps != CP_OK) {
        /* (disk full, say) the image on disk is the previous one; the link is taken
         * out of the file in memory again, so that the number is reused. The
         * snapshot file is complete and stays (the folder may hold one file more
         * than the links) */
        char full[48];
        snprintf(full, sizeof full, "fields/%06ld", o->snaps);
        H5Ldelete(o->file, full, H5P_DEFAULT);
        H5Eclear2(H5E_DEFAULT);
        return ps;
    }
    char ref[PATH_MAX_ + 32];
    snprintf(ref, sizeof ref, "%s/%06ld.h5", o->snapname, o->snaps);
    char *xml = snap_xml(o, o->snaps, time, f, nf, ref);
    if (!xml) return cp_fail(msg, CP_ERR_NOMEM, "output: out of memory");
    o->snap_xml[o->snaps++] = xml;
    return write_xmf(o, msg);
}

cp_status cp_output_close(cp_output **op, cp_msg *msg)
{
    if (!op || !*op) return CP_OK;
    cp_output *o = *op;
    cp_status s = CP_OK;
    for (int i = 0; i < o->ncols; i++) H5Dclose(o->cols[i]);
    if (o->pos_value >= 0) H5Dclose(o->pos_value);
    if (o->pos_step >= 0) H5Dclose(o->pos_step);
    if (o->pos_time >= 0) H5Dclose(o->pos_time);
    /* the last image (also after an earlier failure: it may fit now) */
    if (o->file >= 0 && o->publishable) s = publish(o, o->snaps, msg);
    if (o->file >= 0 && H5Fclose(o->file) < 0 && s == CP_OK) s = h5_fail(msg, o->path, "closing");
    H5Eclear2(H5E_DEFAULT);
    free(o->img);
    for (long i = 0; i < o->snaps; i++) free(o->snap_xml[i]);
    free(o->snap_xml);
    free(o->cols);
    free(o->beads);
    free(o->post_names);
    free(o);
    *op = NULL;
    return s;
}

/* ---- attributes after creation ---------------------------------------------- */
/* Open the group at path ("/" or "analysis/passive"), creating missing levels. */
static hid_t open_group_path(hid_t file, const char *path)
{
    hid_t g = H5Gopen2(file, "/", H5P_DEFAULT);
    char buf[512];
    snprintf(buf, sizeof buf, "%s", path ? path : "/");
    char *save = NULL;
    for (char *tok = strtok_r(buf, "/", &save); g >= 0 && tok; tok = strtok_r(NULL, "/", &save)) {
        hid_t n = H5Lexists(g, tok, H5P_DEFAULT) > 0
                      ? H5Gopen2(g, tok, H5P_DEFAULT)
                      : H5Gcreate2(g, tok, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        H5Gclose(g);
        g = n;
    }
    return g;
}

static cp_status set_attr(cp_output *o, const char *group, const char *name, const char *s,
                          double v, cp_msg *msg)
{
    if (!o || !name || !name[0]) return cp_fail(msg, CP_ERR_PARAM, "output: attribute without a name");
    hid_t g = open_group_path(o->file, group);
    CP_H5(g, "opening a group for attributes");
    herr_t e = 0;
    if (H5Aexists(g, name) > 0) e = H5Adelete(g, name);
    if (e >= 0) e = s ? attr_str(g, name, s) : attr_f64(g, name, v);
    H5Gclose(g);
    CP_H5(e, "writing an attribute");
    o->dirty = 1;
    return CP_OK;
}

cp_status cp_output_attr_str(cp_output *o, const char *group, const char *name,
                             const char *value, cp_msg *msg)
{
    return set_attr(o, group, name, value ? value : "", 0.0, msg);
}

cp_status cp_output_attr_f64(cp_output *o, const char *group, const char *name, double value,
                             cp_msg *msg)
{
    return set_attr(o, group, name, NULL, value, msg);
}

/* ---- reopen for a restart ---------------------------------------------------- */
typedef struct {
    cp_output_field f[16];
    char names[16][64];
    int n;
    int bad; /* a dataset that does not read back whole */
} snap_scan;

/* List the fields of a snapshot group for its XDMF entry, reading every
 * dataset (bead_position too) back whole: sc->bad if one does not read. */
static herr_t scan_field(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    (void)info;
    snap_scan *sc = data;
    hid_t d = H5Dopen2(g, name, H5P_DEFAULT);
    if (d < 0) {
        sc->bad = 1;
        return 0;
    }
    hid_t sp = H5Dget_space(d), t = H5Dget_type(d);
    int rank = sp < 0 ? -1 : H5Sget_simple_extent_ndims(sp);
    hssize_t np = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
    size_t es = t < 0 ? 0 : H5Tget_size(t);
    double *buf = np > 0 ? malloc((size_t)np * sizeof *buf) : NULL;
    if (!buf || rank < 1 || es == 0 || H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
        sc->bad = 1;
    free(buf);
    if (t >= 0) H5Tclose(t);
    if (sp >= 0) H5Sclose(sp);
    H5Dclose(d);
    if (strcmp(name, "bead_position") == 0 || sc->n >= 16) return 0;
    cp_output_field *f = &sc->f[sc->n];
    snprintf(sc->names[sc->n], sizeof sc->names[0], "%s", name);
    f->name = sc->names[sc->n];
    f->ncomp = rank == 4 ? 3 : 1;
    f->dtype = es == 4 ? CP_OUT_F32 : CP_OUT_F64;
    sc->n++;
    return 0;
}

/* Read group name of loc back: its time attribute and every dataset. 0 if whole. */
static int read_snap_group(hid_t loc, const char *name, double *time, snap_scan *sc)
{
    memset(sc, 0, sizeof *sc);
    *time = 0;
    hid_t g = H5Gopen2(loc, name, H5P_DEFAULT);
    if (g < 0) return -1;
    hid_t a = H5Aopen(g, "time", H5P_DEFAULT);
    int ok = a >= 0 && H5Aread(a, H5T_NATIVE_DOUBLE, time) >= 0;
    if (a >= 0) H5Aclose(a);
    if (ok && H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, NULL, scan_field, sc) < 0) ok = 0;
    H5Gclose(g);
    return ok && !sc->bad ? 0 : -1;
}

/* Snapshot file idx exists and reads back whole (time, every dataset). 0 if so. */
static int read_snap_file(const cp_output *o, long idx, double *time, snap_scan *sc)
{
    char p[PATH_MAX_ + 32], nm[48];
    snap_file_path(o, idx, p, sizeof p);
    snprintf(nm, sizeof nm, "fields/%06ld", idx);
    if (access(p, R_OK) != 0) return -1;
    hid_t fh = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (fh < 0) return -1;
    int r = read_snap_group(fh, nm, time, sc);
    if (H5Fclose(fh) < 0) r = -1;
    H5Eclear2(H5E_DEFAULT);
    return r;
}

/* ---- reopen, crash-safe -----------------------------------------------------
 * The run file on disk is never modified at a restart: it is read and rebuilt
 * in memory (root attributes, every root object but /fields copied, /fields
 * rebuilt as links to the checkpoint's snapshot files, time series and
 * trajectories cut to the checkpoint's counts), then published over PATH
 * (tmp + fsync + rename); then the snapshot files after the checkpoint are
 * removed. A kill at any moment leaves either the old file or the new one.
 * (Truncating and deleting in place was not safe: a SIGKILL during it, or
 * during the first writes after it that reuse the freed space, lost
 * snapshots the checkpoint counts — seen in CI, tests/run run_faults_kills.)
 * The copy costs one read and one write of the run file per restart. */

static herr_t copy_attr(hid_t src, const char *name, const H5A_info_t *info, void *data)
{
    (void)info;
    hid_t dst = *(hid_t *)data;
    hid_t a = H5Aopen(src, name, H5P_DEFAULT);
    if (a < 0) return -1;
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    hssize_t np = sp < 0 ? -1 : H5Sget_simple_extent_npoints(sp);
    size_t ts = t < 0 ? 0 : H5Tget_size(t);
    herr_t e = (t < 0 || np < 0 || ts == 0) ? -1 : 0;
    void *buf = e < 0 ? NULL : calloc((size_t)(np ? np : 1), ts);
    if (!buf) e = -1;
    int vlen = e >= 0 && (H5Tis_variable_str(t) > 0 || H5Tdetect_class(t, H5T_VLEN) > 0);
    if (e >= 0) e = H5Aread(a, t, buf);
    if (e >= 0) {
        hid_t b = H5Acreate2(dst, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
        e = b < 0 ? -1 : H5Awrite(b, t, buf);
        if (b >= 0) H5Aclose(b);
        if (vlen) H5Dvlen_reclaim(t, sp, H5P_DEFAULT, buf);
    }
    free(buf);
    if (sp >= 0) H5Sclose(sp);
    if (t >= 0) H5Tclose(t);
    H5Aclose(a);
    return e;
}

/* Copy object name of src into dst. Groups are rebuilt member by member and
 * every object's attributes are copied by copy_attr: HDF5 1.10.8's H5Ocopy
 * dereferences a NULL pointer when it copies dense-stored (> 8) attributes of
 * variable-length type (the /analysis groups have ~20). */
static herr_t copy_tree(hid_t src, const char *name, hid_t dst, hsize_t keep);
#define CP_KEEP_ALL ((hsize_t)-1) /* copy_tree's keep: every row */

typedef struct {
    hid_t dst;
    hsize_t keep;
} member_ctx;

static herr_t copy_member(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    (void)info;
    const member_ctx *m = data;
    return copy_tree(g, name, m->dst, m->keep);
}

/* A dataset that grows along its first axis (a time series column, a
 * trajectory), copied by reading and writing its first `keep` rows in blocks,
 * not by H5Ocopy: a kill inside the flush that extended it can leave its
 * last chunk's address past the end of the file, and HDF5 1.10's H5Ocopy
 * then crashes (SIGSEGV in H5T_close_real; run_faults_kills, seed 126 of two
 * concurrent runs), where reading the rows before it works. The restart keeps
 * only the checkpoint's rows, which were flushed before the kill. Returns 1
 * when the dataset is not of that kind (the caller copies it whole). */
static int copy_rows(hid_t src, const char *name, hid_t dst, hsize_t keep, herr_t *e)
{
    hid_t d = H5Dopen2(src, name, H5P_DEFAULT);
    if (d < 0) {
        *e = -1;
        return 0;
    }
    hid_t sp = H5Dget_space(d), dcpl = H5Dget_create_plist(d), t = H5Dget_type(d);
    hsize_t dims[8], maxd[8];
    int rank = sp < 0 ? -1 : H5Sget_simple_extent_ndims(sp);
    int grows = rank >= 1 && rank <= 8 && dcpl >= 0 && t >= 0 &&
                H5Pget_layout(dcpl) == H5D_CHUNKED && H5Tis_variable_str(t) == 0 &&
                H5Tdetect_class(t, H5T_VLEN) == 0 &&
                H5Sget_simple_extent_dims(sp, dims, maxd) == rank && maxd[0] == H5S_UNLIMITED;
    if (!grows) {
        if (t >= 0) H5Tclose(t);
        if (dcpl >= 0) H5Pclose(dcpl);
        if (sp >= 0) H5Sclose(sp);
        H5Dclose(d);
        H5Eclear2(H5E_DEFAULT);
        return 1;
    }
    const hsize_t n = dims[0] < keep ? dims[0] : keep;
    hsize_t nd[8];
    for (int k = 0; k < rank; k++) nd[k] = dims[k];
    nd[0] = n;
    hid_t dsp = H5Screate_simple(rank, nd, maxd);
    hid_t o = dsp < 0 ? -1 : H5Dcreate2(dst, name, t, dsp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    herr_t err = o < 0 ? -1 : 0;
    size_t row = H5Tget_size(t);
    for (int k = 1; k < rank; k++) row *= (size_t)dims[k];
    const hsize_t block = row ? (hsize_t)(((size_t)4 << 20) / row + 1) : 1;
    void *buf = err < 0 || n == 0 ? NULL : malloc((size_t)(block < n ? block : n) * row);
    if (n > 0 && !buf) err = -1;
    for (hsize_t r0 = 0; err >= 0 && r0 < n; r0 += block) {
        hsize_t start[8] = {0}, cnt[8];
        for (int k = 0; k < rank; k++) cnt[k] = dims[k];
        start[0] = r0;
        cnt[0] = n - r0 < block ? n - r0 : block;
        hid_t ms = H5Screate_simple(rank, cnt, NULL);
        hid_t fs = H5Dget_space(d), ts = H5Dget_space(o);
        err = ms < 0 || fs < 0 || ts < 0 ? -1 : 0;
        if (err >= 0) err = H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL);
        if (err >= 0) err = H5Sselect_hyperslab(ts, H5S_SELECT_SET, start, NULL, cnt, NULL);
        if (err >= 0) err = H5Dread(d, t, ms, fs, H5P_DEFAULT, buf);
        if (err >= 0) err = H5Dwrite(o, t, ms, ts, H5P_DEFAULT, buf);
        if (ms >= 0) H5Sclose(ms);
        if (fs >= 0) H5Sclose(fs);
        if (ts >= 0) H5Sclose(ts);
    }
    free(buf);
    if (o >= 0) H5Dclose(o);
    if (dsp >= 0) H5Sclose(dsp);
    H5Tclose(t);
    H5Pclose(dcpl);
    H5Sclose(sp);
    H5Dclose(d);
    *e = err;
    return 0;
}

static herr_t copy_tree(hid_t src, const char *name, hid_t dst, hsize_t keep)
{
    hid_t so = H5Oopen(src, name, H5P_DEFAULT);
    if (so < 0) return -1;
    herr_t e = 0;
    hid_t dobj = -1;
    H5I_type_t type = H5Iget_type(so);
    if (type == H5I_GROUP) {
        dobj = H5Gcreate2(dst, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        hsize_t idx = 0;
        member_ctx m = {dobj, keep};
        e = dobj < 0 ? -1 : H5Literate(so, H5_INDEX_NAME, H5_ITER_INC, &idx, copy_member, &m);
    } else if (type == H5I_DATASET && copy_rows(src, name, dst, keep, &e) == 0) {
        if (e >= 0) dobj = H5Oopen(dst, name, H5P_DEFAULT);
    } else {
        hid_t ocp = H5Pcreate(H5P_OBJECT_COPY);
        H5Pset_copy_object(ocp, H5O_COPY_WITHOUT_ATTR_FLAG);
        e = H5Ocopy(src, name, dst, name, ocp, H5P_DEFAULT);
        H5Pclose(ocp);
        if (e >= 0) dobj = H5Oopen(dst, name, H5P_DEFAULT);
    }
    hsize_t idx = 0;
    if (e >= 0) e = dobj < 0 ? -1 : H5Aiterate2(so, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, copy_attr, &dobj);
    if (dobj >= 0) H5Oclose(dobj);
    H5Oclose(so);
    return e;
}

typedef struct {
    hid_t dst;
    hsize_t rows, frames; /* the checkpoint's counts */
    char failed[96];
} copy_ctx;

static herr_t copy_root_link(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    (void)info;
    copy_ctx *c = data;
    if (strcmp(name, "fields") == 0) return 0;
    /* growing datasets keep the checkpoint's rows: time series rows, trajectory
     * frames; any other one is copied whole */
    const hsize_t keep = strcmp(name, "timeseries") == 0  ? c->rows
                         : strcmp(name, "particles") == 0 ? c->frames
                                                          : CP_KEEP_ALL;
    if (copy_tree(g, name, c->dst, keep) < 0) {
        snprintf(c->failed, sizeof c->failed, "copying /%s", name);
        return -1;
    }
    return 0;
}

static int fsync_path(const char *path)
{
    int fd = open(path, O_RDONLY);
    if (fd < 0) return errno;
    int err = fsync(fd) != 0 && errno != EINVAL ? errno : 0;
    close(fd);
    return err;
}

/* monotonic wall-clock seconds (the publish policy) */
static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* write n bytes to a new file path and fsync it; 0 or an errno */
static int write_synced(const char *path, const void *buf, size_t n)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return errno;
    int err = 0;
    for (size_t done = 0; !err && done < n;) {
        ssize_t k = write(fd, (const char *)buf + done, n - done);
        if (k < 0 && errno != EINTR) err = errno;
        else if (k > 0) done += (size_t)k;
    }
    if (!err && fsync(fd) != 0 && errno != EINVAL) err = errno;
    if (close(fd) != 0 && !err) err = errno;
    return err;
}

/* Bob Jenkins' lookup3 hash (hashlittle, byte by byte): HDF5's metadata checksum */
#define CP_ROT(x, k) (((x) << (k)) | ((x) >> (32 - (k))))
static uint32_t lookup3(const unsigned char *k, size_t n)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (uint32_t)n;
    for (; n > 12; n -= 12, k += 12) {
        a += k[0] | (uint32_t)k[1] << 8 | (uint32_t)k[2] << 16 | (uint32_t)k[3] << 24;
        b += k[4] | (uint32_t)k[5] << 8 | (uint32_t)k[6] << 16 | (uint32_t)k[7] << 24;
        c += k[8] | (uint32_t)k[9] << 8 | (uint32_t)k[10] << 16 | (uint32_t)k[11] << 24;
        a -= c; a ^= CP_ROT(c, 4);  c += b;
        b -= a; b ^= CP_ROT(a, 6);  a += c;
        c -= b; c ^= CP_ROT(b, 8);  b += a;
        a -= c; a ^= CP_ROT(c, 16); c += b;
        b -= a; b ^= CP_ROT(a, 19); a += c;
        c -= b; c ^= CP_ROT(b, 4);  b += a;
    }
    if (n == 0) return c;
    uint32_t w[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++) w[i / 4] |= (uint32_t)k[i] << (8 * (i % 4));
    a += w[0];
    b += w[1];
    c += w[2];
    c ^= b; c -= CP_ROT(b, 14);
    a ^= c; a -= CP_ROT(c, 11);
    b ^= a; b -= CP_ROT(a, 25);
    c ^= b; c -= CP_ROT(b, 16);
    a ^= c; a -= CP_ROT(c, 4);
    b ^= a; b -= CP_ROT(a, 14);
    c ^= b; c -= CP_ROT(b, 24);
    return c;
}
#undef CP_ROT

/* HDF5 1.10.8's H5Fget_file_image clears the superblock's status flags in the
 * image (so that it opens as a closed file) but keeps the checksum computed
 * with them: a version 2 or 3 superblock then fails "incorrect metadata
 * checksum" (measured: flags 1 in the checksum, 0 in the image). The checksum
 * of the image's superblock (signature 8, version, offset and length sizes,
 * flags, 4 addresses) is computed again here. */
static void image_fix_superblock(unsigned char *img, size_t n)
{
    if (n < 12 || memcmp(img, "\211HDF\r\n\032\n", 8) != 0 || (img[8] != 2 && img[8] != 3)) return;
    const size_t len = 12 + 4 * (size_t)img[9];
    if (len + 4 > n) return;
    const uint32_t sum = lookup3(img, len);
    for (int i = 0; i < 4; i++) img[len + (size_t)i] = (unsigned char)(sum >> (8 * i));
}

/* Publish: the whole image of the in-memory file to PATH.tmp, fsynced, renamed
 * over PATH, the folder fsynced. A kill leaves the previous image or this one,
 * never a mix (HDF5 1.10 updating a file in place could: a kill inside a flush
 * left "truncated file" or "incorrect metadata checksum", issue 19). After the
 * first publish the snapshot files numbered >= keep (an earlier run of this
 * name, whose run file has just been replaced) are removed. On failure (disk
 * full) the .tmp is removed and PATH keeps the previous image. */
static cp_status publish(cp_output *o, long keep, cp_msg *msg)
{
    if (!o->publishable || (o->published && !o->dirty)) return CP_OK;
    const double t0 = now_s();
    CP_H5(H5Fflush(o->file, H5F_SCOPE_GLOBAL), "flushing (in memory)");
    ssize_t n = H5Fget_file_image(o->file, NULL, 0);
    CP_H5(n, "taking the file image");
    if ((size_t)n > o->img_cap) {
        void *p = realloc(o->img, (size_t)n + ((size_t)n >> 2));
        if (!p) return cp_fail(msg, CP_ERR_NOMEM, "output: out of memory for the file image");
        o->img = p;
        o->img_cap = (size_t)n + ((size_t)n >> 2);
    }
    CP_H5(H5Fget_file_image(o->file, o->img, (size_t)n), "taking the file image");
    image_fix_superblock(o->img, (size_t)n);
    int err = write_synced(o->tmp, o->img, (size_t)n);
    if (!err && rename(o->tmp, o->path) != 0) err = errno;
    if (err) {
        unlink(o->tmp);
        return cp_fail(msg, CP_ERR_IO, "run file '%s': writing it (as '%s') failed: %s", o->path,
                       o->tmp, strerror(err));
    }
    char dir[PATH_MAX_];
    dir_of(o->path, dir, sizeof dir);
    fsync_path(dir); /* the rename; some file systems refuse fsync on folders */
    o->dirty = 0;
    o->pub_rows = o->rows;
    o->pub_frames = o->frames;
    o->t_pub = now_s();
    o->pub_cost = o->t_pub - t0;
    if (!o->published) {
        o->published = 1;
        prune_snapshots(o, keep);
    }
    return CP_OK;
}

/* Rebuild path into a new file in memory (o->file), cut to the counts; index
 * the kept snapshots in o. */
static cp_status rebuild(cp_output *o, const char *path, const cp_output_info *in,
                         const cp_output_column *cols, int ncols, long rows, long frames,
                         long snapshots, cp_msg *msg)
{
    const char *tmp = o->mem; /* the in-memory file's label */
    hid_t src = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (src < 0) return h5_fail(msg, path, "opening the file to continue it");
    hid_t fapl = run_file_access(in->libver_latest), fcpl = file_create();
    hid_t dst = o->file = H5Fcreate(tmp, H5F_ACC_TRUNC, fcpl, fapl);
    H5Pclose(fapl);
    H5Pclose(fcpl);
    cp_status s = CP_OK;
    if (dst < 0) s = h5_fail(msg, tmp, "creating the continued run file (in memory)");
    hid_t sr = -1, dr = -1;
    if (s == CP_OK) {
        sr = H5Gopen2(src, "/", H5P_DEFAULT);
        dr = H5Gopen2(dst, "/", H5P_DEFAULT);
        hsize_t idx = 0;
        if (sr < 0 || dr < 0 || H5Aiterate2(sr, H5_INDEX_NAME, H5_ITER_NATIVE, &idx, copy_attr, &dr) < 0)
            s = h5_fail(msg, path, "copying the root attributes");
    }
    if (s == CP_OK) {
        copy_ctx c = {dr, (hsize_t)rows, (hsize_t)frames, ""};
        hsize_t idx = 0;
        if (H5Literate(sr, H5_INDEX_NAME, H5_ITER_INC, &idx, copy_root_link, &c) < 0)
            s = h5_fail(msg, path, c.failed[0] ? c.failed : "listing the root group");
    }
    /* the checkpoint's snapshots: each whose file exists and reads back whole
     * gets its link again (the old file's /fields is not read: a kill may have
     * torn its metadata, never a renamed snapshot file). One missing or
     * unreadable is dropped: the run goes on without it (counted in o->lost,
     * listed by no XDMF entry) instead of refusing to continue the whole run. */
    if (s == CP_OK && snapshots > 0) {
        /* the old file's /fields only for a run file of an earlier chemopost (no
         * snapshot folder): HDF5 1.10 can crash, not fail, on a /fields torn by a kill */
        struct stat dst_st;
        const int have_dir = stat(o->snapdir, &dst_st) == 0 && S_ISDIR(dst_st.st_mode);
        hid_t SF = !have_dir && H5Lexists(src, "fields", H5P_DEFAULT) > 0
                       ? H5Gopen2(src, "fields", H5P_DEFAULT)
                       : -1;
        hid_t DF = H5Gcreate2(dst, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (DF < 0) s = h5_fail(msg, tmp, "creating /fields");
        for (long i = 0; s == CP_OK && i < snapshots; i++) {
            char nm[32];
            snprintf(nm, sizeof nm, "%06ld", i);
            if (o->snaps == o->cap_snaps) {
                long cap = o->cap_snaps ? 2 * o->cap_snaps : 64;
                char **p = realloc(o->snap_xml, (size_t)cap * sizeof *p);
                if (!p) { s = cp_fail(msg, CP_ERR_NOMEM, "output: out of memory"); break; }
                o->snap_xml = p;
                o->cap_snaps = cap;
            }
            /* the snapshot file; else (a run file of an earlier chemopost, which kept
             * the snapshots inside) a group /fields/NNNNNN of the old file, copied */
            double t = 0;
            snap_scan sc;
            char ref[PATH_MAX_ + 32];
            int ok = 0;
            if (read_snap_file(o, i, &t, &sc) == 0) {
                if (snap_link(o, dst, i) < 0) {
                    s = h5_fail(msg, tmp, "linking a snapshot file");
                    break;
                }
                snprintf(ref, sizeof ref, "%s/%06ld.h5", o->snapname, i);
                ok = 1;
            } else {
                H5L_info_t li;
                H5Eclear2(H5E_DEFAULT);
                if (SF >= 0 && H5Lexists(SF, nm, H5P_DEFAULT) > 0 &&
                    H5Lget_info(SF, nm, &li, H5P_DEFAULT) >= 0 && li.type == H5L_TYPE_HARD) {
                    ok = copy_tree(SF, nm, DF, CP_KEEP_ALL) >= 0 &&
                         read_snap_group(DF, nm, &t, &sc) == 0;
                    if (!ok && H5Lexists(DF, nm, H5P_DEFAULT) > 0) H5Ldelete(DF, nm, H5P_DEFAULT);
                }
                snprintf(ref, sizeof ref, "%s", o->h5name);
            }
            if (!ok) {
                H5Eclear2(H5E_DEFAULT);
                o->lost++;
                o->snap_xml[o->snaps++] = NULL;
                continue;
            }
            char *xml = snap_xml(o, i, t, sc.f, sc.n, ref);
            if (!xml) { s = cp_fail(msg, CP_ERR_NOMEM, "output: out of memory"); break; }
            o->snap_xml[o->snaps++] = xml;
        }
        if (SF >= 0) H5Gclose(SF);
        if (DF >= 0) H5Gclose(DF);
    }
    if (sr >= 0) H5Gclose(sr);
    if (dr >= 0) H5Gclose(dr);
    H5Fclose(src);
    /* cut the copied series to the checkpoint's counts */
    for (int i = 0; s == CP_OK && i < ncols; i++) {
        char nm[600];
        snprintf(nm, sizeof nm, "timeseries/%s", cols[i].name);
        hid_t d = H5Dopen2(dst, nm, H5P_DEFAULT);
        if (d < 0) {
            s = cp_fail(msg, CP_ERR_IO, "run file '%s' has no column '%s' to continue: is it "
                        "the run file of this scenario?", path, nm);
            break;
        }
        /* fewer rows than the checkpoint counts (a run file older than its checkpoint,
         * e.g. a rename lost in a power cut, or another run's file): refused, not
         * padded with fill values */
        hsize_t n = (hsize_t)rows, have = 0;
        hid_t sp = H5Dget_space(d);
        if (sp >= 0) H5Sget_simple_extent_dims(sp, &have, NULL);
        if (sp >= 0) H5Sclose(sp);
        if (have < n)
            s = cp_fail(msg, CP_ERR_IO, "run file '%s' holds %llu rows of '%s', the checkpoint "
                        "counts %ld: it is older than the checkpoint; start the run afresh",
                        path, (unsigned long long)have, nm, rows);
        else if (H5Dset_extent(d, &n) < 0) s = h5_fail(msg, tmp, "truncating a time series");
        H5Dclose(d);
    }
    if (s == CP_OK && o->n_posts > 0) {
        static const char *const pn[3] = {"particles/posts/position/value",
                                          "particles/posts/position/step",
                                          "particles/posts/position/time"};
        hsize_t d3[3] = {(hsize_t)frames, (hsize_t)o->n_beads, 3};
        for (int k = 0; s == CP_OK && k < 3; k++) {
            hid_t d = H5Dopen2(dst, pn[k], H5P_DEFAULT);
            if (d < 0) s = h5_fail(msg, path, "opening /particles/posts/position");
            else {
                if (H5Dset_extent(d, d3) < 0) s = h5_fail(msg, tmp, "truncating the bead trajectories");
                H5Dclose(d);
            }
        }
    }
    return s;
}

cp_status cp_output_reopen(cp_output **out, const char *path, const cp_output_info *in,
                           const cp_output_column *cols, int ncols, long rows, long frames,
                           long snapshots, cp_msg *msg)
{
    *out = NULL;
    if (!in || !cols || ncols < 1 || rows < 0 || frames < 0 || snapshots < 0)
        return cp_fail(msg, CP_ERR_PARAM, "output: bad arguments to reopen '%s'", path);
    h5_start();
    cp_output *o;
    CP_TRY(output_new(path, in, &o, msg));
    unlink_leftovers(path);
    cp_status s = rebuild(o, path, in, cols, ncols, rows, frames, snapshots, msg);
    /* the rebuilt file replaces path whole (publish); only then are the snapshot
     * files after the checkpoint removed: they belong to the part of the run
     * that is repeated now, and until the rename the old run file links them */
    if (s == CP_OK) {
        o->publishable = o->dirty = 1;
        o->published = 1; /* path is this run's: publish prunes nothing itself */
        o->rows = rows;
        o->frames = frames;
        s = publish(o, snapshots, msg);
    }
    if (s != CP_OK) {
        o->publishable = 0; /* path stays as it was */
        cp_output_close(&o, NULL);
        return s;
    }
    prune_snapshots(o, snapshots);
    o->cols = calloc((size_t)ncols, sizeof *o->cols);
    if (s == CP_OK && !o->cols) s = cp_fail(msg, CP_ERR_NOMEM, "output: out of memory");
    for (int i = 0; s == CP_OK && i < ncols; i++) {
        char nm[600];
        snprintf(nm, sizeof nm, "timeseries/%s", cols[i].name);
        o->cols[i] = H5Dopen2(o->file, nm, H5P_DEFAULT);
        if (o->cols[i] < 0) s = h5_fail(msg, path, "opening a time series");
        else o->ncols++;
    }
    if (s == CP_OK && o->n_posts > 0) {
        o->pos_value = H5Dopen2(o->file, "particles/posts/position/value", H5P_DEFAULT);
        o->pos_step = H5Dopen2(o->file, "particles/posts/position/step", H5P_DEFAULT);
        o->pos_time = H5Dopen2(o->file, "particles/posts/position/time", H5P_DEFAULT);
        if (o->pos_value < 0 || o->pos_step < 0 || o->pos_time < 0)
            s = h5_fail(msg, path, "opening /particles/posts/position");
    }
    if (s == CP_OK) s = write_xmf(o, msg);
    if (s != CP_OK) {
        cp_output_close(&o, NULL);
        return s;
    }
    *out = o;
    return CP_OK;
}

cp_status cp_output_read_column(cp_output *o, const char *name, double *buf, long n, cp_msg *msg)
{
    if (!o || !o->cols) return cp_fail(msg, CP_ERR_STATE, "output: no time series to read");
    if (n > o->rows) return cp_fail(msg, CP_ERR_PARAM, "output: %ld rows asked, %ld written", n, o->rows);
    char nm[600];
    snprintf(nm, sizeof nm, "timeseries/%s", name);
    hid_t d = H5Dopen2(o->file, nm, H5P_DEFAULT);
    CP_H5(d, "opening a time series to read it");
    hsize_t start = 0, count = (hsize_t)n;
    hid_t fs = H5Dget_space(d), ms = H5Screate_simple(1, &count, NULL);
    herr_t e = H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL);
    if (e >= 0 && n > 0) e = H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, buf);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
    CP_H5(e, "reading a time series");
    return CP_OK;
}
