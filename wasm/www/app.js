// The biped-rl demo: a walker simulated in WebAssembly, drawn in real time, learning in a Web
// Worker (the package's `biped-wasm/worker` entry). No network beyond this page's own files; no
// libraries.
import init, { Simulation, DrawIndex as I, roughFloor, vocabulary } from './pkg/biped_wasm.js';
import { startTraining } from './pkg/worker.js';
import { Camera, Floor, drawWalker } from './render.js';
import { drawPCurve, drawPolicy } from './plots.js';
import { ClipRecorder, clipType } from './record.js';

const $ = (id) => document.getElementById(id);
const ui = {
  canvas: $('walker'), status: $('status'), detail: $('detail'), play: $('play'), speed: $('speed'),
  reset: $('reset'), autorestart: $('autorestart'), policySource: $('policy-source'), walker: $('walker-choice'), modeNote: $('mode-note'),
  kp: $('kp'), kd: $('kd'), phid: $('phid'), drop: $('drop'), ahead: $('ahead'),
  stepdown: $('stepdown'), stepdownNow: $('stepdown-now'), trials: $('trials'), learn: $('learn'),
  learnStop: $('learn-stop'), convergedValue: $('converged-value'), agentKind: $('agent-kind'), seed: $('seed'),
  agentNote: $('agent-note'), floorKind: $('floor-kind'), stepsControls: $('steps-controls'),
  roughControls: $('rough-controls'), roughH: $('rough-h'), roughS: $('rough-s'), floorSeed: $('floor-seed'),
  floorNew: $('floor-new'), floorNote: $('floor-note'), pplot: $('pplot'), pSummary: $('p-summary'), policyplot: $('policyplot'),
  policySummary: $('policy-summary'), readout: $('readout'), record: $('record'), clip: $('clip'),
  clipStatus: $('clip-status'),
};

// The core's description of a coded value (its name when the core has none), e.g. "fell forward".
let texts = null;
function describe(list, name) {
  texts ??= vocabulary();
  return texts[list].find((v) => v.name === name)?.description ?? name;
}
const capitalised = (text) => text.charAt(0).toUpperCase() + text.slice(1);
const RECOVERED_STEPS = 4; // heel strikes after the landing with the last |ω_dv| < 0.1 rad/s
const RESTART_AFTER = 2.0; // s of wall time lying fallen before standing up again
const PLOT_INTERVAL = 100; // ms between two redraws of the plots while the worker trains
// The rough floor: segments from ROUGH_START over ROUGH_LENGTH m, each ROUGH_SEGMENT m long.
const ROUGH_START = 0.5, ROUGH_LENGTH = 300, ROUGH_SEGMENT = [0.2, 0.6];

const app = {
  // page: the policy JSON learned in this page, of the agent kind pageKind ('table' or 'linear').
  display: null, training: null, page: null, pageKind: 'table', request: null,
  // The configuration's floor (`floor`: the core's segments; empty for the step choices).
  floorSegments: [],
  // The walkers the page shows: the study's recommended variant (the default when the build shipped
  // it) and the paper's walker read faithfully, each with its configuration and shipped policy.
  walkers: { recommended: { config: null, policy: null }, paper: { config: {}, policy: null } }, mode: 'pd', playing: true,
  pCurve: [], trials: [], greedy: null, centres: null, plotsDirty: true, lastPlot: 0,
  state: null, floor: new Floor(), marks: [], planned: null,
  camera: new Camera(), drop: null, outcome: '', rough: { steps: 0 }, fallenFor: 0, nominal: null,
  learning: false, learnTotal: 20, explore: 15, runs: 0, lastOmega: NaN, ready: false, lastReadout: 0,
  error: null,
};

function setStatus(text, outcome = '', detail = '') {
  ui.status.textContent = text;
  ui.status.dataset.outcome = outcome;
  ui.detail.textContent = detail;
  app.outcome = outcome;
}

function walker() { return app.walkers[ui.walker.value]; }

function shippedPolicy() { return walker().policy; }

