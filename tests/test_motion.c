/* Speed that changes (issue 18 point 2): vehicle.acceleration,
 * vehicle.speed_profile and bodies[].height.
 *
 * - the law of motion (src/case/case.c) against its defining properties:
 *   x = v0 t + a t^2/2 and the stop of a braking vehicle; for a speed
 *   profile, the velocity at x(t) is the profile's speed at x(t), dx/dt is
 *   the velocity and dv/dt the acceleration (central differences), and the
 *   exit time puts the last axle on the far abutment, in both directions;
 * - acceleration 0 is the constant-speed run bit for bit, a constant speed
 *   profile is it to 1e-12, on both paths;
 * - DAF -> 1 as the speeds -> 0 with the acceleration scaled as v^2;
 * - a -x braking crossing mirrors the +x one on a symmetric span;
 * - the inertial pitching moment: the load transfer of braking at t = 0
 *   against statics, and nothing without a height;
 * - error paths: the reader's messages are in tests/config_bad/; here the
 *   library's own refusals (a run, a scan of a profile vehicle, a study
 *   value that stops the vehicle). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <stdlib.h>
#include <unistd.h>

#include "harness.h"
#include "history.h"
#include "shell.h"
#include "vbi/case.h"
#include "vbi/config.h"
#include "vbi/sim.h"
#include "vbi/solve.h"
#include "vbi/study.h"

static vbi_status load_case(const char *json, vbi_case *c, vbi_error *err)
{
    vbi_doc *doc = NULL;
    memset(c, 0, sizeof *c);
    vbi_status st = vbi_doc_parse(json, "case.json", ".", &doc, err);
    if (!st)
        st = vbi_doc_to_case(doc, c, err);
    vbi_doc_destroy(doc);
    return st;
}

static int run_ok(const char *json, vbi_results *r)
{
    vbi_error err = {VBI_OK, ""};
    vbi_case c;
    memset(r, 0, sizeof *r);
    vbi_status st = load_case(json, &c, &err);
    if (!st)
        st = vbi_run(&c, NULL, NULL, r, &err);
    vbi_case_free(&c);
    if (st)
        fprintf(stderr, "run failed: %s: %s\n", vbi_status_name(st), err.msg);
    CHECK(st == VBI_OK);
    return st == VBI_OK;
}

/* Largest |a - b| of column c relative to its peak in a. */
static double column_difference(const vbi_history *a, const vbi_history *b, int c)
{
    CHECK(a->n_rows == b->n_rows && a->n_cols == b->n_cols);
    if (a->n_rows != b->n_rows || a->n_cols != b->n_cols)
        return INFINITY;
    double peak = 0, d = 0;
    for (long i = 0; i < a->n_rows; i++) {
        peak = fmax(peak, fabs(cell(a, i, c)));
        d = fmax(d, fabs(cell(a, i, c) - cell(b, i, c)));
    }
    return peak > 0 ? d / peak : d;
}

/* Largest |a - b| over every history column, relative to the column's peak
 * (the worst column). Same shape required. */
static double history_difference(const vbi_history *a, const vbi_history *b)
{
    CHECK_INT(a->n_cols, b->n_cols);
    CHECK(a->n_rows == b->n_rows);
    if (a->n_cols != b->n_cols || a->n_rows != b->n_rows)
        return INFINITY;
    double worst = 0;
    for (int c = 1; c < a->n_cols; c++) {
        double peak = 0, d = 0;
        for (long i = 0; i < a->n_rows; i++) {
            peak = fmax(peak, fabs(cell(a, i, c)));
            d = fmax(d, fabs(cell(a, i, c) - cell(b, i, c)));
        }
        if (peak > 0)
            worst = fmax(worst, d / peak);
    }
    return worst;
}

/* ---- the law of motion ------------------------------------------------------- */

static vbi_vehicle_params two_axles(double spacing)
{
    vbi_vehicle_params v;
    memset(&v, 0, sizeof v);
    v.n_axles = 2;
    v.axles[0].x = 0;
    v.axles[1].x = spacing;
    v.axles[0].is_force = v.axles[1].is_force = 1;
    v.axles[0].load = v.axles[1].load = 5e4;
    return v;
}

/* Constant acceleration: the closed form, the stop, the exit time. Exact
 * formulas evaluated the same way up to rounding: 1e-12 relative. */
