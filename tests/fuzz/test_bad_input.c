/* test_bad_input.c — input that is not a scenario, or a scenario with values
 * no run can use: each must fail with a clear message (checked here) and no
 * scenario. Complements tests/driver/test_scenario.c, which covers the
 * schema's own checks (unknown keys, units, tau, posts at walls, ...).
 * Usage: test_bad_input DIR   (DIR = tests/fuzz/bad: binary, JSON, empty) */
#include "cp_test.h"
#include "scenario.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DOMAIN "[domain]\nsize = 40 x 40 x 10 cells\ndx = 100 um\n"
#define FLUID "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ndt = 1.67e-3 s\n"
#define RUN "[run]\nduration = 60 s\n"
#define BASE DOMAIN FLUID RUN /* lines 1-9 */
#define POST(name, x, y) "[post " name "]\nx = " x "\ny = " y "\nkappa_b = 0.057 pN mm^2\nlength = 0.8 mm\n"

/* text must fail with code and a message containing needle */
static void expect_error(const char *what, const char *text, cp_status code, const char *needle)
{
    cp_msg m = {{0}};
    cp_scenario *s = NULL;
    cp_status st = cp_scenario_load_string(text, "bad.ini", NULL, 0, &s, &m);
    cp_check_error(st, code, &m, needle, what);
    cp_check(s == NULL, "%s: no scenario returned on error", what);
    cp_scenario_destroy(&s);
}

static void expect_file_error(const char *dir, const char *file, cp_status code, const char *needle)
{
    char path[1024], what[1100];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    snprintf(what, sizeof what, "file %s", file);
    cp_msg m = {{0}};
    cp_scenario *s = NULL;
    cp_check_error(cp_scenario_load(path, NULL, 0, &s, &m), code, &m, needle, what);
    cp_check(s == NULL, "%s: no scenario returned on error", what);
    cp_scenario_destroy(&s);
}

static void test_not_ini(const char *dir)
{
    /* a data file: the reader refuses NUL bytes before parsing */
    expect_file_error(dir, "garbage_nul.bin", CP_ERR_IO, "garbage_nul.bin' contains NUL bytes; is it a scenario file?");
    /* binary without NUL (a PNG header): the line is quoted with its bytes escaped */
    expect_file_error(dir, "garbage.bin", CP_ERR_PARAM, "garbage.bin:1: cannot read '\\x89PNG': expected 'key = value'");
    expect_error("control bytes in a line", BASE "dx\x01\x02 = 3\n", CP_ERR_PARAM,
                 "bad.ini:10: byte 0x01 in column 3 is a control character; is this a scenario (text) file?");
    expect_error("CR-only line ends", "[domain]\rsize = 40 x 40 x 10 cells\rdx = 100 um\r", CP_ERR_PARAM,
                 "bad.ini:1: carriage return in column 9 inside a line: the file has CR-only line ends; "
                 "convert them to LF (tr '\\r' '\\n')");
    expect_file_error(dir, "scenario.json", CP_ERR_PARAM,
                      "scenario.json: starts with '{': this looks like JSON; a scenario is an INI file");
    expect_error("one-line JSON", "  {\"domain\": {\"size\": \"4 mm x 4 mm x 1 mm\"}}", CP_ERR_PARAM,
                 "bad.ini: starts with '{': this looks like JSON");
    expect_file_error(dir, "empty.ini", CP_ERR_PARAM,
                      "empty.ini: no [section] in it: the file is empty or only comments; a scenario needs at "
                      "least [domain], [fluid] and [run]");
    /* a big file is refused before it is parsed (parsing is quadratic in
     * the worst case); 300 KiB of comments */
    char big[] = "/tmp/cp_bad_input_XXXXXX";
    int fd = mkstemp(big);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (cp_check(f != NULL, "temporary file for the size limit")) {
        for (int i = 0; i < 300 * 1024 / 64; i++) fprintf(f, "; %061d\n", i);
        fclose(f);
        cp_msg m = {{0}};
        cp_scenario *s = NULL;
        cp_check_error(cp_scenario_load(big, NULL, 0, &s, &m), CP_ERR_IO, &m,
                       "is larger than 256 KiB; is it a scenario file?", "300 KiB file");
        cp_scenario_destroy(&s);
        unlink(big);
    }
    expect_error("only comments", "; nothing here\n# nor here\n\n", CP_ERR_PARAM, "bad.ini: no [section] in it");
    expect_error("empty string", "", CP_ERR_PARAM, "bad.ini: no [section] in it");
}

