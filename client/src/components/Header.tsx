import { SafeHtml } from "./SafeHtml";

interface HeaderProps {
  title?: string | null;
  instructions?: string | null;
  filesBase: string;
}

/** A trial's title and instructions (sanitised HTML). */
export function Header({ title, instructions, filesBase }: HeaderProps) {
  if (!title && !instructions) return null;
  return (
    <header className="trial-header">
      {title ? (
        <h1 className="trial-title" tabIndex={-1}>
          {title}
        </h1>
      ) : null}
      {instructions ? <SafeHtml html={instructions} filesBase={filesBase} className="instructions" testId="instructions" /> : null}
    </header>
  );
}
