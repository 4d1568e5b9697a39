import type { SpecOf, StimulusType, Trial, TrialSpec } from "../api/types";
import { activeStimuli } from "./active";
import { ActivePlaceholder } from "../components/ActivePlaceholder";
import { AssistanceTuning } from "./assistance-tuning/AssistanceTuning";
import { AudioStimulus } from "./audio/AudioStimulus";
import { Consent } from "./consent/Consent";
import { DeviceCheck } from "./device-check/DeviceCheck";
import { ImageStimulus } from "./image/ImageStimulus";
import { InterfaceCalibration } from "./interface-calibration/InterfaceCalibration";
import { PostExperimentQuestionnaire } from "./post-experiment-questionnaire/PostExperimentQuestionnaire";
import { Survey } from "./survey/Survey";
import { TextDisplay } from "./text-display/TextDisplay";
import type { StimulusComponent } from "./types";
import { VideoStimulus } from "./video/VideoStimulus";
import { UnknownStimulus } from "./UnknownStimulus";

/** One component per `stimulusType` of the server, each typed with that type's spec. */
export type Registry = { [K in StimulusType]: StimulusComponent<SpecOf<K>> };

/** stimulusType → component. Adding a type: its folder under stimuli/, and one line here. */
export const registry: Readonly<Registry> = {
  "text-display": TextDisplay,
  consent: Consent,
  image: ImageStimulus,
  audio: AudioStimulus,
  video: VideoStimulus,
  survey: Survey,
  "post-experiment-questionnaire": PostExperimentQuestionnaire,
  "assistance-tuning": AssistanceTuning,
  "interface-calibration": InterfaceCalibration,
  "device-check": DeviceCheck,
  ...activeStimuli,
};

export function isStimulusType(type: string): type is StimulusType {
  return Object.hasOwn(registry, type);
}

/** The component of `type`, typed to take that type's spec. */
function lookup<K extends StimulusType>(type: K): StimulusComponent<SpecOf<K>> {
  return registry[type];
}

export function stimulusTypeOf(trial: Trial): string {
  return trial.spec.stimulusType || trial.trial_type;
}

export function componentFor(trial: Trial): StimulusComponent<TrialSpec> {
  // A server newer than this build may send a type it does not know yet.
  const type: string = trial.spec.stimulusType;
  if (isStimulusType(type)) return lookup(type);
  return trial.active ? ActivePlaceholder : UnknownStimulus;
}
