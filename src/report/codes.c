/* vbi codes: design-code dynamic factors beside the computed DAF. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "report/report_internal.h"
#include "vbi/report.h"

void vbi_codes_report_free(vbi_codes_report *r)
{
    if (!r)
        return;
    vbi_case_free(&r->c);
    memset(r, 0, sizeof *r);
}

/* The span that holds the DAF point (the first one if none does). */
static double daf_span(const vbi_case *c)
{
    double x0 = 0;
    for (int j = 0; j < c->bridge.n_spans; j++) {
        if (c->analysis.daf_point >= x0 && c->analysis.daf_point <= x0 + c->bridge.span_length[j])
            return c->bridge.span_length[j];
        x0 += c->bridge.span_length[j];
    }
    return c->bridge.span_length[0];
}

/* The compared DAF of realisations 1..n-1 (realisation 0 is the run
 * already made) into daf[1..n), deflection and moment DAF beside. */
static vbi_status more_realizations(const vbi_doc *doc, int n, int threads, double *defl,
                                    double *mom, vbi_error *err)
{
    if (n < 2)
        return VBI_OK;
    vbi_case base;
    vbi_case_source src;
    vbi_status st = vbi_doc_case_source(doc, &base, &src, err);
    if (st)
        return st;
    const long nj = n - 1;
    vbi_job *jobs = vbi_malloc((size_t)nj, sizeof *jobs);
    double *res = vbi_malloc((size_t)nj * 2, sizeof *res);
    if (!jobs || !res) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the realisations");
    } else {
        for (long j = 0; j < nj; j++) {
            vbi_job_init(&jobs[j]);
            jobs[j].realization = (int)j + 1;
        }
        static const char names[2][VBI_OUTPUT_NAME_SIZE] = {"deflection.daf", "moment.daf"};
        vbi_jobs_config cfg = {&src, jobs, nj,   names, 2,   NULL,
                               NULL, NULL, threads, NULL, NULL, NULL, NULL};
        st = vbi_jobs_run(&cfg, res, err);
        for (long j = 0; j < nj && !st; j++) {
            defl[j + 1] = res[2 * j];
            mom[j + 1] = res[2 * j + 1];
        }
    }
    vbi_free(jobs);
    vbi_free(res);
    vbi_case_free(&base);
    return st;
}

/* Statistics of the compared DAF (the larger of the two, finite ones only)
 * and the P95 of each. */
static vbi_status summarise(vbi_codes_report *out, int n, const double *defl,
                            const double *mom, vbi_error *err)
{
    double *x = vbi_malloc((size_t)n * 3, sizeof *x);
    if (!x)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the realisations");
    double *d = x + n, *m = x + 2 * n;
    size_t nx = 0, nd = 0, nm = 0;
    for (int i = 0; i < n; i++) {
        const double v = fmax(defl[i], mom[i]); /* fmax ignores one NaN */
        if (isfinite(v))
            x[nx++] = v;
        if (isfinite(defl[i]))
            d[nd++] = defl[i];
        if (isfinite(mom[i]))
            m[nm++] = mom[i];
    }
    vbi_summary sd, sm;
    vbi_status st = vbi_summary_compute(x, nx, &out->statistics, err);
    if (!st)
        st = vbi_summary_compute(d, nd, &sd, err);
    if (!st)
        st = vbi_summary_compute(m, nm, &sm, err);
    vbi_free(x);
    if (st)
        return st;
    out->daf = out->statistics.p95;
    out->deflection_daf = sd.p95;
    out->moment_daf = sm.p95;
    return VBI_OK;
}

