/* Shared helpers of the timing programs: monotonic clock, medians, the seed
 * case with overrides. Benchmarks report; they never pass or fail. */
#ifndef VBI_BENCH_H
#define VBI_BENCH_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <math.h>
#ifdef _GNU_SOURCE
#include <sched.h>
#endif

#include "vbi/config.h"
#include "vbi/solve.h"

/* bench_probe (below) pins threads with sched_setaffinity and the CPU_*
 * macros, which glibc declares only under _GNU_SOURCE: a program that uses
 * it defines _GNU_SOURCE before its first #include. */

/* vbi parallelises over cases; BLAS runs single-threaded as in the CLI
 * (vbi_blas_single_thread, vbi/solve.h). */
void openblas_set_num_threads(int num_threads);

static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU time of the calling thread: per-call costs that a shared machine's
 * load does not inflate (waiting for a core is not counted). */
static inline double bench_thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The 1-minute load average (-1 if unreadable): the machine is shared, and
 * every figure is printed beside how busy it was. */
static inline double bench_load(void)
{
    double load = -1;
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf", &load) != 1)
            load = -1;
        fclose(f);
    }
    return load;
}

/* One goal figure, as bench/run.sh collects them into
 * bench/results/figures.txt: "figure: NAME VALUE UNIT goal OP GOAL", OP one
 * of <= >= (the goal is met when VALUE OP GOAL). */
static inline void bench_figure(const char *name, double value, const char *unit,
                                const char *op, double goal)
{
    printf("figure: %s %.4g %s goal %s %.4g\n", name, value, unit, op, goal);
}

static int bench_cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench_cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The seed case with NULL-terminated "PATH=VALUE" overrides; exits on error
 * (a benchmark with a broken case has nothing to report). */
