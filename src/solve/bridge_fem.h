/* Internal to src/solve: the fem bridge's banded kernels, declared for
 * their tests (tests/test_fem_band.c). */
#ifndef VBI_SOLVE_BRIDGE_FEM_H
#define VBI_SOLVE_BRIDGE_FEM_H

/* b <- (U^T U)^{-1} b for the banded Cholesky factor U of a symmetric
 * positive definite matrix of order n (upper, kd superdiagonals, LAPACK
 * band storage with leading dimension kd + 1, as dpbtrf leaves it): the
 * order of operations of LAPACK's dpbtrs with one right-hand side
 * (bridge_fem.c). */
void solve_fem_band_solve(int n, int kd, const double *U, double *b);

/* The same for each of b[0..nrhs) (distinct vectors of length n), in one
 * pass at kd = 3: each with solve_fem_band_solve's bits. */
void solve_fem_band_solve_many(int n, int kd, const double *U, int nrhs, double *const *b);

/* out = A x + B z for symmetric A and B of order n in the same upper band
 * storage (kd superdiagonals), with the bits of vbi_band_symv(A, x),
 * vbi_band_symv(B, z) and their sum; at kd = 3, D (NULL or what
 * solve_fem_band_diagonals made of A and B) gives the same bits faster. */
void solve_fem_band_symv2(int n, int kd, const double *A, const double *x, const double *B,
                          const double *z, const double *D, double *out);

/* D (14 n doubles) <- the 7 diagonals of A then of B (kd = 3), each row's
 * terms in the order vbi_band_symv adds them (the column above the
 * diagonal, the diagonal, the row right of it), zero outside the matrix. */
void solve_fem_band_diagonals(int n, const double *A, const double *B, double *D);

#endif
