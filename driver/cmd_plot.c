/* cmd_plot.c — chemopost plot: draw the figures of a run file with the plot
 * script (PYTHON PLOT_SCRIPT RUN.h5 [ARGS...]); the exit status is the
 * script's. */
#include <stdio.h>
#include <unistd.h>

#include "commands.h"

int cmd_plot(int argc, char **argv)
{
    if (argc < 1) {
        fprintf(stderr, "chemopost plot: no run file given (chemopost plot RUN.h5 [ARGS...])\n");
        return EXIT_USAGE;
    }
    if (access(PYTHON, X_OK) != 0) {
        fprintf(stderr, "chemopost plot: %s not found: install python3-matplotlib python3-h5py\n",
                PYTHON);
        return EXIT_IO;
    }
    int rc = cli_run_plot(argc, argv);
    if (rc < 0) {
        fprintf(stderr, "chemopost plot: cannot run %s %s\n", PYTHON, PLOT_SCRIPT);
        return EXIT_IO;
    }
    return rc;
}
