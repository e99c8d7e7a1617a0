//! Portable random draws from the project's one generator (Xoshiro256++): the same bits on every
//! target, so exploration, tie-breaks and trial heights are bit-identical natively and in wasm.

use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Uniform `f64` in `[0, 1)` from the top 53 bits of one `next_u64` (exact on every target).
pub fn uniform01(rng: &mut Xoshiro256PlusPlus) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    (rng.next_u64() >> 11) as f64 * SCALE
}

/// Uniform index in `0..k` (k ≥ 1) as the high word of `next_u64 · k` (bias < k·2⁻⁶⁴).
pub fn uniform_index(rng: &mut Xoshiro256PlusPlus, k: usize) -> usize {
    ((u128::from(rng.next_u64()) * k as u128) >> 64) as usize
}

/// One of `values` drawn uniformly; no draw for one value, 0 for none.
pub fn pick(values: &[f64], rng: &mut Xoshiro256PlusPlus) -> f64 {
    match values.len() {
        0 => 0.0,
        1 => values[0],
        n => values[uniform_index(rng, n)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn uniform01_is_in_range_and_uses_top_bits() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        let mut copy = rng.clone();
        for _ in 0..1000 {
            let u = uniform01(&mut rng);
            let bits = copy.next_u64();
            assert!((0.0..1.0).contains(&u));
            assert_eq!(u, (bits >> 11) as f64 / 9_007_199_254_740_992.0);
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        for _ in 0..1000 {
            assert!(uniform_index(&mut rng, 3) < 3);
        }
    }

    #[test]
    fn pick_draws_only_when_there_is_a_choice() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let before = rng.clone();
        assert_eq!((pick(&[], &mut rng), pick(&[0.02], &mut rng)), (0.0, 0.02));
        assert_eq!(rng, before);
        let h = pick(&[0.01, 0.02, 0.03], &mut rng);
        assert!([0.01, 0.02, 0.03].contains(&h) && rng != before);
    }
}
