/**
 * The 6-DoF world as a three.js scene graph: built once from the scene JSON, moved to each
 * frame's pose by `update` (which allocates nothing), disposed with the trial. It shows what
 * the 2-D drawing shows: table with a 10 cm grid, shadows and a plumb line from the
 * fingertips, the arm, the hand, the objects with a ghost hand where and how the hand must
 * be, and at the hand the arrows and arcs of the active mode; in addition the workspace box,
 * orientation triads at the hand and at each object, and a ball at each object that lights
 * up once the fingertips are close enough. With shared control, the halo round the inferred
 * goal's object (arm6Halo.ts).
 */
import {
  AmbientLight,
  Color,
  DirectionalLight,
  DoubleSide,
  Group,
  HemisphereLight,
  InstancedMesh,
  Light,
  Matrix4,
  Mesh,
  Quaternion,
  RingGeometry,
  Scene,
  Vector3,
  type Material,
  type MeshBasicMaterial,
  type MeshStandardMaterial,
} from "three";
import type { ShownAssistance } from "../../live/assistance";
import { ASSISTANCE_COLOUR, inferredGoalOpacity } from "../../live/assistanceLook";
import { COLOURS, modeColour } from "../../live/renderer";
import type { Vec3 } from "./camera";
import {
  GHOST_OPACITY,
  GIZMO_OPACITY,
  GOAL_OPACITY,
  GRID_COLOUR,
  GRID_STEP,
  HAND_COLOUR,
  PEDESTAL_COLOUR,
  PLUMB_COLOUR,
  PLUMB_OPACITY,
  TABLE_COLOUR,
  WORKSPACE_EDGE_COLOUR,
  WRIST_SETBACK,
} from "./arm6Look";
import { halfStart, haloOf, type HaloHalf } from "./arm6Halo";
import { flat, gizmo, gridGeometry, hand, manual, makeShapes, Owned, rodMesh, solid, triad, type Shapes } from "./arm6Meshes";
import type { Arm6Pose, Arm6Scene, Arm6Snap, Goal6 } from "./arm6Scene";
import { workspaceExtent } from "./framing";
import { AXIS_GIZMOS, CONTROL_AXES, showsAxis, type ControlAxis } from "./modeAxes";
import { poseMatrix, quaternionOf, segmentMatrix, SIM_TO_THREE, uprightMatrix } from "./threeFrames";

/** The threshold ball's opacity: far from the goal, and with the fingertips inside it. */
const THRESHOLD_OPACITY = { far: 0.14, inside: 0.5 };
/** Draw order among the see-through things: the objects, then what lies inside them. */
const GOAL_ORDER = 1;
const INSIDE_GOAL_ORDER = 2;
/** The halves of the inferred goal's halo: the far one before the objects, the near one after. */
const HALO_ORDER: Record<HaloHalf, number> = { back: 0, front: INSIDE_GOAL_ORDER + 1 };
const HALO_SEGMENTS = 32;

interface GoalMarker {
  threshold: number;
  ball: MeshBasicMaterial;
  inside: boolean;
  halo: Mesh[];
}

export class Arm6SceneGraph {
  readonly scene = new Scene();
  private readonly owned = new Owned();
  private readonly shapes: Shapes;
  private readonly root = manual(new Group());
  private readonly links: Mesh[] = [];
  private readonly joints: Mesh[] = [];
  private readonly hand: Group;
  private readonly handMaterial: MeshStandardMaterial;
  private readonly plumb: Mesh;
  private readonly plumbFoot: Mesh;
  private readonly gizmoRoot = manual(new Group());
  private readonly gizmos: { axis: ControlAxis; group: Group }[] = [];
  private readonly gizmoMaterial: MeshBasicMaterial;
  private readonly goals: GoalMarker[] = [];
  private readonly haloMaterial: MeshBasicMaterial;
  private shownHalo: number | null = null;
  private readonly edges: InstancedMesh;
  private shownMode = -1;
  private shownContact = false;
  // Scratch, reused every frame.
  private readonly handZ = new Vector3();
  private readonly handQuat = new Quaternion();
  private readonly wrist: Vec3 = [0, 0, 0];
  private readonly foot: Vec3 = [0, 0, 0];