vbi_status vbi_codes_report_make_n(const vbi_doc *doc, int realizations, int threads,
                                   vbi_codes_report *out, vbi_error *err)
{
    memset(out, 0, sizeof *out);
    if (realizations < 1 || realizations > 100000)
        return vbi_error_set(err, VBI_ECONFIG,
                             "realizations: must be a whole number from 1 to 100000 (got %d)",
                             realizations);
    vbi_status st = vbi_doc_to_case(doc, &out->c, err);
    if (st)
        return st;
    vbi_case *c = &out->c;
    c->analysis.histories = 0;
    out->realizations = realizations;
    double *defl = vbi_malloc((size_t)realizations * 2, sizeof *defl);
    if (!defl) {
        vbi_codes_report_free(out);
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the realisations");
    }
    double *mom = defl + realizations;
    vbi_results r;
    st = vbi_run(c, NULL, NULL, &r, err);
    if (!st) {
        /* The computed DAF compared: the larger of the deflection and the
         * moment DAF at the DAF point (the codes' factors multiply load
         * effects; taking the larger keeps the verdict on the safe side). */
        defl[0] = r.daf.deflection_daf;
        mom[0] = r.daf.moment_daf;
        out->in.frequency = r.bridge_freq_hz[0];
        vbi_results_free(&r);
        st = more_realizations(doc, realizations, threads, defl, mom, err);
    }
    if (!st)
        st = summarise(out, realizations, defl, mom, err);
    vbi_free(defl);
    if (st) {
        vbi_doc_qualify_error(doc, err);
        vbi_codes_report_free(out);
        return st;
    }
    double L = 0;
    for (int j = 0; j < c->bridge.n_spans; j++)
        L += c->bridge.span_length[j];
    vbi_codes_input *in = &out->in;
    in->span_length = daf_span(c);
    in->continuous = c->bridge.n_spans > 1;
    in->axles = c->vehicles[0].n_axles;
    in->joint_distance = isfinite(c->analysis.joint_distance)
                             ? c->analysis.joint_distance
                             : vbi_codes_default_joint_distance(c->analysis.daf_point, L);
    in->daf = out->daf;
    st = vbi_codes_evaluate(in, &out->codes, err);
    if (st)
        vbi_codes_report_free(out);
    return st;
}

vbi_status vbi_codes_report_make(const vbi_doc *doc, vbi_codes_report *out, vbi_error *err)
{
    return vbi_codes_report_make_n(doc, 1, 0, out, err);
}

void vbi_codes_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_codes_report *r)
{
    vbi_jw_object(w, NULL);
    vbi_jw_int(w, "realizations", r->realizations);
    /* what computed_daf is: the P95 of the realisations, or one sample */
    vbi_jw_string(w, "computed_daf_is", r->realizations > 1 ? "p95" : "one sample");
    vbi_jw_object(w, "statistics");
    vbi_jw_int(w, "n", (long)r->statistics.n);
    vbi_jw_number(w, "mean", r->statistics.mean);
    vbi_jw_number(w, "std", r->statistics.std);
    vbi_jw_number(w, "p95", r->statistics.p95);
    vbi_jw_string(w, "quantile", "Hyndman & Fan (1996) definition 7");
    vbi_jw_end(w);
    vbi_jw_number(w, "computed_daf", r->daf);
    vbi_jw_number(w, "deflection_daf", r->deflection_daf);
    vbi_jw_number(w, "moment_daf", r->moment_daf);
    vbi_jw_number(w, "span_length", r->in.span_length);
    vbi_jw_int(w, "axles", r->in.axles);
    vbi_jw_number(w, "frequency_hz", r->in.frequency);
    vbi_jw_number(w, "joint_distance", r->in.joint_distance);
    vbi_jw_array(w, "codes");
    for (size_t i = 0; i < r->codes.n; i++) {
        const vbi_code_row *row = &r->codes.rows[i];
        vbi_jw_object(w, NULL);
        vbi_jw_string(w, "id", row->id);
        vbi_jw_string(w, "name", row->name);
        vbi_jw_string(w, "clause", row->clause);
        vbi_jw_string(w, "formula", row->formula);
        vbi_jw_string(w, "validity", row->validity);
        vbi_jw_number(w, "factor", row->factor);
        vbi_jw_bool(w, "applicable", row->applicable);
        vbi_jw_number(w, "difference", row->difference);
        vbi_jw_string(w, "verdict", row->verdict);
        vbi_jw_string(w, "note", row->note);
        vbi_jw_end(w);
    }
    vbi_jw_end(w);
    vbi_doc_write_provenance(doc, w); /* "input" and "version" */
    vbi_jw_end(w);
}

vbi_status vbi_codes_document(const vbi_doc *doc, char **json, vbi_error *err)
{
    return vbi_codes_document_n(doc, 1, 0, json, err);
}

vbi_status vbi_codes_document_n(const vbi_doc *doc, int realizations, int threads, char **json,
                                vbi_error *err)
{
    *json = NULL;
    vbi_codes_report r;
    vbi_status st = vbi_codes_report_make_n(doc, realizations, threads, &r, err);
    if (st)
        return st;
    report_buffer b;
    vbi_jw w;
    st = report_begin(&b, &w, err);
    if (st == VBI_OK) {
        vbi_codes_write_document(&w, doc, &r);
        st = report_end(&b, &w, json, err);
    }
    vbi_codes_report_free(&r);
    return st;
}
