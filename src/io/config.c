/* The configuration schema of SPEC §4: JSON document -> validated vbi_case. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "io/doc_internal.h"
#include "io/schema.h"
#include "vbi/road.h"

#define INF HUGE_VAL
#define R(x)                   \
    do {                       \
        vbi_status st_ = (x);  \
        if (st_)               \
            return st_;        \
    } while (0)

static const double KMH = 1.0 / 3.6; /* m/s per km/h */

/* ---- the schema's keys ------------------------------------------------------ */

/* Every key each reader accepts (rd_object refuses the rest). They are also
 * the list vbi_config_key_paths gives, which docs/config.md is checked
 * against, so the reference and the readers cannot drift apart. */
static const char *const top_keys[] = {"description", "bridge",  "vehicle", "vehicles",
                                       "road",        "analysis", "output", "study",
                                       "sobol",       "fatigue", "codes",   NULL};
static const char *const bridge_keys[] = {"description", "spans", "elements_per_span", "EI", "E",
                                          "I", "mass_per_length", "damping", "supports",
                                          "section", "segments", NULL};
static const char *const segment_keys[] = {"from", "to", "EI_factor", "mass_factor", NULL};
static const char *const damping_keys[] = {"ratio", "modes", NULL};
static const char *const support_keys[] = {"type", "k_vertical", "k_rotation", NULL};
static const char *const section_keys[] = {"I", "z_top", "z_bottom", NULL};
static const char *const vehicle_keys[] = {"description", "name", "bodies", "axles", "links",
                                           "axle_load_kN", "start", "speed", "speed_kmh", "direction",
                                           "acceleration", "speed_profile", NULL};
static const char *const speed_point_keys[] = {"x", "speed_kmh", NULL};
static const char *const body_keys[] = {"name", "mass", "pitch_inertia", "x", "height", NULL};
static const char *const axle_keys[] = {"x", "mass", "load", "tyre_k", "tyre_c", "suspension",
                                        NULL};
static const char *const susp_keys[] = {"body", "k", "c", NULL};
static const char *const link_keys[] = {"bodies", "x", "k", "c", NULL};
static const char *const road_keys[] = {"description", "class", "Gd_n0", "gd_n0_random",
                                        "waviness", "band", "seed", "moving_average",
                                        "features", "file", "spacing", "approach_length", NULL};
static const char *const feat_keys[] = {"type", "x", "length", "height", NULL};
static const char *const analysis_keys[] = {"speed_kmh", "speed", "dt", "solver", "modes",
                                            "static_correction", "contact", "free_vibration",
                                            "daf_point", NULL};
static const char *const output_keys[] = {"points", "histories", NULL};
static const char *const fatigue_keys[] = {"detail_category", "gamma_Mf", NULL};
static const char *const codes_keys[] = {"joint_distance", NULL};
static const char *const study_keys[] = {"grid", "realizations", "outputs", NULL};
static const char *const axis_keys[] = {"from", "to", "step", NULL};
static const char *const sobol_keys[] = {"parameters", "base_samples", "seed", "bootstrap",
                                         "outputs", NULL};
static const char *const param_keys[] = {"path", "min", "max", "scale", NULL};

/* Where each table applies, as a key path ("[]": every array element, "*":
 * any grid path). */
static const struct {
    const char *prefix;
    const char *const *keys;
} key_tables[] = {
    {"", top_keys},
    {"bridge", bridge_keys},
    {"bridge.damping", damping_keys},
    {"bridge.supports[]", support_keys},
    {"bridge.section", section_keys},
    {"bridge.segments[]", segment_keys},
    {"vehicle", vehicle_keys},
    {"vehicle.bodies[]", body_keys},
    {"vehicle.axles[]", axle_keys},
    {"vehicle.axles[].suspension", susp_keys},
    {"vehicle.links[]", link_keys},
    {"vehicle.speed_profile[]", speed_point_keys},
    {"road", road_keys},
    {"road.features[]", feat_keys},
    {"analysis", analysis_keys},
    {"output", output_keys},
    {"fatigue", fatigue_keys},
    {"codes", codes_keys},
    {"study", study_keys},
    {"study.grid.*", axis_keys},
    {"sobol", sobol_keys},
    {"sobol.parameters[]", param_keys},
};

int vbi_config_key_paths(char (*paths)[VBI_PATH_SIZE], int max)
{
    int n = 0;
    for (size_t t = 0; t < sizeof key_tables / sizeof *key_tables; t++)
        for (const char *const *k = key_tables[t].keys; *k; k++, n++)
            if (paths && n < max)
                snprintf(paths[n], VBI_PATH_SIZE, "%s%s%s", key_tables[t].prefix,
                         key_tables[t].prefix[0] ? "." : "", *k);
    return n;
}

/* ---- bridge --------------------------------------------------------------- */

/* Enumerated values are matched exactly (case-sensitive); one that is none of
 * `values` (NULL-ended) fails with `expect` and, when one is near, "did you
 * mean" it: the same value in other case, or for values of three or more
 * characters one within an edit distance of a third of its length (a single
 * wrong letter such as road.class "Q" has no likely meaning). */
static vbi_status enum_fail(rd *r, const cJSON *got, const char *const *values,
                            const char *expect)
{
    const char *best = NULL;
    if (cJSON_IsString(got)) {
        const char *g = got->valuestring;
        const size_t n = strlen(g);
        int bd = 99;
        for (const char *const *v = values; *v; v++) {
            int other_case = strlen(*v) == n;
            for (size_t i = 0; other_case && i < n; i++)
                other_case = tolower((unsigned char)g[i]) == tolower((unsigned char)(*v)[i]);
            const int d = other_case ? 0 : vbi_edit_distance(g, *v);
            const int limit = other_case ? 0 : n >= 3 ? (int)(n / 3 > 1 ? n / 3 : 1) : -1;
            if (d <= limit && d < bd) {
                bd = d;
                best = *v;
            }
        }
    }
    if (best)
        return rd_fail(r, got, "%s; did you mean \"%s\"?", expect, best);
    return rd_fail(r, got, "%s", expect);
}

/* "description" is free text, of any length, but text. */
static vbi_status read_description(rd *r, const cJSON *obj)
{
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(obj, "description");
    if (d && !cJSON_IsString(d)) {
        rd_push(r, "description");
        return rd_fail(r, d, "must be a string (free text)");
    }
    return VBI_OK;
}

/* A number against its field's range (src/io/schema.h), as rd_number and
 * rd_integer check it. */
static vbi_status rd_field(rd *r, const cJSON *obj, const char *key, int required,
                           io_field_id id, double *out, int *present)
{
    const io_field *f = &io_fields[id];
    if (!f->integer)
        return rd_number(r, obj, key, required, f->lo, f->hi, f->flags, f->expect, out,
                         present);
    long v = 0;
    int has = 0;
    R(rd_integer(r, obj, key, required, (long)f->lo, (long)f->hi, f->expect, &v, &has));
    if (has)
        *out = (double)v;
    if (present)
        *present = has;
    return VBI_OK;
}

static vbi_status rd_field_item(rd *r, const cJSON *item, io_field_id id, double *out)
{
    const io_field *f = &io_fields[id];
    return rd_number_item(r, item, f->lo, f->hi, f->flags, f->expect, out);
}

/* A number or an array of one number per span. */
static vbi_status per_span(rd *r, const cJSON *obj, const char *key, int n_spans,
                           io_field_id id, double *out, int *present)
{
    const double lo = io_fields[id].lo, hi = io_fields[id].hi;
    const char *expect = io_fields[id].expect;
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(obj, key);
    *present = it != NULL;
    if (!it)
        return VBI_OK;
    const size_t len = rd_push(r, key);
    if (cJSON_IsArray(it)) {
        if (cJSON_GetArraySize(it) != n_spans)
            return rd_fail(r, it, "must be %s, or an array of one per span (%d)", expect,
                           n_spans);
        int i = 0;
        for (const cJSON *e = it->child; e; e = e->next, i++) {
            const size_t l2 = rd_push_index(r, i);
            R(rd_number_item(r, e, lo, hi, 0, expect, &out[i]));
            rd_pop(r, l2);
        }
    } else {
        double v;
        R(rd_number_item(r, it, lo, hi, 0, expect, &v));
        for (int i = 0; i < n_spans; i++)
            out[i] = v;
    }
    rd_pop(r, len);
    return VBI_OK;
}

static vbi_status read_support(rd *r, const cJSON *it, vbi_support *s)
{
    memset(s, 0, sizeof *s);
    char type[16];
    if (cJSON_IsString(it)) {
        snprintf(type, sizeof type, "%.15s", it->valuestring);
    } else {
        R(rd_object(r, it, support_keys));
        R(rd_string(r, it, "type", RD_REQUIRED, type, sizeof type, NULL));
    }
    if (!strcmp(type, "pinned"))
        s->type = VBI_SUPPORT_PINNED;
    else if (!strcmp(type, "fixed"))
        s->type = VBI_SUPPORT_FIXED;
    else if (!strcmp(type, "free"))
        s->type = VBI_SUPPORT_FREE;
    else if (!strcmp(type, "spring"))
        s->type = VBI_SUPPORT_SPRING;
    else {
        static const char *const types[] = {"pinned", "fixed", "spring", "free", NULL};
        return enum_fail(r, cJSON_IsString(it) ? it : cJSON_GetObjectItemCaseSensitive(it, "type"),
                         types, "must be \"pinned\", \"fixed\", \"spring\" or \"free\"");
    }
    if (s->type == VBI_SUPPORT_SPRING) {
        if (cJSON_IsString(it))
            return rd_fail(r, it, "a spring support needs an object with k_vertical (N/m) "
                                  "and/or k_rotation (N m/rad)");
        int p1, p2;
        R(rd_field(r, it, "k_vertical", RD_OPTIONAL, F_K_VERTICAL, &s->k_vertical, &p1));
        R(rd_field(r, it, "k_rotation", RD_OPTIONAL, F_K_ROTATION, &s->k_rotation, &p2));
        if (!p1 && !p2)
            return rd_fail(r, NULL, "a spring support needs k_vertical (N/m) and/or k_rotation "
                                    "(N m/rad)");
    } else if (!cJSON_IsString(it) && (cJSON_GetObjectItemCaseSensitive(it, "k_vertical") ||
                                       cJSON_GetObjectItemCaseSensitive(it, "k_rotation"))) {
        return rd_fail(r, NULL, "k_vertical and k_rotation belong to \"type\": \"spring\"");
    }
    return VBI_OK;
}

