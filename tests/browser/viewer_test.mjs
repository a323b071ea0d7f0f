// Real-browser test of `brickcast serve`'s page (Debian chromium driven by playwright-core).
//
//   node viewer_test.mjs --brickcast build/brickcast --scene scenes/ml256.json
//        [--agents local:2] [--screenshot viewer.png] [--bench bench.json] [--timeout S]
//        [--render-args "--agents local:2"] [--keep DIR]
//
// It starts the server on a free loopback port, opens the page, waits for the first image,
// orbits by dragging (the image changes and an exact frame of the new version arrives), drags a
// transfer-function point (the image changes), saves the scene and the frame's EXR through the
// page's buttons, renders the saved scene with `brickcast render` and compares the two EXRs
// (max |diff| <= 1e-6: tools/compare_exr.py if the repo has it, else exr.mjs), types step 0
// (the error is shown) then a good step (a frame arrives).
// --bench adds a 60-step drag at 30 Hz and isolated view changes, timed from the page's send
// to the image on screen. The server is always killed at the end. Exit 0 only if all passed.

import { spawn, spawnSync } from "node:child_process";
import { once } from "node:events";
import fs from "node:fs";
import net from "node:net";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { compareExr } from "./exr.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, "../..");

function parseArgs(argv) {
  const o = { agents: "local:2", timeout: null, renderArgs: null, screenshot: process.env.BRICKCAST_SCREENSHOT || null,
    bench: process.env.BRICKCAST_BENCH || null, brickcast: process.env.BRICKCAST || null, scene: null, keep: null };
  for (let i = 2; i < argv.length; i++) {
    const a = argv[i], v = () => { if (i + 1 >= argv.length) throw new Error(`${a} needs a value`); return argv[++i]; };
    if (a === "--brickcast") o.brickcast = v();
    else if (a === "--scene") o.scene = v();
    else if (a === "--agents") o.agents = v();
    else if (a === "--screenshot") o.screenshot = v();
    else if (a === "--bench") o.bench = v();
    else if (a === "--timeout") o.timeout = Number(v());
    else if (a === "--render-args") o.renderArgs = v();
    else if (a === "--keep") o.keep = v();
    else if (a === "--serve-args") o.serveArgs = v();
    else if (a === "-h" || a === "--help") { console.log(fs.readFileSync(fileURLToPath(import.meta.url), "utf8").split("\n").slice(0, 15).join("\n")); process.exit(0); }
    else throw new Error(`unknown argument ${a}`);
  }
  if (!o.brickcast || !o.scene) throw new Error("usage: node viewer_test.mjs --brickcast PATH --scene SCENE.json [--agents local:2] [--screenshot out.png] [--bench out.json]");
  o.timeout ??= o.bench ? 240 : 120; // seconds for everything, the server's start included
  o.brickcast = path.resolve(o.brickcast);
  o.scene = path.resolve(o.scene);
  return o;
}

const t0 = Date.now();
const log = (...a) => console.log(`[${((Date.now() - t0) / 1000).toFixed(1).padStart(5)} s]`, ...a);
class TestFailure extends Error {}
const fail = (msg) => { throw new TestFailure(msg); };

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on("error", reject);
    s.listen(0, "127.0.0.1", () => { const { port } = s.address(); s.close(() => resolve(port)); });
  });
}

