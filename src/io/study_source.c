/* The case source of a study (vbi/study.h): each job's case is a copy of the
 * base case, validated once, with the job's values applied to its fields
 * (vbi_case_apply, src/io/apply.c) and its speed and realisation
 * (vbi_job_apply). The document is not cloned, edited or read again per job,
 * and nothing shared is written, so no lock is needed whatever the driver's
 * threads (OpenMP, Python, MPI ranks with threads). */
#include "common/alloc.h"
#include "vbi/config.h"

static vbi_status job_case(const vbi_case *base, const vbi_doc *doc, const vbi_job *job,
                           vbi_case *c, vbi_error *err)
{
    vbi_status st = vbi_case_copy(c, base, err);
    if (st)
        return st;
    st = vbi_case_apply(c, job->values, job->n_values, doc, err);
    if (!st)
        st = vbi_job_apply(job, c, err);
    if (st)
        vbi_case_free(c);
    return st;
}

static vbi_status make(const vbi_case_source *src, const vbi_job *job, vbi_case *c,
                       vbi_error *err)
{
    return job_case(src->base, src->ctx, job, c, err);
}

vbi_status vbi_doc_job_case(const vbi_doc *doc, const vbi_job *job, vbi_case *c,
                            vbi_error *err)
{
    /* one job alone: the base case is validated for it */
    vbi_case *base = vbi_malloc(1, sizeof *base);
    if (!base)
        return vbi_error_set(err, VBI_ENOMEM, "out of memory for a case");
    vbi_status st = vbi_doc_case_only(doc, base, err);
    if (!st) {
        st = job_case(base, doc, job, c, err);
        vbi_case_free(base);
    }
    vbi_free(base);
    return st;
}

vbi_status vbi_doc_case_source(const vbi_doc *doc, vbi_case *base, vbi_case_source *src,
                               vbi_error *err)
{
    vbi_status st = vbi_doc_to_case(doc, base, err);
    if (st)
        return st;
    src->make = make;
    src->ctx = doc;
    src->base = base;
    return VBI_OK;
}

void vbi_case_source_on_case(const vbi_case *base, vbi_case_source *src)
{
    src->make = make;
    src->ctx = NULL;
    src->base = base;
}
