//! A small FMI 3.0 host in Rust: loads the built cdylib through fmi-sys's `Fmi3Binding`, checks
//! that every FMI 3.0 function of the call table resolves, walks with early return at heel
//! strikes, round-trips a serialized state, and (with `BIPED_TRAJECTORY_DIR`) writes a 20 s
//! trajectory of both interfaces so that scripts/test.sh can compare platforms bit for bit.
//! scripts/test.sh also runs it under qemu-user (aarch64) and wine (win64).

mod common;
use common::library_path;
use fmi_sys::fmi3::{self, Fmi3Binding};
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

/// Messages the FMU logged (category, message).
static LOGS: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(
    _env: *mut c_void,
    _status: fmi3::fmi3Status,
    category: *const c_char,
    msg: *const c_char,
) {
    // SAFETY: the FMU passes two valid NUL-terminated strings for the duration of the call.
    let (c, m) = unsafe { (CStr::from_ptr(category), CStr::from_ptr(msg)) };
    LOGS.lock().unwrap().push((c.to_string_lossy().into_owned(), m.to_string_lossy().into_owned()));
}

fn load() -> Fmi3Binding {
    // SAFETY: loading the FMU library runs no initialisers with preconditions; the binding
    // resolves the FMI 3.0 symbols with their standard signatures.
    unsafe { Fmi3Binding::new(library_path()).expect("load the FMU library") }
}

fn vr(name: &str) -> u32 {
    biped_fmu::variables::by_name(name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

const OK: fmi3::fmi3Status = fmi3::fmi3Status_fmi3OK;

struct Fmu3 {
    lib: Fmi3Binding,
    c: fmi3::fmi3Instance,
}

/// What one fmi3DoStep reported.
struct Step {
    terminate: bool,
    early: bool,
    reached: f64,
}

impl Fmu3 {
    fn new(name: &str, early_return: bool) -> Self {
        let lib = load();
        let name = CString::new(name).unwrap();
        let token = CString::new(biped_fmu::fmi3::model_description::instantiation_token()).unwrap();
        // SAFETY: NUL-terminated strings that outlive the call; no intermediate variables; the
        // logger is a valid fmi3LogMessageCallback for the whole test.
        let c = unsafe {
            lib.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                true,
                false,
                early_return,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                Some(log_message),
                None,
            )
        };
        assert!(!c.is_null(), "fmi3InstantiateCoSimulation failed: {:?}", LOGS.lock().unwrap());
        Fmu3 { lib, c }
    }

    fn init(&self) {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(self.lib.fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, false, 0.0), OK);
            assert_eq!(self.lib.fmi3ExitInitializationMode(self.c), OK);
        }
    }

    fn step(&self, t: f64, h: f64) -> Step {
        let (mut event, mut terminate, mut early, mut reached) = (false, false, false, 0.0);
        // SAFETY: a live instance and four valid out-pointers.
        let s =
            unsafe { self.lib.fmi3DoStep(self.c, t, h, true, &mut event, &mut terminate, &mut early, &mut reached) };
        assert_eq!(s, OK, "fmi3DoStep({t}, {h}): {:?}", LOGS.lock().unwrap().last());
        assert!(!event);
        Step { terminate, early, reached }
    }

    fn reals(&self, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: a live instance; both arrays have `vrs.len()` elements.
        let s = unsafe { self.lib.fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        assert_eq!(s, OK);
        out
    }

    fn int(&self, name: &str) -> i32 {
        let mut out = [0i32];
        // SAFETY: a live instance; one-element arrays.
        let s = unsafe { self.lib.fmi3GetInt32(self.c, [vr(name)].as_ptr(), 1, out.as_mut_ptr(), 1) };
        assert_eq!(s, OK);
        out[0]
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        // SAFETY: frees the live instance once.
        unsafe { self.lib.fmi3FreeInstance(self.c) };
    }
}

#[test]
fn every_fmi3_function_resolves() {
    let lib = load();
    // SAFETY: a static NUL-terminated string.
    let version = unsafe { CStr::from_ptr(lib.fmi3GetVersion()) };
    assert_eq!(version.to_bytes_with_nul(), fmi3::fmi3Version);
    // SAFETY: plain symbol lookups in the loaded library.
    let raw = unsafe { libloading::Library::new(library_path()).unwrap() };
    for r in &biped_fmu::fmi3::machine::CALL_TABLE {
        let name = CString::new(r.name).unwrap();
        // SAFETY: only the symbol's address is looked up, never called through this type.
        let sym = unsafe { raw.get::<*const c_void>(name.as_bytes_with_nul()) };
        assert!(sym.is_ok(), "{} is not exported", r.name);
    }
}

