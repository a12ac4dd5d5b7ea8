// json_at.js: typed, located reads of an untrusted JSON document.
//
// The JavaScript port of toon25d.runtime's json_at.py, check for check and message for message.
// Every value of the glTF JSON is read through `At`, which knows where the value sits
// ("accessors[12].count") and throws a `LoadError` naming that place when the value is missing or
// of the wrong kind. Nothing else in the loader indexes the raw JSON.

import { LoadError } from "toon25d-errors";
import { fmtG, repr } from "toon25d-python-builtins";

/** What a JSON value is, in the Python loader's words (json_at._kind). */
function kind(v) {
  if (v === null || v === undefined) return "null";
  if (typeof v === "boolean") return "a boolean";
  if (typeof v === "number") return Number.isInteger(v) ? "an integer" : "a number";
  if (typeof v === "string") return "a string";
  if (Array.isArray(v)) return "a list";
  if (typeof v === "object") return "an object";
  return typeof v;
}

/** A JSON object (not null, not a list). */
export function isObject(v) {
  return v !== null && typeof v === "object" && !Array.isArray(v);
}

export const hasOwn = (o, k) => Object.prototype.hasOwnProperty.call(o, k);
const elements = (n) => (n === 1 ? "1 element" : `${n} elements`);
const MISSING = Symbol("missing");

/** A JSON value and its location (`accessors[12].count`; "" for the root). */
export class At {
  constructor(value, where = "") {
    this.value = value;
    this.where = where;
  }

  error(message) {
    return new LoadError(this.where || "glTF", message);
  }

  childWhere(name) {
    return this.where ? `${this.where}.${name}` : String(name);
  }

  has(name) {
    return isObject(this.value) && hasOwn(this.value, name);
  }

  key(name, fallback = MISSING) {
    const obj = this.asDict();
    const where = this.childWhere(name);
    if (!hasOwn(obj, name)) {
      if (fallback === MISSING) throw new LoadError(this.where || "glTF", `missing required field ${repr(name)}`);
      return new At(fallback, where);
    }
    return new At(obj[name], where);
  }

  item(index, what = null) {
    const items = this.asList();
    if (typeof index !== "number" || !Number.isInteger(index) || index < 0 || index >= items.length) {
      throw new LoadError(this.where || "glTF", `no ${what || "element"} ${index} (there are ${items.length})`);
    }
    return new At(items[index], `${this.where}[${index}]`);
  }

  items(minLen = 0, maxLen = null) {
    const items = this.asList(minLen, maxLen);
    return items.map((v, i) => new At(v, `${this.where}[${i}]`));
  }

  asDict() {
    if (!isObject(this.value)) throw this.error(`expected an object, got ${kind(this.value)}`);
    return this.value;
  }

  asList(minLen = 0, maxLen = null) {
    if (!Array.isArray(this.value)) throw this.error(`expected a list, got ${kind(this.value)}`);
    const n = this.value.length;
    if (minLen === maxLen && n !== minLen) throw this.error(`expected ${elements(minLen)}, got ${n}`);
    if (n < minLen) throw this.error(`expected at least ${elements(minLen)}, got ${n}`);
    if (maxLen !== null && n > maxLen) throw this.error(`expected at most ${elements(maxLen)}, got ${n}`);
    return this.value;
  }

  asInt(lo = null, hi = null) {
    const v = this.value;
    // JSON has one number type: 3 and 3.0 are the same integer (Python reads both as one).
    if (typeof v !== "number" || !Number.isInteger(v)) throw this.error(`expected an integer, got ${kind(v)}`);
    if (Math.abs(v) >= 2 ** 53) throw this.error("too large an integer (2^53 or more)");
    if (lo !== null && v < lo) throw this.error(`must be at least ${lo}, got ${v}`);
    if (hi !== null && v > hi) throw this.error(`must be at most ${hi}, got ${v}`);
    return v;
  }

  asIndex(table, doc) {
    const i = this.asInt(0);
    const items = doc.key(table, []).asList();
    if (i >= items.length) throw this.error(`${table} index ${i} out of range (the file has ${items.length} ${table})`);
    return i;
  }

  /** A finite number in [lo, hi] (inclusive), and above `over` / below `under` (exclusive). */
  asNumber(lo = null, hi = null, over = null, under = null) {
    const v = this.value;
    if (typeof v !== "number") throw this.error(`expected a number, got ${kind(v)}`);
    if (!Number.isFinite(v)) throw this.error(`expected a finite number, got ${v}`);
    if (lo !== null && v < lo) throw this.error(`must be at least ${fmtG(lo)}, got ${fmtG(v)}`);
    if (hi !== null && v > hi) throw this.error(`must be at most ${fmtG(hi)}, got ${fmtG(v)}`);
    if (over !== null && !(v > over)) throw this.error(`must be over ${fmtG(over)}, got ${fmtG(v)}`);
    if (under !== null && !(v < under)) throw this.error(`must be under ${fmtG(under)}, got ${fmtG(v)}`);
    return v;
  }

  asNumbers(n) {
    return this.items(n, n).map((a) => a.asNumber());
  }

  asStr(choices = null) {
    if (typeof this.value !== "string") throw this.error(`expected a string, got ${kind(this.value)}`);
    if (choices !== null && !choices.includes(this.value)) {
      throw this.error(`expected one of ${choices.map(repr).join(", ")}, got ${repr(this.value)}`);
    }
    return this.value;
  }

  asBool() {
    if (typeof this.value !== "boolean") throw this.error(`expected true or false, got ${kind(this.value)}`);
    return this.value;
  }
}
