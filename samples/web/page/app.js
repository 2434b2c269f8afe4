// The page: a model (a sample or the editor's text, also carried in the URL fragment) is
// analysed once by the engine in WebAssembly (every actuator under the same motion): the
// charts, the trace and the comparison read its stored steps. The slider and play/pause
// move the motion coordinate continuously: the motion's compiled program is evaluated at
// the slider's exact coordinate (continuing from the previous one), and each shown
// actuator's program gives the forces in that configuration — the drawing, the reaction
// arrows and the table show them.
"use strict";

const $ = (id) => document.getElementById(id);
const DEG = 180 / Math.PI;
const TOLERANCE = 1e-9;  // two reactions count as equal below 1e-9 of the largest (as `dyad report`)

const state = {
  dyad: null, model: null, analysis: null, data: null, structure: null, sampleId: null,
  step: 0, position: 0, set: 0, compare: -1, joint: 0, component: "magnitude", trace: -1, playing: null, direction: 1,
  generation: 0, analysisMs: 0, drawMs: 0,
  // The compiled programs of the model: the motion's (kinematics) and one per actuator set
  // (forces), the position they last solved, and the evaluation at the slider's coordinate.
  programs: null, current: null, evaluateMs: 0, evaluateTimes: [],
};

// ---------------------------------------------------------------------------------------
// The URL fragment: #sample=ID for an unchanged sample, #model=BASE64URL(UTF-8 text) else.

