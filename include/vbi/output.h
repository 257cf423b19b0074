/* vbi — machine-readable output: a streaming JSON writer, CSV tables, and
 * output files that appear whole or not at all.
 *
 * JSON numbers are written in the shortest of %.15g..%.17g that reads back
 * as the same double, CSV numbers with %.17g (both round-trip exact); non-finite numbers
 * become JSON null (JSON has no NaN). Writers record the first stream error
 * and report it at the end, so a full disk is an error, not a short file.
 */
#ifndef VBI_OUTPUT_H
#define VBI_OUTPUT_H

#include <stdio.h>

#include "vbi/error.h"
#include "vbi/solve.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VBI_JSON_MAX_DEPTH 32

typedef struct vbi_jw {
    FILE *f;
    int depth;
    int count[VBI_JSON_MAX_DEPTH]; /* items written at each level */
    char close[VBI_JSON_MAX_DEPTH]; /* '}' or ']' for each open level */
    int error;
} vbi_jw;

void vbi_jw_init(vbi_jw *w, FILE *f);
/* key is NULL inside arrays and at the top level. */
void vbi_jw_object(vbi_jw *w, const char *key);
void vbi_jw_array(vbi_jw *w, const char *key);
void vbi_jw_end(vbi_jw *w);
void vbi_jw_number(vbi_jw *w, const char *key, double v);
void vbi_jw_int(vbi_jw *w, const char *key, long v);
void vbi_jw_bool(vbi_jw *w, const char *key, int v);
void vbi_jw_string(vbi_jw *w, const char *key, const char *s);
void vbi_jw_null(vbi_jw *w, const char *key);
void vbi_jw_numbers(vbi_jw *w, const char *key, const double *v, long n);
/* Finish: newline, flush; VBI_EIO if any write failed. */
vbi_status vbi_jw_finish(vbi_jw *w, vbi_error *err);

/* The results of a run as one complete JSON object (docs/results.md). */
void vbi_results_write_json(vbi_jw *w, const char *key, const vbi_results *r);
/* The same members written into an object the caller has opened (so that
 * it can add its own, e.g. "input" and "version", before closing it). */
void vbi_results_write_json_fields(vbi_jw *w, const vbi_results *r);

/* Time histories as CSV with a header row (units in the column names). */
void vbi_history_write_csv(FILE *f, const vbi_history *h);

/* An output file written to a temporary name in its directory and renamed
 * into place by vbi_outfile_commit, so that readers never see half a file.
 * The directory is created (one level) if it does not exist. */
typedef struct vbi_outfile {
    FILE *f;
    char tmp[1024], path[1024];
} vbi_outfile;

vbi_status vbi_outfile_open(vbi_outfile *o, const char *dir, const char *name, vbi_error *err);
vbi_status vbi_outfile_commit(vbi_outfile *o, vbi_error *err);
void vbi_outfile_abort(vbi_outfile *o);
/* Remove DIR/NAME if it exists (a stale output of an earlier run). */
vbi_status vbi_outfile_remove(const char *dir, const char *name, vbi_error *err);
/* mkdir DIR if missing: VBI_ECONFIG when DIR exists and is not a directory
 * (bad input), VBI_EIO when it cannot be made. */
vbi_status vbi_output_dir(const char *dir, vbi_error *err);

#ifdef __cplusplus
}
#endif

#endif
