import type { Trial } from "../api/types";
import { activeStimuli } from "./active";
import { ActivePlaceholder } from "./active/ActivePlaceholder";
import { AudioStimulus } from "./audio/AudioStimulus";
import { Consent } from "./consent/Consent";
import { ImageStimulus } from "./image/ImageStimulus";
import { PostExperimentQuestionnaire } from "./post-experiment-questionnaire/PostExperimentQuestionnaire";
import { Survey } from "./survey/Survey";
import { TextDisplay } from "./text-display/TextDisplay";
import type { StimulusComponent } from "./types";
import { VideoStimulus } from "./video/VideoStimulus";
import { UnknownStimulus } from "./UnknownStimulus";

/** stimulusType → component. Adding a type: its folder under stimuli/, and one line here. */
export const registry: Readonly<Record<string, StimulusComponent>> = {
  "text-display": TextDisplay,
  consent: Consent,
  image: ImageStimulus,
  audio: AudioStimulus,
  video: VideoStimulus,
  survey: Survey,
  "post-experiment-questionnaire": PostExperimentQuestionnaire,
  ...activeStimuli,
};

export function stimulusTypeOf(trial: Trial): string {
  return trial.spec.stimulusType || trial.trial_type;
}

export function componentFor(trial: Trial): StimulusComponent {
  const type = stimulusTypeOf(trial);
  const known = Object.prototype.hasOwnProperty.call(registry, type) ? registry[type] : undefined;
  if (known) return known;
  return trial.active ? ActivePlaceholder : UnknownStimulus;
}
