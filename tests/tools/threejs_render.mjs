// Renders volbake outputs with three.js in headless Chromium (tests/cli/engines/threejs.sh).
//   node threejs_render.mjs CASES.json OUT.json
// CASES.json: { "view": [x,y,z], "page": PAGE.mjs (default threejs_page.mjs), "cases": [ {
//   "name", "gltf", "tex", "kind": "ktx2"|"raw"|"png"|"exr", "format", "define", "flipW",
//   "fetch": "plain" (the trilinear texture() call, not the shipped one), ... } ],
//   "normalMap": PNG (for an asset without one), "border": {"jump", "radius"} (out.json then
//   splits each case's figures: near the rendered uv's jumps and elsewhere) } with paths relative to CASES.json's folder ("define": the packing's decode, VOLBAKE_RGB10A2
// or VOLBAKE_RGBA8U; VOLBAKE_HEIGHTS is the loader's, from the texture's volbake.wCode, and
// out.json's "defines" says what each case got).  Serves
// that folder, three (tests/tools/node_modules) and shaders/ from a local http server on
// a free port, drives Debian's chromium through puppeteer-core (SwiftShader WebGL2, no
// GPU) and writes the page's pixel comparisons to OUT.json.  The world->texture matrix
// comes from the KTX2 key volbake.worldToTexture (read with ktx-parse), the .raw's JSON or
// a flipbook's sidecar TEX.json (which also gives its tiles and depth: c.side).
import { createServer } from 'node:http';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { read } from 'ktx-parse';
import puppeteer from 'puppeteer-core';

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, '../..');
const [casesPath, outPath] = process.argv.slice(2);
if (!casesPath || !outPath) {
    process.stderr.write('usage: node threejs_render.mjs CASES.json OUT.json\n');
    process.exit(2);
}
const dataDir = dirname(resolve(casesPath));
const spec = JSON.parse(readFileSync(casesPath, 'utf8'));

for (const c of spec.cases) {
    const file = join(dataDir, c.tex);
    if (c.kind === 'ktx2') {
        const k = read(new Uint8Array(readFileSync(file)));
        const v = k.keyValue['volbake.worldToTexture'];
        const text = typeof v === 'string' ? v : new TextDecoder().decode(v);
        c.worldToTexture = text.replace(/\0+$/, '').trim().split(/\s+/).map(Number);
        const w = k.keyValue['volbake.wCode'];
        c.wCode = w === undefined ? undefined : (typeof w === 'string' ? w : new TextDecoder().decode(w)).replace(/\0+$/, '');
    } else if (c.kind === 'png' || c.kind === 'exr') {
        c.side = JSON.parse(readFileSync(file + '.json', 'utf8'));
        c.worldToTexture = c.side.world_to_texture;
        c.wCode = c.side.metadata['volbake.wCode'];
        if (c.side.schema !== 'volbake.flipbook/1' || c.side.container !== c.kind)
            throw new Error(`${c.tex}: not a volbake ${c.kind} flipbook sidecar`);
    } else {
        const j = JSON.parse(readFileSync(file.replace(/\.raw$/, '.json'), 'utf8'));
        c.worldToTexture = j.world_to_texture;
        c.dims = j.dims;
        c.format = j.format;
        c.wCode = j.report.w_code;
    }
    // as a loader must (README "Near chart borders"): the shader cannot read metadata, so
    // VOLBAKE_HEIGHTS is defined here, from volbake.wCode, and only for side+height
    const heights = c.wCode === 'side+height';
    if (c.define === 'VOLBAKE_HEIGHTS' || (heights && c.define))
        throw new Error(`${c.tex}: the case names VOLBAKE_HEIGHTS or another define with volbake.wCode ${c.wCode}`);
    if (c.wCode === undefined)
        throw new Error(`${c.tex}: no volbake.wCode (baked before the key): bake it again`);
    if (heights)
        c.define = 'VOLBAKE_HEIGHTS';
    if (c.worldToTexture.length !== 16 || c.worldToTexture.some((x) => !Number.isFinite(x)))
        throw new Error(`${c.tex}: no world->texture matrix`);
    c.url = `/data/${c.tex}`;
    c.gltf = `/data/${c.gltf}`;
}

if (spec.normalMap) // a PNG in CASES.json's folder, for an asset without a normal map
    spec.normalMap = `/data/${spec.normalMap}`;

const mounts = [['/three/', join(here, 'node_modules/three/')], ['/data/', dataDir + '/'],
    ['/shaders/', join(root, 'shaders/')], ['/tools/', here + '/']];
const types = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.html': 'text/html',
    '.json': 'application/json', '.gltf': 'model/gltf+json', '.png': 'image/png', '.exr': 'image/x-exr' };
const page = `<!doctype html><html><head><script type="importmap">
{"imports": {"three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/"}}
</script><script type="module" src="/tools/${spec.page || 'threejs_page.mjs'}"></script></head><body></body></html>`;
const server = createServer((req, res) => {
    const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    if (url === '/' || url === '/index.html') {
        res.writeHead(200, { 'content-type': 'text/html' });
        return res.end(page);
    }
    for (const [prefix, dir] of mounts) {
        if (!url.startsWith(prefix))
            continue;
        const file = normalize(join(dir, url.slice(prefix.length)));
        if (!file.startsWith(dir) || !existsSync(file))
            break;
        res.writeHead(200, { 'content-type': types[extname(file)] || 'application/octet-stream' });
        return res.end(readFileSync(file));
    }
    res.writeHead(404);
    res.end();
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok)); // a free port
const port = server.address().port;

const executablePath = ['/usr/lib/chromium/chromium', '/usr/bin/chromium'].find((p) => existsSync(p));
if (!executablePath) {
    process.stderr.write('threejs_render: no chromium (apt-get install chromium; scripts/install-deps.sh)\n');
    process.exit(3);
}
const browser = await puppeteer.launch({
    executablePath, headless: true,
    userDataDir: join(dataDir, 'chromium-profile'), // in the test's scratch folder, removed with it
    args: ['--headless=new', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
        '--disable-gpu-sandbox', '--no-first-run', '--disable-extensions'],
});
let failed = false;
try {
    const [tab] = await browser.pages(); // the first tab: a new one costs seconds
    const errors = [];
    tab.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') errors.push(m.text()); });
    tab.on('pageerror', (e) => errors.push(String(e)));
    await tab.goto(`http://127.0.0.1:${port}/`);
    await tab.waitForFunction('window.pageReady === true', { timeout: 20000 });
    spec.shader = '/shaders/volbake_tangent.glsl';
    const out = await tab.evaluate((s) => window.runCases(s), spec);
    out.console = errors;
    out.defines = Object.fromEntries(spec.cases.map((c) => [c.name, c.define || null])); // as the loader chose
    writeFileSync(outPath, JSON.stringify(out, null, 1));
} catch (e) {
    process.stderr.write(`threejs_render: ${e.message}\n`);
    failed = true;
} finally {
    // close, or end our own browser process when closing hangs on a loaded machine
    const proc = browser.process();
    await Promise.race([browser.close(), new Promise((ok) => setTimeout(ok, 3000))]);
    if (proc && proc.exitCode === null)
        proc.kill('SIGKILL');
    server.close();
}
process.exit(failed ? 1 : 0);
