/* The apply step of studies (src/io/apply.c, issue 10 point 4): a job's
 * values set on a copy of the validated base case give the case the
 * document route gives -- the document cloned, the values set as --set sets
 * them, the whole case validated again, which is what every job did before
 * -- byte for byte, for a value of every key the table has and for the
 * derived fields (speed from speed_kmh, EI from E and I, Gd(n0) from the
 * class and its draw, the DAF point from the spans, the vehicles' start
 * from the run-up, segment factors). Bad values give the document route's
 * messages; keys the table lacks (a vehicle template, a name) are built by
 * the document route, as before; and a study runs from a case alone, with
 * no document left. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "vbi/config.h"

/* Two spans, E and I, a spring support, a section, a segment, a class
 * letter drawn within its class, a feature, output points and fatigue; the
 * DAF point left to its default. */
static const char doc_a[] =
    "{ \"bridge\": { \"spans\": [24.5, 30.25], \"elements_per_span\": 12, \"E\": 3.5e10, "
    "\"I\": [0.8, 0.95], \"mass_per_length\": [4200, 4650], "
    "\"damping\": { \"ratio\": [0.021, 0.034], \"modes\": [1, 3] }, "
    "\"supports\": [\"pinned\", { \"type\": \"spring\", \"k_vertical\": 2.5e9 }, \"pinned\"], "
    "\"section\": { \"I\": 0.8, \"z_top\": 0.65, \"z_bottom\": -0.9 }, "
    "\"segments\": [ { \"from\": 3.5, \"to\": 8.25, \"EI_factor\": 1.35, \"mass_factor\": 1.1 } ] "
    "}, \"vehicle\": { \"bodies\": [ { \"name\": \"body\", \"mass\": 18250, \"pitch_inertia\": "
    "7.3e4, \"x\": 2.4 } ], \"axles\": [ { \"x\": 0, \"mass\": 1350, \"tyre_k\": 3.1e6, "
    "\"tyre_c\": 1200, \"suspension\": { \"body\": \"body\", \"k\": 1.8e6, \"c\": 2.7e4 } }, "
    "{ \"x\": 4.85, \"mass\": 1350, \"tyre_k\": 3.1e6, \"suspension\": { \"body\": \"body\", "
    "\"k\": 1.8e6, \"c\": 2.7e4 } } ], \"axle_load_kN\": 95 }, "
    "\"road\": { \"class\": \"B\", \"gd_n0_random\": true, \"seed\": 11, \"approach_length\": "
    "12.5, \"band\": [0.02, 8], \"features\": [ { \"type\": \"bump\", \"x\": 5, \"length\": 0.6, "
    "\"height\": 0.015 } ] }, "
    "\"analysis\": { \"speed_kmh\": 72.5, \"dt\": 0.002, \"modes\": 6, \"free_vibration\": 0.2 }, "
    "\"output\": { \"points\": [10.25, 40] }, \"fatigue\": { \"detail_category\": 80 } }";

/* Two vehicles, one with its own speed and start, one from the analysis and
 * the run-up; EI; a class with an explicit Gd_n0; an explicit DAF point. */
static const char doc_b[] =
    "{ \"bridge\": { \"spans\": [32.5], \"EI\": 2.9e10, \"mass_per_length\": 4200 }, "
    "\"vehicles\": [ { \"axles\": [ { \"x\": 0, \"load\": 85000 }, { \"x\": 3.6, \"load\": "
    "92000 } ], \"speed\": 19.5, \"start\": 4.5 }, "
    "{ \"axles\": [ { \"x\": 0, \"mass\": 1200, \"tyre_k\": 2.4e6 } ] } ], "
    "\"road\": { \"class\": \"C\", \"Gd_n0\": 1.9e-4, \"approach_length\": 7.25 }, "
    "\"analysis\": { \"speed\": 23.75, \"daf_point\": 14.5, \"solver\": \"fem\" }, "
    "\"codes\": { \"joint_distance\": 3.5 } }";

static vbi_doc *parse(const char *text)
{
    vbi_doc *d = NULL;
    vbi_error e;
    if (vbi_doc_parse(text, "case.json", ".", &d, &e)) {
        fprintf(stderr, "parse: %s\n", e.msg);
        return NULL;
    }
    return d;
}

