/* Set-up of the seed case (configs/seed.json), everything before the first
 * time step as `vbi run` does it: read and check the configuration, build
 * the bridge model and its modes, synthesise the road, build the vehicles,
 * operators and contacts (vbi_sim_create; the run's recorder adds only a
 * few small arrays). Each repetition is a fresh process (this program run
 * again with --child), so first-call costs count as they do for the
 * command: FFTW's planner, page faults on first touch, lazy binding of
 * library calls. Figures: thread CPU time (what a shared machine's load
 * does not inflate), minimum over the processes, with the wall time, a
 * breakdown by phase and each phase's first-touch page faults (minor
 * faults, read outside the clocks: a few microseconds each on the
 * reference machine, a third of the set-up). The processes run pinned to cpu 0 and 1 in turn,
 * each repetition between two bench_probe calls on its vCPU (bench.h): how
 * many had both probes at the session's fast level, and their least
 * set-up, are printed beside the figure. */
#define _GNU_SOURCE
#include <sys/resource.h>
#include <unistd.h>

#include "bench.h"
#include "cli/heap_page.h"
#include "cli/memory.h"
#include "vbi/road.h"
#include "vbi/sim.h"

enum { PH_DOC, PH_MODEL, PH_ROAD, PH_SIM, PH_N };
static const char *const phase_name[PH_N] = {"read and check configs/seed.json",
                                             "bridge model and modes",
                                             "road profile", "vehicles, operators, contacts"};

/* Minor faults of this thread so far (in the child the only thread:
 * vbi_blas_single_thread has shut OpenBLAS's pool down). */
static double thread_faults(void)
{
    struct rusage u;
    return getrusage(RUSAGE_THREAD, &u) == 0 ? (double)u.ru_minflt : 0.0;
}

static void fail(const vbi_error *e)
{
    fprintf(stderr, "bench: %s\n", e->msg);
    exit(1);
}

/* One fresh process: "cpu wall" of the whole set-up (as vbi_run does it,
 * model and road built inside), or with `phases` each phase in turn. */
static int child(int phases)
{
    cli_keep_freed_memory();  /* as the command's main() does first */
    vbi_blas_single_thread();
    vbi_error e;
    double cpu[PH_N + 1], wall[PH_N + 1], flt[PH_N + 1];
    flt[0] = thread_faults();
    cpu[0] = bench_thread_cpu();
    wall[0] = bench_now();
    cli_heap_huge_page(); /* as cmd_run does first, inside the clocks */
    vbi_doc *d;
    vbi_case c;
    if (vbi_doc_load("configs/seed.json", &d, &e) || vbi_doc_to_case(d, &c, &e))
        fail(&e);
    vbi_model *m = NULL;
    vbi_road *road = NULL;
    vbi_sim *s = NULL;
    if (phases) {
        cpu[1] = bench_thread_cpu();
        wall[1] = bench_now();
        flt[1] = thread_faults();
        if (vbi_model_for_case(&c, 0, &m, &e))
            fail(&e);
        cpu[2] = bench_thread_cpu();
        wall[2] = bench_now();
        flt[2] = thread_faults();
        double x0, x1;
        if (vbi_case_road_range(&c, &x0, &x1, &e) || vbi_road_create(&c.road, x0, x1, &road, &e))
            fail(&e);
        cpu[3] = bench_thread_cpu();
        wall[3] = bench_now();
        flt[3] = thread_faults();
    }
    if (vbi_sim_create(&c, m, road, &s, &e))
        fail(&e);
    cpu[PH_N] = bench_thread_cpu();
    wall[PH_N] = bench_now();
    flt[PH_N] = thread_faults();
    if (phases)
        for (int p = 0; p < PH_N; p++)
            printf("%.9f %.9f %.0f\n", cpu[p + 1] - cpu[p], wall[p + 1] - wall[p],
                   flt[p + 1] - flt[p]);
    else
        printf("%.9f %.9f %.0f\n", cpu[PH_N] - cpu[0], wall[PH_N] - wall[0], flt[PH_N] - flt[0]);
    vbi_sim_destroy(s);
    vbi_road_destroy(road);
    vbi_model_destroy(m);
    vbi_case_free(&c);
    vbi_doc_destroy(d);
    return 0;
}

/* The cross-check in one fresh process: reading the configuration plus
 * vbi_run's own set-up clock (r.setup_s, wall time up to the first step,
 * recorder included), as `vbi run` reports it. */
