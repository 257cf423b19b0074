/* Validation: a moving force braking across a simply supported span
 * (issue 18, acceptance: "a moving force braking from 30 m/s at -3 m/s^2
 * across a simply supported span matches an exact modal solution of the
 * same problem within 0.2 % on the peak mid-span deflection").
 *
 * Reference (derivation in validation/braking_force.md). For a uniform
 * simply supported Euler-Bernoulli beam under a force P at x(t), the sine
 * modes decouple the equation of motion for ANY load path x(t):
 *
 *   q_n'' + 2 xi_n w_n q_n' + w_n^2 q_n = (2P/(mL)) sin(n pi x(t)/L)   (0 <= x(t) <= L)
 *   w_n = (n pi/L)^2 sqrt(EI/m),  w(x,t) = sum_n q_n(t) sin(n pi x/L)  (downward)
 *
 * with x(t) = v0 t + a t^2/2 (Meriam & Kraige, Engineering Mechanics:
 * Dynamics, sec. 2/2), and free vibration after the force has left. Each
 * mode is integrated on its own from rest with GSL's embedded Runge-Kutta
 * Prince-Dormand (8,9) (gsl_odeiv2_step_rk8pd) at a tolerance of 1e-12 on
 * the scaled coordinates, stopping exactly at the exit time (where the
 * forcing switches off) -- nothing of vbi's Newmark, FE mesh or modes is
 * used. Damping: vbi's Rayleigh damping, which the sine modes also
 * diagonalise, xi_n = alpha/(2 w_n) + beta w_n/2 calibrated at modes 1, 2
 * (Chopra, Dynamics of Structures, 4th ed., eq. 11.4.9).
 *
 * Compared: the largest downward mid-span deflection over the event (the
 * crossing and 1.25 T1 after), the reference sampled at vbi's step times.
 * Odd modes up to n = 63 (even modes vanish at mid-span); the table of the
 * mode count shows the convergence. Both vbi paths, undamped and 2 %
 * damped. The constant-speed crossing at 30 m/s is shown beside it, so that
 * the bound can tell braking from not braking.
 *
 * Exit status 1 if the 0.2 % bound is missed. */
#define VAL_PROGRAM "braking_force"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>

#include "validation.h"

static const double PI = 3.14159265358979323846;

/* the case */
static const double L = 38.6, EI = 1.92e10, MU = 4850, P = 118.5e3;
static const double V0 = 30.0, ACC = -3.0;
#define N_MAX 63

typedef struct mode_ode {
    double w, xi;    /* rad/s, damping ratio */
    double n;        /* mode number */
    double q_scale;  /* m: y = q / q_scale */
    int loaded;      /* forcing on (before the exit) */
    double v0, a;
} mode_ode;

/* y = [q/q_scale, q'/q_scale] */
static int rhs(double t, const double y[], double dydt[], void *params)
{
    const mode_ode *m = params;
    double f = 0;
    if (m->loaded) {
        const double x = m->v0 * t + 0.5 * m->a * t * t;
        f = 2 * P / (MU * L) * sin(m->n * PI * x / L) / m->q_scale;
    }
    dydt[0] = y[1];
    dydt[1] = f - 2 * m->xi * m->w * y[1] - m->w * m->w * y[0];
    return GSL_SUCCESS;
}

/* q_n at t_k = k dt, k = 0..nk-1, for a force path with exit time t_exit. */
static int integrate_mode(mode_ode *m, double dt, long nk, double t_exit, double *q)
{
    gsl_odeiv2_system sys = {rhs, NULL, 2, m};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6 / m->w, 1e-12, 1e-12);
    if (!d)
        return 1;
    double y[2] = {0, 0}, t = 0;
    m->loaded = 1;
    q[0] = 0;
    for (long k = 1; k < nk; k++) {
        const double tk = (double)k * dt;
        if (m->loaded && tk >= t_exit) {
            if (gsl_odeiv2_driver_apply(d, &t, t_exit, y) != GSL_SUCCESS)
                return 1;
            m->loaded = 0;
            gsl_odeiv2_driver_reset(d);
        }
        if (gsl_odeiv2_driver_apply(d, &t, tk, y) != GSL_SUCCESS)
            return 1;
        q[k] = y[0] * m->q_scale;
    }
    gsl_odeiv2_driver_free(d);
    return 0;
}

typedef struct reference {
    double peak[N_MAX + 1]; /* largest mid-span deflection with odd modes 1..n */
} reference;

/* The reference peaks for every odd mode count, over nk steps of dt. */
static int reference_peaks(double zeta, double v0, double a, double dt, long nk, reference *ref)
{
    const double w1 = pow(PI / L, 2) * sqrt(EI / MU), w2 = 4 * w1;
    const double alpha = 2 * zeta * w1 * w2 / (w1 + w2), beta = 2 * zeta / (w1 + w2);
    const double disc = v0 * v0 + 2 * a * L;
    const double t_exit = a == 0 ? L / v0 : 2 * L / (v0 + sqrt(disc));
    double *q = malloc(sizeof(double) * (size_t)nk), *w = calloc((size_t)nk, sizeof(double));
    if (!q || !w)
        return 1;
    for (int n = 1; n <= N_MAX; n += 2) {
        mode_ode m;
        m.n = n;
        m.w = n * n * w1;
        m.xi = alpha / (2 * m.w) + beta * m.w / 2;
        m.q_scale = 2 * P * L * L * L / (pow(n * PI, 4) * EI);
        m.v0 = v0;
        m.a = a;
        if (integrate_mode(&m, dt, nk, t_exit, q))
            return 1;
        const double s = sin(n * PI / 2);
        double pk = 0;
        for (long k = 0; k < nk; k++) {
            w[k] += s * q[k];
            pk = fmax(pk, w[k]);
        }
        ref->peak[n] = pk;
    }
    free(q);
    free(w);
    return 0;
}

