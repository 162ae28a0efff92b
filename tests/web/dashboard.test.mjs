// The dashboard in a real browser: headless Debian Chromium driven by playwright-core, against a
// real furrowd and two simulated furrow-agents that this test starts on loopback, with an
// ephemeral HTTP port and a DDS domain of its own. A field and two missions are made over the
// API; one is run to completion before the browser looks, the other runs while the browser
// watches it live. Every page must load without a console error; screenshots of each page go
// to $FURROW_WEB_SCREENSHOTS.
//
// Environment: FURROWD and FURROW_AGENT (the binaries; ctest sets them), CHROMIUM (default
// /usr/bin/chromium), FURROW_WEB_SCREENSHOTS (default: a new directory under the system's temp
// dir), FURROW_WEB_DIR (default: the source tree's server/web).
// Run: node tests/web/dashboard.test.mjs (after `npm ci --prefix tests/web`).
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

import { formatArea, formatDistance, formatDuration } from '../../server/web/format.js';

const here = path.dirname(fileURLToPath(import.meta.url));
const env = {
  furrowd: required('FURROWD'),
  agent: required('FURROW_AGENT'),
  chromium: process.env.CHROMIUM || '/usr/bin/chromium',
  webDir: process.env.FURROW_WEB_DIR || path.resolve(here, '../../server/web'),
  shots: process.env.FURROW_WEB_SCREENSHOTS || fs.mkdtempSync(path.join(os.tmpdir(), 'furrow-shots-')),
};
// A 10 m x 6 m field with an obstacle (several cells): about 150 m of path, some 13 s of
// simulated work at 20x real time.
const FIELD = {
  name: 'dashboard-plot',
  boundary: [[0, 0], [10, 0], [10, 6], [0, 6]],
  obstacles: [[[4, 2.5], [6, 2.5], [6, 3.5], [4, 3.5]]],
};
const TIME_SCALE = '20';
const MISSION_NAME = 'Plot A – drilling';
// Two simulated robots with different controllers, so that the compare view compares: r1 runs
// the finished mission, r2 the live one.
const ROBOTS = { r1: 'tuned-law+ff-pi', r2: 'improved-pid' };
const VIEWPORT = { width: 1280, height: 800 };
// The summary cells of the mission view and where GET /v1/missions/{id}/report has each value.
const SUMMARY_KEYS = {
  planned_length_m: (r) => r.metrics.planned_length_m,
  tracked_length_m: (r) => r.metrics.tracked_length_m,
  run_time_s: (r) => r.metrics.run_time_s,
  lateral_straights_rms_m: (r) => r.metrics.lateral_straights_m.rms,
  lateral_straights_p95_m: (r) => r.metrics.lateral_straights_m.p95,
  lateral_straights_max_m: (r) => r.metrics.lateral_straights_m.max,
  lateral_turns_rms_m: (r) => r.metrics.lateral_turns_m.rms,
  lateral_turns_p95_m: (r) => r.metrics.lateral_turns_m.p95,
  lateral_turns_max_m: (r) => r.metrics.lateral_turns_m.max,
  heading_straights_rms_rad: (r) => r.metrics.heading_straights_rad.rms,
  heading_turns_rms_rad: (r) => r.metrics.heading_turns_rad.rms,
  sample_count: (r) => r.sample_count,
};

function required(name) {
  const value = process.env[name];
  if (!value) throw new Error(`${name} must name the binary (ctest sets it)`);
  return value;
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function waitFor(what, probe, timeoutMs, pollMs = 100) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const value = await probe();
    if (value) return value;
    if (Date.now() > deadline) throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await sleep(pollMs);
  }
}

// The environment of a child: ours without FURROW_* (no stray configuration reaches furrowd).
function childEnv() {
  return Object.fromEntries(Object.entries(process.env).filter(([k]) => !k.startsWith('FURROW_')));
}

// Children this test started, killed at exit whatever happens (a failed assertion included).
const children = new Set();
process.on('exit', () => {
  for (const child of children) child.kill('SIGKILL');
});

