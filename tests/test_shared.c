/* The shared library and its packaging: SONAME, the exported symbols (the
 * public API and nothing else), make install with the links and vbi.pc,
 * a program linked through `pkg-config --libs vbi` (shared) and through
 * `pkg-config --static --libs vbi` (static). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "shell.h"

static const char *build_dir(void)
{
    const char *b = getenv("VBI_BUILD");
    return b ? b : "build";
}

/* The captured stdout into buf (cut to its size). */
static void keep_out(char *buf, size_t size)
{
    size_t n = strlen(out_buf);
    if (n >= size)
        n = size - 1;
    memcpy(buf, out_buf, n);
    buf[n] = '\0';
}

/* Whether `word` is a whole line of `text`. */
static int has_line(const char *text, const char *word)
{
    const size_t n = strlen(word);
    for (const char *p = strstr(text, word); p; p = strstr(p + 1, word))
        if ((p == text || p[-1] == '\n') && (p[n] == '\n' || p[n] == '\0'))
            return 1;
    return 0;
}

static void test_soname(void)
{
    char line[512];
    snprintf(line, sizeof line, "readelf -d %s/libvbi.so.0", build_dir());
    CHECK_INT(sh(line), 0);
    CHECK_STR_CONTAINS(out_buf, "Library soname: [libvbi.so.0]");
    /* the links of the build tree, as the installed ones */
    snprintf(line, sizeof line, "readlink %s/libvbi.so %s/libvbi.so.0", build_dir(), build_dir());
    CHECK_INT(sh(line), 0);
    CHECK_STR_CONTAINS(out_buf, "libvbi.so.0\nlibvbi.so.0.1.0\n");
}

/* Every exported symbol is a vbi_ name that a public header mentions; the
 * internals (src/io readers, the counted allocator, solve_ helpers) are not
 * exported although libvbi.a defines them globally. */
static void test_exports(void)
{
    char line[1024];
    static char exported[1 << 16], in_archive[1 << 16];
    snprintf(line, sizeof line,
             "nm -D --defined-only %s/libvbi.so.0 | awk '{ sub(/@.*/, \"\", $3); print $3 }' | "
             "grep -v '^VBI_0$' | sort -u",
             build_dir());
    CHECK_INT(sh(line), 0);
    keep_out(exported, sizeof exported);
    snprintf(line, sizeof line, "nm -g --defined-only %s/libvbi.a | awk 'NF == 3 { print $3 }'",
             build_dir());
    CHECK_INT(sh(line), 0);
    keep_out(in_archive, sizeof in_archive);
    int n = 0, bad = 0;
    for (char *p = exported; *p;) {
        char *e = strchr(p, '\n');
        if (!e)
            break;
        *e = '\0';
        char grep[512];
        snprintf(grep, sizeof grep, "grep -qw '%.400s' include/vbi/*.h", p);
        if (strncmp(p, "vbi_", 4) != 0 || sh(grep) != 0) {
            fprintf(stderr, "exported but not public: %s\n", p);
            bad++;
        }
        *e = '\n';
        n++;
        p = e + 1;
    }
    CHECK_INT(bad, 0);
    CHECK(n > 100);
    const char *public_names[] = {"vbi_run", "vbi_doc_load", "vbi_doc_set", "vbi_scan",
                                  "vbi_scan_output_names", "vbi_version", "vbi_jw_init"};
    for (size_t i = 0; i < sizeof public_names / sizeof *public_names; i++)
        CHECK(has_line(exported, public_names[i]));
    const char *internal[] = {"rd_fail", "io_read_file", "vbi_malloc", "vbi_seed_case_json",
                              "solve_cutoff_hz"};
    for (size_t i = 0; i < sizeof internal / sizeof *internal; i++) {
        CHECK(has_line(in_archive, internal[i])); /* the test would be empty otherwise */
        CHECK(!has_line(exported, internal[i]));
    }
}

