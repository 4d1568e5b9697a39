import { useEffect, useMemo, useState } from "react";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { MissingAnswersNotice, QuestionList } from "../../questions/QuestionList";
import { useAnswerForm } from "../../questions/useAnswerForm";
import { continueLabel, continueMode, num, questionsOf, str } from "../../lib/spec";
import { resolveMediaUrl } from "../../lib/urls";
import type { StimulusProps } from "../types";

/**
 * `image`: a picture, optional caption and questions. With `durationMs` the picture is
 * shown for that long: without questions the trial then continues by itself, with
 * questions the picture is hidden and the questions stay. Response `{"answers": {…}}`.
 */
export function ImageStimulus({ spec, filesBase, submit, busy, rejection }: StimulusProps) {
  const questions = useMemo(() => questionsOf(spec), [spec]);
  const form = useAnswerForm(questions, rejection?.errors ?? null);
  const src = resolveMediaUrl(str(spec, "src") ?? "", filesBase);
  const caption = str(spec, "caption");
  const durationMs = num(spec, "durationMs");
  const timed = durationMs !== null && durationMs > 0;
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
        autoContinue ? null : <Continuation mode={continueMode(spec)} label={continueLabel(spec)} disabled={busy} onContinue={onContinue} />
      }
    >
      {timed && expired ? null : (
        <figure className="figure">
          {failed ? (
            <p className="error-box" role="alert" data-testid="media-error">
              The picture could not be loaded.
            </p>
          ) : (
            <img className="stimulus-image" src={src} alt={str(spec, "alt") ?? ""} onError={() => setFailed(true)} data-testid="stimulus-image" />
          )}
          {caption ? <figcaption>{caption}</figcaption> : null}
        </figure>
      )}
      <QuestionList questions={questions} form={form} disabled={busy} />
    </Content>
  );
}
