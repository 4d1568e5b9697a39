import DOMPurify from "dompurify";
import { resolveMediaUrl } from "./urls";

/** Elements whose `src` (or `poster`) points at a media file of the experiment. */
const MEDIA_TAGS = new Set(["IMG", "SOURCE", "VIDEO", "AUDIO", "TRACK"]);

// DOMPurify's hooks are global; the folder of the call being sanitised is held here
// for the duration of that (synchronous) call.
let currentFilesBase = "";
let hooked = false;

function installHooks(): void {
  if (hooked) return;
  hooked = true;
  DOMPurify.addHook("afterSanitizeAttributes", (node) => {
    if (!(node instanceof Element)) return;
    if (MEDIA_TAGS.has(node.tagName)) {
      for (const attr of ["src", "poster"]) {
        const value = node.getAttribute(attr);
        if (value !== null) node.setAttribute(attr, resolveMediaUrl(value, currentFilesBase));
      }
    }
    if (node.tagName === "A" && node.hasAttribute("href")) {
      const href = node.getAttribute("href") ?? "";
      if (!href.startsWith("#")) {
        // Links (e.g. to an information sheet) open beside the study, never in place of it.
        node.setAttribute("target", "_blank");
        node.setAttribute("rel", "noopener noreferrer");
      }
    }
  });
}

/** Sanitises researcher HTML; relative media addresses resolve against `filesBase`. */
export function sanitizeHtml(html: string, filesBase: string): string {
  installHooks();
  currentFilesBase = filesBase;
  try {
    return DOMPurify.sanitize(html, {
      USE_PROFILES: { html: true },
      ADD_ATTR: ["target"],
      FORBID_TAGS: ["style", "form", "input", "button", "textarea", "select"],
    });
  } finally {
    currentFilesBase = "";
  }
}