function start(binary, args, logName) {
  const child = spawn(binary, args, { env: childEnv(), stdio: ['ignore', 'pipe', 'pipe'] });
  children.add(child);
  child.stdoutText = '';
  child.stderrText = '';
  child.stdout.on('data', (chunk) => { child.stdoutText += chunk; });
  child.stderr.on('data', (chunk) => { child.stderrText += chunk; });
  child.exited = new Promise((resolve) => child.on('exit', (code, signal) => {
    children.delete(child);
    fs.writeFileSync(path.join(env.shots, logName), child.stderrText);
    resolve(code ?? signal);
  }));
  return child;
}

async function stop(child) {
  if (!child || !children.has(child)) return;
  child.kill('SIGTERM');
  const timer = setTimeout(() => child.kill('SIGKILL'), 20000);
  await child.exited;
  clearTimeout(timer);
}

// A DDS domain of this process's own, by the protocol of tests/support/dds_domain.h: an flock
// on /tmp/furrow-dds-domain-<id>.lock, searched from process.pid % 200 + 1, held (by flock(1)
// around a `tail --pid` that ends with this process) until this process exits.
async function acquireDomain() {
  const start0 = process.pid % 200;
  for (let i = 0; i < 200; ++i) {
    const domain = 1 + ((start0 + i) % 200);
    const holder = spawn('flock', ['-n', '-E', '75', `/tmp/furrow-dds-domain-${domain}.lock`,
      'tail', `--pid=${process.pid}`, '-f', '/dev/null'], { stdio: 'ignore' });
    const outcome = await Promise.race([
      new Promise((resolve) => holder.on('exit', (code) => resolve(code))),
      sleep(300).then(() => 'held'),
    ]);
    if (outcome === 'held') {
      children.add(holder);
      return { domain, holder };
    }
  }
  return { domain: 1 + start0, holder: null }; // every id taken: share one rather than fail
}

const state = {};

async function api(method, target, body, token = state.adminToken) {
  const response = await fetch(state.base + target, {
    method,
    headers: { Authorization: `Bearer ${token}`, ...(body ? { 'Content-Type': 'application/json' } : {}) },
    body: body ? JSON.stringify(body) : undefined,
  });
  const text = await response.text();
  if (!response.ok) throw new Error(`${method} ${target}: ${response.status} ${text}`);
  return text ? JSON.parse(text) : null;
}

const missionStatus = async (id) => (await api('GET', `/v1/missions/${id}`)).status;

async function runToCompletion(id, robot) {
  await api('POST', `/v1/missions/${id}/dispatch`, { robot_id: robot });
  await waitFor(`mission ${id} completed`, async () => (await missionStatus(id)) === 'completed', 120000, 250);
  // The last telemetry batch may be stored a moment after the completion state.
  await waitFor(`mission ${id}'s complete telemetry`, async () => {
    const report = await api('GET', `/v1/missions/${id}/report`);
    return report.metrics.outcome === 'reached_end' && report.seq.missing === 0;
  }, 20000, 250);
}

// A new page that records console errors and uncaught exceptions.
async function newPage(context = state.context) {
  const page = await context.newPage();
  page.errors = [];
  page.on('console', (message) => {
    if (message.type() === 'error') page.errors.push(`console: ${message.text()}`);
  });
  page.on('pageerror', (error) => page.errors.push(`pageerror: ${error.message}`));
  return page;
}

async function shoot(page, name) {
  await page.screenshot({ path: path.join(env.shots, `${name}.png`), fullPage: true });
}

function assertNoErrors(page, allowed = []) {
  const errors = page.errors.filter((e) => !allowed.some((pattern) => pattern.test(e)));
  assert.deepEqual(errors, [], `console errors on ${page.url()}`);
}

const attr = (page, selector, name) => page.locator(selector).first().getAttribute(name);

