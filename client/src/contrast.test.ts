/// <reference types="node" />
import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";

// Read from disk: vitest hands a test an empty string for `*.css?raw`.
const read = (path: string) => readFileSync(new URL(path, import.meta.url), "utf8");

/**
 * WCAG 2.x contrast of the client's own CSS: text 4.5:1 (1.4.3), focus rings and control
 * borders 3:1 (1.4.11). The colours are read from the CSS files, so a changed token or rule
 * is checked as it is.
 */

type Rgb = [number, number, number];
interface Rule {
  selectors: string[];
  decls: Map<string, string>;
  media: string | null;
}

function parseCss(css: string, media: string | null = null): Rule[] {
  const text = css.replace(/\/\*[\s\S]*?\*\//g, "");
  const rules: Rule[] = [];
  let i = 0;
  while (i < text.length) {
    const open = text.indexOf("{", i);
    if (open < 0) break;
    const prelude = text.slice(i, open).trim();
    if (prelude.startsWith("@")) {
      let depth = 1;
      let j = open + 1;
      for (; j < text.length && depth > 0; j++) {
        if (text[j] === "{") depth++;
        else if (text[j] === "}") depth--;
      }
      rules.push(...parseCss(text.slice(open + 1, j - 1), prelude));
      i = j;
      continue;
    }
    const close = text.indexOf("}", open);
    const decls = new Map<string, string>();
    for (const d of text.slice(open + 1, close).split(";")) {
      const colon = d.indexOf(":");
      if (colon > 0) decls.set(d.slice(0, colon).trim(), d.slice(colon + 1).trim());
    }
    rules.push({ selectors: prelude.split(",").map((s) => s.trim().replace(/\s+/g, " ")), decls, media });
    i = close + 1;
  }
  return rules;
}

const FILES: Record<string, string> = Object.fromEntries(
  [
    "./styles.css",
    "./input/input.css",
    "./stimuli/assistance-tuning/tuning.css",
    "./stimuli/interface-calibration/calibration.css",
    "./stimuli/device-check/deviceCheck.css",
  ].map((p) => [p, read(p)]),
);
// Rules in forced-colors mode use system colours the browser picks; they are not ours to check.
const RULES = Object.values(FILES)
  .flatMap((css) => parseCss(css))
  .filter((r) => !(r.media ?? "").includes("forced-colors"));
const TOKENS = new Map<string, string>();
for (const r of RULES) if (r.selectors.includes(":root")) for (const [k, v] of r.decls) if (k.startsWith("--")) TOKENS.set(k, v);

/** The value the last (outside media queries) rule for exactly this selector declares. */
function declared(selector: string, prop: string): string | undefined {
  let value: string | undefined;
  for (const r of RULES) if (r.media === null && r.selectors.includes(selector) && r.decls.has(prop)) value = r.decls.get(prop);
  return value;
}

function resolve(value: string): string {
  let v = value.trim();
  for (let n = 0; n < 10 && v.includes("var("); n++) {
    v = v.replace(
      /var\(\s*(--[\w-]+)\s*(?:,\s*([^()]*))?\)/g,
      (_m, name: string, fallback?: string) => TOKENS.get(name) ?? fallback ?? `<unset ${name}>`,
    );
  }
  return v;
}

function parseColour(value: string): Rgb | "transparent" {
  const v = resolve(value).toLowerCase();
  if (v === "transparent") return "transparent";
  if (v === "white") return [255, 255, 255];
  if (v === "black") return [0, 0, 0];
  const hex = /^#([0-9a-f]{3}|[0-9a-f]{6})$/.exec(v);
  if (hex?.[1]) {
    const h = hex[1].length === 3 ? [...hex[1]].map((c) => c + c).join("") : hex[1];
    return [0, 2, 4].map((k) => parseInt(h.slice(k, k + 2), 16)) as Rgb;
  }
  const rgb = /^rgb\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\)$/.exec(v);
  if (rgb) return [Number(rgb[1]), Number(rgb[2]), Number(rgb[3])];
  throw new Error(`not a colour this test reads: ${value} (${v})`);
}

