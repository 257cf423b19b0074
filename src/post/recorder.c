/* The response recorder: trackers, histories, fatigue and resonance risk of
 * one run, fed one step view at a time (vbi/recorder.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "post/quantities.h"
#include "vbi/recorder.h"
#include "vbi/resonance.h"
#include "vbi/stats.h"

static const double TWO_PI = 6.28318530717958647692;

/* Per point and sign ([0] down / sagging, [1] up / hogging): the largest
 * magnitude of that sign, dynamic and static. */
typedef struct tracker {
    double defl[2], defl_s[2], mom[2], mom_s[2], mom_min, acc_max;
    double sbot_max, stop_min, sbot_min;
} tracker;

struct vbi_recorder {
    vbi_recorder_params p;
    int np;                 /* the DAF point and the output points          */
    int n_sites;            /* np + both sides of each support               */
    vbi_recorder_site *sites;
    tracker *tk;
    double shear_max, shear_smax, body_acc, body_acc_bridge;
    int main_body[VBI_MAX_VEHICLES], main_axle[VBI_MAX_VEHICLES];
    double *fmax, *fmin, *fmax_bridge;
    long *loss;
    int fatigue;
    double *dafhist;        /* DAF-point bottom-fibre stress, for fatigue    */
    vbi_spacing *spacings;  /* scratch for the resonance risk                 */
    vbi_history H;
    int zeros_seen;         /* a step with every response zero was tracked    */
};

void vbi_recorder_destroy(vbi_recorder *rec)
{
    if (!rec)
        return;
    vbi_free(rec->sites);
    vbi_free(rec->tk);
    vbi_free(rec->fmax);
    vbi_free(rec->fmin);
    vbi_free(rec->fmax_bridge);
    vbi_free(rec->loss);
    vbi_free(rec->dafhist);
    vbi_free(rec->spacings);
    vbi_free(rec->H.names);
    vbi_free(rec->H.data);
    vbi_free(rec);
}

int vbi_recorder_site_count(const vbi_recorder *rec) { return rec->n_sites; }
const vbi_recorder_site *vbi_recorder_sites(const vbi_recorder *rec) { return rec->sites; }
int vbi_recorder_wants_energy(const vbi_recorder *rec) { return rec->p.histories; }

/* The DAF point, the output points, both sides of every support (shear). */
static vbi_status make_sites(vbi_recorder *rec, vbi_error *err)
{
    const vbi_bridge *b = rec->p.bridge;
    const int ns = b->params.n_spans;
    rec->np = 1 + rec->p.n_points;
    rec->sites = vbi_calloc((size_t)(rec->np + 2 * ns), sizeof *rec->sites);
    if (!rec->sites)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the response points");
    /* What the trackers read (track_point, the fatigue stress, the support
     * shears) and, with histories, the registry's columns (history_row): the
     * stepper computes nothing else at the sites. */
    int pf = VBI_SECTION_DEFLECTION | VBI_SECTION_MOMENT | VBI_SECTION_ACCELERATION |
             VBI_SECTION_STATIC_DEFLECTION | VBI_SECTION_STATIC_MOMENT;
    const int sf = VBI_SECTION_SHEAR | VBI_SECTION_STATIC_SHEAR;
    if (rec->p.histories)
        for (int q = 0; q < post_n_point_columns; q++)
            pf |= post_point_columns[q].fields;
    int n = 0;
    rec->sites[n++] = (vbi_recorder_site){rec->p.daf_point, -1, 0, pf};
    for (int i = 0; i < rec->p.n_points; i++)
        rec->sites[n++] = (vbi_recorder_site){rec->p.points[i], -1, 0, pf};
    for (int j = 0; j <= ns; j++) {
        const double xs = b->x_node[b->support_node[j]];
        if (j > 0)
            rec->sites[n++] = (vbi_recorder_site){xs, -1, 1, sf};
        if (j < ns)
            rec->sites[n++] = (vbi_recorder_site){xs, +1, 1, sf};
    }
    rec->n_sites = n;
    return VBI_OK;
}

/* Each vehicle's heaviest body (not its bogie frames or walking beams) and
 * heaviest axle with a DOF (the body of a vehicle without bodies). */
