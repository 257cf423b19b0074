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
