/* Configuration documents: loading, includes, provenance, edits by path, and
 * the strict readers every key goes through. */
#include <errno.h>
#include <pthread.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "common/alloc.h"
#include "common/hash.h"
#include "io/doc_internal.h"
#include "io/seed_case.h"

#define VBI_STRINGIFY_(x) #x
#define VBI_STRINGIFY(x) VBI_STRINGIFY_(x)

/* ---- cJSON through the counted allocator --------------------------------- */

/* Set when an allocation made for cJSON fails, so that a parse that fails
 * for want of memory is reported as VBI_ENOMEM and not as invalid JSON
 * (cJSON returns NULL for both). Per thread: studies load in parallel. */
static _Thread_local int cj_alloc_failed;

static void *cj_malloc(size_t n)
{
    void *p = vbi_malloc(n, 1);
    if (!p)
        cj_alloc_failed = 1;
    return p;
}
static void cj_free(void *p) { vbi_free(p); }

static pthread_once_t cj_hooks_once = PTHREAD_ONCE_INIT;
static void cj_hooks_install(void)
{
    cJSON_Hooks h = {cj_malloc, cj_free};
    cJSON_InitHooks(&h);
}

static void cjson_hooks(void)
{
    /* Once per process, so that documents may be edited from several
     * threads (studies) without a race on cJSON's global hooks. */
    pthread_once(&cj_hooks_once, cj_hooks_install);
    /* Every parse starts with a clean flag: a failure earlier on this
     * thread must not turn a later syntax error into "out of memory". */
    cj_alloc_failed = 0;
}

/* Put `value` into `obj` under `key`, replacing `old` (a member of obj, or
 * NULL to append). cJSON_ReplaceItemViaPointer does not give the
 * replacement its key, and cJSON's own add/replace functions return
 * without telling whether the key copy failed in every version, so the key
 * is copied here. On failure (VBI_ENOMEM) `value` is the caller's. */
static int obj_put(cJSON *obj, cJSON *old, const char *key, cJSON *value)
{
    char *k = vbi_strdup(key);
    if (!k)
        return 0;
    if (value->string && !(value->type & cJSON_StringIsConst))
        vbi_free(value->string);
    value->string = k;
    value->type &= ~cJSON_StringIsConst;
    if (old)
        return cJSON_ReplaceItemViaPointer(obj, old, value) ? 1 : 0;
    /* objects and arrays share the child list: append as to an array */
    return cJSON_AddItemToArray(obj, value) ? 1 : 0;
}

/* ---- files -------------------------------------------------------------- */

static void errno_text(int e, char *buf, size_t size)
{
    /* strerror is not thread-safe; the XSI strerror_r is. */
    if (strerror_r(e, buf, size) != 0)
        snprintf(buf, size, "error %d", e);
}

