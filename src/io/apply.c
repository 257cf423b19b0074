/* The apply step of studies (issue 10 point 4): a job's values set on a copy
 * of the validated base case, key by key, as --set would set them in the
 * document, and what the reader derives from them derived again -- without
 * the document. One table maps each key path a study may vary to its
 * setter; the ranges the values are checked against are those the reader
 * uses (io_fields, below, shared with src/io/config.c). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/doc_internal.h"
#include "io/schema.h"
#include "vbi/config.h"
#include "vbi/road.h"

static const double KMH = 1.0 / 3.6; /* m/s per km/h, as the reader converts */

/* Ranges wide enough for any bridge (and laboratory beams), narrow enough
 * that frequencies and deflections stay finite numbers. */
const io_field io_fields[F_COUNT] = {
    [F_SPAN] = {0, 0, 1e5, RD_GT, "a positive span length in m (at most 100 km)"},
    [F_ELEMENTS] = {1, 1, VBI_MAX_ELEMENTS_PER_SPAN, 0,
                    "an integer number of elements from 1 to 4000"},
    [F_EI] = {0, 1, 1e15, 0, "a bending stiffness from 1 to 1e15 N m^2"},
    [F_E] = {0, 1e3, 1e13, 0, "a Young's modulus from 1e3 to 1e13 Pa"},
    [F_I] = {0, 1e-12, 1e4, 0, "a second moment of area from 1e-12 to 1e4 m^4"},
    [F_MASS_PER_LENGTH] = {0, 1e-3, 1e7, 0, "a mass per length from 0.001 to 1e7 kg/m"},
    [F_DAMPING_RATIO] = {0, 0, 1, RD_LT, "a damping ratio in [0, 1)"},
    [F_K_VERTICAL] = {0, 0, 1e15, 0, "a stiffness from 0 to 1e15 N/m"},
    [F_K_ROTATION] = {0, 0, 1e15, 0, "a stiffness from 0 to 1e15 N m/rad"},
    [F_SECTION_I] = {0, 0, HUGE_VAL, RD_GT, "a positive second moment of area in m^4"},
    [F_Z_TOP] = {0, 0, 100, RD_GT, "the top fibre's height above the neutral axis, > 0 m"},
    [F_Z_BOTTOM] = {0, -100, 0, RD_LT,
                    "the bottom fibre's height, below the neutral axis, < 0 m"},
    [F_SEG_FROM] = {0, 0, 1e7, 0, "a position in m from the left abutment"},
    [F_SEG_FACTOR] = {0, 0, 1e6, RD_GT, "a positive factor"},
    [F_BODY_MASS] = {0, 0, 1e7, RD_GT, "a positive mass in kg (at most 1e7)"},
    [F_PITCH] = {0, 0, 1e10, RD_GT, "a positive pitch inertia in kg m^2"},
    [F_BODY_X] = {0, -1e3, 1e3, 0, "the centre of mass in m, rearward of the front axle"},
    [F_AXLE_X] = {0, 0, 1e3, 0, "a position >= 0 m, rearward of the front axle"},
    [F_AXLE_LOAD] = {0, 0, 1e8, RD_GT, "a positive force in N"},
    [F_AXLE_MASS] = {0, 0, 1e6, RD_GT, "a positive mass in kg"},
    [F_TYRE_K] = {0, 0, 1e12, RD_GT, "a positive tyre stiffness in N/m"},
    [F_TYRE_C] = {0, 0, 1e9, 0, "a tyre damping >= 0 in N s/m"},
    [F_SPRING_K] = {0, 0, 1e12, 0, "a stiffness >= 0 in N/m"},
    [F_DAMPER_C] = {0, 0, 1e9, 0, "a damping >= 0 in N s/m"},
    [F_LINK_X] = {0, -1e3, 1e3, 0, "a position in m, rearward of the front axle"},
    [F_AXLE_LOAD_KN] = {0, 0, 1e5, RD_GT, "a positive axle load in kN"},
    /* >= 0: at t = 0 the bridge is at rest and unloaded (SPEC §4), so every
     * vehicle starts on or before the abutment it enters by. */
    [F_START] = {0, 0, 1e5, 0,
                 "a distance >= 0 m of the front axle before the abutment it enters by"},
    [F_SPEED] = {0, 0, 1000, RD_GT, "a positive speed in m/s (at most 1000)"},
    [F_SPEED_KMH] = {0, 0, 3600, RD_GT, "a positive speed in km/h (at most 3600)"},
    [F_GD_N0] = {0, 0, 1, RD_GT, "a positive roughness coefficient Gd(n0) in m^3"},
    [F_WAVINESS] = {0, 0, 10, RD_GT, "a positive waviness exponent w (ISO 8608: 2)"},
    [F_BAND] = {0, 0, 1e3, RD_GT, "a positive spatial frequency in cycles/m"},
    [F_SEED] = {1, 0, 9007199254740992.0, 0, "an integer seed from 0 to 2^53"},
    [F_MOVING_AVERAGE] = {0, 0, 10, 0, "a tyre patch length >= 0 in m (at most 10)"},
    [F_SPACING] = {0, 1e-4, 1, 0, "a grid spacing in m from 0.0001 to 1"},
    [F_APPROACH] = {0, 0, 1e5, 0, "a run-up length >= 0 in m"},
    [F_FEAT_X] = {0, -1e5, 1e5, 0, "the position in m where the feature starts"},
    [F_FEAT_HEIGHT] = {0, -1, 1, 0, "a height in m between -1 and 1"},
    [F_FEAT_LENGTH] = {0, 0, 1e3, RD_GT, "a positive length in m"},
    [F_DT] = {0, 0, 1, RD_GT, "a positive time step in s (at most 1)"},
    [F_FREE_VIBRATION] = {0, 0, 3600, 0, "a duration >= 0 in s (at most 3600)"},
    [F_DAF_POINT] = {0, 0, 1e5, 0, "a position on the bridge in m from the left abutment"},
    [F_POINT] = {0, 0, 1e5, 0, "a position on the bridge in m"},
    [F_DETAIL] = {0, 0, 1000, RD_GT, "an EN 1993-1-9 detail category in MPa (e.g. 71)"},
    [F_GAMMA_MF] = {0, 1, 10, 0, "a partial factor >= 1"},
    [F_JOINT] = {0, 0, 1e5, 0, "a distance >= 0 in m from an expansion joint"},
    [F_ACCELERATION] = {0, -20, 20, 0, "an acceleration in m/s^2 from -20 (braking) to 20"},
    [F_BODY_HEIGHT] = {0, 0, 100, 0,
                       "a height >= 0 m of the centre of mass above the axles (at most 100)"},
    [F_PROFILE_X] = {0, -1e5, 1e5, 0,
                     "the front axle's position in m past the abutment it enters by "
                     "(negative before it)"},
    [F_PROFILE_SPEED_KMH] = {0, 0, 3600, 0, "a speed >= 0 in km/h (at most 3600)"},
};

