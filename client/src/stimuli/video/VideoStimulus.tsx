import { MediaStimulus } from "../../components/MediaStimulus";
import { str } from "../../lib/spec";
import type { StimulusProps } from "../types";

/** `video`: `src` (legacy `videoLink`), `mustComplete` (default true), `autoplay`, `questions`. */
export function VideoStimulus(props: StimulusProps) {
  const src = str(props.spec, "src") || str(props.spec, "videoLink") || "";
  return <MediaStimulus {...props} kind="video" src={src} />;
}
