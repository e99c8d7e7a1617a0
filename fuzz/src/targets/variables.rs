//! The FMU's variable batch setters (fmi2SetReal/Integer/Boolean/String) through the C ABI,
//! interleaved with state changes (initialisation, steps, reset). The input is a program: each
//! op byte picks a call; a batch names its variables (from the table, or any value reference)
//! and values (edges, raw bits, in range). Property: a batch is applied whole (every element
//! reads back as set, nothing else changed) or refused whole with fmi2Error and a message that
//! names its element (nothing changed); no call is ever fmi2Fatal.

use super::BIPED;
use crate::mutate::{Rng, EDGE_F64};
use crate::{Target, Verdict};
use biped_fmu::state::decode;
use biped_fmu::variables::{Access, VarType, Variable, VARIABLES};
use biped_fmu_host::{take_logs, Fmu2, ERROR, FATAL, OK};
use std::ffi::CString;

/// The target (one instance, reset before every input).
pub struct Variables {
    fmu: Fmu2,
}

impl Variables {
    /// A new target.
    pub fn new() -> Self {
        Self { fmu: Fmu2::new(BIPED, "fuzz_vars") }
    }
}

impl Default for Variables {
    fn default() -> Self {
        Self::new()
    }
}

/// A value as read back through the C ABI.
#[derive(Debug, Clone, PartialEq)]
enum Val {
    Real(u64),
    Int(i32),
    Text(Vec<u8>),
}

struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }
    fn u8(&mut self) -> u8 {
        let b = self.bytes.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    fn array<const N: usize>(&mut self) -> [u8; N] {
        let mut a = [0u8; N];
        for x in &mut a {
            *x = self.u8();
        }
        a
    }
}

/// Every parameter and input as the FMU holds it, through the getters; before initialisation
/// (where they are not allowed) from the serialized FMU state.
fn read_all(fmu: &mut Fmu2) -> Result<Vec<(u32, Val)>, String> {
    let mut out = Vec::new();
    for v in VARIABLES {
        let (s, x) = match v.access {
            Access::Real(..) => fmu.get_real(v.vr).map_second(|x| Val::Real(x.to_bits())),
            Access::Integer(..) => fmu.get_integer(v.vr).map_second(Val::Int),
            Access::Boolean(..) => fmu.get_boolean(v.vr).map_second(Val::Int),
            Access::String(..) => fmu.get_string(v.vr).map_second(Val::Text),
            Access::RealOut(_) | Access::IntegerOut(_) | Access::BooleanOut(_) => continue,
        };
        if s != OK {
            take_logs();
            return read_from_state(fmu);
        }
        out.push((v.vr, x));
    }
    Ok(out)
}

trait MapSecond<A, B> {
    fn map_second<C>(self, f: impl FnOnce(B) -> C) -> (A, C);
}
impl<A, B> MapSecond<A, B> for (A, B) {
    fn map_second<C>(self, f: impl FnOnce(B) -> C) -> (A, C) {
        (self.0, f(self.1))
    }
}

fn read_from_state(fmu: &mut Fmu2) -> Result<Vec<(u32, Val)>, String> {
    let bytes = fmu.state_bytes().map_err(|s| format!("fmi2GetFMUstate failed with status {s}: {:?}", take_logs()))?;
    let d = decode(&biped_fmu::guid(), &bytes).map_err(|e| format!("the FMU's own state: {e}"))?;
    Ok(VARIABLES
        .iter()
        .filter_map(|v| {
            let x = match v.access {
                Access::Real(get, _) => Val::Real(get(&d.values).to_bits()),
                Access::Integer(get, _) => Val::Int(get(&d.values)),
                Access::Boolean(get, _) => Val::Int(i32::from(get(&d.values))),
                Access::String(get, _) => Val::Text(get(&d.values).as_bytes().to_vec()),
                Access::RealOut(_) | Access::IntegerOut(_) | Access::BooleanOut(_) => return None,
            };
            Some((v.vr, x))
        })
        .collect())
}

fn pick_var(c: &mut Cursor, ty: VarType) -> (u32, Option<&'static Variable>) {
    let of_type: Vec<&Variable> = VARIABLES.iter().filter(|v| v.var_type() == ty).collect();
    let sel = c.u8();
    if sel < 240 || of_type.is_empty() {
        let v = of_type[usize::from(sel) % of_type.len()];
        (v.vr, Some(v))
    } else {
        let vr = u32::from_le_bytes(c.array());
        (vr, biped_fmu::variables::by_vr(vr))
    }
}

fn in_range(c: &mut Cursor, v: Option<&Variable>) -> f64 {
    let (lo, hi) = v.map_or((-10.0, 10.0), |v| (v.min().unwrap_or(-10.0), v.max().unwrap_or(10.0).min(1e3)));
    lo + (hi - lo) * f64::from(c.u8()) / 255.0
}

