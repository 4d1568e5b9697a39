/**
 * `robot-arm` (stimuli/worlds/arm_planar.py, `PlanarArm`): RemoteHRI's planar N-link arm with a
 * square hand, in metres (x right, y up from the canvas's bottom-left corner; angles
 * counter-clockwise, 0 upright). Two modes: `joint` (turn the selected joint) and `hand`
 * (move the hand in x and y).
 */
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
  points,
  str,
  type LegendItem,
  type ModeInfo,
  type WorldRenderer,
} from "../../live/renderer";
import type { RobotArmScene, RobotArmSnapshot } from "../../api/types";
import type { JsonObject, WorldEvent } from "../../live/protocol";
import type { WorldBounds } from "../../live/view";

export interface ArmScene {
  side: number;
  walls: RobotArmScene["walls"];
  links: { color: string; width: number }[];
  hand: Pick<RobotArmScene["hand"], "size" | "color" | "chamfer">;
  goal: RobotArmScene["goal"];
  modes: RobotArmScene["modes"];
  modeActions: RobotArmScene["mode_actions"];
  timeLimit: number | null;
}

export interface ArmSnap {
  pins: RobotArmSnapshot["pins"];
  hand: RobotArmSnapshot["hand"];
  mode: number;
  /** The selected joint (0 = base; `links.length` = the wrist). */
  joint: number;
  closeness: number;
  inContact: boolean;
  time: number;
}

const MODE_WORDS: Record<string, string> = { joint: "Rotate joints", hand: "Move hand" };

export function parseArmScene(json: JsonObject): ArmScene {
  const canvas = obj(json, "canvas");
  const hand = obj(json, "hand");
  const goal = obj(json, "goal");
  if (!canvas || !hand || !goal) throw new Error("the arm scene lacks its canvas, hand or goal");
  return {
    side: num(canvas, "width"),
    walls: arr(json, "walls").map((w) => ({ x: num(w, "x"), y: num(w, "y"), width: num(w, "width"), height: num(w, "height") })),
    links: arr(json, "links").map((l) => ({ color: str(l, "color", "gray"), width: num(l, "width", 0.05) })),
    hand: { size: num(hand, "size"), color: str(hand, "color", "pink"), chamfer: num(hand, "chamfer", 0) },
    goal: { x: num(goal, "x"), y: num(goal, "y"), theta: num(goal, "theta", 0), size: num(goal, "size") },
    modes: arr(json, "modes").map((m) => ({
      name: str(m, "name"),
      axes: arr(m, "axes").filter((a): a is string => typeof a === "string"),
    })),
    modeActions: arr(json, "mode_actions").filter((a): a is string => typeof a === "string"),
    timeLimit: optNum(json, "time_limit"),
  };
}

export function parseArmSnap(json: JsonObject): ArmSnap {
  const hand = obj(json, "hand");
  if (!hand) throw new Error("the arm snapshot has no hand");
  return {
    pins: points(arr(json, "pins")),
    hand: { x: num(hand, "x"), y: num(hand, "y"), theta: num(hand, "theta", 0) },
    mode: num(json, "mode", 0),
    joint: num(json, "joint", 0),
    closeness: num(json, "closeness", 0),
    inContact: bool(json, "in_contact"),
    time: num(json, "time", 0),
  };
}

function square(ctx: CanvasRenderingContext2D, x: number, y: number, theta: number, size: number, radius: number): void {
  ctx.save();
  ctx.translate(x, y);
  ctx.rotate(theta);
  ctx.beginPath();
  ctx.roundRect(-size / 2, -size / 2, size, size, radius);
  ctx.restore();
}

