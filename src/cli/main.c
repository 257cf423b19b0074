/* vbi command line: argument parsing and dispatch (SPEC §3). */
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"
#include "cli/memory.h"

/* OpenBLAS would start its own threads for the small per-step solves; vbi
 * parallelises over cases instead (OpenMP), so BLAS runs single-threaded. */

static const struct {
    const char *name;
    int (*run)(const cli_opts *);
    const char *options; /* the options the command takes */
    const char *usage;
    const char *help;
} commands[] = {
    {"run", cmd_run, "--set --json --out --plot", "vbi run [CONFIG] [--set PATH=VALUE]... [--json] [--out DIR [--plot]]",
     "Simulate the crossing: DAFs of deflection, moment and shear, contact forces,\n"
     "accelerations. Without CONFIG, the built-in seed case (configs/seed.json)."},
    {"modes", cmd_modes, "--set --json --out --plot --count", "vbi modes CONFIG [--count N] [--set PATH=VALUE]... [--json] [--out DIR [--plot]]",
     "Natural frequencies, periods and Rayleigh damping ratios of the bridge; with --out,\n"
     "the mass-normalised mode shapes as CSV."},
    {"scan", cmd_scan, "--set --json --out --plot --resume --speeds-kmh --speeds --realizations --threads --output",
     "vbi scan CONFIG (--speeds-kmh FROM:TO:STEP | --speeds FROM:TO:STEP) [--realizations N]\n"
     "         [--output NAME]... [--set PATH=VALUE]... [--json] [--out DIR [--plot]] [--resume]\n"
     "         [--threads N]",
     "One run per speed: DAF curves, the worst speed, the peaks with the critical speed\n"
     "that explains each, and the relevant critical speeds ranked. --output NAME adds a\n"
     "result name (the first is the one peaks are found on). With --out DIR each case is\n"
     "logged as it finishes (DIR/scan_cases.csv); Ctrl-C or SIGTERM stops at the next\n"
     "case (exit 130/143) and --resume runs the rest."},
    {"converge", cmd_converge, "--set --json --out --plot --modes --tol", "vbi converge CONFIG --modes FROM:TO [--tol T] [--set PATH=VALUE]... [--json] [--out DIR [--plot]]",
     "Accuracy of the modal path against fem as the number of modes grows, with and\n"
     "without the static correction; recommended_modes: the fewest modes (with the\n"
     "correction) whose every error is within T (default 0.005 = 0.5 %)."},
    {"study", cmd_study, "--set --json --out --plot --resume --threads", "vbi study CONFIG [--set PATH=VALUE]... [--json] [--out DIR [--plot]] [--resume] [--threads N]",
     "Parametric grid x Monte Carlo road profiles from the \"study\" block. With --out DIR\n"
     "each case is logged as it finishes (DIR/study_cases.csv); Ctrl-C or SIGTERM stops at\n"
     "the next case (exit 130/143) and --resume runs the rest."},
    {"sobol", cmd_sobol, "--set --json --out --plot --resume --threads", "vbi sobol CONFIG [--set PATH=VALUE]... [--json] [--out DIR [--plot]] [--resume] [--threads N]",
     "Sobol sensitivity indices (first and total order) from the \"sobol\" block. With\n"
     "--out DIR each case is logged as it finishes (DIR/sobol_cases.csv); Ctrl-C or SIGTERM\n"
     "stops at the next case (exit 130/143) and --resume runs the rest."},
    {"codes", cmd_codes, "--set --json --realizations", "vbi codes CONFIG [--realizations N] [--set PATH=VALUE]... [--json]",
     "Design-code dynamic factors beside the computed DAF (with --realizations N: the\n"
     "P95 of N road profiles)."},
    {"road", cmd_road, "--set --json --out --plot", "vbi road CONFIG [--set PATH=VALUE]... [--json] [--out DIR [--plot]]",
     "The road profile, its PSD against the ISO 8608 target and its class."},
    {"report", cmd_report, "--set --out --speeds-kmh --realizations --threads",
     "vbi report CONFIG [--speeds-kmh FROM:TO:STEP] [--realizations N] [--set PATH=VALUE]...\n"
     "         --out DIR [--threads N]",
     "One HTML page, DIR/report.html, with its figures beside it: the input, the model, the\n"
     "run, a speed scan (default 20:140:5 km/h) with the critical speeds, the convergence\n"
     "verdict and the design-code comparison. Prints the page's path. Needs gnuplot."},
    {"rainflow", cmd_rainflow, "--json --column", "vbi rainflow CSV [--column NAME] [--json]",
     "ASTM E1049 rainflow cycle counting of a column of a CSV history."},
};
#define N_COMMANDS (int)(sizeof commands / sizeof *commands)

