import { describe, expect, it } from "vitest";
import { cross } from "./camera";
import { AXIS_GIZMOS, arcBasis, CONTROL_AXES, modeGizmos, showsAxis } from "./modeAxes";

describe("the mode's axes at the hand", () => {
  it("arrows for a translation mode, arcs for a rotation mode", () => {
    expect(modeGizmos(["x", "y", "z"]).map((g) => [g.axis, g.kind])).toEqual([
      ["x", "translate"],
      ["y", "translate"],
      ["z", "translate"],
    ]);
    expect(modeGizmos(["roll", "pitch", "yaw"]).map((g) => g.kind)).toEqual(["rotate", "rotate", "rotate"]);
    expect(modeGizmos(["yaw"])[0]?.direction).toEqual([0, 0, 1]);
  });

  it("a mixed mode shows both, in a fixed order; unknown axes show nothing", () => {
    expect(modeGizmos(["yaw", "z", "grip"]).map((g) => g.axis)).toEqual(["z", "yaw"]);
    expect(modeGizmos([])).toEqual([]);
    expect(showsAxis(["x", "pitch"], "pitch")).toBe(true);
    expect(showsAxis(["x", "pitch"], "roll")).toBe(false);
  });

  it("each arc runs counter-clockwise seen from its axis's tip (the + turn)", () => {
    expect(arcBasis([0, 0, 1])).toEqual([
      [0, 1, 0],
      [-1, 0, 0],
    ]);
    expect(arcBasis([1, 0, 0])).toEqual([
      [0, -1, 0],
      [0, 0, -1],
    ]);
    for (const axis of CONTROL_AXES) {
      const dir = AXIS_GIZMOS[axis].direction;
      const [u, v] = arcBasis(dir);
      const n = cross(u, v);
      for (let i = 0; i < 3; i += 1) expect(n[i]).toBeCloseTo(dir[i] as number, 12);
    }
  });
});