vbi_status io_read_file(const char *path, const char *shown, char **text, size_t *len,
                        vbi_error *err)
{
    char why[128];
    *text = NULL;
    /* Only regular files: a FIFO would block and a device never end. */
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))
        return vbi_error_set(err, VBI_ECONFIG, "%s: not a regular file", shown);
    FILE *f = fopen(path, "rb");
    if (!f) {
        errno_text(errno, why, sizeof why);
        return vbi_error_set(err, VBI_ECONFIG, "%s: cannot open the file (%s)", shown, why);
    }
    size_t cap = 1 << 14, n = 0;
    char *buf = vbi_malloc(cap, 1);
    if (!buf) {
        fclose(f);
        return vbi_error_set(err, VBI_ENOMEM, "%s: out of memory reading the file", shown);
    }
    for (;;) {
        if (n + 1 >= cap) {
            if (cap >= VBI_MAX_CONFIG_BYTES) {
                vbi_free(buf);
                fclose(f);
                return vbi_error_set(err, VBI_ECONFIG,
                                     "%s: the file is larger than the %u MiB limit for inputs",
                                     shown, VBI_MAX_CONFIG_BYTES >> 20);
            }
            char *nb = vbi_realloc(buf, cap * 2, 1);
            if (!nb) {
                vbi_free(buf);
                fclose(f);
                return vbi_error_set(err, VBI_ENOMEM, "%s: out of memory reading the file",
                                     shown);
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        errno_text(errno, why, sizeof why);
        vbi_free(buf);
        fclose(f);
        return vbi_error_set(err, VBI_ECONFIG, "%s: cannot read the file (%s)", shown, why);
    }
    fclose(f);
    buf[n] = '\0';
    if (memchr(buf, '\0', n)) {
        vbi_free(buf);
        return vbi_error_set(err, VBI_ECONFIG, "%s: not a text file (contains NUL bytes)", shown);
    }
    *text = buf;
    if (len)
        *len = n;
    return VBI_OK;
}

void io_join_path(const char *dir, const char *rel, char *out, size_t size)
{
    if (rel[0] == '/' || !dir || !dir[0] || strcmp(dir, ".") == 0)
        snprintf(out, size, "%s", rel);
    else
        snprintf(out, size, "%s/%s", dir, rel);
}

static void dir_of(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(out, size, ".");
    else if (slash == path)
        snprintf(out, size, "/");
    else
        snprintf(out, size, "%.*s", (int)(slash - path), path);
}

/* ---- parsing with line:column -------------------------------------------- */

/* Where cJSON stopped is not always where the text is wrong: for a key
 * that is not a string it points one character past the culprit, and
 * `{"a": 1, }` ends up "at the end of the file". So when cJSON refuses a
 * text, this scanner (the JSON grammar of RFC 8259, with cJSON's own
 * leniencies: any byte <= 32 is white space, numbers are what strtod reads
 * from the run of [0-9+-eE.], a leading UTF-8 byte-order mark is skipped)
 * finds the first offending character and says what was expected there.
 * Iterative with a bounded stack, so a nesting bomb costs nothing. Returns
 * 1 and sets *at, *why when it finds an error. */
static const char *json_skip_space(const char *p)
{
    while (*p && (unsigned char)*p <= 32)
        p++;
    return p;
}

static const char *json_scan_string(const char *p, const char **at, const char **why)
{
    const char *open = p++;
    for (;;) {
        if (!*p) {
            *at = open;
            *why = "a string that never ends (a missing '\"'?)";
            return NULL;
        }
        if (*p == '"')
            return p + 1;
        if (*p == '\\') {
            const char c = p[1];
            if (c == 'u') {
                for (int k = 2; k < 6; k++)
                    if (!strchr("0123456789abcdefABCDEF", p[k]) || !p[k]) {
                        *at = p;
                        *why = "an invalid \\u escape (four hex digits expected)";
                        return NULL;
                    }
                p += 6;
                continue;
            }
            if (!c || !strchr("\"\\/bfnrt", c)) {
                *at = p;
                *why = "an invalid escape sequence in a string";
                return NULL;
            }
            p += 2;
            continue;
        }
        p++;
    }
}

static const char *json_scan_number(const char *p)
{
    char buf[64];
    size_t i = 0;
    while (i < sizeof buf - 1 && p[i] && strchr("0123456789+-eE.", p[i])) {
        buf[i] = p[i];
        i++;
    }
    buf[i] = '\0';
    char *end;
    (void)strtod(buf, &end);
    return end == buf ? NULL : p + (end - buf);
}

/* The scanner's state: where it is, the open containers, what it expects. */
enum json_expect { VALUE, AFTER_VALUE, KEY_OR_CLOSE, KEY, VALUE_OR_CLOSE };
typedef struct json_scan {
    const char *p;
    char stack[CJSON_NESTING_LIMIT]; /* '{' or '[' of each open container */
    int depth, after_comma;
    enum json_expect state;
    const char **at, **why;
} json_scan;

/* Record the error at `where`; returns 1 (found). */
static int json_fail(json_scan *j, const char *where, const char *what)
{
    *j->at = where;
    *j->why = *where ? what : "unexpected end of the file";
    return 1;
}

/* A key and its ':' (or, with KEY_OR_CLOSE, the '}' of an empty object).
 * 1 on an error, else 0. */
static int json_key(json_scan *j)
{
    if (j->state == KEY_OR_CLOSE && *j->p == '}') {
        j->depth--, j->p++, j->state = AFTER_VALUE;
        return 0;
    }
    if (*j->p != '"')
        return json_fail(j, j->p, j->after_comma && *j->p == '}'
                                      ? "a comma before '}' (JSON allows no trailing comma)"
                                      : "expected a key (a string in double quotes)");
    if (!(j->p = json_scan_string(j->p, j->at, j->why)))
        return 1;
    j->p = json_skip_space(j->p);
    if (*j->p != ':')
        return json_fail(j, j->p, "expected ':' after the key");
    j->p++, j->state = VALUE, j->after_comma = 0;
    return 0;
}

/* A value (or, with VALUE_OR_CLOSE, the ']' of an empty array). */
static int json_value(json_scan *j)
{
    const char *p = j->p;
    if (j->state == VALUE_OR_CLOSE && *p == ']') {
        j->depth--, j->p++, j->state = AFTER_VALUE;
        return 0;
    }
    if (*p == '{' || *p == '[') {
        if (j->depth == CJSON_NESTING_LIMIT)
            return json_fail(j, p, "nested more deeply than the limit of "
                                   VBI_STRINGIFY(CJSON_NESTING_LIMIT) " levels");
        j->stack[j->depth++] = *p;
        j->state = *p == '{' ? KEY_OR_CLOSE : VALUE_OR_CLOSE;
        p++;
    } else if (*p == '"') {
        if (!(p = json_scan_string(p, j->at, j->why)))
            return 1;
        j->state = AFTER_VALUE;
    } else if (*p == '-' || (*p >= '0' && *p <= '9')) {
        const char *q = json_scan_number(p);
        if (!q)
            return json_fail(j, p, "an invalid number");
        p = q, j->state = AFTER_VALUE;
    } else if (!strncmp(p, "true", 4) || !strncmp(p, "null", 4)) {
        p += 4, j->state = AFTER_VALUE;
    } else if (!strncmp(p, "false", 5)) {
        p += 5, j->state = AFTER_VALUE;
    } else {
        return json_fail(j, p, j->after_comma && (*p == ']' || *p == '}')
                                   ? "a comma before the closing bracket (JSON allows no "
                                     "trailing comma)"
                                   : "expected a value (a number, string, true, false, null, "
                                     "object or array)");
    }
    j->p = p;
    j->after_comma = 0;
    return 0;
}

/* After a value: ',' or the container's close, or the end of the text.
 * 1 on an error, 0 to go on, -1 at a clean end. */
static int json_after(json_scan *j)
{
    if (j->depth == 0)
        return *j->p ? json_fail(j, j->p, "more text after the end of the configuration") : -1;
    const char open = j->stack[j->depth - 1];
    if (*j->p == ',') {
        j->p++, j->after_comma = 1;
        j->state = open == '{' ? KEY : VALUE;
    } else if (*j->p == (open == '{' ? '}' : ']')) {
        j->depth--, j->p++;
    } else {
        return json_fail(j, j->p, open == '{' ? "expected ',' or '}' (a missing comma?)"
                                              : "expected ',' or ']' (a missing comma?)");
    }
    return 0;
}

static int json_locate_error(const char *text, const char **at, const char **why)
{
    json_scan j;
    j.p = text;
    j.depth = j.after_comma = 0;
    j.state = VALUE;
    j.at = at;
    j.why = why;
    if (!strncmp(j.p, "\xEF\xBB\xBF", 3))
        j.p += 3;
    for (;;) {
        j.p = json_skip_space(j.p);
        int rc;
        if (j.state == KEY_OR_CLOSE || j.state == KEY)
            rc = json_key(&j);
        else if (j.state == AFTER_VALUE)
            rc = json_after(&j);
        else
            rc = json_value(&j);
        if (rc)
            return rc > 0;
    }
}

/* The first \u0000 escape inside a string of a text cJSON accepted, or NULL.
 * cJSON decodes it into a NUL byte that ends the C string, so that
 * "fem\u0000junk" would read as "fem": no vbi key or value may hold one. */
static const char *json_nul_escape(const char *text)
{
    int in_string = 0;
    for (const char *p = text; *p; p++) {
        if (!in_string) {
            in_string = *p == '"';
        } else if (*p == '"') {
            in_string = 0;
        } else if (*p == '\\') {
            if (!strncmp(p + 1, "u0000", 5))
                return p;
            if (p[1])
                p++; /* the escaped character, which may be a quote */
        }
    }
    return NULL;
}

/* Where the string holding `at` sits in `text` (JSON cJSON accepted): its
 * key path into path ("vehicles.1.name"; that of the object holding it when
 * the string is a key, *is_key 1), "" at the top level or when the nesting
 * is deeper than NUL_PATH_DEPTH. Keys are shown as written, escapes and
 * all (up to 40 characters each). */
enum { NUL_PATH_DEPTH = 32 };

static void json_path_at(const char *text, const char *at, char *path, size_t size, int *is_key)
{
    struct {
        int is_array;
        long index;
        const char *key;
        int key_len;
    } fr[NUL_PATH_DEPTH];
    int depth = 0, want_key = 0;
    *path = '\0';
    *is_key = 0;
    for (const char *p = text; *p; p++) {
        if (*p == '{' || *p == '[') {
            if (depth == NUL_PATH_DEPTH)
                return;
            fr[depth].is_array = *p == '[';
            fr[depth].index = 0;
            fr[depth].key = NULL;
            fr[depth].key_len = 0;
            depth++;
            want_key = *p == '{';
        } else if (*p == '}' || *p == ']') {
            depth -= depth > 0;
        } else if (*p == ',' && depth > 0) {
            fr[depth - 1].index++;
            want_key = !fr[depth - 1].is_array;
        } else if (*p == '"') {
            const char *e = p + 1;
            while (*e && *e != '"')
                e += *e == '\\' && e[1] ? 2 : 1;
            if (at > p && at < e) {
                *is_key = want_key;
                break;
            }
            if (want_key && depth > 0) {
                const long n = e - (p + 1);
                fr[depth - 1].key = p + 1;
                fr[depth - 1].key_len = n < 40 ? (int)n : 40;
                want_key = 0;
            }
            if (!*e)
                return;
            p = e;
        }
    }
    size_t len = 0;
    for (int i = 0; i < depth - *is_key && len < size; i++) {
        const char *dot = i ? "." : "";
        const int w = fr[i].is_array
                          ? snprintf(path + len, size - len, "%s%ld", dot, fr[i].index)
                          : snprintf(path + len, size - len, "%s%.*s", dot, fr[i].key_len,
                                     fr[i].key ? fr[i].key : "");
        len += w > 0 ? (size_t)w : 0;
    }
}

/* 1-based line and column of `at` in text. */
static void line_col(const char *text, const char *at, int *line, int *col)
{
    *line = *col = 1;
    for (const char *p = text; p < at && *p; p++) {
        if (*p == '\n') {
            (*line)++;
            *col = 1;
        } else {
            (*col)++;
        }
    }
}

static vbi_status parse_json(const char *text, const char *shown, cJSON **out, vbi_error *err)
{
    cjson_hooks();
    const char *end = NULL;
    cJSON *j = cJSON_ParseWithOpts(text, &end, 1);
    if (!j && cj_alloc_failed)
        return vbi_error_set(err, VBI_ENOMEM, "%s: out of memory parsing the file", shown);
    if (!j) {
        const char *why = "text that cannot be read as JSON here";
        if (!json_locate_error(text, &end, &why) && !end)
            end = text; /* our scanner and cJSON disagree: trust cJSON's place */
        int line, col;
        line_col(text, end, &line, &col);
        if (!*end)
            return vbi_error_set(err, VBI_ECONFIG,
                                 "%s:%d:%d: invalid JSON: unexpected end of the file", shown,
                                 line, col);
        /* the text there, up to the end of the line, control characters
         * shown as '?' so that the message stays one line */
        char near[24];
        size_t k = 0;
        for (const char *p = end; *p && *p != '\n' && *p != '\r' && k < sizeof near - 1; p++)
            near[k++] = (unsigned char)*p < 0x20 || *p == 0x7f ? '?' : *p;
        near[k] = '\0';
        return vbi_error_set(err, VBI_ECONFIG, "%s:%d:%d: invalid JSON: %s (near \"%s\")", shown,
                             line, col, why, near);
    }
    const char *nul = json_nul_escape(text);
    if (nul) {
        int line, col, is_key;
        char path[256];
        line_col(text, nul, &line, &col);
        json_path_at(text, nul, path, sizeof path, &is_key);
        cJSON_Delete(j);
        return vbi_error_set(err, VBI_ECONFIG,
                             "%s:%d:%d: %s%sa %s holds the NUL character (\\u0000), which no "
                             "key or value may contain",
                             shown, line, col, path, *path ? ": " : "", is_key ? "key" : "string");
    }
    *out = j;
    return VBI_OK;
}

/* ---- documents ------------------------------------------------------------ */

void vbi_doc_destroy(vbi_doc *doc)
{
    if (!doc)
        return;
    cJSON_Delete(doc->root);
    vbi_free(doc);
}

const char *vbi_doc_name(const vbi_doc *doc) { return doc->name; }

static int add_source(vbi_doc *doc, const char *prefix, const char *file)
{
    for (int i = 0; i < doc->n_sources; i++)
        if (strcmp(doc->sources[i].prefix, prefix) == 0) {
            snprintf(doc->sources[i].file, sizeof doc->sources[i].file, "%s", file);
            return 1;
        }
    if (doc->n_sources >= DOC_MAX_SOURCES)
        return 0;
    doc_source *s = &doc->sources[doc->n_sources++];
    snprintf(s->prefix, sizeof s->prefix, "%s", prefix);
    snprintf(s->file, sizeof s->file, "%s", file);
    return 1;
}

/* Can add_source record `prefix`? */
static int source_room(const vbi_doc *doc, const char *prefix)
{
    for (int i = 0; i < doc->n_sources; i++)
        if (strcmp(doc->sources[i].prefix, prefix) == 0)
            return 1;
    return doc->n_sources < DOC_MAX_SOURCES;
}

/* Is `prefix` a component-wise prefix of `path`? */
static int path_has_prefix(const char *path, const char *prefix)
{
    const size_t n = strlen(prefix);
    return strncmp(path, prefix, n) == 0 && (path[n] == '\0' || path[n] == '.');
}

const char *doc_source_of(const vbi_doc *doc, const char *path)
{
    for (int i = 0; i < doc->n_sets; i++)
        if (path_has_prefix(path, doc->sets[i]))
            return "--set";
    const char *best = doc->name;
    size_t best_len = 0;
    for (int i = 0; i < doc->n_sources; i++) {
        const size_t n = strlen(doc->sources[i].prefix);
        if (n > best_len && path_has_prefix(path, doc->sources[i].prefix)) {
            best = doc->sources[i].file;
            best_len = n;
        }
    }
    /* The built-in case is valid as built: what is wrong with it after
     * --set options (a key that depends on a set one, such as the axle
     * loads on the bodies' x) came from them. */
    if (best == doc->name && doc->sets_applied > 0 && !strcmp(doc->name, DOC_SEED_NAME))
        return "--set";
    return best;
}

/* Forget the --set records at or below `path` (the subtree now comes from
 * a file, and messages about it must name that file). */
static void drop_sets_below(vbi_doc *doc, const char *path)
{
    for (int i = 0; i < doc->n_sets;) {
        if (path_has_prefix(doc->sets[i], path)) {
            memmove(doc->sets[i], doc->sets[doc->n_sets - 1], VBI_PATH_SIZE);
            doc->n_sets--;
        } else {
            i++;
        }
    }
}

void doc_dir_of(const vbi_doc *doc, const char *path, char *out, size_t size)
{
    const char *src = doc_source_of(doc, path);
    if (src == doc->name)
        snprintf(out, size, "%s", doc->dir); /* the root: its base directory */
    else if (!strcmp(src, "--set"))
        snprintf(out, size, "."); /* command-line paths: the working directory */
    else
        dir_of(src, out, size); /* an included file */
}

/* Replace a string naming a JSON file by the object it holds. */
static vbi_status include_item(vbi_doc *doc, cJSON *parent, cJSON *item, const char *prefix,
                               const char *dir, const char *from, vbi_error *err)
{
    if (!cJSON_IsString(item))
        return VBI_OK;
    char path[DOC_FILE_SIZE];
    io_join_path(dir, item->valuestring, path, sizeof path);
    /* A vehicle by a bare name that is no file here: a template. */
    const int vehicle = !strcmp(prefix, "vehicle") || !strncmp(prefix, "vehicles.", 9);
    struct stat sb;
    int templ = 0;
    if (vehicle && stat(path, &sb) != 0 && vbi_template_name_is_bare(item->valuestring)) {
        char found[DOC_FILE_SIZE];
        templ = vbi_template_find(item->valuestring, found, sizeof found) == VBI_OK;
        if (templ)
            snprintf(path, sizeof path, "%s", found);
    }
    char *text;
    vbi_status st = io_read_file(path, path, &text, NULL, err);
    if (st) {
        /* name the key that referred to the file */
        char inner[VBI_ERROR_MSG_SIZE];
        snprintf(inner, sizeof inner, "%s", err ? err->msg : "");
        return vbi_error_set(err, st, "%s: %s: cannot include \"%s\": %s%s", from, prefix,
                             item->valuestring, inner,
                             vehicle && !templ && vbi_template_name_is_bare(item->valuestring)
                                 ? "; nor is it a vehicle template (vbi help vehicles)"
                                 : "");
    }
    cJSON *sub;
    st = parse_json(text, path, &sub, err);
    vbi_free(text);
    if (st)
        return st;
    if (!cJSON_IsObject(sub)) {
        cJSON_Delete(sub);
        return vbi_error_set(err, VBI_ECONFIG, "%s: %s: the file must hold a JSON object", path,
                             prefix);
    }
    /* Room to record the source is checked first, so that nothing fails
     * once the tree has changed. */
    if (!source_room(doc, prefix)) {
        cJSON_Delete(sub);
        return vbi_error_set(err, VBI_ECONFIG, "%s: %s: too many included files (at most %d)",
                             from, prefix, DOC_MAX_SOURCES);
    }
    int ok;
    if (cJSON_IsArray(parent)) {
        ok = cJSON_ReplaceItemViaPointer(parent, item, sub) ? 1 : 0;
    } else {
        /* the replacement must carry the key (the item's, before it goes) */
        ok = obj_put(parent, item, item->string, sub);
    }
    if (!ok) {
        cJSON_Delete(sub);
        return vbi_error_set(err, VBI_ENOMEM, "out of memory including %s", path);
    }
    (void)add_source(doc, prefix, path);
    drop_sets_below(doc, prefix);
    return VBI_OK;
}

static vbi_status resolve_includes(vbi_doc *doc, const char *dir, const char *from,
                                   vbi_error *err)
{
    static const char *const keys[] = {"bridge", "vehicle", "road"};
    for (int k = 0; k < 3; k++) {
        cJSON *it = cJSON_GetObjectItemCaseSensitive(doc->root, keys[k]);
        if (it) {
            vbi_status st = include_item(doc, doc->root, it, keys[k], dir, from, err);
            if (st)
                return st;
        }
    }
    cJSON *vs = cJSON_GetObjectItemCaseSensitive(doc->root, "vehicles");
    if (cJSON_IsArray(vs)) {
        int i = 0;
        for (cJSON *it = vs->child; it; it = it->next, i++) {
            char prefix[32];
            snprintf(prefix, sizeof prefix, "vehicles.%d", i);
            vbi_status st = include_item(doc, vs, it, prefix, dir, from, err);
            if (st)
                return st;
            /* `it` may have been replaced: continue from the item now at i */
            it = cJSON_GetArrayItem(vs, i);
        }
    }
    return VBI_OK;
}

vbi_status vbi_doc_parse(const char *text, const char *name, const char *base_dir,
                         vbi_doc **out, vbi_error *err)
{
    *out = NULL;
    /* The tables of include sources and --set paths are read up to their
     * counts only, so they are not zeroed: 40 of the struct's 42 kB, ten
     * first-touch page faults. */
    vbi_doc *doc = vbi_malloc(1, sizeof *doc);
    if (!doc)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory loading %s", name);
    doc->root = NULL;
    doc->n_sources = doc->n_sets = doc->sets_applied = 0;
    snprintf(doc->name, sizeof doc->name, "%s", name);
    snprintf(doc->dir, sizeof doc->dir, "%s", base_dir ? base_dir : ".");
    vbi_status st = parse_json(text, name, &doc->root, err);
    if (st)
        goto fail;
    if (!cJSON_IsObject(doc->root)) {
        st = vbi_error_set(err, VBI_ECONFIG, "%s: the configuration must be a JSON object", name);
        goto fail;
    }
    st = resolve_includes(doc, doc->dir, name, err);
    if (st)
        goto fail;
    *out = doc;
    return VBI_OK;
fail:
    vbi_doc_destroy(doc);
    return st;
}

vbi_status vbi_doc_load(const char *path, vbi_doc **out, vbi_error *err)
{
    if (!path)
        return vbi_doc_parse(vbi_seed_case_json, DOC_SEED_NAME, ".", out, err);
    char *text;
    vbi_status st = io_read_file(path, path, &text, NULL, err);
    if (st)
        return st;
    char dir[DOC_FILE_SIZE];
    dir_of(path, dir, sizeof dir);
    st = vbi_doc_parse(text, path, dir, out, err);
    vbi_free(text);
    return st;
}

vbi_status vbi_doc_clone(const vbi_doc *doc, vbi_doc **out, vbi_error *err)
{
    *out = NULL;
    vbi_doc *d = vbi_malloc(1, sizeof *d);
    if (!d)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory copying a configuration");
    memcpy(d, doc, sizeof *d);
    d->root = cJSON_Duplicate(doc->root, 1);
    if (!d->root) {
        vbi_free(d);
        return vbi_error_set(err, VBI_ENOMEM, "out of memory copying a configuration");
    }
    *out = d;
    return VBI_OK;
}

/* ---- edits by path -------------------------------------------------------- */

static int parse_index(const char *s, int *idx)
{
    if (!*s)
        return 0;
    long v = 0;
    for (const char *p = s; *p; p++) {
        if (*p < '0' || *p > '9')
            return 0;
        v = v * 10 + (*p - '0');
        if (v > 1000000)
            return 0;
    }
    *idx = (int)v;
    return 1;
}

/* Record `path` (its first n characters) as set on the command line, so
 * that messages about it and below it name --set. */
static void record_set(vbi_doc *doc, const char *path, size_t n)
{
    char p[VBI_PATH_SIZE];
    snprintf(p, sizeof p, "%.*s", (int)n, path);
    for (int i = 0; i < doc->n_sets; i++)
        if (strcmp(doc->sets[i], p) == 0)
            return;
    if (doc->n_sets < DOC_MAX_SETS)
        snprintf(doc->sets[doc->n_sets++], VBI_PATH_SIZE, "%s", p);
}

/* The key path before the component that starts at offset `at` of `path`,
 * for messages. */
static void parent_name(const char *path, ptrdiff_t at, char *out, size_t size)
{
    if (at <= 1)
        snprintf(out, size, "the configuration");
    else
        snprintf(out, size, "%.*s", (int)(at - 1), path);
}

static int is_index(const char *s)
{
    int idx;
    return parse_index(s, &idx);
}

/* Walk to the parent of the last component of `path` (copied into buf and
 * split there); *last gets the last component. With create = 0 the walk
 * only checks the path: every key is non-empty, array steps are indices of
 * existing elements, no step goes into a number or string, and no index is
 * asked of an object (no key of the schema is a number, so "bridge.0" is a
 * mistake, not a key to create). Keys missing on the way are then treated as
 * empty objects, and *parent is NULL when the parent itself is one. With
 * create = 1 (after a successful check) the missing objects are made and
 * recorded as --set; the only failure left is VBI_ENOMEM. */
static vbi_status walk_parent(vbi_doc *doc, const char *path, int create, char *buf,
                              size_t size, cJSON **parent, char **last, vbi_error *err)
{
    if (!path[0] || strlen(path) >= size)
        return vbi_error_set(err, VBI_ECONFIG, "--set: \"%.64s\": not a valid key path", path);
    snprintf(buf, size, "%s", path);
    cJSON *node = doc->root; /* NULL: an object still to be made */
    char *comp = buf;
    for (;;) {
        /* Keys may themselves contain dots (a study grid's config paths):
         * where the object has a key spelled by several components, the
         * longest such key wins, so --set study.grid.analysis.speed_kmh=...
         * reaches the grid entry "analysis.speed_kmh". */
        if (node && cJSON_IsObject(node) && strchr(comp, '.')) {
            if (cJSON_GetObjectItemCaseSensitive(node, comp)) {
                *parent = node;
                *last = comp;
                return VBI_OK;
            }
            char *split = NULL;
            for (char *d = comp + strlen(comp); d > comp && !split; d--) {
                if (*d != '.')
                    continue;
                *d = '\0';
                const cJSON *ch = cJSON_GetObjectItemCaseSensitive(node, comp);
                if (ch && strchr(comp, '.') && (cJSON_IsObject(ch) || cJSON_IsArray(ch)))
                    split = d;
                else
                    *d = '.';
            }
            if (split) {
                node = cJSON_GetObjectItemCaseSensitive(node, comp);
                comp = split + 1;
                continue;
            }
        }
        char *dot = strchr(comp, '.');
        if (dot)
            *dot = '\0';
        if (!*comp)
            return vbi_error_set(err, VBI_ECONFIG, "--set: %s: empty key in the path", path);
        if (!dot)
            break;
        char where[VBI_PATH_SIZE];
        parent_name(path, comp - buf, where, sizeof where);
        if (node && cJSON_IsArray(node)) {
            int idx;
            if (!parse_index(comp, &idx))
                return vbi_error_set(err, VBI_ECONFIG,
                                     "--set: %s: \"%s\" is not an index of the array %s", path,
                                     comp, where);
            cJSON *child = cJSON_GetArrayItem(node, idx);
            if (!child)
                return vbi_error_set(err, VBI_ECONFIG,
                                     "--set: %s: no element %d (the array %s has %d)", path, idx,
                                     where,
                                     cJSON_GetArraySize(node));
            node = child;
        } else if (!node || cJSON_IsObject(node)) {
            cJSON *child = node ? cJSON_GetObjectItemCaseSensitive(node, comp) : NULL;
            if (!child && is_index(comp))
                return vbi_error_set(err, VBI_ECONFIG,
                                     "--set: %s: \"%s\" is an array index, but %s %s", path,
                                     comp, where,
                                     node ? "is an object" : "does not exist");
            if (!child && create) {
                child = cJSON_CreateObject();
                if (!child || !obj_put(node, NULL, comp, child)) {
                    cJSON_Delete(child);
                    return vbi_error_set(err, VBI_ENOMEM, "out of memory applying --set");
                }
                record_set(doc, path, (size_t)(dot - buf));
            }
            node = child;
        } else {
            return vbi_error_set(err, VBI_ECONFIG,
                                 "--set: %s: \"%s\" is inside %s, which is not an object or "
                                 "array",
                                 path, comp, where);
        }
        comp = dot + 1;
    }
    char where[VBI_PATH_SIZE];
    parent_name(path, comp - buf, where, sizeof where);
    if (node && cJSON_IsArray(node)) {
        int idx;
        const int n = cJSON_GetArraySize(node);
        if (!parse_index(comp, &idx) || idx > n)
            return vbi_error_set(err, VBI_ECONFIG,
                                 "--set: %s: \"%s\" is not an element of the array %s (it has "
                                 "%d; index %d appends)",
                                 path, comp, where, n, n);
    } else if (!node || cJSON_IsObject(node)) {
        if (is_index(comp) && !(node && cJSON_GetObjectItemCaseSensitive(node, comp)))
            return vbi_error_set(err, VBI_ECONFIG,
                                 "--set: %s: \"%s\" is an array index, but %s %s", path, comp,
                                 where,
                                 node ? "is an object" : "does not exist");
    } else {
        return vbi_error_set(err, VBI_ECONFIG,
                             "--set: %s: %s is not an object or array, so it has no \"%s\"",
                             path, where, comp);
    }
    *parent = node;
    *last = comp;
    return VBI_OK;
}

/* A value set in one form replaces the same quantity given in another, as
 * an override should, rather than making the two conflict (issue 12 point
 * 4): --set analysis.speed=25 on a file with speed_kmh, bridge.E and
 * bridge.I on a file with EI and back; study grid entries and Sobol
 * parameters are set through here too. `at` is the whole path the key
 * must have, or NULL for the key in any object (the speeds of analysis
 * and of each vehicle); bridge.section.I is another quantity. */
static const struct {
    const char *at, *key, *drops[2];
} replaced_forms[] = {
    {NULL, "speed", {"speed_kmh", NULL}},
    {NULL, "speed_kmh", {"speed", NULL}},
    {"bridge.EI", "EI", {"E", "I"}},
    {"bridge.E", "E", {"EI", NULL}},
    {"bridge.I", "I", {"EI", NULL}},
};

static void drop_replaced(cJSON *parent, const char *path, const char *last)
{
    for (size_t k = 0; k < sizeof replaced_forms / sizeof *replaced_forms; k++) {
        if (strcmp(last, replaced_forms[k].key) ||
            (replaced_forms[k].at && strcmp(path, replaced_forms[k].at)))
            continue;
        for (int d = 0; d < 2 && replaced_forms[k].drops[d]; d++)
            cJSON_DeleteItemFromObjectCaseSensitive(parent, replaced_forms[k].drops[d]);
    }
}

/* Put `value` (owned by this function from here on) at `path`. */
static vbi_status set_item(vbi_doc *doc, const char *path, cJSON *value, vbi_error *err)
{
    char buf[VBI_PATH_SIZE];
    cJSON *parent = NULL;
    char *last = NULL;
    /* check the whole path before anything changes, then walk it for real */
    vbi_status st = walk_parent(doc, path, 0, buf, sizeof buf, &parent, &last, err);
    if (!st)
        st = walk_parent(doc, path, 1, buf, sizeof buf, &parent, &last, err);
    if (st) {
        cJSON_Delete(value);
        return st;
    }
    if (parent && cJSON_IsObject(parent))
        drop_replaced(parent, path, last);
    int ok;
    if (cJSON_IsArray(parent)) {
        int idx = 0;
        parse_index(last, &idx); /* checked by the walk */
        if (idx == cJSON_GetArraySize(parent))
            ok = cJSON_AddItemToArray(parent, value) ? 1 : 0;
        else
            ok = cJSON_ReplaceItemInArray(parent, idx, value) ? 1 : 0;
    } else {
        ok = obj_put(parent, cJSON_GetObjectItemCaseSensitive(parent, last), last, value);
    }
    if (!ok) {
        cJSON_Delete(value);
        return vbi_error_set(err, VBI_ENOMEM, "out of memory applying --set");
    }
    /* Record the path so that messages about it name --set. */
    record_set(doc, path, strlen(path));
    doc->sets_applied++;
    /* A string set on an include key names a file, relative to the working
     * directory like any command-line path. */
    const int top = !strcmp(path, "bridge") || !strcmp(path, "vehicle") || !strcmp(path, "road");
    const int veh = !strncmp(path, "vehicles.", 9) && is_index(path + 9);
    if ((top || veh) && cJSON_IsString(value)) {
        /* messages about the included subtree name its file, not --set
         * (include_item forgets the records below path) */
        return include_item(doc, parent, value, path, ".", "--set", err);
    }
    return VBI_OK;
}

vbi_status vbi_doc_set(vbi_doc *doc, const char *assignment, vbi_error *err)
{
    const char *eq = strchr(assignment, '=');
    if (!eq || eq == assignment)
        return vbi_error_set(err, VBI_ECONFIG, "--set: expected PATH=VALUE (got \"%.64s\")",
                             assignment);
    char path[VBI_PATH_SIZE];
    if ((size_t)(eq - assignment) >= sizeof path)
        return vbi_error_set(err, VBI_ECONFIG, "--set: the key path is too long (got \"%.64s...\")",
                             assignment);
    snprintf(path, sizeof path, "%.*s", (int)(eq - assignment), assignment);
    const char *text = eq + 1;
    cjson_hooks();
    cJSON *value = NULL;
    if (*text) {
        const char *end = NULL;
        value = cJSON_ParseWithOpts(text, &end, 1);
        /* not JSON: a string, unless the parse failed for want of memory */
        if (!value && cj_alloc_failed)
            return vbi_error_set(err, VBI_ENOMEM, "out of memory applying --set");
        if (value && json_nul_escape(text)) {
            cJSON_Delete(value);
            return vbi_error_set(err, VBI_ECONFIG,
                                 "--set: %s: a string holds the NUL character (\\u0000), which "
                                 "no value may contain (got %.64s)",
                                 path, text);
        }
    }
    if (!value)
        value = cJSON_CreateString(text);
    if (!value)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory applying --set");
    return set_item(doc, path, value, err);
}

vbi_status vbi_doc_set_number(vbi_doc *doc, const char *path, double v, vbi_error *err)
{
    cjson_hooks();
    cJSON *value = cJSON_CreateNumber(v);
    if (!value)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory setting %s", path);
    return set_item(doc, path, value, err);
}

vbi_status vbi_doc_set_string(vbi_doc *doc, const char *path, const char *s, vbi_error *err)
{
    cjson_hooks();
    cJSON *value = cJSON_CreateString(s);
    if (!value)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory setting %s", path);
    return set_item(doc, path, value, err);
}

vbi_status vbi_doc_get(const vbi_doc *doc, const char *path, double *number, char *string,
                       size_t string_size, int *is_string, vbi_error *err)
{
    char buf[VBI_PATH_SIZE];
    if (strlen(path) >= sizeof buf)
        return vbi_error_set(err, VBI_ECONFIG, "%.64s...: key path too long", path);
    snprintf(buf, sizeof buf, "%s", path);
    /* split by hand: strtok is not thread-safe and would skip empty keys */
    const cJSON *node = doc->root;
    for (char *comp = buf; comp && node;) {
        char *dot = strchr(comp, '.');
        if (dot)
            *dot = '\0';
        int idx;
        if (!*comp)
            node = NULL;
        else if (cJSON_IsArray(node) && parse_index(comp, &idx))
            node = cJSON_GetArrayItem(node, idx);
        else if (cJSON_IsObject(node))
            node = cJSON_GetObjectItemCaseSensitive(node, comp);
        else
            node = NULL;
        comp = dot ? dot + 1 : NULL;
    }
    if (!node)
        return vbi_error_set(err, VBI_ECONFIG, "%s: %s: no such key", doc_source_of(doc, path),
                             path);
    if (cJSON_IsNumber(node)) {
        if (number)
            *number = node->valuedouble;
        if (is_string)
            *is_string = 0;
        return VBI_OK;
    }
    if (cJSON_IsString(node)) {
        if (string)
            snprintf(string, string_size, "%s", node->valuestring);
        if (is_string)
            *is_string = 1;
        return VBI_OK;
    }
    return vbi_error_set(err, VBI_ECONFIG, "%s: %s: not a number or a string",
                         doc_source_of(doc, path), path);
}

void vbi_doc_qualify_error(const vbi_doc *doc, vbi_error *err)
{
    if (!err || !vbi_status_is_input_error(err->code))
        return;
    /* The message starts with "<key path>: " when it comes from a model
     * constructor; a file name never equals a top-level key. */
    static const char *const tops[] = {"bridge", "vehicle", "vehicles", "road", "analysis",
                                       "output", "study", "sobol", "fatigue", "codes"};
    const char *colon = strstr(err->msg, ": ");
    if (!colon)
        return;
    char path[VBI_PATH_SIZE];
    const size_t n = (size_t)(colon - err->msg);
    if (n >= sizeof path)
        return;
    memcpy(path, err->msg, n);
    path[n] = '\0';
    int top = 0;
    for (size_t i = 0; i < sizeof tops / sizeof *tops; i++)
        top |= path_has_prefix(path, tops[i]);
    if (!top || strchr(path, ' '))
        return;
    /* Compose in a larger buffer, then keep what fits. */
    char msg[2 * VBI_ERROR_MSG_SIZE + DOC_FILE_SIZE];
    snprintf(msg, sizeof msg, "%s: %s", doc_source_of(doc, path), err->msg);
    vbi_escape_text(msg, VBI_TEXT_NUL, err->msg, sizeof err->msg);
}

/* ---- strict readers -------------------------------------------------------- */

size_t rd_push(rd *r, const char *key)
{
    const size_t n = strlen(r->path);
    if (n && n + 1 < sizeof r->path)
        r->path[n] = '.';
    const size_t at = n ? n + 1 : 0;
    if (at < sizeof r->path)
        vbi_escape_text(key, VBI_TEXT_NUL, r->path + at, sizeof r->path - at);
    return n;
}

size_t rd_push_index(rd *r, int i)
{
    const size_t n = strlen(r->path);
    snprintf(r->path + n, sizeof r->path - n, "%s%d", n ? "." : "", i);
    return n;
}

void rd_pop(rd *r, size_t len) { r->path[len] = '\0'; }

void io_number_text(double v, char *buf, size_t size)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            break;
    }
}

