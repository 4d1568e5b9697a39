import type { TextDisplaySpec } from "../../api/types";
import { Content } from "../../components/Content";
import { Continuation } from "../../components/Continuation";
import { SafeHtml } from "../../components/SafeHtml";
import { continueLabel } from "../../lib/spec";
import type { StimulusProps } from "../types";

/** `text-display`: researcher HTML and a way on. Response `{}`. */
export function TextDisplay({ spec, filesBase, submit, busy }: StimulusProps<TextDisplaySpec>) {
  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      continuation={<Continuation mode={spec.continueWith} label={continueLabel(spec)} disabled={busy} onContinue={() => submit({})} />}
    >
      <SafeHtml html={spec.text} filesBase={filesBase} className="stimulus-text" />
    </Content>
  );
}
