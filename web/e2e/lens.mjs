// A query photo as a camera with a barrel lens would have taken it, for the
// browser test: the generated site's photos are pinholes, and the page must
// show what the pipeline makes of a lens. Mirrors `engine::variant::distort`
// (each output pixel's ray through the lensed camera, sampled bilinearly where
// the pinhole saw it), with its own small PNG reader and writer (8-bit grey,
// RGB or RGBA, not interlaced: what `gail synth` writes) on node's zlib.
import { crc32, deflateSync, inflateSync } from 'node:zlib';
import { normalise, project } from '../src/camera.js';

const SIGNATURE = Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]);
const CHANNELS = { 0: 1, 2: 3, 6: 4 };

/** → {width, height, channels, data} (data: rows of width·channels bytes). */
export function decodePng(bytes) {
  if (!bytes.subarray(0, 8).equals(SIGNATURE)) throw new Error('not a PNG');
  let at = 8;
  let header = null;
  const idat = [];
  while (at < bytes.length) {
    const length = bytes.readUInt32BE(at);
    const type = bytes.toString('latin1', at + 4, at + 8);
    const body = bytes.subarray(at + 8, at + 8 + length);
    if (type === 'IHDR') {
      header = { width: body.readUInt32BE(0), height: body.readUInt32BE(4), depth: body[8], colour: body[9], interlace: body[12] };
    } else if (type === 'IDAT') idat.push(body);
    else if (type === 'IEND') break;
    at += 12 + length;
  }
  const channels = header && CHANNELS[header.colour];
  if (!header || header.depth !== 8 || !channels || header.interlace !== 0) {
    throw new Error(`unsupported PNG ${JSON.stringify(header)}`);
  }
  const { width, height } = header;
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const data = Buffer.alloc(stride * height);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; x++) {
      const a = x >= channels ? data[y * stride + x - channels] : 0;
      const b = y > 0 ? data[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? data[(y - 1) * stride + x - channels] : 0;
      let predictor = 0;
      if (filter === 1) predictor = a;
      else if (filter === 2) predictor = b;
      else if (filter === 3) predictor = (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c;
        const [pa, pb, pc] = [Math.abs(p - a), Math.abs(p - b), Math.abs(p - c)];
        predictor = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      } else if (filter !== 0) throw new Error(`PNG filter ${filter}`);
      data[y * stride + x] = (line[x] + predictor) & 255;
    }
  }
  return { width, height, channels, data };
}

function chunk(type, body) {
  const head = Buffer.alloc(8);
  head.writeUInt32BE(body.length, 0);
  head.write(type, 4, 'latin1');
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(Buffer.concat([head.subarray(4), body])) >>> 0, 0);
  return Buffer.concat([head, body, crc]);
}

/** PNG bytes of {width, height, channels, data}, rows unfiltered. */
export function encodePng({ width, height, channels, data }) {
  const colour = { 1: 0, 3: 2, 4: 6 }[channels];
  const header = Buffer.alloc(13);
  header.writeUInt32BE(width, 0);
  header.writeUInt32BE(height, 4);
  header[8] = 8;
  header[9] = colour;
  const stride = width * channels;
  const raw = Buffer.alloc((stride + 1) * height);
  for (let y = 0; y < height; y++) data.copy(raw, y * (stride + 1) + 1, y * stride, (y + 1) * stride);
  return Buffer.concat([SIGNATURE, chunk('IHDR', header), chunk('IDAT', deflateSync(raw)), chunk('IEND', Buffer.alloc(0))]);
}

/**
 * The photo of pinhole camera `k` ({width, height, fx, fy, cx, cy} of the
 * image's size) as seen through the same camera with radial `k1` added: each
 * output pixel centre's undistorted ray, projected by the pinhole, sampled
 * bilinearly (black where it leaves the photo). → {image, intrinsics}.
 */
export function distortPhoto(image, k, k1) {
  const pinhole = { ...k, k1: 0, k2: 0 };
  const lensed = { ...k, k1, k2: 0 };
  const { width, height, channels, data } = image;
  const out = Buffer.alloc(data.length);
  const at = (x, y, c) => data[(Math.min(Math.max(y, 0), height - 1) * width + Math.min(Math.max(x, 0), width - 1)) * channels + c];
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < width; x++) {
      const n = normalise(lensed, [x + 0.5, y + 0.5]);
      const s = n && project(pinhole, [n[0], n[1], 1]);
      if (!s || !(s[0] >= 0 && s[1] >= 0 && s[0] < width && s[1] < height)) continue;
      const [qx, qy] = [s[0] - 0.5, s[1] - 0.5];
      const [x0, y0] = [Math.floor(qx), Math.floor(qy)];
      const [fx, fy] = [qx - x0, qy - y0];
      for (let c = 0; c < channels; c++) {
        const top = at(x0, y0, c) * (1 - fx) + at(x0 + 1, y0, c) * fx;
        const bottom = at(x0, y0 + 1, c) * (1 - fx) + at(x0 + 1, y0 + 1, c) * fx;
        out[(y * width + x) * channels + c] = Math.min(255, Math.max(0, Math.round(top * (1 - fy) + bottom * fy)));
      }
    }
  }
  return { image: { width, height, channels, data: out }, intrinsics: lensed };
}
