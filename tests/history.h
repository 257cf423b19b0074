/* Reading a run's time histories (vbi_history) in tests: a column by its
 * name and a cell by row and column. Shared by test_solver and test_motion;
 * static inline, so a test that uses one is not warned about the other. */
#ifndef VBI_TEST_HISTORY_H
#define VBI_TEST_HISTORY_H

#include <stdio.h>
#include <string.h>

#include "vbi/results.h"

/* The index of the column `name`, or -1 (said on stderr) when there is none. */
static inline int column(const vbi_history *H, const char *name)
{
    for (int i = 0; i < H->n_cols; i++)
        if (!strcmp(H->names[i], name))
            return i;
    fprintf(stderr, "no history column \"%s\"\n", name);
    return -1;
}

static inline double cell(const vbi_history *H, long row, int col)
{
    return H->data[(size_t)row * H->n_cols + col];
}

#endif
