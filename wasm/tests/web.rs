//! The biped-wasm suite: runs under Node (`wasm-bindgen-test-runner` default) and, unchanged, in
//! headless Chromium (`WASM_BINDGEN_USE_BROWSER=1`, see `tests/web/run.sh`).
#![cfg(target_arch = "wasm32")]

use biped_core::control::linear_sarsa::LinearWeights;
use biped_core::control::sarsa::QTable;
use biped_core::physics::terrain::{RoughFloor, Segment};
use biped_core::sim::golden::GOLDEN_DIGEST;
use biped_core::study::experiments::feedback_rule_policy;
use biped_core::SimConfig;
use biped_wasm::shapes::JsEvent;
use biped_wasm::{golden_digest, rough_floor, DrawIndex, Simulation};
use js_sys::{Array, Float64Array, Reflect, Uint8Array, JSON};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

fn js(json: &str) -> JsValue {
    JSON::parse(json).expect("test JSON is valid")
}

fn get(v: &JsValue, key: &str) -> JsValue {
    Reflect::get(v, &key.into()).expect("property read")
}

fn num(v: &JsValue, key: &str) -> f64 {
    get(v, key).as_f64().unwrap_or_else(|| panic!("`{key}` is a number"))
}

fn text(v: &JsValue, key: &str) -> String {
    get(v, key).as_string().unwrap_or_else(|| panic!("`{key}` is a string"))
}

/// The error of a failed construction: a JS `Error` with a message and (maybe) `field`.
fn construction_error(config: &str) -> (String, Option<String>) {
    let e = match Simulation::new(Some(js(config))) {
        Ok(_) => panic!("config {config} must be rejected"),
        Err(e) => e,
    };
    assert!(JsValue::from(e.clone()).is_instance_of::<js_sys::Error>());
    (String::from(e.message()), get(&e, "field").as_string())
}

fn draw(sim: &Simulation) -> Vec<f64> {
    let out = Float64Array::new_with_length(Simulation::draw_state_length() as u32);
    out.fill(f64::NAN, 0, out.length());
    assert_eq!(sim.draw_state(&out).expect("draw state"), out.length() as usize);
    out.to_vec()
}

fn s(text: &str) -> JsValue {
    JsValue::from_str(text)
}

fn bytes(b: &[u8]) -> JsValue {
    Uint8Array::from(b).into()
}

fn events(sim: &mut Simulation, seconds: f64) -> Vec<JsValue> {
    let mut all = Vec::new();
    let frames = (seconds * 60.0).round() as u32;
    for _ in 0..frames {
        let evs: Array = sim.advance(1.0 / 60.0).expect("advance");
        all.extend(evs.iter());
    }
    all
}

fn of_type(evs: &[JsValue], ty: &str) -> Vec<JsValue> {
    evs.iter().filter(|e| text(e, "type") == ty).cloned().collect()
}

#[wasm_bindgen_test]
fn default_simulation_walks_its_limit_cycle() {
    let mut sim = Simulation::new(None).expect("defaults are valid");
    let nominal = sim.nominal().unwrap();
    assert!((num(&nominal, "omegaSt") - 1.2849).abs() < 1e-3, "ω*_st of the paper preset");
    assert_eq!(sim.mode(), "pd");
    let evs = events(&mut sim, 3.0);
    let strikes = of_type(&evs, "heelStrike");
    assert!((6..=8).contains(&strikes.len()), "{} heel strikes in 3 s (period 0.417 s)", strikes.len());
    for s in &strikes {
        assert!(num(s, "omegaDv").abs() < 1e-3 && num(s, "phiAct") == 0.0);
        assert!((num(s, "stepLength") - 0.161).abs() < 0.01);
    }
    assert!(of_type(&evs, "fall").is_empty());
    let d = draw(&sim);
    assert!(d.iter().all(|v| v.is_finite()));
    assert!((d[DrawIndex::Time as usize] - 3.0).abs() < 1e-9);
    assert!(d[DrawIndex::HipX as usize] > 1.0, "walked forward 0.386 m/s × 3 s");
    assert!((d[DrawIndex::HipY as usize] - 0.39).abs() < 0.02, "hip about L above the floor");
    assert_eq!(d[DrawIndex::Fallen as usize], 0.0);
    assert_eq!(d[DrawIndex::FootRadius as usize], 0.1);
    assert!(sim.energy() > 10.0 && sim.energy() < 30.0, "energy {} J", sim.energy());
    // The stance sole touches the floor.
    assert!((d[DrawIndex::StanceSoleY as usize] - d[DrawIndex::FloorY as usize]).abs() < 1e-9);
}