void rd_describe(const cJSON *v, char *buf, size_t size)
{
    if (!v)
        snprintf(buf, size, "nothing");
    else if (cJSON_IsNumber(v))
        io_number_text(v->valuedouble, buf, size);
    else if (cJSON_IsString(v)) {
        /* the first 40 bytes, escaped (up to 4 characters each) */
        char s[4 * 40 + 1];
        vbi_escape_text(v->valuestring, strnlen(v->valuestring, 40), s, sizeof s);
        snprintf(buf, size, "\"%s%s\"", s, strlen(v->valuestring) > 40 ? "..." : "");
    } else if (cJSON_IsBool(v))
        snprintf(buf, size, "%s", cJSON_IsTrue(v) ? "true" : "false");
    else if (cJSON_IsNull(v))
        snprintf(buf, size, "null");
    else if (cJSON_IsArray(v))
        snprintf(buf, size, "an array of %d", cJSON_GetArraySize(v));
    else
        snprintf(buf, size, "an object");
}

vbi_status rd_fail(rd *r, const cJSON *got, const char *fmt, ...)
{
    char what[VBI_ERROR_MSG_SIZE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    const char *src = doc_source_of(r->doc, r->path);
    if (got) {
        char g[4 * 40 + 8];
        rd_describe(got, g, sizeof g);
        return vbi_error_set(r->err, VBI_ECONFIG, "%s: %s: %s (got %s)", src, r->path, what, g);
    }
    return vbi_error_set(r->err, VBI_ECONFIG, "%s: %s: %s", src, r->path, what);
}

int vbi_edit_distance(const char *a, const char *b)
{
    /* Levenshtein distance, two rows; keys and words are short. */
    const size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63)
        return 99;
    int prev[64], cur[64];
    for (size_t j = 0; j <= lb; j++)
        prev[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        cur[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            const int sub = prev[j - 1] + (a[i - 1] != b[j - 1]);
            const int del = prev[j] + 1, ins = cur[j - 1] + 1;
            cur[j] = sub < del ? (sub < ins ? sub : ins) : (del < ins ? del : ins);
        }
        memcpy(prev, cur, sizeof(int) * (lb + 1));
    }
    return prev[lb];
}

