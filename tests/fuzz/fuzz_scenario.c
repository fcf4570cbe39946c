/* fuzz_scenario.c — libFuzzer target for the scenario reader and validator.
 *
 * Input: INI text, optionally followed by a NUL byte and command-line
 * overrides, one per line ("run.duration=60s\npost p.x=1 mm"). The text goes
 * through cp_scenario_load_string (reader, overrides, validation); a scenario
 * that loads goes through cp_scenario_derive and cp_scenario_print.
 *
 * Beyond the sanitizers, the target checks the loader's contract and aborts
 * (a "crash" for the fuzzer) when it is broken: an error returns no scenario
 * and a message; a scenario that loads is one the kernels can run (cell
 * counts >= 1, finite positive steps, posts inside the chamber, ...). Those
 * are the promises the rest of the driver relies on.
 *
 * Built twice: with -fsanitize=fuzzer (clang, CP_FUZZ=ON) for campaigns, and
 * with fuzz_main.c as a plain runner over the corpus and regressions (CTest).
 */
#include "scenario.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_OVERRIDES 8

/* Report a broken promise and abort, so that the fuzzer keeps the input. */
static void contract(int ok, const char *what, const char *detail)
{
    if (ok) return;
    fprintf(stderr, "fuzz_scenario: contract broken: %s (%s)\n", what, detail ? detail : "");
    abort();
}

static int pos_finite(double v) { return isfinite(v) && v > 0; }

/* What a loaded scenario promises to the kernels and the output code. */
static void check_scenario(const cp_scenario *s)
{
    char d[160];
    for (int i = 0; i < 3; i++) {
        snprintf(d, sizeof d, "axis %d: n = %d, L = %g m", i, s->n[i], s->size[i]);
        contract(s->n[i] >= 1 && s->n[i] <= 100000, "cells per axis in [1, 100000]", d);
        contract(s->n[i] >= 2 || s->periodic[i], "walls need 2 cells", d);
        contract(pos_finite(s->size[i]), "finite positive size", d);
    }
    snprintf(d, sizeof d, "dx = %g, dt = %g, tau = %g, nu = %g, rho0 = %g", s->dx, s->dt, s->tau,
             s->nu, s->rho0);
    contract(pos_finite(s->dx) && pos_finite(s->dt) && pos_finite(s->nu) && pos_finite(s->rho0),
             "finite positive dx, dt, nu, rho0", d);
    contract(isfinite(s->tau) && s->tau > 0.5, "finite tau > 1/2", d);
    contract(isfinite(s->g) && s->g >= 0, "finite g >= 0", d);
    snprintf(d, sizeof d, "steps %ld, output %ld, snapshot %ld, checkpoint %ld", s->steps,
             s->output_every, s->snapshot_every, s->checkpoint_every);
    contract(s->steps >= 1 && s->output_every >= 1 && s->snapshot_every >= 0 &&
             s->checkpoint_every >= 0, "step counts >= 1 (output) and >= 0 (others)", d);
    contract(s->threads >= 0 && s->chemistry_every >= 1, "threads >= 0, chemistry_every >= 1", NULL);
    contract(memchr(s->output, '\0', sizeof s->output) && s->output[0], "output prefix", NULL);
    contract(isfinite(s->transient) && s->transient >= 0 && s->transient < s->duration,
             "0 <= transient < duration", NULL);
    for (int k = 0; k < 3; k++) contract(isfinite(s->force_density[k]), "finite force density", NULL);

    for (int j = 0; j < s->n_species; j++) {
        const cp_species *sp = &s->species[j];
        contract(pos_finite(sp->D) && isfinite(sp->beta) && isfinite(sp->C0) && sp->C0 >= 0,
                 "species D > 0, finite beta, C0 >= 0", sp->name);
        contract(sp->D * s->dt / (s->dx * s->dx) <= 1.0 / 6.0, "diffusion number <= 1/6", sp->name);
    }
    for (int k = 0; k < s->n_enzymes; k++) {
        const cp_scenario_enzyme *e = &s->enzymes[k];
        contract(e->reactant >= 0 && e->reactant < s->n_species, "enzyme reactant index", e->name);
        contract(e->product >= -1 && e->product < s->n_species && e->product != e->reactant,
                 "enzyme product index", e->name);
        contract(isfinite(e->r_m) && e->r_m >= 0 && pos_finite(e->K_M), "enzyme r_m, K_M", e->name);
    }
    for (int i = 0; i < s->n_posts; i++) {
        const cp_post *p = &s->posts[i];
        snprintf(d, sizeof d, "post '%s': x = %g, y = %g, L = %g, a = %g", p->name, p->x, p->y,
                 p->length, p->radius);
        contract(isfinite(p->x) && isfinite(p->y) && p->x >= 0 && p->x <= s->size[0] && p->y >= 0 &&
                 p->y <= s->size[1], "post anchor inside the chamber", d);
        contract(pos_finite(p->length) && p->length < s->size[2] && pos_finite(p->radius) &&
                 pos_finite(p->bond) && pos_finite(p->anchor_height) && pos_finite(p->kappa_b),
                 "post geometry finite and positive, shorter than Lz", d);
        contract(p->beads >= 2 && p->beads <= 1000, "beads in [2, 1000]", d);
        contract(p->enzyme >= -1 && p->enzyme < s->n_enzymes, "post coating index", d);
    }
    /* names identify posts in the output; a quadratic check, so only for
     * the small scenes the fuzzer mostly makes */
    if (s->n_posts <= 2000)
        for (int i = 0; i < s->n_posts; i++)
            for (int j = i + 1; j < s->n_posts; j++)
                contract(strcmp(s->posts[i].name, s->posts[j].name) != 0, "post names are unique",
                         s->posts[i].name);
}

