/**
 * The building blocks of the 6-DoF view in three.js: unit shapes (built once, scaled into
 * place by their matrices), materials, and the composite pieces (a hand, an axis triad, the
 * mode's arrows and arcs, the table grid). Everything is in simulation coordinates (z up,
 * see threeFrames.ts) and owned by one `Owned`, which disposes it.
 */
import {
  BoxGeometry,
  BufferGeometry,
  CircleGeometry,
  Color,
  ConeGeometry,
  CylinderGeometry,
  Float32BufferAttribute,
  Group,
  Matrix4,
  Mesh,
  MeshBasicMaterial,
  MeshStandardMaterial,
  SphereGeometry,
  TorusGeometry,
  Vector3,
  type Material,
  type Object3D,
} from "three";
import type { Vec3 } from "./camera";
import { FINGER_RADIUS, fingerRoot, fingerTip, gridLines, TRIAD_COLOURS, TRIAD_LENGTH } from "./arm6Look";
import { ARC_RADIUS, ARC_SWEEP, ARROW_HALF_LENGTH, arcBasis, type AxisGizmo } from "./modeAxes";
import { segmentMatrix } from "./threeFrames";

/** Geometries and materials made for one view, disposed together. */
export class Owned {
  private readonly geometries: BufferGeometry[] = [];
  private readonly materials: Material[] = [];

  geometry<G extends BufferGeometry>(geometry: G): G {
    this.geometries.push(geometry);
    return geometry;
  }

  material<M extends Material>(material: M): M {
    this.materials.push(material);
    return material;
  }

  dispose(): void {
    for (const g of this.geometries) g.dispose();
    for (const m of this.materials) m.dispose();
    this.geometries.length = 0;
    this.materials.length = 0;
  }
}

/** The unit shapes everything is scaled from. */
export interface Shapes {
  /** Radius 1 round local z, from z = 0 to z = 1 (links, shafts: see `segmentMatrix`). */
  rod: BufferGeometry;
  /** Base radius 1 at z = 0, tip at z = 1 (arrowheads). */
  cone: BufferGeometry;
  /** Radius 1 (joints). */
  ball: BufferGeometry;
  /** Edge 1, centred (box objects). */
  box: BufferGeometry;
  /** Diameter 1, height 1 along z, centred (cylinder objects). */
  drum: BufferGeometry;
  /** Diameter 1, centred (sphere objects). */
  globe: BufferGeometry;
  /** Radius 1 in the xy plane (the plumb line's foot). */
  disc: BufferGeometry;
  /** The turning arc of a rotation axis, in the xy plane, from +x counter-clockwise. */
  arc: BufferGeometry;
}

/** Three.js's round shapes stand along y: turned to stand along z, as the simulation's do. */
function alongZ<G extends BufferGeometry>(geometry: G): G {
  geometry.rotateX(Math.PI / 2);
  return geometry;
}

export function makeShapes(owned: Owned): Shapes {
  return {
    rod: owned.geometry(alongZ(new CylinderGeometry(1, 1, 1, 20)).translate(0, 0, 0.5)),
    cone: owned.geometry(alongZ(new ConeGeometry(1, 1, 20)).translate(0, 0, 0.5)),
    ball: owned.geometry(new SphereGeometry(1, 20, 14)),
    box: owned.geometry(new BoxGeometry(1, 1, 1)),
    drum: owned.geometry(alongZ(new CylinderGeometry(0.5, 0.5, 1, 40))),
    globe: owned.geometry(new SphereGeometry(0.5, 28, 18)),
    disc: owned.geometry(new CircleGeometry(1, 24)),
    arc: owned.geometry(new TorusGeometry(ARC_RADIUS, 0.003, 8, 48, ARC_SWEEP)),
  };
}

export function solid(owned: Owned, colour: string, options: { opacity?: number; roughness?: number } = {}): MeshStandardMaterial {
  const opacity = options.opacity ?? 1;
  return owned.material(
    new MeshStandardMaterial({
      color: new Color(colour),
      roughness: options.roughness ?? 0.55,
      metalness: 0.05,
      transparent: opacity < 1,
      opacity,
      depthWrite: opacity >= 1,
    }),
  );
}

/** Unlit, for markers that must read the same from every side. */
export function flat(owned: Owned, colour: string, options: { opacity?: number; onTop?: boolean } = {}): MeshBasicMaterial {
  const opacity = options.opacity ?? 1;
  const onTop = options.onTop ?? false;
  return owned.material(
    new MeshBasicMaterial({
      color: new Color(colour),
      transparent: opacity < 1 || onTop,
      opacity,
      depthWrite: opacity >= 1 && !onTop,
      depthTest: !onTop,
    }),
  );
}

/** Takes `object` out of three.js's automatic matrix updates: its matrix is set from the simulation's poses. */
export function manual<T extends Object3D>(object: T): T {
  object.matrixAutoUpdate = false;
  object.matrixWorldNeedsUpdate = true;
  return object;
}

/** A mesh laid from `a` to `b` (see `segmentMatrix`), fixed in its parent. */
export function rodMesh(geometry: BufferGeometry, material: Material, a: Vec3, b: Vec3, radius: number): Mesh {
  const mesh = manual(new Mesh(geometry, material));
  segmentMatrix(a, b, radius, mesh.matrix);
  return mesh;
}