// ---- the server: its own process group, so that its agents go with it ----
let server = null;
const serverLog = [];
function startServer(o, port) {
  const args = ["serve", o.scene, "--agents", o.agents, "--bind", `127.0.0.1:${port}`,
    ...(o.serveArgs ? o.serveArgs.split(/\s+/).filter(Boolean) : [])];
  log("starting", o.brickcast, args.join(" "));
  server = spawn(o.brickcast, args, { detached: true, stdio: ["ignore", "pipe", "pipe"] });
  return new Promise((resolve, reject) => {
    let buf = "";
    const onData = (d) => {
      const s = d.toString();
      serverLog.push(s);
      if (serverLog.length > 400) serverLog.splice(0, serverLog.length - 400);
      buf += s;
      const m = buf.match(/brickcast: serving (https?:\/\/\S+)/);
      if (m) resolve(m[1]);
    };
    server.stdout.on("data", onData);
    server.stderr.on("data", onData);
    server.on("error", reject);
    server.on("exit", (code, sig) => reject(new TestFailure(`brickcast serve exited (${code ?? sig}) before printing its URL:\n${serverLog.join("")}`)));
  });
}
async function stopServer() {
  if (!server || server.exitCode !== null || server.signalCode !== null) return;
  const pid = server.pid;
  const gone = once(server, "exit").catch(() => {});
  try { process.kill(-pid, "SIGTERM"); } catch { return; }
  const timer = new Promise((r) => setTimeout(r, 3000, "timeout"));
  if ((await Promise.race([gone, timer])) === "timeout") {
    try { process.kill(-pid, "SIGKILL"); } catch { /* already gone */ }
    await gone;
  }
}

function run(cmd, args, what) {
  log("running", cmd, args.join(" "));
  const r = spawnSync(cmd, args, { encoding: "utf8", timeout: 90_000 });
  if (r.error) fail(`${what}: ${r.error.message}`);
  if (r.status !== 0) fail(`${what} exited ${r.status ?? r.signal}:\n${r.stdout}\n${r.stderr}`);
  return r;
}

// ---- the page ----
const pageErrors = [];
async function waitFor(page, what, fn, arg, timeout = 30_000) {
  try {
    return await (await page.waitForFunction(fn, arg, { timeout, polling: 20 })).jsonValue();
  } catch (e) {
    const st = await page.evaluate(() => ({
      version: brickcast.version, pending: brickcast.pendingEdits,
      frames: brickcast.frames.slice(-5), errors: brickcast.errors.slice(-3),
    })).catch(() => null);
    fail(`timed out after ${timeout / 1000} s waiting for ${what}; page state: ${JSON.stringify(st)}`);
  }
}
const lastFrame = (page) => page.evaluate(() => brickcast.frames[brickcast.frames.length - 1] ?? null);
// Every edit sent so far answered; returns the highest version they were given.
const settled = (page, what) => waitFor(page, `the server to answer ${what}`, () =>
  brickcast.pendingEdits === 0 ? Math.max(brickcast.version, ...brickcast.edits.map((e) => e.version ?? -1)) : false);
const exactOf = (page, version, what) => waitFor(page, `an exact frame of version ${version} (${what})`,
  (v) => brickcast.frames.find((f) => f.kind === "exact" && f.version >= v) ?? false, version, 60_000);

async function dragBy(page, from, dx, dy, steps, opts = {}) {
  await page.mouse.move(from.x, from.y);
  if (opts.shift) await page.keyboard.down("Shift");
  await page.mouse.down();
  for (let i = 1; i <= steps; i++) {
    await page.mouse.move(from.x + (dx * i) / steps, from.y + (dy * i) / steps);
    await page.waitForTimeout(opts.interval ?? 20);
  }
  await page.mouse.up();
  if (opts.shift) await page.keyboard.up("Shift");
}

async function viewCentre(page) {
  const b = await page.locator("#view").boundingBox();
  if (!b || b.width < 16) fail(`the image is not laid out: ${JSON.stringify(b)}`);
  return { x: b.x + b.width / 2, y: b.y + b.height / 2, box: b };
}

