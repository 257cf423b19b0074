/* The two speed levels of this machine's vCPUs, and why bench.h's probe is
 * a piece of vbi's own work rather than a generic loop.
 *
 * ROUNDS rounds (default 300) about 45 ms apart; in each, on cpu 0 then
 * cpu 1 (the thread pinned), three generic loops and then bench_probe
 * (one modal run of the seed case at dt = 2 ms, thread CPU time):
 *   chain   a latency-bound integer multiply-add chain, ns per link;
 *   libm    sin and exp of a running argument, ns per pair;
 *   stream  a read-modify-write pass over 64 kB, ns per element.
 * Printed: the probe's distribution relative to its least value (the
 * levels and the gap BENCH_FAST_FACTOR sits in), the share of rounds at
 * the fast level per vCPU and for both at once, how long a level lasts,
 * and each generic loop's correlation with the probe and its median at
 * either level. With VBI_BENCH_RUNS=1 every round's line too.
 *
 *   bench_speed_levels [ROUNDS]      (from the repository root) */
#define _GNU_SOURCE
#include <stdint.h>

#include "bench.h"

enum { N_GENERIC = 3 };
static const char *const generic_name[N_GENERIC] = {"chain", "libm", "stream"};

static volatile double sink_d;
static volatile uint64_t sink_u;

static double loop_chain(void)
{
    const long n = 200000;
    uint64_t x = 0x9E3779B97F4A7C15u;
    const double t0 = bench_now();
    for (long i = 0; i < n; i++)
        x = x * 6364136223846793005u + 1442695040888963407u; /* Knuth's MMIX LCG */
    const double t = bench_now() - t0;
    sink_u = x;
    return 1e9 * t / (double)n;
}

static double loop_libm(void)
{
    const long n = 20000;
    double s = 0;
    const double t0 = bench_now();
    for (long i = 0; i < n; i++)
        s += sin(1e-3 * (double)i) * exp(-1e-6 * (double)i);
    const double t = bench_now() - t0;
    sink_d = s;
    return 1e9 * t / (double)n;
}

static double stream_buf[8192]; /* 64 kB: twice L1, within L2 */

static double loop_stream(void)
{
    const int passes = 8, n = (int)(sizeof stream_buf / sizeof *stream_buf);
    double s = 0;
    const double t0 = bench_now();
    for (int r = 0; r < passes; r++)
        for (int i = 0; i < n; i++) {
            stream_buf[i] = stream_buf[i] * 0.999 + s;
            s += 1e-9;
        }
    const double t = bench_now() - t0;
    sink_d = stream_buf[5];
    return 1e9 * t / ((double)passes * n);
}

/* the least of three: an interruption only ever adds */
static double least3(double (*f)(void))
{
    double b = INFINITY;
    for (int k = 0; k < 3; k++) {
        const double v = f();
        if (v < b)
            b = v;
    }
    return b;
}

static int pin(int cpu)
{
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    return sched_setaffinity(0, sizeof one, &one);
}

static double correlation(const double *x, const double *y, int n)
{
    double mx = 0, my = 0, sxy = 0, sxx = 0, syy = 0;
    for (int i = 0; i < n; i++) {
        mx += x[i] / n;
        my += y[i] / n;
    }
    for (int i = 0; i < n; i++) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
    }
    return sxx > 0 && syy > 0 ? sxy / sqrt(sxx * syy) : NAN;
}

