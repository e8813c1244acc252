// The native CLI the suites here run ($MF_NATIVE_BUILD/metricframe, default build/native), the shipped
// example they run it on, and one run as {code, stdout, stderr} (code: the exit status, or the signal).
import { execFile } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const repoDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const buildDir = path.resolve(process.env.MF_NATIVE_BUILD ?? path.join(repoDir, 'build', 'native'));
export const cli = path.join(buildDir, 'metricframe');
export const bobSmall = path.join(repoDir, 'examples', 'meshes', 'bob_small.obj');

export function runCli(args) {
  return new Promise((resolve) => {
    execFile(cli, args, { encoding: 'utf8', timeout: 60000 }, (error, stdout, stderr) =>
      resolve({ code: error ? (error.code ?? error.signal) : 0, stdout, stderr }));
  });
}
