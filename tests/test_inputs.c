/* Hostile inputs at the library level (issue 16): the one escaping helper
 * of messages, the CSV history reader behind vbi rainflow, decimal-only
 * numbers in CSV files, NUL characters in configuration strings, rainflow
 * ranges beyond the largest double. Each of these is also reached through
 * the command in test_cli.c; here the library's contract is pinned down. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "harness.h"
#include "io/doc_internal.h"
#include "vbi/config.h"
#include "vbi/csv.h"
#include "vbi/stats.h"

static void escape_text(void)
{
    char out[64];
    CHECK_INT(vbi_escape_text("a\nb\rc\td\033e\177f", VBI_TEXT_NUL, out, sizeof out), 20);
    CHECK(!strcmp(out, "a\\nb\\rc\\td\\x1be\\x7ff"));
    /* a NUL byte inside a counted span is shown too */
    CHECK_INT(vbi_escape_text("x\0y", 3, out, sizeof out), 6);
    CHECK(!strcmp(out, "x\\x00y"));
    /* bytes above 0x7f (UTF-8) pass unchanged */
    CHECK(vbi_escape_text("\xc2\xb5m", VBI_TEXT_NUL, out, sizeof out) == 3 &&
          !strcmp(out, "\xc2\xb5m"));
    /* an escape that does not fit whole is dropped, never cut */
    CHECK_INT(vbi_escape_text("ab\033", VBI_TEXT_NUL, out, 5), 2);
    CHECK(!strcmp(out, "ab"));
    CHECK_INT(vbi_escape_text("ab\033", VBI_TEXT_NUL, out, 7), 6);
    /* messages are escaped as they are made */
    vbi_error e;
    vbi_error_set(&e, VBI_ECONFIG, "%s: bad", "file\nname");
    CHECK(!strcmp(e.msg, "file\\nname: bad"));
    vbi_error_prefix(&e, "%s: ", "\r");
    CHECK(!strcmp(e.msg, "\\r: file\\nname: bad"));
}

/* Read `text` (len bytes) as a CSV history through an in-memory stream. */
static vbi_status read_csv(const char *text, size_t len, const char *column, vbi_csv_column *c,
                           vbi_error *e)
{
    FILE *f = fmemopen((void *)(uintptr_t)text, len, "r");
    CHECK(f != NULL);
    if (!f)
        return VBI_EIO;
    const vbi_status st = vbi_csv_read_column(f, "h.csv", column, c, e);
    fclose(f);
    return st;
}

