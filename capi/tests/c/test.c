/*
 * C test of the fiberlut C ABI, built and run by capi/tests/c_program.rs.
 *
 * Usage: test FILE.flut...
 *
 * stdout: one record per call, every float as the hex of its IEEE-754 bits, which the Rust
 * test recomputes with the Rust runtime and compares bit for bit:
 *   L name size [offset...]                         struct layout
 *   F path count                                    a file was loaded
 *   M index name lobes nparams                      current material
 *   Q mask blur n p0 p1 p2                          current query
 *   E ti to phi => status eval[18] pdf_status pdf   fiberlut_eval + fiberlut_pdf
 *   A ti => status albedo[18]                       fiberlut_albedo
 *   S ti u0 u1 u2 => status to phi lobe pdf value[3] weight[3]
 *   W t[3] wi[3] wo[3] => status eval[18] pdf_status pdf
 *   X t[3] wi[3] u[3] => status wo[3] to phi lobe pdf value[3] weight[3]
 * stderr: "FAIL ..." for every failed C-side check; the exit status is 1 if any failed.
 */
#include "fiberlut.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond, what)                                                                  \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            failures++;                                                                    \
            fprintf(stderr, "FAIL %s:%d: %s (%s)\n", __FILE__, __LINE__, what, #cond);      \
        }                                                                                  \
    } while (0)

static unsigned long bits(float x) {
    uint32_t b;
    memcpy(&b, &x, sizeof b);
    return (unsigned long)b;
}

static void put_f(float x) { printf(" %08lx", bits(x)); }

static void put_rgb(FiberlutRgb c) {
    put_f(c.r);
    put_f(c.g);
    put_f(c.b);
}

static void put_eval(const FiberlutEval *e) {
    int i;
    for (i = 0; i < 4; i++) put_rgb(e->lobes[i]);
    put_rgb(e->isotropic);
    put_rgb(e->total);
}

static void put_sample(const FiberlutSample *s) {
    put_f(s->theta_o);
    put_f(s->phi);
    printf(" %d", (int)s->lobe);
    put_f(s->pdf);
    put_rgb(s->value);
    put_rgb(s->weight);
}

static int is_zero_eval(const FiberlutEval *e) {
    static const FiberlutEval zero;
    return memcmp(e, &zero, sizeof zero) == 0;
}

static int is_zero_sample(const FiberlutSample *s) {
    static const FiberlutSample zero;
    return memcmp(s, &zero, sizeof zero) == 0;
}

/* Relative difference, for the C-side consistency checks. */
static float rel(float a, float b) {
    float s = fabsf(a) > fabsf(b) ? fabsf(a) : fabsf(b);
    return s > 0.0f ? fabsf(a - b) / s : 0.0f;
}

