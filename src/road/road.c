/* Road profiles: ISO 8608 classes, parameter validation, the sampled
 * profile (roughness + file + features, then the envelopment filter) and
 * its evaluation.
 *
 * Grid. Samples sit at absolute positions x_j = j dx (j an integer, x from
 * the left abutment), not at x_from + i dx, so the abutment and every
 * multiple of the spacing are nodes whatever the range, and the random part
 * is the periodic line sum of synth.c evaluated at those x_j. Its period
 * follows the grid length (vbi_road_fft_length), so a different range is a
 * different realisation of the same seed: callers comparing cases on "the
 * same road" must keep the range (approach, bridge, vehicle length) fixed.
 *
 * Ends of the filter. The moving average at x needs the profile over
 * [x - a/2, x + a/2], so the grid is built ceil(a/(2 dx)) samples wider than
 * [x_from, x_to] on each side: the random part and the features are simply
 * evaluated there too, so no edge effect reaches the range. A measured file
 * cannot be extended: beyond its first and last points it is held at its
 * end values (constant extension), which only matters within a/2 of the
 * file's ends, and only if the file ends within a/2 of the range. Give a
 * file that reaches a/2 beyond the range to have no edge effect at all.
 */
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "common/alloc.h"
#include "common/rng.h"
#include "road/road_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

struct vbi_road {
    double x_from, x_to; /* m, the range asked for                            */
    int analytic;        /* features only, no filter: evaluated exactly        */
    int n_features;
    vbi_road_feature features[VBI_ROAD_MAX_FEATURES];
    double x0;           /* m, position of z[0] = j_lo dx                      */
    double dx;           /* m                                                  */
    size_t n;            /* samples, n >= 2, cover [x_from, x_to]              */
    double *z;           /* m, the profile after filtering (n of its places)   */
};

void vbi_road_params_default(vbi_road_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->gd_n0 = 0.0;
    p->waviness = 2.0;
    p->band[0] = 0.01;
    p->band[1] = 10.0;
    p->seed = 1;
    p->spacing = VBI_ROAD_DEFAULT_SPACING;
    p->moving_average = 0.0;
    p->n_features = 0;
    p->file_x = NULL;
    p->file_z = NULL;
    p->file_n = 0;
    p->file_slack = 0;
}

/* ISO 8608:2016 Table (degree of roughness at n0 = 0.1 cycles/m, w = 2):
 * geometric means 16, 64, 256, ... 262144 x 1e-6 m^3 for A..H, each class
 * spanning a factor 4 between the geometric means of its neighbours. */
vbi_status vbi_road_class_gd(char cls, double *gd_n0, double *lower, double *upper,
                             vbi_error *err)
{
    if (cls < 'A' || cls > 'H') {
        if (cls >= 0x20 && cls < 0x7f)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.class: unknown ISO 8608 class '%c' (expected one of "
                                 "A B C D E F G H, or \"smooth\")",
                                 cls);
        return vbi_error_set(err, VBI_EINVAL,
                             "road.class: unknown ISO 8608 class (character code %d; expected "
                             "one of A B C D E F G H, or \"smooth\")",
                             (int)(unsigned char)cls);
    }
    /* 16e-6 * 4^k by exact binary scaling, so the limits of neighbouring
     * classes are the same doubles (upper of B == lower of C). */
    const double gd = ldexp(16e-6, 2 * (cls - 'A'));
    if (gd_n0)
        *gd_n0 = gd;
    if (lower)
        *lower = 0.5 * gd;
    if (upper)
        *upper = 2.0 * gd;
    return VBI_OK;
}

char vbi_road_class_of(double gd_n0)
{
    for (char c = 'A'; c <= 'H'; c++) {
        double lo, hi;
        vbi_road_class_gd(c, NULL, &lo, &hi, NULL);
        if (gd_n0 >= lo && gd_n0 < hi)
            return c;
    }
    return '?';
}

double vbi_road_variance_theory(double gd_n0, double waviness, double n1, double n2)
{
    return vbi_road_psd_integral(gd_n0, waviness, n1, n2);
}

