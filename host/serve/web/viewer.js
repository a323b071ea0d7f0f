// The brickcast viewer: one WebSocket to `brickcast serve` (docs/viewer.md), the frame on
// screen, a camera driven by the mouse, a transfer-function editor and the render settings.
// Plain ES2020, no build step: the server embeds this file as it is.

const $ = (id) => document.getElementById(id);
const token = new URLSearchParams(location.search).get("token");
const withToken = (path) => (token ? `${path}${path.includes("?") ? "&" : "?"}token=${encodeURIComponent(token)}` : path);

// ---- small vector helpers (cameras are plain [x, y, z] arrays, as in the scene JSON) ----
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const mul = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const len = (a) => Math.hypot(a[0], a[1], a[2]);
const norm = (a) => { const l = len(a); return l > 0 ? mul(a, 1 / l) : a.slice(); };
// Rodrigues' rotation of v about the unit axis k.
function rotate(v, k, angle) {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(mul(v, c), mul(cross(k, v), s)), mul(k, dot(k, v) * (1 - c)));
}
const clone = (x) => (x === undefined ? undefined : JSON.parse(JSON.stringify(x)));
const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));

// ---- colour maps: each maps s in [0, 1] to [r, g, b] in [0, 1] ----
function ramp(stops) {
  return (s) => {
    s = clamp(s, 0, 1) * (stops.length - 1);
    const i = Math.min(stops.length - 2, Math.floor(s)), f = s - i;
    return [0, 1, 2].map((c) => stops[i][c] + (stops[i + 1][c] - stops[i][c]) * f);
  };
}
const colormaps = {
  grayscale: (s) => [clamp(s, 0, 1), clamp(s, 0, 1), clamp(s, 0, 1)],
  viridis: ramp([[0.267, 0.005, 0.329], [0.283, 0.141, 0.458], [0.254, 0.265, 0.530], [0.207, 0.372, 0.553],
    [0.164, 0.471, 0.558], [0.128, 0.567, 0.551], [0.135, 0.659, 0.518], [0.267, 0.749, 0.441],
    [0.478, 0.821, 0.318], [0.741, 0.873, 0.150], [0.993, 0.906, 0.144]]),
  hot: ramp([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1]]),
  coolwarm: ramp([[0.230, 0.299, 0.754], [0.552, 0.690, 0.996], [0.866, 0.866, 0.866], [0.958, 0.604, 0.482],
    [0.706, 0.016, 0.150]]),
};
// The rgb of TF points [s, r, g, b, a] at s: linear between points, the end colours outside.
function pointsColour(p, s) {
  if (!p || p.length === 0) return [1, 1, 1];
  if (s <= p[0][0]) return p[0].slice(1, 4);
  for (let i = 1; i < p.length; i++) {
    if (s <= p[i][0]) {
      const f = p[i][0] > p[i - 1][0] ? (s - p[i - 1][0]) / (p[i][0] - p[i - 1][0]) : 1;
      return [1, 2, 3].map((c) => p[i - 1][c] + (p[i][c] - p[i - 1][c]) * f);
    }
  }
  return p[p.length - 1].slice(1, 4);
}
// "scene": the colours of the transfer function the session started with.
const sceneColour = (s) => pointsColour(state.sceneColours, s);
const colourAt = (s) => (state.colormap === "scene" ? sceneColour(s) : colormaps[state.colormap](s));

// ---- session state ----
const state = {
  ws: null,
  connected: false,
  version: null,
  scene: null,
  quality: null,
  volume: null,
  defaultWindow: null, // the contract's default window, known when the first scene had none
  histogram: null,
  sceneColours: null,
  camera: null, // the local camera: what the mouse edits and what is sent
  points: null, // the local transfer function points
  colormap: "scene",
  nextId: 1,
  pending: new Set(), // edit ids sent and neither acked nor refused
  maxAcked: -1, // the highest version an ack named
  dirty: { camera: false, tf: false },
  sendScheduled: false,
  drag: null, // the viewport gesture in progress
  tfDrag: -1, // the TF point being dragged
  selected: -1, // the selected TF point
  firstChangeAt: null, // when the oldest change not yet sent was made
  lastDragEdit: null, // the last edit flush() sent (its api.edits entry)
  lastFrameVersion: -1, // the newest version a frame message was for
  pendingFrame: null, // a frame message waiting for its PNG
  shown: null, // the frame on screen
  shownUrl: null,
  displayChain: Promise.resolve(),
};