function encodeModel(text) {
  const bytes = new TextEncoder().encode(text);
  let binary = "";
  for (const b of bytes) binary += String.fromCharCode(b);
  return btoa(binary).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

function decodeModel(code) {
  const binary = atob(code.replace(/-/g, "+").replace(/_/g, "/"));
  return new TextDecoder().decode(Uint8Array.from(binary, (c) => c.charCodeAt(0)));
}

function fragment() {
  const params = new URLSearchParams(location.hash.slice(1));
  if (params.has("model")) {
    try { return { text: decodeModel(params.get("model")), sample: null }; } catch { /* fall through to the default */ }
  }
  const sample = DYAD_SAMPLES.find((s) => s.id === params.get("sample")) ?? DYAD_SAMPLES[0];
  return { text: sample.text, sample: sample.id };
}

function updateFragment() {
  const sample = DYAD_SAMPLES.find((s) => s.id === state.sampleId);
  const text = $("model").value;
  const hash = sample && sample.text === text ? `#sample=${sample.id}` : `#model=${encodeModel(text)}`;
  history.replaceState(null, "", hash);
}

// ---------------------------------------------------------------------------------------
// Analysis.

function release() {
  releasePrograms();
  if (state.analysis) state.analysis.delete();
  if (state.model) state.model.delete();
  state.analysis = state.model = null;
}

function releasePrograms() {
  if (state.programs) {
    state.programs.motion.delete();
    for (const p of state.programs.sets) if (p) p.delete();
  }
  state.programs = state.current = null;
}

/// Compiles the motion's program (kinematics only) and one program per actuator set.
function compilePrograms() {
  releasePrograms();
  const motion = state.model.compile(undefined, "kinematics");
  if (!motion.ok) return;
  const sets = state.data.sets.map((set) => {
    const compiled = state.model.compile(set.actuators);
    return compiled.ok ? compiled.program : null;
  });
  const drivers = state.structure.motion.drivers;
  state.programs = {
    motion: motion.program, sets, position: null,
    speeds: drivers.map((d) => d.speed), accelerations: drivers.map((d) => d.acceleration),
  };
}

/// The motion's coordinates at a position along the sweep (a fractional step): each
/// driver's value interpolated between the two steps around it (the motion moves every
/// driver linearly from step to step).
function coordinatesAt(position) {
  const d = state.data, k = Math.min(Math.floor(position), d.steps - 1), t = position - k;
  return Float64Array.from({ length: d.dof }, (_, i) => {
    const a = d.coordinates[k * d.dof + i];
    return t === 0 ? a : a + t * (d.coordinates[(k + 1) * d.dof + i] - a);
  });
}

/// Evaluates the motion's program at `position`, walking from the position it solved last
/// through the steps in between (at most one step at a time, so that a numeric group's
/// Newton iteration starts next to its answer, as in the sweep).
function evaluateAt(position) {
  const p = state.programs;
  if (!p) return;
  const started = performance.now();
  const from = p.position ?? 0;
  if (p.position === null) p.motion.evaluate(coordinatesAt(0), p.speeds, p.accelerations);
  const direction = position > from ? 1 : -1;
  for (let k = direction > 0 ? Math.floor(from) + 1 : Math.ceil(from) - 1; direction * (position - k) > 0; k += direction)
    p.motion.evaluate(coordinatesAt(k), p.speeds, p.accelerations);
  const x = coordinatesAt(position);
  const motion = p.motion.evaluate(x, p.speeds, p.accelerations);
  p.position = position;
  state.current = { position, x, motion, forces: new Map() };
  state.evaluateMs = performance.now() - started;
}

/// The forces of actuator set s in the configuration evaluated last (computed once).
function forcesOf(s) {
  const c = state.current;
  if (!c || s < 0 || !state.programs.sets[s]) return null;
  if (!c.forces.has(s)) {
    const started = performance.now();
    c.forces.set(s, state.programs.sets[s].forces(state.programs.motion));
    state.evaluateMs += performance.now() - started;
  }
  return c.forces.get(s);
}

/// Reads everything the page shows out of the analysis, once.
function readAnalysis(structure, a) {
  const data = {
    steps: a.steps(), dof: a.dof(), coordinates: a.coordinates(), kinematicStatus: a.kinematicStatus(),
    linkValues: a.linkValues(), pointValues: a.pointValues(), sets: [], pairs: [], problems: [],
  };
  for (let k = 0; k < data.steps; k++) if (data.kinematicStatus[k] !== 0) data.problems.push([k, a.kinematicProblem(k)]);
  for (let s = 0; s < a.setCount(); s++) {
    const set = {
      name: a.setName(s), actuators: Array.from(a.setActuators(s)), status: a.status(s), efforts: a.efforts(s),
      rateRatios: a.rateRatios(s), reactions: a.reactions(s), plan: a.plan(s), conditioning: a.conditioning(s),
    };
    set.conditioningSet = new Set(set.conditioning.conditioning);
    let largest = 0;
    for (let i = 0; i < set.reactions.length; i += 4) {
      const m = Math.hypot(set.reactions[i], set.reactions[i + 1]);
      if (Number.isFinite(m)) largest = Math.max(largest, m);
    }
    set.largestReaction = largest;
    data.sets.push(set);
  }
  for (let p = 0; p < a.pairCount(); p++) data.pairs.push(a.pair(p));
  data.motionPlan = a.motionPlan();
  // The view: every position the points take over the sweep.
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  const include = (x, y) => { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); };
  structure.points.forEach((p) => include(p.position[0], p.position[1]));
  for (let i = 0; i < data.pointValues.length; i += 6)
    if (Number.isFinite(data.pointValues[i])) include(data.pointValues[i], data.pointValues[i + 1]);
  data.bounds = { x0, y0, x1, y1, w: x1 - x0, h: y1 - y0 };
  return data;
}

function analyse() {
  const text = $("model").value;
  release();
  state.generation++;
  const started = performance.now();
  const loaded = state.dyad.load(text, "model.yaml");
  if (!loaded.ok) return showError(loaded.error);
  const analysed = loaded.model.analyze();
  state.analysisMs = performance.now() - started;
  if (!analysed.ok) {
    loaded.model.delete();
    return showError(analysed.error);
  }
  state.model = loaded.model;
  state.analysis = analysed.analysis;
  state.structure = state.model.structure();
  state.data = readAnalysis(state.structure, state.analysis);
  compilePrograms();
  showModel();
  document.body.dataset.state = "ready";
  document.body.dataset.generation = String(state.generation);
}

