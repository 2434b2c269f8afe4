// A line chart against the motion coordinate on a <canvas>, linked to the slider: a cursor
// at the slider's coordinate, dead points (a red dashed line: where the force analysis reports a
// dead point, or between two steps where the actuator's rate ratio changes sign, at the
// interpolated zero) and the steps that could not be assembled (grey bands). Curves are
// broken at values that were not computed (NaN) and across a dead point.
"use strict";

const DyadCharts = (() => {
  function niceTicks(lo, hi, count = 5) {
    const span = hi - lo || 1, raw = span / count, mag = 10 ** Math.floor(Math.log10(raw));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) ?? raw;
    const ticks = [];
    for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) ticks.push(Math.abs(t) < step * 1e-9 ? 0 : t);
    return ticks;
  }

  /// chart: {x (Float64Array of the coordinate, display units), series: [{values, colour,
  /// dash, label}], step, cursor ({x, values} or undefined), failed (bool per step), deadMarks (x positions), yLabel, xLabel}
  function draw(canvas, chart) {
    // The CSS size is read once (reading it at every redraw would force a layout).
    const ratio = window.devicePixelRatio || 1;
    if (!canvas.dataset.width) {
      canvas.dataset.width = String(canvas.clientWidth || canvas.width);
      canvas.dataset.height = String(canvas.clientHeight || canvas.height);
    }
    const width = Number(canvas.dataset.width), height = Number(canvas.dataset.height);
    if (canvas.width !== width * ratio) canvas.width = width * ratio;
    if (canvas.height !== height * ratio) canvas.height = height * ratio;
    const g = canvas.getContext("2d");
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    g.clearRect(0, 0, width, height);
    const left = 62, right = 10, top = 10, bottom = 30;
    const xs = chart.x;
    const n = xs.length;
    if (n === 0) return null;
    let x0 = Math.min(...xs), x1 = Math.max(...xs);
    if (x0 === x1) { x0 -= 1; x1 += 1; }
    let y0 = Infinity, y1 = -Infinity;
    for (const s of chart.series) for (const v of s.values) if (Number.isFinite(v)) { y0 = Math.min(y0, v); y1 = Math.max(y1, v); }
    if (!Number.isFinite(y0)) { y0 = -1; y1 = 1; }
    if (y0 === y1) { y0 -= Math.abs(y0) * 0.1 + 1e-9; y1 += Math.abs(y1) * 0.1 + 1e-9; }
    const pad = (y1 - y0) * 0.06; y0 -= pad; y1 += pad;
    const X = (x) => left + ((x - x0) / (x1 - x0)) * (width - left - right);
    const Y = (y) => top + ((y1 - y) / (y1 - y0)) * (height - top - bottom);

    // Unassemblable steps: grey bands half a step either side.
    const half = n > 1 ? Math.abs(xs[1] - xs[0]) / 2 : 0.5;
    g.fillStyle = "rgba(120,120,120,0.25)";
    for (let i = 0; i < n; i++) if (chart.failed[i]) g.fillRect(X(Math.min(xs[i] - half, xs[i] + half)), top, Math.abs(X(xs[i] + half) - X(xs[i] - half)), height - top - bottom);

    // Axes and ticks.
    g.strokeStyle = "#bbb"; g.fillStyle = "#555"; g.font = "11px system-ui, sans-serif"; g.lineWidth = 1;
    for (const t of niceTicks(y0, y1)) {
      g.beginPath(); g.moveTo(left, Y(t)); g.lineTo(width - right, Y(t)); g.strokeStyle = t === 0 ? "#888" : "#eee"; g.stroke();
      g.textAlign = "right"; g.fillText(Number(t.toPrecision(4)).toString(), left - 4, Y(t) + 4);
    }
    for (const t of niceTicks(x0, x1, 8)) {
      g.textAlign = "center"; g.fillText(Number(t.toPrecision(4)).toString(), X(t), height - bottom + 14);
    }
    g.textAlign = "left"; g.fillText(chart.xLabel, left, height - 3);
    g.save(); g.translate(12, top + (height - top - bottom) / 2); g.rotate(-Math.PI / 2); g.textAlign = "center";
    g.fillText(chart.yLabel, 0, 0); g.restore();
    g.strokeStyle = "#888"; g.strokeRect(left, top, width - left - right, height - top - bottom);

    // Dead points.
    g.save(); g.setLineDash([5, 4]); g.strokeStyle = "#d32f2f"; g.lineWidth = 1.5;
    for (const x of chart.deadMarks) { g.beginPath(); g.moveTo(X(x), top); g.lineTo(X(x), height - bottom); g.stroke(); }
    g.restore();

    // Curves, broken at NaN and across a dead point between two steps.
    for (const s of chart.series) {
      g.save(); g.strokeStyle = s.colour; g.lineWidth = 2; g.setLineDash(s.dash ?? []);
      g.beginPath();
      let pen = false;
      for (let i = 0; i < n; i++) {
        const v = s.values[i];
        if (!Number.isFinite(v) || (s.breaks && s.breaks[i])) { pen = false; if (!Number.isFinite(v)) continue; }
        if (pen) g.lineTo(X(xs[i]), Y(v)); else g.moveTo(X(xs[i]), Y(v));
        pen = true;
      }
      g.stroke(); g.restore();
    }
    // Legend.
    let lx = left + 8;
    for (const s of chart.series) {
      g.fillStyle = s.colour; g.fillRect(lx, top + 6, 14, 3);
      g.fillStyle = "#333"; g.textAlign = "left"; g.fillText(s.label, lx + 18, top + 11);
      lx += 26 + g.measureText(s.label).width;
    }
    // Cursor at the slider's coordinate (chart.cursor: {x, values by series}, the values
    // evaluated there), else at the current step.
    const cursorX = chart.cursor ? chart.cursor.x : xs[chart.step];
    g.strokeStyle = "#000"; g.lineWidth = 1.5;
    g.beginPath(); g.moveTo(X(cursorX), top); g.lineTo(X(cursorX), height - bottom); g.stroke();
    chart.series.forEach((s, i) => {
      const v = chart.cursor ? chart.cursor.values[i] : s.values[chart.step];
      if (Number.isFinite(v)) { g.fillStyle = s.colour; g.beginPath(); g.arc(X(cursorX), Y(v), 4, 0, 2 * Math.PI); g.fill(); }
    });
    // The position (a fractional step, between the two steps around it) under a screen x,
    // for clicks on the chart.
    return (px) => {
      if (n === 1) return 0;
      for (let i = 0; i + 1 < n; i++) {
        const a = X(xs[i]), b = X(xs[i + 1]);
        if ((px - a) * (px - b) <= 0) return a === b ? i : i + (px - a) / (b - a);
      }
      return Math.abs(px - X(xs[0])) < Math.abs(px - X(xs[n - 1])) ? 0 : n - 1;
    };
  }

  return { draw };
})();
