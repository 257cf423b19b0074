/* vbi — the response recorder (module post: src/post/recorder.c).
 *
 * The recorder observes a run step by step; it does not know the stepper.
 * It says which response sites it needs (the DAF point, the output points,
 * both sides of every support), receives one vbi_step_view per step (time,
 * contact forces, the responses at its sites, vehicle accelerations) and
 * owns every tracker: extremes and DAFs at the points, support shears,
 * contact-force extremes and loss steps, body accelerations, the time
 * histories, the fatigue count and the resonance risk. vbi_recorder_finish
 * writes them into a vbi_results.
 *
 * The history columns come from one table (src/post/quantities.c): a new
 * per-point quantity is one entry there. */
#ifndef VBI_RECORDER_H
#define VBI_RECORDER_H

#include "vbi/beam.h"
#include "vbi/error.h"
#include "vbi/modal.h"
#include "vbi/results.h"
#include "vbi/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the recorder is told once, before the first step. Pointers are read
 * during the run only (the caller keeps them alive). */
typedef struct vbi_recorder_params {
    const vbi_bridge *bridge;
    const vbi_modes *modes;    /* for the resonance risk                     */
    double f_cut_hz;           /* modes up to this frequency matter           */
    double daf_point;          /* m                                          */
    int n_points;
    const double *points;      /* m, output points                           */
    int histories;             /* keep time histories                         */
    long n_steps;              /* the run has steps 0..n_steps                */
    double fatigue_detail;     /* Pa, EN 1993-1-9 detail category; 0 = none  */
    double fatigue_gamma_Mf;
    int n_vehicles;
    const vbi_vehicle *const *vehicles;
    const int *vehicle_offset; /* first DOF of each vehicle in vehicle_acc  */
    int n_contacts;
    const double *static_load; /* N, per contact                             */
    const int *contact_vehicle;
} vbi_recorder_params;

/* A site the recorder needs responses at. */
typedef struct vbi_recorder_site {
    double x;
    int side;       /* -1 left of x, +1 right (shear)   */
    int is_support; /* only the shear is recorded there */
    int fields;     /* VBI_SECTION_* bits the recorder reads from the views */
} vbi_recorder_site;

/* One step as the recorder sees it. */
typedef struct vbi_step_view {
    long step;
    double t;                  /* s                                          */
    int vehicles_on;           /* vehicles still integrated (not yet left)   */
    const double *contact_force; /* N, compression positive, per contact     */
    const int *contact_on_bridge;
    const int *contact_lost;
    const vbi_section *dynamic;  /* per recorder site                        */
    const vbi_section *stat;     /* the static axle loads at the same place  */
    const double *acceleration;  /* m/s^2, deck, per recorder site           */
    const double *vehicle_acc;   /* m/s^2, every vehicle DOF                 */
    double bridge_energy;        /* J (read only with histories)             */
    int responses_zero;          /* every site response is exactly zero (no
                                    wheel has reached the bridge yet): the
                                    trackers, which zeros change only once,
                                    may skip them                            */
} vbi_step_view;

typedef struct vbi_recorder vbi_recorder;

/* VBI_ENOMEM (the histories: "set output.histories to false"). */
vbi_status vbi_recorder_create(const vbi_recorder_params *p, vbi_recorder **out,
                               vbi_error *err);
void vbi_recorder_destroy(vbi_recorder *rec); /* NULL allowed */

/* The sites, in the order the views must give their responses. */
int vbi_recorder_site_count(const vbi_recorder *rec);
const vbi_recorder_site *vbi_recorder_sites(const vbi_recorder *rec);
/* Whether the views must carry the bridge energy (histories). */
int vbi_recorder_wants_energy(const vbi_recorder *rec);

/* Observe one step (steps 0..n_steps, in order). Does not allocate. */
void vbi_recorder_observe(vbi_recorder *rec, const vbi_step_view *v);

/* Extremes, DAFs, fatigue, resonance risk, the lift-off warnings and the
 * histories (moved into r, so call once) into r, whose run description
 * (solver, frequencies, ...) the caller fills. VBI_ENOMEM. */
vbi_status vbi_recorder_finish(vbi_recorder *rec, vbi_results *r, vbi_error *err);

/* The per-axle arrays of r for n_axles axles (zeroed). VBI_ENOMEM. */
vbi_status vbi_results_alloc_axles(vbi_results *r, int n_axles, vbi_error *err);

/* Append a warning to r (dropped beyond VBI_MAX_WARNINGS). */
void vbi_results_warn(vbi_results *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#ifdef __cplusplus
}
#endif

#endif
