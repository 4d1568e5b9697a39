import type { CSSProperties, ReactNode } from "react";
import type { Question } from "../api/types";
import { likertPoints, requiresMovement, sliderBounds, sliderInitial, type DraftValue } from "./answers";

export interface QuestionFieldProps {
  question: Question;
  /** Unique prefix for element ids of this question. */
  domId: string;
  value: DraftValue | undefined;
  error: string | undefined;
  onChange: (value: DraftValue) => void;
  disabled?: boolean;
}

function RequiredMark({ required }: { required: boolean }) {
  return required ? <span className="required-mark"> (required)</span> : <span className="optional-mark"> (optional)</span>;
}

function FieldError({ id, error }: { id: string; error: string | undefined }) {
  if (!error) return null;
  return (
    <p className="field-error" id={id} data-testid="field-error">
      {error}
    </p>
  );
}

/** The label of point `p` (1-based) of a scale: its anchor, when given. */
export function anchorFor(q: Question, p: number): string | null {
  const anchors = q.anchors ?? [];
  const points = likertPoints(q);
  if (anchors.length === points) return anchors[p - 1] ?? null;
  if (anchors.length === 2) {
    // Only the two ends are named.
    if (p === 1) return anchors[0] ?? null;
    if (p === points) return anchors[1] ?? null;
  }
  return null;
}

/** Keys that move a range input (each counts as setting an untouched slider). */
const SLIDER_KEYS = new Set(["ArrowLeft", "ArrowRight", "ArrowUp", "ArrowDown", "Home", "End", "PageUp", "PageDown"]);

function range(n: number): number[] {
  return Array.from({ length: n }, (_, i) => i + 1);
}

function Group({
  q,
  domId,
  error,
  children,
  className,
}: {
  q: Question;
  domId: string;
  error: string | undefined;
  children: ReactNode;
  className?: string;
}) {
  const errId = `${domId}-error`;
  return (
    <fieldset
      className={className ? `question-group ${className}` : "question-group"}
      aria-describedby={error ? errId : undefined}
      aria-invalid={error ? true : undefined}
    >
      <legend className="question-text">
        {q.text}
        <RequiredMark required={q.required} />
      </legend>
      <FieldError id={errId} error={error} />
      {children}
    </fieldset>
  );
}

