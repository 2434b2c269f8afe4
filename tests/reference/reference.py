#!/usr/bin/python3
"""Independent global planar multibody reference for dyad models.

Written from the documented conventions only (README "Conventions", docs/model-format.md),
without reading dyad's C++ sources.

Coordinates: every moving link l has q_l = (x, y, phi): its frame origin (its first point)
and its rotation from the drawing.  Ground is body 0 with q = 0 for ever.  A point P of
link l is r = (x, y) + R(phi) s with s = drawn P - drawn first point of l.

Constraint rows (holonomic, Phi(q) = 0):
  revolute J [A, B] at P:   r_P^A - r_P^B                                   (2 rows)
  prismatic J [A, B] at P:  phi_B - phi_A ;  n_A . (r_P^B - r_P0^A)         (2 rows)
  slot J [A, B] at P:       n_A . (r_P^B - r_P0^A)                          (1 row)
with n_A = R(phi_A) n0 the axis turned +90 deg, and P0 the drawn P taken as a point of A.
Driver rows: c(q) - x(t) for the motion actuator(s), c its coordinate.

Velocities: Phi_q qd = [0; xd];  accelerations: Phi_q qdd = -gamma + [0; xdd], gamma the
quadratic velocity terms, written analytically per row type.

Forces for actuator a (with the motion's kinematics):  Phi_q^T lambda - g_a E_a = Q,
Q = gravity + loads (+ d'Alembert inertia in kinetostatic), g_a the actuator's generalized
force direction (grad c for coordinate actuators; the link's rotation for a torque; the
point's displacement along the unit direction for a force).  The reaction of joint [A, B]
on B is -Phi_{J, q_B}^T lambda_J (force, and couple about B's origin -> about the joint).
"""
import math
import re

import numpy as np

# ----------------------------------------------------------------------------- units
_UNITS = {
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3},
    "angle": {"rad": 1.0, "deg": math.pi / 180, "°": math.pi / 180},
    "angular_speed": {"rad/s": 1.0, "deg/s": math.pi / 180, "rpm": 2 * math.pi / 60},
    "angular_acceleration": {"rad/s^2": 1.0, "deg/s^2": math.pi / 180},
    "linear_speed": {"m/s": 1.0, "mm/s": 1e-3},
    "linear_acceleration": {"m/s^2": 1.0, "mm/s^2": 1e-3},
    "force": {"N": 1.0, "kN": 1e3, "mN": 1e-3},
    "torque": {"N·m": 1.0, "kN·m": 1e3, "N·mm": 1e-3, "Nm": 1.0},
    "mass": {"kg": 1.0, "g": 1e-3},
    "inertia": {"kg·m^2": 1.0, "g·cm^2": 1e-7},
    "stiffness": {"N/m": 1.0, "N/mm": 1e3, "kN/m": 1e3},
    "damping": {"N·s/m": 1.0, "Ns/m": 1.0},
}


def value(v, quantity):
    """A number or 'number unit' string -> SI float."""
    if isinstance(v, (int, float)):
        return float(v)
    text = str(v).strip()
    m = re.match(r"^([-+0-9.eE]+)\s*(.*)$", text)
    if not m:
        raise ValueError(f"bad value {v!r}")
    num = float(m.group(1))
    unit = m.group(2).strip().replace("*", "·").replace(".", "·").replace("²", "^2")
    unit = re.sub(r"\s*/\s*", "/", unit).replace(" ", "·")
    if unit == "":
        return num
    table = _UNITS[quantity]
    if unit not in table:
        raise ValueError(f"unknown unit {unit!r} for {quantity}")
    return num * table[unit]


def rot(phi):
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s], [s, c]])


PERP = np.array([[0.0, -1.0], [1.0, 0.0]])  # +90 deg


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def angle_of(v):
    return math.atan2(v[1], v[0])


def axis_vector(spec):
    if isinstance(spec, (list, tuple)):
        d = np.array([float(spec[0]), float(spec[1])])
    else:
        a = value(spec, "angle")
        d = np.array([math.cos(a), math.sin(a)])
    return d / np.linalg.norm(d)


