/* Internal to src/io: the value ranges of the configuration's numeric keys,
 * defined once (src/io/apply.c) for the reader (src/io/config.c) and for the
 * study's apply step, which sets the same keys on a validated case, so that
 * the two accept the same values with the same messages. */
#ifndef VBI_IO_SCHEMA_H
#define VBI_IO_SCHEMA_H

#include "vbi/case.h"
#include "vbi/study.h"

typedef struct io_field {
    int integer;        /* an integer (rd_integer) rather than any number      */
    double lo, hi;
    int flags;          /* RD_GT, RD_LT (src/io/doc_internal.h)                 */
    const char *expect; /* "must be <expect>"                                   */
} io_field;

typedef enum io_field_id {
    F_SPAN, F_ELEMENTS, F_EI, F_E, F_I, F_MASS_PER_LENGTH, F_DAMPING_RATIO,
    F_K_VERTICAL, F_K_ROTATION, F_SECTION_I, F_Z_TOP, F_Z_BOTTOM, F_SEG_FROM,
    F_SEG_FACTOR, F_BODY_MASS, F_PITCH, F_BODY_X, F_AXLE_X, F_AXLE_LOAD,
    F_AXLE_MASS, F_TYRE_K, F_TYRE_C, F_SPRING_K, F_DAMPER_C, F_LINK_X,
    F_AXLE_LOAD_KN, F_START, F_SPEED, F_SPEED_KMH, F_GD_N0, F_WAVINESS, F_BAND,
    F_SEED, F_MOVING_AVERAGE, F_SPACING, F_APPROACH, F_FEAT_X, F_FEAT_HEIGHT,
    F_FEAT_LENGTH, F_DT, F_FREE_VIBRATION, F_DAF_POINT, F_POINT, F_DETAIL,
    F_GAMMA_MF, F_JOINT, F_ACCELERATION, F_BODY_HEIGHT, F_PROFILE_X, F_PROFILE_SPEED_KMH,
    F_COUNT
} io_field_id;

extern const io_field io_fields[F_COUNT];

/* Whether the apply step (vbi_case_apply) can set `path` on case c: VBI_OK,
 * or VBI_ECONFIG with "<what is wrong>" (no file, no path) in err. */
vbi_status io_apply_path_check(const vbi_case *c, const char *path, vbi_error *err);

#endif
