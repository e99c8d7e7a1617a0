// Types of the `biped-wasm/worker` entry (worker.js). The simulation's own types are generated
// by wasm-bindgen into biped_wasm.d.ts; these describe only the worker's messages.
import type { SimConfigInput, TrialSummary } from './biped_wasm.js';

/** What to train: a configuration for the worker's own simulation and the trial schedule. */
export interface TrainRequest {
  /**
   * The worker's simulation (e.g. `{ trial_drops: [0.036], seed: 1 }`); missing fields take the
   * defaults. `learning.agent_kind` chooses the agent it trains: `"table"` (the default) or `"linear"`.
   */
  config?: SimConfigInput;
  /** Number of learning trials, 1..=100000. */
  trials: number;
  /** Trials that explore with `epsilon` (default: 75 % of `trials`, the paper's schedule); ε = 0 afterwards. */
  exploreTrials?: number;
  /** Exploration probability ε while exploring, in [0, 1] (default 0.3). */
  epsilon?: number;
  /** Least time between two `policy` messages, ms (default 250). */
  policyInterval?: number;
  /**
   * Train online on the configuration's floor (`config.floor`, e.g. `roughFloor(...)`): the
   * simulation walks it in learning mode, restarted on the cycle after each fall, and a trial
   * ends on a fall, on the return to the gait or at the step cap. Default false: the off-line
   * trials of `trainTrials` (a level floor with the `trial_drops`).
   */
  online?: boolean;
}

/** One finished trial, with the greedy policy after it: φ_act (rad) over the ω_dv interval centres (rad/s). */
export interface TrialMessage {
  type: 'trial';
  trial: TrialSummary;
  /** Trials finished so far, and requested. */
  done: number;
  total: number;
  greedy: Float64Array;
  centres: Float64Array;
}

/**
 * The current policy as JSON, for `Simulation.loadPolicy` on a simulation of the same agent kind:
 * a Q-table (format `biped-rl/q-table`) or linear weights (format `biped-rl/linear-weights`).
 */
export interface PolicyMessage {
  type: 'policy';
  policy: string;
  done: number;
}

/** The end of the run: the final policy, P of every trial (paper eq. 6) and the summaries. */
export interface DoneMessage {
  type: 'done';
  policy: string;
  pCurve: Float64Array;
  trials: TrialSummary[];
  /** True when `stop()` ended the run early. */
  stopped: boolean;
}

/** A failure (a bad request or configuration); `field` names the offending parameter when known. */
export interface ErrorMessage {
  type: 'error';
  message: string;
  field: string | null;
}

export type TrainerMessage = TrialMessage | PolicyMessage | DoneMessage | ErrorMessage;

export interface Training {
  /** Asks the worker to finish after the current trial; it then posts `done` with `stopped: true`. */
  stop(): void;
  /** Ends the worker at once, without a `done` message. */
  terminate(): void;
}

/** Starts this module as a module Web Worker that trains `request`; `onMessage` gets every message. */
export function startTraining(request: TrainRequest, onMessage: (message: TrainerMessage) => void): Training;