static void test_huge_and_nonfinite(void)
{
    /* 1e308 mm is a finite double (1e305 m) but 1e309 cells: the old test
     * let lround(inf) through as a whole number */
    expect_error("size 1e308 mm", "[domain]\nsize = 1e308 mm x 4 mm x 1 mm\ndx = 100 um\n" FLUID RUN, CP_ERR_PARAM,
                 "bad.ini:2: [domain] size = 1e308 mm x 4 mm x 1 mm: Lx = 1e+308 mm is inf cells of dx = 100 um; "
                 "the limit is 100000 per axis");
    expect_error("size 1e308 mm, periodic", "[domain]\nsize = 1e308 mm x 4 mm x 1 mm\ndx = 100 um\n"
                 "boundary = periodic\n" FLUID RUN, CP_ERR_PARAM, "the limit is 100000 per axis");
    expect_error("size 1e400 (not a double)", "[domain]\nsize = 1e400 x 40 x 10 cells\ndx = 100 um\n" FLUID RUN,
                 CP_ERR_PARAM, "bad.ini:2: [domain] size = 1e400 x 40 x 10 cells: component 1: '1e400 cells' is not "
                 "a finite number");
    expect_error("dx 1e400 mm", "[domain]\nsize = 40 x 40 x 10 cells\ndx = 1e400 mm\n" FLUID RUN, CP_ERR_PARAM,
                 "bad.ini:3: [domain] dx = 1e400 mm: '1e400 mm' is not a finite number; expected a length");
    expect_error("cells overflowing SI", "[domain]\nsize = 1e308 x 4 x 4 cells\ndx = 10 m\n" FLUID RUN, CP_ERR_PARAM,
                 "component 1: '1e308 cells' overflows in SI units (dx = 10 m)");
    expect_error("nu 1e308 (tau overflows)", DOMAIN "[fluid]\nnu = 1e308 m^2/s\nrho0 = 1000 kg/m^3\ndt = 1.67e-3 s\n" RUN,
                 CP_ERR_PARAM, "bad.ini:7: [fluid] dt = 1.67e-3 s: tau = 1/2 + 3 nu dt/dx^2 overflows (nu = 1e+308 m^2/s");
    expect_error("duration 1e308 s", DOMAIN FLUID "[run]\nduration = 1e308 s\n", CP_ERR_PARAM,
                 "bad.ini:9: [run] duration = 1e308 s: too many steps");
    expect_error("output interval 1e300 s", BASE "output_interval = 1e300 s\n", CP_ERR_PARAM,
                 "bad.ini:10: [run] output_interval = 1e300 s: is 5.988e+302 time steps of dt = 0.00167 s; the limit is 9e15");
    expect_error("rho0 1e308 kg/m^3 times prefix", DOMAIN "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1e308 g/mm^3\ndt = 1.67e-3 s\n" RUN,
                 CP_ERR_PARAM, "'1e308 g/mm^3' overflows in SI units");
    /* NaN and Inf written as numbers, in any case and sign */
    expect_error("nan mm", "[domain]\nsize = 40 x 40 x 10 cells\ndx = nan mm\n" FLUID RUN, CP_ERR_PARAM,
                 "bad.ini:3: [domain] dx = nan mm: 'nan mm' is not a finite number; expected a length (e.g. '0.8 mm')");
    expect_error("inf s", DOMAIN FLUID "[run]\nduration = inf s\n", CP_ERR_PARAM,
                 "bad.ini:9: [run] duration = inf s: 'inf s' is not a finite number; expected a time");
    expect_error("-Infinity s", DOMAIN "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ndt = -Infinity s\n" RUN,
                 CP_ERR_PARAM, "'-Infinity s' is not a finite number");
    expect_error("NaN tau", DOMAIN "[fluid]\nnu = 1e-6 m^2/s\nrho0 = 1000 kg/m^3\ntau = NaN\n" RUN, CP_ERR_PARAM,
                 "bad.ini:7: [fluid] tau = NaN: 'NaN' is not a finite number");
    expect_error("nan in a vector", BASE "[body_force]\nforce_density = 0, nan, 0 N/m^3\n", CP_ERR_PARAM,
                 "component 2: 'nan' is not a finite number");
    expect_error("inf post x", BASE POST("p", "inf mm", "2 mm"), CP_ERR_PARAM,
                 "bad.ini:11: [post p] x = inf mm: 'inf mm' is not a finite number");
}

