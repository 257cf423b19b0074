/* Coupled solver tests (src/solve/run.c): quick versions of the validation
 * cases (validation/moving_force, one_mode, sprung_mass, quarter_car_bump) at
 * coarse settings, the limits and invariants of the formulation (DAF -> 1 as
 * the speed -> 0, second order in dt, energy conservation, modal with every
 * mode = fem), static axle loads, divergence detection and error paths.
 *
 * The references are written here, independently of the solver: the sine
 * series of a simply supported beam under a moving force (Fryba 1999, §1.3.2)
 * and a small modal RK4 integrator for the sprung mass (see
 * validation/sprung_mass.c for the equations). Every tolerance says why it
 * has its size. Cases are built from JSON text, as users write them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "blas_order.h"
#include "harness.h"
#include "history.h"
#include "vbi/config.h"
#include "common/alloc.h"
#include "vbi/solve.h"
#include "vbi/study.h"
#include "vbi/vehicle.h"

/* the stepper's internals: its plain path (shortcuts_are_bitwise) */
#include "solve/sim_internal.h"

static const double PI = 3.14159265358979323846;

/* ---- helpers ------------------------------------------------------------------- */

/* Parse, validate and run a JSON case; on failure err holds the message. */
static vbi_status run_json(const char *json, const char *dir, vbi_results *r, vbi_error *err)
{
    vbi_doc *doc = NULL;
    vbi_case c;
    memset(&c, 0, sizeof c);
    memset(r, 0, sizeof *r);
    vbi_status st = vbi_doc_parse(json, "case.json", dir ? dir : ".", &doc, err);
    if (!st)
        st = vbi_doc_to_case(doc, &c, err);
    if (!st)
        st = vbi_run(&c, NULL, NULL, r, err);
    if (st)
        vbi_doc_qualify_error(doc, err);
    vbi_case_free(&c);
    vbi_doc_destroy(doc);
    return st;
}

/* Run and CHECK that it worked (prints the message otherwise). */
static int run_ok(const char *json, vbi_results *r)
{
    vbi_error err = {VBI_OK, ""};
    const vbi_status st = run_json(json, NULL, r, &err);
    if (st)
        fprintf(stderr, "run failed: %s: %s\n", vbi_status_name(st), err.msg);
    CHECK(st == VBI_OK);
    return st == VBI_OK;
}

static double ss_omega(int j, double L, double EI, double m)
{
    const double k = j * PI / L;
    return k * k * sqrt(EI / m);
}

/* ---- reference 1: Fryba's undamped series (mid-span, down positive) ----------- */

/* w(L/2, t) for a force P at speed v, odd modes up to jmax, crossing and free
 * vibration after t_e = L/v:
 *   q_j = qst_j [sin(j W t) - r sin(w_j t)]/(1 - r^2), r = j W/w_j, W = pi v/L,
 *   qst_j = 2 P L^3/(j^4 pi^4 EI); afterwards q_j(te) cos + q_j'(te)/w_j sin. */
static double fryba_mid(double t, double P, double L, double EI, double m, double v, int jmax)
{
    const double W = PI * v / L, te = L / v;
    double w = 0;
    for (int j = jmax; j >= 1; j--) {
        if (j % 2 == 0)
            continue;
        const double wj = ss_omega(j, L, EI, m), r = j * W / wj;
        const double qst = 2 * P * L * L * L / (pow(j * PI, 4) * EI);
        const double sgn = ((j - 1) / 2) % 2 ? -1.0 : 1.0; /* sin(j pi/2) */
        double q;
        if (t <= te) {
            q = qst * (sin(j * W * t) - r * sin(wj * t)) / (1 - r * r);
        } else {
            const double qe = qst * (sin(j * W * te) - r * sin(wj * te)) / (1 - r * r);
            const double qde =
                qst * (j * W * cos(j * W * te) - r * wj * cos(wj * te)) / (1 - r * r);
            q = qe * cos(wj * (t - te)) + qde / wj * sin(wj * (t - te));
        }
        w += sgn * q;
    }
    return w;
}

/* Max over [0, t_end] by sampling every T1/2000 and a golden-section polish of
 * the best sample (the max of this smooth function is unique to ~1e-9 here). */
static double fryba_max(double P, double L, double EI, double m, double v, double t_end)
{
    const double T1 = 2 * PI / ss_omega(1, L, EI, m), h = T1 / 2000;
    const long n = (long)ceil(t_end / h);
    double best = -INFINITY, tb = 0;
    for (long i = 0; i <= n; i++) {
        const double t = fmin(i * h, t_end), w = fryba_mid(t, P, L, EI, m, v, 61);
        if (w > best) {
            best = w;
            tb = t;
        }
    }
    double lo = fmax(0, tb - h), hi = fmin(t_end, tb + h);
    const double g = 0.5 * (sqrt(5.0) - 1);
    for (int it = 0; it < 60; it++) {
        const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
        if (fryba_mid(x1, P, L, EI, m, v, 61) < fryba_mid(x2, P, L, EI, m, v, 61))
            lo = x1;
        else
            hi = x2;
    }
    return fmax(best, fryba_mid(0.5 * (lo + hi), P, L, EI, m, v, 61));
}

/* ---- reference 2: N sine modes + sprung mass, RK4 ----------------------------- */

#define SM_N 20

typedef struct sm_ref {
    double L, EI, m, Mv, kv, v, g;
} sm_ref;

static void sm_deriv(const sm_ref *c, double t, const double *y, double *dy, double *zdd)
{
    double s[SM_N], wc = 0;
    for (int j = 0; j < SM_N; j++) {
        s[j] = sin((j + 1) * PI * c->v * t / c->L);
        wc += y[j] * s[j];
    }
    const double spring = c->kv * (wc - y[2 * SM_N]), F = c->Mv * c->g + spring;
    for (int j = 0; j < SM_N; j++) {
        const double wj = ss_omega(j + 1, c->L, c->EI, c->m);
        dy[j] = y[SM_N + j];
        dy[SM_N + j] = -wj * wj * y[j] - 2 / (c->m * c->L) * F * s[j];
    }
    dy[2 * SM_N] = y[2 * SM_N + 1];
    dy[2 * SM_N + 1] = spring / c->Mv;
    if (zdd)
        *zdd = spring / c->Mv;
}

/* Peak mid-span deflection (down) and peak |z''| over the crossing, sampled
 * every dt with K RK4 substeps. */
static void sm_reference(const sm_ref *c, double dt, int K, double *defl, double *acc)
{
    enum { NY = 2 * SM_N + 2 };
    double y[NY] = {0}, k1[NY], k2[NY], k3[NY], k4[NY], yt[NY];
    const long n = (long)floor(c->L / c->v / dt + 1e-9);
    const double h = dt / K;
    *defl = *acc = 0;
    for (long k = 0; k <= n; k++) {
        if (k > 0)
            for (int s = 0; s < K; s++) {
                const double t = (k - 1) * dt + s * h;
                sm_deriv(c, t, y, k1, NULL);
                for (int i = 0; i < NY; i++)
                    yt[i] = y[i] + 0.5 * h * k1[i];
                sm_deriv(c, t + 0.5 * h, yt, k2, NULL);
                for (int i = 0; i < NY; i++)
                    yt[i] = y[i] + 0.5 * h * k2[i];
                sm_deriv(c, t + 0.5 * h, yt, k3, NULL);
                for (int i = 0; i < NY; i++)
                    yt[i] = y[i] + h * k3[i];
                sm_deriv(c, t + h, yt, k4, NULL);
                for (int i = 0; i < NY; i++)
                    y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
            }
        double wm = 0, zdd;
        for (int j = 0; j < SM_N; j += 2)
            wm += y[j] * ((j / 2) % 2 ? -1.0 : 1.0);
        sm_deriv(c, k * dt, y, k1, &zdd);
        *defl = fmax(*defl, -wm);
        *acc = fmax(*acc, fabs(zdd));
    }
}

/* ---- quick validation cases ------------------------------------------------------ */

/* Moving force at alpha = 0.5 against Fryba's series, coarse: 10 elements,
 * dt = T1/250. At these settings the error is -0.04 % (measured here and on
 * validation/moving_force's beam: the step's period error (w1 dt)^2/12 =
 * 5e-5 for mode 1 and 4e-3 on the ~1 % share of mode 3, plus sampling the
 * peak at steps); 0.2 % leaves a margin of 5 and is still 10 times tighter
 * than an error in the load's modal projection or in the mode count. */
static void moving_force_against_fryba(void)
{
    const double L = 23.9, EI = 1.37e10, m = 4120, P = 96.5e3;
    const double w1 = ss_omega(1, L, EI, m), f1 = w1 / (2 * PI), T1 = 1 / f1;
    const double v = 0.5 * 2 * f1 * L, fv = 1.25 * T1, dt = T1 / 250;
    const double ref = fryba_max(P, L, EI, m, v, L / v + fv);
    const double wst = P * L * L * L / (48 * EI);
    char json[1024];
    for (int modal = 0; modal <= 1; modal++) {
        snprintf(json, sizeof json,
                 "{ \"bridge\": { \"spans\": [%.17g], \"elements_per_span\": 10, \"EI\": %.17g,"
                 " \"mass_per_length\": %.17g, \"damping\": { \"ratio\": 0 } },"
                 " \"vehicle\": { \"axles\": [ { \"x\": 0, \"load\": %.17g } ] },"
                 " \"analysis\": { \"speed\": %.17g, \"dt\": %.17g, \"solver\": \"%s\"%s,"
                 " \"free_vibration\": %.17g }, \"output\": { \"histories\": false } }",
                 L, EI, m, P, v, dt, modal ? "modal" : "fem",
                 modal ? ", \"modes\": 8, \"static_correction\": true" : "", fv);
        vbi_results r;
        if (!run_ok(json, &r))
            return;
        CHECK_REL(r.daf.deflection_max, ref, 2e-3);
        CHECK_REL(r.daf.deflection_daf, ref / wst, 2e-3);
        /* the static crossing is sampled at steps: its max is P L^3/48EI
         * to 6 (v dt/2)^2/L^2 = 2.4e-5 (the curvature of the influence line
         * at mid-span, the load at most v dt/2 away); 1e-4 */
        CHECK_REL(r.daf.deflection_static_max, wst, 1e-4);
        vbi_results_free(&r);
    }
}

/* One mode, no static correction, alpha = 0.618: DAF_1 = (96/pi^4) sin(2 pi
 * a/(1+a))/(1-a) = 1.74287 (validation/one_mode derives it). At dt = T1/500
 * the average-acceleration error is (w1 dt)^2/12 = 1.3e-5 (measured
 * -1.3e-5); 1e-4 leaves a margin of 7, and the one-mode normalisation errors
 * this guards against (96/pi^4 vs 1, a mode shape missing at the load) are
 * 1.5 % or more. */