  constructor(private readonly world: Arm6Scene) {
    const owned = this.owned;
    this.shapes = makeShapes(owned);
    const shapes = this.shapes;
    this.scene.background = new Color(COLOURS.background);
    this.root.matrix.copy(SIM_TO_THREE);
    this.scene.add(this.root);
    this.addLights();
    this.addTable();
    this.edges = this.addWorkspaceBox();
    // Below 1, so that the material starts out see-through (its opacity follows the inference).
    this.haloMaterial = flat(owned, ASSISTANCE_COLOUR, { opacity: 0.5 });
    this.haloMaterial.side = DoubleSide;
    for (const goal of world.goals) this.addGoal(goal);

    const pedestal = rodMesh(shapes.rod, solid(owned, PEDESTAL_COLOUR), [0, 0, 0], [0, 0, world.pedestal.height], world.pedestal.radius);
    pedestal.castShadow = true;
    this.root.add(pedestal);
    const byColour = new Map<string, Material>();
    for (const link of world.links) {
      let material = byColour.get(link.color);
      if (!material) {
        material = solid(owned, link.color);
        byColour.set(link.color, material);
      }
      this.links.push(this.addMoving(new Mesh(shapes.rod, material)));
      this.joints.push(this.addMoving(new Mesh(shapes.ball, material)));
    }

    this.handMaterial = solid(owned, HAND_COLOUR);
    this.hand = hand(shapes, this.handMaterial);
    this.hand.name = "hand";
    this.hand.traverse((o) => {
      o.castShadow = true;
    });
    this.hand.add(triad(owned, shapes));
    this.root.add(this.hand);

    const plumbMaterial = flat(owned, PLUMB_COLOUR, { opacity: PLUMB_OPACITY });
    this.plumb = this.addMoving(new Mesh(shapes.rod, plumbMaterial), false);
    this.plumbFoot = this.addMoving(new Mesh(shapes.disc, plumbMaterial), false);

    this.gizmoMaterial = flat(owned, modeColour(0), { opacity: GIZMO_OPACITY, onTop: true });
    for (const axis of CONTROL_AXES) {
      const group = gizmo(shapes, this.gizmoMaterial, AXIS_GIZMOS[axis]);
      group.visible = false;
      group.name = `mode-axis:${axis}`;
      this.gizmoRoot.add(group);
      this.gizmos.push({ axis, group });
    }
    this.root.add(this.gizmoRoot);
  }

