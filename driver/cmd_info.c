/* cmd_info.c — chemopost info: load and validate a scenario, print the
 * derived numbers and every setup check; runs nothing. */
#include <stdio.h>
#include <stdlib.h>

#include "commands.h"
#include "sim.h"

int cmd_info(int argc, char **argv)
{
    cli_opts o;
    int rc = cli_parse_opts(argc, argv, 0, &o);
    if (rc) return rc;
    cp_scenario *sc = NULL;
    cp_derived_list dl;
    if ((rc = cli_load(&o, &sc, &dl))) {
        cp_derived_list_free(&dl);
        cp_scenario_destroy(&sc);
        free(o.sets);
        return rc;
    }
    cp_scenario_print(sc, &dl, stdout);
    /* the checks need the lattice parameters the run would use */
    cp_sim_params p;
    cp_msg m;
    cp_status st = cp_sim_params_make(sc, &p, &m);
    if (st == CP_OK) {
        printf("checks (lattice units):\n");
        st = cp_sim_check(sc, &p, stdout, &m);
        cp_sim_params_free(&p);
    }
    if (st != CP_OK) {
        fprintf(stderr, "chemopost: %s: %s\n", o.scenario, m.text);
        rc = EXIT_BAD_INPUT;
    } else {
        printf("all checks passed: %ld steps of %g s, %.4g M cell updates\n", sc->steps, sc->dt,
               (double)sc->steps * sc->n[0] * sc->n[1] * sc->n[2] / 1e6);
    }
    cp_derived_list_free(&dl);
    cp_scenario_destroy(&sc);
    free(o.sets);
    return rc;
}
