/* test_checkpoint.c — checkpoint round trip, size/scenario checks, every
 * single-byte corruption and every truncation of a small file refused,
 * SIGKILL during a loop of commits never leaves a broken file, disk full
 * (a 1 MB tmpfs when we may mount one; RLIMIT_FSIZE always) keeps the
 * previous checkpoint, missing / read-only folders refused.
 * argv[1]: a scratch folder. */
#include "checkpoint.h"
#include "cp_test.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const char *SCEN = "[domain]\nsize = 4 x 4 x 1 mm\n";

/* write a checkpoint whose every value is derived from k; n doubles */
static cp_status write_ck(const char *path, long k, size_t n, cp_msg *m)
{
    double *f = malloc(n * sizeof *f);
    float c[100];
    if (!f) return CP_ERR_NOMEM;
    for (size_t i = 0; i < n; i++) f[i] = (double)k + 1e-6 * (double)i;
    for (int i = 0; i < 100; i++) c[i] = (float)k + 0.5f * (float)i;
    cp_ck_writer *w;
    cp_status s = cp_checkpoint_begin(&w, path, SCEN, m);
    uint64_t d1[2] = {19, n / 19}, d2[1] = {100};
    if (s == CP_OK) s = cp_checkpoint_add_i64(w, "step", k, m);
    if (s == CP_OK) s = cp_checkpoint_add_array(w, "populations", CP_CK_F64, 2, d1, f, m);
    if (s == CP_OK) s = cp_checkpoint_add_array(w, "C.H2O2", CP_CK_F32, 1, d2, c, m);
    if (s == CP_OK) s = cp_checkpoint_add_f64(w, "time", 0.5 * (double)k, m);
    if (s == CP_OK) s = cp_checkpoint_commit(&w, m);
    else cp_checkpoint_abort(&w);
    free(f);
    return s;
}

/* open and check every value against its step; returns step or -1 */
static long verify_ck(const char *path, size_t n, cp_msg *m)
{
    cp_ck_reader *r;
    if (cp_checkpoint_open(&r, path, SCEN, m) != CP_OK) return -1;
    int64_t k = -1;
    double t = 0;
    double *f = malloc(n * sizeof *f);
    float c[100];
    uint64_t d1[2] = {19, n / 19}, d2[1] = {100};
    long ok = -1;
    if (cp_checkpoint_read_i64(r, "step", &k, m) == CP_OK &&
        cp_checkpoint_read_f64(r, "time", &t, m) == CP_OK &&
        cp_checkpoint_read_array(r, "populations", CP_CK_F64, 2, d1, f, m) == CP_OK &&
        cp_checkpoint_read_array(r, "C.H2O2", CP_CK_F32, 1, d2, c, m) == CP_OK) {
        ok = (long)k;
        if (t != 0.5 * (double)k) ok = -1;
        for (size_t i = 0; i < n && ok >= 0; i++)
            if (f[i] != (double)k + 1e-6 * (double)i) ok = -1;
        for (int i = 0; i < 100 && ok >= 0; i++)
            if (c[i] != (float)k + 0.5f * (float)i) ok = -1;
        if (ok < 0) snprintf(m->text, sizeof m->text, "values do not match step %ld", (long)k);
    }
    free(f);
    cp_checkpoint_close(&r);
    return ok;
}

