// Generated from the serde types of biped-core and biped-wasm (wasm/src/typescript.rs):
// `cargo run -p biped-wasm --example write_types` rewrites this file. Do not edit.

/** Everything that defines a simulation. */
export interface SimConfig {
  /** Mechanics. */
  walker: WalkerParams;
  /** PD hip controller. */
  pd: PdParams;
  /** Contact, failure and integrator settings. */
  options: SimOptions;
  /** Learning controller. */
  learning: LearningParams;
  /** Trial set-up (used when trials restart). */
  trial: TrialSetup;
  /** Step-downs of the floor (added onto `floor`). */
  terrain: StepDown[];
  /**
   * The floor's segments (step-ups, step-downs, slopes; empty: level), sorted by start, as
   * a `biped-rl/floor` profile or `crate::physics::terrain::RoughFloor::generate` gives
   * them. `terrain`'s step-downs are added onto it.
   */
  floor: Segment[];
  /** Controller mode. */
  mode: ControllerMode;
  /** Seed of every random draw (exploration, tie-breaks, random trial heights). */
  seed: number;
  /** After a fall, start a new trial on the limit cycle (a long run becomes an experiment). */
  restart_after_fall: boolean;
  /** Step-down of each restarted trial, m (0: none). Several values: one drawn per trial. */
  trial_drops: number[];
  /**
   * Trials also end on convergence and at the step cap in every controller mode (by default
   * only while learning): a PD or learned-policy walk then runs the same step-down trials as
   * the offline runner, and hosts read their outcome instead of re-deriving it.
   */
  end_trials: boolean;
}

/** Mechanical parameters of the planar two-link walker with circular feet. */
export interface WalkerParams {
  /** Leg length from hip to sole, m (paper: 0.4). [range > 0] [default 0.4] */
  leg_length: number;
  /** Radius of the circular foot, m (paper: 0.1). [range ≥ 0] [default 0.1] */
  foot_radius: number;
  /** Mass of one leg, kg (paper: 1.0). [range > 0] [default 1] */
  leg_mass: number;
  /** Inertia of one leg about its centre of mass, kg·m² (paper: 0.01). [range ≥ 0] [default 0.01] */
  leg_inertia: number;
  /** Distance from the hip to a leg's centre of mass along the leg, m (open; default 0.11). [range ≥ 0] [default 0.11] */
  leg_com: number;
  /** Point mass at the hip, kg (open; default 2.75). [range ≥ 0] [default 2.75] */
  hip_mass: number;
  /** Floor slope, rad, positive downhill in the walking direction (paper: 0). [range (−0.5, 0.5)] [default 0] */
  slope: number;
  /** Gravitational acceleration, m/s² (default 9.81). [range > 0] [default 9.81] */
  gravity: number;
}

/** The PD hip controller of the paper's eq. (1): τ = kp (φ_d + φ_act − φ_r) − kd φ_r'. */
export interface PdParams {
  /** Proportional gain, N·m/rad (calibrated default 3). [range ≥ 0] [default 3] */
  kp: number;
  /** Derivative gain, N·m·s/rad (calibrated default 0.3). [range ≥ 0] [default 0.3] */
  kd: number;
  /** Desired hip angle φ_d (swing leg ahead), rad (paper: 0.5 gives the most natural gait). [range [−3, 3]] [default 0.5] */
  phi_d: number;
  /** No hip torque at all (passive dynamic walking, e.g. down a slope). [default false] */
  passive: boolean;
}

/** Contact, failure-detection and integrator settings of the hybrid simulation. */
export interface SimOptions {
  /** A heel strike needs the hip angle above this, rad: the guard against mid-swing scuffing. [range [0, 1.5)] [default 0.1] */
  phi_min: number;
  /** Stance angle beyond which the walker has fallen forward, rad. [range (0, 1.5)] [default 1.2] */
  fall_angle: number;
  /** A step lasting longer than this has failed (fallen forward, stalled), s. [range > 0] [default 3] */
  step_time_limit: number;
  /** Count the swing sole passing below the floor (scuffing) as a failure (off in the paper's reading). [default false] */
  scuff_is_failure: boolean;
  /** What a step-up's face does to the swing foot (default: faces are ignored). [default footholds] */
  contact_rule: ContactRule;
  /** Relative error tolerance of the integrator. [range [1e-14, 0.01]] [default 1e-9] */
  rtol: number;
  /** Absolute error tolerance of the integrator (rad, rad/s). [range (0, 0.01]] [default 1e-11] */
  atol: number;
  /** Largest integrator step, s. [range [1e-6, 1]] [default 0.05] */
  max_step: number;
}

/** What a step-up's vertical face does to the swing foot (model notes §8). */
export type ContactRule =
  /** The floor counts only where a foot lands: faces are ignored, as mid-swing scuffing is; a heel strike is the swing sole's downward crossing of the floor under it with φ_r > φ_min (the compass-gait rough-terrain convention, Byl & Tedrake). */
  | "footholds"
  /** A swing sole that passes a step-up's face below its top has tripped (a failure). */
  | "faces";

