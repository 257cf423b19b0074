/* The fem bridge representation: every free FE DOF, banded operators, cost
 * per step O(n). A0_bb = K + a1 C + a0 M (Rayleigh C = alpha M + beta K) is
 * factored once (dpbtrf) and applied with banded solves. */
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "common/alloc.h"
#include "solve/bridge_fem.h"
#include "solve/sim_internal.h"

/* Banded forward and back substitution with the Cholesky factor, U^T y = b
 * then U x = y (Golub & Van Loan 2013, Alg. 4.3.2 and 4.3.3, for the upper
 * factor of Alg. 4.3.5):
 *   y_j = (b_j - sum_{i=j-kd}^{j-1} U_ij y_i) / U_jj, the sum from 0 in
 *         increasing i;
 *   x_i = y_i / U_ii, then y_k -= x_i U_ki for k = i-kd..i-1.
 * This is the order of operations of LAPACK's dpbtrs (a dot product and an
 * axpy per column of dtbsv), so the result has the bits of dpbtrs on
 * OpenBLAS's Haswell, Zen and Sandybridge kernels, whose ddot adds its
 * products in index order (its Prescott kernel adds them in two
 * interleaved partial sums, (p0 + p2) + p1 at kd = 3: a round-off apart).
 * At kd = 3 those are calls of three flops each, and a column's result went
 * through memory before the next column read it: the kd = 3 path keeps the
 * last three in registers. The divisions stay divisions (not products with
 * stored reciprocals) to keep the bits; their latency is the chain that
 * remains, so the right-hand sides of a step go through one pass side by
 * side (band_solve3_lanes): their chains are independent and overlap. */
static void band_solve_any(int n, int kd, const double *U, double *b)
{
    const size_t ld = (size_t)kd + 1;
    for (int j = 0; j < n; j++) {
        const double *u = U + (size_t)j * ld; /* u[kd + i - j] = U_ij */
        const int i0 = j > kd ? j - kd : 0;
        double dot = 0;
        for (int i = i0; i < j; i++)
            dot += u[kd + i - j] * b[i];
        b[j] = (b[j] - dot) / u[kd];
    }
    for (int i = n - 1; i >= 0; i--) {
        const double *u = U + (size_t)i * ld;
        const double x = b[i] / u[kd];
        b[i] = x;
        for (int k = i > kd ? i - kd : 0; k < i; k++)
            b[k] -= x * u[kd + k - i];
    }
}

/* For the kernels whose callers pass constants (the lane count) or call
 * them per row of a substitution: inlined whatever gcc's size heuristics
 * say, so the lanes unroll into registers and no row is a call. */
#if defined(__GNUC__)
#define FEM_INLINE static inline __attribute__((always_inline))
#else
#define FEM_INLINE static inline
#endif

/* The most right-hand sides band_solve3_lanes takes in one pass. */
#define FEM_LANES 4

/* kd = 3, n > 3: the r right-hand sides b[0..r) (r <= FEM_LANES) in one
 * pass, each lane with band_solve_any's operations in its order; r is a
 * constant where it is inlined, so the lanes unroll into registers. */
