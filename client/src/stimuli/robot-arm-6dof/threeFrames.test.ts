import { Matrix4, Quaternion, Vector3 } from "three";
import { describe, expect, it } from "vitest";
import type { Quat, Vec3 } from "./camera";
import { poseMatrix, quaternionOf, segmentMatrix, SIM_TO_THREE, threePoseMatrix, toThree, uprightMatrix } from "./threeFrames";

const H = Math.SQRT1_2;

function expectVector(v: Vector3, expected: Vec3, digits = 9) {
  expect(v.x).toBeCloseTo(expected[0], digits);
  expect(v.y).toBeCloseTo(expected[1], digits);
  expect(v.z).toBeCloseTo(expected[2], digits);
}

/** The matrix's columns: its frame's x, y and z axes and its origin. */
function columns(m: Matrix4): [Vector3, Vector3, Vector3, Vector3] {
  const x = new Vector3();
  const y = new Vector3();
  const z = new Vector3();
  m.extractBasis(x, y, z);
  return [x, y, z, new Vector3().setFromMatrixPosition(m)];
}

describe("the simulation's frame in three.js", () => {
  it("turns z up into y up: (x, y, z) -> (x, z, -y), a rotation", () => {
    expectVector(toThree([1, 2, 3], new Vector3()), [1, 3, -2]);
    expectVector(new Vector3(0, 0, 1).applyMatrix4(SIM_TO_THREE), [0, 1, 0]); // up is up
    expectVector(new Vector3(0, 1, 0).applyMatrix4(SIM_TO_THREE), [0, 0, -1]); // the robot's left goes away from three's default viewer
    expectVector(new Vector3(1, 0, 0).applyMatrix4(SIM_TO_THREE), [1, 0, 0]);
    expect(SIM_TO_THREE.determinant()).toBeCloseTo(1, 12);
    expectVector(new Vector3(1, 2, 3).applyMatrix4(SIM_TO_THREE), [1, 3, -2]);
  });

  it("reads quaternions as [w, x, y, z]", () => {
    const q = quaternionOf([0.1, 0.2, 0.3, 0.4], new Quaternion());
    expect([q.x, q.y, q.z, q.w]).toEqual([0.2, 0.3, 0.4, 0.1]);
  });

  it("places a pose: no turn at (1, 2, 3)", () => {
    const [x, y, z, origin] = columns(threePoseMatrix([1, 2, 3], [1, 0, 0, 0], new Matrix4()));
    expectVector(origin, [1, 3, -2]);
    expectVector(x, [1, 0, 0]);
    expectVector(y, [0, 0, -1]);
    expectVector(z, [0, 1, 0]);
  });

  it("places the side grasp (a quarter turn about y): the hand points forward, its x down", () => {
    const sideGrasp: Quat = [H, 0, H, 0];
    const sim = columns(poseMatrix([0.4, 0, 0.3], sideGrasp, new Matrix4()));
    expectVector(sim[2], [1, 0, 0]); // hand z along the simulation's x
    expectVector(sim[0], [0, 0, -1]); // hand x down
    const [x, y, z, origin] = columns(threePoseMatrix([0.4, 0, 0.3], sideGrasp, new Matrix4()));
    expectVector(origin, [0.4, 0.3, 0]);
    expectVector(z, [1, 0, 0]);
    expectVector(x, [0, -1, 0]); // down in three.js is -y
    expectVector(y, [0, 0, -1]);
  });

  it("places a yaw of 90° (about z): the frame's x points to the robot's left, which is -z in three.js", () => {
    const [x, y, z] = columns(threePoseMatrix([0, 0, 0], [H, 0, 0, H], new Matrix4()));
    expectVector(x, [0, 0, -1]);
    expectVector(y, [-1, 0, 0]);
    expectVector(z, [0, 1, 0]);
  });

  it("lays the unit rod from a to b with the radius", () => {
    const m = new Matrix4();
    expect(segmentMatrix([0, 0, 0.1], [0.3, 0, 0.1], 0.02, m)).toBeCloseTo(0.3, 12);
    expectVector(new Vector3(0, 0, 0).applyMatrix4(m), [0, 0, 0.1]);
    expectVector(new Vector3(0, 0, 1).applyMatrix4(m), [0.3, 0, 0.1]);
    expectVector(new Vector3(0, 0, 0.5).applyMatrix4(m), [0.15, 0, 0.1]);
    // The rim: 0.02 from the axis, square to it.
    const rim = new Vector3(1, 0, 0).applyMatrix4(m).sub(new Vector3(0, 0, 0.1));
    expect(rim.length()).toBeCloseTo(0.02, 12);
    expect(rim.x).toBeCloseTo(0, 12);
    // Straight down works too (the antiparallel case).
    segmentMatrix([0, 0, 1], [0, 0, 0], 0.01, m);
    expectVector(new Vector3(0, 0, 1).applyMatrix4(m), [0, 0, 0]);
    expect(segmentMatrix([1, 2, 3], [1, 2, 3], 0.01, m)).toBe(0);
  });

  it("stands a unit shape upright, sized and centred", () => {
    const m = uprightMatrix([0.3, -0.2, 0.12], [0.1, 0.2, 0.08], new Matrix4());
    expectVector(new Vector3(0.5, 0.5, 0.5).applyMatrix4(m), [0.35, -0.1, 0.16]);
    expectVector(new Vector3(-0.5, -0.5, -0.5).applyMatrix4(m), [0.25, -0.3, 0.08]);
  });
});
