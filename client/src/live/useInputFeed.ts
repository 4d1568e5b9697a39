import { useEffect } from "react";
import { useGamepad } from "../input/useGamepad";
import type { InputSender } from "./inputSender";
import { HEARTBEAT_MS, heartbeatDue, shouldPreventDefault, startsHold } from "./keys";

/**
 * `useInputFeed`: the participant's input while the trial runs. Owns the window's key, blur and
 * visibility listeners, the heartbeat that re-sends the held input (so the server never sees it
 * go stale) and, with `gamepad`, the pad polled on every animation frame; each change goes out
 * through `sender` at once.
 */
export function useInputFeed(sender: InputSender, { running, gamepad }: { running: boolean; gamepad: boolean }): void {
  // --- the keyboard ---
  useEffect(() => {
    if (!running) return;
    const { keys, send } = sender;
    const onKeyDown = (event: KeyboardEvent) => {
      if (shouldPreventDefault(event)) event.preventDefault();
      if (event.repeat || !startsHold(event)) return;
      if (keys.down(event.key, performance.now())) send();
    };
    const onKeyUp = (event: KeyboardEvent) => {
      if (shouldPreventDefault(event)) event.preventDefault();
      if (keys.up(event.key, performance.now())) send();
    };
    const releaseAll = () => {
      if (keys.releaseAll(performance.now())) send();
    };
    const onVisibility = () => {
      const hidden = document.visibilityState === "hidden";
      if (hidden) releaseAll();
      sender.visibility(hidden);
    };
    const heartbeat = setInterval(() => {
      if (sender.socket?.isOpen && heartbeatDue(performance.now(), sender.lastSentAt)) send();
    }, HEARTBEAT_MS / 4);
    window.addEventListener("keydown", onKeyDown);
    window.addEventListener("keyup", onKeyUp);
    window.addEventListener("blur", releaseAll);
    document.addEventListener("visibilitychange", onVisibility);
    return () => {
      clearInterval(heartbeat);
      window.removeEventListener("keydown", onKeyDown);
      window.removeEventListener("keyup", onKeyUp);
      window.removeEventListener("blur", releaseAll);
      document.removeEventListener("visibilitychange", onVisibility);
    };
  }, [running, sender]);

  // --- the gamepad: polled every frame, sent when what the server reads changes ---
  useGamepad(running && gamepad && sender.feed !== null, (state) => {
    if (sender.feed?.poll(state)) sender.send();
  });
}
