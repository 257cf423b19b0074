/* ISO 8608 random roughness by spectral representation.
 *
 * z(x) = sum_k A_k cos(2 pi n_k x + phi_k),  n_k = k / L_fft,
 *
 * with deterministic amplitudes from the target PSD and independent uniform
 * random phases (Shinozuka & Deodatis, "Simulation of stochastic processes
 * by spectral representation", Appl. Mech. Rev. 44(4), 1991; the form ISO
 * 8608 users commonly take, e.g. Agostinacchio, Ciampa & Olita, "The
 * vibrations induced by surface irregularities in road pavements - a
 * Matlab approach", Eur. Transp. Res. Rev. 6, 2014), summed for all grid
 * points at once by one FFTW real inverse transform (vbi_road_c2r, fft.c).
 *
 * Why deterministic amplitudes rather than Rayleigh ones (A_k drawn with
 * the same E[A_k^2]): with deterministic A_k every realisation has, over
 * one period L_fft, exactly the target variance sigma^2, and over a window
 * shorter than the period its mean square is an unbiased estimate of
 * sigma^2 whose spread comes only from the phases. With Rayleigh amplitudes
 * each line's energy is itself exponentially distributed, and as half of
 * the ISO w = 2 variance over [0.01, 10] sits in [0.01, 0.02] cycles/m (two
 * or three lines on a 160 m road), one realisation's RMS would wander by
 * 15-20 % even over a full period. The sum is then not Gaussian line by
 * line, but with thousands of lines it is Gaussian to a close approximation
 * (central limit theorem; Shinozuka & Deodatis 1991), which is what a road
 * model needs. What this means for the period is in vbi_road_fft_length.
 *
 * Why the cell integral rather than A_k^2 = 2 Gd(n_k) dn: the rectangle rule
 * at the left edge of a steep PSD overweights each cell by the ratio of Gd
 * at its two edges (w = 2, n1 = 0.01 and the seed case's dn = 0.0062: the
 * first cell by 62 %, the band variance by 37 %), and at a clipped band edge
 * it assigns a whole cell to a line whose cell is only partly in the band.
 * The exact integral over each cell clipped to the band makes the lines'
 * mean squares add up to integral_band Gd dn identically (to round-off).
 */
#include <math.h>
#include <string.h>

#include "common/alloc.h"
#include "common/rng.h"
#include "road/road_internal.h"
#include "road/road_wisdom.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

double vbi_road_psd_integral(double gd_n0, double waviness, double lo, double hi)
{
    if (!(hi > lo) || !(lo > 0.0))
        return 0.0;
    const double a = lo / VBI_ISO_N0;
    const double L = log(hi / lo);
    const double t = (1.0 - waviness) * L;
    const double e = (t == 0.0) ? 1.0 : expm1(t) / t;
    return gd_n0 * VBI_ISO_N0 * exp((1.0 - waviness) * log(a)) * L * e;
}

size_t vbi_road_fft_length(size_t n_grid, double dx, double n_low)
{
    /* Why the period is only as long as the grid (or 1/n_low if that is
     * longer), not several times it: with deterministic amplitudes the lines
     * are orthogonal over one period, so a grid that fills the period has
     * exactly the target variance in every realisation, while over a window
     * shorter than the period the lines closer than 1/window no longer
     * average out. Measured for class B over [0.01, 10] cycles/m on a 160 m
     * window at 1 cm (400 seeds), the spread of one realisation's RMS is
     * 1.3 % with L_fft = 164 m, 13 % with 328 m, 16 % with 655 m and
     * 18-20 % beyond (that of a Gaussian process), and the mean RMS drifts
     * about 2 % low as the spread grows (E[sqrt(ms)] < sqrt(E[ms])). A period of one grid
     * length is what makes "50 seeds average 8.00 mm within 2 %" a test
     * rather than luck. L_fft >= 1/n_low keeps n_low resolved: dn <= n_low,
     * so the cell holding n_low is a line of its own (k >= 1), within dn/2
     * of it, and its energy is that of the band above n_low only. */
    const double need_period = ceil(VBI_ROAD_MIN_PERIODS_N1 / (n_low * dx));
    if (!(need_period <= (double)VBI_ROAD_MAX_SAMPLES) || n_grid > VBI_ROAD_MAX_SAMPLES)
        return 0;
    size_t n = n_grid > (size_t)need_period ? n_grid : (size_t)need_period;
    if (n < 16)
        n = 16;
    /* 7-smooth numbers are dense (the next one is at most 2 % above n for
     * n >= 10^4), so this loop is short. */
    while (!vbi_road_is_even_7smooth(n))
        n++;
    return n <= VBI_ROAD_MAX_SAMPLES ? n : 0;
}

/* Line k (1 <= k <= n_fft/2) of vbi_road_lines from its uniform u: the one
 * definition both vbi_road_lines and vbi_road_synthesize use, so the
 * synthesis sums exactly the lines the tests check. */
