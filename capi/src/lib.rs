//! # fiberlut-capi
//!
//! The C ABI of the fiberlut runtime (header `include/fiberlut.h`, guide docs/capi.md): load a
//! `.flut` table from bytes into an opaque [`FiberlutLut`], look up its materials, and call
//! the runtime's [`fiberlut::Material`] evaluation, pdf, albedo and sampling (angles or world
//! directions), with LOD and parameter-axis values passed in a [`FiberlutQuery`].
//!
//! Rules kept by every exported function:
//!
//! * the whole body runs inside [`std::panic::catch_unwind`], so no panic crosses the
//!   boundary (a caught panic returns [`FIBERLUT_ERROR_PANIC`], or NULL / 0);
//! * NULL pointers give [`FIBERLUT_ERROR_NULL_ARGUMENT`] (or NULL / 0), non-finite numbers
//!   [`FIBERLUT_ERROR_INVALID_ARGUMENT`]; on every error a non-NULL output struct is zeroed;
//! * the only `unsafe` is dereferencing the caller's pointers, each block with its SAFETY
//!   contract, plus reclaiming the table's own buffer in [`fiberlut_free`].
//!
//! The numbers are the Rust runtime's: the same `Material` methods run, so C and Rust agree
//! bit for bit (tested by `tests/c_program.rs`).
#![deny(unsafe_op_in_unsafe_fn)]
// `!(x >= 0.0)` is used on purpose: unlike `x < 0.0` it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// The safety contract of every exported function (which pointers may be NULL, how many
// elements they hold, how long they live) is stated once, in include/fiberlut.h.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use fiberlut::format::{AxisRole, MAX_PARAM_AXES};
use fiberlut::{AlignedBytes, Eval, LobeMask, Lod, Lut, Material, Query, Rgb, Sample};

/// Status codes returned by the fallible functions (`FIBERLUT_OK` and friends in the header).
pub type FiberlutStatus = i32;
/// Success.
pub const FIBERLUT_OK: FiberlutStatus = 0;
/// `fiberlut_sample*`: the input was valid but there is no direction to sample (the albedo
/// is zero under the query's LOD); the output is zeroed. Not an error.
pub const FIBERLUT_NO_SAMPLE: FiberlutStatus = 1;
/// A required pointer argument was NULL.
pub const FIBERLUT_ERROR_NULL_ARGUMENT: FiberlutStatus = -1;
/// A number was not finite, a vector was zero, or a query field was out of range.
pub const FIBERLUT_ERROR_INVALID_ARGUMENT: FiberlutStatus = -2;
/// `fiberlut_load`: the bytes are not a valid table (the error object says why).
pub const FIBERLUT_ERROR_LOAD: FiberlutStatus = -3;
/// An internal error (a Rust panic) was caught at the boundary. A bug: please report it.
pub const FIBERLUT_ERROR_PANIC: FiberlutStatus = -4;

/// `FiberlutSample::lobe` of a sample drawn from the isotropic LOD residual.
pub const FIBERLUT_LOBE_ISOTROPIC: i32 = -1;
/// Every lobe (R | TT | TRT | Res) in a [`FiberlutQuery::lobe_mask`].
pub const FIBERLUT_LOBES_ALL: u32 = 0b1111;

/// A linear RGB triple.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FiberlutRgb {
    pub r: f32,
    pub g: f32,
    pub b: f32,
}

impl From<Rgb> for FiberlutRgb {
    fn from(c: Rgb) -> Self {
        FiberlutRgb {
            r: c.0[0],
            g: c.0[1],
            b: c.0[2],
        }
    }
}

/// Where in a material's parameter space, and at which LOD, to evaluate (the runtime's
/// [`Query`]). A NULL query pointer means [`Query::FULL`].
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct FiberlutQuery {
    /// Values of the material's parameter axes, in axis order (`param_count` floats; may be
    /// NULL when `param_count` is 0). Missing values mean the axis' lower end; values outside
    /// an axis are clamped to it; values beyond the material's axis count are not read.
    pub params: *const f32,
    pub param_count: usize,
    /// Lobes kept: bit [`fiberlut::Lobe::index`] (R 1, TT 2, TRT 4, Res 8); the others are folded into
    /// the isotropic residual. Bits above 3 are an error.
    pub lobe_mask: u32,
    /// Extra longitudinal width, radians, ≥ 0 (lobe-form tables; dense tables ignore it).
    pub blur: f32,
}

