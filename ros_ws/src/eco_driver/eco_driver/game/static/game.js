// Eco Academy: the page. Plain JavaScript, no build step. Talks to eco-game over one WebSocket:
// sends the pedals ({type: "input"}) 40 times a second while driving, draws every state the sim
// publishes. Player names and every text from the server are put in with textContent, never as HTML.
"use strict";

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const PLAYER = Math.max(0, parseInt(params.get("player") || "0", 10) || 0);

// Key bindings of the keyboard teleop (eco_driver.keyboard) and its ramps (config/drivers/keyboard.yaml).
const HOLD = { w: "throttle", ArrowUp: "throttle", s: "brake", ArrowDown: "brake" };
const ACTION = { e: "gear_up", ArrowRight: "gear_up", q: "gear_down", ArrowLeft: "gear_down",
                 n: "neutral", " ": "full_brake", m: "toggle_single_pedal" };
const RAMP = { throttle_rise: 0.5, throttle_fall: 1.0, brake_rise: 1.0, brake_fall: 2.0,
               lever_step: 0.1, dead_zone: 0.1 };
const SEND_HZ = 40;
const LEVER_PX = 250;       // mouse pedal under pointer lock: pixels of movement from the middle to full

const eco = window.eco = {
  phase: "menu", hello: null, level: null, state: null, results: null, leaderboard: null,
  stats: { states: 0, frames: 0, sent: 0, stateRateHz: 0, frameRateHz: 0, errors: [] },
  ghosts: {}, inputSource: "keys",
};
const input = { throttle: 0, brake: 0, gear: 0, lever: 0, single: false, held: {}, seq: 0, mouse: false };
eco.input = input;        // what the page sends (read by the browser tests)
let ws = null, selected = null, lastTick = performance.now();

// ---------------------------------------------------------------- connection
function connect() {
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  ws = new WebSocket(`${proto}//${location.host}/ws?player=${PLAYER}`);
  ws.onopen = () => { $("conn").textContent = `connected (player ${PLAYER})`; };
  ws.onclose = () => { $("conn").textContent = "disconnected: reload the page"; eco.phase = "closed"; };
  ws.onmessage = (ev) => {
    let m; try { m = JSON.parse(ev.data); } catch (e) { return; }
    const h = HANDLERS[m.type]; if (h) h(m);
  };
}
function send(obj) { if (ws && ws.readyState === 1) { ws.send(JSON.stringify(obj)); eco.stats.sent++; } }

const HANDLERS = {
  hello(m) { eco.hello = m; if (m.name && $("name").value === "player") $("name").value = m.name; buildMenu(); },
  drive(m) {
    if (m.phase === "starting") { eco.ghosts = m.ghosts || {}; eco.topGear = m.top_gear; status("starting the sim…"); }
    if (m.phase === "driving") { eco.phase = "driving"; status(""); }
  },
  state(m) { eco.state = m; eco.stats.states++; updateReadout(m); },
  verifying() { eco.phase = "verifying"; status("finished: eco-bag verify re-simulates your drive…"); },
  results(m) { eco.results = m; eco.phase = "results"; showResults(m); },
  leaderboard(m) { eco.leaderboard = m; if (selected === m.level) fillBoard(m.entries); },
  error(m) { eco.stats.errors.push(m.message); status(m.message); },
  pong() {},
};

