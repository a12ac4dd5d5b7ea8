#!/usr/bin/env node
// Run the Khronos glTF-Validator on glTF/GLB files and print its reports as JSON.
//
//   node tools/gltf-validator/validate.mjs FILE...
//
// One file: its report object. Several: a JSON array of reports, in argument
// order. Each report is the validator's own (validator.version, issues.numErrors,
// issues.numWarnings, issues.messages, info, ...). Exit status 0 when every
// file was validated (whatever the issues say), 2 when a file could not be read
// or the validator refused it (the message goes to stderr).
// Install once with `npm ci --prefix tools/gltf-validator`.
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: validate.mjs FILE...");
  process.exit(2);
}

const reports = [];
for (const file of files) {
  let bytes;
  try {
    bytes = new Uint8Array(await readFile(file));
  } catch (err) {
    console.error(`validate.mjs: cannot read ${file}: ${err.message}`);
    process.exit(2);
  }
  try {
    const report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 1000,
      // External resources (.bin, images next to a .gltf) are read from the file's folder.
      externalResourceFunction: (uri) =>
        readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
    });
    reports.push(report);
  } catch (err) {
    console.error(`validate.mjs: the validator refused ${file}: ${err}`);
    process.exit(2);
  }
}
process.stdout.write(JSON.stringify(files.length === 1 ? reports[0] : reports, null, 2) + "\n");
