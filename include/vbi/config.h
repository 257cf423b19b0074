/* vbi — JSON configuration documents (SPEC §4).
 *
 * A vbi_doc is a loaded configuration: the JSON tree with `bridge`,
 * `vehicle`, `vehicles[i]` and `road` includes resolved, plus a record of
 * where each part came from so that every message names the right file.
 * It is edited by path (--set, studies) and turned into a validated vbi_case.
 * src/io/ is the only place that sees cJSON; no cJSON type leaves it.
 *
 * Messages: one line, "<file>: <key path>: <what is wrong> (got <value>)",
 * e.g. "case.json: bridge.EI: must be a positive number in N m^2 (got -5)".
 * Status VBI_ECONFIG for every input problem (syntax, type, range, unknown or
 * duplicate key, unreadable file), VBI_ENOMEM otherwise.
 */
#ifndef VBI_CONFIG_H
#define VBI_CONFIG_H

#include <stddef.h>
#include <stdint.h>

#include "vbi/error.h"
#include "vbi/output.h"
#include "vbi/solve.h"
#include "vbi/study.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VBI_MAX_CONFIG_BYTES (64u << 20) /* refuse bigger input files */

typedef struct vbi_doc vbi_doc;

/* Load and parse `path` (NULL: the built-in seed case of SPEC §6). */
vbi_status vbi_doc_load(const char *path, vbi_doc **out, vbi_error *err);
/* Parse JSON text held in memory; `name` labels messages. */
vbi_status vbi_doc_parse(const char *text, const char *name, const char *base_dir,
                         vbi_doc **out, vbi_error *err);
vbi_status vbi_doc_clone(const vbi_doc *doc, vbi_doc **out, vbi_error *err);
void vbi_doc_destroy(vbi_doc *doc);

/* The file name used in messages for the document's root. */
const char *vbi_doc_name(const vbi_doc *doc);

/* Override one value: "PATH=VALUE" (PATH dot-separated, array indices as
 * numbers; VALUE read as JSON when it parses — number, true, false, null,
 * array, object — and as a string otherwise). Missing object keys are
 * created (and then validated like any other); an array index may be an
 * existing element or one past the end. Messages name "--set". */
vbi_status vbi_doc_set(vbi_doc *doc, const char *assignment, vbi_error *err);
vbi_status vbi_doc_set_number(vbi_doc *doc, const char *path, double value, vbi_error *err);
vbi_status vbi_doc_set_string(vbi_doc *doc, const char *path, const char *value,
                              vbi_error *err);
/* Read a value by path: number (VBI_OK, *is_string = 0) or string. */
vbi_status vbi_doc_get(const vbi_doc *doc, const char *path, double *number, char *string,
                       size_t string_size, int *is_string, vbi_error *err);

/* The Levenshtein distance of two words (insertions, deletions and
 * substitutions of one byte each), for the "did you mean" of unknown keys,
 * values and command-line words; 99 for a word over 63 bytes. */
int vbi_edit_distance(const char *a, const char *b);

/* The keys the configuration readers accept, as full key paths with "[]"
 * for every element of an array and "*" for any study-grid path
 * ("bridge.spans", "vehicle.axles[].suspension.k", "study.grid.*.from"); the
 * elements of "vehicles" take the keys of "vehicle". Writes up to `max`
 * paths (paths may be NULL to count) and returns how many there are. This is
 * the list docs/config.md documents (checked by the tests). */
int vbi_config_key_paths(char (*paths)[VBI_PATH_SIZE], int max);

/* Vehicle templates. A vehicle (`vehicle`, `vehicles[i]`, or --set
 * vehicle=NAME) given as a bare name -- no '/', ".json" optional -- that
 * is no file beside the configuration is looked up among the templates:
 * relative to the running program in ../share/vbi/vehicles (an install
 * moved or made under another PREFIX) and ../configs/vehicles, for a
 * program in the build directory it was built in (VBI_BUILDDIR) the source
 * tree's configs/vehicles, and last PREFIX/share/vbi/vehicles (compiled in
 * as VBI_DATADIR): a program's own templates come before another
 * install's. */
#define VBI_TEMPLATE_DIR_SIZE 512
/* The template directories that exist, in search order, as absolute paths;
 * writes up to `max` (dirs may be NULL to count) and returns how many. */
int vbi_template_dirs(char (*dirs)[VBI_TEMPLATE_DIR_SIZE], int max);
/* Whether `name` could name a template (non-empty, no '/'). */
int vbi_template_name_is_bare(const char *name);
/* The path of template `name` (VBI_OK), or VBI_ECONFIG when there is none. */
vbi_status vbi_template_find(const char *name, char *path, size_t size);

/* Validate the whole document and fill `c` (which the caller frees with
 * vbi_case_free). Unknown keys get the nearest known key suggested. */
vbi_status vbi_doc_to_case(const vbi_doc *doc, vbi_case *c, vbi_error *err);

/* The same without validating the "study" and "sobol" blocks again: for
 * the many variants of a study, whose blocks were validated once. */
vbi_status vbi_doc_case_only(const vbi_doc *doc, vbi_case *c, vbi_error *err);

