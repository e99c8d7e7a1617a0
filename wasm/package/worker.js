// Learning in a module Web Worker: the package's `biped-wasm/worker` entry.
//
// In a page, `startTraining(request, onMessage)` starts this same file as a module worker. The
// worker owns its own `Simulation`, runs the requested trials one at a time (ε for the first
// `exploreTrials`, then 0, as in the paper), and posts a `trial` message after each trial (its
// summary, P and the greedy policy), the policy JSON (the Q-table, or the linear agent's weights:
// `config.learning.agent_kind` chooses the agent) every `policyInterval` ms, and
// `done` at the end or after `stop()`. The page's thread only receives messages, so its
// animation keeps its frame rate. With `online`, the trials are those of the simulation itself
// walking its configuration's floor in learning mode (restarted after each fall), instead of the
// off-line trials of `trainTrials` (level floor, `trial_drops`). Types: worker.d.ts.
import init, { Simulation } from './biped_wasm.js';

/** Starts a training worker for `request`; `onMessage` receives every message it posts. */
export function startTraining(request, onMessage) {
  const worker = new Worker(new URL(import.meta.url), { type: 'module', name: 'biped-wasm trainer' });
  let finished = false;
  worker.addEventListener('message', (event) => {
    const message = event.data;
    if (message.type === 'done' || message.type === 'error') {
      finished = true;
      worker.terminate();
    }
    onMessage(message);
  });
  worker.addEventListener('error', (event) => {
    if (finished) return;
    finished = true;
    worker.terminate();
    onMessage({ type: 'error', message: `the training worker failed to start: ${event.message ?? 'unknown error'}`, field: null });
  });
  worker.postMessage({ type: 'train', request });
  return {
    /** Asks the worker to finish after the current trial; it then posts `done` with `stopped: true`. */
    stop() { if (!finished) worker.postMessage({ type: 'stop' }); },
    /** Ends the worker at once, without a `done` message. */
    terminate() { finished = true; worker.terminate(); },
  };
}

/** Longest walk one online trial may take, s (the step cap ends a trial long before). */
const MAX_ONLINE_TRIAL = 600;

const inWorker = typeof WorkerGlobalScope !== 'undefined' && globalThis instanceof WorkerGlobalScope;
if (inWorker) {
  let stopRequested = false;
  let running = false;
  // A task boundary without the ≥ 4 ms clamp of nested setTimeout: lets `stop` arrive.
  const channel = new MessageChannel();
  const pending = [];
  channel.port1.onmessage = () => pending.shift()?.();
  const yieldToMessages = () => new Promise((resolve) => { pending.push(resolve); channel.port2.postMessage(null); });

  const post = (message) => globalThis.postMessage(message);
  const fail = (err) => post({ type: 'error', message: String(err && err.message ? err.message : err), field: err?.field ?? null });

  async function train(request) {
    const total = request.trials;
    if (!Number.isInteger(total) || total < 1 || total > 100000) {
      throw Object.assign(new Error(`invalid request \`trials\` = ${total}: must be an integer in 1..=100000`), { field: 'trials' });
    }
    const explore = request.exploreTrials ?? Math.round(0.75 * total);
    if (!Number.isInteger(explore) || explore < 0 || explore > total) {
      throw Object.assign(new Error(`invalid request \`exploreTrials\` = ${explore}: must be an integer in 0..=trials`), { field: 'exploreTrials' });
    }
    const epsilon = request.epsilon ?? 0.3;
    const interval = request.policyInterval ?? 250;
    const online = request.online ?? false;
    if (typeof online !== 'boolean') {
      throw Object.assign(new Error(`invalid request \`online\` = ${online}: must be a boolean`), { field: 'online' });
    }
    await init();
    const sim = new Simulation(online ? { ...request.config, mode: 'learning', restart_after_fall: true } : request.config);
    // Online: walk until the next trial ends (a fall, the return to the gait or the step cap).
    const ended = [];
    const nextTrial = () => {
      for (let t = 0; ended.length === 0; t += 0.25) {
        if (t >= MAX_ONLINE_TRIAL) throw new Error(`no trial ended within ${MAX_ONLINE_TRIAL} s of walking`);
        if (sim.step(0.25) > 0) {
          for (const e of sim.lastEvents()) if (e.type === 'trialEnd') { const { type, ...trial } = e; ended.push(trial); }
        }
      }
      return ended.shift();
    };
    sim.setEpsilon(epsilon); // checks the value before the first trial
    const centres = sim.stateCentres();
    let lastPolicy = performance.now();
    try {
      for (let done = 0; done < total && !stopRequested; done++) {
        sim.setEpsilon(done < explore ? epsilon : 0);
        const trial = online ? nextTrial() : sim.trainTrials(1)[0];
        post({ type: 'trial', trial, done: done + 1, total, greedy: sim.greedyPolicy(), centres });
        if (performance.now() - lastPolicy >= interval) {
          lastPolicy = performance.now();
          post({ type: 'policy', policy: sim.policy(), done: done + 1 });
        }
        await yieldToMessages();
      }
      post({ type: 'done', policy: sim.policy(), pCurve: sim.pCurve(), trials: sim.trials(), stopped: stopRequested });
    } finally {
      sim.free();
    }
  }

  globalThis.addEventListener('message', (event) => {
    const message = event.data;
    if (message?.type === 'stop') {
      stopRequested = true;
    } else if (message?.type === 'train') {
      if (running) { fail(new Error('this worker is already training')); return; }
      running = true;
      train(message.request ?? {}).catch(fail).finally(() => { running = false; });
    } else {
      fail(new Error(`unknown message ${JSON.stringify(message?.type)}: expected "train" or "stop"`));
    }
  });
}
