// tools/node/validate.mjs FILE: runs the Khronos glTF validator on FILE (.glb
// or .gltf, external resources resolved beside it) and prints its report as
// JSON on stdout. Exit 0 when the report was made (read issues.numErrors and
// issues.numWarnings for the verdict), 2 when the validator could not run.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.mjs FILE.glb|FILE.gltf');
  process.exit(2);
}
try {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  console.log(JSON.stringify(report, null, 2));
} catch (e) {
  console.error(`validate.mjs: ${file}: ${e}`);
  process.exit(2);
}
