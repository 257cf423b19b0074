/* The modal bridge representation: the first k mass-normalised modes, so
 * A0_bb is diagonal (omega_j^2 + a1 2 xi_j omega_j + a0) and a step costs
 * O(k) whatever the number of elements. Responses: with static correction
 * u = Phi q + K^{-1}F - Phi Omega^-2 Phi^T F (mode acceleration, Craig &
 * Kurdila 2006 §12.3); without, pure superposition of the modal responses. */
#include <string.h>

#include "common/alloc.h"
#include "solve/sim_internal.h"

static vbi_status modal_setup(vbi_sim *s, vbi_error *err)
{
    const vbi_bridge *b = s->b;
    s->bdiag = vbi_malloc((size_t)s->k, sizeof(double));
    s->b2xw = vbi_malloc((size_t)s->k, sizeof(double));
    s->bw2 = vbi_malloc((size_t)s->k, sizeof(double));
    s->ibw2 = vbi_malloc((size_t)s->k, sizeof(double));
    const int nd = s->md->n_dofs;
    s->phiT = vbi_malloc((size_t)nd * (size_t)s->k, sizeof(double));
    if (!s->bdiag || !s->b2xw || !s->bw2 || !s->ibw2 || !s->phiT)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the modal operator");
    /* the modes DOF by DOF: a contact vector reads four rows of k in a row */
    for (int j = 0; j < s->k; j++)
        for (int g = 0; g < nd; g++)
            s->phiT[(size_t)g * s->k + j] = s->md->phi[(size_t)j * nd + g];
    for (int j = 0; j < s->k; j++) {
        const double w = s->md->omega[j];
        /* phi^T C phi = alpha + beta w^2 = 2 xi w for Rayleigh damping */
        s->bw2[j] = w * w;
        s->ibw2[j] = 1 / (w * w); /* the responses' Omega^-2: a product per step */
        s->b2xw[j] = b->rayleigh_alpha + b->rayleigh_beta * w * w;
        s->bdiag[j] = w * w + s->a1 * s->b2xw[j] + s->a0;
    }
    return VBI_OK;
}

static void modal_solve(const vbi_sim *s, double *y)
{
    for (int j = 0; j < s->k; j++)
        y[j] /= s->bdiag[j];
}

static void modal_history(vbi_sim *s, const double *d, const double *v, const double *a,
                          double *out)
{
    for (int j = 0; j < s->k; j++)
        out[j] = s->a0 * d[j] + s->a2 * v[j] + a[j] + s->b2xw[j] * (s->a1 * d[j] + v[j]);
}

/* Every mode's value and slope at the contact. */
static void modal_contact_vector(const vbi_sim *s, contact *c)
{
    const vbi_locator *L = &c->loc;
    const int k = s->k;
    /* the element's free DOFs: their rows of the modes (k in a row, phiT)
     * and Hermite values; a restrained DOF adds nothing */
    const double *row[4];
    double N[4], dN[4];
    int nf = 0;
    for (int i = 0; i < 4; i++)
        if (L->dofs[i] >= 0) {
            row[nf] = s->phiT + (size_t)L->dofs[i] * k;
            N[nf] = L->N[i];
            dN[nf++] = L->dN[i];
        }
    /* per mode the sum over the DOFs in DOF order, as mode by mode */
    for (int j = 0; j < k; j++) {
        double w = 0;
        for (int i = 0; i < nf; i++)
            w += N[i] * row[i][j];
        c->idx[j] = j;
        c->h[j] = w;
    }
    /* the slope only enters the tyre damping's convective term (gdot) */
    if (c->ct > 0)
        for (int j = 0; j < k; j++) {
            double sl = 0;
            for (int i = 0; i < nf; i++)
                sl += dN[i] * row[i][j];
            c->dh[j] = sl;
        }
    c->m = k;
    c->idx_identity = 1;
}

static vbi_status modal_contacts_setup(vbi_sim *s, vbi_error *err)
{
    (void)s;
    (void)err;
    return VBI_OK;
}

/* z_c = A0_bb^{-1} h_c: the operator is diagonal. */
static void modal_contact_columns(vbi_sim *s)
{
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        if (c->dof < 0)
            continue;
        if (!c->m) {
            memset(c->z, 0, sizeof(double) * (size_t)s->nb);
            continue;
        }
        for (int j = 0; j < s->k; j++)
            c->z[j] = c->h[j] / s->bdiag[j];
    }
}

static int modal_contact_capacity(const vbi_sim *s)
{
    return s->k > 4 ? s->k : 4;
}

/* q'' = Phi^T F already (mass-normalised modes). */
static vbi_status modal_initial_acceleration(vbi_sim *s, vbi_error *err)
{
    (void)s;
    (void)err;
    return VBI_OK;
}

/* qw: displacement, qd: displacement + beta velocity, qa: acceleration +
 * alpha velocity (C = alpha M + beta K), less the static part of the kept
 * modes when corrected, or less Phi^T F (pure superposition) when not. */
static void modal_prepare_responses(vbi_sim *s)
{
    memset(s->phiF, 0, sizeof(double) * (size_t)s->k);
    for (int l = 0; l < s->n_on; l++) {
        const contact *ci = &s->ct[s->on[l]];
        for (int j = 0; j < s->k; j++)
            s->phiF[j] -= ci->h[j] * ci->force;
    }
    const double al = s->b->rayleigh_alpha, be = s->b->rayleigh_beta;
    const double corr = s->static_correction ? 1.0 : 0.0;
    for (int j = 0; j < s->k; j++) {
        s->phiFs[j] = s->phiF[j] * s->ibw2[j];
        s->qw[j] = s->x[j] - corr * s->phiFs[j];
        s->qd[j] = s->qw[j] + be * s->xd[j];
        s->qa[j] = s->xdd[j] + al * s->xd[j] - (1 - corr) * s->phiF[j];
    }
}