function showError(error) {
  state.data = null;
  const list = $("errors");
  list.replaceChildren();
  const item = document.createElement("li");
  item.dataset.line = String(error.line);
  item.textContent = error.line > 0
    ? `line ${error.line}, column ${error.column}: ${error.element ? error.element + ": " : ""}${error.problem}`
    : error.message;
  item.addEventListener("click", () => selectLine(error.line));
  list.appendChild(item);
  $("editor-state").textContent = error.line > 0 ? `✗ error at line ${error.line}` : "✗ error";
  $("editor-state").className = "editor-state bad";
  markGutter(error.line);
  $("timing").textContent = "";
  $("stepstatus").textContent = "";
  document.body.dataset.state = "error";
  document.body.dataset.generation = String(state.generation);
}

function selectLine(line) {
  const lines = $("model").value.split("\n");
  let start = 0;
  for (let i = 0; i < line - 1 && i < lines.length; i++) start += lines[i].length + 1;
  $("model").focus();
  $("model").setSelectionRange(start, start + (lines[line - 1] ?? "").length);
  $("model").scrollTop = Math.max(0, (line - 5) * 16);
  syncGutter();
}

function markGutter(errorLine) {
  const count = $("model").value.split("\n").length;
  const gutter = $("gutter");
  gutter.replaceChildren();
  for (let i = 1; i <= count; i++) {
    const span = document.createElement("span");
    span.textContent = String(i);
    if (i === errorLine) { span.className = "error-line"; span.dataset.testid = "error-line"; }
    gutter.appendChild(span);
    gutter.appendChild(document.createTextNode("\n"));
  }
  syncGutter();
}

function syncGutter() { $("gutter").scrollTop = $("model").scrollTop; }

// ---------------------------------------------------------------------------------------
// Showing a model.

function option(select, value, text) {
  const o = document.createElement("option");
  o.value = String(value);
  o.textContent = text;
  select.appendChild(o);
}

function showModel() {
  const s = state.structure, d = state.data;
  $("title").textContent = `${s.name} — ${s.links.length - 1} moving links, ${s.joints.length} joints, DOF ${s.dof}`;
  $("errors").replaceChildren();
  for (const [k, problem] of d.problems.slice(0, 4)) {
    const li = document.createElement("li");
    li.className = "warning";
    li.textContent = `step ${k}: ${problem}`;
    $("errors").appendChild(li);
  }
  if (d.problems.length > 4) {
    const li = document.createElement("li");
    li.className = "warning";
    li.textContent = `… ${d.problems.length - 4} more steps that cannot be solved`;
    $("errors").appendChild(li);
  }
  markGutter(0);
  $("editor-state").textContent = `✓ ${d.steps} steps, ${d.sets.length} actuator sets analysed`;
  $("editor-state").className = "editor-state good";
  const driver = s.actuators[s.motion.drivers[0].actuator];
  $("slider").max = String(Math.max(0, d.steps - 1));
  state.position = Math.min(state.position, d.steps - 1);
  state.step = Math.round(state.position);
  $("slider").value = String(state.position);
  evaluateAt(state.position);
  // Actuator choices: keep the previous choice by name where it still exists.
  const keep = (select, names, fallback) => {
    const previous = select.selectedOptions[0]?.textContent;
    const i = names.indexOf(previous);
    return i >= 0 ? i : fallback;
  };
  const names = d.sets.map((set) => set.name);
  const chosen = keep($("actuator"), names, 0), compared = keep($("compare"), names, -1);
  $("actuator").replaceChildren();
  names.forEach((n, i) => option($("actuator"), i, n));
  state.set = names.length ? chosen : -1;
  $("actuator").value = String(state.set);
  $("compare").replaceChildren();
  option($("compare"), -1, "—");
  names.forEach((n, i) => option($("compare"), i, n));
  state.compare = compared !== state.set ? compared : -1;
  $("compare").value = String(state.compare);
  const jointName = $("joint").selectedOptions[0]?.textContent;
  $("joint").replaceChildren();
  s.joints.forEach((j, i) => option($("joint"), i, j.name));
  state.joint = Math.max(0, s.joints.findIndex((j) => j.name === jointName));
  $("joint").value = String(state.joint);
  $("trace").replaceChildren();
  option($("trace"), -1, "—");
  s.points.forEach((p, i) => option($("trace"), i, p.name));
  state.trace = defaultTrace();
  $("trace").value = String(state.trace);
  state.analyses = (state.analyses ?? 0) + 1;
  $("timing").textContent = state.analyses === 1
    ? `first analysis ${state.analysisMs.toFixed(1)} ms (includes compiling the engine)`
    : `analysis ${state.analysisMs.toFixed(1)} ms (${d.steps} steps × ${d.sets.length} actuators)`;
  $("effort-title").textContent = driver ? "Effort" : "";
  render();
}