/// S (1/sr) per lobe, the isotropic LOD residual and the total; also used for albedos.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FiberlutEval {
    /// Indexed by lobe: R 0, TT 1, TRT 2, Res 3.
    pub lobes: [FiberlutRgb; 4],
    pub isotropic: FiberlutRgb,
    pub total: FiberlutRgb,
}

impl From<Eval> for FiberlutEval {
    fn from(e: Eval) -> Self {
        FiberlutEval {
            lobes: e.lobes.map(FiberlutRgb::from),
            isotropic: e.isotropic.into(),
            total: e.total.into(),
        }
    }
}

/// One importance sample (the runtime's [`Sample`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FiberlutSample {
    /// Outgoing longitudinal angle, radians.
    pub theta_o: f32,
    /// Relative azimuth in (−π, π], radians.
    pub phi: f32,
    /// Lobe index (R 0, TT 1, TRT 2, Res 3) or [`FIBERLUT_LOBE_ISOTROPIC`].
    pub lobe: i32,
    /// Density per steradian (what `fiberlut_pdf` returns there).
    pub pdf: f32,
    /// S at the sample, 1/sr.
    pub value: FiberlutRgb,
    /// value / pdf.
    pub weight: FiberlutRgb,
}

impl From<Sample> for FiberlutSample {
    fn from(s: Sample) -> Self {
        FiberlutSample {
            theta_o: s.theta_o,
            phi: s.phi,
            lobe: s.lobe.map_or(FIBERLUT_LOBE_ISOTROPIC, |l| l.index() as i32),
            pdf: s.pdf,
            value: s.value.into(),
            weight: s.weight.into(),
        }
    }
}

/// An error from [`fiberlut_load`]: an owned, NUL-terminated message.
pub struct FiberlutError {
    message: CString,
}

impl FiberlutError {
    fn new(message: &str) -> Box<FiberlutError> {
        // Messages are built by this crate and the runtime and hold no NUL; should one ever
        // appear it is replaced rather than dropping the message.
        let message = CString::new(message.replace('\0', "\u{FFFD}")).unwrap_or_default();
        Box::new(FiberlutError { message })
    }
}

/// One parameter axis of a material.
struct ParamAxis {
    name: CString,
    lo: f32,
    hi: f32,
}

/// One material of a loaded table. Handles point into their [`FiberlutLut`] and live as long
/// as it does.
pub struct FiberlutMaterial {
    /// Borrows the owning [`FiberlutLut::bytes`] (the `'static` is this crate's promise, kept
    /// by [`fiberlut_free`], which drops the materials before the bytes).
    material: Material<'static>,
    name: CString,
    params: Vec<ParamAxis>,
}

/// A loaded table: an owned, aligned copy of the file and its materials.
pub struct FiberlutLut {
    materials: Box<[FiberlutMaterial]>,
    /// Leaked `Box<AlignedBytes>`, reclaimed by [`fiberlut_free`] after `materials` is dropped.
    bytes: &'static AlignedBytes,
}

impl FiberlutLut {
    /// Copy `src` into an aligned buffer and load it (the caller's bytes are not kept).
    fn load(src: &[u8]) -> Result<FiberlutLut, String> {
        let bytes: &'static AlignedBytes = Box::leak(Box::new(AlignedBytes::copy_from(src)));
        let materials = Lut::from_bytes(bytes.as_bytes())
            .map_err(|e| e.to_string())
            .and_then(|lut| {
                lut.materials()
                    .iter()
                    .enumerate()
                    .map(|(i, m)| FiberlutMaterial::new(i, m))
                    .collect::<Result<Box<[_]>, String>>()
            });
        match materials {
            Ok(materials) => Ok(FiberlutLut { materials, bytes }),
            Err(e) => {
                // `Lut` and any materials built so far were dropped above, so nothing borrows
                // the buffer any more.
                reclaim(bytes);
                Err(e)
            }
        }
    }
}

