import { useEffect, useRef } from "react";
import type { DeviceAnswers } from "./deviceAnswers";

/**
 * Opens the device window `token` while it is not null (a prompt shown, a page ready):
 * `onAction` gets the device action that counts in it (`DeviceAnswers`' rule). A new token is
 * a new window; null, or unmounting, closes it.
 */
export function useAnswerWindow(answers: DeviceAnswers | null, token: string | null, onAction: (action: string) => void): void {
  const latest = useRef(onAction);
  useEffect(() => {
    latest.current = onAction;
  }, [onAction]);

  useEffect(() => {
    if (answers === null || token === null) return undefined;
    answers.open(token, (action) => latest.current(action));
    return () => answers.close(token);
  }, [answers, token]);
}
