/* The MPI scheduler of vbi-mpi (see mpi_scheduler.h).
 *
 * Why rank 0 is a master and not a shared counter: every job's outputs must
 * reach rank 0 anyway (it alone writes the log, in job order), so one
 * message per job carries both the outputs of the job just finished and the
 * request for the next; the reply is the next job's index. A shared counter
 * (MPI_Fetch_and_op on a window) would add a second round trip per job, and
 * with passive-target RMA many MPI transports only make progress when the
 * target calls into MPI, which a computing rank 0 does not. The master is
 * rank 0's main thread (the only thread of rank 0 that calls MPI, so
 * MPI_THREAD_FUNNELED is enough there); rank 0's other threads compute, as
 * every thread of the other ranks does, so two ranks on two cores keep both
 * cores busy. The master polls (MPI_Iprobe, then a 100 us sleep when idle):
 * a blocking receive in Open MPI spins and would take a core from the jobs.
 *
 * Same bytes as vbi --threads 1: jobs are handed out in index order and each
 * job is deterministic wherever it runs; rank 0 reports a job (its log row)
 * only once every job before it is reported, so the log is always a prefix
 * of the one-thread log, a killed run resumes from it, and after a failure
 * the jobs before the first failing one are all run and logged, as with one
 * thread, and the error is that job's. */
#include "mpi/mpi_scheduler.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <omp.h>

#define TAG_RESULT 1501 /* worker -> master: result_msg                     */
#define TAG_JOB 1502    /* master -> worker: long, the next job (-1: stop)  */
#define JOB_NONE -1     /* result_msg.job of a thread's first request       */
#define JOB_BYE -2      /* result_msg.job: every thread of this rank stopped */

/* A worker thread's message: the job it finished with its outputs or its
 * error, and the request for the next. Sent as bytes: the ranks of one run
 * are one build on one kind of machine. */
typedef struct result_msg {
    long job;
    int code;
    int stop; /* the sender's stop flag (vbi_jobs_config.stop): a signal it got */
    double out[VBI_MAX_OUTPUTS];
    char msg[VBI_ERROR_MSG_SIZE];
} result_msg;

void vbi_mpi_init(vbi_mpi *m, MPI_Comm comm, int thread_level)
{
    memset(m, 0, sizeof *m);
    m->comm = comm;
    m->thread_level = thread_level;
    MPI_Comm_rank(comm, &m->rank);
    MPI_Comm_size(comm, &m->size);
}

/* ---- the gate: where ranks meet before a schedule and at the end -------- */

typedef struct gate {
    int all_entering, all_leaving;
    int reporter;    /* lowest leaving rank with a failure, or -1      */
    int leaver;      /* lowest leaving rank, or -1                     */
    int same_jobs;   /* every entering rank has the same jobs           */
    vbi_error err;   /* the reporter's error (when some enter, some leave) */
} gate;

/* Every rank says whether it enters a schedule (of n_jobs jobs) or leaves
 * (its command over, with status `code`). When some enter while others
 * leave, the lowest failed leaver's error goes to every rank. All ranks
 * take the same branches, decided on the same reduced numbers. */
static void gate_round(const vbi_mpi *m, int entering, int code, long n_jobs,
                       const vbi_error *my_err, gate *g)
{
    const long big = m->size;
    long w[6] = {entering, -entering, !entering && code ? m->rank : big,
                 entering ? big : m->rank, entering ? n_jobs : LONG_MAX,
                 entering ? -n_jobs : LONG_MAX};
    long r[6];
    MPI_Allreduce(w, r, 6, MPI_LONG, MPI_MIN, m->comm);
    memset(g, 0, sizeof *g);
    g->all_entering = r[0] == 1;
    g->all_leaving = -r[1] == 0;
    g->reporter = r[2] < big ? (int)r[2] : -1;
    g->leaver = r[3] < big ? (int)r[3] : -1;
    g->same_jobs = r[4] == LONG_MAX || r[4] == -r[5];
    if (g->all_entering || g->all_leaving || g->reporter < 0)
        return;
    if (m->rank == g->reporter) {
        if (my_err && my_err->code)
            g->err = *my_err;
        else
            vbi_error_set(&g->err, (vbi_status)code, "%s", vbi_status_name((vbi_status)code));
    }
    MPI_Bcast(&g->err, (int)sizeof g->err, MPI_BYTE, g->reporter, m->comm);
}