// ---------------------------------------------------------------- menu
function show(id) {
  for (const s of document.querySelectorAll(".screen")) s.classList.toggle("hidden", s.id !== id);
}
function option(sel, value, text) { const o = document.createElement("option"); o.value = value; o.textContent = text; sel.appendChild(o); }
function buildMenu() {
  const h = eco.hello;
  const veh = $("vehicle"), gears = $("gears");
  if (!veh.options.length) {
    h.presets.forEach((p) => option(veh, p, p));
    h.gear_sets.forEach((g) => option(gears, g, g));
    gears.value = "base";
  }
  const ol = $("levels"); ol.textContent = "";
  for (const lv of h.levels) {
    const li = document.createElement("li");
    const b = document.createElement("button");
    b.textContent = lv.title; b.disabled = !lv.unlocked; b.dataset.level = lv.name;
    b.onclick = () => openLesson(lv);
    li.appendChild(b);
    const info = document.createElement("span");
    const par = lv.par == null ? "par not computed" : `fuel par ${lv.par.toFixed(3)} L`;
    info.textContent = ` ${lv.unlocked ? "" : "(locked) "}target ${lv.target_time_s} s · ${par}`;
    if (!lv.unlocked) li.classList.add("locked");
    li.appendChild(info);
    li.onmouseenter = () => { selected = lv.name; fillBoard(lv.leaderboard); };
    ol.appendChild(li);
  }
  if (!selected && h.levels.length) selected = h.levels[0].name;
  const cur = h.levels.find((l) => l.name === selected);
  if (cur) fillBoard(cur.leaderboard);
  if (eco.phase === "menu") show("menu");
}
function fillBoard(entries) {
  $("lb-level").textContent = selected ? `(${selected})` : "";
  const tb = document.querySelector("#leaderboard tbody"); tb.textContent = "";
  (entries || []).forEach((e, i) => {
    const tr = document.createElement("tr");
    const su = e.setup || {};
    [i + 1, e.name, e.score, "★".repeat(e.stars), e.fuel_l.toFixed(3), e.time_s.toFixed(1),
     `${su.vehicle || ""} ${su.gears || ""}${su.mass_kg ? " " + su.mass_kg + " kg" : ""}`].forEach((v) => {
      const td = document.createElement("td"); td.textContent = String(v); tr.appendChild(td);
    });
    tr.className = "lb-entry";
    tb.appendChild(tr);
  });
}
function setup() {
  const mass = parseFloat($("mass").value);
  return { vehicle: $("vehicle").value, gears: $("gears").value,
           mass_kg: Number.isFinite(mass) ? mass : null, aids: $("aids").checked };
}
function openLesson(lv) {
  if (eco.phase === "starting" || eco.phase === "driving" || eco.phase === "verifying") return;
  eco.level = lv; selected = lv.name; eco.phase = "lesson";
  $("lesson-title").textContent = lv.title;
  $("lesson-text").textContent = lv.lesson;
  const par = lv.par == null ? "no par yet" : `fuel par ${lv.par.toFixed(3)} L (the eco reference driver)`;
  $("lesson-figures").textContent = `${(lv.finish_m / 1000).toFixed(2)} km · target ${lv.target_time_s} s · ${par}`;
  show("lesson");
}
function startDrive() {
  const lv = eco.level; if (!lv) return;
  Object.assign(input, { throttle: 0, brake: 0, gear: 0, lever: 0, held: {} });
  eco.state = null; eco.results = null; eco.phase = "starting";
  send({ type: "start", level: lv.name, name: $("name").value.trim() || "player", setup: setup() });
  eco.aids = $("aids").checked;
  show("drive");
}
$("go").onclick = startDrive;
$("back").onclick = () => { eco.phase = "menu"; show("menu"); };
$("r-again").onclick = () => { if (eco.level) openLesson(eco.level); };
$("r-menu").onclick = () => { eco.phase = "menu"; send({ type: "hello" }); show("menu"); };

