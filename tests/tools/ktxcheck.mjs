// This file is part of volbake; see vb.h for version/license details
// An independent check of a volbake .ktx2 (SPEC §5) with the npm package ktx-parse,
// plus a byte-level walk of the sections ktx-parse does not expose.
//
//   node tests/tools/ktxcheck.mjs FILE.ktx2 [--format rgba8] [--raw OUT.raw]
//
// Prints a JSON summary on stdout; exits 1 with a message on any mismatch, 2 on a
// usage error.  zstd levels (supercompressionScheme 2) are inflated with
// /usr/bin/zstd -d (Node 20 has no zstd).  With --raw, the level bytes must equal
// OUT.raw and the header/keys must agree with OUT.json.
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { read } from 'ktx-parse';

const SIGNED = 0x40, FLOAT = 0x80; // KDF §5 sample qualifiers (upper bits of channelType)
const F_ONE = 0x3f800000, F_MINUS_ONE = 0xbf800000;
// SPEC §5 table: the basic DFD libktx writes for each packing
const FORMATS = {
  rgba8: { vk: 38, bytes: 4, typeSize: 1, offsets: [0, 8, 16, 24], bits: [8, 8, 8, 8], qual: SIGNED,
           lower: [-127, -127, -127, -127], upper: [127, 127, 127, 127] },
  rgb10a2: { vk: 64, bytes: 4, typeSize: 4, offsets: [0, 10, 20, 30], bits: [10, 10, 10, 2], qual: 0,
             lower: [0, 0, 0, 0], upper: [1023, 1023, 1023, 3] },
  rgba16f: { vk: 97, bytes: 8, typeSize: 2, offsets: [0, 16, 32, 48], bits: [16, 16, 16, 16],
             qual: SIGNED | FLOAT, lower: Array(4).fill(F_MINUS_ONE), upper: Array(4).fill(F_ONE) },
  rgba32f: { vk: 109, bytes: 16, typeSize: 4, offsets: [0, 32, 64, 96], bits: [32, 32, 32, 32],
             qual: SIGNED | FLOAT, lower: Array(4).fill(F_MINUS_ONE), upper: Array(4).fill(F_ONE) },
  rgba8u: { vk: 37, bytes: 4, typeSize: 1, offsets: [0, 8, 16, 24], bits: [8, 8, 8, 8], qual: 0,
            lower: [0, 0, 0, 0], upper: [255, 255, 255, 255] },
};
const CHANNELS = [0, 1, 2, 15]; // R, G, B, A

function usage(msg) {
  process.stderr.write(`ktxcheck: ${msg}\nusage: node ktxcheck.mjs FILE.ktx2 [--format NAME] [--raw OUT.raw]\n`);
  process.exit(2);
}

const args = process.argv.slice(2);
let file = null, wantFormat = null, rawPath = null;
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--format') wantFormat = args[++i];
  else if (args[i] === '--raw') rawPath = args[++i];
  else if (args[i].startsWith('--')) usage(`unknown option ${args[i]}`);
  else if (file === null) file = args[i];
  else usage('one file only');
}
if (!file) usage('no file');
if (wantFormat !== null && !(wantFormat in FORMATS)) usage(`unknown format ${wantFormat}`);

function fail(msg) {
  process.stderr.write(`ktxcheck: ${file}: ${msg}\n`);
  process.exit(1);
}
function expect(cond, msg) {
  if (!cond) fail(msg);
}

let bytes;
try {
  bytes = new Uint8Array(readFileSync(file));
} catch (e) {
  fail(`cannot read: ${e.message}`);
}
let ktx;
try {
  ktx = read(bytes);
} catch (e) {
  fail(`ktx-parse: ${e.message}`);
}

