import type { ReactNode } from "react";
import type { TrialSpec } from "../api/types";
import { Header } from "./Header";
import { SafeHtml } from "./SafeHtml";

interface ContentProps {
  spec: TrialSpec;
  filesBase: string;
  /** The stimulus itself (StimulusView). */
  children?: ReactNode;
  /** The way on: a Continuation, or the consent buttons. */
  continuation: ReactNode;
  /** A message above the way on (e.g. "answer the required questions"). */
  notice?: ReactNode;
}

/** Every trial has the same structure: Header, StimulusView, (postText), Continuation. */
export function Content({ spec, filesBase, children, continuation, notice }: ContentProps) {
  return (
    <>
      <Header title={spec.title} instructions={spec.instructions} filesBase={filesBase} />
      <div className="stimulus-view" data-testid="stimulus-view">
        {children}
      </div>
      {spec.postText ? <SafeHtml html={spec.postText} filesBase={filesBase} className="post-text" /> : null}
      {notice}
      <div className="continuation">{continuation}</div>
    </>
  );
}
