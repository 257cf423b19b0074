/* Tyre envelopment as a moving average of the road profile.
 *
 * The tyre is taken to feel the mean elevation over a contact patch of
 * length a, the simplest envelopment model and the one the International
 * Roughness Index uses (a 250 mm moving average standing in for the tyre:
 * Sayers, "On the calculation of International Roughness Index from
 * longitudinal road profile", Transp. Res. Rec. 1501, 1995). Its transfer
 * function is H(n) = sin(pi n a)/(pi n a).
 *
 * It is applied to the piecewise-linear interpolant that vbi_road_eval
 * evaluates, integrated exactly over [x - a/2, x + a/2], rather than as a
 * box of round(a/dx) samples: the patch length is then a exactly for any a
 * (a centred box of an odd number of samples would turn 0.24 m at 2 cm
 * into 0.22 or 0.26 m),
 * and on the grid the filter is the trapezoid rule of the continuous one,
 * H_grid(n) = H(n) (pi n dx)/tan(pi n dx) when a/dx is even (the factor
 * is 1 - (pi n dx)^2/3 + ..., 3 % at n = 10 cycles/m, dx = 1 cm, where
 * H itself is already down to 0.13 for a = 0.24 m).
 */
#include <math.h>
#include <string.h>

#include "common/clones.h"
#include "road/road_internal.h"

/* Four doubles side by side (GCC's and Clang's vector extension): two SSE2
 * registers on a plain x86-64, one AVX register in vbi_road_ma_apply's AVX2
 * clone, whichever the CPU has (target_clones: chosen once, when the
 * program loads). The lanes' operations are the same IEEE products and
 * sums either way, so both clones give the same bits. */
typedef double v4d __attribute__((vector_size(4 * sizeof(double))));

size_t vbi_road_ma_reach(double length, double dx)
{
    if (!(length > 0.0))
        return 0;
    return (size_t)ceil(0.5 * length / dx);
}

/* integral over s in [-h, h] of the hat function of node j (>= 0), in
 * units of dx: the rising half on [j-1, j] and the falling half on
 * [j, j+1], each clipped to the window. */
static double hat_in_window(size_t j, double h)
{
    const double jd = (double)j;
    double w = 0.0;
    /* rising: u = s - (j-1) over [max(j-1, -h), min(j, h)] */
    double s0 = fmax(jd - 1.0, -h), s1 = fmin(jd, h);
    if (s1 > s0) {
        const double u0 = s0 - (jd - 1.0), u1 = s1 - (jd - 1.0);
        w += 0.5 * (u1 * u1 - u0 * u0);
    }
    /* falling: t = s - j over [j, min(j+1, h)], 1 - t */
    s0 = jd;
    s1 = fmin(jd + 1.0, h);
    if (s1 > s0) {
        const double t1 = s1 - jd;
        w += t1 - 0.5 * t1 * t1;
    }
    return w;
}

/* An AVX2 clone beside the default code (common/clones.h) */
VBI_CLONES
void vbi_road_ma_apply(const double *z, size_t n, double dx, double length, double *work,
                       double *out)
{
    const size_t reach = vbi_road_ma_reach(length, dx);
    if (reach == 0) {
        for (size_t i = 0; i < n; i++)
            out[i] = z[i];
        return;
    }

    /* zf_i = sum_j w_|j| z_{i+j}, w_j = (dx/a) integral_{-a/2}^{a/2} of the
     * hat function of node j: the exact average of the linear interpolant.
     * Computed for j >= 0 and mirrored, so the filter has zero phase to the
     * last bit; normalised by their computed sum, so a level profile stays
     * level to round-off. Summed directly (O(n a/dx)) rather than as a
     * difference of running integrals, whose round-off would grow with the
     * length of the road. */
    const double h = 0.5 * length / dx;
    double *w = work;
    double total = 0.0;
    for (size_t j = 0; j <= reach; j++) {
        w[j] = hat_in_window(j, h);
        total += (j == 0) ? w[j] : 2.0 * w[j];
    }
    for (size_t j = 0; j <= reach; j++)
        w[j] /= total;

    /* out[m] = w_0 z_i + sum_{j=1}^{reach} w_j (z_{i-j} + z_{i+j}), i = m + reach,
     * summed in that order of j for every m, eight outputs at a time in
     * vector lanes: their sums are independent, so they proceed side by
     * side instead of each waiting on its own chain of adds, and each lane
     * is the same sum, bit for bit, as summed alone (elementwise products
     * and adds, nothing across lanes; ISO C's -ffp-contract=off makes no
     * fused multiply-adds of them, and the AVX2 clone enables no FMA). */
    const size_t n_out = n > 2 * reach ? n - 2 * reach : 0;
    size_t m = 0;
    for (; m + 8 <= n_out; m += 8) {
        const double *c = z + m + reach;
        const v4d w0 = {w[0], w[0], w[0], w[0]};
        v4d s0, s1, a0, a1, b0, b1;
        memcpy(&a0, c, sizeof a0);
        memcpy(&a1, c + 4, sizeof a1);
        s0 = w0 * a0;
        s1 = w0 * a1;
        for (size_t j = 1; j <= reach; j++) {
            const v4d wj = {w[j], w[j], w[j], w[j]};
            memcpy(&a0, c - j, sizeof a0);
            memcpy(&a1, c - j + 4, sizeof a1);
            memcpy(&b0, c + j, sizeof b0);
            memcpy(&b1, c + j + 4, sizeof b1);
            s0 += wj * (a0 + b0);
            s1 += wj * (a1 + b1);
        }
        memcpy(out + m, &s0, sizeof s0);
        memcpy(out + m + 4, &s1, sizeof s1);
    }
    for (; m < n_out; m++) {
        const double *c = z + m + reach;
        double s = w[0] * c[0];
        for (size_t j = 1; j <= reach; j++)
            s += w[j] * (*(c - j) + c[j]);
        out[m] = s;
    }
}
