/* SIGINT and SIGTERM during scan, study and sobol (vbi and vbi-mpi): the
 * handler only records which signal came (a volatile sig_atomic_t store,
 * async-signal-safe); the job schedulers see the flag at the next case
 * boundary, start no new case, let the running ones finish and log them,
 * and the command then reports how far it got and exits 128 + signal. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static volatile sig_atomic_t stop_signal;
static int armed;

static void on_signal(int sig)
{
    /* the first signal decides the exit status; a second one (a second
     * Ctrl-C) changes nothing and needs nothing */
    if (!stop_signal)
        stop_signal = sig;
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

volatile sig_atomic_t *cli_interrupt_flag(void) { return &stop_signal; }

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
    return 128 + (stop_signal ? (int)stop_signal : SIGINT);
}
