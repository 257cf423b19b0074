/* The real inverse DFT of the road synthesis, by FFTW's c2r.
 *
 *   out[j] = sum_{k=0}^{n-1} Y_k e^{+2 pi i j k / n},  Y_{n-k} = conj(Y_k),
 *
 * for even n, from Y_0..Y_{n/2} (the imaginary parts of Y_0 and Y_{n/2}
 * ignored): the unnormalised inverse of a real DFT (FFTW manual §4.8.3
 * "1d Real-data DFTs"), computed by fftw_plan_dft_c2r_1d as the road
 * synthesis has done since the first release, so that profiles keep their
 * bits. (Session 3 of issue 17 used FFTW's HC2R instead, whose plans cost
 * less to choose but whose arithmetic differs at round-off: every result on
 * a rough road moved by up to 1e-10.)
 *
 * Flags: FFTW_ESTIMATE | FFTW_NO_SIMD, those of every earlier c2r here. The
 * plan follows from n alone (no timing) and does not depend on the vector
 * units or the arrays' alignment, so the same n gives the same arithmetic,
 * hence the same bits, on every run, thread count and x86-64 machine with
 * the same FFTW. c2r overwrites its input (FFTW_DESTROY_INPUT is its
 * default, FFTW manual §4.3.2): the spectrum is scratch afterwards.
 *
 * Plans are kept, one per length (up to ROAD_PLANS lengths; the process's
 * first few), and reused through FFTW's new-array execute, which FFTW
 * allows from several threads at once (manual §5.4); only the planner
 * itself needs road_planner_lock. A kept plan is used only for arrays of
 * the alignment it was made for (manual §4.6 "New-array Execute
 * Functions"), otherwise the transform is planned, run and destroyed as
 * before. Kept plans live until the process ends (FFTW's own record of
 * earlier plans, its wisdom, does the same). */
#include <fftw3.h>
#include <stddef.h>

#include "road/road_internal.h"

#define ROAD_FFTW_FLAGS (FFTW_ESTIMATE | FFTW_NO_SIMD)

enum { ROAD_PLANS = 8 };
static struct {
    size_t n;
    int align_in, align_out;
    fftw_plan plan;
} kept[ROAD_PLANS]; /* guarded by road_planner_lock */
static int n_kept;

/* The kept plan for (n, Y, out), made and kept if there is room; NULL when
 * none fits, *fresh then holds a plan the caller destroys (NULL if FFTW
 * could not plan). Holds the planner lock throughout. */
static fftw_plan plan_for(size_t n, double (*Y)[2], double *out, fftw_plan *fresh)
{
    const int ai = fftw_alignment_of((double *)Y), ao = fftw_alignment_of(out);
    fftw_plan p = NULL;
    *fresh = NULL;
    road_planner_lock();
    for (int i = 0; i < n_kept && !p; i++)
        if (kept[i].n == n && kept[i].align_in == ai && kept[i].align_out == ao)
            p = kept[i].plan;
    if (!p) {
        fftw_plan q = fftw_plan_dft_c2r_1d((int)n, Y, out, ROAD_FFTW_FLAGS);
        if (q && n_kept < ROAD_PLANS) {
            kept[n_kept].n = n;
            kept[n_kept].align_in = ai;
            kept[n_kept].align_out = ao;
            kept[n_kept].plan = q;
            n_kept++;
            p = q;
        } else {
            *fresh = q;
        }
    }
    road_planner_unlock();
    return p;
}

int vbi_road_c2r(size_t n, double (*Y)[2], double *out)
{
    if (n < 2 || n % 2 != 0 || n > (size_t)1 << 30)
        return -1;
    fftw_plan fresh;
    const fftw_plan p = plan_for(n, Y, out, &fresh);
    if (p) {
        fftw_execute_dft_c2r(p, Y, out);
        return 0;
    }
    if (!fresh)
        return -2;
    fftw_execute(fresh);
    road_planner_lock();
    fftw_destroy_plan(fresh);
    road_planner_unlock();
    return 0;
}