int main(int argc, char **argv)
{
    vbi_blas_single_thread();
    const int rounds = argc > 1 && atoi(argv[1]) > 0 ? atoi(argv[1]) : 300;
    const int verbose = getenv("VBI_BENCH_RUNS") && atoi(getenv("VBI_BENCH_RUNS")) > 0;
    const int n = 2 * rounds; /* one sample per vCPU per round */
    double *probe = malloc(sizeof(double) * (size_t)n), *g[N_GENERIC], *tmp;
    tmp = malloc(sizeof(double) * (size_t)n);
    if (!probe || !tmp)
        return 1;
    for (int k = 0; k < N_GENERIC; k++)
        if (!(g[k] = malloc(sizeof(double) * (size_t)n)))
            return 1;
    double (*const loops[N_GENERIC])(void) = {loop_chain, loop_libm, loop_stream};
    printf("speed levels of the vCPUs: %d rounds, load %.2f\n", rounds, bench_load());
    bench_probe(0); /* builds the probe's case */
    const double t_start = bench_now();
    for (int r = 0; r < rounds; r++) {
        for (int cpu = 0; cpu < 2; cpu++) {
            const int i = 2 * r + cpu;
            if (pin(cpu) != 0) {
                fprintf(stderr, "bench_speed_levels: cannot pin to cpu %d\n", cpu);
                return 1;
            }
            for (int k = 0; k < N_GENERIC; k++)
                g[k][i] = least3(loops[k]);
            probe[i] = bench_probe(cpu);
        }
        if (verbose)
            printf("  round %3d t %6.2f s  cpu0 probe %.3f ms chain %.3f libm %.2f stream %.3f"
                   "  cpu1 probe %.3f ms chain %.3f libm %.2f stream %.3f\n",
                   r, bench_now() - t_start, 1e3 * probe[2 * r], g[0][2 * r], g[1][2 * r],
                   g[2][2 * r], 1e3 * probe[2 * r + 1], g[0][2 * r + 1], g[1][2 * r + 1],
                   g[2][2 * r + 1]);
        const struct timespec pause = {0, 30000000};
        nanosleep(&pause, NULL);
    }
    const double span = bench_now() - t_start;
    double t_ref = INFINITY;
    for (int i = 0; i < n; i++)
        t_ref = fmin(t_ref, probe[i]);
    printf("  %.1f s; least probe t_ref %.3f ms (modal run of the seed case, dt 2 ms, thread "
           "CPU)\n",
           span, 1e3 * t_ref);

    /* distribution of probe / t_ref in bins of 0.05 */
    enum { BINS = 24 };
    int hist[BINS + 1] = {0};
    for (int i = 0; i < n; i++) {
        const int b = (int)((probe[i] / t_ref - 1.0) / 0.05);
        hist[b < 0 ? 0 : b > BINS ? BINS : b]++;
    }
    printf("  probe / t_ref (both vCPUs), bins of 0.05:\n");
    for (int b = 0; b <= BINS; b++) {
        if (b < BINS)
            printf("    %.2f-%.2f %4d ", 1 + 0.05 * b, 1.05 + 0.05 * b, hist[b]);
        else
            printf("    >= %.2f   %4d ", 1 + 0.05 * b, hist[b]);
        for (int k = 0; k < hist[b] && k < 80; k += 2)
            putchar('#');
        putchar('\n');
    }

    /* share at the fast level, and run lengths of a level per vCPU */
    int fast[2] = {0, 0}, both = 0, changes[2] = {0, 0};
    for (int r = 0; r < rounds; r++) {
        int f[2];
        for (int cpu = 0; cpu < 2; cpu++) {
            f[cpu] = bench_speed_level(&probe[2 * r + cpu], 1, t_ref);
            fast[cpu] += f[cpu];
            if (r > 0 && f[cpu] != bench_speed_level(&probe[2 * (r - 1) + cpu], 1, t_ref))
                changes[cpu]++;
        }
        both += f[0] && f[1];
    }
    printf("  at the fast level (probe <= %.2f t_ref): cpu0 %d, cpu1 %d, both %d of %d rounds;\n"
           "  level changes cpu0 %d, cpu1 %d (a level lasts %.2f and %.2f s on average)\n",
           BENCH_FAST_FACTOR, fast[0], fast[1], both, rounds, changes[0], changes[1],
           span / (changes[0] + 1), span / (changes[1] + 1));

    /* the generic loops against the probe */
    printf("  generic loops against the probe (pinned to the same vCPU just before it):\n");
    for (int k = 0; k < N_GENERIC; k++) {
        int nf = 0, ns = 0;
        double *f = tmp, *s = tmp; /* one after the other */
        for (int i = 0; i < n; i++)
            if (bench_speed_level(&probe[i], 1, t_ref))
                f[nf++] = g[k][i];
        const double med_fast = nf ? bench_median(f, nf) : NAN;
        for (int i = 0; i < n; i++)
            if (!bench_speed_level(&probe[i], 1, t_ref))
                s[ns++] = g[k][i];
        const double med_slow = ns ? bench_median(s, ns) : NAN;
        printf("    %-6s correlation %6.3f  median ns at the fast level %7.3f (%d), at the slow "
               "%7.3f (%d): ratio %.2f\n",
               generic_name[k], correlation(g[k], probe, n), med_fast, nf, med_slow, ns,
               med_slow / med_fast);
    }
    for (int k = 0; k < N_GENERIC; k++)
        free(g[k]);
    free(probe);
    free(tmp);
    return 0;
}