before(async () => {
  fs.mkdirSync(env.shots, { recursive: true });
  state.dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'furrow-web-test-'));
  const { domain, holder } = await acquireDomain();
  state.domainHolder = holder;
  state.furrowd = start(env.furrowd, ['--listen', '127.0.0.1:0', '--data-dir', state.dataDir,
    '--domain', String(domain), '--web-dir', env.webDir, '--dispatch-resend-s', '0.5',
    '--log-level', 'warn'], 'furrowd.log');
  const listening = await waitFor('furrowd listening', () => {
    for (const line of state.furrowd.stderrText.split('\n')) {
      try {
        const event = JSON.parse(line);
        if (event.event === 'listening') return event;
      } catch { /* not a whole JSON line yet */ }
    }
    if (state.furrowd.exitCode !== null) throw new Error(`furrowd exited: ${state.furrowd.stderrText}`);
    return null;
  }, 20000, 50);
  state.base = `http://${listening.address}`;
  state.adminToken = fs.readFileSync(path.join(state.dataDir, 'admin.token'), 'utf8').trim();
  state.viewerToken = (await api('POST', '/v1/tokens', { role: 'viewer', name: 'dashboard-test' })).token;
  state.agents = Object.entries(ROBOTS).map(([robot, controller]) => start(env.agent, ['--robot-id',
    robot, '--backend', 'sim', '--time-scale', TIME_SCALE, '--domain', String(domain),
    '--controller', controller, '--liveliness-lease-s', '1'], `agent-${robot}.log`));
  await waitFor('the robots online', async () => {
    const { robots } = await api('GET', '/v1/robots');
    return Object.keys(ROBOTS).every((id) => robots.some((r) => r.id === id && r.status === 'online'));
  }, 30000, 100);

  state.fieldId = (await api('POST', '/v1/fields', FIELD)).id;
  const plan = { field_id: state.fieldId, swath_width_m: 0.5, order: 'paper' };
  state.done = (await api('POST', '/v1/missions', { ...plan, name: MISSION_NAME })).id;
  state.live = (await api('POST', '/v1/missions', plan)).id;
  state.mission = await api('GET', `/v1/missions/${state.done}`);
  await runToCompletion(state.done, 'r1');
  state.report = await api('GET', `/v1/missions/${state.done}/report`);

  state.browser = await chromium.launch({
    executablePath: env.chromium,
    headless: true,
    // Playwright gives each launch a fresh, empty --user-data-dir. Without the networking
    // flags Chromium tries to reach Google's services, which this offline machine refuses.
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-quic',
      '--no-first-run', '--disable-component-update', '--disable-sync'],
  });
  state.context = await state.browser.newContext({ viewport: VIEWPORT });
});

after(async () => {
  await state.browser?.close();
  for (const agent of state.agents ?? []) await stop(agent);
  await stop(state.furrowd);
  if (state.domainHolder) state.domainHolder.kill('SIGTERM');
  if (state.dataDir) fs.rmSync(state.dataDir, { recursive: true, force: true });
  console.log(`screenshots and logs: ${env.shots}`);
});

test('a request without a token lands on the login page, which signs in', async () => {
  const anonymous = await state.browser.newContext({ viewport: VIEWPORT });
  const page = await newPage(anonymous);
  await page.goto(`${state.base}/#/fleet`);
  assert.equal(new URL(page.url()).pathname, '/login');
  await page.locator('#login-form').waitFor();
  await shoot(page, 'login');
  assertNoErrors(page);
  // A bad token: the form again, with its error (the 401 document is the one console error).
  await page.fill('#token', 'fw_not-a-token');
  await page.locator('#login-form [type=submit]').click();
  await page.waitForLoadState();
  await page.locator('#login-error').waitFor({ state: 'visible' });
  assert.equal(new URL(page.url()).pathname, '/login');
  assertNoErrors(page, [/401/]);
  page.errors = [];
  await page.fill('#token', state.viewerToken);
  await page.locator('#login-form [type=submit]').click();
  await page.waitForURL((url) => url.pathname === '/');
  const cookies = await anonymous.cookies();
  const cookie = cookies.find((c) => c.name === 'furrow_session');
  assert.ok(cookie, 'the login sets the furrow_session cookie');
  assert.notEqual(cookie.value, state.viewerToken, 'the cookie carries the token');
  assert.equal(cookie.httpOnly, true);
  assert.equal(cookie.sameSite, 'Strict');
  assertNoErrors(page);
  // Sign out: the session ends, the cookie goes, the page needs a sign-in again.
  await page.locator('#sign-out').click();
  await page.waitForURL((url) => url.pathname === '/login');
  assert.ok(!(await anonymous.cookies()).some((c) => c.name === 'furrow_session'));
  await page.goto(`${state.base}/`);
  assert.equal(new URL(page.url()).pathname, '/login');
  assertNoErrors(page);
  await anonymous.close();
});

