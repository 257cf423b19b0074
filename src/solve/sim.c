/* The coupled stepper: Newmark average acceleration on
 * [bridge coordinates; vehicle DOFs], the bridge behind its table of
 * operations (bridge_fem.c, bridge_modal.c), the contacts in contact.c.
 *
 * A0 = K + a1 C + a0 M is constant and block-diagonal in bridge and
 * vehicles, factored once; each step solves
 * (A0 + sum_active r_c g_c^T) x_{n+1} = b0 - sum r_c beta_c (contact.c), so
 * the fem path costs (contacts + 1) banded solves per step, O(n), and the
 * modal path O(k) -- every coordinate is still coupled to the vehicle every
 * step. Newmark (1959), average acceleration: a0 = 4/dt^2, a1 = 2/dt,
 * a2 = 4/dt. */
#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "solve/sim_internal.h"

int solve_plain_steps = 0;

/* Time at which the last axle of the last vehicle leaves the bridge. */
double solve_exit_time(const vbi_case *c, double L)
{
    double t = 0;
    for (int i = 0; i < c->n_vehicles; i++)
        t = fmax(t, vbi_vehicle_exit_time(&c->vehicles[i], L));
    return t;
}

void vbi_sim_destroy(vbi_sim *s)
{
    if (!s)
        return;
    if (s->ops)
        s->ops->release(s);
    for (int i = 0; i < s->n_veh; i++)
        vbi_vehicle_destroy(s->veh[i]);
    vbi_free(s->Mv);
    vbi_free(s->Cv);
    vbi_free(s->Kv);
    vbi_free(s->Vchol);
    vbi_free(s->Vinv);
    solve_contacts_free(s);
    double *vec[] = {s->x, s->xd, s->xdd, s->xn, s->b0, s->y, s->w, s->t1, s->t2,
                     s->phiF, s->phiFs, s->qw, s->qd, s->qa, s->force_view, s->F0_view, s->rhs};
    for (size_t i = 0; i < sizeof vec / sizeof *vec; i++)
        vbi_free(vec[i]);
    if (s->sites)
        for (int i = 0; i < s->n_sites; i++) {
            vbi_free(s->sites[i].mrow);
            vbi_free(s->sites[i].flex);
        }
    vbi_free(s->sites);
    vbi_free(s->on);
    vbi_free(s->on_view);
    vbi_free(s->lost_view);
    vbi_free(s->veh_view);
    vbi_free(s->loads);
    vbi_free(s->sloads);
    vbi_free(s->ldofs);
    vbi_road_destroy(s->own_road);
    vbi_model_destroy(s->own_model);
    vbi_free(s);
}

/* ---- set-up -------------------------------------------------------------------- */

static vbi_status setup_vehicles(vbi_sim *s, vbi_error *err)
{
    const vbi_case *c = s->c;
    int nv = 0;
    s->f_vehicle_max = 0;
    for (int i = 0; i < c->n_vehicles; i++) {
        vbi_status st = vbi_vehicle_create(&c->vehicles[i], &s->veh[i], err);
        if (st)
            return solve_prefix_vehicle_error(&c->vehicles[i], err, st);
        s->n_veh++;
        s->veh_off[i] = nv;
        nv += s->veh[i]->n_dofs;
        for (int k = 0; k < s->veh[i]->n_dofs; k++)
            s->f_vehicle_max = fmax(s->f_vehicle_max, s->veh[i]->freq_hz[k]);
        for (int b = 0; b < s->veh[i]->params.n_bodies; b++)
            s->inertial |= s->veh[i]->params.bodies[b].height > 0 && s->veh[i]->pitch_dof[b] >= 0;
    }
    s->nv = nv;
    return VBI_OK;
}

