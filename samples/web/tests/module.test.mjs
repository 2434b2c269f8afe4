// The WebAssembly module alone, under Node: every sample against the native tool's JSON
// (structure, plans, conditioning, pair rule, every number of every step to 1e-12; the
// compiled programs through the same coordinates), model errors as values with the native messages, misuse as exact exceptions.
// Usage: node --no-experimental-fetch module.test.mjs PAGE_DIR NATIVE_DYAD SAMPLES_DIR
import assert from "node:assert/strict";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";

import { Comparison, loadModule, nativeError, nativeJson, samplePaths } from "./common.mjs";

const [pageDir, tool, samplesDir] = process.argv.slice(2);
const dyad = await loadModule(pageDir)();
const statusNames = dyad.statusNames();

// The one sample compared more loosely: its numeric group (the shelf and its alias) is
// swept to 1° before its dead point, where the rounding of sin/cos (the browser's C
// library is musl, the native one glibc) moves Newton's converged answer by ~2e-12.
const LOOSER = { "shelf-alias.yaml": 1e-11 };
// The compiled program solves that group's equilibrium by its own kernel (the scaled block
// J_kkᵀλ = W), not the analysis's reactions solve: near the dead point, where the effort is
// ill-conditioned, the two differ by up to 1.4e-11 of the effort's scale (aliasMotor, step 2).
const LOOSER_PROGRAM = { "shelf-alias.yaml": 1e-10 };

const tests = [];
const test = (name, body) => tests.push({ name, body });

function loadOk(text, name) {
  const r = dyad.load(text, name);
  assert.equal(r.ok, true, r.ok ? "" : r.error.message);
  return r.model;
}

const names = (structure, kind, indices) => Array.from(indices, (i) => structure[kind][i].name);

/// The status `dyad analyze` writes for a step: the kinematics', else the first failed set's.
function stepStatus(analysis, kinematic, setStatus, k) {
  if (kinematic[k] !== 0) return statusNames[kinematic[k]];
  for (const s of setStatus) if (s[k] !== 0) return statusNames[s[k]];
  return "ok";
}

/// Every number of every step against `dyad analyze --json`.
function compareAnalysis(structure, analysis, native, comparison) {
  const steps = analysis.steps(), dof = analysis.dof();
  assert.equal(steps, native.steps.length);
  const coordinates = analysis.coordinates(), kinematic = analysis.kinematicStatus();
  const linkValues = analysis.linkValues(), pointValues = analysis.pointValues();
  const L = structure.links.length, P = structure.points.length, J = structure.joints.length;
  const sets = [];
  for (let s = 0; s < analysis.setCount(); s++)
    sets.push({
      name: analysis.setName(s), n: analysis.setActuators(s).length, status: analysis.status(s),
      efforts: analysis.efforts(s), rates: analysis.rateRatios(s), reactions: analysis.reactions(s),
      residual: analysis.virtualPowerResidual(s),
    });
  assert.deepEqual(sets.map((s) => s.name), structure.analysis === "kinematic" ? [] : native.actuators);
  const linkKeys = ["x", "y", "theta", "vx", "vy", "omega", "ax", "ay", "alpha"];
  for (let k = 0; k < steps; k++) {
    const n = native.steps[k];
    assert.equal(stepStatus(analysis, kinematic, sets.map((s) => s.status), k), n.status, `step ${k} status`);
    for (let d = 0; d < dof; d++) comparison.add(`coordinate ${d}`, `step ${k} coordinate ${d}`, coordinates[k * dof + d], n.coordinates[d]);
    for (let l = 1; l < L; l++)
      linkKeys.forEach((key, i) =>
        comparison.add(`link ${key}`, `step ${k} ${structure.links[l].name}.${key}`, linkValues[(k * L + l) * 9 + i], n.links[structure.links[l].name][key]));
    for (let p = 0; p < P; p++) {
      const np = n.points[structure.points[p].name];
      ["p", "v", "a"].forEach((key, i) => {
        for (let c = 0; c < 2; c++)
          comparison.add(`point ${key}`, `step ${k} ${structure.points[p].name}.${key}[${c}]`, pointValues[(k * P + p) * 6 + 2 * i + c],
                         np[key] === null ? null : np[key][c]);
      });
    }
    sets.forEach((set, s) => {
      if (n.actuators === undefined) {
        // A step whose kinematics failed has no forces at all.
        assert.equal(set.status[k], -1, `step ${k} ${set.name}: no forces`);
        assert.ok(set.efforts.slice(k * set.n, (k + 1) * set.n).every(Number.isNaN));
        assert.ok(set.reactions.slice(k * J * 4, (k + 1) * J * 4).every(Number.isNaN));
        return;
      }
      const a = n.actuators[set.name];
      assert.equal(statusNames[set.status[k]] ?? "not computed", a.status, `step ${k} ${set.name} status`);
      const efforts = set.n === 1 ? [a.effort] : a.effort;
      for (let i = 0; i < set.n; i++) comparison.add(`${set.name} effort ${i}`, `step ${k} ${set.name}.effort[${i}]`, set.efforts[k * set.n + i], efforts[i]);
      if (set.n === 1) comparison.add(`${set.name} rate ratio`, `step ${k} ${set.name}.rate_ratio`, set.rates[k], a.rate_ratio);
      if (s > 0) comparison.add("virtual power residual", `step ${k} ${set.name}.virtual_power_residual`, set.residual[k], a.virtual_power_residual, 1);
      for (let j = 0; j < J; j++) {
        const r = a.reactions[structure.joints[j].name];
        ["fx", "fy", "fn", "m"].forEach((key, i) => {
          if (key in r) comparison.add(`${set.name} reactions`, `step ${k} ${set.name}.${structure.joints[j].name}.${key}`, set.reactions[(k * J + j) * 4 + i], r[key]);
        });
      }
    });
  }
}

