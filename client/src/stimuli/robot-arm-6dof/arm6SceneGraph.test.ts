import { Matrix4, Mesh, type BufferGeometry, type Material } from "three";
import { describe, expect, it } from "vitest";
import worlds from "../../test/worlds.json";
import type { JsonObject } from "../../live/protocol";
import { lerpPose, parseArm6Scene, parseArm6Snap, type Arm6Snap } from "./arm6Scene";
import { Arm6SceneGraph } from "./arm6SceneGraph";
import { threePoseMatrix } from "./threeFrames";

const sample = (worlds as unknown as Record<string, { scene: JsonObject; snapshots: JsonObject[] }>)["robot-arm-6dof"]!;
const scene = parseArm6Scene(sample.scene);
const [first, second] = sample.snapshots.map((s) => parseArm6Snap(s)) as [Arm6Snap, Arm6Snap];

function built() {
  const graph = new Arm6SceneGraph(scene);
  const pose = lerpPose(first, second, 0.5);
  return { graph, pose };
}

describe("the 6-DoF scene graph", () => {
  it("puts the hand at the frame's pose, in three.js's y-up world", () => {
    const { graph, pose } = built();
    graph.update(pose, second);
    graph.scene.updateMatrixWorld();
    const expected = threePoseMatrix(pose.hand, pose.orientation, new Matrix4());
    graph.scene.getObjectByName("hand")!.matrixWorld.elements.forEach((v, i) => expect(v).toBeCloseTo(expected.elements[i] as number, 9));
    graph.dispose();
  });

  it("shows the arrows of a translation mode and the arcs of a rotation mode, nothing else", () => {
    const { graph, pose } = built();
    const shown = (axis: string) => graph.scene.getObjectByName(`mode-axis:${axis}`)?.visible;
    graph.update(pose, first);
    expect(["x", "y", "z", "roll", "pitch", "yaw"].map(shown)).toEqual([true, true, true, false, false, false]);
    graph.update(pose, { ...first, mode: 1, modeAxes: ["roll", "pitch", "yaw"] });
    expect(["x", "y", "z", "roll", "pitch", "yaw"].map(shown)).toEqual([false, false, false, true, true, true]);
    graph.dispose();
  });

  it("lights the goal's ball once the fingertips are within the threshold", () => {
    const { graph, pose } = built();
    const balls = () => [0, 1].map((i) => ((graph.scene.getObjectByName(`threshold:${i}`) as Mesh).material as Material).opacity);
    graph.update(pose, first);
    const far = balls();
    expect(far).toHaveLength(2);
    graph.update(pose, {
      ...first,
      errors: [
        [0.01, 0.5],
        [0.3, 1],
      ],
    });
    const near = balls();
    expect(near[0]).toBeGreaterThan(far[0] as number);
    expect(near[1]).toBe(far[1]);
    graph.dispose();
  });

  it("shows the halo round the inferred goal only, the stronger the surer, its near half after the objects", () => {
    const { graph, pose } = built();
    const halves = (i: number) => ["back", "front"].map((half) => graph.scene.getObjectByName(`halo:${i}:${half}`) as Mesh);
    const shown = () => [0, 1].map((i) => halves(i).every((m) => m.visible));
    graph.update(pose, first);
    expect(shown()).toEqual([false, false]); // no shared control
    graph.update(pose, first, { belief: [0.4, 0.6], inferredGoal: 1, alpha: 0, interface: null, turn: null });
    expect(shown()).toEqual([false, true]);
    const material = halves(1)[0]!.material as Material;
    const unsure = material.opacity;
    graph.update(pose, first, { belief: [0.05, 0.95], inferredGoal: 1, alpha: 0.6, interface: null, turn: null });
    expect(material.opacity).toBeGreaterThan(unsure);
    graph.update(pose, first, { belief: [0.9, 0.1], inferredGoal: 0, alpha: 0.6, interface: null, turn: null });
    expect(shown()).toEqual([true, false]);
    const [back, front] = halves(0) as [Mesh, Mesh];
    // The threshold ball is drawn last of what is at and in the object.
    const ball = graph.scene.getObjectByName("threshold:0") as Mesh;
    expect(back.renderOrder).toBeLessThan(ball.renderOrder);
    expect(front.renderOrder).toBeGreaterThan(ball.renderOrder);
    graph.update(pose, first, null);
    expect(shown()).toEqual([false, false]);
    graph.dispose();
  });

  it("disposes every geometry and material it made", () => {
    const { graph, pose } = built();
    graph.update(pose, second);
    const geometries = new Set<BufferGeometry>();
    const materials = new Set<Material>();
    graph.scene.traverse((o) => {
      if (o instanceof Mesh) {
        geometries.add(o.geometry as BufferGeometry);
        materials.add(o.material as Material);
      }
    });
    let disposed = 0;
    for (const thing of [...geometries, ...materials]) thing.addEventListener("dispose", () => (disposed += 1));
    graph.dispose();
    expect(geometries.size).toBeGreaterThan(5);
    expect(disposed).toBe(geometries.size + materials.size);
    expect(graph.scene.children).toHaveLength(0);
  });
});
