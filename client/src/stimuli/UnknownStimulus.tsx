import { Content } from "../components/Content";
import { Continuation } from "../components/Continuation";
import type { StimulusProps } from "./types";

/** A stimulus type this build does not know: said plainly, and skippable (`{"skipped": true}`). */
export function UnknownStimulus({ trial, spec, filesBase, submit, busy }: StimulusProps) {
  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      continuation={
        <Continuation mode="button" label="Skip this part and continue" disabled={busy} onContinue={() => submit({ skipped: true })} />
      }
    >
      <div className="notice-box" data-testid="unknown-stimulus">
        <p>This part of the study (“{spec.stimulusType || trial.trial_type}”) cannot be shown in this version of the page.</p>
      </div>
    </Content>
  );
}