/* The error of an entering rank that meets a leaving one at the gate. */
static vbi_status gate_error(const gate *g, vbi_error *err)
{
    if (g->reporter < 0)
        return vbi_error_set(err, VBI_EINVAL,
                             "rank %d finished its command while the others were starting "
                             "a run (an internal error of vbi-mpi)",
                             g->leaver);
    if (err) {
        *err = g->err;
        if (g->reporter > 0)
            vbi_error_prefix(err, "rank %d: ", g->reporter);
    }
    return g->err.code ? g->err.code : VBI_EINVAL;
}

int vbi_mpi_leave(vbi_mpi *m, int rc, const vbi_error *err, vbi_error *report)
{
    vbi_error_clear(report);
    const int code = rc == 0 ? 0 : err && err->code ? (int)err->code : (int)VBI_EINVAL;
    /* Meet the ranks still entering a schedule until every rank leaves. */
    for (;;) {
        gate g;
        gate_round(m, 0, code, 0, err, &g);
        if (g.all_leaving)
            break;
    }
    /* One exit status for all: rank 0's when it failed (it printed why),
     * else the worst; a failure on another rank alone is printed by rank 0. */
    int r0 = rc, worst = 0;
    MPI_Bcast(&r0, 1, MPI_INT, 0, m->comm);
    MPI_Allreduce(&rc, &worst, 1, MPI_INT, MPI_MAX, m->comm);
    if (r0 != 0)
        return r0;
    if (worst == 0)
        return 0;
    int cand = rc ? m->rank : m->size, first = m->size;
    MPI_Allreduce(&cand, &first, 1, MPI_INT, MPI_MIN, m->comm);
    vbi_error e;
    vbi_error_clear(&e);
    if (m->rank == first && err)
        e = *err;
    MPI_Bcast(&e, (int)sizeof e, MPI_BYTE, first, m->comm);
    if (m->rank == 0) {
        *report = e;
        if (!report->code)
            report->code = VBI_EINVAL;
        vbi_error_prefix(report, "rank %d: ", first);
    }
    return worst;
}

/* ---- rank 0: the master and its compute threads ------------------------- */

typedef struct master {
    const vbi_jobs_config *cfg;
    const vbi_model *model;
    double *results;
    unsigned char *done; /* the job's outputs are in results */
    long next;           /* the next job to hand out          */
    int stop;            /* hand out no more                  */
    int computing;       /* rank 0's compute threads still at work */
    int report_failed;   /* the log could not be written: report no more */
    long reported;       /* jobs run and reported (not the skipped ones) */
    long fail_job;       /* the lowest failed job, or -1      */
    vbi_error fail_err;
    omp_lock_t lock;
} master;

/* The next job not skipped, or -1. */
static long take_next(master *ms)
{
    const vbi_jobs_config *cfg = ms->cfg;
    long j = -1;
    omp_set_lock(&ms->lock);
    /* rank 0's own stop flag: hand out no more jobs (the running ones finish) */
    if (vbi_jobs_stop_requested(cfg))
        ms->stop = 1;
    if (!ms->stop) {
        while (ms->next < cfg->n_jobs && cfg->skip && cfg->skip[ms->next])
            ms->next++;
        if (ms->next < cfg->n_jobs)
            j = ms->next++;
    }
    omp_unset_lock(&ms->lock);
    return j;
}

/* Called with the lock held: the lowest failing job wins. */
static void record_failure(master *ms, long j, const vbi_error *e)
{
    if (ms->fail_job < 0 || j < ms->fail_job) {
        ms->fail_job = j;
        ms->fail_err = *e;
    }
    ms->stop = 1;
}

static void finish_job(master *ms, long j, vbi_status code, const double *out,
                       const vbi_error *e)
{
    const int no = ms->cfg->n_outputs;
    omp_set_lock(&ms->lock);
    if (code == VBI_OK) {
        memcpy(ms->results + j * no, out, sizeof(double) * (size_t)no);
        ms->done[j] = 1;
    } else {
        record_failure(ms, j, e);
    }
    omp_unset_lock(&ms->lock);
}

/* Run job j here. */
static void compute(master *ms, long j)
{
    double out[VBI_MAX_OUTPUTS];
    vbi_error e;
    vbi_error_clear(&e);
    const vbi_status st = vbi_jobs_run_one(ms->cfg, ms->model, j, out, &e);
    finish_job(ms, j, st, out, &e);
}

static void compute_thread(master *ms)
{
    for (long j = take_next(ms); j >= 0; j = take_next(ms))
        compute(ms, j);
    omp_set_lock(&ms->lock);
    ms->computing--;
    omp_unset_lock(&ms->lock);
}

