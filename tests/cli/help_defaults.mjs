// tests/cli/help_defaults.mjs ISOHYP DEFAULTS.tsv TMP: every default that `isohyp CMD
// --help` prints, and every default of GET /api/options, equals the library's (DEFAULTS.tsv,
// printed by tests/unit/test_library_defaults.c --print from the *_options_default()
// functions). A help default without a library counterpart must be in CLI_ONLY below
// (values the command line alone has: a port, a folder name, a band, "today").
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import { check, summary, startServer, stopServer, request, auth } from '../web/common.mjs';

const [isohyp, tsv, tmp] = process.argv.slice(2);
const lib = new Map(); // "cmd --opt" -> value
for (const line of fs.readFileSync(tsv, 'utf8').split('\n')) {
  if (!line) continue;
  const [cmd, opt, value] = line.split('\t');
  lib.set(cmd + ' ' + opt, value);
}
const CLI_ONLY = new Set(['map --date', 'contours --band', 'score --band', 'serve --port',
  'serve --host', 'serve --out', 'demo --output', 'demo --seed', 'demo --size',
  'demo --density', 'magnetic --height-km']);
const COMMANDS = ['map', 'contours', 'dem', 'score', 'serve', 'demo', 'info', 'points', 'magnetic'];

// The help's options with the text that belongs to each (its line and the indented lines
// after it), and the "default X" they print (not "default:" nor "(default)").
function helpDefaults(cmd) {
  const text = execFileSync(isohyp, [cmd, '--help']).toString();
  const out = [];
  let cur = null;
  for (const line of text.split('\n')) {
    const m = line.match(/^\s{1,4}(?:-[a-zA-Z], )?(--[a-z][a-z0-9-]*)/);
    if (m) { cur = { opt: m[1], text: line }; out.push(cur); }
    else if (cur && /^\s{6,}\S/.test(line)) cur.text += ' ' + line.trim();
    else cur = null;
  }
  const found = [];
  for (const o of out) {
    const re = /(?:\(|, )default\s+([^\s;:)]+)/g; // "(default X" or ", default X"
    let d;
    while ((d = re.exec(o.text))) found.push({ opt: o.opt, value: d[1].replace(/,$/, '') });
  }
  return found;
}

let seen = 0;
for (const cmd of COMMANDS) {
  for (const { opt, value } of helpDefaults(cmd)) {
    const key = cmd + ' ' + opt;
    seen++;
    if (CLI_ONLY.has(key)) continue;
    check(lib.has(key), `${key} prints default ${value}, which the library has no default for`);
    if (lib.has(key)) check(value === lib.get(key), `${key}: --help says ${value}, the library ${lib.get(key)}`);
  }
}
// every library default of a command is printed by its help
for (const key of lib.keys()) {
  const [cmd, opt] = key.split(' ');
  if (cmd === 'api') continue;
  check(helpDefaults(cmd).some((d) => d.opt === opt), `${key}: the library's default is not in --help`);
}
check(seen > 40, `defaults read from the help texts: ${seen}`);

// GET /api/options
const s = await startServer(isohyp, [], tmp);
try {
  const r = await request(s, 'GET', '/api/options', { headers: auth(s) });
  const opts = JSON.parse(r.body).options;
  check(Array.isArray(opts) && opts.length > 10, 'GET /api/options lists the options');
  for (const o of opts) {
    const want = lib.get('api ' + o.name);
    const got = typeof o.default === 'boolean' ? (o.default ? 'on' : 'off') : String(o.default);
    check(want !== undefined && got === want, `/api/options ${o.name}: default ${got}, the library ${want}`);
  }
  check(opts.length === [...lib.keys()].filter((k) => k.startsWith('api ')).length, 'every option of the table in /api/options');
} finally {
  await stopServer(s);
}
process.exit(summary());
