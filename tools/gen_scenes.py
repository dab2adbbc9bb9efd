#!/usr/bin/python3
"""Deterministic generator of trc's test scenes (glTF 2.0 + settings).

    /usr/bin/python3 tools/gen_scenes.py [--out scenes] [names...]

Same bytes on every run: no timestamps, fixed float formatting, sorted keys.
Each scene is a folder <out>/<name>/ with <name>.gltf, <name>.bin,
<name>.trc.json. Units are metres, Y up (glTF).
"""
import argparse
import json
import math
import os
import struct
import zlib


class Builder:
    """Accumulates one glTF document with a single binary buffer."""

    def __init__(self, name):
        self.name = name
        self.bin = bytearray()
        self.doc = {
            "asset": {"version": "2.0", "generator": "trc tools/gen_scenes.py"},
            "scene": 0,
            "scenes": [{"nodes": []}],
            "nodes": [], "meshes": [], "materials": [], "accessors": [],
            "bufferViews": [], "cameras": [], "animations": [],
        }
        self.anim_channels = []
        self.anim_samplers = []

    def _view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            view["target"] = target
        self.bin += data
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values, kind, comps, minmax=False, target=None):
        flat = [float(x) for v in values for x in (v if comps > 1 else [v])]
        data = struct.pack("<%df" % len(flat), *flat)
        acc = {"bufferView": self._view(data, target), "componentType": 5126,
               "count": len(values), "type": kind}
        if minmax:
            acc["min"] = [min(v[i] for v in values) for i in range(comps)]
            acc["max"] = [max(v[i] for v in values) for i in range(comps)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def indices(self, idx):
        data = struct.pack("<%dI" % len(idx), *idx)
        self.doc["accessors"].append({"bufferView": self._view(data, 34963), "componentType": 5125,
                                      "count": len(idx), "type": "SCALAR"})
        return len(self.doc["accessors"]) - 1

    def material(self, name, kd=None, ks=None, exponent=None, emission=None, base=None, texture=None):
        m = {"name": name, "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0}}
        if base:
            m["pbrMetallicRoughness"]["baseColorFactor"] = list(base) + [1.0]
        if texture is not None:
            m["pbrMetallicRoughness"]["baseColorTexture"] = {"index": texture}
        trc = {}
        if kd is not None:
            trc["kd"] = list(kd)
        if ks is not None:
            trc["ks"] = list(ks)
        if exponent is not None:
            trc["exponent"] = exponent
        if trc:
            m["extras"] = {"trc": trc}
        if emission:
            peak = max(emission)
            m["emissiveFactor"] = [c / peak for c in emission]
            if peak != 1.0:
                m["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": peak}}
                used = self.doc.setdefault("extensionsUsed", [])
                if "KHR_materials_emissive_strength" not in used:
                    used.append("KHR_materials_emissive_strength")
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def mesh(self, name, quads, material):
        """quads: list of 4 corners each, counter-clockwise seen from the front."""
        pos, nrm, idx = [], [], []
        for q in quads:
            e1 = [q[1][i] - q[0][i] for i in range(3)]
            e2 = [q[2][i] - q[0][i] for i in range(3)]
            n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                 e1[0] * e2[1] - e1[1] * e2[0]]
            ln = math.sqrt(sum(c * c for c in n))
            n = [c / ln for c in n]
            base = len(pos)
            pos += q
            nrm += [n] * 4
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
        prim = {"attributes": {"POSITION": self.accessor(pos, "VEC3", 3, minmax=True, target=34962),
                               "NORMAL": self.accessor(nrm, "VEC3", 3, target=34962)},
                "indices": self.indices(idx), "material": material, "mode": 4}
        self.doc["meshes"].append({"name": name, "primitives": [prim]})
        return len(self.doc["meshes"]) - 1

    def mesh_tris(self, name, geo, material):
        """geo: (positions, normals, uvs or None, indices) of a triangle mesh."""
        pos, nrm, uv, idx = geo
        attrs = {"POSITION": self.accessor(pos, "VEC3", 3, minmax=True, target=34962),
                 "NORMAL": self.accessor(nrm, "VEC3", 3, target=34962)}
        if uv is not None:
            attrs["TEXCOORD_0"] = self.accessor(uv, "VEC2", 2, target=34962)
        prim = {"attributes": attrs, "indices": self.indices(idx), "material": material, "mode": 4}
        self.doc["meshes"].append({"name": name, "primitives": [prim]})
        return len(self.doc["meshes"]) - 1

    def texture(self, folder, uri, width, height, texel):
        """A PNG written beside the scene; texel(x, y) -> (r, g, b) in 0..255."""
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, uri), "wb") as f:
            f.write(png_bytes(width, height, texel))
        self.doc.setdefault("images", []).append({"uri": uri})
        self.doc.setdefault("samplers", [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}])
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1, "sampler": 0})
        return len(self.doc["textures"]) - 1

    def light(self, name, kind, color, intensity, **node_kw):
        """A KHR_lights_punctual light on its own node; intensity in candela (lux for directional)."""
        ext = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
        used = self.doc.setdefault("extensionsUsed", [])
        if "KHR_lights_punctual" not in used:
            used.append("KHR_lights_punctual")
        light = {"name": name, "type": kind, "color": list(color), "intensity": intensity}
        if kind == "spot":
            light["spot"] = {"innerConeAngle": 0.5, "outerConeAngle": 0.9}
        ext["lights"].append(light)
        return self.node(name, extensions={"KHR_lights_punctual": {"light": len(ext["lights"]) - 1}}, **node_kw)

    def node(self, name, **kw):
        n = {"name": name}
        n.update(kw)
        self.doc["nodes"].append(n)
        i = len(self.doc["nodes"]) - 1
        self.doc["scenes"][0]["nodes"].append(i)
        return i

    def camera(self, name, yfov, translation, rotation=None):
        self.doc["cameras"].append({"name": name, "type": "perspective",
                                    "perspective": {"yfov": yfov, "znear": 0.01, "zfar": 100.0}})
        kw = {"camera": len(self.doc["cameras"]) - 1, "translation": translation}
        if rotation:
            kw["rotation"] = rotation
        return self.node(name, **kw)

    def animate(self, node, path, times, values, interpolation="LINEAR"):
        comps = 4 if path == "rotation" else 3
        inp = self.accessor(times, "SCALAR", 1, minmax=False)
        self.doc["accessors"][inp]["min"] = [min(times)]
        self.doc["accessors"][inp]["max"] = [max(times)]
        out = self.accessor(values, "VEC4" if comps == 4 else "VEC3", comps)
        self.anim_samplers.append({"input": inp, "output": out, "interpolation": interpolation})
        self.anim_channels.append({"sampler": len(self.anim_samplers) - 1,
                                   "target": {"node": node, "path": path}})

    def write(self, folder, settings):
        os.makedirs(folder, exist_ok=True)
        doc = dict(self.doc)
        if self.anim_channels:
            doc["animations"] = [{"name": "main", "channels": self.anim_channels,
                                  "samplers": self.anim_samplers}]
        else:
            del doc["animations"]
        doc["buffers"] = [{"uri": self.name + ".bin", "byteLength": len(self.bin)}]
        with open(os.path.join(folder, self.name + ".bin"), "wb") as f:
            f.write(bytes(self.bin))
        with open(os.path.join(folder, self.name + ".gltf"), "w") as f:
            f.write(json.dumps(doc, indent=1, sort_keys=True) + "\n")
        settings = dict(settings)
        settings["scene"] = self.name + ".gltf"
        with open(os.path.join(folder, self.name + ".trc.json"), "w") as f:
            f.write(json.dumps(settings, indent=2, sort_keys=True) + "\n")


