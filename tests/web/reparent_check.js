// Re-parents a follower live from wingman-monitor's dashboard (--http-control) in headless
// Chromium (Debian's `chromium`, driven by puppeteer-core), as an operator would: once the run is
// running, selects left1 and chooses left3 (its own follower: the page refuses the cycle with its
// reason, and sends nothing), then selects left3 and chooses left1 (its grandparent: sent), waits
// until the "switch" event with cause "operator" is listed and the snapshot shows left3 on
// left1, saves a screenshot (reparent.png) and prints one JSON line:
//   {cycle: the refusal shown, posts_after_cycle: POSTs sent for it, sent: the monitor's answer,
//    event: {t, kind, uav, from, to, detail}, leader: left3's leader in the snapshot,
//    live_link: the link left1 -> left3 drawn, nominal_faint: the nominal one drawn faint,
//    console: [console errors, page errors, failed requests]}
// Usage: node reparent_check.js URL#token=TOKEN OUT_DIR TIMEOUT_SECONDS [CHROMIUM]
// Exit 0 when done (the caller checks the result), 1 on a timeout or a browser failure.
"use strict";
const path = require("path");
const { runCheck } = require("./browser");

const [url, outDir, timeoutText, chromium] = process.argv.slice(2);
const timeoutMs = 1000 * Number(timeoutText || 120);
let posts = 0;

const options = { chromium, timeoutSeconds: timeoutText, viewport: { width: 1400, height: 1000 } };
runCheck("reparent_check", options, async (page, problems) => {
  page.on("request", (r) => { if (r.method() === "POST") posts += 1; });
  page.on("response", (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  await page.goto(url, { waitUntil: "load", timeout: 30000 });
  await page.waitForFunction(() => window.wingman && window.wingman.nodes > 0 && window.wingman.status === "running",
                             { timeout: timeoutMs, polling: 50 });
  const click = async (sel) => {
    await page.waitForSelector(sel, { visible: true, timeout: 30000 });
    await page.evaluate((s) => {  // a node is an SVG <g>: dispatch the click it listens to
      document.querySelector(s).dispatchEvent(new MouseEvent("click", { bubbles: true }));
    }, sel);
  };
  const said = () => page.evaluate(() => window.wingman.steer.length);
  // A cycle: refused in the page, nothing sent.
  await click('#graph g.node[data-uav="left1"]');
  let n = await said();
  const before = posts;
  await click('#steer-list button[data-to="left3"]');
  await page.waitForFunction((k) => window.wingman.steer.length > k, { timeout: 30000, polling: 50 }, n);
  const cycle = await page.evaluate(() => document.getElementById("steer-msg").textContent);
  const postsAfterCycle = posts - before;
  // A live candidate: sent.
  await click('#graph g.node[data-uav="left3"]');
  n = await said();
  await click('#steer-list button[data-to="left1"]');
  await page.waitForFunction((k) => window.wingman.steer.some((e, i) => i >= k && (e.sent || e.error || e.refused)),
                             { timeout: 30000, polling: 50 }, n);
  const answer = await page.evaluate((k) => window.wingman.steer.slice(k).find((e) => e.sent || e.error || e.refused), n);
  if (!answer.sent) throw new Error("not sent: " + JSON.stringify(answer));
  await page.waitForFunction(() => window.wingman.events.some((e) => e.kind === "switch" && e.uav === "left3" && e.detail === "operator") &&
                                   window.wingman.last.uavs.find((u) => u.id === "left3").leader === "left1",
                             { timeout: timeoutMs, polling: 50 });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r())));
  await page.screenshot({ path: path.join(outDir, "reparent.png"), fullPage: true });
  const result = await page.evaluate(() => {
    const w = window.wingman;
    const e = w.events.find((v) => v.kind === "switch" && v.uav === "left3" && v.detail === "operator");
    const live = document.querySelector('#graph g.edge.live[data-edge="left1->left3"]');
    return { event: { t: e.t, kind: e.kind, uav: e.uav, from: e.from, to: e.to, detail: e.detail },
             leader: w.last.uavs.find((u) => u.id === "left3").leader,
             live_link: !!live && live.style.display !== "none",
             nominal_faint: document.querySelector("#graph g.edge.unused") !== null };
  });
  result.cycle = cycle;
  result.posts_after_cycle = postsAfterCycle;
  result.sent = answer.sent;
  return result;
});
