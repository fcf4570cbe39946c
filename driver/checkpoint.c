/* checkpoint.c — the checksummed, atomically replaced restart file.
 * Format: see checkpoint.h. */
#include "checkpoint.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <zlib.h>

#define CK_MAGIC "CPCHKPT"   /* + NUL = 8 bytes */
#define CK_END "CPCKEND"
#define CK_VERSION 1u
#define CK_BOM 0x01020304u
#define CK_HEADER 64
#define CK_ENTRY 128
#define CK_TRAILER 32
#define CK_PATH_MAX 4096

/* ---- CRC-32: zlib's crc32 ------------------------------------------------------
 * zlib is linked anyway (HDF5 depends on it). Its crc32 gives the same values
 * as the slicing-by-4 table this file had (the same polynomial 0xEDB88320:
 * equal on 64 MiB and on every length 0..999, so checkpoints written before
 * stay valid) and runs 4-5x faster: 3.4-4.4 GB/s against 0.87-0.90 GB/s on
 * 64 MiB (2026-12-22, this machine, gcc -O2 -march=native). */
static uint32_t crc_update(uint32_t crc, const void *data, size_t n)
{
    return (uint32_t)crc32_z(crc, data, n); /* z_size_t: no 4 GiB limit */
}

uint32_t cp_crc32(uint32_t crc, const void *data, size_t n) { return crc_update(crc, data, n); }

uint64_t cp_checkpoint_hash_text(const char *text)
{
    uint64_t h = 14695981039346656037ull;
    for (const unsigned char *p = (const unsigned char *)(text ? text : ""); *p; p++) {
        h ^= *p;
        h *= 1099511628211ull;
    }
    return h;
}

static size_t dtype_size(cp_ck_dtype t)
{
    switch (t) {
    case CP_CK_F64: case CP_CK_I64: case CP_CK_U64: return 8;
    case CP_CK_F32: return 4;
    case CP_CK_U8: return 1;
    }
    return 0;
}

static const char *dtype_name(uint32_t t)
{
    switch (t) {
    case CP_CK_F64: return "f64";
    case CP_CK_F32: return "f32";
    case CP_CK_I64: return "i64";
    case CP_CK_U64: return "u64";
    case CP_CK_U8: return "u8";
    }
    return "unknown";
}

static void put32(unsigned char *b, uint32_t v) { memcpy(b, &v, 4); }
static void put64(unsigned char *b, uint64_t v) { memcpy(b, &v, 8); }
static uint32_t get32(const unsigned char *b) { uint32_t v; memcpy(&v, b, 4); return v; }
static uint64_t get64(const unsigned char *b) { uint64_t v; memcpy(&v, b, 8); return v; }

static void shape_text(char *buf, size_t n, int ndims, const uint64_t *dims)
{
    size_t k = 0;
    if (ndims == 0) { snprintf(buf, n, "scalar"); return; }
    buf[0] = 0;
    for (int d = 0; d < ndims && k < n; d++)
        k += (size_t)snprintf(buf + k, n - k, d ? " x %llu" : "%llu", (unsigned long long)dims[d]);
}

/* ---- writer ---------------------------------------------------------------- */
struct cp_ck_writer {
    char path[CK_PATH_MAX], tmp[CK_PATH_MAX + 8];
    int fd;
    int failed;          /* a write failed: the writer only aborts now */
    uint64_t offset;     /* bytes written so far                       */
    uint64_t n_entries;
    uint32_t crc;        /* CRC of everything written so far           */
    char (*names)[CP_CK_NAME_MAX];
    int n_names, cap_names;
};