static void pick_main_bodies(vbi_recorder *rec)
{
    for (int i = 0; i < rec->p.n_vehicles; i++) {
        const vbi_vehicle_params *vp = &rec->p.vehicles[i]->params;
        const vbi_vehicle *v = rec->p.vehicles[i];
        rec->main_axle[i] = -1;
        for (int a = 0; a < vp->n_axles; a++)
            if (v->axle_dof[a] >= 0 &&
                (rec->main_axle[i] < 0 || vp->axles[a].mass > vp->axles[rec->main_axle[i]].mass))
                rec->main_axle[i] = a;
        rec->main_body[i] = 0;
        for (int bd = 1; bd < vp->n_bodies; bd++)
            if (vp->bodies[bd].mass > vp->bodies[rec->main_body[i]].mass)
                rec->main_body[i] = bd;
    }
}

/* Column names: time, front axles, per point the registry's columns
 * (DAF-point columns first, "daf_...", then "...@x=12.5", so names stay
 * unique when a point repeats it), support shears, contact forces, every
 * body's acceleration, the bridge energy. */
static void name_columns(vbi_recorder *rec, const char **key)
{
    vbi_history *H = &rec->H;
    int col = 0;
    for (int c = 0; c < H->n_cols; c++)
        key[c] = "output.histories";
    snprintf(H->names[col++], VBI_HISTORY_NAME_SIZE, "t_s");
    for (int i = 0; i < rec->p.n_vehicles; i++)
        snprintf(H->names[col++], VBI_HISTORY_NAME_SIZE, "front_axle_x_m_v%d", i);
    for (int p = 0; p < rec->np; p++) {
        char tag[32], pre[8];
        if (p == 0) {
            snprintf(pre, sizeof pre, "daf_");
            tag[0] = '\0';
        } else {
            pre[0] = '\0';
            snprintf(tag, sizeof tag, "@x=%.6g", rec->sites[p].x);
        }
        for (int q = 0; q < post_n_point_columns; q++) {
            key[col] = p ? "output.points" : "analysis.daf_point";
            snprintf(H->names[col++], VBI_HISTORY_NAME_SIZE, "%s%s%s", pre,
                     post_point_columns[q].name, tag);
        }
    }
    for (int p = rec->np; p < rec->n_sites; p++)
        snprintf(H->names[col++], VBI_HISTORY_NAME_SIZE, "shear_N@x=%.6g%s", rec->sites[p].x,
                 rec->sites[p].side < 0 ? "-" : "+");
    for (int i = 0; i < rec->p.n_contacts; i++)
        snprintf(H->names[col++], VBI_HISTORY_NAME_SIZE, "contact_force_N_axle%d", i);
    for (int i = 0; i < rec->p.n_vehicles; i++)
        for (int bd = 0; bd < rec->p.vehicles[i]->params.n_bodies; bd++) {
            key[col] = rec->p.vehicles[i]->params.key;
            snprintf(H->names[col++], VBI_HISTORY_NAME_SIZE, "body_acceleration_m_s2_v%d_%s", i,
                     rec->p.vehicles[i]->params.bodies[bd].name);
        }
    snprintf(H->names[col++], VBI_HISTORY_NAME_SIZE, "bridge_energy_J");
}

static vbi_status make_histories(vbi_recorder *rec, vbi_error *err)
{
    int n_bounce = 0;
    for (int i = 0; i < rec->p.n_vehicles; i++)
        n_bounce += rec->p.vehicles[i]->params.n_bodies;
    vbi_history *H = &rec->H;
    H->n_cols = 1 + rec->p.n_vehicles + rec->np * post_n_point_columns +
                (rec->n_sites - rec->np) + rec->p.n_contacts + n_bounce + 1;
    H->n_rows = rec->p.n_steps + 1;
    H->names = vbi_calloc((size_t)H->n_cols, sizeof *H->names);
    H->data = vbi_calloc((size_t)H->n_cols * (size_t)H->n_rows, sizeof(double));
    if (!H->names || !H->data)
        return vbi_error_set(err, VBI_ENOMEM,
                             "out of memory for %ld steps of time histories (set "
                             "output.histories to false)",
                             rec->p.n_steps);
    const char **key = vbi_malloc((size_t)H->n_cols, sizeof *key);
    if (!key)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the history column names");
    name_columns(rec, key);
    /* histories.csv and the Python dict are keyed by name: a repeated name
     * (two output points closer than %.6g tells apart) would lose a column. */
    vbi_status st = VBI_OK;
    for (int c = 1; c < H->n_cols && !st; c++)
        for (int d = 0; d < c && !st; d++)
            if (!strcmp(H->names[c], H->names[d]))
                st = vbi_error_set(err, VBI_EINVAL,
                                   "%s: two history columns named \"%s\"; give values "
                                   "that tell them apart",
                                   key[c], H->names[c]);
    vbi_free(key);
    return st;
}

