/** The on-screen key help, from `welcome.control.keys` (key -> meaning). */

import { keyName } from "../input/keyNames";

const AXIS_WORDS: Record<string, [string, string]> = {
  x: ["move right", "move left"],
  y: ["move up", "move down"],
  z: ["move up", "move down"],
  theta: ["turn counter-clockwise", "turn clockwise"],
  linear: ["drive forward", "drive backward"],
  angular: ["turn left", "turn right"],
  yaw: ["turn left", "turn right"],
  roll: ["roll left", "roll right"],
  pitch: ["pitch up", "pitch down"],
  joint: ["turn the joint one way", "turn the joint the other way"],
};

const ACTION_WORDS: Record<string, string> = {
  up: "move up",
  down: "move down",
  left: "move left",
  right: "move right",
  rotate_cw: "turn clockwise",
  rotate_ccw: "turn counter-clockwise",
  mode_next: "next control mode",
  mode_prev: "previous control mode",
  pause: "pause or resume the robot",
  joint_next: "next joint",
  gripper: "open or close the gripper",
  disambiguate: "ask the robot for the mode that helps it most",
};

/** A key meaning in plain words: `+x` -> "move right", `mode:2` -> "control mode 2". */
export function describeMeaning(meaning: string): string {
  const sign = meaning[0];
  if ((sign === "+" || sign === "-") && meaning.length > 1) {
    const axis = meaning.slice(1);
    const words = AXIS_WORDS[axis];
    if (words) return sign === "+" ? words[0] : words[1];
    return `${axis} ${sign === "+" ? "+" : "−"}`;
  }
  if (meaning.startsWith("mode:")) return `control mode ${meaning.slice(5)}`;
  return ACTION_WORDS[meaning] ?? meaning.replace(/_/g, " ");
}

export interface KeyHelpRow {
  meaning: string;
  /** Display names, in a stable order (arrows and letters before others). */
  keys: string[];
  text: string;
}

function meaningRank(meaning: string, axes: readonly string[], actions: readonly string[]): number {
  const sign = meaning[0];
  if (sign === "+" || sign === "-") {
    const i = axes.indexOf(meaning.slice(1));
    return (i < 0 ? 50 : i) * 2 + (sign === "+" ? 0 : 1);
  }
  const j = actions.indexOf(meaning);
  return 200 + (j < 0 ? 100 : j);
}

function keyRank(key: string): number {
  if (key.startsWith("Arrow") || key === " ") return 0;
  if (key.length === 1 && /[a-z]/i.test(key)) return 1;
  if (key.length === 1 && /[0-9]/.test(key)) return 2;
  return 3;
}

/**
 * Rows of the key help, one per meaning (keys grouped), ordered as the world lists its axes
 * and actions. `describe` may word a meaning for the world (null: the generic words).
 */
export function keyHelpRows(
  keys: Readonly<Record<string, string>>,
  axes: readonly string[] = [],
  actions: readonly string[] = [],
  describe?: (meaning: string) => string | null,
): KeyHelpRow[] {
  const grouped = new Map<string, string[]>();
  for (const [key, meaning] of Object.entries(keys)) {
    const list = grouped.get(meaning) ?? [];
    list.push(key);
    grouped.set(meaning, list);
  }
  const rows: KeyHelpRow[] = [];
  for (const [meaning, list] of grouped) {
    list.sort((a, b) => keyRank(a) - keyRank(b) || a.localeCompare(b));
    rows.push({ meaning, keys: list.map(keyName), text: describe?.(meaning) ?? describeMeaning(meaning) });
  }
  rows.sort((a, b) => meaningRank(a.meaning, axes, actions) - meaningRank(b.meaning, axes, actions) || a.meaning.localeCompare(b.meaning));
  return collapseDirectModes(rows);
}

/** `mode:1` … `mode:9` rows become one row "1 – 9: choose a control mode" when there are several. */
function collapseDirectModes(rows: KeyHelpRow[]): KeyHelpRow[] {
  const direct = rows.filter((r) => /^mode:\d+$/.test(r.meaning));
  if (direct.length < 3) return rows;
  const keys = direct.flatMap((r) => r.keys);
  const first = rows.indexOf(direct[0] as KeyHelpRow);
  const rest = rows.filter((r) => !direct.includes(r));
  rest.splice(first, 0, { meaning: "mode:*", keys: [`${keys[0]} – ${keys[keys.length - 1]}`], text: "choose a control mode directly" });
  return rest;
}
