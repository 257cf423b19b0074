/* Running a test's commands and reading the files they wrote: a command
 * with its output captured, a whole file, strictly (for comparisons: too
 * large is an error, not a cut), and the complete rows of a job log. Shared by test_study, test_interrupt and test_mpi. static inline:
 * a test that uses only some of them is not warned about the others. */
#ifndef VBI_TEST_FILES_H
#define VBI_TEST_FILES_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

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

/* Run the shell command line `line` with stdout and stderr in dir/stdout
 * and dir/stderr, read back into out and err; its exit status, or -1 when
 * it did not exit. *read_ok: both files were read whole. */
static inline int capture(const char *line, const char *dir, char *out, size_t out_size,
                          char *err, size_t err_size, int *read_ok)
{
    char cmd[8192], path[512];
    snprintf(cmd, sizeof cmd, "%s >%s/stdout 2>%s/stderr", line, dir, dir);
    const int st = system(cmd);
    snprintf(path, sizeof path, "%s/stdout", dir);
    *read_ok = slurp(path, out, out_size) >= 0;
    snprintf(path, sizeof path, "%s/stderr", dir);
    *read_ok &= slurp(path, err, err_size) >= 0;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

#endif
