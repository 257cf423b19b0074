/* The registry of output quantities (see quantities.h): the run document,
 * its result names, and the history columns. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "post/quantities.h"

/* ---- the run document ---------------------------------------------------------
 *
 * One walk over the results, in document order. The JSON writer, the
 * result-name lookup, the list of names and their units all come from it, so
 * a quantity added here is a JSON key, a result name and a documented unit
 * at once. */

/* Returns 0 for a hidden subtree the visitor skips (then nothing is open). */
static int open_(const vbi_results_visitor *v, const char *key, int is_array, int hidden)
{
    if (hidden && v->skip_hidden)
        return 0;
    v->open(v->user, key, is_array, hidden);
    return 1;
}
static void close_(const vbi_results_visitor *v) { v->close(v->user); }
static void num(const vbi_results_visitor *v, const char *key, double x, const char *unit)
{
    v->numbers(v->user, key, &x, 1, unit, 0, 0);
}

static void count(const vbi_results_visitor *v, const char *key, double x)
{
    v->numbers(v->user, key, &x, 1, "", 1, 0);
}
static void nums(const vbi_results_visitor *v, const char *key, const double *x, int n,
                 const char *unit)
{
    v->numbers(v->user, key, x, n, unit, 0, 1);
}

static void signed_peak(const vbi_results_visitor *v, const char *key, const vbi_signed_peak *s,
                        const char *unit)
{
    open_(v, key, 0, 0);
    num(v, "dynamic_max", s->dynamic_max, unit);
    num(v, "static_max", s->static_max, unit);
    num(v, "daf", s->daf, "");
    close_(v);
}

/* SPEC §5: the governing sign, its headline values, then both signs. */
static void effect(const vbi_results_visitor *v, const char *key, const char *const signs[2],
                   const vbi_signed_peak s[2], int governing, const char *unit)
{
    open_(v, key, 0, 0);
    v->text(v->user, "governing", signs[governing]);
    num(v, "dynamic_max", s[governing].dynamic_max, unit);
    num(v, "static_max", s[governing].static_max, unit);
    num(v, "daf", s[governing].daf, "");
    for (int k = 0; k < 2; k++)
        signed_peak(v, signs[k], &s[k], unit);
}

static const char *const DEFLECTION_SIGNS[2] = {"down", "up"};
static const char *const MOMENT_SIGNS[2] = {"sagging", "hogging"};

/* deflection, moment (with dynamic_min) and stress of one point */
static void point_effects(const vbi_results_visitor *v, const vbi_point_result *p)
{
    effect(v, "deflection", DEFLECTION_SIGNS, p->deflection, p->deflection_governing, "_m");
    close_(v);
    effect(v, "moment", MOMENT_SIGNS, p->moment, p->moment_governing, "_Nm");
    num(v, "dynamic_min", p->moment_min, "_Nm");
    close_(v);
}

static void stress(const vbi_results_visitor *v, const vbi_point_result *p, int section)
{
    if (!open_(v, "stress", 0, !section))
        return;
    num(v, "bottom_max", p->stress_bottom_max, "_Pa");
    num(v, "top_min", p->stress_top_min, "_Pa");
    num(v, "range", p->stress_range, "_Pa");
    close_(v);
}

static void run_description(const vbi_results_visitor *v, const vbi_results *r)
{
    v->text(v->user, "solver", r->solver == VBI_SOLVER_FEM ? "fem" : "modal");
    count(v, "modes", r->modes);
    v->boolean(v->user, "static_correction", r->static_correction);
    num(v, "dt", r->dt, "_s");
    count(v, "steps", (double)r->steps);
    num(v, "speed", r->speed, "_m_s");
    num(v, "speed_kmh", r->speed * 3.6, "_kmh");
    open_(v, "bridge", 0, 0);
    count(v, "dofs", r->bridge_dofs);
    nums(v, "frequencies_hz", r->bridge_freq_hz, r->n_bridge_freq, "_hz");
    close_(v);
    open_(v, "vehicle", 0, 0);
    count(v, "dofs", r->vehicle_dofs);
    nums(v, "static_axle_loads_N", r->static_axle_load, r->n_axles, "_N");
    nums(v, "frequencies_hz", r->vehicle_freq_hz, r->n_vehicle_freq, "_hz");
    num(v, "gravity", VBI_GRAVITY, "_m_s2");
    close_(v);
    num(v, "daf_point", r->daf_point, "_m");
}

static void contact(const vbi_results_visitor *v, const vbi_results *r)
{
    open_(v, "contact", 0, 0);
    nums(v, "force_max", r->contact_force_max, r->n_axles, "_N");
    nums(v, "force_min", r->contact_force_min, r->n_axles, "_N");
    nums(v, "force_max_on_bridge", r->contact_force_max_bridge, r->n_axles, "_N");
    open_(v, "loss_steps", 1, 0);
    for (int i = 0; i < r->n_axles; i++)
        count(v, NULL, (double)r->loss_steps[i]);
    close_(v);
    close_(v);
}