#ifndef VBI_CLI_NO_MAIN /* vbi-mpi has its own usage (src/mpi/main.c) */
static void print_usage(FILE *f)
{
    fprintf(f, "vbi %s: vehicle-bridge interaction\n\nusage:\n", vbi_version());
    for (int i = 0; i < N_COMMANDS; i++)
        fprintf(f, "  %s\n", commands[i].usage);
    fprintf(f, "  vbi --version | vbi help [COMMAND | config | results | vehicles]\n\n"
               "vbi CMD --help (or -h) shows one command; the reference is in vbi help config\n"
               "and vbi help results, and in man vbi.\n"
               "Exit status: 0 success, 2 bad usage or input, 1 other failure, 130 or 143 scan,\n"
               "study or sobol stopped by SIGINT or SIGTERM (run it again with --resume).\n");
}
#endif

/* vbi-mpi's ranks other than 0 stay silent: rank 0 reports for all. The
 * last error is kept so that vbi-mpi can hand a rank's message to rank 0. */
static int quiet;
static vbi_error last_error;

void cli_set_quiet(int on) { quiet = on; }

int cli_is_quiet(void) { return quiet; }

const vbi_error *cli_last_error(void) { return &last_error; }

int cli_error(const vbi_error *err)
{
    /* escaped again: a message composed outside vbi_error_set stays one line */
    char line[4 * VBI_ERROR_MSG_SIZE];
    vbi_escape_text(err->msg[0] ? err->msg : vbi_status_name(err->code), VBI_TEXT_NUL, line,
                    sizeof line);
    last_error = *err;
    if (!quiet)
        fprintf(stderr, "vbi: error: %s\n", line);
    return vbi_status_is_input_error(err->code) ? 2 : 1;
}

int cli_usage_error(const char *fmt, ...)
{
    /* the arguments quoted in usage errors come from the command line:
     * escaped, so that the message stays one line */
    char raw[1024], line[4 * sizeof raw];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(raw, sizeof raw, fmt, ap);
    va_end(ap);
    vbi_escape_text(raw, VBI_TEXT_NUL, line, sizeof line);
    vbi_error_set(&last_error, VBI_ECONFIG, "%s (see vbi help)", raw);
    if (!quiet)
        fprintf(stderr, "vbi: error: %s (see vbi help)\n", line);
    return 2;
}

/* The exit status once standard output is flushed: a table on a full disk
 * or a closed pipe is a failure too (exit 1, one line). */
int cli_finish_stdout(int rc)
{
    if (fflush(stdout) != 0 || ferror(stdout)) {
        if (rc == 0)
            fprintf(stderr, "vbi: error: writing the output failed (%s)\n", strerror(errno));
        rc = rc ? rc : 1;
    }
    return rc;
}

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

vbi_status cli_load(const cli_opts *o, vbi_doc **doc, vbi_case *c, vbi_error *err)
{
    vbi_status st = vbi_doc_load(o->config, doc, err);
    if (st)
        return st;
    for (int i = 0; i < o->n_sets; i++) {
        st = vbi_doc_set(*doc, o->sets[i], err);
        if (st)
            goto fail;
    }
    if (c) {
        st = vbi_doc_to_case(*doc, c, err);
        if (st)
            goto fail;
    }
    return VBI_OK;
fail:
    vbi_doc_destroy(*doc);
    *doc = NULL;
    return st;
}

int cli_progress_enabled(void) { return isatty(STDERR_FILENO); }