vbi_status vbi_recorder_create(const vbi_recorder_params *p, vbi_recorder **out,
                               vbi_error *err)
{
    *out = NULL;
    vbi_recorder *rec = vbi_calloc(1, sizeof *rec);
    if (!rec)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the recorder");
    rec->p = *p;
    vbi_status st = make_sites(rec, err);
    if (st)
        goto fail;
    /* The DAF-point stress history, kept for the fatigue count only. */
    rec->fatigue = p->bridge->params.has_section && p->fatigue_detail > 0;
    if (rec->fatigue && !(rec->dafhist = vbi_malloc((size_t)p->n_steps + 1, sizeof(double)))) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the response history");
        goto fail;
    }
    if (p->histories && (st = make_histories(rec, err)))
        goto fail;
    const size_t nc = (size_t)(p->n_contacts > 0 ? p->n_contacts : 1);
    rec->tk = vbi_calloc((size_t)rec->np, sizeof *rec->tk);
    rec->fmax = vbi_malloc(nc, sizeof(double));
    rec->fmin = vbi_malloc(nc, sizeof(double));
    rec->fmax_bridge = vbi_calloc(nc, sizeof(double));
    rec->loss = vbi_calloc(nc, sizeof(long));
    int nsp = 1;
    for (int i = 0; i < p->n_vehicles; i++)
        nsp = nsp > vbi_vehicle_spacings_bound(&p->vehicles[i]->params)
                  ? nsp
                  : vbi_vehicle_spacings_bound(&p->vehicles[i]->params);
    rec->spacings = vbi_malloc((size_t)nsp, sizeof *rec->spacings);
    if (!rec->tk || !rec->fmax || !rec->fmin || !rec->fmax_bridge || !rec->loss ||
        !rec->spacings) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the trackers");
        goto fail;
    }
    for (int i = 0; i < p->n_contacts; i++) {
        rec->fmax[i] = -INFINITY;
        rec->fmin[i] = INFINITY;
    }
    pick_main_bodies(rec);
    *out = rec;
    return VBI_OK;
fail:
    vbi_recorder_destroy(rec);
    return st;
}

/* ---- one step ---------------------------------------------------------------- */

/* fmax and fmin of the step trackers, inline: libm's are calls (C99 NaN
 * rules keep GCC from inlining them without -ffinite-math-only), some forty
 * per step. The same values as glibc's x86-64 fmax/fmin (maxsd/minsd: the
 * second operand on a tie, the other operand when one is NaN). */
static inline double peak_max(double x, double y) { return (x > y || isnan(y)) ? x : y; }
static inline double peak_min(double x, double y) { return (x < y || isnan(y)) ? x : y; }

static void observe_contacts(vbi_recorder *rec, const vbi_step_view *v)
{
    if (!v->vehicles_on)
        return;
    for (int i = 0; i < rec->p.n_contacts; i++) {
        const double f = v->contact_force[i];
        if (v->contact_on_bridge[i])
            rec->fmax_bridge[i] = peak_max(rec->fmax_bridge[i], f);
        rec->fmax[i] = peak_max(rec->fmax[i], f);
        rec->fmin[i] = peak_min(rec->fmin[i], f);
        if (v->contact_lost[i])
            rec->loss[i]++;
    }
}

/* The largest magnitude of each sign: value v > 0 counts for sign 0, v < 0
 * for sign 1 (SPEC §2: never across signs). */
static void track_signs(double *m, double v)
{
    /* v is no NaN in either branch: peak_max without its NaN test */
    if (v > 0) {
        if (!(m[0] > v))
            m[0] = v;
    } else if (v < 0) {
        if (!(m[1] > -v))
            m[1] = -v;
    }
}

