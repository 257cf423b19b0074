/* Whether the BLAS that LAPACK's dpbtrs calls adds a dot product's terms
 * in index order from 0, ((0 + x0 y0) + x1 y1) + x2 y2: the premise of
 * bridge_fem.c's claim that its banded substitutions have dpbtrs's bits.
 * OpenBLAS's Haswell, Zen and Sandybridge kernels do; its Prescott kernel
 * adds length 3 as (x0 y0 + x2 y2) + x1 y1 (two interleaved partial sums).
 * Probed on 2000 random triples: an out-of-order kernel rounds differently
 * on about a third of them. For the tests that hold the fem step to
 * dpbtrs bitwise where the premise holds (test_fem_band, test_solver). */
#ifndef VBI_TEST_BLAS_ORDER_H
#define VBI_TEST_BLAS_ORDER_H

#include <cblas.h>
#include <string.h>

#include "common/rng.h"

static int blas_dot_in_order(void)
{
    vbi_rng r;
    vbi_rng_seed(&r, 9157);
    for (int t = 0; t < 2000; t++) {
        double x[3], y[3];
        for (int i = 0; i < 3; i++) {
            x[i] = vbi_rng_uniform(&r) - 0.5;
            y[i] = vbi_rng_uniform(&r) - 0.5;
        }
        double seq = 0;
        for (int i = 0; i < 3; i++)
            seq += x[i] * y[i];
        const double d = cblas_ddot(3, x, 1, y, 1);
        if (memcmp(&d, &seq, sizeof d) != 0)
            return 0;
    }
    return 1;
}

#endif
