/**
 * The 6-DoF arm in perspective on a 2-D canvas (painter's algorithm): the fallback when
 * WebGL is not available, and what is drawn until the WebGL view has loaded. Also the
 * overlays both views share: the objects' names and the small view from above.
 */
import type { ShownAssistance } from "../../live/assistance";
import { ASSISTANCE_COLOUR, inferredGoalOpacity } from "../../live/assistanceLook";
import { clear, COLOURS, label, modeColour, type Frame } from "../../live/renderer";
import type { WorldView } from "../../live/view";
import { add, axes, type Camera, lerp3, normalise, scale, sub, type Quat, type Vec3 } from "./camera";
import {
  FINGER_RADIUS,
  fingerRoot,
  fingerTip,
  GHOST_OPACITY,
  GIZMO_OPACITY,
  GOAL_OPACITY,
  GRID_COLOUR,
  GRID_STEP,
  gridLines,
  HAND_COLOUR,
  PEDESTAL_COLOUR,
  PLUMB_OPACITY,
  SHADOW_COLOUR,
  TABLE_COLOUR,
  TRIAD_COLOURS,
  TRIAD_LENGTH,
  WRIST_SETBACK,
} from "./arm6Look";
import { halfExtreme, halfOutline, haloOf, type HaloHalf } from "./arm6Halo";
import { lerpPose, type Arm6Pose, type Arm6Scene, type Arm6Snap, type Goal6 } from "./arm6Scene";
import { ARC_RADIUS, ARC_SWEEP, ARROW_HALF_LENGTH, arcBasis, modeGizmos } from "./modeAxes";

interface Item {
  depth: number;
  draw: () => void;
}

const LIGHT = normalise([0.4, -0.5, 0.9]);
const PLUMB_RGBA = `rgba(11, 79, 179, ${PLUMB_OPACITY})`;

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
        ctx.globalAlpha = GOAL_OPACITY;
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
    const x0 = cx - sx / 2,
      x1 = cx + sx / 2,
      y0 = cy - sy / 2,
      y1 = cy + sy / 2,
      z0 = cz - sz / 2,
      z1 = cz + sz / 2;
    face(
      [
        [x0, y0, z1],
        [x1, y0, z1],
        [x1, y1, z1],
        [x0, y1, z1],
      ],
      [0, 0, 1],
    );
    face(
      [
        [x0, y0, z0],
        [x1, y0, z0],
        [x1, y0, z1],
        [x0, y0, z1],
      ],
      [0, -1, 0],
    );
    face(
      [
        [x0, y1, z0],
        [x1, y1, z0],
        [x1, y1, z1],
        [x0, y1, z1],
      ],
      [0, 1, 0],
    );
    face(
      [
        [x0, y0, z0],
        [x0, y1, z0],
        [x0, y1, z1],
        [x0, y0, z1],
      ],
      [-1, 0, 0],
    );
    face(
      [
        [x1, y0, z0],
        [x1, y1, z0],
        [x1, y1, z1],
        [x1, y0, z1],
      ],
      [1, 0, 0],
    );
  } else if (g.shape === "cylinder") {
    const n = 20;
    const r = sx / 2;
    const ring = (z: number) =>
      Array.from({ length: n }, (_, i) => [cx + r * Math.cos((2 * Math.PI * i) / n), cy + r * Math.sin((2 * Math.PI * i) / n), z] as Vec3);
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
        ctx.globalAlpha = GOAL_OPACITY;
        ctx.fill();
        ctx.globalAlpha = 1;
      },
    });
  }
  return items;
}

/** The halo round the inferred goal's object, its halves placed in depth in front of and behind the object. */
function haloItems(ctx: CanvasRenderingContext2D, cam: Camera, scene: Arm6Scene, assistance: ShownAssistance): Item[] {
  const goal = scene.goals[assistance.inferredGoal];
  if (!goal) return [];
  const halo = haloOf(goal, cam.eye);
  const opacity = inferredGoalOpacity(assistance);
  return (["front", "back"] as HaloHalf[]).map((half) => ({
    depth: cam.project(halfExtreme(halo, half)).depth,
    draw: () => {
      polygon(ctx, cam, halfOutline(halo, half));
      ctx.globalAlpha = opacity;
      ctx.fillStyle = ASSISTANCE_COLOUR;
      ctx.fill();
      ctx.globalAlpha = 1;
    },
  }));
}

