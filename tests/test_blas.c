/* vbi_blas_single_thread (issue 17): OpenBLAS's worker threads are gone
 * once it returns, and a run does not bring them back. A threaded OpenBLAS
 * starts its pool when it loads (one worker per further core), and an idle
 * worker polls for work for about 0.1 s, beside the caller's threads. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>

#include "harness.h"
#include "vbi/config.h"
#include "vbi/solve.h"

/* The threads of this process (/proc/self/task); -1 if unreadable. */
static int thread_count(void)
{
    DIR *d = opendir("/proc/self/task");
    if (!d)
        return -1;
    int n = 0;
    for (const struct dirent *e; (e = readdir(d));)
        n += e->d_name[0] != '.';
    closedir(d);
    return n;
}

static void test_pool_stopped(void)
{
    const int before = thread_count();
    /* two or more cores and no OPENBLAS_NUM_THREADS=1: the pool is up */
    fprintf(stderr, "test_blas: %d thread(s) before\n", before);
    vbi_blas_single_thread();
    CHECK_INT(thread_count(), 1);
    vbi_blas_single_thread(); /* a second call changes nothing */
    CHECK_INT(thread_count(), 1);
    /* a whole run (eigen-solve, banded and dense solves) on one thread */
    vbi_doc *doc = NULL;
    vbi_case c;
    vbi_results r;
    vbi_error err;
    CHECK_INT(vbi_doc_load(NULL, &doc, &err), VBI_OK);
    CHECK_INT(vbi_doc_set(doc, "analysis.free_vibration=0", &err), VBI_OK);
    CHECK_INT(vbi_doc_to_case(doc, &c, &err), VBI_OK);
    CHECK_INT(vbi_run(&c, NULL, NULL, &r, &err), VBI_OK);
    CHECK(r.steps > 0);
    CHECK_INT(thread_count(), 1);
    vbi_results_free(&r);
    vbi_case_free(&c);
    vbi_doc_destroy(doc);
}

int main(void)
{
    RUN(test_pool_stopped);
    return harness_finish();
}
