// The page in a real browser: Debian's headless Chromium, driven over the DevTools protocol
// (--remote-debugging-pipe: JSON messages on file descriptors 3 and 4, no npm package),
// loads build/web/page from a local static server (python3 -m http.server on 127.0.0.1,
// started here). Checks: the default sample's numbers on the page (coordinate, efforts,
// every joint's reaction at every step of the slider, for both actuators; the pair table's
// measured differences) against the native tool's JSON to 1e-12; the slider between two
// steps against the compiled programs of the module run here under Node; a model with an error
// shows the native message at its line; a shared link (#model=…) opens the same model; no
// console error or exception; a screenshot of the page.
// Usage: node browser.test.mjs PAGE_DIR NATIVE_DYAD SAMPLES_DIR CHROMIUM SCREENSHOT.png
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";

import { Comparison, loadModule, nativeError, nativeJson } from "./common.mjs";

const [pageDir, tool, samplesDir, chromium, screenshot] = process.argv.slice(2);
const DEADLINE_MS = 120_000;
const children = [];
const profile = fs.mkdtempSync(path.join(os.tmpdir(), "dyad-chromium-"));

async function finish(code, message) {
  if (message) console.log(message);
  if (typeof browser !== "undefined") await Promise.race([browser.send("Browser.close"), new Promise((r) => setTimeout(r, 3000))]).catch(() => {});
  const exits = children.filter((c) => c.exitCode === null && c.signalCode === null)
    .map((c) => new Promise((resolve) => { c.once("exit", resolve); c.kill("SIGKILL"); }));
  await Promise.race([Promise.all(exits), new Promise((resolve) => setTimeout(resolve, 5000))]);
  try {
    fs.rmSync(profile, { recursive: true, force: true, maxRetries: 5, retryDelay: 200 });
  } catch (e) {
    console.log(`(could not remove the browser profile ${profile}: ${e.message})`);
  }
  process.exit(code);
}
const deadline = setTimeout(() => finish(1, `FAIL: the browser test did not finish within ${DEADLINE_MS / 1000} s`), DEADLINE_MS);

if (!chromium || !fs.existsSync(chromium)) finish(1, "FAIL: chromium not found (apt-get install -y chromium)");

/// python3 -m http.server on a free port of 127.0.0.1, serving the page's folder.
function startServer() {
  return new Promise((resolve, reject) => {
    const server = spawn("python3", ["-u", "-m", "http.server", "0", "--bind", "127.0.0.1", "--directory", pageDir],
                         { stdio: ["ignore", "pipe", "pipe"] });
    children.push(server);
    let output = "";
    const onData = (chunk) => {
      output += chunk;
      const m = output.match(/port (\d+)/);
      if (m) resolve(Number(m[1]));
    };
    server.stdout.on("data", onData);
    server.stderr.on("data", () => {});
    server.on("exit", (code) => reject(new Error(`http.server exited (${code}): ${output}`)));
  });
}

/// Chromium with the DevTools protocol on a pipe.
function startBrowser() {
  const browser = spawn(chromium, [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", `--user-data-dir=${profile}`, "--remote-debugging-pipe",
    "--window-size=1400,1000", "about:blank",
  ], { stdio: ["ignore", "ignore", "pipe", "pipe", "pipe"] });
  children.push(browser);
  browser.stderr.on("data", () => {});
  const input = browser.stdio[3], output = browser.stdio[4];
  let buffer = "", id = 0;
  const waiting = new Map(), listeners = [];
  output.on("data", (chunk) => {
    buffer += chunk.toString("utf8");
    let end;
    while ((end = buffer.indexOf("\0")) >= 0) {
      const message = JSON.parse(buffer.slice(0, end));
      buffer = buffer.slice(end + 1);
      if (message.id !== undefined && waiting.has(message.id)) {
        const { resolve, reject } = waiting.get(message.id);
        waiting.delete(message.id);
        if (message.error) reject(new Error(`${message.error.message}`));
        else resolve(message.result);
      } else for (const listen of listeners) listen(message);
    }
  });
  const send = (method, params = {}, sessionId = undefined) => new Promise((resolve, reject) => {
    const message = { id: ++id, method, params };
    if (sessionId) message.sessionId = sessionId;
    waiting.set(message.id, { resolve, reject });
    input.write(JSON.stringify(message) + "\0");
  });
  return { send, listeners };
}

