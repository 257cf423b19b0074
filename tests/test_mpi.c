/* vbi-mpi under mpirun (issue 15): the files of study, sobol and scan are
 * byte for byte those of vbi --threads 1 on 2 and 3 ranks (oversubscribed on
 * this machine), a run killed part way resumes under mpirun to the same
 * bytes, an error in a job is reported once with its index and every rank
 * exits non-zero, and other commands are refused.
 *
 * Run only where make built build/vbi-mpi (VBI_MPI) and mpirun exists;
 * otherwise it says so and runs nothing. Open MPI is kept on the loopback
 * interface (shared memory and TCP over lo), so the test needs no network.
 * Files are compared as bytes on purpose: every number is written with
 * %.17g, so equal bytes are equal doubles, which is the claim under test. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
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

static char tmp[] = "/tmp/vbi_test_mpi_XXXXXX";
static char mpirun[512]; /* "timeout 300 mpirun [--allow-run-as-root] --oversubscribe" */
static char err_buf[1 << 16], out_buf[1 << 18];

static const char *vbi(void)
{
    const char *c = getenv("VBI_CLI");
    return c && *c ? c : "build/vbi";
}

static const char *vbi_mpi(void)
{
    const char *c = getenv("VBI_MPI");
    return c && *c ? c : NULL;
}

/* Run a shell command line (printf format) with stdout and stderr captured
 * in out_buf and err_buf; its exit status. */
static int sh(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static int sh(const char *fmt, ...)
{
    char line[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    int read_ok;
    const int st = capture(line, tmp, out_buf, sizeof out_buf, err_buf, sizeof err_buf, &read_ok);
    CHECK(read_ok);
    if (st != 0 && st != 2 && st != -1)
        fprintf(stderr, "%s: exit %d: %s", line, st, err_buf);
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

/* Every file of directory a is in b with the same bytes, and b has no other
 * file; how many files were compared (-1 when they differ). */
static int same_dirs(const char *a, const char *b)
{
    static char fa[1 << 20], fb[1 << 20];
    DIR *d = opendir(a);
    CHECK(d != NULL);
    if (!d)
        return -1;
    int n = 0, bad = 0;
    for (struct dirent *e; (e = readdir(d));) {
        if (e->d_name[0] == '.')
            continue;
        char pa[600], pb[600];
        snprintf(pa, sizeof pa, "%s/%s", a, e->d_name);
        snprintf(pb, sizeof pb, "%s/%s", b, e->d_name);
        const long la = slurp(pa, fa, sizeof fa), lb = slurp(pb, fb, sizeof fb);
        if (la < 0 || la != lb || memcmp(fa, fb, (size_t)la) != 0) {
            fprintf(stderr, "%s and %s differ (%ld and %ld bytes)\n", pa, pb, la, lb);
            bad = 1;
        }
        n++;
    }
    closedir(d);
    int nb = 0;
    d = opendir(b);
    for (struct dirent *e; d && (e = readdir(d));)
        nb += e->d_name[0] != '.';
    if (d)
        closedir(d);
    if (nb != n) {
        fprintf(stderr, "%s has %d files, %s has %d\n", a, n, b, nb);
        bad = 1;
    }
    return bad ? -1 : n;
}

/* Lines of stderr that are vbi's error lines (mpirun adds its own text). */
static int error_lines(const char *s, const char *needle)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, "vbi: error: ")); p++)
        if (p == s || p[-1] == '\n') {
            const char *e = strchr(p, '\n');
            const size_t len = e ? (size_t)(e - p) : strlen(p);
            char line[2048];
            snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1),
                     p);
            n += strstr(line, needle) != NULL;
        }
    return n;
}

/* ---- configurations ------------------------------------------------------ */

/* The seed case made cheap (dt 2 ms, 10 m run-up, 0.2 s free vibration) with
 * a study, a Sobol block and, for the failure, a road profile file that
 * covers a run-up of 10 m but not 30 m. */
