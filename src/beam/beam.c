/* Euler–Bernoulli Hermite beam elements: assembly, supports, static solves
 * and section forces from element equilibrium. */
#include "vbi/beam.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"

#define BAND(ab, kd, i, j) ((ab)[(size_t)((kd) + (i) - (j)) + (size_t)(j) * (size_t)((kd) + 1)])

void vbi_beam_element_stiffness(double le, double EI, double Ke[16])
{
    /* Przemieniecki (1968) eq. 5.116 / any FE text: EI/l^3 [12 6l -12 6l; ...] */
    const double c = EI / (le * le * le), l = le, l2 = le * le;
    const double k[16] = {12 * c,     6 * l * c,  -12 * c,    6 * l * c,
                          6 * l * c,  4 * l2 * c, -6 * l * c, 2 * l2 * c,
                          -12 * c,    -6 * l * c, 12 * c,     -6 * l * c,
                          6 * l * c,  2 * l2 * c, -6 * l * c, 4 * l2 * c};
    memcpy(Ke, k, sizeof k);
}

void vbi_beam_element_mass(double le, double m, double Me[16])
{
    /* Consistent mass, Przemieniecki (1968) eq. 11.32: m l/420 [156 22l 54 -13l; ...] */
    const double c = m * le / 420.0, l = le, l2 = le * le;
    const double k[16] = {156 * c,     22 * l * c, 54 * c,      -13 * l * c,
                          22 * l * c,  4 * l2 * c, 13 * l * c,  -3 * l2 * c,
                          54 * c,      13 * l * c, 156 * c,     -22 * l * c,
                          -13 * l * c, -3 * l2 * c, -22 * l * c, 4 * l2 * c};
    memcpy(Me, k, sizeof k);
}

/* Hermite cubics in xi = s/le, as polynomial coefficients c[k][p] of xi^p;
 * N2 and N4 carry a factor le applied by the callers. */
static const double hermite[4][4] = {
    {1, 0, -3, 2},  /* N1 = 1 - 3 xi^2 + 2 xi^3       */
    {0, 1, -2, 1},  /* N2 / le = xi - 2 xi^2 + xi^3   */
    {0, 0, 3, -2},  /* N3 = 3 xi^2 - 2 xi^3           */
    {0, 0, -1, 1},  /* N4 / le = -xi^2 + xi^3         */
};
static const double hermite_scale_is_le[4] = {0, 1, 0, 1};

/* Shape function k at xi (vbi_beam_shape), inline so that each call with a
 * constant k reads its coefficients as constants: the same operations on
 * the same values as a loop over k. */
static inline void beam_shape_k(int k, double le, double xi, double N[4], double dN[4],
                                double d2N[4])
{
    const double *c = hermite[k];
    const double f = hermite_scale_is_le[k] ? le : 1.0;
    double v = c[0] + xi * (c[1] + xi * (c[2] + xi * c[3]));
    double d1 = c[1] + xi * (2 * c[2] + xi * 3 * c[3]);
    double d2 = 2 * c[2] + 6 * c[3] * xi;
    if (N)
        N[k] = f * v;
    if (dN)
        dN[k] = f * d1 / le;
    if (d2N)
        d2N[k] = f * d2 / (le * le);
}

void vbi_beam_shape(double le, double s, double N[4], double dN[4], double d2N[4])
{
    const double xi = s / le;
    beam_shape_k(0, le, xi, N, dN, d2N);
    beam_shape_k(1, le, xi, N, dN, d2N);
    beam_shape_k(2, le, xi, N, dN, d2N);
    beam_shape_k(3, le, xi, N, dN, d2N);
}

/* int_0^s N_k(t) dt and int_0^s (s - t) N_k(t) dt for all k, exactly:
 * int_0^xi tau^p = xi^(p+1)/(p+1), int_0^xi (xi - tau) tau^p = xi^(p+2)/((p+1)(p+2)). */
static void shape_integrals(double le, double s, double I0[4], double I1[4])
{
    const double xi = s / le;
    double pw[6];
    pw[0] = 1;
    for (int p = 1; p < 6; p++)
        pw[p] = pw[p - 1] * xi;
    for (int k = 0; k < 4; k++) {
        const double f = hermite_scale_is_le[k] ? le : 1.0;
        double a = 0, b = 0;
        for (int p = 0; p < 4; p++) {
            a += hermite[k][p] * pw[p + 1] / (p + 1);
            b += hermite[k][p] * pw[p + 2] / ((p + 1) * (p + 2));
        }
        I0[k] = f * a * le;
        I1[k] = f * b * le * le;
    }
}

