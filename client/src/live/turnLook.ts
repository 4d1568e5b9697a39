/**
 * How the turn looks: the environment's boundary "transitions from blue to red over a fixed
 * time period (~3-4 s) to remind the subjects that they should hand over the turn" (Sec.
 * 6.7.1). Blue is the participant's turn, red the robot's; the countdown goes between them.
 */
import { clamp01, lerp } from "./interpolate";
import type { TurnState } from "./turn";

export const HUMAN_TURN_COLOUR = "#0b4fb3";
export const AUTONOMY_TURN_COLOUR = "#c81e1e";

function channels(hex: string): [number, number, number] {
  const m = /^#([0-9a-f]{6})$/i.exec(hex);
  if (!m) throw new Error(`not a #rrggbb colour: ${hex}`);
  const v = parseInt(m[1] as string, 16);
  return [(v >> 16) & 255, (v >> 8) & 255, v & 255];
}

/** `#rrggbb` the share `t` (0..1) of the way from `from` to `to`, channel by channel. */
export function mixColour(from: string, to: string, t: number): string {
  const a = channels(from);
  const b = channels(to);
  const share = clamp01(t);
  return `#${a
    .map((c, i) =>
      Math.round(lerp(c, b[i] as number, share))
        .toString(16)
        .padStart(2, "0"),
    )
    .join("")}`;
}

/** The boundary's colour in a turn state. */
export function turnColour(state: TurnState): string {
  if (state.turn === "human") return HUMAN_TURN_COLOUR;
  if (state.turn === "autonomy") return AUTONOMY_TURN_COLOUR;
  return mixColour(HUMAN_TURN_COLOUR, AUTONOMY_TURN_COLOUR, state.countdownProgress);
}
