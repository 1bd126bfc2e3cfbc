// The flight viewer: decodes the page's flights (JSON with base64 float32 columns), draws
// the world and the bodies at the current frame, runs play, pause, scrub and speed, lists
// the events, and keeps the plots' cursors on the time. It computes nothing of the flight:
// every vertex, clearance and event comes from the page's data (written by quadload-viewer
// in Rust). The static world (box, obstacles, paths) is drawn once per size into an
// off-screen layer; a frame copies it and draws that frame's bodies, cable and corridor.
//
// window.quadloadViewer is the page's interface for people's consoles and the browser
// tests: seek, play, pause, speed, the world-to-pixel projection and draw-time statistics.
"use strict";
(function (global) {
  const { Plot, BODY_COLOURS } = global.QuadloadPlots;
  const OUTLINE = { quadrotor: "#0b3d91", load: "#a33a06", link: "#212529" };
  const POINT_RADIUS = 4;

  // Base64 of little-endian numbers: f32 for the long columns, f64 for the times.
  function bytesOf(text) {
    const bin = atob(text);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return bytes.buffer;
  }
  function decode(text) {
    return text === null || text === undefined ? null : new Float32Array(bytesOf(text));
  }
  function decode64(text) {
    return new Float64Array(bytesOf(text));
  }

  function readFlight(id) {
    const node = document.querySelector('script.quadload-flight[data-id="' + id + '"]');
    const f = JSON.parse(node.textContent);
    f.time = decode64(f.time);
    for (const b of f.bodies) { b.flown = decode(b.flown); b.reference = decode(b.reference); }
    if (f.cable) { f.cable.flown = decode(f.cable.flown); f.cable.slack = decode(f.cable.slack); f.cable.reference = decode(f.cable.reference); }
    for (const p of f.paths) p.points = decode(p.points);
    for (const panel of f.panels) for (const s of panel.series) s.values = decode(s.values);
    return f;
  }

  // The last frame whose time is <= t (the first frame before it).
  function frameAt(time, t) {
    let lo = 0, hi = time.length - 1;
    if (t <= time[0]) return 0;
    if (t >= time[hi]) return hi;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (time[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  // Draw and animation-frame times, the last RECENT of each kept for medians.
  const RECENT = 2000;
  function freshStats() {
    return { draws: 0, totalMs: 0, maxMs: 0, recentDrawMs: [], ticks: 0, tickTotalMs: 0, tickMaxMs: 0, recentTickMs: [] };
  }
  function keep(list, v) { list.push(v); if (list.length > RECENT) list.shift(); }

  class Viewer {
    constructor(flight) {
      this.flight = flight;
      this.frame = 0;
      this.t = flight.time[0];
      this.playing = false;
      this.speed = 1;
      this.canvas = document.getElementById("world");
      this.layer = document.createElement("canvas");
      this.stats = freshStats();
      this.lastTick = null;
      this.tick = this.tick.bind(this);
      document.getElementById("flight-title").textContent = flight.title;
      const scrub = document.getElementById("scrub");
      scrub.max = String(flight.time.length - 1);
      scrub.value = "0";
      const plots = document.getElementById("plots");
      plots.textContent = "";
      this.plots = flight.panels.map((p) => new Plot(plots, flight, p, (t) => { this.pause(); this.seekTime(t); }));
      this.listEvents();
      this.listFacts();
      this.legend();
      this.resize();
    }

    listEvents() {
      const ul = document.getElementById("events");
      ul.textContent = "";
      if (this.flight.events.length === 0) {
        const li = document.createElement("li");
        li.innerHTML = '<p class="none">no contact, no slack cable</p>';
        ul.appendChild(li);
      }
      for (const e of this.flight.events) {
        const li = document.createElement("li");
        const b = document.createElement("button");
        b.type = "button";
        b.className = "event " + e.kind;
        b.dataset.start = String(e.start);
        b.dataset.frame = String(e.frame);
        b.dataset.kind = e.kind;
        b.textContent = e.label;
        b.addEventListener("click", () => { this.pause(); this.seek(e.frame); });
        li.appendChild(b);
        ul.appendChild(li);
      }
    }

    listFacts() {
      const table = document.getElementById("facts");
      table.textContent = "";
      for (const f of this.flight.facts) {
        const tr = document.createElement("tr");
        const th = document.createElement("th"); th.textContent = f.label;
        const td = document.createElement("td"); td.textContent = f.value;
        tr.appendChild(th); tr.appendChild(td); table.appendChild(tr);
      }
    }

    legend() {
      const div = document.getElementById("legend");
      div.textContent = "";
      const add = (colour, text) => {
        const span = document.createElement("span");
        span.innerHTML = '<i style="background:' + colour + '"></i>';
        span.appendChild(document.createTextNode(text));
        div.appendChild(span);
      };
      for (const b of this.flight.bodies) add(BODY_COLOURS[b.name] || "#495057", b.name);
      add("rgba(134,142,150,0.35)", "reference (ghost)");
      if (this.flight.cable) add("#f03e3e", "slack cable (chord)");
      if (this.flight.corridor) add("#2f9e44", "corridor lines (nearest knot)");
      add("#868e96", "obstacles");
    }

    // The part of the plane shown: the world box, grown to hold the flown bodies when they
    // leave it (by at most the world's own size on each side).
    viewBox() {
      const w = this.flight.world;
      const dy = w.y[1] - w.y[0], dz = w.z[1] - w.z[0];
      let y0 = w.y[0], y1 = w.y[1], z0 = w.z[0], z1 = w.z[1];
      for (const b of this.flight.bodies) {
        const v = b.flown;
        for (let i = 0; i + 1 < v.length; i += 2) {
          const y = v[i], z = v[i + 1];
          if (!isFinite(y) || !isFinite(z)) continue;
          if (y < y0) y0 = y; if (y > y1) y1 = y; if (z < z0) z0 = z; if (z > z1) z1 = z;
        }
      }
      // Clamped to the world box grown by its own size; 5% margin where it was grown.
      const clamp = (lo, hi, base, d) => {
        const r = [Math.max(lo, base[0] - d), Math.min(hi, base[1] + d)];
        const m = r[0] < base[0] || r[1] > base[1] ? 0.05 * (r[1] - r[0]) : 0;
        return [r[0] - m, r[1] + m];
      };
      return { y: clamp(y0, y1, w.y, dy), z: clamp(z0, z1, w.z, dz) };
    }

    resize() {
      const dpr = global.devicePixelRatio || 1;
      const v = this.view = this.viewBox();
      const cssW = Math.max(300, Math.round(this.canvas.clientWidth || this.canvas.parentNode.clientWidth));
      const aspect = (v.z[1] - v.z[0]) / (v.y[1] - v.y[0]);
      const cssH = Math.round(Math.min(640, Math.max(220, cssW * aspect)));
      this.canvas.style.height = cssH + "px";
      for (const c of [this.canvas, this.layer]) { c.width = Math.round(cssW * dpr); c.height = Math.round(cssH * dpr); }
      this.dpr = dpr; this.cssW = cssW; this.cssH = cssH;
      const m = 12;
      const sy = (cssW - 2 * m) / (v.y[1] - v.y[0]), sz = (cssH - 2 * m) / (v.z[1] - v.z[0]);
      this.scale = Math.min(sy, sz);
      this.ox = m + ((cssW - 2 * m) - this.scale * (v.y[1] - v.y[0])) / 2;
      this.oz = m + ((cssH - 2 * m) - this.scale * (v.z[1] - v.z[0])) / 2;
      this.drawLayer();
      for (const p of this.plots) p.resize();
      this.draw();
    }

    // World (y, z) in m to canvas CSS pixels (x right, y down).
    project(y, z) {
      const v = this.view;
      return [this.ox + (y - v.y[0]) * this.scale, this.cssH - (this.oz + (z - v.z[0]) * this.scale)];
    }

    polygon(ctx, pts) {
      ctx.beginPath();
      pts.forEach((p, i) => { const q = this.project(p[0], p[1]); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
      ctx.closePath();
    }

    drawLayer() {
      const ctx = this.layer.getContext("2d");
      ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
      const w = this.flight.world;
      ctx.fillStyle = "#e9ecef";
      ctx.fillRect(0, 0, this.cssW, this.cssH);
      const a = this.project(w.y[0], w.z[1]), b = this.project(w.y[1], w.z[0]);
      ctx.fillStyle = "#ffffff";
      ctx.fillRect(a[0], a[1], b[0] - a[0], b[1] - a[1]);
      ctx.strokeStyle = "#f1f3f5"; ctx.lineWidth = 1;
      ctx.font = "10px DejaVu Sans, sans-serif"; ctx.fillStyle = "#adb5bd";
      for (let y = Math.ceil(w.y[0]); y <= w.y[1]; y++) {
        const p = this.project(y, w.z[0]), q = this.project(y, w.z[1]);
        ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
        ctx.fillText(y + " m", p[0] + 2, p[1] - 3);
      }
      for (let z = Math.ceil(w.z[0]); z <= w.z[1]; z++) {
        const p = this.project(w.y[0], z), q = this.project(w.y[1], z);
        ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
        ctx.fillText(z + " m", p[0] + 2, p[1] - 2);
      }
      ctx.strokeStyle = "#495057"; ctx.lineWidth = 1.5;
      ctx.strokeRect(a[0], a[1], b[0] - a[0], b[1] - a[1]);
      for (const o of w.obstacles) {
        this.polygon(ctx, o.vertices);
        ctx.fillStyle = "#868e96"; ctx.fill();
        ctx.strokeStyle = "#495057"; ctx.lineWidth = 1; ctx.stroke();
      }
      for (const path of this.flight.paths) {
        const pts = path.points;
        ctx.beginPath();
        for (let i = 0; i < pts.length; i += 2) {
          const q = this.project(pts[i], pts[i + 1]);
          if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]);
        }
        if (path.kind === "reference") { ctx.setLineDash([6, 4]); ctx.strokeStyle = "#868e96"; ctx.lineWidth = 1.2; }
        else { ctx.setLineDash([]); ctx.strokeStyle = "rgba(232,89,12,0.35)"; ctx.lineWidth = 1; }
        ctx.stroke();
        ctx.setLineDash([]);
      }
      // The closest approach stays marked wherever the time is.
      for (const e of this.flight.events) {
        if (e.kind !== "closest_approach" || !e.points) continue;
        const q = this.project(e.points[1][0], e.points[1][1]);
        ctx.strokeStyle = "#e03131"; ctx.lineWidth = 2;
        ctx.beginPath(); ctx.moveTo(q[0] - 5, q[1] - 5); ctx.lineTo(q[0] + 5, q[1] + 5);
        ctx.moveTo(q[0] - 5, q[1] + 5); ctx.lineTo(q[0] + 5, q[1] - 5); ctx.stroke();
      }
    }

    quad(track, k) {
      const v = track.subarray(8 * k, 8 * k + 8);
      return [[v[0], v[1]], [v[2], v[3]], [v[4], v[5]], [v[6], v[7]]];
    }

    drawBody(ctx, name, pts, ghost) {
      const point = pts.every((p) => p[0] === pts[0][0] && p[1] === pts[0][1]);
      if (point) {
        const q = this.project(pts[0][0], pts[0][1]);
        ctx.beginPath(); ctx.arc(q[0], q[1], POINT_RADIUS, 0, 2 * Math.PI);
      } else {
        this.polygon(ctx, pts);
      }
      if (ghost) {
        ctx.fillStyle = "rgba(134,142,150,0.28)"; ctx.fill();
        ctx.setLineDash([3, 3]); ctx.strokeStyle = "#868e96"; ctx.lineWidth = 1; ctx.stroke(); ctx.setLineDash([]);
      } else {
        ctx.fillStyle = BODY_COLOURS[name] || "#495057"; ctx.fill();
        ctx.strokeStyle = OUTLINE[name] || "#212529"; ctx.lineWidth = 1; ctx.stroke();
      }
    }

    segment(ctx, s, k) {
      const a = this.project(s[4 * k], s[4 * k + 1]), b = this.project(s[4 * k + 2], s[4 * k + 3]);
      ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
    }

    draw() {
      const started = performance.now();
      const k = this.frame, f = this.flight;
      const ctx = this.canvas.getContext("2d");
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.drawImage(this.layer, 0, 0);
      ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
      if (f.corridor && f.corridor.knots.length) {
        const knots = f.corridor.knots, t = f.time[k];
        let best = 0;
        for (let i = 1; i < knots.length; i++) if (Math.abs(knots[i].time - t) < Math.abs(knots[best].time - t)) best = i;
        ctx.strokeStyle = "#2f9e44"; ctx.lineWidth = 1.5;
        for (const s of knots[best].segments) {
          const a = this.project(s.ends[0][0], s.ends[0][1]), b = this.project(s.ends[1][0], s.ends[1][1]);
          ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
        }
      }
      if (f.cable && f.cable.reference) {
        this.segment(ctx, f.cable.reference, k);
        ctx.setLineDash([3, 3]); ctx.strokeStyle = "#868e96"; ctx.lineWidth = 1; ctx.stroke(); ctx.setLineDash([]);
      }
      for (const b of f.bodies) if (b.reference && b.name !== "link") this.drawBody(ctx, b.name, this.quad(b.reference, k), true);
      if (f.cable) {
        this.segment(ctx, f.cable.flown, k);
        const slack = f.cable.slack[k] !== 0;
        if (slack) { ctx.setLineDash([4, 3]); ctx.strokeStyle = "#f03e3e"; ctx.lineWidth = 2; }
        else { ctx.strokeStyle = "#343a40"; ctx.lineWidth = 1.5; }
        ctx.stroke(); ctx.setLineDash([]);
      }
      // The link's box under the cable's line, then the load, then the quadrotor on top.
      const order = (b) => (b.name === "link" ? 0 : b.name === "load" ? 1 : 2);
      for (const b of [...f.bodies].sort((x, y) => order(x) - order(y))) {
        if (b.name === "link" && f.cable && f.cable.slack[k] !== 0) continue;
        this.drawBody(ctx, b.name, this.quad(b.flown, k), false);
      }
      for (const e of f.events) {
        if (e.kind !== "closest_approach" || !e.points || e.frame !== k) continue;
        const a = this.project(e.points[0][0], e.points[0][1]), b = this.project(e.points[1][0], e.points[1][1]);
        ctx.strokeStyle = "#e03131"; ctx.lineWidth = 2;
        ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
      }
      for (const p of this.plots) p.draw(k);
      document.getElementById("clock").textContent = "t = " + f.time[k].toFixed(3) + " s (frame " + k + " of " + f.time.length + ")";
      document.getElementById("scrub").value = String(k);
      const ms = performance.now() - started;
      this.stats.draws += 1; this.stats.totalMs += ms; this.stats.maxMs = Math.max(this.stats.maxMs, ms);
      keep(this.stats.recentDrawMs, ms);
    }

    seek(k) {
      const n = this.flight.time.length;
      this.frame = Math.max(0, Math.min(n - 1, Math.round(k)));
      this.t = this.flight.time[this.frame];
      this.draw();
    }

    seekTime(t) {
      this.frame = frameAt(this.flight.time, t);
      this.t = Math.max(this.flight.time[0], Math.min(t, this.flight.time[this.flight.time.length - 1]));
      this.draw();
    }

    play() {
      if (this.playing) return;
      const time = this.flight.time;
      if (this.frame >= time.length - 1) this.seek(0);
      this.playing = true;
      this.lastTick = null;
      document.getElementById("play").textContent = "Pause";
      global.requestAnimationFrame(this.tick);
    }

    pause() {
      this.playing = false;
      document.getElementById("play").textContent = "Play";
    }

    tick(now) {
      if (!this.playing) return;
      if (this.lastTick !== null) {
        const dt = now - this.lastTick;
        this.stats.ticks += 1; this.stats.tickTotalMs += dt; this.stats.tickMaxMs = Math.max(this.stats.tickMaxMs, dt);
        keep(this.stats.recentTickMs, dt);
        const time = this.flight.time, end = time[time.length - 1];
        this.t = Math.min(end, this.t + dt / 1000 * this.speed);
        const k = frameAt(time, this.t);
        if (k !== this.frame) { this.frame = k; this.draw(); }
        if (this.t >= end) { this.pause(); return; }
      }
      this.lastTick = now;
      global.requestAnimationFrame(this.tick);
    }
  }

  function start() {
    const page = JSON.parse(document.getElementById("quadload-page").textContent);
    const nav = document.getElementById("flight-list");
    if (page.flights.length > 1) {
      nav.hidden = false;
      for (const f of page.flights) {
        const a = document.createElement("a");
        a.href = "#flight-" + f.id;
        a.dataset.id = f.id;
        a.textContent = f.title;
        nav.appendChild(a);
      }
    }
    let viewer = null;
    const select = (id) => {
      if (!page.flights.some((f) => f.id === id)) id = page.flights[0].id;
      if (viewer && viewer.flight.id === id) return viewer;
      if (viewer) viewer.pause();
      viewer = new Viewer(readFlight(id));
      for (const a of nav.querySelectorAll("a")) a.classList.toggle("current", a.dataset.id === id);
      return viewer;
    };
    const fromHash = () => select(decodeURIComponent(location.hash.replace(/^#flight-/, "")));
    fromHash();
    global.addEventListener("hashchange", fromHash);
    document.getElementById("play").addEventListener("click", () => (viewer.playing ? viewer.pause() : viewer.play()));
    document.getElementById("scrub").addEventListener("input", (e) => { viewer.pause(); viewer.seek(Number(e.target.value)); });
    document.getElementById("speed").addEventListener("change", (e) => { viewer.speed = Number(e.target.value); });
    global.addEventListener("keydown", (e) => {
      if (e.target && (e.target.tagName === "SELECT" || e.target.tagName === "INPUT")) return;
      if (e.key === " ") { e.preventDefault(); if (viewer.playing) viewer.pause(); else viewer.play(); }
      else if (e.key === "ArrowRight") { viewer.pause(); viewer.seek(viewer.frame + 1); }
      else if (e.key === "ArrowLeft") { viewer.pause(); viewer.seek(viewer.frame - 1); }
    });
    let pending = false;
    global.addEventListener("resize", () => {
      if (pending) return;
      pending = true;
      global.requestAnimationFrame(() => { pending = false; viewer.resize(); });
    });
    global.quadloadViewer = {
      flights: page.flights.map((f) => f.id),
      select: (id) => { location.hash = "#flight-" + id; return select(id).flight.id; },
      flight: () => viewer.flight.id,
      frames: () => viewer.flight.time.length,
      frame: () => viewer.frame,
      time: () => viewer.flight.time[viewer.frame],
      seek: (k) => { viewer.pause(); viewer.seek(k); return viewer.frame; },
      seekTime: (t) => { viewer.pause(); viewer.seekTime(t); return viewer.frame; },
      play: () => viewer.play(),
      pause: () => viewer.pause(),
      playing: () => viewer.playing,
      setSpeed: (s) => { viewer.speed = s; document.getElementById("speed").value = String(s); },
      project: (y, z) => viewer.project(y, z),
      speed: () => viewer.speed,
      stats: () => JSON.parse(JSON.stringify(viewer.stats)),
      resetStats: () => { viewer.stats = freshStats(); },
      // The data as drawn, for people's consoles and the tests.
      series: (panel, label) => {
        const p = viewer.flight.panels.find((x) => x.id === panel);
        const s = p && p.series.find((x) => x.label === label);
        return s ? Array.from(s.values) : null;
      },
      events: () => viewer.flight.events,
      panels: () => viewer.flight.panels.map((p) => ({ id: p.id, title: p.title, series: p.series.map((s) => s.label) })),
      // Milliseconds from the navigation's start to the viewer drawn (the page's load time).
      loadMs: performance.now(),
      ready: true,
    };
    document.body.dataset.ready = "true";
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})(window);
