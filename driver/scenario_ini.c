#include "scenario_ini.h"

#include <ini.h>

#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- small helpers ---------------------------------------------------------- */

static char *dup_range(const char *s, size_t n)
{
    char *p = malloc(n + 1);
    if (p) {
        memcpy(p, s, n);
        p[n] = '\0';
    }
    return p;
}

static char *dup_str(const char *s) { return dup_range(s, strlen(s)); }

/* Trim white space at both ends of [*s, *s + *n). */
static void trim(const char **s, size_t *n)
{
    while (*n && isspace((unsigned char)**s)) (*s)++, (*n)--;
    while (*n && isspace((unsigned char)(*s)[*n - 1])) (*n)--;
}

int cp_edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (lb > 255) lb = 255; /* names are short; bound the row */
    int row[256];
    for (size_t j = 0; j <= lb; j++) row[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int up = row[j];
            int cost = tolower((unsigned char)a[i - 1]) == tolower((unsigned char)b[j - 1]) ? 0 : 1;
            int v = diag + cost;
            if (row[j - 1] + 1 < v) v = row[j - 1] + 1;
            if (up + 1 < v) v = up + 1;
            row[j] = v;
            diag = up;
        }
    }
    return row[lb];
}

const char *cp_nearest_word(const char *word, const char *const *cands, int n)
{
    const char *best = NULL;
    int bd = 1 << 30;
    for (int i = 0; i < n; i++) {
        int d = cp_edit_distance(word, cands[i]);
        if (d < bd) bd = d, best = cands[i];
    }
    int limit = (int)strlen(word) / 3;
    if (limit < 2) limit = 2;
    return bd <= limit ? best : NULL;
}

/* ---- the store ---------------------------------------------------------------- */

static cp_ini *ini_new(const char *file)
{
    cp_ini *ini = calloc(1, sizeof *ini);
    if (!ini) return NULL;
    ini->file = dup_str(file ? file : "<string>");
    if (!ini->file) {
        free(ini);
        return NULL;
    }
    return ini;
}

void cp_ini_destroy(cp_ini **pini)
{
    if (!pini || !*pini) return;
    cp_ini *ini = *pini;
    for (int i = 0; i < ini->n_sections; i++) {
        free(ini->sections[i].type);
        free(ini->sections[i].name);
        free(ini->sections[i].override);
    }
    for (int i = 0; i < ini->n_entries; i++) {
        free(ini->entries[i].key);
        free(ini->entries[i].value);
        free(ini->entries[i].override);
    }
    free(ini->sections);
    free(ini->entries);
    free(ini->file);
    free(ini);
    *pini = NULL;
}

int cp_ini_find_section(const cp_ini *ini, const char *type, const char *name)
{
    for (int i = 0; i < ini->n_sections; i++)
        if (strcmp(ini->sections[i].type, type) == 0 && strcmp(ini->sections[i].name, name) == 0)
            return i;
    return -1;
}

static int add_section(cp_ini *ini, const char *type, size_t tn, const char *name, size_t nn,
                       int line)
{
    if (ini->n_sections == ini->cap_sections) {
        int cap = ini->cap_sections ? 2 * ini->cap_sections : 16;
        void *p = realloc(ini->sections, (size_t)cap * sizeof *ini->sections);
        if (!p) return -1;
        ini->sections = p;
        ini->cap_sections = cap;
    }
    cp_ini_section *s = &ini->sections[ini->n_sections];
    s->type = dup_range(type, tn);
    s->name = dup_range(name, nn);
    s->line = line;
    s->override = NULL;
    if (!s->type || !s->name) {
        free(s->type);
        free(s->name);
        return -1;
    }
    return ini->n_sections++;
}

static int find_entry(const cp_ini *ini, int section, const char *key)
{
    for (int i = 0; i < ini->n_entries; i++)
        if (ini->entries[i].section == section && strcmp(ini->entries[i].key, key) == 0) return i;
    return -1;
}

