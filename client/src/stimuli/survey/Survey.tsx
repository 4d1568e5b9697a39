import type { PostExperimentQuestionnaireSpec, SurveySpec } from "../../api/types";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { MissingAnswersNotice, QuestionList } from "../../questions/QuestionList";
import { useAnswerForm } from "../../questions/useAnswerForm";
import { unmovedHint } from "../../questions/answers";
import { labelOr, questionsOf } from "../../lib/spec";
import type { StimulusProps } from "../types";

/** `survey`: questions and a submit button (`submitLabel`). Response `{"answers": {…}}`. */
export function Survey({ spec, filesBase, submit, busy, rejection }: StimulusProps<SurveySpec | PostExperimentQuestionnaireSpec>) {
  const questions = questionsOf(spec);
  const form = useAnswerForm(questions, rejection?.errors ?? null);
  const label = labelOr(spec.submitLabel, labelOr(spec.continueLabel, "Submit"));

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
        <Continuation
          mode={questions.length > 0 ? "button" : spec.continueWith}
          label={label}
          disabled={busy || form.unmoved.length > 0}
          hint={unmovedHint(form.unmoved)}
          onContinue={onContinue}
        />
      }
    >
      <QuestionList questions={questions} form={form} disabled={busy} />
    </Content>
  );
}