/* The vehicles' global M, C, K and the inverse of their Newmark operator. */
static vbi_status setup_vehicle_operator(vbi_sim *s, vbi_error *err)
{
    const int nv = s->nv;
    const size_t nn = nv > 0 ? (size_t)nv * (size_t)nv : 1;
    s->Mv = vbi_calloc(nn, sizeof(double));
    s->Cv = vbi_calloc(nn, sizeof(double));
    s->Kv = vbi_calloc(nn, sizeof(double));
    s->Vchol = vbi_calloc(nn, sizeof(double));
    if (!s->Mv || !s->Cv || !s->Kv || !s->Vchol)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the vehicle operators");
    for (int i = 0; i < s->n_veh; i++) {
        const vbi_vehicle *v = s->veh[i];
        const int o = s->veh_off[i], m = v->n_dofs;
        for (int q = 0; q < m; q++)
            for (int p = 0; p < m; p++) {
                const size_t g = (size_t)(o + p) + (size_t)(o + q) * nv, l = p + (size_t)q * m;
                s->Mv[g] = v->M[l];
                s->Cv[g] = v->C[l];
                s->Kv[g] = v->K[l];
            }
    }
    for (size_t i = 0; i < nn; i++)
        s->Vchol[i] = s->Kv[i] + s->a1 * s->Cv[i] + s->a0 * s->Mv[i];
    if (nv > 0 && LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', nv, s->Vchol, nv) != 0)
        return vbi_error_set(err, VBI_ENOTPOSDEF,
                             "vehicle: the vehicle Newmark operator is not positive definite");
    /* The vehicle blocks are small (a few tens of DOFs at most), so the
     * inverse is formed once and applied as a matrix-vector product: a
     * LAPACK call per step would cost more in call overhead than in flops. */
    s->Vinv = vbi_malloc(nn, sizeof(double));
    if (!s->Vinv)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the vehicle operators");
    memcpy(s->Vinv, s->Vchol, nn * sizeof(double));
    if (nv > 0 && LAPACKE_dpotri_work(LAPACK_COL_MAJOR, 'U', nv, s->Vinv, nv) != 0)
        return vbi_error_set(err, VBI_ENOTPOSDEF,
                             "vehicle: the vehicle Newmark operator is not positive definite");
    for (int q = 0; q < nv; q++) /* dpotri fills the upper triangle only */
        for (int p = q + 1; p < nv; p++)
            s->Vinv[p + (size_t)q * nv] = s->Vinv[q + (size_t)p * nv];
    return VBI_OK;
}

static vbi_status alloc_state(vbi_sim *s, vbi_error *err)
{
    const size_t n = (size_t)s->n, nc = (size_t)(s->nc > 0 ? s->nc : 1),
                 k = (size_t)(s->k > 0 ? s->k : 1);
    double **vn[] = {&s->x, &s->xd, &s->xdd, &s->xn, &s->b0, &s->y, &s->w, &s->t1, &s->t2};
    double **vk[] = {&s->phiF, &s->phiFs, &s->qw, &s->qd, &s->qa};
    int ok = 1;
    for (size_t i = 0; i < sizeof vn / sizeof *vn; i++)
        ok &= (*vn[i] = vbi_calloc(n, sizeof(double))) != NULL;
    for (size_t i = 0; i < sizeof vk / sizeof *vk; i++)
        ok &= (*vk[i] = vbi_calloc(k, sizeof(double))) != NULL;
    s->loads = vbi_calloc(nc, sizeof *s->loads);
    s->sloads = vbi_calloc(nc, sizeof *s->sloads);
    s->ldofs = vbi_calloc(nc, sizeof *s->ldofs);
    s->on = vbi_calloc(nc, sizeof *s->on);
    s->force_view = vbi_calloc(nc, sizeof(double));
    s->F0_view = vbi_calloc(nc, sizeof(double));
    s->on_view = vbi_calloc(nc, sizeof(int));
    s->lost_view = vbi_calloc(nc, sizeof(int));
    s->veh_view = vbi_calloc(nc, sizeof(int));
    s->rhs = vbi_calloc((size_t)s->b->n_dofs, sizeof(double));
    if (!ok || !s->loads || !s->sloads || !s->ldofs || !s->on || !s->force_view || !s->F0_view ||
        !s->on_view || !s->lost_view || !s->veh_view || !s->rhs)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the integrator state");
    for (int i = 0; i < s->nc; i++) {
        s->F0_view[i] = s->ct[i].F0;
        s->veh_view[i] = s->ct[i].vehicle;
    }
    return VBI_OK;
}

/* The case checks a run needs beyond the config's own: modes, points, steps. */
static vbi_status check_case(vbi_sim *s, const vbi_model *model, vbi_error *err)
{
    const vbi_case *c = s->c;
    const vbi_analysis_params *an = &c->analysis;
    if (s->modal) {
        s->k = solve_modes_used(c, model, s->f_vehicle_max);
        if (s->k > s->md->count)
            return vbi_error_set(err, VBI_EINVAL,
                                 "analysis.modes: %d modes asked for, but the bridge model has "
                                 "only %d DOFs",
                                 s->k, s->md->count);
        s->nb = s->k;
    } else {
        s->nb = s->b->n_dofs;
    }
    s->n = s->nb + s->nv;
    const double L = s->b->length;
    s->daf_x = isnan(an->daf_point) ? c->bridge.span_length[0] / 2 : an->daf_point;
    if (!(s->daf_x >= 0 && s->daf_x <= L))
        return vbi_error_set(err, VBI_EINVAL,
                             "analysis.daf_point: must lie on the bridge, 0 to %.17g m (got "
                             "%.17g)",
                             L, s->daf_x);
    for (int i = 0; i < an->n_points; i++)
        if (!(an->points[i] >= 0 && an->points[i] <= L))
            return vbi_error_set(err, VBI_EINVAL,
                                 "output.points.%d: must lie on the bridge, 0 to %.17g m (got "
                                 "%.17g)",
                                 i, L, an->points[i]);
    for (int i = 0; i < c->n_vehicles; i++) {
        char key[64];
        vbi_status st = vbi_vehicle_motion_check(&c->vehicles[i], L, key, sizeof key, err);
        if (st) {
            const char *vk = c->vehicles[i].key[0] ? c->vehicles[i].key : "vehicle";
            vbi_error_prefix(err, "%s.%s: ", vk, key);
            return st;
        }
    }
    const double t_exit = solve_exit_time(c, L);
    const double t_end = t_exit + an->free_vibration;
    const double steps_f = ceil(t_end / s->dt - 1e-9);
    if (!(steps_f >= 1) || steps_f > (double)VBI_MAX_STEPS)
        return vbi_error_set(err, VBI_EINVAL,
                             "analysis.dt: %.6g s over %.6g s makes %.6g steps; the limit is %ld",
                             s->dt, t_end, steps_f, VBI_MAX_STEPS);
    s->n_steps = (long)steps_f;
    s->n_exit = (long)ceil(t_exit / s->dt - 1e-9);
    return VBI_OK;
}

/* The on-bridge wheel loads of the step (dynamic and static) and the
 * per-contact views. */
static void prepare_loads(vbi_sim *s)
{
    int n_on = 0;
    for (int i = 0; i < s->nc; i++) {
        const contact *ci = &s->ct[i];
        s->force_view[i] = ci->force;
        s->on_view[i] = ci->on_bridge;
        s->lost_view[i] = !ci->active && ci->dof >= 0;
        if (!ci->on_bridge)
            continue;
        s->on[n_on] = i;
        s->loads[n_on].element = s->sloads[n_on].element = ci->loc.element;
        s->loads[n_on].s = s->sloads[n_on].s = ci->loc.s;
        s->loads[n_on].force = -ci->force;
        s->sloads[n_on].force = -ci->F0;
        s->loads[n_on].N[0] = s->sloads[n_on].N[0] = ci->loc.N[0];
        s->loads[n_on].N[1] = s->sloads[n_on].N[1] = ci->loc.N[1];
        load_dofs *ld = &s->ldofs[n_on];
        const int *dofs = ci->loc.dofs;
        if ((dofs[0] | dofs[1] | dofs[2] | dofs[3]) >= 0) { /* four free DOFs: all of them */
            ld->n = 4;
            memcpy(ld->dof, dofs, sizeof ld->dof);
            memcpy(ld->N, ci->loc.N, sizeof ld->N);
        } else {
            ld->n = 0;
            for (int k = 0; k < 4; k++)
                if (dofs[k] >= 0) {
                    ld->dof[ld->n] = dofs[k];
                    ld->N[ld->n++] = ci->loc.N[k];
                }
        }
        n_on++;
    }
    s->n_on = n_on;
}

/* The loads and views of the step and the shared response vectors. */
static void prepare_responses(vbi_sim *s)
{
    prepare_loads(s);
    /* the shared vectors of the site responses, which are all zero (and not
     * computed) until a wheel has reached the bridge */
    if (s->bridge_live)
        s->ops->prepare_responses(s);
}

/* The inertial pitching moments of the vehicles' accelerations at t (m a h
 * on each body with a height: vbi_vehicle_inertial_loads) added to the
 * vehicle part fv of a load vector. Nothing for vehicles without heights. */
static void add_inertial_loads(const vbi_sim *s, double t, double *fv)
{
    if (!s->inertial)
        return;
    for (int i = 0; i < s->n_veh; i++) {
        const vbi_vehicle *v = s->veh[i];
        int any = 0;
        for (int b = 0; b < v->params.n_bodies; b++)
            any |= v->params.bodies[b].height > 0 && v->pitch_dof[b] >= 0;
        if (!any)
            continue;
        vbi_motion m;
        vbi_vehicle_motion(&v->params, s->b->length, t, &m);
        vbi_vehicle_inertial_loads(v, m.path_acceleration, fv + s->veh_off[i]);
    }
}

/* Initial state: vehicles at rest in static equilibrium on the road at
 * their start positions, the bridge at rest and undeformed; if a vehicle
 * already stands on the bridge, the bridge's initial acceleration
 * M u'' = -sum N^T F. */
static vbi_status initial_state(vbi_sim *s, vbi_error *err)
{
    vbi_status st = solve_contacts_locate(s, 0.0, err);
    if (st)
        return st;
    if (s->nv > 0) {
        double *Kt = vbi_malloc((size_t)s->nv * s->nv, sizeof(double));
        if (!Kt)
            return vbi_error_set(err, VBI_ENOMEM, "out of memory for the initial equilibrium");
        memcpy(Kt, s->Kv, sizeof(double) * (size_t)s->nv * s->nv);
        double *rhs = s->x + s->nb;
        for (int i = 0; i < s->nc; i++) {
            const contact *ci = &s->ct[i];
            if (ci->dof < 0)
                continue;
            const int q = ci->dof - s->nb;
            Kt[q + (size_t)q * s->nv] += ci->kt;
            rhs[q] += ci->kt * ci->rho;
        }
        /* a vehicle accelerating from t = 0 starts in equilibrium under its
         * inertial pitching moments too (the steady pitch of braking) */
        add_inertial_loads(s, 0.0, rhs);
        lapack_int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', s->nv, Kt, s->nv);
        if (info == 0)
            LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', s->nv, 1, Kt, s->nv, rhs, s->nv);
        vbi_free(Kt);
        if (info != 0)
            return vbi_error_set(err, VBI_ENOTPOSDEF, "vehicle: no static equilibrium on the road");
    }
    s->bridge_live = solve_contacts_initial(s);
    s->bridge_live |= s->plain;
    if (s->bridge_live) {
        for (int i = 0; i < s->nc; i++) {
            const contact *ci = &s->ct[i];
            for (int p = 0; p < ci->m; p++)
                s->xdd[ci->idx[p]] -= ci->h[p] * ci->force;
        }
        st = s->ops->initial_acceleration(s, err);
        if (st)
            return st;
    }
    prepare_responses(s);
    /* xn = x at the start of every composed step: step_update keeps it so */
    memcpy(s->xn, s->x, sizeof(double) * (size_t)s->n);
    return VBI_OK;
}

static vbi_status sim_setup(vbi_sim *s, const vbi_model *model, const vbi_road *road,
                            vbi_error *err)
{
    const vbi_case *c = s->c;
    vbi_status st;
    if (c->n_vehicles < 1)
        return vbi_error_set(err, VBI_EINVAL,
                             "vehicle: a run needs a vehicle (\"vehicle\" or \"vehicles\")");
    const vbi_analysis_params *an = &c->analysis;
    s->dt = an->dt;
    s->a0 = 4 / (s->dt * s->dt);
    s->a1 = 2 / s->dt;
    s->a2 = 4 / s->dt;
    s->modal = an->solver == VBI_SOLVER_MODAL;
    s->ops = s->modal ? &solve_bridge_modal : &solve_bridge_fem;
    s->plain = solve_plain_steps;
    s->fast = s->plain ? NULL : s->modal ? &solve_bridge_modal_fast : &solve_bridge_fem_fast;
    s->static_correction = an->static_correction;
    s->linear_contact = an->contact == VBI_CONTACT_LINEAR;
    if (!model) {
        if ((st = vbi_model_for_case(c, 0, &s->own_model, err)))
            return st;
        model = s->own_model;
    }
    s->b = model->bridge;
    s->md = model->modes;
    if ((st = setup_vehicles(s, err)) || (st = check_case(s, model, err)))
        return st;
    if (!road) {
        double x0, x1;
        if ((st = vbi_case_road_range(c, &x0, &x1, err)) ||
            (st = vbi_road_create(&c->road, x0, x1, &s->own_road, err)))
            return st;
        road = s->own_road;
    }
    s->road = road;
    if ((st = setup_vehicle_operator(s, err)) || (st = s->ops->setup(s, err)) ||
        (st = solve_contacts_setup(s, err)) || (st = alloc_state(s, err)))
        return st;
    return initial_state(s, err);
}

vbi_status vbi_sim_create(const vbi_case *c, const vbi_model *model, const vbi_road *road,
                          vbi_sim **out, vbi_error *err)
{
    *out = NULL;
    vbi_sim *s = vbi_calloc(1, sizeof *s);
    if (!s)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the integrator");
    s->c = c;
    vbi_status st = sim_setup(s, model, road, err);
    if (st) {
        vbi_sim_destroy(s);
        return st;
    }
    *out = s;
    return VBI_OK;
}

/* ---- one step -------------------------------------------------------------------- */

/* b0 = history terms of bridge and vehicles (the loads follow in contact.c).
 * No clearing pass: the bridge's history writes every bridge entry (and
 * until the bridge is live they are zero and nothing writes them), and the
 * vehicle rows below are summed from 0 in registers; only with no vehicle
 * terms is the vehicle part cleared. */
static void step_rhs(vbi_sim *s, double t, int vehicles_on)
{
    if (s->bridge_live)
        s->ops->history(s, s->xn, s->xd, s->xdd, s->b0);
    if (!vehicles_on || s->nv == 0) {
        memset(s->b0 + s->nb, 0, sizeof(double) * (size_t)s->nv);
        return;
    }
    const int nv = s->nv;
    double *restrict bv = s->b0 + s->nb, *restrict t1 = s->t1, *restrict t2 = s->t2;
    const double *d = s->xn + s->nb, *v = s->xd + s->nb, *a = s->xdd + s->nb;
    const double *restrict Mv = s->Mv, *restrict Cv = s->Cv;
    const double a0 = s->a0, a1 = s->a1, a2 = s->a2;
    int q = 0;
    for (; q + 2 <= nv; q += 2) { /* two at a time (solve_v2) */
        const solve_v2 dq = solve_v2_load(d + q), vq = solve_v2_load(v + q);
        solve_v2_store(t1 + q, a0 * dq + a2 * vq + solve_v2_load(a + q));
        solve_v2_store(t2 + q, a1 * dq + vq);
    }
    for (; q < nv; q++) {
        t1[q] = a0 * d[q] + a2 * v[q] + a[q];
        t2[q] = a1 * d[q] + v[q];
    }
    /* row by row in a register, each row's terms in column order from +0
     * (as added to a cleared bv), two rows at a time (solve_v2) */
    const solve_v2 zero = {0, 0};
    int qr = 0;
    for (; qr + 4 <= nv; qr += 4) { /* four rows a pass: t1, t2 read once for them */
        solve_v2 acc0 = zero, acc1 = zero;
        for (int qc = 0; qc < nv; qc++) {
            const double u = t1[qc], w = t2[qc];
            const double *m = Mv + qr + (size_t)qc * nv, *c = Cv + qr + (size_t)qc * nv;
            acc0 += solve_v2_load(m) * u + solve_v2_load(c) * w;
            acc1 += solve_v2_load(m + 2) * u + solve_v2_load(c + 2) * w;
        }
        solve_v2_store(bv + qr, acc0);
        solve_v2_store(bv + qr + 2, acc1);
    }
    for (; qr + 2 <= nv; qr += 2) {
        solve_v2 acc = zero;
        for (int qc = 0; qc < nv; qc++)
            acc += solve_v2_load(Mv + qr + (size_t)qc * nv) * t1[qc] +
                   solve_v2_load(Cv + qr + (size_t)qc * nv) * t2[qc];
        solve_v2_store(bv + qr, acc);
    }
    for (; qr < nv; qr++) {
        double acc = 0;
        for (int qc = 0; qc < nv; qc++)
            acc += Mv[qr + (size_t)qc * nv] * t1[qc] + Cv[qr + (size_t)qc * nv] * t2[qc];
        bv[qr] = acc;
    }
    add_inertial_loads(s, t, bv);
}

/* y = A0^{-1} b0 (block-diagonal: bridge ops, the vehicles' inverse);
 * with_columns: the contacts' bridge columns in the same call. */
static void step_free_solution(vbi_sim *s, int vehicles_on, int with_columns)
{
    /* until the bridge is live y's bridge part is zero, as b0's */
    if (s->bridge_live)
        memcpy(s->y, s->b0, sizeof(double) * (size_t)s->nb);
    if (with_columns)
        s->fast->solve_with_columns(s);
    else if (s->bridge_live)
        s->ops->solve(s, s->y);
    if (s->nv == 0 || !vehicles_on) {
        memcpy(s->y + s->nb, s->b0 + s->nb, sizeof(double) * (size_t)s->nv);
        return;
    }
    const int nv = s->nv;
    /* the vehicle part V^{-1} bv, read from b0 (which stays as it is) */
    double *yv = s->y + s->nb;
    const double *t1 = s->b0 + s->nb;
    /* symmetric: row q = column q; two rows at a time (solve_v2), each
     * row's terms in column order */
    int q = 0;
    for (; q + 4 <= nv; q += 4) { /* four rows a pass */
        solve_v2 acc0 = {0, 0}, acc1 = {0, 0};
        for (int p = 0; p < nv; p++) {
            const double u = t1[p], *r = s->Vinv + q + (size_t)p * nv;
            acc0 += solve_v2_load(r) * u;
            acc1 += solve_v2_load(r + 2) * u;
        }
        solve_v2_store(yv + q, acc0);
        solve_v2_store(yv + q + 2, acc1);
    }
    for (; q + 2 <= nv; q += 2) {
        solve_v2 acc = {0, 0};
        for (int p = 0; p < nv; p++)
            acc += solve_v2_load(s->Vinv + q + (size_t)p * nv) * t1[p];
        solve_v2_store(yv + q, acc);
    }
    for (; q < nv; q++) {
        double acc = 0;
        const double *row = s->Vinv + q;
        for (int p = 0; p < nv; p++)
            acc += row[(size_t)p * nv] * t1[p];
        yv[q] = acc;
    }
}

/* Newmark update of velocity and acceleration, and xn = x for the next
 * step (in the same pass, after its use here); 0 if the state is not
 * finite. */
static int step_update(vbi_sim *s, int vehicles_on)
{
    if (!vehicles_on) /* vehicles have left: freeze them, only the bridge moves */
        for (int q = s->nb; q < s->n; q++) {
            s->x[q] = s->xn[q];
            s->xd[q] = 0;
            s->xdd[q] = 0;
        }
    /* locals and restrict: the vectors never overlap, so the loop
     * vectorises; finiteness as an integer AND of comparisons (no branch) */
    const double a0 = s->a0, a1 = s->a1, a2 = s->a2;
    const double *restrict x = s->x;
    double *restrict xn = s->xn, *restrict xd = s->xd, *restrict xdd = s->xdd;
    const int n = s->n;
    /* until the bridge is live its part of x and xn is zero in both */
    int i = solve_first_live(s);
    /* two at a time (solve_v2); finiteness: x - x and acc - acc are 0 for
     * finite values, NaN otherwise, and a NaN makes the sum NaN */
    solve_v2 chk = {0, 0};
    for (; i + 2 <= n; i += 2) {
        const solve_v2 xi = solve_v2_load(x + i), v = solve_v2_load(xd + i);
        const solve_v2 dx = xi - solve_v2_load(xn + i);
        const solve_v2 acc = a0 * dx - a2 * v - solve_v2_load(xdd + i);
        solve_v2_store(xd + i, a1 * dx - v);
        solve_v2_store(xdd + i, acc);
        solve_v2_store(xn + i, xi);
        chk += (xi - xi) + (acc - acc);
    }
    int finite = chk[0] == 0 && chk[1] == 0;
    for (; i < n; i++) {
        const double dx = x[i] - xn[i];
        const double acc = a0 * dx - a2 * xd[i] - xdd[i];
        xd[i] = a1 * dx - xd[i];
        xdd[i] = acc;
        xn[i] = x[i];
        finite &= (fabs(x[i]) <= DBL_MAX) & (fabs(acc) <= DBL_MAX);
    }
    return finite;
}

static vbi_status diverged(const vbi_sim *s, double t, vbi_error *err)
{
    return vbi_error_set(err, VBI_EDIVERGED,
                         "the integration diverged at step %ld (t = %.6g s): the state is "
                         "no longer finite",
                         s->step, t);
}

/* A step after the vehicles have left by the representation's fused kernel
 * (the bridge's free vibration): what step_once does then, in one pass. The
 * vehicles stay frozen as step_update leaves them (x = xn, no velocity or
 * acceleration), no contact is located, loaded or active. */
static vbi_status step_free_vibration(vbi_sim *s, double t, vbi_error *err)
{
    /* the vehicles' freeze, the contacts' release and the views they give
     * do the same every step of the free vibration: once, at its first */
    const int first = s->step == s->n_exit + 1;
    if (first)
        for (int q = s->nb; q < s->n; q++) {
            s->xn[q] = s->x[q];
            s->xd[q] = 0;
            s->xdd[q] = 0;
        }
    s->trial_valid = 0;
    if (!s->fast->free_step(s))
        return diverged(s, t, err);
    if (first) {
        solve_contacts_forces(s, 0);
        prepare_loads(s); /* no wheel on the bridge: the kernel made the response vectors */
    }
    return VBI_OK;
}

static vbi_status step_once(vbi_sim *s, vbi_error *err)
{
    s->step++;
    const double t = solve_time(s);
    const int vehicles_on = solve_vehicles_on(s);
    if (!vehicles_on && s->bridge_live && s->fast)
        return step_free_vibration(s, t, err);
    /* xn = x already (initial_state, then step_update; the free steps above
     * keep their own xn, and no composed step follows them) */
    if (vehicles_on) {
        vbi_status st = solve_contacts_locate(s, t, err);
        if (st)
            return st;
        for (int i = 0; i < s->nc; i++)
            s->bridge_live |= s->ct[i].m > 0;
    }
    step_rhs(s, t, vehicles_on);
    const int na = vehicles_on ? solve_contacts_load(s) : 0;
    const int together = vehicles_on && s->bridge_live && s->fast && s->fast->solve_with_columns;
    step_free_solution(s, vehicles_on, together);
    if (vehicles_on)
        solve_contacts_columns(s, together);
    vbi_status st = solve_contacts_settle(s, na, t, err);
    if (st)
        return st;
    if (!step_update(s, vehicles_on))
        return diverged(s, t, err);
    solve_contacts_forces(s, vehicles_on);
    prepare_responses(s);
    return VBI_OK;
}

vbi_status vbi_sim_step(vbi_sim *s, long n, vbi_error *err)
{
    for (long i = 0; i < n; i++) {
        vbi_status st = step_once(s, err);
        if (st)
            return st;
    }
    return VBI_OK;
}

/* ---- sites --------------------------------------------------------------------- */

static vbi_status add_site(vbi_sim *s, double x, int side, int is_support, int *id,
                           vbi_error *err)
{
    for (int q = 0; q < s->n_sites; q++)
        if (s->sites[q].x == x && s->sites[q].side == side &&
            s->sites[q].is_support == is_support) {
            *id = q;
            return VBI_OK;
        }
    vbi_locator loc;
    if (!vbi_bridge_locate(s->b, x, side, &loc))
        return vbi_error_set(err, VBI_EINVAL, "response site x = %.17g m: not on the bridge", x);
    if (s->n_sites == s->sites_cap) {
        const int cap = s->sites_cap ? 2 * s->sites_cap : 8;
        site *ns = vbi_realloc(s->sites, (size_t)cap, sizeof *ns);
        if (!ns)
            return vbi_error_set(err, VBI_ENOMEM, "out of memory for the response points");
        s->sites = ns;
        s->sites_cap = cap;
    }
    site *st = &s->sites[s->n_sites];
    memset(st, 0, sizeof *st);
    st->x = x;
    st->side = side;
    st->is_support = is_support;
    st->step = -1;
    st->fields = VBI_SECTION_ALL;
    st->element = loc.element;
    st->s = loc.s;
    memcpy(st->N, loc.N, sizeof st->N);
    vbi_section_prepare(s->b, loc.element, loc.s, side, &st->op);
    s->n_sites++; /* from here on destroy frees it */
    s->sites_changed = 1;
    const int nfe = s->b->n_dofs; /* the flexibility rows live in FE DOFs on both paths */
    vbi_status e = s->ops->site_setup(s, st, err);
    if (e)
        return e;
    /* K symmetric: row r of K^{-1} at the element's DOF g is K^{-1} e_g,
     * the flexibility row the bridge keeps (site_row) */
    for (int r = 0; r < 4; r++) {
        const int g = loc.dofs[r];
        if (g < 0)
            continue;
        memset(s->rhs, 0, sizeof(double) * (size_t)nfe);
        s->rhs[g] = 1;
        LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', nfe, s->b->kd, 1, s->b->K_chol, s->b->kd + 1,
                            s->rhs, nfe);
        s->ops->site_row(s, st, r, g);
    }
    *id = s->n_sites - 1;
    return VBI_OK;
}

