/* Bridge FE model: element matrices, frequencies against closed forms and
 * their convergence order, eigen invariants, static responses against
 * closed forms, and allocation failures. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "harness.h"
#include "vbi/beam.h"
#include "vbi/modal.h"

static const double PI = 3.14159265358979323846;

static vbi_bridge_params uniform(int spans, double L, int nel, double EI, double m)
{
    vbi_bridge_params p;
    memset(&p, 0, sizeof p);
    p.n_spans = spans;
    p.elements_per_span = nel;
    for (int j = 0; j < spans; j++) {
        p.span_length[j] = L;
        p.EI[j] = EI;
        p.mass_per_length[j] = m;
    }
    p.damping_ratio[0] = p.damping_ratio[1] = 0.02;
    p.damping_modes[0] = 1;
    p.damping_modes[1] = 2;
    return p;
}

static void test_element_matrices(void)
{
    const double le = 1.37, EI = 4.21e9, m = 3125.0;
    double K[16], M[16];
    vbi_beam_element_stiffness(le, EI, K);
    vbi_beam_element_mass(le, m, M);
    /* Closed forms, entry by entry (column-major, symmetric). Tolerance: a few
     * ulps of the largest entry, since both sides are one product each. */
    const double k = EI / (le * le * le);
    CHECK_REL(K[0], 12 * k, 1e-15);
    CHECK_REL(K[1 + 4 * 1], 4 * le * le * k, 1e-15);
    CHECK_REL(K[0 + 4 * 2], -12 * k, 1e-15);
    CHECK_REL(K[1 + 4 * 3], 2 * le * le * k, 1e-15);
    const double c = m * le / 420;
    CHECK_REL(M[0], 156 * c, 1e-15);
    CHECK_REL(M[0 + 4 * 2], 54 * c, 1e-15);
    CHECK_REL(M[1 + 4 * 3], -3 * le * le * c, 1e-15);
    CHECK_REL(M[0 + 4 * 3], -13 * le * c, 1e-15);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            CHECK(K[i + 4 * j] == K[j + 4 * i]);
            CHECK(M[i + 4 * j] == M[j + 4 * i]);
        }
    /* Total mass: a rigid translation (1, 0, 1, 0) gives u^T M u = m le. */
    double tm = 0;
    const double u[4] = {1, 0, 1, 0};
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            tm += u[i] * M[i + 4 * j] * u[j];
    CHECK_REL(tm, m * le, 1e-14);
    /* Rigid-body modes carry no strain energy: K (1,0,1,0) = 0 and the
     * rotation (-le/2, 1, le/2, 1) too; the residual is round-off of terms
     * of size 12 k. */
    const double rot[4] = {-le / 2, 1, le / 2, 1};
    for (int i = 0; i < 4; i++) {
        double r1 = 0, r2 = 0;
        for (int j = 0; j < 4; j++) {
            r1 += K[i + 4 * j] * u[j];
            r2 += K[i + 4 * j] * rot[j];
        }
        CHECK_NEAR(r1, 0, 1e-13 * 12 * k * le);
        CHECK_NEAR(r2, 0, 1e-13 * 12 * k * le);
    }
    /* M positive definite: Cholesky succeeds. */
    double Mc[16];
    memcpy(Mc, M, sizeof Mc);
    CHECK_INT(LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', 4, Mc, 4), 0);
}

static void test_shape_functions(void)
{
    /* Partition of unity and the nodal values; derivatives by central
     * differences (truncation error h^2 ~ 1e-8, round-off ~1e-16/h). */
    const double le = 2.173;
    for (double s = 0; s <= le; s += le / 7) {
        double N[4], dN[4], d2N[4], Np[4], Nm[4], dNp[4], dNm[4];
        vbi_beam_shape(le, s, N, dN, d2N);
        CHECK_NEAR(N[0] + N[2], 1.0, 1e-15);
        const double h = 1e-5;
        vbi_beam_shape(le, s + h, Np, dNp, NULL);
        vbi_beam_shape(le, s - h, Nm, dNm, NULL);
        for (int k = 0; k < 4; k++) {
            CHECK_NEAR(dN[k], (Np[k] - Nm[k]) / (2 * h), 1e-8);
            CHECK_NEAR(d2N[k], (dNp[k] - dNm[k]) / (2 * h), 1e-7);
        }
    }
    double N[4];
    vbi_beam_shape(le, le, N, NULL, NULL);
    CHECK_NEAR(N[2], 1, 1e-15);
    CHECK_NEAR(N[0], 0, 1e-15);
}