/* bridge.spans and bridge.elements_per_span */
static vbi_status read_spans(rd *r, const cJSON *b, vbi_bridge_params *p)
{
    const cJSON *spans = cJSON_GetObjectItemCaseSensitive(b, "spans");
    size_t len = rd_push(r, "spans");
    if (!spans)
        return rd_fail(r, NULL, "missing: must be an array of span lengths in m");
    if (!cJSON_IsArray(spans) || cJSON_GetArraySize(spans) < 1 ||
        cJSON_GetArraySize(spans) > VBI_MAX_SPANS)
        return rd_fail(r, spans, "must be an array of 1 to %d span lengths in m", VBI_MAX_SPANS);
    int i = 0;
    for (const cJSON *e = spans->child; e; e = e->next, i++) {
        const size_t l2 = rd_push_index(r, i);
        R(rd_field_item(r, e, F_SPAN,
                         &p->span_length[i]));
        rd_pop(r, l2);
    }
    p->n_spans = i;
    rd_pop(r, len);

    double nel_read = 40;
    R(rd_field(r, b, "elements_per_span", RD_OPTIONAL, F_ELEMENTS, &nel_read, NULL));
    const long nel = (long)nel_read;
    if (nel * p->n_spans > VBI_MAX_ELEMENTS) {
        len = rd_push(r, "elements_per_span");
        return rd_fail(r, cJSON_GetObjectItemCaseSensitive(b, "elements_per_span"),
                       "%d spans of this many elements exceed the limit of %d elements",
                       p->n_spans, VBI_MAX_ELEMENTS);
    }
    p->elements_per_span = (int)nel;
    return VBI_OK;
}

/* bridge.EI (or E and I) and bridge.mass_per_length */
static vbi_status read_stiffness(rd *r, const cJSON *b, vbi_bridge_params *p,
                                 vbi_case_given *g)
{
    size_t len;
    int i;
    int has_EI, has_E, has_I, has_m;
    /* E and I are kept (g) so that a study varying one derives EI again */
    double *E = g->E_span, *I = g->I_span;
    R(per_span(r, b, "EI", p->n_spans, F_EI, p->EI, &has_EI));
    R(per_span(r, b, "E", p->n_spans, F_E, E, &has_E));
    R(per_span(r, b, "I", p->n_spans, F_I, I, &has_I));
    if (has_EI && (has_E || has_I)) {
        len = rd_push(r, "EI");
        return rd_fail(r, NULL, "give either EI or E and I, not both");
    }
    if (!has_EI) {
        if (!has_E || !has_I) {
            len = rd_push(r, has_E ? "I" : has_I ? "E" : "EI");
            return rd_fail(r, NULL, "missing: give EI (N m^2), or E (Pa) and I (m^4)");
        }
        for (i = 0; i < p->n_spans; i++)
            p->EI[i] = E[i] * I[i];
        g->E_given = g->I_given = 1;
    }
    R(per_span(r, b, "mass_per_length", p->n_spans, F_MASS_PER_LENGTH, p->mass_per_length,
               &has_m));
    if (!has_m) {
        rd_push(r, "mass_per_length");
        return rd_fail(r, NULL, "missing: must be a positive mass per length in kg/m");
    }
    (void)len;
    return VBI_OK;
}

/* bridge.damping */
static vbi_status read_damping(rd *r, const cJSON *d, vbi_bridge_params *p)
{
    int i;
    const size_t len = rd_push(r, "damping");
    R(rd_object(r, d, damping_keys));
    const cJSON *ratio = cJSON_GetObjectItemCaseSensitive(d, "ratio");
    size_t l2 = rd_push(r, "ratio");
    if (!ratio)
        return rd_fail(r, NULL, "missing: must be a damping ratio in [0, 1) or two of them");
    if (cJSON_IsArray(ratio)) {
        if (cJSON_GetArraySize(ratio) != 2)
            return rd_fail(r, ratio, "must be a ratio or an array of two (one per mode)");
        for (i = 0; i < 2; i++) {
            const size_t l3 = rd_push_index(r, i);
            R(rd_field_item(r, cJSON_GetArrayItem(ratio, i), F_DAMPING_RATIO, &p->damping_ratio[i]));
            rd_pop(r, l3);
        }
    } else {
        R(rd_field_item(r, ratio, F_DAMPING_RATIO,
                         &p->damping_ratio[0]));
        p->damping_ratio[1] = p->damping_ratio[0];
    }
    rd_pop(r, l2);
    const cJSON *modes = cJSON_GetObjectItemCaseSensitive(d, "modes");
    if (modes) {
        l2 = rd_push(r, "modes");
        if (!cJSON_IsArray(modes) || cJSON_GetArraySize(modes) != 2)
            return rd_fail(r, modes, "must be two mode numbers, e.g. [1, 2]");
        for (i = 0; i < 2; i++) {
            const cJSON *m = cJSON_GetArrayItem(modes, i);
            const size_t l3 = rd_push_index(r, i);
            if (!cJSON_IsNumber(m) || m->valuedouble != floor(m->valuedouble) ||
                m->valuedouble < 1 || m->valuedouble > 1000)
                return rd_fail(r, m, "must be a mode number from 1 to 1000");
            p->damping_modes[i] = (int)m->valuedouble;
            rd_pop(r, l3);
        }
        if (p->damping_modes[0] == p->damping_modes[1])
            return rd_fail(r, modes, "the two calibration modes must differ");
        rd_pop(r, l2);
    }
    rd_pop(r, len);
    return VBI_OK;
}

/* bridge.supports and bridge.section */
static vbi_status read_supports_section(rd *r, const cJSON *b, vbi_bridge_params *p)
{
    size_t len;
    int i;
    const cJSON *sup = cJSON_GetObjectItemCaseSensitive(b, "supports");
    if (sup) {
        len = rd_push(r, "supports");
        if (!cJSON_IsArray(sup) || cJSON_GetArraySize(sup) != p->n_spans + 1)
            return rd_fail(r, sup, "must list one support per span end (%d)", p->n_spans + 1);
        i = 0;
        for (const cJSON *e = sup->child; e; e = e->next, i++) {
            const size_t l2 = rd_push_index(r, i);
            R(read_support(r, e, &p->supports[i]));
            rd_pop(r, l2);
        }
        rd_pop(r, len);
    }

    const cJSON *sec = cJSON_GetObjectItemCaseSensitive(b, "section");
    if (sec) {
        len = rd_push(r, "section");
        R(rd_object(r, sec, section_keys));
        R(rd_field(r, sec, "I", RD_REQUIRED, F_SECTION_I, &p->section_I, NULL));
        R(rd_field(r, sec, "z_top", RD_REQUIRED, F_Z_TOP, &p->z_top, NULL));
        R(rd_field(r, sec, "z_bottom", RD_REQUIRED, F_Z_BOTTOM, &p->z_bottom,
                    NULL));
        p->has_section = 1;
        rd_pop(r, len);
    }
    return VBI_OK;
}

/* The span holding x (m from the left abutment; the left one at an
 * interior support), with its ends. */
static int span_of(const vbi_bridge_params *p, double x, double *x0, double *x1)
{
    double a = 0;
    for (int j = 0; j < p->n_spans; j++) {
        const double b = a + p->span_length[j];
        if (x < b || j == p->n_spans - 1) {
            *x0 = a;
            *x1 = b;
            return j;
        }
        a = b;
    }
    return -1;
}

/* bridge.segments[k] */
static vbi_status read_segment(rd *r, const cJSON *e, vbi_bridge_params *p, int k)
{
    vbi_segment *g = &p->segments[k];
    const size_t l2 = rd_push_index(r, k);
    R(rd_object(r, e, segment_keys));
    R(rd_field(r, e, "from", RD_REQUIRED, F_SEG_FROM,
                &g->from, NULL));
    double x0 = 0, x1 = 0;
    const int j = span_of(p, g->from, &x0, &x1);
    /* a relative 1e-12 of the bridge absorbs the rounding of span sums */
    const double tol = 1e-12 * (x1 > 0 ? x1 : 1);
    R(rd_number(r, e, "to", RD_REQUIRED, g->from, 1e7, RD_GT,
                "a position in m beyond from", &g->to, NULL));
    if (g->from >= x1 - tol || g->to > x1 + tol) {
        const size_t l3 = rd_push(r, g->from >= x1 - tol ? "from" : "to");
        (void)l3;
        return rd_fail(r, cJSON_GetObjectItemCaseSensitive(e, g->from >= x1 - tol ? "from" : "to"),
                       "the segment must lie within one span (span %d is [%.17g, %.17g] m)", j,
                       x0, x1);
    }
    g->EI_factor = g->mass_factor = 1;
    R(rd_field(r, e, "EI_factor", RD_OPTIONAL, F_SEG_FACTOR,
                &g->EI_factor, NULL));
    R(rd_field(r, e, "mass_factor", RD_OPTIONAL, F_SEG_FACTOR,
                &g->mass_factor, NULL));
    for (int i = 0; i < k; i++)
        if (fmax(g->from, p->segments[i].from) < fmin(g->to, p->segments[i].to))
            return rd_fail(r, e, "overlaps segment %d ([%.17g, %.17g] m)", i,
                           p->segments[i].from, p->segments[i].to);
    rd_pop(r, l2);
    return VBI_OK;
}