static vbi_status modal_site_setup(vbi_sim *s, site *st, vbi_error *err)
{
    st->mrow = vbi_calloc(5 * (size_t)s->k, sizeof(double));
    if (!st->mrow)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the response points");
    return VBI_OK;
}

/* The section operator's rows projected on the modes: a section force of
 * the modal state is then one dot product per row. */
static void modal_site_row(vbi_sim *s, site *st, int r, int g)
{
    for (int j = 0; j < s->k; j++) {
        const double ph = s->md->phi[(size_t)j * s->md->n_dofs + g];
        st->mrow[0 * s->k + j] += st->op.N[r] * ph;
        st->mrow[1 * s->k + j] += st->op.Mk[r] * ph;
        st->mrow[2 * s->k + j] += st->op.Mm[r] * ph;
        st->mrow[3 * s->k + j] += st->op.Vk[r] * ph;
        st->mrow[4 * s->k + j] += st->op.Vm[r] * ph;
    }
}

/* sum_j a_j b_j + c_j d_j (c, d may be NULL) in four interleaved partial
 * sums: a response is read, never fed back into the state, so its order of
 * summation is free, and four short chains of additions take a quarter of
 * the latency of one long one (the site dots were a tenth of a step). */
static double dot2_k(int k, const double *a, const double *b, const double *c, const double *d)
{
    double p0 = 0, p1 = 0, p2 = 0, p3 = 0;
    int j = 0;
    if (c) {
        for (; j + 4 <= k; j += 4) {
            p0 += a[j] * b[j] + c[j] * d[j];
            p1 += a[j + 1] * b[j + 1] + c[j + 1] * d[j + 1];
            p2 += a[j + 2] * b[j + 2] + c[j + 2] * d[j + 2];
            p3 += a[j + 3] * b[j + 3] + c[j + 3] * d[j + 3];
        }
        for (; j < k; j++)
            p0 += a[j] * b[j] + c[j] * d[j];
    } else {
        for (; j + 4 <= k; j += 4) {
            p0 += a[j] * b[j];
            p1 += a[j + 1] * b[j + 1];
            p2 += a[j + 2] * b[j + 2];
            p3 += a[j + 3] * b[j + 3];
        }
        for (; j < k; j++)
            p0 += a[j] * b[j];
    }
    return (p0 + p1) + (p2 + p3);
}

/* The fields the site asks for (st->fields): the corrected path adds the
 * static part K^{-1}F at the section (solve_site_loads, with the loads' own
 * terms); both add the modal rows dotted with the step's shared vectors (qw,
 * qd, qa): the deflection and acceleration everywhere, the moment away from
 * a support and the shear at one. The slope has no modal row (only the
 * correction's). */
static void modal_site_response(vbi_sim *s, const site *st, vbi_section *dyn, vbi_section *sta,
                                double *acc)
{
    const int f = st->fields, k = s->k, corr = s->static_correction;
    const int load_fields = ((f >> 4) | (corr ? f : 0)) & 15;
    dyn->deflection = dyn->moment = dyn->shear = dyn->slope = 0;
    solve_site_loads(s, st, load_fields, sta, corr ? dyn : NULL);
    const double *rn = st->mrow, *rmk = rn + k, *rmm = rn + 2 * k, *rvk = rn + 3 * k,
                 *rvm = rn + 4 * k;
    if (f & VBI_SECTION_DEFLECTION)
        dyn->deflection += dot2_k(k, rn, s->qw, NULL, NULL);
    *acc = f & VBI_SECTION_ACCELERATION ? dot2_k(k, rn, s->xdd, NULL, NULL) : NAN;
    if (st->is_support && (f & VBI_SECTION_SHEAR))
        dyn->shear += dot2_k(k, rvk, s->qd, rvm, s->qa);
    if (!st->is_support && (f & VBI_SECTION_MOMENT))
        dyn->moment += dot2_k(k, rmk, s->qd, rmm, s->qa);
    solve_section_unasked(dyn, f);
    solve_section_unasked(sta, f >> 4);
}

/* 1/2 sum (qdot^2 + omega^2 q^2) */
static double modal_energy(vbi_sim *s)
{
    double e = 0;
    for (int j = 0; j < s->k; j++)
        e += s->xd[j] * s->xd[j] + s->bw2[j] * s->x[j] * s->x[j];
    return 0.5 * e;
}

static void modal_release(vbi_sim *s)
{
    vbi_free(s->bdiag);
    vbi_free(s->b2xw);
    vbi_free(s->bw2);
    vbi_free(s->ibw2);
    vbi_free(s->phiT);
}

const bridge_ops solve_bridge_modal = {
    "modal",
    modal_setup,
    modal_solve,
    modal_history,
    modal_contact_vector,
    modal_contact_capacity,
    modal_initial_acceleration,
    modal_contacts_setup,
    modal_contact_columns,
    modal_prepare_responses,
    modal_site_setup,
    modal_site_row,
    modal_site_response,
    modal_energy,
    modal_release,
};