/* VBI_ECONFIG also when the block is absent ("study: no \"study\" block"). */
vbi_status vbi_doc_study(const vbi_doc *doc, vbi_study_params *s, vbi_error *err);
vbi_status vbi_doc_sobol(const vbi_doc *doc, vbi_sobol_params *s, vbi_error *err);

/* The case source of a study on `doc` (vbi/study.h): *base is the whole
 * document validated once (the caller frees it with vbi_case_free; it must
 * outlive the source and not change while it is used), and each job's case
 * is a copy of *base with the job's values applied by vbi_case_apply: the
 * document is not read again. A job with a value vbi_case_apply has no
 * setter for (a vehicle template by name, a road file, a name) is built
 * from the document instead, as --set builds it. `doc` must outlive the
 * source too: it names the files of keys in messages. Safe to use from
 * several threads at once (nothing shared is written; the document route
 * holds a lock). */
vbi_status vbi_doc_case_source(const vbi_doc *doc, vbi_case *base, vbi_case_source *src,
                               vbi_error *err);

/* The case source of a study on a validated case alone (no document):
 * each job's case is a copy of *base (which must outlive the source and not
 * change while it is used) with the job's values applied (vbi_case_apply;
 * messages name "the case" for keys not set). Re-entrant. */
void vbi_case_source_on_case(const vbi_case *base, vbi_case_source *src);

/* The case of one job of a study on `doc` (as the case source builds it):
 * c is filled (the caller frees it with vbi_case_free). */
vbi_status vbi_doc_job_case(const vbi_doc *doc, const vbi_job *job, vbi_case *c,
                            vbi_error *err);

/* Apply values by key path, as --set would set them in the document, to a
 * validated case c (one vbi_doc_to_case filled, or one built by hand: see
 * vbi_case_given in vbi/case.h): each value is checked against the range the
 * reader checks that key against, then what the reader derives from the
 * keys is derived again -- a vehicle's speed from speed or speed_kmh (one
 * replaces the other), the analysis speed for the vehicles without their
 * own, EI from E and I (E or I replaces EI, EI replaces both), Gd(n0) from
 * road.class or road.Gd_n0 (and the draw within the class), the vehicles'
 * start from road.approach_length, the DAF point from the first span, and
 * the road file's slack -- and the checks that involve several keys made
 * again (the DAF point and output points on the bridge, segments within one
 * span and not overlapping, the band increasing). The keys are the numeric
 * and enumerated ones of vbi help config: bridge.spans.N, EI, E, I and
 * mass_per_length (or .N), damping.ratio(.N), damping.modes.N,
 * supports.N(.type, .k_vertical, .k_rotation), section.*, segments.N.*;
 * vehicle.* / vehicles.N.*: bodies.N.{mass, pitch_inertia, x},
 * axles.N.{x, mass, load, tyre_k, tyre_c, suspension.k, suspension.c},
 * links.N.{x, k, c}, axle_load_kN, start, speed, speed_kmh, direction;
 * road.{class, Gd_n0, waviness, band.N, seed, moving_average, spacing,
 * approach_length, features.N.{x, height, length}}; analysis.{speed_kmh,
 * speed, dt, solver, modes, contact, free_vibration, daf_point};
 * output.points.N; fatigue.{detail_category, gamma_Mf};
 * codes.joint_distance -- existing array elements only. Messages are the
 * reader's: "--set: PATH: must be ... (got V)" for a value, and for a check
 * of several keys the file of the key named (doc, which may be NULL: "the
 * case"), or "--set" when the values set it. VBI_ECONFIG; c is then
 * partly changed. Re-entrant: c is the only thing written. */
vbi_status vbi_case_apply(vbi_case *c, const vbi_job_value *values, int n_values,
                          const vbi_doc *doc, vbi_error *err);

/* A 64-bit fingerprint of the document's content (and of `extra`, e.g. the
 * options of a command), so that a resumed study can check it continues the
 * same study. 0 on allocation failure. */
uint64_t vbi_doc_fingerprint(const vbi_doc *doc, const char *extra);

/* The effective configuration -- the document after its includes and every
 * --set -- as the JSON value `key` of w (NULL inside arrays), for the
 * "input" member of every result. A road profile file is written as
 * {"path": P, "fnv1a64": "16 hex digits"}: the path it is read from and the
 * FNV-1a 64 hash of its bytes ("unreadable" if it cannot be read), not its
 * contents. */
void vbi_doc_write_input(const vbi_doc *doc, vbi_jw *w, const char *key);
/* "input" (as above; nothing for doc NULL) and "version" (vbi_version) as
 * members of the JSON object open in w: what every result document carries
 * about its making. */
void vbi_doc_write_provenance(const vbi_doc *doc, vbi_jw *w);

/* The FNV-1a 64 hash of the bytes of a file (as "input" shows a road file):
 * VBI_OK, or VBI_ECONFIG when it cannot be read. */
vbi_status vbi_file_fingerprint(const char *path, uint64_t *hash, vbi_error *err);

/* Prefix an input-error message that starts with a key path ("bridge.EI:
 * ...", as the model constructors write them) with the name of the file that
 * key came from, or "--set" when it was overridden. Idempotent. */
void vbi_doc_qualify_error(const vbi_doc *doc, vbi_error *err);

#ifdef __cplusplus
}
#endif

#endif
