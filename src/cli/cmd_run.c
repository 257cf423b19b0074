/* vbi run: one simulation, a table or SPEC §5's JSON, optional CSV histories. */
#define _DEFAULT_SOURCE /* cli/heap_page.h: sbrk, madvise */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/heap_page.h"
#include "cli/plot.h"
#include "cli/shared.h"
#include "vbi/output.h"
#include "vbi/report.h"

/* A DAF for the tables: "-" where it is null (that sign's static extreme is
 * zero). */
static void daf_text(double daf, char *buf, size_t size)
{
    if (isfinite(daf))
        snprintf(buf, size, "%.4f", daf);
    else
        snprintf(buf, size, "-");
}

static void print_table(const vbi_case *c, const vbi_results *r)
{
    const vbi_bridge_params *bp = &c->bridge;
    double L = 0;
    for (int j = 0; j < bp->n_spans; j++)
        L += bp->span_length[j];
    const vbi_vehicle_params *v = &c->vehicles[0];
    /* a speed that changes: the speed at t = 0 and how it changes */
    char how[64] = "";
    if (v->n_speed_points > 0)
        snprintf(how, sizeof how, " (at t = 0; a speed profile)");
    else if (v->acceleration != 0)
        snprintf(how, sizeof how, " (at t = 0; %s at %.4g m/s^2)",
                 v->acceleration < 0 ? "braking" : "accelerating", fabs(v->acceleration));
    printf("vbi run: %s at %.4g km/h%s%s over %.4g m (%d span%s); %s",
           v->name[0] ? v->name : "vehicle", v->speed * 3.6, how,
           c->n_vehicles > 1 ? " (the first of several)" : "", L, bp->n_spans, bp->n_spans > 1 ? "s" : "",
           r->solver == VBI_SOLVER_FEM ? "fem" : "modal");
    if (r->solver == VBI_SOLVER_MODAL)
        printf(" (%d modes%s)", r->modes, r->static_correction ? ", static correction" : "");
    printf(", dt %.4g s, %ld steps\n\n", r->dt, r->steps);
    char at[40];
    snprintf(at, sizeof at, "at x = %.6g m", r->daf_point);
    printf("  %-24s %12s %12s %7s\n", at, "dynamic", "static", "DAF");
    static const char *const effect[2][2] = {{"deflection down", "deflection up"},
                                             {"moment sagging", "moment hogging"}};
    for (int e = 0; e < 2; e++)
        for (int k = 0; k < 2; k++) {
            const vbi_signed_peak *sp = e == 0 ? &r->daf.deflection[k] : &r->daf.moment[k];
            const int gov = (e == 0 ? r->daf.deflection_governing : r->daf.moment_governing) == k;
            const double scale = e == 0 ? 1e3 : 1e-3;
            char label[40], daf[16];
            snprintf(label, sizeof label, "%s (%s)%s", effect[e][k], e == 0 ? "mm" : "kN m",
                     gov ? " *" : "");
            daf_text(sp->daf, daf, sizeof daf);
            printf("  %-24s %12.*f %12.*f %7s\n", label, e == 0 ? 4 : 2, scale * sp->dynamic_max,
                   e == 0 ? 4 : 2, scale * sp->static_max, daf);
        }
    printf("  %-24s %12.2f %12.2f %7.4f\n", "support shear (kN)", 1e-3 * r->shear_support_max,
           1e-3 * r->shear_support_static_max, r->shear_daf);
    if (isfinite(r->daf.stress_bottom_max))
        printf("  %-24s %12.3f   (top %.3f, range %.3f)\n", "bottom stress (MPa)",
               1e-6 * r->daf.stress_bottom_max, 1e-6 * r->daf.stress_top_min,
               1e-6 * r->daf.stress_range);
    printf("  %-24s %12.4f m/s^2 (max over the output points)\n", "deck acceleration",
           r->acceleration_max);
    printf("  %-24s %12.4f m/s^2\n", "body acceleration", r->body_acceleration_max);
    printf("  * the governing sign (the larger static extreme): its DAF is the headline DAF\n\n");
    printf("  axle   static (kN)  max (kN)  min (kN)  lift-off steps\n");
    for (int i = 0; i < r->n_axles; i++)
        printf("  %4d %12.2f %9.2f %9.2f %15ld\n", i, 1e-3 * r->static_axle_load[i],
               1e-3 * r->contact_force_max[i], 1e-3 * r->contact_force_min[i], r->loss_steps[i]);
    if (r->n_points) {
        printf("\n  %-7s %10s %6s %10s %6s %15s %6s %15s %6s %14s\n", "x (m)", "down (mm)", "DAF",
               "up (mm)", "DAF", "sagging (kN m)", "DAF", "hogging (kN m)", "DAF",
               "accel (m/s^2)");
        for (int i = 0; i < r->n_points; i++) {
            const vbi_point_result *p = &r->points[i];
            char d[4][16];
            daf_text(p->deflection[VBI_DOWN].daf, d[0], sizeof d[0]);
            daf_text(p->deflection[VBI_UP].daf, d[1], sizeof d[1]);
            daf_text(p->moment[VBI_SAGGING].daf, d[2], sizeof d[2]);
            daf_text(p->moment[VBI_HOGGING].daf, d[3], sizeof d[3]);
            printf("  %-7.4g %10.4f %6s %10.4f %6s %15.2f %6s %15.2f %6s %14.4f\n", p->x,
                   1e3 * p->deflection[VBI_DOWN].dynamic_max, d[0],
                   1e3 * p->deflection[VBI_UP].dynamic_max, d[1],
                   1e-3 * p->moment[VBI_SAGGING].dynamic_max, d[2],
                   1e-3 * p->moment[VBI_HOGGING].dynamic_max, d[3], p->acceleration_max);
        }
    }
    if (r->has_fatigue)
        printf("\n  fatigue at x = %.6g m: damage %.4g per crossing, %.4g cycles above the "
               "cut-off\n",
               r->daf_point, r->fatigue_damage, r->fatigue_cycles);
    printf("\n  bridge frequencies (Hz):");
    for (int j = 0; j < r->n_bridge_freq && j < 6; j++)
        printf(" %.4g", r->bridge_freq_hz[j]);
    printf("\n  vehicle frequencies (Hz):");
    for (int j = 0; j < r->n_vehicle_freq && j < 8; j++)
        printf(" %.4g", r->vehicle_freq_hz[j]);
    printf("\n  time %.4g s (setup %.4g s, integration %.4g s)\n", r->time_s, r->setup_s,
           r->integration_s);
    for (int i = 0; i < r->n_warnings; i++)
        printf("  warning: %s\n", r->warnings[i]);
}

