/**
 * The grid worlds (`grid-world`, `grid-world-modes`, `grid-world-se2-modes`;
 * stimuli/worlds/grid.py). World units are cells: `(0, 0)` is the top-left cell, x to the
 * right, y down. Headings (SE(2)) are degrees, clockwise on the screen; 0 points right (+x).
 */
import { lerpCell, lerpDegrees } from "../../live/interpolate";
import {
  arr,
  arrow,
  bool,
  clear,
  COLOURS,
  modeColour,
  num,
  obj,
  optNum,
  points,
  triangle,
  type LegendItem,
  type ModeInfo,
  type WorldRenderer,
} from "../../live/renderer";
import { isRecord } from "../../lib/records";
import type { GridWorldModesScene, GridWorldScene, GridWorldSnapshot } from "../../api/types";
import type { JsonObject, WorldEvent } from "../../live/protocol";
import type { WorldBounds } from "../../live/view";

export interface GridPose {
  x: number;
  y: number;
  /** Degrees, clockwise on screen; null outside SE(2). */
  angle: number | null;
}

export interface GridScene {
  width: number;
  height: number;
  goal: GridPose;
  obstacles: GridWorldScene["obstacles"];
  /** Per moving obstacle, its displacement per world tick. */
  moving: GridWorldScene["moving_obstacles"];
  gridlines: boolean;
  hasHuman: boolean;
  hasAgent: boolean;
  /** The dimensions each mode (1-based, in order) moves; empty without modes. */
  modes: GridWorldModesScene["modes"];
  se2: boolean;
}

export interface GridSnap {
  human: GridPose | null;
  agent: GridPose | null;
  moving: GridWorldSnapshot["moving_obstacles"];
  /** 1-based; null without modes. */
  mode: number | null;
  started: boolean;
  paused: boolean;
  done: boolean;
  success: boolean;
}

function pose(value: unknown): GridPose | null {
  if (!isRecord(value)) return null;
  return { x: num(value, "x"), y: num(value, "y"), angle: optNum(value, "angle") };
}

export function parseGridScene(json: JsonObject): GridScene {
  const goal = pose(json.goal);
  if (!goal) throw new Error("the grid scene has no goal");
  const width = num(json, "width");
  const height = num(json, "height");
  if (width < 1 || height < 1) throw new Error("the grid is empty");
  return {
    width,
    height,
    goal,
    obstacles: points(arr(json, "obstacles")),
    moving: arr(json, "moving_obstacles").map((m) => ({ dx: num(m, "dx", 0), dy: num(m, "dy", 0) })),
    gridlines: bool(json, "gridlines", true),
    hasHuman: bool(json, "has_human", true),
    hasAgent: bool(json, "has_agent", false),
    modes: arr(json, "modes").map((m) => (Array.isArray(m) ? m.filter((d): d is string => typeof d === "string") : [])),
    se2: typeof json.heading_step_deg === "number" || typeof obj(json, "goal")?.angle === "number",
  };
}

export function parseGridSnap(json: JsonObject): GridSnap {
  return {
    human: pose(json.human),
    agent: pose(json.agent),
    moving: points(arr(json, "moving_obstacles")),
    mode: optNum(json, "mode"),
    started: bool(json, "started"),
    paused: bool(json, "paused"),
    done: bool(json, "done"),
    success: bool(json, "success"),
  };
}

const DIM_WORDS: Record<string, string> = { x: "left / right", y: "up / down", theta: "turn" };

/** What a mode moves, in words: `["x"]` -> "left / right". */
export function modeWords(dims: readonly string[]): string {
  if (dims.length === 0) return "nothing";
  if (dims.includes("x") && dims.includes("y")) return dims.includes("theta") ? "move and turn" : "move in any direction";
  return dims.map((d) => DIM_WORDS[d] ?? d).join(" and ");
}

function lerpPose(a: GridPose | null, b: GridPose | null, alpha: number): GridPose | null {
  if (!a || !b) return b ?? a;
  return {
    x: lerpCell(a.x, b.x, alpha),
    y: lerpCell(a.y, b.y, alpha),
    angle: a.angle !== null && b.angle !== null ? lerpDegrees(a.angle, b.angle, alpha) : b.angle,
  };
}

const RAD = Math.PI / 180;
const LINE = 0.04;

