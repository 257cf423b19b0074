/* Cost per time step of the fem path against the number of elements (issue:
 * "cost per step must grow linearly with the number of elements"): the seed
 * case at 20 ... 800 elements, integration time only (the model is built
 * before the clock starts; this thread's CPU time, vbi_results.integration_cpu_s, so
 * that other processes on a shared machine do not enter), median of 5 runs; the
 * slope of log(time per step)
 * against log(elements) is fitted by least squares. */
#include <math.h>

#include "bench.h"

int main(void)
{
    vbi_blas_single_thread();
    const int nel[] = {20, 50, 100, 200, 400, 800};
    const int n = 6, reps = 5;
    double lx[6], ly[6];
    printf("fem path, seed case (class B road, 80 km/h, dt 1 ms, run-up 0, no free vibration)\n");
    printf("elements   dofs   steps   CPU us/step (median of %d)   steps/s\n", reps);
    for (int i = 0; i < n; i++) {
        char a[64];
        snprintf(a, sizeof a, "bridge.elements_per_span=%d", nel[i]);
        const char *sets[] = {a, "analysis.solver=fem", "road.approach_length=0",
                              "analysis.free_vibration=0", "output.histories=false", NULL};
        vbi_doc *d = bench_doc(sets);
        vbi_case c;
        bench_case(d, &c);
        vbi_model *m;
        vbi_error e;
        if (vbi_model_for_case(&c, 0, &m, &e)) {
            fprintf(stderr, "bench: %s\n", e.msg);
            return 1;
        }
        double t[8];
        long steps = 0;
        int dofs = 0;
        for (int r = 0; r < reps; r++) {
            vbi_results res;
            if (vbi_run(&c, m, NULL, &res, &e)) {
                fprintf(stderr, "bench: %s\n", e.msg);
                return 1;
            }
            t[r] = res.integration_cpu_s / (double)res.steps;
            steps = res.steps;
            dofs = res.bridge_dofs;
            vbi_results_free(&res);
        }
        const double us = 1e6 * bench_median(t, reps);
        printf("%8d %6d %7ld %16.3f %18.0f\n", nel[i], dofs, steps, us, 1e6 / us);
        lx[i] = log((double)nel[i]);
        ly[i] = log(us);
        vbi_model_destroy(m);
        vbi_case_free(&c);
        vbi_doc_destroy(d);
    }
    double mx = 0, my = 0, sxy = 0, sxx = 0;
    for (int i = 0; i < n; i++) {
        mx += lx[i] / n;
        my += ly[i] / n;
    }
    for (int i = 0; i < n; i++) {
        sxy += (lx[i] - mx) * (ly[i] - my);
        sxx += (lx[i] - mx) * (lx[i] - mx);
    }
    printf("slope of log(time per step) vs log(elements), all points: %.3f\n", sxy / sxx);
    /* the fixed per-step work (vehicle, contact, response points) weighs on
     * the small meshes; the slope over the three largest shows the O(n) part */
    mx = my = sxy = sxx = 0;
    for (int i = 3; i < n; i++) {
        mx += lx[i] / 3;
        my += ly[i] / 3;
    }
    for (int i = 3; i < n; i++) {
        sxy += (lx[i] - mx) * (ly[i] - my);
        sxx += (lx[i] - mx) * (lx[i] - mx);
    }
    printf("slope over 200..800 elements: %.3f (1 = linear)\n", sxy / sxx);
    return 0;
}