static void track_point(vbi_recorder *rec, tracker *T, const vbi_section *dyn,
                        const vbi_section *sta, double acc)
{
    const vbi_bridge_params *bp = &rec->p.bridge->params;
    /* deflections downward positive: sign 0 is down */
    track_signs(T->defl, -dyn->deflection);
    track_signs(T->defl_s, -sta->deflection);
    track_signs(T->mom, dyn->moment);
    track_signs(T->mom_s, sta->moment);
    T->mom_min = peak_min(T->mom_min, dyn->moment);
    T->acc_max = peak_max(T->acc_max, fabs(acc));
    if (bp->has_section) {
        const double sb = -dyn->moment * bp->z_bottom / bp->section_I;
        const double stp = -dyn->moment * bp->z_top / bp->section_I;
        T->sbot_max = peak_max(T->sbot_max, sb);
        T->sbot_min = peak_min(T->sbot_min, sb);
        T->stop_min = peak_min(T->stop_min, stp);
    }
}

static int vehicle_on_bridge(const vbi_recorder *rec, const vbi_step_view *v, int veh)
{
    for (int i = 0; i < rec->p.n_contacts; i++)
        if (rec->p.contact_vehicle[i] == veh && v->contact_on_bridge[i])
            return 1;
    return 0;
}

static void track_body(vbi_recorder *rec, const vbi_step_view *v, int veh, double ab)
{
    rec->body_acc = peak_max(rec->body_acc, fabs(ab));
    if (vehicle_on_bridge(rec, v, veh))
        rec->body_acc_bridge = peak_max(rec->body_acc_bridge, fabs(ab));
}

/* The vehicle body's bounce: each vehicle's heaviest body; without bodies
 * the sprung mass is the axle on its tyre (a 1-DOF sprung mass), so its
 * acceleration is the body's. */
static void observe_bodies(vbi_recorder *rec, const vbi_step_view *v)
{
    if (!v->vehicles_on)
        return;
    for (int i = 0; i < rec->p.n_vehicles; i++) {
        const vbi_vehicle *veh = rec->p.vehicles[i];
        const double *a = v->vehicle_acc + rec->p.vehicle_offset[i];
        if (veh->params.n_bodies == 0 && rec->main_axle[i] >= 0)
            track_body(rec, v, i, a[veh->axle_dof[rec->main_axle[i]]]);
        else if (veh->params.n_bodies > 0)
            track_body(rec, v, i, a[veh->body_dof[rec->main_body[i]]]);
    }
}

static void history_row(vbi_recorder *rec, const vbi_step_view *v)
{
    double *row = rec->H.data + (size_t)v->step * (size_t)rec->H.n_cols;
    int col = 0;
    row[col++] = v->t;
    for (int i = 0; i < rec->p.n_vehicles; i++) {
        vbi_motion m;
        vbi_vehicle_motion(&rec->p.vehicles[i]->params, rec->p.bridge->length, v->t, &m);
        row[col++] = m.x;
    }
    for (int p = 0; p < rec->np; p++)
        for (int q = 0; q < post_n_point_columns; q++)
            row[col++] = post_point_columns[q].get(&v->dynamic[p], &v->stat[p],
                                                   v->acceleration[p]);
    for (int p = rec->np; p < rec->n_sites; p++)
        row[col++] = v->dynamic[p].shear;
    for (int i = 0; i < rec->p.n_contacts; i++)
        row[col++] = v->contact_force[i];
    for (int i = 0; i < rec->p.n_vehicles; i++) {
        const vbi_vehicle *veh = rec->p.vehicles[i];
        for (int bd = 0; bd < veh->params.n_bodies; bd++)
            row[col++] = v->vehicle_acc[rec->p.vehicle_offset[i] + veh->body_dof[bd]];
    }
    row[col++] = v->bridge_energy;
}

void vbi_recorder_observe(vbi_recorder *rec, const vbi_step_view *v)
{
    const vbi_bridge_params *bp = &rec->p.bridge->params;
    observe_contacts(rec, v);
    /* zero responses move the trackers once (a minimum to 0); tracking them
     * again changes nothing */
    const int track = !(v->responses_zero && rec->zeros_seen);
    rec->zeros_seen |= v->responses_zero;
    for (int p = 0; track && p < rec->np; p++)
        track_point(rec, &rec->tk[p], &v->dynamic[p], &v->stat[p], v->acceleration[p]);
    if (rec->dafhist)
        rec->dafhist[v->step] = -v->dynamic[0].moment * bp->z_bottom / bp->section_I;
    for (int p = rec->np; track && p < rec->n_sites; p++) {
        rec->shear_max = peak_max(rec->shear_max, fabs(v->dynamic[p].shear));
        rec->shear_smax = peak_max(rec->shear_smax, fabs(v->stat[p].shear));
    }
    observe_bodies(rec, v);
    if (rec->p.histories)
        history_row(rec, v);
}