/* bridge.segments */
static vbi_status read_segments(rd *r, const cJSON *b, vbi_bridge_params *p)
{
    const cJSON *segs = cJSON_GetObjectItemCaseSensitive(b, "segments");
    if (!segs)
        return VBI_OK;
    const size_t len = rd_push(r, "segments");
    if (!cJSON_IsArray(segs) || cJSON_GetArraySize(segs) > VBI_MAX_SEGMENTS)
        return rd_fail(r, segs, "must be an array of at most %d segments {from, to, EI_factor, "
                                "mass_factor}",
                       VBI_MAX_SEGMENTS);
    int k = 0;
    for (const cJSON *e = segs->child; e; e = e->next, k++)
        R(read_segment(r, e, p, k));
    p->n_segments = k;
    rd_pop(r, len);
    return VBI_OK;
}

static vbi_status read_bridge(rd *r, const cJSON *b, vbi_bridge_params *p, vbi_case_given *g)
{
    memset(p, 0, sizeof *p);
    R(rd_object(r, b, bridge_keys));
    R(read_description(r, b));
    R(read_spans(r, b, p));

    R(read_stiffness(r, b, p, g));

    p->damping_ratio[0] = p->damping_ratio[1] = 0.02;
    p->damping_modes[0] = 1;
    p->damping_modes[1] = 2;
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(b, "damping");
    if (d)
        R(read_damping(r, d, p));

    R(read_segments(r, b, p));
    return read_supports_section(r, b, p);
}

/* ---- vehicles --------------------------------------------------------------- */

static int body_index(const vbi_vehicle_params *v, const cJSON *ref)
{
    if (cJSON_IsString(ref)) {
        for (int i = 0; i < v->n_bodies; i++)
            if (!strcmp(v->bodies[i].name, ref->valuestring))
                return i;
        return -1;
    }
    if (cJSON_IsNumber(ref) && ref->valuedouble == floor(ref->valuedouble) &&
        ref->valuedouble >= 0 && ref->valuedouble < v->n_bodies)
        return (int)ref->valuedouble;
    return -1;
}

/* A speed from "speed" (m/s) or "speed_kmh"; *present = 0 if neither. */
static vbi_status read_speed(rd *r, const cJSON *obj, double *speed, int *present)
{
    int p1, p2;
    double v1 = 0, v2 = 0;
    R(rd_field(r, obj, "speed", RD_OPTIONAL, F_SPEED, &v1, &p1));
    R(rd_field(r, obj, "speed_kmh", RD_OPTIONAL, F_SPEED_KMH, &v2, &p2));
    if (p1 && p2) {
        const size_t len = rd_push(r, "speed");
        (void)len;
        return rd_fail(r, NULL, "give either speed (m/s) or speed_kmh, not both");
    }
    *present = p1 || p2;
    if (p1)
        *speed = v1;
    if (p2)
        *speed = v2 * KMH;
    return VBI_OK;
}

/* vehicle.bodies[i] */
static vbi_status read_body(rd *r, const cJSON *b, vbi_vehicle_params *v, int i)
{
    vbi_body_params *bp = &v->bodies[i];
    const size_t l2 = rd_push_index(r, i);
    R(rd_object(r, b, body_keys));
    snprintf(bp->name, sizeof bp->name, "body%d", i);
    R(rd_string(r, b, "name", RD_OPTIONAL, bp->name, sizeof bp->name, NULL));
    /* the name becomes part of CSV column names: no separators,
     * quotes or control characters */
    for (const char *q = bp->name; *q; q++)
        if (*q == ',' || *q == '"' || (unsigned char)*q < 0x20 || *q == 0x7f) {
            rd_push(r, "name");
            return rd_fail(r, cJSON_GetObjectItemCaseSensitive(b, "name"),
                           "must not contain commas, quotes or control characters");
        }
    for (int k = 0; k < i; k++)
        if (!strcmp(v->bodies[k].name, bp->name)) {
            rd_push(r, "name");
            return rd_fail(r, cJSON_GetObjectItemCaseSensitive(b, "name"),
                           "another body has this name");
        }
    R(rd_field(r, b, "mass", RD_REQUIRED, F_BODY_MASS, &bp->mass, NULL));
    R(rd_field(r, b, "pitch_inertia", RD_OPTIONAL, F_PITCH, &bp->pitch_inertia,
                &bp->has_pitch));
    int has_x;
    R(rd_field(r, b, "x", RD_OPTIONAL, F_BODY_X, &bp->x, &has_x));
    if (bp->has_pitch && !has_x) {
        rd_push(r, "x");
        return rd_fail(r, NULL,
                       "missing: a body with pitch_inertia needs its centre of mass x (m "
                       "rearward of the front axle)");
    }
    int has_height;
    R(rd_field(r, b, "height", RD_OPTIONAL, F_BODY_HEIGHT, &bp->height, &has_height));
    if (has_height && bp->height > 0 && !bp->has_pitch) {
        rd_push(r, "height");
        return rd_fail(r, cJSON_GetObjectItemCaseSensitive(b, "height"),
                       "needs pitch_inertia: the inertial pitching moment m a h acts on the "
                       "body's pitch, which a body without pitch_inertia does not have");
    }
    rd_pop(r, l2);
    return VBI_OK;
}

/* vehicle.axles[i].suspension */
static vbi_status read_suspension(rd *r, const cJSON *su, const vbi_vehicle_params *v,
                                  vbi_axle_params *ap)
{
    const size_t l3 = rd_push(r, "suspension");
    R(rd_object(r, su, susp_keys));
    const cJSON *ref = cJSON_GetObjectItemCaseSensitive(su, "body");
    rd_push(r, "body");
    if (!ref)
        return rd_fail(r, NULL, "missing: the name of the body this suspension carries");
    ap->body = body_index(v, ref);
    if (ap->body < 0)
        return rd_fail(r, ref, "no such body (bodies are named in vehicle bodies)");
    rd_pop(r, l3 + 0);
    rd_push(r, "suspension");
    R(rd_field(r, su, "k", RD_REQUIRED, F_SPRING_K,
                &ap->susp_k, NULL));
    R(rd_field(r, su, "c", RD_OPTIONAL, F_DAMPER_C,
                &ap->susp_c, NULL));
    rd_pop(r, l3);
    return VBI_OK;
}

/* vehicle.axles[i]: a sprung axle (mass, tyre, suspension) or a moving force */
static vbi_status read_axle(rd *r, const cJSON *a, vbi_vehicle_params *v, int i)
{
    vbi_axle_params *ap = &v->axles[i];
    const size_t l2 = rd_push_index(r, i);
    R(rd_object(r, a, axle_keys));
    ap->body = -1;
    R(rd_field(r, a, "x", RD_REQUIRED, F_AXLE_X, &ap->x, NULL));
    int has_mass, has_load, has_k;
    R(rd_field(r, a, "load", RD_OPTIONAL, F_AXLE_LOAD,
                &ap->load, &has_load));
    R(rd_field(r, a, "mass", RD_OPTIONAL, F_AXLE_MASS,
                &ap->mass, &has_mass));
    R(rd_field(r, a, "tyre_k", RD_OPTIONAL, F_TYRE_K, &ap->tyre_k, &has_k));
    R(rd_field(r, a, "tyre_c", RD_OPTIONAL, F_TYRE_C, &ap->tyre_c, NULL));
    const cJSON *su = cJSON_GetObjectItemCaseSensitive(a, "suspension");
    if (has_load) {
        if (has_mass || has_k || su) {
            rd_push(r, has_mass ? "mass" : has_k ? "tyre_k" : "suspension");
            return rd_fail(r, NULL,
                           "an axle with \"load\" is a moving force: give load alone, or "
                           "mass, tyre_k and a suspension for a sprung axle");
        }
        ap->is_force = 1;
    } else {
        if (!has_mass) {
            rd_push(r, "mass");
            return rd_fail(r, NULL, "missing: an axle needs a mass (kg) and tyre_k (N/m), or "
                                    "a load (N) for a moving force");
        }
        if (!has_k) {
            rd_push(r, "tyre_k");
            return rd_fail(r, NULL, "missing: must be a positive tyre stiffness in N/m");
        }
    }
    if (su)
        R(read_suspension(r, su, v, ap));
    rd_pop(r, l2);
    return VBI_OK;
}

