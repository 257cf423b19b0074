/* vbi scan: one run per speed (and per road realisation), DAF curves, their
 * peaks and the predicted critical speeds. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/logged.h"
#include "cli/plot.h"
#include "cli/shared.h"
#include "vbi/output.h"
#include "vbi/report.h"
#include "vbi/resonance.h"
#include "vbi/stats.h"
#include "vbi/study.h"

#define N_OUT VBI_SCAN_OUTPUTS
static const char *const scan_keys[N_OUT] = {
    "daf",       "moment_daf",       "shear_daf",         "deflection_max", "moment_max",
    "shear_max", "acceleration_max", "contact_force_max", "resonance_risk"};

int cli_parse_range(const char *s, double *from, double *to, double *step)
{
    char *end;
    *from = strtod(s, &end);
    if (end == s || *end != ':')
        return 0;
    const char *t = end + 1;
    *to = strtod(t, &end);
    if (end == t || *end != ':')
        return 0;
    t = end + 1;
    *step = strtod(t, &end);
    return end != t && *end == '\0';
}

/* Output k at speed s: mean (q = 0), standard deviation (1), P95 (2). */
static double stat_of(const vbi_scan_report *r, int s, int k, int q)
{
    return r->scan.stats[((size_t)s * (size_t)r->scan.n_outputs + (size_t)k) * 3 + (size_t)q];
}

static int write_csv(const char *dir, const vbi_doc *doc, const vbi_scan_report *r,
                     vbi_error *err)
{
    const int ns = r->n, nr = r->scan.realizations, no = r->scan.n_outputs;
    vbi_outfile f;
    if (vbi_outfile_open(&f, dir, "scan.csv", err))
        return 1;
    cli_csv_provenance(f.f, doc);
    fprintf(f.f, "speed_kmh,speed_m_s,daf,moment_daf,shear_daf,deflection_max_m,"
                 "moment_max_Nm,shear_max_N,acceleration_max_m_s2,contact_force_max_N,"
                 "resonance_risk");
    for (int k = N_OUT; k < no; k++)
        fprintf(f.f, ",%s%s", r->scan.output_names[k],
                vbi_results_unit_suffix(r->scan.output_names[k]));
    if (nr > 1)
        for (int k = 0; k < no; k++) {
            const char *name = k < N_OUT ? scan_keys[k] : r->scan.output_names[k];
            const char *u = vbi_results_unit_suffix(r->scan.output_names[k]);
            fprintf(f.f, ",%s_std%s,%s_p95%s", name, u, name, u);
        }
    fprintf(f.f, ",peak\n");
    for (int s = 0; s < ns; s++) {
        fprintf(f.f, "%.17g,%.17g", r->speeds_kmh[s], r->speeds[s]);
        for (int k = 0; k < no; k++)
            fprintf(f.f, ",%.17g", stat_of(r, s, k, 0));
        if (nr > 1)
            for (int k = 0; k < no; k++)
                fprintf(f.f, ",%.17g,%.17g", stat_of(r, s, k, 1), stat_of(r, s, k, 2));
        fprintf(f.f, ",%d\n", r->scan.peak[s]);
    }
    return vbi_outfile_commit(&f, err) != VBI_OK;
}

static void print_critical(const vbi_critical_speed *c)
{
    printf("mode %d (%.4g Hz), d = %.4g m, i = %d: %.4g km/h (relevance %.3f)", c->mode,
           c->speed * c->harmonic / c->spacing, c->spacing, c->harmonic, c->speed * 3.6,
           c->relevance);
}

/* Rows stay under 120 characters: the per-speed table holds the standard
 * curves (and the primary output when it is an extra one); the rest of the
 * extra outputs are in the JSON document and scan.csv. */
