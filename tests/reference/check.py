#!/usr/bin/python3
"""Compare `dyad analyze --json` and `dyad report --json` with the independent reference.

    check.py --dyad PATH [--seeds K] [--first S] [--rtol 1e-7] [--keep DIR] [--model FILE]...
             [--cases DIR] [--method plan|numeric|global]

For each seed a random model (random_models.py) is written to a temporary file and run
through dyad; every output per step (link poses, rates, accelerations, points, every
actuator's rate ratio, effort and every joint reaction under it) is compared with
reference.py, and the report's conditioning sets, pair predictions, measured reaction
differences and effort ranges with the kinematic definitions of the paper computed here.
One line per model; exit status 1 on any mismatch (2 when the tool cannot be run).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import random_models  # noqa: E402
import reference as R  # noqa: E402

# the README's dead-point rule: |rate ratio| < 1e-6 (angles in rad, lengths in L) -> null;
# within a factor 2 of the threshold nothing is compared
DEAD_LO, DEAD_HI = 0.5e-6, 2e-6
LINK_KEYS = ["x", "y", "theta", "vx", "vy", "omega", "ax", "ay", "alpha"]


def unit_of(model, a):
    """Length unit of an actuator's coordinate (L for lengths and forces, 1 for angles)."""
    return model.L if a["type"] in ("distance", "slide", "force") else 1.0


class Checker:
    def __init__(self, rtol):
        self.rtol = rtol
        self.problems = []
        self.compared = 0
        self.statuses = {}  # engine statuses at steps the reference cannot assemble
        self.blocked_coordinates = True  # compare the coordinates of such steps too

    def fail(self, what):
        self.problems.append(what)

    def num(self, what, got, exp, scale):
        self.compared += 1
        if got is None:
            self.fail(f"{what}: got null, expected {exp:.10g}")
            return
        if not isinstance(got, (int, float)) or not math.isfinite(got):
            self.fail(f"{what}: got {got!r}")
            return
        tol = self.rtol * max(abs(exp), scale)
        if abs(got - exp) > tol:
            self.fail(f"{what}: got {got:.12g}, expected {exp:.12g} (|diff| {abs(got - exp):.3g} > {tol:.3g})")


