/* vbi — many runs of one case: scans, parametric studies and Sobol analyses
 * (module study: src/study/).
 *
 * A job is the base case with a few values overridden by path (as --set
 * does), optionally a road realisation and a speed. The layers:
 *   - the case source (vbi_case_source) turns a job into its case; the
 *     configuration layer supplies it (vbi_doc_case_source in vbi/config.h),
 *     so this module never sees a document;
 *   - the job kernel (vbi_job_run) is re-entrant: one job -> its outputs;
 *   - the scheduler runs the kernel over jobs: vbi_jobs_run with OpenMP,
 *     or any other behind vbi_scheduler (vbi-mpi's spreads jobs over MPI
 *     ranks, src/mpi/); each job is computed independently and
 *     deterministically and its outputs stored by index, so results are
 *     bit-identical for any thread or process count and completion order;
 *   - vbi_scan, vbi_study_run and vbi_sobol_run build the jobs of a command,
 *     run them and reduce the outputs to their summaries.
 * Jobs whose bridge equals the base case's share one eigensolution; a caller
 * may also hand in the road profile of each job. Resuming is the caller's: it
 * passes the jobs already done (skip[] and their outputs) and is told each
 * finished job through `done` (vbi/joblog.h keeps such a log on disk).
 */
#ifndef VBI_STUDY_H
#define VBI_STUDY_H

#include <stdatomic.h>
#include <stdint.h>

#include "vbi/case.h"
#include "vbi/resonance.h"
#include "vbi/road.h"
#include "vbi/sobol.h"
#include "vbi/solve.h"
#include "vbi/stats.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VBI_PATH_SIZE 192 /* a configuration key path */

/* The "study" block (SPEC §4 Studies), as vbi_doc_study reads it. */
#define VBI_STUDY_MAX_RUNS 10000000L
#define VBI_STUDY_MAX_AXES 8
#define VBI_STUDY_MAX_VALUES 1024
#define VBI_MAX_OUTPUTS 16
#define VBI_OUTPUT_NAME_SIZE 128 /* longer than every result name (the longest path is under 64) */

typedef struct vbi_study_axis {
    char path[VBI_PATH_SIZE];
    int n;
    int is_string;
    double *numbers;   /* n values (owned)           */
    char (*strings)[64];/* n values (owned)          */
} vbi_study_axis;

typedef struct vbi_study_params {
    int n_axes;
    vbi_study_axis axes[VBI_STUDY_MAX_AXES];
    int realizations;
    int n_outputs;
    char outputs[VBI_MAX_OUTPUTS][VBI_OUTPUT_NAME_SIZE];
} vbi_study_params;

typedef struct vbi_sobol_param {
    char path[VBI_PATH_SIZE];
    vbi_dist dist;
    double min, max;
} vbi_sobol_param;

typedef struct vbi_sobol_params {
    int n_params;
    vbi_sobol_param params[VBI_SOBOL_MAX_PARAMS];
    long base_samples;
    uint64_t seed;
    int bootstrap;
    int n_outputs;
    char outputs[VBI_MAX_OUTPUTS][VBI_OUTPUT_NAME_SIZE];
} vbi_sobol_params;

void vbi_study_params_free(vbi_study_params *s);

#define VBI_JOB_MAX_VALUES (VBI_STUDY_MAX_AXES + VBI_SOBOL_MAX_PARAMS)

typedef struct vbi_job_value {
    char path[VBI_PATH_SIZE];
    int is_string;
    double number;
    char string[64];
} vbi_job_value;

typedef struct vbi_job {
    int n_values;
    vbi_job_value values[VBI_JOB_MAX_VALUES];
    int realization; /* road.seed := vbi_road_seed_for(road.seed, realization); < 0: as is */
    int road;        /* index into the caller's roads[], or -1: generate */
    double speed;    /* m/s for every vehicle (a scan); NaN: as configured */
} vbi_job;

/* A job with no values, realisation -1, road -1, speed NaN. */
void vbi_job_init(vbi_job *job);

/* How a job becomes its case: make(src, job, c, err) fills *c (the caller
 * frees it with vbi_case_free) with the job's values applied, validated;
 * base is the validated base case, ctx the maker's own. make must be safe
 * to call from several threads at once. */
typedef struct vbi_case_source {
    vbi_status (*make)(const struct vbi_case_source *src, const vbi_job *job, vbi_case *c,
                       vbi_error *err);
    const void *ctx;
    const vbi_case *base;
} vbi_case_source;

