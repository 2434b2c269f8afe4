#!/usr/bin/python3
"""Seeded generator of random valid dyad models (1 DOF).

A drawing is always assembled by construction (every joint is built on points of the
drawing), so the generator only has to pick a topology, positions, actuators, loads and a
motion range, and then checks with the reference (reference.py) that the motion is free of
singular and dead configurations over the range (shrinking it if needed).

Usage: random_models.py SEED [OUT.yaml]   (prints the YAML when OUT is absent)
"""
import json
import math
import sys

import numpy as np

import reference as R

KINDS = ["fourbar", "slidercrank", "RRR", "RRP", "RPR", "PRP", "RPP", "chain", "triad", "quickreturn", "slotpin"]


class Builder:
    def __init__(self, rng):
        self.rng = rng
        self.points = {}
        self.links = {"ground": {"points": []}}
        self.joints = {}
        self.actuators = {}
        self.loads = []
        self.n = 0

    # names ---------------------------------------------------------------
    def _name(self, prefix):
        self.n += 1
        return f"{prefix}{self.n}"

    def pt(self, xy, prefix="P"):
        name = self._name(prefix)
        self.points[name] = [float(xy[0]), float(xy[1])]
        return name

    def xy(self, name):
        return np.array(self.points[name])

    def moving(self):
        return [k for k in self.links if k != "ground"]

    def link(self, pts, prefix="L"):
        name = self._name(prefix)
        self.links[name] = {"points": list(pts)}
        return name

    def attach(self, link, xy=None, prefix="P"):
        """A new point on `link` (ground or moving) near its other points."""
        if xy is None:
            xy = self.near(link)
        name = self.pt(xy, prefix)
        self.links[link]["points"].append(name)
        return name

    def near(self, link):
        pts = self.links[link]["points"]
        if not pts:
            return self.rng.uniform(-0.5, 0.5, 2)
        c = np.mean([self.xy(p) for p in pts], axis=0)
        return c + self.rng.uniform(-0.4, 0.4, 2)

    def rev(self, A, B, p):
        if self.rng.random() < 0.3:
            A, B = B, A
        name = p if p not in self.joints and self.rng.random() < 0.6 else self._name("J")
        spec = {"type": "revolute", "links": [A, B]}
        if name != p:
            spec["at"] = p
        self.joints[name] = spec
        return name

    def axis(self, u):
        u = np.asarray(u, float)
        u = u / np.linalg.norm(u)
        r = self.rng.random()
        if r < 0.6:
            s = self.rng.uniform(0.3, 2.0)
            return [round(float(u[0] * s), 12), round(float(u[1] * s), 12)]
        return f"{math.degrees(math.atan2(u[1], u[0])):.12f} deg"

    def pri(self, A, B, p, u, kind="prismatic"):
        name = self._name("S" if kind == "prismatic" else "T")
        self.joints[name] = {"type": kind, "links": [A, B], "at": p, "axis": self.axis(u)}
        return name

    def rand_dir(self):
        a = self.rng.uniform(0, 2 * math.pi)
        return np.array([math.cos(a), math.sin(a)])

    def dir_away(self, v, min_deg=30):
        """A random unit vector at least min_deg from +-v."""
        v = np.asarray(v, float) / np.linalg.norm(v)
        base = math.atan2(v[1], v[0])
        a = base + math.radians(self.rng.uniform(min_deg, 180 - min_deg))
        return np.array([math.cos(a), math.sin(a)])

    # groups -----------------------------------------------------------------
    def bases(self, k):
        cands = ["ground"] + self.moving()
        out = []
        for _ in range(k):
            # prefer recent bodies so that chains get deep
            w = np.array([1.0] + [1.0 + i for i in range(len(cands) - 1)])
            out.append(cands[self.rng.choice(len(cands), p=w / w.sum())])
        if k >= 2 and all(b == out[0] for b in out):
            others = [c for c in cands if c != out[0]]
            out[-1] = others[self.rng.integers(len(others))]
        return out

    def mid_offset(self, a, c, lo=0.3, hi=0.8):
        d = c - a
        L = np.linalg.norm(d)
        if L < 1e-3:
            return a + self.rng.uniform(0.3, 0.6, 2)
        n = np.array([-d[1], d[0]]) / L
        return 0.5 * (a + c) + n * L * self.rng.uniform(lo, hi) * self.rng.choice([-1, 1]) + d * self.rng.uniform(-0.2, 0.2)

    def crank(self):
        O = self.attach("ground", self.rng.uniform(-0.3, 0.3, 2), "O")
        P = self.pt(self.xy(O) + self.rand_dir() * self.rng.uniform(0.15, 0.4), "A")
        c = self.link([O, P], "crank")
        j = self.rev("ground", c, O)
        return c, j

    def slider(self):
        B = self.pt(self.rng.uniform(-0.3, 0.3, 2), "B")
        s = self.link([B], "slider")
        if self.rng.random() < 0.5:
            self.links[s]["points"].append(self.pt(self.xy(B) + self.rng.uniform(-0.2, 0.2, 2), "B"))
        j = self.pri("ground", s, B, self.rand_dir())
        return s, j

    def RRR(self, E1, E2):
        A = self.attach(E1, prefix="A")
        C = self.attach(E2, prefix="C")
        if np.linalg.norm(self.xy(A) - self.xy(C)) < 0.15:
            self.points[C] = list(self.xy(A) + self.rand_dir() * 0.4)
        Bp = self.pt(self.mid_offset(self.xy(A), self.xy(C)), "B")
        l1 = self.link([A, Bp])
        l2 = self.link([Bp, C] if self.rng.random() < 0.5 else [C, Bp])
        self.rev(E1, l1, A)
        self.rev(l1, l2, Bp)
        self.rev(E2, l2, C)
        return [l1, l2]

    def RRP(self, E1, E2):
        A = self.attach(E1, prefix="A")
        Bp = self.pt(self.xy(A) + self.rand_dir() * self.rng.uniform(0.25, 0.6), "B")
        l1 = self.link([A, Bp])
        ab = self.xy(Bp) - self.xy(A)
        u = self.dir_away(ab, 30)
        r = self.rng.random()
        if r < 0.4:      # slider pin at B, line on E2
            l2 = self.link([Bp], "sl")
            self.pri(E2, l2, Bp, u)
        elif r < 0.7:    # offset: slide at another point of the slider
            off = self.pt(self.xy(Bp) + self.rng.uniform(-0.15, 0.15, 2), "D")
            l2 = self.link([Bp, off], "sl")
            self.pri(E2, l2, off, u)
        else:            # the line is carried by the slider, E2 holds the point
            D = self.attach(E2, prefix="D")
            l2 = self.link([Bp, self.pt(self.xy(Bp) + u * 0.2, "D")], "sl")
            # at: a point of E2 only; slider carries the line through it
            self.points[D] = list(self.xy(D))
            self.pri(l2, E2, D, u)
        self.rev(E1, l1, A)
        self.rev(l1, l2, Bp)
        return [l1, l2]

    def RPR(self, E1, E2):
        A = self.attach(E1, prefix="A")
        C = self.attach(E2, prefix="C")
        if np.linalg.norm(self.xy(A) - self.xy(C)) < 0.2:
            self.points[C] = list(self.xy(A) + self.rand_dir() * 0.5)
        a, c = self.xy(A), self.xy(C)
        d = (c - a) / np.linalg.norm(c - a)
        # cylinder-like with an offset: slide line roughly along A->C
        u = d if self.rng.random() < 0.5 else self.dir_away(np.array([-d[1], d[0]]), 40)
        M = self.pt(a + (c - a) * self.rng.uniform(0.35, 0.65) + np.array([-d[1], d[0]]) * self.rng.uniform(-0.1, 0.1), "M")
        l1 = self.link([A, self.pt(a + u * 0.3, "X")], "barrel")
        l2 = self.link([C, M], "rod")
        self.rev(E1, l1, A)
        self.rev(E2, l2, C)
        self.pri(l1, l2, M, u)
        return [l1, l2]

    def PRP(self, E1, E2):
        Bp = self.pt(self.near(E1) + self.rng.uniform(-0.3, 0.3, 2), "B")
        u1 = self.rand_dir()
        u2 = self.dir_away(u1, 35)
        b1 = self.pt(self.xy(Bp) + self.rng.uniform(-0.15, 0.15, 2), "D")
        l1 = self.link([Bp, b1] if self.rng.random() < 0.5 else [b1, Bp], "sl")
        b2 = self.pt(self.xy(Bp) + self.rng.uniform(-0.15, 0.15, 2), "D")
        l2 = self.link([b2, Bp], "sl")
        self.pri(E1, l1, b1, u1)
        self.rev(l1, l2, Bp)
        self.pri(E2, l2, b2, u2)
        return [l1, l2]

    def RPP(self, E1, E2):
        A = self.attach(E1, prefix="A")
        Y = self.pt(self.xy(A) + self.rand_dir() * self.rng.uniform(0.25, 0.5), "Y")
        u = self.dir_away(self.xy(Y) - self.xy(A), 35)
        w = self.dir_away(u, 35)
        l1 = self.link([A, self.pt(self.xy(A) + self.rng.uniform(-0.2, 0.2, 2), "X")], "arm")
        Y2 = self.pt(self.xy(Y) + self.rng.uniform(-0.15, 0.15, 2), "Z")
        l2 = self.link([Y, Y2], "sl")
        self.rev(E1, l1, A)
        self.pri(l1, l2, Y, u)
        self.pri(E2, l2, Y2, w)
        return [l1, l2]

    def triad(self, E1, E2, E3):
        c = self.rng.uniform(-0.2, 0.2, 2) + np.mean([self.near(E) for E in (E1, E2, E3)], axis=0)
        Bs = []
        for k in range(3):
            ang = 2 * math.pi * k / 3 + self.rng.uniform(-0.4, 0.4)
            Bs.append(self.pt(c + self.rng.uniform(0.2, 0.35) * np.array([math.cos(ang), math.sin(ang)]), "B"))
        tern = self.link(list(Bs), "tern")
        out = [tern]
        for k, E in enumerate((E1, E2, E3)):
            b = self.xy(Bs[k])
            A = self.attach(E, b + (b - c) / np.linalg.norm(b - c) * self.rng.uniform(0.3, 0.6) + self.rng.uniform(-0.15, 0.15, 2), "A")
            lk = self.link([A, Bs[k]], "bin")
            self.rev(E, lk, A)
            self.rev(tern, lk, Bs[k])
            out.append(lk)
        return out

    def slotted_coupler(self, E1):
        """One-body group: a link pinned on E1 whose slot slides over a fixed ground pin."""
        A = self.attach(E1, prefix="A")
        pin = self.attach("ground", self.xy(A) + self.rand_dir() * self.rng.uniform(0.3, 0.6), "Q")
        u = self.xy(pin) - self.xy(A)
        tip = self.pt(self.xy(A) + u * self.rng.uniform(1.3, 1.8), "C")
        cl = self.link([A, tip], "coupler")
        self.rev(E1, cl, A)
        if self.rng.random() < 0.3:
            u = self.dir_away(np.array([-u[1], u[0]]), 40)
        self.pri(cl, "ground", pin, u, kind="slot")
        return [cl]

    def slotted_lever(self, E1):
        """One-body group: a lever pivoted on ground with a slot guiding a pin of E1."""
        pin = self.attach(E1, prefix="Q")
        O4 = self.attach("ground", self.xy(pin) + self.rand_dir() * self.rng.uniform(0.3, 0.6), "O")
        u = self.xy(pin) - self.xy(O4)
        tip = self.pt(self.xy(O4) + u / np.linalg.norm(u) * self.rng.uniform(0.6, 1.0) * 1.3, "C")
        lever = self.link([O4, tip], "lever")
        self.rev("ground", lever, O4)
        if self.rng.random() < 0.7:
            u = u  # slot along O4 -> pin
        else:
            u = self.dir_away(np.array([-u[1], u[0]]), 40)
        self.pri(lever, E1, pin, u, kind="slot")
        return [lever]