static void test_simply_supported_frequencies(void)
{
    /* f_n = (n^2 pi / 2L^2) sqrt(EI/m) (Clough & Penzien, eq. 18-27). */
    const double L = 47.3, EI = 6.12e10, m = 4170;
    vbi_bridge *b;
    vbi_modes *md;
    vbi_bridge_params p = uniform(1, L, 40, EI, m);
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    CHECK_INT(vbi_modal_solve(b, 0, 0, &md, NULL), VBI_OK);
    CHECK_INT(b->n_dofs, 80);
    for (int n = 1; n <= 10; n++) {
        const double f = md->omega[n - 1] / (2 * PI);
        /* Cubic Hermite elements converge as h^4; at 40 elements the 10th
         * mode (4 elements per half-wave) is within 0.05 %, the first to ~1e-8. */
        CHECK_REL(f, vbi_beam_ss_frequency(n, L, EI, m), 5e-4);
    }
    CHECK_REL(md->omega[0] / (2 * PI), vbi_beam_ss_frequency(1, L, EI, m), 1e-7);
    vbi_modes_destroy(md);
    vbi_bridge_destroy(b);
}

static void test_frequency_convergence_order(void)
{
    /* Frequency error of mode 3 at N and 2N elements: ratio -> 2^4 = 16 for
     * Hermite cubics (Strang & Fix, eigenvalue error O(h^{2(p+1-m)}) with
     * p = 3, m = 2). Accept 14.5..17.5: the ratio approaches 16 from the
     * pre-asymptotic side at these meshes. */
    const double L = 31.9, EI = 2.7e10, m = 2950;
    const double exact = vbi_beam_ss_frequency(3, L, EI, m);
    double e[3];
    int nel[3] = {6, 12, 24};
    for (int i = 0; i < 3; i++) {
        vbi_bridge *b;
        vbi_modes *md;
        vbi_bridge_params p = uniform(1, L, nel[i], EI, m);
        CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
        CHECK_INT(vbi_modal_solve(b, 0, 0, &md, NULL), VBI_OK);
        e[i] = md->omega[2] / (2 * PI) - exact;
        CHECK(e[i] > 0); /* consistent mass: Rayleigh–Ritz upper bound */
        vbi_modes_destroy(md);
        vbi_bridge_destroy(b);
    }
    CHECK(e[0] / e[1] > 14.5 && e[0] / e[1] < 17.5);
    CHECK(e[1] / e[2] > 14.5 && e[1] / e[2] < 17.5);
}

static void test_two_span_ratios(void)
{
    /* Two equal continuous spans: f_n / f_1 = 1, 1.562191, 4, 5.062499, 9
     * (roots of tan(lambda) = tanh(lambda); Blevins 1979, Table 8-2). At 40
     * elements per span the FE ratios agree to 1e-5 (h^4 error ~1e-7 for the
     * first modes, 1e-5 for the fifth). */
    const double ratios[5] = {1, 1.562191, 4, 5.062499, 9};
    vbi_bridge *b;
    vbi_modes *md;
    vbi_bridge_params p = uniform(2, 28.65, 40, 3.9e10, 3310);
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    CHECK_INT(vbi_modal_solve(b, 10, 0, &md, NULL), VBI_OK);
    for (int n = 0; n < 5; n++)
        CHECK_REL(md->omega[n] / md->omega[0], ratios[n], 1e-5);
    CHECK_REL(md->omega[0] / (2 * PI), vbi_beam_ss_frequency(1, 28.65, 3.9e10, 3310), 1e-7);
    vbi_modes_destroy(md);
    vbi_bridge_destroy(b);
}

/* Dense copies of the band matrices for residual checks. */
static void densify(const vbi_bridge *b, const double *band, double *A)
{
    const int n = b->n_dofs, kd = b->kd;
    memset(A, 0, (size_t)n * n * sizeof *A);
    for (int j = 0; j < n; j++)
        for (int i = (j - kd > 0 ? j - kd : 0); i <= j; i++) {
            A[i + (size_t)j * n] = band[(kd + i - j) + j * (kd + 1)];
            A[j + (size_t)i * n] = band[(kd + i - j) + j * (kd + 1)];
        }
}

/* Largest eigenvalue of the element pencil (Ke, Me) over the elements, an
 * upper bound of the assembled model's largest eigenvalue (Irons & Treharne
 * 1971 element eigenvalue theorem). */
static double lambda_max_bound(const vbi_bridge *b)
{
    double lmax = 0;
    for (int e = 0; e < b->n_elements; e++) {
        double K[16], M[16], w[4];
        const double le = b->x_node[e + 1] - b->x_node[e];
        vbi_beam_element_stiffness(le, b->el_EI[e], K);
        vbi_beam_element_mass(le, b->el_mass[e], M);
        CHECK_INT(LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'N', 'U', 4, K, 4, M, 4, w), 0);
        lmax = fmax(lmax, w[3]);
    }
    return lmax;
}

