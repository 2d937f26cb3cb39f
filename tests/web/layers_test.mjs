// tests/web/layers_test.mjs: the preview's base-map layers (issue 13 item 9) on the
// synthetic terrain of `isohyp demo`, whose points carry their planted truth in their
// classes: the water (class 9 returns on the lake) and the buildings (class 6 roofs).
//   API      /api/options gives each option its group (the layer it tunes); /api/styles
//            gives the ISOM inks, each the RGB that the .omap of `isohyp demo` writes for
//            that colour (src/map/isom.c, another table); a preview with "layers" has every
//            layer, each feature with its ISOM code; the class 9 returns lie in its 301
//            areas and the class 6 returns in its 521 areas (each point reprojected to
//            EPSG:4326 by gdaltransform, not by isohyp); vegetation of several classes,
//            201 and 202 cliffs (the planted 3 m and 1.5 m drops), 204 boulders, 601 north
//            lines; everything inside the tiles' extent; tuning a contour option reuses the
//            layers, tuning a layer's option makes them again; without "layers" the layers'
//            options are listed as pending
//   CLI      the command line the page shows (/api/command) for options of every group
//            differing from their defaults names each of them, and `isohyp map` runs it on
//            the same file: exit 0 and a map written
//   Vector   the server runs with --vector FILE, an OpenStreetMap file this test writes
//            (a pond on the demo's steepest 40 m square, away from the lake and the
//            buildings, a track and a path; lon/lat by gdaltransform): the vector layer
//            holds the track (504) and the path (506), the water layer the pond (301)
//   Water    no contour of the preview inside water, as `isohyp map` draws none there:
//            no contour vertex lies inside the pond or the lidar's 301 areas (more than
//            one DEM cell from their edge), while contours of the levels the pond's
//            ground spans pass beside it; the map's own GeoJSON (`isohyp map --vector
//            --geojson` on the same file) has none inside the pond either (the demo's
//            lake is level, its class 9 returns in the DEM, so that its check alone could
//            not fail: the pond on a slope is the control; the old preview drew 21
//            contour vertices inside it)
//   DEM      the layers' map run took the preview's DEM window (layers_dem_reused)
//   Page     (headless Chromium, when CHROMIUM and playwright-core are there) the
//            parameter form has a fieldset per group, the layer list a checkbox per layer,
//            and unticking Water removes the 301 areas from the map, ticking it brings
//            them back; the score box stays; the undergrowth (409 and 407) is drawn as
//            stripes and open land with scattered trees (402, 404) as a dot grid: in a
//            screenshot at zoom 18 the best fitting stripe spacing and angle (a search
//            over spacings and angles of the green pixels' phase) are the style's
//            (/api/styles, mm of paper at 15 m a mm) at the Web Mercator metres per pixel
//            and magnetic north (the declination the demo's .omap holds), within 6 % and
//            2 degrees
// Usage: node layers_test.mjs ISOHYP DEMO_LAS DEMO_OMAP TMPDIR [CHROMIUM]
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { check, summary, startServer, stopServer, request, auth, sseEvents } from './common.mjs';

const [isohyp, las, omap, tmp, chromiumPath] = process.argv.slice(2);
const out = path.join(tmp, 'out');
fs.mkdirSync(out, { recursive: true });
const LAYERS = ['vegetation', 'water', 'buildings', 'vector', 'cliffs', 'boulders', 'north-lines'];