/** Parameters of the learning controller and of its reward. */
export interface LearningParams {
  /** Sarsa(λ) parameters (α 0.5, γ 0.9, λ 0.5, ε 0.3, T 10, replacing traces). */
  sarsa: SarsaParams;
  /** Lowest interval boundary of ω_dv, rad/s (paper: −2.0). [default -2] */
  state_min: number;
  /** Highest interval boundary of ω_dv, rad/s (paper: 2.0). [default 2] */
  state_max: number;
  /** Width of a state interval, rad/s (paper: 0.1). [range > 0] [default 0.1] */
  state_step: number;
  /** Number of actions: φ_act = i · action_step for i in 0..n_actions (paper: 21). [range [1, 1000]] [default 21] */
  n_actions: number;
  /** Spacing of the actions, rad (paper: 0.1). [range ≥ 0] [default 0.1] */
  action_step: number;
  /** The agent acts only when ω_dv exceeds this, rad/s (paper: 0.1). [default 0.1] */
  trigger: number;
  /**
   * Duration of the rectangular set-point pulse from the heel strike, s (open; 0.1).
   * Zero or less means "until the next heel strike". [range ≤ 10] [default 0.1]
   */
  pulse_duration: number;
  /** Constant of the step reward 5 − φ_act(k−1) − ω_dv(k) (paper: 5). [default 5] */
  reward_constant: number;
  /** Reward of a failure (paper: −100). [default -100] */
  failure_reward: number;
  /** |ω_dv| below this counts as a converged step, rad/s (paper: 0.1). [range > 0] [default 0.1] */
  converge_threshold: number;
  /** Consecutive converged steps that end a trial (paper: 10). [range [1, 1000]] [default 10] */
  converge_steps: number;
  /** What the return to the limit cycle is worth to the pending action (faithful: terminal). */
  converged_value: ConvergedValue;
  /** What a trial cut by the step cap is worth (faithful reading so far: terminal). */
  truncation: Truncation;
  /** How steps on which the agent is not triggered enter the pending transition. */
  untriggered: Untriggered;
  /** How ω_dv enters the step reward (paper eq. 5: signed). */
  reward_deviation: RewardDeviation;
  /** With chained drops: one learning episode per trial, or one per drop. */
  chained_episode: ChainedEpisode;
  /**
   * A second state feature (extension, not in the paper): the duration of the step that just
   * ended, in this many bins (1: no feature, the paper's state). [range [1, 20]] [default 1]
   */
  duration_bins: number;
  /** Upper edge of the first duration bin, s (shorter steps fall in it). [range > 0] [default 0.4] */
  duration_min: number;
  /** Width of the middle duration bins, s (the last bin takes every longer step). [range > 0] [default 0.05] */
  duration_step: number;
  /**
   * Which agent learns (default the paper's table). The table reads the ω_dv grid and the
   * duration bins above; the linear agent reads `linear`. [default table]
   */
  agent_kind: AgentKind;
  /** The linear agent's features and tiling (used with `AgentKind::Linear`). */
  linear: LinearParams;
  /**
   * Symmetric trigger (extension, not in the paper): the agent acts when |ω_dv| exceeds
   * `trigger`, so also after the slow steps a step-up causes (false: the paper's ω_dv >
   * trigger). [default false]
   */
  symmetric_trigger: boolean;
  /**
   * What the action drives (extension): the paper's hip pulse, or a push-off along the
   * trailing leg. The step reward charges action a as a · action_step either way. [default hip_pulse]
   */
  actuator: Actuator;
  /** Spacing of the push-off actions, N·s (with `Actuator::PushOff`). [range (0, 1]] [default 0.02] */
  push_off_step: number;
}

/** Learning and exploration parameters of Sarsa(λ) (all dimensionless except `temperature`). */
export interface SarsaParams {
  /** Learning rate α, in (0, 1] (default 0.5). [range (0, 1]] [default 0.5] */
  alpha: number;
  /** Discount factor γ per step, in [0, 1] (default 0.9). [range [0, 1]] [default 0.9] */
  gamma: number;
  /** Trace decay λ, in [0, 1] (default 0.5). [range [0, 1]] [default 0.5] */
  lambda: number;
  /**
   * Probability ε of a Boltzmann (exploratory) draw instead of the greedy action, in [0, 1]
   * (default 0.3). [range [0, 1]] [default 0.3]
   */
  epsilon: number;
  /** Boltzmann temperature T > 0, in units of Q (reward) (default 10). [range > 0] [default 10] */
  temperature: number;
  /** Eligibility trace kind (default replacing). [default replacing] */
  traces: TraceKind;
  /** Greedy tie rule (default random). [default random] */
  tie_break: TieBreak;
}