for (const file of samplePaths(samplesDir)) {
  test(`${path.basename(file)}: structure, plans, conditioning, pair rule and every step agree with the native tool`, () => {
    const native = nativeJson(tool, file);
    const model = loadOk(fs.readFileSync(file, "utf8"), file);
    const structure = model.structure();
    assert.equal(structure.name, native.report.model);
    assert.equal(structure.file, file);
    assert.equal(structure.dof, native.report.dof);
    const result = model.analyze();
    assert.equal(result.ok, true);
    const analysis = result.analysis;
    // Plans and conditioning of every actuator set, by name as the report writes them.
    for (let s = 0; s < analysis.setCount(); s++) {
      const name = analysis.setName(s);
      const plan = analysis.plan(s);
      const nativePlan = native.report.plans[name];
      assert.equal(plan.groups.length, nativePlan.length, `${name}: group count`);
      plan.groups.forEach((g, i) => {
        const n = nativePlan[i];
        assert.equal(g.kind, n.kind);
        assert.equal(g.assurClass, n.class);
        assert.equal(g.name, n.name);
        assert.deepEqual(names(structure, "links", g.links), n.links);
        assert.deepEqual(names(structure, "joints", g.internalJoints), n.internal_joints);
        assert.deepEqual(names(structure, "joints", g.externalJoints), n.external_joints);
        assert.deepEqual(names(structure, "actuators", g.drivers), n.drivers);
        assert.deepEqual(Array.from(g.dependsOn), n.depends_on);
        assert.equal(g.solver === "closedForm" ? "closed-form" : g.solver, n.solver);
        assert.equal(g.branch, n.branch);
      });
      const c = analysis.conditioning(s), nc = native.report.conditioning[name];
      assert.deepEqual(names(structure, "links", c.actedLinks), nc.acted_links);
      assert.deepEqual(names(structure, "joints", c.conditioning), nc.conditioning);
      assert.deepEqual(names(structure, "joints", c.nonConditioning), nc.non_conditioning);
      if (analysis.setActuators(s).length === 1) {
        // The model's own call gives the same as the analysis.
        const own = model.conditioning(Array.from(analysis.setActuators(s)));
        assert.equal(own.ok, true);
        assert.deepEqual(names(structure, "joints", own.conditioning.conditioning), nc.conditioning);
        const decomposed = model.decompose(Array.from(analysis.setActuators(s)));
        assert.deepEqual(decomposed.plan.groups.map((g) => g.label), plan.groups.map((g) => g.label));
      }
    }
    // Pairs: the pair rule's joints and the measured maximum differences.
    for (let p = 0; p < analysis.pairCount(); p++) {
      const pair = analysis.pair(p);
      const key = `${analysis.setName(pair.first)}~${analysis.setName(pair.second)}`;
      const np = native.report.comparison.pairs[key];
      assert.ok(np, `pair ${key} in the report`);
      assert.deepEqual(names(structure, "joints", pair.predictedConditioning), np.predicted_conditioning);
      const comparison = new Comparison();
      structure.joints.forEach((j, i) => comparison.add(`${key} differences`, `${key}.${j.name}`, pair.maxDifference[i], native.report.comparison.joints[j.name][key], pair.scale));
      assert.deepEqual(comparison.check(), []);
      const a = analysis.setActuators(pair.first), b = analysis.setActuators(pair.second);
      if (a.length === 1 && b.length === 1) {
        const own = model.pairConditioning(a[0], b[0]);
        assert.deepEqual(names(structure, "joints", own.joints), np.predicted_conditioning);
      }
    }
    const comparison = new Comparison(LOOSER[path.basename(file)]);
    compareAnalysis(structure, analysis, native.analyze, comparison);
    assert.deepEqual(comparison.check().slice(0, 10), []);
    assert.ok(comparison.count > 100, `compared ${comparison.count} values`);
    // The motion's own sweep: the same configurations as the analysis.
    const sweep = model.sweep();
    assert.equal(sweep.ok, true);
    const links = analysis.linkValues();
    assert.equal(sweep.sweep.linkValues.length, links.length);
    sweep.sweep.linkValues.forEach((v, i) => assert.ok(Object.is(v, links[i]) || Math.abs(v - links[i]) <= 1e-12 * (1 + Math.abs(links[i]))));
    analysis.delete();
    model.delete();
  });
}

