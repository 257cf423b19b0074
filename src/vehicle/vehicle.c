/* Planar multibody vehicle: assembly, axle-load scaling, static axle loads and
 * natural frequencies on rigid ground. */
#include "vbi/vehicle.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "vbi/modal.h"

void vbi_vehicle_destroy(vbi_vehicle *v)
{
    if (!v)
        return;
    vbi_free(v->M);
    vbi_free(v->C);
    vbi_free(v->K);
    vbi_free(v->freq_hz);
    vbi_free(v);
}

static int nonneg(double x) { return isfinite(x) && x >= 0; }
static int positive(double x) { return isfinite(x) && x > 0; }

/* speed, acceleration, speed profile (whether the vehicle gets off the
 * bridge needs the bridge: vbi_vehicle_motion_check) */
static vbi_status validate_motion(const vbi_vehicle_params *p, vbi_error *err)
{
    if (!isfinite(p->acceleration))
        return vbi_error_set(err, VBI_EINVAL,
                             "acceleration: must be a finite number in m/s^2 (got %.17g)",
                             p->acceleration);
    if (p->n_speed_points < 0 || p->n_speed_points > VBI_MAX_SPEED_POINTS)
        return vbi_error_set(err, VBI_EINVAL, "speed_profile: 1 to %d points (got %d)",
                             VBI_MAX_SPEED_POINTS, p->n_speed_points);
    if (p->n_speed_points == 0) {
        if (!positive(p->speed))
            return vbi_error_set(err, VBI_EINVAL,
                                 "speed: must be a positive speed (got %.17g m/s)", p->speed);
        return VBI_OK;
    }
    if (p->acceleration != 0)
        return vbi_error_set(err, VBI_EINVAL,
                             "acceleration: give either an acceleration or a speed profile, "
                             "not both");
    for (int i = 0; i < p->n_speed_points; i++) {
        const vbi_speed_point *q = &p->speed_points[i];
        if (!nonneg(q->speed))
            return vbi_error_set(err, VBI_EINVAL,
                                 "speed_profile.%d.speed_kmh: must be a speed >= 0 (got %.17g "
                                 "km/h)",
                                 i, q->speed * 3.6);
        if (!isfinite(q->x) || (i > 0 && !(q->x > p->speed_points[i - 1].x)))
            return vbi_error_set(err, VBI_EINVAL,
                                 "speed_profile.%d.x: positions must increase (got %.17g m after "
                                 "%.17g m)",
                                 i, q->x, i > 0 ? p->speed_points[i - 1].x : NAN);
    }
    return VBI_OK;
}