#[test]
fn early_return_walk_and_state_round_trip() {
    let fmu = Fmu3::new("early", true);
    fmu.init();
    let h = 0.05;
    let mut t = 0.0;
    let mut strikes = Vec::new();
    let mut k = 0u32;
    while t < 3.0 - 1e-9 {
        let next = (f64::from(k) + 1.0) * h;
        let s = fmu.step(t, next - t);
        assert!(!s.terminate);
        if s.early {
            assert!(t < s.reached && s.reached < next, "{t} < {} < {next}", s.reached);
            assert_eq!(fmu.reals(&["last_heel_strike_time"])[0], s.reached);
            strikes.push(fmu.int("heel_strike_count"));
        } else {
            assert_eq!(s.reached, next);
            k += 1;
        }
        t = s.reached;
    }
    assert!(strikes.len() >= 6, "{strikes:?}");
    assert_eq!(strikes, (1..=strikes.len() as i32).collect::<Vec<_>>(), "one early return per heel strike");

    // Serialize, continue, deserialize, continue again: identical.
    let mut state: fmi3::fmi3FMUState = std::ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: a live instance and valid out-pointers; `buf` has `size` bytes.
    let buf = unsafe {
        assert_eq!(fmu.lib.fmi3GetFMUState(fmu.c, &mut state), OK);
        assert_eq!(fmu.lib.fmi3SerializedFMUStateSize(fmu.c, state, &mut size), OK);
        let mut buf = vec![0u8; size];
        assert_eq!(fmu.lib.fmi3SerializeFMUState(fmu.c, state, buf.as_mut_ptr(), size), OK);
        assert_eq!(fmu.lib.fmi3FreeFMUState(fmu.c, &mut state), OK);
        buf
    };
    let walk = |from: f64| {
        let mut t = from;
        let mut out = Vec::new();
        for _ in 0..200 {
            let s = fmu.step(t, 1e-3);
            t = s.reached;
            out.push(fmu.reals(&["q1", "q2", "q1d", "q2d"]));
        }
        out
    };
    let a = walk(t);
    let mut restored: fmi3::fmi3FMUState = std::ptr::null_mut();
    // SAFETY: `buf` holds `size` bytes; `restored` is a valid out-pointer.
    unsafe {
        assert_eq!(fmu.lib.fmi3DeserializeFMUState(fmu.c, buf.as_ptr(), size, &mut restored), OK);
        assert_eq!(fmu.lib.fmi3SetFMUState(fmu.c, restored), OK);
        assert_eq!(fmu.lib.fmi3FreeFMUState(fmu.c, &mut restored), OK);
    }
    assert_eq!(walk(t), a, "continuing from the restored state must be bit-identical");
    // Garbage bytes: fmi3Error, logged, nothing changed.
    let mut bad: fmi3::fmi3FMUState = std::ptr::null_mut();
    // SAFETY: valid pointers and lengths.
    let s = unsafe { fmu.lib.fmi3DeserializeFMUState(fmu.c, buf.as_ptr(), size / 2, &mut bad) };
    assert_eq!(s, fmi3::fmi3Status_fmi3Error);
    assert!(LOGS.lock().unwrap().iter().any(|(c, m)| c == "logStatusError" && m.contains("fmi3DeserializeFMUState")));
}

/// 20 s at 1 ms through both interfaces of the library: equal to each other; with
/// `BIPED_TRAJECTORY_DIR` also written as `<dir>/<arch>-<os>.bin` (little-endian f64) for a
/// bit-for-bit comparison across platforms.
#[test]
fn twenty_seconds_through_both_interfaces() {
    const NAMES: [&str; 6] = ["q1", "q2", "q1d", "q2d", "hip_x", "energy"];
    let fmu = Fmu3::new("twenty", false);
    fmu.init();
    let h = 1e-3;
    let mut three = Vec::with_capacity(20_000 * NAMES.len());
    let mut t = 0.0;
    for k in 0..20_000u32 {
        let next = f64::from(k + 1) * h;
        fmu.step(t, next - t);
        t = next;
        three.extend(fmu.reals(&NAMES));
    }
    assert!(fmu.int("heel_strike_count") > 40);

    // The same walk through fmi2* of the same library.
    let lib2 = {
        // SAFETY: as in `load`, for the FMI 2.0 symbols.
        unsafe { fmi_sys::fmi2::Fmi2Binding::new(library_path()).unwrap() }
    };
    let cb = biped_fmu_host::callbacks(None);
    let guid = CString::new(biped_fmu::guid()).unwrap();
    let vrs: Vec<u32> = NAMES.iter().map(|n| vr(n)).collect();
    let mut two = Vec::with_capacity(three.len());
    // SAFETY: valid strings and callbacks that outlive the instance; arrays of the lengths passed.
    unsafe {
        let c = biped_fmu_host::enter_initialisation(&lib2, c"two", &guid, &cb);
        assert_eq!(lib2.fmi2ExitInitializationMode(c), 0);
        let mut y = [0.0; NAMES.len()];
        let mut t = 0.0;
        for k in 0..20_000u32 {
            let next = f64::from(k + 1) * h;
            assert_eq!(lib2.fmi2DoStep(c, t, next - t, 1), 0);
            t = next;
            assert_eq!(lib2.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr()), 0);
            two.extend_from_slice(&y);
        }
        lib2.fmi2FreeInstance(c);
    }
    assert!(two == three, "FMI 2.0 and FMI 3.0 walks differ");

    if let Some(dir) = std::env::var_os("BIPED_TRAJECTORY_DIR") {
        let dir = PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        let bytes: Vec<u8> = three.iter().flat_map(|x| x.to_le_bytes()).collect();
        let file = dir.join(format!("{}-{}.bin", std::env::consts::ARCH, std::env::consts::OS));
        std::fs::write(&file, bytes).unwrap();
    }
}
