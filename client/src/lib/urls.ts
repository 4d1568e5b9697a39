/** A scheme (`https:`, `data:`, `blob:`, `mailto:` …) or a protocol-relative `//host`. */
const ABSOLUTE = /^(?:[a-zA-Z][a-zA-Z\d+.-]*:|\/\/)/;

/**
 * Resolves a researcher-given media address against the experiment's folder.
 *
 * Absolute addresses, root-relative ones (`/x.png`) and fragments stay as they are;
 * anything else (`img/cat.png`, `./a.mp3`) is placed under `filesBase`
 * (e.g. `/files/<slug>/`).
 */
export function resolveMediaUrl(src: string, filesBase: string): string {
  const value = src.trim();
  if (value === "" || ABSOLUTE.test(value) || value.startsWith("/") || value.startsWith("#")) {
    return value;
  }
  const base = filesBase.endsWith("/") ? filesBase : `${filesBase}/`;
  let rest = value;
  while (rest.startsWith("./")) rest = rest.slice(2);
  return base + rest;
}

/** Every query parameter of a page as a plain object (the last value wins for repeated keys). */
export function queryParams(search: string): Record<string, string> {
  const out: Record<string, string> = {};
  new URLSearchParams(search).forEach((value, key) => {
    out[key] = value;
  });
  return out;
}

/** Only http(s) addresses are followed as redirects at the end of a study. */
export function safeRedirect(url: string | null | undefined, origin: string): string | null {
  if (!url) return null;
  try {
    const parsed = new URL(url, origin);
    return parsed.protocol === "https:" || parsed.protocol === "http:" ? parsed.href : null;
  } catch {
    return null;
  }
}