static long file_size(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

/* mkdir -p */
static void make_dirs(const char *dir)
{
    char p[1024];
    snprintf(p, sizeof p, "%s", dir);
    for (char *c = p + 1; *c; c++)
        if (*c == '/') {
            *c = 0;
            mkdir(p, 0755);
            *c = '/';
        }
    mkdir(p, 0755);
}

static void test_roundtrip(const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/rt.ck", dir);
    cp_msg m = {{0}};
    cp_check_ok(write_ck(path, 7, 19 * 50, &m), &m, "write a checkpoint");
    cp_check(verify_ck(path, 19 * 50, &m) == 7, "read back step 7 and every value (%s)", m.text);
    cp_check(access(path, F_OK) == 0 && file_size(path) > 0, "checkpoint file exists");
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    cp_check(access(tmp, F_OK) != 0, "no .tmp left after commit");

    cp_ck_reader *r;
    cp_check_ok(cp_checkpoint_open(&r, path, NULL, &m), &m, "open without scenario check");
    cp_check(cp_checkpoint_count(r) == 4 && cp_checkpoint_has(r, "populations") &&
             !cp_checkpoint_has(r, "nope"), "4 entries listed");
    double buf[19 * 51];
    uint64_t wrong[2] = {19, 51};
    cp_check_error(cp_checkpoint_read_array(r, "populations", CP_CK_F64, 2, wrong, buf, &m),
                   CP_ERR_PARAM, &m, "19 x 50", "different lattice size refused");
    uint64_t d1[2] = {19, 50};
    cp_check_error(cp_checkpoint_read_array(r, "populations", CP_CK_F32, 2, d1, buf, &m),
                   CP_ERR_PARAM, &m, "expected f32", "different precision refused");
    cp_check_error(cp_checkpoint_read_array(r, "beads", CP_CK_F64, 2, d1, buf, &m),
                   CP_ERR_PARAM, &m, "no entry 'beads'", "missing array refused");
    double x;
    cp_check_error(cp_checkpoint_read_f64(r, "step", &x, &m), CP_ERR_PARAM, &m, "i64",
                   "scalar of the other type refused");
    cp_checkpoint_close(&r);
    cp_check(r == NULL, "close nulls the pointer");
    cp_check_error(cp_checkpoint_open(&r, path, "[domain]\nsize = 8 x 4 x 1 mm\n", &m),
                   CP_ERR_PARAM, &m, "different scenario", "restart with another scenario refused");

    /* the stored CRC is zlib's: compare with the well-known check value */
    cp_check(cp_crc32(0, "123456789", 9) == 0xCBF43926u, "CRC-32 check value 0xCBF43926");

    cp_ck_writer *w;
    cp_check_ok(cp_checkpoint_begin(&w, path, SCEN, &m), &m, "begin");
    cp_check_ok(cp_checkpoint_add_i64(w, "step", 1, &m), &m, "add step");
    cp_check_error(cp_checkpoint_add_i64(w, "step", 2, &m), CP_ERR_PARAM, &m, "twice",
                   "a name added twice is refused");
    cp_checkpoint_abort(&w);
    cp_check(access(tmp, F_OK) != 0 && verify_ck(path, 19 * 50, &m) == 7,
             "abort removes .tmp and keeps the previous checkpoint");

    cp_check_error(cp_checkpoint_begin(&w, "/nonexistent-folder/x/run.ck", SCEN, &m), CP_ERR_IO,
                   &m, "/nonexistent-folder/x/run.ck.tmp", "missing folder refused, path named");
    cp_check(strstr(m.text, "No such file") != NULL, "reason given: %s", m.text);
    cp_check_error(cp_checkpoint_open(&r, "/nonexistent-folder/run.ck", SCEN, &m), CP_ERR_IO, &m,
                   "/nonexistent-folder/run.ck", "missing checkpoint refused");
}

/* every truncation and every single-byte flip of a small checkpoint */
static void test_corruption(const char *dir)
{
    char path[1024], bad[1100];
    snprintf(path, sizeof path, "%s/small.ck", dir);
    snprintf(bad, sizeof bad, "%s/bad.ck", dir);
    cp_msg m = {{0}};
    cp_check_ok(write_ck(path, 3, 19 * 4, &m), &m, "write a small checkpoint");
    long size = file_size(path);
    FILE *fp = fopen(path, "rb");
    unsigned char *img = malloc((size_t)size);
    if (!fp || fread(img, 1, (size_t)size, fp) != (size_t)size) {
        cp_check(0, "read back %s", path);
        return;
    }
    fclose(fp);

    int n_trunc_ok = 0, n_trunc = 0;
    for (long len = 0; len < size; len++) {
        FILE *b = fopen(bad, "wb");
        fwrite(img, 1, (size_t)len, b);
        fclose(b);
        cp_ck_reader *r = NULL;
        cp_status s = cp_checkpoint_open(&r, bad, SCEN, &m);
        n_trunc++;
        if (s == CP_ERR_IO && strstr(m.text, "truncated") && strstr(m.text, bad) && !r)
            n_trunc_ok++;
        else if (n_trunc - n_trunc_ok == 1)
            printf("  first failure: length %ld: %s\n", len, m.text);
        cp_checkpoint_close(&r);
    }
    cp_check(n_trunc_ok == n_trunc, "all %d truncations (0 .. %ld bytes) refused with "
             "'truncated' and the path (%d ok)", n_trunc, size - 1, n_trunc_ok);

    int n_flip_ok = 0, n_flip = 0;
    for (long off = 0; off < size; off++) {
        img[off] ^= 0x5a;
        FILE *b = fopen(bad, "wb");
        fwrite(img, 1, (size_t)size, b);
        fclose(b);
        img[off] ^= 0x5a;
        cp_ck_reader *r = NULL;
        cp_status s = cp_checkpoint_open(&r, bad, SCEN, &m);
        n_flip++;
        if (s == CP_ERR_IO && (strstr(m.text, "corrupt") || strstr(m.text, "truncated")) &&
            strstr(m.text, bad) && !r)
            n_flip_ok++;
        else if (n_flip - n_flip_ok == 1)
            printf("  first failure: byte %ld: status %d: %s\n", off, (int)s, m.text);
        cp_checkpoint_close(&r);
    }
    cp_check(n_flip_ok == n_flip, "all %d single-byte flips refused with 'corrupt' and the "
             "path (%d ok)", n_flip, n_flip_ok);
    /* a message, for the record */
    {
        img[size / 2] ^= 0xff;
        FILE *b = fopen(bad, "wb");
        fwrite(img, 1, (size_t)size, b);
        fclose(b);
        cp_ck_reader *r;
        cp_status s = cp_checkpoint_open(&r, bad, SCEN, &m);
        printf("  e.g. a flipped byte in the middle: %s: %s\n", cp_status_name(s), m.text);
        cp_checkpoint_close(&r);
    }
    free(img);
}

/* SIGKILL a child that commits checkpoints in a loop, at random moments */
static void test_kill(const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/kill.ck", dir);
    size_t n = 19 * 5000; /* 760 KB per checkpoint */
    cp_msg m = {{0}};
    unlink(path);
    cp_check_ok(write_ck(path, 0, n, &m), &m, "initial checkpoint");
    srand((unsigned)time(NULL));
    int rounds = 25, intact = 0, advanced = 0;
    long last = 0;
    for (int round = 0; round < rounds; round++) {
        pid_t pid = fork();
        if (pid == 0) {
            cp_msg cm;
            for (long k = last + 1;; k++)
                if (write_ck(path, k, n, &cm) != CP_OK) _exit(3);
        }
        /* 1 .. 200 ms: a commit (write + 2 fsync) takes ms to tens of ms */
        struct timespec ts = {0, (long)(rand() % 200 + 1) * 1000000L};
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        int st;
        waitpid(pid, &st, 0);
        long k = verify_ck(path, n, &m);
        if (k >= 0) intact++;
        else printf("  round %d: %s\n", round, m.text);
        if (k > last) advanced++;
        if (k >= 0) last = k;
    }
    cp_check(intact == rounds, "after %d SIGKILLs during commits the checkpoint is always a "
             "complete one (%d intact, %d rounds saw new commits, last step %ld)",
             rounds, intact, advanced, last);
}

/* disk full: a 1 MB tmpfs if we may mount one; the previous checkpoint stays */
static void test_disk_full_tmpfs(const char *dir)
{
    char mnt[1024], cmd[1200], path[1100];
    snprintf(mnt, sizeof mnt, "%s/tmpfs", dir);
    mkdir(mnt, 0755);
    snprintf(cmd, sizeof cmd, "mount -t tmpfs -o size=1m tmpfs '%s' 2>/dev/null", mnt);
    if (geteuid() != 0 || system(cmd) != 0) {
        printf("SKIP disk full on a 1 MB tmpfs: cannot mount one here (not root?)\n");
        rmdir(mnt);
        return;
    }
    snprintf(path, sizeof path, "%s/run.ck", mnt);
    cp_msg m = {{0}};
    cp_check_ok(write_ck(path, 1, 19 * 2000, &m), &m, "300 KB checkpoint on a 1 MB tmpfs");
    cp_status s = write_ck(path, 2, 19 * 10000, &m); /* 1.5 MB */
    cp_check_error(s, CP_ERR_IO, &m, "No space left on device", "1.5 MB checkpoint: disk full");
    cp_check(strstr(m.text, "untouched") && strstr(m.text, path), "message: %s", m.text);
    char tmp[1200];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    cp_check(access(tmp, F_OK) != 0, "partial .tmp removed");
    cp_check(verify_ck(path, 19 * 2000, &m) == 1, "previous checkpoint intact (%s)", m.text);
    cp_check_ok(write_ck(path, 3, 19 * 2000, &m), &m, "space freed: the next one succeeds");

    /* read-only folder: root ignores permission bits, so remount read-only */
    snprintf(cmd, sizeof cmd, "mount -o remount,ro '%s' 2>/dev/null", mnt);
    if (system(cmd) == 0) {
        cp_check_error(write_ck(path, 4, 19 * 10, &m), CP_ERR_IO, &m, "Read-only file system",
                       "read-only folder refused");
        cp_check(verify_ck(path, 19 * 2000, &m) == 3, "checkpoint on a read-only folder still "
                 "readable");
    }
    snprintf(cmd, sizeof cmd, "umount '%s'", mnt);
    if (system(cmd) != 0) printf("  warning: could not unmount %s\n", mnt);
    rmdir(mnt);
}

/* disk full without mounting: RLIMIT_FSIZE makes write() fail with EFBIG */
static void test_disk_full_rlimit(const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/limit.ck", dir);
    cp_msg m = {{0}};
    cp_check_ok(write_ck(path, 5, 19 * 2000, &m), &m, "checkpoint before the limit");
    pid_t pid = fork();
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {1u << 20, 1u << 20};
        setrlimit(RLIMIT_FSIZE, &rl);
        cp_msg cm = {{0}};
        cp_status s = write_ck(path, 6, 19 * 10000, &cm);
        _exit(s == CP_ERR_IO && strstr(cm.text, "File too large") && strstr(cm.text, "untouched")
                  ? 0 : 1);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    cp_check(WIFEXITED(st) && WEXITSTATUS(st) == 0,
             "file size limit 1 MB: write failure reported as CP_ERR_IO 'File too large'");
    cp_check(verify_ck(path, 19 * 2000, &m) == 5, "previous checkpoint intact (%s)", m.text);
}

int main(int argc, char **argv)
{
    const char *dir = argc > 1 ? argv[1] : ".";
    make_dirs(dir);
    test_roundtrip(dir);
    test_corruption(dir);
    test_kill(dir);
    test_disk_full_tmpfs(dir);
    test_disk_full_rlimit(dir);
    return cp_test_finish();
}
