/* The fem bridge's banded kernels (src/solve/bridge_fem.c): the Cholesky
 * solve against LAPACK's dpbtrs and its residual, the solve of a right-hand
 * side that starts at a later DOF, the written-out kd = 3 paths against the
 * general ones, and A x + B z (band and diagonal storage) against the
 * column sweep it replaced. Random symmetric band matrices from a fixed
 * seed. */
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/rng.h"
#include "harness.h"
#include "solve/bridge_fem.h"
#include "vbi/beam.h"

#define BANDIJ(ab, kd, i, j) \
    ((ab)[(size_t)((kd) + (i) - (j)) + (size_t)(j) * (size_t)((kd) + 1)])

/* A symmetric band matrix of order n, kd superdiagonals (upper storage):
 * entries uniform in [-1, 1), the diagonal 2 kd + 1 + [0, 1), so strictly
 * diagonally dominant (positive definite, condition number below 4 kd + 2). */
static double *random_band(vbi_rng *r, int n, int kd)
{
    double *ab = calloc((size_t)(kd + 1) * (size_t)n, sizeof(double));
    for (int j = 0; j < n; j++)
        for (int i = j > kd ? j - kd : 0; i <= j; i++)
            BANDIJ(ab, kd, i, j) =
                i == j ? 2 * kd + 1 + vbi_rng_uniform(r) : 2 * vbi_rng_uniform(r) - 1;
    return ab;
}

static double max_abs(int n, const double *x)
{
    double m = 0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(x[i]));
    return m;
}

/* The same matrix with one more superdiagonal, of zeros. */
static double *widen(const double *ab, int n, int kd)
{
    double *w = calloc((size_t)(kd + 2) * (size_t)n, sizeof(double));
    for (int j = 0; j < n; j++)
        for (int i = j > kd ? j - kd : 0; i <= j; i++)
            BANDIJ(w, kd + 1, i, j) = BANDIJ(ab, kd, i, j);
    return w;
}