/// The displayed walk's configuration: the walker's, with the page's PD gains.
function displayConfig() {
  return { ...walker().config, pd: { ...walker().config.pd, ...pdConfig() }, floor: app.floorSegments };
}

/// The floor choice: 'down' (the paper's step-downs), 'up' or 'rough'.
function floorKind() { return ui.floorKind.value; }

/// Puts gains on the sliders.
function showGains(pd) {
  for (const [el, out, digits, v] of [[ui.kp, 'kp-out', 1, pd.kp], [ui.kd, 'kd-out', 2, pd.kd], [ui.phid, 'phid-out', 2, pd.phi_d]]) {
    el.value = String(v);
    $(out).textContent = Number(el.value).toFixed(digits);
  }
}

function pdConfig() {
  return { kp: Number(ui.kp.value), kd: Number(ui.kd.value), phi_d: Number(ui.phid.value) };
}

function mm(h) { return Math.round(h * 1000); }

// ---- Events of the displayed walk: footprints, the step-down story, falls and recoveries ----

function onHeelStrike(e) {
  app.marks.push({ x: e.contactX, y: e.contactY });
  if (app.marks.length > 80) app.marks.shift();
  app.lastOmega = e.omegaDv;
  if (floorKind() === 'rough') {
    app.rough.steps += 1;
    if (app.rough.steps % 5 === 0 || app.outcome !== 'walking') {
      setStatus(`Walking the rough floor: ${app.rough.steps} steps, x = ${e.hipX.toFixed(2)} m`, 'walking',
        `Steps within ±${ui.roughH.value} mm every ${ROUGH_SEGMENT[0]}–${ROUGH_SEGMENT[1]} m` +
        `${Number(ui.roughS.value) > 0 ? `, slopes within ±${ui.roughS.value} rad` : ''}; ω_dv = ${e.omegaDv.toFixed(2)} rad/s.`);
    }
  } else if (Math.abs(e.drop) > 0.0005) {
    app.drop = { time: e.time, height: e.drop, omega: e.omegaDv, pulses: [], after: 0 };
    setStatus(`Landed ${mm(Math.abs(e.drop))} mm ${e.drop > 0 ? 'lower' : 'higher'}: ω_dv = ${e.omegaDv.toFixed(2)} rad/s`, '',
      e.phiAct > 0 ? `The controller answers with a φ_act = ${e.phiAct.toFixed(1)} rad set-point pulse.` :
        (app.mode === 'pd' ? 'PD alone: no pulse.' : 'No pulse chosen.'));
  } else if (app.drop) {
    app.drop.after += 1;
  }
  if (app.drop && e.phiAct > 0) app.drop.pulses.push(e.phiAct);
  if (app.drop && app.drop.after >= RECOVERED_STEPS && Math.abs(e.omegaDv) < 0.1) {
    const d = app.drop;
    const text = d.pulses.length
      ? `Recovered: φ_act = ${d.pulses[0].toFixed(1)} rad pulse after the drop`
      : `Recovered with PD alone: ${mm(Math.abs(d.height))} mm is within its tolerance`;
    const more = d.pulses.length > 1 ? ` (then ${d.pulses.slice(1).map((p) => p.toFixed(1)).join(', ')} rad)` : '';
    setStatus(text + more, 'recovered',
      `${stepName(d.height)}, ω_dv = ${d.omega.toFixed(2)} rad/s after the landing; back on the gait ` +
      `(|ω_dv| < 0.1 rad/s) ${d.after} steps later.`);
    app.drop = null;
  }
  // A page-planned step-down: schedule it for the first footfall beyond its position.
  if (app.planned && app.planned.x <= e.contactX + (app.nominal?.stepLength ?? 0.16)) schedulePlanned();
}