def to_deg(x):
    return f"{math.degrees(x):.12f} deg"


def crank_and_rod(b, slider, lo, hi):
    """A crank on a ground pivot near the slider's pin and a rod from the crank to that pin
    (the crank's length a fraction lo..hi of the pivot–pin distance); returns (crank, rod)."""
    O = b.attach("ground", b.xy(b.links[slider]["points"][0]) + b.rand_dir() * 0.5, "O")
    Bp = b.links[slider]["points"][0]
    P = b.pt(b.mid_offset(b.xy(O), b.xy(Bp), lo, hi), "P")
    crank = b.link([O, P], "crank")
    rod = b.link([P, Bp], "rod")
    b.rev("ground", crank, O)
    b.rev(crank, rod, P)
    b.rev(rod, slider, Bp)
    return crank, rod


def build(seed, kind=None):
    rng = np.random.default_rng(seed)
    b = Builder(rng)
    kind = kind or KINDS[seed % len(KINDS)]
    # driving unit
    if kind == "slidercrank" or (kind in ("RRR", "RRP", "RPR", "PRP", "RPP", "chain") and rng.random() < 0.3):
        drv, djoint = b.slider()
        natural = ("slide", djoint)
    else:
        drv, djoint = b.crank()
        natural = ("angle", djoint)
    groups = []
    if kind == "fourbar":
        groups.append(("RRR", b.RRR(drv, "ground")))
    elif kind == "slidercrank":
        # the slider is driven; a crank is the output
        crank, rod = crank_and_rod(b, drv, 0.2, 0.6)
        groups.append(("RRR", [crank, rod]))
    elif kind in ("RRR", "RRP", "RPR", "PRP", "RPP"):
        E1, E2 = drv, "ground"
        if rng.random() < 0.5:
            E1, E2 = E2, E1
        groups.append((kind, getattr(b, kind)(E1, E2)))
    elif kind == "chain":
        n = int(rng.integers(2, 4))
        for _ in range(n):
            k = ["RRR", "RRP", "RPR", "PRP", "RPP"][int(rng.integers(5))]
            E1, E2 = b.bases(2)
            groups.append((k, getattr(b, k)(E1, E2)))
    elif kind == "triad":
        Es = [drv, "ground", "ground"]
        rng.shuffle(Es)
        groups.append(("triad", b.triad(*Es)))
        if rng.random() < 0.4:
            E1, E2 = b.bases(2)
            groups.append(("RRR", b.RRR(E1, E2)))
    elif kind == "slotpin":
        cl = b.slotted_coupler(drv)
        groups.append(("unit", cl))
        if rng.random() < 0.6:
            k = ["RRR", "RRP", "RPR"][int(rng.integers(3))]
            groups.append((k, getattr(b, k)(cl[0], "ground")))
    elif kind == "quickreturn":
        lever = b.slotted_lever(drv)
        groups.append(("unit", lever))
        k = ["RRR", "RRP"][int(rng.integers(2))]
        groups.append((k, getattr(b, k)(lever[0], "ground")))
    return b, drv, djoint, natural, kind


