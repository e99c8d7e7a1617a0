//! Mutations: bytes (flips, interesting values, inserts, deletes, splices) and JSON trees
//! (numbers to edge values, changed types, dropped or renamed keys, resized arrays).

use rand::{Rng as _, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::Value;

/// The fuzzer's seeded random numbers.
pub struct Rng(Xoshiro256PlusPlus);

impl Rng {
    /// From a seed (the same seed gives the same run).
    pub fn new(seed: u64) -> Self {
        Self(Xoshiro256PlusPlus::seed_from_u64(seed))
    }
    /// A uniform u64.
    pub fn u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.u64()) * n as u128) >> 64) as usize
    }
    /// True with probability 1/n.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }
    /// One of `items`.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Edge values of the numbers the inputs carry (f64 bits, lengths, counts).
pub const EDGE_F64: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    1e-300,
    -1e-300,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    4.0e9,
    1e-9,
];
const EDGE_U64: [u64; 10] = [0, 1, 2, 0x7f, 0xff, 0xffff, 0x7fff_ffff, 0xffff_ffff, u64::MAX >> 1, u64::MAX];

fn overwrite(out: &mut [u8], at: usize, bytes: &[u8]) {
    let n = bytes.len().min(out.len().saturating_sub(at));
    out[at..at + n].copy_from_slice(&bytes[..n]);
}

/// One to four stacked byte mutations of `input` (splicing with `other` sometimes).
pub fn bytes(input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..=rng.below(4) {
        byte_mutation(&mut out, other, rng);
    }
    out
}

fn byte_mutation(out: &mut Vec<u8>, other: &[u8], rng: &mut Rng) {
    let len = out.len();
    let at = if len == 0 { 0 } else { rng.below(len) };
    match rng.below(11) {
        0 if len > 0 => out[at] ^= 1 << rng.below(8),
        1 if len > 0 => out[at] = rng.u64() as u8,
        2 => {
            let n = 1 + rng.below(16);
            let insert: Vec<u8> = (0..n).map(|_| rng.u64() as u8).collect();
            out.splice(at..at, insert);
        }
        3 if len > 0 => {
            let n = 1 + rng.below((len - at).min(64));
            out.drain(at..at + n);
        }
        4 if len > 0 => {
            let n = 1 + rng.below((len - at).min(64));
            let copy = out[at..at + n].to_vec();
            let to = rng.below(out.len() + 1);
            out.splice(to..to, copy);
        }
        5 if len >= 8 => {
            let x = rng.pick(&EDGE_F64).to_le_bytes();
            overwrite(out, at, &x);
        }
        6 if len >= 4 => {
            let x = *rng.pick(&EDGE_U64);
            if rng.one_in(2) {
                overwrite(out, at, &(x as u32).to_le_bytes());
            } else {
                overwrite(out, at, &x.to_le_bytes());
            }
        }
        7 if len > 0 => out.truncate(at),
        8 if !other.is_empty() => {
            // Splice: a head of this input and a tail of the other.
            let from = rng.below(other.len());
            out.truncate(at);
            out.extend_from_slice(&other[from..]);
        }
        9 if len > 0 => {
            // An ASCII edge: digits, signs, quotes and brackets drive the text parsers.
            out[at] = *rng.pick(b"0123456789-+.eE\"{}[],:nNaI \n=");
        }
        _ if len > 0 => {
            let v = out[at];
            out[at] = if rng.one_in(2) { v.wrapping_add(1) } else { v.wrapping_sub(1) };
        }
        _ => out.push(rng.u64() as u8),
    }
}

/// Number of nodes of a JSON tree.
fn count(v: &Value) -> usize {
    1 + match v {
        Value::Array(a) => a.iter().map(count).sum(),
        Value::Object(o) => o.values().map(count).sum(),
        _ => 0,
    }
}

/// Mutates the `n`-th node (pre-order); true once done.
fn mutate_nth(v: &mut Value, n: &mut usize, rng: &mut Rng) -> bool {
    if *n == 0 {
        json_node(v, rng);
        return true;
    }
    *n -= 1;
    match v {
        Value::Array(a) => a.iter_mut().any(|x| mutate_nth(x, n, rng)),
        Value::Object(o) => o.values_mut().any(|x| mutate_nth(x, n, rng)),
        _ => false,
    }
}

/// A JSON number at an edge (as JSON can spell it: no NaN or infinity).
fn edge_number(rng: &mut Rng) -> Value {
    let x = *rng.pick(&EDGE_F64);
    match rng.below(4) {
        0 => Value::from(*rng.pick(&EDGE_U64)),
        1 => Value::from(-(rng.below(1000) as i64)),
        _ if x.is_finite() => Value::from(x),
        _ => Value::from(1e308),
    }
}

/// One to three structural mutations of a JSON tree.
pub fn json_tree(root: &mut Value, rng: &mut Rng) {
    for _ in 0..=rng.below(3) {
        let mut n = rng.below(count(root));
        mutate_nth(root, &mut n, rng);
    }
}

fn json_node(node: &mut Value, rng: &mut Rng) {
    match rng.below(8) {
        0 => *node = edge_number(rng),
        1 => {
            *node = match rng.below(5) {
                0 => Value::Null,
                1 => Value::Bool(rng.one_in(2)),
                2 => Value::String("x".repeat(rng.below(4))),
                3 => Value::Array(vec![]),
                _ => Value::Object(Default::default()),
            }
        }
        2 => match node {
            Value::Array(a) if !a.is_empty() => {
                let i = rng.below(a.len());
                a.remove(i);
            }
            Value::Object(o) if !o.is_empty() => {
                let k = o.keys().nth(rng.below(o.len())).cloned().unwrap_or_default();
                o.remove(&k);
            }
            _ => *node = edge_number(rng),
        },
        3 => match node {
            Value::Array(a) if !a.is_empty() => {
                let i = rng.below(a.len());
                let copy = a[i].clone();
                a.insert(i, copy);
            }
            Value::Object(o) if !o.is_empty() => {
                let k = o.keys().nth(rng.below(o.len())).cloned().unwrap_or_default();
                let v = o.remove(&k).unwrap_or(Value::Null);
                o.insert(format!("{k}_"), v);
            }
            _ => {}
        },
        4 => {
            if let Value::Number(x) = node {
                let f = x.as_f64().unwrap_or(0.0);
                let g = match rng.below(4) {
                    0 => -f,
                    1 => f * 2.0,
                    2 => f + f64::EPSILON * f.abs().max(1.0),
                    _ => f.trunc() + 0.5,
                };
                *node = serde_json::Number::from_f64(g).map_or(Value::Null, Value::Number);
            }
        }
        5 => {
            if let Value::Array(a) = node {
                let n = rng.below(a.len() + 1);
                a.truncate(n);
            }
        }
        6 => {
            if let Value::String(s) = node {
                s.push(char::from(b"a0-/.\\"[rng.below(6)]));
            }
        }
        _ => {
            if let Value::Number(x) = node {
                if let Some(i) = x.as_u64() {
                    *node = Value::from(i.wrapping_add(1 + rng.below(3) as u64));
                }
            }
        }
    }
}

/// A structural mutant of JSON text (byte mutations when it is not JSON).
pub fn json_text(input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
    if rng.one_in(3) {
        return bytes(input, other, rng);
    }
    match serde_json::from_slice::<Value>(input) {
        Ok(mut v) => {
            json_tree(&mut v, rng);
            serde_json::to_vec(&v).unwrap_or_default()
        }
        Err(_) => bytes(input, other, rng),
    }
}
