/* Parametric studies (grid x road realisations) and Sobol analyses as
 * library functions: the jobs of each, the run through the scheduler, the
 * reduction to per-cell statistics and Sobol indices. The command line,
 * validation/ and any other driver call these. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "vbi/study.h"

#ifdef _OPENMP
#include <omp.h>
#endif

static double wall_s(void)
{
#ifdef _OPENMP
    return omp_get_wtime();
#else
    return 0;
#endif
}

void vbi_study_params_free(vbi_study_params *s)
{
    if (!s)
        return;
    for (int i = 0; i < s->n_axes; i++) {
        vbi_free(s->axes[i].numbers);
        vbi_free(s->axes[i].strings);
        s->axes[i].numbers = NULL;
        s->axes[i].strings = NULL;
    }
    s->n_axes = 0;
}

static void axis_value(const vbi_study_axis *a, int i, vbi_job_value *v)
{
    snprintf(v->path, sizeof v->path, "%s", a->path);
    v->is_string = a->is_string;
    if (a->is_string)
        snprintf(v->string, sizeof v->string, "%s", a->strings[i]);
    else
        v->number = a->numbers[i];
}

vbi_status vbi_study_jobs(const vbi_study_params *sp, vbi_job **jobs, long *n_jobs,
                          long *n_cells, vbi_error *err)
{
    /* vbi_doc_study bounded cells x realizations by VBI_STUDY_MAX_RUNS */
    long cells = 1;
    for (int a = 0; a < sp->n_axes; a++)
        cells *= sp->axes[a].n;
    const int R = sp->realizations;
    const long nj = cells * R;
    *jobs = vbi_malloc((size_t)nj, sizeof **jobs);
    if (!*jobs)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the study");
    for (long cell = 0; cell < cells; cell++) {
        long rest = cell;
        int idx[VBI_STUDY_MAX_AXES];
        for (int a = sp->n_axes - 1; a >= 0; a--) {
            idx[a] = (int)(rest % sp->axes[a].n);
            rest /= sp->axes[a].n;
        }
        for (int r = 0; r < R; r++) {
            vbi_job *j = &(*jobs)[cell * R + r];
            vbi_job_init(j);
            j->n_values = sp->n_axes;
            for (int a = 0; a < sp->n_axes; a++)
                axis_value(&sp->axes[a], idx[a], &j->values[a]);
            j->realization = r;
        }
    }
    *n_jobs = nj;
    *n_cells = cells;
    return VBI_OK;
}

/* Run `jobs`, the ones in opts->skip taken from opts->done_results. */
static vbi_status run_jobs(const vbi_case_source *src, const vbi_job *jobs, long nj,
                           const char (*outputs)[VBI_OUTPUT_NAME_SIZE], int no,
                           const vbi_study_run_opts *opts, double *res, long *resumed,
                           vbi_error *err)
{
    *resumed = 0;
    if (opts && opts->skip)
        for (long j = 0; j < nj; j++)
            if (opts->skip[j]) {
                (*resumed)++;
                memcpy(res + j * no, opts->done_results + j * no, sizeof(double) * (size_t)no);
            }
    const vbi_jobs_config cfg = {src,
                                 jobs,
                                 nj,
                                 outputs,
                                 no,
                                 opts ? opts->skip : NULL,
                                 NULL,
                                 NULL,
                                 opts ? opts->threads : 0,
                                 opts ? opts->done : NULL,
                                 opts ? opts->user : NULL,
                                 opts ? opts->stop : NULL,
                                 opts ? opts->completed : NULL};
    return vbi_jobs_schedule(&cfg, opts ? opts->scheduler : NULL, res, err);
}

void vbi_study_result_free(vbi_study_result *r)
{
    if (!r)
        return;
    vbi_free(r->jobs);
    vbi_free(r->results);
    vbi_free(r->summary);
    memset(r, 0, sizeof *r);
}

/* Statistics of each cell and output over its finite realisations. */
static vbi_status summarise(vbi_study_result *r, vbi_error *err)
{
    const int R = r->realizations, no = r->n_outputs;
    double *col = vbi_malloc((size_t)R, sizeof(double));
    if (!col)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the study");
    for (long cell = 0; cell < r->n_cells; cell++)
        for (int k = 0; k < no; k++) {
            int m = 0;
            for (int i = 0; i < R; i++) {
                const double v = r->results[(cell * R + i) * no + k];
                if (isfinite(v))
                    col[m++] = v;
            }
            vbi_summary *s = &r->summary[cell * no + k];
            if (vbi_summary_compute(col, (size_t)m, s, NULL) != VBI_OK || m == 0) {
                memset(s, 0, sizeof *s);
                s->mean = s->std = s->min = s->max = s->p95 = NAN;
            }
        }
    vbi_free(col);
    return VBI_OK;
}

/* Every output is a result of the base case (an output point or axle it
 * has), checked before any job runs: "BLOCK.outputs.K: NAME: ...". */
static vbi_status check_outputs(const char *block, const vbi_case *base,
                                const char (*outputs)[VBI_OUTPUT_NAME_SIZE], int n,
                                vbi_error *err)
{
    for (int k = 0; k < n; k++) {
        vbi_error e;
        vbi_error_clear(&e);
        const vbi_status st = vbi_results_name_check(outputs[k], base, &e);
        if (st)
            return vbi_error_set(err, st, "%s.outputs.%d: %s", block, k, e.msg);
    }
    return VBI_OK;
}

