/* OpenBLAS single-threaded for good: vbi_blas_single_thread (vbi/solve.h). */
#include "vbi/solve.h"

/* OpenBLAS's own entry points (its cblas.h declares the first; the second
 * is exported by every threaded OpenBLAS build, for its fork handler, but
 * declared by no header). Weak, so a build against a serial OpenBLAS, which
 * has no thread pool to stop, links and runs as well. */
void openblas_set_num_threads(int num_threads) __attribute__((weak));
int blas_thread_shutdown_(void) __attribute__((weak));

/* A threaded OpenBLAS starts its pool when the library loads, from
 * OPENBLAS_NUM_THREADS or the core count, before any code of the program
 * runs; an idle worker then polls for work (sched_yield) for about 2^28
 * time-stamp ticks, 0.1 s, before it sleeps, and a call that sets the
 * thread count builds the pool again. Measured here (OpenBLAS 0.3.21,
 * Debian's pthread variant): 65 ms of CPU in the first 0.2 s of an idle
 * process, none once the pool is shut down. So: the count first, then the
 * pool down; with one thread no BLAS call starts it again. */
void vbi_blas_single_thread(void)
{
    if (openblas_set_num_threads)
        openblas_set_num_threads(1);
    if (blas_thread_shutdown_)
        blas_thread_shutdown_();
}
