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
 * OpenBLAS's Haswell, Zen and Sandybridge kernels (its Prescott kernel sums
 * a dot product in another order, a round-off apart). At kd = 3 those are
 * calls of three flops each, and a column's result went through memory
 * before the next column read it: the kd = 3 path keeps the last three in
 * registers and takes 60 % of dpbtrs's time at n = 200 (both dpbtrs calls
 * of a step went; set-up keeps LAPACK). The divisions stay divisions (not
 * products with stored reciprocals) to keep the bits; their latency is the
 * chain that remains. */
static void band_solve_any(int n, int kd, const double *U, int first, double *b)
{
    const size_t ld = (size_t)kd + 1;
    for (int j = first; j < n; j++) {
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

static void band_solve3(int n, const double *U, int first, double *b)
{
    if (n <= 3) {
        band_solve_any(n, 3, U, first, b);
        return;
    }
    int j = first;
    for (; j < 3; j++) { /* the first columns have fewer than kd entries */
        double dot = 0;
        for (int i = 0; i < j; i++)
            dot += U[4 * (size_t)j + 3 + i - j] * b[i];
        b[j] = (b[j] - dot) / U[4 * (size_t)j + 3];
    }
    double y3 = b[j - 3], y2 = b[j - 2], y1 = b[j - 1]; /* y_{j-3}, y_{j-2}, y_{j-1} */
    for (; j < n; j++) {
        const double *u = U + 4 * (size_t)j;
        double dot = 0;
        dot += u[0] * y3;
        dot += u[1] * y2;
        dot += u[2] * y1;
        const double y = (b[j] - dot) / u[3];
        b[j] = y;
        y3 = y2;
        y2 = y1;
        y1 = y;
    }
    /* c1, c2, c3: y_i, y_{i-1}, y_{i-2} with the updates of the x's above */
    double c1 = b[n - 1], c2 = b[n - 2], c3 = b[n - 3];
    int i = n - 1;
    for (; i >= 3; i--) {
        const double *u = U + 4 * (size_t)i;
        const double x = c1 / u[3];
        b[i] = x;
        const double c4 = b[i - 3] - x * u[0];
        c1 = c2 - x * u[2];
        c2 = c3 - x * u[1];
        c3 = c4;
    }
    b[2] = c1;
    b[1] = c2;
    b[0] = c3;
    for (; i >= 0; i--) {
        const double x = b[i] / U[4 * (size_t)i + 3];
        b[i] = x;
        for (int k = 0; k < i; k++)
            b[k] -= x * U[4 * (size_t)i + 3 + k - i];
    }
}

void solve_fem_band_solve(int n, int kd, const double *U, int first, double *b)
{
    if (kd == 3) /* every Euler-Bernoulli beam: two DOFs per node, 4 per element */
        band_solve3(n, U, first, b);
    else
        band_solve_any(n, kd, U, first, b);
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
    solve_fem_band_solve(s->nb, s->b->kd, s->A0band, 0, y);
}

/* Row i of out = A x + B z: the diagonal, then column i's entries above it
 * (rows i-kd..i-1), then row i's entries right of it (columns
 * i+1..i+kd), each as a x + b z added to one sum. */
static inline double symv2_row(int n, int kd, const double *A, const double *x, const double *B,
                               const double *z, int i)
{
    const size_t ld = (size_t)kd + 1;
    const double *a = A + (size_t)i * ld + kd, *bb = B + (size_t)i * ld + kd;
    double acc = a[0] * x[i] + bb[0] * z[i];
    for (int k = i > kd ? i - kd : 0; k < i; k++)
        acc += a[k - i] * x[k] + bb[k - i] * z[k];
    for (int j = i + 1; j < n && j <= i + kd; j++) {
        const size_t e = (size_t)(kd + i - j) + (size_t)j * ld;
        acc += A[e] * x[j] + B[e] * z[j];
    }
    return acc;
}

/* Where row i's terms sit in band storage at kd = 3, in the order
 * symv2_row adds them: the diagonal, column i above it (rows i-3..i-1),
 * row i right of it (columns i+1..i+3), as offsets from column i's start. */
static const int symv2_band_at[7] = {3, 0, 1, 2, 6, 9, 12};
/* and the column each multiplies, relative to i */
static const int symv2_col_of[7] = {0, -3, -2, -1, 1, 2, 3};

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

/* out = A x + B z, row by row: each row is its own sum, with its terms in
 * the order the earlier column sweep added them (diagonal, the column above
 * it, then the columns right of it), so the result is the same to the bit;
 * but no row waits for another, where the sweep added every column into
 * the rows above it through memory. At kd = 3 the inner rows are written
 * out, from the diagonals D when given: then each term is a contiguous
 * load and the rows go in simd lanes (each lane one row's sum, in the same
 * order). */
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
            double acc = a0[i] * x[i] + b0[i] * z[i];
            acc += a1[i] * x[i - 3] + b1[i] * z[i - 3];
            acc += a2[i] * x[i - 2] + b2[i] * z[i - 2];
            acc += a3[i] * x[i - 1] + b3[i] * z[i - 1];
            acc += a4[i] * x[i + 1] + b4[i] * z[i + 1];
            acc += a5[i] * x[i + 2] + b5[i] * z[i + 2];
            acc += a6[i] * x[i + 3] + b6[i] * z[i + 3];
            o[i] = acc;
        }
    } else {
        for (int i = 3; i < n - 3; i++) {
            const double *a = A + 4 * (size_t)i, *b = B + 4 * (size_t)i;
            /* column i: a[0..3] = A(i-3..i, i); row i: a[6] = A(i, i+1),
             * a[9] = A(i, i+2), a[12] = A(i, i+3) */
            double acc = a[3] * x[i] + b[3] * z[i];
            acc += a[0] * x[i - 3] + b[0] * z[i - 3];
            acc += a[1] * x[i - 2] + b[1] * z[i - 2];
            acc += a[2] * x[i - 1] + b[2] * z[i - 1];
            acc += a[6] * x[i + 1] + b[6] * z[i + 1];
            acc += a[9] * x[i + 2] + b[9] * z[i + 2];
            acc += a[12] * x[i + 3] + b[12] * z[i + 3];
            out[i] = acc;
        }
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

/* contact.col_element when no element's columns are kept; and when,
 * besides, z's bridge part is zero (the wheel is off the bridge) */
#define FEM_NO_COLUMNS (-1)
#define FEM_ZERO_Z (-2)

static vbi_status fem_contacts_setup(vbi_sim *s, vbi_error *err)
{
    const size_t nb = (size_t)s->nb;
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        c->col_element = FEM_NO_COLUMNS;
        if (c->dof < 0)
            continue;
        c->colmem = vbi_calloc(5 * nb, sizeof(double));
        if (!c->colmem)
            return vbi_error_set(err, VBI_ENOMEM, "out of memory for the contacts");
    }
    return VBI_OK;
}