static void road_line(size_t k, size_t half, double dn, double gd_n0, double waviness,
                      const double band[2], double u, double *amp, double *phase)
{
    const double lo = fmax(((double)k - 0.5) * dn, band[0]);
    const double hi = fmin(((double)k + 0.5) * dn, band[1]);
    /* (outside the band the cell is empty: the integral's 0 without calling it) */
    const double a2 = hi > lo ? 2.0 * vbi_road_psd_integral(gd_n0, waviness, lo, hi) : 0.0;
    if (k < half) {
        *amp = sqrt(a2);
        *phase = 2.0 * M_PI * u;
    } else {
        *amp = sqrt(0.5 * a2);
        *phase = (u < 0.5) ? 0.0 : M_PI;
    }
}

void vbi_road_lines(size_t n_fft, double dx, double gd_n0, double waviness,
                    const double band[2], uint64_t seed, double *amp, double *phase)
{
    const size_t half = n_fft / 2;
    const double dn = 1.0 / ((double)n_fft * dx);
    vbi_rng rng;
    vbi_rng_seed(&rng, seed);

    amp[0] = 0.0;
    phase[0] = 0.0;
    /* One uniform per line whether or not it is in the band, so line k's
     * phase depends on (seed, k) only. */
    for (size_t k = 1; k <= half; k++)
        road_line(k, half, dn, gd_n0, waviness, band, vbi_rng_uniform(&rng), &amp[k],
                  &phase[k]);
}

vbi_status vbi_road_synthesize_into(size_t n_fft, double dx, double gd_n0, double waviness,
                                    const double band[2], uint64_t seed, double (*spec)[2],
                                    double *z, vbi_error *err)
{
    if (n_fft < 2 || n_fft % 2 != 0 || n_fft > VBI_ROAD_MAX_SAMPLES)
        return vbi_error_set(err, VBI_EINVAL, "road: no transform of %zu points (odd)", n_fft);
    const size_t half = n_fft / 2;
    const double dn = 1.0 / ((double)n_fft * dx);
    vbi_rng rng;
    vbi_rng_seed(&rng, seed);

    /* FFTW's c2r computes, unnormalised, out[j] = sum_{k=0}^{n-1} Y_k
     * e^{+2 pi i j k / n} with Y_{n-k} = conj(Y_k) implied (FFTW manual §4.8
     * "What FFTW Really Computes", §4.8.3 "1d Real-data DFTs"), i.e.
     *   out[j] = Y_0 + sum_{k=1}^{n/2-1} 2 Re(Y_k e^{2 pi i j k/n}) + Re(Y_{n/2}) (-1)^j.
     * For z_j = sum_k A_k cos(2 pi j k/n + phi_k) that needs
     *   Y_k = (A_k / 2) e^{i phi_k}  (0 < k < n/2),  Y_{n/2} = A_{n/2} cos(phi_{n/2}),
     * Y_0 = 0, and no 1/n factor; each line made (vbi_road_lines' draws, in
     * its order) and stored at once. */
    spec[0][0] = 0.0;
    spec[0][1] = 0.0;
    size_t k = 1;
    for (; k <= half; k++) {
        /* Every line from the first whose cell starts at or above band[1]
         * is empty ((k - 1/2) dn grows with k), so the loop stops there and
         * the rest are zeros: the uniforms they would draw decide nothing.
         * (The Nyquist line then gets +0 where amp * cos(phase) could give
         * -0; a zero of either sign leaves every nonzero sum of the
         * transform unchanged.) */
        if (((double)k - 0.5) * dn >= band[1])
            break;
        double amp, phase;
        road_line(k, half, dn, gd_n0, waviness, band, vbi_rng_uniform(&rng), &amp, &phase);
        if (k == half) {
            spec[half][0] = amp * cos(phase);
            spec[half][1] = 0.0;
        } else if (amp != 0.0) {
            spec[k][0] = 0.5 * amp * cos(phase);
            spec[k][1] = 0.5 * amp * sin(phase);
        } else {
            /* lines outside the band (most of them: band[1] is far below
             * the Nyquist frequency) are zero without their cosine and sine
             * (0.5 * 0 * cos(phase) would be a zero too, of either sign:
             * added to the nonzero lines it changes no sum) */
            spec[k][0] = 0.0;
            spec[k][1] = 0.0;
        }
    }
    if (k <= half)
        memset(spec[k], 0, (half + 1 - k) * sizeof spec[0]);
    if (vbi_road_c2r(n_fft, spec, z))
        return vbi_error_set(err, VBI_ENOMEM, "road: FFTW could not plan a %zu-point transform",
                             n_fft);
    return VBI_OK;
}

vbi_status vbi_road_synthesize(size_t n_fft, double dx, double gd_n0, double waviness,
                               const double band[2], uint64_t seed, double *z,
                               vbi_error *err)
{
    double(*spec)[2] = vbi_malloc(n_fft / 2 + 1, sizeof *spec);
    if (!spec)
        return vbi_error_set(err, VBI_ENOMEM,
                             "road: out of memory for a %zu-point roughness synthesis", n_fft);
    const vbi_status st =
        vbi_road_synthesize_into(n_fft, dx, gd_n0, waviness, band, seed, spec, z, err);
    vbi_free(spec);
    return st;
}
