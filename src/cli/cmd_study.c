/* vbi study (grid x Monte Carlo road profiles) and vbi sobol (Saltelli
 * sampling, Sobol indices): many runs through the study engine, logged as
 * they finish so that --resume continues an interrupted run exactly. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/logged.h"
#include "cli/plot.h"
#include "vbi/config.h"
#include "vbi/output.h"
#include "vbi/report.h"
#include "vbi/sobol.h"
#include "vbi/stats.h"
#include "vbi/study.h"

/* ---- study -------------------------------------------------------------------- */

/* study_summary.csv: the axis values, then n, mean, std, min, max, P95 of
 * each output per cell. */
static vbi_status study_csv(const cli_opts *o, const vbi_doc *doc, const vbi_study_params *sp,
                            const vbi_study_result *sr, vbi_error *err)
{
    const long cells = sr->n_cells;
    const int R = sr->realizations, no = sr->n_outputs;
    const vbi_job *jobs = sr->jobs;
    const vbi_summary *sum = sr->summary;
    vbi_outfile f;
    vbi_status st = vbi_outfile_open(&f, o->out, "study_summary.csv", err);
    if (st)
        return st;
    cli_csv_provenance(f.f, doc);
    for (int a = 0; a < sp->n_axes; a++)
        fprintf(f.f, "%s%s", a ? "," : "", sp->axes[a].path);
    for (int k = 0; k < no; k++) {
        const char *o_ = sp->outputs[k], *u = vbi_results_unit_suffix(o_);
        fprintf(f.f, ",%s_n,%s_mean%s,%s_std%s,%s_min%s,%s_max%s,%s_p95%s", o_, o_, u, o_, u,
                o_, u, o_, u, o_, u);
    }
    fputc('\n', f.f);
    for (long cell = 0; cell < cells; cell++) {
        const vbi_job *j = &jobs[cell * R];
        for (int a = 0; a < sp->n_axes; a++) {
            if (j->values[a].is_string)
                fprintf(f.f, "%s%s", a ? "," : "", j->values[a].string);
            else
                fprintf(f.f, "%s%.17g", a ? "," : "", j->values[a].number);
        }
        for (int k = 0; k < no; k++) {
            const vbi_summary *s = &sum[cell * no + k];
            fprintf(f.f, ",%zu,%.17g,%.17g,%.17g,%.17g,%.17g", s->n, s->mean, s->std, s->min,
                    s->max, s->p95);
        }
        fputc('\n', f.f);
    }
    return vbi_outfile_commit(&f, err);
}

/* The table of a study: mean (P95) per cell and output. */
static void study_table(const vbi_study_params *sp, const vbi_study_result *sr, double elapsed)
{
    const long cells = sr->n_cells, nj = sr->n_jobs, resumed = sr->resumed;
    const int R = sr->realizations, no = sr->n_outputs;
    const vbi_job *jobs = sr->jobs;
    const vbi_summary *sum = sr->summary;
    char note[80];
    printf("vbi study: %ld cells x %d road profile%s = %ld runs%s, %.3g s\n", cells, R,
           R > 1 ? "s" : "", nj, cli_resumed_note(resumed, nj, note, sizeof note), elapsed);
    printf("  mean (P95) per cell\n\n ");
    for (int a = 0; a < sp->n_axes; a++)
        printf(" %16s", sp->axes[a].path);
    for (int k = 0; k < no; k++)
        printf(" %24s", sp->outputs[k]);
    printf("\n");
    for (long cell = 0; cell < cells; cell++) {
        const vbi_job *j = &jobs[cell * R];
        printf(" ");
        for (int a = 0; a < sp->n_axes; a++) {
            if (j->values[a].is_string)
                printf(" %16s", j->values[a].string);
            else
                printf(" %16.6g", j->values[a].number);
        }
        for (int k = 0; k < no; k++) {
            const vbi_summary *s = &sum[cell * no + k];
            char b[64];
            snprintf(b, sizeof b, "%.5g (%.5g)", s->mean, s->p95);
            printf(" %24s", b);
        }
        printf("\n");
    }
}

