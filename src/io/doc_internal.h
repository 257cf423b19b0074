/* Internal to src/io: the document structure and the strict readers. */
#ifndef VBI_IO_DOC_INTERNAL_H
#define VBI_IO_DOC_INTERNAL_H

#include <cJSON.h>

#include "vbi/config.h"

#define DOC_MAX_SOURCES (VBI_MAX_VEHICLES + 8)
#define DOC_MAX_SETS 128
#define DOC_FILE_SIZE 512

typedef struct doc_source {
    char prefix[VBI_PATH_SIZE]; /* key path of the included subtree */
    char file[DOC_FILE_SIZE];
} doc_source;

struct vbi_doc {
    cJSON *root;
    char name[DOC_FILE_SIZE]; /* root file as shown in messages */
    char dir[DOC_FILE_SIZE];  /* directory relative includes resolve against */
    int n_sources;
    doc_source sources[DOC_MAX_SOURCES];
    int n_sets;
    char sets[DOC_MAX_SETS][VBI_PATH_SIZE];
    int sets_applied; /* --set options applied so far (includes too) */
};

/* The name of the built-in seed case in messages. */
#define DOC_SEED_NAME "(built-in seed case)"

/* The file (or "--set") a key path came from. */
const char *doc_source_of(const vbi_doc *doc, const char *path);

/* The directory relative file names in the value at `path` resolve
 * against: that of the file the key came from (the root's base directory,
 * an included file's directory, or "." for a --set value). */
void doc_dir_of(const vbi_doc *doc, const char *path, char *out, size_t size);

/* Reading context: the current key path for messages. */
typedef struct rd {
    const vbi_doc *doc;
    vbi_error *err;
    char path[VBI_PATH_SIZE];
    int no_files; /* check values only: do not read the files they name */
} rd;

size_t rd_push(rd *r, const char *key);
size_t rd_push_index(rd *r, int i);
void rd_pop(rd *r, size_t len);

/* "<source>: <path>: <message> (got <value>)"; `got` may be NULL. */
vbi_status rd_fail(rd *r, const cJSON *got, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* The value as messages show it: a number as written (shortest form that
 * reads back the same), a string quoted and cut at 40 characters, control
 * characters escaped (\n, \xHH), "an array of N", "an object", "nothing" for NULL. */
void rd_describe(const cJSON *v, char *buf, size_t size);

/* A finite number in the shortest of %.15g .. %.17g that reads back as the
 * same double: 0.1 as 0.1, not 0.10000000000000001 (messages, the JSON
 * writer, the apply step's messages). */
void io_number_text(double v, char *buf, size_t size);

/* Check that obj is an object whose keys are all in `allowed` (NULL-ended)
 * and none repeats; suggests the nearest known key. */
vbi_status rd_object(rd *r, const cJSON *obj, const char *const *allowed);

#define RD_REQUIRED 1
#define RD_OPTIONAL 0

/* Numbers: must be a JSON number, finite, and satisfy lo (<, <=) v (<, <=) hi
 * as flagged; `expect` is the phrase in the message ("a positive number in
 * N m^2"). Absent optional keys leave *out untouched and set *present = 0. */
#define RD_GT 1  /* v > lo (else v >= lo) */
#define RD_LT 2  /* v < hi (else v <= hi) */
vbi_status rd_number(rd *r, const cJSON *obj, const char *key, int required, double lo,
                     double hi, int flags, const char *expect, double *out, int *present);
/* Validate an item already in hand (array element) at the current path. */
vbi_status rd_number_item(rd *r, const cJSON *item, double lo, double hi, int flags,
                          const char *expect, double *out);
vbi_status rd_integer(rd *r, const cJSON *obj, const char *key, int required, long lo, long hi,
                      const char *expect, long *out, int *present);
vbi_status rd_bool(rd *r, const cJSON *obj, const char *key, int required, int *out,
                   int *present);
vbi_status rd_string(rd *r, const cJSON *obj, const char *key, int required, char *out,
                     size_t size, int *present);

/* strtod for decimal numbers only: optional spaces, then [+-] digits
 * [. digits] [(e|E) [+-] digits]; hexadecimal, inf and nan are not numbers
 * (*end = s, or the end of a leading "0" before an "x"). */
double io_decimal(const char *s, const char **end);

/* Read a whole file (bounded by VBI_MAX_CONFIG_BYTES). `shown` names it in
 * messages. */
vbi_status io_read_file(const char *path, const char *shown, char **text, size_t *len,
                        vbi_error *err);

/* Road profile CSV ("x_m,elevation_m"): arrays owned by the caller. */
vbi_status io_read_profile_csv(const char *path, const char *shown, double **x, double **z,
                               size_t *n, vbi_error *err);
/* The same from the file's text (NUL-terminated; modified in place). */
vbi_status io_parse_profile_csv(char *text, const char *shown, double **x, double **z,
                                size_t *n, vbi_error *err);

/* Join dir and a relative path (absolute paths kept as they are). */
void io_join_path(const char *dir, const char *rel, char *out, size_t size);

#endif