static void one_mode_closed_form(void)
{
    const double L = 19.3, EI = 6.85e9, m = 3410, P = 74.2e3, a = 0.618;
    const double w1 = ss_omega(1, L, EI, m), f1 = w1 / (2 * PI), T1 = 1 / f1;
    const double daf1 = 96 / pow(PI, 4) * sin(2 * PI * a / (1 + a)) / (1 - a);
    CHECK_NEAR(daf1, 1.7429, 5e-5); /* the quoted four digits */
    char json[1024];
    snprintf(json, sizeof json,
             "{ \"bridge\": { \"spans\": [%.17g], \"elements_per_span\": 12, \"EI\": %.17g,"
             " \"mass_per_length\": %.17g, \"damping\": { \"ratio\": 0 } },"
             " \"vehicle\": { \"axles\": [ { \"x\": 0, \"load\": %.17g } ] },"
             " \"analysis\": { \"speed\": %.17g, \"dt\": %.17g, \"solver\": \"modal\","
             " \"modes\": 1, \"static_correction\": false, \"free_vibration\": %.17g },"
             " \"output\": { \"histories\": false } }",
             L, EI, m, P, 2 * a * f1 * L, T1 / 500, 1.25 * T1);
    vbi_results r;
    if (!run_ok(json, &r))
        return;
    CHECK_REL(r.daf.deflection_max / (P * L * L * L / (48 * EI)), daf1, 1e-4);
    CHECK_REL(r.daf.deflection_daf, daf1, 1e-4);
    vbi_results_free(&r);
}

/* Sprung mass (Yang & Yau 1997 / Biggs 1964, E = 2.87 GPa) against the RK4
 * reference with 20 modes. Coarse vbi: 16 elements, dt = T1/400. Sizes: the
 * 20-mode reference is within 6e-6 (peak deflection) and 4e-5 (peak
 * acceleration) of the converged one (validation/sprung_mass, convergence
 * table); at T1/400 vbi's step error is (w1 dt)^2/12 = 2e-5 for mode 1 and
 * larger for mode 3 and the mass's 0.55 w1 coupling, which the acceleration
 * feels most (measured +2.5e-5 and -2.9e-4). 5e-4 and 3e-3 keep a margin of
 * 10 or more and still catch a lost inertia or gravity term (percents). */
static void sprung_mass_against_rk4(void)
{
    const sm_ref c = {25.0, 2.87e9 * 2.9, 2303, 5750, 1.595e6, 100 / 3.6, VBI_GRAVITY};
    const double T1 = 2 * PI / ss_omega(1, c.L, c.EI, c.m), dt = T1 / 400;
    const double wN = ss_omega(SM_N, c.L, c.EI, c.m);
    double ref_defl, ref_acc;
    sm_reference(&c, dt, (int)ceil(wN * dt / 0.4), &ref_defl, &ref_acc);
    char json[1024];
    snprintf(json, sizeof json,
             "{ \"bridge\": { \"spans\": [25], \"elements_per_span\": 16, \"E\": 2.87e9,"
             " \"I\": 2.9, \"mass_per_length\": 2303, \"damping\": { \"ratio\": 0 } },"
             " \"vehicle\": { \"axles\": [ { \"x\": 0, \"mass\": 5750, \"tyre_k\": 1.595e6 } ] },"
             " \"analysis\": { \"speed_kmh\": 100, \"dt\": %.17g, \"solver\": \"fem\" },"
             " \"output\": { \"histories\": true } }",
             dt);
    vbi_results r;
    if (!run_ok(json, &r))
        return;
    const vbi_history *H = &r.history;
    const int cd = column(H, "daf_deflection_m"), cf = column(H, "contact_force_N_axle0");
    CHECK(cd >= 0 && cf >= 0);
    if (cd >= 0 && cf >= 0) {
        double defl = 0, acc = 0;
        for (long k = 0; k < H->n_rows; k++) {
            defl = fmax(defl, cell(H, k, cd));
            acc = fmax(acc, fabs(cell(H, k, cf) - r.static_axle_load[0]) / 5750);
        }
        CHECK_REL(defl, ref_defl, 5e-4);
        CHECK_REL(acc, ref_acc, 3e-3);
    }
    vbi_results_free(&r);
}

/* Quarter car over a bump that throws the wheel: the compression-only tyre
 * never pulls, the airborne steps are counted (and are the rows with force
 * exactly 0); with "linear" the tyre pulls and nothing is counted. */
#define QUARTER_CAR \
    "{ \"bridge\": { \"spans\": [18.4], \"elements_per_span\": 16, \"EI\": 4.7e9," \
    " \"mass_per_length\": 2850 }," \
    " \"vehicle\": { \"bodies\": [ { \"name\": \"sprung\", \"mass\": 250 } ]," \
    " \"axles\": [ { \"x\": 0, \"mass\": 37.5, \"tyre_k\": 163250," \
    " \"suspension\": { \"body\": \"sprung\", \"k\": 15825, \"c\": 1500 } } ] }," \
    " \"road\": { \"features\": [ { \"type\": \"bump\", \"x\": 7.35, \"length\": 0.6," \
    " \"height\": 0.04 } ] }," \
    " \"analysis\": { \"speed_kmh\": 60, \"dt\": 4e-4, \"solver\": \"fem\"," \
    " \"contact\": \"%s\" }," \
    " \"output\": { \"histories\": true } }"

static void quarter_car_lift_off(void)
{
    char json[1024];
    for (int linear = 0; linear <= 1; linear++) {
        snprintf(json, sizeof json, QUARTER_CAR, linear ? "linear" : "compression_only");
        vbi_results r;
        if (!run_ok(json, &r))
            return;
        const vbi_history *H = &r.history;
        const int cf = column(H, "contact_force_N_axle0");
        CHECK(cf >= 0);
        if (cf < 0) {
            vbi_results_free(&r);
            return;
        }
        long zero = 0, negative = 0;
        for (long k = 0; k < H->n_rows; k++) {
            zero += cell(H, k, cf) == 0;
            negative += cell(H, k, cf) < 0;
        }
        if (!linear) {
            CHECK_INT(negative, 0);
            CHECK(r.contact_force_min[0] >= 0);
            CHECK(r.loss_steps[0] > 0);
            /* free_vibration 0: the last row is the exit step, on the road */
            CHECK_INT(zero, r.loss_steps[0]);
        } else {
            CHECK(negative > 0);
            CHECK(r.contact_force_min[0] < 0);
            CHECK_INT(r.loss_steps[0], 0);
        }
        vbi_results_free(&r);
    }
}

/* ---- limits and invariants --------------------------------------------------------- */

/* DAF of deflection and moment -> 1 as the speed -> 0 on a smooth road, for a
 * moving force and a sprung mass. Bound: the one-mode solution's dynamic
 * part is -(alpha/(1 - alpha^2)) sin(w1 t) (Fryba §1.3.2), so |DAF - 1| <=
 * alpha/(1 - alpha^2) ~ alpha; with 2 % damping and the vehicle's own bounce
 * measured values are far below (2e-5 .. 2e-7), so the check is the limit,
 * and the bound is the theory's. alpha = 4e-3 .. 5e-4 here; dt = 5 ms (18
 * steps per period of the first mode, 10.9 Hz: the quasi-static response
 * needs no more) keeps the slowest run at 18 000 steps. */
static void daf_tends_to_one(void)
{
    const double L = 12.7, f1 = PI / (2 * L * L) * sqrt(2.35e9 / 1870);
    char json[1024];
    for (int veh = 0; veh <= 1; veh++) {
        double last = INFINITY;
        for (double kmh = 4; kmh >= 0.5; kmh /= 2) {
            snprintf(json, sizeof json,
                     "{ \"bridge\": { \"spans\": [12.7], \"elements_per_span\": 12,"
                     " \"EI\": 2.35e9, \"mass_per_length\": 1870 },"
                     " \"vehicle\": { \"axles\": [ %s ] },"
                     " \"analysis\": { \"speed_kmh\": %.17g, \"dt\": 0.005, \"solver\": \"modal\","
                     " \"modes\": 6 }, \"output\": { \"histories\": false } }",
                     veh ? "{ \"x\": 0, \"mass\": 4200, \"tyre_k\": 1.6e6 }"
                         : "{ \"x\": 0, \"load\": 61500 }",
                     kmh);
            vbi_results r;
            if (!run_ok(json, &r))
                return;
            const double alpha = kmh / 3.6 / (2 * f1 * L);
            const double bound = alpha / (1 - alpha * alpha);
            CHECK_NEAR(r.daf.deflection_daf, 1, bound);
            CHECK_NEAR(r.daf.moment_daf, 1, bound);
            last = fabs(r.daf.deflection_daf - 1);
            vbi_results_free(&r);
        }
        /* at 0.5 km/h (alpha = 5e-4) the measured excess is 2.5e-7 (force)
         * and 4e-7 (sprung mass); 1e-5 = alpha/50 */
        CHECK(last < 1e-5);
    }
}

/* Second order in dt: the mid-span deflection at t = 0.4 s (a multiple of
 * every dt) for dt = 0.5, 0.25, 0.125 ms; the successive differences shrink
 * by 4 for average acceleration (Newmark 1959; error O(dt^2)). Accepted:
 * [3.8, 4.2]. Why: the next term of the error is relative O((w dt)^2) for the
 * highest mode that matters (mode 3, 54 Hz: (w3 dt)^2 = 0.03 at 0.5 ms), so
 * the ratio may stray a few percent from 4; measured 3.997 and 3.996. At
 * 1 ms it still reads 4.10, outside the asymptotic range, hence 0.5 ms. A
 * first-order slip (a load at the wrong end of the step) would give 2. */
static void dt_second_order(void)
{
    char json[1024];
    for (int veh = 0; veh <= 1; veh++) {
        double w[3];
        for (int i = 0; i < 3; i++) {
            const double dt = 5e-4 / (1 << i);
            snprintf(json, sizeof json,
                     "{ \"bridge\": { \"spans\": [21.3], \"elements_per_span\": 16, \"EI\": 7.9e9,"
                     " \"mass_per_length\": 2650, \"damping\": { \"ratio\": 0.015 } },"
                     " \"vehicle\": { \"axles\": [ %s ] },"
                     " \"analysis\": { \"speed_kmh\": 97, \"dt\": %.17g, \"solver\": \"fem\" },"
                     " \"output\": { \"histories\": true } }",
                     veh ? "{ \"x\": 0, \"mass\": 4200, \"tyre_k\": 1.6e6 }"
                         : "{ \"x\": 0, \"load\": 61500 }",
                     dt);
            vbi_results r;
            if (!run_ok(json, &r))
                return;
            const long k = lround(0.4 / dt);
            const int cd = column(&r.history, "daf_deflection_m");
            CHECK(cd >= 0 && k < r.history.n_rows);
            CHECK_NEAR(cell(&r.history, k, 0), 0.4, 1e-12); /* the row is at t = 0.4 s */
            w[i] = cd >= 0 ? cell(&r.history, k, cd) : NAN;
            vbi_results_free(&r);
        }
        const double ratio = (w[0] - w[1]) / (w[1] - w[2]);
        CHECK(ratio >= 3.8 && ratio <= 4.2);
        if (!(ratio >= 3.8 && ratio <= 4.2))
            fprintf(stderr, "dt_second_order: ratio %.6f (vehicle %d)\n", ratio, veh);
    }
}

/* Energy: undamped bridge, a moving force, 1.5 s of free vibration. Average
 * acceleration conserves the energy of a linear undamped system exactly
 * (E_{n+1} - E_n = (f_n + f_{n+1})/2 . (u_{n+1} - u_n), zero once the force
 * is off at both ends of the step), so after the exit bridge_energy_J is
 * constant to round-off. Measured drift over the 1500 steps: 1.2e-12 (fem),
 * 4e-13 (modal); 1e-10 leaves a factor 80, while a damping ratio of only
 * 1e-6 would drain 2 xi w1 dt = 8e-11 per step, 1e-7 over the window. */
