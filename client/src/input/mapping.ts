/**
 * The true mapping f of a 1-D switch interface (`devices.default_mapping`): which task-level
 * action each interface-level action triggers under a trial's modes and paradigm.
 *
 * - sip-and-puff: soft puff -> move_pos, soft sip -> move_neg, hard puff -> mode_next, hard
 *   sip -> mode_prev (hard sip triggers nothing under unidirectional switching);
 * - head array: left -> move_pos, right -> move_neg, back -> mode_next (Sec. 5.5).
 */

import { HARD_PUFF, HARD_SIP, HEAD_BACK, HEAD_LEFT, HEAD_RIGHT, SOFT_PUFF, SOFT_SIP, type InterfaceName } from "./actions";
import { MODE_NEXT, MODE_PREV, switchActions } from "./modes";

export const MOVE_POS = "move_pos";
export const MOVE_NEG = "move_neg";

/** One pair (a, phi = f(a)) of f. */
export interface MappingPair {
  /** The task-level action: `move_pos`, `move_neg`, `mode_next` or `mode_prev`. */
  task: string;
  /** The interface-level action that triggers it. */
  phi: string;
}

const TABLES: Readonly<Record<InterfaceName, readonly MappingPair[]>> = {
  "sip-and-puff": [
    { task: MOVE_POS, phi: SOFT_PUFF },
    { task: MOVE_NEG, phi: SOFT_SIP },
    { task: MODE_NEXT, phi: HARD_PUFF },
    { task: MODE_PREV, phi: HARD_SIP },
  ],
  "head-array": [
    { task: MOVE_POS, phi: HEAD_LEFT },
    { task: MOVE_NEG, phi: HEAD_RIGHT },
    { task: MODE_NEXT, phi: HEAD_BACK },
  ],
};

/**
 * f of `name` over `modeCount` modes under `paradigm`, in f's order (motion first): the
 * motion pairs always, the mode pairs the paradigm offers. A paradigm the interface cannot
 * serve (direct switching with several modes; bidirectional on a head array), which the server
 * refuses, keeps the pairs it has.
 */
export function defaultMapping(name: InterfaceName, modeCount: number, paradigm: string): MappingPair[] {
  const offered = new Set([MOVE_POS, MOVE_NEG, ...switchActions(modeCount, paradigm)]);
  return TABLES[name].filter((pair) => offered.has(pair.task));
}

/** What a task-level action does, in the participant's words. */
export function taskText(task: string): string {
  switch (task) {
    case MOVE_POS:
      return "move + along the active mode";
    case MOVE_NEG:
      return "move \u2212 along the active mode";
    case MODE_NEXT:
      return "next mode";
    case MODE_PREV:
      return "previous mode";
    default:
      return task.replace(/_/g, " ");
  }
}