/* Apply a job's speed and realisation to its case: every vehicle at
 * job->speed (when finite); road.seed derived for the realisation (and
 * Gd(n0) drawn again when the class draws it). For case sources. */
vbi_status vbi_job_apply(const vbi_job *job, vbi_case *c, vbi_error *err);

/* "PATH=VALUE, ..., speed S km/h, realization R" of a job, for messages. */
void vbi_job_describe(const vbi_job *job, char *buf, size_t size);

/* The job kernel: build the job's case, run it (histories off) on `model`
 * when it serves the case (NULL: built here) and `road` (NULL: generated),
 * and read outputs[0..n_outputs) by name into out. Re-entrant. */
vbi_status vbi_job_run(const vbi_case_source *src, const vbi_job *job, const vbi_model *model,
                       const vbi_road *road, const char (*outputs)[VBI_OUTPUT_NAME_SIZE],
                       int n_outputs, double *out, vbi_error *err);

/* Called once per finished job, serialised (never concurrently), in
 * completion order: job index, its outputs. Returning non-zero stops the
 * run; the callback then describes its failure in *err (e.g. the file and
 * the system's error) and the run returns that error. */
typedef int (*vbi_job_done_fn)(void *user, long job, const double *outputs, vbi_error *err);

typedef struct vbi_jobs_config {
    const vbi_case_source *source;
    const vbi_job *jobs;
    long n_jobs;
    const char (*outputs)[VBI_OUTPUT_NAME_SIZE];
    int n_outputs;
    const unsigned char *skip;        /* jobs already done (resume); NULL: none */
    const vbi_road *const *roads;     /* shared profiles (scan); NULL: none     */
    const vbi_model *model;           /* shared model of the base bridge; NULL: built here */
    int threads;                      /* 0: OpenMP's default                    */
    vbi_job_done_fn done;
    void *user;
    /* Cancellation, checked at each job boundary: once *stop is non-zero no
     * job starts, the running ones finish (and are reported) and the run
     * returns VBI_INTERRUPTED "interrupted after n of N cases" unless every
     * job was already done. A signal handler of the caller may set it (the
     * library installs none: an atomic_int is lock-free on every target vbi
     * builds for, which C11 7.14.1.1 requires of an object a handler
     * stores to, and it may be read from every thread without a data race).
     * NULL: never stops. */
    const atomic_int *stop;
    /* NULL, or set once the jobs have run (whatever the status) to the jobs
     * whose outputs are in results: those skipped plus those run and
     * reported; on VBI_INTERRUPTED, the n of the message. */
    long *completed;
} vbi_jobs_config;

/* The OpenMP scheduler: run every job not skipped; results[job * n_outputs
 * + k] gets output k (skipped jobs' entries are left as they are). On
 * failure the first failing job's error (by index) is returned, with
 * "job N (PATH=VALUE, ...):" in front of its message; a failure outranks an
 * interruption (cfg->stop). */
vbi_status vbi_jobs_run(const vbi_jobs_config *cfg, double *results, vbi_error *err);

/* A scheduler behind the job kernel. run() runs every job of cfg that is not
 * skipped, each through vbi_jobs_run_one (model: the shared model, or NULL),
 * reports each finished job through vbi_jobs_report (serialised), and
 * returns with results[job * n_outputs + k] filled for every job not
 * skipped in the calling process, or with the failing job's error. */
typedef struct vbi_scheduler {
    vbi_status (*run)(void *ctx, const vbi_jobs_config *cfg, const vbi_model *model,
                      double *results, vbi_error *err);
    void *ctx;
} vbi_scheduler;

/* vbi_jobs_run with `sched` in place of OpenMP (NULL: vbi_jobs_run). The
 * shared model is made here (when cfg->model is NULL), once per process. */
vbi_status vbi_jobs_schedule(const vbi_jobs_config *cfg, const vbi_scheduler *sched,
                             double *results, vbi_error *err);

/* Job j of cfg through the kernel (its road from cfg->roads): outputs into
 * out[0..n_outputs); on failure err has "job J (PATH=VALUE, ...): " in front.
 * Re-entrant. */
vbi_status vbi_jobs_run_one(const vbi_jobs_config *cfg, const vbi_model *model, long j,
                            double *out, vbi_error *err);

/* Tell cfg->done (if any) that job j finished with `out`; on its failure err
 * has "writing the result of job J failed: " in front. Not re-entrant: a
 * scheduler calls it from one thread at a time. */
vbi_status vbi_jobs_report(const vbi_jobs_config *cfg, long j, const double *out,
                           vbi_error *err);

/* Whether cfg->stop is raised (a scheduler asks before handing out a job). */
int vbi_jobs_stop_requested(const vbi_jobs_config *cfg);