static vbi_job_value num(const char *path, double x)
{
    vbi_job_value v;
    memset(&v, 0, sizeof v);
    snprintf(v.path, sizeof v.path, "%s", path);
    v.number = x;
    return v;
}

static vbi_job_value str(const char *path, const char *s)
{
    vbi_job_value v = num(path, 0);
    v.is_string = 1;
    snprintf(v.string, sizeof v.string, "%s", s);
    return v;
}

/* The document route, as every job made its case before: clone, set,
 * validate the whole case again. */
static vbi_status doc_route(const vbi_doc *doc, const vbi_job_value *v, int n, vbi_case *c,
                            vbi_error *e)
{
    vbi_doc *d;
    vbi_status st = vbi_doc_clone(doc, &d, e);
    for (int i = 0; i < n && !st; i++)
        st = v[i].is_string ? vbi_doc_set_string(d, v[i].path, v[i].string, e)
                            : vbi_doc_set_number(d, v[i].path, v[i].number, e);
    if (!st)
        st = vbi_doc_case_only(d, c, e);
    vbi_doc_destroy(d);
    return st;
}

/* Which part of the case differs (for the message of a failed check). */
static const char *first_difference(const vbi_case *a, const vbi_case *b)
{
#define PART(m)                                          \
    if (memcmp(&a->m, &b->m, sizeof a->m) != 0)          \
        return #m;
    PART(bridge)
    PART(n_vehicles)
    PART(vehicles)
    PART(road)
    PART(road_class)
    PART(road_gd_random)
    PART(analysis)
    PART(given)
#undef PART
    return memcmp(a, b, sizeof *a) ? "padding" : NULL;
}

/* Apply `v` (n values) to the base case of `text` and compare with the
 * document route: both succeed and the cases are the same bytes. */
static void same_case(const char *text, const vbi_job_value *v, int n)
{
    vbi_doc *doc = parse(text);
    CHECK(doc != NULL);
    if (!doc)
        return;
    vbi_error e1, e2;
    vbi_case *base = calloc(1, sizeof *base), *ref = calloc(1, sizeof *ref),
             *got = calloc(1, sizeof *got);
    CHECK(base && ref && got);
    if (base && ref && got && vbi_doc_to_case(doc, base, &e1) == VBI_OK) {
        const vbi_status sr = doc_route(doc, v, n, ref, &e1);
        CHECK_INT(vbi_case_copy(got, base, &e2), VBI_OK);
        const vbi_status sg = vbi_case_apply(got, v, n, doc, &e2);
        CHECK_INT(sr, VBI_OK);
        CHECK_INT(sg, VBI_OK);
        if (sr || sg)
            fprintf(stderr, "  %s: %s | %s\n", v[0].path, sr ? e1.msg : "", sg ? e2.msg : "");
        if (!sr && !sg) {
            const char *diff = first_difference(ref, got);
            if (diff)
                fprintf(stderr, "  %s%s: the cases differ in %s\n", v[0].path,
                        n > 1 ? " (and more)" : "", diff);
            CHECK(diff == NULL);
            vbi_case_free(ref);
        }
        vbi_case_free(got);
        vbi_case_free(base);
    } else {
        CHECK(0);
    }
    free(base);
    free(ref);
    free(got);
    vbi_doc_destroy(doc);
}

/* Both routes refuse `v` with the same message; it contains `want`. */
static void same_error(const char *text, const vbi_job_value *v, int n, const char *want)
{
    vbi_doc *doc = parse(text);
    CHECK(doc != NULL);
    if (!doc)
        return;
    vbi_error e1, e2;
    vbi_error_clear(&e1);
    vbi_error_clear(&e2);
    vbi_case *base = calloc(1, sizeof *base), *ref = calloc(1, sizeof *ref),
             *got = calloc(1, sizeof *got);
    CHECK(base && ref && got);
    if (base && ref && got && vbi_doc_to_case(doc, base, &e1) == VBI_OK) {
        const vbi_status sr = doc_route(doc, v, n, ref, &e1);
        CHECK_INT(vbi_case_copy(got, base, &e2), VBI_OK);
        const vbi_status sg = vbi_case_apply(got, v, n, doc, &e2);
        CHECK_INT(sr, VBI_ECONFIG);
        CHECK_INT(sg, VBI_ECONFIG);
        if (strcmp(e1.msg, e2.msg) != 0)
            fprintf(stderr, "  document route: %s\n  apply step:     %s\n", e1.msg, e2.msg);
        CHECK(strcmp(e1.msg, e2.msg) == 0);
        CHECK_STR_CONTAINS(e2.msg, want);
        if (!sr)
            vbi_case_free(ref);
        vbi_case_free(got);
        vbi_case_free(base);
    } else {
        CHECK(0);
    }
    free(base);
    free(ref);
    free(got);
    vbi_doc_destroy(doc);
}

