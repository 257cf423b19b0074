/* vbi — the results of a run and the registry of output quantities
 * (module post: src/post/results.c, src/post/quantities.c). The recorder
 * (vbi/recorder.h) fills them; studies read them by name. */
#ifndef VBI_RESULTS_H
#define VBI_RESULTS_H

#include <stddef.h>

#include "vbi/case.h"
#include "vbi/error.h"
#include "vbi/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VBI_MAX_WARNINGS 16
#define VBI_WARNING_SIZE 256

/* One sign of one effect at a point (SPEC §2): magnitudes. dynamic_max is
 * the largest dynamic value of that sign over the event, static_max the
 * largest value of that sign of the quasi-static crossing of the static axle
 * loads, daf their ratio, NaN (null) where that sign's static extreme is zero
 * (up to round-off, see the recorder). A sign that never occurs has 0. */
typedef struct vbi_signed_peak {
    double dynamic_max, static_max, daf;
} vbi_signed_peak;

/* The signs: deflection down (z negative) and up, moment sagging (positive)
 * and hogging (negative); index of vbi_point_result's sign arrays. */
enum { VBI_DOWN = 0, VBI_UP = 1, VBI_SAGGING = 0, VBI_HOGGING = 1 };

/* Maxima at one response point. Per effect and sign in deflection[] and
 * moment[]; the governing sign of each is the one whose static extreme is
 * the larger (down / sagging on a tie), and the headline values
 * (deflection_max, ..., moment_daf) are the governing sign's. Accelerations
 * are absolute values (m/s^2). */
typedef struct vbi_point_result {
    double x;
    vbi_signed_peak deflection[2]; /* m:   [VBI_DOWN], [VBI_UP]          */
    vbi_signed_peak moment[2];     /* N m: [VBI_SAGGING], [VBI_HOGGING]  */
    int deflection_governing, moment_governing; /* 0 or 1: the index above */
    /* the governing sign's values (m, N m; DAF dimensionless) */
    double deflection_max, deflection_static_max, deflection_daf;
    double moment_max, moment_static_max, moment_daf;
    double moment_min;        /* most hogging moment (N m, negative)       */
    double acceleration_max;
    /* with a section: bottom-fibre tension and top-fibre compression, Pa */
    double stress_bottom_max, stress_top_min, stress_range;
} vbi_point_result;

/* Room for the longest history column name: "body_acceleration_m_s2_v"
 * (24), the vehicle index (at most 11), "_" and a body name (under
 * VBI_NAME_SIZE); every other column name is shorter than 48. */
#define VBI_HISTORY_NAME_SIZE (VBI_NAME_SIZE + 48)

typedef struct vbi_history {
    int n_cols;
    long n_rows;
    char (*names)[VBI_HISTORY_NAME_SIZE]; /* n_cols column names with units, unique */
    double *data;       /* n_rows x n_cols, row-major                  */
} vbi_history;

typedef struct vbi_results {
    vbi_solver solver;
    int modes;                 /* modes used (modal), 0 for fem           */
    int static_correction;
    double dt;
    long steps;
    double speed;              /* m/s of the first vehicle                */
    int bridge_dofs;
    int n_bridge_freq;
    double bridge_freq_hz[16];
    int vehicle_dofs;          /* all vehicles                            */
    int n_axles;               /* all vehicles                            */
    /* Per axle of all vehicles (n_axles entries each; owned, released by
     * vbi_results_free): no cap on the number of axles. */
    double *static_axle_load;  /* N                                        */
    int n_vehicle_freq;
    double vehicle_freq_hz[64];
    double daf_point;
    vbi_point_result daf;      /* at the DAF point                        */
    double shear_support_max, shear_support_static_max, shear_daf; /* N   */
    double acceleration_max;   /* deck, at the DAF point and points, m/s^2 */
    double *contact_force_max;
    double *contact_force_min;
    long *loss_steps;
    /* the same while the axle is on the bridge (the interaction, not the
     * run-up road) */
    double *contact_force_max_bridge;
    double body_acceleration_max; /* m/s^2, bounce of each vehicle's heaviest body */
    double body_acceleration_max_bridge; /* the same while the vehicle is on the bridge */
    int n_points;
    vbi_point_result points[VBI_MAX_POINTS];
    /* fatigue at the DAF point (when requested) */
    int has_fatigue;
    double fatigue_damage, fatigue_cycles, fatigue_equivalent_cycles;
    double resonance_risk;
    int n_warnings;
    char warnings[VBI_MAX_WARNINGS][VBI_WARNING_SIZE];
    double time_s, setup_s, integration_s; /* s, wall clock */
    double integration_cpu_s;  /* s, this thread's CPU time in the integration
                                  (benchmarks: unlike the wall clock it leaves out
                                  other processes); not in the run document */
    vbi_history history;       /* empty unless analysis.histories          */
} vbi_results;

