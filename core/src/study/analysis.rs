//! The paper's analyses of the PD controller: the stable (kp, kd) region (Fig. 4), step-down
//! tolerance, and the calibration search for the open parameters.

use crate::control::learning::{AgentMode, LearningController, LearningParams};
use crate::control::runner::TrialContext;
use crate::control::trial::{TrialSetup, TrialSummary};
use crate::gait::{analyse, find_cycle, newton_limited, step_map, CycleSolver, LimitCycle, SectionState};
use crate::physics::params::{PdParams, SimOptions, WalkerParams};
use crate::physics::walker::FailureKind;
use serde::{Deserialize, Serialize};

/// The paper's set of step-down heights, m.
pub const PAPER_HEIGHTS: [f64; 8] = [0.012, 0.016, 0.020, 0.024, 0.028, 0.032, 0.036, 0.040];

/// Survival rule: the gait returns to the limit cycle (`converge_steps` consecutive steps with
/// |ω_dv| < threshold) without failure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurvivalRule {
    /// |ω_dv| threshold, rad/s.
    pub threshold: f64,
    /// Consecutive steps needed.
    pub steps: u32,
    /// Steps before the landing on the lower floor.
    pub steps_before_drop: u32,
    /// Give up (counted as not survived) after this many steps.
    pub max_steps: u32,
}

impl SurvivalRule {
    /// The rule of a configuration: its convergence and trial settings.
    pub fn of(config: &crate::sim::simulation::SimConfig) -> Self {
        Self {
            threshold: config.learning.converge_threshold,
            steps: config.learning.converge_steps,
            steps_before_drop: config.trial.steps_before_drop,
            max_steps: config.trial.max_steps,
        }
    }
}

impl Default for SurvivalRule {
    fn default() -> Self {
        Self { threshold: 0.1, steps: 10, steps_before_drop: 2, max_steps: 200 }
    }
}

/// The outcome of one step-down with the PD controller (or a fixed policy).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepDownOutcome {
    /// Height, m.
    pub height: f64,
    /// Whether the walker returned to the limit cycle.
    pub survived: bool,
    /// How it fell, if it did.
    pub failure: Option<FailureKind>,
    /// Steps walked.
    pub steps: u32,
    /// Largest set-point pulse φ_act the controller gave during the trial, rad (0: PD alone).
    pub largest_pulse: f64,
}

/// A prepared PD walker: parameters and its nominal cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct PdWalker {
    /// Mechanics.
    pub walker: WalkerParams,
    /// Gains.
    pub pd: PdParams,
    /// Options.
    pub options: SimOptions,
    /// The nominal limit cycle.
    pub cycle: LimitCycle,
}

impl PdWalker {
    /// Finds the nominal cycle; `None` when there is no stable one from the default guess.
    pub fn new(walker: WalkerParams, pd: PdParams, options: SimOptions) -> Option<Self> {
        let solver = CycleSolver { settle_steps: 30, ..CycleSolver::default() };
        let cycle = find_cycle(&walker, &pd, &options, &solver).ok()?;
        cycle.stable.then_some(Self { walker, pd, options, cycle })
    }

    fn context(&self, rule: &SurvivalRule) -> TrialContext {
        TrialContext {
            walker: self.walker,
            pd: self.pd,
            options: self.options,
            nominal: self.cycle.section,
            setup: TrialSetup {
                steps_before_drop: rule.steps_before_drop,
                max_steps: rule.max_steps,
                ..TrialSetup::default()
            },
        }
    }

    /// Runs one step-down of `height` m with a controller (PD alone when `controller` is None).
    pub fn step_down(
        &self,
        height: f64,
        rule: &SurvivalRule,
        controller: Option<&mut LearningController>,
    ) -> StepDownOutcome {
        let ctx = self.context(rule);
        let mut off;
        let ctrl = match controller {
            Some(c) => c,
            None => {
                let params = LearningParams {
                    converge_threshold: rule.threshold,
                    converge_steps: rule.steps,
                    ..LearningParams::default()
                };
                off = LearningController::new(params, self.cycle.omega_st, AgentMode::Off, 0)
                    .expect("default learning parameters are valid");
                &mut off
            }
        };
        match ctx.run(ctrl, height, 0) {
            Ok(TrialSummary { failure, converged, steps, .. }) => {
                let largest_pulse = ctrl.trial().records().iter().map(|r| r.phi_act).fold(0.0, f64::max);
                StepDownOutcome { height, survived: converged && failure.is_none(), failure, steps, largest_pulse }
            }
            Err(_) => StepDownOutcome { height, survived: false, failure: None, steps: 0, largest_pulse: 0.0 },
        }
    }

