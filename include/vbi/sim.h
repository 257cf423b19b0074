/* vbi — the coupled vehicle–bridge stepper (module solve: src/solve/sim.c).
 *
 * Create -> step -> get -> destroy, the caller owns the loop (as with
 * SUNDIALS' CVODE in one-step mode):
 *
 *     vbi_sim *s;
 *     if (vbi_sim_create(&c, NULL, NULL, &s, &err)) ...;
 *     int mid;
 *     vbi_sim_add_site(s, 25.0, -1, &mid, &err);
 *     while (vbi_sim_vehicles_on(s)) {
 *         vbi_sim_step(s, 100, &err);
 *         vbi_section dyn;
 *         vbi_sim_site_response(s, mid, &dyn, NULL, NULL);
 *     }
 *     vbi_sim_destroy(s);
 *
 * Newmark average acceleration (beta = 1/4, gamma = 1/2) on [bridge
 * coordinates; vehicle DOFs] with the tyre contacts relocated and the
 * compression-only active set settled every step (README "How vbi solves").
 * The bridge is every free FE DOF (VBI_SOLVER_FEM) or the first k
 * mass-normalised modes (VBI_SOLVER_MODAL), behind one table of operations.
 * Step 0 is the initial state: vehicles at rest in static equilibrium on the
 * road at their start positions, the bridge at rest. The event has
 * vbi_sim_total_steps steps (until free_vibration seconds after the last
 * axle has left the bridge); stepping beyond is allowed (free vibration).
 * Units SI. Errors: a status from vbi/error.h and a message in *err. */
#ifndef VBI_SIM_H
#define VBI_SIM_H

#include "vbi/beam.h"
#include "vbi/case.h"
#include "vbi/error.h"
#include "vbi/modal.h"
#include "vbi/road.h"
#include "vbi/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vbi_model vbi_model; /* vbi/solve.h */
typedef struct vbi_sim vbi_sim;

/* The stepper for case `c` (read, not copied: it must outlive the stepper).
 * `model` may be NULL (built here) or one that vbi_model_serves(c); `road`
 * NULL (generated from c->road) or a profile covering vbi_case_road_range.
 * Both, when given, must outlive the stepper. VBI_EINVAL with the key path
 * for a case a run cannot take (daf point off the bridge, too many steps,
 * more modes than DOFs), VBI_ENOTPOSDEF, VBI_ENOMEM. *out NULL on error. */
vbi_status vbi_sim_create(const vbi_case *c, const vbi_model *model, const vbi_road *road,
                          vbi_sim **out, vbi_error *err);
void vbi_sim_destroy(vbi_sim *s); /* NULL allowed */

/* Advance n >= 0 steps of dt. VBI_EDIVERGED (the state is no longer finite),
 * VBI_ECONTACT (the active set did not settle), VBI_EINVAL (an axle left the
 * road profile), each with the step and time; the state is then that of the
 * last completed step. */
vbi_status vbi_sim_step(vbi_sim *s, long n, vbi_error *err);

long vbi_sim_step_index(const vbi_sim *s);  /* steps done so far              */
long vbi_sim_total_steps(const vbi_sim *s); /* steps of the whole event       */
long vbi_sim_exit_step(const vbi_sim *s);   /* last step with vehicles on     */
double vbi_sim_time(const vbi_sim *s);      /* s, step index x dt             */
double vbi_sim_dt(const vbi_sim *s);
/* Whether the vehicles are still integrated: until the step at which the
 * last axle has left the bridge (then they are frozen). */
int vbi_sim_vehicles_on(const vbi_sim *s);
/* Whether the whole event (vbi_sim_total_steps) has been run. */
int vbi_sim_done(const vbi_sim *s);

/* The state [bridge coordinates; vehicle DOFs]: *n entries of displacement,
 * velocity, acceleration (any pointer may be NULL); read-only, valid until
 * the next step. Bridge coordinates are FE DOFs (m, rad) or modal
 * coordinates; vbi_sim_bridge_coordinates says how many. */
const double *vbi_sim_state(const vbi_sim *s, int *n, const double **velocity,
                            const double **acceleration);
int vbi_sim_bridge_coordinates(const vbi_sim *s);
/* Modes the modal path integrates (0 on the fem path). */
int vbi_sim_modes_used(const vbi_sim *s);

/* The vehicles (after axle-load scaling) and where their DOFs start in the
 * vehicle part of the state. */
int vbi_sim_vehicle_count(const vbi_sim *s);
const vbi_vehicle *vbi_sim_vehicle(const vbi_sim *s, int i);
int vbi_sim_vehicle_offset(const vbi_sim *s, int i);
/* Highest natural frequency (Hz) of any vehicle on rigid ground. */
double vbi_sim_vehicle_frequency_max(const vbi_sim *s);
const vbi_bridge *vbi_sim_bridge(const vbi_sim *s);
const vbi_modes *vbi_sim_modes(const vbi_sim *s);
/* The DAF point (m): analysis.daf_point, or the mid-point of span 1. */
double vbi_sim_daf_point(const vbi_sim *s);

/* The contacts (every axle of every vehicle, in order): force (N,
 * compression positive, 0 when airborne), whether on the bridge, whether
 * lost (a tyre out of contact). Arrays of vbi_sim_contact_count entries,
 * valid until the next step. */
int vbi_sim_contact_count(const vbi_sim *s);
const double *vbi_sim_contact_forces(const vbi_sim *s);
const int *vbi_sim_contacts_on_bridge(const vbi_sim *s);
const int *vbi_sim_contacts_lost(const vbi_sim *s);
const int *vbi_sim_contact_vehicles(const vbi_sim *s); /* vehicle of each contact */
const double *vbi_sim_static_loads(const vbi_sim *s);  /* N, each contact's static load */

/* A response site: the section at x (m from the left abutment), seen from
 * the left (side < 0) or the right (side > 0) for the shear; is_support
 * marks a support section (only the shear is of interest there, which the
 * modal path then computes alone). The same section asked for twice gives
 * the same id. Allocates (do it before stepping); VBI_EINVAL for x off the
 * bridge, VBI_ENOMEM. */
vbi_status vbi_sim_add_site(vbi_sim *s, double x, int side, int *id, vbi_error *err);
vbi_status vbi_sim_add_support_site(vbi_sim *s, double x, int side, int *id, vbi_error *err);
/* The responses at site `id` now: dynamic (deflection positive up, moment
 * sagging positive, shear), static (the static axle loads at the same
 * positions) and the deck acceleration (m/s^2, up). Any pointer may be NULL.
 * Computed once per step (later calls reuse it); zero while no wheel has
 * reached the bridge. Modal with static correction: mode acceleration
 * (Craig & Kurdila 2006 §12.3); without: pure superposition. */
void vbi_sim_site_response(vbi_sim *s, int id, vbi_section *dynamic, vbi_section *stat,
                           double *acceleration);

/* Compute the responses of site `id` only for `fields` (VBI_SECTION_* bits,
 * vbi/beam.h): the others then read NaN. A site starts with every field;
 * the first call replaces that, later calls for the same id add to it (a
 * section two callers share computes what either asks for). */
void vbi_sim_site_restrict(vbi_sim *s, int id, int fields);

/* Kinetic plus strain energy of the bridge (J). */
double vbi_sim_bridge_energy(vbi_sim *s);

#ifdef __cplusplus
}
#endif

#endif
