/* The command as a whole process (VBI_CLI, default build/vbi), each figure
 * the minimum over interleaved repetitions (A B A B ...: a drift of the
 * shared machine's speed falls on both alike):
 *   goal 1: `vbi run` of the seed case without --out against the same run
 *           with output.histories=false, CPU time (user + system);
 *   goal 5: the 121-speed scan (20:140:1 km/h) on 2 threads against 1, wall
 *           time from fork to exit (the BLAS pool of a fresh process shows
 *           here, not in a process that already ran for a while), each run
 *           bracketed by bench_probe on both vCPUs (see scan_pairs);
 *   goal 6: `vbi run` of the seed case against the process floor
 *           `vbi --version`, CPU time, the same binary (wall time beside).
 * Ratios of CPU times are the median over the pairs of A's over B's (one
 * lucky fast run of either does not decide them); the speed-up is a ratio
 * of minima (what two cores can do). The 1-minute load average is printed
 * with each: the machine is shared. */
#define _GNU_SOURCE
#include <fcntl.h>
#include <math.h>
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

static pid_t start(char *const argv[])
{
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
    return pid;
}

static void finish(pid_t pid, char *const argv[])
{
    int status;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr, "bench: %s %s failed\n", argv[0], argv[1]);
        exit(1);
    }
}

/* Run args and, if other is not NULL, other at the same time (each
 * NULL-terminated; stdout and stderr to /dev/null): the wall time from the
 * first fork to the last exit and the CPU time (user + system, every
 * thread of both); exits if one fails. */
static cost spawn2(const char *const args[], const char *const other[])
{
    char *argv[2][16];
    int n[2] = {0, 0};
    const char *const *cmd[2] = {args, other};
    for (int k = 0; k < 2 && cmd[k]; k++) {
        for (; cmd[k][n[k]] && n[k] < 15; n[k]++)
            argv[k][n[k]] = strdup(cmd[k][n[k]]);
        argv[k][n[k]] = NULL;
    }
    const double cpu0 = children_cpu();
    const double t0 = bench_now();
    const pid_t a = start(argv[0]);
    const pid_t b = other ? start(argv[1]) : -1;
    finish(a, argv[0]);
    if (other)
        finish(b, argv[1]);
    cost c;
    c.wall = bench_now() - t0;
    c.cpu = children_cpu() - cpu0;
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < n[k]; i++)
            free(argv[k][i]);
    return c;
}

/* Run args alone (see spawn2). */
static cost spawn(const char *const args[]) { return spawn2(args, NULL); }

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

/* CPU time (s) all processes spent so far, from /proc/stat's first line
 * (user, nice, system, irq, softirq; ticks of sysconf(_SC_CLK_TCK)); NAN if
 * unreadable. */
static double machine_busy(void)
{
    unsigned long long v[8] = {0};
    FILE *f = fopen("/proc/stat", "r");
    if (!f)
        return NAN;
    const int n = fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2],
                         &v[3], &v[4], &v[5], &v[6], &v[7]);
    fclose(f);
    if (n != 8)
        return NAN;
    return (double)(v[0] + v[1] + v[2] + v[5] + v[6]) / (double)sysconf(_SC_CLK_TCK);
}

/* The kinds of timed scan: the goal's two, and a control that shares
 * nothing of ours between its halves. */
enum { K_ONE, K_TWO, K_SPLIT, K_N };
static const char *const kind_name[K_N] = {"1", "2", "split"};

/* One timed scan and its calibration: bench_probe on cpu 0 and 1 just
 * before and just after (s), and the CPU time other processes took while
 * it ran (s): the machine's busy time less the scan's own. */
typedef struct scan_run {
    int kind;
    cost c;
    double probe[4]; /* cpu0, cpu1 before; cpu0, cpu1 after */
    double foreign;
} scan_run;

/* At most this share of one CPU taken by other processes during a run
 * (foreign / wall) for the run to count as on two idle vCPUs: /proc/stat
 * counts in 10 ms ticks, sampled per CPU, so a scan of 0.3-1 s reads up to
 * about 20 ms of others' time that is not there; 0.1 of 0.3 s is 30 ms. */
