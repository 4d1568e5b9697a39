/**
 * `robot-arm-6dof` (stimuli/worlds/arm.py, `Arm6Dof`): a 6-joint arm on a table reaching for
 * goal objects, drawn in 3-D perspective on a 2-D canvas (painter's algorithm, no WebGL),
 * with shadows on the table and a small view from above for depth. The camera looks from
 * in front of the robot's right side: x (forward for the robot) is to the right on screen,
 * y (the robot's left) away from the viewer, z up.
 */
import { clamp01 } from "../../live/interpolate";
import {
  arr,
  bool,
  clear,
  COLOURS,
  isRecord,
  label,
  modeColour,
  num,
  obj,
  optNum,
  str,
  type LegendItem,
  type ModeInfo,
  type WorldRenderer,
} from "../../live/renderer";
import type { JsonObject } from "../../live/protocol";
import type { WorldBounds, WorldView } from "../../live/view";
import { add, axes, Camera, cross, lerp3, nlerp, normalise, orbitCamera, scale, sub, type Quat, type Vec3 } from "./camera";

export interface Goal6 {
  name: string | null;
  position: Vec3;
  orientation: Quat;
  shape: "box" | "cylinder" | "sphere";
  size: Vec3;
  color: string;
}

export interface Arm6Scene {
  pedestal: { height: number; radius: number };
  links: { radius: number; color: string }[];
  workspace: { min: Vec3; max: Vec3 };
  goals: Goal6[];
  modes: { name: string; axes: string[] }[];
  modeActions: string[];
  restrict: boolean;
  timeLimit: number | null;
  camera: Camera;
}

export interface Arm6Snap {
  /** Body frame origins, base first. */
  joints: Vec3[];
  hand: { position: Vec3; orientation: Quat };
  mode: number;
  modeAxes: string[];
  /** Per goal: position error (m), orientation error (rad). */
  errors: [number, number][];
  inContact: boolean;
  time: number;
}

function vec3(value: unknown): Vec3 {
  if (Array.isArray(value) && value.length >= 3 && value.slice(0, 3).every((v) => typeof v === "number")) return [value[0], value[1], value[2]];
  throw new Error("expected a 3-vector");
}

function quat(value: unknown): Quat {
  if (Array.isArray(value) && value.length >= 4 && value.slice(0, 4).every((v) => typeof v === "number")) return [value[0], value[1], value[2], value[3]];
  throw new Error("expected a quaternion");
}

const strings = (values: unknown[]) => values.filter((a): a is string => typeof a === "string");

export function parseArm6Scene(json: JsonObject): Arm6Scene {
  const ws = obj(json, "workspace");
  const pedestal = obj(json, "pedestal");
  if (!ws) throw new Error("the 6-DoF scene has no workspace");
  const min = vec3(ws.min);
  const max = vec3(ws.max);
  const target: Vec3 = [(min[0] + max[0]) / 2 + 0.05, (min[1] + max[1]) / 2, 0.28];
  return {
    pedestal: { height: num(pedestal, "height", 0.1), radius: num(pedestal, "radius", 0.05) },
    links: arr(json, "links").map((l) => ({ radius: num(l, "radius", 0.03), color: str(l, "color", "#8a96a0") })),
    workspace: { min, max },
    goals: arr(json, "goals").map((g) => {
      const shape = str(g, "shape", "cylinder");
      return {
        name: str(g, "name") || null,
        position: vec3(isRecord(g) ? g.position : null),
        orientation: quat(isRecord(g) ? g.orientation : null),
        shape: shape === "box" || shape === "sphere" ? shape : "cylinder",
        size: isRecord(g) && Array.isArray(g.size) ? vec3(g.size) : [0.08, 0.08, 0.12],
        color: str(g, "color", "green"),
      };
    }),
    modes: arr(json, "modes").map((m, i) => ({ name: str(m, "name", `Mode ${i + 1}`), axes: strings(arr(m, "axes")) })),
    modeActions: strings(arr(json, "mode_actions")),
    restrict: bool(json, "restrict_to_mode", true),
    timeLimit: optNum(json, "time_limit"),
    camera: orbitCamera(target, 2.1, 18, 24),
  };
}

