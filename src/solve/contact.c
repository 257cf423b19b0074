/* The tyre contacts and the compression-only active set.
 *
 * The tyre force of contact c is
 *   F_c = F0_c + k_t (w(x_c) + r(x_c) - z_a) + c_t (dw/dt + v dw/dx + v dr/dx - dz_a/dt)
 * (compression positive, F0_c the static axle load, v = dx_c/dt the axle's
 * instantaneous velocity from vbi_vehicle_motion, negative in -x, varying
 * under an acceleration or a speed profile), acting down on the deck
 * and up on the axle; under compression_only F_c = max(0, ...). With
 * r_c = [N_c; -e_a] (so r_c^T x = w_c - z_a) and Newmark's
 * xdot_{n+1} = a1 (x_{n+1} - x_n) - xdot_n, F_c = beta_c + g_c^T x_{n+1} with
 *   beta_c = F0 + k_t r + c_t v r' - c_t r_c^T (a1 x_n + xdot_n),
 *   g_c    = (k_t + a1 c_t) r_c + c_t v [N'_c; 0],
 * and each step solves (A0 + sum_active r_c g_c^T) x_{n+1} = b0 - sum r_c beta_c.
 * The low-rank contact terms are applied with the Sherman–Morrison–Woodbury
 * identity (Golub & Van Loan 2013, eq. 2.1.4) on the columns z_c = A0^{-1} r_c.
 * The tyre acts on the relative displacement and velocity only, so the
 * deck under the moving contact is differentiated once in time,
 * d/dt w(x_c(t), t) = dw/dt + v dw/dx: no v^2 d2w/dx2 or a dw/dx term, which
 * would come from a contact that follows the deck's acceleration (a wheel
 * rigidly on the deck); the acceleration enters through v(t) alone. */
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "common/alloc.h"
#include "solve/sim_internal.h"

vbi_status solve_contacts_setup(vbi_sim *s, vbi_error *err)
{
    int nc = 0;
    for (int i = 0; i < s->n_veh; i++)
        nc += s->veh[i]->params.n_axles;
    s->nc = nc;
    s->ct = vbi_calloc((size_t)nc, sizeof *s->ct);
    s->act = vbi_calloc((size_t)nc, sizeof *s->act);
    s->cap = vbi_calloc((size_t)nc * nc, sizeof *s->cap);
    s->capu = vbi_calloc((size_t)nc, sizeof *s->capu);
    s->cap_lm = vbi_calloc((size_t)nc * nc, sizeof *s->cap_lm);
    s->cap_piv = vbi_calloc((size_t)nc, sizeof *s->cap_piv);
    s->cap_act = vbi_calloc((size_t)nc, sizeof *s->cap_act);
    s->Vzinv = vbi_calloc((size_t)(s->nv > 0 ? s->nv : 1) * nc, sizeof(double));
    if (!s->ct || !s->act || !s->cap || !s->capu || !s->cap_lm || !s->cap_piv || !s->cap_act ||
        !s->Vzinv)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the contacts");
    const int cap = s->ops->contact_capacity(s);
    int g = 0;
    for (int i = 0; i < s->n_veh; i++) {
        const vbi_vehicle *v = s->veh[i];
        for (int a = 0; a < v->params.n_axles; a++, g++) {
            contact *c = &s->ct[g];
            const vbi_axle_params *ap = &v->params.axles[a];
            c->vehicle = i;
            c->axle = a;
            c->global_axle = g;
            c->dof = v->axle_dof[a] >= 0 ? s->nb + s->veh_off[i] + v->axle_dof[a] : -1;
            c->kt = ap->tyre_k;
            c->ct = ap->tyre_c;
            c->F0 = v->static_axle_load[a];
            c->offset = ap->x;
            c->velocity = 0; /* set by solve_contacts_locate */
            c->idx = vbi_malloc((size_t)cap, sizeof(int));
            c->h = vbi_malloc((size_t)cap, sizeof(double));
            c->dh = vbi_malloc((size_t)cap, sizeof(double));
            c->z = vbi_calloc((size_t)s->n, sizeof(double));
            if (!c->idx || !c->h || !c->dh || !c->z)
                return vbi_error_set(err, VBI_ENOMEM, "out of memory for the contacts");
            if (c->dof >= 0) {
                /* vehicle part of A0^{-1} r_c: -V^{-1} e_a, constant: z's
                 * vehicle part for good (the bridges write its bridge part) */
                double *col = s->Vzinv + (size_t)g * (s->nv > 0 ? s->nv : 1);
                col[c->dof - s->nb] = 1;
                LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', s->nv, 1, s->Vchol, s->nv, col, s->nv);
                for (int q = 0; q < s->nv; q++)
                    c->z[s->nb + q] = -col[q];
            }
        }
    }
    return s->ops->contacts_setup(s, err);
}