  /** Moves everything that moves to `pose`, and shows what `snap` says (mode, contact, goal distances) and the inferred goal. */
  update(pose: Arm6Pose, snap: Arm6Snap, assistance: ShownAssistance | null = null): void {
    const { joints, hand: fingertips } = pose;
    quaternionOf(pose.orientation, this.handQuat);
    this.handZ.set(0, 0, 1).applyQuaternion(this.handQuat);
    const w = this.wrist;
    w[0] = fingertips[0] - this.handZ.x * WRIST_SETBACK;
    w[1] = fingertips[1] - this.handZ.y * WRIST_SETBACK;
    w[2] = fingertips[2] - this.handZ.z * WRIST_SETBACK;

    // Link k runs from joint k to joint k + 1; the last one to the wrist, behind the fingers.
    const n = Math.min(joints.length, this.links.length);
    for (let k = 0; k < this.links.length; k += 1) {
      const link = this.links[k] as Mesh;
      const joint = this.joints[k] as Mesh;
      link.visible = joint.visible = k < n;
      if (k >= n) continue;
      const from = joints[k] as Vec3;
      const to = k + 1 < n ? (joints[k + 1] as Vec3) : w;
      const radius = this.world.links[k]?.radius ?? 0.03;
      link.visible = segmentMatrix(from, to, radius, link.matrix) > 1e-6;
      const r = radius * 1.05;
      joint.matrix.makeScale(r, r, r).setPosition(from[0], from[1], from[2]);
      link.matrixWorldNeedsUpdate = joint.matrixWorldNeedsUpdate = true;
    }

    poseMatrix(fingertips, pose.orientation, this.hand.matrix);
    this.hand.matrixWorldNeedsUpdate = true;

    const f = this.foot;
    f[0] = fingertips[0];
    f[1] = fingertips[1];
    f[2] = 0;
    this.plumb.visible = segmentMatrix(fingertips, f, 0.00125, this.plumb.matrix) > 1e-6;
    f[2] = 0.001;
    this.plumbFoot.matrix.makeScale(0.01, 0.01, 1).setPosition(f[0], f[1], f[2]);
    this.plumb.matrixWorldNeedsUpdate = this.plumbFoot.matrixWorldNeedsUpdate = true;

    this.gizmoRoot.matrix.makeTranslation(fingertips[0], fingertips[1], fingertips[2]);
    this.gizmoRoot.matrixWorldNeedsUpdate = true;
    for (const { axis, group } of this.gizmos) group.visible = showsAxis(snap.modeAxes, axis);
    if (snap.mode !== this.shownMode) {
      this.shownMode = snap.mode;
      this.gizmoMaterial.color.set(modeColour(snap.mode));
    }
    if (snap.inContact !== this.shownContact) {
      this.shownContact = snap.inContact;
      this.handMaterial.color.set(snap.inContact ? COLOURS.contact : HAND_COLOUR);
    }
    for (let i = 0; i < this.goals.length; i += 1) {
      const goal = this.goals[i] as GoalMarker;
      const inside = (snap.errors[i]?.[0] ?? Infinity) <= goal.threshold;
      if (inside === goal.inside) continue;
      goal.inside = inside;
      goal.ball.opacity = inside ? THRESHOLD_OPACITY.inside : THRESHOLD_OPACITY.far;
    }
    this.showHalo(assistance);
  }

  dispose(): void {
    this.scene.traverse((o) => {
      if (o instanceof Light) o.dispose(); // the shadow map
    });
    this.edges.dispose();
    this.owned.dispose();
    this.scene.clear();
  }

  private showHalo(assistance: ShownAssistance | null): void {
    const shown = assistance && this.goals[assistance.inferredGoal] ? assistance.inferredGoal : null;
    if (assistance && shown !== null) this.haloMaterial.opacity = inferredGoalOpacity(assistance);
    if (shown === this.shownHalo) return;
    for (const half of this.goals[this.shownHalo ?? -1]?.halo ?? []) half.visible = false;
    for (const half of this.goals[shown ?? -1]?.halo ?? []) half.visible = true;
    this.shownHalo = shown;
  }

  private addMoving(mesh: Mesh, shadow = true): Mesh {
    manual(mesh);
    mesh.castShadow = shadow;
    this.root.add(mesh);
    return mesh;
  }

  private addLights(): void {
    const { min, max } = this.world.workspace;
    const extent = workspaceExtent(this.world.workspace);
    const centre: Vec3 = [(min[0] + max[0]) / 2, (min[1] + max[1]) / 2, 0];
    this.root.add(new HemisphereLight(0xffffff, 0xb8bec6, 2.4));
    this.root.add(new AmbientLight(0xffffff, 0.3));
    // The shading light, from the front right, as the 2-D drawing shades.
    const key = new DirectionalLight(0xffffff, 1.8);
    key.position.set(centre[0] + 0.4 * 3 * extent, centre[1] - 0.5 * 3 * extent, 0.9 * 3 * extent);
    key.target.position.set(centre[0], centre[1], 0);
    // Shadows from nearly straight above: where things are over the table.
    const above = new DirectionalLight(0xffffff, 0.8);
    above.position.set(centre[0] + 0.1 * extent, centre[1] - 0.2 * extent, 2 * extent);
    above.target.position.set(centre[0], centre[1], 0);
    above.castShadow = true;
    const s = above.shadow;
    s.mapSize.set(1024, 1024);
    s.camera.left = s.camera.bottom = -0.75 * extent;
    s.camera.right = s.camera.top = 0.75 * extent;
    s.camera.near = 0.5 * extent;
    s.camera.far = 3.5 * extent;
    s.bias = -0.0005;
    s.normalBias = 0.004;
    s.radius = 3;
    this.root.add(key, key.target, above, above.target);
  }

