import { Vector3 } from "three";
import { describe, expect, it } from "vitest";
import worlds from "../../test/worlds.json";
import type { JsonObject } from "../../live/protocol";
import { canvasSize, WorldView } from "../../live/view";
import type { Vec3 } from "./camera";
import { parseArm6Scene } from "./arm6Scene";
import { applyFrustum, viewCamera } from "./arm6WebGL";
import { frustumFor, workspaceImageBounds } from "./framing";
import { toThree } from "./threeFrames";

const sample = (worlds as unknown as Record<string, { scene: JsonObject }>)["robot-arm-6dof"]!;
const scene = parseArm6Scene(sample.scene);

describe("the WebGL camera", () => {
  it("puts every point where the 2-D drawing puts it, at any canvas size", () => {
    const bounds = workspaceImageBounds(scene.camera, scene.workspace);
    const points: Vec3[] = [scene.camera.target, [0, 0, 0], [0.6, -0.6, 0], [-0.6, 0.6, 0.9], [0.42, 0.18, 0.12]];
    for (const [width, maxHeight] of [
      [1100, 2000],
      [320, 900],
      [1600, 300],
    ] as const) {
      const size = canvasSize(bounds, width, maxHeight);
      const view = new WorldView(bounds, size, 2);
      const camera = viewCamera(scene);
      applyFrustum(camera, frustumFor(view, 0.1, 10));
      for (const p of points) {
        const ndc = toThree(p, new Vector3()).project(camera);
        const flat = scene.camera.project(p);
        const [cssX, cssY] = view.toCss(flat.x, flat.y);
        expect(((ndc.x + 1) / 2) * size.width).toBeCloseTo(cssX, 6);
        expect(((1 - ndc.y) / 2) * size.height).toBeCloseTo(cssY, 6);
        expect(Math.abs(ndc.z)).toBeLessThan(1); // between the near and far planes
      }
    }
  });

  it("looks with the simulation's z up on screen", () => {
    const camera = viewCamera(scene);
    expect(camera.up.toArray()).toEqual([0, 1, 0]);
    const up = new Vector3(0, 1, 0).applyQuaternion(camera.quaternion);
    expect(up.y).toBeGreaterThan(0.9); // the camera is tilted down a little, not rolled
  });
});