/// The point with the longest path over the sweep among the points of links not jointed
/// to ground (a coupler's points), else among all points.
function defaultTrace() {
  const d = state.data, s = state.structure, P = s.points.length;
  const grounded = new Set();
  s.joints.forEach((j) => { if (j.links[0] === 0) grounded.add(j.links[1]); if (j.links[1] === 0) grounded.add(j.links[0]); });
  const floating = new Set();
  s.links.forEach((l, i) => { if (i > 0 && !grounded.has(i)) l.points.forEach((p) => floating.add(p)); });
  let best = -1, longest = 0;
  for (let p = 0; p < P; p++) {
    if (floating.size && !floating.has(p)) continue;
    let length = 0;
    for (let k = 1; k < d.steps; k++) {
      const a = ((k - 1) * P + p) * 6, b = (k * P + p) * 6;
      const step = Math.hypot(d.pointValues[b] - d.pointValues[a], d.pointValues[b + 1] - d.pointValues[a + 1]);
      if (Number.isFinite(step)) length += step;
    }
    if (length > longest * (1 + 1e-9)) { longest = length; best = p; }
  }
  return best;
}

function coordinateText(value) {
  const s = state.structure;
  const a = s.actuators[s.motion.drivers[0].actuator];
  return a.coordinateUnit === "rad" ? `${(value * DEG).toFixed(2)}°` : `${value.toPrecision(4)} m`;
}

function numberText(v, unit = "") {
  if (!Number.isFinite(v)) return "—";
  const abs = Math.abs(v);
  const text = abs !== 0 && (abs < 1e-3 || abs >= 1e5) ? v.toExponential(3) : v.toFixed(abs < 10 ? 3 : abs < 1000 ? 2 : 1);
  return unit ? `${text} ${unit}` : text;
}

function cell(row, text, value = undefined, className = "") {
  const td = document.createElement("td");
  td.textContent = text;
  if (value !== undefined) td.dataset.value = String(value);
  if (className) td.className = className;
  row.appendChild(td);
  return td;
}

function pairOf(a, b) {
  return state.data.pairs.find((p) => (p.first === a && p.second === b) || (p.first === b && p.second === a));
}

// ---------------------------------------------------------------------------------------
// Rendering one step: drawing, charts, readout.

