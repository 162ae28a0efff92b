// Furrow dashboard: one page with hash routes (#/fleet, #/fields, #/fields/ID, #/missions,
// #/missions/ID, #/compare?a=ID&b=ID) over furrowd's v1 API. Plain ES module, no build step.
// Auth is the HttpOnly cookie furrowd sets at /login: every request goes same-origin with
// credentials, and a 401 sends the browser to /login. Charts use the vendored uPlot (global
// `uPlot`); maps are SVG in metres with y up (the SVG y axis is negated). Areas, durations and
// distances are written by the formatters of format.js.

import {formatArea, formatDistance, formatDuration} from './format.js';

const TERMINAL = new Set(['completed', 'aborted', 'cancelled']);
const SEGMENT_TYPES = ['swath', 'headland', 'transit', 'turn'];
// |lateral error| colour bins of the tracked path, upper bounds in metres.
const ERROR_BINS = [
  {max_m: 0.02, label: '< 2 cm'},
  {max_m: 0.05, label: '2–5 cm'},
  {max_m: 0.1, label: '5–10 cm'},
  {max_m: 0.25, label: '10–25 cm'},
  {max_m: Infinity, label: '≥ 25 cm'},
];
const MAX_CHART_POINTS = 5000;  // points fetched per mission for the charts and the map
const MAX_LIVE_POINTS = 2 * MAX_CHART_POINTS;  // live appends beyond this are thinned by half
const FLEET_REFRESH_MS = 2000;
const TELEMETRY_PAGE = 100000;  // the API's largest telemetry page
const SVG_NS = 'http://www.w3.org/2000/svg';
const RAD_TO_DEG = 180 / Math.PI;

// ---------------------------------------------------------------------------------------------
// API access

class ApiError extends Error {
  constructor(status, detail, path) {
    super(`${path}: ${status} ${detail}`);
    this.status = status;
    this.detail = detail;
  }
}

// Thrown after a 401 started the redirect to /login; views ignore it.
class AuthRedirect extends Error {}

function isQuiet(error) { return error instanceof AuthRedirect || error?.name === 'AbortError'; }

function toLogin() {
  location.assign('/login');
  throw new AuthRedirect('redirecting to /login');
}

// GET `path`; returns parsed JSON, or the text when `text` is set.
async function api(path, {accept = 'application/json', text = false, signal} = {}) {
  const response = await fetch(path, {
    credentials: 'same-origin',
    headers: {Accept: accept},
    signal,
  });
  if (response.status === 401) toLogin();
  if (!response.ok) {
    let detail = response.statusText;
    try {
      const problem = await response.json();
      detail = problem.detail || problem.title || detail;
    } catch {
      // Not a problem document: keep the status text.
    }
    throw new ApiError(response.status, detail, path);
  }
  return text ? response.text() : response.json();
}

// Every item of a paged list (`key` is "fields" or "missions").
async function apiList(path, key, signal) {
  const items = [];
  const sep = path.includes('?') ? '&' : '?';
  let token = null;
  do {
    const page = await api(
        `${path}${sep}page_size=500${token ? `&page_token=${encodeURIComponent(token)}` : ''}`,
        {signal});
    items.push(...page[key]);
    token = page.next_page_token;
  } while (token);
  return items;
}

// At most MAX_CHART_POINTS samples covering the whole run, in seq order, chosen by furrowd's
// shape-preserving LTTB downsampling (one request; furrowd reads the whole run). `base` is the
// mission's path (its latest run) or a run's (runPath).
async function loadTelemetry(base, signal) {
  const page = await api(
      `${base}/telemetry?downsample=lttb&points=${MAX_CHART_POINTS}`, {signal});
  const from = page.downsampled_from ?? page.samples.length;
  return {samples: page.samples, method: from > page.samples.length ? `LTTB of ${from}` : 'all'};
}

// ---------------------------------------------------------------------------------------------
// DOM helpers

function h(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  setAttrs(node, attrs);
  node.append(...children.flat().filter((c) => c !== null && c !== undefined && c !== false));
  return node;
}

function s(tag, attrs = {}, ...children) {
  const node = document.createElementNS(SVG_NS, tag);
  setAttrs(node, attrs);
  node.append(...children.flat().filter((c) => c !== null && c !== undefined && c !== false));
  return node;
}

function setAttrs(node, attrs) {
  for (const [key, value] of Object.entries(attrs)) {
    if (value === null || value === undefined || value === false) continue;
    if (key === 'class')
      node.setAttribute('class', value);
    else if (key.startsWith('on'))
      node.addEventListener(key.slice(2), value);
    else
      node.setAttribute(key, value === true ? '' : String(value));
  }
}

function num(value, digits) { return Number.isFinite(value) ? value.toFixed(digits) : '—'; }

function withUnit(value, digits, unit) {
  return Number.isFinite(value) ? `${value.toFixed(digits)} ${unit}` : '—';
}

function ago(iso) {
  if (!iso) return 'never';
  const s_ = Math.max(0, (Date.now() - Date.parse(iso)) / 1000);
  if (s_ < 90) return `${Math.round(s_)} s ago`;
  if (s_ < 5400) return `${Math.round(s_ / 60)} min ago`;
  if (s_ < 48 * 3600) return `${Math.round(s_ / 3600)} h ago`;
  return new Date(iso).toLocaleString();
}

function when(iso) {
  return iso ? h('time', {datetime: iso, title: iso}, new Date(iso).toLocaleString()) : '—';
}

function statusBadge(status, attrs = {}) {
  return h('span', {class: `status status-${status}`, ...attrs}, status);
}

function missionLink(id) { return h('a', {href: `#/missions/${id}`}, `mission ${id}`); }

function errorBox(error) {
  const text = error instanceof ApiError ? `${error.status}: ${error.detail}` : String(error);
  return h('p', {class: 'error', role: 'alert'}, `Could not load: ${text}`);
}

function note(text, attrs = {}) { return h('p', {class: 'note', ...attrs}, text); }

// Shows a loading indicator (role=status; the region aria-busy) in `region` until `promise`
// settles, and returns or throws what it does: the caller shows the result or the error.
async function loading(region, text, promise, extraClass = '') {
  const indicator =
      h('p', {class: `loading ${extraClass}`, role: 'status', 'data-testid': 'loading'},
        h('span', {class: 'spinner', 'aria-hidden': 'true'}), text);
  region.setAttribute('aria-busy', 'true');
  region.append(indicator);
  try {
    return await promise;
  } finally {
    indicator.remove();
    // A region that a new view reuses may hold that view's indicator already.
    if (!region.querySelector(':scope > .loading')) region.removeAttribute('aria-busy');
  }
}

// ---------------------------------------------------------------------------------------------
// Router: each view renders into #view and registers its cleanup (timers, streams, charts).

class ViewContext {
  constructor() {
    this.controller = new AbortController();
    this.cleanups = [];
  }
  get signal() { return this.controller.signal; }
  get alive() { return !this.controller.signal.aborted; }
  onCleanup(fn) { this.cleanups.push(fn); }
  destroy() {
    this.controller.abort();
    for (const fn of this.cleanups.reverse()) {
      try {
        fn();
      } catch (error) {
        console.warn('cleanup failed', error);
      }
    }
    this.cleanups = [];
  }
}

let current = null;
let routed = false;  // after the first view, a route change moves the focus to the new view

