import { useLayoutEffect, useRef } from "react";
import type { DeviceAnswers } from "./deviceAnswers";

/**
 * Opens the device window `token` while it is not null (a prompt shown, a page ready):
 * `onAction` gets the device action that counts in it (`DeviceAnswers`' rule). A new token is
 * a new window; null, or unmounting, closes it.
 *
 * Layout effects, so the window opens and closes in the same commit as what it belongs to
 * (a prompt in the page has its window open, with the listener of that render): a poll on the
 * next animation frame never falls between the two, however busy the page is.
 */
export function useAnswerWindow(answers: DeviceAnswers | null, token: string | null, onAction: (action: string) => void): void {
  const latest = useRef(onAction);
  useLayoutEffect(() => {
    latest.current = onAction;
  }, [onAction]);

  useLayoutEffect(() => {
    if (answers === null || token === null) return undefined;
    answers.open(token, (action) => latest.current(action));
    return () => answers.close(token);
  }, [answers, token]);
}