// ---------------------------------------------------------------- input: keys, mouse, gamepad
function topGear() { return eco.topGear || 5; }
function action(a) {
  if (a === "gear_up") input.gear = Math.min(topGear(), input.gear + 1);
  else if (a === "gear_down") input.gear = Math.max(1, input.gear - 1);
  else if (a === "neutral") input.gear = 0;
  else if (a === "full_brake") { input.throttle = 0; input.brake = 1; input.lever = -1; }
  else if (a === "toggle_single_pedal") { input.single = !input.single; input.lever = 0; eco.inputSource = input.single ? "single pedal" : "keys"; }
}
document.addEventListener("keydown", (ev) => {
  // Enter starts the drive; preventDefault: the level's button in the menu behind may still have
  // the focus, and Enter would click it too (back to the lesson, over the drive).
  if (eco.phase === "lesson" && ev.key === "Enter") { ev.preventDefault(); startDrive(); return; }
  if (eco.phase !== "driving" && eco.phase !== "starting") return;
  if (ev.key === "Escape") { send({ type: "abort" }); return; }
  const k = ev.key.length === 1 ? ev.key.toLowerCase() : ev.key;
  if (HOLD[k]) {
    ev.preventDefault();
    if (input.single && !ev.repeat) input.lever = clamp(input.lever + (HOLD[k] === "throttle" ? 1 : -1) * RAMP.lever_step, -1, 1);
    input.held[HOLD[k]] = true;
    input.mouse = false;
  } else if (ACTION[k] && !ev.repeat) { ev.preventDefault(); action(ACTION[k]); }
});
document.addEventListener("keyup", (ev) => {
  const k = ev.key.length === 1 ? ev.key.toLowerCase() : ev.key;
  if (HOLD[k]) input.held[HOLD[k]] = false;
});
// The report's mouse pedal: click the pedal bar, then moving the mouse forward (up) or to the right
// presses the throttle, back or to the left brakes (the pointer is locked: the mouse is the pedal,
// LEVER_PX pixels from one end to the middle); without pointer lock, dragging along the bar sets the
// lever directly.
const pedalCanvas = $("pedal");
pedalCanvas.addEventListener("mousedown", (ev) => {
  input.mouse = true; input.single = true; eco.inputSource = "mouse pedal";
  setLeverFromX(ev);
  if (pedalCanvas.requestPointerLock) try { pedalCanvas.requestPointerLock(); } catch (e) { /* headless */ }
});
document.addEventListener("mousemove", (ev) => {
  if (!input.mouse) return;
  if (document.pointerLockElement === pedalCanvas) input.lever = clamp(input.lever + (ev.movementX - ev.movementY) / LEVER_PX, -1, 1);
  else if (ev.buttons & 1) setLeverFromX(ev);
});
function setLeverFromX(ev) {
  const r = pedalCanvas.getBoundingClientRect();
  input.lever = clamp(((ev.clientX - r.left) / r.width) * 2 - 1, -1, 1);
}
const pad = { prev: [] };
// A pad plugged in (or its first button pressed: browsers announce a pad only then).
window.addEventListener("gamepadconnected", (ev) => {
  eco.gamepad = ev.gamepad ? ev.gamepad.id : "gamepad"; pad.prev = [];
  status(`gamepad connected: ${eco.gamepad} (right trigger: throttle, left: brake, stick: single pedal, bumpers: gears)`);
});
window.addEventListener("gamepaddisconnected", () => { eco.gamepad = null; input.pad = false; status("gamepad disconnected"); });
function pollGamepad() {
  const gps = navigator.getGamepads ? navigator.getGamepads() : [];
  for (const gp of gps) {
    if (!gp) continue;
    const b = (i) => (gp.buttons[i] ? gp.buttons[i].value : 0);
    const pressed = (i) => gp.buttons[i] && gp.buttons[i].pressed && !pad.prev[i];
    if (pressed(5)) action("gear_up");
    if (pressed(4)) action("gear_down");
    if (pressed(3)) action("neutral");
    pad.prev = gp.buttons.map((x) => x.pressed);
    const stick = -(gp.axes[1] || 0), rt = b(7), lt = b(6);
    if (Math.abs(stick) > 0.05 || rt > 0.02 || lt > 0.02) {
      eco.inputSource = "gamepad"; input.mouse = false;
      if (rt > 0.02 || lt > 0.02) { input.single = false; input.throttle = rt; input.brake = lt; input.pad = true; }
      else { input.single = true; input.lever = stick; }
    } else input.pad = false;
    break;
  }
}
function clamp(v, lo, hi) { return v < lo ? lo : v > hi ? hi : v; }
function singlePedal(lever, d) {
  if (lever > d) return [(lever - d) / (1 - d), 0];
  if (lever < -d) return [0, (-lever - d) / (1 - d)];
  return [0, 0];
}
function tickInput() {
  const now = performance.now(), dt = Math.min(0.2, (now - lastTick) / 1000); lastTick = now;
  pollGamepad();
  if (input.single) {
    [input.throttle, input.brake] = singlePedal(input.lever, RAMP.dead_zone);
  } else if (!input.pad) {
    input.throttle = clamp(input.throttle + (input.held.throttle ? RAMP.throttle_rise : -RAMP.throttle_fall) * dt, 0, 1);
    input.brake = clamp(input.brake + (input.held.brake ? RAMP.brake_rise : -RAMP.brake_fall) * dt, 0, 1);
  }
  // Pulling away from rest in neutral: first gear (rolling in neutral stays in neutral).
  if (input.gear === 0 && input.throttle > 0 && (!eco.state || eco.state.speed_km_h < 1)) input.gear = 1;
  if (eco.phase === "driving" || eco.phase === "starting")
    send({ type: "input", throttle: round4(input.throttle), brake: round4(input.brake), gear: input.gear, seq: ++input.seq });
}
function round4(v) { return Math.round(v * 1e4) / 1e4; }
setInterval(tickInput, 1000 / SEND_HZ);