def run(cmd, timeout=120):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def compare_analyze(model, ref, out, ck):
    L = model.L
    steps = out.get("steps", [])
    if len(steps) != len(ref):
        ck.fail(f"steps: got {len(steps)}, expected {len(ref)}")
        return
    drivers = model.drivers
    mu = unit_of(model, drivers[0]["act"]) if len(drivers) == 1 else 1.0
    for k, (r, s) in enumerate(zip(ref, steps)):
        tag = f"step {k}"
        if r.get("blocked"):
            # no assembly with the drawn branch's signature: any status but ok
            ck.statuses[s.get("status")] = ck.statuses.get(s.get("status"), 0) + 1
            if ck.blocked_coordinates:
                for i, c in enumerate(r["coordinates"]):
                    got = (s.get("coordinates") or [None] * 9)[i]
                    ck.num(f"{tag} coordinate[{i}] (step without assembly: the prescribed one)", got, c,
                           L if drivers[i]["act"]["type"] in ("distance", "slide") else 1.0)
            if s.get("status") == "ok":
                ck.fail(f"{tag}: status ok, but the reference finds no assembly on the drawn branch "
                        f"(coordinate {r['coordinates']})")
            continue
        if s.get("status") != "ok" and r.get("how", "continued") != "continued":
            ck.fail(f"{tag}: status {s.get('status')} ({s.get('problem', '')}); the reference assembles it on the drawn "
                    f"branch's signature after steps without assembly ({r['how']}, rcond {r['rcond']:.2g})")
            continue
        if s.get("status") == "dead-point" and len(drivers) == 1 and model.analysis != "kinematic" and any(
                abs(ra["rate_ratio"]) * mu / unit_of(model, model.act_by_name[n]) < DEAD_HI for n, ra in r["actuators"].items()):
            pass  # an actuator at its dead point (documented step status); every value is still compared
        elif s.get("status") != "ok":
            ck.fail(f"{tag}: status {s.get('status')} ({s.get('problem', '')}); the reference solves it (rcond {r['rcond']:.2g})")
            continue
        for i, c in enumerate(r["coordinates"]):
            ck.num(f"{tag} coordinate[{i}]", s["coordinates"][i], c, L if drivers[i]["act"]["type"] in ("distance", "slide") else 1.0)
        # kinematic scales per step
        vs = [abs(v[q]) for v in r["links"].values() for q in ("vx", "vy")] + [L * abs(v["omega"]) for v in r["links"].values()]
        as_ = [abs(v[q]) for v in r["links"].values() for q in ("ax", "ay")] + [L * abs(v["alpha"]) for v in r["links"].values()]
        vscale = max(vs + [1e-12])
        # floor v^2/L: a motion that is a pure translation at this step has zero accelerations
        ascale = max(as_ + [1e-12, vscale * vscale / L])
        scale = {"x": L, "y": L, "theta": 1.0, "vx": vscale, "vy": vscale, "omega": vscale / L,
                 "ax": ascale, "ay": ascale, "alpha": ascale / L}
        for ln, v in r["links"].items():
            got = s["links"].get(ln)
            if got is None:
                ck.fail(f"{tag}: link {ln} missing")
                continue
            for q in LINK_KEYS:
                exp = v[q]
                g = got.get(q)
                if q == "theta" and r.get("after_gap") and isinstance(g, (int, float)):
                    exp += 2 * math.pi * round((g - exp) / (2 * math.pi))  # turns across a gap: free
                ck.num(f"{tag} {ln}.{q}", g, exp, scale[q])
        pscale = {"p": L, "v": vscale, "a": ascale}
        for p, v in r["points"].items():
            got = s["points"].get(p)
            if got is None:
                ck.fail(f"{tag}: point {p} missing")
                continue
            for q in "pva":
                for i in range(2):
                    gv = got[q][i] if got.get(q) is not None else None
                    ck.num(f"{tag} {q}_{p}[{i}]", gv, v[q][i], pscale[q])
        if len(drivers) != 1:
            compare_sets(model, r, s, tag, ck)
            continue
        for a in model.actuators:
            name = a["name"]
            ra = r["actuators"][name]
            sa = s["actuators"].get(name) if s.get("actuators") else None
            if sa is None:
                if model.analysis != "kinematic":
                    ck.fail(f"{tag}: actuator {name} missing")
                continue
            ua = unit_of(model, a)
            rr = ra["rate_ratio"]
            ck.num(f"{tag} {name}.rate_ratio", sa.get("rate_ratio"), rr, ua / mu)
            if model.analysis == "kinematic":
                if sa.get("effort") is not None:
                    ck.fail(f"{tag} {name}: kinematic analysis but effort {sa.get('effort')}")
                continue
            rr_dimless = abs(rr) * mu / ua
            if rr_dimless < DEAD_LO:
                if sa.get("effort") is not None:
                    ck.fail(f"{tag} {name}: dead point (rate ratio {rr:.3g}) but effort {sa.get('effort')}")
                continue
            if rr_dimless < DEAD_HI:
                continue  # at the documented 1e-6 dead-point threshold: not compared
            reac = ra["reactions"]
            fscale = max([abs(ra["effort"]) / ua] + [abs(c) for rv in reac.values() for k2, c in rv.items() if k2 != "m"] + [1e-9])
            ck.num(f"{tag} {name}.effort", sa.get("effort"), ra["effort"], fscale * ua)
            if "converted_effort" in sa and sa["converted_effort"] is not None:
                ck.num(f"{tag} {name}.converted_effort", sa["converted_effort"], ra["effort"], fscale * ua)
            sr = sa.get("reactions") or {}
            for j in model.joints:
                jn = j["name"]
                rv = reac[jn]
                gv = sr.get(jn)
                if gv is None:
                    ck.fail(f"{tag} {name}: reaction {jn} missing")
                    continue
                if set(gv) != set(rv):
                    ck.fail(f"{tag} {name}.{jn}: components {sorted(gv)}, expected {sorted(rv)}")
                for c, ev in rv.items():
                    ck.num(f"{tag} {name}.{jn}.{c}", gv.get(c), ev, fscale * (L if c == "m" else 1.0))


