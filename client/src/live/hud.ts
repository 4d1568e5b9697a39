import type { ModeInfo, WorldRenderer } from "./renderer";

/** What the page shows around the canvas, derived from the newest snapshot. */
export interface Hud {
  mode: ModeInfo | null;
  progress: string | null;
  /** Whole seconds left of the time limit, or null. */
  timeLeft: number | null;
  /** Meanings of the key help that work in the current state (null: all). */
  active: string[] | null;
}

export const EMPTY_HUD: Hud = { mode: null, progress: null, timeLeft: null, active: null };

export function computeHud<Scene, Snap>(renderer: WorldRenderer<Scene, Snap>, scene: Scene, snap: Snap): Hud {
  const left = renderer.timeLeft?.(scene, snap) ?? null;
  const active = renderer.activeMeanings?.(scene, snap) ?? null;
  return {
    mode: renderer.mode?.(scene, snap) ?? null,
    progress: renderer.progress?.(scene, snap) ?? null,
    timeLeft: left === null ? null : Math.max(0, Math.ceil(left - 1e-9)),
    active: active === null ? null : [...active].sort(),
  };
}

/** Whether two HUDs show the same (so React state is only set when something visible changed). */
export function sameHud(a: Hud, b: Hud): boolean {
  return (
    a.progress === b.progress &&
    a.timeLeft === b.timeLeft &&
    (a.mode === b.mode ||
      (a.mode !== null &&
        b.mode !== null &&
        a.mode.index === b.mode.index &&
        a.mode.label === b.mode.label &&
        a.mode.count === b.mode.count)) &&
    (a.active === b.active || (a.active !== null && b.active !== null && a.active.join("\u0000") === b.active.join("\u0000")))
  );
}