vbi_status vbi_sim_add_site(vbi_sim *s, double x, int side, int *id, vbi_error *err)
{
    return add_site(s, x, side < 0 ? -1 : +1, 0, id, err);
}

vbi_status vbi_sim_add_support_site(vbi_sim *s, double x, int side, int *id, vbi_error *err)
{
    return add_site(s, x, side < 0 ? -1 : +1, 1, id, err);
}

void vbi_sim_site_restrict(vbi_sim *s, int id, int fields)
{
    site *st = &s->sites[id];
    if (!st->restricted) {
        st->restricted = 1;
        st->fields = 0;
    }
    st->fields |= fields & VBI_SECTION_ALL;
    st->step = -1; /* what is cached may lack a field now asked for */
    s->sites_changed = 1;
}

void vbi_sim_site_response(vbi_sim *s, int id, vbi_section *dynamic, vbi_section *stat,
                           double *acceleration)
{
    site *st = &s->sites[id];
    if (st->step != s->step) {
        st->step = s->step;
        if (s->bridge_live) {
            s->ops->site_response(s, st, &st->dyn, &st->sta, &st->acc);
        } else {
            /* Before the first wheel reaches it the bridge is at rest and
             * unloaded: every response is zero. */
            memset(&st->dyn, 0, sizeof st->dyn);
            memset(&st->sta, 0, sizeof st->sta);
            st->acc = st->fields & VBI_SECTION_ACCELERATION ? 0 : NAN;
            solve_section_unasked(&st->dyn, st->fields);
            solve_section_unasked(&st->sta, st->fields >> 4);
        }
    }
    if (dynamic)
        *dynamic = st->dyn;
    if (stat)
        *stat = st->sta;
    if (acceleration)
        *acceleration = st->acc;
}