// ---- the LAS points of some classes (LAS 1.2 header, point format 1), every 25th, [x, y, z] ----
function lasPoints(file, classes) {
  const b = fs.readFileSync(file);
  const off = b.readUInt32LE(96), fmt = b.readUInt8(104), len = b.readUInt16LE(105), n = b.readUInt32LE(107);
  const sx = b.readDoubleLE(131), sy = b.readDoubleLE(139), sz = b.readDoubleLE(147);
  const ox = b.readDoubleLE(155), oy = b.readDoubleLE(163), oz = b.readDoubleLE(171);
  check(fmt <= 5, 'point format ' + fmt + ' has its class at byte 15');
  const res = {};
  for (const c of classes) res[c] = [];
  const seen = {};
  for (let k = 0; k < n; k++) {
    const p = off + k * len, c = b.readUInt8(p + 15) & 31;
    if (!(c in res)) continue;
    seen[c] = (seen[c] || 0) + 1;
    if (seen[c] % 25) continue;
    res[c].push([b.readInt32LE(p) * sx + ox, b.readInt32LE(p + 4) * sy + oy, b.readInt32LE(p + 8) * sz + oz]);
  }
  return res;
}
// lon/lat of CRS points by GDAL (not by isohyp)
function toWgs84(pts, epsg) {
  const r = spawnSync('gdaltransform', ['-s_srs', 'EPSG:' + epsg, '-t_srs', 'EPSG:4326', '-output_xy'],
    { input: pts.map(([x, y]) => x + ' ' + y).join('\n') + '\n', encoding: 'utf8' });
  check(r.status === 0, 'gdaltransform ran: ' + r.stderr);
  return r.stdout.trim().split('\n').map((l) => l.trim().split(/\s+/).map(Number));
}
// CRS points of lon/lat by GDAL
function toWgs84Inv(pts, epsg) {
  const r = spawnSync('gdaltransform', ['-s_srs', 'EPSG:4326', '-t_srs', 'EPSG:' + epsg, '-output_xy'],
    { input: pts.map(([x, y]) => x + ' ' + y).join('\n') + '\n', encoding: 'utf8', maxBuffer: 1 << 28 });
  check(r.status === 0, 'gdaltransform ran: ' + r.stderr);
  return r.stdout.trim().split('\n').map((l) => l.trim().split(/\s+/).map(Number));
}
// the distance of p to the segment a-b
function segDist([px, py], [ax, ay], [bx, by]) {
  const dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
  const t = l2 > 0 ? Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / l2)) : 0;
  return Math.hypot(px - ax - t * dx, py - ay - t * dy);
}
// point in a polygon with holes (even-odd over all rings)
function inRings(rings, [x, y]) {
  let inside = false;
  for (const ring of rings)
    for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
      const [xi, yi] = ring[i], [xj, yj] = ring[j];
      if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) inside = !inside;
    }
  return inside;
}
function inFeatures(fc, p) {
  return fc.features.some((f) => {
    const g = f.geometry;
    if (g.type === 'Polygon') return inRings(g.coordinates, p);
    if (g.type === 'MultiPolygon') return g.coordinates.some((poly) => inRings(poly, p));
    return false;
  });
}
function* coords(g) {
  if (g.type === 'Point') yield g.coordinates;
  else if (g.type === 'LineString') yield* g.coordinates;
  else if (g.type === 'Polygon' || g.type === 'MultiLineString') for (const r of g.coordinates) yield* r;
  else if (g.type === 'MultiPolygon') for (const p of g.coordinates) for (const r of p) yield* r;
}

// ---- the vector file: a pond on the steepest 40 m square clear of the lake and buildings ----
const omapText0 = fs.readFileSync(omap, 'utf8');
const epsg0 = Number((omapText0.match(/<projected_crs id="EPSG">[\s\S]*?<parameter>(\d+)<\/parameter>/) || [])[1]);
const omapDecl = Number((omapText0.match(/<georeferencing [^>]*declination="([-\d.]+)"/) || [])[1]);
check(epsg0 > 0 && Number.isFinite(omapDecl), `the demo's .omap: EPSG ${epsg0}, declination ${omapDecl}`);
const P = lasPoints(las, [2, 6, 9]);
const cellOf = new Map();
for (const [x, y, z] of P[2]) {
  const k = Math.floor(x / 10) + ',' + Math.floor(y / 10), c = cellOf.get(k) || { n: 0, z: 0 };
  c.n++, c.z += z;
  cellOf.set(k, c);
}
const xs = P[2].map((q) => q[0]), ys = P[2].map((q) => q[1]);
const minX = Math.min(...xs), maxX = Math.max(...xs), minY = Math.min(...ys), maxY = Math.max(...ys);
let pond = null;
for (let x0 = Math.ceil(minX / 10) * 10 + 40; x0 + 40 <= maxX - 40; x0 += 10)
  for (let y0 = Math.ceil(minY / 10) * 10 + 40; y0 + 40 <= maxY - 40; y0 += 10) {
    const near = [...P[6], ...P[9]].some(([x, y]) => x > x0 - 50 && x < x0 + 90 && y > y0 - 50 && y < y0 + 90);
    if (near) continue;
    let lo = Infinity, hi = -Infinity, ok = true;
    for (let i = 0; i < 4 && ok; i++)
      for (let j = 0; j < 4 && ok; j++) {
        const c = cellOf.get((x0 / 10 + i) + ',' + (y0 / 10 + j));
        if (!c) ok = false;
        else lo = Math.min(lo, c.z / c.n), hi = Math.max(hi, c.z / c.n);
      }
    if (ok && (!pond || hi - lo > pond.hi - pond.lo)) pond = { x0, y0, x1: x0 + 40, y1: y0 + 40, lo, hi };
  }
