import { useEffect, useRef } from "react";
import { choiceForKey, isScrollKey } from "./calibrationKeys";

function activatesButton(event: KeyboardEvent): boolean {
  return (event.key === "Enter" || event.key === " ") && event.target instanceof Element && event.target.closest("button") !== null;
}

/**
 * While the prompts run: a key that `keys` maps to one of `choices` answers with it, and the
 * keys that would scroll the page lose their default. Auto-repeat answers nothing (a key held
 * from the last prompt is not a response to this one).
 */
export function useRunKeys(keys: Readonly<Record<string, string>>, choices: readonly string[], onChoice: (choice: string) => void): void {
  const latest = useRef(onChoice);
  latest.current = onChoice;

  useEffect(() => {
    const onKey = (event: KeyboardEvent) => {
      if (event.ctrlKey || event.metaKey || event.altKey) return;
      // Switch access: Enter or Space on a focused answer button presses that button.
      if (activatesButton(event)) return;
      const choice = choiceForKey(keys, choices, event.key);
      if (choice !== null || isScrollKey(event.key)) event.preventDefault();
      if (choice !== null && !event.repeat) latest.current(choice);
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [keys, choices]);
}
