/* The modal bridge representation: the first k mass-normalised modes, so
 * A0_bb is diagonal (omega_j^2 + a1 2 xi_j omega_j + a0) and a step costs
 * O(k) whatever the number of elements. Responses: with static correction
 * u = Phi q + K^{-1}F - Phi Omega^-2 Phi^T F (mode acceleration, Craig &
 * Kurdila 2006 §12.3); without, pure superposition of the modal responses. */
#include <float.h>
#include <math.h>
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

/* c[0] a + c[1] b + c[2] d + c[3] e, summed from 0 in that order (the
 * order of the general loop below, so both give the same bits). */
static inline double sum4(const double c[4], double a, double b, double d, double e)
{
    double w = 0;
    w += c[0] * a;
    w += c[1] * b;
    w += c[2] * d;
    w += c[3] * e;
    return w;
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
    /* per mode the sum from 0 over the DOFs in DOF order, written out for
     * an interior element (four free DOFs) */
    double *restrict h = c->h, *restrict dh = c->dh;
    int *restrict idx = c->idx;
    if (nf == 4) {
        const double *restrict r0 = row[0], *restrict r1 = row[1], *restrict r2 = row[2],
                               *restrict r3 = row[3];
        for (int j = 0; j < k; j++) {
            idx[j] = j;
            h[j] = sum4(N, r0[j], r1[j], r2[j], r3[j]);
        }
        /* the slope only enters the tyre damping's convective term (gdot) */
        if (c->ct > 0)
            for (int j = 0; j < k; j++)
                dh[j] = sum4(dN, r0[j], r1[j], r2[j], r3[j]);
    } else {
        for (int j = 0; j < k; j++) {
            double w = 0;
            for (int i = 0; i < nf; i++)
                w += N[i] * row[i][j];
            idx[j] = j;
            h[j] = w;
        }
        if (c->ct > 0)
            for (int j = 0; j < k; j++) {
                double sl = 0;
                for (int i = 0; i < nf; i++)
                    sl += dN[i] * row[i][j];
                dh[j] = sl;
            }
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

/* a . b and a . c at once (one pass over a), each summed as dot2_k(k, a,
 * b, NULL, NULL) sums it, so each is bitwise that. */
static void dot_pair_k(int k, const double *a, const double *b, const double *c, double *ab,
                       double *ac)
{
    double p0 = 0, p1 = 0, p2 = 0, p3 = 0, q0 = 0, q1 = 0, q2 = 0, q3 = 0;
    int j = 0;
    for (; j + 4 <= k; j += 4) {
        p0 += a[j] * b[j];
        p1 += a[j + 1] * b[j + 1];
        p2 += a[j + 2] * b[j + 2];
        p3 += a[j + 3] * b[j + 3];
        q0 += a[j] * c[j];
        q1 += a[j + 1] * c[j + 1];
        q2 += a[j + 2] * c[j + 2];
        q3 += a[j + 3] * c[j + 3];
    }
    for (; j < k; j++) {
        p0 += a[j] * b[j];
        q0 += a[j] * c[j];
    }
    *ab = (p0 + p1) + (p2 + p3);
    *ac = (q0 + q1) + (q2 + q3);
}

/* The fields the site asks for (st->fields): the corrected path adds the
 * static part K^{-1}F at the section (solve_site_loads, with the loads' own
 * terms; zero with no wheel on the bridge); both add the modal rows dotted
 * with the step's shared vectors (qw, qd, qa): the deflection and
 * acceleration everywhere, the moment away from a support and the shear at
 * one. The slope has no modal row (only the correction's). */
static void modal_site_response(vbi_sim *s, const site *st, vbi_section *dyn, vbi_section *sta,
                                double *acc)
{
    const int f = st->fields, k = s->k, corr = s->static_correction;
    const int load_fields = ((f >> 4) | (corr ? f : 0)) & 15;
    dyn->deflection = dyn->moment = dyn->shear = dyn->slope = 0;
    if (s->n_on > 0)
        solve_site_loads(s, st, load_fields, sta, corr ? dyn : NULL);
    else /* what solve_site_loads gives for no load */
        sta->deflection = sta->slope = sta->moment = sta->shear = 0;
    const double *rn = st->mrow, *rmk = rn + k, *rmm = rn + 2 * k, *rvk = rn + 3 * k,
                 *rvm = rn + 4 * k;
    const int want_w = f & VBI_SECTION_DEFLECTION, want_a = f & VBI_SECTION_ACCELERATION;
    double w = 0, a = NAN;
    if (want_w && want_a)
        dot_pair_k(k, rn, s->qw, s->xdd, &w, &a);
    else if (want_w)
        w = dot2_k(k, rn, s->qw, NULL, NULL);
    else if (want_a)
        a = dot2_k(k, rn, s->xdd, NULL, NULL);
    if (want_w)
        dyn->deflection += w;
    *acc = a;
    if (st->is_support && (f & VBI_SECTION_SHEAR))
        dyn->shear += dot2_k(k, rvk, s->qd, rvm, s->qa);
    if (!st->is_support && (f & VBI_SECTION_MOMENT))
        dyn->moment += dot2_k(k, rmk, s->qd, rmm, s->qa);
    solve_section_unasked(dyn, f);
    solve_section_unasked(sta, f >> 4);
}

/* Every site of a step in one call (no per-site dispatch or cache copies);
 * the sites' caches are left stale for vbi_sim_site_response to redo. */
static void modal_site_responses(vbi_sim *s, int n, const int *ids, vbi_section *dyn,
                                 vbi_section *sta, double *acc)
{
    for (int p = 0; p < n; p++) {
        site *st = &s->sites[ids[p]];
        st->step = -1;
        modal_site_response(s, st, &dyn[p], &sta[p], &acc[p]);
    }
}

/* A free-vibration step (no wheel on the bridge, the vehicles gone) mode by
 * mode: modal_history, modal_solve (with no contact active the free solution
 * is the new state), step_update's Newmark update and
 * modal_prepare_responses with no loads, each expression as those write it,
 * so the state and responses are bitwise the composed path's. */
static int modal_free_step(vbi_sim *s)
{
    const int k = s->k;
    const double a0 = s->a0, a1 = s->a1, a2 = s->a2;
    const double al = s->b->rayleigh_alpha, be = s->b->rayleigh_beta;
    const double corr = s->static_correction ? 1.0 : 0.0;
    double *restrict x = s->x, *restrict xn = s->xn, *restrict xd = s->xd, *restrict xdd = s->xdd;
    double *restrict phiF = s->phiF, *restrict phiFs = s->phiFs, *restrict qw = s->qw,
                     *restrict qd = s->qd, *restrict qa = s->qa;
    const double *restrict b2xw = s->b2xw, *restrict bdiag = s->bdiag, *restrict ibw2 = s->ibw2;
    int finite = 1;
    for (int j = 0; j < k; j++) {
        const double d = x[j], v = xd[j], a = xdd[j];
        double y = a0 * d + a2 * v + a + b2xw[j] * (a1 * d + v);
        y /= bdiag[j];
        const double dx = y - d;
        const double acc = a0 * dx - a2 * v - a;
        const double vel = a1 * dx - v;
        xn[j] = d;
        x[j] = y;
        xd[j] = vel;
        xdd[j] = acc;
        finite &= (fabs(y) <= DBL_MAX) & (fabs(acc) <= DBL_MAX);
        const double f = 0; /* Phi^T F of no load */
        phiF[j] = f;
        phiFs[j] = f * ibw2[j];
        qw[j] = y - corr * phiFs[j];
        qd[j] = qw[j] + be * vel;
        qa[j] = acc + al * vel - (1 - corr) * f;
    }
    return finite;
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

const bridge_fast_ops solve_bridge_modal_fast = {
    modal_free_step,
    modal_site_responses,
    NULL,
};