static void test_band_solve(void)
{
    static const int sizes[] = {1, 2, 3, 4, 5, 6, 7, 11, 64, 203};
    static const int kds[] = {1, 2, 3, 5};
    vbi_rng r;
    vbi_rng_seed(&r, 20261217);
    for (size_t a = 0; a < sizeof kds / sizeof *kds; a++)
        for (size_t q = 0; q < sizeof sizes / sizeof *sizes; q++) {
            const int kd = kds[a], n = sizes[q];
            double *A = random_band(&r, n, kd);
            double *U = malloc(sizeof(double) * (size_t)(kd + 1) * (size_t)n);
            memcpy(U, A, sizeof(double) * (size_t)(kd + 1) * (size_t)n);
            CHECK_INT(LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', n, kd, U, kd + 1), 0);
            double *b = malloc(sizeof(double) * (size_t)n), *x = malloc(sizeof(double) * (size_t)n),
                   *ref = malloc(sizeof(double) * (size_t)n), *Ax = malloc(sizeof(double) * (size_t)n);
            for (int i = 0; i < n; i++)
                b[i] = 2 * vbi_rng_uniform(&r) - 0.7;
            memcpy(x, b, sizeof(double) * (size_t)n);
            memcpy(ref, b, sizeof(double) * (size_t)n);
            solve_fem_band_solve(n, kd, U, 0, x);
            LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', n, kd, 1, U, kd + 1, ref, n);
            /* Both are backward stable substitutions with the same factor:
             * each within ~3 (kd + 1) eps cond(A) |x| of the exact solution,
             * cond(A) < 4 kd + 2 < 22, so they agree to 3 * 6 * 22 * 2 eps ~
             * 1.8e-13 at kd = 5; OpenBLAS's Haswell, Zen and Sandybridge
             * kernels give the same bits, its Prescott kernel sums the dot
             * products in another order. */
            double dmax = 0;
            for (int i = 0; i < n; i++)
                dmax = fmax(dmax, fabs(x[i] - ref[i]));
            CHECK(dmax <= 2e-13 * max_abs(n, ref));
            /* residual: |A x - b| <= 2 (kd + 1) eps ||A|| ||x|| for a
             * backward stable solve; a factor 4 of slack on the constant */
            vbi_band_symv(n, kd, A, x, Ax);
            double anorm = 0, res = 0;
            for (int i = 0; i < n; i++) {
                double row = 0;
                for (int j = i > kd ? i - kd : 0; j <= i + kd && j < n; j++)
                    row += fabs(j >= i ? BANDIJ(A, kd, i, j) : BANDIJ(A, kd, j, i));
                anorm = fmax(anorm, row);
                res = fmax(res, fabs(Ax[i] - b[i]));
            }
            CHECK(res <= 8.0 * (kd + 1) * DBL_EPSILON * anorm * max_abs(n, x));
            /* a right-hand side zero before `first`: the solve that starts
             * there gives the bits of the whole solve */
            const int first = n / 3;
            for (int i = 0; i < first; i++)
                b[i] = 0;
            memcpy(x, b, sizeof(double) * (size_t)n);
            memcpy(ref, b, sizeof(double) * (size_t)n);
            solve_fem_band_solve(n, kd, U, first, x);
            solve_fem_band_solve(n, kd, U, 0, ref);
            CHECK(memcmp(x, ref, sizeof(double) * (size_t)n) == 0);
            /* the factor with a zero superdiagonal more takes the general
             * path; every extra term is an exact zero, so kd = 3's written-out
             * path must give the same bits */
            double *W = widen(U, n, kd);
            memcpy(ref, b, sizeof(double) * (size_t)n);
            solve_fem_band_solve(n, kd + 1, W, first, ref);
            CHECK(memcmp(x, ref, sizeof(double) * (size_t)n) == 0);
            free(W);
            free(A);
            free(U);
            free(b);
            free(x);
            free(ref);
            free(Ax);
        }
}

/* The column sweep that solve_fem_band_symv2 replaced (bridge_fem.c before
 * issue 17's fem helper): out[j] from the diagonal up, its entries added
 * into the rows above. */
static void symv2_columns(int n, int kd, const double *A, const double *x, const double *B,
                          const double *z, double *out)
{
    for (int j = 0; j < n; j++) {
        const int i0 = j - kd > 0 ? j - kd : 0;
        double acc = BANDIJ(A, kd, j, j) * x[j] + BANDIJ(B, kd, j, j) * z[j];
        for (int i = i0; i < j; i++) {
            const double a = BANDIJ(A, kd, i, j), b = BANDIJ(B, kd, i, j);
            out[i] += a * x[j] + b * z[j];
            acc += a * x[i] + b * z[i];
        }
        out[j] = acc;
    }
}

static void test_band_symv2(void)
{
    static const int sizes[] = {1, 2, 3, 4, 6, 7, 8, 13, 200};
    static const int kds[] = {1, 3, 4};
    vbi_rng r;
    vbi_rng_seed(&r, 31415926);
    for (size_t a = 0; a < sizeof kds / sizeof *kds; a++)
        for (size_t q = 0; q < sizeof sizes / sizeof *sizes; q++) {
            const int kd = kds[a], n = sizes[q];
            double *A = random_band(&r, n, kd), *B = random_band(&r, n, kd);
            double *x = malloc(sizeof(double) * (size_t)n), *z = malloc(sizeof(double) * (size_t)n),
                   *out = malloc(sizeof(double) * (size_t)n),
                   *ref = malloc(sizeof(double) * (size_t)n);
            for (int i = 0; i < n; i++) {
                x[i] = 3.7 * vbi_rng_uniform(&r) - 1.2;
                z[i] = 1e-3 * (vbi_rng_uniform(&r) - 0.4);
            }
            solve_fem_band_symv2(n, kd, A, x, B, z, NULL, out);
            symv2_columns(n, kd, A, x, B, z, ref);
            /* the same terms in the same order per row: the same bits */
            CHECK(memcmp(out, ref, sizeof(double) * (size_t)n) == 0);
            if (kd == 3) {
                /* the written-out rows against the general ones */
                double *Aw = widen(A, n, kd), *Bw = widen(B, n, kd);
                solve_fem_band_symv2(n, kd + 1, Aw, x, Bw, z, NULL, ref);
                CHECK(memcmp(out, ref, sizeof(double) * (size_t)n) == 0);
                /* and from the diagonals, in simd lanes */
                double *D = malloc(sizeof(double) * 14 * (size_t)n);
                solve_fem_band_diagonals(n, A, B, D);
                solve_fem_band_symv2(n, kd, A, x, B, z, D, ref);
                CHECK(memcmp(out, ref, sizeof(double) * (size_t)n) == 0);
                free(D);
                free(Aw);
                free(Bw);
            }
            free(A);
            free(B);
            free(x);
            free(z);
            free(out);
            free(ref);
        }
}

int main(void)
{
    RUN(test_band_solve);
    RUN(test_band_symv2);
    return harness_finish();
}
