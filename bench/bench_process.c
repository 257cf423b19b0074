/* The command as a whole process (VBI_CLI, default build/vbi), each figure
 * the minimum over interleaved repetitions (A B A B ...: a drift of the
 * shared machine's speed falls on both alike):
 *   goal 1: `vbi run` of the seed case without --out against the same run
 *           with output.histories=false, CPU time (user + system);
 *   goal 5: the 121-speed scan (20:140:1 km/h) on 2 threads against 1, wall
 *           time from fork to exit (the BLAS pool of a fresh process shows
 *           here, not in a process that already ran for a while);
 *   goal 6: `vbi run` of the seed case against the process floor
 *           `vbi --version`, CPU time, the same binary (wall time beside).
 * Ratios of CPU times are the median over the pairs of A's over B's (one
 * lucky fast run of either does not decide them); the speed-up is the ratio
 * of the minima (what two cores can do). The 1-minute load average is
 * printed with each: the machine is shared. */
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench.h"

typedef struct {
    double wall, cpu;
} cost;

static double children_cpu(void)
{
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
           (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
}

/* Run args (NULL-terminated; stdout and stderr to /dev/null): its wall time
 * from fork to exit and its CPU time (user + system, every thread); exits
 * if it fails. */
static cost spawn(const char *const args[])
{
    char *argv[16];
    int n = 0;
    for (; args[n] && n < 15; n++)
        argv[n] = strdup(args[n]);
    argv[n] = NULL;
    const double cpu0 = children_cpu();
    const double t0 = bench_now();
    const pid_t pid = fork();
    if (pid < 0) {
        perror("bench: fork");
        exit(1);
    }
    if (pid == 0) {
        const int fd = open("/dev/null", O_WRONLY);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    int status;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr, "bench: %s %s failed\n", argv[0], argv[1]);
        exit(1);
    }
    cost c;
    c.wall = bench_now() - t0;
    c.cpu = children_cpu() - cpu0;
    for (int i = 0; i < n; i++)
        free(argv[i]);
    return c;
}

/* Minimum and median of A and B over n interleaved pairs, and the median
 * of the pairs' CPU-time ratios. */
typedef struct {
    double wall_min, cpu_min, wall_med, cpu_med;
    double cpu_ratio_med;  /* median over the pairs of this CPU time / the other's */
    double wall_ratio_med; /* the same of the wall times */
} summary;

static void pair(const char *const a[], const char *const b[], int n, summary *sa, summary *sb)
{
    double *w[2], *u[2], *q = malloc(sizeof(double) * (size_t)n);
    double *qw = malloc(sizeof(double) * (size_t)n);
    if (!q || !qw)
        exit(1);
    for (int k = 0; k < 2; k++) {
        w[k] = malloc(sizeof(double) * (size_t)n);
        u[k] = malloc(sizeof(double) * (size_t)n);
        if (!w[k] || !u[k])
            exit(1);
    }
    spawn(a); /* warm the page cache */
    spawn(b);
    for (int i = 0; i < n; i++) {
        const cost ca = spawn(a), cb = spawn(b);
        w[0][i] = ca.wall;
        u[0][i] = ca.cpu;
        w[1][i] = cb.wall;
        u[1][i] = cb.cpu;
        q[i] = ca.cpu / cb.cpu;
        qw[i] = ca.wall / cb.wall;
    }
    sa->cpu_ratio_med = bench_median(q, n);
    sb->cpu_ratio_med = 1 / sa->cpu_ratio_med;
    sa->wall_ratio_med = bench_median(qw, n);
    sb->wall_ratio_med = 1 / sa->wall_ratio_med;
    free(q);
    free(qw);
    summary *s[2] = {sa, sb};
    for (int k = 0; k < 2; k++) {
        s[k]->wall_med = bench_median(w[k], n); /* sorts */
        s[k]->cpu_med = bench_median(u[k], n);
        s[k]->wall_min = w[k][0];
        s[k]->cpu_min = u[k][0];
        free(w[k]);
        free(u[k]);
    }
}

static void show(const char *what, const summary *s)
{
    printf("  %-44s wall min %7.2f ms (median %7.2f)  CPU min %7.2f ms (median %7.2f)\n", what,
           1e3 * s->wall_min, 1e3 * s->wall_med, 1e3 * s->cpu_min, 1e3 * s->cpu_med);
}

int main(void)
{
    const char *env = getenv("VBI_CLI");
    const char *cli = env ? env : "build/vbi";
    summary a, b;

    printf("vbi run configs/seed.json: histories only when written (load %.2f)\n", bench_load());
    const char *run[] = {cli, "run", "configs/seed.json", NULL};
    const char *off[] = {cli, "run", "configs/seed.json", "--set", "output.histories=false", NULL};
    pair(run, off, 30, &a, &b);
    show("without --out", &a);
    show("with output.histories=false", &b);
    printf("  CPU-time ratio: median over the pairs %.3f, of the minima %.3f\n", a.cpu_ratio_med,
           a.cpu_min / b.cpu_min);
    bench_figure("run_without_out_vs_histories_off", a.cpu_ratio_med, "x", "<=", 1.10);

    printf("\nthe process floor (load %.2f)\n", bench_load());
    const char *ver[] = {cli, "--version", NULL};
    pair(run, ver, 50, &a, &b);
    show("vbi run configs/seed.json", &a);
    show("vbi --version", &b);
    /* The figure is the ratio of CPU times (user + system, all threads):
     * the process is single-threaded, so on an idle machine it is its wall
     * time less the waits, and on a shared one it is not inflated by the
     * time spent waiting for a core. */
    printf("  CPU-time ratio: median over the pairs %.3f, of the minima %.3f; wall-time ratio of "
           "the minima %.3f\n",
           a.cpu_ratio_med, a.cpu_min / b.cpu_min, a.wall_min / b.wall_min);
    bench_figure("run_seed_vs_process_floor", a.cpu_ratio_med, "x", "<=", 2.5);

    printf("\n121-speed scan of the seed case, whole process (load %.2f)\n", bench_load());
    const char *s1[] = {cli, "scan", "configs/seed.json", "--speeds-kmh", "20:140:1", "--threads", "1", NULL};
    const char *s2[] = {cli, "scan", "configs/seed.json", "--speeds-kmh", "20:140:1", "--threads", "2", NULL};
    /* 15 pairs: the two vCPUs' speed drifts with the host's other work
     * (the same 2-thread scan has taken 0.29-0.41 s in one minute), so the
     * minimum needs enough draws to find the quiet moments; the median of
     * the pairs' ratios is printed beside it. */
    pair(s1, s2, 15, &a, &b);
    show("--threads 1", &a);
    show("--threads 2", &b);
    printf("  speed-up: ratio of the minima %.3f, median of the pairs' wall-time ratios %.3f\n",
           a.wall_min / b.wall_min, a.wall_ratio_med);
    printf("  load average after: %.2f (the speed-up needs two idle cores)\n", bench_load());
    bench_figure("scan121_two_thread_speedup", a.wall_min / b.wall_min, "x", ">=", 1.9);
    return 0;
}