function onFall(e) {
  const kind = capitalised(describe('failureKind', e.kind));
  const cause = describe('failureCause', e.cause);
  if (app.drop) {
    const d = app.drop;
    const pulse = d.pulses.length ? `the φ_act = ${d.pulses.join(', ')} rad pulse was not enough` :
      (app.mode === 'pd' ? 'PD alone' : 'no pulse was chosen');
    setStatus(`${kind} ${(e.time - d.time).toFixed(2)} s after a ${stepName(d.height)}`, 'fell',
      `ω_dv = ${d.omega.toFixed(2)} rad/s after the landing, ${pulse}; ${cause}.`);
  } else if (floorKind() === 'rough') {
    setStatus(`${kind} after ${app.rough.steps} steps on the rough floor (±${ui.roughH.value} mm)`, 'fell',
      `At x = ${app.state[I.HipX].toFixed(2)} m, t = ${e.time.toFixed(2)} s; ${cause}.`);
  } else {
    setStatus(`${kind} at t = ${e.time.toFixed(2)} s`, 'fell', `${cause}.`);
  }
  app.drop = null;
  app.fallenFor = 0;
}

function handleEvents(events) {
  for (const e of events) {
    if (e.type === 'heelStrike') onHeelStrike(e);
    else if (e.type === 'fall') onFall(e);
  }
}

/// "a 36 mm step-down" / "a 5 mm step-up" for a drop `h` (m, < 0: a step up).
function stepName(h) { return `${mm(Math.abs(h))} mm step-${h >= 0 ? 'down' : 'up'}`; }

/// The floor under the next landing foot steps by the height slider: down or up by the floor choice.
function scheduleStep(h) {
  app.display.scheduleFloorStep(floorKind() === 'up' ? h : -h);
}

function schedulePlanned() {
  const p = app.planned;
  app.planned = null;
  try {
    scheduleStep(p.height);
  } catch (err) {
    showError(err);
  }
}

/// Builds the chosen floor: none for the step choices (steps come from the buttons), or a seeded
/// rough floor of the core (`roughFloor`) in the configuration; the walk restarts on it.
function applyFloor() {
  const kind = floorKind();
  ui.stepsControls.hidden = kind === 'rough';
  ui.roughControls.hidden = kind !== 'rough';
  ui.stepdown.textContent = kind === 'up' ? 'Step up there' : 'Step down there';
  let segments = [];
  if (kind === 'rough') {
    const seed = Math.round(Number(ui.floorSeed.value));
    try {
      segments = roughFloor(ROUGH_START, ROUGH_LENGTH, Number(ui.roughH.value) / 1000, ROUGH_SEGMENT[0], ROUGH_SEGMENT[1],
        Number(ui.roughS.value), seed);
    } catch (err) {
      showError(err);
      return;
    }
  }
  try {
    app.display.reconfigure({ floor: segments }, true);
  } catch (err) {
    showError(err);
    return;
  }
  app.floorSegments = segments;
  restartWalk();
  ui.floorNote.textContent = kind === 'rough'
    ? `${segments.length} segments over ${ROUGH_LENGTH} m from x = ${ROUGH_START} m, drawn by the core from floor seed ${ui.floorSeed.value}; learning trains on this floor.`
    : `A level floor; the buttons step it ${kind === 'up' ? 'up' : 'down'} by the height above.`;
  setStatus(kind === 'rough' ? 'A new rough floor: walking on.' : `Floor: ${ui.floorKind.selectedOptions[0].textContent}.`);
}

// ---- Simulation lifecycle ----

function showError(err) {
  const field = err && err.field ? ` (field: ${err.field})` : '';
  setStatus(`Error: ${err && err.message ? err.message : err}${field}`, 'error');
  console.warn(err);
}

function restartWalk() {
  app.display.reset(true);
  app.marks = [];
  app.camera.reset();
  app.drop = null;
  app.planned = null;
  app.fallenFor = 0;
  app.lastOmega = NaN;
  app.floor.clear();
  app.rough = { steps: 0 };
}

/// Gives the displayed walk the agent `kind` names (a policy fits only an agent of its own
/// kind); when it changes, the walk restarts.
function useAgentKind(kind) {
  if (app.display.config().learning.agent_kind === kind) return;
  app.display.reconfigure({ learning: { agent_kind: kind } }, false);
  restartWalk();
}

/// Loads the policy `json` of an agent of `kind` into the displayed walk.
function loadDisplayPolicy(json, kind) {
  useAgentKind(kind);
  app.display.loadPolicy(json);
}

