import { useEffect, useState } from "react";

/** A key pressed just after the last prompt (meant as an answer) does not continue: the way on waits this long (ms). */
export const CONTINUE_ARM_MS = 600;

/** False until `ms` after `active` turned true (and while it is false). */
export function useArmed(active: boolean, ms: number = CONTINUE_ARM_MS): boolean {
  const [armed, setArmed] = useState(false);
  useEffect(() => {
    if (!active) return;
    const timer = setTimeout(() => setArmed(true), ms);
    return () => {
      clearTimeout(timer);
      setArmed(false);
    };
  }, [active, ms]);
  return active && armed;
}
