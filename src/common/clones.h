/* VBI_CLONES marks a function for an AVX2 clone beside its default code
 * (GCC's target_clones on x86-64: the dispatcher picks one when the program
 * loads, by the CPU). Its users keep each lane's IEEE products and sums in
 * one order and nothing is fused (-ffp-contract=off; the avx2 target enables
 * no FMA), so both clones give the same bits.
 *
 * Not under Clang: Clang 14 names the dispatcher of an external function
 * "NAME.ifunc" and leaves calls to NAME from other files undefined at link
 * time (the fuzz build), so Clang's build keeps the default code, the same
 * bits. -DVBI_NO_CLONES keeps it too: `make test-noclones` runs the default
 * code on an AVX2 machine and compares the outputs. */
#ifndef VBI_COMMON_CLONES_H
#define VBI_COMMON_CLONES_H

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(VBI_NO_CLONES)
#define VBI_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define VBI_CLONES
#endif

#endif
