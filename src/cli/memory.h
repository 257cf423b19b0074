/* The command's one process-wide malloc setting, made first thing in main()
 * (vbi and vbi-mpi; bench/bench_setup.c does the same to time the set-up as
 * the command runs it). The library never changes process-wide settings.
 *
 * Why: glibc returns the top of the heap to the kernel as soon as more than
 * M_TRIM_THRESHOLD (128 kB by default) is free there (mallopt(3)). The set-up
 * frees the eigensolver's dense matrices and workspace (about 200 kB for the
 * seed case's 80 DOFs) just before the road needs its arrays; trimmed, those
 * pages come back fresh and each costs a first-touch page fault again (about
 * 3 us on the reference machine): 21 of the seed set-up's 310 faults. A
 * command is a short-lived process whose peak memory is what it needs
 * anyway, so it keeps freed memory for reuse (up to 64 MiB at the top).
 * Setting M_TRIM_THRESHOLD also freezes glibc's dynamic mmap threshold at
 * its 128 kB start (mallopt(3), NOTES), so every later block of 128 kB or
 * more (a scan's per-case arrays) would be a fresh mmap and fault in anew:
 * the mmap threshold is set too, to 32 MiB, which glibc's dynamic rule
 * would otherwise reach by itself (its cap on 64-bit). */
#ifndef VBI_CLI_MEMORY_H
#define VBI_CLI_MEMORY_H

#ifdef __GLIBC__
#include <malloc.h>
#endif

static inline void cli_keep_freed_memory(void)
{
#ifdef __GLIBC__
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
#endif
}

#endif