/** How the eligibility trace of the visited pair is updated. */
export type TraceKind =
  /** `e(s,a) ← 1` after decay (replacing traces; suited to binary features). */
  | "replacing"
  /** `e(s,a) ← e(s,a) + 1` after decay (accumulating traces). */
  | "accumulating";

/** How ties between greedy actions are broken. */
export type TieBreak =
  /** Uniformly among the tied actions, with one draw from the agent's RNG. */
  | "random"
  /** The lowest tied action index; no draw. */
  | "lowest_index"
  /** A row never updated (all zero) gives action 0 (for the walker: no pulse, PD alone); other ties are broken uniformly as `Random`. */
  | "unvisited_zero";

/** The value of a trial's return to the limit cycle, for the pending action. */
export type ConvergedValue =
  /** A terminal transition: the target is the reward alone (the faithful reading; it pays an action that keeps ω_dv above the trigger ≈ r/(1 − γ) but one that converges only r). */
  | "terminal"
  /** The value of walking on along the nominal gait: target r + γⁿ · c/(1 − γ), with c the reward constant (the reward of a nominal step). */
  | "walk_on";

/** The value of a trial cut by the step cap. */
export type Truncation =
  /** Closed as if terminal (target r). */
  | "terminal"
  /** Truncated, not terminated (as Gymnasium separates them): bootstrapped with the greedy value of the current state, or the nominal gait's c/(1 − γ) when not triggered. */
  | "bootstrap";

/** How untriggered steps (ω_dv ≤ trigger) enter the pending transition. */
export type Untriggered =
  /** Skipped: the transition's reward is that of the step right after the action, and it bootstraps with γ at the next decision (the faithful reading). */
  | "skip"
  /** Chained into one semi-Markov step: reward Σ γʲ r_j over the n steps, bootstrap γⁿ. */
  | "chain";

/** How ω_dv enters the step reward c − φ_act(k−1) − dev(ω_dv(k)). */
export type RewardDeviation =
  /** dev = ω_dv (paper eq. 5: a slow step earns more). */
  | "signed"
  /** dev = |ω_dv| (too slow and too fast cost alike). */
  | "absolute";

/** Learning episodes of a trial with chained drops. */
export type ChainedEpisode =
  /** The trial is one episode: the return of an action includes the later, exogenous drops. */
  | "trial"
  /** Each drop starts an episode: when the next drop is scheduled, the pending action is truncated (bootstrapped as by `Truncation::Bootstrap`), so its value is that of the recovery it led to, not of drops that no action could have prevented. */
  | "drop";

/** Which agent learns the pulses. */
export type AgentKind =
  /** Tabular Sarsa(λ) over the ω_dv grid (and the optional duration bins): the paper's. */
  | "table"
  /** Sarsa(λ) with linear function approximation over tile-coded features. */
  | "linear";

/**
 * Parameters of the linear agent: which features, and how they are tiled. Tile widths are in
 * each feature's unit; a feature's range `[lo, hi]` (`crate::control::features::Feature::range`)
 * is cut into `⌈(hi − lo)/width⌉` tiles of exactly `width` (the last one reaching past `hi`).
 */
export interface LinearParams {
  /**
   * The inputs of the state vector, 1 to 4 of the five (default ω_dv and the step duration, the best
   * pair of the prototype, model notes §9). [default omega_dv,step_duration]
   */
  features: Feature[];
  /** Number of offset tilings, a power of two from 1 to 64 (default 8); the step size is α/n. [range [1, 64]] [default 8] */
  tilings: number;
  /** Hash the tile indices into this many weights per action (0: dense, no hashing). [range [0, 16777216]] [default 0] */
  hash_size: number;
  /** Tile width of ω_dv, rad/s (default 0.6: wider than the table's bin, to generalise). [range > 0] [default 0.6] */
  width_omega_dv: number;
  /** Tile width of the step duration, s (default 0.2). [range > 0] [default 0.2] */
  width_step_duration: number;
  /** Tile width of the stance angle, rad (default 0.1). [range > 0] [default 0.1] */
  width_stance_angle: number;
  /** Tile width of the inter-leg angle, rad (default 0.2). [range > 0] [default 0.2] */
  width_inter_leg_angle: number;
  /** Tile width of the hip rate, rad/s (default 0.5). [range > 0] [default 0.5] */
  width_hip_rate: number;
  /**
   * Starting value of Q(s, 0) (no pulse: PD alone) in every state, in reward units (default
   * 0). A value above what a pulse earns makes "no pulse" the greedy action wherever it has
   * not been learnt worse, the linear analogue of the table's `unvisited_zero` rule; 50 (the
   * walk-on value c/(1 − γ)) with `initial_pulse` 20 keeps the promises about twice as often
   * in `biped beyond` (docs/beyond.md). [range [−1000, 1000]] [default 0]
   */
  initial_no_pulse: number;
  /**
   * Starting value of Q(s, a) for every pulse a ≥ 1, in reward units (default 0; above the
   * returns it is an optimistic start that makes every untried pulse worth a try). [range [−1000, 1000]] [default 0]
   */
  initial_pulse: number;
}