def compare_sets(model, r, s, tag, ck):
    """n DOF: every actuator set's rates, rate conditioning, efforts and reactions."""
    L = model.L
    sets = r["sets"]
    got_sets = s.get("actuators") or {}
    if model.analysis == "kinematic" and not got_sets:
        return  # n DOF, kinematic: dyad writes no actuator sets (not even their rates)
    if sorted(got_sets) != sorted(sets):
        ck.fail(f"{tag}: actuator sets {sorted(got_sets)}, expected {sorted(sets)}")
    for name, ra in sets.items():
        sa = got_sets.get(name)
        if sa is None:
            continue
        acts = [model.act_by_name[n] for n in name.split("+")]
        s1 = [unit_of(model, d["act"]) for d in model.drivers]
        for i, a in enumerate(acts):
            for k in range(len(model.drivers)):
                gv = sa.get("rates", [[None] * 9] * 9)[i][k]
                ck.num(f"{tag} {name}.rates[{i}][{k}]", gv, ra["rates"][i][k], unit_of(model, a) / s1[k])
        ck.num(f"{tag} {name}.rate_conditioning", sa.get("rate_conditioning"), ra["rate_conditioning"], 1.0)
        if model.analysis == "kinematic":
            continue
        rc = ra["rate_conditioning"]
        if rc < DEAD_LO:
            if sa.get("effort") is not None:
                ck.fail(f"{tag} {name}: dead point (rate conditioning {rc:.3g}) but effort {sa.get('effort')}")
            continue
        if rc < DEAD_HI:
            continue
        reac = ra["reactions"]
        fscale = max([abs(e) / unit_of(model, a) for e, a in zip(ra["effort"], acts)] +
                     [abs(c) for rv in reac.values() for k2, c in rv.items() if k2 != "m"] + [1e-9])
        eff = sa.get("effort") or [None] * len(acts)
        for i, a in enumerate(acts):
            ck.num(f"{tag} {name}.effort[{i}]", eff[i], ra["effort"][i], fscale * unit_of(model, a))
            if sa.get("converted_effort") is not None:
                ck.num(f"{tag} {name}.converted_effort[{i}]", sa["converted_effort"][i], ra["effort"][i], fscale * unit_of(model, a))
        sr = sa.get("reactions") or {}
        for j in model.joints:
            jn = j["name"]
            gv = sr.get(jn)
            if gv is None:
                ck.fail(f"{tag} {name}: reaction {jn} missing")
                continue
            if set(gv) != set(reac[jn]):
                ck.fail(f"{tag} {name}.{jn}: components {sorted(gv)}, expected {sorted(reac[jn])}")
            for c, ev in reac[jn].items():
                ck.num(f"{tag} {name}.{jn}.{c}", gv.get(c), ev, fscale * (L if c == "m" else 1.0))


# ------------------------------------------------------------------ conditioning
def null_space(A, tol=1e-9):
    if A.shape[0] == 0:
        return np.eye(A.shape[1])
    u, s, vt = np.linalg.svd(A)
    rank = int(np.sum(s > tol * max(s[0], 1e-300)))
    return vt[rank:].T


def acted_links(a):
    t = a["type"]
    if t in ("angle", "distance"):
        ls = [a["A"], a["B"]]
    elif t == "slide":
        ls = [a["J"]["A"], a["J"]["B"]]
    else:
        ls = [a["L"]]
    return [l for l in dict.fromkeys(ls) if l != "ground"]


def scaled(model, M):
    M = M.copy()
    M[:, 2::3] *= model.L  # angle columns in length units
    return M


def joint_row_ranges(model):
    out, r = {}, 0
    for j in model.joints:
        k = {"revolute": 2, "prismatic": 2, "slot": 1}[j["type"]]
        out[j["name"]] = range(r, r + k)
        r += k
    return out


def moves(model, Jj, g_locked, links, tol=1e-7):
    """With the locked rows and joint rows Jj, can any of `links` move?"""
    A = np.vstack([Jj] + [g.reshape(1, -1) for g in g_locked])
    N = null_space(scaled(model, A))
    if N.shape[1] == 0:
        return False
    cols = []
    for l in links:
        b = model.body(l)
        cols += [3 * b - 3, 3 * b - 2, 3 * b - 1]
    sub = N[cols, :]
    return bool(np.max(np.abs(sub)) > tol)


def conditioning_reference(model):
    mech = R.Mech(model)
    q = R.drawn_q(model)
    st = R.State(model, q)
    Jfull = mech.joint_jacobian(st)[:, 3:]
    rows = joint_row_ranges(model)
    g = {a["name"]: mech.coordinate(st, a)[1][3:] for a in model.actuators}
    single = {}
    for a in model.actuators:
        cond = []
        for j in model.joints:
            keep = [i for i in range(Jfull.shape[0]) if i not in rows[j["name"]]]
            if moves(model, Jfull[keep], [g[a["name"]]], acted_links(a)):
                cond.append(j["name"])
        single[a["name"]] = cond
    return mech, Jfull, rows, g, single