check(pond && pond.hi - pond.lo > 5, 'a pond on a slope of more than 5 m (a contour interval): ' + JSON.stringify(pond));
const cx = 0.5 * (minX + maxX), cy = 0.5 * (minY + maxY);
const vecXY = [[pond.x0, pond.y0], [pond.x1, pond.y0], [pond.x1, pond.y1], [pond.x0, pond.y1], // pond
  [minX + 10, cy - 60], [cx, cy - 50], [maxX - 10, cy - 40], // track
  [cx - 70, minY + 10], [cx - 60, cy], [cx - 50, maxY - 10]]; // path
const vecLL = toWgs84(vecXY, epsg0);
const node = (k) => `  <node id="${k + 1}" version="1" lat="${vecLL[k][1].toFixed(7)}" lon="${vecLL[k][0].toFixed(7)}"/>`;
const osm = path.join(tmp, 'layers.osm');
fs.writeFileSync(osm, ['<?xml version="1.0" encoding="UTF-8"?>', '<osm version="0.6" generator="tests/web/layers_test.mjs">',
  ...vecLL.map((_, k) => node(k)),
  '  <way id="101" version="1"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="1"/><tag k="natural" v="water"/></way>',
  '  <way id="102" version="1"><nd ref="5"/><nd ref="6"/><nd ref="7"/><tag k="highway" v="track"/></way>',
  '  <way id="103" version="1"><nd ref="8"/><nd ref="9"/><nd ref="10"/><tag k="highway" v="path"/></way>',
  '</osm>', ''].join('\n'));
const pondLL = [toWgs84([[pond.x0, pond.y0], [pond.x1, pond.y0], [pond.x1, pond.y1], [pond.x0, pond.y1], [pond.x0, pond.y0]], epsg0)];

// A square of side `size` px wholly inside an area of `code` (the page at `zoom` on it), or null:
// {x, y} its top-left corner in the page, lat its centre's latitude.
async function patternSquare(page, code, zoom, size) {
  return page.evaluate(async ({ code, zoom, size }) => {
    const { map, shownLayers } = window.isohyp;
    const polys = [];
    shownLayers.vegetation.eachLayer((l) => { if (l.feature.properties.code === code) polys.push(l); });
    polys.sort((a, b) => {
      const A = a.getBounds(), B = b.getBounds();
      return (B.getNorth() - B.getSouth()) * (B.getEast() - B.getWest()) - (A.getNorth() - A.getSouth()) * (A.getEast() - A.getWest());
    });
    const rect = map.getContainer().getBoundingClientRect();
    for (const l of polys.slice(0, 6)) {
      map.setView(l.getBounds().getCenter(), zoom, { animate: false });
      await new Promise((r) => setTimeout(r, 300));
      const el = l.getElement(), ctm = el.getScreenCTM().inverse(), bb = el.getBoundingClientRect();
      const inFill = (x, y) => el.isPointInFill(new DOMPoint(x, y).matrixTransform(ctm));
      for (let y = Math.max(bb.top, rect.top + 60); y + size < Math.min(bb.bottom, rect.bottom - 10); y += 8)
        for (let x = Math.max(bb.left, rect.left + 60); x + size < Math.min(bb.right, rect.right - 260); x += 8) {
          let ok = true;
          for (let i = 0; i <= 8 && ok; i++) for (let j = 0; j <= 8 && ok; j++) ok = inFill(x + i * size / 8, y + j * size / 8);
          if (ok) return { x: Math.round(x), y: Math.round(y), lat: map.containerPointToLatLng([x + size / 2 - rect.left, y + size / 2 - rect.top]).lat };
        }
    }
    return null;
  }, { code, zoom, size });
}
// The spacing (px) and turn (degrees clockwise from up) whose phase best gathers the ink
// pixels: stripes along the turned up, a square grid of dots on the turned axes; searched
// from 0.6 to 1.6 times spacing sp0 and 30 degrees either side of turn0. R: the length of the
// mean phase vector (1: every pixel at one phase).
function bestPattern(ink, sp0, turn0, kind) {
  let best = { R: -1 };
  for (let t = turn0 - 30; t <= turn0 + 30; t += 0.25) {
    const c = Math.cos(t * Math.PI / 180), s_ = Math.sin(t * Math.PI / 180);
    for (let sp = 0.6 * sp0; sp <= 1.6 * sp0; sp *= 1.01) {
      let ax = 0, ay = 0, bx = 0, by = 0;
      for (const [x, y] of ink) {
        const u = (x * c + y * s_) * 2 * Math.PI / sp; // across the stripes
        ax += Math.cos(u), ay += Math.sin(u);
        if (kind === 'dots') {
          const v = (-x * s_ + y * c) * 2 * Math.PI / sp; // along them
          bx += Math.cos(v), by += Math.sin(v);
        }
      }
      const Ru = Math.hypot(ax, ay) / ink.length, R = kind === 'dots' ? Math.min(Ru, Math.hypot(bx, by) / ink.length) : Ru;
      if (R > best.R) best = { R, sp, turn: t };
    }
  }
  return best;
}