uint64_t vbi_road_seed_for(uint64_t base, uint64_t i)
{
    /* seed_i = M(base XOR M(i + g) + g) for i > 0, where M is the SplitMix64
     * output mix and g = 0x9e3779b97f4a7c15 its increment (vbi_splitmix64
     * computes M(state + g)). Every step is a bijection of 64-bit words, so
     * for a fixed base distinct i give distinct seeds, and base 1 with i = 1
     * shares nothing visible with base 2 with i = 0. */
    if (i == 0)
        return base;
    uint64_t s = i;
    uint64_t t = base ^ vbi_splitmix64(&s);
    return vbi_splitmix64(&t);
}

vbi_status vbi_road_class_gd_random(char cls, uint64_t seed, double *gd_n0, vbi_error *err)
{
    double lo, hi;
    vbi_status st = vbi_road_class_gd(cls, NULL, &lo, &hi, err);
    if (st != VBI_OK)
        return st;
    /* log-uniform on [lo, hi): ln Gd uniform, the ISO classes being equal
     * steps on a log axis. */
    vbi_rng rng;
    vbi_rng_seed(&rng, seed);
    const double u = vbi_rng_uniform(&rng);
    double gd = exp(log(lo) + u * log(hi / lo));
    if (gd >= hi) /* u < 1 but exp/log may round up to the open end */
        gd = nextafter(hi, 0.0);
    if (gd_n0)
        *gd_n0 = gd;
    return VBI_OK;
}

/* Elevation of one feature at x and its derivative (the formulas of
 * include/vbi/road.h). At the corners of a ramp the right derivative is
 * taken; a step has slope 0 (its derivative is a Dirac at x0: the jump is
 * carried by the elevation). */
static double feature_eval(const vbi_road_feature *f, double x, double *slope)
{
    const double s = x - f->x;
    *slope = 0.0;
    switch (f->type) {
    case VBI_FEATURE_BUMP:
        if (s < 0.0 || s > f->length)
            return 0.0;
        *slope = f->height * M_PI / f->length * sin(2.0 * M_PI * s / f->length);
        return 0.5 * f->height * (1.0 - cos(2.0 * M_PI * s / f->length));
    case VBI_FEATURE_RAMP:
        if (s < 0.0)
            return 0.0;
        if (s >= f->length)
            return f->height;
        *slope = f->height / f->length;
        return f->height * s / f->length;
    case VBI_FEATURE_STEP:
        return s >= 0.0 ? f->height : 0.0;
    }
    return 0.0;
}

static double features_eval(const vbi_road_feature *fs, int n, double x, double *slope)
{
    double z = 0.0, dz = 0.0;
    for (int i = 0; i < n; i++) {
        double d;
        z += feature_eval(&fs[i], x, &d);
        dz += d;
    }
    *slope = dz;
    return z;
}

static const char *feature_name(vbi_road_feature_type t)
{
    switch (t) {
    case VBI_FEATURE_BUMP: return "bump";
    case VBI_FEATURE_RAMP: return "ramp";
    case VBI_FEATURE_STEP: return "step";
    }
    return "feature";
}

/* Every check of vbi_road_create on its inputs, one message each, named by
 * the configuration key of SPEC §4. */