/** One measured input of the agent's state. */
export type Feature =
  /** ω_dv = q1'⁺ − ω*_st, rad/s: the paper's input (§III). */
  | "omega_dv"
  /** The duration of the step that ended at this heel strike, s (a clock). */
  | "step_duration"
  /** The new stance leg's angle from the vertical just after the impact, q1⁺, rad. */
  | "stance_angle"
  /** The angle between the legs at the impact, ψ = q2⁺ − q1⁺, rad: with the stance angle it reveals a step's height from the joint encoders (model notes §7). */
  | "inter_leg_angle"
  /** The hip rate φ_r' = q1'⁺ − q2'⁺ just after the impact, rad/s. */
  | "hip_rate";

/** What the agent's action drives. */
export type Actuator =
  /** A set-point pulse φ_act = a · action_step at the heel strike (the paper's). */
  | "hip_pulse"
  /** An impulsive push-off a · push_off_step along the trailing leg just before the next heel strike (extension; Byl & Tedrake's actuated compass gait): it adds energy. */
  | "push_off";

/** How a trial is set up (the paper's open choices, as named parameters). */
export interface TrialSetup {
  /** Heel strikes on the level floor before the landing on the lowered floor (open; 2). [range [0, 1000]] [default 2] */
  steps_before_drop: number;
  /** A trial that neither falls nor converges ends after this many steps (counted as not fallen). [range [1, 100000]] [default 200] */
  max_steps: number;
  /**
   * In a running simulation that learns online, exploration ε is set to 0 once this many
   * trials have finished (paper: 15 of 20, 130 of 150); 0 keeps exploring. [range ≥ 0] [default 0]
   */
  explore_trials: number;
  /**
   * Step-downs per trial (paper: 1). With more, each further drop is scheduled at the first
   * heel strike at least a drawn gap after the previous landing, from whatever state the
   * walker is in ("chained drops"). [range [1, 1000]] [default 1]
   */
  drops_per_trial: number;
  /** Shortest gap between a landing on a lowered floor and the scheduling of the next drop, s. [range [0, 100]] [default 1.5] */
  drop_gap_min: number;
  /** Longest such gap, s (drawn uniformly in [min, max]). [range [0, 100]] [default 3] */
  drop_gap_max: number;
  /** Where a trial starts after a trial that did not fall. */
  start: TrialStart;
  /**
   * Mixed floors (extension): each drawn drop is a step-down or, with probability ½, a
   * step-up of the same height (a negative plan height); false: the paper's step-downs. [default false]
   */
  signed_drops: boolean;
}

/** Where a trial following a fall-free trial starts. */
export type TrialStart =
  /** Every trial starts on the nominal limit cycle (the paper's reading). */
  | "on_cycle"
  /** A trial starts where the previous one ended; only a fall restarts on the cycle. */
  | "where_left";

/** One step-down: beyond `position` the floor is `height` lower (the configuration's terrain). */
export interface StepDown {
  /** Position of the edge along the walk (slope frame x), m. */
  position: number;
  /** How much lower the floor is beyond the edge, m (≥ 0). */
  height: number;
}

/** One straight piece of floor, from `start` to the next segment's start. */
export interface Segment {
  /**
   * Where the segment starts along the walk (slope-frame x), m; a point exactly at `start`
   * still belongs to the segment before (as an edge of today's step-downs did).
   */
  start: number;
  /**
   * Height step at `start` relative to where the floor before ends, m (> 0 a step-up, < 0 a
   * step-down; a step-up leaves a vertical face).
   */
  rise: number;
  /** Slope relative to `walker.slope`, rad, positive downhill (the floor falls as x grows). */
  slope: number;
}

/** Which controller drives the hip set-point. */
export type ControllerMode =
  /** The PD controller alone. */
  | "pd"
  /** PD plus the learned policy, greedy (no exploration, no learning). */
  | "learned"
  /** PD plus Sarsa(λ) learning online (exploring, updating). */
  | "learning"
  /** PD plus an offset set from outside (host-side controller). */
  | "external";

/** The result of one trial. */
export interface TrialSummary {
  /** Trial number in its experiment (0-based). */
  index: number;
  /** The (first) step-down of this trial, m. */
  drop: number;
  /** Steps taken (rewards received, including the failure). */
  steps: number;
  /** Average reward per step r̄_a (paper eq. 6). */
  average_reward: number;
  /** How it fell, if it did. */
  failure: FailureKind | null;
  /** Whether it converged back to the limit cycle. */
  converged: boolean;
}

/**
 * How a walk failed (the paper's three kinds, and tripping on a face). Code 0 stands for no
 * failure.
 */