export function parseArm6Snap(json: JsonObject): Arm6Snap {
  const hand = obj(json, "hand");
  if (!hand) throw new Error("the 6-DoF snapshot has no hand");
  return {
    joints: arr(json, "frames").map(vec3),
    hand: { position: vec3(hand.position), orientation: quat(hand.orientation) },
    mode: num(json, "mode", 0),
    modeAxes: strings(arr(json, "mode_axes")),
    errors: arr(json, "goal_errors").map((e) => (Array.isArray(e) && typeof e[0] === "number" && typeof e[1] === "number" ? [e[0], e[1]] : [Infinity, Infinity])),
    inContact: bool(json, "in_contact"),
    time: num(json, "time", 0),
  };
}

// --- drawing ---

interface Item {
  depth: number;
  draw: () => void;
}

const LIGHT = normalise([0.4, -0.5, 0.9]);
const SHADOW = "rgba(40, 48, 58, 0.16)";

function shade(ctx: CanvasRenderingContext2D, normal: Vec3): void {
  // Lambert shading over the face's own colour: darker the more it turns from the light.
  const k = 1 - Math.max(0, Math.min(1, 0.35 + 0.65 * Math.max(0, normal[0] * LIGHT[0] + normal[1] * LIGHT[1] + normal[2] * LIGHT[2])));
  if (k <= 0) return;
  ctx.fillStyle = `rgba(0, 0, 0, ${(0.55 * k).toFixed(3)})`;
  ctx.fill();
}

function polygon(ctx: CanvasRenderingContext2D, cam: Camera, pts: Vec3[]): void {
  ctx.beginPath();
  pts.forEach((p, i) => {
    const q = cam.project(p);
    if (i === 0) ctx.moveTo(q.x, q.y);
    else ctx.lineTo(q.x, q.y);
  });
  ctx.closePath();
}

function segment(ctx: CanvasRenderingContext2D, cam: Camera, a: Vec3, b: Vec3, radius: number, colour: string, outline: string): void {
  const pa = cam.project(a);
  const pb = cam.project(b);
  const width = 2 * radius * ((pa.scale + pb.scale) / 2);
  ctx.lineCap = "round";
  ctx.beginPath();
  ctx.moveTo(pa.x, pa.y);
  ctx.lineTo(pb.x, pb.y);
  ctx.strokeStyle = outline;
  ctx.lineWidth = width * 1.12;
  ctx.stroke();
  ctx.strokeStyle = colour;
  ctx.lineWidth = width;
  ctx.stroke();
}

function ball(ctx: CanvasRenderingContext2D, cam: Camera, c: Vec3, radius: number, colour: string): void {
  const p = cam.project(c);
  ctx.beginPath();
  ctx.arc(p.x, p.y, radius * p.scale, 0, 2 * Math.PI);
  ctx.fillStyle = colour;
  ctx.fill();
  ctx.strokeStyle = "rgba(0, 0, 0, 0.45)";
  ctx.lineWidth = radius * p.scale * 0.12;
  ctx.stroke();
}

