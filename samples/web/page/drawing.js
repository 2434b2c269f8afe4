// The mechanism at one step as SVG: links coloured by their Assur group (of the chosen
// actuator's plan) with the group's kind and solving order, joints marked conditioning or
// not conditioned by this actuator (or, comparing two actuators, invariant for the pair),
// the actuators' symbols, every joint's reaction as an arrow to scale (the force of the
// joint's first link on its second, in its real direction) and the trace of one point.
"use strict";

const DyadDrawing = (() => {
  const NS = "http://www.w3.org/2000/svg";
  const GROUP_COLOURS = ["#1565c0", "#ef6c00", "#2e7d32", "#6a1b9a", "#00838f", "#ad1457", "#5d4037", "#9e9d24"];
  const CHOSEN = "#c2185b", OTHER = "#9e9e9e", REACTION = "#e65100";

  function element(parent, name, attributes = {}, text = undefined) {
    const e = document.createElementNS(NS, name);
    for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    parent.appendChild(e);
    return e;
  }

  /// Screen transform fitted to every position the points take over the sweep.
  function frame(view, width, height) {
    const { bounds } = view;
    const pad = 48;
    const k = Math.min((width - 2 * pad) / Math.max(bounds.w, 1e-9), (height - 2 * pad) / Math.max(bounds.h, 1e-9));
    const ox = pad + ((width - 2 * pad) - k * bounds.w) / 2, oy = pad + ((height - 2 * pad) - k * bounds.h) / 2;
    return { k, x: (x) => ox + (x - bounds.x0) * k, y: (y) => oy + (bounds.y1 - y) * k };
  }

  function rotate([x, y], angle) {
    const c = Math.cos(angle), s = Math.sin(angle);
    return [c * x - s * y, s * x + c * y];
  }

  function arrow(g, x0, y0, x1, y1, colour, width = 2.5) {
    const dx = x1 - x0, dy = y1 - y0, len = Math.hypot(dx, dy);
    if (len < 1) return;
    const ux = dx / len, uy = dy / len, head = Math.min(10, len * 0.5);
    element(g, "line", { x1: x0, y1: y0, x2: x1 - ux * head * 0.6, y2: y1 - uy * head * 0.6, stroke: colour, "stroke-width": width });
    const px = -uy, py = ux;
    element(g, "polygon", {
      points: `${x1},${y1} ${x1 - ux * head + px * head * 0.45},${y1 - uy * head + py * head * 0.45} ${x1 - ux * head - px * head * 0.45},${y1 - uy * head - py * head * 0.45}`,
      fill: colour,
    });
  }

  function turningArrow(g, cx, cy, r, colour, label) {
    // A three-quarter arc, counter-clockwise on screen (y down), with its head.
    const a0 = -0.3, a1 = 4.3;
    const p = (a) => [cx + r * Math.cos(a), cy - r * Math.sin(a)];
    const [x0, y0] = p(a0), [x1, y1] = p(a1);
    element(g, "path", { d: `M ${x0} ${y0} A ${r} ${r} 0 1 0 ${x1} ${y1}`, fill: "none", stroke: colour, "stroke-width": 2.5 });
    const t = [-Math.sin(a1), -Math.cos(a1)];
    arrow(g, x1 - t[0] * 6, y1 - t[1] * 6, x1 + t[0] * 2, y1 + t[1] * 2, colour, 2.5);
    if (label) element(g, "text", { x: cx + r + 4, y: cy - r - 2, fill: colour, "font-size": 12, "font-weight": 600 }, label);
  }

  function hatch(g, x, y, colour = "#555") {
    element(g, "line", { x1: x - 12, y1: y + 9, x2: x + 12, y2: y + 9, stroke: colour, "stroke-width": 2 });
    for (let i = -12; i < 12; i += 6) element(g, "line", { x1: x + i, y1: y + 15, x2: x + i + 6, y2: y + 9, stroke: colour, "stroke-width": 1 });
  }

  /// Draws `view` into the <svg>. view: {structure, data (arrays), step, set, compare,
  /// plan, conditioning (Set of joints), pairConditioning (Set or null), trace, bounds, forceScale,
  /// current: null or {ok, pointValues, linkValues, reactions} of one configuration}.
  function draw(svg, view) {
    const { width, height } = view.size;
    svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
    svg.replaceChildren();
    const s = view.structure, d = view.data, k = view.step;
    const f = frame(view, width, height);
    const P = s.points.length, L = s.links.length, J = s.joints.length;
    // The configuration drawn: the program's evaluation at the slider's coordinate
    // (view.current: one step's arrays) or the sweep's step k.
    const cur = view.current;
    const ok = cur ? cur.ok : d.kinematicStatus[k] === 0;
    const points = cur ? cur.pointValues : d.pointValues, links = cur ? cur.linkValues : d.linkValues;
    const at = cur ? 0 : k;
    const pointAt = (p) => {
      const base = (at * P + p) * 6;
      return ok ? [points[base], points[base + 1]] : s.points[p].position;
    };
    const phiOf = (l) => (l === 0 || !ok ? 0 : links[(at * L + l) * 9 + 2] - s.links[l].theta0);
    const screen = (p) => [f.x(p[0]), f.y(p[1])];

    // Group of each link in the chosen plan.
    const groupOfLink = new Array(L).fill(-1);
    view.plan.groups.forEach((g, i) => g.links.forEach((l) => { groupOfLink[l] = i; }));
    const colourOf = (l) => (groupOfLink[l] < 0 ? "#555" : GROUP_COLOURS[groupOfLink[l] % GROUP_COLOURS.length]);

    const back = element(svg, "g"), linksLayer = element(svg, "g"), top = element(svg, "g");
    if (!ok) element(svg, "text", { x: 12, y: 22, fill: "#b71c1c", "font-size": 14, "font-weight": 600 },
      cur ? "cannot be assembled at this coordinate: the drawn configuration is shown"
          : "this step cannot be solved: the drawn configuration is shown");

    // Trace of the chosen point over the sweep (broken where a step failed).
    if (view.trace >= 0) {
      let path = "", pen = false;
      for (let i = 0; i < d.steps; i++) {
        if (d.kinematicStatus[i] !== 0) { pen = false; continue; }
        const b = (i * P + view.trace) * 6;
        path += `${pen ? "L" : "M"} ${f.x(d.pointValues[b])} ${f.y(d.pointValues[b + 1])} `;
        pen = true;
      }
      element(back, "path", { d: path, fill: "none", stroke: "#7e57c2", "stroke-width": 1.5, "stroke-dasharray": "5 3" });
      const [tx, ty] = screen(pointAt(view.trace));
      element(back, "circle", { cx: tx, cy: ty, r: 4, fill: "#7e57c2" });
    }

    // Ground points that carry a joint or an actuator's end: hatched.
    s.joints.forEach((j) => { if (j.links[0] === 0 || j.links[1] === 0) { const [x, y] = screen(pointAt(j.at)); hatch(back, x, y); } });
    s.actuators.forEach((a) => {
      if (a.type === "distance") a.links.forEach((l, i) => { if (l === 0) { const [x, y] = screen(pointAt(a.points[i])); hatch(back, x, y); } });
    });

    // Links: bars (2 points), plates (3+ points), point masses; massless links dashed.
    for (let l = 1; l < L; l++) {
      const link = s.links[l], colour = colourOf(l);
      const pts = link.points.map((p) => screen(pointAt(p)));
      const dash = link.massive ? {} : { "stroke-dasharray": "7 4" };
      if (pts.length >= 3)
        element(linksLayer, "polygon", { points: pts.map((p) => p.join(",")).join(" "), fill: colour, "fill-opacity": 0.18, stroke: colour, "stroke-width": 5, "stroke-linejoin": "round", ...dash });
      else if (pts.length === 2)
        element(linksLayer, "line", { x1: pts[0][0], y1: pts[0][1], x2: pts[1][0], y2: pts[1][1], stroke: colour, "stroke-width": 7, "stroke-linecap": "round", ...dash });
      else if (pts.length === 1)
        element(linksLayer, "circle", { cx: pts[0][0], cy: pts[0][1], r: 9, fill: colour });
    }

    // Group labels: solving order and kind, at the centroid of the group's points.
    view.plan.groups.forEach((g, i) => {
      const pts = [];
      g.links.forEach((l) => s.links[l].points.forEach((p) => pts.push(screen(pointAt(p)))));
      if (!pts.length) return;
      const cx = pts.reduce((a, p) => a + p[0], 0) / pts.length, cy = pts.reduce((a, p) => a + p[1], 0) / pts.length;
      const colour = GROUP_COLOURS[i % GROUP_COLOURS.length];
      element(top, "circle", { cx, cy: cy - 18, r: 10, fill: colour });
      element(top, "text", { x: cx, y: cy - 14, "text-anchor": "middle", fill: "#fff", "font-size": 12, "font-weight": 700 }, String(i + 1));
      element(top, "text", { x: cx + 14, y: cy - 14, fill: colour, "font-size": 12, "font-weight": 600 }, g.name);
    });

    // Actuators: the chosen one (and the compared one) in colour, the others grey.
    s.actuators.forEach((a, i) => {
      const chosen = view.setActuators.includes(i), compared = view.compareActuators.includes(i);
      const colour = chosen ? CHOSEN : compared ? "#00897b" : OTHER;
      const label = chosen || compared ? a.name : "";
      if (a.type === "angle") {
        const [x, y] = screen(pointAt(s.joints[a.joint].at));
        turningArrow(top, x, y, 20, colour, label);
      } else if (a.type === "orientation" || a.type === "torque") {
        const pts = s.links[a.link].points.map((p) => screen(pointAt(p)));
        const [x, y] = pts.length ? pts.reduce((m, p) => [m[0] + p[0] / pts.length, m[1] + p[1] / pts.length], [0, 0]) : [0, 0];
        turningArrow(top, x, y, 16, colour, label);
      } else if (a.type === "distance") {
        const [x0, y0] = screen(pointAt(a.points[0])), [x1, y1] = screen(pointAt(a.points[1]));
        const mx = x0 + (x1 - x0) * 0.55, my = y0 + (y1 - y0) * 0.55;
        element(top, "line", { x1: x0, y1: y0, x2: mx, y2: my, stroke: colour, "stroke-width": 11, "stroke-opacity": 0.8 });
        element(top, "line", { x1: x0, y1: y0, x2: x1, y2: y1, stroke: colour, "stroke-width": 3.5 });
        // The label beside the barrel, on the side away from the rod's normal turned +90°.
        const nx = -(y1 - y0), ny = x1 - x0, nl = Math.hypot(nx, ny) || 1;
        if (label) element(top, "text", { x: x0 + (x1 - x0) * 0.3 + (nx / nl) * 16, y: y0 + (y1 - y0) * 0.3 + (ny / nl) * 16, fill: colour, "font-size": 12, "font-weight": 600, "text-anchor": nx < 0 ? "end" : "start" }, label);
      } else if (a.type === "force") {
        const [x, y] = screen(pointAt(a.at));
        let dir = a.direction;
        if (a.directionMode !== "fixed") {
          const p0 = pointAt(a.points[0]), p1 = pointAt(a.points[1]);
          const n = Math.hypot(p1[0] - p0[0], p1[1] - p0[1]);
          dir = [(p1[0] - p0[0]) / n, (p1[1] - p0[1]) / n];
          if (a.directionMode === "normal_to") dir = [-dir[1], dir[0]];
        }
        arrow(top, x - dir[0] * 50, y + dir[1] * 50, x, y, colour, 3.5);
        if (label) element(top, "text", { x: x - dir[0] * 50 + 6, y: y + dir[1] * 50 - 6, fill: colour, "font-size": 12, "font-weight": 600 }, label);
      } else if (a.type === "slide") {
        const j = s.joints[a.joint];
        const axis = rotate(j.axis, phiOf(j.links[0]));
        const [x, y] = screen(pointAt(j.at));
        arrow(top, x - axis[0] * 30, y + axis[1] * 30, x + axis[0] * 30, y - axis[1] * 30, colour, 3.5);
        if (label) element(top, "text", { x: x + 8, y: y + 20, fill: colour, "font-size": 12, "font-weight": 600 }, label);
      }
    });

    // Reaction arrows (one scale for the whole sweep: the largest reaction is 28 % of the
    // view) with a scale bar, and the joints on top.
    const reactions = cur ? cur.reactions : view.reactions;
    if (reactions && view.largestReaction > 0) {
      const magnitude = 10 ** Math.floor(Math.log10(view.largestReaction / 2));
      const bar = [1, 2, 5].map((m) => m * magnitude).filter((v) => v <= view.largestReaction / 2).pop() ?? magnitude;
      const len = bar * view.forceScale * f.k;
      arrow(top, 14, height - 16, 14 + len, height - 16, REACTION, 2.5);
      element(top, "text", { x: 20 + len, y: height - 12, "font-size": 12, fill: REACTION }, `${bar} N (reactions to scale)`);
    }
    s.joints.forEach((j, i) => {
      const [x, y] = screen(pointAt(j.at));
      if (reactions) {
        const b = (at * J + i) * 4, fx = reactions[b], fy = reactions[b + 1];
        if (Number.isFinite(fx) && Number.isFinite(fy)) {
          const len = Math.hypot(fx, fy) * view.forceScale * f.k;
          if (len > 2) arrow(top, x, y, x + (fx / Math.hypot(fx, fy)) * len, y - (fy / Math.hypot(fx, fy)) * len, REACTION, 2.5);
        }
      }
      const conditioning = view.pairConditioning ? view.pairConditioning.has(i) : view.conditioning.has(i);
      const invariant = view.pairConditioning && !conditioning;
      const fill = conditioning ? "#d32f2f" : "#fff";
      const stroke = conditioning ? "#b71c1c" : invariant ? "#2e7d32" : "#212121";
      if (j.type === "revolute") {
        element(top, "circle", { cx: x, cy: y, r: 6.5, fill, stroke, "stroke-width": 2.5 });
      } else {
        const axis = rotate(j.axis, phiOf(j.links[0]));
        const angle = (-Math.atan2(axis[1], axis[0]) * 180) / Math.PI;
        const g = element(top, "g", { transform: `translate(${x} ${y}) rotate(${angle})` });
        element(g, "line", { x1: -60, y1: 0, x2: 60, y2: 0, stroke: "#555", "stroke-width": 1.2, "stroke-dasharray": "4 3" });
        if (j.type === "prismatic") element(g, "rect", { x: -13, y: -8, width: 26, height: 16, fill, stroke, "stroke-width": 2.5 });
        else {
          element(g, "rect", { x: -22, y: -7, width: 44, height: 14, rx: 7, fill: "none", stroke, "stroke-width": 2 });
          element(g, "circle", { cx: 0, cy: 0, r: 5, fill, stroke, "stroke-width": 2 });
        }
      }
      if (invariant) element(top, "circle", { cx: x, cy: y, r: 11, fill: "none", stroke: "#2e7d32", "stroke-width": 2 });
      element(top, "text", { x: x + 13, y: y + 19, "font-size": 12, "font-weight": 600, fill: "#212121" }, j.name);
    });
  }

  return { draw, GROUP_COLOURS };
})();
