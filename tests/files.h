/* Reading the files a test's commands wrote: a whole file, strictly (for
 * comparisons: too large is an error, not a cut), and the complete rows of a
 * job log. Shared by test_study, test_interrupt and test_mpi. static inline:
 * a test that uses only some of them is not warned about the others. */
#ifndef VBI_TEST_FILES_H
#define VBI_TEST_FILES_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The file at `path` into buf (NUL-terminated); its length, or -1 when it
 * cannot be read or does not fit. */
static inline long slurp(const char *path, char *buf, size_t size)
{
    buf[0] = '\0';
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    const size_t n = fread(buf, 1, size - 1, f);
    const int more = fgetc(f) != EOF;
    fclose(f);
    buf[n] = '\0';
    return more ? -1 : (long)n;
}

/* The file at `path` in a new string (the caller frees it), or NULL when it
 * cannot be read or exceeds 1 MiB. */
static inline char *slurp_dup(const char *path)
{
    static char big[1 << 20];
    return slurp(path, big, sizeof big) < 0 ? NULL : strdup(big);
}

/* Complete rows of a job log: lines that start with a job index and end in
 * a newline (not the "# vbi" line, the header or a torn last line). */
static inline long log_rows(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    long n = 0;
    char line[8192];
    while (fgets(line, sizeof line, f)) {
        const size_t len = strlen(line);
        n += line[0] >= '0' && line[0] <= '9' && len > 0 && line[len - 1] == '\n';
    }
    fclose(f);
    return n;
}

#endif
