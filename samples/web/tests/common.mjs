// Shared by the web tests: the native tool's JSON and the comparison of the module's
// arrays with it.
import { spawnSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

export const TOLERANCE = 1e-12;

/// `dyad analyze MODEL --json -` and `dyad report MODEL --json -` of the native tool.
export function nativeJson(tool, model) {
  if (!fs.existsSync(tool))
    throw new Error(`the native tool ${tool} is missing: build it first (cmake --preset release && cmake --build --preset demo)`);
  const run = (args) => {
    const r = spawnSync(tool, args, { encoding: "utf8", maxBuffer: 1 << 30 });
    if (r.status !== 0 && r.status !== 1) throw new Error(`${tool} ${args.join(" ")} exited ${r.status}: ${r.stderr}`);
    return JSON.parse(r.stdout);
  };
  return { analyze: run(["analyze", model, "--json", "-"]), report: run(["report", model, "--json", "-"]) };
}

/// The native tool's message for a model with an error (`dyad check`, exit 2).
export function nativeError(tool, model) {
  const r = spawnSync(tool, ["check", model], { encoding: "utf8" });
  if (r.status !== 2) throw new Error(`expected 'dyad check ${model}' to fail with exit 2, got ${r.status}`);
  return r.stderr.replace(/^(dyad: )?error: /, "").trim();
}

/// Compares the module's numbers with the native ones, quantity by quantity: null (native)
/// ⇔ NaN (module), else |a − b| ≤ 1e-12 · scale, the scale being the largest native
/// magnitude of the value's quantity over the sweep (all point positions, all point
/// velocities, one actuator set's reactions, …), so that a value that is zero up to
/// round-off is judged against its quantity, not against itself. Quantities that are
/// dimensionless round-off measures (the virtual-power residual) are given scale 1.
export class Comparison {
  constructor(tolerance = TOLERANCE) {
    this.tolerance = tolerance;
    this.quantities = new Map();
    this.failures = [];
    this.count = 0;
    this.worst = 0;
  }
  add(quantity, name, mine, native, fixedScale = undefined) {
    if (!this.quantities.has(quantity)) this.quantities.set(quantity, { fixedScale, values: [] });
    this.quantities.get(quantity).values.push([name, mine, native]);
  }
  check() {
    for (const [quantity, { fixedScale, values }] of this.quantities) {
      const scale = fixedScale ?? Math.max(1e-300, ...values.map(([, , b]) => (b === null ? 0 : Math.abs(b))));
      for (const [name, a, b] of values) {
        this.count++;
        if (b === null || b === undefined) {
          if (!Number.isNaN(a)) this.failures.push(`${name}: native null, module ${a}`);
          continue;
        }
        const error = Math.abs(a - b) / scale;
        this.worst = Math.max(this.worst, error);
        if (!(error <= this.tolerance)) this.failures.push(`${name}: module ${a}, native ${b} (${error} of ${quantity}'s scale ${scale})`);
      }
    }
    return this.failures;
  }
}

export function samplePaths(samplesDir) {
  return fs.readdirSync(samplesDir).filter((f) => f.endsWith(".yaml")).sort().map((f) => path.join(samplesDir, f));
}

/// The module factory createDyad of build/web/page/dyad.js (a classic script that sets
/// module.exports under Node).
export function loadModule(pageDir) {
  return createRequire(import.meta.url)(path.resolve(pageDir, "dyad.js"));
}
