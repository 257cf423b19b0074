/* CPU time per step of vbi_run (this thread's CPU clock, not the wall
 * clock), for before/after comparisons on a loaded machine: the wall clock
 * measures the other processes too, the thread's CPU time mostly not. The
 * seed case on the modal path (10 modes, static correction) and on the fem
 * path at 40, 100 and 400 elements per span, histories off; the minimum over
 * repetitions is reported (contention only ever adds time), the median
 * beside it.
 *
 * The repetitions are spread over seconds (a 25 ms sleep between runs,
 * which the thread's CPU clock does not count): this virtual machine's
 * speed switches between two levels for seconds at a time even when the
 * guest is idle (the same binary's modal step read 0.36 and 0.67 us in
 * runs a minute apart, on either vCPU), and 20 back-to-back runs of 4 ms
 * all fall in one level.
 *
 * Two figures per case: the whole vbi_run (set-up included) per step, and
 * the integration alone (vbi_results.integration_cpu_s: every step and the
 * recorder's observation of it) per step, which is what "a step costs"
 * means in issue 17's goals; those print as "figure:" lines
 * (bench/run.sh collects them).
 *
 * Each repetition runs pinned to one vCPU (cpu 0 and 1 in turn) between
 * two bench_probe calls on it (bench.h): beside each figure, how many
 * repetitions had both probes at the session's fast level, their least
 * time, and the least probe t_ref (about BENCH_PROBE_FAST_MS when the
 * session saw this machine's fast level at all).
 *
 *   bench_step_cpu REPS      (from the repository root) */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bench.h"

typedef struct timing {
    double run, step; /* s per step: whole vbi_run, integration only */
    double step_med;  /* the median of the integration's */
    long steps;
    int reps;
    double *sample; /* per repetition: integration per step, probe before, after (s) */
} timing;

static timing per_step(const char *const *sets, int reps)
{
    vbi_error err;
    vbi_doc *doc;
    if (vbi_doc_load("configs/seed.json", &doc, &err)) {
        fprintf(stderr, "bench_step_cpu: %s\n", err.msg);
        exit(1);
    }
    for (int i = 0; sets[i]; i++)
        if (vbi_doc_set(doc, sets[i], &err)) {
            fprintf(stderr, "bench_step_cpu: %s\n", err.msg);
            exit(1);
        }
    vbi_case c;
    if (vbi_doc_to_case(doc, &c, &err)) {
        fprintf(stderr, "bench_step_cpu: %s\n", err.msg);
        exit(1);
    }
    vbi_doc_destroy(doc);
    vbi_model *m;
    if (vbi_model_for_case(&c, 0, &m, &err)) {
        fprintf(stderr, "bench_step_cpu: %s\n", err.msg);
        exit(1);
    }
    timing best = {1e30, 1e30, 0, 0, reps, malloc(sizeof(double) * (size_t)reps * 3)};
    double *steps = malloc(sizeof(double) * (size_t)reps);
    if (!steps || !best.sample)
        exit(1);
    double *before = best.sample + reps, *after = best.sample + 2 * (size_t)reps;
    for (int r = 0; r < reps; r++) {
        const struct timespec pause = {0, 25000000};
        nanosleep(&pause, NULL);
        int cpu = r % 2;
        if (bench_pin(cpu) != 0 && bench_pin(cpu = 0) != 0)
            exit(1);
        before[r] = bench_probe(cpu);
        vbi_results res;
        const double t0 = bench_thread_cpu();
        if (vbi_run(&c, m, NULL, &res, &err)) {
            fprintf(stderr, "bench_step_cpu: %s\n", err.msg);
            exit(1);
        }
        const double t = bench_thread_cpu() - t0;
        best.steps = res.steps;
        /* steps + 1 observations (step 0 too), steps integrations */
        if (t / (double)(res.steps + 1) < best.run)
            best.run = t / (double)(res.steps + 1);
        steps[r] = res.integration_cpu_s / (double)res.steps;
        if (steps[r] < best.step)
            best.step = steps[r];
        vbi_results_free(&res);
        after[r] = bench_probe(cpu);
    }
    memcpy(best.sample, steps, sizeof(double) * (size_t)reps);
    /* the median, by insertion sort (reps is small) */
    for (int i = 1; i < reps; i++)
        for (int j = i; j > 0 && steps[j - 1] > steps[j]; j--) {
            const double t = steps[j];
            steps[j] = steps[j - 1];
            steps[j - 1] = t;
        }
    best.step_med = reps % 2 ? steps[reps / 2] : 0.5 * (steps[reps / 2 - 1] + steps[reps / 2]);
    free(steps);
    vbi_model_destroy(m);
    vbi_case_free(&c);
    return best;
}

