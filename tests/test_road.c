/* Tests of src/road/: ISO 8608 classes, the spectral synthesis against a
 * direct sum and against the variance and slope of the target PSD, seeds,
 * the envelopment filter against its transfer function, features, file
 * profiles, every input error and every failed allocation of
 * vbi_road_create.
 */
#include <fftw3.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/rng.h"
#include "harness.h"
#include "road/road_internal.h"
#include "road/road_wisdom.h"
#include "vbi/road.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- helpers ------------------------------------------------------------ */

static vbi_road *make_road(const vbi_road_params *p, double x_from, double x_to)
{
    vbi_road *r = NULL;
    vbi_error e;
    vbi_error_clear(&e);
    vbi_status st = vbi_road_create(p, x_from, x_to, &r, &e);
    if (st != VBI_OK)
        fprintf(stderr, "vbi_road_create: %s: %s\n", vbi_status_name(st), e.msg);
    return r;
}

/* Mean square of a road's samples (about zero: the generated process has
 * zero mean, and subtracting a window mean would bias the estimate low by
 * the power of the lines longer than the window). */
static double mean_square(const vbi_road *r)
{
    const double *z;
    size_t n = vbi_road_samples(r, &z, NULL, NULL);
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += z[i] * z[i];
    return s / (double)n;
}

/* Free-slope least-squares line ln P = c + s ln n over n in [n1, n2], with
 * the standard error of s from the residuals. */
