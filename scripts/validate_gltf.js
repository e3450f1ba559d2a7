#!/usr/bin/env node
// Validate glTF/GLB files with the Khronos glTF validator (offline).
// Usage: node scripts/validate_gltf.js file.glb [...]
// Prints one JSON report per file ({file, errors, warnings, infos, messages}) as a JSON array,
// and exits 1 when any file has errors.
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 200,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(path.dirname(file), decodeURI(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  const issues = report.issues;
  return {
    file,
    errors: issues.numErrors,
    warnings: issues.numWarnings,
    infos: issues.numInfos,
    messages: issues.messages.map((m) => ({ code: m.code, message: m.message, severity: m.severity, pointer: m.pointer })),
  };
}

(async () => {
  const files = process.argv.slice(2);
  if (!files.length) {
    console.error("usage: node scripts/validate_gltf.js file.glb [...]");
    process.exit(2);
  }
  const reports = [];
  for (const f of files) reports.push(await validate(f));
  console.log(JSON.stringify(reports, null, 1));
  process.exit(reports.some((r) => r.errors > 0) ? 1 : 0);
})().catch((e) => { console.error(String(e)); process.exit(2); });
