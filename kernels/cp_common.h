/* cp_common.h — types, status codes and error messages shared by every kernel.
 *
 * Kernels do no I/O: a function that can fail returns a cp_status and, when a
 * cp_msg is given, writes a sentence into it that names the offending value and
 * the limit ("tau = 0.5003 is below the stability margin 0.51; ..."). The driver
 * prints that sentence and exits non-zero.
 */
#ifndef CP_COMMON_H
#define CP_COMMON_H

#include <stddef.h>
#include <stdarg.h>

/* Storage precision of populations and fields (CMake option CP_REAL). */
#if defined(CP_REAL_FLOAT)
typedef float cp_real;
#define CP_REAL_NAME "float"
#else
typedef double cp_real;
#define CP_REAL_NAME "double"
#endif

/* Every array the kernels allocate starts on this boundary (one cache line,
 * one AVX-512 vector). */
#define CP_ALIGN 64

typedef enum {
    CP_OK = 0,
    CP_ERR_PARAM,    /* a parameter is outside its valid range            */
    CP_ERR_NOMEM,    /* an allocation failed or would be too large        */
    CP_ERR_IO,       /* reading or writing a file failed (driver only)    */
    CP_ERR_UNSTABLE, /* a stability limit is exceeded or a run blew up    */
    CP_ERR_STATE     /* a call made in the wrong order / on a bad object  */
} cp_status;

/* A message buffer owned by the caller; kernels only write into it. */
typedef struct {
    char text[512];
} cp_msg;

/* Write a formatted message (if msg != NULL) and return code. */
cp_status cp_fail(cp_msg *msg, cp_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Short name of a status code ("bad parameter", ...). */
const char *cp_status_name(cp_status s);

/* Propagate a failing status to the caller. */
#define CP_TRY(expr)                                                           \
    do {                                                                       \
        cp_status cp_try_s_ = (expr);                                          \
        if (cp_try_s_ != CP_OK) return cp_try_s_;                              \
    } while (0)

/* Aligned, zeroed allocation; NULL on failure or on size overflow. */
void *cp_alloc(size_t nbytes);
void cp_free(void *p);

/* Debug-only assertion for hot paths (compiled out with NDEBUG). */
#ifdef NDEBUG
#define CP_ASSERT(c) ((void)0)
#else
#include <assert.h>
#define CP_ASSERT(c) assert(c)
#endif



/* The row partition every kernel shares: thread t of the current team of nt
 * gets rows [n t / nt, n (t+1) / nt) (all n rows outside a parallel region).
 * The sweeps, the FTCS update and first touch all use it, so a thread works
 * on the memory it touched first and reads the velocities it wrote. */
void cp_team_rows(size_t n, size_t *r0, size_t *r1);

/* A barrier of the current team, a no-op outside a parallel region. */
void cp_team_barrier(void);

/* Prefetch for writing (a hint: no data changes) the lines of rows
 * [r0, r0 + span) and [r1 - span, r1) of n arrays of rows of nx elements:
 * the ends of a thread's rows, which its neighbours read, taken back before
 * this thread rewrites them. */
void cp_prefetch_row_ends(const cp_real *const *arrays, int n, size_t r0, size_t r1,
                          size_t span, size_t nx);

/* Flush subnormal results to zero and treat subnormal inputs as zero in the
 * calling thread (x86 MXCSR FTZ/DAZ; no-op elsewhere). This problem is nearly
 * quiescent, so non-equilibrium parts decay into the subnormal range where
 * x86 arithmetic slows by large factors. Call once in every compute thread,
 * e.g. cp_fp_flush_denormals_all() at start-up. Returns 1 if supported. */
int cp_fp_flush_denormals(void);
/* The same in every thread of an OpenMP parallel region it opens. */
int cp_fp_flush_denormals_all(void);
#endif /* CP_COMMON_H */
