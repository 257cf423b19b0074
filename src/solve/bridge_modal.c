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
        s->ibw2[j] = 1 / (w * w); /* the free step's: f * ibw2 = +0 = f / bw2 for f = +0 */
        s->b2xw[j] = b->rayleigh_alpha + b->rayleigh_beta * w * w;
        s->bdiag[j] = w * w + s->a1 * s->b2xw[j] + s->a0;
    }
    return VBI_OK;
}

static void modal_solve(const vbi_sim *s, double *y)
{
    const int k = s->k;
    const double *bd = s->bdiag;
    int j = 0;
    for (; j + 2 <= k; j += 2)
        solve_v2_store(y + j, solve_v2_load(y + j) / solve_v2_load(bd + j));
    for (; j < k; j++)
        y[j] /= bd[j];
}

static void modal_history(vbi_sim *s, const double *d, const double *v, const double *a,
                          double *out)
{
    const int k = s->k;
    const double a0 = s->a0, a1 = s->a1, a2 = s->a2, *bx = s->b2xw;
    int j = 0;
    for (; j + 2 <= k; j += 2) {
        const solve_v2 dj = solve_v2_load(d + j), vj = solve_v2_load(v + j);
        solve_v2_store(out + j, a0 * dj + a2 * vj + solve_v2_load(a + j) + solve_v2_load(bx + j) * (a1 * dj + vj));
    }
    for (; j < k; j++)
        out[j] = a0 * d[j] + a2 * v[j] + a[j] + bx[j] * (a1 * d[j] + v[j]);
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

/* out[j] = sum4(c, r0[j], r1[j], r2[j], r3[j]) for the k modes, two at a time;
 * and each value again at out2[2 j] when out2 is not NULL (contact.h2). */
static void sum4_modes(int k, const double c[4], const double *r0, const double *r1,
                       const double *r2, const double *r3, double *out, double *out2)
{
    const double c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3];
    int j = 0;
    for (; j + 2 <= k; j += 2) {
        solve_v2 w = {0, 0};
        w += c0 * solve_v2_load(r0 + j);
        w += c1 * solve_v2_load(r1 + j);
        w += c2 * solve_v2_load(r2 + j);
        w += c3 * solve_v2_load(r3 + j);
        solve_v2_store(out + j, w);
        if (out2) {
            out2[2 * j] = w[0];
            out2[2 * j + 2] = w[1];
        }
    }
    for (; j < k; j++) {
        out[j] = sum4(c, r0[j], r1[j], r2[j], r3[j]);
        if (out2)
            out2[2 * j] = out[j];
    }
}

/* Every mode's value and slope at the contact (idx, the identity, was set
 * once in modal_contacts_setup). */
