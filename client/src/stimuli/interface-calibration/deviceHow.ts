/**
 * How the participant produces each interface-level action with the trial's gamepad device,
 * for the legends (the keys are listed beside it).
 */
import { buttonIndex } from "../../input/actions";
import { buttonMap } from "../../input/spec";
import type { PadDevice } from "./spec";

const BREATHS: Readonly<Record<string, string>> = {
  soft_puff: "blow gently",
  soft_sip: "suck gently",
  hard_puff: "blow hard",
  hard_sip: "suck hard",
};

/** How `action` is produced on `device` ("blow gently", "button 1"), or null when it has no way to. */
export function howTo(device: PadDevice, action: string): string | null {
  if (device.device === "gamepad-pressure") return BREATHS[action] ?? null;
  const buttons = Object.entries(buttonMap(device))
    .filter(([, phi]) => phi === action)
    .map(([name]) => buttonIndex(name))
    .filter((k): k is number => k !== null)
    .sort((a, b) => a - b)
    .map((k) => `button ${k + 1}`);
  return buttons.length > 0 ? buttons.join(" or ") : null;
}