int cmd_study(const cli_opts *o)
{
    if (o->resume && !o->out)
        return cli_usage_error("--resume needs --out DIR (where the study's log is)");
    vbi_error err;
    vbi_doc *doc;
    vbi_error_clear(&err);
    if (cli_load(o, &doc, NULL, &err))
        return cli_error(&err);
    vbi_study_params sp;
    if (vbi_doc_study(doc, &sp, &err)) {
        vbi_doc_destroy(doc);
        return cli_error(&err);
    }
    cli_figs figs;
    int rc = o->plot ? cli_plot_prepare(o->out, doc, &figs) : 0;
    if (rc) {
        vbi_study_params_free(&sp);
        vbi_doc_destroy(doc);
        return rc;
    }
    vbi_case base;
    vbi_case_source src;
    vbi_study_result sr;
    memset(&sr, 0, sizeof sr);
    cli_logged lg;
    memset(&lg, 0, sizeof lg);
    /* also validates the rest of the configuration before any run */
    vbi_status st = vbi_doc_case_source(doc, &base, &src, &err);
    if (st)
        goto done;
    vbi_job *jobs;
    long nj, cells;
    if ((st = vbi_study_jobs(&sp, &jobs, &nj, &cells, &err)))
        goto free_base;
    const double t0 = cli_now();
    st = cli_logged_open(o, doc, "study", "study", "study_cases.csv", jobs, base.road.seed, nj,
                         (const char(*)[VBI_OUTPUT_NAME_SIZE])sp.outputs, sp.n_outputs, &lg,
                         &err);
    free(jobs);
    if (!st) {
        cli_interrupt_arm();
        st = vbi_study_run(&src, &sp, &lg.opts, &sr, &err);
    }
    cli_logged_close(&lg);
    if (st == VBI_INTERRUPTED) {
        /* no summary: the log holds the finished cases, --resume the rest */
        rc = cli_interrupted(lg.t.done, nj, o->out != NULL);
        st = VBI_OK;
        goto free_base;
    }
    if (st) {
        vbi_doc_qualify_error(doc, &err);
        goto free_base;
    }
    const double elapsed = cli_now() - t0;
    if (o->follower)
        goto free_base;
    if (o->out && (st = study_csv(o, doc, &sp, &sr, &err)))
        goto free_base;
    if (o->plot && (st = plot_study(&figs, &sp, sr.summary, sr.realizations, &err)))
        goto free_base;
    if (o->json) {
        vbi_jw w;
        vbi_jw_init(&w, stdout);
        vbi_study_write_document(&w, doc, &sp, &sr);
        st = vbi_jw_finish(&w, &err);
    } else {
        study_table(&sp, &sr, elapsed);
    }
    if (o->plot)
        cli_plot_print(&figs, o->json ? stderr : stdout);
free_base:
    vbi_case_free(&base);
done:
    if (st)
        rc = cli_error(&err);
    vbi_study_result_free(&sr);
    vbi_study_params_free(&sp);
    vbi_doc_destroy(doc);
    return rc;
}

/* ---- sobol --------------------------------------------------------------------- */

/* sobol_indices.csv: one row per output and parameter. */
static vbi_status sobol_csv(const cli_opts *o, const vbi_doc *doc, const vbi_sobol_params *sp,
                            const vbi_sobol_result *so, vbi_error *err)
{
    const int k = sp->n_params, no = sp->n_outputs;
    const vbi_sobol_indices *ind = so->indices;
    vbi_outfile f;
    vbi_status st = vbi_outfile_open(&f, o->out, "sobol_indices.csv", err);
    if (st)
        return st;
    cli_csv_provenance(f.f, doc);
    fprintf(f.f, "output,parameter,S1,S1_conf,ST,ST_conf\n");
    for (int q = 0; q < no; q++)
        for (int i = 0; i < k; i++)
            fprintf(f.f, "%s,%s,%.17g,%.17g,%.17g,%.17g\n", sp->outputs[q], sp->params[i].path,
                    ind[q].S1[i], ind[q].S1_conf[i], ind[q].ST[i], ind[q].ST_conf[i]);
    return vbi_outfile_commit(&f, err);
}

