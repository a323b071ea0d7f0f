// A minimal OpenEXR reader for the test's comparison: single-part scanline files with NONE,
// ZIPS or ZIP compression and HALF/FLOAT/UINT channels — what tinyexr writes for brickcast
// (ZIP, FLOAT RGBA). Anything else is refused with its name, never misread.
import fs from "node:fs";
import zlib from "node:zlib";

const COMPRESSION = { 0: ["NONE", 1], 2: ["ZIPS", 1], 3: ["ZIP", 16] };

function halfToFloat(h) {
  const s = h & 0x8000 ? -1 : 1, e = (h >> 10) & 0x1f, m = h & 0x3ff;
  if (e === 0) return s * 2 ** -14 * (m / 1024);
  if (e === 31) return m ? NaN : s * Infinity;
  return s * 2 ** (e - 15) * (1 + m / 1024);
}

// ZIP(S) blocks: zlib, then the byte predictor, then the two interleaved halves.
function unzipBlock(data, expected) {
  const t = zlib.inflateSync(data);
  if (t.length !== expected) throw new Error(`ZIP block inflates to ${t.length} bytes, expected ${expected}`);
  for (let i = 1; i < t.length; i++) t[i] = (t[i - 1] + t[i] - 128) & 0xff;
  const out = Buffer.alloc(t.length), half = (t.length + 1) >> 1;
  for (let i = 0, a = 0, b = half; i < t.length; i += 2) {
    out[i] = t[a++];
    if (i + 1 < t.length) out[i + 1] = t[b++];
  }
  return out;
}

// Returns {width, height, channels: {name: Float64Array}}.
export function readExr(file) {
  const b = fs.readFileSync(file);
  if (b.readUInt32LE(0) !== 20000630) throw new Error(`${file}: not an OpenEXR file`);
  const flags = b.readUInt32LE(4);
  if (flags & 0x1a00) throw new Error(`${file}: tiled, deep or multi-part EXR (flags ${flags.toString(16)}) is not read here`);
  let p = 8;
  const cstr = () => { const e = b.indexOf(0, p); const s = b.toString("latin1", p, e); p = e + 1; return s; };
  const header = {};
  for (;;) {
    const name = cstr();
    if (name === "") break;
    const type = cstr(), size = b.readInt32LE(p);
    p += 4;
    header[name] = { type, data: b.subarray(p, p + size) };
    p += size;
  }
  const chl = header.channels.data, channels = [];
  for (let q = 0; chl[q] !== 0;) {
    const e = chl.indexOf(0, q);
    const name = chl.toString("latin1", q, e);
    q = e + 1;
    channels.push({ name, type: chl.readInt32LE(q) });
    if (chl.readInt32LE(q + 8) !== 1 || chl.readInt32LE(q + 12) !== 1) throw new Error(`${file}: subsampled channel ${name}`);
    q += 16;
  }
  const comp = header.compression.data[0];
  if (!COMPRESSION[comp]) throw new Error(`${file}: compression ${comp} is not read here`);
  const [, linesPerBlock] = COMPRESSION[comp];
  const dw = header.dataWindow.data;
  const x0 = dw.readInt32LE(0), y0 = dw.readInt32LE(4), x1 = dw.readInt32LE(8), y1 = dw.readInt32LE(12);
  const width = x1 - x0 + 1, height = y1 - y0 + 1;
  const bytesOf = (t) => (t === 1 ? 2 : 4);
  const rowBytes = channels.reduce((a, c) => a + bytesOf(c.type) * width, 0);
  const out = Object.fromEntries(channels.map((c) => [c.name, new Float64Array(width * height)]));
  const blocks = Math.ceil(height / linesPerBlock);
  for (let k = 0; k < blocks; k++) {
    const off = Number(b.readBigUInt64LE(p + 8 * k));
    const y = b.readInt32LE(off) - y0, size = b.readInt32LE(off + 4);
    const lines = Math.min(linesPerBlock, height - y);
    const raw = b.subarray(off + 8, off + 8 + size);
    const data = comp === 0 || size === rowBytes * lines ? raw : unzipBlock(raw, rowBytes * lines);
    let d = 0;
    for (let l = 0; l < lines; l++) {
      for (const c of channels) {
        const dst = out[c.name], base = (y + l) * width;
        for (let x = 0; x < width; x++) {
          dst[base + x] = c.type === 2 ? data.readFloatLE(d) : c.type === 1 ? halfToFloat(data.readUInt16LE(d)) : data.readUInt32LE(d);
          d += bytesOf(c.type);
        }
      }
    }
  }
  return { width, height, channels: out };
}

// Max |a - b| over every channel of two EXRs of one size and channel set (NaN anywhere: Infinity).
export function compareExr(fileA, fileB) {
  const a = readExr(fileA), b = readExr(fileB);
  if (a.width !== b.width || a.height !== b.height) throw new Error(`sizes differ: ${a.width}x${a.height} vs ${b.width}x${b.height}`);
  const names = Object.keys(a.channels).sort();
  if (names.join() !== Object.keys(b.channels).sort().join()) throw new Error(`channels differ: ${names} vs ${Object.keys(b.channels)}`);
  let maxAbs = 0, at = null, nonzero = 0;
  for (const n of names) {
    const x = a.channels[n], y = b.channels[n];
    for (let i = 0; i < x.length; i++) {
      const d = Number.isNaN(x[i]) || Number.isNaN(y[i]) ? Infinity : Math.abs(x[i] - y[i]);
      if (d > 0) nonzero++;
      if (d > maxAbs) { maxAbs = d; at = { channel: n, x: i % a.width, y: Math.floor(i / a.width), a: x[i], b: y[i] }; }
    }
  }
  return { width: a.width, height: a.height, channels: names, maxAbs, at, nonzero };
}