// The repo's own comparison when it has one, else exr.mjs (a small reader for what tinyexr writes).
function compareExrs(a, b) {
  const py = path.join(repo, "tools", "compare_exr.py");
  if (fs.existsSync(py)) return run("/usr/bin/python3", [py, a, b, "--max-abs", "1e-6"], "compare_exr.py").stdout.trim();
  const r = compareExr(a, b);
  if (!(r.maxAbs <= 1e-6)) fail(`the page's EXR differs from brickcast render's: max |diff| ${r.maxAbs} at ${JSON.stringify(r.at)}, ${r.nonzero} values differ`);
  return `${r.width}x${r.height} ${r.channels.join("")}, max |diff| ${r.maxAbs} (${r.nonzero} values differ)`;
}

const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s.length ? (s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2) : null; };
const pct = (xs, p) => { const s = [...xs].sort((a, b) => a - b); return s.length ? s[Math.min(s.length - 1, Math.floor((p / 100) * s.length))] : null; };
const r1 = (x) => (x == null ? null : Math.round(x * 10) / 10);

// Timing from the page's own clocks: each edit's send time, the version its ack gave it, and
// the time each frame was on screen (decoded into the <img>).
async function benchmark(page, o) {
  const c = await viewCentre(page);
  const result = { scene: o.scene, agents: o.agents, image: null, isolated: [], drag: null };
  result.image = await page.evaluate(() => brickcast.scene.image);

  // Isolated view changes: one small orbit, then wait for its exact frame.
  for (let i = 0; i < 5; i++) {
    const before = await page.evaluate(() => brickcast.edits.length);
    await dragBy(page, c, 12, 0, 1, { interval: 0 });
    const v = await settled(page, "an isolated view change");
    await exactOf(page, v, "isolated bench change");
    result.isolated.push(await page.evaluate(([n, v]) => {
      const e = brickcast.edits.slice(n).filter((x) => x.version != null);
      const sent = e[e.length - 1].changedAt ?? e[e.length - 1].sentAt;
      const coarse = brickcast.frames.find((f) => f.version === v && f.kind === "coarse");
      const exact = brickcast.frames.find((f) => f.version === v && f.kind === "exact");
      return { version: v, coarse_ms: coarse ? coarse.receivedAt - sent : null, exact_ms: exact.receivedAt - sent,
        coarse_scale: coarse ? coarse.scale : null, coarse_seconds: coarse ? coarse.seconds : null, exact_seconds: exact.seconds };
    }, [before, v]));
    await page.waitForTimeout(200);
  }

  // The drag: 60 mouse moves at 30 Hz on an absolute schedule, so slow steps do not stretch it.
  const nEdits = await page.evaluate(() => brickcast.edits.length);
  const nFrames = await page.evaluate(() => brickcast.frames.length);
  await page.mouse.move(c.x, c.y);
  await page.mouse.down();
  const start = Date.now();
  const dragStart = await page.evaluate(() => performance.now());
  for (let i = 1; i <= 60; i++) {
    const wait = start + (i * 1000) / 30 - Date.now();
    if (wait > 0) await new Promise((r) => setTimeout(r, wait));
    await page.mouse.move(c.x + 3 * i, c.y + Math.sin(i / 6) * 20);
  }
  const dragEnd = await page.evaluate(() => performance.now());
  await page.mouse.up();
  const vLast = await settled(page, "the drag");
  await exactOf(page, vLast, "after the drag");
  result.drag = await page.evaluate(([nEdits, nFrames, dragStart, dragEnd, vLast]) => {
    const edits = brickcast.edits.slice(nEdits).filter((e) => e.version != null);
    const frames = brickcast.frames.slice(nFrames);
    // A view change is the pointer event: the page may hold it back (one edit per animation
    // frame, none while the last one has no image), so latency counts from changedAt.
    const sentOf = new Map(edits.map((e) => [e.version, e.changedAt ?? e.sentAt]));
    const coarse = frames.filter((f) => f.kind === "coarse");
    const during = coarse.filter((f) => f.receivedAt >= dragStart && f.receivedAt <= dragEnd);
    // Own latency: a coarse frame from the send of the edit that made its version.
    const own = coarse.filter((f) => sentOf.has(f.version)).map((f) => f.receivedAt - sentOf.get(f.version));
    // Staleness: from each view change to the first image on screen of that version or a later one.
    const toScreen = edits.map((e) => { const f = frames.find((x) => x.version >= e.version); return f ? f.receivedAt - sentOf.get(e.version) : null; }).filter((x) => x != null);
    const exact = frames.find((f) => f.kind === "exact" && f.version === vLast);
    return {
      steps: 60, hz: 30, duration_ms: dragEnd - dragStart, edits_sent: edits.length,
      coarse_frames_during: during.length, coarse_fps: during.length / ((dragEnd - dragStart) / 1000),
      exact_frames_during: frames.filter((f) => f.kind === "exact" && f.receivedAt <= dragEnd).length,
      coarse_latency_ms: own, view_change_to_image_ms: toScreen,
      last_change_to_exact_ms: exact ? exact.receivedAt - sentOf.get(vLast) : null,
      coarse_scales: [...new Set(coarse.map((f) => f.scale))],
      coarse_seconds: coarse.map((f) => f.seconds), coarse_predicted_seconds: coarse.map((f) => f.predicted),
    };
  }, [nEdits, nFrames, dragStart, dragEnd, vLast]);

  const iso = result.isolated;
  const d = result.drag;
  result.summary = {
    isolated_coarse_ms_median: r1(median(iso.map((x) => x.coarse_ms).filter((x) => x != null))),
    isolated_exact_ms_median: r1(median(iso.map((x) => x.exact_ms))),
    drag_coarse_latency_ms_median: r1(median(d.coarse_latency_ms)),
    drag_coarse_latency_ms_p90: r1(pct(d.coarse_latency_ms, 90)),
    drag_view_change_to_image_ms_median: r1(median(d.view_change_to_image_ms)),
    drag_coarse_fps: r1(d.coarse_fps),
    drag_coarse_frame_ms_median: r1(1000 * median(d.coarse_seconds)),
    drag_coarse_predicted_ms_median: r1(1000 * median(d.coarse_predicted_seconds.filter((x) => x != null))),
    drag_last_change_to_exact_ms: r1(d.last_change_to_exact_ms),
    aim: "coarse <= 100 ms, >= 10 coarse frames/s during the drag",
  };
  result.summary.meets_aim = result.summary.drag_coarse_latency_ms_median != null && result.summary.drag_coarse_latency_ms_median <= 100 && d.coarse_fps >= 10;
  return result;
}

