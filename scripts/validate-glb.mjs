#!/usr/bin/env node
// Validates .glb files with the Khronos glTF-Validator (npm package `gltf-validator`).
//
// Usage: node scripts/validate-glb.mjs FILE.glb [FILE.glb ...]
//
// Prints, per file, the numbers of errors, warnings, infos and hints, and every error and
// warning with its code and JSON pointer. Exits 1 if any file has an error (or cannot be read),
// 2 if the validator package is missing, else 0.
//
// The package is looked up in tools/gltf-validator (installed with
// `npm install --prefix tools/gltf-validator gltf-validator`), then in $GLTF_VALIDATOR_DIR, then
// wherever Node's own resolution finds it.
import { createRequire } from 'node:module';
import { readFile } from 'node:fs/promises';
import path from 'node:path';

function loadValidator() {
  const places = [new URL('../tools/gltf-validator/', import.meta.url).pathname];
  if (process.env.GLTF_VALIDATOR_DIR) places.push(path.resolve(process.env.GLTF_VALIDATOR_DIR) + '/');
  places.push(process.cwd() + '/');
  for (const dir of places) {
    try {
      return createRequire(dir)('gltf-validator');
    } catch (e) {
      if (e.code !== 'MODULE_NOT_FOUND') throw e;
    }
  }
  return null;
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node scripts/validate-glb.mjs FILE.glb [FILE.glb ...]');
  process.exit(2);
}
const validator = loadValidator();
if (!validator) {
  console.error(
    'gltf-validator is not installed: run `npm install --prefix tools/gltf-validator gltf-validator`',
  );
  process.exit(2);
}

let failed = false;
for (const file of files) {
  let report;
  try {
    const bytes = new Uint8Array(await readFile(file));
    report = await validator.validateBytes(bytes, { uri: path.basename(file), maxIssues: 1000 });
  } catch (e) {
    console.error(`${file}: cannot validate: ${e}`);
    failed = true;
    continue;
  }
  const s = report.issues;
  console.log(
    `${file}: glTF-Validator ${report.validatorVersion}: ${s.numErrors} errors, ` +
      `${s.numWarnings} warnings, ${s.numInfos} infos, ${s.numHints} hints`,
  );
  const names = ['error', 'warning', 'info', 'hint'];
  for (const m of s.messages) {
    if (m.severity <= 1 || process.env.VALIDATE_GLB_VERBOSE) {
      console.log(`  ${names[m.severity]} ${m.code} at ${m.pointer ?? '(file)'}: ${m.message}`);
    }
  }
  if (s.numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