    /// Largest step-down survived, by bisection to `resolution` m between 0 and `upper` m
    /// (assumes survival is monotone in the height, which the scan below checks).
    pub fn tolerance(&self, rule: &SurvivalRule, upper: f64, resolution: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, upper);
        if self.step_down(upper, rule, None).survived {
            return upper;
        }
        while hi - lo > resolution {
            let mid = 0.5 * (lo + hi);
            if self.step_down(mid, rule, None).survived {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// One point of the Fig. 4 map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StabilityPoint {
    /// φ_d, rad.
    pub phi_d: f64,
    /// kp, N·m/rad.
    pub kp: f64,
    /// kd, N·m·s/rad.
    pub kd: f64,
    /// Whether a stable period-1 gait was found (by continuation from a neighbour of the grid or
    /// from one of `gait::GUESSES`).
    pub stable: bool,
    /// Largest Floquet modulus (NaN when no cycle was found).
    pub max_floquet: f64,
    /// Walking speed, m/s (NaN when none).
    pub speed: f64,
}

/// The solver settings of the stability map (looser than [`CycleSolver::default`]: thousands of
/// points, and stability does not need 1e-11).
fn map_solver() -> CycleSolver {
    CycleSolver { settle_steps: 30, rtol: 1e-10, atol: 1e-12, tolerance: 1e-9, ..CycleSolver::default() }
}

fn point_of(phi_d: f64, kp: f64, kd: f64, c: Option<&LimitCycle>) -> StabilityPoint {
    match c {
        Some(c) => StabilityPoint { phi_d, kp, kd, stable: c.stable, max_floquet: c.floquet_moduli[0], speed: c.speed },
        None => StabilityPoint { phi_d, kp, kd, stable: false, max_floquet: f64::NAN, speed: f64::NAN },
    }
}

/// Evaluates one (φ_d, kp, kd) point of the stability map from the fixed guesses
/// (`gait::find_cycle`): the reference method, as the map was computed before continuation.
pub fn stability_point(walker: &WalkerParams, options: &SimOptions, phi_d: f64, kp: f64, kd: f64) -> StabilityPoint {
    let pd = PdParams { kp, kd, phi_d, passive: false };
    point_of(phi_d, kp, kd, find_cycle(walker, &pd, options, &map_solver()).ok().as_ref())
}

/// The gait at (φ_d, kp, kd) by a short damped Newton solve from a neighbour's fixed point.
fn from_neighbour(
    walker: &WalkerParams,
    options: &SimOptions,
    (phi_d, kp, kd): (f64, f64, f64),
    guess: SectionState,
) -> Option<LimitCycle> {
    let pd = PdParams { kp, kd, phi_d, passive: false };
    let solver = map_solver();
    let opts = SimOptions { rtol: solver.rtol.min(options.rtol), atol: solver.atol.min(options.atol), ..*options };
    let map = |y: &SectionState| step_map(walker, &pd, &opts, y).map(|r| r.0);
    // A neighbour's gait is close: if 12 damped steps do not converge, it is not this gait.
    let (x, residual) = newton_limited(&map, guess, &solver, 12).ok()?;
    analyse(walker, &pd, &opts, x, residual, &solver).ok()
}

/// A regular grid of `n` values from `lo` to `hi`.
pub fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    // The last point is exactly `hi` (no round-off from the step).
    (0..n).map(|i| if i == n - 1 { hi } else { lo + (hi - lo) * i as f64 / (n - 1) as f64 }).collect()
}

/// Maps `f` over `items` in parallel (rayon when the `parallel` feature is on); the order and
/// values of the results do not depend on the number of threads.
pub fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter().map(f).collect()
    }
}

