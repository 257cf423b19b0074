/* vbi study and vbi sobol: the documents of a parametric study and of a
 * Sobol analysis (the runs are vbi_study_run's and vbi_sobol_run's; the
 * command line adds its resumable log around them). */
#include <string.h>

#include "report/report_internal.h"
#include "vbi/report.h"

static void write_grid(vbi_jw *w, const vbi_study_params *sp)
{
    vbi_jw_array(w, "grid");
    for (int a = 0; a < sp->n_axes; a++) {
        vbi_jw_object(w, NULL);
        vbi_jw_string(w, "path", sp->axes[a].path);
        if (sp->axes[a].is_string) {
            vbi_jw_array(w, "values");
            for (int i = 0; i < sp->axes[a].n; i++)
                vbi_jw_string(w, NULL, sp->axes[a].strings[i]);
            vbi_jw_end(w);
        } else {
            vbi_jw_numbers(w, "values", sp->axes[a].numbers, sp->axes[a].n);
        }
        vbi_jw_end(w);
    }
    vbi_jw_end(w);
}

/* One cell: the values of its axes and the summary of each output. */
static void write_cell(vbi_jw *w, const vbi_study_params *sp, const vbi_study_result *sr,
                       long cell)
{
    const int no = sr->n_outputs;
    const vbi_job *j = &sr->jobs[cell * sr->realizations];
    vbi_jw_object(w, NULL);
    vbi_jw_object(w, "values");
    for (int a = 0; a < sp->n_axes; a++) {
        if (j->values[a].is_string)
            vbi_jw_string(w, j->values[a].path, j->values[a].string);
        else
            vbi_jw_number(w, j->values[a].path, j->values[a].number);
    }
    vbi_jw_end(w);
    vbi_jw_object(w, "stats");
    for (int k = 0; k < no; k++) {
        const vbi_summary *s = &sr->summary[cell * no + k];
        vbi_jw_object(w, sp->outputs[k]);
        vbi_jw_int(w, "n", (long)s->n);
        vbi_jw_number(w, "mean", s->mean);
        vbi_jw_number(w, "std", s->std);
        vbi_jw_number(w, "min", s->min);
        vbi_jw_number(w, "max", s->max);
        vbi_jw_number(w, "p95", s->p95);
        vbi_jw_end(w);
    }
    vbi_jw_end(w);
    vbi_jw_end(w);
}

void vbi_study_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_study_params *sp,
                              const vbi_study_result *sr)
{
    vbi_jw_object(w, NULL);
    write_grid(w, sp);
    vbi_jw_int(w, "realizations", sr->realizations);
    vbi_jw_int(w, "evaluations", sr->n_jobs);
    vbi_jw_int(w, "resumed", sr->resumed);
    vbi_jw_array(w, "cells");
    for (long cell = 0; cell < sr->n_cells; cell++)
        write_cell(w, sp, sr, cell);
    vbi_jw_end(w);
    vbi_jw_number(w, "time_s", sr->time_s);
    vbi_doc_write_provenance(doc, w); /* "input" and "version" */
    vbi_jw_end(w);
}

void vbi_sobol_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_sobol_params *sp,
                              const vbi_sobol_result *so)
{
    const int k = sp->n_params, no = sp->n_outputs;
    const vbi_sobol_indices *ind = so->indices;
    vbi_jw_object(w, NULL);
    vbi_jw_array(w, "parameters");
    for (int i = 0; i < k; i++) {
        vbi_jw_object(w, NULL);
        vbi_jw_string(w, "path", sp->params[i].path);
        vbi_jw_number(w, "min", sp->params[i].min);
        vbi_jw_number(w, "max", sp->params[i].max);
        vbi_jw_string(w, "scale", sp->params[i].dist == VBI_DIST_LOG_UNIFORM ? "log" : "linear");
        vbi_jw_end(w);
    }
    vbi_jw_end(w);
    vbi_jw_int(w, "base_samples", sp->base_samples);
    vbi_jw_int(w, "evaluations", so->n_jobs);
    vbi_jw_int(w, "resumed", so->resumed);
    vbi_jw_int(w, "bootstrap", sp->bootstrap);
    vbi_jw_object(w, "outputs");
    for (int q = 0; q < no; q++) {
        vbi_jw_object(w, sp->outputs[q]);
        vbi_jw_numbers(w, "S1", ind[q].S1, k);
        vbi_jw_numbers(w, "ST", ind[q].ST, k);
        vbi_jw_numbers(w, "S1_conf", ind[q].S1_conf, k);
        vbi_jw_numbers(w, "ST_conf", ind[q].ST_conf, k);
        vbi_jw_number(w, "mean", ind[q].mean);
        vbi_jw_number(w, "variance", ind[q].variance);
        vbi_jw_end(w);
    }
    vbi_jw_end(w);
    vbi_jw_number(w, "time_s", so->time_s);
    vbi_doc_write_provenance(doc, w); /* "input" and "version" */
    vbi_jw_end(w);
}

