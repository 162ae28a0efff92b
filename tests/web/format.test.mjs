// The dashboard's formatters (server/web/format.js) in node, without a browser: each rule at
// its boundary and the values that are not numbers.
// Run: node --test tests/web/format.test.mjs (ctest: web_format).
import assert from 'node:assert/strict';
import { test } from 'node:test';

import {
  formatArea, formatDistance, formatDuration, LONG_DISTANCE_M, SMALL_AREA_M2,
} from '../../server/web/format.js';

const notNumbers = [undefined, null, NaN, Infinity, -Infinity, '12', {}];

test('areas: m² under 0.5 ha, ha from 0.5 ha up', () => {
  assert.equal(SMALL_AREA_M2, 5000);
  assert.equal(formatArea(0), '0 m²');
  assert.equal(formatArea(297.04), '297 m²');
  assert.equal(formatArea(989.2785397889852), '989 m²');
  assert.equal(formatArea(4999.4), '4999 m²');
  assert.equal(formatArea(5000), '0.50 ha');
  assert.equal(formatArea(69012.3), '6.90 ha');
  assert.equal(formatArea(1234567), '123.46 ha');
  for (const value of notNumbers) assert.equal(formatArea(value), '—', String(value));
});

test('durations: m:ss under an hour, h:mm from an hour up', () => {
  assert.equal(formatDuration(0), '0:00 min');
  assert.equal(formatDuration(9.6), '0:10 min');
  assert.equal(formatDuration(42.4), '0:42 min');
  assert.equal(formatDuration(65), '1:05 min');
  assert.equal(formatDuration(3599.4), '59:59 min');
  assert.equal(formatDuration(3599.6), '1:00 h');
  assert.equal(formatDuration(3600), '1:00 h');
  assert.equal(formatDuration(3629), '1:00 h');
  assert.equal(formatDuration(3631), '1:01 h');
  assert.equal(formatDuration(5.5 * 3600 + 2 * 60), '5:32 h');
  assert.equal(formatDuration(30 * 3600 - 20), '30:00 h');
  for (const value of [...notNumbers, -1]) assert.equal(formatDuration(value), '—', String(value));
});

test('distances: m up to 1 km, km above it', () => {
  assert.equal(LONG_DISTANCE_M, 1000);
  assert.equal(formatDistance(0), '0.0 m');
  assert.equal(formatDistance(150.04), '150.0 m');
  assert.equal(formatDistance(1000), '1000.0 m');
  assert.equal(formatDistance(1000.1), '1.00 km');
  assert.equal(formatDistance(228412), '228.41 km');
  assert.equal(formatDistance(-12.34), '-12.3 m');
  for (const value of notNumbers) assert.equal(formatDistance(value), '—', String(value));
});
