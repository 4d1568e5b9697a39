import { useCallback, useEffect, useMemo, useRef, useState, type RefObject } from "react";
import type { ErrorItem, JsonValue, Question } from "../api/types";
import {
  firstInvalid,
  initialDrafts,
  serverErrorsByQuestion,
  shapeAnswers,
  validateAnswers,
  validateQuestion,
  unmovedSliders,
  type AnswerErrors,
  type DraftValue,
  type Drafts,
} from "./answers";

/** Moves focus to the first field of the question `id` inside `root`. */
export function focusQuestion(root: HTMLElement | null, id: string): void {
  if (!root) return;
  const wrapper = Array.from(root.querySelectorAll<HTMLElement>("[data-question-id]")).find((el) => el.dataset["questionId"] === id);
  if (!wrapper) return;
  const target =
    wrapper.querySelector<HTMLElement>("input:checked:not([disabled])") ??
    wrapper.querySelector<HTMLElement>("input:not([disabled]), select:not([disabled]), textarea:not([disabled])");
  target?.focus();
  if (typeof wrapper.scrollIntoView === "function") wrapper.scrollIntoView({ block: "center", behavior: "smooth" });
}

export interface AnswerForm {
  drafts: Drafts;
  errors: AnswerErrors;
  setValue: (id: string, value: DraftValue) => void;
  /** Validates; returns the shaped answers, or null (errors shown, focus on the first one). */
  collect: () => Record<string, JsonValue> | null;
  rootRef: RefObject<HTMLDivElement | null>;
  /** Required sliders not yet moved or set: while any is left the way on stays disabled. */
  unmoved: Question[];
}

export function useAnswerForm(questions: readonly Question[], serverErrors: readonly ErrorItem[] | null): AnswerForm {
  const [drafts, setDrafts] = useState<Drafts>(() => initialDrafts(questions));
  const [errors, setErrors] = useState<AnswerErrors>({});
  const attempted = useRef(false);
  const rootRef = useRef<HTMLDivElement | null>(null);

  const setValue = useCallback(
    (id: string, value: DraftValue) => {
      setDrafts((prev) => ({ ...prev, [id]: value }));
      if (attempted.current) {
        const q = questions.find((x) => x.id === id);
        const problem = q ? validateQuestion(q, value) : null;
        setErrors((prev) => {
          const next = { ...prev };
          if (problem) next[id] = problem;
          else delete next[id];
          return next;
        });
      }
    },
    [questions],
  );

  const collect = useCallback((): Record<string, JsonValue> | null => {
    attempted.current = true;
    const found = validateAnswers(questions, drafts);
    setErrors(found);
    const first = firstInvalid(questions, found);
    if (first !== null) {
      focusQuestion(rootRef.current, first);
      return null;
    }
    return shapeAnswers(questions, drafts);
  }, [questions, drafts]);

  // The server refused answers: show its messages beside the questions they name.
  useEffect(() => {
    if (!serverErrors || serverErrors.length === 0) return;
    const mapped = serverErrorsByQuestion(questions, serverErrors);
    if (Object.keys(mapped).length === 0) return;
    attempted.current = true;
    setErrors((prev) => ({ ...prev, ...mapped }));
    const first = firstInvalid(questions, mapped);
    if (first !== null) focusQuestion(rootRef.current, first);
  }, [serverErrors, questions]);

  const unmoved = useMemo(() => unmovedSliders(questions, drafts), [questions, drafts]);

  return { drafts, errors, setValue, collect, rootRef, unmoved };
}
