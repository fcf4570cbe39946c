/* cp_test.h — a minimal check library for the CTest executables.
 *
 * Each check prints one line (PASS/FAIL, what, the measured value and the
 * tolerance with where it comes from); cp_test_finish() prints the summary
 * line "N passed, N failed" and returns the exit code.
 */
#ifndef CP_TEST_H
#define CP_TEST_H

#include "cp_common.h"

/* Tolerance for the build's precision: a in double builds, b in float. */
#if defined(CP_REAL_FLOAT)
#define CP_TOL(dbl, flt) (flt)
#else
#define CP_TOL(dbl, flt) (dbl)
#endif

/* check that cond holds; fmt describes what was checked */
int cp_check(int cond, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* check |value - expect| <= tol (absolute) */
int cp_check_abs(double value, double expect, double tol, const char *what);
/* check |value - expect| <= tol * |expect| (relative) */
int cp_check_rel(double value, double expect, double tol, const char *what);
/* check lo <= value <= hi */
int cp_check_range(double value, double lo, double hi, const char *what);
/* a status was CP_OK; prints the message otherwise */
int cp_check_ok(cp_status s, const cp_msg *m, const char *what);
/* a status was code and the message contains needle */
int cp_check_error(cp_status s, cp_status code, const cp_msg *m,
                   const char *needle, const char *what);
/* summary line and exit status (0 if nothing failed) */
int cp_test_finish(void);

#endif
