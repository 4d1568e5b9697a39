import { useCallback, useRef, useState } from "react";
import type { WorldEvent } from "./protocol";
import type { WorldRenderer } from "./renderer";

/** Event messages stay this long (ms). */
export const NOTE_MS = 1800;

export interface EventNote<Scene> {
  /** The text under the canvas (null: none). */
  note: string | null;
  /** Shows the newest of `events` the renderer can put in words, for `NOTE_MS`. */
  show: (events: WorldEvent[], scene: Scene) => void;
  /** Takes the note away once its time is up (called on every animation frame). */
  expire: (now: number) => void;
}

/**
 * `useEventNote`: the note under the canvas that says what just happened in the world (the
 * renderer's `describeEvent`). Owns its text and how long it stays; re-renders only when the
 * text changes or goes.
 */
export function useEventNote<Scene, Snap>(renderer: WorldRenderer<Scene, Snap>): EventNote<Scene> {
  const [note, setNote] = useState<string | null>(null);
  const noteRef = useRef<{ text: string; until: number } | null>(null);

  const show = useCallback(
    (events: WorldEvent[], scene: Scene) => {
      if (!renderer.describeEvent) return;
      for (const event of events) {
        const text = renderer.describeEvent(event, scene);
        if (!text) continue;
        const now = performance.now();
        const current = noteRef.current;
        noteRef.current = { text, until: now + NOTE_MS };
        if (!current || current.text !== text || current.until < now) setNote(text);
      }
    },
    [renderer],
  );

  const expire = useCallback((now: number) => {
    const current = noteRef.current;
    if (current && current.until < now) {
      noteRef.current = null;
      setNote(null);
    }
  }, []);

  return { note, show, expire };
}