impl Variables {
    /// One batch of `ty`; checks the property.
    fn batch(&mut self, c: &mut Cursor, ty: VarType) -> Result<Option<String>, String> {
        let n = usize::from(c.u8() % 5);
        let mut vrs = Vec::with_capacity(n);
        let mut expect: Vec<Val> = Vec::with_capacity(n);
        let (mut reals, mut ints, mut texts) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..n {
            let (vr, v) = pick_var(c, ty);
            vrs.push(vr);
            let k = c.u8();
            match ty {
                VarType::Real => {
                    let x = match k % 4 {
                        0 => EDGE_F64[usize::from(k / 4) % EDGE_F64.len()],
                        1 => f64::from_le_bytes(c.array()),
                        _ => in_range(c, v),
                    };
                    reals.push(x);
                    expect.push(Val::Real(x.to_bits()));
                }
                VarType::Integer => {
                    let x = if k % 2 == 0 { i32::from_le_bytes(c.array()) } else { in_range(c, v).round() as i32 };
                    ints.push(x);
                    expect.push(Val::Int(x));
                }
                VarType::Boolean => {
                    let x = if k % 4 == 0 { i32::from_le_bytes(c.array()) } else { i32::from(k % 2 == 1) };
                    ints.push(x);
                    expect.push(Val::Int(i32::from(x != 0)));
                }
                VarType::String => {
                    let len = usize::from(k % 24);
                    let bytes: Vec<u8> = (0..len).map(|_| c.u8()).filter(|b| *b != 0).collect();
                    texts.push(CString::new(bytes.clone()).map_err(|e| e.to_string())?);
                    expect.push(Val::Text(bytes));
                }
            }
        }
        let before = read_all(&mut self.fmu)?;
        take_logs();
        let status = match ty {
            VarType::Real => self.fmu.set_real(&vrs, &reals),
            VarType::Integer => self.fmu.set_integer(&vrs, &ints),
            VarType::Boolean => self.fmu.set_boolean(&vrs, &ints),
            VarType::String => self.fmu.set_string(&vrs, &texts),
        };
        let logs = take_logs();
        let after = read_all(&mut self.fmu)?;
        match status {
            OK => {
                let mut want = before;
                for (vr, x) in vrs.iter().zip(expect) {
                    match want.iter_mut().find(|(r, _)| r == vr) {
                        Some(slot) => slot.1 = x,
                        None => return Err(format!("fmi2OK for value reference {vr}, which is not settable")),
                    }
                }
                if after != want {
                    return Err(format!("an accepted {ty:?} batch {vrs:?} did not read back as set"));
                }
                Ok(None)
            }
            ERROR => {
                if after != before {
                    return Err(format!("a refused {ty:?} batch {vrs:?} changed values: {logs:?}"));
                }
                match logs.iter().find(|m| m.contains(": element ") || m.contains("is not allowed in state")) {
                    Some(m) => Ok(Some(m.clone())),
                    None => Err(format!("a refused batch without a message naming its element: {logs:?}")),
                }
            }
            other => Err(format!("a {ty:?} batch returned status {other}: {logs:?}")),
        }
    }
}

impl Target for Variables {
    fn name(&self) -> &'static str {
        "variables"
    }

    fn seeds(&mut self) -> Vec<Vec<u8>> {
        let mut rng = Rng::new(15);
        let mut seeds: Vec<Vec<u8>> = vec![
            // Set in range while instantiated, initialise, set inputs, step, reset.
            vec![0, 3, 1, 2, 100, 7, 3, 200, 4, 1, 1, 1, 5, 0, 2, 60, 2, 6, 6, 7],
            vec![3, 2, 0, 10, b'a', b'b', b'c', b'.', b'j', b's', b'o', b'n', 0, 0, 2, 0, 1],
            vec![1, 4, 0, 1, 3, 1, 5, 1, 7, 1, 2, 2, 0, 1, 1, 0],
        ];
        seeds.extend((0..8).map(|_| (0..48).map(|_| rng.u64() as u8).collect::<Vec<u8>>()));
        seeds
    }

    fn check(&mut self, input: &[u8]) -> Result<Verdict, String> {
        if self.fmu.reset() != OK {
            self.fmu = Fmu2::new(BIPED, "fuzz_vars");
        }
        take_logs();
        let mut c = Cursor { bytes: input, at: 0 };
        let mut refusal = None;
        let mut ops = 0;
        while !c.done() && ops < 24 {
            ops += 1;
            let status = match c.u8() % 8 {
                0 => self.batch(&mut c, VarType::Real)?.map(|m| refusal = Some(m)).map_or(OK, |()| ERROR),
                1 => self.batch(&mut c, VarType::Integer)?.map(|m| refusal = Some(m)).map_or(OK, |()| ERROR),
                2 => self.batch(&mut c, VarType::Boolean)?.map(|m| refusal = Some(m)).map_or(OK, |()| ERROR),
                3 => self.batch(&mut c, VarType::String)?.map(|m| refusal = Some(m)).map_or(OK, |()| ERROR),
                4 => self.fmu.enter_init(),
                5 => self.fmu.exit_init(),
                6 => self.fmu.step(1e-3),
                _ => self.fmu.reset(),
            };
            if status == FATAL {
                let logs = take_logs();
                self.fmu = Fmu2::new(BIPED, "fuzz_vars");
                return Err(format!("fmi2Fatal: {logs:?}"));
            }
        }
        Ok(refusal.map_or(Verdict::Accepted, Verdict::Refused))
    }
}
