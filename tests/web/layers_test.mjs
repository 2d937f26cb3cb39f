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
//   Page     (headless Chromium, when CHROMIUM and playwright-core are there) the
//            parameter form has a fieldset per group, the layer list a checkbox per layer,
//            and unticking Water removes the 301 areas from the map, ticking it brings
//            them back; the score box stays
// Usage: node layers_test.mjs ISOHYP DEMO_LAS DEMO_OMAP TMPDIR [CHROMIUM]
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { check, summary, startServer, stopServer, request, auth, sseEvents } from './common.mjs';

const [isohyp, las, omap, tmp, chromiumPath] = process.argv.slice(2);
const out = path.join(tmp, 'out');
fs.mkdirSync(out, { recursive: true });
const LAYERS = ['vegetation', 'water', 'buildings', 'vector', 'cliffs', 'boulders', 'north-lines'];

// ---- the LAS points of classes 6 and 9 (LAS 1.2 header, point format 1), every 25th ----
function lasPoints(file, classes) {
  const b = fs.readFileSync(file);
  const off = b.readUInt32LE(96), fmt = b.readUInt8(104), len = b.readUInt16LE(105), n = b.readUInt32LE(107);
  const sx = b.readDoubleLE(131), sy = b.readDoubleLE(139), ox = b.readDoubleLE(155), oy = b.readDoubleLE(163);
  check(fmt <= 5, 'point format ' + fmt + ' has its class at byte 15');
  const res = {};
  for (const c of classes) res[c] = [];
  const seen = {};
  for (let k = 0; k < n; k++) {
    const p = off + k * len, c = b.readUInt8(p + 15) & 31;
    if (!(c in res)) continue;
    seen[c] = (seen[c] || 0) + 1;
    if (seen[c] % 25) continue;
    res[c].push([b.readInt32LE(p) * sx + ox, b.readInt32LE(p + 4) * sy + oy]);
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

const s = await startServer(isohyp, [las], out);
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
  check(layers.vector && layers.vector.features.length === 0, 'no vector data: an empty layer');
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
  check(d3.layers_cached === false && d3.layers && d3.layers.water.features.length === 0 && d3.layers.vegetation.features.length > 0,
    'water-min-area 5000 m² (the lake is about 1700 m²): the layers made again, without the lake');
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
  const rt = path.join(tmp, 'roundtrip.omap');
  args[args.indexOf('-o') + 1] = rt;
  const run = spawnSync(isohyp, args, { encoding: 'utf8', timeout: 120000 });
  check(run.status === 0 && fs.existsSync(rt), `isohyp ${args.join(' ')}: exit ${run.status} ${run.stderr}`);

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
    check(errors.length === 0, 'no page errors: ' + errors.join('; '));
  }
} catch (e) {
  check(false, 'exception: ' + (e && e.stack));
} finally {
  if (browser) await browser.close();
  await stopServer(s);
}
process.exit(summary());
