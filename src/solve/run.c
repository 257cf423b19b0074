/* The driver of one whole event: the stepper (sim.c) from the first step to
 * the last, each step shown to the recorder (src/post/recorder.c), then the
 * run description and the set-up warnings. The stepper does not know the
 * recorder; this is the only place that joins them. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "common/alloc.h"
#include "solve/sim_internal.h"
#include "vbi/plausibility.h"
#include "vbi/recorder.h"

static const double TWO_PI = 6.28318530717958647692;

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now_s(void) { return clock_s(CLOCK_MONOTONIC); }

/* What the run was: solver, sizes, frequencies, static loads. */
static void describe(const vbi_sim *s, vbi_results *r)
{
    r->solver = s->c->analysis.solver;
    r->modes = s->modal ? s->k : 0;
    r->static_correction = s->modal && s->static_correction;
    r->dt = s->dt;
    r->steps = s->n_steps;
    r->speed = s->c->vehicles[0].speed;
    r->bridge_dofs = s->b->n_dofs;
    r->n_bridge_freq = s->md->count < 16 ? s->md->count : 16;
    for (int j = 0; j < r->n_bridge_freq; j++)
        r->bridge_freq_hz[j] = s->md->omega[j] / TWO_PI;
    r->vehicle_dofs = s->nv;
    for (int i = 0; i < s->nc; i++)
        r->static_axle_load[i] = s->ct[i].F0;
    for (int i = 0; i < s->n_veh; i++)
        for (int q = 0; q < s->veh[i]->n_dofs && r->n_vehicle_freq < 64; q++)
            r->vehicle_freq_hz[r->n_vehicle_freq++] = s->veh[i]->freq_hz[q];
    r->daf_point = s->daf_x;
}

/* Warnings about the discretisation: modes dt cannot resolve (f_res = 1/(20 dt)),
 * elements long against the axle spacing. */
static void setup_warnings(const vbi_sim *s, double fcut, vbi_results *r)
{
    const double f_res = 1 / (VBI_DT_POINTS_PER_PERIOD * s->dt);
    if (s->f_vehicle_max > f_res)
        vbi_results_warn(r, "dt = %.6g s resolves modes only up to %.3g Hz; the vehicle "
                            "excites %.3g Hz",
                         s->dt, f_res, s->f_vehicle_max);
    /* Bridge modes that matter: those up to the "auto" cut-off (and, for the
     * modal path, among those kept). Higher kept modes are barely excited,
     * and average acceleration leaves them bounded. */
    double f_rel = 0;
    const int kk = s->modal ? s->k : s->md->count;
    for (int j = 0; j < kk; j++)
        if (s->md->omega[j] / TWO_PI <= fcut)
            f_rel = s->md->omega[j] / TWO_PI;
    if (f_rel > f_res)
        vbi_results_warn(r, "dt = %.6g s resolves modes only up to %.3g Hz; bridge modes up to "
                            "%.3g Hz are excited",
                         s->dt, f_res, f_rel);
    double dmin = INFINITY, le_max = 0;
    for (int i = 0; i < s->n_veh; i++) {
        const vbi_vehicle_params *vp = &s->veh[i]->params;
        for (int a = 0; a < vp->n_axles; a++)
            for (int b = a + 1; b < vp->n_axles; b++)
                if (fabs(vp->axles[a].x - vp->axles[b].x) > 0)
                    dmin = fmin(dmin, fabs(vp->axles[a].x - vp->axles[b].x));
    }
    const vbi_bridge_params *bp = &s->b->params;
    for (int j = 0; j < bp->n_spans; j++)
        le_max = fmax(le_max, bp->span_length[j] / bp->elements_per_span);
    if (isfinite(dmin) && le_max > dmin / 4)
        vbi_results_warn(r, "elements are up to %.3g m long, more than a quarter of the shortest "
                            "axle spacing (%.3g m): refine bridge.elements_per_span",
                         le_max, dmin);
}

/* The recorder's sites as stepper site ids, and the responses of a step;
 * the step view, whose arrays stay where they are for the whole run (the
 * per-step fields set by observe). */
typedef struct views {
    int n; /* the recorder's sites */
    int *ids;
    vbi_section *dyn; /* n dynamic, then n static */
    double *acc;
    int energy; /* the view carries the bridge energy (histories) */
    vbi_step_view v;
} views;