static void energy_conserved_after_exit(void)
{
    char json[1024];
    for (int modal = 0; modal <= 1; modal++) {
        snprintf(json, sizeof json,
                 "{ \"bridge\": { \"spans\": [21.3], \"elements_per_span\": 16, \"EI\": 7.9e9,"
                 " \"mass_per_length\": 2650, \"damping\": { \"ratio\": 0 } },"
                 " \"vehicle\": { \"axles\": [ { \"x\": 0, \"load\": 61500 } ] },"
                 " \"analysis\": { \"speed_kmh\": 97, \"dt\": 0.001, \"solver\": \"%s\","
                 " \"free_vibration\": 1.5 }, \"output\": { \"histories\": true } }",
                 modal ? "modal" : "fem");
        vbi_results r;
        if (!run_ok(json, &r))
            return;
        const vbi_history *H = &r.history;
        const int ce = column(H, "bridge_energy_J"), cx = column(H, "front_axle_x_m_v0");
        CHECK(ce >= 0 && cx >= 0);
        if (ce >= 0 && cx >= 0) {
            const double v = 97 / 3.6;
            double E0 = NAN, drift = 0;
            long n = 0;
            for (long k = 0; k < H->n_rows; k++) {
                /* the force left at least one step before this row */
                if (cell(H, k, cx) < 21.3 + v * 0.001)
                    continue;
                if (!n++)
                    E0 = cell(H, k, ce);
                drift = fmax(drift, fabs(cell(H, k, ce) - E0));
            }
            CHECK(n > 1400);
            CHECK(E0 > 0);
            CHECK(drift <= 1e-10 * E0);
        }
        vbi_results_free(&r);
    }
}

/* Modal with every mode and the static correction is the fem solution in
 * another basis: maxima and every history column agree to round-off, on a
 * class B road with the two-axle lorry of SPEC §4, both axles lifting off a
 * bump. Size: the modes of dsygvd are accurate to ~eps ||K|| / gap, and the
 * frequency range of this 16-element model spans ~1e5 in omega^2, so the
 * transform loses ~1e-11 (measured 4e-11 at most); 1e-9 holds a factor 25,
 * while a mode too few or a wrong static correction differs by > 1e-4. The
 * lift-off counts must be equal: the active sets must not part. */
#define ALL_MODES_CASE \
    "{ \"bridge\": { \"spans\": [27.4], \"elements_per_span\": 16, \"EI\": 1.93e10," \
    " \"mass_per_length\": 3350, \"damping\": { \"ratio\": 0.02, \"modes\": [1, 2] } }," \
    " \"vehicle\": { \"bodies\": [ { \"name\": \"body\", \"mass\": 22000," \
    " \"pitch_inertia\": 9.0e4, \"x\": 2.75 } ]," \
    " \"axles\": [ { \"x\": 0, \"mass\": 1500, \"tyre_k\": 3.5e6," \
    " \"suspension\": { \"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4 } }," \
    " { \"x\": 5.5, \"mass\": 1500, \"tyre_k\": 3.5e6," \
    " \"suspension\": { \"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4 } } ] }," \
    " \"road\": { \"class\": \"B\", \"seed\": 7, \"approach_length\": 10," \
    " \"features\": [ { \"type\": \"bump\", \"x\": 9.2, \"length\": 0.5, \"height\": 0.15 } ] }," \
    " \"analysis\": { \"speed_kmh\": 80, \"dt\": 0.001, \"solver\": \"%s\"%s," \
    " \"free_vibration\": 0.5 }, \"output\": { \"points\": [6.85], \"histories\": true } }"

static void modal_all_modes_is_fem(void)
{
    char json[2048];
    vbi_results rf, rm;
    snprintf(json, sizeof json, ALL_MODES_CASE, "fem", "");
    if (!run_ok(json, &rf))
        return;
    snprintf(json, sizeof json, ALL_MODES_CASE, "modal",
             ", \"modes\": 32, \"static_correction\": true");
    if (!run_ok(json, &rm)) {
        vbi_results_free(&rf);
        return;
    }
    CHECK_INT(rf.bridge_dofs, 32);
    CHECK_INT(rm.modes, 32);
    const double tol = 1e-9;
    CHECK(rf.loss_steps[0] > 0 && rf.loss_steps[1] > 0);
    CHECK_INT(rm.loss_steps[0], rf.loss_steps[0]);
    CHECK_INT(rm.loss_steps[1], rf.loss_steps[1]);
    CHECK_REL(rm.daf.deflection_max, rf.daf.deflection_max, tol);
    CHECK_REL(rm.daf.moment_max, rf.daf.moment_max, tol);
    CHECK_REL(rm.daf.moment_min, rf.daf.moment_min, tol);
    CHECK_REL(rm.shear_support_max, rf.shear_support_max, tol);
    CHECK_REL(rm.acceleration_max, rf.acceleration_max, tol);
    CHECK_REL(rm.points[0].deflection_max, rf.points[0].deflection_max, tol);
    CHECK_REL(rm.points[0].moment_max, rf.points[0].moment_max, tol);
    CHECK_REL(rm.body_acceleration_max, rf.body_acceleration_max, tol);
    for (int a = 0; a < 2; a++) {
        CHECK_REL(rm.contact_force_max[a], rf.contact_force_max[a], tol);
        CHECK_NEAR(rm.contact_force_min[a], rf.contact_force_min[a],
                   tol * rf.contact_force_max[a]);
    }
    const vbi_history *A = &rf.history, *B = &rm.history;
    CHECK_INT(B->n_cols, A->n_cols);
    CHECK_INT(B->n_rows, A->n_rows);
    if (A->n_cols == B->n_cols && A->n_rows == B->n_rows)
        for (int c = 0; c < A->n_cols; c++) {
            CHECK(!strcmp(A->names[c], B->names[c]));
            double scale = 0, diff = 0;
            for (long k = 0; k < A->n_rows; k++) {
                scale = fmax(scale, fabs(cell(A, k, c)));
                diff = fmax(diff, fabs(cell(A, k, c) - cell(B, k, c)));
            }
            if (!(diff <= tol * scale))
                fprintf(stderr, "modal_all_modes_is_fem: column %s differs by %.3g of %.3g\n",
                        A->names[c], diff, scale);
            CHECK(diff <= tol * scale);
        }
    vbi_results_free(&rf);
    vbi_results_free(&rm);
}

/* The fem path solves each wheel's z = A0^{-1} r_c from its element's
 * contact vector every step, beside the free solution (bridge_fem.c), so
 * nothing carries over when a wheel changes element. Wheels crossing
 * elements at both extremes against the modal path with all modes (the
 * same system in another basis, so round-off agreement as in
 * modal_all_modes_is_fem, same 1e-9): at 144 km/h and dt = 0.05 s a wheel
 * moves 2 m a step, past a whole 1.71 m element; at 50 km/h, dt = 1 ms, the
 * vehicle in -x enters each element over its right node; both on a rough
 * road. */
#define CROSSING_CASE \
    "{ \"bridge\": { \"spans\": [27.4], \"elements_per_span\": 16, \"EI\": 1.93e10," \
    " \"mass_per_length\": 3350, \"damping\": { \"ratio\": 0.02, \"modes\": [1, 2] } }," \
    " \"vehicle\": { \"direction\": \"%s\", \"axles\": [ { \"x\": 0, \"mass\": 1500," \
    " \"tyre_k\": 3.5e6, \"tyre_c\": 2.0e3 }, { \"x\": 3.9, \"mass\": 2100, \"tyre_k\": 3.1e6 } ] }," \
    " \"road\": { \"class\": \"C\", \"seed\": 5, \"approach_length\": 6 }," \
    " \"analysis\": { \"speed_kmh\": %g, \"dt\": %g, \"solver\": \"%s\"%s," \
    " \"free_vibration\": 0.2 }, \"output\": { \"points\": [6.85] } }"

static void fem_columns_across_elements(void)
{
    const char *dir[2] = {"+x", "-x"};
    const double kmh[2] = {144, 50}, dt[2] = {0.05, 0.001};
    for (int k = 0; k < 2; k++) {
        char json[2048];
        vbi_results rf, rm;
        snprintf(json, sizeof json, CROSSING_CASE, dir[k], kmh[k], dt[k], "fem", "");
        if (!run_ok(json, &rf))
            return;
        snprintf(json, sizeof json, CROSSING_CASE, dir[k], kmh[k], dt[k], "modal",
                 ", \"modes\": 32, \"static_correction\": true");
        if (!run_ok(json, &rm)) {
            vbi_results_free(&rf);
            return;
        }
        const double tol = 1e-9;
        CHECK(rf.daf.deflection_max > 0);
        CHECK_REL(rm.daf.deflection_max, rf.daf.deflection_max, tol);
        CHECK_REL(rm.daf.moment_max, rf.daf.moment_max, tol);
        CHECK_REL(rm.points[0].deflection_max, rf.points[0].deflection_max, tol);
        CHECK_REL(rm.shear_support_max, rf.shear_support_max, tol);
        CHECK_REL(rm.acceleration_max, rf.acceleration_max, tol);
        for (int a = 0; a < 2; a++)
            CHECK_REL(rm.contact_force_max[a], rf.contact_force_max[a], tol);
        vbi_results_free(&rf);
        vbi_results_free(&rm);
    }
}

/* Segments (issue 18) on both solution paths: a bridge with a damaged,
 * heavier stretch, its 14 elements remeshed around the segment ends into 16
 * (32 DOFs); the modal path with all 32 modes is the fem path to 1e-9, as in
 * modal_all_modes_is_fem (the same round-off argument, which needs the mesh
 * to leave no sliver beside a segment end: K's condition grows as the
 * shortest element's le^-4, and a node merely inserted at 11.6 m, 0.14 m
 * from a uniform one, made the paths differ by 2e-9). The --set path a
 * study or Sobol analysis uses reaches the factor. */
#define SEGMENT_CASE \
    "{ \"bridge\": { \"spans\": [27.4], \"elements_per_span\": 14, \"EI\": 1.93e10," \
    " \"mass_per_length\": 3350, \"segments\": [ { \"from\": 9.1, \"to\": 11.6," \
    " \"EI_factor\": 0.5, \"mass_factor\": 1.2 } ] }," \
    " \"vehicle\": { \"axles\": [ { \"x\": 0, \"mass\": 4500, \"tyre_k\": 3.5e6 }," \
    " { \"x\": 4.5, \"load\": 97000 } ] }," \
    " \"road\": { \"class\": \"B\", \"seed\": 3, \"approach_length\": 10 }," \
    " \"analysis\": { \"speed_kmh\": 77, \"dt\": 0.001, \"solver\": \"%s\"%s," \
    " \"free_vibration\": 0.3 }, \"output\": { \"points\": [10.3] } }"

