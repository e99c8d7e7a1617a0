//! `cargo xtask <task>`: build tasks that need more than cargo (packaging, wasm tooling).
#![forbid(unsafe_code)]

mod command;
mod compat;
mod docs;
mod fmu;
mod wasm;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (task, rest) = match args.split_first() {
        Some((t, r)) => (t.as_str(), r),
        None => ("help", &[][..]),
    };
    let result = match task {
        "fmu" => fmu::run(rest),
        "wasm" => wasm::run(rest),
        "docs" => docs::run(rest),
        "help" | "--help" | "-h" => {
            println!("usage: cargo xtask <fmu|wasm|docs> [options]\n  fmu     build dist/BipedWalker.fmu, dist/BipedWalker3.fmu and dist/compatibility\n  wasm    build dist/web (package + demo)\n  docs    write docs/parameters.md's parameter table from biped_core::sim::spec");
            Ok(())
        }
        other => Err(format!("unknown task `{other}` (try `cargo xtask help`)")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask {task}: {e}");
            ExitCode::FAILURE
        }
    }
}
