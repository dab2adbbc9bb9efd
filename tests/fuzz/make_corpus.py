#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpus (tests/fuzz/corpus) and the regression
corpus of issue 14's findings (tests/fuzz/regressions), from the project's
scenes and two small cache files made by `trc records`. Standard library only.

usage: make_corpus.py TRC_BINARY
"""
import base64, json, os, shutil, struct, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FUZZ = os.path.join(ROOT, "tests", "fuzz")
SCENES = ["cube_in_a_box", "furnace", "glossy_box", "moving_light"]


def out(kind, target, name, data):
    d = os.path.join(FUZZ, kind, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def glb(doc, binary, version=2):
    j = json.dumps(doc, separators=(",", ":")).encode()
    j += b" " * (-len(j) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j
    if binary:
        body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return b"glTF" + struct.pack("<II", version, 12 + len(body)) + body


def scene(name):
    d = os.path.join(ROOT, "scenes", name)
    doc = json.load(open(os.path.join(d, name + ".gltf")))
    binary = open(os.path.join(d, doc["buffers"][0]["uri"]), "rb").read()
    return doc, binary


def embedded(doc, binary):
    e = json.loads(json.dumps(doc))
    e["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(binary).decode()
    return e


def as_glb(doc, binary, version=2):
    g = json.loads(json.dumps(doc))
    g["buffers"][0].pop("uri", None)
    return glb(g, binary, version)


def fnv1a(b):
    h = 0xCBF29CE484222325
    for x in b:
        h = ((h ^ x) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


RECORD = 213  # bytes of an irradiance record (cache_file.cpp, kRecordBytes)


class Cache:
    """A trc cache file split into header and records (cache/cache_file.h)."""

    def __init__(self, data):
        assert data[:8] == b"TRCCACHE"
        self.version = struct.unpack_from("<I", data, 8)[0]
        hl = struct.unpack_from("<Q", data, 12)[0]
        self.header = json.loads(data[20 : 20 + hl])
        at = 20 + hl
        n = struct.unpack_from("<Q", data, at)[0]
        at += 8
        self.records = [bytearray(data[at + RECORD * i : at + RECORD * (i + 1)]) for i in range(n)]
        self.rest = data[at + RECORD * n : -8]  # radiance count and records

    def bytes(self, count=None):
        h = json.dumps(self.header).encode()
        n = len(self.records) if count is None else count
        b = b"TRCCACHE" + struct.pack("<IQ", self.version, len(h)) + h + struct.pack("<Q", n)
        b += b"".join(bytes(r) for r in self.records) + self.rest
        return b + struct.pack("<Q", fnv1a(b))


def png(rgba, w, h):
    """An 8-bit RGBA PNG of w x h texels (rows of bytes), standard library only."""
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    rows = b"".join(b"\0" + bytes(rgba[y * w * 4 : (y + 1) * w * 4]) for y in range(h))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def features():
    """A file with what real ones carry (issue 15), so the fuzzer starts inside
    that code: no camera and no light, an embedded PNG as base color, normal
    (with TANGENT on one primitive, MikkTSpace on the other), metallic-
    roughness, emissive and specular maps, KHR_texture_transform, TEXCOORD_1,
    COLOR_0, alphaMode MASK, a mirrored node, a two-joint skin, a morph
    target, and their animation."""
    binary = bytearray()
    views, accessors = [], []

    def add(fmt, values, kind, count, ctype=5126):
        views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": struct.calcsize("<" + fmt * len(values))})
        binary.extend(struct.pack("<" + fmt * len(values), *values))
        binary.extend(b"\0" * (-len(binary) % 4))
        accessors.append({"bufferView": len(views) - 1, "componentType": ctype, "count": count, "type": kind})
        if kind == "VEC3" and ctype == 5126:
            accessors[-1]["min"] = [min(values[i::3]) for i in range(3)]
            accessors[-1]["max"] = [max(values[i::3]) for i in range(3)]
        return len(accessors) - 1

    quad = add("f", [-1, 0, -1, -1, 0, 1, 1, 0, 1, 1, 0, -1], "VEC3", 4)
    normal = add("f", [0, 1, 0] * 4, "VEC3", 4)
    tangent = add("f", [1, 0, 0, 1] * 4, "VEC4", 4)
    uv = add("f", [0, 0, 0, 1, 1, 1, 1, 0], "VEC2", 4)
    color = add("f", [1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 0.5], "VEC4", 4)
    index = add("I", [0, 1, 2, 0, 2, 3], "SCALAR", 6, 5125)
    bar = add("f", [0, 1, -0.1, 0, 1, 0.1, 1, 1, -0.1, 1, 1, 0.1, 2, 1, -0.1, 2, 1, 0.1], "VEC3", 6)
    bar_uv = add("f", [0, 0, 0, 1, 0.5, 0, 0.5, 1, 1, 0, 1, 1], "VEC2", 6)
    joints = add("H", [0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0], "VEC4", 6, 5123)
    weights = add("f", [1, 0, 0, 0, 1, 0, 0, 0, 0.5, 0.5, 0, 0, 0.5, 0.5, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0], "VEC4", 6)
    morph = add("f", [0, 0.2, 0] * 6, "VEC3", 6)
    bar_index = add("I", [0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4], "SCALAR", 12, 5125)
    ibm = add("f", [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1], "MAT4", 2)
    times = add("f", [0, 1], "SCALAR", 2)
    rotation = add("f", [0, 0, 0, 1, 0, 0, 0.7071068, 0.7071068], "VEC4", 2)
    weight_keys = add("f", [0, 1], "SCALAR", 2)
    image = png([255, 128, 0, 255, 0, 255, 128, 0, 128, 128, 255, 255, 255, 0, 255, 255], 2, 2)
    views.append({"buffer": 0, "byteOffset": len(binary), "byteLength": len(image)})
    binary.extend(image)
    binary.extend(b"\0" * (-len(binary) % 4))
    tex = {"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.1, 0], "rotation": 0.3, "scale": [2, 2]}}}
    doc = {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_texture_transform", "KHR_materials_specular"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 3]}],
        "nodes": [{"mesh": 0, "scale": [-1, 1, 1]}, {"mesh": 1, "skin": 0}, {"translation": [1, 0, 0]},
                  {"children": [2]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": quad, "NORMAL": normal, "TANGENT": tangent,
                                                   "TEXCOORD_0": uv, "TEXCOORD_1": uv, "COLOR_0": color},
                                    "indices": index, "material": 0}]},
                   {"primitives": [{"attributes": {"POSITION": bar, "TEXCOORD_0": bar_uv, "JOINTS_0": joints,
                                                   "WEIGHTS_0": weights},
                                    "targets": [{"POSITION": morph}], "indices": bar_index, "material": 1}],
                    "weights": [0.5]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": tex, "metallicRoughnessTexture": {"index": 0, "texCoord": 1}},
                       "normalTexture": {"index": 0, "scale": 0.8}, "emissiveTexture": {"index": 0},
                       "emissiveFactor": [1, 1, 1], "alphaMode": "MASK", "alphaCutoff": 0.4,
                       "extensions": {"KHR_materials_specular": {"specularTexture": {"index": 0},
                                                                 "specularColorTexture": {"index": 0, "texCoord": 1}}}},
                      {"normalTexture": {"index": 0}, "pbrMetallicRoughness": {"roughnessFactor": 0.0}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "wrapS": 10497, "wrapT": 33648}],
        "images": [{"bufferView": len(views) - 1, "mimeType": "image/png"}],
        "skins": [{"joints": [3, 2], "inverseBindMatrices": ibm}],
        "animations": [{"name": "bend", "samplers": [{"input": times, "output": rotation}, {"input": times, "output": weight_keys}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "rotation"}},
                                     {"sampler": 1, "target": {"node": 1, "path": "weights"}}]}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    return doc, bytes(binary)


def main():
    trc = sys.argv[1]
    # Everything this script writes is made again; inputs the fuzzers found
    # (crash_*, kept by hand) stay.
    for kind in ("corpus", "regressions"):
        for folder, _, files in os.walk(os.path.join(FUZZ, kind)):
            for f in files:
                if not f.startswith("crash_"):
                    os.remove(os.path.join(folder, f))
    # glTF seeds: each small scene self-contained, as .glb and as .gltf with a data URI.
    for name in SCENES:
        doc, binary = scene(name)
        out("corpus", "gltf", name + ".glb", as_glb(doc, binary))
        out("corpus", "gltf", name + ".gltf", json.dumps(embedded(doc, binary)))
    fdoc, fbinary = features()
    out("corpus", "gltf", "features.glb", as_glb(fdoc, fbinary))
    out("corpus", "gltf", "features.gltf", json.dumps(embedded(fdoc, fbinary)))
    doc, binary = scene("cube_in_a_box")
    e = embedded(doc, binary)

    def bad(name, edit, glb_file=False):
        d = json.loads(json.dumps(e))
        edit(d)
        out("regressions", "gltf", name, as_glb(d, binary) if glb_file else json.dumps(d))

    bad("accessor_offset_wrap.gltf", lambda d: d["accessors"][0].update(byteOffset=2**64 - 8))
    bad("view_offset_wrap.gltf", lambda d: d["bufferViews"][0].update(byteOffset=2**53 - 4))
    bad("accessor_offset_large.gltf", lambda d: d["accessors"][0].update(byteOffset=2**53 - 4))
    bad("accessor_count_huge.gltf", lambda d: d["accessors"][0].update(count=2**31 - 1))
    bad("accessor_zeros_huge.gltf", lambda d: (d["accessors"][0].pop("bufferView"), d["accessors"][0].update(count=2**31 - 1)))
    bad("translation_string.gltf", lambda d: d["nodes"][0].update(translation=["a", 0, 0]))
    bad("double_sided_yes.gltf", lambda d: d["materials"][0].update(doubleSided="yes"))
    bad("negative_stride.gltf", lambda d: d["bufferViews"][0].update(byteStride=-4))
    bad("asset_version_3.gltf", lambda d: d["asset"].update(version="3.0"))
    bad("position_ubyte.gltf", lambda d: d["accessors"][0].update(componentType=5121))
    bad("uri_bad_escape.gltf", lambda d: d["buffers"][0].update(uri="%zz.bin"))
    bad("glb_uri_dot.glb", lambda d: d["buffers"].append({"uri": ".", "byteLength": 4}), glb_file=True)
    light_nodes = [n for n in e["nodes"] if "KHR_lights_punctual" in n.get("extensions", {})]
    if light_nodes:
        i = e["nodes"].index(light_nodes[0])
        bad("light_index_half.gltf", lambda d: d["nodes"][i]["extensions"]["KHR_lights_punctual"].update(light=0.5))
    out("regressions", "gltf", "glb_version_1.glb", as_glb(doc, binary, 1))
    text = json.dumps(e)
    out("regressions", "gltf", "deep_extras.gltf", '{"extras": ' + "[" * 20000 + "]" * 20000 + "," + text[1:])
    # Settings seeds: the scenes' settings files.
    for name in SCENES:
        out("corpus", "settings", name + ".trc.json", open(os.path.join(ROOT, "scenes", name, name + ".trc.json")).read())
    out("corpus", "settings", "trc_radiance.trc.json",
        json.dumps({"scene": "s.gltf", "integrator": "trc", "resolution": [32, 24], "spp": 2,
                    "trc": {"radiance": True, "delta_max": 8}, "ic": {"a": 0.2}}))
    out("regressions", "settings", "deep_arrays.json", '{"scene": "s.gltf", "x": ' + "[" * 20000 + "]" * 20000 + "}")
    out("regressions", "settings", "deep_objects.json", '{"scene": "s.gltf", "x": ' + '{"a":' * 20000 + "1" + "}" * 20000 + "}")
    out("regressions", "settings", "camera_2p32.json", '{"scene": "s.gltf", "camera": 4294967296}')
    out("regressions", "settings", "spp_2p32.json", '{"scene": "s.gltf", "spp": 4294967297}')
    # Cache seeds: `trc records` on cube_in_a_box (irradiance) and glossy_box (radiance too).
    tmp = tempfile.mkdtemp()
    caches = {}
    for name, extra in (("cube_in_a_box", []), ("glossy_box", ["--set", "/trc/radiance=true"])):
        path = os.path.join(tmp, name + ".trccache")
        subprocess.run([trc, "records", os.path.join(ROOT, "scenes", name, name + ".trc.json"), "--frames", "0-2",
                        "--integrator", "trc", "--resolution", "16x12", "--spp", "1", "--set", "/ic/hemisphere_m=6",
                        "--set", "/ic/hemisphere_n=6", "--set", "/rc/bands=2", "--set", "/trc/delta_max=2", "--set",
                        "/trc/cache_file=" + path] + extra, check=True, stderr=subprocess.DEVNULL)
        caches[name] = open(path, "rb").read()
        out("corpus", "cache_file", name + ".trccache", caches[name])
    shutil.rmtree(tmp)

    def bad_cache(name, edit, count=None):
        c = Cache(caches["cube_in_a_box"])
        edit(c)
        out("regressions", "cache_file", name, c.bytes(count))

    def field(off, fmt, value):
        return lambda c: struct.pack_into(fmt, c.records[1], off, value)

    for key in ("a", "a_t", "delta_max"):
        bad_cache("header_without_" + key + ".trccache", lambda c, k=key: c.header.pop(k))
    bad_cache("frames_empty.trccache", lambda c: c.header.update(frames=[]))
    bad_cache("frames_one.trccache", lambda c: c.header.update(frames=[0]))
    bad_cache("born_int_min.trccache", field(4, "<i", -2**31))
    bad_cache("end_int_max.trccache", field(8, "<i", 2**31 - 1))
    bad_cache("instance_minus_2.trccache", field(13, "<i", -2))
    for slot in (5000, 0x7FFFFFFF, 0xFFFFFFFF, 100000000):
        bad_cache("slot_%d.trccache" % slot, field(0, "<I", slot))
    bad_cache("count_2p32.trccache", lambda c: None, count=2**32)
    bad_cache("count_2p32_in_header.trccache", lambda c: c.header.update(records=2**32), count=2**32)
    bad_cache("slot_alive_twice.trccache", lambda c: c.records.__setitem__(1, bytearray(c.records[0])))


if __name__ == "__main__":
    main()
