// How long the mission view takes to draw a long mission: a real furrowd holding a mission with
// 200,000 telemetry samples (written straight into its SQLite file, as a long run would leave
// them), opened in headless Debian Chromium; the figure is the time, measured in the page, from
// the route change to the page's performance mark 'furrow:mission-drawn' (map and charts
// drawn), over several runs.
//
//   node tests/bench/dashboard_load.mjs BUILD_DIR [RUNS]
//
// Needs `npm ci --prefix tests/web` (playwright-core), /usr/bin/chromium and sqlite3.
import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const { chromium } = createRequire(path.join(root, 'tests/web/package.json'))('playwright-core');
const build = path.resolve(process.argv[2] || path.join(root, 'build'));
const runs = Number(process.argv[3] || 5);
const SAMPLES = 200000;

const dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'furrow-dashload-'));
const daemon = spawn(path.join(build, 'server/furrowd'),
                     ['--listen', '127.0.0.1:0', '--data-dir', dataDir, '--log-level', 'warn',
                      '--domain', String(200 + (process.pid % 30))],
                     { stdio: ['ignore', 'ignore', 'pipe'] });
const port = await new Promise((resolve, reject) => {
  let text = '';
  daemon.stderr.on('data', (chunk) => {
    text += chunk;
    const found = /"event":"listening".*?"address":"127\.0\.0\.1:(\d+)"/.exec(text);
    if (found) resolve(Number(found[1]));
  });
  daemon.on('exit', () => reject(new Error('furrowd exited: ' + text)));
});
const token = fs.readFileSync(path.join(dataDir, 'admin.token'), 'utf8').trim();
const base = `http://127.0.0.1:${port}`;
const call = async (method, target, body) => {
  const response = await fetch(base + target, {
    method,
    headers: { Authorization: `Bearer ${token}`, 'Content-Type': 'application/json' },
    body: body && JSON.stringify(body),
  });
  if (!response.ok) throw new Error(`${method} ${target}: ${response.status}`);
  return response.json();
};

try {
  const fieldJson = JSON.parse(fs.readFileSync(path.join(root, 'deploy/examples/paper-field.json')));
  const field = await call('POST', '/v1/fields', fieldJson);
  const mission = await call('POST', '/v1/missions', { field_id: field.id, order: 'paper' });
  // 200,000 samples at 10 Hz that follow the planned path (cycled) with a small lateral wobble.
  const csv = [];
  for (let seq = 0; seq < SAMPLES; ++seq) {
    const [x, y] = mission.path[Math.floor((seq / SAMPLES) * mission.path.length)];
    const wobble = 0.02 * Math.sin(seq / 50);
    csv.push([mission.id, seq, seq / 10, x, y + wobble, 0, 0.6, wobble, 0, 0].join(','));
  }
  const csvPath = path.join(dataDir, 'telemetry.csv');
  fs.writeFileSync(csvPath, csv.join('\n') + '\n');
  execFileSync('sqlite3', [path.join(dataDir, 'furrow.db'), '.mode csv',
                           `.import ${csvPath} telemetry`]);

  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
           '--disable-quic', '--no-first-run', '--disable-component-update', '--disable-sync'],
  });
  const times = [];
  for (let run = 0; run < runs; ++run) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    await page.goto(`${base}/login?token=${encodeURIComponent(token)}`);
    await page.goto(`${base}/#/fleet`);
    await page.waitForSelector('[data-testid=robot-row], main');
    // Timed inside the page: from the route change to the mark, without the driver's overhead.
    const t0 = await page.evaluate((id) => {
      const now = performance.now();
      location.hash = `#/missions/${id}`;
      return now;
    }, mission.id);
    const handle = await page.waitForFunction(
        () => performance.getEntriesByName('furrow:mission-drawn')[0]?.startTime, null,
        { timeout: 30000 });
    times.push(Math.round((await handle.jsonValue()) - t0));
    const plotted = await page.getAttribute('[data-testid=lateral-chart]', 'data-samples');
    if (run === 0) console.log(`mission ${mission.id}: ${SAMPLES} samples stored, ${plotted} plotted`);
    await context.close();
  }
  await browser.close();
  times.sort((a, b) => a - b);
  console.log(`mission view drawn in ms over ${runs} runs: min ${times[0]}, ` +
              `median ${times[Math.floor(times.length / 2)]}, max ${times[times.length - 1]} ` +
              `(load average ${os.loadavg()[0].toFixed(2)}, ${os.cpus().length} cores)`);
} finally {
  daemon.kill('SIGTERM');
  fs.rmSync(dataDir, { recursive: true, force: true });
}