void solve_contacts_free(vbi_sim *s)
{
    if (s->ct)
        for (int i = 0; i < s->nc; i++) {
            vbi_free(s->ct[i].idx);
            vbi_free(s->ct[i].h);
            vbi_free(s->ct[i].dh);
            vbi_free(s->ct[i].z);
        }
    vbi_free(s->ct);
    vbi_free(s->act);
    vbi_free(s->cap);
    vbi_free(s->capu);
    vbi_free(s->cap_lm);
    vbi_free(s->cap_piv);
    vbi_free(s->cap_act);
    vbi_free(s->Vzinv);
}

vbi_status solve_contacts_locate(vbi_sim *s, double t, vbi_error *err)
{
    vbi_motion mo;
    int moved = -1; /* the vehicle whose motion at t is in mo (its axles are consecutive) */
    for (int i = 0; i < s->nc; i++) {
        contact *c = &s->ct[i];
        const vbi_vehicle_params *vp = &s->veh[c->vehicle]->params;
        if (c->vehicle != moved) {
            vbi_vehicle_motion(vp, s->b->length, t, &mo);
            moved = c->vehicle;
        }
        c->x = vbi_vehicle_axle_x(vp, mo.x, c->offset);
        c->velocity = mo.velocity;
        c->m = 0;
        /* the element under a wheel changes every few steps: walk from the last one */
        c->on_bridge = vbi_bridge_locate_near(s->b, c->x, +1, c->loc.element, &c->loc);
        if (c->on_bridge)
            s->ops->contact_vector(s, c);
        vbi_status st = vbi_road_eval(s->road, c->x, &c->rho, &c->drho);
        if (st)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road: axle %d is at x = %.6g m, outside the road profile "
                                 "(t = %.6g s)",
                                 i, c->x, t);
    }
    return VBI_OK;
}

int solve_contacts_initial(vbi_sim *s)
{
    int any_on = 0;
    for (int i = 0; i < s->nc; i++) {
        contact *ci = &s->ct[i];
        ci->beta = ci->F0 + ci->kt * ci->rho;
        const double F = ci->dof < 0 ? ci->F0 : ci->F0 + ci->kt * (ci->rho - s->x[ci->dof]);
        ci->active = s->linear_contact || ci->dof < 0 || F > 0;
        ci->force = ci->active ? F : 0;
        if (ci->on_bridge && ci->m)
            any_on = 1;
    }
    return any_on;
}

/* beta_c = F0 + kt r + ct v r' - ct r_c^T (a1 x_n + xdot_n) */
static double contact_beta(const vbi_sim *s, const contact *ci)
{
    double rel = 0;
    if (ci->ct > 0) {
        for (int p = 0; p < ci->m; p++)
            rel += ci->h[p] * (s->a1 * s->xn[ci->idx[p]] + s->xd[ci->idx[p]]);
        rel -= s->a1 * s->xn[ci->dof] + s->xd[ci->dof];
    }
    return ci->F0 + ci->kt * ci->rho + ci->ct * ci->velocity * ci->drho - ci->ct * rel;
}