/* Another rank was told to stop (SIGTERM from mpirun, a batch system's
 * signal): rank 0 stops handing out jobs as if it had been signalled, and
 * raises its own flag when it may (vbi-mpi's: the command then reports the
 * interruption and its signal). */
static void remote_stop(const vbi_mpi *m, master *ms, int value)
{
    omp_set_lock(&ms->lock);
    ms->stop = 1;
    omp_unset_lock(&ms->lock);
    int none = 0;
    if (m->stop_flag)
        atomic_compare_exchange_strong(m->stop_flag, &none, value);
}

/* Take in every waiting message and answer each request with the next job;
 * *byes counts the ranks whose threads have all stopped. How many there were. */
static int serve(const vbi_mpi *m, master *ms, int *byes)
{
    int handled = 0, flag;
    MPI_Status status;
    result_msg msg;
    for (;;) {
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_RESULT, m->comm, &flag, &status);
        if (!flag)
            return handled;
        MPI_Recv(&msg, (int)sizeof msg, MPI_BYTE, status.MPI_SOURCE, TAG_RESULT, m->comm,
                 MPI_STATUS_IGNORE);
        handled++;
        if (msg.stop)
            remote_stop(m, ms, msg.stop);
        if (msg.job == JOB_BYE) {
            (*byes)++;
            continue;
        }
        if (msg.job >= 0 && msg.job < ms->cfg->n_jobs) {
            vbi_error e = {(vbi_status)msg.code, ""};
            memcpy(e.msg, msg.msg, sizeof e.msg);
            e.msg[sizeof e.msg - 1] = '\0';
            finish_job(ms, msg.job, (vbi_status)msg.code, msg.out, &e);
        }
        long j = take_next(ms);
        MPI_Send(&j, 1, MPI_LONG, status.MPI_SOURCE, TAG_JOB, m->comm);
    }
}

/* Report the finished jobs that follow the last reported one, in order. */
static void report_in_order(master *ms, long *cursor)
{
    const vbi_jobs_config *cfg = ms->cfg;
    while (!ms->report_failed && *cursor < cfg->n_jobs) {
        const long j = *cursor;
        const int skipped = cfg->skip && cfg->skip[j];
        omp_set_lock(&ms->lock);
        const int ready = skipped || ms->done[j];
        omp_unset_lock(&ms->lock);
        if (!ready)
            return;
        vbi_error e;
        vbi_error_clear(&e);
        /* the row is final once done[j] is set: read without the lock */
        if (!skipped &&
            vbi_jobs_report(cfg, j, ms->results + j * cfg->n_outputs, &e) != VBI_OK) {
            omp_set_lock(&ms->lock);
            record_failure(ms, j, &e);
            omp_unset_lock(&ms->lock);
            ms->report_failed = 1;
            return;
        }
        ms->reported += !skipped;
        (*cursor)++;
    }
}

/* Rank 0's main thread: serve the other ranks, report in order, and when no
 * thread of rank 0 computes (OpenMP gave one thread) compute between polls. */
static void master_loop(const vbi_mpi *m, master *ms, int compute_here)
{
    const struct timespec idle = {0, 100000};
    long cursor = 0;
    int byes = 0, took_last = !compute_here;
    for (;;) {
        omp_set_lock(&ms->lock);
        const int computing = ms->computing;
        omp_unset_lock(&ms->lock);
        const int handled = serve(m, ms, &byes);
        report_in_order(ms, &cursor);
        if (!computing && took_last && byes == m->size - 1)
            return;
        if (handled)
            continue;
        if (!took_last) {
            const long j = take_next(ms);
            if (j >= 0)
                compute(ms, j);
            else
                took_last = 1;
        } else {
            nanosleep(&idle, NULL);
        }
    }
}

static vbi_status run_master(const vbi_mpi *m, const vbi_jobs_config *cfg,
                             const vbi_model *model, double *results, int threads,
                             vbi_error *err)
{
    master ms;
    memset(&ms, 0, sizeof ms);
    ms.cfg = cfg;
    ms.model = model;
    ms.results = results;
    ms.fail_job = -1;
    ms.done = calloc((size_t)(cfg->n_jobs > 0 ? cfg->n_jobs : 1), 1);
    const int no_memory = ms.done == NULL;
    if (no_memory) /* still serve the others, handing out nothing: they stop at once */
        ms.stop = ms.report_failed = 1;
    omp_init_lock(&ms.lock);
#pragma omp parallel num_threads(threads + 1)
    {
#pragma omp master
        ms.computing = omp_get_num_threads() - 1;
#pragma omp barrier
        if (omp_get_thread_num() == 0)
            master_loop(m, &ms, ms.computing == 0 && !no_memory);
        else
            compute_thread(&ms);
    }
    omp_destroy_lock(&ms.lock);
    free(ms.done);
    if (no_memory)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the MPI schedule");
    if (ms.fail_job >= 0) {
        vbi_jobs_finish(cfg, ms.reported, NULL); /* the count only */
        if (err)
            *err = ms.fail_err;
        return ms.fail_err.code ? ms.fail_err.code : VBI_EINVAL;
    }
    /* VBI_INTERRUPTED when a stop left jobs undone; every job handed out
     * before it was run and reported in order */
    return vbi_jobs_finish(cfg, ms.reported, err);
}

