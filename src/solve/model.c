/* The shared bridge model (FE + modes + Rayleigh) and the mode-count rule. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "solve/internal.h"

static const double TWO_PI = 6.28318530717958647692;

void vbi_model_destroy(vbi_model *m)
{
    if (!m)
        return;
    vbi_modes_destroy(m->modes);
    vbi_bridge_destroy(m->bridge);
    vbi_free(m);
}

const vbi_bridge *vbi_model_bridge(const vbi_model *m) { return m->bridge; }
const vbi_modes *vbi_model_modes(const vbi_model *m) { return m->modes; }

vbi_status vbi_model_create(const vbi_bridge_params *p, int min_modes, double f_cut_hz,
                            vbi_model **out, vbi_error *err)
{
    *out = NULL;
    vbi_model *m = vbi_calloc(1, sizeof *m);
    if (!m)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for the bridge model");
    vbi_status st = vbi_bridge_create(p, &m->bridge, err);
    if (st)
        goto fail;
    const int n = m->bridge->n_dofs;
    /* min_modes is what the caller needs; the reported frequencies only ask
     * for as many as the model has */
    const int floor_modes = VBI_REPORTED_MODES < n ? VBI_REPORTED_MODES : n;
    int need = min_modes > floor_modes ? min_modes : floor_modes;
    /* the calibration modes of Rayleigh damping; an undamped model has
     * none (alpha = beta = 0, as vbi_bridge_create leaves them) */
    const int damped = vbi_bridge_params_damped(p);
    if (damped && need < p->damping_modes[0])
        need = p->damping_modes[0];
    if (damped && need < p->damping_modes[1])
        need = p->damping_modes[1];
    /* vbi_bridge_create has refused damping modes beyond the model, so only
     * the caller's count can exceed it */
    if (need > n) {
        st = vbi_error_set(err, VBI_EINVAL,
                           "analysis.modes: %d modes asked for, but the bridge model has only %d "
                           "DOFs",
                           min_modes, n);
        goto fail;
    }
    /* Grow the count until the highest mode held is above the cut-off (the
     * dense driver returns them all at once; the banded one only those asked
     * for). */
    for (;;) {
        st = vbi_modal_solve(m->bridge, need, 0, &m->modes, err);
        if (st)
            goto fail;
        const int c = m->modes->count;
        if (c >= n || !(f_cut_hz > 0) || m->modes->omega[c - 1] / TWO_PI > f_cut_hz)
            break;
        vbi_modes_destroy(m->modes);
        m->modes = NULL;
        need = 2 * c < n ? 2 * c : n;
    }
    if (damped) {
        const int i = p->damping_modes[0] - 1, j = p->damping_modes[1] - 1;
        st = vbi_bridge_set_damping(m->bridge, m->modes->omega[i], m->modes->omega[j],
                                    p->damping_ratio[0], p->damping_ratio[1], err);
        if (st)
            goto fail;
    }
    m->f_cut_hz = f_cut_hz;
    m->min_modes = min_modes;
    *out = m;
    return VBI_OK;
fail:
    vbi_model_destroy(m);
    return st;
}

/* Highest natural frequency of all vehicles (Hz), building them. */
static vbi_status vehicle_fmax(const vbi_case *c, double *f_max, vbi_error *err)
{
    *f_max = 0;
    for (int i = 0; i < c->n_vehicles; i++) {
        vbi_vehicle *v;
        vbi_status st = vbi_vehicle_create(&c->vehicles[i], &v, err);
        if (st)
            return solve_prefix_vehicle_error(&c->vehicles[i], err, st);
        for (int k = 0; k < v->n_dofs; k++)
            *f_max = fmax(*f_max, v->freq_hz[k]);
        vbi_vehicle_destroy(v);
    }
    return VBI_OK;
}

/* Whether `c` needs analysis.modes modes in full (an explicit count on the
 * modal solver). */
static int modes_owed(const vbi_case *c)
{
    return c->analysis.solver == VBI_SOLVER_MODAL && c->analysis.modes > 0;
}

vbi_status vbi_case_mode_needs(const vbi_case *c, int *min_modes, double *f_cut_hz,
                               vbi_error *err)
{
    double fv;
    vbi_status st = vehicle_fmax(c, &fv, err);
    if (st)
        return st;
    /* Modes are always solved up to the auto cut-off (for the warnings and
     * for "auto"); explicit counts add to that. */
    *f_cut_hz = fmax(VBI_AUTO_MODES_MIN_HZ, VBI_AUTO_MODES_VEHICLE_FACTOR * fv);
    *min_modes = c->analysis.modes > 0 ? c->analysis.modes : VBI_AUTO_MODES_MIN_COUNT;
    return VBI_OK;
}