/* One value of every key of the table, each alone, on the case it fits. */
static void test_every_key_as_the_document_route(void)
{
    const vbi_job_value a[] = {
        num("analysis.speed_kmh", 97.25),          num("analysis.speed", 31.5),
        num("vehicle.speed_kmh", 55.5),            num("vehicle.speed", 17.25),
        num("vehicle.start", 3.75),                num("road.approach_length", 22.5),
        num("bridge.E", 2.1e11),                   num("bridge.I.1", 0.92),
        num("bridge.I", 0.66),                     num("bridge.I.0", 0.71),
        num("bridge.EI", 4.7e10),                  num("bridge.spans.0", 26.75),
        num("bridge.spans.1", 33.5),               num("bridge.elements_per_span", 15),
        num("bridge.mass_per_length", 3925),       num("bridge.mass_per_length.1", 4725),
        num("bridge.damping.ratio", 0.027),        num("bridge.damping.ratio.1", 0.045),
        num("bridge.damping.modes.1", 2),          num("bridge.supports.1.k_vertical", 3.3e9),
        num("bridge.supports.1.k_rotation", 4.1e8), str("bridge.supports.0", "fixed"),
        str("bridge.supports.1.type", "spring"),
        num("bridge.section.I", 0.77),             num("bridge.section.z_top", 0.72),
        num("bridge.section.z_bottom", -0.85),     num("bridge.segments.0.EI_factor", 1.62),
        num("bridge.segments.0.mass_factor", 0.93), num("bridge.segments.0.from", 4.25),
        num("bridge.segments.0.to", 9.5),          num("vehicle.bodies.0.mass", 19500),
        num("vehicle.bodies.0.pitch_inertia", 8.1e4), num("vehicle.bodies.0.x", 2.65),
        num("vehicle.axles.1.x", 5.15),            num("vehicle.axles.0.mass", 1420),
        num("vehicle.axles.0.tyre_k", 3.4e6),      num("vehicle.axles.1.tyre_c", 900),
        num("vehicle.axles.1.suspension.k", 2.1e6), num("vehicle.axles.0.suspension.c", 3.1e4),
        num("vehicle.axle_load_kN", 112.5),        str("vehicle.direction", "-x"),
        str("road.class", "D"),                    num("road.seed", 29),
        num("road.waviness", 2.35),                num("road.band.1", 6.5),
        num("road.band.0", 0.015),                 num("road.moving_average", 0.31),
        num("road.spacing", 0.02),                 num("road.features.0.height", 0.021),
        num("road.features.0.x", 6.5),             num("road.features.0.length", 0.85),
        num("analysis.dt", 0.0015),                str("analysis.solver", "fem"),
        str("analysis.modes", "auto"),             num("analysis.modes", 8),
        str("analysis.contact", "linear"),         num("analysis.free_vibration", 0.35),
        num("analysis.daf_point", 18.5),           num("output.points.1", 45.5),
        num("fatigue.detail_category", 90),        num("fatigue.gamma_Mf", 1.35),
        num("codes.joint_distance", 2.5),          num("output.points.01", 12.75),
    };
    for (size_t i = 0; i < sizeof a / sizeof *a; i++)
        same_case(doc_a, &a[i], 1);
    const vbi_job_value b[] = {
        num("road.Gd_n0", 2.2e-4),        str("road.class", "B"),
        num("vehicles.0.speed_kmh", 80),  num("vehicles.1.speed", 21),
        num("analysis.speed", 27.5),      num("analysis.speed_kmh", 66),
        num("vehicles.0.start", 9),       num("road.approach_length", 3),
        num("bridge.EI", 3.3e10),         num("bridge.spans.0", 40.5),
        num("vehicles.0.axles.1.load", 99000), str("vehicles.0.direction", "-x"),
        num("vehicles.1.axles.0.mass", 1333), num("analysis.daf_point", 30),
        str("analysis.solver", "modal"),
    };
    for (size_t i = 0; i < sizeof b / sizeof *b; i++)
        same_case(doc_b, &b[i], 1);
}