static void check_eigen_invariants(const vbi_bridge *b, const vbi_modes *md)
{
    const int n = b->n_dofs;
    double *K = malloc(sizeof(double) * n * n), *M = malloc(sizeof(double) * n * n);
    densify(b, b->K_band, K);
    densify(b, b->M_band, M);
    const double eps = 2.220446049250313e-16;
    double knorm = 0, mnorm = 0; /* infinity norms */
    for (int i = 0; i < n; i++) {
        double rk = 0, rm = 0;
        for (int c = 0; c < n; c++) {
            rk += fabs(K[i + (size_t)c * n]);
            rm += fabs(M[i + (size_t)c * n]);
        }
        knorm = fmax(knorm, rk);
        mnorm = fmax(mnorm, rm);
    }
    for (int j = 0; j < md->count; j++) {
        const double *phi = md->phi + (size_t)j * n;
        const double w2 = md->omega[j] * md->omega[j];
        double rmax = 0, pmax = 0;
        for (int i = 0; i < n; i++) {
            double kp = 0, mp = 0;
            for (int c = 0; c < n; c++) {
                kp += K[i + (size_t)c * n] * phi[c];
                mp += M[i + (size_t)c * n] * phi[c];
            }
            rmax = fmax(rmax, fabs(kp - w2 * mp));
            pmax = fmax(pmax, fabs(phi[i]));
        }
        /* Backward stability: ||K phi - w2 M phi|| <= c n eps (||K|| + w2 ||M||)
         * ||phi|| (Anderson et al., LAPACK Users' Guide §4.10); c = 10. */
        CHECK(rmax <= 10.0 * n * eps * (knorm + w2 * mnorm) * pmax);
        for (int k = 0; k < md->count; k++) {
            const double *pk = md->phi + (size_t)k * n;
            double mm = 0;
            for (int i = 0; i < n; i++)
                for (int c = 0; c < n; c++)
                    mm += phi[i] * M[i + (size_t)c * n] * pk[c];
            /* M-orthonormality holds to the same backward error, scaled by
             * the condition of M (well conditioned: consistent mass). */
            CHECK_NEAR(mm, j == k ? 1.0 : 0.0, 10.0 * n * eps * (knorm / w2 + mnorm) * pmax * pmax);
        }
        if (j > 0)
            CHECK(md->omega[j] >= md->omega[j - 1]);
    }
    free(K);
    free(M);
}

static void test_eigen_residuals(void)
{
    vbi_bridge *b;
    vbi_modes *md;
    vbi_bridge_params p = uniform(3, 0, 12, 0, 0);
    const double Ls[3] = {24.4, 36.6, 24.4}, EIs[3] = {2.1e10, 2.9e10, 2.1e10},
                 ms[3] = {5200, 6100, 5200};
    for (int j = 0; j < 3; j++) {
        p.span_length[j] = Ls[j];
        p.EI[j] = EIs[j];
        p.mass_per_length[j] = ms[j];
    }
    p.supports[0].type = VBI_SUPPORT_FIXED;
    p.supports[3].type = VBI_SUPPORT_SPRING;
    p.supports[3].k_vertical = 3.7e8;
    p.supports[3].k_rotation = 1.1e9;
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    CHECK_INT(vbi_modal_solve(b, 0, 1, &md, NULL), VBI_OK);
    check_eigen_invariants(b, md);
    vbi_modes_destroy(md);
    vbi_bridge_destroy(b);
}

static void test_arpack_agrees(void)
{
    /* 260 elements: 520 DOFs, above the dense threshold, so the default path
     * is ARPACK's shift-invert Lanczos; compare 12 modes with dsygvd. Both are
     * backward stable, so
     * each eigenvalue is accurate to ~eps lambda_max / lambda_j relative
     * (Demmel 1997, §5.2 perturbation of the definite pencil), which for a fine
     * beam mesh is far above eps: the bound is computed, not assumed. The
     * eigenvector error is ~eps lambda_max / gap; we bound the difference of
     * the mass-normalised vectors by the same relative quantity with the
     * gap to the nearest neighbour. */
    vbi_bridge *b;
    vbi_modes *m1, *m2;
    vbi_bridge_params p = uniform(2, 33.1, 130, 4.4e10, 3900);
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    CHECK(b->n_dofs > VBI_DENSE_EIGEN_MAX_DOFS);
    CHECK_INT(vbi_modal_solve(b, 12, 0, &m1, NULL), VBI_OK);
    CHECK_INT(vbi_modal_solve(b, 13, 1, &m2, NULL), VBI_OK);
    CHECK_INT(m1->count, 12);
    const double eps = 2.220446049250313e-16, lmax = lambda_max_bound(b);
    for (int j = 0; j < 12; j++) {
        const double l1 = m1->omega[j] * m1->omega[j], l2 = m2->omega[j] * m2->omega[j];
        CHECK_NEAR(l1, l2, 10 * eps * lmax);
        double gap = fabs(m2->omega[j + 1] * m2->omega[j + 1] - l2);
        if (j > 0)
            gap = fmin(gap, l2 - m2->omega[j - 1] * m2->omega[j - 1]);
        double dmax = 0, vmax = 0;
        for (int i = 0; i < b->n_dofs; i++) {
            dmax = fmax(dmax, fabs(m1->phi[i + (size_t)j * b->n_dofs] -
                                   m2->phi[i + (size_t)j * b->n_dofs]));
            vmax = fmax(vmax, fabs(m2->phi[i + (size_t)j * b->n_dofs]));
        }
        CHECK(dmax <= 10 * eps * lmax / gap * vmax);
    }
    check_eigen_invariants(b, m1);
    vbi_modes_destroy(m1);
    vbi_modes_destroy(m2);
    vbi_bridge_destroy(b);
}