FEM_INLINE void band_solve3_lanes(int n, const double *U, int r, double *const *b)
{
    double y3[FEM_LANES] = {0}, y2[FEM_LANES] = {0}, y1[FEM_LANES] = {0}; /* {0}: for gcc's -Wmaybe-uninitialized */
    for (int j = 0; j < 3; j++) { /* the first columns have fewer than kd entries */
        const double *u = U + 4 * (size_t)j;
#pragma GCC unroll 4
        for (int l = 0; l < r; l++) {
            double dot = 0;
            for (int i = 0; i < j; i++)
                dot += u[3 + i - j] * b[l][i];
            b[l][j] = (b[l][j] - dot) / u[3];
        }
    }
#pragma GCC unroll 4
    for (int l = 0; l < r; l++) { /* y_{j-3}, y_{j-2}, y_{j-1} */
        y3[l] = b[l][0];
        y2[l] = b[l][1];
        y1[l] = b[l][2];
    }
    for (int j = 3; j < n; j++) {
        /* loaded once for the lanes (a lane's store might alias U) */
        const double u0 = U[4 * (size_t)j], u1 = U[4 * (size_t)j + 1], u2 = U[4 * (size_t)j + 2],
                     u3 = U[4 * (size_t)j + 3];
#pragma GCC unroll 4
        for (int l = 0; l < r; l++) {
            double dot = 0;
            dot += u0 * y3[l];
            dot += u1 * y2[l];
            dot += u2 * y1[l];
            const double y = (b[l][j] - dot) / u3;
            b[l][j] = y;
            y3[l] = y2[l];
            y2[l] = y1[l];
            y1[l] = y;
        }
    }
    /* c1, c2, c3: y_i, y_{i-1}, y_{i-2} with the updates of the x's above */
    double c1[FEM_LANES] = {0}, c2[FEM_LANES] = {0}, c3[FEM_LANES] = {0};
#pragma GCC unroll 4
    for (int l = 0; l < r; l++) {
        c1[l] = b[l][n - 1];
        c2[l] = b[l][n - 2];
        c3[l] = b[l][n - 3];
    }
    for (int i = n - 1; i >= 3; i--) {
        const double u0 = U[4 * (size_t)i], u1 = U[4 * (size_t)i + 1], u2 = U[4 * (size_t)i + 2],
                     u3 = U[4 * (size_t)i + 3];
#pragma GCC unroll 4
        for (int l = 0; l < r; l++) {
            const double x = c1[l] / u3;
            b[l][i] = x;
            const double c4 = b[l][i - 3] - x * u0;
            c1[l] = c2[l] - x * u2;
            c2[l] = c3[l] - x * u1;
            c3[l] = c4;
        }
    }
#pragma GCC unroll 4
    for (int l = 0; l < r; l++) {
        b[l][2] = c1[l];
        b[l][1] = c2[l];
        b[l][0] = c3[l];
    }
    for (int i = 2; i >= 0; i--) {
        const double *u = U + 4 * (size_t)i;
#pragma GCC unroll 4
        for (int l = 0; l < r; l++) {
            const double x = b[l][i] / u[3];
            b[l][i] = x;
            for (int k = 0; k < i; k++)
                b[l][k] -= x * u[3 + k - i];
        }
    }
}

void solve_fem_band_solve_many(int n, int kd, const double *U, int nrhs, double *const *b)
{
    if (kd != 3 || n <= 3) {
        for (int l = 0; l < nrhs; l++)
            band_solve_any(n, kd, U, b[l]);
        return;
    }
    /* kd = 3: every Euler-Bernoulli beam, two DOFs per node, 4 per element */
    for (int l = 0; l < nrhs; l += FEM_LANES) {
        switch (nrhs - l < FEM_LANES ? nrhs - l : FEM_LANES) {
        case 1:
            band_solve3_lanes(n, U, 1, b + l);
            break;
        case 2:
            band_solve3_lanes(n, U, 2, b + l);
            break;
        case 3:
            band_solve3_lanes(n, U, 3, b + l);
            break;
        default:
            band_solve3_lanes(n, U, 4, b + l);
            break;
        }
    }
}

void solve_fem_band_solve(int n, int kd, const double *U, double *b)
{
    solve_fem_band_solve_many(n, kd, U, 1, &b);
}

static vbi_status fem_setup(vbi_sim *s, vbi_error *err)
{
    const vbi_bridge *b = s->b;
    const size_t ldab = (size_t)b->kd + 1, nb = (size_t)s->nb;
    s->A0band = vbi_malloc(ldab * nb, sizeof(double));
    if (!s->A0band)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the FE operator");
    /* K + a1 (alpha M + beta K) + a0 M */
    const double ck = 1 + s->a1 * b->rayleigh_beta, cm = s->a0 + s->a1 * b->rayleigh_alpha;
    for (size_t i = 0; i < ldab * nb; i++)
        s->A0band[i] = ck * b->K_band[i] + cm * b->M_band[i];
    lapack_int info = LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', s->nb, b->kd, s->A0band,
                                          (lapack_int)ldab);
    if (info != 0)
        return vbi_error_set(err, VBI_ENOTPOSDEF,
                             "bridge: the Newmark operator is not positive definite (%d)",
                             (int)info);
    if (b->kd == 3) {
        s->hist_diag = vbi_malloc(14 * nb, sizeof(double));
        if (!s->hist_diag)
            return vbi_error_set(err, VBI_ENOMEM, "out of memory for the FE operator");
        solve_fem_band_diagonals(s->nb, b->M_band, b->K_band, s->hist_diag);
    }
    return VBI_OK;
}

