/* Shared helpers of the timing programs: monotonic clock, medians, the seed
 * case with overrides. Benchmarks report; they never pass or fail. */
#ifndef VBI_BENCH_H
#define VBI_BENCH_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vbi/config.h"
#include "vbi/solve.h"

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

#endif