/* vehicle.links[i] */
static vbi_status read_link(rd *r, const cJSON *l, vbi_vehicle_params *v, int i)
{
    vbi_link_params *lp = &v->links[i];
    const size_t l2 = rd_push_index(r, i);
    R(rd_object(r, l, link_keys));
    const cJSON *bs = cJSON_GetObjectItemCaseSensitive(l, "bodies");
    const size_t l3 = rd_push(r, "bodies");
    if (!cJSON_IsArray(bs) || cJSON_GetArraySize(bs) != 2)
        return rd_fail(r, bs, "must name the two bodies the link joins");
    for (int k = 0; k < 2; k++) {
        lp->body[k] = body_index(v, cJSON_GetArrayItem(bs, k));
        if (lp->body[k] < 0)
            return rd_fail(r, cJSON_GetArrayItem(bs, k), "no such body");
    }
    if (lp->body[0] == lp->body[1])
        return rd_fail(r, bs, "a link joins two different bodies");
    rd_pop(r, l3);
    R(rd_field(r, l, "x", RD_REQUIRED, F_LINK_X, &lp->x, NULL));
    R(rd_field(r, l, "k", RD_REQUIRED, F_SPRING_K, &lp->k,
                NULL));
    R(rd_field(r, l, "c", RD_OPTIONAL, F_DAMPER_C, &lp->c,
                NULL));
    rd_pop(r, l2);
    return VBI_OK;
}

/* vehicle.speed_profile: [{x, speed_kmh}, ...], x increasing */
static vbi_status read_speed_profile(rd *r, const cJSON *o, vbi_vehicle_params *v)
{
    const cJSON *sp = cJSON_GetObjectItemCaseSensitive(o, "speed_profile");
    if (!sp)
        return VBI_OK;
    const size_t len = rd_push(r, "speed_profile");
    if (!cJSON_IsArray(sp) || cJSON_GetArraySize(sp) < 1 ||
        cJSON_GetArraySize(sp) > VBI_MAX_SPEED_POINTS)
        return rd_fail(r, sp, "must be an array of 1 to %d points {\"x\": m, \"speed_kmh\": "
                              "km/h}",
                       VBI_MAX_SPEED_POINTS);
    int i = 0;
    for (const cJSON *e = sp->child; e; e = e->next, i++) {
        vbi_speed_point *q = &v->speed_points[i];
        const size_t l2 = rd_push_index(r, i);
        R(rd_object(r, e, speed_point_keys));
        R(rd_field(r, e, "x", RD_REQUIRED, F_PROFILE_X, &q->x, NULL));
        if (i > 0 && !(q->x > v->speed_points[i - 1].x)) {
            rd_push(r, "x");
            return rd_fail(r, cJSON_GetObjectItemCaseSensitive(e, "x"),
                           "positions must increase: this point must lie beyond the previous "
                           "one (x = %.17g m)",
                           v->speed_points[i - 1].x);
        }
        double kmh;
        R(rd_field(r, e, "speed_kmh", RD_REQUIRED, F_PROFILE_SPEED_KMH, &kmh, NULL));
        q->speed = kmh * KMH;
        rd_pop(r, l2);
    }
    v->n_speed_points = i;
    rd_pop(r, len);
    return VBI_OK;
}

/* axle_load_kN, start, speed of a vehicle */
static vbi_status read_vehicle_motion(rd *r, const cJSON *o, vbi_vehicle_params *v)
{
    /* "axle_load_kN": null means no scaling, as in SPEC §4's example */
    double kn = 0;
    int has_kn = 0;
    if (!cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(o, "axle_load_kN")))
        R(rd_field(r, o, "axle_load_kN", RD_OPTIONAL, F_AXLE_LOAD_KN, &kn, &has_kn));
    v->axle_load = has_kn ? kn * 1e3 : 0;
    int has_start;
    /* >= 0: at t = 0 the bridge is at rest and unloaded (SPEC §4), so every
     * vehicle starts on or before the abutment it enters by. */
    R(rd_field(r, o, "start", RD_OPTIONAL, F_START,
                &v->start, &has_start));
    const cJSON *dir = cJSON_GetObjectItemCaseSensitive(o, "direction");
    v->direction = 1;
    if (dir) {
        static const char *const dirs[] = {"+x", "-x", NULL};
        const size_t l2 = rd_push(r, "direction");
        if (cJSON_IsString(dir) && !strcmp(dir->valuestring, "+x"))
            v->direction = 1;
        else if (cJSON_IsString(dir) && !strcmp(dir->valuestring, "-x"))
            v->direction = -1;
        else
            return enum_fail(r, dir, dirs,
                             "must be \"+x\" (from the left abutment) or \"-x\" (from the "
                             "right)");
        rd_pop(r, l2);
    }
    if (!has_start)
        v->start = NAN;
    int has_speed, has_accel;
    R(read_speed(r, o, &v->speed, &has_speed));
    if (!has_speed)
        v->speed = NAN;
    R(rd_field(r, o, "acceleration", RD_OPTIONAL, F_ACCELERATION, &v->acceleration,
               &has_accel));
    R(read_speed_profile(r, o, v));
    if (v->n_speed_points > 0 && (has_speed || has_accel)) {
        const char *other = has_accel ? "acceleration"
                            : cJSON_GetObjectItemCaseSensitive(o, "speed") ? "speed"
                                                                           : "speed_kmh";
        const size_t l2 = rd_push(r, other);
        (void)l2;
        return rd_fail(r, cJSON_GetObjectItemCaseSensitive(o, other),
                       "conflicts with speed_profile, which gives this vehicle's speeds: "
                       "give one of the two");
    }
    return VBI_OK;
}

static vbi_status read_vehicle(rd *r, const cJSON *o, vbi_vehicle_params *v)
{
    memset(v, 0, sizeof *v);
    v->start = NAN;
    R(rd_object(r, o, vehicle_keys));
    R(read_description(r, o));
    R(rd_string(r, o, "name", RD_OPTIONAL, v->name, sizeof v->name, NULL));

    const cJSON *bodies = cJSON_GetObjectItemCaseSensitive(o, "bodies");
    size_t len;
    if (bodies) {
        len = rd_push(r, "bodies");
        if (!cJSON_IsArray(bodies) || cJSON_GetArraySize(bodies) > VBI_MAX_BODIES)
            return rd_fail(r, bodies, "must be an array of at most %d bodies", VBI_MAX_BODIES);
        int i = 0;
        for (const cJSON *b = bodies->child; b; b = b->next, i++)
            R(read_body(r, b, v, i));
        v->n_bodies = i;
        rd_pop(r, len);
    }

    const cJSON *axles = cJSON_GetObjectItemCaseSensitive(o, "axles");
    len = rd_push(r, "axles");
    if (!axles)
        return rd_fail(r, NULL, "missing: a vehicle needs an array of axles");
    if (!cJSON_IsArray(axles) || cJSON_GetArraySize(axles) < 1 ||
        cJSON_GetArraySize(axles) > VBI_MAX_AXLES)
        return rd_fail(r, axles, "must be an array of 1 to %d axles", VBI_MAX_AXLES);
    int i = 0;
    for (const cJSON *a = axles->child; a; a = a->next, i++)
        R(read_axle(r, a, v, i));
    v->n_axles = i;
    rd_pop(r, len);

    const cJSON *links = cJSON_GetObjectItemCaseSensitive(o, "links");
    if (links) {
        len = rd_push(r, "links");
        if (!cJSON_IsArray(links) || cJSON_GetArraySize(links) > VBI_MAX_LINKS)
            return rd_fail(r, links, "must be an array of at most %d links", VBI_MAX_LINKS);
        i = 0;
        for (const cJSON *l = links->child; l; l = l->next, i++)
            R(read_link(r, l, v, i));
        v->n_links = i;
        rd_pop(r, len);
    }

    return read_vehicle_motion(r, o, v);
}

/* ---- road ----------------------------------------------------------------- */

/* road.band */
static vbi_status read_band(rd *r, const cJSON *o, vbi_road_params *p)
{
    size_t len;
    const cJSON *band = cJSON_GetObjectItemCaseSensitive(o, "band");
    if (band) {
        len = rd_push(r, "band");
        if (!cJSON_IsArray(band) || cJSON_GetArraySize(band) != 2)
            return rd_fail(r, band, "must be [n1, n2] in cycles/m");
        for (int i = 0; i < 2; i++) {
            const size_t l2 = rd_push_index(r, i);
            R(rd_field_item(r, cJSON_GetArrayItem(band, i), F_BAND, &p->band[i]));
            rd_pop(r, l2);
        }
        if (!(p->band[0] < p->band[1])) {
            char g[2][64];
            rd_describe(cJSON_GetArrayItem(band, 0), g[0], sizeof g[0]);
            rd_describe(cJSON_GetArrayItem(band, 1), g[1], sizeof g[1]);
            return rd_fail(r, NULL, "must be increasing: [n1, n2] with n1 < n2 in cycles/m (got "
                           "[%s, %s])", g[0], g[1]);
        }
        rd_pop(r, len);
    }
    return VBI_OK;
}

/* road.features[i] */
static vbi_status read_feature(rd *r, const cJSON *f, vbi_road_params *p, int i)
{
    vbi_road_feature *fp = &p->features[i];
    const size_t l2 = rd_push_index(r, i);
    R(rd_object(r, f, feat_keys));
    char type[16];
    R(rd_string(r, f, "type", RD_REQUIRED, type, sizeof type, NULL));
    if (!strcmp(type, "bump"))
        fp->type = VBI_FEATURE_BUMP;
    else if (!strcmp(type, "ramp"))
        fp->type = VBI_FEATURE_RAMP;
    else if (!strcmp(type, "step"))
        fp->type = VBI_FEATURE_STEP;
    else {
        static const char *const types[] = {"bump", "ramp", "step", NULL};
        rd_push(r, "type");
        return enum_fail(r, cJSON_GetObjectItemCaseSensitive(f, "type"), types,
                         "must be \"bump\", \"ramp\" or \"step\"");
    }
    R(rd_field(r, f, "x", RD_REQUIRED, F_FEAT_X, &fp->x, NULL));
    R(rd_field(r, f, "height", RD_REQUIRED, F_FEAT_HEIGHT, &fp->height, NULL));
    int has_len;
    R(rd_field(r, f, "length", fp->type == VBI_FEATURE_STEP ? RD_OPTIONAL : RD_REQUIRED, F_FEAT_LENGTH, &fp->length, &has_len));
    if (fp->type == VBI_FEATURE_STEP && has_len) {
        rd_push(r, "length");
        return rd_fail(r, NULL, "a step has no length (use a ramp for a gradual rise)");
    }
    rd_pop(r, l2);
    return VBI_OK;
}