vbi_status rd_object(rd *r, const cJSON *obj, const char *const *allowed)
{
    if (!cJSON_IsObject(obj))
        return rd_fail(r, obj, "must be an object");
    for (const cJSON *c = obj->child; c; c = c->next) {
        const size_t len = rd_push(r, c->string);
        for (const cJSON *d = obj->child; d != c; d = d->next)
            if (strcmp(d->string, c->string) == 0)
                return rd_fail(r, NULL, "duplicate key (each key may appear once)");
        int ok = 0;
        for (const char *const *k = allowed; *k; k++)
            ok |= strcmp(*k, c->string) == 0;
        if (!ok) {
            const char *best = NULL;
            int bd = 99;
            for (const char *const *k = allowed; *k; k++) {
                const int d = vbi_edit_distance(c->string, *k);
                if (d < bd) {
                    bd = d;
                    best = *k;
                }
            }
            const int limit = (int)strlen(c->string) / 3 > 2 ? (int)strlen(c->string) / 3 : 2;
            if (best && bd <= limit)
                return rd_fail(r, NULL, "unknown key (did you mean \"%s\"?)", best);
            char list[256] = "";
            for (const char *const *k = allowed; *k; k++) {
                const size_t n = strlen(list);
                snprintf(list + n, sizeof list - n, "%s%s", n ? ", " : "", *k);
            }
            return rd_fail(r, NULL, "unknown key (known keys: %s)", list);
        }
        rd_pop(r, len);
    }
    return VBI_OK;
}