async function main() {
  const o = parseArgs(process.argv);
  if (!fs.existsSync(o.brickcast)) fail(`no binary at ${o.brickcast}`);
  const work = o.keep ? path.resolve(o.keep) : fs.mkdtempSync(path.join(os.tmpdir(), "brickcast-viewer-"));
  fs.mkdirSync(work, { recursive: true });
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "brickcast-chromium-"));
  let context = null;
  const overall = setTimeout(() => {
    console.error(`FAIL: the whole test took over ${o.timeout} s`);
    Promise.allSettled([stopServer(), context && context.close()]).finally(() => process.exit(2));
  }, o.timeout * 1000);
  try {
    const url = await startServer(o, await freePort());
    log("server at", url);
    context = await chromium.launchPersistentContext(profile, {
      executablePath: "/usr/bin/chromium",
      headless: true,
      args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"],
      viewport: { width: 1100, height: 760 },
      acceptDownloads: true,
    });
    const page = context.pages()[0] ?? (await context.newPage());
    page.on("pageerror", (e) => pageErrors.push(`page error: ${e.message}`));
    page.on("console", (m) => { if (m.type() === "error") pageErrors.push(`console error: ${m.text()}`); });
    await page.goto(url);

    // 1. The first image, then a settled exact one to start from.
    const first = await waitFor(page, "the first image", () => brickcast.frames[0] ?? false, undefined, 60_000);
    log(`first image: frame ${first.frame} ${first.kind} ${first.width}x${first.height} v${first.version}`);
    const attrs = await page.locator("#view").evaluate((el) => ({ kind: el.dataset.kind, frame: el.dataset.frame }));
    if (!attrs.kind || attrs.frame == null) fail(`#view lacks data-kind/data-frame: ${JSON.stringify(attrs)}`);
    const base = await exactOf(page, first.version, "the start");
    log(`exact image: frame ${base.frame} v${base.version} in ${base.seconds} s, hash ${base.hash}`);
    const size = await page.locator("#view").boundingBox();
    const img = await page.evaluate(() => brickcast.scene.image);
    if (Math.abs(size.width - img.width) > 1) fail(`the image is shown ${size.width} px wide, the scene's is ${img.width}`);

    // 2. Orbit by dragging.
    const c = await viewCentre(page);
    const nFrames = await page.evaluate(() => brickcast.frames.length);
    await dragBy(page, c, 80, 30, 10);
    const vOrbit = await settled(page, "the orbit");
    if (vOrbit <= base.version) fail(`the orbit made no new version (${vOrbit} after ${base.version})`);
    const orbited = await exactOf(page, vOrbit, "after the orbit");
    if (orbited.hash === base.hash) fail("the image did not change after orbiting");
    const kinds = await page.evaluate((n) => brickcast.frames.slice(n).map((f) => f.kind), nFrames);
    log(`orbit: v${vOrbit}, exact frame ${orbited.frame} after ${kinds.length} images (${kinds.filter((k) => k === "coarse").length} coarse)`);

    // 3. Drag the most opaque transfer-function point down.
    const pts = await page.evaluate(() => brickcast.points);
    let iMax = 0;
    pts.forEach((p, i) => { if (p[4] > pts[iMax][4]) iMax = i; });
    const at = await page.evaluate((i) => brickcast.tfPointClient(i), iMax);
    await dragBy(page, at, 0, 40, 5);
    const vTf = await settled(page, "the TF edit");
    const after = await page.evaluate(() => brickcast.points);
    if (!(after[iMax][4] < pts[iMax][4])) fail(`dragging TF point ${iMax} down did not lower its opacity (${pts[iMax][4]} -> ${after[iMax][4]})`);
    const tfFrame = await exactOf(page, vTf, "after the TF edit");
    if (tfFrame.hash === orbited.hash) fail("the image did not change after moving a TF point");
    log(`TF point ${iMax}: alpha ${pts[iMax][4]} -> ${after[iMax][4].toFixed(4)}, exact frame ${tfFrame.frame} v${vTf}`);

    if (o.screenshot) {
      await page.waitForTimeout(300); // the last progress message and agents table
      await page.screenshot({ path: path.resolve(o.screenshot), fullPage: true });
      log("screenshot", path.resolve(o.screenshot));
    }

    // 4. Early termination off through the tau input: `render` schedules the saved scene anew,
    // and with tau < 1 the schedule decides where each ray stops (contract §4, within 1 - tau),
    // so only tau = 1 makes the two frames equal to 1e-6.
    await page.fill("#tau", "1");
    await page.locator("#tau").evaluate((el) => el.dispatchEvent(new Event("change")));
    const vTau = await settled(page, "tau 1");
    const tauFrame = await exactOf(page, vTau, "with tau 1");
    log(`tau 1: exact frame ${tauFrame.frame} v${vTau}`);

    // 5. Save the scene and the frame's EXR through the buttons; render the scene; compare.
    const shown = await lastFrame(page);
    if (shown.kind !== "exact") fail(`the frame on screen is ${shown.kind}, expected exact before saving`);
    const save = async (id, name) => {
      const [dl] = await Promise.all([page.waitForEvent("download", { timeout: 30_000 }), page.click(`#${id}`)]);
      const p = path.join(work, name);
      await dl.saveAs(p);
      const failure = await dl.failure();
      if (failure) fail(`download ${name}: ${failure}`);
      return p;
    };
    const scenePath = await save("save-scene", "saved_scene.json");
    const exrPath = await save("download-exr", "viewer.exr");
    await save("download-png", "viewer.png");
    JSON.parse(fs.readFileSync(scenePath, "utf8"));
    const rendered = path.join(work, "render.exr");
    const renderArgs = o.renderArgs != null ? o.renderArgs.split(/\s+/).filter(Boolean) : ["--agents", o.agents];
    run(o.brickcast, ["render", scenePath, "-o", path.join(work, "render.png"), "--exr", rendered, ...renderArgs], "brickcast render of the saved scene");
    log("EXR of the page's frame equals brickcast render of the saved scene:", compareExrs(exrPath, rendered).split("\n").pop());

    // 6. A bad value through the step input: the error is shown; a good one renders.
    const nErr = await page.evaluate(() => brickcast.errors.length);
    await page.fill("#step", "0");
    await page.press("#step", "Enter");
    await page.locator("#step").evaluate((el) => el.blur());
    await waitFor(page, "the server's error", (n) => brickcast.errors.length > n, nErr, 10_000);
    const err = await page.evaluate(() => brickcast.errors[brickcast.errors.length - 1].message);
    const shownText = await page.locator("#error").innerText();
    if (!(await page.locator("#error").isVisible())) fail("#error is not visible after step 0");
    if (!shownText.includes(err)) fail(`#error says "${shownText}", the server said "${err}"`);
    if (!/step/.test(err)) fail(`the error does not name render.step: "${err}"`);
    log(`step 0 refused: "${err}"`);
    const originalStep = await page.evaluate(() => brickcast.scene.render?.step ?? null);
    const goodStep = originalStep === 0.75 ? 0.6 : 0.75;
    await page.fill("#step", String(goodStep));
    await page.press("#step", "Enter");
    await page.locator("#step").evaluate((el) => el.blur());
    const vStep = await settled(page, `step ${goodStep}`);
    const stepFrame = await exactOf(page, vStep, "after a good step");
    const st = await page.evaluate(() => brickcast.scene.render.step);
    if (st !== goodStep) fail(`the scene's step is ${st} after setting ${goodStep}`);
    log(`step ${goodStep}: exact frame ${stepFrame.frame} v${vStep}`);

    if (o.bench) {
      // Time the scene's own settings, not the step the error check left behind.
      await page.evaluate((step) => brickcast.sendEdit({ render: { step } }), originalStep);
      await exactOf(page, await settled(page, "the step restored"), "the step restored");
      const b = await benchmark(page, o);
      fs.writeFileSync(path.resolve(o.bench), JSON.stringify(b, null, 2) + "\n");
      log("bench:", JSON.stringify(b.summary));
    }
    if (pageErrors.length) fail(`the page reported errors:\n${pageErrors.join("\n")}`);
    console.log("viewer test: 1 passed, 0 failed");
    return 0;
  } catch (e) {
    console.error(`FAIL: ${e instanceof TestFailure ? e.message : e.stack}`);
    if (pageErrors.length) console.error(pageErrors.join("\n"));
    console.error(`--- server output (tail) ---\n${serverLog.join("").split("\n").slice(-40).join("\n")}`);
    console.log("viewer test: 0 passed, 1 failed");
    return 1;
  } finally {
    clearTimeout(overall);
    if (context) await context.close().catch(() => {});
    await stopServer();
    fs.rmSync(profile, { recursive: true, force: true });
    if (!o.keep) fs.rmSync(work, { recursive: true, force: true });
  }
}

process.on("SIGINT", () => { stopServer().finally(() => process.exit(130)); });
process.on("SIGTERM", () => { stopServer().finally(() => process.exit(143)); });
main().then((code) => process.exit(code), (e) => { console.error(e); stopServer().finally(() => process.exit(1)); });
