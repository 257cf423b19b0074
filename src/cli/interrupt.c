/* SIGINT and SIGTERM during scan, study and sobol (vbi and vbi-mpi): the
 * handler records which signal came (a store to a lock-free atomic,
 * async-signal-safe: C11 7.14.1.1, POSIX 2.4.3); the job schedulers see the
 * flag at the next case boundary, start no new case, let the running ones
 * finish and log them, and the command then reports how far it got and
 * exits 128 + signal. A second signal, for a user who will not wait for a
 * long running case, ends the process at once by that signal (signal() and
 * raise() are async-signal-safe); the log keeps the cases finished so far
 * and a torn last row is dropped on --resume. */
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static atomic_int stop_signal;
static int armed;

static void on_signal(int sig)
{
    int none = 0;
    /* the first signal decides the exit status */
    if (atomic_compare_exchange_strong(&stop_signal, &none, sig))
        return;
    signal(sig, SIG_DFL);
    raise(sig);
}

/* Armed until the command returns: a signal that comes after the last case
 * started changes nothing (the run completes and its files are written). */
void cli_interrupt_arm(void)
{
    if (armed)
        return;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    /* a system call of a running case (a write of the log) is restarted,
     * not failed with EINTR */
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    armed = 1;
}

atomic_int *cli_interrupt_flag(void) { return &stop_signal; }

int cli_interrupted(long done, long total, int logged)
{
    if (!cli_is_quiet()) {
        if (logged)
            fprintf(stderr,
                    "interrupted after %ld of %ld cases; run the same command with --resume "
                    "to finish\n",
                    done, total);
        else
            fprintf(stderr,
                    "interrupted after %ld of %ld cases; nothing was logged (no --out DIR), "
                    "so nothing can be resumed\n",
                    done, total);
    }
    /* 128 + the signal, as a shell reports a process killed by it; a rank
     * of vbi-mpi stopped by another rank's signal (no signal of its own)
     * reports SIGINT's */
    const int sig = atomic_load(&stop_signal);
    return 128 + (sig ? sig : SIGINT);
}