vbi_status rd_number_item(rd *r, const cJSON *item, double lo, double hi, int flags,
                          const char *expect, double *out)
{
    if (!cJSON_IsNumber(item))
        return rd_fail(r, item, "must be %s", expect);
    const double v = item->valuedouble;
    const int lo_ok = (flags & RD_GT) ? v > lo : v >= lo;
    const int hi_ok = (flags & RD_LT) ? v < hi : v <= hi;
    if (!isfinite(v) || !lo_ok || !hi_ok)
        return rd_fail(r, item, "must be %s", expect);
    *out = v;
    return VBI_OK;
}

vbi_status rd_number(rd *r, const cJSON *obj, const char *key, int required, double lo,
                     double hi, int flags, const char *expect, double *out, int *present)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    const size_t len = rd_push(r, key);
    vbi_status st = VBI_OK;
    if (present)
        *present = item != NULL;
    if (!item) {
        if (required)
            st = rd_fail(r, NULL, "missing: must be %s", expect);
    } else {
        st = rd_number_item(r, item, lo, hi, flags, expect, out);
    }
    if (!st)
        rd_pop(r, len);
    return st;
}

vbi_status rd_integer(rd *r, const cJSON *obj, const char *key, int required, long lo, long hi,
                      const char *expect, long *out, int *present)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    const size_t len = rd_push(r, key);
    if (present)
        *present = item != NULL;
    if (!item) {
        if (required)
            return rd_fail(r, NULL, "missing: must be %s", expect);
        rd_pop(r, len);
        return VBI_OK;
    }
    if (!cJSON_IsNumber(item) || !isfinite(item->valuedouble) ||
        item->valuedouble != floor(item->valuedouble))
        return rd_fail(r, item, "must be %s", expect);
    if (item->valuedouble < (double)lo || item->valuedouble > (double)hi)
        return rd_fail(r, item, "must be %s", expect);
    *out = (long)item->valuedouble;
    rd_pop(r, len);
    return VBI_OK;
}

