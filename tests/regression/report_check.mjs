// SPDX-License-Identifier: Apache-2.0
// Opens report pages in headless Chromium and checks that they render: no console error or
// warning, no page error, no request leaving the file (the pages must work offline), every chart
// drawn (an <svg> of reasonable size with marks in it), and the state the page reports on <body>.
// Saves a full-page screenshot of each.
//
//   node tests/regression/report_check.mjs --shots DIR PAGE.html=EXPECT [...]
//
// EXPECT: charts:N  the page's charts all render, at least N of them, plus a screen picture
//                   when the page has a picture section
//         tables     the page has charts but no libraries: the notice, no chart code
//         plain      a page without charts
// Prints one JSON line per page; exits 1 when any check fails. Chromium: $PDEM_CHROMIUM or
// /usr/bin/chromium.
import { chromium } from 'playwright-core';
import { mkdirSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
let shots = '.';
const pages = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--shots') shots = args[++i];
  else pages.push(args[i]);
}
if (pages.length === 0) {
  console.error('usage: report_check.mjs --shots DIR PAGE.html=EXPECT ...');
  process.exit(2);
}
mkdirSync(shots, { recursive: true });

const browser = await chromium.launch({
  executablePath: process.env.PDEM_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
});
let failed = false;
for (const arg of pages) {
  const eq = arg.lastIndexOf('=');
  const file = resolve(eq > 0 ? arg.slice(0, eq) : arg);
  const expect = eq > 0 ? arg.slice(eq + 1) : 'charts:1';
  const problems = [];
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const page = await context.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warning') problems.push(`console ${m.type()}: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('request', (r) => {
    const url = r.url();
    if (!url.startsWith('file:') && !url.startsWith('data:') && !url.startsWith('blob:'))
      problems.push(`the page fetched ${url}: it must be self-contained`);
  });
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}`));
  const started = Date.now();
  await page.goto(pathToFileURL(file).href, { waitUntil: 'load' });
  try {
    await page.waitForFunction(() => document.body.dataset.charts !== 'pending', null, { timeout: 30000 });
  } catch (e) {
    problems.push('the charts did not finish within 30 s');
  }
  const info = await page.evaluate(() => {
    const charts = [...document.querySelectorAll('div.chart')].map((c) => {
      const svg = c.querySelector('svg');
      const box = svg ? svg.getBoundingClientRect() : { width: 0, height: 0 };
      return {
        id: c.id,
        rendered: c.dataset.rendered === '1',
        marks: svg ? svg.querySelectorAll('path, rect, line, text, circle, polygon').length : 0,
        width: Math.round(box.width),
        height: Math.round(box.height),
      };
    });
    return {
      state: document.body.dataset.charts,
      expected: Number(document.body.dataset.chartsExpected || 0),
      charts,
      notice: document.querySelector('.nocharts') !== null,
      libraries: typeof window.vegaEmbed === 'function',
      sections: [...document.querySelectorAll('h2[id]')].map((h) => h.id),
      picture: document.querySelector('#picture') !== null,
      pellets: document.querySelectorAll('svg.pdem-snapshot circle').length,
      tables: document.querySelectorAll('table').length,
      // The animation's canvas: how many of its pixels the player painted other than white, on
      // the frame shown and after stepping to the first.
      animation: [...document.querySelectorAll('.pdem-anim')].map((a) => {
        const cv = a.querySelector('canvas');
        const painted = () => {
          const copy = document.createElement('canvas');
          copy.width = cv.width;
          copy.height = cv.height;
          const cx = copy.getContext('2d', { willReadFrequently: true });
          cx.drawImage(cv, 0, 0);
          const d = cx.getImageData(0, 0, cv.width, cv.height).data;
          let n = 0;
          for (let i = 0; i < d.length; i += 4) if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) ++n;
          return n;
        };
        const last = painted();
        const slider = a.querySelector('input');
        slider.value = '0';
        slider.dispatchEvent(new Event('input'));
        return { last, first: painted(), frames: Number(slider.max) + 1,
          label: a.querySelector('.pdem-anim-t').textContent };
      }),
    };
  });
  const [kind, min] = expect.split(':');
  if (kind === 'charts') {
    if (info.state !== 'rendered') problems.push(`charts state '${info.state}', not 'rendered'`);
    if (info.charts.length < Number(min || 1))
      problems.push(`${info.charts.length} charts, expected at least ${min}`);
    if (info.expected !== info.charts.length)
      problems.push(`${info.charts.length} chart containers for ${info.expected} specs`);
    for (const c of info.charts)
      if (!c.rendered || c.marks < 3 || c.width < 100 || c.height < 60)
        problems.push(`chart ${c.id} did not render (${JSON.stringify(c)})`);
    if (info.picture && info.pellets === 0) problems.push('the screen picture has no pellets');
  } else if (kind === 'tables') {
    if (info.state !== 'unavailable') problems.push(`charts state '${info.state}', not 'unavailable'`);
    if (!info.notice) problems.push('no notice that the charts need scripts/setup');
    if (info.libraries) problems.push('chart libraries present on a tables-only page');
  } else if (kind === 'plain') {
    if (info.state !== 'none') problems.push(`charts state '${info.state}', not 'none'`);
  } else {
    problems.push(`unknown expectation '${expect}'`);
  }
  if (info.tables === 0) problems.push('no tables');
  for (const a of info.animation)
    if (a.frames < 2 || a.last < 1000 || a.first < 1000 || !a.label.startsWith('t = '))
      problems.push(`the animation did not draw (${JSON.stringify(a)})`);
  const shot = join(shots, basename(file, '.html') === 'report' ? `${basename(resolve(file, '..'))}.png` : `${basename(file, '.html')}.png`);
  await page.screenshot({ path: shot, fullPage: true });
  await context.close();
  const ok = problems.length === 0;
  failed ||= !ok;
  console.log(JSON.stringify({ page: file, expect, ok, ms: Date.now() - started, screenshot: shot, problems,
    charts: info.charts.length, sections: info.sections, pellets: info.pellets,
    animation: info.animation }));
}
await browser.close();
process.exit(failed ? 1 : 0);