test('the link furrowd prints at its first start signs in', async () => {
  const line = state.furrowd.stdoutText.split('\n').find((l) => l.startsWith('dashboard: '));
  assert.ok(line, `furrowd printed no dashboard link: ${JSON.stringify(state.furrowd.stdoutText)}`);
  const link = line.slice('dashboard: '.length);
  assert.equal(link, `${state.base}/login?token=${state.adminToken}`);
  assert.ok(!state.furrowd.stderrText.includes(state.adminToken), 'the token is in the log');
  const page = await newPage(state.context); // this context is the one later tests use
  await page.goto(link);
  assert.equal(new URL(page.url()).pathname, '/');
  assert.equal(new URL(page.url()).search, '', 'the token stays out of the address bar');
  await page.close();
});

test('the fleet shows the robots', async () => {
  const page = await newPage();
  await page.goto(`${state.base}/#/fleet`);
  for (const robot of Object.keys(ROBOTS)) {
    const row = page.locator(`[data-testid=robot-row][data-robot-id=${robot}]`);
    await row.waitFor();
    const status = (await row.locator('[data-testid=robot-status]').textContent()).trim();
    assert.equal(status, 'online', `${robot}'s status`);
  }
  await shoot(page, 'fleet');
  assertNoErrors(page);
  await page.close();
});

test('the fields list and the field view with its cells and coverage order', async () => {
  const page = await newPage();
  await page.goto(`${state.base}/#/fields`);
  await page.locator('[data-testid=field-row]').first().waitFor();
  assert.ok(await page.locator('[data-testid=field-row]').count() >= 1);
  // The area as the formatters write it (the plot is under 0.5 ha: m²).
  const field = await api('GET', `/v1/fields/${state.fieldId}`);
  const area = page.locator(`[data-testid=field-row][data-field-id="${state.fieldId}"] [data-testid=field-area]`);
  assert.equal((await area.textContent()).trim(), formatArea(field.area_m2));
  assert.match(formatArea(field.area_m2), / m²$/);
  await shoot(page, 'fields');
  assertNoErrors(page);
  await page.goto(`${state.base}/#/fields/${state.fieldId}`);
  await page.locator('[data-testid=field-map] [data-testid=cell]').first().waitFor();
  const cells = page.locator('[data-testid=field-map] [data-testid=cell]');
  const count = await cells.count();
  assert.ok(count >= 2, `${count} cells drawn; the obstacle splits the field`);
  for (let i = 0; i < count; ++i) assert.ok(await cells.nth(i).getAttribute('data-cell') !== null);
  await page.locator('[data-testid=cell-order]').first().waitFor({ state: 'attached' });
  await shoot(page, 'field');
  assertNoErrors(page);
  await page.close();
});

