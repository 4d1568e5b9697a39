import { describe, expect, it } from "vitest";
import worlds from "../../test/worlds.json";
import type { JsonObject } from "../../live/protocol";
import { halfExtreme, halfOutline, haloOf, HALO_WIDTH } from "./arm6Halo";
import { parseArm6Scene } from "./arm6Scene";

const sample = (worlds as unknown as Record<string, { scene: JsonObject }>)["robot-arm-6dof"]!;
const scene = parseArm6Scene(sample.scene);

describe("the inferred goal's halo in the 6-DoF view", () => {
  it("rings each object at its centre's height, clear of its outline, in metres", () => {
    for (const goal of scene.goals) {
      const halo = haloOf(goal, scene.camera.eye);
      expect(halo.centre).toEqual(goal.position);
      expect(halo.outer - halo.inner).toBeCloseTo(HALO_WIDTH, 12);
      expect(halo.inner).toBeGreaterThan(Math.max(goal.size[0], goal.size[1]) / 2);
      for (const p of halfOutline(halo, "front")) {
        expect(p[2]).toBe(goal.position[2]);
        const r = Math.hypot(p[0] - goal.position[0], p[1] - goal.position[1]);
        expect(r).toBeGreaterThan(halo.inner - 1e-9);
        expect(r).toBeLessThan(halo.outer + 1e-9);
      }
    }
  });

  it("splits it into the half in front of the object and the half behind it, as the camera sees them", () => {
    for (const goal of scene.goals) {
      const halo = haloOf(goal, scene.camera.eye);
      const centre = scene.camera.project(goal.position).depth;
      expect(scene.camera.project(halfExtreme(halo, "front")).depth).toBeLessThan(centre);
      expect(scene.camera.project(halfExtreme(halo, "back")).depth).toBeGreaterThan(centre);
    }
  });
});
