/* vbi — planar multibody vehicles.
 *
 * A vehicle is rigid bodies (bounce, plus pitch when a pitch inertia is
 * given), axles (unsprung point masses with a bounce DOF each, tied to a body
 * by a suspension spring-dashpot or to nothing, and to the road by a tyre),
 * links (spring-dashpots between two bodies at a vehicle-frame position), and
 * moving constant forces (axles with a load and no mass, no DOF).
 *
 * Vehicle frame: positions x measured rearward from the front axle (front
 * axle at 0), m. Pitch theta is positive nose-up, so a point at x on a body
 * whose centre of mass is at x_b moves up by z_b + theta (x_b - x).
 *
 * DOFs are displacements from the static equilibrium on a flat, rigid road;
 * M, C, K hold bodies, axles, suspensions and links but not the tyres, which
 * act through the contact model. Gravity: g = VBI_GRAVITY.
 */
#ifndef VBI_VEHICLE_H
#define VBI_VEHICLE_H

#include "vbi/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VBI_GRAVITY 9.81 /* m/s^2, standard value rounded as in EN 1991-1-1 practice */
#define VBI_MAX_BODIES 16
#define VBI_MAX_AXLES 256 /* per vehicle: the input limit (a train of moving forces) */
#define VBI_MAX_LINKS 32
#define VBI_MAX_VEHICLES 16
#define VBI_NAME_SIZE 32
#define VBI_MAX_SPEED_POINTS 64 /* points of a speed profile */

typedef struct vbi_body_params {
    char name[VBI_NAME_SIZE];
    double mass;          /* kg, > 0                         */
    double pitch_inertia; /* kg m^2, about the centre of mass */
    int has_pitch;        /* pitch DOF when a pitch inertia is given */
    double x;             /* m, centre of mass in the vehicle frame  */
    double height;        /* m, centre of mass above the axles, >= 0: the
                           * inertial pitching moment m a h under an
                           * acceleration a (pitch DOF only); 0 = none */
} vbi_body_params;

typedef struct vbi_axle_params {
    double x;        /* m, vehicle frame                          */
    int is_force;    /* a moving constant force: load, no DOF     */
    double load;     /* N, downward, is_force only                */
    double mass;     /* kg, unsprung                              */
    double tyre_k;   /* N/m                                        */
    double tyre_c;   /* N s/m                                      */
    int body;        /* suspension body index, -1 = none           */
    double susp_k;   /* N/m                                        */
    double susp_c;   /* N s/m                                      */
} vbi_axle_params;

typedef struct vbi_link_params {
    int body[2];
    double x;        /* m, vehicle frame */
    double k, c;     /* N/m, N s/m       */
} vbi_link_params;

/* A point of a speed profile: the front axle's position along its direction
 * of travel (m past the abutment it enters by: the bridge's x for a +x
 * vehicle, L - x for a -x one; negative on the approach) and the speed
 * there (m/s, >= 0). The speed is linear in the position between points and
 * held before the first and after the last (vbi_vehicle_motion). */
typedef struct vbi_speed_point {
    double x;
    double speed;
} vbi_speed_point;

typedef struct vbi_vehicle_params {
    char name[VBI_NAME_SIZE];
    char key[VBI_NAME_SIZE]; /* config key path ("vehicle", "vehicles.1") for messages */
    int n_bodies, n_axles, n_links;
    vbi_body_params bodies[VBI_MAX_BODIES];
    vbi_axle_params axles[VBI_MAX_AXLES];
    vbi_link_params links[VBI_MAX_LINKS];
    double axle_load; /* N; > 0 scales sprung masses so the heaviest static axle load equals it */
    double start;     /* m of the front axle before the abutment it enters by, t = 0 */
    double speed;     /* m/s, > 0 (at t = 0; with a speed profile, the profile's
                       * speed at the start, which the motion does not read) */
    int direction;    /* >= 0: travels in +x from the left abutment (the default);
                       * < 0: in -x from the right abutment (vbi_vehicle_motion) */
    double acceleration; /* m/s^2 along the direction of travel, constant from
                          * t = 0 (negative: braking); 0 with a speed profile */
    int n_speed_points;  /* > 0: the speed follows speed_points instead   */
    vbi_speed_point speed_points[VBI_MAX_SPEED_POINTS];
} vbi_vehicle_params;

typedef struct vbi_vehicle {
    vbi_vehicle_params params; /* after axle_load scaling            */
    double mass_scale;         /* factor applied to sprung masses (1 if none) */
    int n_dofs;
    int body_dof[VBI_MAX_BODIES];  /* bounce DOF of each body          */
    int pitch_dof[VBI_MAX_BODIES]; /* pitch DOF or -1                  */
    int axle_dof[VBI_MAX_AXLES];   /* bounce DOF or -1 for a force     */
    double *M, *C, *K;             /* n_dofs^2, column-major           */
    double static_axle_load[VBI_MAX_AXLES]; /* N, downward, on a flat road */
    double *freq_hz;               /* n_dofs natural frequencies on rigid ground, ascending */
    double total_mass;             /* kg (force axles count load/g)    */
    double length;                 /* m, front to rear axle            */
} vbi_vehicle;

/* Validate, scale to axle_load, assemble M, C, K, solve the static axle loads
 * and the natural frequencies on rigid ground (tyres as springs to ground).
 * Axle-load scaling multiplies body masses, pitch inertias and moving-force
 * loads by one factor s so that the heaviest static axle load equals
 * axle_load; axle (unsprung) masses and all springs stay as given.
 * VBI_EINVAL names the offending item with the key path relative to the
 * vehicle ("bodies.1.mass", "axles.0.suspension.body", "axle_load_kN" when
 * no s > 0 reaches the target ...); VBI_ENOTPOSDEF names the body that is
 * not held (a mechanism: no spring of nonzero stiffness ties it to an axle,
 * or a pitching body is held at one x only), also when round-off would let
 * the Cholesky factorisation through. *out is the caller's; NULL on error. */
vbi_status vbi_vehicle_create(const vbi_vehicle_params *p, vbi_vehicle **out, vbi_error *err);
void vbi_vehicle_destroy(vbi_vehicle *v);

/* The generalised inertial loads of an acceleration a (m/s^2 along the
 * direction of travel) added to f (n_dofs): on each pitching body with a
 * height h, the moment m a h on its pitch DOF (N m, nose-up positive:
 * braking, a < 0, pitches the nose down). Bodies without height, or
 * without a pitch DOF, get none. Returns whether any load was added. */
int vbi_vehicle_inertial_loads(const vbi_vehicle *v, double a, double *f);

/* Vertical displacement of the vehicle-frame point x on body `body` for the
 * DOF vector z: z_b + theta (x_b - x). */
double vbi_vehicle_body_point(const vbi_vehicle *v, int body, double x, const double *z);

#ifdef __cplusplus
}
#endif

#endif
