// The contract checker on a small OpenAPI 3.1 document of its own: what it matches, what it
// validates, what it refuses and what it only counts.
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { checkExchanges, coverage } from './response_contract.mjs';

const problemContent = { 'application/problem+json': { schema: { $ref: '#/components/schemas/Problem' } } };
const document = {
  openapi: '3.1.0',
  info: { title: 'checker test', version: '1' },
  paths: {
    '/v1/items/{id}': {
      get: {
        responses: {
          200: { description: 'OK', content: { 'application/json': { schema: { $ref: '#/components/schemas/Item' } } } },
          304: { description: 'Not Modified' },
          '4XX': { $ref: '#/components/responses/Problem' },
        },
      },
    },
    '/v1/items/special': {
      get: { responses: { 200: { description: 'OK', content: { 'application/json': { schema: { type: 'array' } } } } } },
    },
    '/v1/items/{id}/svg': {
      get: { responses: { 200: { description: 'OK', content: { 'image/svg+xml': { schema: { type: 'string' } } } } } },
    },
    '/v1/loose': {
      get: { responses: { 200: { description: 'OK', content: { 'application/json': { schema: { type: 'object', nullable: true } } } } } },
    },
  },
  components: {
    schemas: {
      Problem: { type: 'object', required: ['status'], properties: { status: { type: 'integer' }, 'x-note': true } },
      Item: {
        type: 'object', required: ['id'], additionalProperties: false,
        properties: { id: { type: 'integer' }, created_at: { type: 'string', format: 'date-time' },
          robot_id: { type: ['string', 'null'] } },
      },
    },
    responses: { Problem: { description: 'a problem', content: problemContent } },
  },
};

const exchange = (method, target, status, contentType, body) => ({
  method, target, status, content_type: contentType,
  body_bytes: body === undefined ? 7 : body.length, ...(body === undefined ? {} : { body }),
});
const keys = (map) => [...map.keys()];

test('a body its schema accepts passes; a path parameter and a query are matched', () => {
  const report = checkExchanges(document, [exchange('GET', '/v1/items/7?fields=all', 200,
    'application/json', '{"id":7,"created_at":"2026-12-21T15:00:00.000Z","robot_id":null}')]);
  assert.deepEqual(keys(report.mismatches), []);
  assert.deepEqual(keys(report.undocumented), []);
  assert.equal(report.validated, 1);
});

test('a member of the wrong type, an extra member and a bad date-time are mismatches', () => {
  const report = checkExchanges(document, [exchange('GET', '/v1/items/7', 200, 'application/json',
    '{"id":"7","created_at":"yesterday","colour":"red"}')]);
  const found = keys(report.mismatches).join('\n');
  assert.match(found, /GET \/v1\/items\/\{id\} 200 application\/json \/id: must be integer/);
  assert.match(found, /\/created_at: must match format "date-time"/);
  assert.match(found, /must NOT have additional properties.*colour/);
});

test('one mismatch in every item of a list is one finding', () => {
  const listDocument = structuredClone(document);
  listDocument.paths['/v1/items/special'].get.responses[200].content['application/json'].schema =
    { type: 'array', items: { $ref: '#/components/schemas/Item' } };
  const report = checkExchanges(listDocument, [exchange('GET', '/v1/items/special', 200,
    'application/json', '[{"id":"1"},{"id":"2"},{"id":3}]')]);
  assert.deepEqual([...report.mismatches.values()].map((entry) => entry.count), [1]);
  assert.match(keys(report.mismatches)[0], /200 application\/json \/\*\/id: must be integer/);
});