/// Free a buffer leaked by [`FiberlutLut::load`].
fn reclaim(bytes: &'static AlignedBytes) {
    let raw = bytes as *const AlignedBytes as *mut AlignedBytes;
    // SAFETY: `raw` came from `Box::leak` in `FiberlutLut::load` and is reclaimed exactly
    // once (on a failed load, or by `fiberlut_free` which consumes the owning FiberlutLut);
    // every `Material<'static>` borrowing it has been dropped before this call.
    drop(unsafe { Box::from_raw(raw) });
}

impl FiberlutMaterial {
    fn new(index: usize, m: &Material<'static>) -> Result<FiberlutMaterial, String> {
        let name = CString::new(m.name()).map_err(|_| {
            format!("material {index}: name contains a NUL byte, which a C string cannot hold")
        })?;
        let params = m
            .meta()
            .axes
            .iter()
            .filter(|a| a.role == AxisRole::Param)
            .map(|a| {
                Ok(ParamAxis {
                    name: CString::new(a.name.as_str()).map_err(|_| {
                        format!("material {index}: parameter axis name contains a NUL byte")
                    })?,
                    lo: a.lo as f32,
                    hi: a.hi as f32,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(FiberlutMaterial {
            material: m.clone(),
            name,
            params,
        })
    }
}

/// Run `f`, turning a panic into `on_panic` (no unwinding crosses `extern "C"`).
fn guard<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

/// Parameter values copied out of a C query (at most the material's axis count is read).
struct QueryBuf {
    params: [f32; MAX_PARAM_AXES],
    n: usize,
    lod: Lod,
}

impl QueryBuf {
    fn query(&self) -> Query<'_> {
        Query {
            params: &self.params[..self.n],
            lod: self.lod,
        }
    }
}

/// Validate a C query against a material and copy what the runtime needs.
///
/// # Safety
/// `q` is NULL or points to a valid `FiberlutQuery` whose `params` holds `param_count` floats.
unsafe fn read_query(
    m: &FiberlutMaterial,
    q: *const FiberlutQuery,
) -> Result<QueryBuf, FiberlutStatus> {
    let mut buf = QueryBuf {
        params: [0.0; MAX_PARAM_AXES],
        n: 0,
        lod: Lod::FULL,
    };
    // SAFETY: the caller guarantees `q` is NULL or valid for reads.
    let Some(q) = (unsafe { q.as_ref() }) else {
        return Ok(buf);
    };
    if q.lobe_mask & !FIBERLUT_LOBES_ALL != 0 || !(q.blur >= 0.0 && q.blur.is_finite()) {
        return Err(FIBERLUT_ERROR_INVALID_ARGUMENT);
    }
    buf.lod = Lod {
        lobes: LobeMask(q.lobe_mask as u8),
        blur: q.blur,
    };
    buf.n = q.param_count.min(m.params.len());
    if buf.n > 0 {
        if q.params.is_null() {
            return Err(FIBERLUT_ERROR_NULL_ARGUMENT);
        }
        // SAFETY: the caller guarantees `params` holds `param_count` ≥ `buf.n` floats.
        let src = unsafe { std::slice::from_raw_parts(q.params, buf.n) };
        if !src.iter().all(|x| x.is_finite()) {
            return Err(FIBERLUT_ERROR_INVALID_ARGUMENT);
        }
        buf.params[..buf.n].copy_from_slice(src);
    }
    Ok(buf)
}

/// Read a C `float[3]`.
///
/// # Safety
/// `p` is NULL or points to 3 readable floats.
unsafe fn read_vec3(p: *const f32) -> Result<[f32; 3], FiberlutStatus> {
    if p.is_null() {
        return Err(FIBERLUT_ERROR_NULL_ARGUMENT);
    }
    // SAFETY: non-NULL, and the caller guarantees 3 readable floats.
    let v = unsafe { ptr::read_unaligned(p as *const [f32; 3]) };
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(FIBERLUT_ERROR_INVALID_ARGUMENT)
    }
}

/// The common frame of the evaluating functions: check the material and the output pointer,
/// zero the output, read the query, run `f` and store its value, or keep the zeros on error.
///
/// # Safety
/// `m` is NULL or a material handle of a live table; `out` is NULL or valid for writes; `q`
/// as in [`read_query`].
unsafe fn with_material<T: Default>(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    out: *mut T,
    f: impl FnOnce(&FiberlutMaterial, &Query) -> Result<T, FiberlutStatus>,
) -> FiberlutStatus {
    guard(FIBERLUT_ERROR_PANIC, || {
        // SAFETY: the caller guarantees `out` is NULL or valid for writes.
        let Some(out) = (unsafe { out.as_mut() }) else {
            return FIBERLUT_ERROR_NULL_ARGUMENT;
        };
        *out = T::default();
        // SAFETY: the caller guarantees `m` is NULL or a handle of a live table.
        let Some(m) = (unsafe { m.as_ref() }) else {
            return FIBERLUT_ERROR_NULL_ARGUMENT;
        };
        // SAFETY: forwarded contract of `q`.
        let qb = match unsafe { read_query(m, q) } {
            Ok(qb) => qb,
            Err(s) => return s,
        };
        match f(m, &qb.query()) {
            Ok(v) => {
                *out = v;
                FIBERLUT_OK
            }
            Err(s) => s,
        }
    })
}

fn finite(xs: &[f32]) -> Result<(), FiberlutStatus> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(FIBERLUT_ERROR_INVALID_ARGUMENT)
    }
}

