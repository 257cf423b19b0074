/* The two speed levels of this machine's vCPUs, and the validation of
 * bench.h's probe (bench_probe: bench_kernel, a frozen workload of its own)
 * against what it stands for, vbi's own run time.
 *
 * ROUNDS rounds (default 300) about 30 ms apart; in each, on cpu 0 then
 * cpu 1 (the thread pinned), three generic loops, then bench_probe, then
 * the reference: one modal run of the seed case at dt = 2 ms through the
 * library under test (vbi_run, histories off, the lesser thread CPU time of
 * two back to back; what bench.h's probe was until session 6):
 *   chain   a latency-bound integer multiply-add chain, ns per link;
 *   libm    sin and exp of a running argument, ns per pair;
 *   stream  a read-modify-write pass over 64 kB, ns per element.
 * Printed: the probe's and the run's distributions relative to their least
 * value (the two levels), the bound bench_level_bound draws between them
 * and the share of rounds at the fast level per vCPU and for both at once,
 * how long a level lasts, the probe's correlation with the run (Pearson, of
 * the logarithms) and how often the two put a sample at the same level,
 * and each generic loop's correlation with the run and its median at either
 * level. With VBI_BENCH_RUNS=1 every round's line too.
 *
 * "together" instead: ROUNDS rounds (default 150) of the probe on each vCPU
 * alone (cpu 0, then cpu 1), then on both at once (two threads pinned to
 * cpu 0 and 1, the same two passes each, started together), then alone
 * again: how much slower the same work is on both vCPUs at once than on
 * each alone, which the probes of the other programs, one vCPU at a time,
 * cannot see.
 *
 *   bench_speed_levels [ROUNDS]              (from the repository root)
 *   bench_speed_levels together [ROUNDS] */
#define _GNU_SOURCE
#include <omp.h>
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

/* The reference: vbi's modal run of the seed case at dt = 2 ms, histories
 * off, the lesser thread CPU time of two back to back (s). */
static vbi_case ref_case;
static vbi_model *ref_model;

