/* The many-runs commands end to end (vbi scan, study, sobol with --resume,
 * codes, rainflow) and the resonance functions behind scan's critical speeds.
 *
 * The commands run through VBI_CLI (default build/vbi) from the repository
 * root, on cheap variants of the seed case: dt = 0.002 s, a 10 m run-up and
 * 0.2 s of free vibration, so that one run takes a few milliseconds.
 *
 * Determinism is checked on the --json text itself. That is the one place
 * where floats are compared as text on purpose: every number is printed with
 * %.17g, which round-trips a double exactly, so byte-identical output is
 * bit-identical results, which is the claim of include/vbi/study.h. The only
 * field allowed to differ is the wall-clock "time_s" (and "resumed", the count
 * of jobs taken from a log), whose lines are removed before comparing. */
#include <cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "files.h"
#include "harness.h"
#include "common/alloc.h"
#include "vbi/joblog.h"
#include "vbi/resonance.h"
#include "vbi/config.h"

/* ---- running the command ------------------------------------------------------ */

static char tmp[] = "/tmp/vbi_test_study_XXXXXX"; /* private scratch directory */

static const char *cli(void)
{
    const char *c = getenv("VBI_CLI");
    return c ? c : "build/vbi";
}

static char out_buf[1 << 20], err_buf[1 << 16];

/* Run "vbi ARGS" (a printf format), capture stdout and stderr; return the
 * exit status. */