/* road.file: a measured profile, read here */
static vbi_status read_road_file(rd *r, const cJSON *o, vbi_case *c)
{
    vbi_road_params *p = &c->road;
    size_t len;
    const cJSON *file = cJSON_GetObjectItemCaseSensitive(o, "file");
    if (file && !cJSON_IsNull(file)) {
        len = rd_push(r, "file");
        if (!cJSON_IsString(file))
            return rd_fail(r, file, "must be the path of a CSV profile (x_m,elevation_m) or null");
        if (p->gd_n0 > 0)
            return rd_fail(r, NULL, "a profile file replaces the random profile: leave class "
                                    "absent or \"smooth\" and give no Gd_n0");
        if (r->no_files) {
            rd_pop(r, len);
            return VBI_OK;
        }
        /* relative to the file that names it (for the root: the base
         * directory it was loaded with, which its name need not show) */
        const char *src = doc_source_of(r->doc, r->path);
        char dir[DOC_FILE_SIZE], path[DOC_FILE_SIZE];
        doc_dir_of(r->doc, r->path, dir, sizeof dir);
        io_join_path(dir, file->valuestring, path, sizeof path);
        char shown[DOC_FILE_SIZE + 32];
        snprintf(shown, sizeof shown, "%s", path);
        vbi_status st = io_read_profile_csv(path, shown, &c->road_file_x, &c->road_file_z,
                                            &p->file_n, r->err);
        if (st) {
            char inner[VBI_ERROR_MSG_SIZE];
            snprintf(inner, sizeof inner, "%s", r->err ? r->err->msg : "");
            return vbi_error_set(r->err, st, "%s: %s: %s", src, r->path, inner);
        }
        p->file_x = c->road_file_x;
        p->file_z = c->road_file_z;
        rd_pop(r, len);
    }
    return VBI_OK;
}

static vbi_status read_road(rd *r, const cJSON *o, vbi_case *c, double *approach)
{
    vbi_road_params *p = &c->road;
    R(rd_object(r, o, road_keys));
    R(read_description(r, o));
    char cls[16] = "smooth";
    int has_class, has_gd, random_gd = 0;
    R(rd_string(r, o, "class", RD_OPTIONAL, cls, sizeof cls, &has_class));
    size_t len;
    if (has_class && strcmp(cls, "smooth") != 0) {
        double gd;
        if (strlen(cls) != 1 || vbi_road_class_gd(cls[0], &gd, NULL, NULL, NULL) != VBI_OK) {
            static const char *const classes[] = {"A", "B", "C", "D", "E", "F",
                                                  "G", "H", "smooth", NULL};
            rd_push(r, "class");
            return enum_fail(r, cJSON_GetObjectItemCaseSensitive(o, "class"), classes,
                             "must be an ISO 8608 class \"A\" to \"H\" or \"smooth\"");
        }
        p->gd_n0 = gd;
    }
    double gd_explicit = 0;
    R(rd_field(r, o, "Gd_n0", RD_OPTIONAL, F_GD_N0, &gd_explicit, &has_gd));
    if (has_gd) {
        if (has_class && !strcmp(cls, "smooth")) {
            rd_push(r, "Gd_n0");
            return rd_fail(r, NULL, "conflicts with \"class\": \"smooth\"; remove one of them");
        }
        /* An explicit coefficient takes precedence over the class letter, so
         * that studies can vary road.Gd_n0 on a case that names a class. */
        p->gd_n0 = gd_explicit;
    }
    R(rd_bool(r, o, "gd_n0_random", RD_OPTIONAL, &random_gd, NULL));
    if (random_gd && (!has_class || !strcmp(cls, "smooth") || has_gd)) {
        rd_push(r, "gd_n0_random");
        return rd_fail(r, NULL,
                       "needs a class letter (and no Gd_n0) to draw Gd(n0) within the class");
    }
    R(rd_field(r, o, "waviness", RD_OPTIONAL, F_WAVINESS, &p->waviness, NULL));
    R(read_band(r, o, p));
    double seed = 1;
    R(rd_field(r, o, "seed", RD_OPTIONAL, F_SEED, &seed, NULL));
    p->seed = (uint64_t)seed;
    c->road_class = has_class && strcmp(cls, "smooth") != 0 && !has_gd ? cls[0] : 0;
    /* as given, for a study that varies the class or Gd_n0 (src/io/apply.c) */
    c->given.road_class = !has_class ? 0 : strcmp(cls, "smooth") ? cls[0] : 'S';
    c->given.has_gd = has_gd;
    c->given.gd_n0 = gd_explicit;
    c->road_gd_random = random_gd;
    if (random_gd) {
        vbi_status st = vbi_road_class_gd_random(cls[0], p->seed, &p->gd_n0, r->err);
        if (st)
            return st;
    }
    R(rd_field(r, o, "moving_average", RD_OPTIONAL, F_MOVING_AVERAGE, &p->moving_average, NULL));
    R(rd_field(r, o, "spacing", RD_OPTIONAL, F_SPACING, &p->spacing, NULL));
    R(rd_field(r, o, "approach_length", RD_OPTIONAL, F_APPROACH, approach, NULL));

    const cJSON *feats = cJSON_GetObjectItemCaseSensitive(o, "features");
    if (feats) {
        len = rd_push(r, "features");
        if (!cJSON_IsArray(feats) || cJSON_GetArraySize(feats) > VBI_ROAD_MAX_FEATURES)
            return rd_fail(r, feats, "must be an array of at most %d features",
                           VBI_ROAD_MAX_FEATURES);
        int i = 0;
        for (const cJSON *f = feats->child; f; f = f->next, i++) {
            R(read_feature(r, f, p, i));
        }
        p->n_features = i;
        rd_pop(r, len);
    }

    R(read_road_file(r, o, c));
    return VBI_OK;
}

/* ---- analysis, output ------------------------------------------------------- */

static vbi_status read_analysis(rd *r, const cJSON *o, vbi_analysis_params *a, double *speed,
                                int *has_speed)
{
    R(rd_object(r, o, analysis_keys));
    R(read_speed(r, o, speed, has_speed));
    R(rd_field(r, o, "dt", RD_OPTIONAL, F_DT,
                &a->dt, NULL));
    char s[24];
    int present;
    R(rd_string(r, o, "solver", RD_OPTIONAL, s, sizeof s, &present));
    if (present) {
        if (!strcmp(s, "modal"))
            a->solver = VBI_SOLVER_MODAL;
        else if (!strcmp(s, "fem"))
            a->solver = VBI_SOLVER_FEM;
        else {
            static const char *const solvers[] = {"modal", "fem", NULL};
            rd_push(r, "solver");
            return enum_fail(r, cJSON_GetObjectItemCaseSensitive(o, "solver"), solvers,
                             "must be \"modal\" or \"fem\"");
        }
    }
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(o, "modes");
    if (m) {
        const size_t len = rd_push(r, "modes");
        if (cJSON_IsString(m) && !strcmp(m->valuestring, "auto"))
            a->modes = 0;
        else if (cJSON_IsNumber(m) && m->valuedouble == floor(m->valuedouble) &&
                 m->valuedouble >= 1 && m->valuedouble <= 10000)
            a->modes = (int)m->valuedouble;
        else {
            static const char *const words[] = {"auto", NULL};
            return enum_fail(r, m, words, "must be a number of modes from 1 to 10000, or \"auto\"");
        }
        rd_pop(r, len);
    }
    R(rd_bool(r, o, "static_correction", RD_OPTIONAL, &a->static_correction, NULL));
    R(rd_string(r, o, "contact", RD_OPTIONAL, s, sizeof s, &present));
    if (present) {
        if (!strcmp(s, "compression_only"))
            a->contact = VBI_CONTACT_COMPRESSION_ONLY;
        else if (!strcmp(s, "linear"))
            a->contact = VBI_CONTACT_LINEAR;
        else {
            static const char *const laws[] = {"compression_only", "linear", NULL};
            rd_push(r, "contact");
            return enum_fail(r, cJSON_GetObjectItemCaseSensitive(o, "contact"), laws,
                             "must be \"compression_only\" or \"linear\"");
        }
    }
    R(rd_field(r, o, "free_vibration", RD_OPTIONAL, F_FREE_VIBRATION, &a->free_vibration, NULL));
    R(rd_field(r, o, "daf_point", RD_OPTIONAL, F_DAF_POINT, &a->daf_point, NULL));
    return VBI_OK;
}

static vbi_status read_output(rd *r, const cJSON *o, vbi_analysis_params *a)
{
    R(rd_object(r, o, output_keys));
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(o, "points");
    if (pts) {
        const size_t len = rd_push(r, "points");
        if (!cJSON_IsArray(pts) || cJSON_GetArraySize(pts) > VBI_MAX_POINTS)
            return rd_fail(r, pts, "must be an array of at most %d positions in m",
                           VBI_MAX_POINTS);
        int i = 0;
        for (const cJSON *p = pts->child; p; p = p->next, i++) {
            const size_t l2 = rd_push_index(r, i);
            R(rd_field_item(r, p, F_POINT, &a->points[i]));
            rd_pop(r, l2);
        }
        a->n_points = i;
        rd_pop(r, len);
    }
    R(rd_bool(r, o, "histories", RD_OPTIONAL, &a->histories, NULL));
    return VBI_OK;
}

