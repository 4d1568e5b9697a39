import { useCallback, useEffect, useState, type ReactNode } from "react";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { continueLabel } from "../../lib/spec";
import type { StimulusProps } from "../types";
import { CalibrationIntro } from "./CalibrationIntro";
import { CalibrationRun } from "./CalibrationRun";
import { promptOrder, type PromptedTrial } from "./promptRun";
import type { CalibrationSpec } from "./spec";
import "./calibration.css";

/** A key pressed just after the last prompt (meant as an answer) does not continue: the way on waits this long. */
export const CONTINUE_ARM_MS = 600;

type Stage = { kind: "intro" } | { kind: "running"; order: readonly string[] } | { kind: "finished"; trials: PromptedTrial[] };

/** The instructions belong to the intro and the post text to the end; neither crowds the prompts. */
function headerSpec(spec: CalibrationSpec, stage: Stage): CalibrationSpec {
  return {
    ...spec,
    instructions: stage.kind === "intro" ? spec.instructions : undefined,
    postText: stage.kind === "finished" ? spec.postText : undefined,
  };
}

/** False until `ms` after `active` turned true. */
function useArmed(active: boolean, ms: number): boolean {
  const [armed, setArmed] = useState(false);
  useEffect(() => {
    if (!active) return;
    const timer = setTimeout(() => setArmed(true), ms);
    return () => clearTimeout(timer);
  }, [active, ms]);
  return active && armed;
}

/**
 * `interface-calibration` (Sec. 4.4.2): an intro, then `blocks` blocks of every prompt in a
 * random order, one at a time for at most `timeLimit` seconds. internal-model answers with
 * buttons or keys, input-distortion measures the first key of the device pressed.
 * Response `{"trials": [{"prompt", "response", "rt_ms"}, ...]}`; a timeout is `null`.
 */
export function InterfaceCalibration({ spec, filesBase, submit, busy }: StimulusProps<CalibrationSpec>) {
  const [stage, setStage] = useState<Stage>({ kind: "intro" });
  const armed = useArmed(stage.kind === "finished", CONTINUE_ARM_MS);
  const finish = useCallback((trials: PromptedTrial[]) => setStage({ kind: "finished", trials }), []);
  const start = () => setStage({ kind: "running", order: promptOrder(spec.prompts, spec.blocks) });

  let view: ReactNode;
  let continuation: ReactNode = null;
  if (stage.kind === "intro") {
    view = <CalibrationIntro spec={spec} />;
    continuation = (
      <div className="continuation-row">
        <button type="button" className="btn btn-primary calibration-start" data-testid="calibration-start" disabled={busy} onClick={start}>
          Start
        </button>
      </div>
    );
  } else if (stage.kind === "running") {
    view = <CalibrationRun spec={spec} order={stage.order} onFinished={finish} />;
  } else {
    const { trials } = stage;
    view = (
      <p className="calibration-done" role="status" data-testid="calibration-done">
        All prompts done. Thank you!
      </p>
    );
    continuation = <Continuation mode={spec.continueWith} label={continueLabel(spec)} disabled={busy || !armed} onContinue={() => submit({ trials })} />;
  }

  return (
    <Content spec={headerSpec(spec, stage)} filesBase={filesBase} continuation={continuation}>
      {view}
    </Content>
  );
}