void cli_progress(const char *what, long done, long total, double elapsed_s)
{
    if (!cli_progress_enabled() || total <= 0)
        return;
    const int width = 30;
    const int filled = (int)((double)width * (double)done / (double)total);
    char bar[64];
    for (int i = 0; i < width; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[width] = '\0';
    const double eta = done > 0 ? elapsed_s * (double)(total - done) / (double)done : 0;
    fprintf(stderr, "\r%s [%s] %ld/%ld  ETA %.0f s ", what, bar, done, total, eta);
    fflush(stderr);
}

void cli_progress_done(void)
{
    if (cli_progress_enabled()) {
        fputs("\r\033[K", stderr);
        fflush(stderr);
    }
}

static int option_allowed(const char *list, const char *name)
{
    const size_t n = strlen(name);
    for (const char *p = strstr(list, name); p; p = strstr(p + 1, name))
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return 1;
    return 0;
}

/* An unknown command (or, after help, topic), with the nearest suggested. */
static int unknown_command(const char *cmd, int topics)
{
    char names[256] = "", near[64];
    for (int i = 0; i < N_COMMANDS; i++) {
        const size_t n = strlen(names);
        snprintf(names + n, sizeof names - n, "%s%s", i ? " " : "", commands[i].name);
    }
    if (topics) {
        const size_t n = strlen(names);
        snprintf(names + n, sizeof names - n, " config results vehicles");
    }
    const char *what = topics ? "command or topic" : "command";
    if (cli_nearest(cmd, names, near, sizeof near))
        return cli_usage_error("unknown %s \"%s\" (did you mean \"%s\"?)", what, cmd, near);
    return cli_usage_error("unknown %s \"%s\"", what, cmd);
}

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    const long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        return 0;
    *out = v;
    return 1;
}

#ifndef VBI_CLI_NO_MAIN
/* vbi help [COMMAND|TOPIC] (also --help, -h). */
static int help(int argc, char **argv)
{
    if (argc > 2) {
        if (!strcmp(argv[2], "help")) {
            print_usage(stdout);
            return cli_finish_stdout(0);
        }
        for (int i = 0; i < N_COMMANDS; i++)
            if (!strcmp(argv[2], commands[i].name)) {
                printf("usage: %s\n\n%s\n", commands[i].usage, commands[i].help);
                return cli_finish_stdout(0);
            }
        const int topic = cli_help_topic(argv[2]);
        if (topic >= 0)
            return cli_finish_stdout(topic);
        return unknown_command(argv[2], 1);
    }
    print_usage(stdout);
    return cli_finish_stdout(0);
}
#endif

static int takes_value(const char *name)
{
    static const char *const with_value[] = {"--set",           "--out",   "--count",
                                             "--speeds-kmh",    "--speeds", "--realizations",
                                             "--modes",         "--column", "--threads",
                                             "--output",        "--tol"};
    for (size_t k = 0; k < sizeof with_value / sizeof *with_value; k++)
        if (!strcmp(name, with_value[k]))
            return 1;
    return 0;
}

/* Store the value of option `name`; -1 when stored, else the exit status. */
static int store_value(cli_opts *o, const char *name, const char *val)
{
    if (!strcmp(name, "--set")) {
        if (o->n_sets >= CLI_MAX_SETS)
            return cli_usage_error("at most %d --set options", CLI_MAX_SETS);
        o->sets[o->n_sets++] = val;
    } else if (!strcmp(name, "--out")) {
        o->out = val;
    } else if (!strcmp(name, "--count")) {
        if (!parse_long(val, 1, 100000, &o->count))
            return cli_usage_error("--count: must be a whole number from 1 to 100000 (got "
                                   "\"%s\")",
                                   val);
    } else if (!strcmp(name, "--speeds-kmh")) {
        o->speeds_kmh = val;
    } else if (!strcmp(name, "--speeds")) {
        o->speeds = val;
    } else if (!strcmp(name, "--realizations")) {
        if (!parse_long(val, 1, 100000, &o->realizations))
            return cli_usage_error("--realizations: must be a whole number from 1 to 100000 "
                                   "(got \"%s\")",
                                   val);
    } else if (!strcmp(name, "--modes")) {
        o->modes_range = val;
    } else if (!strcmp(name, "--column")) {
        o->column = val;
    } else if (!strcmp(name, "--output")) {
        if (o->n_outputs >= (int)(sizeof o->outputs / sizeof *o->outputs))
            return cli_usage_error("--output: at most %d",
                                   (int)(sizeof o->outputs / sizeof *o->outputs));
        o->outputs[o->n_outputs++] = val;
    } else if (!strcmp(name, "--tol")) {
        char *end;
        o->tol = strtod(val, &end);
        if (end == val || *end || !(o->tol > 0) || !(o->tol < 1))
            return cli_usage_error("--tol: must be a relative error between 0 and 1, e.g. "
                                   "0.005 (got \"%s\")",
                                   val);
    } else if (!strcmp(name, "--threads")) {
        if (!parse_long(val, 1, 1024, &o->threads))
            return cli_usage_error("--threads: must be a whole number from 1 to 1024 (got "
                                   "\"%s\")",
                                   val);
    }
    return -1;
}

