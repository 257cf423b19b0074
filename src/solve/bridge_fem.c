/* The fem bridge representation: every free FE DOF, banded operators, cost
 * per step O(n). A0_bb = K + a1 C + a0 M (Rayleigh C = alpha M + beta K) is
 * factored once (dpbtrf) and applied with banded solves. */
#include <lapacke.h>
#include <stddef.h>
#include <string.h>

#include "common/alloc.h"
#include "solve/sim_internal.h"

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
    return VBI_OK;
}

static void fem_solve(const vbi_sim *s, double *y)
{
    LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', s->nb, s->b->kd, 1, s->A0band, s->b->kd + 1, y,
                        s->nb);
}

/* out = A x + B z for symmetric A and B in the same upper band storage (kd
 * superdiagonals), in one sweep over the columns: column j gives out[j] its
 * part from the diagonal up (a sum of its own) and adds its entries to the
 * rows above. Measured at n = 200, kd = 3: half the time of two
 * vbi_band_symv calls and their sum. */
static void band_symv2(int n, int kd, const double *A, const double *x, const double *B,
                       const double *z, double *out)
{
    for (int j = 0; j < n; j++) {
        const int i0 = j - kd > 0 ? j - kd : 0;
        double acc = BAND(A, kd, j, j) * x[j] + BAND(B, kd, j, j) * z[j];
        for (int i = i0; i < j; i++) {
            const double a = BAND(A, kd, i, j), b = BAND(B, kd, i, j);
            out[i] += a * x[j] + b * z[j];
            acc += a * x[i] + b * z[i];
        }
        out[j] = acc;
    }
}

/* C = alpha M + beta K (Rayleigh): M (a0 d + a2 v + a + alpha (a1 d + v)) + beta K (a1 d + v) */
static void fem_history(vbi_sim *s, const double *d, const double *v, const double *a,
                        double *out)
{
    const double al = s->b->rayleigh_alpha, be = s->b->rayleigh_beta;
    for (int i = 0; i < s->nb; i++) {
        const double cv = s->a1 * d[i] + v[i];
        s->t1[i] = s->a0 * d[i] + s->a2 * v[i] + a[i] + al * cv;
        s->t2[i] = be * cv;
    }
    band_symv2(s->nb, s->b->kd, s->b->M_band, s->t1, s->b->K_band, s->t2, out);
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
    const size_t nb = (size_t)s->nb;
    s->colrhs = vbi_malloc(4 * (size_t)(s->nc > 0 ? s->nc : 1) * nb, sizeof(double));
    if (!s->colrhs)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the contacts");
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        c->col_element = -1;
        if (c->dof < 0)
            continue;
        c->colmem = vbi_calloc(5 * nb, sizeof(double));
        if (!c->colmem)
            return vbi_error_set(err, VBI_ENOMEM, "out of memory for the contacts");
    }
    return VBI_OK;
}

/* The wheel has entered another element: keep the columns of the DOFs the
 * two elements share (the node it has just crossed) and queue the others,
 * as unit vectors in s->colrhs from column *nnew on, to be solved. */
static void fem_remap_columns(vbi_sim *s, contact *c, double **dest, int *nnew)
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
        double *r = s->colrhs + (size_t)*nnew * nb;
        memset(r, 0, sizeof(double) * nb);
        r[c->col_dof[i]] = 1;
        dest[(*nnew)++] = c->col[i];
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
 * most one vector per contact besides y, O(n) whatever the mesh, and all
 * of them in one banded call (nrhs > 1). */
static void fem_contact_columns(vbi_sim *s)
{
    const size_t nb = (size_t)s->nb;
    double *dest[64];
    int nnew = 0;
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        c->col_direct = 0;
        if (c->dof >= 0 && c->m) {
            if (c->loc.le <= FEM_KEEP_STEPS * fabs(c->velocity) * s->dt) {
                c->col_direct = 1;
                double *r = s->colrhs + (size_t)nnew * nb;
                memset(r, 0, sizeof(double) * nb);
                for (int p = 0; p < c->m; p++)
                    r[c->idx[p]] = c->h[p];
                dest[nnew++] = c->z;
            } else if (c->col_element != c->loc.element) {
                fem_remap_columns(s, c, dest, &nnew);
            }
        }
        if (nnew > 60 || (i == s->nc - 1 && nnew > 0)) {
            LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', s->nb, s->b->kd, nnew, s->A0band,
                                s->b->kd + 1, s->colrhs, s->nb);
            for (int q = 0; q < nnew; q++)
                memcpy(dest[q], s->colrhs + (size_t)q * nb, sizeof(double) * nb);
            nnew = 0;
        }
    }
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        if (c->dof < 0 || c->col_direct)
            continue;
        double *z = c->z;
        if (!c->m) {
            memset(z, 0, sizeof(double) * nb);
            continue;
        }
        /* a restrained DOF has no column: a zero one in its place (colmem's
         * fifth) keeps this one pass over the vector */
        const double *c0 = c->col[0] ? c->col[0] : c->colmem + 4 * nb,
                     *c1 = c->col[1] ? c->col[1] : c->colmem + 4 * nb,
                     *c2 = c->col[2] ? c->col[2] : c->colmem + 4 * nb,
                     *c3 = c->col[3] ? c->col[3] : c->colmem + 4 * nb;
        const double *N = c->loc.N;
        for (size_t r = 0; r < nb; r++)
            z[r] = N[0] * c0[r] + N[1] * c1[r] + N[2] * c2[r] + N[3] * c3[r];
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
    vbi_free(s->Mchol);
    vbi_free(s->colrhs);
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
