/* fem against modal on the same case, in one run: the seed case (40
 * elements) and 100-, 400- and 1600-element versions of it. Integration speed
 * (steps per second, model shared and built beforehand), the whole run (model
 * built inside, as `vbi run` does), and the eigensolve: ARPACK
 * shift-invert Lanczos against dense dsygvd at the largest mesh. */
#include <math.h>

#include "bench.h"
#include "vbi/modal.h"

static double run_time(vbi_case *c, const vbi_model *m, double *integration, long *steps)
{
    vbi_results r;
    vbi_error e;
    if (vbi_run(c, m, NULL, &r, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        exit(1);
    }
    *integration = r.integration_s;
    *steps = r.steps;
    const double t = r.time_s;
    vbi_results_free(&r);
    return t;
}

int main(void)
{
    vbi_blas_single_thread();
    const int nel[] = {40, 100, 400, 1600};
    const int reps = 3;
    printf("seed case (class B, 80 km/h, dt 1 ms, 100 m run-up, 2 s free vibration); modal "
           "with 10 modes and static correction\n\n");
    printf("elements  dofs   fem steps/s  modal steps/s  integration ratio   fem run (s)  modal "
           "run (s)  run ratio\n");
    for (int i = 0; i < 4; i++) {
        char a[64];
        snprintf(a, sizeof a, "bridge.elements_per_span=%d", nel[i]);
        const char *sets[] = {a, "output.histories=false", NULL};
        vbi_doc *d = bench_doc(sets);
        vbi_case c;
        bench_case(d, &c);
        vbi_model *m;
        vbi_error e;
        if (vbi_model_for_case(&c, 0, &m, &e)) {
            fprintf(stderr, "bench: %s\n", e.msg);
            return 1;
        }
        double ti[2][8], tr[2][8];
        long steps = 0;
        for (int s = 0; s < 2; s++) {
            c.analysis.solver = s == 0 ? VBI_SOLVER_FEM : VBI_SOLVER_MODAL;
            for (int r = 0; r < reps; r++) {
                run_time(&c, m, &ti[s][r], &steps);
                double dummy;
                tr[s][r] = run_time(&c, NULL, &dummy, &steps);
            }
        }
        const double fi = bench_median(ti[0], reps), mi = bench_median(ti[1], reps);
        const double fr = bench_median(tr[0], reps), mr = bench_median(tr[1], reps);
        printf("%8d %5d %13.0f %14.0f %14.1fx %15.4f %15.4f %9.1fx\n", nel[i],
               vbi_model_bridge(m)->n_dofs, steps / fi, steps / mi, fi / mi, fr, mr, fr / mr);
        vbi_model_destroy(m);
        vbi_case_free(&c);
        vbi_doc_destroy(d);
    }
    /* The eigensolve at 1600 elements (3200 DOFs): dense dsygvd (all modes)
     * against ARPACK (the 12 needed). */
    {
        const char *sets[] = {"bridge.elements_per_span=1600", NULL};
        vbi_doc *d = bench_doc(sets);
        vbi_case c;
        bench_case(d, &c);
        vbi_bridge *b;
        vbi_error e;
        if (vbi_bridge_create(&c.bridge, &b, &e)) {
            fprintf(stderr, "bench: %s\n", e.msg);
            return 1;
        }
        for (int dense = 0; dense < 2; dense++) {
            const double t0 = bench_now();
            vbi_modes *md;
            if (vbi_modal_solve(b, 12, dense, &md, &e)) {
                fprintf(stderr, "bench: %s\n", e.msg);
                return 1;
            }
            printf("\neigensolve, %d DOFs, %s: %.3f s (f1 = %.6f Hz)", b->n_dofs,
                   dense ? "dense dsygvd, all modes" : "ARPACK shift-invert Lanczos, 12 modes",
                   bench_now() - t0, md->omega[0] / 6.283185307179586);
            vbi_modes_destroy(md);
        }
        printf("\n");
        vbi_bridge_destroy(b);
        vbi_case_free(&c);
        vbi_doc_destroy(d);
    }
    return 0;
}
