/* vbi road: the profile a run would drive over, its PSD beside the ISO 8608
 * target, RMS against theory, and the class of the estimate. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "report/report_internal.h"
#include "vbi/report.h"

static double rms_of(const double *z, size_t n)
{
    double m = 0, s = 0;
    for (size_t i = 0; i < n; i++)
        m += z[i];
    m /= (double)n;
    for (size_t i = 0; i < n; i++)
        s += (z[i] - m) * (z[i] - m);
    return sqrt(s / (double)n);
}

void vbi_road_report_free(vbi_road_report *r)
{
    if (!r)
        return;
    vbi_free(r->freq);
    vbi_free(r->psd);
    vbi_road_destroy(r->road);
    vbi_road_destroy(r->road_stats);
    vbi_case_free(&r->c);
    memset(r, 0, sizeof *r);
}

/* The stretch a run of the case drives over (the bridge alone when the case
 * has no vehicle). */
static vbi_status road_stretch(const vbi_case *c, double *x0, double *x1, vbi_error *err)
{
    *x0 = 0;
    *x1 = 0;
    if (c->n_vehicles > 0)
        return vbi_case_road_range(c, x0, x1, err);
    for (int j = 0; j < c->bridge.n_spans; j++)
        *x1 += c->bridge.span_length[j];
    return VBI_OK;
}

/* Welch estimate of the statistics profile zs and the Gd(n0) fitted to it. */
static vbi_status road_spectrum(vbi_road_report *r, const double *zs, size_t ns, vbi_error *err)
{
    const vbi_road_params *p = &r->c.road;
    /* Welch segments: the largest power of two with at least 8 segments
     * (with 50 % overlap, 15 averaged periodograms). */
    size_t seg = 8;
    while (seg * 2 <= ns / 4)
        seg *= 2;
    r->segment = seg;
    r->gd_estimate = NAN;
    /* Bins below 3/(segment length) carry the Hann window's leakage. */
    r->n_low = 3.0 / ((double)seg * r->dx);
    if (ns < 4 * 8)
        return VBI_OK;
    r->freq = vbi_malloc((size_t)(seg / 2 + 1), sizeof(double));
    r->psd = vbi_malloc((size_t)(seg / 2 + 1), sizeof(double));
    if (!r->freq || !r->psd)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory");
    vbi_status st = vbi_road_psd_estimate(zs, ns, r->dx, seg, r->freq, r->psd, &r->n_psd, err);
    if (st)
        return st;
    /* Fit over the band, above the lowest two bins (window leakage). */
    if (r->rough)
        r->gd_estimate = vbi_road_fit_gd_n0(r->freq, r->psd, r->n_psd, p->waviness,
                                            fmax(p->band[0], r->n_low), p->band[1]);
    else /* a measured profile: fit the ISO slope w = 2 over the default band */
        r->gd_estimate =
            vbi_road_fit_gd_n0(r->freq, r->psd, r->n_psd, 2.0, fmax(0.01, r->n_low), 10.0);
    return VBI_OK;
}

vbi_status vbi_road_report_make(const vbi_doc *doc, vbi_road_report *out, vbi_error *err)
{
    memset(out, 0, sizeof *out);
    vbi_status st = vbi_doc_to_case(doc, &out->c, err);
    if (st)
        return st;
    double x0, x1;
    st = road_stretch(&out->c, &x0, &x1, err);
    if (st)
        goto fail;
    const vbi_road_params *p = &out->c.road;
    st = vbi_road_create(p, x0, x1, &out->road, err);
    if (st) {
        vbi_doc_qualify_error(doc, err);
        goto fail;
    }
    out->n = vbi_road_samples(out->road, &out->z, &out->x_from, &out->dx);
    out->rough = p->gd_n0 > 0;
    /* The statistics describe the road itself: the random part (or the
     * measured profile) without the features and without the tyre filter,
     * which models the wheel, not the road. Same seed, same random part. */
    out->rms_as_driven = out->n > 1 ? rms_of(out->z, out->n) : 0;
    const double *zs = out->z;
    size_t ns = out->n;
    if (p->moving_average > 0 || p->n_features > 0) {
        vbi_road_params q = *p;
        q.moving_average = 0;
        q.n_features = 0;
        double sx0, sdx;
        st = vbi_road_create(&q, x0, x1, &out->road_stats, err);
        if (st) {
            vbi_doc_qualify_error(doc, err);
            goto fail;
        }
        ns = vbi_road_samples(out->road_stats, &zs, &sx0, &sdx);
        out->stats_differ = 1;
    }
    out->rms = ns > 1 ? rms_of(zs, ns) : 0;
    out->rms_target =
        out->rough
            ? sqrt(vbi_road_variance_theory(p->gd_n0, p->waviness, p->band[0], p->band[1]))
            : 0;
    st = road_spectrum(out, zs, ns, err);
    if (st)
        goto fail;
    out->class_used = out->rough ? vbi_road_class_of(p->gd_n0) : '-';
    out->class_estimate = isfinite(out->gd_estimate) ? vbi_road_class_of(out->gd_estimate) : '-';
    return VBI_OK;
fail:
    vbi_road_report_free(out);
    return st;
}

