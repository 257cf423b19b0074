/* Per-job set-up of a study: the time to turn a job (a few values by path
 * and a realisation) into its validated case, by the case source
 * (vbi_doc_case_source: a copy of the base case and vbi_case_apply) and by
 * the document route every job took before issue 10 point 4 (clone the
 * document, set the values, validate the whole case again, under one
 * process-wide mutex), reproduced here as the reference. On the seed case,
 * with the jobs of a Sobol analysis of SPEC §4 (5 values) and of a grid cell
 * (speed and class, one realisation); thread CPU time per job (median of 5
 * rounds of N jobs) and wall time for the same jobs on 2 threads.
 *
 *   bench_job_setup [N]      (default 2000 jobs per round) */
#include <math.h>
#include <pthread.h>

#include "bench.h"
#include "vbi/study.h"

#ifdef _OPENMP
#include <omp.h>
#endif

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static pthread_mutex_t doc_lock = PTHREAD_MUTEX_INITIALIZER;

/* The document route (src/io/study_source.c before this change). */
static vbi_status doc_make(const vbi_case_source *src, const vbi_job *job, vbi_case *c,
                           vbi_error *err)
{
    pthread_mutex_lock(&doc_lock);
    vbi_doc *d = NULL;
    vbi_status st = vbi_doc_clone(src->ctx, &d, err);
    for (int i = 0; i < job->n_values && !st; i++) {
        const vbi_job_value *v = &job->values[i];
        st = v->is_string ? vbi_doc_set_string(d, v->path, v->string, err)
                          : vbi_doc_set_number(d, v->path, v->number, err);
    }
    if (!st)
        st = vbi_doc_case_only(d, c, err);
    vbi_doc_destroy(d);
    pthread_mutex_unlock(&doc_lock);
    if (!st && (st = vbi_job_apply(job, c, err)))
        vbi_case_free(c);
    return st;
}

static void die(const vbi_error *e)
{
    fprintf(stderr, "bench_job_setup: %s\n", e->msg);
    exit(1);
}

static void set_num(vbi_job_value *v, const char *path, double x)
{
    snprintf(v->path, sizeof v->path, "%s", path);
    v->is_string = 0;
    v->number = x;
}

/* Job j of the Sobol kind (5 values spread over their ranges) or of the
 * grid kind (speed, class, realisation). */
static void make_job(int sobol, long j, vbi_job *job)
{
    vbi_job_init(job);
    const double u = (double)(j % 97) / 96.0;
    if (sobol) {
        job->n_values = 5;
        set_num(&job->values[0], "analysis.speed_kmh", 20 + 120 * u);
        set_num(&job->values[1], "vehicle.axle_load_kN", 80 + 240 * (1 - u));
        set_num(&job->values[2], "road.Gd_n0", 1.6e-5 * pow(16, u));
        set_num(&job->values[3], "bridge.EI", 4.24e10 + 2.12e10 * u);
        set_num(&job->values[4], "bridge.damping.ratio", 0.01 + 0.03 * u);
    } else {
        static const char *const classes[] = {"A", "B", "C"};
        job->n_values = 2;
        set_num(&job->values[0], "analysis.speed_kmh", 20 + 20 * (double)(j % 7));
        job->values[1].is_string = 1;
        snprintf(job->values[1].path, sizeof job->values[1].path, "road.class");
        snprintf(job->values[1].string, sizeof job->values[1].string, "%s",
                 classes[(j / 7) % 3]);
        job->realization = (int)(j % 20);
    }
}

/* Median thread CPU time per job (s) over 5 rounds of n jobs, one thread;
 * each job's case on the heap, made and freed as vbi_job_run does. */
static double per_job(const vbi_case_source *src, const vbi_job *jobs, long n)
{
    double t[5];
    vbi_error e;
    for (int r = 0; r < 5; r++) {
        const double t0 = cpu_now();
        for (long j = 0; j < n; j++) {
            vbi_case *c = malloc(sizeof *c);
            if (!c || src->make(src, &jobs[j], c, &e))
                die(&e);
            vbi_case_free(c);
            free(c);
        }
        t[r] = (cpu_now() - t0) / (double)n;
    }
    return bench_median(t, 5);
}

/* Wall time (s) for n jobs' cases on `threads` threads. */
static double wall(const vbi_case_source *src, const vbi_job *jobs, long n, int threads)
{
    int failed = 0;
    const double t0 = bench_now();
#ifdef _OPENMP
#pragma omp parallel num_threads(threads)
#endif
    {
        vbi_error e;
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 16)
#endif
        for (long j = 0; j < n; j++) {
            vbi_case *c = malloc(sizeof *c);
            if (!c || src->make(src, &jobs[j], c, &e)) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
                failed = 1;
                free(c);
                continue;
            }
            vbi_case_free(c);
            free(c);
        }
    }
    (void)threads;
    if (failed) {
        fprintf(stderr, "bench_job_setup: a job failed\n");
        exit(1);
    }
    return bench_now() - t0;
}

int main(int argc, char **argv)
{
    const long n = argc > 1 ? atol(argv[1]) : 2000;
    if (n < 1)
        return 1;
    openblas_set_num_threads(1);
    vbi_doc *doc = bench_doc(NULL);
    vbi_case *base = malloc(sizeof *base);
    vbi_job *jobs = malloc(sizeof *jobs * (size_t)n);
    vbi_error e;
    if (!base || !jobs)
        return 1;
    vbi_case_source src;
    if (vbi_doc_case_source(doc, base, &src, &e))
        die(&e);
    const vbi_case_source ref = {doc_make, doc, base};
    printf("per-job set-up, seed case, %ld jobs per round (thread CPU, median of 5 rounds)\n", n);
    for (int sobol = 1; sobol >= 0; sobol--) {
        for (long j = 0; j < n; j++)
            make_job(sobol, j, &jobs[j]);
        const double td = per_job(&ref, jobs, n), ta = per_job(&src, jobs, n);
        const double wd = wall(&ref, jobs, n, 2), wa = wall(&src, jobs, n, 2);
        printf("  %-28s document route %8.2f us   apply step %8.2f us   %6.1fx\n",
               sobol ? "Sobol job (5 values)" : "grid job (2 values, real.)", 1e6 * td,
               1e6 * ta, td / ta);
        printf("  %-28s 2 threads, wall: document route %.3f s, apply step %.3f s\n", "", wd,
               wa);
    }
    vbi_case_free(base);
    free(base);
    free(jobs);
    vbi_doc_destroy(doc);
    return 0;
}