/** A point of the hand's frame (`local`) in the world. */
function inHand(position: Vec3, handAxes: [Vec3, Vec3, Vec3], local: Vec3): Vec3 {
  return add(position, add(add(scale(handAxes[0], local[0]), scale(handAxes[1], local[1])), scale(handAxes[2], local[2])));
}

/** The hand: two fingers either side of the fingertip point, pointing along the hand's z. */
function handItems(ctx: CanvasRenderingContext2D, cam: Camera, position: Vec3, orientation: Quat, colour: string, ghost = false): Item[] {
  const handAxes = axes(orientation);
  const items: Item[] = [];
  for (const side of [-1, 1] as const) {
    const tip = inHand(position, handAxes, fingerTip(side));
    const root = inHand(position, handAxes, fingerRoot(side));
    items.push({
      depth: cam.project(lerp3(tip, root, 0.5)).depth - (ghost ? 0 : 0.001),
      draw: () => {
        if (ghost) {
          ctx.globalAlpha = GHOST_OPACITY;
          ctx.setLineDash([0.004, 0.003]);
        }
        segment(ctx, cam, root, tip, FINGER_RADIUS, colour, "rgba(0, 0, 0, 0.5)");
        ctx.setLineDash([]);
        ctx.globalAlpha = 1;
      },
    });
  }
  return items;
}

/** A frame's own x, y and z axes as red, green and blue arrows. */
function drawTriad(ctx: CanvasRenderingContext2D, cam: Camera, at: Vec3, orientation: Quat): void {
  const p = cam.project(at);
  axes(orientation).forEach((axis, i) => {
    ctx.strokeStyle = TRIAD_COLOURS[i] as string;
    ctx.fillStyle = TRIAD_COLOURS[i] as string;
    arrow3(ctx, cam, at, add(at, scale(axis, TRIAD_LENGTH)), 0.004 * p.scale, 0.016 * p.scale);
  });
}

/** Arrows (translation) or turning arcs (rotation) at the hand for the axes the mode moves. */
function drawModeAxes(ctx: CanvasRenderingContext2D, cam: Camera, at: Vec3, modeAxes: readonly string[], colour: string): void {
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  const p = cam.project(at);
  const width = 0.006 * p.scale;
  const head = 0.028 * p.scale;
  for (const gizmo of modeGizmos(modeAxes)) {
    const dir = gizmo.direction;
    if (gizmo.kind === "translate") {
      arrow3(ctx, cam, sub(at, scale(dir, ARROW_HALF_LENGTH)), add(at, scale(dir, ARROW_HALF_LENGTH)), width, head, true);
      continue;
    }
    const [u, v] = arcBasis(dir);
    const pts: Vec3[] = [];
    for (let i = 0; i <= 28; i += 1) {
      const a = (i / 28) * ARC_SWEEP;
      pts.push(add(at, add(scale(u, ARC_RADIUS * Math.cos(a)), scale(v, ARC_RADIUS * Math.sin(a)))));
    }
    ctx.lineWidth = width;
    ctx.beginPath();
    pts.forEach((q, i) => {
      const s = cam.project(q);
      if (i === 0) ctx.moveTo(s.x, s.y);
      else ctx.lineTo(s.x, s.y);
    });
    ctx.stroke();
    arrow3(ctx, cam, pts[pts.length - 2] as Vec3, pts[pts.length - 1] as Vec3, width, head);
  }
}

/** The objects' names, above them (world units of the image plane). */
export function drawGoalLabels(ctx: CanvasRenderingContext2D, view: WorldView, scene: Arm6Scene): void {
  for (const g of scene.goals) {
    if (!g.name) continue;
    const p = scene.camera.project([g.position[0], g.position[1], g.position[2] + g.size[2] / 2 + 0.04]);
    label(ctx, view, g.name, p.x, p.y, 0.025, { colour: COLOURS.text });
  }
}

