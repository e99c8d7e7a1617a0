// Hand-drawn plots: P per trial and the greedy policy φ_act(ω_dv).
import { fitCanvas } from './render.js';

function axes(ctx, box, xr, yr, xlabel, ylabel, xticks, yticks) {
  const { l, t, w, h } = box;
  const X = (x) => l + ((x - xr[0]) / (xr[1] - xr[0])) * w;
  const Y = (y) => t + h - ((y - yr[0]) / (yr[1] - yr[0])) * h;
  ctx.strokeStyle = '#9aa6b4';
  ctx.lineWidth = 1;
  ctx.strokeRect(l, t, w, h);
  ctx.fillStyle = '#5a6675';
  ctx.font = '11px system-ui, sans-serif';
  ctx.textAlign = 'center';
  for (const x of xticks) {
    ctx.fillRect(X(x), t + h, 1, 4);
    ctx.fillText(String(x), X(x), t + h + 15);
  }
  ctx.textAlign = 'right';
  for (const y of yticks) {
    ctx.fillRect(l - 4, Y(y), 4, 1);
    ctx.fillText(String(y), l - 6, Y(y) + 4);
  }
  ctx.textAlign = 'center';
  ctx.fillText(xlabel, l + w / 2, t + h + 28);
  ctx.save();
  ctx.translate(12, t + h / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.fillText(ylabel, 0, 0);
  ctx.restore();
  ctx.textAlign = 'left';
  return { X, Y };
}

function niceTicks(lo, hi, n) {
  const raw = (hi - lo) / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) ?? raw;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9; v += step) out.push(Math.round(v * 1e6) / 1e6);
  return out;
}

/** P per trial (average reward per step). `p`: Float64Array; `fell`: booleans per trial. */
export function drawPCurve(canvas, p, fell, explore) {
  const { ctx, width, height } = fitCanvas(canvas);
  ctx.clearRect(0, 0, width, height);
  const n = Math.max(p.length, 5);
  let lo = -25, hi = 5;
  for (const v of p) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  const box = { l: 44, t: 10, w: width - 56, h: height - 48 };
  const xt = niceTicks(1, n, Math.min(8, n));
  const { X, Y } = axes(ctx, box, [0.5, n + 0.5], [lo, hi], 'trial', 'P', xt, niceTicks(lo, hi, 4));
  ctx.strokeStyle = '#c3cad3';
  ctx.beginPath();
  ctx.moveTo(box.l, Y(0));
  ctx.lineTo(box.l + box.w, Y(0));
  ctx.stroke();
  if (explore > 0 && explore < n) {
    ctx.fillStyle = 'rgba(31,111,235,0.06)';
    ctx.fillRect(box.l, box.t, X(explore + 0.5) - box.l, box.h);
  }
  if (!p.length) return;
  ctx.strokeStyle = '#1f6feb';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  p.forEach((v, i) => (i ? ctx.lineTo(X(i + 1), Y(v)) : ctx.moveTo(X(i + 1), Y(v))));
  ctx.stroke();
  p.forEach((v, i) => {
    ctx.fillStyle = fell[i] ? '#c62828' : '#2e7d32';
    ctx.beginPath();
    ctx.arc(X(i + 1), Y(v), 3, 0, 2 * Math.PI);
    ctx.fill();
  });
}

/** Greedy φ_act (rad) per ω_dv interval centre (rad/s); `marker`: the walker's last ω_dv. */
export function drawPolicy(canvas, centres, policy, trigger, marker) {
  const { ctx, width, height } = fitCanvas(canvas);
  ctx.clearRect(0, 0, width, height);
  const box = { l: 44, t: 10, w: width - 56, h: height - 48 };
  const lo = centres.length ? centres[0] - 0.05 : -2, hi = centres.length ? centres[centres.length - 1] + 0.05 : 2;
  const { X, Y } = axes(ctx, box, [lo, hi], [0, 2.1], 'ω_dv (rad/s)', 'φact (rad)', niceTicks(lo, hi, 8), [0, 0.5, 1, 1.5, 2]);
  ctx.fillStyle = 'rgba(0,0,0,0.05)';
  ctx.fillRect(box.l, box.t, X(trigger) - box.l, box.h);
  const bw = Math.max(1, (X(centres[1] ?? 0.1) - X(centres[0] ?? 0)) * 0.8);
  for (let i = 0; i < centres.length; i++) {
    if (centres[i] <= trigger) continue;
    ctx.fillStyle = '#7b1fa2';
    ctx.fillRect(X(centres[i]) - bw / 2, Y(policy[i]), bw, Y(0) - Y(policy[i]));
  }
  if (Number.isFinite(marker)) {
    ctx.strokeStyle = '#d9731a';
    ctx.setLineDash([3, 3]);
    ctx.beginPath();
    ctx.moveTo(X(Math.min(hi, Math.max(lo, marker))), box.t);
    ctx.lineTo(X(Math.min(hi, Math.max(lo, marker))), box.t + box.h);
    ctx.stroke();
    ctx.setLineDash([]);
  }
}
