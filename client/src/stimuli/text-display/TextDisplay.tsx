import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { SafeHtml } from "../../components/SafeHtml";
import { continueLabel, continueMode, str } from "../../lib/spec";
import type { StimulusProps } from "../types";

/** `text-display`: researcher HTML and a way on. Response `{}`. */
export function TextDisplay({ spec, filesBase, submit, busy }: StimulusProps) {
  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      continuation={<Continuation mode={continueMode(spec)} label={continueLabel(spec)} disabled={busy} onContinue={() => submit({})} />}
    >
      <SafeHtml html={str(spec, "text") ?? ""} filesBase={filesBase} className="stimulus-text" />
    </Content>
  );
}