static int run(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
static int run(const char *fmt, ...)
{
    char args[4096], line[4200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(line, sizeof line, "%s %s", cli(), args);
    int read_ok;
    const int st = capture(line, tmp, out_buf, sizeof out_buf, err_buf, sizeof err_buf, &read_ok);
    CHECK(read_ok); /* the output fits the buffers */
    return st;
}

static int lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

/* A copy of JSON text without the lines of "time_s" (and of "resumed" when
 * asked): the writer puts every scalar member on its own line. */
static char *strip(const char *s, int drop_resumed)
{
    char *d = malloc(strlen(s) + 1), *q = d;
    if (!d)
        return NULL;
    while (*s) {
        const char *e = strchr(s, '\n');
        const size_t n = e ? (size_t)(e - s) + 1 : strlen(s);
        const char *p = s;
        while (*p == ' ')
            p++;
        const int drop = !strncmp(p, "\"time_s\":", 9) ||
                         (drop_resumed && !strncmp(p, "\"resumed\":", 10));
        if (!drop) {
            memcpy(q, s, n);
            q += n;
        }
        s += n;
    }
    *q = '\0';
    return d;
}

/* Run ARGS and return its stdout with time_s (and resumed) stripped, or
 * NULL if the exit status was not 0. */
static char *run_stripped(int drop_resumed, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static char *run_stripped(int drop_resumed, const char *fmt, ...)
{
    char args[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    const int rc = run("%s", args);
    if (rc != 0)
        fprintf(stderr, "vbi %s: exit %d: %s", args, rc, err_buf);
    CHECK_INT(rc, 0);
    return rc == 0 ? strip(out_buf, drop_resumed) : NULL;
}

/* Byte equality of two texts, reporting the first difference. */
static int same_text(const char *what, const char *a, const char *b)
{
    if (!a || !b)
        return 0;
    if (!strcmp(a, b))
        return 1;
    size_t i = 0;
    while (a[i] && a[i] == b[i])
        i++;
    fprintf(stderr, "%s: texts differ at byte %zu: \"%.60s\" vs \"%.60s\"\n", what, i, a + i,
            b + i);
    return 0;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    fputs(text, f);
    CHECK(fclose(f) == 0);
}

/* ---- JSON access ---------------------------------------------------------------- */

static const cJSON *J(const cJSON *o, const char *key)
{
    return cJSON_GetObjectItemCaseSensitive(o, key);
}

static double num(const cJSON *o, const char *key)
{
    const cJSON *v = J(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static double at(const cJSON *arr, int i)
{
    const cJSON *v = cJSON_GetArrayItem(arr, i);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

static cJSON *parse_out(void)
{
    cJSON *j = cJSON_ParseWithOpts(out_buf, NULL, 1);
    CHECK(j != NULL);
    return j;
}

/* ---- the job logs of study and sobol ---------------------------------------------- */

/* Past the leading "#" lines of a CSV text (the line naming version and
 * input that every CSV of --out begins with). */
static char *after_comments(char *text)
{
    while (text && text[0] == '#') {
        char *e = strchr(text, '\n');
        text = e ? e + 1 : text + strlen(text);
    }
    return text;
}

/* Read DIR/NAME ("# vbi ..." and "job,..." headers, then rows
 * "job,road_seed,v1,...,vno"): count[j] = how often job j appears,
 * v[j*no+k] its values, seeds[j] (if not NULL) its road seed. Returns the
 * number of complete rows, -1 if the file is missing, -2 on a malformed
 * complete row. A torn last line (no newline) is not counted. */
static long read_log_seeds(const char *path, long nj, int no, int *count, double *v,
                           unsigned long long *seeds)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    for (long j = 0; j < nj; j++)
        count[j] = 0;
    static char line[8192];
    long rows = 0;
    while (fgets(line, sizeof line, f)) {
        const size_t L = strlen(line);
        if (line[0] == '#' || !strncmp(line, "job,", 4))
            continue;
        if (L == 0 || line[L - 1] != '\n')
            break;
        char *end;
        const long j = strtol(line, &end, 10);
        if (end == line || j < 0 || j >= nj || *end != ',') {
            rows = -2;
            break;
        }
        char *p = end + 1;
        const unsigned long long seed = strtoull(p, &end, 10);
        if (end == p) {
            rows = -2;
            break;
        }
        if (seeds)
            seeds[j] = seed;
        p = end;
        for (int k = 0; k < no; k++) {
            if (*p != ',') {
                fclose(f);
                return -2;
            }
            v[j * no + k] = strtod(p + 1, &end);
            p = end;
        }
        /* the row's checksum: 16 hex digits (issue 16) */
        if (*p != ',' || strspn(p + 1, "0123456789abcdef") != 16 || p[17] != '\n') {
            rows = -2;
            break;
        }
        count[j]++;
        rows++;
    }
    fclose(f);
    return rows;
}

static long read_log(const char *path, long nj, int no, int *count, double *v)
{
    return read_log_seeds(path, nj, no, count, v, NULL);
}

/* Keep the header row and all but the last `drop` rows of a log, then
 * append the first half of the next row without its newline: the file a
 * crash in the middle of a write leaves. Returns the rows kept, -1 on error. */
static long cut_log(const char *path, int drop)
{
    char *text = slurp_dup(path);
    if (!text)
        return -1;
    int n = 0;
    char *line[4096];
    for (char *p = text; *p && n < 4096;) {
        line[n++] = p;
        char *e = strchr(p, '\n');
        if (!e)
            break;
        p = e + 1;
    }
    int hdr = 0; /* the "#" line and the header row */
    while (hdr < n && (line[hdr][0] == '#' || !strncmp(line[hdr], "job,", 4)))
        hdr++;
    const int rows = n - hdr;
    if (rows < drop + 1) {
        free(text);
        return -1;
    }
    const int keep = rows - drop;
    FILE *f = fopen(path, "wb");
    if (!f) {
        free(text);
        return -1;
    }
    fwrite(text, 1, (size_t)(line[hdr + keep] - text), f);
    const size_t torn = (size_t)(strchr(line[hdr + keep], '\n') - line[hdr + keep]) / 2;
    fwrite(line[hdr + keep], 1, torn, f);
    fclose(f);
    free(text);
    return keep;
}

/* ---- configurations --------------------------------------------------------------- */

/* The seed case (configs/seed.json) made cheap: dt 0.002 s, 10 m run-up,
 * 0.2 s free vibration, one response point, no histories. */
#define CHEAP_CASE                                                                        \
    "\"bridge\": {\"spans\": [50.0], \"elements_per_span\": 40, \"EI\": 5.3e10,\n"        \
    "  \"mass_per_length\": 3600, \"damping\": {\"ratio\": 0.02, \"modes\": [1, 2]}},\n"  \
    "\"vehicle\": {\"bodies\": [{\"name\": \"body\", \"mass\": 22000,\n"                  \
    "    \"pitch_inertia\": 9.0e4, \"x\": 2.75}],\n"                                       \
    "  \"axles\": [{\"x\": 0.0, \"mass\": 1500, \"tyre_k\": 3.5e6, \"tyre_c\": 0,\n"      \
    "      \"suspension\": {\"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4}},\n"          \
    "    {\"x\": 5.5, \"mass\": 1500, \"tyre_k\": 3.5e6, \"tyre_c\": 0,\n"                \
    "      \"suspension\": {\"body\": \"body\", \"k\": 2.0e6, \"c\": 3.0e4}}]},\n"        \
    "\"road\": {\"class\": \"B\", \"waviness\": 2.0, \"band\": [0.01, 10.0], \"seed\": 1,\n" \
    "  \"moving_average\": 0.24, \"approach_length\": 10.0},\n"                           \
    "\"analysis\": {\"speed_kmh\": 80, \"dt\": 0.002, \"solver\": \"modal\", \"modes\": 10,\n" \
    "  \"free_vibration\": 0.2, \"daf_point\": 25.0},\n"                                   \
    "\"output\": {\"points\": [25.0], \"histories\": false}"

/* The same cheap case through --set, for commands run on configs/seed.json. */
#define CHEAP_SETS                                                                        \
    "--set analysis.dt=0.002 --set road.approach_length=10 --set analysis.free_vibration=0.2"

static char study_cfg[256], big_cfg[256], sobol_cfg[256], sobol_nan_cfg[256];

/* 2 x 2 grid (a numeric and a string axis) x 3 realisations = 12 jobs. */
#define STUDY_CELLS 4
#define STUDY_R 3
#define STUDY_NJ (STUDY_CELLS * STUDY_R)
#define STUDY_NO 2
static const double study_speeds[2] = {60, 100};
static const char *const study_classes[2] = {"A", "B"};

/* Sobol: k = 3 parameters, N = 16, 2 outputs. */
#define SOBOL_N 16
#define SOBOL_K 3
#define SOBOL_NO 2
#define SOBOL_NJ (SOBOL_N * (SOBOL_K + 2))

static void write_configs(void)
{
    snprintf(study_cfg, sizeof study_cfg, "%s/study.json", tmp);
    write_file(study_cfg,
               "{\n" CHEAP_CASE ",\n"
               "\"study\": {\"grid\": {\"analysis.speed_kmh\": [60, 100],\n"
               "                     \"road.class\": [\"A\", \"B\"]},\n"
               "  \"realizations\": 3, \"outputs\": [\"deflection.daf\", \"moment.daf\"]}\n}\n");
    /* For the interrupted run: 7 x 3 cells x 6 realisations = 126 jobs of
     * about 5 ms each (dt, run-up and free vibration are raised by --set). */
    snprintf(big_cfg, sizeof big_cfg, "%s/big.json", tmp);
    write_file(big_cfg,
               "{\n" CHEAP_CASE ",\n"
               "\"study\": {\"grid\": {\"analysis.speed_kmh\": {\"from\": 20, \"to\": 140, "
               "\"step\": 20},\n"
               "                     \"road.class\": [\"A\", \"B\", \"C\"]},\n"
               "  \"realizations\": 6,\n"
               "  \"outputs\": [\"deflection.daf\", \"moment.daf\", \"acceleration_max\"]}\n}\n");
    /* fatigue.gamma_Mf enters only the fatigue damage (src/solve/run.c, the
     * S-N curve), and this bridge has no section: it is inert for both
     * outputs by construction. */
    snprintf(sobol_cfg, sizeof sobol_cfg, "%s/sobol.json", tmp);
    write_file(sobol_cfg,
               "{\n" CHEAP_CASE ",\n"
               "\"sobol\": {\"parameters\": [\n"
               "    {\"path\": \"analysis.speed_kmh\", \"min\": 40, \"max\": 120},\n"
               "    {\"path\": \"bridge.damping.ratio\", \"min\": 0.01, \"max\": 0.04},\n"
               "    {\"path\": \"fatigue.gamma_Mf\", \"min\": 1.0, \"max\": 1.35}],\n"
               "  \"base_samples\": 16, \"seed\": 7, \"bootstrap\": 50,\n"
               "  \"outputs\": [\"deflection.daf\", \"moment.dynamic_max\"]}\n}\n");
    snprintf(sobol_nan_cfg, sizeof sobol_nan_cfg, "%s/sobol_nan.json", tmp);
    write_file(sobol_nan_cfg,
               "{\n" CHEAP_CASE ",\n"
               "\"sobol\": {\"parameters\": [\n"
               "    {\"path\": \"analysis.speed_kmh\", \"min\": 40, \"max\": 120},\n"
               "    {\"path\": \"bridge.damping.ratio\", \"min\": 0.01, \"max\": 0.04}],\n"
               "  \"base_samples\": 4, \"seed\": 7, \"bootstrap\": 0,\n"
               "  \"outputs\": [\"deflection.daf\", \"fatigue.cycles\"]}\n}\n");
}

/* f_j (Hz) of the seed case from `vbi modes --json`; returns the count. */
static int seed_frequencies(double *f, int max)
{
    CHECK_INT(run("modes configs/seed.json --json --count %d", max), 0);
    cJSON *j = parse_out();
    if (!j)
        return 0;
    const cJSON *fr = J(j, "frequencies_hz");
    const int n = cJSON_GetArraySize(fr);
    for (int i = 0; i < n && i < max; i++)
        f[i] = at(fr, i);
    cJSON_Delete(j);
    return n < max ? n : max;
}

/* ---- 1. determinism across thread counts ------------------------------------------ */

static void test_scan_threads(void)
{
    char *a = run_stripped(0, "scan configs/seed.json " CHEAP_SETS
                              " --speeds-kmh 20:140:20 --realizations 3 --json --threads 1");
    char *b = run_stripped(0, "scan configs/seed.json " CHEAP_SETS
                              " --speeds-kmh 20:140:20 --realizations 3 --json --threads 2");
    CHECK(same_text("scan --threads 1 vs 2", a, b));
    free(a);
    free(b);
}

/* The scan makes its model and its roads at once on two threads: whatever
 * fails, the error is the one the serial order meets first (the model's,
 * else the road's), on one thread or two. A case source whose road
 * realisations fail (scan_road asks for the job without a speed) and a
 * base case that asks for more modes than its bridge has. */
static vbi_status no_road_make(const vbi_case_source *src, const vbi_job *job, vbi_case *c,
                               vbi_error *err)
{
    const vbi_case_source *inner = src->ctx;
    if (!isfinite(job->speed))
        return vbi_error_set(err, VBI_EINVAL, "no road for realization %d", job->realization);
    return inner->make(inner, job, c, err);
}

/* The seed case's document and case source (for scans). */
static void seed_source(vbi_doc **doc, vbi_case *base, vbi_case_source *src)
{
    vbi_error err;
    CHECK_INT(vbi_doc_load("configs/seed.json", doc, &err), VBI_OK);
    CHECK_INT(vbi_doc_case_source(*doc, base, src, &err), VBI_OK);
}

static void test_scan_setup_errors(void)
{
    vbi_error err;
    vbi_doc *doc;
    vbi_case base;
    vbi_case_source src;
    seed_source(&doc, &base, &src);
    const double speeds[2] = {20, 25};
    for (int bad_model = 0; bad_model < 2; bad_model++)
        for (int bad_road = 0; bad_road < 2; bad_road++) {
            if (!bad_model && !bad_road)
                continue;
            const int modes = base.analysis.modes;
            if (bad_model)
                base.analysis.modes = 100000;
            const vbi_case_source failing = {no_road_make, &src, &base};
            const vbi_case_source *s = bad_road ? &failing : &src;
            char msg[2][VBI_ERROR_MSG_SIZE];
            vbi_status st[2];
            for (int t = 0; t < 2; t++) {
                const vbi_study_run_opts opts = {t + 1, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
                vbi_scan_result r;
                vbi_error_clear(&err);
                st[t] = vbi_scan_run(s, speeds, 2, 2, NULL, 0, NULL, &opts, &r, &err);
                snprintf(msg[t], sizeof msg[t], "%s", err.msg);
                CHECK(r.stats == NULL);
            }
            base.analysis.modes = modes;
            CHECK(st[0] != VBI_OK);
            CHECK_INT(st[1], st[0]);
            CHECK(!strcmp(msg[0], msg[1]));
            CHECK(strstr(msg[0], bad_model ? "modes asked for" : "no road for realization 0") !=
                  NULL);
        }
    vbi_case_free(&base);
    vbi_doc_destroy(doc);
}

/* Every allocation of a scan failing in turn (STYLE: a sweep per
 * constructor): VBI_ENOMEM, no result, nothing leaked (valgrind or ASan
 * runs of this test see to the last). One thread: the injection is per
 * thread (src/common/alloc.c), and on one thread the set-up's sections and
 * the cases all run on the caller's. */
static void test_scan_alloc_failure(void)
{
    vbi_error err;
    vbi_doc *doc;
    vbi_case base;
    vbi_case_source src;
    seed_source(&doc, &base, &src);
    const double speeds[1] = {30};
    const vbi_study_run_opts opts = {1, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
    vbi_scan_result r;
    vbi_alloc_fail_after(-1); /* count from here */
    CHECK_INT(vbi_scan_run(&src, speeds, 1, 1, NULL, 0, NULL, &opts, &r, &err), VBI_OK);
    const long made = vbi_alloc_fail_after(-1);
    vbi_scan_result_free(&r);
    CHECK(made > 10);
    long bad = 0;
    for (long k = 0; k < made; k++) {
        vbi_alloc_fail_after(k);
        vbi_error_clear(&err);
        const vbi_status st = vbi_scan_run(&src, speeds, 1, 1, NULL, 0, NULL, &opts, &r, &err);
        vbi_alloc_fail_after(-1);
        if (st != VBI_ENOMEM || r.stats != NULL) {
            if (bad++ < 5)
                fprintf(stderr, "scan, allocation %ld of %ld failing: status %d (%s)\n", k, made,
                        (int)st, err.msg);
            if (st == VBI_OK)
                vbi_scan_result_free(&r);
        }
    }
    CHECK_INT(bad, 0);
    vbi_case_free(&base);
    vbi_doc_destroy(doc);
}

static void test_study_threads(void)
{
    char *a = run_stripped(0, "study %s --json --threads 1 --out %s/th1", study_cfg, tmp);
    char *b = run_stripped(0, "study %s --json --threads 2 --out %s/th2", study_cfg, tmp);
    CHECK(same_text("study --threads 1 vs 2", a, b));
    free(a);
    free(b);
    char p1[300], p2[300];
    snprintf(p1, sizeof p1, "%s/th1/study_summary.csv", tmp);
    snprintf(p2, sizeof p2, "%s/th2/study_summary.csv", tmp);
    a = slurp_dup(p1);
    b = slurp_dup(p2);
    CHECK(same_text("study_summary.csv --threads 1 vs 2", a, b));
    free(a);
    free(b);
    /* the logs are in completion order, so they are compared job by job */
    int c1[STUDY_NJ], c2[STUDY_NJ];
    double v1[STUDY_NJ * STUDY_NO], v2[STUDY_NJ * STUDY_NO];
    snprintf(p1, sizeof p1, "%s/th1/study_cases.csv", tmp);
    snprintf(p2, sizeof p2, "%s/th2/study_cases.csv", tmp);
    CHECK_INT(read_log(p1, STUDY_NJ, STUDY_NO, c1, v1), STUDY_NJ);
    CHECK_INT(read_log(p2, STUDY_NJ, STUDY_NO, c2, v2), STUDY_NJ);
    for (int j = 0; j < STUDY_NJ * STUDY_NO; j++)
        CHECK(v1[j] == v2[j]); /* bit-identical, see the top of this file */
}

static void test_sobol_threads(void)
{
    char *a = run_stripped(0, "sobol %s --json --threads 1", sobol_cfg);
    char *b = run_stripped(0, "sobol %s --json --threads 2", sobol_cfg);
    CHECK(same_text("sobol --threads 1 vs 2", a, b));
    free(a);
    free(b);
}

/* ---- 2. scan content ---------------------------------------------------------------- */

static const char *const scan_keys[] = {
    "daf",       "moment_daf",       "shear_daf",         "deflection_max", "moment_max",
    "shear_max", "acceleration_max", "contact_force_max", "resonance_risk"};
#define N_SCAN_KEYS 9

typedef struct crit_want {
    int mode, harmonic;
    double kmh;
} crit_want;

static void test_scan_content(void)
{
    /* 10..70 km/h in steps of 5: 13 speeds, both ends included. */
    const double from = 10, to = 70, step = 5;
    const int ns = 13;
    CHECK_INT(run("scan configs/seed.json " CHEAP_SETS
                  " --speeds-kmh 10:70:5 --realizations 3 --json --threads 2"),
              0);
    cJSON *j = parse_out();
    if (!j)
        return;
    CHECK_INT((long)num(j, "realizations"), 3);
    const cJSON *sp = J(j, "speeds_kmh");
    CHECK_INT(cJSON_GetArraySize(sp), ns);
    /* km/h -> m/s (x (1/3.6), rounded) -> km/h (x 3.6, rounded): with the
     * rounding of 1/3.6 itself at most ~3 ulps, so 1e-15 relative. */
    for (int s = 0; s < ns; s++)
        CHECK_REL(at(sp, s), from + s * step, 1e-15);
    CHECK_REL(at(sp, ns - 1), to, 1e-15);
    for (int k = 0; k < N_SCAN_KEYS; k++)
        CHECK_INT(cJSON_GetArraySize(J(j, scan_keys[k])), ns);
    /* --realizations 3: std and p95 objects with every curve. */
    const cJSON *sd = J(j, "std"), *p95 = J(j, "p95");
    CHECK(cJSON_IsObject(sd) && cJSON_IsObject(p95));
    for (int k = 0; k < N_SCAN_KEYS; k++) {
        CHECK_INT(cJSON_GetArraySize(J(sd, scan_keys[k])), ns);
        CHECK_INT(cJSON_GetArraySize(J(p95, scan_keys[k])), ns);
        for (int s = 0; s < ns; s++) {
            const double m = at(J(j, scan_keys[k]), s), d = at(J(sd, scan_keys[k]), s),
                         q = at(J(p95, scan_keys[k]), s);
            CHECK(isfinite(m) && isfinite(d) && isfinite(q) && d >= 0);
            /* for n = 3 the type-7 P95 is 0.1 x_(2) + 0.9 x_(3) >= the mean
             * (0.5667 x_(3) >= 0.2333 x_(2) + 0.3333 x_(1) as the x are
             * sorted); 1e-15 relative absorbs the roundings when all are equal */
            CHECK(q >= m - 1e-15 * fabs(m));
        }
    }
    /* Every DAF finite and >= 0.9. On a smooth road the moving-force DAF of
     * a simply supported beam stays at or a few per cent above 1 for speed
     * parameters alpha = v/(2 f1 L) below 0.1 (Fryba 1972, ch. 1; here
     * alpha <= 19.4/(2 x 2.41 x 50) = 0.08): the static influence line is flat
     * near its peak, so the free vibration riding on it adds to it within a
     * period. Road roughness and the sprung masses modulate the axle loads by
     * up to about +-25 % (this case's contact force_min is 0.77 of the static
     * axle load), but the bridge, low-pass at 2.41 Hz, responds to them around
     * the static load: a few per cent below 1 is possible on a class B road
     * (the study below sees 0.987), 10 % below would mean the lorry's weight
     * is not carried (wrong static loads, a sign error). */
    const char *const dafs[] = {"daf", "moment_daf", "shear_daf"};
    for (int k = 0; k < 3; k++)
        for (int s = 0; s < ns; s++) {
            const double m = at(J(j, dafs[k]), s), q = at(J(p95, dafs[k]), s);
            CHECK(isfinite(m) && m >= 0.9);
            CHECK(isfinite(q) && q >= 0.9);
        }
    /* Critical speeds v = f_j d / i (d = 5.5 m, i = 1..3) in the range, with
     * f_j from vbi modes. Modes 1 and 2 give 47.7, 23.9, 15.9 and 190.9,
     * 95.5, 63.6 km/h; modes 3 and up >= 143 km/h. So the range 10..70 holds
     * the three of mode 1 and the third harmonic of mode 2; mode 2 is
     * antisymmetric, zero at the DAF point (mid-span), so only mode 1's are
     * relevant there, ranked by relevance 1/i (vbi/resonance.h: one mode,
     * one spacing). */
    double f[10];
    const int nf = seed_frequencies(f, 10);
    CHECK_INT(nf, 10);
    crit_want want[32];
    int nw = 0, n_all = 0;
    for (int m = 0; m < nf; m++)
        for (int i = 1; i <= 3; i++) {
            const double kmh = f[m] * 5.5 / i * 3.6;
            n_all += kmh >= from && kmh <= to;
            if (kmh >= from && kmh <= to && m % 2 == 0 && nw < 32) {
                want[nw].mode = m + 1;
                want[nw].harmonic = i;
                want[nw].kmh = kmh;
                nw++;
            }
        }
    CHECK_INT(n_all, 4);
    CHECK_INT(nw, 3);
    int n_mode1 = 0;
    for (int a = 0; a < nw; a++)
        n_mode1 += want[a].mode == 1;
    CHECK_INT(n_mode1, 3);
    const cJSON *cs = J(j, "critical_speeds");
    CHECK_INT(cJSON_GetArraySize(cs), nw);
    for (int a = 0; a < nw && a < cJSON_GetArraySize(cs); a++) {
        const cJSON *c = cJSON_GetArrayItem(cs, a);
        CHECK_INT((long)num(c, "mode"), want[a].mode);
        CHECK_INT((long)num(c, "harmonic"), want[a].harmonic);
        CHECK(num(c, "spacing") == 5.5); /* |0 - 5.5| is exact */
        /* relevance 1/i: ratios of exact doubles (one mode, one spacing) */
        CHECK(num(c, "relevance") == 1.0 / want[a].harmonic);
        /* scan's eigensolution and vbi modes' solve the same pencil with
         * dsygvd; if their mode selection differs the eigenvalues still agree
         * to a few ulps times the conditioning, far below 1e-12 */
        CHECK_REL(num(c, "speed_kmh"), want[a].kmh, 1e-12);
    }
    cJSON_Delete(j);

    /* one realisation: no std/p95 objects */
    CHECK_INT(run("scan configs/seed.json " CHEAP_SETS " --speeds-kmh 60:80:10 --json"), 0);
    j = parse_out();
    if (j) {
        CHECK(J(j, "std") == NULL && J(j, "p95") == NULL);
        CHECK_INT(cJSON_GetArraySize(J(j, "speeds_kmh")), 3);
        cJSON_Delete(j);
    }
    /* TO not on the grid: FROM, FROM + STEP, ... up to the last <= TO */
    CHECK_INT(run("scan configs/seed.json " CHEAP_SETS " --speeds-kmh 60:75:7 --json"), 0);
    j = parse_out();
    if (j) {
        const cJSON *s2 = J(j, "speeds_kmh");
        CHECK_INT(cJSON_GetArraySize(s2), 3);
        CHECK_REL(at(s2, 2), 74, 1e-15); /* as above */
        cJSON_Delete(j);
    }
}

/* The scan's numbers against vbi run of the same case at that speed. Exact:
 * the scan builds one eigensolution and one road for all speeds, but
 * vbi_case_road_range makes the road's range independent of the speed (a
 * fixed 1 m margin while 2 v dt < 1 m, here 2 x 27.8 x 0.002 = 0.11 m), so
 * the road is run's road; realisation 0 keeps road.seed (vbi_road_seed_for(s,
 * 0) = s); the speed is FROM + i STEP in km/h times 1/3.6, which for integer
 * speeds is the same double as the config's speed_kmh times 1/3.6. Same
 * model, same road, same speed: the same computation, and both print
 * %.17g. */
static void check_scan_vs_run(const cJSON *scan, int s, double kmh)
{
    CHECK_INT(run("run configs/seed.json " CHEAP_SETS " --set analysis.speed_kmh=%g --json", kmh),
              0);
    cJSON *r = parse_out();
    if (!r)
        return;
    const cJSON *d = J(r, "deflection"), *m = J(r, "moment"), *sh = J(r, "shear");
    CHECK(at(J(scan, "daf"), s) == num(d, "daf"));
    CHECK(at(J(scan, "deflection_max"), s) == num(d, "dynamic_max"));
    CHECK(at(J(scan, "moment_daf"), s) == num(m, "daf"));
    CHECK(at(J(scan, "moment_max"), s) == num(m, "dynamic_max"));
    CHECK(at(J(scan, "shear_daf"), s) == num(sh, "daf"));
    CHECK(at(J(scan, "shear_max"), s) == num(sh, "support_max"));
    CHECK(at(J(scan, "acceleration_max"), s) == num(r, "acceleration_max"));
    const cJSON *fm = J(J(r, "contact"), "force_max");
    CHECK(at(J(scan, "contact_force_max"), s) == fmax(at(fm, 0), at(fm, 1)));
    if (at(J(scan, "daf"), s) != num(d, "daf"))
        fprintf(stderr, "scan at %g km/h: daf %.17g, run: %.17g\n", kmh, at(J(scan, "daf"), s),
                num(d, "daf"));
    cJSON_Delete(r);
}

static void test_scan_single_speed(void)
{
    CHECK_INT(run("scan configs/seed.json " CHEAP_SETS " --speeds-kmh 80:80:5 --json"), 0);
    cJSON *j = parse_out();
    if (j) {
        CHECK_INT(cJSON_GetArraySize(J(j, "speeds_kmh")), 1);
        check_scan_vs_run(j, 0, 80);
        cJSON_Delete(j);
    }
    /* and inside a longer scan, whose road is the same (see above) */
    CHECK_INT(run("scan configs/seed.json " CHEAP_SETS " --speeds-kmh 60:100:20 --json"), 0);
    j = parse_out();
    if (j) {
        check_scan_vs_run(j, 1, 80);
        check_scan_vs_run(j, 2, 100);
        cJSON_Delete(j);
    }
}

/* ---- 3. study and resume ---------------------------------------------------------- */

/* Sample quantile of type 7 (Hyndman & Fan 1996), written independently of
 * src/post/stats.c: h = (n - 1) q, x_(floor h) + (h - floor h)(next - it). */
static double p95_of(const double *x, int n)
{
    double s[16];
    for (int i = 0; i < n; i++)
        s[i] = x[i];
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++)
            if (s[b] < s[a]) {
                const double t = s[a];
                s[a] = s[b];
                s[b] = t;
            }
    const double h = (n - 1) * 0.95;
    const int lo = (int)floor(h);
    return lo + 1 < n ? s[lo] + (h - lo) * (s[lo + 1] - s[lo]) : s[lo];
}

static void test_study_stats(void)
{
    CHECK_INT(run("study %s --json --out %s/st", study_cfg, tmp), 0);
    cJSON *j = parse_out();
    if (!j)
        return;
    char path[300];
    snprintf(path, sizeof path, "%s/st/study_cases.csv", tmp);
    int cnt[STUDY_NJ];
    double v[STUDY_NJ * STUDY_NO];
    unsigned long long seeds[STUDY_NJ];
    CHECK_INT(read_log_seeds(path, STUDY_NJ, STUDY_NO, cnt, v, seeds), STUDY_NJ);
    for (int k = 0; k < STUDY_NJ; k++)
        CHECK_INT(cnt[k], 1);
    /* the log names each job's road seed: realisation r of every cell runs
     * on the seed derived from road.seed = 1, realisation 0 on 1 itself */
    for (int k = 0; k < STUDY_NJ; k++)
        CHECK(seeds[k] == vbi_road_seed_for(1, (uint64_t)(k % STUDY_R)));
    CHECK(seeds[0] == 1);
    snprintf(path, sizeof path, "%s/st/study_summary.csv", tmp);
    char *sum_file = slurp_dup(path);
    CHECK(sum_file != NULL && !strncmp(sum_file, "# vbi ", 6));
    char *sum = after_comments(sum_file);
    CHECK_INT((long)num(j, "evaluations"), STUDY_NJ);
    CHECK_INT((long)num(j, "realizations"), STUDY_R);
    CHECK_INT((long)num(j, "resumed"), 0);
    const char *const outs[STUDY_NO] = {"deflection.daf", "moment.daf"};
    const cJSON *cells = J(j, "cells");
    CHECK_INT(cJSON_GetArraySize(cells), STUDY_CELLS);
    /* the summary CSV: header, then one row per cell in the JSON's order */
    const char *row = sum ? strchr(sum, '\n') : NULL;
    static const char head[] =
        "analysis.speed_kmh,road.class,deflection.daf_n,deflection.daf_mean,";
    if (sum)
        CHECK(!strncmp(sum, head, sizeof head - 1));
    for (int cell = 0; cell < STUDY_CELLS && cell < cJSON_GetArraySize(cells); cell++) {
        const cJSON *c = cJSON_GetArrayItem(cells, cell);
        /* job = cell x R + realisation, the first axis varying slowest */
        const cJSON *vals = J(c, "values");
        CHECK(num(vals, "analysis.speed_kmh") == study_speeds[cell / 2]);
        const cJSON *cls = J(vals, "road.class");
        CHECK(cJSON_IsString(cls) && !strcmp(cls->valuestring, study_classes[cell % 2]));
        char *fields[32];
        int nfld = 0;
        char rowbuf[2048] = "";
        if (row && row[1]) {
            const char *e = strchr(row + 1, '\n');
            snprintf(rowbuf, sizeof rowbuf, "%.*s", e ? (int)(e - row - 1) : 0, row + 1);
            row = e;
            for (char *p = strtok(rowbuf, ","); p && nfld < 32; p = strtok(NULL, ","))
                fields[nfld++] = p;
        }
        CHECK_INT(nfld, 2 + 6 * STUDY_NO);
        if (nfld == 2 + 6 * STUDY_NO) {
            CHECK(strtod(fields[0], NULL) == study_speeds[cell / 2]);
            CHECK(!strcmp(fields[1], study_classes[cell % 2]));
        }
        for (int k = 0; k < STUDY_NO; k++) {
            const cJSON *s = J(J(c, "stats"), outs[k]);
            double x[STUDY_R], mean = 0, lo = INFINITY, hi = -INFINITY;
            for (int r = 0; r < STUDY_R; r++) {
                x[r] = v[(cell * STUDY_R + r) * STUDY_NO + k];
                mean += x[r];
                lo = fmin(lo, x[r]);
                hi = fmax(hi, x[r]);
            }
            mean /= STUDY_R;
            double ss = 0;
            for (int r = 0; r < STUDY_R; r++)
                ss += (x[r] - mean) * (x[r] - mean);
            const double sd = sqrt(ss / (STUDY_R - 1));
            CHECK_INT((long)num(s, "n"), STUDY_R);
            /* min and max are values of the rows: exact */
            CHECK(num(s, "min") == lo);
            CHECK(num(s, "max") == hi);
            /* mean and P95: summation order and the form of the linear
             * interpolation (a + h (b - a) or (1 - h) a + h b) may differ by
             * a few ulps; 2e-15 relative is 9 ulps at values near 1 */
            CHECK_REL(num(s, "mean"), mean, 2e-15);
            CHECK_REL(num(s, "p95"), p95_of(x, STUDY_R), 2e-15);
            /* the deviations (~0.03) lose two digits to cancellation against
             * values ~1, and the variance formula may carry a correction term:
             * 1e-12 relative is still far below any real difference */
            CHECK_REL(num(s, "std"), sd, 1e-12);
            /* study_summary.csv holds the same doubles (%.17g) */
            if (nfld == 2 + 6 * STUDY_NO) {
                const char *const key[6] = {"n", "mean", "std", "min", "max", "p95"};
                for (int q = 0; q < 6; q++)
                    CHECK(strtod(fields[2 + 6 * k + q], NULL) == num(s, key[q]));
            }
        }
    }
    /* Job 0 (60 km/h, class A, realisation 0, which keeps road.seed) is the
     * same case as vbi run with those values set: the same computation. */
    CHECK_INT(run("run %s --set analysis.speed_kmh=60 --set road.class=A --json", study_cfg), 0);
    cJSON *r = parse_out();
    if (r) {
        CHECK(v[0] == num(J(r, "deflection"), "daf"));
        CHECK(v[1] == num(J(r, "moment"), "daf"));
        cJSON_Delete(r);
    }
    /* Realisation i of a scan and of a study is the same road (seed
     * vbi_road_seed_for(road.seed, i), a speed-independent range), so a scan
     * of the study's base case (class B) with 3 realisations has, at 60 and
     * 100 km/h, the mean and P95 of the class-B cells: the same doubles. */
    CHECK_INT(run("scan %s --speeds-kmh 60:100:40 --realizations 3 --json", study_cfg), 0);
    cJSON *s = parse_out();
    if (s && cJSON_GetArraySize(cells) == STUDY_CELLS) {
        for (int k = 0; k < 2; k++) {
            const cJSON *st = J(J(cJSON_GetArrayItem(cells, 2 * k + 1), "stats"), "deflection.daf");
            CHECK(at(J(s, "daf"), k) == num(st, "mean"));
            CHECK(at(J(J(s, "p95"), "daf"), k) == num(st, "p95"));
            CHECK(at(J(J(s, "std"), "daf"), k) == num(st, "std"));
        }
    }
    cJSON_Delete(s);
    free(sum_file);
    cJSON_Delete(j);
}

/* Each of nj jobs exactly once in the log at PATH. */
static void check_log_complete(const char *path, long nj, int no)
{
    int *cnt = malloc(sizeof(int) * (size_t)nj);
    double *v = malloc(sizeof(double) * (size_t)(nj * no));
    if (!cnt || !v) {
        CHECK(0);
        free(cnt);
        free(v);
        return;
    }
    CHECK_INT(read_log(path, nj, no, cnt, v), nj);
    int once = 1;
    for (long j = 0; j < nj; j++)
        once &= cnt[j] == 1;
    CHECK(once);
    free(cnt);
    free(v);
}

static void test_study_resume_torn(void)
{
    /* the uninterrupted run */
    char *ref = run_stripped(1, "study %s --json --threads 2 --out %s/rt", study_cfg, tmp);
    char log[300], sum[300];
    snprintf(log, sizeof log, "%s/rt/study_cases.csv", tmp);
    snprintf(sum, sizeof sum, "%s/rt/study_summary.csv", tmp);
    char *ref_sum = slurp_dup(sum);
    /* a crash: the last 5 rows lost and the 6th from last torn */
    const long kept = cut_log(log, 5);
    CHECK_INT(kept, STUDY_NJ - 5);
    char *res = run_stripped(1, "study %s --json --threads 1 --resume --out %s/rt", study_cfg, tmp);
    cJSON *j = parse_out();
    if (j) {
        CHECK_INT((long)num(j, "resumed"), STUDY_NJ - 5); /* the torn row is run again */
        cJSON_Delete(j);
    }
    CHECK(same_text("study resumed after a torn log", ref, res));
    char *res_sum = slurp_dup(sum);
    CHECK(same_text("study_summary.csv resumed", ref_sum, res_sum));
    check_log_complete(log, STUDY_NJ, STUDY_NO);
    /* resuming a finished study runs nothing and says the same */
    char *again =
        run_stripped(1, "study %s --json --threads 2 --resume --out %s/rt", study_cfg, tmp);
    j = parse_out();
    if (j) {
        CHECK_INT((long)num(j, "resumed"), STUDY_NJ);
        cJSON_Delete(j);
    }
    CHECK(same_text("study resumed when complete", ref, again));
    check_log_complete(log, STUDY_NJ, STUDY_NO);
    free(ref);
    free(ref_sum);
    free(res);
    free(res_sum);
    free(again);
}

#define BIG_SETS                                                                          \
    "--set analysis.dt=0.001 --set road.approach_length=100 --set analysis.free_vibration=1"
#define BIG_NJ (7 * 3 * 6)
#define BIG_NO 3

static void test_study_resume_killed(void)
{
    char *ref = run_stripped(1, "study %s " BIG_SETS " --json --threads 2 --out %s/bigref",
                             big_cfg, tmp);
    char dir[300], log[400], errpath[300];
    snprintf(dir, sizeof dir, "%s/bigkill", tmp);
    snprintf(log, sizeof log, "%s/study_cases.csv", dir);
    snprintf(errpath, sizeof errpath, "%s/bigkill.err", tmp);
    /* start it in the background and SIGKILL it once a few rows are logged */
    const pid_t pid = fork();
    CHECK(pid >= 0);
    if (pid == 0) {
        const int fd = open("/dev/null", O_WRONLY), fe = open(errpath, O_WRONLY | O_CREAT, 0644);
        if (fd >= 0)
            dup2(fd, 1);
        if (fe >= 0)
            dup2(fe, 2);
        execl(cli(), cli(), "study", big_cfg, "--set", "analysis.dt=0.001", "--set",
              "road.approach_length=100", "--set", "analysis.free_vibration=1", "--json",
              "--threads", "2", "--out", dir, (char *)NULL);
        _exit(127);
    }
    if (pid < 0) {
        free(ref);
        return;
    }
    int status = 0, exited = 0;
    static int cnt[BIG_NJ];
    static double v[BIG_NJ * BIG_NO];
    long rows = 0;
    const struct timespec pause = {0, 2000000}; /* 2 ms */
    for (int i = 0; i < 10000 && !exited; i++) {
        if (waitpid(pid, &status, WNOHANG) == pid) {
            exited = 1;
            break;
        }
        rows = read_log(log, BIG_NJ, BIG_NO, cnt, v);
        if (rows >= 10)
            break;
        nanosleep(&pause, NULL);
    }
    if (!exited) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
    }
    /* it must have died by the signal, part way */
    CHECK(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    rows = read_log(log, BIG_NJ, BIG_NO, cnt, v);
    CHECK(rows >= 10 && rows < BIG_NJ);
    char *res = run_stripped(
        1, "study %s " BIG_SETS " --json --threads 2 --resume --out %s", big_cfg, dir);
    cJSON *j = parse_out();
    if (j) {
        CHECK_INT((long)num(j, "resumed"), rows);
        cJSON_Delete(j);
    }
    CHECK(same_text("study resumed after SIGKILL", ref, res));
    char p1[400], p2[400];
    snprintf(p1, sizeof p1, "%s/bigref/study_summary.csv", tmp);
    snprintf(p2, sizeof p2, "%s/study_summary.csv", dir);
    char *a = slurp_dup(p1), *b = slurp_dup(p2);
    CHECK(same_text("study_summary.csv after SIGKILL", a, b));
    check_log_complete(log, BIG_NJ, BIG_NO);
    free(a);
    free(b);
    free(ref);
    free(res);
}

static void test_study_resume_refused(void)
{
    CHECK_INT(run("study %s --out %s/rf", study_cfg, tmp), 0);
    char log[300];
    snprintf(log, sizeof log, "%s/rf/study_cases.csv", tmp);
    char *before = slurp_dup(log);
    /* another configuration: refused, the log left as it was */
    CHECK_INT(run("study %s --out %s/rf --resume --set bridge.EI=5.2e10 --json", study_cfg, tmp),
              2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "vbi: error: ");
    CHECK_STR_CONTAINS(err_buf, "study_cases.csv");
    CHECK_STR_CONTAINS(err_buf, "different study");
    CHECK(out_buf[0] == '\0');
    char *after = slurp_dup(log);
    CHECK(same_text("log after a refused resume", before, after));
    /* the log of a sobol analysis is not a study's */
    CHECK_INT(run("sobol %s --out %s/rf --resume", sobol_cfg, tmp), 2);
    CHECK_INT(lines(err_buf), 1);
    /* --resume without --out: usage */
    CHECK_INT(run("study %s --resume", study_cfg), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "--out");
    CHECK_INT(run("sobol %s --resume --json", sobol_cfg), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "--out");
    CHECK(out_buf[0] == '\0');
    /* nothing to resume */
    CHECK_INT(run("study %s --out %s/rf_empty --resume", study_cfg, tmp), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "nothing to resume");
    free(before);
    free(after);
}

/* Issue 16: every row of a case log carries a checksum of its text and the
 * log's fingerprint, so an edited value (or an `inf`) is refused on resume,
 * naming the line, instead of silently changing the summary. */
static void edit_row(const char *path, int line_no, const char *replacement)
{
    char *text = slurp_dup(path);
    CHECK(text != NULL);
    if (!text)
        return;
    char *p = text;
    for (int l = 1; l < line_no && p; l++) {
        p = strchr(p, '\n');
        p = p ? p + 1 : NULL;
    }
    CHECK(p != NULL);
    char *v = p ? strchr(p, ',') : NULL; /* past the job */
    v = v ? strchr(v + 1, ',') : NULL;     /* and its road seed: the first output value */
    CHECK(v != NULL);
    if (v) {
        char *end = strchr(v + 1, ',');
        FILE *f = fopen(path, "w");
        CHECK(f != NULL);
        if (f) {
            fprintf(f, "%.*s,%s%s", (int)(v - text), text, replacement, end);
            fclose(f);
        }
    }
    free(text);
}

static void check_resume_refused(const char *cmd, const char *cfg, const char *dir,
                                 const char *logname, int line_no, const char *replacement)
{
    CHECK_INT(run("%s %s --out %s", cmd, cfg, dir), 0);
    char log[400];
    snprintf(log, sizeof log, "%s/%s", dir, logname);
    edit_row(log, line_no, replacement);
    char *before = slurp_dup(log);
    CHECK_INT(run("%s %s --out %s --resume --json", cmd, cfg, dir), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, logname);
    char want[64];
    snprintf(want, sizeof want, "line %d does not verify", line_no);
    CHECK_STR_CONTAINS(err_buf, want);
    CHECK(out_buf[0] == '\0');
    char *after = slurp_dup(log);
    CHECK(same_text("log after a refused resume", before, after));
    free(before);
    free(after);
}

static void test_resume_checksum(void)
{
    char dir[300];
    snprintf(dir, sizeof dir, "%s/ck1", tmp);
    /* (line 1 is the "# vbi" line, line 2 the header) */
    check_resume_refused("study", study_cfg, dir, "study_cases.csv", 4, "1.2345");
    snprintf(dir, sizeof dir, "%s/ck2", tmp);
    check_resume_refused("study", study_cfg, dir, "study_cases.csv", 3, "inf");
    snprintf(dir, sizeof dir, "%s/ck3", tmp);
    check_resume_refused("sobol", sobol_cfg, dir, "sobol_cases.csv", 5, "-0.5");
    /* an unedited log still resumes */
    CHECK_INT(run("study %s --out %s/ck4", study_cfg, tmp), 0);
    CHECK_INT(run("study %s --out %s/ck4 --resume", study_cfg, tmp), 0);
}

/* "writing the result of job N failed" names the file and the system's
 * error: the log's append on a full device, and the scheduler's message. */
static int fail_done(void *user, long job, const double *outputs, vbi_error *err)
{
    (void)job;
    vbi_job_log *log = user;
    return vbi_job_log_append(log, job, outputs, err) != VBI_OK;
}

static void test_log_write_error(void)
{
    char dir[300];
    snprintf(dir, sizeof dir, "%s/wf", tmp);
    CHECK(mkdir(dir, 0700) == 0);
    const char *names[1] = {"deflection.daf"};
    unsigned char skip[2] = {0, 0};
    double res[2];
    long n_done;
    vbi_job_log log;
    vbi_error err;
    CHECK_INT(vbi_job_log_open(&log, dir, "cases.csv", 0x1234, 2, 1, names, 0, skip, res,
                               &n_done, &err),
              VBI_OK);
    fclose(log.f);
    log.f = fopen("/dev/full", "w"); /* every flush fails with ENOSPC */
    CHECK(log.f != NULL);
    if (!log.f)
        return;
    vbi_doc *doc;
    CHECK_INT(vbi_doc_load(study_cfg, &doc, &err), VBI_OK);
    vbi_case base;
    vbi_case_source src;
    CHECK_INT(vbi_doc_case_source(doc, &base, &src, &err), VBI_OK);
    vbi_job jobs[2];
    vbi_job_init(&jobs[0]);
    vbi_job_init(&jobs[1]);
    char out[1][VBI_OUTPUT_NAME_SIZE] = {"deflection.daf"};
    vbi_jobs_config cfg = {&src, jobs, 2, (const char(*)[VBI_OUTPUT_NAME_SIZE])out, 1,
                           NULL, NULL, NULL, 1, fail_done, &log, NULL, NULL};
    CHECK_INT(vbi_jobs_run(&cfg, res, &err), VBI_EIO);
    CHECK_STR_CONTAINS(err.msg, "writing the result of job 0 failed: ");
    CHECK_STR_CONTAINS(err.msg, "wf/cases.csv");
    CHECK_STR_CONTAINS(err.msg, strerror(ENOSPC));
    vbi_job_log_close(&log);
    vbi_case_free(&base);
    vbi_doc_destroy(doc);
}

/* Issue 16: an impossible scan speed is the option's fault: one line naming
 * --speeds (not the configuration's road, which the speed would overrun). */
static void test_scan_bad_speeds(void)
{
    CHECK_INT(run("scan %s --speeds 1e308:1e308:1", study_cfg), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "--speeds: ");
    CHECK(strstr(err_buf, "road") == NULL);
    CHECK_INT(run("scan %s --speeds-kmh 10:5000:10", study_cfg), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "--speeds-kmh: ");
}

/* ---- 4. sobol --------------------------------------------------------------------- */

/* A road profile file is named, not included: its contents are part of the
 * resume fingerprint, so editing it between runs refuses --resume instead of
 * mixing results of two roads. */
/* --set reaches a grid entry although its key contains dots: the longest
 * existing key wins ("study.grid" + "analysis.speed_kmh"). */
static void test_set_dotted_grid_key(void)
{
    CHECK_INT(run("study %s --json --set 'study.grid.analysis.speed_kmh=[80]'", study_cfg), 0);
    cJSON *j = parse_out();
    if (!j)
        return;
    const cJSON *cells = J(j, "cells");
    CHECK_INT(cJSON_GetArraySize(cells), 2); /* 1 speed x 2 classes */
    const cJSON *v = J(J(cJSON_GetArrayItem(cells, 0), "values"), "analysis.speed_kmh");
    CHECK(v && v->valuedouble == 80);
    cJSON_Delete(j);
}

static void test_study_resume_road_file(void)
{
    char dir[200], cfg[300], csv[300];
    snprintf(dir, sizeof dir, "%.150s/roadfile", tmp);
    CHECK(mkdir(dir, 0777) == 0);
    snprintf(cfg, sizeof cfg, "%s/case.json", dir);
    snprintf(csv, sizeof csv, "%s/road.csv", dir);
    write_file(csv, "x_m,elevation_m\n-20,0\n30,0\n31,0.02\n80,0.02\n");
    write_file(cfg,
               "{\"bridge\": {\"spans\": [50], \"EI\": 5.3e10, \"mass_per_length\": 3600},\n"
               " \"vehicle\": {\"axles\": [{\"x\": 0, \"mass\": 12500, \"tyre_k\": 3.5e6}]},\n"
               " \"road\": {\"file\": \"road.csv\", \"approach_length\": 10},\n"
               " \"analysis\": {\"speed_kmh\": 80, \"dt\": 0.002, \"free_vibration\": 0.2},\n"
               " \"study\": {\"grid\": {\"analysis.speed_kmh\": [60, 100]},\n"
               "           \"outputs\": [\"deflection.daf\"]}}\n");
    CHECK_INT(run("study %s --out %s/o --json", cfg, dir), 0);
    CHECK_INT(run("study %s --out %s/o --resume --json", cfg, dir), 0); /* unchanged: fine */
    write_file(csv, "x_m,elevation_m\n-20,0\n80,0\n");                /* a flat road now */
    CHECK_INT(run("study %s --out %s/o --resume --json", cfg, dir), 2);
    CHECK_STR_CONTAINS(err_buf, "different study");
    CHECK_INT(lines(err_buf), 1);
}

static void test_sobol_content(void)
{
    CHECK_INT(run("sobol %s --json --threads 2 --out %s/sb", sobol_cfg, tmp), 0);
    cJSON *j = parse_out();
    if (!j)
        return;
    CHECK_INT((long)num(j, "base_samples"), SOBOL_N);
    CHECK_INT((long)num(j, "evaluations"), SOBOL_N * (SOBOL_K + 2));
    CHECK_INT(cJSON_GetArraySize(J(j, "parameters")), SOBOL_K);
    const char *const outs[SOBOL_NO] = {"deflection.daf", "moment.dynamic_max"};
    const char *const params[SOBOL_K] = {"analysis.speed_kmh", "bridge.damping.ratio",
                                         "fatigue.gamma_Mf"};
    const char *const arrs[4] = {"S1", "ST", "S1_conf", "ST_conf"};
    const cJSON *o = J(j, "outputs");
    CHECK_INT(cJSON_GetArraySize(o), SOBOL_NO);
    for (int q = 0; q < SOBOL_NO; q++) {
        const cJSON *oq = J(o, outs[q]);
        for (int a = 0; a < 4; a++) {
            CHECK_INT(cJSON_GetArraySize(J(oq, arrs[a])), SOBOL_K);
            for (int i = 0; i < SOBOL_K; i++)
                CHECK(isfinite(at(J(oq, arrs[a]), i)));
        }
        /* The inert parameter (index 2): f(A_B^3) = f(A) bit for bit (its
         * value never reaches these outputs and every run is deterministic),
         * so every difference in the estimators is exactly 0 and so are S1,
         * ST and, over the bootstrap resamples, their half-widths: tolerance
         * 0. */
        CHECK(at(J(oq, "ST"), 2) == 0.0);
        CHECK(at(J(oq, "S1"), 2) == 0.0);
        CHECK(at(J(oq, "ST_conf"), 2) == 0.0);
        CHECK(at(J(oq, "S1_conf"), 2) == 0.0);
        /* and the speed, which drives the DAF and the peak moment over
         * 40..120 km/h, is not: its ST is ~1 here (a fixed design, so this
         * is a deterministic number, not a random draw); 0.3 only says "a
         * real share of the variance" */
        CHECK(at(J(oq, "ST"), 0) > 0.3);
        CHECK(num(oq, "variance") > 0);
    }
    /* why ST = 0: in the log, the rows of A_B^3 (jobs 4N..5N-1) repeat those
     * of A (jobs 0..N-1) exactly */
    char path[300];
    snprintf(path, sizeof path, "%s/sb/sobol_cases.csv", tmp);
    static int cnt[SOBOL_NJ];
    static double v[SOBOL_NJ * SOBOL_NO];
    CHECK_INT(read_log(path, SOBOL_NJ, SOBOL_NO, cnt, v), SOBOL_NJ);
    for (int r = 0; r < SOBOL_N; r++)
        for (int q = 0; q < SOBOL_NO; q++)
            CHECK(v[((2 + 2) * SOBOL_N + r) * SOBOL_NO + q] == v[r * SOBOL_NO + q]);
    /* sobol_indices.csv: k x outputs rows, the JSON's doubles */
    snprintf(path, sizeof path, "%s/sb/sobol_indices.csv", tmp);
    char *csv_file = slurp_dup(path);
    CHECK(csv_file != NULL);
    char *csv = after_comments(csv_file);
    if (csv) {
        CHECK(csv != csv_file); /* a "#" line first */
        CHECK_INT(lines(csv), 1 + SOBOL_K * SOBOL_NO);
        static const char head[] = "output,parameter,S1,S1_conf,ST,ST_conf\n";
        CHECK(!strncmp(csv, head, sizeof head - 1));
        char *p = strchr(csv, '\n');
        for (int q = 0; q < SOBOL_NO; q++)
            for (int i = 0; i < SOBOL_K && p && p[1]; i++) {
                char *line = p + 1;
                p = strchr(line, '\n');
                if (p)
                    *p = '\0';
                char *f[8];
                int nfld = 0;
                for (char *t = strtok(line, ","); t && nfld < 8; t = strtok(NULL, ","))
                    f[nfld++] = t;
                CHECK_INT(nfld, 6);
                if (nfld != 6)
                    continue;
                CHECK(!strcmp(f[0], outs[q]));
                CHECK(!strcmp(f[1], params[i]));
                const cJSON *oq = J(o, outs[q]);
                CHECK(strtod(f[2], NULL) == at(J(oq, "S1"), i));
                CHECK(strtod(f[3], NULL) == at(J(oq, "S1_conf"), i));
                CHECK(strtod(f[4], NULL) == at(J(oq, "ST"), i));
                CHECK(strtod(f[5], NULL) == at(J(oq, "ST_conf"), i));
            }
        free(csv_file);
    }
    cJSON_Delete(j);

    /* an output that is NaN for these runs (fatigue without bridge.section):
     * refused, naming the output */
    CHECK_INT(run("sobol %s --json", sobol_nan_cfg), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "fatigue.cycles");
    CHECK_STR_CONTAINS(err_buf, "sobol.outputs.1");
    CHECK_STR_CONTAINS(err_buf, "is null in run 0: fatigue and stress results need bridge.section");
    CHECK(out_buf[0] == '\0');
    /* the seed case's up deflection has no static extreme (a simply
     * supported span under downward loads only deflects down), so its DAF
     * is null (SPEC section 2): the message says that, not fatigue */
    char sob[600];
    snprintf(sob, sizeof sob,
             "{\"parameters\": [{\"path\": \"analysis.speed_kmh\", \"min\": 40, \"max\": 120}],"
             " \"base_samples\": 2, \"seed\": 7, \"bootstrap\": 0,"
             " \"outputs\": [\"deflection.up.daf\"]}");
    CHECK_INT(run("sobol configs/seed.json --set 'sobol=%s' --set road.class=smooth "
                  "--set analysis.dt=0.005 --json",
                  sob),
              2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "sobol.outputs.0: \"deflection.up.daf\" is null in run 0: a DAF "
                                "is null when the static response of its sign has no extreme");
    CHECK(strstr(err_buf, "fatigue") == NULL);
}

static void test_sobol_resume(void)
{
    char *ref = run_stripped(1, "sobol %s --json --threads 2 --out %s/sr", sobol_cfg, tmp);
    char log[300], ind[300];
    snprintf(log, sizeof log, "%s/sr/sobol_cases.csv", tmp);
    snprintf(ind, sizeof ind, "%s/sr/sobol_indices.csv", tmp);
    char *ref_ind = slurp_dup(ind);
    CHECK_INT(cut_log(log, 7), SOBOL_NJ - 7);
    char *res = run_stripped(1, "sobol %s --json --threads 1 --resume --out %s/sr", sobol_cfg, tmp);
    cJSON *j = parse_out();
    if (j) {
        CHECK_INT((long)num(j, "resumed"), SOBOL_NJ - 7);
        cJSON_Delete(j);
    }
    CHECK(same_text("sobol resumed", ref, res));
    char *res_ind = slurp_dup(ind);
    CHECK(same_text("sobol_indices.csv resumed", ref_ind, res_ind));
    check_log_complete(log, SOBOL_NJ, SOBOL_NO);
    /* another configuration is refused */
    CHECK_INT(run("sobol %s --out %s/sr --resume --set bridge.EI=5.2e10", sobol_cfg, tmp), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "different study");
    free(ref);
    free(ref_ind);
    free(res);
    free(res_ind);
}

/* ---- 5. codes --------------------------------------------------------------------- */

static void test_codes(void)
{
    CHECK_INT(run("run configs/seed.json --json"), 0);
    cJSON *r = parse_out();
    CHECK_INT(run("codes configs/seed.json --json"), 0);
    cJSON *c = parse_out();
    double f[1];
    CHECK_INT(seed_frequencies(f, 1), 1);
    if (!r || !c) {
        cJSON_Delete(r);
        cJSON_Delete(c);
        return;
    }
    /* the same case through the same vbi_run: the same doubles */
    const double dd = num(J(r, "deflection"), "daf"), md = num(J(r, "moment"), "daf");
    const double daf = num(c, "computed_daf");
    CHECK(num(c, "deflection_daf") == dd);
    CHECK(num(c, "moment_daf") == md);
    CHECK(daf == fmax(dd, md));
    CHECK(num(c, "span_length") == 50.0);
    CHECK_INT((long)num(c, "axles"), 2);
    /* f1 of the run's eigensolution against vbi modes: the same pencil, see
     * test_scan_content for the 1e-12 */
    const double f1 = num(c, "frequency_hz");
    CHECK_REL(f1, f[0], 1e-12);
    /* each factor by its formula; the same few operations in double, so
     * 1e-15 relative (4 ulps) covers any difference in their order */
    struct {
        const char *id;
        double factor;
    } want[] = {
        {"aashto_lrfd_im", 1.33},
        {"aashto_std", 1.0 + 50.0 / (50.0 / 0.3048 + 125.0)}, /* L_ft = 164.04 ft: no cap */
        {"csa_s6", 1.30},                                     /* two axles */
        {"jtg_d60", 1.0 + 0.1767 * log(f[0]) - 0.0157},       /* 1.5 <= f1 <= 14 Hz */
    };
    const cJSON *rows = J(c, "codes");
    for (size_t w = 0; w < sizeof want / sizeof *want; w++) {
        const cJSON *row = NULL;
        for (int i = 0; i < cJSON_GetArraySize(rows); i++) {
            const cJSON *id = J(cJSON_GetArrayItem(rows, i), "id");
            if (cJSON_IsString(id) && !strcmp(id->valuestring, want[w].id))
                row = cJSON_GetArrayItem(rows, i);
        }
        CHECK(row != NULL);
        if (!row)
            continue;
        /* jtg: d(factor) = 0.1767 df/f, so the 1e-12 allowed between the two
         * f1 moves the factor by < 2e-13 of itself; 1e-12 covers it */
        CHECK_REL(num(row, "factor"), want[w].factor, w == 3 ? 1e-12 : 1e-15);
        CHECK(cJSON_IsTrue(J(row, "applicable")));
    }
    /* every row: difference = factor - computed DAF (the same doubles, so
     * exactly), and for applicable rows the verdict follows its sign */
    CHECK(cJSON_GetArraySize(rows) >= 4);
    for (int i = 0; i < cJSON_GetArraySize(rows); i++) {
        const cJSON *row = cJSON_GetArrayItem(rows, i);
        const double diff = num(row, "difference");
        CHECK(diff == num(row, "factor") - daf);
        const cJSON *verdict = J(row, "verdict");
        CHECK(cJSON_IsString(verdict));
        if (!cJSON_IsString(verdict))
            continue;
        if (cJSON_IsTrue(J(row, "applicable")))
            CHECK(!strcmp(verdict->valuestring, diff >= 0 ? "conservative" : "unconservative"));
        else
            CHECK(!strcmp(verdict->valuestring, "not compared"));
    }
    cJSON_Delete(r);
    cJSON_Delete(c);
}

/* ---- 6. rainflow ------------------------------------------------------------------ */

static void test_rainflow(void)
{
    /* ASTM E1049-85 (2017) Fig. 6 / §5.4.4 example, as the middle column;
     * the last (default) column is another history. */
    char path[300];
    snprintf(path, sizeof path, "%s/astm.csv", tmp);
    write_file(path, "# ASTM E1049 rainflow example\n"
                     "t_s, stress_MPa, other\n"
                     "0,-2,0\n1,1,2\n2,-3,0\n3,5,2\n4,-1,0\n5,3,2\n6,-4,0\n7,4,2\n8,-2,0\n");
    CHECK_INT(run("rainflow %s --column stress_MPa --json", path), 0);
    cJSON *j = parse_out();
    if (j) {
        const cJSON *col = J(j, "column");
        CHECK(cJSON_IsString(col) && !strcmp(col->valuestring, "stress_MPa"));
        CHECK_INT((long)num(j, "samples"), 9);
        /* aggregated by range: 3 -> 0.5, 4 -> 1.5, 6 -> 0.5, 8 -> 1.0, 9 -> 0.5.
         * Ranges are differences of small integers and counts sums of halves:
         * exact in binary. */
        const double range[5] = {3, 4, 6, 8, 9}, want[5] = {0.5, 1.5, 0.5, 1.0, 0.5};
        double got[5] = {0, 0, 0, 0, 0};
        int other = 0;
        const cJSON *cy = J(j, "cycles");
        for (int i = 0; i < cJSON_GetArraySize(cy); i++) {
            const cJSON *c = cJSON_GetArrayItem(cy, i);
            int k = 0;
            while (k < 5 && range[k] != num(c, "range"))
                k++;
            if (k < 5)
                got[k] += num(c, "count");
            else
                other++;
        }
        CHECK_INT(other, 0);
        for (int k = 0; k < 5; k++)
            CHECK(got[k] == want[k]);
        CHECK(num(j, "total") == 4.0);
        cJSON_Delete(j);
    }
    /* without --column: the last column, 0,2,0,... = 4 cycles of range 2 */
    CHECK_INT(run("rainflow %s --json", path), 0);
    j = parse_out();
    if (j) {
        const cJSON *col = J(j, "column");
        CHECK(cJSON_IsString(col) && !strcmp(col->valuestring, "other"));
        const cJSON *cy = J(j, "cycles");
        double total = 0;
        for (int i = 0; i < cJSON_GetArraySize(cy); i++) {
            CHECK(num(cJSON_GetArrayItem(cy, i), "range") == 2.0);
            total += num(cJSON_GetArrayItem(cy, i), "count");
        }
        CHECK(total == 4.0);
        CHECK(num(j, "total") == 4.0);
        cJSON_Delete(j);
    }
}

static void test_rainflow_errors(void)
{
    char good[300], bad[300], empty[300], hdr[300], shortrow[300];
    snprintf(good, sizeof good, "%s/rf_good.csv", tmp);
    snprintf(bad, sizeof bad, "%s/rf_bad.csv", tmp);
    snprintf(empty, sizeof empty, "%s/rf_empty.csv", tmp);
    snprintf(hdr, sizeof hdr, "%s/rf_header_only.csv", tmp);
    snprintf(shortrow, sizeof shortrow, "%s/rf_short.csv", tmp);
    write_file(good, "t_s,s\n0,1\n1,-1\n2,1\n");
    write_file(bad, "t_s,s\n0,1\n1,-1\n2,1.5x\n3,1\n");
    write_file(empty, "");
    write_file(hdr, "t_s,s\n");
    write_file(shortrow, "t_s,a,b\n0,1,2\n1,3\n");
    /* a missing column: the file and line 1 (the header) */
    CHECK_INT(run("rainflow %s --column nope --json", good), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "rf_good.csv:1:");
    CHECK_STR_CONTAINS(err_buf, "nope");
    CHECK(out_buf[0] == '\0');
    /* not a number: file and line 4 */
    CHECK_INT(run("rainflow %s --json", bad), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "rf_bad.csv:4:");
    CHECK_STR_CONTAINS(err_buf, "1.5x");
    CHECK(out_buf[0] == '\0');
    /* an empty file, a header without values */
    CHECK_INT(run("rainflow %s --json", empty), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "rf_empty.csv");
    CHECK(out_buf[0] == '\0');
    CHECK_INT(run("rainflow %s", hdr), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "rf_header_only.csv");
    /* a row without the column: file and line 3 */
    CHECK_INT(run("rainflow %s --column b", shortrow), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "rf_short.csv:3:");
    /* a missing file */
    CHECK_INT(run("rainflow %s/no_such.csv", tmp), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "no_such.csv");
}

/* ---- 7. resonance ------------------------------------------------------------------ */

/* Closed forms of the relevance (resonance.h): for a uniform simply
 * supported span, mode j is phi_j = sqrt(2/(m L)) sin(j pi x / L) when mass
 * normalised, so at mid-span w_1 = |phi_1(L/2)| max|phi_1| / (xi_1
 * omega_1^2) = 2 / (m L xi_1 omega_1^2), and the even modes are zero there:
 * weight 0. Rayleigh damping fixed on modes 1 and 2 gives xi_1 = 0.02. */
static void test_resonance_modes(void)
{
    const double L = 50, EI = 5.3e10, m = 3600;
    vbi_bridge_params p;
    memset(&p, 0, sizeof p);
    p.n_spans = 1;
    p.elements_per_span = 40;
    p.span_length[0] = L;
    p.EI[0] = EI;
    p.mass_per_length[0] = m;
    p.damping_ratio[0] = p.damping_ratio[1] = 0.02;
    p.damping_modes[0] = 1;
    p.damping_modes[1] = 2;
    vbi_bridge *b = NULL;
    vbi_modes *md = NULL;
    CHECK_INT(vbi_bridge_create(&p, &b, NULL), VBI_OK);
    CHECK_INT(vbi_modal_solve(b, 4, 0, &md, NULL), VBI_OK);
    if (!b || !md)
        return;
    CHECK_INT(vbi_bridge_set_damping(b, md->omega[0], md->omega[1], 0.02, 0.02, NULL), VBI_OK);
    vbi_resonance_mode rm[4];
    vbi_resonance_modes(b, md, 4, L / 2, 0, rm);
    /* f_1 = (pi / (2 L^2)) sqrt(EI / m) = 2.41083 Hz; 40 cubic elements
     * are within 1e-6 of it (test_beam's convergence) */
    const double pi = 3.14159265358979323846;
    CHECK_REL(rm[0].f_hz, pi / (2 * L * L) * sqrt(EI / m), 1e-6);
    /* the Rayleigh constants hit 0.02 on mode 1: a few roundings */
    CHECK_NEAR(rm[0].xi, 0.02, 1e-14);
    const double w1 = 2 / (m * L * 0.02 * (2 * pi * rm[0].f_hz) * (2 * pi * rm[0].f_hz));
    /* the FE mode shape at a node: O(h^4), (1/40)^4 = 4e-7; 1e-5 leaves room
     * for the mass normalisation of the discrete vector */
    CHECK_REL(rm[0].weight, w1, 1e-5);
    /* modes 2 and 4 are antisymmetric: zero at mid-span up to rounding of
     * the eigenvector (1e-10 of mode 1's weight is far below any relevance
     * threshold, far above rounding) */
    CHECK(rm[1].weight <= 1e-10 * rm[0].weight);
    CHECK(rm[3].weight <= 1e-10 * rm[0].weight);
    /* mode 3 is not: 2 / (m L xi_3 omega_3^2) too (its shape error is
     * (3)^4 times mode 1's at the same mesh: 1e-4) */
    const double w3 = 2 / (m * L * rm[2].xi * (2 * pi * rm[2].f_hz) * (2 * pi * rm[2].f_hz));
    CHECK_REL(rm[2].weight, w3, 1e-4);
    vbi_modes_destroy(md);
    vbi_bridge_destroy(b);
}

/* Hand-made modes and spacings, relevance by the formula of resonance.h:
 * w = 3, 0 (a mode zero at the point), 0.75; P = 5e4 at 1.35 m and 1e5 at
 * 4.2 m. (j, d, i) -> (w_j / 3) (P_d / 1e5) / i:
 *   mode 1, 4.2 m: 1, 1/2, 1/3      mode 1, 1.35 m: 1/2, 1/4, 1/6
 *   mode 3, 4.2 m: 1/4, 1/8, 1/12   mode 3, 1.35 m: 1/8, 1/16, (1/24 < 0.05)
 * so 11 relevant critical speeds f_j d / i, none of mode 2. */
static const vbi_resonance_mode HAND_MODES[3] = {
    {2.4, 0.02, 3.0}, {9.6, 0.02, 0.0}, {21.6, 0.025, 0.75}};
static const vbi_spacing HAND_SPACINGS[2] = {{1.35, 5e4}, {4.2, 1e5}};

static void test_critical_speeds_relevant(void)
{
    vbi_critical_speed cs[64];
    const int n = vbi_critical_speeds_relevant(HAND_MODES, 3, HAND_SPACINGS, 2, cs, 64);
    CHECK_INT(n, 11);
    static const struct {
        int mode;
        double d;
        int i;
        double rel;
    } want[11] = {{1, 4.2, 1, 1.0},         {1, 1.35, 1, 0.5},       {1, 4.2, 2, 0.5},
                  {1, 4.2, 3, 1.0 / 3},     {1, 1.35, 2, 0.25},      {3, 4.2, 1, 0.25},
                  {1, 1.35, 3, 1.0 / 6},    {3, 1.35, 1, 0.125},     {3, 4.2, 2, 0.125},
                  {3, 4.2, 3, 1.0 / 12},    {3, 1.35, 2, 1.0 / 16}};
    /* sorted by relevance, ties by speed: 1.35 x 2.4 = 3.24 m/s before
     * 4.2 x 2.4 / 2 = 5.04; 2.4 x 1.35 / 2 = 1.62 before 21.6 x 4.2 = 90.72;
     * 21.6 x 1.35 = 29.16 before 21.6 x 4.2 / 2 = 45.36 */
    for (int k = 0; k < n && k < 11; k++) {
        CHECK_INT(cs[k].mode, want[k].mode);
        CHECK_INT(cs[k].harmonic, want[k].i);
        CHECK(cs[k].spacing == want[k].d);
        /* two divisions and a product: 1e-15 */
        CHECK_NEAR(cs[k].relevance, want[k].rel, 1e-15);
        const double f = HAND_MODES[want[k].mode - 1].f_hz;
        CHECK_REL(cs[k].speed, f * want[k].d / want[k].i, 1e-15);
    }
    /* room for fewer: no more than max written */
    CHECK_INT(vbi_critical_speeds_relevant(HAND_MODES, 3, HAND_SPACINGS, 2, cs, 5), 5);
    CHECK_INT(vbi_critical_speeds_relevant(HAND_MODES, 3, HAND_SPACINGS, 0, cs, 64), 0);
}

/* R = max relevance x 2 xi / sqrt((1 - r^2)^2 + (2 xi r)^2) (resonance.h)
 * on the hand-made modes above. */
static void test_resonance_risk_at(void)
{
    const vbi_resonance_mode *m = HAND_MODES;
    const vbi_spacing *s = HAND_SPACINGS;
    /* at v_c of (mode 1, 4.2 m, 1): r = 1, the factor is 1, relevance 1 */
    CHECK_NEAR(vbi_resonance_risk_at(m, 3, s, 2, 2.4 * 4.2), 1.0, 1e-15);
    /* at v_c of (mode 3, 4.2 m, 1) = 90.72 m/s: its relevance 1/4; the
     * others are far from resonance there (mode 1 at 4.2 m: r = 9, 1 x 0.04
     * / 80 = 5e-4; mode 3 at 1.35 m: r = 3.1, 1/8 x 0.0058) */
    CHECK_NEAR(vbi_resonance_risk_at(m, 3, s, 2, 21.6 * 4.2), 0.25, 1e-15);
    /* at 0.9 v_c of (mode 1, 4.2 m, 1): r = 0.9, 2 (0.02) / sqrt(0.19^2 +
     * 0.036^2) = 0.04 / 0.193380 = 0.206846 by hand; the next largest term is
     * mode 3 at 1.35 m, i = 2 (r = 0.622): 1/16 x 0.0814 = 0.005 */
    const double got = vbi_resonance_risk_at(m, 3, s, 2, 0.9 * 2.4 * 4.2);
    CHECK_REL(got, 0.04 / sqrt(0.19 * 0.19 + 0.036 * 0.036), 1e-12); /* r to a few ulps */
    CHECK_NEAR(got, 0.206846, 1e-6);                                 /* the hand value */
    /* a mode of weight 0 is not a resonance: at mode 2's would-be v_c
     * (9.6 x 4.2 = 40.32 m/s) R is that of the others, far below 1 */
    CHECK(vbi_resonance_risk_at(m, 3, s, 2, 9.6 * 4.2) < 0.1);
    /* one axle (no spacing) or no relevant mode: NaN */
    CHECK(isnan(vbi_resonance_risk_at(m, 3, s, 0, 20.0)));
    const vbi_resonance_mode zero[1] = {{2.4, 0.02, 0.0}};
    CHECK(isnan(vbi_resonance_risk_at(zero, 1, s, 2, 20.0)));
}

/* P_d (resonance.h): the sum over axle pairs d apart (to 1 mm) of the
 * smaller static load. Axles at 0, 1.35, 5.5, 6.85 m with 60, 80, 100,
 * 90 kN: pairs 1.35 (60, and 5.5-6.85: 90) = 150 kN, 4.15 (80), 5.5 (0-5.5:
 * 60, 1.35-6.85: 80) = 140, 6.85 (60). */
static void test_spacing_loads(void)
{
    static vbi_vehicle_params v; /* large; only the axle positions matter */
    memset(&v, 0, sizeof v);
    v.n_axles = 4;
    const double x[4] = {0, 1.35, 5.5, 6.85}, load[4] = {6e4, 8e4, 1e5, 9e4};
    for (int a = 0; a < 4; a++)
        v.axles[a].x = x[a];
    CHECK_INT(vbi_vehicle_spacings_bound(&v), 6);
    vbi_spacing sp[6];
    const int n = vbi_vehicle_spacing_loads(&v, load, sp, 6);
    CHECK_INT(n, 4);
    const double d[4] = {1.35, 4.15, 5.5, 6.85}, P[4] = {1.5e5, 8e4, 1.4e5, 6e4};
    for (int k = 0; k < n && k < 4; k++) {
        /* differences of decimal positions under 10 m: 1e-12 m */
        CHECK_NEAR(sp[k].d, d[k], 1e-12);
        CHECK(sp[k].load == P[k]); /* sums of integers in N: exact */
    }
    /* one axle: no spacing */
    v.n_axles = 1;
    CHECK_INT(vbi_vehicle_spacing_loads(&v, load, sp, 6), 0);
}

int main(void)
{
    if (!mkdtemp(tmp)) {
        perror("mkdtemp");
        return 1;
    }
    write_configs();
    RUN(test_scan_threads);
    RUN(test_scan_setup_errors);
    RUN(test_scan_alloc_failure);
    RUN(test_study_threads);
    RUN(test_sobol_threads);
    RUN(test_scan_content);
    RUN(test_scan_single_speed);
    RUN(test_study_stats);
    RUN(test_study_resume_torn);
    RUN(test_study_resume_killed);
    RUN(test_study_resume_refused);
    RUN(test_resume_checksum);
    RUN(test_log_write_error);
    RUN(test_scan_bad_speeds);
    RUN(test_study_resume_road_file);
    RUN(test_set_dotted_grid_key);
    RUN(test_sobol_content);
    RUN(test_sobol_resume);
    RUN(test_codes);
    RUN(test_rainflow);
    RUN(test_rainflow_errors);
    RUN(test_resonance_modes);
    RUN(test_critical_speeds_relevant);
    RUN(test_resonance_risk_at);
    RUN(test_spacing_loads);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return harness_finish();
}