/// The compiled programs walked through the sweep's coordinates (the motion's program,
/// continuing from the last configuration; each actuator set's program for its forces in
/// that motion) against `dyad analyze --json`, every number of every step.
function compareProgram(model, structure, native, comparison, setNames) {
  const drivers = structure.motion.drivers;
  const motion = model.compile(undefined, "kinematics");
  assert.equal(motion.ok, true);
  const program = motion.program;
  assert.equal(program.dof(), drivers.length);
  assert.deepEqual(Array.from(program.actuators()), drivers.map((d) => d.actuator));
  assert.equal(program.computesForces(), false);
  const sets = setNames.map((name) => {
    const actuators = name.split("+").map((n) => structure.actuators.findIndex((a) => a.name === n));
    const compiled = model.compile(actuators);
    assert.equal(compiled.ok, true);
    return { name, program: compiled.program, n: actuators.length };
  });
  const L = structure.links.length, P = structure.points.length, J = structure.joints.length;
  const linkKeys = ["x", "y", "theta", "vx", "vy", "omega", "ax", "ay", "alpha"];
  const speeds = drivers.map((d) => d.speed), accelerations = drivers.map((d) => d.acceleration);
  for (const n of native.steps) {
    const k = n.step;
    const r = program.evaluate(Float64Array.from(n.coordinates), speeds, accelerations);
    assert.equal(r.assembled, n.status === "ok" || n.actuators !== undefined, `step ${k}: assembled`);
    if (n.actuators === undefined) {
      assert.equal(statusNames[r.status], n.status, `step ${k} status`);
      assert.ok(r.linkValues.slice(9).every(Number.isNaN), `step ${k}: no motion where it cannot be assembled`);
    }
    assert.ok(r.efforts.every(Number.isNaN) && r.reactions.every(Number.isNaN), "a kinematics program computes no forces");
    for (let l = 1; l < L; l++)
      linkKeys.forEach((key, i) =>
        comparison.add(`link ${key}`, `step ${k} ${structure.links[l].name}.${key}`, r.linkValues[l * 9 + i], n.links[structure.links[l].name][key]));
    for (let p = 0; p < P; p++) {
      const np = n.points[structure.points[p].name];
      ["p", "v", "a"].forEach((key, i) => {
        for (let c = 0; c < 2; c++)
          comparison.add(`point ${key}`, `step ${k} ${structure.points[p].name}.${key}[${c}]`, r.pointValues[p * 6 + 2 * i + c], np[key] === null ? null : np[key][c]);
      });
    }
    for (const set of sets) {
      const f = set.program.forces(program);
      if (n.actuators === undefined) {
        assert.equal(f.ok, false);
        assert.ok(f.reactions.every(Number.isNaN));
        continue;
      }
      const a = n.actuators[set.name];
      assert.equal(statusNames[f.status], a.status, `step ${k} ${set.name} status`);
      assert.equal(f.linkValues.length, L * 9);
      const efforts = set.n === 1 ? [a.effort] : a.effort;
      for (let i = 0; i < set.n; i++) comparison.add(`${set.name} effort ${i}`, `step ${k} ${set.name}.effort[${i}]`, f.efforts[i], efforts[i]);
      for (let j = 0; j < J; j++) {
        const nr = a.reactions[structure.joints[j].name];
        ["fx", "fy", "fn", "m"].forEach((key, i) => {
          if (key in nr) comparison.add(`${set.name} reactions`, `step ${k} ${set.name}.${structure.joints[j].name}.${key}`, f.reactions[j * 4 + i], nr[key]);
        });
      }
      // The set's own program evaluated at its own coordinates gives the same (the motion's set).
      if (set.n === drivers.length && set.program.actuators().every((id, i) => id === drivers[i].actuator)) {
        const own = set.program.evaluate(Float64Array.from(n.coordinates), speeds, accelerations);
        assert.equal(statusNames[own.status], a.status);
        for (let i = 0; i < set.n; i++) comparison.add(`${set.name} effort ${i}`, `step ${k} ${set.name}.effort[${i}] (own)`, own.efforts[i], efforts[i]);
        for (let j = 0; j < J; j++) {
          const nr = a.reactions[structure.joints[j].name];
          if ("fx" in nr) comparison.add(`${set.name} reactions`, `step ${k} ${set.name}.${structure.joints[j].name}.fx (own)`, own.reactions[j * 4], nr.fx);
        }
      }
    }
  }
  for (const set of sets) set.program.delete();
  program.delete();
}

