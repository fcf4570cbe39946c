/* output.h — the run file: one HDF5 file per run, plus an XDMF index of its
 * field snapshots for ParaView. The layout is tabulated in driver/README.md.
 *
 *   /                  attrs chemopost_version, precision, threads, created
 *                      (ISO 8601 UTC), hdf5_version, scenario (INI text),
 *                      scenario_source
 *   /parameters        attrs NAME = value (float64), NAME.unit, NAME.description
 *   /timeseries/NAME   float64[rows], extendible; attrs unit, description,
 *                      column (its index); group attr columns = names in order
 *   /fields/NNNNNN     one external link per snapshot to the group
 *                      /fields/NNNNNN of the file PREFIX.fields/NNNNNN.h5 (the
 *                      snapshot file, written whole, tmp + rename): attrs time
 *                      [s], step; datasets [nz][ny][nx] (scalars) or
 *                      [nz][ny][nx][3] (vectors) of cell centres, x fastest,
 *                      attr unit; bead_position [beads][3] m
 *   /h5md, /particles/posts/...   bead trajectories in H5MD 1.1
 *
 * Time series are named 1-D datasets rather than one 2-D table: h5py users
 * read f["timeseries/time"][:] with the unit in .attrs["unit"], no column
 * lookup, and a pandas DataFrame is one dict comprehension away.
 *
 * Crash consistency (issue 19; tests/output/test_output_kill.c, tests/run
 * test_faults.py and stress_kills.py): the run file is never updated in
 * place on disk. It lives in memory (HDF5's core driver) and is published
 * whole: its image is written to PATH.tmp, fsynced and renamed over PATH, the
 * folder fsynced. A kill at any moment leaves the previous image or the new
 * one; HDF5 1.10 updating the file in place could leave it unopenable
 * ("truncated file", "incorrect metadata checksum") after a kill inside a
 * flush. Published: by every snapshot, cp_output_flush (the run calls it
 * before each checkpoint), close and reopen, and by cp_output_append_row when
 * that costs at most 2 % of the wall time since the last publish; a kill
 * loses the rows since the last publish. Snapshots are files of their own
 * (NNNNNN.h5.tmp, fsync, rename), linked from the run file.
 */
#ifndef CP_OUTPUT_H
#define CP_OUTPUT_H

#include "cp_common.h"
#include "scenario.h"

typedef struct cp_output cp_output;

/* What the run file records at creation. Pointers are read during
 * cp_output_create only, except as noted. */
typedef struct {
    const char *scenario_text;   /* INI text of the run (after overrides)   */
    const char *scenario_source; /* where it came from; NULL = ""           */
    const cp_derived *params;    /* derived numbers (cp_derived_list.items) */
    int n_params;
    int threads;                 /* OpenMP threads of the run               */
    /* lattice of the field snapshots: cell (i,j,k) has its centre at
     * origin + (i + 1/2, j + 1/2, k + 1/2) dx */
    int n[3];                    /* cells along x, y, z                     */
    double dx;                   /* m                                       */
    double origin[3];            /* m, the chamber corner (usually 0)       */
    int periodic[3];             /* H5MD box boundary per axis              */
    /* posts: n_posts chains; post p has beads[p] beads; bead_radius holds
     * sum(beads) radii [m] in post order. n_posts = 0: no /particles. */
    int n_posts;
    const int *beads;
    const char *const *post_names;
    const double *bead_radius;
    const char *author;          /* H5MD author name; NULL = $USER or "unknown" */
    int libver_latest;           /* 1: HDF5 "latest" format (superblock v3); only
                                    for the crash measurement, keep 0 (readers of
                                    HDF5 < 1.10 cannot open it) */
} cp_output_info;

/* One time-series column. name must not contain '/'. */
typedef struct {
    const char *name;        /* "time", "post.passive.tip_x", "C_mean.H2O2" */
    const char *unit;        /* "s", "m", "m/s", "mM", "mol"                */
    const char *description; /* one line; NULL = ""                         */
} cp_output_column;

typedef enum { CP_OUT_F64 = 0, CP_OUT_F32 = 1 } cp_out_dtype;

/* One field of a snapshot: ncomp = 1 (data[0]) or 3 (data[0..2], the x, y, z
 * components, stored interleaved as [nz][ny][nx][3]). Each array holds
 * nx*ny*nz values, index x + nx*(y + ny*z), in SI units. */
typedef struct {
    const char *name;        /* "u", "rho", "C.H2O2"  */
    const char *unit;        /* "m/s", "kg/m^3", "mM" */
    int ncomp;
    cp_out_dtype dtype;
    const void *data[3];
} cp_output_field;

/* Check that a file can be created next to path (creates and removes a
 * probe file in path's folder), before a run starts. Errors: CP_ERR_IO
 * naming the folder and the reason (missing, not writable, read-only file
 * system, disk full). */
cp_status cp_output_check_writable(const char *path, cp_msg *msg);

/* The name beside run file path: PREFIX + suffix for PREFIX.h5 or PREFIX.hdf5,
 * else path + suffix. The XDMF index is (path, ".xmf"), the snapshot folder
 * (path, ".fields"); every reader and writer derives them here. */
void cp_output_sibling(const char *path, const char *suffix, char *out, size_t n);

