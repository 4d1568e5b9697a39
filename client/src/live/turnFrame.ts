/** The turn's boundary on the canvas: a frame round the whole picture, drawn over any world. */

/**
 * CSS pixels, not world units: the turn is about the interaction, not the world, so the
 * frame looks the same in every world and at every world size (the point robot's margin
 * round its workspace is wider than this on any usual canvas).
 */
export const TURN_FRAME_CSS_PX = 10;

/** Paints the frame along the canvas's edges, in device pixels, leaving the context's transform as it was. */
export function drawTurnFrame(ctx: CanvasRenderingContext2D, colour: string, dpr: number): void {
  const { width, height } = ctx.canvas;
  const w = Math.min(Math.round(TURN_FRAME_CSS_PX * dpr), Math.floor(width / 2), Math.floor(height / 2));
  ctx.save();
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.globalAlpha = 1;
  ctx.fillStyle = colour;
  ctx.fillRect(0, 0, width, w);
  ctx.fillRect(0, height - w, width, w);
  ctx.fillRect(0, w, w, height - 2 * w);
  ctx.fillRect(width - w, w, w, height - 2 * w);
  ctx.restore();
}