double vbi_beam_ss_frequency(int n, double L, double EI, double m)
{
    const double pi = 3.14159265358979323846;
    return (double)n * n * pi / (2.0 * L * L) * sqrt(EI / m);
}

void vbi_bridge_destroy(vbi_bridge *b)
{
    if (!b)
        return;
    vbi_free(b->x_node);
    vbi_free(b->el_EI);
    vbi_free(b->el_mass);
    vbi_free(b->dof);
    vbi_free(b->support_node);
    vbi_free(b->K_band);
    vbi_free(b->M_band);
    vbi_free(b->K_chol);
    vbi_free(b);
}

static int finite_positive(double v) { return isfinite(v) && v > 0; }

#define R_SEG(x)                  \
    do {                          \
        vbi_status st_ = (x);     \
        if (st_)                  \
            return st_;           \
    } while (0)

/* Span j's ends [*x0, *x1] (m from the left abutment). */
static void span_ends(const vbi_bridge_params *p, int j, double *x0, double *x1)
{
    double x = 0;
    for (int i = 0; i < j; i++)
        x += p->span_length[i];
    *x0 = x;
    *x1 = x + p->span_length[j];
}

/* The span holding [from, to], or -1. Span ends are sums of lengths, so a
 * segment end given as the same sum may differ from them by rounding: a
 * relative 1e-12 of the bridge length absorbs that and nothing physical. */
static int segment_span(const vbi_bridge_params *p, double from, double to)
{
    double total = 0;
    for (int j = 0; j < p->n_spans; j++)
        total += p->span_length[j];
    const double tol = 1e-12 * total;
    for (int j = 0; j < p->n_spans; j++) {
        double x0, x1;
        span_ends(p, j, &x0, &x1);
        if (from >= x0 - tol && to <= x1 + tol)
            return j;
    }
    return -1;
}

static vbi_status validate_segments(const vbi_bridge_params *p, vbi_error *err)
{
    if (p->n_segments < 0 || p->n_segments > VBI_MAX_SEGMENTS)
        return vbi_error_set(err, VBI_EINVAL, "bridge.segments: at most %d segments (got %d)",
                             VBI_MAX_SEGMENTS, p->n_segments);
    for (int k = 0; k < p->n_segments; k++) {
        const vbi_segment *g = &p->segments[k];
        if (!(isfinite(g->from) && isfinite(g->to) && g->from < g->to))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.segments.%d.to: must be beyond from (got from %.17g, "
                                 "to %.17g m)",
                                 k, g->from, g->to);
        if (segment_span(p, g->from, g->to) < 0)
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.segments.%d: [%.17g, %.17g] m must lie within one span",
                                 k, g->from, g->to);
        if (!finite_positive(g->EI_factor))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.segments.%d.EI_factor: must be a positive factor (got "
                                 "%.17g)",
                                 k, g->EI_factor);
        if (!finite_positive(g->mass_factor))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.segments.%d.mass_factor: must be a positive factor (got "
                                 "%.17g)",
                                 k, g->mass_factor);
        for (int i = 0; i < k; i++)
            if (fmax(g->from, p->segments[i].from) < fmin(g->to, p->segments[i].to))
                return vbi_error_set(err, VBI_EINVAL,
                                     "bridge.segments.%d: [%.17g, %.17g] m overlaps segment %d",
                                     k, g->from, g->to, i);
    }
    return VBI_OK;
}

/* Insert x into the ascending list v[0..*n) unless a value within tol is
 * there already. */
static void insert_break(double *v, int *n, double x, double tol)
{
    int i = 0;
    while (i < *n && v[i] < x)
        i++;
    if ((i < *n && v[i] - x <= tol) || (i > 0 && x - v[i - 1] <= tol))
        return;
    memmove(v + i + 1, v + i, (size_t)(*n - i) * sizeof *v);
    v[i] = x;
    (*n)++;
}

/* The nodes of span j from x0 (its left support node and the interior
 * ones, ascending; returns their count). The segment ends inside the span
 * cut it into pieces; each piece gets the fewest equal elements no longer
 * than L / elements_per_span, so elements stay near the nominal length (a
 * node merely inserted beside a uniform one could leave a sliver, and K's
 * condition grows as the shortest element's le^-4). Without segments these
 * are the elements_per_span equal elements. An end within 1e-9 of an
 * element length of another break is that break. `brk` has room for
 * 2 n_segments + 2 values. */