static int child_run(void)
{
    cli_keep_freed_memory();
    vbi_blas_single_thread();
    vbi_error e;
    const double w0 = bench_now();
    cli_heap_huge_page();
    vbi_doc *d;
    vbi_case c;
    if (vbi_doc_load("configs/seed.json", &d, &e) || vbi_doc_to_case(d, &c, &e))
        fail(&e);
    const double w1 = bench_now();
    vbi_results r;
    if (vbi_run(&c, NULL, NULL, &r, &e))
        fail(&e);
    printf("%.9f %.9f 0\n", w1 - w0 + r.setup_s, r.setup_s);
    vbi_results_free(&r);
    vbi_case_free(&c);
    vbi_doc_destroy(d);
    return 0;
}

/* Run this program with `arg` and read `rows` triples of numbers. */
static void run_child(const char *self, const char *arg, int rows, double *cpu, double *wall,
                      double *faults)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "'%s' %s", self, arg);
    FILE *p = popen(cmd, "r");
    if (!p) {
        perror("bench: popen");
        exit(1);
    }
    for (int i = 0; i < rows; i++)
        if (fscanf(p, "%lf %lf %lf", &cpu[i], &wall[i], &faults[i]) != 3) {
            fprintf(stderr, "bench: %s gave no figures\n", cmd);
            exit(1);
        }
    if (pclose(p) != 0)
        exit(1);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--child"))
        return child(0);
    if (argc > 1 && !strcmp(argv[1], "--child-phases"))
        return child(1);
    if (argc > 1 && !strcmp(argv[1], "--child-run"))
        return child_run();
    enum { REPS = 25 };
    double cpu[REPS], wall[REPS], flt[REPS], pc[PH_N][REPS], pf[PH_N][REPS], rw[REPS], rs[REPS];
    double before[REPS], after[REPS];
    const double load = bench_load();
    for (int r = 0; r < REPS; r++) {
        int vcpu = r % 2;
        if (bench_pin(vcpu) != 0 && bench_pin(vcpu = 0) != 0)
            exit(1);
        before[r] = bench_probe(vcpu);
        double none;
        run_child(argv[0], "--child", 1, &cpu[r], &wall[r], &flt[r]);
        run_child(argv[0], "--child-run", 1, &rw[r], &rs[r], &none);
        double c4[PH_N], w4[PH_N], f4[PH_N];
        run_child(argv[0], "--child-phases", PH_N, c4, w4, f4);
        for (int p = 0; p < PH_N; p++) {
            pc[p][r] = c4[p];
            pf[p][r] = f4[p];
        }
        after[r] = bench_probe(vcpu);
    }
    double t_ref = INFINITY;
    for (int r = 0; r < REPS; r++)
        t_ref = fmin(t_ref, fmin(before[r], after[r]));
    int fast;
    const double cpu_fast = bench_fast_min(cpu, before, after, REPS, t_ref, &fast);
    printf("Set-up of the seed case (80 DOFs, 10 modes, 100 m run-up), each in a fresh process, "
           "%d processes (load %.2f)\n",
           REPS, load);
    const double cmed = bench_median(cpu, REPS), wmed = bench_median(wall, REPS);
    printf("  whole set-up: thread CPU min %.3f ms (median %.3f), wall min %.3f ms (median %.3f), "
           "%.0f page faults (median)\n",
           1e3 * cpu[0], 1e3 * cmed, 1e3 * wall[0], 1e3 * wmed, bench_median(flt, REPS));
    for (int p = 0; p < PH_N; p++) {
        const double m = bench_median(pc[p], REPS);
        printf("    %-34s CPU min %.3f ms (median %.3f), %.0f faults\n", phase_name[p],
               1e3 * pc[p][0], 1e3 * m, bench_median(pf[p], REPS));
    }
    const double rwm = bench_median(rw, REPS), rsm = bench_median(rs, REPS);
    printf("  cross-check, vbi_run's own clock: configuration + setup_s wall min %.3f ms "
           "(median %.3f), setup_s alone min %.3f ms (median %.3f)\n",
           1e3 * rw[0], 1e3 * rwm, 1e3 * rs[0], 1e3 * rsm);
    printf("  at the session's fast level (both probes; bench.h; least probe %.3f ms): ", 1e3 * t_ref);
    if (fast > 0)
        printf("whole set-up CPU min %.3f ms (%d of %d processes)\n", 1e3 * cpu_fast, fast, REPS);
    else
        printf("none counted (0 of %d processes)\n", REPS);
    bench_figure("setup_seed_ms", 1e3 * cpu[0], "ms", "<=", 3.0);
    return 0;
}
