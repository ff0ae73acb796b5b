#!/usr/bin/env node
// atlas.html in a real browser: Debian's chromium, headless, driven over the DevTools protocol
// by puppeteer-core (pinned in package-lock.json; `npm ci` in this folder installs it), with
// every request that is not for a local file failed and recorded.
//   node atlas_page_test.js FOOTHOLDS_BINARY DATASETS_REAL_DIR
// It runs `footholds atlas` on the bundled stairs (7 directions x 4 speeds), loads atlas.html
// from a file URL, picks a push through the page's controls (the direction slider's input
// event, the speed slider's arrow keys, the dial's arrow keys) and checks that the footholds
// drawn are exactly that push's in atlas.json (count, class, world position to 1e-6); that the
// screenshot's colours at the footholds are those topdown.png gives the same push (`footholds
// run` with its velocity); that the address's #d=..&s=.. selects a push on load; that a hostile
// cloud path runs no script; and that nothing was fetched and nothing was logged as an error.
// Exit 0 when every check passes, 1 when one fails, 77 (skipped) without chromium or
// puppeteer-core.
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const zlib = require("zlib");
const { execFileSync } = require("child_process");
const { pathToFileURL } = require("url");

const CHROMIUM = process.env.FOOTHOLDS_CHROMIUM || "/usr/bin/chromium";
let puppeteer;
try {
  puppeteer = require("puppeteer-core");
} catch (e) {
  console.log("browser test skipped: puppeteer-core is not installed (npm ci in tests/browser)");
  process.exit(77);
}
if (!fs.existsSync(CHROMIUM)) {
  console.log("browser test skipped: no chromium at " + CHROMIUM + " (Debian's chromium)");
  process.exit(77);
}
const [cli, realData] = process.argv.slice(2);
if (!cli || !realData) {
  console.error("usage: atlas_page_test.js FOOTHOLDS_BINARY DATASETS_REAL_DIR");
  process.exit(2);
}
const stairs = path.join(realData, "ori_entrance_stairs_06.pcd");
const pose = ["--com", "1.6,0.85,1.5", "--sensor-origin", "-0.029,-0.006,0.988"];

let passed = 0, failed = 0;
function check(ok, what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    console.error("FAILED: " + what);
  }
  return ok;
}

/// The pixels of an 8-bit RGB or RGBA PNG (not interlaced): {width, height, channels, data}.
function readPng(bytes) {
  if (bytes.readUInt32BE(0) !== 0x89504e47) throw new Error("not a PNG");
  let at = 8, width = 0, height = 0, depth = 0, type = 0, interlace = 0;
  const idat = [];
  while (at < bytes.length) {
    const n = bytes.readUInt32BE(at), kind = bytes.toString("latin1", at + 4, at + 8);
    const body = bytes.subarray(at + 8, at + 8 + n);
    if (kind === "IHDR") {
      width = body.readUInt32BE(0), height = body.readUInt32BE(4);
      depth = body[8], type = body[9], interlace = body[12];
    } else if (kind === "IDAT") {
      idat.push(body);
    } else if (kind === "IEND") {
      break;
    }
    at += 12 + n;
  }
  const channels = { 2: 3, 6: 4 }[type];
  if (depth !== 8 || !channels || interlace !== 0) throw new Error("an unexpected PNG layout");
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels, data = Buffer.alloc(stride * height);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? data[y * stride + x - channels] : 0;
      const b = y > 0 ? data[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? data[(y - 1) * stride + x - channels] : 0;
      let pred = 0;
      if (filter === 1) pred = a;
      else if (filter === 2) pred = b;
      else if (filter === 3) pred = (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      data[y * stride + x] = (line[x] + pred) & 255;
    }
  }
  return { width, height, channels, data };
}
function pixel(img, u, v) {
  const i = (v * img.width + u) * img.channels;
  return [img.data[i], img.data[i + 1], img.data[i + 2]];
}
const hex = (rgb) => "#" + rgb.map((c) => c.toString(16).padStart(2, "0")).join("");

function footholds(args) {
  execFileSync(cli, args, { stdio: ["ignore", "ignore", "pipe"] });
}

