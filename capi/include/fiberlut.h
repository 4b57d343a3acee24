/*
 * fiberlut.h: the C ABI of the fiberlut runtime (crate fiberlut-capi; guide: docs/capi.md).
 *
 * Load a .flut fiber-scattering table, evaluate S (the BCSDF in energy form, 1/sr, no cosine
 * factor), its sampling pdf and albedo, and importance-sample it. Angles are radians in the
 * fiber frame: theta from the normal plane (positive toward the tip), phi = phi_o - phi_i
 * wrapped to (-pi, pi], phi = 0 backscatter. Lobe indices: R 0, TT 1, TRT 2, Res 3.
 *
 * Hand-written; tests/c_program.rs checks that every function declared here (lines starting
 * with FIBERLUT_API) is exported by the library and vice versa, and that the struct layouts
 * match the Rust definitions.
 *
 * Ownership and lifetimes
 *   - fiberlut_load copies the caller's bytes into its own aligned buffer: the caller may
 *     free or reuse its buffer as soon as fiberlut_load returns, and the buffer needs no
 *     particular alignment.
 *   - A FiberlutLut lives until fiberlut_free. Material handles and every string returned for
 *     a table or material (names) point into it and are valid until then; never free them.
 *   - A FiberlutError lives until fiberlut_error_free; its message until then.
 *   - fiberlut_status_string returns static strings.
 * Thread safety
 *   - A loaded table is immutable: every function taking a const FiberlutLut* or
 *     const FiberlutMaterial* may be called from any number of threads at once. fiberlut_free
 *     and fiberlut_widen must not run concurrently with other uses of the same table.
 * Errors
 *   - Fallible functions return a FiberlutStatus: FIBERLUT_OK (0), FIBERLUT_NO_SAMPLE (1, not
 *     an error), or a negative error code; on any status other than FIBERLUT_OK the output
 *     structs are zeroed. Look-ups return NULL / 0 instead.
 *   - NULL for a required pointer gives FIBERLUT_ERROR_NULL_ARGUMENT; a NaN or infinite
 *     number, a zero direction vector, or a query field out of range gives
 *     FIBERLUT_ERROR_INVALID_ARGUMENT. No input is undefined behaviour except pointers that
 *     are non-NULL yet invalid (dangling, too short, or from another allocator).
 *   - No Rust panic crosses this boundary: one would be caught and reported as
 *     FIBERLUT_ERROR_PANIC (a bug: please report it).
 */
#ifndef FIBERLUT_H
#define FIBERLUT_H

#include <stddef.h>
#include <stdint.h>

/* Prefix of every exported function; predefine it for e.g. __declspec(dllimport). */
#ifndef FIBERLUT_API
#define FIBERLUT_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- status codes ---------------------------------------------------------------------- */

typedef int32_t FiberlutStatus;

enum {
    FIBERLUT_OK = 0,
    /* fiberlut_sample*: valid input, but nothing to sample (zero albedo under the LOD). */
    FIBERLUT_NO_SAMPLE = 1,
    /* A required pointer argument is NULL. */
    FIBERLUT_ERROR_NULL_ARGUMENT = -1,
    /* Non-finite number, zero direction vector, or query field out of range. */
    FIBERLUT_ERROR_INVALID_ARGUMENT = -2,
    /* fiberlut_load: the bytes are not a valid table (see the FiberlutError message). */
    FIBERLUT_ERROR_LOAD = -3,
    /* An internal error (Rust panic) was caught at the boundary. */
    FIBERLUT_ERROR_PANIC = -4
};

/* ---- lobes ----------------------------------------------------------------------------- */

enum {
    FIBERLUT_LOBE_R = 0,
    FIBERLUT_LOBE_TT = 1,
    FIBERLUT_LOBE_TRT = 2,
    FIBERLUT_LOBE_RES = 3,
    /* FiberlutSample.lobe of a sample drawn from the isotropic LOD residual. */
    FIBERLUT_LOBE_ISOTROPIC = -1
};

/* Lobe mask bits (bit i = lobe i) for FiberlutQuery.lobe_mask. */
#define FIBERLUT_LOBES_ALL 15u

/* ---- types ----------------------------------------------------------------------------- */

/* Opaque: a loaded table. */
typedef struct FiberlutLut FiberlutLut;
/* Opaque: one material of a table (valid as long as its table). */
typedef struct FiberlutMaterial FiberlutMaterial;
/* Opaque: a load error with a message. */
typedef struct FiberlutError FiberlutError;