const port = await startServer();
var browser = startBrowser();
const { targetId } = await browser.send("Target.createTarget", { url: "about:blank" });
const { sessionId } = await browser.send("Target.attachToTarget", { targetId, flatten: true });
const page = (method, params) => browser.send(method, params, sessionId);
const consoleProblems = [];
browser.listeners.push((m) => {
  if (m.sessionId !== sessionId) return;
  if (m.method === "Runtime.consoleAPICalled" && (m.params.type === "error" || m.params.type === "warning"))
    consoleProblems.push(`console.${m.params.type}: ${m.params.args.map((a) => a.value ?? a.description).join(" ")}`);
  if (m.method === "Runtime.exceptionThrown") consoleProblems.push(`exception: ${m.params.exceptionDetails.exception?.description ?? m.params.exceptionDetails.text}`);
  if (m.method === "Log.entryAdded" && m.params.entry.level === "error") consoleProblems.push(`log: ${m.params.entry.text} ${m.params.entry.url ?? ""}`);
});
await page("Runtime.enable");
await page("Log.enable");
await page("Page.enable");
await page("Emulation.setDeviceMetricsOverride", { width: 1400, height: 1000, deviceScaleFactor: 1, mobile: false });

async function evaluate(expression) {
  const r = await page("Runtime.evaluate", { expression, awaitPromise: true, returnByValue: true });
  if (r.exceptionDetails) throw new Error(`in the page: ${r.exceptionDetails.exception?.description ?? r.exceptionDetails.text}`);
  return r.result.value;
}

/// Waits until the page has analysed something newer than `after` (body[data-generation]).
async function settled(after = 0) {
  for (let i = 0; i < 600; i++) {
    const g = await evaluate(`Number(document.body?.dataset.generation || 0)`);
    if (g > after) return evaluate(`({state: document.body.dataset.state, generation: Number(document.body.dataset.generation)})`);
    await new Promise((r) => setTimeout(r, 50));
  }
  throw new Error("the page never finished its analysis");
}

/// Opens `url` in a fresh document (about:blank first, so that a URL differing only in
/// its fragment loads anew) and waits for its first analysis.
async function open(url) {
  for (const target of ["about:blank", url]) {
    const loaded = new Promise((resolve) => {
      const listen = (m) => {
        if (m.sessionId === sessionId && m.method === "Page.loadEventFired") {
          browser.listeners.splice(browser.listeners.indexOf(listen), 1);
          resolve();
        }
      };
      browser.listeners.push(listen);
    });
    await page("Page.navigate", { url: target });
    await loaded;
  }
  return settled(0);
}

const tests = [];
const test = (name, body) => tests.push({ name, body });
const base = `http://127.0.0.1:${port}/index.html`;
const fourbar = path.join(samplesDir, "fourbar.yaml");