# ----------------------------------------------------------------------------- model
class Model:
    def __init__(self, doc):
        self.doc = doc
        self.name = doc.get("name", "model")
        g = doc.get("gravity", [0, -9.81])
        self.gravity = np.array([value(g[0], "linear_acceleration"), value(g[1], "linear_acceleration")])
        self.points = {k: np.array([value(v[0], "length"), value(v[1], "length")]) for k, v in doc["points"].items()}
        links = doc["links"]
        self.link_names = ["ground"] + [k for k in links if k != "ground"]
        self.link_index = {n: i for i, n in enumerate(self.link_names)}
        self.nb = len(self.link_names) - 1  # moving bodies
        self.link_points = {}
        for name in self.link_names:
            spec = links.get(name, {}) if name in links else {}
            self.link_points[name] = list(spec.get("points", []))
        # frame origins (drawn)
        self.origin = {}
        for name in self.link_names:
            if name == "ground":
                self.origin[name] = np.zeros(2)
            else:
                self.origin[name] = self.points[self.link_points[name][0]].copy()
        # drawn direction of each link's line (theta = phi + line0)
        self.line0 = {"ground": 0.0}
        for name in self.link_names[1:]:
            spec = links[name]
            pts = self.link_points[name]
            if "line" in spec:
                X, Y = spec["line"]
                self.line0[name] = angle_of(self.points[Y] - self.points[X])
            elif len(pts) >= 2:
                self.line0[name] = angle_of(self.points[pts[1]] - self.points[pts[0]])
            else:
                self.line0[name] = 0.0
        self.mass = {}
        for name in self.link_names[1:]:
            self.mass[name] = self._mass_props(links[name], self.link_points[name])
        self.joints = []
        for jname, spec in doc["joints"].items():
            A, B = spec["links"]
            at = spec.get("at", jname)
            j = {"name": jname, "type": spec["type"], "A": A, "B": B, "at": at}
            if spec["type"] in ("prismatic", "slot"):
                u = axis_vector(spec["axis"])
                j["u0"] = u
                j["n0"] = PERP @ u
            self.joints.append(j)
        self.joint_by_name = {j["name"]: j for j in self.joints}
        self.actuators = []
        for aname, spec in doc["actuators"].items():
            a = dict(spec)
            a["name"] = aname
            self.actuators.append(self._actuator(a))
        self.act_by_name = {a["name"]: a for a in self.actuators}
        self.loads = []
        for spec in doc.get("loads", []) or []:
            self.loads.append(dict(spec))
        mo = doc["motion"]
        self.steps = int(mo.get("steps", 1))
        if "drivers" in mo:
            drivers = mo["drivers"]
        else:
            drivers = [{k: mo[k] for k in ("by", "from", "to", "speed", "acceleration") if k in mo}]
        self.drivers = []
        for d in drivers:
            act = self.act_by_name[d["by"]]
            if act["type"] in ("angle", "orientation"):
                q, qs, qa = "angle", "angular_speed", "angular_acceleration"
            else:
                q, qs, qa = "length", "linear_speed", "linear_acceleration"
            f = value(d["from"], q)
            t = value(d.get("to", d["from"]), q)
            self.drivers.append({"act": act, "from": f, "to": t,
                                 "speed": value(d.get("speed", 0), qs),
                                 "acceleration": value(d.get("acceleration", 0), qa)})
        self.analysis = doc.get("analysis", "kinetostatic")
        self.L = self.length_scale()

    def length_scale(self):
        """The largest side of the drawing's bounding box: dyad's length scale L (README,
        "Conventions").  Used here for tolerances and the dead-point band."""
        pts = np.array(list(self.points.values()))
        ext = pts.max(axis=0) - pts.min(axis=0)
        return max(float(np.max(ext)), 1e-9)

    # mass properties: (m, com_local (from origin), I about com) or None
    def _mass_props(self, spec, pts):
        if "mass" not in spec:
            return None
        m = value(spec["mass"], "mass")
        P = [self.points[p] for p in pts]
        origin = P[0]
        if "com" in spec:
            c = np.array([value(spec["com"][0], "length"), value(spec["com"][1], "length")])
            inertia = value(spec.get("inertia", 0.0), "inertia")
            return (m, c - origin, inertia)
        if len(P) == 1:
            return (m, np.zeros(2), 0.0)
        if len(P) == 2:
            return (m, 0.5 * (P[0] + P[1]) - origin, m * float(np.sum((P[1] - P[0]) ** 2)) / 12.0)
        # polygon in file order
        xs = np.array([p[0] for p in P]) - origin[0]
        ys = np.array([p[1] for p in P]) - origin[1]
        x1, y1 = np.roll(xs, -1), np.roll(ys, -1)
        cr = xs * y1 - x1 * ys
        area = 0.5 * cr.sum()
        scale = max(np.ptp(xs), np.ptp(ys))
        if abs(area) <= 1e-12 * scale * scale:
            # colinear: uniform bar between the two farthest points
            best = (0, 1, -1.0)
            for i in range(len(P)):
                for k in range(i + 1, len(P)):
                    d = float(np.sum((P[i] - P[k]) ** 2))
                    if d > best[2]:
                        best = (i, k, d)
            i, k, d2 = best
            return (m, 0.5 * (P[i] + P[k]) - origin, m * d2 / 12.0)
        cx = ((xs + x1) * cr).sum() / (6 * area)
        cy = ((ys + y1) * cr).sum() / (6 * area)
        ixx = ((ys * ys + ys * y1 + y1 * y1) * cr).sum() / 12.0
        iyy = ((xs * xs + xs * x1 + x1 * x1) * cr).sum() / 12.0
        j_origin = (ixx + iyy) / area  # per unit area, about the frame origin
        i_c = m * (j_origin - (cx * cx + cy * cy))
        return (m, np.array([cx, cy]), i_c)

    def _actuator(self, a):
        t = a["type"]
        if t == "angle":
            j = self.joint_by_name[a["joint"]]
            P = self.points[j["at"]]
            a["A"], a["B"] = j["A"], j["B"]
            a["a0"] = {}
            for side in ("A", "B"):
                ln = j[side]
                if ln == "ground":
                    a["a0"][side] = 0.0
                    continue
                spec = self.doc["links"][ln]
                if "line" in spec:
                    X, Y = spec["line"]
                    a["a0"][side] = angle_of(self.points[Y] - self.points[X])
                else:
                    other = [p for p in self.link_points[ln] if p != j["at"]][0]
                    a["a0"][side] = angle_of(self.points[other] - P)
        elif t == "orientation":
            a["L"] = a["link"]
        elif t == "distance":
            X, Y = a["points"]
            if "links" in a:
                a["A"], a["B"] = a["links"]
            else:
                a["A"] = self.first_link_listing(X)
                a["B"] = self.first_link_listing(Y)
            a["X"], a["Y"] = X, Y
        elif t == "slide":
            j = self.joint_by_name[a["joint"]]
            a["J"] = j
        elif t == "force":
            a["L"] = a["link"]
        elif t == "torque":
            a["L"] = a["link"]
        return a

    def first_link_listing(self, p):
        for n in self.link_names:
            if p in self.link_points[n]:
                return n
        raise KeyError(p)

    def first_moving_link_listing(self, p):
        for n in self.link_names[1:]:
            if p in self.link_points[n]:
                return n
        return None

    # ---------------------------------------------------------------- kinematic helpers
    def body(self, name):
        return self.link_index[name]

    def local(self, link, point):
        return self.points[point] - self.origin[link]

    def local_xy(self, link, xy):
        return xy - self.origin[link]

    @property
    def n(self):
        return 3 * self.nb