int solve_contacts_load(vbi_sim *s)
{
    int na = 0;
    for (int i = 0; i < s->nc; i++) {
        contact *ci = &s->ct[i];
        if (ci->dof < 0) {
            for (int p = 0; p < ci->m; p++)
                s->b0[ci->idx[p]] -= ci->h[p] * ci->F0;
            continue;
        }
        s->b0[ci->dof] -= ci->F0;
        ci->beta = contact_beta(s, ci);
        if (ci->active)
            s->act[na++] = i;
    }
    return na;
}

/* z's vehicle part is constant (solve_contacts_setup); its bridge part is
 * zero (calloc) until the bridge is live. bridge_done: the bridge parts are
 * solved already (bridge_fast_ops.solve_with_columns). */
void solve_contacts_columns(vbi_sim *s, int bridge_done)
{
    if (s->bridge_live && !bridge_done)
        s->ops->contact_columns(s);
}

/* Bridge contact-vector dot product with the bridge part of v. */
static double hdot(const contact *c, const double *h, const double *v)
{
    double sdot = 0;
    if (c->idx_identity) { /* modal: every coordinate, in order (four a pass) */
        int i = 0;
        for (; i + 4 <= c->m; i += 4) {
            sdot += h[i] * v[i];
            sdot += h[i + 1] * v[i + 1];
            sdot += h[i + 2] * v[i + 2];
            sdot += h[i + 3] * v[i + 3];
        }
        for (; i < c->m; i++)
            sdot += h[i] * v[i];
    } else
        for (int i = 0; i < c->m; i++)
            sdot += h[i] * v[c->idx[i]];
    return sdot;
}

/* g_c^T v for a tyre contact (an empty contact vector's dot product is 0). */
static inline double gdot(const vbi_sim *s, const contact *c, const double *v)
{
    const double kh = c->kt + s->a1 * c->ct;
    double g = kh * ((c->m ? hdot(c, c->h, v) : 0.0) - v[c->dof]);
    if (c->ct > 0 && c->m)
        g += c->ct * c->velocity * hdot(c, c->dh, v);
    return g;
}

/* Contacts a and b = a + 1 as a pair whose contact vectors lie side by side
 * this step (contact.h2, set up by the modal path): both on the bridge
 * (their h, and so h2, made this step) and without tyre damping (gdot's
 * slope term). */
static inline int pair_ready(const vbi_sim *s, int a, int b)
{
    const contact *ca = &s->ct[a], *cb = &s->ct[b];
    return b == a + 1 && !(a & 1) && ca->h2 && cb->h2 && ca->m && cb->m && ca->ct == 0 &&
           cb->ct == 0;
}

/* hdot of both contacts of a pair with v, as lanes of one pass over h2:
 * each lane hdot's sum (from 0, in index order), so the same bits. */
static void hdot_pair(int k, const double *h2, const double *v, double out[2])
{
    solve_v2 p = {0, 0};
    for (int i = 0; i < k; i++)
        p += solve_v2_load(h2 + 2 * i) * v[i];
    out[0] = p[0];
    out[1] = p[1];
}

/* hdot_pair with v and with w in one pass. */
static void hdot_pair2(int k, const double *h2, const double *v, const double *w, double ov[2],
                       double ow[2])
{
    solve_v2 p = {0, 0}, q = p;
    for (int i = 0; i < k; i++) {
        const solve_v2 h = solve_v2_load(h2 + 2 * i);
        p += h * v[i];
        q += h * w[i];
    }
    ov[0] = p[0];
    ov[1] = p[1];
    ow[0] = q[0];
    ow[1] = q[1];
}

/* gdot of a contact of a ready pair from its hdot hd with v (no slope term). */
static inline double gdot_of(const vbi_sim *s, const contact *c, double hd, const double *v)
{
    const double kh = c->kt + s->a1 * c->ct;
    return kh * (hd - v[c->dof]);
}

/* The contact force for state x (compression positive, before clamping). */
static double contact_force(const vbi_sim *s, const contact *c, const double *x)
{
    if (c->dof < 0)
        return c->F0;
    return c->beta + gdot(s, c, x);
}