static int span_nodes(const vbi_bridge_params *p, int j, double x0, double *x, double *brk)
{
    const double L = p->span_length[j], le = L / p->elements_per_span, tol = 1e-9 * le;
    int nb = 0;
    brk[nb++] = x0;
    brk[nb++] = x0 + L;
    for (int k = 0; k < p->n_segments; k++) {
        const double ends[2] = {p->segments[k].from, p->segments[k].to};
        for (int e = 0; e < 2; e++)
            if (ends[e] > x0 + tol && ends[e] < x0 + L - tol)
                insert_break(brk, &nb, ends[e], tol);
    }
    int n = 0;
    for (int q = 0; q + 1 < nb; q++) {
        /* one piece: exactly the uniform mesh (same node coordinates) */
        const double a = brk[q], d = nb == 2 ? L : brk[q + 1] - a;
        int ne = nb == 2 ? p->elements_per_span : (int)ceil(d / le - 1e-9);
        if (ne < 1)
            ne = 1;
        for (int i = 0; i < ne; i++)
            x[n++] = a + i * (d / ne);
    }
    return n;
}

/* EI and mass factors of the element [xa, xb]: those of the segment that
 * holds its mid-point (1 outside every segment). */
static void element_factors(const vbi_bridge_params *p, double xa, double xb, double *fEI,
                            double *fm)
{
    const double xm = 0.5 * (xa + xb);
    *fEI = *fm = 1;
    for (int k = 0; k < p->n_segments; k++)
        if (xm > p->segments[k].from && xm < p->segments[k].to) {
            *fEI = p->segments[k].EI_factor;
            *fm = p->segments[k].mass_factor;
        }
}

static vbi_status validate(const vbi_bridge_params *p, vbi_error *err)
{
    if (p->n_spans < 1 || p->n_spans > VBI_MAX_SPANS)
        return vbi_error_set(err, VBI_EINVAL, "bridge.spans: must list 1 to %d spans (got %d)",
                             VBI_MAX_SPANS, p->n_spans);
    if (p->elements_per_span < 1 || p->elements_per_span > VBI_MAX_ELEMENTS_PER_SPAN)
        return vbi_error_set(err, VBI_EINVAL,
                             "bridge.elements_per_span: must be an integer from 1 to %d (got %d)",
                             VBI_MAX_ELEMENTS_PER_SPAN, p->elements_per_span);
    if ((long)p->n_spans * p->elements_per_span > VBI_MAX_ELEMENTS)
        return vbi_error_set(err, VBI_EINVAL,
                             "bridge.elements_per_span: %d spans x %d elements exceeds the "
                             "limit of %d elements",
                             p->n_spans, p->elements_per_span, VBI_MAX_ELEMENTS);
    for (int j = 0; j < p->n_spans; j++) {
        if (!finite_positive(p->span_length[j]))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.spans.%d: must be a positive length in m (got %.17g)", j,
                                 p->span_length[j]);
        if (!finite_positive(p->EI[j]))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.EI: must be a positive number in N m^2 (got %.17g for "
                                 "span %d)",
                                 p->EI[j], j);
        if (!finite_positive(p->mass_per_length[j]))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.mass_per_length: must be a positive number in kg/m "
                                 "(got %.17g for span %d)",
                                 p->mass_per_length[j], j);
    }
    for (int j = 0; j <= p->n_spans; j++) {
        const vbi_support *s = &p->supports[j];
        if (s->type == VBI_SUPPORT_SPRING &&
            (!(s->k_vertical >= 0) || !isfinite(s->k_vertical) || !(s->k_rotation >= 0) ||
             !isfinite(s->k_rotation)))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.supports.%d: spring stiffnesses must be finite and >= 0",
                                 j);
    }
    for (int i = 0; i < 2; i++) {
        if (!(p->damping_ratio[i] >= 0 && p->damping_ratio[i] < 1))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.damping.ratio: must be in [0, 1) (got %.17g)",
                                 p->damping_ratio[i]);
        if (p->damping_modes[i] < 1)
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.damping.modes: mode numbers start at 1 (got %d)",
                                 p->damping_modes[i]);
    }
    if (p->damping_modes[0] == p->damping_modes[1])
        return vbi_error_set(err, VBI_EINVAL,
                             "bridge.damping.modes: the two calibration modes must differ "
                             "(got %d and %d)",
                             p->damping_modes[0], p->damping_modes[1]);
    R_SEG(validate_segments(p, err));
    if (p->has_section) {
        if (!finite_positive(p->section_I))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.section.I: must be a positive number in m^4 (got %.17g)",
                                 p->section_I);
        if (!(isfinite(p->z_top) && p->z_top > 0))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.section.z_top: must be above the neutral axis, > 0 m "
                                 "(got %.17g)",
                                 p->z_top);
        if (!(isfinite(p->z_bottom) && p->z_bottom < 0))
            return vbi_error_set(err, VBI_EINVAL,
                                 "bridge.section.z_bottom: must be below the neutral axis, < 0 m "
                                 "(got %.17g)",
                                 p->z_bottom);
    }
    return VBI_OK;
}

