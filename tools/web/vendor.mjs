#!/usr/bin/env node
// Copy three.js's module build and its license from the pinned npm package into
// runtime/web/vendor/ (committed, so that a wheel built from a clean checkout has them).
//
//   npm ci --prefix tools/web && node tools/web/vendor.mjs
//
// The version is the one package.json pins (exactly, no range); tests/test_preview_vendor.py
// checks that the committed copy is byte for byte the installed package's file.
import { copyFileSync, readFileSync, writeFileSync, mkdirSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, "..", "..");
const pinned = JSON.parse(readFileSync(path.join(here, "package.json"), "utf8")).dependencies.three;
const pkgDir = path.join(here, "node_modules", "three");
const installed = JSON.parse(readFileSync(path.join(pkgDir, "package.json"), "utf8")).version;
if (installed !== pinned) {
  console.error(`vendor.mjs: node_modules has three ${installed}, package.json pins ${pinned}: run npm ci --prefix tools/web`);
  process.exit(2);
}
const out = path.join(repo, "runtime", "web", "vendor");
mkdirSync(out, { recursive: true });
copyFileSync(path.join(pkgDir, "build", "three.module.min.js"), path.join(out, "three.module.min.js"));
copyFileSync(path.join(pkgDir, "LICENSE"), path.join(out, "three.LICENSE"));
writeFileSync(path.join(out, "README.md"),
  `# Vendored three.js\n\n` +
  `\`three.module.min.js\` is \`build/three.module.min.js\` and \`three.LICENSE\` is \`LICENSE\` of the npm\n` +
  `package \`three@${pinned}\` (MIT), unchanged. The preview page inlines it; it is copied by\n` +
  `\`node tools/web/vendor.mjs\` after \`npm ci --prefix tools/web\`, and the version is pinned in\n` +
  `\`tools/web/package.json\`.\n`);
console.log(`vendored three ${pinned} into ${path.relative(repo, out)}`);