test('a literal path wins over a template, a template parameter takes one segment', () => {
  const report = checkExchanges(document, [
    exchange('GET', '/v1/items/special', 200, 'application/json', '[1,2]'),
    exchange('GET', '/v1/items/7/svg', 200, 'image/svg+xml'),
    exchange('GET', '/v1/items/7/8', 200, 'application/json', '{}'),
    exchange('GET', '/v1/items/%73pecial', 200, 'application/json', '[]'),
  ]);
  assert.deepEqual(keys(report.mismatches), []);
  assert.deepEqual(keys(report.undocumented), []);
  assert.deepEqual([...report.operations.keys()].sort(),
    ['GET /v1/items/special', 'GET /v1/items/{id}/svg']);
  assert.equal(report.outside, 1);
});

test('a status range and a $ref response object select the Problem schema', () => {
  const good = checkExchanges(document, [
    exchange('GET', '/v1/items/x', 404, 'application/problem+json', '{"status":404}')]);
  assert.deepEqual(keys(good.mismatches), []);
  const bad = checkExchanges(document, [
    exchange('GET', '/v1/items/x', 404, 'application/problem+json', '{"status":"404"}')]);
  assert.match(keys(bad.mismatches)[0], /GET \/v1\/items\/\{id\} 404 application\/problem\+json \/status: must be integer/);
});

test("a problem's status member must be the response's status", () => {
  const report = checkExchanges(document, [
    exchange('GET', '/v1/items/x', 404, 'application/problem+json', '{"status":400}')]);
  assert.deepEqual(keys(report.mismatches),
    ['GET /v1/items/{id} 404 application/problem+json /status: the problem says 400']);
});

test('an undocumented status or content type has no schema', () => {
  const report = checkExchanges(document, [
    exchange('GET', '/v1/items/7', 500, 'application/problem+json', '{"status":500}'),
    exchange('GET', '/v1/items/7', 200, 'text/html'),
  ]);
  assert.deepEqual(keys(report.undocumented).sort(), [
    'GET /v1/items/{id} 200: no content "text/html" documented',
    'GET /v1/items/{id} 500: the status is not documented',
  ]);
});

test('empty bodies and other media types are counted, not validated', () => {
  const report = checkExchanges(document, [
    exchange('GET', '/v1/items/7', 304, '', ''),
    exchange('GET', '/v1/items/7/svg', 200, 'image/svg+xml'),
  ]);
  assert.deepEqual([report.empty, report.notJson, report.validated], [1, 1, 0]);
  assert.deepEqual(keys(report.mismatches), []);
  assert.deepEqual(keys(report.undocumented), []);
});

test('outside the document, problem bodies must still be Problems', () => {
  const report = checkExchanges(document, [
    exchange('GET', '/nowhere', 404, 'application/problem+json', '{"status":"404"}'),
    exchange('DELETE', '/v1/items/7', 405, 'application/problem+json', '{"status":405}'),
    exchange('GET', '/nowhere', 200, 'application/json', '{"anything":1}'),
  ]);
  assert.equal(report.outside, 3);
  assert.deepEqual(keys(report.mismatches),
    ['GET /nowhere (outside the document) 404 /status: must be integer {"type":"integer"} (schema #/properties/status/type)']);
});

test('a JSON body that does not parse, and a schema ajv refuses, are mismatches', () => {
  const report = checkExchanges(document, [
    exchange('GET', '/v1/items/7', 200, 'application/json', '{"id":'),
    exchange('GET', '/v1/loose', 200, 'application/json', '{}'),
  ]);
  const found = keys(report.mismatches).join('\n');
  assert.match(found, /the application\/json body is not JSON/);
  assert.match(found, /GET \/v1\/loose 200 .*the schema does not compile: .*nullable/);
});

test('coverage counts operations exercised and documented responses seen', () => {
  const report = checkExchanges(document, [
    exchange('GET', '/v1/items/7', 200, 'application/json', '{"id":7}'),
    exchange('GET', '/v1/items/7', 403, 'application/problem+json', '{"status":403}'),
  ]);
  const figures = coverage(document, report);
  assert.deepEqual([figures.operations, figures.exercised, figures.statuses, figures.statusesSeen],
    [4, 1, 6, 2]);
  assert.ok(figures.unexercised.includes('GET /v1/loose'));
});