function parseHash() {
  const raw = location.hash.replace(/^#/, '') || '/fleet';
  const [path, query = ''] = raw.split('?');
  return {parts: path.split('/').filter(Boolean), query: new URLSearchParams(query)};
}

const ROUTES = [
  {match: (p) => p.length === 1 && p[0] === 'fleet', nav: 'fleet', view: fleetView},
  {match: (p) => p.length === 1 && p[0] === 'fields', nav: 'fields', view: fieldsView},
  {match: (p) => p.length === 2 && p[0] === 'fields', nav: 'fields', view: fieldView},
  {match: (p) => p.length === 1 && p[0] === 'missions', nav: 'missions', view: missionsView},
  {match: (p) => p.length === 2 && p[0] === 'missions', nav: 'missions', view: missionView},
  {match: (p) => p.length === 1 && p[0] === 'compare', nav: 'missions', view: compareView},
];

function route() {
  if (current) current.destroy();
  current = new ViewContext();
  const {parts, query} = parseHash();
  const found = ROUTES.find((r) => r.match(parts));
  for (const link of document.querySelectorAll('nav [data-nav]')) {
    if (found && link.dataset.nav === found.nav)
      link.setAttribute('aria-current', 'page');
    else
      link.removeAttribute('aria-current');
  }
  const root = document.getElementById('view');
  root.replaceChildren();
  // Keyboard and screen-reader users continue in the new view, not where the old one was.
  if (routed) root.focus({preventScroll: true});
  routed = true;
  window.scrollTo(0, 0);
  if (!found) {
    document.title = 'Not found · Furrow';
    root.append(
        h('h1', {}, 'Not found'), note('No such page. '),
        h('a', {href: '#/fleet'}, 'Go to the fleet'));
    return;
  }
  const ctx = current;
  const shown = found.view(root, ctx, parts, query);
  loading(root, 'Loading…', shown, 'view-loading').catch((error) => {
    if (isQuiet(error) || !ctx.alive) return;
    root.append(errorBox(error));
  });
}

function positiveId(text) { return /^[1-9][0-9]*$/.test(text || '') ? Number(text) : null; }

// ---------------------------------------------------------------------------------------------
// Fleet

async function fleetView(root, ctx) {
  document.title = 'Fleet · Furrow';
  const tbody = h('tbody');
  const status = h('p', {class: 'muted small', 'aria-live': 'polite'});
  root.append(
      h('h1', {}, 'Fleet'),
      h('div', {class: 'table-wrap'},
        h('table', {class: 'data', 'data-testid': 'fleet-table'},
          h('caption', {class: 'visually-hidden'}, 'Robots seen by furrowd'),
          h('thead', {},
            h('tr', {}, h('th', {scope: 'col'}, 'Robot'), h('th', {scope: 'col'}, 'Status'),
              h('th', {scope: 'col'}, 'Mission'), h('th', {scope: 'col'}, 'Progress'),
              h('th', {scope: 'col'}, 'Last pose (x, y, heading)'),
              h('th', {scope: 'col'}, 'Speed'), h('th', {scope: 'col'}, 'Last seen'))),
          tbody)),
      status);
  const rows = new Map();  // robot id -> {row, cells, missionId}

  const setText = (cell, text) => {
    if (cell.textContent !== text) cell.textContent = text;
  };
  const update = (robot) => {
    let entry = rows.get(robot.id);
    if (!entry) {
      const cells = {
        id: h('th', {scope: 'row'}, robot.id),
        status: h('td', {}, h('span', {'data-testid': 'robot-status'})),
        mission: h('td', {'data-testid': 'robot-mission'}),
        progress: h('td', {'data-testid': 'robot-progress'}),
        pose: h('td', {'data-testid': 'robot-pose'}),
        speed: h('td', {}),
        seen: h('td', {'data-testid': 'robot-last-seen'}),
      };
      const row =
          h('tr', {'data-testid': 'robot-row', 'data-robot-id': robot.id}, Object.values(cells));
      entry = {row, cells, missionId: undefined};
      rows.set(robot.id, entry);
      const sorted = [...rows.keys()].sort();
      tbody.insertBefore(row, rows.get(sorted[sorted.indexOf(robot.id) + 1])?.row || null);
    }
    const {cells} = entry;
    const badge = cells.status.firstChild;
    setText(badge, robot.status);
    badge.className = `status status-${robot.status}`;
    if (entry.missionId !== robot.mission_id) {
      entry.missionId = robot.mission_id;
      cells.mission.replaceChildren(robot.mission_id ? missionLink(robot.mission_id) : '—');
    }
    if (robot.mission_id) {
      const pct = Math.max(0, Math.min(1, robot.progress || 0)) * 100;
      let bar = cells.progress.querySelector('progress');
      if (!bar) {
        bar = h('progress', {max: 100, 'aria-label': `progress of ${robot.id}`});
        cells.progress.replaceChildren(bar, h('span'));
      }
      bar.value = pct;
      setText(cells.progress.lastChild, ` ${pct.toFixed(1)} %`);
    } else if (cells.progress.textContent !== '—') {
      cells.progress.replaceChildren('—');
    }
    const p = robot.pose || {};
    setText(
        cells.pose,
        `${withUnit(p.x_m, 2, 'm')}, ${withUnit(p.y_m, 2, 'm')}, ` +
            `${withUnit((p.heading_rad ?? NaN) * RAD_TO_DEG, 1, '°')}`);
    setText(cells.speed, withUnit(robot.speed_mps, 2, 'm/s'));
    setText(
        cells.seen,
        robot.status === 'offline' ? `offline, last seen ${ago(robot.last_seen)}` :
                                     ago(robot.last_seen));
    cells.seen.title = robot.last_seen || '';
  };

  let timer = null;
  const refresh = async () => {
    try {
      const {robots} = await api('/v1/robots', {signal: ctx.signal});
      if (!ctx.alive) return;
      robots.forEach(update);
      // A robot the server stops listing stays on screen as offline with its last-seen time.
      const listed = new Set(robots.map((r) => r.id));
      for (const [id, entry] of rows) {
        if (!listed.has(id)) {
          const badge = entry.cells.status.firstChild;
          badge.textContent = 'offline';
          badge.className = 'status status-offline';
        }
      }
      status.textContent = rows.size === 0 ?
          'No robot has connected yet. Start furrow-agent on a robot to see it here.' :
          `${rows.size} robot${rows.size === 1 ? '' : 's'}; refreshed every 2 s, ` +
              `last at ${new Date().toLocaleTimeString()}.`;
      status.classList.remove('error');
    } catch (error) {
      if (isQuiet(error)) return;
      status.textContent = error instanceof ApiError && error.status === 503 ?
          'This furrowd runs without a fleet link: no robots to show.' :
          `Could not refresh: ${error.message}`;
      status.classList.add('error');
    }
    if (ctx.alive) timer = setTimeout(refresh, FLEET_REFRESH_MS);
  };
  ctx.onCleanup(() => clearTimeout(timer));
  await refresh();
}

// ---------------------------------------------------------------------------------------------
// Fields

async function fieldsView(root, ctx) {
  document.title = 'Fields · Furrow';
  root.append(h('h1', {}, 'Fields'));
  const fields = await apiList('/v1/fields', 'fields', ctx.signal);
  if (!ctx.alive) return;
  if (fields.length === 0) {
    root.append(note('No field yet. POST a field to /v1/fields (see the README).'));
    return;
  }
  root.append(
      h('div', {class: 'table-wrap'},
        h('table', {class: 'data'},
          h('thead', {},
            h('tr', {}, h('th', {scope: 'col'}, 'Id'), h('th', {scope: 'col'}, 'Name'),
              h('th', {scope: 'col', class: 'num'}, 'Free area'), h('th', {scope: 'col'}, 'Source'),
              h('th', {scope: 'col'}, 'Created'))),
          h('tbody', {},
            fields.map(
                (f) =>
                    h('tr', {'data-testid': 'field-row', 'data-field-id': f.id},
                      h('td', {}, String(f.id)),
                      h('td', {}, h('a', {href: `#/fields/${f.id}`}, f.name || `field ${f.id}`)),
                      h('td', {class: 'num', 'data-testid': 'field-area'}, formatArea(f.area_m2)),
                      h('td', {}, f.source),
                      h('td', {}, when(f.created_at))))))));
}

async function fieldView(root, ctx, parts) {
  const id = positiveId(parts[1]);
  if (!id) throw new Error('the field id must be a positive integer');
  document.title = `Field ${id} · Furrow`;
  const [field, missions] = await Promise.all([
    api(`/v1/fields/${id}`, {signal: ctx.signal}),
    apiList(`/v1/missions?field_id=${id}`, 'missions', ctx.signal),
  ]);
  const mission = missions.length ?
      await api(`/v1/missions/${missions[0].id}?path=none`, {signal: ctx.signal}) :
      null;
  if (!ctx.alive) return;
  document.title = `${field.name} · Furrow`;

  const map = mapSvg('field-map', `Map of field ${field.name}`);
  const bounds = ringBounds(field.field.boundary);
  const layer = s('g');
  map.svg.append(layer);
  drawField(layer, field.field);
  if (mission) drawCells(layer, mission.cells, bounds);
  map.fit(bounds);

  const side =
      h('section', {class: 'panel'}, h('h2', {}, 'Field'),
        h('dl', {class: 'facts'}, h('dt', {}, 'Free area'),
          h('dd', {}, formatArea(field.area_m2)), h('dt', {}, 'Size (bounding box)'),
          h('dd', {},
            `${formatDistance(bounds.maxX - bounds.minX)} × ` +
                `${formatDistance(bounds.maxY - bounds.minY)}`),
          h('dt', {}, 'Obstacles'), h('dd', {}, String((field.field.obstacles || []).length)),
          h('dt', {}, 'Source'), h('dd', {}, field.source),
          field.projection ? [h('dt', {}, 'Projection'), h('dd', {}, field.projection)] : null,
          h('dt', {}, 'Created'), h('dd', {}, when(field.created_at))),
        h('h2', {}, 'Cells and coverage order'),
        mission ?
            [
              h('p', {class: 'order', 'data-testid': 'cell-order'}, mission.order.join(' → ')),
              h('p', {class: 'muted small'},
                `${mission.cells.length} cells, from mission ${mission.id} (the field's first).`)
            ] :
            note(
                'No mission on this field yet: the cells and their coverage order appear once a ' +
                    'mission is planned (POST /v1/missions).',
                {'data-testid': 'no-mission-note'}));

  root.append(
      h('h1', {}, `Field ${field.id}: ${field.name}`),
      h('div', {class: 'grid-2'},
        h('section', {class: 'panel map-panel'}, h('h2', {}, 'Map'), map.toolbar, map.svg,
          map.readout,
          mapLegend(
              [
                {cls: 'legend-boundary', label: 'boundary'},
                {cls: 'legend-obstacle', label: 'obstacle'},
                mission ? {cls: 'legend-cell', label: 'cell (number at its centroid)'} : null
              ],
              'x, y in metres (local frame)')),
        side),
      h('section', {class: 'panel'}, h('h2', {}, 'Missions on this field'),
        missions.length ? missionTable(missions) : note('None yet.')));
}

// ---------------------------------------------------------------------------------------------
// Missions list

// "name (mission 7)", or "mission 7" for a mission without a name.
function missionTitle(mission) {
  return mission.name ? `${mission.name} (mission ${mission.id})` : `mission ${mission.id}`;
}

// The list items of GET /v1/missions: each with its name, field name, parameters and stats.
function missionTable(missions) {
  const col = (text, cls = '') => h('th', {scope: 'col', class: cls || null}, text);
  const cell = (testid, text, cls = '') =>
      h('td', {'data-testid': testid, class: cls || null}, text);
  return h(
      'div', {class: 'table-wrap'},
      h('table', {class: 'data'},
        h('thead', {},
          h('tr', {}, col('Mission'), col('Field'), col('Status'), col('Robot'),
            col('Length', 'num'), col('Estimated time', 'num'), col('Tool width', 'num'),
            col('Created'))),
        h('tbody', {},
          missions.map(
              (m) =>
                  h('tr', {'data-testid': 'mission-row', 'data-mission-id': m.id},
                    h('td', {'data-testid': 'mission-name'},
                      h('a', {href: `#/missions/${m.id}`}, m.name || `mission ${m.id}`),
                      m.name ? h('span', {class: 'muted small'}, ` mission ${m.id}`) : null),
                    h('td', {},
                      h('a', {href: `#/fields/${m.field_id}`},
                        m.field_name || `field ${m.field_id}`)),
                    h('td', {}, statusBadge(m.status)), h('td', {}, m.robot_id || '—'),
                    cell('mission-length', formatDistance(m.stats?.path_length_m), 'num'),
                    cell('mission-duration', formatDuration(m.stats?.planned_duration_s), 'num'),
                    cell('mission-tool-width', withUnit(m.params?.swath_width_m, 2, 'm'), 'num'),
                    h('td', {}, when(m.created_at)))))));
}

async function missionsView(root, ctx) {
  document.title = 'Missions · Furrow';
  root.append(h('h1', {}, 'Missions'));
  const missions = await apiList('/v1/missions', 'missions', ctx.signal);
  if (!ctx.alive) return;
  root.append(
      missions.length ? missionTable(missions.slice().reverse()) :
                        note('No mission yet. Plan one with POST /v1/missions.'));
}

// ---------------------------------------------------------------------------------------------
// SVG maps: metres, y up. Everything is drawn at (x, -y); the viewBox is the zoom and pan.

const fx = (x) => +x.toFixed(4);
const fy = (y) => +(-y).toFixed(4);

function ringBounds(ring, bounds = {
  minX: Infinity,
  minY: Infinity,
  maxX: -Infinity,
  maxY: -Infinity
}) {
  for (const [x, y] of ring) {
    bounds.minX = Math.min(bounds.minX, x);
    bounds.maxX = Math.max(bounds.maxX, x);
    bounds.minY = Math.min(bounds.minY, y);
    bounds.maxY = Math.max(bounds.maxY, y);
  }
  return bounds;
}

function ringD(ring) {
  return ring.map(([x, y], i) => `${i ? 'L' : 'M'}${fx(x)} ${fy(y)}`).join('') + 'Z';
}

function extentOf(bounds) {
  return Math.max(bounds.maxX - bounds.minX, bounds.maxY - bounds.minY, 1);
}

// An <svg> with wheel zoom, drag pan, keyboard (+ - arrows 0) and toolbar buttons.
function mapSvg(testid, label) {
  const svg = s('svg', {
    class: 'map',
    'data-testid': testid,
    role: 'img',
    tabindex: 0,
    'aria-label': `${label}. Zoom with + and −, pan with the arrow keys, ` +
        '0 resets.',
    preserveAspectRatio: 'xMidYMid meet'
  });
  let home = {x: 0, y: -1, w: 1, h: 1};
  let box = {...home};
  const apply = () => svg.setAttribute('viewBox', `${box.x} ${box.y} ${box.w} ${box.h}`);
  const zoom = (factor, cx = box.x + box.w / 2, cy = box.y + box.h / 2) => {
    const w = Math.min(Math.max(box.w * factor, home.w / 500), home.w * 20);
    const f = w / box.w;
    box = {x: cx - (cx - box.x) * f, y: cy - (cy - box.y) * f, w, h: box.h * f};
    apply();
  };
  const pan = (dx, dy) => {
    box.x += dx;
    box.y += dy;
    apply();
  };
  const toSvg = (clientX, clientY) => {
    const ctm = svg.getScreenCTM();
    if (!ctm) return null;
    const p = new DOMPoint(clientX, clientY).matrixTransform(ctm.inverse());
    return {x: p.x, y: p.y};
  };
  svg.addEventListener('wheel', (e) => {
    e.preventDefault();
    const p = toSvg(e.clientX, e.clientY);
    const delta = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY;
    zoom(Math.exp(Math.max(-300, Math.min(300, delta)) * 0.0015), p?.x, p?.y);
  }, {passive: false});
  let drag = null;
  svg.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    const ctm = svg.getScreenCTM();
    if (!ctm) return;
    drag = {x: e.clientX, y: e.clientY, scale: ctm.a, id: e.pointerId};
    svg.setPointerCapture(e.pointerId);
    svg.classList.add('dragging');
  });
  const readout =
      h('p', {class: 'muted small readout', 'aria-hidden': 'true'}, 'pointer: x — m, y — m');
  svg.addEventListener('pointermove', (e) => {
    const p = toSvg(e.clientX, e.clientY);
    if (p) readout.textContent = `pointer: x ${p.x.toFixed(2)} m, y ${(-p.y).toFixed(2)} m`;
    if (!drag || e.pointerId !== drag.id) return;
    pan(-(e.clientX - drag.x) / drag.scale, -(e.clientY - drag.y) / drag.scale);
    drag.x = e.clientX;
    drag.y = e.clientY;
  });
  const endDrag = (e) => {
    if (!drag || e.pointerId !== drag.id) return;
    drag = null;
    svg.classList.remove('dragging');
  };
  svg.addEventListener('pointerup', endDrag);
  svg.addEventListener('pointercancel', endDrag);
  const reset = () => {
    box = {...home};
    apply();
  };
  svg.addEventListener('keydown', (e) => {
    const step = 0.1;
    const actions = {
      '+': () => zoom(1 / 1.25),
      '=': () => zoom(1 / 1.25),
      '-': () => zoom(1.25),
      '_': () => zoom(1.25),
      '0': reset,
      ArrowLeft: () => pan(-box.w * step, 0),
      ArrowRight: () => pan(box.w * step, 0),
      ArrowUp: () => pan(0, -box.h * step),
      ArrowDown: () => pan(0, box.h * step),
    };
    const action = actions[e.key];
    if (action && !e.ctrlKey && !e.metaKey && !e.altKey) {
      e.preventDefault();
      action();
    }
  });
  const button = (text, title, onclick) =>
      h('button', {type: 'button', class: 'tool', title, 'aria-label': title, onclick}, text);
  const toolbar =
      h('div', {class: 'map-tools', role: 'group', 'aria-label': 'Map view'},
        button('+', 'Zoom in', () => zoom(1 / 1.25)), button('−', 'Zoom out', () => zoom(1.25)),
        button('⟲', 'Reset view', reset));
  return {
    svg,
    toolbar,
    readout,
    fit(bounds) {
      const pad = extentOf(bounds) * 0.04;
      home = {
        x: bounds.minX - pad,
        y: -(bounds.maxY + pad),
        w: bounds.maxX - bounds.minX + 2 * pad,
        h: bounds.maxY - bounds.minY + 2 * pad
      };
      reset();
    },
  };
}

