// The browser side of tests/tools/threejs_render.mjs for tests/cli/engines/threejs.sh (runs
// in headless Chromium, WebGL2 on SwiftShader): the tangents come from a KTX2 through
// three's own KTX2Loader or from a .raw; the render and the comparison are
// threejs_harness.mjs's.  Test-only, never shipped.
import * as THREE from 'three';
import { KTX2Loader } from 'three/addons/loaders/KTX2Loader.js';
import { installRunCases } from './threejs_harness.mjs';

async function loadTangents(ktx2, c, renderer) {
    if (c.kind === 'ktx2') {
        const tex = await ktx2.loadAsync(c.url); // three's own KTX2Loader: a Data3DTexture
        if (!tex.isData3DTexture)
            throw new Error(`${c.url}: KTX2Loader gave no Data3DTexture`);
        tex.minFilter = tex.magFilter = THREE.NearestFilter; // texelFetch ignores it anyway
        tex.needsUpdate = true;
        return tex;
    }
    // .raw: texels x-fastest, the packing's bytes as they are (rgba8: SNORM bytes; rgb10a2:
    // little-endian 32-bit A2B10G10R10 words, R in the low bits, which is WebGL2's
    // RGB10_A2 / UNSIGNED_INT_2_10_10_10_REV; three's KTX2Loader refuses vkFormat 64, and
    // three has no constant for the type: a type it does not know is looked up on the GL
    // context by name, WebGLUtils.convert)
    const buf = await (await fetch(c.url)).arrayBuffer();
    const [nx, ny, nz] = c.dims;
    let data, type, internalFormat;
    if (c.format === 'rgba8') { data = new Int8Array(buf); type = THREE.ByteType; internalFormat = 'RGBA8_SNORM'; }
    else if (c.format === 'rgb10a2') {
        data = new Uint32Array(buf);
        type = 'UNSIGNED_INT_2_10_10_10_REV';
        internalFormat = 'RGB10_A2';
    } else throw new Error(`raw ${c.format}: not handled by the page`);
    if (data.length !== nx * ny * nz * 4 / (c.format === 'rgb10a2' ? 4 : 1))
        throw new Error(`${c.url}: ${buf.byteLength} bytes for ${nx}x${ny}x${nz} texels`);
    const tex = new THREE.Data3DTexture(data, nx, ny, nz);
    tex.format = THREE.RGBAFormat;
    tex.type = type;
    tex.internalFormat = internalFormat;
    tex.minFilter = tex.magFilter = THREE.NearestFilter;
    tex.unpackAlignment = 1;
    tex.needsUpdate = true;
    return tex;
}


installRunCases((renderer) => new KTX2Loader().detectSupport(renderer), loadTangents);