vbi_status rd_bool(rd *r, const cJSON *obj, const char *key, int required, int *out,
                   int *present)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    const size_t len = rd_push(r, key);
    if (present)
        *present = item != NULL;
    if (!item) {
        if (required)
            return rd_fail(r, NULL, "missing: must be true or false");
        rd_pop(r, len);
        return VBI_OK;
    }
    if (!cJSON_IsBool(item))
        return rd_fail(r, item, "must be true or false");
    *out = cJSON_IsTrue(item);
    rd_pop(r, len);
    return VBI_OK;
}

vbi_status rd_string(rd *r, const cJSON *obj, const char *key, int required, char *out,
                     size_t size, int *present)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive(obj, key);
    const size_t len = rd_push(r, key);
    if (present)
        *present = item != NULL;
    if (!item) {
        if (required)
            return rd_fail(r, NULL, "missing: must be a string");
        rd_pop(r, len);
        return VBI_OK;
    }
    if (!cJSON_IsString(item))
        return rd_fail(r, item, "must be a string");
    if (strlen(item->valuestring) >= size)
        return rd_fail(r, item, "must be a string of at most %zu characters", size - 1);
    snprintf(out, size, "%s", item->valuestring);
    rd_pop(r, len);
    return VBI_OK;
}

/* ---- road profile files --------------------------------------------------- */

