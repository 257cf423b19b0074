/* Response sites on the stepper: the modal path's batch (every site of a
 * step in SIMD lanes, bridge_modal.c) against its one-site path, for the
 * site mixes that take the batch's less common branches, and the cost of
 * adding sites. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "harness.h"
#include "vbi/config.h"
#include "vbi/solve.h"

#include "solve/sim_internal.h"

/* Two vehicles with tyre dashpots on a class C road over one span, 7 modes
 * (an odd count: the lanes' last mode alone); the correction as given. */
#define SITES_CASE                                                                             \
    "{ \"bridge\": { \"spans\": [23.7], \"elements_per_span\": 14, \"EI\": 1.9e10,"            \
    " \"mass_per_length\": 3300, \"damping\": { \"ratio\": 0.017, \"modes\": [1, 2] } },"      \
    " \"vehicles\": [ { \"start\": 0.8, \"speed_kmh\": 71,"                                    \
    " \"bodies\": [ { \"name\": \"b\", \"mass\": 16300, \"pitch_inertia\": 5.7e4,"             \
    " \"x\": 2.2 } ], \"axles\": [ { \"x\": 0, \"mass\": 1150, \"tyre_k\": 3.3e6,"             \
    " \"tyre_c\": 3.7e3, \"suspension\": { \"body\": \"b\", \"k\": 1.6e6, \"c\": 2.4e4 } },"    \
    " { \"x\": 4.4, \"mass\": 1270, \"tyre_k\": 3.2e6, \"tyre_c\": 3.1e3,"                     \
    " \"suspension\": { \"body\": \"b\", \"k\": 1.9e6, \"c\": 2.9e4 } } ] },"                   \
    " { \"start\": 9.3, \"speed_kmh\": 97, \"axles\": [ { \"x\": 0, \"load\": 83000 } ] } ],"   \
    " \"road\": { \"class\": \"C\", \"seed\": 7 },"                                            \
    " \"analysis\": { \"dt\": 0.0015, \"solver\": \"modal\", \"modes\": 7,"                    \
    " \"static_correction\": %s, \"free_vibration\": 0.3 } }"

static int make_case(int corrected, vbi_case *c)
{
    char json[4096];
    snprintf(json, sizeof json, SITES_CASE, corrected ? "true" : "false");
    vbi_error err = {VBI_OK, ""};
    vbi_doc *doc = NULL;
    memset(c, 0, sizeof *c);
    vbi_status st = vbi_doc_parse(json, "case.json", ".", &doc, &err);
    if (!st)
        st = vbi_doc_to_case(doc, c, &err);
    if (st)
        fprintf(stderr, "case: %s\n", err.msg);
    vbi_doc_destroy(doc);
    CHECK_INT(st, VBI_OK);
    return st == VBI_OK;
}

/* A site: x (m), a support section or not, the fields asked for (0: all,
 * not restricted). */
typedef struct site_spec {
    double x;
    int support, fields;
} site_spec;

enum { MAX_SPEC = 12 };

static const int DEFL = VBI_SECTION_DEFLECTION | VBI_SECTION_STATIC_DEFLECTION;
static const int MOM = VBI_SECTION_MOMENT | VBI_SECTION_STATIC_MOMENT;
static const int ACC = VBI_SECTION_ACCELERATION;

static int add_sites(vbi_sim *s, const site_spec *sp, int n, int *ids)
{
    vbi_error err = {VBI_OK, ""};
    for (int i = 0; i < n; i++) {
        const int side = sp[i].x == 0 ? +1 : -1; /* the section inside the bridge */
        const vbi_status st = sp[i].support ? vbi_sim_add_support_site(s, sp[i].x, side, &ids[i], &err)
                                            : vbi_sim_add_site(s, sp[i].x, side, &ids[i], &err);
        CHECK_INT(st, VBI_OK);
        if (st)
            return 0;
        if (sp[i].fields)
            vbi_sim_site_restrict(s, ids[i], sp[i].fields);
    }
    return 1;
}