/* The table of a Sobol analysis. */
static void sobol_table(const vbi_sobol_params *sp, const vbi_sobol_result *so, double elapsed)
{
    const long N = sp->base_samples, nj = so->n_jobs, resumed = so->resumed;
    const int k = sp->n_params, no = sp->n_outputs;
    const vbi_sobol_indices *ind = so->indices;
    char note[80];
    printf("vbi sobol: %d parameters, N = %ld base samples, %ld runs%s, %.3g s\n"
           "  first-order S1 and total-order ST with 95 %% bootstrap half-widths (%d "
           "resamples)\n",
           k, N, nj, cli_resumed_note(resumed, nj, note, sizeof note), elapsed, sp->bootstrap);
    for (int q = 0; q < no; q++) {
        printf("\n  %s (mean %.5g, variance %.4g)\n", sp->outputs[q], ind[q].mean,
               ind[q].variance);
        for (int i = 0; i < k; i++)
            printf("    %-28s S1 %7.4f +- %.4f   ST %7.4f +- %.4f\n", sp->params[i].path,
                   ind[q].S1[i], ind[q].S1_conf[i], ind[q].ST[i], ind[q].ST_conf[i]);
    }
}

int cmd_sobol(const cli_opts *o)
{
    if (o->resume && !o->out)
        return cli_usage_error("--resume needs --out DIR (where the analysis's log is)");
    vbi_error err;
    vbi_doc *doc;
    vbi_error_clear(&err);
    if (cli_load(o, &doc, NULL, &err))
        return cli_error(&err);
    vbi_sobol_params sp;
    if (vbi_doc_sobol(doc, &sp, &err)) {
        vbi_doc_destroy(doc);
        return cli_error(&err);
    }
    cli_figs figs;
    int rc = o->plot ? cli_plot_prepare(o->out, doc, &figs) : 0;
    if (rc) {
        vbi_doc_destroy(doc);
        return rc;
    }
    vbi_case base;
    vbi_case_source src;
    vbi_sobol_result so;
    memset(&so, 0, sizeof so);
    cli_logged lg;
    memset(&lg, 0, sizeof lg);
    vbi_status st = vbi_doc_case_source(doc, &base, &src, &err);
    if (st)
        goto done;
    vbi_job *jobs;
    long nj;
    if ((st = vbi_sobol_jobs(&sp, &jobs, &nj, &err)))
        goto free_base;
    const double t0 = cli_now();
    st = cli_logged_open(o, doc, "sobol", "sobol", "sobol_cases.csv", jobs, base.road.seed, nj,
                         (const char(*)[VBI_OUTPUT_NAME_SIZE])sp.outputs, sp.n_outputs, &lg,
                         &err);
    free(jobs);
    if (!st) {
        cli_interrupt_arm();
        st = vbi_sobol_run(&src, &sp, &lg.opts, &so, &err);
    }
    cli_logged_close(&lg);
    if (st == VBI_INTERRUPTED) {
        /* no indices: the log holds the finished cases, --resume the rest */
        rc = cli_interrupted(lg.t.done, nj, o->out != NULL);
        st = VBI_OK;
        goto free_base;
    }
    if (st) {
        vbi_doc_qualify_error(doc, &err);
        goto free_base;
    }
    const double elapsed = cli_now() - t0;
    if (o->follower)
        goto free_base;
    if (o->out && (st = sobol_csv(o, doc, &sp, &so, &err)))
        goto free_base;
    if (o->plot && (st = plot_sobol(&figs, &sp, so.indices, &err)))
        goto free_base;
    if (o->json) {
        vbi_jw w;
        vbi_jw_init(&w, stdout);
        vbi_sobol_write_document(&w, doc, &sp, &so);
        st = vbi_jw_finish(&w, &err);
    } else {
        sobol_table(&sp, &so, elapsed);
    }
    if (o->plot)
        cli_plot_print(&figs, o->json ? stderr : stdout);
free_base:
    vbi_case_free(&base);
done:
    if (st)
        rc = cli_error(&err);
    vbi_sobol_result_free(&so);
    vbi_doc_destroy(doc);
    return rc;
}
