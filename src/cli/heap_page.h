/* The command's heap in one transparent huge page for a simulation's set-up
 * (vbi run; bench/bench_setup.c times the set-up with it, inside its
 * clocks). The library never changes process-wide settings; this is the
 * command's, like cli_keep_freed_memory (cli/memory.h), which must come
 * first: with glibc's default thresholds the blocks below would be mapped
 * or trimmed and this falls back at once.
 *
 * Why: the seed case's set-up touches about 750 kB of fresh heap (the
 * eigensolver's matrices and workspace, the road's two arrays, FFTW's
 * planner, plan and twiddles), and every 4 kB page of it costs a
 * first-touch page fault: about 175 faults, 2-3.6 us each on the reference
 * machine (a virtual machine), i.e. 0.4-0.6 ms of a 3 ms set-up. One 2 MiB
 * transparent huge page costs one fault that zeroes 2 MiB, 0.25-0.4 ms
 * there (issue 17, bench/results/issue17_setup.txt). The kernel backs an
 * anonymous range by a huge page only where a whole aligned 2 MiB lies in
 * one mapping advised MADV_HUGEPAGE (its "madvise" mode, Debian's default;
 * Documentation/admin-guide/mm/transhuge.rst) and only if the first touch is
 * a write (a read maps the shared zero page, and the write after it splits
 * that into small pages).
 *
 * How: glibc's main heap grows by brk and hands out its top chunk from the
 * bottom up. So the heap is grown past the next 2 MiB boundary by one block
 * freed at once (glibc keeps it at the top, cli_keep_freed_memory), a
 * filler block is taken from the old top up to the boundary (never touched
 * beyond its header, so it costs address space only), the aligned 2 MiB is
 * advised and written once: every later allocation starts in the huge page.
 * When the heap is not as expected (not glibc's brk heap: sanitizers,
 * valgrind; a free block elsewhere served the request) or madvise refuses,
 * it stops there and the heap works as before, on small pages. Whether the
 * kernel then gives a huge page is not checked: madvise succeeds with THP
 * disabled too, and without a huge page to give (or with THP off) the
 * write faults in small pages as before, so nothing is lost but the
 * saving. With defrag in "madvise" mode (Debian's default) the kernel may
 * compact memory for that first write: one such fault took 3.7 ms here
 * once, after a long idle, against 0.25-0.42 ms usually
 * (bench/results/issue17_setup.txt). Results do not depend on it: every array keeps at
 * least malloc's 16-byte alignment, and no computation of vbi, OpenBLAS or
 * FFTW (FFTW_NO_SIMD) here depends on more (tests/test_heap_page.c runs the
 * seed case on both heaps and compares every history bit for bit).
 *
 * The includer defines _DEFAULT_SOURCE (or _GNU_SOURCE) before its first
 * #include, for sbrk and MADV_HUGEPAGE. */
#ifndef VBI_CLI_HEAP_PAGE_H
#define VBI_CLI_HEAP_PAGE_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#if defined(__linux__) && defined(__GLIBC__) && defined(__x86_64__)
#include <sys/mman.h>
#include <unistd.h>
#if !defined(MADV_HUGEPAGE)
#error "cli/heap_page.h: define _DEFAULT_SOURCE before the first #include (sbrk, madvise)"
#endif
#define CLI_HEAP_PAGE 1
/* the filler below the huge page, allocated for the process's lifetime */
static void *cli_heap_page_filler;
#endif

/* The start of the huge-page range the next allocations come from, NULL if
 * it fell back to the heap as it was. Once per process, at the start of a
 * command that simulates (a later call prepares another range or falls
 * back, harmlessly). */
static inline void *cli_heap_huge_page(void)
{
#ifdef CLI_HEAP_PAGE
    const uintptr_t H = (uintptr_t)2 << 20; /* x86-64's PMD-level page */
    void *const b0 = sbrk(0);
    if (b0 == (void *)-1)
        return NULL;
    const uintptr_t brk0 = (uintptr_t)b0, target = (brk0 + H - 1) & ~(H - 1);
    /* from the top chunk (below brk0) to past target + H: the heap grows by
     * brk and, freed, the block is the top chunk again */
    const size_t big = (size_t)(target + 2 * H - brk0);
    char *const p = malloc(big);
    if (!p)
        return NULL;
    const uintptr_t at = (uintptr_t)p;
    /* the block's end (where glibc wrote the next chunk's header) beyond the
     * range, or the range's page table would already hold a small page */
    const int spans = at < target && at + big >= target + H + 4096;
    free(p);
    void *const b1 = sbrk(0);
    if (!spans || b1 == (void *)-1 || (uintptr_t)b1 < target + H)
        return NULL;
    if (target - at >= 64) {
        /* chunk sizes are multiples of 16 and carry an 8-byte size word: this
         * request makes the filler's chunk end where the next one's header
         * leaves its data at target */
        void *const f = malloc(target - at - 8);
        if (f != p) { /* a free block elsewhere served it: not the top */
            free(f);
            return NULL;
        }
        cli_heap_page_filler = f;
    }
    if (madvise((void *)target, H, MADV_HUGEPAGE) != 0)
        return NULL;
    /* the first touch, a write (free top-chunk memory: nothing reads it) */
    *(volatile char *)target = 0;
    return (void *)target;
#else
    return NULL;
#endif
}

#endif
