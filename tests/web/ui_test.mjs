// tests/web/ui_test.mjs: the web app of `isohyp serve` in a real browser (Debian's
// Chromium, headless, driven by playwright-core), on the shared DTM and lidar files, with
// the plain background (offline: every request that leaves the loopback is aborted).
// It walks the steps and saves a screenshot of each to SHOTS/:
//   Files      one row per input; each file's red rectangle lies where GDAL puts the file:
//              the DTM's where `gdalinfo -json` says (wgs84Extent), the lidar files' where
//              `gdaltransform` puts their header corners (EXPECTED, computed by the shell
//              script), checked on screen against Leaflet's own projection of those corners;
//              a copy of a lidar file without its CRS records is flagged, and once EPSG:26910
//              is typed in, its rectangle matches the original's
//   Area       a polygon drawn by clicking is saved by the server (GET /api/area)
//   Test tile  clicking the DTM, then a tile, selects that tile and its neighbours
//   Parameters the equivalent command follows the form
//   Preview    contours over the hillshade; changing the interval changes the number of
//              contour features (and the brown line pixels on screen) and the score
//              S_λ in the corner (which shows S = mse + λ·energy of the result); the
//              "compare" toggle draws a second method dashed and shows both scores
//   Generate   the map of the DTM inside the drawn area: progress, the files written,
//              under --out (the shell script then opens the .omap in OpenOrienteering
//              Mapper, ../shared/tools/mapper/check_omap.sh)
//   Bad input  a parameter out of range, an area drawn outside the data, a file that
//              became unreadable after the server started: a clear message on the page
//              each time, the server keeps serving, nothing half-written under --out
// Usage: node ui_test.mjs ISOHYP SHARED TMPDIR SHOTS EXPECTED.json
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { check, summary, startServer, stopServer } from './common.mjs';

const [isohyp, shared, tmp, shots, expectedPath] = process.argv.slice(2);
const expected = JSON.parse(fs.readFileSync(expectedPath, 'utf8'));
fs.mkdirSync(shots, { recursive: true });
const lidar = path.join(shared, 'data/lidar');
const inputs = [path.join(shared, 'data/dem/alsroads_j5gr_dtm_north.tif'),
  path.join(lidar, 'lidR_Topography.laz'), path.join(lidar, 'lasR_bcts_1.laz'),
  path.join(lidar, 'lasR_bcts_2.laz'), path.join(lidar, 'lazperf_point10.las'), expected.nocrs.path,
  path.join(tmp, 'broken.laz')];
// a file that is fine when the server starts and unreadable afterwards
fs.copyFileSync(path.join(lidar, 'lasR_bcts_2.laz'), path.join(tmp, 'broken.laz'));
const outDir = path.join(tmp, 'out');

