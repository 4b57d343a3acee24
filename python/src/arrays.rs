//! Views of the numpy buffers the Python layer hands over, and the parallel loop over them.

use pyo3::prelude::*;
use rayon::prelude::*;

/// Elements per parallel task; below two blocks the loop runs on the calling thread.
pub const BLOCK: usize = 8192;

/// A contiguous `float32` input array: its address and its length in elements.
#[derive(Clone, Copy, Debug)]
pub struct In {
    pub addr: usize,
    pub len: usize,
}

/// A contiguous output array (`float32`, or `int8` for [`Out::i8`]).
#[derive(Clone, Copy, Debug)]
pub struct Out {
    pub addr: usize,
    pub len: usize,
}

impl In {
    /// The array as a slice.
    ///
    /// # Safety
    /// `addr` must be the data pointer of a live, C-contiguous, aligned `float32` numpy array
    /// of at least `len` elements that nothing writes while the slice lives. Only the wrappers
    /// of `fiberlut/_arrays.py` call into this module, and they guarantee that: they build the
    /// array with `np.ascontiguousarray(..., dtype=np.float32)`, check its size and keep a
    /// reference to it until the call returns.
    pub unsafe fn slice<'a>(self) -> &'a [f32] {
        if self.len == 0 {
            return &[];
        }
        // SAFETY: the caller's contract above.
        unsafe { std::slice::from_raw_parts(self.addr as *const f32, self.len) }
    }
}

/// The input array `(address, length)` that a wrapper of `fiberlut/_arrays.py` passes.
///
/// # Safety
/// As [`In::slice`].
pub unsafe fn input<'a>((addr, len): (usize, usize)) -> &'a [f32] {
    // SAFETY: the caller's contract.
    unsafe { In { addr, len }.slice() }
}

impl Out {
    /// # Safety
    /// As [`In::slice`], for an array this call owns exclusively (freshly allocated with
    /// `np.empty` by the wrapper and not visible to any other code before the call returns).
    pub unsafe fn f32<'a>(self) -> &'a mut [f32] {
        if self.len == 0 {
            return &mut [];
        }
        // SAFETY: the caller's contract above.
        unsafe { std::slice::from_raw_parts_mut(self.addr as *mut f32, self.len) }
    }

    /// # Safety
    /// As [`Out::f32`], for an `int8` array.
    pub unsafe fn i8<'a>(self) -> &'a mut [i8] {
        if self.len == 0 {
            return &mut [];
        }
        // SAFETY: the caller's contract above.
        unsafe { std::slice::from_raw_parts_mut(self.addr as *mut i8, self.len) }
    }
}

/// Run `f(range)` over `0..n` in blocks of [`BLOCK`], in parallel when there are at least two
/// blocks. `f` writes the outputs of the elements of its range only.
pub fn for_blocks(n: usize, f: impl Fn(std::ops::Range<usize>) + Sync + Send) {
    if n < 2 * BLOCK {
        f(0..n);
        return;
    }
    let blocks = n.div_ceil(BLOCK);
    (0..blocks)
        .into_par_iter()
        .for_each(|b| f(b * BLOCK..((b + 1) * BLOCK).min(n)));
}

/// A pointer that may be shared between the tasks of [`for_blocks`]: each task writes a
/// disjoint range of elements.
#[derive(Clone, Copy)]
pub struct Shared<T>(pub *mut T);
// SAFETY: tasks write disjoint elements (see `for_blocks`), and the buffer outlives the loop.
unsafe impl<T> Send for Shared<T> {}
// SAFETY: as above.
unsafe impl<T> Sync for Shared<T> {}

impl<T: Copy> Shared<T> {
    pub fn of(s: &mut [T]) -> Shared<T> {
        Shared(s.as_mut_ptr())
    }
    /// Write element `i`.
    ///
    /// # Safety
    /// `i` is in bounds of the slice this was made from, and no other task writes it.
    #[inline(always)]
    pub unsafe fn set(self, i: usize, v: T) {
        // SAFETY: the caller's contract above.
        unsafe { *self.0.add(i) = v }
    }
}

/// The first element of `xs` that is not finite or (when `bound` is given) lies outside
/// [−bound, bound].
pub fn first_bad(xs: &[f32], bound: Option<f32>) -> Option<(usize, f32)> {
    xs.iter().copied().enumerate().find(|&(_, x)| match bound {
        // NaN fails both comparisons, so it is reported too.
        Some(b) => x.is_nan() || x.abs() > b,
        None => !x.is_finite(),
    })
}

/// The limit accepted for a longitudinal angle: π/2 and its f32 rounding.
pub const HALF_PI_F32: f32 = core::f32::consts::FRAC_PI_2 * (1.0 + 2.0 * f32::EPSILON);

/// Check longitudinal angles (radians): finite and within [−π/2, π/2].
pub fn check_theta(name: &str, xs: &[f32]) -> PyResult<()> {
    if let Some((i, v)) = first_bad(xs, Some(HALF_PI_F32)) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid {name}: {v} at index {i} (must be finite and lie in [-pi/2, pi/2] radians)"
        )));
    }
    Ok(())
}

/// Check that every value is finite.
pub fn check_finite(name: &str, xs: &[f32]) -> PyResult<()> {
    if let Some((i, v)) = first_bad(xs, None) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid {name}: {v} at index {i} (must be finite)"
        )));
    }
    Ok(())
}

/// Check uniform numbers: in [0, 1].
pub fn check_unit(name: &str, xs: &[f32]) -> PyResult<()> {
    if let Some((i, v)) = xs
        .iter()
        .copied()
        .enumerate()
        .find(|&(_, x)| !(0.0..=1.0).contains(&x))
    {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "invalid {name}: {v} at index {i} (must lie in [0, 1])"
        )));
    }
    Ok(())
}

/// Threads of the rayon pool the native functions use.
#[pyfunction]
pub fn thread_count() -> usize {
    rayon::current_num_threads()
}