static void segments_on_both_paths(void)
{
    char json[2048];
    vbi_results rf, rm;
    snprintf(json, sizeof json, SEGMENT_CASE, "fem", "");
    if (!run_ok(json, &rf))
        return;
    snprintf(json, sizeof json, SEGMENT_CASE, "modal", ", \"modes\": 32");
    if (!run_ok(json, &rm)) {
        vbi_results_free(&rf);
        return;
    }
    CHECK_INT(rf.bridge_dofs, 32);
    const double tol = 1e-9;
    CHECK_REL(rm.daf.deflection_max, rf.daf.deflection_max, tol);
    CHECK_REL(rm.daf.moment_max, rf.daf.moment_max, tol);
    CHECK_REL(rm.points[0].deflection_max, rf.points[0].deflection_max, tol);
    CHECK_REL(rm.contact_force_max[0], rf.contact_force_max[0], tol);
    vbi_results_free(&rf);
    vbi_results_free(&rm);

    vbi_doc *doc = NULL;
    vbi_case c;
    vbi_error err;
    snprintf(json, sizeof json, SEGMENT_CASE, "fem", "");
    CHECK_INT(vbi_doc_parse(json, "case.json", ".", &doc, &err), VBI_OK);
    CHECK_INT(vbi_doc_set(doc, "bridge.segments.0.EI_factor=0.35", &err), VBI_OK);
    CHECK_INT(vbi_doc_to_case(doc, &c, &err), VBI_OK);
    CHECK_INT(c.bridge.n_segments, 1);
    CHECK(c.bridge.segments[0].EI_factor == 0.35);
    CHECK(c.bridge.segments[0].mass_factor == 1.2);
    vbi_case_free(&c);
    CHECK_INT(vbi_doc_set(doc, "bridge.segments.0.to=30", &err), VBI_OK);
    CHECK_INT(vbi_doc_to_case(doc, &c, &err), VBI_ECONFIG);
    CHECK_STR_CONTAINS(err.msg, "bridge.segments.0.to");
    vbi_doc_destroy(doc);
}

/* A -x crossing of a symmetric span mirrors the +x one (issue 18): the
 * sprung two-axle lorry entering from the right over a smooth road sees
 * the mirror image of the bridge, so the mid-span DAF is the same and the
 * response at x is the +x response at L - x, on both paths. Why 1e-7: the
 * mirrored mesh's node coordinates differ from the original's by rounding
 * (1e-15 relative), the modal path's modes by the eigensolver's round-off
 * (1e-12 here); 1e-7 is the bound, far above both, while a wrong
 * sign of a convective term or an axle order reversed moves the DAF by
 * more than 1e-4 (the tyre dashpots act on v dw/dx). */
#define MIRROR_CASE \
    "{ \"bridge\": { \"spans\": [31.3], \"elements_per_span\": 20, \"EI\": 2.4e10," \
    " \"mass_per_length\": 3900 }," \
    " \"vehicle\": { \"direction\": \"%s\", \"start\": 4.5, \"bodies\": [ { \"name\": \"b\", " \
    " \"mass\": 17500, \"pitch_inertia\": 6.1e4, \"x\": 2.35 } ]," \
    " \"axles\": [ { \"x\": 0, \"mass\": 1200, \"tyre_k\": 3.1e6, \"tyre_c\": 4.0e3," \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.7e6, \"c\": 2.6e4 } }," \
    " { \"x\": 4.7, \"mass\": 1350, \"tyre_k\": 3.4e6, \"tyre_c\": 4.0e3," \
    " \"suspension\": { \"body\": \"b\", \"k\": 2.0e6, \"c\": 3.1e4 } } ] }," \
    " \"analysis\": { \"speed_kmh\": 93, \"dt\": 0.001, \"solver\": \"%s\"," \
    " \"free_vibration\": 0.4 }, \"output\": { \"points\": [%.17g] } }"

static void minus_x_mirrors_plus_x(void)
{
    const char *solvers[2] = {"fem", "modal"};
    const double L = 31.3, xp = 9.85;
    for (int k = 0; k < 2; k++) {
        char json[2048];
        vbi_results rp, rm;
        snprintf(json, sizeof json, MIRROR_CASE, "+x", solvers[k], xp);
        if (!run_ok(json, &rp))
            return;
        snprintf(json, sizeof json, MIRROR_CASE, "-x", solvers[k], L - xp);
        if (!run_ok(json, &rm)) {
            vbi_results_free(&rp);
            return;
        }
        const double tol = 1e-7;
        CHECK_INT(rm.steps, rp.steps);
        CHECK_REL(rm.daf.deflection_daf, rp.daf.deflection_daf, tol);
        CHECK_REL(rm.daf.deflection_max, rp.daf.deflection_max, tol);
        CHECK_REL(rm.daf.moment_daf, rp.daf.moment_daf, tol);
        CHECK_REL(rm.points[0].deflection_max, rp.points[0].deflection_max, tol);
        CHECK_REL(rm.points[0].deflection_static_max, rp.points[0].deflection_static_max, tol);
        CHECK_REL(rm.points[0].moment_max, rp.points[0].moment_max, tol);
        CHECK_REL(rm.contact_force_max[0], rp.contact_force_max[0], tol);
        CHECK_REL(rm.contact_force_max[1], rp.contact_force_max[1], tol);
        CHECK(rp.daf.deflection_daf > 1.001); /* a dynamic case, not a static one */
        /* the histories: the vehicle position mirrors, the mid-span responses
         * (dynamic and static) are equal step by step */
        const int xcol = column(&rp.history, "front_axle_x_m_v0");
        const char *cols[3] = {"daf_deflection_m", "daf_moment_Nm", "daf_static_deflection_m"};
        CHECK(xcol >= 0 && rm.history.n_rows == rp.history.n_rows);
        for (long i = 0; xcol >= 0 && i < rp.history.n_rows && i < rm.history.n_rows; i++)
            CHECK_NEAR(cell(&rm.history, i, xcol), L - cell(&rp.history, i, xcol), 1e-9);
        for (int q = 0; q < 3; q++) {
            const int c = column(&rp.history, cols[q]);
            double worst = 0, peak = 0;
            for (long i = 0; c >= 0 && i < rp.history.n_rows && i < rm.history.n_rows; i++) {
                peak = fmax(peak, fabs(cell(&rp.history, i, c)));
                worst = fmax(worst, fabs(cell(&rm.history, i, c) - cell(&rp.history, i, c)));
            }
            CHECK(peak > 0);
            CHECK(worst <= tol * peak);
        }
        vbi_results_free(&rp);
        vbi_results_free(&rm);
    }
}

/* Two moving forces meeting (one +x, one -x) give exactly the sum of each
 * alone: the system is linear, so superposition holds to round-off (1e-10
 * of the peak, as in two_vehicles_superpose). */
static void meeting_forces_superpose(void)
{
    const char *bridge = "\"bridge\": {\"spans\": [27.4], \"elements_per_span\": 16, "
                         "\"EI\": 2.2e10, \"mass_per_length\": 4100},"
                         "\"analysis\": {\"dt\": 0.002, \"solver\": \"fem\", "
                         "\"free_vibration\": 0.5},";
    const char *v1 = "{\"start\": 3.0, \"speed_kmh\": 61, \"axles\": [{\"x\": 0, "
                     "\"load\": 95000}]}";
    const char *v2 = "{\"direction\": \"-x\", \"start\": 7.5, \"speed_kmh\": 83, "
                     "\"axles\": [{\"x\": 0, \"load\": 132000}, {\"x\": 4.2, \"load\": 61000}]}";
    char both[2048], one[1024], two[1024];
    snprintf(both, sizeof both, "{%s \"vehicles\": [%s, %s]}", bridge, v1, v2);
    snprintf(one, sizeof one, "{%s \"vehicles\": [%s]}", bridge, v1);
    snprintf(two, sizeof two, "{%s \"vehicles\": [%s]}", bridge, v2);
    vbi_results rb, r1, r2;
    if (!run_ok(both, &rb))
        return;
    if (!run_ok(one, &r1) || !run_ok(two, &r2)) {
        vbi_results_free(&rb);
        return;
    }
    const char *cols[2] = {"daf_deflection_m", "daf_moment_Nm"};
    for (int q = 0; q < 2; q++) {
        const int cb = column(&rb.history, cols[q]), c1 = column(&r1.history, cols[q]),
                  c2 = column(&r2.history, cols[q]);
        CHECK(cb >= 0 && c1 >= 0 && c2 >= 0);
        if (cb < 0 || c1 < 0 || c2 < 0)
            break;
        const long rows =
            r1.history.n_rows < r2.history.n_rows ? r1.history.n_rows : r2.history.n_rows;
        double peak = 0, err = 0;
        for (long i = 0; i < rows; i++) {
            const double w = cell(&rb.history, i, cb);
            peak = fmax(peak, fabs(w));
            err = fmax(err, fabs(w - cell(&r1.history, i, c1) - cell(&r2.history, i, c2)));
        }
        CHECK(rows > 100);
        CHECK(peak > 0);
        CHECK(err <= 1e-10 * peak);
    }
    /* they meet: both are on the bridge together at some step */
    const int x1 = column(&rb.history, "front_axle_x_m_v0"), x2 = column(&rb.history, "front_axle_x_m_v1");
    int met = 0;
    for (long i = 0; x1 >= 0 && x2 >= 0 && i < rb.history.n_rows; i++) {
        const double a = cell(&rb.history, i, x1), b = cell(&rb.history, i, x2);
        met |= a > 0 && a < 27.4 && b > 0 && b < 27.4;
    }
    CHECK(met);
    vbi_results_free(&rb);
    vbi_results_free(&r1);
    vbi_results_free(&r2);
}

/* The static axle loads carry the vehicle's whole weight: their sum is g x the
 * total mass (the tyres are the only springs to ground). One Cholesky solve
 * per vehicle, cond < 1e3: 1e-12 relative. Two vehicles, two kinds. */
static void static_axle_loads_sum_to_weight(void)
{
    const char *json =
        "{ \"bridge\": { \"spans\": [31.2], \"elements_per_span\": 12, \"EI\": 2.9e10,"
        " \"mass_per_length\": 4100 },"
        " \"vehicles\": [ { \"bodies\": [ { \"name\": \"body\", \"mass\": 22000,"
        " \"pitch_inertia\": 9.0e4, \"x\": 2.1 } ],"
        " \"axles\": [ { \"x\": 0, \"mass\": 1500, \"tyre_k\": 3.5e6,"
        " \"suspension\": { \"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4 } },"
        " { \"x\": 5.5, \"mass\": 1700, \"tyre_k\": 3.9e6,"
        " \"suspension\": { \"body\": \"body\", \"k\": 2.4e6, \"c\": 3.0e4 } } ] },"
        " { \"start\": 20, \"bodies\": [ { \"name\": \"sprung\", \"mass\": 250 } ],"
        " \"axles\": [ { \"x\": 0, \"mass\": 37.5, \"tyre_k\": 163250,"
        " \"suspension\": { \"body\": \"sprung\", \"k\": 15825, \"c\": 1500 } } ] } ],"
        " \"analysis\": { \"speed_kmh\": 70, \"dt\": 0.002 },"
        " \"output\": { \"histories\": false } }";
    vbi_results r;
    if (!run_ok(json, &r))
        return;
    CHECK_INT(r.n_axles, 3);
    const double lorry = r.static_axle_load[0] + r.static_axle_load[1];
    CHECK_REL(lorry, VBI_GRAVITY * (22000 + 1500 + 1700), 1e-12);
    CHECK_REL(r.static_axle_load[2], VBI_GRAVITY * (250 + 37.5), 1e-12);
    /* lever rule for the body's share, plus each axle's own weight */
    CHECK_REL(r.static_axle_load[0], VBI_GRAVITY * (22000 * (5.5 - 2.1) / 5.5 + 1500), 1e-12);
    vbi_results_free(&r);
}

