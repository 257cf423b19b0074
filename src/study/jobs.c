/* The job kernel (one job -> its outputs, re-entrant) and the OpenMP
 * scheduler over many jobs (deterministic: outputs stored by job index). */
#include "vbi/study.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "common/alloc.h"

void vbi_job_init(vbi_job *job)
{
    memset(job, 0, sizeof *job);
    job->realization = -1;
    job->road = -1;
    job->speed = NAN;
}

void vbi_job_describe(const vbi_job *job, char *buf, size_t size)
{
    buf[0] = '\0';
    for (int i = 0; i < job->n_values; i++) {
        const vbi_job_value *v = &job->values[i];
        const size_t n = strlen(buf);
        if (v->is_string)
            snprintf(buf + n, size - n, "%s%s=%s", i ? ", " : "", v->path, v->string);
        else
            snprintf(buf + n, size - n, "%s%s=%.10g", i ? ", " : "", v->path, v->number);
    }
    if (isfinite(job->speed)) {
        const size_t n = strlen(buf);
        snprintf(buf + n, size - n, "%sspeed %.6g km/h", buf[0] ? ", " : "", job->speed * 3.6);
    }
    if (job->realization >= 0) {
        const size_t n = strlen(buf);
        snprintf(buf + n, size - n, "%srealization %d", buf[0] ? ", " : "", job->realization);
    }
}

vbi_status vbi_job_apply(const vbi_job *job, vbi_case *c, vbi_error *err)
{
    if (isfinite(job->speed))
        for (int v = 0; v < c->n_vehicles; v++) {
            /* a speed profile gives the speeds: a scan has nothing to set */
            if (c->vehicles[v].n_speed_points > 0)
                return vbi_error_set(err, VBI_EINVAL,
                                     "%s.speed_profile: a speed scan sets every vehicle's "
                                     "speed, and this vehicle's speeds come from its speed "
                                     "profile: remove the profile (an acceleration may stay)",
                                     c->vehicles[v].key[0] ? c->vehicles[v].key : "vehicle");
            c->vehicles[v].speed = job->speed;
        }
    if (job->realization < 0)
        return VBI_OK;
    /* Realisation i of a study: the derived seed of the README, applied to
     * the case (a derived seed may exceed the 2^53 a JSON number holds
     * exactly, so it does not go through the document). */
    c->road.seed = vbi_road_seed_for(c->road.seed, (uint64_t)job->realization);
    if (c->road_gd_random)
        return vbi_road_class_gd_random(c->road_class, c->road.seed, &c->road.gd_n0, err);
    return VBI_OK;
}

vbi_status vbi_job_run(const vbi_case_source *src, const vbi_job *job, const vbi_model *model,
                       const vbi_road *road, const char (*outputs)[VBI_OUTPUT_NAME_SIZE],
                       int n_outputs, double *out, vbi_error *err)
{
    /* The case and the results are large (vehicle and result arrays):
     * on the heap, not on the job's stack. */
    vbi_case *c = vbi_malloc(1, sizeof *c);
    vbi_results *r = vbi_malloc(1, sizeof *r);
    vbi_status st = VBI_OK;
    if (!c || !r) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory for a job");
        goto done;
    }
    st = src->make(src, job, c, err);
    if (st)
        goto done;
    c->analysis.histories = 0;
    const vbi_model *m = model && vbi_model_serves(model, c) ? model : NULL;
    st = vbi_run(c, m, road, r, err);
    if (!st) {
        for (int k = 0; k < n_outputs && !st; k++)
            st = vbi_results_value(r, outputs[k], &out[k], err);
        vbi_results_free(r);
    }
    vbi_case_free(c);
done:
    vbi_free(c);
    vbi_free(r);
    return st;
}

/* The first failure by job index wins, so the error does not depend on the
 * thread count. */
typedef struct failure {
    long job;
    vbi_error err;
} failure;

static void record_failure(failure *f, long j, const vbi_error *e)
{
    if (f->job < 0 || j < f->job) {
        f->job = j;
        f->err = *e;
    }
}

vbi_status vbi_jobs_run_one(const vbi_jobs_config *cfg, const vbi_model *model, long j,
                            double *out, vbi_error *err)
{
    const vbi_job *job = &cfg->jobs[j];
    const vbi_road *road = cfg->roads && job->road >= 0 ? cfg->roads[job->road] : NULL;
    const vbi_status s =
        vbi_job_run(cfg->source, job, model, road, cfg->outputs, cfg->n_outputs, out, err);
    if (s) {
        char what[VBI_ERROR_MSG_SIZE];
        vbi_job_describe(job, what, sizeof what);
        vbi_error_prefix(err, "job %ld (%s): ", j, what);
    }
    return s;
}

