/* Results: ownership, and access by name through the run document's walk
 * (quantities.c): a result name is the dotted path of a number in it. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "post/quantities.h"
#include "vbi/recorder.h"

void vbi_results_free(vbi_results *r)
{
    if (!r)
        return;
    vbi_free(r->static_axle_load);
    vbi_free(r->contact_force_max);
    vbi_free(r->contact_force_min);
    vbi_free(r->loss_steps);
    vbi_free(r->contact_force_max_bridge);
    r->static_axle_load = r->contact_force_max = r->contact_force_min = NULL;
    r->contact_force_max_bridge = NULL;
    r->loss_steps = NULL;
    vbi_free(r->history.names);
    vbi_free(r->history.data);
    r->history.names = NULL;
    r->history.data = NULL;
    r->history.n_rows = 0;
    r->history.n_cols = 0;
}

vbi_status vbi_results_alloc_axles(vbi_results *r, int n_axles, vbi_error *err)
{
    const size_t n = (size_t)(n_axles > 0 ? n_axles : 1);
    r->static_axle_load = vbi_calloc(n, sizeof(double));
    r->contact_force_max = vbi_calloc(n, sizeof(double));
    r->contact_force_min = vbi_calloc(n, sizeof(double));
    r->contact_force_max_bridge = vbi_calloc(n, sizeof(double));
    r->loss_steps = vbi_calloc(n, sizeof(long));
    if (!r->static_axle_load || !r->contact_force_max || !r->contact_force_min ||
        !r->contact_force_max_bridge || !r->loss_steps)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the results");
    r->n_axles = n_axles;
    return VBI_OK;
}

void vbi_results_warn(vbi_results *r, const char *fmt, ...)
{
    if (r->n_warnings >= VBI_MAX_WARNINGS)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->warnings[r->n_warnings++], VBI_WARNING_SIZE, fmt, ap);
    va_end(ap);
}

/* ---- paths of the walk ------------------------------------------------------------ */

#define PATH_SIZE 512 /* the document's longest path is under 64 characters */
#define PATH_DEPTH 16

typedef struct walker {
    char path[PATH_SIZE];
    size_t len[PATH_DEPTH];  /* path length at each open level             */
    int is_array[PATH_DEPTH];
    int index[PATH_DEPTH];   /* next element index inside an array          */
    int depth;
    int as_pattern;          /* indices written as "N"                      */
    /* lookup */
    const char *target;      /* a name, or a pattern ("N" matches an index) */
    int found;
    int skip;                /* > 0: inside a node (open at depth skip - 1)
                                whose path cannot begin target: no paths built */
    double value;
    const char *unit;
    /* listing */
    char *list;
    size_t size;
} walker;

/* Append the component of an item (its key, or its index in an array) to
 * the path; return the length to restore. */
static size_t push(walker *w, const char *key)
{
    const size_t at = strlen(w->path);
    char comp[24];
    if (w->depth > 0 && w->is_array[w->depth - 1]) {
        if (w->as_pattern)
            snprintf(comp, sizeof comp, "N");
        else
            snprintf(comp, sizeof comp, "%d", w->index[w->depth - 1]);
        w->index[w->depth - 1]++;
        key = comp;
    }
    if (w->skip || w->found)
        return at; /* a lookup with nothing left to compare */
    if (key)
        snprintf(w->path + at, PATH_SIZE - at, "%s%s", at ? "." : "", key);
    return at;
}

static int may_hold(const struct walker *w, const char *path);

static void w_open(void *user, const char *key, int is_array, int hidden)
{
    (void)hidden;
    walker *w = user;
    const size_t at = w->depth > 0 ? push(w, key) : 0;
    if (w->depth < PATH_DEPTH) {
        w->len[w->depth] = at;
        w->is_array[w->depth] = is_array;
        w->index[w->depth] = 0;
    }
    if (w->depth > 0 && !w->skip && !w->found && !may_hold(w, w->path))
        w->skip = w->depth + 1; /* none of this node's names is the target */
    w->depth++;
}

static void w_close(void *user)
{
    walker *w = user;
    w->depth--;
    if (w->skip && w->depth < w->skip)
        w->skip = 0; /* out of the skipped node */
    if (w->depth >= 0 && w->depth < PATH_DEPTH)
        w->path[w->len[w->depth]] = '\0';
}

/* Whether name matches pattern component by component, a pattern's "N"
 * standing for an index (decimal digits, no leading zero). */
