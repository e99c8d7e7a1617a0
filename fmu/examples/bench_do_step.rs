//! Cost of one `fmi2DoStep` from a native host: loads the built FMU library (libloading via
//! fmi-sys's `Fmi2Binding`), walks 20 s at a 1 ms communication step, and prints µs per doStep
//! and the real-time factor. Also times the same run on biped-core directly (the adapter's cost
//! is the difference).
//!
//! ```text
//! cargo run --release -p biped-fmu --example bench_do_step [-- --h 0.001 --stop 20 --repeat 5 --rtol 1e-9]
//! ```

use biped_core::{SimConfig, Simulation};
use fmi_sys::fmi2::{self, Fmi2Binding};
use std::ffi::CString;
use std::path::PathBuf;
use std::time::Instant;

fn library_path() -> PathBuf {
    if let Some(p) = std::env::var_os("BIPED_FMU_LIB") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().expect("current exe");
    let dir = exe.parent().and_then(|p| p.parent()).expect("target/<profile>");
    let name = format!("{}biped_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    // Building an example refreshes only deps/; `cargo build -p biped-fmu` also the uplifted copy.
    [dir.join(&name), dir.join("deps").join(&name)]
        .into_iter()
        .filter(|p| p.is_file())
        .max_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok())
        .unwrap_or_else(|| panic!("{name} not found in {}", dir.display()))
}

fn arg(args: &[String], name: &str, default: f64) -> f64 {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let h = arg(&args, "--h", 1e-3);
    let stop = arg(&args, "--stop", 20.0);
    let repeat = arg(&args, "--repeat", 5.0) as usize;
    let default_rtol = SimConfig::default().options.rtol;
    let rtol = arg(&args, "--rtol", default_rtol);
    let rtol_vr = biped_fmu::variables::by_name("rtol").expect("rtol").vr;
    let n = (stop / h).round() as usize;
    let path = library_path();
    // SAFETY: loading the FMU runs no initialisers with preconditions.
    let lib = unsafe { Fmi2Binding::from_library(libloading::Library::new(&path).expect("load")) }.expect("symbols");
    let cb = biped_fmu_host::callbacks(Some(fmi2::logger::callback_logger_handler));
    let name = CString::new("bench").unwrap();
    let guid = CString::new(biped_fmu::guid()).unwrap();
    let outputs: Vec<u32> = biped_fmu::variables::VARIABLES
        .iter()
        .filter(|v| {
            v.causality == biped_fmu::variables::Causality::Output
                && v.var_type() == biped_fmu::variables::VarType::Real
        })
        .map(|v| v.vr)
        .collect();
    let mut y = vec![0.0; outputs.len()];

    let mut best_step = f64::INFINITY;
    let mut best_get = f64::INFINITY;
    let mut steps = 0;
    for with_outputs in [false, true] {
        for _ in 0..repeat {
            // SAFETY: strings and callbacks outlive the instance; arrays have the lengths passed.
            unsafe {
                let c = biped_fmu_host::enter_initialisation(&lib, &name, &guid, &cb);
                assert_eq!(lib.fmi2SetReal(c, [rtol_vr].as_ptr(), 1, [rtol].as_ptr()), 0);
                assert_eq!(lib.fmi2ExitInitializationMode(c), 0);
                let t0 = Instant::now();
                let mut t = 0.0;
                for k in 0..n {
                    let next = (k + 1) as f64 * h;
                    assert_eq!(lib.fmi2DoStep(c, t, next - t, 1), 0);
                    if with_outputs {
                        assert_eq!(lib.fmi2GetReal(c, outputs.as_ptr(), outputs.len(), y.as_mut_ptr()), 0);
                    }
                    t = next;
                }
                let dt = t0.elapsed().as_secs_f64();
                let mut s = [0i32];
                lib.fmi2GetInteger(
                    c,
                    [biped_fmu::variables::by_name("step_count").unwrap().vr].as_ptr(),
                    1,
                    s.as_mut_ptr(),
                );
                steps = s[0];
                lib.fmi2FreeInstance(c);
                if with_outputs {
                    best_get = best_get.min(dt);
                } else {
                    best_step = best_step.min(dt);
                }
            }
        }
    }
    let mut best_native = f64::INFINITY;
    for _ in 0..repeat {
        // The FMU's start values: the recommended configuration.
        let mut config = biped_core::sim::presets::recommended_config();
        config.options.rtol = rtol;
        let mut sim = Simulation::new(config).expect("default simulation");
        let t0 = Instant::now();
        let mut t = 0.0;
        for k in 0..n {
            let next = (k + 1) as f64 * h;
            sim.advance(next - t).expect("advance");
            t = next;
        }
        best_native = best_native.min(t0.elapsed().as_secs_f64());
    }
    let us = |dt: f64| dt / n as f64 * 1e6;
    println!("library: {}", path.display());
    println!(
        "{n} communication steps of {h} s ({stop} s simulated, {steps} heel strikes, rtol {rtol:e}), best of {repeat}:"
    );
    println!(
        "  fmi2DoStep:                    {:.3} µs/step, real-time factor {:.0}x",
        us(best_step),
        stop / best_step
    );
    println!(
        "  fmi2DoStep + fmi2GetReal({:2}): {:.3} µs/step, real-time factor {:.0}x",
        outputs.len(),
        us(best_get),
        stop / best_get
    );
    println!(
        "  biped-core advance (native):   {:.3} µs/step, real-time factor {:.0}x (FMU adapter overhead {:.3} µs/step)",
        us(best_native),
        stop / best_native,
        us(best_step) - us(best_native)
    );
}
