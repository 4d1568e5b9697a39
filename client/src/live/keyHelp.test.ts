import { describe, expect, it } from "vitest";
import { keyName } from "../input/keyNames";
import { describeMeaning, keyHelpRows } from "./keyHelp";

describe("key help", () => {
  it("names keys as printed on keyboards", () => {
    expect(["ArrowUp", " ", "w", "PageDown"].map(keyName)).toEqual(["↑", "Space", "W", "Page Down"]);
  });

  it("words axis and action meanings", () => {
    expect(describeMeaning("+x")).toBe("move right");
    expect(describeMeaning("-linear")).toBe("drive backward");
    expect(describeMeaning("mode_next")).toBe("next control mode");
    expect(describeMeaning("mode:2")).toBe("control mode 2");
    expect(describeMeaning("+wrist")).toBe("wrist +");
    expect(describeMeaning("some_action")).toBe("some action");
    expect(describeMeaning("disambiguate")).toBe("ask the robot for the mode that helps it most");
  });

  it("groups keys per meaning, in the world's axis and action order", () => {
    const keys = { d: "+x", ArrowRight: "+x", a: "-x", ArrowLeft: "-x", " ": "mode_next", m: "mode_next", q: "+theta" };
    const rows = keyHelpRows(keys, ["x", "y", "theta"], ["mode_next", "mode_prev"]);
    expect(rows.map((r) => [r.meaning, r.keys])).toEqual([
      ["+x", ["→", "D"]],
      ["-x", ["←", "A"]],
      ["+theta", ["Q"]],
      ["mode_next", ["Space", "M"]],
    ]);
  });

  it("folds many direct mode keys into one row and lets the world word a meaning", () => {
    const keys: Record<string, string> = { ArrowUp: "up" };
    for (let k = 1; k <= 4; k += 1) keys[String(k)] = `mode:${k}`;
    const rows = keyHelpRows(keys, [], ["up", "mode:1", "mode:2", "mode:3", "mode:4"], (m) => (m === "up" ? "go north" : null));
    expect(rows).toEqual([
      { meaning: "up", keys: ["↑"], text: "go north" },
      { meaning: "mode:*", keys: ["1 – 4"], text: "choose a control mode directly" },
    ]);
  });
});