double vbi_road_report_target(const vbi_road_report *r, size_t i)
{
    const vbi_road_params *p = &r->c.road;
    const double nn = r->freq[i];
    return r->rough && nn >= p->band[0] && nn <= p->band[1]
               ? p->gd_n0 * pow(nn / VBI_ISO_N0, -p->waviness)
               : 0;
}

/* What the profile is: an ISO class (its geometric-mean value, or a value
 * drawn within it), an explicit Gd(n0), a measured file, a smooth road. */
static void write_source(vbi_jw *w, const vbi_road_report *r)
{
    const vbi_road_params *p = &r->c.road;
    const char *source = !r->rough       ? (p->file_n ? "file" : "smooth")
                         : r->c.road_class ? (r->c.road_gd_random ? "class_random" : "class")
                                           : "gd_n0";
    vbi_jw_string(w, "source", source);
    char ubuf[2] = {r->class_used, '\0'};
    if (r->rough && r->class_used != '?')
        vbi_jw_string(w, "class", ubuf);
    else if (r->rough || p->file_n)
        vbi_jw_null(w, "class");
    else
        vbi_jw_string(w, "class", "smooth");
}

void vbi_road_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_road_report *r)
{
    const vbi_road_params *p = &r->c.road;
    vbi_jw_object(w, NULL);
    vbi_jw_number(w, "rms", r->rms);
    vbi_jw_number(w, "rms_as_driven", r->rms_as_driven);
    vbi_jw_number(w, "rms_target", r->rough ? r->rms_target : NAN);
    vbi_jw_number(w, "gd_n0", r->rough ? p->gd_n0 : NAN);
    vbi_jw_number(w, "gd_n0_estimate", r->gd_estimate);
    char cbuf[2] = {r->class_estimate, '\0'};
    if (isfinite(r->gd_estimate) && r->class_estimate != '?')
        vbi_jw_string(w, "class_estimate", cbuf);
    else
        vbi_jw_null(w, "class_estimate");
    write_source(w, r);
    vbi_jw_number(w, "waviness", p->waviness);
    vbi_jw_numbers(w, "band", p->band, 2);
    vbi_jw_int(w, "seed", (long)p->seed);
    vbi_jw_number(w, "moving_average", p->moving_average);
    vbi_jw_number(w, "x_from", r->x_from);
    vbi_jw_number(w, "spacing", r->dx);
    vbi_jw_int(w, "samples", (long)r->n);
    vbi_jw_int(w, "psd_segment", (long)r->segment);
    if (r->n_psd > 1) {
        /* the Welch estimate beside the ISO target (0 outside the band),
         * without the zero-frequency bin */
        const long m = (long)r->n_psd - 1;
        vbi_jw_object(w, "psd");
        vbi_jw_numbers(w, "n_cycles_per_m", r->freq + 1, m);
        vbi_jw_numbers(w, "estimate_m3", r->psd + 1, m);
        double *target = vbi_malloc((size_t)m, sizeof(double));
        if (target) {
            for (size_t i = 1; i < r->n_psd; i++)
                target[i - 1] = vbi_road_report_target(r, i);
            vbi_jw_numbers(w, "iso_target_m3", target, m);
            vbi_free(target);
        } else {
            w->error = 1; /* reported by vbi_jw_finish as a failed write */
        }
        vbi_jw_end(w);
    }
    vbi_doc_write_provenance(doc, w); /* "input" and "version" */
    vbi_jw_end(w);
}

vbi_status vbi_road_document(const vbi_doc *doc, char **json, vbi_error *err)
{
    *json = NULL;
    vbi_road_report r;
    vbi_status st = vbi_road_report_make(doc, &r, err);
    if (st)
        return st;
    report_buffer b;
    vbi_jw w;
    st = report_begin(&b, &w, err);
    if (st == VBI_OK) {
        vbi_road_write_document(&w, doc, &r);
        st = report_end(&b, &w, json, err);
    }
    vbi_road_report_free(&r);
    return st;
}