/* Initialisation: vbi_run (and the recorder) zero the whole struct before
 * filling it, so it need not be zeroed before a run; on failure they
 * release what they allocated in it. vbi_results_free releases the per-axle arrays and the
 * history and accepts a zeroed struct (and NULL); a struct filled by hand
 * with arrays the library did not allocate must not be passed to it. */
void vbi_results_free(vbi_results *r);

/* The run document (SPEC §5) as a walk: every object, array, number,
 * string and boolean of it in document order, which the JSON writer, the
 * result names and their units all come from.
 *   open(key, is_array, hidden): an object or array begins; key is NULL at
 *     the top and inside arrays. hidden: absent from this run's document
 *     (stress without bridge.section, fatigue without it), its names exist
 *     (and read NaN); a visitor with skip_hidden is not shown it at all.
 *   numbers(key, v, n, unit, is_integer, is_array): one number (is_array 0,
 *     n 1) or an array of n; unit is a CSV suffix ("_m", "_Nm", "_N",
 *     "_Pa", "_m_s2", "_m_s", "_s", "_hz", "_kmh", "" dimensionless);
 *     is_integer: counts, printed as integers.
 *   text(key, s), boolean(key, b), close(). */
typedef struct vbi_results_visitor {
    void (*open)(void *user, const char *key, int is_array, int hidden);
    void (*close)(void *user);
    void (*numbers)(void *user, const char *key, const double *v, int n, const char *unit,
                    int is_integer, int is_array);
    void (*text)(void *user, const char *key, const char *s);
    void (*boolean)(void *user, const char *key, int b);
    void *user;
    int skip_hidden;
} vbi_results_visitor;

void vbi_results_visit(const vbi_results *r, const vbi_results_visitor *v);

/* Result names (for study and Sobol outputs, scan --output): the dotted
 * path of any number of the run document, array elements by their index
 * ("deflection.daf", "points.1.moment.hogging.daf", "contact.force_max.0",
 * "bridge.frequencies_hz.0"), and four aggregates over the axles
 * ("contact.force_max", "contact.force_min" and
 * "contact.force_max_on_bridge": the extreme; "contact.loss_steps": the sum).
 * Names have no length limit. vbi_results_value: VBI_EINVAL for a name that
 * is none, VBI_ECONFIG "NAME: ..." for an index beyond this run's (an output
 * point or axle it does not have). */
vbi_status vbi_results_value(const vbi_results *r, const char *name, double *value,
                             vbi_error *err);
/* Whether a name is a result name of some run (indices up to the largest
 * any run has). */
int vbi_results_name_known(const char *name);
/* Whether it is one of runs of case c (its output points and axles): the
 * message names the name and what the case has. VBI_ECONFIG. */
vbi_status vbi_results_name_check(const char *name, const vbi_case *c, vbi_error *err);
/* The unit suffix of a result for CSV column names ("_m", "_Nm", "_N",
 * "_m_s2", "_Pa", ...), "" for dimensionless results, counts, and names that
 * end in their unit already ("bridge.frequencies_hz.0"). */
const char *vbi_results_unit_suffix(const char *name);
/* The unit as the reference writes it: "m", "N m", "N", "Pa", "m/s²",
 * "m/s", "s", "Hz", "km/h", "—" (dimensionless); NULL for no result name. */
const char *vbi_results_unit(const char *name);
/* The names, comma-separated, into buf: array indices as "N"
 * ("points.N.deflection.daf"). */
void vbi_results_names(char *buf, size_t size);

#ifdef __cplusplus
}
#endif

#endif