vbi_status vbi_bridge_create(const vbi_bridge_params *p, vbi_bridge **out, vbi_error *err)
{
    vbi_status st = validate(p, err);
    if (st)
        return st;
    *out = NULL;
    vbi_bridge *b = vbi_calloc(1, sizeof *b);
    if (!b)
        goto nomem;
    b->params = *p;
    b->kd = 3;
    /* each segment end adds at most one element to its span */
    const int max_nodes = p->n_spans * p->elements_per_span + 2 * p->n_segments + 1;
    double brk[2 * VBI_MAX_SEGMENTS + 2];
    b->x_node = vbi_malloc((size_t)max_nodes, sizeof *b->x_node);
    b->el_EI = vbi_malloc((size_t)max_nodes, sizeof *b->el_EI);
    b->el_mass = vbi_malloc((size_t)max_nodes, sizeof *b->el_mass);
    b->dof = vbi_malloc(2 * (size_t)max_nodes, sizeof *b->dof);
    b->support_node = vbi_malloc((size_t)p->n_spans + 1, sizeof *b->support_node);
    if (!b->x_node || !b->el_EI || !b->el_mass || !b->dof || !b->support_node)
        goto nomem;

    /* Nodes span by span, with a node at each segment end. */
    double x0 = 0;
    int node = 0;
    for (int j = 0; j < p->n_spans; j++) {
        b->support_node[j] = node;
        node += span_nodes(p, j, x0, b->x_node + node, brk);
        x0 += p->span_length[j];
    }
    b->x_node[node] = x0;
    b->support_node[p->n_spans] = node;
    b->length = x0;
    b->n_nodes = node + 1;
    b->n_elements = node;
    for (int j = 0; j < p->n_spans; j++)
        for (int e = b->support_node[j]; e < b->support_node[j + 1]; e++) {
            double fEI, fm;
            element_factors(p, b->x_node[e], b->x_node[e + 1], &fEI, &fm);
            b->el_EI[e] = p->EI[j] * fEI;
            b->el_mass[e] = p->mass_per_length[j] * fm;
        }

    /* DOF numbering node by node (w, theta): element DOFs are then at most 3
     * apart, so the half bandwidth is 3 whatever is eliminated. */
    for (int i = 0; i < 2 * b->n_nodes; i++)
        b->dof[i] = 0;
    for (int j = 0; j <= p->n_spans; j++) {
        const int nd = b->support_node[j];
        switch (p->supports[j].type) {
        case VBI_SUPPORT_PINNED: b->dof[2 * nd] = -1; break;
        case VBI_SUPPORT_FIXED: b->dof[2 * nd] = b->dof[2 * nd + 1] = -1; break;
        case VBI_SUPPORT_SPRING:
        case VBI_SUPPORT_FREE: break;
        }
    }
    /* The beam is one connected body, so it is a mechanism unless the
     * restraints stop both rigid motions (translation and rotation): two
     * vertical restraints, or one vertical and one rotational. Checked from
     * the structure rather than from Cholesky pivots, whose size cannot tell
     * a long cantilever from a mechanism. */
    int n_vert = 0, n_rot = 0;
    for (int j = 0; j <= p->n_spans; j++) {
        const vbi_support *sp = &p->supports[j];
        n_vert += sp->type == VBI_SUPPORT_PINNED || sp->type == VBI_SUPPORT_FIXED ||
                  (sp->type == VBI_SUPPORT_SPRING && sp->k_vertical > 0);
        n_rot += sp->type == VBI_SUPPORT_FIXED ||
                 (sp->type == VBI_SUPPORT_SPRING && sp->k_rotation > 0);
    }
    if (!(n_vert >= 2 || (n_vert >= 1 && n_rot >= 1))) {
        vbi_bridge_destroy(b);
        return vbi_error_set(err, VBI_ENOTPOSDEF,
                             "bridge.supports: the bridge can move as a rigid body (%d vertical "
                             "and %d rotational restraints): add a support or a support spring",
                             n_vert, n_rot);
    }
    int n = 0;
    for (int i = 0; i < 2 * b->n_nodes; i++)
        b->dof[i] = b->dof[i] < 0 ? -1 : n++;
    b->n_dofs = n;
    if (n == 0) {
        vbi_bridge_destroy(b);
        return vbi_error_set(err, VBI_EINVAL, "bridge.supports: every DOF is restrained");
    }
    /* Rayleigh damping is calibrated at two modes, which the model must
     * have: n DOFs give n modes (a coarse mesh of one fixed-pinned element
     * has one, so there is no second mode to calibrate at); an undamped
     * model (both ratios 0) has alpha = beta = 0 and needs none */
    const int dm = p->damping_modes[0] > p->damping_modes[1] ? p->damping_modes[0]
                                                              : p->damping_modes[1];
    if (vbi_bridge_params_damped(p) && dm > n) {
        vbi_bridge_destroy(b);
        char fix[48] = "raise"; /* with one mode, no choice of modes helps */
        if (n > 1)
            snprintf(fix, sizeof fix, "choose modes up to %d or raise", n);
        return vbi_error_set(err, VBI_EINVAL,
                             "bridge.damping.modes: Rayleigh damping is calibrated at modes %d "
                             "and %d, but the bridge model has only %d mode%s (%d DOF%s): %s "
                             "bridge.elements_per_span (got %d)",
                             p->damping_modes[0], p->damping_modes[1], n, n > 1 ? "s" : "", n,
                             n > 1 ? "s" : "", fix, p->elements_per_span);
    }

    const size_t ldab = (size_t)b->kd + 1;
    b->K_band = vbi_calloc(ldab * (size_t)n, sizeof(double));
    b->M_band = vbi_calloc(ldab * (size_t)n, sizeof(double));
    b->K_chol = vbi_malloc(ldab * (size_t)n, sizeof(double));
    if (!b->K_band || !b->M_band || !b->K_chol)
        goto nomem;

    for (int e = 0; e < b->n_elements; e++) {
        double Ke[16], Me[16];
        const double le = b->x_node[e + 1] - b->x_node[e];
        vbi_beam_element_stiffness(le, b->el_EI[e], Ke);
        vbi_beam_element_mass(le, b->el_mass[e], Me);
        const int *g = &b->dof[2 * e];
        for (int c = 0; c < 4; c++) {
            for (int r = 0; r <= c; r++) {
                int gi = g[r], gj = g[c];
                if (gi < 0 || gj < 0)
                    continue;
                if (gi > gj) {
                    int t = gi;
                    gi = gj;
                    gj = t;
                }
                BAND(b->K_band, b->kd, gi, gj) += Ke[r + 4 * c];
                BAND(b->M_band, b->kd, gi, gj) += Me[r + 4 * c];
            }
        }
    }
    for (int j = 0; j <= p->n_spans; j++) {
        const vbi_support *s = &p->supports[j];
        if (s->type != VBI_SUPPORT_SPRING)
            continue;
        const int nd = b->support_node[j];
        BAND(b->K_band, b->kd, b->dof[2 * nd], b->dof[2 * nd]) += s->k_vertical;
        BAND(b->K_band, b->kd, b->dof[2 * nd + 1], b->dof[2 * nd + 1]) += s->k_rotation;
    }

    memcpy(b->K_chol, b->K_band, ldab * (size_t)n * sizeof(double));
    lapack_int info = LAPACKE_dpbtrf_work(LAPACK_COL_MAJOR, 'U', n, b->kd, b->K_chol,
                                          (lapack_int)ldab);
    if (info > 0) {
        vbi_bridge_destroy(b);
        return vbi_error_set(err, VBI_ENOTPOSDEF,
                             "bridge.supports: the bridge can move as a mechanism (stiffness "
                             "matrix singular at DOF %d): add a support or a support spring",
                             (int)info);
    }
    if (info < 0) {
        vbi_bridge_destroy(b);
        return vbi_error_set(err, VBI_ELAPACK, "dpbtrf: argument %d invalid", (int)-info);
    }
    b->rayleigh_alpha = b->rayleigh_beta = 0;
    *out = b;
    return VBI_OK;

nomem:
    vbi_bridge_destroy(b);
    return vbi_error_set(err, VBI_ENOMEM, "out of memory assembling the bridge model");
}

