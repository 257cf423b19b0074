/* Ownership of the parts of a case that live outside the struct. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "vbi/case.h"

void vbi_case_free(vbi_case *c)
{
    if (!c)
        return;
    vbi_free(c->road_file_x);
    vbi_free(c->road_file_z);
    c->road_file_x = c->road_file_z = NULL;
    c->road.file_x = c->road.file_z = NULL;
    c->road.file_n = 0;
}

vbi_status vbi_case_copy(vbi_case *dst, const vbi_case *src, vbi_error *err)
{
    memcpy(dst, src, sizeof *dst);
    dst->road_file_x = dst->road_file_z = NULL;
    if (src->road_file_x && src->road.file_n > 0) {
        const size_t n = src->road.file_n;
        dst->road_file_x = vbi_malloc(n, sizeof(double));
        dst->road_file_z = vbi_malloc(n, sizeof(double));
        if (!dst->road_file_x || !dst->road_file_z) {
            vbi_free(dst->road_file_x);
            vbi_free(dst->road_file_z);
            dst->road_file_x = dst->road_file_z = NULL;
            return vbi_error_set(err, VBI_ENOMEM, "out of memory copying a case");
        }
        memcpy(dst->road_file_x, src->road_file_x, n * sizeof(double));
        memcpy(dst->road_file_z, src->road_file_z, n * sizeof(double));
    }
    dst->road.file_x = dst->road_file_x;
    dst->road.file_z = dst->road_file_z;
    return VBI_OK;
}

/* ---- where the wheels go ---------------------------------------------------- */

static double case_bridge_length(const vbi_case *c)
{
    double L = 0;
    for (int j = 0; j < c->bridge.n_spans; j++)
        L += c->bridge.span_length[j];
    return L;
}

static int direction_of(const vbi_vehicle_params *v) { return v->direction < 0 ? -1 : 1; }

/* ---- motion along the path ------------------------------------------------
 *
 * d(t) is the distance the front axle has travelled since t = 0, s = d -
 * start its position along the direction of travel past the abutment it
 * enters by (the coordinate of the speed profile's x). Three laws:
 *
 * - constant speed v: d = v t;
 * - constant acceleration a from t = 0: d = v0 t + a t^2/2, v = v0 + a t
 *   (uniformly accelerated rectilinear motion: Meriam & Kraige, Engineering
 *   Mechanics: Dynamics, 7th ed., sec. 2/2, eqs. 2/1-2/3); a braking
 *   vehicle (a < 0) that has stopped, t > -v0/a, stays where it stopped;
 * - a speed profile, v piecewise linear in s: on a piece from s_i with speed
 *   v_i and slope k = dv/ds, dv/dt = k v, so after a time tau on it
 *   v = v_i e^{k tau} and s - s_i = v_i (e^{k tau} - 1)/k (k != 0), v_i tau
 *   (k = 0); conversely tau = ln(1 + k (s - s_i)/v_i)/k; the acceleration
 *   is k v. Before the first point and after the last the speed is held.
 *   (expm1/log1p keep the small-k pieces exact to round-off.) */

/* One piece of a speed profile, from s0 (speed u0) to s1 (INFINITY for the
 * held speed after the last point), slope k = du/ds. */
typedef struct piece {
    double s0, s1, u0, k;
} piece;

/* The speed-profile piece that holds s, starting at s: j = 0 is the held
 * speed before the first point, j = n the held speed after the last. */
static void profile_piece_at(const vbi_vehicle_params *v, double s, piece *p, int *j)
{
    const vbi_speed_point *q = v->speed_points;
    const int n = v->n_speed_points;
    int i = 0;
    while (i < n && s >= q[i].x)
        i++;
    *j = i;
    p->s0 = s;
    if (i == 0 || i == n) {
        p->u0 = q[i == 0 ? 0 : n - 1].speed;
        p->k = 0;
        p->s1 = i == 0 ? q[0].x : INFINITY;
        return;
    }
    p->k = (q[i].speed - q[i - 1].speed) / (q[i].x - q[i - 1].x);
    p->u0 = q[i - 1].speed + p->k * (s - q[i - 1].x);
    p->s1 = q[i].x;
}

/* The piece after piece j (which ended at a point). */
static void profile_next(const vbi_vehicle_params *v, int *j, piece *p)
{
    profile_piece_at(v, v->speed_points[*j].x, p, j);
}

/* Time (s) to travel ds >= 0 on piece p (INFINITY if it never gets there). */
static double piece_time(const piece *p, double ds)
{
    if (!(p->u0 > 0))
        return ds > 0 ? INFINITY : 0;
    if (p->k == 0)
        return ds / p->u0;
    const double r = p->k * ds / p->u0;
    return r <= -1 ? INFINITY : log1p(r) / p->k;
}

