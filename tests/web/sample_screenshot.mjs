// A screenshot of the web sample (docs/images/web_sample.png) with the slider at each of the given
// turns, side by side: node tests/web/sample_screenshot.mjs OUT.png [DEGREES ...]
// (after bash samples/web/build-data.sh).
import puppeteer from 'puppeteer-core';

import { serve } from '../../samples/web/serve.mjs';

const [out, ...turns] = process.argv.slice(2);
if (!out) {
  console.error('usage: node sample_screenshot.mjs OUT.png [DEGREES ...]');
  process.exit(2);
}
const { server, base } = await serve();
const browser = await puppeteer.launch({
  executablePath: '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist']
});
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1040, height: 480 });
  await page.goto(`${base}/repo/samples/web/index.html?size=480x360`);
  await page.waitForFunction('window.sampleReady === true || window.sampleError !== undefined', { timeout: 120000 });
  const error = await page.evaluate(() => window.sampleError);
  if (error) throw new Error(error);
  for (const degrees of turns.length ? turns : ['0']) {
    await page.evaluate((d) => {
      const slider = document.getElementById('turn');
      slider.value = String(Number(d) / 30);
      slider.dispatchEvent(new Event('input'));
    }, degrees);
    const path = turns.length > 1 ? out.replace(/\.png$/, `_${degrees}.png`) : out;
    await page.screenshot({ path });
    console.log(`wrote ${path}`);
  }
} finally {
  await browser.close();
  server.close();
}