function render() {
  const d = state.data;
  if (!d) return;
  const started = performance.now();
  const s = state.structure, k = state.step, J = s.joints.length;
  const set = d.sets[state.set], other = state.compare >= 0 ? d.sets[state.compare] : null;
  const pair = other ? pairOf(state.set, state.compare) : null;
  // The numbers shown: the programs' at the slider's coordinate, else the sweep's step.
  const c = state.current;
  const forces = c ? forcesOf(state.set) : null, otherForces = c && other ? forcesOf(state.compare) : null;
  const shown = {
    x: c ? c.x[0] : d.coordinates[k * d.dof],
    efforts: forces ? forces.efforts : set ? set.efforts.subarray(k * set.actuators.length, (k + 1) * set.actuators.length) : null,
    reactions: forces ? forces.reactions : set ? set.reactions.subarray(k * J * 4, (k + 1) * J * 4) : null,
    otherReactions: otherForces ? otherForces.reactions : other ? other.reactions.subarray(k * J * 4, (k + 1) * J * 4) : null,
  };
  $("coordinate").textContent = coordinateText(shown.x);
  $("coordinate").dataset.value = String(shown.x);
  $("coordinate").dataset.step = String(k);
  $("coordinate").dataset.position = String(c ? c.position : k);
  const where = c && c.position !== k ? `between steps ${Math.floor(c.position)} and ${Math.ceil(c.position)}` : `step ${k}`;
  const status = c ? DYAD_STATUS[c.motion.status] : DYAD_STATUS[d.kinematicStatus[k]];
  const forceStatus = forces ? (forces.ok || !c.motion.ok ? "" : DYAD_STATUS[forces.status]) : set && set.status[k] > 0 ? DYAD_STATUS[set.status[k]] : "";
  $("stepstatus").textContent = status !== "ok" ? `${where}: ${status}` : forceStatus ? `${where}: ${set.name} ${forceStatus}` : where;
  $("stepstatus").dataset.status = status;
  $("stepstatus").style.color = status !== "ok" || forceStatus ? "#b71c1c" : "#555";

  DyadDrawing.draw($("drawing"), {
    structure: s, data: d, step: k, plan: set ? set.plan : d.motionPlan,
    conditioning: set ? set.conditioningSet : new Set(), setActuators: set ? set.actuators : [],
    compareActuators: other ? other.actuators : [],
    pairConditioning: pair ? new Set(pair.predictedConditioning) : null, trace: state.trace,
    bounds: d.bounds, reactions: set ? set.reactions : null, size: state.size,
    forceScale: set && set.largestReaction > 0 ? (0.28 * Math.max(d.bounds.w, d.bounds.h)) / set.largestReaction : 0,
    largestReaction: set ? set.largestReaction : 0,
    current: c ? { ok: c.motion.assembled, pointValues: c.motion.pointValues, linkValues: c.motion.linkValues,
                   reactions: forces ? forces.reactions : null } : null,
  });
  renderLegend(set ? set.plan : d.motionPlan, set, other, pair);
  renderCharts(set, other, c ? shown : null, otherForces);
  renderReadout(set, other, pair, shown, J);
  state.drawMs = performance.now() - started;
}

function renderLegend(plan, set, other, pair) {
  const legend = $("legend");
  legend.replaceChildren();
  const add = (html) => { const span = document.createElement("span"); span.innerHTML = html; legend.appendChild(span); };
  plan.groups.forEach((g, i) => add(`<span class="swatch" style="background:${DyadDrawing.GROUP_COLOURS[i % DyadDrawing.GROUP_COLOURS.length]}"></span>${i + 1}. ${g.name} ${g.label.slice(g.label.indexOf("{"))} (${g.solver === "closed-form" ? "closed form" : "Newton"})`));
  if (pair) {
    add(`<span class="swatch" style="background:#d32f2f"></span>may differ between ${set.name} and ${other.name} (pair rule)`);
    add(`<span class="swatch" style="border:2px solid #2e7d32;background:#fff"></span>invariant for the pair`);
  } else if (set) {
    add(`<span class="swatch" style="background:#d32f2f"></span>conditioning: depends on ${set.name}`);
    add(`<span class="swatch" style="border:2px solid #212121;background:#fff"></span>not conditioned by ${set.name}`);
  }
  if (set) add(`<span class="swatch" style="background:#e65100"></span>reaction (first link on second), to scale`);
}

function deadMarks(set, x) {
  const marks = [], breaks = new Array(x.length).fill(false);
  if (!set) return { marks, breaks };
  const n = set.actuators.length;
  for (let k = 0; k < x.length; k++) if (set.status[k] === 3) marks.push(x[k]);
  if (n === 1)
    for (let k = 1; k < x.length; k++) {
      const a = set.rateRatios[k - 1], b = set.rateRatios[k];
      if (Number.isFinite(a) && Number.isFinite(b) && a * b < 0) {
        // A step reported as the dead point already has its mark.
        if (set.status[k - 1] !== 3 && set.status[k] !== 3) marks.push(x[k - 1] + ((x[k] - x[k - 1]) * a) / (a - b));
        breaks[k] = true;
      }
    }
  return { marks, breaks };
}