function drawField(layer, field) {
  layer.append(
      s('path', {class: 'boundary', d: ringD(field.boundary), 'data-testid': 'field-boundary'}),
      ...(field.obstacles || [
      ]).map((ring) => s('path', {class: 'obstacle', d: ringD(ring), 'data-testid': 'obstacle'})));
}

// Area centroid of a polygon with holes (shoelace); the vertex mean for a degenerate one.
function centroid(polygon) {
  let a = 0;
  let cx = 0;
  let cy = 0;
  const rings = [polygon.outer, ...(polygon.holes || [])];
  rings.forEach((ring, k) => {
    let ra = 0;
    let rx = 0;
    let ry = 0;
    for (let i = 0; i < ring.length; i++) {
      const [x0, y0] = ring[i];
      const [x1, y1] = ring[(i + 1) % ring.length];
      const c = x0 * y1 - x1 * y0;
      ra += c;
      rx += (x0 + x1) * c;
      ry += (y0 + y1) * c;
    }
    // The outer ring adds, holes subtract, whatever their orientation.
    const sign = (k === 0 ? 1 : -1) * (ra < 0 ? -1 : 1);
    a += sign * ra;
    cx += sign * rx;
    cy += sign * ry;
  });
  if (Math.abs(a) < 1e-9) {
    const n = polygon.outer.length;
    return [
      polygon.outer.reduce((t, p) => t + p[0], 0) / n,
      polygon.outer.reduce((t, p) => t + p[1], 0) / n
    ];
  }
  return [cx / (3 * a), cy / (3 * a)];
}

function drawCells(layer, cells, bounds) {
  const fontSize = Math.max(0.3, extentOf(bounds) / 25);
  for (const cell of cells || []) {
    const d = [cell.polygon.outer, ...(cell.polygon.holes || [])].map(ringD).join('');
    const [x, y] = centroid(cell.polygon);
    layer.append(
        s('g', {'data-testid': 'cell', 'data-cell': cell.number, class: 'cell'},
          s('title', {}, `cell ${cell.number}: ${num(cell.area_m2, 1)} m²`),
          s('path', {d, 'fill-rule': 'evenodd'}),
          s('text', {
            x: fx(x),
            y: fy(y),
            'font-size': fontSize.toFixed(3),
            'text-anchor': 'middle',
            'dominant-baseline': 'central'
          },
            String(cell.number))));
  }
}