/// Store `msg` in `*err` when `err` is not NULL.
///
/// # Safety
/// `err` is NULL or valid for writes.
unsafe fn set_error(err: *mut *mut FiberlutError, msg: &str) {
    // SAFETY: the caller guarantees `err` is NULL or valid for writes.
    if let Some(slot) = unsafe { err.as_mut() } {
        *slot = Box::into_raw(FiberlutError::new(msg));
    }
}

/// Load a table from `len` bytes at `bytes`, copying them (the caller may free its buffer as
/// soon as this returns). On success `*out` is the table; otherwise `*out` is NULL and, when
/// `err` is not NULL, `*err` is an error to free with [`fiberlut_error_free`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_load(
    bytes: *const u8,
    len: usize,
    out: *mut *mut FiberlutLut,
    err: *mut *mut FiberlutError,
) -> FiberlutStatus {
    guard(FIBERLUT_ERROR_PANIC, || {
        // SAFETY: the caller guarantees `err` is NULL or valid for writes.
        if let Some(slot) = unsafe { err.as_mut() } {
            *slot = ptr::null_mut();
        }
        // SAFETY: the caller guarantees `out` is NULL or valid for writes.
        let Some(out) = (unsafe { out.as_mut() }) else {
            // SAFETY: as above.
            unsafe { set_error(err, "fiberlut_load: out is NULL") };
            return FIBERLUT_ERROR_NULL_ARGUMENT;
        };
        *out = ptr::null_mut();
        if bytes.is_null() {
            // SAFETY: as above.
            unsafe { set_error(err, "fiberlut_load: bytes is NULL") };
            return FIBERLUT_ERROR_NULL_ARGUMENT;
        }
        if len > isize::MAX as usize {
            // SAFETY: as above.
            unsafe { set_error(err, "fiberlut_load: len exceeds PTRDIFF_MAX") };
            return FIBERLUT_ERROR_INVALID_ARGUMENT;
        }
        // SAFETY: non-NULL, len ≤ isize::MAX, and the caller guarantees `len` readable bytes
        // that do not change during the call.
        let src = unsafe { std::slice::from_raw_parts(bytes, len) };
        match FiberlutLut::load(src) {
            Ok(lut) => {
                *out = Box::into_raw(Box::new(lut));
                FIBERLUT_OK
            }
            Err(msg) => {
                // SAFETY: as above.
                unsafe { set_error(err, &msg) };
                FIBERLUT_ERROR_LOAD
            }
        }
    })
}

/// Free a table from [`fiberlut_load`] (NULL is ignored). Its material handles become invalid.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_free(lut: *mut FiberlutLut) {
    guard((), || {
        if lut.is_null() {
            return;
        }
        // SAFETY: the caller guarantees `lut` came from `fiberlut_load` and is freed once.
        let lut = unsafe { Box::from_raw(lut) };
        let FiberlutLut { materials, bytes } = *lut;
        drop(materials);
        reclaim(bytes);
    })
}

