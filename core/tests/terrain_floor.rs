//! The general floor: today's step-downs expressed exactly, lookups against a linear scan, the
//! generator's determinism, the profile format's round trip and its refusals.

use biped_core::physics::terrain::{FloorError, RoughFloor, Segment, StepDown, Terrain, Uniform};
use biped_core::util::draw::uniform01;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;

fn seg(start: f64, rise: f64, slope: f64) -> Segment {
    Segment { start, rise, slope }
}

/// The height by walking every segment from the start: the definition, O(n).
fn linear_height(segments: &[Segment], x: f64) -> f64 {
    let (mut y, mut at, mut tan) = (0.0, 0.0, 0.0);
    let mut level = true;
    for s in segments {
        if s.start >= x {
            break;
        }
        let end = if level { y } else { y - tan * (s.start - at) };
        y = end + s.rise;
        at = s.start;
        tan = libm::tan(s.slope);
        level = s.slope == 0.0;
    }
    if level {
        y
    } else {
        y - tan * (x - at)
    }
}

#[test]
fn step_downs_are_segments_with_a_negative_rise_bit_for_bit() {
    let edges = vec![
        StepDown { position: 0.7, height: 0.036 },
        StepDown { position: 1.3, height: 0.012 },
        StepDown { position: 2.9, height: 0.0271 },
    ];
    let old = Terrain::new(edges.clone()).unwrap();
    let new = Terrain::from_segments(edges.iter().map(|e| seg(e.position, -e.height, 0.0)).collect()).unwrap();
    assert_eq!(old, new);
    for x in [-1.0, 0.0, 0.7, 0.70001, 1.0, 1.3, 2.0, 2.9, 3.0, 1e6] {
        // The old definition: subtract each edge's height once past it.
        let reference = edges.iter().filter(|e| e.position < x).fold(0.0, |h, e| h - e.height);
        assert_eq!(new.height_at(x).to_bits(), reference.to_bits(), "x = {x}");
    }
    assert_eq!(new.edges(), edges);
}

#[test]
fn binary_search_lookups_equal_a_linear_scan_on_random_floors() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(77);
    for case in 0..50u64 {
        let spec = RoughFloor::new(-1.0, 30.0, 0.02, (0.05, 0.6), if case % 2 == 0 { 0.0 } else { 0.1 });
        let floor = spec.generate(case).unwrap();
        for _ in 0..400 {
            let x = -2.0 + 34.0 * uniform01(&mut rng);
            let expected = linear_height(floor.segments(), x);
            let got = floor.height_at(x);
            assert!((got - expected).abs() <= 1e-12, "case {case}, x = {x}: {got} vs {expected}");
            let index = floor.segment_at(x);
            let scan = floor.segments().iter().rposition(|s| s.start < x);
            assert_eq!(index, scan, "case {case}, x = {x}");
        }
        // At every start exactly the point still belongs to the segment before.
        for (i, s) in floor.segments().iter().enumerate() {
            assert_eq!(floor.segment_at(s.start), i.checked_sub(1));
        }
    }
}

#[test]
fn the_generator_is_deterministic_and_draws_within_its_distributions() {
    let spec = RoughFloor::new(0.3, 50.0, 0.01, (0.2, 0.6), 0.05);
    let a = spec.generate(2024).unwrap();
    let b = spec.generate(2024).unwrap();
    let bits = |t: &Terrain| {
        t.segments().iter().flat_map(|s| [s.start, s.rise, s.slope]).map(f64::to_bits).collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b), "same seed, same floor");
    assert_ne!(bits(&a), bits(&spec.generate(2025).unwrap()), "another seed, another floor");
    assert_eq!(a.segments()[0].start, 0.3);
    for w in a.segments().windows(2) {
        let len = w[1].start - w[0].start;
        assert!((0.2 - 1e-12..=0.6 + 1e-12).contains(&len), "{len}");
    }
    for s in a.segments() {
        assert!(s.rise.abs() <= 0.01 && s.slope.abs() <= 0.05, "{s:?}");
    }
    // A fixed value of the first draws, so a change of draw order is seen on every target.
    let first = a.segments()[0];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2024);
    let (_len, u_rise) = (uniform01(&mut rng), uniform01(&mut rng));
    assert_eq!(first.rise.to_bits(), (-0.01 + 0.02 * u_rise).to_bits());
}

