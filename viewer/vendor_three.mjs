// Vendors three.js for the viewer: bundles the three.js classes that assets/viewer/viewer.js
// uses (every `T.Name` in it) and OrbitControls into one minified script that defines the
// global RapierRodsThree, writes it to assets/vendor/three/ with three's LICENSE, and notes
// the versions. The Rust crate inlines that file into every viewer.html (include_str!), so
// the page needs no network and no module loading.
//
// Run from this folder after `npm ci`: `npm run vendor`. Commit what it writes.

import { build, version as esbuildVersion } from 'esbuild';
import { readFileSync, writeFileSync, copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, '..');
const out = join(root, 'assets', 'vendor', 'three');
const threeDir = join(here, 'node_modules', 'three');
const three = JSON.parse(readFileSync(join(threeDir, 'package.json'), 'utf8'));

const viewer = readFileSync(join(root, 'assets', 'viewer', 'viewer.js'), 'utf8');
const used = [...new Set([...viewer.matchAll(/\bT\.([A-Z]\w*)/g)].map((m) => m[1]))].sort();
const fromThree = used.filter((n) => n !== 'OrbitControls');
const entry = [
  `export { ${fromThree.join(', ')} } from 'three';`,
  "export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';",
].join('\n');

const result = await build({
  stdin: { contents: entry, resolveDir: here, sourcefile: 'three-entry.js' },
  bundle: true,
  minify: true,
  format: 'iife',
  globalName: 'RapierRodsThree',
  legalComments: 'inline',
  target: 'es2020',
  write: false,
  logLevel: 'warning',
});
const header = `/* three.js r${three.version.split('.')[1]} (npm three@${three.version}) with OrbitControls, `
  + `bundled by viewer/vendor_three.mjs with esbuild ${esbuildVersion}. MIT licence: LICENSE beside this file. */\n`;
const code = header + result.outputFiles[0].text;
for (const bad of ['</script', '<!--']) {
  if (code.toLowerCase().includes(bad)) throw new Error(`the bundle contains ${bad}: the Rust side escapes it, but check why`);
}

mkdirSync(out, { recursive: true });
writeFileSync(join(out, 'three-orbit.iife.min.js'), code);
copyFileSync(join(threeDir, 'LICENSE'), join(out, 'LICENSE'));
writeFileSync(join(out, 'README.md'), `# three.js, vendored for the viewer

- Package: \`three@${three.version}\` from the npm registry (three.js r${three.version.split('.')[1]}), MIT licence (\`LICENSE\`, copied from the package).
- File: \`three-orbit.iife.min.js\`, ${code.length} bytes: the classes below and
  \`examples/jsm/controls/OrbitControls.js\`, bundled and minified by esbuild ${esbuildVersion} as one
  script that defines the global \`RapierRodsThree\`. \`src/app/viewer/html.rs\` inlines it into every
  \`viewer.html\`.
- Made by \`viewer/vendor_three.mjs\` (\`cd viewer && npm ci && npm run vendor\`), which takes the
  names from \`assets/viewer/viewer.js\` (every \`T.Name\`): re-run it after the viewer starts using
  another class, or after raising the versions in \`viewer/package.json\`.

Exports: ${used.join(', ')}.
`);
console.log(`wrote ${join(out, 'three-orbit.iife.min.js')} (${code.length} bytes, ${used.length} exports)`);
