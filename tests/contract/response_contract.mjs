// Checks recorded HTTP exchanges (tests/support/contract_log.h) against an OpenAPI 3.1 document:
// each response is matched to its operation (path template and method), then to the response
// object of its status and the media object of its content type, and a JSON body is validated
// with ajv against that media object's schema (JSON Schema 2020-12, the dialect of OpenAPI 3.1).
//
// checkExchanges() returns the report: `mismatches` (a body the schema refuses, a JSON type
// whose body does not parse, or a problem whose status member is not the response's), `undocumented` (an operation's response with no schema at all: a
// status, or a content type, the document does not name), and the figures of what was seen.
// Requests outside the document (no path template matches, or a method the path does not
// offer) must still answer problems that are Problem documents; anything else they answer is
// only counted.
import Ajv2020 from 'ajv/dist/2020.js';
import addFormatsModule from 'ajv-formats';

const addFormats = addFormatsModule.default;

const DOCUMENT_ID = 'https://furrow.invalid/openapi.json';
// The OpenAPI 3.1 base dialect's keywords beyond JSON Schema's: annotations for a validator.
const OPENAPI_KEYWORDS = ['discriminator', 'xml', 'externalDocs', 'example'];
// The document is added to ajv whole, for "$ref"s and JSON pointers into it to resolve; its own
// members are annotations to ajv, which compiles only the schemas the pointers select.
const DOCUMENT_MEMBERS = ['openapi', 'info', 'jsonSchemaDialect', 'servers', 'paths', 'webhooks',
  'components', 'security', 'tags'];
const METHODS = ['get', 'put', 'post', 'delete', 'options', 'head', 'patch', 'trace'];

const escapePointer = (token) => token.replaceAll('~', '~0').replaceAll('/', '~1');
const pointerOf = (tokens) => tokens.map((t) => `/${escapePointer(String(t))}`).join('');

export function mediaTypeOf(contentType) {
  return (contentType || '').split(';')[0].trim().toLowerCase();
}

export function isJsonMediaType(type) {
  return type === 'application/json' || type.endsWith('+json');
}

// Every "x-..." member name under `value`: extensions ajv must accept as keywords.
function extensionKeywords(value, found = new Set()) {
  if (Array.isArray(value)) {
    for (const item of value) extensionKeywords(item, found);
  } else if (value && typeof value === 'object') {
    for (const [key, member] of Object.entries(value)) {
      if (key.startsWith('x-')) found.add(key);
      extensionKeywords(member, found);
    }
  }
  return found;
}

// A request path's segments, percent-decoded as the server routes them (a segment that does not
// decode stays as it is).
function pathSegments(path) {
  return path.split('/').map((segment) => {
    try {
      return decodeURIComponent(segment);
    } catch {
      return segment;
    }
  });
}

// A path template as a matcher: "{name}" takes one non-empty segment. Literal segments make a
// template more specific, so /v1/a/b wins over /v1/a/{id}.
function templateMatcher(template) {
  const segments = template.split('/').map((segment) =>
    (/^\{[^}]+\}$/.test(segment) ? null : segment));
  const matches = (requested) => requested.length === segments.length &&
    segments.every((literal, i) => (literal === null ? requested[i] !== '' : literal === requested[i]));
  return { template, matches, literals: segments.filter((s) => s !== null).length };
}

// Long methods and targets (the bad-input corpus sends some) shortened for the report.
const shown = (text, limit = 80) => (text.length > limit ? `${text.slice(0, limit)}...` : text);

export class ResponseContract {
  constructor(document) {
    this.document = document;
    this.ajv = new Ajv2020({ allErrors: true, strictTypes: false, strictTuples: false });
    addFormats(this.ajv);
    // ajv knows OpenAPI 3.0's `nullable`; JSON Schema 2020-12 has type arrays instead.
    this.ajv.removeKeyword('nullable');
    this.ajv.addVocabulary([...OPENAPI_KEYWORDS, ...DOCUMENT_MEMBERS,
      ...extensionKeywords(document)]);
    this.ajv.addSchema(document, DOCUMENT_ID);
    this.validators = new Map();  // schema pointer -> ajv validate function, or the compile error
    this.matchers = Object.keys(document.paths ?? {}).map(templateMatcher)
      .sort((a, b) => b.literals - a.literals);
  }

  // Follows a "$ref" to a member of this document; returns [object, its pointer].
  resolve(object, pointer) {
    const seen = new Set();
    while (object && typeof object.$ref === 'string' && object.$ref.startsWith('#')) {
      if (seen.has(object.$ref)) throw new Error(`$ref cycle at ${object.$ref}`);
      seen.add(object.$ref);
      pointer = decodeURIComponent(object.$ref.slice(1));
      object = pointer.split('/').slice(1)
        .map((token) => token.replaceAll('~1', '/').replaceAll('~0', '~'))
        .reduce((node, token) => node?.[token], this.document);
    }
    return [object, pointer];
  }

  operation(method, path) {
    const requested = pathSegments(path);
    for (const matcher of this.matchers) {
      if (!matcher.matches(requested)) continue;
      const item = this.document.paths[matcher.template];
      const verb = method.toLowerCase();
      const operation = METHODS.includes(verb) ? item[verb] : undefined;
      return { template: matcher.template, operation, verb };
    }
    return { template: null, operation: undefined, verb: method.toLowerCase() };
  }

  // The validate function of the schema at `pointer`, or throws what ajv refused in it.
  validator(pointer) {
    if (!this.validators.has(pointer)) {
      try {
        const validate = this.ajv.getSchema(`${DOCUMENT_ID}#${encodeURI(pointer)}`);
        if (!validate) throw new Error(`no schema at ${pointer}`);
        this.validators.set(pointer, validate);
      } catch (error) {
        this.validators.set(pointer, error);
      }
    }
    const found = this.validators.get(pointer);
    if (found instanceof Error) throw found;
    return found;
  }