// SVG path data of one planned segment; arcs in quarter-turn pieces (SVG arcs of a half turn
// or more are ambiguous).
function segmentD(seg) {
  let d = `M${fx(seg.start[0])} ${fy(seg.start[1])}`;
  if (seg.kind !== 'arc') return `${d}L${fx(seg.end[0])} ${fy(seg.end[1])}`;
  const [cx, cy] = seg.center;
  const r = Math.hypot(seg.start[0] - cx, seg.start[1] - cy) || seg.radius_m;
  const a0 = Math.atan2(seg.start[1] - cy, seg.start[0] - cx);
  const pieces = Math.max(1, Math.ceil(Math.abs(seg.sweep_rad) / (Math.PI / 2) - 1e-9));
  // Counter-clockwise in the world is counter-clockwise on screen too, which is SVG's sweep 0.
  const sweepFlag = seg.sweep_rad > 0 ? 0 : 1;
  for (let i = 1; i <= pieces; i++) {
    const a = a0 + (seg.sweep_rad * i) / pieces;
    const [x, y] = i === pieces ? seg.end : [cx + r * Math.cos(a), cy + r * Math.sin(a)];
    d += `A${fx(r)} ${fx(r)} 0 0 ${sweepFlag} ${fx(x)} ${fy(y)}`;
  }
  return d;
}

// One <path data-testid=planned-path data-type=T> per segment type; the pieces driven backwards
// on top, dashed (drawReverse).
function drawPlanned(layer, segments, extraClass = '') {
  const byType = new Map();
  for (const seg of segments) {
    if (seg.reverse) continue;
    if (!byType.has(seg.type)) byType.set(seg.type, []);
    byType.get(seg.type).push(segmentD(seg));
  }
  for (const type of [...SEGMENT_TYPES, ...byType.keys()]) {
    const ds = byType.get(type);
    if (!ds) continue;
    byType.delete(type);
    layer.append(s('path', {
      class: `planned seg-${type} ${extraClass}`,
      d: ds.join(''),
      'data-testid': 'planned-path',
      'data-type': type,
      'data-segments': ds.length
    }));
  }
  drawReverse(layer, segments, extraClass);
}

// The segments driven backwards (reverse: true), dashed in one <path data-testid=planned-reverse>.
function drawReverse(layer, segments, extraClass = '') {
  const ds = segments.filter((seg) => seg.reverse).map(segmentD);
  if (ds.length === 0) return;
  layer.append(s('path', {
    class: `planned seg-reverse ${extraClass}`,
    d: ds.join(''),
    'data-testid': 'planned-reverse',
    'data-segments': ds.length
  }));
}

function binOf(error_m) {
  const e = Math.abs(error_m);
  for (let i = 0; i < ERROR_BINS.length; i++)
    if (e < ERROR_BINS[i].max_m) return i;
  return ERROR_BINS.length - 1;
}

// The tracked trajectory as one <g data-testid=tracked-path> holding one path per error bin;
// each piece between consecutive points takes the bin of its end point.
class TrackedPath {
  constructor(layer) {
    this.group = s('g', {'data-testid': 'tracked-path', class: 'tracked', 'data-points': 0});
    this.paths = ERROR_BINS.map((_, i) => s('path', {class: `tracked-bin bin-${i}`}));
    this.group.append(...this.paths);
    layer.append(this.group);
  }
  draw(samples) {
    const parts = ERROR_BINS.map(() => []);
    let last = -1;
    for (let i = 1; i < samples.length; i++) {
      const b = binOf(samples[i].lateral_error_m);
      const p = `${fx(samples[i].x_m)} ${fy(samples[i].y_m)}`;
      if (b !== last) {
        parts[b].push(`M${fx(samples[i - 1].x_m)} ${fy(samples[i - 1].y_m)}L${p}`);
        last = b;
      } else {
        parts[b].push(p);
      }
    }
    this.paths.forEach((path, i) => path.setAttribute('d', parts[i].join(' ')));
    this.group.setAttribute('data-points', samples.length);
  }
}

// A single-colour trajectory (the compare view).
function drawTrack(layer, samples, testid, cls) {
  const d = samples.map((p, i) => `${i ? 'L' : 'M'}${fx(p.x_m)} ${fy(p.y_m)}`).join('');
  layer.append(
      s('path', {d, class: `track ${cls}`, 'data-testid': testid, 'data-points': samples.length}));
}

class RobotMarker {
  constructor(layer, size_m) {
    const l = size_m;
    this.node =
        s('g', {'data-testid': 'robot-marker', class: 'robot-marker', visibility: 'hidden'},
          s('title', {}, 'robot position'), s('circle', {r: (l * 0.9).toFixed(3), class: 'halo'}),
          s('polygon', {points: `${l},0 ${- l / 2},${l / 2} ${- l / 4},0 ${- l / 2},${- l / 2}`}));
    layer.append(this.node);
  }
  place(sample) {
    if (!sample) return;
    const deg = -(sample.heading_rad || 0) * RAD_TO_DEG;
    this.node.setAttribute(
        'transform', `translate(${fx(sample.x_m)} ${fy(sample.y_m)}) rotate(${deg.toFixed(2)})`);
    this.node.setAttribute('visibility', 'visible');
    this.node.setAttribute('data-x', sample.x_m);
    this.node.setAttribute('data-y', sample.y_m);
  }
}

// The tracked body's closest approach to the boundary or an obstacle (the report's clearance):
// a ring on the map, red for an incursion, the distance and the time in its tooltip.
class ClosestApproachMarker {
  constructor(layer, size_m) {
    this.title = s('title', {});
    this.node = s('g', {'data-testid': 'closest-approach', class: 'closest-approach',
                        visibility: 'hidden'},
                  this.title, s('circle', {r: size_m.toFixed(3)}));
    layer.append(this.node);
  }
  show(clearance) {
    if (!clearance) return;
    const [x, y] = clearance.at;
    const cm = clearance.min_clearance_m * 100, t = num(clearance.t_s, 1);
    this.title.textContent = clearance.incursion ?
        `the robot's body went ${num(-cm, 1)} cm over the boundary or into an obstacle at ` +
            `t ${t} s (${num(clearance.area_outside_m2, 3)} m² outside the free area)` :
        `closest approach of the robot's body to the boundary or an obstacle: ` +
            `${num(cm, 1)} cm at t ${t} s`;
    this.node.setAttribute('transform', `translate(${fx(x)} ${fy(y)})`);
    this.node.classList.toggle('incursion', clearance.incursion);
    this.node.setAttribute('data-clearance-m', clearance.min_clearance_m);
    this.node.setAttribute('visibility', 'visible');
  }
}

function mapLegend(items, caption) {
  return h(
      'div', {class: 'legend'},
      h('ul', {},
        items.filter(Boolean).map(
            (item) =>
                h('li', {}, h('span', {class: `swatch ${item.cls}`, 'aria-hidden': 'true'}),
                  item.label))),
      caption ? h('p', {class: 'muted small'}, caption) : null);
}

function plannedLegend() {
  return SEGMENT_TYPES.map((t) => ({cls: `seg-${t}`, label: `planned ${t}`}));
}

// ---------------------------------------------------------------------------------------------
// The as-seeded layer (GET /v1/missions/{id}[/runs/{run}]/as-seeded): the ground seeded, missed and seeded
// twice, drawn over the mission map in the field's local metres.

const AS_SEEDED_LAYERS = [
  {layer: 'seeded', label: 'seeded'},
  {layer: 'missed', label: 'missed (skips)'},
  {layer: 'seeded_twice', label: 'seeded twice'},
];

function asSeededArea(area) {
  return `${num(area.ha, 2)} ha, ${num(area.percent_of_field, 1)} % of the field`;
}

function multiPolygonD(coordinates) {
  return coordinates.map((polygon) => polygon.map(ringD).join('')).join('');
}

function drawAsSeeded(layer, collection) {
  layer.replaceChildren(...collection.features.map((f) => s('path', {
    class: `as-seeded-area as-seeded-${f.properties.layer}`,
    'data-testid': 'as-seeded-area',
    'data-layer': f.properties.layer,
    'fill-rule': 'evenodd',
    d: multiPolygonD(f.geometry.coordinates)
  })));
}

function asSeededFigures(summary) {
  const skip = summary.largest_skip;
  return h(
      'ul', {class: 'as-seeded-figures', 'data-testid': 'as-seeded-figures'},
      AS_SEEDED_LAYERS.map(
          ({layer, label}) =>
              h('li', {'data-layer': layer, 'data-ha': summary[layer].ha,
                       'data-percent': summary[layer].percent_of_field},
                h('span', {class: `swatch as-seeded-${layer}`, 'aria-hidden': 'true'}),
                `${label}: ${asSeededArea(summary[layer])}`)),
      skip ? h('li', {'data-testid': 'as-seeded-skip', 'data-width-m': skip.width_m},
               `widest skip ${num(skip.width_m * 100, 0)} cm at x ${num(skip.x_m, 1)} m, ` +
                   `y ${num(skip.y_m, 1)} m`) :
             h('li', {'data-testid': 'as-seeded-skip'}, 'no skips'));
}