async function main() {
  const work = fs.mkdtempSync(path.join(os.tmpdir(), "footholds_browser_"));
  const t0 = Date.now();
  const out = path.join(work, "atlas");
  footholds(["atlas", stairs, ...pose, "--directions", "7", "--speeds", "0.6:1.5:0.3", "-q", "--out", out]);
  const atlas = JSON.parse(fs.readFileSync(path.join(out, "atlas.json"), "utf8"));
  const ND = atlas.directions.length, NV = atlas.speeds.length;
  check(ND === 7 && NV === 4, "the atlas is 7 directions x 4 speeds");
  // The push to pick: not the page's first, with feasible and infeasible candidates.
  let pick = null;
  for (const p of atlas.pushes) {
    const f = p.summary.feasible, n = p.summary.candidates;
    if (p.direction_index > 0 && f > 0 && n - f > 0 && (!pick || p.direction_index > pick.direction_index))
      pick = p;
  }
  if (!check(pick !== null, "a push with feasible and infeasible candidates")) return work;
  const d = pick.direction_index, s = atlas.speeds.indexOf(pick.speed);

  const browser = await puppeteer.launch({
    executablePath: CHROMIUM,
    headless: true,
    // CI runs as root: no sandbox. No network: every host name unresolvable, every request
    // that is not for a file failed below.
    args: ["--no-sandbox", "--disable-gpu", "--host-resolver-rules=MAP * ~NOTFOUND",
           "--disable-background-networking", "--disable-component-update", "--no-first-run",
           "--disable-sync", "--disable-extensions", "--force-color-profile=srgb",
           "--hide-scrollbars"],
    defaultViewport: { width: 1320, height: 1160, deviceScaleFactor: 1 },
  });
  const fetched = [], errors = [];
  async function open(file, hash) {
    const page = await browser.newPage();
    await page.setRequestInterception(true);
    page.on("request", (r) => {
      const url = r.url();
      if (url.startsWith("file:") || url.startsWith("data:")) {
        r.continue();
      } else {
        fetched.push(url);
        r.abort();
      }
    });
    page.on("console", (m) => { if (m.type() === "error") errors.push(file + ": console: " + m.text()); });
    page.on("pageerror", (e) => errors.push(file + ": page error: " + e.message));
    await page.goto(pathToFileURL(file).href + (hash || ""), { waitUntil: "load" });
    return page;
  }
  try {
    const html = path.join(out, "atlas.html");
    const page = await open(html);
    // The direction through its slider (an input event), the speed through the arrow keys
    // on its slider.
    await page.$eval("#direction", (el, v) => {
      el.value = String(v);
      el.dispatchEvent(new Event("input", { bubbles: true }));
    }, d);
    await page.focus("#speed");
    let now = Number(await page.$eval("#speed", (el) => el.value));
    for (; now < s; ++now) await page.keyboard.press("ArrowRight");
    for (; now > s; --now) await page.keyboard.press("ArrowLeft");
    const shown = await page.$eval("#atlas", (el) => [Number(el.dataset.direction), Number(el.dataset.speed)]);
    check(shown[0] === d && shown[1] === s, "the controls picked push (" + d + ", " + s + "), the page shows (" + shown + ")");
    check((await page.evaluate(() => location.hash)) === "#d=" + d + "&s=" + s, "the address names the push");

    // The footholds drawn: exactly the push's, each where atlas.json puts it.
    const drawn = await page.$$eval("#top circle.foothold", (els) => els.map((e) => {
      const r = e.getBoundingClientRect();
      return {
        cls: e.getAttribute("class"), index: Number(e.dataset.index), x: Number(e.dataset.x),
        y: Number(e.dataset.y), fill: e.getAttribute("fill"),
        u: r.left + r.width / 2, v: r.top + r.height / 2, r: r.width / 2,
      };
    }));
    const feasible = pick.candidates.filter((c) => c.feasible).length;
    check(drawn.length === pick.candidates.length, "drawn " + drawn.length + " of " + pick.candidates.length + " candidates");
    check(drawn.filter((e) => e.cls === "foothold feasible").length === feasible, "the feasible ones");
    check(drawn.filter((e) => e.cls === "foothold infeasible").length === pick.candidates.length - feasible, "the infeasible ones");
    const seen = new Set();
    let placed = 0;
    for (const e of drawn) {
      const c = pick.candidates[e.index];
      if (!c || seen.has(e.index)) continue;
      seen.add(e.index);
      if (Math.abs(e.x - c.world[0]) <= 1e-6 && Math.abs(e.y - c.world[1]) <= 1e-6 &&
          e.cls === (c.feasible ? "foothold feasible" : "foothold infeasible")) ++placed;
    }
    check(placed === pick.candidates.length, placed + " of " + pick.candidates.length + " footholds at atlas.json's positions");
    const profile = await page.$$eval("#profile circle.foothold", (els) => els.length);
    check(profile === pick.candidates.length, "the profile draws the push's candidates");

    // The same push as `footholds run` draws it: topdown.png's colour at each candidate
    // against the screenshot's, where no dot of the other kind covers it in either picture.
    const run = path.join(work, "run");
    const dir = atlas.directions[d].direction;
    footholds(["run", stairs, ...pose, "--vel", [pick.speed * dir[0], pick.speed * dir[1], 0].join(","),
               "--direction", dir.join(","), "-q", "--out", run]);
    const map = JSON.parse(fs.readFileSync(path.join(run, "footholds.json"), "utf8"));
    const tv = map.report.top_view;
    const topdown = readPng(fs.readFileSync(path.join(run, "topdown.png")));
    const shot = readPng(await page.screenshot({ type: "png" }));
    const png = map.capture.candidates.map((c) => [
      Math.round(tv.origin_px[0] + tv.px_per_m * c.world[0]), Math.round(tv.origin_px[1] - tv.px_per_m * c.world[1])]);
    const byIndex = new Map(drawn.map((e) => [e.index, e]));
    // Both draw the feasible ones last: an infeasible one is compared where no feasible dot
    // reaches its centre.
    const clear = (k, pts, radius) => pick.candidates[k].feasible || pick.candidates.every((o, j) =>
      !o.feasible || Math.hypot(pts(j)[0] - pts(k)[0], pts(j)[1] - pts(k)[1]) > radius + 1.5);
    let compared = [0, 0];
    check(map.capture.candidates.length === pick.candidates.length, "the run has the push's candidates");
    for (let k = 0; k < pick.candidates.length && k < map.capture.candidates.length; ++k) {
      const e = byIndex.get(k), c = pick.candidates[k];
      const inPage = (j) => { const o = byIndex.get(j); return [o.u, o.v]; };
      if (!clear(k, (j) => png[j], 3) || !clear(k, inPage, e.r)) continue;
      const want = pixel(topdown, png[k][0], png[k][1]);
      const got = pixel(shot, Math.floor(e.u), Math.floor(e.v));
      check(hex(want) === hex(got) && hex(got) === e.fill,
            "candidate " + k + " (" + (c.feasible ? "feasible" : "infeasible") + "): topdown.png " + hex(want) +
            ", the page " + hex(got) + " (" + e.fill + ")");
      compared[c.feasible ? 0 : 1] += 1;
    }
    console.log("browser: colours compared at " + compared[0] + " feasible and " + compared[1] + " infeasible footholds");
    check(compared[0] > 0 && compared[1] > 0, "compared " + compared[0] + " feasible and " + compared[1] + " infeasible colours");
    check(hex(pixel(topdown, png[0][0], png[0][1])) !== "#ffffff", "topdown.png draws the candidates");

    // The dial's arrow keys turn the direction; a click on the dial picks the direction
    // nearest the pointer.
    await page.$eval("#dial", (el) => el.focus());
    await page.keyboard.press("ArrowRight");
    const turned = await page.$eval("#atlas", (el) => Number(el.dataset.direction));
    check(turned === (d + 1) % ND, "the dial's arrow key turns to direction " + ((d + 1) % ND) + " (got " + turned + ")");
    const spoke = await page.$eval('#dial .spoke[data-direction="0"]', (e) => {
      const r = e.getBoundingClientRect();
      return [r.right - 2, r.top + r.height / 2];  // direction 0 points along +x
    });
    await page.mouse.click(spoke[0], spoke[1]);
    const clicked = await page.$eval("#atlas", (el) => Number(el.dataset.direction));
    check(clicked === 0, "a click on the dial's +x spoke picks direction 0 (got " + clicked + ")");
    await page.close();

    // The address selects a push on load.
    const other = await open(html, "#d=2&s=1");
    const state = await other.evaluate(() => [document.getElementById("atlas").dataset.direction,
      document.getElementById("atlas").dataset.speed, document.getElementById("direction").value,
      document.getElementById("speed").value, document.querySelectorAll("#top circle.foothold").length]);
    check(state[0] === "2" && state[1] === "1" && state[2] === "2" && state[3] === "1", "#d=2&s=1 selects push (2, 1): " + state);
    check(state[4] === atlas.pushes[2 * NV + 1].candidates.length, "and draws its candidates");
    await other.close();

    // A hostile cloud path (folders named so that the path holds markup and a script's end):
    // shown as text, nothing run.
    const names = ["h<", "script><script>window.__injected=1<", "script><img src=x onerror=\"window.__injected=2\">\u2028<!--<script>"];
    const folder = path.join(work, ...names);
    fs.mkdirSync(folder, { recursive: true });
    const hostile = path.join(folder, "s.pcd");
    fs.copyFileSync(stairs, hostile);
    const hout = path.join(work, "hostile");
    footholds(["atlas", hostile, ...pose, "--directions", "2", "--speeds", "1", "-q", "--out", hout]);
    const bad = await open(path.join(hout, "atlas.html"));
    const after = await bad.evaluate(() => [typeof window.__injected, document.querySelectorAll("img").length,
      document.scripts.length, document.getElementById("title").textContent]);
    check(after[0] === "undefined", "no injected script ran (window.__injected is " + after[0] + ")");
    check(after[1] === 0, "no injected image element");
    check(after[2] === 2, "two script elements, the data's and the page's (" + after[2] + ")");
    check(after[3] === "footholds capture atlas: " + hostile, "the hostile path shown as text");
    await bad.close();
  } finally {
    await browser.close();
  }
  check(fetched.length === 0, "nothing fetched (" + fetched.join(", ") + ")");
  check(errors.length === 0, "no console or page errors:\n  " + errors.join("\n  "));
  console.log("browser: atlas page checked in " + (Date.now() - t0) + " ms");
  return work;
}

main().then((work) => {
  if (work) fs.rmSync(work, { recursive: true, force: true });
  console.log(passed + " passed, " + failed + " failed");
  process.exit(failed ? 1 : 0);
}, (e) => {
  console.error(e && e.stack ? e.stack : String(e));
  console.log(passed + " passed, " + (failed + 1) + " failed");
  process.exit(1);
});
