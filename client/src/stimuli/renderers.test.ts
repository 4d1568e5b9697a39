import { describe, expect, it } from "vitest";
import worlds from "../test/worlds.json";
import type { JsonObject } from "../live/protocol";
import type { WorldRenderer } from "../live/renderer";
import { canvasSize, WorldView } from "../live/view";
import { diffDriveRenderer } from "./continuous-world/diffDriveRenderer";
import { gridRenderer, modeWords } from "./grid-world/gridRenderer";
import { pointRobotRenderer } from "./point-robot-modes/pointRobotRenderer";
import { planarArmRenderer } from "./robot-arm/planarArmRenderer";
import { arm6Renderer } from "./robot-arm-6dof/arm6Renderer";
import { axes, Camera, nlerp, orbitCamera, rotate } from "./robot-arm-6dof/camera";
import type { ShownAssistance } from "../live/assistance";
import { ASSISTANCE_COLOUR } from "../live/assistanceLook";

/**
 * A 2-D context that records every call and fails on a number that is not finite (a NaN
 * coordinate draws nothing and would go unnoticed in a browser).
 */
function recordingContext(width = 600, height = 400) {
  const calls: string[] = [];
  /** Every call with its arguments, and every style set (`set:fillStyle`, value). */
  const log: { key: string; args: unknown[] }[] = [];
  const canvas = { width, height };
  const target: Record<string | symbol, unknown> = { canvas };
  const ctx = new Proxy(target, {
    get(t, key) {
      if (key in t) return t[key];
      return (...args: unknown[]) => {
        for (const a of args) if (typeof a === "number" && !Number.isFinite(a)) throw new Error(`${String(key)} got ${a}`);
        calls.push(String(key));
        log.push({ key: String(key), args });
      };
    },
    set(t, key, value) {
      if (typeof value === "number" && !Number.isFinite(value)) throw new Error(`${String(key)} = ${value}`);
      t[key] = value;
      log.push({ key: `set:${String(key)}`, args: [value] });
      return true;
    },
  });
  return { ctx: ctx as unknown as CanvasRenderingContext2D, calls, log };
}

type Sample = { scene: JsonObject; snapshots: JsonObject[] };
const samples = worlds as unknown as Record<string, Sample>;

const RENDERERS: [string, WorldRenderer<unknown, unknown>][] = [
  ["grid-world-se2-modes", gridRenderer as WorldRenderer<unknown, unknown>],
  ["point-robot-modes", pointRobotRenderer as WorldRenderer<unknown, unknown>],
  ["continuous-world-dynamic", diffDriveRenderer as WorldRenderer<unknown, unknown>],
  ["robot-arm", planarArmRenderer as WorldRenderer<unknown, unknown>],
  ["robot-arm-6dof", arm6Renderer as WorldRenderer<unknown, unknown>],
];

describe.each(RENDERERS)("the %s renderer", (kind, renderer) => {
  const sample = samples[kind] as Sample;
  const scene = renderer.scene(sample.scene);
  const [a, b] = sample.snapshots.map((s) => renderer.snapshot(s, scene));

  it("reads the server's scene and snapshots and draws them at any size", () => {
    const bounds = renderer.bounds(scene);
    expect(bounds.width).toBeGreaterThan(0);
    expect(bounds.height).toBeGreaterThan(0);
    for (const width of [320, 1400]) {
      const size = canvasSize(bounds, width, 900);
      const { ctx, calls } = recordingContext(size.width * 2, size.height * 2);
      for (const alpha of [0, 0.5, 1]) renderer.draw(ctx, { scene, prev: a, next: b, alpha, view: new WorldView(bounds, size, 2) });
      expect(calls.length).toBeGreaterThan(10);
    }
    expect(renderer.describe(scene, b).length).toBeGreaterThan(10);
  });

  it("refuses JSON it cannot draw", () => {
    expect(() => renderer.scene({})).toThrow();
  });
});

describe("renderer details", () => {
  it("grid: mode names and the keys that work in a mode", () => {
    expect(modeWords(["x"])).toBe("left / right");
    expect(modeWords(["theta"])).toBe("turn");
    const scene = gridRenderer.scene(samples["grid-world-se2-modes"]!.scene);
    const snap = gridRenderer.snapshot(samples["grid-world-se2-modes"]!.snapshots[0]!, scene);
    expect(gridRenderer.mode?.(scene, snap)).toEqual({ index: 0, count: 3, label: "left / right" });
    const active = gridRenderer.activeMeanings?.(scene, snap);
    expect(active?.has("right")).toBe(true);
    expect(active?.has("up")).toBe(false);
    expect(gridRenderer.hasMeaning?.("mode:4", scene)).toBe(false);
    expect(gridRenderer.hasMeaning?.("mode:3", scene)).toBe(true);
  });

  it("point robot: the mode's name, turn locations, time left", () => {
    const s = samples["point-robot-modes"]!;
    const scene = pointRobotRenderer.scene(s.scene);
    const snap = pointRobotRenderer.snapshot(s.snapshots[1]!, scene);
    expect(pointRobotRenderer.mode?.(scene, snap)).toEqual({ index: 0, count: 3, label: "Horizontal" });
    expect(pointRobotRenderer.progress?.(scene, snap)).toMatch(/0 of 1/);
    expect(pointRobotRenderer.timeLeft?.(scene, snap)).toBeCloseTo(50 - 10 / 60, 6);
    expect(pointRobotRenderer.bounds(scene).yUp).toBe(true);
  });

  it("differential drive: a heading of -90 degrees faces up on screen", () => {
    const s = samples["continuous-world-dynamic"]!;
    const scene = diffDriveRenderer.scene(s.scene);
    const snap = diffDriveRenderer.snapshot(s.snapshots[0]!, scene);
    expect(snap.human?.angle).toBe(-90);
    // forward is (cos a, -sin a) in the y-up frame: (0, 1), up.
    const a = ((snap.human?.angle ?? 0) * Math.PI) / 180;
    expect(Math.cos(-a)).toBeCloseTo(0, 9);
    expect(Math.sin(-a)).toBeCloseTo(1, 9);
    expect(scene.obstacles.map((o) => o.moving)).toEqual([false, true]);
  });
});

