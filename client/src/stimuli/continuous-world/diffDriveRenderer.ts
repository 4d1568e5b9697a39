/**
 * `continuous-world` and `continuous-world-dynamic` (stimuli/worlds/diff_drive.py):
 * differential-drive robots among rectangles, in RemoteHRI's world pixels (world units, not
 * screen pixels). The frame is RemoteHRI's: x right, y up, rectangles by their minimum
 * corner, robot headings `a` in degrees clockwise on screen (forward is (cos a, -sin a)).
 */
import { lerp, lerpDegrees } from "../../live/interpolate";
import { isRecord } from "../../lib/records";
import { arr, arrow, bool, clear, COLOURS, num, obj, optNum, type LegendItem, type WorldRenderer } from "../../live/renderer";
import type { ContinuousWorldScene } from "../../api/types";
import type { JsonObject, WorldEvent } from "../../live/protocol";
import type { WorldBounds } from "../../live/view";

export interface Rect {
  x: number;
  y: number;
  width: number;
  height: number;
}

export interface DriveScene {
  dynamic: boolean;
  width: number;
  height: number;
  obstacles: ContinuousWorldScene["obstacles"];
  goal: Rect & { angle: number | null; tolerance: number };
  agents: Record<string, { width: number; height: number }>;
}

export interface DriveRobot {
  x: number;
  y: number;
  /** Degrees, clockwise on screen. */
  angle: number;
  v: number;
  contact: boolean;
  atGoal: boolean;
}

export interface DriveSnap {
  t: number;
  started: boolean;
  human: DriveRobot | null;
  autonomous: DriveRobot | null;
  /** Moving obstacles' minimum corners, by obstacle index. */
  movers: Map<number, { x: number; y: number }>;
  collisions: number;
}

function rect(value: unknown): Rect {
  return { x: num(value, "x"), y: num(value, "y"), width: num(value, "width"), height: num(value, "height") };
}

export function parseDriveScene(json: JsonObject): DriveScene {
  const goal = obj(json, "goal");
  if (!goal) throw new Error("the scene has no goal");
  const agents: DriveScene["agents"] = {};
  const rawAgents = obj(json, "agents") ?? {};
  for (const [name, a] of Object.entries(rawAgents)) agents[name] = { width: num(a, "width", 50), height: num(a, "height", 50) };
  return {
    dynamic: json.kind === "continuous-world-dynamic",
    width: num(json, "width"),
    height: num(json, "height"),
    obstacles: arr(json, "obstacles").map((o) => ({ ...rect(o), moving: bool(o, "moving") })),
    goal: { ...rect(goal), angle: optNum(goal, "angle"), tolerance: num(goal, "angle_tolerance", 10) },
    agents,
  };
}

function robot(value: unknown): DriveRobot | null {
  if (!isRecord(value)) return null;
  return {
    x: num(value, "x"),
    y: num(value, "y"),
    angle: num(value, "angle", 0),
    v: num(value, "v", 0),
    contact: bool(value, "contact"),
    atGoal: bool(value, "at_goal"),
  };
}

export function parseDriveSnap(json: JsonObject): DriveSnap {
  const movers = new Map<number, { x: number; y: number }>();
  for (const m of arr(json, "obstacles")) {
    const index = optNum(m, "index");
    if (index !== null) movers.set(index, { x: num(m, "x"), y: num(m, "y") });
  }
  return {
    t: num(json, "t", 0),
    started: bool(json, "started"),
    human: robot(json.human),
    autonomous: robot(json.autonomous),
    movers,
    collisions: num(json, "collisions", 0),
  };
}

const RAD = Math.PI / 180;

function lerpRobot(a: DriveRobot | null, b: DriveRobot | null, alpha: number): DriveRobot | null {
  if (!a || !b) return b ?? a;
  return { ...b, x: lerp(a.x, b.x, alpha), y: lerp(a.y, b.y, alpha), angle: lerpDegrees(a.angle, b.angle, alpha) };
}

/** A robot: a rounded box turned to its heading, with a nose showing forward. */
function drawRobot(
  ctx: CanvasRenderingContext2D,
  r: DriveRobot,
  size: { width: number; height: number },
  colour: string,
  unit: number,
): void {
  ctx.save();
  ctx.translate(r.x, r.y);
  ctx.rotate(-r.angle * RAD); // clockwise degrees -> the y-up frame's counter-clockwise radians
  const w = size.width;
  const h = size.height;
  ctx.fillStyle = colour;
  ctx.strokeStyle = r.contact ? COLOURS.contact : "#ffffff";
  ctx.lineWidth = unit * (r.contact ? 0.012 : 0.006);
  ctx.beginPath();
  ctx.roundRect(-w / 2, -h / 2, w, h, Math.min(w, h) * 0.18);
  ctx.fill();
  ctx.stroke();
  // Wheels on both sides, and the forward nose.
  ctx.fillStyle = "#1d2229";
  const wheel = w * 0.42;
  ctx.fillRect(-wheel / 2, h / 2 - h * 0.06, wheel, h * 0.14);
  ctx.fillRect(-wheel / 2, -h / 2 - h * 0.08, wheel, h * 0.14);
  ctx.fillStyle = "#ffffff";
  ctx.beginPath();
  ctx.moveTo(w * 0.45, 0);
  ctx.lineTo(w * 0.05, h * 0.28);
  ctx.lineTo(w * 0.05, -h * 0.28);
  ctx.closePath();
  ctx.fill();
  ctx.restore();
}