static vbi_status validate(const vbi_vehicle_params *p, vbi_error *err)
{
    if (p->n_axles < 1 || p->n_axles > VBI_MAX_AXLES)
        return vbi_error_set(err, VBI_EINVAL, "axles: must list 1 to %d axles (got %d)",
                             VBI_MAX_AXLES, p->n_axles);
    if (p->n_bodies < 0 || p->n_bodies > VBI_MAX_BODIES)
        return vbi_error_set(err, VBI_EINVAL, "bodies: at most %d bodies (got %d)",
                             VBI_MAX_BODIES, p->n_bodies);
    if (p->n_links < 0 || p->n_links > VBI_MAX_LINKS)
        return vbi_error_set(err, VBI_EINVAL, "links: at most %d links (got %d)", VBI_MAX_LINKS,
                             p->n_links);
    for (int i = 0; i < p->n_bodies; i++) {
        const vbi_body_params *b = &p->bodies[i];
        if (!positive(b->mass))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bodies.%d.mass: must be a positive mass in kg (got %.17g)", i,
                                 b->mass);
        if (b->has_pitch && !positive(b->pitch_inertia))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bodies.%d.pitch_inertia: must be a positive inertia in kg m^2 "
                                 "(got %.17g)",
                                 i, b->pitch_inertia);
        if (!isfinite(b->x))
            return vbi_error_set(err, VBI_EINVAL, "bodies.%d.x: must be a finite position in m", i);
        if (!nonneg(b->height))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bodies.%d.height: must be a height >= 0 m (got %.17g)", i,
                                 b->height);
    }
    double xmin = INFINITY;
    for (int i = 0; i < p->n_axles; i++) {
        const vbi_axle_params *a = &p->axles[i];
        if (!isfinite(a->x) || a->x < 0)
            return vbi_error_set(err, VBI_EINVAL,
                                 "axles.%d.x: must be >= 0 m, measured rearward from the front "
                                 "axle (got %.17g)",
                                 i, a->x);
        xmin = fmin(xmin, a->x);
        if (a->is_force) {
            if (!positive(a->load))
                return vbi_error_set(err, VBI_EINVAL,
                                     "axles.%d.load: must be a positive force in N (got %.17g)", i,
                                     a->load);
            if (a->body >= 0)
                return vbi_error_set(err, VBI_EINVAL,
                                     "axles.%d.suspension: a moving force (load, no mass) cannot "
                                     "carry a suspension",
                                     i);
            continue;
        }
        if (!positive(a->mass))
            return vbi_error_set(err, VBI_EINVAL,
                                 "axles.%d.mass: must be a positive mass in kg (got %.17g); give "
                                 "\"load\" alone for a moving force",
                                 i, a->mass);
        if (!positive(a->tyre_k))
            return vbi_error_set(err, VBI_EINVAL,
                                 "axles.%d.tyre_k: must be a positive stiffness in N/m (got %.17g)",
                                 i, a->tyre_k);
        if (!nonneg(a->tyre_c))
            return vbi_error_set(err, VBI_EINVAL,
                                 "axles.%d.tyre_c: must be >= 0 N s/m (got %.17g)", i, a->tyre_c);
        if (a->body < -1 || a->body >= p->n_bodies)
            return vbi_error_set(err, VBI_EINVAL, "axles.%d.suspension.body: no such body", i);
        if (a->body >= 0) {
            if (!nonneg(a->susp_k))
                return vbi_error_set(err, VBI_EINVAL,
                                     "axles.%d.suspension.k: must be >= 0 N/m (got %.17g)", i,
                                     a->susp_k);
            if (!nonneg(a->susp_c))
                return vbi_error_set(err, VBI_EINVAL,
                                     "axles.%d.suspension.c: must be >= 0 N s/m (got %.17g)", i,
                                     a->susp_c);
        }
    }
    if (xmin != 0)
        return vbi_error_set(err, VBI_EINVAL,
                             "axles: the front axle must be at x = 0 (positions are measured "
                             "rearward from it); the smallest x is %.17g",
                             xmin);
    for (int i = 0; i < p->n_links; i++) {
        const vbi_link_params *l = &p->links[i];
        if (l->body[0] < 0 || l->body[1] < 0 || l->body[0] >= p->n_bodies ||
            l->body[1] >= p->n_bodies || l->body[0] == l->body[1])
            return vbi_error_set(err, VBI_EINVAL, "links.%d.bodies: must name two different bodies",
                                 i);
        if (!nonneg(l->k) || !nonneg(l->c) || !isfinite(l->x))
            return vbi_error_set(err, VBI_EINVAL,
                                 "links.%d: k (N/m), c (N s/m) must be >= 0 and x finite", i);
    }
    if (!nonneg(p->axle_load))
        return vbi_error_set(err, VBI_EINVAL,
                             "axle_load_kN: must be a positive load in kN (got %.17g)",
                             p->axle_load / 1e3);
    vbi_status st = validate_motion(p, err);
    if (st)
        return st;
    if (!isfinite(p->start) || p->start < 0)
        return vbi_error_set(err, VBI_EINVAL,
                             "start: must be a distance >= 0 m before the left abutment (got "
                             "%.17g): the bridge is unloaded at t = 0",
                             p->start);
    return VBI_OK;
}