export type FailureKind =
  /** Fell forward: stance angle beyond the limit, or no heel strike within the time limit. */
  | "fell_forward"
  /** Fell backward: the stance leg stopped and turned back before the heel strike. */
  | "fell_backward"
  /** "Running": the vertical contact force turned negative (the stance foot would lift off). */
  | "flight"
  /** Tripped: the swing sole passed a step-up's face below its top (`ContactRule::Faces`). */
  | "tripped";

/** A heel strike: ω_dv and the pulse φ_act the controller chose; positions in m, times in s. */
export interface HeelStrikeEvent {
  /** `"heelStrike"`. */
  type: "heelStrike";
  /** Time of the impact, s. */
  time: number;
  /** Number of this step since the start (1 for the first heel strike). */
  step: number;
  /** Stance rate after the impact minus the nominal ω*_st, rad/s. */
  omegaDv: number;
  /** Set-point pulse chosen for this step, rad (0: none). */
  phiAct: number;
  /** How much lower the new stance floor is than the old one, m (0: level). */
  drop: number;
  /** Stance rate just after the impact, rad/s. */
  stanceRate: number;
  /** Distance from the previous footprint (touch-down point) to this one, m. */
  stepLength: number;
  /** Duration of the step that ended here, s. */
  stepDuration: number;
  /** Contact point of the new stance foot, x, m. */
  contactX: number;
  /** Contact point of the new stance foot, y, m. */
  contactY: number;
  /** Hip x at the impact, m. */
  hipX: number;
  /** Hip y at the impact, m. */
  hipY: number;
  /** Deepest penetration of the swing sole below the floor during the step (scuffing), m. */
  scuffDepth: number;
  /** Largest |tangential/normal| force ratio at the stance foot seen at integrator nodes. */
  frictionNeeded: number;
}

/** A fall, with its kind and the detected cause. */
export interface FallEvent {
  /** `"fall"`. */
  type: "fall";
  /** Time of the detected failure, s. */
  time: number;
  /** How it fell. */
  kind: FailureKind;
  /** What was detected. */
  cause: FailureCause;
  /** Stance leg angle at the failure, rad. */
  stanceAngle: number;
  /** Stance leg rate at the failure, rad/s. */
  stanceRate: number;
}

/** The detail behind a failure. Code 0 stands for no failure. */
export type FailureCause =
  /** The stance angle passed `SimOptions::fall_angle`. */
  | "stance_angle_limit"
  /** No heel strike within `SimOptions::step_time_limit`. */
  | "step_time_limit"
  /** The stance rate crossed zero. */
  | "stance_rate_zero"
  /** The normal contact force crossed zero during the swing. */
  | "negative_contact_force"
  /** The impact impulse would pull the floor (it must push). */
  | "impact_pulls"
  /** After the impact the new stance leg rotates backwards. */
  | "impact_reverses"
  /** After the impact the trailing foot would move into the floor. */
  | "trailing_foot_stuck"
  /** The swing sole passed below the floor (only with `scuff_is_failure`). */
  | "scuffing"
  /** The swing sole passed a step-up's face below its top (only with `ContactRule::Faces`). */
  | "tripped_on_face";

/** The nominal limit cycle of the PD gait. */
export interface NominalGait {
  /** Stance rate just after the heel strike ω*_st, rad/s. */
  omegaSt: number;
  /** Step period, s. */
  period: number;
  /** Step length, m. */
  stepLength: number;
  /** Walking speed, m/s. */
  speed: number;
  /** Moduli of the Floquet multipliers, largest first. */
  floquetModuli: number[];
  /** Whether every multiplier lies inside the unit circle. */
  stable: boolean;
}

/**
 * Everything that defines a simulation.
 * 
 * The input form of `SimConfig`: Missing fields take their defaults; an unknown field throws.
 */
export interface SimConfigInput {
  /** Mechanics. */
  walker?: WalkerParamsInput;
  /** PD hip controller. */
  pd?: PdParamsInput;
  /** Contact, failure and integrator settings. */
  options?: SimOptionsInput;
  /** Learning controller. */
  learning?: LearningParamsInput;
  /** Trial set-up (used when trials restart). */
  trial?: TrialSetupInput;
  /** Step-downs of the floor (added onto `floor`). */
  terrain?: StepDownInput[];
  /**
   * The floor's segments (step-ups, step-downs, slopes; empty: level), sorted by start, as
   * a `biped-rl/floor` profile or `crate::physics::terrain::RoughFloor::generate` gives
   * them. `terrain`'s step-downs are added onto it.
   */
  floor?: SegmentInput[];
  /** Controller mode. */
  mode?: ControllerMode;
  /** Seed of every random draw (exploration, tie-breaks, random trial heights). */
  seed?: number;
  /** After a fall, start a new trial on the limit cycle (a long run becomes an experiment). */
  restart_after_fall?: boolean;
  /** Step-down of each restarted trial, m (0: none). Several values: one drawn per trial. */
  trial_drops?: number[];
  /**
   * Trials also end on convergence and at the step cap in every controller mode (by default
   * only while learning): a PD or learned-policy walk then runs the same step-down trials as
   * the offline runner, and hosts read their outcome instead of re-deriving it.
   */
  end_trials?: boolean;
}

