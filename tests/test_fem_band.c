/* The fem bridge's banded kernels (src/solve/bridge_fem.c): the Cholesky
 * solve against LAPACK's dpbtrs (bitwise where the BLAS adds dot products
 * in index order) and its residual, several right-hand sides in one pass
 * against each alone, the written-out kd = 3 paths against the general
 * ones, and A x + B z (band and diagonal storage) against the two
 * vbi_band_symv calls and their sum it replaced. Random symmetric band
 * matrices from a fixed seed. */
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "blas_order.h"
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
    const int in_order = blas_dot_in_order();
    if (!in_order)
        fprintf(stderr, "test_band_solve: this BLAS adds dot products out of index order: "
                        "against dpbtrs to round-off only\n");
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
            solve_fem_band_solve(n, kd, U, x);
            LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', n, kd, 1, U, kd + 1, ref, n);
            /* dpbtrs's order of operations: its bits where its dot
             * products add in index order (blas_order.h) */
            if (in_order)
                CHECK(memcmp(x, ref, sizeof(double) * (size_t)n) == 0);
            /* Both are backward stable substitutions with the same factor:
             * each within ~3 (kd + 1) eps cond(A) |x| of the exact solution,
             * cond(A) < 4 kd + 2 < 22, so they agree to 3 * 6 * 22 * 2 eps ~
             * 1.8e-13 at kd = 5 whatever the BLAS's order. */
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
            /* the factor with a zero superdiagonal more takes the general
             * path; every extra term is an exact zero, so kd = 3's written-out
             * path must give the same bits */
            double *W = widen(U, n, kd);
            memcpy(ref, b, sizeof(double) * (size_t)n);
            solve_fem_band_solve(n, kd + 1, W, ref);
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

/* Up to 9 right-hand sides in one call (lanes of 4, the last group
 * short), some zero before a later DOF as a contact's are: each must have
 * the bits of its own solve. */
static void test_band_solve_many(void)
{
    static const int sizes[] = {1, 3, 4, 5, 8, 37, 200};
    static const int kds[] = {2, 3, 4};
    enum { MAXR = 9 };
    vbi_rng r;
    vbi_rng_seed(&r, 27182818);
    for (size_t a = 0; a < sizeof kds / sizeof *kds; a++)
        for (size_t q = 0; q < sizeof sizes / sizeof *sizes; q++)
            for (int nrhs = 1; nrhs <= MAXR; nrhs++) {
                const int kd = kds[a], n = sizes[q];
                double *U = random_band(&r, n, kd);
                CHECK_INT(LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', n, kd, U, kd + 1), 0);
                double *many = malloc(sizeof(double) * (size_t)n * MAXR),
                       *one = malloc(sizeof(double) * (size_t)n * MAXR);
                double *lane[MAXR];
                for (int l = 0; l < nrhs; l++) {
                    const int first = l % 2 ? (int)(vbi_rng_uniform(&r) * n) : 0;
                    for (int i = 0; i < n; i++)
                        many[(size_t)l * n + i] = i < first ? 0 : 3 * vbi_rng_uniform(&r) - 1.1;
                    lane[l] = many + (size_t)l * n;
                }
                memcpy(one, many, sizeof(double) * (size_t)n * (size_t)nrhs);
                solve_fem_band_solve_many(n, kd, U, nrhs, lane);
                for (int l = 0; l < nrhs; l++)
                    solve_fem_band_solve(n, kd, U, one + (size_t)l * n);
                CHECK(memcmp(many, one, sizeof(double) * (size_t)n * (size_t)nrhs) == 0);
                free(U);
                free(many);
                free(one);
            }
}

/* fem_history's A x + B z as written when issue 17 began: two
 * vbi_band_symv calls and their sum. */
static void symv2_reference(int n, int kd, const double *A, const double *x, const double *B,
                            const double *z, double *out)
{
    double *w = malloc(sizeof(double) * (size_t)n);
    vbi_band_symv(n, kd, A, x, out);
    vbi_band_symv(n, kd, B, z, w);
    for (int i = 0; i < n; i++)
        out[i] += w[i];
    free(w);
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
            symv2_reference(n, kd, A, x, B, z, ref);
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
    RUN(test_band_solve_many);
    RUN(test_band_symv2);
    return harness_finish();
}
