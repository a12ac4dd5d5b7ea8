// page.js: the preview page: reads the .glb, plays it from the camera, and the controls.
//
// Where the bytes come from (the page's config, written by `toon25d preview`):
// - embedded: a <script type="application/octet-stream" id="toon25d-glb"> holding base64;
// - beside the page: over http(s) the page fetches NAME.glb from its own folder (the config holds
//   the file's URL, percent-encoded: `my drawing.glb` is `my%20drawing.glb`); from file://,
//   where browsers let a page read no file, it loads NAME.glb.js, a classic script beside it
//   holding the same bytes (the one kind of file a file:// page may still load);
// - `toon25d preview --serve`: like beside, and the page asks the server every half second
//   whether FILE changed (then it reloads, keeping the view in the URL's #fragment).
// Nothing else is requested: three.js and this code are in the page (data: URLs).
//
// Controls (as `toon25d view`): drag to turn, shift-drag or right-drag to roll, arrows, Q / E,
// 1-6 for the named views, K / shift-K for the key views, L limited / smooth, space play,
// T turntable, R reset, H the HUD. `window.toon25d` is the page's handle for scripts and tests.

import * as THREE from "three";
import { LoadError, loadGlb } from "toon25d-load";
import { NAMED_ORDER, NAMED_VIEWS, Player, canonicalAngles } from "toon25d-player";
import { CharacterScene } from "toon25d-scene";

const DRAG_DEGREES_PER_PIXEL = 0.5;
const TURNTABLE_DEGREES_PER_SECOND = 45;
const POLL_MS = 500;
const KEYS = {
  1: "view:front", 2: "view:right", 3: "view:left", 4: "view:back", 5: "view:top", 6: "view:bottom",
  k: "key:next", K: "key:previous", ArrowLeft: "yaw:-", ArrowRight: "yaw:+", ArrowUp: "pitch:-", ArrowDown: "pitch:+",
  q: "roll:+", e: "roll:-", l: "mode", " ": "play", t: "turntable", r: "reset", Home: "reset", h: "hud",
};

const $ = (id) => document.getElementById(id);
const api = {
  status: "loading", error: null, firstFrameMs: null, firstShownMs: null, timings: {}, frames: 0,
};
window.toon25d = api;

function setStatus(status) {
  api.status = status;
  document.body.dataset.status = status;
}

/** Show a problem in the page (never a blank canvas): the file's name and the located message. */
function showError(message) {
  api.error = message;
  const box = $("error");
  $("error-text").textContent = message;
  box.hidden = false;
  $("stage").hidden = true;
  setStatus("error");
}

function base64Bytes(text) {
  if (typeof Uint8Array.fromBase64 === "function") return Uint8Array.fromBase64(text);
  const raw = atob(text);
  const out = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
  return out;
}

/** A file's name as the user knows it: the config holds the URLs beside the page, percent-encoded. */
function fileName(url) {
  try {
    return decodeURIComponent(url);
  } catch {
    return url;
  }
}

function sideScript(src) {
  return new Promise((resolve, reject) => {
    const s = document.createElement("script");
    s.src = src;
    s.onload = () => resolve();
    s.onerror = () => reject(new Error(`cannot read ${fileName(src)} beside the page`));
    document.head.appendChild(s);
  });
}

/** The .glb's bytes, from wherever the config says they are. */
async function readBytes(config) {
  const embedded = $("toon25d-glb");
  if (embedded) return base64Bytes(embedded.textContent.replace(/\s+/g, ""));
  if (location.protocol === "file:") {
    await sideScript(config.script);
    const held = globalThis.TOON25D_GLB;
    if (!held || typeof held.base64 !== "string") throw new Error(`${fileName(config.script)} does not hold a .glb`);
    return base64Bytes(held.base64);
  }
  const url = config.serve ? `${config.glb}?v=${config.version}` : config.glb;
  const response = await fetch(url, { cache: "no-store" });
  if (!response.ok) throw new Error(`cannot read ${fileName(config.glb)}: ${response.status} ${response.statusText}`);
  return new Uint8Array(await response.arrayBuffer());
}