/* The derived fields by name, on top of the byte comparison above: a grid
 * value of speed_kmh is the vehicle's speed in m/s, E gives EI = E I, a
 * class gives its Gd(n0) drawn within the class from the seed, and a
 * segment factor reaches the assembled elements' EI. */
static void test_derived_fields(void)
{
    vbi_doc *doc = parse(doc_a);
    CHECK(doc != NULL);
    if (!doc)
        return;
    vbi_case *base = calloc(1, sizeof *base), *c = calloc(1, sizeof *c);
    vbi_error e;
    CHECK(base && c);
    if (!base || !c || vbi_doc_to_case(doc, base, &e) != VBI_OK) {
        CHECK(0);
        free(base);
        free(c);
        vbi_doc_destroy(doc);
        return;
    }
    const vbi_job_value v[] = {num("analysis.speed_kmh", 97.25), num("bridge.E", 2.1e11),
                               str("road.class", "D"), num("bridge.segments.0.EI_factor", 1.62)};
    CHECK_INT(vbi_case_copy(c, base, &e), VBI_OK);
    CHECK_INT(vbi_case_apply(c, v, 4, doc, &e), VBI_OK);
    CHECK_NEAR(c->vehicles[0].speed, 97.25 / 3.6, 0);
    CHECK_NEAR(c->bridge.EI[0], 2.1e11 * 0.8, 0);
    CHECK_NEAR(c->bridge.EI[1], 2.1e11 * 0.95, 0);
    double gd;
    CHECK_INT(vbi_road_class_gd_random('D', 11, &gd, &e), VBI_OK);
    CHECK_NEAR(c->road.gd_n0, gd, 0);
    CHECK_INT(c->road_class, 'D');
    vbi_bridge *b = NULL;
    CHECK_INT(vbi_bridge_create(&c->bridge, &b, &e), VBI_OK);
    if (b) {
        /* elements wholly inside the segment [3.5, 8.25] m of span 0 carry
         * EI x factor, the others of span 0 EI: the same products, left to
         * right, as the reader and the assembly form them, so exactly */
        int inside = 0;
        for (int k = 0; k < b->n_elements; k++) {
            const double x0 = b->x_node[k], x1 = b->x_node[k + 1];
            if (x0 >= 3.5 && x1 <= 8.25) {
                inside++;
                CHECK_NEAR(b->el_EI[k], 2.1e11 * 0.8 * 1.62, 0);
            } else if (x1 <= 24.5) {
                CHECK_NEAR(b->el_EI[k], 2.1e11 * 0.8, 0);
            }
        }
        CHECK(inside >= 2);
        vbi_bridge_destroy(b);
    }
    vbi_case_free(c);
    vbi_case_free(base);
    free(base);
    free(c);
    vbi_doc_destroy(doc);
}

/* Values that only make sense together, and a typical grid cell. */
static void test_values_together(void)
{
    /* E and I on a file with EI: one rounding of the product either way */
    const vbi_job_value ei[] = {num("bridge.E", 2.1e11), num("bridge.I", 0.3)};
    same_case(doc_b, ei, 2);
    /* ... and EI back on a file with E and I */
    const vbi_job_value back[] = {num("bridge.E", 2.1e11), num("bridge.EI", 5.5e10)};
    same_case(doc_a, back, 2);
    const vbi_job_value cell[] = {num("analysis.speed_kmh", 40), str("road.class", "A"),
                                  num("road.seed", 3)};
    same_case(doc_a, cell, 3);
    /* a segment moved as a whole, and a span shortened under the DAF point's
     * default */
    const vbi_job_value seg[] = {num("bridge.segments.0.from", 12), num("bridge.segments.0.to", 20),
                                 num("bridge.spans.0", 21)};
    same_case(doc_a, seg, 3);
    const vbi_job_value both[] = {num("vehicles.1.speed_kmh", 50), num("analysis.speed", 12.5)};
    same_case(doc_b, both, 2);
}

