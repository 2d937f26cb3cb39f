// tests/vector/serve_vector.mjs ISOHYP LAS OSM TMP: `isohyp serve --vector FILE` (src/cli/cmd_serve.c,
// src/server/http.c): GET /api/options lists the table's vector option as type "files" with
// default "none"; the command line the server shows (POST /api/command) names the server's
// vector file; a request that names other files is refused (400, naming the option): the
// server reads only the files it was started with (its own value, echoed back, is accepted).
import { check, summary, startServer, stopServer, request, auth } from '../web/common.mjs';

const [isohyp, las, osm, tmp] = process.argv.slice(2);
const s = await startServer(isohyp, [las], tmp, ['--vector', osm]);
try {
  const r = await request(s, 'GET', '/api/options', { headers: auth(s) });
  const v = JSON.parse(r.body).options.find((o) => o.name === 'vector');
  check(v && v.type === 'files' && v.default === 'none', `/api/options vector: ${JSON.stringify(v)}`);
  const c = await request(s, 'POST', '/api/command', {
    headers: { ...auth(s), 'Content-Type': 'application/json' }, body: JSON.stringify({ options: { interval: 2.5 } }) });
  const cmd = JSON.parse(c.body).command;
  check(c.status === 200 && cmd.includes(' --vector ' + osm) && cmd.includes('--interval 2.5'), `command: ${cmd}`);
  const bad = await request(s, 'POST', '/api/command', {
    headers: { ...auth(s), 'Content-Type': 'application/json' }, body: JSON.stringify({ options: { vector: '/etc/passwd' } }) });
  check(bad.status === 400 && bad.body.includes('vector') && !bad.body.includes('root:'), `a request naming a file: ${bad.status} ${bad.body}`);
  const echo = await request(s, 'POST', '/api/command', {
    headers: { ...auth(s), 'Content-Type': 'application/json' }, body: JSON.stringify({ options: { vector: osm } }) });
  check(echo.status === 200 && JSON.parse(echo.body).options.vector === osm, `the server's own value echoed: ${echo.status} ${echo.body}`);
} finally {
  await stopServer(s);
}
process.exit(summary());
