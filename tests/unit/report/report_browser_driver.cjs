// Opens a report.html from disk in headless Chromium (playwright-core, Debian's chromium) and
// measures what a person would see. Run by tests/unit/report/report_browser_test.cpp:
//   node report_browser_driver.cjs REPORT.html OUTDIR NODE_MODULES CHROMIUM
// Writes OUTDIR/result.json (and the screenshots as OUTDIR/*.png); the GoogleTest test judges.
// Any request leaving the machine (http, https, ws) is recorded and aborted: the report must
// need none.
'use strict';
const fs = require('fs');
const path = require('path');
const { pathToFileURL } = require('url');

const [html, outDir, modules, executablePath] = process.argv.slice(2);
const { chromium } = require(path.join(modules, 'playwright-core'));

// What the GoogleTest side compares: per screenshot, the share of pixels off the page's
// background, of saturated pixels (the parts; background, grid and chassis are grey), of
// red ones (part 0) and blue ones (part 1); per pair, the share of pixels that changed.
async function measure(page, shots) {
  return page.evaluate(async (shots) => {
    async function pixels(b64) {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0);
      return g.getImageData(0, 0, c.width, c.height).data;
    }
    const px = {};
    for (const [name, b64] of Object.entries(shots)) px[name] = await pixels(b64);
    const stats = {};
    for (const [name, d] of Object.entries(px)) {
      let off = 0, colourful = 0, red = 0, blue = 0;
      const n = d.length / 4;
      for (let i = 0; i < d.length; i += 4) {
        const r = d[i], g = d[i + 1], b = d[i + 2];
        if (Math.abs(r - 0xf3) + Math.abs(g - 0xf4) + Math.abs(b - 0xf6) > 30) ++off;
        if (Math.max(r, g, b) - Math.min(r, g, b) > 60) ++colourful;
        if (r > g + 60 && r > b + 60) ++red;
        if (b > r + 60 && b > g + 30) ++blue;
      }
      stats[name] = { pixels: n, off_background: off / n, colourful: colourful / n, red: red / n, blue: blue / n };
    }
    const diff = (a, b) => {
      const x = px[a], y = px[b];
      if (x.length !== y.length) return 1;
      let changed = 0;
      for (let i = 0; i < x.length; i += 4)
        if (Math.abs(x[i] - y[i]) + Math.abs(x[i + 1] - y[i + 1]) + Math.abs(x[i + 2] - y[i + 2]) > 30) ++changed;
      return changed / (x.length / 4);
    };
    return {
      stats,
      diff: {
        playing: diff('playing-1', 'playing-2'),
        paused: diff('paused-1', 'paused-2'),
        hidden: diff('paused-1', 'hidden-part-0'),
        shown_again: diff('paused-1', 'shown-again'),
        scrubbed: diff('shown-again', 'scrubbed'),
      },
    };
  }, shots);
}