static const char *program =
    "#include <stdio.h>\n"
    "#include <vbi/config.h>\n"
    "#include <vbi/solve.h>\n"
    "int main(void) {\n"
    "    vbi_error err; vbi_doc *doc; vbi_case c; vbi_results r;\n"
    "    if (vbi_doc_load(NULL, &doc, &err) || vbi_doc_to_case(doc, &c, &err) ||\n"
    "        vbi_run(&c, NULL, NULL, &r, &err)) { fprintf(stderr, \"%s\\n\", err.msg); return 1; }\n"
    "    printf(\"vbi %s daf %.17g\\n\", vbi_version(), r.daf.deflection_daf);\n"
    "    vbi_results_free(&r); vbi_case_free(&c); vbi_doc_destroy(doc); return 0;\n"
    "}\n";

static void test_install_and_link(void)
{
    char line[4096], prefix[128];
    snprintf(prefix, sizeof prefix, "%s/prefix", tmpdir);
    snprintf(line, sizeof line,
             "env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS make -s install PREFIX=%s BUILD=%s", prefix,
             build_dir());
    const int rc = sh(line);
    CHECK_INT(rc, 0);
    if (rc) {
        fprintf(stderr, "make install: %s", err_buf);
        return;
    }
    snprintf(line, sizeof line,
             "cd %s/lib && readlink libvbi.so libvbi.so.0 && test -f libvbi.so.0.1.0 && "
             "test -f libvbi.a && test -f pkgconfig/vbi.pc",
             prefix);
    CHECK_INT(sh(line), 0);
    CHECK_STR_CONTAINS(out_buf, "libvbi.so.0\nlibvbi.so.0.1.0\n");

    char path[256];
    snprintf(path, sizeof path, "%s/prog.c", tmpdir);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f)
        return;
    fputs(program, f);
    fclose(f);
    /* shared: -lvbi finds libvbi.so; the program needs libvbi.so.0 */
    snprintf(line, sizeof line,
             "export PKG_CONFIG_PATH=%s/lib/pkgconfig && cd %s && "
             "${VBI_CC:-cc} -std=c11 $VBI_EXTRA_LDFLAGS -o prog_shared prog.c $(pkg-config --cflags --libs vbi) "
             "-Wl,-rpath,%s/lib && readelf -d prog_shared && ./prog_shared",
             prefix, tmpdir, prefix);
    CHECK_INT(sh(line), 0);
    CHECK_STR_CONTAINS(out_buf, "Shared library: [libvbi.so.0]");
    CHECK_STR_CONTAINS(out_buf, "vbi 0.1.0"); /* and " (commit ...)" from a git checkout */
    CHECK_STR_CONTAINS(out_buf, " daf ");
    if (!strstr(out_buf, " daf "))
        fprintf(stderr, "shared link: %s", err_buf);
    char daf_shared[64] = "", daf_static[64] = "";
    const char *d = strstr(out_buf, " daf ");
    if (d)
        sscanf(d + 5, "%63s", daf_shared);
    /* static: libvbi.a with the dependencies --static lists */
    snprintf(line, sizeof line,
             "export PKG_CONFIG_PATH=%s/lib/pkgconfig && cd %s && "
             "${VBI_CC:-cc} -std=c11 $VBI_EXTRA_LDFLAGS -o prog_static prog.c $(pkg-config --cflags vbi) "
             "$(pkg-config --static --libs vbi | sed 's/-lvbi /-Wl,-Bstatic -lvbi -Wl,-Bdynamic /') "
             "&& readelf -d prog_static && ./prog_static",
             prefix, tmpdir);
    CHECK_INT(sh(line), 0);
    CHECK(strstr(out_buf, "libvbi.so") == NULL);
    CHECK_STR_CONTAINS(out_buf, "vbi 0.1.0"); /* and " (commit ...)" from a git checkout */
    CHECK_STR_CONTAINS(out_buf, " daf ");
    if (!strstr(out_buf, " daf "))
        fprintf(stderr, "static link: %s", err_buf);
    d = strstr(out_buf, " daf ");
    if (d)
        sscanf(d + 5, "%63s", daf_static);
    /* the same code in both: the same number to the last digit */
    CHECK(daf_shared[0] != '\0');
    CHECK(strcmp(daf_shared, daf_static) == 0);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/vbi_test_shared.XXXXXX");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    RUN(test_soname);
    RUN(test_exports);
    RUN(test_install_and_link);
    char line[128];
    snprintf(line, sizeof line, "rm -rf %s", tmpdir);
    if (system(line) != 0)
        fprintf(stderr, "could not remove %s\n", tmpdir);
    return harness_finish();
}
