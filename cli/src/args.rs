//! The parameter flags shared by every subcommand, and their resolution into a validated
//! `biped_core::SimConfig`: defaults < `--preset` < `--params FILE` < individual flags.

use crate::error::CliError;
use crate::params_file;
use biped_core::presets::Preset;
use biped_core::{ParamError, SimConfig};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

const WALKER: &str = "Walker (plant) parameters";
const PD: &str = "PD controller parameters";
const SIM: &str = "Simulation parameters";
const SOURCES: &str = "Parameter sources";

/// Every plant, controller and integrator parameter as an optional flag (unset flags keep the
/// value from the preset or the parameter file).
#[derive(Debug, Clone, Default, PartialEq, Args)]
pub struct ParamArgs {
    /// Named parameter set applied before the file and the flags.
    #[arg(long, value_name = "NAME", value_parser = preset_parser(), help_heading = SOURCES)]
    pub preset: Option<Preset>,
    /// TOML or JSON file shaped like biped_core::SimConfig (sections walker, pd, options, learning, trial, ...).
    #[arg(long, value_name = "FILE", help_heading = SOURCES)]
    pub params: Option<PathBuf>,

    /// The `leg_length` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = WALKER)]
    pub leg_length: Option<f64>,
    /// The `foot_radius` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = WALKER)]
    pub foot_radius: Option<f64>,
    /// The `leg_mass` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "KG", allow_negative_numbers = true, help_heading = WALKER)]
    pub leg_mass: Option<f64>,
    /// The `leg_inertia` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "KGM2", allow_negative_numbers = true, help_heading = WALKER)]
    pub leg_inertia: Option<f64>,
    /// The `leg_com` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = WALKER)]
    pub leg_com: Option<f64>,
    /// The `hip_mass` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "KG", allow_negative_numbers = true, help_heading = WALKER)]
    pub hip_mass: Option<f64>,
    /// The `slope` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "RAD", allow_negative_numbers = true, help_heading = WALKER)]
    pub slope: Option<f64>,
    /// The `gravity` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "M/S2", allow_negative_numbers = true, help_heading = WALKER)]
    pub gravity: Option<f64>,

    /// The `kp` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "NM/RAD", allow_negative_numbers = true, help_heading = PD)]
    pub kp: Option<f64>,
    /// The `kd` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "NMS/RAD", allow_negative_numbers = true, help_heading = PD)]
    pub kd: Option<f64>,
    /// The `phi_d` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "RAD", allow_negative_numbers = true, help_heading = PD)]
    pub phi_d: Option<f64>,
    /// No hip torque at all (passive walking, e.g. down a slope); `--passive=false` turns it off.
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true", help_heading = PD)]
    pub passive: Option<bool>,
    /// The `pulse_duration` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = PD)]
    pub pulse_duration: Option<f64>,

    /// The `rtol` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "TOL", allow_negative_numbers = true, help_heading = SIM)]
    pub rtol: Option<f64>,
    /// The `atol` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "TOL", allow_negative_numbers = true, help_heading = SIM)]
    pub atol: Option<f64>,
    /// The `max_step` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = SIM)]
    pub max_step: Option<f64>,
    /// The `phi_min` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "RAD", allow_negative_numbers = true, help_heading = SIM)]
    pub phi_min: Option<f64>,
    /// The `fall_angle` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "RAD", allow_negative_numbers = true, help_heading = SIM)]
    pub fall_angle: Option<f64>,
    /// The `step_time_limit` entry of `biped_core::spec` (its help text is generated from the table).
    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = SIM)]
    pub step_time_limit: Option<f64>,
    /// Count scuffing (swing sole below the floor mid-swing) as a failure [default false].
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true", help_heading = SIM)]
    pub scuff_is_failure: Option<bool>,
}

/// A validated configuration and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resolved {
    /// The preset applied first.
    pub preset: Preset,
    /// The parameter file laid over it, if any.
    pub params_file: Option<String>,
    /// The resulting configuration (validated).
    pub config: SimConfig,
}