function parseHash() {
  const out = {};
  for (const part of location.hash.replace(/^#/, "").split("&")) {
    const [k, v] = part.split("=");
    if (k) out[decodeURIComponent(k)] = decodeURIComponent(v || "");
  }
  return out;
}

function numbers(text, n) {
  const v = String(text).split(",").map(Number);
  return v.length === n && v.every(Number.isFinite) ? v : null;
}

const fmt = (x, w, d = 1) => x.toFixed(d).padStart(w);

class App {
  constructor(character, config) {
    this.character = character;
    this.config = config;
    this.player = new Player(character);
    const canvas = $("view");
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, alpha: true, premultipliedAlpha: true });
    this.renderer.setClearColor(0x000000, 0);
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.view = new CharacterScene(character);
    const hash = parseHash();
    // #ui=0: the character alone (no HUD, buttons or help); #bg=transparent or #bg=RRGGBB.
    if (hash.ui === "0") document.body.classList.add("bare");
    this.hashExtra = ["ui", "bg"].filter((k) => hash[k]).map((k) => `&${k}=${encodeURIComponent(hash[k])}`).join("");
    if (hash.bg) document.body.style.background = /^[0-9a-f]{6}$/i.test(hash.bg) ? `#${hash.bg}` : "transparent";
    const start = numbers(hash.view, 3) || config.view || [0, 0, 0];
    this.startView = config.view || [0, 0, 0];
    this.startMode = config.mode === "limited" ? "limited" : "smooth";
    this.startTime = Number(config.time) || 0;
    this.state = {
      yaw: 0, pitch: 0, roll: 0, time: Number.isFinite(Number(hash.time)) && hash.time !== undefined ? Number(hash.time) : this.startTime,
      mode: hash.mode === "limited" || hash.mode === "smooth" ? hash.mode : this.startMode,
      playing: false, turntable: false, hud: hash.hud !== "0", keyIndex: null,
    };
    this.setView(...start);
    const times = character.poses.map((p) => p.time);
    this.timeSpan = [times[0], character.loop ? character.duration : times[times.length - 1] - times[0]];
    this.fps = 0;
    this.fpsClock = [performance.now(), 0];
    this.dirty = true;
    this.last = performance.now();
    this.buildControls();
    this.bindInput();
    this.resize();
    new ResizeObserver(() => { if (this.resize()) this.dirty = true; }).observe($("stage"));
  }

  // ---- the view ---------------------------------------------------------------------------
  setView(yaw, pitch, roll) {
    const s = this.state;
    [s.yaw, s.pitch, s.roll] = canonicalAngles(yaw, Math.max(-90, Math.min(90, pitch)), roll);
    this.dirty = true;
  }

  drag(dx, dy, roll) {
    // dx right, dy up (screen pixels): right turns the front to the right (yaw up), up tilts it
    // up (pitch down), a roll-drag to the right turns it clockwise (roll down).
    const s = this.state, k = DRAG_DEGREES_PER_PIXEL;
    if (roll) this.setView(s.yaw, s.pitch, s.roll - k * dx);
    else this.setView(s.yaw + k * dx, Math.max(-90, Math.min(90, s.pitch - k * dy)), s.roll);
    s.keyIndex = null;
  }

  currentPose() {
    const t = this.state.time, poses = this.character.poses;
    let best = 0;
    poses.forEach((p, i) => { if (Math.abs(p.time - t) < Math.abs(poses[best].time - t)) best = i; });
    return best;
  }

  jumpToKey(j) {
    const kv = this.character.keyViews[j];
    this.setView(kv.yaw, kv.pitch, kv.roll);
    this.state.time = this.character.poses[kv.pose].time;
    this.state.keyIndex = j;
  }

  act(action) {
    const s = this.state;
    const [name, arg] = action.split(":");
    const step = this.character.grid.yaw.step;
    if (name === "view" && NAMED_VIEWS[arg]) {
      this.setView(...NAMED_VIEWS[arg]);
      s.keyIndex = null;
    } else if (name === "key") {
      const ids = this.character.poses[this.currentPose()].keyViews;
      if (!ids.length) return true;
      if (arg === "next" || arg === "previous") {
        let pos = ids.indexOf(s.keyIndex);
        pos = pos < 0 ? (arg === "next" ? 0 : ids.length - 1) : pos + (arg === "next" ? 1 : -1);
        this.jumpToKey(ids[((pos % ids.length) + ids.length) % ids.length]);
      } else {
        const j = Number(arg);
        if (!(Number.isInteger(j) && j >= 0 && j < this.character.keyViews.length)) return false;
        this.jumpToKey(j);
      }
    } else if (name === "yaw" || name === "pitch" || name === "roll") {
      const d = arg === "+" ? step : -step;
      this.setView(s.yaw + d * (name === "yaw"), s.pitch + d * (name === "pitch"), s.roll + d * (name === "roll"));
      s.keyIndex = null;
    } else if (name === "mode") {
      s.mode = s.mode === "smooth" ? "limited" : "smooth";
    } else if (name === "play") {
      s.playing = !s.playing && this.character.poses.length > 1;
    } else if (name === "turntable") {
      s.turntable = !s.turntable;
    } else if (name === "hud") {
      s.hud = !s.hud;
    } else if (name === "reset") {
      Object.assign(s, { time: this.startTime, mode: this.startMode, playing: false, turntable: false, keyIndex: null });
      this.setView(...this.startView);
    } else {
      return false;
    }
    this.dirty = true;
    this.syncControls();
    return true;
  }

  tick(dt) {
    const s = this.state;
    if (s.turntable) this.setView(s.yaw + TURNTABLE_DEGREES_PER_SECOND * dt, s.pitch, s.roll);
    if (s.playing) {
      const [start, span] = this.timeSpan;
      s.time += dt;
      if (span > 0 && s.time > start + span) s.time = start + ((s.time - start) % span);
      this.dirty = true;
    }
  }

  // ---- drawing ----------------------------------------------------------------------------
  /** Fit the drawing buffer and the camera to the stage; whether the size changed. */
  resize() {
    const stage = $("stage");
    const w = Math.max(1, stage.clientWidth), h = Math.max(1, stage.clientHeight);
    if (this.size && this.size[0] === w && this.size[1] === h) return false;
    this.size = [w, h];
    this.renderer.setSize(w, h, false);
    this.view.setSize(w, h);
    return true;
  }

  draw() {
    const s = this.state;
    this.frame = this.player.update(s.yaw, s.pitch, s.roll, s.time, s.mode);
    this.view.apply(this.frame);
    this.renderer.render(this.view.scene, this.view.camera);
    api.frames++;
    const now = performance.now();
    const [t0, n0] = this.fpsClock;
    if (now - t0 >= 500) {
      this.fps = ((api.frames - n0) * 1000) / (now - t0);
      this.fpsClock = [now, api.frames];
    }
    this.updateHud();
  }

  loop(now) {
    const dt = Math.min(0.25, (now - this.last) / 1000);
    this.last = now;
    this.tick(dt);
    if (this.dirty || this.state.playing || this.state.turntable) {
      this.dirty = false;
      this.draw();
      this.saveHash();
    }
    requestAnimationFrame((t) => this.loop(t));
  }

  hashText() {
    const s = this.state;
    return `#view=${[s.yaw, s.pitch, s.roll].map((a) => +a.toFixed(2)).join(",")}&mode=${s.mode}`
      + `${this.character.poses.length > 1 ? `&time=${+s.time.toFixed(3)}` : ""}${s.hud ? "" : "&hud=0"}${this.hashExtra}`;
  }

  /** Keep the view in the URL (a reload, a bookmark or a served page's reload comes back to it). */
  saveHash() {
    if (this.hashPending || this.hashText() === location.hash) return;
    this.hashPending = true;
    setTimeout(() => { // at most four times a second, not every frame of a drag
      this.hashPending = false;
      history.replaceState(null, "", this.hashText());
    }, 250);
  }

  /** What the HUD shows, as data (for the HUD and for scripts). */
  info() {
    const f = this.frame;
    const weights = this.player.viewWeights(f).sort((a, b) => b[1] - a[1]);
    const s = this.state;
    return {
      yaw: f.yaw, pitch: f.pitch, roll: f.roll, rootRoll: f.rootRoll, time: s.time, mode: s.mode,
      playing: s.playing, turntable: s.turntable, hud: s.hud,
      nearest: weights.length ? weights[0][0] : null, weights,
      poses: f.poses.filter(([, u]) => u > 0).map(([p, u]) => [this.character.poses[p].name, u]),
      cells: f.cells, drawn: this.view.counts, fps: this.fps,
      key: s.keyIndex === null ? null : this.character.keyViews[s.keyIndex].name,
    };
  }

  updateHud() {
    const hud = $("hud");
    hud.hidden = !this.state.hud;
    if (!this.state.hud) return;
    const ch = this.character, s = this.state, i = this.info();
    $("hud-title").textContent = `${ch.name}: ${ch.partCount} parts, ${ch.triangleCount.toLocaleString("en")} triangles`;
    $("hud-mode").textContent = `${s.mode}${s.turntable ? "  turntable" : ""}`;
    let angles = `yaw ${fmt(i.yaw, 7)}   pitch ${fmt(i.pitch, 6)}   roll ${fmt(i.roll, 7)}`;
    if (ch.poses.length > 1) {
      angles += `\nt ${s.time.toFixed(2)} s (${i.poses.map(([n]) => n).join(" + ")})  ${s.playing ? "playing" : "paused"}`;
    }
    $("hud-angles").textContent = angles;
    $("hud-nearest").textContent = i.nearest ?? "-";
    const list = $("hud-weights");
    const shown = i.weights.filter(([, w]) => w >= 0.005).slice(0, 6);
    const text = shown.map(([n, w]) => `${n} ${w.toFixed(2)}`).join("  ");
    if (list.dataset.text !== text) {
      list.dataset.text = text;
      list.replaceChildren(...shown.map(([n, w]) => {
        const row = document.createElement("li");
        const bar = document.createElement("span");
        bar.className = "bar";
        bar.style.width = `${Math.round(w * 100)}%`;
        const label = document.createElement("span");
        label.textContent = `${n} ${w.toFixed(2)}`;
        row.append(bar, label);
        return row;
      }));
    }
    $("hud-fps").textContent = s.playing || s.turntable ? `${this.fps.toFixed(0)} FPS` : "";
    this.syncControls();
  }

  // ---- controls ---------------------------------------------------------------------------
  buildControls() {
    const named = $("named-views");
    for (const name of NAMED_ORDER) {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = name;
      b.dataset.action = `view:${name}`;
      named.append(b);
    }
    const keys = $("key-views");
    this.character.keyViews.forEach((kv, j) => {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = kv.name; // a posed file's names already say the pose ("walk/front")
      b.title = `yaw ${kv.yaw}, pitch ${kv.pitch}, roll ${kv.roll}`;
      b.dataset.action = `key:${j}`;
      keys.append(b);
    });
    if (this.character.poses.length < 2) $("play").disabled = true;
    document.querySelectorAll("#controls button[data-action]").forEach((b) => {
      b.addEventListener("click", () => { this.act(b.dataset.action); this.canvas.focus(); });
    });
    this.syncControls();
  }

  syncControls() {
    const s = this.state;
    $("mode").textContent = s.mode === "limited" ? "limited" : "smooth";
    $("mode").setAttribute("aria-pressed", String(s.mode === "limited"));
    $("play").setAttribute("aria-pressed", String(s.playing));
    $("play").textContent = s.playing ? "pause" : "play";
    $("turntable").setAttribute("aria-pressed", String(s.turntable));
    document.querySelectorAll("#key-views button").forEach((b) => {
      b.setAttribute("aria-pressed", String(`key:${s.keyIndex}` === b.dataset.action));
    });
  }

  bindInput() {
    const canvas = this.canvas;
    let drag = null;
    canvas.addEventListener("pointerdown", (e) => {
      drag = { x: e.clientX, y: e.clientY, roll: e.shiftKey || e.button === 2 };
      canvas.setPointerCapture(e.pointerId);
      canvas.focus();
      e.preventDefault();
    });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = drag.y - e.clientY; // y up
      drag.x = e.clientX;
      drag.y = e.clientY;
      this.drag(dx, dy, drag.roll || e.shiftKey);
    });
    const end = () => { drag = null; };
    canvas.addEventListener("pointerup", end);
    canvas.addEventListener("pointercancel", end);
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    window.addEventListener("keydown", (e) => {
      if (e.ctrlKey || e.metaKey || e.altKey) return;
      if (e.target.closest?.("button") && (e.key === "Enter" || e.key === " ")) return; // the button's own click
      const key = e.key === "Tab" ? (e.shiftKey ? "K" : "k") : e.key;
      const action = KEYS[key] || KEYS[key.toLowerCase?.()];
      if (action && this.act(action)) e.preventDefault();
    });
  }
}