/// The charts: the sweep's curves, the cursor at the slider's coordinate with the values
/// evaluated there (`shown`, null without programs: the cursor at the step).
function renderCharts(set, other, shown, otherForces) {
  const d = state.data, s = state.structure, J = s.joints.length;
  const driver = s.actuators[s.motion.drivers[0].actuator];
  const angular = driver.coordinateUnit === "rad";
  const x = Float64Array.from({ length: d.steps }, (_, k) => d.coordinates[k * d.dof] * (angular ? DEG : 1));
  const failed = Array.from(d.kinematicStatus, (v) => v !== 0);
  const xLabel = `${driver.name} [${angular ? "°" : "m"}]`;
  const shownSets = [set, other].filter(Boolean);
  const colours = ["#c2185b", "#00897b"];
  const series = [], marks = [];
  const unitOf = (st) => st.actuators.map((a) => s.actuators[a].effortUnit).join();
  // Efforts share an axis only when their units agree (a torque and a force do not).
  shownSets.filter((st) => unitOf(st) === unitOf(set)).forEach((st, i) => {
    const dm = deadMarks(st, x);
    marks.push(...dm.marks);
    st.actuators.forEach((a, j) => {
      const n = st.actuators.length;
      series.push({
        values: Float64Array.from({ length: d.steps }, (_, k) => st.efforts[k * n + j]), colour: colours[i], dash: j ? [6, 3] : [],
        label: `${st.name}${n > 1 ? "." + s.actuators[a].name : ""} [${s.actuators[a].effortUnit}]`, breaks: dm.breaks,
      });
    });
  });
  const pick = (canvas, chart) => {
    const find = DyadCharts.draw(canvas, chart);
    canvas.onclick = (e) => { if (find) setPosition(find(e.offsetX)); };
  };
  const cursorX = shown ? shown.x * (angular ? DEG : 1) : undefined;
  // The cursor's values, series by series (the efforts of the shown sets, in order).
  const effortsAt = [];
  shown && [set, other].filter(Boolean).filter((st) => unitOf(st) === unitOf(set)).forEach((st) => {
    const e = st === set ? shown.efforts : otherForces ? otherForces.efforts : [];
    st.actuators.forEach((_, j) => effortsAt.push(e[j]));
  });
  pick($("effort-chart"), { x, series, step: state.step, cursor: shown ? { x: cursorX, values: effortsAt } : undefined, failed, deadMarks: marks, yLabel: "effort", xLabel });
  // What the charts mark, for the tests: dead points (coordinate) and unassemblable steps.
  $("effort-chart").dataset.deadPoints = JSON.stringify(deadMarks(set, x).marks);
  $("effort-chart").dataset.failedSteps = JSON.stringify(failed.flatMap((f, k) => (f ? [k] : [])));
  const component = state.component, j = state.joint;
  const value = (r, k) => {
    const b = (k * J + j) * 4;
    return component === "magnitude" ? Math.hypot(r[b], r[b + 1]) : r[b + { fx: 0, fy: 1, fn: 2, m: 3 }[component]];
  };
  const reactionSeries = shownSets.map((st, i) => ({
    values: Float64Array.from({ length: d.steps }, (_, k) => value(st.reactions, k)), colour: colours[i], dash: i ? [6, 3] : [],
    label: `under ${st.name}`, breaks: deadMarks(st, x).breaks,
  }));
  $("reaction-title").textContent = `[${component === "m" ? "N·m" : "N"}]`;
  const reactionsAt = shown ? [value(shown.reactions, 0), ...(other ? [otherForces ? value(otherForces.reactions, 0) : NaN] : [])] : [];
  pick($("reaction-chart"), { x, series: reactionSeries, step: state.step, cursor: shown ? { x: cursorX, values: reactionsAt } : undefined, failed, deadMarks: marks, yLabel: `${s.joints[j].name} ${component === "magnitude" ? "|F|" : component}`, xLabel });
}