/* Element owning position x: the one on the right of a node (side >= 0) or on
 * its left (side < 0); -1 outside the bridge. Elements need not be uniform
 * (segment ends split them), so the element is found by bisection on the
 * node coordinates. */
static int element_at(const vbi_bridge *b, double x, int side, double *s_out)
{
    if (!(x >= 0 && x <= b->length))
        return -1;
    /* largest e with x_node[e] <= x, at most n_elements - 1 */
    int lo = 0, hi = b->n_elements - 1;
    while (lo < hi) {
        const int mid = lo + (hi - lo + 1) / 2;
        if (b->x_node[mid] <= x)
            lo = mid;
        else
            hi = mid - 1;
    }
    int e = lo;
    if (side < 0 && e > 0 && x == b->x_node[e])
        e--;
    *s_out = x - b->x_node[e];
    return e;
}

/* element_at by a walk from element `near`: the same largest e with
 * x_node[e] <= x (at most n_elements - 1), the same side rule. */
static int element_near(const vbi_bridge *b, double x, int side, int near, double *s_out)
{
    if (!(x >= 0 && x <= b->length))
        return -1;
    const int last = b->n_elements - 1;
    int e = near < 0 ? 0 : near > last ? last : near;
    while (e < last && b->x_node[e + 1] <= x)
        e++;
    while (e > 0 && b->x_node[e] > x)
        e--;
    if (side < 0 && e > 0 && x == b->x_node[e])
        e--;
    *s_out = x - b->x_node[e];
    return e;
}