static vbi_status validate(const vbi_road_params *p, double x_from, double x_to,
                           vbi_error *err)
{
    if (!isfinite(x_from) || !isfinite(x_to) || !(x_to > x_from))
        return vbi_error_set(err, VBI_EINVAL,
                             "road: the profile range [%g, %g] m is empty or not finite "
                             "(the end must lie beyond the start)",
                             x_from, x_to);
    if (!(p->spacing > 0.0) || !isfinite(p->spacing))
        return vbi_error_set(err, VBI_EINVAL,
                             "road.spacing: must be a positive length in m (got %g)",
                             p->spacing);
    if (!(p->gd_n0 >= 0.0) || !isfinite(p->gd_n0))
        return vbi_error_set(err, VBI_EINVAL,
                             "road.Gd_n0: must be a PSD value >= 0 in m^3 (got %g)", p->gd_n0);

    if (p->gd_n0 > 0.0) {
        /* Waviness and band only matter for roughness: a smooth road with
         * a coarse grid is not refused for the default band. */
        if (!(p->waviness > 0.0) || !isfinite(p->waviness))
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.waviness: must be a positive number (got %g)",
                                 p->waviness);
        if (!(p->band[0] > 0.0) || !isfinite(p->band[0]))
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.band: lower limit must be a positive spatial frequency "
                                 "in cycles/m (got %g)",
                                 p->band[0]);
        if (!(p->band[1] > p->band[0]) || !isfinite(p->band[1]))
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.band: upper limit %g cycles/m must be above the lower "
                                 "limit %g cycles/m",
                                 p->band[1], p->band[0]);
        const double nyquist = 0.5 / p->spacing;
        if (p->band[1] > nyquist)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.band: upper limit %g cycles/m is above the Nyquist "
                                 "frequency %g cycles/m of a %g m grid (road.spacing)",
                                 p->band[1], nyquist, p->spacing);
        const double var = vbi_road_variance_theory(p->gd_n0, p->waviness, p->band[0],
                                                    p->band[1]);
        if (!isfinite(var))
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.waviness: %g over the band [%g, %g] cycles/m gives a "
                                 "non-finite variance",
                                 p->waviness, p->band[0], p->band[1]);
    }

    if (!(p->moving_average >= 0.0) || !isfinite(p->moving_average))
        return vbi_error_set(err, VBI_EINVAL,
                             "road.moving_average: must be a length >= 0 in m (got %g)",
                             p->moving_average);

    if (p->n_features < 0 || p->n_features > VBI_ROAD_MAX_FEATURES)
        return vbi_error_set(err, VBI_EINVAL, "road.features: %d features (at most %d)",
                             p->n_features, VBI_ROAD_MAX_FEATURES);
    for (int i = 0; i < p->n_features; i++) {
        const vbi_road_feature *f = &p->features[i];
        if (f->type != VBI_FEATURE_BUMP && f->type != VBI_FEATURE_RAMP &&
            f->type != VBI_FEATURE_STEP)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.features.%d.type: unknown feature type (code %d; "
                                 "expected bump, ramp or step)",
                                 i, (int)f->type);
        if (!isfinite(f->x))
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.features.%d.x: must be a finite position in m (got %g)",
                                 i, f->x);
        if (!isfinite(f->height))
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.features.%d.height: must be a finite height in m (got "
                                 "%g)",
                                 i, f->height);
        if (f->type != VBI_FEATURE_STEP && (!(f->length > 0.0) || !isfinite(f->length)))
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.features.%d.length: a %s needs a positive length in m "
                                 "(got %g)",
                                 i, feature_name(f->type), f->length);
    }

    if (p->file_n > 0) {
        if (!p->file_x || !p->file_z)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.file: %zu points announced but no data given", p->file_n);
        if (p->file_n < 2)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.file: a profile needs at least 2 points (got %zu)",
                                 p->file_n);
        for (size_t i = 0; i < p->file_n; i++) {
            if (!isfinite(p->file_x[i]) || !isfinite(p->file_z[i]))
                return vbi_error_set(err, VBI_EINVAL,
                                     "road.file: point %zu is not finite (x = %g m, elevation "
                                     "= %g m)",
                                     i + 1, p->file_x[i], p->file_z[i]);
            if (i > 0 && !(p->file_x[i] > p->file_x[i - 1]))
                return vbi_error_set(err, VBI_EINVAL,
                                     "road.file: x must increase strictly, but point %zu has "
                                     "x = %g m after x = %g m",
                                     i + 1, p->file_x[i], p->file_x[i - 1]);
        }
        /* within file_slack of the range's ends the file is held at its end
         * values (add_file), so it need only reach that far in */
        const double first = p->file_x[0], last = p->file_x[p->file_n - 1];
        const double slack = p->file_slack > 0 && isfinite(p->file_slack) ? p->file_slack : 0;
        const double need_from = x_from + slack, need_to = x_to - slack;
        if (first > need_from)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.file: the profile starts at x = %g m but the road is "
                                 "needed from x = %g m (%g m missing at the start)",
                                 first, need_from, first - need_from);
        if (last < need_to)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.file: the profile ends at x = %g m but the road is "
                                 "needed up to x = %g m (%g m missing at the end)",
                                 last, need_to, need_to - last);
    }
    return VBI_OK;
}

/* Linear interpolation of the file at increasing grid positions, held at
 * its end values outside it (see the head of this file), added to ext. */
