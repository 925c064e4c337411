// tests/web/browser.js: what the browser checks share. Headless Debian chromium driven by
// puppeteer-core; a deadline that closes the browser and exits 1; one page whose console errors,
// page errors and failed requests are collected as `problems`; the check's result printed as one
// JSON line (with `console: problems`) and exit 0, or exit 1 naming what failed.
"use strict";
const puppeteer = require("puppeteer-core");

/// Opens a page (`viewport`: {width, height}) and runs `check(page, problems)`, which goes to its
/// URL, does its work and returns the result object. `keepConsole(text)` says which console
/// errors count as problems (default: all). Never returns: the process exits.
async function runCheck(name, { chromium, timeoutSeconds, viewport, keepConsole = () => true }, check) {
  const browser = await puppeteer.launch({
    executablePath: chromium || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"],
    timeout: 60000,
  });
  const problems = [];
  const killer = setTimeout(async () => {
    console.error(`${name}: timed out; problems so far: ` + JSON.stringify(problems));
    await browser.close().catch(() => {});
    process.exit(1);
  }, 1000 * Number(timeoutSeconds || 120));
  try {
    const page = await browser.newPage();
    await page.setViewport(viewport);
    page.on("console", (m) => { if (m.type() === "error" && keepConsole(m.text())) problems.push("console: " + m.text()); });
    page.on("pageerror", (e) => problems.push("pageerror: " + e.message));
    page.on("requestfailed", (r) => problems.push("requestfailed: " + r.url()));
    const result = await check(page, problems);
    result.console = problems;
    clearTimeout(killer);
    await browser.close();
    process.stdout.write(JSON.stringify(result) + "\n");
    process.exit(0);
  } catch (e) {
    console.error(`${name}: ` + (e && e.stack ? e.stack : e) + "; problems: " + JSON.stringify(problems));
    await browser.close().catch(() => {});
    process.exit(1);
  }
}

module.exports = { runCheck };
