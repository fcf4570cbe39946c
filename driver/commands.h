/* commands.h — the commands of the chemopost program, one file each, and the
 * helpers they share (cmd_common.c).
 *
 *   main.c        main(): the command dispatch and the help text
 *   cmd_info.c    chemopost info
 *   cmd_run.c     chemopost run
 *   cmd_rft.c     chemopost rft
 *   cmd_plot.c    chemopost plot
 *   cmd_common.c  option parsing, scenario loading, the scenario text as run,
 *                 the plot script, the end-of-run analysis
 *
 * (chemopost sweep is cp_sweep_main, driver/sweep.h.) These files are the
 * program, not the cpdriver library: driver/CMakeLists.txt keeps them out of
 * it. Each cmd_* entry point takes the arguments after the command's name and
 * returns the exit status; every error is printed before it returns.
 */
#ifndef CP_COMMANDS_H
#define CP_COMMANDS_H

#include <stdio.h>

#include "output.h"
#include "scenario.h"

#ifndef CP_SOURCE_DIR
#define CP_SOURCE_DIR "."
#endif
#ifndef CP_VERSION_STRING
#define CP_VERSION_STRING "unknown"
#endif

/* Exit codes: 0 ok, 1 bad input or scenario, 2 usage, 3 instability during
 * a run, 4 I/O, 130 / 143 stopped by SIGINT / SIGTERM (after a checkpoint).
 * See driver/README.md ("The program"). */
enum { EXIT_BAD_INPUT = 1, EXIT_USAGE = 2, EXIT_UNSTABLE = 3, EXIT_IO = 4 };

#define PYTHON "/usr/bin/python3"
#define PLOT_SCRIPT CP_SOURCE_DIR "/driver/plot/chemopost_plot.py"

/* ---- the commands ---------------------------------------------------------- */
int cmd_info(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_rft(int argc, char **argv);
int cmd_plot(int argc, char **argv);

/* ---- shared helpers (cmd_common.c) ----------------------------------------- */
/* The options info, run and rft share. */
typedef struct {
    const char *scenario;
    const char **sets; /* the --set values, nsets of them (allocated; free it) */
    int nsets;
    const char *restart, *output;
    int threads, no_plot, quiet;
} cli_opts;

/* Parse the options of info (allow_run = 0: the scenario and --set only) or
 * run / rft (allow_run = 1: also --restart, --output, --threads, --no-plot,
 * --quiet). Returns 0, or the exit code after printing the error; on an error
 * nothing is left allocated. */
int cli_parse_opts(int argc, char **argv, int allow_run, cli_opts *o);

/* Load and validate o->scenario with o's overrides and derive its numbers;
 * prints the error and returns the exit code, or 0. *sc and *dl are to be
 * freed by the caller either way. */
int cli_load(const cli_opts *o, cp_scenario **sc, cp_derived_list *dl);

/* Whole file as a string (NULL + errno on failure). */
char *cli_read_text(const char *path);

/* The scenario text as run, from the file's text: the text, then o's
 * overrides as comment lines (what the checkpoint's hash and the run file's
 * scenario_text hold). *overrides gets the overrides, one a line. NULL
 * (errno = ENOMEM) when out of memory; text is not freed. */
char *cli_with_overrides(const char *text, const cli_opts *o, char **overrides);

/* Run the plot script with args; returns its exit status, or -1 if python
 * cannot be started. */
int cli_run_plot(int nargs, char **args);

/* Whether PYTHON imports matplotlib, h5py and numpy (the figures can be drawn). */
int cli_have_matplotlib(void);

/* Spectrum and class of every post (only >= 0: that post only) from the time
 * series of out; printed and stored as /analysis/NAME attributes. */
void cli_analyse(const cp_scenario *sc, cp_output *out, const char *h5path, int only);

#endif