class State:
    """q, qd, qdd over all bodies including ground (index 0)."""

    def __init__(self, model, q, qd=None, qdd=None):
        nb = model.nb + 1
        self.q = np.zeros(3 * nb)
        self.q[3:] = q
        self.qd = np.zeros(3 * nb)
        self.qdd = np.zeros(3 * nb)
        if qd is not None:
            self.qd[3:] = qd
        if qdd is not None:
            self.qdd[3:] = qdd

    def r0(self, b):
        return self.q[3 * b:3 * b + 2]

    def phi(self, b):
        return self.q[3 * b + 2]

    def om(self, b):
        return self.qd[3 * b + 2]


class Row:
    __slots__ = ("phi", "jac", "quad")


def _point_jac(N, b, Rs):
    """2 x N block: d r_P / d q for a point with rotated local vector Rs on body b."""
    J = np.zeros((2, N))
    J[0, 3 * b] = 1.0
    J[1, 3 * b + 1] = 1.0
    J[0, 3 * b + 2] = -Rs[1]
    J[1, 3 * b + 2] = Rs[0]
    return J


class Mech:
    """Evaluates constraint rows, Jacobians and velocity-product terms."""

    def __init__(self, model):
        self.m = model
        self.N = 3 * (model.nb + 1)

    # point on a body: position, velocity, quadratic acceleration term, jacobian
    def point(self, st, link, s_local):
        b = self.m.body(link)
        R = rot(st.phi(b))
        Rs = R @ s_local
        r = st.r0(b) + Rs
        w = st.om(b)
        v = st.qd[3 * b:3 * b + 2] + w * (PERP @ Rs)
        aq = -w * w * Rs
        return r, v, aq, _point_jac(self.N, b, Rs)

    def point_acc(self, st, link, s_local):
        b = self.m.body(link)
        R = rot(st.phi(b))
        Rs = R @ s_local
        w = st.om(b)
        al = st.qdd[3 * b + 2]
        return st.qdd[3 * b:3 * b + 2] + al * (PERP @ Rs) - w * w * Rs

    def _line_row(self, st, A, B, P, n0):
        """n_A . (r_P^B - r_P0^A): value, jacobian row, quadratic term."""
        m = self.m
        bA = m.body(A)
        rB, vB, aqB, JB = self.point(st, B, m.local(B, P))
        rA, vA, aqA, JA = self.point(st, A, m.local(A, P))
        n = rot(st.phi(bA)) @ n0
        wA = st.om(bA)
        nd = wA * (PERP @ n)
        d = rB - rA
        dd = vB - vA
        val = float(n @ d)
        jac = n @ JB - n @ JA
        jac[3 * bA + 2] += float((PERP @ n) @ d)
        quad = float(-wA * wA * (n @ d) + 2 * (nd @ dd) + n @ (aqB - aqA))
        return val, jac, quad

    def joint_rows(self, st, j):
        """List of (value, jac, quad) for joint j."""
        m = self.m
        t = j["type"]
        A, B, P = j["A"], j["B"], j["at"]
        if t == "revolute":
            rA, vA, aqA, JA = self.point(st, A, m.local(A, P))
            rB, vB, aqB, JB = self.point(st, B, m.local(B, P))
            d = rA - rB
            Jd = JA - JB
            q = aqA - aqB
            return [(float(d[0]), Jd[0], float(q[0])), (float(d[1]), Jd[1], float(q[1]))]
        if t == "prismatic":
            bA, bB = m.body(A), m.body(B)
            jac = np.zeros(self.N)
            jac[3 * bB + 2] += 1.0
            jac[3 * bA + 2] -= 1.0
            rowrot = (float(st.phi(bB) - st.phi(bA)), jac, 0.0)
            return [rowrot, self._line_row(st, A, B, P, j["n0"])]
        if t == "slot":
            return [self._line_row(st, A, B, P, j["n0"])]
        raise ValueError(t)

    def coordinate(self, st, a):
        """(c, grad c, quad) of a coordinate actuator; for force/torque: (None, g, None)."""
        m = self.m
        t = a["type"]
        if t == "angle":
            bA, bB = m.body(a["A"]), m.body(a["B"])
            jac = np.zeros(self.N)
            jac[3 * bB + 2] += 1.0
            jac[3 * bA + 2] -= 1.0
            c = st.phi(bB) + a["a0"]["B"] - st.phi(bA) - a["a0"]["A"]
            return float(c), jac, 0.0
        if t == "orientation":
            b = m.body(a["L"])
            jac = np.zeros(self.N)
            jac[3 * b + 2] = 1.0
            return float(st.phi(b) + m.line0[a["L"]]), jac, 0.0
        if t == "torque":
            b = m.body(a["L"])
            jac = np.zeros(self.N)
            jac[3 * b + 2] = 1.0
            return None, jac, None
        if t == "distance":
            rX, vX, aqX, JX = self.point(st, a["A"], m.local(a["A"], a["X"]))
            rY, vY, aqY, JY = self.point(st, a["B"], m.local(a["B"], a["Y"]))
            d = rY - rX
            L = float(np.linalg.norm(d))
            u = d / L
            dd = vY - vX
            jac = u @ (JY - JX)
            quad = float(u @ (aqY - aqX) + (dd @ dd - (u @ dd) ** 2) / L)
            return L, jac, quad
        if t == "slide":
            j = a["J"]
            return self._line_row(st, j["A"], j["B"], j["at"], j["u0"])
        if t == "force":
            L = a["L"]
            b = m.body(L)
            rP, vP, aqP, JP = self.point(st, L, m.local(L, a["at"]))
            e = self.force_direction(st, a)
            return None, e @ JP, None
        raise ValueError(t)

    def force_direction(self, st, a):
        m = self.m
        b = m.body(a["L"])
        if "direction" in a:
            return axis_vector(a["direction"])
        key = "along" if "along" in a else "normal_to"
        X, Y = a[key]
        e = rot(st.phi(b)) @ (m.points[Y] - m.points[X])
        e = e / np.linalg.norm(e)
        if key == "normal_to":
            e = PERP @ e
        return e

    # --------------------------------------------------------------- assembled system
    def system(self, st, drivers, xs=None):
        """Rows of every joint then every driver: Phi, Jacobian (moving columns), quad."""
        vals, jacs, quads = [], [], []
        for j in self.m.joints:
            for v, jr, qd in self.joint_rows(st, j):
                vals.append(v)
                jacs.append(jr)
                quads.append(qd)
        for k, d in enumerate(drivers):
            c, g, qd = self.coordinate(st, d["act"])
            if xs is None:
                vals.append(c)
            elif d["act"]["type"] in ("angle", "orientation"):
                # an angle equation holds up to whole turns (as dyad's: angle residuals are
                # wrapped), so that Newton from a state a turn away does not wander off
                vals.append(math.remainder(c - xs[k], 2 * math.pi))
            else:
                vals.append(c - xs[k])
            jacs.append(g)
            quads.append(qd)
        return np.array(vals), np.array(jacs)[:, 3:], np.array(quads)

    def joint_jacobian(self, st):
        jacs = []
        for j in self.m.joints:
            for _, jr, _ in self.joint_rows(st, j):
                jacs.append(jr)
        return np.array(jacs)