def png_bytes(width, height, texel):
    """A deterministic 8-bit RGB PNG (no timestamps, fixed zlib level)."""
    rows = bytearray()
    for y in range(height):
        rows.append(0)
        for x in range(width):
            rows += bytes(texel(x, y))
    chunk = lambda tag, data: (struct.pack(">I", len(data)) + tag + data +
                               struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(bytes(rows), 9)) + chunk(b"IEND", b""))


def grid(origin, u, v, nu, nv, uv_scale=1.0):
    """A flat nu x nv grid of quads spanning origin + [0,1] u + [0,1] v, facing u x v."""
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    ln = math.sqrt(sum(c * c for c in n))
    n = [c / ln for c in n]
    pos, nrm, uv, idx = [], [], [], []
    for j in range(nv + 1):
        for i in range(nu + 1):
            a, b = i / nu, j / nv
            pos.append([origin[k] + a * u[k] + b * v[k] for k in range(3)])
            nrm.append(n)
            uv.append([a * uv_scale, b * uv_scale])
    for j in range(nv):
        for i in range(nu):
            k = j * (nu + 1) + i
            idx += [k, k + 1, k + nu + 2, k, k + nu + 2, k + nu + 1]
    return pos, nrm, uv, idx


def uv_sphere(r, nseg, nring, center=(0.0, 0.0, 0.0)):
    """Smooth sphere, 2 * nseg * (nring - 1) triangles."""
    pos, nrm, uv, idx = [], [], [], []
    for j in range(nring + 1):
        th = math.pi * j / nring
        for i in range(nseg + 1):
            ph = 2 * math.pi * i / nseg
            n = [math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)]
            pos.append([center[k] + r * n[k] for k in range(3)])
            nrm.append(n)
            uv.append([i / nseg, j / nring])
    for j in range(nring):
        for i in range(nseg):
            a = j * (nseg + 1) + i
            b = a + nseg + 1
            if j > 0:
                idx += [a, b, a + 1]
            if j < nring - 1:
                idx += [a + 1, b, b + 1]
    return pos, nrm, uv, idx