/// The core's description of the chosen agent, with the linear agent's features and tilings.
function showAgent() {
  const kind = ui.agentKind.value;
  let note = `${capitalised(describe('agentKind', kind))}.`;
  if (kind === 'linear') {
    const linear = app.display.config().learning.linear;
    note += ` Features ${linear.features.join(', ')}; ${linear.tilings} tilings.`;
  }
  ui.agentNote.textContent = note;
}

function applyPolicy() {
  const src = ui.policySource.value;
  let json = null, kind = 'table', note = '';
  if (app.mode === 'learning') {
    json = app.page;
    kind = app.pageKind;
    note = app.learning
      ? 'Trials run in a Web Worker; the walker uses its latest greedy policy.'
      : (app.page ? 'Learning finished: the walker uses the policy learned in this page.' : 'Press “Learn from scratch”.');
  } else if (app.mode === 'learned') {
    json = src === 'shipped' ? shippedPolicy() : app.page;
    kind = src === 'shipped' ? 'table' : app.pageKind;
    if (!json && src === 'shipped') note = 'No shipped policy (built with --no-policy): train one in Learning mode.';
    else if (!json) note = 'No policy learned in this page yet: switch to Learning.';
    else if (src === 'page') note = `Greedy policy learned in this page (${app.pageKind} agent).`;
    else if (ui.walker.value === 'recommended') note = 'Greedy policy trained at build time for the recommended variant (it walks the test scenario and every step-down of 1–40 mm).';
    else note = 'Greedy policy trained at build time (Fig. 9 protocol, best of 20).';
  } else {
    note = 'PD alone: τ = kp (φ_d − φ_r) − kd φ_r′, no pulses.';
  }
  ui.modeNote.textContent = note;
  try {
    if (json) loadDisplayPolicy(json, kind);
    app.display.setMode(app.mode === 'pd' || !json ? 'pd' : 'learned');
  } catch (err) {
    showError(err);
  }
  drawPlots();
}

function setMode(mode) {
  app.mode = mode;
  if (mode === 'learning') {
    ui.policySource.value = 'page';
    if (!app.learning && !app.page) startLearning();
  }
  applyPolicy();
}

/// Shows another walker: its gains on the sliders, a new simulation, its shipped policy.
function switchWalker() {
  app.training?.terminate();
  app.training = null;
  app.learning = false;
  app.page = null;
  app.pageKind = 'table';
  showGains(walker().config.pd);
  let next;
  try {
    next = new Simulation(displayConfig());
  } catch (err) {
    showError(err);
    return;
  }
  app.display.free();
  app.display = next;
  app.nominal = app.display.nominal();
  restartWalk();
  setStatus(`${ui.walker.selectedOptions[0].textContent}: ω*_st = ${app.nominal.omegaSt.toFixed(3)} rad/s, ` +
    `${app.nominal.speed.toFixed(3)} m/s.`);
  applyPolicy();
}

function reconfigure() {
  const pd = pdConfig();
  try {
    app.display.reconfigure({ pd }, true);
  } catch (err) {
    showError(err);
    return;
  }
  app.nominal = app.display.nominal();
  restartWalk();
  setStatus(`New gains: ω*_st = ${app.nominal.omegaSt.toFixed(3)} rad/s, step ${app.nominal.stepLength.toFixed(3)} m, ` +
    `${app.nominal.speed.toFixed(3)} m/s`);
  applyPolicy();
}

// ---- Learning in a Web Worker: it owns its simulation and streams P, the greedy policy and the
// Q-table; this thread only draws ----