vbi_status vbi_study_run(const vbi_case_source *src, const vbi_study_params *sp,
                         const vbi_study_run_opts *opts, vbi_study_result *out, vbi_error *err)
{
    memset(out, 0, sizeof *out);
    const double t0 = wall_s();
    vbi_status st = check_outputs("study", src->base,
                                  (const char(*)[VBI_OUTPUT_NAME_SIZE])sp->outputs, sp->n_outputs,
                                  err);
    if (st)
        return st;
    st = vbi_study_jobs(sp, &out->jobs, &out->n_jobs, &out->n_cells, err);
    if (st)
        return st;
    out->realizations = sp->realizations;
    out->n_outputs = sp->n_outputs;
    const int no = sp->n_outputs;
    out->results = vbi_malloc((size_t)out->n_jobs * (size_t)no, sizeof(double));
    out->summary = vbi_malloc((size_t)out->n_cells * (size_t)no, sizeof *out->summary);
    if (!out->results || !out->summary) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the study");
        goto fail;
    }
    st = run_jobs(src, out->jobs, out->n_jobs, (const char(*)[VBI_OUTPUT_NAME_SIZE])sp->outputs,
                  no, opts, out->results, &out->resumed, err);
    if (!st)
        st = summarise(out, err);
    if (st)
        goto fail;
    out->time_s = wall_s() - t0;
    return VBI_OK;
fail:
    vbi_study_result_free(out);
    return st;
}

/* ---- Sobol ---------------------------------------------------------------------- */

vbi_status vbi_sobol_jobs(const vbi_sobol_params *sp, vbi_job **jobs, long *n_jobs,
                          vbi_error *err)
{
    const long N = sp->base_samples;
    const int k = sp->n_params;
    const long nj = N * (k + 2);
    double *pts = vbi_malloc((size_t)nj * (size_t)k, sizeof(double));
    *jobs = vbi_malloc((size_t)nj, sizeof **jobs);
    vbi_status st = VBI_OK;
    if (!pts || !*jobs)
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the Sobol analysis");
    else
        st = vbi_sobol_design((size_t)N, (size_t)k, pts, err);
    for (long j = 0; j < nj && !st; j++) {
        vbi_job_init(&(*jobs)[j]);
        (*jobs)[j].n_values = k;
        for (int i = 0; i < k; i++) {
            vbi_job_value *v = &(*jobs)[j].values[i];
            const vbi_sobol_param *p = &sp->params[i];
            snprintf(v->path, sizeof v->path, "%s", p->path);
            v->number = vbi_dist_map(p->dist, p->min, p->max, pts[j * k + i]);
        }
    }
    vbi_free(pts);
    if (st) {
        vbi_free(*jobs);
        *jobs = NULL;
        return st;
    }
    *n_jobs = nj;
    return VBI_OK;
}

void vbi_sobol_result_free(vbi_sobol_result *r)
{
    if (!r)
        return;
    vbi_free(r->indices);
    vbi_free(r->results);
    memset(r, 0, sizeof *r);
}

/* Why a result can be null in a run (SPEC section 2 and the results
 * reference): by the quantity its name is. */
static const char *null_reason(const char *name)
{
    if (strstr(name, "daf"))
        return "a DAF is null when the static response of its sign has no extreme (zero) at "
               "that point";
    if (!strncmp(name, "fatigue", 7) || strstr(name, "stress"))
        return "fatigue and stress results need bridge.section";
    if (strstr(name, "resonance"))
        return "resonance_risk needs a vehicle with two or more axles";
    return "this case does not give that quantity";
}

/* The indices of each output; every run must have defined it. */
static vbi_status sobol_indices(const vbi_sobol_params *sp, vbi_sobol_result *r, double *y,
                                vbi_error *err)
{
    const int no = sp->n_outputs;
    for (int q = 0; q < no; q++) {
        for (long j = 0; j < r->n_jobs; j++) {
            y[j] = r->results[j * no + q];
            if (!isfinite(y[j]))
                return vbi_error_set(err, VBI_ECONFIG,
                                     "sobol.outputs.%d: \"%s\" is null in run %ld: %s", q,
                                     sp->outputs[q], j, null_reason(sp->outputs[q]));
        }
        vbi_status st = vbi_sobol_indices_compute(y, (size_t)sp->base_samples,
                                                  (size_t)sp->n_params, (size_t)sp->bootstrap,
                                                  sp->seed, &r->indices[q], err);
        if (st)
            return st;
    }
    return VBI_OK;
}

vbi_status vbi_sobol_run(const vbi_case_source *src, const vbi_sobol_params *sp,
                         const vbi_study_run_opts *opts, vbi_sobol_result *out, vbi_error *err)
{
    memset(out, 0, sizeof *out);
    const double t0 = wall_s();
    vbi_job *jobs = NULL;
    double *y = NULL;
    vbi_status st = check_outputs("sobol", src->base,
                                  (const char(*)[VBI_OUTPUT_NAME_SIZE])sp->outputs, sp->n_outputs,
                                  err);
    if (st)
        return st;
    st = vbi_sobol_jobs(sp, &jobs, &out->n_jobs, err);
    if (st)
        return st;
    const int no = sp->n_outputs;
    out->n_params = sp->n_params;
    out->n_outputs = no;
    out->results = vbi_malloc((size_t)out->n_jobs * (size_t)no, sizeof(double));
    out->indices = vbi_calloc((size_t)no, sizeof *out->indices);
    y = vbi_malloc((size_t)out->n_jobs, sizeof(double));
    if (!out->results || !out->indices || !y) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for the Sobol analysis");
        goto done;
    }
    st = run_jobs(src, jobs, out->n_jobs, (const char(*)[VBI_OUTPUT_NAME_SIZE])sp->outputs, no,
                  opts, out->results, &out->resumed, err);
    if (!st)
        st = sobol_indices(sp, out, y, err);
    out->time_s = wall_s() - t0;
done:
    vbi_free(jobs);
    vbi_free(y);
    if (st)
        vbi_sobol_result_free(out);
    return st;
}
