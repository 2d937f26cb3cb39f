// tests/web/api_test.mjs: the HTTP API of `isohyp serve`, as a client sees it, against the
// shared DTM and a lidar file: the token (missing or wrong -> 401), inputs named only by id
// (paths refused, nothing read outside the inputs nor written outside --out), malformed and
// oversized requests (400 / 413, and the server goes on serving), 200 concurrent requests,
// a newer preview cancelling the older one, the preview's content checked against the DEM
// (contour levels inside its elevation range, features in the tiles' extent), a preview of
// a lidar file (gridded by the DEM builder), the preview's score S_λ (one tile's against
// `isohyp score` on the same tile cut out by gdal_translate), the methods naive and a
// comparison, Generate (the .omap and its extras under --out only, by a checked name;
// bad names, an area outside the data, parameters out of range, an existing file refused;
// cancel leaves nothing behind), and a clean stop on SIGTERM. Loopback only; every loop
// is bounded.
// Usage: node api_test.mjs ISOHYP SHARED TMPDIR
import fs from 'node:fs';
import http from 'node:http';
import net from 'node:net';
import path from 'node:path';
import { execFileSync, spawnSync } from 'node:child_process';
import { check, summary, startServer, stopServer, request, auth, sseEvents } from './common.mjs';

const [isohyp, shared, tmp] = process.argv.slice(2);
const dtm = path.join(shared, 'data/dem/alsroads_j5gr_dtm_north.tif');
const las = path.join(shared, 'data/lidar/lazperf_point10.las');
const topo = path.join(shared, 'data/lidar/lidR_Topography.laz');
const out = path.join(tmp, 'out');