// ---- header (KTX §3)
const formatName = Object.keys(FORMATS).find((k) => FORMATS[k].vk === ktx.vkFormat);
expect(formatName !== undefined, `vkFormat ${ktx.vkFormat} is not a volbake packing`);
if (wantFormat !== null) expect(formatName === wantFormat, `vkFormat ${ktx.vkFormat} is ${formatName}, not ${wantFormat}`);
const fmt = FORMATS[formatName];
expect(ktx.typeSize === fmt.typeSize, `typeSize ${ktx.typeSize}, expected ${fmt.typeSize}`);
const dims = [ktx.pixelWidth, ktx.pixelHeight, ktx.pixelDepth];
expect(dims.every((n) => n > 0), `not a 3D texture: ${dims.join(' x ')}`);
expect(ktx.layerCount === 0, `layerCount ${ktx.layerCount}, expected 0`);
expect(ktx.faceCount === 1, `faceCount ${ktx.faceCount}, expected 1`);
expect(ktx.levelCount === 1 && ktx.levels.length === 1, `levelCount ${ktx.levelCount}, expected 1`);
const scheme = ktx.supercompressionScheme;
expect(scheme === 0 || scheme === 2, `supercompressionScheme ${scheme}, expected 0 or 2 (zstd)`);
expect(ktx.globalData === null, 'unexpected supercompression global data');

// ---- section placement, from the raw bytes (KTX §3: level index, DFD, KVD in order)
const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
const u32 = (o) => dv.getUint32(o, true);
const u64 = (o) => Number(dv.getBigUint64(o, true));
const dfdOffset = u32(48), dfdLength = u32(52), kvdOffset = u32(56), kvdLength = u32(60);
expect(u64(64) === 0 && u64(72) === 0, 'sgdByteOffset/sgdByteLength must be 0');
expect(dfdOffset === 80 + 24, `DFD at ${dfdOffset}, expected right after the level index (104)`);
expect(u32(dfdOffset) === dfdLength, `dfdTotalSize ${u32(dfdOffset)} != dfdByteLength ${dfdLength}`);
expect(dfdLength === 4 + 24 + 16 * 4, `dfdTotalSize ${dfdLength}, expected 92`);
expect(kvdOffset === dfdOffset + dfdLength, `KVD at ${kvdOffset}, expected right after the DFD (${dfdOffset + dfdLength})`);
const levelOffset = u64(80), levelLength = u64(88), levelRaw = u64(96);
const kvdEnd = kvdOffset + kvdLength;
const align = fmt.bytes % 4 === 0 ? fmt.bytes : 4; // lcm(texel size, 4)
if (scheme === 0) {
  expect(levelOffset % align === 0, `level 0 at ${levelOffset}, not aligned to ${align}`);
  expect(levelOffset >= kvdEnd && levelOffset - kvdEnd < align, `level 0 at ${levelOffset}: not right after the KVD padding`);
} else {
  expect(levelOffset === kvdEnd, `zstd level 0 at ${levelOffset}, expected ${kvdEnd} (required alignment 1)`);
}
expect(levelOffset + levelLength === bytes.length, 'level 0 does not end the file');
for (let i = kvdEnd; i < levelOffset; i++) expect(bytes[i] === 0, 'mipPadding is not zero');