test("the default sample: every step's numbers on the page agree with the native tool to 1e-12", async () => {
  const opened = await open(base);
  assert.equal(opened.state, "ready");
  const native = nativeJson(tool, fourbar).analyze;
  // Walk the slider through every step under each actuator, reading the readout's cells.
  const readings = await evaluate(`(async () => {
    const out = [];
    const slider = document.getElementById("slider"), actuator = document.getElementById("actuator");
    for (const option of actuator.options) {
      actuator.value = option.value;
      actuator.dispatchEvent(new Event("change"));
      for (let k = 0; k <= Number(slider.max); k++) {
        slider.value = String(k);
        slider.dispatchEvent(new Event("input"));
        const reading = { set: option.textContent, step: Number(document.getElementById("coordinate").dataset.step),
                          coordinate: Number(document.getElementById("coordinate").dataset.value), efforts: {}, joints: {} };
        for (const row of document.querySelectorAll("#readout tr[data-effort]"))
          reading.efforts[row.dataset.effort] = Number(row.querySelector("[data-quantity=effort]").dataset.value);
        for (const row of document.querySelectorAll("#readout tr[data-joint]")) {
          reading.joints[row.dataset.joint] = {};
          for (const td of row.querySelectorAll("[data-quantity]")) reading.joints[row.dataset.joint][td.dataset.quantity] = Number(td.dataset.value);
        }
        out.push(reading);
      }
    }
    return out;
  })()`);
  assert.equal(readings.length, native.actuators.length * native.steps.length);
  const comparison = new Comparison();
  for (const r of readings) {
    const n = native.steps[r.step];
    comparison.add("coordinate", `step ${r.step} coordinate`, r.coordinate, n.coordinates[0]);
    const a = n.actuators[r.set];
    comparison.add(`${r.set} effort`, `step ${r.step} ${r.set}.effort`, r.efforts[r.set], a.effort);
    for (const [joint, values] of Object.entries(r.joints))
      for (const [q, v] of Object.entries(values))
        if (q in a.reactions[joint]) comparison.add(`${r.set} reactions`, `step ${r.step} ${r.set}.${joint}.${q}`, v, a.reactions[joint][q]);
  }
  assert.deepEqual(comparison.check().slice(0, 10), []);
  assert.ok(comparison.count >= native.steps.length * 2 * 10, `compared ${comparison.count} numbers`);
  console.log(`     ${comparison.count} numbers compared, largest difference ${comparison.worst.toExponential(2)} of the quantity's scale`);
});

/// The page's coordinate, efforts and reactions (the readout's cells) after moving the slider to `position`.
const readPage = (position) => `(() => {
  const slider = document.getElementById("slider");
  slider.value = String(${position});
  slider.dispatchEvent(new Event("input"));
  const c = document.getElementById("coordinate");
  const reading = { position: Number(c.dataset.position), coordinate: Number(c.dataset.value), step: Number(c.dataset.step),
                    status: document.getElementById("stepstatus").textContent, efforts: {}, joints: {} };
  for (const row of document.querySelectorAll("#readout tr[data-effort]"))
    reading.efforts[row.dataset.effort] = Number(row.querySelector("[data-quantity=effort]").dataset.value);
  for (const row of document.querySelectorAll("#readout tr[data-joint]")) {
    reading.joints[row.dataset.joint] = {};
    for (const td of row.querySelectorAll("[data-quantity]")) reading.joints[row.dataset.joint][td.dataset.quantity] = Number(td.dataset.value);
  }
  return reading;
})()`;

test("the slider between two steps: the page's numbers are the compiled programs' at that coordinate", async () => {
  // The module under Node: the four-bar's motion program walked to step 17, then to the
  // coordinate 37 % of the way to step 18; each actuator's forces in that configuration.
  const dyad = await loadModule(pageDir)();
  const model = dyad.load(fs.readFileSync(fourbar, "utf8"), "fourbar.yaml").model;
  const analysis = model.analyze().analysis, structure = model.structure();
  const x = analysis.coordinates(), driver = structure.motion.drivers[0];
  const position = 17.37, coordinate = x[17] + (position - 17) * (x[18] - x[17]);
  const motion = model.compile(undefined, "kinematics").program;
  for (let k = 0; k <= 17; k++) motion.evaluate(x[k], driver.speed, driver.acceleration);
  assert.equal(motion.evaluate(coordinate, driver.speed, driver.acceleration).ok, true);
  const expected = {};
  for (let s = 0; s < analysis.setCount(); s++) {
    const program = model.compile(Array.from(analysis.setActuators(s))).program;
    expected[analysis.setName(s)] = program.forces(motion);
    program.delete();
  }
  const readings = [];
  for (let s = 0; s < analysis.setCount(); s++) {
    await evaluate(`(() => { const a = document.getElementById("actuator"); a.value = "${s}"; a.dispatchEvent(new Event("change")); })()`);
    // Arrive from both sides: from step 0 and from the last step.
    for (const from of [0, analysis.steps() - 1]) {
      await evaluate(readPage(from));
      readings.push({ set: analysis.setName(s), ...(await evaluate(readPage(position))) });
    }
  }
  const comparison = new Comparison();
  for (const r of readings) {
    assert.equal(r.position, position);
    assert.equal(r.status, "between steps 17 and 18");
    comparison.add("coordinate", "coordinate", r.coordinate, coordinate);
    const e = expected[r.set];
    assert.equal(e.ok, true);
    comparison.add(`${r.set} effort`, `${r.set}.effort`, r.efforts[r.set], e.efforts[0]);
    structure.joints.forEach((j, i) => {
      for (const [q, v] of Object.entries(r.joints[j.name])) {
        const component = { fx: 0, fy: 1, fn: 2, m: 3 }[q];
        comparison.add(`${r.set} reactions`, `${r.set}.${j.name}.${q}`, v, e.reactions[i * 4 + component]);
      }
    });
  }
  assert.deepEqual(comparison.check().slice(0, 10), []);
  // The effort between the steps is not the value of either step (the slider is not rounded).
  const efforts = analysis.efforts(0);
  assert.ok(readings[0].efforts.motor !== efforts[17] && readings[0].efforts.motor !== efforts[18]);
  console.log(`     ${comparison.count} numbers at ${(coordinate * 180 / Math.PI).toFixed(3)}° compared, largest difference ${comparison.worst.toExponential(2)} of the quantity's scale`);
  motion.delete();
  analysis.delete();
  model.delete();
});