for (const file of samplePaths(samplesDir)) {
  test(`${path.basename(file)}: the compiled programs through the sweep's coordinates agree with the native tool`, () => {
    const native = nativeJson(tool, file).analyze;
    const model = loadOk(fs.readFileSync(file, "utf8"), file);
    const structure = model.structure();
    const comparison = new Comparison(LOOSER_PROGRAM[path.basename(file)]);
    compareProgram(model, structure, native, comparison, structure.analysis === "kinematic" ? [] : native.actuators);
    assert.deepEqual(comparison.check().slice(0, 10), []);
    assert.ok(comparison.count > 100, `compared ${comparison.count} values`);
    model.delete();
  });
}

test("a program evaluated between two steps continues from the last configuration and is exact at each step", () => {
  const model = loadOk(fs.readFileSync(path.join(samplesDir, "fourbar.yaml"), "utf8"), "fourbar.yaml");
  const a = model.analyze().analysis;
  const program = model.compile([0]).program;
  assert.deepEqual(program.kernels(), ["crank", "RRR"]);
  const x = a.coordinates(), links = a.linkValues(), efforts = a.efforts(0);
  const speed = model.structure().motion.drivers[0].speed;
  // Forth and back through half steps: at every whole step the sweep's numbers again.
  const path_ = [];
  for (let u = 0; u <= 48; u += 0.5) path_.push(u);
  for (let u = 48; u >= 0; u -= 0.5) path_.push(u);
  for (const u of path_) {
    const k = Math.floor(u), t = u - k;
    const xu = t === 0 ? x[k] : x[k] + t * (x[k + 1] - x[k]);
    const r = program.evaluate(xu, speed, 0);
    assert.equal(r.ok, true, `u = ${u}: ${r.problem}`);
    if (t !== 0) continue;
    for (let i = 0; i < 4 * 9; i++)
      assert.ok(Math.abs(r.linkValues[i] - links[k * 4 * 9 + i]) <= 1e-12 * (1 + Math.abs(links[k * 4 * 9 + i])), `step ${k} link value ${i}`);
    assert.ok(Math.abs(r.efforts[0] - efforts[k]) <= 1e-12 * Math.max(...efforts.map(Math.abs)), `step ${k} effort`);
  }
  // A second state of the same program starts from the drawn configuration, the first
  // keeps its own.
  const second = program.newState();
  assert.equal(second.programName(), program.name());
  const r = program.evaluate([x[3]], [speed], [0], second);
  assert.ok(Math.abs(r.efforts[0] - efforts[3]) <= 1e-12 * Math.max(...efforts.map(Math.abs)));
  second.delete();
  program.delete();
  a.delete();
  model.delete();
});

