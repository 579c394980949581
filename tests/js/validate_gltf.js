// Runs the Khronos glTF validator on each file named on the command line. Prints one line
// per file ("<file>: N errors, M warnings" and the first error messages) and exits 1 when any
// file has an error, 2 when the validator is not installed.
'use strict';
const fs = require('fs');
const path = require('path');
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf-validator is not installed: run scripts/install-deps.sh (npm ci in tests/js)');
  process.exit(2);
}
(async () => {
  let failed = false;
  for (const file of process.argv.slice(2)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      maxIssues: 0,
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)), (err, data) => (err ? reject(err) : resolve(new Uint8Array(data))));
        }),
    });
    const errors = report.issues.numErrors;
    console.log(`${file}: ${errors} errors, ${report.issues.numWarnings} warnings`);
    const seen = new Set();
    for (const m of report.issues.messages) {
      if (m.severity === 0 && !seen.has(m.code)) {
        seen.add(m.code);
        console.log(`  ${m.code}: ${m.message} (${m.pointer || ''})`);
      }
    }
    if (errors > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
})();