static int locate_in(const vbi_bridge *b, int e, double s, int curvature, vbi_locator *loc)
{
    if (e < 0)
        return 0;
    loc->element = e;
    loc->le = b->x_node[e + 1] - b->x_node[e];
    loc->s = s;
    for (int k = 0; k < 4; k++)
        loc->dofs[k] = b->dof[2 * e + k];
    vbi_beam_shape(loc->le, s, loc->N, loc->dN, curvature ? loc->d2N : NULL);
    return 1;
}

int vbi_bridge_locate(const vbi_bridge *b, double x, int side, vbi_locator *loc)
{
    double s = 0;
    const int e = element_at(b, x, side, &s);
    return locate_in(b, e, s, 1, loc);
}

int vbi_bridge_locate_near(const vbi_bridge *b, double x, int side, int near, vbi_locator *loc)
{
    double s = 0;
    const int e = element_near(b, x, side, near, &s);
    return locate_in(b, e, s, 0, loc);
}

void vbi_bridge_load_vector(const vbi_bridge *b, const vbi_point_load *loads, int n_loads,
                            double *f)
{
    for (int i = 0; i < n_loads; i++) {
        vbi_locator loc;
        if (!vbi_bridge_locate(b, loads[i].x, +1, &loc))
            continue;
        for (int k = 0; k < 4; k++)
            if (loc.dofs[k] >= 0)
                f[loc.dofs[k]] += loc.N[k] * loads[i].force;
    }
}

vbi_status vbi_bridge_static(const vbi_bridge *b, const vbi_point_load *loads, int n_loads,
                             double *u, vbi_error *err)
{
    memset(u, 0, (size_t)b->n_dofs * sizeof *u);
    vbi_bridge_load_vector(b, loads, n_loads, u);
    lapack_int info = LAPACKE_dpbtrs_work(LAPACK_COL_MAJOR, 'U', b->n_dofs, b->kd, 1, b->K_chol,
                                          b->kd + 1, u, b->n_dofs);
    if (info != 0)
        return vbi_error_set(err, VBI_ELAPACK, "dpbtrs: argument %d invalid", (int)-info);
    return VBI_OK;
}

void vbi_band_symv(int n, int kd, const double *band, const double *x, double *y)
{
    for (int i = 0; i < n; i++)
        y[i] = 0;
    for (int j = 0; j < n; j++) {
        const int i0 = j - kd > 0 ? j - kd : 0;
        for (int i = i0; i < j; i++) {
            const double a = BAND(band, kd, i, j);
            y[i] += a * x[j];
            y[j] += a * x[i];
        }
        y[j] += BAND(band, kd, j, j) * x[j];
    }
}