def add_actuators(b, drv, djoint, natural, rng):
    acts = {}
    if natural[0] == "angle":
        acts["motor"] = {"type": "angle", "joint": djoint}
    else:
        acts["ram"] = {"type": "slide", "joint": djoint}
    moving = b.moving()
    # alternatives: one of each kind where it applies
    def has_line(link, pin):
        return link == "ground" or any(p != pin for p in b.links[link]["points"])

    revs = [j for j, s in b.joints.items() if s["type"] == "revolute" and j != djoint
            and all(has_line(l, s.get("at", j)) for l in s["links"])]
    if revs:
        acts["ang"] = {"type": "angle", "joint": revs[int(rng.integers(len(revs)))]}
    two = [l for l in moving if len(b.links[l]["points"]) >= 2]
    if two:
        acts["tilt"] = {"type": "orientation", "link": two[int(rng.integers(len(two)))]}
    L = moving[int(rng.integers(len(moving)))]
    pts = [p for p in b.links[L]["points"] if p not in b.links["ground"]["points"]]
    X = b.attach("ground", b.xy(pts[0]) + b.rand_dir() * rng.uniform(0.4, 0.8), "G")
    acts["cyl"] = {"type": "distance", "points": [X, pts[int(rng.integers(len(pts)))]]}
    if rng.random() < 0.5:
        acts["cyl"]["links"] = ["ground", L]
    if len(moving) >= 2 and rng.random() < 0.6:
        L1, L2 = rng.choice(len(moving), 2, replace=False)
        p1 = b.links[moving[L1]]["points"][0]
        p2 = b.links[moving[L2]]["points"][-1]
        if np.linalg.norm(b.xy(p1) - b.xy(p2)) > 0.1:
            acts["cyl2"] = {"type": "distance", "points": [p1, p2], "links": [moving[L1], moving[L2]]}
    pris = [j for j, s in b.joints.items() if s["type"] == "prismatic" and j != djoint]
    if pris:
        acts["ram2"] = {"type": "slide", "joint": pris[int(rng.integers(len(pris)))]}
    L = moving[int(rng.integers(len(moving)))]
    pts = b.links[L]["points"]
    at = pts[int(rng.integers(len(pts)))]
    r = rng.random()
    if r < 0.4 or len(pts) < 2:
        acts["hand"] = {"type": "force", "link": L, "at": at, "direction": [round(float(v), 6) for v in b.rand_dir()]}
    else:
        X, Y = rng.choice(len(pts), 2, replace=False)
        key = "along" if r < 0.7 else "normal_to"
        acts["hand"] = {"type": "force", "link": L, "at": at, key: [pts[X], pts[Y]]}
    L = moving[int(rng.integers(len(moving)))]
    acts["shaft"] = {"type": "torque", "link": L}
    return acts


