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
 * independently, switching every few seconds whatever the guest does
 * (bench/results/speed_levels.txt): one modal run of the seed case took
 * 3.7-4.5 ms of thread CPU at the fast level and 6-8 ms at the slow one
 * (0.55x), in the same process on the same vCPU. A latency-bound
 * arithmetic loop does not see the levels (an integer multiply-add chain
 * took 1.26-1.41 ns per link at both, correlation 0.22 with the run's
 * time), loads and stores do (libm's sin and exp 16 against 26 ns, a pass
 * over 64 kB 1.08 against 1.41 ns per element), so the probe is a piece of
 * vbi's own work: one modal run of the seed case at dt = 2 ms (4 500 steps,
 * 2.2-2.3 ms at the fast level), its thread CPU time, the lesser of two
 * back-to-back runs (the first warms the caches the timed code left).
 *
 * bench_probe(cpu) pins the calling thread to cpu for the probe and then
 * gives it back the affinity it had (a child forked afterwards inherits
 * that); it returns the probe's seconds, NAN if cpu cannot be used. The
 * first call builds the probe's case and model (a few ms, not timed). */
#ifdef _GNU_SOURCE
typedef struct bench_probe_state {
    int ready;
    vbi_case c;
    vbi_model *m;
} bench_probe_state;

static bench_probe_state bench_probe_s;

static inline double bench_probe_once(void)
{
    vbi_results r;
    vbi_error e;
    const double t0 = bench_thread_cpu();
    if (vbi_run(&bench_probe_s.c, bench_probe_s.m, NULL, &r, &e)) {
        fprintf(stderr, "bench: probe: %s\n", e.msg);
        exit(1);
    }
    const double t = bench_thread_cpu() - t0;
    vbi_results_free(&r);
    return t;
}

static inline double bench_probe(int cpu)
{
    if (!bench_probe_s.ready) {
        const char *const sets[] = {"output.histories=false", "analysis.dt=0.002", NULL};
        vbi_doc *d = bench_doc(sets);
        vbi_error e;
        bench_case(d, &bench_probe_s.c);
        vbi_doc_destroy(d);
        if (vbi_model_for_case(&bench_probe_s.c, 0, &bench_probe_s.m, &e)) {
            fprintf(stderr, "bench: probe: %s\n", e.msg);
            exit(1);
        }
        bench_probe_s.ready = 1;
    }
    cpu_set_t old, one;
    if (sched_getaffinity(0, sizeof old, &old) != 0)
        return NAN;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    if (sched_setaffinity(0, sizeof one, &one) != 0)
        return NAN;
    const double a = bench_probe_once(), b = bench_probe_once();
    sched_setaffinity(0, sizeof old, &old);
    return a < b ? a : b;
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

/* A probe time t is at the fast level of a session whose least probe time
 * is t_ref when t <= BENCH_FAST_FACTOR t_ref. The two levels are 1.8x
 * apart (0.55x), and within a level the probes spread over 1.0-1.3 t_ref
 * when other processes share the vCPU (bench/results/speed_levels.txt), so
 * the bound is the geometric middle of the levels, sqrt(1.8) = 1.35. "Fast"
 * is relative to the session: one that never leaves the slow level has all
 * its probes within it, and then every run counts (at one level on both
 * vCPUs, which is what a fair ratio needs); bench_probe's t_ref, printed
 * beside the figures, tells which level that was (2.2-2.3 ms fast, about 4 ms
 * slow on this machine). */
#define BENCH_FAST_FACTOR 1.35

/* 1 if every one of the n probe times p[] is at the fast level of t_ref,
 * else 0 (a NAN probe is not). The criterion sees only probes, never the
 * time of the run they bracket: decide it before looking at the runs. */
static inline int bench_speed_level(const double *p, int n, double t_ref)
{
    for (int i = 0; i < n; i++)
        if (!(p[i] <= BENCH_FAST_FACTOR * t_ref))
            return 0;
    return 1;
}

/* The least of v[i] over the n repetitions whose probes before[i] and
 * after[i] (on the vCPU the repetition ran on) are both at the fast level
 * of t_ref, the least probe of the session; *counted says how many
 * repetitions that was (INFINITY if none). For a minimum this is the plain
 * minimum as long as one repetition was at the fast level (the slow level
 * is 1.8x slower); what it adds is the count, printed beside the figure
 * with t_ref: they say whether the figure is the fast level's at all. */
static inline double bench_fast_min(const double *v, const double *before, const double *after,
                                    int n, double t_ref, int *counted)
{
    double m = INFINITY;
    *counted = 0;
    for (int i = 0; i < n; i++) {
        const double p[2] = {before[i], after[i]};
        if (bench_speed_level(p, 2, t_ref)) {
            m = fmin(m, v[i]);
            (*counted)++;
        }
    }
    return m;
}

#endif