static void print_table(const vbi_scan_report *r, int is_fem)
{
    const vbi_scan_result *sr = &r->scan;
    const int ns = r->n, nr = sr->realizations;
    const double *speeds = r->speeds, *shown = r->speeds_kmh;
    const double step = ns > 1 ? speeds[1] - speeds[0] : 0;
    const int extra = sr->primary >= N_OUT;
    char note[80];
    printf("vbi scan: %d speeds x %d road profile%s, %s%s, %.3g s\n\n", ns, nr,
           nr > 1 ? "s" : "", is_fem ? "fem" : "modal",
           cli_resumed_note(sr->resumed, (long)ns * nr, note, sizeof note), sr->time_s);
    printf("  speed (km/h)  DAF defl%s  DAF moment  DAF shear  defl (mm)  moment (kN m)%s\n",
           nr > 1 ? " (sd, P95)        " : "", extra ? "     primary" : "");
    for (int s = 0; s < ns; s++) {
        printf("  %11.4g  %8.4f", shown[s], stat_of(r, s, 0, 0));
        if (nr > 1)
            printf(" (%.4f, %.4f)", stat_of(r, s, 0, 1), stat_of(r, s, 0, 2));
        printf("  %10.4f %10.4f %10.3f %14.2f", stat_of(r, s, 1, 0), stat_of(r, s, 2, 0),
               1e3 * stat_of(r, s, 3, 0), 1e-3 * stat_of(r, s, 4, 0));
        if (extra)
            printf(" %11.5g", stat_of(r, s, sr->primary, 0));
        if (sr->peak[s])
            printf("  peak");
        for (int i = 0; i < sr->n_critical; i++)
            if (fabs(sr->critical[i].speed - speeds[s]) <= 0.5 * step * (1 + 1e-9)) {
                printf("  * critical");
                break;
            }
        printf("\n");
    }
    const char *pname = sr->output_names[sr->primary];
    printf("\n  primary output: %s at x = %.6g m%s\n", pname, sr->primary_x,
           extra ? " (the column \"primary\")" : "");
    if (sr->worst_index >= 0)
        printf("  worst: %.5g at %.4g km/h\n", stat_of(r, sr->worst_index, sr->primary, 0),
               shown[sr->worst_index]);
    printf("  peaks, largest first (prominence >= %g of the curve's range):\n",
           VBI_PEAK_PROMINENCE);
    for (int p = 0; p < sr->n_peaks; p++) {
        const vbi_scan_peak *pk = &sr->peaks[p];
        printf("    %.5g at %.4g km/h: ", pk->value, shown[pk->index]);
        if (pk->explained)
            print_critical(&pk->critical);
        else
            printf("no relevant critical speed within %g %%", 100 * VBI_PEAK_TOLERANCE);
        printf("\n");
    }
    printf("  relevant critical speeds v = f_j d / i in the range, by relevance (modes seen\n"
           "  through their %s at x = %.6g m; relevance >= %g; * in the table):\n",
           sr->primary_moment ? "curvature" : "shape", sr->primary_x, VBI_RELEVANCE_MIN);
    for (int i = 0; i < sr->n_critical; i++) {
        printf("    ");
        print_critical(&sr->critical[i]);
        printf("\n");
    }
}

/* The scan's log DIR/scan_cases.csv (under --out): job = speed index *
 * realizations + realisation, the 9 standard outputs and the --output
 * ones; the fingerprint covers what decides the results besides the
 * configuration: the speeds as given, the realisations, the outputs. */
static vbi_status open_scan_log(const cli_opts *o, const vbi_doc *doc, double from, double to,
                                double step, const double *speeds, int ns, cli_logged *lg,
                                vbi_error *err)
{
    const int nr = (int)o->realizations, no = N_OUT + o->n_outputs;
    const long nj = (long)ns * nr;
    if (!o->out || o->follower || no > VBI_MAX_OUTPUTS) {
        /* no log (too many outputs: the run refuses them in its words) */
        cli_opts quiet = *o;
        quiet.out = NULL;
        return cli_logged_open(&quiet, doc, "scan", NULL, NULL, NULL, 0, nj, NULL, 0, lg, err);
    }
    char extra[2048];
    int n = snprintf(extra, sizeof extra, "scan %s %.17g:%.17g:%.17g realizations %d outputs",
                     o->speeds_kmh ? "km/h" : "m/s", from, to, step, nr);
    for (int k = 0; k < o->n_outputs && n > 0 && (size_t)n < sizeof extra; k++)
        n += snprintf(extra + n, sizeof extra - (size_t)n, " %s", o->outputs[k]);
    static char names[VBI_MAX_OUTPUTS][VBI_OUTPUT_NAME_SIZE];
    for (int k = 0; k < no; k++)
        snprintf(names[k], sizeof names[k], "%s",
                 k < N_OUT ? vbi_scan_output_names[k] : o->outputs[k - N_OUT]);
    /* the road seed of the configuration, for the log's seed column */
    vbi_case c;
    vbi_status st = vbi_doc_to_case(doc, &c, err);
    if (st) {
        memset(lg, 0, sizeof *lg);
        vbi_doc_qualify_error(doc, err);
        return st;
    }
    const uint64_t seed = c.road.seed;
    vbi_case_free(&c);
    vbi_job *jobs = malloc(sizeof *jobs * (size_t)(nj > 0 ? nj : 1));
    if (!jobs) {
        memset(lg, 0, sizeof *lg);
        return vbi_error_set(err, VBI_ENOMEM, "out of memory");
    }
    vbi_scan_jobs(speeds, ns, nr, jobs);
    st = cli_logged_open(o, doc, "scan", extra, "scan_cases.csv", jobs, seed, nj,
                         (const char(*)[VBI_OUTPUT_NAME_SIZE])names, no, lg, err);
    free(jobs);
    return st;
}