class Singular(Exception):
    pass


def newton(mech, q, drivers, xs, tol=1e-13, maxit=40):
    L = mech.m.L
    for it in range(maxit):
        st = State(mech.m, q)
        phi, J, _ = mech.system(st, drivers, xs)
        if np.max(np.abs(phi)) <= tol * L and it > 0:
            return q
        try:
            dq = np.linalg.solve(J, -phi)
        except np.linalg.LinAlgError:
            raise Singular("singular jacobian")
        q = q + dq
        if np.max(np.abs(dq[0::3])) < 1e-15 * L and np.max(np.abs(phi)) < 1e-11 * L:
            return q
    st = State(mech.m, q)
    phi, _, _ = mech.system(st, drivers, xs)
    if np.max(np.abs(phi)) <= 1e-10 * L:
        return q
    raise Singular("newton did not converge")


def scaled_rcond(mech, J):
    """Reciprocal condition of the Jacobian with angle columns scaled by L."""
    Js = J.copy()
    Js[:, 2::3] /= mech.m.L
    s = np.linalg.svd(Js, compute_uv=False)
    return s[-1] / s[0]


def velocity(mech, q, drivers, rates):
    st = State(mech.m, q)
    _, J, _ = mech.system(st, drivers)
    rhs = np.zeros(J.shape[0])
    rhs[-len(drivers):] = rates
    return np.linalg.solve(J, rhs)


def acceleration(mech, q, qd, drivers, accs):
    st = State(mech.m, q, qd)
    _, J, quad = mech.system(st, drivers)
    rhs = -quad
    rhs[-len(drivers):] += accs
    return np.linalg.solve(J, rhs)


def _scaled_norm(mech, dq):
    d = dq.copy()
    d[2::3] *= mech.m.L
    return float(np.max(np.abs(d))) if d.size else 0.0


