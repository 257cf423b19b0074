/* vbi — the results of the commands as documents.
 *
 * What `vbi run|modes|scan|codes|road --json` prints is assembled here, in
 * the library, by one writer per command (vbi_*_write_document); the command
 * line calls it on stdout and the bindings (python/vbi) through
 * vbi_*_document, which writes the same document into a string. The two give
 * the same document by construction.
 *
 * Each command's computation is a report: made from a configuration, read by
 * the command line for its tables and CSV files, written as a document, and
 * freed (free accepts a zeroed report and may be called after a failed make).
 * Errors: the status and message of the underlying calls, with input
 * messages qualified by the file (or "--set") the key came from.
 *
 * The *_document functions return a NUL-terminated string in *json (JSON
 * text, one object, a newline at the end) which the caller releases with
 * vbi_document_free. They are thread-safe for distinct documents: two
 * threads may compute two cases at once.
 */
#ifndef VBI_REPORT_H
#define VBI_REPORT_H

#include <stddef.h>

#include "vbi/codes.h"
#include "vbi/config.h"
#include "vbi/error.h"
#include "vbi/output.h"
#include "vbi/road.h"
#include "vbi/solve.h"
#include "vbi/study.h"

#ifdef __cplusplus
extern "C" {
#endif

void vbi_document_free(char *json);

/* ---- vbi run ------------------------------------------------------------ */

/* The run document (SPEC §5): the results of `r`, a run of `doc`. */
void vbi_run_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_results *r);

/* Run `doc` and return its document; with `histories`, the time histories
 * are kept (as analysis.histories = true does) and returned in *history
 * (NULL otherwise), which the caller releases with vbi_history_destroy.
 * Without `histories` none are recorded, whatever output.histories says
 * (the document does not hold them). */
vbi_status vbi_run_document(const vbi_doc *doc, int histories, char **json,
                            vbi_history **history, vbi_error *err);

/* The time histories of a run, as histories.csv holds them: n_rows x n_cols,
 * row-major, column names with units ("t_s", "deflection_m", ...). */
int vbi_history_columns(const vbi_history *h);
long vbi_history_rows(const vbi_history *h);
const char *vbi_history_name(const vbi_history *h, int column);
const double *vbi_history_data(const vbi_history *h);
void vbi_history_destroy(vbi_history *h);

/* ---- vbi modes ---------------------------------------------------------- */

typedef struct vbi_modes_report {
    vbi_case c;       /* the case of the configuration                  */
    vbi_model *model; /* the bridge model and its modes (owned)         */
    int n;            /* modes reported: min(count, modes found)        */
    double *frequency_hz, *omega, *period_s, *damping_ratio; /* n each  */
    int n_closed_form; /* 0 unless uniform equal pinned spans           */
    double *closed_form_hz; /* Miles (1956) frequencies, n_closed_form  */
} vbi_modes_report;

/* The first `count` (>= 1) modes of the bridge of `doc`: frequencies,
 * periods, Rayleigh damping ratios and, for equal uniform pinned spans, the
 * closed form. A count beyond the model's DOFs is VBI_ECONFIG;
 * count 0 asks for the default, the first VBI_MODES_DEFAULT_COUNT or every
 * mode of a coarser model. `count_name` names the count in messages
 * ("--count"). */
#define VBI_MODES_DEFAULT_COUNT 10
vbi_status vbi_modes_report_make(const vbi_doc *doc, int count, const char *count_name,
                                 vbi_modes_report *out, vbi_error *err);
void vbi_modes_report_free(vbi_modes_report *r);
void vbi_modes_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_modes_report *r);
vbi_status vbi_modes_document(const vbi_doc *doc, int count, char **json, vbi_error *err);

/* ---- vbi scan ----------------------------------------------------------- */

#define VBI_SCAN_MAX_SPEEDS 10000

/* The speeds FROM, FROM + STEP, ... up to TO (a tolerance of 1e-9 steps so
 * that 20:140:1 includes 140) into out (at most `max`): how many, 0 for a bad
 * range (0 < FROM <= TO, STEP > 0, all finite), -1 for more than `max`. */
int vbi_scan_speed_list(double from, double to, double step, double *out, int max);

typedef struct vbi_scan_report {
    int n;
    double *speeds;     /* m/s, what the runs use                        */
    double *speeds_kmh; /* km/h, as the table and the document show them */
    vbi_scan_result scan;
} vbi_scan_report;

/* A scan of `doc` over the speeds from:to:step, in km/h when `kmh` (else
 * m/s), with `realizations` road profiles per speed on `threads` threads (0:
 * OpenMP's default), and n_outputs extra result names (may be 0; the first
 * is the primary output, see vbi_scan_outputs). `range_name` names the
 * range in messages ("--speeds-kmh"). Progress through `done` (may be NULL). */
vbi_status vbi_scan_report_make(const vbi_doc *doc, double from, double to, double step,
                                int kmh, const char *range_name, int realizations,
                                int threads, const char *const *outputs, int n_outputs,
                                vbi_job_done_fn done, void *user, vbi_scan_report *out,
                                vbi_error *err);