static vbi_status read_fatigue(rd *r, const cJSON *o, vbi_analysis_params *a)
{
    R(rd_object(r, o, fatigue_keys));
    double cat = 71;
    R(rd_field(r, o, "detail_category", RD_OPTIONAL, F_DETAIL, &cat, NULL));
    a->fatigue_detail = cat * 1e6;
    R(rd_field(r, o, "gamma_Mf", RD_OPTIONAL, F_GAMMA_MF,
                &a->fatigue_gamma_Mf, NULL));
    return VBI_OK;
}

static vbi_status read_codes(rd *r, const cJSON *o, vbi_analysis_params *a)
{
    R(rd_object(r, o, codes_keys));
    R(rd_field(r, o, "joint_distance", RD_OPTIONAL, F_JOINT, &a->joint_distance, NULL));
    return VBI_OK;
}

/* ---- the whole case ----------------------------------------------------------- */

/* Each vehicle's start and speed where it gives none (the approach length,
 * the analysis speed: NaN when there is none; recorded in c->given), and
 * the check that its motion takes it off the bridge (of length L). */
static vbi_status resolve_vehicles(rd *r, vbi_case *c, double L, double approach, double speed)
{
    for (int i = 0; i < c->n_vehicles; i++) {
        vbi_vehicle_params *v = &c->vehicles[i];
        /* for the study's apply step: what it must derive again */
        c->given.start_from_approach[i] = !isfinite(v->start);
        c->given.speed_from_analysis[i] = !isfinite(v->speed) && v->n_speed_points == 0;
        if (!isfinite(v->start))
            v->start = approach;
        if (v->n_speed_points > 0) {
            /* the speed at the start, for the results and the checks that
             * ask for one (the motion follows the profile) */
            v->speed = vbi_vehicle_speed_at_start(v);
        } else if (!isfinite(v->speed)) {
            if (!isfinite(speed)) {
                snprintf(r->path, sizeof r->path, "analysis.speed_kmh");
                return rd_fail(r, NULL, "missing: give the speed (analysis.speed_kmh or "
                                        "analysis.speed in m/s, or each vehicle's own)");
            }
            v->speed = speed;
        }
    }
    /* A vehicle must get off the bridge: one that brakes to a stop, or
     * whose speed profile reaches 0, before its last axle has left is an
     * input error at the key that makes it stop. */
    for (int i = 0; i < c->n_vehicles; i++) {
        char key[64];
        vbi_error e;
        vbi_error_clear(&e);
        if (vbi_vehicle_motion_check(&c->vehicles[i], L, key, sizeof key, &e)) {
            snprintf(r->path, sizeof r->path, "%s.%s", c->vehicles[i].key, key);
            return rd_fail(r, NULL, "%s", e.msg);
        }
    }
    return VBI_OK;
}

/* DOC_CHECK_ONLY: validate without reading road profile files and without
 * the study and sobol blocks (the check of those blocks' values, below).
 * DOC_CASE_ONLY: the case alone, without re-validating those blocks (the
 * study engine checked them once; per job it would cost more than a run). */
#define DOC_CHECK_ONLY 1
#define DOC_CASE_ONLY 2
static vbi_status doc_to_case(const vbi_doc *doc, vbi_case *c, vbi_error *err, int flags)
{
    const int check_only = flags & DOC_CHECK_ONLY;
    /* Everything but the vehicle slots, each of which read_vehicle zeroes
     * as it fills it: the slots beyond n_vehicles (15 of 16 for one
     * vehicle, 300 of the struct's 345 kB) are left as they were, as
     * nothing reads them (vbi/case.h), rather than written for nothing --
     * a case on the stack would take 75 first-touch page faults for them,
     * most of the time of reading a configuration. */
    const size_t head = offsetof(vbi_case, vehicles), tail = offsetof(vbi_case, road);
    memset(c, 0, head);
    memset((char *)c + tail, 0, sizeof *c - tail);
    rd rr = {doc, err, "", check_only};
    rd *r = &rr;
    vbi_status st;
    const cJSON *root = doc->root;
#define TRY(x)          \
    do {                \
        st = (x);       \
        if (st)         \
            goto fail;  \
    } while (0)
    TRY(rd_object(r, root, top_keys));
    TRY(read_description(r, root));
    /* defaults of SPEC §4 and the README */
    vbi_road_params_default(&c->road);
    c->analysis.dt = 0.001;
    c->analysis.solver = VBI_SOLVER_MODAL;
    c->analysis.modes = 0;
    c->analysis.static_correction = 1;
    c->analysis.contact = VBI_CONTACT_COMPRESSION_ONLY;
    c->analysis.free_vibration = 0;
    c->analysis.daf_point = NAN;
    c->analysis.histories = 1;
    c->analysis.fatigue_detail = 71e6;
    c->analysis.fatigue_gamma_Mf = 1.0;
    c->analysis.joint_distance = NAN;

    const cJSON *b = cJSON_GetObjectItemCaseSensitive(root, "bridge");
    size_t len = rd_push(r, "bridge");
    if (!b) {
        st = rd_fail(r, NULL, "missing: the configuration needs a bridge");
        goto fail;
    }
    TRY(read_bridge(r, b, &c->bridge, &c->given));
    rd_pop(r, len);
    double L = 0;
    for (int j = 0; j < c->bridge.n_spans; j++)
        L += c->bridge.span_length[j];

    double approach = 0;
    const cJSON *road = cJSON_GetObjectItemCaseSensitive(root, "road");
    if (road) {
        len = rd_push(r, "road");
        TRY(read_road(r, road, c, &approach));
        rd_pop(r, len);
    }

    double speed = NAN;
    int has_speed = 0;
    const cJSON *an = cJSON_GetObjectItemCaseSensitive(root, "analysis");
    if (an) {
        len = rd_push(r, "analysis");
        TRY(read_analysis(r, an, &c->analysis, &speed, &has_speed));
        if (isfinite(c->analysis.daf_point) && c->analysis.daf_point > L) {
            rd_push(r, "daf_point");
            st = rd_fail(r, cJSON_GetObjectItemCaseSensitive(an, "daf_point"),
                         "must lie on the bridge, 0 to %.17g m", L);
            goto fail;
        }
        rd_pop(r, len);
    }
    const cJSON *out = cJSON_GetObjectItemCaseSensitive(root, "output");
    if (out) {
        len = rd_push(r, "output");
        TRY(read_output(r, out, &c->analysis));
        for (int i = 0; i < c->analysis.n_points; i++)
            if (c->analysis.points[i] > L) {
                rd_push(r, "points");
                rd_push_index(r, i);
                st = rd_fail(r, cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(out, "points"), i),
                             "must lie on the bridge, 0 to %.17g m", L);
                goto fail;
            }
        rd_pop(r, len);
    }
    const cJSON *fat = cJSON_GetObjectItemCaseSensitive(root, "fatigue");
    if (fat) {
        len = rd_push(r, "fatigue");
        TRY(read_fatigue(r, fat, &c->analysis));
        rd_pop(r, len);
    }
    const cJSON *codes = cJSON_GetObjectItemCaseSensitive(root, "codes");
    if (codes) {
        len = rd_push(r, "codes");
        TRY(read_codes(r, codes, &c->analysis));
        rd_pop(r, len);
    }

    const cJSON *veh = cJSON_GetObjectItemCaseSensitive(root, "vehicle");
    const cJSON *vehs = cJSON_GetObjectItemCaseSensitive(root, "vehicles");
    if (veh && vehs) {
        rd_push(r, "vehicles");
        st = rd_fail(r, NULL, "give either \"vehicle\" or \"vehicles\", not both");
        goto fail;
    }
    if (veh) {
        len = rd_push(r, "vehicle");
        TRY(read_vehicle(r, veh, &c->vehicles[0]));
        snprintf(c->vehicles[0].key, sizeof c->vehicles[0].key, "vehicle");
        c->n_vehicles = 1;
        rd_pop(r, len);
    } else if (vehs) {
        len = rd_push(r, "vehicles");
        if (!cJSON_IsArray(vehs) || cJSON_GetArraySize(vehs) < 1 ||
            cJSON_GetArraySize(vehs) > VBI_MAX_VEHICLES) {
            st = rd_fail(r, vehs, "must be an array of 1 to %d vehicles", VBI_MAX_VEHICLES);
            goto fail;
        }
        int i = 0;
        for (const cJSON *v = vehs->child; v; v = v->next, i++) {
            const size_t l2 = rd_push_index(r, i);
            TRY(read_vehicle(r, v, &c->vehicles[i]));
            snprintf(c->vehicles[i].key, sizeof c->vehicles[i].key, "vehicles.%d", i);
            rd_pop(r, l2);
        }
        c->n_vehicles = i;
        rd_pop(r, len);
    }
    c->given.known = 1;
    c->given.has_speed = has_speed;
    c->given.speed = has_speed ? speed : 0;
    c->given.approach_length = approach;
    c->given.daf_point_default = isnan(c->analysis.daf_point);
    TRY(resolve_vehicles(r, c, L, approach, has_speed ? speed : NAN));
    /* A profile file need only cover the wheel path: the sampling margin
     * vbi_case_road_range adds beyond it is held at the file's end values.
     * The 1e-6 m on top absorbs round-off in "exactly" (the front axle's
     * last position is computed as speed x exit time). */
    if (c->road.file_n > 0)
        c->road.file_slack = vbi_case_road_margin(c) + 1e-6;
    if (isnan(c->analysis.daf_point))
        c->analysis.daf_point = c->bridge.span_length[0] / 2;

    /* The blocks of other commands are validated too, so that a typo in them
     * never passes silently. */
    if (flags & (DOC_CHECK_ONLY | DOC_CASE_ONLY))
        return VBI_OK;
    if (cJSON_GetObjectItemCaseSensitive(root, "study")) {
        vbi_study_params s;
        TRY(vbi_doc_study(doc, &s, err));
        vbi_study_params_free(&s);
    }
    if (cJSON_GetObjectItemCaseSensitive(root, "sobol")) {
        vbi_sobol_params s;
        TRY(vbi_doc_sobol(doc, &s, err));
    }
    return VBI_OK;