test("comparing the two actuators: the pair rule's joints and the measured differences agree with `dyad report`", async () => {
  const report = nativeJson(tool, fourbar).report;
  const rows = await evaluate(`(() => {
    const actuator = document.getElementById("actuator"), compare = document.getElementById("compare");
    actuator.value = "0"; actuator.dispatchEvent(new Event("change"));
    compare.value = "1"; compare.dispatchEvent(new Event("change"));
    return Array.from(document.querySelectorAll("#pair-table tbody tr"), (row) => ({
      joint: row.dataset.joint, prediction: row.cells[1].textContent,
      difference: Number(row.querySelector("[data-quantity=maxDifference]").dataset.value), verdict: row.cells[3].textContent }));
  })()`);
  const pair = report.comparison.pairs["motor~cylinder"];
  assert.deepEqual(rows.filter((r) => r.prediction === "conditioning").map((r) => r.joint), pair.predicted_conditioning);
  const comparison = new Comparison();
  for (const r of rows) {
    comparison.add("differences", r.joint, r.difference, report.comparison.joints[r.joint]["motor~cylinder"], pair.tolerance / 1e-9);
    assert.equal(r.verdict, pair.joints[r.joint]);
  }
  assert.deepEqual(comparison.check(), []);
});

test("the screenshot of the default sample, comparing motor and cylinder", async () => {
  // 66°: 40 % of the way from step 18 to step 19.
  await evaluate(`(() => { const s = document.getElementById("slider"); s.value = "18.4"; s.dispatchEvent(new Event("input")); })()`);
  const { data } = await page("Page.captureScreenshot", { format: "png" });
  fs.writeFileSync(screenshot, Buffer.from(data, "base64"));
  assert.ok(fs.statSync(screenshot).size > 20_000);
});

test("a model with an error shows the native tool's message at its line", async () => {
  const text = fs.readFileSync(fourbar, "utf8").replace("mass: 2.0", "mas: 2.0");
  const file = path.join(os.tmpdir(), `dyad-web-browser-${process.pid}.yaml`);
  fs.writeFileSync(file, text);
  const expected = nativeError(tool, file);
  fs.unlinkSync(file);
  const [, line, column, rest] = expected.match(/^[^:]+:(\d+):(\d+): (.*)$/);
  const before = await evaluate(`Number(document.body.dataset.generation)`);
  await evaluate(`(() => { const m = document.getElementById("model"); m.value = ${JSON.stringify(text)}; m.dispatchEvent(new Event("input")); })()`);
  const after = await settled(before);
  assert.equal(after.state, "error");
  const shown = await evaluate(`({ errors: Array.from(document.querySelectorAll("#errors li"), (li) => [li.textContent, li.dataset.line]),
                                   marked: Array.from(document.querySelectorAll("#gutter .error-line"), (s) => s.textContent),
                                   state: document.getElementById("editor-state").textContent, hash: location.hash })`);
  assert.deepEqual(shown.errors, [[`line ${line}, column ${column}: ${rest}`, line]]);
  assert.deepEqual(shown.marked, [line]);
  assert.equal(shown.state, `✗ error at line ${line}`);
  assert.ok(shown.hash.startsWith("#model="), "the edited model is in the URL fragment");
});

