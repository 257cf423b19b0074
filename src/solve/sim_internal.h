/* Internal to src/solve: the stepper's state, the contacts and the table of
 * bridge operations that the fem and modal representations implement.
 *
 * The coupled system is [bridge coordinates; vehicle DOFs]: nb bridge
 * coordinates (every free FE DOF, or the k modal coordinates) followed by
 * nv vehicle DOFs. The stepper (sim.c) owns the Newmark bookkeeping and
 * drives the bridge only through `ops`; contact.c owns the contacts and the
 * active set. */
#ifndef VBI_SOLVE_SIM_INTERNAL_H
#define VBI_SOLVE_SIM_INTERNAL_H

#include <math.h>
#include <string.h>

#include "solve/internal.h"
#include "vbi/sim.h"

#define BAND(ab, kd, i, j) ((ab)[(size_t)((kd) + (i) - (j)) + (size_t)(j) * (size_t)((kd) + 1)])

/* A response site: a fixed section whose responses the stepper computes on
 * request (once per step, see vbi_sim_site_response). */
typedef struct site {
    double x;
    int side;       /* section side for shear: -1 left of x, +1 right */
    int element;
    double s;       /* local coordinate in the element */
    int is_support;
    double N[4];
    vbi_section_op op;
    int fields;     /* VBI_SECTION_* bits computed */
    int restricted; /* vbi_sim_site_restrict has been called */
    double *flex;   /* 4 x n_dofs, K^{-1} e_g for the element's DOFs g (0: restrained) */
    double *mrow;   /* modal: 5 x k rows, each mode's deflection (N), moment (Mk, Mm) and
                       shear (Vk, Vm) coefficients at this section: row . q */
    long step;      /* step of the cached response, -1 none */
    vbi_section dyn, sta; /* cached responses of `step` */
    double acc;
} site;

/* An on-bridge wheel load's free DOFs and their Hermite values (the
 * restrained ones left out), for the per-site sums of a step. */
typedef struct load_dofs {
    int n;
    int dof[4];
    double N[4];
} load_dofs;

typedef struct contact {
    int vehicle, axle, global_axle;
    int dof;          /* index in x of the axle DOF; -1 for a moving force */
    double kt, ct;    /* tyre, N/m and N s/m */
    double F0;        /* static load (N, down); a moving force's load */
    double offset;    /* m, axle position in the vehicle frame */
    /* per step */
    double x;
    double velocity;  /* m/s, dx/dt of the contact (negative in -x) */
    int on_bridge;
    vbi_locator loc;
    int m;            /* entries of the bridge contact vector */
    int *idx;
    int idx_identity; /* idx[p] = p (the modal path) */
    double *h, *dh;   /* bridge contact vector and its x-derivative */
    double *h2;       /* modal, tyre contacts 2P and 2P+1 (fast path): h side by side,
                         h2[2 j] = h[j] at this contact's lane of the pair's buffer, for
                         the two contacts' dot products in one pass (contact.c); NULL
                         without a pair */
    double rho, drho; /* road elevation and slope */
    double beta;
    double *z;        /* A0^{-1} r_c, length n */
    int z_zero;       /* fem: z's bridge part is all zero (the wheel off the bridge) */
    int active;
    double force;     /* N, compression positive, 0 when airborne */
    double trial;     /* N, the force of the settled state, from the last active-set check */
} contact;

/* The bridge representation behind one table (SQLite's sqlite3_io_methods,
 * SUNDIALS' SUNLinearSolver): the stepper never asks which one it drives. */