impl ParamArgs {
    /// Resolves defaults < preset < file < flags and validates the result.
    pub fn resolve(&self) -> Result<Resolved, CliError> {
        let preset = self.preset.unwrap_or_default();
        let mut config = preset.on(&SimConfig::default());
        if let Some(path) = &self.params {
            let doc = params_file::read(path)?;
            config = params_file::overlay(&config, &doc)
                .map_err(|e| CliError::Usage(format!("params file `{}`: {e}", path.display())))?;
        }
        self.apply_flags(&mut config);
        config.validate().map_err(|e| param_error(&e))?;
        Ok(Resolved { preset, params_file: self.params.as_ref().map(|p| p.display().to_string()), config })
    }

    /// Overwrites the fields whose flags were given.
    pub fn apply_flags(&self, c: &mut SimConfig) {
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut c.walker.leg_length, self.leg_length);
        set(&mut c.walker.foot_radius, self.foot_radius);
        set(&mut c.walker.leg_mass, self.leg_mass);
        set(&mut c.walker.leg_inertia, self.leg_inertia);
        set(&mut c.walker.leg_com, self.leg_com);
        set(&mut c.walker.hip_mass, self.hip_mass);
        set(&mut c.walker.slope, self.slope);
        set(&mut c.walker.gravity, self.gravity);
        set(&mut c.pd.kp, self.kp);
        set(&mut c.pd.kd, self.kd);
        set(&mut c.pd.phi_d, self.phi_d);
        set(&mut c.learning.pulse_duration, self.pulse_duration);
        set(&mut c.options.rtol, self.rtol);
        set(&mut c.options.atol, self.atol);
        set(&mut c.options.max_step, self.max_step);
        set(&mut c.options.phi_min, self.phi_min);
        set(&mut c.options.fall_angle, self.fall_angle);
        set(&mut c.options.step_time_limit, self.step_time_limit);
        if let Some(p) = self.passive {
            c.pd.passive = p;
        }
        if let Some(s) = self.scuff_is_failure {
            c.options.scuff_is_failure = s;
        }
    }
}

/// The help text of each parameter flag, from the core's parameter table
/// ([`biped_core::spec`]) and the defaults of `config`: (clap argument id, text).
pub fn parameter_help(config: &SimConfig) -> Vec<(&'static str, String)> {
    PARAMETERS
        .iter()
        .filter(|(_, flag, _)| !flag.is_empty())
        .filter_map(|(name, _, key)| {
            let spec = biped_core::spec::find(name)?;
            let default = biped_core::spec::value(config, key)?;
            let unit = if spec.unit.is_empty() { String::new() } else { format!(", {}", spec.unit) };
            Some((spec.name, format!("{}{unit} [default {}]", spec.doc, biped_core::spec::display(default))))
        })
        .collect()
}

/// `command` with [`parameter_help`] set on every subcommand that takes the parameter flags.
pub fn with_parameter_help(command: clap::Command, config: &SimConfig) -> clap::Command {
    let help = parameter_help(config);
    let names: Vec<String> = command.get_subcommands().map(|c| c.get_name().to_string()).collect();
    names.into_iter().fold(command, |command, name| {
        command.mut_subcommand(name, |mut sub| {
            for (id, text) in &help {
                if sub.get_arguments().any(|a| a.get_id() == *id) {
                    sub = sub.mut_arg(*id, |a| a.help(text.clone()));
                }
            }
            sub
        })
    })
}