test("a shared link (#model=…) opens the same model", async () => {
  const text = fs.readFileSync(path.join(samplesDir, "pingpong.yaml"), "utf8").replace(/^name: .*$/m, "name: Shared ping-pong table");
  const code = Buffer.from(text, "utf8").toString("base64url");
  const opened = await open(`${base}#model=${code}`);
  assert.equal(opened.state, "ready");
  const seen = await evaluate(`({ text: document.getElementById("model").value, title: document.getElementById("title").textContent })`);
  assert.equal(seen.text, text);
  assert.match(seen.title, /^Shared ping-pong table — /);
});

test("the sample picker opens a sample by its fragment, and the page reports its analysis time", async () => {
  const opened = await open(`${base}#sample=stephenson3`);
  assert.equal(opened.state, "ready");
  const seen = await evaluate(`({ sample: document.getElementById("sample").value, timing: document.getElementById("timing").textContent,
                                  ms: window.dyadPage.state.analysisMs })`);
  assert.equal(seen.sample, "stephenson3");
  assert.match(seen.timing, /^first analysis \d+\.\d ms \(includes compiling the engine\)$/);
  await evaluate(`(() => { const s = document.getElementById("sample"); s.value = "pingpong"; s.dispatchEvent(new Event("change")); })()`);
  assert.match(await evaluate(`document.getElementById("timing").textContent`), /^analysis \d+\.\d ms \(31 steps × 2 actuators\)$/);
  // Whole analyses of every sample in this browser, and redraws of a slider drag
  // (reported, not a pass/fail threshold). The first runs are slow: the browser compiles
  // the module's code again, optimised, once it has run a little.
  const times = await evaluate(`(() => {
    const median = (x) => x.slice().sort((a, b) => a - b)[Math.floor(x.length / 2)];
    const out = {};
    for (const s of DYAD_SAMPLES) {
      const select = document.getElementById("sample");
      select.value = s.id; select.dispatchEvent(new Event("change"));
      const analyses = [], drags = [];
      for (let i = 0; i < 30; i++) {
        const m = window.dyadPage.state.dyad.load(s.text, s.file);
        const t0 = performance.now();
        const a = m.model.analyze();
        analyses.push(performance.now() - t0);
        a.analysis.delete(); m.model.delete();
      }
      const slider = document.getElementById("slider");
      for (let u = 0; u <= Number(slider.max); u += 0.37) {
        const t0 = performance.now();
        slider.value = String(u); slider.dispatchEvent(new Event("input"));
        drags.push(performance.now() - t0);
      }
      // The evaluation alone, many moves per timer reading (the browser's clock has a
      // coarse resolution): the motion's program walked to the next position, 0.37 of a
      // step further, and the chosen and the compared actuator's forces there.
      const page = window.dyadPage, last = Number(slider.max);
      const compare = document.getElementById("compare");
      if (compare.options.length > 2) { compare.value = "1"; compare.dispatchEvent(new Event("change")); }
      // Median of 80 batches of 25 moves (a batch preempted by the machine's other work
      // does not count, as for the analyses' median).
      let u = 0, direction = 1;
      const batches = [];
      for (let batch = 0; batch < 80; batch++) {
        const t0 = performance.now();
        for (let move = 0; move < 25; move++) {
          if (u + 0.37 * direction > last || u + 0.37 * direction < 0) direction = -direction;
          u += 0.37 * direction;
          page.evaluateAt(u);
          page.forcesOf(page.state.set);
          if (page.state.compare >= 0) page.forcesOf(page.state.compare);
        }
        batches.push((performance.now() - t0) / 25);
      }
      const perMove = median(batches.slice(10));
      out[s.id] = { first: analyses[0], analyze: median(analyses.slice(10)), draw: median(drags), evaluate: perMove,
                    compared: page.state.compare >= 0, steps: Number(slider.max) + 1 };
    }
    return out;
  })()`);
  for (const [id, t] of Object.entries(times))
    console.log(`     ${id}: whole analysis (${t.steps} steps, every actuator) ${t.analyze.toFixed(2)} ms (median; first run ${t.first.toFixed(1)} ms), slider move: evaluate ${(t.evaluate * 1000).toFixed(1)} µs (median of batches${t.compared ? ", two actuators' forces" : ""}), evaluate and redraw ${t.draw.toFixed(2)} ms (median)`);
});