// ---------------------------------------------------------------- drawing
function status(t) { $("status").textContent = t; }
function fmt(v, d) { return v == null ? "–" : v.toFixed(d); }
function updateReadout(s) {
  $("d-gear").textContent = s.gear === 0 ? "N" : String(s.gear);
  $("d-speed").textContent = fmt(s.speed_km_h, 1);
  $("d-limit").textContent = `${s.limit_km_h} km/h`;
  $("d-inst").textContent = fmt(s.instant_l_100km, 1);
  $("d-avg").textContent = fmt(s.average_l_100km, 1);
  $("d-fuel").textContent = fmt(s.fuel_l, 3);
  $("d-dist").textContent = fmt(s.position_m, 0);
  $("d-time").textContent = fmt(s.t_s, 1);
  const p = s.penalties, pen = p.speeding + p.red_lights + p.late;
  $("d-pen").textContent = `${pen.toFixed(0)}${s.red_lights ? ` (${s.red_lights} red light${s.red_lights > 1 ? "s" : ""})` : ""}${s.speeding_s > 0 ? ` (speeding ${s.speeding_s.toFixed(1)} s)` : ""}`;
  const par = eco.level && eco.level.par;
  $("d-score").textContent = par && s.fuel_l > 0 && s.position_m > 0
    ? `${Math.max(0, Math.round(1000 * par * (s.position_m / eco.level.finish_m) / s.fuel_l - pen))} (estimate)` : "–";
  $("d-advice").textContent = eco.aids ? shiftAdvice(s) : "";
  $("pedal-mode").textContent = eco.inputSource;
}
function shiftAdvice(s) {
  if (s.gear > 0 && s.gear < topGear() && s.rpm > 2500) return "▲ shift up";
  if (s.gear > 1 && s.rpm < 1100) return "▼ shift down";
  return "";
}
function elevationAt(road, x) {
  const xs = road.x_m, zs = road.z_m;
  if (x <= xs[0]) return zs[0];
  for (let i = 1; i < xs.length; i++) if (x <= xs[i]) return zs[i - 1] + (zs[i] - zs[i - 1]) * (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
  return zs[zs.length - 1];
}
function lightPhase(l, t) {
  const c = ((t + l.offset_s) % (l.green_s + l.amber_s + l.red_s));
  return c < l.green_s ? "green" : c < l.green_s + l.amber_s ? "amber" : "red";
}
function ghostAt(trace, t) {
  if (!trace || !trace.length) return null;
  let i = 1; while (i < trace.length && trace[i][0] < t) i++;
  if (i >= trace.length) return trace[trace.length - 1][1];
  const [t0, x0] = trace[i - 1], [t1, x1] = trace[i];
  return x0 + (x1 - x0) * (t - t0) / Math.max(1e-9, t1 - t0);
}
function drawRoad() {
  const c = $("road"), g = c.getContext("2d"), W = c.width, H = c.height, lv = eco.level;
  g.clearRect(0, 0, W, H);
  if (!lv) return;
  const s = eco.state || { position_m: 0, t_s: 0, speed_km_h: 0 };
  const x0 = s.position_m - 60, pxm = W / 400, zx = 3 * pxm;   // elevation drawn 3x
  const zc = elevationAt(lv.road, s.position_m);
  const sx = (x) => (x - x0) * pxm, sy = (z) => H * 0.62 - (z - zc) * zx;
  // ground and road
  g.fillStyle = "#6ea35a"; g.beginPath(); g.moveTo(0, H);
  for (let px = 0; px <= W; px += 6) g.lineTo(px, sy(elevationAt(lv.road, x0 + px / pxm)));
  g.lineTo(W, H); g.closePath(); g.fill();
  g.strokeStyle = "#444"; g.lineWidth = 6; g.beginPath();
  for (let px = 0; px <= W; px += 6) { const y = sy(elevationAt(lv.road, x0 + px / pxm)); px ? g.lineTo(px, y) : g.moveTo(px, y); }
  g.stroke();
  // speed-limit signs
  for (const sl of lv.speed_limits) {
    const px = sx(sl.from_m); if (px < -30 || px > W + 30) continue;
    const y = sy(elevationAt(lv.road, sl.from_m));
    g.fillStyle = "#555"; g.fillRect(px - 2, y - 60, 4, 60);
    g.fillStyle = "white"; g.strokeStyle = "#d22"; g.lineWidth = 5;
    g.beginPath(); g.arc(px, y - 72, 18, 0, 2 * Math.PI); g.fill(); g.stroke();
    g.fillStyle = "black"; g.font = "bold 15px sans-serif"; g.textAlign = "center"; g.fillText(String(sl.limit_km_h), px, y - 67);
  }
  // traffic lights with their phase at this sim time
  for (const l of lv.traffic_lights) {
    const px = sx(l.position_m); if (px < -30 || px > W + 30) continue;
    const y = sy(elevationAt(lv.road, l.position_m)), ph = lightPhase(l, s.t_s);
    g.fillStyle = "#333"; g.fillRect(px - 2, y - 70, 4, 70); g.fillRect(px - 10, y - 112, 20, 46);
    [["red", "#f33"], ["amber", "#fb2"], ["green", "#3e3"]].forEach(([name, col], i) => {
      g.fillStyle = ph === name ? col : "#222"; g.beginPath(); g.arc(px, y - 104 + i * 15, 6, 0, 2 * Math.PI); g.fill();
    });
    g.strokeStyle = "white"; g.lineWidth = 2; g.beginPath(); g.moveTo(px, y - 3); g.lineTo(px, y + 3); g.stroke();
  }
  // finish
  const fx = sx(lv.finish_m);
  if (fx > -20 && fx < W + 20) {
    const y = sy(elevationAt(lv.road, lv.finish_m));
    g.fillStyle = "#222"; g.fillRect(fx - 2, y - 80, 4, 80);
    for (let i = 0; i < 4; i++) for (let j = 0; j < 3; j++) { g.fillStyle = (i + j) % 2 ? "#000" : "#fff"; g.fillRect(fx + 2 + i * 8, y - 80 + j * 8, 8, 8); }
  }
  // ghosts, then the car
  const drawCar = (x, col, alpha) => {
    const px = sx(x), y = sy(elevationAt(lv.road, x)), a = Math.atan2(elevationAt(lv.road, x + 2) - elevationAt(lv.road, x - 2), 4) * 3;
    g.save(); g.globalAlpha = alpha; g.translate(px, y - 5); g.rotate(-a);
    g.fillStyle = col; g.fillRect(-22, -18, 44, 12); g.fillRect(-12, -28, 24, 11);
    g.fillStyle = "#111"; g.beginPath(); g.arc(-13, -5, 5, 0, 2 * Math.PI); g.arc(13, -5, 5, 0, 2 * Math.PI); g.fill();
    g.restore();
  };
  if (eco.ghosts.reference) { const gx = ghostAt(eco.ghosts.reference, s.t_s); if (gx != null) drawCar(gx, "#3a7", 0.35); }
  if (eco.ghosts.best) { const gx = ghostAt(eco.ghosts.best, s.t_s); if (gx != null) drawCar(gx, "#36c", 0.35); }
  drawCar(s.position_m, "#d33", 1);
  g.fillStyle = "#123"; g.font = "14px sans-serif"; g.textAlign = "left";
  g.fillText(`${lv.title}: ${Math.max(0, lv.finish_m - s.position_m).toFixed(0)} m to the finish` +
             (eco.ghosts.reference ? " · green ghost: eco reference" : "") + (eco.ghosts.best ? " · blue ghost: your best" : ""), 10, 20);
}
function gauge(g, cx, cy, r, value, max, label, unit, marks) {
  const a0 = 0.75 * Math.PI, span = 1.5 * Math.PI, ang = (v) => a0 + span * clamp(v / max, 0, 1);
  g.lineWidth = 12; g.strokeStyle = "#39434c"; g.beginPath(); g.arc(cx, cy, r, a0, a0 + span); g.stroke();
  for (const m of marks) { g.strokeStyle = m.color; g.lineWidth = m.width || 12; g.beginPath(); g.arc(cx, cy, r, ang(m.from), ang(m.to)); g.stroke(); }
  g.strokeStyle = "#eee"; g.lineWidth = 3; g.beginPath(); g.moveTo(cx, cy);
  g.lineTo(cx + Math.cos(ang(value)) * (r - 8), cy + Math.sin(ang(value)) * (r - 8)); g.stroke();
  g.fillStyle = "#eee"; g.textAlign = "center"; g.font = "bold 22px sans-serif"; g.fillText(value.toFixed(0), cx, cy + 40);
  g.font = "13px sans-serif"; g.fillText(`${label} [${unit}]`, cx, cy + 60);
}
function drawGauges() {
  const c = $("gauges"), g = c.getContext("2d"); g.clearRect(0, 0, c.width, c.height);
  const s = eco.state || { speed_km_h: 0, rpm: 0, limit_km_h: 0 };
  const lim = s.limit_km_h || 0, marks = [];
  if (eco.aids && lim) marks.push({ from: lim * 0.85, to: lim, color: "#3a7" });        // ideal-speed band
  if (lim) marks.push({ from: lim, to: lim + 2, color: "#e33", width: 20 });              // the limit
  gauge(g, 160, 120, 95, s.speed_km_h || 0, 180, "speed", "km/h", marks);
  gauge(g, 480, 120, 95, s.rpm || 0, 7000, "engine", "rev/min",
        [{ from: 6000, to: 7000, color: "#e33" }].concat(eco.aids ? [{ from: 1200, to: 2500, color: "#3a7", width: 5 }] : []));
}
function drawPedal() {
  const c = pedalCanvas, g = c.getContext("2d"), W = c.width, H = c.height, d = RAMP.dead_zone;
  const xOf = (lever) => (lever + 1) / 2 * W;
  g.clearRect(0, 0, W, H);
  g.fillStyle = "#c33"; g.fillRect(0, 8, xOf(-d), H - 16);
  g.fillStyle = "#888"; g.fillRect(xOf(-d), 8, xOf(d) - xOf(-d), H - 16);
  g.fillStyle = "#3a3"; g.fillRect(xOf(d), 8, W - xOf(d), H - 16);
  const lever = input.single ? input.lever : input.throttle > 0 ? d + input.throttle * (1 - d) : input.brake > 0 ? -(d + input.brake * (1 - d)) : 0;
  g.fillStyle = "white"; g.fillRect(xOf(lever) - 3, 0, 6, H);
  const s = eco.state;
  if (s) {   // the pedal the sim applied, as a thin mark
    const ap = s.throttle > 0 ? d + s.throttle * (1 - d) : s.brake > 0 ? -(d + s.brake * (1 - d)) : 0;
    g.fillStyle = "#ffd24a"; g.fillRect(xOf(ap) - 1, 0, 2, H);
  }
}
let frames = 0, statesAtLast = 0, lastRate = performance.now();
function frame() {
  if (eco.phase !== "menu") { drawRoad(); drawGauges(); drawPedal(); }
  frames++; eco.stats.frames++;
  const now = performance.now();
  if (now - lastRate >= 1000) {
    eco.stats.frameRateHz = frames * 1000 / (now - lastRate);
    eco.stats.stateRateHz = (eco.stats.states - statesAtLast) * 1000 / (now - lastRate);
    frames = 0; statesAtLast = eco.stats.states; lastRate = now;
  }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

// ---------------------------------------------------------------- results
function showResults(m) {
  show("results");
  const lv = eco.hello && eco.hello.levels.find((l) => l.name === m.level);
  $("r-title").textContent = lv ? lv.title : m.level;
  const tb = document.querySelector("#r-table tbody"); tb.textContent = "";
  if (m.abandoned) { $("r-verdict").textContent = "Drive abandoned: not scored."; $("r-stars").textContent = ""; $("r-plot").src = ""; return; }
  $("r-verdict").textContent = `eco-bag verify: ${m.verdict} — ${m.admitted ? "entered on the leaderboard" : "not entered on the leaderboard"}` +
    (m.finished ? "" : ` (${m.why}: not finished)`) + (m.beats_par ? " · par beaten: next level unlocked" : "");
  $("r-stars").textContent = "★".repeat(m.stars) + "☆".repeat(3 - m.stars);
  const ref = m.reference || {};
  const rows = [["Fuel", `${m.fuel_l.toFixed(3)} L`, m.par_fuel_l != null ? `par ${m.par_fuel_l.toFixed(3)} L` : ""],
    ["Consumption", `${fmt(m.l_per_100km, 2)} L/100 km`, ref.l_per_100km != null ? `reference ${ref.l_per_100km.toFixed(2)}` : ""],
    ["Time", `${m.time_s.toFixed(1)} s`, lv ? `target ${lv.target_time_s} s` : ""],
    ["Speeding", `${m.speeding_s.toFixed(1)} s`, `${m.penalties.speeding} points`],
    ["Red lights", String(m.red_lights.length), `${m.penalties.red_lights} points`],
    ["Late", "", `${m.penalties.late} points`],
    ["Score", String(m.score), ""]];
  for (const r of rows) {
    const tr = document.createElement("tr");
    for (const v of r) { const td = document.createElement("td"); td.textContent = v; tr.appendChild(td); }
    tb.appendChild(tr);
  }
  $("r-plot").src = m.plot ? m.plot + "?t=" + Date.now() : "";
}

connect();
