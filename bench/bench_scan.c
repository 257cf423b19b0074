/* Scans and studies: the 121-speed scan of the seed case (20:140:1 km/h,
 * modal) and the seed paper's Table 3 study (7 speeds x classes A-C x 20 road
 * profiles), each on 1 and 2 threads in one run, with the speed-up. */
#include <math.h>

#include "bench.h"
#include "vbi/study.h"

static double scan_time(vbi_doc *d, const double *v, int n, int threads, double *daf0)
{
    vbi_scan_result r;
    vbi_error e;
    const double t0 = bench_now();
    vbi_case base;
    vbi_case_source src;
    if (vbi_doc_case_source(d, &base, &src, &e) ||
        vbi_scan(&src, v, n, 1, threads, NULL, NULL, &r, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        exit(1);
    }
    const double t = bench_now() - t0;
    vbi_case_free(&base);
    *daf0 = r.stats[0];
    vbi_scan_result_free(&r);
    return t;
}

static double study_time(vbi_doc *d, const vbi_job *jobs, long nj, int threads, double *res)
{
    char names[2][VBI_OUTPUT_NAME_SIZE] = {"deflection.daf", "moment.daf"};
    vbi_case base;
    vbi_case_source src;
    vbi_error e;
    if (vbi_doc_case_source(d, &base, &src, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        exit(1);
    }
    vbi_jobs_config cfg = {&src, jobs, nj,      (const char(*)[VBI_OUTPUT_NAME_SIZE])names, 2,
                           NULL, NULL, NULL, threads, NULL, NULL, NULL, NULL};
    const double t0 = bench_now();
    if (vbi_jobs_run(&cfg, res, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        exit(1);
    }
    const double t = bench_now() - t0;
    vbi_case_free(&base);
    return t;
}

int main(void)
{
    vbi_blas_single_thread();
    const char *sets[] = {"output.histories=false", NULL};
    vbi_doc *d = bench_doc(sets);
    double v[121];
    for (int i = 0; i < 121; i++)
        v[i] = (20.0 + i) / 3.6;
    const int reps = 3;
    double t1[3], t2[3], a, b;
    for (int r = 0; r < reps; r++) {
        t1[r] = scan_time(d, v, 121, 1, &a);
        t2[r] = scan_time(d, v, 121, 2, &b);
    }
    const double s1 = bench_median(t1, reps), s2 = bench_median(t2, reps);
    printf("121-speed scan of the seed case (20:140:1 km/h, modal, class B, 100 m run-up, 2 s "
           "free vibration)\n");
    printf("  1 thread : %.3f s (median of %d)\n  2 threads: %.3f s  speed-up %.2fx  (same "
           "result: %s)\n\n",
           s1, reps, s2, s1 / s2, a == b ? "yes" : "NO");

    /* Table 3: 7 speeds x 3 classes x 20 profiles = 420 runs */
    const int nsp = 7, ncl = 3, R = 20;
    const long nj = (long)nsp * ncl * R;
    vbi_job *jobs = malloc(sizeof *jobs * (size_t)nj);
    double *r1 = malloc(sizeof(double) * 2 * (size_t)nj), *r2 = malloc(sizeof(double) * 2 * (size_t)nj);
    if (!jobs || !r1 || !r2)
        return 1;
    const char *cls[3] = {"A", "B", "C"};
    long j = 0;
    for (int s = 0; s < nsp; s++)
        for (int c = 0; c < ncl; c++)
            for (int i = 0; i < R; i++, j++) {
                vbi_job_init(&jobs[j]);
                jobs[j].n_values = 1;
                snprintf(jobs[j].values[0].path, VBI_PATH_SIZE, "road.class");
                jobs[j].values[0].is_string = 1;
                snprintf(jobs[j].values[0].string, 64, "%s", cls[c]);
                jobs[j].speed = (20.0 + 20.0 * s) / 3.6;
                jobs[j].realization = i;
            }
    const double u1 = study_time(d, jobs, nj, 1, r1);
    const double u2 = study_time(d, jobs, nj, 2, r2);
    int same = 1;
    for (long k = 0; k < 2 * nj; k++)
        same &= r1[k] == r2[k];
    printf("Table 3 study (7 speeds x classes A-C x 20 profiles = %ld runs, modal)\n", nj);
    printf("  1 thread : %.3f s\n  2 threads: %.3f s  speed-up %.2fx  (bit-identical: %s)\n", u1,
           u2, u1 / u2, same ? "yes" : "NO");
    free(jobs);
    free(r1);
    free(r2);
    vbi_doc_destroy(d);
    return 0;
}
