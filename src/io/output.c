/* JSON and CSV writers, atomic output files. */
#include "vbi/output.h"

#include "io/doc_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void vbi_jw_init(vbi_jw *w, FILE *f)
{
    memset(w, 0, sizeof *w);
    w->f = f;
}

static void put(vbi_jw *w, const char *s)
{
    if (fputs(s, w->f) == EOF)
        w->error = 1;
}

static void put_string(vbi_jw *w, const char *s)
{
    /* RFC 8259 §7: escape the quote, the backslash and control characters. */
    put(w, "\"");
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        char buf[8];
        switch (*p) {
        case '"': put(w, "\\\""); break;
        case '\\': put(w, "\\\\"); break;
        case '\n': put(w, "\\n"); break;
        case '\r': put(w, "\\r"); break;
        case '\t': put(w, "\\t"); break;
        default:
            if (*p < 0x20) {
                snprintf(buf, sizeof buf, "\\u%04x", *p);
                put(w, buf);
            } else {
                buf[0] = (char)*p;
                buf[1] = '\0';
                put(w, buf);
            }
        }
    }
    put(w, "\"");
}

/* Separator, indentation and key before a value. */
static void item(vbi_jw *w, const char *key)
{
    if (w->depth > 0) {
        put(w, w->count[w->depth] ? ",\n" : "\n");
        for (int i = 0; i < w->depth; i++)
            put(w, "  ");
        w->count[w->depth]++;
    }
    if (key) {
        put_string(w, key);
        put(w, ": ");
    }
}

static void open_(vbi_jw *w, const char *key, const char *bracket, char close)
{
    item(w, key);
    put(w, bracket);
    if (w->depth < VBI_JSON_MAX_DEPTH - 1) {
        w->depth++;
        w->count[w->depth] = 0;
        w->close[w->depth] = close;
    } else {
        w->error = 1;
    }
}

void vbi_jw_object(vbi_jw *w, const char *key) { open_(w, key, "{", '}'); }
void vbi_jw_array(vbi_jw *w, const char *key) { open_(w, key, "[", ']'); }

void vbi_jw_end(vbi_jw *w)
{
    if (w->depth <= 0) {
        w->error = 1;
        return;
    }
    const int had = w->count[w->depth];
    const char close[2] = {w->close[w->depth], '\0'};
    w->depth--;
    if (had) {
        put(w, "\n");
        for (int i = 0; i < w->depth; i++)
            put(w, "  ");
    }
    put(w, close);
}

static void number_text(double v, char *buf, size_t size)
{
    if (!isfinite(v))
        snprintf(buf, size, "null");
    else /* round-trips exactly, in the fewest digits */
        io_number_text(v, buf, size);
}

void vbi_jw_number(vbi_jw *w, const char *key, double v)
{
    char buf[32];
    number_text(v, buf, sizeof buf);
    item(w, key);
    put(w, buf);
}

void vbi_jw_int(vbi_jw *w, const char *key, long v)
{
    char buf[32];
    snprintf(buf, sizeof buf, "%ld", v);
    item(w, key);
    put(w, buf);
}

void vbi_jw_bool(vbi_jw *w, const char *key, int v)
{
    item(w, key);
    put(w, v ? "true" : "false");
}

void vbi_jw_string(vbi_jw *w, const char *key, const char *s)
{
    item(w, key);
    put_string(w, s);
}

void vbi_jw_null(vbi_jw *w, const char *key)
{
    item(w, key);
    put(w, "null");
}

void vbi_jw_numbers(vbi_jw *w, const char *key, const double *v, long n)
{
    /* short numeric arrays on one line */
    item(w, key);
    put(w, "[");
    for (long i = 0; i < n; i++) {
        char buf[32];
        number_text(v[i], buf, sizeof buf);
        if (i)
            put(w, ", ");
        put(w, buf);
    }
    put(w, "]");
}

vbi_status vbi_jw_finish(vbi_jw *w, vbi_error *err)
{
    put(w, "\n");
    if (fflush(w->f) != 0 || ferror(w->f))
        w->error = 1;
    if (w->error)
        return vbi_error_set(err, VBI_EIO, "writing the JSON output failed (%s)",
                             strerror(errno));
    return VBI_OK;
}

void vbi_history_write_csv(FILE *f, const vbi_history *h)
{
    for (int c = 0; c < h->n_cols; c++)
        fprintf(f, "%s%s", c ? "," : "", h->names[c]);
    fputc('\n', f);
    for (long r = 0; r < h->n_rows; r++) {
        const double *row = h->data + (size_t)r * (size_t)h->n_cols;
        for (int c = 0; c < h->n_cols; c++)
            fprintf(f, "%s%.17g", c ? "," : "", row[c]);
        fputc('\n', f);
    }
}

