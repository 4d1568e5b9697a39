import { describe, expect, it } from "vitest";
import { WorldView } from "../../live/view";
import { DISTANCE_PER_EXTENT, frustumFor, workspaceCamera, workspaceExtent, workspaceImageBounds } from "./framing";
import { norm, sub, type Vec3 } from "./camera";

const UNIT_BOX = { min: [-0.5, -0.5, 0] as Vec3, max: [0.5, 0.5, 1] as Vec3 };

describe("the 6-DoF view's framing", () => {
  it("stands the camera in front of the robot's right side, from the workspace box alone", () => {
    expect(workspaceExtent(UNIT_BOX)).toBe(1);
    const camera = workspaceCamera(UNIT_BOX);
    // Aim: the box centre, 4 % of the extent forward, at 31 % of the top.
    expect(camera.target[0]).toBeCloseTo(0.04, 9);
    expect(camera.target[1]).toBeCloseTo(0, 9);
    expect(camera.target[2]).toBeCloseTo(0.31, 9);
    // Eye: 1.75 m away at azimuth 18°, elevation 24°:
    // (0.04 - 1.75 sin 18° cos 24°, -1.75 cos 18° cos 24°, 0.31 + 1.75 sin 24°).
    expect(camera.eye[0]).toBeCloseTo(-0.45403, 4);
    expect(camera.eye[1]).toBeCloseTo(-1.52046, 4);
    expect(camera.eye[2]).toBeCloseTo(1.02179, 4);
    expect(norm(sub(camera.eye, camera.target))).toBeCloseTo(DISTANCE_PER_EXTENT, 9);
  });

  it("the workspace's height counts from the table, and the largest side sets the distance", () => {
    expect(workspaceExtent({ min: [-0.6, -0.6, 0.03], max: [0.6, 0.6, 0.9] })).toBeCloseTo(1.2, 9);
    expect(workspaceExtent({ min: [0, 0, 0.5], max: [0.4, 0.4, 1.5] })).toBeCloseTo(1.5, 9);
    const camera = workspaceCamera({ min: [-0.6, -0.6, 0.03], max: [0.6, 0.6, 0.9] });
    expect(norm(sub(camera.eye, camera.target))).toBeCloseTo(2.1, 9);
  });

  it("frames a workspace twice the size exactly alike (the picture depends on the box's shape only)", () => {
    const small = workspaceImageBounds(workspaceCamera(UNIT_BOX), UNIT_BOX);
    const twice = { min: UNIT_BOX.min.map((v) => 2 * v) as Vec3, max: UNIT_BOX.max.map((v) => 2 * v) as Vec3 };
    const large = workspaceImageBounds(workspaceCamera(twice), twice);
    for (const key of ["x0", "y0", "width", "height"] as const) expect(large[key]).toBeCloseTo(small[key], 9);
    expect(small.yUp).toBe(true);
  });

  it("holds the projected table and box with a margin", () => {
    const camera = workspaceCamera(UNIT_BOX);
    const b = workspaceImageBounds(camera, UNIT_BOX);
    for (const x of [-0.5, 0.5]) {
      for (const y of [-0.5, 0.5]) {
        for (const z of [0, 1]) {
          const p = camera.project([x, y, z]);
          expect(p.x).toBeGreaterThan(b.x0);
          expect(p.x).toBeLessThan(b.x0 + b.width);
          expect(p.y).toBeGreaterThan(b.y0);
          expect(p.y).toBeLessThan(b.y0 + b.height);
        }
      }
    }
  });

  it("puts the canvas's edges on the near plane, letterboxing included", () => {
    const bounds = { x0: -1, y0: -0.5, width: 2, height: 1, yUp: true };
    // The canvas has the bounds' aspect ratio: its edges are the bounds' edges, times `near`.
    expect(frustumFor(new WorldView(bounds, { width: 400, height: 200 }), 0.1, 10)).toEqual({
      left: -0.1,
      right: 0.1,
      top: 0.05,
      bottom: -0.05,
      near: 0.1,
      far: 10,
    });
    // A square canvas: scale 200 px per unit, 100 px of room above and below -> y from -1 to 1.
    const square = frustumFor(new WorldView(bounds, { width: 400, height: 400 }, 2), 0.1, 10);
    expect(square.left).toBeCloseTo(-0.1, 12);
    expect(square.right).toBeCloseTo(0.1, 12);
    expect(square.top).toBeCloseTo(0.1, 12);
    expect(square.bottom).toBeCloseTo(-0.1, 12);
  });
});