/* Values the document route refuses are refused with its message. */
static void test_errors_as_the_document_route(void)
{
    vbi_job_value v[2];
    v[0] = num("analysis.modes", 3.5); /* a Sobol value between two integers */
    same_error(doc_a, v, 1, "--set: analysis.modes: must be a number of modes");
    v[0] = num("bridge.elements_per_span", 12.5);
    same_error(doc_a, v, 1, "--set: bridge.elements_per_span: must be an integer");
    v[0] = num("road.seed", 2.5);
    same_error(doc_a, v, 1, "--set: road.seed: must be an integer seed");
    v[0] = num("analysis.dt", -0.001);
    same_error(doc_a, v, 1, "(got -0.001)");
    v[0] = str("analysis.speed_kmh", "fast");
    same_error(doc_a, v, 1, "(got \"fast\")");
    v[0] = num("road.class", 3);
    same_error(doc_a, v, 1, "--set: road.class: must be a string (got 3)");
    /* checks of several keys: the file of the key named, or --set */
    v[0] = num("bridge.spans.0", 9); /* output point 40 m beyond 9 + 30.25 */
    same_error(doc_a, v, 1, "case.json: output.points.1: must lie on the bridge");
    v[0] = num("bridge.spans.0", 8); /* the segment ends at 8.25 */
    same_error(doc_a, v, 1, "case.json: bridge.segments.0.to: the segment must lie within one span");
    v[0] = num("bridge.segments.0.to", 3);
    same_error(doc_a, v, 1, "--set: bridge.segments.0.to: must be a position in m beyond from");
    v[0] = num("road.band.0", 9);
    same_error(doc_a, v, 1, "road.band: must be increasing");
    v[0] = num("bridge.damping.modes.1", 1);
    same_error(doc_a, v, 1, "the two calibration modes must differ");
    v[0] = str("road.class", "smooth"); /* gd_n0_random needs a letter */
    same_error(doc_a, v, 1, "road.gd_n0_random: needs a class letter");
    v[0] = num("analysis.daf_point", 40);
    same_error(doc_b, v, 1, "--set: analysis.daf_point: must lie on the bridge, 0 to 32.5 m");
    v[0] = num("bridge.spans.0", 12);
    same_error(doc_b, v, 1, "case.json: analysis.daf_point: must lie on the bridge, 0 to 12 m");
    v[0] = num("bridge.E", 2e11); /* E alone replaces EI: I is missing */
    same_error(doc_b, v, 1, "case.json: bridge.I: missing: give EI");
    v[0] = num("bridge.EI", 3e10);
    v[1] = num("bridge.EI", -3e10);
    same_error(doc_b, v, 2, "--set: bridge.EI: must be a bending stiffness");
}

/* A block that varies a key the apply step has no setter for (a name here;
 * a vehicle template, a road file) is accepted, and such a job's case is
 * the document route's; unknown keys keep their message. */
