#!/usr/bin/env node
// Drive a headless Chromium (the system one, never a downloaded browser) for the preview
// page's tests and benchmark: puppeteer-core over the DevTools protocol, commanded by JSON lines.
//
//   node tools/web/drive.mjs --chromium /usr/bin/chromium [--arg=--some-flag ...]
//
// stdin: one command a line, {"id": 1, "op": "open", ...}; stdout: one answer a line,
// {"id": 1, "ok": true, "result": ...} or {"id": 1, "ok": false, "error": "..."}. The first line
// out is {"ready": true, "version": "..."} once the browser runs. Every page keeps a log of its
// console messages, page errors and requests (with their URLs), read with "log".
//
// ops: open {url, width, height, wait, timeoutMs} -> {page, wallMs}
//      eval {page, expr} -> the expression's JSON value (promises awaited)
//      screenshot {page, path, selector, omitBackground}
//      drag {page, from: [x, y], to: [x, y], steps, shift}   key {page, key}   click {page, selector}
//      log {page} -> {console: [{type, text}], errors: [...], requests: [{url, type, method}]}
//      close {page}   quit
import { createInterface } from "node:readline";
import puppeteer from "puppeteer-core";

const argv = process.argv.slice(2);
let executablePath = null;
const extra = [];
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === "--chromium") executablePath = argv[++i];
  else if (argv[i].startsWith("--arg=")) extra.push(argv[i].slice(6));
}
if (!executablePath) {
  console.error("drive.mjs: --chromium PATH is required (the system Chromium)");
  process.exit(2);
}

const out = (obj) => process.stdout.write(JSON.stringify(obj) + "\n");
const args = [
  "--no-first-run", "--no-default-browser-check", "--disable-extensions",
  "--disable-background-networking", "--disable-component-update", "--disable-sync", "--mute-audio",
  "--hide-scrollbars", ...extra,
];
// Chromium refuses to run as root with its sandbox (CI runs as root); the pages are our own.
if (process.getuid && process.getuid() === 0) args.push("--no-sandbox");

let browser;
try {
  // protocolTimeout: a long-running page (the Godot 4 engine tests) must not meet puppeteer's 180 s default.
  browser = await puppeteer.launch({ executablePath, headless: true, args, defaultViewport: null, pipe: true,
                                     protocolTimeout: 30 * 60 * 1000 });
} catch (e) {
  out({ ready: false, error: String(e && e.message || e) });
  process.exit(3);
}
out({ ready: true, version: await browser.version() });

const pages = new Map();
let nextPage = 1;

async function open({ url, width = 320, height = 320, wait = "window.toon25d && window.toon25d.status !== 'loading'", timeoutMs: timeout = 20000 }) {
  const page = await browser.newPage();
  const log = { console: [], errors: [], requests: [] };
  page.on("console", (m) => log.console.push({ type: m.type(), text: m.text() }));
  page.on("pageerror", (e) => log.errors.push(String(e && e.message || e)));
  page.on("request", (r) => log.requests.push({ url: r.url().slice(0, 200), type: r.resourceType(), method: r.method() }));
  page.on("requestfailed", (r) => log.errors.push(`request failed: ${r.url().slice(0, 200)} ${r.failure()?.errorText}`));
  await page.setViewport({ width, height, deviceScaleFactor: 1 });
  const id = nextPage++;
  pages.set(id, { page, log });
  const t0 = Date.now();
  await page.goto(url, { waitUntil: "load", timeout });
  if (wait) await page.waitForFunction(wait, { timeout, polling: 20 });
  return { page: id, wallMs: Date.now() - t0 };
}

function get(id) {
  const p = pages.get(id);
  if (!p) throw new Error(`no page ${id}`);
  return p;
}

async function drag({ page: id, from, to, steps = 10, shift = false }) {
  const { page } = get(id);
  if (shift) await page.keyboard.down("Shift");
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  await page.mouse.move(to[0], to[1], { steps });
  await page.mouse.up();
  if (shift) await page.keyboard.up("Shift");
  return true;
}

const ops = {
  open,
  eval: async ({ page, expr }) => get(page).page.evaluate(expr),
  screenshot: async ({ page, path, selector = null, omitBackground = false }) => {
    const p = get(page).page;
    const target = selector ? await p.$(selector) : p;
    if (!target) throw new Error(`no element ${selector}`);
    await target.screenshot({ path, omitBackground });
    return path;
  },
  drag,
  key: async ({ page, key }) => { await get(page).page.keyboard.press(key); return true; },
  click: async ({ page, selector }) => { await get(page).page.click(selector); return true; },
  log: async ({ page }) => get(page).log,
  close: async ({ page }) => { await get(page).page.close(); pages.delete(page); return true; },
  quit: async () => { await browser.close(); process.exit(0); },
};

// One command at a time, in order (the tests wait for each answer anyway).
let queue = Promise.resolve();
const lines = createInterface({ input: process.stdin });
lines.on("line", (line) => {
  queue = queue.then(async () => {
    let cmd;
    try {
      cmd = JSON.parse(line);
    } catch (e) {
      out({ id: null, ok: false, error: `not JSON: ${e.message}` });
      return;
    }
    try {
      const fn = ops[cmd.op];
      if (!fn) throw new Error(`unknown op ${cmd.op}`);
      out({ id: cmd.id, ok: true, result: (await fn(cmd)) ?? null });
    } catch (e) {
      out({ id: cmd.id, ok: false, error: String(e && e.message || e) });
    }
  });
});
lines.on("close", () => { queue.then(() => browser.close()).then(() => process.exit(0)); });