function startLearning() {
  const n = Math.max(5, Math.min(500, Math.round(Number(ui.trials.value) || 20)));
  app.training?.terminate();
  app.learnTotal = n;
  app.explore = Math.round(0.75 * n);
  app.runs += 1;
  const seed = Math.round(Number(ui.seed.value));
  if (!(Number.isInteger(seed) && seed >= 1 && seed <= 1e6)) {
    showError(Object.assign(new Error(`the seed must be an integer in 1..1000000, not ${ui.seed.value}`), { field: 'seed' }));
    return;
  }
  app.pCurve = [];
  app.trials = [];
  app.plotsDirty = true;
  // The displayed walker, trained on one drop per trial from the cycle (the paper's Fig. 8), by
  // the chosen agent.
  // On step-ups and rough floors the worker learns online, walking that floor from the start
  // of the walk in every trial: a step-up of the chosen height 1 m ahead, or the rough floor.
  const base = displayConfig();
  const kind = floorKind();
  const online = kind !== 'down';
  const config = {
    ...base, trial_drops: online ? [] : [Number(ui.drop.value) / 1000 || 0.036], seed,
    learning: { ...base.learning, converged_value: ui.convergedValue.value, agent_kind: ui.agentKind.value },
    trial: { ...base.trial, drops_per_trial: 1, start: 'on_cycle' },
    floor: kind === 'up' ? [{ start: 1, rise: Number(ui.drop.value) / 1000, slope: 0 }] : app.floorSegments,
  };
  app.page = null;
  app.pageKind = ui.agentKind.value;
  app.request = { config, trials: n, exploreTrials: app.explore, epsilon: 0.3, online };
  app.training = startTraining(app.request, onTrainerMessage);
  app.learning = true;
  ui.learn.disabled = true;
  ui.learnStop.disabled = false;
  applyPolicy();
}

function stopLearning() {
  app.training?.stop();
}

function finishLearning() {
  app.training = null;
  app.learning = false;
  ui.learn.disabled = false;
  ui.learnStop.disabled = true;
  applyPolicy();
}

function usePagePolicy(json) {
  app.page = json;
  if (app.mode === 'learning' || (app.mode === 'learned' && ui.policySource.value === 'page')) {
    try { loadDisplayPolicy(json, app.pageKind); app.display.setMode('learned'); } catch (err) { showError(err); }
  }
}

function onTrainerMessage(m) {
  if (m.type === 'trial') {
    app.pCurve.push(m.trial.average_reward);
    app.trials.push(m.trial);
    app.greedy = m.greedy;
    app.centres = m.centres;
    app.plotsDirty = true;
  } else if (m.type === 'policy') {
    usePagePolicy(m.policy);
  } else if (m.type === 'done') {
    app.pCurve = Array.from(m.pCurve);
    app.trials = m.trials;
    app.plotsDirty = true;
    usePagePolicy(m.policy);
    finishLearning();
  } else if (m.type === 'error') {
    showError(Object.assign(new Error(m.message), { field: m.field }));
    finishLearning();
  }
}

function drawPlots() {
  if (!app.display) return;
  app.plotsDirty = false;
  const p = app.pCurve;
  const trials = app.trials;
  drawPCurve(ui.pplot, p, trials.map((t) => t.failure !== null), app.explore);
  if (p.length) {
    const k = Math.min(5, p.length);
    const mean = (a) => a.reduce((s, v) => s + v, 0) / a.length;
    const fell = trials.filter((t) => t.failure !== null).length;
    ui.pSummary.textContent = `P per trial: first ${k} mean ${mean(p.slice(0, k)).toFixed(1)}, ` +
      `last ${k} mean ${mean(p.slice(-k)).toFixed(1)} (trial ${p.length}/${app.learnTotal}, ` +
      `${fell} fell; red = fell, green = recovered; shaded = exploring).`;
    ui.pSummary.dataset.first = String(mean(p.slice(0, k)));
    ui.pSummary.dataset.last = String(mean(p.slice(-k)));
    ui.pSummary.dataset.trials = String(p.length);
  }
  // The display's policy (the one the walker uses); while learning, the worker's latest greedy one.
  const streamed = app.learning && app.greedy;
  let centres = streamed ? app.centres : app.display.stateCentres();
  let policy = streamed ? app.greedy : app.display.greedyPolicy();
  // With the step-duration feature the policy has one block of ω_dv intervals per duration bin:
  // show the block of steps as long as the nominal gait's.
  const bins = app.display.config().learning.duration_bins;
  if (bins > 1 && policy.length === centres.length && policy.length % bins === 0) {
    const n = policy.length / bins, b = app.display.durationBin(app.nominal.period);
    centres = centres.slice(b * n, (b + 1) * n);
    policy = policy.slice(b * n, (b + 1) * n);
  }
  const trigger = app.display.config().learning.trigger;
  drawPolicy(ui.policyplot, centres, policy, trigger, app.lastOmega);
  const active = app.display.mode === 'learned';
  const first = centres.findIndex((c, i) => c > trigger && policy[i] > 0);
  ui.policySummary.textContent = active
    ? `Greedy policy in use: pulse φ_act over ω_dv (acts above ${trigger} rad/s)` +
      (first >= 0 ? `; first pulse at ω_dv ≈ ${centres[first].toFixed(2)} rad/s.` : '; no pulses yet.') +
      ' Dashed: the walker’s last ω_dv.'
    : 'Greedy policy: none in use (PD mode).';
}

