/* The resumable job log of scan, study and sobol (see logged.h). */
#include "cli/logged.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int on_done(void *user, long job, const double *outputs, vbi_error *err)
{
    cli_tracker *t = user;
    if (vbi_job_log_append(&t->log, job, outputs, err) != VBI_OK)
        return 1;
    t->done++;
    cli_progress(t->what, t->done, t->total, cli_now() - t->t0);
    return 0;
}

/* The road seed each job runs with, as vbi_job_case derives it: the case's
 * road.seed or a job's value for it, and for realisation i
 * vbi_road_seed_for(seed, i). */
static uint64_t *job_seeds(uint64_t base, const vbi_job *jobs, long nj)
{
    uint64_t *seeds = malloc(sizeof *seeds * (size_t)(nj > 0 ? nj : 1));
    for (long j = 0; seeds && j < nj; j++) {
        seeds[j] = base;
        for (int k = 0; k < jobs[j].n_values; k++)
            if (!strcmp(jobs[j].values[k].path, "road.seed") && !jobs[j].values[k].is_string)
                seeds[j] = (uint64_t)jobs[j].values[k].number;
        if (jobs[j].realization >= 0)
            seeds[j] = vbi_road_seed_for(seeds[j], (uint64_t)jobs[j].realization);
    }
    return seeds;
}

vbi_status cli_logged_open(const cli_opts *o, const vbi_doc *doc, const char *what,
                           const char *fp_extra, const char *logname, const vbi_job *jobs,
                           uint64_t base_seed, long nj,
                           const char (*names)[VBI_OUTPUT_NAME_SIZE], int no, cli_logged *lg,
                           vbi_error *err)
{
    memset(lg, 0, sizeof *lg);
    lg->t.what = what;
    lg->t.t0 = cli_now();
    lg->t.total = nj;
    lg->skip = calloc((size_t)(nj > 0 ? nj : 1), 1);
    lg->res = malloc(sizeof(double) * (size_t)(nj > 0 ? nj : 1) * (size_t)(no > 0 ? no : 1));
    if (!lg->skip || !lg->res)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory");
    long resumed = 0;
    /* under vbi-mpi rank 0 alone keeps the log (its followers only compute) */
    if (o->out && !o->follower) {
        const char *ptr[VBI_MAX_OUTPUTS];
        for (int k = 0; k < no && k < VBI_MAX_OUTPUTS; k++)
            ptr[k] = names[k];
        const uint64_t fp = vbi_doc_fingerprint(doc, fp_extra);
        char comment[192];
        cli_csv_provenance_line(comment, sizeof comment, doc);
        lg->seeds = job_seeds(base_seed, jobs, nj);
        if (!lg->seeds)
            return vbi_error_set(err, VBI_ENOMEM, "out of memory");
        vbi_status st = vbi_job_log_open_seeded(&lg->t.log, o->out, logname, fp, nj, no, ptr,
                                                o->resume, lg->skip, lg->res, &resumed,
                                                lg->seeds, comment, err);
        if (st)
            return st;
    }
    lg->resumed = resumed;
    lg->t.done = resumed;
    lg->opts = (vbi_study_run_opts){(int)o->threads,
                                    lg->skip,
                                    lg->res,
                                    o->follower ? NULL : on_done,
                                    &lg->t,
                                    o->scheduler,
                                    cli_interrupt_flag(),
                                    NULL};
    return VBI_OK;
}

void cli_logged_close(cli_logged *lg)
{
    cli_progress_done();
    vbi_job_log_close(&lg->t.log);
    free(lg->seeds);
    free(lg->skip);
    free(lg->res);
    lg->seeds = NULL;
    lg->skip = NULL;
    lg->res = NULL;
}

const char *cli_resumed_note(long resumed, long total, char *buf, size_t size)
{
    if (resumed > 0)
        snprintf(buf, size, " (resumed: %ld of %ld cases reused)", resumed, total);
    else if (size > 0)
        buf[0] = '\0';
    return buf;
}