static void modal_contact_vector(const vbi_sim *s, contact *c)
{
    const vbi_locator *L = &c->loc;
    const int k = s->k;
    double *restrict h = c->h, *restrict dh = c->dh;
    if ((L->dofs[0] | L->dofs[1] | L->dofs[2] | L->dofs[3]) >= 0) {
        /* an interior element (four free DOFs, the common case): as below */
        const double *r0 = s->phiT + (size_t)L->dofs[0] * k, *r1 = s->phiT + (size_t)L->dofs[1] * k,
                     *r2 = s->phiT + (size_t)L->dofs[2] * k, *r3 = s->phiT + (size_t)L->dofs[3] * k;
        sum4_modes(k, L->N, r0, r1, r2, r3, h, c->h2);
        if (c->ct > 0)
            sum4_modes(k, L->dN, r0, r1, r2, r3, dh, NULL);
        c->m = k;
        c->idx_identity = 1;
        return;
    }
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
     * four free DOFs */
    if (nf == 4) {
        const double *restrict r0 = row[0], *restrict r1 = row[1], *restrict r2 = row[2],
                               *restrict r3 = row[3];
        sum4_modes(k, N, r0, r1, r2, r3, h, NULL);
        /* the slope only enters the tyre damping's convective term (gdot) */
        if (c->ct > 0)
            sum4_modes(k, dN, r0, r1, r2, r3, dh, NULL);
    } else {
        for (int j = 0; j < k; j++) {
            double w = 0;
            for (int i = 0; i < nf; i++)
                w += N[i] * row[i][j];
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
    if (c->h2)
        for (int j = 0; j < k; j++)
            c->h2[2 * j] = h[j];
    c->m = k;
    c->idx_identity = 1;
}

static vbi_status modal_contacts_setup(vbi_sim *s, vbi_error *err)
{
    /* a modal contact vector has every mode, in order */
    for (int i = 0; i < s->nc; i++)
        for (int j = 0; j < s->k; j++)
            s->ct[i].idx[j] = j;
    /* tyre contacts 2P and 2P+1 (the axles of a vehicle, mostly) keep their
     * contact vectors side by side too (contact.h2), but not on the plain
     * path, which the tests hold the pairs' dot products to */
    if (s->plain || s->nc < 2)
        return VBI_OK;
    s->h2buf = vbi_calloc((size_t)(s->nc / 2) * 2 * (size_t)s->k, sizeof(double));
    if (!s->h2buf)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the contacts");
    for (int i = 0; i + 1 < s->nc; i += 2)
        if (s->ct[i].dof >= 0 && s->ct[i + 1].dof >= 0) {
            s->ct[i].h2 = s->h2buf + (size_t)i * s->k;
            s->ct[i + 1].h2 = s->ct[i].h2 + 1;
        }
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
        const int k = s->k;
        const double *h = c->h, *bd = s->bdiag;
        double *z = c->z;
        int j = 0;
        for (; j + 2 <= k; j += 2)
            solve_v2_store(z + j, solve_v2_load(h + j) / solve_v2_load(bd + j));
        for (; j < k; j++)
            z[j] = h[j] / bd[j];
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
 * modes when corrected, or less Phi^T F (pure superposition) when not.
 * Omega^-2 Phi^T F is phiF / bw2, a quotient as when issue 17 began (the
 * product by 1 / bw2 rounds differently). */
static void modal_prepare_responses(vbi_sim *s)
{
    const int k = s->k;
    double *restrict phiF = s->phiF, *restrict phiFs = s->phiFs, *restrict qw = s->qw,
                     *restrict qd = s->qd, *restrict qa = s->qa;
    const double *restrict x = s->x, *restrict xd = s->xd, *restrict xdd = s->xdd,
                           *restrict bw2 = s->bw2;
    const double al = s->b->rayleigh_alpha, be = s->b->rayleigh_beta;
    const double corr = s->static_correction ? 1.0 : 0.0, uncorr = 1 - corr;
    if (s->n_on == 2) {
        /* two wheels on the bridge (the common case): the sums below and
         * the shared vectors in one pass, each element's operations in
         * their order (phiF from 0, the wheels in order) */
        const contact *c0 = &s->ct[s->on[0]], *c1 = &s->ct[s->on[1]];
        const double *restrict h0 = c0->h, *restrict h1 = c1->h, F0 = c0->force, F1 = c1->force;
        const solve_v2 zero = {0, 0};
        int j = 0;
        for (; j + 2 <= k; j += 2) {
            const solve_v2 f = (zero - solve_v2_load(h0 + j) * F0) - solve_v2_load(h1 + j) * F1;
            const solve_v2 fs = f / solve_v2_load(bw2 + j), v = solve_v2_load(xd + j);
            const solve_v2 w = solve_v2_load(x + j) - corr * fs;
            solve_v2_store(phiF + j, f);
            solve_v2_store(phiFs + j, fs);
            solve_v2_store(qw + j, w);
            solve_v2_store(qd + j, w + be * v);
            solve_v2_store(qa + j, solve_v2_load(xdd + j) + al * v - uncorr * f);
        }
        for (; j < k; j++) {
            phiF[j] = (0.0 - h0[j] * F0) - h1[j] * F1;
            phiFs[j] = phiF[j] / bw2[j];
            qw[j] = x[j] - corr * phiFs[j];
            qd[j] = qw[j] + be * xd[j];
            qa[j] = xdd[j] + al * xd[j] - uncorr * phiF[j];
        }
        return;
    }
    memset(phiF, 0, sizeof(double) * (size_t)k);
    for (int l = 0; l < s->n_on; l++) {
        const contact *ci = &s->ct[s->on[l]];
        const double *restrict h = ci->h, F = ci->force;
        int j = 0;
        for (; j + 2 <= k; j += 2)
            solve_v2_store(phiF + j, solve_v2_load(phiF + j) - solve_v2_load(h + j) * F);
        for (; j < k; j++)
            phiF[j] -= h[j] * F;
    }
    int j = 0;
    for (; j + 2 <= k; j += 2) {
        const solve_v2 f = solve_v2_load(phiF + j), fs = f / solve_v2_load(bw2 + j), v = solve_v2_load(xd + j);
        const solve_v2 w = solve_v2_load(x + j) - corr * fs;
        solve_v2_store(phiFs + j, fs);
        solve_v2_store(qw + j, w);
        solve_v2_store(qd + j, w + be * v);
        solve_v2_store(qa + j, solve_v2_load(xdd + j) + al * v - uncorr * f);
    }
    for (; j < k; j++) {
        phiFs[j] = phiF[j] / bw2[j];
        qw[j] = x[j] - corr * phiFs[j];
        qd[j] = qw[j] + be * xd[j];
        qa[j] = xdd[j] + al * xd[j] - uncorr * phiF[j];
    }
}

/* Every site's responses of a step in SIMD lanes (modal_site_responses):
 * the sites' dot products and load sums side by side, one lane per site and
 * quantity, each lane doing the scalar path's operations in its order
 * (modal_site_response), so each lane's value is bitwise that path's. Made
 * for every site the stepper has (n_sites), its lane tables rebuilt on the
 * first step after a site was added or restricted (sites_changed) into
 * storage grown when a site was added (modal_site_setup). */
typedef struct modal_batch {
    int cap;             /* sites the storage is for */
    int nw, na, nd, nl;  /* lanes, each padded to even: deflection, acceleration,
                            moment or shear; load sums (4 per site, even) */
    int wa;              /* the acceleration lanes are the deflection lanes */
    int *l_first, *l_n;  /* per site: its first load lane and their number (4 or 0) */
    double *cw, *ca;     /* k x nw, k x na: the sites' N rows, lane-minor */
    double *cd1, *cd2;   /* k x nd: Mk and Mm rows (moment) or Vk and Vm (shear) */
    double *it;          /* n_dofs x nl: the flexibility rows, transposed */
    double *vs, *vd;     /* nl: the static and dynamic load sums (ks, kd per site) */
    double *w, *a, *d;   /* nw, na, nd: the dot products */
    /* where each lane's value goes in the sites' caches (st->dyn, st->acc),
     * or into `spare` where nothing reads it (padding, a field not asked for) */
    double **pw, **pa, **pd; /* deflection, acceleration, moment or shear */
    vbi_section *dyn0, *sta0; /* per site: 0 in the fields asked for, NaN in the others */
    double spare;
} modal_batch;

static void batch_free(modal_batch *mb)
{
    if (!mb)
        return;
    void *p[] = {mb->l_first, mb->l_n, mb->cw, mb->ca, mb->cd1, mb->cd2, mb->it,   mb->vs,
                 mb->vd,      mb->w,   mb->a,  mb->d,  mb->pw,  mb->pa,  mb->pd, mb->dyn0,
                 mb->sta0};
    for (size_t i = 0; i < sizeof p / sizeof *p; i++)
        vbi_free(p[i]);
    vbi_free(mb);
}

/* Storage for n sites: at most n + 1 lanes (padding) per dot group, 4 n
 * load lanes. */
static modal_batch *batch_alloc(int n, int k, int nfe)
{
    modal_batch *mb = vbi_calloc(1, sizeof *mb);
    if (!mb)
        return NULL;
    const size_t n1 = (size_t)n + 1, nl = 4 * (size_t)n, kk = (size_t)k;
    mb->cap = n;
    mb->l_first = vbi_malloc((size_t)n, sizeof(int));
    mb->l_n = vbi_malloc((size_t)n, sizeof(int));
    mb->cw = vbi_malloc(kk * n1, sizeof(double));
    mb->ca = vbi_malloc(kk * n1, sizeof(double));
    mb->cd1 = vbi_malloc(kk * n1, sizeof(double));
    mb->cd2 = vbi_malloc(kk * n1, sizeof(double));
    mb->it = vbi_malloc((size_t)nfe * nl, sizeof(double));
    mb->vs = vbi_malloc(nl, sizeof(double));
    mb->vd = vbi_malloc(nl, sizeof(double));
    mb->w = vbi_malloc(n1, sizeof(double));
    mb->a = vbi_malloc(n1, sizeof(double));
    mb->d = vbi_malloc(n1, sizeof(double));
    mb->pw = vbi_malloc(n1, sizeof(double *));
    mb->pa = vbi_malloc(n1, sizeof(double *));
    mb->pd = vbi_malloc(n1, sizeof(double *));
    mb->dyn0 = vbi_malloc((size_t)n, sizeof(vbi_section));
    mb->sta0 = vbi_malloc((size_t)n, sizeof(vbi_section));
    if (!mb->l_first || !mb->l_n || !mb->cw || !mb->ca || !mb->cd1 || !mb->cd2 || !mb->it ||
        !mb->vs || !mb->vd || !mb->w || !mb->a || !mb->d || !mb->pw || !mb->pa || !mb->pd ||
        !mb->dyn0 || !mb->sta0) {
        batch_free(mb);
        return NULL;
    }
    return mb;
}

/* The fields whose load sums a site needs (modal_site_response). */
static int site_load_fields(const vbi_sim *s, const site *st)
{
    return ((st->fields >> 4) | (s->static_correction ? st->fields : 0)) & 15;
}

/* Lane l of a k-row group, lanes in pairs: row j of lane l at
 * c[(l / 2) 2k + 2j + l % 2], so a pair's rows are one run of 2k. */
static void batch_lane(int k, double *c, int l, const double *row)
{
    double *cl = c + (size_t)(l / 2) * 2 * k + (l & 1);
    for (int j = 0; j < k; j++)
        cl[2 * j] = row ? row[j] : 0.0;
}

/* A section with 0 in the fields asked for (bits 0..3 of f) and NaN in the others. */
static vbi_section section_template(int f)
{
    vbi_section v = {0, 0, 0, 0};
    solve_section_unasked(&v, f);
    return v;
}

/* The dot-product lanes of the sites as they are now. */
static void batch_dot_lanes(vbi_sim *s, modal_batch *mb)
{
    const int k = s->k, ns = s->n_sites;
    int nw = 0, na = 0, nd = 0;
    for (int i = 0; i < ns; i++) {
        const site *st = &s->sites[i];
        const int f = st->fields;
        nw += (f & VBI_SECTION_DEFLECTION) != 0;
        na += (f & VBI_SECTION_ACCELERATION) != 0;
        nd += (f & (st->is_support ? VBI_SECTION_SHEAR : VBI_SECTION_MOMENT)) != 0;
    }
    mb->nw = nw + (nw & 1);
    mb->na = na + (na & 1);
    /* the deflection and acceleration lanes are the same sites' N rows
     * when every site asks for both or neither */
    mb->wa = 1;
    for (int i = 0; i < ns; i++) {
        const int f = s->sites[i].fields;
        mb->wa &= !(f & VBI_SECTION_DEFLECTION) == !(f & VBI_SECTION_ACCELERATION);
    }
    mb->nd = nd + (nd & 1);
    for (int l = 0; l < mb->nw; l++) {
        mb->pw[l] = &mb->spare;
        batch_lane(k, mb->cw, l, NULL);
    }
    for (int l = 0; l < mb->na; l++) {
        mb->pa[l] = &mb->spare;
        batch_lane(k, mb->ca, l, NULL);
    }
    for (int l = 0; l < mb->nd; l++) {
        mb->pd[l] = &mb->spare;
        batch_lane(k, mb->cd1, l, NULL);
        batch_lane(k, mb->cd2, l, NULL);
    }
    nw = na = nd = 0;
    for (int i = 0; i < ns; i++) {
        site *st = &s->sites[i];
        const int f = st->fields;
        const double *rn = st->mrow, *r1 = rn + (st->is_support ? 3 : 1) * k,
                     *r2 = rn + (st->is_support ? 4 : 2) * k;
        if (f & VBI_SECTION_DEFLECTION) {
            mb->pw[nw] = &st->dyn.deflection;
            batch_lane(k, mb->cw, nw++, rn);
        }
        if (f & VBI_SECTION_ACCELERATION) {
            mb->pa[na] = &st->acc;
            batch_lane(k, mb->ca, na++, rn);
        }
        if (f & (st->is_support ? VBI_SECTION_SHEAR : VBI_SECTION_MOMENT)) {
            mb->pd[nd] = st->is_support ? &st->dyn.shear : &st->dyn.moment;
            batch_lane(k, mb->cd1, nd, r1);
            batch_lane(k, mb->cd2, nd++, r2);
        }
    }
}

/* The load lanes: the four flexibility rows (st->flex) of every site
 * that needs load sums (site_load_fields), in row order. */
static void batch_load_lanes(vbi_sim *s, modal_batch *mb)
{
    const int nfe = s->b->n_dofs, ns = s->n_sites;
    int nl = 0;
    for (int i = 0; i < ns; i++) {
        mb->l_first[i] = nl;
        mb->l_n[i] = site_load_fields(s, &s->sites[i]) ? 4 : 0;
        nl += mb->l_n[i];
    }
    mb->nl = nl;
    for (int i = 0; i < ns; i++)
        for (int r = 0; r < mb->l_n[i]; r++)
            for (int g = 0; g < nfe; g++)
                mb->it[(size_t)g * nl + mb->l_first[i] + r] = s->sites[i].flex[(size_t)r * nfe + g];
}

/* The lane tables of the sites as they are now. */
static void batch_build(vbi_sim *s)
{
    modal_batch *mb = s->mbatch;
    batch_dot_lanes(s, mb);
    batch_load_lanes(s, mb);
    for (int i = 0; i < s->n_sites; i++) {
        mb->dyn0[i] = section_template(s->sites[i].fields);
        mb->sta0[i] = section_template(s->sites[i].fields >> 4);
    }
    s->sites_changed = 0;
}

/* The modal rows (mrow) and the flexibility rows (flex: the static part,
 * solve_site_flex). */
static vbi_status modal_site_setup(vbi_sim *s, site *st, vbi_error *err)
{
    st->mrow = vbi_calloc(5 * (size_t)s->k, sizeof(double));
    st->flex = vbi_calloc(4 * (size_t)s->b->n_dofs, sizeof(double));
    if (!st->mrow || !st->flex)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the response points");
    /* the batch for every site so far, this one included: its storage
     * doubles when full, so n sites added one by one make it log2(n) times,
     * not n (batch_build fills it on the next step) */
    const modal_batch *old = s->mbatch;
    if (old && old->cap >= s->n_sites)
        return VBI_OK;
    int cap = old ? 2 * old->cap : 4;
    if (cap < s->n_sites)
        cap = s->n_sites;
    modal_batch *mb = batch_alloc(cap, s->k, s->b->n_dofs);
    if (!mb)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the response points");
    batch_free(s->mbatch);
    s->mbatch = mb;
    return VBI_OK;
}

/* The section operator's rows projected on the modes: a section force of
 * the modal state is then one dot product per row. And K^{-1} e_g (in
 * s->rhs) as the site's flexibility row r. */
static void modal_site_row(vbi_sim *s, site *st, int r, int g)
{
    memcpy(st->flex + (size_t)r * s->b->n_dofs, s->rhs, sizeof(double) * (size_t)s->b->n_dofs);
    for (int j = 0; j < s->k; j++) {
        const double ph = s->md->phi[(size_t)j * s->md->n_dofs + g];
        st->mrow[0 * s->k + j] += st->op.N[r] * ph;
        st->mrow[1 * s->k + j] += st->op.Mk[r] * ph;
        st->mrow[2 * s->k + j] += st->op.Mm[r] * ph;
        st->mrow[3 * s->k + j] += st->op.Vk[r] * ph;
        st->mrow[4 * s->k + j] += st->op.Vm[r] * ph;
    }
}

/* vbi_section_apply(b, op, d, NULL, NULL, loads, n, &v) for the fields of
 * `fields` (VBI_SECTION_DEFLECTION..SHEAR bits), written into out (the
 * others left as they are): with no load in the section's element its
 * element terms written out, each sum's operations in vbi_section_apply's
 * order (its v = a = 0 of no dv, da kept: beta v and alpha v are not
 * folded), so each field is bitwise that; with one, vbi_section_apply
 * itself (a wheel in the site's element: a few steps in a hundred). */
static inline void site_section(const vbi_bridge *b, const vbi_section_op *op, const double d[4],
                                const vbi_located_load *loads, int n, int fields, vbi_section *out)
{
    for (int i = 0; i < n; i++)
        if (loads[i].element == op->element) {
            vbi_section v;
            vbi_section_apply(b, op, d, NULL, NULL, loads, n, &v);
            for (int q = 0; q < 4; q++)
                if (fields & (1 << q))
                    *solve_section_field_at(out, q) = solve_section_field(&v, q);
            return;
        }
    if (fields & VBI_SECTION_DEFLECTION) {
        double w = 0;
        for (int k = 0; k < 4; k++)
            w += op->N[k] * d[k];
        out->deflection = w;
    }
    if (fields & VBI_SECTION_SLOPE) {
        double sl = 0;
        for (int k = 0; k < 4; k++)
            sl += op->dN[k] * d[k];
        out->slope = sl;
    }
    if (fields & (VBI_SECTION_MOMENT | VBI_SECTION_SHEAR)) {
        const double v = 0.0, a = 0.0, bv = b->rayleigh_beta * v, ma = a + b->rayleigh_alpha * v;
        double kd[4];
        for (int k = 0; k < 4; k++)
            kd[k] = d[k] + bv;
        if (fields & VBI_SECTION_MOMENT) {
            double m = 0;
            for (int k = 0; k < 4; k++)
                m += op->Mk[k] * kd[k] + op->Mm[k] * ma;
            out->moment = m;
        }
        if (fields & VBI_SECTION_SHEAR) {
            double sh = 0;
            for (int k = 0; k < 4; k++)
                sh += op->Vk[k] * kd[k] + op->Vm[k] * ma;
            out->shear = sh;
        }
    }
}

/* sum_j a_j b_j + c_j d_j (c, d may be NULL), from 0 in increasing j: the
 * order of the site's modal sums when issue 17 began (interleaved partial
 * sums, though shorter chains, round differently). */
static double dot2_k(int k, const double *a, const double *b, const double *c, const double *d)
{
    double p = 0;
    if (c)
        for (int j = 0; j < k; j++)
            p += a[j] * b[j] + c[j] * d[j];
    else
        for (int j = 0; j < k; j++)
            p += a[j] * b[j];
    return p;
}

/* The fields the site asks for (st->fields): the static part K^{-1}F at the
 * section from the flexibility rows (solve_site_flex, then site_section
 * with the loads' own terms; the corrected path's dynamic part likewise,
 * 0 uncorrected), as when issue 17 began; both add the modal rows dotted
 * with the step's shared vectors (qw, qd, qa): the deflection and
 * acceleration everywhere, the moment away from a support and the shear at
 * one. The slope has no modal row (only the correction's). */
static void modal_site_response(vbi_sim *s, const site *st, vbi_section *dyn, vbi_section *sta,
                                double *acc)
{
    const int f = st->fields, k = s->k, corr = s->static_correction;
    double ks[4], kd[4];
    *dyn = section_template(f);
    *sta = section_template(f >> 4);
    if (site_load_fields(s, st)) {
        solve_site_flex(s, st, ks, kd);
        site_section(s->b, &st->op, ks, s->sloads, s->n_on, (f >> 4) & 15, sta);
        if (corr)
            site_section(s->b, &st->op, kd, s->loads, s->n_on, f & 15, dyn);
    }
    const double *rn = st->mrow, *rmk = rn + k, *rmm = rn + 2 * k, *rvk = rn + 3 * k,
                 *rvm = rn + 4 * k;
    if (f & VBI_SECTION_DEFLECTION)
        dyn->deflection += dot2_k(k, rn, s->qw, NULL, NULL);
    *acc = f & VBI_SECTION_ACCELERATION ? dot2_k(k, rn, s->xdd, NULL, NULL) : NAN;
    if (st->is_support && (f & VBI_SECTION_SHEAR))
        dyn->shear += dot2_k(k, rvk, s->qd, rvm, s->qa);
    if (!st->is_support && (f & VBI_SECTION_MOMENT))
        dyn->moment += dot2_k(k, rmk, s->qd, rmm, s->qa);
}

/* out[l] = sum_j c_l[j] b[j] for the n lanes (batch_lane's layout), two
 * at a time, each lane summed as dot2_k(k, row, b, NULL, NULL) sums it
 * (from 0 in increasing j). */
static void lanes_dot(int k, int n, const double *c, const double *b, double *out)
{
    for (int l = 0; l < n; l += 2) {
        const double *cl = c + (size_t)l * k;
        solve_v2 p = {0, 0};
        for (int j = 0; j < k; j++, cl += 2)
            p += solve_v2_load(cl) * b[j];
        solve_v2_store(out + l, p);
    }
}

/* lanes_dot of the same lanes with b and with d at once (one pass over c). */
static void lanes_dot_pair(int k, int n, const double *c, const double *b, const double *d,
                           double *outb, double *outd)
{
    for (int l = 0; l < n; l += 2) {
        const double *cl = c + (size_t)l * k;
        solve_v2 p = {0, 0}, q = p;
        for (int j = 0; j < k; j++, cl += 2) {
            const solve_v2 c0 = solve_v2_load(cl);
            p += c0 * b[j];
            q += c0 * d[j];
        }
        solve_v2_store(outb + l, p);
        solve_v2_store(outd + l, q);
    }
}

/* The same for sum_j c1 b_j + c2 d_j, as dot2_k(k, row1, b, row2, d). */
static void lanes_dot2(int k, int n, const double *c1, const double *b, const double *c2,
                       const double *d, double *out)
{
    for (int l = 0; l < n; l += 2) {
        const double *e = c1 + (size_t)l * k, *f = c2 + (size_t)l * k;
        solve_v2 p = {0, 0};
        for (int j = 0; j < k; j++, e += 2, f += 2)
            p += solve_v2_load(e) * b[j] + solve_v2_load(f) * d[j];
        solve_v2_store(out + l, p);
    }
}

/* The load sums of every load lane (the sites' flexibility rows), the loads
 * in order: per load f = sum_i N_i row[dof_i] (from 0, in DOF order), then
 * vs += f F0, vd += f F, each lane as solve_site_flex forms its sums. */
static void lanes_loads(vbi_sim *s, modal_batch *mb)
{
    const int nl = mb->nl;
    for (int l = 0; l < nl; l++)
        mb->vs[l] = mb->vd[l] = 0;
    for (int l = 0; l < s->n_on; l++) {
        const load_dofs *L = &s->ldofs[l];
        const double F0 = s->sloads[l].force, F = s->loads[l].force;
        if (L->n == 4) { /* an interior element: the four terms written out */
            const double *r0 = mb->it + (size_t)L->dof[0] * nl,
                         *r1 = mb->it + (size_t)L->dof[1] * nl,
                         *r2 = mb->it + (size_t)L->dof[2] * nl,
                         *r3 = mb->it + (size_t)L->dof[3] * nl;
            const double N0 = L->N[0], N1 = L->N[1], N2 = L->N[2], N3 = L->N[3];
            for (int q = 0; q < nl; q += 2) {
                solve_v2 f = {0, 0};
                f += solve_v2_load(r0 + q) * N0;
                f += solve_v2_load(r1 + q) * N1;
                f += solve_v2_load(r2 + q) * N2;
                f += solve_v2_load(r3 + q) * N3;
                solve_v2_store(mb->vs + q, solve_v2_load(mb->vs + q) + f * F0);
                solve_v2_store(mb->vd + q, solve_v2_load(mb->vd + q) + f * F);
            }
        } else {
            for (int q = 0; q < nl; q += 2) {
                solve_v2 f = {0, 0};
                for (int i = 0; i < L->n; i++)
                    f += solve_v2_load(mb->it + (size_t)L->dof[i] * nl + q) * L->N[i];
                solve_v2_store(mb->vs + q, solve_v2_load(mb->vs + q) + f * F0);
                solve_v2_store(mb->vd + q, solve_v2_load(mb->vd + q) + f * F);
            }
        }
    }
}

/* Every site of a step in one call: the sites' lanes (modal_batch), each
 * site's response assembled from them as modal_site_response assembles it
 * and cached (st->step), the asked ones copied out. */
static void modal_site_responses(vbi_sim *s, int n, const int *ids, vbi_section *dyn,
                                 vbi_section *sta, double *acc)
{
    modal_batch *mb = s->mbatch;
    if (!mb) /* no site yet: nothing to compute */
        return;
    if (s->sites_changed)
        batch_build(s);
    const int k = s->k, loaded = s->n_on > 0, corr = s->static_correction;
    if (loaded)
        lanes_loads(s, mb);
    if (mb->wa)
        lanes_dot_pair(k, mb->nw, mb->cw, s->qw, s->xdd, mb->w, mb->a);
    else {
        lanes_dot(k, mb->nw, mb->cw, s->qw, mb->w);
        lanes_dot(k, mb->na, mb->ca, s->xdd, mb->a);
    }
    lanes_dot2(k, mb->nd, mb->cd1, s->qd, mb->cd2, s->qa, mb->d);
    /* each site's response as modal_site_response assembles it: the
     * fields asked for from 0 (NaN in the others), the static parts from
     * the load sums, the modal dots added to them */
    for (int i = 0; i < s->n_sites; i++) {
        site *st = &s->sites[i];
        st->dyn = mb->dyn0[i];
        st->sta = mb->sta0[i];
        st->acc = NAN;
        st->step = s->step;
        if (loaded && mb->l_n[i]) {
            const int f = st->fields;
            const double *ks = mb->vs + mb->l_first[i], *kd = mb->vd + mb->l_first[i];
            site_section(s->b, &st->op, ks, s->sloads, s->n_on, (f >> 4) & 15, &st->sta);
            if (corr)
                site_section(s->b, &st->op, kd, s->loads, s->n_on, f & 15, &st->dyn);
        }
    }
    for (int l = 0; l < mb->nw; l++)
        *mb->pw[l] += mb->w[l];
    for (int l = 0; l < mb->na; l++)
        *mb->pa[l] = mb->a[l];
    for (int l = 0; l < mb->nd; l++)
        *mb->pd[l] += mb->d[l];
    for (int p = 0; p < n; p++) {
        const site *st = &s->sites[ids[p]];
        dyn[p] = st->dyn;
        sta[p] = st->sta;
        acc[p] = st->acc;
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
    const double corr = s->static_correction ? 1.0 : 0.0, uncorr = 1 - corr;
    double *restrict x = s->x, *restrict xn = s->xn, *restrict xd = s->xd, *restrict xdd = s->xdd;
    double *restrict phiF = s->phiF, *restrict phiFs = s->phiFs, *restrict qw = s->qw,
                     *restrict qd = s->qd, *restrict qa = s->qa;
    const double *restrict b2xw = s->b2xw, *restrict bdiag = s->bdiag, *restrict ibw2 = s->ibw2;
    /* finiteness: y - y and acc - acc are 0 for finite values, NaN for an
     * infinity or a NaN, and any NaN makes the sum NaN */
    solve_v2 chk = {0, 0};
    int j = 0;
    for (; j + 2 <= k; j += 2) {
        const solve_v2 d = solve_v2_load(x + j), v = solve_v2_load(xd + j), a = solve_v2_load(xdd + j);
        solve_v2 y = a0 * d + a2 * v + a + solve_v2_load(b2xw + j) * (a1 * d + v);
        y /= solve_v2_load(bdiag + j);
        const solve_v2 dx = y - d;
        const solve_v2 acc = a0 * dx - a2 * v - a;
        const solve_v2 vel = a1 * dx - v;
        solve_v2_store(xn + j, d);
        solve_v2_store(x + j, y);
        solve_v2_store(xd + j, vel);
        solve_v2_store(xdd + j, acc);
        chk += (y - y) + (acc - acc);
        const solve_v2 f = {0, 0}; /* Phi^T F of no load */
        const solve_v2 fs = f * solve_v2_load(ibw2 + j), w = y - corr * fs;
        solve_v2_store(phiF + j, f);
        solve_v2_store(phiFs + j, fs);
        solve_v2_store(qw + j, w);
        solve_v2_store(qd + j, w + be * vel);
        solve_v2_store(qa + j, acc + al * vel - uncorr * f);
    }
    int finite = chk[0] == 0 && chk[1] == 0;
    for (; j < k; j++) {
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
        qa[j] = acc + al * vel - uncorr * f;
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
    vbi_free(s->h2buf);
    batch_free(s->mbatch);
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
