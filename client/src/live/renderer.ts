import type { ShownAssistance } from "./assistance";
import type { JsonObject, WorldEvent } from "./protocol";
import type { WorldBounds, WorldView } from "./view";
import { isRecord } from "../lib/records";

/** What a renderer draws in one animation frame: the two snapshots around the render time. */
export interface Frame<Scene, Snap> {
  scene: Scene;
  prev: Snap;
  next: Snap;
  /** 0 draws `prev`, 1 draws `next`. */
  alpha: number;
  view: WorldView;
  /** The newest frame's shared-control assistance (worlds with goals mark g*); absent without shared control. */
  assistance?: ShownAssistance | null;
}

/** What paints a trial's canvas: the renderer's `draw` on the 2-D context, or WebGL. */
export type PainterKind = "canvas2d" | "webgl";

/**
 * A renderer's own way of painting one scene on the host's canvas, for pictures that keep
 * state between frames (a WebGL scene graph). Made once per scene; the host disposes it.
 */
export interface Painter<Scene, Snap> {
  readonly kind: PainterKind;
  /** Paints a frame; false if it cannot any more (a lost WebGL context, too slow here): the host goes back to `draw`. */
  paint(frame: Frame<Scene, Snap>): boolean;
  dispose(): void;
}

/** The active control mode, as the page shows it (large label, colour, announced). */
export interface ModeInfo {
  /** 0-based position among the world's modes (picks the colour). */
  index: number;
  count: number;
  /** What the participant reads, e.g. "Horizontal" or "Mode 2: up / down". */
  label: string;
}

export interface LegendItem {
  colour: string;
  shape: "circle" | "square" | "diamond" | "ring" | "triangle";
  text: string;
}

/**
 * How one world type is drawn. `scene`/`snapshot` turn the server's JSON (documented in the
 * world's module under stimuli/worlds/) into the renderer's own types; they throw on JSON
 * they cannot draw.
 */
export interface WorldRenderer<Scene = unknown, Snap = unknown> {
  scene(json: JsonObject): Scene;
  snapshot(json: JsonObject, scene: Scene): Snap;
  bounds(scene: Scene): WorldBounds;
  draw(ctx: CanvasRenderingContext2D, frame: Frame<Scene, Snap>): void;
  /**
   * A painter of its own for `scene` on `ctx`'s canvas (it may be loaded on demand); null
   * if it cannot paint here (no WebGL). Until it resolves, and if null, the host uses `draw`.
   */
  painter?(ctx: CanvasRenderingContext2D, scene: Scene): Promise<Painter<Scene, Snap> | null>;
  /** The active control mode, or null for worlds without modes. */
  mode?(scene: Scene, snap: Snap): ModeInfo | null;
  /** Names of the key meanings that do something in the current state (others are dimmed in the key help); null: all. */
  activeMeanings?(scene: Scene, snap: Snap): ReadonlySet<string> | null;
  /** Whether a key meaning applies to this trial at all (e.g. no `pause` without an autonomous agent); default: yes. */
  hasMeaning?(meaning: string, scene: Scene): boolean;
  /** A meaning of the key help in this world's words (`+x` -> "move right"); null for the generic text. */
  describeMeaning?(meaning: string, scene: Scene): string | null;
  /** A line of progress, e.g. "Turn locations: 1 of 2"; null for none. */
  progress?(scene: Scene, snap: Snap): string | null;
  /** Seconds left of the trial's time limit, or null. */
  timeLeft?(scene: Scene, snap: Snap): number | null;
  /** A short message for a world event worth telling the participant (a collision, a waypoint); null to ignore it. */
  describeEvent?(event: WorldEvent, scene: Scene): string | null;
  /** What the shapes and colours mean, shown under the canvas. */
  legend?(scene: Scene): LegendItem[];
  /** A text alternative of the picture (for screen readers). */
  describe(scene: Scene, snap: Snap): string;
}

// --- reading the server's JSON ---

export function num(obj: unknown, key: string, fallback?: number): number {
  const v = isRecord(obj) ? obj[key] : undefined;
  if (typeof v === "number" && Number.isFinite(v)) return v;
  if (fallback !== undefined) return fallback;
  throw new Error(`expected a number at ${key}`);
}

export function optNum(obj: unknown, key: string): number | null {
  const v = isRecord(obj) ? obj[key] : undefined;
  return typeof v === "number" && Number.isFinite(v) ? v : null;
}

export function bool(obj: unknown, key: string, fallback = false): boolean {
  const v = isRecord(obj) ? obj[key] : undefined;
  return typeof v === "boolean" ? v : fallback;
}

export function str(obj: unknown, key: string, fallback = ""): string {
  const v = isRecord(obj) ? obj[key] : undefined;
  return typeof v === "string" ? v : fallback;
}

export function arr(obj: unknown, key: string): unknown[] {
  const v = isRecord(obj) ? obj[key] : undefined;
  return Array.isArray(v) ? v : [];
}

export function obj(o: unknown, key: string): Record<string, unknown> | null {
  const v = isRecord(o) ? o[key] : undefined;
  return isRecord(v) ? v : null;
}

