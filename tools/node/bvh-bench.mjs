// tools/node/bvh-bench.mjs DIR [--repeat N]: the reference for `saae bench io
// --peer`. Reads every .bvh under DIR (recursively, as `saae bench io` finds
// them) into memory first, then times three.js's BVHLoader.parse over all
// the texts N times (default 3), as a web viewer parses a file it has
// fetched, and prints one JSON line: files, bytes, frames, the fastest pass
// in seconds and MB/s. The fastest pass counts, as in `saae bench io`: the
// machine is shared, and the first pass also warms V8's compiler.
import fs from 'node:fs';
import path from 'node:path';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

const args = process.argv.slice(2);
let repeat = 3;
let dir = null;
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--repeat') repeat = Number(args[++i]);
  else dir = args[i];
}
if (!dir || !Number.isInteger(repeat) || repeat < 1) {
  console.error('usage: node bvh-bench.mjs DIR [--repeat N]');
  process.exit(2);
}
const files = fs
  .readdirSync(dir, { recursive: true, withFileTypes: true })
  .filter((e) => e.isFile() && path.extname(e.name) === '.bvh')
  .map((e) => path.join(e.parentPath ?? e.path, e.name))
  .sort();
if (!files.length) {
  console.error(`bvh-bench: no .bvh files under ${dir}`);
  process.exit(1);
}
const texts = files.map((f) => fs.readFileSync(f, 'utf8'));
const bytes = files.reduce((n, f) => n + fs.statSync(f).size, 0);
const loader = new BVHLoader();
let best = Infinity;
let frames = 0;
for (let r = 0; r < repeat; ++r) {
  let n = 0;
  const t0 = process.hrtime.bigint();
  for (const t of texts) {
    const res = loader.parse(t);
    n += res.clip.tracks.length ? res.clip.tracks[0].times.length : 0;
  }
  best = Math.min(best, Number(process.hrtime.bigint() - t0) * 1e-9);
  frames = n;
}
console.log(JSON.stringify({ files: files.length, bytes, frames, seconds: best, mb_per_s: bytes / 1e6 / best }));