/* How a scheduler ends a run once it has stopped handing out jobs, with
 * `ran` jobs run and reported here (the skipped ones are added): stores the
 * count in cfg->completed and returns VBI_OK when every job is done, else
 * VBI_INTERRUPTED with "interrupted after n of N cases" in err. */
vbi_status vbi_jobs_finish(const vbi_jobs_config *cfg, long ran, vbi_error *err);

/* What the study and Sobol drivers need from their caller beyond the case. */
typedef struct vbi_study_run_opts {
    int threads;                /* 0: OpenMP's default                         */
    const unsigned char *skip;  /* jobs already done, or NULL                  */
    const double *done_results; /* their outputs (n_jobs x n_outputs), or NULL */
    vbi_job_done_fn done;       /* each finished job (a log, progress); or NULL */
    void *user;
    const vbi_scheduler *scheduler; /* NULL: OpenMP (vbi_jobs_run)             */
    const atomic_int *stop;     /* cancellation, as vbi_jobs_config.stop        */
    long *completed;            /* as vbi_jobs_config.completed (may be NULL)   */
} vbi_study_run_opts;
/* On VBI_INTERRUPTED the drivers below return no result (it is freed, as on
 * any error): the finished jobs are those the caller was told of through
 * `done`, *completed of them in all. */

/* ---- parametric studies ---------------------------------------------------- */

/* The jobs of a study: job = cell * realizations + realisation, the first
 * axis varying slowest. *jobs is the caller's (vbi_free... free()). */
vbi_status vbi_study_jobs(const vbi_study_params *sp, vbi_job **jobs, long *n_jobs,
                          long *n_cells, vbi_error *err);

typedef struct vbi_study_result {
    long n_cells, n_jobs;
    int realizations, n_outputs;
    vbi_job *jobs;        /* n_jobs; a cell's values are those of its first job  */
    double *results;      /* n_jobs x n_outputs                                */
    vbi_summary *summary; /* n_cells x n_outputs, over the finite realisations */
    long resumed;         /* jobs taken from opts->skip                        */
    double time_s;
} vbi_study_result;

/* Run the grid x realisations of `sp` on the source's case and summarise
 * each cell and output (n, mean, std, min, max, P95 of the finite values;
 * NaN with n = 0 when none is finite). */
vbi_status vbi_study_run(const vbi_case_source *src, const vbi_study_params *sp,
                         const vbi_study_run_opts *opts, vbi_study_result *out, vbi_error *err);
void vbi_study_result_free(vbi_study_result *r);

/* ---- Sobol analyses ------------------------------------------------------------ */

/* The jobs of a Sobol analysis: N (k + 2) points of the Saltelli design
 * (vbi_sobol_design), each parameter mapped by its distribution. */
vbi_status vbi_sobol_jobs(const vbi_sobol_params *sp, vbi_job **jobs, long *n_jobs,
                          vbi_error *err);

typedef struct vbi_sobol_result {
    long n_jobs;
    int n_params, n_outputs;
    double *results;            /* n_jobs x n_outputs                  */
    vbi_sobol_indices *indices; /* n_outputs                           */
    long resumed;
    double time_s;
} vbi_sobol_result;

/* Run the design and compute the first- and total-order indices of every
 * output. VBI_ECONFIG "sobol.outputs.Q: ..." when an output is not defined
 * (NaN) for some run. */
vbi_status vbi_sobol_run(const vbi_case_source *src, const vbi_sobol_params *sp,
                         const vbi_study_run_opts *opts, vbi_sobol_result *out, vbi_error *err);
void vbi_sobol_result_free(vbi_sobol_result *r);

/* ---- speed scans ---------------------------------------------------------- */

#define VBI_SCAN_OUTPUTS 9
/* Per speed and output: mean, sample standard deviation and P95 over the
 * realisations (with one realisation: the value, 0, the value). Outputs, in
 * order: deflection.daf, moment.daf, shear.daf, deflection.dynamic_max,
 * moment.dynamic_max, shear.support_max, acceleration_max,
 * contact.force_max, resonance_risk. */
extern const char *const vbi_scan_output_names[VBI_SCAN_OUTPUTS];

/* A local maximum of the primary output's mean curve that stands out: its
 * prominence (its height above the higher of the two lowest points that
 * separate it from higher ground, or from the ends of the scan: the
 * topographic prominence) is at least VBI_PEAK_PROMINENCE of the curve's
 * range (max - min), so that road-roughness ripples are not peaks. */