static int add_entry(cp_ini *ini, int section, const char *key, const char *value, int line)
{
    if (ini->n_entries == ini->cap_entries) {
        int cap = ini->cap_entries ? 2 * ini->cap_entries : 64;
        void *p = realloc(ini->entries, (size_t)cap * sizeof *ini->entries);
        if (!p) return -1;
        ini->entries = p;
        ini->cap_entries = cap;
    }
    cp_ini_entry *e = &ini->entries[ini->n_entries];
    memset(e, 0, sizeof *e);
    e->section = section;
    e->line = line;
    e->key = dup_str(key);
    e->value = dup_str(value);
    if (!e->key || !e->value) {
        free(e->key);
        free(e->value);
        return -1;
    }
    return ini->n_entries++;
}

const char *cp_ini_where(const cp_ini *ini, const cp_ini_entry *e, char *buf, size_t n)
{
    if (e->override)
        snprintf(buf, n, "override '%s': ", e->override);
    else
        snprintf(buf, n, "%s:%d: ", ini->file, e->line);
    return buf;
}

const char *cp_ini_where_section(const cp_ini *ini, int section, char *buf, size_t n)
{
    int line = section >= 0 && section < ini->n_sections ? ini->sections[section].line : 0;
    if (line == 0 && section >= 0 && section < ini->n_sections && ini->sections[section].override)
        snprintf(buf, n, "override '%s': ", ini->sections[section].override);
    else if (line > 0)
        snprintf(buf, n, "%s:%d: ", ini->file, line);
    else
        snprintf(buf, n, "%s: ", ini->file);
    return buf;
}

/* ---- reading ------------------------------------------------------------------ */

typedef struct {
    cp_ini *ini;
    const char *text; /* whole input */
    size_t pos;
    int line;         /* number of the line last handed to inih        */
    int line_indented;/* that line starts with white space             */
    int section;      /* current section (index), -1 before the first  */
    int last_entry;   /* entry added by the previous handler call      */
    cp_status err;    /* first error found by reader or handler        */
    int err_line;
    cp_msg *msg;
} reader_ctx;