vbi_status vbi_output_dir(const char *dir, vbi_error *err)
{
    struct stat sb;
    if (stat(dir, &sb) == 0) {
        if (S_ISDIR(sb.st_mode))
            return VBI_OK;
        /* the user named a file where a directory belongs: bad input */
        return vbi_error_set(err, VBI_ECONFIG, "%s: exists and is not a directory", dir);
    }
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return vbi_error_set(err, VBI_EIO, "%s: cannot create the output directory (%s)", dir,
                             strerror(errno));
    return VBI_OK;
}

vbi_status vbi_outfile_open(vbi_outfile *o, const char *dir, const char *name, vbi_error *err)
{
    memset(o, 0, sizeof *o);
    vbi_status st = vbi_output_dir(dir, err);
    if (st)
        return st;
    if ((size_t)snprintf(o->path, sizeof o->path, "%s/%s", dir, name) >= sizeof o->path ||
        (size_t)snprintf(o->tmp, sizeof o->tmp, "%s/.%s.tmp%ld", dir, name, (long)getpid()) >=
            sizeof o->tmp)
        return vbi_error_set(err, VBI_EIO, "%s: output path too long", dir);
    o->f = fopen(o->tmp, "w");
    if (!o->f)
        return vbi_error_set(err, VBI_EIO, "%s: cannot write (%s)", o->tmp, strerror(errno));
    return VBI_OK;
}

vbi_status vbi_outfile_commit(vbi_outfile *o, vbi_error *err)
{
    int bad = ferror(o->f) != 0;
    /* the data on disk before the name: after a power cut the final name
     * holds the whole file or the previous one, never an empty file */
    bad |= fflush(o->f) != 0;
    bad |= fsync(fileno(o->f)) != 0;
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (bad) {
        const int e = errno;
        remove(o->tmp);
        return vbi_error_set(err, VBI_EIO, "%s: writing failed (%s)", o->path, strerror(e));
    }
    if (rename(o->tmp, o->path) != 0) {
        const int e = errno;
        remove(o->tmp);
        return vbi_error_set(err, VBI_EIO, "%s: cannot move into place (%s)", o->path,
                             strerror(e));
    }
    return VBI_OK;
}

vbi_status vbi_outfile_remove(const char *dir, const char *name, vbi_error *err)
{
    char path[1024];
    if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, name) >= sizeof path)
        return vbi_error_set(err, VBI_EIO, "%s: output path too long", dir);
    if (remove(path) != 0 && errno != ENOENT)
        return vbi_error_set(err, VBI_EIO, "%s: cannot remove a stale output (%s)", path,
                             strerror(errno));
    return VBI_OK;
}

void vbi_outfile_abort(vbi_outfile *o)
{
    if (o->f) {
        fclose(o->f);
        o->f = NULL;
        remove(o->tmp);
    }
}

/* The run document: the walk of vbi_results_visit written as JSON. */
typedef struct json_walk {
    vbi_jw *w;
    const char *top_key; /* the key of the document's own object */
    int opened;
    int fields_only;     /* the top object is the caller's             */
    int depth;
} json_walk;

static void j_open(void *user, const char *key, int is_array, int hidden)
{
    (void)hidden; /* skip_hidden: never shown one */
    json_walk *j = user;
    j->depth++;
    if (!j->opened++) {
        if (j->fields_only)
            return;
        key = j->top_key;
    }
    if (is_array)
        vbi_jw_array(j->w, key);
    else
        vbi_jw_object(j->w, key);
}

static void j_close(void *user)
{
    json_walk *j = user;
    if (--j->depth > 0 || !j->fields_only)
        vbi_jw_end(j->w);
}

static void j_numbers(void *user, const char *key, const double *v, int n, const char *unit,
                      int is_integer, int is_array)
{
    (void)unit;
    vbi_jw *w = ((json_walk *)user)->w;
    if (!is_array) {
        if (is_integer)
            vbi_jw_int(w, key, (long)v[0]);
        else
            vbi_jw_number(w, key, v[0]);
    } else if (is_integer) {
        vbi_jw_array(w, key);
        for (int i = 0; i < n; i++)
            vbi_jw_int(w, NULL, (long)v[i]);
        vbi_jw_end(w);
    } else {
        vbi_jw_numbers(w, key, v, n);
    }
}

static void j_text(void *user, const char *key, const char *s)
{
    vbi_jw_string(((json_walk *)user)->w, key, s);
}

static void j_boolean(void *user, const char *key, int b)
{
    vbi_jw_bool(((json_walk *)user)->w, key, b);
}

void vbi_results_write_json(vbi_jw *w, const char *key, const vbi_results *r)
{
    json_walk j = {w, key, 0, 0, 0};
    vbi_results_visitor v = {j_open, j_close, j_numbers, j_text, j_boolean, &j, 1};
    vbi_results_visit(r, &v);
}

void vbi_results_write_json_fields(vbi_jw *w, const vbi_results *r)
{
    /* the fields into the caller's open object: the walk's own top object
     * is not written */
    json_walk j = {w, NULL, 0, 1, 0};
    vbi_results_visitor v = {j_open, j_close, j_numbers, j_text, j_boolean, &j, 1};
    vbi_results_visit(r, &v);
}