vbi_status io_read_profile_csv(const char *path, const char *shown, double **xo, double **zo,
                               size_t *no, vbi_error *err)
{
    char *text;
    *xo = *zo = NULL;
    *no = 0;
    vbi_status st = io_read_file(path, shown, &text, NULL, err);
    if (st)
        return st;
    st = io_parse_profile_csv(text, shown, xo, zo, no, err);
    vbi_free(text);
    return st;
}

vbi_status io_parse_profile_csv(char *text, const char *shown, double **xo, double **zo,
                                size_t *no, vbi_error *err)
{
    vbi_status st = VBI_OK;
    *xo = *zo = NULL;
    *no = 0;
    size_t cap = 0, n = 0;
    double *x = NULL, *z = NULL;
    int line = 0, header = 0;
    /* Lines split by hand, not with strtok_r, which skips empty lines and
     * so would misnumber every line after a blank one. */
    for (char *ln = text, *next; ln; ln = next) {
        char *nl = strchr(ln, '\n');
        if (nl)
            *nl = '\0';
        next = nl ? nl + 1 : NULL;
        line++;
        size_t L = strlen(ln);
        while (L && (ln[L - 1] == '\r' || ln[L - 1] == ' ' || ln[L - 1] == '\t'))
            ln[--L] = '\0';
        char *p = ln;
        if (line == 1 && !strncmp(p, "\xEF\xBB\xBF", 3))
            p += 3; /* a UTF-8 byte-order mark, as spreadsheets write */
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p || *p == '#')
            continue;
        char shown_line[4 * 40 + 1]; /* the line as messages quote it: 40 bytes, escaped */
        vbi_escape_text(p, strnlen(p, 40), shown_line, sizeof shown_line);
        if (!header) {
            /* "x_m,elevation_m", spacing free */
            char compact[64];
            size_t k = 0;
            for (char *q = p; *q && k < sizeof compact - 1; q++)
                if (*q != ' ' && *q != '\t')
                    compact[k++] = *q;
            compact[k] = '\0';
            if (strcmp(compact, "x_m,elevation_m") != 0) {
                st = vbi_error_set(err, VBI_ECONFIG,
                                   "%s:%d: road profile header must be \"x_m,elevation_m\" (got "
                                   "\"%s\")",
                                   shown, line, shown_line);
                goto fail;
            }
            header = 1;
            continue;
        }
        /* decimal numbers only: strtod would also read "0x1A" or "inf" */
        const char *end;
        const double xv = io_decimal(p, &end);
        const char *q = end;
        while (*q == ' ' || *q == '\t')
            q++;
        if (end == p || *q != ',') {
            st = vbi_error_set(err, VBI_ECONFIG, "%s:%d: expected \"x, elevation\" (got \"%s\")",
                               shown, line, shown_line);
            goto fail;
        }
        q++;
        const double zv = io_decimal(q, &end);
        const char *rest = end;
        while (*rest == ' ' || *rest == '\t')
            rest++;
        if (end == q || *rest || !isfinite(xv) || !isfinite(zv)) {
            st = vbi_error_set(err, VBI_ECONFIG,
                               "%s:%d: expected two finite numbers \"x, elevation\" (got "
                               "\"%s\")",
                               shown, line, shown_line);
            goto fail;
        }
        /* elevations relative to the deck line: metres, not kilometres (a
         * value in mm by mistake would make every tyre leave the road) */
        if (fabs(zv) > 100 || fabs(xv) > 1e6) {
            st = vbi_error_set(err, VBI_ECONFIG,
                               "%s:%d: x must be within 1e6 m and the elevation within 100 m "
                               "(got %.17g, %.17g)",
                               shown, line, xv, zv);
            goto fail;
        }
        if (n > 0 && !(xv > x[n - 1])) {
            st = vbi_error_set(err, VBI_ECONFIG,
                               "%s:%d: x must increase from row to row (got %.17g after %.17g)",
                               shown, line, xv, x[n - 1]);
            goto fail;
        }
        if (n == cap) {
            const size_t nc = cap ? 2 * cap : 1024;
            double *nx = vbi_realloc(x, nc, sizeof *x);
            if (!nx)
                goto nomem;
            x = nx;
            double *nz = vbi_realloc(z, nc, sizeof *z);
            if (!nz)
                goto nomem;
            z = nz;
            cap = nc;
        }
        x[n] = xv;
        z[n] = zv;
        n++;
    }
    if (!header || n < 2) {
        st = vbi_error_set(err, VBI_ECONFIG,
                           "%s: a road profile needs the header \"x_m,elevation_m\" and at least "
                           "two rows",
                           shown);
        goto fail;
    }
    *xo = x;
    *zo = z;
    *no = n;
    return VBI_OK;