#[wasm_bindgen_test]
fn partial_config_takes_defaults_for_missing_fields() {
    let sim = Simulation::new(Some(js(r#"{"pd":{"kp":3.5},"seed":7,"mode":"learned"}"#))).expect("valid");
    let c = sim.config().unwrap();
    assert_eq!(num(&get(&c, "pd"), "kp"), 3.5);
    assert_eq!(num(&get(&c, "pd"), "kd"), 0.3);
    assert_eq!(num(&get(&c, "walker"), "leg_length"), 0.4);
    assert_eq!(num(&c, "seed"), 7.0);
    assert_eq!(sim.mode(), "learned");
    let d = Simulation::default_config().unwrap();
    assert_eq!(num(&get(&d, "pd"), "kp"), 3.0);
    assert_eq!(text(&d, "mode"), "pd");
}

#[wasm_bindgen_test]
fn bad_configs_throw_errors_naming_the_field() {
    let cases: &[(&str, &str)] = &[
        (r#"{"bogus":1}"#, "bogus"),
        (r#"{"pd":{"kq":1}}"#, "kq"),
        (r#"{"pd":{"kp":-1}}"#, "kp"),
        (r#"{"pd":{"kp":"3"}}"#, "pd.kp"),
        (r#"{"walker":{"leg_length":0}}"#, "leg_length"),
        (r#"{"walker":{"foot_radius":0.5}}"#, "foot_radius"),
        (r#"{"options":{"rtol":1}}"#, "rtol"),
        (r#"{"learning":{"sarsa":{"alpha":2}}}"#, "alpha"),
        (r#"{"learning":{"n_actions":2.5}}"#, "learning.n_actions"),
        (r#"{"trial":{"max_steps":0}}"#, "max_steps"),
        (r#"{"terrain":[{"position":1}]}"#, "height"),
        (r#"{"terrain":[{"position":1,"height":-0.01}]}"#, "step_down.height"),
        (r#"{"mode":"fly"}"#, "mode"),
        (r#"{"seed":-1}"#, "seed"),
        (r#"{"seed":1.5}"#, "seed"),
        (r#"{"trial_drops":[0.9]}"#, "trial_drops"),
        (r#"{"restart_after_fall":"yes"}"#, "restart_after_fall"),
        ("5", "config"),
        ("[1,2]", "config"),
    ];
    for (config, field) in cases {
        let (message, f) = construction_error(config);
        assert!(message.contains(field), "error for {config} must name `{field}`: {message}");
        assert!(f.is_some(), "error for {config} carries error.field: {message}");
    }
    // Exact paths for type and shape errors.
    for (config, field) in [
        (r#"{"pd":{"kp":"3"}}"#, "pd.kp"),
        (r#"{"pd":{"kq":1}}"#, "pd.kq"),
        (r#"{"terrain":[{"position":1,"height":0.01},{"position":1}]}"#, "terrain[1]"),
        (r#"{"learning":{"sarsa":{"traces":"sticky"}}}"#, "learning.sarsa.traces"),
        (r#"{"trial_drops":[0.01,"x"]}"#, "trial_drops[1]"),
    ] {
        let (message, f) = construction_error(config);
        assert_eq!(f.as_deref(), Some(field), "{config}: {message}");
        assert!(message.starts_with(&format!("config.{field}: ")), "{config}: {message}");
    }
    // NaN and infinities come from JS objects (JSON cannot carry them).
    let cfg = js(r#"{"pd":{}}"#);
    Reflect::set(&get(&cfg, "pd"), &"kd".into(), &f64::NAN.into()).unwrap();
    let e = Simulation::new(Some(cfg)).err().expect("NaN kd is rejected");
    assert!(String::from(e.message()).contains("pd.kd"), "{}", String::from(e.message()));
    assert_eq!(get(&e, "field").as_string().as_deref(), Some("pd.kd"));
    // `undefined` counts as missing.
    let cfg = js(r#"{"pd":{}}"#);
    Reflect::set(&get(&cfg, "pd"), &"kd".into(), &JsValue::UNDEFINED).unwrap();
    assert!(Simulation::new(Some(cfg)).is_ok());
}

#[wasm_bindgen_test]
fn bad_arguments_throw_instead_of_panicking() {
    let mut sim = Simulation::new(None).unwrap();
    for dt in [f64::NAN, -1.0, f64::INFINITY, 1e9] {
        let e = sim.advance(dt).expect_err("bad dt is rejected");
        assert_eq!(get(&e, "field").as_string().as_deref(), Some("dt"));
    }
    assert!(sim.draw_state(&Float64Array::new_with_length(3)).is_err());
    assert!(sim.draw_state(&Array::new_with_length(40)).is_err(), "a plain array is not a Float64Array");
    assert!(sim.draw_state(&JsValue::NULL).is_err());
    assert!(sim.set_mode(&JsValue::from_f64(5.0)).is_err());
    assert!(sim.load_policy(&JsValue::NULL).is_err());
    assert!(Simulation::restore(&JsValue::from_str("abc")).is_err());
    for n in [-1.0, 1.5, f64::NAN, 1e12] {
        assert!(sim.train_trials(n).is_err(), "trainTrials({n})");
    }
    assert!(sim.set_mode(&s("fly")).is_err());
    assert!(sim.schedule_step_down(-0.01).is_err());
    assert!(sim.schedule_step_down(f64::NAN).is_err());
    assert!(sim.set_epsilon(2.0).is_err());
    assert!(sim.set_external_offset(10.0).is_err());
    assert!(sim.load_policy(&s("not json")).is_err());
    assert!(sim
        .load_policy(&s(r#"{"format":"biped-rl/q-table","version":1,"n_states":2,"n_actions":2,"values":[0,0,0,0]}"#))
        .is_err());
    assert!(Simulation::restore(&bytes(b"garbage")).is_err());
    assert!(Simulation::restore(&bytes(&[])).is_err());
    let snap = sim.snapshot().unwrap();
    assert!(Simulation::restore(&bytes(&snap[..snap.len() / 2])).is_err(), "truncated snapshot");
    assert!(sim.reconfigure(js(r#"{"pd":{"bogus":1}}"#), None).is_err());
    assert!(sim.reconfigure(js("3"), None).is_err());
    // The simulation still works after all of that.
    assert!(sim.advance(0.5).is_ok());
}

#[wasm_bindgen_test]
fn step_down_of_36_mm_fells_pd_and_the_feedback_policy_recovers() {
    // PD alone.
    let mut sim = Simulation::new(None).unwrap();
    events(&mut sim, 1.0);
    sim.schedule_step_down(0.036).unwrap();
    assert_eq!(draw(&sim)[DrawIndex::PendingDrop as usize], 0.036);
    let evs = events(&mut sim, 3.0);
    let landing = of_type(&evs, "heelStrike").into_iter().find(|s| num(s, "drop") > 0.03).expect("lands lower");
    assert!((num(&landing, "drop") - 0.036).abs() < 1e-12);
    let falls = of_type(&evs, "fall");
    assert_eq!(falls.len(), 1, "PD alone falls after a 36 mm step-down");
    assert!(num(&falls[0], "time") > num(&landing, "time"));
    assert_eq!(draw(&sim)[DrawIndex::Fallen as usize], 1.0);
    let segments = Float64Array::new_with_length(9);
    assert_eq!(sim.floor_segment_count(), 1);
    assert_eq!(sim.floor_segments(&segments).unwrap(), 1);
    assert!((segments.get_index(1) + 0.036).abs() < 1e-12, "floor beyond the edge is 36 mm lower");
    assert_eq!(segments.get_index(2), 0.0, "level");
    assert_eq!(sim.floor_segments(&Float64Array::new_with_length(2)).unwrap(), 0, "no room: nothing written");

    // PD plus the hand-checkable monotone policy of the model notes, greedy.
    let mut sim = Simulation::new(Some(js(r#"{"mode":"learned"}"#))).unwrap();
    sim.load_policy(&s(&feedback_rule_policy(&SimConfig::default(), 1.25).to_json().unwrap())).unwrap();
    events(&mut sim, 1.0);
    sim.schedule_step_down(0.036).unwrap();
    let evs = events(&mut sim, 4.0);
    assert!(of_type(&evs, "fall").is_empty(), "the policy recovers from 36 mm");
    let pulses: Vec<f64> = of_type(&evs, "heelStrike").iter().map(|s| num(s, "phiAct")).filter(|p| *p > 0.0).collect();
    assert!(!pulses.is_empty(), "it recovered with a set-point pulse");
    let last = of_type(&evs, "heelStrike").pop().unwrap();
    assert!(num(&last, "omegaDv").abs() < 0.1, "back on the limit cycle");
}

#[wasm_bindgen_test]
fn a_rough_floor_is_the_cores_and_the_walker_walks_it_with_signed_steps() {
    let (h, s) = (0.002, 0.005);
    let segments = rough_floor(0.5, 30.0, h, 0.2, 0.6, s, 3.0).expect("a valid rough floor");
    let got: Vec<Segment> = serde_wasm_bindgen::from_value(segments.clone()).unwrap();
    let core = RoughFloor::new(0.5, 30.0, h, (0.2, 0.6), s).generate(3).unwrap();
    assert_eq!(got, core.segments(), "the core's floor for the seed");
    assert!(got.len() >= 50 && got.iter().all(|g| g.rise.abs() <= h && g.slope.abs() <= s));
    assert!(got.iter().any(|g| g.rise > 0.0) && got.iter().any(|g| g.rise < 0.0));
    let config = js("{}");
    Reflect::set(&config, &"floor".into(), &segments).unwrap();
    let mut sim = Simulation::new(Some(config)).expect("a floor of segments is a valid configuration");
    assert_eq!(sim.floor_segment_count(), got.len());
    let out = Float64Array::new_with_length(3 * got.len() as u32);
    assert_eq!(sim.floor_segments(&out).unwrap(), got.len());
    for (i, g) in got.iter().enumerate() {
        let i = 3 * i as u32;
        assert_eq!((out.get_index(i), out.get_index(i + 2)), (g.start, g.slope));
        assert_eq!(out.get_index(i + 1), core.line(i as usize / 3).y, "the height beyond the step");
    }
    // The walker meets steps of both signs (and slopes) on it; it is drawn where the core puts it.
    let evs = events(&mut sim, 6.0);
    let drops: Vec<f64> = of_type(&evs, "heelStrike").iter().map(|e| num(e, "drop")).collect();
    assert!(drops.iter().any(|d| *d > 0.0) && drops.iter().any(|d| *d < 0.0), "{drops:?}");
    let d = draw(&sim);
    assert!(d.iter().all(|v| v.is_finite()));
    let r = d[DrawIndex::FootRadius as usize];
    let arc = (
        d[DrawIndex::StanceArcX as usize] - d[DrawIndex::StanceSoleX as usize],
        d[DrawIndex::StanceArcY as usize] - d[DrawIndex::StanceSoleY as usize],
    );
    assert!(((arc.0 * arc.0 + arc.1 * arc.1).sqrt() - r).abs() < 1e-12, "the arc centre a foot radius from the sole");
    assert!((libm::atan2(arc.0, arc.1) - d[DrawIndex::StanceSlope as usize]).abs() < 1e-9, "along the stance normal");
    // Bad distributions and seeds are refused by name.
    for (h, seed, field) in [(0.9, 1.0, "rise.low"), (0.002, -1.0, "seed"), (0.002, 0.5, "seed")] {
        let e = rough_floor(0.5, 30.0, h, 0.2, 0.6, 0.0, seed).expect_err("refused");
        assert_eq!(get(&e, "field").as_string().as_deref(), Some(field), "{}", String::from(e.message()));
    }
    // A signed step under the next landing foot: up.
    let mut level = Simulation::new(None).unwrap();
    events(&mut level, 1.0);
    level.schedule_floor_step(0.004).unwrap();
    let up = of_type(&events(&mut level, 1.0), "heelStrike").into_iter().find(|e| num(e, "drop") != 0.0).unwrap();
    assert!((num(&up, "drop") + 0.004).abs() < 1e-12, "landed 4 mm higher");
    assert!(level.schedule_floor_step(0.6).is_err() && level.schedule_floor_step(f64::NAN).is_err());
}

#[wasm_bindgen_test]
fn a_short_learning_run_raises_p() {
    let mut sim = Simulation::new(Some(js(r#"{"trial_drops":[0.036],"seed":3}"#))).unwrap();
    let first = sim.train_trials(15.0).unwrap();
    assert_eq!(Array::from(&first).length(), 15);
    sim.set_epsilon(0.0).unwrap();
    sim.train_trials(5.0).unwrap();
    let p = sim.p_curve();
    assert_eq!(p.len(), 20);
    assert_eq!(sim.trial_count(), 20);
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    assert!(mean(&p[15..]) > mean(&p[..5]) + 5.0, "P rises: {p:?}");
    assert_eq!(sim.greedy_policy().len(), 40);
    assert_eq!(sim.state_centres().len(), 40);
    let t0 = get(&sim.trials().unwrap(), "0");
    assert_eq!(num(&t0, "drop"), 0.036);
    assert!(get(&t0, "failure").as_string().is_some(), "the first trial falls");
    // The policy moves to another simulation.
    let mut other = Simulation::new(Some(js(r#"{"mode":"learned"}"#))).unwrap();
    other.load_policy(&s(&sim.policy().unwrap())).unwrap();
    assert_eq!(other.greedy_policy(), sim.greedy_policy());
    // The page's policy JSON is the core's format: serde_json (the CLI, the FMU) reads every value
    // back bit for bit, and the page reads the core's JSON.
    let text = sim.policy().unwrap();
    let native = QTable::from_json(&text).expect("the core reads the page's policy");
    let mut again = Simulation::new(Some(js(r#"{"mode":"learned"}"#))).unwrap();
    again.load_policy(&s(&native.to_json().unwrap())).unwrap();
    assert_eq!(again.policy().unwrap(), text, "the same text after a round trip through serde_json");
    let back = QTable::from_json(&again.policy().unwrap()).unwrap();
    let bits = |q: &QTable| q.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&back), bits(&native));
}

/// The configuration of a linear (function-approximation) agent, with `extra` fields.
fn linear(extra: &str) -> JsValue {
    js(&format!(r#"{{"learning":{{"agent_kind":"linear"}}{extra}}}"#))
}

fn message(e: js_sys::Error) -> String {
    String::from(e.message())
}

#[wasm_bindgen_test]
fn the_linear_agent_trains_and_its_weights_travel_as_the_q_table_does() {
    let mut sim = Simulation::new(Some(linear(r#","trial_drops":[0.036],"seed":2"#))).unwrap();
    assert_eq!(text(&get(&sim.config().unwrap(), "learning"), "agent_kind"), "linear");
    let trials = sim.train_trials(6.0).unwrap();
    assert_eq!(Array::from(&trials).length(), 6);
    let weights = sim.policy().unwrap();
    assert!(weights.starts_with(r#"{"format":"biped-rl/linear-weights","version":1,"#), "{}", &weights[..60]);
    // The core (the CLI, the FMU) reads the page's weights; the page reads the core's JSON, and
    // every value survives both ways bit for bit.
    let native = LinearWeights::from_json(&weights).expect("the core reads the page's weights");
    assert!(native.values().iter().filter(|w| **w != 0.0).count() > 10, "something was learned");
    let mut other = Simulation::new(Some(linear(r#","mode":"learned""#))).unwrap();
    other.load_policy(&s(&native.to_json().unwrap())).unwrap();
    assert_eq!(other.policy().unwrap(), weights);
    let back = LinearWeights::from_json(&other.policy().unwrap()).unwrap();
    let bits = |w: &LinearWeights| w.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&back), bits(&native));
    assert_eq!(other.greedy_policy(), sim.greedy_policy());
    assert_eq!(sim.greedy_policy().len(), sim.state_centres().len());
    // Each agent kind takes only its own policy, and says which it wanted.
    let mut table = Simulation::new(None).unwrap();
    let e = message(table.load_policy(&s(&weights)).unwrap_err());
    assert!(e.contains("\"biped-rl/q-table\"") && e.contains("linear-weights"), "{e}");
    let e = message(other.load_policy(&s(&table.policy().unwrap())).unwrap_err());
    assert!(e.contains("\"biped-rl/linear-weights\""), "{e}");
    assert_eq!(other.policy().unwrap(), weights, "a refused policy changes nothing");
    // Weights of another coder do not fit.
    let mut coarse =
        Simulation::new(Some(js(r#"{"learning":{"agent_kind":"linear","linear":{"tilings":4}}}"#))).unwrap();
    let e = message(coarse.load_policy(&s(&weights)).unwrap_err());
    assert!(e.contains("coder"), "{e}");
    // `reconfigure` keeps the weights while they fit, and starts afresh when they cannot.
    sim.reconfigure(js(r#"{"pd":{"kp":3.2}}"#), None).unwrap();
    assert_eq!(sim.policy().unwrap(), weights);
    sim.reconfigure(js(r#"{"learning":{"agent_kind":"table"}}"#), None).unwrap();
    assert!(sim.policy().unwrap().starts_with(r#"{"format":"biped-rl/q-table""#));
    sim.reconfigure(js(r#"{"learning":{"agent_kind":"linear"}}"#), None).unwrap();
    assert!(LinearWeights::from_json(&sim.policy().unwrap()).unwrap().values().iter().all(|w| *w == 0.0));
}

#[wasm_bindgen_test]
fn snapshot_restore_continues_bit_identically() {
    // An online learner of either agent kind, mid-walk with a drop scheduled.
    for kind in ["table", "linear"] {
        let config = format!(
            r#"{{"mode":"learning","trial_drops":[0.02],"restart_after_fall":true,"learning":{{"agent_kind":"{kind}"}}}}"#
        );
        let mut a = Simulation::new(Some(js(&config))).unwrap();
        a.train_trials(3.0).unwrap();
        events(&mut a, 1.3);
        a.schedule_step_down(0.03).unwrap();
        let mut b = Simulation::restore(&bytes(&a.snapshot().unwrap())).expect("own snapshot restores");
        let (ea, eb) = (events(&mut a, 2.0), events(&mut b, 2.0));
        let json =
            |v: &[JsValue]| v.iter().map(|e| JSON::stringify(e).unwrap().as_string().unwrap()).collect::<Vec<_>>();
        assert_eq!(json(&ea), json(&eb), "{kind}");
        let bits = |d: Vec<f64>| d.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(draw(&a)), bits(draw(&b)), "{kind}");
        assert_eq!(a.policy().unwrap(), b.policy().unwrap(), "{kind}");
        assert_eq!(a.p_curve(), b.p_curve(), "{kind}");
        assert_eq!(a.snapshot().unwrap(), b.snapshot().unwrap(), "{kind}");
    }
    let mut a = Simulation::new(Some(js(r#"{"mode":"learning","trial_drops":[0.02]}"#))).unwrap();
    events(&mut a, 0.5);
    let b = Simulation::restore(&bytes(&a.snapshot().unwrap())).unwrap();
    // The bytes are the core's snapshot: the same again after a restore, and foreign bytes are
    // named as such.
    assert_eq!(b.snapshot().unwrap(), Simulation::restore(&bytes(&b.snapshot().unwrap())).unwrap().snapshot().unwrap());
    let foreign = restore_error(b"\x10biped-rl/q-table\x02");
    assert!(foreign.contains("wrong format tag \"biped-rl/q-table\""), "{foreign}");
    let mut longer = a.snapshot().unwrap();
    longer.push(0);
    assert!(restore_error(&longer).contains("1 bytes after its end"));
}

fn restore_error(b: &[u8]) -> String {
    match Simulation::restore(&bytes(b)) {
        Ok(_) => panic!("restored foreign bytes"),
        Err(e) => String::from(e.message()),
    }
}

#[wasm_bindgen_test]
fn reconfigure_merges_and_keeps_the_policy() {
    let mut sim = Simulation::new(Some(js(r#"{"trial_drops":[0.036]}"#))).unwrap();
    sim.train_trials(3.0).unwrap();
    let policy = sim.policy().unwrap();
    sim.reconfigure(js(r#"{"pd":{"kp":3.2},"terrain":[{"position":1.0,"height":0.01}]}"#), None).unwrap();
    let c = sim.config().unwrap();
    assert_eq!(num(&get(&c, "pd"), "kp"), 3.2);
    assert_eq!(num(&get(&c, "pd"), "phi_d"), 0.5, "untouched fields are kept");
    assert_eq!(Array::from(&get(&c, "trial_drops")).length(), 1, "untouched fields are kept");
    assert_eq!(sim.policy().unwrap(), policy);
    assert_eq!(sim.time(), 0.0);
    assert_eq!(sim.floor_segment_count(), 1);
    sim.reset(Some(false)).unwrap();
    assert_ne!(sim.policy().unwrap(), policy);
    sim.set_mode(&s("learning")).unwrap();
    assert_eq!(sim.mode(), "learning");
}

#[wasm_bindgen_test]
fn events_are_plain_objects_with_the_declared_fields() {
    // The objects js/events.js builds are, key for key and value for value, the serde shapes the
    // TypeScript declarations are generated from (biped_wasm::shapes), for the core's events.
    let config = r#"{"terrain":[{"position":0.5,"height":0.036}],"restart_after_fall":true,"end_trials":true}"#;
    let mut sim = Simulation::new(Some(js(config))).unwrap();
    let evs = events(&mut sim, 6.0);
    let mut core = biped_core::Simulation::new(serde_json::from_str(config).unwrap()).unwrap();
    let mut reference = Vec::new();
    for _ in 0..360 {
        core.advance_into(1.0 / 60.0, &mut reference).unwrap();
    }
    assert_eq!(evs.len(), reference.len());
    let json = |v: &JsValue| JSON::stringify(v).unwrap().as_string().unwrap();
    let shape = serde_wasm_bindgen::Serializer::json_compatible();
    for (built, core_event) in evs.iter().zip(&reference) {
        let expected = serde::Serialize::serialize(&JsEvent::from(core_event), &shape).unwrap();
        assert_eq!(json(built), json(&expected));
    }
    for ty in ["heelStrike", "fall", "trialEnd"] {
        assert!(!of_type(&evs, ty).is_empty(), "a {ty} event");
    }
    let f = &of_type(&evs, "fall")[0];
    assert!(["fell_forward", "fell_backward", "flight"].contains(&text(f, "kind").as_str()));
    assert!(f.dyn_ref::<js_sys::Object>().is_some());
}

#[wasm_bindgen_test]
fn golden_digest_matches_the_native_reference() {
    assert_eq!(golden_digest().expect("reference run"), GOLDEN_DIGEST);
}