static void profile_motion(const vbi_vehicle_params *v, double t, double *dist, double *speed,
                           double *accel)
{
    piece p;
    int j;
    profile_piece_at(v, -v->start, &p, &j);
    double t0 = 0;
    for (;;) {
        const double tp = piece_time(&p, p.s1 - p.s0);
        if (t - t0 <= tp || !isfinite(tp))
            break;
        t0 += tp;
        profile_next(v, &j, &p);
    }
    const double tau = t - t0;
    if (p.k == 0) {
        *dist = p.s0 + p.u0 * tau + v->start;
        *speed = p.u0;
        *accel = 0;
    } else {
        *dist = p.s0 + p.u0 * expm1(p.k * tau) / p.k + v->start;
        *speed = p.u0 * exp(p.k * tau);
        *accel = p.k * *speed;
    }
}

static double profile_time(const vbi_vehicle_params *v, double d)
{
    const double s = d - v->start;
    piece p;
    int j;
    profile_piece_at(v, -v->start, &p, &j);
    double t = 0;
    while (s > p.s1) {
        t += piece_time(&p, p.s1 - p.s0);
        if (!isfinite(t))
            return t;
        profile_next(v, &j, &p);
    }
    return t + piece_time(&p, s - p.s0);
}

/* Distance travelled along the path (m), speed (m/s, >= 0) and
 * acceleration along the path (m/s^2) at t. */
static void path_motion(const vbi_vehicle_params *v, double t, double *dist, double *speed,
                        double *accel)
{
    if (v->n_speed_points > 0) {
        profile_motion(v, t, dist, speed, accel);
        return;
    }
    const double a = v->acceleration;
    if (a == 0) { /* the constant-speed path, exactly as before accelerations */
        *dist = v->speed * t;
        *speed = v->speed;
        *accel = 0;
        return;
    }
    const double t_stop = a < 0 ? -v->speed / a : INFINITY;
    if (t >= t_stop) {
        *dist = -v->speed * v->speed / (2 * a);
        *speed = 0;
        *accel = 0;
        return;
    }
    *dist = v->speed * t + 0.5 * a * t * t;
    *speed = v->speed + a * t;
    *accel = a;
}

/* The time at which the distance travelled reaches d (INFINITY if never). */
static double path_time(const vbi_vehicle_params *v, double d)
{
    if (v->n_speed_points > 0)
        return profile_time(v, d);
    const double a = v->acceleration;
    if (a == 0)
        return d / v->speed;
    /* the root of v0 t + a t^2/2 = d in the form without cancellation */
    const double disc = v->speed * v->speed + 2 * a * d;
    if (disc < 0)
        return INFINITY;
    return 2 * d / (v->speed + sqrt(disc));
}

void vbi_vehicle_motion(const vbi_vehicle_params *v, double L, double t, vbi_motion *m)
{
    double d, sp, ac;
    path_motion(v, t, &d, &sp, &ac);
    const int dir = direction_of(v);
    m->x = dir > 0 ? -v->start + d : L + v->start - d;
    m->velocity = dir * sp;
    m->acceleration = dir * ac;
    m->speed = sp;
    m->path_acceleration = ac;
}

double vbi_vehicle_axle_x(const vbi_vehicle_params *v, double x_front, double offset)
{
    return x_front - direction_of(v) * offset;
}

static double vehicle_length(const vbi_vehicle_params *v)
{
    double len = 0;
    for (int a = 0; a < v->n_axles; a++)
        len = fmax(len, v->axles[a].x);
    return len;
}

double vbi_vehicle_exit_time(const vbi_vehicle_params *v, double L)
{
    /* the last axle leaves the far abutment: start + L + len travelled */
    return path_time(v, v->start + L + vehicle_length(v));
}

double vbi_vehicle_speed_at_start(const vbi_vehicle_params *v)
{
    if (v->n_speed_points == 0)
        return v->speed;
    piece p;
    int j;
    profile_piece_at(v, -v->start, &p, &j);
    return p.u0;
}

double vbi_vehicle_speed_max(const vbi_vehicle_params *v, double L)
{
    if (v->n_speed_points == 0 && v->acceleration == 0)
        return v->speed;
    const double t_exit = vbi_vehicle_exit_time(v, L);
    vbi_motion m0, m1;
    vbi_vehicle_motion(v, L, 0, &m0);
    vbi_vehicle_motion(v, L, isfinite(t_exit) ? t_exit : 0, &m1);
    double vmax = fmax(m0.speed, m1.speed);
    /* a profile's extremes are at its points */
    const double s_exit = L + vehicle_length(v);
    for (int i = 0; i < v->n_speed_points; i++)
        if (v->speed_points[i].x > -v->start && v->speed_points[i].x < s_exit)
            vmax = fmax(vmax, v->speed_points[i].speed);
    return vmax;
}

