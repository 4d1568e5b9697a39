import { useCallback, useReducer, type ReactNode } from "react";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { DeviceSignal } from "../../input/DeviceSignal";
import type { GamepadTracker } from "../../input/gamepad";
import { continueLabel } from "../../lib/spec";
import type { StimulusProps } from "../types";
import { CalibrationIntro, deviceName } from "./CalibrationIntro";
import { CalibrationRun } from "./CalibrationRun";
import { flowReducer, planAttempt, responseOf, startFlow, testProgress, type FlowConfig, type FlowState } from "./calibrationFlow";
import { ContinuePage } from "./ContinuePage";
import { howTo } from "./deviceHow";
import { feedbackOf } from "./feedback";
import { KeyLegend } from "./KeyLegend";
import { MappingTable } from "./MappingTable";
import type { PromptedTrial } from "./promptRun";
import { criterionOf, maxAttempts, padDevice, trainingCount, type CalibrationSpec } from "./spec";
import { useAnswerWindow } from "./useAnswerWindow";
import { useArmed } from "./useArmed";
import { useCalibrationDevice } from "./useCalibrationDevice";
import "./calibration.css";

export { CONTINUE_ARM_MS } from "./useArmed";

/** The instructions belong to the intro and the post text to the end; neither crowds the prompts. */
function headerSpec(spec: CalibrationSpec, state: FlowState): CalibrationSpec {
  return {
    ...spec,
    instructions: state.stage.kind === "intro" ? spec.instructions : undefined,
    postText: state.stage.kind === "done" ? spec.postText : undefined,
  };
}

function configOf(spec: CalibrationSpec): FlowConfig {
  return { protocol: spec.protocol, truth: spec.truth, criterion: criterionOf(spec), maxAttempts: maxAttempts(spec) };
}

const percent = (share: number) => `${Math.round(share * 100)}%`;

export interface InterfaceCalibrationProps extends StimulusProps<CalibrationSpec> {
  /** The gamepad tracker (default: the page's), for tests. */
  tracker?: GamepadTracker;
}

/**
 * `interface-calibration` (Sec. 4.4.2): an intro, then up to `proficiency.maxAttempts`
 * attempts of training (internal model: the mapping f first) and a test of `blocks` blocks
 * (a refresher between blocks), repeated while an attempt's accuracy is below the criterion
 * (`calibrationFlow`). Answers come from the buttons (internal model), the keys, and with a
 * gamepad `input` the device (`DeviceAnswers`: only a breath or press begun while the prompt
 * is shown counts). A pressure device's raw samples of each prompt go into its trial,
 * however it was answered. The mapping, refresher, retry and end pages continue with their
 * button, a key of the device or a device action; the intro only with Start, so trying the
 * device while reading does not start the test. Posts `{"trials", "attempts", "training"}`
 * (`responseOf`).
 */