/* The inertial pitching moment of a body accelerating at a along the
 * direction of travel. In the body's frame the d'Alembert force -m a acts
 * at its centre of mass, h above the axles, where the horizontal forces
 * that accelerate it (suspension links, tyres) act; the couple of the two
 * is m a h, and with the direction of travel pointing to the front (the
 * vehicle frame's -x) and theta positive nose-up it turns the nose up when
 * a > 0 (squat) and down under braking (dive): a horizontal force F toward
 * the front applied h below the centre of mass has the moment +h F about it
 * in the nose-up sense, and F = m a (Gillespie, Fundamentals of Vehicle
 * Dynamics, SAE 1992, ch. 2, the longitudinal load transfer W a h /(g L)
 * this couple produces on a two-axle vehicle). */
int vbi_vehicle_inertial_loads(const vbi_vehicle *v, double a, double *f)
{
    int any = 0;
    for (int i = 0; i < v->params.n_bodies; i++) {
        const vbi_body_params *b = &v->params.bodies[i];
        if (b->height > 0 && v->pitch_dof[i] >= 0) {
            f[v->pitch_dof[i]] += b->mass * a * b->height;
            any = 1;
        }
    }
    return any;
}

/* K += k t t^T for a sparse t given by (index, coefficient) pairs; -1 skipped. */
static void add_spring(double *K, int n, double k, const int *idx, const double *coef, int m)
{
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++)
            if (idx[a] >= 0 && idx[b] >= 0)
                K[idx[a] + (size_t)idx[b] * n] += k * coef[a] * coef[b];
}

static void assemble(vbi_vehicle *v)
{
    const vbi_vehicle_params *p = &v->params;
    const int n = v->n_dofs;
    memset(v->M, 0, sizeof(double) * (size_t)n * n);
    memset(v->C, 0, sizeof(double) * (size_t)n * n);
    memset(v->K, 0, sizeof(double) * (size_t)n * n);
    for (int i = 0; i < p->n_bodies; i++) {
        const int d = v->body_dof[i];
        v->M[d + (size_t)d * n] = p->bodies[i].mass;
        if (v->pitch_dof[i] >= 0) {
            const int q = v->pitch_dof[i];
            v->M[q + (size_t)q * n] = p->bodies[i].pitch_inertia;
        }
    }
    for (int i = 0; i < p->n_axles; i++) {
        const vbi_axle_params *a = &p->axles[i];
        const int d = v->axle_dof[i];
        if (d < 0)
            continue;
        v->M[d + (size_t)d * n] = a->mass;
        if (a->body < 0)
            continue;
        /* relative displacement z_axle - (z_b + theta_b (x_b - x_axle)) */
        const vbi_body_params *b = &p->bodies[a->body];
        const int idx[3] = {d, v->body_dof[a->body], v->pitch_dof[a->body]};
        const double coef[3] = {1, -1, -(b->x - a->x)};
        add_spring(v->K, n, a->susp_k, idx, coef, 3);
        add_spring(v->C, n, a->susp_c, idx, coef, 3);
    }
    for (int i = 0; i < p->n_links; i++) {
        const vbi_link_params *l = &p->links[i];
        const vbi_body_params *b0 = &p->bodies[l->body[0]], *b1 = &p->bodies[l->body[1]];
        const int idx[4] = {v->body_dof[l->body[0]], v->pitch_dof[l->body[0]],
                            v->body_dof[l->body[1]], v->pitch_dof[l->body[1]]};
        const double coef[4] = {1, b0->x - l->x, -1, -(b1->x - l->x)};
        add_spring(v->K, n, l->k, idx, coef, 4);
        add_spring(v->C, n, l->c, idx, coef, 4);
    }
}

/* K with the tyres as springs to rigid ground. */
static void add_tyres(const vbi_vehicle *v, double *Kt)
{
    const int n = v->n_dofs;
    memcpy(Kt, v->K, sizeof(double) * (size_t)n * n);
    for (int i = 0; i < v->params.n_axles; i++) {
        const int d = v->axle_dof[i];
        if (d >= 0)
            Kt[d + (size_t)d * n] += v->params.axles[i].tyre_k;
    }
}