void vbi_results_visit(const vbi_results *r, const vbi_results_visitor *v)
{
    const int section = isfinite(r->daf.stress_bottom_max);
    open_(v, NULL, 0, 0);
    run_description(v, r);
    point_effects(v, &r->daf);
    open_(v, "shear", 0, 0);
    num(v, "support_max", r->shear_support_max, "_N");
    num(v, "static_max", r->shear_support_static_max, "_N");
    num(v, "daf", r->shear_daf, "");
    close_(v);
    stress(v, &r->daf, section);
    num(v, "acceleration_max", r->acceleration_max, "_m_s2");
    contact(v, r);
    open_(v, "vehicle_response", 0, 0);
    num(v, "body_acceleration_max", r->body_acceleration_max, "_m_s2");
    num(v, "body_acceleration_max_on_bridge", r->body_acceleration_max_bridge, "_m_s2");
    close_(v);
    open_(v, "points", 1, 0);
    for (int i = 0; i < r->n_points; i++) {
        const vbi_point_result *p = &r->points[i];
        open_(v, NULL, 0, 0);
        num(v, "x", p->x, "_m");
        point_effects(v, p);
        num(v, "acceleration_max", p->acceleration_max, "_m_s2");
        stress(v, p, section);
        close_(v);
    }
    close_(v);
    if (open_(v, "fatigue", 0, !r->has_fatigue)) {
        num(v, "damage", r->fatigue_damage, "");
        num(v, "cycles", r->fatigue_cycles, "");
        num(v, "equivalent_cycles", r->fatigue_equivalent_cycles, "");
        close_(v);
    }
    num(v, "resonance_risk", r->resonance_risk, "");
    open_(v, "warnings", 1, 0);
    for (int i = 0; i < r->n_warnings; i++)
        v->text(v->user, NULL, r->warnings[i]);
    close_(v);
    num(v, "time_s", r->time_s, "_s");
    open_(v, "timing", 0, 0);
    num(v, "setup_s", r->setup_s, "_s");
    num(v, "integration_s", r->integration_s, "_s");
    close_(v);
    close_(v);
}

/* ---- names that are not paths: aggregates over the axles ---------------------- */

static double max_of(const double *v, int n)
{
    double m = -INFINITY;
    for (int i = 0; i < n; i++)
        m = fmax(m, v[i]);
    return m;
}

static double min_of(const double *v, int n)
{
    double m = INFINITY;
    for (int i = 0; i < n; i++)
        m = fmin(m, v[i]);
    return m;
}

static double f_max(const vbi_results *r) { return max_of(r->contact_force_max, r->n_axles); }
static double f_min(const vbi_results *r) { return min_of(r->contact_force_min, r->n_axles); }
static double f_max_bridge(const vbi_results *r)
{
    return max_of(r->contact_force_max_bridge, r->n_axles);
}
static double loss(const vbi_results *r)
{
    double s = 0;
    for (int i = 0; i < r->n_axles; i++)
        s += (double)r->loss_steps[i];
    return s;
}

/* In the document these are arrays (one value per axle); as result names
 * they are the extreme (or the sum) over the axles. */
const post_scalar post_scalars[] = {
    {"contact.force_max", "_N", f_max},
    {"contact.force_min", "_N", f_min},
    {"contact.loss_steps", "", loss},
    {"contact.force_max_on_bridge", "_N", f_max_bridge},
};
const int post_n_scalars = (int)(sizeof post_scalars / sizeof *post_scalars);

/* ---- history columns -------------------------------------------------------------- */

/* Deflections reported downward positive; 0.0 - x keeps +0. */
static double col_defl(const vbi_section *d, const vbi_section *s, double a)
{
    (void)s;
    (void)a;
    return 0.0 - d->deflection;
}
static double col_mom(const vbi_section *d, const vbi_section *s, double a)
{
    (void)s;
    (void)a;
    return d->moment;
}
static double col_acc(const vbi_section *d, const vbi_section *s, double a)
{
    (void)d;
    (void)s;
    return a;
}
static double col_sdefl(const vbi_section *d, const vbi_section *s, double a)
{
    (void)d;
    (void)a;
    return 0.0 - s->deflection;
}
static double col_smom(const vbi_section *d, const vbi_section *s, double a)
{
    (void)d;
    (void)a;
    return s->moment;
}

const post_point_column post_point_columns[] = {
    {"deflection_m", col_defl, VBI_SECTION_DEFLECTION},
    {"moment_Nm", col_mom, VBI_SECTION_MOMENT},
    {"acceleration_m_s2", col_acc, VBI_SECTION_ACCELERATION},
    {"static_deflection_m", col_sdefl, VBI_SECTION_STATIC_DEFLECTION},
    {"static_moment_Nm", col_smom, VBI_SECTION_STATIC_MOMENT},
};
const int post_n_point_columns = (int)(sizeof post_point_columns / sizeof *post_point_columns);
