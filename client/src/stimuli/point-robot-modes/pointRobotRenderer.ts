/**
 * `point-robot-modes` (stimuli/worlds/point_robot.py): a pose (x, y, theta) in a workspace
 * of metres, x to the right, y up, theta counter-clockwise from +x. Goals and turn locations
 * are drawn with their position threshold (a disc) and, if they have one, their heading with
 * the angle threshold (a wedge). The robot is a triangle in the colour of the active mode,
 * with arrows for the axes that mode moves. With shared control, a ring round the inferred
 * goal, the stronger the surer the inference.
 */
import type { ShownAssistance } from "../../live/assistance";
import { ASSISTANCE_COLOUR, inferredGoalOpacity } from "../../live/assistanceLook";
import { lerp, lerpAngle } from "../../live/interpolate";
import {
  arr,
  arrow,
  bool,
  clear,
  COLOURS,
  label,
  modeColour,
  num,
  obj,
  optNum,
  str,
  triangle,
  type LegendItem,
  type ModeInfo,
  type WorldRenderer,
} from "../../live/renderer";
import { isRecord } from "../../lib/records";
import type { PointRobotModesScene } from "../../api/types";
import type { JsonObject, WorldEvent } from "../../live/protocol";
import type { WorldBounds } from "../../live/view";

/** A goal or turn location (a goal's `theta` is always set; a turn location's may be null). */
export type Target = PointRobotModesScene["turn_locations"][number];

export interface PointScene {
  width: number;
  height: number;
  goals: Target[];
  turns: Target[];
  positionThreshold: number;
  angleThreshold: number;
  timeLimit: number | null;
  modes: PointRobotModesScene["modes"];
  /** The mode actions the trial's paradigm offers. */
  modeActions: string[];
}

export interface PointSnap {
  x: number;
  y: number;
  theta: number;
  /** 0-based. */
  mode: number;
  waypointsVisited: number;
  inContact: boolean;
  time: number;
  done: boolean;
  success: boolean;
}

function target(value: unknown): Target | null {
  if (!isRecord(value)) return null;
  const name = str(value, "name");
  return { x: num(value, "x"), y: num(value, "y"), theta: optNum(value, "theta"), name: name || null };
}

export function parsePointScene(json: JsonObject): PointScene {
  const ws = obj(json, "workspace");
  const goals = arr(json, "goals")
    .map(target)
    .filter((t): t is Target => t !== null);
  if (!ws || goals.length === 0) throw new Error("the point-robot scene has no workspace or no goal");
  return {
    width: num(ws, "width"),
    height: num(ws, "height"),
    goals,
    turns: arr(json, "turn_locations")
      .map(target)
      .filter((t): t is Target => t !== null),
    positionThreshold: num(json, "position_threshold"),
    angleThreshold: num(json, "angle_threshold", Math.PI),
    timeLimit: optNum(json, "time_limit"),
    modes: arr(json, "modes").map((m, i) => ({
      name: str(m, "name", `Mode ${i + 1}`),
      axes: arr(m, "axes").filter((a): a is string => typeof a === "string"),
    })),
    modeActions: arr(json, "mode_actions").filter((a): a is string => typeof a === "string"),
  };
}

export function parsePointSnap(json: JsonObject): PointSnap {
  const pose = obj(json, "pose");
  if (!pose) throw new Error("the snapshot has no pose");
  return {
    x: num(pose, "x"),
    y: num(pose, "y"),
    theta: num(pose, "theta"),
    mode: num(json, "mode", 0),
    waypointsVisited: num(json, "waypoints_visited", 0),
    inContact: bool(json, "in_contact"),
    time: num(json, "time", 0),
    done: bool(json, "done"),
    success: bool(json, "success"),
  };
}

/** The drawing scale of the robot and marks: a fraction of the workspace. */
function unit(scene: PointScene): number {
  return Math.min(scene.width, scene.height);
}

/** How far a target's marks reach from its centre: the threshold disc, or the heading wedge if it has a heading. */
function targetReach(scene: PointScene, t: Target): number {
  return t.theta !== null ? Math.max(scene.positionThreshold * 1.6, unit(scene) * 0.07) : scene.positionThreshold;
}

