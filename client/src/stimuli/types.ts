import type { ComponentType } from "react";
import type { ErrorItem, JsonValue, Trial, TrialSpec } from "../api/types";

/** What every stimulus component gets from the trial host; `spec` is `trial.spec`, narrowed to the component's types. */
export interface StimulusProps<S extends TrialSpec = TrialSpec> {
  trial: Trial;
  spec: S;
  /** The experiment's folder (`/files/<slug>/`): relative media resolve against it. */
  filesBase: string;
  /** Sends the trial's response; ignored while a result is already being sent. */
  submit: (response: JsonValue) => void;
  /** A result of this trial is being sent (or waiting for a retry). */
  busy: boolean;
  /** The server refused the last response of this trial (422 etc.). */
  rejection: { message: string; errors: ErrorItem[] } | null;
}

export type StimulusComponent<S extends TrialSpec = TrialSpec> = ComponentType<StimulusProps<S>>;