/* ---- one application ---------------------------------------------------------- */

enum { DIRTY_SEGMENTS = 1, DIRTY_ROAD = 2, DIRTY_BAND = 4, DIRTY_DAMPING_MODES = 8,
       DIRTY_ELEMENTS = 16 };

typedef struct ap {
    vbi_case *c;
    const vbi_doc *doc;          /* names the files of keys not set; may be NULL */
    const vbi_job_value *values; /* the job's, for "--set" in messages           */
    int n_values;
    const vbi_job_value *v;      /* the value being applied                      */
    vbi_vehicle_params *veh;     /* its vehicle (vehicle keys)                   */
    int vi;
    int idx[3];                  /* its path's indices, in order                 */
    int dirty;
    vbi_error *err;
} ap;

/* The value as messages show it (rd_describe's form): a number in the
 * shortest of %.15g .. %.17g that reads back the same, a string quoted and
 * cut at 40 characters. */
static void describe_value(const vbi_job_value *v, char *buf, size_t size)
{
    if (v->is_string) {
        char s[4 * 40 + 1];
        vbi_escape_text(v->string, strnlen(v->string, 40), s, sizeof s);
        snprintf(buf, size, "\"%s%s\"", s, strlen(v->string) > 40 ? "..." : "");
    } else {
        io_number_text(v->number, buf, size);
    }
}

static int has_prefix(const char *path, const char *prefix)
{
    const size_t n = strlen(prefix);
    return strncmp(path, prefix, n) == 0 && (path[n] == '\0' || path[n] == '.');
}

/* Where a key's value came from, as the document route names it: "--set"
 * for a key the job (or the command line) set, else its file. */
static const char *source_of(const ap *a, const char *path)
{
    for (int i = 0; i < a->n_values; i++)
        if (has_prefix(path, a->values[i].path))
            return "--set";
    if (!a->doc)
        return "the case";
    const char *src = doc_source_of(a->doc, path);
    /* the built-in case is valid as built: what is wrong after a study's
     * values came from them (doc_source_of's rule for the document route) */
    if (src == vbi_doc_name(a->doc) && a->n_values > 0 && !strcmp(src, DOC_SEED_NAME))
        return "--set";
    return src;
}