/** `[x, y]` pairs (or `{x, y}` objects). */
export function points(values: unknown[]): [number, number][] {
  const out: [number, number][] = [];
  for (const v of values) {
    if (Array.isArray(v) && typeof v[0] === "number" && typeof v[1] === "number") out.push([v[0], v[1]]);
    else if (isRecord(v) && typeof v.x === "number" && typeof v.y === "number") out.push([v.x, v.y]);
  }
  return out;
}

// --- drawing helpers (world units) ---

/** The colour of mode `index` (Okabe–Ito, distinguishable with colour-vision deficiencies). */
export const MODE_COLOURS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#8C564B", "#7F7F7F", "#1F3A93"];

export function modeColour(index: number): string {
  const n = MODE_COLOURS.length;
  return MODE_COLOURS[((index % n) + n) % n] as string;
}

/** Black or white, whichever reads better on `hex` (WCAG relative luminance). */
export function textOn(hex: string): "#000000" | "#ffffff" {
  const m = /^#?([0-9a-f]{6})$/i.exec(hex);
  if (!m) return "#ffffff";
  const v = parseInt(m[1] as string, 16);
  const channel = (c: number) => {
    const s = c / 255;
    return s <= 0.03928 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
  };
  const l = 0.2126 * channel((v >> 16) & 255) + 0.7152 * channel((v >> 8) & 255) + 0.0722 * channel(v & 255);
  // Contrast against white (1.05 / (l + 0.05)) vs against black ((l + 0.05) / 0.05).
  return 1.05 / (l + 0.05) >= (l + 0.05) / 0.05 ? "#ffffff" : "#000000";
}

export const COLOURS = {
  background: "#ffffff",
  floor: "#f7f8fa",
  grid: "#c3c9d2",
  border: "#3d4550",
  obstacle: "#1d2229",
  movingObstacle: "#7a2e0e",
  goal: "#2e9e4f",
  goalFill: "rgba(46, 158, 79, 0.28)",
  human: "#0b4fb3",
  agent: "#8a4fbf",
  threshold: "rgba(46, 158, 79, 0.6)",
  waypoint: "#b07c00",
  waypointDone: "#9aa3ad",
  contact: "#a4161a",
  text: "#111418",
} as const;

/** Clears the canvas to the background (in device pixels, whatever the transform). */
export function clear(ctx: CanvasRenderingContext2D, view: WorldView): void {
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = COLOURS.background;
  ctx.fillRect(0, 0, ctx.canvas.width, ctx.canvas.height);
  view.applyWorld(ctx);
}

/** A heading triangle at (x, y), pointing along `angle` (radians in the world's rotation sense), `size` its length. */
export function triangle(ctx: CanvasRenderingContext2D, x: number, y: number, angle: number, size: number): void {
  ctx.save();
  ctx.translate(x, y);
  ctx.rotate(angle);
  ctx.beginPath();
  ctx.moveTo(size * 0.6, 0);
  ctx.lineTo(-size * 0.4, size * 0.38);
  ctx.lineTo(-size * 0.22, 0);
  ctx.lineTo(-size * 0.4, -size * 0.38);
  ctx.closePath();
  ctx.restore();
}

/** Text at a world point, drawn unmirrored, `size` in world units (never below 10 CSS px so it stays legible). */
export function label(
  ctx: CanvasRenderingContext2D,
  view: WorldView,
  text: string,
  x: number,
  y: number,
  size: number,
  options: { colour?: string; align?: CanvasTextAlign; baseline?: CanvasTextBaseline; weight?: string } = {},
): void {
  const [px, py] = view.toCss(x, y);
  ctx.save();
  view.applyCss(ctx);
  ctx.font = `${options.weight ?? "600"} ${Math.max(10, view.px(size)).toFixed(1)}px system-ui, sans-serif`;
  ctx.fillStyle = options.colour ?? COLOURS.text;
  ctx.textAlign = options.align ?? "center";
  ctx.textBaseline = options.baseline ?? "middle";
  ctx.fillText(text, px, py);
  ctx.restore();
}

/** An arrow from (x1, y1) to (x2, y2) in world units; `head` is the arrowhead's length. */
export function arrow(ctx: CanvasRenderingContext2D, x1: number, y1: number, x2: number, y2: number, head: number, both = false): void {
  const angle = Math.atan2(y2 - y1, x2 - x1);
  ctx.beginPath();
  ctx.moveTo(x1, y1);
  ctx.lineTo(x2, y2);
  ctx.stroke();
  const tip = (x: number, y: number, a: number) => {
    ctx.beginPath();
    ctx.moveTo(x, y);
    ctx.lineTo(x - head * Math.cos(a - 0.45), y - head * Math.sin(a - 0.45));
    ctx.lineTo(x - head * Math.cos(a + 0.45), y - head * Math.sin(a + 0.45));
    ctx.closePath();
    ctx.fill();
  };
  tip(x2, y2, angle);
  if (both) tip(x1, y1, angle + Math.PI);
}
