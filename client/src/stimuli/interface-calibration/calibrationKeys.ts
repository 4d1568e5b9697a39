import { keyName } from "../../input/keyNames";

/** Keys whose browser default scrolls the page; prevented while prompting. Tab stays (switch access). */
const SCROLL_KEYS: ReadonlySet<string> = new Set([
  " ",
  "Spacebar",
  "ArrowUp",
  "ArrowDown",
  "ArrowLeft",
  "ArrowRight",
  "PageUp",
  "PageDown",
  "Home",
  "End",
]);

export function isScrollKey(key: string): boolean {
  return SCROLL_KEYS.has(key);
}

/**
 * The interface-level action a key produces (`keys`: key -> action), if it is one of
 * `choices`. Letters match in either case (Shift or Caps Lock change nothing).
 */
export function choiceForKey(keys: Readonly<Record<string, string>>, choices: readonly string[], key: string): string | null {
  const action = keys[key] ?? (key.length === 1 ? (keys[key.toLowerCase()] ?? keys[key.toUpperCase()]) : undefined);
  return action !== undefined && choices.includes(action) ? action : null;
}

/** The display names of the keys that produce `choice`, arrows and Space first. */
export function keysOf(keys: Readonly<Record<string, string>>, choice: string): string[] {
  const rank = (key: string) => (key.startsWith("Arrow") || key === " " ? 0 : key.length === 1 ? 1 : 2);
  return Object.entries(keys)
    .filter(([, action]) => action === choice)
    .map(([key]) => key)
    .sort((a, b) => rank(a) - rank(b) || a.localeCompare(b))
    .map(keyName);
}

/** What the participant reads for an action name (a or phi). */
export function labelOf(labels: Readonly<Record<string, string>>, action: string): string {
  return labels[action] ?? action.replace(/_/g, " ");
}