export function InterfaceCalibration({ spec, filesBase, submit, busy, tracker }: InterfaceCalibrationProps) {
  const [state, dispatch] = useReducer(flowReducer, spec, (s) => startFlow(configOf(s)));
  const { stage, step, attempt } = state;
  const pad = padDevice(spec);
  const distortion = spec.protocol === "input-distortion";
  const device = useCalibrationDevice(pad, distortion && stage.kind === "training", tracker);
  const how = pad ? (phi: string) => howTo(pad, phi) : undefined;
  const armed = useArmed(stage.kind === "done");

  const finish = useCallback((trials: PromptedTrial[]) => dispatch({ type: "finished", step, trials }), [step]);
  const proceed = useCallback(() => dispatch({ type: "continue", step }), [step]);
  const start = () => {
    const options = { blocks: spec.blocks, training: trainingCount(spec), refresher: spec.refresher };
    dispatch({ type: "start", plans: Array.from({ length: maxAttempts(spec) }, () => planAttempt(spec.prompts, options)) });
  };
  const post = useCallback(() => {
    if (!busy) submit(responseOf(state));
  }, [busy, state, submit]);
  // The end page: a device action continues too, once armed.
  useAnswerWindow(device.answers, stage.kind === "done" && armed && !busy ? `done:${step}` : null, post);

  const tries = maxAttempts(spec) > 1 ? `Attempt ${attempt + 1} of ${maxAttempts(spec)} \u00b7 ` : "";
  const page = { token: `page:${step}`, answers: device.answers, keys: spec.keys, choices: spec.choices, onContinue: proceed };
  const mapping = <MappingTable spec={spec} how={how} />;

  let view: ReactNode;
  let continuation: ReactNode = null;
  switch (stage.kind) {
    case "intro":
      view = <CalibrationIntro spec={spec} pad={device.answers ? device.pad : undefined} />;
      continuation = (
        <div className="continuation-row">
          <button
            type="button"
            className="btn btn-primary calibration-start"
            data-testid="calibration-start"
            disabled={busy}
            onClick={start}
          >
            Start
          </button>
        </div>
      );
      break;
    case "mapping":
      view = (
        <ContinuePage
          key={step}
          kind="mapping"
          title={`How your ${deviceName(spec)} controls the robot`}
          buttonLabel="Start practice"
          {...page}
        >
          <p>Remember which input does what; the practice prompts come next, each with feedback.</p>
          {mapping}
        </ContinuePage>
      );
      break;
    case "training": {
      const order = state.plans[attempt]?.training ?? [];
      const live = device.live;
      view = (
        <CalibrationRun
          key={step}
          spec={spec}
          order={order}
          runId={`run:${step}`}
          progress={(i) => `${tries}Practice ${i + 1} of ${order.length}`}
          feedback={(trial) => feedbackOf(spec, spec.labels, trial)}
          answers={device.answers}
          signal={live !== null && pad !== null ? <DeviceSignal spec={pad} state={live.state} classified={live.level} /> : null}
          onFinished={finish}
        />
      );
      break;
    }
    case "test": {
      const order = state.plans[attempt]?.segments[stage.segment] ?? [];
      const { offset, total } = testProgress(state, stage.segment);
      view = (
        <CalibrationRun
          key={step}
          spec={spec}
          order={order}
          runId={`run:${step}`}
          progress={(i) => `${tries}Prompt ${offset + i + 1} of ${total}`}
          answers={device.answers}
          onFinished={finish}
        />
      );
      break;
    }
    case "refresher":
      view = (
        <ContinuePage
          key={step}
          kind="refresher"
          title={`Part ${stage.segment} of ${spec.blocks} done: a short break`}
          buttonLabel="Continue"
          {...page}
        >
          {distortion ? (
            <>
              <p>The inputs of your {deviceName(spec)}, and how to produce them:</p>
              <KeyLegend choices={spec.choices} labels={spec.labels} keys={spec.keys} how={how} />
            </>
          ) : (
            <>
              <p>Once more, which input does what:</p>
              {mapping}
            </>
          )}
        </ContinuePage>
      );
      break;
    case "retry": {
      const last = state.attempts.at(-1);
      const right = last ? Math.round(last.accuracy * last.trials.length) : 0;
      view = (
        <ContinuePage key={step} kind="retry" title="Not quite there yet" buttonLabel="Practise again" {...page}>
          <p data-testid="calibration-retry-score">
            You answered {right} of {last?.trials.length ?? 0} test prompts right ({percent(last?.accuracy ?? 0)});{" "}
            {percent(criterionOf(spec) ?? 0)} are needed. You will practise and take the test again (attempt {attempt + 2} of{" "}
            {maxAttempts(spec)}).
          </p>
        </ContinuePage>
      );
      break;
    }
    case "done":
      view = (
        <p className="calibration-done" role="status" data-testid="calibration-done">
          All prompts done. Thank you!
        </p>
      );
      continuation = <Continuation mode={spec.continueWith} label={continueLabel(spec)} disabled={busy || !armed} onContinue={post} />;
      break;
  }

  return (
    <Content spec={headerSpec(spec, state)} filesBase={filesBase} continuation={continuation}>
      {view}
    </Content>
  );
}