static void fit_loglog(const double *freq, const double *psd, size_t count, double n1,
                       double n2, double *slope, double *slope_se)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    size_t m = 0;
    for (size_t i = 0; i < count; i++) {
        if (freq[i] < n1 || freq[i] > n2 || !(psd[i] > 0))
            continue;
        const double x = log(freq[i]), y = log(psd[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
        m++;
    }
    const double mx = sx / m, my = sy / m;
    const double Sxx = sxx - m * mx * mx, Sxy = sxy - m * mx * my;
    const double s = Sxy / Sxx, c = my - s * mx;
    double rss = 0;
    for (size_t i = 0; i < count; i++) {
        if (freq[i] < n1 || freq[i] > n2 || !(psd[i] > 0))
            continue;
        const double r = log(psd[i]) - c - s * log(freq[i]);
        rss += r * r;
    }
    *slope = s;
    *slope_se = sqrt(rss / (double)(m - 2) / Sxx);
}

/* ---- ISO classes, theory, seeds ----------------------------------------- */

static void test_class_gd(void)
{
    vbi_error e;
    double gd, lo, hi;
    /* ISO 8608:2016 geometric means; exact binary scaling, so exact. */
    const double expect[8] = {16e-6, 64e-6, 256e-6, 1024e-6, 4096e-6, 16384e-6, 65536e-6,
                              262144e-6};
    for (int k = 0; k < 8; k++) {
        CHECK_INT(vbi_road_class_gd((char)('A' + k), &gd, &lo, &hi, &e), VBI_OK);
        CHECK_REL(gd, expect[k], 1e-15); /* a decimal literal vs 16e-6*4^k: 1 ulp */
        CHECK(lo == 0.5 * gd && hi == 2.0 * gd);
        CHECK(vbi_road_class_of(gd) == 'A' + k);
    }
    /* Class limits: [gd/2, 2 gd), neighbours sharing the same double. */
    vbi_road_class_gd('B', NULL, &lo, &hi, &e);
    CHECK(vbi_road_class_of(lo) == 'B');
    CHECK(vbi_road_class_of(nextafter(lo, 0)) == 'A');
    CHECK(vbi_road_class_of(hi) == 'C');
    CHECK(vbi_road_class_of(7.9e-6) == '?');
    CHECK(vbi_road_class_of(0.6) == '?');
    CHECK(vbi_road_class_of(NAN) == '?');

    for (const char *bad = "IbZ@"; *bad; bad++) {
        vbi_error_clear(&e);
        CHECK_INT(vbi_road_class_gd(*bad, &gd, NULL, NULL, &e), VBI_EINVAL);
        CHECK_STR_CONTAINS(e.msg, "road.class");
        CHECK(strchr(e.msg, *bad) != NULL);
    }
    CHECK_INT(vbi_road_class_gd('\n', &gd, NULL, NULL, &e), VBI_EINVAL);
    CHECK_STR_CONTAINS(e.msg, "character code 10");
}

static void test_variance_theory(void)
{
    const double gd = 7.31e-5, n1 = 0.0137, n2 = 8.63;
    /* w = 2 closed form of the header. Tolerances 1e-13: both sides are a
     * handful of correctly rounded operations (expm1/log forms vs 1/n). */
    CHECK_REL(vbi_road_variance_theory(gd, 2.0, n1, n2),
              gd * VBI_ISO_N0 * VBI_ISO_N0 * (1.0 / n1 - 1.0 / n2), 1e-13);
    /* w = 1: Gd n0 ln(n2/n1). */
    CHECK_REL(vbi_road_variance_theory(gd, 1.0, n1, n2), gd * VBI_ISO_N0 * log(n2 / n1),
              1e-13);
    /* General w by the textbook form (b^(1-w) - a^(1-w))/(1-w), which is
     * well conditioned away from w = 1. */
    const double ws[3] = {1.5, 2.5, 3.0};
    for (int i = 0; i < 3; i++) {
        const double w = ws[i];
        const double ref = gd * pow(VBI_ISO_N0, w) *
                           (pow(n2, 1 - w) - pow(n1, 1 - w)) / (1 - w);
        CHECK_REL(vbi_road_variance_theory(gd, w, n1, n2), ref, 1e-12);
    }
    /* Continuity through w = 1: the (1-w) L expm1 form has no 0/0. Over a
     * step of 1e-9 in w the variance changes by ~|d ln var/dw| 1e-9 ~ 4e-9
     * (d/dw of the integrand is -ln(n/n0), |ln| <= 2), hence 1e-8. */
    const double v1 = vbi_road_variance_theory(gd, 1.0, n1, n2);
    CHECK_REL(vbi_road_variance_theory(gd, 1.0 + 1e-9, n1, n2), v1, 1e-8);
    CHECK_REL(vbi_road_variance_theory(gd, 1.0 - 1e-9, n1, n2), v1, 1e-8);
    /* Additivity over sub-bands. */
    const double split = 0.4117;
    CHECK_REL(vbi_road_variance_theory(gd, 2.5, n1, split) +
                  vbi_road_variance_theory(gd, 2.5, split, n2),
              vbi_road_variance_theory(gd, 2.5, n1, n2), 1e-13);
    CHECK(vbi_road_variance_theory(gd, 2.0, n2, n1) == 0.0);
}

static void test_seed_for(void)
{
    CHECK(vbi_road_seed_for(1, 0) == 1);
    CHECK(vbi_road_seed_for(0x5eedULL, 0) == 0x5eedULL);
    /* Distinct seeds for a study's realisations (a bijection in i), and
     * different bases giving different streams. */
    enum { N = 2000 };
    static uint64_t s[N];
    for (uint64_t i = 0; i < N; i++)
        s[i] = vbi_road_seed_for(1, i);
    int dup = 0;
    for (int i = 0; i < N; i++)
        for (int j = i + 1; j < N; j++)
            dup += s[i] == s[j];
    CHECK_INT(dup, 0);
    CHECK(vbi_road_seed_for(1, 1) != vbi_road_seed_for(2, 1));
    CHECK(vbi_road_seed_for(1, 1) != 2u && vbi_road_seed_for(2, 0) == 2u);
    /* Documented formula: M(base ^ M(i + g) + g). */
    uint64_t t = 17, u;
    u = 0x2a ^ vbi_splitmix64(&t);
    CHECK(vbi_road_seed_for(0x2a, 17) == vbi_splitmix64(&u));
}

static void test_class_gd_random(void)
{
    vbi_error e;
    double lo, hi;
    vbi_road_class_gd('C', NULL, &lo, &hi, &e);
    enum { N = 4000 };
    double sum = 0;
    int inside = 1;
    for (uint64_t i = 0; i < N; i++) {
        double gd;
        CHECK_INT(vbi_road_class_gd_random('C', vbi_road_seed_for(93, i), &gd, &e), VBI_OK);
        inside &= gd >= lo && gd < hi && vbi_road_class_of(gd) == 'C';
        sum += log(gd / lo) / log(hi / lo);
    }
    CHECK(inside);
    /* Log-uniform: log(gd/lo)/log(hi/lo) is U(0,1), mean 1/2, standard
     * deviation 1/sqrt(12); the mean of N has standard error
     * 1/sqrt(12 N) = 0.0046 and 4 of those bound a correct generator. */
    CHECK_NEAR(sum / N, 0.5, 4.0 / sqrt(12.0 * N));
    double a, b;
    vbi_road_class_gd_random('E', 4711, &a, &e);
    vbi_road_class_gd_random('E', 4711, &b, &e);
    CHECK(a == b);
    CHECK_INT(vbi_road_class_gd_random('J', 4711, &a, &e), VBI_EINVAL);
    CHECK_STR_CONTAINS(e.msg, "road.class");
}

/* ---- synthesis ---------------------------------------------------------- */

static void test_lines_exact_energy(void)
{
    /* The lines' mean squares add up to the integral over the band,
     * whatever the cells and w: A_k^2/2 for k < n/2, and A_{n/2}^2 for the
     * Nyquist line (stored as A/sqrt(2) with phase 0 or pi, whose square
     * wave has mean square A'^2). The tolerance 1e-12 is round-off over
     * ~n/2 positive terms; the left-edge rectangle rule this replaces,
     * sum 2 Gd(n1 + k dn) dn / 2, is off by tens of percent. */
    struct { size_t n; double dx, gd, w, n1, n2; } c[] = {
        {16200, 0.01, 64e-6, 2.0, 0.01, 10.0},
        {10080, 0.0173, 3.7e-5, 1.0, 0.0211, 17.3},
        {4410, 0.043, 256e-6, 1.5, 0.0103, 11.6},
        {6048, 0.02, 1.3e-5, 2.5, 0.047, 25.0}, /* band up to Nyquist */
        {8820, 0.0125, 1024e-6, 3.0, 0.0093, 13.9},
    };
    for (size_t t = 0; t < sizeof c / sizeof c[0]; t++) {
        const size_t h = c[t].n / 2;
        double *amp = malloc((h + 1) * sizeof *amp), *ph = malloc((h + 1) * sizeof *ph);
        const double band[2] = {c[t].n1, c[t].n2};
        vbi_road_lines(c[t].n, c[t].dx, c[t].gd, c[t].w, band, 77, amp, ph);
        double e = 0, rect = 0;
        const double dn = 1.0 / (c[t].n * c[t].dx);
        for (size_t k = 0; k <= h; k++)
            e += (k < h ? 0.5 : 1.0) * amp[k] * amp[k];
        for (double nk = c[t].n1; nk < c[t].n2; nk += dn)
            rect += c[t].gd * pow(nk / VBI_ISO_N0, -c[t].w) * fmin(dn, c[t].n2 - nk);
        const double var = vbi_road_variance_theory(c[t].gd, c[t].w, c[t].n1, c[t].n2);
        CHECK_REL(e, var, 1e-12);
        CHECK(amp[0] == 0.0);
        if (t == 0) /* the bias the cell integral removes: +37 % here */
            CHECK(rect / var - 1 > 0.2);
        free(amp);
        free(ph);
    }
}

static void test_fft_equals_direct_sum(void)
{
    /* n = 1680 = 2^4 3 5 7 (FFTW's mixed-radix path), band up to Nyquist so
     * the special k = n/2 line is included. */
    const size_t n = 1680, h = n / 2;
    const double dx = 0.0137, band[2] = {0.0443, 0.5 / 0.0137};
    const double gd = 2.9e-4, w = 2.3;
    const uint64_t seed = 0x9b1d;
    double *z = malloc(n * sizeof *z);
    double *amp = malloc((h + 1) * sizeof *amp), *ph = malloc((h + 1) * sizeof *ph);
    vbi_error e;
    CHECK_INT(vbi_road_synthesize(n, dx, gd, w, band, seed, z, &e), VBI_OK);
    vbi_road_lines(n, dx, gd, w, band, seed, amp, ph);
    CHECK(amp[h] > 0.0);
    double a2 = 0, maxerr = 0;
    for (size_t k = 0; k <= h; k++)
        a2 += amp[k] * amp[k];
    for (size_t j = 0; j < n; j++) {
        /* Reduce k j mod n exactly in integers so cos gets an accurate
         * argument: the direct sum is then good to round-off too. */
        double s = 0;
        for (size_t k = 1; k <= h; k++)
            s += amp[k] * cos(2.0 * M_PI * (double)((k * j) % n) / (double)n + ph[k]);
        maxerr = fmax(maxerr, fabs(s - z[j]));
    }
    /* Both are sums of ~n/2 terms of size <= max A_k; round-off grows like
     * eps sqrt(n) log2(n) |A| ~ 1e-13 |A|. 1e-12 sqrt(sum A^2) is round-off
     * with a margin, 1e10 times tighter than any real mistake (a factor 2,
     * a sign, a shifted line). */
    CHECK(maxerr <= 1e-12 * sqrt(a2));
    if (!(maxerr <= 1e-12 * sqrt(a2)))
        fprintf(stderr, "  max |fft - direct| = %g, |A| = %g\n", maxerr, sqrt(a2));
    free(z);
    free(amp);
    free(ph);
}

/* vbi_road_c2r (FFTW's c2r) against the definition summed directly,
 *   out[j] = Re Y_0 + 2 sum_{k=1}^{n/2-1} (Re Y_k cos t_jk - Im Y_k sin t_jk)
 *            + Re Y_{n/2} (-1)^j,  t_jk = 2 pi (j k mod n) / n,
 * with cos and sin from a table of the n angles 2 pi m / n (each to within
 * an ulp; j k reduced mod n exactly in integers), on lengths with radices
 * 2, 4, 3, 5, 7, primes above 7 (11, 13, 61, 67), n = 2, 16384 (the seed
 * case's) and 16464 = 2^4 3 7^3; Hermitian spectra with nonzero imaginary
 * parts at 0 and n/2, which must be ignored. Tolerance: both add n terms
 * of size <= |Y_k| in different orders, round-off about eps sum|Y| with
 * random-walk growth (measured here: at most 1.0 eps sum|Y|, at n = 16384;
 * the table's angles add an ulp per term); 1e-14 sum|Y| is 45 eps, a margin
 * of 20 over that and 14 orders below any wrong twiddle, sign, index or
 * scaling (errors of order sum|Y|). Y is c2r's scratch (overwritten), so
 * the sum reads a copy. Bad lengths are refused. */
static void test_c2r_against_direct_sum(void)
{
    static const size_t ns[] = {2, 4, 6, 8, 10, 14, 16, 22, 26, 30, 42, 64, 98, 122, 250,
                                134, 1680, 2048, 4374, 8820, 16384, 16464};
    vbi_rng rng;
    vbi_rng_seed(&rng, 0xf0f0);
    for (size_t t = 0; t < sizeof ns / sizeof ns[0]; t++) {
        const size_t n = ns[t], h = n / 2;
        double(*Y)[2] = malloc((h + 1) * sizeof *Y), (*Y0)[2] = malloc((h + 1) * sizeof *Y0);
        double *a = malloc(n * sizeof *a), *c = malloc(n * sizeof *c), *s = malloc(n * sizeof *s);
        double norm = 0;
        for (size_t k = 0; k <= h; k++) {
            Y[k][0] = Y0[k][0] = vbi_rng_uniform(&rng) - 0.5;
            Y[k][1] = Y0[k][1] = vbi_rng_uniform(&rng) - 0.5;
            norm += (k == 0 || k == h ? 1.0 : 2.0) * hypot(Y[k][0], Y[k][1]);
        }
        for (size_t m = 0; m < n; m++) {
            c[m] = cos(2.0 * M_PI * (double)m / (double)n);
            s[m] = sin(2.0 * M_PI * (double)m / (double)n);
        }
        CHECK_INT(vbi_road_c2r(n, Y, a), 0);
        double worst = 0;
        for (size_t j = 0; j < n; j++) {
            double sum = 0;
            for (size_t k = 1; k < h; k++) {
                const size_t m = (j * k) % n;
                sum += Y0[k][0] * c[m] - Y0[k][1] * s[m];
            }
            const double ref = Y0[0][0] + 2.0 * sum + (j % 2 ? -Y0[h][0] : Y0[h][0]);
            worst = fmax(worst, fabs(a[j] - ref));
        }
        if (!(worst <= 1e-14 * norm))
            fprintf(stderr, "  n = %zu: max |c2r - direct| = %g (sum |Y| %g)\n", n, worst, norm);
        CHECK(worst <= 1e-14 * norm);
        free(Y);
        free(Y0);
        free(a);
        free(c);
        free(s);
    }
    double Y[70][2] = {{0}}, out[140];
    CHECK_INT(vbi_road_c2r(7, Y, out), -1);   /* odd */
    CHECK_INT(vbi_road_c2r(0, Y, out), -1);
}

/* The build's table of FFTW plans (scripts/road-wisdom.c, road_wisdom.h)
 * against FFTW's own search, from a planner that knows nothing: for
 * lengths across the table (its first and last, the seed case's 16384,
 * radices 3, 5, 7 and a mixed one), the imported record alone must make a
 * plan (FFTW_WISDOM_ONLY: no search allowed), that plan must be the very
 * one the search then chooses (fftw_sprint_plan's description of every
 * solver and codelet, character for character), and both must give the
 * same bits on the same spectrum. A length outside the table imports
 * nothing. (The table is made by this build's FFTW, so the import cannot
 * be refused here.) */
static void test_wisdom_table_is_the_search(void)
{
    static const size_t ns[] = {16, 1680, 4374, 8820, 15750, 16384, 20160, 262144};
    const unsigned flags = FFTW_ESTIMATE | FFTW_NO_SIMD;
    vbi_rng rng;
    vbi_rng_seed(&rng, 0x715d);
    CHECK(vbi_road_wisdom_n_lengths > 0);
    CHECK_INT((long long)vbi_road_wisdom_lengths[0].n, 16);
    CHECK_INT((long long)vbi_road_wisdom_lengths[vbi_road_wisdom_n_lengths - 1].n, 262144);
    for (size_t t = 0; t < sizeof ns / sizeof ns[0]; t++) {
        const size_t n = ns[t], h = n / 2;
        fftw_complex *Y = fftw_malloc((h + 1) * sizeof *Y), *Y2 = fftw_malloc((h + 1) * sizeof *Y2);
        double *a = fftw_malloc(n * sizeof *a), *b = fftw_malloc(n * sizeof *b);
        for (size_t k = 0; k <= h; k++)
            Y[k][0] = vbi_rng_uniform(&rng) - 0.5, Y[k][1] = vbi_rng_uniform(&rng) - 0.5;
        memcpy(Y2, Y, (h + 1) * sizeof *Y);
        fftw_forget_wisdom();
        road_planner_lock();
        const int imported = vbi_road_wisdom_import(n);
        fftw_plan p1 = fftw_plan_dft_c2r_1d((int)n, Y, a, flags | FFTW_WISDOM_ONLY);
        fftw_forget_wisdom();
        fftw_plan p2 = fftw_plan_dft_c2r_1d((int)n, Y2, b, flags);
        road_planner_unlock();
        CHECK_INT(imported, 1);
        CHECK(p1 != NULL && p2 != NULL);
        if (p1 && p2) {
            char *s1 = fftw_sprint_plan(p1), *s2 = fftw_sprint_plan(p2);
            CHECK(s1 && s2 && strcmp(s1, s2) == 0);
            if (s1 && s2 && strcmp(s1, s2) != 0)
                fprintf(stderr, "  n = %zu: table's plan\n%s\nsearch's plan\n%s\n", n, s1, s2);
            free(s1);
            free(s2);
            fftw_execute(p1);
            fftw_execute(p2);
            CHECK(memcmp(a, b, n * sizeof *a) == 0);
        }
        road_planner_lock();
        fftw_destroy_plan(p1);
        fftw_destroy_plan(p2);
        road_planner_unlock();
        fftw_free(Y);
        fftw_free(Y2);
        fftw_free(a);
        fftw_free(b);
    }
    road_planner_lock();
    CHECK_INT(vbi_road_wisdom_import(22), 0);     /* 2 x 11: not 7-smooth */
    CHECK_INT(vbi_road_wisdom_import(263424), 0); /* 7-smooth, beyond the table */
    road_planner_unlock();
}

static void test_variance_full_period(void)
{
    /* Deterministic amplitudes: every realisation's variance over one
     * period is sum A^2/2 = sigma^2 exactly (the lines are orthogonal over
     * the period), for each seed, not only on average. Tolerance: round-off
     * of a sum of n squares, 1e-12. */
    const size_t n = 8820;
    const double dx = 0.0125, band[2] = {0.0093, 13.9};
    const double ws[4] = {1.0, 1.5, 2.5, 3.0};
    double *z = malloc(n * sizeof *z);
    for (int i = 0; i < 4; i++) {
        for (uint64_t s = 0; s < 3; s++) {
            CHECK_INT(vbi_road_synthesize(n, dx, 3.3e-4, ws[i], band, 1000 + s, z, NULL),
                      VBI_OK);
            double ms = 0, mean = 0;
            for (size_t j = 0; j < n; j++)
                ms += z[j] * z[j], mean += z[j];
            CHECK_REL(ms / n, vbi_road_variance_theory(3.3e-4, ws[i], band[0], band[1]),
                      1e-12);
            /* no DC line: the period mean is zero to round-off */
            CHECK(fabs(mean / n) <= 1e-13 * sqrt(ms / n));
        }
    }
    free(z);
}

static void test_variance_window_statistical(void)
{
    /* A road shorter than the synthesis period (the period is at least
     * 1/band[0]) sees the lines closer than 1/length not averaging out, so
     * one realisation's mean square over it is random. Its expectation is
     * still sigma^2 exactly (E cos^2 = 1/2 per line, cross terms have zero
     * mean under independent phases), for any w. Tolerance derived from the
     * number of realisations: the mean of N independent mean squares has
     * standard error s/sqrt(N) (s their sample standard deviation), and by
     * the central limit theorem a correct generator lands within 4 of those
     * with probability 1 - 6e-5; the seeds are fixed, so the test is
     * deterministic. The 1e-12 floor covers cases where s is ~0. */
    struct { double gd, w, n1, n2, dx, x0, x1; } c[] = {
        {256e-6, 2.0, 0.01, 10.0, 0.01, -23.7, 41.9},       /* class C, 66 of 100 m */
        {3.71e-5, 1.5, 0.0043, 7.9, 0.025, -61.3, 87.55},   /* w = 1.5, 149 of 233 m */
        {16e-6, 2.5, 0.0117, 18.2, 0.02, 0.0, 37.9},        /* class A, w = 2.5, 38 of 86 m */
        {1024e-6, 3.0, 0.0017, 9.3, 0.05, -140.0, 214.0},   /* class D, w = 3, 354 of 588 m */
        {1.13e-4, 1.0, 0.013, 23.7, 0.0137, -5.1, 19.3},    /* w = 1, 24 of 77 m */
        {64e-6, 2.0, 0.01, 10.0, 0.01, -100.0, 61.3},       /* the seed case: fills it */
    };
    enum { N = 64 };
    for (size_t t = 0; t < sizeof c / sizeof c[0]; t++) {
        vbi_road_params p;
        vbi_road_params_default(&p);
        p.gd_n0 = c[t].gd;
        p.waviness = c[t].w;
        p.band[0] = c[t].n1;
        p.band[1] = c[t].n2;
        p.spacing = c[t].dx;
        double ms[N], mean = 0, ss = 0;
        for (int i = 0; i < N; i++) {
            p.seed = vbi_road_seed_for(2024, (uint64_t)i);
            vbi_road *r = make_road(&p, c[t].x0, c[t].x1);
            CHECK(r != NULL);
            ms[i] = r ? mean_square(r) : 0;
            mean += ms[i];
            vbi_road_destroy(r);
        }
        mean /= N;
        for (int i = 0; i < N; i++)
            ss += (ms[i] - mean) * (ms[i] - mean);
        const double s = sqrt(ss / (N - 1));
        const double var = vbi_road_variance_theory(c[t].gd, c[t].w, c[t].n1, c[t].n2);
        CHECK_NEAR(mean, var, 4.0 * s / sqrt((double)N) + 1e-12 * var);
        if (t == 5) {
            /* A grid that fills its period has nearly the exact variance in
             * every realisation: the spread of the mean square is a small
             * fraction (measured 0.6 %) of sigma^2; 2 % flags a regression
             * to a long period, where it is 25 %. */
            CHECK(s / var < 0.02);
        }
    }
}

static void test_psd_slope(void)
{
    /* Welch estimate of generated profiles: the log-log slope is -w and the
     * fixed-slope fit gives Gd(n0). 4 seeds x 39 segments of 1024 samples
     * (20.48 m) averaged, free-slope fit over [0.5, 8] cycles/m (bins 10 to
     * 164: the Hann window's smoothing of the curved spectrum biases bin k
     * by P''/(2P) x (kernel variance 1/3 bin^2, by Parseval on the window's
     * derivative) = w(w+1)/(6 k^2), <= 2 % from bin 10 up; 8 is well below
     * the band edge 12). */
    const double ws[3] = {1.5, 2.5, 3.0};
    const double gd = 5.3e-5;
    enum { SEG = 1024, NS = 4 };
    double freq[SEG / 2 + 1], psd[SEG / 2 + 1], acc[SEG / 2 + 1];
    for (int i = 0; i < 3; i++) {
        vbi_road_params p;
        vbi_road_params_default(&p);
        p.gd_n0 = gd;
        p.waviness = ws[i];
        p.band[0] = 0.05;
        p.band[1] = 12.0;
        p.spacing = 0.02;
        memset(acc, 0, sizeof acc);
        size_t count = 0;
        for (int s = 0; s < NS; s++) {
            p.seed = vbi_road_seed_for(31, (uint64_t)s);
            vbi_road *r = make_road(&p, 0.0, 409.5);
            const double *z;
            double dx;
            size_t n = vbi_road_samples(r, &z, NULL, &dx);
            vbi_error e;
            CHECK_INT(vbi_road_psd_estimate(z, n, dx, SEG, freq, psd, &count, &e), VBI_OK);
            for (size_t k = 0; k < count; k++)
                acc[k] += psd[k] / NS;
            vbi_road_destroy(r);
        }
        CHECK_INT(count, SEG / 2 + 1);
        double slope, se;
        fit_loglog(freq, acc, count, 0.5, 8.0, &slope, &se);
        /* The slope's standard error from the residuals (~0.01 here) counts
         * every point as independent; Hann bins 1 apart are correlated
         * (overlap of their kernels), which widens it by at most sqrt(3)
         * (three bins sharing one kernel), so 4 sqrt(3) se plus 0.02 for the
         * smoothing bias, which falls from 2 % to 0 across the fit range
         * (measured: slopes 0.006-0.008 shallower, se 0.0035). */
        CHECK_NEAR(slope, -ws[i], 4.0 * sqrt(3.0) * se + 0.02);
        /* Fixed-slope Gd: the average of ln P over 155 bins, each the mean
         * of 156 segments (relative noise 1/sqrt(156 x 0.95) = 8 % per bin,
         * 0.95 for the 50 % Hann overlap), the bins correlated in threes:
         * standard error 8 % / sqrt(155/3) = 1.1 %, plus the log bias
         * -1/(2 nu) = -0.3 % and the ~0.1 % mean smoothing bias; 3 %. */
        const double fit = vbi_road_fit_gd_n0(freq, acc, count, ws[i], 0.5, 8.0);
        CHECK_REL(fit, gd, 0.03);
    }
}

static void test_psd_scaling(void)
{
    /* A cosine of amplitude A at a bin frequency: Hann spreads it over
     * three bins with weights 1/4, 1, 1/4 of the centre, and the one-sided
     * PSD summed times dn returns the variance A^2/2 exactly (Parseval for
     * the windowed tone with the S2 normalisation). Tolerance: round-off. */
    enum { SEG = 512, N = 4096 };
    const double dx = 0.0173, A = 3.17e-3;
    const double f = 37.0 / (SEG * dx);
    static double z[N];
    for (int j = 0; j < N; j++)
        z[j] = A * cos(2 * M_PI * f * j * dx + 0.61) + 2.2e-3; /* offset is removed */
    double freq[SEG / 2 + 1], psd[SEG / 2 + 1];
    size_t count;
    vbi_error e;
    CHECK_INT(vbi_road_psd_estimate(z, N, dx, SEG, freq, psd, &count, &e), VBI_OK);
    double sum = 0;
    for (size_t k = 0; k < count; k++)
        sum += psd[k];
    const double dn = freq[1] - freq[0];
    CHECK_REL(dn, 1.0 / (SEG * dx), 1e-14);
    CHECK_REL(sum * dn, 0.5 * A * A, 1e-12);
    CHECK_REL(psd[37], 4.0 * psd[36], 1e-9);
    CHECK(psd[0] < 1e-20 * psd[37]);

    /* Fixed-slope fit of exact ISO points returns Gd(n0) exactly. */
    double fr[40], ps[40];
    for (int i = 0; i < 40; i++) {
        fr[i] = 0.013 * pow(1.2, i);
        ps[i] = 1.7e-4 * pow(fr[i] / VBI_ISO_N0, -2.4);
    }
    CHECK_REL(vbi_road_fit_gd_n0(fr, ps, 40, 2.4, 0.02, 5.0), 1.7e-4, 1e-12);
    CHECK(isnan(vbi_road_fit_gd_n0(fr, ps, 40, 2.4, 50.0, 60.0)));

    /* Errors of the estimator. */
    CHECK_INT(vbi_road_psd_estimate(z, 100, dx, SEG, freq, psd, &count, &e), VBI_EINVAL);
    CHECK_STR_CONTAINS(e.msg, "fewer than one segment");
    CHECK_INT(vbi_road_psd_estimate(z, N, 0.0, SEG, freq, psd, &count, &e), VBI_EINVAL);
    CHECK_INT(vbi_road_psd_estimate(z, N, dx, 2, freq, psd, &count, &e), VBI_EINVAL);
    CHECK_INT(vbi_road_psd_estimate(NULL, N, dx, SEG, freq, psd, &count, &e), VBI_EINVAL);
}

static void test_seeds_reproducible(void)
{
    vbi_road_params p;
    vbi_road_params_default(&p);
    vbi_road_class_gd('B', &p.gd_n0, NULL, NULL, NULL);
    p.moving_average = 0.24;
    p.seed = 0xC0FFEE;
    vbi_road *a = make_road(&p, -100.0, 61.3), *b = make_road(&p, -100.0, 61.3);
    p.seed = 0xC0FFEF;
    vbi_road *c = make_road(&p, -100.0, 61.3);
    const double *za, *zb, *zc;
    size_t na = vbi_road_samples(a, &za, NULL, NULL);
    size_t nb = vbi_road_samples(b, &zb, NULL, NULL);
    size_t nc = vbi_road_samples(c, &zc, NULL, NULL);
    CHECK(na == nb && na == nc && na > 16000);
    CHECK(memcmp(za, zb, na * sizeof *za) == 0); /* same seed: same bits */
    size_t differ = 0;
    for (size_t i = 0; i < na; i++)
        differ += za[i] != zc[i];
    CHECK(differ == na); /* a neighbouring seed: a different road everywhere */

    /* Same bits from several threads at once: the transform shares
     * nothing between calls. */
    enum { T = 8 };
    vbi_road *par[T];
    p.seed = 0xC0FFEE;
#pragma omp parallel for num_threads(4)
    for (int i = 0; i < T; i++) {
        vbi_road_params q = p;
        q.seed = (i % 2) ? 0xC0FFEF : 0xC0FFEE;
        par[i] = NULL;
        vbi_road_create(&q, -100.0, 61.3, &par[i], NULL);
    }
    for (int i = 0; i < T; i++) {
        const double *zi;
        size_t ni = vbi_road_samples(par[i], &zi, NULL, NULL);
        CHECK(ni == na && memcmp(zi, (i % 2) ? zc : za, na * sizeof *za) == 0);
        vbi_road_destroy(par[i]);
    }
    vbi_road_destroy(a);
    vbi_road_destroy(b);
    vbi_road_destroy(c);
}

/* ---- moving average ----------------------------------------------------- */

/* Grid response of the moving average of the linear interpolant, for any a:
 * zf = sum_j z_j g(x_i - x_j), g = (box of length a)/a convolved with the
 * hat of half-width dx; by Poisson summation sum_m g(m dx) e^{-2 pi i n m dx}
 * = (1/dx) sum_q g^(n + q/dx), g^(nu) = H(nu) dx sinc^2(pi nu dx), so
 *   H_grid(n) = sum_q H(n + q/dx) sin^2(pi n dx) / (pi (n dx + q))^2.
 * Terms fall off like 1/q^3: |q| <= 20000 leaves a tail below 1e-13. */
static double ma_grid_response(double n, double a, double dx)
{
    double s = 0;
    const double s2 = sin(M_PI * n * dx) * sin(M_PI * n * dx);
    for (int q = -20000; q <= 20000; q++) {
        const double nu = n + q / dx;
        const double H = sin(M_PI * nu * a) / (M_PI * nu * a);
        const double d = M_PI * (n * dx + q);
        s += H * s2 / (d * d);
    }
    return s;
}

static void test_moving_average_transfer(void)
{
    /* A pure cosine on the grid comes out as H_grid(n) times itself. */
    enum { N = 3000 };
    static double z[N], work[N], out[N];
    struct { double a, dx, n; } c[] = {
        {0.24, 0.01, 3.71},     /* a/dx = 24, even: closed form below */
        {0.287, 0.0125, 2.93},  /* a/dx = 22.96: fractional end cells */
        {0.31, 0.02, 11.3},     /* a/dx = 15.5, past the first zero of H */
    };
    for (size_t t = 0; t < sizeof c / sizeof c[0]; t++) {
        const double a = c[t].a, dx = c[t].dx, n = c[t].n, A = 4.3e-3, ph = 0.37;
        for (int j = 0; j < N; j++)
            z[j] = A * cos(2 * M_PI * n * j * dx + ph);
        const size_t r = vbi_road_ma_reach(a, dx);
        CHECK_INT(r, (size_t)ceil(a / (2 * dx)));
        vbi_road_ma_apply(z, N, dx, a, work, out);
        const double Hc = sin(M_PI * n * a) / (M_PI * n * a);
        const double Hg = ma_grid_response(n, a, dx);
        double maxerr = 0;
        for (size_t m = 0; m + 2 * r < N; m++)
            maxerr = fmax(maxerr, fabs(out[m] - Hg * z[m + r]));
        /* Round-off of the running integral (values ~A, sums of ~N terms):
         * 1e-12 A is a generous round-off bound (measured 3e-14 A); the
         * discrete-window effect H_grid - H being checked is ~5e-3 H. */
        CHECK(maxerr <= 1e-12 * A);
        if (t == 0) {
            /* Even a/dx: the trapezoid rule of the continuous average,
             * H_grid = H (pi n dx)/tan(pi n dx), to the same round-off. */
            const double u = M_PI * n * dx;
            CHECK_NEAR(Hg, Hc * u / tan(u), 1e-13);
        }
        /* And the discrete window is within its leading term (pi n dx)^2/3
         * of the continuous H (to 30 % of that term: higher orders and the
         * fractional end cells). */
        const double u = M_PI * n * dx;
        CHECK(fabs(Hg - Hc) <= 1.3 * fabs(Hc) * u * u / 3.0 + 1e-15);
    }
}

static void test_moving_average_through_create(void)
{
    /* A measured cosine given as a file on the grid nodes, filtered by
     * vbi_road_create, equals H_grid times the cosine at the nodes. */
    enum { M = 3501 };
    static double fx[M], fz[M];
    const double dx = 0.01, n = 1.87, A = 2.9e-3, a = 0.24;
    for (int j = 0; j < M; j++) {
        fx[j] = (double)(j - 500) * dx; /* same products as the grid nodes */
        fz[j] = A * cos(2 * M_PI * n * fx[j] + 1.1);
    }
    vbi_road_params p;
    vbi_road_params_default(&p);
    p.file_x = fx;
    p.file_z = fz;
    p.file_n = M;
    p.moving_average = a;
    vbi_road *r = make_road(&p, -3.1, 27.4);
    CHECK(r != NULL);
    const double *z;
    double x0, gdx;
    size_t cnt = vbi_road_samples(r, &z, &x0, &gdx);
    CHECK(gdx == dx && x0 == -310 * dx && cnt == 3051);
    const double u = M_PI * n * dx;
    const double Hg = sin(M_PI * n * a) / (M_PI * n * a) * u / tan(u);
    double maxerr = 0;
    for (size_t i = 0; i < cnt; i++) {
        const double x = x0 + (double)i * dx;
        maxerr = fmax(maxerr, fabs(z[i] - Hg * A * cos(2 * M_PI * n * x + 1.1)));
    }
    CHECK(maxerr <= 1e-12 * A); /* round-off, as in the test above */
    vbi_road_destroy(r);

    /* A file ending exactly at the range is held at its end values for the
     * half window it lacks: a level file stays level to the last sample. */
    const double lvl[2] = {0.0123, 0.0123}, lx[2] = {-3.1, 27.4};
    p.file_x = lx;
    p.file_z = lvl;
    p.file_n = 2;
    r = make_road(&p, -3.1, 27.4);
    cnt = vbi_road_samples(r, &z, NULL, NULL);
    double dev = 0;
    for (size_t i = 0; i < cnt; i++)
        dev = fmax(dev, fabs(z[i] - 0.0123));
    CHECK(dev <= 1e-15); /* a few ulps of 0.0123 */
    vbi_road_destroy(r);

    /* The average preserves area: the trapezoid area of the filtered
     * samples is that of the unfiltered ones, h len / 2 up to the trapezoid
     * error of the sampled bump: its f'' jumps by J = 2 pi^2 h/len^2 at
     * each end, between nodes, costing <= J dx^3/12 per end, 1e-7 m^2 or
     * 9e-6 of the area; hence 1e-5. */
    vbi_road_params_default(&p);
    p.moving_average = 0.37;
    p.n_features = 1;
    p.features[0] = (vbi_road_feature){VBI_FEATURE_BUMP, 3.333, 0.917, -0.0271};
    r = make_road(&p, 0.0, 7.9);
    cnt = vbi_road_samples(r, &z, NULL, &gdx);
    double area = 0;
    for (size_t i = 0; i + 1 < cnt; i++)
        area += 0.5 * gdx * (z[i] + z[i + 1]);
    CHECK_REL(area, 0.5 * -0.0271 * 0.917, 1e-5);
    vbi_road_destroy(r);
}

/* vbi_road_create builds the profile in two arrays (the spectrum's array
 * reused for the grid samples, the transform's output for the filtered
 * profile) and the filter sums a block of outputs at a time. Against the
 * pieces composed the plain way -- vbi_road_lines, the spectrum packed for
 * vbi_road_c2r, the periodic samples copied out, the moving average summed
 * output by output with the filter's own weights (its impulse response) --
 * the profile must be the same bits: the same operations on the same
 * numbers in the same order, so no tolerance. Cases: the seed case's road
 * (n_fft = 16384, a 0.24 m patch), a range wholly right of the abutment
 * whose period is set by the band's lower end (n_fft = 5000 > n = 2931)
 * with a patch of 18.5 samples, and a band up to the Nyquist frequency (its
 * line carried, n_fft = 20160 = 2^6 3^2 5 7). */
static void test_create_equals_pieces(void)
{
    struct { double x0, x1, dx, a, n2; char cls; uint64_t seed; } c[] = {
        {-106.51, 56.51, 0.01, 0.24, 10.0, 'B', 1},
        {3.3, 61.9, 0.02, 0.37, 12.0, 'D', 0x5eed},
        {-50.0, 150.0, 0.01, 0.1, 50.0, 'C', 7},
    };
    for (size_t t = 0; t < sizeof c / sizeof c[0]; t++) {
        vbi_road_params p;
        vbi_road_params_default(&p);
        vbi_road_class_gd(c[t].cls, &p.gd_n0, NULL, NULL, NULL);
        p.spacing = c[t].dx;
        p.moving_average = c[t].a;
        p.band[1] = c[t].n2;
        p.seed = c[t].seed;
        vbi_road *r = make_road(&p, c[t].x0, c[t].x1);
        CHECK(r != NULL);
        if (!r)
            continue;
        const double *z;
        const size_t n = vbi_road_samples(r, &z, NULL, NULL);

        /* the grid of road.c's head comment */
        const double dx = c[t].dx;
        const long long j_lo = (long long)floor(c[t].x0 / dx + 1e-9);
        const long long j_hi = (long long)ceil(c[t].x1 / dx - 1e-9);
        const size_t reach = vbi_road_ma_reach(c[t].a, dx), nn = (size_t)(j_hi - j_lo + 1);
        const size_t n_ext = nn + 2 * reach, nf = vbi_road_fft_length(n_ext, dx, p.band[0]);
        CHECK(n == nn && nf > 0);
        const size_t h = nf / 2;
        double *amp = malloc((h + 1) * sizeof *amp), *ph = malloc((h + 1) * sizeof *ph);
        double(*Y)[2] = malloc((h + 1) * sizeof *Y);
        double *sy = malloc(nf * sizeof *sy), *ext = malloc(n_ext * sizeof *ext);
        double *imp = calloc(2 * reach + 1, sizeof *imp), *w = malloc((reach + 1) * sizeof *w);
        double *wk = malloc((reach + 1) * sizeof *wk);
        vbi_road_lines(nf, dx, p.gd_n0, p.waviness, p.band, p.seed, amp, ph);
        Y[0][0] = Y[0][1] = 0.0;
        for (size_t k = 1; k < h; k++) {
            Y[k][0] = amp[k] != 0.0 ? 0.5 * amp[k] * cos(ph[k]) : 0.0;
            Y[k][1] = amp[k] != 0.0 ? 0.5 * amp[k] * sin(ph[k]) : 0.0;
        }
        Y[h][0] = amp[h] * cos(ph[h]);
        Y[h][1] = 0.0;
        CHECK_INT(vbi_road_c2r(nf, Y, sy), 0);
        const long long j_ext = j_lo - (long long)reach;
        for (size_t i = 0; i < n_ext; i++) {
            const long long j = (j_ext + (long long)i) % (long long)nf;
            ext[i] = sy[j < 0 ? j + (long long)nf : j];
        }
        /* the weights: the response to a unit sample, w_j at j from it */
        imp[reach] = 1.0;
        vbi_road_ma_apply(imp, 2 * reach + 1, dx, c[t].a, wk, &w[0]);
        for (size_t j = 1; j <= reach; j++) {
            double one[1];
            memset(imp, 0, (2 * reach + 1) * sizeof *imp);
            imp[reach + j] = 1.0;
            vbi_road_ma_apply(imp, 2 * reach + 1, dx, c[t].a, wk, one);
            w[j] = one[0];
        }
        size_t differ = 0;
        for (size_t m = 0; m < n; m++) {
            const size_t i = m + reach;
            double s = w[0] * ext[i];
            for (size_t j = 1; j <= reach; j++)
                s += w[j] * (ext[i - j] + ext[i + j]);
            differ += memcmp(&s, &z[m], sizeof s) != 0;
        }
        CHECK_INT((long long)differ, 0);
        if (differ)
            fprintf(stderr, "  case %zu: %zu of %zu samples differ\n", t, differ, n);
        free(amp);
        free(ph);
        free(Y);
        free(sy);
        free(ext);
        free(imp);
        free(w);
        free(wk);
        vbi_road_destroy(r);
    }
}

/* ---- features, evaluation, files ---------------------------------------- */

static void test_features_analytic(void)
{
    vbi_road_params p;
    vbi_road_params_default(&p);
    p.n_features = 3;
    p.features[0] = (vbi_road_feature){VBI_FEATURE_BUMP, 10.17, 1.13, 0.047};
    p.features[1] = (vbi_road_feature){VBI_FEATURE_RAMP, 8.33, 4.17, 0.0113};
    p.features[2] = (vbi_road_feature){VBI_FEATURE_STEP, 14.9, 0.0, -0.0191};
    vbi_road *r = make_road(&p, -2.5, 21.7);
    double z, s;
    /* No roughness, file or filter: exact formulas of the header, to the
     * round-off of evaluating them (1e-15 m). */
    CHECK_INT(vbi_road_eval(r, 10.17 + 0.3, &z, &s), VBI_OK);
    CHECK_NEAR(z, 0.5 * 0.047 * (1 - cos(2 * M_PI * 0.3 / 1.13)) + 0.0113 * (10.47 - 8.33) / 4.17,
               1e-15);
    CHECK_NEAR(s, 0.047 * M_PI / 1.13 * sin(2 * M_PI * 0.3 / 1.13) + 0.0113 / 4.17, 1e-15);
    CHECK_INT(vbi_road_eval(r, 13.0, &z, &s), VBI_OK);
    CHECK_NEAR(z, 0.0113, 1e-15);
    CHECK_NEAR(s, 0.0, 1e-15);
    CHECK_INT(vbi_road_eval(r, 14.9, &z, &s), VBI_OK);
    CHECK_NEAR(z, 0.0113 - 0.0191, 1e-15);
    CHECK_INT(vbi_road_eval(r, nextafter(14.9, 0), &z, NULL), VBI_OK);
    CHECK_NEAR(z, 0.0113, 1e-15);
    CHECK_INT(vbi_road_eval(r, -2.5, &z, &s), VBI_OK);
    CHECK(z == 0.0 && s == 0.0);
    CHECK_INT(vbi_road_eval(r, 21.7, &z, &s), VBI_OK);
    /* never extrapolates */
    CHECK_INT(vbi_road_eval(r, -2.5000001, &z, &s), VBI_EINVAL);
    CHECK_INT(vbi_road_eval(r, 21.71, &z, &s), VBI_EINVAL);
    CHECK_INT(vbi_road_eval(r, NAN, &z, &s), VBI_EINVAL);
    double a, b;
    vbi_road_range(r, &a, &b);
    CHECK(a == -2.5 && b == 21.7);
    /* the samples are the features on the grid */
    const double *zs;
    double x0, dx;
    size_t n = vbi_road_samples(r, &zs, &x0, &dx);
    CHECK(n == 2421 && x0 == -250 * 0.01 && dx == 0.01);
    vbi_road_eval(r, x0 + 1250 * dx, &z, NULL);
    CHECK_NEAR(zs[1250], z, 1e-15);
    vbi_road_destroy(r);
}

static void test_sampled_eval(void)
{
    /* With a file the profile is sampled: nodes hold the samples, values in
     * between are linear, the slope is that of the cell. */
    const double fx[4] = {-1.0, 2.0, 3.5, 9.0}, fz[4] = {0.01, -0.02, 0.005, 0.0};
    vbi_road_params p;
    vbi_road_params_default(&p);
    p.spacing = 0.025;
    p.file_x = fx;
    p.file_z = fz;
    p.file_n = 4;
    p.n_features = 1;
    p.features[0] = (vbi_road_feature){VBI_FEATURE_RAMP, 4.0, 1.0, 0.03};
    vbi_road *r = make_road(&p, -0.7, 8.4);
    const double *zs;
    double x0, dx, z, s;
    size_t n = vbi_road_samples(r, &zs, &x0, &dx);
    CHECK(n >= 2 && x0 <= -0.7 && x0 + (double)(n - 1) * dx >= 8.4);
    /* node value = file + feature there; 1e-15 m: round-off of a few
     * operations on numbers ~0.03 */
    CHECK_INT(vbi_road_eval(r, x0 + 100 * dx, &z, &s), VBI_OK);
    CHECK_NEAR(z, zs[100], 1e-15);
    const double xm = x0 + 230.4 * dx;
    CHECK_INT(vbi_road_eval(r, xm, &z, &s), VBI_OK);
    CHECK_NEAR(z, zs[230] + 0.4 * (zs[231] - zs[230]), 1e-15);
    CHECK_NEAR(s, (zs[231] - zs[230]) / dx, 1e-12); /* 1e-15 m / 0.025 m */
    /* piecewise-linear file + ramp sampled on the grid: at x = 2.0 + 0.025 k
     * both are linear across the cell, so the interpolant is exact there */
    CHECK_INT(vbi_road_eval(r, 1.01, &z, NULL), VBI_OK);
    CHECK_NEAR(z, 0.01 + (1.01 + 1.0) / 3.0 * (-0.03), 1e-15);
    CHECK_INT(vbi_road_eval(r, 8.4, &z, NULL), VBI_OK);
    CHECK_INT(vbi_road_eval(r, 8.41, &z, NULL), VBI_EINVAL);
    vbi_road_destroy(r);
}

/* ---- input errors ------------------------------------------------------- */

static void expect_einval(const vbi_road_params *p, double x0, double x1, const char *key,
                          const char *also)
{
    vbi_road *r = (vbi_road *)&r; /* any non-NULL: create must reset it */
    vbi_error e;
    vbi_error_clear(&e);
    vbi_status st = vbi_road_create(p, x0, x1, &r, &e);
    CHECK_INT(st, VBI_EINVAL);
    CHECK(r == NULL);
    CHECK_INT(e.code, VBI_EINVAL);
    CHECK_STR_CONTAINS(e.msg, key);
    if (also)
        CHECK_STR_CONTAINS(e.msg, also);
    CHECK(strchr(e.msg, '\n') == NULL); /* one line */
    if (st != VBI_EINVAL)
        vbi_road_destroy(r);
}

static void test_bad_inputs(void)
{
    vbi_road_params base, p;
    vbi_road_params_default(&base);
    vbi_road_class_gd('B', &base.gd_n0, NULL, NULL, NULL);

    p = base; /* inverted band */
    p.band[0] = 7.5, p.band[1] = 0.35;
    expect_einval(&p, 0, 50, "road.band", "upper limit 0.35 cycles/m must be above");
    p = base; /* non-positive band */
    p.band[0] = 0.0;
    expect_einval(&p, 0, 50, "road.band", "lower limit must be a positive");
    p.band[0] = -0.01;
    expect_einval(&p, 0, 50, "road.band", "(got -0.01)");
    p = base; /* above Nyquist: the message of the brief, word for word */
    p.spacing = 0.02, p.band[1] = 30;
    expect_einval(&p, 0, 50,
                  "road.band: upper limit 30 cycles/m is above the Nyquist frequency "
                  "25 cycles/m of a 0.02 m grid",
                  NULL);
    p = base; /* spacing */
    p.spacing = 0.0;
    expect_einval(&p, 0, 50, "road.spacing", "(got 0)");
    p.spacing = -0.01;
    expect_einval(&p, 0, 50, "road.spacing", "(got -0.01)");
    p.spacing = NAN;
    expect_einval(&p, 0, 50, "road.spacing", NULL);
    p.spacing = 1e-9; /* 5e10 samples */
    expect_einval(&p, 0, 50, "road.spacing", "samples");
    p.spacing = 0.01; /* node indices beyond 2^52 */
    expect_einval(&p, 1e14, 1e14 + 1.0, "road.spacing", "too many");
    p = base;
    p.waviness = 0.0;
    expect_einval(&p, 0, 50, "road.waviness", "(got 0)");
    p = base;
    p.gd_n0 = -6.4e-5;
    expect_einval(&p, 0, 50, "road.Gd_n0", "(got -6.4e-05)");
    p = base;
    p.moving_average = -0.24;
    expect_einval(&p, 0, 50, "road.moving_average", "(got -0.24)");
    p = base;
    p.band[0] = 1e-7; /* a period of 1e7 m */
    expect_einval(&p, 0, 50, "road.band", "synthesis period");
    p = base; /* empty range */
    expect_einval(&p, 50, 50, "road:", "range");
    expect_einval(&p, 50, -3, "road:", "range");
    /* features */
    p = base;
    p.n_features = 2;
    p.features[0] = (vbi_road_feature){VBI_FEATURE_STEP, 3.0, 0.0, 0.02};
    p.features[1] = (vbi_road_feature){VBI_FEATURE_BUMP, 10.0, 0.0, 0.05};
    expect_einval(&p, 0, 50, "road.features.1.length", "bump");
    p.features[1] = (vbi_road_feature){VBI_FEATURE_RAMP, 10.0, -4.17, 0.01};
    expect_einval(&p, 0, 50, "road.features.1.length", "ramp");
    p.features[1] = (vbi_road_feature){(vbi_road_feature_type)7, 10.0, 1.0, 0.01};
    expect_einval(&p, 0, 50, "road.features.1.type", NULL);
    p.features[1] = (vbi_road_feature){VBI_FEATURE_BUMP, NAN, 1.0, 0.01};
    expect_einval(&p, 0, 50, "road.features.1.x", NULL);
    p.n_features = VBI_ROAD_MAX_FEATURES + 1;
    expect_einval(&p, 0, 50, "road.features", "at most");
    /* file */
    const double fx[5] = {-20.0, 0.0, 12.5, 30.0, 49.5};
    const double fz[5] = {0.0, 0.001, -0.002, 0.0005, 0.0};
    vbi_road_params_default(&p);
    p.file_x = fx, p.file_z = fz, p.file_n = 5;
    expect_einval(&p, -100.0, 49.5, "road.file", "needed from x = -100 m");
    expect_einval(&p, -10.0, 55.5, "road.file", "needed up to x = 55.5 m");
    const double fbad[5] = {-20.0, 0.0, 0.0, 30.0, 49.5};
    p.file_x = fbad;
    expect_einval(&p, -10.0, 40.0, "road.file", "increase strictly");
    p.file_x = fx, p.file_n = 1;
    expect_einval(&p, -10.0, 40.0, "road.file", "at least 2");
    p.file_n = 5, p.file_z = NULL;
    expect_einval(&p, -10.0, 40.0, "road.file", NULL);
    /* NULL arguments */
    vbi_error e;
    CHECK_INT(vbi_road_create(&base, 0, 50, NULL, &e), VBI_EINVAL);
    vbi_road *r = NULL;
    CHECK_INT(vbi_road_create(NULL, 0, 50, &r, &e), VBI_EINVAL);
    CHECK(r == NULL);
    vbi_road_destroy(NULL); /* allowed */

    /* What is not an error: a smooth road on a coarse grid is not checked
     * against the (unused) default band. */
    vbi_road_params_default(&p);
    p.spacing = 0.2;
    r = make_road(&p, 0, 50);
    CHECK(r != NULL);
    vbi_road_destroy(r);
}

/* ---- allocation failures ------------------------------------------------ */

static void test_alloc_failures(void)
{
    static double fx[201], fz[201];
    for (int i = 0; i < 201; i++) {
        fx[i] = -30.0 + 0.5 * i;
        fz[i] = 1e-3 * sin(0.37 * i);
    }
    vbi_road_params p;
    vbi_road_params_default(&p);
    vbi_road_class_gd('C', &p.gd_n0, NULL, NULL, NULL);
    p.moving_average = 0.24;
    p.file_x = fx, p.file_z = fz, p.file_n = 201;
    p.n_features = 1;
    p.features[0] = (vbi_road_feature){VBI_FEATURE_BUMP, 10.0, 1.0, 0.05};

    vbi_alloc_fail_after(-1);
    vbi_road *r = make_road(&p, -25.0, 61.3);
    const long n = vbi_alloc_fail_after(-1);
    /* at least the road, its two sample arrays and the filter's weights
     * (FFTW's own memory is not counted): the sweep below covers each */
    CHECK(r != NULL && n >= 4);
    const double *z0;
    size_t n0 = vbi_road_samples(r, &z0, NULL, NULL);
    for (long k = 0; k <= n; k++) {
        vbi_road *q = (vbi_road *)&q;
        vbi_error e;
        vbi_alloc_fail_after(k);
        vbi_status st = vbi_road_create(&p, -25.0, 61.3, &q, &e);
        vbi_alloc_fail_after(-1);
        if (k < n) {
            CHECK_INT(st, VBI_ENOMEM);
            CHECK(q == NULL);
            CHECK_STR_CONTAINS(e.msg, "memory");
        } else {
            /* enough allocations: the same road as before */
            const double *zq;
            CHECK_INT(st, VBI_OK);
            CHECK(vbi_road_samples(q, &zq, NULL, NULL) == n0 &&
                  memcmp(zq, z0, n0 * sizeof *z0) == 0);
            vbi_road_destroy(q);
        }
    }
    vbi_road_destroy(r);

    /* and the PSD estimator */
    static double z[2048], fr[257], ps[257];
    for (int i = 0; i < 2048; i++)
        z[i] = sin(0.1 * i);
    size_t count;
    vbi_alloc_fail_after(-1);
    CHECK_INT(vbi_road_psd_estimate(z, 2048, 0.01, 512, fr, ps, &count, NULL), VBI_OK);
    const long m = vbi_alloc_fail_after(-1);
    for (long k = 0; k < m; k++) {
        vbi_alloc_fail_after(k);
        vbi_status st = vbi_road_psd_estimate(z, 2048, 0.01, 512, fr, ps, &count, NULL);
        vbi_alloc_fail_after(-1);
        CHECK_INT(st, VBI_ENOMEM);
        CHECK_INT(count, 0);
    }
}

static void test_fft_length(void)
{
    /* Even 7-smooth, >= the grid, >= 1/(n1 dx); the seed case at 1 cm. */
    CHECK_INT(vbi_road_fft_length(16132, 0.01, 0.01), 16200); /* 2^3 3^4 5^2 */
    CHECK_INT(vbi_road_fft_length(6561, 0.01, 0.01), 10000);  /* 1/n1 = 100 m */
    CHECK_INT(vbi_road_fft_length(10, 0.5, 0.9), 16);
    CHECK_INT(vbi_road_fft_length(16132, 0.01, 1e-9), 0); /* too long */
    for (size_t n = 1000; n < 200000; n = n * 13 / 10) {
        size_t m = vbi_road_fft_length(n, 0.01, 0.01);
        /* the next even 7-smooth number is at most 2.04 % above n for
         * n >= 10^4 (exhaustive search to 2e6: 58801 -> 60000) */
        CHECK(m >= n && m >= 10000 && m % 2 == 0 && (double)m <= 1.0205 * fmax(n, 10000));
    }
}

int main(void)
{
    RUN(test_class_gd);
    RUN(test_variance_theory);
    RUN(test_seed_for);
    RUN(test_class_gd_random);
    RUN(test_fft_length);
    RUN(test_lines_exact_energy);
    RUN(test_fft_equals_direct_sum);
    RUN(test_c2r_against_direct_sum);
    RUN(test_wisdom_table_is_the_search);
    RUN(test_variance_full_period);
    RUN(test_variance_window_statistical);
    RUN(test_psd_slope);
    RUN(test_psd_scaling);
    RUN(test_seeds_reproducible);
    RUN(test_moving_average_transfer);
    RUN(test_moving_average_through_create);
    RUN(test_create_equals_pieces);
    RUN(test_features_analytic);
    RUN(test_sampled_eval);
    RUN(test_bad_inputs);
    RUN(test_alloc_failures);
    return harness_finish();
}
