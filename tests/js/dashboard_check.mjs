// The `hil monitor web` page in a real headless browser (Debian's chromium through
// playwright-core), driven by tests/integration/test_dashboard.cpp:
//
//   node tests/js/dashboard_check.mjs URL [--gap SECONDS] [--wait SECONDS] [--chromium PATH]
//
// Loads URL in two browser contexts at once (two independent browsers as far as the server is
// concerned), waits until the page shows the bench's data, then reads what it displays twice,
// --gap seconds apart: sim time and tick, every wheel's speed with the tick of its telemetry
// sample, the node and device health rows, the footer's counts, whether the plots have ink.
// Prints one JSON line {"reads": [..], "second_page": {..}, "page_errors": [..],
// "external_requests": [..]} on stdout; the C++ test judges it. Exit 0 when it could read,
// 1 with a message on stderr when the page never showed data or the browser failed.
import { chromium } from "playwright-core";

const args = process.argv.slice(2);
const url = args[0];
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : dflt;
};
const gapS = Number(opt("--gap", "3"));
const waitS = Number(opt("--wait", "20"));
const chromiumPath = opt("--chromium", "/usr/bin/chromium");
if (!url) {
  console.error("usage: node dashboard_check.mjs URL [--gap S] [--wait S] [--chromium PATH]");
  process.exit(2);
}
const origin = new URL(url).origin;

// Everything the page displays that the test checks, read in one go (one JS task, so the values
// of one read all come from the same update).
function readPage() {
  const text = (sel) => {
    const e = document.querySelector(sel);
    return e ? e.textContent : null;
  };
  const wheels = [...document.querySelectorAll("#wheels tr[data-wheel]")].map((tr) => ({
    wheel: Number(tr.dataset.wheel),
    name: tr.querySelector('[data-field="name"]').textContent,
    tick: tr.querySelector('[data-field="tick"]').textContent,
    speed: tr.querySelector('[data-field="speed"]').textContent,
  }));
  const nodes = [...document.querySelectorAll("#nodes tr[data-node]")].map((tr) => ({
    node: tr.dataset.node,
    state: tr.querySelector('[data-field="state"]').textContent,
  }));
  const devices = [...document.querySelectorAll("#devices tr[data-device]")].map((tr) => ({
    device: tr.dataset.device,
    nmt: tr.querySelector('[data-field="nmt"]').textContent,
    heartbeat_age: tr.querySelector('[data-field="heartbeat_age"]').textContent,
  }));
  // Ink: pixels drawn on a plot's canvas (0 for an empty one).
  const ink = (id) => {
    const c = document.getElementById(id);
    if (!c || !c.width || !c.height) return 0;
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] !== 0) ++n;
    return n;
  };
  return {
    sim_time: text("#sim-time"),
    tick: text("#tick"),
    run_state: text("#run-state"),
    wheels,
    nodes,
    devices,
    timing_rows: document.querySelectorAll("#timing tr[data-timing]").length,
    latest_rows: document.querySelectorAll("#latest [data-signal]").length,
    rate_x: text('[data-signal="rate.x"]'),
    attitude_error: text('[data-signal="att_err.angle"]'),
    decimated: text("#decimated"),
    values: text("#values"),
    points: text("#points"),
    streams: text("#streams"),
    conn: text("#conn"),
    ink: { wheel_speed: ink("canvas-wheel_speed"), rate: ink("canvas-rate"), attitude: ink("canvas-attitude"),
           attitude_error: ink("canvas-attitude_error"),
           timing: ink("timing-canvas"), bus: ink("canvas-bus") },
  };
}

const ready = () =>
  document.getElementById("sim-time").textContent !== "-" &&
  document.querySelectorAll("#wheels tr[data-wheel]").length >= 2 &&
  document.querySelectorAll("#nodes tr[data-node]").length >= 1;

let browser;
try {
  browser = await chromium.launch({ executablePath: chromiumPath, headless: true, args: ["--no-sandbox"] });
  const pageErrors = [];
  const external = [];
  const open = async () => {
    const ctx = await browser.newContext();
    const page = await ctx.newPage();
    page.on("pageerror", (e) => pageErrors.push(String(e)));
    page.on("console", (m) => { if (m.type() === "error") pageErrors.push(m.text()); });
    page.on("request", (r) => { if (!r.url().startsWith(origin)) external.push(r.url()); });
    await page.goto(url, { waitUntil: "load" });
    return page;
  };
  const [page, second] = await Promise.all([open(), open()]);
  try {
    await page.waitForFunction(ready, null, { timeout: waitS * 1000, polling: 100 });
    await second.waitForFunction(ready, null, { timeout: waitS * 1000, polling: 100 });
  } catch (e) {
    console.error(`the page showed no bench data within ${waitS} s: ${e.message}`);
    console.error(JSON.stringify(await page.evaluate(readPage)));
    process.exitCode = 1;
    throw e;
  }
  const reads = [await page.evaluate(readPage)];
  const snapshot = await page.evaluate(async () => (await fetch("api/snapshot")).json());
  await page.waitForTimeout(gapS * 1000);
  reads.push(await page.evaluate(readPage));
  const secondRead = await second.evaluate(readPage);
  console.log(JSON.stringify({
    reads,
    second_page: secondRead,
    snapshot_streams: snapshot.streams,
    snapshot_signals: Object.keys(snapshot.signals).length,
    page_errors: pageErrors,
    external_requests: external,
  }));
} catch (e) {
  if (!process.exitCode) {
    console.error(`dashboard_check: ${e.message}`);
    process.exitCode = 1;
  }
} finally {
  if (browser) await browser.close();
}