/// Make the f32 block copy of every lobe-form material of a table ([`Lut::widen`]): eval, pdf
/// and sample then run faster with bit-identical results, for 80 bytes per (outer node, φ
/// node) of each material. Returns the bytes allocated (0 for NULL, and when already
/// widened). Must not run concurrently with other uses of the table.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_widen(lut: *mut FiberlutLut) -> usize {
    guard(0, || {
        // SAFETY: the caller guarantees `lut` is NULL or a live table used by no one else now.
        unsafe { lut.as_mut() }.map_or(0, |l| {
            l.materials.iter_mut().map(|m| m.material.widen()).sum()
        })
    })
}

/// The message of a load error, valid until [`fiberlut_error_free`]; a static text for NULL.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_error_message(err: *const FiberlutError) -> *const c_char {
    guard(c"internal error".as_ptr(), || {
        // SAFETY: the caller guarantees `err` is NULL or a live error from `fiberlut_load`.
        match unsafe { err.as_ref() } {
            Some(e) => e.message.as_ptr(),
            None => c"no error".as_ptr(),
        }
    })
}

/// Free an error from [`fiberlut_load`] (NULL is ignored).
#[no_mangle]
pub unsafe extern "C" fn fiberlut_error_free(err: *mut FiberlutError) {
    guard((), || {
        if !err.is_null() {
            // SAFETY: the caller guarantees `err` came from `fiberlut_load` and is freed once.
            drop(unsafe { Box::from_raw(err) });
        }
    })
}

/// A static description of a status code.
#[no_mangle]
pub extern "C" fn fiberlut_status_string(status: FiberlutStatus) -> *const c_char {
    guard(c"internal error".as_ptr(), || {
        match status {
            FIBERLUT_OK => c"ok",
            FIBERLUT_NO_SAMPLE => c"no sample (zero albedo under the LOD)",
            FIBERLUT_ERROR_NULL_ARGUMENT => c"a required pointer argument is NULL",
            FIBERLUT_ERROR_INVALID_ARGUMENT => {
                c"invalid argument (non-finite number, zero vector, or query field out of range)"
            }
            FIBERLUT_ERROR_LOAD => c"the bytes are not a valid .flut table",
            FIBERLUT_ERROR_PANIC => c"internal error (a panic was caught)",
            _ => c"unknown status",
        }
        .as_ptr()
    })
}

/// Number of materials in a table (0 for NULL).
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_count(lut: *const FiberlutLut) -> usize {
    guard(0, || {
        // SAFETY: the caller guarantees `lut` is NULL or a live table.
        unsafe { lut.as_ref() }.map_or(0, |l| l.materials.len())
    })
}

/// The material at `index`, or NULL (NULL table or index out of range).
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_at(
    lut: *const FiberlutLut,
    index: usize,
) -> *const FiberlutMaterial {
    guard(ptr::null(), || {
        // SAFETY: the caller guarantees `lut` is NULL or a live table.
        unsafe { lut.as_ref() }
            .and_then(|l| l.materials.get(index))
            .map_or(ptr::null(), |m| m as *const FiberlutMaterial)
    })
}

/// The first material named `name` (NUL-terminated UTF-8), or NULL.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_find(
    lut: *const FiberlutLut,
    name: *const c_char,
) -> *const FiberlutMaterial {
    guard(ptr::null(), || {
        // SAFETY: the caller guarantees `lut` is NULL or a live table.
        let Some(lut) = (unsafe { lut.as_ref() }) else {
            return ptr::null();
        };
        if name.is_null() {
            return ptr::null();
        }
        // SAFETY: non-NULL, and the caller guarantees a NUL-terminated string.
        let name = unsafe { CStr::from_ptr(name) };
        lut.materials
            .iter()
            .find(|m| m.name.as_c_str() == name)
            .map_or(ptr::null(), |m| m as *const FiberlutMaterial)
    })
}

/// The material's name, valid as long as its table; NULL for NULL.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_name(m: *const FiberlutMaterial) -> *const c_char {
    guard(ptr::null(), || {
        // SAFETY: the caller guarantees `m` is NULL or a handle of a live table.
        unsafe { m.as_ref() }.map_or(ptr::null(), |m| m.name.as_ptr())
    })
}

/// The stored lobes as a mask (bit i = lobe i); 0 for NULL.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_lobes(m: *const FiberlutMaterial) -> u32 {
    guard(0, || {
        // SAFETY: the caller guarantees `m` is NULL or a handle of a live table.
        unsafe { m.as_ref() }.map_or(0, |m| m.material.lobes().0 as u32)
    })
}