/* A linear RGB triple. */
typedef struct FiberlutRgb {
    float r, g, b;
} FiberlutRgb;

/*
 * Where in a material's parameter space, and at which level of detail, to evaluate.
 * Pass NULL instead of a query for "no parameters, every lobe, no blur" (FIBERLUT_QUERY_FULL).
 * Note that a zero-initialised query has lobe_mask 0: every lobe folded into the isotropic
 * residual.
 */
typedef struct FiberlutQuery {
    /* Values of the material's parameter axes in axis order (fiberlut_material_param_*);
       may be NULL when param_count is 0. Missing values mean the axis' lower end; values
       outside an axis are clamped to it; values beyond the material's axis count are not
       read. Each value read must be finite. */
    const float *params;
    size_t param_count;
    /* Lobes kept (bit i = lobe i, at most FIBERLUT_LOBES_ALL); the albedo of every other
       stored lobe becomes an isotropic term A / (4 pi), so the total albedo is unchanged. */
    uint32_t lobe_mask;
    /* Extra longitudinal width in radians, finite and >= 0: each lobe's variance v becomes
       v + blur^2 (lobe-form tables; dense tables ignore it). */
    float blur;
} FiberlutQuery;

/* Initialiser of the full query: { NULL, 0, FIBERLUT_LOBES_ALL, 0.0f }. */
#define FIBERLUT_QUERY_FULL { NULL, 0, FIBERLUT_LOBES_ALL, 0.0f }

/* S (1/sr) per lobe, the isotropic LOD residual, and their sum. fiberlut_albedo fills the
   same struct with directional albedos (dimensionless). */
typedef struct FiberlutEval {
    FiberlutRgb lobes[4]; /* indexed by FIBERLUT_LOBE_R .. FIBERLUT_LOBE_RES */
    FiberlutRgb isotropic;
    FiberlutRgb total;
} FiberlutEval;

/* One importance sample. */
typedef struct FiberlutSample {
    float theta_o;      /* outgoing longitudinal angle, radians */
    float phi;          /* relative azimuth in (-pi, pi], radians */
    int32_t lobe;       /* FIBERLUT_LOBE_* that produced it, or FIBERLUT_LOBE_ISOTROPIC */
    float pdf;          /* density per steradian: what fiberlut_pdf returns there */
    FiberlutRgb value;  /* S at the sample, 1/sr */
    FiberlutRgb weight; /* value / pdf */
} FiberlutSample;

/* ---- loading --------------------------------------------------------------------------- */

/*
 * Load a .flut table from len bytes at `bytes` (copied; see the top of this file).
 * On FIBERLUT_OK, *out is the table, to free with fiberlut_free. Otherwise *out is NULL and,
 * if err is not NULL, *err is an error naming the problem (NULL when there is no message),
 * to free with fiberlut_error_free. err may be NULL.
 */
FIBERLUT_API FiberlutStatus fiberlut_load(const uint8_t *bytes, size_t len, FiberlutLut **out,
                                          FiberlutError **err);
/* Free a table (NULL is ignored). Its material handles and strings become invalid. */
FIBERLUT_API void fiberlut_free(FiberlutLut *lut);
/*
 * Copy every lobe-form material's records into an f32 layout made for evaluation: eval, pdf
 * and sample then run faster and return bit-identical results. Costs 80 bytes per (outer
 * node, phi node) of each material (332,800 bytes for a 64 x 65 material). Returns the bytes
 * allocated (0 for NULL, and when already widened). Call it after fiberlut_load and before
 * the table is shared: it must not run concurrently with other uses of the table. Material
 * handles stay valid.
 */
FIBERLUT_API size_t fiberlut_widen(FiberlutLut *lut);
/* The error's message (NUL-terminated UTF-8), valid until fiberlut_error_free; a static
   "no error" for NULL. */
FIBERLUT_API const char *fiberlut_error_message(const FiberlutError *err);
/* Free an error (NULL is ignored). */
FIBERLUT_API void fiberlut_error_free(FiberlutError *err);
/* A static description of a status code ("unknown status" for other values). */
FIBERLUT_API const char *fiberlut_status_string(FiberlutStatus status);

/* ---- materials ------------------------------------------------------------------------- */

