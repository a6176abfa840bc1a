// The browser side of tests/tools/threejs_render.mjs (tests/cli/engines/threejs_flipbook.sh):
// the render and the comparison are threejs_harness.mjs's, the tangents come from volbake's flipbooks, loaded the way
// an engine imports them: the EXR through three's own EXRLoader (a half-float DataTexture),
// the 8-bit PNG through the browser's own image decoder (createImageBitmap without
// premultiplication or colour conversion, uploaded to a WebGL2 texture with
// UNPACK_PREMULTIPLY_ALPHA false and read back: a canvas 2D would premultiply, and alpha 0
// is w = -1 in rgba8u, not "transparent").  The 2D image is then re-sliced into a
// Data3DTexture exactly as the sidecar's tiles say (slice z at column z % cols, row z / cols,
// from the top-left, y down inside a tile), or, for the negative control, transposed.
// Test-only, never shipped.
import * as THREE from 'three';
import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';
import { installRunCases } from './threejs_harness.mjs';

// the PNG's RGBA8 bytes, top row first, as the browser decodes them (no premultiply, no
// colour-space conversion), read back from a WebGL2 texture in a context of its own (so
// three's state cache never sees it)
async function decodePng(url) {
    const blob = await (await fetch(url)).blob();
    const bmp = await createImageBitmap(blob, { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
    const gl = new OffscreenCanvas(1, 1).getContext('webgl2');
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, bmp);
    const fb = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
    const px = new Uint8Array(bmp.width * bmp.height * 4);
    gl.readPixels(0, 0, bmp.width, bmp.height, gl.RGBA, gl.UNSIGNED_BYTE, px); // row 0 = image top
    const err = gl.getError();
    if (err !== 0)
        throw new Error(`${url}: WebGL error ${err} decoding the PNG`);
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return { width: bmp.width, height: bmp.height, data: px, topFirst: true };
}

// slice z of the 3D texture from tile (col, row) of the 2D image: the sidecar's order, or
// the transposed control (column z / rows, row z % rows); yUp: the control that reads a
// tile's rows bottom-up
function reslice(img, side, transposed, yUp) {
    const { cols, rows, tile_width: tw, tile_height: th } = side.tiles;
    const nz = side.depth;
    if (img.width !== cols * tw || img.height !== rows * th || nz > cols * rows)
        throw new Error(`${side.image}: ${img.width}x${img.height} is not ${cols}x${rows} tiles of ${tw}x${th}`);
    const out = new img.data.constructor(tw * th * nz * 4);
    for (let z = 0; z < nz; z++) {
        const col = transposed ? Math.floor(z / rows) : z % cols;
        const row = transposed ? z % rows : Math.floor(z / cols);
        for (let y = 0; y < th; y++) {
            const r = row * th + (yUp ? th - 1 - y : y); // image row from the top
            const src = ((img.topFirst ? r : img.height - 1 - r) * img.width + col * tw) * 4;
            out.set(img.data.subarray(src, src + tw * 4), ((z * th + y) * tw) * 4);
        }
    }
    return out;
}

async function loadTangents(exr, c) {
    let img, type, decoded = null;
    if (c.kind === 'exr') {
        const t = await exr.loadAsync(c.url); // three's own EXRLoader: a DataTexture
        if (!t.isDataTexture || t.type !== THREE.HalfFloatType || t.format !== THREE.RGBAFormat)
            throw new Error(`${c.url}: EXRLoader gave no RGBA half-float DataTexture`);
        // EXRLoader stores the image bottom row first (flipY false, GL's origin)
        img = { width: t.image.width, height: t.image.height, data: t.image.data, topFirst: false };
        type = t.type;
        t.dispose();
    } else if (c.kind === 'png') {
        img = await decodePng(c.url);
        type = THREE.UnsignedByteType;
        // FNV-1a of the decoded bytes: the test checks them against an independent decoder
        // (flipbook_read.py), premultiplication included (alpha 0 is w = -1, RGB kept)
        let h = 0x811c9dc5;
        for (let i = 0; i < img.data.length; i++)
            h = Math.imul(h ^ img.data[i], 0x01000193) >>> 0;
        decoded = h;
    } else throw new Error(`${c.kind}: not handled by the page`);
    const { tile_width: nx, tile_height: ny } = c.side.tiles;
    const tex = new THREE.Data3DTexture(reslice(img, c.side, c.transposed, c.yUp), nx, ny, c.side.depth);
    tex.format = THREE.RGBAFormat;
    tex.type = type;
    tex.minFilter = tex.magFilter = THREE.NearestFilter; // texelFetch ignores it anyway
    tex.unpackAlignment = 1;
    tex.needsUpdate = true;
    tex.userData.decoded = decoded;
    return tex;
}


installRunCases(() => new EXRLoader(), loadTangents); // EXRLoader: HalfFloatType, its default