static inline vbi_doc *bench_doc(const char *const *sets)
{
    vbi_doc *d;
    vbi_error e;
    if (vbi_doc_load(NULL, &d, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        exit(1);
    }
    for (; sets && *sets; sets++)
        if (vbi_doc_set(d, *sets, &e)) {
            fprintf(stderr, "bench: %s\n", e.msg);
            exit(1);
        }
    return d;
}

static inline void bench_case(vbi_doc *d, vbi_case *c)
{
    vbi_error e;
    if (vbi_doc_to_case(d, c, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        exit(1);
    }
}

/* The speed level of a vCPU.
 *
 * This virtual machine's two vCPUs each run at one of two speed levels,
 * independently, switching every second or so whatever the guest does
 * (bench/results/speed_levels.txt): vbi's modal run of the seed case took
 * 1.6-1.9 ms of thread CPU at the fast level and 1.7-1.8 times that at the
 * slow one, in the same process on the same vCPU. A latency-bound
 * arithmetic loop does not see the levels (an integer multiply-add chain:
 * 1.31 against 1.49 ns per link, correlation 0.0-0.4 with the run's time
 * over the sittings), libm does (sin and exp 16 against 25 ns, correlation
 * 0.58), a plain pass over memory does not (correlation 0.03), and vbi's
 * own step does most. So the probe is a small copy of the kind of work
 * vbi's step does, timed on the vCPU just before and after what it
 * calibrates.
 *
 * The probe's workload is frozen: bench_kernel, a small modal-style
 * time-stepping loop of its own with no call into vbi, executes the same
 * instructions whatever vbi build is under test and whatever later work
 * changes in src/ (it depends only on the compiler, the bench programs'
 * flags and glibc's libm; about 12 900 instructions a step under
 * callgrind). Until session 6 the probe was vbi_run of the library under
 * test: it sped up with every optimisation (2.3 ms in session 5's morning,
 * 1.7 ms at its end), its spread changed with it, and bench_process with
 * VBI_CLI set to another build compared two builds with a probe of
 * neither. Per step, like vbi's modal step: a wheel moves along a road
 * profile (BENCH_K_ROAD samples, linear interpolation), one sin, one cos
 * and one exp of libm give the mode shapes at the wheel (sin(j a) by the
 * Chebyshev recurrence) and an envelope, the contact force loads
 * BENCH_K_MODES modal oscillators updated by Newmark's average
 * acceleration (loads and stores of their state), the modal state is
 * expanded to BENCH_K_DOFS nodal values (a stored vector), and
 * BENCH_K_ROWS response rows, eight sums at a time, are dotted with it and
 * their peaks kept. Working set 45 kB: the rows and shapes (13 kB, read
 * every step) and the road (32 kB, marching). BENCH_K_STEPS steps take
 * about BENCH_PROBE_FAST_MS ms at this machine's fast level.
 *
 * Validated against what it stands for (bench_speed_levels, 600 samples,
 * each vCPU in turn, the probe just before one vbi run): correlation of
 * the logarithms 0.84, and vbi's run took a median 1.70 times as long at
 * the probe's slow level as at its fast one (speed_levels.txt, section 5).
 * The two put 588 of 600 samples at the same level, but 555 of the 600
 * were slow, so that agreement says little on its own: what the gates use
 * is a fast probe, and of the 45 samples fast by the probe 35 (78 %) were
 * fast by the run too; the rest were a level switching in the few ms
 * between the two, or the run in the tail between its humps. A gate that
 * needs the probes before and after a run both fast is the stricter for
 * it.
 * Changing any of the kernel changes every recorded probe figure: don't,
 * or validate it again and re-record speed_levels.txt. */
#ifdef _GNU_SOURCE
enum {
    BENCH_K_MODES = 10,
    BENCH_K_DOFS = 64,
    BENCH_K_ROWS = 16,
    BENCH_K_ROAD = 4096, /* a power of two: the index wraps by a mask */
    BENCH_K_STEPS = 1000
};

typedef struct bench_kernel_data {
    double rows[BENCH_K_ROWS][BENCH_K_DOFS];
    double shape[BENCH_K_MODES][BENCH_K_DOFS];
    double road[BENCH_K_ROAD];
    double c[BENCH_K_MODES];        /* 2 zeta omega */
    double keff_inv[BENCH_K_MODES]; /* 1 / (omega^2 + 2 c / dt + 4 / dt^2) */
    double u[BENCH_K_DOFS];
    double q[BENCH_K_MODES], v[BENCH_K_MODES], a[BENCH_K_MODES];
    double peak[BENCH_K_ROWS];
    int ready;
} bench_kernel_data;

static bench_kernel_data bench_k;
#define BENCH_K_DT 1e-3 /* s */
static volatile double bench_k_sink;

/* uniform in [-1, 1) from a 64-bit LCG (Knuth's MMIX constants) */
static inline double bench_k_uniform(unsigned long long *x)
{
    *x = *x * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*x >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

static inline void bench_k_init(void)
{
    unsigned long long x = 12345;
    for (int r = 0; r < BENCH_K_ROWS; r++)
        for (int k = 0; k < BENCH_K_DOFS; k++)
            bench_k.rows[r][k] = bench_k_uniform(&x);
    for (int j = 0; j < BENCH_K_MODES; j++)
        for (int k = 0; k < BENCH_K_DOFS; k++)
            bench_k.shape[j][k] = sin(3.14159265358979 * (j + 1) * (k + 1) / (BENCH_K_DOFS + 1));
    for (int i = 0; i < BENCH_K_ROAD; i++)
        bench_k.road[i] = 1e-3 * bench_k_uniform(&x);
    for (int j = 0; j < BENCH_K_MODES; j++) {
        const double w = 2 * 3.14159265358979 * 3.0 * (j + 1) * (j + 1);
        bench_k.c[j] = 2 * 0.02 * w;
        bench_k.keff_inv[j] = 1 / (w * w + 2 * bench_k.c[j] / BENCH_K_DT +
                                   4 / (BENCH_K_DT * BENCH_K_DT));
    }
    bench_k.ready = 1;
}

/* One pass of the frozen workload; returns a checksum of its results. */
static inline double bench_kernel(void)
{
    bench_kernel_data *d = &bench_k;
    if (!d->ready)
        bench_k_init();
    const double dt = BENCH_K_DT, span = 25.0, speed = 20.0, dx = 0.05, kv = 1e2, mg = 1e2;
    const double b0 = 4 / (dt * dt), b1 = 2 / dt; /* Newmark, beta 1/4, gamma 1/2 */
    memset(d->q, 0, sizeof d->q);
    memset(d->v, 0, sizeof d->v);
    memset(d->a, 0, sizeof d->a);
    memset(d->peak, 0, sizeof d->peak);
    for (int t = 0; t < BENCH_K_STEPS; t++) {
        const double x = speed * dt * t;
        /* the road under the wheel */
        const double s = x / dx;
        const int i = (int)s;
        const double f = s - i;
        const double h = d->road[i & (BENCH_K_ROAD - 1)] * (1 - f) +
                         d->road[(i + 1) & (BENCH_K_ROAD - 1)] * f;
        /* mode shapes at the wheel, sin(j a) by recurrence */
        const double ph = 3.14159265358979 * x / span;
        const double s1 = sin(ph), c1 = cos(ph), env = exp(-1e-4 * t);
        double phi[BENCH_K_MODES], sp = 0, sj = s1, w = 0;
        for (int j = 0; j < BENCH_K_MODES; j++) {
            phi[j] = sj;
            w += sj * d->q[j];
            const double sn = 2 * c1 * sj - sp;
            sp = sj;
            sj = sn;
        }
        const double force = mg + kv * env * (h - w);
        /* Newmark update of each mode (unit modal mass) */
        for (int j = 0; j < BENCH_K_MODES; j++) {
            const double rhs = phi[j] * force + b0 * d->q[j] + (b0 * dt) * d->v[j] + d->a[j] +
                               d->c[j] * (b1 * d->q[j] + d->v[j]);
            const double qn = rhs * d->keff_inv[j];
            const double vn = b1 * (qn - d->q[j]) - d->v[j];
            d->a[j] = b1 * (vn - d->v[j]) - d->a[j];
            d->q[j] = qn;
            d->v[j] = vn;
        }
        /* nodal values */
        for (int k = 0; k < BENCH_K_DOFS; k++)
            d->u[k] = 0;
        for (int j = 0; j < BENCH_K_MODES; j++)
            for (int k = 0; k < BENCH_K_DOFS; k++)
                d->u[k] += d->shape[j][k] * d->q[j];
        /* response rows, eight at a time (eight independent sums: the
         * loop is bound by the throughput of loads, multiplies and adds,
         * not by the latency of one sum, as vbi's lanes of rows are) */
        for (int r = 0; r < BENCH_K_ROWS; r += 8) {
            double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
            for (int k = 0; k < BENCH_K_DOFS; k++) {
                const double uk = d->u[k];
                for (int l = 0; l < 8; l++)
                    acc[l] += d->rows[r + l][k] * uk;
            }
            for (int l = 0; l < 8; l++)
                d->peak[r + l] = fmax(d->peak[r + l], fabs(acc[l]));
        }
    }
    double sum = 0;
    for (int r = 0; r < BENCH_K_ROWS; r++)
        sum += d->peak[r];
    return sum;
}

/* bench_probe(cpu): the least thread CPU time of two back-to-back passes
 * of bench_kernel (the first warms the caches the timed code left) with
 * the calling thread pinned to cpu; the thread then gets back the affinity
 * it had (a child forked afterwards inherits that). Seconds, NAN if cpu
 * cannot be used. */
static inline double bench_probe(int cpu)
{
    cpu_set_t old, one;
    if (sched_getaffinity(0, sizeof old, &old) != 0)
        return NAN;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    if (sched_setaffinity(0, sizeof one, &one) != 0)
        return NAN;
    double best = INFINITY, sum = 0;
    for (int k = 0; k < 2; k++) {
        const double t0 = bench_thread_cpu();
        sum += bench_kernel();
        best = fmin(best, bench_thread_cpu() - t0);
    }
    bench_k_sink = sum;
    sched_setaffinity(0, sizeof old, &old);
    return best;
}

/* Pin the calling thread to cpu for good (a child forked afterwards
 * inherits it): 0 on success. */
static inline int bench_pin(int cpu)
{
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    return sched_setaffinity(0, sizeof one, &one);
}
#endif

/* The bound between the two speed levels in a sample of probe times.
 *
 * The probe times of a session form two clusters, the fast level's and the
 * slow level's, 1.7-1.8x apart, each spread over 10-30 % by whatever else
 * the vCPU does (bench/results/speed_levels.txt); either may hold only a
 * few per cent of the probes. The bound is drawn where the probes are
 * rarest between the two: the density of log(probe time) is estimated with
 * a Gaussian kernel of width BENCH_LEVEL_WIDTH (a level's own spread is
 * several widths, so each cluster is one hump), its humps are found, and
 * the bound is the lowest point between the highest hump and the highest
 * other hump that lies at least BENCH_LEVEL_APART away (in ratio) and rises
 * clearly above that low point (the low point at most BENCH_LEVEL_DIP of
 * the lower hump's height), or the geometric middle of the two humps if
 * that is lower: a probe counts as fast only if it is both on the fast
 * side of the low point and nearer the fast hump than the slow one (when
 * the fast level is the common one, the low point can sit far out in the
 * thin tail of probes between the levels: 1.59 times the least probe,
 * with humps at 1.07 and 1.82, in session 5's 10:05 sample, against a
 * middle of 1.40). If no such pair exists, the session stayed at
 * one level (or cannot tell, with fewer than BENCH_LEVEL_MIN_PROBES
 * probes): the bound is INFINITY and every probe counts as at that level,
 * which is all a fair ratio needs (both vCPUs at one speed); the least
 * probe, printed beside the figures, tells which level that was (about
 * BENCH_PROBE_FAST_MS at the fast level of this machine).
 *
 * Until session 6 the bound was 1.35 times the session's least probe (the
 * geometric middle of levels 1.8x apart, if the least probe is the fast
 * level's floor). That cuts the slow cluster (1.4-2.2x its floor wide) in
 * two when the session never reached the fast level, and drops fast probes
 * when a level spreads over more than 1.35x; the density's low point needs
 * neither assumption. */
#define BENCH_LEVEL_WIDTH 0.025 /* in log(time): 2.5 % */
#define BENCH_LEVEL_APART 1.3
#define BENCH_LEVEL_DIP 0.7
#define BENCH_LEVEL_MIN_PROBES 10
/* about the least probe of sittings that reached the fast level (0.955,
 * 0.994 and 1.006 ms recorded on 2026-12-17, speed_levels.txt section 5
 * and scan121_threads.txt; the fast hump spans 1.0-1.2 times it); printed
 * for orientation only, no gate uses it */
#define BENCH_PROBE_FAST_MS 0.9

static inline double bench_level_bound(const double *p, int n)
{
    const double h = BENCH_LEVEL_WIDTH, step = 0.005;
    double lo = INFINITY, hi = -INFINITY;
    int m = 0;
    for (int i = 0; i < n; i++)
        if (p[i] > 0 && isfinite(p[i])) {
            lo = fmin(lo, log(p[i]));
            hi = fmax(hi, log(p[i]));
            m++;
        }
    if (m < BENCH_LEVEL_MIN_PROBES)
        return INFINITY;
    lo -= 3 * h;
    hi += 3 * h;
    const int g = (int)((hi - lo) / step) + 1;
    if (g > 4000) /* probes over e^20 apart: not two levels */
        return INFINITY;
    double *d = calloc((size_t)g, sizeof *d);
    if (!d)
        return INFINITY;
    for (int i = 0; i < n; i++)
        if (p[i] > 0 && isfinite(p[i])) {
            const double y = log(p[i]);
            const int a = (int)((y - 4 * h - lo) / step), b = (int)((y + 4 * h - lo) / step);
            for (int k = a < 0 ? 0 : a; k <= b && k < g; k++) {
                const double z = (lo + step * k - y) / h;
                d[k] += exp(-0.5 * z * z);
            }
        }
    int top = 0;
    for (int k = 1; k < g; k++)
        if (d[k] > d[top])
            top = k;
    int other = -1, dip = -1;
    for (int k = 1; k + 1 < g; k++) {
        if (!(d[k] >= d[k - 1] && d[k] > d[k + 1]) || k == top ||
            fabs(step * (k - top)) < log(BENCH_LEVEL_APART))
            continue;
        const int a = k < top ? k : top, b = k < top ? top : k;
        int v = a;
        for (int j = a; j <= b; j++)
            if (d[j] < d[v])
                v = j;
        if (d[v] <= BENCH_LEVEL_DIP * fmin(d[k], d[top]) && (other < 0 || d[k] > d[other])) {
            other = k;
            dip = v;
        }
    }
    /* the low point, or the middle of the humps (in ratio) if that is lower */
    const double bound = other < 0 ? INFINITY
                                   : exp(lo + step * fmin(dip, 0.5 * (double)(other + top)));
    free(d);
    return bound;
}

/* 1 if every one of the n probe times p[] is at the fast level, at most
 * bound (bench_level_bound of the session's probes), else 0 (a NAN probe
 * is not). The criterion sees only probes, never the time of the run they
 * bracket: decide it before looking at the runs. */
static inline int bench_speed_level(const double *p, int n, double bound)
{
    for (int i = 0; i < n; i++)
        if (!(p[i] <= bound))
            return 0;
    return 1;
}

/* The least of v[i] over the n repetitions whose probes before[i] and
 * after[i] (on the vCPU the repetition ran on) are both at the fast level
 * by bench_level_bound of these 2n probes; *counted says how many
 * repetitions that was (the result is INFINITY if none: print "none
 * counted"). For a minimum this is the plain minimum as long as one
 * repetition was at the fast level (the slow level is 1.8x slower); what
 * it adds is the count, printed beside the figure with the least probe
 * t_ref (the caller's; the bound does not use it): they say whether the
 * figure is the fast level's at all. */
static inline double bench_fast_min(const double *v, const double *before, const double *after,
                                    int n, double t_ref, int *counted)
{
    (void)t_ref;
    double m = INFINITY, bound = INFINITY;
    double *p = malloc(sizeof(double) * 2 * (size_t)(n > 0 ? n : 1));
    if (p) {
        for (int i = 0; i < n; i++) {
            p[i] = before[i];
            p[n + i] = after[i];
        }
        bound = bench_level_bound(p, 2 * n);
        free(p);
    }
    *counted = 0;
    for (int i = 0; i < n; i++) {
        const double q[2] = {before[i], after[i]};
        if (bench_speed_level(q, 2, bound)) {
            m = fmin(m, v[i]);
            (*counted)++;
        }
    }
    return m;
}

#endif