function drawTarget(ctx: CanvasRenderingContext2D, scene: PointScene, t: Target, colour: string, fill: string): void {
  const u = unit(scene);
  const r = scene.positionThreshold;
  ctx.fillStyle = fill;
  ctx.beginPath();
  ctx.arc(t.x, t.y, r, 0, 2 * Math.PI);
  ctx.fill();
  ctx.strokeStyle = colour;
  ctx.lineWidth = u * 0.005;
  ctx.stroke();
  if (t.theta !== null) {
    // The headings that count: a wedge of +-angleThreshold, and the goal heading.
    const reach = targetReach(scene, t);
    ctx.fillStyle = fill;
    ctx.beginPath();
    ctx.moveTo(t.x, t.y);
    ctx.arc(t.x, t.y, reach, t.theta - scene.angleThreshold, t.theta + scene.angleThreshold);
    ctx.closePath();
    ctx.fill();
    ctx.strokeStyle = colour;
    ctx.fillStyle = colour;
    ctx.lineWidth = u * 0.008;
    arrow(ctx, t.x, t.y, t.x + reach * Math.cos(t.theta), t.y + reach * Math.sin(t.theta), u * 0.025);
  } else {
    ctx.fillStyle = colour;
    ctx.beginPath();
    ctx.arc(t.x, t.y, u * 0.008, 0, 2 * Math.PI);
    ctx.fill();
  }
}

/** The ring round g*: just outside the goal's disc (and heading wedge), in world units (the same on any canvas). */
function drawInferredGoal(ctx: CanvasRenderingContext2D, scene: PointScene, assistance: ShownAssistance): void {
  const goal = scene.goals[assistance.inferredGoal];
  if (!goal) return;
  const u = unit(scene);
  const width = u * 0.012;
  const reach = targetReach(scene, goal);
  ctx.save();
  ctx.globalAlpha = inferredGoalOpacity(assistance);
  ctx.strokeStyle = ASSISTANCE_COLOUR;
  ctx.lineWidth = width;
  ctx.beginPath();
  ctx.arc(goal.x, goal.y, reach + width, 0, 2 * Math.PI);
  ctx.stroke();
  ctx.restore();
}

/** Arrows on the robot for the axes the active mode moves. */
function drawModeAxes(
  ctx: CanvasRenderingContext2D,
  x: number,
  y: number,
  theta: number,
  axes: readonly string[],
  size: number,
  colour: string,
): void {
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  ctx.lineWidth = size * 0.1;
  const reach = size * 1.7;
  const head = size * 0.4;
  if (axes.includes("x")) arrow(ctx, x - reach, y, x + reach, y, head, true);
  if (axes.includes("y")) arrow(ctx, x, y - reach, x, y + reach, head, true);
  if (axes.includes("theta")) {
    const r = size * 1.3;
    const a0 = theta + 0.5;
    const a1 = theta + 2.2;
    ctx.beginPath();
    ctx.arc(x, y, r, a0, a1);
    ctx.stroke();
    const ex = x + r * Math.cos(a1);
    const ey = y + r * Math.sin(a1);
    const tangent = a1 + Math.PI / 2;
    arrow(ctx, ex - 0.01 * Math.cos(tangent), ey - 0.01 * Math.sin(tangent), ex, ey, head);
    ctx.beginPath();
    ctx.arc(x, y, r, a0 + Math.PI, a1 + Math.PI);
    ctx.stroke();
    const fx = x + r * Math.cos(a1 + Math.PI);
    const fy = y + r * Math.sin(a1 + Math.PI);
    arrow(ctx, fx - 0.01 * Math.cos(tangent + Math.PI), fy - 0.01 * Math.sin(tangent + Math.PI), fx, fy, head);
  }
}

const AXIS_WORDS: Record<string, [string, string]> = {
  x: ["move right (+x)", "move left (−x)"],
  y: ["move up (+y)", "move down (−y)"],
  theta: ["rotate counter-clockwise", "rotate clockwise"],
};