// The "As seeded" toggle over `layer` (a group of the map): the map is fetched each time the
// layer is shown, so that it follows a running mission.
function asSeededToggle(ctx, runBase, layer) {
  const figures = h('div', {class: 'small', 'aria-live': 'polite'});
  layer.setAttribute('visibility', 'hidden');
  const show = async (input) => {
    layer.setAttribute('visibility', input.checked ? 'visible' : 'hidden');
    if (!input.checked) return;
    figures.replaceChildren(h('p', {class: 'muted'}, 'Computing the as-seeded map…'));
    try {
      const collection = await api(`${runBase}/as-seeded?frame=local`,
                                   {accept: 'application/geo+json', signal: ctx.signal});
      if (!ctx.alive || !input.checked) return;
      drawAsSeeded(layer, collection);
      figures.replaceChildren(asSeededFigures(collection.as_seeded));
    } catch (error) {
      if (isQuiet(error) || !ctx.alive) return;
      figures.replaceChildren(errorBox(error));
    }
  };
  const input = h('input', {type: 'checkbox', 'data-testid': 'as-seeded-toggle',
                            onchange: (e) => show(e.target)});
  return h('div', {class: 'as-seeded-control'}, h('label', {}, input, ' As seeded'), figures);
}

// ---------------------------------------------------------------------------------------------
// Charts (uPlot)

function chartBox(testid, title) {
  return h(
      'figure', {class: 'chart', 'data-testid': testid, 'data-samples': 0},
      h('figcaption', {}, title), h('div', {class: 'chart-plot'}));
}

// A uPlot in `box`, sized to it and resized with it; destroyed with the view.
function makeChart(ctx, box, {series, yLabel, data, yRange}) {
  if (typeof uPlot !== 'function') throw new Error('the chart library did not load');
  const plotEl = box.querySelector('.chart-plot');
  const width = () => Math.max(280, Math.floor(plotEl.clientWidth || box.clientWidth || 600));
  const chart = new uPlot(
      {
        width: width(),
        height: 240,
        scales: {x: {time: false}, ...(yRange ? {y: {range: yRange}} : {})},
        legend: {live: true},
        cursor: {sync: {key: 'furrow'}},
        series: [
          {label: 'time (s)', value: (u, v) => (v === null ? '—' : `${v.toFixed(1)} s`)}, ...series
        ],
        axes: [
          {label: 'mission time (s)', stroke: '#333', grid: {stroke: '#e4e4e4'}},
          {label: yLabel, stroke: '#333', grid: {stroke: '#e4e4e4'}, size: 60},
        ],
      },
      data, plotEl);
  const observer = new ResizeObserver(() => {
    const w = width();
    if (Math.abs(w - chart.width) > 2) chart.setSize({width: w, height: 240});
  });
  observer.observe(plotEl);
  ctx.onCleanup(() => {
    observer.disconnect();
    chart.destroy();
  });
  return chart;
}

function seriesStyle(label, stroke, unit, extra = {}) {
  return {
    label,
    stroke,
    width: 1.5,
    points: {show: false},
    spanGaps: false,
    value: (u, v) => (v === null || v === undefined ? '—' : `${v.toFixed(2)} ${unit}`),
    ...extra
  };
}

// Column arrays of the deviation charts, straights and turns as separate series.
class DeviationSeries {
  constructor(segments) {
    this.isTurn = segments.map((seg) => seg.type === 'turn');
    this.t = [];
    this.latS = [];
    this.latT = [];
    this.headS = [];
    this.headT = [];
  }
  push(sample) {
    const turn = this.isTurn[sample.segment] === true;
    const lat = sample.lateral_error_m * 100;
    const head = sample.heading_error_rad * RAD_TO_DEG;
    this.t.push(sample.t_s);
    this.latS.push(turn ? null : lat);
    this.latT.push(turn ? lat : null);
    this.headS.push(turn ? null : head);
    this.headT.push(turn ? head : null);
  }
  reset(samples) {
    this.t = [];
    this.latS = [];
    this.latT = [];
    this.headS = [];
    this.headT = [];
    samples.forEach((sample) => this.push(sample));
  }
  get lateral() { return [this.t, this.latS, this.latT]; }
  get heading() { return [this.t, this.headS, this.headT]; }
}

// ---------------------------------------------------------------------------------------------
// Run summary (GET /v1/missions/{id}/report)

// Report metrics flattened to the summary keys (lateral_straights_rms_m, ...).
function summaryValues(report) {
  const m = report.metrics || {};
  const out = {
    planned_length_m: m.planned_length_m,
    tracked_length_m: m.tracked_length_m,
    run_time_s: m.run_time_s,
    sample_count: report.sample_count,
  };
  for (const part of ['', '_straights', '_turns']) {
    for (const stat of ['rms', 'p95', 'max']) {
      out[`lateral${part}_${stat}_m`] = m[`lateral${part}_m`]?.[stat];
      out[`heading${part}_${stat}_rad`] = m[`heading${part}_rad`]?.[stat];
    }
  }
  return out;
}

function displayValue(key, value, compact = false) {
  if (!Number.isFinite(value)) return '—';
  if (compact && key.startsWith('heading_')) return `${(value * RAD_TO_DEG).toFixed(2)}°`;
  if (key === 'sample_count') return `${value} samples`;
  if (key === 'run_time_s') return formatDuration(value);
  if (key.startsWith('lateral_')) return `${(value * 100).toFixed(2)} cm`;
  if (key.startsWith('heading_'))
    return `${(value * RAD_TO_DEG).toFixed(2)}° (${value.toFixed(4)} rad)`;
  return formatDistance(value);
}

function valueCell(tag, key, value, compact = false) {
  return h(
      tag,
      {'data-testid': `summary-${key}`, 'data-key': key, 'data-value': value ?? '', class: 'num'},
      displayValue(key, value, compact));
}

function summaryTable(report) {
  const v = summaryValues(report);
  const m = report.metrics || {};
  const lengthDiff = Number.isFinite(v.planned_length_m) && v.planned_length_m > 0 ?
      ` (${((v.tracked_length_m - v.planned_length_m) / v.planned_length_m) >= 0 ? '+' : ''}` +
          `${
              (((v.tracked_length_m - v.planned_length_m) / v.planned_length_m) * 100)
                  .toFixed(2)} %)` :
      '';
  const gap = report.seq && report.seq.missing > 0 ?
      note(`${report.seq.missing} samples missing below seq ${report.seq.max}.`) :
      null;
  const errRow = (label, base, unitKey) =>
      h('tr', {}, h('th', {scope: 'row'}, label), ['rms', 'p95', 'max'].map((stat) => {
        const key = `${base}_${stat}_${unitKey}`;
        return valueCell('td', key, v[key]);
      }));
  return h(
      'div', {class: 'summary', 'data-testid': 'summary', 'data-status': report.status},
      h('table', {class: 'data kv'}, h('caption', {}, 'Run'),
        h('tbody', {},
          h('tr', {}, h('th', {scope: 'row'}, 'Planned length'),
            valueCell('td', 'planned_length_m', v.planned_length_m)),
          h('tr', {}, h('th', {scope: 'row'}, 'Tracked length'),
            h('td', {
              'data-testid': 'summary-tracked_length_m',
              'data-key': 'tracked_length_m',
              'data-value': v.tracked_length_m ?? '',
              class: 'num'
            },
              displayValue('tracked_length_m', v.tracked_length_m) + lengthDiff)),
          h('tr', {}, h('th', {scope: 'row'}, 'Running time'),
            valueCell('td', 'run_time_s', v.run_time_s)),
          h('tr', {}, h('th', {scope: 'row'}, 'Telemetry'),
            valueCell('td', 'sample_count', v.sample_count)),
          h('tr', {}, h('th', {scope: 'row'}, 'Outcome'),
            h('td', {class: 'num', 'data-testid': 'summary-outcome'}, m.outcome || '—')),
          h('tr', {}, h('th', {scope: 'row'}, 'Turns exited'),
            h('td', {class: 'num'}, Number.isFinite(m.turns_left) ? `${m.turns_left} turns` : '—')),
          h('tr', {}, h('th', {scope: 'row'}, 'Saturation (actuators, law)'),
            h('td', {class: 'num'},
              `${withUnit((m.actuator_saturation_share ?? NaN) * 100, 1, '%')}, ` +
                  `${withUnit((m.law_saturation_share ?? NaN) * 100, 1, '%')}`)))),
      h('table', {class: 'data errors'}, h('caption', {}, 'Tracking error'),
        h('thead', {},
          h('tr', {}, h('th', {scope: 'col'}, ''), h('th', {scope: 'col', class: 'num'}, 'RMS'),
            h('th', {scope: 'col', class: 'num'}, 'P95'),
            h('th', {scope: 'col', class: 'num'}, 'max'))),
        h('tbody', {}, errRow('Lateral, straights', 'lateral_straights', 'm'),
          errRow('Lateral, turns', 'lateral_turns', 'm'), errRow('Lateral, all', 'lateral', 'm'),
          errRow('Heading, straights', 'heading_straights', 'rad'),
          errRow('Heading, turns', 'heading_turns', 'rad'),
          errRow('Heading, all', 'heading', 'rad'))),
      gap);
}