/* Number of materials (0 for NULL). */
FIBERLUT_API size_t fiberlut_material_count(const FiberlutLut *lut);
/* The material at index, or NULL when lut is NULL or index >= the count. */
FIBERLUT_API const FiberlutMaterial *fiberlut_material_at(const FiberlutLut *lut, size_t index);
/* The first material with this name (NUL-terminated), or NULL. */
FIBERLUT_API const FiberlutMaterial *fiberlut_material_find(const FiberlutLut *lut,
                                                            const char *name);
/* The material's name (NULL for NULL). */
FIBERLUT_API const char *fiberlut_material_name(const FiberlutMaterial *material);
/* The lobes the material stores, as a mask (bit i = lobe i); 0 for NULL. */
FIBERLUT_API uint32_t fiberlut_material_lobes(const FiberlutMaterial *material);
/* Number of parameter axes, i.e. the values FiberlutQuery.params holds (0 for NULL). */
FIBERLUT_API size_t fiberlut_material_param_count(const FiberlutMaterial *material);
/* The name of parameter axis `index` (e.g. "beta"), or NULL when out of range. */
FIBERLUT_API const char *fiberlut_material_param_name(const FiberlutMaterial *material,
                                                      size_t index);
/* The range [*lo, *hi] of parameter axis `index`; FIBERLUT_ERROR_INVALID_ARGUMENT when out of
   range. */
FIBERLUT_API FiberlutStatus fiberlut_material_param_range(const FiberlutMaterial *material,
                                                          size_t index, float *lo, float *hi);

/* ---- evaluation and sampling (query may be NULL: the full query) ----------------------- */

/* S(theta_i -> theta_o, phi) per lobe and in total, 1/sr. theta_i outside the table's range
   is clamped to it; phi is wrapped and folded (S is even in phi). */
FIBERLUT_API FiberlutStatus fiberlut_eval(const FiberlutMaterial *material,
                                          const FiberlutQuery *query, float theta_i,
                                          float theta_o, float phi, FiberlutEval *out);
/* The density per steradian with which fiberlut_sample produces (theta_o, phi). */
FIBERLUT_API FiberlutStatus fiberlut_pdf(const FiberlutMaterial *material,
                                         const FiberlutQuery *query, float theta_i,
                                         float theta_o, float phi, float *out);
/* Directional albedo (integral of S over the sphere of theta_o, phi) at theta_i: per kept
   lobe, dropped (isotropic), and total (the same for every LOD). */
FIBERLUT_API FiberlutStatus fiberlut_albedo(const FiberlutMaterial *material,
                                            const FiberlutQuery *query, float theta_i,
                                            FiberlutEval *out);
/* Draw (theta_o, phi) with density proportional to the mean channel of S, from three
   independent uniform numbers u[3] in [0, 1). FIBERLUT_OK when a sample was written,
   FIBERLUT_NO_SAMPLE when the albedo is zero under the LOD. */
FIBERLUT_API FiberlutStatus fiberlut_sample(const FiberlutMaterial *material,
                                            const FiberlutQuery *query, float theta_i,
                                            const float u[3], FiberlutSample *out);

/* World-space variants: tangent[3] is the fiber axis (root -> tip), wi[3] and wo[3] point
   away from the fiber; none needs to be normalised. A zero or non-finite vector gives
   FIBERLUT_ERROR_INVALID_ARGUMENT. */
FIBERLUT_API FiberlutStatus fiberlut_eval_world(const FiberlutMaterial *material,
                                                const FiberlutQuery *query,
                                                const float tangent[3], const float wi[3],
                                                const float wo[3], FiberlutEval *out);
FIBERLUT_API FiberlutStatus fiberlut_pdf_world(const FiberlutMaterial *material,
                                               const FiberlutQuery *query,
                                               const float tangent[3], const float wi[3],
                                               const float wo[3], float *out);
/* Sample about tangent for world direction wi; writes the unit outgoing direction to
   wo_out[3] (zeros unless FIBERLUT_OK) and the sample (in fiber-frame angles) to *out. */
FIBERLUT_API FiberlutStatus fiberlut_sample_world(const FiberlutMaterial *material,
                                                  const FiberlutQuery *query,
                                                  const float tangent[3], const float wi[3],
                                                  const float u[3], float wo_out[3],
                                                  FiberlutSample *out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* FIBERLUT_H */