#define FOREIGN_MAX 0.1

static int idle_meanwhile(const scan_run *r) { return r->foreign <= FOREIGN_MAX * r->c.wall; }

/* All four probes at one level, fast or slow: bound is bench_level_bound
 * of the session's probes. */
static int one_level(const double *p, double bound)
{
    int fast = 0;
    for (int i = 0; i < 4; i++)
        fast += bench_speed_level(&p[i], 1, bound);
    return fast == 0 || fast == 4;
}

/* 0 if both vCPUs were at the session's fast level before and after
 * (bench.h), 1 if both were at the slow one, and no other process took
 * more than FOREIGN_MAX of a CPU meanwhile; else -1. A decision on the
 * calibration alone, never on the scan's own time. */
static int run_level(const scan_run *r, double bound)
{
    if (!idle_meanwhile(r) || !one_level(r->probe, bound))
        return -1;
    return bench_speed_level(r->probe, 4, bound) ? 0 : 1;
}

/* The level bound of the first n runs' probes (bench_level_bound). */
static double runs_bound(const scan_run *runs, int n)
{
    double *p = malloc(sizeof(double) * 4 * (size_t)(n > 0 ? n : 1));
    if (!p)
        exit(1);
    for (int i = 0; i < n; i++)
        memcpy(p + 4 * i, runs[i].probe, sizeof runs[i].probe);
    const double b = bench_level_bound(p, 4 * n);
    free(p);
    return b;
}

/* s0 + s1: each vCPU's speed relative to the fast level (t_ref, the
 * session's least probe), from the mean of its probes before and after. */
static double speed_sum(const scan_run *r, double t_ref)
{
    return 2 * t_ref / (r->probe[0] + r->probe[2]) + 2 * t_ref / (r->probe[1] + r->probe[3]);
}

static void probe_both(double *p)
{
    p[0] = bench_probe(0);
    p[1] = bench_probe(1);
}

/* Goal 5. This virtual machine's two vCPUs each run at one of two speed
 * levels (0.55x apart), independently, switching every few seconds (bench.h,
 * bench/results/speed_levels.txt): a 2-thread scan on one fast and one slow
 * vCPU takes W/(1 + 0.55), and the raw ratio of minima over a few minutes
 * measures the host as much as our code. So each scan is bracketed by the
 * probe on both vCPUs, and rounds of three runs are timed: the 1-thread
 * scan, the 2-thread scan, and a control, "split": the same 121 speeds as
 * two 1-thread processes at once (20:140:2 and 21:139:2 km/h), which share
 * no memory, no OpenMP and no scheduling of ours, so their time is what
 * this machine gives two independent halves of the work (both set-ups and
 * process starts included). Printed:
 *   raw:       min over every 1-thread run / min over every 2-thread run;
 *   gated:     the same over the runs with both vCPUs at the session's fast
 *              level before and after and the machine otherwise idle
 *              (run_level; decided from the calibration alone, the scan
 *              times are not looked at), so that both threads ran at the
 *              speed the 1-thread run had; and beside it the control's
 *              gated min: T1 / T_split is the machine's ceiling for two
 *              halves, T_split / T2 what our threading keeps of it; then
 *              the same over the runs with both vCPUs at the slow level
 *              throughout (as fair a comparison, at 0.55x);
 *   corrected: for every 2-thread run on an otherwise idle machine,
 *              2 W / (T2 (s0 + s1)), where s_i = t_ref / (vCPU i's mean
 *              probe) is the vCPU's speed relative to the fast level and W
 *              the 1-thread work at that level, the least T1 (s0 + s1) / 2
 *              over the 1-thread runs with all four probes at one level;
 *              2 W / (s0 + s1) is what two perfectly parallel threads
 *              would take, so this is the speed-up with the host's levels
 *              taken out (its median and best over the runs).
 * The figure: line is the gated one at the fast level: it is a plain
 * measurement (a ratio of two measured times, no model), of runs where the
 * host gave both threads the speed the 1-thread runs had, which is what
 * "two threads >= 1.9x" asks of our code; the raw one is printed beside
 * it, and when no run of either kind was at the fast level on an idle
 * machine the figure is nan (not met) rather than a number of the host's. Rounds: at least 15, then until 5
 * runs of each kind count (by the running least probe), at most 40. Each
 * run's numbers are printed (VBI_BENCH_RUNS=0 leaves them out). */
