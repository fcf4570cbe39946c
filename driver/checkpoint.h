/* checkpoint.h — restart files: named arrays and scalars in one checksummed
 * binary file that is replaced atomically.
 *
 * Why not HDF5: a checkpoint must be refused cleanly when it is truncated or
 * has a flipped byte anywhere, and HDF5 1.10 neither checksums raw data nor
 * survives every corrupted metadata block without crashing. This format is
 * read only after its whole-file CRC-32 has been verified, so a damaged file
 * is never parsed. Layout (host byte order, little-endian on x86; a
 * byte-order mark refuses the other order), every block a multiple of 8 B:
 *
 *   header   64 B  "CPCHKPT\0", u32 version (1), u32 byte-order mark
 *                  0x01020304, u64 scenario hash (FNV-1a 64 of the INI text),
 *                  u32 header size (64), zeros, u32 CRC-32 of bytes 0..59
 *   entry    128 B char name[64] (NUL-terminated), u32 dtype (cp_ck_dtype),
 *                  u32 ndims (0 = scalar .. 4), u64 dims[4], u64 nbytes,
 *                  u32 CRC-32 of the data, zeros, u32 CRC-32 of bytes 0..123
 *            data  nbytes, zero-padded to a multiple of 8
 *   ... one entry + data per array or scalar, in the order added ...
 *   trailer  32 B  "CPCKEND\0", u64 number of entries, u64 file size,
 *                  u32 CRC-32 of every byte before the trailer,
 *                  u32 CRC-32 of trailer bytes 0..27
 * The CRC-32 is zlib's (polynomial 0xEDB88320): Python's zlib.crc32 checks it.
 *
 * Writing: begin opens PATH.tmp; each add writes at once (the caller's array
 * need not outlive the call); commit writes the trailer, fsyncs the file,
 * renames it over PATH and fsyncs the folder. A crash at any moment leaves
 * PATH either the previous complete checkpoint or the new one. Any write
 * failure (disk full, ...) removes PATH.tmp and leaves PATH untouched.
 */
#ifndef CP_CHECKPOINT_H
#define CP_CHECKPOINT_H

#include <stdint.h>

#include "cp_common.h"

typedef enum {
    CP_CK_F64 = 1,
    CP_CK_F32 = 2,
    CP_CK_I64 = 3,
    CP_CK_U64 = 4,
    CP_CK_U8 = 5
} cp_ck_dtype;

/* The dtype of cp_real in this build. */
#if defined(CP_REAL_FLOAT)
#define CP_CK_REAL CP_CK_F32
#else
#define CP_CK_REAL CP_CK_F64
#endif

#define CP_CK_NAME_MAX 64 /* including the NUL */
#define CP_CK_MAX_DIMS 4

typedef struct cp_ck_writer cp_ck_writer;
typedef struct cp_ck_reader cp_ck_reader;

/* FNV-1a 64 of text (the scenario hash stored in every checkpoint). */
uint64_t cp_checkpoint_hash_text(const char *text);

/* CRC-32 (zlib's) of n bytes, continuing from crc (start with 0). */
uint32_t cp_crc32(uint32_t crc, const void *data, size_t n);

/* Start writing a checkpoint that will replace path. scenario_text is hashed
 * into the header (NULL hashes the empty string). Errors: CP_ERR_PARAM (bad
 * path), CP_ERR_IO (PATH.tmp cannot be created: names it and the reason),
 * CP_ERR_NOMEM. *w is NULL on error. */
cp_status cp_checkpoint_begin(cp_ck_writer **w, const char *path,
                              const char *scenario_text, cp_msg *msg);

/* Append the array name (dims[0] x ... x dims[ndims-1] values of dtype, C
 * order) to the checkpoint. ndims 1..4. Errors: CP_ERR_PARAM (name too long,
 * repeated, bad dims), CP_ERR_IO (write failed: PATH.tmp is removed and the
 * writer is dead; call cp_checkpoint_abort). */
cp_status cp_checkpoint_add_array(cp_ck_writer *w, const char *name, cp_ck_dtype dtype,
                                  int ndims, const uint64_t *dims, const void *data,
                                  cp_msg *msg);

/* Append a scalar (an entry with ndims = 0). Errors as add_array. */
cp_status cp_checkpoint_add_f64(cp_ck_writer *w, const char *name, double v, cp_msg *msg);
cp_status cp_checkpoint_add_i64(cp_ck_writer *w, const char *name, int64_t v, cp_msg *msg);

/* Finish: trailer, fsync, rename over path, fsync the folder; frees *w and
 * sets it to NULL in every case. Errors: CP_ERR_IO naming the file and the
 * reason; the previous checkpoint at path is then untouched. Also fails with
 * CP_ERR_IO if an earlier add failed. */
cp_status cp_checkpoint_commit(cp_ck_writer **w, cp_msg *msg);

/* Give up: close and remove PATH.tmp, free *w, set it to NULL. NULL is fine. */
void cp_checkpoint_abort(cp_ck_writer **w);

/* Open path and verify it completely (size, end marker, checksums, every
 * entry inside the file). If scenario_text is not NULL, its hash must equal
 * the stored one. Errors: CP_ERR_IO with "truncated" or "corrupt" and the
 * path for a damaged file, or the system's reason if it cannot be read;
 * CP_ERR_PARAM if the scenario differs; CP_ERR_NOMEM. *r is NULL on error. */
cp_status cp_checkpoint_open(cp_ck_reader **r, const char *path,
                             const char *scenario_text, cp_msg *msg);

/* 1 if the checkpoint holds an entry called name. */
int cp_checkpoint_has(const cp_ck_reader *r, const char *name);

/* Number of entries, and the name of entry i (0 <= i < n), for listings. */
int cp_checkpoint_count(const cp_ck_reader *r);
const char *cp_checkpoint_name(const cp_ck_reader *r, int i);

/* Scenario hash stored in the header. */
uint64_t cp_checkpoint_scenario_hash(const cp_ck_reader *r);

/* Read the array name into out, which holds the expected shape: dtype,
 * ndims and dims must match the stored ones exactly. Errors: CP_ERR_PARAM
 * (missing entry, or different dtype/shape: both shapes in the message),
 * CP_ERR_IO (read failed or the data's checksum no longer matches). */
cp_status cp_checkpoint_read_array(cp_ck_reader *r, const char *name, cp_ck_dtype dtype,
                                   int ndims, const uint64_t *dims, void *out, cp_msg *msg);

/* Read a scalar written by add_f64 / add_i64. Errors as read_array. */
cp_status cp_checkpoint_read_f64(cp_ck_reader *r, const char *name, double *v, cp_msg *msg);
cp_status cp_checkpoint_read_i64(cp_ck_reader *r, const char *name, int64_t *v, cp_msg *msg);

/* Close and free *r, set it to NULL. NULL is fine. */
void cp_checkpoint_close(cp_ck_reader **r);

#endif /* CP_CHECKPOINT_H */
