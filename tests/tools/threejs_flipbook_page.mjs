// The browser side of tests/tools/threejs_flipbook_render.mjs (tests/cli/engines/threejs_flipbook.sh):
// like threejs_page.mjs (whose shaders, render and compare are copied here, compare with the
// mean over the pixels that have a tangent added, since that page exports nothing), but the tangents come from volbake's flipbooks, loaded the way
// an engine imports them: the EXR through three's own EXRLoader (a half-float DataTexture),
// the 8-bit PNG through the browser's own image decoder (createImageBitmap without
// premultiplication or colour conversion, uploaded to a WebGL2 texture with
// UNPACK_PREMULTIPLY_ALPHA false and read back: a canvas 2D would premultiply, and alpha 0
// is w = -1 in rgba8u, not "transparent").  The 2D image is then re-sliced into a
// Data3DTexture exactly as the sidecar's tiles say (slice z at column z % cols, row z / cols,
// from the top-left, y down inside a tile), or, for the negative control, transposed.
// Test-only, never shipped.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';

const SIZE = 256;

const VERT = `
in vec4 tangent;
out vec3 vWorldPos;
out vec3 vNormal;
out vec4 vTangent;
out vec2 vUv;
void main() {
    vec4 wp = modelMatrix * vec4(position, 1.0);
    vWorldPos = wp.xyz;
    vNormal = normalize(mat3(modelMatrix) * normal);
    vTangent = vec4(normalize(mat3(modelMatrix) * tangent.xyz), tangent.w);
    vUv = uv;
    gl_Position = projectionMatrix * viewMatrix * wp;
}`;

// the shading both variants share: TBN with bitangent = cross(n, t) * w, the normal map
const SHADE = `
uniform sampler2D uNormalMap;
in vec3 vWorldPos;
in vec3 vNormal;
in vec4 vTangent;
in vec2 vUv;
layout(location = 0) out vec4 outColor;
vec4 shade(vec3 n, vec4 tw) {
    vec3 b = cross(n, tw.xyz) * tw.w;
    vec3 N = normalize(mat3(tw.xyz, b, n) * (texture(uNormalMap, vUv).xyz * 2.0 - 1.0));
    return vec4(N * 0.5 + 0.5, 1.0);
}`;

const FRAG_MESH = `${SHADE}
void main() {
    vec3 n = normalize(vNormal);
    vec3 t = normalize(vTangent.xyz - n * dot(n, vTangent.xyz));
    outColor = shade(n, vec4(t, vTangent.w < 0.0 ? -1.0 : 1.0));
}`;

function fragVolbake(fetchSource, define) {
    return `precision highp sampler3D;
${define ? `#define ${define}` : ''}
${SHADE}
${fetchSource}
uniform sampler3D uTangents;
uniform mat4 uWorldToTexture;
uniform float uFlipW;
void main() {
    vec3 n = normalize(vNormal);
    vec4 tw = volbake_tangent(uTangents, uWorldToTexture, vWorldPos, n);
    if (tw.w == 0.0) { outColor = vec4(1.0, 0.0, 1.0, 0.5); return; } // no tangent: flagged
    tw.w *= uFlipW;
    outColor = shade(n, tw);
}`;
}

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

function render(renderer, scene, camera, target) {
    renderer.setRenderTarget(target);
    renderer.setClearColor(0x000000, 0);
    renderer.clear();
    renderer.render(scene, camera);
    const px = new Uint8Array(SIZE * SIZE * 4);
    renderer.readRenderTargetPixels(target, 0, 0, SIZE, SIZE, px);
    renderer.setRenderTarget(null);
    return px;
}

// mean and max |difference| (in 1/255 units, per channel) over the pixels the reference
// covers; a pixel the variant leaves uncovered or flags (no tangent) counts as 255
function compare(ref, got) {
    let sum = 0, max = 0, n = 0, flagged = 0;
    for (let i = 0; i < ref.length; i += 4) {
        if (ref[i + 3] !== 255)
            continue;
        n++;
        if (got[i + 3] !== 255) {
            flagged++;
            sum += 255;
            max = 255;
            continue;
        }
        let d = 0;
        for (let j = 0; j < 3; j++)
            d = Math.max(d, Math.abs(ref[i + j] - got[i + j]));
        sum += d;
        max = Math.max(max, d);
    }
    return { pixels: n, mean: n ? sum / n : 255, max, flagged,
        meanCovered: n > flagged ? (sum - 255 * flagged) / (n - flagged) : 255 };
}

window.runCases = async function (spec) {
    const renderer = new THREE.WebGLRenderer({ antialias: false });
    renderer.setSize(SIZE, SIZE);
    const gl = renderer.getContext();
    const info = { renderer: gl.getParameter(gl.RENDERER), version: gl.getParameter(gl.VERSION) };
    const exr = new EXRLoader(); // type HalfFloatType, its default
    const fetchSource = await (await fetch(spec.shader)).text();
    const target = new THREE.WebGLRenderTarget(SIZE, SIZE, { type: THREE.UnsignedByteType });
    const gltfLoader = new GLTFLoader();
    const results = [];
    const assets = {};
    for (const c of spec.cases) {
        if (!assets[c.gltf]) {
            const gltf = await gltfLoader.loadAsync(c.gltf);
            let mesh = null;
            gltf.scene.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
            if (!mesh || !mesh.geometry.attributes.tangent || !mesh.material.normalMap)
                throw new Error(`${c.gltf}: no mesh with TANGENT and a normal map`);
            const geometry = mesh.geometry;
            geometry.computeBoundingSphere();
            const s = geometry.boundingSphere;
            const camera = new THREE.PerspectiveCamera(35, 1, s.radius * 0.1, s.radius * 10);
            const dir = new THREE.Vector3(...spec.view).normalize();
            camera.position.copy(s.center).addScaledVector(dir, s.radius * 3.2);
            camera.lookAt(s.center);
            camera.updateMatrixWorld();
            const normalMap = mesh.material.normalMap; // glTF: flipY false, linear
            const material = new THREE.ShaderMaterial({
                glslVersion: THREE.GLSL3, vertexShader: VERT, fragmentShader: FRAG_MESH,
                uniforms: { uNormalMap: { value: normalMap } } });
            const scene = new THREE.Scene();
            const object = new THREE.Mesh(geometry, material); // at the origin: world = glTF coordinates
            scene.add(object);
            assets[c.gltf] = { geometry, camera, normalMap, scene, object, ref: render(renderer, scene, camera, target) };
        }
        const a = assets[c.gltf];
        const tex = await loadTangents(exr, c);
        const material = new THREE.ShaderMaterial({
            glslVersion: THREE.GLSL3, vertexShader: VERT, fragmentShader: fragVolbake(fetchSource, c.define),
            uniforms: {
                uNormalMap: { value: a.normalMap },
                uTangents: { value: tex },
                uWorldToTexture: { value: new THREE.Matrix4().fromArray(c.worldToTexture) }, // column-major
                uFlipW: { value: c.flipW ? -1.0 : 1.0 },
            } });
        a.object.material = material;
        const got = render(renderer, a.scene, a.camera, target);
        const r = compare(a.ref, got);
        r.name = c.name;
        r.textureType = tex.type;
        r.decoded = tex.userData.decoded;
        r.glError = gl.getError(); // 0: the upload and the draw were accepted
        results.push(r);
        material.dispose();
        tex.dispose();
    }
    return { info, results };
};
window.pageReady = true;
