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
 * earlier plans, its wisdom, does the same).
 *
 * Choosing a c2r plan is the expensive part: FFTW_ESTIMATE does not time
 * anything, but it still searches every algorithm for the transform and
 * its sub-problems, 2-4 ms for a new length of 10^4 points on the reference
 * machine (issue 17), against 0.5 ms for the transform itself. So the
 * search is made once per length at build time (scripts/road-wisdom.c,
 * the table of road_wisdom.h) and a process imports FFTW's record of its
 * outcome (fftw_import_wisdom_from_string, FFTW manual §4.7) before the
 * first plan of that length: the planner then rebuilds the same plan from
 * the record without searching, as it does anyway after every search
 * (api/apiplan.c), so the arithmetic and the bits are those of the search.
 * A length outside the table, arrays at another alignment, or an FFTW
 * whose configuration differs from the build's (the import checks FFTW's
 * signature and refuses) are planned by the search as before. */
#include <fftw3.h>
#include <stddef.h>
#include <stdio.h>

#include "road/road_internal.h"
#include "road/road_wisdom.h"

#define ROAD_FFTW_FLAGS (FFTW_ESTIMATE | FFTW_NO_SIMD)

enum { ROAD_PLANS = 8 };
static struct {
    size_t n;
    int align_in, align_out;
    fftw_plan plan;
} kept[ROAD_PLANS]; /* guarded by road_planner_lock */
static int n_kept;

static int wisdom_refused; /* FFTW refused the table once; guarded by road_planner_lock */

int vbi_road_wisdom_import(size_t n)
{
    size_t lo = 0, hi = vbi_road_wisdom_n_lengths;
    while (lo < hi) { /* the first length >= n */
        const size_t mid = lo + (hi - lo) / 2;
        if (vbi_road_wisdom_lengths[mid].n < n)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (wisdom_refused || lo == vbi_road_wisdom_n_lengths || vbi_road_wisdom_lengths[lo].n != n)
        return 0;
    const size_t e0 = vbi_road_wisdom_lengths[lo].first, e1 = vbi_road_wisdom_lengths[lo + 1].first;
    /* the text FFTW exported (one header line, one line per entry, ")");
     * the generator keeps each length within ROAD_WISDOM_MAX_ENTRIES */
    char text[ROAD_WISDOM_TEXT];
    int len = snprintf(text, sizeof text, "%s", vbi_road_wisdom_header);
    for (size_t i = e0; i < e1 && len > 0 && (size_t)len < sizeof text; i++) {
        const vbi_road_wisdom_entry *w = &vbi_road_wisdom_entries[i];
        const unsigned *f = vbi_road_wisdom_flags[w->flags];
        len += snprintf(text + len, sizeof text - (size_t)len,
                        "  (%s %d #x%x #x%x #x%x #x%x #x%x #x%x #x%x)\n",
                        vbi_road_wisdom_names[w->name], (int)w->id, f[0], f[1], f[2], w->md5[0],
                        w->md5[1], w->md5[2], w->md5[3]);
    }
    if (len > 0 && (size_t)len + 2 < sizeof text)
        len += snprintf(text + len, sizeof text - (size_t)len, ")\n");
    if (!(len > 0 && (size_t)len < sizeof text) || !fftw_import_wisdom_from_string(text)) {
        wisdom_refused = 1;
        return 0;
    }
    return 1;
}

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
        /* FFTW_WISDOM_ONLY: a plan only if FFTW already holds its record
         * (an earlier plan of this length in the process), at the cost of
         * a hash lookup otherwise; then the build's record, then search. */
        fftw_plan q = fftw_plan_dft_c2r_1d((int)n, Y, out, ROAD_FFTW_FLAGS | FFTW_WISDOM_ONLY);
        if (!q) {
            if (ai == 0 && ao == 0)
                vbi_road_wisdom_import(n);
            q = fftw_plan_dft_c2r_1d((int)n, Y, out, ROAD_FFTW_FLAGS);
        }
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
