/* The command line end to end: exit statuses, one-line messages naming file
 * and key path (the whole bad-config corpus), --json purity, --out files. */
#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"

static const char *cli(void)
{
    const char *c = getenv("VBI_CLI");
    return c ? c : "build/vbi";
}

static char out_buf[1 << 20], err_buf[1 << 16];

static char *slurp(const char *path, char *buf, size_t size)
{
    FILE *f = fopen(path, "rb");
    size_t n = 0;
    if (f) {
        n = fread(buf, 1, size - 1, f);
        fclose(f);
    }
    buf[n] = '\0';
    return buf;
}

/* This run's private scratch directory (mkdtemp), so that two test runs at
 * once -- two clones, two worktrees -- never share a file. */
static char scratch[256];

/* Run "vbi ARGS", capture stdout and stderr; return the exit status. */
static int run(const char *args)
{
    char cmd[4096], out_path[300], err_path[300];
    snprintf(out_path, sizeof out_path, "%s/stdout", scratch);
    snprintf(err_path, sizeof err_path, "%s/stderr", scratch);
    snprintf(cmd, sizeof cmd, "%s %s >%s 2>%s", cli(), args, out_path, err_path);
    const int st = system(cmd);
    slurp(out_path, out_buf, sizeof out_buf);
    slurp(err_path, err_buf, sizeof err_buf);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

static void test_bad_corpus(void)
{
    FILE *m = fopen("tests/config_bad/MANIFEST", "r");
    CHECK(m != NULL);
    if (!m)
        return;
    char file[256], where[256];
    int status, n = 0;
    while (fscanf(m, "%255s %d %255s", file, &status, where) == 3) {
        char args[600];
        snprintf(args, sizeof args, "run tests/config_bad/%s", file);
        const int rc = run(args);
        if (rc != status || lines(err_buf) != 1 || !strstr(err_buf, file) ||
            (strcmp(where, "-") != 0 && !strstr(err_buf, where)) || out_buf[0])
            fprintf(stderr, "corpus %s: exit %d (want %d), stderr: %s", file, rc, status,
                    err_buf);
        CHECK_INT(rc, status);
        CHECK_INT(lines(err_buf), 1);
        CHECK_STR_CONTAINS(err_buf, "vbi: error: ");
        CHECK_STR_CONTAINS(err_buf, file);
        if (strcmp(where, "-") != 0)
            CHECK_STR_CONTAINS(err_buf, where);
        CHECK(out_buf[0] == '\0'); /* nothing on stdout */
        n++;
    }
    fclose(m);
    CHECK(n >= 30);
}

static void test_usage_errors(void)
{
    CHECK_INT(run(""), 2);
    CHECK_INT(run("frobnicate"), 2);
    CHECK_STR_CONTAINS(err_buf, "unknown command");
    CHECK_INT(run("run --frobnicate"), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_INT(run("run --count 3"), 2); /* an option of another command */
    CHECK_INT(run("modes"), 2);         /* needs a CONFIG */
    CHECK_INT(run("run configs/seed.json configs/seed.json"), 2);
    CHECK_INT(run("run /nonexistent/case.json"), 2);
    CHECK_STR_CONTAINS(err_buf, "/nonexistent/case.json");
    CHECK_INT(lines(err_buf), 1);
    CHECK_INT(run("run configs"), 2); /* a directory */
    CHECK_INT(lines(err_buf), 1);
    CHECK_INT(run("modes configs/seed.json --count 0"), 2);
    CHECK_INT(run("modes configs/seed.json --count 100000"), 2);
    CHECK_STR_CONTAINS(err_buf, "--count");
    CHECK_INT(run("converge configs/seed.json --modes 5:2"), 2);
    CHECK_INT(run("scan configs/seed.json --speeds-kmh 20:10:5"), 2);
    CHECK_INT(run("--version"), 0);
    CHECK_STR_CONTAINS(out_buf, "vbi ");
    CHECK_INT(run("help run"), 0);
    CHECK_STR_CONTAINS(out_buf, "usage: vbi run");
}

static void test_set_errors(void)
{
    CHECK_INT(run("run --set bridge.EI=-5"), 2);
    CHECK_STR_CONTAINS(err_buf, "--set: bridge.EI: ");
    CHECK_STR_CONTAINS(err_buf, "(got -5)");
    CHECK_INT(lines(err_buf), 1);
    CHECK_INT(run("run --set vehicle.axles.7.x=1"), 2);
    CHECK_STR_CONTAINS(err_buf, "vehicle.axles");
    CHECK_INT(run("run --set road.class=Q"), 2);
    CHECK_STR_CONTAINS(err_buf, "road.class");
    CHECK_INT(run("run --set analysis.solvr=fem"), 2);
    CHECK_STR_CONTAINS(err_buf, "did you mean \"solver\"");
    CHECK_INT(run("run --set noequals"), 2);
}

static void test_json_output(void)
{
    /* stdout is one JSON document and nothing else; values match the
     * table's meaning (DAF = dynamic / static). */
    CHECK_INT(run("run --json --set road.class=smooth --set analysis.free_vibration=0.5"), 0);
    CHECK(err_buf[0] == '\0');
    const char *end = NULL;
    cJSON *j = cJSON_ParseWithOpts(out_buf, &end, 1);
    CHECK(j != NULL);
    if (!j)
        return;
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(j, "deflection");
    const double dyn = cJSON_GetObjectItemCaseSensitive(d, "dynamic_max")->valuedouble;
    const double sta = cJSON_GetObjectItemCaseSensitive(d, "static_max")->valuedouble;
    const double daf = cJSON_GetObjectItemCaseSensitive(d, "daf")->valuedouble;
    /* the three are printed with %.17g, so the ratio holds to a few ulps */
    CHECK_REL(daf, dyn / sta, 1e-15);
    /* SPEC §6: about 12 mm static mid-span deflection under the lorry */
    CHECK(sta > 0.0110 && sta < 0.0125);
    CHECK(cJSON_IsString(cJSON_GetObjectItemCaseSensitive(j, "solver")));
    CHECK(cJSON_IsArray(cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(j, "bridge"), "frequencies_hz")));
    CHECK(cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(j, "timing")));
    cJSON_Delete(j);

    CHECK_INT(run("modes configs/seed.json --json --count 4"), 0);
    j = cJSON_Parse(out_buf);
    CHECK(j != NULL);
    if (j) {
        const cJSON *f = cJSON_GetObjectItemCaseSensitive(j, "frequencies_hz");
        const cJSON *cf = cJSON_GetObjectItemCaseSensitive(j, "closed_form_hz");
        CHECK_INT(cJSON_GetArraySize(f), 4);
        /* SPEC §6: f1 = 2.41 Hz; FE against the closed form at 40 elements: 0.05 % */
        CHECK_NEAR(cJSON_GetArrayItem(f, 0)->valuedouble, 2.41, 0.005);
        for (int i = 0; i < 4; i++)
            CHECK_REL(cJSON_GetArrayItem(f, i)->valuedouble,
                      cJSON_GetArrayItem(cf, i)->valuedouble, 5e-4);
        cJSON_Delete(j);
    }
}

