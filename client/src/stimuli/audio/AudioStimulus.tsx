import type { AudioSpec } from "../../api/types";
import { MediaStimulus } from "../../components/MediaStimulus";
import type { StimulusProps } from "../types";

/** `audio`: `src`, `mustComplete` (default true), `autoplay`, `questions`. */
export function AudioStimulus(props: StimulusProps<AudioSpec>) {
  return <MediaStimulus {...props} />;
}