static void test_negative(void)
{
    expect_error("negative size", "[domain]\nsize = -4 mm x 4 mm x 1 mm\ndx = 100 um\n" FLUID RUN, CP_ERR_PARAM,
                 "bad.ini:2: [domain] size = -4 mm x 4 mm x 1 mm: Lx = -0.004 m must be > 0");
    expect_error("zero size", "[domain]\nsize = 40 x 0 x 10 cells\ndx = 100 um\n" FLUID RUN, CP_ERR_PARAM,
                 "Ly = 0 m must be > 0");
    expect_error("negative dx", "[domain]\nsize = 4 x 4 x 1 mm\ndx = -100 um\n" FLUID RUN, CP_ERR_PARAM,
                 "bad.ini:3: [domain] dx = -100 um: the cell size must be > 0");
    expect_error("negative radius", BASE POST("p", "2 mm", "2 mm") "radius = -1 cells\n", CP_ERR_PARAM,
                 "bad.ini:15: [post p] radius = -1 cells: must be > 0");
    expect_error("negative post length", BASE "[post p]\nx = 2 mm\ny = 2 mm\nkappa_b = 0.057 pN mm^2\nlength = -0.8 mm\n",
                 CP_ERR_PARAM, "bad.ini:14: [post p] length = -0.8 mm: length must exceed anchor_height");
    expect_error("negative duration", DOMAIN FLUID "[run]\nduration = -60 s\n", CP_ERR_PARAM,
                 "bad.ini:9: [run] duration = -60 s: must be at least one time step");
    expect_error("negative count", BASE "[array g]\norigin = 1 mm, 1 mm\nspacing = 1 mm, 1 mm\ncount = -2 x 2\n"
                 "kappa_b = 0.1 pN mm^2\n", CP_ERR_PARAM, "counts must be whole numbers in [1, 1000]");
}

/* 100000 x 100000 x 1000 cells (1e13) passes the per-axis limit; the
 * fields would need petabytes. Refused during validation with both numbers. */
static void test_memory(void)
{
    const char *text = "[domain]\nsize = 100000 x 100000 x 1000 cells\ndx = 100 um\n" FLUID
                       "[species A]\nD = 1e-9 m^2/s\nbeta = 0 1/M\nC0 = 1 mM\n" RUN;
    cp_lbm_params p;
    cp_lbm_params_default(&p);
    p.nx = p.ny = 100000;
    p.nz = 1000;
    /* lattice + 2 species fields of 1e13 cells */
    double need = (double)cp_lbm_bytes(&p) + 2.0 * 1e13 * sizeof(cp_real);
    double have = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGE_SIZE);
    char want[200], have_s[120];
    snprintf(want, sizeof want, "bad.ini:2: [domain] size = 100000 x 100000 x 1000 cells: 100000 x 100000 x 1000 "
             "cells need %.0f bytes", need);
    snprintf(have_s, sizeof have_s, "more than this machine's physical memory of %.0f bytes", have);
    cp_msg m = {{0}};
    cp_scenario *s = NULL;
    cp_status st = cp_scenario_load_string(text, "bad.ini", NULL, 0, &s, &m);
    cp_check_error(st, CP_ERR_NOMEM, &m, want, "1e13 cells: refused with the bytes needed");
    cp_check(strstr(m.text, have_s) != NULL, "  ... and the physical memory: %s", have_s);
    cp_check(s == NULL, "1e13 cells: no scenario");
    cp_scenario_destroy(&s);
    /* the check counts species: a domain whose lattice alone fits may not */
    cp_check(need > have, "the test scene exceeds this machine (%.3g > %.3g bytes)", need, have);
}