static void test_out_files(void)
{
    char dir[] = "/tmp/vbi_cli_outXXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char args[512];
    snprintf(args, sizeof args, "run --set road.class=smooth --out %s/run", dir);
    CHECK_INT(run(args), 0);
    char path[600], buf[4096];
    snprintf(path, sizeof path, "%s/run/summary.json", dir);
    cJSON *j = cJSON_Parse(slurp(path, out_buf, sizeof out_buf));
    CHECK(j != NULL);
    cJSON_Delete(j);
    snprintf(path, sizeof path, "%s/run/histories.csv", dir);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    if (f) {
        /* first the line naming version and input, then the header */
        CHECK(fgets(buf, sizeof buf, f) != NULL);
        CHECK(!strncmp(buf, "# vbi ", 6));
        CHECK_STR_CONTAINS(buf, "; input fingerprint ");
        CHECK(fgets(buf, sizeof buf, f) != NULL);
        CHECK_STR_CONTAINS(buf, "t_s,");
        CHECK_STR_CONTAINS(buf, "daf_deflection_m");
        CHECK_STR_CONTAINS(buf, "contact_force_N_axle0");
        fclose(f);
    }
    /* no temporary file is left behind */
    snprintf(args, sizeof args, "ls -A %s/run | grep -c tmp", dir);
    FILE *p = popen(args, "r");
    int n_tmp = -1;
    if (p) {
        if (fscanf(p, "%d", &n_tmp) != 1)
            n_tmp = -1;
        pclose(p);
    }
    CHECK_INT(n_tmp, 0);
    /* an output directory that cannot be made: exit 1, not 2 */
    CHECK_INT(run("run --set road.class=smooth --out /proc/vbi_no/such"), 1);
    CHECK_INT(lines(err_buf), 1);
    snprintf(args, sizeof args, "rm -rf %s", dir);
    CHECK(system(args) == 0);
}