nomem:
    st = vbi_error_set(err, VBI_ENOMEM, "%s: out of memory reading the profile", shown);
fail:
    vbi_free(x);
    vbi_free(z);
    return st;
}

uint64_t vbi_doc_fingerprint(const vbi_doc *doc, const char *extra)
{
    cjson_hooks();
    char *text = cJSON_PrintUnformatted(doc->root);
    if (!text)
        return 0;
    uint64_t h = vbi_fnv1a(text, strlen(text), VBI_FNV_OFFSET);
    if (extra)
        h = vbi_fnv1a(extra, strlen(extra), h);
    cJSON_free(text);
    /* A road profile file is named, not included, so its contents go into
     * the fingerprint too: a resumed study must not mix two roads. */
    const cJSON *road = cJSON_GetObjectItemCaseSensitive(doc->root, "road");
    const cJSON *file = cJSON_GetObjectItemCaseSensitive(road, "file");
    if (cJSON_IsString(file)) {
        char dir[DOC_FILE_SIZE], path[DOC_FILE_SIZE], *data = NULL;
        size_t len = 0;
        doc_dir_of(doc, "road.file", dir, sizeof dir);
        io_join_path(dir, file->valuestring, path, sizeof path);
        if (io_read_file(path, path, &data, &len, NULL) == VBI_OK) {
            h = vbi_fnv1a(data, len, h);
            vbi_free(data);
        } else {
            h = vbi_fnv1a("unreadable", 10, h);
        }
    }
    return h ? h : 1;
}

/* ---- the effective configuration as JSON ------------------------------------ */

vbi_status vbi_file_fingerprint(const char *path, uint64_t *hash, vbi_error *err)
{
    char *data = NULL;
    size_t len = 0;
    vbi_status st = io_read_file(path, path, &data, &len, err);
    if (st)
        return st;
    *hash = vbi_fnv1a(data, len, VBI_FNV_OFFSET);
    vbi_free(data);
    return VBI_OK;
}

static void write_file_ref(const vbi_doc *doc, vbi_jw *w, const char *key, const cJSON *file)
{
    char dir[DOC_FILE_SIZE], path[DOC_FILE_SIZE], hex[24];
    doc_dir_of(doc, "road.file", dir, sizeof dir);
    io_join_path(dir, file->valuestring, path, sizeof path);
    uint64_t h;
    if (vbi_file_fingerprint(path, &h, NULL) == VBI_OK)
        snprintf(hex, sizeof hex, "%016llx", (unsigned long long)h);
    else
        snprintf(hex, sizeof hex, "unreadable");
    vbi_jw_object(w, key);
    vbi_jw_string(w, "path", path);
    vbi_jw_string(w, "fnv1a64", hex);
    vbi_jw_end(w);
}

/* `road` is set when v is the root's "road" object, whose "file" is
 * written by reference. */
static void write_json_value(const vbi_doc *doc, vbi_jw *w, const char *key, const cJSON *v,
                             int root, int road)
{
    if (cJSON_IsObject(v)) {
        vbi_jw_object(w, key);
        for (const cJSON *c = v->child; c; c = c->next) {
            if (road && !strcmp(c->string, "file") && cJSON_IsString(c))
                write_file_ref(doc, w, c->string, c);
            else
                write_json_value(doc, w, c->string, c, 0, root && !strcmp(c->string, "road"));
        }
        vbi_jw_end(w);
    } else if (cJSON_IsArray(v)) {
        vbi_jw_array(w, key);
        for (const cJSON *c = v->child; c; c = c->next)
            write_json_value(doc, w, NULL, c, 0, 0);
        vbi_jw_end(w);
    } else if (cJSON_IsString(v)) {
        vbi_jw_string(w, key, v->valuestring);
    } else if (cJSON_IsNumber(v)) {
        vbi_jw_number(w, key, v->valuedouble);
    } else if (cJSON_IsBool(v)) {
        vbi_jw_bool(w, key, cJSON_IsTrue(v));
    } else {
        vbi_jw_null(w, key);
    }
}

void vbi_doc_write_input(const vbi_doc *doc, vbi_jw *w, const char *key)
{
    write_json_value(doc, w, key, doc->root, 1, 0);
}

void vbi_doc_write_provenance(const vbi_doc *doc, vbi_jw *w)
{
    if (doc)
        vbi_doc_write_input(doc, w, "input");
    vbi_jw_string(w, "version", vbi_version());
}