/* col = A0_bb^{-1} e_g */
static void fem_unit_column(const vbi_sim *s, int g, double *col)
{
    memset(col, 0, sizeof(double) * (size_t)s->nb);
    col[g] = 1;
    solve_fem_band_solve(s->nb, s->b->kd, s->A0band, g, col);
}

/* The wheel has entered another element: keep the columns of the DOFs the
 * two elements share (the node it has just crossed) and solve the others. */
static void fem_remap_columns(const vbi_sim *s, contact *c)
{
    const size_t nb = (size_t)s->nb;
    double *old[4];
    int old_dof[4], slot_used[4] = {0, 0, 0, 0};
    for (int j = 0; j < 4; j++) {
        old[j] = c->col_element >= 0 ? c->col[j] : NULL;
        old_dof[j] = c->col_dof[j];
    }
    for (int i = 0; i < 4; i++) {
        const int g = c->loc.dofs[i];
        c->col_dof[i] = g;
        c->col[i] = NULL;
        for (int j = 0; j < 4 && g >= 0; j++)
            if (old[j] && old_dof[j] == g) {
                c->col[i] = old[j];
                slot_used[(old[j] - c->colmem) / (ptrdiff_t)nb] = 1;
            }
    }
    for (int i = 0; i < 4; i++) {
        if (c->col_dof[i] < 0 || c->col[i])
            continue;
        int q = 0;
        while (slot_used[q])
            q++;
        slot_used[q] = 1;
        c->col[i] = c->colmem + (size_t)q * nb;
        fem_unit_column(s, c->col_dof[i], c->col[i]);
    }
    c->col_element = c->loc.element;
}

