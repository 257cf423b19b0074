/* vbi — Euler–Bernoulli beam finite elements for the bridge.
 *
 * Two-node Hermite elements with a vertical displacement w (m, positive up)
 * and a rotation theta = dw/dx (rad) per node; consistent mass. Spans are
 * continuous over interior supports. Restrained DOFs are eliminated (not
 * penalised); support springs add to the stiffness of free DOFs.
 *
 * Matrices are symmetric banded, LAPACK upper storage (column-major, leading
 * dimension kd + 1): entry (i, j), i <= j, sits at band[(kd + i - j) + j *
 * (kd + 1)]. With nodes numbered left to right, kd = 3.
 *
 * Sign conventions (SPEC §2): w up; sagging moment M = EI w'' positive;
 * shear V = dM/dx. Point loads are vertical forces, positive up (a wheel
 * pressing down is a negative load).
 */
#ifndef VBI_BEAM_H
#define VBI_BEAM_H

#include <stddef.h>

#include "vbi/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VBI_MAX_SPANS 64
#define VBI_MAX_ELEMENTS_PER_SPAN 4000
#define VBI_MAX_ELEMENTS 20000
#define VBI_MAX_SEGMENTS 64

/* A stretch [from, to] (m from the left abutment, inside one span) whose EI
 * and mass per length are the span's times these factors (> 0): a damaged
 * zone, a haunch, a heavier deck. The mesh puts nodes at from and to. */
typedef struct vbi_segment {
    double from, to;     /* m, from < to, both within one span */
    double EI_factor;    /* > 0 */
    double mass_factor;  /* > 0 */
} vbi_segment;

typedef enum vbi_support_type {
    VBI_SUPPORT_PINNED = 0, /* w = 0, theta free (the default)           */
    VBI_SUPPORT_FIXED,      /* w = 0, theta = 0                          */
    VBI_SUPPORT_SPRING,     /* w restrained by k_vertical, theta by k_rotation */
    VBI_SUPPORT_FREE        /* no restraint (a cantilever tip)           */
} vbi_support_type;

typedef struct vbi_support {
    vbi_support_type type;
    double k_vertical; /* N/m, SPRING only (>= 0)     */
    double k_rotation; /* N m/rad, SPRING only (>= 0) */
} vbi_support;

/* Everything that defines a bridge; a plain value (copy with =). */
typedef struct vbi_bridge_params {
    int n_spans;
    double span_length[VBI_MAX_SPANS];     /* m                          */
    int elements_per_span;
    double EI[VBI_MAX_SPANS];              /* N m^2, per span            */
    double mass_per_length[VBI_MAX_SPANS]; /* kg/m, per span             */
    vbi_support supports[VBI_MAX_SPANS + 1];
    /* Rayleigh damping: ratio[i] at mode number modes[i] (1-based). */
    double damping_ratio[2];
    int damping_modes[2];
    /* Optional section for fibre stresses: sigma = -M z / I. */
    int has_section;
    double section_I;    /* m^4 */
    double z_top;        /* m, above the neutral axis (> 0) */
    double z_bottom;     /* m, below (< 0)                  */
    /* Segments with their own EI and mass factors (none overlap). */
    int n_segments;
    vbi_segment segments[VBI_MAX_SEGMENTS];
} vbi_bridge_params;

/* The assembled model. Fields are read-only for users. Each span has
 * elements_per_span equal elements, split further at segment ends that do
 * not fall on a node (so n_elements >= n_spans * elements_per_span). */
typedef struct vbi_bridge {
    vbi_bridge_params params;
    int n_nodes, n_elements, n_dofs, kd;
    double length;     /* m, total                                   */
    double *x_node;    /* n_nodes, m                                 */
    double *el_EI;     /* n_elements                                 */
    double *el_mass;   /* n_elements, kg/m                           */
    int *dof;          /* 2 n_nodes: free-DOF index of w, theta of each node, -1 if restrained */
    int *support_node; /* n_spans + 1 node indices                   */
    double *K_band;    /* (kd + 1) x n_dofs, upper band, N/m etc.     */
    double *M_band;    /* (kd + 1) x n_dofs                           */
    double *K_chol;    /* banded Cholesky factor of K (static solves) */
    double rayleigh_alpha; /* 1/s, C = alpha M + beta K; set by vbi_bridge_set_damping */
    double rayleigh_beta;  /* s                                                      */
} vbi_bridge;

