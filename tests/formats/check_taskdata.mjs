// Reads an ISOXML TASKDATA export with the isoxml package (an independent ISO 11783-10 parser,
// pinned in package-lock.json) and checks it against what the exporting test expects.
//
// Usage: node check_taskdata.mjs TASKDATA.zip EXPECTED.json
// EXPECTED.json: {"partfield": designator, "boundary": [[lon, lat], ...] (closed or not),
//                 "obstacles": n, "guidance_groups": n, "guidance_patterns": n,
//                 "tolerance_deg": how far an exported position may lie from the expected one}
// Exits 0 and prints a one-line JSON summary when every check holds; otherwise an assertion
// message and exit code 1. Run by tests/server/isoxml_export_api_test.cc (after
// `npm ci --prefix tests/formats`).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import isoxml from 'isoxml';

const { ISOXMLManager } = isoxml;
const POLYGON = { boundary: '1', obstacle: '6' };
const LINE = { exterior: '1', guidance: '5' };
const POINT = { guidanceA: '6', guidanceB: '7' };
const GUIDANCE_AB = '1';

function main([zipPath, expectedPath]) {
  if (!zipPath || !expectedPath) throw new Error('usage: check_taskdata.mjs TASKDATA.zip EXPECTED.json');
  const expected = JSON.parse(fs.readFileSync(expectedPath, 'utf8'));
  const manager = new ISOXMLManager();
  return manager.parseISOXMLFile(new Uint8Array(fs.readFileSync(zipPath)), 'application/zip')
    .then(() => check(manager, expected));
}

// [lon, lat] of each point of a LineString entity.
const positions = (line) => (line.attributes.Point || []).map(
  (p) => [p.attributes.PointEast, p.attributes.PointNorth]);

// The ring without its closing repeat.
function open(ring) {
  const last = ring[ring.length - 1];
  return ring.length > 1 && last[0] === ring[0][0] && last[1] === ring[0][1] ? ring.slice(0, -1) : ring;
}

function near(a, b, tolerance) {
  return Math.abs(a[0] - b[0]) <= tolerance && Math.abs(a[1] - b[1]) <= tolerance;
}

// The polygon's single exterior ring, closed as ISOXML rings are written.
function exteriorRing(polygon, what) {
  const lines = polygon.attributes.LineString || [];
  assert.equal(lines.length, 1, `${what}: one LineString`);
  assert.equal(lines[0].attributes.LineStringType, LINE.exterior, `${what}: an exterior ring`);
  const ring = positions(lines[0]);
  assert.ok(ring.length >= 4, `${what}: at least 4 points, got ${ring.length}`);
  assert.deepEqual(ring[ring.length - 1], ring[0], `${what}: closed`);
  return ring;
}

function check(manager, expected) {
  assert.deepEqual(manager.getWarnings(), [], 'the parser has no warnings');
  const root = manager.rootElement.attributes;
  assert.equal(root.VersionMajor, '4', 'ISOXML version 4');
  const partfields = root.Partfield || [];
  assert.equal(partfields.length, 1, 'one partfield');
  const field = partfields[0].attributes;
  assert.equal(field.PartfieldDesignator, expected.partfield);
  assert.ok(field.PartfieldArea > 0, 'a partfield area');
  // The customer and farm it refers to exist.
  assert.equal(field.CustomerIdRef?.entity, (root.Customer || [])[0], 'the partfield\'s customer');
  assert.equal(field.FarmIdRef?.entity, (root.Farm || [])[0], 'the partfield\'s farm');

  const polygons = field.PolygonnonTreatmentZoneonly || [];
  const boundaries = polygons.filter((p) => p.attributes.PolygonType === POLYGON.boundary);
  assert.equal(boundaries.length, 1, 'one boundary polygon');
  const boundary = open(exteriorRing(boundaries[0], 'boundary'));
  const want = open(expected.boundary);
  assert.equal(boundary.length, want.length, 'boundary vertices');
  for (const [i, p] of want.entries()) {
    assert.ok(boundary.some((q) => near(p, q, expected.tolerance_deg)),
      `boundary vertex ${i} ${JSON.stringify(p)} is exported (within ${expected.tolerance_deg} degrees)`);
  }
  const obstacles = polygons.filter((p) => p.attributes.PolygonType === POLYGON.obstacle);
  assert.equal(obstacles.length, expected.obstacles, 'obstacle polygons');
  obstacles.forEach((o, i) => exteriorRing(o, `obstacle ${i + 1}`));
  assert.equal(polygons.length, boundaries.length + obstacles.length, 'no other polygons');

  // Every row is an AB line of two points inside the boundary's bounding box.
  const lons = boundary.map((p) => p[0]), lats = boundary.map((p) => p[1]);
  const inBox = ([lon, lat]) => lon >= Math.min(...lons) && lon <= Math.max(...lons) &&
    lat >= Math.min(...lats) && lat <= Math.max(...lats);
  const groups = field.GuidanceGroup || [];
  assert.equal(groups.length, expected.guidance_groups, 'guidance groups');
  let patterns = 0;
  for (const group of groups) {
    for (const pattern of group.attributes.GuidancePattern || []) {
      ++patterns;
      const what = `guidance pattern ${pattern.attributes.GuidancePatternDesignator}`;
      assert.equal(pattern.attributes.GuidancePatternType, GUIDANCE_AB, `${what}: an AB line`);
      const lines = pattern.attributes.LineString || [];
      assert.equal(lines.length, 1, `${what}: one LineString`);
      assert.equal(lines[0].attributes.LineStringType, LINE.guidance, `${what}: a guidance line`);
      const points = lines[0].attributes.Point || [];
      assert.deepEqual(points.map((p) => p.attributes.PointType), [POINT.guidanceA, POINT.guidanceB],
        `${what}: points A and B`);
      for (const p of positions(lines[0])) assert.ok(inBox(p), `${what}: ${p} inside the field`);
    }
  }
  assert.equal(patterns, expected.guidance_patterns, 'guidance patterns');
  console.log(JSON.stringify({
    partfield: field.PartfieldDesignator, area_m2: field.PartfieldArea,
    boundary_vertices: boundary.length, obstacles: obstacles.length,
    guidance_groups: groups.length, guidance_patterns: patterns,
  }));
}

main(process.argv.slice(2)).catch((error) => {
  console.error(error.message);
  process.exit(1);
});
