//! The C ABI of the sinterdem contact laws: `include/sinterdem.h`, built as
//! `libsinterdem_capi.a` and `libsinterdem_capi.so` (`docs/capi.md`).
//!
//! A host code (a LAMMPS pair style, a C or C++ DEM code) makes a law from TOML text in the
//! scene `[law]` schema, keeps each contact's state as [`sinterdem_law_state_size`] doubles in
//! its own arrays, prepares the law once per step and evaluates its contacts one by one or in
//! batches. Every entry point checks its pointers, catches panics, and reports failures as a
//! [`Status`] with a message from [`sinterdem_last_error`]; the evaluate calls allocate
//! nothing (a message is formatted on failure only).
//!
//! The functions are `unsafe` to call from Rust: they take raw pointers, which must be NULL or
//! valid for the documented number of elements (and not overlap an output). The tests call
//! them the way C does.

#![warn(missing_docs)]

mod handle;
mod law_file;
mod state;
mod status;

pub use handle::{Batch, Contact, DEFAULT_TEMPERATURE, Force, Handle, Sink};
pub use law_file::LawText;
pub use state::StateDoubles;
pub use status::{Failure, Status};

use status::guard;
use std::ffi::{CStr, c_char, c_int};
use std::ptr;

/// `SINTERDEM_ABI_VERSION` of `include/sinterdem.h`.
pub const ABI_VERSION: u32 = 1;

/// The header, for hosts that generate bindings from Rust (and for the test that checks it
/// against the exported symbols).
pub const HEADER: &str = include_str!("../include/sinterdem.h");

/// `*p`, or a NULL-pointer failure naming `name` in `function`.
///
/// # Safety
/// `p` is NULL or valid for reads of a `T`.
unsafe fn deref<'a, T>(p: *const T, function: &str, name: &str) -> Result<&'a T, Failure> {
    // SAFETY: the caller's contract.
    unsafe { p.as_ref() }.ok_or_else(|| Failure::null(function, name))
}

/// `*p` for writing, or a NULL-pointer failure.
///
/// # Safety
/// `p` is NULL or valid for writes of a `T`, and nothing else refers to it during the call.
unsafe fn deref_mut<'a, T>(p: *mut T, function: &str, name: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: the caller's contract.
    unsafe { p.as_mut() }.ok_or_else(|| Failure::null(function, name))
}

/// `len` doubles at `p` (none for `len = 0`, whatever `p`), or a NULL or alignment failure.
///
/// # Safety
/// `p` is NULL or valid for reads of `len` doubles.
unsafe fn doubles<'a>(p: *const f64, len: usize, function: &str, name: &str) -> Result<&'a [f64], Failure> {
    if len == 0 {
        return Ok(&[]);
    }
    check_pointer(p, function, name)?;
    // SAFETY: non-NULL and aligned, and the caller's contract for the length.
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// `len` doubles at `p` for writing, as [`doubles`].
///
/// # Safety
/// `p` is NULL or valid for writes of `len` doubles, not overlapping another argument.
unsafe fn doubles_mut<'a, T>(
    p: *mut T,
    len: usize,
    function: &str,
    name: &str,
) -> Result<&'a mut [T], Failure> {
    if len == 0 {
        return Ok(&mut []);
    }
    check_pointer(p, function, name)?;
    // SAFETY: non-NULL and aligned, and the caller's contract for the length and aliasing.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

/// A NULL or misaligned array pointer is a failure.
fn check_pointer<T>(p: *const T, function: &str, name: &str) -> Result<(), Failure> {
    if p.is_null() {
        return Err(Failure::null(function, name));
    }
    if !p.is_aligned() {
        return Err(Failure::new(
            Status::Argument,
            format!(
                "{function}: {name} = {p:p} is not aligned to {} bytes",
                align_of::<T>()
            ),
        ));
    }
    Ok(())
}

/// `*out` = a boxed `make()`, or NULL when `make` fails.
///
/// # Safety
/// `out` is NULL or valid for a write.
unsafe fn hand_out(
    function: &str,
    out: *mut *mut Handle,
    make: impl FnOnce() -> Result<Handle, Failure>,
) -> Status {
    guard(function, || {
        // SAFETY: the caller's contract.
        let out = unsafe { deref_mut(out, function, "out") }?;
        *out = ptr::null_mut();
        *out = Box::into_raw(Box::new(make()?));
        Ok(())
    })
}

