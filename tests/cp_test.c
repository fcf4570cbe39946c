#include "cp_test.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int n_pass, n_fail;

static int report(int ok, const char *line)
{
    printf("%s  %s\n", ok ? "PASS" : "FAIL", line);
    fflush(stdout);
    if (ok) n_pass++; else n_fail++;
    return ok;
}

int cp_check(int cond, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return report(cond != 0, buf);
}

int cp_check_abs(double value, double expect, double tol, const char *what)
{
    double err = fabs(value - expect);
    return cp_check(err <= tol, "%s: %.10g vs %.10g, |err| = %.3e (tol %.1e)",
                    what, value, expect, err, tol);
}

int cp_check_rel(double value, double expect, double tol, const char *what)
{
    double err = fabs(value - expect) / fmax(fabs(expect), 1e-300);
    return cp_check(err <= tol, "%s: %.10g vs %.10g, rel err = %.3e (tol %.1e)",
                    what, value, expect, err, tol);
}

int cp_check_range(double value, double lo, double hi, const char *what)
{
    return cp_check(value >= lo && value <= hi, "%s: %.6g in [%.6g, %.6g]",
                    what, value, lo, hi);
}

int cp_check_ok(cp_status s, const cp_msg *m, const char *what)
{
    return cp_check(s == CP_OK, "%s: %s%s%s", what, cp_status_name(s),
                    s == CP_OK ? "" : ": ", s == CP_OK ? "" : m->text);
}

int cp_check_error(cp_status s, cp_status code, const cp_msg *m,
                   const char *needle, const char *what)
{
    int ok = s == code && strstr(m->text, needle) != NULL;
    return cp_check(ok, "%s: expected '%s' error containing \"%s\", got '%s': %s",
                    what, cp_status_name(code), needle, cp_status_name(s),
                    m->text);
}

int cp_test_finish(void)
{
    printf("%d passed, %d failed\n", n_pass, n_fail);
    return n_fail == 0 ? 0 : 1;
}
