// Shared by the browser pages of tests/tools/threejs_render.mjs (threejs_page.mjs: KTX2 and
// .raw; threejs_flipbook_page.mjs: flipbooks): three.js renders a normal-mapped glTF twice,
// once with the mesh's own TANGENT attribute and once with the tangent fetched per fragment
// from a volbake texture by the shipped shaders/volbake_tangent.glsl, and compares the
// pixels.  Both outputs are the perturbed world normal as a colour (n * 0.5 + 0.5), so a
// pixel differs only where the tangent frames differ.  Test-only, never shipped.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

export const SIZE = 256;

export const VERT = `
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
export const SHADE = `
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

export const FRAG_MESH = `${SHADE}
void main() {
    vec3 n = normalize(vNormal);
    vec3 t = normalize(vTangent.xyz - n * dot(n, vTangent.xyz));
    outColor = shade(n, vec4(t, vTangent.w < 0.0 ? -1.0 : 1.0));
}`;

export function fragVolbake(fetchSource, define) {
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

// the plain fetch (a case's "fetch": "plain", a negative control): one trilinear texture()
// call, blending the tangents of every chart a texel away (issue 14's border lines)
export const PLAIN_FETCH = `
vec4 volbake_tangent(sampler3D tangents, mat4 worldToTexture, vec3 worldPos, vec3 n)
{
    vec4 s = volbake_decode(texture(tangents, (worldToTexture * vec4(worldPos, 1.0)).xyz));
    vec3 t = s.xyz - n * dot(n, s.xyz);
    return length(t) > 1e-6 ? vec4(normalize(t), s.w < 0.0 ? -1.0 : 1.0) : vec4(0.0);
}`;

// the uv as a colour (RG; B = 1 marks the object), for the chart-border mask
const FRAG_UV = `
in vec2 vUv;
layout(location = 0) out vec4 outColor;
void main() { outColor = vec4(fract(vUv), 1.0, 1.0); }`;

export function render(renderer, scene, camera, target) {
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
export function compare(ref, got) {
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

// mean, p99, max and the count over 32 of the per-pixel differences (as compare's) over the
// covered pixels where mask is 1 ("border") and where it is 0 ("elsewhere")
export function compareSplit(ref, got, mask) {
    const sets = [[], []];
    for (let i = 0, p = 0; i < ref.length; i += 4, p++) {
        if (ref[i + 3] !== 255)
            continue;
        let d = 255;
        if (got[i + 3] === 255) {
            d = 0;
            for (let j = 0; j < 3; j++)
                d = Math.max(d, Math.abs(ref[i + j] - got[i + j]));
        }
        sets[mask[p]].push(d);
    }
    const stats = (v) => {
        v.sort((a, b) => a - b);
        return { pixels: v.length, mean: v.reduce((a, b) => a + b, 0) / Math.max(v.length, 1),
            p99: v.length ? v[Math.min(v.length - 1, Math.floor(0.99 * v.length))] : 255,
            max: v.length ? v[v.length - 1] : 255, over32: v.filter((d) => d > 32).length };
    };
    const all = stats(sets[0].concat(sets[1]));
    return { p99: all.p99, elsewhere: stats(sets[0]), border: stats(sets[1]) };
}

// 1 where the rendered uv jumps by more than jump (a chart border, or an occlusion edge)
// between covered 4-neighbours, dilated by radius pixels; 0 elsewhere
function borderMask(uv, jump, radius) {
    const m = new Uint8Array(SIZE * SIZE), out = new Uint8Array(SIZE * SIZE);
    const at = (x, y) => (y * SIZE + x) * 4;
    for (let y = 0; y < SIZE; y++)
        for (let x = 0; x < SIZE; x++) {
            const i = at(x, y);
            if (uv[i + 2] !== 255)
                continue;
            for (const [dx, dy] of [[1, 0], [0, 1]]) {
                if (x + dx >= SIZE || y + dy >= SIZE)
                    continue;
                const j = at(x + dx, y + dy);
                if (uv[j + 2] === 255 && Math.max(Math.abs(uv[i] - uv[j]), Math.abs(uv[i + 1] - uv[j + 1])) > jump)
                    m[y * SIZE + x] = m[(y + dy) * SIZE + x + dx] = 1;
            }
        }
    for (let y = 0; y < SIZE; y++)
        for (let x = 0; x < SIZE; x++) {
            if (!m[y * SIZE + x])
                continue;
            for (let v = Math.max(0, y - radius); v <= Math.min(SIZE - 1, y + radius); v++)
                for (let u = Math.max(0, x - radius); u <= Math.min(SIZE - 1, x + radius); u++)
                    out[v * SIZE + u] = 1;
        }
    return out;
}


// Defines window.runCases(spec) for threejs_render.mjs: each case's tangent texture comes
// from loadTangents(loader, c, renderer), loader = makeLoader(renderer) made once.
export function installRunCases(makeLoader, loadTangents) {
    window.runCases = async function (spec) {
        const renderer = new THREE.WebGLRenderer({ antialias: false });
        renderer.setSize(SIZE, SIZE);
        const gl = renderer.getContext();
        const info = { renderer: gl.getParameter(gl.RENDERER), version: gl.getParameter(gl.VERSION) };
        const loader = makeLoader(renderer);
        const fetchSource = await (await fetch(spec.shader)).text();
        const target = new THREE.WebGLRenderTarget(SIZE, SIZE, { type: THREE.UnsignedByteType });
        const gltfLoader = new GLTFLoader();
        const results = [];
        const assets = {};
        const textures = {}; // cases on one texture load it once (a 256 bake is 80 MB)
        for (const c of spec.cases) {
            if (!assets[c.gltf]) {
                const gltf = await gltfLoader.loadAsync(c.gltf);
                let mesh = null;
                gltf.scene.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
                // spec.normalMap: a PNG for an asset without a normal map of its own
                if (mesh && !mesh.material.normalMap && spec.normalMap) {
                    const map = await new THREE.TextureLoader().loadAsync(spec.normalMap);
                    map.flipY = false; // as glTF's
                    map.wrapS = map.wrapT = THREE.RepeatWrapping;
                    mesh.material.normalMap = map;
                }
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
                if (spec.border) { // the chart-border mask: the uv's jumps in a render of the uv
                    object.material = new THREE.ShaderMaterial({ glslVersion: THREE.GLSL3, vertexShader: VERT,
                        fragmentShader: FRAG_UV });
                    assets[c.gltf].border = borderMask(render(renderer, scene, camera, target),
                        spec.border.jump, spec.border.radius);
                }
            }
            const a = assets[c.gltf];
            // cases that differ only in what the shader does share the upload
            const key = JSON.stringify({ ...c, name: undefined, flipW: undefined, fetch: undefined, define: undefined });
            const tex = textures[key] || (textures[key] = await loadTangents(loader, c, renderer));
            let source = fetchSource;
            if (c.fetch === 'plain') // the shipped decode, the plain fetch in place of the coherent one
                source = fetchSource.replace(/\nvec4 volbake_tangent\(sampler3D[^]*$/, '\n') + PLAIN_FETCH;
            const filter = c.fetch === 'plain' ? THREE.LinearFilter : THREE.NearestFilter;
            if (tex.minFilter !== filter) {
                tex.minFilter = tex.magFilter = filter;
                tex.needsUpdate = true;
            }
            const material = new THREE.ShaderMaterial({
                glslVersion: THREE.GLSL3, vertexShader: VERT, fragmentShader: fragVolbake(source, c.define),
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
            if (a.border)
                Object.assign(r, compareSplit(a.ref, got, a.border));
            r.textureType = tex.type;
            r.glError = gl.getError(); // 0: the upload and the draw were accepted
            if (tex.userData.decoded !== undefined)
                r.decoded = tex.userData.decoded; // a hash of the decoded image (the flipbook page)
            results.push(r);
            material.dispose();
        }
        for (const tex of Object.values(textures))
            tex.dispose();
        return { info, results };
    };
    window.pageReady = true;
}
