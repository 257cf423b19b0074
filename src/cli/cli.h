/* The command-line tool: the only part of vbi that prints or exits. */
#ifndef VBI_CLI_H
#define VBI_CLI_H

#include <signal.h>
#include <stdio.h>

#include "vbi/config.h"
#include "vbi/error.h"
#include "vbi/study.h"

#define CLI_MAX_SETS 256

typedef struct cli_opts {
    const char *command;
    const char *config; /* NULL: the built-in seed case */
    const char *sets[CLI_MAX_SETS];
    int n_sets;
    int json;
    const char *out;
    /* command specific */
    long count;              /* modes --count                  */
    const char *speeds_kmh;  /* scan FROM:TO:STEP (km/h)       */
    const char *speeds;      /* scan FROM:TO:STEP (m/s)        */
    long realizations;       /* scan --realizations            */
    const char *modes_range; /* converge --modes FROM:TO       */
    const char *column;      /* rainflow --column              */
    int resume;              /* study, sobol, scan --resume    */
    int plot;                /* --plot: figures into --out DIR  */
    long threads;            /* --threads N (0 = OpenMP default) */
    const char *outputs[16]; /* scan --output NAME (repeatable)  */
    int n_outputs;
    double tol;              /* converge --tol (default 0.005)   */
    /* set by vbi-mpi (src/mpi/), zero for vbi */
    const vbi_scheduler *scheduler; /* how scan, study and sobol run their jobs; NULL: OpenMP */
    int follower;            /* an MPI rank other than 0: writes no file and nothing on stdout */
} cli_opts;

/* Parse the command line (argv[1] is the command) into *o: -1 when it parses,
 * *run then being the command; otherwise the exit status (a usage error
 * printed, or the command's --help shown). vbi and vbi-mpi share it. */
int cli_parse(int argc, char **argv, cli_opts *o, int (**run)(const cli_opts *));
/* rc once stdout is flushed: 1 (with one line on stderr) when that failed. */
int cli_finish_stdout(int rc);
/* Silence cli_error and cli_usage_error (vbi-mpi's ranks other than 0:
 * rank 0 reports for all). */
void cli_set_quiet(int on);
int cli_is_quiet(void);

/* Interrupts of scan, study and sobol (interrupt.c): arm installs handlers
 * of SIGINT and SIGTERM (for the rest of the process): the first signal
 * sets the flag to its number, a second one ends the process at once (by
 * that signal, as without a handler). The flag goes to the library as the
 * run's stop (vbi_study_run_opts.stop). */
void cli_interrupt_arm(void);
atomic_int *cli_interrupt_flag(void);
/* After VBI_INTERRUPTED: "interrupted after DONE of TOTAL cases; run the
 * same command with --resume to finish" on stderr (with `logged` 0, i.e.
 * no --out: that nothing can be resumed); the exit status, 128 + the
 * signal (130 for SIGINT, 143 for SIGTERM). */
int cli_interrupted(long done, long total, int logged);
/* The error cli_error or cli_usage_error reported last (code 0: none). */
const vbi_error *cli_last_error(void);

/* Print "vbi: error: <message>" (one line) and return the exit status for
 * the status: 2 for input errors, 1 otherwise. */
int cli_error(const vbi_error *err);
int cli_usage_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Load the configuration with the --set overrides applied, and the case. */
vbi_status cli_load(const cli_opts *o, vbi_doc **doc, vbi_case *c, vbi_error *err);

/* Whether progress may be shown (stderr is a terminal). */
int cli_progress_enabled(void);
/* A progress bar with ETA on stderr: done of total; no-op unless enabled. */
void cli_progress(const char *what, long done, long total, double elapsed_s);
void cli_progress_done(void);

int cmd_run(const cli_opts *o);
int cmd_modes(const cli_opts *o);
int cmd_converge(const cli_opts *o);
int cmd_road(const cli_opts *o);
int cmd_scan(const cli_opts *o);
int cmd_study(const cli_opts *o);
int cmd_sobol(const cli_opts *o);
int cmd_codes(const cli_opts *o);
int cmd_rainflow(const cli_opts *o);
int cmd_report(const cli_opts *o);

double cli_now(void);

/* "input" (the effective configuration; none for doc NULL) and "version"
 * as members of the open JSON object (provenance.c). */
void cli_json_provenance(vbi_jw *w, const vbi_doc *doc);
/* The first line of a CSV file written by --out:
 * "# vbi VERSION; input fingerprint HEX". */
void cli_csv_provenance(FILE *f, const vbi_doc *doc);
/* The same line (with its newline) into buf. */
void cli_csv_provenance_line(char *buf, size_t size, const vbi_doc *doc);

/* vbi help config | results | vehicles: the exit status, or -1 when `topic`
 * is none of them (cmd_help.c). */
int cli_help_topic(const char *topic);
/* The word of the space-separated `list` nearest to `word` into best;
 * whether it is near enough to suggest ("did you mean"). */
int cli_nearest(const char *word, const char *list, char *best, size_t size);

#endif