/* Create the run file path (in memory; and path with .h5 replaced by .xmf,
 * or + ".xmf"), write the root attributes, /parameters and, with posts, /h5md
 * and /particles. path itself is written by the first publish (append_row,
 * snapshot, flush or close), whole, through path.tmp + rename, so an existing
 * file of that name is replaced whole or not at all. Calls
 * cp_output_check_writable first. Errors:
 * CP_ERR_PARAM (bad info), CP_ERR_IO (names the file and HDF5's reason),
 * CP_ERR_NOMEM. *out is NULL on error. */
cp_status cp_output_create(cp_output **out, const char *path, const cp_output_info *info,
                           cp_msg *msg);

/* Declare the time-series columns (once, before the first row). Errors:
 * CP_ERR_STATE (already declared), CP_ERR_PARAM (empty, '/' or repeated
 * name), CP_ERR_IO. */
cp_status cp_output_define_timeseries(cp_output *o, const cp_output_column *cols, int n,
                                      cp_msg *msg);

/* Append one row (n values in column order); published (written to disk)
 * unless publishing would cost more than 2 % of the wall time since the last
 * publish (then with a later row, snapshot, flush or close). */
cp_status cp_output_append_row(cp_output *o, const double *values, cp_msg *msg);

/* Append one H5MD frame: bead positions [sum(beads)][3] in m, post order.
 * Does not flush: call it before cp_output_append_row of the same output
 * interval (or call cp_output_flush). Errors: CP_ERR_STATE (no posts),
 * CP_ERR_IO. */
cp_status cp_output_write_beads(cp_output *o, long step, double time, const double *pos,
                                cp_msg *msg);

/* Write snapshot NNNNNN (= 0, 1, ...) with the nf fields and, if there are
 * posts, bead_pos [sum(beads)][3] (m; required then) as the file
 * PREFIX.fields/NNNNNN.h5 (created as .tmp, closed, fsynced, renamed, folder
 * fsynced; the folder is created at the first snapshot), link it as
 * /fields/NNNNNN in the run file, flush, and rewrite the .xmf (tmp + rename,
 * so it is always complete). A snapshot file that cannot be written leaves
 * no .tmp. Errors: CP_ERR_PARAM (bad field), CP_ERR_IO (names the run file,
 * the snapshot file and the reason), CP_ERR_NOMEM. */
cp_status cp_output_snapshot(cp_output *o, long step, double time, const cp_output_field *f,
                             int nf, const double *bead_pos, cp_msg *msg);

/* Publish: everything written so far reaches path (whole image, tmp + fsync
 * + rename). Errors: CP_ERR_IO naming path and the reason (disk full: path
 * keeps the previous image). */
cp_status cp_output_flush(cp_output *o, cp_msg *msg);

/* Number of rows / snapshots / H5MD frames written so far. */
long cp_output_rows(const cp_output *o);
long cp_output_snapshots(const cp_output *o);
long cp_output_frames(const cp_output *o);

/* Path of the XDMF file. */
const char *cp_output_xdmf_path(const cp_output *o);

/* Path of the snapshot folder PREFIX.fields (PREFIX.h5 -> PREFIX.fields; a
 * name without .h5/.hdf5 gets ".fields" appended). */
const char *cp_output_snapshot_dir(const cp_output *o);

/* Flush, close the file, free *o, set it to NULL (NULL is fine). Errors:
 * CP_ERR_IO if the last flush or close fails (the object is freed anyway). */
cp_status cp_output_close(cp_output **o, cp_msg *msg);

/* Set an attribute on the group at group ("/" or "analysis/passive"; missing
 * levels are created), replacing one of the same name. Errors: CP_ERR_IO. */
cp_status cp_output_attr_str(cp_output *o, const char *group, const char *name,
                             const char *value, cp_msg *msg);
cp_status cp_output_attr_f64(cp_output *o, const char *group, const char *name, double value,
                             cp_msg *msg);

/* Continue an existing run file after a restart. Crash-safe: path is read,
 * never modified; it is rebuilt in memory with the time-series columns
 * (which must exist, named as cols) cut to rows, the H5MD trajectories to
 * frames and only snapshots numbered < snapshots, and published over path
 * (tmp + fsync + rename); the XDMF index is rewritten. info as for create
 * (the root attributes and /parameters are copied as they are). The links
 * /fields/NNNNNN are rebuilt from the snapshot files (numbered < snapshots,
 * each read back whole); files numbered >= snapshots are removed after the
 * rename. A snapshot of the checkpoint whose file is missing or unreadable is
 * left out and counted (cp_output_lost_snapshots); its number is not reused.
 * A run file of an earlier version with the snapshot groups inside keeps them
 * (copied). Errors: CP_ERR_IO (not the run file of this scenario, missing
 * columns, HDF5, disk), CP_ERR_NOMEM. */
cp_status cp_output_reopen(cp_output **out, const char *path, const cp_output_info *info,
                           const cp_output_column *cols, int ncols, long rows, long frames,
                           long snapshots, cp_msg *msg);

/* Read the first n values of time-series column name back (n <= rows).
 * Errors: CP_ERR_STATE, CP_ERR_PARAM, CP_ERR_IO. */
cp_status cp_output_read_column(cp_output *o, const char *name, double *buf, long n,
                                cp_msg *msg);

/* Snapshots the last cp_output_reopen could not read back and left out. */
long cp_output_lost_snapshots(const cp_output *o);

/* Rows in the image on disk (the last publish): what a kill now keeps. */
long cp_output_published_rows(const cp_output *o);

#endif /* CP_OUTPUT_H */
