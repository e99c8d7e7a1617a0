//! Serialized FMU state: a small versioned binary header around the core's serde snapshot.
//!
//! Layout (little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `BPDFMUST` |
//! | 4 | format version (u32, currently 3) |
//! | 8 | total length in bytes (u64) |
//! | 4 + n | GUID (u32 length + UTF-8): a state of another interface version is rejected |
//! | 1 | state-machine state (u8) |
//! | 1 | flags: bit 0 terminate requested, bit 1 stop time defined, bit 2 core snapshot present, bit 3 a `push_off` was passed to the core |
//! | 7 × 8 | start time, stop time, time (= next communication point), last successful time, s; last seen `step_down_height` and `floor_step` inputs, m; `push_off` last passed to the core, N·s (0 without bit 3) (f64) |
//! | … | every parameter and input in table order: Real f64, Integer i32, Boolean u8, String u32 length + UTF-8 |
//! | 4 + n | the floor read from `floor_profile` (u32 length + `biped-rl/floor` JSON; 0 bytes: level), checked again when read |
//! | 8 + n | core snapshot (u64 length + `Simulation::snapshot()` JSON: plant, controller, Q-table, traces, RNGs, trials) |
//! | 8 | FNV-1a 64 checksum of everything before it |

use crate::machine::State;
use crate::variables::{Access, Values, VARIABLES};
use biped_core::physics::terrain::Terrain;
use biped_core::util::hash::fnv1a64;
use biped_core::Simulation;

/// Magic bytes at the start of a serialized state.
pub const MAGIC: &[u8; 8] = b"BPDFMUST";
/// Current format version (2: the floor and the last `floor_step`; 3: the last `push_off`).
pub const VERSION: u32 = 3;
const CHECKSUM_BASIS: u64 = 0xcbf2_9ce4_8422_2325;

/// The FMU-level part of a state (everything but the core simulation).
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// State-machine state.
    pub state: State,
    /// The FMU asked to terminate (stop_on_fall).
    pub terminate_requested: bool,
    /// Start time of the experiment, s.
    pub start_time: f64,
    /// Stop time, s, if defined.
    pub stop_time: Option<f64>,
    /// FMU time (the next communication point), s.
    pub time: f64,
    /// End of the last successful step, s.
    pub last_successful_time: f64,
    /// Last seen value of the `step_down_height` input, m.
    pub applied_step_down: f64,
    /// Last seen value of the `floor_step` input, m.
    pub applied_floor_step: f64,
    /// `push_off` last passed to the core, N·s (None: it is passed at the next step).
    pub applied_push_off: Option<f64>,
}

/// Writes a state into `out` (cleared first; its capacity is reused).
pub fn encode(guid: &str, header: &Header, values: &Values, core: Option<&[u8]>, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&0u64.to_le_bytes()); // total length, patched below
    put_bytes32(out, guid.as_bytes());
    out.push(header.state as u8);
    let flags = u8::from(header.terminate_requested)
        | (u8::from(header.stop_time.is_some()) << 1)
        | (u8::from(core.is_some()) << 2)
        | (u8::from(header.applied_push_off.is_some()) << 3);
    out.push(flags);
    for x in [
        header.start_time,
        header.stop_time.unwrap_or(0.0),
        header.time,
        header.last_successful_time,
        header.applied_step_down,
        header.applied_floor_step,
        header.applied_push_off.unwrap_or(0.0),
    ] {
        out.extend_from_slice(&x.to_le_bytes());
    }
    for v in VARIABLES {
        match v.access {
            Access::Real(get, _) => out.extend_from_slice(&get(values).to_le_bytes()),
            Access::Integer(get, _) => out.extend_from_slice(&get(values).to_le_bytes()),
            Access::Boolean(get, _) => out.push(u8::from(get(values))),
            Access::String(get, _) => put_bytes32(out, get(values).as_bytes()),
            Access::RealOut(_) | Access::IntegerOut(_) | Access::BooleanOut(_) => {}
        }
    }
    let floor = if values.config.floor.is_empty() {
        String::new()
    } else {
        // The segments were checked when they were read, so they form a floor again.
        Terrain::from_segments(values.config.floor.clone()).and_then(|t| t.to_json()).unwrap_or_default()
    };
    put_bytes32(out, floor.as_bytes());
    let core = core.unwrap_or(&[]);
    out.extend_from_slice(&(core.len() as u64).to_le_bytes());
    out.extend_from_slice(core);
    out.extend_from_slice(&[0; 8]); // checksum, written by `reseal`
    reseal(out);
}

