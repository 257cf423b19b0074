/* vbi-mpi: a scheduler of study jobs over MPI ranks (src/mpi/, compiled only
 * into build/vbi-mpi with mpicc; libvbi does not depend on MPI).
 *
 * Every rank runs the same command (the vbi command line, parsed by the
 * shared src/cli/ parser) up to the scheduler, which is the only part that
 * differs from vbi: jobs go out one at a time from rank 0 to whichever
 * thread of whichever rank asks next, the outputs come back to rank 0, which
 * alone reports them (the job log, written in job order) and then
 * broadcasts every job's outputs, so each rank returns from the scheduler
 * with the same results and the same status, as vbi_scheduler asks. */
#ifndef VBI_MPI_SCHEDULER_H
#define VBI_MPI_SCHEDULER_H

#include <mpi.h>
#include <signal.h>

#include "vbi/error.h"
#include "vbi/study.h"

typedef struct vbi_mpi {
    MPI_Comm comm;
    int rank, size;
    int thread_level; /* what MPI_Init_thread provided */
    vbi_scheduler scheduler;
    /* Rank 0 writes another rank's stop value (its signal) here when that
     * rank asks to stop and the flag is still 0; NULL: nowhere. vbi-mpi
     * points it at the command's flag (the run's vbi_jobs_config.stop). */
    atomic_int *stop_flag;
} vbi_mpi;

/* Bind m to `comm` (after MPI_Init_thread, which provided `thread_level`). */
void vbi_mpi_init(vbi_mpi *m, MPI_Comm comm, int thread_level);

/* The scheduler to hand to the study drivers (cli_opts.scheduler). */
const vbi_scheduler *vbi_mpi_scheduler(vbi_mpi *m);

/* The rank's last collective step, after its command returned `rc` (err:
 * the error it reported, or NULL). A rank that failed before reaching the
 * scheduler meets the ranks waiting in it there, so that they fail too
 * (with its message, which rank 0 prints) instead of waiting for ever.
 * Returns the exit status every rank agrees on: rank 0's when non-zero,
 * else the largest of all ranks'. When rank 0 succeeded but another rank
 * failed, *report (on rank 0) is that rank's error, "rank K: ...", for
 * rank 0 to print; otherwise its code is 0. */
int vbi_mpi_leave(vbi_mpi *m, int rc, const vbi_error *err, vbi_error *report);

#endif
