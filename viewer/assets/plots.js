// The flight's plots: one canvas per panel, drawn from the panel's data alone (any number
// of series and limit lines, so a new quantity needs no change here). The curves, limits,
// axes and event marks are drawn once per size into an off-screen layer; each frame only
// copies it and draws the time cursor. Long series are decimated to each pixel column's
// least and greatest value, so a spike survives and 10^4 frames cost a few hundred segments.
"use strict";
(function (global) {
  const SERIES_COLOURS = ["#1c6dd0", "#e8590c", "#343a40", "#2f9e44", "#9c36b5", "#f08c00", "#0b7285", "#c2255c"];
  const BODY_COLOURS = { quadrotor: "#1c6dd0", load: "#e8590c", link: "#343a40" };
  const MARGIN = { left: 58, right: 10, top: 6, bottom: 20 };

  function seriesColour(label, i) {
    return BODY_COLOURS[label] || SERIES_COLOURS[i % SERIES_COLOURS.length];
  }

  // Round tick values over [lo, hi], about `count` of them.
  function ticks(lo, hi, count) {
    const span = hi - lo;
    if (!(span > 0)) return [lo];
    const raw = span / count;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    return out;
  }

  function format(v) {
    if (!isFinite(v)) return "-";
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e4)) return v.toExponential(2);
    return v.toPrecision(4).replace(/\.?0+$/, "");
  }

  // Least and greatest value per pixel column (with the index of the first sample in it),
  // or every sample when there are fewer than two per column.
  function envelope(time, values, t0, t1, width) {
    const n = values.length;
    if (n <= 2 * width) {
      const xs = [], lo = [], hi = [];
      for (let k = 0; k < n; k++) { xs.push(time[k]); lo.push(values[k]); hi.push(values[k]); }
      return { xs, lo, hi };
    }
    const xs = [], lo = [], hi = [];
    const scale = width / Math.max(t1 - t0, 1e-12);
    let column = -1;
    for (let k = 0; k < n; k++) {
      const c = Math.min(width - 1, Math.floor((time[k] - t0) * scale));
      const v = values[k];
      if (c !== column) {
        xs.push(time[k]); lo.push(v); hi.push(v); column = c;
      } else if (isFinite(v)) {
        const j = lo.length - 1;
        if (!isFinite(lo[j]) || v < lo[j]) lo[j] = v;
        if (!isFinite(hi[j]) || v > hi[j]) hi[j] = v;
      }
    }
    return { xs, lo, hi };
  }

  class Plot {
    constructor(container, flight, panel, onSeek) {
      this.flight = flight;
      this.panel = panel;
      this.onSeek = onSeek;
      const div = document.createElement("div");
      div.className = "panel";
      div.dataset.panelId = panel.id;
      const h3 = document.createElement("h3");
      h3.textContent = panel.title + (panel.unit ? " (" + panel.unit + ")" : "");
      this.readout = document.createElement("span");
      this.readout.className = "values";
      h3.appendChild(this.readout);
      this.canvas = document.createElement("canvas");
      this.canvas.dataset.panelId = panel.id;
      div.appendChild(h3);
      div.appendChild(this.canvas);
      container.appendChild(div);
      this.layer = document.createElement("canvas");
      this.range = this.valueRange();
      const seek = (e) => {
        const r = this.canvas.getBoundingClientRect();
        const x = e.clientX - r.left;
        this.onSeek(this.timeAt(x));
      };
      this.canvas.addEventListener("pointerdown", (e) => {
        this.canvas.setPointerCapture(e.pointerId);
        seek(e);
      });
      this.canvas.addEventListener("pointermove", (e) => { if (e.buttons & 1) seek(e); });
    }

    valueRange() {
      if (this.panel.range) return this.panel.range.slice();
      let lo = Infinity, hi = -Infinity;
      for (const s of this.panel.series) {
        for (let k = 0; k < s.values.length; k++) {
          const v = s.values[k];
          if (v < lo) lo = v;
          if (v > hi) hi = v;
        }
      }
      for (const l of this.panel.limits) {
        if (l.value < lo) lo = l.value;
        if (l.value > hi) hi = l.value;
      }
      if (!isFinite(lo) || !isFinite(hi)) { lo = 0; hi = 1; }
      if (hi - lo < 1e-12) { const pad = Math.max(Math.abs(hi) * 0.1, 1e-6); lo -= pad; hi += pad; }
      const pad = 0.05 * (hi - lo);
      return [lo - pad, hi + pad];
    }

    resize() {
      const dpr = global.devicePixelRatio || 1;
      const w = Math.max(200, Math.round(this.canvas.clientWidth));
      const h = Math.max(80, Math.round(this.canvas.clientHeight));
      this.w = w; this.h = h;
      for (const c of [this.canvas, this.layer]) {
        c.width = Math.round(w * dpr);
        c.height = Math.round(h * dpr);
      }
      this.dpr = dpr;
      this.drawLayer();
    }

    x(t) {
      const time = this.flight.time, t0 = time[0], t1 = time[time.length - 1];
      return MARGIN.left + (t - t0) / Math.max(t1 - t0, 1e-12) * (this.w - MARGIN.left - MARGIN.right);
    }

    y(v) {
      const [lo, hi] = this.range;
      return MARGIN.top + (hi - v) / (hi - lo) * (this.h - MARGIN.top - MARGIN.bottom);
    }

    timeAt(x) {
      const time = this.flight.time, t0 = time[0], t1 = time[time.length - 1];
      const f = (x - MARGIN.left) / Math.max(this.w - MARGIN.left - MARGIN.right, 1);
      return t0 + Math.min(1, Math.max(0, f)) * (t1 - t0);
    }

    drawLayer() {
      const ctx = this.layer.getContext("2d");
      ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
      ctx.clearRect(0, 0, this.w, this.h);
      const time = this.flight.time, t0 = time[0], t1 = time[time.length - 1];
      const left = MARGIN.left, right = this.w - MARGIN.right, top = MARGIN.top, bottom = this.h - MARGIN.bottom;
      // Event marks under the curves.
      for (const e of this.flight.events) {
        if (e.kind === "closest_approach") continue;
        ctx.fillStyle = e.kind === "touch" ? "rgba(224,49,49,0.22)" : "rgba(240,140,0,0.18)";
        const a = this.x(e.start), b = Math.max(this.x(e.end), a + 1.5);
        ctx.fillRect(a, top, b - a, bottom - top);
      }
      ctx.font = "11px DejaVu Sans, sans-serif";
      ctx.strokeStyle = "#dee2e6"; ctx.fillStyle = "#6c757d"; ctx.lineWidth = 1;
      ctx.textAlign = "right"; ctx.textBaseline = "middle";
      for (const v of ticks(this.range[0], this.range[1], 4)) {
        const y = Math.round(this.y(v)) + 0.5;
        ctx.beginPath(); ctx.moveTo(left, y); ctx.lineTo(right, y); ctx.stroke();
        ctx.fillText(format(v), left - 4, y);
      }
      ctx.textAlign = "center"; ctx.textBaseline = "top";
      for (const t of ticks(t0, t1, 8)) {
        const x = Math.round(this.x(t)) + 0.5;
        ctx.beginPath(); ctx.moveTo(x, bottom); ctx.lineTo(x, bottom + 3); ctx.stroke();
        ctx.fillText(format(t) + " s", x, bottom + 4);
      }
      ctx.strokeStyle = "#adb5bd";
      ctx.strokeRect(left + 0.5, top + 0.5, right - left - 1, bottom - top - 1);
      // Limits: dashed, labelled at the right end.
      ctx.setLineDash([5, 4]);
      ctx.textAlign = "right"; ctx.textBaseline = "bottom";
      this.panel.limits.forEach((l, i) => {
        const y = this.y(l.value);
        if (y < top || y > bottom) return;
        ctx.strokeStyle = "#c92a2a"; ctx.fillStyle = "#c92a2a";
        ctx.beginPath(); ctx.moveTo(left, y); ctx.lineTo(right, y); ctx.stroke();
        // Labels alternate ends, so close limits stay legible.
        ctx.textAlign = i % 2 ? "left" : "right";
        ctx.fillText(l.label, i % 2 ? left + 4 : right - 4, y - 1);
      });
      ctx.setLineDash([]);
      // The closest approach as a vertical line.
      for (const e of this.flight.events) {
        if (e.kind !== "closest_approach") continue;
        const x = Math.round(this.x(e.start)) + 0.5;
        ctx.strokeStyle = "#e03131"; ctx.lineWidth = 1.5;
        ctx.beginPath(); ctx.moveTo(x, top); ctx.lineTo(x, bottom); ctx.stroke();
      }
      ctx.save();
      ctx.beginPath(); ctx.rect(left, top, right - left, bottom - top); ctx.clip();
      this.panel.series.forEach((s, i) => {
        const env = envelope(time, s.values, t0, t1, Math.max(1, Math.round(right - left)));
        ctx.strokeStyle = seriesColour(s.label, i); ctx.lineWidth = 1.3;
        ctx.beginPath();
        let open = false;
        for (let j = 0; j < env.xs.length; j++) {
          const lo = env.lo[j], hi = env.hi[j];
          if (!isFinite(lo) || !isFinite(hi)) { open = false; continue; }
          const x = this.x(env.xs[j]);
          if (open) ctx.lineTo(x, this.y(lo)); else ctx.moveTo(x, this.y(lo));
          if (hi !== lo) ctx.lineTo(x, this.y(hi));
          open = true;
        }
        ctx.stroke();
      });
      ctx.restore();
    }

    draw(frame) {
      const ctx = this.canvas.getContext("2d");
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
      ctx.drawImage(this.layer, 0, 0);
      ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
      const x = Math.round(this.x(this.flight.time[frame])) + 0.5;
      ctx.strokeStyle = "#212529"; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(x, MARGIN.top); ctx.lineTo(x, this.h - MARGIN.bottom); ctx.stroke();
      const parts = this.panel.series.map((s) => s.label + " " + format(s.values[frame]));
      this.readout.textContent = parts.join("   ");
    }
  }

  global.QuadloadPlots = { Plot, format, ticks, envelope, BODY_COLOURS };
})(window);