static void fem_solve(const vbi_sim *s, double *y)
{
    if (s->plain == 2) /* the tests' reference (solve_plain_steps) */
        LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', s->nb, s->b->kd, 1, s->A0band, s->b->kd + 1, y,
                            s->nb);
    else
        solve_fem_band_solve(s->nb, s->b->kd, s->A0band, y);
}

/* Row i of A x for symmetric A in upper band storage, as vbi_band_symv
 * adds it: from 0, the entries of column i from row i-kd down to the
 * diagonal, then those of row i right of it (columns i+1..i+kd). */
static inline double symv_row(int n, int kd, const double *A, const double *x, int i)
{
    const size_t ld = (size_t)kd + 1;
    const double *a = A + (size_t)i * ld + kd; /* a[k - i] = A_ki for k <= i */
    double acc = 0;
    for (int k = i > kd ? i - kd : 0; k <= i; k++)
        acc += a[k - i] * x[k];
    for (int j = i + 1; j < n && j <= i + kd; j++)
        acc += A[(size_t)(kd + i - j) + (size_t)j * ld] * x[j];
    return acc;
}

/* Row i of A x + B z as fem_history's two vbi_band_symv calls and their sum
 * make it (bridge_fem.c when issue 17 began): (A x)_i + (B z)_i. */
static inline double symv2_row(int n, int kd, const double *A, const double *x, const double *B,
                               const double *z, int i)
{
    return symv_row(n, kd, A, x, i) + symv_row(n, kd, B, z, i);
}

/* symv_row at kd = 3 for an inner row (3 <= i < n - 3), written out, a
 * pointing at column i's storage: a[0..3] = A(i-3..i, i); row i's entries
 * right of the diagonal are a[6] = A(i, i+1), a[9] = A(i, i+2), a[12] =
 * A(i, i+3). */
FEM_INLINE double symv3_row(const double *a, const double *x, int i)
{
    double acc = 0;
    acc += a[0] * x[i - 3];
    acc += a[1] * x[i - 2];
    acc += a[2] * x[i - 1];
    acc += a[3] * x[i];
    acc += a[6] * x[i + 1];
    acc += a[9] * x[i + 2];
    acc += a[12] * x[i + 3];
    return acc;
}

/* symv2_row at kd = 3 for an inner row. */
FEM_INLINE double symv3_inner(const double *A, const double *x, const double *B,
                              const double *z, int i)
{
    return symv3_row(A + 4 * (size_t)i, x, i) + symv3_row(B + 4 * (size_t)i, z, i);
}

/* Where row i's terms sit in band storage at kd = 3, in the order
 * symv_row adds them: column i above the diagonal (rows i-3..i-1), the
 * diagonal, row i right of it (columns i+1..i+3), as offsets from column
 * i's start. */
static const int symv2_band_at[7] = {0, 1, 2, 3, 6, 9, 12};
/* and the column each multiplies, relative to i */
static const int symv2_col_of[7] = {-3, -2, -1, 0, 1, 2, 3};

void solve_fem_band_diagonals(int n, const double *A, const double *B, double *D)
{
    for (int t = 0; t < 7; t++)
        for (int i = 0; i < n; i++) {
            const int j = i + symv2_col_of[t];
            const int in = j >= 0 && j < n;
            D[(size_t)t * n + i] = in ? A[4 * (size_t)i + symv2_band_at[t]] : 0;
            D[(size_t)(7 + t) * n + i] = in ? B[4 * (size_t)i + symv2_band_at[t]] : 0;
        }
}