def mass_props(b, rng):
    for L in b.moving():
        spec = b.links[L]
        pts = spec["points"]
        r = rng.random()
        if r < 0.15:
            continue
        spec["mass"] = round(float(rng.uniform(0.2, 3.0)), 6)
        if r < 0.55:
            if len(pts) >= 4:
                # a uniform plate needs a simple outline: order the points around their mean
                c = np.mean([b.xy(p) for p in pts], axis=0)
                pts.sort(key=lambda p: math.atan2(*(b.xy(p) - c)[::-1]))
            continue
        c = np.mean([b.xy(p) for p in pts], axis=0) + rng.uniform(-0.05, 0.05, 2)
        spec["com"] = [round(float(c[0]), 9), round(float(c[1]), 9)]
        if r < 0.8:
            spec["inertia"] = round(float(rng.uniform(0.001, 0.1)), 6)


def add_loads(b, rng):
    moving = b.moving()
    for _ in range(int(rng.integers(0, 4))):
        L = moving[int(rng.integers(len(moving)))]
        pts = b.links[L]["points"]
        t = rng.random()
        if t < 0.45:
            ld = {"type": "force", "link": L, "at": pts[int(rng.integers(len(pts)))],
                  "value": [round(float(v), 6) for v in rng.uniform(-50, 50, 2)]}
            if rng.random() < 0.4:
                ld["frame"] = "link"
            b.loads.append(ld)
        elif t < 0.75:
            b.loads.append({"type": "torque", "link": L, "value": round(float(rng.uniform(-10, 10)), 6)})
        else:
            A = ["ground"] + moving
            A = A[int(rng.integers(len(A)))]
            if A == L:
                A = "ground"
            X = b.attach(A, prefix="K") if A == "ground" else b.links[A]["points"][0]
            Y = pts[-1]
            if np.linalg.norm(b.xy(X) - b.xy(Y)) < 0.05:
                continue
            ld = {"type": "spring", "links": [A, L], "points": [X, Y],
                  "stiffness": round(float(rng.uniform(10, 2000)), 6),
                  "rest_length": round(float(rng.uniform(0.0, 0.8)), 6)}
            if rng.random() < 0.6:
                ld["damping"] = round(float(rng.uniform(0.1, 20)), 6)
            if rng.random() < 0.4:
                ld["links"] = ld["links"][::-1]
                ld["points"] = ld["points"][::-1]
            b.loads.append(ld)


def document(b, acts, motion, analysis, gravity, seed, kind):
    links = {}
    if b.links["ground"]["points"]:
        links["ground"] = b.links["ground"]
    for k in b.moving():
        links[k] = b.links[k]
    doc = {"name": f"random {kind} seed {seed}", "gravity": gravity,
           "points": b.points, "links": links, "joints": b.joints,
           "actuators": acts, "motion": motion, "analysis": analysis}
    if b.loads:
        doc["loads"] = b.loads
    return doc


def structural_mutations(b, acts, rng):
    """Variations that change coordinates or the way an element is named."""
    for L in b.moving():
        spec = b.links[L]
        if len(spec["points"]) == 2 and "mass" in spec and "com" not in spec and rng.random() < 0.3:
            # a third point on the bar's line (beyond its end: the bar then runs to it)
            a, c = b.xy(spec["points"][0]), b.xy(spec["points"][1])
            t = float(rng.choice([0.5, 1.5, -0.25]))
            spec["points"].append(b.pt(a + t * (c - a), "K"))
    for L in b.moving():
        pts = b.links[L]["points"]
        if len(pts) >= 2 and rng.random() < 0.2:
            X, Y = rng.choice(len(pts), 2, replace=False)
            b.links[L]["line"] = [pts[X], pts[Y]]
    for name in ("cyl", "cyl2"):
        a = acts.get(name)
        if a and "links" in a and rng.random() < 0.4:
            def first(p):
                return next(l for l in b.links if p in b.links[l]["points"])
            if first(a["points"][0]) != first(a["points"][1]):
                del a["links"]
    h = acts.get("hand")
    if h and "direction" in h and rng.random() < 0.4:
        h["direction"] = f"{math.degrees(math.atan2(h['direction'][1], h['direction'][0])):.12f} deg"


def fmt(v, unit, factor):
    return f"{v / factor:.15g} {unit}"


def representation_mutations(doc, rng, q, f, to, speed, acc, steps):
    """Same mechanism and motion, written differently (units, whole turns, one step)."""
    done = []
    doc = json.loads(json.dumps(plain(doc)))
    mo = doc["motion"]
    r = rng.random()
    if q == "angle" and r < 0.15:
        k = int(rng.choice([-2, -1, 1, 2]))
        mo["from"] = to_deg(f + 2 * math.pi * k)
        mo["to"] = to_deg(to + 2 * math.pi * k)
        done.append(f"whole turns {k:+d}")
    r = rng.random()
    if r < 0.05:
        mo["steps"] = 1
        mo.pop("to")
        done.append("one step")
    elif r < 0.1:
        mo["to"] = mo["from"]
        done.append("from = to")
    if rng.random() < 0.25:
        done.append("units")
        for p, xy in doc["points"].items():
            doc["points"][p] = [fmt(xy[0], "mm", 1e-3), fmt(xy[1], "cm", 1e-2)]
        for L, spec in doc["links"].items():
            if "mass" in spec:
                spec["mass"] = fmt(spec["mass"], "g", 1e-3)
            if "inertia" in spec:
                spec["inertia"] = fmt(spec["inertia"], "g·cm^2", 1e-7)
            if "com" in spec:
                spec["com"] = [fmt(spec["com"][0], "mm", 1e-3), fmt(spec["com"][1], "mm", 1e-3)]
        doc["gravity"] = [fmt(doc["gravity"][0], "m/s^2", 1.0), fmt(doc["gravity"][1], "mm/s^2", 1e-3)]
        for ld in doc.get("loads", []):
            if ld["type"] == "force":
                ld["value"] = [fmt(ld["value"][0], "kN", 1e3), fmt(ld["value"][1], "N", 1.0)]
            elif ld["type"] == "torque":
                ld["value"] = fmt(ld["value"], "N·mm", 1e-3)
            else:
                ld["stiffness"] = fmt(ld["stiffness"], "N/mm", 1e3)
                ld["rest_length"] = fmt(ld["rest_length"], "mm", 1e-3)
                if "damping" in ld:
                    ld["damping"] = fmt(ld["damping"], "N·s/m", 1.0)
        if q == "angle":
            mo["speed"] = fmt(speed, "rpm", 2 * math.pi / 60)
            mo["acceleration"] = fmt(acc, "deg/s^2", math.pi / 180)
        else:
            mo["from"] = fmt(f, "mm", 1e-3)
            if "to" in mo:
                mo["to"] = fmt(to, "mm", 1e-3) if mo["to"] != mo["from"] and "from = to" not in done else mo["from"]
            mo["speed"] = fmt(speed, "mm/s", 1e-3)
            mo["acceleration"] = fmt(acc, "mm/s^2", 1e-3)
    if doc["gravity"] == [0, -9.81] and rng.random() < 0.5:
        del doc["gravity"]
        done.append("default gravity")
    if not done:
        return None
    return doc, done


