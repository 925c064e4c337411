// Drives `wingman topology edit`'s page in headless Chromium (Debian's `chromium`, driven by
// puppeteer-core) by clicks, as a user would, and prints one JSON line with what the page showed.
//
//   tree:      on chain5 (lead -> uav1 -> uav2 -> uav3 -> uav4): moves uav3 under uav1 and uav4
//              under the lead (edge, "Change leader…", UAV), adds a backup edge uav2 -> uav3,
//              makes a cycle (lead -> uav1 becomes uav2 -> uav1), screenshots it (editor.png),
//              tries to save (refused), undoes, marks uav2 -> uav3 nominal (uav1 -> uav3 becomes
//              the backup), renames uav4 to tail, saves.
//   unchanged: clicks Save at once.
//
// Output: {steps: [{what, problems: [messages], edges: ["a->b"]}], cycle: {message, marked:
// [edges drawn as problems], title}, refusal, saved, console: [console errors, page errors]}
// Usage: node editor_check.js URL OUT_DIR MODE TIMEOUT_SECONDS [CHROMIUM]
// Exit 0 when done (the caller checks the result), 1 on a timeout or a browser failure.
"use strict";
const path = require("path");
const { runCheck } = require("./browser");

const [url, outDir, mode, timeoutText, chromium] = process.argv.slice(2);
const timeoutMs = 1000 * Number(timeoutText || 120);

// The editor answers refused edits with 4xx, which the console reports as errors: not problems.
const options = { chromium, timeoutSeconds: timeoutText, viewport: { width: 1200, height: 620 },
                  keepConsole: (t) => !/status of 4\d\d/.test(t) };
runCheck("editor_check", options, async (page) => {
  await page.goto(url, { waitUntil: "load", timeout: 30000 });
  await page.waitForFunction(() => window.editor && window.editor.ready && window.editor.drawn > 0,
                             { timeout: 30000, polling: 50 });
  const result = { steps: [] };

  const drawn = () => page.evaluate(() => window.editor.drawn);
  // Runs `act` (clicks) and waits until the page has drawn the server's answer.
  async function changes(what, act) {
    const before = await drawn();
    await act();
    await page.waitForFunction((n) => window.editor.drawn > n && !window.editor.busy, { timeout: 20000, polling: 50 }, before);
    const s = await page.evaluate(() => ({
      problems: window.editor.state.problems.map((p) => p.message),
      edges: window.editor.state.edges.map((e) => e.from + "->" + e.to),
    }));
    result.steps.push(Object.assign({ what }, s));
    return s;
  }
  // Runs `act` and waits for a message in the page's status line (an answer without a change).
  async function message(act) {
    await page.evaluate(() => { window.editor.message = ""; });
    await act();
    await page.waitForFunction(() => window.editor.message !== "" && !window.editor.busy, { timeout: 20000, polling: 50 });
    return page.evaluate(() => window.editor.message);
  }
  const node = (id) => page.click(`#graph g.node[data-uav="${id}"]`);
  const edge = async (t) => {
    const p = await page.evaluate((k) => window.editor.edgePoint(k), t);
    if (!p) throw new Error("no edge " + t + " drawn");
    await page.mouse.click(p.x, p.y);
    await page.waitForSelector(`#graph g.edge.selected[data-edge="${t}"]`, { timeout: 5000 });
  };
  const button = (id) => page.click("#" + id);
  const newLeader = (t, leader) => changes(`${t}: leader ${leader}`, async () => {
    await edge(t);
    await button("retarget-from");
    await node(leader);
  });

  if (mode === "tree") {
    await newLeader("uav2->uav3", "uav1");
    await newLeader("uav3->uav4", "lead");
    await changes("backup uav2 -> uav3", async () => {
      await node("uav2");
      await button("connect-backup");
      await node("uav3");
    });
    const cycle = await newLeader("lead->uav1", "uav2");
    result.cycle = await page.evaluate(() => {
      const p = window.editor.state.problems.find((x) => x.message.includes("form a cycle"));
      const marked = [...document.querySelectorAll("#graph g.edge.problem")].map((g) => g.dataset.edge);
      const g = document.querySelector('#graph g.edge.problem[data-edge="uav2->uav1"]');
      return { message: p ? p.message : null, marked, title: g ? g.querySelector("title").textContent : null,
               listed: [...document.querySelectorAll("#problems li")].map((li) => li.textContent) };
    });
    result.cycle.problems = cycle.problems;
    await edge("uav2->uav1");  // its problem in the side panel too
    result.cycle.panel = await page.evaluate(() => document.querySelector("#selection").textContent);
    await page.screenshot({ path: path.join(outDir, "editor.png") });
    result.refusal = await message(() => button("save"));
    await changes("undo", () => button("undo"));
    await changes("mark uav2 -> uav3 nominal", async () => {
      await edge("uav2->uav3");
      await button("mark-nominal");
    });
    await changes("rename uav4 to tail", async () => {
      await node("uav4");
      await page.click("#rename-to", { clickCount: 3 });
      await page.type("#rename-to", "tail");
      await button("rename");
    });
  }
  result.saved = await message(() => button("save"));
  result.final = await page.evaluate(() => ({ dirty: window.editor.state.dirty, problems: window.editor.state.problems.length }));
  return result;
});
