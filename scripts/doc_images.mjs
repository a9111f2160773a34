// SPDX-License-Identifier: Apache-2.0
// Screenshots of parts of a report page for the docs (docs/img/), taken in headless Chromium
// after the page's charts have drawn, so the pictures in the docs are the program's own output.
//
//   node scripts/doc_images.mjs REPORT.html SELECTOR=OUT.png [SELECTOR=OUT.png ...]
//
// SELECTOR: a CSS selector of the element to capture, or "section:ID" for a report section
// (its <h2 id=ID> down to the next <h2>). Chromium: $PDEM_CHROMIUM or /usr/bin/chromium.
import { chromium } from 'playwright-core';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [file, ...shots] = process.argv.slice(2);
if (!file || shots.length === 0) {
  console.error('usage: doc_images.mjs REPORT.html SELECTOR=OUT.png ...');
  process.exit(2);
}
const browser = await chromium.launch({
  executablePath: process.env.PDEM_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 900 }, deviceScaleFactor: 1 });
await page.goto(pathToFileURL(resolve(file)).href, { waitUntil: 'load' });
await page.waitForFunction(() => document.body.dataset.charts !== 'pending', null, { timeout: 60000 });
let failed = false;
for (const s of shots) {
  const eq = s.lastIndexOf('=');
  const selector = s.slice(0, eq), out = s.slice(eq + 1);
  let clip = null;
  if (selector.startsWith('section:')) {
    clip = await page.evaluate((id) => {
      const h = document.getElementById(id);
      if (!h) return null;
      let bottom = h.getBoundingClientRect().bottom;
      for (let e = h.nextElementSibling; e && e.tagName !== 'H2'; e = e.nextElementSibling)
        bottom = Math.max(bottom, e.getBoundingClientRect().bottom);
      const top = h.getBoundingClientRect().top;
      return { x: 0, y: top + window.scrollY - 8, width: document.documentElement.clientWidth,
        height: bottom - top + 16 };
    }, selector.slice('section:'.length));
    if (clip) await page.screenshot({ path: out, clip, fullPage: true });
  } else {
    const el = await page.$(selector);
    if (el) await el.screenshot({ path: out });
    clip = el;
  }
  if (!clip) {
    console.error(`${selector}: not on the page`);
    failed = true;
  } else {
    console.log(`${selector} -> ${out}`);
  }
}
await browser.close();
process.exit(failed ? 1 : 0);