static void test_road_command(void)
{
    /* The seed case's class B road: the theoretical RMS over [0.01, 10]
     * cycles/m is Gd(n0) n0^2 (1/n1 - 1/n2) = 64e-6 x 0.01 x 99.9 m^2, i.e.
     * 7.996 mm (ISO 8608 with the geometric-mean class value). One 163 m
     * realisation with the synthesis period of the road module scatters by
     * about 0.3 % (validation/road_iso8608.md); 2 % is a safe bound that a
     * wrong scaling (a factor sqrt 2, a left-edge rectangle rule) breaks. */
    CHECK_INT(run("road configs/seed.json --json"), 0);
    cJSON *j = cJSON_Parse(out_buf);
    CHECK(j != NULL);
    if (!j)
        return;
    const double target = sqrt(64e-6 * 0.01 * (1 / 0.01 - 1 / 10.0));
    CHECK_REL(cJSON_GetObjectItemCaseSensitive(j, "rms_target")->valuedouble, target, 1e-12);
    CHECK_REL(cJSON_GetObjectItemCaseSensitive(j, "rms")->valuedouble, target, 0.02);
    CHECK(!strcmp(cJSON_GetObjectItemCaseSensitive(j, "class_estimate")->valuestring, "B"));
    CHECK_REL(cJSON_GetObjectItemCaseSensitive(j, "gd_n0")->valuedouble, 64e-6, 1e-12);
    cJSON_Delete(j);
    /* class C: four times the coefficient, so twice the RMS (same seed, same
     * phases: the ratio is exact up to round-off) */
    CHECK_INT(run("road configs/seed.json --json --set road.class=C"), 0);
    j = cJSON_Parse(out_buf);
    CHECK(j != NULL);
    if (j) {
        CHECK(!strcmp(cJSON_GetObjectItemCaseSensitive(j, "class_estimate")->valuestring, "C"));
        CHECK_REL(cJSON_GetObjectItemCaseSensitive(j, "rms_target")->valuedouble, 2 * target,
                  1e-12);
        cJSON_Delete(j);
    }
    CHECK_INT(run("road configs/seed.json --set road.band=[0.01,80]"), 2); /* above Nyquist */
    CHECK_STR_CONTAINS(err_buf, "road.band");
}

/* Inputs and outputs the review found mishandled (each was exit 0 or a
 * hang before). */
static void test_review_inputs_outputs(void)
{
    CHECK_INT(run("run --set vehicle.start=-25"), 2); /* the bridge is unloaded at t = 0 */
    CHECK_STR_CONTAINS(err_buf, "vehicle.start");
    CHECK_INT(run("run --set vehicle.bodies.0.x=-100"), 2); /* a tyre would have to pull */
    CHECK_STR_CONTAINS(err_buf, "vehicle.axles.1");
    CHECK_INT(run("run --set bridge.EI=1e-300"), 2);
    CHECK_STR_CONTAINS(err_buf, "bridge.EI");
    CHECK_INT(run("run --set 'vehicle.bodies.0.name=a,b'"), 2);
    CHECK_STR_CONTAINS(err_buf, "vehicle.bodies.0.name");
    {
        /* the table could not be written: exit 1 (run() redirects stdout
         * itself, so call the shell directly) */
        char cmd[600];
        snprintf(cmd, sizeof cmd, "%s run --set road.class=smooth >/dev/full 2>/dev/null", cli());
        const int st = system(cmd);
        CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
    }
    char dir[] = "/tmp/vbi_cli_reviewXXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char args[512], path[600];
    snprintf(args, sizeof args, "mkfifo %s/fifo", dir);
    CHECK(system(args) == 0);
    snprintf(args, sizeof args, "run %s/fifo", dir);
    CHECK_INT(run(args), 2); /* not a regular file: refused, not a hang */
    CHECK_STR_CONTAINS(err_buf, "not a regular file");
    /* a run without histories removes the histories of an earlier one */
    snprintf(args, sizeof args, "run --set road.class=smooth --out %s/o", dir);
    CHECK_INT(run(args), 0);
    snprintf(path, sizeof path, "%s/o/histories.csv", dir);
    CHECK(access(path, F_OK) == 0);
    snprintf(args, sizeof args, "run --set road.class=smooth --set output.histories=false --out %s/o",
             dir);
    CHECK_INT(run(args), 0);
    CHECK(access(path, F_OK) != 0);
    snprintf(args, sizeof args, "rm -rf %s", dir);
    CHECK(system(args) == 0);
}

