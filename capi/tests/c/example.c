/* docs/capi.md's example (kept identical by tests/c_program.rs). Usage: example FILE.flut */
#include "fiberlut.h"
#include <stdio.h>
#include <stdlib.h>

static int shade(const uint8_t *bytes, size_t len) {
    FiberlutLut *lut = NULL;
    FiberlutError *err = NULL;
    if (fiberlut_load(bytes, len, &lut, &err) != FIBERLUT_OK) {
        fprintf(stderr, "cannot load the table: %s\n", fiberlut_error_message(err));
        fiberlut_error_free(err);
        return 1;
    }
    /* The caller's bytes may be freed now: the table holds its own copy. */
    const FiberlutMaterial *m = fiberlut_material_at(lut, 0);
    FiberlutQuery q = FIBERLUT_QUERY_FULL;
    FiberlutEval e;
    float pdf;
    /* theta_i, theta_o, phi in radians */
    if (fiberlut_eval(m, &q, 0.5f, -0.57f, 0.3f, &e) != FIBERLUT_OK ||
        fiberlut_pdf(m, &q, 0.5f, -0.57f, 0.3f, &pdf) != FIBERLUT_OK) {
        fiberlut_free(lut);
        return 1;
    }
    printf("%s: S = %g %g %g 1/sr (R lobe %g), pdf %g 1/sr\n", fiberlut_material_name(m),
           e.total.r, e.total.g, e.total.b, e.lobes[FIBERLUT_LOBE_R].r, pdf);

    const float u[3] = {0.3f, 0.6f, 0.9f};
    FiberlutSample s;
    if (fiberlut_sample(m, &q, 0.5f, u, &s) == FIBERLUT_OK)
        printf("sample: theta_o %g phi %g lobe %d pdf %g weight %g %g %g\n", s.theta_o, s.phi,
               (int)s.lobe, s.pdf, s.weight.r, s.weight.g, s.weight.b);

    /* The same from world vectors: fiber tangent, toward the light, toward the camera. */
    const float tangent[3] = {0.0f, 1.0f, 0.0f};
    const float wi[3] = {0.878f, 0.479f, 0.0f}, wo[3] = {0.804f, -0.540f, 0.249f};
    if (fiberlut_eval_world(m, &q, tangent, wi, wo, &e) == FIBERLUT_OK)
        printf("world: S = %g %g %g 1/sr\n", e.total.r, e.total.g, e.total.b);
    fiberlut_free(lut);
    return 0;
}

int main(int argc, char **argv) {
    static uint8_t buf[1 << 22];
    FILE *f = argc > 1 ? fopen(argv[1], "rb") : NULL;
    size_t len;
    if (!f) return 2;
    len = fread(buf, 1, sizeof buf, f);
    fclose(f);
    return shade(buf, len);
}
