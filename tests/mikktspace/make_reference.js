// Writes reference.json: a test mesh (unindexed triangles) and the tangents
// that the reference MikkTSpace gives for it, for tests/test_tangents.cpp.
// The reference is the npm package mikktspace 1.1.1 (Don McCurdy's
// WebAssembly build of the Rust port of Mikkelsen's mikktspace.c, the code
// Blender bakes with). Only to remake the file:
//   cd tests/mikktspace && npm install --no-save mikktspace@1.1.1 && node make_reference.js
// The mesh: a UV sphere whose u is mirrored on its second half (texture
// orientation flips along two meridians, welded there), with uneven v
// spacing, separate uvs per pole triangle, and a flap of two triangles, one
// of them with a collapsed (degenerate) mapping.
'use strict';
const fs = require('fs');
const { generateTangents } = require('mikktspace');

const f = Math.fround;
const P = [], N = [], T = [];
function corner(p, n, t) {
  P.push(...p.map(f));
  N.push(...n.map(f));
  T.push(...t.map(f));
}

const SEG = 8, RING = 6;
function vertex(i, j) {
  const th = Math.PI * i / RING, ph = 2 * Math.PI * (j % SEG) / SEG;
  const p = [Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)];
  if (i === 0 || i === RING) p[0] = p[2] = 0;
  const jj = j % SEG, u = jj <= SEG / 2 ? jj / (SEG / 2) : (SEG - jj) / (SEG / 2);
  return { p, n: p, t: [u, Math.pow(i / RING, 1.3)] };
}
function tri(a, b, c) {
  for (const v of [a, b, c]) corner(v.p, v.n, v.t);
}
for (let i = 0; i < RING; ++i)
  for (let j = 0; j < SEG; ++j) {
    const a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
    if (i === 0) {
      a.t = [(a.t[0] + d.t[0]) / 2, 0];  // the pole: its own uv per triangle
      tri(a, c, b);
    } else if (i === RING - 1) {
      b.t = [(b.t[0] + c.t[0]) / 2, 1];
      tri(a, d, b);
    } else {
      tri(a, c, b);
      tri(a, d, c);
    }
  }
// The flap in the plane x = 2 (normal +x), and a triangle on its edge whose
// uvs lie on a line.
const flap = (p, t) => ({ p, n: [1, 0, 0], t });
const q0 = flap([2, 0, 0], [0, 0]), q1 = flap([2, 1, 0], [1, 0]), q2 = flap([2, 0, 1], [0, 1]);
const q3 = flap([2, 1, 1], [0.5, 0.5]);
tri(q0, q1, q2);
tri(q2, q1, q3);

const tangents = generateTangents(new Float32Array(P), new Float32Array(N), new Float32Array(T));
const out = [];
for (let i = 0; i < tangents.length; i += 4)  // glTF's sign (v runs down the image)
  out.push(tangents[i], tangents[i + 1], tangents[i + 2], -tangents[i + 3]);
const g = (a) => a.map((x) => Number(x.toPrecision(9)));  // float32 round-trips in 9 digits
fs.writeFileSync(__dirname + '/reference.json',
                 JSON.stringify({ positions: g(P), normals: g(N), uvs: g(T), tangents: g(out) }) + '\n');
console.log('reference.json:', P.length / 9, 'triangles');