/* out = A x + B z, row by row: each row is (A x)_i + (B z)_i with each
 * product's terms in vbi_band_symv's order, so the result has the bits of
 * two vbi_band_symv calls and their sum; but no row waits for another,
 * where vbi_band_symv adds every column into the rows above it through
 * memory. At kd = 3 the inner rows are written out, from the diagonals D
 * when given: then each term is a contiguous load and the rows go in simd
 * lanes (each lane one row's two sums, in the same order). */
void solve_fem_band_symv2(int n, int kd, const double *A, const double *x, const double *B,
                          const double *z, const double *D, double *out)
{
    if (kd != 3 || n < 7) {
        for (int i = 0; i < n; i++)
            out[i] = symv2_row(n, kd, A, x, B, z, i);
        return;
    }
    for (int i = 0; i < 3; i++)
        out[i] = symv2_row(n, kd, A, x, B, z, i);
    if (D) {
        const size_t m = (size_t)n;
        const double *restrict a0 = D, *restrict a1 = D + m, *restrict a2 = D + 2 * m,
                               *restrict a3 = D + 3 * m, *restrict a4 = D + 4 * m,
                               *restrict a5 = D + 5 * m, *restrict a6 = D + 6 * m;
        const double *restrict b0 = D + 7 * m, *restrict b1 = D + 8 * m,
                               *restrict b2 = D + 9 * m, *restrict b3 = D + 10 * m,
                               *restrict b4 = D + 11 * m, *restrict b5 = D + 12 * m,
                               *restrict b6 = D + 13 * m;
        double *restrict o = out;
#pragma omp simd
        for (int i = 3; i < n - 3; i++) {
            double ax = 0, bz = 0;
            ax += a0[i] * x[i - 3];
            ax += a1[i] * x[i - 2];
            ax += a2[i] * x[i - 1];
            ax += a3[i] * x[i];
            ax += a4[i] * x[i + 1];
            ax += a5[i] * x[i + 2];
            ax += a6[i] * x[i + 3];
            bz += b0[i] * z[i - 3];
            bz += b1[i] * z[i - 2];
            bz += b2[i] * z[i - 1];
            bz += b3[i] * z[i];
            bz += b4[i] * z[i + 1];
            bz += b5[i] * z[i + 2];
            bz += b6[i] * z[i + 3];
            o[i] = ax + bz;
        }
    } else {
        for (int i = 3; i < n - 3; i++)
            out[i] = symv3_inner(A, x, B, z, i);
    }
    for (int i = n - 3; i < n; i++)
        out[i] = symv2_row(n, kd, A, x, B, z, i);
}

/* C = alpha M + beta K (Rayleigh): M (a0 d + a2 v + a + alpha (a1 d + v)) + beta K (a1 d + v) */
static void fem_history(vbi_sim *s, const double *d, const double *v, const double *a,
                        double *out)
{
    const double al = s->b->rayleigh_alpha, be = s->b->rayleigh_beta;
    const double a0 = s->a0, a1 = s->a1, a2 = s->a2;
    double *restrict t1 = s->t1, *restrict t2 = s->t2;
    /* elementwise: simd lanes compute each entry as the scalar loop would */
#pragma omp simd
    for (int i = 0; i < s->nb; i++) {
        const double cv = a1 * d[i] + v[i];
        t1[i] = a0 * d[i] + a2 * v[i] + a[i] + al * cv;
        t2[i] = be * cv;
    }
    if (s->plain) { /* as written when issue 17 began, for the tests to hold the rest to */
        vbi_band_symv(s->nb, s->b->kd, s->b->M_band, t1, out);
        vbi_band_symv(s->nb, s->b->kd, s->b->K_band, t2, s->w);
        for (int i = 0; i < s->nb; i++)
            out[i] += s->w[i];
        return;
    }
    solve_fem_band_symv2(s->nb, s->b->kd, s->b->M_band, t1, s->b->K_band, t2, s->hist_diag,
                         out);
}