// ---------------------------------------------------------------------------------------------
// Downloads: the API negotiates by Accept, so fetch and save through a Blob URL.

function saveText(text, type, filename) {
  const url = URL.createObjectURL(new Blob([text], {type}));
  const a = h('a', {href: url, download: filename, class: 'visually-hidden'});
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
}

// The whole telemetry as CSV, page by page (one header).
async function telemetryCsv(id) {
  let text = '';
  let after = -1;
  for (;;) {
    const page = await api(
        `/v1/missions/${id}/telemetry?limit=${TELEMETRY_PAGE}&after_seq=${after}`,
        {accept: 'text/csv', text: true});
    const lines = page.split('\n').filter((line) => line.length);
    if (!text) text = `${lines[0]}\n`;
    const rows = lines.slice(1);
    if (rows.length) text += `${rows.join('\n')}\n`;
    if (rows.length < TELEMETRY_PAGE) return text;
    after = Number(rows[rows.length - 1].split(',')[0]);
  }
}

function downloadButtons(id) {
  const status = h('span', {class: 'muted small', 'aria-live': 'polite'});
  const button = (testid, label, run) =>
      h('button', {
        type: 'button',
        'data-testid': testid,
        onclick: async (e) => {
          const b = e.currentTarget;
          b.disabled = true;
          status.textContent = `preparing ${label}…`;
          try {
            await run();
            status.textContent = '';
          } catch (error) {
            if (!isQuiet(error)) status.textContent = `download failed: ${error.message}`;
          } finally {
            b.disabled = false;
          }
        },
      },
        label);
  return h(
      'div', {class: 'downloads', role: 'group', 'aria-label': 'Downloads'},
      button(
          'download-geojson', 'Mission GeoJSON',
          async () => saveText(
              await api(`/v1/missions/${id}`, {accept: 'application/geo+json', text: true}),
              'application/geo+json', `mission-${id}.geojson`)),
      button(
          'download-path-csv', 'Path CSV',
          async () => saveText(
              await api(`/v1/missions/${id}`, {accept: 'text/csv', text: true}), 'text/csv',
              `mission-${id}-path.csv`)),
      button(
          'download-telemetry-csv', 'Telemetry CSV',
          async () => saveText(await telemetryCsv(id), 'text/csv', `mission-${id}-telemetry.csv`)),
      status);
}

// ---------------------------------------------------------------------------------------------
// Mission view

function compareForm(id, missions) {
  const others = missions.filter((m) => m.id !== id);
  const select = h(
      'select', {id: 'compare-with', name: 'b', 'data-testid': 'compare-select', required: true},
      others.slice().reverse().map(
          (m) => h('option', {value: m.id}, `${missionTitle(m)} (field ${m.field_id}, ${m.status})`)));
  const form =
      h('form', {
        class: 'compare-form',
        'data-testid': 'compare-form',
        onsubmit: (e) => {
          e.preventDefault();
          if (select.value) location.hash = `#/compare?a=${id}&b=${select.value}`;
        }
      },
        h('label',
          { for: 'compare-with'
          },
          'Compare with'),
        select, h('button', {type: 'submit', disabled: others.length === 0}, 'Compare'));
  return form;
}

async function missionView(root, ctx, parts, query) {
  const id = positiveId(parts[1]);
  if (!id) throw new Error('the mission id must be a positive integer');
  document.title = `Mission ${id} · Furrow`;
  const signal = ctx.signal;
  const chosenRun = chosenRunId(query);
  const runBase = runPath(id, chosenRun);
  // The report (slow for long missions: it recomputes the metrics) is asked for only after the
  // map and chart data, so it does not hold them up.
  // The map draws the segments: the path samples (megabytes for a whole field) stay out.
  const missionPromise = api(`/v1/missions/${id}?path=none`, {signal});
  const [mission, telemetry] = await Promise.all(
      [missionPromise, loadTelemetry(runBase, signal)]);
  if (!ctx.alive) return;
  const reportPromise = api(`${runBase}/report`, {signal});
  let samples = telemetry.samples;

  // Map
  const map = mapSvg('mission-map', `Map of mission ${id}`);
  const bounds = ringBounds(mission.field.boundary);
  const size = extentOf(bounds);
  const base = s('g');
  map.svg.append(base);
  drawField(base, mission.field);
  for (const cell of mission.cells || []) {
    base.append(s('path', {
      class: 'cell-outline',
      d: [cell.polygon.outer, ...(cell.polygon.holes || [])].map(ringD).join('')
    }));
  }
  const asSeededLayer = s('g', {'data-testid': 'as-seeded-layer'});
  base.append(asSeededLayer);
  drawPlanned(base, mission.segments);
  const tracked = new TrackedPath(base);
  const marker = new RobotMarker(base, Math.max(0.25, size / 45));
  const closest = new ClosestApproachMarker(base, Math.max(0.25, size / 45));
  map.fit(bounds);

  // Charts
  const lateralBox = chartBox('lateral-chart', 'Lateral error (cm) against mission time (s)');
  const headingBox = chartBox('heading-chart', 'Heading error (deg) against mission time (s)');
  const series = new DeviationSeries(mission.segments);

  // Header and live state
  const liveStatus =
      statusBadge(mission.status, {'data-testid': 'live-status', 'aria-live': 'polite'});
  const progress = h('span', {'data-testid': 'live-progress', class: 'muted'});
  const liveNote = h('span', {class: 'muted small', 'data-testid': 'live-note'});
  const summaryBox = h('section', {class: 'panel summary-panel', 'data-testid': 'summary-panel'},
    h('h2', {}, 'Run summary'));
  const missionsForCompare = h('div');
  const chartsPanel = h('section', {class: 'panel charts', 'data-testid': 'charts-panel'},
    h('h2', {}, 'Deviation'), lateralBox, headingBox,
    h('p', {class: 'muted small', 'data-testid': 'chart-note'}));

  const stats = mission.stats || {};
  if (mission.name) document.title = `${mission.name} · Furrow`;
  root.append(
      h('div', {class: 'title-row'},
        h('h1', {'data-testid': 'mission-title'}, mission.name || `Mission ${id}`,
          mission.name ? h('span', {class: 'muted small'}, ` mission ${id}`) : null),
        h('p', {class: 'subtitle'}, 'on ',
          h('a', {href: `#/fields/${mission.field_id}`},
            mission.field_name || `field ${mission.field_id}`),
          ' · status ', liveStatus, ' ', progress, ' · robot ',
          h('span', {'data-testid': 'mission-robot'}, mission.robot_id || '—'), ' ', liveNote,
          ' ', pauseControls(id, mission.status))),
      h('div', {class: 'mission-grid'},
        h('section', {class: 'panel map-panel'}, h('h2', {}, 'Map'), map.toolbar, map.svg,
          map.readout, asSeededToggle(ctx, runBase, asSeededLayer),
          mapLegend(
              [
                ...plannedLegend(),
                ...ERROR_BINS.map((b, i) => ({cls: `bin-${i}`, label: `tracked, |e| ${b.label}`})),
                {cls: 'legend-robot', label: 'robot'}
              ],
              `x, y in metres (local frame). Planned ${formatDistance(stats.path_length_m)}, ` +
                  `${stats.turns ?? '—'} turns, coverage ` +
                  `${withUnit((stats.coverage_ratio ?? NaN) * 100, 2, '%')}; planned duration ` +
                  `${formatDuration(stats.planned_duration_s)}.`)),
        chartsPanel),
      runsPanel(ctx, id, chosenRun ?? mission.current_run_id),
      h('div', {class: 'grid-2'}, summaryBox,
        h('section', {class: 'panel'}, h('h2', {}, 'Downloads'), downloadButtons(id),
          h('h2', {}, 'Compare'), missionsForCompare)));

  const chartNote = root.querySelector('[data-testid=chart-note]');
  const yRange = (u, min, max) => {
    // Symmetric about zero, so straights and turns read against the same baseline.
    const m = Math.max(Math.abs(min ?? 0), Math.abs(max ?? 0), 1e-3) * 1.08;
    return [-m, m];
  };
  series.reset(samples);
  const lateralChart = makeChart(ctx, lateralBox, {
    series: [seriesStyle('straights', '#1f6fb4', 'cm'), seriesStyle('turns', '#c2185b', 'cm')],
    yLabel: 'lateral error (cm)',
    data: series.lateral,
    yRange
  });
  const headingChart = makeChart(ctx, headingBox, {
    series: [seriesStyle('straights', '#1f6fb4', '°'), seriesStyle('turns', '#c2185b', '°')],
    yLabel: 'heading error (deg)',
    data: series.heading,
    yRange
  });

  const render = () => {
    tracked.draw(samples);
    marker.place(samples[samples.length - 1]);
    lateralChart.setData(series.lateral);
    headingChart.setData(series.heading);
    lateralBox.setAttribute('data-samples', series.t.length);
    headingBox.setAttribute('data-samples', series.t.length);
    chartNote.textContent = samples.length === 0 ?
        'No telemetry yet.' :
        `${samples.length} samples plotted (${
            telemetry.method === 'all' ? 'all stored' : `downsampled: ${telemetry.method}`}` +
            `${live.appended ? `, ${live.appended} live` : ''}); straights = swath, headland and ` +
            'transit segments.';
  };
  // Live samples arrive up to tens per second; redraw at most every 200 ms.
  const live = {appended: 0, timer: null};
  const renderSoon = () => {
    if (live.timer !== null) return;
    live.timer = setTimeout(() => {
      live.timer = null;
      if (ctx.alive) render();
    }, 200);
  };
  ctx.onCleanup(() => clearTimeout(live.timer));
  render();
  // For load-time measurements (tests, devtools): map and charts are drawn.
  performance.mark('furrow:mission-drawn');

  const showReport = async (promise) => {
    try {
      const report = await loading(summaryBox, 'Computing the report…', promise);
      if (!ctx.alive) return;
      summaryBox.replaceChildren(h('h2', {}, 'Run summary'), summaryTable(report));
      closest.show(report.clearance);
    } catch (error) {
      if (isQuiet(error) || !ctx.alive) return;
      summaryBox.replaceChildren(h('h2', {}, 'Run summary'), errorBox(error));
    }
  };
  showReport(reportPromise);

  apiList('/v1/missions', 'missions', signal)
      .then((missions) => {
        if (ctx.alive) missionsForCompare.replaceChildren(compareForm(id, missions));
      })
      .catch((error) => {
        if (!isQuiet(error) && ctx.alive) missionsForCompare.replaceChildren(errorBox(error));
      });

  const setStatus = (status, fraction) => {
    liveStatus.textContent = status;
    liveStatus.className = `status status-${status}`;
    if (Number.isFinite(fraction) && !TERMINAL.has(status) && status !== 'planned') {
      progress.textContent = `${(fraction * 100).toFixed(1)} %`;
    } else {
      progress.textContent = '';
    }
  };

  // When the mission ends: the stored telemetry (not the live subsample) and the final report.
  const finish = async () => {
    liveNote.textContent = '';
    // furrowd's telemetry writer flushes every 50 ms by default: let the last batch land.
    await new Promise((resolve) => {
      const t = setTimeout(resolve, 500);
      ctx.onCleanup(() => clearTimeout(t));
    });
    if (!ctx.alive) return;
    try {
      const fresh = await loading(
          chartsPanel, 'Loading the stored telemetry…', loadTelemetry(runBase, signal));
      if (!ctx.alive) return;
      telemetry.method = fresh.method;
      samples = fresh.samples;
      live.appended = 0;
      series.reset(samples);
      render();
    } catch (error) {
      if (!isQuiet(error))
        chartNote.textContent = `Could not reload the telemetry: ${error.message}`;
    }
    showReport(api(`${runBase}/report`, {signal}));
  };

  const append = (sample) => {
    const lastSeq = samples.length ? samples[samples.length - 1].seq : -1;
    if (sample.seq <= lastSeq) return;
    samples.push(sample);
    series.push(sample);
    live.appended++;
    if (samples.length > MAX_LIVE_POINTS) {
      samples = samples.filter((_, i) => i % 2 === 0 || i === samples.length - 1);
      series.reset(samples);
    }
    renderSoon();
  };

  // Live only while the latest run is shown: an older run has ended.
  const showsLatest = chosenRun === null || chosenRun === mission.current_run_id;
  if (!TERMINAL.has(mission.status) && showsLatest)
    subscribe(ctx, id, {setStatus, append, finish, liveNote});
}

