/* The resumable job log of scan, study and sobol under --out DIR, with the
 * progress bar and the run options the library's drivers take
 * (logged.c). */
#ifndef VBI_CLI_LOGGED_H
#define VBI_CLI_LOGGED_H

#include <stdint.h>

#include "cli/cli.h"
#include "vbi/config.h"
#include "vbi/joblog.h"
#include "vbi/study.h"

typedef struct cli_tracker {
    vbi_job_log log;
    long done, total; /* done: jobs resumed plus those finished and logged */
    double t0;
    const char *what;
} cli_tracker;

typedef struct cli_logged {
    cli_tracker t;
    unsigned char *skip; /* the jobs done before (--resume)  */
    double *res;         /* their outputs                    */
    uint64_t *seeds;     /* the road seed of each job, for the log */
    long resumed;        /* jobs taken from the log          */
    vbi_study_run_opts opts; /* for the run: threads, skip, res, done, scheduler, stop */
} cli_logged;

/* The log DIR/`logname` (under --out, not on a vbi-mpi follower), its
 * fingerprint that of the configuration after --set and `fp_extra` (what
 * else decides the results: the command and its options), so a resume
 * cannot mix two different runs; with --resume the jobs logged before go
 * into skip/res. `what` names the progress bar. The options stop at
 * cli_interrupt_flag(). */
vbi_status cli_logged_open(const cli_opts *o, const vbi_doc *doc, const char *what,
                           const char *fp_extra, const char *logname, const vbi_job *jobs,
                           uint64_t base_seed, long nj,
                           const char (*names)[VBI_OUTPUT_NAME_SIZE], int no, cli_logged *lg,
                           vbi_error *err);
void cli_logged_close(cli_logged *lg);

/* " (resumed: N of M cases reused)" when the run took jobs from its log,
 * else "", into buf. */
const char *cli_resumed_note(long resumed, long total, char *buf, size_t size);

#endif
