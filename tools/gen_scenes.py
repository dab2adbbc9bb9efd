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

    def material(self, name, kd=None, ks=None, exponent=None, emission=None, base=None):
        m = {"name": name, "pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0}}
        if base:
            m["pbrMetallicRoughness"]["baseColorFactor"] = list(base) + [1.0]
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
        "integrator": "rc" if glossy_back else "path", "path": {"spp": 16, "max_bounces": 4},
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
        "integrator": "path", "path": {"spp": 64, "max_bounces": 64, "rr_start": 2},
        "output": {"path": "out/furnace/path.####.exr"},
    })


SCENES = {"cube_in_a_box": cube_in_a_box, "furnace": furnace, "glossy_box": glossy_box}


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