export function QuestionField({ question: q, domId, value, error, onChange, disabled = false }: QuestionFieldProps) {
  const inputId = `${domId}-input`;
  const errId = `${domId}-error`;
  const describedBy = error ? errId : undefined;
  const invalid = error ? true : undefined;
  const options = q.options ?? [];

  const label = (
    <label className="question-text" htmlFor={inputId}>
      {q.text}
      <RequiredMark required={q.required} />
    </label>
  );

  switch (q.type) {
    case "text":
    case "number":
      return (
        <>
          {label}
          <FieldError id={errId} error={error} />
          <input
            id={inputId}
            className="input"
            type={q.type === "number" ? "number" : "text"}
            inputMode={q.type === "number" ? "decimal" : undefined}
            min={q.type === "number" && typeof q.min === "number" ? q.min : undefined}
            max={q.type === "number" && typeof q.max === "number" ? q.max : undefined}
            step={q.type === "number" ? (typeof q.step === "number" ? q.step : "any") : undefined}
            value={typeof value === "string" || typeof value === "number" ? value : ""}
            placeholder={q.placeholder ?? undefined}
            aria-required={q.required || undefined}
            aria-invalid={invalid}
            aria-describedby={describedBy}
            disabled={disabled}
            onChange={(e) => onChange(e.target.value)}
          />
        </>
      );
    case "textarea":
      return (
        <>
          {label}
          <FieldError id={errId} error={error} />
          <textarea
            id={inputId}
            className="input textarea"
            rows={5}
            value={typeof value === "string" ? value : ""}
            placeholder={q.placeholder ?? undefined}
            aria-required={q.required || undefined}
            aria-invalid={invalid}
            aria-describedby={describedBy}
            disabled={disabled}
            onChange={(e) => onChange(e.target.value)}
          />
        </>
      );
    case "slider": {
      const { min, max, step } = sliderBounds(q);
      const untouched = typeof value !== "number";
      // An untouched slider (see requireMovement) shows where it starts but has no answer yet.
      const current = untouched ? sliderInitial(q) : value;
      const outputId = `${domId}-value`;
      const ends = `${domId}-ends`;
      // Clicking the current value, or an arrow key at an end, fires no change: it sets it.
      const set = (el: HTMLInputElement) => {
        if (typeof value !== "number") onChange(Number(el.value));
      };
      return (
        <>
          {label}
          <FieldError id={errId} error={error} />
          <div className={untouched && requiresMovement(q) ? "slider slider-untouched" : "slider"} data-untouched={untouched || undefined}>
            <input
              id={inputId}
              className="slider-input"
              type="range"
              min={min}
              max={max}
              step={step}
              value={current}
              aria-invalid={invalid}
              aria-describedby={[describedBy, ends].filter(Boolean).join(" ")}
              aria-valuetext={untouched ? `${current}, not set yet` : String(current)}
              disabled={disabled}
              onChange={(e) => onChange(Number(e.target.value))}
              onClick={(e) => set(e.currentTarget)}
              onKeyDown={(e) => {
                if (SLIDER_KEYS.has(e.key)) set(e.currentTarget);
              }}
            />
            <output className="slider-value" id={outputId} htmlFor={inputId} aria-live="polite">
              {untouched ? "–" : current}
            </output>
          </div>
          <div className="slider-ends" id={ends}>
            <span className="slider-min">{q.minDescription ?? String(min)}</span>
            <span className="slider-max">{q.maxDescription ?? String(max)}</span>
          </div>
        </>
      );
    }
    case "dropdown":
      return (
        <>
          {label}
          <FieldError id={errId} error={error} />
          <select
            id={inputId}
            className="input select"
            value={typeof value === "string" ? value : ""}
            aria-required={q.required || undefined}
            aria-invalid={invalid}
            aria-describedby={describedBy}
            disabled={disabled}
            onChange={(e) => onChange(e.target.value)}
          >
            <option value="">{q.placeholder ?? "Choose…"}</option>
            {options.map((o) => (
              <option key={o} value={o}>
                {o}
              </option>
            ))}
          </select>
        </>
      );
    case "single":
      return (
        <Group q={q} domId={domId} error={error}>
          <div className="choices">
            {options.map((o) => (
              <label key={o} className="choice">
                <input type="radio" name={inputId} value={o} checked={value === o} disabled={disabled} onChange={() => onChange(o)} />
                <span>{o}</span>
              </label>
            ))}
          </div>
        </Group>
      );
    case "multiple": {
      const chosen = Array.isArray(value) ? value : [];
      return (
        <Group q={q} domId={domId} error={error}>
          <div className="choices">
            {options.map((o) => (
              <label key={o} className="choice">
                <input
                  type="checkbox"
                  name={inputId}
                  value={o}
                  checked={chosen.includes(o)}
                  disabled={disabled}
                  onChange={(e) => onChange(e.target.checked ? [...chosen.filter((c) => c !== o), o] : chosen.filter((c) => c !== o))}
                />
                <span>{o}</span>
              </label>
            ))}
          </div>
        </Group>
      );
    }
    case "likert": {
      const points = range(likertPoints(q));
      return (
        <Group q={q} domId={domId} error={error} className="likert">
          <div className="likert-row" style={{ "--points": points.length } as CSSProperties}>
            {points.map((p) => {
              const anchor = anchorFor(q, p);
              return (
                <label key={p} className="likert-point">
                  <input type="radio" name={inputId} value={p} checked={value === p} disabled={disabled} onChange={() => onChange(p)} />
                  <span className="likert-number">{p}</span>
                  {anchor ? <span className="likert-anchor">{anchor}</span> : null}
                </label>
              );
            })}
          </div>
        </Group>
      );
    }
    case "likert-matrix": {
      const points = range(likertPoints(q));
      const items = q.items ?? [];
      const matrix = typeof value === "object" && value !== null && !Array.isArray(value) ? value : {};
      return (
        <Group q={q} domId={domId} error={error} className="likert-matrix">
          <p className="matrix-key" aria-hidden="true">
            {points.map((p) => `${p}${anchorFor(q, p) ? ` ${anchorFor(q, p)}` : ""}`).join(" · ")}
          </p>
          <div className="matrix-scroll">
            <table className="matrix" style={{ "--points": points.length } as CSSProperties}>
              <thead>
                <tr>
                  <td />
                  {points.map((p) => (
                    <th key={p} scope="col">
                      <span className="likert-number">{p}</span>
                      {anchorFor(q, p) ? <span className="likert-anchor">{anchorFor(q, p)}</span> : null}
                    </th>
                  ))}
                </tr>
              </thead>
              <tbody>
                {items.map((item) => {
                  const missing = Boolean(error) && typeof matrix[item.id] !== "number";
                  return (
                    <tr key={item.id} className={missing ? "missing" : undefined} data-item-id={item.id}>
                      <th scope="row">{item.text}</th>
                      {points.map((p) => (
                        <td key={p} data-point={p}>
                          <input
                            type="radio"
                            name={`${inputId}-${item.id}`}
                            value={p}
                            checked={matrix[item.id] === p}
                            disabled={disabled}
                            aria-label={`${item.text}: ${anchorFor(q, p) ?? p}`}
                            onChange={() => onChange({ ...matrix, [item.id]: p })}
                          />
                        </td>
                      ))}
                    </tr>
                  );
                })}
              </tbody>
            </table>
          </div>
        </Group>
      );
    }
    default:
      return (
        <p className="question-text">
          {q.text} <em>(this kind of question, “{q.type}”, is not supported)</em>
        </p>
      );
  }
}
