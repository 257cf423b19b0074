/* vbi — status codes and the caller-owned error record.
 *
 * Every fallible library function returns a vbi_status and, when the caller
 * passes a non-NULL vbi_error, writes one line (no newline) describing what
 * went wrong into it. There is no global error state; the library never
 * prints, exits or aborts on user input.
 */
#ifndef VBI_ERROR_H
#define VBI_ERROR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vbi_status {
    VBI_OK = 0,
    VBI_EINVAL,      /* an argument out of its documented range               */
    VBI_ECONFIG,     /* bad input: configuration value, input file, usage     */
    VBI_ENOMEM,      /* allocation failed or a size would overflow            */
    VBI_ENOTPOSDEF,  /* a matrix that must be positive definite is not        */
    VBI_EDIVERGED,   /* the time integration produced a non-finite state      */
    VBI_ECONTACT,    /* the contact active set did not settle within a step   */
    VBI_ELAPACK,     /* LAPACK reported an argument error (a bug of ours)     */
    VBI_EIO,         /* writing an output file failed                         */
    VBI_INTERRUPTED  /* the caller's stop flag was raised: a run of many cases
                        stopped at a case boundary (vbi/study.h), not a failure */
} vbi_status;

#define VBI_ERROR_MSG_SIZE 512

typedef struct vbi_error {
    vbi_status code;
    char msg[VBI_ERROR_MSG_SIZE];
} vbi_error;

/* Record `code` and a printf-style message in `err` (which may be NULL) and
 * return `code`, so that a failing path reads `return vbi_error_set(...)`. */
vbi_status vbi_error_set(vbi_error *err, vbi_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Prepend printf-style text to err->msg (truncating what no longer fits);
 * keeps err->code. NULL allowed. */
void vbi_error_prefix(vbi_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Copy the first n bytes of s (up to a NUL byte when n is VBI_TEXT_NUL) into
 * out, of `size` bytes and always terminated, so that the text stays on one
 * line of a message: control characters (bytes below 0x20, NUL included
 * when n counts it, and 0x7f) become the C escapes \n, \r, \t or \xHH; every
 * other byte is copied. An escape that does not fit whole is dropped, never
 * cut. Returns the length of out. vbi_error_set and vbi_error_prefix pass
 * every message through it, so that no message spans two lines. */
#define VBI_TEXT_NUL ((size_t)-1)
size_t vbi_escape_text(const char *s, size_t n, char *out, size_t size);

/* Clear `err` to VBI_OK with an empty message (NULL allowed). */
void vbi_error_clear(vbi_error *err);

/* A short constant name for a status ("ENOMEM"), never NULL. */
const char *vbi_status_name(vbi_status code);

/* Whether a status means the user's input was at fault (exit status 2). */
int vbi_status_is_input_error(vbi_status code);

/* Library version string, "MAJOR.MINOR.PATCH", with " (commit ID)" when built
 * from a git checkout (ID from git describe --always --dirty). */
const char *vbi_version(void);

#ifdef __cplusplus
}
#endif

#endif