#[test]
fn a_profile_round_trips_exactly_through_its_versioned_json() {
    let floor = RoughFloor::new(-0.5, 20.0, 0.015, (0.1, 0.4), 0.2).generate(9).unwrap();
    let text = floor.to_json().unwrap();
    assert!(text.starts_with(r#"{"format":"biped-rl/floor","version":1,"segments":[{"start":"#), "{}", &text[..80]);
    let back = Terrain::from_json(&text).unwrap();
    assert_eq!(back, floor);
    // The serde form (inside a simulation snapshot) is the same document.
    let value = serde_json::to_value(&floor).unwrap();
    assert_eq!(serde_json::from_value::<Terrain>(value).unwrap(), floor);
    assert_eq!(Terrain::from_json(&Terrain::flat().to_json().unwrap()).unwrap(), Terrain::flat());
}

fn refusal(text: &str) -> String {
    Terrain::from_json(text).unwrap_err().to_string()
}

fn profile(segments: &str) -> String {
    format!(r#"{{"format":"biped-rl/floor","version":1,"segments":[{segments}]}}"#)
}

#[test]
fn bad_profiles_are_refused_naming_the_field() {
    let e = refusal(&profile(r#"{"start":1,"rise":0,"slope":0},{"start":0.5,"rise":0,"slope":0}"#));
    assert!(e.contains("segments[1].start") && e.contains("sorted"), "{e}");
    let e = refusal(&profile(r#"{"start":1,"rise":0,"slope":0},{"start":1,"rise":0.01,"slope":0}"#));
    assert!(e.contains("segments[1].start") && e.contains("overlaps"), "{e}");
    let e = refusal(&profile(r#"{"start":1,"rise":0.01,"slope":0.6}"#));
    assert!(e.contains("segments[0].slope") && e.contains("(−0.5, 0.5) rad"), "{e}");
    let e = refusal(&profile(r#"{"start":1,"rise":0.7,"slope":0}"#));
    assert!(e.contains("segments[0].rise"), "{e}");
    let e = refusal(&profile(r#"{"start":1,"rise":"up","slope":0}"#));
    assert!(e.contains("segments[0].rise"), "{e}");
    let e = refusal(&profile(r#"{"start":1,"rise":0}"#));
    assert!(e.contains("slope"), "{e}");
    let e = refusal(&profile(r#"{"start":1,"rise":0,"slope":0,"height":2}"#));
    assert!(e.contains("height") && e.contains("segments[0]"), "{e}");
    // JSON has no NaN: a NaN is refused as it is written (not a number) or, built in code, named.
    let e = refusal(&profile(r#"{"start":NaN,"rise":0,"slope":0}"#));
    assert!(e.contains("floor profile") || e.contains("JSON"), "{e}");
    let e = Terrain::from_segments(vec![seg(0.0, 0.0, 0.0), seg(f64::NAN, 0.0, 0.0)]).unwrap_err().to_string();
    assert!(e.contains("segments[1].start") && e.contains("NaN"), "{e}");
    let e = Terrain::from_segments(vec![seg(0.0, f64::NAN, 0.0)]).unwrap_err().to_string();
    assert!(e.contains("segments[0].rise"), "{e}");
    let e = refusal(r#"{"format":"biped-rl/q-table","version":1,"segments":[]}"#);
    assert!(e.contains("wrong format tag"), "{e}");
    let e = refusal(r#"{"format":"biped-rl/floor","version":2,"segments":[]}"#);
    assert!(e.contains("unsupported biped-rl/floor version 2"), "{e}");
}

#[test]
fn a_million_segment_profile_is_refused_quickly_with_the_limit() {
    let one = r#"{"start":0,"rise":0,"slope":0},"#;
    let mut body = String::with_capacity(one.len() * 1_000_000);
    for i in 0..1_000_000 {
        body.push_str(&format!(r#"{{"start":{i},"rise":0,"slope":0}},"#));
    }
    body.pop();
    let text = profile(&body);
    let t0 = Instant::now();
    let e = Terrain::from_json(&text).unwrap_err();
    let took = t0.elapsed().as_secs_f64();
    assert!(matches!(e, FloorError::TooLarge { .. }), "{e}");
    assert!(took < 0.1, "refusing took {took} s");
    // Under the byte limit but over the count: the counting reader stops at the first extra.
    let short: String = (0..100_001).map(|i| format!(r#"{{"start":{i},"rise":0,"slope":0}},"#)).collect();
    let text = profile(short.trim_end_matches(','));
    let t0 = Instant::now();
    let e = Terrain::from_json(&text).unwrap_err().to_string();
    assert!(e.contains("more than 100000 segments"), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 2.0);
    // The limit itself is accepted.
    let ok: Vec<Segment> = (0..100_000).map(|i| seg(f64::from(i), 0.0, 0.0)).collect();
    assert_eq!(Terrain::from_segments(ok).unwrap().segments().len(), 100_000);
    let too_many: Vec<Segment> = (0..100_001).map(|i| seg(f64::from(i), 0.0, 0.0)).collect();
    assert!(matches!(Terrain::from_segments(too_many), Err(FloorError::TooManySegments { limit: 100_000 })));
}

#[test]
fn bad_distributions_are_refused_by_name() {
    let good = RoughFloor::new(0.0, 10.0, 0.01, (0.2, 0.6), 0.0);
    let e = RoughFloor { rise: Uniform { low: 0.0, high: 0.9 }, ..good }.generate(1).unwrap_err().to_string();
    assert!(e.contains("rise.high"), "{e}");
    let e = RoughFloor { segment_length: Uniform { low: 0.0, high: 0.1 }, ..good }.generate(1).unwrap_err().to_string();
    assert!(e.contains("segment_length.low"), "{e}");
    let e = RoughFloor { slope: Uniform { low: 0.2, high: 0.1 }, ..good }.generate(1).unwrap_err().to_string();
    assert!(e.contains("slope.high"), "{e}");
    let e = RoughFloor { length: 1e9, ..good }.generate(1).unwrap_err();
    assert!(matches!(e, FloorError::TooManySegments { .. }), "{e}");
    let spec: RoughFloor = serde_json::from_str(
        r#"{"start":0,"length":5,"segment_length":{"low":0.2,"high":0.6},"rise":{"low":-0.01,"high":0.01},"slope":{"low":0,"high":0}}"#,
    )
    .unwrap();
    assert_eq!(spec, RoughFloor { length: 5.0, ..good });
}