function drawRobot(ctx: CanvasRenderingContext2D, p: GridPose, colour: string, shape: "circle" | "diamond", se2: boolean): void {
  const cx = p.x + 0.5;
  const cy = p.y + 0.5;
  ctx.fillStyle = colour;
  ctx.strokeStyle = "#ffffff";
  ctx.lineWidth = LINE;
  ctx.beginPath();
  if (shape === "circle") {
    ctx.arc(cx, cy, 0.36, 0, 2 * Math.PI);
  } else {
    ctx.moveTo(cx, cy - 0.4);
    ctx.lineTo(cx + 0.4, cy);
    ctx.lineTo(cx, cy + 0.4);
    ctx.lineTo(cx - 0.4, cy);
    ctx.closePath();
  }
  ctx.fill();
  ctx.stroke();
  if (se2 && p.angle !== null) {
    ctx.fillStyle = "#ffffff";
    triangle(ctx, cx, cy, p.angle * RAD, 0.5);
    ctx.fill();
  }
}

export const gridRenderer: WorldRenderer<GridScene, GridSnap> = {
  scene: parseGridScene,
  snapshot: (json) => parseGridSnap(json),

  bounds(scene): WorldBounds {
    return { x0: 0, y0: 0, width: scene.width, height: scene.height, yUp: false };
  },

  draw(ctx, { scene, prev, next, alpha, view }) {
    clear(ctx, view);
    const { width, height } = scene;
    ctx.fillStyle = COLOURS.floor;
    ctx.fillRect(0, 0, width, height);

    // The goal cell, with its heading in SE(2).
    const g = scene.goal;
    ctx.fillStyle = COLOURS.goalFill;
    ctx.fillRect(g.x, g.y, 1, 1);
    ctx.strokeStyle = COLOURS.goal;
    ctx.lineWidth = 0.08;
    ctx.strokeRect(g.x + 0.06, g.y + 0.06, 0.88, 0.88);
    if (scene.se2 && g.angle !== null) {
      ctx.fillStyle = COLOURS.goal;
      ctx.lineWidth = 0.07;
      const a = g.angle * RAD;
      arrow(
        ctx,
        g.x + 0.5 - 0.3 * Math.cos(a),
        g.y + 0.5 - 0.3 * Math.sin(a),
        g.x + 0.5 + 0.34 * Math.cos(a),
        g.y + 0.5 + 0.34 * Math.sin(a),
        0.2,
      );
    }

    // Static obstacles.
    ctx.fillStyle = COLOURS.obstacle;
    for (const [x, y] of scene.obstacles) ctx.fillRect(x, y, 1, 1);

    // Moving obstacles, with the direction they move in.
    next.moving.forEach(([nx, ny], i) => {
      const p = prev.moving[i];
      const x = p ? lerpCell(p[0], nx, alpha) : nx;
      const y = p ? lerpCell(p[1], ny, alpha) : ny;
      ctx.fillStyle = COLOURS.movingObstacle;
      ctx.fillRect(x + 0.04, y + 0.04, 0.92, 0.92);
      const m = scene.moving[i];
      if (m && (m.dx !== 0 || m.dy !== 0)) {
        const len = Math.hypot(m.dx, m.dy);
        const ux = m.dx / len;
        const uy = m.dy / len;
        ctx.strokeStyle = "#ffffff";
        ctx.fillStyle = "#ffffff";
        ctx.lineWidth = 0.07;
        arrow(ctx, x + 0.5 - 0.28 * ux, y + 0.5 - 0.28 * uy, x + 0.5 + 0.3 * ux, y + 0.5 + 0.3 * uy, 0.2);
      }
    });

    if (scene.gridlines) {
      ctx.strokeStyle = COLOURS.grid;
      ctx.lineWidth = 0.025;
      ctx.beginPath();
      for (let x = 1; x < width; x += 1) {
        ctx.moveTo(x, 0);
        ctx.lineTo(x, height);
      }
      for (let y = 1; y < height; y += 1) {
        ctx.moveTo(0, y);
        ctx.lineTo(width, y);
      }
      ctx.stroke();
    }
    ctx.strokeStyle = COLOURS.border;
    ctx.lineWidth = 0.06;
    ctx.strokeRect(0.03, 0.03, width - 0.06, height - 0.06);

    const agent = lerpPose(prev.agent, next.agent, alpha);
    if (agent) drawRobot(ctx, agent, COLOURS.agent, "diamond", scene.se2);
    const human = lerpPose(prev.human, next.human, alpha);
    if (human) {
      const colour = next.mode !== null && scene.modes.length > 1 ? modeColour(next.mode - 1) : COLOURS.human;
      drawRobot(ctx, human, colour, "circle", scene.se2);
    }
  },

  mode(scene, snap): ModeInfo | null {
    if (snap.mode === null || scene.modes.length === 0) return null;
    const dims = scene.modes[snap.mode - 1] ?? [];
    return { index: snap.mode - 1, count: scene.modes.length, label: modeWords(dims) };
  },

  activeMeanings(scene, snap) {
    if (snap.mode === null || scene.modes.length === 0) return null;
    const dims = scene.modes[snap.mode - 1] ?? [];
    const out = new Set<string>(["pause", "mode_next", "mode_prev"]);
    scene.modes.forEach((_, i) => out.add(`mode:${i + 1}`));
    if (dims.includes("x")) out.add("left").add("right");
    if (dims.includes("y")) out.add("up").add("down");
    if (dims.includes("theta")) {
      out.add("rotate_cw").add("rotate_ccw");
      if (!dims.includes("x")) out.add("left").add("right"); // they turn in a rotation mode
    }
    return out;
  },

  hasMeaning(meaning, scene) {
    if (meaning === "pause") return scene.hasAgent;
    if (meaning.startsWith("mode")) {
      if (scene.modes.length < 2) return false;
      const k = /^mode:(\d+)$/.exec(meaning);
      return !k || Number(k[1]) <= scene.modes.length;
    }
    if (meaning === "rotate_cw" || meaning === "rotate_ccw") return scene.se2;
    return true;
  },

  describeMeaning(meaning, scene) {
    const k = /^mode:(\d+)$/.exec(meaning);
    if (k) {
      const dims = scene.modes[Number(k[1]) - 1];
      return dims ? `mode ${k[1]}: ${modeWords(dims)}` : null;
    }
    if (meaning === "pause") return "pause or resume the other robot";
    // In a mode that turns but does not move along x, left and right turn the robot.
    const turns = scene.se2 && scene.modes.some((dims) => dims.includes("theta") && !dims.includes("x"));
    if (turns && meaning === "left") return "move left (turn counter-clockwise in the turn mode)";
    if (turns && meaning === "right") return "move right (turn clockwise in the turn mode)";
    return null;
  },

  progress(scene, snap) {
    if (snap.done) return null;
    if (scene.hasAgent && !scene.hasHuman) {
      if (!snap.started) return "Press an arrow key to start the robot.";
      return snap.paused ? "The robot is paused." : "The robot is on its way to the goal.";
    }
    if (scene.hasAgent && snap.human && snap.human.x === scene.goal.x && snap.human.y === scene.goal.y) {
      return "You are on the goal: wait for the other robot.";
    }
    if (scene.hasAgent && snap.paused) return "The other robot is paused.";
    return null;
  },

  describeEvent(event: WorldEvent) {
    if (event.kind === "blocked" && event.who === "human") {
      switch (event.reason) {
        case "wall":
          return "Blocked: that is the edge of the grid.";
        case "obstacle":
          return "Blocked by an obstacle.";
        case "agent":
          return "Blocked by the other robot.";
        case "mode":
          return "That move is not part of this control mode.";
        default:
          return "Blocked.";
      }
    }
    if (event.kind === "pause") return event.paused ? "The other robot is paused." : "The other robot moves again.";
    return null;
  },

  legend(scene): LegendItem[] {
    const items: LegendItem[] = [];
    if (scene.hasHuman)
      items.push({
        colour: scene.modes.length > 1 ? modeColour(0) : COLOURS.human,
        shape: "circle",
        text: scene.modes.length > 1 ? "your robot (its colour: the control mode)" : "your robot",
      });
    if (scene.hasAgent) items.push({ colour: COLOURS.agent, shape: "diamond", text: "the other (autonomous) robot" });
    items.push({ colour: COLOURS.goal, shape: "ring", text: scene.se2 ? "goal (the arrow: the heading to reach)" : "goal" });
    if (scene.obstacles.length) items.push({ colour: COLOURS.obstacle, shape: "square", text: "obstacle" });
    if (scene.moving.length)
      items.push({ colour: COLOURS.movingObstacle, shape: "square", text: "moving obstacle (the arrow: where it moves)" });
    return items;
  },

  describe(scene, snap) {
    const parts = [`A grid of ${scene.width} by ${scene.height} cells.`];
    const cell = (p: GridPose) =>
      `column ${p.x + 1}, row ${p.y + 1}${p.angle !== null && scene.se2 ? `, facing ${Math.round(p.angle)} degrees` : ""}`;
    if (snap.human) parts.push(`Your robot: ${cell(snap.human)}.`);
    if (snap.agent) parts.push(`The other robot: ${cell(snap.agent)}.`);
    parts.push(`Goal: ${cell(scene.goal)}.`);
    return parts.join(" ");
  },
};
