// gltf_data.js: a glTF's binary data (buffers, buffer views, accessors) read through bounds checks.
//
// The JavaScript port of toon25d.runtime's gltf_data.py (GltfData), check for check and message for
// message. An accessor is read only after its type, component type, count, buffer view, stride and
// byte range have been checked against the file and against what the caller will use it as, and
// every read counts against a cap on the data one file may make the player hold. It reads only the
// bytes it is given: an external buffer is refused unless it is a data: URI (as the Python loader's
// `load_bytes`, which has no folder to read side files from), so it never makes a request.

import { hasOwn } from "toon25d-json-at";
import { repr } from "toon25d-python-builtins";

export const FLOAT = 5126;
const COMPONENTS = {
  // componentType: [bytes, name, DataView getter, max of the integer type]
  5120: [1, "BYTE", "getInt8", 127],
  5121: [1, "UNSIGNED_BYTE", "getUint8", 255],
  5122: [2, "SHORT", "getInt16", 32767],
  5123: [2, "UNSIGNED_SHORT", "getUint16", 65535],
  5125: [4, "UNSIGNED_INT", "getUint32", 4294967295],
  5126: [4, "FLOAT", "getFloat32", null],
};
export const INDEX_TYPES = [5121, 5123, 5125];
const TYPES = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };

const MAX_BUFFER_BYTES = 512 * 2 ** 20;
const MAX_ELEMENTS = 2 ** 25;
const MAX_TOTAL_ELEMENTS = 2 ** 26;
const SCHEME = /^[A-Za-z][A-Za-z0-9+.\-]*:/;

/** Strict base64 (Python's b64decode(validate=True)): the alphabet, padding only at the end. */
function decodeBase64(text) {
  if (!/^[A-Za-z0-9+/]*={0,2}$/.test(text) || text.length % 4 !== 0) return null;
  const raw = atob(text);
  const out = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
  return out;
}

/** A values array of `count * ncomp` numbers with its shape. */
class Values {
  constructor(data, count, ncomp) {
    this.data = data;
    this.count = count;
    this.ncomp = ncomp;
  }
}

export class GltfData {
  constructor(doc, bin) {
    this.doc = doc;
    this.bin = bin;
    this.buffers = new Map();
    this.elementsRead = 0;
  }

  buffer(index) {
    if (this.buffers.has(index)) return this.buffers.get(index);
    const b = this.doc.key("buffers").item(index, "buffer");
    const length = b.key("byteLength").asInt(1);
    if (length > MAX_BUFFER_BYTES) throw b.error(`byteLength ${length} is over the ${MAX_BUFFER_BYTES}-byte limit`);
    let data;
    if (!b.has("uri")) {
      if (index !== 0 || this.bin === null) throw b.error("has no uri and is not the GLB's BIN chunk (only buffer 0 can be)");
      data = this.bin;
      if (data.length < length) throw b.error(`byteLength ${length} is more than the BIN chunk's ${data.length} bytes`);
    } else {
      data = this.external(b.key("uri"), length);
    }
    data = data.subarray(0, length);
    this.buffers.set(index, data);
    return data;
  }

  external(uriAt, length) {
    const uri = uriAt.asStr();
    if (uri.startsWith("data:")) {
      const comma = uri.indexOf(",");
      const head = comma < 0 ? uri : uri.slice(0, comma);
      if (comma < 0 || !head.endsWith(";base64")) throw uriAt.error("data URI must be base64 (data:...;base64,...)");
      const payload = uri.slice(comma + 1);
      if (payload.length > 4 * Math.floor(MAX_BUFFER_BYTES / 3) + 4) throw uriAt.error("data URI is over the size limit");
      const data = decodeBase64(payload);
      if (data === null) throw uriAt.error("data URI is not valid base64");
      if (data.length < length) throw uriAt.error(`data URI holds ${data.length} bytes, byteLength says ${length}`);
      return data;
    }
    if (SCHEME.test(uri) || uri.startsWith("//")) {
      throw uriAt.error(`refusing ${repr(uri)}: only files next to the .glb can be read (no network, no URL schemes)`);
    }
    let path = uri;
    try {
      path = decodeURIComponent(uri);
    } catch {
      // Python's unquote leaves a malformed escape as it is.
    }
    if (path.includes("\x00") || path.startsWith("/") || path.startsWith("\\")) {
      throw uriAt.error(`refusing ${repr(uri)}: absolute paths are not allowed`);
    }
    if (path.includes("\\")) {
      throw uriAt.error(`refusing ${repr(uri)}: a backslash is not a path separator in a URI (use /)`);
    }
    throw uriAt.error(`refusing ${repr(uri)}: the page reads the .glb alone, never a file beside it (use data: URIs)`);
  }

