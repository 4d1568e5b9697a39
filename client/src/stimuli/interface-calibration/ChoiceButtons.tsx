import { keysOf, labelOf } from "./calibrationKeys";

interface ChoiceButtonsProps {
  choices: readonly string[];
  labels: Readonly<Record<string, string>>;
  keys: Readonly<Record<string, string>>;
  /** Between two prompts: the buttons stay (and keep focus, for switch access) but answer nothing. */
  waiting: boolean;
  onChoice: (choice: string) => void;
}

/** internal-model: one button per interface-level action, with the keys that also give it. */
export function ChoiceButtons({ choices, labels, keys, waiting, onChoice }: ChoiceButtonsProps) {
  return (
    // biome-ignore lint/a11y/useSemanticElements: a <fieldset> would bring its own border, padding and min-width into the layout; role="group" is the same semantics.
    <div className="calibration-choices" role="group" aria-label="Your answer">
      {choices.map((choice) => {
        const shortcut = keysOf(keys, choice);
        return (
          <button
            key={choice}
            type="button"
            className="btn calibration-choice"
            data-testid={`calibration-choice-${choice}`}
            aria-disabled={waiting || undefined}
            onClick={() => {
              if (!waiting) onChoice(choice);
            }}
          >
            <span className="calibration-choice-label">{labelOf(labels, choice)}</span>
            {shortcut.length > 0 ? (
              <span className="calibration-choice-keys" aria-hidden="true">
                {shortcut.map((k) => (
                  <kbd key={k}>{k}</kbd>
                ))}
              </span>
            ) : null}
          </button>
        );
      })}
    </div>
  );
}