export const diffDriveRenderer: WorldRenderer<DriveScene, DriveSnap> = {
  scene: parseDriveScene,
  snapshot: (json) => parseDriveSnap(json),

  bounds(scene): WorldBounds {
    return { x0: 0, y0: 0, width: scene.width, height: scene.height, yUp: true };
  },

  draw(ctx, { scene, prev, next, alpha, view }) {
    clear(ctx, view);
    const unit = Math.min(scene.width, scene.height);
    ctx.fillStyle = COLOURS.floor;
    ctx.fillRect(0, 0, scene.width, scene.height);

    const g = scene.goal;
    ctx.fillStyle = COLOURS.goalFill;
    ctx.fillRect(g.x, g.y, g.width, g.height);
    ctx.strokeStyle = COLOURS.goal;
    ctx.lineWidth = unit * 0.008;
    ctx.strokeRect(g.x, g.y, g.width, g.height);
    if (g.angle !== null) {
      const cx = g.x + g.width / 2;
      const cy = g.y + g.height / 2;
      const reach = Math.min(g.width, g.height) * 0.4;
      const a = -g.angle * RAD;
      ctx.fillStyle = COLOURS.goal;
      ctx.lineWidth = unit * 0.01;
      arrow(ctx, cx - reach * Math.cos(a), cy - reach * Math.sin(a), cx + reach * Math.cos(a), cy + reach * Math.sin(a), unit * 0.03);
    }

    scene.obstacles.forEach((o, i) => {
      let { x, y } = o;
      const now = next.movers.get(i);
      if (now) {
        const before = prev.movers.get(i) ?? now;
        x = lerp(before.x, now.x, alpha);
        y = lerp(before.y, now.y, alpha);
      }
      ctx.fillStyle = o.moving ? COLOURS.movingObstacle : COLOURS.obstacle;
      ctx.fillRect(x, y, o.width, o.height);
    });

    ctx.strokeStyle = COLOURS.border;
    ctx.lineWidth = unit * 0.008;
    ctx.strokeRect(0, 0, scene.width, scene.height);

    const auto = lerpRobot(prev.autonomous, next.autonomous, alpha);
    if (auto) drawRobot(ctx, auto, scene.agents.autonomous ?? { width: 50, height: 50 }, COLOURS.agent, unit);
    const human = lerpRobot(prev.human, next.human, alpha);
    if (human) drawRobot(ctx, human, scene.agents.human ?? { width: 50, height: 50 }, COLOURS.human, unit);
  },

  describeMeaning(meaning) {
    switch (meaning) {
      case "+linear":
        return "drive forward";
      case "-linear":
        return "drive backward";
      case "+angular":
        return "turn left";
      case "-angular":
        return "turn right";
      default:
        return null;
    }
  },

  progress(_scene, snap) {
    if (snap.human && snap.autonomous) {
      if (snap.human.atGoal && !snap.autonomous.atGoal) return "You are at the goal: wait for the other robot.";
      if (!snap.started) return "The other robot starts when you do.";
    }
    return null;
  },

  describeEvent(event: WorldEvent) {
    if (event.kind !== "collision" || event.agent !== "human") return null;
    if (event.with === "boundary") return "Bump: the edge of the world.";
    if (event.with === "obstacle") return "Bump: an obstacle.";
    return "Bump: the other robot.";
  },

  legend(scene): LegendItem[] {
    const items: LegendItem[] = [];
    if (scene.agents.human) items.push({ colour: COLOURS.human, shape: "square", text: "your robot (the white nose points forward)" });
    if (scene.agents.autonomous) items.push({ colour: COLOURS.agent, shape: "square", text: "the other (autonomous) robot" });
    items.push({
      colour: COLOURS.goal,
      shape: "ring",
      text: scene.goal.angle !== null ? "goal (the arrow: the heading to end in)" : "goal",
    });
    if (scene.obstacles.some((o) => !o.moving)) items.push({ colour: COLOURS.obstacle, shape: "square", text: "obstacle" });
    if (scene.obstacles.some((o) => o.moving)) items.push({ colour: COLOURS.movingObstacle, shape: "square", text: "moving obstacle" });
    return items;
  },

  describe(scene, snap) {
    const where = (r: DriveRobot) =>
      `${Math.round((100 * r.x) / scene.width)}% from the left, ${Math.round((100 * r.y) / scene.height)}% up`;
    const parts: string[] = [];
    if (snap.human) parts.push(`Your robot: ${where(snap.human)}.`);
    if (snap.autonomous) parts.push(`The other robot: ${where(snap.autonomous)}.`);
    const g = scene.goal;
    parts.push(
      `Goal: ${Math.round((100 * (g.x + g.width / 2)) / scene.width)}% from the left, ${Math.round((100 * (g.y + g.height / 2)) / scene.height)}% up.`,
    );
    return parts.join(" ");
  },
};
