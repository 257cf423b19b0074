/* The modal bridge representation: the first k mass-normalised modes, so
 * A0_bb is diagonal (omega_j^2 + a1 2 xi_j omega_j + a0) and a step costs
 * O(k) whatever the number of elements. Responses: with static correction
 * u = Phi q + K^{-1}F - Phi Omega^-2 Phi^T F (mode acceleration, Craig &
 * Kurdila 2006 §12.3); without, pure superposition of the modal responses. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "common/alloc.h"
#include "common/clones.h"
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
VBI_CLONES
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
        const solve_v4 zero = {0, 0, 0, 0};
        int j = 0;
        for (; j + 4 <= k; j += 4) { /* four modes a pass (solve_v4), the rest one by one */
            solve_v4 a, b, v, w;
            solve_v4_get(&a, h0 + j);
            solve_v4_get(&b, h1 + j);
            const solve_v4 f = (zero - a * F0) - b * F1;
            solve_v4_get(&a, bw2 + j);
            const solve_v4 fs = f / a;
            solve_v4_get(&v, xd + j);
            solve_v4_get(&w, x + j);
            w -= corr * fs;
            solve_v4_put(phiF + j, &f);
            solve_v4_put(phiFs + j, &fs);
            solve_v4_put(qw + j, &w);
            w += be * v;
            solve_v4_put(qd + j, &w);
            solve_v4_get(&a, xdd + j);
            a = a + al * v - uncorr * f;
            solve_v4_put(qa + j, &a);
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
 * the sites' load sums, static sections and modal dot products side by
 * side, one lane per site and quantity, each lane doing the scalar path's
 * operations in its order (modal_site_response), so each lane's value is
 * bitwise that path's. Made for every site the stepper has (n_sites), its
 * lane tables rebuilt on the first step after a site was added or
 * restricted (sites_changed) into storage grown when a site was added
 * (modal_site_setup).
 *
 * Lanes come in fours (solve_v4, sim_internal.h): the load sites (those needing load sums,
 * site_load_fields) padded to a multiple of four, NL, and the dot products
 * in chunks of four sites. Padding lanes have zero coefficients and their
 * values go nowhere. */
/* Lane value src written (or added) to *dst: a site's cached field. */
typedef struct lane_put {
    int src;
    double *dst;
} lane_put;

typedef struct modal_batch {
    int cap;        /* sites the storage is for */
    /* load sums: lane (r, l) at r NL + l is flexibility row r of load site l */
    int nls, NL;    /* load sites, and lanes per row (nls padded to four) */
    int *l_site;    /* nls: each load site's site index */
    int *l_next;    /* nls: the next load site in the same element, -1 none */
    int *e_first;   /* n_elements: the first load site in each element, -1 none */
    double *it;     /* n_dofs x 4 NL: the flexibility rows, row g of lane (r, l) at g 4 NL + r NL + l */
    double *vs, *vd; /* 4 NL: the static and dynamic load sums (ks, kd of each load site) */
    /* section fields from the load sums: group i is field gq[i] at every load site */
    int ng, gq[4];
    double *sc;     /* ng x 4 x NL: each load site's coefficients of the field (N, dN, Mk or Vk) */
    double *gs, *gd; /* ng x NL: static and dynamic (corrected) section fields */
    int nps, npd;
    lane_put *ps, *pd; /* the asked ones into st->sta, st->dyn */
    /* modal dots, chunks of four sites: per mode row j of chunk c, at
     * cdot + (c k + j) rs: deflection rows (4), acceleration rows (4, unless
     * wa), moment or shear k rows (4), their m rows (4) */
    int nch, wa, rs; /* chunks, acceleration lanes = deflection lanes, doubles per row */
    double *cdot;
    double *w, *a, *d; /* 4 nch each: the dot products */
    int nw, na, nd;
    lane_put *pw, *pa, *pdot; /* into st->dyn.deflection (added), st->acc, moment or shear (added) */
    vbi_section *dyn0, *sta0; /* per site: 0 in the fields asked for, NaN in the others */
} modal_batch;

static void batch_free(modal_batch *mb)
{
    if (!mb)
        return;
    void *p[] = {mb->l_site, mb->l_next, mb->e_first, mb->it, mb->vs, mb->vd,   mb->sc,   mb->gs,
                 mb->gd,     mb->ps,     mb->pd, mb->cdot, mb->w, mb->a,    mb->d,
                 mb->pw,     mb->pa,     mb->pdot, mb->dyn0, mb->sta0};
    for (size_t i = 0; i < sizeof p / sizeof *p; i++)
        vbi_free(p[i]);
    vbi_free(mb);
}