/* Write `len` bytes to scratch/name; returns the path (static storage). */
static const char *scratch_file(const char *name, const char *data, size_t len)
{
    static char path[4][320];
    static int k;
    char *p = path[k++ % 4];
    snprintf(p, sizeof path[0], "%s/%s", scratch, name);
    FILE *f = fopen(p, "wb");
    CHECK(f != NULL);
    if (f) {
        CHECK(fwrite(data, 1, len, f) == len);
        fclose(f);
    }
    return p;
}

/* Two bodies whose names share their first 23 characters: both history
 * columns keep the whole name (they were cut at 48 characters into one
 * repeated column), and two output points %.6g cannot tell apart are
 * refused, not written as two columns of one name. */
static const char LONG_BODIES[] =
    "{\"name\": \"two bodies\", \"bodies\": ["
    "{\"name\": \"tractor_unit_front_body_A\", \"mass\": 11000, \"x\": 0},"
    "{\"name\": \"tractor_unit_front_body_B\", \"mass\": 11000, \"x\": 5.5}], \"axles\": ["
    "{\"x\": 0, \"mass\": 1500, \"tyre_k\": 3.5e6, \"tyre_c\": 0, \"suspension\": "
    "{\"body\": \"tractor_unit_front_body_A\", \"k\": 2e6, \"c\": 3e4}},"
    "{\"x\": 5.5, \"mass\": 1500, \"tyre_k\": 3.5e6, \"tyre_c\": 0, \"suspension\": "
    "{\"body\": \"tractor_unit_front_body_B\", \"k\": 2e6, \"c\": 3e4}}]}";

static void test_long_body_names(void)
{
    char args[2048], path[600], head[1 << 14];
    snprintf(args, sizeof args, "run --set 'vehicle=%s' --set road.class=smooth --out %s/long",
             LONG_BODIES, scratch);
    CHECK_INT(run(args), 0);
    snprintf(path, sizeof path, "%s/long/histories.csv", scratch);
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    if (f) {
        CHECK(fgets(head, sizeof head, f) != NULL); /* the provenance line */
        CHECK(fgets(head, sizeof head, f) != NULL);
        fclose(f);
        CHECK_STR_CONTAINS(head, ",body_acceleration_m_s2_v0_tractor_unit_front_body_A,");
        CHECK_STR_CONTAINS(head, ",body_acceleration_m_s2_v0_tractor_unit_front_body_B,");
    }
    snprintf(args, sizeof args,
             "run --set 'vehicle=%s' --set 'output.points=[12.5,12.5000001]' --out %s/dup",
             LONG_BODIES, scratch);
    CHECK_INT(run(args), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "output.points: two history columns named \"deflection_m@x=12.5\"");
    /* the same points without --out: nothing writes histories, so none are
     * recorded (issue 17: their cost is paid only when they are written),
     * and the clash of their column names does not arise */
    snprintf(args, sizeof args,
             "run --set 'vehicle=%s' --set 'output.points=[12.5,12.5000001]' --json", LONG_BODIES);
    CHECK_INT(run(args), 0);
    /* nor with --out and output.histories false */
    snprintf(args, sizeof args,
             "run --set 'vehicle=%s' --set 'output.points=[12.5,12.5000001]' "
             "--set output.histories=false --out %s/dup",
             LONG_BODIES, scratch);
    CHECK_INT(run(args), 0);
}

