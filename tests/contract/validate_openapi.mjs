// Checks furrowd's OpenAPI document, read from the file named as the argument (or stdin with
// none): it must be OpenAPI 3.1, valid against the specification's schema
// (@seriousme/openapi-schema-validator); every schema in it must compile as JSON Schema 2020-12
// under ajv's strictSchema mode (which refuses keywords 2020-12 does not know, such as OpenAPI 3.0's
// `nullable`); and every path template expression must be a path parameter of each of its
// operations, and each path parameter an expression of the path. Prints each error; exits 1 when
// there is one.
import { readFileSync } from "node:fs";
import { Validator } from "@seriousme/openapi-schema-validator";
import Ajv2020 from "ajv/dist/2020.js";
import addFormatsModule from "ajv-formats";

const addFormats = addFormatsModule.default;
const source = process.argv[2] ?? "/dev/stdin";
const errors = [];

let document;
try {
  document = JSON.parse(readFileSync(source, "utf8"));
} catch (error) {
  console.error(`validate_openapi: cannot read the document from ${source}: ${error.message}`);
  process.exit(1);
}

if (typeof document.openapi !== "string" || !document.openapi.startsWith("3.1.")) {
  errors.push(`/openapi: ${JSON.stringify(document.openapi)} is not an OpenAPI 3.1 version`);
}

const validator = new Validator();
const result = await validator.validate(document);
for (const error of result.valid ? [] : result.errors) {
  errors.push(`${error.instancePath || "/"}: ${error.message} ${JSON.stringify(error.params)}`);
}

// The OpenAPI 3.1 dialect's own keywords, beside JSON Schema 2020-12's.
// strictSchema refuses unknown keywords; the type and tuple checks are lint, not validity.
const ajv = new Ajv2020({ strictSchema: true, strictTypes: false, strictTuples: false });
addFormats(ajv);
for (const keyword of ["discriminator", "xml", "externalDocs", "example"]) {
  ajv.addKeyword({ keyword });
}
// ajv knows OpenAPI 3.0's `nullable`; JSON Schema 2020-12 has type arrays instead.
ajv.removeKeyword("nullable");
// The document's schemas as one schema's $defs, for the $refs "#/components/schemas/NAME" to
// resolve.
function rebase(schema, base) {
  return JSON.parse(JSON.stringify(schema).replaceAll('"#/components/schemas/', `"${base}#/$defs/`));
}
ajv.addSchema({ $defs: rebase(document.components?.schemas ?? {}, "") }, "furrow-schemas");

function escapePointer(token) {
  return String(token).replaceAll("~", "~0").replaceAll("/", "~1");
}

// Compiles `schema` (found at `pointer`), its $refs resolved against the document's components.
function checkSchema(schema, pointer) {
  try {
    ajv.compile(rebase(schema, "furrow-schemas"));
  } catch (error) {
    errors.push(`${pointer}: not a strict JSON Schema 2020-12 schema: ${error.message}`);
  }
}

for (const [name, schema] of Object.entries(document.components?.schemas ?? {})) {
  checkSchema(schema, `/components/schemas/${escapePointer(name)}`);
}

const methods = ["get", "put", "post", "delete", "options", "head", "patch", "trace"];
for (const [path, item] of Object.entries(document.paths ?? {})) {
  const base = `/paths/${escapePointer(path)}`;
  const expressions = [...path.matchAll(/\{([^}]*)\}/g)].map((match) => match[1]);
  for (const expression of expressions) {
    if (!/^[A-Za-z0-9_-]+$/.test(expression)) {
      errors.push(`${base}: template expression {${expression}} is not a parameter name`);
    }
  }
  for (const method of methods.filter((m) => item[m])) {
    const operation = item[method];
    const pointer = `${base}/${method}`;
    const parameters = [...(item.parameters ?? []), ...(operation.parameters ?? [])];
    const inPath = parameters.filter((p) => p.in === "path").map((p) => p.name);
    for (const expression of expressions) {
      if (!inPath.includes(expression)) {
        errors.push(`${pointer}: path parameter {${expression}} is not declared`);
      }
    }
    for (const name of inPath) {
      if (!expressions.includes(name)) {
        errors.push(`${pointer}: path parameter ${name} is not in the path`);
      }
    }
    (operation.parameters ?? []).forEach((parameter, i) => {
      if (parameter.schema) checkSchema(parameter.schema, `${pointer}/parameters/${i}/schema`);
    });
    const bodies = [["requestBody", operation.requestBody]];
    for (const [status, response] of Object.entries(operation.responses ?? {})) {
      bodies.push([`responses/${status}`, response]);
    }
    for (const [where, body] of bodies) {
      for (const [type, media] of Object.entries(body?.content ?? {})) {
        if (media.schema) {
          checkSchema(media.schema, `${pointer}/${where}/content/${escapePointer(type)}/schema`);
        }
      }
    }
  }
}

for (const error of errors) console.log(error);
if (errors.length > 0) {
  console.log(`openapi_valid: ${errors.length} errors in the document`);
  process.exit(1);
}
console.log(
  `openapi_valid: valid OpenAPI ${document.openapi}, ` +
    `${Object.keys(document.paths ?? {}).length} paths, ` +
    `${Object.keys(document.components?.schemas ?? {}).length} schemas`,
);
