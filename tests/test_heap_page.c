/* cli_heap_huge_page (src/cli/heap_page.h, issue 17): the command's heap
 * moved into one advised 2 MiB range before a simulation's set-up. Checked:
 * the next block starts at the range and the heap works there (fresh blocks
 * zeroed by calloc, realloc keeps contents); it falls back, returning NULL
 * and leaving the heap usable, when glibc would trim the block it grows the
 * heap with; and the seed case run in the moved heap gives every history
 * value bit for bit as a run on the heap as it was (a forked process). */
#define _DEFAULT_SOURCE /* cli/heap_page.h: sbrk, madvise */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/heap_page.h"
#include "cli/memory.h"
#include "harness.h"
#include "vbi/config.h"
#include "vbi/solve.h"

/* The seed case without its free vibration (a shorter run), histories on. */
static int run_seed(vbi_results *r)
{
    vbi_doc *doc = NULL;
    vbi_case c;
    vbi_error err;
    int ok = vbi_doc_load(NULL, &doc, &err) == VBI_OK &&
             vbi_doc_set(doc, "analysis.free_vibration=0", &err) == VBI_OK &&
             vbi_doc_to_case(doc, &c, &err) == VBI_OK;
    if (ok) {
        c.analysis.histories = 1;
        ok = vbi_run(&c, NULL, NULL, r, &err) == VBI_OK;
        vbi_case_free(&c);
    }
    vbi_doc_destroy(doc);
    if (!ok)
        fprintf(stderr, "test_heap_page: %s\n", err.msg);
    return ok;
}

/* All n bytes through the pipe end fd, written or read; 0 on success. */
static int pipe_all(int fd, void *buf, size_t n, int writing)
{
    char *p = buf;
    while (n > 0) {
        const ssize_t w = writing ? write(fd, p, n) : read(fd, p, n);
        if (w <= 0)
            return -1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

/* Run first (from the fork: the heap as it was) and compare with a run in
 * the moved heap, every history value and the headline maxima bit for bit. */
static void test_same_bits_in_huge_page(void)
{
    int fd[2];
    CHECK_INT(pipe(fd), 0);
    fflush(NULL);
    const pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid == 0) { /* the heap as it was */
        close(fd[0]);
        vbi_results r;
        if (!run_seed(&r))
            _exit(1);
        long n = r.history.n_rows * r.history.n_cols;
        double head[3] = {r.daf.deflection_max, r.daf.moment_max, r.acceleration_max};
        const int bad = pipe_all(fd[1], &n, sizeof n, 1) || pipe_all(fd[1], head, sizeof head, 1) ||
                        pipe_all(fd[1], r.history.data, (size_t)n * sizeof(double), 1);
        _exit(bad ? 1 : 0);
    }
    close(fd[1]);
    void *const region = cli_heap_huge_page();
    fprintf(stderr, "test_heap_page: huge-page range %s\n", region ? "prepared" : "not prepared");
#if defined(CLI_HEAP_PAGE) && !defined(__SANITIZE_ADDRESS__)
    /* glibc's brk heap, fresh, and a kernel with transparent huge pages:
     * nothing to fall back for, so the comparison below is between heaps */
    if (access("/sys/kernel/mm/transparent_hugepage/enabled", F_OK) == 0)
        CHECK(region != NULL);
#endif
    vbi_results r;
    CHECK(run_seed(&r));
    long n = -1;
    double head[3] = {0, 0, 0};
    CHECK_INT(pipe_all(fd[0], &n, sizeof n, 0), 0);
    CHECK_INT(pipe_all(fd[0], head, sizeof head, 0), 0);
    CHECK_INT(n, r.history.n_rows * r.history.n_cols);
    CHECK(n > 1000);
    if (n == r.history.n_rows * r.history.n_cols && n > 0) {
        double *other = malloc((size_t)n * sizeof *other);
        CHECK(other != NULL);
        if (other) {
            CHECK_INT(pipe_all(fd[0], other, (size_t)n * sizeof *other, 0), 0);
            CHECK(memcmp(other, r.history.data, (size_t)n * sizeof *other) == 0);
            free(other);
        }
    }
    CHECK(memcmp(&head[0], &r.daf.deflection_max, sizeof(double)) == 0);
    CHECK(memcmp(&head[1], &r.daf.moment_max, sizeof(double)) == 0);
    CHECK(memcmp(&head[2], &r.acceleration_max, sizeof(double)) == 0);
    vbi_results_free(&r);
    close(fd[0]);
    int status = -1;
    CHECK(waitpid(pid, &status, 0) == pid);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

/* Where it is prepared, the next large block starts at the range, and the
 * heap keeps working in it (in a forked process: a heap as fresh as the
 * command's). */
static void next_block_in_range(void)
{
    char *const region = cli_heap_huge_page();
    if (!region) { /* not glibc's brk heap here (sanitizers), or refused */
        fprintf(stderr, "test_heap_page: no range here, fell back\n");
        void *p = malloc(1 << 20);
        CHECK(p != NULL);
        free(p);
        return;
    }
    CHECK((uintptr_t)region % ((uintptr_t)2 << 20) == 0);
    /* larger than any block this process has freed: from the top chunk */
    unsigned char *p = calloc(1, 3u << 19);
    CHECK((void *)p == (void *)region);
    if (!p)
        return;
    size_t nonzero = 0;
    for (size_t i = 0; i < (3u << 19); i++)
        nonzero += p[i] != 0;
    CHECK(nonzero == 0);
    for (size_t i = 0; i < (3u << 19); i++)
        p[i] = (unsigned char)(i * 7);
    unsigned char *q = realloc(p, 5u << 19);
    CHECK(q != NULL);
    if (q) {
        size_t wrong = 0;
        for (size_t i = 0; i < (3u << 19); i++)
            wrong += q[i] != (unsigned char)(i * 7);
        CHECK(wrong == 0);
        free(q);
    } else {
        free(p);
    }
}

static void test_next_block_in_range(void)
{
    fflush(NULL);
    const pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid == 0) {
        next_block_in_range();
        _exit(harness_failed_checks ? 1 : 0);
    }
    int status = -1;
    CHECK(waitpid(pid, &status, 0) == pid);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

/* With glibc's default trim threshold the block that grows the heap is
 * given back when freed: no range, NULL, and the heap as usable as before. */
static void test_falls_back(void)
{
#ifdef __GLIBC__
    mallopt(M_TRIM_THRESHOLD, 128 * 1024);
    CHECK(cli_heap_huge_page() == NULL);
    cli_keep_freed_memory();
#endif
    double *v = calloc(100000, sizeof *v);
    CHECK(v != NULL);
    if (v) {
        CHECK(v[0] == 0 && v[99999] == 0);
        free(v);
    }
}

int main(void)
{
    cli_keep_freed_memory(); /* as the command's main() does first */
    vbi_blas_single_thread();
    RUN(test_next_block_in_range);    /* a fork of the fresh heap */
    RUN(test_same_bits_in_huge_page); /* the fresh heap itself */
    RUN(test_falls_back);
    return harness_finish();
}