/** An arrow in 3-D from `a` to `b`, drawn flat on the image plane. */
function arrow3(ctx: CanvasRenderingContext2D, cam: Camera, a: Vec3, b: Vec3, width: number, head: number, both = false): void {
  const pa = cam.project(a);
  const pb = cam.project(b);
  ctx.lineWidth = width;
  ctx.beginPath();
  ctx.moveTo(pa.x, pa.y);
  ctx.lineTo(pb.x, pb.y);
  ctx.stroke();
  const tip = (from: { x: number; y: number }, to: { x: number; y: number }) => {
    const ang = Math.atan2(to.y - from.y, to.x - from.x);
    ctx.beginPath();
    ctx.moveTo(to.x, to.y);
    ctx.lineTo(to.x - head * Math.cos(ang - 0.45), to.y - head * Math.sin(ang - 0.45));
    ctx.lineTo(to.x - head * Math.cos(ang + 0.45), to.y - head * Math.sin(ang + 0.45));
    ctx.closePath();
    ctx.fill();
  };
  tip(pa, pb);
  if (both) tip(pb, pa);
}

function goalItems(ctx: CanvasRenderingContext2D, cam: Camera, g: Goal6): Item[] {
  const [cx, cy, cz] = g.position;
  const [sx, sy, sz] = g.size;
  const items: Item[] = [];
  const face = (pts: Vec3[], normal: Vec3) => {
    const centre = scale(pts.reduce(add, [0, 0, 0] as Vec3), 1 / pts.length);
    if (!cam.facing(centre, normal)) return;
    items.push({
      depth: cam.project(centre).depth,
      draw: () => {
        polygon(ctx, cam, pts);
        ctx.fillStyle = g.color;
        ctx.globalAlpha = 0.85;
        ctx.fill();
        shade(ctx, normal);
        ctx.globalAlpha = 1;
        ctx.strokeStyle = "rgba(0, 0, 0, 0.35)";
        ctx.lineWidth = 0.0015;
        ctx.stroke();
      },
    });
  };
  if (g.shape === "box") {
    const x0 = cx - sx / 2, x1 = cx + sx / 2, y0 = cy - sy / 2, y1 = cy + sy / 2, z0 = cz - sz / 2, z1 = cz + sz / 2;
    face([[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], [0, 0, 1]);
    face([[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0, -1, 0]);
    face([[x0, y1, z0], [x1, y1, z0], [x1, y1, z1], [x0, y1, z1]], [0, 1, 0]);
    face([[x0, y0, z0], [x0, y1, z0], [x0, y1, z1], [x0, y0, z1]], [-1, 0, 0]);
    face([[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]], [1, 0, 0]);
  } else if (g.shape === "cylinder") {
    const n = 20;
    const r = sx / 2;
    const ring = (z: number) => Array.from({ length: n }, (_, i) => [cx + r * Math.cos((2 * Math.PI * i) / n), cy + r * Math.sin((2 * Math.PI * i) / n), z] as Vec3);
    const bottom = ring(cz - sz / 2);
    const top = ring(cz + sz / 2);
    for (let i = 0; i < n; i += 1) {
      const j = (i + 1) % n;
      const mid = (2 * Math.PI * (i + 0.5)) / n;
      face([bottom[i] as Vec3, bottom[j] as Vec3, top[j] as Vec3, top[i] as Vec3], [Math.cos(mid), Math.sin(mid), 0]);
    }
    face(top, [0, 0, 1]);
  } else {
    const p = cam.project(g.position);
    items.push({
      depth: p.depth,
      draw: () => {
        ctx.beginPath();
        ctx.arc(p.x, p.y, (sx / 2) * p.scale, 0, 2 * Math.PI);
        ctx.fillStyle = g.color;
        ctx.globalAlpha = 0.85;
        ctx.fill();
        ctx.globalAlpha = 1;
      },
    });
  }
  return items;
}

/** The hand: two fingers either side of the fingertip point, pointing along the hand's z. */
function handItems(ctx: CanvasRenderingContext2D, cam: Camera, position: Vec3, orientation: Quat, colour: string, ghost = false): Item[] {
  const [hx, , hz] = axes(orientation);
  const items: Item[] = [];
  for (const side of [-1, 1]) {
    const tip = add(position, scale(hx, 0.028 * side));
    const root = add(sub(position, scale(hz, 0.075)), scale(hx, 0.04 * side));
    items.push({
      depth: cam.project(lerp3(tip, root, 0.5)).depth - (ghost ? 0 : 0.001),
      draw: () => {
        if (ghost) {
          ctx.globalAlpha = 0.55;
          ctx.setLineDash([0.004, 0.003]);
        }
        segment(ctx, cam, root, tip, 0.009, colour, "rgba(0, 0, 0, 0.5)");
        ctx.setLineDash([]);
        ctx.globalAlpha = 1;
      },
    });
  }
  return items;
}

const AXIS_DIR: Record<string, Vec3> = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1], roll: [1, 0, 0], pitch: [0, 1, 0], yaw: [0, 0, 1] };

