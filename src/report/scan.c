/* vbi scan: one run per speed (and road realisation), DAF curves, their
 * peaks and the predicted critical speeds. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "report/report_internal.h"
#include "vbi/report.h"

#define N_OUT VBI_SCAN_OUTPUTS
/* the document's keys of vbi_scan_output_names, in the same order */
static const char *const scan_keys[N_OUT] = {
    "daf",       "moment_daf",       "shear_daf",         "deflection_max", "moment_max",
    "shear_max", "acceleration_max", "contact_force_max", "resonance_risk"};

int vbi_scan_speed_list(double from, double to, double step, double *out, int max)
{
    if (!(from > 0) || !(to >= from) || !(step > 0) || !isfinite(to) || !isfinite(step))
        return 0;
    /* a tolerance of 1e-9 steps so that 20:140:1 includes 140 */
    const double nf = floor((to - from) / step + 1e-9) + 1;
    if (nf > max)
        return -1;
    const int n = (int)nf;
    for (int i = 0; i < n; i++)
        out[i] = from + i * step;
    return n;
}

void vbi_scan_report_free(vbi_scan_report *r)
{
    if (!r)
        return;
    vbi_free(r->speeds);
    vbi_scan_result_free(&r->scan);
    memset(r, 0, sizeof *r);
}

vbi_status vbi_scan_report_make(const vbi_doc *doc, double from, double to, double step,
                                int kmh, const char *range_name, int realizations,
                                int threads, const char *const *outputs, int n_outputs,
                                vbi_job_done_fn done, void *user, vbi_scan_report *out,
                                vbi_error *err)
{
    const vbi_study_run_opts opts = {threads, NULL, NULL, done, user, NULL, NULL, NULL};
    return vbi_scan_report_run(doc, from, to, step, kmh, range_name, realizations, outputs,
                               n_outputs, &opts, out, err);
}

vbi_status vbi_scan_report_run(const vbi_doc *doc, double from, double to, double step,
                               int kmh, const char *range_name, int realizations,
                               const char *const *outputs, int n_outputs,
                               const vbi_study_run_opts *opts, vbi_scan_report *out,
                               vbi_error *err)
{
    const int threads = opts ? opts->threads : 0;
    memset(out, 0, sizeof *out);
    out->speeds = vbi_malloc(2 * (size_t)VBI_SCAN_MAX_SPEEDS, sizeof(double));
    if (!out->speeds)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory");
    out->speeds_kmh = out->speeds + VBI_SCAN_MAX_SPEEDS;
    /* the speeds as given are the ones shown; the runs take m/s */
    double *given = kmh ? out->speeds_kmh : out->speeds;
    const int n = vbi_scan_speed_list(from, to, step, given, VBI_SCAN_MAX_SPEEDS);
    vbi_status st = VBI_OK;
    if (n == -1) {
        st = vbi_error_set(err, VBI_ECONFIG, "%s: more than %d speeds", range_name,
                           VBI_SCAN_MAX_SPEEDS);
    } else if (n <= 0) {
        st = vbi_error_set(err, VBI_ECONFIG,
                           "%s: expected FROM:TO:STEP with 0 < FROM <= TO and STEP > 0 (got "
                           "%.17g:%.17g:%.17g)",
                           range_name, from, to, step);
    } else if (!(given[n - 1] <= (kmh ? 3600 : 1000))) {
        /* The configuration's own limit on a speed (analysis.speed): a bad
         * speed is the option's fault, not the road's or the vehicle's. */
        st = vbi_error_set(err, VBI_ECONFIG, "%s: speeds up to %s (got %.6g)", range_name,
                           kmh ? "3600 km/h" : "1000 m/s", given[n - 1]);
    } else if (realizations < 1 || realizations > 100000) {
        st = vbi_error_set(err, VBI_ECONFIG,
                           "realizations: must be a whole number from 1 to 100000 (got %d)",
                           realizations);
    } else if (threads < 0 || threads > 1024) {
        st = vbi_error_set(err, VBI_ECONFIG,
                           "threads: must be a whole number from 1 to 1024, or 0 for the "
                           "default (got %d)",
                           threads);
    }
    if (st) {
        vbi_scan_report_free(out);
        return st;
    }
    out->n = n;
    for (int s = 0; s < n; s++) {
        if (kmh)
            out->speeds[s] = out->speeds_kmh[s] / 3.6;
        else
            out->speeds_kmh[s] = out->speeds[s] * 3.6;
    }
    vbi_case base;
    vbi_case_source src;
    st = vbi_doc_case_source(doc, &base, &src, err);
    if (!st) {
        st = vbi_scan_run(&src, out->speeds, n, realizations, outputs, n_outputs, "--output",
                          opts, &out->scan, err);
        vbi_case_free(&base);
    }
    if (st) {
        vbi_doc_qualify_error(doc, err);
        vbi_free(out->speeds);
        memset(out, 0, sizeof *out);
    }
    return st;
}

/* Output k at speed s: mean (q = 0), standard deviation (1), P95 (2). */
static double stat_of(const vbi_scan_report *r, int s, int k, int q)
{
    return r->scan.stats[((size_t)s * (size_t)r->scan.n_outputs + (size_t)k) * 3 + (size_t)q];
}

