import { useCallback, useMemo, useState } from "react";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { SafeHtml } from "../../components/SafeHtml";
import { continueLabel } from "../../lib/spec";
import type { StimulusProps } from "../types";
import { CueButtons } from "./CueButtons";
import { CueHistory } from "./CueHistory";
import { cueFromAlternatives, cueKeys, type Cue, type TuningSpec } from "./cues";
import { SpeechToggle } from "./SpeechToggle";
import { useCueKeys } from "./useCueKeys";
import { useSpeechInput } from "./speech";
import "./tuning.css";

function pluralCues(n: number): string {
  return n === 1 ? "1 change" : `${n} changes`;
}

function missingHint(given: number, minCues: number): string | null {
  if (given >= minCues) return null;
  return given === 0 ? `Please ask for ${pluralCues(minCues)} to continue.` : `Please ask for ${minCues - given} more to continue.`;
}

/**
 * `assistance-tuning` (Sec. 7.2.4): the participant asks for more or less assistance with the
 * cues of table 7.1 (buttons, number keys, or speech where the browser can listen).
 * Response `{"cues": [...]}` in the order given.
 */
export function AssistanceTuning({ spec, filesBase, submit, busy }: StimulusProps<TuningSpec>) {
  const [given, setGiven] = useState<readonly Cue[]>([]);
  const [heard, setHeard] = useState<string | null>(null);
  const { cues, minCues, maxCues } = spec;
  const keys = useMemo(() => cueKeys(cues), [cues]);
  const full = given.length >= maxCues;

  const addCue = useCallback((cue: Cue) => setGiven((prev) => (prev.length >= maxCues ? prev : [...prev, cue])), [maxCues]);
  const undo = useCallback(() => setGiven((prev) => prev.slice(0, -1)), []);

  useCueKeys(keys, !busy, addCue);
  const speech = useSpeechInput((alternatives) => {
    setHeard(alternatives[0] ?? null);
    const cue = cueFromAlternatives(alternatives, cues);
    if (cue !== null && !busy) addCue(cue);
  });

  const hint = missingHint(given.length, minCues);
  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      continuation={
        <Continuation
          // Number keys give cues here, so "press any key" would end the trial by accident.
          mode="button"
          label={continueLabel(spec)}
          disabled={busy || hint !== null}
          hint={hint}
          onContinue={() => submit({ cues: [...given] })}
        />
      }
    >
      <SafeHtml html={spec.text} filesBase={filesBase} className="stimulus-text" testId="tuning-text" />
      <CueButtons cues={cues} full={full} disabled={busy} onCue={addCue} />
      <p className="tuning-keys-hint">Press a button, or its number key.</p>
      {full ? (
        <p className="tuning-full" role="status" data-testid="tuning-full">
          That is the most changes for now ({pluralCues(maxCues)}). You can undo the last one.
        </p>
      ) : null}
      {spec.speech && speech.supported ? <SpeechToggle speech={speech} heard={heard} disabled={busy} /> : null}
      <CueHistory given={given} disabled={busy} onUndo={undo} />
    </Content>
  );
}