// ---- DFD (SPEC §5 table, KDF §5)
expect(ktx.dataFormatDescriptor.length === 1, 'expected one DFD block');
const dfd = ktx.dataFormatDescriptor[0];
expect(dfd.vendorId === 0 && dfd.descriptorType === 0, 'DFD is not a Khronos basic block');
expect(dfd.versionNumber === 2, `DFD version ${dfd.versionNumber}, expected 2`);
expect(u32(dfdOffset + 8) >>> 16 === 24 + 16 * 4, 'descriptorBlockSize is not 24 + 16 * 4');
expect(dfd.colorModel === 1, `colorModel ${dfd.colorModel}, expected 1 (RGBSDA)`);
expect(dfd.colorPrimaries === 1 || dfd.colorPrimaries === 0, `colorPrimaries ${dfd.colorPrimaries}`);
expect(dfd.transferFunction === 1, `transferFunction ${dfd.transferFunction}, expected 1 (linear)`);
expect(dfd.flags === 0, `flags ${dfd.flags}, expected 0`);
expect(dfd.texelBlockDimension.every((v) => v === 0), 'texelBlockDimension must be 0 0 0 0');
expect(dfd.bytesPlane[0] === fmt.bytes, `bytesPlane0 ${dfd.bytesPlane[0]}, expected ${fmt.bytes}`);
expect(dfd.bytesPlane.slice(1).every((v) => v === 0), 'bytesPlane1..7 must be 0');
expect(dfd.samples.length === 4, `${dfd.samples.length} samples, expected 4`);
dfd.samples.forEach((s, i) => {
  const where = `sample ${i}`;
  expect(s.bitOffset === fmt.offsets[i], `${where}: bitOffset ${s.bitOffset}, expected ${fmt.offsets[i]}`);
  expect(s.bitLength === fmt.bits[i] - 1, `${where}: bitLength ${s.bitLength}, expected ${fmt.bits[i] - 1}`);
  const ct = CHANNELS[i] | fmt.qual;
  expect(s.channelType === ct, `${where}: channelType 0x${s.channelType.toString(16)}, expected 0x${ct.toString(16)}`);
  expect(s.samplePosition.every((v) => v === 0), `${where}: samplePosition must be 0`);
  // ktx-parse reads lower/upper as int32 when SIGNED: compare bit patterns for floats
  const bitsOf = (v) => (fmt.qual & FLOAT ? v >>> 0 : v);
  expect(bitsOf(s.sampleLower) === fmt.lower[i], `${where}: sampleLower ${s.sampleLower}, expected ${fmt.lower[i]}`);
  expect(bitsOf(s.sampleUpper) === fmt.upper[i], `${where}: sampleUpper ${s.sampleUpper}, expected ${fmt.upper[i]}`);
});

// ---- KVD (KTX §3.9): walk the raw entries for NULs, padding and order
const entries = [];
const dec = new TextDecoder('utf-8', { fatal: true });
for (let p = kvdOffset; p < kvdEnd;) {
  expect(p + 4 <= kvdEnd, 'truncated key/value entry');
  const len = u32(p);
  expect(len >= 2 && p + 4 + len <= kvdEnd, `bad keyAndValueByteLength ${len}`);
  const kv = bytes.subarray(p + 4, p + 4 + len);
  const nul = kv.indexOf(0);
  expect(nul > 0, 'key without a NUL terminator');
  const key = dec.decode(kv.subarray(0, nul));
  const value = kv.subarray(nul + 1);
  expect(value.length > 0 && value[value.length - 1] === 0, `${key}: value is not NUL-terminated`);
  expect(value.indexOf(0) === value.length - 1, `${key}: value holds a NUL before its end`);
  let text;
  try {
    text = dec.decode(value.subarray(0, value.length - 1));
  } catch {
    fail(`${key}: value is not UTF-8`);
  }
  entries.push({ key, keyBytes: kv.subarray(0, nul), text });
  const padded = (len + 3) & ~3;
  for (let i = len; i < padded; i++) expect(bytes[p + 4 + i] === 0, `${key}: valuePadding is not zero`);
  p += 4 + padded;
  expect(p <= kvdEnd, `${key}: padding runs past kvdByteLength`);
}
for (let i = 1; i < entries.length; i++) {
  const a = entries[i - 1].keyBytes, b = entries[i].keyBytes;
  expect(Buffer.compare(Buffer.from(a), Buffer.from(b)) < 0, `keys not sorted: ${entries[i - 1].key} before ${entries[i].key}`);
}
const keys = Object.fromEntries(entries.map((e) => [e.key, e.text]));
for (const k of Object.keys(keys)) expect(k in ktx.keyValue, `ktx-parse did not see key ${k}`);
expect(Object.keys(ktx.keyValue).length === entries.length, 'ktx-parse sees a different key set');
expect(keys.KTXorientation === 'rdi' && ktx.keyValue.KTXorientation === 'rdi', `KTXorientation "${keys.KTXorientation}", expected "rdi"`);
expect(typeof keys.KTXwriter === 'string' && keys.KTXwriter.length > 0, 'no KTXwriter');
expect(ktx.keyValue.KTXwriter === keys.KTXwriter, 'ktx-parse reads a different KTXwriter');
const numbers = (s) => s.trim().split(/\s+/).map(Number);
expect('volbake.indexMin' in keys, 'no volbake.indexMin');
const indexMin = numbers(keys['volbake.indexMin']);
expect(indexMin.length === 3 && indexMin.every(Number.isInteger), `volbake.indexMin "${keys['volbake.indexMin']}" is not 3 integers`);
expect('volbake.worldToTexture' in keys, 'no volbake.worldToTexture');
const w2t = numbers(keys['volbake.worldToTexture']);
expect(w2t.length === 16 && w2t.every(Number.isFinite), 'volbake.worldToTexture is not 16 numbers');
expect('volbake.options' in keys, 'no volbake.options');

