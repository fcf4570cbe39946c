/* main.c — the chemopost program: main(), the command dispatch and the help
 * text. Each command has a file of its own (commands.h): info cmd_info.c,
 * run cmd_run.c, rft cmd_rft.c, plot cmd_plot.c; sweep is cp_sweep_main
 * (sweep.h).
 *
 * Exit codes: 0 ok, 1 bad input or scenario, 2 usage, 3 instability during
 * a run, 4 I/O, 130 / 143 stopped by SIGINT / SIGTERM (after a checkpoint).
 * See driver/README.md ("The program").
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "rft.h"
#include "sweep.h"

static void usage(FILE *f)
{
    fprintf(f,
        "chemopost " CP_VERSION_STRING " (" CP_REAL_NAME ") - flexible posts in a reactive solution\n"
        "\n"
        "usage:\n"
        "  chemopost help | --help\n"
        "      this text\n"
        "  chemopost info SCENARIO.ini [--set SECTION.KEY=VALUE]...\n"
        "      load and validate the scenario, print the derived lattice numbers and\n"
        "      every setup check (tau margin, posts' stable dt and spring margins,\n"
        "      diffusion number, reaction fraction, memory); runs nothing\n"
        "  chemopost run SCENARIO.ini [--set SECTION.KEY=VALUE]... [--restart CKPT]\n"
        "                [--output PREFIX] [--threads N] [--no-plot] [--quiet]\n"
        "      run the scenario: PREFIX.h5 (+ PREFIX.xmf) run file, PREFIX.ckpt checkpoints,\n"
        "      spectrum and mode class of each passive post, then the figures\n"
        "  chemopost rft SCENARIO.ini --flow RUN.h5 [--snapshot N|last | --time-dependent]\n"
        "                [--post NAME] [--points N] [--map-kappa | --bending-factor F]\n"
        "                [--set SECTION.KEY=VALUE]... [--output PREFIX] [--no-plot]\n"
        "      elasto-hydrodynamic theory (RFT filament, paper Sec. III C) of one passive post\n"
        "      in the frozen flow of snapshot N (default: the last) of RUN.h5, or with\n"
        "      --time-dependent in the flow of all its snapshots, linear in time between them,\n"
        "      for the scenario's duration; --points N centreline points (default 41, 5 to\n"
        "      100000): PREFIX.h5 (default [run] output + _rft) in the run-file layout, the\n"
        "      tip-height spectrum, the figures. The filament's B is the post's kappa_b unless\n"
        "      --bending-factor F (B = F kappa_b) or --map-kappa (F = %g: the RFT filament\n"
        "      that deflects like the paper's 5-bead chain of that kappa_b in the same flow,\n"
        "      measured; kernels/RFT.md \"The bead chain as an RFT filament\")\n"
        "  chemopost sweep SWEEP.ini [--jobs N] [--threads N] [--output DIR] [--dry-run]\n"
        "                  [--set SECTION.KEY=VALUE]... [--allow-changed] [--retry-failed] [--no-plot]\n"
        "      run every case of a sweep (one chemopost run each, --jobs at once): DIR/cases/,\n"
        "      DIR/summary.csv + .h5, the state diagram; rerun to resume (driver/README.md).\n"
        "      Default: one single-thread case per core (--jobs N alone: cores/N threads each)\n"
        "  mpirun -np N chemopost sweep SWEEP.ini [--threads T] [...]\n"
        "      the same over N MPI ranks (MPI builds): each rank runs one case at a time with\n"
        "      T threads (default: the node's cores / its ranks); same files as the serial sweep\n"
        "  chemopost plot RUN.h5 [ARGS...]\n"
        "      draw the figures of a run file (" PYTHON " driver/plot/chemopost_plot.py)\n"
        "\n"
        "options:\n"
        "  --set SECTION.KEY=VALUE  override a scenario entry, e.g. --set run.duration=60s or\n"
        "                           --set 'post passive.kappa_b=0.035 pN mm^2' (repeatable)\n"
        "  --restart CKPT           continue from checkpoint CKPT (same scenario and overrides);\n"
        "                           the run file PREFIX.h5 is continued from the checkpoint's rows\n"
        "  --output PREFIX          output prefix (default: [run] output)\n"
        "  --threads N              OpenMP threads (default: [run] threads, else OpenMP's)\n"
        "  --no-plot                do not draw the figures at the end\n"
        "  --quiet                  no progress line\n"
        "\n"
        "exit status: 0 ok, 1 bad input or scenario, 2 usage, 3 instability during the run,\n"
        "             4 I/O error, 130 / 143 stopped by SIGINT / SIGTERM (checkpoint written)\n",
        CP_RFT_CHAIN_BENDING_FACTOR);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("chemopost %s (%s)\n", CP_VERSION_STRING, CP_REAL_NAME);
        return 0;
    }
    if (strcmp(cmd, "info") == 0) return cmd_info(argc - 2, argv + 2);
    if (strcmp(cmd, "run") == 0) return cmd_run(argc - 2, argv + 2);
    if (strcmp(cmd, "plot") == 0) return cmd_plot(argc - 2, argv + 2);
    if (strcmp(cmd, "rft") == 0) return cmd_rft(argc - 2, argv + 2);
    if (strcmp(cmd, "sweep") == 0) {
        /* the cases run this same program again */
        char self[4096];
        ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
        if (n > 0) self[n] = 0;
        else snprintf(self, sizeof self, "%s", argv[0]);
        return cp_sweep_main(argc - 2, argv + 2, self);
    }
    fprintf(stderr, "chemopost: unknown command '%s' (commands: help, info, run, rft, sweep, "
            "plot)\n", cmd);
    return EXIT_USAGE;
}