/* Solve A x = b for a small dense system (order = wheels in contact, a
 * handful): Gaussian elimination with partial pivoting (Golub & Van Loan
 * 2013, Alg. 3.4.1), split into the elimination of A (small_factor: U in
 * A's upper triangle, the row swaps in piv, the multipliers of step k in
 * column k of lm, at their rows' positions in that step) and its replay on
 * b (small_apply), so that a matrix that stays the same is eliminated once;
 * b sees the same operations in the same order either way. Written out
 * because at this size a LAPACK call costs more in overhead than the
 * arithmetic. small_factor returns -1 if A is singular. */
static void swap_rows(int n, double *A, int k, int p)
{
    for (int j = 0; j < n; j++) {
        const double t = A[k + (size_t)j * n];
        A[k + (size_t)j * n] = A[p + (size_t)j * n];
        A[p + (size_t)j * n] = t;
    }
}

/* small_factor's steps for n = 2 (two wheels, the common case), written out. */
static int small_factor2(double *A, int *piv, double *lm)
{
    const int p = fabs(A[1]) > fabs(A[0]) ? 1 : 0;
    if (!(fabs(A[p]) > 0))
        return -1;
    piv[0] = p;
    if (p != 0)
        swap_rows(2, A, 0, 1);
    const double l = A[1] / A[0];
    A[3] -= l * A[2];
    lm[1] = l;
    if (!(fabs(A[3]) > 0))
        return -1;
    piv[1] = 1;
    return 0;
}

static int small_factor(int n, double *A, int *piv, double *lm)
{
    if (n == 2)
        return small_factor2(A, piv, lm);
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(A[i + (size_t)k * n]) > fabs(A[p + (size_t)k * n]))
                p = i;
        if (!(fabs(A[p + (size_t)k * n]) > 0))
            return -1;
        piv[k] = p;
        if (p != k)
            swap_rows(n, A, k, p);
        for (int i = k + 1; i < n; i++) {
            const double l = A[i + (size_t)k * n] / A[k + (size_t)k * n];
            for (int j = k + 1; j < n; j++)
                A[i + (size_t)j * n] -= l * A[k + (size_t)j * n];
            lm[i + (size_t)k * n] = l;
        }
    }
    return 0;
}

static void small_apply(int n, const double *A, const int *piv, const double *lm, double *b)
{
    if (n == 2) { /* the steps below for two wheels, written out (piv[1] is 1) */
        if (piv[0] != 0) {
            const double t = b[0];
            b[0] = b[1];
            b[1] = t;
        }
        b[1] -= lm[1] * b[0];
        b[1] = b[1] / A[3];
        double t = b[0];
        t -= A[2] * b[1];
        b[0] = t / A[0];
        return;
    }
    for (int k = 0; k < n; k++) {
        if (piv[k] != k) {
            const double t = b[k];
            b[k] = b[piv[k]];
            b[piv[k]] = t;
        }
        for (int i = k + 1; i < n; i++)
            b[i] -= lm[i + (size_t)k * n] * b[k];
    }
    for (int k = n - 1; k >= 0; k--) {
        double t = b[k];
        for (int j = k + 1; j < n; j++)
            t -= A[k + (size_t)j * n] * b[j];
        b[k] = t / A[k + (size_t)k * n];
    }
}

/* Whether the eliminated capacitance of the last solve serves the active
 * set act[0..na) now: with every active wheel off the bridge (empty
 * contact vector) its entries (p == q) + g_p . z_q are
 * (p == q) - (k_t + a1 c_t)_p z_q[axle_p], which depend on the set alone
 * (z's vehicle part is constant), so on the approach a set that does not
 * change is eliminated once. Not on the plain path (solve_plain_steps),
 * which the tests hold it against. */
static int capacitance_kept(const vbi_sim *s, int na)
{
    if (s->plain || !s->cap_kept || s->cap_na != na)
        return 0;
    for (int p = 0; p < na; p++)
        if (s->cap_act[p] != s->act[p] || s->ct[s->act[p]].m != 0)
            return 0;
    return 1;
}

