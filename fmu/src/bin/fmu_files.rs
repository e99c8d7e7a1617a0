//! Writes the generated FMU files: `biped-fmu-files [--model-description PATH] [--documentation PATH]
//! [--model-description3 PATH] [--documentation3 PATH] [--paper-start-values PATH] [--guid]` (the
//! `3` options: the FMI 3.0 FMU; the start values make either FMU the paper's walker).

use std::path::Path;
use std::process::ExitCode;

fn write(path: &str, text: &str) -> Result<(), String> {
    if let Some(dir) = Path::new(path).parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {path}: {e}"))
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let value = || args.get(i + 1).ok_or_else(|| format!("{} needs a path", args[i]));
        match args[i].as_str() {
            "--model-description" => write(value()?, &biped_fmu::model_description_xml())?,
            "--documentation" => write(value()?, &biped_fmu::documentation_html())?,
            "--model-description3" => write(value()?, &biped_fmu::fmi3::model_description::model_description_xml())?,
            "--documentation3" => write(value()?, &biped_fmu::fmi3::docs::documentation_html())?,
            "--paper-start-values" => {
                write(value()?, &biped_fmu::variables::start_values_json(&biped_core::SimConfig::default()))?
            }
            "--guid" => {
                println!("{}", biped_fmu::guid());
                i += 1;
                continue;
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
        i += 2;
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("biped-fmu-files: {e}");
            ExitCode::FAILURE
        }
    }
}