#define VBI_PEAK_PROMINENCE 0.1
/* A critical speed explains a peak at v when |v - v_c| <= VBI_PEAK_TOLERANCE
 * v_c or at most one speed step. v_c = f_j d / i is the steady-state
 * condition of an endless train of loads d apart (Yang, Yau & Wu 2004,
 * §2.5); a single vehicle crosses in a few periods of the mode, and the
 * peak its resonance makes is broad and displaced from v_c by the
 * crossing's own timing (the free vibration left by each axle): 10 % keeps
 * what lies within the width of such a peak and lets the rest stand
 * unexplained. (On the seed case, smooth road, the DAF curve has a trough at
 * 48 km/h between shallow peaks at 44 and 54 km/h: f1 d = 47.7 km/h sits in
 * the trough, and the prominent peaks at 54, 70 and 140 km/h are 13 % and
 * more away from it, so they stay unexplained.) */
#define VBI_PEAK_TOLERANCE 0.1

typedef struct vbi_scan_peak {
    int index;          /* speed index                                    */
    double speed;       /* m/s                                            */
    double value;       /* the primary output's mean there                */
    int explained;      /* a relevant critical speed within the tolerance */
    vbi_critical_speed critical; /* the most relevant such, when explained */
} vbi_scan_peak;

typedef struct vbi_scan_result {
    int n_speeds, realizations;
    double *speeds;   /* m/s, n_speeds                                  */
    int n_outputs;    /* VBI_SCAN_OUTPUTS, then the caller's extra ones  */
    char (*output_names)[VBI_OUTPUT_NAME_SIZE]; /* n_outputs             */
    double *stats;    /* n_speeds x n_outputs x 3 (mean, std, p95)       */
    /* The primary output: the first extra one, else deflection.daf unless
     * it is null at every speed (a DAF point on a support), else
     * moment.daf. Peaks, worst and relevance are about it, at its point
     * (points.N... : output point N; else the DAF point) and through its
     * effect (moment and stress names: the modes' curvature; others: their
     * shape). */
    int primary;
    double primary_x; /* m                                              */
    int primary_moment;
    int worst_index;  /* speed index of the primary's largest mean, -1 none */
    int *peak;        /* n_speeds: 1 at a peak                           */
    int n_peaks;
    vbi_scan_peak *peaks; /* by value, largest first                     */
    int n_critical;
    /* the relevant critical speeds within the scanned range, by relevance */
    vbi_critical_speed critical[512];
    long resumed;     /* jobs taken from opts->skip                      */
    double time_s;
} vbi_scan_result;

/* The jobs of a scan: job = speed index * realizations + realisation, at
 * speeds[s] (m/s) on road realisation i (roads[i] of the run). jobs has
 * n_speeds * realizations entries. */
void vbi_scan_jobs(const double *speeds, int n_speeds, int realizations, vbi_job *jobs);

/* One run per speed (m/s, ascending) and realisation, sharing one
 * eigensolution and one road per realisation (covering the path at every
 * speed); the vehicles all drive at the scanned speed. Critical speeds are
 * those of the modes up to the "auto" cut-off, every axle spacing and
 * harmonics 1..3 relevant at the primary output's point
 * (vbi_critical_speeds_relevant). Progress: `done` as in vbi_jobs_config
 * (may be NULL). */
vbi_status vbi_scan(const vbi_case_source *src, const double *speeds, int n_speeds,
                    int realizations, int threads, vbi_job_done_fn done, void *user,
                    vbi_scan_result *out, vbi_error *err);
/* The same with extra outputs (result names, vbi/results.h), reported after
 * the standard ones; the first is the primary. VBI_ECONFIG naming
 * `outputs_name` (e.g. "--output") for a name that is no result of the case. */
vbi_status vbi_scan_outputs(const vbi_case_source *src, const double *speeds, int n_speeds,
                            int realizations, int threads, const char *const *outputs,
                            int n_extra, const char *outputs_name, vbi_job_done_fn done,
                            void *user, vbi_scan_result *out, vbi_error *err);
/* vbi_scan_outputs with the options of a study (threads, jobs already done
 * and their outputs, done, scheduler); job = speed index * realizations +
 * realisation. opts NULL: the defaults. */
vbi_status vbi_scan_run(const vbi_case_source *src, const double *speeds, int n_speeds,
                        int realizations, const char *const *outputs, int n_extra,
                        const char *outputs_name, const vbi_study_run_opts *opts,
                        vbi_scan_result *out, vbi_error *err);
void vbi_scan_result_free(vbi_scan_result *r);

#ifdef __cplusplus
}
#endif

#endif
