import type { ConsentSpec } from "../../api/types";
import { Content } from "../../components/Content";
import { SafeHtml } from "../../components/SafeHtml";
import { labelOr } from "../../lib/spec";
import type { StimulusProps } from "../types";

/**
 * `consent`: the consent text with agree / decline. Response `{"agreed": bool}`;
 * declining ends the session and the server's completion message is shown.
 */
export function Consent({ spec, filesBase, submit, busy }: StimulusProps<ConsentSpec>) {
  const agree = labelOr(spec.agreeLabel, "I agree");
  const decline = labelOr(spec.declineLabel, "I do not agree");
  return (
    <Content
      spec={spec}
      filesBase={filesBase}
      continuation={
        <div className="continuation-row consent-buttons">
          <button
            type="button"
            className="btn btn-secondary"
            data-testid="consent-decline"
            disabled={busy}
            onClick={() => submit({ agreed: false })}
          >
            {decline}
          </button>
          <button
            type="button"
            className="btn btn-primary"
            data-testid="consent-agree"
            disabled={busy}
            onClick={() => submit({ agreed: true })}
          >
            {agree}
          </button>
        </div>
      }
    >
      <SafeHtml html={spec.text} filesBase={filesBase} className="consent-text" testId="consent-text" />
    </Content>
  );
}
