// Opens a report.html from disk (file://) in headless Chromium and prints one JSON object
// with what the Rust test (../tests/browser.rs) asserts: console errors, network requests
// that are not file:/data:/blob:, the figures present, whether WebGL works, and pixel
// statistics of the 3D view at two slider positions.
//
//   node check-report.mjs REPORT.HTML [SCREENSHOT_DIR]
//
// Chromium: $PATHFOLLOW_CHROMIUM or /usr/bin/chromium. WebGL without a GPU: SwiftShader.
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';
import path from 'node:path';

const [file, shots] = process.argv.slice(2);
if (!file) {
  console.error('usage: node check-report.mjs REPORT.HTML [SCREENSHOT_DIR]');
  process.exit(2);
}

const browser = await chromium.launch({
  executablePath: process.env.PATHFOLLOW_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: [
    '--headless',
    '--no-sandbox',
    '--disable-gpu',
    '--disable-quic',
    '--no-first-run',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
    '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader',
  ],
});
const out = { errors: [], external: [], warnings: [] };
try {
  const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  page.on('console', (m) => {
    if (m.type() === 'error') out.errors.push(m.text());
    if (m.type() === 'warning') out.warnings.push(m.text());
  });
  page.on('pageerror', (e) => out.errors.push('page error: ' + String(e)));
  page.on('requestfailed', (r) => out.errors.push('request failed: ' + r.url()));
  page.on('request', (r) => {
    const u = r.url();
    if (!/^(file|data|blob):/.test(u)) out.external.push(u);
  });
  await page.goto(pathToFileURL(path.resolve(file)).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.__report && (window.__report.ready || window.__report.failed), null, {
    timeout: 30000,
  });
  Object.assign(
    out,
    await page.evaluate(() => {
      const r = window.__report;
      const gl = r.renderer ? r.renderer.getContext() : null;
      return {
        ready: !!r.ready,
        frames: r.frames,
        webgl: !!gl,
        webglRenderer: gl ? String(gl.getParameter(gl.RENDERER)) : null,
        summaryRows: document.querySelectorAll('#summary tr').length,
        figures: [...document.querySelectorAll('figure.plot')].map((f) => ({
          id: f.id,
          svg: !!f.querySelector('svg'),
          lines: f.querySelectorAll('svg polyline, svg path, svg line').length,
          width: f.querySelector('svg') ? f.querySelector('svg').getBoundingClientRect().width : 0,
        })),
      };
    })
  );

  // The path and the trace each contribute pixels: hide one, count what changes.
  const contribution = () => page.evaluate(() => {
    const r = window.__report;
    const grab = () => {
      r.render();
      const src = r.renderer.domElement;
      const c = document.createElement('canvas');
      c.width = src.width;
      c.height = src.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(src, 0, 0);
      return ctx.getImageData(0, 0, c.width, c.height).data;
    };
    const diff = (a, b) => {
      let n = 0;
      for (let i = 0; i < a.length; i += 4) {
        if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 30) n++;
      }
      return n;
    };
    const all = grab();
    const res = {};
    for (const name of ['path', 'trace', 'arm', 'axes']) {
      const o = r.objects[name];
      if (!o) continue;
      o.visible = false;
      res[name] = diff(all, grab());
      o.visible = true;
    }
    r.render();
    return res;
  });
  // Pixel statistics of the WebGL canvas after moving the slider (as a user would).
  const stats = async (fraction, name) => {
    const s = await page.evaluate((f) => {
      const r = window.__report;
      const slider = document.getElementById('slider');
      slider.value = String(Math.round(f * (r.frames - 1)));
      slider.dispatchEvent(new Event('input', { bubbles: true }));
      const src = r.renderer.domElement;
      const c = document.createElement('canvas');
      c.width = src.width;
      c.height = src.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(src, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      // Colours of the scene (viewer.js): path #282828, trace #1f77b4, background white.
      const near = (i, rgb, tol) =>
        Math.abs(d[i] - rgb[0]) <= tol && Math.abs(d[i + 1] - rgb[1]) <= tol && Math.abs(d[i + 2] - rgb[2]) <= tol;
      let nonWhite = 0;
      let pathPx = 0;
      let tracePx = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] < 245 || d[i + 1] < 245 || d[i + 2] < 245) nonWhite++;
        if (near(i, [0x28, 0x28, 0x28], 40)) pathPx++;
        if (near(i, [0x1f, 0x77, 0xb4], 45)) tracePx++;
      }
      window.__lastPixels = d;
      return { frame: r.frame, time: document.getElementById('time').textContent, nonWhite, pathPx, tracePx, pixels: d.length / 4 };
    }, fraction);
    if (shots) await page.locator('#viewer').screenshot({ path: path.join(shots, name) });
    s.contribution = await contribution();
    return s;
  };
  out.early = await stats(0.1, 'viewer-10.png');
  await page.evaluate(() => (window.__earlyPixels = window.__lastPixels));
  out.late = await stats(0.9, 'viewer-90.png');
  out.differentPixels = await page.evaluate(() => {
    const a = window.__earlyPixels;
    const b = window.__lastPixels;
    let n = 0;
    for (let i = 0; i < a.length; i += 4) {
      if (Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]) > 30) n++;
    }
    return n;
  });
  // Play for a moment: the frame advances, then pause stops it.
  out.playback = await page.evaluate(async () => {
    const r = window.__report;
    r.setFrame(0);
    document.getElementById('play').click();
    await new Promise((res) => setTimeout(res, 700));
    const playing = r.playing;
    const advanced = r.frame;
    document.getElementById('play').click();
    const paused = !r.playing;
    return { playing, advanced, paused };
  });
  if (shots) await page.screenshot({ path: path.join(shots, 'page.png'), fullPage: false });
} catch (e) {
  out.errors.push('check script: ' + String(e && e.stack ? e.stack : e));
} finally {
  await browser.close();
}
console.log(JSON.stringify(out));