static FILE *sink(void)
{
    static FILE *f;
    if (!f) f = fopen("/dev/null", "w");
    return f;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* split at the first NUL: INI text, then overrides */
    const uint8_t *nul = memchr(data, '\0', size);
    size_t tn = nul ? (size_t)(nul - data) : size;
    char *text = malloc(tn + 1);
    size_t on = nul ? size - tn - 1 : 0;
    char *ovtext = malloc(on + 1);
    if (!text || !ovtext) {
        free(text);
        free(ovtext);
        return 0;
    }
    memcpy(text, data, tn);
    text[tn] = '\0';
    if (on) memcpy(ovtext, nul + 1, on);
    ovtext[on] = '\0';
    /* overrides: lines of the second part (further NULs end a line too) */
    const char *ov[MAX_OVERRIDES];
    int n = 0;
    for (size_t i = 0; i < on; i++)
        if (ovtext[i] == '\n') ovtext[i] = '\0';
    for (size_t i = 0; i < on && n < MAX_OVERRIDES;) {
        size_t len = strlen(ovtext + i);
        if (len) ov[n++] = ovtext + i;
        i += len + 1;
    }

    cp_msg msg;
    memset(&msg, 0, sizeof msg);
    cp_scenario *s = (cp_scenario *)&msg; /* must be replaced by NULL or a scenario */
    cp_status st = cp_scenario_load_string(text, "fuzz.ini", ov, n, &s, &msg);
    contract(st >= CP_OK && st <= CP_ERR_STATE, "status is a cp_status", NULL);
    /* CP_FUZZ_VERBOSE=1: say what each input did (for triage and seeds) */
    static int verbose = -1;
    if (verbose < 0) verbose = getenv("CP_FUZZ_VERBOSE") != NULL;
    if (verbose) printf("  -> %s\n", st == CP_OK ? "loads" : msg.text);
    if (st != CP_OK) {
        contract(s == NULL, "no scenario on error", msg.text);
        contract(msg.text[0] != '\0', "an error has a message", NULL);
        contract(memchr(msg.text, '\0', sizeof msg.text) != NULL, "message is terminated", NULL);
    } else {
        contract(s != NULL && s != (cp_scenario *)&msg, "a scenario on success", NULL);
        check_scenario(s);
        cp_derived_list list;
        memset(&list, 0, sizeof list);
        cp_msg m2;
        memset(&m2, 0, sizeof m2);
        if (cp_scenario_derive(s, &list, &m2) == CP_OK) {
            for (int i = 0; i < list.n; i++)
                contract(!isnan(list.items[i].value), "derived number is not NaN", list.items[i].name);
            if (sink()) cp_scenario_print(s, &list, sink());
        }
        cp_derived_list_free(&list);
        cp_scenario_destroy(&s);
        contract(s == NULL, "destroy nulls the pointer", NULL);
    }
    free(text);
    free(ovtext);
    return 0;
}