/// Number of parameter axes (the values a query's `params` holds); 0 for NULL.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_param_count(m: *const FiberlutMaterial) -> usize {
    guard(0, || {
        // SAFETY: the caller guarantees `m` is NULL or a handle of a live table.
        unsafe { m.as_ref() }.map_or(0, |m| m.params.len())
    })
}

/// The name of parameter axis `index` (e.g. `beta`), valid as long as the table; NULL when
/// out of range.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_param_name(
    m: *const FiberlutMaterial,
    index: usize,
) -> *const c_char {
    guard(ptr::null(), || {
        // SAFETY: the caller guarantees `m` is NULL or a handle of a live table.
        unsafe { m.as_ref() }
            .and_then(|m| m.params.get(index))
            .map_or(ptr::null(), |p| p.name.as_ptr())
    })
}

/// The range [lo, hi] of parameter axis `index`, in the unit the table stores.
#[no_mangle]
pub unsafe extern "C" fn fiberlut_material_param_range(
    m: *const FiberlutMaterial,
    index: usize,
    lo: *mut f32,
    hi: *mut f32,
) -> FiberlutStatus {
    guard(FIBERLUT_ERROR_PANIC, || {
        // SAFETY: the caller guarantees each pointer is NULL or valid (for writes, for `lo`
        // and `hi`; a handle of a live table, for `m`).
        let (Some(m), Some(lo), Some(hi)) =
            (unsafe { m.as_ref() }, unsafe { lo.as_mut() }, unsafe {
                hi.as_mut()
            })
        else {
            return FIBERLUT_ERROR_NULL_ARGUMENT;
        };
        match m.params.get(index) {
            Some(p) => {
                (*lo, *hi) = (p.lo, p.hi);
                FIBERLUT_OK
            }
            None => FIBERLUT_ERROR_INVALID_ARGUMENT,
        }
    })
}

/// S(θi → θo, φ) per lobe and in total (1/sr); [`Material::eval`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_eval(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    theta_i: f32,
    theta_o: f32,
    phi: f32,
    out: *mut FiberlutEval,
) -> FiberlutStatus {
    let f = |m: &FiberlutMaterial, q: &Query| {
        finite(&[theta_i, theta_o, phi])?;
        Ok(m.material.eval(q, theta_i, theta_o, phi).into())
    };
    // SAFETY: forwarded pointer contracts (header).
    unsafe { with_material(m, q, out, f) }
}

/// The density per steradian of `fiberlut_sample` at (θo, φ); [`Material::pdf`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_pdf(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    theta_i: f32,
    theta_o: f32,
    phi: f32,
    out: *mut f32,
) -> FiberlutStatus {
    let f = |m: &FiberlutMaterial, q: &Query| {
        finite(&[theta_i, theta_o, phi])?;
        Ok(m.material.pdf(q, theta_i, theta_o, phi))
    };
    // SAFETY: forwarded pointer contracts (header).
    unsafe { with_material(m, q, out, f) }
}

/// Directional albedo ∫ S dωo at θi, per lobe, dropped (isotropic) and total;
/// [`Material::albedo`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_albedo(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    theta_i: f32,
    out: *mut FiberlutEval,
) -> FiberlutStatus {
    let f = |m: &FiberlutMaterial, q: &Query| {
        finite(&[theta_i])?;
        let a = m.material.albedo(q, theta_i);
        Ok(FiberlutEval {
            lobes: a.lobes.map(FiberlutRgb::from),
            isotropic: a.isotropic.into(),
            total: a.total.into(),
        })
    };
    // SAFETY: forwarded pointer contracts (header).
    unsafe { with_material(m, q, out, f) }
}

/// Importance-sample θo, φ from three uniform numbers `u[3]` in [0, 1); [`Material::sample`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_sample(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    theta_i: f32,
    u: *const f32,
    out: *mut FiberlutSample,
) -> FiberlutStatus {
    let f = |m: &FiberlutMaterial, q: &Query| {
        // SAFETY: the caller guarantees `u` is NULL or 3 readable floats.
        let u = unsafe { read_vec3(u) }?;
        finite(&[theta_i])?;
        m.material
            .sample(q, theta_i, u)
            .map(FiberlutSample::from)
            .ok_or(FIBERLUT_NO_SAMPLE)
    };
    // SAFETY: forwarded pointer contracts (header).
    unsafe { with_material(m, q, out, f) }
}