/** A colour: `#hex`, `--token`, or `selector|property` (falling back, in order, on the next if not declared). */
function colour(...sources: string[]): Rgb | "transparent" {
  for (const s of sources) {
    if (s.startsWith("#")) return parseColour(s);
    if (s.startsWith("--")) return parseColour(`var(${s})`);
    const [sel = "", prop = ""] = s.split("|");
    const v = declared(sel, prop);
    if (v === "inherit") continue;
    if (v !== undefined)
      return parseColour(v.split(/\s+/).find((w) => w.startsWith("#") || w.startsWith("var(") || w.startsWith("rgb")) ?? v);
  }
  throw new Error(`none declared: ${sources.join(", ")}`);
}

function opaque(c: Rgb | "transparent", what: string): Rgb {
  if (c === "transparent") throw new Error(`${what} is transparent`);
  return c;
}

function luminance([r, g, b]: Rgb): number {
  const lin = (c: number) => {
    const s = c / 255;
    return s <= 0.03928 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
  };
  return 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b);
}

function contrast(a: Rgb, b: Rgb): number {
  const [hi, lo] = [luminance(a), luminance(b)].sort((x, y) => y - x) as [number, number];
  return (hi + 0.05) / (lo + 0.05);
}

/** What `fg` shows as on `bg` through an element's `opacity`. */
function through(fg: Rgb, bg: Rgb, opacity: number): Rgb {
  return fg.map((c, k) => Math.round(opacity * c + (1 - opacity) * (bg[k] ?? 0))) as Rgb;
}

function opacityOf(selector: string): number {
  const v = declared(selector, "opacity");
  return v === undefined ? 1 : Number(v);
}

