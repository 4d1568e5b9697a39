import { useEffect, useRef, useState } from "react";
import type { TrialSpec } from "../api/types";
import { Continuation } from "../components/Continuation";
import { SafeHtml } from "../components/SafeHtml";
import { continueLabel } from "../lib/spec";
import type { DoneMessage } from "./protocol";

/** A key press right after the goal does not skip the post-trial text: the continuation waits this long. */
const CONTINUE_ARM_MS = 600;

/** The side panel once the trial is over: the outcome, the post-trial text and the way on (armed after `CONTINUE_ARM_MS`). */
export function LiveDone({
  done,
  spec,
  filesBase,
  onContinue,
}: {
  done: DoneMessage;
  spec: TrialSpec;
  filesBase: string;
  onContinue: () => void;
}) {
  const [armed, setArmed] = useState(false);
  const doneRef = useRef<HTMLDivElement | null>(null);
  useEffect(() => {
    doneRef.current?.focus({ preventScroll: false });
    const timer = setTimeout(() => setArmed(true), CONTINUE_ARM_MS);
    return () => clearTimeout(timer);
  }, []);

  return (
    <div className="live-done" data-testid="live-done" data-success={done.success ? "true" : "false"} ref={doneRef} tabIndex={-1}>
      <p className={done.success ? "live-outcome success" : "live-outcome"} role="status">
        {done.success ? "Goal reached!" : outcomeText(done)}
      </p>
      {spec.postText ? <SafeHtml html={spec.postText} filesBase={filesBase} className="post-text" /> : null}
      <div className="continuation">
        <Continuation mode={spec.continueWith} label={continueLabel(spec)} disabled={!armed} onContinue={onContinue} />
      </div>
    </div>
  );
}

function outcomeText(done: DoneMessage): string {
  if (done.summary.timed_out === true) return "Time is up.";
  return "This part is over.";
}
