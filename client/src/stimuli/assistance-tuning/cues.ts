import type { SpecOf } from "../../api/types";

export type TuningSpec = SpecOf<"assistance-tuning">;
/** A verbal cue of table 7.1, as the response names it. */
export type Cue = TuningSpec["cues"][number];

/** Every cue, in the server's order (its default `cues`). */
export const ALL_CUES: readonly Cue[] = ["more", "less", "little_more", "little_less"];

export const CUE_LABELS: Readonly<Record<Cue, string>> = {
  more: "More",
  less: "Less",
  little_more: "A little more",
  little_less: "A little less",
};

/** The number key of each allowed cue: "1" for the first of `cues`, "2" for the second … */
export function cueKeys(cues: readonly Cue[]): ReadonlyMap<string, Cue> {
  return new Map(cues.map((cue, i) => [String(i + 1), cue]));
}

// "a little more", "little bit less", "a bit more", "more", "less" (the first one said counts).
const SPOKEN_CUE = /\b(?:(little|bit)\s+(?:bit\s+)?)?(more|less)\b/;

/** The cue a recognised phrase asks for, or null. */
export function cueFromPhrase(phrase: string): Cue | null {
  const match = SPOKEN_CUE.exec(phrase.toLowerCase());
  if (!match) return null;
  const more = match[2] === "more";
  if (match[1] !== undefined) return more ? "little_more" : "little_less";
  return more ? "more" : "less";
}

/** The first of a recognition's alternatives that asks for one of `allowed`. */
export function cueFromAlternatives(alternatives: readonly string[], allowed: readonly Cue[]): Cue | null {
  for (const phrase of alternatives) {
    const cue = cueFromPhrase(phrase);
    if (cue !== null && allowed.includes(cue)) return cue;
  }
  return null;
}