/* Validate `p` and assemble K and M; factor K for static solves.
 * VBI_EINVAL for an invalid parameter (message names it), VBI_ENOTPOSDEF when
 * the supports leave a mechanism, VBI_ENOMEM. *out is the caller's. */
vbi_status vbi_bridge_create(const vbi_bridge_params *p, vbi_bridge **out, vbi_error *err);
void vbi_bridge_destroy(vbi_bridge *b);

/* Element matrices of a Hermite beam element of length le (m), bending
 * stiffness EI (N m^2) and mass per length m (kg/m), DOF order
 * (w_a, theta_a, w_b, theta_b), column-major 4x4 (Przemieniecki 1968,
 * "Theory of Matrix Structural Analysis", §5.3 and §11.3). */
void vbi_beam_element_stiffness(double le, double EI, double Ke[16]);
void vbi_beam_element_mass(double le, double m, double Me[16]);

/* Hermite shape functions at local coordinate s in [0, le] and their first
 * and second derivatives with respect to x. */
void vbi_beam_shape(double le, double s, double N[4], double dN[4], double d2N[4]);

/* Where x falls on the bridge: the element, the local coordinate and the
 * global free-DOF indices of its four DOFs (-1 for a restrained one).
 * `side` < 0 picks the element to the left of a node, otherwise the one to the
 * right (at the bridge ends the only element). Returns 0 if x is outside
 * [0, length] (then nothing is written). */
typedef struct vbi_locator {
    int element;
    double s;     /* m, from the element's left node */
    double le;    /* m, element length               */
    int dofs[4];
    double N[4], dN[4], d2N[4];
} vbi_locator;
int vbi_bridge_locate(const vbi_bridge *b, double x, int side, vbi_locator *loc);
/* The same, searching from element `near` (any value; the element found
 * last for a point that moves a little each step, where the walk is a step
 * or two instead of a bisection), without the curvatures: the same result
 * as vbi_bridge_locate except that d2N is left as it was. */
int vbi_bridge_locate_near(const vbi_bridge *b, double x, int side, int near, vbi_locator *loc);

/* A vertical point load (N, positive up) at x (m from the left abutment). */
typedef struct vbi_point_load {
    double x;
    double force;
} vbi_point_load;

/* Assemble the consistent load vector of point loads into f[0..n_dofs)
 * (added to what is there). Loads outside the bridge are ignored. */
void vbi_bridge_load_vector(const vbi_bridge *b, const vbi_point_load *loads, int n_loads,
                            double *f);

/* Static displacements u[0..n_dofs) (m, rad) under point loads. */
vbi_status vbi_bridge_static(const vbi_bridge *b, const vbi_point_load *loads, int n_loads,
                             double *u, vbi_error *err);

/* y = A x for a symmetric matrix A of order n in upper band storage. */
void vbi_band_symv(int n, int kd, const double *band, const double *x, double *y);

/* Internal forces at a section from element equilibrium (not interpolated
 * curvature), exact for point loads anywhere:
 *   nodal end forces  f = Ke (d + beta d') + Me (d'' + alpha d') - sum N(s_i)^T P_i
 *   M(x) = s F_a - M_a + sum_{s_i<=s} (s - s_i) P_i + int_0^s (s - t) q(t) dt
 *   V(x) = F_a + sum_{s_i<s or <=s} P_i + int_0^s q(t) dt
 * with q = -m (w'' + alpha w') the distributed inertia and mass-proportional
 * damping, interpolated with the same Hermite functions; alpha, beta the
 * Rayleigh constants. d, dv, da are the element's local DOF values
 * (displacement, velocity, acceleration; NULL velocity/acceleration = 0).
 * Loads are those of the element that owns them (see vbi_bridge_locate with
 * side +1: a load at a node belongs to the element on its right, at the right
 * end to the last element). `side` < 0 gives V(x-), > 0 V(x+). The
 * deflection is the Hermite interpolant plus, inside a loaded element, the
 * clamped–clamped deflection of its point loads, so static deflections are
 * exact everywhere.
 */
typedef struct vbi_section {
    double deflection; /* m, w (positive up)        */
    double slope;      /* rad                       */
    double moment;     /* N m, sagging positive     */
    double shear;      /* N                         */
} vbi_section;

