// How the dashboard writes quantities for people: one set of formatters that every view uses
// (fields, missions, the mission page, the report), so a number reads the same everywhere.
// Each returns "—" for a value that is not a finite number. Plain ES module, no DOM: the node
// test tests/web/format.test.mjs imports it as it is.
//
// The rules, stated here once:
// - area: hectares (2 decimals) from SMALL_AREA_M2 up, square metres (whole) below it;
// - duration: h:mm from an hour up (rounded to the minute), m:ss below it (to the second);
// - distance: kilometres (2 decimals) above LONG_DISTANCE_M, metres (1 decimal) up to it.

export const M2_PER_HA = 10000;
export const SMALL_AREA_M2 = 0.5 * M2_PER_HA;  // fields under 0.5 ha are given in m²
export const LONG_DISTANCE_M = 1000;  // distances above 1 km are given in km
const NONE = '—';

const finite = (value) => typeof value === 'number' && Number.isFinite(value);
const twoDigits = (n) => String(n).padStart(2, '0');

// 297.04 -> "297 m²"; 69012 -> "6.90 ha".
export function formatArea(area_m2) {
  if (!finite(area_m2)) return NONE;
  if (Math.abs(area_m2) < SMALL_AREA_M2) return `${Math.round(area_m2)} m²`;
  return `${(area_m2 / M2_PER_HA).toFixed(2)} ha`;
}

// 42.4 -> "0:42 min"; 3599.6 -> "1:00 h"; 19920 -> "5:32 h".
export function formatDuration(seconds) {
  if (!finite(seconds) || seconds < 0) return NONE;
  const whole_s = Math.round(seconds);
  if (whole_s < 3600) return `${Math.floor(whole_s / 60)}:${twoDigits(whole_s % 60)} min`;
  const minutes = Math.round(seconds / 60);
  return `${Math.floor(minutes / 60)}:${twoDigits(minutes % 60)} h`;
}

// 150.04 -> "150.0 m"; 1000 -> "1000.0 m"; 228412 -> "228.41 km".
export function formatDistance(distance_m) {
  if (!finite(distance_m)) return NONE;
  if (Math.abs(distance_m) > LONG_DISTANCE_M) return `${(distance_m / 1000).toFixed(2)} km`;
  return `${distance_m.toFixed(1)} m`;
}
