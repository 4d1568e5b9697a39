import { useLayoutEffect, useState, type ReactNode } from "react";

const NAMES: Record<string, string> = {
  keyboard: "a keyboard",
  gamepad: "a gamepad or joystick",
  sipAndPuff: "a sip-and-puff",
  headArray: "a head array",
};

/** "a keyboard", "a keyboard or a gamepad or joystick", … */
export function deviceList(required: readonly string[]): string {
  const names = required.map((r) => NAMES[r] ?? r);
  if (names.length <= 1) return names[0] ?? "";
  return `${names.slice(0, -1).join(", ")} or ${names[names.length - 1] ?? ""}`;
}

type Media = (query: string) => boolean;

const defaultMedia: Media = (query) =>
  typeof window !== "undefined" && typeof window.matchMedia === "function" && window.matchMedia(query).matches;

/**
 * A touch-only device: no input device with a fine pointer or hover (a mouse, a trackpad,
 * a pen with hover), and a touch screen. A phone or a bare tablet; a laptop with a touch
 * screen has its trackpad. Keyboards cannot be detected: the notice lets the participant go on.
 */
export function isTouchOnly(
  media: Media = defaultMedia,
  nav: Pick<Navigator, "maxTouchPoints"> | undefined = typeof navigator === "undefined" ? undefined : navigator,
): boolean {
  if (media("(any-pointer: fine)") || media("(any-hover: hover)")) return false;
  return (nav?.maxTouchPoints ?? 0) > 0 || media("(any-pointer: coarse)");
}

/** A gamepad the page already sees (browsers show one only after one of its buttons was pressed). */
export function gamepadConnected(): boolean {
  if (typeof navigator === "undefined" || typeof navigator.getGamepads !== "function") return false;
  try {
    return Array.from(navigator.getGamepads()).some((pad) => pad !== null && pad.connected !== false);
  } catch {
    return false;
  }
}

const GAMEPAD_KINDS = new Set(["gamepad", "sipAndPuff", "headArray"]);

function storageKey(slug: string): string {
  return `remotehri:input-notice:${slug}`;
}

function dismissed(slug: string): boolean {
  try {
    return window.sessionStorage.getItem(storageKey(slug)) === "continued";
  } catch {
    return false;
  }
}

/**
 * Whether the study's first page should warn that this device lacks the input the study
 * needs: it needs one (`required`), this is a touch-only device, no gamepad is connected
 * (when a gamepad would do), and the participant has not chosen to go on.
 */
export function useInputNotice(
  slug: string,
  required: readonly string[] | undefined,
  firstPage: boolean,
  detect: () => boolean = isTouchOnly,
) {
  const needs = required ?? [];
  const padWouldDo = needs.some((r) => GAMEPAD_KINDS.has(r));
  const [show, setShow] = useState(
    () => firstPage && needs.length > 0 && !dismissed(slug) && detect() && !(padWouldDo && gamepadConnected()),
  );

  // A layout effect: the listener is in place in the commit that shows the notice, so a pad
  // connecting right after it appears is not missed (a passive effect may run later).
  useLayoutEffect(() => {
    if (!show || !padWouldDo) return;
    // A gamepad (or an assistive device that presents as one) showing up answers the notice.
    const onPad = () => setShow(false);
    window.addEventListener("gamepadconnected", onPad);
    if (gamepadConnected()) onPad();
    return () => window.removeEventListener("gamepadconnected", onPad);
  }, [show, padWouldDo]);

  const goOn = () => {
    try {
      window.sessionStorage.setItem(storageKey(slug), "continued");
    } catch {
      // Private mode without storage: the notice shows again after a reload.
    }
    setShow(false);
  };
  return { show, goOn };
}

interface InputNoticeProps {
  required: readonly string[];
  onContinue: () => void;
}

/** Shown before the first trial on a touch-only device when the study needs a keyboard, a gamepad or an assistive device. */
export function InputNotice({ required, onContinue }: InputNoticeProps) {
  const devices = deviceList(required);
  const pad = required.some((r) => GAMEPAD_KINDS.has(r));
  return (
    <section className="input-notice" data-testid="input-notice" aria-labelledby="input-notice-title">
      <h1 id="input-notice-title">This study needs {devices}</h1>
      <p>
        This device looks like a phone or a tablet with only a touch screen. The tasks of this study are done with {devices}, so you will
        not be able to finish it with touch alone.
      </p>
      <p>Please open the study link on a computer{pad ? " or connect the device" : ""} before you begin.</p>
      {pad ? <p>If {devices} is already connected, press one of its buttons so that the browser can see it.</p> : null}
      <div className="continuation-row">
        <button type="button" className="btn btn-secondary" data-testid="input-notice-continue" onClick={onContinue}>
          I have {devices} attached: continue
        </button>
      </div>
    </section>
  );
}

interface InputGateProps {
  slug: string;
  required: readonly string[] | undefined;
  /** The session is at its first trial (a resumed session is past the point of warning). */
  firstPage: boolean;
  children: ReactNode;
  detect?: () => boolean;
}

/** The study's trials, or first the notice that this device lacks the input they need. */
export function InputGate({ slug, required, firstPage, children, detect }: InputGateProps) {
  const { show, goOn } = useInputNotice(slug, required, firstPage, detect);
  return show ? <InputNotice required={required ?? []} onContinue={goOn} /> : children;
}
