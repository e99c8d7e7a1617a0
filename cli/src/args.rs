//! The parameter flags shared by every subcommand, and their resolution into a validated
//! `biped_core::SimConfig`: defaults < `--preset` < `--params FILE` < individual flags. The flags
//! are the rows of the core's parameter table (`biped_core::sim::spec`) marked as CLI flags.

use crate::error::CliError;
use crate::params_file;
use biped_core::sim::presets::Preset;
use biped_core::sim::spec::{self as table, Kind, ParamSpec};
use biped_core::util::coded::Coded;
use biped_core::{ParamError, SimConfig};
use clap::{Arg, ArgMatches};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

const WALKER: &str = "Walker (plant) parameters";
const PD: &str = "PD controller parameters";
const SIM: &str = "Simulation parameters";
const LEARNING: &str = "Learning parameters";
const SOURCES: &str = "Parameter sources";

/// A value given by a parameter flag.
#[derive(Debug, Clone, PartialEq)]
pub enum FlagValue {
    /// `--name X` of a real (or whole-number) parameter.
    Real(f64),
    /// `--name` or `--name=BOOL` of a switch.
    Switch(bool),
    /// `--name NAME` of an enumeration: one of its names.
    Name(String),
    /// `--name A,B` of a set of an enumeration's values: their names.
    Names(Vec<String>),
}

/// The plant, controller and integrator parameters as optional flags, one for each row of the
/// core's table ([`biped_core::sim::spec`]) marked as a CLI flag: the flag, its value name,
/// help section and help text come from the row (unset flags keep the value from the preset or
/// the parameter file).
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct ParamArgs {
    /// Named parameter set applied before the file and the flags.
    #[arg(
        long,
        value_name = "NAME",
        value_parser = coded_parser::<Preset>(),
        help = "Named parameter set applied before the file and the flags",
        help_heading = SOURCES
    )]
    pub preset: Option<Preset>,
    /// TOML or JSON file shaped like biped_core::SimConfig (sections walker, pd, options, learning, trial, ...).
    #[arg(
        long,
        value_name = "FILE",
        help = "TOML or JSON file shaped like biped_core::SimConfig (sections walker, pd, options, learning, trial, ...)",
        help_heading = SOURCES
    )]
    pub params: Option<PathBuf>,
    /// The parameter flags given.
    #[command(flatten)]
    pub table: TableFlags<AllRows>,
}

/// A set of rows of the core's table offered as flags.
pub trait FlagRows {
    /// The rows, in the table's order.
    fn rows() -> impl Iterator<Item = &'static ParamSpec>;
}

/// Every row that is a CLI flag ([`flag_rows`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AllRows;

impl FlagRows for AllRows {
    fn rows() -> impl Iterator<Item = &'static ParamSpec> {
        flag_rows()
    }
}

/// The agent rows ([`agent_rows`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AgentRows;

impl FlagRows for AgentRows {
    fn rows() -> impl Iterator<Item = &'static ParamSpec> {
        agent_rows()
    }
}

/// The flags of the rows `R` (flag, value name, help section and text from each row), as a
/// clap argument group.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TableFlags<R> {
    /// The flags given, in the table's order: (row, value).
    pub flags: Vec<(&'static ParamSpec, FlagValue)>,
    rows: std::marker::PhantomData<R>,
}

impl<R: FlagRows + Default> clap::Args for TableFlags<R> {
    fn augment_args(command: clap::Command) -> clap::Command {
        add_flags(command, R::rows(), &parameter_help(&SimConfig::default()))
    }

    fn augment_args_for_update(command: clap::Command) -> clap::Command {
        Self::augment_args(command)
    }
}

impl<R: FlagRows + Default> clap::FromArgMatches for TableFlags<R> {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        let mut args = Self::default();
        args.update_from_arg_matches(matches)?;
        Ok(args)
    }

    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        given_flags(matches, R::rows(), &mut self.flags);
        Ok(())
    }
}

/// The agent flags of [`agent_rows`] alone (`biped learning-study`, whose variants set the
/// rest).
pub type AgentArgs = TableFlags<AgentRows>;

/// The rows of the core's table that are CLI flags.
pub fn flag_rows() -> impl Iterator<Item = &'static ParamSpec> {
    table::PARAMETERS.iter().filter(|p| p.cli_flag)
}

