/* Speed scans: one eigensolution, one road per realisation, many speeds. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include "common/alloc.h"
#include "vbi/stats.h"
#include "vbi/study.h"

const char *const vbi_scan_output_names[VBI_SCAN_OUTPUTS] = {
    "deflection.daf",        "moment.daf",        "shear.daf",
    "deflection.dynamic_max", "moment.dynamic_max", "shear.support_max",
    "acceleration_max",      "contact.force_max", "resonance_risk"};

static const double TWO_PI = 6.28318530717958647692;

void vbi_scan_result_free(vbi_scan_result *r)
{
    if (!r)
        return;
    vbi_free(r->speeds);
    vbi_free(r->stats);
    vbi_free(r->peak);
    vbi_free(r->peaks);
    vbi_free(r->output_names);
    r->speeds = r->stats = NULL;
    r->peak = NULL;
    r->peaks = NULL;
    r->output_names = NULL;
}

/* One road per realisation, covering the path at the lowest and the
 * highest speed (the range only moves by the last step's travel). */
static vbi_status scan_road(const vbi_case_source *src, const double *speeds, int ns, int i,
                            vbi_road **road, vbi_error *err)
{
    vbi_job j0;
    vbi_job_init(&j0);
    j0.realization = i;
    vbi_case *ci = vbi_malloc(1, sizeof *ci);
    if (!ci)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the scan");
    vbi_status st = src->make(src, &j0, ci, err);
    if (st) {
        vbi_free(ci);
        return st;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (int e = 0; e < 2 && !st; e++) {
        for (int v = 0; v < ci->n_vehicles; v++)
            ci->vehicles[v].speed = e == 0 ? speeds[0] : speeds[ns - 1];
        double a, b;
        st = vbi_case_road_range(ci, &a, &b, err);
        lo = fmin(lo, a);
        hi = fmax(hi, b);
    }
    if (!st)
        st = vbi_road_create(&ci->road, lo, hi, road, err);
    vbi_case_free(ci);
    vbi_free(ci);
    return st;
}

/* Mean of output k at speed s. */
static double mean_of(const vbi_scan_result *r, int s, int k)
{
    return r->stats[((size_t)s * (size_t)r->n_outputs + (size_t)k) * 3];
}

/* The primary output (see study.h), its point and effect. */
static void pick_primary(const vbi_case *c, vbi_scan_result *r, int n_extra)
{
    r->primary = 0;
    if (n_extra > 0) {
        r->primary = VBI_SCAN_OUTPUTS;
    } else {
        int any = 0;
        for (int s = 0; s < r->n_speeds; s++)
            any |= isfinite(mean_of(r, s, 0));
        r->primary = any ? 0 : 1; /* deflection.daf, else moment.daf */
    }
    const char *name = r->output_names[r->primary];
    r->primary_x = isfinite(c->analysis.daf_point) ? c->analysis.daf_point
                                                    : c->bridge.span_length[0] / 2;
    int k;
    if (sscanf(name, "points.%d.", &k) == 1 && k >= 0 && k < c->analysis.n_points)
        r->primary_x = c->analysis.points[k];
    r->primary_moment = strstr(name, "moment") != NULL || strstr(name, "stress") != NULL ||
                        strstr(name, "fatigue") != NULL;
}

/* Peaks of the primary's mean curve by prominence (study.h), by value. */
static int cmp_peak(const void *a, const void *b)
{
    const vbi_scan_peak *x = a, *y = b;
    return (x->value < y->value) - (x->value > y->value);
}

static void find_peaks(vbi_scan_result *r)
{
    const int ns = r->n_speeds, k = r->primary;
    double lo = INFINITY, hi = -INFINITY;
    r->worst_index = -1;
    for (int s = 0; s < ns; s++) {
        const double v = mean_of(r, s, k);
        if (!isfinite(v))
            continue;
        lo = fmin(lo, v);
        if (v > hi) {
            hi = v;
            r->worst_index = s;
        }
    }
    r->n_peaks = 0;
    if (!(hi > lo))
        return;
    for (int s = 0; s < ns; s++) {
        const double v = mean_of(r, s, k);
        const double left = s > 0 ? mean_of(r, s - 1, k) : -INFINITY;
        const double right = s + 1 < ns ? mean_of(r, s + 1, k) : -INFINITY;
        /* a local maximum (the first of a plateau); NaN neighbours count as
         * lower, a scan's end as an edge */
        if (!isfinite(v) || !(v > left || isnan(left)) || !(v >= right || isnan(right)))
            continue;
        double base_l = v, base_r = v;
        int a = s - 1;
        for (; a >= 0 && !(mean_of(r, a, k) > v); a--)
            if (isfinite(mean_of(r, a, k)))
                base_l = fmin(base_l, mean_of(r, a, k));
        int b = s + 1;
        for (; b < ns && !(mean_of(r, b, k) > v); b++)
            if (isfinite(mean_of(r, b, k)))
                base_r = fmin(base_r, mean_of(r, b, k));
        /* higher ground on neither side: the prominence is to the lower end */
        const double base = a < 0 && b >= ns ? fmin(base_l, base_r)
                            : a < 0          ? base_r
                            : b >= ns        ? base_l
                                             : fmax(base_l, base_r);
        if (v - base >= VBI_PEAK_PROMINENCE * (hi - lo)) {
            r->peak[s] = 1;
            r->peaks[r->n_peaks++] = (vbi_scan_peak){s, r->speeds[s], v, 0, {0, 0, 0, 0, 0}};
        }
    }
    qsort(r->peaks, (size_t)r->n_peaks, sizeof *r->peaks, cmp_peak);
    const double step = ns > 1 ? r->speeds[1] - r->speeds[0] : 0;
    for (int p = 0; p < r->n_peaks; p++)
        for (int i = 0; i < r->n_critical && !r->peaks[p].explained; i++) {
            const double vc = r->critical[i].speed;
            if (fabs(r->peaks[p].speed - vc) <= fmax(VBI_PEAK_TOLERANCE * vc, step * (1 + 1e-9))) {
                r->peaks[p].explained = 1;
                r->peaks[p].critical = r->critical[i];
            }
        }
}

/* The relevant critical speeds within the scanned range, at the primary's
 * point, over every vehicle of the case. */
static vbi_status relevant_critical(const vbi_case *c, const vbi_model *model, double fc,
                                    vbi_scan_result *r, vbi_error *err)
{
    const vbi_modes *md = vbi_model_modes(model);
    const vbi_bridge *b = vbi_model_bridge(model);
    vbi_resonance_mode rm[64];
    int nm = 0;
    while (nm < md->count && nm < 64 && md->omega[nm] / TWO_PI <= fc)
        nm++;
    vbi_resonance_modes(b, md, nm, r->primary_x, r->primary_moment, rm);
    /* Every vehicle's spacings in one list, so that P_d is relative to the
     * heaviest repeating load of the whole case and one ranking (sorted
     * before the fixed critical[] is filled) keeps the most relevant speeds
     * of every vehicle, not the first vehicle's. */
    int bound = 0;
    for (int v = 0; v < c->n_vehicles; v++)
        bound += vbi_vehicle_spacings_bound(&c->vehicles[v]);
    vbi_spacing *sp = vbi_malloc((size_t)(bound > 0 ? bound : 1), sizeof *sp);
    const int max_all = (nm > 0 ? nm : 1) * (bound > 0 ? bound : 1) * VBI_RESONANCE_HARMONICS;
    vbi_critical_speed *all = vbi_malloc((size_t)max_all, sizeof *all);
    vbi_status st = VBI_OK;
    if (!sp || !all)
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the scan");
    int nsp = 0;
    for (int v = 0; v < c->n_vehicles && !st; v++) {
        vbi_vehicle *veh = NULL;
        st = vbi_vehicle_create(&c->vehicles[v], &veh, err);
        if (st)
            break;
        nsp += vbi_vehicle_spacing_loads(&c->vehicles[v], veh->static_axle_load, sp + nsp,
                                         bound - nsp);
        vbi_vehicle_destroy(veh);
    }
    if (!st) {
        const int keep = (int)(sizeof r->critical / sizeof *r->critical);
        const int na = vbi_critical_speeds_relevant(rm, nm, sp, nsp, all, max_all);
        for (int i = 0; i < na && r->n_critical < keep; i++) /* sorted: the most relevant */
            if (all[i].speed >= r->speeds[0] * (1 - 1e-9) &&
                all[i].speed <= r->speeds[r->n_speeds - 1] * (1 + 1e-9))
                r->critical[r->n_critical++] = all[i];
    }
    vbi_free(sp);
    vbi_free(all);
    return st;
}

/* The extra outputs of a scan are results of the case, of names that fit. */
static vbi_status check_extra(const vbi_case *cp, const char *const *extra, int n_extra,
                              const char *extra_name, vbi_error *err)
{
    if (n_extra > VBI_MAX_OUTPUTS - VBI_SCAN_OUTPUTS)
        return vbi_error_set(err, VBI_ECONFIG, "%s: at most %d extra outputs",
                             extra_name ? extra_name : "outputs",
                             VBI_MAX_OUTPUTS - VBI_SCAN_OUTPUTS);
    for (int k = 0; k < n_extra; k++) {
        vbi_status st = vbi_results_name_check(extra[k], cp, err);
        if (st) {
            char msg[VBI_ERROR_MSG_SIZE];
            snprintf(msg, sizeof msg, "%s", err->msg);
            return vbi_error_set(err, st, "%s: %s", extra_name ? extra_name : "outputs", msg);
        }
        if (strlen(extra[k]) >= VBI_OUTPUT_NAME_SIZE)
            return vbi_error_set(err, VBI_ECONFIG, "%s: %s: too long",
                                 extra_name ? extra_name : "outputs", extra[k]);
    }
    return VBI_OK;
}

/* Jobs done before (a resume) keep their outputs; how many. */
static long keep_done(const vbi_study_run_opts *opts, long nj, int no, double *res)
{
    long n = 0;
    if (!opts->skip)
        return 0;
    for (long j = 0; j < nj; j++)
        if (opts->skip[j]) {
            memcpy(res + j * no, opts->done_results + j * no, sizeof(double) * (size_t)no);
            n++;
        }
    return n;
}

void vbi_scan_jobs(const double *speeds, int ns, int nr, vbi_job *jobs)
{
    for (int s = 0; s < ns; s++)
        for (int i = 0; i < nr; i++) {
            vbi_job *j = &jobs[(long)s * nr + i];
            vbi_job_init(j);
            j->speed = speeds[s];
            j->realization = i;
            j->road = i;
        }
}

vbi_status vbi_scan(const vbi_case_source *src, const double *speeds, int ns, int nr,
                    int threads, vbi_job_done_fn done, void *user, vbi_scan_result *out,
                    vbi_error *err)
{
    return vbi_scan_outputs(src, speeds, ns, nr, threads, NULL, 0, NULL, done, user, out, err);
}

vbi_status vbi_scan_outputs(const vbi_case_source *src, const double *speeds, int ns, int nr,
                            int threads, const char *const *extra, int n_extra,
                            const char *extra_name, vbi_job_done_fn done, void *user,
                            vbi_scan_result *out, vbi_error *err)
{
    const vbi_study_run_opts opts = {threads, NULL, NULL, done, user, NULL, NULL, NULL};
    return vbi_scan_run(src, speeds, ns, nr, extra, n_extra, extra_name, &opts, out, err);
}

vbi_status vbi_scan_run(const vbi_case_source *src, const double *speeds, int ns, int nr,
                        const char *const *extra, int n_extra, const char *extra_name,
                        const vbi_study_run_opts *opts, vbi_scan_result *out, vbi_error *err)
{
    static const vbi_study_run_opts defaults = {0, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
    if (!opts)
        opts = &defaults;
    memset(out, 0, sizeof *out);
    const double t_start = omp_get_wtime();
    if (ns < 1 || nr < 1 || n_extra < 0)
        return vbi_error_set(err, VBI_EINVAL, "scan: needs at least one speed and realisation");
    const vbi_case *cp = src->base;
    {
        const vbi_status st = check_extra(cp, extra, n_extra, extra_name, err);
        if (st)
            return st;
    }
    const int no = VBI_SCAN_OUTPUTS + n_extra;
    out->n_outputs = no;
    vbi_status st = VBI_OK;
    const long nj = (long)ns * nr;
    vbi_model *model = NULL;
    vbi_road **roads = vbi_calloc((size_t)nr, sizeof *roads);
    vbi_job *jobs = vbi_malloc((size_t)nj, sizeof *jobs);
    double *res = vbi_malloc((size_t)nj * (size_t)no, sizeof(double));
    double *col = vbi_malloc((size_t)nr, sizeof(double));
    out->speeds = vbi_malloc((size_t)ns, sizeof(double));
    out->stats = vbi_malloc((size_t)ns * (size_t)no * 3, sizeof(double));
    out->peak = vbi_calloc((size_t)ns, sizeof(int));
    out->peaks = vbi_calloc((size_t)ns, sizeof *out->peaks);
    out->output_names = vbi_calloc((size_t)no, sizeof *out->output_names);
    if (!roads || !jobs || !res || !col || !out->speeds || !out->stats || !out->peak ||
        !out->peaks || !out->output_names) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the scan");
        goto done;
    }
    for (int k = 0; k < no; k++)
        snprintf(out->output_names[k], VBI_OUTPUT_NAME_SIZE, "%s",
                 k < VBI_SCAN_OUTPUTS ? vbi_scan_output_names[k] : extra[k - VBI_SCAN_OUTPUTS]);
    out->n_speeds = ns;
    out->realizations = nr;
    memcpy(out->speeds, speeds, sizeof(double) * (size_t)ns);
    if (cp->n_vehicles < 1) {
        st = vbi_error_set(err, VBI_EINVAL, "vehicle: a scan needs a vehicle");
        goto done;
    }
    /* One eigensolution for every speed (the mode needs do not depend on
     * the speed) and one road per realisation. The two are independent, so
     * with more than one thread they are made at once, the model on one
     * thread and the roads on another, before the cases start: the
     * eigensolution and the road synthesis are each about 1.5 ms of the
     * seed case's set-up, which every other thread would otherwise wait
     * for. Each is computed exactly as on one thread (the same calls, the
     * same bits); the road planner and ARPACK hold their own locks
     * (road_planner_lock, arpack_mutex). The error reported is the one the
     * serial order meets first: the model's, else the first road's.
     * Allocation-failure injection (src/common/alloc.c) is per thread, so
     * it covers one thread only: with two, the section run by the worker
     * thread (the model's or the roads') escapes it;
     * the sweep (tests/test_study.c test_scan_alloc_failure) runs on one. */
    double fc = 0;
    vbi_status st_model = VBI_OK, st_road = VBI_OK;
    vbi_error err_model, err_road;
    vbi_error_clear(&err_model);
    vbi_error_clear(&err_road);
    const int set_up_threads =
        (opts->threads > 0 ? opts->threads : omp_get_max_threads()) > 1 ? 2 : 1;
#pragma omp parallel sections num_threads(set_up_threads)
    {
#pragma omp section
        {
            st_model = vbi_model_for_case(cp, 0, &model, &err_model);
            if (!st_model)
                st_model = vbi_case_cutoff_hz(cp, model, &fc, &err_model);
        }
#pragma omp section
        {
            for (int i = 0; i < nr && !st_road; i++)
                st_road = scan_road(src, speeds, ns, i, &roads[i], &err_road);
        }
    }
    st = st_model ? st_model : st_road;
    if (st) {
        if (err)
            *err = st_model ? err_model : err_road;
        goto done;
    }
    vbi_scan_jobs(speeds, ns, nr, jobs);
    const long resumed = keep_done(opts, nj, no, res);
    vbi_jobs_config cfg = {src,  jobs,  nj,  (const char(*)[VBI_OUTPUT_NAME_SIZE])out->output_names,
                           no, opts->skip, (const vbi_road *const *)roads, model,
                           opts->threads, opts->done, opts->user, opts->stop, opts->completed};
    st = vbi_jobs_schedule(&cfg, opts->scheduler, res, err);
    if (st)
        goto done;
    for (int s = 0; s < ns; s++)
        for (int k = 0; k < no; k++) {
            int m = 0;
            for (int i = 0; i < nr; i++) {
                const double v = res[((long)s * nr + i) * no + k];
                if (isfinite(v))
                    col[m++] = v;
            }
            double *o = out->stats + ((size_t)s * (size_t)no + (size_t)k) * 3;
            vbi_summary sm;
            if (m > 0 && vbi_summary_compute(col, (size_t)m, &sm, NULL) == VBI_OK) {
                o[0] = sm.mean;
                o[1] = sm.std;
                o[2] = sm.p95;
            } else {
                o[0] = o[1] = o[2] = NAN;
            }
        }
    pick_primary(cp, out, n_extra);
    st = relevant_critical(cp, model, fc, out, err);
    if (st)
        goto done;
    find_peaks(out);
    out->resumed = resumed;
    out->time_s = omp_get_wtime() - t_start;
done:
    if (roads)
        for (int i = 0; i < nr; i++)
            vbi_road_destroy(roads[i]);
    vbi_free(roads);
    vbi_free(jobs);
    vbi_free(res);
    vbi_free(col);
    vbi_model_destroy(model);
    if (st)
        vbi_scan_result_free(out);
    return st;
}
