// The page's charts, drawn on canvases: axes with ticks, labels and units,
// a legend, and the few kinds of marks the playground needs (steps of a
// histogram, lines, points with intervals, bars). No library: a chart is a
// frame that maps data to pixels, and a few functions that draw into it.
"use strict";

const Plots = (() => {
  const INK = "#1b1f24";
  const GRID = "#e3e6ea";
  const MUTED = "#6b7280";
  const FONT = "12px system-ui, sans-serif";
  // Colour-blind-safe (Okabe–Ito), in the order chains and sides take them.
  const PALETTE = ["#0072b2", "#e69f00", "#009e73", "#cc79a7", "#56b4e9", "#d55e00", "#f0e442", "#000000"];

  // A number as a tick or a value reads: 4 significant digits, scientific
  // far from 1 (as the reports' `num`).
  function num(x, digits = 4) {
    if (x === null || x === undefined || Number.isNaN(x)) return "–";
    if (x === 0) return "0";
    if (!Number.isFinite(x)) return x > 0 ? "∞" : "−∞";
    const a = Math.abs(x);
    if (a >= 1e-3 && a < 1e5) {
      const d = Math.max(0, digits - 1 - Math.floor(Math.log10(a)));
      return x.toFixed(Math.min(d, 12));
    }
    return x.toExponential(digits - 1);
  }

  // A count with thousands separators: 1,000,000.
  function count(n) {
    return Math.round(n).toLocaleString("en-US");
  }

  // "Nice" linear ticks covering [lo, hi].
  function linearTicks(lo, hi, target = 6) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / target;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
    const ticks = [];
    for (let t = Math.ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) {
      ticks.push(Math.abs(t) < step * 1e-9 ? 0 : t);
    }
    return ticks;
  }

  // Powers of ten within [lo, hi] (both > 0), with 2 and 5 between them
  // when the range spans few decades.
  function logTicks(lo, hi) {
    const ticks = [];
    const a = Math.floor(Math.log10(lo));
    const b = Math.ceil(Math.log10(hi));
    const mids = b - a <= 3 ? [1, 2, 5] : [1];
    for (let e = a; e <= b; e++) {
      for (const m of mids) {
        const t = m * Math.pow(10, e);
        if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) ticks.push(t);
      }
    }
    // Within one decade: every digit, so that the axis still has a scale.
    if (ticks.length < 3) {
      const all = [];
      for (let e = a; e <= b; e++) {
        for (let m = 1; m <= 9; m++) {
          const t = m * Math.pow(10, e);
          if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) all.push(t);
        }
      }
      return all;
    }
    return ticks;
  }

  const SUPERSCRIPT = { "-": "⁻", 0: "⁰", 1: "¹", 2: "²", 3: "³", 4: "⁴", 5: "⁵", 6: "⁶", 7: "⁷", 8: "⁸", 9: "⁹" };

  // 0.01, 0.1, 1, 1000, then 10⁴, 2·10⁴ beyond: a log axis reads in powers.
  function logLabel(t) {
    const e = Math.floor(Math.log10(t) + 1e-9);
    const m = Math.round(t / Math.pow(10, e));
    if (Math.abs(e) <= 3) return String(Number((m * Math.pow(10, e)).toPrecision(1)));
    const power = "10" + String(e).split("").map((c) => SUPERSCRIPT[c]).join("");
    return m === 1 ? power : `${m}·${power}`;
  }

  // A frame: the canvas sized for the screen's pixel ratio, a plot area
  // inside margins, and scales from data to pixels.
  class Frame {
    constructor(canvas, { x, y, xlog = false, ylog = false, title, xlabel, ylabel }) {
      const dpr = window.devicePixelRatio || 1;
      const w = canvas.clientWidth || 480;
      const h = canvas.clientHeight || 260;
      if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
        canvas.width = Math.round(w * dpr);
        canvas.height = Math.round(h * dpr);
      }
      const g = canvas.getContext("2d");
      g.setTransform(dpr, 0, 0, dpr, 0, 0);
      g.clearRect(0, 0, w, h);
      g.font = FONT;
      this.g = g;
      this.w = w;
      this.h = h;
      this.m = { l: 58, r: 14, t: title ? 26 : 10, b: 40 };
      this.x = x;
      this.y = y;
      this.xlog = xlog;
      this.ylog = ylog;
      this.title = title;
      this.xlabel = xlabel;
      this.ylabel = ylabel;
    }
    get left() { return this.m.l; }
    get right() { return this.w - this.m.r; }
    get top() { return this.m.t; }
    get bottom() { return this.h - this.m.b; }
    px(v) {
      const [a, b] = this.x;
      const f = this.xlog ? (Math.log10(v) - Math.log10(a)) / (Math.log10(b) - Math.log10(a)) : (v - a) / (b - a);
      return this.left + f * (this.right - this.left);
    }
    py(v) {
      const [a, b] = this.y;
      const f = this.ylog ? (Math.log10(v) - Math.log10(a)) / (Math.log10(b) - Math.log10(a)) : (v - a) / (b - a);
      return this.bottom - f * (this.bottom - this.top);
    }
    axes(xTickLabel = null) {
      const g = this.g;
      const xt = this.xlog ? logTicks(...this.x) : linearTicks(...this.x);
      const yt = this.ylog ? logTicks(...this.y) : linearTicks(...this.y, 5);
      g.lineWidth = 1;
      g.strokeStyle = GRID;
      g.fillStyle = MUTED;
      g.textAlign = "center";
      g.textBaseline = "top";
      for (const t of xt) {
        const p = Math.round(this.px(t)) + 0.5;
        g.beginPath(); g.moveTo(p, this.top); g.lineTo(p, this.bottom); g.stroke();
        g.fillText(xTickLabel ? xTickLabel(t) : this.xlog ? logLabel(t) : num(t, 3), p, this.bottom + 5);
      }
      g.textAlign = "right";
      g.textBaseline = "middle";
      for (const t of yt) {
        const p = Math.round(this.py(t)) + 0.5;
        g.beginPath(); g.moveTo(this.left, p); g.lineTo(this.right, p); g.stroke();
        g.fillText(this.ylog ? logLabel(t) : num(t, 3), this.left - 6, p);
      }
      g.strokeStyle = INK;
      g.strokeRect(this.left + 0.5, this.top + 0.5, this.right - this.left, this.bottom - this.top);
      g.fillStyle = INK;
      g.textAlign = "center";
      g.textBaseline = "bottom";
      if (this.xlabel) g.fillText(this.xlabel, (this.left + this.right) / 2, this.h - 4);
      if (this.title) {
        g.font = "600 13px system-ui, sans-serif";
        g.textAlign = "left";
        g.fillText(this.title, this.left, this.top - 8);
        g.font = FONT;
      }
      if (this.ylabel) {
        g.save();
        g.translate(13, (this.top + this.bottom) / 2);
        g.rotate(-Math.PI / 2);
        g.textBaseline = "middle";
        g.fillText(this.ylabel, 0, 0);
        g.restore();
      }
    }
    // Keep marks inside the plot area.
    clip(draw) {
      const g = this.g;
      g.save();
      g.beginPath();
      g.rect(this.left, this.top, this.right - this.left, this.bottom - this.top);
      g.clip();
      draw(g);
      g.restore();
    }
    // A legend in the top right corner: [{name, color, dash, box}].
    legend(items) {
      const g = this.g;
      const shown = items.filter((i) => i.name);
      if (!shown.length) return;
      const width = Math.max(...shown.map((i) => g.measureText(i.name).width)) + 34;
      const x = this.right - width - 6;
      let y = this.top + 6;
      g.fillStyle = "rgba(255,255,255,0.85)";
      g.fillRect(x, y, width, shown.length * 17 + 4);
      g.textAlign = "left";
      g.textBaseline = "middle";
      for (const i of shown) {
        const cy = y + 10;
        g.strokeStyle = i.color;
        g.fillStyle = i.color;
        if (i.box) {
          g.globalAlpha = 0.35;
          g.fillRect(x + 5, cy - 5, 18, 10);
          g.globalAlpha = 1;
        } else {
          g.lineWidth = 2;
          g.setLineDash(i.dash || []);
          g.beginPath(); g.moveTo(x + 5, cy); g.lineTo(x + 23, cy); g.stroke();
          g.setLineDash([]);
        }
        g.fillStyle = INK;
        g.fillText(i.name, x + 28, cy);
        y += 17;
      }
    }
  }

  function path(f, points, color, { width = 1.5, dash = [] } = {}) {
    f.clip((g) => {
      g.strokeStyle = color;
      g.lineWidth = width;
      g.setLineDash(dash);
      g.beginPath();
      let started = false;
      for (const [x, y] of points) {
        if (!Number.isFinite(y) || (f.ylog && y <= 0) || (f.xlog && x <= 0)) { started = false; continue; }
        const X = f.px(x), Y = f.py(y);
        if (started) g.lineTo(X, Y); else g.moveTo(X, Y);
        started = true;
      }
      g.stroke();
      g.setLineDash([]);
    });
  }

  // The chains' histogram (filled steps) against the normalised target's
  // density over the same bins (a line of steps).
  function histogram(canvas, { edges, density, reference, title }) {
    const top = Math.max(1e-300, ...reference, ...(density || []).filter(Number.isFinite)) * 1.08;
    const f = new Frame(canvas, {
      x: [edges[0], edges[edges.length - 1]], y: [0, top], title,
      xlabel: "x", ylabel: "density (1 / unit of x)",
    });
    f.axes();
    if (density) {
      f.clip((g) => {
        g.fillStyle = "rgba(0,114,178,0.35)";
        g.strokeStyle = PALETTE[0];
        g.lineWidth = 1;
        g.beginPath();
        g.moveTo(f.px(edges[0]), f.py(0));
        density.forEach((d, k) => {
          g.lineTo(f.px(edges[k]), f.py(d));
          g.lineTo(f.px(edges[k + 1]), f.py(d));
        });
        g.lineTo(f.px(edges[edges.length - 1]), f.py(0));
        g.closePath();
        g.fill();
        g.stroke();
      });
    }
    const steps = [];
    reference.forEach((d, k) => { steps.push([edges[k], d], [edges[k + 1], d]); });
    path(f, steps, INK, { width: 1.6 });
    f.legend([
      { name: "chains' histogram", color: PALETTE[0], box: true },
      { name: "exact density (quadrature)", color: INK },
    ]);
  }

  // Error curves on log–log axes: series [{name, color, points, faint}],
  // with a dashed line ∝ 1/√N through the last point of the first series.
  function logLog(canvas, { series, title, xlabel, ylabel, guide = true }) {
    const all = series.flatMap((s) => s.points).filter(([x, y]) => x > 0 && y > 0 && Number.isFinite(y));
    const xs = all.map((p) => p[0]), ys = all.map((p) => p[1]);
    const x = all.length ? [Math.min(...xs), Math.max(...xs) * 1.02] : [1e3, 1e6];
    if (x[1] <= x[0] * 1.5) x[1] = x[0] * 10;
    const y = all.length ? [Math.min(...ys) / 1.5, Math.max(...ys) * 1.5] : [1e-3, 1];
    const f = new Frame(canvas, { x, y, xlog: true, ylog: true, title, xlabel, ylabel });
    f.axes();
    const items = [];
    for (const s of series) {
      path(f, s.points, s.faint ? s.color + "55" : s.color, { width: s.faint ? 1 : 2 });
      if (s.name) items.push({ name: s.name, color: s.color });
    }
    const lead = series.find((s) => !s.faint && s.points.length) || series.find((s) => s.points.length);
    if (guide && lead) {
      const [x1, y1] = lead.points[lead.points.length - 1];
      path(f, [[x[0], y1 * Math.sqrt(x1 / x[0])], [x[1], y1 * Math.sqrt(x1 / x[1])]], MUTED, { width: 1, dash: [5, 4] });
      items.push({ name: "∝ 1/√N", color: MUTED, dash: [5, 4] });
    }
    f.legend(items);
  }

  // Acceptance rate of each mutation, bars in [0, 1]: groups [{label,
  // values: [per side]}] with one colour per side.
  function bars(canvas, { groups, sides, title }) {
    const f = new Frame(canvas, { x: [0, Math.max(1, groups.length)], y: [0, 1], title, xlabel: "mutation", ylabel: "rate" });
    f.m.b = 40;
    const g = f.g;
    f.axes(() => "");
    const band = (f.right - f.left) / Math.max(1, groups.length);
    const n = Math.max(1, sides.length);
    const bw = Math.min(60, (band * 0.7) / n);
    groups.forEach((grp, k) => {
      const cx = f.left + band * (k + 0.5);
      grp.values.forEach((v, s) => {
        if (v === null || v === undefined || Number.isNaN(v)) return;
        const x0 = cx - (n * bw) / 2 + s * bw;
        g.fillStyle = sides[s].color;
        g.fillRect(x0 + 1, f.py(v), bw - 2, f.py(0) - f.py(v));
        g.fillStyle = INK;
        g.textAlign = "center";
        g.textBaseline = "bottom";
        g.fillText(num(v, 3), x0 + bw / 2, f.py(v) - 2);
      });
      g.fillStyle = INK;
      g.textBaseline = "top";
      g.textAlign = "center";
      g.fillText(grp.label, cx, f.bottom + 5, band - 4);
    });
    if (n > 1) f.legend(sides.map((s) => ({ name: s.name, color: s.color, box: true })));
  }

  // x of each chain against its step, with the mode regions' borders.
  function traces(canvas, { chains, spacing, lo, hi, cuts, title }) {
    const len = Math.max(1, ...chains.map((c) => c.length));
    const f = new Frame(canvas, { x: [1, 1 + spacing * Math.max(1, len - 1)], y: [lo, hi], title, xlabel: "step of the chain", ylabel: "x" });
    f.axes((t) => count(t));
    for (const c of cuts || []) path(f, [[f.x[0], c], [f.x[1], c]], MUTED, { width: 1, dash: [3, 3] });
    chains.forEach((c, k) => {
      path(f, c.map((x, j) => [1 + j * spacing, x]), PALETTE[k % PALETTE.length], { width: 1 });
    });
    f.legend(chains.map((_, k) => ({ name: `chain ${k + 1}`, color: PALETTE[k % PALETTE.length] })));
  }

  // Each repeat's final L1 error of both sides, with the means and their
  // 95% intervals.
  function repeats(canvas, { sides, title }) {
    const all = sides.flatMap((s) => s.values).filter((v) => v > 0);
    const y = all.length ? [Math.min(...all) / 1.3, Math.max(...all) * 1.3] : [1e-3, 1];
    const f = new Frame(canvas, { x: [0, sides.length], y, ylog: true, title, xlabel: "", ylabel: "L1 error at the end" });
    f.axes(() => "");
    const g = f.g;
    sides.forEach((s, k) => {
      const cx = f.left + ((k + 0.5) / sides.length) * (f.right - f.left);
      g.fillStyle = s.color;
      s.values.forEach((v, j) => {
        const jitter = ((j % 7) - 3) * 4;
        g.beginPath(); g.arc(cx - 20 + jitter, f.py(v), 3, 0, 2 * Math.PI); g.fill();
      });
      if (s.estimate) {
        const e = s.estimate;
        g.strokeStyle = s.color;
        g.lineWidth = 2;
        const X = cx + 22;
        g.beginPath(); g.moveTo(X, f.py(Math.max(e.lo, y[0]))); g.lineTo(X, f.py(e.hi)); g.stroke();
        g.beginPath(); g.moveTo(X - 8, f.py(e.value)); g.lineTo(X + 8, f.py(e.value)); g.stroke();
      }
      g.fillStyle = INK;
      g.textAlign = "center";
      g.textBaseline = "top";
      g.fillText(s.name, cx, f.bottom + 5);
    });
    f.legend([{ name: "one repeat", color: MUTED, box: true }, { name: "mean, 95% interval", color: INK }]);
  }

  return { num, count, histogram, logLog, bars, traces, repeats, PALETTE };
})();