// ---------------------------------------------------------------------------------------------
// Runs: each dispatch of a mission is a run; the mission page shows one (the latest by default,
// another with #/missions/{id}?run={run}).

function chosenRunId(query) { return positiveId(query?.get('run')); }

// The API path whose telemetry and report are the run's: the mission's own (its latest run) when
// no run is chosen.
function runPath(id, runId) {
  return runId ? `/v1/missions/${id}/runs/${runId}` : `/v1/missions/${id}`;
}

function runDuration(run) {
  if (!run.started_at) return '—';
  const end = run.ended_at ? Date.parse(run.ended_at) : Date.now();
  return formatDuration((end - Date.parse(run.started_at)) / 1000);
}

function runsTable(id, runs, shownId) {
  const latest = runs.length ? runs[runs.length - 1].id : null;
  return h(
      'div', {class: 'table-wrap'},
      h('table', {class: 'data', 'data-testid': 'run-table'},
        h('thead', {},
          h('tr', {}, h('th', {scope: 'col'}, 'Run'), h('th', {scope: 'col'}, 'Status'),
            h('th', {scope: 'col'}, 'Robot'), h('th', {scope: 'col'}, 'Started'),
            h('th', {scope: 'col'}, 'Duration'), h('th', {scope: 'col'}, 'Samples'),
            h('th', {scope: 'col'}, 'Lateral RMS'))),
        h('tbody', {},
          runs.map((run) => {
            const shown = run.id === shownId;
            const label = `run ${run.id}${run.id === latest ? ' (latest)' : ''}`;
            return h('tr', {
                'data-testid': 'run-row',
                'data-run-id': run.id,
                ...(shown ? {'aria-current': 'true', class: 'current'} : {})
              },
              h('td', {},
                shown ? h('strong', {}, label) :
                        h('a', {href: `#/missions/${id}?run=${run.id}`}, label),
                resumedFromNote(run)),
              h('td', {}, statusBadge(run.status)), h('td', {}, run.robot_id || '—'),
              h('td', {}, when(run.started_at ?? run.created_at)),
              h('td', {}, runDuration(run)), h('td', {}, String(run.sample_count)),
              h('td', {}, withUnit((run.lateral_rms_m ?? NaN) * 100, 2, 'cm')));
          }))));
}

// The mission's runs, the one shown marked; filled in when the list arrives.
function runsPanel(ctx, id, shownId) {
  const panel = h('section', {class: 'panel', 'data-testid': 'runs-panel'}, h('h2', {}, 'Runs'),
                  h('p', {class: 'muted'}, 'Loading the runs…'));
  api(`/v1/missions/${id}/runs`, {signal: ctx.signal})
      .then(({runs}) => {
        if (!ctx.alive) return;
        // replaceChildren() would show a null as the text "null".
        panel.replaceChildren(...[
          h('h2', {}, 'Runs'),
          runs.length ? runsTable(id, runs, shownId) : note('Not dispatched yet: no run.'),
          runs.length > 1 ? note('Choose a run to see its track, charts and report.') : null,
          runs.length ? resumeRunControl(id, runs[runs.length - 1]) : null,
        ].filter(Boolean));
      })
      .catch((error) => {
        if (!isQuiet(error) && ctx.alive) panel.replaceChildren(h('h2', {}, 'Runs'), errorBox(error));
      });
  return panel;
}

// "resumed from run N at X m" under a run that continues another one.
function resumedFromNote(run) {
  if (!run.resumed_from_run_id) return null;
  return h('div', {class: 'muted small', 'data-testid': 'run-resumed-from'},
    `resumed from run ${run.resumed_from_run_id} at ${withUnit(run.start_s_m, 1, 'm')}`);
}

// "Resume from here" under an aborted or cancelled latest run (operator role): POST /resume
// starts a new run on the same robot from the run's last confirmed position (less furrowd's
// overlap); the page then shows the new run, or the problem's detail beside the button.
function resumeRunControl(id, latest) {
  if (latest.status !== 'aborted' && latest.status !== 'cancelled') return null;
  const result = h('span', {class: 'muted small', 'data-testid': 'resume-run-result', 'aria-live': 'polite'});
  const where = Number.isFinite(latest.confirmed_s_m) ?
      ` (stopped at ${withUnit(latest.confirmed_s_m, 1, 'm')})` : '';
  const send = async () => {
    result.textContent = 'resuming…';
    try {
      const response = await fetch(`/v1/missions/${id}/resume`, {
        method: 'POST',
        credentials: 'same-origin',
        headers: {Accept: 'application/json'},
      });
      if (response.status === 401) toLogin();
      const body = await response.json().catch(() => ({}));
      if (response.ok && body.run) {
        location.hash = `#/missions/${id}?run=${body.run.id}`;
        return;
      }
      result.textContent = body.detail || body.title || response.statusText;
    } catch (error) {
      if (!isQuiet(error)) result.textContent = error.message;
    }
  };
  return h('p', {class: 'resume-run', 'data-testid': 'resume-run'},
    `Run ${latest.id} is ${latest.status}${where}. `,
    h('button', {type: 'button', 'data-testid': 'resume-run-button', onclick: send},
      'Resume from here'),
    ' ', result);
}

// Pause and Resume for an active mission (operator role): each POSTs the wish, which furrowd
// keeps until the robot confirms; the answer or the problem's detail shows beside the buttons.
function pauseControls(id, status) {
  if (TERMINAL.has(status) || status === 'planned') return h('span');
  const result = h('span', {class: 'muted small', 'data-testid': 'pause-result', 'aria-live': 'polite'});
  const send = async (action) => {
    result.textContent = `${action}: sending…`;
    try {
      const response = await fetch(`/v1/missions/${id}/${action}`, {
        method: 'POST',
        credentials: 'same-origin',
        headers: {Accept: 'application/json'},
      });
      if (response.status === 401) toLogin();
      if (response.ok) {
        result.textContent = `${action}: asked; the robot confirms on the event stream`;
        return;
      }
      let detail = response.statusText;
      try {
        const problem = await response.json();
        detail = problem.detail || problem.title || detail;
      } catch {
        // Not a problem document: keep the status text.
      }
      result.textContent = `${action}: ${detail}`;
    } catch (error) {
      if (!isQuiet(error)) result.textContent = `${action}: ${error.message}`;
    }
  };
  return h('span', {class: 'pause-controls', role: 'group', 'aria-label': 'Pause and resume'},
    h('button', {type: 'button', 'data-testid': 'pause-button', onclick: () => send('pause')},
      'Pause'),
    ' ',
    h('button', {type: 'button', 'data-testid': 'resume-button', onclick: () => send('resume')},
      'Resume'),
    ' ', result);
}