  private addTable(): void {
    const { min, max } = this.world.workspace;
    const owned = this.owned;
    const table = manual(new Mesh(this.shapes.box, solid(owned, TABLE_COLOUR, { roughness: 0.95 })));
    // A slab whose top is the table top (z = 0).
    const thickness = 0.02;
    uprightMatrix(
      [(min[0] + max[0]) / 2, (min[1] + max[1]) / 2, -thickness / 2],
      [max[0] - min[0], max[1] - min[1], thickness],
      table.matrix,
    );
    table.receiveShadow = true;
    const grid = manual(
      new Mesh(owned.geometry(gridGeometry(min, max, GRID_STEP, 0.0025)), solid(owned, GRID_COLOUR, { roughness: 0.95 })),
    );
    grid.receiveShadow = true;
    this.root.add(table, grid);
  }

  /** The box the fingertips stay in, as thin edges. */
  private addWorkspaceBox(): InstancedMesh {
    const { min, max } = this.world.workspace;
    const corner = (i: number): Vec3 => [i & 1 ? max[0] : min[0], i & 2 ? max[1] : min[1], i & 4 ? max[2] : min[2]];
    const edges = manual(new InstancedMesh(this.shapes.rod, flat(this.owned, WORKSPACE_EDGE_COLOUR, { opacity: 0.7 }), 12));
    const m = new Matrix4();
    let k = 0;
    for (let i = 0; i < 8; i += 1) {
      for (const bit of [1, 2, 4]) {
        if (i & bit) continue;
        segmentMatrix(corner(i), corner(i | bit), 0.0015, m);
        edges.setMatrixAt(k, m);
        k += 1;
      }
    }
    edges.instanceMatrix.needsUpdate = true;
    this.root.add(edges);
    return edges;
  }

  /** An object, the ghost hand (and its triad) where and how the hand must be, and the threshold ball. */
  private addGoal(goal: Goal6): void {
    const { owned, shapes } = this;
    const geometry = goal.shape === "box" ? shapes.box : goal.shape === "sphere" ? shapes.globe : shapes.drum;
    const body = manual(new Mesh(geometry, solid(owned, goal.color, { opacity: GOAL_OPACITY })));
    uprightMatrix(goal.position, goal.size, body.matrix);
    body.castShadow = true;
    body.renderOrder = GOAL_ORDER;

    const ghost = hand(shapes, solid(owned, COLOURS.goal, { opacity: GHOST_OPACITY }));
    ghost.add(triad(owned, shapes));
    poseMatrix(goal.position, goal.orientation, ghost.matrix);
    ghost.traverse((o) => {
      o.renderOrder = INSIDE_GOAL_ORDER;
    });

    const ballMaterial = flat(owned, COLOURS.goal, { opacity: THRESHOLD_OPACITY.far });
    const ball = manual(new Mesh(shapes.ball, ballMaterial));
    const r = this.world.positionThreshold;
    ball.matrix.makeScale(r, r, r).setPosition(goal.position[0], goal.position[1], goal.position[2]);
    ball.renderOrder = INSIDE_GOAL_ORDER;
    ball.name = `threshold:${this.goals.length}`;

    const halo = haloOf(goal, this.world.camera.eye);
    const halves = (["back", "front"] as HaloHalf[]).map((half) => {
      const ring = owned.geometry(new RingGeometry(halo.inner, halo.outer, HALO_SEGMENTS, 1, halfStart(halo, half), Math.PI));
      const mesh = manual(new Mesh(ring, this.haloMaterial));
      mesh.matrix.makeTranslation(halo.centre[0], halo.centre[1], halo.centre[2]);
      mesh.renderOrder = HALO_ORDER[half];
      mesh.visible = false;
      mesh.name = `halo:${this.goals.length}:${half}`;
      return mesh;
    });
    this.goals.push({ threshold: r, ball: ballMaterial, inside: false, halo: halves });
    this.root.add(body, ghost, ball, ...halves);
  }
}