#define CASE(ROAD)                                                                          \
    "\"bridge\": {\"spans\": [50.0], \"elements_per_span\": 40, \"EI\": 5.3e10,\n"          \
    "  \"mass_per_length\": 3600, \"damping\": {\"ratio\": 0.02, \"modes\": [1, 2]}},\n"    \
    "\"vehicle\": {\"bodies\": [{\"name\": \"body\", \"mass\": 22000,\n"                    \
    "    \"pitch_inertia\": 9.0e4, \"x\": 2.75}],\n"                                         \
    "  \"axles\": [{\"x\": 0.0, \"mass\": 1500, \"tyre_k\": 3.5e6,\n"                       \
    "      \"suspension\": {\"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4}},\n"            \
    "    {\"x\": 5.5, \"mass\": 1500, \"tyre_k\": 3.5e6,\n"                                  \
    "      \"suspension\": {\"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4}}]},\n"          \
    "\"road\": " ROAD ",\n"                                                                  \
    "\"analysis\": {\"speed_kmh\": 80, \"dt\": 0.002, \"solver\": \"modal\", \"modes\": 10,\n" \
    "  \"free_vibration\": 0.2},\n"                                                         \
    "\"output\": {\"points\": [25.0], \"histories\": false}"
#define RANDOM_ROAD                                                                         \
    "{\"class\": \"B\", \"seed\": 1, \"moving_average\": 0.24, \"approach_length\": 10.0}"

static char study_cfg[300], fail_cfg[300];

/* 7 speeds x 3 classes x 6 realisations = 126 jobs. */
#define STUDY_NJ 126

