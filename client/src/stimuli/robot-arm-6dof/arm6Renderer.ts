/**
 * `robot-arm-6dof` (stimuli/worlds/arm_6dof.py, `Arm6Dof`): a 6-joint arm on a table reaching for
 * goal objects, in 3-D. The camera looks from in front of the robot's right side: x (forward
 * for the robot) is to the right on screen, y (the robot's left) away from the viewer, z up.
 * The picture is three.js (WebGL), loaded on demand so that trials without this arm do not
 * download it; without WebGL (and while it loads) the same picture is drawn in perspective
 * on the 2-D canvas.
 */
import { COLOURS, type LegendItem, type ModeInfo, type WorldRenderer } from "../../live/renderer";
import type { WorldBounds } from "../../live/view";
import { drawArm6Canvas2d } from "./arm6Canvas2d";
import { HAND_COLOUR, TRIAD_COLOURS } from "./arm6Look";
import { parseArm6Scene, parseArm6Snap, type Arm6Scene, type Arm6Snap } from "./arm6Scene";
import { workspaceImageBounds } from "./framing";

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
    return workspaceImageBounds(scene.camera, scene.workspace);
  },

  draw: drawArm6Canvas2d,

  async painter(ctx, scene) {
    const { createWebGLPainter } = await import("./arm6WebGL");
    return createWebGLPainter(ctx, scene);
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
      { colour: HAND_COLOUR, shape: "square", text: "the robot's hand (its fingers)" },
      { colour: COLOURS.goal, shape: "ring", text: "pale green fingers: where and how the hand must be to take an object" },
      {
        colour: TRIAD_COLOURS[0],
        shape: "triangle",
        text: "red, green and blue arrows: how the hand is turned; turn it until they match the arrows at the object",
      },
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
