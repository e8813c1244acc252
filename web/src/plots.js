// The convergence plot: log₁₀ of the metric's Gauss–Newton energy per iteration, on a 2D canvas with
// axes labelled; and the timings per stage as table rows. No solver logic.

export function drawConvergence(canvas, history) {
  // A small plot: a software-backed context (willReadFrequently) draws it in well under a millisecond,
  // where a GPU-backed one goes through the GPU process (~100 ms on SwiftShader).
  const ctx = canvas.getContext('2d', { willReadFrequently: true });
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  const W = canvas.clientWidth || 260, H = canvas.clientHeight || 120;
  if (canvas.width !== W * dpr || canvas.height !== H * dpr) { canvas.width = W * dpr; canvas.height = H * dpr; }
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, W, H);
  ctx.font = '10px system-ui, sans-serif';
  ctx.fillStyle = '#57606a';
  const values = Array.from(history || []).filter((e) => Number.isFinite(e) && e > 0);
  if (values.length < 1) { ctx.fillText('no metric stage in this solve', 8, H / 2); return { points: 0 }; }
  const logs = values.map((e) => Math.log10(e));
  let lo = Math.min(...logs), hi = Math.max(...logs);
  if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
  const L = 40, R = 8, T = 8, B = 22;
  const x = (i) => L + (values.length > 1 ? (i / (values.length - 1)) * (W - L - R) : (W - L - R) / 2);
  const y = (v) => T + (1 - (v - lo) / (hi - lo)) * (H - T - B);
  ctx.strokeStyle = '#d0d7de';
  ctx.beginPath(); ctx.moveTo(L, T); ctx.lineTo(L, H - B); ctx.lineTo(W - R, H - B); ctx.stroke();
  ctx.fillText(`1e${hi.toFixed(1)}`, 2, T + 8);
  ctx.fillText(`1e${lo.toFixed(1)}`, 2, H - B);
  ctx.fillText('0', L - 3, H - 8);
  ctx.fillText(`${values.length - 1}`, W - R - 10, H - 8);
  ctx.fillText('Gauss–Newton iteration', L + 40, H - 8);
  ctx.strokeStyle = '#7b2cbf'; ctx.lineWidth = 1.5;
  ctx.beginPath();
  logs.forEach((v, i) => (i ? ctx.lineTo(x(i), y(v)) : ctx.moveTo(x(i), y(v))));
  ctx.stroke();
  ctx.fillStyle = '#7b2cbf';
  logs.forEach((v, i) => { ctx.beginPath(); ctx.arc(x(i), y(v), 2, 0, 2 * Math.PI); ctx.fill(); });
  return { points: values.length };
}

const kStageOrder = ['load', 'geometry', 'constraints', 'metric', 'connection', 'field', 'parameterization', 'quads', 'total'];
export function timingRows(timings) {
  const keys = Object.keys(timings || {}).sort((a, b) => rank(a) - rank(b));
  return keys.map((k) => [k, `${(1000 * timings[k]).toFixed(timings[k] < 0.1 ? 1 : 0)} ms`]);
}
function rank(k) { const i = kStageOrder.indexOf(k); return i < 0 ? 50 : i; }