/** The view from above, in the canvas's top-right corner, sized as a fraction of the canvas. */
export function drawTopView(ctx: CanvasRenderingContext2D, view: WorldView, scene: Arm6Scene, pose: Arm6Pose): void {
  const { min, max } = scene.workspace;
  const w = max[0] - min[0];
  const h = max[1] - min[1];
  const sizePx = Math.min(view.size.width, view.size.height) * 0.3;
  const k = sizePx / Math.max(w, h);
  const pad = sizePx * 0.06;
  const left = view.size.width - sizePx - pad;
  const top = pad;
  // x to the right, y up (away from the main camera): the same directions as the big view.
  const atX = (x: number) => left + (x - min[0]) * k;
  const atY = (y: number) => top + (max[1] - y) * k;
  view.applyCss(ctx);
  ctx.fillStyle = "rgba(255, 255, 255, 0.92)";
  ctx.strokeStyle = COLOURS.border;
  ctx.lineWidth = Math.max(1, sizePx * 0.006);
  ctx.fillRect(left, top, w * k, h * k);
  ctx.strokeRect(left, top, w * k, h * k);
  for (const g of scene.goals) {
    const gx = atX(g.position[0]);
    const gy = atY(g.position[1]);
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
  ctx.moveTo(atX(0), atY(0));
  for (const p of pose.joints) ctx.lineTo(atX(p[0]), atY(p[1]));
  ctx.lineTo(atX(pose.hand[0]), atY(pose.hand[1]));
  ctx.stroke();
  ctx.fillStyle = COLOURS.human;
  ctx.beginPath();
  ctx.arc(atX(pose.hand[0]), atY(pose.hand[1]), Math.max(3, 0.02 * k), 0, 2 * Math.PI);
  ctx.fill();
  ctx.fillStyle = COLOURS.text;
  ctx.font = `600 ${Math.max(10, sizePx * 0.075).toFixed(1)}px system-ui, sans-serif`;
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  ctx.fillText("seen from above", left + pad * 0.5, top + h * k + pad * 0.3);
}

function drawTable(ctx: CanvasRenderingContext2D, cam: Camera, scene: Arm6Scene): void {
  const { min, max } = scene.workspace;
  polygon(ctx, cam, [
    [min[0], min[1], 0],
    [max[0], min[1], 0],
    [max[0], max[1], 0],
    [min[0], max[1], 0],
  ]);
  ctx.fillStyle = TABLE_COLOUR;
  ctx.fill();
  ctx.strokeStyle = GRID_COLOUR;
  ctx.lineWidth = 0.0015;
  ctx.beginPath();
  for (const x of gridLines(min[0], max[0], GRID_STEP)) {
    const a = cam.project([x, min[1], 0]);
    const b = cam.project([x, max[1], 0]);
    ctx.moveTo(a.x, a.y);
    ctx.lineTo(b.x, b.y);
  }
  for (const y of gridLines(min[1], max[1], GRID_STEP)) {
    const a = cam.project([min[0], y, 0]);
    const b = cam.project([max[0], y, 0]);
    ctx.moveTo(a.x, a.y);
    ctx.lineTo(b.x, b.y);
  }
  ctx.stroke();
}

/** Shadows straight down (where things are over the table) and a plumb line from the fingertips. */
function drawShadows(ctx: CanvasRenderingContext2D, cam: Camera, scene: Arm6Scene, chain: Vec3[], hand: Vec3): void {
  const flat = (p: Vec3): Vec3 => [p[0], p[1], 0];
  ctx.lineCap = "round";
  for (let i = 0; i + 1 < chain.length; i += 1) {
    const a = cam.project(flat(chain[i] as Vec3));
    const b = cam.project(flat(chain[i + 1] as Vec3));
    ctx.strokeStyle = SHADOW_COLOUR;
    ctx.lineWidth = 0.07 * a.scale;
    ctx.beginPath();
    ctx.moveTo(a.x, a.y);
    ctx.lineTo(b.x, b.y);
    ctx.stroke();
  }
  for (const g of scene.goals) {
    const p = cam.project(flat(g.position));
    ctx.fillStyle = SHADOW_COLOUR;
    ctx.beginPath();
    ctx.ellipse(p.x, p.y, (g.size[0] / 2) * p.scale * 1.1, (g.size[1] / 2) * p.scale * 0.45, 0, 0, 2 * Math.PI);
    ctx.fill();
  }
  const hp = cam.project(hand);
  const hs = cam.project(flat(hand));
  ctx.strokeStyle = PLUMB_RGBA;
  ctx.lineWidth = 0.0025;
  ctx.setLineDash([0.006, 0.005]);
  ctx.beginPath();
  ctx.moveTo(hp.x, hp.y);
  ctx.lineTo(hs.x, hs.y);
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.fillStyle = PLUMB_RGBA;
  ctx.beginPath();
  ctx.arc(hs.x, hs.y, 0.01 * hs.scale, 0, 2 * Math.PI);
  ctx.fill();
}

export function drawArm6Canvas2d(
  ctx: CanvasRenderingContext2D,
  { scene, prev, next, alpha, view, assistance }: Frame<Arm6Scene, Arm6Snap>,
): void {
  clear(ctx, view);
  const cam = scene.camera;
  const pose = lerpPose(prev, next, alpha);
  const chain: Vec3[] = [[0, 0, 0], ...pose.joints, pose.hand];
  drawTable(ctx, cam, scene);
  drawShadows(ctx, cam, scene, chain, pose.hand);

  // Everything solid, far to near.
  const items: Item[] = [];
  for (const g of scene.goals) {
    items.push(...goalItems(ctx, cam, g));
    // Where the hand has to be, and how it has to point: a ghost hand at the goal pose.
    items.push(...handItems(ctx, cam, g.position, g.orientation, COLOURS.goal, true));
  }
  if (assistance) items.push(...haloItems(ctx, cam, scene, assistance));
  const ped = scene.pedestal;
  items.push({
    depth: cam.project([0, 0, ped.height / 2]).depth,
    draw: () => segment(ctx, cam, [0, 0, 0], [0, 0, ped.height], ped.radius, PEDESTAL_COLOUR, "#1d2229"),
  });
  const handZ = axes(pose.orientation)[2];
  for (let i = 1; i + 1 < chain.length; i += 1) {
    const a = chain[i] as Vec3;
    const b = chain[i + 1] as Vec3;
    const link = scene.links[i - 1] ?? { radius: 0.03, color: "#8a96a0" };
    const last = i === chain.length - 2;
    items.push({
      depth: cam.project(lerp3(a, b, 0.5)).depth,
      draw: () => segment(ctx, cam, a, last ? sub(b, scale(handZ, WRIST_SETBACK)) : b, link.radius, link.color, "rgba(0, 0, 0, 0.55)"),
    });
    items.push({ depth: cam.project(a).depth - 0.002, draw: () => ball(ctx, cam, a, link.radius * 1.05, link.color) });
  }
  items.push(...handItems(ctx, cam, pose.hand, pose.orientation, next.inContact ? COLOURS.contact : HAND_COLOUR));
  items.sort((a, b) => b.depth - a.depth);
  for (const item of items) item.draw();

  // On top: the hand's and the goals' own axes, what the active mode moves, the goals' names.
  for (const g of scene.goals) drawTriad(ctx, cam, g.position, g.orientation);
  drawTriad(ctx, cam, pose.hand, pose.orientation);
  ctx.globalAlpha = GIZMO_OPACITY;
  drawModeAxes(ctx, cam, pose.hand, next.modeAxes, modeColour(next.mode));
  ctx.globalAlpha = 1;
  drawGoalLabels(ctx, view, scene);
  drawTopView(ctx, view, scene, pose);
}