export const planarArmRenderer: WorldRenderer<ArmScene, ArmSnap> = {
  scene: parseArmScene,
  snapshot: (json) => parseArmSnap(json),

  bounds(scene): WorldBounds {
    return { x0: 0, y0: 0, width: scene.side, height: scene.side, yUp: true };
  },

  draw(ctx, { scene, prev, next, alpha, view }) {
    clear(ctx, view);
    const u = scene.side;
    ctx.fillStyle = COLOURS.floor;
    ctx.fillRect(0, 0, scene.side, scene.side);
    ctx.fillStyle = "#5f6b78";
    for (const w of scene.walls) ctx.fillRect(w.x, w.y, w.width, w.height);

    // The goal: a square outline where the hand has to go.
    const g = scene.goal;
    square(ctx, g.x, g.y, g.theta, g.size, scene.hand.chamfer);
    ctx.fillStyle = COLOURS.goalFill;
    ctx.fill();
    ctx.strokeStyle = COLOURS.goal;
    ctx.lineWidth = u * 0.006;
    ctx.setLineDash([u * 0.015, u * 0.01]);
    ctx.stroke();
    ctx.setLineDash([]);

    const pins = next.pins.map(([x, y], i) => {
      const p = prev.pins[i];
      return p ? ([lerp(p[0], x, alpha), lerp(p[1], y, alpha)] as [number, number]) : ([x, y] as [number, number]);
    });
    ctx.lineCap = "round";
    scene.links.forEach((link, i) => {
      const a = pins[i];
      const b = pins[i + 1];
      if (!a || !b) return;
      ctx.strokeStyle = "#1d2229";
      ctx.lineWidth = link.width * 1.15;
      ctx.beginPath();
      ctx.moveTo(a[0], a[1]);
      ctx.lineTo(b[0], b[1]);
      ctx.stroke();
      ctx.strokeStyle = link.color;
      ctx.lineWidth = link.width;
      ctx.stroke();
    });

    const hx = lerp(prev.hand.x, next.hand.x, alpha);
    const hy = lerp(prev.hand.y, next.hand.y, alpha);
    const ht = lerpAngle(prev.hand.theta, next.hand.theta, alpha);
    const wrist = pins[pins.length - 1];
    if (wrist) {
      ctx.strokeStyle = "#1d2229";
      ctx.lineWidth = u * 0.012;
      ctx.beginPath();
      ctx.moveTo(wrist[0], wrist[1]);
      ctx.lineTo(hx, hy);
      ctx.stroke();
    }
    square(ctx, hx, hy, ht, scene.hand.size, scene.hand.chamfer);
    ctx.fillStyle = scene.hand.color;
    ctx.fill();
    ctx.strokeStyle = next.inContact ? COLOURS.contact : "#1d2229";
    ctx.lineWidth = u * (next.inContact ? 0.008 : 0.004);
    ctx.stroke();

    // Pins; in joint mode the selected one is ringed in the mode's colour with a turn arrow.
    const jointMode = scene.modes[next.mode]?.name === "joint";
    pins.forEach(([x, y], i) => {
      ctx.fillStyle = "#ffffff";
      ctx.strokeStyle = "#1d2229";
      ctx.lineWidth = u * 0.003;
      ctx.beginPath();
      ctx.arc(x, y, u * 0.008, 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
      if (jointMode && i === next.joint) {
        const colour = modeColour(next.mode);
        ctx.strokeStyle = colour;
        ctx.fillStyle = colour;
        ctx.lineWidth = u * 0.007;
        const r = u * 0.04;
        ctx.beginPath();
        ctx.arc(x, y, r, 0.3, 2 * Math.PI - 0.3);
        ctx.stroke();
        arrow(ctx, x + r * Math.cos(-0.3 - 0.05), y + r * Math.sin(-0.3 - 0.05), x + r * Math.cos(-0.3), y + r * Math.sin(-0.3), u * 0.02);
        label(ctx, view, i === scene.links.length ? "wrist" : `joint ${i + 1}`, x + r * 1.2, y + r * 1.2, u * 0.028, {
          colour,
          align: "left",
        });
      }
    });
    if (!jointMode) {
      const colour = modeColour(next.mode);
      ctx.strokeStyle = colour;
      ctx.fillStyle = colour;
      ctx.lineWidth = u * 0.006;
      const reach = scene.hand.size * 0.9;
      ctx.globalAlpha = 0.8;
      arrow(ctx, hx - reach, hy, hx + reach, hy, u * 0.02, true);
      arrow(ctx, hx, hy - reach, hx, hy + reach, u * 0.02, true);
      ctx.globalAlpha = 1;
    }
  },

  mode(scene, snap): ModeInfo | null {
    const mode = scene.modes[snap.mode];
    if (!mode) return null;
    return { index: snap.mode, count: scene.modes.length, label: MODE_WORDS[mode.name] ?? mode.name };
  },

  activeMeanings(scene, snap) {
    const out = new Set<string>(["mode_next", "mode_prev", "mode:0", "mode:1"]);
    const mode = scene.modes[snap.mode];
    for (const axis of mode?.axes ?? []) out.add(`+${axis}`).add(`-${axis}`);
    if (mode?.name === "joint") out.add("joint_next").add("joint_prev");
    return out;
  },

  hasMeaning(meaning, scene) {
    if (meaning.startsWith("mode")) return scene.modeActions.length === 0 || scene.modeActions.includes(meaning);
    return true;
  },

  describeMeaning(meaning, scene) {
    switch (meaning) {
      case "+joint":
        return "turn the selected joint counter-clockwise";
      case "-joint":
        return "turn the selected joint clockwise";
      case "+x":
        return "move the hand right";
      case "-x":
        return "move the hand left";
      case "+y":
        return "move the hand up";
      case "-y":
        return "move the hand down";
      case "joint_next":
        return "select the next joint (towards the hand)";
      case "joint_prev":
        return "select the previous joint (towards the base)";
      default: {
        const k = /^mode:(\d+)$/.exec(meaning);
        const name = k ? scene.modes[Number(k[1])]?.name : undefined;
        return name ? `mode: ${MODE_WORDS[name] ?? name}` : null;
      }
    }
  },

  progress(scene, snap) {
    if (scene.modes[snap.mode]?.name === "joint")
      return `Selected: ${snap.joint === scene.links.length ? "the wrist" : `joint ${snap.joint + 1} of ${scene.links.length}`}.`;
    return null;
  },

  timeLeft(scene, snap) {
    return scene.timeLimit === null ? null : scene.timeLimit - snap.time;
  },

  describeEvent(event: WorldEvent) {
    if (event.kind === "blocked") return "The arm cannot go further that way.";
    return null;
  },

  legend(scene): LegendItem[] {
    return [
      { colour: scene.hand.color, shape: "square", text: "the hand" },
      { colour: COLOURS.goal, shape: "ring", text: "goal: bring the hand onto the dashed square" },
      { colour: "#5f6b78", shape: "square", text: "wall" },
    ];
  },

  describe(scene, snap) {
    const pct = (v: number) => Math.round((100 * v) / scene.side);
    return `A planar robot arm of ${scene.links.length} links. The hand is ${pct(snap.hand.x)}% from the left and ${pct(snap.hand.y)}% up; the goal is ${pct(scene.goal.x)}% from the left and ${pct(scene.goal.y)}% up.`;
  },
};