static void test_keys_by_document(void)
{
    char text[4096];
    snprintf(text, sizeof text,
             "%.*s, \"study\": { \"grid\": { \"vehicle.name\": [\"a\", \"b\"] }, "
             "\"outputs\": [\"deflection.daf\"] } }",
             (int)strlen(doc_a) - 2, doc_a);
    vbi_doc *d = parse(text);
    CHECK(d != NULL);
    if (!d)
        return;
    vbi_error e;
    vbi_study_params sp;
    CHECK_INT(vbi_doc_study(d, &sp, &e), VBI_OK);
    vbi_case base, c, ref;
    vbi_case_source src;
    CHECK_INT(vbi_doc_case_source(d, &base, &src, &e), VBI_OK);
    vbi_job job;
    vbi_job_init(&job);
    job.n_values = 2;
    job.values[0] = str("vehicle.name", "b");
    job.values[1] = num("analysis.speed_kmh", 61.5); /* one the table has, beside it */
    CHECK_INT(src.make(&src, &job, &c, &e), VBI_OK);
    CHECK_INT(doc_route(d, job.values, job.n_values, &ref, &e), VBI_OK);
    CHECK(!strcmp(c.vehicles[0].name, "b"));
    /* 61.5 km/h in m/s to the round-off of one unit conversion */
    CHECK_NEAR(c.vehicles[0].speed, 61.5 / 3.6, 4 * 2.2e-16 * 61.5 / 3.6);
    CHECK(!memcmp(&c.bridge, &ref.bridge, sizeof c.bridge));
    CHECK(!memcmp(&c.vehicles[0], &ref.vehicles[0], sizeof c.vehicles[0]));
    vbi_case_free(&c);
    vbi_case_free(&ref);
    vbi_case_free(&base);
    vbi_study_params_free(&sp);
    vbi_doc_destroy(d);
    snprintf(text, sizeof text,
             "%.*s, \"sobol\": { \"parameters\": [ { \"path\": \"analysis.sped_kmh\", \"min\": 20, "
             "\"max\": 40 } ], \"outputs\": [\"deflection.daf\"] } }",
             (int)strlen(doc_a) - 2, doc_a);
    d = parse(text);
    CHECK(d != NULL);
    if (!d)
        return;
    CHECK_INT(vbi_doc_sobol(d, (vbi_sobol_params[1]){{0}}, &e), VBI_ECONFIG);
    CHECK_STR_CONTAINS(e.msg, "sobol.parameters.0.min: analysis.sped_kmh: unknown key");
    CHECK_STR_CONTAINS(e.msg, "did you mean \"speed_kmh\"?");
    vbi_doc_destroy(d);
}

/* The case source of the document route, kept here as the reference. */
static vbi_status doc_route_make(const vbi_case_source *src, const vbi_job *job, vbi_case *c,
                                 vbi_error *err)
{
    vbi_status st = doc_route(src->ctx, job->values, job->n_values, c, err);
    if (!st && (st = vbi_job_apply(job, c, err)))
        vbi_case_free(c);
    return st;
}

/* A study run from a case source on the case alone (the document destroyed
 * before the study starts: no job can reach it) gives the results of the
 * document route, bit for bit, on two threads. */
static void test_study_without_a_document(void)
{
    static const char text[] =
        "{ \"bridge\": { \"spans\": [28.5], \"elements_per_span\": 10, \"EI\": 3.1e10, "
        "\"mass_per_length\": 3900 }, \"vehicle\": { \"axles\": [ { \"x\": 0, \"mass\": 1400, "
        "\"tyre_k\": 3.2e6, \"suspension\": { \"body\": 0, \"k\": 1.9e6, \"c\": 2.5e4 } } ], "
        "\"bodies\": [ { \"mass\": 16500 } ] }, \"road\": { \"class\": \"B\", \"approach_length\": "
        "5 }, \"analysis\": { \"speed_kmh\": 70, \"dt\": 0.002, \"modes\": 4, \"free_vibration\": "
        "0.1 }, \"study\": { \"grid\": { \"analysis.speed_kmh\": [55, 85], \"road.class\": [\"A\", "
        "\"C\"], \"bridge.EI\": [3.1e10, 3.4e10] }, \"realizations\": 2, \"outputs\": "
        "[\"deflection.daf\", \"acceleration_max\"] } }";
    vbi_doc *doc = parse(text);
    CHECK(doc != NULL);
    if (!doc)
        return;
    vbi_error e;
    vbi_study_params sp;
    vbi_case *base = calloc(1, sizeof *base);
    CHECK(base != NULL);
    if (!base || vbi_doc_study(doc, &sp, &e) || vbi_doc_to_case(doc, base, &e)) {
        CHECK(0);
        free(base);
        vbi_doc_destroy(doc);
        return;
    }
    vbi_case_source ref_src = {doc_route_make, doc, base};
    vbi_study_run_opts opts = {.threads = 2};
    vbi_study_result ref, got;
    CHECK_INT(vbi_study_run(&ref_src, &sp, &opts, &ref, &e), VBI_OK);
    vbi_doc_destroy(doc);
    vbi_case_source src;
    vbi_case_source_on_case(base, &src);
    CHECK_INT(vbi_study_run(&src, &sp, &opts, &got, &e), VBI_OK);
    CHECK_INT((int)got.n_jobs, 16);
    CHECK_INT((int)ref.n_jobs, 16);
    if (got.n_jobs == ref.n_jobs)
        CHECK(memcmp(got.results, ref.results,
                     sizeof(double) * (size_t)(got.n_jobs * got.n_outputs)) == 0);
    int finite = 1;
    for (long j = 0; j < got.n_jobs * got.n_outputs; j++)
        finite &= isfinite(got.results[j]);
    CHECK(finite);
    vbi_study_result_free(&ref);
    vbi_study_result_free(&got);
    vbi_study_params_free(&sp);
    vbi_case_free(base);
    free(base);
}