/// The flag of a row (`--leg-length`), if it is one.
pub fn flag_of(p: &ParamSpec) -> Option<String> {
    p.cli_flag.then(|| format!("--{}", p.name.replace('_', "-")))
}

/// The rows of the agent's choice and the linear agent's tiling (`--agent-kind`, `--features`,
/// …): the flags `biped learning-study` lays over every variant.
pub fn agent_rows() -> impl Iterator<Item = &'static ParamSpec> {
    flag_rows().filter(|p| {
        p.key == table::AGENT_KIND.key || p.key == table::TRACES.key || p.key.starts_with("learning.linear.")
    })
}

/// The help section of a row: by the part of the configuration its key is in.
fn heading(p: &ParamSpec) -> &'static str {
    match p.key.split('.').next() {
        Some("walker") => WALKER,
        Some("options") => SIM,
        Some("learning") => LEARNING,
        _ => PD,
    }
}

/// The value name of a row's flag, from its unit: `N·m/rad` → `NM/RAD`, dimensionless `VALUE`.
fn value_name(p: &ParamSpec) -> String {
    match (p.kind, p.unit) {
        (Kind::Flag, _) => "BOOL".into(),
        (Kind::Enumeration, _) => "NAME".into(),
        (Kind::EnumerationSet, _) => "NAMES".into(),
        (_, "") => "VALUE".into(),
        _ => p.unit_ascii().replace('.', "").to_uppercase(),
    }
}