static void test_posts_outside(void)
{
    expect_error("post at negative x", BASE POST("p", "-1 mm", "2 mm"), CP_ERR_PARAM,
                 "bad.ini:11: [post p] x = -1 mm: post 'p': anchor x = -1 mm lies outside the chamber [0, 4 mm]");
    expect_error("post beyond Ly", BASE POST("p", "2 mm", "50 cells"), CP_ERR_PARAM,
                 "bad.ini:12: [post p] y = 50 cells: post 'p': anchor y = 5 mm lies outside the chamber [0, 4 mm]");
    expect_error("array member beyond Lx", BASE "[array g]\norigin = 0.4 mm, 0.4 mm\nspacing = 0.8 mm, 0.8 mm\n"
                 "count = 6 x 1\nkappa_b = 0.1 pN mm^2\nlength = 0.8 mm\n", CP_ERR_PARAM,
                 "bad.ini:10: [array g] post 'g.6.1': anchor x = 4.4 mm lies outside the chamber [0, 4 mm]");
    const char *ov[] = {"post p.x=10 mm"};
    cp_msg m = {{0}};
    cp_scenario *s = NULL;
    cp_check_error(cp_scenario_load_string(BASE POST("p", "2 mm", "2 mm"), "bad.ini", ov, 1, &s, &m), CP_ERR_PARAM,
                   &m, "override 'post p.x=10 mm': [post p] x = 10 mm: post 'p': anchor x = 10 mm lies outside",
                   "override moves a post outside the chamber");
    cp_scenario_destroy(&s);
}

static void test_duplicates(void)
{
    /* spelled differently, the same section */
    expect_error("duplicate [ run ]", BASE "[ run ]\n", CP_ERR_PARAM, "bad.ini:10: duplicate section [run] (first at line 8)");
    expect_error("duplicate [post  p]", BASE POST("p", "2 mm", "2 mm") "[post  p]\nx = 1 mm\n", CP_ERR_PARAM,
                 "bad.ini:15: duplicate section [post p] (first at line 10)");
    expect_error("duplicate [domain] at the end", BASE "[domain]\nsize = 4 x 4 x 1 mm\n", CP_ERR_PARAM,
                 "bad.ini:10: duplicate section [domain] (first at line 1)");
    expect_error("too many posts", "[domain]\nsize = 1000 x 1000 x 3 cells\ndx = 100 um\n" FLUID RUN
                 "[array a]\norigin = 1 mm, 1 mm\nspacing = 1 mm, 1 mm\ncount = 100 x 100\nkappa_b = 0.1 pN mm^2\n"
                 "[array b]\norigin = 1.5 mm, 1.5 mm\nspacing = 1 mm, 1 mm\ncount = 1 x 1\nkappa_b = 0.1 pN mm^2\n",
                 CP_ERR_PARAM, "bad.ini:18: [array b] count = 1 x 1: brings the number of posts to 10001; the limit is 10000");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s DIR (tests/fuzz/bad)\n", argv[0]);
        return 2;
    }
    test_not_ini(argv[1]);
    test_huge_and_nonfinite();
    test_negative();
    test_memory();
    test_posts_outside();
    test_duplicates();
    return cp_test_finish();
}