static vbi_status threads_ok(int threads, vbi_error *err)
{
    if (threads < 0 || threads > 1024)
        return vbi_error_set(err, VBI_ECONFIG,
                             "threads: must be a whole number from 1 to 1024, or 0 for the "
                             "default (got %d)",
                             threads);
    return VBI_OK;
}

/* Check the rest of the configuration, run and write the document: `run`
 * and `write_doc` are what vbi_study_document and vbi_sobol_document
 * differ in, over their own parameters and result (ctx). */
static vbi_status kind_document(const vbi_doc *doc, int threads,
                                vbi_status (*run)(const vbi_case_source *, void *,
                                                  const vbi_study_run_opts *, vbi_error *),
                                void (*write_doc)(vbi_jw *, const vbi_doc *, void *),
                                void *ctx, char **json, vbi_error *err)
{
    vbi_case base;
    vbi_case_source src;
    /* also validates the rest of the configuration before any run */
    vbi_status st = vbi_doc_case_source(doc, &base, &src, err);
    if (st)
        return st;
    const vbi_study_run_opts opts = {threads, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
    st = run(&src, ctx, &opts, err);
    if (st) {
        vbi_doc_qualify_error(doc, err);
    } else {
        report_buffer b;
        vbi_jw w;
        st = report_begin(&b, &w, err);
        if (st == VBI_OK) {
            write_doc(&w, doc, ctx);
            st = report_end(&b, &w, json, err);
        }
    }
    vbi_case_free(&base);
    return st;
}

typedef struct study_ctx {
    vbi_study_params sp;
    vbi_study_result sr;
} study_ctx;

static vbi_status study_kind_run(const vbi_case_source *src, void *ctx,
                                 const vbi_study_run_opts *opts, vbi_error *err)
{
    study_ctx *c = ctx;
    return vbi_study_run(src, &c->sp, opts, &c->sr, err);
}

static void study_kind_write(vbi_jw *w, const vbi_doc *doc, void *ctx)
{
    const study_ctx *c = ctx;
    vbi_study_write_document(w, doc, &c->sp, &c->sr);
}

vbi_status vbi_study_document(const vbi_doc *doc, int threads, char **json, vbi_error *err)
{
    *json = NULL;
    vbi_status st = threads_ok(threads, err);
    if (st)
        return st;
    study_ctx c;
    memset(&c.sr, 0, sizeof c.sr);
    if ((st = vbi_doc_study(doc, &c.sp, err)))
        return st;
    st = kind_document(doc, threads, study_kind_run, study_kind_write, &c, json, err);
    vbi_study_result_free(&c.sr);
    vbi_study_params_free(&c.sp);
    return st;
}

typedef struct sobol_ctx {
    vbi_sobol_params sp;
    vbi_sobol_result so;
} sobol_ctx;

static vbi_status sobol_kind_run(const vbi_case_source *src, void *ctx,
                                 const vbi_study_run_opts *opts, vbi_error *err)
{
    sobol_ctx *c = ctx;
    return vbi_sobol_run(src, &c->sp, opts, &c->so, err);
}

static void sobol_kind_write(vbi_jw *w, const vbi_doc *doc, void *ctx)
{
    const sobol_ctx *c = ctx;
    vbi_sobol_write_document(w, doc, &c->sp, &c->so);
}

vbi_status vbi_sobol_document(const vbi_doc *doc, int threads, char **json, vbi_error *err)
{
    *json = NULL;
    vbi_status st = threads_ok(threads, err);
    if (st)
        return st;
    sobol_ctx c;
    memset(&c.so, 0, sizeof c.so);
    if ((st = vbi_doc_sobol(doc, &c.sp, err)))
        return st;
    st = kind_document(doc, threads, sobol_kind_run, sobol_kind_write, &c, json, err);
    vbi_sobol_result_free(&c.so);
    return st;
}
