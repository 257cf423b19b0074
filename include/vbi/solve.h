/* vbi — coupled vehicle–bridge time integration and its results.
 *
 * Newmark-beta average acceleration (beta = 1/4, gamma = 1/2) on the coupled
 * system of bridge and vehicles, with the tyre contact relocated every step.
 * Two bridge representations behind one step interface:
 *   VBI_SOLVER_FEM   every FE DOF (banded operators, cost per step O(n));
 *   VBI_SOLVER_MODAL the first k mass-normalised modes (cost per step
 *                    independent of the number of elements).
 * Both share the vehicle, the contact law, the road and the post-processing.
 *
 * Threads. The library is made to be parallelised over cases (vbi_run is
 * thread-safe for distinct results; the study functions run cases in
 * parallel with OpenMP), not inside one: every step makes many small banded
 * and dense solves through LAPACKE/OpenBLAS, where BLAS threads cost more
 * than they gain and, beside OpenMP workers, oversubscribe the cores. A
 * program that links vbi should therefore run OpenBLAS single-threaded:
 * call vbi_blas_single_thread() once, before the first run and after any
 * openblas_set_num_threads of its own, or set OPENBLAS_NUM_THREADS=1 in the
 * environment before the program starts. openblas_set_num_threads(1) alone
 * is not enough: OpenBLAS starts its thread pool when it loads, and an idle
 * worker polls (sched_yield) for about 0.1 s before it sleeps, taking a core
 * from the caller's threads; the call then even rebuilds the pool. The vbi
 * command calls vbi_blas_single_thread first thing.
 */
#ifndef VBI_SOLVE_H
#define VBI_SOLVE_H

#include <stddef.h>

#include "vbi/beam.h"
#include "vbi/case.h"
#include "vbi/error.h"
#include "vbi/modal.h"
#include "vbi/results.h"
#include "vbi/road.h"
#include "vbi/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* OpenBLAS on one thread, its worker threads stopped (see Threads above;
 * nothing to stop in a serial OpenBLAS). Not thread-safe: call it before
 * starting threads. */
void vbi_blas_single_thread(void);

/* The bridge FE model with its modes and Rayleigh constants: built once per
 * bridge and shared, read-only, by every run on it (also across threads). */
typedef struct vbi_model vbi_model;

/* Build the FE model of `p`, solve for at least `min_modes` modes and every
 * mode up to `f_cut_hz` (0: none beyond min_modes), and calibrate the Rayleigh
 * damping at p->damping_modes. VBI_EINVAL/VBI_ENOTPOSDEF for a bad bridge
 * (messages start with the key path), VBI_ENOMEM. */
vbi_status vbi_model_create(const vbi_bridge_params *p, int min_modes, double f_cut_hz,
                            vbi_model **out, vbi_error *err);
void vbi_model_destroy(vbi_model *m);
const vbi_bridge *vbi_model_bridge(const vbi_model *m);
const vbi_modes *vbi_model_modes(const vbi_model *m);
/* Whether the model holds what a run of `c` needs (same bridge, enough
 * modes): studies use it to share one model between cases. */
int vbi_model_serves(const vbi_model *m, const vbi_case *c);

/* The modes a run of `c` needs: explicit analysis.modes, or the "auto" rule
 * (every mode up to f_cut = max(30 Hz, 1.5 f1, f3, 1.5 x the highest
 * vehicle frequency), at least 3; EN 1991-2 §6.4.6.5(3) for the bridge part)
 * -- *min_modes and *f_cut_hz are the arguments for vbi_model_create. */
vbi_status vbi_case_mode_needs(const vbi_case *c, int *min_modes, double *f_cut_hz,
                               vbi_error *err);

/* The model a run of `c` needs (its bridge, the modes of the "auto" rule or
 * analysis.modes, and at least `min_modes`): vbi_case_mode_needs followed by
 * vbi_model_create. */
vbi_status vbi_model_for_case(const vbi_case *c, int min_modes, vbi_model **out,
                              vbi_error *err);

/* The frequency (Hz) up to which bridge modes matter for `c` on model `m`:
 * f_cut = max(30 Hz, 1.5 f1, f3, 1.5 x the highest vehicle frequency) --
 * the "auto" rule, also used for the warnings, the critical speeds and the
 * resonance risk. */
vbi_status vbi_case_cutoff_hz(const vbi_case *c, const vbi_model *m, double *f_cut_hz,
                              vbi_error *err);

/* Simulate the crossing(s) of `c`. `model` may be NULL (built here) or one
 * that vbi_model_serves(c); `road` may be NULL (generated here from c->road)
 * or a profile covering the range vbi_case_road_range gives. Results are the
 * caller's (vbi_results_free). Input problems: VBI_EINVAL with a message
 * starting with the key path; VBI_EDIVERGED, VBI_ECONTACT with the step and
 * time. Thread-safe for distinct `out`. */
vbi_status vbi_run(const vbi_case *c, const vbi_model *model, const vbi_road *road,
                   vbi_results *out, vbi_error *err);

/* The stretch of road (m from the left abutment) the axles travel over from
 * t = 0 until the last axle leaves the bridge, with a margin. */
vbi_status vbi_case_road_range(const vbi_case *c, double *x_from, double *x_to,
                               vbi_error *err);

#ifdef __cplusplus
}
#endif

#endif