(async () => {
  const started = Date.now();
  const timings = {};
  const result = { console_errors: [], page_errors: [], network_requests: [], dialogs: [], timings_ms: timings };
  const browser = await chromium.launch({
    executablePath,
    headless: true,
    // No GPU here: WebGL through ANGLE on SwiftShader, the CPU rasteriser Chromium ships.
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  timings.launch = Date.now() - started;
  try {
    result.browser = browser.version();
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, deviceScaleFactor: 1 });
    await context.route(/^(https?|wss?|ftp):/i, (route) => {
      result.network_requests.push(route.request().url());
      return route.abort();
    });
    const page = await context.newPage();
    page.on('console', (m) => { if (m.type() === 'error') result.console_errors.push(m.text()); });
    page.on('pageerror', (e) => result.page_errors.push(String(e && e.stack ? e.stack : e)));
    page.on('dialog', (d) => { result.dialogs.push(d.message()); d.dismiss().catch(() => {}); });

    let t = Date.now();
    await page.goto(pathToFileURL(html).href, { waitUntil: 'load' });
    timings.load = Date.now() - t;
    t = Date.now();
    await page.waitForSelector('#view3d-canvas[data-ready="1"]', { timeout: 30000 });
    timings.first_frame = Date.now() - t;

    result.title = await page.title();
    result.part_names = await page.$$eval('.part-name', (els) => els.map((e) => e.textContent));
    result.warnings = await page.$$eval('#warnings li', (els) => els.map((e) => e.textContent));
    result.repairs = await page.$$eval('#repair li', (els) => els.map((e) => e.textContent));
    result.view_title = await page.textContent('#view3d h2');
    result.stage_rows = await page.$$eval('#stages tbody tr', (rows) => rows.map((r) => r.textContent));
    result.webgl_renderer = await page.evaluate(() => {
      const gl = document.createElement('canvas').getContext('webgl2');
      if (!gl) return null;
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      return gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER);
    });

    t = Date.now();
    const canvas = page.locator('#view3d-canvas');
    const shots = {};
    const shot = async (name) => {
      const png = await canvas.screenshot();
      fs.writeFileSync(path.join(outDir, name + '.png'), png);
      shots[name] = png.toString('base64');
    };
    await shot('playing-1');
    await page.waitForTimeout(700);
    await shot('playing-2');
    result.frame_label_playing = await page.textContent('#view3d-frame');

    await page.click('#view3d-play');
    result.play_button_paused = await page.textContent('#view3d-play');
    await page.waitForTimeout(250);
    await shot('paused-1');
    await page.waitForTimeout(500);
    await shot('paused-2');
    // Drawn only while something changes: nothing while paused and untouched.
    const r1 = await page.evaluate(() => window.mechfabView.renders());
    await page.waitForTimeout(500);
    result.renders_while_paused = (await page.evaluate(() => window.mechfabView.renders())) - r1;

    await page.uncheck('#part-0');
    await page.waitForTimeout(250);
    await shot('hidden-part-0');
    await page.check('#part-0');
    await page.waitForTimeout(250);
    await shot('shown-again');

    // Drag the slider half a period on, as a person would with the mouse.
    const frames = Number(await page.getAttribute('#view3d-scrub', 'max')) + 1;
    const before = Number(await page.inputValue('#view3d-scrub'));
    const target = (before + Math.floor(frames / 2)) % frames;
    await page.$eval('#view3d-scrub', (el, v) => {
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }, target);
    await page.waitForTimeout(250);
    await shot('scrubbed');
    result.frames = frames;
    result.scrub_target = target;
    result.frame_label_scrubbed = await page.textContent('#view3d-frame');
    // Click the first part where it shows: the view names it.
    result.picked_point = await page.evaluate(() => window.mechfabView.pointOf(0));
    if (result.picked_point) {
      await page.mouse.click(result.picked_point.x, result.picked_point.y);
      await page.waitForTimeout(150);
    }
    result.picked_name = await page.textContent('#view3d-picked');
    // The figures that now light the picked part (a style for its data-part in their SVG).
    result.lit_figures = await page.$$eval('img.figure', (els, name) => els.filter((e) => {
      const svg = atob(e.src.slice(e.src.indexOf(',') + 1));
      return name && svg.includes('<style>[data-part="' + name + '"]') && svg.includes('data-part="' + name + '" ');
    }).map((e) => e.alt), result.picked_name);
    result.swatches = await page.$$eval('.swatch', (els) => els.map((e) => getComputedStyle(e).backgroundColor));
    result.scale_text = await page.textContent('#view3d-scale b');
    result.view_buttons = await page.$$eval('button.view-preset', (els) => els.map((e) => e.dataset.view));
    timings.interaction = Date.now() - t;

    const analysis = await context.newPage();
    Object.assign(result, await measure(analysis, shots));
    // At phone width the page does not scroll sideways.
    await page.setViewportSize({ width: 420, height: 800 });
    await page.waitForTimeout(200);
    result.scroll_width_420 = await page.evaluate(() => document.documentElement.scrollWidth);
    await context.close();
  } finally {
    await browser.close();
  }
  timings.total = Date.now() - started;
  fs.writeFileSync(path.join(outDir, 'result.json'), JSON.stringify(result, null, 2));
})().catch((e) => {
  console.error(e && e.stack ? e.stack : String(e));
  process.exit(1);
});
