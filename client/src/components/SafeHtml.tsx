import { useMemo } from "react";
import { sanitizeHtml } from "../lib/sanitize";

interface SafeHtmlProps {
  html: string;
  filesBase: string;
  className?: string;
  testId?: string;
}

/** Researcher HTML, sanitised; relative media addresses resolve against the experiment's folder. */
export function SafeHtml({ html, filesBase, className, testId }: SafeHtmlProps) {
  const clean = useMemo(() => sanitizeHtml(html, filesBase), [html, filesBase]);
  if (!clean.trim()) return null;
  return (
    <div className={className ? `rich-text ${className}` : "rich-text"} data-testid={testId} dangerouslySetInnerHTML={{ __html: clean }} />
  );
}
