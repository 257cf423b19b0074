/* The case source of a study (vbi/study.h): each job's case is a copy of the
 * base case, validated once, with the job's values applied to its fields
 * (vbi_case_apply, src/io/apply.c) and its speed and realisation
 * (vbi_job_apply). The document is not cloned, edited or read again per job,
 * and nothing shared is written, so no lock is needed whatever the driver's
 * threads (OpenMP, Python, MPI ranks with threads). */
#include <stddef.h>
#include <string.h>

#include "common/alloc.h"
#include "vbi/config.h"

/* vbi_case_copy of the parts a case uses: the vehicle slots beyond
 * n_vehicles (most of the struct's 340 kB) are not copied and keep what c
 * held, as nothing reads them; about 1 us for the seed case instead of 10. */
static vbi_status copy_used(vbi_case *c, const vbi_case *base, vbi_error *err)
{
    const size_t head = offsetof(vbi_case, vehicles), tail = offsetof(vbi_case, road);
    memcpy(c, base, head);
    memcpy(c->vehicles, base->vehicles, sizeof base->vehicles[0] * (size_t)base->n_vehicles);
    memcpy((char *)c + tail, (const char *)base + tail, sizeof *c - tail);
    c->road_file_x = c->road_file_z = NULL;
    c->road.file_x = c->road.file_z = NULL;
    if (base->road_file_x && base->road.file_n > 0) {
        const size_t n = base->road.file_n;
        c->road_file_x = vbi_malloc(n, sizeof(double));
        c->road_file_z = vbi_malloc(n, sizeof(double));
        if (!c->road_file_x || !c->road_file_z) {
            vbi_case_free(c);
            return vbi_error_set(err, VBI_ENOMEM, "out of memory copying a case");
        }
        memcpy(c->road_file_x, base->road_file_x, n * sizeof(double));
        memcpy(c->road_file_z, base->road_file_z, n * sizeof(double));
        c->road.file_x = c->road_file_x;
        c->road.file_z = c->road_file_z;
    }
    return VBI_OK;
}

static vbi_status job_case(const vbi_case *base, const vbi_doc *doc, const vbi_job *job,
                           vbi_case *c, vbi_error *err)
{
    vbi_status st = copy_used(c, base, err);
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