/* Simply supported beam of length l, point load P (positive up) at a:
 * deflection (up), moment (sagging +) and shear at x (Roark's Formulas,
 * 7th ed., Table 8.1 case 1e). */
static void ss_point(double l, double a, double P, double EI, double x, double *w,
                     double *M, double *V)
{
    const double b = l - a, W = -P; /* W downward */
    if (x <= a)
        *w = -W * b * x * (l * l - b * b - x * x) / (6 * l * EI);
    else
        *w = -W * a * (l - x) * (2 * l * x - x * x - a * a) / (6 * l * EI);
    *M = x <= a ? W * b * x / l : W * a * (l - x) / l;
    *V = x < a ? W * b / l : -W * a / l;
}

static void test_static_simple_span(void)
{
    const double L = 37.85, EI = 5.31e10, P = -143.7e3;
    vbi_bridge *b;
    vbi_bridge_params p = uniform(1, L, 24, EI, 3600);
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    double *u = malloc(sizeof(double) * b->n_dofs);
    const double positions[3] = {11.2037, 3 * L / 24 /* on a node */, 36.9};
    for (int ip = 0; ip < 3; ip++) {
        vbi_point_load ld = {positions[ip], P};
        CHECK_INT(vbi_bridge_static(b, &ld, 1, u, NULL), VBI_OK);
        const double xs[6] = {0.0, 5.117, ld.x, 18.925, 30.02, L};
        for (int i = 0; i < 6; i++) {
            double w, M, V;
            ss_point(L, ld.x, P, EI, xs[i], &w, &M, &V);
            vbi_section sec;
            vbi_bridge_section(b, u, NULL, NULL, &ld, 1, xs[i], -1, &sec);
            /* Hermite elements reproduce the cubic static solution exactly
             * between loads, so only round-off separates FE and closed form:
             * tolerances of 1e-9 of the peak values. */
            const double wref = fabs(P) * L * L * L / (48 * EI), Mref = fabs(P) * L / 4;
            CHECK_NEAR(sec.deflection, w, 1e-9 * wref);
            CHECK_NEAR(sec.moment, M, 1e-9 * Mref);
            if (xs[i] != ld.x && xs[i] > 0 && xs[i] < L)
                CHECK_NEAR(sec.shear, V, 1e-9 * fabs(P));
        }
        /* Shear jumps by the load at the load: V(x-) - V(x+) = -P. */
        vbi_section lft, rgt;
        vbi_bridge_section(b, u, NULL, NULL, &ld, 1, ld.x, -1, &lft);
        vbi_bridge_section(b, u, NULL, NULL, &ld, 1, ld.x, +1, &rgt);
        CHECK_NEAR(rgt.shear - lft.shear, P, 1e-9 * fabs(P));
        double w, M, V;
        ss_point(L, ld.x, P, EI, ld.x - 1e-9, &w, &M, &V);
        CHECK_NEAR(lft.shear, V, 1e-8 * fabs(P));
        /* Support shears = reactions. */
        vbi_section s0, sL;
        vbi_bridge_section(b, u, NULL, NULL, &ld, 1, 0.0, +1, &s0);
        vbi_bridge_section(b, u, NULL, NULL, &ld, 1, L, -1, &sL);
        CHECK_NEAR(s0.shear, -P * (L - ld.x) / L, 1e-9 * fabs(P));
        CHECK_NEAR(sL.shear, P * ld.x / L, 1e-9 * fabs(P));
    }
    free(u);
    vbi_bridge_destroy(b);
}