/* A wheel keeps its element's columns while it stays there when it takes at
 * least this many steps to cross the element; a faster one has its z solved
 * directly each step instead. */
#define FEM_KEEP_STEPS 2.0

/* z_c = sum_i N_i A0_bb^{-1} e_{g_i} over the element's free DOFs, from
 * columns kept while the wheel stays in the element: a wheel crosses an
 * element in many steps, so most steps solve no column at all. A wheel that
 * crosses an element in fewer than FEM_KEEP_STEPS steps (a fine mesh, a
 * coarse step) would solve two new columns nearly every step; its z is
 * solved directly, as before the columns were kept. A step thus solves at
 * most one vector per contact besides y, O(n) whatever the mesh; each
 * forward substitution starts at the right-hand side's first DOF. */
static void fem_contact_columns(vbi_sim *s)
{
    const size_t nb = (size_t)s->nb;
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        c->col_direct = 0;
        if (c->dof < 0)
            continue;
        double *z = c->z;
        if (!c->m) { /* off the bridge: z's bridge part is zero, once set so */
            if (c->col_element != FEM_ZERO_Z) {
                memset(z, 0, sizeof(double) * nb);
                c->col_element = FEM_ZERO_Z;
            }
            continue;
        }
        if (c->loc.le <= FEM_KEEP_STEPS * fabs(c->velocity) * s->dt) {
            c->col_direct = 1;
            if (c->col_element == FEM_ZERO_Z)
                c->col_element = FEM_NO_COLUMNS;
            memset(z, 0, sizeof(double) * nb);
            int first = c->idx[0];
            for (int p = 0; p < c->m; p++) {
                z[c->idx[p]] = c->h[p];
                first = c->idx[p] < first ? c->idx[p] : first;
            }
            solve_fem_band_solve(s->nb, s->b->kd, s->A0band, first, z);
            continue;
        }
        if (c->col_element != c->loc.element)
            fem_remap_columns(s, c);
        /* a restrained DOF has no column: a zero one in its place (colmem's
         * fifth) keeps this one pass over the vector */
        const double *c0 = c->col[0] ? c->col[0] : c->colmem + 4 * nb,
                     *c1 = c->col[1] ? c->col[1] : c->colmem + 4 * nb,
                     *c2 = c->col[2] ? c->col[2] : c->colmem + 4 * nb,
                     *c3 = c->col[3] ? c->col[3] : c->colmem + 4 * nb;
        const double N0 = c->loc.N[0], N1 = c->loc.N[1], N2 = c->loc.N[2], N3 = c->loc.N[3];
        double *restrict zr = z;
#pragma omp simd
        for (size_t r = 0; r < nb; r++)
            zr[r] = N0 * c0[r] + N1 * c1[r] + N2 * c2[r] + N3 * c3[r];
    }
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

static vbi_status fem_site_setup(vbi_sim *s, site *st, vbi_error *err)
{
    (void)s;
    (void)st;
    (void)err;
    return VBI_OK;
}

static void fem_site_row(vbi_sim *s, site *st, int r, int g)
{
    (void)s;
    (void)st;
    (void)r;
    (void)g;
}

static void fem_site_response(vbi_sim *s, const site *st, vbi_section *dyn, vbi_section *sta,
                              double *acc)
{
    double d[4], dv[4], da[4];
    solve_site_loads(s, st, (st->fields >> 4) & 15, sta, NULL);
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
    for (; j < 3; j++) { /* band_solve3's first columns */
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
            const double *a = M + 4 * (size_t)j, *b = K + 4 * (size_t)j;
            bj = a[3] * t1[j] + b[3] * t2[j]; /* solve_fem_band_symv2's inner row */
            bj += a[0] * t1[j - 3] + b[0] * t2[j - 3];
            bj += a[1] * t1[j - 2] + b[1] * t2[j - 2];
            bj += a[2] * t1[j - 1] + b[2] * t2[j - 1];
            bj += a[6] * t1[j + 1] + b[6] * t2[j + 1];
            bj += a[9] * t1[j + 2] + b[9] * t2[j + 2];
            bj += a[12] * t1[j + 3] + b[12] * t2[j + 3];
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
    for (; i >= 3; i--) { /* band_solve3's back substitution */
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
};