static void add_file(const vbi_road_params *p, long long j0, size_t n, double dx, double *ext)
{
    size_t k = 0; /* file interval [k, k+1] holding x */
    const size_t m = p->file_n;
    for (size_t i = 0; i < n; i++) {
        const double x = (double)(j0 + (long long)i) * dx;
        double v;
        if (x <= p->file_x[0]) {
            v = p->file_z[0];
        } else if (x >= p->file_x[m - 1]) {
            v = p->file_z[m - 1];
        } else {
            while (k + 2 < m && p->file_x[k + 1] <= x)
                k++;
            const double t = (x - p->file_x[k]) / (p->file_x[k + 1] - p->file_x[k]);
            v = p->file_z[k] + t * (p->file_z[k + 1] - p->file_z[k]);
        }
        ext[i] += v;
    }
}

vbi_status vbi_road_create(const vbi_road_params *p, double x_from, double x_to,
                           vbi_road **out, vbi_error *err)
{
    vbi_status st;
    vbi_road *road = NULL;
    double *ext = NULL, *synth = NULL, *work = NULL;

    if (!out)
        return vbi_error_set(err, VBI_EINVAL, "road: NULL output pointer");
    *out = NULL;
    if (!p)
        return vbi_error_set(err, VBI_EINVAL, "road: NULL parameters");
    st = validate(p, x_from, x_to, err);
    if (st != VBI_OK)
        return st;

    const double dx = p->spacing;
    const double a = p->moving_average;
    /* Grid indices of the range, and the size check before any floor()
     * result is trusted as an integer (|x/dx| must stay far below 2^53). */
    const double span = (x_to - x_from) / dx + 2.0 * ceil(0.5 * a / dx) + 3.0;
    const double reach_max = fmax(fabs(x_from), fabs(x_to)) / dx;
    if (!(span <= (double)VBI_ROAD_MAX_SAMPLES))
        return vbi_error_set(err, VBI_EINVAL,
                             "road.spacing: %g m over the range [%g, %g] m (and "
                             "road.moving_average %g m) needs about %.3g samples, more than "
                             "the %zu allowed",
                             dx, x_from, x_to, a, span, VBI_ROAD_MAX_SAMPLES);
    if (!(reach_max < 0x1p52))
        return vbi_error_set(err, VBI_EINVAL,
                             "road.spacing: positions up to %g m from the abutment are too "
                             "many %g m steps away to index exactly",
                             fmax(fabs(x_from), fabs(x_to)), dx);
    /* A range end within 1e-9 dx of a node counts as on it, so that
     * [-3.1, 27.4] at 1 cm has its nodes at -3.10 and 27.40 despite
     * -3.1/0.01 = -310.00000000000006; eval clamps the resulting 1e-11 m. */
    const long long j_lo = (long long)floor(x_from / dx + 1e-9);
    long long j_hi = (long long)ceil(x_to / dx - 1e-9);
    if (j_hi <= j_lo)
        j_hi = j_lo + 1;
    const size_t n = (size_t)(j_hi - j_lo + 1);
    const size_t reach = vbi_road_ma_reach(a, dx);
    const size_t n_ext = n + 2 * reach;
    const long long j_ext = j_lo - (long long)reach;

    size_t n_fft = 0;
    if (p->gd_n0 > 0.0) {
        n_fft = vbi_road_fft_length(n_ext, dx, p->band[0]);
        if (n_fft == 0)
            return vbi_error_set(err, VBI_EINVAL,
                                 "road.band: lower limit %g cycles/m needs a synthesis period "
                                 "of %g m, more than %zu samples of road.spacing %g m",
                                 p->band[0], VBI_ROAD_MIN_PERIODS_N1 / p->band[0],
                                 VBI_ROAD_MAX_SAMPLES, dx);
    }

    road = vbi_calloc(1, sizeof *road);
    if (!road)
        goto nomem;
    road->x_from = x_from;
    road->x_to = x_to;
    road->dx = dx;
    road->x0 = (double)j_lo * dx;
    road->n = n;
    road->n_features = p->n_features;
    if (p->n_features > 0)
        memcpy(road->features, p->features, (size_t)p->n_features * sizeof p->features[0]);
    road->analytic = (p->gd_n0 == 0.0 && p->file_n == 0 && reach == 0);

    /* Two arrays serve the whole build: the spectrum (n_fft/2 + 1 complex
     * values, n_fft + 2 doubles), transformed into `synth` (n_fft >= n_ext
     * >= n samples), leaves its array free to hold the grid's samples (ext),
     * and `synth`, once copied out, receives the filtered profile (road->z
     * then has n_fft >= n places, n used).
     * Every further array would cost its first touch (about 3 us a page on
     * the reference machine, more than the arithmetic that fills it). */
    if (n_fft > 0) {
        ext = vbi_malloc(n_fft + 2, sizeof *ext);
        synth = vbi_malloc(n_fft, sizeof *synth);
        if (!ext || !synth)
            goto nomem;
        st = vbi_road_synthesize_into(n_fft, dx, p->gd_n0, p->waviness, p->band, p->seed,
                                      (double(*)[2])ext, synth, err);
        if (st != VBI_OK)
            goto fail;
        /* Sample j of the periodic line sum is synth[j mod n_fft]: the
         * first index reduced once, then stepped (a division per sample
         * cost more than the copy). */
        const long long nf = (long long)n_fft;
        long long j = j_ext % nf;
        size_t k = (size_t)(j < 0 ? j + nf : j);
        for (size_t i = 0; i < n_ext; i++) {
            ext[i] = synth[k];
            if (++k == n_fft)
                k = 0;
        }
    } else {
        ext = vbi_calloc(n_ext, sizeof *ext);
        if (!ext)
            goto nomem;
    }
    if (p->file_n > 0)
        add_file(p, j_ext, n_ext, dx, ext);
    for (size_t i = 0; i < n_ext && p->n_features > 0; i++) {
        double d;
        ext[i] += features_eval(p->features, p->n_features, (double)(j_ext + (long long)i) * dx,
                                &d);
    }

    if (reach > 0) {
        work = vbi_malloc(reach + 1, sizeof *work);
        road->z = synth ? synth : vbi_malloc(n, sizeof *road->z);
        synth = NULL;
        if (!work || !road->z)
            goto nomem;
        vbi_road_ma_apply(ext, n_ext, dx, a, work, road->z);
        vbi_free(work);
        work = NULL;
        vbi_free(ext);
        ext = NULL;
    } else {
        road->z = ext;
        ext = NULL;
        vbi_free(synth);
        synth = NULL;
    }
    *out = road;
    return VBI_OK;

nomem:
    st = vbi_error_set(err, VBI_ENOMEM, "road: out of memory for a %zu-sample profile",
                       n_ext);
fail:
    vbi_free(work);
    vbi_free(synth);
    vbi_free(ext); /* never road->z on a failure path */
    vbi_road_destroy(road);
    return st;
}