static int run_vbi(const char *solver, double zeta, double a, double dt, double tail,
                   vbi_results *r)
{
    char json[1536];
    snprintf(json, sizeof json,
             "{ \"bridge\": { \"spans\": [%.17g], \"elements_per_span\": 40, \"EI\": %.17g,"
             " \"mass_per_length\": %.17g, \"damping\": { \"ratio\": %.17g } },"
             " \"vehicle\": { \"start\": 0, \"speed\": %.17g, \"acceleration\": %.17g,"
             " \"axles\": [ { \"x\": 0, \"load\": %.17g } ] },"
             " \"analysis\": { \"dt\": %.17g, \"solver\": \"%s\", \"modes\": 16,"
             " \"free_vibration\": %.17g }, \"output\": { \"histories\": false } }",
             L, EI, MU, zeta, V0, a, P, dt, solver, tail);
    return val_run_json(json, r);
}

int main(void)
{
    openblas_set_num_threads(1);
    gsl_set_error_handler_off();
    const double w1 = pow(PI / L, 2) * sqrt(EI / MU), T1 = 2 * PI / w1;
    const double dt = T1 / 2000, tail = 1.25 * T1;
    const double t_exit = 2 * L / (V0 + sqrt(V0 * V0 + 2 * ACC * L));
    const double v_exit = V0 + ACC * t_exit;
    const double wst = P * L * L * L / (48 * EI);
    printf("braking moving force on a simply supported span\n");
    printf("L = %.4g m, EI = %.4g N m^2, m = %.4g kg/m, f1 = %.6g Hz, P = %.6g kN, "
           "PL^3/48EI = %.6g mm\n",
           L, EI, MU, w1 / (2 * PI), P / 1e3, 1e3 * wst);
    printf("x(t) = v0 t + a t^2/2, v0 = %.4g m/s, a = %.4g m/s^2: exit at t = %.6g s, "
           "%.6g m/s\n",
           V0, ACC, t_exit, v_exit);
    printf("dt = T1/2000 = %.6g s, window: the crossing + 1.25 T1 = %.6g s\n\n", dt, tail);
    const double zetas[2] = {0, 0.02};
    const char *solvers[2] = {"fem", "modal"};
    int failed = 0;
    for (int z = 0; z < 2; z++) {
        /* vbi's step count: ceil((t_exit + tail)/dt), the state at step 0 too */
        vbi_results rv[2], rc;
        for (int k = 0; k < 2; k++)
            if (run_vbi(solvers[k], zetas[z], ACC, dt, tail, &rv[k]))
                return 2;
        if (run_vbi("fem", zetas[z], 0, dt, tail, &rc))
            return 2;
        const long nk = rv[0].steps + 1;
        reference ref, refc;
        const double t0 = val_now();
        if (reference_peaks(zetas[z], V0, ACC, dt, nk, &ref) ||
            reference_peaks(zetas[z], V0, 0, dt, rc.steps + 1, &refc)) {
            fprintf(stderr, "braking_force: the ODE integration failed\n");
            return 2;
        }
        const double tref = val_now() - t0;
        printf("damping ratio %.3g (Rayleigh, modes 1 and 2); %ld steps\n", zetas[z],
               rv[0].steps);
        printf("  reference: convergence in the number of modes (odd modes 1..n)\n");
        printf("  %4s %22s %12s\n", "n", "peak w(L/2) (m)", "change");
        const int show[] = {1, 3, 5, 7, 11, 15, 21, 31, 47, 63};
        double prev = NAN;
        for (size_t i = 0; i < sizeof show / sizeof *show; i++) {
            const double pk = ref.peak[show[i]];
            printf("  %4d %22.15g %12.2e\n", show[i], pk, isfinite(prev) ? pk / prev - 1 : NAN);
            prev = pk;
        }
        const double wref = ref.peak[N_MAX];
        printf("  (reference integrations %.2f s)\n", tref);
        printf("  %-28s %22s %12s\n", "", "peak w(L/2) (m)", "rel. error");
        printf("  %-28s %22.15g\n", "reference, braking", wref);
        for (int k = 0; k < 2; k++) {
            const double e = rv[k].daf.deflection_max / wref - 1;
            printf("  vbi %-24s %22.15g %12.2e\n", solvers[k], rv[k].daf.deflection_max, e);
            failed |= !(fabs(e) <= 2e-3);
            vbi_results_free(&rv[k]);
        }
        printf("  %-28s %22.15g %12.2e  (vbi fem %.15g: %.2e)\n",
               "constant 30 m/s, reference", refc.peak[N_MAX], refc.peak[N_MAX] / wref - 1,
               rc.daf.deflection_max, rc.daf.deflection_max / refc.peak[N_MAX] - 1);
        vbi_results_free(&rc);
        printf("\n");
    }
    printf("bound: 0.2 %% on the peak mid-span deflection, both paths: %s\n",
           failed ? "MISSED" : "met");
    return failed;
}
