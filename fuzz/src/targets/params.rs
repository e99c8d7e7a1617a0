//! `--params` files, TOML and JSON (the CLI's `params_file::parse` and `overlay`, then the
//! core's validation). The first byte picks the format (even: TOML, odd: JSON). Property:
//! refused with a message (an overlay error names its key, a validation error its parameter),
//! or accepted, and the configuration written as TOML and as JSON reads back equal.

use crate::mutate::{self, Rng};
use crate::{Target, Verdict};
use biped_cli::params_file::{overlay, parse, Format};
use biped_core::SimConfig;

/// The target.
#[derive(Default)]
pub struct Params;

impl Params {
    /// A new target.
    pub fn new() -> Self {
        Self
    }
}

fn read(text: &str, format: Format) -> Result<SimConfig, String> {
    let doc = parse(text, format)?;
    overlay(&SimConfig::default(), &doc)
}

fn with_format(format: Format, text: &str) -> Vec<u8> {
    let mut out = vec![u8::from(format == Format::Json)];
    out.extend_from_slice(text.as_bytes());
    out
}

impl Target for Params {
    fn name(&self) -> &'static str {
        "params"
    }

    fn seeds(&mut self) -> Vec<Vec<u8>> {
        let all = SimConfig::default();
        vec![
            with_format(Format::Toml, "[walker]\nleg_com = 0.10\nhip_mass = 3.0\n\n[pd]\nkp = 3.0\nkd = 0.2\n"),
            with_format(Format::Toml, &toml::to_string(&all).expect("default config as TOML")),
            with_format(Format::Json, "{\"pd\": {\"kp\": 4}, \"trial_drops\": [0.01, 0.02]}"),
            with_format(Format::Json, &serde_json::to_string(&all).expect("default config as JSON")),
        ]
    }

    fn mutate(&mut self, input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
        let Some((&tag, body)) = input.split_first() else { return vec![0] };
        let other = other.get(1..).unwrap_or(&[]);
        let body = if tag % 2 == 1 {
            mutate::json_text(body, other, rng)
        } else {
            // TOML: as a tree (through JSON's value model) or as bytes.
            let tree = std::str::from_utf8(body).ok().and_then(|t| toml::from_str::<toml::Table>(t).ok());
            match tree.and_then(|t| serde_json::to_value(t).ok()) {
                Some(mut v) if !rng.one_in(3) => {
                    mutate::json_tree(&mut v, rng);
                    toml::to_string(&v).map(String::into_bytes).unwrap_or_else(|_| mutate::bytes(body, other, rng))
                }
                _ => mutate::bytes(body, other, rng),
            }
        };
        let mut out = vec![if rng.one_in(50) { tag ^ 1 } else { tag }];
        out.extend(body);
        out
    }

    fn check(&mut self, input: &[u8]) -> Result<Verdict, String> {
        let Some((&tag, body)) = input.split_first() else { return Ok(Verdict::Refused("empty".into())) };
        let Ok(text) = std::str::from_utf8(body) else {
            return Ok(Verdict::Refused("not UTF-8 (util::files::read_text refuses it)".into()));
        };
        let format = if tag % 2 == 1 { Format::Json } else { Format::Toml };
        let config = match read(text, format) {
            Ok(c) => c,
            Err(m) if m.trim().is_empty() => return Err("an empty error message".into()),
            Err(m) => return Ok(Verdict::Refused(m)),
        };
        if let Err(e) = config.validate() {
            if e.name.is_empty() || e.rule.is_empty() {
                return Err(format!("a validation error without its parameter: {e:?}"));
            }
            return Ok(Verdict::Refused(format!("invalid `{}`: {}", e.name, e.rule)));
        }
        let as_toml = toml::to_string(&config).map_err(|e| format!("an accepted configuration is no TOML: {e}"))?;
        let as_json = serde_json::to_string(&config).map_err(|e| format!("no JSON: {e}"))?;
        // TOML integers are signed 64-bit (TOML 1.0): a seed above i64::MAX, which JSON and
        // `--seed` accept, has no TOML spelling. Finding 1 of this target; left so (the CLI
        // writes configurations as JSON), and such a configuration round-trips through JSON.
        let formats = if config.seed > i64::MAX as u64 {
            vec![(as_json, Format::Json)]
        } else {
            vec![(as_toml, Format::Toml), (as_json, Format::Json)]
        };
        for (written, f) in formats {
            match read(&written, f) {
                Ok(back) if back == config => {}
                Ok(_) => return Err(format!("{f:?} round trip changed the configuration:\n{written}")),
                Err(m) => return Err(format!("{f:?} written from an accepted configuration is refused: {m}")),
            }
        }
        Ok(Verdict::Accepted)
    }
}