/* Histories first, summary last: summary.json appears only once everything
 * else of the run is in place, and a histories.csv left from an earlier run
 * with histories on is removed rather than left beside a new summary. */
vbi_status cli_run_write_out(const char *dir, const vbi_doc *doc, const vbi_results *r,
                             vbi_error *err)
{
    vbi_outfile f;
    vbi_status st;
    if (r->history.n_rows > 0) {
        st = vbi_outfile_open(&f, dir, "histories.csv", err);
        if (st)
            return st;
        cli_csv_provenance(f.f, doc);
        vbi_history_write_csv(f.f, &r->history);
        st = vbi_outfile_commit(&f, err);
        if (st)
            return st;
    } else {
        st = vbi_outfile_remove(dir, "histories.csv", err);
        if (st)
            return st;
    }
    st = vbi_outfile_open(&f, dir, "summary.json", err);
    if (st)
        return st;
    vbi_jw w;
    vbi_jw_init(&w, f.f);
    vbi_run_write_document(&w, doc, r);
    fputc('\n', f.f);
    return vbi_outfile_commit(&f, err);
}

int cmd_run(const cli_opts *o)
{
    cli_heap_huge_page(); /* the set-up's heap in one huge page (cli/heap_page.h) */
    vbi_error err;
    vbi_doc *doc;
    vbi_case c;
    vbi_error_clear(&err);
    if (cli_load(o, &doc, &c, &err))
        return cli_error(&err);
    cli_figs figs;
    int rc = o->plot ? cli_plot_prepare(o->out, doc, &figs) : 0;
    if (rc) {
        vbi_case_free(&c);
        vbi_doc_destroy(doc);
        return rc;
    }
    /* Histories only where something writes them: --out (unless
     * output.histories is false) and --plot, whose figures are drawn from
     * histories.csv. Filling them costs more than the rest of a modal step. */
    c.analysis.histories = o->plot || (o->out && c.analysis.histories);
    vbi_results r;
    vbi_status st = vbi_run(&c, NULL, NULL, &r, &err);
    if (st) {
        vbi_doc_qualify_error(doc, &err);
        vbi_case_free(&c);
        vbi_doc_destroy(doc);
        return cli_error(&err);
    }
    if ((o->out && cli_run_write_out(o->out, doc, &r, &err)) ||
        (o->plot && plot_run(&figs, &c, &r, &err)))
        rc = cli_error(&err);
    if (rc == 0) {
        if (o->json) {
            vbi_jw w;
            vbi_jw_init(&w, stdout);
            vbi_run_write_document(&w, doc, &r);
            if (vbi_jw_finish(&w, &err))
                rc = cli_error(&err);
            if (o->plot)
                cli_plot_print(&figs, stderr);
        } else {
            print_table(&c, &r);
            if (o->plot)
                cli_plot_print(&figs, stdout);
        }
    }
    vbi_results_free(&r);
    vbi_case_free(&c);
    vbi_doc_destroy(doc);
    return rc;
}