// ---- Readout ----

function readout() {
  const s = app.state, n = app.nominal;
  const rows = [
    ['time', `${s[I.Time].toFixed(2)} s`],
    ['hip angle φ_r', `${s[I.HipAngle].toFixed(3)} rad`],
    ['hip torque', `${s[I.HipTorque].toFixed(2)} N·m`],
    ['ω_dv (last step)', `${s[I.OmegaDv].toFixed(3)} rad/s`],
    ['pulse φ_act', `${s[I.PhiAct].toFixed(1)} rad`],
    ['energy', `${app.display.energy.toFixed(3)} J`],
    ['nominal ω*_st', `${n.omegaSt.toFixed(4)} rad/s`],
    ['period, step', `${n.period.toFixed(3)} s, ${n.stepLength.toFixed(3)} m`],
    ['speed', `${n.speed.toFixed(3)} m/s`],
    ['Floquet |λ|', n.floquetModuli.map((m) => m.toFixed(3)).join(', ')],
  ];
  const frag = document.createDocumentFragment();
  for (const [k, v] of rows) {
    const dt = document.createElement('dt');
    dt.textContent = k;
    const dd = document.createElement('dd');
    dd.textContent = v;
    frag.append(dt, dd);
  }
  ui.readout.replaceChildren(frag);
}

// ---- Frame loop ----

let last = performance.now();
function frame(now) {
  const dtWall = Math.min(0.1, Math.max(0, (now - last) / 1000));
  last = now;
  try {
    // `step` builds no event array; most frames have no event to read.
    if (app.playing && app.display.step(Math.min(0.4, dtWall * Number(ui.speed.value))) > 0) {
      handleEvents(app.display.lastEvents());
    }
    app.display.drawState(app.state);
    if (app.display.floorSegmentCount() !== app.floor.n) app.floor.read(app.display);
  } catch (err) {
    showError(err);
    setPlaying(false);
  }
  const s = app.state;
  if (s[I.Fallen] > 0 && app.playing) {
    app.fallenFor += dtWall;
    if (ui.autorestart.checked && app.fallenFor > RESTART_AFTER) restartWalk();
  }
  app.camera.follow(s[I.HipX], dtWall);
  const planned = app.planned ? { x: app.planned.x, height: app.planned.up ? -app.planned.height : app.planned.height } : null;
  drawWalker(ui.canvas, app.camera, s, app.floor, app.marks, planned);
  // At most once per frame, however many trials arrived; while the worker streams trials, ten
  // times a second (the walker's frames come first).
  if (app.plotsDirty && (!app.learning || now - app.lastPlot > PLOT_INTERVAL)) {
    app.lastPlot = now;
    drawPlots();
  }
  if (now - app.lastReadout > 250) {
    app.lastReadout = now;
    readout();
  }
  requestAnimationFrame(frame);
}

function setPlaying(on) {
  app.playing = on;
  ui.play.textContent = on ? 'Pause' : 'Play';
  ui.play.setAttribute('aria-pressed', String(on));
}

// ---- Clips of the walk (MediaRecorder) ----

const CLIP_SECONDS = 10;