def pair_reference(model, Jfull, rows, g, a, b):
    """Joints whose reaction may differ between actuators a and b (pair rule, kinematic form),
    and joints whose reaction is exactly invariant (same virtual motion with either locked)."""
    both = acted_links(a) + [l for l in acted_links(b) if l not in acted_links(a)]
    predicted, exact_differs = [], []
    for j in model.joints:
        keep = [i for i in range(Jfull.shape[0]) if i not in rows[j["name"]]]
        Jj = Jfull[keep]
        if moves(model, Jj, [g[a["name"]]], both) or moves(model, Jj, [g[b["name"]]], both):
            predicted.append(j["name"])
        Na = null_space(scaled(model, np.vstack([Jj, g[a["name"]]])))
        gb = g[b["name"]].copy()
        gb[2::3] /= model.L
        lhs = gb @ Na
        if np.max(np.abs(lhs)) > 1e-7 * max(np.max(np.abs(gb)), 1e-300):
            exact_differs.append(j["name"])
    return predicted, exact_differs


def compare_report_sets(model, ref, rep, ck):
    ref = [s for s in ref if not s.get("blocked")]
    mech, Jfull, rows, g, single = conditioning_reference(model)
    condo = rep.get("conditioning", {})
    sets = {"+".join(a["name"] for a in acts): acts for acts in model.sets}
    if sorted(condo) != sorted(sets):
        ck.fail(f"report: conditioning sets {sorted(condo)}, expected {sorted(sets)}")

    def acted(acts):
        out = []
        for a in acts:
            out += [l for l in acted_links(a) if l not in out]
        return out

    for name, acts in sets.items():
        c = condo.get(name)
        if c is None:
            continue
        ck.compared += 2
        exp_acted = acted(acts)
        if sorted(c.get("acted_links", [])) != sorted(exp_acted):
            ck.fail(f"report {name}: acted_links {c.get('acted_links')}, expected {exp_acted}")
        exp = [j["name"] for j in model.joints
               if moves(model, Jfull[[i for i in range(Jfull.shape[0]) if i not in rows[j["name"]]]],
                        [g[a["name"]] for a in acts], exp_acted)]
        if sorted(c.get("conditioning", [])) != sorted(exp):
            ck.fail(f"report {name}: conditioning {sorted(c.get('conditioning', []))}, expected {sorted(exp)}")
    eff = rep.get("efforts", {})
    if model.analysis != "kinematic":
        for name, acts in sets.items():
            rcs = [s["sets"][name]["rate_conditioning"] for s in ref]
            if any(DEAD_LO <= x < DEAD_HI for x in rcs) or name not in eff:
                continue
            for i, a in enumerate(acts):
                vals = [s["sets"][name]["effort"][i] for s, x in zip(ref, rcs) if x >= DEAD_HI]
                if not vals:
                    continue
                e = eff[name].get("actuators", {}).get(a["name"], {})
                sc = max(abs(v) for v in vals)
                ck.num(f"report {name}.{a['name']}.min", e.get("min"), min(vals), sc)
                ck.num(f"report {name}.{a['name']}.max", e.get("max"), max(vals), sc)
    for key, p in rep.get("comparison", {}).get("pairs", {}).items():
        n1, n2 = key.split("~")
        A1, A2 = sets.get(n1), sets.get(n2)
        if A1 is None or A2 is None:
            ck.fail(f"report pair {key}: unknown set")
            continue
        both = acted(A1 + A2)
        pred = []
        for j in model.joints:
            Jj = Jfull[[i for i in range(Jfull.shape[0]) if i not in rows[j["name"]]]]
            if moves(model, Jj, [g[a["name"]] for a in A1], both) or moves(model, Jj, [g[a["name"]] for a in A2], both):
                pred.append(j["name"])
        ck.compared += 1
        if sorted(p.get("predicted_conditioning", [])) != sorted(pred):
            ck.fail(f"report pair {key}: predicted_conditioning {sorted(p.get('predicted_conditioning', []))}, expected {sorted(pred)}")