int vbi_model_serves(const vbi_model *m, const vbi_case *c)
{
    if (!solve_bridge_params_equal(&m->bridge->params, &c->bridge))
        return 0;
    if (modes_owed(c) && m->modes->count < c->analysis.modes)
        return 0;
    /* "auto" and the warnings look at modes up to the vehicle cut-off */
    double fv;
    if (vehicle_fmax(c, &fv, NULL) != VBI_OK)
        return 0;
    const double fcut = fmax(VBI_AUTO_MODES_MIN_HZ, VBI_AUTO_MODES_VEHICLE_FACTOR * fv);
    const int cnt = m->modes->count;
    return cnt >= m->bridge->n_dofs || m->modes->omega[cnt - 1] / TWO_PI > fcut;
}

int solve_bridge_params_equal(const vbi_bridge_params *a, const vbi_bridge_params *b)
{
    if (a->n_spans != b->n_spans || a->elements_per_span != b->elements_per_span ||
        a->has_section != b->has_section || a->n_segments != b->n_segments)
        return 0;
    for (int k = 0; k < a->n_segments; k++)
        if (a->segments[k].from != b->segments[k].from || a->segments[k].to != b->segments[k].to ||
            a->segments[k].EI_factor != b->segments[k].EI_factor ||
            a->segments[k].mass_factor != b->segments[k].mass_factor)
            return 0;
    for (int j = 0; j < a->n_spans; j++)
        if (a->span_length[j] != b->span_length[j] || a->EI[j] != b->EI[j] ||
            a->mass_per_length[j] != b->mass_per_length[j])
            return 0;
    for (int j = 0; j <= a->n_spans; j++)
        if (a->supports[j].type != b->supports[j].type ||
            a->supports[j].k_vertical != b->supports[j].k_vertical ||
            a->supports[j].k_rotation != b->supports[j].k_rotation)
            return 0;
    for (int i = 0; i < 2; i++)
        if (a->damping_ratio[i] != b->damping_ratio[i] ||
            a->damping_modes[i] != b->damping_modes[i])
            return 0;
    if (a->has_section && (a->section_I != b->section_I || a->z_top != b->z_top ||
                           a->z_bottom != b->z_bottom))
        return 0;
    return 1;
}

double solve_cutoff_hz(const vbi_modes *md, double f_vehicle_max)
{
    const double f1 = md->omega[0] / TWO_PI;
    const double f3 = md->count >= 3 ? md->omega[2] / TWO_PI : f1;
    const double fcut = fmax(VBI_AUTO_MODES_MIN_HZ, VBI_AUTO_MODES_VEHICLE_FACTOR * f_vehicle_max);
    return fmax(fcut, fmax(1.5 * f1, f3));
}

int solve_modes_used(const vbi_case *c, const vbi_model *m, double f_vehicle_max)
{
    if (c->analysis.modes > 0)
        return c->analysis.modes;
    const vbi_modes *md = m->modes;
    const double fcut = solve_cutoff_hz(md, f_vehicle_max);
    int k = 0;
    while (k < md->count && md->omega[k] / TWO_PI <= fcut * (1 + 1e-12))
        k++;
    if (k < VBI_AUTO_MODES_MIN_COUNT)
        k = VBI_AUTO_MODES_MIN_COUNT;
    if (k > md->count)
        k = md->count;
    return k;
}

vbi_status vbi_model_for_case(const vbi_case *c, int min_modes, vbi_model **out,
                              vbi_error *err)
{
    int kmin;
    double fcut;
    *out = NULL;
    vbi_status st = vbi_case_mode_needs(c, &kmin, &fcut, err);
    if (st)
        return st;
    /* only an explicit analysis.modes of the modal solver is owed in full:
     * "auto" takes at least VBI_AUTO_MODES_MIN_COUNT of the modes the model
     * has (solve_modes_used), which vbi_model_create's floor provides, and
     * fem uses the modes only for its damping and the reported frequencies */
    if (!modes_owed(c))
        kmin = 0;
    return vbi_model_create(&c->bridge, min_modes > kmin ? min_modes : kmin, fcut, out, err);
}

vbi_status vbi_case_cutoff_hz(const vbi_case *c, const vbi_model *m, double *f_cut_hz,
                              vbi_error *err)
{
    double fv;
    vbi_status st = vehicle_fmax(c, &fv, err);
    if (st)
        return st;
    *f_cut_hz = solve_cutoff_hz(m->modes, fv);
    return VBI_OK;
}

vbi_status solve_prefix_vehicle_error(const vbi_vehicle_params *p, vbi_error *err,
                                      vbi_status st)
{
    vbi_error_prefix(err, "%s.", p->key[0] ? p->key : "vehicle");
    return st;
}
