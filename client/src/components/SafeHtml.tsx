import { useMemo } from "react";
import { sanitizeHtml } from "../lib/sanitize";

interface SafeHtmlProps {
  html: string;
  filesBase: string;
  className?: string;
  testId?: string;
}

/** Researcher HTML, sanitised (its h1s made h2s); relative media addresses resolve against the experiment's folder. */
export function SafeHtml({ html, filesBase, className, testId }: SafeHtmlProps) {
  // The page has one h1 (the trial's title or the study's name): a researcher's h1 becomes an h2.
  const clean = useMemo(() => sanitizeHtml(html, filesBase).replace(/<(\/?)h1\b/gi, "<$1h2"), [html, filesBase]);
  if (!clean.trim()) return null;
  return (
    // biome-ignore lint/security/noDangerouslySetInnerHtml: `clean` has been through DOMPurify (lib/sanitize.ts) just above.
    <div className={className ? `rich-text ${className}` : "rich-text"} data-testid={testId} dangerouslySetInnerHTML={{ __html: clean }} />
  );
}