int main(int argc, char **argv)
{
    vbi_blas_single_thread();
    const int reps = argc > 1 && atoi(argv[1]) > 0 ? atoi(argv[1]) : 60;
    const char *modal[] = {"output.histories=false", NULL};
    const char *fem40[] = {"output.histories=false", "analysis.solver=fem", NULL};
    const char *fem100[] = {"output.histories=false", "analysis.solver=fem",
                            "bridge.elements_per_span=100", NULL};
    const char *fem400[] = {"output.histories=false", "analysis.solver=fem",
                            "bridge.elements_per_span=400", NULL};
    const timing a = per_step(modal, reps);
    printf("modal (10 modes)  %8.3f us/step  (%ld steps, min of %d runs, thread CPU time)\n",
           1e6 * a.run, a.steps, reps);
    const timing b = per_step(fem40, reps);
    printf("fem, 80 DOFs      %8.3f us/step\n", 1e6 * b.run);
    const timing d = per_step(fem100, reps);
    printf("fem, 200 DOFs     %8.3f us/step\n", 1e6 * d.run);
    const timing e = per_step(fem400, reps / 4 > 0 ? reps / 4 : 1);
    printf("fem, 800 DOFs     %8.3f us/step\n", 1e6 * e.run);
    printf("integration only (the step and its observation, set-up left out):\n");
    printf("modal (10 modes)  %8.3f us/step  (median %.3f)\n", 1e6 * a.step, 1e6 * a.step_med);
    printf("fem, 80 DOFs      %8.3f us/step  (median %.3f)\n", 1e6 * b.step, 1e6 * b.step_med);
    printf("fem, 200 DOFs     %8.3f us/step  (median %.3f)\n", 1e6 * d.step, 1e6 * d.step_med);
    printf("fem, 800 DOFs     %8.3f us/step  (median %.3f)\n", 1e6 * e.step, 1e6 * e.step_med);
    const timing *all[4] = {&a, &b, &d, &e};
    const char *const label[4] = {"modal (10 modes)", "fem, 80 DOFs", "fem, 200 DOFs",
                                  "fem, 800 DOFs"};
    double t_ref = INFINITY;
    for (int k = 0; k < 4; k++)
        for (int i = all[k]->reps; i < 3 * all[k]->reps; i++)
            t_ref = fmin(t_ref, all[k]->sample[i]);
    printf("integration only, at the session's fast level (both probes; bench.h; least probe "
           "%.3f ms):\n",
           1e3 * t_ref);
    for (int k = 0; k < 4; k++) {
        const int n = all[k]->reps;
        int fast;
        const double *v = all[k]->sample;
        const double m = bench_fast_min(v, v + n, v + 2 * n, n, t_ref, &fast);
        if (fast)
            printf("%-17s %8.3f us/step  (%d of %d repetitions)\n", label[k], 1e6 * m, fast, n);
        else
            printf("%-17s none counted (0 of %d repetitions)\n", label[k], n);
    }
    printf("figure: modal_step_10modes_us %.3f us goal <= 0.25\n", 1e6 * a.step);
    printf("figure: fem_step_100el_us %.3f us goal <= 4\n", 1e6 * d.step);
    for (int k = 0; k < 4; k++)
        free(all[k]->sample);
    return 0;
}
