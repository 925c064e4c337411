// Loads wingman-monitor's dashboard in headless Chromium (Debian's `chromium`, driven by
// puppeteer-core) and follows a run: prints "READY <nodes>" on stdout once the formation graph is
// drawn (the caller then starts the agents), waits until the run has completed, saves a
// screenshot, and prints one JSON line:
//   {nodes: [ids], colours: {id: [colours in the order seen]}, final: {id: colour},
//    snapshots, status, events: [{t, kind, uav}] as listed, shown: [the list's text],
//    plot: {points, first, last, filled: [non-null points per follower]},
//    rtf: {shown: text, value: number}, console: [console errors and page errors]}
// Opened after a finished run (the monitor kept serving) it reports at once.
// Usage: node dashboard_check.js URL OUT_DIR TIMEOUT_SECONDS [CHROMIUM]
// Exit 0 when done (the caller checks the result), 1 on a timeout or a browser failure.
"use strict";
const path = require("path");
const { runCheck } = require("./browser");

const [url, outDir, timeoutText, chromium] = process.argv.slice(2);
const timeoutMs = 1000 * Number(timeoutText || 120);

const options = { chromium, timeoutSeconds: timeoutText, viewport: { width: 1400, height: 1000 } };
runCheck("dashboard_check", options, async (page, problems) => {
  page.on("response", (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  await page.goto(url, { waitUntil: "load", timeout: 30000 });
  await page.waitForFunction(() => window.wingman && window.wingman.nodes > 0 && window.wingman.snapshots > 0,
                             { timeout: 30000, polling: 50 });
  const n = await page.evaluate(() => window.wingman.nodes);
  process.stdout.write(`READY ${n}\n`);
  await page.waitForFunction(() => window.wingman.status === "completed" || window.wingman.status === "failed",
                             { timeout: timeoutMs, polling: 50 });
  // ... and the history of the whole run, which follows the final snapshot.
  await page.waitForFunction(() => window.wingman.historyEnd === window.wingman.last.t,
                             { timeout: 30000, polling: 50 });
  // The final snapshot is drawn once it is received: give the page its next frame.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r())));
  await page.screenshot({ path: path.join(outDir, "dashboard.png"), fullPage: true });
  const result = await page.evaluate(() => {
    const nodes = [...document.querySelectorAll("#graph g.node")].map((g) => g.dataset.uav);
    const final = {};
    for (const g of document.querySelectorAll("#graph g.node")) final[g.dataset.uav] = g.dataset.colour || null;
    const w = window.wingman;
    const data = w.plotData();
    const plot = { points: data[0].length, first: data[0][0], last: data[0][data[0].length - 1],
                   filled: data.slice(1).map((s) => s.filter((v) => v !== null).length) };
    return { nodes, colours: w.colours, final, snapshots: w.snapshots, status: w.status,
             events: w.events.map((e) => ({ t: e.t, kind: e.kind, uav: e.uav })),
             shown: [...document.querySelectorAll("#events li")].map((li) => li.textContent),
             plot, rtf: { shown: document.getElementById("rtf").textContent, value: w.last.rtf } };
  });
  return result;
});