def merge(*geos):
    """Several (pos, nrm, uv, idx) meshes as one."""
    pos, nrm, uv, idx = [], [], [], []
    for p, n, t, i in geos:
        base = len(pos)
        pos += p
        nrm += n
        uv += t if t is not None else [[0.0, 0.0]] * len(p)
        idx += [base + k for k in i]
    return pos, nrm, uv, idx


def box_geo(x0, x1, y0, y1, z0, z1):
    """A closed box, outward faces, as a triangle mesh with UVs."""
    f = box_quads(x0, x1, y0, y1, z0, z1, inward=False)
    geos = []
    for q in f.values():
        u = [q[1][k] - q[0][k] for k in range(3)]
        v = [q[3][k] - q[0][k] for k in range(3)]
        geos.append(grid(q[0], u, v, 1, 1))
    return merge(*geos)


def box_quads(x0, x1, y0, y1, z0, z1, inward):
    """The six faces of an axis-aligned box, keyed by name, CCW seen from outside
    (or from inside when inward)."""
    c = lambda x, y, z: [x, y, z]
    faces = {
        "floor": [c(x0, y0, z0), c(x1, y0, z0), c(x1, y0, z1), c(x0, y0, z1)],
        "ceiling": [c(x0, y1, z0), c(x0, y1, z1), c(x1, y1, z1), c(x1, y1, z0)],
        "back": [c(x0, y0, z0), c(x0, y1, z0), c(x1, y1, z0), c(x1, y0, z0)],
        "front": [c(x0, y0, z1), c(x1, y0, z1), c(x1, y1, z1), c(x0, y1, z1)],
        "left": [c(x0, y0, z0), c(x0, y0, z1), c(x0, y1, z1), c(x0, y1, z0)],
        "right": [c(x1, y0, z0), c(x1, y1, z0), c(x1, y1, z1), c(x1, y0, z1)],
    }
    # As listed these are CCW seen from outside (outward normals); reverse for inward.
    if inward:
        faces = {k: list(reversed(v)) for k, v in faces.items()}
    return faces


def quat_y(angle):
    return [0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)]


def cube_in_a_box(out, name="cube_in_a_box", glossy_back=False):
    b = Builder(name)
    white = b.material("white", kd=[0.725, 0.71, 0.68])
    back = white
    if glossy_back:
        # A glossy back wall (normalized Phong, e = 20) over a dark diffuse base.
        back = b.material("glossy_back", kd=[0.05, 0.05, 0.05], ks=[0.6, 0.6, 0.6], exponent=20.0)
    red = b.material("red", kd=[0.63, 0.065, 0.05])
    green = b.material("green", kd=[0.14, 0.45, 0.091])
    block = b.material("block", kd=[0.75, 0.6, 0.25])
    lamp = b.material("lamp", kd=[0.0, 0.0, 0.0], emission=[17.0, 12.0, 4.0])
    room = box_quads(-1, 1, 0, 2, -1, 1, inward=True)
    if glossy_back:
        b.node("room_white", mesh=b.mesh("room_white", [room["floor"], room["ceiling"]], white))
        b.node("room_back", mesh=b.mesh("room_back", [room["back"]], back))
    else:
        b.node("room_white", mesh=b.mesh("room_white", [room["floor"], room["ceiling"], room["back"]], white))
    b.node("room_left", mesh=b.mesh("room_left", [room["left"]], red))
    b.node("room_right", mesh=b.mesh("room_right", [room["right"]], green))
    # Ceiling lamp: a 0.5 m square facing down, just below the ceiling.
    y = 1.99
    b.node("lamp", mesh=b.mesh("lamp", [[[-0.25, y, -0.25], [0.25, y, -0.25], [0.25, y, 0.25],
                                         [-0.25, y, 0.25]]], lamp))
    h = 0.2
    cube = box_quads(-h, h, -h, h, -h, h, inward=False)
    cube_node = b.node("cube", mesh=b.mesh("cube", list(cube.values()), block),
                       translation=[-0.5, h, -0.3])
    # 400 frames at 25 fps = 16 s: the cube slides across the floor and turns.
    times = [0.0, 4.0, 8.0, 12.0, 16.0]
    path = [[-0.5, h, -0.3], [0.45, h, -0.2], [0.4, h, 0.45], [-0.45, h, 0.35], [-0.5, h, -0.3]]
    b.animate(cube_node, "translation", times, path)
    b.animate(cube_node, "rotation", times, [quat_y(k * math.pi / 2) for k in range(5)])
    b.camera("camera", 0.8, [0.0, 1.0, 3.4])
    b.write(os.path.join(out, name), {
        "resolution": [320, 240], "frames": {"start": 0, "end": 399}, "fps": 25,
        "integrator": "rc" if glossy_back else "path", "spp": 16, "path": {"max_bounces": 4},
        "output": {"path": "out/%s/frame.####.exr" % name},
    })