/// Writes the total length and the checksum of a state (bytes 12..20 and the last 8) for its
/// current contents; shorter input is left alone. `encode` ends with it, and the fuzz target
/// uses it so that altered states get past the checksum into the field checks.
pub fn reseal(bytes: &mut [u8]) {
    let n = bytes.len();
    if n < 28 {
        return;
    }
    bytes[12..20].copy_from_slice(&(n as u64).to_le_bytes());
    let sum = fnv1a64(CHECKSUM_BASIS, &bytes[..n - 8]);
    bytes[n - 8..].copy_from_slice(&sum.to_le_bytes());
}

fn put_bytes32(out: &mut Vec<u8>, b: &[u8]) {
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b);
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(format!("truncated at byte {} while reading {what}", self.pos)),
        }
    }
    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], String> {
        let s = self.take(N, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    fn i32(&mut self, what: &str) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }
    fn bytes32(&mut self, what: &str) -> Result<&'a [u8], String> {
        let n = self.u32(what)? as usize;
        self.take(n, what)
    }
}

/// A decoded state.
#[derive(Debug)]
pub struct Decoded {
    /// FMU-level fields.
    pub header: Header,
    /// Parameters and inputs.
    pub values: Values,
    /// The restored core simulation, if the state had one.
    pub sim: Option<Simulation>,
}

