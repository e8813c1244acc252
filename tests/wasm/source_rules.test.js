// Issue 8's rules for the browser code, checked over the sources: no eval or Function constructor,
// and no HTML parsing of strings (innerHTML and friends), so user content (file names, design text)
// can only ever reach the page as text.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const kForbidden = [/\binnerHTML\b/, /\bouterHTML\b/, /\binsertAdjacentHTML\b/, /\bdocument\.write\b/,
  /(^|[^.\w])eval\s*\(/, /\bnew\s+Function\s*\(/, /\bsetTimeout\s*\(\s*['"`]/, /\bsetInterval\s*\(\s*['"`]/];

function jsFiles(dir) {
  const out = [];
  for (const name of readdirSync(dir)) {
    const p = join(dir, name);
    if (statSync(p).isDirectory()) out.push(...jsFiles(p));
    else if (/\.(m?js)$/.test(name)) out.push(p);
  }
  return out;
}

test('web/ and wasm/ use no eval and no HTML-from-string APIs', () => {
  const files = [...jsFiles(join(root, 'web', 'src')), ...jsFiles(join(root, 'wasm')).filter((f) => !f.includes('/cmake/'))];
  assert.ok(files.length >= 10, `found ${files.length} source files`);
  const hits = [];
  for (const f of files) {
    const lines = readFileSync(f, 'utf8').split('\n');
    lines.forEach((line, i) => {
      const code = line.replace(/\/\/.*$/, '');  // comments may name the rule
      for (const re of kForbidden) if (re.test(code)) hits.push(`${f.slice(root.length + 1)}:${i + 1}: ${line.trim()}`);
    });
  }
  assert.deepEqual(hits, []);
});
