//! `fmi2DeSerializeFMUstate` through the C ABI. Property: bytes are refused with fmi2Error, a
//! logged message and no new state, the instance unchanged; or they are accepted, serialize back
//! to the same bytes, can be set, stepped (never fmi2Fatal), and the state then taken
//! round-trips (get, serialize, deserialize, set, get: the same bytes).

use super::BIPED;
use crate::mutate::{self, Rng, EDGE_F64};
use crate::{Target, Verdict};
use biped_fmu::machine::State;
use biped_fmu::state::{decode, encode, reseal};
use biped_fmu::variables::{Access, VARIABLES};
use biped_fmu_host::{take_logs, Fmu2, ERROR, FATAL, OK};
use fmi_sys::fmi2::fmi2FMUstate;

/// The target (one instance, set back to its baseline state after every accepted input).
pub struct FmuState {
    fmu: Fmu2,
    baseline: fmi2FMUstate,
    baseline_bytes: Vec<u8>,
    guid: String,
    runs: u64,
}

fn started() -> (Fmu2, fmi2FMUstate, Vec<u8>) {
    let mut fmu = Fmu2::walking(BIPED, "fuzz_state", 50, 1e-3);
    let (s, baseline) = fmu.get_state();
    assert_eq!(s, OK);
    let bytes = fmu.serialize(baseline).expect("baseline state");
    (fmu, baseline, bytes)
}

impl FmuState {
    /// A new target.
    pub fn new() -> Self {
        let (fmu, baseline, baseline_bytes) = started();
        Self { fmu, baseline, baseline_bytes, guid: biped_fmu::guid(), runs: 0 }
    }

    fn restart(&mut self) {
        let (fmu, baseline, bytes) = started();
        (self.fmu, self.baseline, self.baseline_bytes) = (fmu, baseline, bytes);
    }

    fn accepted(&mut self, input: &[u8], mut st: fmi2FMUstate) -> Result<Verdict, String> {
        let fail = |what: &str| Err(format!("{what}; log: {:?}", take_logs()));
        if st.is_null() {
            return fail("fmi2OK without a state");
        }
        if self.fmu.serialize(st).as_deref() != Ok(input) {
            return fail("the deserialized state does not serialize to the same bytes");
        }
        if self.fmu.set_state(st) != OK {
            return fail("deserialized, but fmi2SetFMUstate refused it");
        }
        if self.fmu.step(1e-3) == FATAL {
            return fail("a step from the accepted state was fmi2Fatal");
        }
        let b1 = self.fmu.state_bytes().map_err(|s| format!("state after the step: status {s}"))?;
        let (s, mut restored) = self.fmu.deserialize(&b1);
        if s != OK || self.fmu.set_state(restored) != OK {
            return fail("the FMU refused a state it had just written");
        }
        let b2 = self.fmu.state_bytes().map_err(|s| format!("state after the restore: status {s}"))?;
        if b1 != b2 {
            return fail("get/serialize/deserialize/set/get does not round-trip");
        }
        self.fmu.free_state(&mut restored);
        self.fmu.free_state(&mut st);
        if self.fmu.set_state(self.baseline) != OK {
            return fail("the baseline state could not be set back");
        }
        take_logs();
        Ok(Verdict::Accepted)
    }
}

impl Default for FmuState {
    fn default() -> Self {
        Self::new()
    }
}

/// A state at another point: before initialisation, and learning with traces and a step-down.
fn more_seeds() -> Vec<Vec<u8>> {
    let mut fresh = Fmu2::new(BIPED, "fuzz_seed");
    let before = fresh.state_bytes().expect("state before initialisation");
    let vr = |n| biped_fmu::variables::by_name(n).expect("variable").vr;
    assert_eq!(fresh.enter_init(), OK);
    assert_eq!(fresh.set_integer(&[vr("controller_mode")], &[2]), OK);
    assert_eq!(fresh.set_real(&[vr("trial_step_down")], &[0.03]), OK);
    let in_init = fresh.state_bytes().expect("state in initialisation");
    assert_eq!(fresh.exit_init(), OK);
    for _ in 0..40 {
        assert_eq!(fresh.step(0.05), OK);
    }
    let learning = fresh.state_bytes().expect("state while learning");
    vec![before, in_init, learning]
}

