/* Internal to src/solve: the shared model and the bridge subsystem that the
 * fem and modal paths implement behind one step interface. */
#ifndef VBI_SOLVE_INTERNAL_H
#define VBI_SOLVE_INTERNAL_H

#include "vbi/solve.h"

/* "auto" mode-count rule (README): every mode up to
 * f_cut = max(30 Hz, 1.5 f1, f3, 1.5 x highest vehicle frequency), >= 3. The
 * 30 Hz, 1.5 f1 and f3 terms are EN 1991-2:2003 §6.4.6.5(3); the vehicle term
 * keeps the bridge modes that the axle-hop modes drive. */
#define VBI_AUTO_MODES_MIN_HZ 30.0
#define VBI_AUTO_MODES_VEHICLE_FACTOR 1.5
#define VBI_AUTO_MODES_MIN_COUNT 3
/* Bridge frequencies the results report (bridge.frequencies_hz): the model
 * always holds this many modes, or every mode of a smaller FE model. */
#define VBI_REPORTED_MODES 10
/* A mode is resolved by average acceleration with dt <= T/20 (period
 * elongation below 1 %: Bathe 2014, Fig. 9.3); warnings use f_res = 1/(20 dt). */
#define VBI_DT_POINTS_PER_PERIOD 20.0
/* Contact active-set iterations allowed per step (each changes at least one
 * wheel; more than this means cycling). */
#define VBI_CONTACT_MAX_ITER(nc) (2 * (nc) + 8)

struct vbi_model {
    vbi_bridge *bridge;
    vbi_modes *modes;
    double f_cut_hz;
    int min_modes;
};

/* The auto cut-off frequency (Hz) for modes `md` and vehicles whose highest
 * natural frequency is f_vehicle_max. */
double solve_cutoff_hz(const vbi_modes *md, double f_vehicle_max);

/* The number of modes a modal run of `c` uses with model `m`. */
int solve_modes_used(const vbi_case *c, const vbi_model *m, double f_vehicle_max);

/* Prefix a vehicle constructor's message with the vehicle's key path. */
vbi_status solve_prefix_vehicle_error(const vbi_vehicle_params *p, vbi_error *err,
                                      vbi_status st);

/* Bridge parameters equal field by field (not memcmp: padding). */
int solve_bridge_params_equal(const vbi_bridge_params *a, const vbi_bridge_params *b);

#endif