/* ---- the other ranks ---------------------------------------------------- */

static void worker_thread(const vbi_mpi *m, const vbi_jobs_config *cfg, const vbi_model *model)
{
    result_msg msg;
    memset(&msg, 0, sizeof msg);
    msg.job = JOB_NONE;
    for (;;) {
        long j;
        /* this rank's stop flag goes to rank 0 with every request */
        msg.stop = cfg->stop ? (int)*cfg->stop : 0;
#pragma omp critical(vbi_mpi_comm)
        {
            MPI_Send(&msg, (int)sizeof msg, MPI_BYTE, 0, TAG_RESULT, m->comm);
            MPI_Recv(&j, 1, MPI_LONG, 0, TAG_JOB, m->comm, MPI_STATUS_IGNORE);
        }
        if (j < 0)
            return;
        vbi_error e;
        vbi_error_clear(&e);
        msg.job = j;
        msg.code = (int)vbi_jobs_run_one(cfg, model, j, msg.out, &e);
        memcpy(msg.msg, e.msg, sizeof msg.msg);
    }
}

static void run_worker(const vbi_mpi *m, const vbi_jobs_config *cfg, const vbi_model *model,
                       int threads)
{
#pragma omp parallel num_threads(threads)
    worker_thread(m, cfg, model);
    result_msg bye;
    memset(&bye, 0, sizeof bye);
    bye.job = JOB_BYE;
    MPI_Send(&bye, (int)sizeof bye, MPI_BYTE, 0, TAG_RESULT, m->comm);
}

/* ---- the scheduler ------------------------------------------------------ */

/* Rank 0's status and every job's outputs to all ranks. */
static vbi_status share(const vbi_mpi *m, const vbi_jobs_config *cfg, vbi_status st,
                        double *results, vbi_error *err)
{
    vbi_error e;
    vbi_error_clear(&e);
    if (m->rank == 0 && st)
        e = err ? *err : (vbi_error){st, ""};
    if (m->rank == 0 && st && !e.code)
        e.code = st;
    MPI_Bcast(&e, (int)sizeof e, MPI_BYTE, 0, m->comm);
    if (e.code) {
        if (err)
            *err = e;
        return e.code;
    }
    /* in pieces: an MPI count is an int */
    const long total = cfg->n_jobs * cfg->n_outputs, piece = 1L << 26;
    for (long at = 0; at < total; at += piece) {
        const long n = total - at < piece ? total - at : piece;
        MPI_Bcast(results + at, (int)n, MPI_DOUBLE, 0, m->comm);
    }
    return VBI_OK;
}

static vbi_status mpi_run(void *ctx, const vbi_jobs_config *cfg, const vbi_model *model,
                          double *results, vbi_error *err)
{
    const vbi_mpi *m = ctx;
    gate g;
    gate_round(m, 1, 0, cfg->n_jobs, NULL, &g);
    if (!g.all_entering)
        return gate_error(&g, err);
    /* every rank reads the same configuration; a node that read another
     * file would compute other jobs */
    vbi_status st = VBI_OK;
    if (!g.same_jobs)
        st = vbi_error_set(err, VBI_ECONFIG,
                           "the ranks disagree on the number of jobs (does every node read "
                           "the same configuration?)");
    int threads = cfg->threads > 0 ? cfg->threads : omp_get_max_threads();
    /* threads of the other ranks call MPI one at a time (a critical
     * section): that needs MPI_THREAD_SERIALIZED */
    if (m->rank > 0 && m->thread_level < MPI_THREAD_SERIALIZED)
        threads = 1;
    if (!st && m->rank == 0)
        st = run_master(m, cfg, model, results, threads, err);
    else if (!st)
        run_worker(m, cfg, model, threads);
    return share(m, cfg, st, results, err);
}

const vbi_scheduler *vbi_mpi_scheduler(vbi_mpi *m)
{
    m->scheduler.run = mpi_run;
    m->scheduler.ctx = m;
    return &m->scheduler;
}