// ---- level 0
let level = ktx.levels[0].levelData;
expect(level.byteLength === levelLength, 'ktx-parse level length differs from the level index');
const rawBytes = dims[0] * dims[1] * dims[2] * fmt.bytes;
expect(levelRaw === rawBytes && ktx.levels[0].uncompressedByteLength === rawBytes,
  `uncompressedByteLength ${levelRaw}, expected ${rawBytes}`);
if (scheme === 2) {
  try {
    level = new Uint8Array(execFileSync('/usr/bin/zstd', ['-d', '-c', '-q'], { input: level, maxBuffer: rawBytes + 1024 }));
  } catch (e) {
    fail(`zstd -d failed: ${e.message}`);
  }
}
expect(level.byteLength === rawBytes, `level 0 holds ${level.byteLength} bytes, expected ${rawBytes}`);

// ---- against OUT.raw + OUT.json
let raw = null;
if (rawPath !== null) {
  const jsonPath = rawPath.replace(/\.raw$/i, '') + '.json';
  let data, meta;
  try {
    data = new Uint8Array(readFileSync(rawPath));
    meta = JSON.parse(readFileSync(jsonPath, 'utf8'));
  } catch (e) {
    fail(`--raw: ${e.message}`);
  }
  expect(JSON.stringify(meta.dims) === JSON.stringify(dims), `${jsonPath}: dims ${JSON.stringify(meta.dims)} != ${JSON.stringify(dims)}`);
  expect(meta.format === formatName, `${jsonPath}: format ${meta.format} != ${formatName}`);
  expect(meta.vk_format === fmt.vk && meta.bytes === fmt.bytes, `${jsonPath}: vk_format/bytes differ`);
  expect(JSON.stringify(meta.index_min) === JSON.stringify(indexMin), `${jsonPath}: index_min differs from volbake.indexMin`);
  expect(Array.isArray(meta.world_to_texture) && meta.world_to_texture.length === 16 &&
    meta.world_to_texture.every((v, i) => v === w2t[i]), `${jsonPath}: world_to_texture differs from volbake.worldToTexture`);
  expect(data.byteLength === level.byteLength, `${rawPath}: ${data.byteLength} bytes, level 0 has ${level.byteLength}`);
  const at = data.findIndex((v, i) => v !== level[i]);
  expect(at < 0, `${rawPath}: differs from level 0 at byte ${at}`);
  raw = { path: rawPath, json: jsonPath, bytes: data.byteLength, equal: true };
}

process.stdout.write(JSON.stringify({
  file,
  ok: true,
  format: formatName,
  vkFormat: ktx.vkFormat,
  typeSize: ktx.typeSize,
  dims,
  supercompressionScheme: scheme,
  levelByteOffset: levelOffset,
  levelByteLength: levelLength,
  uncompressedByteLength: levelRaw,
  dfd: { colorModel: dfd.colorModel, colorPrimaries: dfd.colorPrimaries, transferFunction: dfd.transferFunction,
         bytesPlane0: dfd.bytesPlane[0],
         samples: dfd.samples.map((s) => ({ bitOffset: s.bitOffset, bitLength: s.bitLength + 1,
                                            channelType: s.channelType, lower: s.sampleLower, upper: s.sampleUpper })) },
  keys,
  raw,
}, null, 2) + '\n');