/* x[i] -= z[i] u for i in [lo, n), two at a time (solve_v2). */
static inline void axpy_minus(int lo, int n, const double *restrict z, double u,
                              double *restrict x)
{
    int i = lo;
    for (; i + 2 <= n; i += 2)
        solve_v2_store(x + i, solve_v2_load(x + i) - solve_v2_load(z + i) * u);
    for (; i < n; i++)
        x[i] -= z[i] * u;
}

/* x[i] = (y[i] - z[i] u) - w[i] v for i in [lo, n) (y may be x): two
 * axpy_minus in one pass, each element's operations in their order. */
static inline void axpy2_minus(int lo, int n, const double *y, const double *z, double u,
                               const double *w, double v, double *x)
{
    int i = lo;
    for (; i + 2 <= n; i += 2)
        solve_v2_store(x + i, (solve_v2_load(y + i) - solve_v2_load(z + i) * u) -
                                  solve_v2_load(w + i) * v);
    for (; i < n; i++)
        x[i] = (y[i] - z[i] * u) - w[i] * v;
}

/* Solve with the active set in s->act[0..na): x = w - Z_S (I + G^T Z_S)^{-1} G^T w,
 * w = y - Z_S beta_S. */
static vbi_status solve_active(vbi_sim *s, int na, double *x)
{
    const int n = s->n, lo = solve_first_live(s);
    /* restrict: the columns never overlap the state, so the loops vectorise */
    double *restrict xr = x;
    if (na == 2) /* the copy and both corrections in one pass, in the order below */
        axpy2_minus(lo, n, s->y, s->ct[s->act[0]].z, s->ct[s->act[0]].beta,
                    s->ct[s->act[1]].z, s->ct[s->act[1]].beta, xr);
    else {
        memcpy(x + lo, s->y + lo, sizeof(double) * (size_t)(n - lo));
        for (int p = 0; p < na; p++) {
            const contact *c = &s->ct[s->act[p]];
            axpy_minus(lo, n, c->z, c->beta, xr);
        }
    }
    if (na == 0)
        return VBI_OK;
    const int pair = na == 2 && pair_ready(s, s->act[0], s->act[1]);
    const contact *c0 = &s->ct[s->act[0]], *c1 = &s->ct[s->act[1 % na]];
    if (pair) { /* the four entries below from two passes over the pair's h2 */
        double d0[2], d1[2];
        hdot_pair2(c0->m, c0->h2, c0->z, c1->z, d0, d1);
        s->cap[0] = 1 + gdot_of(s, c0, d0[0], c0->z);
        s->cap[1] = 0 + gdot_of(s, c1, d0[1], c0->z);
        s->cap[2] = 0 + gdot_of(s, c0, d1[0], c1->z);
        s->cap[3] = 1 + gdot_of(s, c1, d1[1], c1->z);
        s->cap_kept = 0;
        if (small_factor(na, s->cap, s->cap_piv, s->cap_lm) != 0)
            return VBI_ECONTACT;
    } else if (!capacitance_kept(s, na)) {
        int off = 1;
        for (int p = 0; p < na; p++) {
            const contact *cp = &s->ct[s->act[p]];
            off &= cp->m == 0;
            for (int q = 0; q < na; q++)
                s->cap[p + (size_t)q * na] = (p == q) + gdot(s, cp, s->ct[s->act[q]].z);
        }
        s->cap_kept = 0;
        if (small_factor(na, s->cap, s->cap_piv, s->cap_lm) != 0)
            return VBI_ECONTACT;
        s->cap_kept = off;
        s->cap_na = na;
        memcpy(s->cap_act, s->act, sizeof(int) * (size_t)na);
    }
    if (pair) {
        double d[2];
        hdot_pair(c0->m, c0->h2, x, d);
        s->capu[0] = gdot_of(s, c0, d[0], x);
        s->capu[1] = gdot_of(s, c1, d[1], x);
    } else
        for (int p = 0; p < na; p++)
            s->capu[p] = gdot(s, &s->ct[s->act[p]], x);
    small_apply(na, s->cap, s->cap_piv, s->cap_lm, s->capu);
    if (na == 2)
        axpy2_minus(lo, n, xr, s->ct[s->act[0]].z, s->capu[0], s->ct[s->act[1]].z, s->capu[1],
                    xr);
    else
        for (int q = 0; q < na; q++)
            axpy_minus(lo, n, s->ct[s->act[q]].z, s->capu[q], xr);
    return VBI_OK;
}