def continue_to(mech, q, drivers, x_from, x_to, max_dangle=math.radians(2.0), max_dlen=0.02):
    """Continuation of the driver coordinates from x_from to x_to (straight path).

    Predictor dq/dx * dx, Newton corrector.  A sub-step is halved when the corrector fails,
    moves the state by more than half the predicted step (a branch jump), or the sign of
    det(Phi_q) changes (a fold or a singular point crossed); after 12 halvings the path is
    declared blocked (Singular)."""
    x_from = np.array(x_from, float)
    x_to = np.array(x_to, float)
    L = mech.m.L
    nsub = 1
    for k, d in enumerate(drivers):
        lim = max_dangle if d["act"]["type"] in ("angle", "orientation") else max_dlen * L
        nsub = max(nsub, int(math.ceil(abs(x_to[k] - x_from[k]) / lim)))
    if np.allclose(x_from, x_to, rtol=0, atol=0):
        return newton(mech, q, drivers, x_to)
    t, dt = 0.0, 1.0 / nsub

    def det_sign(qq):
        st = State(mech.m, qq)
        _, J, _ = mech.system(st, drivers)
        return np.sign(np.linalg.det(J))

    sign = det_sign(q)
    halvings = 0
    budget = 4000
    while t < 1.0 - 1e-15:
        budget -= 1
        if budget < 0:
            raise Singular(f"continuation too slow near {x_from + (x_to - x_from) * t}")
        h = min(dt, 1.0 - t)
        xa = x_from + (x_to - x_from) * t
        xb = x_from + (x_to - x_from) * (t + h)
        try:
            qd = velocity(mech, q, drivers, xb - xa)
            # every body moves by at most 0.05 rad / 0.02 L per sub-step (not only the driver):
            # near a dead centre a driven slide makes the crank turn arbitrarily fast
            rot_pred = float(np.max(np.abs(qd[2::3]))) if qd.size else 0.0
            tr_pred = max(float(np.max(np.abs(qd[0::3]))), float(np.max(np.abs(qd[1::3])))) if qd.size else 0.0
            if rot_pred > 0.05 or tr_pred > 0.02 * L:
                raise Singular("sub-step too large")
            qn = newton(mech, q + qd, drivers, xb)
            ok = (_scaled_norm(mech, qn - q - qd) <= 0.5 * _scaled_norm(mech, qd) + 1e-9 * L
                  and det_sign(qn) == sign)
        except (Singular, np.linalg.LinAlgError):
            ok = False
        if ok:
            q, t = qn, t + h
            if halvings:
                halvings = max(0, halvings - 1)
                dt = min(dt * 2, 1.0 / nsub)
        else:
            dt *= 0.5
            halvings += 1
            if halvings > 24:
                raise Singular(f"continuation blocked at {xa} (fold, singular point or no assembly)")
    return q


# ----------------------------------------------------------------------------- forces
def generalized_applied(mech, st, kinetostatic, include_damping=True):
    """Q: gravity, loads and (kinetostatic) d'Alembert inertia, over all bodies (with ground)."""
    m = mech.m
    Q = np.zeros(mech.N)
    for name in m.link_names[1:]:
        mp = m.mass[name]
        if mp is None:
            continue
        mass, c_loc, Ic = mp
        b = m.body(name)
        rc, vc, aq, Jc = mech.point(st, name, c_loc)
        Q += (mass * m.gravity) @ Jc
        if kinetostatic:
            ac = mech.point_acc(st, name, c_loc)
            Q += (-mass * ac) @ Jc
            Q[3 * b + 2] += -Ic * st.qdd[3 * b + 2]
    for ld in m.loads:
        t = ld["type"]
        if t == "force":
            L = ld["link"]
            b = m.body(L)
            F = np.array([value(ld["value"][0], "force"), value(ld["value"][1], "force")])
            if ld.get("frame", "ground") == "link":
                F = rot(st.phi(b)) @ F
            _, _, _, JP = mech.point(st, L, m.local(L, ld["at"]))
            Q += F @ JP
        elif t == "torque":
            b = m.body(ld["link"])
            Q[3 * b + 2] += value(ld["value"], "torque")
        elif t == "spring":
            A, B = ld["links"]
            X, Y = ld["points"]
            rX, vX, _, JX = mech.point(st, A, m.local(A, X))
            rY, vY, _, JY = mech.point(st, B, m.local(B, Y))
            d = rY - rX
            Ln = float(np.linalg.norm(d))
            u = d / Ln
            k = value(ld["stiffness"], "stiffness")
            L0 = value(ld["rest_length"], "length")
            c = value(ld.get("damping", 0.0), "damping")
            T = k * (Ln - L0) + (c * float(u @ (vY - vX)) if include_damping else 0.0)
            Q += (-T * u) @ JY + (T * u) @ JX
        else:
            raise ValueError(t)
    return Q


def solve_forces(mech, st, act, kinetostatic, include_damping=True):
    """Multipliers and effort of actuator act.  Returns (effort, reactions dict)."""
    m = mech.m
    Jfull = mech.joint_jacobian(st)  # rows x N (with ground columns)
    _, g, _ = mech.coordinate(st, act)
    Q = generalized_applied(mech, st, kinetostatic, include_damping)
    A = np.hstack([Jfull[:, 3:].T, -g[3:].reshape(-1, 1)])
    sol = np.linalg.solve(A, Q[3:])
    lam, E = sol[:-1], sol[-1]
    return E, reactions_from(mech, st, Jfull, lam)