const s = await startServer(isohyp, [las], out, ['--vector', osm]);
const T = auth(s), J = { ...T, 'Content-Type': 'application/json' };
const preview = async (body) => {
  const r = await request(s, 'POST', '/api/preview', { headers: J, body: JSON.stringify(body) });
  const ev = sseEvents(r.body), last = ev[ev.length - 1];
  check(last && last.event === 'result', 'a preview result: ' + (last ? last.event + ' ' + JSON.stringify(last.data).slice(0, 300) : r.status));
  return last ? last.data : {};
};
let browser = null;
try {
  // ---- options and styles ----
  let r = await request(s, 'GET', '/api/options', { headers: T });
  const opts = JSON.parse(r.body).options;
  check(opts.every((o) => typeof o.group === 'string' && o.group), 'every option has a group');
  const group = Object.fromEntries(opts.map((o) => [o.name, o.group]));
  check(group.interval === 'contours' && group.method === 'contours' && group['veg-cell'] === 'vegetation' &&
    group['water-min-area'] === 'water' && group['building-min-area'] === 'buildings' && group['cliff-small'] === 'cliffs' &&
    group['boulder-min'] === 'boulders' && group['north-lines'] === 'north-lines' && group.vector === 'vector' && group.res === 'map',
  'groups: ' + JSON.stringify(group));
  for (const L of LAYERS) check(opts.some((o) => o.group === L), 'the layer ' + L + ' has its options');
  r = await request(s, 'GET', '/api/styles', { headers: T });
  const styles = JSON.parse(r.body);
  const omapText = fs.readFileSync(omap, 'utf8');
  let compared = 0;
  for (const ink of styles.inks) {
    const m = omapText.match(new RegExp('<color [^>]*name="' + ink.name.replace(/[.*+?^${}()|[\]\\]/g, '\\$&') + '"[^>]*>.*?<rgb [^>]*r="([\\d.]+)" g="([\\d.]+)" b="([\\d.]+)"'));
    if (!m) continue;
    compared++;
    const hex = '#' + [m[1], m[2], m[3]].map((v) => Math.round(255 * Number(v)).toString(16).padStart(2, '0')).join('');
    const d = [1, 3, 5].map((i) => Math.abs(parseInt(hex.slice(i, i + 2), 16) - parseInt(ink.rgb.slice(i, i + 2), 16)));
    check(Math.max(...d) <= 1, `ink ${ink.name}: ${ink.rgb}, the .omap's ${hex}`);
  }
  check(compared >= 6, 'inks compared with the .omap: ' + compared);
  const st = Object.fromEntries(styles.styles.map((x) => [x.code, x]));
  for (const code of ['301', '401', '405', '406', '521', '201', '202', '204', '601'])
    check(st[code] && st[code].parts.length > 0, 'a style for ' + code);
  // the symbols' factor at each scale (ISOM 2017-2: 1:10000 at 150 % of 1:15000), which the
  // page takes from here rather than from a copy of its own
  const factor = Object.fromEntries((styles.scales || []).map((x) => [x.scale, x.factor]));
  check(factor[15000] === 1 && factor[10000] === 1.5, 'the scales of /api/styles: ' + JSON.stringify(styles.scales));
  for (const code of ['407', '409', '402', '404']) {
    const pat = (st[code] ? st[code].parts : []).find((q) => q.kind === 'stripes' || q.kind === 'dots');
    check(pat && pat.turn_deg === (pat.kind === 'dots' ? 45 : 0), `${code}: a pattern turned ${pat && pat.turn_deg} deg`);
  }

  // ---- a preview with the layers ----
  r = await request(s, 'GET', '/api/files', { headers: T });
  const file = JSON.parse(r.body).files[0];
  const epsg = file.crs.epsg;
  const t0 = Date.now();
  const d = await preview({ file: 0, tile: [1, 1], options: {}, layers: true });
  console.log(`preview with layers: ${Date.now() - t0} ms, ${JSON.stringify(d.stats && d.stats.layer_features)}, ms ${JSON.stringify(d.stats && d.stats.ms)}`);
  check(d.layers && !d.layers_error, 'layers sent: ' + d.layers_error);
  const layers = d.layers || {};
  for (const L of LAYERS) check(layers[L] && layers[L].type === 'FeatureCollection' && Array.isArray(layers[L].features), 'layer ' + L);
  const codes = (L) => new Set((layers[L] ? layers[L].features : []).map((f) => f.properties.code));
  const veg = codes('vegetation');
  check([...veg].every((c) => /^40\d|^410$/.test(c)) && veg.size >= 5, 'vegetation of several classes: ' + [...veg]);
  check(codes('water').has('301'), 'water: 301');
  check(codes('buildings').has('521'), 'buildings: 521');
  check(codes('cliffs').has('201') && codes('cliffs').has('202'), 'cliffs 201 and 202 (the planted 3 m and 1.5 m drops): ' + [...codes('cliffs')]);
  check(codes('boulders').has('204'), 'boulders: 204');
  check(codes('north-lines').has('601'), 'north lines: 601');
  check(codes('vector').has('504') && codes('vector').has('506'), 'the vector layer: the track (504) and the path (506): ' + [...codes('vector')]);
  const pondXY = [[pond.x0, pond.y0], [pond.x1, pond.y0], [pond.x1, pond.y1], [pond.x0, pond.y1]];
  const onPond = (f) => toWgs84Inv([...coords(f.geometry)], epsg).every((q) =>
    pondXY.some((a, i) => segDist(q, a, pondXY[(i + 1) % 4]) < 0.5));
  const pondIn = (layers.water || { features: [] }).features.filter(onPond);
  check(pondIn.length === 1, 'the vector pond in the water layer: ' + pondIn.length);
  check(d.layers_dem_reused === true, 'the layers made on the preview\'s DEM window: ' + d.layers_dem_reused);
  // ---- no contours in water, as the map ----
  const cell = d.res_m || 1;
  const ll2xy = (pts) => toWgs84Inv(pts, epsg);
  const cv = [];
  for (const f of d.contours.features) for (const q of f.geometry.coordinates) cv.push([q[0], q[1], f.properties.level]);
  const cxy = ll2xy(cv);
  const deep = (xy, poly) => { // inside the CRS polygon by more than a DEM cell
    if (!inRings([poly], xy)) return false;
    for (let i = 0, j = poly.length - 1; i < poly.length; j = i++)
      if (segDist(xy, poly[j], poly[i]) <= 1.5 * cell) return false;
    return true;
  };
  const inPond = cxy.filter((q) => deep(q, pondXY)).length;
  const besidePond = cxy.filter((q, k) => !inRings([pondXY], q) && q[0] > pond.x0 - 15 && q[0] < pond.x1 + 15 &&
    q[1] > pond.y0 - 15 && q[1] < pond.y1 + 15 && cv[k][2] > pond.lo && cv[k][2] < pond.hi).length;
  console.log(`contour vertices inside the pond: ${inPond}; beside it at the levels its ground spans: ${besidePond}`);
  check(inPond === 0 && besidePond > 0, `no contour inside the vector pond (${inPond} vertices), contours of its levels beside it (${besidePond})`);
  const lakeRings = [];
  for (const f of layers.water.features)
    if (!pondIn.includes(f)) for (const poly of f.geometry.type === 'Polygon' ? [f.geometry.coordinates] : f.geometry.coordinates)
      lakeRings.push(poly.map((r) => ll2xy(r)));
  const inLake = cxy.filter((q) => lakeRings.some((rings) => deep(q, rings[0]) && !rings.slice(1).some((h) => inRings([h], q)))).length;
  check(lakeRings.length > 0 && inLake === 0, `no contour inside the lidar's water: ${inLake} vertices in ${lakeRings.length} areas`);
  const [[s0, w0], [n0, e0]] = d.hillshade.bounds;
  let outside = 0, total = 0;
  for (const L of LAYERS) for (const f of (layers[L] || { features: [] }).features)
    for (const [x, y] of coords(f.geometry)) {
      total++;
      if (!(x >= w0 - 1e-5 && x <= e0 + 1e-5 && y >= s0 - 1e-5 && y <= n0 + 1e-5)) outside++;
    }
  check(total > 0 && outside === 0, `every vertex inside the tiles: ${outside} of ${total} outside`);
  // the planted truth carried by the points
  const pts = lasPoints(las, [6, 9]);
  for (const [cls, L, min] of [[9, 'water', 0.9], [6, 'buildings', 0.8]]) {
    const ll = toWgs84(pts[cls], epsg).filter(([x, y]) => x > w0 && x < e0 && y > s0 && y < n0);
    const hit = ll.filter((p) => inFeatures(layers[L] || { features: [] }, p)).length;
    console.log(`class ${cls} returns inside the ${L} layer: ${hit} of ${ll.length}`);
    check(ll.length > 20 && hit >= min * ll.length, `class ${cls} returns inside the ${L} layer: ${hit} of ${ll.length}`);
  }
  // ---- the cache: a contour option alone reuses the layers, a layer option does not ----
  const d2 = await preview({ file: 0, tile: [1, 1], options: { interval: 2.5 }, layers: true });
  check(d2.layers_cached === true && JSON.stringify(d2.layers) === JSON.stringify(d.layers), 'interval 2.5: the layers reused');
  const d3 = await preview({ file: 0, tile: [1, 1], options: { 'water-min-area': 5000 }, layers: true });
  check(d3.layers_cached === false && d3.layers && d3.layers.water.features.length === 1 && onPond(d3.layers.water.features[0]) &&
    d3.layers.vegetation.features.length > 0,
    'water-min-area 5000 m² (the lake is about 1700 m²): the layers made again, without the lake (the vector pond stays)');
  const d4 = await preview({ file: 0, tile: [1, 1], options: {} });
  check(d4.layers === null && d4.pending.includes('veg-cell') && d4.pending.includes('water') && !d.pending.includes('veg-cell') &&
    d.applied.includes('cliff-small'), 'without layers: null, and their options pending');

  // ---- the command line, round trip through `isohyp map` ----
  const chosen = { interval: 2.5, scale: '10000', 'veg-cell': 3, 'veg-green-1': 0.2, water: true, 'water-min-area': 100,
    'building-min-area': 80, 'cliff-small': 1.3, 'cliff-min-length': 12, 'boulder-min': 1.2, 'north-lines': false, templates: false };
  r = await request(s, 'POST', '/api/command', { headers: J, body: JSON.stringify({ options: chosen }) });
  const command = JSON.parse(r.body).command || '';
  console.log('command: ' + command);
  const words = command.split(/\s+/);
  for (const k of Object.keys(chosen)) {
    if (k === 'water') continue; // the default: left out
    check(words.includes('--' + k) || words.some((w) => w.startsWith('--' + k + '=')), 'the command has --' + k);
  }
  check(!words.includes('--water'), 'an option at its default is left out');
  check(words[0] === 'isohyp' && words[1] === 'map' && words.includes('-o'), 'an isohyp map line');
  const args = words.slice(1);
  const rt = path.join(tmp, 'roundtrip.omap'), rtj = path.join(tmp, 'roundtrip.geojson');
  args[args.indexOf('-o') + 1] = rt;
  args.push('--geojson', rtj);
  const run = spawnSync(isohyp, args, { encoding: 'utf8', timeout: 120000 });
  check(run.status === 0 && fs.existsSync(rt), `isohyp ${args.join(' ')}: exit ${run.status} ${run.stderr}`);
  check(words.includes('--vector'), 'the command names the server\'s vector file');
  // the map's own contours (its GeoJSON in the file's CRS) in the pond: none either
  if (fs.existsSync(rtj)) {
    const gj = JSON.parse(fs.readFileSync(rtj, 'utf8'));
    let inMap = 0, lines = 0;
    for (const f of gj.features)
      if (/^10[123]$/.test(String(f.properties.code)) && f.geometry) {
        lines++;
        for (const q of coords(f.geometry)) if (inRings([pondXY], q) &&
          !pondXY.some((a, i) => segDist(q, a, pondXY[(i + 1) % 4]) <= 1.5 * cell)) inMap++;
      }
    check(lines > 0 && inMap === 0, `isohyp map: no contour inside the pond either (${inMap} vertices of ${lines} lines)`);
  }

  // ---- the page ----
  let chromium = null;
  try { ({ chromium } = await import('playwright-core')); } catch { chromium = null; }
  if (!chromium || !chromiumPath || !fs.existsSync(chromiumPath)) {
    if (process.env.CI === 'true') check(false, 'CI=true: Chromium and playwright-core are needed for the page checks');
    else console.log('note: no Chromium or playwright-core: the page checks were skipped');
  } else {
    browser = await chromium.launch({ executablePath: chromiumPath, headless: true,
      args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--no-first-run', '--disable-dev-shm-usage'] });
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    await page.route('**/*', (route) => {
      const u = new URL(route.request().url());
      return u.protocol === 'data:' || (u.hostname === '127.0.0.1' && Number(u.port) === s.port) ? route.continue() : route.abort();
    });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(s.url + '&bg=plain');
    await page.waitForSelector('body[data-ready="1"]', { timeout: 15000 });
    const groups = await page.$$eval('#params fieldset.group', (fs_) => fs_.map((f) => f.dataset.group));
    check(['contours', 'map', 'vegetation', 'water', 'buildings', 'cliffs', 'boulders', 'north-lines'].every((g) => groups.includes(g)),
      'a fieldset per group: ' + groups);
    check(await page.$('#params fieldset[data-group=vegetation] #opt-veg-cell') !== null &&
      await page.$('#params fieldset[data-group=contours] #opt-interval') !== null, 'each option in its group');
    await page.evaluate(async () => { await window.isohyp.chooseFile(0); window.isohyp.chooseTile(1, 1); });
    await page.waitForSelector('body[data-preview="done"]', { timeout: 60000 });
    const labels = await page.$$eval('.leaflet-control-layers-overlays label', (ls) => ls.map((l) => ({
      text: l.textContent.trim(), on: l.querySelector('input[type=checkbox]').checked })));
    for (const name of ['Hillshade', 'Contours', 'Vegetation', 'Water', 'Buildings', 'Vector data', 'Cliffs', 'Boulders', 'North lines'])
      check(labels.some((l) => l.text.startsWith(name) && l.on), 'a ticked toggle ' + name + ': ' + JSON.stringify(labels));
    const water = () => page.$$eval('path.isom-301', (p) => p.length);
    check(await water() > 0, '301 areas drawn');
    const fill = await page.$eval('path.isom-301', (p) => p.getAttribute('fill'));
    check(fill === (st['301'].parts.find((q) => q.kind === 'fill') || {}).rgb, '301 filled in its ISOM ink: ' + fill);
    const toggle = async () => page.evaluate(() => {
      const l = [...document.querySelectorAll('.leaflet-control-layers-overlays label')].find((x) => x.textContent.trim().startsWith('Water'));
      l.querySelector('input').click();
    });
    await toggle();
    check(await water() === 0, 'Water unticked: no 301 areas');
    check(await page.$$eval('path.isom-521', (p) => p.length) > 0, 'the buildings stay');
    await toggle();
    check(await water() > 0, 'Water ticked again: the 301 areas are back');
    check(await page.$('#score table') !== null, 'the score box stays');
    await page.screenshot({ path: path.join(tmp, 'layers.png') });
    // ---- the area patterns, in pixels ----
    check(Math.abs(d.layers_declination - omapDecl) < 0.05, `the layers' declination ${d.layers_declination}, the demo .omap's ${omapDecl}`);
    await page.evaluate(() => { // the vegetation alone, over the plain background
      for (const l of document.querySelectorAll('.leaflet-control-layers-overlays label'))
        if (!l.textContent.trim().startsWith('Vegetation') && l.querySelector('input').checked) l.querySelector('input').click();
    });
    const present = new Set(layers.vegetation.features.map((f) => f.properties.code));
    let striped = 0, dotted = 0;
    for (const code of ['409', '407', '402', '404']) {
      if (!present.has(code)) { console.log('note: no ' + code + ' area in the demo preview'); continue; }
      const pat = st[code].parts.find((q) => q.kind === 'stripes' || q.kind === 'dots');
      const sq = await patternSquare(page, code, 18, 96);
      if (!sq) { console.log('note: no ' + code + ' area holds a 96 px square at zoom 18'); continue; }
      const img = await page.screenshot({ clip: { x: sq.x, y: sq.y, width: 96, height: 96 } });
      fs.writeFileSync(path.join(tmp, 'pattern-' + code + '.png'), img);
      await page.screenshot({ path: path.join(tmp, 'pattern-' + code + '-page.png') });
      const px = await page.evaluate(async (b64) => {
        const im = new Image();
        im.src = 'data:image/png;base64,' + b64;
        await im.decode();
        const cv = document.createElement('canvas');
        cv.width = im.width, cv.height = im.height;
        const g = cv.getContext('2d');
        g.drawImage(im, 0, 0);
        return Array.from(g.getImageData(0, 0, im.width, im.height).data);
      }, img.toString('base64'));
      // Web Mercator metres per pixel at the square's latitude, and 15 m a mm of the symbols
      const mpp = 2 * Math.PI * 6378137 * Math.cos(sq.lat * Math.PI / 180) / (256 * 2 ** 18);
      // ISOM 2017-2: dots in a grid turned 45 deg from magnetic north, stripes along it; the
      // served style must say so (/api/styles turn_deg, the page's and the picture's one source)
      check(pat.turn_deg === (pat.kind === 'dots' ? 45 : 0), `${code}: the style's turn_deg ${pat.turn_deg}`);
      const spPx = pat.spacing * 15 / mpp, turn = d.layers_declination + (pat.kind === 'dots' ? 45 : 0);
      const ink = [];
      for (let y = 0; y < 96; y++)
        for (let x = 0; x < 96; x++) {
          const [r, g, b] = px.slice(4 * (y * 96 + x), 4 * (y * 96 + x) + 3);
          if (pat.kind === 'stripes' ? g - r > 100 : b > 215 && r > 215) ink.push([x, y]);
        }
      const fit = bestPattern(ink, spPx, turn, pat.kind);
      console.log(`${code} ${pat.kind}: ${ink.length} ink pixels of ${96 * 96}; style ${spPx.toFixed(1)} px at ${turn.toFixed(2)} deg, ` +
        `best fit ${fit.sp.toFixed(1)} px at ${fit.turn.toFixed(2)} deg (R ${fit.R.toFixed(2)})`);
      check(ink.length > 200 && fit.R > 0.5 && Math.abs(fit.sp / spPx - 1) < 0.06 && Math.abs(fit.turn - turn) < 2,
        `${code}: ${pat.kind} of the style's spacing and angle`);
      if (pat.kind === 'stripes') striped++;
      else dotted++;
    }
    check(striped >= 1, 'an undergrowth area drawn as stripes: ' + striped);
    if (process.env.CI === 'true' || dotted) check(dotted >= 1, 'an open area with scattered trees drawn as dots: ' + dotted);
    check(errors.length === 0, 'no page errors: ' + errors.join('; '));
  }
} catch (e) {
  check(false, 'exception: ' + (e && e.stack));
} finally {
  if (browser) await browser.close();
  await stopServer(s);
}
process.exit(summary());
