// bench/bench_preview.mjs: how long the tuning loop of `isohyp serve` takes, measured
// through its HTTP API as the web app drives it: after a parameter change (the contour
// interval, a new value each time), the time from POST /api/preview until the "result"
// event of a 3 x 3-tile test area (the chosen tile and its 8 neighbours) has arrived,
// median of RUNS changes per method, after one warm-up preview. The targets on
// the 2-core machine: 1 s for smooth, 3 s for optimize. A method the build lacks (its
// preview ends with an "unsupported" error, optimize until it lands) is reported as
// unavailable. Usage: node bench_preview.mjs ISOHYP DEM.tif TILE_I TILE_J RUNS [METHOD...]
import { startServer, stopServer, request, auth, sseEvents } from '../tests/web/common.mjs';
import os from 'node:os';
import fs from 'node:fs';
import path from 'node:path';

const [isohyp, dem, ti, tj, runsArg, ...methodsArg] = process.argv.slice(2);
const runs = Number(runsArg || 5);
const methods = methodsArg.length ? methodsArg : ['raw', 'smooth', 'naive', 'optimize'];
const out = fs.mkdtempSync(path.join(os.tmpdir(), 'bench-preview-'));
const s = await startServer(isohyp, [dem], out);
const J = { ...auth(s), 'Content-Type': 'application/json' };
const median = (v) => { const a = [...v].sort((x, y) => x - y); return a[Math.floor(a.length / 2)]; };
async function preview(options) {
  const t0 = process.hrtime.bigint();
  const r = await request(s, 'POST', '/api/preview', { headers: J, body: JSON.stringify({ file: 0, tile: [Number(ti), Number(tj)], options }) });
  const ms = Number(process.hrtime.bigint() - t0) / 1e6;
  const ev = r.status === 200 ? sseEvents(r.body) : [];
  const last = ev[ev.length - 1];
  return { ms, last, status: r.status, body: r.body };
}
const rows = [];
try {
  for (const method of methods) {
    const warm = await preview({ method, interval: 5 });
    if (!warm.last || warm.last.event !== 'result') {
      const why = warm.last ? warm.last.data.message : `HTTP ${warm.status} ${warm.body.slice(0, 120)}`;
      const unsupported = warm.last && warm.last.data.code === 'unsupported';
      rows.push({ method, unavailable: unsupported ? 'not in this build: ' + why : 'failed: ' + why });
      continue;
    }
    const times = [], server = [];
    for (let k = 0; k < runs; k++) {
      const p = await preview({ method, interval: 4.5 - 0.25 * k }); // a change every time
      if (!p.last || p.last.event !== 'result') throw new Error(method + ': ' + JSON.stringify(p.last));
      times.push(p.ms);
      const m = p.last.data.stats.ms;
      server.push(m.read + m.tiles + m.hillshade + m.geojson);
    }
    const d = (await preview({ method, interval: 5 })).last.data;
    rows.push({ method, median_ms: median(times), min_ms: Math.min(...times), max_ms: Math.max(...times),
      server_median_ms: median(server), cells: d.stats.cells, tiles: d.tiles.length, threads: d.stats.threads,
      S: d.score && d.score.S, mse: d.score && d.score.mse });
  }
} finally {
  await stopServer(s);
  fs.rmSync(out, { recursive: true, force: true });
}
const target = { smooth: 1000, optimize: 3000 };
console.log(`preview of a 3 x 3-tile test area of ${path.basename(dem)}, tile ${ti},${tj}, median of ${runs} parameter changes, ${os.cpus().length} cores`);
for (const r of rows) {
  if (r.unavailable) { console.log(`  ${r.method.padEnd(9)} unavailable (${r.unavailable})`); continue; }
  const t = target[r.method] ? `  target ${target[r.method]} ms: ${r.median_ms <= target[r.method] ? 'met' : 'MISSED'}` : '';
  console.log(`  ${r.method.padEnd(9)} ${r.median_ms.toFixed(0)} ms (min ${r.min_ms.toFixed(0)}, max ${r.max_ms.toFixed(0)}; server ${r.server_median_ms.toFixed(0)} ms) ` +
    `${r.tiles} tiles, ${r.cells} cells, ${r.threads} threads, S ${r.S === null ? 'n/a' : r.S.toPrecision(4)}${t}`);
}
