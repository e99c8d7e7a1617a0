//! What the exported C functions of both FMI versions share: the guard every call passes
//! (instance lookup, the version's table of allowed states, `catch_unwind`, logging), host-array
//! access, the bodies of the typed get/set and FMU-state functions, and the macros that write
//! the functions themselves, so that each exported function of `ffi` (FMI 2.0) and
//! `fmi3::ffi` (FMI 3.0) is one line of its own (the dependency points from them to here only).
//!
//! A module that invokes the macros names four things: `Handle` (the instance pointer type),
//! `Status` (the status type), `Boxed` (the type behind the handle, see [`Boxed`]) and `Call`
//! (its version's functions, see [`CallTable`]).

use crate::instance::{error, Instance, Res};
use crate::logging::{Category, Logger};
use crate::machine::{CallTable, State};
use fmi_sys::fmi2::{fmi2Status, fmi2Status_fmi2Error, fmi2Status_fmi2Fatal, fmi2Status_fmi2OK};
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// FMI 2.0 and 3.0 share the status codes (checked in `fmi3::ffi`).
const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// The text of a panic payload.
pub(crate) fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".into())
}

/// A type a C handle points to: it was boxed by its version's instantiate function and carries
/// a magic number while alive.
pub(crate) trait Boxed: Sized {
    /// Whether this is a live instance of its type (the magic check catches some host mistakes,
    /// such as an FMI 2.0 component passed to an FMI 3.0 function).
    fn is_live(&self) -> bool;

    /// The shared instance.
    fn instance(&mut self) -> &mut Instance;
}

impl Boxed for Instance {
    fn is_live(&self) -> bool {
        self.magic == crate::instance::INSTANCE_MAGIC
    }

    fn instance(&mut self) -> &mut Instance {
        self
    }
}

/// The `T` behind `handle`, if `handle` is non-NULL and points to a live one.
///
/// # Safety
/// `handle` must be NULL or come from `Box::into_raw` of a `T` (of this FMU's instantiate
/// function) and not be freed yet, and the host must not use it from two threads at once.
pub(crate) unsafe fn lookup<'a, T: Boxed>(handle: *mut c_void) -> Option<&'a mut T> {
    if handle.is_null() {
        return None;
    }
    // SAFETY: per this function's contract `handle` points to a live `T`.
    let boxed = unsafe { &mut *handle.cast::<T>() };
    boxed.is_live().then_some(boxed)
}

/// The guard of every exported function of both versions: looks the instance up, logs the call
/// (logCalls), refuses it with the call table's message in a state where it is not allowed,
/// runs `body`, logs a failure under its status's category, and turns a panic into fmiFatal
/// (state Fatal) instead of unwinding into the host.
///
/// # Safety
/// As [`lookup`]: `handle` is NULL or a live `T` of this FMU.
pub(crate) unsafe fn guard<T: Boxed, C: CallTable>(
    handle: *mut c_void,
    call: C,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance) -> Res,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    let Some(boxed) = (unsafe { lookup::<T>(handle) }) else { return ERROR };
    guarded(boxed.instance(), call, args, body)
}

/// [`guard`] for an instance already looked up.
pub(crate) fn guarded<C: CallTable>(
    inst: &mut Instance,
    call: C,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance) -> Res,
) -> fmi2Status {
    let name = call.name();
    inst.logger.debug(Category::Calls, || format!("{name}({})", args()));
    if let Some(msg) = call.refusal(inst.state) {
        inst.logger.status(ERROR, &msg);
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(Ok(())) => OK,
        Ok(Err(f)) => {
            // An empty message marks an early return the host asked for (stop_at_heel_strike):
            // a status, not a problem to report (the step itself is logged under logEvents).
            if !f.message.is_empty() {
                inst.logger.status(f.status, &f.message);
            }
            f.status
        }
        Err(p) => {
            inst.state = State::Fatal;
            inst.logger.status(
                FATAL,
                &format!("{name}: internal error (panic: {}); the instance is unusable", panic_text(&*p)),
            );
            FATAL
        }
    }
}

