// errors.js: the loader's one error, `LoadError`.
//
// The JavaScript port of toon25d.runtime's errors.py: a problem of a file is a `LoadError` that
// says where it is (a JSON path such as "accessors[12].count", or a part of the container such as
// "header") and what is wrong, so that the page shows the message the Python player gives.

/** A file the player cannot use: `where` is a JSON path or a part of the container. */
export class LoadError extends Error {
  constructor(where, message) {
    super(where ? `${where}: ${message}` : message);
    this.name = "LoadError";
    this.where = where;
    this.detail = message;
  }
}