export interface ArrowSize {
  shaft: number;
  headRadius: number;
  headLength: number;
}

/** An arrow from `from` to `to` (its head ends at `to`), and a second head at `from` if `both`. */
export function arrow(shapes: Shapes, material: Material, from: Vec3, to: Vec3, size: ArrowSize, both = false): Group {
  const group = manual(new Group());
  const d: Vec3 = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
  const length = Math.hypot(d[0], d[1], d[2]);
  const k = size.headLength / length;
  const headBase: Vec3 = [to[0] - d[0] * k, to[1] - d[1] * k, to[2] - d[2] * k];
  const tailBase: Vec3 = both ? [from[0] + d[0] * k, from[1] + d[1] * k, from[2] + d[2] * k] : from;
  group.add(rodMesh(shapes.rod, material, tailBase, headBase, size.shaft));
  group.add(rodMesh(shapes.cone, material, headBase, to, size.headRadius));
  if (both) group.add(rodMesh(shapes.cone, material, tailBase, from, size.headRadius));
  return group;
}

const TRIAD_ARROW: ArrowSize = { shaft: 0.0035, headRadius: 0.009, headLength: 0.018 };

/** The frame's own x, y and z axes as red, green and blue arrows from its origin. */
export function triad(owned: Owned, shapes: Shapes): Group {
  const group = manual(new Group());
  const ends: Vec3[] = [
    [TRIAD_LENGTH, 0, 0],
    [0, TRIAD_LENGTH, 0],
    [0, 0, TRIAD_LENGTH],
  ];
  ends.forEach((end, i) => group.add(arrow(shapes, flat(owned, TRIAD_COLOURS[i] as string), [0, 0, 0], end, TRIAD_ARROW)));
  return group;
}

/** Two fingers and the palm between their roots, in the hand's frame (the fingertip point at the origin). */
export function hand(shapes: Shapes, material: Material): Group {
  const group = manual(new Group());
  for (const side of [-1, 1] as const) group.add(rodMesh(shapes.rod, material, fingerRoot(side), fingerTip(side), FINGER_RADIUS));
  group.add(rodMesh(shapes.rod, material, fingerRoot(-1), fingerRoot(1), FINGER_RADIUS * 1.2));
  return group;
}

const GIZMO_ARROW: ArrowSize = { shaft: 0.003, headRadius: 0.011, headLength: 0.028 };
/** Drawn after everything else, over it. */
export const ON_TOP = 10;

/** The arrow or arc of one control axis, centred on its parent's origin (the hand's position). */
export function gizmo(shapes: Shapes, material: Material, axis: AxisGizmo): Group {
  const [dx, dy, dz] = axis.direction;
  let group: Group;
  if (axis.kind === "translate") {
    const h = ARROW_HALF_LENGTH;
    group = arrow(shapes, material, [-dx * h, -dy * h, -dz * h], [dx * h, dy * h, dz * h], GIZMO_ARROW, true);
  } else {
    // In the arc's own frame (u, v, direction) the arc runs from +x counter-clockwise about +z.
    group = manual(new Group());
    const [u, v] = arcBasis(axis.direction);
    group.matrix.copy(new Matrix4().makeBasis(vector(u), vector(v), vector(axis.direction)));
    group.add(manual(new Mesh(shapes.arc, material)));
    const end: Vec3 = [ARC_RADIUS * Math.cos(ARC_SWEEP), ARC_RADIUS * Math.sin(ARC_SWEEP), 0];
    const tangent: Vec3 = [-Math.sin(ARC_SWEEP), Math.cos(ARC_SWEEP), 0];
    const tip: Vec3 = [end[0] + tangent[0] * GIZMO_ARROW.headLength, end[1] + tangent[1] * GIZMO_ARROW.headLength, 0];
    group.add(rodMesh(shapes.cone, material, end, tip, GIZMO_ARROW.headRadius));
  }
  group.traverse((o) => {
    o.renderOrder = ON_TOP;
  });
  return group;
}

function vector(v: Vec3): Vector3 {
  return new Vector3(v[0], v[1], v[2]);
}

/**
 * The table's grid: `step`-spaced lines over the box from `min` to `max` (x and y), as flat
 * strips `width` wide lying a little above z = 0 (world units, so they scale with the view).
 */
export function gridGeometry(min: Vec3, max: Vec3, step: number, width: number, lift = 0.0005): BufferGeometry {
  const positions: number[] = [];
  const indices: number[] = [];
  const strip = (x0: number, y0: number, x1: number, y1: number) => {
    const base = positions.length / 3;
    positions.push(x0, y0, lift, x1, y0, lift, x1, y1, lift, x0, y1, lift);
    indices.push(base, base + 1, base + 2, base, base + 2, base + 3);
  };
  const w = width / 2;
  for (const x of gridLines(min[0], max[0], step)) strip(x - w, min[1], x + w, max[1]);
  for (const y of gridLines(min[1], max[1], step)) strip(min[0], y - w, max[0], y + w);
  const geometry = new BufferGeometry();
  geometry.setAttribute("position", new Float32BufferAttribute(positions, 3));
  geometry.setAttribute(
    "normal",
    new Float32BufferAttribute(
      positions.map((_, i) => (i % 3 === 2 ? 1 : 0)),
      3,
    ),
  );
  geometry.setIndex(indices);
  return geometry;
}
