/* units.h — physical values with their units written in the value, and the
 * one place where SI values become lattice values and back.
 *
 * Grammar of a value:  NUMBER [UNIT]
 *   NUMBER   decimal, optional sign and exponent ("0.8", "-1.67e-3"); no NaN,
 *            Inf, hex; "60s" (no space) is fine.
 *   UNIT     TERM { ("*" | " " | "/") TERM }, where "/" divides by the next
 *            term only ("kg/m^3", "m/s^2", "pN mm^2", "m^2/s"); the first
 *            term may be the numeral 1 ("1/mM", "1/M"). An empty unit means
 *            a plain number.
 *   TERM     [PREFIX] BASE ["^" INT] ; INT may be negative ("s^-1"); the
 *            superscripts ² and ³ are accepted too.
 *   PREFIX   p n u µ μ m c k M   (1e-12 ... 1e6)
 *   BASE     m  g  s  min  h  mol  M (= mol/L = 1000 mol/m^3)  L  N  Pa  Hz
 *            cells (a lattice length, one cell = dx; lengths only)
 *            min, h and cells take no prefix.
 * A bare base wins over prefix + base: "min" is a minute, "mM" is millimolar,
 * "Ms" a megasecond, "ms" a millisecond.
 *
 * Dimensions are exponent vectors over (m, kg, s, mol, cell). The parser
 * takes the quantity it expects and fails, with a message that shows an
 * example, on a missing, unknown or wrong-dimension unit.
 *
 * Lattice units (cp_lattice_units): length dx, time dt, mass rho0 dx^3 (so
 * the lattice density is 1) and amount (1 mol/m^3) dx^3, which makes the
 * lattice concentration unit 1 mol/m^3 = 1 mM: a lattice concentration of
 * 50 is 50 mM. A rate in mol/s becomes a change of lattice concentration
 * per step in one cell (r dt / dx^3 in mM).
 */
#ifndef CP_UNITS_H
#define CP_UNITS_H

#include "cp_common.h"

/* Exponents of (metre, kilogram, second, mole, cell). */
typedef struct {
    int m, kg, s, mol, cell;
} cp_dim;

/* The quantities a scenario uses; each has a dimension, a name for messages
 * and an example value. */
typedef enum {
    CP_Q_NUMBER = 0,      /* dimensionless                       0.6        */
    CP_Q_LENGTH,          /* m                                   0.8 mm     */
    CP_Q_TIME,            /* s                                   30 min     */
    CP_Q_FREQUENCY,       /* 1/s                                 1.6 mHz    */
    CP_Q_VELOCITY,        /* m/s                                 5 um/s     */
    CP_Q_ACCELERATION,    /* m/s^2                               9.81 m/s^2 */
    CP_Q_DIFFUSIVITY,     /* m^2/s: diffusivity, kinematic viscosity         */
    CP_Q_DENSITY,         /* kg/m^3                              1000 kg/m^3*/
    CP_Q_MASS,            /* kg                                             */
    CP_Q_FORCE,           /* N                                              */
    CP_Q_FORCE_DENSITY,   /* N/m^3                                          */
    CP_Q_STIFFNESS,       /* N/m (spring constant)                          */
    CP_Q_BENDING,         /* N m^2 (bending stiffness)           0.057 pN mm^2 */
    CP_Q_CONCENTRATION,   /* mol/m^3 = mM                        50 mM      */
    CP_Q_INV_CONCENTRATION, /* m^3/mol (solutal expansion)       0.2 1/M    */
    CP_Q_AMOUNT,          /* mol                                            */
    CP_Q_RATE,            /* mol/s (reaction rate per bead)      1e-10 mol/s*/
    CP_Q_ANGLE,           /* rad (dimensionless, unit required)  2 deg      */
    CP_Q_COUNT_
} cp_quantity;

/* Dimension of a quantity. */
cp_dim cp_quantity_dim(cp_quantity q);
/* "a length", "a time", ... for messages. */
const char *cp_quantity_name(cp_quantity q);
/* An example value with its unit ("0.8 mm"); "" unit for CP_Q_NUMBER. */
const char *cp_quantity_example(cp_quantity q);
/* The unit of the example ("mm"), used to suggest a fix. */
const char *cp_quantity_example_unit(cp_quantity q);

/* Write d as "kg m^-3" (SI base units; "1" when dimensionless). */
void cp_dim_format(cp_dim d, char *buf, size_t n);
int cp_dim_equal(cp_dim a, cp_dim b);

/* Parse "NUMBER UNIT" with any unit: the value in SI (cells count as 1 with
 * the cell dimension) and its dimension.
 * Errors: CP_ERR_PARAM with a message quoting text (empty, not a number,
 * NaN/Inf, unknown unit, bad exponent, trailing garbage). */
cp_status cp_units_parse_any(const char *text, double *si, cp_dim *dim,
                             cp_msg *msg);

/* Parse a value of quantity q into SI.
 * Errors: as cp_units_parse_any, plus "missing unit: write '0.8 mm', not
 * '0.8'" and "expected a length (e.g. '0.8 mm'), got '0.8 kg' (a mass)".
 * Values in cells are rejected here (use cp_units_parse_length). */
cp_status cp_units_parse(const char *text, cp_quantity q, double *si,
                         cp_msg *msg);

/* Parse a length that may be given in SI ("0.8 mm") or in lattice cells
 * ("8 cells"); cells are multiplied by dx (m). dx <= 0 means "not known":
 * then cells are an error. */
cp_status cp_units_parse_length(const char *text, double dx, double *si,
                                cp_msg *msg);

/* Lattice units: the SI size of one lattice unit of length, time and the
 * reference density. */
typedef struct {
    double dx;   /* m      */
    double dt;   /* s      */
    double rho0; /* kg/m^3 */
} cp_lattice_units;

/* Set up u. Errors: CP_ERR_PARAM unless dx, dt, rho0 are finite and > 0. */
cp_status cp_lattice_units_init(cp_lattice_units *u, double dx, double dt,
                                double rho0, cp_msg *msg);

/* SI value of one lattice unit of dimension d:
 * dx^(m + 3 kg + 3 mol) dt^s rho0^kg (1 mol/m^3)^mol; a cell is 1. */
double cp_lattice_units_scale(const cp_lattice_units *u, cp_dim d);

/* SI -> lattice and lattice -> SI for a quantity. */
double cp_units_to_lattice(const cp_lattice_units *u, cp_quantity q, double si);
double cp_units_to_si(const cp_lattice_units *u, cp_quantity q, double lat);

#endif /* CP_UNITS_H */