test("the charts mark the native tool's dead points and the steps that cannot be assembled", async () => {
  const report = nativeJson(tool, path.join(samplesDir, "slider-crank.yaml")).report;
  await open(`${base}#sample=slider-crank`);
  const dead = await evaluate(`(() => {
    const actuator = document.getElementById("actuator");
    actuator.value = String(Array.from(actuator.options).findIndex((o) => o.textContent === "ram"));
    actuator.dispatchEvent(new Event("change"));
    return JSON.parse(document.getElementById("effort-chart").dataset.deadPoints);
  })()`);
  const expected = report.efforts.ram.dead_points.map((d) => (d.coordinate * 180) / Math.PI);
  assert.equal(expected.length, 2);
  assert.equal(dead.length, expected.length);
  dead.forEach((x, i) => assert.ok(Math.abs(x - expected[i]) <= 1e-9 * 360, `dead point ${x}° against ${expected[i]}°`));
  // A non-Grashof four-bar driven round a full turn: steps that cannot be assembled.
  const text = fs.readFileSync(fourbar, "utf8").replace("to: 140 deg", "to: 380 deg").replace("R: [1.0, 0]", "R: [1.3, 0]");
  const file = path.join(os.tmpdir(), `dyad-web-browser-gap-${process.pid}.yaml`);
  fs.writeFileSync(file, text);
  const native = nativeJson(tool, file).analyze;
  fs.unlinkSync(file);
  await open(`${base}#model=${Buffer.from(text, "utf8").toString("base64url")}`);
  const failed = await evaluate(`JSON.parse(document.getElementById("effort-chart").dataset.failedSteps)`);
  const nativeFailed = native.steps.filter((s) => s.status !== "ok").map((s) => s.step);
  assert.ok(nativeFailed.length > 0);
  assert.deepEqual(failed, nativeFailed);
  const warnings = await evaluate(`Array.from(document.querySelectorAll("#errors li.warning"), (li) => li.textContent)`);
  assert.equal(warnings[0], `step ${nativeFailed[0]}: ${native.steps[nativeFailed[0]].problem}`);
  // The slider between two steps that cannot be assembled: shown as such, no numbers.
  const k = nativeFailed.find((f) => nativeFailed.includes(f + 1));
  const inside = await evaluate(`(() => {
    const slider = document.getElementById("slider");
    slider.value = "${k + 0.5}"; slider.dispatchEvent(new Event("input"));
    return { status: document.getElementById("stepstatus").textContent,
             drawing: document.getElementById("drawing").textContent,
             efforts: Array.from(document.querySelectorAll("#readout [data-quantity=effort]"), (td) => td.dataset.value) };
  })()`);
  assert.equal(inside.status, `between steps ${k} and ${k + 1}: cannot-assemble`);
  assert.match(inside.drawing, /cannot be assembled at this coordinate/);
  assert.deepEqual(inside.efforts, ["NaN"]);
  // Back at an assembled step: the native numbers again.
  const good = native.steps.findIndex((st) => st.status === "ok");
  const back = await evaluate(readPage(good));
  assert.equal(back.status, `step ${good}`);
  const comparison = new Comparison();
  comparison.add("effort", "motor effort", back.efforts.motor, native.steps[good].actuators.motor.effort);
  assert.deepEqual(comparison.check(), []);
});

test("no console error, warning or exception on the way", async () => {
  assert.deepEqual(consoleProblems, []);
});

let failed = 0;
for (const { name, body } of tests) {
  try {
    await body();
    console.log(`ok   ${name}`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${name}\n     ${String(e.stack || e).split("\n").slice(0, 8).join("\n     ")}`);
  }
}
clearTimeout(deadline);
finish(failed === 0 ? 0 : 1, `${tests.length - failed} of ${tests.length} passed`);