test('the mission list shows each mission\'s name and key parameters', async () => {
  const page = await newPage();
  await page.goto(`${state.base}/#/missions`);
  const row = (id) => page.locator(`[data-testid=mission-row][data-mission-id="${id}"]`);
  await row(state.done).waitFor();
  const text = async (id, testid) => (await row(id).locator(`[data-testid=${testid}]`).textContent()).trim();
  const { stats, params } = state.mission;
  assert.equal(await text(state.done, 'mission-name'), `${MISSION_NAME} mission ${state.done}`);
  assert.equal(await text(state.live, 'mission-name'), `mission ${state.live}`);
  assert.equal(await text(state.done, 'mission-length'), formatDistance(stats.path_length_m));
  assert.equal(await text(state.done, 'mission-duration'), formatDuration(stats.planned_duration_s));
  assert.equal(await text(state.done, 'mission-tool-width'), `${params.swath_width_m.toFixed(2)} m`);
  const cells = (await row(state.done).locator('td').allTextContents()).map((t) => t.trim());
  assert.equal(cells[1], FIELD.name);
  assert.equal(cells[2], 'completed');
  assert.equal(cells[3], 'r1');
  // Newest first.
  const ids = await page.locator('[data-testid=mission-row]').evaluateAll(
    (rows) => rows.map((r) => Number(r.dataset.missionId)));
  assert.deepEqual(ids, [...ids].sort((a, b) => b - a));
  await shoot(page, 'missions');
  // The mission page carries the name as its title.
  await page.goto(`${state.base}/#/missions/${state.done}`);
  await page.locator('[data-testid=mission-title]').waitFor();
  assert.equal((await page.locator('[data-testid=mission-title]').textContent()).trim(),
    `${MISSION_NAME} mission ${state.done}`);
  assert.equal(await page.title(), `${MISSION_NAME} · Furrow`);
  assertNoErrors(page);
  await page.close();
});

// Holds the requests `matches` picks until the returned release() is called.
async function holdRequests(page, matches) {
  let release;
  const released = new Promise((resolve) => { release = resolve; });
  await page.route((url) => matches(url), async (route) => {
    await released;
    await route.continue();
  });
  return release;
}

test('long views show a loading indicator while their request is in flight', async () => {
  const page = await newPage();
  // The view: the mission and its telemetry held.
  const releaseView = await holdRequests(page, (url) =>
    url.pathname === `/v1/missions/${state.done}` || url.pathname === `/v1/missions/${state.done}/telemetry`);
  // The report: held separately, after the view is drawn.
  const releaseReport = await holdRequests(page, (url) => url.pathname === `/v1/missions/${state.done}/report`);
  await page.goto(`${state.base}/#/missions/${state.done}`);
  const view = page.locator('#view');
  const viewIndicator = page.locator('#view > [data-testid=loading]');
  await viewIndicator.waitFor({ state: 'visible' });
  assert.equal(await viewIndicator.getAttribute('role'), 'status');
  assert.equal(await view.getAttribute('aria-busy'), 'true');
  assert.equal(await page.locator('[data-testid=mission-map]').count(), 0);
  await shoot(page, 'loading');
  releaseView();
  await page.locator('[data-testid=mission-map]').waitFor();
  await viewIndicator.waitFor({ state: 'detached' });
  assert.equal(await view.getAttribute('aria-busy'), null);
  const panel = page.locator('[data-testid=summary-panel]');
  const reportIndicator = panel.locator('[data-testid=loading]');
  await reportIndicator.waitFor({ state: 'visible' });
  assert.match(await reportIndicator.textContent(), /Computing the report/);
  assert.equal(await reportIndicator.getAttribute('role'), 'status');
  assert.equal(await panel.getAttribute('aria-busy'), 'true');
  releaseReport();
  await panel.locator('[data-testid=summary]').waitFor();
  assert.equal(await reportIndicator.count(), 0);
  assert.equal(await panel.getAttribute('aria-busy'), null);
  await page.unrouteAll();
  assertNoErrors(page);

  // A failed request: the indicator goes, the error is shown.
  await page.route((url) => url.pathname === `/v1/missions/${state.done}/report`, (route) => route.fulfill({
    status: 503,
    contentType: 'application/problem+json',
    body: JSON.stringify({ type: 'about:blank', title: 'Service Unavailable', status: 503,
      detail: 'the report could not be computed now', instance: '/' }),
  }));
  await page.goto(`${state.base}/#/fleet`);
  await page.goto(`${state.base}/#/missions/${state.done}`);
  const alert = panel.locator('[role=alert]');
  await alert.waitFor();
  assert.match(await alert.textContent(), /503: the report could not be computed now/);
  assert.equal(await panel.locator('[data-testid=loading]').count(), 0);
  assert.equal(await panel.getAttribute('aria-busy'), null);
  await page.unrouteAll();
  // The same for the view's own request.
  await page.route((url) => url.pathname === `/v1/missions/${state.done}`, (route) => route.fulfill({
    status: 500, contentType: 'application/problem+json',
    body: JSON.stringify({ type: 'about:blank', title: 'Internal Server Error', status: 500,
      detail: 'the store failed', instance: '/' }),
  }));
  await page.goto(`${state.base}/#/fleet`);
  await page.goto(`${state.base}/#/missions/${state.done}`);
  await view.locator('[role=alert]').waitFor();
  assert.match(await view.locator('[role=alert]').textContent(), /500: the store failed/);
  assert.equal(await viewIndicator.count(), 0);
  assert.equal(await view.getAttribute('aria-busy'), null);
  await page.unrouteAll();
  assertNoErrors(page, [/status of 50[03]/]);
  await page.close();
});

