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
//
// Files are read as toon25d's player reads them (toon25d.runtime.gltf_data): only
// regular files (a FIFO or a device is refused before it is opened, and checked
// again on the open descriptor), at most MAX_BYTES, and an external resource (a
// buffer or image URI, used or not: the validator asks for every one) only from
// the file's own folder: no URL scheme, no absolute path, no backslash, nothing
// that leaves the folder once percent-escapes, "..", and symbolic links are
// resolved. A refused resource is the validator's IO_ERROR at its URI, with the
// reason ("refusing '../x.bin': it points outside the file's folder").
import { constants } from "node:fs";
import { open, realpath, stat } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

const MAX_BYTES = 512 * 2 ** 20; // the player's MAX_FILE_BYTES and MAX_BUFFER_BYTES
const SCHEME = /^[A-Za-z][A-Za-z0-9+.\-]*:/;

function what(st) {
  if (st.isDirectory()) return "a folder";
  if (st.isFIFO()) return "a FIFO";
  if (st.isCharacterDevice() || st.isBlockDevice()) return "a device";
  if (st.isSocket()) return "a socket";
  return "not a regular file";
}

/** The bytes of a regular file of at most `limit` bytes; never opens or blocks on anything else. */
async function readRegular(file, limit) {
  const before = await stat(file);
  if (!before.isFile()) throw new Error(`is ${what(before)}, not a regular file`);
  const handle = await open(file, constants.O_RDONLY | (constants.O_NONBLOCK || 0));
  try {
    const st = await handle.stat();
    if (!st.isFile()) throw new Error(`is ${what(st)}, not a regular file`);
    if (st.size > limit) throw new Error(`is ${st.size} bytes, over the ${limit}-byte limit`);
    const bytes = new Uint8Array(st.size);
    let got = 0;
    while (got < st.size) {
      const { bytesRead } = await handle.read(bytes, got, st.size - got, got);
      if (bytesRead === 0) throw new Error(`shrank to ${got} bytes while it was read`);
      got += bytesRead;
    }
    return bytes;
  } finally {
    await handle.close();
  }
}

const quote = (s) => `'${String(s).replace(/\\/g, "\\\\").replace(/'/g, "\\'")}'`;

/** The path of external resource `uri` of a file in `folder`, or an Error saying why it is refused. */
async function insideFolder(folder, uri) {
  if (SCHEME.test(uri) || uri.startsWith("//")) {
    throw new Error(`refusing ${quote(uri)}: only files next to the file can be read (no network, no URL schemes)`);
  }
  let rel;
  try {
    rel = decodeURIComponent(uri);
  } catch {
    throw new Error(`refusing ${quote(uri)}: a malformed percent-escape`);
  }
  if (rel.includes("\0") || rel.startsWith("/") || rel.startsWith("\\") || path.isAbsolute(rel)) {
    throw new Error(`refusing ${quote(uri)}: absolute paths are not allowed`);
  }
  if (rel.includes("\\")) throw new Error(`refusing ${quote(uri)}: a backslash is not a path separator in a URI (use /)`);
  const base = await realpath(folder);
  const lexical = path.resolve(base, rel);
  if (lexical !== base && !lexical.startsWith(base + path.sep)) {
    throw new Error(`refusing ${quote(uri)}: it points outside the file's folder`);
  }
  let full;
  try {
    full = await realpath(lexical);
  } catch (err) {
    throw new Error(`cannot read ${quote(uri)}: ${err.code === "ENOENT" ? "no such file" : err.message}`);
  }
  if (full === base) throw new Error(`refusing ${quote(uri)}: it names the file's folder, not a file in it`);
  if (!full.startsWith(base + path.sep)) throw new Error(`refusing ${quote(uri)}: it points outside the file's folder`);
  return full;
}

async function readResource(folder, uri) {
  const full = await insideFolder(folder, uri);
  try {
    return await readRegular(full, MAX_BYTES);
  } catch (err) {
    throw new Error(err.code ? `cannot read ${quote(uri)}: ${err.message}` : `refusing ${quote(uri)}: it ${err.message}`);
  }
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: validate.mjs FILE...");
  process.exit(2);
}

const reports = [];
for (const file of files) {
  let bytes;
  try {
    bytes = await readRegular(file, MAX_BYTES);
  } catch (err) {
    console.error(`validate.mjs: cannot read ${file}: ${err.message}`);
    process.exit(2);
  }
  try {
    const report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 1000,
      // External resources (.bin, images next to a .gltf) are read from the file's folder only.
      externalResourceFunction: (uri) => readResource(path.dirname(path.resolve(file)), uri),
    });
    reports.push(report);
  } catch (err) {
    console.error(`validate.mjs: the validator refused ${file}: ${err}`);
    process.exit(2);
  }
}
process.stdout.write(JSON.stringify(files.length === 1 ? reports[0] : reports, null, 2) + "\n");
