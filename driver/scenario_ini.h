/* scenario_ini.h — the raw text of a scenario: sections and key = value
 * entries with the file and line each came from, plus command-line overrides.
 *
 * Reading is done by inih (Debian libinih-dev). Debian builds inih without
 * INI_HANDLER_LINENO, so the handler gets no line number: we feed inih through
 * ini_parse_stream with our own line reader, which counts lines and sees the
 * section headers (inih reports no empty sections). The meaning of the
 * entries (which keys exist, units, limits) is scenario.c's business.
 *
 * File syntax (inih): "[type name]" or "[type]" headers, "key = value",
 * comments on their own line starting with ';' or '#', inline comments
 * after " ;". A line that starts with white space continues the previous
 * value (inih's multi-line mode) and is reported as an error here, because
 * it is nearly always an accident. Lines are limited to 200 characters,
 * files (cp_ini_read_file) to 256 KiB.
 *
 * Override syntax (command line), applied after the file as if written in it:
 *   TYPE.KEY=VALUE           for an unnamed section:  run.duration=60s
 *   TYPE NAME.KEY=VALUE      for a named section:     post passive.kappa_b=0.035 pN mm^2
 * KEY may itself contain dots (array grid.override.2.3.coating=CAT). An
 * override of a named section needs that section to exist; an unnamed one is
 * created if absent. Names of sections must not contain '.', '=' or spaces.
 */
#ifndef CP_SCENARIO_INI_H
#define CP_SCENARIO_INI_H

#include "cp_common.h"

typedef struct {
    char *type;  /* "fluid", "post", ...                       */
    char *name;  /* "" for unnamed sections                    */
    int line;    /* line of the header; 0 if made by override  */
    char *override; /* the override that made it, else NULL    */
} cp_ini_section;

typedef struct {
    int section;    /* index into cp_ini.sections                       */
    char *key;
    char *value;
    int line;       /* line in the file; 0 for an override               */
    char *override; /* the override text, NULL for entries from the file */
    int used;       /* set by the reader of the entries (scenario.c)     */
} cp_ini_entry;

typedef struct cp_ini {
    char *file; /* file name for messages ("<string>" for strings) */
    cp_ini_section *sections;
    int n_sections, cap_sections;
    cp_ini_entry *entries;
    int n_entries, cap_entries;
} cp_ini;

/* Read an INI file. Errors: CP_ERR_IO if it cannot be opened ("cannot read
 * 'x.ini': No such file ..."), CP_ERR_PARAM for a syntax error, duplicate
 * section or key, with "file:line:". *out is NULL on error. */
cp_status cp_ini_read_file(const char *path, cp_ini **out, cp_msg *msg);

/* Same for INI text held in memory; name is used in messages. */
cp_status cp_ini_read_string(const char *text, const char *name, cp_ini **out,
                             cp_msg *msg);

/* Apply one override "TYPE[ NAME].KEY=VALUE" (syntax above): replaces the
 * entry with that key or adds it. Errors: CP_ERR_PARAM for bad syntax or a
 * named section that does not exist (with the nearest name). */
cp_status cp_ini_apply_override(cp_ini *ini, const char *text, cp_msg *msg);

/* Free everything and set *ini to NULL. */
void cp_ini_destroy(cp_ini **ini);

/* Index of the section (type, name) or -1. */
int cp_ini_find_section(const cp_ini *ini, const char *type, const char *name);

/* "file:12: " or "override 'fluid.nu=2e-6 m^2/s': " for entry e, written
 * into buf. */
const char *cp_ini_where(const cp_ini *ini, const cp_ini_entry *e, char *buf,
                         size_t n);
/* Same for a section header ("file:5: " or "file: "). */
const char *cp_ini_where_section(const cp_ini *ini, int section, char *buf,
                                 size_t n);

/* Levenshtein distance between two strings (bytes). */
int cp_edit_distance(const char *a, const char *b);

/* The candidate nearest to word, or NULL if none is close enough to be a
 * plausible typo (distance <= max(2, strlen(word)/3)). */
const char *cp_nearest_word(const char *word, const char *const *cands, int n);

#endif /* CP_SCENARIO_INI_H */
