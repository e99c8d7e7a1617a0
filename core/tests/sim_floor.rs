//! The general floor through the running simulation (the one the FMU, wasm and the Gym env
//! drive): a configured floor of segments, a signed scheduled step, the floor outputs, and
//! snapshots that carry them.

use biped_core::physics::terrain::{RoughFloor, Segment, StepDown};
use biped_core::sim::simulation::{SimConfig, Simulation, SimulationError};

fn bits(sim: &Simulation) -> [u64; 5] {
    let o = sim.observe();
    [o.time, o.q1, o.q2, o.q1d, o.q2d].map(f64::to_bits)
}

/// Runs `steps` heel strikes (at most 60 s) and says whether the walker still walks.
fn walks(sim: &mut Simulation, steps: u32) -> bool {
    let mut out = Vec::new();
    let mut t = 0.0;
    while sim.observe().steps < steps && !sim.observe().fallen && t < 60.0 {
        sim.advance_into(0.05, &mut out).unwrap();
        t += 0.05;
    }
    !sim.observe().fallen && sim.observe().steps >= steps
}

#[test]
fn step_downs_as_floor_segments_walk_the_same_bits_as_terrain_edges() {
    let edges = vec![StepDown { position: 0.6, height: 0.01 }, StepDown { position: 1.5, height: 0.008 }];
    let mut a = Simulation::new(SimConfig { terrain: edges.clone(), ..SimConfig::default() }).unwrap();
    let floor = edges.iter().map(|e| Segment { start: e.position, rise: -e.height, slope: 0.0 }).collect();
    let mut b = Simulation::new(SimConfig { floor, ..SimConfig::default() }).unwrap();
    a.advance(6.0).unwrap();
    b.advance(6.0).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert!(a.observe().floor_height < -0.017, "both step-downs are behind the walker");
    assert_eq!(a.observe().floor_height.to_bits(), b.observe().floor_height.to_bits());
}

#[test]
fn a_signed_step_down_is_the_step_down_bit_for_bit() {
    let mut a = Simulation::new(SimConfig::default()).unwrap();
    let mut b = Simulation::new(SimConfig::default()).unwrap();
    a.schedule_step_down(0.012).unwrap();
    b.schedule_floor_step(-0.012).unwrap();
    a.advance(4.0).unwrap();
    b.advance(4.0).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.observe().floor_height.to_bits(), b.observe().floor_height.to_bits());
}

#[test]
fn a_small_step_up_is_walked_and_a_large_one_is_not() {
    // Model notes §8: PD alone survives a step-up of about 6.3 mm (footholds), not 8 mm.
    let mut small = Simulation::new(SimConfig::default()).unwrap();
    small.schedule_floor_step(0.004).unwrap();
    assert!(walks(&mut small, 25), "4 mm up is walked");
    assert!((small.observe().floor_height - 0.004).abs() < 1e-12, "the walker stands 4 mm higher");
    let mut large = Simulation::new(SimConfig::default()).unwrap();
    large.schedule_floor_step(0.012).unwrap();
    assert!(!walks(&mut large, 25), "12 mm up is not walked");
}

#[test]
fn a_bad_floor_or_step_is_refused_with_its_field_and_changes_nothing() {
    let bad = vec![Segment { start: 1.0, rise: 0.0, slope: 0.0 }, Segment { start: 0.5, rise: 0.0, slope: 0.0 }];
    let e = Simulation::new(SimConfig { floor: bad, ..SimConfig::default() }).unwrap_err();
    assert!(matches!(e, SimulationError::Param(_)), "{e}");
    assert!(e.to_string().contains("segments[1].start"), "{e}");
    let nan = vec![Segment { start: 1.0, rise: f64::NAN, slope: 0.0 }];
    assert!(SimConfig { floor: nan, ..SimConfig::default() }.validate().unwrap_err().to_string().contains("rise"));
    let mut sim = Simulation::new(SimConfig::default()).unwrap();
    let before = sim.snapshot();
    for rise in [0.6, -0.6, f64::NAN, f64::INFINITY] {
        let e = sim.schedule_floor_step(rise).unwrap_err();
        assert_eq!(e.name, "floor_step");
    }
    assert_eq!(sim.snapshot(), before);
}

#[test]
fn a_rough_floor_walks_and_its_snapshot_continues_bit_for_bit() {
    let rough = RoughFloor::new(0.3, 20.0, 0.002, (0.2, 0.6), 0.0).generate(3).unwrap();
    let config = SimConfig { floor: rough.segments().to_vec(), ..SimConfig::default() };
    let mut sim = Simulation::new(config).unwrap();
    sim.advance(3.0).unwrap();
    let snapshot = sim.snapshot();
    let mut restored = Simulation::restore(&snapshot).unwrap();
    sim.advance(5.0).unwrap();
    restored.advance(5.0).unwrap();
    assert_eq!(bits(&sim), bits(&restored));
    assert!(!sim.observe().fallen, "±2 mm steps are walked by PD");
    let x = sim.observe().hip[0];
    let expected = sim.walker().state().terrain.height_at(x);
    assert_eq!(sim.observe().floor_height.to_bits(), expected.to_bits());
    assert!(sim.observe().floor_height != 0.0, "the floor under the hip is rough");
}

#[test]
fn a_sloped_segment_reports_its_slope_under_the_hip() {
    let floor = vec![Segment { start: -1.0, rise: 0.0, slope: 0.01 }];
    let sim = Simulation::new(SimConfig { floor, ..SimConfig::default() }).unwrap();
    assert_eq!(sim.observe().floor_slope, 0.01);
    assert!(sim.observe().floor_height < 0.0, "downhill beyond x = −1 m");
}