/**
 * Mechanical parameters of the planar two-link walker with circular feet.
 * 
 * The input form of `WalkerParams`: Missing fields take their defaults; an unknown field throws.
 */
export interface WalkerParamsInput {
  /** Leg length from hip to sole, m (paper: 0.4). [range > 0] [default 0.4] */
  leg_length?: number;
  /** Radius of the circular foot, m (paper: 0.1). [range ≥ 0] [default 0.1] */
  foot_radius?: number;
  /** Mass of one leg, kg (paper: 1.0). [range > 0] [default 1] */
  leg_mass?: number;
  /** Inertia of one leg about its centre of mass, kg·m² (paper: 0.01). [range ≥ 0] [default 0.01] */
  leg_inertia?: number;
  /** Distance from the hip to a leg's centre of mass along the leg, m (open; default 0.11). [range ≥ 0] [default 0.11] */
  leg_com?: number;
  /** Point mass at the hip, kg (open; default 2.75). [range ≥ 0] [default 2.75] */
  hip_mass?: number;
  /** Floor slope, rad, positive downhill in the walking direction (paper: 0). [range (−0.5, 0.5)] [default 0] */
  slope?: number;
  /** Gravitational acceleration, m/s² (default 9.81). [range > 0] [default 9.81] */
  gravity?: number;
}

/**
 * The PD hip controller of the paper's eq. (1): τ = kp (φ_d + φ_act − φ_r) − kd φ_r'.
 * 
 * The input form of `PdParams`: Missing fields take their defaults; an unknown field throws.
 */
export interface PdParamsInput {
  /** Proportional gain, N·m/rad (calibrated default 3). [range ≥ 0] [default 3] */
  kp?: number;
  /** Derivative gain, N·m·s/rad (calibrated default 0.3). [range ≥ 0] [default 0.3] */
  kd?: number;
  /** Desired hip angle φ_d (swing leg ahead), rad (paper: 0.5 gives the most natural gait). [range [−3, 3]] [default 0.5] */
  phi_d?: number;
  /** No hip torque at all (passive dynamic walking, e.g. down a slope). [default false] */
  passive?: boolean;
}

/**
 * Contact, failure-detection and integrator settings of the hybrid simulation.
 * 
 * The input form of `SimOptions`: Missing fields take their defaults; an unknown field throws.
 */
export interface SimOptionsInput {
  /** A heel strike needs the hip angle above this, rad: the guard against mid-swing scuffing. [range [0, 1.5)] [default 0.1] */
  phi_min?: number;
  /** Stance angle beyond which the walker has fallen forward, rad. [range (0, 1.5)] [default 1.2] */
  fall_angle?: number;
  /** A step lasting longer than this has failed (fallen forward, stalled), s. [range > 0] [default 3] */
  step_time_limit?: number;
  /** Count the swing sole passing below the floor (scuffing) as a failure (off in the paper's reading). [default false] */
  scuff_is_failure?: boolean;
  /** What a step-up's face does to the swing foot (default: faces are ignored). [default footholds] */
  contact_rule?: ContactRule;
  /** Relative error tolerance of the integrator. [range [1e-14, 0.01]] [default 1e-9] */
  rtol?: number;
  /** Absolute error tolerance of the integrator (rad, rad/s). [range (0, 0.01]] [default 1e-11] */
  atol?: number;
  /** Largest integrator step, s. [range [1e-6, 1]] [default 0.05] */
  max_step?: number;
}

/**
 * Parameters of the learning controller and of its reward.
 * 
 * The input form of `LearningParams`: Missing fields take their defaults; an unknown field throws.
 */