/** Arrows (translation) or turning arcs (rotation) at the hand for the axes the mode moves. */
function drawModeAxes(ctx: CanvasRenderingContext2D, cam: Camera, at: Vec3, modeAxes: readonly string[], colour: string): void {
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  const p = cam.project(at);
  const width = 0.006 * p.scale;
  const head = 0.028 * p.scale;
  for (const axis of modeAxes) {
    const dir = AXIS_DIR[axis];
    if (!dir) continue;
    if (axis === "x" || axis === "y" || axis === "z") {
      arrow3(ctx, cam, sub(at, scale(dir, 0.11)), add(at, scale(dir, 0.11)), width, head, true);
      continue;
    }
    // A circle round the world axis, with an arrowhead showing the + sense (right-hand rule).
    const u = normalise(cross(dir, Math.abs(dir[2]) > 0.5 ? [1, 0, 0] : [0, 0, 1]));
    const v = cross(dir, u);
    const r = 0.085;
    const pts: Vec3[] = [];
    for (let i = 0; i <= 28; i += 1) {
      const a = (i / 28) * 1.6 * Math.PI;
      pts.push(add(at, add(scale(u, r * Math.cos(a)), scale(v, r * Math.sin(a)))));
    }
    ctx.lineWidth = width;
    ctx.beginPath();
    pts.forEach((q, i) => {
      const s = cam.project(q);
      if (i === 0) ctx.moveTo(s.x, s.y);
      else ctx.lineTo(s.x, s.y);
    });
    ctx.stroke();
    const last = pts[pts.length - 1] as Vec3;
    const before = pts[pts.length - 2] as Vec3;
    arrow3(ctx, cam, before, last, width, head);
  }
}

/** The view from above, in the canvas's top-right corner (CSS pixels). */
function drawTopView(ctx: CanvasRenderingContext2D, view: WorldView, scene: Arm6Scene, joints: Vec3[], hand: Vec3): void {
  const { min, max } = scene.workspace;
  const w = max[0] - min[0];
  const h = max[1] - min[1];
  const sizePx = Math.min(view.size.width, view.size.height) * 0.3;
  const k = sizePx / Math.max(w, h);
  const pad = sizePx * 0.06;
  const left = view.size.width - sizePx - pad;
  const top = pad;
  // x to the right, y up (away from the main camera): the same directions as the big view.
  const at = (x: number, y: number): [number, number] => [left + (x - min[0]) * k, top + (max[1] - y) * k];
  view.applyCss(ctx);
  ctx.fillStyle = "rgba(255, 255, 255, 0.92)";
  ctx.strokeStyle = COLOURS.border;
  ctx.lineWidth = Math.max(1, sizePx * 0.006);
  ctx.fillRect(left, top, w * k, h * k);
  ctx.strokeRect(left, top, w * k, h * k);
  for (const g of scene.goals) {
    const [gx, gy] = at(g.position[0], g.position[1]);
    ctx.fillStyle = g.color;
    ctx.globalAlpha = 0.8;
    if (g.shape === "box") ctx.fillRect(gx - (g.size[0] * k) / 2, gy - (g.size[1] * k) / 2, g.size[0] * k, g.size[1] * k);
    else {
      ctx.beginPath();
      ctx.arc(gx, gy, (g.size[0] * k) / 2, 0, 2 * Math.PI);
      ctx.fill();
    }
    ctx.globalAlpha = 1;
  }
  ctx.strokeStyle = "#5b6770";
  ctx.lineWidth = Math.max(2, 0.05 * k);
  ctx.lineCap = "round";
  ctx.beginPath();
  const chain = [[0, 0, 0] as Vec3, ...joints, hand];
  chain.forEach((p, i) => {
    const [x, y] = at(p[0], p[1]);
    if (i === 0) ctx.moveTo(x, y);
    else ctx.lineTo(x, y);
  });
  ctx.stroke();
  const [hx, hy] = at(hand[0], hand[1]);
  ctx.fillStyle = COLOURS.human;
  ctx.beginPath();
  ctx.arc(hx, hy, Math.max(3, 0.02 * k), 0, 2 * Math.PI);
  ctx.fill();
  ctx.fillStyle = COLOURS.text;
  ctx.font = `600 ${Math.max(10, sizePx * 0.075).toFixed(1)}px system-ui, sans-serif`;
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  ctx.fillText("seen from above", left + pad * 0.5, top + h * k + pad * 0.3);
}