/// One candidate of the calibration search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CalibrationCandidate {
    /// Leg centre of mass from the hip, m.
    pub leg_com: f64,
    /// Hip mass, kg.
    pub hip_mass: f64,
    /// kp, N·m/rad.
    pub kp: f64,
    /// kd, N·m·s/rad.
    pub kd: f64,
    /// PD-only step-down tolerance, m (NaN when there is no stable gait).
    pub tolerance: f64,
    /// Whether PD survives 12 mm and fails every height of 16–40 mm (the paper's fact).
    pub meets_paper_fact: bool,
    /// Largest Floquet modulus of the nominal gait.
    pub max_floquet: f64,
    /// Walking speed, m/s.
    pub speed: f64,
}

/// Evaluates one calibration candidate at φ_d = `phi_d`.
pub fn calibration_candidate(
    base: &WalkerParams,
    options: &SimOptions,
    phi_d: f64,
    leg_com: f64,
    hip_mass: f64,
    kp: f64,
    kd: f64,
) -> CalibrationCandidate {
    let walker = WalkerParams { leg_com, hip_mass, ..*base };
    let pd = PdParams { kp, kd, phi_d, passive: false };
    let nan = CalibrationCandidate {
        leg_com,
        hip_mass,
        kp,
        kd,
        tolerance: f64::NAN,
        meets_paper_fact: false,
        max_floquet: f64::NAN,
        speed: f64::NAN,
    };
    if walker.validate().is_err() {
        return nan;
    }
    let Some(w) = PdWalker::new(walker, pd, *options) else { return nan };
    let rule = SurvivalRule::default();
    let survives_12 = w.step_down(0.012, &rule, None).survived;
    let fails_rest = survives_12 && PAPER_HEIGHTS[1..].iter().all(|h| !w.step_down(*h, &rule, None).survived);
    let tolerance = w.tolerance(&rule, 0.05, 0.0005);
    CalibrationCandidate {
        leg_com,
        hip_mass,
        kp,
        kd,
        tolerance,
        meets_paper_fact: survives_12 && fails_rest,
        max_floquet: w.cycle.floquet_moduli[0],
        speed: w.cycle.speed,
    }
}

/// One evaluated cell of the map: its point and the fixed point of the gait found, if any.
#[derive(Debug, Clone, Copy)]
struct Cell {
    point: StabilityPoint,
    section: Option<SectionState>,
}

fn cell_of(phi_d: f64, kp: f64, kd: f64, c: Option<LimitCycle>) -> Cell {
    Cell { point: point_of(phi_d, kp, kd, c.as_ref()), section: c.map(|c| c.section) }
}

/// How [`stability_map`] looks for each point's gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMethod {
    /// By continuation from converged neighbours, with the fixed guesses as a fallback.
    Continuation,
    /// From the fixed guesses alone, point by point ([`stability_point`]): the reference that
    /// the continuation map must not lose a stable point of.
    FixedGuesses,
}

/// The Fig. 4 map: every (φ_d, kp, kd) of the grids, in grid order (φ_d, then kp, then kd),
/// by `method`; `progress` is called once per point (of the first sweep, for continuation),
/// from any thread.
pub fn stability_map(
    walker: &WalkerParams,
    options: &SimOptions,
    phi_ds: &[f64],
    kps: &[f64],
    kds: &[f64],
    method: MapMethod,
    progress: &(dyn Fn() + Sync),
) -> Vec<StabilityPoint> {
    let grid = MapGrid { walker, options, phi_ds, kps, kds };
    match method {
        MapMethod::Continuation => continuation_map(grid, progress),
        MapMethod::FixedGuesses => fixed_guess_map(grid, progress),
    }
}

/// The walker, its options and the grids of a Fig. 4 map.
#[derive(Debug, Clone, Copy)]
pub struct MapGrid<'a> {
    /// The walker.
    pub walker: &'a WalkerParams,
    /// Simulation options.
    pub options: &'a SimOptions,
    /// Set-points φ_d, rad (one panel each).
    pub phi_ds: &'a [f64],
    /// Gains kp, N·m/rad.
    pub kps: &'a [f64],
    /// Gains kd, N·m·s/rad.
    pub kds: &'a [f64],
}