export interface LearningParamsInput {
  /** Sarsa(λ) parameters (α 0.5, γ 0.9, λ 0.5, ε 0.3, T 10, replacing traces). */
  sarsa?: SarsaParamsInput;
  /** Lowest interval boundary of ω_dv, rad/s (paper: −2.0). [default -2] */
  state_min?: number;
  /** Highest interval boundary of ω_dv, rad/s (paper: 2.0). [default 2] */
  state_max?: number;
  /** Width of a state interval, rad/s (paper: 0.1). [range > 0] [default 0.1] */
  state_step?: number;
  /** Number of actions: φ_act = i · action_step for i in 0..n_actions (paper: 21). [range [1, 1000]] [default 21] */
  n_actions?: number;
  /** Spacing of the actions, rad (paper: 0.1). [range ≥ 0] [default 0.1] */
  action_step?: number;
  /** The agent acts only when ω_dv exceeds this, rad/s (paper: 0.1). [default 0.1] */
  trigger?: number;
  /**
   * Duration of the rectangular set-point pulse from the heel strike, s (open; 0.1).
   * Zero or less means "until the next heel strike". [range ≤ 10] [default 0.1]
   */
  pulse_duration?: number;
  /** Constant of the step reward 5 − φ_act(k−1) − ω_dv(k) (paper: 5). [default 5] */
  reward_constant?: number;
  /** Reward of a failure (paper: −100). [default -100] */
  failure_reward?: number;
  /** |ω_dv| below this counts as a converged step, rad/s (paper: 0.1). [range > 0] [default 0.1] */
  converge_threshold?: number;
  /** Consecutive converged steps that end a trial (paper: 10). [range [1, 1000]] [default 10] */
  converge_steps?: number;
  /** What the return to the limit cycle is worth to the pending action (faithful: terminal). */
  converged_value?: ConvergedValue;
  /** What a trial cut by the step cap is worth (faithful reading so far: terminal). */
  truncation?: Truncation;
  /** How steps on which the agent is not triggered enter the pending transition. */
  untriggered?: Untriggered;
  /** How ω_dv enters the step reward (paper eq. 5: signed). */
  reward_deviation?: RewardDeviation;
  /** With chained drops: one learning episode per trial, or one per drop. */
  chained_episode?: ChainedEpisode;
  /**
   * A second state feature (extension, not in the paper): the duration of the step that just
   * ended, in this many bins (1: no feature, the paper's state). [range [1, 20]] [default 1]
   */
  duration_bins?: number;
  /** Upper edge of the first duration bin, s (shorter steps fall in it). [range > 0] [default 0.4] */
  duration_min?: number;
  /** Width of the middle duration bins, s (the last bin takes every longer step). [range > 0] [default 0.05] */
  duration_step?: number;
  /**
   * Which agent learns (default the paper's table). The table reads the ω_dv grid and the
   * duration bins above; the linear agent reads `linear`. [default table]
   */
  agent_kind?: AgentKind;
  /** The linear agent's features and tiling (used with `AgentKind::Linear`). */
  linear?: LinearParamsInput;
  /**
   * Symmetric trigger (extension, not in the paper): the agent acts when |ω_dv| exceeds
   * `trigger`, so also after the slow steps a step-up causes (false: the paper's ω_dv >
   * trigger). [default false]
   */
  symmetric_trigger?: boolean;
  /**
   * What the action drives (extension): the paper's hip pulse, or a push-off along the
   * trailing leg. The step reward charges action a as a · action_step either way. [default hip_pulse]
   */
  actuator?: Actuator;
  /** Spacing of the push-off actions, N·s (with `Actuator::PushOff`). [range (0, 1]] [default 0.02] */
  push_off_step?: number;
}

/**
 * Learning and exploration parameters of Sarsa(λ) (all dimensionless except `temperature`).
 * 
 * The input form of `SarsaParams`: Missing fields take their defaults; an unknown field throws.
 */
export interface SarsaParamsInput {
  /** Learning rate α, in (0, 1] (default 0.5). [range (0, 1]] [default 0.5] */
  alpha?: number;
  /** Discount factor γ per step, in [0, 1] (default 0.9). [range [0, 1]] [default 0.9] */
  gamma?: number;
  /** Trace decay λ, in [0, 1] (default 0.5). [range [0, 1]] [default 0.5] */
  lambda?: number;
  /**
   * Probability ε of a Boltzmann (exploratory) draw instead of the greedy action, in [0, 1]
   * (default 0.3). [range [0, 1]] [default 0.3]
   */
  epsilon?: number;
  /** Boltzmann temperature T > 0, in units of Q (reward) (default 10). [range > 0] [default 10] */
  temperature?: number;
  /** Eligibility trace kind (default replacing). [default replacing] */
  traces?: TraceKind;
  /** Greedy tie rule (default random). [default random] */
  tie_break?: TieBreak;
}

/**
 * Parameters of the linear agent: which features, and how they are tiled. Tile widths are in
 * each feature's unit; a feature's range `[lo, hi]` (`crate::control::features::Feature::range`)
 * is cut into `⌈(hi − lo)/width⌉` tiles of exactly `width` (the last one reaching past `hi`).
 * 
 * The input form of `LinearParams`: Missing fields take their defaults; an unknown field throws.
 */