/// `command` with a flag for each of `rows`: its name, value name, help section and help text
/// (`help`, by row name) from the row, its parser from the row's kind.
fn add_flags(
    command: clap::Command,
    rows: impl Iterator<Item = &'static ParamSpec>,
    help: &[(&'static str, String)],
) -> clap::Command {
    rows.fold(command, |command, p| {
        let text = help.iter().find(|(id, _)| *id == p.name).map(|(_, t)| t.clone()).unwrap_or_default();
        let arg = Arg::new(p.name)
            .long(p.name.replace('_', "-"))
            .value_name(value_name(p))
            .help(text)
            .help_heading(heading(p));
        let arg = match p.kind {
            Kind::Flag => arg
                .num_args(0..=1)
                .require_equals(true)
                .default_missing_value("true")
                .value_parser(clap::value_parser!(bool)),
            // The names are checked where the value is applied (serde names the valid ones).
            Kind::Enumeration => arg.value_parser(clap::builder::NonEmptyStringValueParser::new()),
            Kind::EnumerationSet => {
                arg.value_delimiter(',').num_args(1).value_parser(clap::builder::NonEmptyStringValueParser::new())
            }
            _ => arg.allow_negative_numbers(true).value_parser(clap::value_parser!(f64)),
        };
        command.arg(arg)
    })
}

/// The flags of `rows` given in `matches`, in the rows' order, each replacing an earlier value.
fn given_flags(
    matches: &ArgMatches,
    rows: impl Iterator<Item = &'static ParamSpec>,
    flags: &mut Vec<(&'static ParamSpec, FlagValue)>,
) {
    for p in rows {
        let given = match p.kind {
            Kind::Flag => matches.get_one::<bool>(p.name).map(|b| FlagValue::Switch(*b)),
            Kind::Enumeration => matches.get_one::<String>(p.name).map(|n| FlagValue::Name(n.clone())),
            Kind::EnumerationSet => matches.get_many::<String>(p.name).map(|n| FlagValue::Names(n.cloned().collect())),
            _ => matches.get_one::<f64>(p.name).map(|x| FlagValue::Real(*x)),
        };
        if let Some(v) = given {
            flags.retain(|(q, _)| q.name != p.name);
            flags.push((p, v));
        }
    }
}

/// Overwrites the fields of `c` that `flags` set (each at its row's key); a value the field
/// cannot hold is a usage error naming the flag (and, for a name, the valid ones).
pub fn apply_flag_values(flags: &[(&'static ParamSpec, FlagValue)], c: &mut SimConfig) -> Result<(), CliError> {
    use serde_json::Value;
    for (p, v) in flags {
        let value = match v {
            // A whole number for a count: serde reads no u32 from 8.0.
            FlagValue::Real(x)
                if p.kind == Kind::Integer && x.fract() == 0.0 && *x >= 0.0 && *x <= f64::from(u32::MAX) =>
            {
                Some(Value::from(*x as u64))
            }
            FlagValue::Real(x) => serde_json::Number::from_f64(*x).map(Value::Number),
            FlagValue::Switch(b) => Some(Value::Bool(*b)),
            FlagValue::Name(n) => Some(Value::String(n.clone())),
            FlagValue::Names(names) => Some(Value::Array(names.iter().cloned().map(Value::String).collect())),
        };
        let flag = flag_of(p).unwrap_or_default();
        let invalid = |why: String| CliError::Usage(format!("invalid {flag}: {v:?} is not a value of {}{why}", p.key));
        let mut tree = serde_json::to_value(&*c).map_err(|_| invalid(String::new()))?;
        let slot = p.key.split('.').try_fold(&mut tree, |t, k| t.get_mut(k)).ok_or_else(|| invalid(String::new()))?;
        *slot = value.ok_or_else(|| invalid(String::new()))?;
        *c = serde_json::from_value(tree).map_err(|e| invalid(format!(" ({e})")))?;
    }
    Ok(())
}

impl ParamArgs {
    /// Overwrites the fields whose flags were given (each at its row's key).
    pub fn apply_flags(&self, c: &mut SimConfig) -> Result<(), CliError> {
        apply_flag_values(&self.table.flags, c)
    }
}

/// `Ok` when `v`, given by `flag`, lies in the range of the table's row `p`; otherwise a usage
/// error that names the flag and the range.
pub fn check_flag(flag: &str, p: &ParamSpec, v: f64) -> Result<(), CliError> {
    p.check(v).map_err(|e| CliError::Usage(format!("invalid {flag} {v}: {}", e.rule)))
}

/// A validated configuration and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
        self.apply_flags(&mut config)?;
        config.validate().map_err(|e| param_error(&e))?;
        Ok(Resolved { preset, params_file: self.params.as_ref().map(|p| p.display().to_string()), config })
    }
}

/// The help text of each parameter flag, from the core's parameter table
/// ([`biped_core::sim::spec`]) and the defaults of `config`: (clap argument id, text).
pub fn parameter_help(config: &SimConfig) -> Vec<(&'static str, String)> {
    flag_rows()
        .map(|p| {
            let unit = if p.unit.is_empty() { String::new() } else { format!(", {}", p.unit) };
            (p.name, format!("{}{unit}{}", p.doc, table::help_note(config, p)))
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

/// A usage error for a parameter the core rejected, with the flag and file key that set it
/// (from the core's table).
pub fn param_error(e: &ParamError) -> CliError {
    let hint = table::find(e.name)
        .filter(|p| !p.key.is_empty())
        .map(|p| match flag_of(p) {
            None => format!(" (params-file key {})", p.key),
            Some(flag) => format!(" (flag {flag}, params-file key {})", p.key),
        })
        .unwrap_or_default();
    CliError::Usage(format!("{e}{hint}"))
}

/// A flag naming a value of one of the core's coded enums (`--preset NAME`, ...): clap lists the
/// names in `--help` and refuses any other with exit 2.
pub fn coded_parser<T: Coded + Send + Sync>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(T::all().iter().map(|v| v.name()))
        .try_map(|name| T::from_name(&name).ok_or("not a name of the enum"))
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
        assert_eq!(kp(&help), "Proportional gain kp of the PD hip controller, N·m/rad, range ≥ 0 [default 3]");
        let changed = biped_core::sim::spec::with_value(&d, "pd.kp", 3.5).unwrap();
        assert!(kp(&parameter_help(&changed)).ends_with("[default 3.5]"));
        assert!(help.iter().any(|(id, text)| *id == "rtol" && text.ends_with("[default 1e-9]")), "{help:?}");
        // Every flag of the table has a generated text.
        let flags = flag_rows().count();
        assert_eq!(help.len(), flags);
        let command = with_parameter_help(<crate::Cli as clap::CommandFactory>::command(), &changed);
        let cycle = command.find_subcommand("cycle").unwrap();
        let arg = cycle.get_arguments().find(|a| a.get_id() == "kp").unwrap();
        assert!(arg.get_help().unwrap().to_string().ends_with("[default 3.5]"));
    }
}