typedef struct bridge_ops {
    const char *name;
    /* Operators for the step size; the factorisation of A0's bridge block. */
    vbi_status (*setup)(vbi_sim *s, vbi_error *err);
    /* y <- A0_bb^{-1} y on the bridge coordinates. */
    void (*solve)(const vbi_sim *s, double *y);
    /* out = M (a0 d + a2 v + a) + C (a1 d + v) on the bridge coordinates. */
    void (*history)(vbi_sim *s, const double *d, const double *v, const double *a, double *out);
    /* c->m, c->idx, c->h, c->dh: the contact vector at c->x (0 entries off the bridge). */
    void (*contact_vector)(const vbi_sim *s, contact *c);
    /* Entries a contact vector may need. */
    int (*contact_capacity)(const vbi_sim *s);
    /* Bridge accelerations at t = 0 from the loads already in xdd: M u'' = f. */
    vbi_status (*initial_acceleration)(vbi_sim *s, vbi_error *err);
    /* Per-contact storage of the path, after the contacts are made. */
    vbi_status (*contacts_setup)(vbi_sim *s, vbi_error *err);
    /* The bridge part of z_c = A0^{-1} r_c of every tyre contact (zero when
     * its contact vector is empty), from the contact vectors of the step. */
    void (*contact_columns)(vbi_sim *s);
    /* Per-step vectors the site responses share (after the loads are set). */
    void (*prepare_responses)(vbi_sim *s);
    /* Extra per-site data, and what flexibility row r (of DOF g) adds to it. */
    vbi_status (*site_setup)(vbi_sim *s, site *st, vbi_error *err);
    void (*site_row)(vbi_sim *s, site *st, int r, int g);
    /* Dynamic and static responses at a site for the current step. */
    void (*site_response)(vbi_sim *s, const site *st, vbi_section *dyn, vbi_section *sta,
                          double *acc);
    /* 1/2 v^T M v + 1/2 u^T K u of the bridge (J). */
    double (*energy)(vbi_sim *s);
    void (*release)(vbi_sim *s);
} bridge_ops;

extern const bridge_ops solve_bridge_fem;
extern const bridge_ops solve_bridge_modal;

/* Fused kernels a representation may add to its table (NULL: the stepper
 * composes the operations above). Each does in one pass exactly the
 * arithmetic of the composed operations, in the same order, so the results
 * are bitwise those of the composed path (tests/test_solver.c,
 * shortcuts_are_bitwise). */
typedef struct bridge_fast_ops {
    /* A step of the bridge coordinates with no wheel on the bridge and the
     * vehicles gone (free vibration): history, free solution, Newmark update
     * and the shared response vectors (prepare_responses with no loads);
     * returns 0 if the bridge state is no longer finite. */
    int (*free_step)(vbi_sim *s);
    /* The responses of sites ids[0..n) of the current step into dyn[p],
     * sta[p], acc[p] (site_response of each). */
    void (*site_responses)(vbi_sim *s, int n, const int *ids, vbi_section *dyn,
                           vbi_section *sta, double *acc);
    /* A step with the vehicles on and the bridge live: solve (y's bridge
     * part) and contact_columns in one call; NULL: the two in turn. */
    void (*solve_with_columns)(vbi_sim *s);
} bridge_fast_ops;

extern const bridge_fast_ops solve_bridge_modal_fast;
extern const bridge_fast_ops solve_bridge_fem_fast;

/* For the tests: when set before vbi_sim_create, that stepper takes the
 * plain path every step (the bridge integrated from step 0 even while at
 * rest, no fused kernels), against which the shortcuts are checked bitwise;
 * 2: the plain path with the fem bridge's banded solves by LAPACK's dpbtrs,
 * as when issue 17 began. Not thread-safe; 0 in every program. */
extern int solve_plain_steps;