static int matches_to(const char *name, const char *pattern, int prefix)
{
    int start = 1; /* at the start of a component */
    while (*name && *pattern) {
        if (start && pattern[0] == 'N' && (pattern[1] == '.' || !pattern[1])) {
            if (!(*name >= '0' && *name <= '9') ||
                (name[0] == '0' && name[1] >= '0' && name[1] <= '9'))
                return 0;
            int digits = 0;
            while (*name >= '0' && *name <= '9')
                name++, digits++;
            if (digits > 9)
                return 0;
            pattern++;
            start = 0;
            continue;
        }
        start = *pattern == '.';
        if (*name++ != *pattern++)
            return 0;
    }
    return prefix ? !*pattern && *name == '.' : !*name && !*pattern;
}

static int matches(const char *name, const char *pattern) { return matches_to(name, pattern, 0); }

/* Whether a lookup's target can lie under path (a node's name, a pattern
 * with as_pattern): path and a '.' begin it. A listing needs every node. */
static int may_hold(const walker *w, const char *path)
{
    if (w->list)
        return 1;
    if (w->as_pattern)
        return matches_to(w->target, path, 1);
    const size_t n = strlen(path);
    return !strncmp(w->target, path, n) && w->target[n] == '.';
}

static void leaf(walker *w, const char *path, double v, const char *unit)
{
    if (w->list) {
        const size_t n = strlen(w->list);
        snprintf(w->list + n, w->size - n, "%s%s", n ? ", " : "", path);
        return;
    }
    if (!w->found && (w->as_pattern ? matches(w->target, path) : !strcmp(w->target, path))) {
        w->found = 1;
        w->value = v;
        w->unit = unit;
    }
}

static void w_numbers(void *user, const char *key, const double *v, int n, const char *unit,
                      int is_integer, int is_array)
{
    (void)is_integer;
    walker *w = user;
    const size_t at = push(w, key);
    if (w->skip || w->found) {
        /* nothing here can be the target */
    } else if (!is_array) {
        leaf(w, w->path, v[0], unit);
    } else if (may_hold(w, w->path)) {
        char p[PATH_SIZE + 16];
        for (int i = 0; i < n; i++) {
            if (w->as_pattern)
                snprintf(p, sizeof p, "%s.N", w->path);
            else
                snprintf(p, sizeof p, "%s.%d", w->path, i);
            leaf(w, p, v[i], unit);
            if (w->as_pattern)
                break; /* one pattern for the whole array */
        }
    }
    w->path[at] = '\0';
}

static void w_text(void *user, const char *key, const char *s)
{
    (void)s;
    walker *w = user;
    const size_t at = push(w, key);
    w->path[at] = '\0';
}

static void w_boolean(void *user, const char *key, int b)
{
    (void)b;
    walker *w = user;
    const size_t at = push(w, key);
    w->path[at] = '\0';
}

static void walk(const vbi_results *r, walker *w)
{
    vbi_results_visitor v = {w_open, w_close, w_numbers, w_text, w_boolean, w, 0};
    vbi_results_visit(r, &v);
}

/* A results shaped like every run: one element in every array (a section
 * and fatigue, so that nothing is hidden), for a pattern walk that shows
 * each name once. Static: the name checks never allocate. */
static double pattern_axle[1]; /* never written */
static long pattern_loss[1];
static const vbi_results PATTERN_SHAPE = {.n_bridge_freq = 1,
                                          .n_vehicle_freq = 1,
                                          .n_axles = 1,
                                          .static_axle_load = pattern_axle,
                                          .contact_force_max = pattern_axle,
                                          .contact_force_min = pattern_axle,
                                          .contact_force_max_bridge = pattern_axle,
                                          .loss_steps = pattern_loss,
                                          .n_points = 1,
                                          .has_fatigue = 1};

static const post_scalar *find_scalar(const char *name)
{
    for (int i = 0; i < post_n_scalars; i++)
        if (!strcmp(post_scalars[i].name, name))
            return &post_scalars[i];
    return NULL;
}

/* The unit suffix of a known name, or NULL. */
static const char *name_unit(const char *name)
{
    const post_scalar *q = find_scalar(name);
    if (q)
        return q->unit;
    walker w;
    memset(&w, 0, sizeof w);
    w.as_pattern = 1;
    w.target = name;
    walk(&PATTERN_SHAPE, &w);
    return w.found ? w.unit : NULL;
}

int vbi_results_name_known(const char *name) { return name_unit(name) != NULL; }

/* "_hz" for "bridge.frequencies_hz.0": the last component that is no index
 * ends in the suffix already. */
static int ends_in_unit(const char *name, const char *suffix)
{
    const size_t ls = strlen(suffix);
    size_t end = strlen(name);
    for (;;) {
        size_t start = end;
        while (start > 0 && name[start - 1] != '.')
            start--;
        int digits = start < end;
        for (size_t i = start; i < end; i++)
            digits &= name[i] >= '0' && name[i] <= '9';
        if (!digits || start == 0)
            return end - start >= ls && !strncmp(name + end - ls, suffix, ls);
        end = start - 1;
    }
}