def glossy_box(out):
    """Cube in a Box with a glossy back wall: the radiance cache's test bed."""
    cube_in_a_box(out, "glossy_box", glossy_back=True)


def furnace(out):
    """A closed box, every face of albedo rho emitting Le: L = Le / (1 - rho) everywhere."""
    b = Builder("furnace")
    rho, le = 0.5, 1.0
    wall = b.material("wall", kd=[rho, rho, rho], emission=[le, le, le])
    faces = box_quads(-1, 1, -1, 1, -1, 1, inward=True)
    b.node("box", mesh=b.mesh("box", list(faces.values()), wall))
    b.camera("camera", 1.2, [0.0, 0.0, 0.0], rotation=[0.1, 0.2, 0.0, 0.97468])
    b.write(os.path.join(out, "furnace"), {
        "resolution": [32, 24], "frames": {"start": 0, "end": 0}, "fps": 24,
        "integrator": "path", "spp": 64, "path": {"max_bounces": 64, "rr_start": 2},
        "output": {"path": "out/furnace/path.####.exr"},
    })


def lcg(seed):
    """A tiny deterministic random stream (the same numbers on every Python)."""
    state = [seed & 0xFFFFFFFF]

    def nxt():
        state[0] = (1664525 * state[0] + 1013904223) & 0xFFFFFFFF
        return state[0] / 4294967296.0
    return nxt


def quat_axis(axis, angle):
    ln = math.sqrt(sum(c * c for c in axis))
    s_ = math.sin(angle / 2) / ln
    return [axis[0] * s_, axis[1] * s_, axis[2] * s_, math.cos(angle / 2)]


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz]


def moving_light(out):
    """The paper's Moving Light: 24 triangles, a light circling over a floor of two albedos."""
    b = Builder("moving_light")
    white = b.material("white", kd=[0.725, 0.71, 0.68])
    red = b.material("red", kd=[0.63, 0.065, 0.05])
    green = b.material("green", kd=[0.14, 0.45, 0.091])
    light_tile = b.material("tile_light", kd=[0.8, 0.78, 0.7])
    dark_tile = b.material("tile_dark", kd=[0.12, 0.16, 0.3])
    block = b.material("block", kd=[0.75, 0.6, 0.25])
    room = box_quads(-1, 1, 0, 2, -1, 1, inward=True)
    b.node("floor_light", mesh=b.mesh("floor_light", [[[-1, 0, 1], [0, 0, 1], [0, 0, -1], [-1, 0, -1]]], light_tile))
    b.node("floor_dark", mesh=b.mesh("floor_dark", [[[0, 0, 1], [1, 0, 1], [1, 0, -1], [0, 0, -1]]], dark_tile))
    b.node("room_white", mesh=b.mesh("room_white", [room["ceiling"], room["back"]], white))
    b.node("room_left", mesh=b.mesh("room_left", [room["left"]], red))
    b.node("room_right", mesh=b.mesh("room_right", [room["right"]], green))
    h = 0.25
    cube = box_quads(-h, h, -h, h, -h, h, inward=False)
    b.node("cube", mesh=b.mesh("cube", list(cube.values()), block), translation=[0.0, h, -0.2],
           rotation=quat_y(0.5))
    # A point light circling eight times in 16 s (400 frames at 25 fps, 7.2 degrees a
    # frame) at 1.2 m, 0.75 m from the axis: all indirect light changes every frame.
    lamp = b.light("lamp", "point", [1.0, 0.85, 0.6], 2000.0, translation=[0.75, 1.2, 0.0])
    times = [16.0 * k / 256 for k in range(257)]
    b.animate(lamp, "translation", times,
              [[0.75 * math.cos(16 * math.pi * t / 16), 1.2, 0.75 * math.sin(16 * math.pi * t / 16)] for t in times])
    b.camera("camera", 0.8, [0.0, 1.0, 3.4])
    b.write(os.path.join(out, "moving_light"), {
        "resolution": [320, 240], "frames": {"start": 0, "end": 399}, "fps": 25,
        "integrator": "trc", "trc": {"a_t": 0.05, "delta_max": 20}, "spp": 16, "path": {"max_bounces": 4},
        "output": {"path": "out/moving_light/frame.####.exr"},
    })


