import { useEffect, useRef } from "react";
import { choiceForKey, isScrollKey } from "./calibrationKeys";

function activatesButton(event: KeyboardEvent): boolean {
  return (event.key === "Enter" || event.key === " ") && event.target instanceof Element && event.target.closest("button") !== null;
}

export interface RunKeysOptions {
  /** Prevent the keys that would scroll the page even when they give no action (default true: while prompting). */
  preventScroll?: boolean;
}

/**
 * While mounted: a key that `keys` maps to one of `choices` calls `onChoice` with it, and the
 * keys that would scroll the page lose their default (with `preventScroll`; a mapped key
 * always does). Auto-repeat gives nothing (a key held from the last prompt is not a response
 * to this one), and Enter or Space on a focused button is left to the button (switch access).
 */
export function useRunKeys(
  keys: Readonly<Record<string, string>>,
  choices: readonly string[],
  onChoice: (choice: string) => void,
  { preventScroll = true }: RunKeysOptions = {},
): void {
  const latest = useRef(onChoice);
  useEffect(() => {
    latest.current = onChoice;
  }, [onChoice]);

  useEffect(() => {
    const onKey = (event: KeyboardEvent) => {
      if (event.ctrlKey || event.metaKey || event.altKey) return;
      if (activatesButton(event)) return;
      const choice = choiceForKey(keys, choices, event.key);
      if (choice !== null || (preventScroll && isScrollKey(event.key))) event.preventDefault();
      if (choice !== null && !event.repeat) latest.current(choice);
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [keys, choices, preventScroll]);
}