/* No raw control character in a message: each is shown as an escape. */
static int has_raw_control(const char *s)
{
    for (; *s; s++)
        if (((unsigned char)*s < 0x20 && *s != '\n') || *s == 0x7f)
            return 1;
    return 0;
}

/* Issue 16: hostile inputs each give one clean line with exit 2 (bad
 * input) or 1 (a failed write). */
static void test_hostile_inputs(void)
{
    char args[800];
    /* the rainflow reader escapes CR and ESC, as every message does */
    static const char cr_esc[] = "a,b\n1,2\n3,x\r\033[31m\n";
    snprintf(args, sizeof args, "rainflow %s",
             scratch_file("cr_esc.csv", cr_esc, sizeof cr_esc - 1));
    CHECK_INT(run(args), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK(!has_raw_control(err_buf));
    CHECK_STR_CONTAINS(err_buf, "cr_esc.csv:3: b: ");
    CHECK_STR_CONTAINS(err_buf, "\"x\\r\\x1b[31m\"");
    /* a line of NUL bytes is an error naming the line, not skipped */
    static const char nul_line[] = "v\n1\n\0\0\n2\n";
    snprintf(args, sizeof args, "rainflow %s",
             scratch_file("nul_line.csv", nul_line, sizeof nul_line - 1));
    CHECK_INT(run(args), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "nul_line.csv:3: ");
    CHECK_STR_CONTAINS(err_buf, "NUL");
    /* decimal numbers only */
    static const char hex[] = "v\n1\n0x10\n2\n";
    snprintf(args, sizeof args, "rainflow %s", scratch_file("hex.csv", hex, sizeof hex - 1));
    CHECK_INT(run(args), 2);
    CHECK_STR_CONTAINS(err_buf, "hex.csv:3: v: ");
    /* a range beyond the largest double is refused, not reported as inf */
    static const char huge[] = "v\n1e308\n-1e308\n1e308\n";
    snprintf(args, sizeof args, "rainflow %s", scratch_file("huge.csv", huge, sizeof huge - 1));
    CHECK_INT(run(args), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "huge.csv: v: ");
    CHECK_STR_CONTAINS(err_buf, "beyond the largest double");
    CHECK(out_buf[0] == '\0');
    /* ...while values near the limit whose range fits are counted */
    static const char near[] = "v\n8e307\n-8e307\n8e307\n";
    snprintf(args, sizeof args, "rainflow --json %s",
             scratch_file("near.csv", near, sizeof near - 1));
    CHECK_INT(run(args), 0);
    CHECK_STR_CONTAINS(out_buf, "\"range\": 1.6e+308");

    /* a vanishing axle mass or pitch inertia names the real key */
    CHECK_INT(run("run --set vehicle.axles.0.mass=1e-308"), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "--set: vehicle.axles.0.mass: 1e-308 kg is too small");
    CHECK_INT(run("run --set vehicle.bodies.0.pitch_inertia=1e-308"), 2);
    CHECK_STR_CONTAINS(err_buf, "--set: vehicle.bodies.0.pitch_inertia: ");
    /* a mass well below real axles but within the conditioning bound still
     * runs (25 g: its own frequency 1.9 kHz, 900 times the body's) */
    CHECK_INT(run("run --set vehicle.axles.0.mass=0.025 --set analysis.free_vibration=0"), 0);

    /* an embedded NUL ends a C string: "fem\u0000junk" must not read as fem */
    CHECK_INT(run("run --set 'analysis.solver=\"fem\\u0000junk\"'"), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "--set: analysis.solver: ");
    CHECK_STR_CONTAINS(err_buf, "NUL");
    /* ...nor in a file: a vehicle named "seed\u0000 lorry" is not "seed" */
    static const char nul_name[] = "{ \"vehicle\": { \"name\": \"seed\\u0000 lorry\" } }";
    snprintf(args, sizeof args, "run %s",
             scratch_file("nul_name.json", nul_name, sizeof nul_name - 1));
    CHECK_INT(run(args), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "nul_name.json:1:29: vehicle.name: a string holds the NUL");
    CHECK(out_buf[0] == '\0');

    /* errors of the built-in case after --set name --set, not the case */
    CHECK_INT(run("run --set vehicle.bodies.0.x=-100"), 2);
    CHECK_STR_CONTAINS(err_buf, "vbi: error: --set: vehicle.axles.1: ");
    CHECK_INT(run("run --set analysis.speed_kmh=0.001"), 2);
    CHECK_STR_CONTAINS(err_buf, "vbi: error: --set: analysis.dt: ");
    CHECK(strstr(err_buf, "built-in") == NULL);

    /* a DAF point on a support: a warning naming the key */
    CHECK_INT(run("run --json --set road.class=smooth --set analysis.daf_point=0"), 0);
    cJSON *j = cJSON_Parse(out_buf);
    CHECK(j != NULL);
    if (j) {
        const cJSON *d = cJSON_GetObjectItemCaseSensitive(j, "deflection");
        CHECK(cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(d, "daf")));
        const cJSON *w = cJSON_GetObjectItemCaseSensitive(j, "warnings");
        int found = 0;
        for (const cJSON *e = w ? w->child : NULL; e; e = e->next)
            found |= cJSON_IsString(e) && strstr(e->valuestring, "analysis.daf_point") != NULL;
        CHECK(found);
        cJSON_Delete(j);
    }

    /* --out naming an existing regular file is bad input */
    snprintf(args, sizeof args, "run --set road.class=smooth --out %s",
             scratch_file("a_file", "x", 1));
    CHECK_INT(run(args), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "a_file: exists and is not a directory");

    /* --version and help on a full device: exit 1 with one line */
    static const char *const to_full[] = {"--version", "help", "help run", "run --help",
                                          "help config", "help vehicles"};
    for (size_t i = 0; i < sizeof to_full / sizeof *to_full; i++) {
        char cmd[600], path[320];
        snprintf(path, sizeof path, "%s/full.err", scratch);
        snprintf(cmd, sizeof cmd, "%s %s >/dev/full 2>%s", cli(), to_full[i], path);
        const int st = system(cmd);
        CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1);
        slurp(path, err_buf, sizeof err_buf);
        CHECK_INT(lines(err_buf), 1);
        CHECK_STR_CONTAINS(err_buf, "vbi: error: writing the output failed");
    }
    /* a command-line argument with a newline: one line */
    CHECK_INT(run("\"$(printf 'ru\\nn')\""), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "ru\\nn");
}

