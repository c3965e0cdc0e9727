// Drives `mechfab serve` in headless Chromium as a maker would (issue 18, item 5): open the
// page, choose a scene, press Build, wait for the links, download the 3MF, open the report.
// With KIT (the word "kit"), the kit box is ticked too and kit.3mf is downloaded as well.
// Usage: node serve_browser_driver.cjs URL SCENE OUT_DIR NODE_MODULES CHROMIUM [KIT]
const path = require('path');
const fs = require('fs');
const [url, scene, outDir, modules, executablePath, kit] = process.argv.slice(2);
const { chromium } = require(path.join(modules, 'playwright-core'));

(async () => {
  const result = { console_errors: [], page_errors: [], network_requests: [] };
  const browser = await chromium.launch({ executablePath, headless: true });
  try {
    const context = await browser.newContext({ acceptDownloads: true });
    await context.route(/^(https?|wss?|ftp):/i, (route) => {
      const u = route.request().url();
      if (u.startsWith(url)) return route.continue();
      result.network_requests.push(u);
      return route.abort();
    });
    const page = await context.newPage();
    page.on('console', (m) => { if (m.type() === 'error') result.console_errors.push(m.text()); });
    page.on('pageerror', (e) => result.page_errors.push(String(e)));
    await page.goto(url, { waitUntil: 'load' });
    result.title = await page.title();
    await page.setInputFiles('#scene', scene);
    if (kit === 'kit') await page.check('#kit');
    await page.click('#build');
    await page.waitForSelector('#links a[href$="mechanism.3mf"]', { timeout: 180000 });
    result.stage = await page.textContent('#stage');
    result.progress = Number(await page.getAttribute('#bar', 'value'));
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#links a[href$="mechanism.3mf"]')]);
    result.download_name = download.suggestedFilename();
    await download.saveAs(path.join(outDir, 'downloaded.3mf'));
    if (kit === 'kit') {
      const [k] = await Promise.all([page.waitForEvent('download'), page.click('#links a[href$="kit.3mf"]')]);
      result.kit_download_name = k.suggestedFilename();
      await k.saveAs(path.join(outDir, 'downloaded-kit.3mf'));
    }
    const report = await page.getAttribute('#links a[href$="report.html"]', 'href');
    const viewer = await context.newPage();
    await viewer.goto(new URL(report, url).href, { waitUntil: 'load' });
    result.report_title = await viewer.title();
    result.report_has_card = (await viewer.$('#print')) !== null;
  } finally {
    await browser.close();
  }
  fs.writeFileSync(path.join(outDir, 'result.json'), JSON.stringify(result, null, 2));
})().catch((e) => {
  console.error(e && e.stack ? e.stack : String(e));
  process.exit(1);
});
