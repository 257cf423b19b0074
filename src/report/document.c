/* The documents in memory (for the bindings) and the run document. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "report/report_internal.h"
#include "vbi/report.h"

vbi_status report_begin(report_buffer *b, vbi_jw *w, vbi_error *err)
{
    b->text = NULL;
    b->size = 0;
    b->f = open_memstream(&b->text, &b->size);
    if (!b->f)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory (a document in memory)");
    vbi_jw_init(w, b->f);
    return VBI_OK;
}

vbi_status report_end(report_buffer *b, vbi_jw *w, char **json, vbi_error *err)
{
    /* vbi_jw_finish ends the document with its newline and flushes */
    vbi_status st = vbi_jw_finish(w, err);
    if (fclose(b->f) != 0 && st == VBI_OK)
        st = vbi_error_set(err, VBI_ENOMEM, "out of memory (a document in memory)");
    if (st) {
        vbi_free(b->text);
        *json = NULL;
        return st == VBI_EIO ? vbi_error_set(err, VBI_ENOMEM, "out of memory (a document in "
                                                              "memory)")
                             : st;
    }
    *json = b->text;
    return VBI_OK;
}

void vbi_document_free(char *json) { vbi_free(json); }

void vbi_run_write_document(vbi_jw *w, const vbi_doc *doc, const vbi_results *r)
{
    vbi_jw_object(w, NULL);
    vbi_results_write_json_fields(w, r);
    vbi_doc_write_provenance(doc, w); /* "input" and "version" */
    vbi_jw_end(w);
}

vbi_status vbi_run_document(const vbi_doc *doc, int histories, char **json,
                            vbi_history **history, vbi_error *err)
{
    *json = NULL;
    if (history)
        *history = NULL;
    vbi_case c;
    vbi_status st = vbi_doc_to_case(doc, &c, err);
    if (st)
        return st;
    /* kept only when the caller takes them (the document has none) */
    c.analysis.histories = histories != 0;
    vbi_results r;
    st = vbi_run(&c, NULL, NULL, &r, err);
    vbi_case_free(&c);
    if (st) {
        vbi_doc_qualify_error(doc, err);
        return st;
    }
    report_buffer b;
    vbi_jw w;
    st = report_begin(&b, &w, err);
    if (st == VBI_OK) {
        vbi_run_write_document(&w, doc, &r);
        st = report_end(&b, &w, json, err);
    }
    if (st == VBI_OK && histories && history) {
        *history = vbi_malloc(1, sizeof **history);
        if (!*history) {
            vbi_document_free(*json);
            *json = NULL;
            st = vbi_error_set(err, VBI_ENOMEM, "out of memory");
        } else {
            /* the results give up their histories to the caller */
            **history = r.history;
            memset(&r.history, 0, sizeof r.history);
        }
    }
    vbi_results_free(&r);
    return st;
}

int vbi_history_columns(const vbi_history *h) { return h ? h->n_cols : 0; }
long vbi_history_rows(const vbi_history *h) { return h ? h->n_rows : 0; }
const char *vbi_history_name(const vbi_history *h, int column)
{
    return h && column >= 0 && column < h->n_cols ? h->names[column] : NULL;
}
const double *vbi_history_data(const vbi_history *h) { return h ? h->data : NULL; }

void vbi_history_destroy(vbi_history *h)
{
    if (!h)
        return;
    vbi_free(h->names);
    vbi_free(h->data);
    vbi_free(h);
}