// What the browser test reads (and a user can poke at from the console).
const MAX_LOG = 2000;
const pushCapped = (arr, x) => { arr.push(x); if (arr.length > MAX_LOG) arr.splice(0, arr.length - MAX_LOG); };
const api = {
  frames: [], // {frame, kind, version, width, height, receivedAt, seconds, hash}
  errors: [], // {id, message, at}
  edits: [], // {id, type, sentAt, changedAt?, version}; version set by the ack
  lastImageHash: null,
  get version() { return state.version; },
  get scene() { return state.scene; },
  get camera() { return clone(state.camera); },
  get points() { return clone(state.points); },
  // Edits sent and not yet answered, plus one waiting for the next animation frame.
  get pendingEdits() { return state.pending.size + (state.sendScheduled ? 1 : 0); },
  sendEdit: (set) => sendEdit(set),
  send: (msg) => sendMessage(msg),
  // The client (page) coordinates of TF point i, for tests that drag it.
  tfPointClient(i) {
    const r = tfCanvas.getBoundingClientRect(), p = state.points[i];
    return { x: r.left + sToX(p[0]), y: r.top + aToY(p[4]) };
  },
};
window.brickcast = api;

// ---- the WebSocket ----
let reconnectDelay = 500;
function connect() {
  const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}${withToken("/ws")}`;
  const ws = new WebSocket(url);
  ws.binaryType = "arraybuffer";
  state.ws = ws;
  setConnection("connecting…", "");
  ws.onopen = () => { state.connected = true; reconnectDelay = 500; setConnection("connected", "ok"); };
  ws.onclose = () => {
    state.connected = false;
    state.pending.clear();
    state.pendingFrame = null;
    setConnection(`disconnected; retrying in ${(reconnectDelay / 1000).toFixed(1)} s`, "bad");
    setTimeout(connect, reconnectDelay);
    reconnectDelay = Math.min(5000, reconnectDelay * 2);
  };
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") {
      let msg;
      try { msg = JSON.parse(ev.data); } catch (e) { showError(`unreadable message from the server: ${e.message}`); return; }
      onMessage(msg);
    } else {
      onPng(ev.data);
    }
  };
}
function setConnection(text, cls) {
  const el = $("connection");
  el.textContent = text;
  el.className = `conn ${cls}`;
}

function sendMessage(msg) {
  if (!state.ws || state.ws.readyState !== WebSocket.OPEN) return null;
  const id = state.nextId++;
  const full = { ...msg, id };
  state.ws.send(JSON.stringify(full));
  state.pending.add(id);
  pushCapped(api.edits, { id, type: full.type, sentAt: performance.now(), version: null });
  return id;
}
const sendEdit = (set) => sendMessage({ type: "edit", set });

// Camera and TF drags change state on every pointer event, but at most one edit goes out per
// animation frame, and none while the last one sent has no frame yet (up to MAX_WAIT_MS): the
// server supersedes the frame in flight at each new version, so edits faster than its coarse
// frames would cancel every one of them and leave the picture frozen mid-drag.
const MAX_WAIT_MS = 250;
function awaitingFrame() {
  const e = state.lastDragEdit;
  if (!e || performance.now() - e.sentAt > MAX_WAIT_MS) return false;
  if (e.version == null) return state.pending.has(e.id);
  return state.lastFrameVersion < e.version;
}
function scheduleSend() {
  state.firstChangeAt ??= performance.now();
  if (state.sendScheduled) return;
  state.sendScheduled = true;
  requestAnimationFrame(tick);
}
function tick() {
  if (!state.sendScheduled) return;
  if (awaitingFrame()) { requestAnimationFrame(tick); return; }
  flush();
}
function flush() {
  state.sendScheduled = false;
  const set = {};
  if (state.dirty.camera) set.camera = clone(state.camera);
  if (state.dirty.tf) set.transfer_function = { points: clone(state.points) };
  state.dirty.camera = state.dirty.tf = false;
  if (Object.keys(set).length && sendEdit(set) != null) {
    state.lastDragEdit = api.edits[api.edits.length - 1];
    state.lastDragEdit.changedAt = state.firstChangeAt; // the oldest pointer event it carries
  }
  state.firstChangeAt = null;
}

// The server's view is adopted only when nothing local is in flight, so that a drag is not
// pulled back by the scene messages of its own earlier edits.
function maybeAdopt() {
  if (!state.scene || state.drag || state.tfDrag >= 0 || state.sendScheduled || state.pending.size) return;
  if (state.version < state.maxAcked) return;
  state.camera = clone(state.scene.camera);
  state.points = clone(state.scene.transfer_function.points);
  if (state.selected >= state.points.length) state.selected = -1;
  drawTF();
}

function onMessage(msg) {
  switch (msg.type) {
    case "hello": onHello(msg); break;
    case "scene":
      state.version = msg.version;
      state.scene = msg.scene;
      state.quality = msg.quality ?? null;
      maybeAdopt();
      syncInputs();
      break;
    case "ack": {
      state.pending.delete(msg.id);
      state.maxAcked = Math.max(state.maxAcked, msg.version);
      const e = api.edits.find((x) => x.id === msg.id);
      if (e) e.version = msg.version;
      if (state.pending.size === 0) hideErrorIfOlderThan(msg.id);
      maybeAdopt();
      break;
    }
    case "error":
      if (msg.id != null) state.pending.delete(msg.id);
      pushCapped(api.errors, { id: msg.id ?? null, message: String(msg.message), at: performance.now() });
      showError(String(msg.message), msg.id);
      maybeAdopt();
      syncInputs();
      break;
    case "progress": onProgress(msg); break;
    case "frame":
      state.pendingFrame = msg;
      state.lastFrameVersion = Math.max(state.lastFrameVersion, msg.version);
      // The frame the held-back edit waited for: send it now rather than at the next tick.
      if (state.sendScheduled && !awaitingFrame()) flush();
      break;
    default: break; // newer servers may say more; nothing here depends on it
  }
}

function onHello(msg) {
  state.version = msg.version;
  state.scene = msg.scene;
  state.quality = msg.quality ?? null;
  state.volume = msg.volume;
  state.histogram = msg.histogram;
  state.defaultWindow = msg.default_window ?? (msg.scene.window ? state.defaultWindow : msg.window);
  state.sceneColours = clone(msg.scene.transfer_function.points);
  state.camera = clone(msg.scene.camera);
  state.points = clone(msg.scene.transfer_function.points);
  state.selected = -1;
  state.shown = null;
  state.lastDragEdit = null;
  state.lastFrameVersion = -1;
  const v = msg.volume || {};
  $("volume-info").textContent = [v.dims && v.dims.join("×"), v.type, v.description].filter(Boolean).join(" · ");
  sizeViewport();
  syncInputs();
  drawTF();
}

// The effective window: the scene's, else the default the server told us, else the histogram's range.
function effectiveWindow() {
  if (state.scene && Array.isArray(state.scene.window)) return state.scene.window;
  if (state.defaultWindow) return state.defaultWindow;
  if (state.histogram) return [state.histogram.lo, state.histogram.hi];
  return [0, 1];
}

// ---- frames ----
function sizeViewport() {
  const img = state.scene && state.scene.image;
  if (!img) return;
  const view = $("view");
  view.style.width = `${img.width}px`;
  view.style.aspectRatio = `${img.width} / ${img.height}`;
  const bg = img.background || [0, 0, 0];
  $("viewport").style.background = `rgb(${bg.map((c) => Math.round(clamp(c, 0, 1) * 255)).join(",")})`;
}

// FNV-1a over the PNG bytes: enough to tell the test that the picture changed.
function hashBytes(buf) {
  const b = new Uint8Array(buf);
  let h = 0x811c9dc5;
  for (let i = 0; i < b.length; i++) { h ^= b[i]; h = Math.imul(h, 0x01000193); }
  return (h >>> 0).toString(16).padStart(8, "0");
}

function onPng(buf) {
  const meta = state.pendingFrame;
  state.pendingFrame = null;
  if (!meta) return;
  // Decoding is asynchronous: a chain keeps frames on screen in arrival order.
  state.displayChain = state.displayChain.then(() => showFrame(meta, buf)).catch((e) => console.warn("frame not shown:", e));
}

async function showFrame(meta, buf) {
  const cur = state.shown;
  // Latest wins: never replace a newer version, nor an exact frame by a coarse one of its version.
  if (cur && (meta.version < cur.version || (meta.version === cur.version && cur.kind === "exact" && meta.kind !== "exact"))) return;
  const url = URL.createObjectURL(new Blob([buf], { type: "image/png" }));
  const view = $("view");
  view.src = url;
  try { await view.decode(); } catch (e) { /* a newer src replaced it; the attributes still follow */ }
  if (state.shownUrl) URL.revokeObjectURL(state.shownUrl);
  state.shownUrl = url;
  state.shown = meta;
  const hash = hashBytes(buf);
  api.lastImageHash = hash;
  view.dataset.kind = meta.kind;
  view.dataset.frame = String(meta.frame);
  view.dataset.version = String(meta.version);
  pushCapped(api.frames, {
    frame: meta.frame, kind: meta.kind, version: meta.version, width: meta.width, height: meta.height,
    scale: meta.scale, receivedAt: performance.now(), seconds: meta.seconds, predicted: meta.predicted_seconds, hash,
  });
  const badge = $("frame-badge");
  badge.textContent = meta.kind === "exact" ? "exact" : `coarse 1/${meta.scale ?? "?"}`;
  badge.className = meta.kind;
  showFrameInfo(meta);
  // The last progress message may predate the end of the frame: the frame itself says it is done.
  $("progress-line").textContent = `frame ${meta.frame} (${meta.kind}, v${meta.version}): done` + (meta.bricks != null ? `, ${meta.bricks} bricks` : "");
  $("progress").value = $("progress").max;
  if (meta.agents) showAgents(meta.agents, meta.lost);
}

function fmt(x, digits = 4) {
  return typeof x === "number" ? String(Number(x.toPrecision(digits))) : String(x ?? "–");
}

function showFrameInfo(m) {
  const st = m.settings || {};
  const parts = [
    `<b>on screen</b>: frame ${m.frame}, v${m.version}, <span class="${m.kind}">${m.kind}</span>`,
    `${m.width}×${m.height}` + (m.kind === "coarse" ? ` (image ÷${fmt(m.scale)}, step ×${fmt(m.step_factor)})` : ""),
    `step ${fmt(st.step)} · tau ${fmt(st.tau)} · ${st.tile_format ?? "–"} · shading ${st.shading ? "on" : "off"}` +
      (st.preintegrated ? " · pre-integrated" : ""),
    `${fmt(m.seconds, 3)} s` + (m.predicted_seconds != null ? ` (predicted ${fmt(m.predicted_seconds, 3)} s)` : "") + (m.late ? ` · late tiles ${m.late}` : "") + (m.superseded != null ? ` · superseded so far ${m.superseded}` : ""),
  ];
  $("frame-info").innerHTML = parts.map((p) => `<div>${p}</div>`).join("");
}

function onProgress(p) {
  const total = p.total || 0;
  $("progress-line").textContent = `frame ${p.frame} (${p.kind}, v${p.version}): ${p.done}/${total} bricks`;
  const bar = $("progress");
  bar.max = Math.max(1, total);
  bar.value = p.done || 0;
  if (p.agents) showAgents(p.agents, p.lost);
}

function showAgents(agents, lost) {
  const body = $("agents").tBodies[0];
  body.replaceChildren(...agents.map((a) => {
    const tr = document.createElement("tr");
    const busy = typeof a.busy === "number" ? `${(a.busy * 100).toFixed(0)} %` : "–";
    for (const t of [a.name, a.kind, a.jobs, busy]) {
      const td = document.createElement("td");
      td.textContent = t ?? "–";
      tr.append(td);
    }
    return tr;
  }));
  $("lost").textContent = lost ? `lost agents: ${lost}` : "";
  $("lost").className = lost ? "bad" : "";
}

// ---- errors ----
let errorShownFor = 0;
function showError(text, id) {
  $("error-text").textContent = `refused${id != null ? ` (#${id})` : ""}: ${text}`;
  $("error").hidden = false;
  errorShownFor = id ?? state.nextId;
}
// An accepted edit made after the refusal means the user moved on.
function hideErrorIfOlderThan(id) {
  if (!$("error").hidden && id > errorShownFor) $("error").hidden = true;
}

// ---- camera gestures on the viewport ----
const viewport = $("viewport");
const pointers = new Map(); // pointerId -> {x, y}, for two-finger touch

function pixelSize() {
  // World units per displayed pixel at the target's depth.
  const h = $("view").getBoundingClientRect().height || 1;
  const c = state.camera;
  if (c.projection === "orthographic") return c.height / h;
  return (2 * len(sub(c.eye, c.target)) * Math.tan(((c.fov_y || 30) * Math.PI) / 360)) / h;
}

function orbit(dx, dy) {
  const c = state.camera;
  const k = Math.PI / ($("view").getBoundingClientRect().height || 512); // half a turn per image height
  let up = norm(c.up);
  let v = rotate(sub(c.eye, c.target), up, -dx * k);
  const right = norm(cross(norm(mul(v, -1)), up));
  v = rotate(v, right, -dy * k);
  up = rotate(up, right, -dy * k);
  const f = norm(mul(v, -1));
  c.eye = add(c.target, v);
  c.up = norm(sub(up, mul(f, dot(up, f))));
}

function pan(dx, dy) {
  const c = state.camera;
  const f = norm(sub(c.target, c.eye));
  const right = norm(cross(f, c.up));
  const up = norm(cross(right, f));
  const d = add(mul(right, -dx * pixelSize()), mul(up, dy * pixelSize()));
  c.eye = add(c.eye, d);
  c.target = add(c.target, d);
}

function zoom(factor) {
  const c = state.camera;
  if (c.projection === "orthographic") {
    c.height = Math.max(1e-6, c.height * factor);
  } else {
    const v = sub(c.eye, c.target);
    c.eye = add(c.target, mul(v, Math.max(1e-3 / (len(v) || 1), factor)));
  }
}

function cameraChanged() {
  state.dirty.camera = true;
  scheduleSend();
}

viewport.addEventListener("contextmenu", (e) => e.preventDefault());
viewport.addEventListener("pointerdown", (e) => {
  if (!state.camera) return;
  viewport.focus();
  viewport.setPointerCapture(e.pointerId);
  pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
  state.drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 || e.button === 1 };
  e.preventDefault();
});
viewport.addEventListener("pointermove", (e) => {
  if (!state.drag || !pointers.has(e.pointerId)) return;
  if (pointers.size === 2) {
    // Pinch: zoom by the change of finger distance, pan by the midpoint's motion.
    const [a, b] = [...pointers.values()];
    const before = { d: Math.hypot(a.x - b.x, a.y - b.y), mx: (a.x + b.x) / 2, my: (a.y + b.y) / 2 };
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    const [a2, b2] = [...pointers.values()];
    const d2 = Math.hypot(a2.x - b2.x, a2.y - b2.y);
    if (before.d > 0 && d2 > 0) zoom(before.d / d2);
    pan((a2.x + b2.x) / 2 - before.mx, (a2.y + b2.y) / 2 - before.my);
    cameraChanged();
    return;
  }
  pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
  const dx = e.clientX - state.drag.x, dy = e.clientY - state.drag.y;
  state.drag.x = e.clientX;
  state.drag.y = e.clientY;
  if (dx === 0 && dy === 0) return;
  if (state.drag.pan || e.shiftKey) pan(dx, dy); else orbit(dx, dy);
  cameraChanged();
});
function endDrag(e) {
  pointers.delete(e.pointerId);
  if (pointers.size > 0) {
    const [p] = pointers.values();
    state.drag = { ...state.drag, x: p.x, y: p.y };
    return;
  }
  state.drag = null;
  maybeAdopt();
}
viewport.addEventListener("pointerup", endDrag);
viewport.addEventListener("pointercancel", endDrag);
viewport.addEventListener("wheel", (e) => {
  if (!state.camera) return;
  e.preventDefault();
  const px = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
  zoom(Math.exp(clamp(px, -400, 400) * 0.0015));
  cameraChanged();
}, { passive: false });

const typing = (e) => e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement || e.target instanceof HTMLTextAreaElement;
document.addEventListener("keydown", (e) => {
  if (typing(e) || e.ctrlKey || e.metaKey || e.altKey) return;
  if (e.key === "r" || e.key === "R") {
    sendMessage({ type: "reset_view" });
  } else if ((e.key === "Delete" || e.key === "Backspace") && state.selected >= 0) {
    deletePoint(state.selected);
    e.preventDefault();
  }
});

// ---- the transfer-function editor ----
const tfCanvas = $("tf-canvas");
const TF = { left: 8, right: 8, top: 8, strip: 12, gap: 4 };
const tfW = () => tfCanvas.clientWidth || 360;
const tfH = () => tfCanvas.clientHeight || 170;
const plotBottom = () => tfH() - TF.strip - TF.gap;
const sToX = (s) => TF.left + s * (tfW() - TF.left - TF.right);
const xToS = (x) => (x - TF.left) / (tfW() - TF.left - TF.right);
// Opacity on a square-root axis: the alphas that matter are often a few hundredths.
const aToY = (a) => plotBottom() - Math.sqrt(clamp(a, 0, 1)) * (plotBottom() - TF.top);
const yToA = (y) => clamp((plotBottom() - y) / (plotBottom() - TF.top), 0, 1) ** 2;

function drawTF() {
  const dpr = window.devicePixelRatio || 1;
  const w = tfW(), h = tfH();
  if (tfCanvas.width !== Math.round(w * dpr) || tfCanvas.height !== Math.round(h * dpr)) {
    tfCanvas.width = Math.round(w * dpr);
    tfCanvas.height = Math.round(h * dpr);
  }
  const g = tfCanvas.getContext("2d");
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  g.fillStyle = "#15171c";
  g.fillRect(0, 0, w, h);
  const bottom = plotBottom();

  // Histogram, log counts, placed by value so that it stays put when the window moves.
  const hist = state.histogram;
  if (hist && hist.counts && hist.counts.length) {
    const [wlo, whi] = effectiveWindow();
    const n = hist.counts.length, span = whi - wlo || 1;
    const maxLog = Math.max(...hist.counts.map((c) => Math.log1p(c))) || 1;
    g.fillStyle = "rgba(150, 160, 180, 0.45)";
    for (let i = 0; i < n; i++) {
      const v0 = hist.lo + ((hist.hi - hist.lo) * i) / n, v1 = hist.lo + ((hist.hi - hist.lo) * (i + 1)) / n;
      const x0 = sToX(clamp((v0 - wlo) / span, 0, 1)), x1 = sToX(clamp((v1 - wlo) / span, 0, 1));
      if (x1 <= x0) continue;
      const bh = (Math.log1p(hist.counts[i]) / maxLog) * (bottom - TF.top);
      g.fillRect(x0, bottom - bh, Math.max(1, x1 - x0), bh);
    }
  }
  const pts = state.points;
  if (!pts) return;

  // Colour strip: the colours the renderer will use, at each s.
  const x0 = sToX(0), x1 = sToX(1);
  for (let x = Math.floor(x0); x < x1; x++) {
    const rgb = tfColourAt(xToS(x + 0.5));
    g.fillStyle = `rgb(${rgb.map((c) => Math.round(clamp(c, 0, 1) * 255)).join(",")})`;
    g.fillRect(x, h - TF.strip, 1, TF.strip);
  }

  // Opacity curve: linear in alpha between points, drawn on the √ axis.
  g.strokeStyle = "#e8e8e8";
  g.lineWidth = 1.5;
  g.beginPath();
  for (let i = 0; i < pts.length; i++) {
    if (i === 0) { g.moveTo(sToX(pts[0][0]), aToY(pts[0][4])); continue; }
    const [sa, aa] = [pts[i - 1][0], pts[i - 1][4]], [sb, ab] = [pts[i][0], pts[i][4]];
    for (let k = 1; k <= 16; k++) { const f = k / 16; g.lineTo(sToX(sa + (sb - sa) * f), aToY(aa + (ab - aa) * f)); }
  }
  g.stroke();
  pts.forEach((p, i) => {
    g.beginPath();
    g.arc(sToX(p[0]), aToY(p[4]), i === state.selected ? 6 : 4.5, 0, 2 * Math.PI);
    g.fillStyle = `rgb(${[p[1], p[2], p[3]].map((c) => Math.round(clamp(c, 0, 1) * 255)).join(",")})`;
    g.fill();
    g.strokeStyle = i === state.selected ? "#ffd24a" : "#ffffff";
    g.lineWidth = i === state.selected ? 2.5 : 1.5;
    g.stroke();
  });
  const sel = state.selected >= 0 ? pts[state.selected] : null;
  $("tf-selected").textContent = sel ? `s ${fmt(sel[0], 3)} · α ${fmt(sel[4], 3)}` : "";
}

const tfColourAt = (s) => pointsColour(state.points, s);

function hitPoint(x, y) {
  let best = -1, bestD = 9;
  (state.points || []).forEach((p, i) => {
    const d = Math.hypot(sToX(p[0]) - x, aToY(p[4]) - y);
    if (d <= bestD) { best = i; bestD = d; }
  });
  return best;
}
const canvasXY = (e) => { const r = tfCanvas.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };
const recolour = (p) => { const [r, g, b] = colourAt(p[0]); p[1] = r; p[2] = g; p[3] = b; };
function tfChanged() {
  state.dirty.tf = true;
  scheduleSend();
  drawTF();
}
function deletePoint(i) {
  if (!state.points || state.points.length <= 2) return; // a transfer function needs two ends
  state.points.splice(i, 1);
  state.selected = -1;
  tfChanged();
}

tfCanvas.addEventListener("pointerdown", (e) => {
  if (!state.points || e.button !== 0) return;
  const [x, y] = canvasXY(e);
  const i = hitPoint(x, y);
  state.selected = i;
  if (i >= 0) {
    state.tfDrag = i;
    tfCanvas.setPointerCapture(e.pointerId);
  }
  drawTF();
});
tfCanvas.addEventListener("pointermove", (e) => {
  if (state.tfDrag < 0) return;
  const [x, y] = canvasXY(e);
  const pts = state.points, i = state.tfDrag, eps = 1e-4;
  const lo = i > 0 ? pts[i - 1][0] + eps : 0, hi = i < pts.length - 1 ? pts[i + 1][0] - eps : 1;
  pts[i][0] = lo <= hi ? clamp(xToS(x), lo, hi) : pts[i][0];
  pts[i][4] = yToA(y);
  if (state.colormap !== "scene") recolour(pts[i]);
  tfChanged();
});
const endTfDrag = () => { state.tfDrag = -1; maybeAdopt(); };
tfCanvas.addEventListener("pointerup", endTfDrag);
tfCanvas.addEventListener("pointercancel", endTfDrag);
tfCanvas.addEventListener("dblclick", (e) => {
  if (!state.points) return;
  const [x, y] = canvasXY(e);
  if (hitPoint(x, y) >= 0) return;
  const s = clamp(xToS(x), 0, 1);
  if (state.points.some((p) => Math.abs(p[0] - s) < 1e-4)) return;
  const p = [s, ...colourAt(s), yToA(y)];
  if (state.colormap === "scene") [p[1], p[2], p[3]] = tfColourAt(s);
  state.points.push(p);
  state.points.sort((a, b) => a[0] - b[0]);
  state.selected = state.points.indexOf(p);
  tfChanged();
});
tfCanvas.addEventListener("contextmenu", (e) => {
  e.preventDefault();
  const [x, y] = canvasXY(e);
  const i = hitPoint(x, y);
  if (i >= 0) deletePoint(i);
});

$("colormap").addEventListener("change", (e) => {
  state.colormap = e.target.value;
  if (!state.points) return;
  state.points.forEach(recolour);
  tfChanged();
});

// ---- window and render settings ----
function numberOrNull(input) {
  const t = input.value.trim();
  if (t === "") return null; // empty: back to the scene default (merge patch null removes the key)
  return Number(t);
}
function onWindowInput() {
  const lo = Number($("window-lo").value), hi = Number($("window-hi").value);
  if ($("window-lo").value.trim() === "" || $("window-hi").value.trim() === "") return;
  sendEdit({ window: [lo, hi] });
}
$("window-lo").addEventListener("change", onWindowInput);
$("window-hi").addEventListener("change", onWindowInput);
$("window-default").addEventListener("click", () => sendEdit({ window: null }));
$("step").addEventListener("change", (e) => sendEdit({ render: { step: numberOrNull(e.target) } }));
$("tau").addEventListener("change", (e) => sendEdit({ render: { tau: numberOrNull(e.target) } }));
$("tile-format").addEventListener("change", (e) => sendEdit({ render: { tile_format: e.target.value } }));
$("shading").addEventListener("change", (e) => sendEdit({ shading: { enabled: e.target.checked } }));
$("psnr").addEventListener("change", (e) => sendMessage({ type: "quality", psnr: numberOrNull(e.target) }));

// Inputs show the server's scene, except the one being typed in.
function syncInputs() {
  const sc = state.scene;
  if (!sc) return;
  const set = (id, v) => { const el = $(id); if (document.activeElement !== el) el.value = v; };
  const r = sc.render || {};
  set("step", r.step ?? 0.5);
  set("tau", r.tau ?? "");
  set("tile-format", r.tile_format ?? "rgba32f");
  if (document.activeElement !== $("shading")) $("shading").checked = !!(sc.shading && sc.shading.enabled);
  const [lo, hi] = effectiveWindow();
  set("window-lo", lo);
  set("window-hi", hi);
  const q = state.quality;
  set("psnr", q && q.psnr != null ? q.psnr : "");
  $("quality-info").textContent = q ? qualityText(q) : "";
  sizeViewport();
  drawTF();
}

function qualityText(q) {
  const c = q.chosen || {};
  const chosen = [c.step != null && `step ${fmt(c.step)}`, c.tau != null && `tau ${fmt(c.tau)}`, c.tile_format,
    c.preintegrated && "pre-integrated"].filter(Boolean).join(", ");
  return `PSNR ${fmt(q.psnr)} dB → ${chosen || "?"}` +
    (q.predicted_psnr != null ? ` (predicted ${fmt(q.predicted_psnr)} dB${q.met === false ? ", budget not met" : ""})` : "");
}

// ---- downloads carry the token ----
for (const id of ["download-png", "download-exr", "save-scene"]) {
  const a = $(id);
  a.href = withToken(a.getAttribute("href"));
}
$("error-close").addEventListener("click", () => { $("error").hidden = true; });
window.addEventListener("resize", drawTF);

drawTF();
connect();