/* The batch (solve_site_responses: the modal fast path once the bridge is
 * live) on one stepper and each site alone (vbi_sim_site_response: the
 * modal path's modal_site_response) on a twin: every field of every site,
 * every step of the event, bitwise the same (NaN in the fields not asked
 * for, the same NaN). No tolerance: each lane does the one-site path's
 * operations in its order. `late` sites are restricted to `late_fields` at
 * step 40, after the lanes were built (so they are built again). */
static void batch_is_one_site(int corrected, const site_spec *sp, int n, int late, int late_fields)
{
    vbi_case c;
    if (!make_case(corrected, &c))
        return;
    vbi_error err = {VBI_OK, ""};
    vbi_sim *a = NULL, *b = NULL;
    CHECK_INT(vbi_sim_create(&c, NULL, NULL, &a, &err), VBI_OK);
    CHECK_INT(vbi_sim_create(&c, NULL, NULL, &b, &err), VBI_OK);
    int ia[MAX_SPEC], ib[MAX_SPEC];
    if (a && b && add_sites(a, sp, n, ia) && add_sites(b, sp, n, ib)) {
        CHECK(a->fast != NULL && a->fast->site_responses != NULL);
        vbi_section dyn[MAX_SPEC], sta[MAX_SPEC];
        double acc[MAX_SPEC];
        long steps = 0, live = 0, differ = 0;
        while (!vbi_sim_done(a)) {
            if (vbi_sim_step(a, 1, &err) || vbi_sim_step(b, 1, &err)) {
                fprintf(stderr, "step: %s\n", err.msg);
                CHECK(0);
                break;
            }
            if (++steps == 40 && late >= 0) {
                vbi_sim_site_restrict(a, ia[late], late_fields);
                vbi_sim_site_restrict(b, ib[late], late_fields);
            }
            live += a->bridge_live;
            solve_site_responses(a, n, ia, dyn, sta, acc);
            for (int p = 0; p < n; p++) {
                vbi_section d1, s1;
                double a1;
                vbi_sim_site_response(b, ib[p], &d1, &s1, &a1);
                differ += memcmp(&d1, &dyn[p], sizeof d1) != 0 ||
                          memcmp(&s1, &sta[p], sizeof s1) != 0 ||
                          memcmp(&a1, &acc[p], sizeof a1) != 0;
            }
        }
        CHECK(live > 100); /* the batch ran */
        CHECK_INT(differ, 0);
    }
    vbi_sim_destroy(a);
    vbi_sim_destroy(b);
    vbi_case_free(&c);
}

/* The batch's branches: deflection and acceleration lanes apart (a site
 * asking for one of them only), an odd number of lanes in a group (the
 * padding lane), a support section's shear beside moments, a site with no
 * load sums (acceleration only), with and without the correction. */