def reactions_from(mech, st, Jfull, lam):
    m = mech.m
    out = {}
    r = 0
    for j in m.joints:
        k = {"revolute": 2, "prismatic": 2, "slot": 1}[j["type"]]
        lj = lam[r:r + k]
        Jj = Jfull[r:r + k]
        r += k
        b = m.body(j["B"])
        w = -(Jj[:, 3 * b:3 * b + 3].T @ lj)  # generalized force on B (about B's origin)
        F = w[:2]
        rP = st.r0(b) + rot(st.phi(b)) @ m.local(j["B"], j["at"])
        Mo = w[2]
        MP = Mo - cross(rP - st.r0(b), F)
        res = {"fx": float(F[0]), "fy": float(F[1])}
        if j["type"] in ("prismatic", "slot"):
            bA = m.body(j["A"])
            n = rot(st.phi(bA)) @ j["n0"]
            res["fn"] = float(F @ n)
        if j["type"] == "prismatic":
            res["m"] = float(MP)
        out[j["name"]] = res
    return out


# ----------------------------------------------------------------------------- sweep
def drawn_q(model):
    q = np.zeros(model.n)
    for name in model.link_names[1:]:
        b = model.body(name)
        q[3 * b - 3:3 * b - 1] = model.origin[name]
    return q


def drawn_coordinates(mech, drivers):
    st = State(mech.m, drawn_q(mech.m))
    return [mech.coordinate(st, d["act"])[0] for d in drivers]


def start_coordinates(drivers, c0):
    """Each driver's `from`, angles moved by whole turns to the nearest of the drawn value c0."""
    starts = []
    for k, d in enumerate(drivers):
        f = d["from"]
        if d["act"]["type"] in ("angle", "orientation"):
            f = f - 2 * math.pi * round((f - c0[k]) / (2 * math.pi))
        starts.append(f)
    return starts


def sweep(model, force_analysis=True):
    """Returns a list of per-step dicts in dyad's JSON layout (1 DOF and n DOF drivers)."""
    mech = Mech(model)
    drivers = model.drivers
    c0 = drawn_coordinates(mech, drivers)
    starts = start_coordinates(drivers, c0)
    q = drawn_q(model)
    q = continue_to(mech, q, drivers, c0, starts)
    # reported coordinate offset (whole turns)
    shift = [d["from"] - s for d, s in zip(drivers, starts)]
    out = []
    S = model.steps
    xprev = np.array(starts)
    for k in range(S):
        x = np.array([d["from"] + (d["to"] - d["from"]) * (k / (S - 1) if S > 1 else 0.0) for d in drivers])
        xs = x - np.array(shift)
        q = continue_to(mech, q, drivers, xprev, xs)
        xprev = xs
        out.append(evaluate(model, mech, q, drivers, x, force_analysis))
    return out


def evaluate(model, mech, q, drivers, x, force_analysis=True):
    rates = np.array([d["speed"] for d in drivers])
    accs = np.array([d["acceleration"] for d in drivers])
    qd = velocity(mech, q, drivers, rates)
    qdd = acceleration(mech, q, qd, drivers, accs)
    st = State(model, q, qd, qdd)
    _, J, _ = mech.system(st, drivers)
    step = {"coordinates": [float(v) for v in x], "rcond": float(scaled_rcond(mech, J)), "links": {}, "points": {}}
    for name in model.link_names[1:]:
        b = model.body(name)
        step["links"][name] = {
            "x": st.q[3 * b], "y": st.q[3 * b + 1], "theta": st.q[3 * b + 2] + model.line0[name],
            "vx": st.qd[3 * b], "vy": st.qd[3 * b + 1], "omega": st.qd[3 * b + 2],
            "ax": st.qdd[3 * b], "ay": st.qdd[3 * b + 1], "alpha": st.qdd[3 * b + 2]}
    for p in model.points:
        ln = model.first_moving_link_listing(p)
        if ln is None:
            step["points"][p] = {"p": list(model.points[p]), "v": [0.0, 0.0], "a": [0.0, 0.0]}
            continue
        s = model.local(ln, p)
        r, v, _, _ = mech.point(st, ln, s)
        a = mech.point_acc(st, ln, s)
        step["points"][p] = {"p": list(r), "v": list(v), "a": list(a)}
    # rate ratios per unit rate of the (single) motion driver
    step["actuators"] = {}
    if len(drivers) > 1:
        step["sets"] = evaluate_sets(model, mech, q, st, drivers, force_analysis)
    if len(drivers) == 1:
        qd_unit = velocity(mech, q, drivers, np.array([1.0]))
        st_unit = State(model, q, qd_unit)
        for a in model.actuators:
            _, g, _ = mech.coordinate(st_unit, a)
            rr = float(g[3:] @ qd_unit)
            entry = {"rate_ratio": rr}
            if force_analysis and model.analysis != "kinematic":
                E, reac = solve_forces(mech, st, a, model.analysis == "kinetostatic")
                entry["effort"] = float(E)
                entry["reactions"] = reac
            step["actuators"][a["name"]] = entry
    return step