static void ctx_fail(reader_ctx *c, cp_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void ctx_fail(reader_ctx *c, cp_status code, const char *fmt, ...)
{
    if (c->err != CP_OK) return; /* keep the first error */
    char tmp[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    c->err = code;
    c->err_line = c->line;
    cp_fail(c->msg, code, "%s:%d: %s", c->ini->file, c->line, tmp);
}

/* A section header line "[type name]" (leading blanks and a BOM allowed):
 * record it, the way inih will see it. */
static void reader_header(reader_ctx *c, const char *s, size_t n)
{
    if (c->line == 1 && n >= 3 && memcmp(s, "\xEF\xBB\xBF", 3) == 0) s += 3, n -= 3;
    trim(&s, &n);
    if (n == 0 || s[0] != '[') return;
    const char *close = memchr(s, ']', n);
    if (!close) return; /* inih reports the syntax error */
    const char *in = s + 1;
    size_t len = (size_t)(close - in);
    trim(&in, &len);
    size_t tl = 0;
    while (tl < len && !isspace((unsigned char)in[tl])) tl++;
    const char *nm = in + tl;
    size_t nl = len - tl;
    trim(&nm, &nl);
    char type[64], name[64];
    snprintf(type, sizeof type, "%.*s", (int)tl, in);
    snprintf(name, sizeof name, "%.*s", (int)nl, nm);
    if (tl == 0) {
        ctx_fail(c, CP_ERR_PARAM, "empty section header '[]'");
        return;
    }
    for (size_t i = 0; i < nl; i++)
        if (isspace((unsigned char)nm[i]) || nm[i] == '.' || nm[i] == '=') {
            ctx_fail(c, CP_ERR_PARAM,
                     "section name '%s' in [%s ...] must be one word without '.', '=' "
                     "or spaces (overrides use 'type name.key=value')", name, type);
            return;
        }
    int old = cp_ini_find_section(c->ini, type, name);
    if (old >= 0) {
        char hdr[140];
        snprintf(hdr, sizeof hdr, "%s%s%s", type, nl ? " " : "", name);
        ctx_fail(c, CP_ERR_PARAM, "duplicate section [%s] (first at line %d)", hdr,
                 c->ini->sections[old].line);
        /* fall through: keys below go to a fresh record so later checks stay sane */
    }
    int idx = add_section(c->ini, in, tl, nm, nl, c->line);
    if (idx < 0) {
        ctx_fail(c, CP_ERR_NOMEM, "out of memory");
        return;
    }
    c->section = idx;
}

/* fgets-style reader for ini_parse_stream: one line per call, counted. */
static char *reader(char *str, int num, void *stream)
{
    reader_ctx *c = stream;
    if (c->text[c->pos] == '\0' || num < 2) return NULL;
    const char *s = c->text + c->pos;
    const char *nl = strchr(s, '\n');
    size_t len = nl ? (size_t)(nl - s) + 1 : strlen(s);
    c->pos += len;
    c->line++;
    size_t content = len - (nl ? 1 : 0);
    if (content > 0 && s[content - 1] == '\r') content--;
    if (content + 2 > (size_t)num) {
        ctx_fail(c, CP_ERR_PARAM, "line is longer than %d characters; split the value or "
                 "shorten the comment", num - 3);
        content = (size_t)num - 2;
    }
    memcpy(str, s, content);
    str[content] = '\n';
    str[content + 1] = '\0';
    c->line_indented = content > 0 && (s[0] == ' ' || s[0] == '\t');
    /* binary data would reach the messages (and the terminal) verbatim */
    for (size_t i = 0; i < content; i++) {
        unsigned char u = (unsigned char)s[i];
        if (u == '\r') { /* a CR before the end of the line: old Mac line ends */
            ctx_fail(c, CP_ERR_PARAM, "carriage return in column %zu inside a line: the file has "
                     "CR-only line ends; convert them to LF (tr '\\r' '\\n')", i + 1);
            break;
        }
        if ((u < 0x20 && u != '\t') || u == 0x7f) {
            ctx_fail(c, CP_ERR_PARAM, "byte 0x%02x in column %zu is a control character; is "
                     "this a scenario (text) file?", u, i + 1);
            break;
        }
    }
    reader_header(c, s, content);
    return str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    reader_ctx *c = user;
    (void)section; /* the reader tracks sections itself, with line numbers */
    if (c->err != CP_OK) return 1;
    cp_ini *ini = c->ini;
    if (c->section < 0) {
        ctx_fail(c, CP_ERR_PARAM, "key '%s' comes before any [section]", name);
        return 1;
    }
    if (c->line_indented && c->last_entry >= 0 && strcmp(ini->entries[c->last_entry].key, name) == 0 &&
        ini->entries[c->last_entry].line != c->line) {
        ctx_fail(c, CP_ERR_PARAM, "this line is indented, so it is read as a continuation of "
                 "'%s'; remove the indentation", name);
        return 1;
    }
    int old = find_entry(ini, c->section, name);
    if (old >= 0) {
        const cp_ini_section *s = &ini->sections[c->section];
        char hdr[140];
        snprintf(hdr, sizeof hdr, "%s%s%s", s->type, s->name[0] ? " " : "", s->name);
        ctx_fail(c, CP_ERR_PARAM, "duplicate key '%s' in [%s] (first at line %d)", name, hdr,
                 ini->entries[old].line);
        return 1;
    }
    int e = add_entry(ini, c->section, name, value, c->line);
    if (e < 0) {
        ctx_fail(c, CP_ERR_NOMEM, "out of memory");
        return 1;
    }
    c->last_entry = e;
    return 1;
}

/* Text of line n (1-based) of text, for messages. */
static void line_text(const char *text, int n, char *buf, size_t cap)
{
    const char *s = text;
    for (int i = 1; i < n && s; i++) {
        s = strchr(s, '\n');
        if (s) s++;
    }
    if (!s) s = "";
    size_t len = strcspn(s, "\r\n");
    if (len > 60) len = 60;
    /* bytes outside printable ASCII as \xNN: a binary file's line must not
     * reach the terminal raw */
    size_t o = 0;
    for (size_t i = 0; i < len && o + 5 < cap; i++) {
        unsigned char u = (unsigned char)s[i];
        if (u >= 0x20 && u < 0x7f)
            buf[o++] = (char)u;
        else
            o += (size_t)snprintf(buf + o, cap - o, "\\x%02x", u);
    }
    if (cap) buf[o < cap ? o : cap - 1] = '\0';
}

cp_status cp_ini_read_string(const char *text, const char *name, cp_ini **out, cp_msg *msg)
{
    *out = NULL;
    cp_ini *ini = ini_new(name);
    if (!ini) return cp_fail(msg, CP_ERR_NOMEM, "out of memory reading %s", name);
    reader_ctx c = {.ini = ini, .text = text ? text : "", .section = -1, .last_entry = -1,
                    .err = CP_OK, .msg = msg};
    /* JSON is the likeliest other format; inih would read its ':' lines as keys */
    size_t lead = strspn(c.text, " \t\r\n");
    if (c.text[lead] == '{') {
        cp_fail(msg, CP_ERR_PARAM, "%s: starts with '{': this looks like JSON; a scenario is an "
                "INI file of '[section]' headers and 'key = value' lines", ini->file);
        cp_ini_destroy(&ini);
        return CP_ERR_PARAM;
    }
    int r = ini_parse_stream(reader, &c, handler, &c);
    if (r == -2 && c.err == CP_OK) c.err = cp_fail(msg, CP_ERR_NOMEM, "out of memory reading %s", ini->file);
    if (r > 0 && (c.err == CP_OK || r < c.err_line)) {
        char lt[256];
        line_text(c.text, r, lt, sizeof lt);
        c.err = cp_fail(msg, CP_ERR_PARAM,
                        "%s:%d: cannot read '%s': expected 'key = value', '[section]' or a "
                        "comment", ini->file, r, lt);
    }
    if (c.err != CP_OK) {
        cp_ini_destroy(&ini);
        return c.err;
    }
    *out = ini;
    return CP_OK;
}

cp_status cp_ini_read_file(const char *path, cp_ini **out, cp_msg *msg)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) return cp_fail(msg, CP_ERR_IO, "cannot read '%s': %s", path, strerror(errno));
    /* Scenario files are small (default.ini: 4 KB); a limit keeps a wrong
     * path (a data file) from eating memory, and bounds the time: lookups of
     * sections and keys are linear scans, so a pathological file costs the
     * square of its size (256 KiB of [post] sections: 1.5 s; 4 MiB: minutes). */
    const size_t limit = 256u << 10;
    char *buf = malloc(limit + 1);
    if (!buf) {
        fclose(f);
        return cp_fail(msg, CP_ERR_NOMEM, "out of memory reading '%s'", path);
    }
    size_t n = fread(buf, 1, limit + 1, f);
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return cp_fail(msg, CP_ERR_IO, "error reading '%s'", path);
    }
    if (n > limit) {
        free(buf);
        return cp_fail(msg, CP_ERR_IO, "'%s' is larger than 256 KiB; is it a scenario file?", path);
    }
    if (memchr(buf, '\0', n)) {
        free(buf);
        return cp_fail(msg, CP_ERR_IO, "'%s' contains NUL bytes; is it a scenario file?", path);
    }
    buf[n] = '\0';
    cp_status s = cp_ini_read_string(buf, path, out, msg);
    free(buf);
    return s;
}