static void batch_branches(void)
{
    /* one site with everything: one lane per group, each padded */
    const site_spec one[] = {{11.43, 0, 0}};
    /* deflection without acceleration at 3.1 m, acceleration alone at 16.8
     * m: the two groups differ; three acceleration lanes and three moment
     * or shear lanes (odd), four deflection lanes */
    const site_spec apart[] = {{3.1, 0, DEFL}, {7.15, 0, 0}, {0.0, 1, 0}, {16.8, 0, ACC},
                               {20.2, 0, DEFL | MOM}};
    /* every site asks for both or neither: one group of three lanes (odd),
     * three moment or shear lanes */
    const site_spec shared[] = {{5.9, 0, DEFL | ACC}, {12.6, 0, MOM}, {18.05, 0, 0},
                                {23.7, 1, 0}};
    /* twelve sites: eleven with load sums (lanes in three fours, the last
     * padded), the dots in three chunks of four sites (nine moment or
     * shear lanes, seven deflection, eight acceleration) */
    const site_spec many[] = {{1.3, 0, 0},     {2.9, 0, DEFL},       {4.45, 0, 0},
                              {0.0, 1, 0},     {23.7, 1, 0},         {6.6, 0, MOM},
                              {9.75, 0, ACC},  {12.1, 0, DEFL | ACC}, {15.3, 0, 0},
                              {19.9, 0, MOM | ACC}, {17.4, 0, 0},    {21.5, 0, 0}};
    for (int corrected = 0; corrected <= 1; corrected++) {
        batch_is_one_site(corrected, many, 12, -1, 0);
        batch_is_one_site(corrected, many, 12, 6, DEFL);
        batch_is_one_site(corrected, one, 1, -1, 0);
        batch_is_one_site(corrected, apart, 5, -1, 0);
        batch_is_one_site(corrected, shared, 4, -1, 0);
        /* lanes built again mid-run: 12.6 m gains the acceleration, so the
         * groups part */
        batch_is_one_site(corrected, shared, 4, 1, ACC);
    }
}

/* Adding sites costs the stepper O(1) allocations each, amortised: the
 * batch's storage grows geometrically, not once per site (it was freed and
 * made again for every site added). Each site itself needs its two row
 * arrays; the batch and the site table grow about log2(64) times. */
static void adding_sites_allocates_little(void)
{
    vbi_case c;
    if (!make_case(1, &c))
        return;
    vbi_error err = {VBI_OK, ""};
    vbi_sim *s = NULL;
    CHECK_INT(vbi_sim_create(&c, NULL, NULL, &s, &err), VBI_OK);
    if (s) {
        enum { N = 64 };
        vbi_alloc_fail_after(-1); /* count from here */
        int ok = 1;
        for (int i = 0; i < N && ok; i++) {
            int id;
            ok = vbi_sim_add_site(s, 0.37 * i + 0.11, -1, &id, &err) == VBI_OK;
        }
        const long made = vbi_alloc_fail_after(-1);
        CHECK(ok);
        /* The figures of the code (src/solve/bridge_modal.c, sim.c): each
         * site makes its two rows (modal_site_setup: mrow, flex); the batch
         * is made at capacity 4 and again at each doubling until it holds
         * N sites (4 -> 64: 5 makes), 21 allocations each (batch_alloc:
         * the struct and its 20 arrays); the site table is made at 8 and
         * grows by doubling (add_site: 8 -> 64, 4 allocations). For N = 64:
         * 2 N + 21 x 5 + 4 = 237, what an instrumented count gives. Made
         * again for every site, the batch alone is 21 N = 1344 (the old
         * per-site remake counted 1284). */
        enum { PER_SITE = 2, PER_BATCH = 21 };
        long bound = (long)PER_SITE * N;
        for (int cap = 4;; cap *= 2) { /* batch makes */
            bound += PER_BATCH;
            if (cap >= N)
                break;
        }
        for (int cap = 8;; cap *= 2) { /* table makes */
            bound += 1;
            if (cap >= N)
                break;
        }
        if (made > bound)
            fprintf(stderr, "adding %d sites: %ld allocations, bound %ld\n", N, made, bound);
        CHECK(made <= bound);
        /* and the sites still work: a step with all 64 through the batch */
        int ids[N];
        for (int i = 0; i < N; i++)
            ids[i] = i;
        static vbi_section dyn[N], sta[N];
        static double acc[N];
        CHECK_INT(vbi_sim_step(s, 200, &err), VBI_OK);
        solve_site_responses(s, N, ids, dyn, sta, acc);
        CHECK(isfinite(dyn[N / 2].deflection) && dyn[N / 2].deflection != 0);
    }
    vbi_sim_destroy(s);
    vbi_case_free(&c);
}

int main(void)
{
    RUN(batch_branches);
    RUN(adding_sites_allocates_little);
    return harness_finish();
}