/// Frees the `T` behind `handle` and every FMU state it holds (NULL or a dead handle is
/// ignored); `name` is the C function, for the call log. Never unwinds.
///
/// # Safety
/// As [`lookup`]; `handle` must not be used afterwards.
pub(crate) unsafe fn free<T: Boxed>(handle: *mut c_void, name: &str) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded contract.
        if let Some(boxed) = unsafe { lookup::<T>(handle) } {
            boxed.instance().logger.debug(Category::Calls, || format!("{name}()"));
            // SAFETY: `handle` came from `Box::into_raw` of a `T` and is freed once (the host
            // must not free an instance twice); Drop clears the magic and frees the states.
            drop(unsafe { Box::from_raw(handle.cast::<T>()) });
        }
    }));
}

/// Runs an instantiate function's body (which logs its own errors and returns NULL on them);
/// a panic is logged through `logger` (made only then) and gives NULL too. `name` is the C function.
pub(crate) fn instantiate(
    name: &str,
    body: impl FnOnce() -> *mut c_void,
    logger: impl FnOnce() -> Logger,
) -> *mut c_void {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|p| {
        logger().status(FATAL, &format!("{name}: internal error (panic: {})", panic_text(&*p)));
        std::ptr::null_mut()
    })
}

/// The checks both instantiate functions make: a non-empty UTF-8 instance name and the
/// interface identity this binary was built with (`what`: the argument, `whose`: its name in
/// the message). Returns the name.
pub(crate) fn check_instantiation<'a>(
    name: Option<&'a str>,
    given: Option<&str>,
    ours: &str,
    what: &str,
    whose: &str,
) -> Result<&'a str, String> {
    let name = name.filter(|n| !n.is_empty()).ok_or("instanceName must be a non-empty UTF-8 string")?;
    match given {
        Some(g) if g == ours => Ok(name),
        Some(g) => Err(format!(
            "{what} {g} does not match this binary's {whose} {ours} (modelDescription.xml and binary differ)"
        )),
        None => Err(format!("{what} is NULL")),
    }
}

/// A slice from a host array (`n` = 0 allows NULL).
///
/// # Safety
/// If `p` is non-NULL it must be valid for reading `n` values for the duration of the call.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Res<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(p.is_null(), n, std::mem::size_of::<T>(), what)?;
    // SAFETY: non-NULL, length bounded, and valid for `n` reads per this function's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from a host array (`n` = 0 allows NULL).
///
/// # Safety
/// If `p` is non-NULL it must be valid for writing `n` values and not aliased during the call.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Res<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(p.is_null(), n, std::mem::size_of::<T>(), what)?;
    // SAFETY: non-NULL, length bounded, valid and unaliased for `n` writes per the contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A host array of `n` > 0 elements of `size` bytes must be non-NULL and addressable.
fn check_array(null: bool, n: usize, size: usize, what: &str) -> Res {
    if null {
        return Err(error(format!("`{what}` is NULL but its length is {n}")));
    }
    if n > isize::MAX as usize / size.max(1) {
        return Err(error(format!("`{what}` length {n} is too large")));
    }
    Ok(())
}

/// Writes through a host out-pointer.
///
/// # Safety
/// If non-NULL, `p` must be valid for one write.
pub(crate) unsafe fn write_out<T>(p: *mut T, v: T, what: &str) -> Res {
    if p.is_null() {
        return Err(error(format!("`{what}` is NULL")));
    }
    // SAFETY: non-NULL and valid for one write per the contract.
    unsafe { p.write(v) };
    Ok(())
}

/// A host C string as UTF-8 (`None` for NULL or invalid UTF-8).
///
/// # Safety
/// If non-NULL, `p` must point to a NUL-terminated string valid for the call.
pub(crate) unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated per the contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// Value references for the call log: the first 16 and the count.
pub(crate) fn vr_list(vr: &[u32]) -> String {
    let v: Vec<String> = vr.iter().take(16).map(|x| x.to_string()).collect();
    if vr.len() > 16 {
        format!("[{}, …] ({} values)", v.join(", "), vr.len())
    } else {
        format!("[{}]", v.join(", "))
    }
}