/// `SINTERDEM_ABI_VERSION` of the library.
#[unsafe(no_mangle)]
pub extern "C" fn sinterdem_abi_version() -> u32 {
    ABI_VERSION
}

/// This thread's last error message, `""` if none; never NULL. Valid until the next failing
/// call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn sinterdem_last_error() -> *const c_char {
    status::last_error()
}

/// A static name of `status`; `"unknown status"` for a value that is not one.
#[unsafe(no_mangle)]
pub extern "C" fn sinterdem_status_name(status: c_int) -> *const c_char {
    let name = Status::ALL
        .iter()
        .find(|(s, _)| *s as c_int == status)
        .map_or("unknown status\0", |(s, _)| s.describe());
    name.as_ptr().cast()
}

/// Builds a law from the NUL-terminated TOML text `text` into `*out` (NULL on failure).
///
/// # Safety
/// `text` is NULL or a NUL-terminated string; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_new(text: *const c_char, out: *mut *mut Handle) -> Status {
    const F: &str = "sinterdem_law_new";
    // SAFETY: the caller's contract.
    unsafe {
        hand_out(F, out, || {
            let text = utf8(text, F, "toml_text")?;
            Ok(Handle::new(LawText::parse(text)?))
        })
    }
}

/// The UTF-8 string at `p`.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string that outlives the result.
unsafe fn utf8<'a>(p: *const c_char, function: &str, name: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::null(function, name));
    }
    // SAFETY: non-NULL and the caller's contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|e| Failure::new(Status::Toml, format!("{name} is not UTF-8: {e}")))
}

/// [`sinterdem_law_new`] on the contents of the file `path`; messages start with `"<path>: "`.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_from_file(path: *const c_char, out: *mut *mut Handle) -> Status {
    const F: &str = "sinterdem_law_from_file";
    // SAFETY: the caller's contract.
    unsafe {
        hand_out(F, out, || {
            let path = utf8(path, F, "path")?;
            let text = std::fs::read_to_string(path)
                .map_err(|e| Failure::new(Status::Io, format!("{path}: cannot read it: {e}")))?;
            let text = LawText::parse(&text)
                .map_err(|f| Failure::new(f.status, format!("{path}: {}", f.message)))?;
            Ok(Handle::new(text))
        })
    }
}

/// A copy of `law`, prepared as it is, into `*out` (NULL on failure).
///
/// # Safety
/// `law` is NULL or a live law; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_clone(law: *const Handle, out: *mut *mut Handle) -> Status {
    const F: &str = "sinterdem_law_clone";
    // SAFETY: the caller's contract.
    unsafe { hand_out(F, out, || Ok(deref(law, F, "law")?.clone())) }
}

/// Frees a law; NULL is a no-op.
///
/// # Safety
/// `law` is NULL or a law from this library not freed before, not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_free(law: *mut Handle) {
    if !law.is_null() {
        guard("sinterdem_law_free", || {
            // SAFETY: the caller's contract: it came from `Box::into_raw` in `hand_out`.
            drop(unsafe { Box::from_raw(law) });
            Ok(())
        });
    }
}

/// The law's kind (static, NUL-terminated); NULL for a NULL law.
///
/// # Safety
/// `law` is NULL or a live law.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_kind(law: *const Handle) -> *const c_char {
    // SAFETY: the caller's contract.
    unsafe { law.as_ref() }.map_or(ptr::null(), |l| l.kind().as_ptr().cast())
}

/// Doubles per contact state into `*out`.
///
/// # Safety
/// `law` is NULL or a live law; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_state_size(law: *const Handle, out: *mut usize) -> Status {
    // SAFETY: the caller's contract.
    unsafe { query("sinterdem_law_state_size", law, out, |law| Ok(law.state_size())) }
}

/// `*out = value(law)`, after checking both pointers.
///
/// # Safety
/// `law` is NULL or a live law; `out` is NULL or valid for a write.
unsafe fn query<T>(
    function: &str,
    law: *const Handle,
    out: *mut T,
    value: impl FnOnce(&Handle) -> Result<T, Failure>,
) -> Status {
    guard(function, || {
        // SAFETY: the caller's contract.
        let (law, out) = unsafe { (deref(law, function, "law")?, deref_mut(out, function, "out")?) };
        *out = value(law)?;
        Ok(())
    })
}