void vbi_vehicle_speed_range(const vbi_vehicle_params *v, double L, double *vmin, double *vmax)
{
    if (v->n_speed_points == 0 && v->acceleration == 0) {
        *vmin = *vmax = v->speed;
        return;
    }
    /* from the front axle's arrival at the entry abutment (t = 0 if it
     * starts there) to the last axle's departure */
    const double t0 = path_time(v, v->start), t1 = vbi_vehicle_exit_time(v, L);
    vbi_motion m0, m1;
    vbi_vehicle_motion(v, L, t0, &m0);
    vbi_vehicle_motion(v, L, isfinite(t1) ? t1 : t0, &m1);
    *vmin = fmin(m0.speed, m1.speed);
    *vmax = fmax(m0.speed, m1.speed);
    const double s_exit = L + vehicle_length(v);
    for (int i = 0; i < v->n_speed_points; i++)
        if (v->speed_points[i].x > 0 && v->speed_points[i].x < s_exit) {
            *vmin = fmin(*vmin, v->speed_points[i].speed);
            *vmax = fmax(*vmax, v->speed_points[i].speed);
        }
}

vbi_status vbi_vehicle_motion_check(const vbi_vehicle_params *v, double L, char *key,
                                    size_t key_size, vbi_error *err)
{
    const double len = vehicle_length(v);
    const double s_exit = L + len;
    if (v->n_speed_points > 0) {
        if (vbi_vehicle_speed_at_start(v) <= 0) {
            snprintf(key, key_size, "speed_profile.0.speed_kmh");
            return vbi_error_set(err, VBI_EINVAL,
                                 "the vehicle stands still at its start (x = %.6g m): the speed "
                                 "there must be positive",
                                 -v->start);
        }
        for (int i = 0; i < v->n_speed_points; i++) {
            const vbi_speed_point *q = &v->speed_points[i];
            if (q->speed <= 0 && q->x > -v->start && q->x <= s_exit) {
                snprintf(key, key_size, "speed_profile.%d.speed_kmh", i);
                return vbi_error_set(err, VBI_EINVAL,
                                     "the vehicle comes to a stop at x = %.6g m, before its last "
                                     "axle has left the bridge (x = %.6g m for the front axle, "
                                     "%.6g m behind it) (got %.6g km/h)",
                                     q->x, s_exit, len, q->speed * 3.6);
            }
        }
        return VBI_OK;
    }
    const double a = v->acceleration;
    if (a < 0) {
        const double d_stop = v->speed * v->speed / (-2 * a);
        const double d_need = v->start + s_exit;
        if (!(d_stop > d_need)) {
            snprintf(key, key_size, "acceleration");
            return vbi_error_set(err, VBI_EINVAL,
                                 "braking from %.6g km/h, the vehicle stops after %.6g m, before "
                                 "its last axle has left the bridge (%.6g m from its start); it "
                                 "needs a deceleration below %.6g m/s^2 (got %.6g m/s^2)",
                                 v->speed * 3.6, d_stop, d_need,
                                 v->speed * v->speed / (2 * d_need), a);
        }
    }
    return VBI_OK;
}

vbi_status vbi_case_wheel_path(const vbi_case *c, double *x_from, double *x_to, vbi_error *err)
{
    if (c->n_vehicles < 1)
        return vbi_error_set(err, VBI_EINVAL,
                             "vehicle: a run needs a vehicle (\"vehicle\" or \"vehicles\")");
    /* The vehicles are integrated until the last axle of the last vehicle
     * leaves the bridge, at t_exit (as vbi_run and vbi_case_road_range).
     * Motion is monotone (a vehicle never stops or turns), so each axle's
     * extent is between its positions at 0 and t_exit. */
    const double L = case_bridge_length(c);
    double t_exit = 0;
    for (int i = 0; i < c->n_vehicles; i++)
        t_exit = fmax(t_exit, vbi_vehicle_exit_time(&c->vehicles[i], L));
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < c->n_vehicles; i++) {
        const vbi_vehicle_params *v = &c->vehicles[i];
        vbi_motion m0, m1;
        vbi_vehicle_motion(v, L, 0, &m0);
        vbi_vehicle_motion(v, L, t_exit, &m1);
        for (int a = 0; a < v->n_axles; a++) {
            const double x0 = vbi_vehicle_axle_x(v, m0.x, v->axles[a].x);
            const double x1 = vbi_vehicle_axle_x(v, m1.x, v->axles[a].x);
            lo = fmin(lo, fmin(x0, x1));
            hi = fmax(hi, fmax(x0, x1));
        }
    }
    *x_from = lo;
    *x_to = hi;
    return VBI_OK;
}

double vbi_case_road_margin(const vbi_case *c)
{
    /* The same margin as vbi_case_road_range adds (tests/test_road.c checks
     * that the two agree): a fixed metre, more only for absurdly coarse
     * steps, plus one grid spacing. */
    const double L = case_bridge_length(c);
    double vmax = 0;
    for (int i = 0; i < c->n_vehicles; i++)
        vmax = fmax(vmax, vbi_vehicle_speed_max(&c->vehicles[i], L));
    return fmax(1.0, 2 * vmax * c->analysis.dt) +
           (c->road.spacing > 0 ? c->road.spacing : VBI_ROAD_DEFAULT_SPACING);
}
