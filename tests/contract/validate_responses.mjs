// The contract check (ctest contract_check, after the server tests): validates every response the
// tests recorded (tests/support/contract_log.h) against the OpenAPI document furrowd serves.
//
//   node validate_responses.mjs --responses DIR (--furrowd FURROWD [--web-dir DIR] | --document FILE)
//
// --furrowd takes the document that furrowd serves at /v1/openapi.json from `FURROWD openapi`
// (with the dashboard's routes when --web-dir is given); --document reads a saved one instead. Prints every mismatch (operation,
// status, content type, the body's JSON pointer and what ajv said, how often, one target) and
// the figures of coverage; exits 1 when a body does not match its schema or an operation
// answered a status or content type the document does not describe, 2 on a usage error.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';

import { checkExchanges, coverage } from './response_contract.mjs';

function readExchanges(directory) {
  const exchanges = [];
  const files = fs.existsSync(directory)
    ? fs.readdirSync(directory).filter((name) => /^responses-.*\.jsonl$/.test(name)).sort() : [];
  for (const name of files) {
    const lines = fs.readFileSync(path.join(directory, name), 'utf8').split('\n');
    lines.forEach((line, index) => {
      if (line.trim() === '') return;
      try {
        exchanges.push(JSON.parse(line));
      } catch (error) {
        throw new Error(`${name}:${index + 1}: not a JSON line: ${error.message}`);
      }
    });
  }
  return { exchanges, files: files.length };
}

// The document furrowd serves, as `furrowd openapi` prints it (the same service, built from the
// same route table; with the dashboard's routes, as the web tests serve them).
function servedDocument(furrowd, webDir) {
  const args = ['openapi', ...(webDir ? ['--web-dir', webDir] : [])];
  return JSON.parse(execFileSync(furrowd, args, { encoding: 'utf8', maxBuffer: 64 << 20 }));
}

function printGroup(title, groups) {
  if (groups.size === 0) return;
  console.log(`\n${title} (${groups.size}):`);
  for (const [what, { count, example }] of [...groups].sort()) {
    console.log(`  ${what}\n      ${count} response(s), e.g. ${example}`);
  }
}

async function main() {
  const { values } = parseArgs({ options: {
    responses: { type: 'string' }, furrowd: { type: 'string' }, 'web-dir': { type: 'string' },
    document: { type: 'string' } } });
  if (!values.responses || !(values.furrowd || values.document)) {
    console.error('usage: validate_responses.mjs --responses DIR ' +
      '(--furrowd FURROWD [--web-dir DIR] | --document FILE)');
    return 2;
  }
  const document = values.document
    ? JSON.parse(fs.readFileSync(values.document, 'utf8'))
    : servedDocument(values.furrowd, values['web-dir']);
  const { exchanges, files } = readExchanges(values.responses);
  const report = checkExchanges(document, exchanges);
  const covered = coverage(document, report);

  console.log(`contract check: ${report.exchanges} responses from ${files} test process(es); ` +
    `${report.validated} JSON bodies validated, ${report.notJson} of other types, ` +
    `${report.empty} empty, ${report.outside} to requests outside the document`);
  console.log(`coverage: ${covered.exercised} of ${covered.operations} operations exercised, ` +
    `${covered.statusesSeen} of ${covered.statuses} documented responses seen`);
  if (covered.unexercised.length > 0) {
    console.log(`never exercised: ${covered.unexercised.join(', ')}`);
  }
  printGroup('responses that do not match their schema', report.mismatches);
  printGroup('responses the document has no schema for', report.undocumented);
  const failed = report.mismatches.size > 0 || report.undocumented.size > 0;
  console.log(failed ? '\ncontract check FAILED' : '\ncontract check passed');
  return failed ? 1 : 0;
}

main().then((code) => { process.exitCode = code; }, (error) => {
  console.error(`contract check: ${error.stack ?? error}`);
  process.exitCode = 2;
});