void vbi_bridge_gather(const vbi_bridge *b, int element, const double *u, double d[4])
{
    for (int k = 0; k < 4; k++) {
        const int g = b->dof[2 * element + k];
        d[k] = g >= 0 ? u[g] : 0.0;
    }
}

/* Deflection and slope at x of a clamped–clamped beam of length l under a
 * point load P (up) at a, b = l - a (Roark's Formulas, 7th ed., Table 8.1
 * case 1d): for x <= a, w = P b^2 x^2 (3 a l - (3a + b) x) / (6 EI l^3), and
 * the mirror image beyond. Added to the Hermite interpolant of the nodal
 * values inside a loaded element, it makes the static deflection exact. */
static void clamped_bubble(double l, double EI, double a, double P, double x, double *w,
                           double *slope)
{
    const double c = P / (6 * EI * l * l * l);
    double b = l - a;
    if (x <= a) {
        *w += c * b * b * x * x * (3 * a * l - (3 * a + b) * x);
        *slope += c * b * b * x * (6 * a * l - 3 * (3 * a + b) * x);
    } else {
        const double xr = l - x;
        *w += c * a * a * xr * xr * (3 * b * l - (3 * b + a) * xr);
        *slope -= c * a * a * xr * (6 * b * l - 3 * (3 * b + a) * xr);
    }
}

void vbi_section_prepare(const vbi_bridge *b, int element, double s, int side,
                         vbi_section_op *op)
{
    const double le = b->x_node[element + 1] - b->x_node[element];
    const double m = b->el_mass[element];
    double Ke[16], Me[16], I0[4], I1[4];
    vbi_beam_element_stiffness(le, b->el_EI[element], Ke);
    vbi_beam_element_mass(le, m, Me);
    vbi_beam_shape(le, s, op->N, op->dN, NULL);
    shape_integrals(le, s, I0, I1);
    op->element = element;
    op->side = side;
    op->s = s;
    op->le = le;
    op->EI = b->el_EI[element];
    /* moment = s F_a - M_a - m int_0^s (s - t) q, shear = F_a - m int_0^s q, with
     * (F_a, M_a) = rows 0, 1 of Ke (d + beta dv) + Me (da + alpha dv) and the
     * distributed inertia q interpolated with the same Hermite functions. */
    for (int c = 0; c < 4; c++) {
        op->Mk[c] = s * Ke[0 + 4 * c] - Ke[1 + 4 * c];
        op->Mm[c] = s * Me[0 + 4 * c] - Me[1 + 4 * c] - m * I1[c];
        op->Vk[c] = Ke[0 + 4 * c];
        op->Vm[c] = Me[0 + 4 * c] - m * I0[c];
    }
}

void vbi_section_apply(const vbi_bridge *b, const vbi_section_op *op, const double d[4],
                       const double dv[4], const double da[4], const vbi_located_load *loads,
                       int n_loads, vbi_section *out)
{
    /* Effective displacement for the stiffness (elastic + stiffness-
     * proportional damping) and acceleration for the mass (inertia + mass-
     * proportional damping): C = alpha M + beta K element by element. */
    const double alpha = b->rayleigh_alpha, beta = b->rayleigh_beta;
    double moment = 0, shear = 0, w = 0, slope = 0;
    for (int k = 0; k < 4; k++) {
        const double v = dv ? dv[k] : 0.0, a = da ? da[k] : 0.0;
        const double kd = d[k] + beta * v, ma = a + alpha * v;
        moment += op->Mk[k] * kd + op->Mm[k] * ma;
        shear += op->Vk[k] * kd + op->Vm[k] * ma;
        w += op->N[k] * d[k];
        slope += op->dN[k] * d[k];
    }
    /* Loads owned by the element: their fixed-end forces, their statics on
     * the segment [0, s], and the clamped bubble of the deflection. */
    const double s = op->s;
    for (int i = 0; i < n_loads; i++) {
        if (loads[i].element != op->element)
            continue;
        const double si = loads[i].s, P = loads[i].force;
        const double *Ni = loads[i].N;
        moment += (-s * Ni[0] + Ni[1]) * P;
        shear -= Ni[0] * P;
        if (si <= s)
            moment += (s - si) * P;
        if (si < s || (si == s && op->side > 0))
            shear += P;
        clamped_bubble(op->le, op->EI, si, P, s, &w, &slope);
    }
    out->moment = moment;
    out->shear = shear;
    out->deflection = w;
    out->slope = slope;
}

