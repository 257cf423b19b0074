/* The real inverse DFT of the road synthesis, by FFTW.
 *
 *   out[j] = sum_{k=0}^{n-1} Y_k e^{+2 pi i j k / n},  Y_{n-k} = conj(Y_k),
 *
 * for even n, from Y_0..Y_{n/2} (the imaginary parts of Y_0 and Y_{n/2}
 * ignored): the unnormalised inverse of a real DFT. FFTW computes it as the
 * r2r kind FFTW_HC2R on the "halfcomplex" array
 *   hc[k] = Re Y_k (0 <= k <= n/2),  hc[n-k] = Im Y_k (0 < k < n/2)
 * (FFTW manual §4.3.5 "Real-to-Real Transform Kinds" and §4.8.5 "1d Real-odd
 * ... / halfcomplex format"), the same sum as its c2r.
 *
 * Why HC2R and not fftw_plan_dft_c2r_1d: one road is one transform, and on
 * this machine (FFTW 3.3.10, a new process, FFTW_ESTIMATE) choosing a c2r
 * plan for the 7-smooth lengths of 10^4 points vbi_road_fft_length gives
 * took 1.5-4.5 ms against 0.2-0.4 ms for the transform, most of the set-up
 * of a run (issue 17); an HC2R plan of the same length took 0.3-0.7 ms,
 * including FFTW's one-time set-up of its solvers. Repeated lengths are
 * planned from FFTW's own record of earlier ESTIMATE plans (0.03-0.07 ms).
 *
 * FFTW_ESTIMATE | FFTW_NO_SIMD: the plan follows from n alone (no timing)
 * and does not depend on the vector units or the arrays' alignment, so the
 * same n gives the same arithmetic, hence the same bits, on every run,
 * thread count and x86-64 machine with the same FFTW. The planner is not
 * thread-safe (FFTW manual §5.4): plan creation and destruction hold
 * road_planner_lock; fftw_execute may run concurrently. */
#include <fftw3.h>
#include <stddef.h>

#include "common/alloc.h"
#include "road/road_internal.h"

int vbi_road_hc2r(size_t n, double *hc, double *out)
{
    if (n < 2 || n % 2 != 0 || n > (size_t)1 << 30)
        return -1;
    road_planner_lock();
    fftw_plan plan = fftw_plan_r2r_1d((int)n, hc, out, FFTW_HC2R,
                                      FFTW_ESTIMATE | FFTW_NO_SIMD | FFTW_DESTROY_INPUT);
    road_planner_unlock();
    if (!plan)
        return -2;
    fftw_execute(plan);
    road_planner_lock();
    fftw_destroy_plan(plan);
    road_planner_unlock();
    return 0;
}

int vbi_road_c2r(size_t n, double (*Y)[2], double *out)
{
    if (n < 2 || n % 2 != 0 || n > (size_t)1 << 30)
        return -1;
    const size_t half = n / 2;
    double *hc = vbi_malloc(n, sizeof *hc);
    if (!hc)
        return -2;
    hc[0] = Y[0][0];
    for (size_t k = 1; k < half; k++) {
        hc[k] = Y[k][0];
        hc[n - k] = Y[k][1];
    }
    hc[half] = Y[half][0];
    const int rc = vbi_road_hc2r(n, hc, out);
    vbi_free(hc);
    return rc;
}