const s = await startServer(isohyp, [dtm, las, topo], out);
const T = auth(s);
const J = { ...T, 'Content-Type': 'application/json' };
try {
  // --- the token ---
  let r = await request(s, 'GET', '/api/files');
  check(r.status === 401, 'no token: 401, got ' + r.status);
  check(r.headers['www-authenticate'] === 'Bearer', 'WWW-Authenticate: Bearer');
  r = await request(s, 'GET', '/api/files', { headers: { Authorization: 'Bearer ' + '0'.repeat(32) } });
  check(r.status === 401, 'wrong token: 401');
  r = await request(s, 'GET', '/api/files', { headers: { Authorization: 'Bearer ' + s.token.slice(0, 31) } });
  check(r.status === 401, 'token prefix: 401');
  r = await request(s, 'GET', '/api/files', { headers: { Authorization: 'Basic ' + s.token } });
  check(r.status === 401, 'not Bearer: 401');
  r = await request(s, 'GET', '/api/files?token=' + s.token.toUpperCase());
  check(r.status === 401, 'wrong-case token in the query: 401');
  // the whole value is compared: a NUL does not end it (it used to be cut there)
  r = await request(s, 'GET', '/api/files?token=' + s.token + '%00zz');
  check(r.status === 401, 'token + %00zz in the query: 401, got ' + r.status);
  r = await request(s, 'GET', '/api/files?token=' + s.token.slice(0, 31) + '%00');
  check(r.status === 401, 'token prefix + %00 in the query: 401, got ' + r.status);
  r = await request(s, 'POST', '/api/preview', { headers: { 'Content-Type': 'application/json' }, body: '{"file":0}' });
  check(r.status === 401, 'preview without a token: 401');
  r = await request(s, 'GET', '/');
  check(r.status === 401, 'the app page without the token: 401');
  r = await request(s, 'GET', '/?token=' + s.token);
  check(r.status === 200 && r.body.includes('<title>isohyp</title>'), 'the app page with the token');
  check((r.headers['content-security-policy'] || '').includes("connect-src 'self'"), 'the page has a CSP');
  check(r.headers['referrer-policy'] === 'no-referrer', 'no referrer (the token stays here)');
  r = await request(s, 'GET', '/leaflet/leaflet.js');
  check(r.status === 200 && r.body.includes('Leaflet'), 'Leaflet is built in');
  r = await request(s, 'GET', '/api/files?token=' + s.token);
  check(r.status === 200, 'token in the query: 200');
  r = await request(s, 'GET', '/api/files', { headers: T });
  check(r.status === 200, 'Bearer token: 200');
  const files = JSON.parse(r.body).files;
  check(files.length === 3 && files[0].kind === 'dem' && files[1].kind === 'lidar', 'three inputs');
  check(files[1].points === 1065 && files[1].crs.epsg === 26910, 'lidar header facts (lasinfo.py: 1065 points, EPSG:26910)');
  check(files[0].width === 1000 && files[0].crs.epsg === 2948, 'DEM facts (gdalinfo: 1000 px, EPSG:2948)');
  check(!JSON.stringify(files).includes(shared), 'file paths are not sent to the page');
  fs.writeFileSync(path.join(tmp, 'files.json'), JSON.stringify({ boundary: files[0].boundary, lasBoundary: files[1].boundary }));

  // --- the Host header (DNS rebinding) ---
  r = await request(s, 'GET', '/api/files', { headers: { ...T, Host: 'evil.example:' + s.port } });
  check(r.status === 403, 'a foreign Host: 403, got ' + r.status);
  // only the loopback names (and --host), each with at most a port of digits
  for (const host of ['127.0.0.1.evil.example', '127.0.0.1.evil.example:' + s.port, '127.evil.example',
    '127.1', '127.0.0.2', 'localhost.evil.example', '127.0.0.1:' + s.port + 'x', '127.0.0.1:', '127.0.0.1:80:80',
    '[::1].evil.example', 'localhost@evil.example']) {
    r = await request(s, 'GET', '/api/files', { headers: { ...T, Host: host } });
    check(r.status === 403, `Host ${host}: 403, got ${r.status}`);
  }
  for (const host of ['127.0.0.1', '127.0.0.1:' + s.port, 'localhost:' + s.port, 'LocalHost', '[::1]:' + s.port]) {
    r = await request(s, 'GET', '/api/files', { headers: { ...T, Host: host } });
    check(r.status === 200, `Host ${host}: 200, got ${r.status}`);
  }

  // --- inputs by id only ---
  const refusals = [
    ['GET', '/api/files/..%2F..%2Fetc%2Fpasswd/tiles'],
    ['GET', '/api/files/%2Fetc%2Fpasswd'],
    ['GET', '/api/files/-1'],
    ['GET', '/api/files/0x1'],
  ];
  for (const [m, p] of refusals) {
    r = await request(s, m, p, { headers: T });
    check(r.status === 400, `${m} ${p}: 400, got ${r.status}`);
  }
  r = await request(s, 'GET', '/api/files/3', { headers: T });
  check(r.status === 404, 'an id past the inputs: 404');
  for (const p of ['/../../etc/passwd', '/etc/passwd', '/%2e%2e/%2e%2e/etc/passwd', '/api/../../etc/passwd']) {
    r = await request(s, 'GET', p + '?token=' + s.token);
    check(r.status === 404 || r.status === 400, `${p}: refused, got ${r.status}`);
    check(!r.body.includes('root:'), `${p}: no file content`);
  }
  for (const body of ['{"file":"/etc/passwd"}', '{"file":0,"path":"/etc/passwd"}', '{"file":0.5}',
    '{"file":0,"tile":[0,0],"options":{"out":"/tmp/x"}}', '{"file":1e12}']) {
    r = await request(s, 'POST', '/api/preview', { headers: J, body });
    check(r.status === 400, `preview ${body}: 400, got ${r.status}`);
  }
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":7}' });
  check(r.status === 404, 'preview of a file id past the inputs: 404');
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":0,"tile":[5,0]}' });
  check(r.status === 400, 'a tile past the grid: 400');

  // --- malformed requests, and the server keeps serving ---
  const malformed = ['{', '{"file":0,}', 'not json', '', '{"file":0}{"file":0}', '[1,2]',
    '{"file":0,"options":{"interval":"2.5x"}}', '{"file":0,"options":{"interval":0}}',
    '{"file":0,"options":{"method":"magic"}}', '{"file":0,"options":{"knoll-min":500,"knoll-max":100}}',
    '{"file":0,"options":{"nope":1}}', '{"file":0,"file":0}', '{"file":0,"options":{"interval":1e999}}',
    '\u0000', '{"file":0,"tile":"0,0"}', '[' .repeat(100) + ']'.repeat(100)];
  for (const body of malformed) {
    r = await request(s, 'POST', '/api/preview', { headers: J, body });
    check(r.status === 400 && JSON.parse(r.body).error, `malformed ${JSON.stringify(body).slice(0, 40)}: 400, got ${r.status}`);
  }
  r = await request(s, 'PUT', '/api/area', { headers: J, body: '{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1]]]}' });
  check(r.status === 400, 'an open ring: 400');
  r = await request(s, 'PUT', '/api/area', { headers: J, body: '{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,100],[0,0]]]}' });
  check(r.status === 400, 'a latitude of 100: 400');
  r = await request(s, 'POST', '/api/files/1/crs', { headers: J, body: '{"epsg":"26910"}' });
  check(r.status === 400, 'an EPSG code as a string: 400');
  r = await request(s, 'POST', '/api/files/1/crs', { headers: J, body: '{"epsg":999999}' });
  check(r.status === 400, 'an unknown EPSG code: 400, got ' + r.status);
  r = await request(s, 'DELETE', '/api/files', { headers: T });
  check(r.status === 405, 'DELETE: 405');
  r = await request(s, 'POST', '/api/area', { headers: J, body: 'null' });
  check(r.status === 405, 'POST on the area: 405');
  const big = Buffer.alloc(2 << 20, 0x20);
  r = await request(s, 'PUT', '/api/area', { headers: J, body: big }).catch((e) => ({ status: 'error ' + e.code }));
  check(r.status === 413 || String(r.status).startsWith('error'), '2 MiB body: 413 (or connection closed), got ' + r.status);
  r = await request(s, 'PUT', '/api/area', { headers: { ...J, 'Transfer-Encoding': 'chunked' }, body: big }).catch((e) => ({ status: 'error ' + e.code }));
  check(r.status === 413 || String(r.status).startsWith('error'), '2 MiB chunked body: 413, got ' + r.status);
  r = await request(s, 'GET', '/api/files', { headers: T });
  check(r.status === 200 && JSON.parse(r.body).files.length === 3, 'still serving after the bad requests');

  // --- area: kept, saved under --out only ---
  const ring = [[-67.62, 49.638], [-67.61, 49.638], [-67.61, 49.645], [-67.62, 49.638]];
  r = await request(s, 'PUT', '/api/area', { headers: J, body: JSON.stringify({ type: 'Feature', properties: { name: 'x' }, geometry: { type: 'Polygon', coordinates: [ring] } }) });
  check(r.status === 200, 'PUT area: 200');
  const saved = JSON.parse(fs.readFileSync(path.join(out, 'area.geojson'), 'utf8'));
  check(JSON.stringify(saved.geometry.coordinates[0]) === JSON.stringify(ring), 'area.geojson holds the ring');
  r = await request(s, 'GET', '/api/area', { headers: T });
  check(JSON.parse(r.body).geometry.type === 'Polygon', 'GET area');
  check(JSON.stringify(fs.readdirSync(out)) === '["area.geojson"]', 'nothing else written under --out: ' + fs.readdirSync(out));

  // --- options and the command line ---
  r = await request(s, 'GET', '/api/options', { headers: T });
  const opts = JSON.parse(r.body).options;
  const names = opts.map((o) => o.name).join(',');
  check(names === 'interval,method,iterations,naive-steps,optimize-evaluations,optimize-seed,basemap,knoll-min,knoll-max,bezier-error,form-lines,scale,res,lambda,max-shift,' +
    'vegetation,veg-cell,veg-under-min,veg-under-max,veg-low-min,veg-low-max,veg-open-cover,veg-rough-share,veg-green-1,veg-green-2,veg-green-3,veg-under-1,veg-under-2,buildings,building-min-area,building-source,building-roof-height,building-roof-rms,building-roof-single,water,water-min-area,water-lakes,water-lake-spread,water-lake-min-area,water-shallow,water-shallow-share,' +
    'intensity,intensity-min,intensity-max,intensity-symbol,' +
    'cliffs,cliff-small,cliff-large,cliff-min-length,boulders,boulder-min,north-lines,templates,vector,layers,map-unit', 'options: ' + names);
  const ms = opts.find((o) => o.name === 'max-shift');
  check(ms && ms.type === 'number' && ms.default === 0.25 && ms.min === 0 && ms.max === 10 && ms.none === 'none', 'max-shift: 0.25 intervals in [0, 10], or none');
  r = await request(s, 'POST', '/api/command', { headers: J, body: '{"options":{"max-shift":"none"}}' });
  check(JSON.parse(r.body).command.includes('--max-shift none'), 'max-shift none on the command line: ' + r.body.slice(0, 200));
  r = await request(s, 'POST', '/api/command', { headers: J, body: '{"options":{"max-shift":11}}' });
  check(r.status === 400 && r.body.includes('max-shift'), 'max-shift 11 refused: ' + r.body.slice(0, 200));
  const interval = opts.find((o) => o.name === 'interval');
  check(interval.default === 5 && interval.min === 0.1 && interval.max === 1000 && interval.unit === 'm', 'interval 5 m in [0.1, 1000], as isohyp map checks');
  r = await request(s, 'POST', '/api/command', { headers: J, body: '{"options":{"interval":2.5,"method":"raw","knoll-max":300,"form-lines":true,"scale":"10000"}}' });
  const cmd = JSON.parse(r.body).command;
  check(cmd.startsWith('isohyp map ') && cmd.includes('--interval 2.5 --method raw --knolls 10,300 --form-lines --scale 10000'), 'command: ' + cmd);
  // the shell reads the command's words back as they were meant
  const words = execFileSync('sh', ['-c', 'printf "%s\\n" ' + cmd.slice('isohyp map '.length)]).toString().trim().split('\n');
  check(words[0] === dtm && words[1] === las && words[2] === topo && words[3] === '-o' && words[4] === path.join(out, 'map.omap'), 'command words: ' + words.slice(0, 5));

  // --- a preview, and a newer one cancelling it ---
  const previewBody = (interval) => JSON.stringify({ file: 0, tile: [2, 2], options: { interval, method: 'smooth', iterations: 6, 'max-shift': 0.125 } });
  const first = request(s, 'POST', '/api/preview', { headers: J, body: previewBody(5) });
  await new Promise((res) => setTimeout(res, 30));
  const second = request(s, 'POST', '/api/preview', { headers: J, body: previewBody(2.5) });
  const [a, b] = await Promise.all([first, second]);
  const ea = sseEvents(a.body), eb = sseEvents(b.body);
  check(a.headers['content-type'].startsWith('text/event-stream'), 'preview answers with an event stream');
  check(ea.length && ea[ea.length - 1].event === 'cancelled', 'the older preview ends cancelled: ' + ea.map((e) => e.event));
  check(eb.length && eb[eb.length - 1].event === 'result', 'the newer preview ends with its result: ' + eb.map((e) => e.event));
  check(eb.some((e) => e.event === 'progress'), 'progress events came first');
  const res = eb[eb.length - 1].data;
  check(res && res.contours, 'the newer preview has contours');
  if (res && res.contours) {
    console.log(`preview: ${res.stats.features} contours, ${res.stats.vertices} vertices, ms ${JSON.stringify(res.stats.ms)}`);
    // levels within the DTM's elevation range (gdalinfo: 387.57..481.86), on the interval
    const levels = res.contours.features.map((f) => f.properties.level);
    check(levels.length > 50 && levels.every((l) => l > 387.5 && l < 482 && Math.abs(l / 2.5 - Math.round(l / 2.5)) < 1e-9), 'levels in range and on the 2.5 m interval');
    check(res.contours.features.every((f) => f.properties.index === (Math.round(f.properties.level / 2.5) % 5 === 0)), 'index contours every 5th level');
    check(res.tiles.length === 9 && res.stats.features === res.contours.features.length, '9 tiles, counts agree');
    // every vertex inside the hillshade's bounds (the tiles' extent)
    const [[s0, w0], [n0, e0]] = res.hillshade.bounds;
    const inside = res.contours.features.every((f) => f.geometry.coordinates.every(([x, y]) => x >= w0 - 1e-6 && x <= e0 + 1e-6 && y >= s0 - 1e-6 && y <= n0 + 1e-6));
    check(inside, 'contours within the tiles');
    check(res.hillshade.url.startsWith('data:image/png;base64,iVBOR'), 'a PNG hillshade');
    const sc = res.score;
    check(sc && sc.tiles === 9 && sc.per_tile.length === 9 && res.applied.includes('lambda'), 'a score of the 9 tiles');
    // bounded to 1/8 interval, no contour vertex is a quarter interval off the ground
    check(sc && sc.off_quarter === 0 && sc.off_half === 0 && sc.off_max > 0 && sc.off_max <= 2.5 / 8 + 1e-4 && res.applied.includes('max-shift'),
      `honesty with max-shift 1/8: off > I/4 ${sc && sc.off_quarter}, largest ${sc && sc.off_max}`);
    check(sc && sc.per_tile.every((t) => t.mse > 0 && t.energy > 0 && Math.abs(t.S - (t.mse + 0.01 * t.energy)) <= 1e-9 * t.S),
      'each tile: S = mse + 0.01 · energy');
  }
  // a lidar file: the DEM builder grids it at res; its contours lie within the file's
  // elevations (lasinfo.py: z 788.99..829.76) and cover its 2 x 2 tiles
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":2,"tile":[0,0],"options":{"interval":2.5,"res":1}}' });
  const el = sseEvents(r.body), lr = el.length && el[el.length - 1].data;
  check(el.length && el[el.length - 1].event === 'result', 'lidar preview: a result: ' + el.map((e) => e.event));
  if (lr && lr.contours) {
    const lv = lr.contours.features.map((f) => f.properties.level);
    check(lv.length > 20 && lv.every((l) => l >= 788.99 && l <= 829.76), `lidar contour levels ${Math.min(...lv)}..${Math.max(...lv)} within the file's z`);
    check(lr.tiles.length === 4 && lr.stats.cells === 286 * 286, 'all 4 tiles, 286 x 286 cells of 1 m: ' + lr.stats.cells);
    check(lr.applied.includes('res'), 'res applied');
    console.log(`lidar preview: ${lr.stats.features} contours, ms ${JSON.stringify(lr.stats.ms)}`);
  }
  // --- the score of one tile against `isohyp score` on the same samples cut by GDAL ---
  // tile 2,2 of the DTM: pixels 400..600 (tiles share their border samples), raw isolines
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":0,"tile":[2,2],"options":{"method":"raw","interval":2.5}}' });
  const er = sseEvents(r.body), rr = er.length && er[er.length - 1].data;
  const cut = path.join(tmp, 'tile22.tif');
  execFileSync('gdal_translate', ['-q', '-srcwin', '400', '400', '201', '201', dtm, cut]);
  const cli = JSON.parse(execFileSync(isohyp, ['score', cut, '--interval', '2.5', '--json']).toString());
  const t22 = rr && rr.score && rr.score.per_tile.find((t) => t.tile[0] === 2 && t.tile[1] === 2);
  check(t22 && Math.abs(t22.mse - cli.mse) <= 1e-6 * cli.mse && Math.abs(t22.energy - cli.energy) <= 1e-6 * cli.energy,
    `tile 2,2 raw: preview mse ${t22 && t22.mse} energy ${t22 && t22.energy} vs isohyp score ${cli.mse} ${cli.energy}`);
  check(t22 && Math.abs(t22.lambda_energy - cli.lambda_energy) <= 1e-6 * cli.lambda_energy &&
    Math.abs(rr.score.lambda_energy - rr.score.lambda * rr.score.energy) <= 1e-9 * rr.score.lambda_energy,
  `lambda_energy: tile 2,2 ${t22 && t22.lambda_energy} vs isohyp score ${cli.lambda_energy}; the mean is lambda * energy`);
  // --- the lines that weigh most (score.top_lines), against `isohyp score --lines` of tile 2,2 ---
  const top = (rr && rr.score && rr.score.top_lines) || [];
  const etot = rr && rr.score ? rr.score.per_tile.reduce((a, t) => a + t.energy, 0) : 0;
  check(top.length === 3 && top.every((t, k) => k === 0 || top[k - 1].F >= t.F), 'three top lines, heaviest first');
  check(top.every((t) => Math.abs(t.share - t.F / etot) <= 1e-9), 'share = F / the tiles\' energy');
  check(top.every((t) => {
    const f = rr.contours.features[t.feature];
    return f && f.properties.level === t.level && f.properties.closed === t.closed && f.properties.tile[0] === t.tile[0] &&
      f.properties.tile[1] === t.tile[1] && f.geometry.coordinates.length === t.vertices;
  }), 'each top line names its feature (level, closed, tile, vertices)');
  // every tile that holds a top line, and tile 2,2, cut by GDAL (tile i,j: samples 200 i, 200 j
  // on, 201 x 201) and scored by `isohyp score --lines`: its lines heavier than the third top
  // line are top lines, and the top lines have its F and length
  const minF = top.length ? top[top.length - 1].F : Infinity;
  const keys = [...new Set(['2,2', ...top.map((t) => t.tile.join(','))])];
  for (const key of keys) {
    const [ti, tj] = key.split(',').map(Number);
    const tcut = path.join(tmp, `top_${ti}_${tj}.tif`);
    execFileSync('gdal_translate', ['-q', '-srcwin', String(200 * ti), String(200 * tj), '201', '201', dtm, tcut]);
    const byLine = JSON.parse(execFileSync(isohyp, ['score', tcut, '--interval', '2.5', '--json', '--lines']).toString()).by_line;
    const heavy = byLine.filter((b) => b.F > minF * (1 + 1e-9));
    const mine = top.filter((t) => t.tile[0] === ti && t.tile[1] === tj);
    check(heavy.every((b) => mine.some((t) => t.level === b.level && Math.abs(t.F - b.F) <= 1e-6 * b.F)) &&
      mine.every((t) => byLine.some((b) => b.level === t.level && Math.abs(t.F - b.F) <= 1e-6 * b.F &&
        Math.abs(t.length - b.length) <= 1e-6 * b.length)),
    `tile ${key}: its ${heavy.length} lines heavier than the third top line are top lines, and its ${mine.length} top lines have isohyp score's F and length`);
  }
  console.log('preview top lines (raw, 2.5 m): ' + top.map((t) => `tile ${t.tile} level ${t.level} length ${t.length.toFixed(2)} m share ${t.share.toFixed(3)}`).join('; '));
  // --- naive, compared with smooth: naive lowers the interpolation error (thesis §4.1.3) ---
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":0,"tile":[2,2],"options":{"method":"naive"},"compare":{"method":"smooth"}}' });
  const en = sseEvents(r.body), nr = en.length && en[en.length - 1].data;
  check(en.length && en[en.length - 1].event === 'result', 'naive: a result: ' + en.map((e) => e.event));
  if (nr && nr.score && nr.compare) {
    check(nr.method === 'naive' && nr.compare.method === 'smooth' && nr.compare.contours.features.length > 20, 'naive compared with smooth');
    check(nr.score.mse < nr.compare.score.mse, `naive mse ${nr.score.mse} < smooth ${nr.compare.score.mse}`);
    check(nr.score.evaluations >= 9, 'naive evaluated the score on every tile: ' + nr.score.evaluations);
    console.log(`preview scores, 9 tiles: naive S ${nr.score.S} mse ${nr.score.mse}; smooth S ${nr.compare.score.S} mse ${nr.compare.score.mse}`);
  }
  // --- bounded work: what the table accepts but would explode is refused at once, with the estimate ---
  let tb = Date.now();
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":0,"tile":[2,2],"options":{"basemap":0.001}}' })
    .catch((e) => ({ status: 'error ' + e.message, headers: { 'content-type': '' }, body: '' }));
  let said = r.headers['content-type'].startsWith('application/json') ? JSON.parse(r.body).error : r.body.slice(0, 200);
  check(r.status === 413 && /basemap 0.001/.test(said) && /\d+ contour levels \(at most 5000\)/.test(said) && Date.now() - tb < 2000,
    `basemap 0.001: refused at once with the estimate: ${r.status} in ${Date.now() - tb} ms: ${said}`);
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":0,"tile":[2,2],"options":{"interval":5},"compare":{"interval":0.01}}' });
  check(r.status === 400 || r.status === 413, 'a compared interval out of bounds is refused too: ' + r.status);
  tb = Date.now();
  r = await request(s, 'POST', '/api/generate', { headers: J, body: JSON.stringify({ name: 'huge', files: [2], area: null, options: { res: 0.01 } }) })
    .catch((e) => ({ status: 'error ' + e.message, headers: { 'content-type': '' }, body: '' }));
  if (r.status === 200) await request(s, 'POST', '/api/generate/cancel', { headers: J, body: '{}' });
  said = r.headers['content-type'].startsWith('application/json') ? JSON.parse(r.body).error : r.body.slice(0, 200);
  check(r.status === 413 && /about [\d.]+ GB \(\d+ cells/.test(said) && Date.now() - tb < 2000,
    `a lidar map at res 0.01: refused at once with the estimate: ${r.status}: ${said}`);
  r = await request(s, 'POST', '/api/preview', { headers: J, body: '{"file":0,"tile":[2,2],"compare":{"method":"best"}}' });
  check(r.status === 400 && /compare/.test(JSON.parse(r.body).error), 'a bad compared method: 400 naming compare');

  // --- generate ---
  const gen = (body) => request(s, 'POST', '/api/generate', { headers: J, body: JSON.stringify(body) });
  const listOut = () => fs.readdirSync(out).sort().join(' ');
  const before = listOut();
  for (const [body, status, re, what] of [
    [{ name: '../evil', files: [0] }, 400, /name/, 'a name with a path'],
    [{ name: '/tmp/x', files: [0] }, 400, /name/, 'an absolute path'],
    [{ name: '.hidden', files: [0] }, 400, /name/, 'a hidden name'],
    [{ name: 'area', files: [0] }, 400, /area/, 'the area file\'s name'],
    [{ name: 'm', files: ['/etc/passwd'] }, 400, /ids/, 'a path for a file'],
    [{ name: 'm', files: [9] }, 404, /id 9/, 'an unknown file'],
    [{ name: 'm', files: [0, 1] }, 400, /different CRS/, 'files in two CRSs'],
    [{ name: 'm', files: [0], options: { interval: 0.01 } }, 400, /interval/, 'an interval out of range'],
    [{ name: 'm', files: [0], options: { 'naive-steps': 1000 } }, 400, /naive-steps/, 'naive steps out of range'],
    [{ name: 'm', files: [0], outputs: { pdf: true } }, 400, /pdf/, 'an unknown output'],
    [{ name: 'm', files: [0], area: { type: 'Polygon', coordinates: [[[10, 10], [10.01, 10], [10.01, 10.01], [10, 10]]] } }, 400, /outside/, 'an area outside the data'],
  ]) {
    r = await gen(body);
    let msg = '';
    try { msg = JSON.parse(r.body).error; } catch { /* checked below */ }
    check(r.status === status && re.test(msg), `generate, ${what}: ${status}, got ${r.status} ${msg}`);
  }
  check(listOut() === before, 'nothing written by the refused requests: ' + listOut());
  // the DTM inside a small area at its north-west corner (from its boundary), every extra
  const [bx0, , , by1] = (() => { const c = files[0].boundary.coordinates[0];
    return [Math.min(...c.map((p) => p[0])), 0, 0, Math.max(...c.map((p) => p[1]))]; })();
  const corner = { type: 'Polygon', coordinates: [[[bx0 + 3e-4, by1 - 3e-4], [bx0 + 9e-4, by1 - 3e-4], [bx0 + 9e-4, by1 - 8e-4], [bx0 + 3e-4, by1 - 3e-4]]] };
  const tg = Date.now();
  r = await gen({ name: 'dtm.omap', files: [0], area: corner, options: { interval: 5 }, outputs: { png: true, geojson: true, dem: true } });
  const eg = sseEvents(r.body), gr = eg.length && eg[eg.length - 1].data;
  check(eg.length && eg[eg.length - 1].event === 'result', 'generate: a result: ' + JSON.stringify(eg[eg.length - 1]));
  const prog = eg.filter((e) => e.event === 'progress').map((e) => e.data);
  check(prog.length >= 2 && prog.every((p, k) => k === 0 || p.done >= prog[k - 1].done) && prog[prog.length - 1].done === 1000, 'progress rises to 1000 per mille');
  check(prog.some((p) => typeof p.eta_s === 'number'), 'with an estimate of the time left');
  if (gr && gr.files) {
    check(gr.files.map((f) => f.name).join(' ') === 'dtm.omap dtm.png dtm.geojson dtm.tif dtm.area.geojson dtm.hillshade.tif dtm.slope.tif', 'files written: ' + gr.files.map((f) => f.name));
    // the command shown makes the same map: run it (into TMP) and compare what it reports
    const words = execFileSync('sh', ['-c', 'printf "%s\\n" ' + gr.command.slice('isohyp map '.length)]).toString().trim().split('\n');
    check(words.includes('--polygon') && words[words.indexOf('--polygon') + 1] === path.join(out, 'dtm.area.geojson'), 'the command names the area written: ' + gr.command);
    words[words.indexOf('-o') + 1] = path.join(tmp, 'cli.omap');
    const said = execFileSync(isohyp, ['map', ...words], { stdio: ['ignore', 'pipe', 'ignore'] }).toString();
    const m = said.match(/(\d+) contours \((\d+) index\), (\d+) knolls, (\d+) elongated knolls, (\d+) depressions/);
    check(m && Number(m[1]) === gr.contours && Number(m[2]) === gr.index_contours && Number(m[3]) === gr.knolls &&
      Number(m[5]) === gr.depressions, `isohyp map with that command: ${m && m[0]}; the server: ${gr.contours} contours, ${gr.knolls} knolls`);
    check(gr.files.every((f) => f.path.startsWith(out + '/') && fs.statSync(f.path).size === f.bytes), 'under --out, sizes as said');
    check(gr.epsg === 2948 && gr.contours > 0, 'EPSG:2948, contours: ' + gr.contours);
    // the area limits the map: the DEM written covers the tiles touching the ring, not all 1 km
    const info = JSON.parse(execFileSync('gdalinfo', ['-json', path.join(out, 'dtm.tif')]).toString());
    check(info.size[0] * info.size[1] < 1000 * 1000, `the area limits the DEM to the tiles it touches: ${info.size}`);
    console.log(`generate: ${gr.contours} contours, ${gr.files.length} files in ${Date.now() - tg} ms, DEM ${info.size}`);
  }
  check(listOut() === 'area.geojson dtm.area.geojson dtm.geojson dtm.hillshade.tif dtm.omap dtm.png dtm.slope.tif dtm.tif', 'exactly those files under --out: ' + listOut());
  r = await gen({ name: 'dtm', files: [0] });
  check(r.status === 409 && /exists/.test(JSON.parse(r.body).error), 'an existing map is not replaced unasked: ' + r.status);
  // cancel: a lidar map at 0.25 m is long enough to be cancelled; nothing is left behind
  const pending = gen({ name: 'cancelled', files: [2], area: null, options: { res: 0.25 } });
  await new Promise((res) => setTimeout(res, 400));
  r = await gen({ name: 'second', files: [0] });
  check(r.status === 409 && /being generated/.test(JSON.parse(r.body).error), 'one map at a time: 409');
  r = await request(s, 'POST', '/api/generate/cancel', { headers: J, body: '{}' });
  check(r.status === 200 && JSON.parse(r.body).cancelled === true, 'cancel: 200');
  const ec = sseEvents((await pending).body);
  check(ec.length && ec[ec.length - 1].event === 'cancelled' && /request/.test(ec[ec.length - 1].data.reason), 'the job ends cancelled: ' + JSON.stringify(ec[ec.length - 1]));
  await new Promise((res) => setTimeout(res, 200));
  check(!listOut().includes('cancelled') && !listOut().includes('partial'), 'nothing of it under --out: ' + listOut());
  r = await request(s, 'POST', '/api/generate/cancel', { headers: J, body: '{}' });
  check(r.status === 200 && JSON.parse(r.body).cancelled === false, 'cancel with nothing running: false');
  r = await request(s, 'GET', '/api/status', { headers: T });
  check(JSON.parse(r.body).generate === true, 'status: generate true');

  // --- 200 concurrent requests ---
  const agent = new http.Agent({ keepAlive: false, maxSockets: 200 });
  const t0 = Date.now();
  const jobs = [];
  for (let i = 0; i < 200; i++) {
    const kind = i % 4;
    if (kind === 0) jobs.push(request(s, 'GET', '/api/files', { headers: T, agent }));
    else if (kind === 1) jobs.push(request(s, 'GET', '/api/options', { headers: T, agent }));
    else if (kind === 2) jobs.push(request(s, 'POST', '/api/command', { headers: J, agent, body: `{"options":{"interval":${1 + (i % 20)}}}` }));
    else jobs.push(request(s, 'GET', '/app.js', { agent }));
  }
  const all = await Promise.allSettled(jobs);
  const ok = all.filter((x) => x.status === 'fulfilled' && x.value.status === 200).length;
  check(ok === 200, `200 concurrent requests: ${ok} answered 200`);
  console.log(`200 concurrent requests: ${ok} answered 200 in ${Date.now() - t0} ms`);
  const cmds = all.filter((x, i) => i % 4 === 2 && x.status === 'fulfilled').map((x) => JSON.parse(x.value.body).command);
  check(cmds.every((c, k) => { const v = 1 + ((4 * k + 2) % 20); return v === 5 ? !c.includes('--interval') : c.includes('--interval ' + v + ' ') || c.endsWith('--interval ' + v); }), 'each concurrent answer is its own');
  agent.destroy();

  // --- slow and idle connections (no token needed to hold one) do not lock the others out ---
  // n sockets to the server (127.0.0.1 only), each given to start(); resolves once each has
  // connected or failed (at most 20 s).
  const holdSockets = (n, start) => new Promise((resolve) => {
    const socks = [];
    let settled = 0, failed = 0, emfile = 0;
    const finish = () => resolve({ socks, failed, emfile, open: () => socks.filter((c) => !c.destroyed && c.readyState === 'open').length });
    const timer = setTimeout(finish, 20000);
    for (let i = 0; i < n; i++) {
      const c = net.connect({ host: '127.0.0.1', port: s.port });
      let done = false;
      const settle = (ok, e) => {
        if (done) return;
        done = true;
        if (!ok) { failed++; if (e && e.code === 'EMFILE') emfile++; }
        if (++settled === n) { clearTimeout(timer); finish(); }
      };
      c.on('connect', () => { if (start) start(c); settle(true); });
      c.on('error', (e) => settle(false, e));
      socks.push(c);
    }
  });
  const timedRequest = async () => {
    const t = Date.now();
    const q = await request(s, 'GET', '/api/files', { headers: { ...T, Connection: 'close' } }).catch((e) => ({ status: 'error ' + e.code }));
    return { status: q.status, ms: Date.now() - t };
  };
  // 200 slowloris clients: headers started, a header line every second, never finished
  const slow = await holdSockets(200, (c) => {
    c.write('GET /api/files HTTP/1.1\r\nHost: 127.0.0.1\r\n');
    c.drip = setInterval(() => { if (!c.destroyed) c.write('X-Slow: 1\r\n'); }, 1000);
  });
  await new Promise((res) => setTimeout(res, 1500));
  let q = await timedRequest();
  check(slow.failed === 0 && slow.open() === 200, `200 slowloris connections held: ${slow.open()} open`);
  check(q.status === 200 && q.ms < 1000, `a request beside 200 slowloris connections: ${q.status} in ${q.ms} ms`);
  for (const c of slow.socks) { clearInterval(c.drip); c.destroy(); }
  // 2000 idle sockets that never send a byte
  const ti = Date.now();
  const idle = await holdSockets(2000);
  console.log(`2000 idle sockets connected in ${Date.now() - ti} ms`);
  await new Promise((res) => setTimeout(res, 500));
  if (idle.emfile) {
    console.log(`note: this process may open too few files for 2000 sockets (${idle.emfile} EMFILE): raise ulimit -n`);
  } else {
    q = await timedRequest();
    check(q.status === 200 && q.ms < 1000, `a request beside 2000 idle connections (${idle.open()} still open): ${q.status} in ${q.ms} ms`);
    console.log(`2000 idle sockets: ${idle.failed} refused, ${idle.open()} open; a request beside them took ${q.ms} ms`);
  }
  for (const c of idle.socks) c.destroy();
  await new Promise((res) => setTimeout(res, 300));
  q = await timedRequest();
  check(q.status === 200, 'still serving once they are gone: ' + q.status);
} finally {
  const code = await stopServer(s);
  check(code === 0, 'SIGTERM: clean exit, got ' + code);
}

// --- a second server on an output folder someone else prepared: links planted at the
// names the server writes, and the private folders of a server that was killed ---
const out2 = path.join(tmp, 'out2'), victims = path.join(tmp, 'victims');
fs.mkdirSync(out2);
fs.mkdirSync(victims);
const victim = (name) => { const f = path.join(victims, name); fs.writeFileSync(f, 'not yours\n'); return f; };
const untouched = (f) => fs.readFileSync(f, 'utf8') === 'not yours\n';
const isFile = (f) => { try { return fs.lstatSync(f).isFile(); } catch { return false; } };
fs.symlinkSync(victim('tmp.txt'), path.join(out2, 'area.geojson.tmp'));
const deadPid = spawnSync('true').pid; // a process that has exited
const partial = (name) => { const d = path.join(out2, name); fs.mkdirSync(d); fs.writeFileSync(path.join(d, 'x.omap'), 'old'); return d; };
const stale = [partial('.dtm2.partial-1'), partial(`.dtm2.partial-${deadPid}-0123abcd`)];
const kept = [partial(`.dtm2.partial-${process.pid}-0123abcd`), partial('.dtm2.partial-x'), partial('dtm2.partial-1'),
  partial('.dtm2.partial-1-0123ABCD')];
const victimDir = path.join(victims, 'dir');
fs.mkdirSync(victimDir);
fs.writeFileSync(path.join(victimDir, 'keep'), 'not yours\n');
fs.symlinkSync(victimDir, path.join(out2, `.lnk.partial-${deadPid}-0123abcd`));
const s2 = await startServer(isohyp, [dtm, las], out2, [], { ISOHYP_SERVE_STREAM_MAX: '300000' });
const J2 = { ...auth(s2), 'Content-Type': 'application/json' };
try {
  check(stale.every((d) => !fs.existsSync(d)), 'the private folders of a server that is gone are swept at start');
  check(kept.every((d) => fs.existsSync(path.join(d, 'x.omap'))), 'folders of a live server, and names not of the pattern, are kept');
  check(fs.existsSync(path.join(victimDir, 'keep')) && fs.lstatSync(path.join(out2, `.lnk.partial-${deadPid}-0123abcd`)).isSymbolicLink(),
    'a link named like a private folder is neither followed nor removed');
  // the area: a link at the temporary name, then at the name itself
  const ring = [[-67.62, 49.638], [-67.61, 49.638], [-67.61, 49.645], [-67.62, 49.638]];
  const areaBody = JSON.stringify({ type: 'Polygon', coordinates: [ring] });
  let r = await request(s2, 'PUT', '/api/area', { headers: J2, body: areaBody });
  check(r.status === 200 && untouched(path.join(victims, 'tmp.txt')), 'PUT /api/area with a link at area.geojson.tmp: the target untouched, got ' + r.status);
  check(isFile(path.join(out2, 'area.geojson')) && JSON.parse(fs.readFileSync(path.join(out2, 'area.geojson'))).geometry.coordinates[0].length === 4, 'area.geojson is the server\'s own file');
  fs.unlinkSync(path.join(out2, 'area.geojson'));
  fs.symlinkSync(victim('area.txt'), path.join(out2, 'area.geojson'));
  r = await request(s2, 'PUT', '/api/area', { headers: J2, body: areaBody });
  check(r.status === 200 && untouched(path.join(victims, 'area.txt')) && isFile(path.join(out2, 'area.geojson')), 'a link at area.geojson is replaced, not written through');
  r = await request(s2, 'PUT', '/api/area', { headers: J2, body: 'null' });
  check(r.status === 200 && !fs.existsSync(path.join(out2, 'area.geojson')) && untouched(path.join(victims, 'area.txt')), 'clearing the area removes the file, not a target');
  // Generate the name a killed server left a private folder of; links at the map's names
  const [dx0, , , dy1] = (() => { const c = JSON.parse(fs.readFileSync(path.join(tmp, 'files.json'))).boundary.coordinates[0];
    return [Math.min(...c.map((p) => p[0])), 0, 0, Math.max(...c.map((p) => p[1]))]; })();
  const corner = { type: 'Polygon', coordinates: [[[dx0 + 3e-4, dy1 - 3e-4], [dx0 + 9e-4, dy1 - 3e-4], [dx0 + 9e-4, dy1 - 8e-4], [dx0 + 3e-4, dy1 - 3e-4]]] };
  const gen2 = (body) => request(s2, 'POST', '/api/generate', { headers: J2, body: JSON.stringify(body) });
  r = await gen2({ name: 'dtm2', files: [0], area: corner });
  let ev = sseEvents(r.body);
  check(ev.length && ev[ev.length - 1].event === 'result', 'Generate of a name a killed server left behind: a result: ' + JSON.stringify(ev[ev.length - 1]));
  check(isFile(path.join(out2, 'dtm2.omap')) && fs.readdirSync(out2).filter((n) => n.startsWith('.dtm2.partial-')).length === 3,
    'dtm2.omap written, its private folder gone: ' + fs.readdirSync(out2));
  for (const ext of ['omap', 'png', 'area.geojson']) fs.symlinkSync(victim('sym.' + ext), path.join(out2, 'sym.' + ext));
  r = await gen2({ name: 'sym', files: [0], area: corner, outputs: { png: true } });
  ev = sseEvents(r.body);
  check(r.status === 409, 'links at the names of a map count as files there: 409, got ' + r.status);
  r = await gen2({ name: 'sym', files: [0], area: corner, outputs: { png: true }, overwrite: true });
  ev = sseEvents(r.body);
  check(ev.length && ev[ev.length - 1].event === 'result', 'Generate over links, overwriting: a result: ' + JSON.stringify(ev[ev.length - 1]));
  check(['omap', 'png', 'area.geojson'].every((e) => untouched(path.join(victims, 'sym.' + e)) && isFile(path.join(out2, 'sym.' + e))),
    'each link replaced by the map\'s own file, its target untouched');
  check(fs.readdirSync(out2).filter((n) => /^\.(sym|dtm2)\.partial-\d+-[0-9a-f]{8}$/.test(n) && !kept.includes(path.join(out2, n))).length === 0, 'no private folder left');

  // an area whose corners lie far outside the data, its edges across it, and the whole world
  const lb = JSON.parse(fs.readFileSync(path.join(tmp, 'files.json'))).lasBoundary.coordinates[0];
  const [lx0, lx1] = [Math.min(...lb.map((p) => p[0])), Math.max(...lb.map((p) => p[0]))];
  const [ly0, ly1] = [Math.min(...lb.map((p) => p[1])), Math.max(...lb.map((p) => p[1]))];
  const strip = [[lx0 - 30, ly0 - 1e-4], [lx1 + 30, ly0 - 1e-4], [lx1 + 30, ly1 + 1e-4], [lx0 - 30, ly1 + 1e-4], [lx0 - 30, ly0 - 1e-4]];
  const world = [[-180, -90], [180, -90], [180, 90], [-180, 90], [-180, -90]];
  const demSize = () => JSON.parse(execFileSync('gdalinfo', ['-json', path.join(out2, 'wide.tif')]).toString()).size.join('x');
  r = await gen2({ name: 'wide', files: [1], area: null, options: { res: 1 }, outputs: { dem: true }, overwrite: true });
  const whole = sseEvents(r.body).some((e) => e.event === 'result') ? demSize() : 'none: ' + r.body.slice(0, 300);
  for (const [what, ring] of [['a strip across the data, corners 30 degrees away', strip], ['the whole world', world]]) {
    r = await gen2({ name: 'wide', files: [1], area: { type: 'Polygon', coordinates: [ring] }, options: { res: 1 }, outputs: { dem: true }, overwrite: true });
    let msg = r.status === 200 ? '' : r.body;
    ev = r.status === 200 ? sseEvents(r.body) : [];
    const last = ev.length ? ev[ev.length - 1] : null;
    check(last && last.event === 'result', `${what}: selects the data: ${msg || JSON.stringify(last)}`);
    if (last && last.event === 'result')
      check(demSize() === whole, `${what}: the DEM is the whole file's, ${whole}: ${demSize()}`);
  }

  // an oversized result is an error event, never an empty result (the stream's cap is 300 kB here)
  r = await request(s2, 'POST', '/api/preview', { headers: J2, body: '{"file":0,"tile":[2,2],"options":{"method":"raw","interval":1}}' });
  ev = sseEvents(r.body);
  const fin = ev.length ? ev[ev.length - 1] : null;
  check(fin && fin.event === 'error' && /MiB/.test(fin.data.message) && !ev.some((e) => e.event === 'result'),
    'an oversized result: an error event saying its size: ' + JSON.stringify(fin).slice(0, 200));
} finally {
  const code = await stopServer(s2);
  check(code === 0, 'second server: clean exit, got ' + code);
}
process.exit(summary());