/* "--opt=VALUE" -> name "--opt" and *val; "--opt" -> name; else name "". */
static void split_option(const char *a, char name[32], const char **val)
{
    *val = NULL;
    if (a[0] == '-' && a[1] == '-') {
        const char *eq = strchr(a, '=');
        if (eq && (size_t)(eq - a) < 32) {
            snprintf(name, 32, "%.*s", (int)(eq - a), a);
            *val = eq + 1;
        } else {
            snprintf(name, 32, "%.31s", a);
        }
    } else {
        name[0] = '\0';
    }
}

/* The options of command `which` into *o; -1 when all are good, else the
 * exit status (usage errors, or 0 after --help). */
static int parse_options(int argc, char **argv, int which, cli_opts *o)
{
    const char *cmd = commands[which].name;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        /* options taking a value: --opt VALUE or --opt=VALUE */
        const char *val;
        char name[32];
        split_option(a, name, &val);
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            printf("usage: %s\n\n%s\n", commands[which].usage, commands[which].help);
            return cli_finish_stdout(0);
        }
        if (name[0] && !option_allowed(commands[which].options, name)) {
            char near[64];
            if (cli_nearest(name, commands[which].options, near, sizeof near))
                return cli_usage_error("%s: not an option of vbi %s (did you mean %s?)", name,
                                       cmd, near);
            return cli_usage_error("%s: not an option of vbi %s (its options: %s)", name, cmd,
                                   commands[which].options);
        }
        if (!name[0] && a[0] == '-' && a[1] != '\0')
            return cli_usage_error("%s: unknown option (options start with --)", a);
        if (!name[0]) {
            if (o->config)
                return cli_usage_error("more than one input file (\"%s\" and \"%s\")",
                                       o->config, a);
            o->config = a;
        } else if (!strcmp(name, "--json")) {
            o->json = 1;
        } else if (!strcmp(name, "--resume")) {
            o->resume = 1;
        } else if (!strcmp(name, "--plot")) {
            o->plot = 1;
        } else if (takes_value(name)) {
            if (!val) {
                if (i + 1 >= argc)
                    return cli_usage_error("%s needs a value", name);
                val = argv[++i];
            }
            const int rc = store_value(o, name, val);
            if (rc >= 0)
                return rc;
        } else {
            return cli_usage_error("%s: unknown option for vbi %s", a, cmd);
        }
    }
    return -1;
}

int cli_parse(int argc, char **argv, cli_opts *o, int (**run)(const cli_opts *))
{
    const char *cmd = argv[1];
    int which = -1;
    for (int i = 0; i < N_COMMANDS; i++)
        if (!strcmp(cmd, commands[i].name))
            which = i;
    if (which < 0)
        return unknown_command(cmd, 0);
    memset(o, 0, sizeof *o);
    o->command = cmd;
    o->count = 0; /* modes: no --count, the library's default */
    o->realizations = 1;
    o->tol = 0.005;
    const int rc = parse_options(argc, argv, which, o);
    if (rc >= 0)
        return rc;
    if (o->plot && !o->out)
        return cli_usage_error("--plot needs --out DIR (the figures are files there)");
    if (!o->config && strcmp(cmd, "run") != 0)
        return cli_usage_error("vbi %s needs a %s", cmd, !strcmp(cmd, "rainflow") ? "CSV file"
                                                                               : "CONFIG file");
    *run = commands[which].run;
    return -1;
}

#ifndef VBI_CLI_NO_MAIN
int main(int argc, char **argv)
{
    cli_keep_freed_memory();  /* cli/memory.h */
    vbi_blas_single_thread(); /* before any thread starts */
    if (argc < 2) {
        print_usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "version")) {
        printf("vbi %s\n", vbi_version());
        return cli_finish_stdout(0);
    }
    if (!strcmp(cmd, "help") || !strcmp(cmd, "--help") || !strcmp(cmd, "-h"))
        return help(argc, argv);
    cli_opts o;
    int (*run)(const cli_opts *);
    const int rc = cli_parse(argc, argv, &o, &run);
    if (rc >= 0)
        return rc;
    return cli_finish_stdout(run(&o));
}
#endif