describe("the 6-DoF camera", () => {
  it("puts +x to the right, +z up and +y away from the viewer", () => {
    const cam = orbitCamera([0, 0, 0.3], 2, 0, 20);
    const o = cam.project([0, 0, 0.3]);
    expect(o.x).toBeCloseTo(0, 9);
    expect(o.y).toBeCloseTo(0, 9);
    expect(cam.project([0.1, 0, 0.3]).x).toBeGreaterThan(0);
    expect(cam.project([0, 0, 0.4]).y).toBeGreaterThan(0);
    expect(cam.project([0, 0.1, 0.3]).depth).toBeGreaterThan(o.depth);
  });

  it("projects with perspective: farther is smaller", () => {
    const cam = new Camera([0, -2, 0], [0, 0, 0]);
    expect(cam.project([0, 0, 0]).scale).toBeCloseTo(0.5, 9);
    expect(cam.project([0, 2, 0]).scale).toBeCloseTo(0.25, 9);
  });

  it("turns vectors by quaternions", () => {
    const aboutY90: [number, number, number, number] = [Math.SQRT1_2, 0, Math.SQRT1_2, 0];
    const z = rotate(aboutY90, [0, 0, 1]);
    expect(z[0]).toBeCloseTo(1, 9); // the 6-DoF's "side grasp": the hand points forward
    expect(axes(aboutY90)[2][2]).toBeCloseTo(0, 9);
    const half = nlerp([1, 0, 0, 0], aboutY90, 0.5);
    expect(Math.hypot(...half)).toBeCloseTo(1, 9);
  });
});

describe("the inferred goal's mark (shared control)", () => {
  const ASSISTED: [string, WorldRenderer<unknown, unknown>][] = [
    ["point-robot-modes", pointRobotRenderer as WorldRenderer<unknown, unknown>],
    ["robot-arm-6dof", arm6Renderer as WorldRenderer<unknown, unknown>],
  ];
  const assistance: ShownAssistance = { belief: [0.2, 0.8], inferredGoal: 1, alpha: 0.5, interface: null, turn: null };

  function drawn(kind: string, renderer: WorldRenderer<unknown, unknown>, width: number, extra: { assistance?: ShownAssistance | null }) {
    const sample = samples[kind] as Sample;
    const scene = renderer.scene(sample.scene);
    const [a, b] = sample.snapshots.map((s) => renderer.snapshot(s, scene));
    const bounds = renderer.bounds(scene);
    const size = canvasSize(bounds, width, 900);
    const { ctx, log } = recordingContext(size.width, size.height);
    renderer.draw(ctx, { scene, prev: a, next: b, alpha: 0.5, view: new WorldView(bounds, size, 1), ...extra });
    return log;
  }

  it.each(ASSISTED)("%s: drawn in the assistance colour with shared control only", (kind, renderer) => {
    const plain = drawn(kind, renderer, 600, {});
    expect(drawn(kind, renderer, 600, { assistance: null })).toEqual(plain);
    expect(plain.some((c) => c.key.startsWith("set:") && c.args[0] === ASSISTANCE_COLOUR)).toBe(false);
    const marked = drawn(kind, renderer, 600, { assistance });
    expect(marked.some((c) => c.key.startsWith("set:") && c.args[0] === ASSISTANCE_COLOUR)).toBe(true);
    expect(marked.length).toBeGreaterThan(plain.length);
  });

  it("point robot: a ring round g* of one size in world units, whatever the canvas", () => {
    const scene = pointRobotRenderer.scene(samples["point-robot-modes"]!.scene);
    const goal = scene.goals[1]!;
    const rings = [320, 1400].map((width) =>
      drawn("point-robot-modes", pointRobotRenderer as WorldRenderer<unknown, unknown>, width, { assistance })
        .filter((c) => c.key === "arc" && c.args[0] === goal.x && c.args[1] === goal.y)
        .map((c) => c.args[2] as number),
    );
    expect(rings[0]).toEqual(rings[1]);
    expect(Math.max(...(rings[0] as number[]))).toBeGreaterThan(scene.positionThreshold);
  });
});
