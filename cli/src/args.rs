//! The parameter flags shared by every subcommand, and their resolution into a validated
//! `biped_core::SimConfig`: defaults < `--preset` < `--params FILE` < individual flags.

use crate::error::CliError;
use crate::params_file;
use biped_core::sim::presets::Preset;
use biped_core::{ParamError, SimConfig};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

const WALKER: &str = "Walker (plant) parameters";
const PD: &str = "PD controller parameters";
const SIM: &str = "Simulation parameters";
const SOURCES: &str = "Parameter sources";

/// Declares [`ParamArgs`] and its `apply_flags` from one list, so a flag, its help section and
/// the configuration field it sets are written once. `real` entries are `Option<f64>` flags of
/// `biped_core::sim::spec` entries (their help text is generated from the table, see
/// [`with_parameter_help`]); `switch` entries are `Option<bool>` flags (`--name` alone means true).
/// The list is consumed one entry at a time, collecting the struct's fields.
macro_rules! param_args {
    (@munch [$($fields:tt)*] [$($sets:tt)*]
        real $field:ident: $value_name:literal in $heading:ident => $($path:ident).+; $($rest:tt)*) => {
        param_args!(@munch [$($fields)*
            #[doc = concat!("The `", stringify!($field), "` entry of `biped_core::sim::spec` (its help text is generated from the table).")]
            #[arg(long, value_name = $value_name, allow_negative_numbers = true, help_heading = $heading)]
            pub $field: Option<f64>,
        ] [$($sets)* ($field, $($path).+)] $($rest)*);
    };
    (@munch [$($fields:tt)*] [$($sets:tt)*]
        $(#[doc = $doc:literal])* switch $field:ident: $value_name:literal in $heading:ident => $($path:ident).+; $($rest:tt)*) => {
        param_args!(@munch [$($fields)*
            $(#[doc = $doc])*
            #[arg(long, value_name = $value_name, num_args = 0..=1, require_equals = true, default_missing_value = "true", help_heading = $heading)]
            pub $field: Option<bool>,
        ] [$($sets)* ($field, $($path).+)] $($rest)*);
    };
    (@munch [$($fields:tt)*] [$(($field:ident, $($path:ident).+))*]) => {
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
            $($fields)*
        }

        impl ParamArgs {
            /// Overwrites the fields whose flags were given.
            pub fn apply_flags(&self, c: &mut SimConfig) {
                $(
                    if let Some(v) = self.$field {
                        c.$($path).+ = v;
                    }
                )*
            }
        }
    };
    ($($entries:tt)*) => {
        param_args!(@munch [] [] $($entries)*);
    };
}

param_args! {
    real leg_length: "M" in WALKER => walker.leg_length;
    real foot_radius: "M" in WALKER => walker.foot_radius;
    real leg_mass: "KG" in WALKER => walker.leg_mass;
    real leg_inertia: "KGM2" in WALKER => walker.leg_inertia;
    real leg_com: "M" in WALKER => walker.leg_com;
    real hip_mass: "KG" in WALKER => walker.hip_mass;
    real slope: "RAD" in WALKER => walker.slope;
    real gravity: "M/S2" in WALKER => walker.gravity;
    real kp: "NM/RAD" in PD => pd.kp;
    real kd: "NMS/RAD" in PD => pd.kd;
    real phi_d: "RAD" in PD => pd.phi_d;
    /// No hip torque at all (passive walking, e.g. down a slope); `--passive=false` turns it off.
    switch passive: "BOOL" in PD => pd.passive;
    real pulse_duration: "S" in PD => learning.pulse_duration;
    real rtol: "TOL" in SIM => options.rtol;
    real atol: "TOL" in SIM => options.atol;
    real max_step: "S" in SIM => options.max_step;
    real phi_min: "RAD" in SIM => options.phi_min;
    real fall_angle: "RAD" in SIM => options.fall_angle;
    real step_time_limit: "S" in SIM => options.step_time_limit;
    /// Count scuffing (swing sole below the floor mid-swing) as a failure [default false].
    switch scuff_is_failure: "BOOL" in SIM => options.scuff_is_failure;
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
}

/// The help text of each parameter flag, from the core's parameter table
/// ([`biped_core::sim::spec`]) and the defaults of `config`: (clap argument id, text).
pub fn parameter_help(config: &SimConfig) -> Vec<(&'static str, String)> {
    PARAMETERS
        .iter()
        .filter(|(_, flag, _)| !flag.is_empty())
        .filter_map(|(name, _, key)| {
            let spec = biped_core::sim::spec::find(name)?;
            let default = biped_core::sim::spec::value(config, key)?;
            let unit = if spec.unit.is_empty() { String::new() } else { format!(", {}", spec.unit) };
            Some((spec.name, format!("{}{unit} [default {}]", spec.doc, biped_core::sim::spec::display(default))))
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
        let changed = biped_core::sim::spec::with_value(&d, "pd.kp", 3.5).unwrap();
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