def coordinate_quantity(t):
    return "angle" if t in ("angle", "orientation") else "length"


def path_ok(doc, need_margin=1e-5):
    """True when the reference solves every step well away from singular/dead points."""
    try:
        m = R.Model(doc)
        steps = R.sweep(m, force_analysis=False)
    except (R.Singular, np.linalg.LinAlgError, ValueError, ZeroDivisionError):
        return False
    for s in steps:
        if s["rcond"] < need_margin:
            return False
    return True


NDOF_KINDS = ["fivebar", "crankslider2"]


def generate_ndof(seed, kind):
    """Two drivers: a five-bar (two cranks) or a crank and a slider joined by a dyad."""
    for attempt in range(40):
        rng = np.random.default_rng(seed * 1000 + attempt)
        b = Builder(rng)
        c1, j1 = b.crank()
        if kind == "fivebar":
            c2, j2 = b.crank()
            nat2 = {"type": "angle", "joint": j2}
        else:
            c2, j2 = b.slider()
            nat2 = {"type": "slide", "joint": j2}
        if np.linalg.norm(b.xy(b.links[c1]["points"][-1]) - b.xy(b.links[c2]["points"][-1])) < 0.2:
            continue
        b.RRR(c1, c2)
        if rng.random() < 0.4:
            E1, E2 = b.bases(2)
            k = ["RRR", "RRP", "RPR"][int(rng.integers(3))]
            getattr(b, k)(E1, E2)
        acts = add_actuators(b, c1, j1, ("angle", j1), rng)
        acts = {"motor": acts.pop("motor"), "motor2": nat2, **acts}
        mass_props(b, rng)
        add_loads(b, rng)
        gravity = [0, -9.81] if rng.random() < 0.7 else [round(float(v), 6) for v in rng.uniform(-10, 10, 2)]
        analysis = ["kinetostatic", "kinetostatic", "static", "kinematic"][int(rng.integers(4))]
        doc = document(b, acts, {"steps": 2, "drivers": [{"by": "motor", "from": 0.0}, {"by": "motor2", "from": 0.0}]},
                       analysis, gravity, seed, kind)
        m = R.Model(doc)
        mech = R.Mech(m)
        st = R.State(m, R.drawn_q(m))
        _, J, _ = mech.system(st, m.drivers)
        if R.scaled_rcond(mech, J) < 1e-3:
            continue
        c0 = R.drawn_coordinates(mech, m.drivers)
        # drop alternatives that cannot move at all (no rate for either driver)
        Rm = R.rate_matrix(m, mech, R.drawn_q(m), m.drivers, m.actuators)
        for a, row in zip(m.actuators[2:], Rm[2:]):
            if np.max(np.abs(row)) * 1.0 / R.coordinate_unit(m, a) < 1e-2:
                del doc["actuators"][a["name"]]
        steps = int(rng.integers(3, 8))
        spans = [rng.uniform(0.1, 0.5), rng.uniform(0.1, 0.5) if kind == "fivebar" else rng.uniform(0.02, 0.1) * m.L]
        for shrink in range(5):
            drivers = []
            for k, (name, c) in enumerate(zip(("motor", "motor2"), c0)):
                ang = k == 0 or kind == "fivebar"
                f = c - 0.3 * spans[k]
                to = c + 0.7 * spans[k] * rng.choice([-1, 1])
                sp = float(rng.uniform(-3, 3))
                ac = float(rng.uniform(-10, 10))
                if ang:
                    drivers.append({"by": name, "from": to_deg(f), "to": to_deg(to), "speed": f"{sp:.12g} rad/s", "acceleration": round(ac, 9)})
                else:
                    drivers.append({"by": name, "from": round(f, 12), "to": round(to, 12), "speed": round(0.2 * sp, 9), "acceleration": round(0.2 * ac, 9)})
            doc["motion"] = {"steps": steps, "drivers": drivers}
            if path_ok(doc):
                return doc, {"kind": kind, "attempt": attempt, "by": "motor+motor2", "type": "2 DOF"}
            spans = [0.5 * x for x in spans]
    raise RuntimeError(f"seed {seed}: no valid 2-DOF model found")


