/* clock.h — wall-clock seconds and a duration for progress lines (the run
 * loop in main.c and the sweep in sweep.c; header-only). */
#ifndef CP_CLOCK_H
#define CP_CLOCK_H

#include <stdio.h>
#include <time.h>

/* monotonic wall-clock time in seconds */
static inline double cp_wall(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* "12.3 s", "4.56 min" or "1.234 h" */
static inline void cp_fmt_duration(double s, char *buf, size_t n)
{
    if (s < 120) snprintf(buf, n, "%.1f s", s);
    else if (s < 7200) snprintf(buf, n, "%.2f min", s / 60);
    else snprintf(buf, n, "%.3f h", s / 3600);
}

#endif /* CP_CLOCK_H */