  bufferView(index) {
    const bv = this.doc.key("bufferViews").item(index, "bufferView");
    const bufferIndex = bv.key("buffer").asInt(0);
    const offset = bv.key("byteOffset", 0).asInt(0);
    const length = bv.key("byteLength").asInt(1);
    let stride = null;
    if (bv.has("byteStride")) {
      stride = bv.key("byteStride").asInt(4, 252);
      if (stride % 4) throw bv.key("byteStride").error(`must be a multiple of 4, got ${stride}`);
    }
    const data = this.buffer(bufferIndex);
    if (offset + length > data.length) {
      throw bv.error(`byteOffset ${offset} + byteLength ${length} runs past the end of buffer ${bufferIndex} (${data.length} bytes)`);
    }
    return [data.subarray(offset, offset + length), stride];
  }

  /**
   * Accessor `index` as Values (Float64Array, count x ncomp), checked against its use.
   * opts: types, components, count, maxCount, usedAs, allowNormalized.
   */
  accessor(index, types, opts = {}) {
    const { components = [FLOAT], count = null, maxCount = null, usedAs = "", allowNormalized = false } = opts;
    const acc = this.doc.key("accessors").item(index, "accessor");
    const suffix = usedAs ? ` (used as ${usedAs})` : "";
    const type = acc.key("type").asStr();
    if (!types.includes(type)) throw acc.error(`type ${type} where ${types.join(" or ")} is needed${suffix}`);
    const comp = acc.key("componentType").asInt();
    if (!hasOwn(COMPONENTS, comp) || !components.includes(comp)) {
      const names = components.map((c) => COMPONENTS[c][1]).join(" or ");
      const got = hasOwn(COMPONENTS, comp) ? COMPONENTS[comp][1] : comp;
      throw acc.error(`componentType ${got} where ${names} is needed${suffix}`);
    }
    const normalized = acc.key("normalized", false).asBool();
    if (normalized && (comp === FLOAT || !allowNormalized)) throw acc.error(`normalized components are not allowed here${suffix}`);
    if (acc.has("sparse")) throw acc.error("sparse accessors are not supported");
    const ncomp = TYPES[type];
    const n = acc.key("count").asInt(1);
    if (n * ncomp > MAX_ELEMENTS) {
      throw acc.key("count").error(`${n} elements is over the ${Math.floor(MAX_ELEMENTS / ncomp)}-element limit`);
    }
    if (maxCount !== null && n > maxCount) throw acc.key("count").error(`${n} elements is over the ${maxCount}-element limit${suffix}`);
    if (count !== null && n !== count) throw acc.key("count").error(`expected ${count} elements, got ${n}${suffix}`);
    this.elementsRead += n * ncomp;
    if (this.elementsRead > MAX_TOTAL_ELEMENTS) throw acc.error("the file's accessors add up to more data than the player will read");
    const [size, , getter, intMax] = COMPONENTS[comp];
    const out = new Float64Array(n * ncomp);
    if (!acc.has("bufferView")) return new Values(out, n, ncomp); // glTF: no buffer view means zeros
    const bvIndex = acc.key("bufferView").asInt(0);
    const [data, viewStride] = this.bufferView(bvIndex);
    const offset = acc.key("byteOffset", 0).asInt(0);
    const element = size * ncomp;
    const stride = viewStride === null ? element : viewStride;
    if (stride < element) throw acc.error(`bufferView ${bvIndex}'s byteStride ${stride} is less than the element size ${element}`);
    if (offset >= data.length) {
      throw acc.key("byteOffset").error(`${offset} is past the end of bufferView ${bvIndex} (${data.length} bytes)`);
    }
    const end = offset + stride * (n - 1) + element;
    if (end > data.length) {
      throw acc.error(`${n} elements from byteOffset ${offset} need ${end} bytes, bufferView ${bvIndex} has ${data.length}`);
    }
    const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
    if (comp === FLOAT && stride === element && (data.byteOffset + offset) % 4 === 0) {
      out.set(new Float32Array(data.buffer, data.byteOffset + offset, n * ncomp)); // the common case, fast
    } else {
      for (let e = 0; e < n; e++) {
        const at = offset + e * stride;
        for (let c = 0; c < ncomp; c++) out[e * ncomp + c] = dv[getter](at + c * size, true);
      }
    }
    if (normalized) {
      for (let k = 0; k < out.length; k++) out[k] = Math.max(out[k] / intMax, -1.0);
    }
    if (comp === FLOAT) {
      for (let k = 0; k < out.length; k++) {
        if (!Number.isFinite(out[k])) throw acc.error(`holds NaN or infinite values${suffix}`);
      }
    }
    return new Values(out, n, ncomp);
  }
}