/* ---- the results ---------------------------------------------------------------- */

/* Both signs of one effect, the governing one (the larger static extreme,
 * the first sign on a tie) and its headline values. A sign's DAF is null
 * where its static extreme is at most `zero`. */
static int finish_effect(const double dyn[2], const double sta[2], double zero,
                         vbi_signed_peak out[2])
{
    for (int k = 0; k < 2; k++) {
        out[k].dynamic_max = dyn[k];
        out[k].static_max = sta[k];
        out[k].daf = sta[k] > zero ? dyn[k] / sta[k] : NAN;
    }
    return sta[1] > sta[0];
}

static void finish_point(const vbi_recorder *rec, const tracker *T, double x, double load_scale,
                         vbi_point_result *P)
{
    P->x = x;
    /* Deflection: a sign's static extreme is zero exactly when no static
     * load can produce it (a support, the up side of a simple span: the
     * loads off the bridge give exactly 0); any positive value is real. */
    const int gd = finish_effect(T->defl, T->defl_s, 0.0, P->deflection);
    /* Moment: no DAF where the static moment is only round-off (a pinned
     * end): below 1e-9 of the load's moment scale (sum of static axle loads
     * x bridge length) the ratio means nothing. */
    const int gm = finish_effect(T->mom, T->mom_s, 1e-9 * load_scale, P->moment);
    P->deflection_governing = gd;
    P->moment_governing = gm;
    P->deflection_max = P->deflection[gd].dynamic_max;
    P->deflection_static_max = P->deflection[gd].static_max;
    P->deflection_daf = P->deflection[gd].daf;
    P->moment_max = P->moment[gm].dynamic_max;
    P->moment_static_max = P->moment[gm].static_max;
    P->moment_daf = P->moment[gm].daf;
    P->moment_min = T->mom_min;
    P->acceleration_max = T->acc_max;
    if (rec->p.bridge->params.has_section) {
        P->stress_bottom_max = T->sbot_max;
        P->stress_top_min = T->stop_min;
        P->stress_range = T->sbot_max - T->sbot_min;
    } else {
        P->stress_bottom_max = P->stress_top_min = P->stress_range = NAN;
    }
}

/* Fatigue: rainflow of the DAF-point bottom-fibre stress (with a section). */
static vbi_status finish_fatigue(const vbi_recorder *rec, vbi_results *r, vbi_error *err)
{
    r->fatigue_damage = r->fatigue_cycles = r->fatigue_equivalent_cycles = NAN;
    if (!rec->fatigue)
        return VBI_OK;
    vbi_rainflow rf = {0, 0, NULL, 0};
    vbi_status st = vbi_rainflow_count(rec->dafhist, (size_t)rec->p.n_steps + 1, &rf, err);
    if (st) {
        vbi_rainflow_free(&rf);
        return st;
    }
    vbi_sn_curve curve = {rec->p.fatigue_detail, 1.0, rec->p.fatigue_gamma_Mf};
    vbi_fatigue fat;
    vbi_fatigue_compute(&rf, &curve, 1.0, &fat);
    vbi_rainflow_free(&rf);
    r->has_fatigue = 1;
    r->fatigue_damage = fat.damage;
    r->fatigue_cycles = fat.cycles_above_cutoff;
    r->fatigue_equivalent_cycles = fat.equivalent_cycles;
    return VBI_OK;
}

/* The largest resonance risk over the speeds a vehicle has on the bridge
 * (its one speed at constant speed): at both ends of the range and at the
 * most relevant critical speeds inside it, where the risk peaks. */
static double risk_over_speeds(const vbi_resonance_mode *rm, int nm, const vbi_spacing *sp,
                               int nsp, const vbi_vehicle_params *vp, double L)
{
    double vlo, vhi;
    vbi_vehicle_speed_range(vp, L, &vlo, &vhi);
    double R = vbi_resonance_risk_at(rm, nm, sp, nsp, vlo);
    if (!(vhi > vlo))
        return R;
    R = fmax(R, vbi_resonance_risk_at(rm, nm, sp, nsp, vhi));
    vbi_critical_speed cs[64];
    const int nc = vbi_critical_speeds_relevant(rm, nm, sp, nsp, cs, 64);
    for (int k = 0; k < nc; k++)
        if (cs[k].speed > vlo && cs[k].speed < vhi)
            R = fmax(R, vbi_resonance_risk_at(rm, nm, sp, nsp, cs[k].speed));
    return R;
}