/* Static tyre loads (N, downward) from the gravity of the bodies (sprung = 1)
 * or of the axles (sprung = 0), on a factored K with tyres. */
static void static_loads(const vbi_vehicle *v, const double *Lchol, int sprung, double *f,
                         double *loads)
{
    const vbi_vehicle_params *p = &v->params;
    const int n = v->n_dofs;
    memset(f, 0, sizeof(double) * (size_t)n);
    if (sprung)
        for (int i = 0; i < p->n_bodies; i++)
            f[v->body_dof[i]] = -p->bodies[i].mass * VBI_GRAVITY;
    else
        for (int i = 0; i < p->n_axles; i++)
            if (v->axle_dof[i] >= 0)
                f[v->axle_dof[i]] = -p->axles[i].mass * VBI_GRAVITY;
    if (n > 0)
        LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', n, 1, Lchol, n, f, n);
    for (int i = 0; i < p->n_axles; i++) {
        const vbi_axle_params *a = &p->axles[i];
        if (v->axle_dof[i] < 0)
            loads[i] = sprung ? a->load : 0.0;
        else
            loads[i] = -a->tyre_k * f[v->axle_dof[i]];
    }
}

/* Name the first body that cannot be held. A spring of zero stiffness
 * holds nothing (it may still carry a damper), so it is not counted. A body
 * is held when (a) it has attachments at enough distinct x (one for bounce,
 * two when it also pitches) and (b) a chain of such springs leads from it
 * to an axle, which its tyre holds. */
static vbi_status mechanism_error(const vbi_vehicle_params *p, vbi_error *err)
{
    for (int i = 0; i < p->n_bodies; i++) {
        double xs[VBI_MAX_AXLES + VBI_MAX_LINKS];
        int m = 0;
        for (int a = 0; a < p->n_axles; a++)
            if (p->axles[a].body == i && p->axles[a].susp_k > 0)
                xs[m++] = p->axles[a].x;
        for (int l = 0; l < p->n_links; l++)
            if ((p->links[l].body[0] == i || p->links[l].body[1] == i) && p->links[l].k > 0)
                xs[m++] = p->links[l].x;
        int distinct = 0;
        for (int a = 0; a < m; a++) {
            int seen = 0;
            for (int b = 0; b < a; b++)
                seen |= xs[b] == xs[a];
            distinct += !seen;
        }
        if (distinct < (p->bodies[i].has_pitch ? 2 : 1))
            return vbi_error_set(err, VBI_ENOTPOSDEF,
                                 "bodies.%d: body \"%s\" is not held: it needs %s", i,
                                 p->bodies[i].name,
                                 p->bodies[i].has_pitch
                                     ? "suspensions or links of nonzero stiffness at two "
                                       "different x to stop it pitching"
                                     : "a suspension or a link of nonzero stiffness");
    }
    int grounded[VBI_MAX_BODIES] = {0};
    for (int a = 0; a < p->n_axles; a++)
        if (p->axles[a].body >= 0 && p->axles[a].susp_k > 0)
            grounded[p->axles[a].body] = 1;
    for (int pass = 0; pass < p->n_bodies; pass++)
        for (int l = 0; l < p->n_links; l++)
            if (p->links[l].k > 0 && grounded[p->links[l].body[0]] != grounded[p->links[l].body[1]])
                grounded[p->links[l].body[0]] = grounded[p->links[l].body[1]] = 1;
    for (int i = 0; i < p->n_bodies; i++)
        if (!grounded[i])
            return vbi_error_set(err, VBI_ENOTPOSDEF,
                                 "bodies.%d: body \"%s\" is not held: no suspension, directly or "
                                 "through links, ties it to an axle",
                                 i, p->bodies[i].name);
    return vbi_error_set(err, VBI_ENOTPOSDEF,
                         "bodies: the vehicle can move as a mechanism: check its suspensions and links "
                         "(zero stiffness?)");
}