#undef TRY
fail:
    vbi_case_free(c);
    return st;
}

vbi_status vbi_doc_to_case(const vbi_doc *doc, vbi_case *c, vbi_error *err)
{
    return doc_to_case(doc, c, err, 0);
}

vbi_status vbi_doc_case_only(const vbi_doc *doc, vbi_case *c, vbi_error *err)
{
    return doc_to_case(doc, c, err, DOC_CASE_ONLY);
}

/* ---- study and sobol blocks ---------------------------------------------------- */

/* Check one value a study or Sobol analysis will give `path`: apply it to a
 * copy of the document as --set would and validate the result, so that a
 * typo in the path ("analysis.sped_kmh") or a value the schema refuses is
 * reported when the block is read, at the block's key path, and not in the
 * middle of a run. Road profile files are not read for the check. */
/* bridge.E and bridge.I replace bridge.EI (src/io/doc.c), so a value of
 * one checked alone on a file with EI leaves the other missing. When this
 * block (the study grid, the Sobol parameters) varies the other too, its
 * first value (a grid's first, a parameter's min) completes the bridge for
 * the check, as every run of the block will. 1 and *v when it does. */
static int partner_value(const rd *r, const char *partner, double *v)
{
    const cJSON *root = r->doc->root;
    if (!strncmp(r->path, "sobol", 5)) {
        const cJSON *ps = cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(root, "sobol"), "parameters");
        for (const cJSON *p = cJSON_IsArray(ps) ? ps->child : NULL; p; p = p->next) {
            const cJSON *path = cJSON_GetObjectItemCaseSensitive(p, "path");
            const cJSON *min = cJSON_GetObjectItemCaseSensitive(p, "min");
            if (cJSON_IsString(path) && !strcmp(path->valuestring, partner) &&
                cJSON_IsNumber(min)) {
                *v = min->valuedouble;
                return 1;
            }
        }
        return 0;
    }
    const cJSON *g = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(root, "study"), "grid"),
        partner);
    const cJSON *first = cJSON_IsArray(g) ? g->child : cJSON_GetObjectItemCaseSensitive(g, "from");
    if (!cJSON_IsNumber(first))
        return 0;
    *v = first->valuedouble;
    return 1;
}

static vbi_status check_value(rd *r, const char *path, double number, const char *string)
{
    vbi_doc *copy = NULL;
    vbi_error e;
    vbi_error_clear(&e);
    vbi_status st = vbi_doc_clone(r->doc, &copy, &e);
    if (!st)
        st = string ? vbi_doc_set_string(copy, path, string, &e)
                    : vbi_doc_set_number(copy, path, number, &e);
    const int is_E = !strcmp(path, "bridge.E"), is_I = !strcmp(path, "bridge.I");
    double pv;
    if (!st && !string && (is_E || is_I) && partner_value(r, is_E ? "bridge.I" : "bridge.E", &pv) &&
        !cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(copy->root, "bridge"),
                                          is_E ? "I" : "E"))
        st = vbi_doc_set_number(copy, is_E ? "bridge.I" : "bridge.E", pv, &e);
    int taken = 1;
    if (!st) {
        vbi_case c;
        st = doc_to_case(copy, &c, &e, 1);
        if (!st) {
            /* the analysis speed is taken by the vehicles without a speed
             * or speed profile of their own: with none, varying it would
             * give every case the same result (a Sobol index of 0) */
            if (!strcmp(path, "analysis.speed") || !strcmp(path, "analysis.speed_kmh")) {
                taken = 0;
                for (int i = 0; i < c.n_vehicles; i++)
                    taken |= c.given.speed_from_analysis[i];
            }
            vbi_case_free(&c);
        }
    }
    vbi_doc_destroy(copy);
    if (!st && !taken)
        return rd_fail(r, NULL,
                       "%s: no vehicle takes the analysis speed (each has its own speed or "
                       "speed_profile), so varying it changes nothing: vary the vehicle's own "
                       "key (vehicles.N.speed_kmh, or its speed_profile)",
                       path);
    if (!st)
        return VBI_OK; /* the apply step sets it, or the job's case is read again
                          from the document (src/io/study_source.c) */
    /* A message about the value names --set: say where the value came from
     * instead. Anything else (no memory, an error elsewhere in the
     * document) is passed on as it is. */
    static const char set[] = "--set: ";
    if (st != VBI_ECONFIG || strncmp(e.msg, set, sizeof set - 1) != 0)
        return vbi_error_set(r->err, st, "%s", e.msg);
    return rd_fail(r, NULL, "%s", e.msg + sizeof set - 1);
}

/* A name with its index components as N ("points.1.x" -> "points.N.x"),
 * to compare with the listed names. */
static void canonical_name(const char *name, char *out, size_t size)
{
    size_t n = 0;
    for (const char *p = name; *p && n + 2 < size;) {
        const char *q = p;
        while (*q >= '0' && *q <= '9')
            q++;
        if (q > p && (*q == '.' || !*q)) {
            out[n++] = 'N';
            p = q;
        } else {
            while (*p && *p != '.' && n + 2 < size)
                out[n++] = *p++;
        }
        if (*p == '.' && n + 2 < size)
            out[n++] = *p++;
    }
    out[n] = '\0';
}

static vbi_status read_outputs(rd *r, const cJSON *o, char (*names)[VBI_OUTPUT_NAME_SIZE],
                               int *n)
{
    const cJSON *outs = cJSON_GetObjectItemCaseSensitive(o, "outputs");
    const size_t len = rd_push(r, "outputs");
    if (!outs)
        return rd_fail(r, NULL, "missing: must list result names such as \"deflection.daf\"");
    if (!cJSON_IsArray(outs) || cJSON_GetArraySize(outs) < 1 ||
        cJSON_GetArraySize(outs) > VBI_MAX_OUTPUTS)
        return rd_fail(r, outs, "must be an array of 1 to %d result names", VBI_MAX_OUTPUTS);
    int i = 0;
    for (const cJSON *e = outs->child; e; e = e->next, i++) {
        const size_t l2 = rd_push_index(r, i);
        if (!cJSON_IsString(e) || !vbi_results_name_known(e->valuestring)) {
            /* the nearest known name (indices as N), as for unknown keys,
             * when it is near enough to be the one meant */
            char list[8192];
            vbi_results_names(list, sizeof list);
            char best[128] = "", canon[128] = "";
            if (cJSON_IsString(e))
                canonical_name(e->valuestring, canon, sizeof canon);
            int bd = 99;
            for (char *p = list; cJSON_IsString(e) && *p;) {
                char *comma = strstr(p, ", ");
                const size_t name_len = comma ? (size_t)(comma - p) : strlen(p);
                char name[128];
                snprintf(name, sizeof name, "%.*s", (int)name_len, p);
                const int d = vbi_edit_distance(canon, name);
                if (d < bd) {
                    bd = d;
                    snprintf(best, sizeof best, "%s", name);
                }
                p += name_len + (comma ? 2 : 0);
            }
            if (cJSON_IsString(e) && bd <= 3 && 3 * bd <= (int)strlen(canon))
                return rd_fail(r, e, "unknown result name (did you mean \"%s\"?)", best);
            char got[64];
            rd_describe(e, got, sizeof got);
            return rd_fail(r, NULL,
                           "must be a result name (got %s): the dotted path of a number of "
                           "the run's JSON document, such as deflection.daf, "
                           "points.0.moment.hogging.daf, contact.force_max.0 or "
                           "resonance_risk (vbi help results lists them)",
                           got);
        }
        if (strlen(e->valuestring) >= VBI_OUTPUT_NAME_SIZE)
            return rd_fail(r, e, "a result name of %zu characters: at most %d", strlen(e->valuestring),
                           VBI_OUTPUT_NAME_SIZE - 1);
        snprintf(names[i], VBI_OUTPUT_NAME_SIZE, "%s", e->valuestring);
        rd_pop(r, l2);
    }
    *n = i;
    rd_pop(r, len);
    return VBI_OK;
}