static void test_static_two_span(void)
{
    /* Two equal spans, load P at a in span 1. Force method: the interior
     * reaction R = -P a (3L^2 - a^2) / (2 L^3) (up for a downward load),
     * then superpose two simply supported cases on 2L. */
    const double L = 26.4, EI = 3.37e10, P = -96.3e3, a = 9.871;
    vbi_bridge *b;
    vbi_bridge_params p = uniform(2, L, 20, EI, 3000);
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    double *u = malloc(sizeof(double) * b->n_dofs);
    vbi_point_load ld = {a, P};
    CHECK_INT(vbi_bridge_static(b, &ld, 1, u, NULL), VBI_OK);
    const double R = -P * a * (3 * L * L - a * a) / (2 * L * L * L);
    const double xs[7] = {2.35, a, 17.77, L, 33.3, 44.123, 2 * L};
    for (int i = 0; i < 7; i++) {
        double w1, M1, V1, w2, M2, V2;
        ss_point(2 * L, a, P, EI, xs[i], &w1, &M1, &V1);
        ss_point(2 * L, L, R, EI, xs[i], &w2, &M2, &V2);
        vbi_section sec;
        vbi_bridge_section(b, u, NULL, NULL, &ld, 1, xs[i], -1, &sec);
        const double wref = fabs(P) * L * L * L / (48 * EI), Mref = fabs(P) * L / 4;
        CHECK_NEAR(sec.deflection, w1 + w2, 1e-9 * wref);
        CHECK_NEAR(sec.moment, M1 + M2, 1e-9 * Mref);
        if (xs[i] != a && xs[i] != L)
            CHECK_NEAR(sec.shear, V1 + V2, 1e-9 * fabs(P));
    }
    /* Interior support moment: hogging, -P a (L^2 - a^2) / (4 L^2). */
    vbi_section sup;
    vbi_bridge_section(b, u, NULL, NULL, &ld, 1, L, -1, &sup);
    CHECK_NEAR(sup.moment, P * a * (L * L - a * a) / (4 * L * L), 1e-9 * fabs(P) * L);
    free(u);
    vbi_bridge_destroy(b);
}

static void test_modal_section_continuity(void)
{
    /* A mode in free vibration (u = phi, a = -omega^2 phi) satisfies nodal
     * equilibrium, so the element-equilibrium moment and shear computed from
     * the element on the left of a node equal those from the element on the
     * right: a check of the inertia terms' signs. Also the moment approaches
     * EI phi'' of the continuum mode.
     *
     * The jump in shear (moment) across a node is the assembled residual
     * r = K phi - omega^2 M phi at the node's deflection (rotation) DOF, so
     * what the computation can deliver is the measured residual of the mode
     * plus the round-off of the two element evaluations. Both are taken
     * from this run, not assumed: f1 and the residual move by ~1e-9 of the
     * scale between OpenBLAS kernels, so a fixed fraction of the scale
     * cannot hold on every CPU (issue 16). A wrong sign of the inertia term
     * would give a jump of 2 omega^2 (M phi)_i, ~1e2 of the scale and ~1e6
     * times this bound. */
    const double L = 41.7, EI = 4.9e10, m = 3800;
    const double eps = 2.220446049250313e-16;
    vbi_bridge *b;
    vbi_modes *md;
    vbi_bridge_params p = uniform(1, L, 40, EI, m);
    p.damping_ratio[0] = p.damping_ratio[1] = 0; /* alpha = beta = 0 here */
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    CHECK_INT(vbi_modal_solve(b, 4, 0, &md, NULL), VBI_OK);
    const int n = b->n_dofs, nb = (b->kd + 1) * n;
    double *acc = malloc(sizeof(double) * n), *kp = malloc(sizeof(double) * n),
           *mp = malloc(sizeof(double) * n), *absphi = malloc(sizeof(double) * n),
           *kabs = malloc(sizeof(double) * n), *mabs = malloc(sizeof(double) * n),
           *Kb = malloc(sizeof(double) * nb), *Mb = malloc(sizeof(double) * nb);
    for (int i = 0; i < nb; i++) {
        Kb[i] = fabs(b->K_band[i]);
        Mb[i] = fabs(b->M_band[i]);
    }
    for (int j = 0; j < 4; j++) {
        const double *phi = md->phi + (size_t)j * n;
        const double w2 = md->omega[j] * md->omega[j];
        for (int i = 0; i < n; i++) {
            acc[i] = -w2 * phi[i];
            absphi[i] = fabs(phi[i]);
        }
        vbi_band_symv(n, b->kd, b->K_band, phi, kp);
        vbi_band_symv(n, b->kd, b->M_band, phi, mp);
        vbi_band_symv(n, b->kd, Kb, absphi, kabs);
        vbi_band_symv(n, b->kd, Mb, absphi, mabs);
        /* Scales of the mode's moment and shear: EI k^2 and EI k^3 times the
         * mass-normalised amplitude sqrt(2/(m L)) (continuum mode). */
        const double kj = (j + 1) * PI / L, amp = sqrt(2 / (m * L));
        const double Ms = EI * kj * kj * amp;
        for (int nd = 1; nd < b->n_nodes - 1; nd++) {
            vbi_section l, r;
            vbi_bridge_section(b, phi, NULL, acc, NULL, 0, b->x_node[nd], -1, &l);
            vbi_bridge_section(b, phi, NULL, acc, NULL, 0, b->x_node[nd], +1, &r);
            /* Per DOF: |residual| + round-off of the element sums. Each side
             * sums 8 products of terms bounded by (|K||phi| + w2 |M||phi|)_i;
             * 16 eps per side is the standard n eps summation bound with
             * n = 8 (Higham 2002, eq. 3.5), and the residual itself carries
             * the same round-off, hence the factor 2. */
            double tol[2];
            for (int k = 0; k < 2; k++) {
                const int g = b->dof[2 * nd + k];
                tol[k] = g < 0 ? 0.0
                               : 2.0 * (fabs(kp[g] - w2 * mp[g]) +
                                        2.0 * 16.0 * eps * (kabs[g] + w2 * mabs[g]));
            }
            CHECK_NEAR(l.shear, r.shear, tol[0]);
            CHECK_NEAR(l.moment, r.moment, tol[1]);
        }
        /* Continuum check at a quarter point: phi = A sin(k x), M = -EI k^2 phi. */
        const double k = (j + 1) * PI / L, xq = 0.2 * L;
        double wq;
        vbi_mode_at(b, md, j, xq, &wq, NULL, NULL);
        vbi_section q;
        vbi_bridge_section(b, phi, NULL, acc, NULL, 0, xq, -1, &q);
        /* FE mode against the continuum at 40 elements: the frequency error
         * is ~1e-7 and the shape error similar, 1e-4 of the scale is ample. */
        CHECK_NEAR(q.moment, -EI * k * k * wq, 1e-4 * Ms);
    }
    free(acc);
    free(kp);
    free(mp);
    free(absphi);
    free(kabs);
    free(mabs);
    free(Kb);
    free(Mb);
    vbi_modes_destroy(md);
    vbi_bridge_destroy(b);
}