/// 1 into `*out` if the law file had a `[process] temperature`, else 0.
///
/// # Safety
/// `law` is NULL or a live law; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_has_temperature(law: *const Handle, out: *mut c_int) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        query("sinterdem_law_has_temperature", law, out, |law| {
            Ok(c_int::from(law.has_temperature()))
        })
    }
}

/// The law file's temperature at `time` (or 293.15 K) into `*out`.
///
/// # Safety
/// `law` is NULL or a live law; `out` is NULL or valid for a write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_temperature_at(
    law: *const Handle,
    time: f64,
    out: *mut f64,
) -> Status {
    // SAFETY: the caller's contract.
    unsafe {
        query("sinterdem_law_temperature_at", law, out, |law| {
            law.temperature_at(time)
        })
    }
}

/// Prepares `law` for a step of `dt` s at `time` s and `temperature` K.
///
/// # Safety
/// `law` is NULL or a live law that no other thread uses during the call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_prepare(
    law: *mut Handle,
    dt: f64,
    time: f64,
    temperature: f64,
) -> Status {
    const F: &str = "sinterdem_law_prepare";
    guard(F, || {
        // SAFETY: the caller's contract.
        let law = unsafe { deref_mut(law, F, "law") }?;
        law.prepare(dt, time, temperature)
    })
}

/// [`sinterdem_law_prepare`] at the law file's temperature at `time`.
///
/// # Safety
/// As [`sinterdem_law_prepare`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sinterdem_law_prepare_scheduled(law: *mut Handle, dt: f64, time: f64) -> Status {
    const F: &str = "sinterdem_law_prepare_scheduled";
    guard(F, || {
        // SAFETY: the caller's contract.
        let law = unsafe { deref_mut(law, F, "law") }?;
        let temperature = law.temperature_at(time)?;
        law.prepare(dt, time, temperature)
    })
}

/// The state doubles of a single-contact call: none for a stateless law, whatever `p`.
///
/// # Safety
/// `p` is NULL or valid for `len` doubles.
unsafe fn state_of<'a>(
    law: &Handle,
    p: *mut f64,
    len: usize,
    function: &str,
) -> Result<&'a mut [f64], Failure> {
    if law.state_size() == 0 {
        return Ok(&mut []);
    }
    law.check_state(len, "state_len")?;
    // SAFETY: the caller's contract.
    unsafe { doubles_mut(p, len, function, "state") }
}

/// Advances one contact over the prepared step; its force into `*out`.
///
/// # Safety
/// `law` is NULL or a live law; `state` is NULL or valid for `state_len` doubles; `out` is
/// NULL or valid for a write; `state` and `out` do not overlap.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments, reason = "the C signature")]
pub unsafe extern "C" fn sinterdem_law_evaluate(
    law: *const Handle,
    overlap: f64,
    normal_velocity: f64,
    radius_i: f64,
    radius_j: f64,
    mass_i: f64,
    mass_j: f64,
    state: *mut f64,
    state_len: usize,
    out: *mut Force,
) -> Status {
    let contact = Contact {
        overlap,
        normal_velocity,
        radius_i,
        radius_j,
        mass_i,
        mass_j,
    };
    // SAFETY: the caller's contract.
    unsafe {
        one_contact(
            "sinterdem_law_evaluate",
            law,
            state,
            state_len,
            (out, "out"),
            |law, state, out| law.evaluate(&contact, state, out),
        )
    }
}

/// [`sinterdem_law_evaluate`] writing the total force only (N) into `*force`: the cheapest
/// call for a host's pair loop.
///
/// # Safety
/// As [`sinterdem_law_evaluate`], `force` for `out`.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments, reason = "the C signature")]
pub unsafe extern "C" fn sinterdem_law_evaluate_force(
    law: *const Handle,
    overlap: f64,
    normal_velocity: f64,
    radius_i: f64,
    radius_j: f64,
    mass_i: f64,
    mass_j: f64,
    state: *mut f64,
    state_len: usize,
    force: *mut f64,
) -> Status {
    let contact = Contact {
        overlap,
        normal_velocity,
        radius_i,
        radius_j,
        mass_i,
        mass_j,
    };
    // SAFETY: the caller's contract.
    unsafe {
        one_contact(
            "sinterdem_law_evaluate_force",
            law,
            state,
            state_len,
            (force, "force"),
            |law, state, out| law.evaluate(&contact, state, out),
        )
    }
}