export interface LinearParamsInput {
  /**
   * The inputs of the state vector, 1 to 4 of the five (default ω_dv and the step duration, the best
   * pair of the prototype, model notes §9). [default omega_dv,step_duration]
   */
  features?: Feature[];
  /** Number of offset tilings, a power of two from 1 to 64 (default 8); the step size is α/n. [range [1, 64]] [default 8] */
  tilings?: number;
  /** Hash the tile indices into this many weights per action (0: dense, no hashing). [range [0, 16777216]] [default 0] */
  hash_size?: number;
  /** Tile width of ω_dv, rad/s (default 0.6: wider than the table's bin, to generalise). [range > 0] [default 0.6] */
  width_omega_dv?: number;
  /** Tile width of the step duration, s (default 0.2). [range > 0] [default 0.2] */
  width_step_duration?: number;
  /** Tile width of the stance angle, rad (default 0.1). [range > 0] [default 0.1] */
  width_stance_angle?: number;
  /** Tile width of the inter-leg angle, rad (default 0.2). [range > 0] [default 0.2] */
  width_inter_leg_angle?: number;
  /** Tile width of the hip rate, rad/s (default 0.5). [range > 0] [default 0.5] */
  width_hip_rate?: number;
  /**
   * Starting value of Q(s, 0) (no pulse: PD alone) in every state, in reward units (default
   * 0). A value above what a pulse earns makes "no pulse" the greedy action wherever it has
   * not been learnt worse, the linear analogue of the table's `unvisited_zero` rule; 50 (the
   * walk-on value c/(1 − γ)) with `initial_pulse` 20 keeps the promises about twice as often
   * in `biped beyond` (docs/beyond.md). [range [−1000, 1000]] [default 0]
   */
  initial_no_pulse?: number;
  /**
   * Starting value of Q(s, a) for every pulse a ≥ 1, in reward units (default 0; above the
   * returns it is an optimistic start that makes every untried pulse worth a try). [range [−1000, 1000]] [default 0]
   */
  initial_pulse?: number;
}

/**
 * How a trial is set up (the paper's open choices, as named parameters).
 * 
 * The input form of `TrialSetup`: Missing fields take their defaults; an unknown field throws.
 */
export interface TrialSetupInput {
  /** Heel strikes on the level floor before the landing on the lowered floor (open; 2). [range [0, 1000]] [default 2] */
  steps_before_drop?: number;
  /** A trial that neither falls nor converges ends after this many steps (counted as not fallen). [range [1, 100000]] [default 200] */
  max_steps?: number;
  /**
   * In a running simulation that learns online, exploration ε is set to 0 once this many
   * trials have finished (paper: 15 of 20, 130 of 150); 0 keeps exploring. [range ≥ 0] [default 0]
   */
  explore_trials?: number;
  /**
   * Step-downs per trial (paper: 1). With more, each further drop is scheduled at the first
   * heel strike at least a drawn gap after the previous landing, from whatever state the
   * walker is in ("chained drops"). [range [1, 1000]] [default 1]
   */
  drops_per_trial?: number;
  /** Shortest gap between a landing on a lowered floor and the scheduling of the next drop, s. [range [0, 100]] [default 1.5] */
  drop_gap_min?: number;
  /** Longest such gap, s (drawn uniformly in [min, max]). [range [0, 100]] [default 3] */
  drop_gap_max?: number;
  /** Where a trial starts after a trial that did not fall. */
  start?: TrialStart;
  /**
   * Mixed floors (extension): each drawn drop is a step-down or, with probability ½, a
   * step-up of the same height (a negative plan height); false: the paper's step-downs. [default false]
   */
  signed_drops?: boolean;
}

/**
 * One step-down: beyond `position` the floor is `height` lower (the configuration's terrain).
 * 
 * The input form of `StepDown`: Every field is required; an unknown field throws.
 */
export interface StepDownInput {
  /** Position of the edge along the walk (slope frame x), m. */
  position: number;
  /** How much lower the floor is beyond the edge, m (≥ 0). */
  height: number;
}

/**
 * One straight piece of floor, from `start` to the next segment's start.
 * 
 * The input form of `Segment`: Every field is required; an unknown field throws.
 */
export interface SegmentInput {
  /**
   * Where the segment starts along the walk (slope-frame x), m; a point exactly at `start`
   * still belongs to the segment before (as an edge of today's step-downs did).
   */
  start: number;
  /**
   * Height step at `start` relative to where the floor before ends, m (> 0 a step-up, < 0 a
   * step-down; a step-up leaves a vertical face).
   */
  rise: number;
  /** Slope relative to `walker.slope`, rad, positive downhill (the floor falls as x grows). */
  slope: number;
}

/**
 * The end of a trial (in a simulation that ends trials): the tag, then the fields of the core's
 * `TrialSummary` (its serde names, as `trials()` returns them).
 * Declared in TypeScript as `{ type: "trialEnd" } & TrialSummary` (`TRIAL_END_EVENT`).
 */
export type TrialEndEvent = { type: "trialEnd" } & TrialSummary;

/** An event of `Simulation.advance` and `Simulation.lastEvents`, told apart by `type`. */
export type SimEvent = HeelStrikeEvent | FallEvent | TrialEndEvent;

/** One coded value of the core: its name, its stable code and a short description. */
export interface VocabularyEntry {
  name: string;
  code: number;
  description: string;
}

/** What `vocabulary()` returns: each list in code order (code 0 first where it means none). */
export interface Vocabulary {
  controllerMode: VocabularyEntry[];
  agentKind: VocabularyEntry[];
  tieBreak: VocabularyEntry[];
  failureKind: VocabularyEntry[];
  failureCause: VocabularyEntry[];
  trialEnd: VocabularyEntry[];
}