struct vbi_sim {
    const vbi_case *c;
    const bridge_ops *ops;
    const bridge_fast_ops *fast; /* NULL: none, or solve_plain_steps */
    int plain;                   /* solve_plain_steps when created */
    const vbi_bridge *b;
    const vbi_modes *md;
    const vbi_road *road;
    vbi_model *own_model;
    vbi_road *own_road;
    int modal, k, static_correction, linear_contact;
    double daf_x; /* m, the DAF point (NaN in the case: mid-point of span 1) */
    int nb, nv, n;
    double dt, a0, a1, a2;
    long step, n_steps, n_exit;
    int bridge_live;
    /* bridge operator */
    double *A0band, *Mchol;
    double *hist_diag; /* fem: M's and K's diagonals for the history (bridge_fem.c) */
    double *bdiag, *b2xw, *bw2, *ibw2;
    double *phiT; /* modal: n_dofs x k, row g = the k modes' values at FE DOF g */
    /* vehicles */
    int n_veh;
    vbi_vehicle *veh[VBI_MAX_VEHICLES];
    int veh_off[VBI_MAX_VEHICLES];
    double *Mv, *Cv, *Kv, *Vchol, *Vinv, *Vzinv; /* Vzinv: nv x n_axle_dofs columns V^{-1} e_a */
    double f_vehicle_max;
    int inertial; /* a body with a height: add_inertial_loads has work (sim.c) */
    /* contacts */
    int nc;
    contact *ct;
    int *act;         /* list of active contact indices */
    int trial_valid;  /* the contacts' trial forces are those of s->x */
    double *cap, *capu;
    double *h2buf;    /* modal: the pairs' h2 storage, 2 k per pair (bridge_modal.c) */
    /* the capacitance eliminated (small_factor) and whether it serves the
     * next solve of the same set: cap_act[0..cap_na) (contact.c) */
    double *cap_lm;
    int *cap_piv, *cap_act, cap_na, cap_kept;
    /* state */
    double *x, *xd, *xdd, *xn, *b0, *y, *w, *t1, *t2;
    /* responses */
    int n_sites, sites_cap;
    site *sites;
    int sites_changed;           /* a site added or restricted since the fast path's last look */
    struct modal_batch *mbatch;  /* modal: every site's responses in SIMD lanes (bridge_modal.c) */
    int n_on;
    int *on;                          /* contacts on the bridge this step */
    vbi_located_load *loads, *sloads; /* on-bridge wheel loads: dynamic, static */
    load_dofs *ldofs;                 /* and their free DOFs */
    double *phiF, *phiFs; /* Phi^T F of the wheel loads and Omega^-2 Phi^T F (modal) */
    double *qw, *qd, *qa; /* modal response vectors of the step */
    /* per-contact views for the getters */
    double *force_view, *F0_view;
    int *on_view, *lost_view, *veh_view;
    double *rhs;          /* FE-sized scratch for site set-up */
};

/* Two doubles in one SSE2 register (GCC and Clang vector extensions), for
 * loops over independent quantities (modes, vehicle DOFs, sites) two at a
 * time: each lane does the scalar expression's operations in its order, so
 * every value is bitwise the scalar loop's (no reassociation, and -std=c11
 * contracts nothing into FMAs). The loops use the type's operators and
 * lane subscripts directly, which a struct of two doubles cannot offer in
 * C; the build needs GCC or Clang (README "The two commands"), and another
 * compiler stops here rather than at the first vector expression. */
#if !defined(__GNUC__)
#error "vbi needs GCC or Clang: solve_v2 is a GCC vector extension (README)"
#endif
typedef double solve_v2 __attribute__((vector_size(16)));

