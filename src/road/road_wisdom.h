/* The table of FFTW wisdom for the road synthesis' transforms, generated at
 * build time by scripts/road-wisdom.c (build/gen/road_wisdom.c): for every
 * length n the synthesis can use up to the generator's N_MAX, FFTW's own
 * record of the plan its planner chooses for fftw_plan_dft_c2r_1d(n, ...,
 * FFTW_ESTIMATE | FFTW_NO_SIMD), out of place, arrays at alignment 0.
 * Entry i of length n is one line of FFTW's exported wisdom,
 *   (NAME ID #xL #xU #xT #xS0 #xS1 #xS2 #xS3)
 * with NAME = names[name], (L, U, T) = flags[flags], S = md5, all of them
 * after the one header line `header` (FFTW's version and the signature of
 * its configuration). Internal to src/road/ (fft.c) and its tests. */
#ifndef VBI_ROAD_WISDOM_H
#define VBI_ROAD_WISDOM_H

#include <stddef.h>

/* Most entries of one length (the generator refuses more; 24 are the most
 * FFTW 3.3.10 needs up to 2^18), and the text they make (header <= 255
 * characters, an entry <= 63 + 9 * 11 characters). */
#define ROAD_WISDOM_MAX_ENTRIES 40
#define ROAD_WISDOM_TEXT (256 + ROAD_WISDOM_MAX_ENTRIES * 168 + 4)

typedef struct {
    unsigned short name;
    unsigned char id, flags;
    unsigned md5[4];
} vbi_road_wisdom_entry;

typedef struct {
    size_t n;     /* transform length; 0 in the closing sentinel */
    size_t first; /* its first entry; the next length's first ends them */
} vbi_road_wisdom_length;

/* Whether n is an even 7-smooth number (2^a 3^b 5^c 7^d, a >= 1): the
 * lengths the synthesis uses, so the lengths the table holds. */
static inline int vbi_road_is_even_7smooth(size_t n)
{
    if (n == 0 || n % 2 != 0)
        return 0;
    static const size_t primes[] = {2, 3, 5, 7};
    for (int i = 0; i < 4; i++)
        while (n % primes[i] == 0)
            n /= primes[i];
    return n == 1;
}

/* vbi_road_wisdom_n_lengths lengths in increasing order, then a sentinel */
extern const vbi_road_wisdom_length vbi_road_wisdom_lengths[];
extern const size_t vbi_road_wisdom_n_lengths;
extern const vbi_road_wisdom_entry vbi_road_wisdom_entries[];
extern const char *const vbi_road_wisdom_names[];
extern const unsigned vbi_road_wisdom_flags[][3];
extern const char vbi_road_wisdom_header[];

/* Import the table's entries for length n into FFTW's planner: 1 done, 0 if
 * n is not in the table or FFTW refused the import (another FFTW build; no
 * import is tried again). The caller holds road_planner_lock. */
int vbi_road_wisdom_import(size_t n);

#endif