test('the mission view draws both paths, the charts and the report\'s numbers', async () => {
  const page = await newPage();
  await page.goto(`${state.base}/#/missions/${state.done}`);
  const map = page.locator('[data-testid=mission-map]');
  await map.locator('[data-testid=tracked-path]').first().waitFor();
  assert.ok(await map.locator('[data-testid=planned-path]').count() >= 1, 'planned path drawn');
  const points = Number(await attr(map, '[data-testid=tracked-path]', 'data-points'));
  assert.ok(points > 1, `tracked path has ${points} points`);
  assert.ok(await map.locator('[data-testid=robot-marker]').count() >= 1, 'robot marker drawn');
  const samples = state.report.sample_count;
  for (const chart of ['lateral-chart', 'heading-chart']) {
    const plotted = await waitFor(`${chart} samples`, async () =>
      Number(await attr(page, `[data-testid=${chart}]`, 'data-samples')) || 0, 10000);
    assert.ok(plotted >= Math.min(samples, 100) && plotted <= samples,
      `${chart}: ${plotted} of ${samples} samples plotted`);
  }
  const summary = page.locator('[data-testid=summary]');
  await summary.waitFor();
  for (const [key, pick] of Object.entries(SUMMARY_KEYS)) {
    const text = await summary.locator(`[data-testid=summary-${key}]`).getAttribute('data-value');
    const shown = Number(text);
    const expected = pick(state.report);
    assert.ok(text !== null && Number.isFinite(shown), `summary-${key} has data-value ${text}`);
    assert.ok(Math.abs(shown - expected) <= 1e-9 * Math.max(1, Math.abs(expected)),
      `summary-${key}: shown ${shown}, report ${expected}`);
  }
  // Durations and distances as the formatters write them.
  const shown = async (key) => (await summary.locator(`[data-testid=summary-${key}]`).textContent()).trim();
  assert.equal(await shown('run_time_s'), formatDuration(state.report.metrics.run_time_s));
  assert.match(await shown('run_time_s'), /^\d+:\d\d min$/);
  assert.equal(await shown('planned_length_m'), formatDistance(state.report.metrics.planned_length_m));
  assert.equal((await page.locator('[data-testid=live-status]').textContent()).trim(), 'completed');
  // The downloads: buttons that fetch with the cookie and save the API's representation.
  const formats = {
    'download-geojson': (text) => JSON.parse(text).type === 'FeatureCollection',
    'download-path-csv': (text) => text.split('\n').length > 10,
    'download-telemetry-csv': (text) => text.trim().split('\n').length === samples + 1,
  };
  for (const [testid, valid] of Object.entries(formats)) {
    const [download] = await Promise.all([
      page.waitForEvent('download'),
      page.locator(`[data-testid=${testid}]`).first().click(),
    ]);
    const text = fs.readFileSync(await download.path(), 'utf8');
    assert.ok(valid(text), `${testid} (${download.suggestedFilename()}): ${text.slice(0, 200)}`);
  }
  await shoot(page, 'mission');
  assertNoErrors(page);
  await page.close();
});

