// python_builtins.js: what the Python loader's messages and rules get from Python itself.
//
// The Python loader (toon25d.runtime's load.py, json_at.py, gltf_data.py, and file_format's
// grid_axis.py) writes numbers with format(x, "g"), strings with repr() and rounds with round();
// JavaScript has none of these, so its ports share them from here. The Python messages are the reference: a message here
// must read as the Python one does, character for character.

/** A number as Python's `format(x, "g")`: 6 significant digits, trailing zeros dropped. */
export function fmtG(x) {
  if (Number.isNaN(x)) return "nan";
  if (!Number.isFinite(x)) return x > 0 ? "inf" : "-inf";
  if (x === 0) return Object.is(x, -0) ? "-0" : "0";
  const [mantissa, expText] = x.toExponential(5).split("e");
  const exp = parseInt(expText, 10);
  const strip = (s) => (s.includes(".") ? s.replace(/0+$/, "").replace(/\.$/, "") : s);
  if (exp < -4 || exp >= 6) {
    return `${strip(mantissa)}e${exp < 0 ? "-" : "+"}${String(Math.abs(exp)).padStart(2, "0")}`;
  }
  return strip(x.toFixed(Math.max(0, 5 - exp)));
}

/** A string as Python's `repr()` writes it (single quotes), as the Python messages show names. */
export function repr(s) {
  return `'${String(s).replace(/\\/g, "\\\\").replace(/'/g, "\\'")}'`;
}

/** Python's round() of a float to an integer: halves go to the even neighbour. */
export function pyRound(x) {
  const r = Math.round(x); // halves up
  return r - x === 0.5 && r % 2 !== 0 ? r - 1 : r;
}
