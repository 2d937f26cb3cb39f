// bench/bench_preview_layers.mjs: what the base map's layers (issue 13 item 9,
// src/server/preview_layers.c) add to the preview round trip of `isohyp serve`, through
// its HTTP API as the web app drives it: the time from POST /api/preview to its "result"
// event, median of RUNS parameter changes each, after one warm-up preview (the DEM window
// and the hillshade then come from the server's cache), for
//   contours   "layers": false, a new contour interval each time (today's preview)
//   layer opt  "layers": true, a new water-min-area each time: the map run makes the
//              layers again every time (the worst case)
//   contour opt "layers": true, a new interval each time: the layers' options are
//              unchanged, so the layers come from the cache
// each case after a warm-up preview of its own, and the ratios to the first. Usage: node bench_preview_layers.mjs ISOHYP LAS TILE_I TILE_J RUNS
import { startServer, stopServer, request, auth, sseEvents } from '../tests/web/common.mjs';
import os from 'node:os';
import fs from 'node:fs';
import path from 'node:path';

const [isohyp, las, ti, tj, runsArg] = process.argv.slice(2);
const runs = Number(runsArg || 5);
const out = fs.mkdtempSync(path.join(os.tmpdir(), 'bench-layers-'));
const s = await startServer(isohyp, [las], out);
const J = { ...auth(s), 'Content-Type': 'application/json' };
const median = (v) => { const a = [...v].sort((x, y) => x - y); return a[Math.floor(a.length / 2)]; };
async function preview(options, layers) {
  const t0 = process.hrtime.bigint();
  const r = await request(s, 'POST', '/api/preview', { headers: J, body: JSON.stringify({ file: 0, tile: [Number(ti), Number(tj)], options, layers }) });
  const ms = Number(process.hrtime.bigint() - t0) / 1e6;
  const ev = r.status === 200 ? sseEvents(r.body) : [];
  const last = ev[ev.length - 1];
  if (!last || last.event !== 'result') throw new Error('preview: ' + r.status + ' ' + r.body.slice(0, 300));
  return { ms, d: last.data };
}
const rows = [];
try {
  await preview({ interval: 5 }, false); // warm-up: the DEM window and the hillshade cached
  const cases = [
    ['contours', (k) => [{ interval: 4.5 - 0.25 * k }, false]],
    ['layer opt', (k) => [{ 'water-min-area': 60 + k }, true]],
    ['contour opt', (k) => [{ interval: 4.5 - 0.25 * k, 'water-min-area': 60 }, true]],
  ];
  for (const [name, opts] of cases) {
    await preview(...opts(-1)); // warm-up of the case (the layers of its options cached)
    const times = [], layerMs = [];
    let last = null;
    for (let k = 0; k < runs; k++) {
      const p = await preview(...opts(k));
      times.push(p.ms);
      layerMs.push(p.d.stats.ms.layers || 0);
      last = p.d;
    }
    rows.push({ name, median: median(times), min: Math.min(...times), max: Math.max(...times), layers: median(layerMs),
      features: last.stats.layer_features, cached: last.layers_cached });
  }
} finally {
  await stopServer(s);
  fs.rmSync(out, { recursive: true, force: true });
}
console.log(`preview of the test area around tile ${ti},${tj} of ${path.basename(las)}, median of ${runs} parameter changes, ${os.cpus().length} cores`);
if (process.env.BENCH_JSON) fs.writeFileSync(process.env.BENCH_JSON, JSON.stringify(rows));
for (const r of rows)
  console.log(`  ${r.name.padEnd(12)} ${r.median.toFixed(0)} ms (min ${r.min.toFixed(0)}, max ${r.max.toFixed(0)}; layers ${r.layers.toFixed(0)} ms${r.cached ? ', cached' : ''})` +
    `  ratio ${(r.median / rows[0].median).toFixed(2)}  ${JSON.stringify(r.features)}`);