/// Where a parameter can be set: (core name, flag or "" when only a file sets it, params-file key).
pub const PARAMETERS: &[(&str, &str, &str)] = &[
    ("leg_length", "--leg-length", "walker.leg_length"),
    ("foot_radius", "--foot-radius", "walker.foot_radius"),
    ("leg_mass", "--leg-mass", "walker.leg_mass"),
    ("leg_inertia", "--leg-inertia", "walker.leg_inertia"),
    ("leg_com", "--leg-com", "walker.leg_com"),
    ("hip_mass", "--hip-mass", "walker.hip_mass"),
    ("slope", "--slope", "walker.slope"),
    ("gravity", "--gravity", "walker.gravity"),
    ("kp", "--kp", "pd.kp"),
    ("kd", "--kd", "pd.kd"),
    ("phi_d", "--phi-d", "pd.phi_d"),
    ("pulse_duration", "--pulse-duration", "learning.pulse_duration"),
    ("rtol", "--rtol", "options.rtol"),
    ("atol", "--atol", "options.atol"),
    ("max_step", "--max-step", "options.max_step"),
    ("phi_min", "--phi-min", "options.phi_min"),
    ("fall_angle", "--fall-angle", "options.fall_angle"),
    ("step_time_limit", "--step-time-limit", "options.step_time_limit"),
    ("steps_before_drop", "", "trial.steps_before_drop"),
    ("max_steps", "", "trial.max_steps"),
    ("state_min", "", "learning.state_min"),
    ("state_max", "", "learning.state_max"),
    ("state_step", "", "learning.state_step"),
    ("n_actions", "", "learning.n_actions"),
    ("action_step", "", "learning.action_step"),
    ("trigger", "", "learning.trigger"),
    ("reward_constant", "", "learning.reward_constant"),
    ("failure_reward", "", "learning.failure_reward"),
    ("converge_threshold", "", "learning.converge_threshold"),
    ("converge_steps", "", "learning.converge_steps"),
    ("alpha", "", "learning.sarsa.alpha"),
    ("gamma", "", "learning.sarsa.gamma"),
    ("lambda", "", "learning.sarsa.lambda"),
    ("epsilon", "", "learning.sarsa.epsilon"),
    ("temperature", "", "learning.sarsa.temperature"),
    ("step_down.position", "", "terrain[].position"),
    ("step_down.height", "", "terrain[].height"),
    ("trial_drops", "", "trial_drops"),
];

/// A usage error for a parameter the core rejected, with the flag and file key that set it.
pub fn param_error(e: &ParamError) -> CliError {
    let hint = PARAMETERS
        .iter()
        .find(|(name, _, _)| *name == e.name)
        .map(|(_, flag, key)| match *flag {
            "" => format!(" (params-file key {key})"),
            flag => format!(" (flag {flag}, params-file key {key})"),
        })
        .unwrap_or_default();
    CliError::Usage(format!("{e}{hint}"))
}

/// `--preset NAME`: one of biped_core's presets by name (clap lists them in `--help`).
fn preset_parser() -> impl clap::builder::TypedValueParser<Value = Preset> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(Preset::ALL.map(Preset::name))
        .map(|name| Preset::ALL.into_iter().find(|p| p.name() == name).unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The help follows the core: a default changed in the configuration changes the text.
    #[test]
    fn parameter_help_comes_from_the_core_table_and_defaults() {
        let d = SimConfig::default();
        let help = parameter_help(&d);
        let kp = |h: &[(&str, String)]| h.iter().find(|(id, _)| *id == "kp").unwrap().1.clone();
        assert_eq!(kp(&help), "Proportional gain kp of the PD hip controller, N·m/rad [default 3]");
        let changed = biped_core::spec::with_value(&d, "pd.kp", 3.5).unwrap();
        assert!(kp(&parameter_help(&changed)).ends_with("[default 3.5]"));
        assert!(help.iter().any(|(id, text)| *id == "rtol" && text.ends_with("[default 1e-9]")), "{help:?}");
        // Every flag of the table has a generated text.
        let flags = PARAMETERS.iter().filter(|(_, flag, _)| !flag.is_empty()).count();
        assert_eq!(help.len(), flags);
        let command = with_parameter_help(<crate::Cli as clap::CommandFactory>::command(), &changed);
        let cycle = command.find_subcommand("cycle").unwrap();
        let arg = cycle.get_arguments().find(|a| a.get_id() == "kp").unwrap();
        assert!(arg.get_help().unwrap().to_string().ends_with("[default 3.5]"));
    }
}