// Live updates over SSE; falls back to polling when the stream cannot be opened.
function subscribe(ctx, id, {setStatus, append, finish, liveNote}) {
  let ended = false;
  const end = () => {
    if (ended) return;
    ended = true;
    finish();
  };
  const source = new EventSource(`/v1/missions/${id}/events`, {withCredentials: true});
  ctx.onCleanup(() => source.close());
  liveNote.textContent = '(live)';
  source.addEventListener('status', (e) => {
    const data = JSON.parse(e.data);
    setStatus(data.status, data.progress);
    if (TERMINAL.has(data.status)) {
      source.close();  // else EventSource reconnects when the server ends the stream
      end();
    }
  });
  source.addEventListener('telemetry', (e) => append(JSON.parse(e.data)));
  source.addEventListener('error', async () => {
    if (ended || source.readyState !== EventSource.CLOSED || !ctx.alive) return;
    // Refused (401, 503, …): the API says why; a 401 goes to the login.
    try {
      await api(`/v1/missions/${id}/telemetry?limit=1`, {signal: ctx.signal});
      liveNote.textContent = '(no live stream: polling every 2 s)';
      poll(ctx, id, {setStatus, append, end});
    } catch (error) {
      if (!isQuiet(error)) liveNote.textContent = `(live updates unavailable: ${error.message})`;
    }
  });
}

function poll(ctx, id, {setStatus, append, end}) {
  let timer = null;
  let after = -1;
  const tick = async () => {
    try {
      const [missions, page] = await Promise.all([
        apiList('/v1/missions', 'missions', ctx.signal),
        api(`/v1/missions/${id}/telemetry?after_seq=${after}&limit=1000&every=5`,
            {signal: ctx.signal}),
      ]);
      page.samples.forEach(append);
      if (page.samples.length) after = page.samples[page.samples.length - 1].seq;
      const m = missions.find((x) => x.id === id);
      if (m) setStatus(m.status, NaN);
      if (m && TERMINAL.has(m.status)) {
        end();
        return;
      }
    } catch (error) {
      if (isQuiet(error)) return;
    }
    if (ctx.alive) timer = setTimeout(tick, FLEET_REFRESH_MS);
  };
  ctx.onCleanup(() => clearTimeout(timer));
  tick();
}

// ---------------------------------------------------------------------------------------------
// Compare view

function compareRow(testid, label, mission, report) {
  const v = summaryValues(report);
  const keys = [
    'planned_length_m', 'tracked_length_m', 'run_time_s', 'lateral_straights_rms_m',
    'lateral_straights_p95_m', 'lateral_straights_max_m', 'lateral_turns_rms_m',
    'lateral_turns_p95_m', 'lateral_turns_max_m', 'heading_straights_rms_rad',
    'heading_turns_rms_rad', 'sample_count'
  ];
  return h(
      'tr', {'data-testid': testid, 'data-mission-id': mission.id},
      h('th', {scope: 'row', title: report.status}, `${label}: `, missionLink(mission.id)),
      keys.map((key) => valueCell('td', key, v[key], true)));
}

async function compareView(root, ctx, parts, query) {
  document.title = 'Compare · Furrow';
  const a = positiveId(query.get('a'));
  const b = positiveId(query.get('b'));
  root.append(h('h1', {}, 'Compare missions'));
  if (!a || !b) {
    const missions = await apiList('/v1/missions', 'missions', ctx.signal);
    if (!ctx.alive) return;
    const pick = (name, label) =>
        [h('label',
           { for: `cmp-${name}`
           },
           label),
         h('select', {id: `cmp-${name}`, name},
           missions.map(
               (m) =>
                   h('option', {value: m.id},
                     `${missionTitle(m)} (field ${m.field_id}, ${m.status})`)))];
    root.append(
        note('Pick two missions.'),
        h('form', {
          class: 'compare-form',
          onsubmit: (e) => {
            e.preventDefault();
            const f = new FormData(e.currentTarget);
            location.hash = `#/compare?a=${f.get('a')}&b=${f.get('b')}`;
          }
        },
          pick('a', 'A'), pick('b', 'B'), h('button', {type: 'submit'}, 'Compare')));
    return;
  }
  const signal = ctx.signal;
  const pa = api(`/v1/missions/${a}?path=none`, {signal});
  const pb = api(`/v1/missions/${b}?path=none`, {signal});
  const [ma, mb, ta, tb] = await Promise.all([
    pa, pb, loadTelemetry(runPath(a, null), signal),
    loadTelemetry(runPath(b, null), signal)
  ]);
  if (!ctx.alive) return;
  document.title = `Compare ${a} and ${b} · Furrow`;

  const map = mapSvg('compare-map', `Trajectories of missions ${a} and ${b}`);
  const bounds = ringBounds(ma.field.boundary);
  if (mb.field_id !== ma.field_id) ringBounds(mb.field.boundary, bounds);
  const base = s('g');
  map.svg.append(base);
  drawField(base, ma.field);
  drawPlanned(base, ma.segments, 'faint');
  drawTrack(base, ta.samples, 'tracked-path-a', 'track-a');
  drawTrack(base, tb.samples, 'tracked-path-b', 'track-b');
  map.fit(bounds);

  const chartBoxEl =
      chartBox('compare-chart', 'Lateral error (cm) against mission time (s), both missions');
  chartBoxEl.setAttribute('data-series', 2);
  const cm = (samples) => [samples.map((x) => x.t_s), samples.map((x) => x.lateral_error_m * 100)];
  const joined = uPlot.join([cm(ta.samples), cm(tb.samples)]);

  const col = (text, attrs = {}) => h('th', {scope: 'col', class: 'num', ...attrs}, text);
  const group = (text, span) => h('th', {scope: 'colgroup', colspan: span, class: 'group'}, text);
  const head =
      h('thead', {},
        h('tr', {}, h('td', {colspan: 4}), group('Lateral error, straights', 3),
          group('Lateral error, turns', 3), group('Heading error RMS', 2), h('td')),
        h('tr', {}, col('Mission', {class: ''}), col('Planned length'), col('Tracked length'),
          col('Running time'), col('RMS'), col('P95'), col('max'), col('RMS'), col('P95'),
          col('max'), col('straights'), col('turns'), col('Samples')));
  const summaryBody = h('tbody');
  const summarySection = h('section', {class: 'panel'}, h('h2', {}, 'Run summary'),
    h('div', {class: 'table-wrap'},
      h('table', {class: 'data compare-summary', 'data-testid': 'summary'}, head, summaryBody)),
    h('p', {class: 'muted small'},
      'Lateral errors in cm, heading errors in degrees; ' +
          'each cell\'s data-value is the report\'s raw number (m, s, rad).'));
  root.append(
      h('p', {class: 'subtitle'}, 'A: ', missionLink(a), ` on ${ma.field_name} · B: `,
        missionLink(b), ` on ${mb.field_name}`,
        mb.field_id !== ma.field_id ? ' (different fields: only the planned path of A is drawn)' :
                                      ''),
      h('div', {class: 'mission-grid'},
        h('section', {class: 'panel map-panel'}, h('h2', {}, 'Trajectories'), map.toolbar, map.svg,
          map.readout,
          mapLegend(
              [
                {cls: 'track-a', label: `A: mission ${a}`},
                {cls: 'track-b', label: `B: mission ${b}`},
                {cls: 'seg-swath faint', label: `planned path of A`}
              ],
              'x, y in metres (local frame)')),
        h('section', {class: 'panel charts'}, h('h2', {}, 'Deviation'), chartBoxEl)),
      summarySection);

  makeChart(ctx, chartBoxEl, {
    series: [
      seriesStyle(`A: mission ${a}`, '#1f6fb4', 'cm', {spanGaps: true}),
      seriesStyle(`B: mission ${b}`, '#e07000', 'cm', {spanGaps: true})
    ],
    yLabel: 'lateral error (cm)',
    data: joined
  });
  chartBoxEl.setAttribute('data-samples', ta.samples.length + tb.samples.length);

  // The reports last: they recompute the metrics and would hold up the map and chart.
  // Not awaited: the view is shown, the summary follows.
  loading(summarySection, 'Computing the reports…', Promise.all(
      [api(`/v1/missions/${a}/report`, {signal}), api(`/v1/missions/${b}/report`, {signal})]))
      .then(([ra, rb]) => {
        if (ctx.alive) {
          summaryBody.replaceChildren(
              compareRow('summary-row-a', 'A', ma, ra), compareRow('summary-row-b', 'B', mb, rb));
        }
      })
      .catch((error) => {
        if (!isQuiet(error) && ctx.alive) summarySection.append(errorBox(error));
      });
}

// ---------------------------------------------------------------------------------------------
// Start

if (document.getElementById('login-form')) {
  // The login page: only the error text for ?error=1.
  if (new URLSearchParams(location.search).get('error') === '1') {
    document.getElementById('login-error').hidden = false;
  }
} else {
  window.addEventListener('hashchange', route);
  if (!location.hash) history.replaceState(null, '', '#/fleet');
  route();
}
