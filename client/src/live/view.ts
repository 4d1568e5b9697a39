/**
 * World -> canvas mapping. A world is drawn in its own units (cells, metres, RemoteHRI's world
 * pixels): the canvas takes the width of its container and the world is scaled uniformly to
 * fit, so it looks the same on every window size. Line widths and text sizes are given in
 * world units too (or as fractions of the world), never in screen pixels.
 */

export interface WorldBounds {
  /** Left edge, in world units. */
  x0: number;
  /** Bottom edge when `yUp`, top edge otherwise. */
  y0: number;
  width: number;
  height: number;
  /** True for worlds whose y axis points up (metres); false for screen-like worlds (grid cells, RemoteHRI pixels). */
  yUp: boolean;
}

export interface CanvasSize {
  /** CSS pixels. */
  width: number;
  height: number;
}

/**
 * The canvas size for a world: the container's width, and the height the world's aspect
 * ratio asks for; if that is taller than `maxHeight`, both shrink to fit.
 */
export function canvasSize(bounds: Pick<WorldBounds, "width" | "height">, containerWidth: number, maxHeight: number): CanvasSize {
  const w = Math.max(1, containerWidth);
  const aspect = bounds.height > 0 && bounds.width > 0 ? bounds.height / bounds.width : 1;
  let width = w;
  let height = w * aspect;
  if (maxHeight > 0 && height > maxHeight) {
    height = maxHeight;
    width = height / aspect;
  }
  return { width: Math.floor(width), height: Math.floor(height) };
}

/** A world placed on a canvas: uniform scale, centred, y flipped for y-up worlds. */
export class WorldView {
  /** CSS pixels per world unit. */
  readonly scale: number;
  private readonly offsetX: number;
  private readonly offsetY: number;

  constructor(
    readonly bounds: WorldBounds,
    readonly size: CanvasSize,
    /** Device pixels per CSS pixel. */
    readonly dpr = 1,
  ) {
    const sx = size.width / bounds.width;
    const sy = size.height / bounds.height;
    this.scale = Math.min(sx, sy);
    this.offsetX = (size.width - bounds.width * this.scale) / 2;
    this.offsetY = (size.height - bounds.height * this.scale) / 2;
  }

  /** CSS pixel position of a world point. */
  toCss(x: number, y: number): [number, number] {
    const b = this.bounds;
    const px = this.offsetX + (x - b.x0) * this.scale;
    const py = b.yUp ? this.offsetY + (b.y0 + b.height - y) * this.scale : this.offsetY + (y - b.y0) * this.scale;
    return [px, py];
  }

  /** World point under a CSS pixel position. */
  toWorld(px: number, py: number): [number, number] {
    const b = this.bounds;
    const x = b.x0 + (px - this.offsetX) / this.scale;
    const y = b.yUp ? b.y0 + b.height - (py - this.offsetY) / this.scale : b.y0 + (py - this.offsetY) / this.scale;
    return [x, y];
  }

  /** A world length in CSS pixels. */
  px(length: number): number {
    return length * this.scale;
  }

  /** The canvas transform `[a, b, c, d, e, f]` that maps world units to device pixels. */
  worldMatrix(): [number, number, number, number, number, number] {
    const b = this.bounds;
    const k = this.dpr * this.scale;
    const e = this.dpr * (this.offsetX - b.x0 * this.scale);
    if (b.yUp) return [k, 0, 0, -k, e, this.dpr * (this.offsetY + (b.y0 + b.height) * this.scale)];
    return [k, 0, 0, k, e, this.dpr * (this.offsetY - b.y0 * this.scale)];
  }

  /** Draw in world units from now on (angles: counter-clockwise on screen when `yUp`, clockwise otherwise). */
  applyWorld(ctx: CanvasRenderingContext2D): void {
    ctx.setTransform(...this.worldMatrix());
  }

  /** Draw in CSS pixels from now on (for text, which must not be mirrored). */
  applyCss(ctx: CanvasRenderingContext2D): void {
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
  }
}