void vbi_road_destroy(vbi_road *road)
{
    if (!road)
        return;
    vbi_free(road->z);
    vbi_free(road);
}

vbi_status vbi_road_eval(const vbi_road *road, double x, double *elevation, double *slope)
{
    if (!road || !(x >= road->x_from && x <= road->x_to))
        return VBI_EINVAL;
    double z, dz;
    if (road->analytic) {
        z = features_eval(road->features, road->n_features, x, &dz);
    } else {
        /* Linear interpolation in the cell holding x; at a node the cell to
         * its right (the last cell at the last node). The clamps only absorb
         * the rounding of (x - x0)/dx at the ends. */
        double t = (x - road->x0) / road->dx;
        if (t < 0.0)
            t = 0.0;
        size_t i = (size_t)t;
        if (i > road->n - 2)
            i = road->n - 2;
        const double f = t - (double)i;
        const double z0 = road->z[i], z1 = road->z[i + 1];
        z = z0 + f * (z1 - z0);
        dz = (z1 - z0) / road->dx;
    }
    if (elevation)
        *elevation = z;
    if (slope)
        *slope = dz;
    return VBI_OK;
}

void vbi_road_range(const vbi_road *road, double *x_from, double *x_to)
{
    if (x_from)
        *x_from = road ? road->x_from : NAN;
    if (x_to)
        *x_to = road ? road->x_to : NAN;
}

size_t vbi_road_samples(const vbi_road *road, const double **z, double *x0, double *dx)
{
    if (!road) {
        if (z)
            *z = NULL;
        return 0;
    }
    if (z)
        *z = road->z;
    if (x0)
        *x0 = road->x0;
    if (dx)
        *dx = road->dx;
    return road->n;
}

static pthread_mutex_t planner_mutex = PTHREAD_MUTEX_INITIALIZER;

void road_planner_lock(void) { pthread_mutex_lock(&planner_mutex); }
void road_planner_unlock(void) { pthread_mutex_unlock(&planner_mutex); }