/* ---- divergence and errors ----------------------------------------------------------- */

/* Divergence detection. The scheme is unconditionally stable for the linear
 * part and the contact law is passive, so no valid input makes it blow up;
 * the detector (a non-finite state -> VBI_EDIVERGED with step and time) is
 * exercised here by floating-point overflow instead: a moving force of
 * 1e306 N set on the case struct (the configuration would refuse it; it is
 * positive and finite, so the vehicle accepts it). Not an instability. */
static void divergence_detected_on_overflow(void)
{
    const char *json =
        "{ \"bridge\": { \"spans\": [21.3], \"elements_per_span\": 16, \"EI\": 7.9e9,"
        " \"mass_per_length\": 2650 },"
        " \"vehicle\": { \"axles\": [ { \"x\": 0, \"load\": 61500 } ] },"
        " \"analysis\": { \"speed_kmh\": 97, \"dt\": 0.001, \"solver\": \"fem\" } }";
    vbi_error err = {VBI_OK, ""};
    vbi_doc *doc = NULL;
    vbi_case c;
    memset(&c, 0, sizeof c);
    CHECK(vbi_doc_parse(json, "case.json", ".", &doc, &err) == VBI_OK);
    CHECK(doc && vbi_doc_to_case(doc, &c, &err) == VBI_OK);
    c.vehicles[0].axles[0].load = 1e306;
    vbi_results r;
    const vbi_status st = vbi_run(&c, NULL, NULL, &r, &err);
    CHECK_INT(st, VBI_EDIVERGED);
    CHECK_STR_CONTAINS(err.msg, "diverged at step");
    CHECK_STR_CONTAINS(err.msg, "(t = ");
    if (st == VBI_OK)
        vbi_results_free(&r);
    vbi_case_free(&c);
    vbi_doc_destroy(doc);
}