/// The table: the effort and every joint's reaction of `shown` (one configuration).
function renderReadout(set, other, pair, shown, J) {
  const s = state.structure, table = $("readout");
  const head = table.tHead, body = table.tBodies[0];
  head.replaceChildren();
  body.replaceChildren();
  if (!set) return;
  const extra = s.joints.some((j) => j.type !== "revolute");
  const hr = head.insertRow();
  for (const h of ["joint", `under ${set.name}`, "fx [N]", "fy [N]", ...(extra ? ["fn [N]", "m [N·m]"] : []), "|F| [N]", ...(other ? [`|F| under ${other.name}`] : [])]) {
    const th = document.createElement("th");
    th.textContent = h;
    hr.appendChild(th);
  }
  const n = set.actuators.length;
  set.actuators.forEach((a, i) => {
    const row = body.insertRow();
    row.dataset.effort = s.actuators[a].name;
    cell(row, `effort of ${s.actuators[a].name}`);
    cell(row, "");
    const v = shown.efforts[i];
    const e = cell(row, numberText(v, s.actuators[a].effortUnit), v);
    e.colSpan = 2 + (extra ? 2 : 0) + 1;
    e.dataset.quantity = "effort";
    if (other) cell(row, "");
  });
  const predicted = pair ? new Set(pair.predictedConditioning) : null;
  s.joints.forEach((j, i) => {
    const row = body.insertRow();
    row.dataset.joint = j.name;
    cell(row, j.name);
    const conditioning = set.conditioningSet.has(i);
    if (predicted) cell(row, predicted.has(i) ? "may differ (pair)" : "invariant (pair)", undefined, predicted.has(i) ? "conditioning" : "invariant");
    else cell(row, conditioning ? "conditioning" : "not conditioned", undefined, conditioning ? "conditioning" : "invariant");
    const b = i * 4, r = shown.reactions;
    const quantities = [["fx", r[b]], ["fy", r[b + 1]], ...(extra ? [["fn", j.type === "revolute" ? NaN : r[b + 2]], ["m", j.type === "prismatic" ? r[b + 3] : NaN]] : [])];
    for (const [q, v] of quantities) {
      const td = cell(row, numberText(v), v);
      td.dataset.quantity = q;
    }
    cell(row, numberText(Math.hypot(r[b], r[b + 1])));
    if (other) cell(row, numberText(Math.hypot(shown.otherReactions[b], shown.otherReactions[b + 1])));
  });
  renderPair(set, other, pair);
}

function renderPair(set, other, pair) {
  const box = $("pair");
  box.replaceChildren();
  if (!pair) return;
  const s = state.structure, predicted = new Set(pair.predictedConditioning);
  const names = pair.predictedConditioning.length ? Array.from(pair.predictedConditioning, (j) => s.joints[j].name).join(", ") : "no joint";
  const p = document.createElement("div");
  p.innerHTML = `<b>${set.name} ↔ ${other.name}</b>: the pair rule predicts a difference at ${names}; every other joint's reaction is the same under both.`;
  box.appendChild(p);
  const table = document.createElement("table");
  table.id = "pair-table";
  const hr = table.createTHead().insertRow();
  for (const h of ["joint", "prediction", "max |ΔR| over the sweep", "measured"]) {
    const th = document.createElement("th");
    th.textContent = h;
    hr.appendChild(th);
  }
  const body = table.createTBody();
  let confirmed = true;
  s.joints.forEach((j, i) => {
    const row = body.insertRow();
    row.dataset.joint = j.name;
    const differs = pair.maxDifference[i] > TOLERANCE * pair.scale;
    const verdict = predicted.has(i) ? (differs ? "differs (as predicted)" : "conditioning but equal") : differs ? "DIFFERS: prediction violated" : "same (as predicted)";
    if (!predicted.has(i) && differs) confirmed = false;
    cell(row, j.name);
    cell(row, predicted.has(i) ? "conditioning" : "invariant", undefined, predicted.has(i) ? "conditioning" : "invariant");
    const td = cell(row, `${pair.maxDifference[i].toExponential(3)} N`, pair.maxDifference[i]);
    td.dataset.quantity = "maxDifference";
    cell(row, verdict);
  });
  box.appendChild(table);
  const v = document.createElement("div");
  v.className = "verdict";
  v.textContent = confirmed ? "verdict: prediction confirmed" : "verdict: PREDICTION VIOLATED";
  box.appendChild(v);
}

/// The drawing's size, read once (reading it at every redraw would force a layout).
function measure() {
  state.size = { width: $("drawing").clientWidth || 800, height: $("drawing").clientHeight || 470 };
}

