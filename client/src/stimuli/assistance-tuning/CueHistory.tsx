import { useId } from "react";
import { CUE_LABELS, type Cue } from "./cues";

interface CueHistoryProps {
  given: readonly Cue[];
  disabled: boolean;
  onUndo: () => void;
}

/** The cues given so far, in order, and a way to take the last one back. */
export function CueHistory({ given, disabled, onUndo }: CueHistoryProps) {
  const titleId = useId();
  const empty = given.length === 0;
  return (
    <section className="tuning-history" aria-labelledby={titleId}>
      <h2 id={titleId} className="tuning-history-title">
        Your changes <span data-testid="tuning-count">({given.length})</span>
      </h2>
      <div aria-live="polite">
        {empty ? (
          <p className="tuning-history-empty">No changes asked for yet.</p>
        ) : (
          <ol className="tuning-history-list" data-testid="tuning-cues">
            {given.map((cue, i) => (
              <li key={i} data-cue={cue}>
                {CUE_LABELS[cue]}
              </li>
            ))}
          </ol>
        )}
      </div>
      <button
        type="button"
        className="btn btn-secondary tuning-undo"
        data-testid="tuning-undo"
        // aria-disabled keeps focus here after undoing the only cue.
        aria-disabled={empty || undefined}
        disabled={disabled}
        onClick={() => {
          if (!empty) onUndo();
        }}
      >
        Undo last
      </button>
    </section>
  );
}
