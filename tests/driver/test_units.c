/* test_units.c — parsing of values with units and SI <-> lattice conversion.
 * Expected SI values are computed by hand; the tolerance 1e-12 (relative) is
 * a few ulps of the products of prefixes and powers the parser forms. */
#include "cp_test.h"
#include "units.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void ok(const char *text, cp_quantity q, double expect)
{
    double v = NAN;
    cp_msg m = {{0}};
    char what[160];
    snprintf(what, sizeof what, "'%s' as %s", text, cp_quantity_name(q));
    if (cp_check_ok(cp_units_parse(text, q, &v, &m), &m, what))
        cp_check_rel(v, expect, 1e-12, what);
}

static void bad(const char *text, cp_quantity q, const char *needle)
{
    double v;
    cp_msg m = {{0}};
    char what[160];
    snprintf(what, sizeof what, "reject '%s' as %s", text, cp_quantity_name(q));
    cp_check_error(cp_units_parse(text, q, &v, &m), CP_ERR_PARAM, &m, needle, what);
}

int main(void)
{
    /* every unit the scenarios use */
    ok("0.8 mm", CP_Q_LENGTH, 0.8e-3);
    ok("100 um", CP_Q_LENGTH, 100e-6);
    ok("100 \xc2\xb5m", CP_Q_LENGTH, 100e-6);  /* µm, micro sign   */
    ok("100 \xce\xbcm", CP_Q_LENGTH, 100e-6);  /* μm, Greek mu     */
    ok("4 cm", CP_Q_LENGTH, 0.04);
    ok("-2.5e-1 m", CP_Q_LENGTH, -0.25);
    ok("0.057 pN mm^2", CP_Q_BENDING, 0.057e-12 * 1e-6);
    ok("0.057 pN*mm^2", CP_Q_BENDING, 0.057e-18);
    ok("5.7e-20 N m\xc2\xb2", CP_Q_BENDING, 5.7e-20); /* m² */
    ok("50 mM", CP_Q_CONCENTRATION, 50.0);             /* mol/m^3 */
    ok("0.75 mM", CP_Q_CONCENTRATION, 0.75);
    ok("2 M", CP_Q_CONCENTRATION, 2000.0);
    ok("10 uM", CP_Q_CONCENTRATION, 1e-2);
    ok("3 mol/m^3", CP_Q_CONCENTRATION, 3.0);
    ok("1 mmol/L", CP_Q_CONCENTRATION, 1.0);
    ok("4 h", CP_Q_TIME, 14400.0);
    ok("30 min", CP_Q_TIME, 1800.0);
    ok("60s", CP_Q_TIME, 60.0);
    ok("1.67e-3 s", CP_Q_TIME, 1.67e-3);
    ok("1.67 ms", CP_Q_TIME, 1.67e-3);
    ok("1e-6 m^2/s", CP_Q_DIFFUSIVITY, 1e-6);
    ok("1.4e-9 m^2/s", CP_Q_DIFFUSIVITY, 1.4e-9);
    ok("1 mm^2/s", CP_Q_DIFFUSIVITY, 1e-6);
    ok("1e-6 m^2 s^-1", CP_Q_DIFFUSIVITY, 1e-6);
    ok("1000 kg/m^3", CP_Q_DENSITY, 1000.0);
    ok("1 g/cm^3", CP_Q_DENSITY, 1000.0);
    ok("9.81 m/s^2", CP_Q_ACCELERATION, 9.81);
    ok("1e-10 mol/s", CP_Q_RATE, 1e-10);
    ok("0.1 nmol/s", CP_Q_RATE, 1e-10);
    ok("1e-3 1/mM", CP_Q_INV_CONCENTRATION, 1e-3);  /* 1/(mol/m^3) = m^3/mol */
    ok("0.2 1/M", CP_Q_INV_CONCENTRATION, 0.2e-3);
    ok("2e-4 L/mmol", CP_Q_INV_CONCENTRATION, 2e-4);
    ok("1.6 mHz", CP_Q_FREQUENCY, 1.6e-3);
    ok("1.2e-3 1/s", CP_Q_FREQUENCY, 1.2e-3);
    ok("5 um/s", CP_Q_VELOCITY, 5e-6);
    ok("0.6", CP_Q_NUMBER, 0.6);
    ok(" 1.001 ", CP_Q_NUMBER, 1.001);
    ok("1 pN", CP_Q_FORCE, 1e-12);
    ok("1e-3 N/m^3", CP_Q_FORCE_DENSITY, 1e-3);
    ok("1 Pa/m", CP_Q_FORCE_DENSITY, 1.0);
    ok("2 uN/m", CP_Q_STIFFNESS, 2e-6);
    ok("2 kg/s^2", CP_Q_STIFFNESS, 2.0);
    /* angles (the posts' tilt): degrees are pi/180 rad; a bare number is
     * refused, since '2' could mean either */
    ok("2 deg", CP_Q_ANGLE, 2.0 * 3.14159265358979323846 / 180.0);
    ok("135 deg", CP_Q_ANGLE, 135.0 * 3.14159265358979323846 / 180.0);
    ok("35 mrad", CP_Q_ANGLE, 0.035);
    ok("0.5 rad", CP_Q_ANGLE, 0.5);
    bad("2", CP_Q_ANGLE, "missing unit: write '2 deg'");
    bad("2 mm", CP_Q_ANGLE, "an angle");

    /* lengths in cells */
    double v = 0;
    cp_msg m = {{0}};
    if (cp_check_ok(cp_units_parse_length("40 cells", 100e-6, &v, &m), &m, "'40 cells' with dx = 100 um"))
        cp_check_rel(v, 4e-3, 1e-12, "'40 cells' = 4 mm");
    if (cp_check_ok(cp_units_parse_length("1.75 cells", 100e-6, &v, &m), &m, "'1.75 cells'"))
        cp_check_rel(v, 1.75e-4, 1e-12, "'1.75 cells' = 0.175 mm");
    if (cp_check_ok(cp_units_parse_length("0.8 mm", 100e-6, &v, &m), &m, "'0.8 mm' via parse_length"))
        cp_check_rel(v, 0.8e-3, 1e-12, "'0.8 mm' via parse_length");
    cp_check_error(cp_units_parse_length("4 cells", 0.0, &v, &m), CP_ERR_PARAM, &m, "dx is not known",
                   "cells without dx");
    bad("40 cells", CP_Q_LENGTH, "cells is not accepted here");
    bad("40 cells", CP_Q_TIME, "expected a time");

    /* bad values */
    bad("0.8", CP_Q_LENGTH, "missing unit: write '0.8 mm', not '0.8'");
    bad("50", CP_Q_CONCENTRATION, "missing unit: write '50 mM'");
    bad("0.8 kg", CP_Q_LENGTH, "expected a length (e.g. '0.8 mm'), got '0.8 kg' (a mass");
    bad("1e-6 m/s", CP_Q_DIFFUSIVITY, "got '1e-6 m/s' (a velocity");
    bad("0.6 mm", CP_Q_NUMBER, "expected a plain number");
    bad("3 furlong", CP_Q_LENGTH, "unknown unit 'furlong'");
    bad("3 kmin", CP_Q_TIME, "unknown unit 'kmin'");  /* min takes no prefix */
    bad("0.8 mm foo", CP_Q_LENGTH, "unknown unit 'foo'");
    bad("0.8 mm,", CP_Q_LENGTH, "unexpected ','");
    bad("0.8 mm # comment", CP_Q_LENGTH, "inline comment");
    bad("1 m^", CP_Q_LENGTH, "bad exponent");
    bad("1 m^x", CP_Q_LENGTH, "bad exponent");
    bad("1 m/", CP_Q_LENGTH, "ends with an operator");
    bad("nan mm", CP_Q_LENGTH, "not a finite number");
    bad("-inf", CP_Q_NUMBER, "not a finite number");
    bad("Infinity s", CP_Q_TIME, "not a finite number");
    bad("1e999 m", CP_Q_LENGTH, "not a finite number");
    bad("", CP_Q_LENGTH, "empty value");
    bad("   ", CP_Q_TIME, "empty value");
    bad("mm", CP_Q_LENGTH, "does not start with a number");
    bad("0x10 mm", CP_Q_LENGTH, "unknown unit 'x'");
    bad("1 2/s", CP_Q_FREQUENCY, "unexpected '2'");
    ok("1 1/s", CP_Q_FREQUENCY, 1.0);

    /* dimension formatting used in messages */
    char buf[64];
    cp_dim_format(cp_quantity_dim(CP_Q_BENDING), buf, sizeof buf);
    cp_check(strcmp(buf, "kg m^3 s^-2") == 0, "bending stiffness dimension '%s' = 'kg m^3 s^-2'", buf);

    /* lattice conversion: dx = 100 um, dt = 1.67 ms, rho0 = 1000 kg/m^3 */
    cp_lattice_units u;
    const double dx = 1e-4, dt = 1.67e-3, rho = 1000.0;
    cp_check_ok(cp_lattice_units_init(&u, dx, dt, rho, &m), &m, "lattice units init");
    cp_check_error(cp_lattice_units_init(&u, 0.0, dt, rho, &m), CP_ERR_PARAM, &m, "dx = 0",
                   "lattice units reject dx = 0");
    cp_lattice_units_init(&u, dx, dt, rho, &m);
    struct { cp_quantity q; double si, lat; const char *what; } conv[] = {
        {CP_Q_LENGTH, 0.8e-3, 8.0, "length 0.8 mm = 8 cells"},
        {CP_Q_TIME, 1.0, 1.0 / dt, "time 1 s = 1/dt steps"},
        {CP_Q_VELOCITY, 5e-6, 5e-6 * dt / dx, "velocity u dt/dx"},
        {CP_Q_DIFFUSIVITY, 1e-6, 1e-6 * dt / (dx * dx), "viscosity nu dt/dx^2 = 0.167"},
        {CP_Q_ACCELERATION, 9.81, 9.81 * dt * dt / dx, "gravity g dt^2/dx"},
        {CP_Q_DENSITY, 1000.0, 1.0, "density rho0 = 1"},
        {CP_Q_FORCE, 1e-12, 1e-12 * dt * dt / (rho * dx * dx * dx * dx), "force F dt^2/(rho0 dx^4)"},
        {CP_Q_FORCE_DENSITY, 1e-3, 1e-3 * dt * dt / (rho * dx), "force density f dt^2/(rho0 dx)"},
        {CP_Q_BENDING, 0.057e-18, 0.057e-18 * dt * dt / (rho * pow(dx, 6)), "bending kappa dt^2/(rho0 dx^6)"},
        {CP_Q_STIFFNESS, 1e-6, 1e-6 * dt * dt / (rho * dx * dx * dx), "spring k dt^2/(rho0 dx^3)"},
        {CP_Q_CONCENTRATION, 50.0, 50.0, "concentration: lattice unit 1 mM"},
        {CP_Q_INV_CONCENTRATION, 2e-4, 2e-4, "beta per lattice concentration (1/mM)"},
        {CP_Q_RATE, 1e-10, 1e-10 * dt / (dx * dx * dx), "rate r dt/dx^3 in mM per step per cell"},
        {CP_Q_FREQUENCY, 1.2e-3, 1.2e-3 * dt, "frequency f dt"},
        {CP_Q_NUMBER, 0.6, 0.6, "dimensionless unchanged"},
    };
    for (size_t i = 0; i < sizeof conv / sizeof conv[0]; i++) {
        cp_check_rel(cp_units_to_lattice(&u, conv[i].q, conv[i].si), conv[i].lat, 1e-12, conv[i].what);
        cp_check_rel(cp_units_to_si(&u, conv[i].q, conv[i].lat), conv[i].si, 1e-12, conv[i].what);
    }
    return cp_test_finish();
}