void vbi_element_section(const vbi_bridge *b, int element, const double d[4],
                         const double dv[4], const double da[4], const vbi_point_load *loads,
                         int n_loads, double s, int side, vbi_section *out)
{
    vbi_section_op op;
    vbi_section_prepare(b, element, s, side, &op);
    /* Only the loads this element owns matter; locate them one at a time so
     * that no array is needed. */
    vbi_section acc = {0, 0, 0, 0};
    int owned = 0;
    for (int i = 0; i < n_loads; i++) {
        vbi_located_load L;
        L.element = element_at(b, loads[i].x, +1, &L.s);
        if (L.element != element)
            continue;
        L.force = loads[i].force;
        double Nl[4];
        vbi_beam_shape(op.le, L.s, Nl, NULL, NULL);
        L.N[0] = Nl[0];
        L.N[1] = Nl[1];
        vbi_section part;
        const double zero[4] = {0, 0, 0, 0};
        vbi_section_apply(b, &op, zero, NULL, NULL, &L, 1, &part);
        acc.moment += part.moment;
        acc.shear += part.shear;
        acc.deflection += part.deflection;
        acc.slope += part.slope;
        owned++;
    }
    vbi_section_apply(b, &op, d, dv, da, NULL, 0, out);
    if (owned) {
        out->moment += acc.moment;
        out->shear += acc.shear;
        out->deflection += acc.deflection;
        out->slope += acc.slope;
    }
}

void vbi_bridge_section(const vbi_bridge *b, const double *u, const double *v, const double *a,
                        const vbi_point_load *loads, int n_loads, double x, int side,
                        vbi_section *out)
{
    double s;
    const int e = element_at(b, x, side, &s);
    if (e < 0) {
        memset(out, 0, sizeof *out);
        return;
    }
    double d[4], dv[4], da[4];
    vbi_bridge_gather(b, e, u, d);
    if (v)
        vbi_bridge_gather(b, e, v, dv);
    if (a)
        vbi_bridge_gather(b, e, a, da);
    vbi_element_section(b, e, d, v ? dv : NULL, a ? da : NULL, loads, n_loads, s, side, out);
}

vbi_status vbi_bridge_set_damping(vbi_bridge *b, double omega_i, double omega_j, double xi_i,
                                  double xi_j, vbi_error *err)
{
    /* xi = alpha/(2 w) + beta w/2 at w_i and w_j (Chopra 2012, eq. 11.4.9):
     * alpha = 2 w_i w_j (xi_i w_j - xi_j w_i)/(w_j^2 - w_i^2),
     * beta  = 2 (xi_j w_j - xi_i w_i)/(w_j^2 - w_i^2). */
    const double den = omega_j * omega_j - omega_i * omega_i;
    if (!(fabs(den) > 1e-12 * omega_j * omega_j))
        return vbi_error_set(err, VBI_EINVAL,
                             "bridge.damping.modes: the calibration modes have equal frequencies "
                             "(%.6g rad/s): choose two distinct modes",
                             omega_i);
    const double alpha = 2 * omega_i * omega_j * (xi_i * omega_j - xi_j * omega_i) / den;
    const double beta = 2 * (xi_j * omega_j - xi_i * omega_i) / den;
    /* A negative constant makes the damping ratio negative below (alpha) or
     * above (beta) the calibration pair: those modes would gain energy. That
     * happens when xi_i/xi_j lies outside [omega_i/omega_j, omega_j/omega_i]. */
    if (alpha < 0 || beta < 0)
        return vbi_error_set(err, VBI_EINVAL,
                             "bridge.damping.ratio: %.6g and %.6g give negative Rayleigh damping "
                             "(alpha = %.6g 1/s, beta = %.6g s), which would feed energy into "
                             "other modes; the ratio of the two must lie between %.4g and %.4g",
                             xi_i, xi_j, alpha, beta, fmin(omega_i / omega_j, omega_j / omega_i),
                             fmax(omega_i / omega_j, omega_j / omega_i));
    b->rayleigh_alpha = alpha;
    b->rayleigh_beta = beta;
    return VBI_OK;
}

int vbi_bridge_params_damped(const vbi_bridge_params *p)
{
    return p->damping_ratio[0] != 0 || p->damping_ratio[1] != 0;
}

double vbi_bridge_damping_ratio(const vbi_bridge *b, double omega)
{
    return b->rayleigh_alpha / (2 * omega) + b->rayleigh_beta * omega / 2;
}