const char *vbi_results_unit_suffix(const char *name)
{
    const char *u = name_unit(name);
    if (!u || !*u || ends_in_unit(name, u))
        return "";
    return u;
}

const char *vbi_results_unit(const char *name)
{
    static const char *const map[][2] = {
        {"_m", "m"},     {"_Nm", "N m"}, {"_N", "N"},    {"_Pa", "Pa"},    {"_m_s2", "m/s²"},
        {"_m_s", "m/s"}, {"_s", "s"},    {"_hz", "Hz"},  {"_kmh", "km/h"}, {"", "—"}};
    const char *u = name_unit(name);
    if (!u)
        return NULL;
    for (size_t i = 0; i < sizeof map / sizeof *map; i++)
        if (!strcmp(map[i][0], u))
            return map[i][1];
    return NULL;
}

void vbi_results_names(char *buf, size_t size)
{
    buf[0] = '\0';
    walker w;
    memset(&w, 0, sizeof w);
    w.as_pattern = 1;
    w.list = buf;
    w.size = size;
    walk(&PATTERN_SHAPE, &w);
    for (int i = 0; i < post_n_scalars; i++) {
        const size_t n = strlen(buf);
        snprintf(buf + n, size - n, ", %s", post_scalars[i].name);
    }
}

/* Look the name up in r: 1 found (value in *value), 0 not. */
static int lookup(const vbi_results *r, const char *name, double *value)
{
    walker w;
    memset(&w, 0, sizeof w);
    w.target = name;
    walk(r, &w);
    if (w.found)
        *value = w.value;
    return w.found;
}

vbi_status vbi_results_value(const vbi_results *r, const char *name, double *value,
                             vbi_error *err)
{
    const post_scalar *q = find_scalar(name);
    if (q) {
        *value = q->get(r);
        return VBI_OK;
    }
    if (lookup(r, name, value))
        return VBI_OK;
    if (!vbi_results_name_known(name))
        return vbi_error_set(err, VBI_EINVAL, "%s: unknown result name", name);
    return vbi_error_set(err, VBI_ECONFIG,
                         "%s: not in this run's results (%d output point%s, %d axle%s)", name,
                         r->n_points, r->n_points == 1 ? "" : "s", r->n_axles,
                         r->n_axles == 1 ? "" : "s");
}

vbi_status vbi_results_name_check(const char *name, const vbi_case *c, vbi_error *err)
{
    if (!vbi_results_name_known(name))
        return vbi_error_set(err, VBI_ECONFIG, "%s: unknown result name", name);
    if (find_scalar(name))
        return VBI_OK;
    /* the shape of c's runs: its points and axles; the frequency lists as
     * long as any run's */
    int n_axles = 0;
    for (int i = 0; i < c->n_vehicles; i++)
        n_axles += c->vehicles[i].n_axles;
    vbi_results *shape = vbi_malloc(1, sizeof *shape);
    double *axle = vbi_calloc((size_t)(n_axles > 0 ? n_axles : 1), sizeof *axle);
    long *loss = vbi_calloc((size_t)(n_axles > 0 ? n_axles : 1), sizeof *loss);
    if (!shape || !axle || !loss) {
        vbi_free(shape);
        vbi_free(axle);
        vbi_free(loss);
        return vbi_error_set(err, VBI_ENOMEM, "out of memory");
    }
    *shape = PATTERN_SHAPE;
    shape->n_points = c->analysis.n_points;
    shape->n_axles = n_axles;
    shape->static_axle_load = shape->contact_force_max = shape->contact_force_min =
        shape->contact_force_max_bridge = axle;
    shape->loss_steps = loss;
    shape->n_bridge_freq = (int)(sizeof shape->bridge_freq_hz / sizeof *shape->bridge_freq_hz);
    shape->n_vehicle_freq =
        (int)(sizeof shape->vehicle_freq_hz / sizeof *shape->vehicle_freq_hz);
    double v;
    const int found = lookup(shape, name, &v);
    vbi_status st = VBI_OK;
    if (!found)
        st = vbi_error_set(err, VBI_ECONFIG,
                           "%s: not a result of this case (%d output point%s, %d axle%s)", name,
                           shape->n_points, shape->n_points == 1 ? "" : "s", shape->n_axles,
                           shape->n_axles == 1 ? "" : "s");
    vbi_free(shape);
    vbi_free(axle);
    vbi_free(loss);
    return st;
}