test('the mission view lists its runs and shows the one chosen', async () => {
  const {runs} = await api('GET', `/v1/missions/${state.done}/runs`);
  assert.equal(runs.length, 1);
  const run = runs[0];
  const page = await newPage();
  await page.goto(`${state.base}/#/missions/${state.done}`);
  const rows = page.locator('[data-testid=run-row]');
  await rows.first().waitFor();
  assert.equal(await rows.count(), 1);
  const row = rows.first();
  assert.equal(Number(await row.getAttribute('data-run-id')), run.id);
  assert.equal(await row.getAttribute('aria-current'), 'true', 'the latest run is shown by default');
  const cells = (await row.locator('td').allTextContents()).map((t) => t.trim());
  assert.equal(cells[1], 'completed');
  assert.equal(cells[2], 'r1');
  assert.equal(Number(cells[5]), run.sample_count);
  assert.equal(run.sample_count, state.report.sample_count);
  // The same run chosen explicitly: its own telemetry and report.
  await page.goto(`${state.base}/#/missions/${state.done}?run=${run.id}`);
  const count = page.locator('[data-testid=summary] [data-testid=summary-sample_count]');
  await count.waitFor();
  assert.equal(Number(await count.getAttribute('data-value')), run.sample_count);
  await page.locator('[data-testid=run-row][aria-current=true]').waitFor();
  await shoot(page, 'mission-runs');
  assertNoErrors(page);
  await page.close();
});

test('the as-seeded layer draws seeded, missed and seeded twice with the report\'s figures', async () => {
  const page = await newPage();
  await page.goto(`${state.base}/#/missions/${state.done}`);
  const map = page.locator('[data-testid=mission-map]');
  await map.locator('[data-testid=tracked-path]').first().waitFor();
  assert.equal(await map.locator('[data-testid=as-seeded-area]').count(), 0, 'no layer before the toggle');
  await page.locator('[data-testid=as-seeded-toggle]').check();
  const figures = page.locator('[data-testid=as-seeded-figures]');
  await figures.waitFor({ timeout: 30000 });
  const layer = map.locator('[data-testid=as-seeded-layer]');
  assert.equal(await layer.getAttribute('visibility'), 'visible');
  const expected = state.report.as_seeded;
  for (const name of ['seeded', 'missed', 'seeded_twice']) {
    assert.equal(await layer.locator(`[data-testid=as-seeded-area][data-layer=${name}]`).count(), 1, `${name} drawn`);
    const item = figures.locator(`li[data-layer=${name}]`);
    assert.equal(Number(await item.getAttribute('data-ha')), expected[name].ha, `${name} ha`);
    assert.equal(Number(await item.getAttribute('data-percent')), expected[name].percent_of_field, `${name} %`);
  }
  const seeded = await layer.locator('[data-layer=seeded]').getAttribute('d');
  assert.ok(seeded && seeded.length > 10, `seeded area has a path: ${seeded?.slice(0, 80)}`);
  await shoot(page, 'mission-as-seeded');
  await page.locator('[data-testid=as-seeded-toggle]').uncheck();
  assert.equal(await layer.getAttribute('visibility'), 'hidden');
  assertNoErrors(page);
  await page.close();
});