def compare_report(model, ref, rep, ck):
    ref = [s for s in ref if not s.get("blocked")]
    if len(model.drivers) != 1:
        compare_report_sets(model, ref, rep, ck)
        return
    mech, Jfull, rows, g, single = conditioning_reference(model)
    condo = rep.get("conditioning", {})
    for a in model.actuators:
        name = a["name"]
        c = condo.get(name)
        if c is None:
            ck.fail(f"report: conditioning of {name} missing")
            continue
        ck.compared += 2
        if sorted(c.get("acted_links", [])) != sorted(acted_links(a)):
            ck.fail(f"report {name}: acted_links {c.get('acted_links')}, expected {acted_links(a)}")
        if sorted(c.get("conditioning", [])) != sorted(single[name]):
            ck.fail(f"report {name}: conditioning {sorted(c.get('conditioning', []))}, expected {sorted(single[name])} "
                    f"(joints whose removal lets an acted link move with {name} locked)")
        allj = sorted(c.get("conditioning", []) + c.get("non_conditioning", []))
        if allj != sorted(j["name"] for j in model.joints):
            ck.fail(f"report {name}: conditioning + non_conditioning != every joint")
    # efforts
    eff = rep.get("efforts", {})
    if model.analysis != "kinematic":
        for a in model.actuators:
            name = a["name"]
            ua = unit_of(model, a)
            mu = unit_of(model, model.drivers[0]["act"])
            rrs = [abs(s["actuators"][name]["rate_ratio"]) * mu / ua for s in ref]
            vals = [s["actuators"][name]["effort"] for s, r in zip(ref, rrs) if r >= DEAD_HI]
            e = eff.get(name)
            if e is None or not vals or any(DEAD_LO <= r < DEAD_HI for r in rrs):
                continue
            sc = max(abs(v) for v in vals)
            ck.num(f"report {name}.min", e.get("min"), min(vals), sc)
            ck.num(f"report {name}.max", e.get("max"), max(vals), sc)
    # pairs
    pairs = rep.get("comparison", {}).get("pairs", {})
    joints_meas = rep.get("comparison", {}).get("joints", {})
    for key, p in pairs.items():
        an, bn = key.split("~")
        a, b = model.act_by_name[an], model.act_by_name[bn]
        pred, exact = pair_reference(model, Jfull, rows, g, a, b)
        ck.compared += 1
        got = sorted(p.get("predicted_conditioning", []))
        if got != sorted(pred):
            ck.fail(f"report pair {key}: predicted_conditioning {got}, expected {sorted(pred)}")
        for jn in exact:
            if jn not in got:
                ck.fail(f"report pair {key}: joint {jn} predicted invariant but the virtual motions differ "
                        f"(its reaction depends on the actuator)")
        if model.analysis == "kinematic":
            continue
        # measured max difference over the sweep: |dF| + |dM|/L
        mu = unit_of(model, model.drivers[0]["act"])
        fscale_all = max([1e-9] + [abs(c) for s in ref for a_ in s["actuators"].values()
                                   for rv in a_.get("reactions", {}).values() for c in rv.values()])
        # a step whose rate ratio lies in the uncertain band around the dead-point threshold
        # may be kept by dyad (huge but finite efforts) and dropped here: no comparison then
        def least_rate(s):
            ra, rb = s["actuators"][an], s["actuators"][bn]
            return min(abs(ra["rate_ratio"]) * mu / unit_of(model, a), abs(rb["rate_ratio"]) * mu / unit_of(model, b))
        if any(DEAD_LO <= least_rate(s) < DEAD_HI for s in ref):
            continue
        # a pair over no step solved under both is "not compared": its measurements are null
        compared = p.get("steps_compared")
        if not isinstance(compared, int):
            ck.fail(f"report pair {key}: steps_compared {compared!r}, expected a count")
            continue
        if compared == 0:
            if any(least_rate(s) >= DEAD_HI for s in ref):
                ck.fail(f"report pair {key}: not compared, but the reference solves steps under both")
            for j in model.joints:
                if joints_meas.get(j["name"], {}).get(key, "missing") is not None:
                    ck.fail(f"report comparison.joints.{j['name']}.{key}: not null for a pair not compared")
            if p.get("prediction_confirmed") is not None:
                ck.fail(f"report pair {key}: prediction_confirmed not null for a pair not compared")
            continue
        for j in model.joints:
            jn = j["name"]
            best, fs = 0.0, 1e-9
            for s in ref:
                ra, rb = s["actuators"][an], s["actuators"][bn]
                if least_rate(s) < DEAD_HI:
                    continue
                x, y = ra["reactions"][jn], rb["reactions"][jn]
                d = math.hypot(x["fx"] - y["fx"], x["fy"] - y["fy"])
                if "m" in x:
                    d += abs(x["m"] - y["m"]) / model.L
                best = max(best, d)
                fs = max(fs, math.hypot(x["fx"], x["fy"]), math.hypot(y["fx"], y["fy"]))
            gm = joints_meas.get(jn, {}).get(key)
            if gm is None:
                ck.fail(f"report comparison.joints.{jn}.{key} missing")
                continue
            # differences at round-off level are compared against the sweep's force scale
            ck.num(f"report comparison {jn} {key}", gm, best, 1e-3 * fscale_all)