/** Ask the --serve server whether FILE changed; reload on a new good version, show a failed one. */
function pollServer(config) {
  const notice = $("notice");
  const ask = async () => {
    try {
      const r = await fetch("state", { cache: "no-store" });
      const state = await r.json();
      if (state.version !== config.version) {
        location.reload();
        return;
      }
      notice.hidden = !state.error;
      notice.textContent = state.error ? `${state.error}\n(the last good version stays on screen)` : "";
    } catch {
      notice.hidden = false;
      notice.textContent = "the preview server stopped (start toon25d preview --serve again, then reload)";
      return;
    }
    setTimeout(ask, POLL_MS);
  };
  setTimeout(ask, POLL_MS);
}

export async function start() {
  const t0 = performance.now();
  api.timings.startMs = t0; // the HTML parsed, three.js and the modules evaluated
  let config;
  try {
    config = JSON.parse($("toon25d-config").textContent);
  } catch (e) {
    showError(`the page's configuration is unreadable (${e.message})`);
    return;
  }
  api.config = config;
  if (config.serve) pollServer(config);
  let character;
  try {
    const bytes = await readBytes(config);
    api.timings.readMs = performance.now() - t0;
    character = loadGlb(bytes);
    api.timings.loadMs = performance.now() - t0;
  } catch (e) {
    showError(e instanceof LoadError ? `${fileName(config.glb)}: ${e.message}` : `${fileName(config.glb)}: ${e.message || e}`);
    return;
  }
  let app;
  try {
    app = new App(character, config);
    api.timings.sceneMs = performance.now() - t0;
    app.draw();
    app.dirty = false;
    api.timings.renderMs = performance.now() - t0;
  } catch (e) {
    showError(`cannot draw ${fileName(config.glb)}: ${e.message || e}`);
    return;
  }
  // Milliseconds since navigation start (the HTML parsed, three.js and the modules evaluated,
  // the .glb read and loaded, the scene built, the first frame drawn): firstFrameMs once its draws
  // are issued, firstShownMs once the browser has begun the frame after the one that shows it.
  api.firstFrameMs = performance.now();
  requestAnimationFrame(() => requestAnimationFrame(() => { api.firstShownMs = performance.now(); }));
  api.app = app;
  api.character = character;
  api.setView = (y, p, r) => { app.setView(y, p, r); app.state.keyIndex = null; app.draw(); return app.info(); };
  api.setMode = (m) => { app.state.mode = m; app.dirty = true; app.draw(); return app.info(); };
  api.setTime = (t) => { app.state.time = t; app.draw(); return app.info(); };
  api.setHud = (on) => { app.state.hud = on; app.draw(); return app.info(); };
  api.act = (a) => { const ok = app.act(a); app.draw(); return ok; };
  api.info = () => { // the view as drawn: a change not drawn yet is drawn first
    if (app.dirty) { app.dirty = false; app.draw(); }
    return app.info();
  };
  api.draw = () => { app.draw(); return app.info(); };
  setStatus("ready");
  requestAnimationFrame((t) => { app.last = t; app.loop(t); });
}