  // The schema errors of `body` against the schema at `pointer` ([] when it is valid).
  schemaErrors(pointer, body) {
    let validate;
    try {
      validate = this.validator(pointer);
    } catch (error) {
      return [{ path: pointer, message: `the schema does not compile: ${error.message}` }];
    }
    if (validate(body)) return [];
    // Array indices as "*": one mismatch of every item of a list is one finding.
    return validate.errors.map((error) => ({
      path: error.instancePath.replace(/\/\d+(?=\/|$)/g, '/*') || '/',
      message: `${error.message}${error.params && Object.keys(error.params).length
        ? ` ${JSON.stringify(error.params)}` : ''} (schema ${error.schemaPath})`,
    }));
  }
}

// The response object for `status` among `responses`: the exact code, its range ("4XX"), or
// "default"; [object, key] or [undefined, undefined].
function responseFor(responses, status) {
  for (const key of [String(status), `${String(status)[0]}XX`, 'default']) {
    if (responses?.[key]) return [responses[key], key];
  }
  return [undefined, undefined];
}

// The media object for a media type: exact, then "type/*", then "*/*".
function mediaFor(content, type) {
  for (const key of [type, `${type.split('/')[0]}/*`, '*/*']) {
    if (content?.[key]) return [content[key], key];
  }
  return [undefined, undefined];
}

export function checkExchanges(document, exchanges) {
  const contract = new ResponseContract(document);
  const problemPointer = '/components/schemas/Problem';
  const hasProblemSchema = Boolean(document.components?.schemas?.Problem);
  const report = {
    exchanges: 0, validated: 0, notJson: 0, empty: 0, outside: 0,
    mismatches: new Map(), undocumented: new Map(),
    operations: new Map(),  // "GET /v1/fields" -> Set of statuses seen
  };
  const note = (map, key, example) => {
    const entry = map.get(key) ?? { count: 0, example: shown(example) };
    entry.count += 1;
    map.set(key, entry);
  };
  const validate = (exchange, where, pointer) => {
    let body;
    try {
      body = JSON.parse(exchange.body);
    } catch (error) {
      note(report.mismatches, `${where} /: the ${exchange.content_type} body is not JSON`,
        exchange.target);
      return;
    }
    report.validated += 1;
    // RFC 9457: a problem's status member is the response's status.
    if (mediaTypeOf(exchange.content_type) === 'application/problem+json' &&
        typeof body?.status === 'number' && body.status !== exchange.status) {
      note(report.mismatches, `${where} /status: the problem says ${JSON.stringify(body.status)}`,
        exchange.target);
    }
    const found = new Set(contract.schemaErrors(pointer, body)
      .map((error) => `${where} ${error.path}: ${error.message}`));
    for (const key of found) note(report.mismatches, key, exchange.target);
  };

  for (const exchange of exchanges) {
    report.exchanges += 1;
    const type = mediaTypeOf(exchange.content_type);
    const hasBody = exchange.body_bytes > 0;
    const json = isJsonMediaType(type) && typeof exchange.body === 'string';
    if (!hasBody) report.empty += 1;
    else if (!json) report.notJson += 1;
    const path = exchange.target.split(/[?#]/)[0];
    const { template, operation, verb } = contract.operation(exchange.method, path);
    if (!operation) {
      report.outside += 1;
      if (hasBody && json && type === 'application/problem+json' && hasProblemSchema) {
        validate(exchange,
          `${shown(exchange.method, 20)} ${shown(path)} (outside the document) ${exchange.status}`,
          problemPointer);
      }
      continue;
    }
    const name = `${verb.toUpperCase()} ${template}`;
    if (!report.operations.has(name)) report.operations.set(name, new Set());
    report.operations.get(name).add(exchange.status);
    const [response, key] = responseFor(operation.responses, exchange.status);
    if (!response) {
      note(report.undocumented, `${name} ${exchange.status}: the status is not documented`,
        exchange.target);
      continue;
    }
    if (!hasBody) continue;
    const [resolved, responsePointer] = contract.resolve(response,
      pointerOf(['paths', template, verb, 'responses', key]));
    const [media, mediaKey] = mediaFor(resolved?.content, type);
    if (!media) {
      note(report.undocumented, `${name} ${exchange.status}: no content "${type}" documented`,
        exchange.target);
      continue;
    }
    if (!media.schema) {
      note(report.undocumented, `${name} ${exchange.status} ${type}: no schema`, exchange.target);
      continue;
    }
    if (!json) continue;
    validate(exchange, `${name} ${exchange.status} ${type}`,
      `${responsePointer}${pointerOf(['content', mediaKey, 'schema'])}`);
  }
  return report;
}

// The figures of coverage: operations exercised and documented responses seen.
export function coverage(document, report) {
  let operations = 0, exercised = 0, statuses = 0, statusesSeen = 0;
  const unexercised = [];
  for (const [template, item] of Object.entries(document.paths ?? {})) {
    for (const verb of METHODS) {
      if (!item[verb]) continue;
      const name = `${verb.toUpperCase()} ${template}`;
      const seen = report.operations.get(name);
      operations += 1;
      if (seen) exercised += 1;
      else unexercised.push(name);
      for (const status of Object.keys(item[verb].responses ?? {})) {
        statuses += 1;
        if (seen && [...seen].some((s) => String(s) === status ||
          `${String(s)[0]}XX` === status)) statusesSeen += 1;
      }
    }
  }
  return { operations, exercised, statuses, statusesSeen, unexercised };
}