def generate(seed, kind=None):
    """Returns (doc, info) for a seed; info names the kind and what was varied."""
    if kind is None and seed % 13 == 12:
        kind = NDOF_KINDS[(seed // 13) % 2]
    if kind in NDOF_KINDS:
        return generate_ndof(seed, kind)
    for attempt in range(40):
        rng = np.random.default_rng(seed * 1000 + attempt)
        b, drv, djoint, natural, kind_ = build(seed * 1000 + attempt, kind or KINDS[seed % len(KINDS)])
        acts = add_actuators(b, drv, djoint, natural, rng)
        mass_props(b, rng)
        add_loads(b, rng)
        gravity = [0, -9.81] if rng.random() < 0.7 else [round(float(v), 6) for v in rng.uniform(-10, 10, 2)]
        analysis = ["kinetostatic"] * 6 + ["static"] * 2 + ["kinematic"]
        analysis = analysis[int(rng.integers(len(analysis)))]
        structural_mutations(b, acts, rng)
        # drop actuators that cannot drive the mechanism here (zero rate at the drawing)
        probe = document(b, acts, {"by": list(acts)[0], "from": 0.0}, "kinematic", gravity, seed, kind_)
        pm = R.Model(probe)
        pmech = R.Mech(pm)
        try:
            qd = R.velocity(pmech, R.drawn_q(pm), pm.drivers, np.array([1.0]))
        except np.linalg.LinAlgError:
            continue
        st = R.State(pm, R.drawn_q(pm), qd)
        for a in pm.actuators[1:]:
            _, g, _ = pmech.coordinate(st, a)
            rr = float(g[3:] @ qd)
            unit = pm.L if a["type"] in ("distance", "slide", "force") else 1.0
            unit0 = pm.L if pm.actuators[0]["type"] in ("distance", "slide") else 1.0
            if abs(rr) * unit0 / unit < 1e-2:
                del acts[a["name"]]
        # motion actuator: the natural one mostly, else another coordinate actuator
        names = [n for n, a in acts.items() if a["type"] in ("angle", "orientation", "distance", "slide")]
        by = names[0] if rng.random() < 0.65 else names[int(rng.integers(len(names)))]
        doc = document(b, acts, {"by": by, "from": 0.0}, analysis, gravity, seed, kind_)
        m = R.Model(doc)
        mech = R.Mech(m)
        c0 = R.drawn_coordinates(mech, m.drivers)[0]
        # the drawn configuration must be regular for the motion actuator
        st = R.State(m, R.drawn_q(m))
        _, J, _ = mech.system(st, m.drivers)
        if R.scaled_rcond(mech, J) < 1e-3:
            continue
        t = acts[by]["type"]
        q = coordinate_quantity(t)
        span = rng.uniform(0.1, 0.8) if q == "angle" else rng.uniform(0.03, 0.15) * m.L
        start = rng.uniform(-0.5, 0.5) * span
        steps = int(rng.integers(3, 10))
        speed = 0.0 if rng.random() < 0.2 else float(rng.uniform(-5, 5)) * (1 if q == "angle" else 0.3)
        acc = 0.0 if rng.random() < 0.3 else float(rng.uniform(-20, 20)) * (1 if q == "angle" else 0.3)
        for shrink in range(5):
            f, to = c0 + start, c0 + start + span * rng.choice([-1, 1])
            if q == "angle":
                motion = {"by": by, "from": to_deg(f), "to": to_deg(to), "steps": steps,
                          "speed": f"{speed:.12g} rad/s", "acceleration": round(acc, 9)}
            else:
                motion = {"by": by, "from": round(f, 12), "to": round(to, 12), "steps": steps,
                          "speed": round(speed, 9), "acceleration": round(acc, 9)}
            doc["motion"] = motion
            if path_ok(doc):
                info = {"kind": kind_, "attempt": attempt, "by": by, "type": t}
                mutated = representation_mutations(doc, rng, q, f, to, speed, acc, steps)
                if mutated is not None:
                    doc, info["mutations"] = mutated
                return doc, info
            span *= 0.5
            start *= 0.5
    raise RuntimeError(f"seed {seed}: no valid model found")


# ----------------------------------------------------------------------------- harder kinds
# New kinds, only reached through generate(seed, kind) with one of these names (check.py
# --kinds): the seeds of KINDS and NDOF_KINDS above are unchanged.
#   long       full or near-full crank turns (four-bars, slider-cranks, chains), 36-90 steps,
#              or wide ranges of another driver: toggles and dead centres give steps that
#              cannot assemble (compared in status; the branch after them by signature)
#   bigchain   4-6 groups (triads among them), bases among all earlier links: multi-loop
#              six- and eight-bars (Watt, Stephenson shapes)
#   compound   three links at one pin (two revolute joints at one point), slots and
#              prismatic joints between two moving links
#   inner      the motion prescribed inside the chain: distance between two moving links,
#              angle at a joint of two moving links, orientation of a coupler
#   loads      link-frame forces, springs (with damping) between moving links at nonzero
#              speed, gravity in odd directions; static and kinetostatic
NEW_KINDS = ["long", "bigchain", "compound", "inner", "loads"]
DYADS = ["RRR", "RRP", "RPR", "PRP", "RPP"]


class Builder2(Builder):
    """Builder with compound hinges: an "A" attachment may reuse a revolute joint's point."""

    def __init__(self, rng, compound=0.0):
        super().__init__(rng)
        self.compound = compound

    def attach(self, link, xy=None, prefix="P"):
        if prefix == "A" and self.compound > 0 and self.rng.random() < self.compound:
            sites = [s.get("at", j) for j, s in self.joints.items()
                     if s["type"] == "revolute" and link in s["links"]]
            sites = [p for p in dict.fromkeys(sites) if p in self.links[link]["points"]]
            if sites:
                return sites[int(self.rng.integers(len(sites)))]
        return super().attach(link, xy, prefix)

    def bases_uniform(self, k):
        cands = ["ground"] + self.moving()
        out = [cands[int(self.rng.integers(len(cands)))] for _ in range(k)]
        if k >= 2 and all(x == out[0] for x in out):
            others = [c for c in cands if c != out[0]]
            out[-1] = others[int(self.rng.integers(len(others)))]
        return out

    def slot_moving(self, E1, E2):
        """One-body group: a link pinned on E1 whose slot guides a pin of E2 (E2 may move)."""
        A = self.attach(E1, prefix="A")
        pin = self.attach(E2, self.xy(A) + self.rand_dir() * self.rng.uniform(0.3, 0.6), "Q")
        u = self.xy(pin) - self.xy(A)
        tip = self.pt(self.xy(A) + u * self.rng.uniform(1.3, 1.8), "C")
        cl = self.link([A, tip], "slotted")
        self.rev(E1, cl, A)
        if self.rng.random() < 0.3:
            u = self.dir_away(np.array([-u[1], u[0]]), 40)
        self.pri(cl, E2, pin, u, kind="slot")
        return [cl]

    def group(self, kind, uniform=True):
        pick = self.bases_uniform if uniform else self.bases
        if kind == "triad":
            return self.triad(*pick(3))
        if kind == "slot":
            return self.slot_moving(*pick(2))
        return getattr(self, kind)(*pick(2))


def grashof(b, drv, l1):
    """Four-bar crank drv + RRR [l1, l2]: (is crank-rocker, lengths)."""
    pts = lambda l: [b.xy(p) for p in b.links[l]["points"]]
    s = np.linalg.norm(pts(drv)[1] - pts(drv)[0])
    return s


def build2(seed, kind, rng):
    comp = 0.6 if kind == "compound" else (0.25 if kind in ("inner", "loads") else 0.0)
    b = Builder2(rng, comp)
    sub = kind
    if kind == "long":
        sub = ["fourbar", "fourbar", "slidercrank", "chain", "chain", "bigchain"][int(rng.integers(6))]
    elif kind in ("inner", "loads"):
        sub = ["bigchain", "compound", "chain"][int(rng.integers(3))]
    if sub == "slidercrank" or (sub in ("chain", "bigchain", "compound") and rng.random() < 0.2):
        drv, djoint = b.slider()
        natural = ("slide", djoint)
    else:
        drv, djoint = b.crank()
        natural = ("angle", djoint)
    if sub == "fourbar":
        b.RRR(drv, "ground")
    elif sub == "slidercrank":
        if natural[0] == "slide":
            crank, _ = crank_and_rod(b, drv, 0.1, 0.4)
            djoint = [j for j, s in b.joints.items() if s["links"] == ["ground", crank] or s["links"] == [crank, "ground"]][0]
            natural, drv = ("angle", djoint), crank
        else:
            b.RRP(drv, "ground")
    elif sub == "chain":
        # long turns: no PRP, whose two guides turn parallel (pin at infinity) on a full turn
        # and come back on the only assembly with det(Phi_q) of the other sign, which the
        # tracked reference's signature cannot follow
        dy = ["RRR", "RRP", "RPR", "RPP", "triad"] if kind == "long" else DYADS
        for _ in range(int(rng.integers(1, 4))):
            b.group(dy[int(rng.integers(len(dy)))], uniform=False)
    elif sub == "bigchain":
        n = int(rng.integers(4, 7))
        dy = ["RRR", "RRP", "RPR", "RPP"] if kind == "long" else DYADS
        kinds = [dy[int(rng.integers(len(dy)))] if rng.random() < 0.75 else "triad" for _ in range(n)]
        for k in kinds:
            b.group(k)
    elif sub == "compound":
        n = int(rng.integers(2, 5))
        for _ in range(n):
            r = rng.random()
            k = "slot" if r < 0.25 else ("triad" if r < 0.35 else ["RRR", "RRR", "RPR", "RPP", "RRP"][int(rng.integers(5))])
            b.group(k)
    return b, drv, djoint, natural, sub


def add_loads2(b, rng):
    """Several loads of the kinds the harder models need."""
    moving = b.moving()
    for _ in range(int(rng.integers(2, 6))):
        L = moving[int(rng.integers(len(moving)))]
        pts = b.links[L]["points"]
        t = rng.random()
        if t < 0.35:
            b.loads.append({"type": "force", "link": L, "at": pts[int(rng.integers(len(pts)))],
                            "value": [round(float(v), 6) for v in rng.uniform(-50, 50, 2)], "frame": "link"})
        elif t < 0.45:
            b.loads.append({"type": "torque", "link": L, "value": round(float(rng.uniform(-10, 10)), 6)})
        else:
            others = [l for l in moving if l != L]
            A = others[int(rng.integers(len(others)))] if others else "ground"
            X = b.links[A]["points"][int(rng.integers(len(b.links[A]["points"])))] if A != "ground" else b.attach("ground", prefix="K")
            Y = pts[int(rng.integers(len(pts)))]
            if np.linalg.norm(b.xy(X) - b.xy(Y)) < 0.05:
                continue
            b.loads.append({"type": "spring", "links": [A, L], "points": [X, Y],
                            "stiffness": round(float(rng.uniform(10, 2000)), 6),
                            "rest_length": round(float(rng.uniform(0.0, 0.8)), 6),
                            "damping": round(float(rng.uniform(0.5, 30)), 6)})


def tracked_ok(doc, min_ok=0.5, need_margin=1e-5):
    """Long paths: the tracked reference (blocked steps allowed) must give at least min_ok
    of the steps, each well away from singular points. Returns (ok, number blocked)."""
    try:
        m = R.Model(doc)
        steps = R.sweep_tracked(m, force_analysis=False, random_tries=2)
    except (R.Singular, np.linalg.LinAlgError, ValueError, ZeroDivisionError):
        return False, 0
    good = [s for s in steps if not s.get("blocked")]
    if len(good) < min_ok * len(steps):
        return False, 0
    if any(s["rcond"] < need_margin for s in good):
        return False, 0
    return True, len(steps) - len(good)


def generate2(seed, kind):
    for attempt in range(60):
        s = 7_000_000 + seed * 1000 + attempt
        rng = np.random.default_rng(s)
        b, drv, djoint, natural, sub = build2(s, kind, rng)
        acts = add_actuators(b, drv, djoint, natural, rng)
        mass_props(b, rng)
        if kind == "loads":
            add_loads2(b, rng)
        else:
            add_loads(b, rng)
        odd = kind == "loads" or rng.random() < 0.3
        gravity = [round(float(v), 6) for v in rng.uniform(-10, 10, 2)] if odd else [0, -9.81]
        if kind == "loads":
            analysis = ["kinetostatic", "kinetostatic", "static"][int(rng.integers(3))]
        else:
            analysis = (["kinetostatic"] * 6 + ["static"] * 2 + ["kinematic"])[int(rng.integers(9))]
        if rng.random() < 0.2:
            structural_mutations(b, acts, rng)
        probe = document(b, acts, {"by": list(acts)[0], "from": 0.0}, "kinematic", gravity, seed, kind)
        try:
            pm = R.Model(probe)
            pmech = R.Mech(pm)
            qd = R.velocity(pmech, R.drawn_q(pm), pm.drivers, np.array([1.0]))
        except (np.linalg.LinAlgError, KeyError, ValueError):
            continue
        st = R.State(pm, R.drawn_q(pm), qd)
        unit0 = pm.L if pm.actuators[0]["type"] in ("distance", "slide") else 1.0
        for a in pm.actuators[1:]:
            _, g, _ = pmech.coordinate(st, a)
            rr = float(g[3:] @ qd)
            unit = pm.L if a["type"] in ("distance", "slide", "force") else 1.0
            if abs(rr) * unit0 / unit < 1e-2:
                del acts[a["name"]]
        names = [n for n, a in acts.items() if a["type"] in ("angle", "orientation", "distance", "slide")]
        by = names[0]
        if kind == "inner":
            # a driver inside the chain: both links of it moving
            def inner(n):
                a = acts[n]
                if a["type"] == "angle":
                    return "ground" not in b.joints[a["joint"]]["links"]
                if a["type"] == "orientation":
                    return a["link"] != drv
                if a["type"] == "distance":
                    return "links" in a and "ground" not in a["links"]
                return a["type"] == "slide" and "ground" not in b.joints[a["joint"]]["links"]
            cands = [n for n in names if inner(n)]
            if not cands:
                # add an angle actuator at a joint between two moving links
                revs = [j for j, s_ in b.joints.items() if s_["type"] == "revolute" and "ground" not in s_["links"]
                        and all(len(b.links[l]["points"]) >= 2 or "line" in b.links[l] for l in s_["links"])]
                if not revs:
                    continue
                acts["inner"] = {"type": "angle", "joint": revs[int(rng.integers(len(revs)))]}
                cands = ["inner"]
            by = cands[int(rng.integers(len(cands)))]
        elif rng.random() < (0.3 if kind == "long" else 0.35):
            by = names[int(rng.integers(len(names)))]
        doc = document(b, acts, {"by": by, "from": 0.0}, analysis, gravity, seed, kind)
        try:
            m = R.Model(doc)
            mech = R.Mech(m)
            c0 = R.drawn_coordinates(mech, m.drivers)[0]
            st = R.State(m, R.drawn_q(m))
            _, J, _ = mech.system(st, m.drivers)
            if R.scaled_rcond(mech, J) < 1e-3:
                continue
        except (np.linalg.LinAlgError, KeyError, ValueError, ZeroDivisionError):
            continue
        t = acts[by]["type"]
        q = coordinate_quantity(t)
        need_speed = kind == "loads"
        speed = float(rng.uniform(1, 5) * rng.choice([-1, 1])) if need_speed or rng.random() < 0.8 else 0.0
        acc = 0.0 if rng.random() < 0.3 else float(rng.uniform(-20, 20))
        if q == "length":
            speed *= 0.3
            acc *= 0.3
        if kind == "long":
            steps = int(rng.integers(36, 91))
            if t == "angle" and by == list(acts)[0] and natural[0] == "angle":
                span = 2 * math.pi + rng.uniform(-0.6, 0.3)   # full or near-full turn of the crank
            else:
                span = rng.uniform(1.5, 3.0) if q == "angle" else rng.uniform(0.3, 0.9) * m.L
            start = rng.uniform(-0.5, 0.5) * (1.0 if q == "angle" else 0.2 * m.L)
        else:
            steps = int(rng.integers(3, 21))
            span = rng.uniform(0.1, 1.2) if q == "angle" else rng.uniform(0.03, 0.2) * m.L
            start = rng.uniform(-0.5, 0.5) * span
        sgn = rng.choice([-1, 1])
        for shrink in range(4):
            f, to = c0 + start, c0 + start + span * sgn
            if q == "angle":
                motion = {"by": by, "from": to_deg(f), "to": to_deg(to), "steps": steps,
                          "speed": f"{speed:.12g} rad/s", "acceleration": round(acc, 9)}
            else:
                motion = {"by": by, "from": round(f, 12), "to": round(to, 12), "steps": steps,
                          "speed": round(speed, 9), "acceleration": round(acc, 9)}
            doc["motion"] = motion
            if kind == "long":
                ok, nblocked = tracked_ok(doc)
            else:
                ok, nblocked = path_ok(doc), 0
            if ok:
                info = {"kind": f"{kind}/{sub}", "attempt": attempt, "by": by, "type": t, "blocked": nblocked}
                return doc, info
            if kind == "long" and shrink == 0:
                start = 0.0
                continue
            span *= 0.6
            start *= 0.5
    raise RuntimeError(f"seed {seed}: no valid {kind} model found")


def plain(x):
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x)
    if isinstance(x, (np.integer, int)) and not isinstance(x, bool):
        return int(x)
    return x


def dump(doc):
    import yaml
    doc = plain(doc)
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, default_flow_style=None, width=1000)


if __name__ == "__main__":
    seed = int(sys.argv[1])
    doc, info = generate(seed)
    text = dump(doc)
    if len(sys.argv) > 2:
        with open(sys.argv[2], "w") as f:
            f.write(text)
    else:
        print(text)
