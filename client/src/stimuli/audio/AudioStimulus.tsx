import { MediaStimulus } from "../../components/MediaStimulus";
import { str } from "../../lib/spec";
import type { StimulusProps } from "../types";

/** `audio`: `src`, `mustComplete` (default true), `questions`. */
export function AudioStimulus(props: StimulusProps) {
  return <MediaStimulus {...props} kind="audio" src={str(props.spec, "src") ?? ""} />;
}