static void scan_pairs(const char *cli)
{
    enum { MIN_ROUNDS = 15, MAX_ROUNDS = 40, WANT = 5 };
    const char *s1[] = {cli, "scan", "configs/seed.json", "--speeds-kmh", "20:140:1", "--threads", "1", NULL};
    const char *s2[] = {cli, "scan", "configs/seed.json", "--speeds-kmh", "20:140:1", "--threads", "2", NULL};
    const char *ha[] = {cli, "scan", "configs/seed.json", "--speeds-kmh", "20:140:2", "--threads", "1", NULL};
    const char *hb[] = {cli, "scan", "configs/seed.json", "--speeds-kmh", "21:139:2", "--threads", "1", NULL};
    const int verbose = !getenv("VBI_BENCH_RUNS") || atoi(getenv("VBI_BENCH_RUNS")) > 0;
    scan_run runs[K_N * MAX_ROUNDS];
    int n = 0, rounds = 0;
    double t_ref = INFINITY;
    printf("\n121-speed scan of the seed case, whole process (load %.2f)\n", bench_load());
    spawn(s1); /* warm the page cache */
    spawn(s2);
    double p[4];
    probe_both(p);
    while (rounds < MAX_ROUNDS) {
        rounds++;
        for (int k = 0; k < K_N; k++) {
            scan_run *r = &runs[n++];
            r->kind = k;
            r->probe[0] = p[0];
            r->probe[1] = p[1];
            const double busy0 = machine_busy();
            r->c = k == K_ONE ? spawn(s1) : k == K_TWO ? spawn(s2) : spawn2(ha, hb);
            r->foreign = machine_busy() - busy0 - r->c.cpu;
            probe_both(p); /* after this run, before the next */
            r->probe[2] = p[0];
            r->probe[3] = p[1];
            for (int i = 0; i < 4; i++)
                t_ref = fmin(t_ref, r->probe[i]);
        }
        int counted[K_N] = {0, 0, 0};
        const double bound = runs_bound(runs, n);
        for (int i = 0; i < n; i++)
            counted[runs[i].kind] += run_level(&runs[i], bound) == 0;
        if (rounds >= MIN_ROUNDS && counted[K_ONE] >= WANT && counted[K_TWO] >= WANT)
            break;
    }
    /* everything below uses the final bound; level 0: all four probes
     * fast, 1: all four slow (run_level) */
    const double bound = runs_bound(runs, n);
    double all[K_N], gated[2][K_N], gated_cpu[2][K_N], w = INFINITY;
    int m[2][K_N];
    for (int k = 0; k < K_N; k++) {
        all[k] = INFINITY;
        for (int l = 0; l < 2; l++) {
            gated[l][k] = gated_cpu[l][k] = INFINITY;
            m[l][k] = 0;
        }
    }
    for (int i = 0; i < n; i++) {
        const scan_run *r = &runs[i];
        const int l = run_level(r, bound);
        all[r->kind] = fmin(all[r->kind], r->c.wall);
        if (l >= 0) {
            gated[l][r->kind] = fmin(gated[l][r->kind], r->c.wall);
            gated_cpu[l][r->kind] = fmin(gated_cpu[l][r->kind], r->c.cpu);
            m[l][r->kind]++;
        }
        if (r->kind == K_ONE && idle_meanwhile(r) && one_level(r->probe, bound))
            w = fmin(w, r->c.wall * 0.5 * speed_sum(r, t_ref));
    }
    double corr[MAX_ROUNDS];
    int nc = 0;
    if (verbose)
        printf("  every run: threads, wall and CPU ms, probes (cpu0 cpu1 before, after) / t_ref, "
               "others' CPU ms, level (when idle)\n");
    for (int i = 0; i < n; i++) {
        const scan_run *r = &runs[i];
        if (r->kind == K_TWO && isfinite(w) && idle_meanwhile(r))
            corr[nc++] = 2 * w / (r->c.wall * speed_sum(r, t_ref));
        const int l = run_level(r, bound);
        if (verbose)
            printf("    %-5s %8.1f %8.1f   %.2f %.2f  %.2f %.2f  %6.0f  %s\n", kind_name[r->kind],
                   1e3 * r->c.wall, 1e3 * r->c.cpu, r->probe[0] / t_ref, r->probe[1] / t_ref,
                   r->probe[2] / t_ref, r->probe[3] / t_ref, 1e3 * r->foreign,
                   !idle_meanwhile(r) ? "busy" : l == 0 ? "fast" : l == 1 ? "slow" : "mixed");
    }
    double best = nc ? corr[0] : NAN;
    for (int i = 1; i < nc; i++)
        best = fmax(best, corr[i]);
    const double med = nc ? bench_median(corr, nc) : NAN;
    printf("  %d rounds; least probe t_ref %.3f ms (bench.h: about %.2f ms at this machine's "
           "fast level); level bound %.3f ms (%.2f t_ref%s)\n",
           rounds, 1e3 * t_ref, BENCH_PROBE_FAST_MS, 1e3 * bound, bound / t_ref,
           isfinite(bound) ? "" : ": one level throughout, every idle run counts as fast");
    printf("  raw:       --threads 1 min %7.1f ms, --threads 2 min %7.1f ms: ratio of the minima "
           "%.3f\n",
           1e3 * all[K_ONE], 1e3 * all[K_TWO], all[K_ONE] / all[K_TWO]);
    for (int l = 0; l < 2; l++) {
        printf("  gated %s: %d, %d and %d runs (1, 2 threads, split) with both vCPUs at the %s "
               "level and the machine idle",
               l ? "slow" : "fast", m[l][K_ONE], m[l][K_TWO], m[l][K_SPLIT], l ? "slow" : "fast");
        if (!m[l][K_ONE] || !m[l][K_TWO]) {
            printf(": none counted\n");
            continue;
        }
        printf(":\n             min %.1f and %.1f ms: speed-up %.3f; ", 1e3 * gated[l][K_ONE],
               1e3 * gated[l][K_TWO], gated[l][K_ONE] / gated[l][K_TWO]);
        if (m[l][K_SPLIT])
            printf("split min %.1f ms: ceiling T1 / T_split %.3f, T_split / T2 %.3f;\n",
                   1e3 * gated[l][K_SPLIT], gated[l][K_ONE] / gated[l][K_SPLIT],
                   gated[l][K_SPLIT] / gated[l][K_TWO]);
        else
            printf("no split run counted;\n");
        printf("             least CPU time %.1f, %.1f", 1e3 * gated_cpu[l][K_ONE],
               1e3 * gated_cpu[l][K_TWO]);
        if (m[l][K_SPLIT])
            printf(" and %.1f", 1e3 * gated_cpu[l][K_SPLIT]);
        printf(" ms\n");
    }
    if (nc)
        printf("  corrected: W = %.1f ms; 2 W / (T2 (s0 + s1)) median %.3f, best %.3f over %d "
               "2-thread runs\n",
               1e3 * w, med, best, nc);
    else
        printf("  corrected: none counted (no 1-thread run at one level, or no 2-thread run, on "
               "an idle machine)\n");
    printf("  load average after: %.2f\n", bench_load());
    /* the gated ratio: see above for why this one */
    bench_figure("scan121_two_thread_speedup",
                 m[0][K_ONE] > 0 && m[0][K_TWO] > 0 ? gated[0][K_ONE] / gated[0][K_TWO] : NAN, "x",
                 ">=", 1.9);
}

/* bench_process [scan]: every figure, or goal 5's alone. */
int main(int argc, char **argv)
{
    const char *env = getenv("VBI_CLI");
    const char *cli = env ? env : "build/vbi";
    summary a, b;
    if (argc > 1 && strcmp(argv[1], "scan") == 0) {
        scan_pairs(cli);
        return 0;
    }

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

    scan_pairs(cli);
    return 0;
}