/* One pass over the wheels: every wheel whose state contradicts its force
 * changes at once; should that cycle (each pass changes at least one wheel),
 * the second half of the budget changes only the most violated wheel per
 * pass, which cannot cycle between the same two sets. Returns whether a
 * wheel changed. */
static int update_active_set(vbi_sim *s, int one_at_a_time)
{
    int worst = -1;
    double worst_f = 0;
    int changed = 0;
    for (int i = 0; i < s->nc; i++) { /* the forces first: a ready pair's in one pass */
        contact *ci = &s->ct[i];
        if (ci->dof < 0)
            continue;
        if (i + 1 < s->nc && pair_ready(s, i, i + 1)) {
            double d[2];
            hdot_pair(ci->m, ci->h2, s->x, d);
            ci->trial = ci->beta + gdot_of(s, ci, d[0], s->x);
            ci[1].trial = ci[1].beta + gdot_of(s, &ci[1], d[1], s->x);
            i++;
            continue;
        }
        ci->trial = contact_force(s, ci, s->x);
    }
    for (int i = 0; i < s->nc; i++) {
        contact *ci = &s->ct[i];
        if (ci->dof < 0)
            continue;
        const double f = ci->trial;
        const int want = f > 0;
        if (want == ci->active)
            continue;
        changed = 1;
        if (!one_at_a_time)
            ci->active = want;
        else if (fabs(f) > worst_f || worst < 0) {
            worst = i;
            worst_f = fabs(f);
        }
    }
    if (changed && one_at_a_time)
        s->ct[worst].active = !s->ct[worst].active;
    return changed;
}

vbi_status solve_contacts_settle(vbi_sim *s, int na, double t, vbi_error *err)
{
    const int vehicles_on = solve_vehicles_on(s);
    s->trial_valid = 0;
    for (int iter = 0;;) {
        if (solve_active(s, na, s->x) != VBI_OK)
            return vbi_error_set(err, VBI_ECONTACT,
                                 "contact: singular contact system at step %ld (t = %.6g s)",
                                 s->step, t);
        if (!vehicles_on || s->linear_contact)
            return VBI_OK;
        if (!update_active_set(s, iter >= VBI_CONTACT_MAX_ITER(s->nc) / 2)) {
            s->trial_valid = 1; /* the check's forces are those of the final state */
            return VBI_OK;
        }
        na = 0;
        for (int i = 0; i < s->nc; i++)
            if (s->ct[i].dof >= 0 && s->ct[i].active)
                s->act[na++] = i;
        if (++iter > VBI_CONTACT_MAX_ITER(s->nc))
            return vbi_error_set(err, VBI_ECONTACT,
                                 "contact: the set of wheels in contact did not settle at "
                                 "step %ld (t = %.6g s) after %d iterations; try a smaller "
                                 "analysis.dt",
                                 s->step, t, iter);
    }
}

void solve_contacts_forces(vbi_sim *s, int vehicles_on)
{
    for (int i = 0; i < s->nc; i++) {
        contact *ci = &s->ct[i];
        if (!vehicles_on) {
            ci->m = 0;
            ci->on_bridge = 0;
            ci->force = 0;
            continue;
        }
        if (s->linear_contact || ci->dof < 0)
            ci->force = contact_force(s, ci, s->x);
        else if (s->trial_valid)
            ci->force = ci->active ? ci->trial : 0;
        else
            ci->force = ci->active ? contact_force(s, ci, s->x) : 0;
    }
}