/* write all n bytes, retrying short writes; 0 or errno */
static int write_all(int fd, const void *buf, size_t n)
{
    const char *p = buf;
    while (n > 0) {
        ssize_t k = write(fd, p, n > (1u << 30) ? (1u << 30) : n);
        if (k < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        if (k == 0) return EIO;
        p += k;
        n -= (size_t)k;
    }
    return 0;
}

static cp_status w_fail_io(cp_ck_writer *w, int err, const char *what, cp_msg *msg)
{
    w->failed = 1;
    if (w->fd >= 0) close(w->fd);
    w->fd = -1;
    unlink(w->tmp);
    return cp_fail(msg, CP_ERR_IO,
                   "checkpoint: %s '%s' failed: %s; the previous checkpoint '%s' (if any) is "
                   "untouched",
                   what, w->tmp, strerror(err), w->path);
}

static cp_status w_write(cp_ck_writer *w, const void *buf, size_t n, cp_msg *msg)
{
    int err = write_all(w->fd, buf, n);
    if (err) return w_fail_io(w, err, "writing", msg);
    w->crc = crc_update(w->crc, buf, n);
    w->offset += n;
    return CP_OK;
}

cp_status cp_checkpoint_begin(cp_ck_writer **out, const char *path, const char *scenario_text,
                              cp_msg *msg)
{
    *out = NULL;
    if (!path || !path[0]) return cp_fail(msg, CP_ERR_PARAM, "checkpoint: empty path");
    if (strlen(path) >= CK_PATH_MAX)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint: path longer than %d characters",
                       CK_PATH_MAX - 1);
    cp_ck_writer *w = calloc(1, sizeof *w);
    if (!w) return cp_fail(msg, CP_ERR_NOMEM, "checkpoint: out of memory");
    snprintf(w->path, sizeof w->path, "%s", path);
    snprintf(w->tmp, sizeof w->tmp, "%s.tmp", path);
    w->fd = open(w->tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (w->fd < 0) {
        int err = errno;
        cp_status s = cp_fail(msg, CP_ERR_IO, "checkpoint: cannot create '%s': %s", w->tmp,
                              strerror(err));
        free(w);
        return s;
    }
    unsigned char h[CK_HEADER] = {0};
    memcpy(h, CK_MAGIC, 8);
    put32(h + 8, CK_VERSION);
    put32(h + 12, CK_BOM);
    put64(h + 16, cp_checkpoint_hash_text(scenario_text));
    put32(h + 24, CK_HEADER);
    put32(h + 60, crc_update(0, h, 60));
    cp_status s = w_write(w, h, sizeof h, msg);
    if (s != CP_OK) {
        free(w);
        return s;
    }
    *out = w;
    return CP_OK;
}

static cp_status add_entry(cp_ck_writer *w, const char *name, cp_ck_dtype dtype, int ndims,
                           const uint64_t *dims, const void *data, cp_msg *msg)
{
    if (!w) return cp_fail(msg, CP_ERR_STATE, "checkpoint: writer is NULL");
    if (w->failed)
        return cp_fail(msg, CP_ERR_STATE, "checkpoint '%s': an earlier write failed", w->tmp);
    if (!name || !name[0] || strlen(name) >= CP_CK_NAME_MAX)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint: entry name '%s' is empty or longer than %d",
                       name ? name : "(null)", CP_CK_NAME_MAX - 1);
    size_t es = dtype_size(dtype);
    if (es == 0) return cp_fail(msg, CP_ERR_PARAM, "checkpoint: '%s' has unknown dtype %d", name,
                                (int)dtype);
    if (ndims < 0 || ndims > CP_CK_MAX_DIMS)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint: '%s' has %d dimensions (0..%d allowed)",
                       name, ndims, CP_CK_MAX_DIMS);
    for (int i = 0; i < w->n_names; i++)
        if (strcmp(w->names[i], name) == 0)
            return cp_fail(msg, CP_ERR_PARAM, "checkpoint: entry '%s' added twice", name);
    uint64_t count = 1;
    for (int d = 0; d < ndims; d++) {
        if (dims[d] > 0 && count > UINT64_MAX / es / dims[d])
            return cp_fail(msg, CP_ERR_PARAM, "checkpoint: '%s' is too large", name);
        count *= dims[d];
    }
    uint64_t nbytes = count * es;
    if (nbytes > 0 && !data)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint: '%s' has no data", name);
    if (w->n_names == w->cap_names) {
        int cap = w->cap_names ? 2 * w->cap_names : 16;
        void *p = realloc(w->names, (size_t)cap * sizeof *w->names);
        if (!p) return cp_fail(msg, CP_ERR_NOMEM, "checkpoint: out of memory");
        w->names = p;
        w->cap_names = cap;
    }
    snprintf(w->names[w->n_names++], CP_CK_NAME_MAX, "%s", name);

    unsigned char e[CK_ENTRY] = {0};
    memcpy(e, name, strlen(name));
    put32(e + 64, (uint32_t)dtype);
    put32(e + 68, (uint32_t)ndims);
    for (int d = 0; d < ndims; d++) put64(e + 72 + 8 * d, dims[d]);
    put64(e + 104, nbytes);
    put32(e + 112, nbytes ? crc_update(0, data, (size_t)nbytes) : 0);
    put32(e + 124, crc_update(0, e, 124));
    CP_TRY(w_write(w, e, sizeof e, msg));
    if (nbytes) CP_TRY(w_write(w, data, (size_t)nbytes, msg));
    static const unsigned char zeros[8] = {0};
    if (nbytes % 8) CP_TRY(w_write(w, zeros, (size_t)(8 - nbytes % 8), msg));
    w->n_entries++;
    return CP_OK;
}

