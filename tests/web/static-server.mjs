// A plain static file server that knows nothing of the project: `python3 -m http.server` (the
// README's command), on a free port of 127.0.0.1, for the browser tests.
import { spawn } from 'node:child_process';

/** Serves `dir`; resolves to { url, close() } once the server listens. */
export function staticServer(dir) {
  const proc = spawn('python3', ['-u', '-m', 'http.server', '0', '--bind', '127.0.0.1', '--directory', dir],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => { proc.kill(); reject(new Error(`http.server did not start: ${out}`)); }, 10000);
    proc.on('error', (e) => { clearTimeout(timer); reject(e); });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`http.server exited (${code}): ${out}`)); });
    proc.stderr.resume(); // its request log
    proc.stdout.on('data', (chunk) => {
      out += chunk;
      // "Serving HTTP on 127.0.0.1 port 41234 (http://127.0.0.1:41234/) ..."
      const m = out.match(/port (\d+)/);
      if (m) {
        clearTimeout(timer);
        proc.removeAllListeners('exit');
        resolve({ url: `http://127.0.0.1:${m[1]}/`, close: () => proc.kill() });
      }
    });
  });
}
