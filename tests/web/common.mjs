// tests/web/common.mjs: what the browser and API tests of `isohyp serve` share: start the
// server on a free loopback port (--port 0, the address read from its output), call its
// API, stop it (SIGTERM, waiting for a clean exit), and count checks.
import { spawn } from 'node:child_process';
import http from 'node:http';

export let passed = 0, failed = 0;
export function check(cond, what) {
  if (cond) passed++;
  else { failed++; console.error('FAIL: ' + what); }
  return cond;
}
export function summary() {
  console.log(`${passed} passed, ${failed} failed`);
  return failed === 0 ? 0 : 1;
}

export function startServer(isohyp, inputs, outDir, extra = [], env = {}) {
  return new Promise((resolve, reject) => {
    const proc = spawn(isohyp, ['serve', ...inputs, '--port', '0', '--out', outDir, ...extra],
      { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, ...env } });
    let out = '', err = '';
    const timer = setTimeout(() => { proc.kill('SIGKILL'); reject(new Error('server did not start: ' + out + err)); }, 20000);
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/(127\.0\.0\.1):(\d+)\/\?token=([0-9a-f]{32})/);
      if (m) { clearTimeout(timer); resolve({ proc, host: m[1], port: Number(m[2]), token: m[3], url: m[0], stderr: () => err }); }
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`server exited (${code}): ${out}${err}`)); });
  });
}

export function stopServer(s) {
  return new Promise((resolve) => {
    if (s.proc.exitCode !== null) { resolve(s.proc.exitCode); return; }
    const t = setTimeout(() => { s.proc.kill('SIGKILL'); resolve('killed'); }, 8000);
    s.proc.removeAllListeners('exit');
    s.proc.on('exit', (code) => { clearTimeout(t); resolve(code); });
    s.proc.kill('SIGTERM');
  });
}

// One raw HTTP request: {status, headers, body (string)}. path is sent as is.
export function request(s, method, path, { headers = {}, body, agent } = {}) {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: s.host, port: s.port, method, path, headers, agent }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks).toString('utf8') }));
      res.on('error', reject);
    });
    req.on('error', reject);
    req.setTimeout(30000, () => req.destroy(new Error('timeout ' + path)));
    if (body !== undefined) req.write(body);
    req.end();
  });
}

export const auth = (s) => ({ Authorization: 'Bearer ' + s.token });

// The events of an SSE body: [{event, data}].
export function sseEvents(text) {
  const out = [];
  for (const block of text.split('\n\n')) {
    let event = 'message', data = '';
    for (const line of block.split('\n')) {
      if (line.startsWith('event: ')) event = line.slice(7);
      else if (line.startsWith('data: ')) data += line.slice(6);
    }
    if (data) out.push({ event, data: JSON.parse(data) });
  }
  return out;
}
