// Drawing of the walker, its floor and its footprints on a 2-D canvas (world units: m, rad).
import { DrawIndex as I } from './pkg/biped_wasm.js';

const LEG_COLORS = ['#1f6feb', '#d9731a'];
const FOOT_SPAN = 1.0; // half-angle of the drawn foot arc, rad

/** Sizes a canvas's backing store to its CSS size × devicePixelRatio; returns the 2-D context. */
export function fitCanvas(canvas) {
  const dpr = Math.min(window.devicePixelRatio || 1, 3);
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { ctx, width: w / dpr, height: h / dpr };
}

/** A camera that follows the hip smoothly. */
export class Camera {
  constructor() { this.x = null; }
  follow(hipX, dtWall) {
    if (this.x === null || Math.abs(hipX - this.x) > 3) this.x = hipX;
    const k = 1 - Math.exp(-dtWall * 4);
    this.x += (hipX - this.x) * k;
  }
  reset() { this.x = null; }
}

/**
 * The floor: the core's segments as triples (start x, height just beyond the start, slope), from
 * `Simulation.floorSegments`; level at height 0 before the first. A point at a start belongs to
 * the segment before (as in the core).
 */
export class Floor {
  constructor() { this.segs = new Float64Array(3 * 64); this.n = 0; this.tan = new Float64Array(64); }
  /** Reads the simulation's segments again (when their count changed). */
  read(sim) {
    const n = sim.floorSegmentCount();
    if (3 * n > this.segs.length) { this.segs = new Float64Array(3 * n + 192); this.tan = new Float64Array(n + 64); }
    this.n = sim.floorSegments(this.segs);
    for (let i = 0; i < this.n; i++) this.tan[i] = Math.tan(this.segs[3 * i + 2]);
  }
  clear() { this.n = 0; }
  /** Index of the segment under x (−1 before the first), by bisection. */
  index(x) {
    let lo = 0, hi = this.n;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (this.segs[3 * mid] < x) lo = mid + 1; else hi = mid; }
    return lo - 1;
  }
  /** Height of segment i's line at x, m (i = −1: the level floor at 0). */
  lineAt(i, x) { return i < 0 ? 0 : this.segs[3 * i + 1] - this.tan[i] * (x - this.segs[3 * i]); }
  heightAt(x) { return this.lineAt(this.index(x), x); }
}

/**
 * Draws one frame.
 * s: Float64Array draw state (indexed by DrawIndex); floor: a Floor; marks: footprints
 * [{x, y}]; planned: {x, height} of a step the page will schedule (height > 0 down, < 0 up), or null.
 */
