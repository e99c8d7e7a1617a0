//! A Rust co-simulation host: loads the built cdylib with libloading through fmi-sys's
//! `Fmi2Binding` and drives it like a master would (instantiate, initialise, 1000 steps, outputs,
//! state round trip, errors, free), also from several threads at once.

mod common;
use biped_core::physics::terrain::StepDown;
use biped_core::sim::simulation::ControllerMode;
use biped_core::study::experiments::feedback_rule_policy;
use biped_core::{SimConfig, Simulation};
use common::library_path;
use fmi_sys::fmi2::{self, Fmi2Binding};
use std::ffi::{c_void, CString};
use std::path::PathBuf;
use std::sync::Mutex;

/// Log records of every instance (target = instance name, message).
static LOGS: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOGS.lock().unwrap().push((r.target().to_string(), r.args().to_string()));
    }
    fn flush(&self) {}
}
static CAPTURE: Capture = Capture;

fn logs_of(instance: &str) -> Vec<String> {
    LOGS.lock().unwrap().iter().filter(|(t, _)| t == instance).map(|(_, m)| m.clone()).collect()
}

/// The `file:` URI of a local directory (`file:///C:/dir/...` on Windows, RFC 8089).
fn file_uri(path: &std::path::Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let text = if text.starts_with('/') { text } else { format!("/{text}") };
    let mut uri = String::from("file://");
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

unsafe extern "C" fn host_calloc(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain libc calloc; the FMU does not use it (canNotUseMemoryManagementFunctions).
    unsafe { libc_calloc(n, size) }
}
unsafe extern "C" fn host_free(p: *mut c_void) {
    // SAFETY: frees what host_calloc returned (or NULL).
    unsafe { libc_free(p) }
}
extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

fn callbacks() -> fmi2::fmi2CallbackFunctions {
    fmi2::fmi2CallbackFunctions {
        logger: Some(fmi2::logger::callback_logger_handler),
        allocateMemory: Some(host_calloc),
        freeMemory: Some(host_free),
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

fn vr(name: &str) -> u32 {
    biped_fmu::variables::by_name(name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

const OUTPUTS: [&str; 6] = ["q1", "q2", "q1d", "q2d", "hip_x", "energy"];

struct Fmu {
    lib: Fmi2Binding,
    c: fmi2::fmi2Component,
    _name: CString,
    _cb: Box<fmi2::fmi2CallbackFunctions>,
    t: f64,
}

impl Fmu {
    fn new(lib: Fmi2Binding, name: &str, resources: &std::path::Path) -> Self {
        let cname = CString::new(name).unwrap();
        let guid = CString::new(biped_fmu::guid()).unwrap();
        let uri = CString::new(file_uri(resources)).unwrap();
        let cb = Box::new(callbacks());
        // SAFETY: all strings are NUL-terminated and outlive the call; `cb` outlives the instance.
        let c = unsafe {
            lib.fmi2Instantiate(
                cname.as_ptr(),
                fmi2::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &*cb,
                fmi2::fmi2False as _,
                fmi2::fmi2True as _,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", logs_of(name));
        Fmu { lib, c, _name: cname, _cb: cb, t: 0.0 }
    }

    fn ok(&self, s: fmi2::fmi2Status) {
        assert_eq!(s, fmi2::fmi2Status_fmi2OK);
    }

    fn init(&mut self, reals: &[(&str, f64)], ints: &[(&str, i32)]) {
        // SAFETY: `c` is a live instance; arrays have the lengths passed.
        unsafe {
            self.ok(self.lib.fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0));
            self.ok(self.lib.fmi2EnterInitializationMode(self.c));
            for (n, x) in reals {
                self.ok(self.lib.fmi2SetReal(self.c, [vr(n)].as_ptr(), 1, [*x].as_ptr()));
            }
            for (n, x) in ints {
                self.ok(self.lib.fmi2SetInteger(self.c, [vr(n)].as_ptr(), 1, [*x].as_ptr()));
            }
            self.ok(self.lib.fmi2ExitInitializationMode(self.c));
        }
    }

    fn step(&mut self, n: u32, h: f64) -> Vec<[f64; 6]> {
        let vrs: Vec<u32> = OUTPUTS.iter().map(|n| vr(n)).collect();
        let mut out = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let mut y = [0.0; 6];
            // SAFETY: live instance; `vrs` and `y` have 6 elements.
            unsafe {
                self.ok(self.lib.fmi2DoStep(self.c, self.t, h, fmi2::fmi2True as _));
                self.ok(self.lib.fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr()));
            }
            self.t += h;
            out.push(y);
        }
        out
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: frees the live instance once.
        unsafe { self.lib.fmi2FreeInstance(self.c) };
    }
}

fn load() -> Fmi2Binding {
    // SAFETY: loading the FMU library runs no initialisers with preconditions; the binding
    // resolves the FMI symbols with their standard signatures.
    unsafe {
        let lib = libloading::Library::new(library_path()).expect("load the FMU library");
        Fmi2Binding::from_library(lib).expect("resolve the FMI symbols")
    }
}

fn resources() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("biped-fmu-host-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let q = feedback_rule_policy(&biped_core::sim::presets::recommended_config(), 1.5);
    std::fs::write(dir.join("policy.json"), q.to_json().unwrap()).unwrap();
    dir
}

#[test]
fn rust_host_drives_the_fmu() {
    let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
    let lib = load();
    // Every FMI 2.0 symbol resolves.
    macro_rules! all_present {
        ($($f:ident)*) => { $( assert!(lib.$f.is_ok(), stringify!($f)); )* };
    }
    all_present!(fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
        fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
        fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
        fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
        fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative fmi2EnterEventMode
        fmi2NewDiscreteStates fmi2EnterContinuousTimeMode fmi2CompletedIntegratorStep fmi2SetTime
        fmi2SetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators fmi2GetContinuousStates
        fmi2GetNominalsOfContinuousStates fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
        fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
        fmi2GetBooleanStatus fmi2GetStringStatus);

    let res = resources();
    let mut fmu = Fmu::new(lib, "host0", &res);
    // Learned policy (the feedback rule, from resources/policy.json) and a 36 mm step-down at 0.3 m.
    fmu.init(&[("step_down_1_position", 0.3), ("step_down_1_height", 0.036)], &[("controller_mode", 1)]);
    let h = 1e-3;
    let first = fmu.step(1500, h);
    let mut steps = [0i32];
    let mut fallen = [0i32];
    // SAFETY: live instance, one-element arrays.
    unsafe {
        fmu.ok(fmu.lib.fmi2GetInteger(fmu.c, [vr("step_count")].as_ptr(), 1, steps.as_mut_ptr()));
        fmu.ok(fmu.lib.fmi2GetBoolean(fmu.c, [vr("fallen")].as_ptr(), 1, fallen.as_mut_ptr()));
    }
    assert!(steps[0] >= 2, "steps {steps:?}");
    assert_eq!(fallen[0], 0);

    // The same run natively: identical bits.
    let config = SimConfig {
        mode: ControllerMode::Learned,
        terrain: vec![StepDown { position: 0.3, height: 0.036 }],
        ..biped_core::sim::presets::recommended_config()
    };
    let mut native = Simulation::new(config).unwrap();
    native.load_policy(feedback_rule_policy(&biped_core::sim::presets::recommended_config(), 1.5)).unwrap();
    for (k, y) in first.iter().enumerate() {
        native.advance(h).unwrap();
        let o = native.observe();
        assert_eq!(*y, [o.q1, o.q2, o.q1d, o.q2d, o.hip[0], o.energy], "step {k}");
    }

    // State round trip: get, serialize, continue; deserialize, set, continue again: identical.
    let mut state: fmi2::fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: live instance; `state` and `size` are valid out-pointers; `buf` has `size` bytes.
    let buf = unsafe {
        fmu.ok(fmu.lib.fmi2GetFMUstate(fmu.c, &mut state));
        fmu.ok(fmu.lib.fmi2SerializedFMUstateSize(fmu.c, state, &mut size));
        let mut buf = vec![0 as fmi2::fmi2Byte; size];
        fmu.ok(fmu.lib.fmi2SerializeFMUstate(fmu.c, state, buf.as_mut_ptr(), size));
        fmu.ok(fmu.lib.fmi2FreeFMUstate(fmu.c, &mut state));
        assert!(state.is_null());
        buf
    };
    let t_saved = fmu.t;
    let a = fmu.step(500, h);
    let mut restored: fmi2::fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live instance; `buf` holds `size` bytes; `restored` is a valid out-pointer.
    unsafe {
        fmu.ok(fmu.lib.fmi2DeSerializeFMUstate(fmu.c, buf.as_ptr(), size, &mut restored));
        fmu.ok(fmu.lib.fmi2SetFMUstate(fmu.c, restored));
        fmu.ok(fmu.lib.fmi2FreeFMUstate(fmu.c, &mut restored));
    }
    fmu.t = t_saved;
    let b = fmu.step(500, h);
    assert_eq!(a, b, "continuing from the restored state must be bit-identical");

    // Errors are reported, logged, and change nothing.
    let mut garbage = buf.clone();
    garbage[size / 2] ^= 0x11;
    let mut bad: fmi2::fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live instance; valid pointers and lengths.
    unsafe {
        assert_eq!(fmu.lib.fmi2DoStep(fmu.c, fmu.t + 0.5, h, 1), fmi2::fmi2Status_fmi2Error);
        assert_eq!(
            fmu.lib.fmi2DeSerializeFMUstate(fmu.c, garbage.as_ptr(), size, &mut bad),
            fmi2::fmi2Status_fmi2Error
        );
        assert!(bad.is_null());
        assert_eq!(fmu.lib.fmi2SetReal(fmu.c, [vr("kp")].as_ptr(), 1, [f64::NAN].as_ptr()), fmi2::fmi2Status_fmi2Error);
        assert_eq!(fmu.lib.fmi2GetReal(fmu.c, std::ptr::null(), 1, std::ptr::null_mut()), fmi2::fmi2Status_fmi2Error);
    }
    let logs = logs_of("host0").join("\n");
    assert!(logs.contains("does not match the FMU time"), "{logs}");
    assert!(logs.contains("checksum mismatch"), "{logs}");
    assert!(logs.contains("is a fixed parameter"), "{logs}");
    assert!(logs.contains("`vr` is NULL"), "{logs}");
    let c = fmu.step(1, h);
    assert!(c[0][0].is_finite());
    // SAFETY: live instance.
    unsafe { fmu.ok(fmu.lib.fmi2Terminate(fmu.c)) };
}

#[test]
fn instances_in_several_threads_do_not_interfere() {
    let res = resources();
    let run = move |name: String, kp: f64| {
        let mut f = Fmu::new(load(), &name, &res);
        f.init(&[("kp", kp)], &[]);
        f.step(2000, 1e-3)
    };
    let serial: Vec<_> = (0..4).map(|i| run(format!("serial{i}"), 3.0 + 0.1 * f64::from(i % 2))).collect();
    let threads: Vec<_> = (0..4)
        .map(|i| {
            let run = run.clone();
            std::thread::spawn(move || run(format!("thread{i}"), 3.0 + 0.1 * f64::from(i % 2)))
        })
        .collect();
    for (i, t) in threads.into_iter().enumerate() {
        assert_eq!(t.join().unwrap(), serial[i], "thread {i}");
    }
    assert_eq!(serial[0], serial[2]);
    assert_ne!(serial[0], serial[1]);
}