function lerpSnap(prev: Arm6Snap, next: Arm6Snap, alpha: number): { joints: Vec3[]; hand: Vec3; orientation: Quat } {
  const t = clamp01(alpha);
  return {
    joints: next.joints.map((p, i) => (prev.joints[i] ? lerp3(prev.joints[i] as Vec3, p, t) : p)),
    hand: lerp3(prev.hand.position, next.hand.position, t),
    orientation: nlerp(prev.hand.orientation, next.hand.orientation, t),
  };
}

const AXIS_WORDS: Record<string, [string, string]> = {
  x: ["move right", "move left"],
  y: ["move away from you", "move towards you"],
  z: ["move up", "move down"],
  roll: ["turn about the left–right axis (top towards you)", "turn about the left–right axis (top away)"],
  pitch: ["turn about the front–back axis (top to the right)", "turn about the front–back axis (top to the left)"],
  yaw: ["turn counter-clockwise (seen from above)", "turn clockwise (seen from above)"],
};

export const arm6Renderer: WorldRenderer<Arm6Scene, Arm6Snap> = {
  scene: parseArm6Scene,
  snapshot: (json) => parseArm6Snap(json),

  bounds(scene): WorldBounds {
    const { min, max } = scene.workspace;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const x of [min[0], max[0]]) {
      for (const y of [min[1], max[1]]) {
        for (const z of [0, max[2]]) {
          const p = scene.camera.project([x, y, z]);
          x0 = Math.min(x0, p.x);
          x1 = Math.max(x1, p.x);
          y0 = Math.min(y0, p.y);
          y1 = Math.max(y1, p.y);
        }
      }
    }
    const m = 0.03 * Math.max(x1 - x0, y1 - y0);
    return { x0: x0 - m, y0: y0 - m, width: x1 - x0 + 2 * m, height: y1 - y0 + 2 * m, yUp: true };
  },

  draw(ctx, { scene, prev, next, alpha, view }) {
    clear(ctx, view);
    const cam = scene.camera;
    const { min, max } = scene.workspace;
    const pose = lerpSnap(prev, next, alpha);

    // The table, with a 10 cm grid.
    polygon(ctx, cam, [[min[0], min[1], 0], [max[0], min[1], 0], [max[0], max[1], 0], [min[0], max[1], 0]]);
    ctx.fillStyle = "#eef0f3";
    ctx.fill();
    ctx.strokeStyle = "#c9ced6";
    ctx.lineWidth = 0.0015;
    ctx.beginPath();
    for (let x = Math.ceil(min[0] * 10) / 10; x <= max[0] + 1e-9; x += 0.1) {
      const a = cam.project([x, min[1], 0]);
      const b = cam.project([x, max[1], 0]);
      ctx.moveTo(a.x, a.y);
      ctx.lineTo(b.x, b.y);
    }
    for (let y = Math.ceil(min[1] * 10) / 10; y <= max[1] + 1e-9; y += 0.1) {
      const a = cam.project([min[0], y, 0]);
      const b = cam.project([max[0], y, 0]);
      ctx.moveTo(a.x, a.y);
      ctx.lineTo(b.x, b.y);
    }
    ctx.stroke();

    // Shadows straight down: where things are over the table.
    const chain: Vec3[] = [[0, 0, 0], ...pose.joints, pose.hand];
    const flat = (p: Vec3): Vec3 => [p[0], p[1], 0];
    ctx.lineCap = "round";
    for (let i = 0; i + 1 < chain.length; i += 1) {
      const a = cam.project(flat(chain[i] as Vec3));
      const b = cam.project(flat(chain[i + 1] as Vec3));
      ctx.strokeStyle = SHADOW;
      ctx.lineWidth = 0.07 * a.scale;
      ctx.beginPath();
      ctx.moveTo(a.x, a.y);
      ctx.lineTo(b.x, b.y);
      ctx.stroke();
    }
    for (const g of scene.goals) {
      const p = cam.project(flat(g.position));
      ctx.fillStyle = SHADOW;
      ctx.beginPath();
      ctx.ellipse(p.x, p.y, (g.size[0] / 2) * p.scale * 1.1, (g.size[1] / 2) * p.scale * 0.45, 0, 0, 2 * Math.PI);
      ctx.fill();
    }
    // A plumb line from the fingertips to the table: the hand's height, at a glance.
    const hp = cam.project(pose.hand);
    const hs = cam.project(flat(pose.hand));
    ctx.strokeStyle = "rgba(11, 79, 179, 0.55)";
    ctx.lineWidth = 0.0025;
    ctx.setLineDash([0.006, 0.005]);
    ctx.beginPath();
    ctx.moveTo(hp.x, hp.y);
    ctx.lineTo(hs.x, hs.y);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "rgba(11, 79, 179, 0.55)";
    ctx.beginPath();
    ctx.arc(hs.x, hs.y, 0.01 * hs.scale, 0, 2 * Math.PI);
    ctx.fill();

    // Everything solid, far to near.
    const items: Item[] = [];
    for (const g of scene.goals) {
      items.push(...goalItems(ctx, cam, g));
      // Where the hand has to be, and how it has to point: a ghost hand at the goal pose.
      items.push(...handItems(ctx, cam, g.position, g.orientation, COLOURS.goal, true));
    }
    const ped = scene.pedestal;
    items.push({ depth: cam.project([0, 0, ped.height / 2]).depth, draw: () => segment(ctx, cam, [0, 0, 0], [0, 0, ped.height], ped.radius, "#3d4550", "#1d2229") });
    for (let i = 0; i + 1 < chain.length; i += 1) {
      const a = chain[i] as Vec3;
      const b = chain[i + 1] as Vec3;
      if (i === 0) continue; // the pedestal
      const link = scene.links[i - 1] ?? { radius: 0.03, color: "#8a96a0" };
      const last = i === chain.length - 2;
      items.push({ depth: cam.project(lerp3(a, b, 0.5)).depth, draw: () => segment(ctx, cam, a, last ? sub(b, scale(axes(pose.orientation)[2], 0.07)) : b, link.radius, link.color, "rgba(0, 0, 0, 0.55)") });
      items.push({ depth: cam.project(a).depth - 0.002, draw: () => ball(ctx, cam, a, link.radius * 1.05, link.color) });
    }
    items.push(...handItems(ctx, cam, pose.hand, pose.orientation, next.inContact ? COLOURS.contact : "#c8ced3"));
    items.sort((a, b) => b.depth - a.depth);
    for (const item of items) item.draw();

    // On top: what the active mode moves, the hand's own axes in rotation, the goals' names.
    const colour = modeColour(next.mode);
    ctx.globalAlpha = 0.85;
    drawModeAxes(ctx, cam, pose.hand, next.modeAxes, colour);
    ctx.globalAlpha = 1;
    for (const g of scene.goals) {
      if (!g.name) continue;
      const top = [g.position[0], g.position[1], g.position[2] + g.size[2] / 2 + 0.04] as Vec3;
      const p = cam.project(top);
      const [wx, wy] = [p.x, p.y];
      label(ctx, view, g.name, wx, wy, 0.025, { colour: COLOURS.text });
    }
    drawTopView(ctx, view, scene, pose.joints, pose.hand);
  },

  mode(scene, snap): ModeInfo | null {
    const mode = scene.modes[snap.mode];
    if (!mode) return null;
    return { index: snap.mode, count: scene.modes.length, label: mode.name };
  },

  activeMeanings(scene, snap) {
    const out = new Set<string>(["mode_next", "mode_prev"]);
    scene.modes.forEach((_, i) => out.add(`mode:${i}`));
    const live = scene.restrict ? snap.modeAxes : Object.keys(AXIS_WORDS);
    for (const axis of live) out.add(`+${axis}`).add(`-${axis}`);
    return out;
  },

  hasMeaning(meaning, scene) {
    if (meaning === "mode_next" || meaning === "mode_prev" || meaning.startsWith("mode:")) {
      return scene.modes.length > 1 && (scene.modeActions.length === 0 || scene.modeActions.includes(meaning));
    }
    return true;
  },

  describeMeaning(meaning, scene) {
    const sign = meaning[0];
    const words = AXIS_WORDS[meaning.slice(1)];
    if ((sign === "+" || sign === "-") && words) return sign === "+" ? words[0] : words[1];
    const k = /^mode:(\d+)$/.exec(meaning);
    if (k) return `control mode: ${scene.modes[Number(k[1])]?.name ?? k[1]}`;
    return null;
  },

  progress(scene, snap) {
    let best = -1;
    snap.errors.forEach(([d], i) => {
      if (best < 0 || d < (snap.errors[best] as [number, number])[0]) best = i;
    });
    const e = snap.errors[best];
    if (!e || !Number.isFinite(e[0])) return null;
    const name = scene.goals[best]?.name ?? `object ${best + 1}`;
    return `Nearest: ${name}, ${Math.round(e[0] * 100)} cm away, hand turned ${Math.round((e[1] * 180) / Math.PI)}° off.`;
  },

  timeLeft(scene, snap) {
    return scene.timeLimit === null ? null : scene.timeLimit - snap.time;
  },

  describeEvent(event) {
    if (event.kind === "blocked") return "The arm cannot go further that way.";
    if (event.kind === "mode_unavailable") return "There is no such control mode.";
    return null;
  },

  legend(scene): LegendItem[] {
    const items: LegendItem[] = [
      { colour: "#c8ced3", shape: "square", text: "the robot's hand (its fingers)" },
      { colour: COLOURS.goal, shape: "ring", text: "dashed green fingers: where and how the hand must be to take an object" },
    ];
    if (scene.goals.length) items.push({ colour: scene.goals[0]?.color ?? "green", shape: "square", text: "objects on the table" });
    return items;
  },

  describe(scene, snap) {
    const cm = (v: number) => Math.round(v * 100);
    const [x, y, z] = snap.hand.position;
    const goals = scene.goals.map((g, i) => `${g.name ?? `object ${i + 1}`}: ${cm(snap.errors[i]?.[0] ?? NaN)} cm away`).join("; ");
    return `A robot arm on a table. The hand is ${cm(x)} cm forward, ${cm(y)} cm to the left and ${cm(z)} cm above the table. ${goals}.`;
  },
};
