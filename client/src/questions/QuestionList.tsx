import { useId } from "react";
import type { Question } from "../api/types";
import type { AnswerForm } from "./useAnswerForm";
import { QuestionField } from "./QuestionField";

interface QuestionListProps {
  questions: readonly Question[];
  form: AnswerForm;
  disabled?: boolean;
}

export function QuestionList({ questions, form, disabled = false }: QuestionListProps) {
  const prefix = useId().replace(/[^A-Za-z0-9_-]/g, "");
  if (questions.length === 0) return null;
  return (
    <div className="questions" ref={form.rootRef}>
      {questions.map((q, i) => {
        const error = form.errors[q.id];
        return (
          <div
            key={q.id}
            className={error ? "question has-error" : "question"}
            data-testid={`question-${q.id}`}
            data-question-id={q.id}
            data-question-type={q.type}
          >
            <QuestionField
              question={q}
              domId={`${prefix}-q${i}`}
              value={form.drafts[q.id]}
              error={error}
              disabled={disabled}
              onChange={(v) => form.setValue(q.id, v)}
            />
          </div>
        );
      })}
    </div>
  );
}

/** Shown beside the submit button while some question blocks submission. */
export function MissingAnswersNotice({ count }: { count: number }) {
  if (count === 0) return null;
  return (
    <p className="form-notice" role="alert" data-testid="form-errors">
      {count === 1
        ? "One question still needs an answer — see the message above."
        : `${count} questions still need an answer — see the messages above.`}
    </p>
  );
}