static void constant_acceleration_kinematics(void)
{
    const double L = 27.35;
    vbi_vehicle_params v = two_axles(4.85);
    v.speed = 23.7;
    v.start = 6.15;
    v.acceleration = -1.85;
    for (int dir = -1; dir <= 1; dir += 2) {
        v.direction = dir;
        for (double t = 0; t < 15; t += 0.37) {
            vbi_motion m;
            vbi_vehicle_motion(&v, L, t, &m);
            const double ts = fmin(t, v.speed / 1.85);
            const double d = v.speed * ts - 0.5 * 1.85 * ts * ts;
            const double x = dir > 0 ? -v.start + d : L + v.start - d;
            CHECK_NEAR(m.x, x, 1e-12 * 100);
            CHECK_NEAR(m.speed, v.speed - 1.85 * ts, 1e-12 * v.speed);
            CHECK_NEAR(m.velocity, dir * m.speed, 0);
            CHECK_NEAR(m.path_acceleration, t < v.speed / 1.85 ? -1.85 : 0, 0);
        }
        const double te = vbi_vehicle_exit_time(&v, L);
        vbi_motion m;
        vbi_vehicle_motion(&v, L, te, &m);
        /* the rear axle (4.85 m behind) on the far abutment */
        CHECK_NEAR(vbi_vehicle_axle_x(&v, m.x, 4.85), dir > 0 ? L : 0, 1e-10);
    }
    char key[64];
    vbi_error err;
    vbi_error_clear(&err);
    CHECK_INT(vbi_vehicle_motion_check(&v, L, key, sizeof key, &err), VBI_OK);
    /* 23.7^2 / (2 a) = 38.35 m = start + L + 4.85 exactly at a = 7.3232...:
     * a little more stops it on the bridge */
    const double a_stop = v.speed * v.speed / (2 * (v.start + L + 4.85));
    v.acceleration = -a_stop * 1.001;
    CHECK_INT(vbi_vehicle_motion_check(&v, L, key, sizeof key, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(key, "acceleration");
    CHECK_STR_CONTAINS(err.msg, "stops");
    v.acceleration = -a_stop * 0.999;
    CHECK_INT(vbi_vehicle_motion_check(&v, L, key, sizeof key, &err), VBI_OK);
    CHECK(isfinite(vbi_vehicle_exit_time(&v, L)));
}

/* A speed profile: v(x(t)) is the profile's linear interpolation at x(t),
 * dx/dt = v and dv/dt = a by central differences (h = 1e-4 s: truncation
 * (h^2/6) |x'''| ~ 1e-9 relative, rounding 1e-16 x / h ~ 1e-11: bound 1e-7
 * relative to the speed, a kink at a point excepted), and the exit time puts
 * the last axle on the far abutment. */
static double profile_speed(const vbi_vehicle_params *v, double s)
{
    const vbi_speed_point *q = v->speed_points;
    const int n = v->n_speed_points;
    if (s <= q[0].x)
        return q[0].speed;
    for (int i = 1; i < n; i++)
        if (s <= q[i].x)
            return q[i - 1].speed + (q[i].speed - q[i - 1].speed) * (s - q[i - 1].x) /
                                        (q[i].x - q[i - 1].x);
    return q[n - 1].speed;
}

static void speed_profile_kinematics(void)
{
    const double L = 31.45, len = 6.2, h = 1e-4;
    vbi_vehicle_params v = two_axles(len);
    v.start = 12.5;
    const vbi_speed_point pts[] = {{-4.5, 22.1}, {7.25, 14.3}, {19.8, 14.3}, {33.0, 9.65},
                                   {40.1, 17.2}};
    v.n_speed_points = 5;
    memcpy(v.speed_points, pts, sizeof pts);
    for (int dir = -1; dir <= 1; dir += 2) {
        v.direction = dir;
        const double te = vbi_vehicle_exit_time(&v, L);
        CHECK(isfinite(te) && te > 0);
        int checked = 0;
        for (double t = 0.013; t < te + 1; t += 0.0577) {
            vbi_motion m, mp, mm;
            vbi_vehicle_motion(&v, L, t, &m);
            vbi_vehicle_motion(&v, L, t + h, &mp);
            vbi_vehicle_motion(&v, L, t - h, &mm);
            const double s = dir > 0 ? m.x : L - m.x; /* along the travel */
            CHECK_NEAR(m.speed, profile_speed(&v, s), 1e-12 * 22.1);
            const double sp = dir > 0 ? mp.x : L - mp.x, sm = dir > 0 ? mm.x : L - mm.x;
            int near_point = 0;
            for (int i = 0; i < v.n_speed_points; i++)
                near_point |= fabs(s - v.speed_points[i].x) < 3 * h * 22.1;
            if (near_point)
                continue;
            CHECK_NEAR((sp - sm) / (2 * h), m.speed, 1e-7 * 22.1);
            CHECK_NEAR((mp.speed - mm.speed) / (2 * h), m.path_acceleration, 1e-5);
            checked++;
        }
        CHECK(checked > 40);
        vbi_motion m;
        vbi_vehicle_motion(&v, L, te, &m);
        CHECK_NEAR(vbi_vehicle_axle_x(&v, m.x, len), dir > 0 ? L : 0, 1e-9);
        vbi_vehicle_motion(&v, L, 0, &m);
        CHECK_NEAR(m.x, dir > 0 ? -v.start : L + v.start, 0);
        CHECK_NEAR(vbi_vehicle_speed_at_start(&v), 22.1, 0);
    }
    double lo, hi;
    vbi_vehicle_speed_range(&v, L, &lo, &hi);
    CHECK_NEAR(lo, 9.65, 0);           /* at the point x = 33 on the bridge */
    CHECK_NEAR(hi, profile_speed(&v, 0), 1e-12); /* arriving at the abutment */
    /* a stop on the bridge: the speed reaches 0 at x = 19.8 */
    v.speed_points[2].speed = 0;
    char key[64];
    vbi_error err;
    vbi_error_clear(&err);
    CHECK_INT(vbi_vehicle_motion_check(&v, L, key, sizeof key, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(key, "speed_profile.2.speed_kmh");
    CHECK(!isfinite(vbi_vehicle_exit_time(&v, L)));
    /* a stop after the last axle has left (x = 40.1 > 31.45 + 6.2) is fine */
    v.speed_points[2].speed = 14.3;
    v.speed_points[4].speed = 0;
    CHECK_INT(vbi_vehicle_motion_check(&v, L, key, sizeof key, &err), VBI_OK);
}

/* ---- whole runs ------------------------------------------------------------- */

/* A sprung two-axle lorry with tyre dashpots (so that the convective terms
 * act); %s: extra vehicle keys, body keys, the road class, the solver. */
#define LORRY_CASE                                                                          \
    "{ \"bridge\": { \"spans\": [29.6], \"elements_per_span\": 16, \"EI\": 2.1e10,"          \
    " \"mass_per_length\": 4300 },"                                                         \
    " \"vehicle\": { %s \"start\": 8.5, \"bodies\": [ { \"name\": \"b\", \"mass\": 16500,"  \
    " \"pitch_inertia\": 5.9e4, \"x\": 2.2 %s } ],"                                         \
    " \"axles\": [ { \"x\": 0, \"mass\": 1150, \"tyre_k\": 3.0e6, \"tyre_c\": 3.5e3,"     \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.6e6, \"c\": 2.5e4 } },"                  \
    " { \"x\": 4.45, \"mass\": 1300, \"tyre_k\": 3.3e6, \"tyre_c\": 3.5e3,"               \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.9e6, \"c\": 3.0e4 } } ] },"             \
    " \"road\": { \"class\": \"%s\", \"seed\": 11 },"                                       \
    " \"analysis\": { \"dt\": 0.002, \"solver\": \"%s\", \"free_vibration\": 0.3 },"       \
    " \"output\": { \"points\": [7.4] } }"

static int lorry(const char *veh_keys, const char *body_keys, const char *road,
                 const char *solver, vbi_results *r)
{
    char json[2048];
    snprintf(json, sizeof json, LORRY_CASE, veh_keys, body_keys, road, solver);
    return run_ok(json, r);
}

/* acceleration 0 takes the constant-speed path: the same bits. */
static void acceleration_zero_is_constant_speed(void)
{
    const char *solvers[2] = {"fem", "modal"};
    for (int k = 0; k < 2; k++) {
        vbi_results r0, ra, rh;
        if (!lorry("\"speed_kmh\": 77,", "", "B", solvers[k], &r0))
            return;
        if (!lorry("\"speed_kmh\": 77, \"acceleration\": 0,", "", "B", solvers[k], &ra) ||
            !lorry("\"speed_kmh\": 77,", ", \"height\": 1.35", "B", solvers[k], &rh))
            return;
        CHECK_INT(ra.steps, r0.steps);
        CHECK(ra.daf.deflection_max == r0.daf.deflection_max);
        CHECK(ra.daf.moment_max == r0.daf.moment_max);
        CHECK(ra.contact_force_max[1] == r0.contact_force_max[1]);
        CHECK(ra.resonance_risk == r0.resonance_risk || (isnan(ra.resonance_risk) &&
                                                         isnan(r0.resonance_risk)));
        CHECK(history_difference(&ra.history, &r0.history) == 0);
        /* a height without an acceleration adds nothing */
        CHECK(history_difference(&rh.history, &r0.history) == 0);
        vbi_results_free(&r0);
        vbi_results_free(&ra);
        vbi_results_free(&rh);
    }
}

/* A speed profile that is constant (three points at 77 km/h, one before
 * the start, one on the bridge, one beyond) is the constant-speed run to
 * 1e-12: the piecewise sums of the time differ from v t by rounding only
 * (1e-16 relative), and the response depends smoothly on the positions --
 * on a smooth road. (On a sampled rough road it does not: the profile is
 * linear between grid nodes, so its slope dr/dx, which the tyre dashpot
 * takes, jumps at each node, and an axle 3e-15 m either side of one -- the
 * rounding of the two laws -- takes one slope or the other. The deck's
 * slope dw/dx, from the Hermite shape functions, is continuous, and the
 * tyre dashpots keep its convective term in the comparison.) */
static void constant_profile_is_constant_speed(void)
{
    const char *solvers[2] = {"fem", "modal"};
    for (int k = 0; k < 2; k++) {
        vbi_results r0, rp;
        if (!lorry("\"speed_kmh\": 77,", "", "smooth", solvers[k], &r0))
            return;
        if (!lorry("\"speed_profile\": [ { \"x\": -20, \"speed_kmh\": 77 },"
                   " { \"x\": 12.35, \"speed_kmh\": 77 }, { \"x\": 61.7, \"speed_kmh\": 77 } ],",
                   "", "smooth", solvers[k], &rp))
            return;
        CHECK_INT(rp.steps, r0.steps);
        CHECK_REL(rp.speed, r0.speed, 1e-15);
        CHECK_REL(rp.daf.deflection_daf, r0.daf.deflection_daf, 1e-12);
        CHECK_REL(rp.daf.moment_max, r0.daf.moment_max, 1e-12);
        CHECK_REL(rp.points[0].deflection_max, r0.points[0].deflection_max, 1e-12);
        CHECK_REL(rp.contact_force_max[0], r0.contact_force_max[0], 1e-12);
        /* every displacement-like column (positions, deflections, moments,
         * shears, contact forces) to 1e-12 of its peak; accelerations and
         * the energy to 1e-9: Newmark's a = a0 (x - x_n) - a2 v_n - a_n
         * differences the displacements with a0 = 4/dt^2 = 1e6 s^-2, which
         * turns their 1e-13 relative rounding into 1e-10 of an acceleration
         * peak (measured 8e-11) */
        const vbi_history *H = &rp.history;
        for (int c = 1; c < H->n_cols; c++) {
            const int loose = strstr(H->names[c], "acceleration") || strstr(H->names[c], "energy");
            const double d = column_difference(H, &r0.history, c);
            CHECK(d <= (loose ? 1e-9 : 1e-12));
            if (!(d <= (loose ? 1e-9 : 1e-12)))
                fprintf(stderr, "constant profile vs constant speed: %s %.3e\n", H->names[c], d);
        }
        vbi_results_free(&r0);
        vbi_results_free(&rp);
    }
}

/* DAF -> 1 as the speeds -> 0, braking: v0 and a scaled as s and s^2 keep
 * the braking geometry (the stop 150 m away), so the crossing tends to the
 * quasi-static one. Bound: alpha/(1 - alpha^2) with the speed parameter of
 * the initial (largest) speed, as for constant speeds (tests/test_solver.c
 * daf_tends_to_one), and the excess shrinks with s. */
static void daf_tends_to_one_braking(void)
{
    const double L = 12.7, f1 = 3.14159265358979323846 / (2 * L * L) * sqrt(2.35e9 / 1870);
    for (int veh = 0; veh <= 1; veh++) {
        double last = INFINITY;
        for (double s = 0.1; s >= 0.0039; s /= 5) {
            char json[1024];
            snprintf(json, sizeof json,
                     "{ \"bridge\": { \"spans\": [12.7], \"elements_per_span\": 12,"
                     " \"EI\": 2.35e9, \"mass_per_length\": 1870 },"
                     " \"vehicle\": { \"speed\": %.17g, \"acceleration\": %.17g, \"axles\": [ %s ] },"
                     " \"analysis\": { \"dt\": 0.005, \"solver\": \"modal\", \"modes\": 6 },"
                     " \"output\": { \"histories\": false } }",
                     30 * s, -3 * s * s,
                     veh ? "{ \"x\": 0, \"mass\": 4200, \"tyre_k\": 1.6e6 }"
                         : "{ \"x\": 0, \"load\": 61500 }");
            vbi_results r;
            if (!run_ok(json, &r))
                return;
            const double alpha = 30 * s / (2 * f1 * L);
            const double bound = alpha / (1 - alpha * alpha);
            CHECK_NEAR(r.daf.deflection_daf, 1, bound);
            CHECK_NEAR(r.daf.moment_daf, 1, bound);
            const double excess = fabs(r.daf.deflection_daf - 1);
            CHECK(excess < last);
            last = excess;
            vbi_results_free(&r);
        }
        /* at 0.12 m/s (alpha = 1.3e-3) alpha/50, as for constant speeds */
        CHECK(last < 2.6e-5);
    }
}

/* A -x braking crossing mirrors the +x one on a symmetric span (smooth
 * road), with an acceleration and with a speed profile (the profile's x
 * runs along the travel, so the same numbers mirror). Bound 1e-7, as for
 * constant speeds (tests/test_solver.c minus_x_mirrors_plus_x: mesh and
 * eigensolver round-off, 1e-12, far below; a wrong sign of the convective
 * term or of the pitching moment moves the DAF by more than 1e-4). */
#define MIRROR_CASE                                                                          \
    "{ \"bridge\": { \"spans\": [31.3], \"elements_per_span\": 20, \"EI\": 2.4e10,"         \
    " \"mass_per_length\": 3900 },"                                                          \
    " \"vehicle\": { \"direction\": \"%s\", \"start\": 4.5, %s \"bodies\": [ { \"name\": \"b\"," \
    " \"mass\": 17500, \"pitch_inertia\": 6.1e4, \"x\": 2.35, \"height\": 1.45 } ],"         \
    " \"axles\": [ { \"x\": 0, \"mass\": 1200, \"tyre_k\": 3.1e6, \"tyre_c\": 4.0e3,"       \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.7e6, \"c\": 2.6e4 } },"                   \
    " { \"x\": 4.7, \"mass\": 1350, \"tyre_k\": 3.4e6, \"tyre_c\": 4.0e3,"                  \
    " \"suspension\": { \"body\": \"b\", \"k\": 2.0e6, \"c\": 3.1e4 } } ] },"               \
    " \"analysis\": { \"dt\": 0.001, \"solver\": \"%s\","                                    \
    " \"free_vibration\": 0.4 }, \"output\": { \"points\": [%.17g] } }"

static void minus_x_braking_mirrors_plus_x(void)
{
    const char *solvers[2] = {"fem", "modal"};
    const char *motions[2] = {"\"speed_kmh\": 93, \"acceleration\": -4.2,",
                              "\"speed_profile\": [ { \"x\": 2.5, \"speed_kmh\": 93 },"
                              " { \"x\": 18.0, \"speed_kmh\": 61 } ],"};
    const double L = 31.3, xp = 9.85;
    for (int k = 0; k < 2; k++)
        for (int mo = 0; mo < 2; mo++) {
            char json[2048];
            vbi_results rp, rm, rc;
            snprintf(json, sizeof json, MIRROR_CASE, "+x", motions[mo], solvers[k], xp);
            if (!run_ok(json, &rp))
                return;
            snprintf(json, sizeof json, MIRROR_CASE, "-x", motions[mo], solvers[k], L - xp);
            if (!run_ok(json, &rm))
                return;
            snprintf(json, sizeof json, MIRROR_CASE, "+x", "\"speed_kmh\": 93,", solvers[k], xp);
            if (!run_ok(json, &rc))
                return;
            const double tol = 1e-7;
            CHECK_INT(rm.steps, rp.steps);
            CHECK(rp.steps > rc.steps); /* braking takes longer */
            CHECK_REL(rm.daf.deflection_daf, rp.daf.deflection_daf, tol);
            CHECK_REL(rm.daf.moment_daf, rp.daf.moment_daf, tol);
            CHECK_REL(rm.points[0].deflection_max, rp.points[0].deflection_max, tol);
            CHECK_REL(rm.contact_force_max[0], rp.contact_force_max[0], tol);
            CHECK_REL(rm.contact_force_min[1], rp.contact_force_min[1], tol);
            /* and braking is not constant speed */
            CHECK(fabs(rp.daf.deflection_daf / rc.daf.deflection_daf - 1) > 1e-4);
            const int xcol = column(&rp.history, "front_axle_x_m_v0");
            for (long i = 0; xcol >= 0 && i < rp.history.n_rows && i < rm.history.n_rows; i++)
                CHECK_NEAR(cell(&rm.history, i, xcol), L - cell(&rp.history, i, xcol), 1e-9);
            vbi_results_free(&rp);
            vbi_results_free(&rm);
            vbi_results_free(&rc);
        }
}

/* The load transfer of braking. A body of mass m with its centre of mass h
 * above the axles, decelerating at |a|, takes the couple m a h; with axles
 * at 0 and l, its moment balance about the centre of mass on the
 * suspension forces (which, before the bridge on a smooth road, are the
 * tyre loads' changes) gives dF_front = -m a h / l, dF_rear = +m a h / l:
 * braking loads the front axle (Gillespie 1992, ch. 2). At t = 0 the
 * vehicle stands in that equilibrium, so its contact forces at step 0 show
 * it; the sign of the moment, its size and the axle-load scaling (the body
 * mass after axle_load_kN) are all in it. 1e-9 relative: the initial
 * equilibrium is one Cholesky solve (round-off 1e-15 of 1e5 N). */
static void braking_load_transfer(void)
{
    const double l = 5.35, m = 18250, h = 1.6, a = -3.4, x_b = 2.05;
    char json[2048];
    for (int scaled = 0; scaled <= 1; scaled++) {
        snprintf(json, sizeof json,
                 "{ \"bridge\": { \"spans\": [24.0], \"elements_per_span\": 8, \"EI\": 2e10,"
                 " \"mass_per_length\": 4000 },"
                 " \"vehicle\": { \"start\": 30, \"speed_kmh\": 80, \"acceleration\": %.17g,"
                 " %s \"bodies\": [ { \"name\": \"b\", \"mass\": %.17g, \"pitch_inertia\": 7.2e4,"
                 " \"x\": %.17g, \"height\": %.17g } ],"
                 " \"axles\": [ { \"x\": 0, \"mass\": 1100, \"tyre_k\": 3.2e6,"
                 " \"suspension\": { \"body\": \"b\", \"k\": 1.8e6, \"c\": 2.4e4 } },"
                 " { \"x\": %.17g, \"mass\": 1250, \"tyre_k\": 3.4e6,"
                 " \"suspension\": { \"body\": \"b\", \"k\": 2.1e6, \"c\": 2.9e4 } } ] },"
                 " \"analysis\": { \"dt\": 0.002 } }",
                 a, scaled ? "\"axle_load_kN\": 120," : "", m, x_b, h, l);
        vbi_error err = {VBI_OK, ""};
        vbi_case c;
        if (load_case(json, &c, &err)) {
            fprintf(stderr, "%s\n", err.msg);
            CHECK(0);
            return;
        }
        vbi_sim *s = NULL;
        CHECK_INT(vbi_sim_create(&c, NULL, NULL, &s, &err), VBI_OK);
        if (!s) {
            fprintf(stderr, "%s\n", err.msg);
            vbi_case_free(&c);
            return;
        }
        const double *F = vbi_sim_contact_forces(s), *F0 = vbi_sim_static_loads(s);
        const double mb = vbi_sim_vehicle(s, 0)->params.bodies[0].mass; /* after scaling */
        CHECK(scaled ? fabs(mb / m - 1) > 1e-3 : mb == m);
        const double dF = -mb * a * h / l;
        CHECK(dF > 0);
        CHECK_NEAR(F[0] - F0[0], dF, 1e-9 * F0[0]);
        CHECK_NEAR(F[1] - F0[1], -dF, 1e-9 * F0[1]);
        /* still on the approach a few steps later, the forces hold (the
         * equilibrium is steady under constant deceleration) */
        CHECK_INT(vbi_sim_step(s, 20, &err), VBI_OK);
        CHECK_NEAR(F[0] - F0[0], dF, 1e-6 * F0[0]);
        vbi_sim_destroy(s);
        vbi_case_free(&c);
    }
}

/* The convective term takes the instantaneous speed. A mass on its tyre
 * (spring and dashpot) braking over a raised-cosine bump on the approach,
 * before it reaches the bridge: with r(t) = b(x(t)),
 *   m z'' = k (r - z) + c (r' - z'),  r' = b'(x) v(t),  v(t) = v0 + a t,
 * b(s) = h (1 - cos(2 pi s/l))/2 (include/vbi/road.h), and the tyre force
 * F = F0 + k (r - z) + c (r' - z'). The reference is RK4 at h = dt/10 from
 * rest, sampled at vbi's steps; nothing of vbi is used. A convective term
 * at the initial speed would be off by c b' (v0 - v(t)), up to 600 N here.
 * The bump's slope is continuous (a ramp's corners, between two steps,
 * would cost Newmark an O(dt) error), so the bound is Newmark's O((w dt)^2)
 * on the kN dynamic force: (22 rad/s x 1 ms)^2 = 5e-4 of 4 kN, 2 N; 5 N
 * allowed. */
static void convective_term_at_the_instantaneous_speed(void)
{
    const double m = 2500, k = 1.2e6, c = 2.0e4, v0 = 20, a = -2.5, start = 45;
    const double xb = -28.5, len = 11.5, hgt = 0.045, dt = 0.001, PI = 3.14159265358979323846;
    char json[1536];
    snprintf(json, sizeof json,
             "{ \"bridge\": { \"spans\": [20], \"elements_per_span\": 8, \"EI\": 1e10,"
             " \"mass_per_length\": 3000 },"
             " \"vehicle\": { \"start\": %.17g, \"speed\": %.17g, \"acceleration\": %.17g,"
             " \"axles\": [ { \"x\": 0, \"mass\": %.17g, \"tyre_k\": %.17g, \"tyre_c\": %.17g } ] },"
             " \"road\": { \"features\": [ { \"type\": \"bump\", \"x\": %.17g, \"length\": %.17g,"
             " \"height\": %.17g } ] },"
             " \"analysis\": { \"dt\": %.17g, \"solver\": \"modal\" } }",
             start, v0, a, m, k, c, xb, len, hgt, dt);
    vbi_results r;
    if (!run_ok(json, &r))
        return;
    const int fc = column(&r.history, "contact_force_N_axle0");
    const int xc = column(&r.history, "front_axle_x_m_v0");
    if (fc < 0 || xc < 0) {
        vbi_results_free(&r);
        return;
    }
    const double F0 = m * 9.81;
    double z = 0, zd = 0, t = 0, worst = 0, dev = 0, conv = 0;
    int compared = 0;
    for (long n = 1; n < r.history.n_rows; n++) {
        const double x = cell(&r.history, n, xc);
        if (x > -0.5) /* the bridge ahead: stop before the axle reaches it */
            break;
        const double tn = (double)n * dt;
        for (int sub = 0; sub < 10; sub++) {
            const double h = dt / 10;
            double kz[4], kv[4];
            for (int q = 0; q < 4; q++) {
                const double fr = q == 0 ? 0 : q == 3 ? 1 : 0.5;
                const double tq = t + fr * h;
                const double zq = z + fr * h * (q ? kz[q - 1] : 0);
                const double vq = zd + fr * h * (q ? kv[q - 1] : 0);
                const double sq = -start + v0 * tq + 0.5 * a * tq * tq - xb;
                const int on = sq > 0 && sq < len;
                const double rq = on ? 0.5 * hgt * (1 - cos(2 * PI * sq / len)) : 0;
                const double rdq = on ? hgt * PI / len * sin(2 * PI * sq / len) * (v0 + a * tq) : 0;
                kz[q] = vq;
                kv[q] = (k * (rq - zq) + c * (rdq - vq)) / m;
            }
            z += h / 6 * (kz[0] + 2 * kz[1] + 2 * kz[2] + kz[3]);
            zd += h / 6 * (kv[0] + 2 * kv[1] + 2 * kv[2] + kv[3]);
            t += h;
        }
        const double sn = x - xb;
        const int on = sn > 0 && sn < len;
        const double slope = on ? hgt * PI / len * sin(2 * PI * sn / len) : 0;
        const double rr = on ? 0.5 * hgt * (1 - cos(2 * PI * sn / len)) : 0;
        const double F = F0 + k * (rr - z) + c * (slope * (v0 + a * tn) - zd);
        worst = fmax(worst, fabs(cell(&r.history, n, fc) - F));
        dev = fmax(dev, fabs(F - F0));
        conv = fmax(conv, fabs(c * slope * a * tn));
        compared++;
    }
    CHECK(compared > 2000);
    CHECK(dev > 3000); /* kN of dynamic tyre force */
    CHECK(conv > 400); /* what a constant-speed convective term would miss */
    CHECK(worst < 5);
    if (!(worst < 5))
        fprintf(stderr, "tyre force against RK4: %.3g N\n", worst);
    vbi_results_free(&r);
}

/* ---- the library's refusals ---------------------------------------------------- */

/* A case changed after reading (as a scan does) that brakes to a stop on
 * the bridge is refused by the run, naming the key. */
static void run_refuses_a_stop(void)
{
    vbi_error err = {VBI_OK, ""};
    vbi_case c;
    CHECK_INT(load_case("{ \"bridge\": { \"spans\": [20], \"EI\": 1e10, \"mass_per_length\": 3000 },"
                        " \"vehicles\": [ { \"speed\": 25, \"axles\": [ { \"x\": 0, \"load\": 1e5 } ] },"
                        " { \"speed\": 20, \"acceleration\": -4, \"axles\": [ { \"x\": 0, \"load\": 1e5 } ] } ],"
                        " \"analysis\": { \"dt\": 0.01 } }",
                        &c, &err),
              VBI_OK);
    c.vehicles[1].speed = 12; /* 18 m to stop: on the bridge */
    vbi_results r;
    CHECK_INT(vbi_run(&c, NULL, NULL, &r, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "vehicles.1.acceleration: ");
    CHECK_STR_CONTAINS(err.msg, "stops after 18 m");
    vbi_case_free(&c);
}

/* A speed scan sets every vehicle's speed; a vehicle with a speed profile
 * has none to set: the job refuses (it would otherwise repeat one run). */
static void scan_refuses_a_profile(void)
{
    vbi_error err = {VBI_OK, ""};
    vbi_case c;
    CHECK_INT(load_case("{ \"bridge\": { \"spans\": [20], \"EI\": 1e10, \"mass_per_length\": 3000 },"
                        " \"vehicle\": { \"speed_profile\": [ { \"x\": 0, \"speed_kmh\": 60 } ],"
                        " \"axles\": [ { \"x\": 0, \"load\": 1e5 } ] } }",
                        &c, &err),
              VBI_OK);
    CHECK_REL(c.vehicles[0].speed, 60 / 3.6, 1e-15);
    vbi_job job;
    vbi_job_init(&job);
    job.speed = 20;
    CHECK_INT(vbi_job_apply(&job, &c, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "vehicle.speed_profile: ");
    vbi_case_free(&c);
}

/* Study values go through the reader: a grid value of the acceleration
 * that stops the vehicle is refused when the block is read, at its path. */
static void study_checks_the_acceleration(void)
{
#define STUDY_CASE                                                                          \
    "{ \"bridge\": { \"spans\": [20], \"EI\": 1e10, \"mass_per_length\": 3000 },"          \
    " \"vehicles\": [ { \"speed\": 20, \"axles\": [ { \"x\": 0, \"load\": 1e5 } ] } ],"      \
    " \"study\": { \"grid\": { \"vehicles.0.acceleration\": [0, -2.5, %s] },"              \
    " \"outputs\": [\"deflection.daf\"] } }"
    char json[1024];
    vbi_error err = {VBI_OK, ""};
    vbi_case c;
    snprintf(json, sizeof json, STUDY_CASE, "2.5");
    CHECK_INT(load_case(json, &c, &err), VBI_OK);
    vbi_case_free(&c);
    snprintf(json, sizeof json, STUDY_CASE, "-11");
    CHECK_INT(load_case(json, &c, &err), VBI_ECONFIG);
    CHECK_STR_CONTAINS(err.msg, "study.grid.vehicles.0.acceleration");
    CHECK_STR_CONTAINS(err.msg, "stops");
}

/* Through the command: a study grid and a Sobol parameter on
 * vehicles.0.acceleration run (and the acceleration changes the DAF), the
 * results' input echoes the keys, a scan of a profile vehicle is exit 2. */
static void command_line(void)
{
    const char *cli = getenv("VBI_CLI") ? getenv("VBI_CLI") : "build/vbi";
    snprintf(tmpdir, sizeof tmpdir, "/tmp/vbi_motion_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        CHECK(0);
        return;
    }
    char path[128], line[1024];
    snprintf(path, sizeof path, "%s/case.json", tmpdir);
    FILE *f = fopen(path, "w");
    if (!f) {
        CHECK(0);
        return;
    }
    fprintf(f, "{ \"bridge\": { \"spans\": [21.5], \"elements_per_span\": 10, \"EI\": 1.2e10,"
               " \"mass_per_length\": 3300 },"
               " \"vehicles\": [ { \"speed\": 24, \"acceleration\": -1.5, \"axles\": [ { \"x\": 0,"
               " \"load\": 9e4 }, { \"x\": 4.1, \"load\": 1.1e5 } ] } ],"
               " \"analysis\": { \"dt\": 0.002, \"solver\": \"modal\" },"
               " \"study\": { \"grid\": { \"vehicles.0.acceleration\": [0, -4.5] },"
               " \"outputs\": [\"deflection.daf\"] },"
               " \"sobol\": { \"parameters\": [ { \"path\": \"vehicles.0.acceleration\","
               " \"min\": -5, \"max\": 2 } ], \"base_samples\": 8, \"bootstrap\": 0,"
               " \"outputs\": [\"deflection.daf\"] } }\n");
    fclose(f);
    snprintf(line, sizeof line, "%s run %s --json", cli, path);
    CHECK_INT(sh(line), 0);
    CHECK_STR_CONTAINS(out_buf, "\"acceleration\": -1.5");
    snprintf(line, sizeof line, "%s study %s --json", cli, path);
    CHECK_INT(sh(line), 0);
    /* the two cells' DAFs differ: braking at 4.5 m/s^2 is not constant
     * speed (1.0528 against 1.0595) */
    double daf[2] = {NAN, NAN};
    const char *p = out_buf;
    for (int i = 0; i < 2 && p; i++) {
        p = strstr(p, "\"mean\": ");
        if (p) {
            daf[i] = strtod(p + 8, NULL);
            p += 8;
        }
    }
    CHECK(daf[0] > 1 && daf[1] > 1);
    CHECK(fabs(daf[1] - daf[0]) > 1e-3);
    snprintf(line, sizeof line, "%s sobol %s --json", cli, path);
    CHECK_INT(sh(line), 0);
    snprintf(line, sizeof line, "%s run %s --set vehicles.0.acceleration=-14", cli, path);
    CHECK_INT(sh(line), 2);
    CHECK_STR_CONTAINS(err_buf, "vehicles.0.acceleration: ");
    snprintf(line, sizeof line,
             "%s scan %s --speeds-kmh 40:60:10 --set 'vehicles.0={\"speed_profile\": [{\"x\": 0,"
             " \"speed_kmh\": 60}], \"axles\": [{\"x\": 0, \"load\": 9e4}]}'",
             cli, path);
    CHECK_INT(sh(line), 2);
    CHECK_STR_CONTAINS(err_buf, "speed_profile");
    /* the shipped example runs, and its description's claims hold: it
     * leaves at 39 km/h, and 3.4 m/s^2 stops it on the bridge */
    snprintf(line, sizeof line, "%s run configs/braking_lorry.json --json", cli);
    CHECK_INT(sh(line), 0);
    CHECK_STR_CONTAINS(out_buf, "\"acceleration\": -2.5");
    vbi_case bc;
    vbi_error be = {VBI_OK, ""};
    vbi_doc *bd = NULL;
    CHECK_INT(vbi_doc_load("configs/braking_lorry.json", &bd, &be), VBI_OK);
    if (bd && !vbi_doc_to_case(bd, &bc, &be)) {
        vbi_motion m;
        vbi_vehicle_motion(&bc.vehicles[0], 50, vbi_vehicle_exit_time(&bc.vehicles[0], 50), &m);
        CHECK_NEAR(m.speed * 3.6, 39, 0.5);
        vbi_case_free(&bc);
    }
    vbi_doc_destroy(bd);
    snprintf(line, sizeof line, "%s run configs/braking_lorry.json --set vehicle.acceleration=-3.4",
             cli);
    CHECK_INT(sh(line), 2);
    CHECK_STR_CONTAINS(err_buf, "vehicle.acceleration: braking from 80 km/h");
    snprintf(line, sizeof line, "rm -rf %s", tmpdir);
    CHECK_INT(system(line), 0);
}

int main(void)
{
    RUN(constant_acceleration_kinematics);
    RUN(speed_profile_kinematics);
    RUN(acceleration_zero_is_constant_speed);
    RUN(constant_profile_is_constant_speed);
    RUN(daf_tends_to_one_braking);
    RUN(minus_x_braking_mirrors_plus_x);
    RUN(braking_load_transfer);
    RUN(convective_term_at_the_instantaneous_speed);
    RUN(run_refuses_a_stop);
    RUN(scan_refuses_a_profile);
    RUN(study_checks_the_acceleration);
    RUN(command_line);
    return harness_finish();
}