/// Reads and fully validates a state written by [`encode`] (garbage, truncated or foreign bytes
/// give an error; nothing is applied here).
pub fn decode(guid: &str, bytes: &[u8]) -> Result<Decoded, String> {
    if bytes.len() < 28 || &bytes[..8] != MAGIC {
        return Err("not a BipedWalker FMU state (bad magic bytes)".into());
    }
    let mut r = Reader { bytes, pos: 8 };
    let version = r.u32("the version")?;
    if version != VERSION {
        return Err(format!("state format version {version} is not supported (this FMU reads {VERSION})"));
    }
    let total = r.u64("the length")?;
    if total != bytes.len() as u64 {
        return Err(format!("the state says it is {total} bytes long but {} bytes were given", bytes.len()));
    }
    let body = &bytes[..bytes.len() - 8];
    let sum = u64::from_le_bytes(bytes[bytes.len() - 8..].try_into().map_err(|_| "truncated checksum")?);
    if fnv1a64(CHECKSUM_BASIS, body) != sum {
        return Err("checksum mismatch: the state bytes are corrupt".into());
    }
    let g = r.bytes32("the GUID")?;
    if g != guid.as_bytes() {
        // A foreign GUID is shown up to 80 bytes: the bytes may be anything, of any length.
        return Err(format!(
            "the state belongs to an FMU with GUID {}{} but this FMU is {guid}",
            String::from_utf8_lossy(&g[..g.len().min(80)]),
            if g.len() > 80 { "…" } else { "" }
        ));
    }
    let state = State::from_code(i64::from(r.u8("the state")?)).ok_or("invalid state-machine state")?;
    if state == State::Fatal {
        return Err("a state in Fatal cannot be restored".into());
    }
    let flags = r.u8("the flags")?;
    if flags & !0b1111 != 0 {
        return Err("invalid flags".into());
    }
    let mut times = [0.0; 7];
    for t in &mut times {
        *t = r.f64("the times")?;
        if !t.is_finite() {
            return Err("non-finite time in the state".into());
        }
    }
    if flags & 0b1000 != 0 && !biped_core::sim::spec::PUSH_OFF.admits(times[6]) {
        return Err(format!("the last push_off in the state, {} N.s, is outside its range", times[6]));
    }
    let mut values = Values::default();
    for v in VARIABLES {
        let bad = |what: &str| format!("invalid value of `{}` in the state: {what}", v.name);
        match v.access {
            Access::Real(_, set) => {
                let x = r.f64(v.name)?;
                if !v.in_range(x) {
                    return Err(bad(&format!("{x} outside {}", v.range_text())));
                }
                set(&mut values, x);
            }
            Access::Integer(_, set) => {
                let x = r.i32(v.name)?;
                if !v.in_range(f64::from(x)) {
                    return Err(bad(&format!("{x} outside {}", v.range_text())));
                }
                set(&mut values, x);
            }
            Access::Boolean(_, set) => match r.u8(v.name)? {
                0 => set(&mut values, false),
                1 => set(&mut values, true),
                b => return Err(bad(&format!("boolean byte {b}"))),
            },
            Access::String(_, set) => {
                let s = std::str::from_utf8(r.bytes32(v.name)?).map_err(|_| bad("not UTF-8"))?;
                set(&mut values, s.to_string());
            }
            Access::RealOut(_) | Access::IntegerOut(_) | Access::BooleanOut(_) => {}
        }
    }
    let floor = std::str::from_utf8(r.bytes32("the floor")?).map_err(|_| "the floor is not UTF-8")?;
    if !floor.is_empty() {
        let t = Terrain::from_json(floor).map_err(|e| format!("the floor in the state: {e}"))?;
        values.config.floor = t.segments().to_vec();
    }
    let n = r.u64("the core snapshot length")?;
    let n = usize::try_from(n).map_err(|_| "core snapshot too long")?;
    let core = r.take(n, "the core snapshot")?;
    if r.pos != body.len() {
        return Err(format!("{} unexpected bytes after the core snapshot", body.len() - r.pos));
    }
    let sim = if flags & 0b100 != 0 {
        Some(Simulation::restore(core).map_err(|e| format!("core snapshot: {e}"))?)
    } else if n != 0 {
        return Err("core snapshot bytes without the flag".into());
    } else {
        None
    };
    let header = Header {
        state,
        terminate_requested: flags & 1 != 0,
        start_time: times[0],
        stop_time: (flags & 2 != 0).then_some(times[1]),
        time: times[2],
        last_successful_time: times[3],
        applied_step_down: times[4],
        applied_floor_step: times[5],
        applied_push_off: (flags & 0b1000 != 0).then_some(times[6]),
    };
    Ok(Decoded { header, values, sim })
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::SimConfig;

    fn header() -> Header {
        Header {
            state: State::StepComplete,
            terminate_requested: false,
            start_time: 0.0,
            stop_time: Some(20.0),
            time: 1.5,
            last_successful_time: 1.5,
            applied_step_down: 0.02,
            applied_floor_step: -0.004,
            applied_push_off: Some(0.3),
        }
    }

    #[test]
    fn round_trip_and_every_truncation_or_flip_is_rejected() {
        let sim = Simulation::new(SimConfig::default()).unwrap();
        let mut values = Values { policy_file: "p.json".into(), ..Values::default() };
        values.config.pd.kp = 4.0;
        values.config.floor = biped_core::physics::terrain::RoughFloor::new(1.0, 3.0, 0.005, (0.2, 0.6), 0.01)
            .generate(3)
            .unwrap()
            .segments()
            .to_vec();
        let mut buf = Vec::new();
        encode("{g}", &header(), &values, Some(&sim.snapshot()), &mut buf);
        let d = decode("{g}", &buf).unwrap();
        assert_eq!(d.header, header());
        assert_eq!(d.values, values);
        assert_eq!(d.sim.unwrap().observe(), sim.observe());
        assert!(decode("{other}", &buf).unwrap_err().contains("GUID"));
        for n in [0, 1, 8, 27, 28, 100, buf.len() - 1] {
            assert!(decode("{g}", &buf[..n]).is_err(), "truncated to {n}");
        }
        for i in [0, 9, 13, 30, 60, buf.len() / 2, buf.len() - 1] {
            let mut b = buf.clone();
            b[i] ^= 0x55;
            assert!(decode("{g}", &b).is_err(), "flipped byte {i}");
        }
        let garbage: Vec<u8> = (0..5000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
        assert!(decode("{g}", &garbage).is_err());
    }
}