static void test_rayleigh(void)
{
    vbi_bridge *b;
    vbi_bridge_params p = uniform(1, 50, 10, 5.3e10, 3600);
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    const double w1 = 15.14, w2 = 60.57;
    CHECK_INT(vbi_bridge_set_damping(b, w1, w2, 0.023, 0.017, NULL), VBI_OK);
    /* The ratios are reproduced at the calibration frequencies (round-off). */
    CHECK_NEAR(vbi_bridge_damping_ratio(b, w1), 0.023, 1e-15);
    CHECK_NEAR(vbi_bridge_damping_ratio(b, w2), 0.017, 1e-15);
    CHECK(vbi_bridge_set_damping(b, w1, w1, 0.02, 0.02, NULL) == VBI_EINVAL);
    /* xi_1/xi_2 = 50 is outside [w1/w2, w2/w1] = [0.25, 4]: beta < 0 would
     * make the higher modes negatively damped, so it is refused (and the
     * constants of the earlier calibration stay). */
    vbi_error err;
    CHECK(vbi_bridge_set_damping(b, w1, w2, 0.05, 0.001, &err) == VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "bridge.damping.ratio");
    CHECK_NEAR(vbi_bridge_damping_ratio(b, w1), 0.023, 1e-15);
    CHECK(vbi_bridge_set_damping(b, w1, w2, 0.001, 0.05, &err) == VBI_EINVAL); /* alpha < 0 */
    vbi_bridge_destroy(b);
}

/* The same beam as SUBSPANS sub-spans of about 2.5 m joined by free
 * supports: 8 over [0, a], the segment [a, a + len], 10 over the rest, so
 * that with 4 elements each no element is much shorter than the segment
 * model's (the eigensolve's round-off grows with K's condition, as the
 * shortest element's le^-4: 40 elements on a 2.5 m sub-span beside 25.7 m
 * cost 2e-5 in f1). The segment's sub-span gets EI_seg and m_seg. */
enum { SUBSPANS = 19 };
static void sub_spans(vbi_bridge_params *p, double L, double a, double len, double EI_seg,
                      double m_seg)
{
    for (int j = 0; j < 8; j++)
        p->span_length[j] = a / 8;
    p->span_length[8] = len;
    for (int j = 9; j < SUBSPANS; j++)
        p->span_length[j] = (L - a - len) / 10;
    p->EI[8] = EI_seg;
    p->mass_per_length[8] = m_seg;
    for (int j = 1; j < SUBSPANS; j++)
        p->supports[j].type = VBI_SUPPORT_FREE;
}