/* The same with the options of a study (threads, done, scheduler; opts NULL:
 * the defaults). */
vbi_status vbi_scan_report_run(const vbi_doc *doc, double from, double to, double step,
                               int kmh, const char *range_name, int realizations,
                               const char *const *outputs, int n_outputs,
                               const vbi_study_run_opts *opts, vbi_scan_report *out,
                               vbi_error *err);
void vbi_scan_report_free(vbi_scan_report *r);
void vbi_scan_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_scan_report *r);
vbi_status vbi_scan_document(const vbi_doc *doc, double from, double to, double step, int kmh,
                             int realizations, int threads, char **json, vbi_error *err);

/* ---- vbi codes ---------------------------------------------------------- */

typedef struct vbi_codes_report {
    vbi_case c;
    int realizations;      /* road profiles run (1: one sample)           */
    /* Per realisation the compared DAF is the larger of the deflection and
     * moment DAF at the DAF point (each the governing sign's); statistics
     * over the realisations: n, mean, sample std, P95 (vbi_summary:
     * Hyndman & Fan 1996 definition 7). */
    vbi_summary statistics;
    double daf;            /* compared: the P95 (the value itself for one) */
    double deflection_daf, moment_daf; /* the P95 of each (the values for one) */
    vbi_codes_input in;
    vbi_codes_result codes;
} vbi_codes_report;

/* The case of `doc` on `realizations` road profiles (>= 1; realisation 0 is
 * the configured road, the others' seeds derived from road.seed as in
 * studies), run in parallel on `threads` (0: OpenMP's default), the design
 * codes against the P95 of the compared DAF (of one run: its value). */
vbi_status vbi_codes_report_make_n(const vbi_doc *doc, int realizations, int threads,
                                   vbi_codes_report *out, vbi_error *err);
/* One realisation. */
vbi_status vbi_codes_report_make(const vbi_doc *doc, vbi_codes_report *out, vbi_error *err);
void vbi_codes_report_free(vbi_codes_report *r);
void vbi_codes_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_codes_report *r);
vbi_status vbi_codes_document(const vbi_doc *doc, char **json, vbi_error *err);
/* The document of `vbi codes --realizations N --threads T --json`: the codes
 * against the P95 of `realizations` road profiles (vbi_codes_report_make_n). */
vbi_status vbi_codes_document_n(const vbi_doc *doc, int realizations, int threads, char **json,
                                vbi_error *err);

/* ---- vbi road ----------------------------------------------------------- */

typedef struct vbi_road_report {
    vbi_case c;
    vbi_road *road;        /* the profile a run drives over (owned)         */
    const double *z;       /* its samples: n, from x_from at spacing dx     */
    size_t n;
    double x_from, dx;
    int rough;             /* an ISO 8608 random profile                    */
    double rms;            /* m, of the road without features and filter    */
    double rms_as_driven;  /* m, of the profile as driven                   */
    int stats_differ;      /* rms and rms_as_driven are of different profiles */
    double rms_target;     /* m, from the ISO spectrum over the band (rough) */
    double gd_estimate;    /* m^3, fitted to the Welch estimate; NaN if none */
    char class_used, class_estimate; /* ISO class letters, '-' for none     */
    size_t segment;        /* Welch segment length (samples)                */
    size_t n_psd;          /* bins of freq and psd (0: too short)           */
    double *freq, *psd;    /* cycles/m, m^3                                 */
    double n_low;          /* cycles/m below which the window leaks         */
    vbi_road *road_stats;  /* the profile of the statistics, when it differs */
} vbi_road_report;

vbi_status vbi_road_report_make(const vbi_doc *doc, vbi_road_report *out, vbi_error *err);
void vbi_road_report_free(vbi_road_report *r);
/* The ISO 8608 target at bin i of the report (0 outside the band or for a
 * profile that is not ISO random). */
double vbi_road_report_target(const vbi_road_report *r, size_t i);
void vbi_road_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_road_report *r);
vbi_status vbi_road_document(const vbi_doc *doc, char **json, vbi_error *err);

/* ---- vbi study and vbi sobol -------------------------------------------- */

/* The documents of a study and a Sobol analysis of `doc` (its "study" or
 * "sobol" block, vbi_study_run, vbi_sobol_run). */
void vbi_study_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_study_params *sp,
                              const vbi_study_result *sr);
void vbi_sobol_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_sobol_params *sp,
                              const vbi_sobol_result *so);
/* Every run of the study (analysis) on `threads` threads (0: OpenMP's
 * default), without a log to resume from: the document of vbi study (sobol)
 * --json. */
vbi_status vbi_study_document(const vbi_doc *doc, int threads, char **json, vbi_error *err);
vbi_status vbi_sobol_document(const vbi_doc *doc, int threads, char **json, vbi_error *err);

#ifdef __cplusplus
}
#endif

#endif