test('a running mission updates on screen without a reload', async () => {
  await api('POST', `/v1/missions/${state.live}/dispatch`, { robot_id: 'r2' });
  await waitFor('the live mission running', async () => (await missionStatus(state.live)) === 'running', 30000, 50);
  const page = await newPage();
  await page.goto(`${state.base}/#/missions/${state.live}`);
  const status = page.locator('[data-testid=live-status]');
  const chart = '[data-testid=lateral-chart]';
  await status.waitFor();
  const seen = new Set();
  const samples = [];
  await waitFor('the live mission completed on screen', async () => {
    seen.add((await status.textContent()).trim());
    samples.push(Number(await attr(page, chart, 'data-samples')) || 0);
    return seen.has('completed');
  }, 180000, 100);
  await shoot(page, 'mission-live');
  const grew = samples.some((n, i) => i > 0 && n > samples[i - 1]);
  console.log(`# live: status ${[...seen].join(' -> ')}; data-samples ${samples[0]} -> ${samples.at(-1)}`);
  assert.ok((seen.has('running') && seen.has('completed')) || grew,
    `live-status went through ${[...seen].join(', ')}; data-samples ${samples[0]} -> ${samples.at(-1)}`);
  assert.ok(seen.has('running'), `live-status showed ${[...seen].join(', ')}`);
  assertNoErrors(page);
  await page.close();
  await waitFor('the live mission\'s complete telemetry', async () =>
    (await api('GET', `/v1/missions/${state.live}/report`)).seq.missing === 0, 20000, 250);
});

test('the compare view shows both runs', async () => {
  const page = await newPage();
  await page.goto(`${state.base}/#/compare?a=${state.done}&b=${state.live}`);
  await page.locator('[data-testid=tracked-path-a]').first().waitFor();
  await page.locator('[data-testid=tracked-path-b]').first().waitFor();
  const chart = page.locator('[data-testid=compare-chart]');
  await chart.waitFor();
  await waitFor('two series on the compare chart', async () => (await chart.getAttribute('data-series')) === '2', 10000);
  await page.locator('[data-testid=summary-row-a]').waitFor();
  await page.locator('[data-testid=summary-row-b]').waitFor();
  await shoot(page, 'compare');
  assertNoErrors(page);
  await page.close();
});

test('a cancelled run is resumed from the runs panel and the new run says where from', async () => {
  const plan = { field_id: state.fieldId, swath_width_m: 0.5, order: 'paper' };
  const id = (await api('POST', '/v1/missions', plan)).id;
  await api('POST', `/v1/missions/${id}/dispatch`, { robot_id: 'r1' });
  await waitFor('the run part-way', async () => {
    const { runs } = await api('GET', `/v1/missions/${id}/runs`);
    return runs[0]?.confirmed_s_m > 20;
  }, 60000, 100);
  await api('POST', `/v1/missions/${id}/cancel`);
  await waitFor('the run cancelled and its robot free', async () =>
    (await missionStatus(id)) === 'cancelled' &&
    (await api('GET', '/v1/robots/r1')).status === 'online', 20000, 100);
  const page = await newPage();
  await page.goto(`${state.base}/#/missions/${id}`);
  const button = page.locator('[data-testid=resume-run-button]');
  await button.waitFor();
  const [cancelled] = (await api('GET', `/v1/missions/${id}/runs`)).runs;
  assert.equal((await page.locator('[data-testid=resume-run]').textContent()).trim(),
    `Run ${cancelled.id} is cancelled (stopped at ${cancelled.confirmed_s_m.toFixed(1)} m). ` +
    'Resume from here');
  await shoot(page, 'mission-resume-button');
  await button.click();
  await waitFor('the new run shown', async () => page.url().includes('?run='), 10000, 50);
  const resumedFrom = page.locator('[data-testid=run-resumed-from]');
  await resumedFrom.waitFor();
  const { runs } = await api('GET', `/v1/missions/${id}/runs`);
  assert.equal(runs.length, 2);
  assert.equal(runs[1].resumed_from_run_id, runs[0].id);
  assert.ok(page.url().endsWith(`?run=${runs[1].id}`), page.url());
  assert.equal((await resumedFrom.textContent()).trim(),
    `resumed from run ${runs[0].id} at ${runs[1].start_s_m.toFixed(1)} m`);
  assert.equal(await page.locator('[data-testid=resume-run-button]').count(), 0,
    'the latest run is the resumed one, which is not resumable');
  assert.ok(!(await page.locator('[data-testid=runs-panel]').textContent()).includes('null'));
  await shoot(page, 'mission-resumed');
  assertNoErrors(page);
  await page.close();
  await waitFor('the resumed run completed', async () => (await missionStatus(id)) === 'completed',
    120000, 250);
});