/// `vr=[...]` for the call log.
///
/// # Safety
/// `vr` must be NULL or valid for `n` reads.
pub(crate) unsafe fn log_refs(vr: *const u32, n: usize) -> String {
    // SAFETY: forwarded contract.
    format!("vr={}", unsafe { slice(vr, n, "vr") }.map(vr_list).unwrap_or_default())
}

/// A value a host passes to a set function, as the call log shows it.
pub(crate) trait LogValue {
    /// The value in the call log.
    ///
    /// # Safety
    /// A string pointer must be NULL or NUL-terminated.
    unsafe fn log_text(&self) -> String;
}

macro_rules! log_as_debug {
    ($($t:ty),*) => {
        $(impl LogValue for $t {
            unsafe fn log_text(&self) -> String {
                format!("{self:?}")
            }
        })*
    };
}
log_as_debug!(f32, f64, i8, u8, i16, u16, i32, u32, i64, u64);

impl LogValue for *const c_char {
    unsafe fn log_text(&self) -> String {
        // SAFETY: forwarded contract.
        unsafe { c_str(*self) }.map_or_else(|| "NULL".into(), |s| format!("{s:?}"))
    }
}

/// `vr=[...], value=[...]` for the call log.
///
/// # Safety
/// `vr` and `values` must be NULL or valid for their counts; strings NUL-terminated.
pub(crate) unsafe fn log_refs_values<T: LogValue>(
    vr: *const u32,
    n: usize,
    values: *const T,
    n_values: usize,
) -> String {
    // SAFETY: forwarded contract.
    let (refs, vals) = unsafe { (log_refs(vr, n), slice(values, n_values, "value")) };
    // SAFETY: forwarded contract (each string NULL or NUL-terminated).
    let vals: Vec<String> = vals.map(|v| v.iter().map(|x| unsafe { x.log_text() }).collect()).unwrap_or_default();
    format!("{refs}, value=[{}]", vals.join(", "))
}

/// Every variable is a scalar: `n_values` must equal `n_refs` (FMI 3.0 passes both).
pub(crate) fn check_counts(func: &str, n_refs: usize, n_values: usize) -> Res {
    if n_refs == n_values {
        Ok(())
    } else {
        Err(error(format!(
            "{func}: nValues = {n_values} but nValueReferences = {n_refs}; every variable of this FMU is a scalar"
        )))
    }
}

/// The arrays of a get call as slices (`n_values` values for `n_refs` value references).
///
/// # Safety
/// The arrays must be NULL or valid for their counts (values for writing, unaliased).
pub(crate) unsafe fn get_arrays<'a, T>(
    func: &str,
    vr: *const u32,
    n_refs: usize,
    values: *mut T,
    n_values: usize,
) -> Res<(&'a [u32], &'a mut [T])> {
    check_counts(func, n_refs, n_values)?;
    // SAFETY: forwarded contract.
    unsafe { Ok((slice(vr, n_refs, "vr")?, slice_mut(values, n_values, "value")?)) }
}

/// The arrays of a set call as slices (`n_values` values for `n_refs` value references).
///
/// # Safety
/// The arrays must be NULL or valid for reading their counts.
pub(crate) unsafe fn set_arrays<'a, T>(
    func: &str,
    vr: *const u32,
    n_refs: usize,
    values: *const T,
    n_values: usize,
) -> Res<(&'a [u32], &'a [T])> {
    check_counts(func, n_refs, n_values)?;
    // SAFETY: forwarded contract.
    unsafe { Ok((slice(vr, n_refs, "vr")?, slice(values, n_values, "value")?)) }
}

/// Reads String variables into the host's array (valid until the next get-string call).
pub(crate) fn get_strings(inst: &mut Instance, vr: &[u32], out: &mut [*const c_char]) -> Res {
    let ptrs = inst.get_string(vr)?;
    out.copy_from_slice(&ptrs);
    Ok(())
}

