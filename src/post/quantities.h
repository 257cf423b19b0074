/* Internal to src/post: the one registry of output quantities.
 *
 * The run document is one walk (vbi_results_visit in quantities.c): it is
 * the JSON of `vbi run --json`, and its dotted paths with their units are
 * the result names (vbi_results_value, vbi_results_name_known,
 * vbi_results_names, vbi_results_unit_suffix), and with them the study and
 * Sobol output names and the CSV column names. post_scalars adds the names
 * that are no path (aggregates over the axles). Per-point history columns
 * (name, unit, how computed from a site's responses) drive the histories.csv
 * layout and its column count. A new quantity is one entry. */
#ifndef VBI_POST_QUANTITIES_H
#define VBI_POST_QUANTITIES_H

#include "vbi/beam.h"
#include "vbi/results.h"

typedef struct post_scalar {
    const char *name;     /* as studies request it: "contact.force_max"     */
    const char *unit;     /* CSV column suffix: "_m", "_Nm", "" ...         */
    double (*get)(const vbi_results *r);
} post_scalar;

extern const post_scalar post_scalars[];
extern const int post_n_scalars;

typedef struct post_point_column {
    const char *name;     /* "deflection_m": column "daf_deflection_m", "deflection_m@x=12.5" */
    double (*get)(const vbi_section *dynamic, const vbi_section *stat, double acceleration);
    int fields;           /* VBI_SECTION_* bits get reads */
} post_point_column;

extern const post_point_column post_point_columns[];
extern const int post_n_point_columns;

#endif