static void error_no_vehicle(void)
{
    const char *json =
        "{ \"bridge\": { \"spans\": [21.3], \"elements_per_span\": 16, \"EI\": 7.9e9,"
        " \"mass_per_length\": 2650 }, \"analysis\": { \"speed_kmh\": 97 } }";
    vbi_error err = {VBI_OK, ""};
    vbi_results r;
    CHECK_INT(run_json(json, NULL, &r, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "vehicle: a run needs a vehicle");
}

/* A road file that ends before the path does: the message names the file's
 * key (and, qualified, the configuration file), the end and what is missing. */
static void error_profile_too_short(void)
{
    char dir[] = "/tmp/vbi_test_solverXXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char path[256];
    snprintf(path, sizeof path, "%s/short.csv", dir);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f)
        return;
    fprintf(f, "x_m,elevation_m\n-5,0\n4.2,0.0013\n10.5,0\n");
    fclose(f);
    const char *json =
        "{ \"bridge\": { \"spans\": [21.3], \"elements_per_span\": 16, \"EI\": 7.9e9,"
        " \"mass_per_length\": 2650 },"
        " \"vehicle\": { \"axles\": [ { \"x\": 0, \"mass\": 4200, \"tyre_k\": 1.6e6 } ] },"
        " \"road\": { \"file\": \"short.csv\" }, \"analysis\": { \"speed_kmh\": 97 } }";
    vbi_error err = {VBI_OK, ""};
    vbi_results r;
    CHECK_INT(run_json(json, dir, &r, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "case.json: road.file:");
    CHECK_STR_CONTAINS(err.msg, "ends at x = 10.5 m");
    remove(path);
    rmdir(dir);
}

/* A coarse bridge with fewer DOFs than the 10 frequencies the results
 * report: both solvers run on it (the model then holds every mode it has),
 * "auto" takes the modes there are, and only an explicit modal count beyond
 * the model is refused, naming that count. (It was refused on every solver
 * as "analysis.modes: 10 modes asked for", a count nobody gave.) */
static void coarse_bridge_has_fewer_modes(void)
{
    static const char *head =
        "{ \"bridge\": { \"spans\": [21.3], \"elements_per_span\": 2, \"EI\": 7.9e9,"
        " \"mass_per_length\": 2650 },"
        " \"vehicle\": { \"axles\": [ { \"x\": 0, \"mass\": 4200, \"tyre_k\": 1.6e6 } ] },"
        " \"analysis\": { \"speed_kmh\": 97, ";
    char json[768];
    vbi_results r;
    /* 2 elements, 3 nodes x 2 DOFs less the two supports' deflections */
    snprintf(json, sizeof json, "%s%s } }", head, "\"solver\": \"fem\", \"modes\": 10");
    if (run_ok(json, &r)) {
        CHECK_INT(r.n_bridge_freq, 4);
        /* the FE frequency is an upper bound converging as h^4: one Hermite
         * cubic with consistent mass is 11 % high (sqrt(120) against pi^2),
         * so two are within 11/16 = 0.7 %: 1 % */
        CHECK(r.bridge_freq_hz[0] > ss_omega(1, 21.3, 7.9e9, 2650) / (2 * PI));
        CHECK_REL(r.bridge_freq_hz[0], ss_omega(1, 21.3, 7.9e9, 2650) / (2 * PI), 1e-2);
        vbi_results_free(&r);
    }
    snprintf(json, sizeof json, "%s%s } }", head, "\"modes\": 3");
    if (run_ok(json, &r)) {
        CHECK_INT(r.modes, 3);
        CHECK_INT(r.n_bridge_freq, 4);
        vbi_results_free(&r);
    }
    snprintf(json, sizeof json, "%s%s } }", head, "\"modes\": \"auto\"");
    if (run_ok(json, &r)) {
        CHECK(r.modes >= 3 && r.modes <= 4); /* at least 3, at most the model's */
        vbi_results_free(&r);
    }
    snprintf(json, sizeof json, "%s%s } }", head, "\"modes\": 5");
    vbi_error err = {VBI_OK, ""};
    CHECK_INT(run_json(json, NULL, &r, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg,
                       "analysis.modes: 5 modes asked for, but the bridge model has only 4 DOFs");
    /* a caller's own count beyond the model is refused too, not cut down
     * to the model's DOFs */
    vbi_case c;
    vbi_doc *doc = NULL;
    memset(&c, 0, sizeof c);
    CHECK_INT(vbi_doc_parse(json, "case.json", ".", &doc, &err), VBI_OK);
    CHECK_INT(vbi_doc_to_case(doc, &c, &err), VBI_OK);
    vbi_model *m = NULL;
    CHECK_INT(vbi_model_create(&c.bridge, 5, 0, &m, &err), VBI_EINVAL);
    CHECK(m == NULL);
    CHECK_INT(vbi_model_create(&c.bridge, 3, 0, &m, &err), VBI_OK);
    if (m) {
        CHECK_INT(vbi_model_modes(m)->count, 4); /* the floor: every mode it has */
        vbi_model_destroy(m);
    }
    vbi_case_free(&c);
    vbi_doc_destroy(doc);
}

static void error_too_many_steps(void)
{
    const char *json =
        "{ \"bridge\": { \"spans\": [21.3], \"elements_per_span\": 16, \"EI\": 7.9e9,"
        " \"mass_per_length\": 2650 },"
        " \"vehicle\": { \"axles\": [ { \"x\": 0, \"load\": 61500 } ] },"
        " \"analysis\": { \"speed_kmh\": 97, \"dt\": 1e-9 } }";
    vbi_error err = {VBI_OK, ""};
    vbi_results r;
    CHECK_INT(run_json(json, NULL, &r, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "analysis.dt:");
    CHECK_STR_CONTAINS(err.msg, "the limit is");
}

/* Two vehicles: two moving constant forces on a linear bridge give exactly
 * the sum of the responses to each alone (superposition), history by history;
 * each vehicle keeps its own start and speed. Round-off tolerance: the three
 * runs differ only in the order of the same floating-point sums. */
static void two_vehicles_superpose(void)
{
    const char *bridge = "\"bridge\": {\"spans\": [27.4], \"elements_per_span\": 16, "
                         "\"EI\": 2.2e10, \"mass_per_length\": 4100},"
                         "\"analysis\": {\"dt\": 0.002, \"solver\": \"fem\", "
                         "\"free_vibration\": 0.5},";
    const char *v1 = "{\"start\": 3.0, \"speed_kmh\": 61, \"axles\": [{\"x\": 0, "
                     "\"load\": 95000}]}";
    const char *v2 = "{\"start\": 11.5, \"speed_kmh\": 83, \"axles\": [{\"x\": 0, "
                     "\"load\": 132000}, {\"x\": 4.2, \"load\": 61000}]}";
    char both[2048], one[1024], two[1024];
    snprintf(both, sizeof both, "{%s \"vehicles\": [%s, %s]}", bridge, v1, v2);
    vbi_results rb, r1, r2;
    if (!run_ok(both, &rb))
        return;
    /* Each alone stops free_vibration after its own exit, so compare the
     * rows all three runs share. */
    snprintf(one, sizeof one, "{%s \"vehicles\": [%s]}", bridge, v1);
    snprintf(two, sizeof two, "{%s \"vehicles\": [%s]}", bridge, v2);
    if (!run_ok(one, &r1) || !run_ok(two, &r2)) {
        vbi_results_free(&rb);
        return;
    }
    const int cb = column(&rb.history, "daf_deflection_m"), c1 = column(&r1.history, "daf_deflection_m"),
              c2 = column(&r2.history, "daf_deflection_m");
    const int mb = column(&rb.history, "daf_moment_Nm"), m1 = column(&r1.history, "daf_moment_Nm"),
              m2 = column(&r2.history, "daf_moment_Nm");
    CHECK(cb >= 0 && c1 >= 0 && c2 >= 0);
    /* While both single runs are still going (each stops free_vibration after
     * its own exit), the pair's response is their sum. */
    const long rows = r1.history.n_rows < r2.history.n_rows ? r1.history.n_rows : r2.history.n_rows;
    double wmax = 0, emax = 0, mmax = 0, emom = 0;
    for (long i = 0; i < rows && cb >= 0 && c1 >= 0 && c2 >= 0; i++) {
        const double w = cell(&rb.history, i, cb), ws = cell(&r1.history, i, c1) + cell(&r2.history, i, c2);
        const double mo = cell(&rb.history, i, mb), ms = cell(&r1.history, i, m1) + cell(&r2.history, i, m2);
        wmax = fmax(wmax, fabs(w));
        mmax = fmax(mmax, fabs(mo));
        emax = fmax(emax, fabs(w - ws));
        emom = fmax(emom, fabs(mo - ms));
    }
    CHECK(rows > 100);
    CHECK(wmax > 0);
    CHECK(emax <= 1e-10 * wmax);
    CHECK(emom <= 1e-10 * mmax);
    /* axle loads of both vehicles are reported, in order */
    CHECK_INT(rb.n_axles, 3);
    CHECK_NEAR(rb.static_axle_load[0], 95000, 1e-9);
    CHECK_NEAR(rb.static_axle_load[2], 61000, 1e-9);
    vbi_results_free(&rb);
    vbi_results_free(&r1);
    vbi_results_free(&r2);
}

/* ---- the stepper's shortcuts against its plain path ------------------------------ */

/* Every number of a run document but its timings, in document order. */
typedef struct numbers_seen {
    double v[4096];
    int n, overflow;
} numbers_seen;

static void seen_open(void *user, const char *key, int is_array, int hidden)
{
    (void)user, (void)key, (void)is_array, (void)hidden;
}
static void seen_close(void *user) { (void)user; }
static void seen_text(void *user, const char *key, const char *s) { (void)user, (void)key, (void)s; }
static void seen_boolean(void *user, const char *key, int b) { (void)user, (void)key, (void)b; }
static void seen_numbers(void *user, const char *key, const double *v, int n, const char *unit,
                         int is_integer, int is_array)
{
    (void)unit, (void)is_integer, (void)is_array;
    numbers_seen *ns = user;
    if (key && (!strcmp(key, "time_s") || !strcmp(key, "setup_s") ||
                !strcmp(key, "integration_s")))
        return;
    for (int i = 0; i < n; i++) {
        if (ns->n == (int)(sizeof ns->v / sizeof *ns->v)) {
            ns->overflow = 1;
            return;
        }
        ns->v[ns->n++] = v[i];
    }
}

static void document_numbers(const vbi_results *r, numbers_seen *ns)
{
    ns->n = ns->overflow = 0;
    const vbi_results_visitor v = {seen_open, seen_close, seen_numbers, seen_text,
                                   seen_boolean, ns, 0};
    vbi_results_visit(r, &v);
}

/* The case `json` (NULL: the seed case; "@PATH": the file PATH) with `sets` applied, run on the
 * stepper's shortcuts (the bridge skipped while at rest and unloaded, the
 * fused free-vibration step and site responses, the capacitance kept while
 * the wheels are on the approach) and on
 * its plain path (every coordinate integrated from step 0, each operation
 * on its own): every number of the run document and every history cell
 * must be bitwise the same, since the shortcuts only leave out arithmetic
 * whose result is exactly zero or do the same arithmetic in one pass. No
 * tolerance: a reordered sum would show here. */
static void same_on_path(const char *json, const char *const *sets, int reference)
{
    vbi_error err = {VBI_OK, ""};
    vbi_doc *doc = NULL;
    vbi_case c;
    memset(&c, 0, sizeof c);
    vbi_status st = !json        ? vbi_doc_load(NULL, &doc, &err)
                    : json[0] == '@' ? vbi_doc_load(json + 1, &doc, &err)
                                     : vbi_doc_parse(json, "case.json", ".", &doc, &err);
    for (int i = 0; !st && sets[i]; i++)
        st = vbi_doc_set(doc, sets[i], &err);
    if (!st)
        st = vbi_doc_to_case(doc, &c, &err);
    if (st)
        fprintf(stderr, "case: %s\n", err.msg);
    CHECK_INT(st, VBI_OK);
    vbi_doc_destroy(doc);
    if (st)
        return;
    vbi_results r[2];
    static numbers_seen ns[2];
    for (int plain = 0; plain <= 1; plain++) {
        solve_plain_steps = plain ? reference : 0;
        st = vbi_run(&c, NULL, NULL, &r[plain], &err);
        solve_plain_steps = 0;
        if (st)
            fprintf(stderr, "run failed: %s\n", err.msg);
        CHECK_INT(st, VBI_OK);
        if (st) {
            if (plain)
                vbi_results_free(&r[0]);
            vbi_case_free(&c);
            return;
        }
        document_numbers(&r[plain], &ns[plain]);
    }
    CHECK(!ns[0].overflow && ns[0].n > 50);
    CHECK_INT(ns[1].n, ns[0].n);
    int same = ns[0].n == ns[1].n;
    for (int i = 0; same && i < ns[0].n; i++)
        same = !memcmp(&ns[0].v[i], &ns[1].v[i], sizeof(double));
    CHECK(same);
    const vbi_history *H0 = &r[0].history, *H1 = &r[1].history;
    CHECK_INT(H1->n_rows, H0->n_rows);
    CHECK_INT(H1->n_cols, H0->n_cols);
    if (H0->n_rows == H1->n_rows && H0->n_cols == H1->n_cols && H0->data)
        CHECK(!memcmp(H0->data, H1->data,
                      sizeof(double) * (size_t)H0->n_rows * (size_t)H0->n_cols));
    vbi_results_free(&r[0]);
    vbi_results_free(&r[1]);
    vbi_case_free(&c);
}

static void same_on_plain_path(const char *json, const char *const *sets)
{
    same_on_path(json, sets, 1);
}

/* A sprung two-axle lorry with tyre dashpots (the slope rows of the
 * contacts) and a second vehicle entering later from farther away, both
 * directions. */
#define SHORTCUT_CASE \
    "{ \"bridge\": { \"spans\": [23.7], \"elements_per_span\": 14, \"EI\": 1.9e10," \
    " \"mass_per_length\": 3300, \"damping\": { \"ratio\": 0.017, \"modes\": [1, 2] } }," \
    " \"vehicles\": [ { \"direction\": \"%s\", \"start\": %.17g, \"speed_kmh\": 71," \
    " \"bodies\": [ { \"name\": \"b\", \"mass\": 16300, \"pitch_inertia\": 5.7e4," \
    " \"x\": 2.2 } ], \"axles\": [ { \"x\": 0, \"mass\": 1150, \"tyre_k\": 3.3e6," \
    " \"tyre_c\": 3.7e3, \"suspension\": { \"body\": \"b\", \"k\": 1.6e6, \"c\": 2.4e4 } }," \
    " { \"x\": 4.4, \"mass\": 1270, \"tyre_k\": 3.2e6, \"tyre_c\": 3.1e3," \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.9e6, \"c\": 2.9e4 } } ] }," \
    " { \"direction\": \"%s\", \"start\": 13.9, \"speed_kmh\": 97," \
    " \"axles\": [ { \"x\": 0, \"load\": 83000 } ] } ]," \
    " \"road\": { \"class\": \"C\", \"seed\": 7 }," \
    " \"analysis\": { \"dt\": 0.0015, \"solver\": \"%s\", \"modes\": 7," \
    " \"static_correction\": %s, \"free_vibration\": 0.6 }," \
    " \"output\": { \"points\": [7.15, 16.3], \"histories\": %s } }"

/* A light lorry jumping a 0.2 m bump on the approach: both wheels leave
 * the road there (the active set changes while the bridge is at rest, so
 * the kept capacitance is dropped and made again) and land before the
 * bridge. */
#define LIFT_OFF_APPROACH \
    "{ \"bridge\": { \"spans\": [23.7], \"elements_per_span\": 14, \"EI\": 1.9e10," \
    " \"mass_per_length\": 3300 }, \"vehicle\": { \"start\": 12.5, \"speed_kmh\": 105," \
    " \"bodies\": [ { \"name\": \"b\", \"mass\": 5300, \"pitch_inertia\": 5.7e4, \"x\": 2.2 } ]," \
    " \"axles\": [ { \"x\": 0, \"mass\": 1150, \"tyre_k\": 3.3e6, \"tyre_c\": 3.7e3," \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.6e6, \"c\": 2.4e4 } }," \
    " { \"x\": 4.4, \"mass\": 1270, \"tyre_k\": 3.2e6, \"tyre_c\": 3.1e3," \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.9e6, \"c\": 2.9e4 } } ] }," \
    " \"road\": { \"features\": [ { \"type\": \"bump\", \"x\": -7.3, \"length\": 0.3," \
    " \"height\": 0.2 } ] }," \
    " \"analysis\": { \"dt\": 0.001, \"solver\": \"%s\", \"free_vibration\": 0.3 }," \
    " \"output\": { \"points\": [9.1], \"histories\": true } }"

/* The same light lorry without tyre dashpots (tyre_c = 0: the modal path
 * takes its wheels as a pair, contact.h2) jumping a 0.1 m bump ON the
 * bridge at 8.3 m: both wheels leave the road and land again while both
 * are on the bridge, so the pair's active-set changes (update_active_set)
 * are made with the bridge moving. */
#define LIFT_OFF_BRIDGE \
    "{ \"bridge\": { \"spans\": [23.7], \"elements_per_span\": 14, \"EI\": 1.9e10," \
    " \"mass_per_length\": 3300 }, \"vehicle\": { \"start\": 3.0, \"speed_kmh\": 105," \
    " \"bodies\": [ { \"name\": \"b\", \"mass\": 5300, \"pitch_inertia\": 5.7e4, \"x\": 2.2 } ]," \
    " \"axles\": [ { \"x\": 0, \"mass\": 1150, \"tyre_k\": 3.3e6, \"tyre_c\": 0," \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.6e6, \"c\": 2.4e4 } }," \
    " { \"x\": 4.4, \"mass\": 1270, \"tyre_k\": 3.2e6, \"tyre_c\": 0," \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.9e6, \"c\": 2.9e4 } } ] }," \
    " \"road\": { \"features\": [ { \"type\": \"bump\", \"x\": 8.3, \"length\": 0.3," \
    " \"height\": 0.1 } ] }," \
    " \"analysis\": { \"dt\": 0.001, \"solver\": \"%s\", \"free_vibration\": 0.3 }," \
    " \"output\": { \"points\": [9.1], \"histories\": true } }"

/* History column `name` of r, or -1. */
static int history_col(const vbi_history *h, const char *name)
{
    for (int j = 0; j < h->n_cols; j++)
        if (!strcmp(h->names[j], name))
            return j;
    return -1;
}

/* Steps with axle `axle` (behind the front axle by `behind` m, +x) off the
 * road (contact force 0) while it is on the bridge (0, L). */
static long lifted_on_bridge(const vbi_results *r, int axle, double behind, double L)
{
    char name[64];
    snprintf(name, sizeof name, "contact_force_N_axle%d", axle);
    const vbi_history *h = &r->history;
    const int jx = history_col(h, "front_axle_x_m_v0"), jf = history_col(h, name);
    CHECK(jx >= 0 && jf >= 0);
    if (jx < 0 || jf < 0)
        return 0;
    long n = 0;
    for (long i = 0; i < h->n_rows; i++) {
        const double *row = h->data + (size_t)i * (size_t)h->n_cols;
        const double x = row[jx] - behind;
        n += x > 0 && x < L && row[jf] == 0;
    }
    return n;
}

static void shortcuts_are_bitwise(void)
{
    const char *solvers[2] = {"fem", "modal"};
    const char *none[] = {NULL};
    const char *no_hist[] = {"output.histories=false", NULL};
    for (int k = 0; k < 2; k++) {
        char solver[64];
        snprintf(solver, sizeof solver, "analysis.solver=%s", solvers[k]);
        /* the seed case: the lorry enters after a 100 m run-up */
        const char *seed[] = {solver, NULL};
        const char *seed_nh[] = {solver, "output.histories=false", NULL};
        same_on_plain_path(NULL, seed);
        same_on_plain_path(NULL, seed_nh);
        /* the lorry on the bridge at t = 0 (start 0) or entering after 3.2
         * m, +x and -x, histories on and off, with and without the static
         * correction */
        for (int v = 0; v < 4; v++) {
            char json[4096];
            const char *dir = v & 1 ? "-x" : "+x";
            snprintf(json, sizeof json, SHORTCUT_CASE, dir, v & 2 ? 3.2 : 0.0, dir,
                     solvers[k], v & 2 ? "false" : "true", v < 2 ? "true" : "false");
            same_on_plain_path(json, none);
            same_on_plain_path(json, no_hist);
        }
        /* wheels off the road on the approach (and proof that they are) */
        char lift[4096];
        snprintf(lift, sizeof lift, LIFT_OFF_APPROACH, solvers[k]);
        same_on_plain_path(lift, none);
        vbi_results rl;
        if (run_ok(lift, &rl)) {
            CHECK(rl.loss_steps[0] > 0 && rl.loss_steps[1] > 0);
            vbi_results_free(&rl);
        }
        /* and on the bridge with the modal path's wheel pair (and proof) */
        snprintf(lift, sizeof lift, LIFT_OFF_BRIDGE, solvers[k]);
        same_on_plain_path(lift, none);
        if (run_ok(lift, &rl)) {
            const long l0 = lifted_on_bridge(&rl, 0, 0, 23.7), l1 = lifted_on_bridge(&rl, 1, 4.4, 23.7);
            if (!(l0 > 0 && l1 > 0))
                fprintf(stderr, "%s: wheels off the road on the bridge %ld, %ld steps\n",
                        solvers[k], l0, l1);
            CHECK(l0 > 0 && l1 > 0);
            vbi_results_free(&rl);
        }
        /* meeting traffic: the second vehicle the other way */
        char json[4096];
        snprintf(json, sizeof json, SHORTCUT_CASE, "+x", 5.1, "-x", solvers[k], "true", "true");
        same_on_plain_path(json, none);
        /* a braking vehicle (vehicle.acceleration, the pitching moment m a h) */
        same_on_plain_path("@configs/braking_lorry.json", seed);
        /* three continuous spans with a weakened segment, tyres that may
         * pull, the modes chosen by "auto" */
        const char *viaduct[] = {solver, "bridge.segments=[{\"from\": 10, \"to\": 12.5, "
                                         "\"EI_factor\": 0.5}]",
                                 "analysis.contact=linear", "analysis.modes=auto", NULL};
        same_on_plain_path("@configs/viaduct_3span.json", viaduct);
    }
    /* fem with wheels crossing a 0.5 m element in about one 20 ms step */
    const char *coarse_dt[] = {"analysis.solver=fem", "bridge.elements_per_span=100",
                               "analysis.dt=0.02", NULL};
    same_on_plain_path(NULL, coarse_dt);
}

/* The fem step against the step as issue 17 found it (solve_plain_steps =
 * 2: the plain path, fem_history's two vbi_band_symv calls and their sum,
 * and LAPACK's dpbtrs for y and for each wheel's z): every number and
 * history cell bitwise the same where the BLAS adds dot products in index
 * order (blas_order.h), which is dpbtrs's order the written-out
 * substitutions follow. With another BLAS (OpenBLAS's Prescott kernel)
 * dpbtrs itself rounds differently and no comparison is made. Cases: the
 * seed lorry (2 wheels, so 3 right-hand sides side by side), two vehicles
 * with tyre dashpots and a moving force, a wheel lifting off, three spans
 * with tyres that may pull, 100 elements at dt 0.02 s, a 5-axle
 * articulated lorry (6 right-hand sides: a second group of lanes). */
static void fem_step_is_lapacks(void)
{
    if (!blas_dot_in_order()) {
        fprintf(stderr, "fem_step_is_lapacks: this BLAS adds dot products out of index "
                        "order: dpbtrs rounds otherwise, not compared\n");
        return;
    }
    const char *fem[] = {"analysis.solver=fem", NULL};
    const char *none[] = {NULL};
    same_on_path(NULL, fem, 2);
    char json[4096];
    snprintf(json, sizeof json, SHORTCUT_CASE, "+x", 5.1, "-x", "fem", "true", "true");
    same_on_path(json, none, 2);
    char lift[4096];
    snprintf(lift, sizeof lift, LIFT_OFF_APPROACH, "fem");
    same_on_path(lift, none, 2);
    const char *viaduct[] = {"analysis.solver=fem", "analysis.contact=linear", NULL};
    same_on_path("@configs/viaduct_3span.json", viaduct, 2);
    const char *coarse_dt[] = {"analysis.solver=fem", "bridge.elements_per_span=100",
                               "analysis.dt=0.02", NULL};
    same_on_path(NULL, coarse_dt, 2);
    same_on_path("@configs/concrete_short_span.json", fem, 2);
}

/* Every allocation of vbi_model_create and of vbi_run failing in turn: each
 * returns VBI_ENOMEM cleanly (ASan in make sanitize checks for leaks). */
static void allocation_failures(void)
{
    const char *json =
        "{\"bridge\": {\"spans\": [18.3], \"elements_per_span\": 6, \"EI\": 1.1e10, "
        "\"mass_per_length\": 3100},"
        "\"vehicle\": {\"bodies\": [{\"mass\": 9000}], \"axles\": [{\"x\": 0, \"mass\": 700, "
        "\"tyre_k\": 2e6, \"suspension\": {\"body\": \"body0\", \"k\": 8e5, \"c\": 9e3}}]},"
        "\"road\": {\"class\": \"B\", \"approach_length\": 2},"
        "\"analysis\": {\"speed_kmh\": 70, \"dt\": 0.004, \"modes\": 3},"
        "\"output\": {\"points\": [4.5]}}";
    vbi_doc *doc;
    vbi_case c;
    CHECK_INT(vbi_doc_parse(json, "case.json", ".", &doc, NULL), VBI_OK);
    CHECK_INT(vbi_doc_to_case(doc, &c, NULL), VBI_OK);
    for (int solver = 0; solver < 2; solver++) {
        c.analysis.solver = solver ? VBI_SOLVER_FEM : VBI_SOLVER_MODAL;
        vbi_results r;
        vbi_alloc_fail_after(-1);
        CHECK_INT(vbi_run(&c, NULL, NULL, &r, NULL), VBI_OK);
        vbi_results_free(&r);
        const long n = vbi_alloc_fail_after(-1);
        CHECK(n > 20);
        int bad = 0;
        for (long i = 0; i < n; i++) {
            vbi_alloc_fail_after(i);
            const vbi_status st = vbi_run(&c, NULL, NULL, &r, NULL);
            vbi_alloc_fail_after(-1);
            bad += st != VBI_ENOMEM;
            if (st == VBI_OK)
                vbi_results_free(&r);
        }
        CHECK_INT(bad, 0);
    }
    vbi_model *m;
    vbi_alloc_fail_after(-1);
    CHECK_INT(vbi_model_create(&c.bridge, 4, 0, &m, NULL), VBI_OK);
    vbi_model_destroy(m);
    const long n = vbi_alloc_fail_after(-1);
    for (long i = 0; i < n; i++) {
        vbi_alloc_fail_after(i);
        CHECK_INT(vbi_model_create(&c.bridge, 4, 0, &m, NULL), VBI_ENOMEM);
        vbi_alloc_fail_after(-1);
    }
    vbi_case_free(&c);
    vbi_doc_destroy(doc);
}

/* Review findings, each pinned by a test:
 * - a response point on a support (here the DAF point on the interior
 *   support of two spans) shares nothing wrongly with the support's shear
 *   site: with all modes the modal path still equals fem there, shear
 *   included;
 * - DAFs are max |dynamic| / max |static| (SPEC §2), so the hogging moment
 *   over the interior support has a finite DAF near 1 at crawl speed;
 * - a NaN DAF point in a library case means mid-span of span 1, and a point
 *   off the bridge is an input error, not a crash. */
static void support_points_and_daf_magnitudes(void)
{
#define SUPPORT_CASE                                                                       \
        "{\"bridge\": {\"spans\": [21.3, 21.3], \"elements_per_span\": 8, \"EI\": 1.9e10, " \
        "\"mass_per_length\": 3300}," \
        "\"vehicle\": {\"bodies\": [{\"mass\": 14000}], \"axles\": [{\"x\": 0, \"mass\": 900, " \
        "\"tyre_k\": 2.4e6, \"suspension\": {\"body\": \"body0\", \"k\": 1.1e6, \"c\": 2e4}}, " \
        "{\"x\": 4.1, \"mass\": 900, \"tyre_k\": 2.4e6, \"suspension\": {\"body\": \"body0\", " \
        "\"k\": 1.1e6, \"c\": 2e4}}]}," \
        "\"road\": {\"class\": \"B\", \"approach_length\": 3}," \
        "\"analysis\": {\"speed_kmh\": %g, \"dt\": 0.002, \"solver\": \"%s\", \"modes\": 31, " \
        "\"free_vibration\": 0.3, \"daf_point\": 21.3}," \
        "\"output\": {\"points\": [21.3, 0], \"histories\": false}}"
    char json[2048];
    vbi_results rf, rm;
    snprintf(json, sizeof json, SUPPORT_CASE, 66.0, "fem");
    if (!run_ok(json, &rf))
        return;
    snprintf(json, sizeof json, SUPPORT_CASE, 66.0, "modal");
    if (!run_ok(json, &rm)) {
        vbi_results_free(&rf);
        return;
    }
    /* all 31 modes, corrected: round-off agreement as in modal_all_modes_is_fem */
    CHECK_REL(rm.shear_support_max, rf.shear_support_max, 1e-9);
    CHECK_REL(rm.daf.moment_max, rf.daf.moment_max, 1e-9);
    CHECK_REL(rm.points[0].moment_max, rf.points[0].moment_max, 1e-9);
    CHECK(isfinite(rf.daf.moment_daf) && rf.daf.moment_static_max > 0);
    vbi_results_free(&rf);
    vbi_results_free(&rm);
    /* crawl speed on a smooth road: the hogging moment's DAF tends to 1
     * (alpha = v/(2 f1 L) ~ 3e-3 here, so |DAF - 1| is of that order) */
    snprintf(json, sizeof json, SUPPORT_CASE, 1.5, "fem");
    vbi_doc *doc;
    vbi_case c;
    vbi_error err;
    CHECK_INT(vbi_doc_parse(json, "case.json", ".", &doc, &err), VBI_OK);
    CHECK_INT(vbi_doc_set(doc, "road.class=smooth", &err), VBI_OK);
    CHECK_INT(vbi_doc_to_case(doc, &c, &err), VBI_OK);
    vbi_results r;
    CHECK_INT(vbi_run(&c, NULL, NULL, &r, &err), VBI_OK);
    CHECK(fabs(r.daf.moment_daf - 1) < 0.02);
    CHECK(fabs(r.daf.deflection_daf - 1) < 0.02 || !isfinite(r.daf.deflection_daf));
    vbi_results_free(&r);
    /* the library's NaN DAF point, and one off the bridge */
    c.analysis.daf_point = NAN;
    CHECK_INT(vbi_run(&c, NULL, NULL, &r, &err), VBI_OK);
    CHECK_NEAR(r.daf_point, 21.3 / 2, 1e-12);
    vbi_results_free(&r);
    c.analysis.daf_point = 50.0;
    CHECK_INT(vbi_run(&c, NULL, NULL, &r, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "analysis.daf_point");
    c.analysis.daf_point = 10.0;
    c.analysis.points[0] = -1;
    CHECK_INT(vbi_run(&c, NULL, NULL, &r, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "output.points.0");
    vbi_case_free(&c);
    vbi_doc_destroy(doc);
}

/* Models above the dense threshold come from ARPACK, whose Fortran state is
 * shared across the process: parallel jobs that each build such a model must
 * neither crash nor differ from the same job run alone (fixed start vector,
 * one solve at a time). 2 x 110 elements = 438 DOFs > 400. */
static void arpack_models_in_parallel(void)
{
    const char *json =
        "{\"bridge\": {\"spans\": [24.1, 24.1], \"elements_per_span\": 110, \"EI\": 2.7e10, "
        "\"mass_per_length\": 3900},"
        "\"vehicle\": {\"axles\": [{\"x\": 0, \"load\": 110000}, {\"x\": 3.3, \"load\": 90000}]},"
        "\"road\": {\"approach_length\": 1},"
        "\"analysis\": {\"speed_kmh\": 75, \"dt\": 0.004, \"modes\": 6, \"free_vibration\": 0.1},"
        "\"output\": {\"histories\": false}}";
    vbi_doc *doc;
    vbi_error err;
    CHECK_INT(vbi_doc_parse(json, "case.json", ".", &doc, &err), VBI_OK);
    enum { NJ = 6 };
    vbi_job jobs[NJ];
    for (int j = 0; j < NJ; j++) {
        vbi_job_init(&jobs[j]);
        jobs[j].n_values = 1;
        snprintf(jobs[j].values[0].path, VBI_PATH_SIZE, "bridge.EI");
        jobs[j].values[0].number = 2.1e10 + 0.23e10 * j;
    }
    char names[1][VBI_OUTPUT_NAME_SIZE] = {"deflection.dynamic_max"};
    double r1[NJ], r2[NJ];
    vbi_case base;
    vbi_case_source src;
    CHECK_INT(vbi_doc_case_source(doc, &base, &src, &err), VBI_OK);
    vbi_jobs_config cfg = {&src, jobs, NJ,   (const char(*)[VBI_OUTPUT_NAME_SIZE])names, 1,
                           NULL, NULL, NULL, 1, NULL, NULL, NULL, NULL};
    CHECK_INT(vbi_jobs_run(&cfg, r1, &err), VBI_OK);
    cfg.threads = 2;
    CHECK_INT(vbi_jobs_run(&cfg, r2, &err), VBI_OK);
    for (int j = 0; j < NJ; j++) {
        CHECK(r1[j] == r2[j]);
        vbi_case c;
        vbi_results r;
        CHECK_INT(vbi_doc_job_case(doc, &jobs[j], &c, &err), VBI_OK);
        c.analysis.histories = 0;
        CHECK_INT(vbi_run(&c, NULL, NULL, &r, &err), VBI_OK);
        CHECK(r.daf.deflection_max == r1[j]); /* alone: the same bits */
        CHECK(r.bridge_dofs > 400);
        vbi_results_free(&r);
        vbi_case_free(&c);
    }
    vbi_case_free(&base);
    vbi_doc_destroy(doc);
}

/* Issue 10: no cap on the axles of a train. A 60-axle train of moving
 * forces (2.5 m apart, 150 m long, more than the old limit of 32 axles)
 * crosses a 30 m span on both paths; the problem is linear, so the
 * mid-span deflection history of the train is the sum of the single force's
 * history shifted by 2.5 m / 25 m/s = 100 steps per axle (superposition,
 * exact up to round-off: 1e-9 of the peak covers the sum of 60 histories). */
static vbi_status train_history(int n_axles, const char *solver, double free_vib,
                                vbi_results *r)
{
    static char json[16384];
    int len = snprintf(json, sizeof json,
                       "{\"bridge\": {\"spans\": [30.0], \"elements_per_span\": 20, \"EI\": "
                       "2.9e10, \"mass_per_length\": 5200},"
                       "\"vehicle\": {\"axles\": [");
    for (int i = 0; i < n_axles; i++)
        len += snprintf(json + len, sizeof json - (size_t)len, "%s{\"x\": %.1f, \"load\": 1.7e5}",
                        i ? ", " : "", 2.5 * i);
    snprintf(json + len, sizeof json - (size_t)len,
             "]}, \"road\": {\"approach_length\": 2.0},"
             "\"analysis\": {\"speed\": 25, \"dt\": 0.001, \"solver\": \"%s\", \"modes\": 6, "
             "\"free_vibration\": %.17g}}",
             solver, free_vib);
    vbi_doc *doc;
    vbi_error err;
    vbi_case c;
    vbi_status st = vbi_doc_parse(json, "train.json", ".", &doc, &err);
    if (st)
        return st;
    st = vbi_doc_to_case(doc, &c, &err);
    vbi_doc_destroy(doc);
    if (st)
        return st;
    st = vbi_run(&c, NULL, NULL, r, &err);
    if (st)
        fprintf(stderr, "train: %s\n", err.msg);
    vbi_case_free(&c);
    return st;
}

static void sixty_axle_train(void)
{
    const char *solvers[2] = {"modal", "fem"};
    for (int k = 0; k < 2; k++) {
        vbi_results train, one;
        CHECK_INT(train_history(60, solvers[k], 0.5, &train), VBI_OK);
        CHECK_INT(train_history(1, solvers[k], 0.5 + 59 * 0.1, &one), VBI_OK);
        CHECK_INT(train.n_axles, 60);
        CHECK(train.history.n_rows == one.history.n_rows);
        const int col = 2; /* daf_deflection_m */
        CHECK(!strcmp(train.history.names[col], "daf_deflection_m"));
        const long n = train.history.n_rows;
        double peak = 0, worst = 0;
        for (long t = 0; t < n; t++) {
            double sum = 0;
            for (int i = 0; i < 60; i++)
                if (t - 100 * i >= 0)
                    sum += one.history.data[(size_t)(t - 100 * i) * one.history.n_cols + col];
            const double w = train.history.data[(size_t)t * train.history.n_cols + col];
            peak = fmax(peak, fabs(w));
            worst = fmax(worst, fabs(w - sum));
        }
        CHECK(peak > 0.01); /* tens of millimetres under 10 MN of train */
        CHECK(worst <= 1e-9 * peak);
        vbi_results_free(&train);
        vbi_results_free(&one);
    }
}

/* The modal path's pairs of tyre contacts keep their contact vectors side by
 * side (contact.h2) for the contact solve's two-lane dot products: at every
 * step with both wheels of a pair on the bridge, through every element
 * change and while one wheel is on and the other not, each lane is that
 * wheel's h bit for bit (the copy made when h is made, not a stale one of an
 * earlier element). The seed case (no tyre dashpots: the pair's dot
 * products take the lanes) and a lorry with a dashpot on its front tyre
 * (its pair never takes them, h2 is kept all the same). */
static void contact_pairs_follow_h(void)
{
    const char *cases[2] = {NULL, "{ \"vehicle\": { \"name\": \"damped\", \"bodies\": [ { \"name\":"
                                   " \"b\", \"mass\": 16300, \"pitch_inertia\": 5.7e4, \"x\": 2.2 } ],"
                                   " \"axles\": [ { \"x\": 0, \"mass\": 1150, \"tyre_k\": 3.3e6,"
                                   " \"tyre_c\": 3.7e3, \"suspension\": { \"body\": \"b\", \"k\": 1.6e6,"
                                   " \"c\": 2.4e4 } }, { \"x\": 4.4, \"mass\": 1270, \"tyre_k\": 3.2e6,"
                                   " \"tyre_c\": 0, \"suspension\": { \"body\": \"b\", \"k\": 1.9e6,"
                                   " \"c\": 2.9e4 } } ] },"
                                   " \"bridge\": { \"spans\": [23.7], \"elements_per_span\": 14,"
                                   " \"EI\": 1.9e10, \"mass_per_length\": 3300 },"
                                   " \"analysis\": { \"speed_kmh\": 71, \"solver\": \"modal\", \"modes\": 7,"
                                   " \"free_vibration\": 0.2 } }"};
    for (int k = 0; k < 2; k++) {
        vbi_error err = {VBI_OK, ""};
        vbi_doc *doc = NULL;
        vbi_case c;
        memset(&c, 0, sizeof c);
        vbi_status st = cases[k] ? vbi_doc_parse(cases[k], "case.json", ".", &doc, &err)
                                 : vbi_doc_load(NULL, &doc, &err);
        if (!st)
            st = vbi_doc_to_case(doc, &c, &err);
        vbi_doc_destroy(doc);
        if (st)
            fprintf(stderr, "case: %s\n", err.msg);
        CHECK_INT(st, VBI_OK);
        vbi_sim *s = NULL;
        if (!st)
            CHECK_INT(vbi_sim_create(&c, NULL, NULL, &s, &err), VBI_OK);
        if (s) {
            CHECK(s->nc == 2 && s->ct[0].h2 && s->ct[1].h2 == s->ct[0].h2 + 1);
            long both = 0, one = 0, moves = 0, bad = 0;
            int e0 = -1;
            while (!vbi_sim_done(s) && vbi_sim_vehicles_on(s)) {
                CHECK_INT(vbi_sim_step(s, 1, &err), VBI_OK);
                const contact *a = &s->ct[0], *b = &s->ct[1];
                one += (a->m > 0) != (b->m > 0);
                if (!(a->m > 0 && b->m > 0))
                    continue;
                both++;
                moves += a->loc.element != e0;
                e0 = a->loc.element;
                for (int i = 0; i < 2; i++)
                    for (int j = 0; j < s->ct[i].m; j++)
                        bad += memcmp(&s->ct[i].h2[2 * j], &s->ct[i].h[j], sizeof(double)) != 0;
            }
            CHECK(both > 100 && one > 10 && moves > 10); /* the cases cross the bridge */
            CHECK_INT(bad, 0);
        }
        vbi_sim_destroy(s);
        vbi_case_free(&c);
    }
}

int main(void)
{
    RUN(moving_force_against_fryba);
    RUN(sixty_axle_train);
    RUN(one_mode_closed_form);
    RUN(sprung_mass_against_rk4);
    RUN(quarter_car_lift_off);
    RUN(daf_tends_to_one);
    RUN(dt_second_order);
    RUN(energy_conserved_after_exit);
    RUN(fem_step_is_lapacks);
    RUN(modal_all_modes_is_fem);
    RUN(fem_columns_across_elements);
    RUN(static_axle_loads_sum_to_weight);
    RUN(divergence_detected_on_overflow);
    RUN(error_no_vehicle);
    RUN(error_profile_too_short);
    RUN(error_too_many_steps);
    RUN(coarse_bridge_has_fewer_modes);
    RUN(two_vehicles_superpose);
    RUN(allocation_failures);
    RUN(support_points_and_daf_magnitudes);
    RUN(arpack_models_in_parallel);
    RUN(segments_on_both_paths);
    RUN(minus_x_mirrors_plus_x);
    RUN(meeting_forces_superpose);
    RUN(shortcuts_are_bitwise);
    RUN(contact_pairs_follow_h);
    return harness_finish();
}
