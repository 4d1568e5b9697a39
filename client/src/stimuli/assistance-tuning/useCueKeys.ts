import { useEffect, useRef } from "react";
import type { Cue } from "./cues";

/** A key press in a field or with a modifier is not a cue. */
function isTyping(event: KeyboardEvent): boolean {
  if (event.ctrlKey || event.metaKey || event.altKey) return true;
  const target = event.target;
  if (!(target instanceof HTMLElement)) return false;
  return ["INPUT", "TEXTAREA", "SELECT"].includes(target.tagName) || target.isContentEditable;
}

/** Number keys give cues while `enabled` (`keys`: "1" -> the first cue …). */
export function useCueKeys(keys: ReadonlyMap<string, Cue>, enabled: boolean, onCue: (cue: Cue) => void): void {
  const latest = useRef(onCue);
  latest.current = onCue;

  useEffect(() => {
    if (!enabled) return;
    const onKey = (event: KeyboardEvent) => {
      if (event.defaultPrevented || isTyping(event)) return;
      const cue = keys.get(event.key);
      if (cue === undefined) return;
      event.preventDefault();
      // A held key (or a tremor) must not give the same cue again and again.
      if (!event.repeat) latest.current(cue);
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [keys, enabled]);
}