function bindRecording() {
  if (clipType() === null) {
    ui.record.disabled = true;
    ui.clipStatus.textContent = 'This browser cannot record a canvas (no MediaRecorder with WebM).';
    return;
  }
  const recorder = new ClipRecorder(ui.canvas, { fps: 30, maxSeconds: CLIP_SECONDS });
  const idle = () => { ui.record.textContent = 'Record a clip'; ui.record.setAttribute('aria-pressed', 'false'); };
  ui.record.addEventListener('click', async () => {
    if (recorder.recording) { recorder.stop(); return; }
    if (app.clipUrl) URL.revokeObjectURL(app.clipUrl);
    app.clip = null;
    ui.clip.hidden = true;
    ui.record.textContent = 'Stop recording';
    ui.record.setAttribute('aria-pressed', 'true');
    ui.clipStatus.textContent = `Recording (up to ${CLIP_SECONDS} s)…`;
    try {
      const blob = await recorder.start();
      app.clip = blob;
      app.clipUrl = URL.createObjectURL(blob);
      ui.clip.href = app.clipUrl;
      ui.clip.hidden = false;
      ui.clip.textContent = `Download the clip (${Math.max(1, Math.round(blob.size / 1024))} KB WebM)`;
      ui.clipStatus.textContent = '';
    } catch (err) {
      ui.clipStatus.textContent = `Recording failed: ${err.message ?? err}`;
    } finally {
      idle();
    }
  });
}

// ---- Wiring ----

function bind() {
  bindRecording();
  ui.play.addEventListener('click', () => setPlaying(!app.playing));
  ui.reset.addEventListener('click', () => { restartWalk(); setStatus('Reset: walking on the nominal gait.'); });
  document.addEventListener('keydown', (e) => {
    if (e.code !== 'Space' && e.key !== ' ') return;
    const t = e.target;
    const tag = t && t.tagName;
    const type = t && t.type;
    const native = tag === 'BUTTON' || tag === 'SELECT' || tag === 'TEXTAREA' ||
      (tag === 'INPUT' && type !== 'range');
    if (native) return; // Space already means "press"/"toggle" there.
    e.preventDefault();
    setPlaying(!app.playing);
  });
  for (const r of document.querySelectorAll('input[name="mode"]')) {
    r.addEventListener('change', () => r.checked && setMode(r.value));
  }
  ui.policySource.addEventListener('change', applyPolicy);
  ui.walker.addEventListener('change', switchWalker);
  const sliders = [[ui.kp, 'kp-out', 1], [ui.kd, 'kd-out', 2], [ui.phid, 'phid-out', 2], [ui.drop, 'drop-out', 0], [ui.ahead, 'ahead-out', 2],
    [ui.roughH, 'rough-h-out', 1], [ui.roughS, 'rough-s-out', 3]];
  for (const [el, out, digits] of sliders) {
    el.addEventListener('input', () => { $(out).textContent = Number(el.value).toFixed(digits); });
  }
  for (const el of [ui.kp, ui.kd, ui.phid]) el.addEventListener('change', reconfigure);
  ui.stepdown.addEventListener('click', () => {
    const h = Number(ui.drop.value) / 1000;
    if (!(h > 0)) { setStatus('Set a step height above 0 mm first.'); return; }
    app.planned = { x: app.state[I.HipX] + Number(ui.ahead.value), height: h, up: floorKind() === 'up' };
    setStatus(`${capitalised(stepName(app.planned.up ? -h : h))} planned at x = ${app.planned.x.toFixed(2)} m.`);
    if (app.planned.x <= app.state[I.StanceSoleX] + (app.nominal?.stepLength ?? 0.16)) schedulePlanned();
  });
  ui.stepdownNow.addEventListener('click', () => {
    const h = Number(ui.drop.value) / 1000;
    if (!(h > 0)) { setStatus('Set a step height above 0 mm first.'); return; }
    app.planned = null;
    try {
      scheduleStep(h);
      setStatus(`The floor under the next footfall ${floorKind() === 'up' ? 'rises' : 'drops'} by ${mm(h)} mm.`);
    } catch (err) { showError(err); }
  });
  ui.learn.addEventListener('click', () => {
    if (app.mode !== 'learning') {
      $('mode-learning').checked = true;
      app.mode = 'learning';
      ui.policySource.value = 'page';
    }
    startLearning();
  });
  ui.learnStop.addEventListener('click', stopLearning);
  ui.agentKind.addEventListener('change', showAgent);
  ui.floorKind.addEventListener('change', applyFloor);
  for (const el of [ui.roughH, ui.roughS, ui.floorSeed]) el.addEventListener('change', applyFloor);
  ui.floorNew.addEventListener('click', () => { ui.floorSeed.value = String(Math.round(Number(ui.floorSeed.value) || 0) + 1); applyFloor(); });
  new ResizeObserver(() => { app.plotsDirty = true; }).observe(ui.pplot);
}

