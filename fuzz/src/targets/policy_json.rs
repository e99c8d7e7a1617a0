//! Q-table JSON (`policy_file`, `policy.json`) and agent JSON. Property: refused with an error
//! (a policy the simulation refuses leaves its Q-table as it was), or accepted and written back
//! to the same JSON, which reads back to the same bits.

use crate::mutate::{self, Rng};
use crate::{Target, Verdict};
use biped_core::control::sarsa::{QTable, SarsaAgent};
use biped_core::study::experiments::feedback_rule_policy;
use biped_core::{SimConfig, Simulation};

/// The target (one simulation to load policies into).
pub struct PolicyJson {
    sim: Simulation,
    policy: String,
}

impl PolicyJson {
    /// A new target.
    pub fn new() -> Self {
        let sim = Simulation::new(SimConfig::default()).expect("default simulation");
        let policy = sim.policy_json();
        Self { sim, policy }
    }
}

impl Default for PolicyJson {
    fn default() -> Self {
        Self::new()
    }
}

fn same_table(a: &QTable, b: &QTable) -> bool {
    a.n_states() == b.n_states()
        && a.n_actions() == b.n_actions()
        && a.values().iter().zip(b.values()).all(|(x, y)| x.to_bits() == y.to_bits())
}

impl PolicyJson {
    fn q_table(&mut self, text: &str) -> Result<Option<String>, String> {
        let q = match QTable::from_json(text) {
            Ok(q) => q,
            Err(e) => return Ok(Some(format!("q-table: {e}"))),
        };
        let j = q.to_json().map_err(|e| format!("an accepted Q-table cannot be written: {e}"))?;
        let back = QTable::from_json(&j).map_err(|e| format!("a written Q-table does not read back: {e}"))?;
        if !same_table(&q, &back) || back.to_json().ok().as_deref() != Some(&j) {
            return Err("Q-table JSON does not round-trip".into());
        }
        match self.sim.load_policy_json(text) {
            Ok(()) => {
                if self.sim.policy_json() != j {
                    return Err("the loaded policy is not the table read".into());
                }
                self.sim.load_policy_json(&self.policy).map_err(|e| format!("the default policy: {e}"))?;
                Ok(None)
            }
            Err(e) => {
                if self.sim.policy_json() != self.policy {
                    return Err(format!("a refused policy changed the Q-table ({e})"));
                }
                Ok(Some(format!("policy: {e}")))
            }
        }
    }

    fn agent(text: &str) -> Result<Option<String>, String> {
        let a = match SarsaAgent::from_json(text) {
            Ok(a) => a,
            Err(e) => return Ok(Some(format!("agent: {e}"))),
        };
        let j = a.to_json().map_err(|e| format!("an accepted agent cannot be written: {e}"))?;
        let back = SarsaAgent::from_json(&j).map_err(|e| format!("a written agent does not read back: {e}"))?;
        if back.to_json().ok().as_deref() != Some(&j) || !same_table(a.q(), back.q()) {
            return Err("agent JSON does not round-trip".into());
        }
        Ok(None)
    }
}

impl Target for PolicyJson {
    fn name(&self) -> &'static str {
        "policy_json"
    }

    fn seeds(&mut self) -> Vec<Vec<u8>> {
        let rule = feedback_rule_policy(&SimConfig::default(), 1.25).to_json().expect("rule");
        let small = QTable::from_values(2, 3, vec![0.5, -1.0, 2.0, 0.0, 1e-300, 3.25]).expect("table");
        let agent = self.sim.controller().agent().to_json().expect("agent");
        vec![rule.into_bytes(), small.to_json().expect("small").into_bytes(), agent.into_bytes()]
    }

    fn mutate(&mut self, input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
        mutate::json_text(input, other, rng)
    }

    fn check(&mut self, input: &[u8]) -> Result<Verdict, String> {
        let Ok(text) = std::str::from_utf8(input) else {
            // A file is read as UTF-8 first (util::files::read_text): such bytes never reach the parser.
            return Ok(Verdict::Refused("not UTF-8".into()));
        };
        let q = self.q_table(text)?;
        let a = Self::agent(text)?;
        match (q, a) {
            (Some(q), Some(a)) => {
                if q.trim().ends_with(':') || a.trim().ends_with(':') {
                    return Err(format!("an empty error message: {q} / {a}"));
                }
                Ok(Verdict::Refused(q))
            }
            _ => Ok(Verdict::Accepted),
        }
    }
}
