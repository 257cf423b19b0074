/* Vehicle templates: the directories that hold them and the lookup of a
 * bare template name ("truck_three_axle"). */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "vbi/config.h"

/* PREFIX/share/vbi, compiled in by the Makefile. */
#ifndef VBI_DATADIR
#define VBI_DATADIR "/usr/local/share/vbi"
#endif

static int is_dir(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISDIR(sb.st_mode);
}

static int is_file(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* Add `dir` unless it is missing or already listed (the same directory by
 * another name included). */
static void add_dir(char (*dirs)[VBI_TEMPLATE_DIR_SIZE], int max, int *n, const char *dir)
{
    char real[PATH_MAX];
    if (!is_dir(dir) || !realpath(dir, real) || strlen(real) >= VBI_TEMPLATE_DIR_SIZE)
        return;
    for (int i = 0; i < *n && i < max; i++)
        if (!strcmp(dirs[i], real))
            return;
    if (dirs && *n < max)
        snprintf(dirs[*n], VBI_TEMPLATE_DIR_SIZE, "%s", real);
    (*n)++;
}

int vbi_template_dirs(char (*dirs)[VBI_TEMPLATE_DIR_SIZE], int max)
{
    int n = 0;
    char buf[PATH_MAX + 64];
    /* First relative to the running program: an install under another
     * PREFIX (bin/../share/vbi) and the build tree (build/vbi -> configs/),
     * so that a program finds its own templates before those of another
     * install (a build-tree vbi sees the source tree's edits); then the
     * compiled-in PREFIX/share/vbi. */
    char exe[PATH_MAX];
    const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len > 0) {
        exe[len] = '\0';
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = '\0';
            snprintf(buf, sizeof buf, "%s/../share/vbi/vehicles", exe);
            add_dir(dirs, max, &n, buf);
            snprintf(buf, sizeof buf, "%s/../configs/vehicles", exe);
            add_dir(dirs, max, &n, buf);
#if defined(VBI_SRCDIR) && defined(VBI_BUILDDIR)
            /* the program in its build directory, wherever BUILD put it:
             * the source tree's templates */
            char real[PATH_MAX], built[PATH_MAX];
            if (realpath(exe, real) && realpath(VBI_BUILDDIR, built) && !strcmp(real, built))
                add_dir(dirs, max, &n, VBI_SRCDIR "/configs/vehicles");
#endif
        }
    }
    add_dir(dirs, max, &n, VBI_DATADIR "/vehicles");
    return n;
}

int vbi_template_name_is_bare(const char *name)
{
    return name[0] && !strchr(name, '/') && strcmp(name, ".") != 0 && strcmp(name, "..") != 0;
}

vbi_status vbi_template_find(const char *name, char *path, size_t size)
{
    if (!vbi_template_name_is_bare(name))
        return VBI_ECONFIG;
    char dirs[8][VBI_TEMPLATE_DIR_SIZE];
    int n = vbi_template_dirs(dirs, 8);
    if (n > 8)
        n = 8;
    const size_t L = strlen(name);
    const int has_ext = L > 5 && !strcmp(name + L - 5, ".json");
    for (int i = 0; i < n; i++) {
        if ((size_t)snprintf(path, size, "%s/%s%s", dirs[i], name, has_ext ? "" : ".json") >=
            size)
            continue;
        if (is_file(path))
            return VBI_OK;
    }
    return VBI_ECONFIG;
}
