// pendulab live dashboard: plain JavaScript + canvas, no external assets.
"use strict";
(function () {
  const params = new URLSearchParams(window.location.search);
  const token = params.get("token");
  const meta = document.querySelector('meta[name="pendulab-csrf"]');
  const csrf = meta ? meta.getAttribute("content") : "";
  const WINDOW = 10.0;             // seconds of trend shown
  const MAX_EVENTS = 100;
  const state = {
    info: null, last: null, messages: 0, rate: 0, frames: 0,
    wheelAngle: 0, lastT: null, trend: [], events: [], display: {},
  };
  window.pendulab = state;          // for tests and curious users

  const $ = (id) => document.getElementById(id);
  const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

  // Display units: angles in degrees, angular rates in deg/s; the readout and the trends use
  // the same conversion (one place: display()).
  function display(unit) {
    if (unit === "rad") return { unit: "deg", k: 180 / Math.PI };
    if (unit === "rad/s") return { unit: "deg/s", k: 180 / Math.PI };
    return { unit: unit || "", k: 1 };
  }
  const fmt = (v, d = 4) => (v === null || v === undefined ? "–" : Number(v).toPrecision(d));

  function headers() {
    const h = { "Content-Type": "application/json", "X-CSRF-Token": csrf };
    if (token) h["X-Pendulab-Token"] = token;
    return h;
  }
  function message(text, ok) {
    const m = $("message");
    m.textContent = text;
    m.className = ok ? "ok" : "error";
  }
  async function post(path, body) {
    try {
      const r = await fetch(path, { method: "POST", headers: headers(), body: JSON.stringify(body) });
      const j = await r.json();
      if (!j.ok) { message("refused: " + j.error, false); return { ok: false, reply: j }; }
      message("applied", true);
      return { ok: true, reply: j };
    } catch (e) { message("request failed: " + e, false); return { ok: false, reply: null }; }
  }

  function buildGains(info) {
    const form = $("gains");
    form.innerHTML = "";
    if (!info.editable.length) {
      form.textContent = info.read_only ? "read-only" : "no editable gains";
      return;
    }
    for (const name of info.editable) {
      const lab = document.createElement("label");
      let hint = "";
      const m = /^(K|x_ref)(\d+)$/.exec(name);
      if (m) hint = " (" + info.states[Number(m[2])] + ")";
      lab.textContent = name + hint + " ";
      const inp = document.createElement("input");
      inp.type = "text"; inp.name = name; inp.id = "gain-" + name; inp.inputMode = "decimal";
      inp.autocomplete = "off";
      lab.appendChild(inp);
      form.appendChild(lab);
    }
    const btn = document.createElement("button");
    btn.type = "submit"; btn.id = "btn-apply"; btn.textContent = "Apply";
    form.appendChild(btn);
    form.addEventListener("submit", async (ev) => {
      ev.preventDefault();
      const changes = {};
      for (const inp of form.querySelectorAll("input")) {
        if (inp.dataset.dirty !== "1") continue;
        const text = inp.value.trim();
        if (text === "") { message(inp.name + ": empty — enter a number (nothing sent)", false); inp.focus(); return; }
        if (!NUMBER.test(text) || !Number.isFinite(Number(text))) {
          message(inp.name + ": not a number: " + JSON.stringify(text) + " (nothing sent)", false);
          inp.focus(); return;
        }
        changes[inp.name] = Number(text);
      }
      if (!Object.keys(changes).length) { message("nothing changed", false); return; }
      const r = await post("/api/write", { changes });
      for (const name of Object.keys(changes)) {
        const inp = $("gain-" + name);
        if (!inp) continue;
        inp.dataset.dirty = "0";
        // after a refusal the field shows the value in use, not the refused one
        if (!r.ok && r.reply && r.reply.gains && name in r.reply.gains) inp.value = String(r.reply.gains[name]);
      }
    });
    form.addEventListener("input", (ev) => { ev.target.dataset.dirty = "1"; });
  }

  function fillGains(gains) {
    for (const [k, v] of Object.entries(gains || {})) {
      const inp = $("gain-" + k);
      if (inp && inp.dataset.dirty !== "1" && document.activeElement !== inp) inp.value = String(v);
    }
  }

  function addEvents(evs) {
    const list = $("events");
    for (const e of evs) {
      state.events.push(e);
      const li = document.createElement("li");
      li.className = e.ok ? "ok" : "refused";
      const when = new Date(e.wall * 1000).toLocaleTimeString([], { hour12: false });
      const old = e.old === null || e.old === undefined ? "–" : String(e.old);
      li.textContent = when + "  " + e.source + " " + (e.peer || "?") + "  " + e.field + ": " + old +
        " → " + String(e.new) + (e.ok ? "" : "  REFUSED: " + e.reason);
      list.prepend(li);
    }
    while (state.events.length > MAX_EVENTS) state.events.shift();
    while (list.children.length > MAX_EVENTS) list.removeChild(list.lastChild);
  }

  function onState(s) {
    const info = state.info;
    state.messages += 1;
    if (s.events) addEvents(s.events);
    if (state.lastT !== null && s.t < state.lastT) { state.trend = []; state.wheelAngle = 0; }
    if (state.lastT !== null && info && s.x.phi_dot !== undefined && s.x.phi_dot !== null) {
      state.wheelAngle += s.x.phi_dot * Math.max(s.t - state.lastT, 0);
    }
    state.lastT = s.t;
    state.last = s;
    state.trend.push(s);
    while (state.trend.length && s.t - state.trend[0].t > WINDOW) state.trend.shift();
    $("light-stab").classList.toggle("on", !!s.stab_active);
    $("light-swing").classList.toggle("on", !!s.swing_active);
    $("light-trip").classList.toggle("on", !!s.tripped);
    if (document.activeElement !== $("mode")) $("mode").value = String(s.mode);
    fillGains(s.gains);
    const rows = [["t", fmt(s.t, 6), "s"]];
    for (const [k, v] of Object.entries(s.x)) {
      const d = state.display[k] || display("");
      rows.push([k, v === null ? "–" : fmt(v * d.k), d.unit]);
    }
    if (info) { const d = state.display[info.input] || display(""); rows.push([info.input, fmt(s.u), d.unit]); }
    rows.push(["running", String(s.running), ""], ["missed", String(s.missed), ""]);
    $("readout").innerHTML = rows.map((r) => "<tr><td>" + r[0] + "</td><td class=\"num\">" + r[1] +
      "</td><td>" + r[2] + "</td></tr>").join("");
  }

  function drawPendulum() {
    const c = $("pendulum"), g = c.getContext("2d");
    const W = c.width, H = c.height, cx = W / 2, cy = H / 2, L = W * 0.38;
    g.clearRect(0, 0, W, H);
    g.strokeStyle = "#ccc"; g.setLineDash([4, 4]);
    g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx, cy - L - 20); g.stroke(); g.setLineDash([]);
    const s = state.last, info = state.info;
    if (!s || !info) return;
    const th = s.x[info.angle] || 0;                 // 0 = upright, positive counter-clockwise
    const tx = cx - L * Math.sin(th), ty = cy - L * Math.cos(th);
    g.strokeStyle = "#37474f"; g.lineWidth = 8; g.lineCap = "round";
    g.beginPath(); g.moveTo(cx, cy); g.lineTo(tx, ty); g.stroke();
    g.fillStyle = "#263238"; g.beginPath(); g.arc(cx, cy, 7, 0, 2 * Math.PI); g.fill();
    const r = W * 0.09;
    g.lineWidth = 3; g.strokeStyle = s.stab_active ? "#2e7d32" : (s.swing_active ? "#ef6c00" : "#777");
    g.beginPath(); g.arc(tx, ty, r, 0, 2 * Math.PI); g.stroke();
    for (let k = 0; k < 4; k++) {                     // wheel spokes turn with phi
      const a = state.wheelAngle + th + k * Math.PI / 2;
      g.beginPath(); g.moveTo(tx, ty); g.lineTo(tx + r * Math.cos(a), ty - r * Math.sin(a)); g.stroke();
    }
    const d = state.display[info.angle] || display("rad");
    g.fillStyle = "#222"; g.font = "13px monospace";
    g.fillText(info.angle + " = " + (th * d.k).toFixed(2) + " " + d.unit, 8, H - 8);
  }

  function niceStep(span, n) {
    const raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
  }

  // One quantity per chart: its name and unit on the y axis, simulated time (s) on the x axis.
  function drawTrend(canvas, name, unit, get, color) {
    const g = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
    const L = 62, R = 10, T = 18, B = 26;
    g.clearRect(0, 0, W, H);
    g.fillStyle = "#222"; g.font = "12px sans-serif";
    g.fillText(name + (unit ? " (" + unit + ")" : ""), L, 12);
    const tr = state.trend;
    if (tr.length < 2) return;
    const t1 = tr[tr.length - 1].t, t0 = Math.max(t1 - WINDOW, 0), span = Math.max(t1 - t0, 1e-3);
    let lo = Infinity, hi = -Infinity;
    for (const p of tr) {
      const v = get(p); if (v !== null && Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    }
    if (!Number.isFinite(lo)) return;
    if (hi - lo < 1e-9) { hi += 1; lo -= 1; }
    const pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
    const X = (t) => L + (W - L - R) * (t - t0) / span, Y = (v) => H - B - (H - T - B) * (v - lo) / (hi - lo);
    g.strokeStyle = "#999"; g.lineWidth = 1;
    g.beginPath(); g.moveTo(L, T); g.lineTo(L, H - B); g.lineTo(W - R, H - B); g.stroke();
    g.font = "11px sans-serif"; g.fillStyle = "#555";
    const ys = niceStep(hi - lo, 4), yd = Math.max(0, -Math.floor(Math.log10(ys)));
    for (let i = Math.ceil(lo / ys); i * ys <= hi; i++) {
      const v = i * ys;
      g.strokeStyle = "#eee"; g.beginPath(); g.moveTo(L, Y(v)); g.lineTo(W - R, Y(v)); g.stroke();
      g.fillText(v.toFixed(yd), 4, Y(v) + 4);
    }
    const ts = niceStep(span, 5), td = Math.max(0, -Math.floor(Math.log10(ts)));
    for (let i = Math.ceil(t0 / ts); i * ts <= t1; i++) {
      const t = i * ts;
      g.strokeStyle = "#eee"; g.beginPath(); g.moveTo(X(t), T); g.lineTo(X(t), H - B); g.stroke();
      g.fillText(t.toFixed(td), X(t) - 6, H - B + 13);
    }
    g.fillText("t (s)", W - R - 28, H - 2);
    g.strokeStyle = color; g.lineWidth = 1.5; g.beginPath();
    let first = true;
    for (const p of tr) {
      const v = get(p); if (v === null || !Number.isFinite(v)) continue;
      if (first) { g.moveTo(X(p.t), Y(v)); first = false; } else g.lineTo(X(p.t), Y(v));
    }
    g.stroke();
  }

  const COLORS = ["#1565c0", "#c62828", "#2e7d32", "#6a1b9a", "#ef6c00", "#00838f"];
  function buildTrends(info) {
    const panel = $("trend-panel");
    panel.innerHTML = "";
    state.charts = [];
    const qty = [...info.states.map((n) => ({ name: n, get: (p) => p.x[n] })),
                 { name: info.input, get: (p) => p.u }];
    qty.forEach((q, k) => {
      const d = state.display[q.name];
      const c = document.createElement("canvas");
      c.width = 640; c.height = 130; c.id = "trend-" + q.name;
      c.setAttribute("aria-label", "trend of " + q.name + " in " + d.unit);
      panel.appendChild(c);
      state.charts.push({ canvas: c, name: q.name, unit: d.unit, color: COLORS[k % COLORS.length],
                          get: (p) => { const v = q.get(p); return v === null ? null : v * d.k; } });
    });
  }

  function frame() {
    state.frames += 1;
    drawPendulum();
    for (const ch of state.charts || []) drawTrend(ch.canvas, ch.name, ch.unit, ch.get, ch.color);
    requestAnimationFrame(frame);
  }

  function connect() {
    const proto = window.location.protocol === "https:" ? "wss://" : "ws://";
    const q = "?csrf=" + encodeURIComponent(csrf) + (token ? "&token=" + encodeURIComponent(token) : "");
    const ws = new WebSocket(proto + window.location.host + "/ws" + q);
    ws.onmessage = (ev) => onState(JSON.parse(ev.data));
    ws.onclose = () => { $("status").textContent = "disconnected — retrying"; setTimeout(connect, 1000); };
  }

  setInterval(() => {
    const s = state.last;
    state.rate = state.messages - (state._prev || 0);
    state._prev = state.messages;
    if (s) {
      $("status").textContent = (s.running ? "running" : "paused") + (s.read_only ? " (read-only)" : "") +
        (s.tripped ? " · WATCHDOG TRIPPED (safe state)" : "") +
        " · t = " + s.t.toFixed(2) + " s · " + state.rate + " updates/s";
    }
  }, 1000);

  for (const [id, cmd] of [["btn-start", "start"], ["btn-stop", "stop"], ["btn-reset", "reset"], ["btn-push", "push"]]) {
    $(id).addEventListener("click", () => post("/api/command", { command: cmd }));
  }
  $("mode").addEventListener("change", (ev) => post("/api/write", { changes: { mode: Number(ev.target.value) } }));

  fetch("/api/info", { headers: headers() }).then((r) => r.json()).then((info) => {
    state.info = info;
    for (const [k, u] of Object.entries(info.units || {})) state.display[k] = display(u);
    for (const k of [...info.states, info.input]) if (!state.display[k]) state.display[k] = display("");
    $("name").textContent = info.name + " (" + info.plant + ")";
    buildGains(info);
    buildTrends(info);
    connect();
    requestAnimationFrame(frame);
  });
})();