static double vbi_run_time(void)
{
    double best = INFINITY;
    for (int k = 0; k < 2; k++) {
        vbi_results r;
        vbi_error e;
        const double t0 = bench_thread_cpu();
        if (vbi_run(&ref_case, ref_model, NULL, &r, &e)) {
            fprintf(stderr, "bench_speed_levels: %s\n", e.msg);
            exit(1);
        }
        best = fmin(best, bench_thread_cpu() - t0);
        vbi_results_free(&r);
    }
    return best;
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

static double least(const double *v, int n)
{
    double m = INFINITY;
    for (int i = 0; i < n; i++)
        m = fmin(m, v[i]);
    return m;
}

/* two histograms side by side: a / least(a) and b / least(b) */
static void histograms(const double *a, const double *b, int n)
{
    enum { BINS = 24 };
    int ha[BINS + 1] = {0}, hb[BINS + 1] = {0};
    const double la = least(a, n), lb = least(b, n);
    for (int i = 0; i < n; i++) {
        const int ba = (int)((a[i] / la - 1.0) / 0.05), bb = (int)((b[i] / lb - 1.0) / 0.05);
        ha[ba < 0 ? 0 : ba > BINS ? BINS : ba]++;
        hb[bb < 0 ? 0 : bb > BINS ? BINS : bb]++;
    }
    printf("  / least, bins of 0.05   probe (bench_kernel)                       vbi run\n");
    for (int k = 0; k <= BINS; k++) {
        char bar[2][41];
        const int h[2] = {ha[k], hb[k]};
        for (int s = 0; s < 2; s++) {
            int m = 0;
            for (int j = 0; j < h[s] && m < 40; j += 3)
                bar[s][m++] = '#';
            bar[s][m] = '\0';
        }
        if (k < BINS)
            printf("    %.2f-%.2f %5d %-40s %5d %s\n", 1 + 0.05 * k, 1.05 + 0.05 * k, ha[k],
                   bar[0], hb[k], bar[1]);
        else
            printf("    >= %.2f   %5d %-40s %5d %s\n", 1 + 0.05 * k, ha[k], bar[0], hb[k],
                   bar[1]);
    }
}

/* The "together" study (see the top). */
static int together(int rounds)
{
    double *q = malloc(sizeof(double) * (size_t)rounds);
    if (!q)
        return 1;
    printf("the probe on both vCPUs at once against each alone: %d rounds, load %.2f\n", rounds,
           bench_load());
    int n = 0;
    for (int r = 0; r < rounds; r++) {
        const double a0 = bench_probe(0), a1 = bench_probe(1);
        double t[2] = {NAN, NAN};
#pragma omp parallel num_threads(2)
        {
            const int me = omp_get_thread_num();
            double best = INFINITY, sum = 0;
            if (bench_pin(me) == 0)
                for (int k = 0; k < 2; k++) {
#pragma omp barrier
                    const double t0 = bench_thread_cpu();
                    sum += bench_kernel();
                    best = fmin(best, bench_thread_cpu() - t0);
                }
            else
                for (int k = 0; k < 2; k++) {
#pragma omp barrier
                }
            t[me] = best;
            bench_k_sink = sum;
        }
        const double b0 = bench_probe(0), b1 = bench_probe(1);
        const double alone = 0.25 * (a0 + a1 + b0 + b1), both = 0.5 * (t[0] + t[1]);
        if (isfinite(alone) && isfinite(both))
            q[n++] = both / alone;
        if (getenv("VBI_BENCH_RUNS") && atoi(getenv("VBI_BENCH_RUNS")) > 0)
            printf("  round %3d alone %.3f %.3f  together %.3f %.3f  alone %.3f %.3f ms\n", r,
                   1e3 * a0, 1e3 * a1, 1e3 * t[0], 1e3 * t[1], 1e3 * b0, 1e3 * b1);
        const struct timespec pause = {0, 20000000};
        nanosleep(&pause, NULL);
    }
    if (n) {
        qsort(q, (size_t)n, sizeof *q, bench_cmp);
        int within = 0;
        for (int i = 0; i < n; i++)
            within += q[i] <= 1.15;
        printf("  together / alone (mean of the two threads' against the mean of the four alone "
               "probes), %d rounds:\n"
               "    least %.2f, quartiles %.2f %.2f %.2f, largest %.2f; within 1.15 in %d "
               "(%.0f %%)\n",
               n, q[0], q[n / 4], q[n / 2], q[3 * n / 4], q[n - 1], within, 100.0 * within / n);
    }
    free(q);
    return 0;
}

int main(int argc, char **argv)
{
    vbi_blas_single_thread();
    if (argc > 1 && !strcmp(argv[1], "together"))
        return together(argc > 2 && atoi(argv[2]) > 0 ? atoi(argv[2]) : 150);
    const int rounds = argc > 1 && atoi(argv[1]) > 0 ? atoi(argv[1]) : 300;
    const int verbose = getenv("VBI_BENCH_RUNS") && atoi(getenv("VBI_BENCH_RUNS")) > 0;
    const int n = 2 * rounds; /* one sample per vCPU per round */
    double *probe = malloc(sizeof(double) * (size_t)n), *run = malloc(sizeof(double) * (size_t)n);
    double *tmp = malloc(sizeof(double) * (size_t)n), *lp = malloc(sizeof(double) * (size_t)n);
    double *lr = malloc(sizeof(double) * (size_t)n), *g[N_GENERIC];
    if (!probe || !run || !tmp || !lp || !lr)
        return 1;
    for (int k = 0; k < N_GENERIC; k++)
        if (!(g[k] = malloc(sizeof(double) * (size_t)n)))
            return 1;
    double (*const loops[N_GENERIC])(void) = {loop_chain, loop_libm, loop_stream};
    {
        const char *const sets[] = {"output.histories=false", "analysis.dt=0.002", NULL};
        vbi_doc *d = bench_doc(sets);
        vbi_error e;
        bench_case(d, &ref_case);
        vbi_doc_destroy(d);
        if (vbi_model_for_case(&ref_case, 0, &ref_model, &e)) {
            fprintf(stderr, "bench_speed_levels: %s\n", e.msg);
            return 1;
        }
    }
    printf("speed levels of the vCPUs: %d rounds, load %.2f\n", rounds, bench_load());
    const double t_start = bench_now();
    for (int r = 0; r < rounds; r++) {
        for (int cpu = 0; cpu < 2; cpu++) {
            const int i = 2 * r + cpu;
            if (bench_pin(cpu) != 0) {
                fprintf(stderr, "bench_speed_levels: cannot pin to cpu %d\n", cpu);
                return 1;
            }
            for (int k = 0; k < N_GENERIC; k++)
                g[k][i] = least3(loops[k]);
            probe[i] = bench_probe(cpu);
            run[i] = vbi_run_time();
        }
        if (verbose)
            for (int cpu = 0; cpu < 2; cpu++) {
                const int i = 2 * r + cpu;
                printf("  round %3d t %6.2f s cpu%d probe %.4f ms run %.4f ms chain %.3f "
                       "libm %.2f stream %.3f\n",
                       r, bench_now() - t_start, cpu, 1e3 * probe[i], 1e3 * run[i], g[0][i],
                       g[1][i], g[2][i]);
            }
        const struct timespec pause = {0, 30000000};
        nanosleep(&pause, NULL);
    }
    const double span = bench_now() - t_start;
    const double bound = bench_level_bound(probe, n), rbound = bench_level_bound(run, n);
    printf("  %.1f s; least probe %.3f ms (bench_kernel), least run %.3f ms (vbi run of the "
           "seed case, dt 2 ms)\n",
           span, 1e3 * least(probe, n), 1e3 * least(run, n));
    histograms(probe, run, n);
    printf("  level bound (bench_level_bound): probe %.3f ms (%.2f x its least), run %.3f ms "
           "(%.2f x)\n",
           1e3 * bound, bound / least(probe, n), 1e3 * rbound, rbound / least(run, n));

    /* share at the fast level, run lengths of a level per vCPU */
    int fast[2] = {0, 0}, both = 0, changes[2] = {0, 0}, agree = 0, pf = 0, rf = 0;
    for (int r = 0; r < rounds; r++) {
        int f[2];
        for (int cpu = 0; cpu < 2; cpu++) {
            const int i = 2 * r + cpu;
            f[cpu] = probe[i] <= bound;
            fast[cpu] += f[cpu];
            if (r > 0 && f[cpu] != (probe[i - 2] <= bound))
                changes[cpu]++;
            agree += (probe[i] <= bound) == (run[i] <= rbound);
            pf += probe[i] <= bound;
            rf += run[i] <= rbound;
        }
        both += f[0] && f[1];
    }
    printf("  at the fast level by the probe: cpu0 %d, cpu1 %d, both %d of %d rounds;\n"
           "  level changes cpu0 %d, cpu1 %d (a level lasts %.2f and %.2f s on average)\n",
           fast[0], fast[1], both, rounds, changes[0], changes[1], span / (changes[0] + 1),
           span / (changes[1] + 1));
    for (int i = 0; i < n; i++) {
        lp[i] = log(probe[i]);
        lr[i] = log(run[i]);
    }
    int nf = 0, ns = 0;
    for (int i = 0; i < n; i++)
        if (probe[i] <= bound)
            tmp[nf++] = run[i];
    const double run_fast = nf ? bench_median(tmp, nf) : NAN;
    for (int i = 0; i < n; i++)
        if (!(probe[i] <= bound))
            tmp[ns++] = run[i];
    const double run_slow = ns ? bench_median(tmp, ns) : NAN;
    printf("  the probe against vbi's run (same vCPU, just before it), %d samples:\n"
           "    correlation of the logarithms %.3f;\n"
           "    the same level by each one's own bound in %d (%.1f %%): fast by the probe %d, by "
           "the run %d;\n"
           "    the run's median at the probe's fast level %.3f ms (%d), at its slow level %.3f "
           "ms (%d): ratio %.2f\n",
           n, correlation(lp, lr, n), agree, 100.0 * agree / n, pf, rf, 1e3 * run_fast, nf,
           1e3 * run_slow, ns, run_slow / run_fast);

    printf("  generic loops against vbi's run (pinned to the same vCPU just before it; levels "
           "by the run):\n");
    for (int k = 0; k < N_GENERIC; k++) {
        int mf = 0, ms = 0;
        for (int i = 0; i < n; i++)
            if (run[i] <= rbound)
                tmp[mf++] = g[k][i];
        const double med_fast = mf ? bench_median(tmp, mf) : NAN;
        for (int i = 0; i < n; i++)
            if (!(run[i] <= rbound))
                tmp[ms++] = g[k][i];
        const double med_slow = ms ? bench_median(tmp, ms) : NAN;
        printf("    %-6s correlation %6.3f  median ns at the fast level %7.3f (%d), at the slow "
               "%7.3f (%d): ratio %.2f\n",
               generic_name[k], correlation(g[k], run, n), med_fast, mf, med_slow, ms,
               med_slow / med_fast);
    }
    for (int k = 0; k < N_GENERIC; k++)
        free(g[k]);
    free(probe);
    free(run);
    free(tmp);
    free(lp);
    free(lr);
    vbi_model_destroy(ref_model);
    vbi_case_free(&ref_case);
    return 0;
}