def dead_between_steps(model, ref):
    """Whether some actuator (set) has a dead point between two consecutive solved steps of
    the reference: its rate ratio (1 DOF) or the determinant of its rate matrix (n DOF)
    changes sign between them (dyad exits 1 then: a dead point between the steps, or at one
    of them when its rate is within the threshold)."""
    if model.analysis == "kinematic":
        return False
    mu = unit_of(model, model.drivers[0]["act"]) if len(model.drivers) == 1 else None

    def measures(s):
        """{set: the measure whose sign change is a dead point} at a reference step."""
        if mu is not None:
            return {a["name"]: s["actuators"][a["name"]]["rate_ratio"] for a in model.actuators}
        out = {}
        for name, v in s["sets"].items():
            rates = v.get("rates")
            if rates and len(rates) == len(rates[0]):
                out[name] = float(np.linalg.det(np.array(rates)))
        return out

    for s0, s1 in zip(ref, ref[1:]):
        if s0.get("blocked") or s1.get("blocked"):
            continue
        m0, m1 = measures(s0), measures(s1)
        for name in m0.keys() & m1.keys():
            if m0[name] * m1[name] < 0:
                return True
    return False


def check_model(doc, dyad, rtol, label, keep=None, whole_turns=False, method=None, tracked=False,
                blocked_coordinates=True):
    """tracked: the reference is R.sweep_tracked (steps without an assembly allowed, the
    engine's own states tried first when re-entering the drawn branch); else R.sweep."""
    t0 = time.time()
    ck = Checker(rtol)
    ck.blocked_coordinates = blocked_coordinates
    model = R.Model(doc)
    model.whole_turns = whole_turns
    ref = None if tracked else R.sweep(model)
    with tempfile.TemporaryDirectory() as tmp:
        as_json = label.startswith("seed") and label[4:].isdigit() and int(label[4:]) % 7 == 3
        path = os.path.join(tmp, "model.json" if as_json else "model.yaml")
        with open(path, "w") as f:
            f.write(json.dumps(random_models.plain(doc), indent=1) if as_json else random_models.dump(doc))
        extra = ["--method", method] if method else []
        code, out, err = run([dyad, "analyze", path, "--json", "-"] + extra)
        if code not in (0, 1) or not out.strip():
            ck.fail(f"analyze exit {code}: {err.strip()[:300]}")
        else:
            data = json.loads(out)
            if tracked:
                ref = R.sweep_tracked(model, data.get("steps"))
            compare_analyze(model, ref, data, ck)
            okref = [s for s in ref if not s.get("blocked")]
            if model.analysis == "kinematic":
                dead = False
            elif len(model.drivers) == 1:
                dead = any(abs(s["actuators"][a["name"]]["rate_ratio"]) * unit_of(model, model.drivers[0]["act"]) / unit_of(model, a) < 1e-6
                           for s in okref for a in model.actuators)
            else:
                dead = any(v["rate_conditioning"] < 1e-6 for s in okref for v in s["sets"].values())
            dead = dead or len(okref) < len(ref) or dead_between_steps(model, ref)
            if code != (1 if dead else 0):
                ck.fail(f"analyze exit {code}, expected {1 if dead else 0}: {err.strip()[:200]}")
        if ref is None:
            ref = R.sweep_tracked(model)
        code, out, err = run([dyad, "report", path, "--json", "-"] + extra)
        if code not in (0, 1) or not out.strip():
            ck.fail(f"report exit {code}: {err.strip()[:300]}")
        else:
            # Every method, global included: the conditioning is read off the Assur
            # decomposition whatever the method.
            compare_report(model, ref, json.loads(out), ck)
        if ck.problems and keep:
            os.makedirs(keep, exist_ok=True)
            with open(os.path.join(keep, f"{label}.yaml"), "w") as f:
                f.write(random_models.dump(doc))
    return ck, len(ref or []), time.time() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dyad", required=True, help="path of the dyad tool")
    ap.add_argument("--seeds", type=int, default=30, help="number of random models (default 30)")
    ap.add_argument("--first", type=int, default=0, help="first seed")
    ap.add_argument("--rtol", type=float, default=1e-7)
    ap.add_argument("--keep", help="write every failing model here")
    ap.add_argument("--model", action="append", default=[], help="also check this model file")
    ap.add_argument("--cases", help="also check every .yaml file of this folder (e.g. tests/reference/cases)")
    ap.add_argument("--method", choices=["plan", "numeric", "global"], help="passed to dyad (default: dyad's own)")
    ap.add_argument("--max-lines", type=int, default=4, help="mismatch lines printed per model")
    ap.add_argument("--kinds", help="comma list of the harder kinds (random_models.NEW_KINDS: "
                    + ",".join(random_models.NEW_KINDS) + "); each seed is run once per kind, "
                    "with the tracked reference (steps without an assembly compared in status)")
    ap.add_argument("--tracked", action="store_true", help="use the tracked reference for the seeds of the original kinds too "
                    "(files and --kinds always use it)")
    ap.add_argument("--skip-blocked-coordinates", action="store_true",
                    help="do not compare dyad's coordinates at steps without an assembly (they are the last good "
                         "state's, not the prescribed ones: see cases/blocked-step-coordinate.yaml)")
    args = ap.parse_args()
    if not os.access(args.dyad, os.X_OK):
        print(f"check.py: cannot run {args.dyad}", file=sys.stderr)
        return 2
    bad = 0
    total_q = total_steps = 0
    if args.cases:
        args.model += sorted(os.path.join(args.cases, f) for f in os.listdir(args.cases) if f.endswith(".yaml"))
    if args.kinds:
        kinds = [k for k in args.kinds.split(",") if k]
        for k in kinds:
            if k not in random_models.NEW_KINDS:
                print(f"check.py: unknown kind {k!r} (expected {', '.join(random_models.NEW_KINDS)})", file=sys.stderr)
                return 2
        jobs = [(f"{k}{s}", (k, s)) for s in range(args.first, args.first + args.seeds) for k in kinds]
    else:
        jobs = [(f"seed{s}", s) for s in range(args.first, args.first + args.seeds)]
    jobs += [(os.path.basename(p), p) for p in args.model]
    blocked_total, statuses = 0, {}
    for label, src in jobs:
        whole = False
        tracked = args.tracked
        if isinstance(src, tuple):
            doc, info = random_models.generate2(src[1], src[0])
            desc = f"{info['kind']:<20} by {info['by']}({info['type']})"
            if info.get("blocked"):
                desc += f" [{info['blocked']} blocked]"
            tracked = True
        elif isinstance(src, int):
            doc, info = random_models.generate(src)
            desc = f"{info['kind']:<11} by {info['by']}({info['type']})"
            if info.get("mutations"):
                desc += " [" + ", ".join(info["mutations"]) + "]"
            whole = info.get("whole_turns", False)
        else:
            import yaml
            with open(src) as f:
                doc = yaml.safe_load(f)
            desc = "file"
            tracked = True
        try:
            ck, nsteps, dt = check_model(doc, args.dyad, args.rtol, label, args.keep, whole, args.method, tracked,
                                         not args.skip_blocked_coordinates)
        except (R.Singular, np.linalg.LinAlgError) as e:
            print(f"{label:<8} {desc:<32} reference failed: {e}")
            bad += 1
            continue
        total_q += ck.compared
        total_steps += nsteps
        for k_, v_ in ck.statuses.items():
            statuses[k_] = statuses.get(k_, 0) + v_
            blocked_total += v_
        status = "ok" if not ck.problems else f"MISMATCH ({len(ck.problems)})"
        print(f"{label:<8} {desc:<32} {doc['analysis']:<12} {nsteps:2d} steps {ck.compared:6d} values  {dt:5.2f}s  {status}")
        for p in ck.problems[:args.max_lines]:
            print(f"    {p}")
        if ck.problems:
            bad += 1
    print(f"{len(jobs)} models, {total_steps} steps, {total_q} values compared, {bad} with mismatches")
    if blocked_total:
        print(f"{blocked_total} steps without an assembly on the drawn branch; dyad's statuses there: {statuses}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