describe("colour contrast of the client's CSS", () => {
  it("reads the design tokens", () => {
    expect(TOKENS.get("--text")).toMatch(/^#/);
    expect(TOKENS.get("--surface")).toMatch(/^#/);
    expect(contrast([0, 0, 0], [255, 255, 255])).toBeCloseTo(21, 5);
    expect(contrast(parseColour("#777777") as Rgb, [255, 255, 255])).toBeCloseTo(4.48, 2);
  });

  it("inactive key labels of a live trial stay readable (4.5:1) on the key legend", () => {
    const panel = opaque(colour(".live-keys|background", "--bg"), "the key legend");
    const alpha = opacityOf(".live-key.inactive") * opacityOf(".live-key");
    const label = opaque(colour(".live-key.inactive|color", ".live-key|color", "--text"), "the label");
    expect(contrast(through(label, panel, alpha), panel)).toBeGreaterThanOrEqual(4.5);

    // Its keycaps: their own background, unless transparent (then the legend's).
    const capBg = colour(".live-key.inactive kbd|background", "kbd|background");
    const capFg = colour(".live-key.inactive kbd|color", ".live-key.inactive|color", "--text");
    const cap = capFg === "transparent" ? label : capFg;
    const under = capBg === "transparent" ? panel : capBg;
    expect(contrast(through(cap, under, alpha), through(under, panel, alpha))).toBeGreaterThanOrEqual(4.5);
  });

  it("inactive keys look inactive by more than colour", () => {
    const cue = [
      declared(".live-key.inactive", "font-style"),
      declared(".live-key.inactive", "text-decoration"),
      declared(".live-key.inactive kbd", "border-style"),
    ];
    expect(cue.filter(Boolean).length).toBeGreaterThan(0);
    // And still lighter than the active ones.
    const panel = opaque(colour(".live-keys|background"), "the key legend");
    const inactive = through(opaque(colour(".live-key.inactive|color", "--text"), "label"), panel, opacityOf(".live-key.inactive"));
    expect(luminance(inactive)).toBeGreaterThan(luminance(opaque(colour("--text"), "--text")) + 0.03);
  });

  it("every rule that sets both a text colour and a background meets 4.5:1", () => {
    const failures: string[] = [];
    let checked = 0;
    for (const r of RULES) {
      const fg = r.decls.get("color");
      const bg = r.decls.get("background") ?? r.decls.get("background-color");
      if (!fg || !bg || fg === "inherit" || fg === "currentColor") continue;
      const f = parseColour(fg);
      const b = parseColour(bg);
      if (f === "transparent" || b === "transparent") continue;
      checked++;
      const ratio = contrast(f, b);
      if (ratio < 4.5) failures.push(`${r.selectors.join(", ")}: ${ratio.toFixed(2)}:1`);
    }
    expect(checked).toBeGreaterThan(8);
    expect(failures).toEqual([]);
  });

  // Text colours (inherited or set) on the backgrounds they are shown on.
  const TEXT: [string, string[], string[]][] = [
    ["body text on the page", ["--text"], ["--bg"]],
    ["body text on panels", ["--text"], ["--surface"]],
    ["body text in notices", ["--text"], ["--notice-bg"]],
    ["body text in error boxes", ["--text"], ["--error-bg"]],
    ["body text on a chosen Likert point", ["--text"], [".likert-point:has(input:checked)|background"]],
    ["calibration feedback (wrong)", ["--text"], [".calibration-feedback|background"]],
    ["calibration feedback (right)", ["--text"], ['.calibration-feedback[data-correct="true"]|background']],
    ["muted text on the page", ["--muted"], ["--bg"]],
    ["muted text on panels (hints, device signal, history)", ["--muted"], ["--surface"]],
    ["muted text in a question with an error", [".optional-mark|color"], [".question.has-error|background"]],
    ["Likert anchor of a chosen point", [".likert-anchor|color"], [".likert-point:has(input:checked)|background"]],
    ["muted text in notices", ["--muted"], ["--notice-bg"]],
    ["links", ["a|color"], ["--bg"]],
    ["hovered links", ["a:hover|color"], ["--bg"]],
    ["links on panels (consent text)", ["a|color"], [".consent-text|background"]],
    ["links in notices", ["a|color"], ["--notice-bg"]],
    ["links in error boxes", ["a|color"], ["--error-bg"]],
    ["error text", ["--error"], ["--bg"]],
    ["error text in a question with an error", [".form-notice|color"], [".question.has-error|background"]],
    ["error text on panels", ["--error"], ["--surface"]],
    ["success text", [".live-outcome.success|color"], ["--bg"]],
    ["success text on panels", ["--ok"], ["--surface"]],
    ["primary button hovered", [".btn-primary|color"], [".btn-primary:hover:not(:disabled)|background"]],
    ["secondary button hovered", [".btn-secondary|color"], [".btn-secondary:hover:not(:disabled)|background"]],
    ["mode request hovered", [".btn.live-request|color"], [".btn.live-request:hover|background"]],
    ["mode request pressed", [".btn.live-request|color"], [".btn.live-request:active|background"]],
    ["tuning cue hovered", [".btn.tuning-cue|color"], ['.btn.tuning-cue:hover:not(:disabled):not([aria-disabled="true"])|background']],
    ["tuning cue pressed", [".btn.tuning-cue|color"], ['.btn.tuning-cue:active:not(:disabled):not([aria-disabled="true"])|background']],
    [
      "calibration choice hovered",
      [".btn.calibration-choice|color"],
      ['.btn.calibration-choice:hover:not([aria-disabled="true"])|background'],
    ],
    ["keycaps", ["--text"], ["kbd|background"]],
  ];
  it.each(TEXT)("text contrast >= 4.5: %s", (_name, fg, bg) => {
    expect(contrast(opaque(colour(...fg), "fg"), opaque(colour(...bg), "bg"))).toBeGreaterThanOrEqual(4.5);
  });

  // Focus rings and the borders that show where a control is (WCAG 1.4.11).
  const UI: [string, string[], string[]][] = [
    ["focus ring on the page", ["--focus"], ["--bg"]],
    ["focus ring on panels", ["--focus"], ["--surface"]],
    ["focus ring in notices", ["--focus"], ["--notice-bg"]],
    ["focus ring in error boxes", ["--focus"], ["--error-bg"]],
    ["text field borders", [".input|border"], ["--bg"]],
    ["text field borders on panels", [".input|border"], ["--surface"]],
    ["secondary button border", [".btn-secondary|border-color"], ["--bg"]],
    ["device pill border", [".device-signal-pill|border"], [".device-signal|background"]],
    ["progress bar fill", [".progress-fill|background"], [".progress-track|background"]],
    ["progress bar track edge", [".progress-track|border"], ["--bg"]],
    ["notice border", [".notice-box|border"], [".notice-box|background"]],
  ];
  it.each(UI)("UI contrast >= 3: %s", (_name, fg, bg) => {
    expect(contrast(opaque(colour(...fg), "fg"), opaque(colour(...bg), "bg"))).toBeGreaterThanOrEqual(3);
  });
});