/// The Fig. 4 map from the fixed guesses alone, point by point ([`stability_point`]), in grid
/// order; `progress` is called once per point, from any thread.
pub fn fixed_guess_map(grid: MapGrid, progress: &(dyn Fn() + Sync)) -> Vec<StabilityPoint> {
    let MapGrid { walker, options, .. } = grid;
    par_map(&grid_points(grid), |&(phi_d, kp, kd)| {
        let p = stability_point(walker, options, phi_d, kp, kd);
        progress();
        p
    })
}

/// Every (φ_d, kp, kd) of the grids, in grid order.
fn grid_points(grid: MapGrid) -> Vec<(f64, f64, f64)> {
    let mut points = Vec::with_capacity(grid.phi_ds.len() * grid.kps.len() * grid.kds.len());
    for &phi_d in grid.phi_ds {
        for &kp in grid.kps {
            for &kd in grid.kds {
                points.push((phi_d, kp, kd));
            }
        }
    }
    points
}

/// The gait of (φ_d, kp, kd) from the fixed guesses, as [`stability_point`] finds it.
fn fixed_guess_cycle(
    walker: &WalkerParams,
    options: &SimOptions,
    (phi_d, kp, kd): (f64, f64, f64),
) -> Option<LimitCycle> {
    let pd = PdParams { kp, kd, phi_d, passive: false };
    find_cycle(walker, &pd, options, &map_solver()).ok()
}

/// Both maps of [`MapMethod`] at once, `(continuation, fixed guesses)`: the same points as two
/// calls of [`stability_map`], but each point's gait from the fixed guesses is solved once and
/// serves both (the continuation map falls back on it where its neighbours give no stable gait).
pub fn stability_maps(grid: MapGrid) -> (Vec<StabilityPoint>, Vec<StabilityPoint>) {
    let points = grid_points(grid);
    let found = par_map(&points, |&p| fixed_guess_cycle(grid.walker, grid.options, p));
    let fixed = points.iter().zip(&found).map(|(&(phi_d, kp, kd), c)| point_of(phi_d, kp, kd, c.as_ref())).collect();
    (continuation_from(grid, &|| {}, &|i| found[i].clone()), fixed)
}

/// The Fig. 4 map by continuation, in grid order; `progress` is called once per point of the
/// first sweep, from any thread.
///
/// First sweep (rows of constant φ_d and kp in parallel): each point starts a short Newton solve
/// from its kd-neighbour's gait; where that gives no stable gait, the fixed guesses of
/// [`stability_point`] are tried as well, so no stable point of the fixed-guess map is lost.
/// Then, until nothing changes, every point without a stable gait is tried from each converged
/// neighbour (kp ± 1, kd ± 1) of the previous round, in parallel: the stable region grows into
/// the part the fixed guesses cannot reach. The result does not depend on the number of threads.
pub fn continuation_map(grid: MapGrid, progress: &(dyn Fn() + Sync)) -> Vec<StabilityPoint> {
    let points = grid_points(grid);
    continuation_from(grid, progress, &|i| fixed_guess_cycle(grid.walker, grid.options, points[i]))
}