static vbi_status read_axis(rd *r, const cJSON *v, vbi_study_axis *ax)
{
    if (cJSON_IsObject(v)) {
        R(rd_object(r, v, axis_keys));
        double from, to, step;
        R(rd_number(r, v, "from", RD_REQUIRED, -INF, INF, 0, "a number", &from, NULL));
        R(rd_number(r, v, "to", RD_REQUIRED, -INF, INF, 0, "a number", &to, NULL));
        R(rd_number(r, v, "step", RD_REQUIRED, 0, INF, RD_GT, "a positive step", &step, NULL));
        if (to < from) {
            char g[2][64];
            rd_describe(cJSON_GetObjectItemCaseSensitive(v, "from"), g[0], sizeof g[0]);
            rd_describe(cJSON_GetObjectItemCaseSensitive(v, "to"), g[1], sizeof g[1]);
            return rd_fail(r, NULL, "\"to\" must not be below \"from\" (got from %s, to %s)", g[0],
                           g[1]);
        }
        /* count with a tolerance of 1e-9 steps so that 20:140:20 includes 140 */
        const double nf = floor((to - from) / step + 1e-9) + 1;
        if (nf > VBI_STUDY_MAX_VALUES)
            return rd_fail(r, v, "gives %.0f values; at most %d per axis", nf,
                           VBI_STUDY_MAX_VALUES);
        ax->n = (int)nf;
        ax->numbers = vbi_malloc((size_t)ax->n, sizeof *ax->numbers);
        if (!ax->numbers)
            return vbi_error_set(r->err, VBI_ENOMEM, "out of memory reading the study grid");
        for (int i = 0; i < ax->n; i++) {
            ax->numbers[i] = from + i * step;
            R(check_value(r, ax->path, ax->numbers[i], NULL));
        }
        return VBI_OK;
    }
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) < 1 ||
        cJSON_GetArraySize(v) > VBI_STUDY_MAX_VALUES)
        return rd_fail(r, v, "must be an array of 1 to %d values, or {\"from\", \"to\", \"step\"}",
                       VBI_STUDY_MAX_VALUES);
    ax->is_string = cJSON_IsString(v->child);
    ax->n = cJSON_GetArraySize(v);
    if (ax->is_string)
        ax->strings = vbi_malloc((size_t)ax->n, sizeof *ax->strings);
    else
        ax->numbers = vbi_malloc((size_t)ax->n, sizeof *ax->numbers);
    if (!ax->strings && !ax->numbers)
        return vbi_error_set(r->err, VBI_ENOMEM, "out of memory reading the study grid");
    int i = 0;
    for (const cJSON *e = v->child; e; e = e->next, i++) {
        const size_t l2 = rd_push_index(r, i);
        if (ax->is_string) {
            if (!cJSON_IsString(e) || strlen(e->valuestring) >= 64)
                return rd_fail(r, e, "must be a string like the first value (at most 63 "
                                     "characters)");
            snprintf(ax->strings[i], 64, "%s", e->valuestring);
            R(check_value(r, ax->path, 0, ax->strings[i]));
        } else {
            R(rd_number_item(r, e, -INF, INF, 0, "a number like the first value",
                             &ax->numbers[i]));
            R(check_value(r, ax->path, ax->numbers[i], NULL));
        }
        rd_pop(r, l2);
    }
    return VBI_OK;
}

vbi_status vbi_doc_study(const vbi_doc *doc, vbi_study_params *s, vbi_error *err)
{
    memset(s, 0, sizeof *s);
    rd rr = {doc, err, "study", 0};
    rd *r = &rr;
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(doc->root, "study");
    if (!o)
        return rd_fail(r, NULL, "missing: vbi study needs a \"study\" block (see vbi help config)");
    vbi_status st = rd_object(r, o, study_keys);
    if (st)
        return st;
    const cJSON *grid = cJSON_GetObjectItemCaseSensitive(o, "grid");
    size_t len = rd_push(r, "grid");
    if (!grid || !cJSON_IsObject(grid) || !grid->child) {
        st = rd_fail(r, grid, "must be an object of config paths and their values");
        goto fail;
    }
    for (const cJSON *a = grid->child; a; a = a->next) {
        const size_t l2 = rd_push(r, a->string);
        if (s->n_axes >= VBI_STUDY_MAX_AXES) {
            st = rd_fail(r, NULL, "at most %d grid axes", VBI_STUDY_MAX_AXES);
            goto fail;
        }
        for (int k = 0; k < s->n_axes; k++)
            if (!strcmp(s->axes[k].path, a->string)) {
                st = rd_fail(r, NULL, "duplicate key (each key may appear once)");
                goto fail;
            }
        vbi_study_axis *ax = &s->axes[s->n_axes++];
        if (strlen(a->string) >= sizeof ax->path) {
            st = rd_fail(r, NULL, "key path too long");
            goto fail;
        }
        snprintf(ax->path, sizeof ax->path, "%s", a->string);
        st = read_axis(r, a, ax);
        if (st)
            goto fail;
        rd_pop(r, l2);
    }
    rd_pop(r, len);
    long n = 1;
    st = rd_integer(r, o, "realizations", RD_OPTIONAL, 1, 100000,
                    "an integer number of road profiles per cell, 1 to 100000", &n, NULL);
    if (st)
        goto fail;
    s->realizations = (int)n;
    {
        /* the number of runs, bounded before anything is allocated (and
         * without overflow: each factor is at most VBI_STUDY_MAX_VALUES) */
        double runs = (double)n;
        for (int a = 0; a < s->n_axes; a++)
            runs *= s->axes[a].n;
        if (runs > VBI_STUDY_MAX_RUNS) {
            snprintf(r->path, sizeof r->path, "study.grid");
            st = rd_fail(r, NULL, "%.4g runs (cells x realizations) is more than the %.0e allowed",
                         runs, (double)VBI_STUDY_MAX_RUNS);
            goto fail;
        }
    }
    st = read_outputs(r, o, s->outputs, &s->n_outputs);
    if (st)
        goto fail;
    return VBI_OK;
fail:
    vbi_study_params_free(s);
    return st;
}

vbi_status vbi_doc_sobol(const vbi_doc *doc, vbi_sobol_params *s, vbi_error *err)
{
    memset(s, 0, sizeof *s);
    rd rr = {doc, err, "sobol", 0};
    rd *r = &rr;
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(doc->root, "sobol");
    if (!o)
        return rd_fail(r, NULL, "missing: vbi sobol needs a \"sobol\" block (see vbi help config)");
    R(rd_object(r, o, sobol_keys));
    const cJSON *ps = cJSON_GetObjectItemCaseSensitive(o, "parameters");
    size_t len = rd_push(r, "parameters");
    if (!cJSON_IsArray(ps) || cJSON_GetArraySize(ps) < 1 ||
        cJSON_GetArraySize(ps) > VBI_SOBOL_MAX_PARAMS)
        return rd_fail(r, ps, "must be an array of 1 to %d parameters", VBI_SOBOL_MAX_PARAMS);
    int i = 0;
    for (const cJSON *p = ps->child; p; p = p->next, i++) {
        vbi_sobol_param *sp = &s->params[i];
        const size_t l2 = rd_push_index(r, i);
        R(rd_object(r, p, param_keys));
        R(rd_string(r, p, "path", RD_REQUIRED, sp->path, sizeof sp->path, NULL));
        R(rd_number(r, p, "min", RD_REQUIRED, -INF, INF, 0, "a number", &sp->min, NULL));
        R(rd_number(r, p, "max", RD_REQUIRED, -INF, INF, 0, "a number", &sp->max, NULL));
        if (!(sp->max > sp->min)) {
            rd_push(r, "max");
            return rd_fail(r, cJSON_GetObjectItemCaseSensitive(p, "max"),
                           "must be above min (%.17g)", sp->min);
        }
        char scale[16] = "linear";
        int present;
        R(rd_string(r, p, "scale", RD_OPTIONAL, scale, sizeof scale, &present));
        if (!strcmp(scale, "linear"))
            sp->dist = VBI_DIST_UNIFORM;
        else if (!strcmp(scale, "log")) {
            sp->dist = VBI_DIST_LOG_UNIFORM;
            if (!(sp->min > 0)) {
                rd_push(r, "min");
                return rd_fail(r, cJSON_GetObjectItemCaseSensitive(p, "min"),
                               "must be positive for \"scale\": \"log\"");
            }
        } else {
            static const char *const scales[] = {"linear", "log", NULL};
            rd_push(r, "scale");
            return enum_fail(r, cJSON_GetObjectItemCaseSensitive(p, "scale"), scales,
                             "must be \"linear\" (uniform) or \"log\" (log-uniform)");
        }
        for (int k = 0; k < i; k++)
            if (!strcmp(s->params[k].path, sp->path)) {
                rd_push(r, "path");
                return rd_fail(r, cJSON_GetObjectItemCaseSensitive(p, "path"),
                               "this path is already a parameter");
            }
        /* the ends of the range must be values the case accepts */
        size_t l3 = rd_push(r, "min");
        R(check_value(r, sp->path, sp->min, NULL));
        rd_pop(r, l3);
        l3 = rd_push(r, "max");
        R(check_value(r, sp->path, sp->max, NULL));
        rd_pop(r, l3);
        rd_pop(r, l2);
    }
    s->n_params = i;
    rd_pop(r, len);
    long n = 1000, seed = 1, boot = 200;
    R(rd_integer(r, o, "base_samples", RD_OPTIONAL, 2, 1L << 20,
                 "an integer number of base samples, 2 to 2^20", &n, NULL));
    R(rd_integer(r, o, "seed", RD_OPTIONAL, 0, 9007199254740992L,
                 "an integer seed from 0 to 2^53", &seed, NULL));
    R(rd_integer(r, o, "bootstrap", RD_OPTIONAL, 0, 100000,
                 "an integer number of bootstrap resamples: 0 (no intervals) or 2 to 100000",
                 &boot, NULL));
    if (boot == 1) {
        /* vbi_sobol_indices_compute refuses 1: a standard deviation needs two */
        rd_push(r, "bootstrap");
        return rd_fail(r, cJSON_GetObjectItemCaseSensitive(o, "bootstrap"),
                       "must be an integer number of bootstrap resamples: 0 (no intervals) or 2 "
                       "to 100000");
    }
    s->base_samples = n;
    s->seed = (uint64_t)seed;
    s->bootstrap = (int)boot;
    R(read_outputs(r, o, s->outputs, &s->n_outputs));
    return VBI_OK;
}