/* "<source>: <path>: <what> (got <value>)", as rd_fail writes it. */
static vbi_status fail_at(const ap *a, const char *path, const char *got, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static vbi_status fail_at(const ap *a, const char *path, const char *got, const char *fmt, ...)
{
    char what[VBI_ERROR_MSG_SIZE];
    va_list ap_;
    va_start(ap_, fmt);
    vsnprintf(what, sizeof what, fmt, ap_);
    va_end(ap_);
    if (got)
        return vbi_error_set(a->err, VBI_ECONFIG, "%s: %s: %s (got %s)", source_of(a, path), path,
                             what, got);
    return vbi_error_set(a->err, VBI_ECONFIG, "%s: %s: %s", source_of(a, path), path, what);
}

/* The value being applied is wrong: "--set: PATH: must be ... (got V)". */
static vbi_status fail_value(const ap *a, const char *expect)
{
    char got[4 * 40 + 8];
    describe_value(a->v, got, sizeof got);
    return fail_at(a, a->v->path, got, "must be %s", expect);
}

/* rd_number_item's and rd_integer's check of a value against its field. */
static vbi_status check_field(const ap *a, io_field_id id, double *out)
{
    const io_field *f = &io_fields[id];
    if (a->v->is_string)
        return fail_value(a, f->expect);
    const double x = a->v->number;
    const int lo_ok = (f->flags & RD_GT) ? x > f->lo : x >= f->lo;
    const int hi_ok = (f->flags & RD_LT) ? x < f->hi : x <= f->hi;
    if (!isfinite(x) || !lo_ok || !hi_ok || (f->integer && x != floor(x)))
        return fail_value(a, f->expect);
    *out = x;
    return VBI_OK;
}

/* An enumerated string value: its index in `values`, or the message. */
static vbi_status check_word(const ap *a, const char *const *values, const char *expect,
                             int *which)
{
    if (!a->v->is_string) {
        char got[64];
        describe_value(a->v, got, sizeof got);
        return fail_at(a, a->v->path, got, "must be a string");
    }
    for (int i = 0; values[i]; i++)
        if (!strcmp(a->v->string, values[i])) {
            *which = i;
            return VBI_OK;
        }
    return fail_value(a, expect);
}

/* ---- setters -------------------------------------------------------------------- */

typedef vbi_status (*setter)(ap *a, double x);

#define IDX0 (a->idx[0])
#define IDX1 (a->idx[1])
#define BR (a->c->bridge)
#define VEH (*a->veh)
#define SET(name, stmt)                           \
    static vbi_status name(ap *a, double x)       \
    {                                             \
        (void)x;                                  \
        stmt;                                     \
        return VBI_OK;                            \
    }

static void all_spans(double *arr, int n, double x)
{
    for (int i = 0; i < n; i++)
        arr[i] = x;
}

SET(set_span, BR.span_length[IDX0] = x; a->dirty |= DIRTY_SEGMENTS)
SET(set_elements, BR.elements_per_span = (int)x; a->dirty |= DIRTY_ELEMENTS)
/* EI replaces E and I (as the document route drops them) */
static void drop_E_I(vbi_case_given *g)
{
    g->E_given = g->I_given = 0;
    memset(g->E_span, 0, sizeof g->E_span);
    memset(g->I_span, 0, sizeof g->I_span);
}
SET(set_EI, all_spans(BR.EI, BR.n_spans, x); drop_E_I(&a->c->given))
SET(set_EI_i, BR.EI[IDX0] = x; drop_E_I(&a->c->given))
SET(set_E, all_spans(a->c->given.E_span, BR.n_spans, x); a->c->given.E_given = 1)
SET(set_E_i, a->c->given.E_span[IDX0] = x; a->c->given.E_given = 1)
SET(set_I, all_spans(a->c->given.I_span, BR.n_spans, x); a->c->given.I_given = 1)
SET(set_I_i, a->c->given.I_span[IDX0] = x; a->c->given.I_given = 1)
SET(set_mass, all_spans(BR.mass_per_length, BR.n_spans, x))
SET(set_mass_i, BR.mass_per_length[IDX0] = x)
SET(set_ratio, BR.damping_ratio[0] = BR.damping_ratio[1] = x)
SET(set_ratio_i, BR.damping_ratio[IDX0] = x)
SET(set_k_vertical, BR.supports[IDX0].k_vertical = x)
SET(set_k_rotation, BR.supports[IDX0].k_rotation = x)
SET(set_section_I, BR.section_I = x)
SET(set_z_top, BR.z_top = x)
SET(set_z_bottom, BR.z_bottom = x)
SET(set_seg_from, BR.segments[IDX0].from = x; a->dirty |= DIRTY_SEGMENTS)
SET(set_seg_EI, BR.segments[IDX0].EI_factor = x)
SET(set_seg_mass, BR.segments[IDX0].mass_factor = x)
SET(set_body_mass, VEH.bodies[IDX0].mass = x)
SET(set_pitch, VEH.bodies[IDX0].pitch_inertia = x; VEH.bodies[IDX0].has_pitch = 1)
SET(set_body_x, VEH.bodies[IDX0].x = x)
SET(set_axle_x, VEH.axles[IDX0].x = x)
SET(set_axle_load, VEH.axles[IDX0].load = x)
SET(set_axle_mass, VEH.axles[IDX0].mass = x)
SET(set_tyre_k, VEH.axles[IDX0].tyre_k = x)
SET(set_tyre_c, VEH.axles[IDX0].tyre_c = x)
SET(set_susp_k, VEH.axles[IDX0].susp_k = x)
SET(set_susp_c, VEH.axles[IDX0].susp_c = x)
SET(set_link_x, VEH.links[IDX0].x = x)
SET(set_link_k, VEH.links[IDX0].k = x)
SET(set_link_c, VEH.links[IDX0].c = x)
SET(set_axle_load_kN, VEH.axle_load = x * 1e3)
SET(set_start, VEH.start = x; a->c->given.start_from_approach[a->vi] = 0)
SET(set_profile_x, VEH.speed_points[IDX0].x = x)
SET(set_profile_speed, VEH.speed_points[IDX0].speed = x * KMH)

/* A speed profile gives the vehicle's speeds: its own speed or an
 * acceleration conflicts with it (read_vehicle_motion's message). */
static vbi_status profile_conflict(const ap *a)
{
    char got[64];
    describe_value(a->v, got, sizeof got);
    return fail_at(a, a->v->path, got,
                   "conflicts with speed_profile, which gives this vehicle's speeds: give one "
                   "of the two");
}
static vbi_status set_speed(ap *a, double x)
{
    if (VEH.n_speed_points > 0)
        return profile_conflict(a);
    VEH.speed = x;
    a->c->given.speed_from_analysis[a->vi] = 0;
    return VBI_OK;
}
static vbi_status set_speed_kmh(ap *a, double x)
{
    return set_speed(a, x * KMH);
}
static vbi_status set_acceleration(ap *a, double x)
{
    if (VEH.n_speed_points > 0)
        return profile_conflict(a);
    VEH.acceleration = x;
    return VBI_OK;
}
/* read_body's check: the moment acts on the pitch DOF */
static vbi_status set_body_height(ap *a, double x)
{
    if (x > 0 && !VEH.bodies[IDX0].has_pitch) {
        char got[64];
        describe_value(a->v, got, sizeof got);
        return fail_at(a, a->v->path, got,
                       "needs pitch_inertia: the inertial pitching moment m a h acts on the "
                       "body's pitch, which a body without pitch_inertia does not have");
    }
    VEH.bodies[IDX0].height = x;
    return VBI_OK;
}
SET(set_gd, a->c->given.gd_n0 = x; a->c->given.has_gd = 1; a->dirty |= DIRTY_ROAD)
SET(set_waviness, a->c->road.waviness = x)
SET(set_band_i, a->c->road.band[IDX0] = x; a->dirty |= DIRTY_BAND)
SET(set_seed, a->c->road.seed = (uint64_t)x; a->dirty |= DIRTY_ROAD)
SET(set_moving_average, a->c->road.moving_average = x)
SET(set_spacing, a->c->road.spacing = x)
SET(set_approach, a->c->given.approach_length = x)
SET(set_feat_x, a->c->road.features[IDX0].x = x)
SET(set_feat_height, a->c->road.features[IDX0].height = x)
SET(set_feat_length, a->c->road.features[IDX0].length = x)
SET(set_an_speed, a->c->given.speed = x; a->c->given.has_speed = 1)
SET(set_an_speed_kmh, a->c->given.speed = x * KMH; a->c->given.has_speed = 1)
SET(set_dt, a->c->analysis.dt = x)
SET(set_free_vibration, a->c->analysis.free_vibration = x)
SET(set_daf_point, a->c->analysis.daf_point = x; a->c->given.daf_point_default = 0)
SET(set_point_i, a->c->analysis.points[IDX0] = x)
SET(set_detail, a->c->analysis.fatigue_detail = x * 1e6)
SET(set_gamma_Mf, a->c->analysis.fatigue_gamma_Mf = x)
SET(set_joint, a->c->analysis.joint_distance = x)

/* Setters of the keys that are not plain numbers: they check the value. */

/* "to" must lie beyond "from", which the same job may set too: its range
 * is checked with the segment (segment_check). */
static vbi_status set_seg_to(ap *a, double x)
{
    (void)x;
    if (a->v->is_string)
        return fail_value(a, "a position in m beyond from");
    BR.segments[IDX0].to = a->v->number;
    a->dirty |= DIRTY_SEGMENTS;
    return VBI_OK;
}
static vbi_status set_damping_mode(ap *a, double x)
{
    (void)x;
    const double m = a->v->number;
    if (a->v->is_string || m != floor(m) || m < 1 || m > 1000)
        return fail_value(a, "a mode number from 1 to 1000");
    BR.damping_modes[IDX0] = (int)m;
    a->dirty |= DIRTY_DAMPING_MODES;
    return VBI_OK;
}

static const char *const support_words[] = {"pinned", "fixed", "free", "spring", NULL};
static const vbi_support_type support_types[] = {VBI_SUPPORT_PINNED, VBI_SUPPORT_FIXED,
                                                  VBI_SUPPORT_FREE, VBI_SUPPORT_SPRING};
static const char support_expect[] = "\"pinned\", \"fixed\", \"spring\" or \"free\"";

/* bridge.supports.N given as a word: the support replaced by that type */
static vbi_status set_support(ap *a, double x)
{
    (void)x;
    int w;
    vbi_status st = check_word(a, support_words, support_expect, &w);
    if (st)
        return st;
    if (support_types[w] == VBI_SUPPORT_SPRING)
        return fail_value(a, "an object with k_vertical (N/m) and/or k_rotation (N m/rad) for "
                             "a spring support");
    memset(&BR.supports[IDX0], 0, sizeof BR.supports[IDX0]);
    BR.supports[IDX0].type = support_types[w];
    return VBI_OK;
}

/* bridge.supports.N.type: a spring keeps its stiffnesses; the others have
 * none (the set-up check refuses a type that does not fit them) */
static vbi_status set_support_type(ap *a, double x)
{
    (void)x;
    int w;
    vbi_status st = check_word(a, support_words, support_expect, &w);
    if (st)
        return st;
    vbi_support *s = &BR.supports[IDX0];
    if ((support_types[w] == VBI_SUPPORT_SPRING) != (s->type == VBI_SUPPORT_SPRING))
        return fail_value(a, "the support's own kind (spring or not: change its stiffnesses "
                             "with the type)");
    s->type = support_types[w];
    return VBI_OK;
}

static vbi_status set_direction(ap *a, double x)
{
    (void)x;
    static const char *const dirs[] = {"+x", "-x", NULL};
    int w;
    vbi_status st = check_word(a, dirs, "\"+x\" (from the left abutment) or \"-x\" (from the right)",
                               &w);
    if (!st)
        VEH.direction = w == 0 ? 1 : -1;
    return st;
}

static vbi_status set_class(ap *a, double x)
{
    (void)x;
    static const char *const classes[] = {"A", "B", "C", "D", "E", "F", "G", "H", "smooth", NULL};
    int w;
    vbi_status st = check_word(a, classes, "an ISO 8608 class \"A\" to \"H\" or \"smooth\"", &w);
    if (!st) {
        a->c->given.road_class = w == 8 ? 'S' : a->v->string[0];
        a->dirty |= DIRTY_ROAD;
    }
    return st;
}

static vbi_status set_solver(ap *a, double x)
{
    (void)x;
    static const char *const solvers[] = {"modal", "fem", NULL};
    int w;
    vbi_status st = check_word(a, solvers, "\"modal\" or \"fem\"", &w);
    if (!st)
        a->c->analysis.solver = w == 0 ? VBI_SOLVER_MODAL : VBI_SOLVER_FEM;
    return st;
}

static vbi_status set_contact(ap *a, double x)
{
    (void)x;
    static const char *const laws[] = {"compression_only", "linear", NULL};
    int w;
    vbi_status st = check_word(a, laws, "\"compression_only\" or \"linear\"", &w);
    if (!st)
        a->c->analysis.contact = w == 0 ? VBI_CONTACT_COMPRESSION_ONLY : VBI_CONTACT_LINEAR;
    return st;
}

static vbi_status set_modes(ap *a, double x)
{
    (void)x;
    const vbi_job_value *v = a->v;
    if (v->is_string && !strcmp(v->string, "auto"))
        a->c->analysis.modes = 0;
    else if (!v->is_string && v->number == floor(v->number) && v->number >= 1 &&
             v->number <= 10000)
        a->c->analysis.modes = (int)v->number;
    else
        return fail_value(a, "a number of modes from 1 to 10000, or \"auto\"");
    return VBI_OK;
}

/* ---- the table -------------------------------------------------------------------- */

/* Which array an index of a pattern counts in, so that it can be bounded
 * (a study varies existing elements; it does not append). */
enum {
    C_NONE, C_SPANS, C_SUPPORTS, C_SEGMENTS, C_TWO, C_BODIES, C_AXLES, C_LINKS, C_FEATURES,
    C_POINTS, C_SPEED_POINTS
};

/* "V." stands for the vehicle ("vehicle" or "vehicles.N"), "#" for an index. */
typedef struct apply_key {
    const char *pattern;
    int field; /* io_field_id checked before the setter; -1: the setter checks */
    int count; /* what the pattern's index counts (C_...)                     */
    setter set;
} apply_key;

static const apply_key apply_keys[] = {
    {"bridge.spans.#", F_SPAN, C_SPANS, set_span},
    {"bridge.elements_per_span", F_ELEMENTS, C_NONE, set_elements},
    {"bridge.EI", F_EI, C_NONE, set_EI},
    {"bridge.EI.#", F_EI, C_SPANS, set_EI_i},
    {"bridge.E", F_E, C_NONE, set_E},
    {"bridge.E.#", F_E, C_SPANS, set_E_i},
    {"bridge.I", F_I, C_NONE, set_I},
    {"bridge.I.#", F_I, C_SPANS, set_I_i},
    {"bridge.mass_per_length", F_MASS_PER_LENGTH, C_NONE, set_mass},
    {"bridge.mass_per_length.#", F_MASS_PER_LENGTH, C_SPANS, set_mass_i},
    {"bridge.damping.ratio", F_DAMPING_RATIO, C_NONE, set_ratio},
    {"bridge.damping.ratio.#", F_DAMPING_RATIO, C_TWO, set_ratio_i},
    {"bridge.damping.modes.#", -1, C_TWO, set_damping_mode},
    {"bridge.supports.#", -1, C_SUPPORTS, set_support},
    {"bridge.supports.#.type", -1, C_SUPPORTS, set_support_type},
    {"bridge.supports.#.k_vertical", F_K_VERTICAL, C_SUPPORTS, set_k_vertical},
    {"bridge.supports.#.k_rotation", F_K_ROTATION, C_SUPPORTS, set_k_rotation},
    {"bridge.section.I", F_SECTION_I, C_NONE, set_section_I},
    {"bridge.section.z_top", F_Z_TOP, C_NONE, set_z_top},
    {"bridge.section.z_bottom", F_Z_BOTTOM, C_NONE, set_z_bottom},
    {"bridge.segments.#.from", F_SEG_FROM, C_SEGMENTS, set_seg_from},
    /* "to" is above "from": checked with the segment (segment_check) */
    {"bridge.segments.#.to", -1, C_SEGMENTS, set_seg_to},
    {"bridge.segments.#.EI_factor", F_SEG_FACTOR, C_SEGMENTS, set_seg_EI},
    {"bridge.segments.#.mass_factor", F_SEG_FACTOR, C_SEGMENTS, set_seg_mass},
    {"V.bodies.#.mass", F_BODY_MASS, C_BODIES, set_body_mass},
    {"V.bodies.#.pitch_inertia", F_PITCH, C_BODIES, set_pitch},
    {"V.bodies.#.x", F_BODY_X, C_BODIES, set_body_x},
    {"V.axles.#.x", F_AXLE_X, C_AXLES, set_axle_x},
    {"V.axles.#.load", F_AXLE_LOAD, C_AXLES, set_axle_load},
    {"V.axles.#.mass", F_AXLE_MASS, C_AXLES, set_axle_mass},
    {"V.axles.#.tyre_k", F_TYRE_K, C_AXLES, set_tyre_k},
    {"V.axles.#.tyre_c", F_TYRE_C, C_AXLES, set_tyre_c},
    {"V.axles.#.suspension.k", F_SPRING_K, C_AXLES, set_susp_k},
    {"V.axles.#.suspension.c", F_DAMPER_C, C_AXLES, set_susp_c},
    {"V.links.#.x", F_LINK_X, C_LINKS, set_link_x},
    {"V.links.#.k", F_SPRING_K, C_LINKS, set_link_k},
    {"V.links.#.c", F_DAMPER_C, C_LINKS, set_link_c},
    {"V.axle_load_kN", F_AXLE_LOAD_KN, C_NONE, set_axle_load_kN},
    {"V.start", F_START, C_NONE, set_start},
    {"V.speed", F_SPEED, C_NONE, set_speed},
    {"V.speed_kmh", F_SPEED_KMH, C_NONE, set_speed_kmh},
    {"V.direction", -1, C_NONE, set_direction},
    {"V.acceleration", F_ACCELERATION, C_NONE, set_acceleration},
    {"V.bodies.#.height", F_BODY_HEIGHT, C_BODIES, set_body_height},
    {"V.speed_profile.#.x", F_PROFILE_X, C_SPEED_POINTS, set_profile_x},
    {"V.speed_profile.#.speed_kmh", F_PROFILE_SPEED_KMH, C_SPEED_POINTS, set_profile_speed},
    {"road.class", -1, C_NONE, set_class},
    {"road.Gd_n0", F_GD_N0, C_NONE, set_gd},
    {"road.waviness", F_WAVINESS, C_NONE, set_waviness},
    {"road.band.#", F_BAND, C_TWO, set_band_i},
    {"road.seed", F_SEED, C_NONE, set_seed},
    {"road.moving_average", F_MOVING_AVERAGE, C_NONE, set_moving_average},
    {"road.spacing", F_SPACING, C_NONE, set_spacing},
    {"road.approach_length", F_APPROACH, C_NONE, set_approach},
    {"road.features.#.x", F_FEAT_X, C_FEATURES, set_feat_x},
    {"road.features.#.height", F_FEAT_HEIGHT, C_FEATURES, set_feat_height},
    {"road.features.#.length", F_FEAT_LENGTH, C_FEATURES, set_feat_length},
    {"analysis.speed_kmh", F_SPEED_KMH, C_NONE, set_an_speed_kmh},
    {"analysis.speed", F_SPEED, C_NONE, set_an_speed},
    {"analysis.dt", F_DT, C_NONE, set_dt},
    {"analysis.solver", -1, C_NONE, set_solver},
    {"analysis.modes", -1, C_NONE, set_modes},
    {"analysis.contact", -1, C_NONE, set_contact},
    {"analysis.free_vibration", F_FREE_VIBRATION, C_NONE, set_free_vibration},
    {"analysis.daf_point", F_DAF_POINT, C_NONE, set_daf_point},
    {"output.points.#", F_POINT, C_POINTS, set_point_i},
    {"fatigue.detail_category", F_DETAIL, C_NONE, set_detail},
    {"fatigue.gamma_Mf", F_GAMMA_MF, C_NONE, set_gamma_Mf},
    {"codes.joint_distance", F_JOINT, C_NONE, set_joint},
};

/* The vehicle a path names and the rest of the path after it: "vehicle.x"
 * on a case with one "vehicle", "vehicles.1.x" on one with "vehicles". */
static int vehicle_of(const vbi_case *c, const char *path, const char **rest)
{
    for (int i = 0; i < c->n_vehicles; i++) {
        const size_t n = strlen(c->vehicles[i].key);
        if (n && !strncmp(path, c->vehicles[i].key, n) && path[n] == '.') {
            *rest = path + n + 1;
            return i;
        }
    }
    return -1;
}

/* Match `path` against `pattern` ("#": a decimal index, stored in idx). */
static int match(const char *pattern, const char *path, int *idx)
{
    int k = 0;
    const char *p = pattern, *q = path;
    while (*p && *q) {
        if (p[0] == '#') {
            if (*q < '0' || *q > '9') /* "01" is element 1, as --set reads it */
                return 0;
            long v = 0;
            while (*q >= '0' && *q <= '9' && v < 1000000)
                v = v * 10 + (*q++ - '0');
            if (k < 3)
                idx[k++] = (int)v;
            p++;
        } else {
            if (*p != *q)
                return 0;
            p++;
            q++;
        }
    }
    return !*p && !*q;
}

static int count_of(const vbi_case *c, int vi, int what)
{
    const vbi_vehicle_params *v = vi >= 0 ? &c->vehicles[vi] : NULL;
    switch (what) {
    case C_SPANS: return c->bridge.n_spans;
    case C_SUPPORTS: return c->bridge.n_spans + 1;
    case C_SEGMENTS: return c->bridge.n_segments;
    case C_TWO: return 2;
    case C_BODIES: return v ? v->n_bodies : 0;
    case C_AXLES: return v ? v->n_axles : 0;
    case C_LINKS: return v ? v->n_links : 0;
    case C_FEATURES: return c->road.n_features;
    case C_POINTS: return c->analysis.n_points;
    case C_SPEED_POINTS: return v ? v->n_speed_points : 0;
    default: return 1;
    }
}

/* The table entry of `path` on case c, with its vehicle and indices; NULL
 * with the reason in why. */
static const apply_key *lookup(const vbi_case *c, const char *path, int *vi, int *idx,
                               const char **why)
{
    const char *rest = path;
    *vi = -1;
    *why = "is not a key a study can vary (the keys are listed in vbi help config)";
    if (!strncmp(path, "vehicle", 7)) {
        *vi = vehicle_of(c, path, &rest);
        if (*vi < 0)
            return NULL;
    }
    for (size_t k = 0; k < sizeof apply_keys / sizeof *apply_keys; k++) {
        const char *pat = apply_keys[k].pattern;
        const int vk = pat[0] == 'V' && pat[1] == '.';
        if (vk != (*vi >= 0) || !match(vk ? pat + 2 : pat, rest, idx))
            continue;
        if (apply_keys[k].count != C_NONE && idx[0] >= count_of(c, *vi, apply_keys[k].count)) {
            *why = "is no element of the case (a study varies the elements there are)";
            return NULL;
        }
        return &apply_keys[k];
    }
    return NULL;
}

vbi_status io_apply_path_check(const vbi_case *c, const char *path, vbi_error *err)
{
    int vi, idx[3] = {0, 0, 0};
    const char *why;
    if (lookup(c, path, &vi, idx, &why))
        return VBI_OK;
    return vbi_error_set(err, VBI_ECONFIG, "%s", why);
}

/* ---- what the reader derives ------------------------------------------------------- */

static double bridge_length(const vbi_bridge_params *b)
{
    double L = 0;
    for (int j = 0; j < b->n_spans; j++)
        L += b->span_length[j];
    return L;
}

/* read_segment's checks of segment k on the struct (src/io/config.c). */
static vbi_status segment_check(const ap *a, int k)
{
    const vbi_bridge_params *p = &a->c->bridge;
    const vbi_segment *g = &p->segments[k];
    char path[VBI_PATH_SIZE], got[64];
    /* the span holding from (span_of in src/io/config.c) */
    double x0 = 0, x1 = 0;
    int j = 0;
    for (double s = 0; j < p->n_spans; j++) {
        x0 = s;
        x1 = s + p->span_length[j];
        if (g->from < x1 || j == p->n_spans - 1)
            break;
        s = x1;
    }
    const double tol = 1e-12 * (x1 > 0 ? x1 : 1);
    if (!(g->to > g->from) || g->to > 1e7) {
        snprintf(path, sizeof path, "bridge.segments.%d.to", k);
        io_number_text(g->to, got, sizeof got);
        return fail_at(a, path, got, "must be %s", "a position in m beyond from");
    }
    if (g->from >= x1 - tol || g->to > x1 + tol) {
        const int at_from = g->from >= x1 - tol;
        snprintf(path, sizeof path, "bridge.segments.%d.%s", k, at_from ? "from" : "to");
        io_number_text(at_from ? g->from : g->to, got, sizeof got);
        return fail_at(a, path, got,
                       "the segment must lie within one span (span %d is [%.17g, %.17g] m)", j,
                       x0, x1);
    }
    for (int i = 0; i < k; i++)
        if (fmax(g->from, p->segments[i].from) < fmin(g->to, p->segments[i].to)) {
            snprintf(path, sizeof path, "bridge.segments.%d", k);
            return fail_at(a, path, "an object", "overlaps segment %d ([%.17g, %.17g] m)", i,
                           p->segments[i].from, p->segments[i].to);
        }
    return VBI_OK;
}

/* The bridge: elements, EI from E and I, calibration modes, segments. */
static vbi_status derive_bridge(const ap *a)
{
    vbi_bridge_params *p = &a->c->bridge;
    vbi_case_given *g = &a->c->given;
    char got[64];
    if ((a->dirty & DIRTY_ELEMENTS) && (long)p->elements_per_span * p->n_spans > VBI_MAX_ELEMENTS) {
        io_number_text(p->elements_per_span, got, sizeof got);
        return fail_at(a, "bridge.elements_per_span", got,
                       "%d spans of this many elements exceed the limit of %d elements",
                       p->n_spans, VBI_MAX_ELEMENTS);
    }
    if (g->E_given != g->I_given)
        return fail_at(a, g->E_given ? "bridge.I" : "bridge.E", NULL,
                       "missing: give EI (N m^2), or E (Pa) and I (m^4)");
    if (g->E_given)
        for (int i = 0; i < p->n_spans; i++)
            p->EI[i] = g->E_span[i] * g->I_span[i];
    if ((a->dirty & DIRTY_DAMPING_MODES) && p->damping_modes[0] == p->damping_modes[1])
        return fail_at(a, "bridge.damping.modes", "an array of 2",
                       "the two calibration modes must differ");
    if (a->dirty & DIRTY_SEGMENTS)
        for (int k = 0; k < p->n_segments; k++) {
            vbi_status st = segment_check(a, k);
            if (st)
                return st;
        }
    return VBI_OK;
}

/* The road: Gd(n0) from the class, an explicit Gd_n0 or a draw within the
 * class (read_road), and the band's order. */
static vbi_status derive_road(const ap *a)
{
    vbi_case *c = a->c;
    const vbi_case_given *g = &c->given;
    if (a->dirty & DIRTY_ROAD) {
        const char cls = g->road_class;
        const int letter = cls && cls != 'S';
        double gd = 0;
        if (letter && vbi_road_class_gd(cls, &gd, NULL, NULL, NULL) != VBI_OK)
            return fail_at(a, "road.class", NULL,
                           "must be an ISO 8608 class \"A\" to \"H\" or \"smooth\"");
        if (g->has_gd) {
            if (cls == 'S')
                return fail_at(a, "road.Gd_n0", NULL,
                               "conflicts with \"class\": \"smooth\"; remove one of them");
            gd = g->gd_n0;
        }
        if (c->road_gd_random && (!letter || g->has_gd))
            return fail_at(a, "road.gd_n0_random", NULL,
                           "needs a class letter (and no Gd_n0) to draw Gd(n0) within the class");
        c->road.gd_n0 = gd;
        c->road_class = letter && !g->has_gd ? cls : 0;
        if (c->road_gd_random) {
            vbi_status st = vbi_road_class_gd_random(cls, c->road.seed, &c->road.gd_n0, a->err);
            if (st)
                return st;
        }
        if (c->road.file_n > 0 && c->road.gd_n0 > 0)
            return fail_at(a, "road.file", NULL,
                           "a profile file replaces the random profile: leave class absent or "
                           "\"smooth\" and give no Gd_n0");
    }
    if ((a->dirty & DIRTY_BAND) && !(c->road.band[0] < c->road.band[1])) {
        char g0[64], g1[64];
        io_number_text(c->road.band[0], g0, sizeof g0);
        io_number_text(c->road.band[1], g1, sizeof g1);
        return fail_at(a, "road.band", NULL,
                       "must be increasing: [n1, n2] with n1 < n2 in cycles/m (got [%s, %s])",
                       g0, g1);
    }
    return VBI_OK;
}

/* The DAF point, the output points, the vehicles' speed and start, and the
 * profile file's slack (the end of doc_to_case). */
static vbi_status derive_motion(const ap *a)
{
    vbi_case *c = a->c;
    const vbi_case_given *g = &c->given;
    const double L = bridge_length(&c->bridge);
    char got[64], path[VBI_PATH_SIZE];
    if (g->daf_point_default) {
        c->analysis.daf_point = c->bridge.span_length[0] / 2;
    } else if (c->analysis.daf_point > L) {
        io_number_text(c->analysis.daf_point, got, sizeof got);
        return fail_at(a, "analysis.daf_point", got, "must lie on the bridge, 0 to %.17g m", L);
    }
    for (int i = 0; i < c->analysis.n_points; i++)
        if (c->analysis.points[i] > L) {
            snprintf(path, sizeof path, "output.points.%d", i);
            io_number_text(c->analysis.points[i], got, sizeof got);
            return fail_at(a, path, got, "must lie on the bridge, 0 to %.17g m", L);
        }
    for (int i = 0; i < c->n_vehicles; i++) {
        vbi_vehicle_params *v = &c->vehicles[i];
        if (g->start_from_approach[i])
            v->start = g->approach_length;
        if (g->speed_from_analysis[i])
            v->speed = g->speed;
        /* read_speed_profile's order and resolve_vehicles' speed at the start */
        for (int k = 1; k < v->n_speed_points; k++)
            if (!(v->speed_points[k].x > v->speed_points[k - 1].x)) {
                snprintf(path, sizeof path, "%s.speed_profile.%d.x", v->key, k);
                io_number_text(v->speed_points[k].x, got, sizeof got);
                return fail_at(a, path, got,
                               "positions must increase: this point must lie beyond the "
                               "previous one (x = %.17g m)",
                               v->speed_points[k - 1].x);
            }
        if (v->n_speed_points > 0)
            v->speed = vbi_vehicle_speed_at_start(v);
    }
    /* resolve_vehicles' check that each vehicle gets off the bridge */
    for (int i = 0; i < c->n_vehicles; i++) {
        char key[64];
        vbi_error e;
        vbi_error_clear(&e);
        if (vbi_vehicle_motion_check(&c->vehicles[i], L, key, sizeof key, &e)) {
            snprintf(path, sizeof path, "%s.%s", c->vehicles[i].key, key);
            return fail_at(a, path, NULL, "%s", e.msg);
        }
    }
    if (c->road.file_n > 0)
        c->road.file_slack = vbi_case_road_margin(c) + 1e-6;
    return VBI_OK;
}

/* A case built by hand: everything as it stands (see vbi_case_given). */
static void given_from_case(vbi_case *c)
{
    vbi_case_given *g = &c->given;
    memset(g, 0, sizeof *g);
    g->known = 1;
    g->road_class = c->road_class;
    g->has_gd = !c->road_class && c->road.gd_n0 > 0;
    g->gd_n0 = c->road.gd_n0;
    /* NaN: a DAF point still to be chosen is the mid-point of span 0 */
    g->daf_point_default = isnan(c->analysis.daf_point);
}

vbi_status vbi_case_apply(vbi_case *c, const vbi_job_value *values, int n_values,
                          const vbi_doc *doc, vbi_error *err)
{
    if (!c->given.known)
        given_from_case(c);
    ap a = {c, doc, values, n_values, NULL, NULL, -1, {0, 0, 0}, 0, err};
    for (int i = 0; i < n_values; i++) {
        a.v = &values[i];
        const char *why;
        const apply_key *k = lookup(c, a.v->path, &a.vi, a.idx, &why);
        if (!k)
            return vbi_error_set(err, VBI_ECONFIG, "--set: %s: %s", a.v->path, why);
        a.veh = a.vi >= 0 ? &c->vehicles[a.vi] : NULL;
        double x = 0;
        vbi_status st = k->field >= 0 ? check_field(&a, (io_field_id)k->field, &x) : VBI_OK;
        if (!st)
            st = k->set(&a, x);
        if (st)
            return st;
    }
    vbi_status st = derive_bridge(&a);
    if (!st)
        st = derive_road(&a);
    if (!st)
        st = derive_motion(&a);
    return st;
}