/* Storage for n sites: up to n + 3 load lanes a row, (n + 3) / 4 chunks;
 * nel elements. */
static modal_batch *batch_alloc(int n, int k, int nfe, int nel)
{
    modal_batch *mb = vbi_calloc(1, sizeof *mb);
    if (!mb)
        return NULL;
    const size_t nn = (size_t)n, NL = nn + 3, ch = (nn + 3) / 4, kk = (size_t)k;
    mb->cap = n;
    mb->l_site = vbi_malloc(nn, sizeof(int));
    mb->l_next = vbi_malloc(nn, sizeof(int));
    mb->e_first = vbi_malloc((size_t)nel, sizeof(int));
    mb->it = vbi_malloc((size_t)nfe * 4 * NL, sizeof(double));
    mb->vs = vbi_malloc(4 * NL, sizeof(double));
    mb->vd = vbi_malloc(4 * NL, sizeof(double));
    mb->sc = vbi_malloc(16 * NL, sizeof(double));
    mb->gs = vbi_malloc(4 * NL, sizeof(double));
    mb->gd = vbi_malloc(4 * NL, sizeof(double));
    mb->ps = vbi_malloc(4 * nn, sizeof(lane_put));
    mb->pd = vbi_malloc(4 * nn, sizeof(lane_put));
    mb->cdot = vbi_malloc(ch * kk * 16, sizeof(double));
    mb->w = vbi_malloc(4 * ch, sizeof(double));
    mb->a = vbi_malloc(4 * ch, sizeof(double));
    mb->d = vbi_malloc(4 * ch, sizeof(double));
    mb->pw = vbi_malloc(nn, sizeof(lane_put));
    mb->pa = vbi_malloc(nn, sizeof(lane_put));
    mb->pdot = vbi_malloc(nn, sizeof(lane_put));
    mb->dyn0 = vbi_malloc(nn, sizeof(vbi_section));
    mb->sta0 = vbi_malloc(nn, sizeof(vbi_section));
    if (!mb->l_site || !mb->l_next || !mb->e_first || !mb->it || !mb->vs || !mb->vd || !mb->sc || !mb->gs ||
        !mb->gd || !mb->ps || !mb->pd || !mb->cdot || !mb->w || !mb->a || !mb->d || !mb->pw ||
        !mb->pa || !mb->pdot || !mb->dyn0 || !mb->sta0) {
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

/* A section with 0 in the fields asked for (bits 0..3 of f) and NaN in the others. */
static vbi_section section_template(int f)
{
    vbi_section v = {0, 0, 0, 0};
    solve_section_unasked(&v, f);
    return v;
}

/* The section operator's coefficients of field q (deflection N, slope dN,
 * moment Mk, shear Vk) on the element's four DOFs. */
static const double *section_coefficients(const vbi_section_op *op, int q)
{
    return q == 0 ? op->N : q == 1 ? op->dN : q == 2 ? op->Mk : op->Vk;
}

/* The dot-product chunks of the sites as they are now. */
static void batch_dot_lanes(vbi_sim *s, modal_batch *mb)
{
    const int k = s->k, ns = s->n_sites;
    int nw = 0, na = 0, nd = 0;
    /* the deflection and acceleration lanes are the same sites' N rows
     * when every site asks for both or neither */
    mb->wa = 1;
    for (int i = 0; i < ns; i++) {
        const site *st = &s->sites[i];
        const int f = st->fields;
        nw += (f & VBI_SECTION_DEFLECTION) != 0;
        na += (f & VBI_SECTION_ACCELERATION) != 0;
        nd += (f & (st->is_support ? VBI_SECTION_SHEAR : VBI_SECTION_MOMENT)) != 0;
        mb->wa &= !(f & VBI_SECTION_DEFLECTION) == !(f & VBI_SECTION_ACCELERATION);
    }
    const int most = nw > na ? (nw > nd ? nw : nd) : (na > nd ? na : nd);
    mb->nch = (most + 3) / 4;
    mb->rs = mb->wa ? 12 : 16;
    const int off_d = mb->wa ? 4 : 8;
    memset(mb->cdot, 0, sizeof(double) * (size_t)mb->nch * (size_t)k * (size_t)mb->rs);
    nw = na = nd = 0;
    for (int i = 0; i < ns; i++) {
        site *st = &s->sites[i];
        const int f = st->fields;
        const double *rn = st->mrow, *r1 = rn + (st->is_support ? 3 : 1) * k,
                     *r2 = rn + (st->is_support ? 4 : 2) * k;
        if (f & VBI_SECTION_DEFLECTION) {
            double *c = mb->cdot + (size_t)(nw / 4) * k * mb->rs + nw % 4;
            for (int j = 0; j < k; j++)
                c[(size_t)j * mb->rs] = rn[j];
            mb->pw[nw] = (lane_put){nw, &st->dyn.deflection};
            nw++;
        }
        if (f & VBI_SECTION_ACCELERATION) {
            double *c = mb->cdot + (size_t)(na / 4) * k * mb->rs + na % 4 + (mb->wa ? 0 : 4);
            for (int j = 0; j < k; j++)
                c[(size_t)j * mb->rs] = rn[j];
            mb->pa[na] = (lane_put){na, &st->acc};
            na++;
        }
        if (f & (st->is_support ? VBI_SECTION_SHEAR : VBI_SECTION_MOMENT)) {
            double *c = mb->cdot + (size_t)(nd / 4) * k * mb->rs + nd % 4 + off_d;
            for (int j = 0; j < k; j++) {
                c[(size_t)j * mb->rs] = r1[j];
                c[(size_t)j * mb->rs + 4] = r2[j];
            }
            mb->pdot[nd] = (lane_put){nd, st->is_support ? &st->dyn.shear : &st->dyn.moment};
            nd++;
        }
    }
    mb->nw = nw;
    mb->na = na;
    mb->nd = nd;
}

/* The load lanes and the section groups of the sites as they are now. */
static void batch_load_lanes(vbi_sim *s, modal_batch *mb)
{
    const int nfe = s->b->n_dofs, ns = s->n_sites, corr = s->static_correction;
    int nls = 0, need = 0;
    for (int i = 0; i < ns; i++)
        if (site_load_fields(s, &s->sites[i])) {
            mb->l_site[nls++] = i;
            need |= site_load_fields(s, &s->sites[i]);
        }
    /* each element's load sites, in lane order */
    for (int e = 0; e < s->b->n_elements; e++)
        mb->e_first[e] = -1;
    for (int l = nls - 1; l >= 0; l--) {
        const int e = s->sites[mb->l_site[l]].op.element;
        mb->l_next[l] = mb->e_first[e];
        mb->e_first[e] = l;
    }
    const int NL = (nls + 3) & ~3;
    mb->nls = nls;
    mb->NL = NL;
    memset(mb->it, 0, sizeof(double) * (size_t)nfe * 4 * (size_t)NL);
    for (int l = 0; l < nls; l++) {
        const site *st = &s->sites[mb->l_site[l]];
        for (int r = 0; r < 4; r++)
            for (int g = 0; g < nfe; g++)
                mb->it[(size_t)g * 4 * NL + (size_t)r * NL + l] = st->flex[(size_t)r * nfe + g];
    }
    mb->ng = mb->nps = mb->npd = 0;
    for (int q = 0; q < 4; q++) {
        if (!(need & (1 << q)))
            continue;
        const int gi = mb->ng++;
        mb->gq[gi] = q;
        double *sc = mb->sc + (size_t)gi * 4 * NL;
        memset(sc, 0, sizeof(double) * 4 * (size_t)NL);
        for (int l = 0; l < nls; l++) {
            site *st = &s->sites[mb->l_site[l]];
            const double *c = section_coefficients(&st->op, q);
            for (int r = 0; r < 4; r++)
                sc[(size_t)r * NL + l] = c[r];
            if ((st->fields >> 4) & (1 << q))
                mb->ps[mb->nps++] = (lane_put){gi * NL + l, solve_section_field_at(&st->sta, q)};
            if (corr && (st->fields & (1 << q)))
                mb->pd[mb->npd++] = (lane_put){gi * NL + l, solve_section_field_at(&st->dyn, q)};
        }
    }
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
    modal_batch *mb = batch_alloc(cap, s->k, s->b->n_dofs, s->b->n_elements);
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

/* vs += f F0, vd += f F on lanes q..q+3 (a load's terms of the load sums). */
static inline void add_load_sums(modal_batch *mb, int q, const solve_v4 *f, double F0, double F)
{
    solve_v4 x, y;
    solve_v4_get(&x, mb->vs + q);
    solve_v4_get(&y, mb->vd + q);
    x += *f * F0;
    y += *f * F;
    solve_v4_put(mb->vs + q, &x);
    solve_v4_put(mb->vd + q, &y);
}

/* The lanes of a step (modal_batch), in fours: with loads, the load sums of
 * every load lane, the loads in order (per load f = sum_i N_i row[dof_i]
 * from 0 in DOF order, then vs += f F0, vd += f F: solve_site_flex's sums)
 * and from them each section group's fields (sum_r c_r ks_r from 0, as
 * site_section; its moment and shear terms m_r (beta v) and alpha v of no
 * velocity are exact zeros, which leave a sum from +0 as it is); then the
 * modal dots of each chunk, one pass over the modes for all of them (per
 * lane sum_j c_j b_j from 0 in increasing j, the moment and shear as
 * sum_j (c1_j b_j + c2_j d_j): dot2_k's sums). Each lane the scalar path's
 * operations in its order, so either clone gives the same bits. */
VBI_CLONES
static void modal_lanes(const vbi_sim *s, modal_batch *mb, int loaded)
{
    const int k = s->k, NL = mb->NL, nl = 4 * NL;
    const solve_v4 zero = {0, 0, 0, 0};
    solve_v4 u, v, x, y;
    if (loaded) {
        for (int q = 0; q < nl; q += 4) {
            solve_v4_put(mb->vs + q, &zero);
            solve_v4_put(mb->vd + q, &zero);
        }
        for (int l = 0; l < s->n_on; l++) {
            const load_dofs *L = &s->ldofs[l];
            const double F0 = s->sloads[l].force, F = s->loads[l].force;
            if (L->n == 4) { /* an interior element: the four terms written out */
                const double *r0 = mb->it + (size_t)L->dof[0] * nl,
                             *r1 = mb->it + (size_t)L->dof[1] * nl,
                             *r2 = mb->it + (size_t)L->dof[2] * nl,
                             *r3 = mb->it + (size_t)L->dof[3] * nl;
                const double N0 = L->N[0], N1 = L->N[1], N2 = L->N[2], N3 = L->N[3];
                for (int q = 0; q < nl; q += 4) {
                    solve_v4 f = zero;
                    solve_v4_get(&u, r0 + q);
                    f += u * N0;
                    solve_v4_get(&u, r1 + q);
                    f += u * N1;
                    solve_v4_get(&u, r2 + q);
                    f += u * N2;
                    solve_v4_get(&u, r3 + q);
                    f += u * N3;
                    add_load_sums(mb, q, &f, F0, F);
                }
            } else {
                for (int q = 0; q < nl; q += 4) {
                    solve_v4 f = zero;
                    for (int i = 0; i < L->n; i++) {
                        solve_v4_get(&u, mb->it + (size_t)L->dof[i] * nl + q);
                        f += u * L->N[i];
                    }
                    add_load_sums(mb, q, &f, F0, F);
                }
            }
        }
        const int corr = s->static_correction;
        for (int gi = 0; gi < mb->ng; gi++)
            for (int l = 0; l < NL; l += 4) {
                const double *c = mb->sc + (size_t)gi * 4 * NL + l;
                solve_v4 gs = zero, gd = zero;
                for (int r = 0; r < 4; r++) {
                    solve_v4_get(&u, c + (size_t)r * NL);
                    solve_v4_get(&x, mb->vs + (size_t)r * NL + l);
                    gs += u * x;
                    if (corr) {
                        solve_v4_get(&y, mb->vd + (size_t)r * NL + l);
                        gd += u * y;
                    }
                }
                solve_v4_put(mb->gs + (size_t)gi * NL + l, &gs);
                solve_v4_put(mb->gd + (size_t)gi * NL + l, &gd);
            }
    }
    const double *qw = s->qw, *xdd = s->xdd, *qd = s->qd, *qa = s->qa;
    const int rs = mb->rs, oa = mb->wa ? 0 : 4, od = mb->wa ? 4 : 8;
    for (int ch = 0; ch < mb->nch; ch++) {
        const double *c = mb->cdot + (size_t)ch * k * rs;
        solve_v4 pw = zero, pa = zero, pd = zero;
        for (int j = 0; j < k; j++, c += rs) {
            solve_v4_get(&u, c);
            solve_v4_get(&v, c + oa);
            solve_v4_get(&x, c + od);
            solve_v4_get(&y, c + od + 4);
            pw += u * qw[j];
            pa += v * xdd[j];
            pd += x * qd[j] + y * qa[j];
        }
        solve_v4_put(mb->w + 4 * ch, &pw);
        solve_v4_put(mb->a + 4 * ch, &pa);
        solve_v4_put(mb->d + 4 * ch, &pd);
    }
}

/* Every site of a step in one call: the lanes (modal_lanes), each site's
 * response assembled from them as modal_site_response assembles it (the
 * fields asked for from 0, NaN in the others, the static parts and the
 * corrected dynamic parts from the section lanes, or from site_section
 * itself where a wheel is in the site's element, the modal dots added to
 * them) and cached (st->step), the asked ones copied out. */
static void modal_site_responses(vbi_sim *s, int n, const int *ids, vbi_section *dyn,
                                 vbi_section *sta, double *acc)
{
    modal_batch *mb = s->mbatch;
    if (!mb) /* no site yet: nothing to compute */
        return;
    if (s->sites_changed)
        batch_build(s);
    const int loaded = s->n_on > 0;
    modal_lanes(s, mb, loaded);
    for (int i = 0; i < s->n_sites; i++) {
        site *st = &s->sites[i];
        st->dyn = mb->dyn0[i];
        st->sta = mb->sta0[i];
        st->acc = NAN;
        st->step = s->step;
    }
    if (loaded) {
        for (int p = 0; p < mb->nps; p++)
            *mb->ps[p].dst = mb->gs[mb->ps[p].src];
        for (int p = 0; p < mb->npd; p++)
            *mb->pd[p].dst = mb->gd[mb->pd[p].src];
        /* a wheel in a load site's element: that site's sections by
         * site_section, which takes vbi_section_apply's element terms then
         * (once per element: the first of its loads) */
        const int NL = mb->NL, corr = s->static_correction;
        for (int i = 0; i < s->n_on; i++) {
            const int e = s->sloads[i].element;
            int seen = 0;
            for (int j = 0; j < i; j++)
                seen |= s->sloads[j].element == e;
            for (int l = seen ? -1 : mb->e_first[e]; l >= 0; l = mb->l_next[l]) {
                site *st = &s->sites[mb->l_site[l]];
                const int f = st->fields;
                double ks[4], kd[4];
                for (int r = 0; r < 4; r++) {
                    ks[r] = mb->vs[r * NL + l];
                    kd[r] = mb->vd[r * NL + l];
                }
                site_section(s->b, &st->op, ks, s->sloads, s->n_on, (f >> 4) & 15, &st->sta);
                if (corr)
                    site_section(s->b, &st->op, kd, s->loads, s->n_on, f & 15, &st->dyn);
            }
        }
    }
    for (int l = 0; l < mb->nw; l++)
        *mb->pw[l].dst += mb->w[mb->pw[l].src];
    for (int l = 0; l < mb->na; l++)
        *mb->pa[l].dst = mb->a[mb->pa[l].src];
    for (int l = 0; l < mb->nd; l++)
        *mb->pdot[l].dst += mb->d[mb->pdot[l].src];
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
 * so the state and responses are bitwise the composed path's. Four modes a
 * pass (solve_v4: each lane the same operations), the last k mod 4 one by
 * one. */
VBI_CLONES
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
    const solve_v4 f0 = {0, 0, 0, 0}; /* Phi^T F of no load */
    solve_v4 chk = f0;
    int j = 0;
    for (; j + 4 <= k; j += 4) {
        solve_v4 d, v, a, c, y;
        solve_v4_get(&d, x + j);
        solve_v4_get(&v, xd + j);
        solve_v4_get(&a, xdd + j);
        solve_v4_get(&c, b2xw + j);
        y = a0 * d + a2 * v + a + c * (a1 * d + v);
        solve_v4_get(&c, bdiag + j);
        y /= c;
        const solve_v4 dx = y - d;
        const solve_v4 acc = a0 * dx - a2 * v - a;
        const solve_v4 vel = a1 * dx - v;
        solve_v4_put(xn + j, &d);
        solve_v4_put(x + j, &y);
        solve_v4_put(xd + j, &vel);
        solve_v4_put(xdd + j, &acc);
        chk += (y - y) + (acc - acc);
        solve_v4_get(&c, ibw2 + j);
        const solve_v4 fs = f0 * c, w = y - corr * fs, wd = w + be * vel,
                       wa = acc + al * vel - uncorr * f0;
        solve_v4_put(phiF + j, &f0);
        solve_v4_put(phiFs + j, &fs);
        solve_v4_put(qw + j, &w);
        solve_v4_put(qd + j, &wd);
        solve_v4_put(qa + j, &wa);
    }
    int finite = chk[0] == 0 && chk[1] == 0 && chk[2] == 0 && chk[3] == 0;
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