/* Resonance risk at the DAF point over the bridge modes that matter (those
 * up to the auto cut-off, weighted by their relevance there: vbi/resonance.h)
 * and every vehicle's spacings at its own speed. At a support, where every
 * mode's deflection is zero, the modes are seen through their curvature
 * (the moment, the effect that has a DAF there). */
static void finish_resonance(vbi_recorder *rec, vbi_results *r)
{
    const vbi_modes *md = rec->p.modes;
    vbi_resonance_mode rm[64];
    vbi_spacing *sp = rec->spacings;
    int nm = 0;
    while (nm < md->count && nm < 64 && md->omega[nm] / TWO_PI <= rec->p.f_cut_hz)
        nm++;
    vbi_resonance_modes(rec->p.bridge, md, nm, rec->p.daf_point, 0, rm);
    double w = 0;
    for (int j = 0; j < nm; j++)
        w = fmax(w, rm[j].weight);
    if (!(w > 0))
        vbi_resonance_modes(rec->p.bridge, md, nm, rec->p.daf_point, 1, rm);
    r->resonance_risk = NAN;
    for (int i = 0; i < rec->p.n_vehicles; i++) {
        const vbi_vehicle *veh = rec->p.vehicles[i];
        const vbi_vehicle_params *vp = &veh->params;
        const int nsp = vbi_vehicle_spacing_loads(vp, veh->static_axle_load, sp,
                                                  vbi_vehicle_spacings_bound(vp));
        const double R = risk_over_speeds(rm, nm, sp, nsp, vp, rec->p.bridge->length);
        if (isfinite(R))
            r->resonance_risk = isfinite(r->resonance_risk) ? fmax(r->resonance_risk, R) : R;
    }
}

vbi_status vbi_recorder_finish(vbi_recorder *rec, vbi_results *r, vbi_error *err)
{
    double load_total = 0;
    for (int i = 0; i < rec->p.n_contacts; i++) {
        load_total += rec->p.static_load[i];
        r->contact_force_max[i] = isfinite(rec->fmax[i]) ? rec->fmax[i] : 0;
        r->contact_force_min[i] = isfinite(rec->fmax[i]) ? rec->fmin[i] : 0;
        r->contact_force_max_bridge[i] = rec->fmax_bridge[i];
        r->loss_steps[i] = rec->loss[i];
    }
    const double L = rec->p.bridge->length;
    for (int p = 0; p < rec->np; p++) {
        vbi_point_result *P = p == 0 ? &r->daf : &r->points[p - 1];
        finish_point(rec, &rec->tk[p], rec->sites[p].x, load_total * L, P);
        r->acceleration_max = fmax(r->acceleration_max, rec->tk[p].acc_max);
    }
    r->n_points = rec->p.n_points;
    r->shear_support_max = rec->shear_max;
    r->shear_support_static_max = rec->shear_smax;
    r->shear_daf = rec->shear_smax > 0 ? rec->shear_max / rec->shear_smax : NAN;
    r->body_acceleration_max = rec->body_acc;
    r->body_acceleration_max_bridge = rec->body_acc_bridge;
    vbi_status st = finish_fatigue(rec, r, err);
    if (st)
        return st;
    finish_resonance(rec, r);
    for (int i = 0; i < rec->p.n_contacts; i++)
        if (r->loss_steps[i] > 0)
            vbi_results_warn(r, "axle %d left the road for %ld steps (wheel lift-off)", i,
                             r->loss_steps[i]);
    /* On a support the static deflection (and, at an end support, the
     * moment) is zero: the DAF there is null, which deserves a word. */
    if (!isfinite(r->daf.deflection_daf))
        vbi_results_warn(r,
                         "analysis.daf_point: the static deflection at x = %.6g m is zero (a "
                         "support), so its DAF is null%s",
                         r->daf.x,
                         isfinite(r->daf.moment_daf)
                             ? ""
                             : ", and so is the moment DAF: choose a point in a span");
    r->history = rec->H; /* moved */
    memset(&rec->H, 0, sizeof rec->H);
    return VBI_OK;
}
