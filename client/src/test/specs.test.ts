import { describe, expect, it } from "vitest";
import openapiText from "../../openapi.json?raw";
import { registry } from "../stimuli/registry";
import { QUESTION_DEFAULTS, SPEC_DEFAULTS, makeQuestion, makeSpec } from "./specs";

interface PropertySchema {
  default?: unknown;
  type?: string;
}
interface ObjectSchema {
  properties: Record<string, PropertySchema>;
  required?: string[];
}
interface OpenApiDocument {
  components: {
    schemas: Record<string, ObjectSchema> & {
      TrialView: { properties: { spec: { discriminator: { mapping: Record<string, string> } } } };
    };
  };
}

const doc: OpenApiDocument = JSON.parse(openapiText);
const schemas = doc.components.schemas;
const mapping = schemas.TrialView.properties.spec.discriminator.mapping;

function schemaAt(ref: string): ObjectSchema {
  const schema = schemas[ref.replace("#/components/schemas/", "")];
  if (!schema) throw new Error(`no schema ${ref}`);
  return schema;
}

/**
 * The helper's defaults of one schema must be the server's: every non-null default, no null
 * one. `given`: keys with a server default that a test always gives itself.
 */
function expectServerDefaults(schema: ObjectSchema, defaults: Record<string, unknown>, given: readonly string[] = []): void {
  for (const [key, property] of Object.entries(schema.properties)) {
    if (!("default" in property) || given.includes(key)) continue;
    if (property.default === null) expect(defaults, key).not.toHaveProperty(key);
    else expect(defaults[key], key).toEqual(property.default);
  }
  for (const key of Object.keys(defaults)) {
    const property = schema.properties[key];
    expect(property, `${key} is a key of the schema`).toBeDefined();
    // Keys without a default in the schema are lists with pydantic's default_factory.
    if (property && !("default" in property)) {
      expect(property.type, key).toBe("array");
      expect(defaults[key], key).toEqual([]);
    }
  }
}

describe("spec fixtures follow the server's OpenAPI document", () => {
  it("cover every stimulusType of TrialView.spec, as does the registry", () => {
    expect(Object.keys(SPEC_DEFAULTS).sort()).toEqual(Object.keys(mapping).sort());
    expect(Object.keys(registry).sort()).toEqual(Object.keys(mapping).sort());
  });

  it.each(Object.entries(SPEC_DEFAULTS))("fill the server's defaults of %s", (kind, defaults) => {
    const ref = mapping[kind];
    expect(ref).toBeDefined();
    if (ref) expectServerDefaults(schemaAt(ref), Object.fromEntries(Object.entries(defaults)));
  });

  it("fill the server's defaults of a question", () => {
    const question = schemas["Question"];
    expect(question).toBeDefined();
    if (question) expectServerDefaults(question, QUESTION_DEFAULTS, ["id", "type"]); // the server numbers ids (q1, q2 …)
  });

  it("build specs as served: given keys over the defaults, no null keys, fresh lists", () => {
    const a = makeSpec("survey", { title: "About you" });
    expect(a).toEqual({
      stimulusType: "survey",
      title: "About you",
      continueWith: "button",
      continueLabel: "Continue",
      submitLabel: "Submit",
      questions: [],
    });
    expect(makeSpec("survey", {}).questions).not.toBe(a.questions);
    expect(makeSpec("video", { src: "a.mp4", mustComplete: false })).toMatchObject({ src: "a.mp4", mustComplete: false, autoplay: false });
    expect(makeQuestion({ id: "q1", type: "likert", points: 7 })).toEqual({
      id: "q1",
      type: "likert",
      text: "",
      required: true,
      points: 7,
    });
  });
});