/* The element's free DOFs and their Hermite values at the contact. */
static void fem_contact_vector(const vbi_sim *s, contact *c)
{
    (void)s;
    const vbi_locator *L = &c->loc;
    for (int i = 0; i < 4; i++)
        if (L->dofs[i] >= 0) {
            c->idx[c->m] = L->dofs[i];
            c->h[c->m] = L->N[i];
            c->dh[c->m] = L->dN[i];
            c->m++;
        }
}

static vbi_status fem_contacts_setup(vbi_sim *s, vbi_error *err)
{
    (void)err;
    for (int i = 0; i < s->nc; i++)
        s->ct[i].z_zero = 1; /* calloc'd */
    return VBI_OK;
}

/* z's bridge part set to the contact vector r_c's (its h at the element's
 * free DOFs, zero elsewhere), to be solved in place; 0 when the wheel is
 * off the bridge, z is then zero and stays so until it is back. */
static int fem_column_rhs(const vbi_sim *s, contact *c)
{
    if (!c->m) {
        if (!c->z_zero)
            memset(c->z, 0, sizeof(double) * (size_t)s->nb);
        c->z_zero = 1;
        return 0;
    }
    memset(c->z, 0, sizeof(double) * (size_t)s->nb);
    for (int p = 0; p < c->m; p++)
        c->z[c->idx[p]] = c->h[p];
    c->z_zero = 0;
    return 1;
}

/* z_c = A0_bb^{-1} r_c, each tyre contact's right-hand side solved whole,
 * from DOF 0, as LAPACK's dpbtrs solved it when issue 17 began. Columns
 * A0_bb^{-1} e_g kept while a wheel stays in an element and superposed with
 * its shape functions round differently (up to 2e-9 of an acceleration).
 * Starting at the first nonzero entry would not: the entries before it come
 * out +0 either way ((+0 - dot of +0 or -0 terms) / U_jj > 0), but the
 * lanes of fem_solve_with_columns share one pass from DOF 0 anyway. */
static void fem_contact_columns(vbi_sim *s)
{
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        if (c->dof >= 0 && fem_column_rhs(s, c))
            fem_solve(s, c->z);
    }
}

/* The free solution's bridge part y <- A0_bb^{-1} y and every tyre
 * contact's z (fem_solve and fem_contact_columns) in one pass of the
 * substitutions, FEM_LANES right-hand sides side by side: each lane the
 * same operations in the same order as its own solve, so the same bits,
 * but the lanes' chains of divisions overlap instead of following each
 * other. */
static void fem_solve_with_columns(vbi_sim *s)
{
    double *rhs[FEM_LANES];
    int r = 0;
    rhs[r++] = s->y;
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        if (c->dof < 0 || !fem_column_rhs(s, c))
            continue;
        if (r == FEM_LANES) {
            solve_fem_band_solve_many(s->nb, s->b->kd, s->A0band, r, rhs);
            r = 0;
        }
        rhs[r++] = c->z;
    }
    solve_fem_band_solve_many(s->nb, s->b->kd, s->A0band, r, rhs);
}

static int fem_contact_capacity(const vbi_sim *s)
{
    (void)s;
    return 4;
}

/* M u'' = f at t = 0 (f already in xdd). */
static vbi_status fem_initial_acceleration(vbi_sim *s, vbi_error *err)
{
    const size_t ldab = (size_t)s->b->kd + 1;
    s->Mchol = vbi_malloc(ldab * (size_t)s->nb, sizeof(double));
    if (!s->Mchol)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the initial state");
    memcpy(s->Mchol, s->b->M_band, sizeof(double) * ldab * (size_t)s->nb);
    LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', s->nb, s->b->kd, s->Mchol, (lapack_int)ldab);
    LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', s->nb, s->b->kd, 1, s->Mchol, (lapack_int)ldab,
                        s->xdd, s->nb);
    return VBI_OK;
}

static void fem_prepare_responses(vbi_sim *s)
{
    (void)s;
}

/* The site's flexibility rows K^{-1} e_g of its element's DOFs (4 x n_dofs,
 * zero for a restrained one), for the static response as it was formed
 * when issue 17 began (fem_site_response). */