/* The first n frequencies (Hz) of a bridge; 0 on failure. */
static int frequencies(const vbi_bridge_params *p, int n, double *f)
{
    vbi_bridge *b;
    vbi_modes *md;
    if (vbi_bridge_create(p, &b, NULL) != VBI_OK)
        return 0;
    if (vbi_modal_solve(b, 0, 0, &md, NULL) != VBI_OK) {
        vbi_bridge_destroy(b);
        return 0;
    }
    for (int i = 0; i < n; i++)
        f[i] = md->omega[i] / (2 * PI);
    vbi_modes_destroy(md);
    vbi_bridge_destroy(b);
    return 1;
}

/* A segment with half the EI over 2.5 m (and, second, also 15 % more mass)
 * gives the frequencies of the same beam built from sub-spans joined by
 * free supports (issue 18): two different meshes of one continuum, so they
 * agree to the discretisation error (validation/segments.c also compares
 * both with the exact stepped beam). Why 2e-5: at these meshes (0.59 m
 * and at most 0.64 m elements) the Hermite h^4 error of mode 6 is
 * ~1e-6 (test_simply_supported_frequencies: 5e-4 at 4 elements per
 * half-wave, here ~13), mode 1 ~1e-9; 2e-5 is the bound, 20 times
 * that, while a segment missing or misplaced by one element moves f1 by
 * more than 1e-3. */
static void test_segments_equal_sub_spans(void)
{
    const double L = 47.3, EI = 6.12e10, m = 4170, a = 19.1, len = 2.5;
    const double mf[2] = {1.0, 1.15};
    for (int v = 0; v < 2; v++) {
        vbi_bridge_params ps = uniform(1, L, 80, EI, m);
        ps.n_segments = 1;
        ps.segments[0] = (vbi_segment){a, a + len, 0.5, mf[v]};
        vbi_bridge_params pj = uniform(SUBSPANS, 0, 4, EI, m);
        sub_spans(&pj, L, a, len, 0.5 * EI, mf[v] * m);
        double fs[6], fj[6], fu[6];
        CHECK(frequencies(&ps, 6, fs));
        CHECK(frequencies(&pj, 6, fj));
        vbi_bridge_params pu = uniform(1, L, 80, EI, m);
        CHECK(frequencies(&pu, 6, fu));
        for (int i = 0; i < 6; i++)
            CHECK_REL(fs[i], fj[i], 2e-5);
        CHECK(fs[0] < fu[0] * 0.999); /* the loss is felt */
    }
    /* the nodes: the pieces [0, 19.1], [19.1, 21.6], [21.6, 47.3] get
     * ceil(length / 0.59125 m) = 33, 5 and 44 equal elements, a node at
     * each segment end */
    vbi_bridge_params ps = uniform(1, L, 80, EI, m);
    ps.n_segments = 1;
    ps.segments[0] = (vbi_segment){a, a + len, 0.5, 1};
    vbi_bridge *b;
    CHECK_INT(vbi_bridge_create(&ps, &b, NULL), VBI_OK);
    CHECK_INT(b->n_elements, 82);
    int at_a = 0, at_b = 0;
    for (int i = 0; i < b->n_nodes; i++) {
        at_a += b->x_node[i] == a;
        at_b += b->x_node[i] == a + len;
    }
    CHECK_INT(at_a, 1);
    CHECK_INT(at_b, 1);
    for (int e = 0; e < b->n_elements; e++)
        CHECK(b->x_node[e + 1] - b->x_node[e] <= L / 80 * (1 + 1e-12));
    vbi_bridge_destroy(b);
}

/* vbi_bridge_locate_near (the contacts' walk from the last element) finds
 * what vbi_bridge_locate's bisection finds, field by field, from any start:
 * on a two-span bridge with a segment (unequal elements), at every node
 * exactly, just either side of it, inside elements, at both ends and off the
 * bridge, for both sides and starts far left, far right, near and out of
 * range. */
static void test_locate_near(void)
{
    vbi_bridge_params p = uniform(2, 23.7, 17, 4.4e9, 2870);
    p.n_segments = 1;
    p.segments[0] = (vbi_segment){5.3, 7.45, 0.6, 1.1};
    vbi_bridge *b;
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    const int starts[] = {-3, 0, 7, 20, 33, b->n_elements - 1, b->n_elements + 4};
    int checked = 0;
    for (int i = 0; i < b->n_nodes; i++)
        for (int d = -2; d <= 3; d++) {
            const double x = d == 3 ? b->x_node[i] + 0.37 * (i + 1 < b->n_nodes
                                                                ? b->x_node[i + 1] - b->x_node[i]
                                                                : 1.0)
                                    : b->x_node[i] + d * 1e-9;
            for (int side = -1; side <= 1; side += 2)
                for (size_t k = 0; k < sizeof starts / sizeof *starts; k++) {
                    vbi_locator a, c;
                    memset(&a, 0, sizeof a);
                    memset(&c, 0, sizeof c);
                    const int ra = vbi_bridge_locate(b, x, side, &a);
                    const int rc = vbi_bridge_locate_near(b, x, side, starts[k], &c);
                    CHECK_INT(rc, ra);
                    memcpy(c.d2N, a.d2N, sizeof c.d2N); /* not computed by _near */
                    CHECK(!memcmp(&a, &c, sizeof a));
                    checked += ra;
                }
        }
    CHECK(checked > 1000);
    vbi_bridge_destroy(b);
}