/// [`continuation_map`] with `fixed(i)` the gait of point `i` (grid order) from the fixed guesses.
fn continuation_from(
    grid: MapGrid,
    progress: &(dyn Fn() + Sync),
    fixed: &(dyn Fn(usize) -> Option<LimitCycle> + Sync),
) -> Vec<StabilityPoint> {
    let MapGrid { walker, options, phi_ds, kps, kds } = grid;
    let (nk, nd) = (kps.len(), kds.len());
    let rows: Vec<(usize, f64, f64)> = phi_ds
        .iter()
        .flat_map(|&phi_d| kps.iter().map(move |&kp| (phi_d, kp)))
        .enumerate()
        .map(|(r, (phi_d, kp))| (r, phi_d, kp))
        .collect();
    let swept: Vec<Vec<Cell>> = par_map(&rows, |&(r, phi_d, kp)| {
        let mut row: Vec<Cell> = Vec::with_capacity(nd);
        for (b, &kd) in kds.iter().enumerate() {
            let prev = row.last().and_then(|c| c.section);
            let near = prev.and_then(|g| from_neighbour(walker, options, (phi_d, kp, kd), g));
            let cell = match near {
                Some(c) if c.stable => cell_of(phi_d, kp, kd, Some(c)),
                near => match fixed(r * nd + b) {
                    Some(c) if c.stable || near.is_none() => cell_of(phi_d, kp, kd, Some(c)),
                    _ => cell_of(phi_d, kp, kd, near),
                },
            };
            row.push(cell);
            progress();
        }
        row
    });
    let mut cells: Vec<Cell> = swept.into_iter().flatten().collect();
    // Indices of cells whose gait changed in the last round: their neighbours are retried.
    let mut changed: Vec<usize> = (0..cells.len()).filter(|&i| cells[i].section.is_some()).collect();
    let neighbours = |i: usize| {
        let (panel, rest) = (i / (nk * nd), i % (nk * nd));
        let (a, b) = (rest / nd, rest % nd);
        let mut out = Vec::with_capacity(4);
        if a > 0 {
            out.push(i - nd);
        }
        if a + 1 < nk {
            out.push(i + nd);
        }
        if b > 0 {
            out.push(i - 1);
        }
        if b + 1 < nd {
            out.push(i + 1);
        }
        debug_assert!(out.iter().all(|j| j / (nk * nd) == panel));
        out
    };
    while !changed.is_empty() {
        let mut todo: Vec<usize> =
            changed.iter().flat_map(|&i| neighbours(i)).filter(|&j| !cells[j].point.stable).collect();
        todo.sort_unstable();
        todo.dedup();
        let snapshot = &cells;
        let found: Vec<Option<Cell>> = par_map(&todo, |&j| {
            let p = snapshot[j].point;
            for n in neighbours(j) {
                if let Some(g) = snapshot[n].section {
                    if let Some(c) = from_neighbour(walker, options, (p.phi_d, p.kp, p.kd), g) {
                        if c.stable {
                            return Some(cell_of(p.phi_d, p.kp, p.kd, Some(c)));
                        }
                    }
                }
            }
            None
        });
        changed.clear();
        for (j, f) in todo.into_iter().zip(found) {
            if let Some(c) = f {
                cells[j] = c;
                changed.push(j);
            }
        }
    }
    cells.into_iter().map(|c| c.point).collect()
}

/// How the continuation map compares with the fixed-guess map in one panel (one φ_d).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapGain {
    /// φ_d of the panel, rad.
    pub phi_d: f64,
    /// Points in the panel.
    pub points: usize,
    /// Stable points of the fixed-guess map.
    pub stable_fixed_guesses: usize,
    /// Stable points of the continuation map.
    pub stable_continuation: usize,
    /// Points stable only in the continuation map.
    pub gained: usize,
    /// Points stable only in the fixed-guess map (must be 0).
    pub lost: usize,
}

/// Per panel, the points gained (and lost) by the continuation map over the fixed-guess map
/// ([`stability_map`] by each [`MapMethod`]); both maps must be of the same grids, in grid order.
pub fn stability_map_gain(fixed: &[StabilityPoint], continued: &[StabilityPoint]) -> Vec<MapGain> {
    let mut out: Vec<MapGain> = Vec::new();
    for (a, b) in fixed.iter().zip(continued) {
        debug_assert!(a.phi_d == b.phi_d && a.kp == b.kp && a.kd == b.kd);
        let g = match out.iter_mut().find(|g| g.phi_d == a.phi_d) {
            Some(g) => g,
            None => {
                out.push(MapGain {
                    phi_d: a.phi_d,
                    points: 0,
                    stable_fixed_guesses: 0,
                    stable_continuation: 0,
                    gained: 0,
                    lost: 0,
                });
                out.last_mut().expect("just pushed")
            }
        };
        g.points += 1;
        g.stable_fixed_guesses += usize::from(a.stable);
        g.stable_continuation += usize::from(b.stable);
        g.gained += usize::from(b.stable && !a.stable);
        g.lost += usize::from(a.stable && !b.stable);
    }
    out
}