/// Writes String variables from the host's C strings (NULL or non-UTF-8 ones are refused by
/// the batch check, naming the element).
///
/// # Safety
/// Each pointer must be NULL or a NUL-terminated string valid for the call.
pub(crate) unsafe fn set_strings(inst: &mut Instance, vr: &[u32], ptrs: &[*const c_char]) -> Res {
    let vals: Vec<Result<String, &'static str>> = ptrs
        .iter()
        .map(|p| {
            if p.is_null() {
                Err("is NULL")
            } else {
                // SAFETY: non-NULL, NUL-terminated per the contract.
                unsafe { c_str(*p) }.map(str::to_string).ok_or("is not valid UTF-8")
            }
        })
        .collect();
    inst.set_string(vr, &vals)
}

/// fmiSetDebugLogging's body: `n` category names at `categories`.
///
/// # Safety
/// `categories` must be NULL or hold `n` pointers, each NULL or a NUL-terminated string.
pub(crate) unsafe fn set_debug_logging(
    inst: &mut Instance,
    on: bool,
    categories: *const *const c_char,
    n: usize,
    func: &str,
) -> Res {
    // SAFETY: forwarded contract.
    let cats = unsafe { slice(categories, n, "categories")? };
    let mut names = Vec::with_capacity(cats.len());
    for (i, p) in cats.iter().enumerate() {
        // SAFETY: each entry is NULL or a NUL-terminated string per the contract.
        match unsafe { c_str(*p) } {
            Some(s) => names.push(s),
            None => return Err(error(format!("{func}: category {i} is NULL or not UTF-8"))),
        }
    }
    inst.logger.set_debug_logging(on, &names).map_err(|m| error(format!("{func}: {m}")))
}

/// The bodies of the FMU-state functions (`func` names the C function in messages; an FMU
/// state is a `*mut c_void` in both versions).
pub(crate) mod fmu_state {
    use super::{slice, slice_mut, write_out};
    use crate::instance::{error, FmuState, Instance, Res};
    use std::ffi::c_void;

    /// fmiGetFMUstate: a new state, or `*slot` (a state of this instance) overwritten.
    ///
    /// # Safety
    /// `slot` must be NULL or valid for one read and one write.
    pub unsafe fn get(inst: &mut Instance, slot: *mut *mut c_void, func: &str) -> Res {
        if slot.is_null() {
            return Err(error(format!("{func}: the FMU state pointer is NULL")));
        }
        // SAFETY: non-NULL and valid for a read per the contract.
        let existing = unsafe { *slot }.cast::<FmuState>();
        let p = inst.get_fmu_state(existing)?;
        // SAFETY: as above, valid for a write.
        unsafe { write_out(slot, p.cast::<c_void>(), "FMU state") }
    }

    /// fmiFreeFMUstate: frees `*slot` and sets it to NULL (a NULL `*slot` is ignored).
    ///
    /// # Safety
    /// `slot` must be NULL or valid for one read and one write.
    pub unsafe fn free(inst: &mut Instance, slot: *mut *mut c_void, func: &str) -> Res {
        if slot.is_null() {
            return Err(error(format!("{func}: the FMU state pointer is NULL")));
        }
        // SAFETY: non-NULL, valid for a read per the contract.
        let s = unsafe { *slot };
        if s.is_null() {
            return Ok(());
        }
        inst.free_fmu_state(s.cast())?;
        // SAFETY: valid for a write per the contract.
        unsafe { write_out(slot, std::ptr::null_mut(), "FMU state") }
    }

    /// fmiSerializedFMUstateSize into `size`, bytes.
    ///
    /// # Safety
    /// `size` must be NULL or valid for one write.
    pub unsafe fn size(inst: &mut Instance, state: *mut c_void, size: *mut usize) -> Res {
        let n = inst.serialized_size(state.cast())?;
        // SAFETY: valid for a write per the contract.
        unsafe { write_out(size, n, "size") }
    }

    /// fmiSerializeFMUstate into the host's `size` bytes at `buf`.
    ///
    /// # Safety
    /// `buf` must be NULL or valid for `size` writes.
    pub unsafe fn serialize(inst: &mut Instance, state: *mut c_void, buf: *mut u8, size: usize) -> Res {
        // SAFETY: valid for `size` writes per the contract.
        let buf = unsafe { slice_mut(buf, size, "serializedState")? };
        inst.serialize(state.cast(), buf)
    }