/// [`fiberlut_eval`] from world directions: fiber tangent `u` (root → tip), `wi`, `wo`
/// pointing away from the fiber, none needing normalization; [`Material::eval_world`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_eval_world(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    u: *const f32,
    wi: *const f32,
    wo: *const f32,
    out: *mut FiberlutEval,
) -> FiberlutStatus {
    let f = |m: &FiberlutMaterial, q: &Query| {
        // SAFETY: the caller guarantees each is NULL or 3 readable floats.
        let (u, wi, wo) = unsafe { (read_vec3(u)?, read_vec3(wi)?, read_vec3(wo)?) };
        m.material
            .eval_world(q, u, wi, wo)
            .map(FiberlutEval::from)
            .ok_or(FIBERLUT_ERROR_INVALID_ARGUMENT)
    };
    // SAFETY: forwarded pointer contracts (header).
    unsafe { with_material(m, q, out, f) }
}

/// [`fiberlut_pdf`] from world directions; [`Material::pdf_world`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_pdf_world(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    u: *const f32,
    wi: *const f32,
    wo: *const f32,
    out: *mut f32,
) -> FiberlutStatus {
    let f = |m: &FiberlutMaterial, q: &Query| {
        // SAFETY: the caller guarantees each is NULL or 3 readable floats.
        let (u, wi, wo) = unsafe { (read_vec3(u)?, read_vec3(wi)?, read_vec3(wo)?) };
        m.material
            .pdf_world(q, u, wi, wo)
            .ok_or(FIBERLUT_ERROR_INVALID_ARGUMENT)
    };
    // SAFETY: forwarded pointer contracts (header).
    unsafe { with_material(m, q, out, f) }
}

/// [`fiberlut_sample`] about tangent `u` for world direction `wi`; writes the unit outgoing
/// direction to `wo_out[3]` (zeros unless the status is `FIBERLUT_OK`);
/// [`Material::sample_world`].
#[no_mangle]
pub unsafe extern "C" fn fiberlut_sample_world(
    m: *const FiberlutMaterial,
    q: *const FiberlutQuery,
    u: *const f32,
    wi: *const f32,
    rnd: *const f32,
    wo_out: *mut f32,
    out: *mut FiberlutSample,
) -> FiberlutStatus {
    guard(FIBERLUT_ERROR_PANIC, || {
        let mut wo = [0.0f32; 3];
        let f = |m: &FiberlutMaterial, q: &Query| {
            if wo_out.is_null() {
                return Err(FIBERLUT_ERROR_NULL_ARGUMENT);
            }
            // SAFETY: the caller guarantees each is NULL or 3 readable floats.
            let (u, wi, rnd) = unsafe { (read_vec3(u)?, read_vec3(wi)?, read_vec3(rnd)?) };
            // The runtime answers None both for a degenerate vector and for "nothing to
            // sample"; tell them apart here with its own test (a positive, finite norm).
            let norm_ok = |v: [f32; 3]| {
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                n > 0.0 && n.is_finite()
            };
            if !(norm_ok(u) && norm_ok(wi)) {
                return Err(FIBERLUT_ERROR_INVALID_ARGUMENT);
            }
            let ws = m
                .material
                .sample_world(q, u, wi, rnd)
                .ok_or(FIBERLUT_NO_SAMPLE)?;
            wo = ws.wo;
            Ok(ws.sample.into())
        };
        // SAFETY: forwarded pointer contracts (header).
        let status = unsafe { with_material(m, q, out, f) };
        if !wo_out.is_null() {
            // SAFETY: non-NULL, and the caller guarantees 3 writable floats.
            unsafe { ptr::write_unaligned(wo_out as *mut [f32; 3], wo) };
        }
        status
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guard_catches_panics() {
        let r = guard(FIBERLUT_ERROR_PANIC, || -> FiberlutStatus {
            panic!("deliberate test panic")
        });
        assert_eq!(r, FIBERLUT_ERROR_PANIC);
        assert_eq!(guard(FIBERLUT_ERROR_PANIC, || FIBERLUT_OK), FIBERLUT_OK);
    }
}