test("a program at a configuration that cannot be assembled reports it and continues from the last one solved", () => {
  // The non-Grashof four-bar of the test below: the crank cannot pass where the coupler and rocker do not reach.
  const text = fs.readFileSync(path.join(samplesDir, "fourbar.yaml"), "utf8").replace("to: 140 deg", "to: 380 deg").replace("R: [1.0, 0]", "R: [1.3, 0]");
  const model = loadOk(text, "gap.yaml");
  const a = model.analyze().analysis;
  const status = a.kinematicStatus(), x = a.coordinates(), links = a.linkValues();
  const k = status.findIndex((s) => s !== 0);
  assert.ok(k > 0);
  const program = model.compile().program;
  const { speed, acceleration } = model.structure().motion.drivers[0];
  for (let i = 0; i < k; i++) assert.equal(program.evaluate(x[i], speed, acceleration).ok, true);
  const r = program.evaluate(x[k], speed, acceleration);
  assert.equal(r.ok, false);
  assert.equal(r.assembled, false);
  assert.equal(statusNames[r.status], statusNames[status[k]]);
  assert.ok(r.problem.length > 0);
  assert.ok(r.linkValues.slice(9).every(Number.isNaN) && r.efforts.every(Number.isNaN) && r.reactions.every(Number.isNaN));
  // Back to the last step solved: the same numbers as before the failure.
  const back = program.evaluate(x[k - 1], speed, acceleration);
  assert.equal(back.ok, true);
  for (let i = 9; i < 4 * 9; i++) assert.ok(Math.abs(back.linkValues[i] - links[(k - 1) * 4 * 9 + i]) <= 1e-12 * (1 + Math.abs(links[(k - 1) * 4 * 9 + i])));
  program.delete();
  a.delete();
  model.delete();
});

