/* vbi modes: natural frequencies, periods, damping ratios, closed forms. */
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "report/report_internal.h"
#include "vbi/report.h"

static const double TWO_PI = 6.28318530717958647692;

/* Uniform equal spans on pinned supports: the case with a closed form
 * (segments make the beam non-uniform). */
static int closed_form_case(const vbi_bridge_params *p)
{
    if (p->n_segments > 0)
        return 0;
    for (int j = 0; j < p->n_spans; j++)
        if (p->span_length[j] != p->span_length[0] || p->EI[j] != p->EI[0] ||
            p->mass_per_length[j] != p->mass_per_length[0])
            return 0;
    for (int j = 0; j <= p->n_spans; j++)
        if (p->supports[j].type != VBI_SUPPORT_PINNED)
            return 0;
    return 1;
}

void vbi_modes_report_free(vbi_modes_report *r)
{
    if (!r)
        return;
    vbi_model_destroy(r->model);
    vbi_free(r->frequency_hz);
    vbi_free(r->closed_form_hz);
    vbi_case_free(&r->c);
    memset(r, 0, sizeof *r);
}

vbi_status vbi_modes_report_make(const vbi_doc *doc, int count, const char *count_name,
                                 vbi_modes_report *out, vbi_error *err)
{
    memset(out, 0, sizeof *out);
    if (count < 0)
        return vbi_error_set(err, VBI_ECONFIG, "%s: must be a whole number of at least 1 (got %d)",
                             count_name, count);
    vbi_status st = vbi_doc_to_case(doc, &out->c, err);
    if (st)
        return st;
    /* count 0: the default, as many as the model holds up to
     * VBI_MODES_DEFAULT_COUNT (the model always solves that many when it
     * has them) */
    st = vbi_model_create(&out->c.bridge, count ? count : 1, 0, &out->model, err);
    if (st) {
        const char *why = strstr(err ? err->msg : "", "the bridge model");
        if (err && strstr(err->msg, "analysis.modes") && why) {
            char tail[VBI_ERROR_MSG_SIZE];
            snprintf(tail, sizeof tail, "%s", why);
            vbi_error_set(err, VBI_ECONFIG, "%s: %d modes asked for, but %s", count_name, count,
                          tail);
        }
        vbi_doc_qualify_error(doc, err);
        goto fail;
    }
    const vbi_bridge *b = vbi_model_bridge(out->model);
    const vbi_modes *m = vbi_model_modes(out->model);
    const int asked = count ? count : VBI_MODES_DEFAULT_COUNT;
    const int n = asked < m->count ? asked : m->count;
    out->frequency_hz = vbi_malloc(4 * (size_t)n, sizeof(double));
    if (!out->frequency_hz) {
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory");
        goto fail;
    }
    out->n = n;
    out->omega = out->frequency_hz + n;
    out->period_s = out->frequency_hz + 2 * n;
    out->damping_ratio = out->frequency_hz + 3 * n;
    for (int j = 0; j < n; j++) {
        out->omega[j] = m->omega[j];
        out->frequency_hz[j] = out->omega[j] / TWO_PI;
        out->period_s[j] = 1 / out->frequency_hz[j];
        out->damping_ratio[j] = vbi_bridge_damping_ratio(b, out->omega[j]);
    }
    const vbi_bridge_params *p = &out->c.bridge;
    if (closed_form_case(p)) {
        out->closed_form_hz = vbi_malloc((size_t)n, sizeof(double));
        if (!out->closed_form_hz) {
            st = vbi_error_set(err, VBI_ENOMEM, "out of memory");
            goto fail;
        }
        out->n_closed_form = vbi_beam_continuous_frequencies(
            p->n_spans, p->span_length[0], p->EI[0], p->mass_per_length[0], n,
            out->closed_form_hz);
    }
    return VBI_OK;
fail:
    vbi_modes_report_free(out);
    return st;
}

void vbi_modes_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_modes_report *r)
{
    const vbi_bridge *b = vbi_model_bridge(r->model);
    vbi_jw_object(w, NULL);
    vbi_jw_int(w, "dofs", b->n_dofs);
    vbi_jw_int(w, "elements", b->n_elements);
    vbi_jw_numbers(w, "frequencies_hz", r->frequency_hz, r->n);
    vbi_jw_numbers(w, "angular_frequencies_rad_s", r->omega, r->n);
    vbi_jw_numbers(w, "periods_s", r->period_s, r->n);
    vbi_jw_numbers(w, "damping_ratios", r->damping_ratio, r->n);
    if (r->n_closed_form)
        vbi_jw_numbers(w, "closed_form_hz", r->closed_form_hz, r->n_closed_form);
    else
        vbi_jw_null(w, "closed_form_hz");
    vbi_jw_object(w, "rayleigh");
    vbi_jw_number(w, "alpha", b->rayleigh_alpha);
    vbi_jw_number(w, "beta", b->rayleigh_beta);
    vbi_jw_end(w);
    vbi_doc_write_provenance(doc, w); /* "input" and "version" */
    vbi_jw_end(w);
}

vbi_status vbi_modes_document(const vbi_doc *doc, int count, char **json, vbi_error *err)
{
    *json = NULL;
    vbi_modes_report r;
    vbi_status st = vbi_modes_report_make(doc, count, "count", &r, err);
    if (st)
        return st;
    report_buffer b;
    vbi_jw w;
    st = report_begin(&b, &w, err);
    if (st == VBI_OK) {
        vbi_modes_write_document(&w, doc, &r);
        st = report_end(&b, &w, json, err);
    }
    vbi_modes_report_free(&r);
    return st;
}