void solve_site_responses(vbi_sim *s, int n, const int *ids, vbi_section *dyn, vbi_section *sta,
                          double *acc)
{
    if (s->bridge_live && s->fast) {
        s->fast->site_responses(s, n, ids, dyn, sta, acc);
        return;
    }
    for (int p = 0; p < n; p++)
        vbi_sim_site_response(s, ids[p], &dyn[p], &sta[p], &acc[p]);
}

/* ---- getters -------------------------------------------------------------------- */

double vbi_sim_bridge_energy(vbi_sim *s) { return s->ops->energy(s); }
long vbi_sim_step_index(const vbi_sim *s) { return s->step; }
long vbi_sim_total_steps(const vbi_sim *s) { return s->n_steps; }
long vbi_sim_exit_step(const vbi_sim *s) { return s->n_exit; }
double vbi_sim_time(const vbi_sim *s) { return solve_time(s); }
double vbi_sim_dt(const vbi_sim *s) { return s->dt; }
int vbi_sim_vehicles_on(const vbi_sim *s) { return solve_vehicles_on(s); }
int vbi_sim_done(const vbi_sim *s) { return s->step >= s->n_steps; }
int vbi_sim_bridge_coordinates(const vbi_sim *s) { return s->nb; }
int vbi_sim_modes_used(const vbi_sim *s) { return s->modal ? s->k : 0; }
int vbi_sim_vehicle_count(const vbi_sim *s) { return s->n_veh; }
const vbi_vehicle *vbi_sim_vehicle(const vbi_sim *s, int i) { return s->veh[i]; }
int vbi_sim_vehicle_offset(const vbi_sim *s, int i) { return s->veh_off[i]; }
double vbi_sim_vehicle_frequency_max(const vbi_sim *s) { return s->f_vehicle_max; }
const vbi_bridge *vbi_sim_bridge(const vbi_sim *s) { return s->b; }
const vbi_modes *vbi_sim_modes(const vbi_sim *s) { return s->md; }
double vbi_sim_daf_point(const vbi_sim *s) { return s->daf_x; }
int vbi_sim_contact_count(const vbi_sim *s) { return s->nc; }
const double *vbi_sim_contact_forces(const vbi_sim *s) { return s->force_view; }
const int *vbi_sim_contacts_on_bridge(const vbi_sim *s) { return s->on_view; }
const int *vbi_sim_contacts_lost(const vbi_sim *s) { return s->lost_view; }
const int *vbi_sim_contact_vehicles(const vbi_sim *s) { return s->veh_view; }
const double *vbi_sim_static_loads(const vbi_sim *s) { return s->F0_view; }

const double *vbi_sim_state(const vbi_sim *s, int *n, const double **velocity,
                            const double **acceleration)
{
    if (n)
        *n = s->n;
    if (velocity)
        *velocity = s->xd;
    if (acceleration)
        *acceleration = s->xdd;
    return s->x;
}

/* ---- the road a case needs ------------------------------------------------------ */

vbi_status vbi_case_road_range(const vbi_case *c, double *x_from, double *x_to, vbi_error *err)
{
    if (c->n_vehicles < 1)
        return vbi_error_set(err, VBI_EINVAL,
                             "vehicle: a run needs a vehicle (\"vehicle\" or \"vehicles\")");
    double lo, hi;
    vbi_status st = vbi_case_wheel_path(c, &lo, &hi, err);
    if (st)
        return st;
    /* The last step may end up to dt after t_exit. The margin is a fixed
     * metre (more only for absurdly coarse steps) so that the range, and with
     * it the random profile, does not change with the speed: a speed scan
     * runs every speed over the same road. */
    const double margin = vbi_case_road_margin(c);
    *x_from = lo - margin;
    *x_to = hi + margin;
    return VBI_OK;
}