async function main() {
  try {
    await init();
  } catch (err) {
    setStatus(`This browser could not start the WebAssembly module: ${err}`, 'error');
    return;
  }
  const text = async (name) => {
    try {
      const res = await fetch(`./${name}`);
      return res.ok ? await res.text() : null;
    } catch {
      return null;
    }
  };
  const [paperPolicy, recommendedConfig, recommendedPolicy] =
    await Promise.all([text('policy.json'), text('recommended.json'), text('policy_recommended.json')]);
  app.walkers.paper.policy = paperPolicy;
  app.walkers.paper.config = { pd: Simulation.defaultConfig().pd };
  if (recommendedConfig && recommendedPolicy) {
    app.walkers.recommended = { config: JSON.parse(recommendedConfig), policy: recommendedPolicy };
  } else {
    ui.walker.querySelector('option[value="recommended"]').disabled = true;
    ui.walker.value = 'paper';
  }
  if (!shippedPolicy()) ui.policySource.value = 'page';
  showGains(walker().config.pd);
  app.display = new Simulation(displayConfig());
  app.nominal = app.display.nominal();
  app.state = new Float64Array(Simulation.drawStateLength());
  bind();
  showAgent();
  const checked = document.querySelector('input[name="mode"]:checked');
  setMode(checked ? checked.value : 'pd');
  setStatus(`Walking on the nominal gait: ω*_st = ${app.nominal.omegaSt.toFixed(3)} rad/s, ` +
    `${app.nominal.speed.toFixed(3)} m/s. Try a ${ui.drop.value} mm step-down.`);
  app.ready = true;
  requestAnimationFrame((t) => { last = t; frame(t); });
}

// A read-only hook for the end-to-end test and the curious (see the console).
window.bipedDemo = {
  get ready() { return app.ready; },
  get outcome() { return app.outcome; },
  get mode() { return app.mode; },
  get learning() { return app.learning; },
  get time() { return app.state ? app.state[I.Time] : 0; },
  get hasShippedPolicy() { return shippedPolicy() !== null; },
  get walker() { return ui.walker.value; },
  get config() { return app.display.config(); },
  get learnTotal() { return app.learnTotal; },
  /** The last request sent to the training worker (configuration, trials, schedule). */
  get request() { return app.request; },
  /** The agent kind of the policy learned in this page, and of the displayed walk's agent. */
  get pageKind() { return app.pageKind; },
  /** The policy JSON learned in this page (null before a run ends or streams one). */
  get pagePolicy() { return app.page; },
  get agentKind() { return app.display.config().learning.agent_kind; },
  /** The floor choice, the configuration's segments, and how many segments the page has drawn from. */
  get floorKind() { return floorKind(); },
  get floorSegments() { return app.floorSegments; },
  get floorDrawn() { return app.floor.n; },
  /** Heel strikes on the rough floor since the walk (re)started. */
  get roughSteps() { return app.rough.steps; },
  pCurve: () => app.pCurve.slice(),
  /** The last recorded clip: its size (bytes), type and first bytes, or null. */
  async clip() {
    if (!app.clip) return null;
    const head = new Uint8Array(await app.clip.slice(0, 4).arrayBuffer());
    return { size: app.clip.size, type: app.clip.type, head: Array.from(head) };
  },
};

main();