/* ---- overrides ---------------------------------------------------------------- */

#define OVERRIDE_HELP "expected 'section.key=value' or 'type name.key=value', " \
                      "e.g. 'run.duration=60s' or 'post passive.kappa_b=0.035 pN mm^2'"

cp_status cp_ini_apply_override(cp_ini *ini, const char *text, cp_msg *msg)
{
    const char *eq = strchr(text, '=');
    if (!eq) return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': no '='; " OVERRIDE_HELP, text);
    const char *lhs = text;
    size_t ln = (size_t)(eq - text);
    trim(&lhs, &ln);
    const char *val = eq + 1;
    size_t vn = strlen(val);
    trim(&val, &vn);
    if (vn == 0) return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': empty value; " OVERRIDE_HELP, text);

    size_t tl = 0;
    while (tl < ln && (isalnum((unsigned char)lhs[tl]) || lhs[tl] == '_')) tl++;
    if (tl == 0 || tl == ln || (lhs[tl] != '.' && lhs[tl] != ' '))
        return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': " OVERRIDE_HELP, text);
    const char *name = "", *key;
    size_t nn = 0, kn;
    if (lhs[tl] == ' ') {
        name = lhs + tl + 1;
        while (*name == ' ') name++;
        const char *dot = memchr(name, '.', (size_t)(lhs + ln - name));
        if (!dot) return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': no '.' before the key; " OVERRIDE_HELP, text);
        nn = (size_t)(dot - name);
        key = dot + 1;
    } else {
        key = lhs + tl + 1;
    }
    kn = (size_t)(lhs + ln - key);
    if (nn == 0 && lhs[tl] == ' ')
        return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': empty section name; " OVERRIDE_HELP, text);
    for (size_t i = 0; i < nn; i++)
        if (isspace((unsigned char)name[i]))
            return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': section name has a space; " OVERRIDE_HELP, text);
    if (kn == 0) return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': empty key; " OVERRIDE_HELP, text);
    for (size_t i = 0; i < kn; i++)
        if (isspace((unsigned char)key[i]))
            return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': key has a space; " OVERRIDE_HELP, text);

    char type[64], sname[64], k[128], v[256];
    if (tl >= sizeof type || nn >= sizeof sname || kn >= sizeof k || vn >= sizeof v)
        return cp_fail(msg, CP_ERR_PARAM, "bad override '%s': too long", text);
    snprintf(type, sizeof type, "%.*s", (int)tl, lhs);
    snprintf(sname, sizeof sname, "%.*s", (int)nn, name);
    snprintf(k, sizeof k, "%.*s", (int)kn, key);
    snprintf(v, sizeof v, "%.*s", (int)vn, val);

    int sec = cp_ini_find_section(ini, type, sname);
    if (sec < 0 && nn > 0) {
        const char *names[256];
        int n = 0;
        for (int i = 0; i < ini->n_sections && n < 256; i++)
            if (strcmp(ini->sections[i].type, type) == 0) names[n++] = ini->sections[i].name;
        const char *near = cp_nearest_word(sname, names, n);
        return cp_fail(msg, CP_ERR_PARAM,
                       "override '%s': there is no [%s %s] in %s%s%s%s (an override changes a "
                       "named section; it cannot create one)", text, type, sname, ini->file,
                       near ? "; did you mean '" : "", near ? near : "", near ? "'?" : "");
    }
    if (sec < 0) {
        sec = add_section(ini, type, tl, "", 0, 0);
        if (sec < 0 || !(ini->sections[sec].override = dup_str(text)))
            return cp_fail(msg, CP_ERR_NOMEM, "out of memory");
    }
    int e = find_entry(ini, sec, k);
    if (e < 0) {
        e = add_entry(ini, sec, k, v, 0);
        if (e < 0) return cp_fail(msg, CP_ERR_NOMEM, "out of memory");
    } else {
        char *nv = dup_str(v);
        if (!nv) return cp_fail(msg, CP_ERR_NOMEM, "out of memory");
        free(ini->entries[e].value);
        ini->entries[e].value = nv;
    }
    char *ov = dup_str(text);
    if (!ov) return cp_fail(msg, CP_ERR_NOMEM, "out of memory");
    free(ini->entries[e].override);
    ini->entries[e].override = ov;
    ini->entries[e].line = 0;
    return CP_OK;
}
