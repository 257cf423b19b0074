/* Internal interface of src/road/: the pieces of the profile generator that
 * the public functions of include/vbi/road.h are built from, exposed so that
 * tests/test_road.c can check each against an independent computation (the
 * FFT synthesis against a direct sum of cosines, the filter against its
 * transfer function). Not installed; nothing outside src/road/ and the tests
 * includes it.
 */
#ifndef VBI_ROAD_INTERNAL_H
#define VBI_ROAD_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "vbi/road.h"

/* Most samples one profile grid may hold (2^27 doubles = 1 GiB per array):
 * a spacing or range beyond this is reported as an input error naming
 * road.spacing rather than attempted. */
#define VBI_ROAD_MAX_SAMPLES ((size_t)1 << 27)

/* The synthesis period L_fft = n_fft dx is at least this many wavelengths
 * 1/band[0] of the lowest band frequency, so that the line spacing
 * dn = 1/L_fft <= band[0]: see vbi_road_fft_length for why no more. */
#define VBI_ROAD_MIN_PERIODS_N1 1.0

/* integral_{lo}^{hi} Gd(n0) (n/n0)^-w dn in m^2, exact for every w > 0
 * (w = 1 included), 0 when hi <= lo. Substituting u = n/n0:
 *   Gd(n0) n0 integral_{a}^{b} u^-w du,  a = lo/n0, b = hi/n0,
 *   integral = (b^(1-w) - a^(1-w)) / (1-w) = a^(1-w) L E((1-w) L),
 *   L = ln(b/a), E(t) = expm1(t)/t (E(0) = 1),
 * the last form free of the cancellation of the first near w = 1. */
double vbi_road_psd_integral(double gd_n0, double waviness, double lo, double hi);

/* Length of the synthesis transform for a grid of n_grid samples at spacing
 * dx with lowest band frequency n_low: the smallest even 7-smooth number
 * (2^a 3^b 5^c 7^d, a >= 1: sizes FFTW is fast for, FFTW manual §4.3.1) that
 * is >= n_grid (the period does not repeat inside the grid) and
 * >= VBI_ROAD_MIN_PERIODS_N1 / (n_low dx) (the lowest band frequency is
 * resolved: dn <= n_low). 0 if that exceeds VBI_ROAD_MAX_SAMPLES. */
size_t vbi_road_fft_length(size_t n_grid, double dx, double n_low);

/* Amplitudes A_k (m) and phases phi_k (rad) of the n_fft/2 + 1 cosines
 * z_j = sum_k A_k cos(2 pi k j / n_fft + phi_k), i.e. line k at spatial
 * frequency n_k = k / (n_fft dx):
 *   A_k^2 = 2 integral over (cell_k intersect band) of Gd dn,
 *   cell_k = [(k - 1/2) dn, (k + 1/2) dn], dn = 1/(n_fft dx),
 * so that the lines' mean squares (A_k^2/2 for k < n_fft/2, A^2 for the
 * Nyquist line, see below) add up to the band variance exactly. Phases are
 * 2 pi u_k with u_1, u_2, ... drawn in order from vbi_rng seeded with
 * `seed`; A_0 = 0 (no mean). The Nyquist line k = n_fft/2 can only carry
 * cos(phi) (-1)^j on the grid, so it is stored with amplitude A/sqrt(2)
 * and phase 0 or pi (sign from u): its mean square on the grid is then the
 * A^2/2 of its cell in every realisation, not A^2 cos^2(phi). n_fft even, >= 2; amp and phase hold n_fft/2 + 1 values. */
void vbi_road_lines(size_t n_fft, double dx, double gd_n0, double waviness,
                    const double band[2], uint64_t seed, double *amp, double *phase);

/* out[j] = sum_{k=0}^{n-1} Y_k e^{+2 pi i j k/n}, j < n, for even n and
 * Hermitian Y given as Y[0..n/2] ({re, im}; the imaginary parts of Y_0 and
 * Y_{n/2} ignored): the unnormalised c2r, by FFTW's c2r (fft.c; one plan
 * per length, kept). Y is overwritten (c2r's scratch); out must not overlap
 * it. Returns 0, -1 for an odd or zero n, -2 when FFTW cannot plan. */
int vbi_road_c2r(size_t n, double (*Y)[2], double *out);

/* The n_fft samples z_j (m), j = 0..n_fft-1, of the line sum of
 * vbi_road_lines (same arguments, same lines) through one real inverse
 * transform (vbi_road_c2r), into the caller's z[n_fft]. Allocates its own
 * workspace and frees it before returning. VBI_ENOMEM if memory is not
 * had, VBI_EINVAL for an odd n_fft. */
vbi_status vbi_road_synthesize(size_t n_fft, double dx, double gd_n0, double waviness,
                               const double band[2], uint64_t seed, double *z,
                               vbi_error *err);
/* vbi_road_synthesize in the caller's workspace spec[n_fft/2 + 1] (the
 * spectrum, overwritten by the transform; free for other use afterwards):
 * the same samples bit for bit, and no memory of its own beyond FFTW's
 * plan. */
vbi_status vbi_road_synthesize_into(size_t n_fft, double dx, double gd_n0, double waviness,
                                    const double band[2], uint64_t seed, double (*spec)[2],
                                    double *z, vbi_error *err);

/* Moving average of length `length` (m) of the piecewise-linear interpolant
 * of z[0..n) at spacing dx, evaluated at the samples:
 *   zf(x_i) = (1/a) integral_{x_i - a/2}^{x_i + a/2} z_lin(s) ds.
 * It needs vbi_road_ma_reach(length, dx) = ceil(a / (2 dx)) samples on each
 * side, so out[m] = zf(x_{m + reach}) for m = 0..n - 2 reach - 1 (n must be
 * > 2 reach). `work` holds reach + 1 doubles (the weights). Transfer
 * function on the grid: H(n) (pi n dx)/tan(pi n dx) when a/dx is even,
 * H(n) = sin(pi n a)/(pi n a) (tests/test_road.c has the general case). */
size_t vbi_road_ma_reach(double length, double dx);
void vbi_road_ma_apply(const double *z, size_t n, double dx, double length, double *work,
                       double *out);

/* FFTW's planner is not thread-safe (FFTW manual §5.4): every plan creation
 * and destruction in src/road/ holds this one process-wide mutex. A pthread
 * mutex rather than an OpenMP critical section, which binds only the threads
 * of one OpenMP contention group: callers of the shared library (two Python
 * threads) are threads OpenMP never started. */
void road_planner_lock(void);
void road_planner_unlock(void);

#endif