static vbi_status fem_site_setup(vbi_sim *s, site *st, vbi_error *err)
{
    st->flex = vbi_calloc(4 * (size_t)s->nb, sizeof(double));
    if (!st->flex)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the response points");
    return VBI_OK;
}

static void fem_site_row(vbi_sim *s, site *st, int r, int g)
{
    (void)g;
    memcpy(st->flex + (size_t)r * s->nb, s->rhs, sizeof(double) * (size_t)s->nb);
}

/* The static section is the section operator applied to K^{-1} F at the
 * element's DOFs plus the own element's load terms (vbi_section_apply), as
 * when issue 17 began (influence rows, the operator applied to the
 * flexibility rows once, rounded differently). */
static void fem_site_response(vbi_sim *s, const site *st, vbi_section *dyn, vbi_section *sta,
                              double *acc)
{
    double ks[4], d[4], dv[4], da[4];
    solve_site_flex(s, st, ks, NULL);
    vbi_section_apply(s->b, &st->op, ks, NULL, NULL, s->sloads, s->n_on, sta);
    solve_section_unasked(sta, st->fields >> 4);
    vbi_bridge_gather(s->b, st->element, s->x, d);
    vbi_bridge_gather(s->b, st->element, s->xd, dv);
    vbi_bridge_gather(s->b, st->element, s->xdd, da);
    *acc = st->fields & VBI_SECTION_ACCELERATION
               ? st->N[0] * da[0] + st->N[1] * da[1] + st->N[2] * da[2] + st->N[3] * da[3]
               : NAN;
    /* the dynamic section from the element's own state: a handful of flops
     * for every field at once */
    vbi_section_apply(s->b, &st->op, d, dv, da, s->loads, s->n_on, dyn);
    solve_section_unasked(dyn, st->fields);
}

/* Every site of a step in one call; the sites' caches are left stale for
 * vbi_sim_site_response to redo. */
static void fem_site_responses(vbi_sim *s, int n, const int *ids, vbi_section *dyn,
                               vbi_section *sta, double *acc)
{
    for (int p = 0; p < n; p++) {
        site *st = &s->sites[ids[p]];
        st->step = -1;
        fem_site_response(s, st, &dyn[p], &sta[p], &acc[p]);
    }
}

/* Newmark's update of coordinate i from its new displacement (step_update's
 * expressions); returns whether both stay finite. */
static inline int fem_newmark(const vbi_sim *s, int i, double *xd, double *xdd, double x,
                              double xn)
{
    const double dx = x - xn;
    const double acc = s->a0 * dx - s->a2 * xd[i] - xdd[i];
    xd[i] = s->a1 * dx - xd[i];
    xdd[i] = acc;
    return (fabs(x) <= DBL_MAX) & (fabs(acc) <= DBL_MAX);
}

/* xn[i] = d and fem_history's t1[i], t2[i] from the state of coordinate i. */
static inline void fem_history_terms(vbi_sim *s, int i)
{
    const double al = s->b->rayleigh_alpha, be = s->b->rayleigh_beta;
    const double d = s->x[i], v = s->xd[i], a = s->xdd[i];
    s->xn[i] = d;
    const double cv = s->a1 * d + v;
    s->t1[i] = s->a0 * d + s->a2 * v + a + al * cv;
    s->t2[i] = be * cv;
}

/* A free-vibration step (no wheel on the bridge, the vehicles gone) in two
 * passes: fem_history's terms, its row of M t1 + K t2 and the forward
 * substitution of that row in one pass up the coordinates; the back
 * substitution and step_update's Newmark update in one pass down. With no
 * contact active the free solution is the new state. Each expression as the
 * composed operations write it, so the state is bitwise theirs; but the
 * history's rows and the update, which nothing waits for, now run in the
 * shadow of the substitutions' chain of divisions. */