def coordinate_unit(model, a):
    return model.L if a["type"] in ("distance", "slide", "force") else 1.0


def rate_matrix(model, mech, q, drivers, acts):
    """R[i][k] = d x_{acts[i]} / d x_{drivers[k]} (velocity solves at unit driver rates)."""
    n = len(drivers)
    R = np.zeros((len(acts), n))
    for k in range(n):
        rates = np.zeros(n)
        rates[k] = 1.0
        qd = velocity(mech, q, drivers, rates)
        st = State(model, q, qd)
        for i, a in enumerate(acts):
            _, g, _ = mech.coordinate(st, a)
            R[i, k] = float(g[3:] @ qd)
    return R


def rate_conditioning(model, drivers, acts, R):
    s1 = np.array([coordinate_unit(model, d["act"]) for d in drivers])
    s2 = np.array([coordinate_unit(model, a) for a in acts])
    Rh = np.diag(1 / s2) @ R @ np.diag(s1)
    sv = np.linalg.svd(Rh, compute_uv=False)
    return float(sv[-1] / max(1.0, sv[0]))


def actuator_sets(model, mech, q, drivers):
    """The motion's set and every set with one driver replaced by another actuator that
    still drives the mechanism (rate matrix regular at the drawn configuration)."""
    motion = [d["act"] for d in drivers]
    sets = [motion]
    for i in range(len(motion)):
        for a in model.actuators:
            if any(a is m_ for m_ in motion):
                continue
            cand = list(motion)
            cand[i] = a
            R = rate_matrix(model, mech, q, drivers, cand)
            if rate_conditioning(model, drivers, cand, R) > 1e-6:
                sets.append(cand)
    return sets


def solve_set_forces(mech, st, acts, kinetostatic):
    Jfull = mech.joint_jacobian(st)
    G = np.array([mech.coordinate(st, a)[1][3:] for a in acts])
    Q = generalized_applied(mech, st, kinetostatic)
    A = np.hstack([Jfull[:, 3:].T, -G.T])
    sol = np.linalg.solve(A, Q[3:])
    n = len(acts)
    return sol[-n:], reactions_from(mech, st, Jfull, sol[:-n])


def evaluate_sets(model, mech, q, st, drivers, force_analysis):
    out = {}
    sets = model.sets if getattr(model, "sets", None) is not None else actuator_sets(model, mech, drivers_q0(model), drivers)
    model.sets = sets
    for acts in sets:
        name = "+".join(a["name"] for a in acts)
        R = rate_matrix(model, mech, q, drivers, acts)
        e = {"rates": R.tolist(), "rate_conditioning": rate_conditioning(model, drivers, acts, R)}
        if force_analysis and model.analysis != "kinematic":
            E, reac = solve_set_forces(mech, st, acts, model.analysis == "kinetostatic")
            e["effort"] = [float(v) for v in E]
            e["reactions"] = reac
        out[name] = e
    return out


def drivers_q0(model):
    return drawn_q(model)


def load(path):
    import yaml
    with open(path) as f:
        return Model(yaml.safe_load(f))


# ----------------------------------------------------------------------------- long paths
# A sweep that survives steps without an assembly on the drawn branch.
def det_sign_of(mech, q, drivers):
    st = State(mech.m, q)
    _, J, _ = mech.system(st, drivers)
    return float(np.sign(np.linalg.det(J)))