/* A case built by hand (no reader, given all zero) takes values as they
 * stand: a vehicle keeps its own speed, road.class sets Gd(n0). */
static void test_case_built_by_hand(void)
{
    vbi_case *c = calloc(1, sizeof *c);
    CHECK(c != NULL);
    if (!c)
        return;
    vbi_road_params_default(&c->road);
    c->bridge.n_spans = 1;
    c->bridge.span_length[0] = 20.5;
    c->bridge.elements_per_span = 8;
    c->bridge.EI[0] = 2.2e10;
    c->bridge.mass_per_length[0] = 3100;
    c->n_vehicles = 1;
    snprintf(c->vehicles[0].key, sizeof c->vehicles[0].key, "vehicle");
    c->vehicles[0].n_axles = 1;
    c->vehicles[0].axles[0].is_force = 1;
    c->vehicles[0].axles[0].load = 9.5e4;
    c->vehicles[0].speed = 17.5;
    c->analysis.dt = 0.002;
    c->analysis.daf_point = NAN;
    const vbi_job_value v[] = {str("road.class", "C"), num("vehicle.axles.0.load", 1.1e5),
                               num("bridge.spans.0", 22.5)};
    vbi_error e;
    CHECK_INT(vbi_case_apply(c, v, 3, NULL, &e), VBI_OK);
    double gd;
    CHECK_INT(vbi_road_class_gd('C', &gd, NULL, NULL, NULL), VBI_OK);
    CHECK_NEAR(c->road.gd_n0, gd, 0);
    CHECK_INT(c->road_class, 'C');
    CHECK_NEAR(c->vehicles[0].axles[0].load, 1.1e5, 0);
    CHECK_NEAR(c->vehicles[0].speed, 17.5, 0);
    CHECK_NEAR(c->analysis.daf_point, 11.25, 0);
    const vbi_job_value bad = num("analysis.daf_point", 30);
    CHECK_INT(vbi_case_apply(c, &bad, 1, NULL, &e), VBI_ECONFIG);
    CHECK_STR_CONTAINS(e.msg, "--set: analysis.daf_point: must lie on the bridge, 0 to 22.5 m");
    /* without a document, a key the table lacks cannot be built */
    const vbi_job_value unknown = num("vehicle.name", 1);
    CHECK_INT(vbi_case_apply(c, &unknown, 1, NULL, &e), VBI_ECONFIG);
    CHECK_STR_CONTAINS(e.msg, "--set: vehicle.name: is not a key a study can vary");
    free(c);
}

/* Speed that changes (issue 18): a braking lorry with a body height and a
 * vehicle on a speed profile; the keys of both, alone and together, and
 * the document route's refusals (a stop before the exit, a profile with an
 * acceleration or a speed, positions out of order, a height without pitch). */