vbi_status vbi_jobs_report(const vbi_jobs_config *cfg, long j, const double *out,
                           vbi_error *err)
{
    if (!cfg->done)
        return VBI_OK;
    vbi_error e;
    vbi_error_clear(&e);
    if (cfg->done(cfg->user, j, out, &e) == 0)
        return VBI_OK;
    if (!e.code)
        vbi_error_set(&e, VBI_EIO, "the output could not be written");
    vbi_error_prefix(&e, "writing the result of job %ld failed: ", j);
    if (err)
        *err = e;
    return e.code;
}

/* A signal handler may store to the stop flag: C11 allows that only for
 * lock-free atomics (7.14.1.1). */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "atomic_int must be lock-free for the stop flag");

int vbi_jobs_stop_requested(const vbi_jobs_config *cfg)
{
    return cfg->stop && atomic_load_explicit(cfg->stop, memory_order_relaxed) != 0;
}

vbi_status vbi_jobs_finish(const vbi_jobs_config *cfg, long ran, vbi_error *err)
{
    long n = ran;
    if (cfg->skip)
        for (long j = 0; j < cfg->n_jobs; j++)
            n += cfg->skip[j] != 0;
    if (cfg->completed)
        *cfg->completed = n;
    if (n >= cfg->n_jobs)
        return VBI_OK;
    return vbi_error_set(err, VBI_INTERRUPTED, "interrupted after %ld of %ld cases", n,
                         cfg->n_jobs);
}

/* One job of the schedule: run it, store its outputs, report it (*ran
 * counts the reported ones). Returns non-zero to stop the run. Called
 * inside the parallel loop. */
static int schedule_one(const vbi_jobs_config *cfg, const vbi_model *model, long j,
                        double *results, failure *fail, long *ran)
{
    const int no = cfg->n_outputs;
    vbi_error e;
    vbi_error_clear(&e);
    double out[VBI_MAX_OUTPUTS];
    vbi_status s = vbi_jobs_run_one(cfg, model, j, out, &e);
    if (!s)
        memcpy(results + j * no, out, sizeof(double) * (size_t)no);
    int stop = 0;
#ifdef _OPENMP
#pragma omp critical(vbi_study_done)
#endif
    {
        if (!s)
            s = vbi_jobs_report(cfg, j, out, &e);
        if (s) {
            record_failure(fail, j, &e);
            stop = 1;
        } else {
            (*ran)++;
        }
    }
    return stop;
}

/* The OpenMP schedule: dynamic, one job at a time; a raised cfg->stop is
 * seen before each job starts (the loop then runs out without work). */
static vbi_status omp_schedule(const vbi_jobs_config *cfg, const vbi_model *model,
                               double *results, vbi_error *err)
{
    const long n = cfg->n_jobs;
    failure fail = {-1, {0, ""}};
    int stop = 0;
    long ran = 0;
#ifdef _OPENMP
    const int threads = cfg->threads > 0 ? cfg->threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
#endif
    for (long j = 0; j < n; j++) {
        int halt;
#ifdef _OPENMP
#pragma omp atomic read
#endif
        halt = stop;
        if (halt || (cfg->skip && cfg->skip[j]) || vbi_jobs_stop_requested(cfg))
            continue;
        if (schedule_one(cfg, model, j, results, &fail, &ran)) {
#ifdef _OPENMP
#pragma omp atomic write
#endif
            stop = 1;
        }
    }
    if (fail.job >= 0) {
        vbi_jobs_finish(cfg, ran, NULL); /* the count only */
        if (err)
            *err = fail.err;
        return fail.err.code ? fail.err.code : VBI_EINVAL;
    }
    return vbi_jobs_finish(cfg, ran, err);
}

vbi_status vbi_jobs_run(const vbi_jobs_config *cfg, double *results, vbi_error *err)
{
    return vbi_jobs_schedule(cfg, NULL, results, err);
}

vbi_status vbi_jobs_schedule(const vbi_jobs_config *cfg, const vbi_scheduler *sched,
                             double *results, vbi_error *err)
{
    const long n = cfg->n_jobs;
    const int no = cfg->n_outputs;
    if (no > VBI_MAX_OUTPUTS)
        return vbi_error_set(err, VBI_EINVAL, "jobs: at most %d outputs", VBI_MAX_OUTPUTS);
    for (long j = 0; j < n; j++)
        if (!(cfg->skip && cfg->skip[j]))
            for (int k = 0; k < no; k++)
                results[j * no + k] = NAN;
    const vbi_case *base = cfg->source->base;
    /* every output is a result of the case (an output point or axle it has)
     * before any job runs */
    for (int k = 0; k < no; k++) {
        vbi_status st = vbi_results_name_check(cfg->outputs[k], base, err);
        if (st)
            return st;
    }
    /* The base case's model serves every job whose bridge equals it. */
    vbi_model *own = NULL;
    const vbi_model *model = cfg->model;
    if (!model && base->n_vehicles > 0) {
        vbi_status st = vbi_model_for_case(base, 0, &own, err);
        if (st)
            return st;
        model = own;
    }
    const vbi_status st = sched ? sched->run(sched->ctx, cfg, model, results, err)
                                : omp_schedule(cfg, model, results, err);
    vbi_model_destroy(own);
    return st;
}
