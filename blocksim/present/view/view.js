// blocksim view: the diagram laid out by ELK (elkjs), signals plotted by uPlot.
// The data comes from page_data.py; window.blocksimView is the API tests and embedders use.
(function () {
  "use strict";
  const DATA = JSON.parse(document.getElementById("blocksim-data").textContent);
  const SVG = "http://www.w3.org/2000/svg";
  const elk = new ELK();
  const layouts = {};          // level path -> laid-out ELK graph
  const state = { path: "", plotted: [], plot: null, ready: null };
  const $ = (id) => document.getElementById(id);

  // ---- numbers: float64 arrays exactly as the result file holds them
  const cache = {};
  function decode(b64) {
    if (typeof b64 !== "string") return b64;       // a live run's growing array
    if (!(b64 in cache)) {
      const bin = atob(b64);
      const bytes = new Uint8Array(bin.length);
      for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
      cache[b64] = new Float64Array(bytes.buffer);
    }
    return cache[b64];
  }
  const result = () => DATA.result;
  function signalEntry(name) {
    const r = result();
    if (!r) return null;
    const canonical = r.aliases[name] || name;
    return r.signals[canonical] ? [canonical, r.signals[canonical]] : null;
  }
  function elementNames(name, shape) {
    if (!shape.length) return [name];
    const out = [];
    const n = shape.reduce((a, b) => a * b, 1);
    for (let k = 0; k < n; k++) {
      const idx = [];
      let rest = k;
      for (let d = shape.length - 1; d >= 0; d--) { idx.unshift(rest % shape[d]); rest = Math.floor(rest / shape[d]); }
      out.push(name + "[" + idx.join(",") + "]");
    }
    return out;
  }
  // 'arm.tip' -> every element; 'arm.tip[1]' -> one; {label, t, y} each
  function traces(signal) {
    const m = /^(.*)\[([\d,]+)\]$/.exec(signal);
    const base = m ? m[1] : signal;
    const found = signalEntry(base);
    if (!found) return [];
    const [, entry] = found;
    const t = decode(result().times[entry.time]);
    const names = elementNames(base, entry.shape);
    const all = names.map((label, i) => ({ label, t, y: decode(entry.y[i]), unit: entry.unit }));
    if (!m) return all;
    return all.filter((tr) => tr.label === base + "[" + m[2] + "]");
  }

  // ---- the diagram
  function level(path) {
    const lv = DATA.levels[path];
    if (!lv) throw new Error("no subsystem '" + path + "'");
    return lv;
  }
  function layout(path) {
    if (!layouts[path]) layouts[path] = elk.layout(JSON.parse(JSON.stringify(level(path).elk)));
    return layouts[path];
  }
  function el(tag, attrs, parent, text) {
    const e = document.createElementNS(SVG, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  function portY(node, id) {
    const p = (node.ports || []).find((q) => q.id === id);
    return p ? p.y + p.height / 2 : node.height / 2;
  }
  async function open(path) {
    path = path || "";
    level(path);
    state.path = path;
    const g = await layout(path);
    if (state.path !== path) return;
    draw(path, g);
    crumbs(path);
  }
  function draw(path, g) {
    const lv = level(path);
    const svg = $("diagram");
    hideTip();
    svg.innerHTML = "";
    svg.setAttribute("viewBox", "0 0 " + g.width + " " + g.height);
    svg.dataset.width = g.width;
    svg.dataset.height = g.height;
    const defs = el("defs", {}, svg);
    const mk = el("marker", { id: "arrow", viewBox: "0 0 10 10", refX: "10", refY: "5",
      markerWidth: "7", markerHeight: "7", orient: "auto-start-reverse" }, defs);
    el("path", { d: "M0,0 L10,5 L0,10 z", class: "arrowhead" }, mk);
    const wires = el("g", { class: "wires" }, svg);
    for (const e of g.edges || []) {
      const info = lv.edges[e.id];
      const w = el("g", { class: "wire " + info.style, "data-signal": info.signal }, wires);
      w.dataset.data = info.data || info.signal;
      for (const s of e.sections || []) {
        const pts = [s.startPoint].concat(s.bendPoints || [], [s.endPoint]);
        const d = "M" + pts.map((p) => p.x + "," + p.y).join(" L");
        el("path", { d, class: "hit" }, w);
        el("path", { d, class: "line", "marker-end": "url(#arrow)" }, w);
      }
      w.addEventListener("click", (ev) => { ev.stopPropagation(); plotFrom(w.dataset.data, ev.shiftKey); });
      w.addEventListener("mouseenter", (ev) => tip(ev, "<b>" + esc(info.signal) + "</b>" + unitOf(w.dataset.data)));
      w.addEventListener("mouseleave", hideTip);
    }
    for (const n of g.children || []) node(svg, lv, n);
    fit();
  }
  function unitOf(signal) {
    const f = signalEntry(signal);
    return f && f[1].unit ? " [" + esc(f[1].unit) + "]" : "";
  }
  function node(svg, lv, n) {
    const info = lv.info[n.id] || {};
    const det = DATA.blocks[n.id] || {};
    const isBlock = info.kind === "block" || info.kind === "subsystem";
    const g = el("g", { transform: "translate(" + n.x + "," + n.y + ")", class: "node " + info.kind }, svg);
    if (isBlock) g.setAttribute("data-block", n.id); else g.setAttribute("data-port", n.id);
    const rect = el("rect", { width: n.width, height: n.height, rx: info.kind === "block" ? 4 : 8 }, g);
    if (det.colour) { rect.style.stroke = det.colour; g.classList.add("discrete"); }
    const cx = n.width / 2;
    if (info.kind === "inport" || info.kind === "outport") {
      el("text", { x: cx, y: n.height / 2, class: "port-name" }, g, info.name);
    } else if (info.kind === "subsystem") {
      el("text", { x: cx, y: 20, class: "name" }, g, info.name);
      el("text", { x: cx, y: 38, class: "caption" }, g, info.type);
    } else {
      const glyph = info.glyph || {};
      const lines = (glyph.lines && glyph.lines.length) || glyph.frac ? (glyph.lines || []) : [info.type];
      const plain = !((glyph.lines && glyph.lines.length) || glyph.frac);
      const rows = 1 + lines.length + (glyph.frac ? 2 : 0);
      let y = n.height / 2 - (rows * 19) / 2 + 9.5;
      el("text", { x: cx, y, class: "name" }, g, info.name);
      y += 19;
      if (glyph.frac) {
        el("text", { x: cx, y, class: "glyph" }, g, glyph.frac[0]);
        el("line", { x1: cx - 0.4 * n.width, x2: cx + 0.4 * n.width, y1: y + 9, y2: y + 9, class: "fraction" }, g);
        el("text", { x: cx, y: y + 19, class: "glyph" }, g, glyph.frac[1]);
        y += 38;
      }
      lines.forEach((t) => { el("text", { x: cx, y, class: plain ? "caption" : "glyph" }, g, t); y += 19; });
    }
    for (const p of n.ports || []) {
      const pm = /:(in|out):(.*)$/.exec(p.id);
      const side = pm ? pm[1] : "", port = pm ? pm[2] : "";
      const label = (side === "in" ? (info.in || {})[port] : (info.out || {})[port]) || "";
      const py = p.y + p.height / 2;
      if (label && isBlock) {
        el("text", { x: side === "in" ? 5 : n.width - 5, y: py, class: "port-label " + side }, g, label);
      }
      if (side === "out" && isBlock) {
        const hit = el("circle", { cx: n.width, cy: py, r: 6, class: "out-port", "data-port-signal": n.id + "." + port }, g);
        hit.addEventListener("click", (ev) => { ev.stopPropagation(); plotFrom(outData(lv, p.id, n.id + "." + port), ev.shiftKey); });
      }
    }
    if (info.kind === "subsystem") {
      g.addEventListener("click", () => open(n.id));
    }
    g.addEventListener("mouseenter", (ev) => tip(ev, tipText(n.id, info, det)));
    g.addEventListener("mouseleave", hideTip);
  }
  function outData(lv, portId, fallback) {
    for (const k in lv.edges) if (lv.edges[k].source === portId) return lv.edges[k].data;
    return fallback;
  }
  function tipText(path, info, det) {
    let h = "<b>" + esc(path) + "</b> <i>" + esc(det.type || info.type || info.kind) + "</i>";
    if (info.file) h += " <span class='file'>" + esc(info.file) + "</span>";
    if (det.doc) h += "<div>" + esc(det.doc) + "</div>";
    if (det.rate) h += "<div class='rate'>" + esc(det.rate) + "</div>";
    if (det.params && det.params.length) {
      h += "<table>" + det.params.map(([k, v, u]) => "<tr><td>" + esc(k) + "</td><td>" + esc(v) +
        "</td><td>" + (u ? esc(u) : "") + "</td></tr>").join("") + "</table>";
    }
    return h;
  }
  function esc(s) { return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]); }
  function tip(ev, html) {
    const t = $("tip");
    t.innerHTML = html;
    t.hidden = false;
    t.style.left = Math.min(ev.clientX + 14, innerWidth - 380) + "px";
    t.style.top = Math.min(ev.clientY + 14, innerHeight - 200) + "px";
  }
  function hideTip() { $("tip").hidden = true; }
  function fit() {
    const svg = $("diagram");
    const box = $("canvas").getBoundingClientRect();
    const w = +svg.dataset.width, h = +svg.dataset.height;
    if (!w || !h) return;
    const s = Math.min((box.width - 10) / w, (box.height - 10) / h, 1.25);
    svg.setAttribute("width", Math.floor(w * s));
    svg.setAttribute("height", Math.floor(h * s));
  }
  function crumbs(path) {
    const nav = $("crumbs");
    nav.innerHTML = "";
    const parts = path ? path.split("/") : [];
    const add = (label, target, current) => {
      const a = document.createElement(current ? "span" : "a");
      a.textContent = label;
      if (!current) { a.href = "#"; a.addEventListener("click", (ev) => { ev.preventDefault(); open(target); }); }
      nav.appendChild(a);
    };
    add(DATA.name, "", !parts.length);
    parts.forEach((p, i) => {
      nav.appendChild(document.createTextNode(" / "));
      add(p, parts.slice(0, i + 1).join("/"), i === parts.length - 1);
    });
    const lv = level(path);
    if (lv.file) { const f = document.createElement("span"); f.className = "file"; f.textContent = " (" + lv.file.split("/").pop() + ")"; nav.appendChild(f); }
    if (lv.description) { const d = document.createElement("span"); d.className = "description"; d.textContent = " — " + lv.description; nav.appendChild(d); }
  }

  // ---- plots
  function plotFrom(signal, add) {
    if (!signalEntry(signal.replace(/\[[\d,]+\]$/, ""))) { flash("no data for " + signal); return; }
    plot(signal, add);
  }
  function flash(text) { $("plot-title").textContent = text; }
  function plot(signal, add) {
    const tr = traces(signal);
    if (!tr.length) throw new Error("no signal '" + signal + "' with data");
    state.plotted = add ? state.plotted.filter((t) => !tr.some((n) => n.label === t.label)).concat(tr) : tr;
    renderPlot();
    return state.plotted.map((t) => t.label);
  }
  const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"];
  function renderPlot() {
    const box = $("plots");
    box.hidden = !state.plotted.length;
    if (state.plot) { state.plot.destroy(); state.plot = null; }
    const list = $("traces");
    list.innerHTML = "";
    if (!state.plotted.length) { fit(); return; }
    const sets = state.plotted.map((t) => [Array.from(t.t), Array.from(t.y)]);
    const joined = sets.length === 1 ? sets[0] : uPlot.join(sets);
    const events = (result() && result().events) || [];
    const width = $("plot").getBoundingClientRect().width || 800;
    const opts = {
      width: Math.max(300, width), height: 240,
      scales: { x: { time: false } },
      cursor: { drag: { x: true, y: true, uni: 30 } },
      legend: { show: false },
      axes: [{ label: "t [s]" }, {}],
      series: [{}].concat(state.plotted.map((t, i) => ({ label: t.label, stroke: PALETTE[i % PALETTE.length], width: 1.5, spanGaps: true }))),
      hooks: { draw: [(u) => {
        const ctx = u.ctx;
        ctx.save();
        ctx.strokeStyle = "rgba(120,120,120,0.7)";
        ctx.setLineDash([4, 3]);
        for (const [t] of events) {
          const x = u.valToPos(t, "x", true);
          if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
          ctx.beginPath(); ctx.moveTo(x, u.bbox.top); ctx.lineTo(x, u.bbox.top + u.bbox.height); ctx.stroke();
        }
        ctx.restore();
      }] },
    };
    state.plot = new uPlot(opts, joined, $("plot"));
    $("plot").dataset.events = String(events.length);
    state.plotted.forEach((t, i) => {
      const li = document.createElement("li");
      li.setAttribute("data-trace", t.label);
      li.innerHTML = "<span class='swatch' style='background:" + PALETTE[i % PALETTE.length] + "'></span>" + esc(t.label) + (t.unit ? " [" + esc(t.unit) + "]" : "");
      list.appendChild(li);
    });
    $("plot-title").textContent = state.plotted.length + " trace" + (state.plotted.length > 1 ? "s" : "");
    fit();
  }
  $("plot-close").addEventListener("click", () => { state.plotted = []; renderPlot(); });

  // ---- the side list, the summary, the legend
  function sideList() {
    const r = result();
    const ul = $("signal-list");
    ul.innerHTML = "";
    if (!r) { $("side").hidden = true; return; }
    for (const name of Object.keys(r.signals)) {
      const e = r.signals[name];
      const li = document.createElement("li");
      li.dataset.name = name;
      li.innerHTML = esc(name) + (e.shape.length ? " <i>" + e.shape.join("×") + "</i>" : "") + (e.unit ? " <span class='unit'>[" + esc(e.unit) + "]</span>" : "");
      li.addEventListener("click", (ev) => plot(name, ev.shiftKey));
      ul.appendChild(li);
    }
    $("side").hidden = false;
  }
  $("search").addEventListener("input", () => {
    const q = $("search").value.toLowerCase();
    for (const li of $("signal-list").children) li.hidden = q && !li.dataset.name.toLowerCase().includes(q);
  });
  function summary() {
    const r = result();
    const box = $("summary");
    if (!r || !r.summary) { box.textContent = ""; return; }
    const s = r.summary;
    const wall = s.wall_time == null ? "not recorded" : s.wall_time.toFixed(3) + " s";
    box.innerHTML = "solver <b>" + esc(s.solver) + "</b>, t = " + s.t_start + " … " + s.t_end + " s, " +
      s.steps + " steps, " + s.rhs_evaluations + " RHS evaluations, " + s.events + " events, " +
      s.warnings.length + " warnings, wall time " + wall +
      (s.partial ? " <span class='partial'>partial: " + esc(s.error) + "</span>" : "");
    if (s.warnings.length) box.title = s.warnings.join("\n");
  }
  function legendBox() {
    const box = $("legend");
    box.innerHTML = DATA.legend.map(([c, t]) => "<span><i style='border-color:" + c + "'></i>" + esc(t) + "</span>").join("");
  }


  // ---- a study: the member table, a metric against a parameter, kept traces
  function mergeTraces(st) {
    const merged = { times: {}, signals: {}, aliases: {}, events: [], summary: null };
    for (const member in st.traces) {
      const r = st.traces[member];
      for (const k in r.times) merged.times[member + ":" + k] = r.times[k];
      for (const name in r.signals) {
        const e = r.signals[name];
        merged.signals[member + ":" + name] = Object.assign({}, e, { time: member + ":" + e.time });
      }
    }
    return Object.keys(merged.signals).length ? merged : null;
  }
  function studyView() {
    const st = DATA.study;
    if (!st) return;
    const box = $("study");
    box.hidden = false;
    const failed = st.failed ? " <span class='error'>" + st.failed + " failed</span>" : "";
    box.innerHTML = "<div><b>study</b>: " + st.rows.length + " members" + failed +
      " — metric <select id='metric'></select> against <select id='param'></select></div>" +
      "<div id='study-chart'></div><table id='members'><thead></thead><tbody></tbody></table>";
    for (const m of st.metrics) $("metric").add(new Option(m, m));
    for (const p of st.parameters) if (st.charts[st.metrics[0]] && p in st.charts[st.metrics[0]]) $("param").add(new Option(p, p));
    $("metric").addEventListener("change", studyChart);
    $("param").addEventListener("change", studyChart);
    const head = $("members").tHead;
    const tr = head.insertRow();
    st.columns.forEach((c, i) => {
      const th = document.createElement("th");
      th.textContent = c;
      th.dataset.column = c;
      th.addEventListener("click", () => sortMembers(i));
      tr.appendChild(th);
    });
    state.sort = { column: -1, up: true };
    memberRows(st.rows);
    studyChart();
  }
  function memberRows(rows) {
    const st = DATA.study;
    const body = $("members").tBodies[0];
    body.innerHTML = "";
    const status = st.columns.indexOf("status"), member = st.columns.indexOf("member");
    for (const r of rows) {
      const tr = body.insertRow();
      tr.dataset.member = r[member];
      if (r[status] !== "ok") tr.classList.add("failed");
      r.forEach((v, i) => {
        const td = tr.insertCell();
        td.textContent = i === status && v !== "ok" ? "✗ " + v : (typeof v === "number" ? +v.toPrecision(6) : (v == null ? "" : v));
      });
      if (st.traces[r[member]]) {
        tr.classList.add("kept");
        tr.title = "click: plot this member's traces";
        tr.addEventListener("click", (ev) => {
          const names = Object.keys(st.traces[r[member]].signals);
          if (names.length) plot(r[member] + ":" + names[0], ev.shiftKey);
        });
      }
    }
  }
  function sortMembers(i) {
    const st = DATA.study;
    state.sort = { column: i, up: state.sort.column === i ? !state.sort.up : true };
    const dir = state.sort.up ? 1 : -1;
    const rows = st.rows.slice().sort((a, b) => {
      const x = a[i], y = b[i];
      if (x == null) return 1;
      if (y == null) return -1;
      return (typeof x === "number" && typeof y === "number" ? x - y : String(x).localeCompare(String(y))) * dir;
    });
    memberRows(rows);
  }
  function studyChart() {
    const st = DATA.study;
    const metric = $("metric").value, param = $("param").value;
    const chart = $("study-chart");
    if (state.studyPlot) { state.studyPlot.destroy(); state.studyPlot = null; }
    chart.innerHTML = "";
    if (!metric || !param) return;
    const groups = st.charts[metric][param];
    const xs = [], ys = [];
    for (const g of groups) for (const y of g.points) { xs.push(g.x); ys.push(y); }
    chart.dataset.points = String(xs.length);
    chart.dataset.boxes = String(groups.filter((g) => g.box).length);
    const boxes = groups.filter((g) => g.box);
    const opts = {
      width: Math.max(300, chart.getBoundingClientRect().width || 600), height: 220,
      scales: { x: { time: false, range: (u, lo, hi) => { const pad = (hi - lo) * 0.08 || 1; return [lo - pad, hi + pad]; } } },
      legend: { show: false },
      axes: [{ label: param }, { label: metric }],
      series: [{}, { label: metric, stroke: "#1f77b4", paths: () => null, points: { show: true, size: 6 } }],
      hooks: { draw: [(u) => {
        const ctx = u.ctx;
        ctx.save();
        ctx.strokeStyle = "#d62728";
        ctx.lineWidth = 1.5;
        const half = 10 * devicePixelRatio;
        for (const g of boxes) {
          const [lo, q1, med, q3, hi] = g.box.map((v) => u.valToPos(v, "y", true));
          const x = u.valToPos(g.x, "x", true);
          ctx.strokeRect(x - half, q3, 2 * half, q1 - q3);
          ctx.beginPath();
          ctx.moveTo(x - half, med); ctx.lineTo(x + half, med);
          ctx.moveTo(x, q1); ctx.lineTo(x, lo); ctx.moveTo(x - half / 2, lo); ctx.lineTo(x + half / 2, lo);
          ctx.moveTo(x, q3); ctx.lineTo(x, hi); ctx.moveTo(x - half / 2, hi); ctx.lineTo(x + half / 2, hi);
          ctx.stroke();
        }
        ctx.restore();
      }] },
    };
    const order = xs.map((x, i) => i).sort((a, b) => xs[a] - xs[b]);
    state.studyPlot = new uPlot(opts, [order.map((i) => xs[i]), order.map((i) => ys[i])], chart);
  }


  // ---- the live mode (blocksim view --serve): a form, Run, Stop, rows polled 10 times a second
  function liveView() {
    const lv = DATA.live;
    if (!lv) return;
    const box = $("live");
    box.hidden = false;
    state.live = { polls: 0, rowPolls: 0, running: false, n: 0, summary: null, error: "" };
    let h = "<form id='live-form'><b>parameters</b> <button type='submit' id='run'>Run</button> " +
      "<button type='button' id='stop'>Stop</button> <span id='live-status'></span><table>";
    for (const [name, text] of lv.parameters) {
      h += "<tr><td><label for='p-" + esc(name) + "'>" + esc(name) + "</label></td><td><input id='p-" + esc(name) +
        "' name='" + esc(name) + "' value='" + esc(text) + "' data-initial='" + esc(text) + "' size='28'></td>" +
        "<td><span class='error' data-error-for='" + esc(name) + "'></span></td></tr>";
    }
    box.innerHTML = h + "</table></form>";
    $("live-form").addEventListener("submit", (ev) => { ev.preventDefault(); liveRun(); });
    $("stop").addEventListener("click", () => api("stop", { method: "POST" }));
  }
  function api(path, init) {
    return fetch(path + "?token=" + encodeURIComponent(DATA.live.token) + (init && init.query || ""), init).then((r) => r.json());
  }
  async function liveRun() {
    const set = {};
    for (const input of $("live-form").querySelectorAll("input")) if (input.value !== input.dataset.initial) set[input.name] = input.value;
    for (const e of document.querySelectorAll("[data-error-for]")) e.textContent = "";
    const answer = await api("run", { method: "POST", body: JSON.stringify({ set }) });
    if (!answer.ok) {
      for (const k in answer.errors) {
        const e = document.querySelector("[data-error-for='" + k + "']") || $("live-status");
        e.textContent = answer.errors[k];
      }
      return;
    }
    DATA.result = { times: { t: [] }, signals: {}, aliases: {}, events: [], summary: null };
    state.plotted = [];
    Object.assign(state.live, { n: 0, running: true, summary: null, error: "" });
    $("live-status").textContent = "running";
    livePoll();
  }
  async function livePoll() {
    const d = await api("poll", { query: "&since=" + state.live.n });
    const r = DATA.result;
    state.live.polls += 1;
    if (d.t.length) {
      if (d.running) state.live.rowPolls += 1;
      for (const v of d.t) r.times.t.push(v);
      let fresh = false;
      for (const name in d.signals) {
        if (!r.signals[name]) { r.signals[name] = { shape: d.signals[name].shape, time: "t", unit: "", y: d.signals[name].y.map(() => []) }; fresh = true; }
        d.signals[name].y.forEach((col, i) => { for (const v of col) r.signals[name].y[i].push(v); });
      }
      if (fresh) sideList();
      if (!state.plotted.length) { const first = Object.keys(r.signals)[0]; if (first) plot(first); }
      else renderPlot();
    }
    state.live.n = d.n;
    state.live.running = d.running;
    state.live.error = d.error;
    if (d.running) { setTimeout(livePoll, 100); return; }
    state.live.summary = d.summary;
    if (d.summary) { r.summary = d.summary; r.events = []; summary(); }
    $("live-status").textContent = d.error ? d.error : d.summary && d.summary.partial ? "stopped: " + d.summary.error : "done";
  }

  window.addEventListener("resize", () => { if (state.plotted.length) renderPlot(); });
  new ResizeObserver(() => fit()).observe($("canvas"));
  window.blocksimView = {
    path: () => state.path,
    open: (p) => open(p),
    blocks: () => Array.from(document.querySelectorAll("#diagram [data-block]")).map((e) => e.getAttribute("data-block")),
    signals: () => (result() ? Object.keys(result().signals) : []),
    live: () => state.live,
    members: () => Array.from(document.querySelectorAll("#members tbody tr")).map((tr) => tr.dataset.member),
    plot: (s, add) => plot(s, !!add),
    plotted: () => state.plotted.map((t) => t.label),
    data: (s) => {
      const tr = traces(s);
      if (!tr.length) throw new Error("no signal '" + s + "' with data");
      const one = /\]$/.test(s) || !signalEntry(s)[1].shape.length;
      return { t: Array.from(tr[0].t), y: one ? Array.from(tr[0].y) : tr.map((x) => Array.from(x.y)) };
    },
    ready: null,
    _data: DATA, _state: state, _renderPlot: renderPlot, _sideList: sideList, _summary: summary,
  };
  if (DATA.study && !DATA.result) DATA.result = mergeTraces(DATA.study);
  legendBox();
  sideList();
  studyView();
  liveView();
  summary();
  window.blocksimView.ready = open("");
})();