/* Cholesky of K with tyres, rejecting a numerically singular K. dpotrf
 * stops only at a pivot <= 0, but the exact zero pivot of a mechanism (a
 * pitching body held at one x) comes out of the elimination as round-off of
 * either sign, about eps K_ii: a positive one would let a mechanism through
 * with a 0 Hz mode and meaningless static loads. The pivot U_ii^2 of a held
 * DOF is at least lambda_min(K) >= K_ii / cond(K), so a pivot below
 * VEHICLE_PIVOT_TOL K_ii means cond(K) > 1e10 or a singular K: the templates
 * in configs/vehicles reach cond(K) = 1e3 (the tractor-semitrailer with its
 * 2e7 N/m fifth wheel), and even a 1e12 N/m link, the largest the
 * configuration accepts, over 1e5 N/m springs stays near 1e7. */
#define VEHICLE_PIVOT_TOL 1e-10
static int factor_held(int n, double *Kt, double *diag)
{
    for (int i = 0; i < n; i++)
        diag[i] = Kt[i + (size_t)i * n];
    if (LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', n, Kt, n) != 0)
        return 0;
    for (int i = 0; i < n; i++) {
        const double u = Kt[i + (size_t)i * n];
        if (!(u * u > VEHICLE_PIVOT_TOL * diag[i]))
            return 0;
    }
    return 1;
}

/* The key path and value of the mass (or inertia) of vehicle DOF d. */
static void dof_key(const vbi_vehicle *v, int d, char *key, size_t size, double *value,
                    const char **unit)
{
    const vbi_vehicle_params *p = &v->params;
    for (int i = 0; i < p->n_bodies; i++) {
        if (v->body_dof[i] == d) {
            snprintf(key, size, "bodies.%d.mass", i);
            *value = p->bodies[i].mass;
            *unit = "kg";
            return;
        }
        if (v->pitch_dof[i] == d) {
            snprintf(key, size, "bodies.%d.pitch_inertia", i);
            *value = p->bodies[i].pitch_inertia;
            *unit = "kg m^2";
            return;
        }
    }
    for (int i = 0; i < p->n_axles; i++)
        if (v->axle_dof[i] == d) {
            snprintf(key, size, "axles.%d.mass", i);
            *value = p->axles[i].mass;
            *unit = "kg";
            return;
        }
    snprintf(key, size, "axles");
    *value = NAN;
    *unit = "";
}

/* Conditioning of the vehicle's eigenproblem K phi = omega^2 M phi (M is
 * diagonal). Each DOF on its own springs has omega_d^2 = K_dd / M_dd, a
 * Rayleigh quotient, so lambda_min <= min_d omega_d^2 and max_d omega_d^2
 * <= lambda_max. dsygvd reduces the problem to M^-1/2 K M^-1/2 and is
 * backward stable, so each eigenvalue carries an absolute error of about
 * eps lambda_max (Golub & Van Loan, 4th ed., §8.7.2): the lowest one a
 * relative error of at least eps (max_d omega_d^2 / min_d omega_d^2). A
 * ratio of the DOF frequencies up to VEHICLE_FREQ_RATIO_MAX = 1e5 (1e10 in
 * omega^2) keeps that below 1e-5, whatever the kernel; beyond it the lowest
 * frequencies are round-off (a 1e-10 kg axle moved the seed lorry's bounce
 * frequency by 4 %, a 1e-20 kg one gave 0 Hz) or dsygvd overflows. No real
 * vehicle comes near: the templates in configs/vehicles stay below 12, a
 * 250 kg axle on a 1e12 N/m tyre (the largest accepted) under a 1 Hz body
 * reaches 1e4. The bound is in the README. */
#define VEHICLE_FREQ_RATIO_MAX 1e5
static vbi_status check_conditioning(const vbi_vehicle *v, const double *Kt, vbi_error *err)
{
    const int n = v->n_dofs;
    int hi = 0, lo = 0;
    double w2_hi = -1, w2_lo = INFINITY;
    for (int d = 0; d < n; d++) {
        const double w2 = Kt[d + (size_t)d * n] / v->M[d + (size_t)d * n];
        if (!(w2 <= w2_hi)) { /* also takes an overflow to inf or a NaN */
            w2_hi = w2;
            hi = d;
        }
        if (w2 < w2_lo) {
            w2_lo = w2;
            lo = d;
        }
    }
    if (n < 2 || w2_hi <= VEHICLE_FREQ_RATIO_MAX * VEHICLE_FREQ_RATIO_MAX * w2_lo)
        return VBI_OK;
    char key[48], other[48];
    double value, other_value;
    const char *unit, *other_unit;
    dof_key(v, hi, key, sizeof key, &value, &unit);
    dof_key(v, lo, other, sizeof other, &other_value, &other_unit);
    char f_hi[32];
    if (isfinite(w2_hi))
        snprintf(f_hi, sizeof f_hi, "%.3g Hz", sqrt(w2_hi) / (2 * 3.14159265358979323846));
    else
        snprintf(f_hi, sizeof f_hi, "a frequency beyond any double");
    const double f_lo = sqrt(w2_lo) / (2 * 3.14159265358979323846);
    return vbi_error_set(err, VBI_EINVAL,
                         "%s: %.6g %s is too small for its springs: on them it would vibrate at "
                         "%s, more than %.0e times the %.3g Hz of %s, beyond what a "
                         "double-precision eigensolve resolves%s",
                         key, value, unit, f_hi, (double)VEHICLE_FREQ_RATIO_MAX, f_lo, other,
                         !strncmp(key, "axles", 5) ? " (for a massless axle give \"load\" alone: "
                                                     "a moving force)"
                                                   : "");
}

vbi_status vbi_vehicle_create(const vbi_vehicle_params *p, vbi_vehicle **out, vbi_error *err)
{
    *out = NULL;
    vbi_status st = validate(p, err);
    if (st)
        return st;
    vbi_vehicle *v = vbi_calloc(1, sizeof *v);
    double *Kt = NULL, *work = NULL;
    if (!v)
        goto nomem;
    v->params = *p;
    v->mass_scale = 1;
    int n = 0;
    for (int i = 0; i < p->n_bodies; i++) {
        v->body_dof[i] = n++;
        v->pitch_dof[i] = p->bodies[i].has_pitch ? n++ : -1;
    }
    for (int i = 0; i < p->n_axles; i++)
        v->axle_dof[i] = p->axles[i].is_force ? -1 : n++;
    v->n_dofs = n;
    double xmax = 0;
    for (int i = 0; i < p->n_axles; i++)
        xmax = fmax(xmax, p->axles[i].x);
    v->length = xmax;

    const size_t nn = n > 0 ? (size_t)n * n : 1;
    v->M = vbi_calloc(nn, sizeof(double));
    v->C = vbi_calloc(nn, sizeof(double));
    v->K = vbi_calloc(nn, sizeof(double));
    v->freq_hz = vbi_calloc(n > 0 ? (size_t)n : 1, sizeof(double));
    Kt = vbi_malloc(nn, sizeof(double));
    work = vbi_malloc(n > 0 ? (size_t)n : 1, sizeof(double));
    if (!v->M || !v->C || !v->K || !v->freq_hz || !Kt || !work)
        goto nomem;

    assemble(v);
    add_tyres(v, Kt);
    if (n > 0 && !factor_held(n, Kt, work)) {
        st = mechanism_error(p, err);
        goto fail;
    }

    /* Axle-load scaling: loads are linear in the masses, F_i(s) = s Fs_i +
     * Fu_i with s the factor on sprung masses; the heaviest axle reaches the
     * target at s* = min_i (target - Fu_i)/Fs_i over axles with Fs_i > 0. */
    double Fs[VBI_MAX_AXLES], Fu[VBI_MAX_AXLES];
    static_loads(v, Kt, 1, work, Fs);
    static_loads(v, Kt, 0, work, Fu);
    if (p->axle_load > 0) {
        double s = INFINITY;
        int any_sprung = 0;
        for (int i = 0; i < p->n_axles; i++)
            if (Fs[i] > 0) {
                any_sprung = 1;
                s = fmin(s, (p->axle_load - Fu[i]) / Fs[i]);
            }
        if (!any_sprung) {
            st = vbi_error_set(err, VBI_EINVAL,
                               "axle_load_kN: the vehicle has no sprung mass or moving force to "
                               "scale (its axles carry only their own masses)");
            goto fail;
        }
        /* The axle that fixes s would not be the heaviest if another one,
         * carrying no sprung load (Fs <= 0: an axle without suspension, or
         * one a body's overhang lifts), already exceeds the target. */
        int worst = -1;
        for (int i = 0; i < p->n_axles; i++)
            if (worst < 0 || Fu[i] > Fu[worst])
                worst = i;
        int over = -1;
        if (s > 0)
            for (int i = 0; i < p->n_axles; i++)
                if (Fs[i] <= 0 && s * Fs[i] + Fu[i] > p->axle_load)
                    over = i;
        if (!(s > 0 && isfinite(s)) || over >= 0) {
            const int i = over >= 0 ? over : worst;
            const double alone = over >= 0 ? s * Fs[i] + Fu[i] : Fu[i];
            st = vbi_error_set(err, VBI_EINVAL,
                               "axle_load_kN: %.6g kN cannot be reached by scaling the sprung "
                               "masses (axle %d alone carries %.6g kN of unsprung mass)",
                               p->axle_load / 1e3, i, alone / 1e3);
            goto fail;
        }
        v->mass_scale = s;
        for (int i = 0; i < p->n_bodies; i++) {
            v->params.bodies[i].mass *= s;
            v->params.bodies[i].pitch_inertia *= s;
        }
        for (int i = 0; i < p->n_axles; i++)
            if (p->axles[i].is_force)
                v->params.axles[i].load *= s;
        assemble(v);
    }
    for (int i = 0; i < p->n_axles; i++)
        v->static_axle_load[i] = v->mass_scale * Fs[i] + Fu[i];
    /* A tyre cannot pull: a negative static load means the bodies' centres
     * of mass lie outside the wheelbase (or links lift an axle). */
    for (int i = 0; i < p->n_axles; i++)
        if (!(v->static_axle_load[i] > 0)) {
            st = vbi_error_set(err, VBI_EINVAL,
                               "axles.%d: its static load would be %.6g kN (a tyre cannot pull): "
                               "check the bodies' x (centres of mass) against the axle positions",
                               i, v->static_axle_load[i] / 1e3);
            goto fail;
        }

    v->total_mass = 0;
    for (int i = 0; i < p->n_bodies; i++)
        v->total_mass += v->params.bodies[i].mass;
    for (int i = 0; i < p->n_axles; i++)
        v->total_mass += v->params.axles[i].is_force ? v->params.axles[i].load / VBI_GRAVITY
                                                     : v->params.axles[i].mass;

    if (n > 0) {
        add_tyres(v, Kt);
        st = check_conditioning(v, Kt, err);
        if (st)
            goto fail;
        st = vbi_eigen_dense(n, Kt, v->M, work, NULL, err);
        if (st) {
            /* messages start with a key path of the vehicle; a failure that
             * the check above did not foresee is the vehicle's as a whole */
            vbi_error_prefix(err, "axles: the natural frequencies cannot be computed: ");
            goto fail;
        }
        for (int i = 0; i < n; i++)
            v->freq_hz[i] = sqrt(work[i] > 0 ? work[i] : 0) / (2 * 3.14159265358979323846);
    }
    vbi_free(Kt);
    vbi_free(work);
    *out = v;
    return VBI_OK;

nomem:
    st = vbi_error_set(err, VBI_ENOMEM, "out of memory building a vehicle");
fail:
    vbi_free(Kt);
    vbi_free(work);
    vbi_vehicle_destroy(v);
    return st;
}

double vbi_vehicle_body_point(const vbi_vehicle *v, int body, double x, const double *z)
{
    double w = z[v->body_dof[body]];
    if (v->pitch_dof[body] >= 0)
        w += z[v->pitch_dof[body]] * (v->params.bodies[body].x - x);
    return w;
}