def flying_kite(out):
    """The paper's Flying Kite: a textured room, a kite flying then landing near the
    ceiling and a wall, the camera panning; ~28K triangles."""
    folder = os.path.join(out, "flying_kite")
    b = Builder("flying_kite")
    planks = b.texture(folder, "planks.png", 64, 64, lambda x, y: (
        (150, 100, 60) if (x // 8 + (y // 32) * 3) % 2 else (120, 80, 45)) if y % 32 else (70, 45, 25))
    kite_tex = b.texture(folder, "kite.png", 32, 32, lambda x, y: [
        (200, 30, 30), (240, 200, 40), (30, 60, 180), (235, 235, 225)][(x >= 16) + 2 * (y >= 16)])
    floor_m = b.material("floor_planks", texture=planks)  # kd from the texture (an extras kd would win)
    wall = b.material("wall", kd=[0.7, 0.68, 0.62])
    blue = b.material("wall_blue", kd=[0.2, 0.3, 0.55])
    kite_m = b.material("kite", texture=kite_tex)
    tail = b.material("tail", kd=[0.8, 0.1, 0.1])
    wood = b.material("table_wood", kd=[0.45, 0.3, 0.18])
    globe = b.material("globe", kd=[0.2, 0.5, 0.3])
    vase = b.material("vase", kd=[0.75, 0.72, 0.6])
    lamp = b.material("ceiling_lamp", kd=[0.0, 0.0, 0.0], emission=[14.0, 12.0, 9.0])
    # Room 4 x 3 x 4 m, each face a fine grid (so records see geometry detail).
    x0, x1, y0, y1, z0, z1 = -2.0, 2.0, 0.0, 3.0, -2.0, 2.0
    b.node("floor", mesh=b.mesh_tris("floor", grid([x0, y0, z1], [4, 0, 0], [0, 0, -4], 40, 40, 4.0), floor_m))
    b.node("ceiling", mesh=b.mesh_tris("ceiling", grid([x0, y1, z0], [4, 0, 0], [0, 0, 4], 40, 40), wall))
    b.node("back", mesh=b.mesh_tris("back", grid([x0, y0, z0], [4, 0, 0], [0, 3, 0], 40, 30), wall))
    b.node("front", mesh=b.mesh_tris("front", grid([x1, y0, z1], [-4, 0, 0], [0, 3, 0], 40, 30), wall))
    b.node("left", mesh=b.mesh_tris("left", grid([x0, y0, z1], [0, 0, -4], [0, 3, 0], 40, 30), blue))
    b.node("right", mesh=b.mesh_tris("right", grid([x1, y0, z0], [0, 0, 4], [0, 3, 0], 40, 30), wall))
    y = 2.99
    b.node("ceiling_lamp", mesh=b.mesh("ceiling_lamp", [[[-0.5, y, -0.5], [0.5, y, -0.5], [0.5, y, 0.5],
                                                         [-0.5, y, 0.5]]], lamp))
    table = merge(box_geo(-0.6, 0.6, 0.7, 0.76, -0.4, 0.4),
                  *[box_geo(x - 0.03, x + 0.03, 0.0, 0.7, z - 0.03, z + 0.03)
                    for x in (-0.55, 0.55) for z in (-0.35, 0.35)])
    b.node("table", mesh=b.mesh_tris("table", table, wood), translation=[-0.8, 0.0, -1.0])
    b.node("globe", mesh=b.mesh_tris("globe", uv_sphere(0.25, 64, 32), globe), translation=[-0.8, 1.01, -1.0])
    b.node("vase", mesh=b.mesh_tris("vase", uv_sphere(0.3, 48, 24), vase), translation=[1.3, 0.3, -1.3])
    b.node("ball", mesh=b.mesh_tris("ball", uv_sphere(0.35, 64, 32), globe), translation=[1.2, 0.35, 0.6])
    # The kite: a bowed diamond (30 x 30 grid) with a tail, in its own frame.
    kpos, knrm, kuv, kidx = grid([-0.35, -0.45, 0.0], [0.7, 0, 0], [0, 0.9, 0], 30, 30)
    for p_ in kpos:  # bow it, and pinch the grid into a diamond
        u, v = (p_[0] + 0.35) / 0.7, (p_[1] + 0.45) / 0.9
        w = 1 - abs(2 * v - 1)
        p_[0] = (u - 0.5) * 0.7 * w
        p_[2] = -0.08 * (1 - (2 * u - 1) ** 2)
    kite_geo = (kpos, knrm, kuv, kidx)
    kite = b.node("kite", mesh=b.mesh_tris("kite", kite_geo, kite_m), translation=[0.0, 1.8, -0.5])
    tail_node = b.mesh_tris("kite_tail", grid([-0.01, -1.05, 0.0], [0.02, 0, 0], [0, 0.6, 0], 2, 60), tail)
    b.doc["nodes"][kite]["children"] = [len(b.doc["nodes"])]
    b.doc["nodes"].append({"name": "kite_tail", "mesh": tail_node})
    # 300 frames at 25 fps = 12 s: two loops, then down near the ceiling and the right wall.
    times = [0.5 * k for k in range(25)]
    pos_k, rot_k = [], []
    for t in times:
        if t <= 8.0:
            a = 2 * math.pi * t / 4.0
            p_ = [1.1 * math.sin(a), 1.9 + 0.4 * math.sin(2 * a), -0.4 + 0.8 * math.cos(a)]
            r_ = quat_mul(quat_y(0.6 * math.sin(a)), quat_axis([0, 0, 1], 0.35 * math.cos(a)))
        else:
            f = (t - 8.0) / 4.0
            e = f * f * (3 - 2 * f)
            p_ = [1.1 * math.sin(0) * (1 - e) + 1.55 * e, (1.9) * (1 - e) + 2.5 * e, 0.4 * (1 - e) - 1.2 * e]
            r_ = quat_mul(quat_y(-1.2 * e), quat_axis([1, 0, 0], 0.4 * e))
        pos_k.append(p_)
        rot_k.append(r_)
    b.animate(kite, "translation", times, pos_k)
    b.animate(kite, "rotation", times, rot_k)
    cam = b.camera("camera", 0.9, [0.0, 1.5, 1.9])
    ct = [0.0, 6.0, 12.0]
    b.animate(cam, "rotation", ct, [quat_y(0.25), quat_y(-0.15), quat_y(0.1)])
    b.write(folder, {
        "resolution": [320, 240], "frames": {"start": 0, "end": 299}, "fps": 25,
        "integrator": "trc", "trc": {"a_t": 0.05, "delta_max": 20}, "spp": 16, "path": {"max_bounces": 4},
        "output": {"path": "out/flying_kite/frame.####.exr"},
    })


def japanese_interior(out):
    """The paper's Japanese Interior: ~200K triangles, diffuse and glossy (lacquer,
    polished wood); a lantern carried across, then a static room with moving bowls;
    the camera dollies in."""
    b = Builder("japanese_interior")
    tatami = b.material("tatami", kd=[0.62, 0.6, 0.38])
    paper = b.material("shoji_paper", kd=[0.82, 0.8, 0.74])
    frame = b.material("shoji_frame", kd=[0.25, 0.16, 0.09])
    ceiling = b.material("ceiling_wood", kd=[0.4, 0.28, 0.17])
    polished = b.material("polished_wood", kd=[0.22, 0.13, 0.07], ks=[0.25, 0.25, 0.25], exponent=20.0)
    lacquer = b.material("lacquer", kd=[0.12, 0.02, 0.02], ks=[0.5, 0.5, 0.5], exponent=40.0)
    glaze = b.material("bowl_glaze", kd=[0.15, 0.25, 0.3], ks=[0.35, 0.35, 0.35], exponent=30.0)
    stone = b.material("stone", kd=[0.35, 0.35, 0.33])
    cushion = b.material("cushion", kd=[0.45, 0.1, 0.12])
    screen = b.material("screen_gold", kd=[0.7, 0.55, 0.25])
    lantern_m = b.material("lantern", kd=[0.0, 0.0, 0.0], emission=[16.0, 10.0, 5.0])
    sky = b.material("ceiling_panel", kd=[0.0, 0.0, 0.0], emission=[2.5, 2.6, 3.0])
    X, H = 3.0, 2.6
    b.node("tatami", mesh=b.mesh_tris("tatami", grid([-2.4, 0, 2.4], [4.8, 0, 0], [0, 0, -4.8], 160, 160), tatami))
    border = merge(grid([-X, 0, X], [6, 0, 0], [0, 0, -0.6], 120, 8), grid([-X, 0, -2.4], [6, 0, 0], [0, 0, -0.6], 120, 8),
                   grid([-X, 0, 2.4], [0.6, 0, 0], [0, 0, -4.8], 8, 120), grid([2.4, 0, 2.4], [0.6, 0, 0], [0, 0, -4.8], 8, 120))
    b.node("floor_border", mesh=b.mesh_tris("floor_border", border, polished))
    walls = merge(grid([-X, 0, -X], [6, 0, 0], [0, H, 0], 120, 60), grid([X, 0, X], [-6, 0, 0], [0, H, 0], 120, 60),
                  grid([-X, 0, X], [0, 0, -6], [0, H, 0], 120, 60), grid([X, 0, -X], [0, 0, 6], [0, H, 0], 120, 60))
    b.node("shoji", mesh=b.mesh_tris("shoji", walls, paper))
    b.node("ceiling", mesh=b.mesh_tris("ceiling", grid([-X, H, -X], [6, 0, 0], [0, 0, 6], 140, 140), ceiling))
    bars = []
    for k in range(31):  # lattice on the back, left and right walls
        c = -X + 6.0 * k / 30
        bars += [box_geo(c - 0.015, c + 0.015, 0, H, -X + 0.005, -X + 0.035),
                 box_geo(-X + 0.005, -X + 0.035, 0, H, c - 0.015, c + 0.015),
                 box_geo(X - 0.035, X - 0.005, 0, H, c - 0.015, c + 0.015)]
    for k in range(1, 9):
        yy = H * k / 9
        bars += [box_geo(-X, X, yy - 0.015, yy + 0.015, -X + 0.005, -X + 0.035),
                 box_geo(-X + 0.005, -X + 0.035, yy - 0.015, yy + 0.015, -X, X),
                 box_geo(X - 0.035, X - 0.005, yy - 0.015, yy + 0.015, -X, X)]
    b.node("shoji_frames", mesh=b.mesh_tris("shoji_frames", merge(*bars), frame))
    top = grid([-0.8, 0.4, 0.5], [1.6, 0, 0], [0, 0, -1.0], 60, 30)
    table = merge(top, *[box_geo(x - 0.04, x + 0.04, 0.0, 0.4, z - 0.04, z + 0.04)
                         for x in (-0.72, 0.72) for z in (-0.42, 0.42)],
                  box_geo(-0.8, 0.8, 0.36, 0.4, -0.5, 0.5))
    b.node("table", mesh=b.mesh_tris("table", table, lacquer), translation=[0.0, 0.0, -0.6])
    for i, (x, z) in enumerate([(-1.2, -0.6), (1.2, -0.6), (0.0, 0.6), (0.0, -1.8)]):
        b.node("cushion_%d" % i, mesh=b.mesh_tris("cushion_%d" % i, merge(grid([-0.3, 0.08, 0.3], [0.6, 0, 0], [0, 0, -0.6], 20, 20),
                                                                       box_geo(-0.3, 0.3, 0.0, 0.078, -0.3, 0.3)), cushion),
               translation=[x, 0.0, z])
    for i, (x, z) in enumerate([(-2.3, -2.2), (-1.9, -2.4), (-2.5, -1.8)]):
        b.node("stone_%d" % i, mesh=b.mesh_tris("stone_%d" % i, uv_sphere(0.18 + 0.04 * i, 64, 32), stone),
               translation=[x, 0.1, z], scale=[1.0, 0.6, 1.0])
    for i, x in enumerate([1.6, 2.2]):
        b.node("screen_%d" % i, mesh=b.mesh_tris("screen_%d" % i, grid([0, 0, 0], [0.6, 0, 0.0], [0, 1.6, 0], 80, 40), screen),
               translation=[x, 0.0, -2.6], rotation=quat_y(0.3 - 0.6 * i))
    bowl = b.mesh_tris("bowl", uv_sphere(0.07, 48, 24), glaze)
    # 750 frames at 25 fps = 30 s: the lantern is carried across the room for 12 s,
    # then stays on the table; from 12 s the four bowls slide on the table.
    bowls = []
    for i in range(4):
        bowls.append(b.node("bowl_%d" % i, mesh=bowl, translation=[-0.5 + 0.33 * i, 0.47, -0.6], scale=[1.0, 0.7, 1.0]))
    lantern = b.node("lantern", mesh=b.mesh_tris("lantern", uv_sphere(0.16, 48, 24), lantern_m),
                     translation=[-2.0, 1.2, 1.5])
    lt = [0.0, 3.0, 6.0, 9.0, 12.0, 30.0]
    b.animate(lantern, "translation", lt, [[-2.0, 1.2, 1.5], [-1.0, 1.3, -1.8], [1.5, 1.2, -1.5],
                                           [1.8, 1.1, 1.0], [0.3, 0.62, -0.4], [0.3, 0.62, -0.4]])
    for i, node in enumerate(bowls):
        bt = [0.0, 12.0, 18.0, 24.0, 30.0]
        x = -0.5 + 0.33 * i
        b.animate(node, "translation", bt, [[x, 0.47, -0.6], [x, 0.47, -0.6], [x + 0.1, 0.47, -0.35 - 0.1 * (i % 2)],
                                            [x - 0.05, 0.47, -0.85 + 0.05 * i], [x, 0.47, -0.6]])
    b.node("ceiling_panel", mesh=b.mesh("ceiling_panel", [[[-0.6, H - 0.01, -0.6], [0.6, H - 0.01, -0.6],
                                                           [0.6, H - 0.01, 0.6], [-0.6, H - 0.01, 0.6]]], sky))
    cam = b.camera("camera", 0.9, [0.0, 1.2, 2.8], rotation=quat_axis([1, 0, 0], -0.15))
    b.animate(cam, "translation", [0.0, 30.0], [[0.0, 1.2, 2.8], [0.0, 1.0, 1.3]])
    b.write(os.path.join(out, "japanese_interior"), {
        "resolution": [320, 240], "frames": {"start": 0, "end": 749}, "fps": 25,
        "integrator": "trc", "trc": {"a_t": 0.05, "delta_max": 20}, "spp": 16, "path": {"max_bounces": 4},
        "output": {"path": "out/japanese_interior/frame.####.exr"},
    })


def spheres(out):
    """The paper's Spheres: 66 spheres bouncing under gravity in a box with a glossy
    back wall; diffuse and glossy spheres; ~64K triangles."""
    b = Builder("spheres")
    white = b.material("white", kd=[0.725, 0.71, 0.68])
    back = b.material("glossy_back", kd=[0.05, 0.05, 0.05], ks=[0.6, 0.6, 0.6], exponent=20.0)
    red = b.material("red", kd=[0.63, 0.065, 0.05])
    green = b.material("green", kd=[0.14, 0.45, 0.091])
    lamp = b.material("lamp", kd=[0.0, 0.0, 0.0], emission=[12.0, 10.0, 8.0])
    X, H = 1.5, 2.5
    room = box_quads(-X, X, 0, H, -X, X, inward=True)
    b.node("room_white", mesh=b.mesh("room_white", [room["floor"], room["ceiling"]], white))
    b.node("room_back", mesh=b.mesh("room_back", [room["back"]], back))
    b.node("room_left", mesh=b.mesh("room_left", [room["left"]], red))
    b.node("room_right", mesh=b.mesh("room_right", [room["right"]], green))
    y = H - 0.01
    b.node("lamp", mesh=b.mesh("lamp", [[[-0.4, y, -0.4], [0.4, y, -0.4], [0.4, y, 0.4], [-0.4, y, 0.4]]], lamp))
    colours = [[0.7, 0.2, 0.15], [0.2, 0.5, 0.7], [0.8, 0.7, 0.2]]
    r = 0.1
    meshes = [b.mesh_tris("sphere_diffuse_%d" % i, uv_sphere(r, 32, 16), b.material("diffuse_%d" % i, kd=c))
              for i, c in enumerate(colours)]
    meshes += [b.mesh_tris("sphere_glossy_%d" % i, uv_sphere(r, 32, 16),
                           b.material("glossy_%d" % i, kd=[0.5 * x for x in c], ks=[0.4, 0.4, 0.4], exponent=30.0))
               for i, c in enumerate(colours)]
    rnd = lcg(66)
    # 200 frames at 25 fps = 8 s; keys every 1/50 s plus each impact, so the
    # bounce is exact at the floor.
    g, restitution = 9.81, 0.8
    for k in range(66):
        ix, iz = k % 11, k // 11
        x = -1.25 + 2.5 * ix / 10 + 0.04 * (rnd() - 0.5)
        z = -1.2 + 2.0 * iz / 5 + 0.04 * (rnd() - 0.5)
        h0 = 0.6 + 1.6 * rnd()
        node = b.node("sphere_%02d" % k, mesh=meshes[k % 6], translation=[x, h0, z])
        times, ys = [], []
        t, yv, v = 0.0, h0, 0.0
        step = 0.02
        while t < 8.0 - 1e-9:
            times.append(round(t, 6))
            ys.append(yv)
            # time to the floor (centre at r) from (yv, v), falling
            disc = v * v + 2 * g * (yv - r)
            hit = (v + math.sqrt(max(disc, 0.0))) / g
            if hit < step and hit > 1e-6:
                t += hit
                v = restitution * math.sqrt(max(disc, 0.0))
                yv = r
            else:
                t += step
                yv = yv + v * step - 0.5 * g * step * step
                v = v - g * step
                if yv < r:
                    yv, v = r, restitution * abs(v)
        times.append(8.0)
        ys.append(yv)
        b.animate(node, "translation", times, [[x, y_, z] for y_ in ys])
    b.camera("camera", 0.85, [0.0, 1.3, 4.3], rotation=quat_axis([1, 0, 0], -0.05))
    b.write(os.path.join(out, "spheres"), {
        "resolution": [320, 240], "frames": {"start": 0, "end": 199}, "fps": 25,
        "integrator": "trc", "trc": {"a_t": 0.05, "delta_max": 5}, "spp": 16, "path": {"max_bounces": 4},
        "output": {"path": "out/spheres/frame.####.exr"},
    })


SCENES = {"cube_in_a_box": cube_in_a_box, "furnace": furnace, "glossy_box": glossy_box,
          "moving_light": moving_light, "flying_kite": flying_kite, "japanese_interior": japanese_interior,
          "spheres": spheres}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes"))
    ap.add_argument("names", nargs="*", help="scenes to write (default: all): " + ", ".join(SCENES))
    args = ap.parse_args()
    for n in args.names or SCENES:
        if n not in SCENES:
            ap.error("unknown scene " + n)
        SCENES[n](args.out)


if __name__ == "__main__":
    main()