impl Target for FmuState {
    fn name(&self) -> &'static str {
        "fmu_state"
    }

    fn seeds(&mut self) -> Vec<Vec<u8>> {
        let mut s = vec![self.baseline_bytes.clone()];
        s.extend(more_seeds());
        s
    }

    fn mutate(&mut self, input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
        match rng.below(4) {
            // Raw: mostly the checksum's business.
            0 => mutate::bytes(input, other, rng),
            // Re-sealed: past the checksum into the field checks.
            1 => {
                let mut out = mutate::bytes(input, other, rng);
                reseal(&mut out);
                out
            }
            // Structured: one field of a valid state, or its core snapshot's JSON tree.
            _ => match decode(&self.guid, input) {
                Ok(mut d) => {
                    let mut core = d.sim.as_ref().map(|s| s.snapshot());
                    match rng.below(4) {
                        0 => d.header.state = State::from_code(i64::from(rng.below(9) as u8)).unwrap_or(State::Fatal),
                        1 => {
                            let x = *rng.pick(&EDGE_F64);
                            match rng.below(6) {
                                0 => d.header.time = x,
                                1 => d.header.start_time = x,
                                2 => d.header.stop_time = (!rng.one_in(3)).then_some(x),
                                3 => d.header.last_successful_time = x,
                                4 => d.header.applied_floor_step = x,
                                _ => d.header.applied_step_down = x,
                            }
                        }
                        2 => {
                            let v = rng.pick(VARIABLES);
                            let x = *rng.pick(&EDGE_F64);
                            match v.access {
                                Access::Real(_, set) => set(&mut d.values, x),
                                Access::Integer(_, set) => set(&mut d.values, x as i32),
                                Access::Boolean(_, set) => set(&mut d.values, x != 0.0),
                                Access::String(_, set) => set(&mut d.values, format!("{x}")),
                                _ => {}
                            }
                        }
                        _ => {
                            core = match core {
                                Some(c) => Some(mutate::json_text(&c, &[], rng)),
                                None => other.get(..other.len().min(64)).map(<[u8]>::to_vec),
                            }
                        }
                    }
                    let mut out = Vec::new();
                    encode(&self.guid, &d.header, &d.values, core.as_deref(), &mut out);
                    out
                }
                Err(_) => {
                    let mut out = mutate::bytes(input, other, rng);
                    reseal(&mut out);
                    out
                }
            },
        }
    }

    fn check(&mut self, input: &[u8]) -> Result<Verdict, String> {
        take_logs();
        self.runs += 1;
        let (s, st) = self.fmu.deserialize(input);
        let verdict = match s {
            OK => self.accepted(input, st),
            ERROR => {
                let logs = take_logs();
                if !st.is_null() {
                    return Err("fmi2Error, but a state was returned".into());
                }
                let Some(m) = logs.iter().find(|m| m.starts_with("fmi2DeSerializeFMUstate: ")) else {
                    return Err(format!("refused without a message naming the call: {logs:?}"));
                };
                let m = m.clone();
                // Nothing changed (checked on every 16th refusal: the state is a few kB of JSON).
                if self.runs % 16 == 0 && self.fmu.state_bytes().as_ref() != Ok(&self.baseline_bytes) {
                    return Err(format!("a refused state changed the instance ({m})"));
                }
                Ok(Verdict::Refused(m))
            }
            other => Err(format!("status {other}; log: {:?}", take_logs())),
        };
        if verdict.is_err() {
            self.restart();
        }
        verdict
    }
}