static int fem_free_step(vbi_sim *s)
{
    const int n = s->nb;
    /* no restrict: fem_history_terms writes xn, t1 and t2 and reads x */
    double *x = s->x, *xd = s->xd, *xdd = s->xdd;
    const double *xn = s->xn, *t1 = s->t1, *t2 = s->t2;
    const double *M = s->b->M_band, *K = s->b->K_band, *U = s->A0band;
    int finite = 1;
    if (s->b->kd != 3 || n < 7) { /* the composed operations, in place */
        for (int i = 0; i < n; i++)
            s->xn[i] = x[i];
        fem_history(s, s->xn, xd, xdd, x);
        fem_solve(s, x);
        for (int i = 0; i < n; i++)
            finite &= fem_newmark(s, i, xd, xdd, x[i], xn[i]);
        return finite;
    }
    for (int i = 0; i < 3; i++)
        fem_history_terms(s, i);
    int j = 0;
    for (; j < 3; j++) { /* band_solve3_lanes's first columns */
        fem_history_terms(s, j + 3);
        const double bj = symv2_row(n, 3, M, t1, K, t2, j);
        double dot = 0;
        for (int i = 0; i < j; i++)
            dot += U[4 * (size_t)j + 3 + i - j] * x[i];
        x[j] = (bj - dot) / U[4 * (size_t)j + 3];
    }
    double y3 = x[0], y2 = x[1], y1 = x[2];
    for (; j < n; j++) {
        double bj;
        if (j < n - 3) {
            fem_history_terms(s, j + 3);
            bj = symv3_inner(M, t1, K, t2, j); /* solve_fem_band_symv2's inner row */
        } else {
            bj = symv2_row(n, 3, M, t1, K, t2, j);
        }
        const double *u = U + 4 * (size_t)j;
        double dot = 0;
        dot += u[0] * y3;
        dot += u[1] * y2;
        dot += u[2] * y1;
        const double y = (bj - dot) / u[3];
        x[j] = y;
        y3 = y2;
        y2 = y1;
        y1 = y;
    }
    double c1 = x[n - 1], c2 = x[n - 2], c3 = x[n - 3];
    int i = n - 1;
    for (; i >= 3; i--) { /* band_solve3_lanes's back substitution */
        const double *u = U + 4 * (size_t)i;
        const double xi = c1 / u[3];
        x[i] = xi;
        finite &= fem_newmark(s, i, xd, xdd, xi, xn[i]);
        const double c4 = x[i - 3] - xi * u[0];
        c1 = c2 - xi * u[2];
        c2 = c3 - xi * u[1];
        c3 = c4;
    }
    x[2] = c1;
    x[1] = c2;
    x[0] = c3;
    for (; i >= 0; i--) {
        const double xi = x[i] / U[4 * (size_t)i + 3];
        x[i] = xi;
        for (int k = 0; k < i; k++)
            x[k] -= xi * U[4 * (size_t)i + 3 + k - i];
        finite &= fem_newmark(s, i, xd, xdd, xi, xn[i]);
    }
    return finite;
}

/* 1/2 v^T M v + 1/2 u^T K u */
static double fem_energy(vbi_sim *s)
{
    double e = 0;
    vbi_band_symv(s->nb, s->b->kd, s->b->M_band, s->xd, s->t1);
    vbi_band_symv(s->nb, s->b->kd, s->b->K_band, s->x, s->t2);
    for (int i = 0; i < s->nb; i++)
        e += s->xd[i] * s->t1[i] + s->x[i] * s->t2[i];
    return 0.5 * e;
}

static void fem_release(vbi_sim *s)
{
    vbi_free(s->A0band);
    vbi_free(s->hist_diag);
    vbi_free(s->Mchol);
}

const bridge_ops solve_bridge_fem = {
    "fem",
    fem_setup,
    fem_solve,
    fem_history,
    fem_contact_vector,
    fem_contact_capacity,
    fem_initial_acceleration,
    fem_contacts_setup,
    fem_contact_columns,
    fem_prepare_responses,
    fem_site_setup,
    fem_site_row,
    fem_site_response,
    fem_energy,
    fem_release,
};

const bridge_fast_ops solve_bridge_fem_fast = {
    fem_free_step,
    fem_site_responses,
    fem_solve_with_columns,
};