/* The frequencies `vbi modes configs/seed.json --json ARGS` lists; -1 if
 * it fails. */
static int modes_listed(const char *args)
{
    char cmd[400];
    snprintf(cmd, sizeof cmd, "modes configs/seed.json --json %s", args);
    if (run(cmd) != 0)
        return -1;
    cJSON *j = cJSON_Parse(out_buf);
    const int n = j ? cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(j, "frequencies_hz")) : -1;
    cJSON_Delete(j);
    return n;
}

/* Bridges coarser than the defaults assume. One element fixed at the left
 * and pinned at the right has one DOF, so one mode: Rayleigh damping,
 * calibrated at two modes, cannot be had, and the message says so and what
 * to change (it said "choose lower modes" where there are none lower). Two
 * pinned elements have 4 DOFs: `vbi modes` without --count lists the 4 (it
 * refused them as "--count: 10 modes asked for", a count nobody gave);
 * an explicit --count beyond the model is refused, naming it. Undamped, the
 * one-DOF bridge runs. */
static void test_coarse_bridges(void)
{
    static const char *const one_dof[] = {
        "run configs/seed.json", "run configs/seed.json --set analysis.solver=fem",
        "modes configs/seed.json"};
    for (size_t i = 0; i < sizeof one_dof / sizeof *one_dof; i++) {
        char args[400];
        snprintf(args, sizeof args, "%s --set bridge.elements_per_span=1 --set "
                                    "'bridge.supports=[\"fixed\", \"pinned\"]'",
                 one_dof[i]);
        CHECK_INT(run(args), 2);
        CHECK_INT(lines(err_buf), 1);
        CHECK_STR_CONTAINS(err_buf, "vbi: error: configs/seed.json: bridge.damping.modes: ");
        CHECK_STR_CONTAINS(err_buf, "only 1 mode (1 DOF");
        CHECK_STR_CONTAINS(err_buf, "raise bridge.elements_per_span (got 1)");
        CHECK(strstr(err_buf, "lower modes") == NULL);
        CHECK(out_buf[0] == '\0');
    }
    /* a calibration mode beyond a model with more than one: either remedy */
    CHECK_INT(run("run configs/seed.json --set bridge.elements_per_span=2 --set "
                  "'bridge.damping.modes=[1, 5]'"),
              2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "bridge.damping.modes: ");
    CHECK_STR_CONTAINS(err_buf, "only 4 modes (4 DOFs");
    CHECK_STR_CONTAINS(err_buf, "choose modes up to 4 or raise bridge.elements_per_span (got 2)");

    CHECK_INT(modes_listed("--set bridge.elements_per_span=2"), 4);
    CHECK_INT(modes_listed("--count 4 --set bridge.elements_per_span=2"), 4);
    CHECK_INT(run("modes configs/seed.json --count 5 --set bridge.elements_per_span=2"), 2);
    CHECK_INT(lines(err_buf), 1);
    CHECK_STR_CONTAINS(err_buf, "--count: 5 modes asked for, but the bridge model has only 4 DOFs");
    /* the default on a finer model is still the first 10 */
    CHECK_INT(modes_listed(""), 10);

    /* Undamped (ratio 0), the one-DOF bridge needs no calibration modes
     * and runs on both solvers (it was refused as above). Its one mode is
     * the rotation at the pinned end: stiffness 4 EI/L and consistent mass
     * 4 m L^3/420 of the Hermite cubic element (the mass as in
     * src/beam/beam.c, Przemieniecki 1968 eq. 11.32), so
     * omega^2 = 420 EI/(m L^4), with seed.json's EI = 5.3e10 N m^2,
     * m = 3600 kg/m, L = 50 m. */
    static const char undamped[] = "--set bridge.elements_per_span=1 --set "
                                   "'bridge.supports=[\"fixed\", \"pinned\"]' --set "
                                   "bridge.damping.ratio=0";
    char args[400];
    snprintf(args, sizeof args, "run configs/seed.json --set analysis.modes=1 %s", undamped);
    CHECK_INT(run(args), 0);
    snprintf(args, sizeof args, "run configs/seed.json --set analysis.solver=fem %s", undamped);
    CHECK_INT(run(args), 0);
    snprintf(args, sizeof args, "modes configs/seed.json --json %s", undamped);
    CHECK_INT(run(args), 0);
    cJSON *j = cJSON_Parse(out_buf);
    const cJSON *f = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(j, "frequencies_hz"), 0);
    const cJSON *ray = cJSON_GetObjectItemCaseSensitive(j, "rayleigh");
    const double f_cf = sqrt(420 * 5.3e10 / (3600 * pow(50, 4))) / (2 * acos(-1.0));
    /* a 1x1 eigenproblem: the solver's rounding only, a few ulps */
    CHECK(cJSON_IsNumber(f) && fabs(f->valuedouble - f_cf) <= 1e-12 * f_cf);
    CHECK(cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(ray, "alpha")) == 0);
    CHECK(cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(ray, "beta")) == 0);
    cJSON_Delete(j);
}

int main(void)
{
    const char *tmp = getenv("TMPDIR");
    snprintf(scratch, sizeof scratch, "%s/vbi_test_cli_XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(scratch)) {
        perror(scratch);
        return 1;
    }
    RUN(test_bad_corpus);
    RUN(test_usage_errors);
    RUN(test_set_errors);
    RUN(test_json_output);
    RUN(test_out_files);
    RUN(test_road_command);
    RUN(test_review_inputs_outputs);
    RUN(test_hostile_inputs);
    RUN(test_long_body_names);
    RUN(test_coarse_bridges);
    char rm[300];
    snprintf(rm, sizeof rm, "rm -rf %s", scratch);
    if (system(rm) != 0)
        fprintf(stderr, "test_cli: could not remove %s\n", scratch);
    return harness_finish();
}