static uint8_t *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    uint8_t *buf;
    long n;
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    /* One spare byte in front so the table can be handed over misaligned (buf + 1). */
    buf = (uint8_t *)malloc((size_t)n + 1);
    if (buf && fread(buf + 1, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return buf;
}

/* Load `len` bytes that must fail; the error message must contain `needle`. */
static void expect_load_error(const uint8_t *bytes, size_t len, const char *needle) {
    FiberlutLut *lut = (FiberlutLut *)&failures; /* junk: must be overwritten with NULL */
    FiberlutError *err = NULL;
    FiberlutStatus s = fiberlut_load(bytes, len, &lut, &err);
    const char *msg = fiberlut_error_message(err);
    CHECK(s == FIBERLUT_ERROR_LOAD, "a bad table gives FIBERLUT_ERROR_LOAD");
    CHECK(lut == NULL, "*out is NULL after a failed load");
    CHECK(err != NULL, "a failed load returns an error");
    CHECK(msg != NULL && strstr(msg, needle) != NULL, needle);
    fprintf(stderr, "load error as expected: %s\n", msg);
    fiberlut_error_free(err);
    /* err may be NULL. */
    s = fiberlut_load(bytes, len, &lut, NULL);
    CHECK(s == FIBERLUT_ERROR_LOAD && lut == NULL, "a failed load with err = NULL");
}

static void check_bad_bytes(const uint8_t *good, size_t len) {
    uint8_t *copy = (uint8_t *)malloc(len);
    if (!copy) {
        CHECK(0, "malloc");
        return;
    }
    expect_load_error(good, 10, "too short");
    expect_load_error(good, len - 1, "truncated");
    memcpy(copy, good, len);
    copy[0] = 'X';
    expect_load_error(copy, len, "bad magic");
    memcpy(copy, good, len);
    copy[len - 1] ^= 0x40;
    expect_load_error(copy, len, "payload checksum");
    free(copy);
}

static void check_null_and_invalid(const FiberlutLut *lut, const FiberlutMaterial *m) {
    FiberlutEval e;
    FiberlutSample s;
    FiberlutError *err = NULL;
    FiberlutLut *l2 = NULL;
    FiberlutQuery q = FIBERLUT_QUERY_FULL;
    float pdf = 1.0f, lo = 0.0f, hi = 0.0f, wo[3] = {1.0f, 1.0f, 1.0f};
    const float u[3] = {0.3f, 0.6f, 0.9f}, t[3] = {0.0f, 0.0f, 1.0f}, zero[3] = {0.0f, 0.0f, 0.0f};
    const float wi[3] = {1.0f, 0.0f, 0.2f}, nanv[3] = {0.0f, NAN, 1.0f};
    const float bad_u[3] = {0.5f, INFINITY, 0.5f}, one_param[1] = {NAN};
    int status;

    /* Loading. */
    CHECK(fiberlut_load(NULL, 100, &l2, &err) == FIBERLUT_ERROR_NULL_ARGUMENT, "load NULL");
    CHECK(l2 == NULL && err != NULL, "load NULL: no table, an error");
    CHECK(strstr(fiberlut_error_message(err), "bytes") != NULL, "load NULL names bytes");
    fiberlut_error_free(err);
    err = NULL;
    CHECK(fiberlut_load((const uint8_t *)"x", 1, NULL, &err) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "load out NULL");
    CHECK(strstr(fiberlut_error_message(err), "out") != NULL, "load out NULL names out");
    fiberlut_error_free(err);
    CHECK(strcmp(fiberlut_error_message(NULL), "no error") == 0, "message of NULL");
    fiberlut_error_free(NULL);
    fiberlut_free(NULL);

    /* Status strings. */
    for (status = -4; status <= 1; status++)
        CHECK(strlen(fiberlut_status_string(status)) >= 2, "every status has a string");
    CHECK(strcmp(fiberlut_status_string(FIBERLUT_OK), "ok") == 0, "status string of OK");
    CHECK(strcmp(fiberlut_status_string(77), "unknown status") == 0, "unknown status");

    /* Look-ups. */
    CHECK(fiberlut_material_count(NULL) == 0, "count of NULL");
    CHECK(fiberlut_material_at(NULL, 0) == NULL, "at of NULL");
    CHECK(fiberlut_material_at(lut, fiberlut_material_count(lut)) == NULL, "at out of range");
    CHECK(fiberlut_material_find(lut, "no such material") == NULL, "find unknown name");
    CHECK(fiberlut_material_find(lut, NULL) == NULL, "find NULL name");
    CHECK(fiberlut_material_find(NULL, "x") == NULL, "find in NULL");
    CHECK(fiberlut_material_name(NULL) == NULL, "name of NULL");
    CHECK(fiberlut_material_lobes(NULL) == 0, "lobes of NULL");
    CHECK(fiberlut_material_param_count(NULL) == 0, "param count of NULL");
    CHECK(fiberlut_material_param_name(m, 99) == NULL, "param name out of range");
    CHECK(fiberlut_material_param_range(m, 99, &lo, &hi) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "param range out of range");
    CHECK(fiberlut_material_param_range(m, 0, NULL, &hi) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "param range NULL lo");

    /* Evaluation: NULL pointers, non-finite numbers; outputs zeroed on every error. */
    memset(&e, 0xff, sizeof e);
    CHECK(fiberlut_eval(NULL, NULL, 0.1f, 0.2f, 0.3f, &e) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "eval NULL material");
    CHECK(is_zero_eval(&e), "eval NULL material zeroes out");
    CHECK(fiberlut_eval(m, NULL, 0.1f, 0.2f, 0.3f, NULL) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "eval NULL out");
    memset(&e, 0xff, sizeof e);
    CHECK(fiberlut_eval(m, NULL, NAN, 0.2f, 0.3f, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "eval NaN theta_i");
    CHECK(is_zero_eval(&e), "eval NaN zeroes out");
    CHECK(fiberlut_eval(m, NULL, 0.1f, INFINITY, 0.3f, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "eval inf theta_o");
    CHECK(fiberlut_eval(m, NULL, 0.1f, 0.2f, -INFINITY, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "eval -inf phi");
    CHECK(fiberlut_pdf(m, NULL, 0.1f, NAN, 0.3f, &pdf) == FIBERLUT_ERROR_INVALID_ARGUMENT &&
              pdf == 0.0f,
          "pdf NaN zeroes out");
    CHECK(fiberlut_pdf(m, NULL, 0.1f, 0.2f, 0.3f, NULL) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "pdf NULL out");
    CHECK(fiberlut_albedo(m, NULL, NAN, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT, "albedo NaN");
    CHECK(fiberlut_albedo(NULL, NULL, 0.0f, &e) == FIBERLUT_ERROR_NULL_ARGUMENT, "albedo NULL");

    /* Queries out of range. */
    q.lobe_mask = 16u;
    CHECK(fiberlut_eval(m, &q, 0.1f, 0.2f, 0.3f, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "query mask above 15");
    q.lobe_mask = FIBERLUT_LOBES_ALL;
    q.blur = NAN;
    CHECK(fiberlut_eval(m, &q, 0.1f, 0.2f, 0.3f, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "query blur NaN");
    q.blur = -0.1f;
    CHECK(fiberlut_pdf(m, &q, 0.1f, 0.2f, 0.3f, &pdf) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "query blur negative");
    q.blur = 0.0f;
    q.param_count = 1;
    q.params = NULL;
    if (fiberlut_material_param_count(m) > 0) {
        CHECK(fiberlut_eval(m, &q, 0.1f, 0.2f, 0.3f, &e) == FIBERLUT_ERROR_NULL_ARGUMENT,
              "query params NULL");
        q.params = one_param;
        CHECK(fiberlut_eval(m, &q, 0.1f, 0.2f, 0.3f, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
              "query param NaN");
    } else {
        /* Values beyond the material's axes are not read, so NULL is fine here. */
        CHECK(fiberlut_eval(m, &q, 0.1f, 0.2f, 0.3f, &e) == FIBERLUT_OK,
              "params beyond the axis count are ignored");
    }

    /* Sampling. */
    memset(&s, 0xff, sizeof s);
    CHECK(fiberlut_sample(m, NULL, 0.1f, NULL, &s) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "sample NULL u");
    CHECK(is_zero_sample(&s), "sample NULL u zeroes out");
    CHECK(fiberlut_sample(m, NULL, 0.1f, bad_u, &s) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "sample inf u");
    CHECK(fiberlut_sample(m, NULL, NAN, u, &s) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "sample NaN theta_i");
    CHECK(fiberlut_sample(m, NULL, 0.1f, u, NULL) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "sample NULL out");

    /* World space. */
    CHECK(fiberlut_eval_world(m, NULL, zero, wi, wi, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "eval_world zero tangent");
    CHECK(fiberlut_eval_world(m, NULL, t, nanv, wi, &e) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "eval_world NaN wi");
    CHECK(fiberlut_eval_world(m, NULL, t, wi, NULL, &e) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "eval_world NULL wo");
    CHECK(fiberlut_pdf_world(m, NULL, t, zero, wi, &pdf) == FIBERLUT_ERROR_INVALID_ARGUMENT,
          "pdf_world zero wi");
    CHECK(fiberlut_sample_world(m, NULL, t, wi, u, NULL, &s) == FIBERLUT_ERROR_NULL_ARGUMENT,
          "sample_world NULL wo_out");
    status = fiberlut_sample_world(m, NULL, zero, wi, u, wo, &s);
    CHECK(status == FIBERLUT_ERROR_INVALID_ARGUMENT, "sample_world zero tangent");
    CHECK(wo[0] == 0.0f && wo[1] == 0.0f && wo[2] == 0.0f && is_zero_sample(&s),
          "sample_world error zeroes wo and out");
}

static void put_query(const FiberlutQuery *q) {
    size_t i;
    printf("Q %u", (unsigned)q->lobe_mask);
    put_f(q->blur);
    printf(" %u", (unsigned)q->param_count);
    for (i = 0; i < q->param_count; i++) put_f(q->params[i]);
    printf("\n");
}

/* A small LCG for reproducible uniform numbers in [0, 1). */
static uint32_t rng_state = 12345u;
static float uniform(void) {
    rng_state = rng_state * 1664525u + 1013904223u;
    return (float)(rng_state >> 8) * (1.0f / 16777216.0f);
}

static void run_material(const FiberlutMaterial *m) {
    static const float thetas[] = {-1.5f, -0.9f, -0.3f, 0.0f, 0.25f, 0.8f, 1.4f};
    static const float phis[] = {-3.1f, -1.2f, 0.0f, 0.4f, 1.6f, 2.5f, 3.14159274f};
    const size_t nt = sizeof thetas / sizeof thetas[0], np = sizeof phis / sizeof phis[0];
    float params[3] = {0.0f, 0.0f, 0.0f};
    FiberlutQuery queries[3];
    size_t nparams = fiberlut_material_param_count(m), qi, a, b, c, k;

    for (a = 0; a < nparams && a < 3; a++) {
        float lo, hi;
        CHECK(fiberlut_material_param_range(m, a, &lo, &hi) == FIBERLUT_OK, "param range");
        CHECK(fiberlut_material_param_name(m, a) != NULL, "param name");
        params[a] = lo + 0.37f * (hi - lo);
    }
    /* Full; an LOD (R and TRT kept, blur 0.05 rad); the parameters at 37 % of their range
       with every lobe but R kept. */
    queries[0].params = NULL;
    queries[0].param_count = 0;
    queries[0].lobe_mask = FIBERLUT_LOBES_ALL;
    queries[0].blur = 0.0f;
    queries[1] = queries[0];
    queries[1].lobe_mask = (1u << FIBERLUT_LOBE_R) | (1u << FIBERLUT_LOBE_TRT);
    queries[1].blur = 0.05f;
    queries[2] = queries[0];
    queries[2].params = params;
    queries[2].param_count = nparams < 3 ? nparams : 3;
    queries[2].lobe_mask = FIBERLUT_LOBES_ALL & ~(1u << FIBERLUT_LOBE_R);

    for (qi = 0; qi < 3; qi++) {
        const FiberlutQuery *q = &queries[qi];
        put_query(q);
        for (a = 0; a < nt; a++) {
            FiberlutEval e;
            FiberlutStatus s = fiberlut_albedo(m, q, thetas[a], &e);
            printf("A");
            put_f(thetas[a]);
            printf(" => %d", (int)s);
            put_eval(&e);
            printf("\n");
            CHECK(s == FIBERLUT_OK, "albedo");
            for (b = 0; b < nt; b++)
                for (c = 0; c < np; c++) {
                    float pdf;
                    FiberlutStatus sp;
                    s = fiberlut_eval(m, q, thetas[a], thetas[b], phis[c], &e);
                    sp = fiberlut_pdf(m, q, thetas[a], thetas[b], phis[c], &pdf);
                    CHECK(s == FIBERLUT_OK && sp == FIBERLUT_OK, "eval and pdf");
                    printf("E");
                    put_f(thetas[a]);
                    put_f(thetas[b]);
                    put_f(phis[c]);
                    printf(" => %d", (int)s);
                    put_eval(&e);
                    printf(" %d", (int)sp);
                    put_f(pdf);
                    printf("\n");
                }
            for (k = 0; k < 24; k++) {
                FiberlutSample smp;
                float u[3], pdf;
                u[0] = uniform();
                u[1] = uniform();
                u[2] = uniform();
                s = fiberlut_sample(m, q, thetas[a], u, &smp);
                printf("S");
                put_f(thetas[a]);
                put_f(u[0]);
                put_f(u[1]);
                put_f(u[2]);
                printf(" => %d", (int)s);
                put_sample(&smp);
                printf("\n");
                CHECK(s == FIBERLUT_OK, "a table with albedo > 0 always samples");
                if (s != FIBERLUT_OK) continue;
                /* The sample's pdf is what fiberlut_pdf returns at its direction, and its
                   value what fiberlut_eval returns (the same code path: bit equality). */
                CHECK(fiberlut_pdf(m, q, thetas[a], smp.theta_o, smp.phi, &pdf) == FIBERLUT_OK,
                      "pdf at the sample");
                CHECK(bits(pdf) == bits(smp.pdf), "sample.pdf == fiberlut_pdf at the sample");
                CHECK(fiberlut_eval(m, q, thetas[a], smp.theta_o, smp.phi, &e) == FIBERLUT_OK,
                      "eval at the sample");
                CHECK(bits(e.total.r) == bits(smp.value.r) && bits(e.total.g) == bits(smp.value.g)
                          && bits(e.total.b) == bits(smp.value.b),
                      "sample.value == fiberlut_eval total at the sample");
                CHECK(smp.pdf > 0.0f && rel(smp.weight.g * smp.pdf, smp.value.g) < 1e-6f,
                      "weight == value / pdf (1e-6 relative)");
                CHECK(smp.lobe == FIBERLUT_LOBE_ISOTROPIC ||
                          (q->lobe_mask & (1u << smp.lobe)) != 0,
                      "samples come from kept lobes or the residual");
            }
        }
        /* World space: a tangent that is not a unit vector, and a few direction pairs. */
        for (k = 0; k < 8; k++) {
            float t[3], wi[3], wo[3], u[3], wo_out[3], pdf;
            FiberlutEval e;
            FiberlutSample smp;
            FiberlutStatus s, sp;
            size_t j;
            for (j = 0; j < 3; j++) {
                t[j] = 2.0f * uniform() - 1.0f;
                wi[j] = 2.0f * uniform() - 1.0f;
                wo[j] = 2.0f * uniform() - 1.0f;
                u[j] = uniform();
            }
            s = fiberlut_eval_world(m, q, t, wi, wo, &e);
            sp = fiberlut_pdf_world(m, q, t, wi, wo, &pdf);
            printf("W");
            for (j = 0; j < 3; j++) put_f(t[j]);
            for (j = 0; j < 3; j++) put_f(wi[j]);
            for (j = 0; j < 3; j++) put_f(wo[j]);
            printf(" => %d", (int)s);
            put_eval(&e);
            printf(" %d", (int)sp);
            put_f(pdf);
            printf("\n");
            s = fiberlut_sample_world(m, q, t, wi, u, wo_out, &smp);
            printf("X");
            for (j = 0; j < 3; j++) put_f(t[j]);
            for (j = 0; j < 3; j++) put_f(wi[j]);
            for (j = 0; j < 3; j++) put_f(u[j]);
            printf(" => %d", (int)s);
            for (j = 0; j < 3; j++) put_f(wo_out[j]);
            put_sample(&smp);
            printf("\n");
            CHECK(s == FIBERLUT_OK, "sample_world");
            CHECK(fabsf(wo_out[0] * wo_out[0] + wo_out[1] * wo_out[1] + wo_out[2] * wo_out[2] -
                        1.0f) < 1e-5f,
                  "sample_world returns a unit direction");
        }
    }
}

int main(int argc, char **argv) {
    int i;
    /* Layouts, compared with the Rust definitions. */
    printf("L FiberlutRgb %u %u %u %u\n", (unsigned)sizeof(FiberlutRgb),
           (unsigned)offsetof(FiberlutRgb, r), (unsigned)offsetof(FiberlutRgb, g),
           (unsigned)offsetof(FiberlutRgb, b));
    printf("L FiberlutQuery %u %u %u %u %u\n", (unsigned)sizeof(FiberlutQuery),
           (unsigned)offsetof(FiberlutQuery, params), (unsigned)offsetof(FiberlutQuery, param_count),
           (unsigned)offsetof(FiberlutQuery, lobe_mask), (unsigned)offsetof(FiberlutQuery, blur));
    printf("L FiberlutEval %u %u %u %u\n", (unsigned)sizeof(FiberlutEval),
           (unsigned)offsetof(FiberlutEval, lobes), (unsigned)offsetof(FiberlutEval, isotropic),
           (unsigned)offsetof(FiberlutEval, total));
    printf("L FiberlutSample %u %u %u %u %u %u %u\n", (unsigned)sizeof(FiberlutSample),
           (unsigned)offsetof(FiberlutSample, theta_o), (unsigned)offsetof(FiberlutSample, phi),
           (unsigned)offsetof(FiberlutSample, lobe), (unsigned)offsetof(FiberlutSample, pdf),
           (unsigned)offsetof(FiberlutSample, value), (unsigned)offsetof(FiberlutSample, weight));

    if (argc < 2) {
        fprintf(stderr, "usage: %s FILE.flut...\n", argv[0]);
        return 2;
    }
    for (i = 1; i < argc; i++) {
        size_t len = 0, n, k;
        uint8_t *buf = read_file(argv[i], &len);
        FiberlutLut *lut = NULL;
        FiberlutError *err = NULL;
        FiberlutStatus s;
        if (!buf) {
            fprintf(stderr, "FAIL cannot read %s\n", argv[i]);
            return 1;
        }
        if (i == 1) check_bad_bytes(buf + 1, len);
        /* Hand the bytes over at an odd address, then free them: the table is a copy. */
        s = fiberlut_load(buf + 1, len, &lut, &err);
        memset(buf, 0xAB, len + 1);
        free(buf);
        CHECK(s == FIBERLUT_OK && lut != NULL && err == NULL, fiberlut_error_message(err));
        if (s != FIBERLUT_OK) {
            fiberlut_error_free(err);
            return 1;
        }
        n = fiberlut_material_count(lut);
        printf("F %s %u\n", argv[i], (unsigned)n);
        for (k = 0; k < n; k++) {
            const FiberlutMaterial *m = fiberlut_material_at(lut, k);
            const char *name = fiberlut_material_name(m);
            CHECK(m != NULL && name != NULL, "material_at / name");
            CHECK(fiberlut_material_find(lut, name) == m || k > 0, "find by name");
            printf("M %u %s %u %u\n", (unsigned)k, name, (unsigned)fiberlut_material_lobes(m),
                   (unsigned)fiberlut_material_param_count(m));
            if (i == 1 && k == 0) check_null_and_invalid(lut, m);
            run_material(m);
        }
        fiberlut_free(lut);
    }
    if (failures) fprintf(stderr, "%d C-side check(s) failed\n", failures);
    return failures ? 1 : 0;
}
