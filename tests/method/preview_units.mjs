// tests/method/preview_units.mjs ISOHYP DEM.tif CONTOURS_4326.geojson INTERVAL_M TMP: the
// preview of `isohyp serve` (POST /api/preview, method smooth) and `isohyp contours` on the
// same DEM in US feet draw the same contours. CONTOURS_4326 is `isohyp contours` output
// reprojected to EPSG:4326 by ogr2ogr (GDAL/PROJ, independently of isohyp's own transform).
//
// What "the same" means, and why the tolerance: both take their lines from marching
// squares on the same smoothed cells (the preview's window has the smoothing radius as a
// margin, so its tile cores have exactly the whole DEM's values) and simplify them by RDP
// with the same 0.1 m tolerance, the preview per tile, contours per whole line. The kept
// vertices of an RDP line are vertices of the raw line and every raw vertex lies within
// the tolerance of the kept line, so each vertex of either set lies within 0.1 m of the
// other's line of the same level; the preview writes degrees with 7 decimals (at most
// 0.006 m here). Tolerance 0.1 + 0.01 m. Both must also have the same levels, in metres
// (k * INTERVAL_M, written in feet).
import fs from 'node:fs';
import { check, summary, startServer, stopServer, request, auth, sseEvents } from '../web/common.mjs';

const [isohyp, dem, ref, intervalArg, tmp] = process.argv.slice(2);
const interval = Number(intervalArg);
const FOOT = 0.3048;
const TOL = 0.11;

const s = await startServer(isohyp, [dem], tmp);
let code = 1;
try {
  const J = { ...auth(s), 'Content-Type': 'application/json' };
  const body = JSON.stringify({ file: 0, tile: [1, 0], options: { method: 'smooth', interval, iterations: 3 } });
  const r = await request(s, 'POST', '/api/preview', { headers: J, body });
  const ev = sseEvents(r.body), res = ev.length && ev[ev.length - 1].data;
  check(ev.length && ev[ev.length - 1].event === 'result', 'a preview result: ' + r.body.slice(0, 300));
  const pre = res.contours.features;
  const cli = JSON.parse(fs.readFileSync(ref, 'utf8')).features;
  check(pre.length > 20, `the preview has contours (${pre.length})`);
  // local metres around the area (an equirectangular approximation: over 0.4 km its
  // error is far below a millimetre per 0.1 m)
  const lat0 = pre[0].geometry.coordinates[0][1];
  const kx = 111320 * Math.cos(lat0 * Math.PI / 180), ky = 110574;
  const xy = (p) => [p[0] * kx, p[1] * ky];
  const byLevel = (fs_) => {
    const m = new Map();
    for (const f of fs_) {
      const key = Math.round(f.properties.level * 1e6) / 1e6;
      if (!m.has(key)) m.set(key, []);
      m.get(key).push(f.geometry.coordinates.map(xy));
    }
    return m;
  };
  const P = byLevel(pre), C = byLevel(cli);
  // levels: the preview's are the contours' and lie on INTERVAL_M metres, written in feet
  const onGrid = [...P.keys()].every((l) => Math.abs(l * FOOT / interval - Math.round(l * FOOT / interval)) < 1e-6);
  check(onGrid, 'preview levels on the metre interval (in feet): ' + [...P.keys()].slice(0, 5));
  check([...P.keys()].every((l) => C.has(l)), 'every preview level is one of the contours\' levels');
  check(pre.every((f) => f.properties.index === (Math.round(f.properties.level * FOOT / interval) % 5 === 0)),
    'index contours every 5th metre level');
  const segDist = (p, a, b) => {
    const dx = b[0] - a[0], dy = b[1] - a[1], L = dx * dx + dy * dy;
    let t = L > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L : 0;
    t = Math.max(0, Math.min(1, t));
    return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
  };
  const near = (p, lines) => {
    let d = Infinity;
    for (const l of lines) for (let i = 0; i + 1 < l.length; i++) d = Math.min(d, segDist(p, l[i], l[i + 1]));
    return d;
  };
  // the preview's vertices against the contours' lines
  let worst = 0, n = 0;
  for (const [lv, lines] of P) for (const l of lines) for (const p of l) {
    worst = Math.max(worst, near(p, C.get(lv) || []));
    n++;
  }
  check(worst <= TOL, `preview vertices within ${TOL} m of the contours' lines: worst ${worst.toFixed(4)} m of ${n}`);
  // the contours' vertices inside the preview's tiles (less 1 m) against the preview's lines
  const [[s0, w0], [n0, e0]] = res.hillshade.bounds;
  const [bx0, by0] = xy([w0, s0]), [bx1, by1] = xy([e0, n0]);
  let worst2 = 0, n2 = 0;
  for (const [lv, lines] of C) for (const l of lines) for (const p of l) {
    if (p[0] < bx0 + 1 || p[0] > bx1 - 1 || p[1] < by0 + 1 || p[1] > by1 - 1) continue;
    worst2 = Math.max(worst2, near(p, P.get(lv) || []));
    n2++;
  }
  check(n2 > 100 && worst2 <= TOL, `contours' vertices within ${TOL} m of the preview's lines: worst ${worst2.toFixed(4)} m of ${n2}`);
  console.log(`preview ${pre.length} lines, contours ${cli.length}; worst ${worst.toFixed(4)} / ${worst2.toFixed(4)} m`);
  code = summary();
} finally {
  await stopServer(s);
}
process.exit(code);