/// Moves the motion to `position` (a fractional step: the slider's value) and evaluates
/// the mechanism there.
function setPosition(position) {
  state.position = Math.max(0, Math.min(position, state.data ? state.data.steps - 1 : 0));
  state.step = Math.round(state.position);
  $("slider").value = String(state.position);
  if (!state.data) return;
  evaluateAt(state.position);
  render();
  state.evaluateTimes.push(state.evaluateMs);
  if (state.evaluateTimes.length > 40) state.evaluateTimes.shift();
  const sorted = state.evaluateTimes.slice().sort((a, b) => a - b);
  $("evaluate-timing").textContent = `· slider: evaluate ${sorted[sorted.length >> 1].toFixed(2)} ms, redraw ${state.drawMs.toFixed(1)} ms`;
}

function togglePlay() {
  if (state.playing) {
    clearInterval(state.playing);
    state.playing = null;
    $("play").textContent = "▶";
    $("play").setAttribute("aria-label", "play");
    return;
  }
  $("play").textContent = "⏸";
  $("play").setAttribute("aria-label", "pause");
  state.playing = setInterval(() => {
    if (!state.data) return;
    // A quarter of a step per frame, through the coordinates between the steps.
    const last = state.data.steps - 1, stride = 0.25 * state.direction;
    if (state.position + stride > last || state.position + stride < 0) state.direction = -state.direction;
    setPosition(Math.max(0, Math.min(last, state.position + 0.25 * state.direction)));
  }, 40);
}

// ---------------------------------------------------------------------------------------
// Start.

let DYAD_STATUS = [];
let pending = null;

async function start() {
  for (const sample of DYAD_SAMPLES) option($("sample"), sample.id, sample.title);
  option($("sample"), "", "(edited model)");
  state.dyad = await createDyad();
  DYAD_STATUS = state.dyad.statusNames();
  const { text, sample } = fragment();
  state.sampleId = sample;
  $("sample").value = sample ?? "";
  $("model").value = text;
  markGutter(0);
  $("sample").addEventListener("change", () => {
    const sample = DYAD_SAMPLES.find((s) => s.id === $("sample").value);
    if (!sample) return;
    state.sampleId = sample.id;
    state.step = state.position = 0;
    $("model").value = sample.text;
    $("actuator").replaceChildren();
    $("compare").replaceChildren();
    $("joint").replaceChildren();
    analyse();
    updateFragment();
  });
  $("model").addEventListener("input", () => {
    markGutter(0);
    const sample = DYAD_SAMPLES.find((s) => s.id === state.sampleId);
    $("sample").value = sample && sample.text === $("model").value ? sample.id : "";
    clearTimeout(pending);
    pending = setTimeout(() => { analyse(); updateFragment(); }, 250);
  });
  $("model").addEventListener("scroll", syncGutter);
  $("slider").addEventListener("input", () => setPosition(Number($("slider").value)));
  $("play").addEventListener("click", togglePlay);
  $("actuator").addEventListener("change", () => {
    state.set = Number($("actuator").value);
    if (state.compare === state.set) { state.compare = -1; $("compare").value = "-1"; }
    render();
  });
  $("compare").addEventListener("change", () => {
    state.compare = Number($("compare").value);
    if (state.compare === state.set) { state.compare = -1; $("compare").value = "-1"; }
    render();
  });
  $("joint").addEventListener("change", () => { state.joint = Number($("joint").value); render(); });
  $("component").addEventListener("change", () => { state.component = $("component").value; render(); });
  $("trace").addEventListener("change", () => { state.trace = Number($("trace").value); render(); });
  $("share").addEventListener("click", async () => {
    updateFragment();
    try {
      await navigator.clipboard.writeText(location.href);
      $("share").textContent = "Link copied";
    } catch {
      window.prompt("Copy this link:", location.href);
    }
    setTimeout(() => { $("share").textContent = "Share link"; }, 1500);
  });
  window.addEventListener("hashchange", () => {
    const { text, sample } = fragment();
    if (text === $("model").value) return;
    state.sampleId = sample;
    $("sample").value = sample ?? "";
    $("model").value = text;
    analyse();
  });
  window.addEventListener("resize", () => { measure(); render(); });
  measure();
  analyse();
}

window.dyadPage = { state, evaluateAt, forcesOf };
start();
