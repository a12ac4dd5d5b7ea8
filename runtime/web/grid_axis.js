// grid_axis.js: a refined axis's rules (the format's coarse nodes, file-format.md 2.3).
//
// The JavaScript port of toon25d.file_format.grid_axis's coarse_nodes, check for check and message
// for message: a refined axis lists one angle per cell, increasing, and every coarse node
// start + m * step must be one of them (within NODE_TOLERANCE). The axis lookups of grid_axis.py's
// ScalarAxis (nearest cell, neighbours and weights) are player.js's.

import { fmtG, pyRound } from "toon25d-python-builtins";

// Degrees: how close a value must be to a coarse node to be it (grid_axis.NODE_TOLERANCE).
export const NODE_TOLERANCE = 1e-6;

/** The first index i with values[i] >= x (Python's bisect_left); values ascending. */
function bisectLeft(values, x) {
  let lo = 0, hi = values.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (values[mid] < x) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

/**
 * Check a refined axis's node angles against the format's rules (grid_axis.coarse_nodes, message for message);
 * the index of each coarse node: coarse[m] is the i with values[i] == start + m * step (within NODE_TOLERANCE).
 * A broken rule throws a RangeError saying which value and how (the reader locates it at the axis's "values").
 */
export function coarseNodes(start, step, count, wrap, values) {
  if (values.length !== count) throw new RangeError(`${values.length} values for ${count} cells (one per cell)`);
  if (values[0] !== start) {
    throw new RangeError(`values[0] is ${fmtG(values[0])}, but the axis starts at ${fmtG(start)}`);
  }
  for (let i = 1; i < count; i++) {
    if (!(values[i] > values[i - 1])) {
      throw new RangeError(`values must increase: values[${i}] = ${fmtG(values[i])} after ${fmtG(values[i - 1])}`);
    }
  }
  let nCoarse;
  if (wrap) {
    if (!(values[count - 1] < start + 360.0)) {
      throw new RangeError(`a wrapping axis's values must stay under start + 360 = ${fmtG(start + 360.0)}, `
        + `values[${count - 1}] is ${fmtG(values[count - 1])}`);
    }
    nCoarse = pyRound(360.0 / step);
    if (Math.abs(nCoarse * step - 360.0) > 1e-6) {
      throw new RangeError(`a wrapping axis must cover 360 degrees, ${nCoarse} coarse steps x ${fmtG(step)} does not`);
    }
  } else {
    nCoarse = pyRound((values[count - 1] - start) / step) + 1;
    const end = start + (nCoarse - 1) * step;
    if (Math.abs(values[count - 1] - end) > NODE_TOLERANCE) {
      const last = fmtG(values[count - 1]);
      throw new RangeError(`the last value ${last} is not a coarse node (start + m x ${fmtG(step)})`);
    }
  }
  if (nCoarse > count) { // (strictly increasing values cannot hold more coarse nodes than cells)
    throw new RangeError(`${nCoarse} coarse nodes of step ${fmtG(step)} do not fit in ${count} values`);
  }
  const coarse = [];
  for (let m = 0; m < nCoarse; m++) {
    const node = start + m * step;
    let i = bisectLeft(values, node - NODE_TOLERANCE);
    if (i + 1 < count && Math.abs(values[i + 1] - node) < Math.abs(values[i] - node)) i += 1; // the nearer of two
    if (i >= count || Math.abs(values[i] - node) > NODE_TOLERANCE) {
      throw new RangeError(`the coarse node ${fmtG(node)} (start + ${m} x ${fmtG(step)}) is not one of the values`);
    }
    coarse.push(i);
  }
  return coarse;
}