static void test_bad_segments(void)
{
    vbi_bridge *b = NULL;
    vbi_error err;
    vbi_bridge_params p = uniform(2, 20, 10, 5.3e10, 3600);
    p.n_segments = 1;
    p.segments[0] = (vbi_segment){18.5, 21.0, 0.5, 1}; /* across the interior support */
    CHECK_INT(vbi_bridge_create(&p, &b, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "bridge.segments.0");
    p.segments[0] = (vbi_segment){12.5, 14.0, 0, 1};
    CHECK_INT(vbi_bridge_create(&p, &b, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "bridge.segments.0.EI_factor");
    p.segments[0] = (vbi_segment){12.5, 14.0, 1, -1};
    CHECK_INT(vbi_bridge_create(&p, &b, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "bridge.segments.0.mass_factor");
    p.n_segments = 2;
    p.segments[0] = (vbi_segment){12.5, 14.0, 0.7, 1};
    p.segments[1] = (vbi_segment){13.5, 15.0, 0.7, 1};
    CHECK_INT(vbi_bridge_create(&p, &b, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "overlaps segment 0");
    CHECK(b == NULL);
}

static void test_bad_params(void)
{
    vbi_bridge *b = NULL;
    vbi_error err;
    vbi_bridge_params p = uniform(1, 50, 10, 5.3e10, 3600);
    p.EI[0] = -5;
    CHECK_INT(vbi_bridge_create(&p, &b, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "bridge.EI");
    CHECK(b == NULL);
    p = uniform(1, 50, 10, 5.3e10, 3600);
    p.supports[0].type = VBI_SUPPORT_FREE;
    p.supports[1].type = VBI_SUPPORT_FREE;
    CHECK_INT(vbi_bridge_create(&p, &b, &err), VBI_ENOTPOSDEF);
    CHECK_STR_CONTAINS(err.msg, "bridge.supports");
    p = uniform(1, 50, 10, 5.3e10, 3600);
    p.elements_per_span = 1000000000;
    CHECK_INT(vbi_bridge_create(&p, &b, &err), VBI_EINVAL);
    CHECK_STR_CONTAINS(err.msg, "bridge.elements_per_span");
}

static void test_allocation_failures(void)
{
    /* Every allocation of the constructors failing in turn: each returns
     * VBI_ENOMEM and leaves nothing behind (ASan build checks leaks). */
    vbi_bridge_params p = uniform(2, 20, 8, 5.3e10, 3600);
    vbi_alloc_fail_after(-1);
    vbi_bridge *b;
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    vbi_bridge_destroy(b);
    const long n_alloc = vbi_alloc_fail_after(-1);
    CHECK(n_alloc > 3);
    for (long i = 0; i < n_alloc; i++) {
        vbi_alloc_fail_after(i);
        b = (vbi_bridge *)1;
        CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_ENOMEM);
    }
    vbi_alloc_fail_after(-1);
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    for (int dense = 0; dense < 2; dense++) {
        vbi_modes *md;
        vbi_alloc_fail_after(-1);
        CHECK_INT(vbi_modal_solve(b, 5, dense, &md, NULL), VBI_OK);
        vbi_modes_destroy(md);
        const long n2 = vbi_alloc_fail_after(-1);
        for (long i = 0; i < n2; i++) {
            vbi_alloc_fail_after(i);
            CHECK_INT(vbi_modal_solve(b, 5, dense, &md, NULL), VBI_ENOMEM);
        }
        vbi_alloc_fail_after(-1);
    }
    vbi_bridge_destroy(b);
}

int main(void)
{
    RUN(test_element_matrices);
    RUN(test_shape_functions);
    RUN(test_simply_supported_frequencies);
    RUN(test_frequency_convergence_order);
    RUN(test_two_span_ratios);
    RUN(test_eigen_residuals);
    RUN(test_arpack_agrees);
    RUN(test_static_simple_span);
    RUN(test_static_two_span);
    RUN(test_modal_section_continuity);
    RUN(test_rayleigh);
    RUN(test_segments_equal_sub_spans);
    RUN(test_locate_near);
    RUN(test_bad_segments);
    RUN(test_bad_params);
    RUN(test_allocation_failures);
    return harness_finish();
}
