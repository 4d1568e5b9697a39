import type { StimulusProps } from "../stimuli/types";
import { Content } from "./Content";
import { Continuation } from "./Continuation";

/**
 * Stand-in for the active (robot) stimuli until the live websocket renderer exists.
 * Response `{"skipped": true}`.
 */
export function ActivePlaceholder({ trial, spec, filesBase, submit, busy }: StimulusProps) {
  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      continuation={
        <Continuation mode="button" label="Skip this part and continue" disabled={busy} onContinue={() => submit({ skipped: true })} />
      }
    >
      <div className="notice-box" data-testid="active-placeholder">
        <p>
          <strong>Live simulation for this stimulus is not available yet in this build.</strong>
        </p>
        <p>
          This part of the study (“{trial.trial_type}”) would show a live robot simulation. You can skip it and continue with the study.
        </p>
      </div>
    </Content>
  );
}
