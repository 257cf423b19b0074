/* Interrupts (issue 12 point 5): SIGINT and SIGTERM stop vbi study, sobol
 * and scan at the next case boundary, the command says how far it got and
 * exits 128 + the signal, the job log holds exactly the finished cases and
 * --resume finishes the run to the files of an uninterrupted one. And the
 * library's side: the stop flag of the run options, checked by the
 * scheduler at each case boundary, and VBI_INTERRUPTED with the count.
 *
 * The commands run through VBI_CLI (default build/vbi) from the repository
 * root. The signal is sent once the log holds a first row (polled, bounded),
 * not after a fixed sleep, so a loaded machine only makes the run slower.
 * Files are compared as bytes: every number is written with %.17g, so equal
 * bytes are equal doubles, which is the claim of include/vbi/study.h. */
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "files.h"
#include "harness.h"
#include "vbi/config.h"
#include "vbi/study.h"

static char tmp[] = "/tmp/vbi_test_interrupt_XXXXXX";
static char out_buf[1 << 20], err_buf[1 << 16];

static const char *cli(void)
{
    const char *c = getenv("VBI_CLI");
    return c && *c ? c : "build/vbi";
}

/* Run "vbi ARGS" (a printf format) with stdout and stderr captured; the
 * exit status. */
static int run(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static int run(const char *fmt, ...)
{
    char args[4096], line[4200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(line, sizeof line, "%s %s", cli(), args);
    int read_ok;
    const int st = capture(line, tmp, out_buf, sizeof out_buf, err_buf, sizeof err_buf, &read_ok);
    CHECK(read_ok);
    return st;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    fputs(text, f);
    CHECK(fclose(f) == 0);
}

/* A copy of JSON text without the lines of "time_s" and "resumed" (the
 * writer puts every scalar member on its own line): what differs between an
 * uninterrupted and a resumed run by design. */
static char *strip(const char *s)
{
    char *d = malloc(strlen(s) + 1), *q = d;
    if (!d)
        return NULL;
    while (*s) {
        const char *e = strchr(s, '\n');
        const size_t n = e ? (size_t)(e - s) + 1 : strlen(s);
        const char *p = s;
        while (*p == ' ')
            p++;
        if (strncmp(p, "\"time_s\":", 9) && strncmp(p, "\"resumed\":", 10)) {
            memcpy(q, s, n);
            q += n;
        }
        s += n;
    }
    *q = '\0';
    return d;
}

static int cmp_lines(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The text of a log with its rows sorted: a log written by two threads (or
 * resumed) holds the rows of one written by one thread in another order. */
static char *sorted_log(const char *path)
{
    char *text = slurp_dup(path);
    if (!text)
        return NULL;
    char *rows[4096];
    int n = 0;
    for (char *p = strtok(text, "\n"); p && n < 4096; p = strtok(NULL, "\n"))
        rows[n++] = p;
    qsort(rows, (size_t)n, sizeof *rows, cmp_lines);
    size_t len = 1;
    for (int i = 0; i < n; i++)
        len += strlen(rows[i]) + 1;
    char *d = malloc(len), *q = d;
    for (int i = 0; d && i < n; i++) {
        const size_t k = strlen(rows[i]);
        memcpy(q, rows[i], k);
        q[k] = '\n';
        q += k + 1;
    }
    if (d)
        *q = '\0';
    free(text);
    return d;
}

/* Names of the files in dir, space-separated and sorted, into buf. */
static void dir_files(const char *dir, char *buf, size_t size)
{
    char *names[64];
    int n = 0;
    DIR *d = opendir(dir);
    for (struct dirent *e; d && (e = readdir(d)) && n < 64;)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            names[n++] = strdup(e->d_name);
    if (d)
        closedir(d);
    qsort(names, (size_t)n, sizeof *names, cmp_lines);
    buf[0] = '\0';
    for (int i = 0; i < n; i++) {
        const size_t k = strlen(buf);
        snprintf(buf + k, size - k, "%s%s", i ? " " : "", names[i]);
        free(names[i]);
    }
}

static int same_file(const char *a, const char *b)
{
    char *x = slurp_dup(a), *y = slurp_dup(b);
    const int same = x && y && !strcmp(x, y);
    if (!same)
        fprintf(stderr, "%s and %s differ\n", a, b);
    free(x);
    free(y);
    return same;
}

/* ---- the commands interrupted ------------------------------------------------ */

/* The cases are the seed-like case of test_study made slower by --set (a
 * finer step, a longer run-up and free vibration): tens of milliseconds a
 * case, a few seconds a run, so a signal sent after the first logged case
 * lands well before the last. */
#define CASE                                                                              \
    "\"bridge\": {\"spans\": [50.0], \"elements_per_span\": 40, \"EI\": 5.3e10,\n"        \
    "  \"mass_per_length\": 3600, \"damping\": {\"ratio\": 0.02, \"modes\": [1, 2]}},\n"  \
    "\"vehicle\": {\"bodies\": [{\"name\": \"body\", \"mass\": 22000,\n"                  \
    "    \"pitch_inertia\": 9.0e4, \"x\": 2.75}],\n"                                       \
    "  \"axles\": [{\"x\": 0.0, \"mass\": 1500, \"tyre_k\": 3.5e6,\n"                     \
    "      \"suspension\": {\"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4}},\n"          \
    "    {\"x\": 5.5, \"mass\": 1500, \"tyre_k\": 3.5e6,\n"                                \
    "      \"suspension\": {\"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4}}]},\n"        \
    "\"road\": {\"class\": \"B\", \"seed\": 1, \"moving_average\": 0.24,\n"               \
    "  \"approach_length\": 10.0},\n"                                                      \
    "\"analysis\": {\"speed_kmh\": 80, \"dt\": 0.002, \"solver\": \"modal\", \"modes\": 10,\n" \
    "  \"free_vibration\": 0.2},\n"                                                        \
    "\"output\": {\"points\": [25.0], \"histories\": false}"
#define SLOW                                                                              \
    "--set analysis.dt=0.0003 --set road.approach_length=100 --set analysis.free_vibration=1"

static char cfg[300];

/* 7 speeds x 3 classes x 6 realisations = 126 cases; Sobol 16 x (3 + 2) =
 * 80; the scan 61 speeds x 2 realisations = 122. */
#define STUDY_NJ 126
#define SOBOL_NJ 80
#define SCAN_NJ 122

static void write_configs(void)
{
    snprintf(cfg, sizeof cfg, "%s/case.json", tmp);
    write_file(cfg,
               "{\n" CASE ",\n"
               "\"study\": {\"grid\": {\"analysis.speed_kmh\": {\"from\": 20, \"to\": 140, "
               "\"step\": 20},\n"
               "    \"road.class\": [\"A\", \"B\", \"C\"]},\n"
               "  \"realizations\": 6,\n"
               "  \"outputs\": [\"deflection.daf\", \"moment.daf\", \"acceleration_max\"]},\n"
               "\"sobol\": {\"parameters\": [\n"
               "    {\"path\": \"analysis.speed_kmh\", \"min\": 40, \"max\": 120},\n"
               "    {\"path\": \"bridge.damping.ratio\", \"min\": 0.01, \"max\": 0.04},\n"
               "    {\"path\": \"road.Gd_n0\", \"min\": 1.6e-5, \"max\": 2.56e-4, "
               "\"scale\": \"log\"}],\n"
               "  \"base_samples\": 16, \"seed\": 7, \"bootstrap\": 50,\n"
               "  \"outputs\": [\"deflection.daf\", \"moment.dynamic_max\"]}\n}\n");
}

typedef struct interrupted {
    const char *name;    /* the command: study, sobol or scan */
    const char *args;    /* after CONFIG                      */
    const char *log;     /* the log's file name               */
    const char *result;  /* the summary file --out writes     */
    long total;
    int sig, sig2;       /* the signal, and a second one (0: none) right after */
    int threads;         /* of the interrupted run            */
} interrupted;

/* Start "exec vbi ARGS" with stdout and stderr into files; its pid (the
 * shell execs vbi, so the pid is vbi's). */
static pid_t start(const char *args, const char *outp, const char *errp)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "exec %s %s >%s 2>%s", cli(), args, outp, errp);
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return pid;
}

/* Whether process pid catches both SIGINT and SIGTERM (its handlers are
 * installed: the SigCgt mask of /proc/PID/status, bit N - 1 for signal N). */
static int catches_signals(pid_t pid)
{
    char path[64], buf[4096];
    snprintf(path, sizeof path, "/proc/%ld/status", (long)pid);
    if (slurp(path, buf, sizeof buf) < 0)
        return 0;
    const char *p = strstr(buf, "SigCgt:");
    if (!p)
        return 0;
    const unsigned long long mask = strtoull(p + 7, NULL, 16);
    return (mask >> (SIGINT - 1) & 1) && (mask >> (SIGTERM - 1) & 1);
}

/* Wait for pid at most `seconds`; 1 with *status when it exited, else 0
 * (it is then killed, so that a hang fails the test instead of make test). */
static int wait_bounded(pid_t pid, int *status, int seconds)
{
    const struct timespec pause = {0, 5000000}; /* 5 ms */
    for (long i = 0; i < seconds * 200L; i++) {
        if (waitpid(pid, status, WNOHANG) == pid)
            return 1;
        nanosleep(&pause, NULL);
    }
    kill(pid, SIGKILL);
    waitpid(pid, status, 0);
    fprintf(stderr, "the command did not end within %d s after the signal\n", seconds);
    return 0;
}

/* The interrupted run, then --resume, against an uninterrupted run. */
static void interrupt_and_resume(const interrupted *c)
{
    char ref[300], dir[300], log[400], outp[300], errp[300], args[2048];
    snprintf(ref, sizeof ref, "%s/%s_ref", tmp, c->name);
    snprintf(dir, sizeof dir, "%s/%s_int", tmp, c->name);
    snprintf(log, sizeof log, "%s/%s", dir, c->log);
    snprintf(outp, sizeof outp, "%s/%s.out", tmp, c->name);
    snprintf(errp, sizeof errp, "%s/%s.err", tmp, c->name);
    /* the uninterrupted run */
    CHECK_INT(run("%s %s %s " SLOW " --json --threads 2 --out %s", c->name, cfg, c->args, ref),
              0);
    char *ref_json = strip(out_buf);
    /* the interrupted one: signalled once its log has a first row */
    snprintf(args, sizeof args, "%s %s %s " SLOW " --json --threads %d --out %s", c->name, cfg,
             c->args, c->threads, dir);
    const pid_t pid = start(args, outp, errp);
    CHECK(pid > 0);
    if (pid <= 0) {
        free(ref_json);
        return;
    }
    const struct timespec pause = {0, 2000000}; /* 2 ms */
    int status = 0, exited = 0;
    long rows = 0;
    for (long i = 0; i < 60000 && !exited && rows < 1; i++) { /* at most 2 minutes */
        exited = waitpid(pid, &status, WNOHANG) == pid;
        rows = log_rows(log);
        if (rows < 1)
            nanosleep(&pause, NULL);
    }
    CHECK(!exited); /* still running when its first case was logged */
    if (!exited) {
        kill(pid, c->sig);
        if (c->sig2) { /* a second Ctrl-C: the command ends at once, by it */
            const struct timespec soon = {0, 20000000};
            nanosleep(&soon, NULL);
            kill(pid, c->sig2);
        }
        exited = wait_bounded(pid, &status, 120);
    }
    if (c->sig2 && exited && WIFSIGNALED(status)) {
        /* killed by the second signal (unless the running cases had ended
         * and the command exited within the 20 ms between the two, which
         * the checks below then take as a single signal): the log holds
         * the finished cases, possibly a torn last row, and --resume
         * completes the run to the uninterrupted one's results */
        CHECK_INT(WTERMSIG(status), c->sig2);
        CHECK(log_rows(log) >= 1 && log_rows(log) < c->total);
        CHECK_INT(run("%s %s %s " SLOW " --json --threads 1 --resume --out %s", c->name, cfg,
                      c->args, dir),
                  0);
        char *res = strip(out_buf);
        CHECK(ref_json && res && !strcmp(ref_json, res));
        char a[400], b[400];
        snprintf(a, sizeof a, "%s/%s", ref, c->result);
        snprintf(b, sizeof b, "%s/%s", dir, c->result);
        CHECK(same_file(a, b));
        free(res);
        free(ref_json);
        return;
    }
    CHECK(exited && WIFEXITED(status));
    if (WIFSIGNALED(status))
        fprintf(stderr, "%s: killed by signal %d\n", c->name, WTERMSIG(status));
    CHECK_INT(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 128 + c->sig);
    /* exactly the one line, with a count that is the log's */
    CHECK(slurp(errp, err_buf, sizeof err_buf) >= 0);
    long n = -1, total = -1;
    CHECK_INT(sscanf(err_buf, "interrupted after %ld of %ld cases", &n, &total), 2);
    char want[256];
    snprintf(want, sizeof want,
             "interrupted after %ld of %ld cases; run the same command with --resume to "
             "finish\n",
             n, total);
    CHECK(!strcmp(err_buf, want));
    if (strcmp(err_buf, want))
        fprintf(stderr, "%s: stderr was \"%s\"\n", c->name, err_buf);
    CHECK_INT(total, c->total);
    CHECK(n >= 1 && n < c->total);
    CHECK_INT(log_rows(log), n);
    /* nothing on stdout, no summary, no temporary file: the log and its
     * fingerprint alone */
    CHECK(slurp(outp, out_buf, sizeof out_buf) == 0);
    char files[512], expect[512];
    dir_files(dir, files, sizeof files);
    snprintf(expect, sizeof expect, "%s %s.fingerprint", c->log, c->log);
    CHECK(!strcmp(files, expect));
    if (strcmp(files, expect))
        fprintf(stderr, "%s: the directory holds \"%s\"\n", c->name, files);
    /* --resume reuses every logged case (each row verified by its checksum)
     * and ends with the uninterrupted run's results */
    CHECK_INT(run("%s %s %s " SLOW " --json --threads 1 --resume --out %s", c->name, cfg,
                  c->args, dir),
              0);
    char resumed[64];
    snprintf(resumed, sizeof resumed, "\"resumed\": %ld,", n);
    CHECK_STR_CONTAINS(out_buf, resumed);
    char *res_json = strip(out_buf);
    CHECK(ref_json && res_json && !strcmp(ref_json, res_json));
    char a[400], b[400];
    snprintf(a, sizeof a, "%s/%s", ref, c->result);
    snprintf(b, sizeof b, "%s/%s", dir, c->result);
    CHECK(same_file(a, b));
    snprintf(a, sizeof a, "%s/%s.fingerprint", ref, c->log);
    snprintf(b, sizeof b, "%s/%s.fingerprint", dir, c->log);
    CHECK(same_file(a, b));
    snprintf(a, sizeof a, "%s/%s", ref, c->log);
    char *la = sorted_log(a), *lb = sorted_log(log);
    CHECK(la && lb && !strcmp(la, lb)); /* the same rows, checksums included */
    CHECK_INT(log_rows(log), c->total);
    /* the text table says what was reused */
    CHECK_INT(run("%s %s %s " SLOW " --resume --out %s", c->name, cfg, c->args, dir), 0);
    snprintf(want, sizeof want, "(resumed: %ld of %ld cases reused)", c->total, c->total);
    CHECK_STR_CONTAINS(out_buf, want);
    free(la);
    free(lb);
    free(ref_json);
    free(res_json);
}

static void test_study_sigint(void)
{
    const interrupted c = {"study", "", "study_cases.csv", "study_summary.csv", STUDY_NJ,
                           SIGINT, 0, 2};
    interrupt_and_resume(&c);
}

static void test_sobol_sigterm(void)
{
    const interrupted c = {"sobol", "", "sobol_cases.csv", "sobol_indices.csv", SOBOL_NJ,
                           SIGTERM, 0, 1};
    interrupt_and_resume(&c);
}

static void test_scan_sigint_twice(void)
{
    const interrupted c = {"scan", "--speeds-kmh 20:140:2 --realizations 2",
                           "scan_cases.csv", "scan.csv", SCAN_NJ, SIGINT, SIGINT, 2};
    interrupt_and_resume(&c);
}

/* Without --out nothing is logged: the message says so instead of sending
 * the user to a --resume that would find nothing; still 143 for SIGTERM. */
static void test_interrupt_without_out(void)
{
    char args[1024], outp[300], errp[300];
    snprintf(outp, sizeof outp, "%s/noout.out", tmp);
    snprintf(errp, sizeof errp, "%s/noout.err", tmp);
    snprintf(args, sizeof args, "study %s " SLOW " --threads 1", cfg);
    const pid_t pid = start(args, outp, errp);
    CHECK(pid > 0);
    if (pid <= 0)
        return;
    /* no log to watch: the signal comes once the handlers are installed
     * (just before the cases start); the run is some seconds long */
    const struct timespec pause = {0, 2000000}; /* 2 ms */
    int status = 0, exited = 0, armed = 0;
    for (long i = 0; i < 60000 && !exited && !armed; i++) { /* at most 2 minutes */
        exited = waitpid(pid, &status, WNOHANG) == pid;
        armed = !exited && catches_signals(pid);
        if (!armed)
            nanosleep(&pause, NULL);
    }
    CHECK(armed);
    if (exited)
        return;
    kill(pid, SIGTERM);
    CHECK(wait_bounded(pid, &status, 120));
    CHECK_INT(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 143);
    CHECK(slurp(errp, err_buf, sizeof err_buf) >= 0);
    long n = -1, total = -1;
    CHECK_INT(sscanf(err_buf, "interrupted after %ld of %ld cases", &n, &total), 2);
    CHECK_INT(total, STUDY_NJ);
    CHECK(n >= 0 && n < STUDY_NJ);
    CHECK_STR_CONTAINS(err_buf, "nothing was logged (no --out DIR), so nothing can be resumed\n");
    CHECK(slurp(outp, out_buf, sizeof out_buf) == 0);
}

/* scan --resume needs --out, as study's does; a log of other options is
 * refused. */
static void test_scan_resume_usage(void)
{
    CHECK_INT(run("scan %s --speeds-kmh 20:140:20 --resume", cfg), 2);
    CHECK_STR_CONTAINS(err_buf, "--resume needs --out DIR");
    CHECK_INT(run("scan %s --speeds-kmh 20:140:20 --out %s/sr", cfg, tmp), 0);
    CHECK_INT(run("scan %s --speeds-kmh 20:140:10 --resume --out %s/sr", cfg, tmp), 2);
    CHECK_STR_CONTAINS(err_buf, "written by a different study");
    CHECK_INT(run("scan %s --speeds-kmh 20:140:20 --realizations 2 --resume --out %s/sr", cfg,
                  tmp),
              2);
    CHECK_INT(run("scan %s --speeds-kmh 20:140:20 --output moment.dynamic_max --resume --out "
                  "%s/sr",
                  cfg, tmp),
              2);
    CHECK_INT(run("scan %s --speeds 20:140:20 --resume --out %s/sr", cfg, tmp), 2);
    /* the same options: every case reused */
    CHECK_INT(run("scan %s --speeds-kmh 20:140:20 --resume --out %s/sr", cfg, tmp), 0);
    CHECK_STR_CONTAINS(out_buf, "(resumed: 7 of 7 cases reused)");
}

/* ---- the library's cancellation ----------------------------------------------- */

#define LIB_NJ 6

typedef struct raiser {
    atomic_int *flag;
    long calls, raise_at; /* raise the flag at this call */
} raiser;

static int raise_done(void *user, long job, const double *outputs, vbi_error *err)
{
    (void)job;
    (void)outputs;
    (void)err;
    raiser *r = user;
    if (++r->calls == r->raise_at)
        atomic_store(r->flag, SIGINT);
    return 0;
}

static void test_library_stop(void)
{
    vbi_error err;
    vbi_doc *doc;
    CHECK_INT(vbi_doc_load(cfg, &doc, &err), VBI_OK);
    vbi_case base;
    vbi_case_source src;
    CHECK_INT(vbi_doc_case_source(doc, &base, &src, &err), VBI_OK);
    vbi_job jobs[LIB_NJ];
    for (int j = 0; j < LIB_NJ; j++) {
        vbi_job_init(&jobs[j]);
        jobs[j].realization = j;
    }
    char out[1][VBI_OUTPUT_NAME_SIZE] = {"deflection.daf"};
    double res[LIB_NJ];
    atomic_int flag = 1;
    long completed = -1;
    raiser r = {&flag, 0, 0};
    vbi_jobs_config jc = {&src, jobs, LIB_NJ, (const char(*)[VBI_OUTPUT_NAME_SIZE])out, 1,
                          NULL, NULL, NULL, 1, raise_done, &r, &flag, &completed};
    /* raised before the run: no job starts */
    CHECK_INT(vbi_jobs_run(&jc, res, &err), VBI_INTERRUPTED);
    CHECK_INT(completed, 0);
    CHECK_INT(r.calls, 0);
    CHECK(!strcmp(err.msg, "interrupted after 0 of 6 cases"));
    /* jobs skipped (a resume) count as done */
    unsigned char skip[LIB_NJ] = {1, 0, 1, 0, 0, 0};
    jc.skip = skip;
    CHECK_INT(vbi_jobs_run(&jc, res, &err), VBI_INTERRUPTED);
    CHECK_INT(completed, 2);
    CHECK(!strcmp(err.msg, "interrupted after 2 of 6 cases"));
    jc.skip = NULL;
    /* raised by the second finished job, one thread: exactly two done */
    flag = 0;
    r.raise_at = 2;
    CHECK_INT(vbi_jobs_run(&jc, res, &err), VBI_INTERRUPTED);
    CHECK_INT(completed, 2);
    CHECK_INT(r.calls, 2);
    CHECK(!strcmp(err.msg, "interrupted after 2 of 6 cases"));
    /* two threads: the job the other thread runs finishes and is reported */
    flag = 0;
    r.calls = 0;
    jc.threads = 2;
    CHECK_INT(vbi_jobs_run(&jc, res, &err), VBI_INTERRUPTED);
    CHECK(completed >= 2 && completed <= 3);
    CHECK_INT(r.calls, completed);
    /* raised by the last job: nothing left undone, the run succeeded */
    flag = 0;
    r.calls = 0;
    r.raise_at = LIB_NJ;
    jc.threads = 1;
    CHECK_INT(vbi_jobs_run(&jc, res, &err), VBI_OK);
    CHECK_INT(completed, LIB_NJ);
    /* the drivers pass it on and return no result */
    flag = 1;
    vbi_study_params sp;
    CHECK_INT(vbi_doc_study(doc, &sp, &err), VBI_OK);
    vbi_study_run_opts opts = {1, NULL, NULL, NULL, NULL, NULL, &flag, &completed};
    vbi_study_result sr;
    CHECK_INT(vbi_study_run(&src, &sp, &opts, &sr, &err), VBI_INTERRUPTED);
    CHECK(!strcmp(err.msg, "interrupted after 0 of 126 cases"));
    CHECK(sr.results == NULL && sr.summary == NULL);
    vbi_study_params_free(&sp);
    vbi_sobol_params so;
    CHECK_INT(vbi_doc_sobol(doc, &so, &err), VBI_OK);
    vbi_sobol_result sor;
    CHECK_INT(vbi_sobol_run(&src, &so, &opts, &sor, &err), VBI_INTERRUPTED);
    CHECK(!strcmp(err.msg, "interrupted after 0 of 80 cases"));
    CHECK(sor.results == NULL && sor.indices == NULL);
    const double speeds[3] = {20, 25, 30};
    vbi_scan_result scr;
    CHECK_INT(vbi_scan_run(&src, speeds, 3, 2, NULL, 0, NULL, &opts, &scr, &err),
              VBI_INTERRUPTED);
    CHECK(!strcmp(err.msg, "interrupted after 0 of 6 cases"));
    CHECK(scr.stats == NULL);
    /* the status: its name, and not the input's fault */
    CHECK(!strcmp(vbi_status_name(VBI_INTERRUPTED), "INTERRUPTED"));
    CHECK(!vbi_status_is_input_error(VBI_INTERRUPTED));
    vbi_case_free(&base);
    vbi_doc_destroy(doc);
}

int main(void)
{
    if (!mkdtemp(tmp)) {
        fprintf(stderr, "mkdtemp: %s\n", strerror(errno));
        return 1;
    }
    write_configs();
    RUN(test_library_stop);
    RUN(test_study_sigint);
    RUN(test_sobol_sigterm);
    RUN(test_scan_sigint_twice);
    RUN(test_interrupt_without_out);
    RUN(test_scan_resume_usage);
    char rm[300];
    snprintf(rm, sizeof rm, "rm -rf %s", tmp);
    if (system(rm) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return harness_finish();
}