int cmd_scan(const cli_opts *o)
{
    if (o->resume && !o->out)
        return cli_usage_error("--resume needs --out DIR (where the scan's log is)");
    if (o->speeds_kmh && o->speeds)
        return cli_usage_error("give only one of --speeds-kmh and --speeds");
    if (!o->speeds_kmh && !o->speeds)
        return cli_usage_error("vbi scan needs one of --speeds-kmh FROM:TO:STEP or --speeds "
                               "FROM:TO:STEP (m/s)");
    const char *arg = o->speeds_kmh ? o->speeds_kmh : o->speeds;
    const char *opt = o->speeds_kmh ? "--speeds-kmh" : "--speeds";
    double from, to, step;
    static double probe[VBI_SCAN_MAX_SPEEDS];
    const int ns = cli_parse_range(arg, &from, &to, &step)
                       ? vbi_scan_speed_list(from, to, step, probe, VBI_SCAN_MAX_SPEEDS)
                       : 0;
    if (ns == -1)
        return cli_usage_error("%s: more than %d speeds", opt, VBI_SCAN_MAX_SPEEDS);
    if (ns <= 0)
        return cli_usage_error("%s: expected FROM:TO:STEP with 0 < FROM <= TO and STEP > 0 (got "
                               "\"%s\")",
                               opt, arg);
    vbi_error err;
    vbi_doc *doc;
    vbi_error_clear(&err);
    if (cli_load(o, &doc, NULL, &err))
        return cli_error(&err);
    cli_figs figs;
    int rc = o->plot ? cli_plot_prepare(o->out, doc, &figs) : 0;
    if (rc) {
        vbi_doc_destroy(doc);
        return rc;
    }
    vbi_scan_report r;
    cli_logged lg;
    memset(&r, 0, sizeof r);
    vbi_status st = open_scan_log(o, doc, from, to, step, probe, ns, &lg, &err);
    if (!st) {
        cli_interrupt_arm();
        st = vbi_scan_report_run(doc, from, to, step, o->speeds_kmh != NULL, opt,
                                 (int)o->realizations, o->outputs, o->n_outputs, &lg.opts, &r,
                                 &err);
    }
    cli_logged_close(&lg);
    if (st == VBI_INTERRUPTED) {
        /* no scan.csv: the log holds the finished cases, --resume the rest */
        vbi_doc_destroy(doc);
        return cli_interrupted(lg.t.done, lg.t.total, o->out != NULL);
    }
    if (st) {
        vbi_doc_destroy(doc);
        return cli_error(&err);
    }
    if (o->follower) {
        /* an MPI rank other than 0: rank 0 writes and prints */
    } else if ((o->out && write_csv(o->out, doc, &r, &err)) ||
               (o->plot && plot_scan(&figs, &r.scan, &err))) {
        rc = cli_error(&err);
    } else if (o->json) {
        vbi_jw w;
        vbi_jw_init(&w, stdout);
        vbi_scan_write_document(&w, doc, &r);
        if (vbi_jw_finish(&w, &err))
            rc = cli_error(&err);
        if (o->plot)
            cli_plot_print(&figs, stderr);
    } else {
        vbi_case c;
        const int is_fem = vbi_doc_to_case(doc, &c, NULL) == VBI_OK &&
                           (c.analysis.solver == VBI_SOLVER_FEM ? (vbi_case_free(&c), 1)
                                                                : (vbi_case_free(&c), 0));
        print_table(&r, is_fem);
        if (o->plot)
            cli_plot_print(&figs, stdout);
    }
    vbi_scan_report_free(&r);
    vbi_doc_destroy(doc);
    return rc;
}
