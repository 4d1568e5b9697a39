import { useContext } from "react";
import { SafeHtml } from "./SafeHtml";
import { StudyNameContext } from "./StudyName";

interface HeaderProps {
  title?: string | null;
  instructions?: string | null;
  filesBase: string;
}

/**
 * A trial's title and instructions (sanitised HTML), and the page's one h1: the trial's title, or,
 * for a trial without one, the study's name (visually hidden: the shell shows it above already).
 * A stimulus's own headings are h2.
 */
export function Header({ title, instructions, filesBase }: HeaderProps) {
  const study = useContext(StudyNameContext);
  const heading = title?.trim() ? title : null;
  if (!heading && !instructions && !study) return null;
  return (
    <header className="trial-header">
      {heading ? (
        <h1 className="trial-title" tabIndex={-1}>
          {heading}
        </h1>
      ) : study ? (
        <h1 className="trial-title sr-only" tabIndex={-1}>
          {study}
        </h1>
      ) : null}
      {instructions ? <SafeHtml html={instructions} filesBase={filesBase} className="instructions" testId="instructions" /> : null}
    </header>
  );
}