/* The fields of a section response, as bits: what a response site computes
 * (vbi_sim_site_restrict) and what a recorder needs. The static ones are
 * the same fields under the static axle loads. */
enum {
    VBI_SECTION_DEFLECTION = 1 << 0,
    VBI_SECTION_SLOPE = 1 << 1,
    VBI_SECTION_MOMENT = 1 << 2,
    VBI_SECTION_SHEAR = 1 << 3,
    VBI_SECTION_STATIC_DEFLECTION = 1 << 4,
    VBI_SECTION_STATIC_SLOPE = 1 << 5,
    VBI_SECTION_STATIC_MOMENT = 1 << 6,
    VBI_SECTION_STATIC_SHEAR = 1 << 7,
    VBI_SECTION_ACCELERATION = 1 << 8,
    VBI_SECTION_ALL = (1 << 9) - 1
};

void vbi_element_section(const vbi_bridge *b, int element, const double d[4],
                         const double dv[4], const double da[4], const vbi_point_load *loads,
                         int n_loads, double s, int side, vbi_section *out);

/* The same, precomputed for a fixed section: the internal forces are linear
 * in the element's DOF values, so a section at a fixed x reduces to row
 * vectors (moment = Mk.(d + beta dv) + Mm.(da + alpha dv) + load terms, and
 * likewise shear), prepared once and applied every time step. */
typedef struct vbi_section_op {
    int element, side;
    double s, le, EI;
    double N[4], dN[4];  /* deflection and slope rows           */
    double Mk[4], Mm[4]; /* moment rows (stiffness, mass part)  */
    double Vk[4], Vm[4]; /* shear rows                          */
} vbi_section_op;

/* A point load already located: element, local coordinate s (m), force (N,
 * up). Built with vbi_bridge_locate(+1), so a load at a node belongs to the
 * element on its right. */
typedef struct vbi_located_load {
    int element;
    double s;
    double force;
    double N[2]; /* Hermite N1, N2 at s (the fixed-end forces at the left node) */
} vbi_located_load;

void vbi_section_prepare(const vbi_bridge *b, int element, double s, int side,
                         vbi_section_op *op);
void vbi_section_apply(const vbi_bridge *b, const vbi_section_op *op, const double d[4],
                       const double dv[4], const double da[4], const vbi_located_load *loads,
                       int n_loads, vbi_section *out);

/* The same at position x for global DOF vectors u, v, a (v, a may be NULL). */
void vbi_bridge_section(const vbi_bridge *b, const double *u, const double *v, const double *a,
                        const vbi_point_load *loads, int n_loads, double x, int side,
                        vbi_section *out);

/* Gather the element's local DOF values from a global vector (0 for a
 * restrained DOF). */
void vbi_bridge_gather(const vbi_bridge *b, int element, const double *u, double d[4]);

/* Rayleigh constants from two angular frequencies (rad/s) and target ratios:
 * xi = alpha/(2 omega) + beta omega/2 at both (Chopra, "Dynamics of
 * Structures", 4th ed., eq. 11.4.9). Sets b->rayleigh_alpha/beta. */
vbi_status vbi_bridge_set_damping(vbi_bridge *b, double omega_i, double omega_j, double xi_i,
                                  double xi_j, vbi_error *err);
/* Whether p asks for damping (a ratio not 0): only then are its
 * calibration modes used, and must the model have them. */
int vbi_bridge_params_damped(const vbi_bridge_params *p);
/* Damping ratio of a mode of angular frequency omega under b's constants. */
double vbi_bridge_damping_ratio(const vbi_bridge *b, double omega);

/* Closed-form natural frequency (Hz) of mode n of a uniform simply supported
 * span: f_n = (n^2 pi / (2 L^2)) sqrt(EI/m) for a simply
 * supported uniform span (Clough & Penzien 1993, eq. 18-27). */
double vbi_beam_ss_frequency(int n, double L, double EI, double m);

/* The first `count` natural frequencies (Hz, ascending) of a uniform beam
 * continuous over n_spans equal spans L on pinned supports (the periodic-
 * structure frequency equation, Miles 1956; n_spans = 1 gives the simply
 * supported f_n above). Returns how many were written (0 on bad input). */
int vbi_beam_continuous_frequencies(int n_spans, double L, double EI, double m, int count,
                                    double *f_hz);

#ifdef __cplusplus
}
#endif

#endif
