#include "cp_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>

cp_status cp_fail(cp_msg *msg, cp_status code, const char *fmt, ...)
{
    if (msg) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg->text, sizeof msg->text, fmt, ap);
        va_end(ap);
    }
    return code;
}

const char *cp_status_name(cp_status s)
{
    switch (s) {
    case CP_OK: return "ok";
    case CP_ERR_PARAM: return "bad parameter";
    case CP_ERR_NOMEM: return "out of memory";
    case CP_ERR_IO: return "I/O error";
    case CP_ERR_UNSTABLE: return "unstable";
    case CP_ERR_STATE: return "bad state";
    }
    return "unknown status";
}

void *cp_alloc(size_t nbytes)
{
    if (nbytes == 0) nbytes = CP_ALIGN;
    if (nbytes > SIZE_MAX - CP_ALIGN) return NULL;
    size_t n = (nbytes + CP_ALIGN - 1) / CP_ALIGN * CP_ALIGN;
    void *p = aligned_alloc(CP_ALIGN, n);
    if (p) memset(p, 0, n);
    return p;
}

void cp_free(void *p) { free(p); }

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

void cp_team_rows(size_t n, size_t *r0, size_t *r1)
{
    int t = 0, nt = 1;
#ifdef _OPENMP
    t = omp_get_thread_num();
    nt = omp_get_num_threads();
#endif
    *r0 = n * (size_t)t / (size_t)nt;
    *r1 = n * (size_t)(t + 1) / (size_t)nt;
}

void cp_prefetch_row_ends(const cp_real *const *arrays, int n, size_t r0, size_t r1,
                          size_t span, size_t nx)
{
    if (r1 <= r0) return;
    if (span > r1 - r0) span = r1 - r0;
    const size_t a1 = r0 + span;                       /* first rows: [r0, a1)  */
    const size_t b0 = r1 - span > a1 ? r1 - span : a1; /* last rows: [b0, r1)   */
    const size_t line = 64 / sizeof(cp_real);
    for (int k = 0; k < n; k++) {
        for (size_t c = r0 * nx; c < a1 * nx; c += line) __builtin_prefetch(arrays[k] + c, 1, 3);
        for (size_t c = b0 * nx; c < r1 * nx; c += line) __builtin_prefetch(arrays[k] + c, 1, 3);
    }
}

void cp_team_barrier(void)
{
#ifdef _OPENMP
    if (omp_in_parallel()) {
#pragma omp barrier
    }
#endif
}

int cp_fp_flush_denormals(void)
{
#if defined(__SSE2__)
    /* FTZ (bit 15) and DAZ (bit 6) */
    _mm_setcsr(_mm_getcsr() | 0x8040u);
    return 1;
#else
    return 0;
#endif
}

int cp_fp_flush_denormals_all(void)
{
    int ok = 1;
#pragma omp parallel reduction(&& : ok)
    ok = cp_fp_flush_denormals();
    return ok;
}
