// Opens a quadnav report in headless Chromium and checks that it rendered, offline.
// Usage: node report_test.mjs WEB_DIR REPORT.html flight SCREENSHOT.png COURSE.json
//        node report_test.mjs WEB_DIR REPORT.html batch SCREENSHOT.png FAILED_RUNS
// Fails on any console error, page error, failed request or request leaving the page's file, and
// when a plot is missing or has another number of traces than the course says it must have.
import { createRequire } from 'node:module';
import { existsSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [webDir, reportPath, kind, screenshot, extra] = process.argv.slice(2);
const coursePath = extra;
if (!webDir || !reportPath || !kind || !screenshot) {
  console.error('usage: node report_test.mjs WEB_DIR REPORT.html flight|batch SCREENSHOT.png [COURSE.json]');
  process.exit(2);
}
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';
if (!existsSync(chromiumPath)) {
  console.error(`FAIL: ${chromiumPath} not found: run scripts/setup.sh --browser (Debian's chromium)`);
  process.exit(1);
}
const require = createRequire(resolve(webDir, 'package.json'));
const { chromium } = require('playwright-core');

// Expected traces per plot, from the course file alone (not from the page).
function expectedPlots() {
  if (kind === 'batch') {
    return { hist_course: 1, hist_step: 1, scatter: 2, rate_by_obstacles: 1, rate_by_setting: 1 };
  }
  const course = JSON.parse(readFileSync(coursePath, 'utf8'));
  const n = (course.obstacles || []).length;
  return {
    // box, each cylinder + inflated outline, path, plan, flown and its legend entry, cube, start,
    // target
    scene: 1 + 2 * n + 7,
    position: 6, attitude: 3, rotors: 7, total_thrust: 2,
    clearance: n > 0 ? 3 : 2, params: 27, solve_time: 3, iterations: 1,
  };
}

const problems = [];
const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const url = pathToFileURL(resolve(reportPath)).href;
  // Every console error or warning fails, except the two performance notices that headless
  // Chromium's software WebGL prints for plotly's 3D scene (not the page's doing: docs/reports.md).
  const browserNotice = /GL Driver Message .*GPU stall due to ReadPixels|willReadFrequently/;
  page.on('console', (m) => {
    if ((m.type() === 'error' || m.type() === 'warning') && !browserNotice.test(m.text()))
      problems.push(`console ${m.type()}: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('requestfailed', (r) => problems.push('failed request: ' + r.url()));
  page.on('request', (r) => {
    if (r.url() !== url && !r.url().startsWith('data:') && !r.url().startsWith('blob:'))
      problems.push('request outside the page (the report must work offline): ' + r.url());
  });
  await page.goto(url, { waitUntil: 'load', timeout: 120000 });
  await page.waitForFunction(() => window.quadnavReport &&
    (window.quadnavReport.ready || window.quadnavReport.error), null, { timeout: 120000 });
  const state = await page.evaluate(() => {
    const r = window.quadnavReport;
    const plots = {};
    for (const p of r.plots) {
      const div = document.getElementById(p.id);
      plots[p.id] = {
        data: div && div.data ? div.data.length : -1,
        full: div && div._fullData ? div._fullData.length : -1,
        svg: div ? div.querySelectorAll('.main-svg').length : 0,
        gl: div ? div.querySelectorAll('canvas').length : 0,
        text: div ? div.innerText : '',
      };
    }
    return { kind: r.kind, error: r.error, plots };
  });
  if (state.error) problems.push('report script error: ' + state.error);
  if (state.kind !== kind) problems.push(`report kind ${state.kind}, expected ${kind}`);
  const expected = expectedPlots();
  for (const [id, n] of Object.entries(expected)) {
    const p = state.plots[id];
    if (!p) { problems.push(`plot '${id}' missing`); continue; }
    if (p.full !== n) problems.push(`plot '${id}': ${p.full} traces rendered, expected ${n}`);
    if (p.svg === 0) problems.push(`plot '${id}': nothing drawn`);
    if (id === 'scene' && p.gl === 0) problems.push("plot 'scene': no WebGL canvas");
    if (/WebGL is not supported/i.test(p.text)) problems.push(`plot '${id}': WebGL unavailable`);
  }
  for (const id of Object.keys(state.plots))
    if (!(id in expected)) problems.push(`unexpected plot '${id}' (update the test)`);
  if (kind === 'flight') {
    const header = await page.locator('.verdict').innerText();
    if (!/SUCCESS|FAILED/.test(header)) problems.push('no verdict in the header');
    // A flight with --presolve shows it among the figures (summary.json beside the report).
    const summary = JSON.parse(readFileSync(resolve(reportPath, '..', 'summary.json'), 'utf8'));
    const figures = await page.locator('table.figures').first().innerText();
    if (summary.compute.presolve_status && !/presolve before t = 0/.test(figures))
      problems.push('the presolve is not among the figures');
  } else {
    // Every reason links to its list; every failed run is listed once with its replay command.
    const f = await page.evaluate(() => {
      const links = [...document.querySelectorAll('a[href^="#reason-"]')];
      return {
        links: links.length,
        dangling: links.filter((a) => !document.getElementById(a.getAttribute('href').slice(1))).length,
        items: document.querySelectorAll('ol.replays li').length,
        withCommand: [...document.querySelectorAll('ol.replays li')]
          .filter((li) => /quadnav (generate|fly)/.test(li.querySelector('code')?.innerText || '')).length,
      };
    });
    const failed = Number(extra || 0);
    if (f.dangling) problems.push(`${f.dangling} failure-reason links lead nowhere`);
    if (failed > 0 && f.links === 0) problems.push('no failure reasons listed');
    if (f.items !== failed) problems.push(`${f.items} failed runs listed, expected ${failed}`);
    if (f.withCommand !== failed) problems.push(`${f.withCommand} replay commands, expected ${failed}`);
  }
  await page.screenshot({ path: screenshot, fullPage: true });
} finally {
  await browser.close();
}
if (problems.length) {
  for (const p of problems) console.error('FAIL: ' + p);
  process.exit(1);
}
console.log(`ok: ${reportPath} rendered offline (${kind}); screenshot ${screenshot}`);