    /// fmiDeSerializeFMUstate: validates the bytes, then stores them in a new state or in `*slot`.
    ///
    /// # Safety
    /// `bytes` must be NULL or valid for `size` reads; `slot` NULL or valid for a read and a write.
    pub unsafe fn deserialize(
        inst: &mut Instance,
        bytes: *const u8,
        size: usize,
        slot: *mut *mut c_void,
        func: &str,
    ) -> Res {
        if slot.is_null() {
            return Err(error(format!("{func}: the FMU state pointer is NULL")));
        }
        // SAFETY: valid for `size` reads per the contract.
        let bytes = unsafe { slice(bytes, size, "serializedState")? };
        // SAFETY: non-NULL, valid for a read.
        let existing = unsafe { *slot }.cast::<FmuState>();
        let p = inst.deserialize(bytes, existing)?;
        // SAFETY: valid for a write.
        unsafe { write_out(slot, p.cast::<c_void>(), "FMU state") }
    }
}

/// One exported function over an instance: `fn name(args) -> Call: TYPE; [log text;] |instance| body`.
/// It writes the C function (the instance handle comes first), runs `body` through [`guard`]
/// with the call log `text` (or none), and checks the signature against the standard's typedef
/// `TYPE`. The body runs inside the function's one `unsafe` block: its contract is the standard's
/// pointer contract, which the host-array helpers of this module require.
macro_rules! export {
    (
        $(#[$meta:meta])*
        fn $name:ident($($arg:ident: $argty:ty),* $(,)?) -> $call:ident: $ty:ident;
        $(log $log:expr;)?
        |$i:pat_param| $body:expr
    ) => {
        $(#[$meta])*
        ///
        /// # Safety
        /// The instance must be NULL or a live instance of this FMU, not used from another
        /// thread during the call; pointer arguments as the standard requires (arrays valid for
        /// their counts, or NULL when a count is 0; strings NUL-terminated).
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: Handle $(, $arg: $argty)*) -> Status {
            // SAFETY: this function's contract above is the contract of `guard` and of the
            // host-array helpers the body calls (`slice`, `write_out`, `c_str`, ...).
            unsafe {
                $crate::c_api::guard::<Boxed, _>(instance, Call::$call, $crate::c_api::export!(@log $($log)?), |$i| $body)
            }
        }
        const _: $ty = Some($name);
    };
    (@log) => { String::new };
    (@log $log:expr) => { || $log };
}
pub(crate) use export;

/// A typed get function: `getter!(name -> Call: TYPE, element type[, count argument] => read)`,
/// where `read(instance, value references, values)` fills the host's array. FMI 3.0 passes the
/// values' count as a last argument (named here), FMI 2.0 does not.
macro_rules! getter {
    ($name:ident -> $call:ident: $ty:ident, $elem:ty $(, $n_values:ident)? => $read:expr) => {
        $crate::c_api::export! {
            /// Reads variables by value reference (the whole batch is checked first).
            fn $name(vr: *const u32, n_refs: usize, values: *mut $elem $(, $n_values: usize)?) -> $call: $ty;
            log $crate::c_api::log_refs(vr, n_refs);
            |i| {
                let n_values = $crate::c_api::getter!(@count n_refs $(, $n_values)?);
                let (refs, out) = $crate::c_api::get_arrays(stringify!($name), vr, n_refs, values, n_values)?;
                ($read)(i, refs, out)
            }
        }
    };
    (@count $n:ident) => { $n };
    (@count $n:ident, $m:ident) => { $m };
}
pub(crate) use getter;

/// A typed set function, as [`getter!`]: `write(instance, value references, values)` validates
/// the whole batch before any value is applied.
macro_rules! setter {
    ($name:ident -> $call:ident: $ty:ident, $elem:ty $(, $n_values:ident)? => $write:expr) => {
        $crate::c_api::export! {
            /// Writes variables by value reference: the whole batch is validated (known
            /// reference, right type, settable in this state, finite and in range) before any
            /// value is applied.
            fn $name(vr: *const u32, n_refs: usize, values: *const $elem $(, $n_values: usize)?) -> $call: $ty;
            log $crate::c_api::log_refs_values(vr, n_refs, values, $crate::c_api::getter!(@count n_refs $(, $n_values)?));
            |i| {
                let n_values = $crate::c_api::getter!(@count n_refs $(, $n_values)?);
                let (refs, vals) = $crate::c_api::set_arrays(stringify!($name), vr, n_refs, values, n_values)?;
                ($write)(i, refs, vals)
            }
        }
    };
}
pub(crate) use setter;

/// A function this FMU does not offer in any state (the call table refuses it, naming why);
/// exported so that every symbol of the standard resolves.
macro_rules! not_offered {
    ($name:ident -> $call:ident: $ty:ident $(, $arg:ident: $argty:ty)*) => {
        $crate::c_api::export! {
            /// Not offered by this Co-Simulation FMU: an error with a log message (see the call table).
            fn $name($($arg: $argty),*) -> $call: $ty;
            |_| {
                $(let _ = $arg;)*
                Err($crate::instance::error(concat!(stringify!($name), " is not offered by this FMU")))
            }
        }
    };
}
pub(crate) use not_offered;

/// The six FMU-state functions of a version: `fmu_state_functions!(state type, byte type;
/// get, set, free, size, serialize, deserialize)`, each given as `name -> Call: TYPE`.
macro_rules! fmu_state_functions {
    (
        $state:ty, $byte:ty;
        $get:ident -> $get_call:ident: $get_ty:ident,
        $set:ident -> $set_call:ident: $set_ty:ident,
        $free:ident -> $free_call:ident: $free_ty:ident,
        $size:ident -> $size_call:ident: $size_ty:ident,
        $ser:ident -> $ser_call:ident: $ser_ty:ident,
        $de:ident -> $de_call:ident: $de_ty:ident $(,)?
    ) => {
        $crate::c_api::export! {
            /// Saves the complete state: a new one, or overwriting `*state` if it is a state of this instance.
            fn $get(state: *mut $state) -> $get_call: $get_ty;
            |i| $crate::c_api::fmu_state::get(i, state, stringify!($get))
        }
        $crate::c_api::export! {
            /// Restores a state of this instance (the state machine returns to the state's mode).
            fn $set(state: $state) -> $set_call: $set_ty;
            |i| i.set_fmu_state(state.cast())
        }
        $crate::c_api::export! {
            /// Frees a state and sets `*state` to NULL (a NULL `*state` is ignored).
            fn $free(state: *mut $state) -> $free_call: $free_ty;
            |i| $crate::c_api::fmu_state::free(i, state, stringify!($free))
        }
        $crate::c_api::export! {
            /// Size of the serialized state, bytes.
            fn $size(state: $state, size: *mut usize) -> $size_call: $size_ty;
            |i| $crate::c_api::fmu_state::size(i, state, size)
        }
        $crate::c_api::export! {
            /// Copies the serialized state into `bytes` (`size` at least the serialized size).
            fn $ser(state: $state, bytes: *mut $byte, size: usize) -> $ser_call: $ser_ty;
            log format!("size={size}");
            // The byte types (FMI 2.0 `char`, FMI 3.0 `uint8_t`) have the layout of u8.
            |i| $crate::c_api::fmu_state::serialize(i, state, bytes.cast(), size)
        }
        $crate::c_api::export! {
            /// Rebuilds a state from bytes (fully validated: garbage, truncated or foreign bytes
            /// give an error and change nothing).
            fn $de(bytes: *const $byte, size: usize, state: *mut $state) -> $de_call: $de_ty;
            log format!("size={size}");
            |i| $crate::c_api::fmu_state::deserialize(i, bytes.cast(), size, state, stringify!($de))
        }
    };
}
pub(crate) use fmu_state_functions;

/// The functions both versions write alike: exit initialization mode, terminate, reset.
macro_rules! lifecycle_functions {
    ($exit:ident: $exit_ty:ident, $terminate:ident: $terminate_ty:ident, $reset:ident: $reset_ty:ident $(,)?) => {
        $crate::c_api::export! {
            /// Builds the simulation from the parameters and starts stepping; an invalid
            /// combination gives an error naming the parameter (the instance stays in
            /// initialization mode, so it can be fixed and retried).
            fn $exit() -> ExitInitializationMode: $exit_ty;
            |i| i.exit_initialization_mode()
        }
        $crate::c_api::export! {
            /// Terminates the simulation (values stay readable).
            fn $terminate() -> Terminate: $terminate_ty;
            |i| i.terminate()
        }
        $crate::c_api::export! {
            /// Back to the state after instantiation (start values; the logging settings and the
            /// FMU states the host holds are kept).
            fn $reset() -> Reset: $reset_ty;
            |i| i.reset()
        }
    };
}
pub(crate) use lifecycle_functions;

/// The function that sets up the experiment: start time, optional stop time (checked by the
/// step function) and tolerance (not used: see the parameter rtol), then `then` (FMI 3.0 enters
/// initialization mode in the same call). `$boolean` is the version's Boolean type.
macro_rules! experiment_function {
    ($(#[$meta:meta])* $name:ident -> $call:ident: $ty:ident, $boolean:ty, |$i:ident| $then:expr) => {
        $crate::c_api::export! {
            $(#[$meta])*
            fn $name(tolerance_defined: $boolean, tolerance: f64, start_time: f64, stop_time_defined: $boolean, stop_time: f64)
                -> $call: $ty;
            log format!(
                "toleranceDefined={tolerance_defined}, tolerance={tolerance}, startTime={start_time}, \
                 stopTimeDefined={stop_time_defined}, stopTime={stop_time}"
            );
            |$i| {
                let defined = |flag: $boolean| flag != <$boolean>::default();
                $i.setup_experiment(
                    defined(tolerance_defined).then_some(tolerance),
                    start_time,
                    defined(stop_time_defined).then_some(stop_time),
                )?;
                $then
            }
        }
    };
}
pub(crate) use experiment_function;

/// fmiSetDebugLogging (`$boolean`: the version's Boolean type).
macro_rules! debug_logging_function {
    ($name:ident: $ty:ident, $boolean:ty) => {
        $crate::c_api::export! {
            /// Switches debug logging and log categories (see the documentation for the exact rule).
            fn $name(logging_on: $boolean, n_categories: usize, categories: *const *const std::ffi::c_char)
                -> SetDebugLogging: $ty;
            log format!("loggingOn={logging_on}, nCategories={n_categories}");
            |i| $crate::c_api::set_debug_logging(
                i,
                logging_on != <$boolean>::default(),
                categories,
                n_categories,
                stringify!($name),
            )
        }
    };
}
pub(crate) use debug_logging_function;

/// The instantiate functions of the interface types this FMU does not offer: each logs why
/// (`$why`) and returns NULL. `$($arg: $argty),*` are the arguments after the common seven.
macro_rules! refused_instantiation {
    ($name:ident: $ty:ident, $why:literal $(, $arg:ident: $argty:ty)*) => {
        #[doc = concat!("Not offered: ", $why, "; logs why and returns NULL.")]
        ///
        /// # Safety
        /// Pointers as the standard requires (strings NUL-terminated or NULL).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance_name: fmi3String,
            _instantiation_token: fmi3String,
            _resource_path: fmi3String,
            _visible: fmi3Boolean,
            _logging_on: fmi3Boolean,
            environment: fmi3InstanceEnvironment,
            log_message: fmi3LogMessageCallback
            $(, $arg: $argty)*
        ) -> fmi3Instance {
            // SAFETY: NULL or NUL-terminated per the contract.
            let name = unsafe { $crate::c_api::c_str(instance_name) }.unwrap_or("BipedWalker");
            $crate::logging::Logger::new_fmi3(environment, log_message, name, false)
                .status(fmi3Status_fmi3Error, concat!(stringify!($name), ": ", $why));
            std::ptr::null_mut()
        }
        const _: $ty = Some($name);
    };
}
pub(crate) use refused_instantiation;