def block_structure(mech, drivers, rng=None):
    """The fine block-triangular structure of Phi_q (with the driver rows): a perfect matching
    of rows to columns (augmenting paths) on the sparsity pattern (the union over random
    states), then the strongly connected components of the column graph (Tarjan).  Found
    from the equations alone, not from dyad's decomposition; for a chain of groups each block
    is a group (or part of one).  Returns a list of (rows, cols)."""
    rng = rng or np.random.default_rng(99)
    m = mech.m
    pattern = None
    for k in range(3):
        q = drawn_q(m)
        if k:
            q = q + rng.uniform(-0.3, 0.3, q.size)
        _, J, _ = mech.system(State(m, q), drivers)
        nz = np.abs(J) > 1e-12
        pattern = nz if pattern is None else (pattern | nz)
    n = pattern.shape[0]
    col_of_row = [-1] * n
    row_of_col = [-1] * n

    def augment(r, seen):
        for c in np.nonzero(pattern[r])[0]:
            if seen[c]:
                continue
            seen[c] = True
            if row_of_col[c] < 0 or augment(row_of_col[c], seen):
                row_of_col[c] = r
                col_of_row[r] = c
                return True
        return False

    for r in range(n):
        if not augment(r, [False] * n):
            raise Singular("structurally singular system")
    # column c -> column c' when the row matched to c uses c'
    succ = [[int(c2) for c2 in np.nonzero(pattern[row_of_col[c]])[0] if c2 != c] for c in range(n)]
    index, low, onstack, stack, comps = {}, {}, set(), [], []
    counter = [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        onstack.add(v)
        for w in succ[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in onstack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                onstack.discard(w)
                comp.append(w)
                if w == v:
                    break
            comps.append(sorted(comp))

    for v in range(n):
        if v not in index:
            strong(v)
    return [([row_of_col[c] for c in cols], cols) for cols in comps]


def branch_signature(mech, q, drivers, blocks):
    """Sign of det of every diagonal block: the branch of every group at once."""
    _, J, _ = mech.system(State(mech.m, q), drivers)
    return tuple(float(np.sign(np.linalg.det(J[np.ix_(r, c)]))) for r, c in blocks)


def q_from_engine(model, step):
    """Body coordinates from a dyad JSON step (links x, y, theta), or None."""
    if not step or step.get("status") != "ok":
        return None
    q = np.zeros(model.n)
    try:
        for name in model.link_names[1:]:
            b = model.body(name)
            v = step["links"][name]
            q[3 * b - 3:3 * b] = [v["x"], v["y"], v["theta"] - model.line0[name]]
    except (KeyError, TypeError):
        return None
    return q


def signature(mech, q, drivers, blocks):
    return branch_signature(mech, q, drivers, blocks) if blocks is not None else det_sign_of(mech, q, drivers)


def reenter(mech, candidates, drivers, xs, sign, tries=6, rng=None, blocks=None):
    """An assembly at xs with the given branch signature (branch_signature over blocks;
    without blocks the sign of det(Phi_q)):
    Newton from each candidate, then from random starts.  Returns (q, source) or (None, None)."""
    m = mech.m
    # a block turning more than two bodies (a triad, a generic group) may have several
    # assemblies of one block sign: past a lock-up its drawn assembly is not defined (README),
    # so only the engine's own state is checked there; random starts and the last good state
    # could land on another assembly
    multi = blocks is not None and max(sum(1 for i in c if i % 3 == 2) for _, c in blocks) > 2
    for src, q0 in candidates:
        if q0 is None or (multi and src != "engine state"):
            continue
        try:
            q = newton(mech, q0.copy(), drivers, xs)
        except (Singular, np.linalg.LinAlgError):
            continue
        if signature(mech, q, drivers, blocks) == sign:
            return q, src
    if multi:
        return None, None
    rng = rng or np.random.default_rng(12345)
    base = drawn_q(m)
    for _ in range(tries):
        q0 = base.copy()
        q0[0::3] += rng.uniform(-0.3, 0.3, m.nb) * m.L
        q0[1::3] += rng.uniform(-0.3, 0.3, m.nb) * m.L
        q0[2::3] = rng.uniform(-math.pi, math.pi, m.nb)
        try:
            q = newton(mech, q0, drivers, xs, maxit=60)
        except (Singular, np.linalg.LinAlgError, FloatingPointError):
            continue
        if np.all(np.isfinite(q)) and signature(mech, q, drivers, blocks) == sign:
            return q, "random start"
    return None, None


def sweep_tracked(model, engine_steps=None, force_analysis=True, random_tries=6):
    """Like sweep(), but a step the continuation cannot reach is not an error: it is
    re-entered by Newton with the drawn branch's signature (the sign of det of every diagonal
    block of Phi_q's block-triangular form, block_structure), from the engine's own state (a check of
    it), from the last good state, then from random starts; a step with none is
    {"blocked": True}.  Each step dict gets "how": "continued", "re-entered (...)" or
    "blocked".  Without blocked steps the result equals sweep()'s."""
    mech = Mech(model)
    drivers = model.drivers
    c0 = drawn_coordinates(mech, drivers)
    blocks = block_structure(mech, drivers)
    sign = branch_signature(mech, drawn_q(model), drivers, blocks)
    starts = start_coordinates(drivers, c0)
    shift = [d["from"] - s for d, s in zip(drivers, starts)]
    q = drawn_q(model)
    gap = False
    try:
        q = continue_to(mech, q, drivers, c0, starts)
    except Singular:
        gap = True
    out = []
    S = model.steps
    xprev = np.array(starts)
    rng = np.random.default_rng(7)
    after_gap = False
    for k in range(S):
        x = np.array([d["from"] + (d["to"] - d["from"]) * (k / (S - 1) if S > 1 else 0.0) for d in drivers])
        xs = x - np.array(shift)
        how = "continued"
        if not gap:
            try:
                q = continue_to(mech, q, drivers, xprev, xs)
            except Singular:
                gap = True
        if gap:
            eng = None
            if engine_steps is not None and k < len(engine_steps):
                eng = q_from_engine(model, engine_steps[k])
            qn, src = reenter(mech, [("engine state", eng), ("last good state", q)], drivers, xs, sign,
                              random_tries, rng, blocks)
            if qn is None:
                out.append({"blocked": True, "how": "blocked", "coordinates": [float(v) for v in x]})
                continue
            # angles unwrapped to the nearest turn of the last good state (a random start, or a
            # whole-turn jump of the engine's state, would otherwise show as 2 pi)
            qn[2::3] += 2 * math.pi * np.round((q[2::3] - qn[2::3]) / (2 * math.pi))
            q, gap, how = qn, False, f"re-entered ({src})"
            after_gap = True
        xprev = xs
        s = evaluate(model, mech, q, drivers, x, force_analysis)
        s["how"] = how
        s["after_gap"] = after_gap  # whole turns of the angles are not defined across a gap
        out.append(s)
    return out
