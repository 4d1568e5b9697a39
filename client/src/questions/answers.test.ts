import { describe, expect, it } from "vitest";
import type { Question } from "../api/types";
import {
  firstInvalid,
  initialDrafts,
  isAnswered,
  parseNumber,
  serverErrorsByQuestion,
  shapeAnswers,
  sliderInitial,
  validateAnswers,
  validateQuestion,
} from "./answers";
import { makeQuestion } from "../test/specs";

const q = (keys: Pick<Question, "id" | "type"> & Partial<Question>): Question => makeQuestion({ text: keys.id, ...keys });

describe("initial drafts", () => {
  it("starts a slider at initial, clamped to its bounds", () => {
    expect(sliderInitial(q({ id: "s", type: "slider", min: 0, max: 10, initial: 3 }))).toBe(3);
    expect(sliderInitial(q({ id: "s", type: "slider", min: 0, max: 10, initial: 30 }))).toBe(10);
    expect(sliderInitial(q({ id: "s", type: "slider", min: 0, max: 10 }))).toBe(5);
  });

  it("gives every type an empty value of its own shape", () => {
    const drafts = initialDrafts([
      q({ id: "a", type: "text" }),
      q({ id: "b", type: "multiple", options: ["x"] }),
      q({ id: "c", type: "likert" }),
      q({ id: "d", type: "likert-matrix", items: [{ id: "i", text: "I" }] }),
    ]);
    expect(drafts).toEqual({ a: "", b: [], c: null, d: {} });
  });
});

describe("validation", () => {
  it("requires non-blank text", () => {
    const t = q({ id: "t", type: "text" });
    expect(validateQuestion(t, "")).toMatch(/answer/);
    expect(validateQuestion(t, "   ")).toMatch(/answer/);
    expect(validateQuestion(t, "hello")).toBeNull();
    expect(validateQuestion({ ...t, required: false }, "")).toBeNull();
  });

  it("checks numbers and their range", () => {
    const n = q({ id: "n", type: "number", min: 18, max: 99 });
    expect(validateQuestion(n, "abc")).toMatch(/number/);
    expect(validateQuestion(n, "17")).toMatch(/between 18 and 99/);
    expect(validateQuestion(n, "100")).toMatch(/between 18 and 99/);
    expect(validateQuestion(n, "42")).toBeNull();
    expect(validateQuestion(n, "")).toMatch(/answer/);
    expect(validateQuestion({ ...n, required: false }, "")).toBeNull();
    expect(validateQuestion({ ...n, required: false }, "5")).toMatch(/between/);
  });

  it("accepts only offered options", () => {
    const d = q({ id: "d", type: "dropdown", options: ["a", "b"] });
    expect(validateQuestion(d, "")).toMatch(/choose/);
    expect(validateQuestion(d, "c")).toMatch(/options/);
    expect(validateQuestion(d, "b")).toBeNull();
    const m = q({ id: "m", type: "multiple", options: ["a", "b"] });
    expect(validateQuestion(m, [])).toMatch(/at least one/);
    expect(validateQuestion(m, ["a", "z"])).toMatch(/options/);
    expect(validateQuestion(m, ["b"])).toBeNull();
    expect(validateQuestion({ ...m, required: false }, [])).toBeNull();
  });

  it("checks likert points against the scale", () => {
    const l = q({ id: "l", type: "likert", points: 7 });
    expect(validateQuestion(l, null)).toMatch(/choose/);
    expect(validateQuestion(l, 7)).toBeNull();
    expect(validateQuestion(l, 8)).toMatch(/scale/);
    expect(validateQuestion({ ...l, points: undefined }, 6)).toMatch(/scale/); // 5 points without `points`
  });

  it("wants every row of a required matrix, any rows of an optional one", () => {
    const m = q({
      id: "m",
      type: "likert-matrix",
      points: 5,
      items: [
        { id: "r1", text: "1" },
        { id: "r2", text: "2" },
      ],
    });
    expect(validateQuestion(m, {})).toMatch(/every row/);
    expect(validateQuestion(m, { r1: 3 })).toMatch(/every row/);
    expect(validateQuestion(m, { r1: 3, r2: 5 })).toBeNull();
    expect(validateQuestion({ ...m, required: false }, { r1: 3 })).toBeNull();
    expect(validateQuestion({ ...m, required: false }, {})).toBeNull();
    expect(validateQuestion(m, { r1: 3, r2: 6 })).toMatch(/scale/);
  });

  it("reports the first invalid question in order", () => {
    const qs = [
      q({ id: "a", type: "text", required: false }),
      q({ id: "b", type: "text" }),
      q({ id: "c", type: "single", options: ["x"] }),
    ];
    const errors = validateAnswers(qs, initialDrafts(qs));
    expect(Object.keys(errors).sort()).toEqual(["b", "c"]);
    expect(firstInvalid(qs, errors)).toBe("b");
    expect(firstInvalid(qs, {})).toBeNull();
  });

  it("counts a slider at its initial value as answered", () => {
    const s = q({ id: "s", type: "slider", min: 0, max: 10, initial: 0 });
    expect(isAnswered(s, 0)).toBe(true);
    expect(validateQuestion(s, 0)).toBeNull();
  });
});

describe("answer shaping", () => {
  it("turns drafts into the contract's values and omits unanswered optional questions", () => {
    const qs: Question[] = [
      q({ id: "name", type: "text" }),
      q({ id: "age", type: "number" }),
      q({ id: "s", type: "slider", min: 0, max: 10, initial: 5 }),
      q({ id: "m", type: "multiple", options: ["a", "b", "c"] }),
      q({ id: "l", type: "likert" }),
      q({
        id: "g",
        type: "likert-matrix",
        items: [
          { id: "r1", text: "" },
          { id: "r2", text: "" },
        ],
      }),
      q({ id: "opt", type: "textarea", required: false }),
      q({ id: "optm", type: "multiple", options: ["a"], required: false }),
    ];
    const answers = shapeAnswers(qs, {
      name: "Ada",
      age: " 36,5 ",
      s: 7,
      m: ["c", "a", "a"],
      l: 4,
      g: { r2: 1, r1: 2, stray: 3 },
      opt: "",
      optm: [],
    });
    expect(answers).toEqual({ name: "Ada", age: 36.5, s: 7, m: ["a", "c"], l: 4, g: { r1: 2, r2: 1 } });
    expect("opt" in answers).toBe(false);
  });

  it("parses typed numbers", () => {
    expect(parseNumber("")).toBeNull();
    expect(parseNumber("1e3")).toBe(1000);
    expect(parseNumber("-2,5")).toBe(-2.5);
    expect(parseNumber("twelve")).toBeNull();
  });
});

describe("server errors", () => {
  it("attaches errors[].path to the question it names", () => {
    const qs = [q({ id: "q3", type: "text" }), q({ id: "grid", type: "likert-matrix" }), q({ id: "a.b", type: "text" })];
    const mapped = serverErrorsByQuestion(qs, [
      { path: "response.answers.q3", message: "this question is required" },
      { path: "response.answers.grid.row1", message: "bad row" },
      { path: "response.answers.a.b", message: "dotted" },
      { path: "response.answers.zzz", message: "is not a question of this trial" },
      { path: "response", message: "must be a JSON object" },
    ]);
    expect(mapped).toEqual({ q3: "this question is required", grid: "bad row", "a.b": "dotted" });
  });
});