static inline solve_v2 solve_v2_load(const double *p)
{
    solve_v2 v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline void solve_v2_store(double *p, solve_v2 v) { memcpy(p, &v, sizeof v); }

/* Four doubles side by side: one AVX register in the AVX2 clones of the
 * functions marked VBI_CLONES (common/clones.h, as the road filter's), two
 * SSE2 registers in their default clones; both give the same bits. */
typedef double solve_v4 __attribute__((vector_size(4 * sizeof(double))));

/* Loads and stores through pointers: a 32-byte vector passed by value
 * would change the ABI between the clones (-Wpsabi). */
static inline void solve_v4_get(solve_v4 *v, const double *p) { memcpy(v, p, sizeof *v); }

static inline void solve_v4_put(double *p, const solve_v4 *v) { memcpy(p, v, sizeof *v); }

/* The first coordinate the step must touch: until a wheel reaches the
 * bridge its coordinates (state, loads, free solution, contact columns) are
 * exactly zero and stay so, and the step need only move the vehicles. */
static inline int solve_first_live(const vbi_sim *s) { return s->bridge_live ? 0 : s->nb; }

/* The time of the current step and whether the vehicles are still on the
 * stepper's road (vbi_sim_time and vbi_sim_vehicles_on, inline for the
 * step's own callers) */
static inline double solve_time(const vbi_sim *s) { return (double)s->step * s->dt; }
static inline int solve_vehicles_on(const vbi_sim *s) { return s->step <= s->n_exit; }

/* The responses of sites ids[0..n) of the current step, as
 * vbi_sim_site_response of each (sim.c): run.c's observation of a step. */
void solve_site_responses(vbi_sim *s, int n, const int *ids, vbi_section *dyn, vbi_section *sta,
                          double *acc);

/* Field q of a section (VBI_SECTION_DEFLECTION..SHEAR order: deflection,
 * slope, moment, shear), to read or to write. */
static inline double solve_section_field(const vbi_section *v, int q)
{
    return q == 0 ? v->deflection : q == 1 ? v->slope : q == 2 ? v->moment : v->shear;
}

static inline double *solve_section_field_at(vbi_section *v, int q)
{
    return q == 0 ? &v->deflection : q == 1 ? &v->slope : q == 2 ? &v->moment : &v->shear;
}

/* K^{-1} F at the site element's DOFs through its flexibility rows, for the
 * static wheel loads (ks) and, when kd is not NULL, their dynamic loads:
 * per row r the loads in order, each its Hermite-weighted row entries at its
 * element's free DOFs (from 0, in DOF order) times its force, summed from
 * 0: the sums of the build where issue 17 began (541f7ae), on both paths
 * (bridge_modal.c's lanes_loads forms the same). */
static inline void solve_site_flex(const vbi_sim *s, const site *st, double ks[4], double kd[4])
{
    const int nfe = s->b->n_dofs;
    for (int r = 0; r < 4; r++) {
        const double *fl = st->flex + (size_t)r * nfe;
        double us = 0, ud = 0;
        for (int l = 0; l < s->n_on; l++) {
            const load_dofs *L = &s->ldofs[l];
            double f = 0;
            for (int i = 0; i < L->n; i++)
                f += L->N[i] * fl[L->dof[i]];
            us += f * s->sloads[l].force;
            if (kd)
                ud += f * s->loads[l].force;
        }
        ks[r] = us;
        if (kd)
            kd[r] = ud;
    }
}

/* NaN in the fields of a response not in `fields` (bits 0..3 of one sign). */
static inline void solve_section_unasked(vbi_section *v, int fields)
{
    if (!(fields & VBI_SECTION_DEFLECTION))
        v->deflection = NAN;
    if (!(fields & VBI_SECTION_SLOPE))
        v->slope = NAN;
    if (!(fields & VBI_SECTION_MOMENT))
        v->moment = NAN;
    if (!(fields & VBI_SECTION_SHEAR))
        v->shear = NAN;
}

/* Time (s) at which the last axle of the last vehicle leaves a bridge of
 * length L (sim.c). */
double solve_exit_time(const vbi_case *c, double L);

/* ---- contact.c ---- */
vbi_status solve_contacts_setup(vbi_sim *s, vbi_error *err);
void solve_contacts_free(vbi_sim *s);
/* Positions, contact vectors and road under every contact at time t. */
vbi_status solve_contacts_locate(vbi_sim *s, double t, vbi_error *err);
/* The initial contact state from the static equilibrium in s->x; returns
 * whether a wheel stands on the bridge. */
int solve_contacts_initial(vbi_sim *s);
/* Moving forces and static loads into b0, the betas, the active list;
 * returns the number of active tyre contacts. */
int solve_contacts_load(vbi_sim *s);
/* A0^{-1} r_c for every tyre contact; bridge_done: their bridge parts are
 * solved already (bridge_fast_ops.solve_with_columns). */
void solve_contacts_columns(vbi_sim *s, int bridge_done);
/* x_{n+1} with the active set settled (compression only). */
vbi_status solve_contacts_settle(vbi_sim *s, int na, double t, vbi_error *err);
/* The contact forces of the new state (0 for an airborne wheel). */
void solve_contacts_forces(vbi_sim *s, int vehicles_on);

#endif
