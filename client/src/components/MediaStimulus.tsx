import { useCallback, useRef, useState } from "react";
import type { AudioSpec, VideoSpec } from "../api/types";
import { Content } from "./Content";
import { Continuation } from "./Continuation";
import { MissingAnswersNotice, QuestionList } from "../questions/QuestionList";
import { useAnswerForm } from "../questions/useAnswerForm";
import { unmovedHint } from "../questions/answers";
import { playedSeconds } from "../lib/media";
import { continueLabel, passthroughText, questionsOf } from "../lib/spec";
import { resolveMediaUrl } from "../lib/urls";
import type { StimulusProps } from "../stimuli/types";

/**
 * An HTML5 audio or video element with optional questions. With `mustComplete`
 * (default true) the way on stays disabled until the media ended; a media file that
 * cannot be loaded says so and lets the participant continue.
 * Response `{"answers": {…}, "media": {"ended": bool, "played_s": number}}`.
 */
export function MediaStimulus({ spec, filesBase, submit, busy, rejection }: StimulusProps<AudioSpec | VideoSpec>) {
  const kind = spec.stimulusType;
  const questions = questionsOf(spec);
  const form = useAnswerForm(questions, rejection?.errors ?? null);
  const mediaRef = useRef<HTMLMediaElement | null>(null);
  const [ended, setEnded] = useState(false);
  const [failed, setFailed] = useState(false);
  const { mustComplete, autoplay } = spec;
  const url = resolveMediaUrl(spec.src, filesBase);
  // `captions` (video only): a WebVTT file, resolved against the experiment's folder like `src`.
  const captions = spec.stimulusType === "video" && spec.captions ? resolveMediaUrl(spec.captions, filesBase) : "";
  // Not a key of the server's audio/video specs: an experiment file's own `caption` passes through.
  const caption = passthroughText(spec, "caption");
  const blocked = mustComplete && !ended && !failed;
  const noun = kind === "video" ? "video" : "recording";

  const setRef = useCallback((el: HTMLMediaElement | null) => {
    mediaRef.current = el;
  }, []);

  const onError = () => setFailed(true);

  const onContinue = () => {
    if (blocked) return;
    const answers = form.collect();
    if (!answers) return;
    const el = mediaRef.current;
    const played = el ? playedSeconds(el.played) : 0;
    submit({ answers, media: { ended, played_s: played } });
  };

  const common = {
    src: url || undefined,
    controls: true,
    preload: "auto" as const,
    autoPlay: autoplay,
    onEnded: () => setEnded(true),
    onError,
    "data-testid": `stimulus-${kind}`,
  };

  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      notice={<MissingAnswersNotice count={Object.keys(form.errors).length} />}
      continuation={
        <Continuation
          mode={questions.length > 0 ? "button" : spec.continueWith}
          label={continueLabel(spec)}
          disabled={busy || blocked || form.unmoved.length > 0}
          hint={
            blocked
              ? `Please ${kind === "video" ? "watch the video" : "listen to the recording"} to the end to continue.`
              : unmovedHint(form.unmoved)
          }
          onContinue={onContinue}
        />
      }
    >
      {failed || !url ? (
        <div className="error-box" role="alert" data-testid="media-error">
          <p className="error-title">The {noun} could not be loaded.</p>
          <p>You can continue with the study.</p>
        </div>
      ) : kind === "video" ? (
        <video ref={setRef} className="stimulus-video" playsInline {...common}>
          {captions ? (
            <track
              kind="captions"
              src={captions}
              srcLang={spec.captionsLanguage}
              label={spec.captionsLabel}
              default
              data-testid="video-captions"
            />
          ) : null}
          Your browser cannot play this video.
        </video>
      ) : (
        <audio ref={setRef} className="stimulus-audio" {...common}>
          Your browser cannot play this recording.
        </audio>
      )}
      {caption ? <p className="caption">{caption}</p> : null}
      <QuestionList questions={questions} form={form} disabled={busy} />
    </Content>
  );
}