export const pointRobotRenderer: WorldRenderer<PointScene, PointSnap> = {
  scene: parsePointScene,
  snapshot: (json) => parsePointSnap(json),

  bounds(scene): WorldBounds {
    const m = unit(scene) * 0.06;
    return { x0: -m, y0: -m, width: scene.width + 2 * m, height: scene.height + 2 * m, yUp: true };
  },

  draw(ctx, { scene, prev, next, alpha, view, assistance }) {
    clear(ctx, view);
    const u = unit(scene);
    ctx.fillStyle = COLOURS.floor;
    ctx.fillRect(0, 0, scene.width, scene.height);
    ctx.strokeStyle = COLOURS.border;
    ctx.lineWidth = u * 0.006;
    ctx.strokeRect(0, 0, scene.width, scene.height);

    scene.turns.forEach((t, i) => {
      const visited = i < next.waypointsVisited;
      const isNext = i === next.waypointsVisited;
      drawTarget(
        ctx,
        scene,
        t,
        visited ? COLOURS.waypointDone : COLOURS.waypoint,
        visited ? "rgba(154, 163, 173, 0.2)" : isNext ? "rgba(176, 124, 0, 0.28)" : "rgba(176, 124, 0, 0.12)",
      );
      label(ctx, view, visited ? "✓" : String(i + 1), t.x, t.y + scene.positionThreshold + u * 0.035, u * 0.035, {
        colour: visited ? COLOURS.waypointDone : COLOURS.waypoint,
      });
    });
    // Under the goals, so their names stay readable over it.
    if (assistance) drawInferredGoal(ctx, scene, assistance);
    for (const g of scene.goals) {
      drawTarget(ctx, scene, g, COLOURS.goal, COLOURS.goalFill);
      if (g.name) label(ctx, view, g.name, g.x, g.y - scene.positionThreshold - u * 0.035, u * 0.035, { colour: COLOURS.goal });
    }

    const x = lerp(prev.x, next.x, alpha);
    const y = lerp(prev.y, next.y, alpha);
    const theta = lerpAngle(prev.theta, next.theta, alpha);
    const size = u * 0.075;
    const colour = modeColour(next.mode);
    const axes = scene.modes[next.mode]?.axes ?? [];
    ctx.globalAlpha = 0.7;
    drawModeAxes(ctx, x, y, theta, axes, size, colour);
    ctx.globalAlpha = 1;
    triangle(ctx, x, y, theta, size * 1.3);
    ctx.fillStyle = colour;
    ctx.fill();
    ctx.lineWidth = u * 0.006;
    ctx.strokeStyle = next.inContact ? COLOURS.contact : "#ffffff";
    ctx.stroke();
  },

  mode(scene, snap): ModeInfo | null {
    const mode = scene.modes[snap.mode];
    if (!mode) return null;
    return { index: snap.mode, count: scene.modes.length, label: mode.name };
  },

  activeMeanings(scene, snap) {
    const out = new Set<string>(["mode_next", "mode_prev"]);
    scene.modes.forEach((_, i) => out.add(`mode:${i}`));
    for (const axis of scene.modes[snap.mode]?.axes ?? []) out.add(`+${axis}`).add(`-${axis}`);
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
    const axis = meaning.slice(1);
    const words = AXIS_WORDS[axis];
    if ((sign === "+" || sign === "-") && words) return sign === "+" ? words[0] : words[1];
    const k = /^mode:(\d+)$/.exec(meaning);
    if (k) return `control mode: ${scene.modes[Number(k[1])]?.name ?? k[1]}`;
    const names = scene.modes.map((m) => m.name);
    if (meaning === "mode_next" && names.length > 1) return `next control mode (${names.join(" → ")} → …)`;
    if (meaning === "mode_prev" && names.length > 1) return "previous control mode";
    return null;
  },

  progress(scene, snap) {
    if (scene.turns.length === 0) return null;
    const n = Math.min(snap.waypointsVisited, scene.turns.length);
    if (n < scene.turns.length) return `Turn locations: ${n} of ${scene.turns.length} visited — next: number ${n + 1}.`;
    return `All ${scene.turns.length} turn locations visited — now to the goal.`;
  },

  timeLeft(scene, snap) {
    return scene.timeLimit === null ? null : scene.timeLimit - snap.time;
  },

  describeEvent(event: WorldEvent, scene) {
    if (event.kind === "boundary") return "The robot is at the edge of the workspace.";
    if (event.kind === "waypoint") {
      const i = typeof event.index === "number" ? event.index : 0;
      const name = scene.turns[i]?.name;
      return `Turn location ${i + 1}${name ? ` (${name})` : ""} reached.`;
    }
    return null;
  },

  legend(scene): LegendItem[] {
    const items: LegendItem[] = [
      { colour: modeColour(0), shape: "triangle", text: "the robot (its colour: the control mode; the arrows: what the mode moves)" },
      {
        colour: COLOURS.goal,
        shape: "ring",
        text: scene.goals.some((g) => g.theta !== null) ? "goal (the arrow and wedge: the headings that count)" : "goal",
      },
    ];
    if (scene.turns.length) items.push({ colour: COLOURS.waypoint, shape: "ring", text: "turn locations, to visit in their order" });
    return items;
  },

  describe(scene, snap) {
    const deg = (a: number) => Math.round((a * 180) / Math.PI);
    const goals = scene.goals.map((g) => `${g.name ?? "goal"} at ${g.x.toFixed(2)}, ${g.y.toFixed(2)} m`).join("; ");
    return `Robot at x ${snap.x.toFixed(2)} m, y ${snap.y.toFixed(2)} m, heading ${deg(snap.theta)} degrees, in a ${scene.width} by ${scene.height} m workspace. ${goals}.`;
  },
};
