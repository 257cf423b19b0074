/* The case source of a study (vbi/study.h): each job's case is a copy of the
 * base case, validated once, with the job's values applied to its fields
 * (vbi_case_apply, src/io/apply.c) and its speed and realisation
 * (vbi_job_apply). The document is not cloned, edited or read again per job,
 * and nothing shared is written, so no lock is needed whatever the driver's
 * threads (OpenMP, Python, MPI ranks with threads).
 *
 * A study may also vary a value the apply step has no setter for, because
 * it changes the case's structure rather than a field: a vehicle template
 * by name (`"vehicle": ["seed", "truck_three_axle"]`), a road file, a
 * name. Such a job's case is built as --set builds it: the document
 * cloned, the values set, the case read and validated (the reader is the
 * one definition of what such a value means). */
#include <pthread.h>
#include <stddef.h>
#include <string.h>

#include "common/alloc.h"
#include "io/schema.h"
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

/* Document edits of the second route are serialised: they are rare (a
 * template swap costs a file read anyway), and nothing then relies on
 * cJSON's reentrancy beyond what it documents. A mutex, not an OpenMP
 * critical section, so that any driver's threads are covered. */
static pthread_mutex_t doc_lock = PTHREAD_MUTEX_INITIALIZER;

static vbi_status job_case_by_document(const vbi_doc *doc, const vbi_job *job, vbi_case *c,
                                       vbi_error *err)
{
    vbi_doc *d;
    pthread_mutex_lock(&doc_lock);
    vbi_status st = vbi_doc_clone(doc, &d, err);
    if (!st) {
        for (int i = 0; i < job->n_values && !st; i++) {
            const vbi_job_value *v = &job->values[i];
            st = v->is_string ? vbi_doc_set_string(d, v->path, v->string, err)
                              : vbi_doc_set_number(d, v->path, v->number, err);
        }
        if (!st)
            st = vbi_doc_case_only(d, c, err);
        vbi_doc_destroy(d);
    }
    pthread_mutex_unlock(&doc_lock);
    if (st)
        return st;
    st = vbi_job_apply(job, c, err);
    if (st)
        vbi_case_free(c);
    return st;
}

/* Whether every value of the job has a setter in the apply step. */
static int appliable(const vbi_case *base, const vbi_job *job)
{
    vbi_error e;
    for (int i = 0; i < job->n_values; i++)
        if (io_apply_path_check(base, job->values[i].path, &e) != VBI_OK)
            return 0;
    return 1;
}

/* The job's case by the apply step, or by the document (when there is one)
 * for a value the apply step has no setter for. */
static vbi_status any_job_case(const vbi_case *base, const vbi_doc *doc, const vbi_job *job,
                               vbi_case *c, vbi_error *err)
{
    if (doc && !appliable(base, job))
        return job_case_by_document(doc, job, c, err);
    return job_case(base, doc, job, c, err);
}

static vbi_status make(const vbi_case_source *src, const vbi_job *job, vbi_case *c,
                       vbi_error *err)
{
    return any_job_case(src->base, src->ctx, job, c, err);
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
        st = any_job_case(base, doc, job, c, err);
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