static const char doc_c[] =
    "{ \"bridge\": { \"spans\": [28.5], \"EI\": 2.6e10, \"mass_per_length\": 4100 }, "
    "\"vehicles\": [ { \"acceleration\": -1.75, \"bodies\": [ { \"name\": \"b\", \"mass\": 17000, "
    "\"pitch_inertia\": 6.4e4, \"x\": 2.3, \"height\": 1.25 }, { \"name\": \"t\", \"mass\": 900 } ], "
    "\"axles\": [ { \"x\": 0, \"mass\": 1250, \"tyre_k\": 3.2e6, \"suspension\": { \"body\": \"b\", "
    "\"k\": 1.7e6 } }, { \"x\": 4.6, \"mass\": 1300, \"tyre_k\": 3.3e6, \"suspension\": { \"body\": "
    "\"b\", \"k\": 1.9e6 } }, { \"x\": 6.1, \"mass\": 800, \"tyre_k\": 2e6, \"suspension\": { "
    "\"body\": \"t\", \"k\": 5e5 } } ] }, "
    "{ \"direction\": \"-x\", \"start\": 6.5, \"speed_profile\": [ { \"x\": -2.5, \"speed_kmh\": 85 }, "
    "{ \"x\": 12.25, \"speed_kmh\": 62.5 }, { \"x\": 40, \"speed_kmh\": 70 } ], "
    "\"axles\": [ { \"x\": 0, \"load\": 90000 } ] } ], "
    "\"road\": { \"approach_length\": 15 }, \"analysis\": { \"speed_kmh\": 75.5 } }";

static void test_changing_speed(void)
{
    const vbi_job_value one[] = {
        num("vehicles.0.acceleration", -2.35),         num("vehicles.0.acceleration", 1.5),
        num("vehicles.0.bodies.0.height", 0.95),        num("vehicles.0.bodies.0.height", 0),
        num("vehicles.1.speed_profile.1.x", 15.5),      num("vehicles.1.speed_profile.0.x", -7),
        num("vehicles.1.speed_profile.2.speed_kmh", 45), num("vehicles.1.speed_profile.0.speed_kmh", 91),
        num("vehicles.1.start", 1.5),                   num("analysis.speed_kmh", 88),
        num("road.approach_length", 4),                 num("vehicles.0.speed", 25.5),
        str("vehicles.1.direction", "+x"),              num("bridge.spans.0", 31.5),
    };
    for (size_t i = 0; i < sizeof one / sizeof *one; i++)
        same_case(doc_c, &one[i], 1);
    const vbi_job_value cell[] = {num("vehicles.0.acceleration", -3.1),
                                  num("analysis.speed_kmh", 95),
                                  num("vehicles.1.speed_profile.1.speed_kmh", 40)};
    same_case(doc_c, cell, 3);
    vbi_job_value v[2];
    v[0] = num("vehicles.0.acceleration", -6); /* stops after 36.7 m of 49.6 */
    same_error(doc_c, v, 1, "--set: vehicles.0.acceleration: braking from 75.5 km/h");
    v[0] = num("analysis.speed_kmh", 40); /* the file's braking now stops it */
    same_error(doc_c, v, 1, "case.json: vehicles.0.acceleration: braking from 40 km/h");
    v[0] = num("vehicles.1.speed_profile.1.speed_kmh", 0);
    same_error(doc_c, v, 1, "--set: vehicles.1.speed_profile.1.speed_kmh: the vehicle comes to a stop");
    v[0] = num("vehicles.1.speed_profile.1.speed_kmh", -5);
    same_error(doc_c, v, 1, "must be a speed >= 0 in km/h");
    v[0] = num("vehicles.1.speed_profile.1.x", -3);
    same_error(doc_c, v, 1, "--set: vehicles.1.speed_profile.1.x: positions must increase");
    v[0] = num("vehicles.1.acceleration", -1);
    same_error(doc_c, v, 1, "--set: vehicles.1.acceleration: conflicts with speed_profile");
    v[0] = num("vehicles.1.speed_kmh", 60);
    same_error(doc_c, v, 1, "--set: vehicles.1.speed_kmh: conflicts with speed_profile");
    v[0] = num("vehicles.0.bodies.1.height", 0.8);
    same_error(doc_c, v, 1, "--set: vehicles.0.bodies.1.height: needs pitch_inertia");
    v[0] = num("vehicles.0.acceleration", 25);
    same_error(doc_c, v, 1, "must be an acceleration in m/s^2 from -20 (braking) to 20 (got 25)");
}

int main(void)
{
    RUN(test_every_key_as_the_document_route);
    RUN(test_derived_fields);
    RUN(test_values_together);
    RUN(test_errors_as_the_document_route);
    RUN(test_keys_by_document);
    RUN(test_study_without_a_document);
    RUN(test_case_built_by_hand);
    RUN(test_changing_speed);
    return harness_finish();
}