/// The part the single-contact calls share: checks `law`, the output pointer `out` (called
/// `name` in the header) and the state pointer, then runs `op(law, state, out)`.
///
/// # Safety
/// As [`sinterdem_law_evaluate`].
unsafe fn one_contact<T>(
    function: &str,
    law: *const Handle,
    state: *mut f64,
    state_len: usize,
    (out, name): (*mut T, &str),
    op: impl FnOnce(&Handle, &mut [f64], &mut T) -> Result<(), Failure>,
) -> Status {
    guard(function, || {
        // SAFETY: the caller's contract.
        let (law, out) = unsafe { (deref(law, function, "law")?, deref_mut(out, function, name)?) };
        // SAFETY: the caller's contract.
        let state = unsafe { state_of(law, state, state_len, function) }?;
        op(law, state, out)
    })
}

/// Evaluates `count` contacts given as arrays; totals into `force`, every part into `detail`
/// if not NULL.
///
/// # Safety
/// `law` is NULL or a live law; every input array is NULL or valid for `count` doubles;
/// `state` is NULL or valid for `(count - 1) * state_stride + state_size` doubles; `force`
/// and `detail` are NULL or valid for `count` elements; no output overlaps another argument.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments, reason = "the C signature")]
pub unsafe extern "C" fn sinterdem_law_evaluate_batch(
    law: *const Handle,
    count: usize,
    overlap: *const f64,
    normal_velocity: *const f64,
    radius_i: *const f64,
    radius_j: *const f64,
    mass_i: *const f64,
    mass_j: *const f64,
    state: *mut f64,
    state_stride: usize,
    force: *mut f64,
    detail: *mut Force,
) -> Status {
    const F: &str = "sinterdem_law_evaluate_batch";
    guard(F, || {
        // SAFETY: the caller's contract.
        let law = unsafe { deref(law, F, "law") }?;
        if count == 0 {
            return Ok(());
        }
        let size = law.state_size();
        let state_len = if size == 0 {
            0
        } else {
            law.check_state(state_stride, "state_stride")?;
            (count - 1)
                .checked_mul(state_stride)
                .and_then(|n| n.checked_add(size))
                .ok_or_else(|| {
                    Failure::new(
                        Status::Argument,
                        format!("{F}: count = {count} times state_stride = {state_stride} overflows"),
                    )
                })?
        };
        // SAFETY: the caller's contract, for each array.
        let mut batch = unsafe {
            Batch {
                overlap: doubles(overlap, count, F, "overlap")?,
                normal_velocity: doubles(normal_velocity, count, F, "normal_velocity")?,
                radius_i: doubles(radius_i, count, F, "radius_i")?,
                radius_j: doubles(radius_j, count, F, "radius_j")?,
                mass_i: doubles(mass_i, count, F, "mass_i")?,
                mass_j: doubles(mass_j, count, F, "mass_j")?,
                state: doubles_mut(state, state_len, F, "state")?,
                stride: state_stride,
                force: doubles_mut(force, count, F, "force")?,
                detail: if detail.is_null() {
                    None
                } else {
                    Some(doubles_mut(detail, count, F, "detail")?)
                },
            }
        };
        law.batch(&mut batch)
    })
}

/// Starts the law on a contact carrying `force` N: its state into `state`, its force now into
/// `*out`.
///
/// # Safety
/// As [`sinterdem_law_evaluate`].
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments, reason = "the C signature")]
pub unsafe extern "C" fn sinterdem_law_activate(
    law: *const Handle,
    overlap: f64,
    normal_velocity: f64,
    radius_i: f64,
    radius_j: f64,
    mass_i: f64,
    mass_j: f64,
    force: f64,
    state: *mut f64,
    state_len: usize,
    out: *mut Force,
) -> Status {
    let contact = Contact {
        overlap,
        normal_velocity,
        radius_i,
        radius_j,
        mass_i,
        mass_j,
    };
    // SAFETY: the caller's contract.
    unsafe {
        one_contact(
            "sinterdem_law_activate",
            law,
            state,
            state_len,
            (out, "out"),
            |law, state, out| law.activate(&contact, force, state, out),
        )
    }
}