/* The recorder for this stepper, its sites registered with the stepper. */
static vbi_status make_recorder(vbi_sim *s, double fcut, vbi_recorder **rec, views *vw,
                                vbi_error *err)
{
    const vbi_analysis_params *an = &s->c->analysis;
    const vbi_recorder_params rp = {
        s->b,        s->md,       fcut,    s->daf_x,  an->n_points,
        an->points,  an->histories, s->n_steps, an->fatigue_detail, an->fatigue_gamma_Mf,
        s->n_veh,    (const vbi_vehicle *const *)s->veh, s->veh_off, s->nc, s->F0_view,
        s->veh_view};
    vbi_status st = vbi_recorder_create(&rp, rec, err);
    if (st)
        return st;
    const int n = vbi_recorder_site_count(*rec);
    const vbi_recorder_site *rs = vbi_recorder_sites(*rec);
    vw->ids = vbi_malloc((size_t)n, sizeof(int));
    vw->dyn = vbi_calloc((size_t)n, 2 * sizeof(vbi_section));
    vw->acc = vbi_calloc((size_t)n, sizeof(double));
    if (!vw->ids || !vw->dyn || !vw->acc)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the response points");
    for (int p = 0; p < n && !st; p++)
        st = rs[p].is_support ? vbi_sim_add_support_site(s, rs[p].x, rs[p].side, &vw->ids[p], err)
                              : vbi_sim_add_site(s, rs[p].x, rs[p].side, &vw->ids[p], err);
    for (int p = 0; p < n && !st; p++)
        vbi_sim_site_restrict(s, vw->ids[p], rs[p].fields);
    vw->n = n;
    vw->energy = vbi_recorder_wants_energy(*rec);
    const vbi_step_view v = {0,       0,       1,      s->force_view, s->on_view, s->lost_view,
                             vw->dyn, vw->dyn + n, vw->acc, s->xdd + s->nb, 0,     1};
    vw->v = v;
    return st;
}

/* Show the current step to the recorder. */
static void observe(vbi_sim *s, vbi_recorder *rec, views *vw)
{
    /* until a wheel reaches the bridge every response is zero: the arrays
     * (zeroed at the start) stay as they are */
    if (s->bridge_live)
        solve_site_responses(s, vw->n, vw->ids, vw->dyn, vw->dyn + vw->n, vw->acc);
    vbi_step_view *v = &vw->v;
    v->step = s->step;
    v->t = solve_time(s);
    v->vehicles_on = solve_vehicles_on(s);
    v->bridge_energy = vw->energy ? s->ops->energy(s) : 0;
    v->responses_zero = !s->bridge_live;
    vbi_recorder_observe(rec, v);
}

vbi_status vbi_run(const vbi_case *c, const vbi_model *model, const vbi_road *road,
                   vbi_results *r, vbi_error *err)
{
    const double t_start = now_s();
    memset(r, 0, sizeof *r);
    vbi_sim *s = NULL;
    vbi_recorder *rec = NULL;
    views vw;
    memset(&vw, 0, sizeof vw);
    vbi_status st = vbi_sim_create(c, model, road, &s, err);
    if (st)
        goto done;
    const double fcut = solve_cutoff_hz(s->md, s->f_vehicle_max);
    if ((st = vbi_results_alloc_axles(r, s->nc, err)) ||
        (st = make_recorder(s, fcut, &rec, &vw, err)))
        goto done;
    r->setup_s = now_s() - t_start;
    const double t_int = now_s(), cpu_int = clock_s(CLOCK_THREAD_CPUTIME_ID);
    observe(s, rec, &vw);
    while (!vbi_sim_done(s)) {
        if ((st = vbi_sim_step(s, 1, err)))
            goto done;
        observe(s, rec, &vw);
    }
    r->integration_s = now_s() - t_int;
    r->integration_cpu_s = clock_s(CLOCK_THREAD_CPUTIME_ID) - cpu_int;
    describe(s, r);
    setup_warnings(s, fcut, r);
    st = vbi_recorder_finish(rec, r, err);
    if (!st)
        r->n_warnings += vbi_plausibility_check(c, r, r->warnings + r->n_warnings,
                                                VBI_MAX_WARNINGS - r->n_warnings);
    r->time_s = now_s() - t_start;
done:
    if (st)
        vbi_results_free(r);
    vbi_free(vw.ids);
    vbi_free(vw.dyn);
    vbi_free(vw.acc);
    vbi_recorder_destroy(rec);
    vbi_sim_destroy(s);
    return st;
}