static void write_configs(void)
{
    snprintf(study_cfg, sizeof study_cfg, "%s/study.json", tmp);
    write_file(study_cfg,
               "{\n" CASE(RANDOM_ROAD) ",\n"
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
    /* The profile covers x = -20 .. 100 m: a run-up of 30 m (plus the 5.5 m
     * wheelbase) starts outside it, so job 2 (speed 20, run-up 30) fails
     * when it is run, after jobs 0 and 1 succeeded. */
    char prof[300];
    snprintf(prof, sizeof prof, "%s/profile.csv", tmp);
    FILE *f = fopen(prof, "w");
    CHECK(f != NULL);
    if (f) {
        fputs("x_m,elevation_m\n", f);
        for (int i = 0; i <= 240; i++)
            fprintf(f, "%.2f,%.4f\n", -20 + 0.5 * i, 0.001 * ((i * 7) % 5));
        fclose(f);
    }
    snprintf(fail_cfg, sizeof fail_cfg, "%s/fail.json", tmp);
    write_file(fail_cfg,
               "{\n" CASE("{\"file\": \"profile.csv\", \"approach_length\": 5.0}") ",\n"
               "\"study\": {\"grid\": {\"analysis.speed_kmh\": [20, 40, 60, 80],\n"
               "    \"road.approach_length\": [5, 10, 30, 15]},\n"
               "  \"realizations\": 1, \"outputs\": [\"deflection.daf\"]}\n}\n");
}

/* ---- same files as one thread -------------------------------------------- */

/* `vbi ARGS --threads 1 --out REF`, then on 2 ranks (one thread each) and 3
 * ranks (two threads each, threads inside ranks) the same command line with
 * --out elsewhere: the same files. */
static void check_same(const char *name, const char *args)
{
    CHECK_INT(sh("%s %s --threads 1 --out %s/%s_ref", vbi(), args, tmp, name), 0);
    for (int np = 2; np <= 3; np++) {
        CHECK_INT(sh("%s -np %d %s %s --threads %d --out %s/%s_np%d", mpirun, np, vbi_mpi(),
                     args, np - 1, tmp, name, np),
                  0);
        CHECK_INT(error_lines(err_buf, ""), 0);
        char ref[400], got[400];
        snprintf(ref, sizeof ref, "%s/%s_ref", tmp, name);
        snprintf(got, sizeof got, "%s/%s_np%d", tmp, name, np);
        const int n = same_dirs(ref, got);
        CHECK(n >= 1);
        if (n < 1)
            fprintf(stderr, "%s on %d ranks: files differ from vbi --threads 1\n", name, np);
    }
}

static void test_study_same_files(void)
{
    char args[400];
    snprintf(args, sizeof args, "study %s", study_cfg);
    check_same("study", args);
}

static void test_sobol_same_files(void)
{
    char args[400];
    snprintf(args, sizeof args, "sobol %s", study_cfg);
    check_same("sobol", args);
}

static void test_scan_same_files(void)
{
    char args[400];
    snprintf(args, sizeof args, "scan %s --speeds-kmh 20:140:4 --realizations 2", study_cfg);
    check_same("scan", args);
}

/* ---- a killed run resumes ------------------------------------------------- */

/* Parent pid and command name of a process from /proc; 0 if it is gone. */
static int proc_info(long pid, long *ppid, char *comm, size_t size)
{
    char path[64], buf[512];
    snprintf(path, sizeof path, "/proc/%ld/stat", pid);
    if (slurp(path, buf, sizeof buf) < 0)
        return 0;
    /* "pid (comm) state ppid ...": the comm may hold spaces */
    const char *open_ = strchr(buf, '('), *close_ = strrchr(buf, ')');
    char state;
    if (!open_ || !close_ || sscanf(close_ + 1, " %c %ld", &state, ppid) != 2)
        return 0;
    snprintf(comm, size, "%.*s", (int)(close_ - open_ - 1), open_ + 1);
    return 1;
}

/* The vbi-mpi processes below `top` (timeout -> mpirun -> ranks), at most max. */
static int ranks_below(pid_t top, pid_t *out, int max)
{
    long tree[64];
    int nt = 0, n = 0;
    tree[nt++] = top;
    for (int grew = 1; grew;) {
        grew = 0;
        DIR *d = opendir("/proc");
        for (struct dirent *e; d && (e = readdir(d));) {
            const long pid = strtol(e->d_name, NULL, 10);
            long pp;
            char comm[64];
            if (pid <= 0 || !proc_info(pid, &pp, comm, sizeof comm))
                continue;
            int parent_in = 0, known = 0;
            for (int i = 0; i < nt; i++) {
                parent_in |= tree[i] == pp;
                known |= tree[i] == pid;
            }
            if (!parent_in || known || nt >= 64)
                continue;
            tree[nt++] = pid;
            grew = 1;
            if (!strcmp(comm, "vbi-mpi") && n < max)
                out[n++] = (pid_t)pid;
        }
        if (d)
            closedir(d);
    }
    return n;
}

/* The study with finer steps (about 126 x 40 ms on one core here) started
 * on two ranks, every rank SIGKILLed once 10 rows are logged (as a node or
 * a batch system kills them), then resumed on three ranks: the files of one
 * uninterrupted thread. */
static void test_killed_run_resumes(void)
{
    static const char sets[] =
        "--set analysis.dt=0.0005 --set road.approach_length=100 --set analysis.free_vibration=1";
    CHECK_INT(sh("%s study %s %s --threads 1 --out %s/kill_ref", vbi(), study_cfg, sets, tmp),
              0);
    char dir[300], log[400], cmd[2048];
    snprintf(dir, sizeof dir, "%s/kill", tmp);
    snprintf(log, sizeof log, "%s/study_cases.csv", dir);
    snprintf(cmd, sizeof cmd, "exec %s -np 2 %s study %s %s --threads 1 --out %s >/dev/null 2>&1",
             mpirun, vbi_mpi(), study_cfg, sets, dir);
    const pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid < 0)
        return;
    if (pid == 0) {
        /* in its own process group, so that nothing else gets the signals */
        setpgid(0, 0);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    const struct timespec pause = {0, 5000000}; /* 5 ms */
    long rows = 0;
    int status = 0, exited = 0;
    for (int i = 0; i < 24000 && !exited; i++) { /* at most 2 minutes */
        exited = waitpid(pid, &status, WNOHANG) == pid;
        rows = log_rows(log);
        if (rows >= 10)
            break;
        nanosleep(&pause, NULL);
    }
    pid_t ranks[16];
    const int nr = exited ? 0 : ranks_below(pid, ranks, 16);
    for (int i = 0; i < nr; i++)
        kill(ranks[i], SIGKILL);
    if (!exited)
        waitpid(pid, &status, 0);
    CHECK_INT(nr, 2);
    CHECK(!(WIFEXITED(status) && WEXITSTATUS(status) == 0)); /* it did not finish */
    rows = log_rows(log);
    CHECK(rows >= 10 && rows < STUDY_NJ);
    if (!(rows < STUDY_NJ))
        fprintf(stderr, "the run finished before it could be killed (%ld rows)\n", rows);
    CHECK_INT(sh("%s -np 3 %s study %s %s --threads 1 --resume --json --out %s", mpirun,
                 vbi_mpi(), study_cfg, sets, dir),
              0);
    /* every complete row was taken from the log (a torn last one is run again) */
    char want[64];
    snprintf(want, sizeof want, "\"resumed\": %ld,", rows);
    CHECK(strstr(out_buf, want) != NULL);
    if (!strstr(out_buf, want))
        fprintf(stderr, "resumed %.40s, expected %ld\n", strstr(out_buf, "\"resumed\""), rows);
    char ref[400];
    snprintf(ref, sizeof ref, "%s/kill_ref", tmp);
    CHECK(same_dirs(ref, dir) == 3);
}

/* ---- an interrupted run ------------------------------------------------------ */

/* Start `cmd` (a shell command line, exec'ed) in its own process group;
 * its pid. */
static pid_t start_group(const char *cmd)
{
    const pid_t pid = fork();
    if (pid == 0) {
        setpgid(0, 0); /* nothing else gets the signals */
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return pid;
}

/* Wait until `log` has a row while pid runs (at most 2 minutes); whether it
 * still runs. */
static int wait_first_row(pid_t pid, const char *log, int *status)
{
    const struct timespec pause = {0, 2000000}; /* 2 ms */
    for (long i = 0; i < 60000; i++) {
        if (waitpid(pid, status, WNOHANG) == pid)
            return 0;
        if (log_rows(log) >= 1)
            return 1;
        nanosleep(&pause, NULL);
    }
    return 1;
}

/* Wait for pid at most 2 minutes, then kill it and the ranks. */
static void wait_end(pid_t pid, int *status, const pid_t *ranks, int nr)
{
    const struct timespec pause = {0, 5000000};
    for (long i = 0; i < 24000; i++) {
        if (waitpid(pid, status, WNOHANG) == pid)
            return;
        nanosleep(&pause, NULL);
    }
    fprintf(stderr, "vbi-mpi did not end within 2 minutes of the signal\n");
    for (int i = 0; i < nr; i++)
        kill(ranks[i], SIGKILL);
    kill(pid, SIGKILL);
    waitpid(pid, status, 0);
}

/* The interrupted run's stderr: the one line of rank 0, its count equal to
 * the log's rows, of `nj` cases; the count. */
static long check_interrupted_line(const char *errp, const char *log, long nj)
{
    CHECK(slurp(errp, err_buf, sizeof err_buf) >= 0);
    int lines = 0;
    long n = -1, total = -1;
    for (const char *p = err_buf; (p = strstr(p, "interrupted after ")); p++)
        if (p == err_buf || p[-1] == '\n') {
            lines++;
            CHECK_INT(sscanf(p, "interrupted after %ld of %ld cases", &n, &total), 2);
            char want[200];
            snprintf(want, sizeof want,
                     "interrupted after %ld of %ld cases; run the same command with --resume "
                     "to finish\n",
                     n, total);
            CHECK(!strncmp(p, want, strlen(want)));
        }
    CHECK_INT(lines, 1);
    if (lines != 1)
        fprintf(stderr, "stderr of the interrupted run: %s\n", err_buf);
    CHECK_INT(total, nj);
    CHECK(n >= 1 && n < nj);
    CHECK_INT(log_rows(log), n);
    return n;
}

/* The MPI rank of vbi-mpi process pid (OMPI_COMM_WORLD_RANK in its
 * environment), or -1. */
static int rank_of(pid_t pid)
{
    char path[64], env[1 << 15];
    snprintf(path, sizeof path, "/proc/%ld/environ", (long)pid);
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    const size_t n = fread(env, 1, sizeof env - 1, f);
    fclose(f);
    env[n] = '\0';
    for (size_t i = 0; i < n; i += strlen(env + i) + 1)
        if (!strncmp(env + i, "OMPI_COMM_WORLD_RANK=", 21))
            return atoi(env + i + 21);
    return -1;
}

/* The interrupted directory resumed on two ranks: every logged case reused,
 * the files of one uninterrupted thread (in `ref`). */
static void check_resumes(const char *sets, const char *dir, long n, const char *ref)
{
    CHECK_INT(sh("%s -np 2 %s study %s %s --threads 1 --resume --json --out %s", mpirun,
                 vbi_mpi(), study_cfg, sets, dir),
              0);
    char want[64];
    snprintf(want, sizeof want, "\"resumed\": %ld,", n);
    CHECK_STR_CONTAINS(out_buf, want);
    CHECK(same_dirs(ref, dir) == 3);
}

/* SIGTERM to every rank, as a batch system stops a job (scancel, a time
 * limit): rank 0 hands out no more cases, the running ones finish, rank 0
 * prints the line, every rank exits 143 and so does mpirun. Then SIGINT to
 * mpirun, as Ctrl-C at a terminal: Open MPI 4's mpirun waits
 * odls_base_sigkill_timeout (1 s), sends the ranks SIGTERM, SIGKILL after as
 * long again, and exits 1 itself; the ranks stop the same way (a case here
 * takes tens of milliseconds, well within that second). Both resume to the
 * uninterrupted files. The second run is longer (252 cases of a finer step,
 * some seconds on two ranks): it must outlast mpirun's second of delay.
 * Last, SIGTERM to rank 1 alone: it tells rank 0 with its next request, and
 * rank 0 stops and reports as if it had the signal itself. */
static void test_interrupted_run(void)
{
    static const char *const sets_of[2] = {
        "--set analysis.dt=0.0005 --set road.approach_length=100 --set analysis.free_vibration=1",
        "--set analysis.dt=0.0002 --set road.approach_length=100 --set analysis.free_vibration=1 "
        "--set study.realizations=12"};
    const long nj_of[2] = {STUDY_NJ, 7 * 3 * 12};
    const char *const how[3] = {"ranks", "mpirun", "rank1"};
    for (int k = 0; k < 3; k++) {
        const char *sets = sets_of[k == 1];
        char ref[400];
        snprintf(ref, sizeof ref, "%s/kill_ref", tmp); /* test_killed_run_resumes's */
        if (k == 1) {
            snprintf(ref, sizeof ref, "%s/int_ref", tmp);
            CHECK_INT(sh("%s study %s %s --threads 1 --out %s", vbi(), study_cfg, sets, ref), 0);
        }
        char dir[300], log[400], errp[300], cmd[2048];
        snprintf(dir, sizeof dir, "%s/int_%s", tmp, how[k]);
        snprintf(log, sizeof log, "%s/study_cases.csv", dir);
        snprintf(errp, sizeof errp, "%s/int_%s.err", tmp, how[k]);
        /* mpirun itself (no timeout in front) gets the signal of k = 1 */
        snprintf(cmd, sizeof cmd,
                 "exec %s %s--oversubscribe -np 2 %s study "
                 "%s %s --threads 1 --out %s >/dev/null 2>%s",
                 "mpirun", geteuid() == 0 ? "--allow-run-as-root " : "", vbi_mpi(), study_cfg,
                 sets, dir, errp);
        const pid_t pid = start_group(cmd);
        CHECK(pid > 0);
        if (pid <= 0)
            return;
        int status = 0;
        const int running = wait_first_row(pid, log, &status);
        CHECK(running);
        pid_t ranks[16];
        const int nr = running ? ranks_below(pid, ranks, 16) : 0;
        CHECK_INT(nr, 2);
        if (k == 0)
            for (int i = 0; i < nr; i++)
                kill(ranks[i], SIGTERM);
        else if (k == 2)
            for (int i = 0; i < nr; i++)
                if (rank_of(ranks[i]) == 1)
                    kill(ranks[i], SIGTERM);
        if (k == 1 && running)
            kill(pid, SIGINT);
        if (running)
            wait_end(pid, &status, ranks, nr);
        CHECK(WIFEXITED(status));
        /* mpirun's own status after Ctrl-C is Open MPI's choice (1 in 4.1,
         * not promised): any failure status; the ranks' 143 otherwise */
        if (k == 1)
            CHECK(WIFEXITED(status) && WEXITSTATUS(status) != 0);
        else
            CHECK_INT(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 143);
        const long n = check_interrupted_line(errp, log, nj_of[k == 1]);
        if (n >= 1)
            check_resumes(sets, dir, n, ref);
    }
}

/* ---- errors ---------------------------------------------------------------- */

/* Job 2 fails on whichever rank runs it: one error line naming job 2, every
 * rank exits 2, and the log holds jobs 0 and 1 as with one thread. */
static void test_job_error_once(void)
{
    CHECK_INT(sh("%s study %s --threads 1 --out %s/fail_ref", vbi(), fail_cfg, tmp), 2);
    /* vbi's one error line */
    char ref_err[2048];
    const char *nl = strchr(err_buf, '\n');
    size_t len = nl ? (size_t)(nl - err_buf) : strlen(err_buf);
    len = len < sizeof ref_err ? len : sizeof ref_err - 1;
    memcpy(ref_err, err_buf, len);
    ref_err[len] = '\0';
    CHECK_STR_CONTAINS(ref_err, "vbi: error: job 2 (");
    /* each rank through a shell that keeps its exit status, mpirun told not
     * to kill the others when the first exits non-zero (it then exits 0
     * itself: the ranks' own statuses are what is checked) */
    (void)sh("OMPI_MCA_orte_abort_on_non_zero_status=0 %s -np 3 sh -c "
             "'%s \"$@\"; r=$?; echo $r > %s/rc.$OMPI_COMM_WORLD_RANK; exit $r' "
             "sh study %s --threads 1 --out %s/fail_np3",
             mpirun, vbi_mpi(), tmp, fail_cfg, tmp);
    CHECK_INT(error_lines(err_buf, ""), 1);
    CHECK_INT(error_lines(err_buf, "vbi: error: job 2 ("), 1);
    CHECK_STR_CONTAINS(err_buf, ref_err); /* the very line of vbi */
    for (int r = 0; r < 3; r++) {
        char path[300], buf[16];
        snprintf(path, sizeof path, "%s/rc.%d", tmp, r);
        CHECK(slurp(path, buf, sizeof buf) > 0);
        CHECK_INT(atoi(buf), 2);
    }
    char a[400], b[400];
    snprintf(a, sizeof a, "%s/fail_ref", tmp);
    snprintf(b, sizeof b, "%s/fail_np3", tmp);
    CHECK(same_dirs(a, b) == 2); /* the log and its fingerprint */
}

/* An error of rank 0 alone (nothing to resume: rank 0 owns the log) reaches
 * the ranks waiting for jobs: one line, exit 2. Other commands are refused
 * in one line. */
static void test_refusals(void)
{
    CHECK_INT(sh("%s -np 2 %s study %s --resume --out %s/none", mpirun, vbi_mpi(), study_cfg,
                 tmp),
              2);
    CHECK_INT(error_lines(err_buf, ""), 1);
    CHECK_INT(error_lines(err_buf, "nothing to resume"), 1);
    CHECK_INT(sh("%s -np 2 %s run %s", mpirun, vbi_mpi(), study_cfg), 2);
    CHECK_INT(error_lines(err_buf, ""), 1);
    CHECK_INT(error_lines(err_buf, "vbi-mpi runs scan, study and sobol"), 1);
    CHECK_INT(sh("%s -np 2 %s study %s --threads 0", mpirun, vbi_mpi(), study_cfg), 2);
    CHECK_INT(error_lines(err_buf, "--threads"), 1);
}

int main(void)
{
    if (!vbi_mpi() || system("command -v mpirun >/dev/null 2>&1") != 0) {
        printf("test_mpi: skipped: %s\n",
               vbi_mpi() ? "no mpirun" : "build/vbi-mpi not built (no mpicc)");
        return harness_finish();
    }
    if (!mkdtemp(tmp)) {
        fprintf(stderr, "mkdtemp: %s\n", strerror(errno));
        return 1;
    }
    /* loopback only: shared memory, and TCP over lo for what is left */
    setenv("OMPI_MCA_btl", "self,vader,tcp", 1);
    setenv("OMPI_MCA_btl_tcp_if_include", "lo", 1);
    setenv("OMPI_MCA_oob_tcp_if_include", "lo", 1);
    /* a hung run fails the test instead of the whole make test */
    snprintf(mpirun, sizeof mpirun, "timeout 300 mpirun %s--oversubscribe",
             geteuid() == 0 ? "--allow-run-as-root " : "");
    write_configs();
    RUN(test_study_same_files);
    RUN(test_sobol_same_files);
    RUN(test_scan_same_files);
    RUN(test_killed_run_resumes);
    RUN(test_interrupted_run);
    RUN(test_job_error_once);
    RUN(test_refusals);
    char rm[300];
    snprintf(rm, sizeof rm, "rm -rf %s", tmp);
    if (system(rm) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return harness_finish();
}