/* The standard curves under their keys, the extra outputs in "outputs"
 * under their result names. */
static void write_curves(vbi_jw *w, const vbi_scan_report *r, int q, double *tmp)
{
    for (int k = 0; k < r->scan.n_outputs; k++) {
        if (k == N_OUT)
            vbi_jw_object(w, "outputs");
        for (int s = 0; s < r->n; s++)
            tmp[s] = stat_of(r, s, k, q);
        vbi_jw_numbers(w, k < N_OUT ? scan_keys[k] : r->scan.output_names[k], tmp, r->n);
    }
    if (r->scan.n_outputs > N_OUT)
        vbi_jw_end(w);
}

static void write_critical(vbi_jw *w, const char *key, const vbi_critical_speed *c)
{
    vbi_jw_object(w, key);
    vbi_jw_int(w, "mode", c->mode);
    vbi_jw_number(w, "frequency_hz", c->speed * c->harmonic / c->spacing);
    vbi_jw_number(w, "spacing", c->spacing);
    vbi_jw_int(w, "harmonic", c->harmonic);
    vbi_jw_number(w, "speed_kmh", c->speed * 3.6);
    vbi_jw_number(w, "relevance", c->relevance);
    vbi_jw_end(w);
}

static void write_peaks(vbi_jw *w, const vbi_scan_report *r)
{
    const vbi_scan_result *sr = &r->scan;
    vbi_jw_object(w, "worst");
    vbi_jw_string(w, "output", sr->output_names[sr->primary]);
    if (sr->worst_index >= 0) {
        vbi_jw_number(w, "speed_kmh", r->speeds_kmh[sr->worst_index]);
        vbi_jw_number(w, "value", stat_of(r, sr->worst_index, sr->primary, 0));
    } else {
        vbi_jw_null(w, "speed_kmh");
        vbi_jw_null(w, "value");
    }
    vbi_jw_end(w);
    vbi_jw_array(w, "peaks");
    for (int p = 0; p < sr->n_peaks; p++) {
        const vbi_scan_peak *pk = &sr->peaks[p];
        vbi_jw_object(w, NULL);
        vbi_jw_number(w, "speed_kmh", r->speeds_kmh[pk->index]);
        vbi_jw_number(w, "value", pk->value);
        if (pk->explained)
            write_critical(w, "critical_speed", &pk->critical);
        else
            vbi_jw_null(w, "critical_speed");
        vbi_jw_end(w);
    }
    vbi_jw_end(w);
}

void vbi_scan_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_scan_report *r)
{
    /* one curve at a time through a scratch row (the report is read-only) */
    double *tmp = vbi_malloc((size_t)(r->n > 0 ? r->n : 1), sizeof(double));
    if (!tmp) {
        w->error = 1; /* reported by vbi_jw_finish as a failed write */
        return;
    }
    vbi_jw_object(w, NULL);
    vbi_jw_int(w, "realizations", r->scan.realizations);
    vbi_jw_numbers(w, "speeds_kmh", r->speeds_kmh, r->n);
    write_curves(w, r, 0, tmp);
    if (r->scan.realizations > 1) {
        vbi_jw_object(w, "std");
        write_curves(w, r, 1, tmp);
        vbi_jw_end(w);
        vbi_jw_object(w, "p95");
        write_curves(w, r, 2, tmp);
        vbi_jw_end(w);
    }
    vbi_free(tmp);
    vbi_jw_object(w, "primary");
    vbi_jw_string(w, "output", r->scan.output_names[r->scan.primary]);
    vbi_jw_number(w, "x", r->scan.primary_x);
    vbi_jw_string(w, "modes_seen_through", r->scan.primary_moment ? "curvature" : "shape");
    vbi_jw_end(w);
    write_peaks(w, r);
    vbi_jw_array(w, "critical_speeds");
    for (int i = 0; i < r->scan.n_critical; i++)
        write_critical(w, NULL, &r->scan.critical[i]);
    vbi_jw_end(w);
    vbi_jw_int(w, "resumed", r->scan.resumed);
    vbi_jw_number(w, "time_s", r->scan.time_s);
    vbi_doc_write_provenance(doc, w); /* "input" and "version" */
    vbi_jw_end(w);
}

vbi_status vbi_scan_document(const vbi_doc *doc, double from, double to, double step, int kmh,
                             int realizations, int threads, char **json, vbi_error *err)
{
    *json = NULL;
    vbi_scan_report r;
    vbi_status st = vbi_scan_report_make(doc, from, to, step, kmh,
                                         kmh ? "speeds_kmh" : "speeds", realizations, threads,
                                         NULL, 0, NULL, NULL, &r, err);
    if (st)
        return st;
    report_buffer b;
    vbi_jw w;
    st = report_begin(&b, &w, err);
    if (st == VBI_OK) {
        vbi_scan_write_document(&w, doc, &r);
        st = report_end(&b, &w, json, err);
    }
    vbi_scan_report_free(&r);
    return st;
}
