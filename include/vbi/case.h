/* vbi — one case: the bridge, the vehicles, the road and the analysis
 * settings that a run needs (module case: src/case/case.c, the layer below
 * post, solve, study and io). Plain values except the road file arrays,
 * which vbi_case_free releases. */
#ifndef VBI_CASE_H
#define VBI_CASE_H

#include <stddef.h>

#include "vbi/beam.h"
#include "vbi/error.h"
#include "vbi/road.h"
#include "vbi/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VBI_MAX_STEPS 50000000L /* refuse runs longer than this many steps */
#define VBI_MAX_POINTS 64

/* The bridge representation of a run:
 *   VBI_SOLVER_FEM   every FE DOF (banded operators, cost per step O(n));
 *   VBI_SOLVER_MODAL the first k mass-normalised modes (cost per step
 *                    independent of the number of elements). */
typedef enum vbi_solver { VBI_SOLVER_MODAL = 0, VBI_SOLVER_FEM } vbi_solver;

typedef enum vbi_contact_law {
    VBI_CONTACT_COMPRESSION_ONLY = 0, /* the tyre pushes, never pulls      */
    VBI_CONTACT_LINEAR                /* the tyre may pull (for comparison) */
} vbi_contact_law;

typedef struct vbi_analysis_params {
    double dt;             /* s, > 0                                        */
    vbi_solver solver;
    int modes;             /* modal: number of modes; 0 = "auto"            */
    int static_correction; /* modal: mode-acceleration correction of outputs */
    vbi_contact_law contact;
    double free_vibration; /* s after the last axle leaves the bridge       */
    double daf_point;      /* m; NaN = mid-point of the first span          */
    int n_points;
    double points[VBI_MAX_POINTS]; /* m, extra output points              */
    /* Record time histories into vbi_results.history. vbi_doc_to_case
     * sets it from output.histories (default true), the key that lets
     * `vbi run --out` write them; the command clears it when nothing will
     * write them. Recording costs about as much as the rest of a modal
     * step (the arrays' first touch): clear it when r->history goes unread. */
    int histories;
    /* Fatigue, computed whenever bridge.section is given: rainflow of the
     * DAF-point bottom-fibre stress against the EN 1993-1-9 curve of this
     * detail category (Pa; default 71 MPa) and partial factor. */
    double fatigue_detail;
    double fatigue_gamma_Mf;
    /* Design-code comparison: distance (m) of the DAF point from an
     * expansion joint; NaN = distance to the nearer bridge end. */
    double joint_distance;
} vbi_analysis_params;

/* How the configuration gave the values the reader derives others from, so
 * that a study can vary one of them on the validated case and derive the
 * rest again as the reader does (vbi_case_apply in vbi/config.h), without
 * reading the document again. Filled by the reader (known = 1); all zero
 * (a case built by hand): every value as it stands in the case. */
typedef struct vbi_case_given {
    int known;
    int E_given, I_given;               /* bridge.EI = E x I per span       */
    double E_span[VBI_MAX_SPANS];       /* Pa, when E_given                 */
    double I_span[VBI_MAX_SPANS];       /* m^4, when I_given                */
    int daf_point_default;              /* daf_point = mid-point of span 0  */
    int has_speed;                      /* analysis.speed(_kmh) given       */
    double speed;                       /* m/s, the analysis speed          */
    double approach_length;             /* m, road.approach_length          */
    unsigned char speed_from_analysis[VBI_MAX_VEHICLES];
    unsigned char start_from_approach[VBI_MAX_VEHICLES];
    char road_class;                    /* road.class: 0 absent, 'S' "smooth", 'A'..'H' */
    int has_gd;                         /* road.Gd_n0 given: gd_n0 below    */
    double gd_n0;                       /* m^3                              */
} vbi_case_given;

/* One complete case: everything vbi_run needs. Plain values except the road
 * file arrays, which vbi_case_free releases.
 *
 * Initialisation: vbi_doc_to_case and vbi_case_copy fill the whole struct
 * (they need no zeroing before) except the vehicle slots beyond n_vehicles,
 * which nothing reads: vbi_doc_to_case leaves them as they were (a struct
 * on the stack is not touched there), vbi_case_copy copies them. A case
 * built by hand must start zeroed
 * (vbi_case c = {0}; or memset) and then get vbi_road_params_default for
 * its road: vbi_case_free frees road_file_x/road_file_z, which must be NULL
 * unless they were allocated with the library's allocator, and counts a
 * hand-made case leaves alone (output points, features, links) are then 0.
 * Every vehicle needs its own speed (m/s) and start (m) set: the reader
 * resolves "from the analysis" into them, vbi_run does not. */
