import type { VideoSpec } from "../../api/types";
import { MediaStimulus } from "../../components/MediaStimulus";
import type { StimulusProps } from "../types";

/** `video`: `src` (the server maps RemoteHRI's `videoLink` onto it), `mustComplete` (default true), `autoplay`, `questions`. */
export function VideoStimulus(props: StimulusProps<VideoSpec>) {
  return <MediaStimulus {...props} />;
}