test("program misuse throws the library's exact messages", () => {
  const model = loadOk(base, "fourbar.yaml");
  const program = model.compile([0]).program, other = model.compile([1]).program;
  assert.match(program.name(), /^program #\d+ \(Four-bar driven at the crank \(paper Fig\. 2\): motor\)$/);
  assert.equal(program.outputs(), "everything");
  assert.throws(() => program.evaluate([0.5, 0.6]), { name: "Error", message: "solveMotion: 2 driver coordinates given for a plan with 1 actuators" });
  assert.throws(() => program.evaluate(NaN), { name: "Error", message: "solveMotion: driver coordinates 0 is not finite" });
  assert.throws(() => program.evaluate(0.5, Infinity), { name: "Error", message: "solveMotion: driver rates 0 is not finite" });
  assert.throws(() => program.evaluate(0.5, 1, [1, 2]), { name: "Error", message: "solveMotion: 2 driver accelerations given for a plan with 1 actuators" });
  assert.throws(() => program.evaluate("0.5"), { name: "TypeError", message: "evaluate: x: expected a number or an array of numbers" });
  assert.throws(() => program.evaluate([0.5], ["1"]), { name: "TypeError", message: "evaluate: xd: expected a number or an array of numbers" });
  const foreign = other.newState();
  assert.throws(() => program.evaluate(0.5, 0, 0, foreign), { name: "Error", message: `solveMotion: the state was built for ${other.name()}, not for ${program.name()}` });
  assert.throws(() => program.forces(other), { name: "Error", message: `forces: ${other.name()} has not been evaluated yet` });
  const elsewhere = loadOk(base, "fourbar.yaml"), stranger = elsewhere.compile([0]).program;
  stranger.evaluate(0.5);
  assert.throws(() => program.forces(stranger), { name: "Error", message: `forces: ${stranger.name()} was compiled from another model than ${program.name()}` });
  assert.throws(() => model.compile([5]), { name: "RangeError", message: "actuator index 5 out of range (the model has 2 actuators)" });
  assert.throws(() => model.compile([0], "all"), { name: "RangeError", message: "compile: unknown outputs 'all' (expected everything, kinematics or efforts)" });
  assert.throws(() => model.compile([0], 3), { name: "TypeError", message: 'compile: outputs: expected "everything", "kinematics" or "efforts"' });
  const structural = model.compile([0, 1]);  // motor and cylinder both locked: one too many
  assert.equal(structural.ok, false);
  assert.match(structural.error.message, /^fourbar\.yaml:\d+:\d+: /);
  // After the misuse the program still evaluates.
  assert.equal(program.evaluate(0.5).ok, true);
  const efforts = model.compile([0], "efforts").program;
  const e = efforts.evaluate(0.5, 1, 0);
  assert.ok(Number.isFinite(e.efforts[0]) && e.reactions.every(Number.isNaN));
  foreign.delete();
  for (const p of [program, other, stranger, efforts]) p.delete();
  elsewhere.delete();
  model.delete();
});

test("typed arrays have the documented layout", () => {
  const model = loadOk(fs.readFileSync(path.join(samplesDir, "fourbar.yaml"), "utf8"), "fourbar.yaml");
  const a = model.analyze().analysis;
  const s = model.structure();
  assert.equal(dyad.linkValues, 9);
  assert.equal(dyad.pointValues, 6);
  assert.equal(dyad.reactionValues, 4);
  assert.ok(a.coordinates() instanceof Float64Array);
  assert.ok(a.kinematicStatus() instanceof Int32Array);
  assert.equal(a.linkValues().length, a.steps() * s.links.length * 9);
  assert.equal(a.pointValues().length, a.steps() * s.points.length * 6);
  assert.equal(a.reactions(0).length, a.steps() * s.joints.length * 4);
  assert.equal(a.efforts(1).length, a.steps());
  assert.deepEqual(statusNames, ["ok", "cannot-assemble", "singular", "dead-point", "no-convergence", "branch-jump"]);
  assert.equal(a.kinematicProblem(0), "");
  a.delete();
  model.delete();
});

test("a step that does not assemble is NaN in the arrays and named in its problem", () => {
  // A non-Grashof four-bar (the ground pivot R moved out) driven round a full turn: the crank cannot pass where the coupler and rocker do not reach.
  const text = fs.readFileSync(path.join(samplesDir, "fourbar.yaml"), "utf8").replace("to: 140 deg", "to: 380 deg").replace("R: [1.0, 0]", "R: [1.3, 0]");
  const file = path.join(os.tmpdir(), `dyad-web-gap-${process.pid}.yaml`);
  fs.writeFileSync(file, text);
  const native = nativeJson(tool, file);
  const model = loadOk(text, file);
  const a = model.analyze().analysis;
  const failed = native.analyze.steps.filter((s) => s.status !== "ok");
  assert.ok(failed.length > 0, "the modified model has failed steps");
  const k = failed[0].step;
  assert.notEqual(a.kinematicStatus()[k], 0);
  assert.equal(a.kinematicProblem(k), failed[0].problem);
  assert.ok(Number.isNaN(a.linkValues()[(k * 4 + 1) * 9]));
  const comparison = new Comparison();
  compareAnalysis(model.structure(), a, native.analyze, comparison);
  assert.deepEqual(comparison.check().slice(0, 10), []);
  fs.unlinkSync(file);
  a.delete();
  model.delete();
});

// Model errors: a value with the native tool's message, line, column, element and problem.
const base = fs.readFileSync(path.join(samplesDir, "fourbar.yaml"), "utf8");
const broken = {
  "unknown key": base.replace("mass: 2.0", "mas: 2.0"),
  "unknown unit": base.replace("[0.2, 0.3]", "[0.2, 3 furlong]"),
  "unit of another quantity": base.replace("[0.2, 0.3]", "[0.2, 30 deg]"),
  "hexadecimal number": base.replace("[0.2, 0.3]", "[0.2, 0x10]"),
  "number out of range": base.replace("[0.2, 0.3]", "[0.2, 1e999 mm]"),
  "exponent without digits": base.replace("[0.2, 0.3]", "[0.2, 3e mm]"),
  "YAML syntax": base.replace("[0, 0]", "[0, 0"),
  "unknown link": base.replace("links: [coupler, rocker]", "links: [coupler, rocker2]"),
  "steps": base.replace("steps: 49", "steps: 0"),
  "empty file": "",
};
for (const [what, text] of Object.entries(broken)) {
  test(`model error (${what}): the native tool's message, as a value`, () => {
    const file = path.join(os.tmpdir(), `dyad-web-error-${process.pid}.yaml`);
    fs.writeFileSync(file, text);
    const expected = nativeError(tool, file);
    const r = dyad.load(text, file);
    assert.equal(r.ok, false);
    assert.equal(r.error.message, expected);
    assert.equal(`${r.error.file}:${r.error.line}:${r.error.column}: ${r.error.element ? r.error.element + ": " : ""}${r.error.problem}`, expected);
    assert.ok(r.error.line >= 1);
    fs.unlinkSync(file);
  });
}

test("a structural problem of a decomposition is a value naming the element", () => {
  const model = loadOk(base, "fourbar.yaml");
  const r = model.decompose([0, 1]);  // motor and cylinder both locked: one too many
  assert.equal(r.ok, false);
  assert.match(r.error.message, /^fourbar\.yaml:\d+:\d+: /);
  assert.ok(r.error.line > 0);
  assert.equal(model.conditioning([0, 1]).ok, false);
  model.delete();
});

test("misuse throws exact messages", () => {
  const model = loadOk(base, "fourbar.yaml");
  const a = model.analyze().analysis;
  assert.throws(() => a.efforts(2), { name: "RangeError", message: "set index 2 out of range (the analysis has 2 actuator sets)" });
  assert.throws(() => a.reactions(-1), { name: "RangeError", message: "set index -1 out of range (the analysis has 2 actuator sets)" });
  assert.throws(() => a.plan(0.5), { name: "RangeError", message: "set index 0.5 out of range (the analysis has 2 actuator sets)" });
  assert.throws(() => a.problem(0, 49), { name: "RangeError", message: "step index 49 out of range (the analysis has 49 steps)" });
  assert.throws(() => a.kinematicProblem(100), { name: "RangeError", message: "step index 100 out of range (the analysis has 49 steps)" });
  assert.throws(() => a.pair(1), { name: "RangeError", message: "pair index 1 out of range (the analysis has 1 pairs)" });
  assert.throws(() => model.decompose([5]), { name: "RangeError", message: "actuator index 5 out of range (the model has 2 actuators)" });
  assert.throws(() => model.decompose("motor"), { name: "TypeError", message: "actuators: expected an array of actuator indices" });
  assert.throws(() => model.decompose(["motor"]), { name: "TypeError", message: "actuators: expected an array of actuator indices" });
  assert.throws(() => model.pairConditioning(0, 7), { name: "RangeError", message: "actuator index 7 out of range (the model has 2 actuators)" });
  a.delete();
  model.delete();
});

let failed = 0;
for (const { name, body } of tests) {
  try {
    body();
    console.log(`ok   ${name}`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${name}\n     ${String(e.stack || e).split("\n").slice(0, 6).join("\n     ")}`);
  }
}
console.log(`${tests.length - failed} of ${tests.length} passed`);
process.exit(failed === 0 ? 0 : 1);