static void csv_column(void)
{
    vbi_csv_column c;
    vbi_error e;
    static const char good[] = "# a history\r\nt_s, M_Nm\r\n0, 1.25e6\r\n\r\n0.001,-3.5E+5\n"
                               "0.002 ,\t+7.\n";
    CHECK_INT(read_csv(good, sizeof good - 1, NULL, &c, &e), VBI_OK);
    CHECK(!strcmp(c.name, "M_Nm"));
    CHECK_INT(c.n, 3);
    if (c.n == 3)
        CHECK(c.values[0] == 1.25e6 && c.values[1] == -3.5e5 && c.values[2] == 7.0);
    vbi_csv_column_free(&c);
    CHECK_INT(read_csv(good, sizeof good - 1, "t_s", &c, &e), VBI_OK);
    CHECK(c.n == 3 && c.values[2] == 0.002);
    vbi_csv_column_free(&c);
    vbi_csv_column_free(NULL);

    static const struct {
        const char *text;
        size_t len; /* 0: strlen */
        const char *column, *want;
    } bad[] = {
        {"v\n1\n0x1p3\n", 0, NULL, "h.csv:3: v: not a finite decimal number (got \"0x1p3\")"},
        {"v\n1\ninf\n", 0, NULL, "h.csv:3: v: "},
        {"v\n1\nnan\n", 0, NULL, "h.csv:3: v: "},
        {"v\n1\n1e999\n", 0, NULL, "h.csv:3: v: "},
        {"v\n1\n.\n", 0, NULL, "h.csv:3: v: "},
        {"v\n1\n1e\n", 0, NULL, "h.csv:3: v: "},
        {"v\n1\n\0\n2\n", 8, NULL, "h.csv:3: the line holds a NUL byte"},
        {"v\n1\n2\0junk\n", 11, NULL, "h.csv:3: the line holds a NUL byte"},
        {"v,w\n3,x\r\033[31m\n", 0, NULL, "h.csv:2: w: not a finite decimal number (got "
                                          "\"x\\r\\x1b[31m\")"},
        {"1.5\n2\n", 0, NULL, "h.csv:1: expected a header row"},
        {"a,b\n1\n", 0, NULL, "h.csv:2: row has 1 fields, column 2 is missing"},
        {"a,b\n1,2\n", 0, "c\033", "h.csv:1: no column named \"c\\x1b\""},
        {"# only a comment\n", 0, NULL, "h.csv: needs a header row and at least one value"},
        {"v\n", 0, NULL, "h.csv: needs a header row"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        const size_t len = bad[i].len ? bad[i].len : strlen(bad[i].text);
        vbi_error_clear(&e);
        const vbi_status st = read_csv(bad[i].text, len, bad[i].column, &c, &e);
        if (st != VBI_ECONFIG || !strstr(e.msg, bad[i].want))
            fprintf(stderr, "bad csv %zu: got %s \"%s\", want \"%s\"\n", i, vbi_status_name(st),
                    e.msg, bad[i].want);
        CHECK_INT(st, VBI_ECONFIG);
        CHECK_STR_CONTAINS(e.msg, bad[i].want);
        CHECK(c.values == NULL && c.n == 0);
    }
    /* every allocation failure is an ENOMEM with nothing held */
    vbi_alloc_fail_after(-1); /* restarts the count */
    CHECK_INT(read_csv(good, sizeof good - 1, NULL, &c, &e), VBI_OK);
    vbi_csv_column_free(&c);
    const long n_alloc = vbi_alloc_fail_after(-1);
    CHECK(n_alloc >= 2);
    for (long k = 0; k < n_alloc; k++) {
        vbi_alloc_fail_after(k);
        const vbi_status st = read_csv(good, sizeof good - 1, NULL, &c, &e);
        vbi_alloc_fail_after(-1);
        CHECK_INT(st, VBI_ENOMEM);
        CHECK(c.values == NULL);
    }
}

static void decimal_numbers(void)
{
    static const struct {
        const char *s;
        double v;
        size_t used; /* characters read; 0 = not a number */
    } cases[] = {
        {"12.5", 12.5, 4}, {"-0.25e-3", -0.25e-3, 8}, {"+7.", 7.0, 3}, {".5", 0.5, 2},
        {"  3e2,", 300.0, 5}, {"1e", 1.0, 1}, {"0x10", 0.0, 1}, {"-0X1p3", 0.0, 2},
        {"inf", 0.0, 0}, {"nan", 0.0, 0}, {"infinity", 0.0, 0}, {".", 0.0, 0},
        {"-", 0.0, 0}, {"", 0.0, 0}, {"e5", 0.0, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        const char *end;
        const double v = io_decimal(cases[i].s, &end);
        CHECK_INT(end - cases[i].s, cases[i].used);
        if (cases[i].used)
            CHECK(v == cases[i].v);
    }
    /* a road profile with a hexadecimal x is refused, naming the line */
    char text[] = "x_m,elevation_m\n-50,0\n0x1A,0.001\n50,0\n";
    double *x, *z;
    size_t n;
    vbi_error e;
    CHECK_INT(io_parse_profile_csv(text, "p.csv", &x, &z, &n, &e), VBI_ECONFIG);
    CHECK_STR_CONTAINS(e.msg, "p.csv:3: ");
    char text2[] = "x_m,elevation_m\n-50,0\n0,infinity\n50,0\n";
    CHECK_INT(io_parse_profile_csv(text2, "p.csv", &x, &z, &n, &e), VBI_ECONFIG);
    CHECK_STR_CONTAINS(e.msg, "p.csv:3: ");
    char text3[] = "x_m,elevation_m\n-50,0\n0,\033\n50,0\n";
    CHECK_INT(io_parse_profile_csv(text3, "p.csv", &x, &z, &n, &e), VBI_ECONFIG);
    CHECK_STR_CONTAINS(e.msg, "(got \"0,\\x1b\")");
}

static void nul_in_strings(void)
{
    /* each refused with the place and the key path of the string (that
     * of the object holding it for a key): a vehicle's name that read as
     * "seed" would be a different name, silently */
    static const char *const texts[][2] = {
        {"{ \"analysis\": { \"solver\": \"fem\\u0000junk\" } }",
         "case.json:1:31: analysis.solver: a string holds"},
        {"{ \"road\": { \"class\": \"\\u0000\" } }", "case.json:1:23: road.class: a string"},
        {"{ \"a\\u0000b\": 1 }", "case.json:1:5: a key holds"},
        {"{ \"vehicles\": [ { \"axles\": [ 1, [2, \"x\"] ], \"q\": {} },\n"
         "  { \"start\": 3, \"name\": \"seed\\u0000 lorry\" } ] }",
         "case.json:2:30: vehicles.1.name: a string holds"},
        {"{ \"bridge\": { \"supports\": [ \"pinned\", { \"ty\\u0000pe\": 1 } ] } }",
         "case.json:1:44: bridge.supports.1: a key holds"},
        {"[ \"a,b\\\"]\", { \"c\\\"\": [ \"\\u0000\" ] } ]", "case.json:1:25: 1.c\\\".0: a string"},
    };
    for (size_t i = 0; i < sizeof texts / sizeof *texts; i++) {
        vbi_doc *d = NULL;
        vbi_error e;
        CHECK_INT(vbi_doc_parse(texts[i][0], "case.json", ".", &d, &e), VBI_ECONFIG);
        CHECK_STR_CONTAINS(e.msg, texts[i][1]);
        CHECK_STR_CONTAINS(e.msg, "NUL character");
        CHECK(d == NULL);
    }
    /* an escaped backslash before u0000 is six ordinary characters */
    vbi_doc *d = NULL;
    vbi_error e;
    CHECK_INT(vbi_doc_parse("{ \"description\": \"a\\\\u0000b\" }", "case.json", ".", &d, &e),
              VBI_OK);
    if (d) {
        CHECK_INT(vbi_doc_set(d, "analysis.solver=\"fem\\u0000junk\"", &e), VBI_ECONFIG);
        CHECK_STR_CONTAINS(e.msg, "--set: analysis.solver: ");
        CHECK_STR_CONTAINS(e.msg, "NUL character");
        /* not JSON: the text itself, backslash and all */
        CHECK_INT(vbi_doc_set(d, "description=fem\\u0000junk", &e), VBI_OK);
    }
    vbi_doc_destroy(d);
}

static void rainflow_range_overflow(void)
{
    vbi_rainflow rf = {0, 0, NULL, 0};
    vbi_error e;
    const double over[] = {1e308, -1e308, 1e308};
    CHECK_INT(vbi_rainflow_count(over, 3, &rf, &e), VBI_EINVAL);
    CHECK_STR_CONTAINS(e.msg, "beyond the largest double");
    CHECK_INT(rf.n, 0);
    /* the largest range that fits is counted exactly, with a finite mean */
    const double fit[] = {DBL_MAX / 2, -DBL_MAX / 2, DBL_MAX / 2};
    CHECK_INT(vbi_rainflow_count(fit, 3, &rf, &e), VBI_OK);
    CHECK_INT(rf.n, 2);
    for (size_t i = 0; i < rf.n; i++) {
        CHECK(rf.cycles[i].range == DBL_MAX);
        CHECK(rf.cycles[i].mean == 0.0);
    }
    /* a mean near the limit no longer overflows: 0.5 a + 0.5 b */
    const double high[] = {DBL_MAX, DBL_MAX / 2, DBL_MAX};
    CHECK_INT(vbi_rainflow_count(high, 3, &rf, &e), VBI_OK);
    for (size_t i = 0; i < rf.n; i++)
        CHECK(rf.cycles[i].mean == 0.75 * DBL_MAX);
    vbi_rainflow_free(&rf);
}

int main(void)
{
    RUN(escape_text);
    RUN(csv_column);
    RUN(decimal_numbers);
    RUN(nul_in_strings);
    RUN(rainflow_range_overflow);
    return harness_finish();
}