export function drawWalker(canvas, camera, s, floor, marks, planned) {
  const { ctx, width, height } = fitCanvas(canvas);
  const narrow = width < 520;
  const span = narrow ? 1.15 : 1.6; // visible metres
  const scale = width / span;
  const cx = camera.x ?? s[I.HipX];
  const baseY = height * 0.84;
  const X = (x) => (x - cx) * scale + width * 0.42;
  const Y = (y) => baseY - y * scale;
  const x0 = cx - span * 0.45, x1 = cx + span * 0.6;

  ctx.clearRect(0, 0, width, height);

  // Floor: the segments (steps up and down, slopes) as a polyline, filled below.
  ctx.beginPath();
  let i = floor.index(x0);
  ctx.moveTo(X(x0), Y(floor.lineAt(i, x0)));
  const steps = [];
  for (i += 1; i < floor.n && floor.segs[3 * i] < x1; i++) {
    const ex = floor.segs[3 * i], before = floor.lineAt(i - 1, ex), after = floor.segs[3 * i + 1];
    ctx.lineTo(X(ex), Y(before));
    ctx.lineTo(X(ex), Y(after));
    if (Math.abs(after - before) >= 0.0005) steps.push([ex, before, after]);
  }
  ctx.lineTo(X(x1), Y(floor.heightAt(x1)));
  ctx.lineTo(X(x1), height);
  ctx.lineTo(X(x0), height);
  ctx.closePath();
  ctx.fillStyle = '#cfd6df';
  ctx.fill();
  ctx.strokeStyle = '#5f6b7a';
  ctx.lineWidth = 2;
  ctx.stroke();

  // Step labels: −mm down, +mm up (below the lower side of the step).
  ctx.font = '12px system-ui, sans-serif';
  ctx.fillStyle = '#3b4654';
  for (const [ex, before, after] of steps) {
    const mmStep = Math.round((after - before) * 1000);
    ctx.fillText(`${mmStep > 0 ? '+' : '−'}${Math.abs(mmStep)} mm`, X(ex) + 4, Y(Math.min(before, after)) + 16);
  }

  // Distance ticks every 0.25 m.
  ctx.fillStyle = '#8893a1';
  for (let m = Math.ceil(x0 * 4) / 4; m < x1; m += 0.25) {
    const fy = floor.heightAt(m);
    ctx.fillRect(X(m) - 0.5, Y(fy), 1, 6);
    if (Math.round(m * 4) % 2 === 0) ctx.fillText(`${m.toFixed(1)} m`, X(m) + 3, Y(fy) + 30);
  }

  // A scheduled drop (next landing) and a planned edge (page-side).
  if (s[I.PendingDrop] !== 0) {
    const sx = s[I.SwingArcX];
    ctx.setLineDash([5, 4]);
    ctx.strokeStyle = '#c62828';
    ctx.beginPath();
    ctx.moveTo(X(sx - 0.15), Y(s[I.LandingFloorY]));
    ctx.lineTo(X(sx + 0.35), Y(s[I.LandingFloorY]));
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = '#c62828';
    const pending = Math.round(s[I.PendingDrop] * 1000); // > 0: lower, < 0: higher
    ctx.fillText(`next footfall ${pending > 0 ? '−' : '+'}${Math.abs(pending)} mm`, X(sx - 0.1), Y(s[I.LandingFloorY]) + 16);
  }
  if (planned) {
    const fy = floor.heightAt(planned.x);
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = '#c62828';
    ctx.beginPath();
    ctx.moveTo(X(planned.x), Y(fy) - 40);
    ctx.lineTo(X(planned.x), Y(fy - planned.height) + 4);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = '#c62828';
    ctx.fillText(`step-${planned.height >= 0 ? 'down' : 'up'} ${Math.round(Math.abs(planned.height) * 1000)} mm`, X(planned.x) + 4, Y(fy) - 30);
  }

  // Footprints.
  ctx.fillStyle = '#6b7786';
  for (const m of marks) {
    if (m.x < x0 || m.x > x1) continue;
    ctx.fillRect(X(m.x) - 3, Y(m.y) - 1, 6, 3);
  }

  // Legs: physical leg 0 / 1 keep their colours across heel strikes.
  const fallen = s[I.Fallen] > 0;
  const R = s[I.FootRadius];
  const hip = [s[I.HipX], s[I.HipY]];
  const stanceLeg = s[I.StanceLeg] | 0;
  const legs = [
    { arc: [s[I.StanceArcX], s[I.StanceArcY]], stance: true, leg: stanceLeg },
    { arc: [s[I.SwingArcX], s[I.SwingArcY]], stance: false, leg: 1 - stanceLeg },
  ];
  // Draw the swing leg first (behind).
  for (const g of [legs[1], legs[0]]) {
    const color = fallen ? '#b55' : LEG_COLORS[g.leg];
    ctx.strokeStyle = color;
    ctx.lineCap = 'round';
    ctx.lineWidth = g.stance ? 6 : 5;
    ctx.beginPath();
    ctx.moveTo(X(hip[0]), Y(hip[1]));
    ctx.lineTo(X(g.arc[0]), Y(g.arc[1]));
    ctx.stroke();
    // Foot: a circular rocker of radius R about the arc centre, around the leg's downward axis
    // (from the hip through the arc centre: the core's positions, in the slope frame, so that a
    // walker on a sloped segment is drawn as it stands).
    const ax = X(g.arc[0]), ay = Y(g.arc[1]);
    const axis = Math.atan2(ay - Y(hip[1]), ax - X(hip[0]));
    ctx.beginPath();
    ctx.moveTo(ax, ay);
    ctx.arc(ax, ay, R * scale, axis - FOOT_SPAN, axis + FOOT_SPAN);
    ctx.closePath();
    ctx.fillStyle = fallen ? 'rgba(181,85,85,0.18)' : (g.leg ? 'rgba(217,115,26,0.16)' : 'rgba(31,111,235,0.16)');
    ctx.fill();
    ctx.lineWidth = 1.5;
    ctx.stroke();
    ctx.lineWidth = 4;
    ctx.beginPath();
    ctx.arc(ax, ay, R * scale, axis - FOOT_SPAN, axis + FOOT_SPAN);
    ctx.stroke();
  }

  // Contact of the stance foot.
  const cxp = X(s[I.StanceSoleX]), cyp = Y(s[I.StanceSoleY]);
  ctx.fillStyle = fallen ? '#c62828' : '#2e7d32';
  ctx.beginPath();
  ctx.moveTo(cxp, cyp);
  ctx.lineTo(cxp - 6, cyp + 9);
  ctx.lineTo(cxp + 6, cyp + 9);
  ctx.closePath();
  ctx.fill();

  // Hip mass.
  ctx.fillStyle = fallen ? '#c62828' : '#1c2430';
  ctx.beginPath();
  ctx.arc(X(hip[0]), Y(hip[1]), Math.max(6, 0.03 * scale), 0, 2 * Math.PI);
  ctx.fill();

  // Set-point pulse indicator.
  if (s[I.PhiAct] > 0) {
    ctx.fillStyle = '#7b1fa2';
    ctx.font = 'bold 13px system-ui, sans-serif';
    ctx.fillText(`pulse φact = ${s[I.PhiAct].toFixed(1)} rad`, X(hip[0]) + 12, Y(hip[1]) - 10);
  }

  // HUD.
  ctx.font = '13px system-ui, sans-serif';
  ctx.fillStyle = '#3b4654';
  ctx.fillText(`t = ${s[I.Time].toFixed(2)} s   steps ${s[I.Steps]}   ω_dv = ${s[I.OmegaDv].toFixed(2)} rad/s`, 10, 18);
  if (fallen) {
    ctx.fillStyle = '#c62828';
    ctx.font = 'bold 15px system-ui, sans-serif';
    ctx.fillText('FALLEN', 10, 38);
  }
}
