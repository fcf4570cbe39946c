/* sweep.h — chemopost sweep: many runs of one base scenario with overrides
 * (the moving post's site, panels, a Cartesian product of values), run as
 * child processes of the same program, with a summary table and the state
 * diagram of the paper's Figs. 2 and 7.
 *
 * The sweep file format, the output folder, resume and signals are
 * described in driver/README.md ("Sweeps").
 */
#ifndef CP_SWEEP_H
#define CP_SWEEP_H

#include "cp_common.h"

/* Defaults chosen by measurement (perf/RESULTS.md, "chemopost sweep: cases
 * in parallel or threads inside"): on the 2-core machine, cases as separate
 * one-thread processes, one per core. */
#define CP_SWEEP_DEFAULT_THREADS 1

typedef struct cp_sweep cp_sweep;

/* Read and validate the sweep file path with the n command-line overrides
 * (applied to every case, last). Every case's scenario is built and checked
 * here, before anything runs. Errors: CP_ERR_IO (unreadable sweep or base
 * file), CP_ERR_PARAM with "file:line: ..." naming the section, the key, the
 * nearest valid key or the bad value; *out is NULL on error. */
cp_status cp_sweep_load(const char *path, const char *const *sets, int n, cp_sweep **out,
                        cp_msg *msg);

/* Number of cases and the name of case i (file stem under DIR/cases/). */
int cp_sweep_cases(const cp_sweep *s);
const char *cp_sweep_case_name(const cp_sweep *s, int i);

/* Free the sweep and set *s to NULL (NULL is fine). */
void cp_sweep_destroy(cp_sweep **s);

/* The `chemopost sweep` command: argv = the arguments after "sweep"; exe is
 * the path of this program (run again for each case and for the plot).
 * Returns the exit status (driver/README.md, "Sweeps"). */
int cp_sweep_main(int argc, char **argv, const char *exe);

#endif /* CP_SWEEP_H */
