// glb_container.js: the GLB binary container, parsed and checked (glTF 2.0, section 4.4).
//
// The JavaScript port of toon25d.runtime's glb_container.py (parse_json, parse_glb), check for
// check and in the same order. A GLB is a 12-byte header (magic "glTF", version 2, total length),
// a JSON chunk, and optionally a BIN chunk. Every length is checked against what is really there
// before anything is read, the JSON must be UTF-8 with an object at the top, and sizes are capped
// so that a hostile file cannot make the loader allocate without bound. (The Python module's
// read_regular, which reads a file from disk, has no counterpart: the page is given bytes.)

import { LoadError } from "toon25d-errors";
import { isObject } from "toon25d-json-at";

const MAGIC = 0x46546c67; // "glTF"
const CHUNK_JSON = 0x4e4f534a; // "JSON"
const CHUNK_BIN = 0x004e4942; // "BIN\0"
export const MAX_FILE_BYTES = 512 * 2 ** 20;
const MAX_JSON_BYTES = 64 * 2 ** 20;
// Python's json module gives up (RecursionError) somewhat under its recursion limit of 1000;
// no glTF needs a tenth of this.
const MAX_JSON_DEPTH = 500;

function jsonDepth(root) {
  // Iterative: a hostile document must not overflow the stack here either.
  const stack = [[root, 1]];
  while (stack.length) {
    const [v, d] = stack.pop();
    if (d > MAX_JSON_DEPTH) return d;
    if (v !== null && typeof v === "object") {
      for (const c of Array.isArray(v) ? v : Object.values(v)) {
        if (c !== null && typeof c === "object") stack.push([c, d + 1]);
      }
    }
  }
  return 0;
}

/** The glTF JSON object from bytes (UTF-8, no NaN, an object at the top). */
export function parseJson(bytes, where = "JSON chunk") {
  let text;
  try {
    text = new TextDecoder("utf-8", { fatal: true, ignoreBOM: true }).decode(bytes);
  } catch {
    throw new LoadError(where, "not UTF-8 text");
  }
  text = text.replace(/[ \t\r\n\x00]+$/, ""); // the spec pads the chunk with spaces
  let doc;
  try {
    doc = JSON.parse(text);
  } catch (e) {
    if (e instanceof RangeError) throw new LoadError(where, "JSON nested too deeply");
    throw new LoadError(where, `not valid JSON: ${e.message}`);
  }
  if (jsonDepth(doc)) throw new LoadError(where, "JSON nested too deeply");
  if (!isObject(doc)) {
    const name = doc === null ? "NoneType" : Array.isArray(doc) ? "list" : typeof doc === "string" ? "str"
      : typeof doc === "boolean" ? "bool" : Number.isInteger(doc) ? "int" : "float";
    throw new LoadError(where, `the top level must be a JSON object, got ${name}`);
  }
  return doc;
}

/** [JSON document, BIN chunk (Uint8Array) or null] of a GLB. */
export function parseGlb(bytes) {
  const size = bytes.length;
  if (size > MAX_FILE_BYTES) throw new LoadError("header", `file is ${size} bytes, over the ${MAX_FILE_BYTES}-byte limit`);
  if (size < 12) throw new LoadError("header", `file is ${size} bytes, too short for a GLB header (12 bytes)`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const magic = view.getUint32(0, true);
  const version = view.getUint32(4, true);
  const length = view.getUint32(8, true);
  if (magic !== MAGIC) {
    const head = Array.from(bytes.subarray(0, 4), (b) => String.fromCharCode(b)).join("");
    throw new LoadError("header", `not a GLB file (magic ${JSON.stringify(head)}, expected "glTF")`);
  }
  if (version !== 2) throw new LoadError("header", `GLB version ${version}, only version 2 is supported`);
  if (length !== size) {
    const what = length > size ? "truncated" : "has trailing bytes";
    throw new LoadError("header", `length field says ${length} bytes but the file has ${size} (${what})`);
  }
  const chunks = [];
  let offset = 12;
  while (offset < size) {
    const n = chunks.length;
    if (size - offset < 8) {
      throw new LoadError(`chunk ${n}`, `header at byte ${offset} cut off (${size - offset} bytes left, need 8)`);
    }
    const chunkLength = view.getUint32(offset, true);
    const chunkType = view.getUint32(offset + 4, true);
    const start = offset + 8;
    if (chunkLength > size - start) {
      throw new LoadError(`chunk ${n}`, `length ${chunkLength} at byte ${offset} runs past the end of the file (${size - start} bytes left)`);
    }
    chunks.push([chunkType, bytes.subarray(start, start + chunkLength)]);
    offset = start + chunkLength;
  }
  if (!chunks.length || chunks[0][0] !== CHUNK_JSON) throw new LoadError("JSON chunk", "the first chunk must be the JSON chunk");
  const jsonBytes = chunks[0][1];
  if (jsonBytes.length > MAX_JSON_BYTES) {
    throw new LoadError("JSON chunk", `${jsonBytes.length} bytes, over the ${MAX_JSON_BYTES}-byte limit`);
  }
  const doc = parseJson(jsonBytes);
  let bin = null;
  for (let n = 1; n < chunks.length; n++) {
    const [type, payload] = chunks[n];
    if (type === CHUNK_JSON) throw new LoadError(`chunk ${n}`, "a second JSON chunk");
    if (type === CHUNK_BIN) {
      if (n !== 1) throw new LoadError(`chunk ${n}`, "the BIN chunk must come right after the JSON chunk");
      bin = payload;
    }
    // Chunks of other types are ignored, as the spec says.
  }
  return [doc, bin];
}