cp_status cp_checkpoint_add_array(cp_ck_writer *w, const char *name, cp_ck_dtype dtype,
                                  int ndims, const uint64_t *dims, const void *data, cp_msg *msg)
{
    if (ndims < 1)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint: array '%s' needs 1..%d dimensions, got %d",
                       name ? name : "(null)", CP_CK_MAX_DIMS, ndims);
    return add_entry(w, name, dtype, ndims, dims, data, msg);
}

cp_status cp_checkpoint_add_f64(cp_ck_writer *w, const char *name, double v, cp_msg *msg)
{
    return add_entry(w, name, CP_CK_F64, 0, NULL, &v, msg);
}

cp_status cp_checkpoint_add_i64(cp_ck_writer *w, const char *name, int64_t v, cp_msg *msg)
{
    return add_entry(w, name, CP_CK_I64, 0, NULL, &v, msg);
}

static void writer_free(cp_ck_writer **w)
{
    free((*w)->names);
    free(*w);
    *w = NULL;
}

void cp_checkpoint_abort(cp_ck_writer **w)
{
    if (!w || !*w) return;
    if ((*w)->fd >= 0) close((*w)->fd);
    unlink((*w)->tmp);
    writer_free(w);
}

/* fsync the folder holding path so the rename itself is durable */
static int fsync_parent(const char *path)
{
    char dir[CK_PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (!slash) snprintf(dir, sizeof dir, ".");
    else if (slash == dir) dir[1] = 0;
    else *slash = 0;
    int fd = open(dir, O_RDONLY);
    if (fd < 0) return errno;
    int err = fsync(fd) ? errno : 0;
    close(fd);
    /* some file systems refuse fsync on folders; the rename still happened */
    return (err == EINVAL || err == EBADF) ? 0 : err;
}

cp_status cp_checkpoint_commit(cp_ck_writer **wp, cp_msg *msg)
{
    if (!wp || !*wp) return cp_fail(msg, CP_ERR_STATE, "checkpoint: writer is NULL");
    cp_ck_writer *w = *wp;
    cp_status s = CP_OK;
    if (w->failed) {
        s = cp_fail(msg, CP_ERR_IO, "checkpoint '%s': an earlier write failed; nothing committed",
                    w->path);
        cp_checkpoint_abort(wp);
        return s;
    }
    unsigned char t[CK_TRAILER] = {0};
    memcpy(t, CK_END, 8);
    put64(t + 8, w->n_entries);
    put64(t + 16, w->offset + CK_TRAILER);
    put32(t + 24, w->crc);
    put32(t + 28, crc_update(0, t, 28));
    s = w_write(w, t, sizeof t, msg);
    if (s == CP_OK && fsync(w->fd) != 0) s = w_fail_io(w, errno, "syncing", msg);
    if (s == CP_OK) {
        int fd = w->fd;
        w->fd = -1;
        if (close(fd) != 0) s = w_fail_io(w, errno, "closing", msg);
    }
    if (s == CP_OK && rename(w->tmp, w->path) != 0) {
        int err = errno;
        unlink(w->tmp);
        s = cp_fail(msg, CP_ERR_IO, "checkpoint: renaming '%s' to '%s' failed: %s", w->tmp,
                    w->path, strerror(err));
    }
    if (s == CP_OK) {
        int err = fsync_parent(w->path);
        if (err)
            s = cp_fail(msg, CP_ERR_IO,
                        "checkpoint '%s' written, but syncing its folder failed: %s", w->path,
                        strerror(err));
    }
    if (w->fd >= 0) close(w->fd);
    writer_free(wp);
    return s;
}

/* ---- reader ---------------------------------------------------------------- */
typedef struct {
    char name[CP_CK_NAME_MAX];
    uint32_t dtype, ndims;
    uint64_t dims[CP_CK_MAX_DIMS];
    uint64_t nbytes, offset; /* offset of the data in the file */
    uint32_t crc;
} ck_entry;

struct cp_ck_reader {
    char path[CK_PATH_MAX];
    int fd;
    uint64_t hash;
    ck_entry *e;
    int n;
};

/* read exactly n bytes at off; 0, errno, or -1 at end of file */
static int pread_all(int fd, void *buf, size_t n, uint64_t off)
{
    char *p = buf;
    while (n > 0) {
        ssize_t k = pread(fd, p, n > (1u << 30) ? (1u << 30) : n, (off_t)off);
        if (k < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        if (k == 0) return -1;
        p += k;
        n -= (size_t)k;
        off += (uint64_t)k;
    }
    return 0;
}

static cp_status r_corrupt(cp_ck_reader *r, cp_msg *msg, const char *why)
{
    return cp_fail(msg, CP_ERR_IO, "checkpoint '%s' is corrupt: %s; not used", r->path, why);
}

static cp_status r_verify(cp_ck_reader *r, const char *scenario_text, cp_msg *msg)
{
    struct stat st;
    if (fstat(r->fd, &st) != 0)
        return cp_fail(msg, CP_ERR_IO, "checkpoint '%s': %s", r->path, strerror(errno));
    uint64_t size = (uint64_t)st.st_size;
    unsigned char h[CK_HEADER], t[CK_TRAILER];
    if (size < CK_HEADER + CK_TRAILER)
        return cp_fail(msg, CP_ERR_IO,
                       "checkpoint '%s' is truncated: %llu bytes, a complete one has at least %d",
                       r->path, (unsigned long long)size, CK_HEADER + CK_TRAILER);
    int err = pread_all(r->fd, h, sizeof h, 0);
    if (!err) err = pread_all(r->fd, t, sizeof t, size - CK_TRAILER);
    if (err)
        return cp_fail(msg, CP_ERR_IO, "checkpoint '%s': read failed: %s", r->path,
                       err > 0 ? strerror(err) : "unexpected end of file");
    if (memcmp(h, CK_MAGIC, 8) != 0)
        return r_corrupt(r, msg, "not a chemopost checkpoint (bad magic number)");
    if (get32(h + 60) != crc_update(0, h, 60))
        return r_corrupt(r, msg, "header checksum mismatch");
    if (get32(h + 12) != CK_BOM)
        return cp_fail(msg, CP_ERR_IO, "checkpoint '%s' was written with the other byte order",
                       r->path);
    if (get32(h + 8) != CK_VERSION)
        return cp_fail(msg, CP_ERR_IO, "checkpoint '%s' has format version %u, this build reads %u",
                       r->path, get32(h + 8), CK_VERSION);
    if (memcmp(t, CK_END, 8) != 0 || get32(t + 28) != crc_update(0, t, 28)) {
        return cp_fail(msg, CP_ERR_IO,
                       "checkpoint '%s' is truncated or corrupt: no valid end marker in its "
                       "last %d bytes (%llu bytes in all); not used",
                       r->path, CK_TRAILER, (unsigned long long)size);
    }
    if (get64(t + 16) != size) {
        return cp_fail(msg, CP_ERR_IO, "checkpoint '%s' is %s: %llu bytes, its trailer says %llu",
                       r->path, get64(t + 16) > size ? "truncated" : "corrupt",
                       (unsigned long long)size, (unsigned long long)get64(t + 16));
    }
    /* whole-file checksum before any entry is parsed */
    uint64_t body = size - CK_TRAILER;
    size_t bs = 1u << 20;
    unsigned char *buf = malloc(bs);
    if (!buf) return cp_fail(msg, CP_ERR_NOMEM, "checkpoint: out of memory");
    uint32_t crc = 0;
    for (uint64_t off = 0; off < body;) {
        size_t k = body - off < bs ? (size_t)(body - off) : bs;
        err = pread_all(r->fd, buf, k, off);
        if (err) {
            free(buf);
            return cp_fail(msg, CP_ERR_IO, "checkpoint '%s': read failed: %s", r->path,
                           err > 0 ? strerror(err) : "unexpected end of file");
        }
        crc = crc_update(crc, buf, k);
        off += k;
    }
    free(buf);
    if (crc != get32(t + 24)) return r_corrupt(r, msg, "checksum mismatch");

    uint64_t n = get64(t + 8);
    if (n > body / CK_ENTRY) return r_corrupt(r, msg, "impossible number of entries");
    r->e = calloc(n ? (size_t)n : 1, sizeof *r->e);
    if (!r->e) return cp_fail(msg, CP_ERR_NOMEM, "checkpoint: out of memory");
    uint64_t off = CK_HEADER;
    for (uint64_t i = 0; i < n; i++) {
        unsigned char e[CK_ENTRY];
        if (off + CK_ENTRY > body || pread_all(r->fd, e, sizeof e, off) != 0)
            return r_corrupt(r, msg, "an entry header lies past the end of the data");
        if (get32(e + 124) != crc_update(0, e, 124))
            return r_corrupt(r, msg, "entry header checksum mismatch");
        ck_entry *x = &r->e[r->n];
        memcpy(x->name, e, CP_CK_NAME_MAX);
        x->name[CP_CK_NAME_MAX - 1] = 0;
        x->dtype = get32(e + 64);
        x->ndims = get32(e + 68);
        x->nbytes = get64(e + 104);
        x->crc = get32(e + 112);
        if (x->ndims > CP_CK_MAX_DIMS || dtype_size((cp_ck_dtype)x->dtype) == 0)
            return r_corrupt(r, msg, "an entry has a bad dtype or rank");
        uint64_t count = 1;
        for (uint32_t d = 0; d < x->ndims; d++) {
            x->dims[d] = get64(e + 72 + 8 * d);
            if (x->dims[d] && count > UINT64_MAX / x->dims[d])
                return r_corrupt(r, msg, "an entry has impossible sizes");
            count *= x->dims[d];
        }
        if (count > UINT64_MAX / dtype_size((cp_ck_dtype)x->dtype) ||
            count * dtype_size((cp_ck_dtype)x->dtype) != x->nbytes)
            return r_corrupt(r, msg, "an entry's byte count does not match its shape");
        x->offset = off + CK_ENTRY;
        uint64_t padded = x->nbytes + (8 - x->nbytes % 8) % 8;
        if (padded > body - x->offset)
            return r_corrupt(r, msg, "an entry's data lies past the end of the file");
        off = x->offset + padded;
        r->n++;
    }
    if (off != body) return r_corrupt(r, msg, "bytes after the last entry");
    r->hash = get64(h + 16);
    if (scenario_text && cp_checkpoint_hash_text(scenario_text) != r->hash)
        return cp_fail(msg, CP_ERR_PARAM,
                       "checkpoint '%s' was written for a different scenario (scenario hash "
                       "%016llx, this scenario %016llx); restart with the scenario it came from",
                       r->path, (unsigned long long)r->hash,
                       (unsigned long long)cp_checkpoint_hash_text(scenario_text));
    return CP_OK;
}

cp_status cp_checkpoint_open(cp_ck_reader **out, const char *path, const char *scenario_text,
                             cp_msg *msg)
{
    *out = NULL;
    if (!path || !path[0] || strlen(path) >= CK_PATH_MAX)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint: empty or over-long path");
    cp_ck_reader *r = calloc(1, sizeof *r);
    if (!r) return cp_fail(msg, CP_ERR_NOMEM, "checkpoint: out of memory");
    snprintf(r->path, sizeof r->path, "%s", path);
    r->fd = open(path, O_RDONLY);
    if (r->fd < 0) {
        cp_status s = cp_fail(msg, CP_ERR_IO, "checkpoint: cannot open '%s': %s", path,
                              strerror(errno));
        free(r);
        return s;
    }
    cp_status s = r_verify(r, scenario_text, msg);
    if (s != CP_OK) {
        cp_checkpoint_close(&r);
        return s;
    }
    *out = r;
    return CP_OK;
}

static const ck_entry *find(const cp_ck_reader *r, const char *name)
{
    for (int i = 0; r && name && i < r->n; i++)
        if (strcmp(r->e[i].name, name) == 0) return &r->e[i];
    return NULL;
}

int cp_checkpoint_has(const cp_ck_reader *r, const char *name) { return find(r, name) != NULL; }
int cp_checkpoint_count(const cp_ck_reader *r) { return r ? r->n : 0; }
const char *cp_checkpoint_name(const cp_ck_reader *r, int i)
{
    return (r && i >= 0 && i < r->n) ? r->e[i].name : NULL;
}
uint64_t cp_checkpoint_scenario_hash(const cp_ck_reader *r) { return r ? r->hash : 0; }

static cp_status read_entry(cp_ck_reader *r, const char *name, cp_ck_dtype dtype, int ndims,
                            const uint64_t *dims, void *out, cp_msg *msg)
{
    if (!r) return cp_fail(msg, CP_ERR_STATE, "checkpoint: reader is NULL");
    const ck_entry *x = find(r, name);
    if (!x)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint '%s' has no entry '%s'", r->path,
                       name ? name : "(null)");
    int same = x->dtype == (uint32_t)dtype && x->ndims == (uint32_t)ndims;
    for (int d = 0; same && d < ndims; d++) same = x->dims[d] == dims[d];
    if (!same) {
        char want[96], have[96];
        shape_text(want, sizeof want, ndims, dims);
        shape_text(have, sizeof have, (int)x->ndims, x->dims);
        return cp_fail(msg, CP_ERR_PARAM,
                       "checkpoint '%s': '%s' is %s %s, expected %s %s (a different lattice, "
                       "species or post count, or precision?)",
                       r->path, name, dtype_name(x->dtype), have, dtype_name((uint32_t)dtype),
                       want);
    }
    if (x->nbytes == 0) return CP_OK;
    int err = pread_all(r->fd, out, (size_t)x->nbytes, x->offset);
    if (err)
        return cp_fail(msg, CP_ERR_IO, "checkpoint '%s': reading '%s' failed: %s", r->path, name,
                       err > 0 ? strerror(err) : "file is truncated");
    if (crc_update(0, out, (size_t)x->nbytes) != x->crc)
        return cp_fail(msg, CP_ERR_IO, "checkpoint '%s' is corrupt: '%s' checksum mismatch "
                       "(file changed after it was opened?)", r->path, name);
    return CP_OK;
}

cp_status cp_checkpoint_read_array(cp_ck_reader *r, const char *name, cp_ck_dtype dtype,
                                   int ndims, const uint64_t *dims, void *out, cp_msg *msg)
{
    if (ndims < 1 || ndims > CP_CK_MAX_DIMS)
        return cp_fail(msg, CP_ERR_PARAM, "checkpoint: array '%s' needs 1..%d dimensions",
                       name ? name : "(null)", CP_CK_MAX_DIMS);
    return read_entry(r, name, dtype, ndims, dims, out, msg);
}

cp_status cp_checkpoint_read_f64(cp_ck_reader *r, const char *name, double *v, cp_msg *msg)
{
    return read_entry(r, name, CP_CK_F64, 0, NULL, v, msg);
}

cp_status cp_checkpoint_read_i64(cp_ck_reader *r, const char *name, int64_t *v, cp_msg *msg)
{
    return read_entry(r, name, CP_CK_I64, 0, NULL, v, msg);
}

void cp_checkpoint_close(cp_ck_reader **r)
{
    if (!r || !*r) return;
    if ((*r)->fd >= 0) close((*r)->fd);
    free((*r)->e);
    free(*r);
    *r = NULL;
}