const s = await startServer(isohyp, inputs, outDir);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--no-first-run', '--disable-dev-shm-usage'],
});
let s3 = null; // the server of the file named with markup
const shot = (page, name) => page.screenshot({ path: path.join(shots, name + '.png') });
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const outside = [];
  await page.route('**/*', (route) => {
    const u = new URL(route.request().url());
    if (u.protocol === 'data:' || (u.hostname === '127.0.0.1' && Number(u.port) === s.port)) return route.continue();
    outside.push(u.href);
    return route.abort();
  });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(s.url + '&bg=plain');
  await page.waitForSelector('body[data-ready="1"]', { timeout: 15000 });

  // ---- Files ----
  const rows = await page.$$eval('#files tbody tr', (trs) => trs.map((tr) => tr.textContent));
  check(rows.length === inputs.length, `one row per input: ${rows.length}`);
  check(rows[0].includes('alsroads_j5gr_dtm_north.tif') && rows[0].includes('EPSG:2948'), 'the DTM row names EPSG:2948');
  check(rows[1].includes('73,403'), 'lidR_Topography: 73,403 points (MANIFEST)');
  check(rows[5].includes('no CRS'), 'the CRS-less copy is flagged');
  check(await page.$('#files tbody tr:nth-child(6) input.epsg') !== null, 'with an EPSG input');
  check((await page.$$('#files tbody tr .badge')).length === 1, 'only that one is flagged');

  // On screen: the rectangle of file `id` vs the expected corners projected by Leaflet.
  async function placement(id, lonlat) {
    return page.evaluate(([id, pts]) => {
      const m = window.isohyp.map, box = m.getContainer().getBoundingClientRect();
      const p = pts.map(([lon, lat]) => m.latLngToContainerPoint([lat, lon]));
      const want = { x0: Math.min(...p.map((q) => q.x)) + box.left, x1: Math.max(...p.map((q) => q.x)) + box.left,
        y0: Math.min(...p.map((q) => q.y)) + box.top, y1: Math.max(...p.map((q) => q.y)) + box.top };
      const el = document.querySelector('path.file-' + id);
      if (!el) return null;
      const r = el.getBoundingClientRect();
      return { want, got: { x0: r.left, x1: r.right, y0: r.top, y1: r.bottom } };
    }, [id, lonlat]);
  }
  async function checkPlacement(id, lonlat, what, zoomTo) {
    if (zoomTo) {
      await page.evaluate(([pts]) => {
        const m = window.isohyp.map;
        m.fitBounds(pts.map(([lon, lat]) => [lat, lon]), { padding: [80, 80], animate: false });
      }, [lonlat]);
      await page.waitForTimeout(150);
    }
    const pl = await placement(id, lonlat);
    if (!check(pl, what + ': rectangle drawn')) return;
    const d = Math.max(...['x0', 'x1', 'y0', 'y1'].map((k) => Math.abs(pl.want[k] - pl.got[k])));
    // getBoundingClientRect of an SVG path leaves its stroke out: the geometry alone
    check(d <= 1, `${what}: on screen within ${d.toFixed(2)} px of the expected corners`);
    console.log(`${what}: rectangle within ${d.toFixed(2)} px of where GDAL puts the corners`);
    return pl;
  }
  const files = await page.evaluate(() => window.isohyp.state.files);
  const bbox = (ring) => [Math.min(...ring.map((p) => p[0])), Math.min(...ring.map((p) => p[1])),
    Math.max(...ring.map((p) => p[0])), Math.max(...ring.map((p) => p[1]))];
  // API numbers against GDAL's: the DTM's densified boundary has the bounds of gdalinfo's corners
  const dtmBox = bbox(files[0].boundary.coordinates[0]), gdalBox = bbox(expected.dtm);
  check(dtmBox.every((v, k) => Math.abs(v - gdalBox[k]) < 2e-6), `DTM bounds ${dtmBox} vs gdalinfo ${gdalBox}`);
  for (const [k, name] of [[1, 'lidR_Topography.laz'], [4, 'lazperf_point10.las']]) {
    const b = bbox(files[k].boundary.coordinates[0]), e = bbox(expected[name]);
    check(b.every((v, i) => Math.abs(v - e[i]) < 2e-6), `${name} bounds ${b} vs gdaltransform ${e}`);
  }
  await shot(page, '1-files');
  await checkPlacement(0, expected.dtm, 'DTM', true);
  await checkPlacement(1, expected['lidR_Topography.laz'], 'lidR_Topography', true);
  await checkPlacement(4, expected['lazperf_point10.las'], 'lazperf_point10', true);
  await shot(page, '1-files-lazperf');

  // the CRS-less copy: no rectangle until its CRS is set
  check(await page.$('path.file-5') === null, 'no rectangle for the file without a CRS');
  await page.fill('#files tbody tr:nth-child(6) input.epsg', '26910');
  await page.click('#files tbody tr:nth-child(6) button.set-crs');
  await page.waitForSelector('path.file-5', { timeout: 5000 });
  const after = await page.evaluate(() => window.isohyp.state.files[5]);
  check(!after.crs_missing && after.crs.epsg === 26910 && after.crs.source === 'user', 'EPSG:26910 set');
  const b5 = bbox(after.boundary.coordinates[0]), b4 = bbox(files[4].boundary.coordinates[0]);
  check(b5.every((v, i) => Math.abs(v - b4[i]) < 1e-9), 'its rectangle is the original file\'s');
  await checkPlacement(5, expected['lazperf_point10.las'], 'the copy with its CRS set', false);
  await shot(page, '1-files-crs-set');

  // ---- Background ----
  await page.click('#steps button[data-step=background]');
  check(await page.isChecked('input[name=bg][value=plain]'), 'plain background selected');
  check(await page.$$eval('.leaflet-tile', (t) => t.length) === 0, 'no tiles requested with the plain background');
  await page.evaluate(() => window.isohyp.map.fitBounds(window.isohyp.fileLayers.getLayers()[0].getBounds(), { animate: false }));
  await shot(page, '2-background');

  // ---- Area: click 4 corners inside the DTM ----
  await page.click('#steps button[data-step=area]');
  await page.click('#area-draw');
  const box = await page.$eval('#map', (m) => { const r = m.getBoundingClientRect(); return { x: r.left, y: r.top, w: r.width, h: r.height }; });
  const cx = box.x + box.w / 2, cy = box.y + box.h / 2, d = Math.min(box.w, box.h) * 0.25;
  const corners = [[cx - d, cy - d], [cx + d, cy - d * 0.8], [cx + d * 0.9, cy + d], [cx - d * 1.1, cy + d * 0.9]]
    .map(([x, y]) => [Math.round(x), Math.round(y)]); // whole pixels, as mouse events have
  for (const [x, y] of corners) { await page.mouse.click(x, y); await page.waitForTimeout(60); }
  await page.click('#area-finish');
  await page.waitForSelector('path.area-polygon', { timeout: 5000 });
  const area = await page.evaluate(async (t) => (await fetch('/api/area', { headers: { Authorization: 'Bearer ' + t } })).json(), s.token);
  const ring = area && area.geometry && area.geometry.coordinates[0];
  check(ring && ring.length === 5, 'the area polygon has the 4 corners clicked (+ closing)');
  // the saved corners, projected back to the screen, are where the mouse clicked
  const back = ring ? await page.evaluate(([r, b]) => r.map(([lon, lat]) => {
    const p = window.isohyp.map.latLngToContainerPoint([lat, lon]); return [p.x + b.x, p.y + b.y];
  }), [ring, box]) : [];
  const dpx = corners.map(([x, y], k) => back[k] ? Math.hypot(x - back[k][0], y - back[k][1]) : 1e9);
  check(dpx.every((v) => v <= 0.5), 'at the places clicked: ' + dpx.map((v) => v.toFixed(2)).join(' ') + ' px');
  check(fs.existsSync(path.join(tmp, 'out', 'area.geojson')), 'saved to --out/area.geojson');
  await shot(page, '3-area');

  // ---- Test tile: the DTM, then its tile 2,2 ----
  await page.click('#steps button[data-step=files]');
  await page.click('#files tbody tr:nth-child(1)');
  await page.waitForFunction(() => document.querySelectorAll('path.tile').length === 25, null, { timeout: 5000 });
  check(await page.$$eval('path.tile', (t) => t.length) === 25, 'the DTM has 5 x 5 tiles of 200 m');
  const tileCentre = await page.evaluate(() => {
    let c = null;
    window.isohyp.tileLayers.eachLayer((g) => g.eachLayer((l) => {
      if (l.feature.properties.i === 2 && l.feature.properties.j === 2) c = l.getBounds().getCenter();
    }));
    const m = window.isohyp.map, p = m.latLngToContainerPoint(c), b = m.getContainer().getBoundingClientRect();
    return { x: p.x + b.left, y: p.y + b.top };
  });
  await page.mouse.click(tileCentre.x, tileCentre.y);
  await page.waitForFunction(() => window.isohyp.state.tile && window.isohyp.state.tile.join() === '2,2', null, { timeout: 5000 });
  check(true, 'tile 2,2 chosen by clicking it');
  const styles = await page.evaluate(() => {
    const out = {};
    window.isohyp.tileLayers.eachLayer((g) => g.eachLayer((l) => { out[l.feature.properties.i + ',' + l.feature.properties.j] = l.options.color; }));
    return out;
  });
  const nbrs = Object.entries(styles).filter(([, c]) => c === '#42a5f5').map(([k]) => k).sort();
  check(styles['2,2'] === '#1565c0' && nbrs.join(' ') === '1,1 1,2 1,3 2,1 2,3 3,1 3,2 3,3', 'the tile and its 8 neighbours highlighted: ' + nbrs);
  await page.waitForSelector('body[data-preview="done"]', { timeout: 20000 });
  await shot(page, '4-tile');

  // ---- Parameters ----
  await page.click('#steps button[data-step=params]');
  const cmd0 = await page.textContent('#command');
  check(cmd0.startsWith('isohyp map ') && !cmd0.includes('--interval'), 'command with the defaults');
  check(await page.inputValue('#opt-res') === 'auto', 'the DEM resolution shows auto (from the density)');
  async function setInterval(v) {
    const before = await page.evaluate(() => window.isohyp.state.previewCount);
    const same = Number(await page.inputValue('#opt-interval')) === v;
    await page.fill('#opt-interval', String(v));
    await page.dispatchEvent('#opt-interval', 'change');
    if (!same) await page.waitForFunction((b) => window.isohyp.state.previewCount > b, before, { timeout: 5000 });
    await page.waitForFunction((v) => document.body.dataset.preview === 'done' && window.isohyp.state.lastResult && window.isohyp.state.lastResult.interval === v, v, { timeout: 20000 });
    return page.evaluate(() => window.isohyp.state.lastResult.stats.features);
  }
  const n5 = await setInterval(5);
  const sc5 = await page.evaluate(() => window.isohyp.state.lastResult.score);
  await page.selectOption('#opt-method', 'raw');
  await page.waitForFunction(() => window.isohyp.state.lastResult && window.isohyp.state.lastResult.method === 'raw' && document.body.dataset.preview === 'done', null, { timeout: 20000 });
  const nRaw = await page.evaluate(() => window.isohyp.state.lastResult.stats.features);
  check(nRaw !== n5, `raw (${nRaw} contours) differs from smooth (${n5})`);
  await page.selectOption('#opt-method', 'smooth');
  const n2 = await setInterval(2.5);
  const cmd1 = await page.textContent('#command');
  check(cmd1.includes('--interval 2.5'), 'the command follows the form: ' + cmd1.slice(-40));
  await shot(page, '5-parameters');

  // ---- Preview ----
  await page.click('#steps button[data-step=preview]');
  check(n2 > n5 * 1.5, `interval 2.5 m gives more contours (${n2}) than 5 m (${n5})`);
  console.log(`contour features: ${n5} at 5 m (smooth), ${nRaw} at 5 m (raw), ${n2} at 2.5 m (smooth)`);
  const shown = await page.$$eval('path.contour', (p) => p.length);
  check(shown === n2, `the map shows the ${n2} contours: ${shown}`);
  const idx = await page.$$eval('path.contour.index', (p) => p.map((e) => parseFloat(e.getAttribute('stroke-width'))));
  const thin = await page.$$eval('path.contour:not(.index)', (p) => p.map((e) => parseFloat(e.getAttribute('stroke-width'))));
  check(idx.length > 0 && idx.every((w) => w > 2) && thin.every((w) => w < 1.5), 'index contours drawn thicker');
  check(await page.$('img.hillshade') !== null, 'the hillshade is under the contours');
  // the score corner: the result's S_λ, mse and energy, S = mse + λ·energy
  const sc25 = await page.evaluate(() => window.isohyp.state.lastResult.score);
  const shownS = Number(await page.getAttribute('#score tr.score-S td', 'data-value'));
  check(sc25 && shownS === sc25.S && Math.abs(sc25.S - (sc25.mse + sc25.lambda * sc25.energy)) <= 1e-9 * sc25.S,
    `the corner shows S_λ = ${shownS} = mse + λ·energy`);
  const shownOff = await page.getAttribute('#score tr.score-off_quarter td', 'data-value');
  check(sc25 && shownOff === String(sc25.off_quarter) && sc25.off_quarter >= 0 && sc25.off_quarter <= 1,
    `the corner shows the share of vertices off by > I/4: ${shownOff}`);
  check(sc25 && sc25.S !== sc5.S, `the score follows the interval: S ${sc5.S} at 5 m, ${sc25.S} at 2.5 m`);
  console.log(`score S_λ: ${sc5.S} at 5 m, ${sc25.S} at 2.5 m (smooth)`);
  // the heaviest lines: listed under the score, a click highlights that feature on the map
  const tops = await page.$$eval('#score ol.top-lines li', (l) => l.map((e) => Number(e.dataset.feature)));
  check(tops.length === sc25.top_lines.length && tops.length > 0 && tops.every((f, k) => f === sc25.top_lines[k].feature),
    'the score box lists the top lines: ' + tops);
  if (tops.length) {
    await page.click('#score details.top-lines summary');
    await page.click('#score ol.top-lines li:first-child');
    const hl = await page.evaluate(() => window.isohyp.state.highlighted);
    const nhl = await page.$$eval('path.contour-highlight', (p) => p.length);
    check(hl === tops[0] && nhl === 1, `clicking the first top line highlights feature ${hl} (${nhl} path)`);
    await page.click('#score details.top-lines summary'); // folded again: the box stays small
  }
  check(await page.getAttribute('#preview-stats', 'data-features') === String(n2), 'the panel counts the contours');
  await page.evaluate(() => window.isohyp.map.fitBounds(window.isohyp.state.lastResult.hillshade.bounds, { animate: false }));
  await page.waitForTimeout(300);
  await shot(page, '6-preview');
  // brown line pixels on the screenshot grow with the number of contours
  const brown = async () => page.evaluate(async () => {
    const img = document.querySelector('img.hillshade');
    const c = document.createElement('canvas');
    const svg = document.querySelector('.leaflet-overlay-pane svg');
    const xml = new XMLSerializer().serializeToString(svg);
    const im = new Image();
    im.src = 'data:image/svg+xml;charset=utf-8,' + encodeURIComponent(xml);
    await im.decode();
    c.width = im.width; c.height = im.height;
    const g = c.getContext('2d');
    g.drawImage(im, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let k = 0; k < d.length; k += 4) if (d[k + 3] > 128 && d[k] > 140 && d[k] < 200 && d[k + 1] > 60 && d[k + 1] < 110 && d[k + 2] < 60) n++;
    return { n, img: !!img };
  });
  const b25 = await brown();
  await page.click('#steps button[data-step=params]');
  await setInterval(10);
  await page.evaluate(() => window.isohyp.map.fitBounds(window.isohyp.state.lastResult.hillshade.bounds, { animate: false }));
  await page.waitForTimeout(300);
  const b10 = await brown();
  check(b25.n > b10.n * 1.5 && b10.n > 100, `brown contour pixels: ${b25.n} at 2.5 m, ${b10.n} at 10 m`);
  console.log(`brown contour pixels drawn: ${b25.n} at 2.5 m, ${b10.n} at 10 m`);
  await shot(page, '6-preview-10m');

  // ---- Compare two methods ----
  await page.click('#steps button[data-step=preview]');
  await page.selectOption('#compare-method', 'raw');
  const beforeCmp = await page.evaluate(() => window.isohyp.state.previewCount);
  await page.check('#compare-on');
  await page.waitForFunction((b) => window.isohyp.state.previewCount > b && document.body.dataset.preview === 'done' &&
    window.isohyp.state.lastResult.compare, beforeCmp, { timeout: 20000 });
  const cmp = await page.evaluate(() => window.isohyp.state.lastResult);
  const heads = await page.$$eval('#score th.method', (t) => t.map((e) => e.textContent));
  check(heads.length === 2 && heads[0] === 'smooth' && heads[1].startsWith('raw'), 'the corner shows both methods: ' + heads);
  const cells = await page.$$eval('#score tr.score-S td', (t) => t.map((e) => Number(e.dataset.value)));
  check(cells[0] === cmp.score.S && cells[1] === cmp.compare.score.S, 'and both scores');
  check(await page.$$eval('path.contour-compare', (p) => p.length) === cmp.compare.features && cmp.compare.features > 0,
    'the compared contours are drawn: ' + cmp.compare.features);
  await shot(page, '6-preview-compare');
  await page.uncheck('#compare-on');

  // ---- Generate: the DTM, inside the area drawn ----
  await page.click('#steps button[data-step=generate]');
  check(!(await page.isDisabled('#generate')), 'Generate is enabled');
  check(await page.isChecked('#gen-files input[value="0"]'), 'the test tile\'s file is ticked');
  await page.fill('#gen-name', 'ui-map');
  const tGen = Date.now();
  await page.click('#generate');
  await page.waitForSelector('body[data-generate="done"], body[data-generate="error"]', { timeout: 60000 });
  const genText = await page.textContent('#gen-stage');
  check(await page.getAttribute('body', 'data-generate') === 'done', 'generated: ' + genText);
  const written = await page.$$eval('#gen-written li', (l) => l.map((e) => e.textContent));
  check(written.length === 5 && written[0].startsWith(path.join(outDir, 'ui-map.omap')) && written[1].includes('ui-map.png') &&
    written[2].includes('ui-map.area.geojson') && written[3].includes('ui-map.hillshade.tif') && written[4].includes('ui-map.slope.tif'),
    'the page lists the files written: ' + written.join('; '));
  check(fs.existsSync(path.join(outDir, 'ui-map.omap')) && fs.existsSync(path.join(outDir, 'ui-map.png')), 'they are under --out');
  check(Number(await page.getAttribute('#gen-progress', 'value')) === 1, 'the progress bar is full');
  check((await page.textContent('#gen-command')).includes('ui-map.omap'), 'with the equivalent command');
  console.log(`generate through the page: ${Date.now() - tGen} ms: ${genText}`);
  await shot(page, '7-generate');
  const outAfterGen = fs.readdirSync(outDir).sort().join(' ');

  // ---- Bad input ----
  const serving = async () => page.evaluate(async (t) => (await fetch('/api/status', { headers: { Authorization: 'Bearer ' + t } })).status, s.token);
  // a parameter out of range
  await page.click('#steps button[data-step=params]');
  await page.fill('#opt-interval', '0.01');
  await page.dispatchEvent('#opt-interval', 'change');
  await page.waitForSelector('body[data-params="error"]', { timeout: 5000 });
  const cmdErr = await page.textContent('#command');
  check(/interval/.test(cmdErr) && /0\.1/.test(cmdErr) && /1000/.test(cmdErr), 'out of range: the page names the option and its range: ' + cmdErr);
  check(await page.$eval('#command', (e) => e.classList.contains('warn')), 'shown as a warning');
  await shot(page, '8-bad-parameter');
  await page.click('#steps button[data-step=generate]');
  await page.fill('#gen-name', 'bad-param');
  await page.click('#generate');
  await page.waitForSelector('body[data-generate="error"]', { timeout: 10000 });
  check(/interval/.test(await page.textContent('#gen-stage')), 'Generate with it: refused, naming the option: ' + await page.textContent('#gen-stage'));
  check(await serving() === 200, 'the server keeps serving');
  await page.click('#steps button[data-step=params]');
  await page.fill('#opt-interval', '5');
  await page.dispatchEvent('#opt-interval', 'change');
  await page.waitForSelector('body[data-params="ok"]', { timeout: 5000 });

  // an area drawn outside the data: 0.1° east of the DTM
  await page.click('#steps button[data-step=area]');
  await page.evaluate(() => { const m = window.isohyp.map, c = m.getCenter(); m.setView([c.lat, c.lng + 0.1], m.getZoom(), { animate: false }); });
  await page.waitForTimeout(150);
  await page.click('#area-draw');
  for (const [x, y] of [[cx - d, cy - d], [cx + d, cy - d], [cx, cy + d]]) { await page.mouse.click(Math.round(x), Math.round(y)); await page.waitForTimeout(60); }
  await page.click('#area-finish');
  await page.waitForFunction(() => document.querySelector('#area-info').textContent.includes('3 corners'), null, { timeout: 5000 });
  await page.click('#steps button[data-step=generate]');
  await page.fill('#gen-name', 'outside');
  await page.click('#generate');
  await page.waitForSelector('body[data-generate="error"]', { timeout: 10000 });
  const outsideMsg = await page.textContent('#gen-stage');
  check(/outside/.test(outsideMsg) && outsideMsg.includes('alsroads_j5gr_dtm_north.tif'), 'an area outside the data: ' + outsideMsg);
  check(await page.$eval('#gen-stage', (e) => e.classList.contains('warn')), 'shown as a warning');
  await shot(page, '8-bad-area');
  await page.click('#steps button[data-step=area]');
  await page.click('#area-clear');

  // a file that became unreadable: its preview (first fine, then the server notices the
  // change and does not show what it kept of the old file) and its map fail naming it
  await page.click('#steps button[data-step=files]');
  await page.click('#files tbody tr:nth-child(7)');
  await page.waitForFunction(() => window.isohyp.state.file === 6 && window.isohyp.state.tiles, null, { timeout: 5000 });
  let pc = await page.evaluate(() => window.isohyp.state.previewCount);
  await page.evaluate(() => window.isohyp.chooseTile(0, 0));
  await page.waitForFunction((b) => window.isohyp.state.previewCount > b && document.body.dataset.preview === 'done', pc, { timeout: 30000 });
  check(await page.evaluate(() => window.isohyp.state.lastResult.name) === 'broken.laz', 'broken.laz previewed while it was readable');
  // lidar gridded at res auto: the cell size chosen from its density, and the page says so
  const lres = await page.evaluate(() => window.isohyp.state.lastResult);
  const lstage = await page.textContent('#preview-stage');
  check(lres.res_auto === true && lres.res_m >= 0.5 && lres.density > 0 && lstage.includes('DEM cells ' + lres.res_m + ' m (auto: '),
    'the lidar preview shows its density-chosen cells: ' + lstage);
  fs.writeFileSync(path.join(tmp, 'broken.laz'), 'LASF' + 'x'.repeat(60));
  pc = await page.evaluate(() => window.isohyp.state.previewCount);
  await page.evaluate(() => window.isohyp.runPreview());
  await page.waitForFunction((b) => window.isohyp.state.previewCount > b && document.body.dataset.preview === 'error', pc, { timeout: 20000 });
  const brokenMsg = await page.textContent('#preview-stage');
  check(brokenMsg.includes('broken.laz'), 'the preview of the unreadable file names it: ' + brokenMsg);
  await page.click('#steps button[data-step=preview]');
  await shot(page, '8-bad-file-preview');
  await page.click('#steps button[data-step=generate]');
  await page.fill('#gen-name', 'broken');
  await page.$$eval('#gen-files input', (l) => l.forEach((i) => { i.checked = Number(i.value) === 6; }));
  await page.click('#generate');
  await page.waitForSelector('body[data-generate="error"]', { timeout: 20000 });
  const brokenGen = await page.textContent('#gen-stage');
  check(brokenGen.includes('broken.laz'), 'generating it: a message naming it: ' + brokenGen);
  await shot(page, '8-bad-file-generate');
  check(await serving() === 200, 'the server still serves');
  const outNow = fs.readdirSync(outDir).sort().join(' ');
  check(outAfterGen === 'area.geojson ui-map.area.geojson ui-map.hillshade.tif ui-map.omap ui-map.png ui-map.slope.tif' &&
    outNow === 'ui-map.area.geojson ui-map.hillshade.tif ui-map.omap ui-map.png ui-map.slope.tif',
    `nothing half-written under --out: ${outAfterGen} after generating, ${outNow} at the end (area cleared)`);

  check(errors.length === 0, 'no page errors: ' + errors.join('; '));
  check(outside.length === 0, 'no request left the loopback: ' + outside.slice(0, 3).join(' '));

  // a file named with markup: shown as its text everywhere (the table, the tooltips on the
  // map, the Generate list), no element made from it
  const markup = '<b id=inj>inj<img id=inj2 src=x>.las';
  fs.copyFileSync(path.join(lidar, 'lazperf_point10.las'), path.join(tmp, markup));
  s3 = await startServer(isohyp, [path.join(tmp, markup)], path.join(tmp, 'out3'));
  const p3 = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await p3.route('**/*', (route) => {
    const u = new URL(route.request().url());
    return u.protocol === 'data:' || (u.hostname === '127.0.0.1' && Number(u.port) === s3.port) ? route.continue() : route.abort();
  });
  await p3.goto(s3.url + '&bg=plain');
  await p3.waitForSelector('body[data-ready="1"]', { timeout: 15000 });
  await p3.evaluate(() => {
    const m = window.isohyp.map;
    window.isohyp.fileLayers.eachLayer((l) => { m.fitBounds(l.getBounds(), { animate: false }); l.openTooltip(); });
  });
  await p3.waitForSelector('.leaflet-tooltip', { timeout: 5000 }).catch(() => null);
  const onPage = await p3.evaluate(() => ({
    made: !!(document.getElementById('inj') || document.getElementById('inj2') || document.querySelector('.leaflet-tooltip b, .leaflet-tooltip img, #files b, #files img')),
    tips: [...document.querySelectorAll('.leaflet-tooltip')].map((t) => t.textContent),
    row: document.querySelector('#files tbody tr td.name').firstChild.textContent,
    gen: document.querySelector('#gen-files label') ? document.querySelector('#gen-files label').textContent : '',
  }));
  check(!onPage.made, 'a file named with markup makes no element on the page');
  check(onPage.tips.length >= 1 && onPage.tips.every((t) => t === markup), 'its tooltip shows the name as text: ' + JSON.stringify(onPage.tips));
  check(onPage.row === markup && onPage.gen.includes(markup), 'the Files table and the Generate list show it as text: ' + JSON.stringify([onPage.row, onPage.gen]));
  await shot(p3, '10-markup-name');
} finally {
  await browser.close();
  if (s3) await stopServer(s3);
  const code = await stopServer(s);
  check(code === 0, 'server stopped cleanly: ' + code);
}
process.exit(summary());