typedef struct vbi_case {
    vbi_bridge_params bridge;
    int n_vehicles;
    vbi_vehicle_params vehicles[VBI_MAX_VEHICLES];
    vbi_road_params road;
    double *road_file_x, *road_file_z; /* owned; road.file_x/file_z point here */
    char road_class;                   /* 'A'..'H', or 0 for smooth/explicit Gd_n0  */
    int road_gd_random;                /* Gd(n0) drawn within the class from the seed */
    vbi_analysis_params analysis;
    vbi_case_given given; /* for studies; ignored by vbi_run */
} vbi_case;

/* Release what the case owns (not the struct itself). NULL allowed. */
void vbi_case_free(vbi_case *c);
/* Deep copy (road file arrays duplicated). VBI_ENOMEM. */
vbi_status vbi_case_copy(vbi_case *dst, const vbi_case *src, vbi_error *err);

/* Where a vehicle is at time t (s) on a bridge of length L (m): its front
 * axle's position x (m from the left abutment), velocity dx/dt (m/s,
 * negative for a vehicle travelling in -x) and acceleration d2x/dt2
 * (m/s^2). A +x vehicle's front axle starts `start` m before the left
 * abutment, a -x vehicle's `start` m beyond the right one (x = L + start).
 * The one description of motion: contacts, the static counterpart, exit
 * times, road ranges and histories all use it. */
typedef struct vbi_motion {
    double x;
    double velocity;
    double acceleration;
    double speed;             /* m/s, |velocity|                              */
    double path_acceleration; /* m/s^2 along the direction of travel          */
} vbi_motion;
/* The law of motion: constant speed; or constant acceleration from t = 0
 * (x = x0 + v0 t + a t^2/2; a braking vehicle, once stopped, stays); or a
 * speed profile, v linear in the front axle's position between its points
 * and held before the first and after the last (src/case/case.c). */
void vbi_vehicle_motion(const vbi_vehicle_params *v, double L, double t, vbi_motion *m);
/* The position (m) of the axle `offset` m behind the front axle (vehicle
 * frame) when the front axle is at x_front. */
double vbi_vehicle_axle_x(const vbi_vehicle_params *v, double x_front, double offset);
/* The time (s) at which the vehicle's last axle leaves [0, L]; INFINITY if
 * it stops before (vbi_vehicle_motion_check refuses that). */
double vbi_vehicle_exit_time(const vbi_vehicle_params *v, double L);
/* The speed (m/s) at t = 0: `speed`, or the speed profile's at the start. */
double vbi_vehicle_speed_at_start(const vbi_vehicle_params *v);
/* The highest speed (m/s) from t = 0 to the exit time (`speed` at
 * constant speed). */
double vbi_vehicle_speed_max(const vbi_vehicle_params *v, double L);
/* The lowest and highest speed (m/s) while the vehicle is on the bridge,
 * from its front axle's arrival to its last axle's departure (both
 * `speed` at constant speed). */
void vbi_vehicle_speed_range(const vbi_vehicle_params *v, double L, double *vmin, double *vmax);
/* Whether the motion takes the vehicle off a bridge of length L: a braking
 * vehicle, or a speed profile, that would come to a stop (or stands still
 * at its start) before its last axle has left the bridge is VBI_EINVAL,
 * with the key relative to the vehicle ("acceleration",
 * "speed_profile.2.speed_kmh") in key and the reason in err. */
vbi_status vbi_vehicle_motion_check(const vbi_vehicle_params *v, double L, char *key,
                                    size_t key_size, vbi_error *err);

/* The wheel path: from the lowest position any axle takes between t = 0
 * and the time the last axle of the last vehicle leaves the bridge to the
 * highest, m from the left abutment, over every vehicle (for +x vehicles
 * the rear axle's first position to the front axle's last). vbi_case_road_range is this widened by
 * vbi_case_road_margin at both ends; a road profile file need only cover the
 * wheel path (road.file_slack). VBI_EINVAL without a vehicle. */
vbi_status vbi_case_wheel_path(const vbi_case *c, double *x_from, double *x_to, vbi_error *err);
double vbi_case_road_margin(const vbi_case *c);

#ifdef __cplusplus
}
#endif

#endif
