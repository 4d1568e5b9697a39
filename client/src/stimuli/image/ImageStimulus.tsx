import { useEffect, useState } from "react";
import type { ImageSpec } from "../../api/types";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { MissingAnswersNotice, QuestionList } from "../../questions/QuestionList";
import { useAnswerForm } from "../../questions/useAnswerForm";
import { unmovedHint } from "../../questions/answers";
import { continueLabel, questionsOf } from "../../lib/spec";
import { resolveMediaUrl } from "../../lib/urls";
import type { StimulusProps } from "../types";

/**
 * `image`: a picture, optional caption and questions. With `durationMs` the picture is
 * shown for that long: without questions the trial then continues by itself, with
 * questions the picture is hidden and the questions stay. Response `{"answers": {…}}`.
 */
export function ImageStimulus({ spec, filesBase, submit, busy, rejection }: StimulusProps<ImageSpec>) {
  const questions = questionsOf(spec);
  const form = useAnswerForm(questions, rejection?.errors ?? null);
  const src = resolveMediaUrl(spec.src, filesBase);
  const { caption, durationMs } = spec;
  const timed = durationMs !== undefined && durationMs > 0;
  const [expired, setExpired] = useState(false);
  const [failed, setFailed] = useState(false);

  useEffect(() => {
    if (!timed) return;
    const timer = setTimeout(() => setExpired(true), durationMs);
    return () => clearTimeout(timer);
  }, [timed, durationMs]);

  const autoContinue = timed && questions.length === 0;
  useEffect(() => {
    if (autoContinue && expired) submit({ answers: {} });
  }, [autoContinue, expired, submit]);

  const onContinue = () => {
    const answers = form.collect();
    if (answers) submit({ answers });
  };

  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      notice={<MissingAnswersNotice count={Object.keys(form.errors).length} />}
      continuation={
        autoContinue ? null : (
          <Continuation
            mode={spec.continueWith}
            label={continueLabel(spec)}
            disabled={busy || form.unmoved.length > 0}
            hint={unmovedHint(form.unmoved)}
            onContinue={onContinue}
          />
        )
      }
    >
      {timed && expired ? null : (
        <figure className="figure">
          {failed ? (
            <p className="error-box" role="alert" data-testid="media-error">
              The picture could not be loaded.
            </p>
          ) : (
            <img className="stimulus-image" src={src} alt={spec.alt} onError={() => setFailed(true)} data-testid="stimulus-image" />
          )}
          {caption ? <figcaption>{caption}</figcaption> : null}
        </figure>
      )}
      <QuestionList questions={questions} form={form} disabled={busy} />
    </Content>
  );
}
