#!/usr/bin/python3
"""The motion-reversal check of issue 16, item 4: cube_in_a_box's cube slides
from x = -0.5 to 0.5 in frames 0-10 and back by frame 20, lit by a point light
(its lamp off), 8 bounces, 96x72. Renders ic and trc at 16 spp and a 512-spp
path-traced reference (kept in OUT/ref and reused), then prints each frame's
indirect light against the reference where the reference changes most at the
turn (the floor beside the cube where it stops), and the whole sequence's
indirect RMSE and mean bias.

    /usr/bin/python3 tools/reversal_check.py [--trc build/renderer/trc] [--out DIR]

Needs python3-numpy and python3-openimageio (tools/install_deps.sh).
"""
import argparse
import base64
import json
import os
import shutil
import struct
import subprocess
import sys

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FRAMES = 21


def write_scene(out):
    src = os.path.join(ROOT, "scenes", "cube_in_a_box")
    shutil.copy(os.path.join(src, "cube_in_a_box.bin"), out)
    with open(os.path.join(src, "cube_in_a_box.gltf")) as f:
        d = json.load(f)
    cube = next(i for i, n in enumerate(d["nodes"]) if n.get("name") == "cube")
    lamp = next(i for i, n in enumerate(d["nodes"]) if n.get("name") == "lamp")
    keys = struct.pack("<3f", 0, 0.4, 0.8) + struct.pack("<9f", -0.5, 0.2, -0.3, 0.5, 0.2, -0.3,
                                                         -0.5, 0.2, -0.3)
    d["buffers"].append({"byteLength": len(keys),
                         "uri": "data:application/octet-stream;base64," +
                                base64.b64encode(keys).decode()})
    b, v, a = len(d["buffers"]) - 1, len(d["bufferViews"]), len(d["accessors"])
    d["bufferViews"] += [{"buffer": b, "byteOffset": 0, "byteLength": 12},
                         {"buffer": b, "byteOffset": 12, "byteLength": 36}]
    d["accessors"] += [{"bufferView": v, "componentType": 5126, "count": 3, "type": "SCALAR",
                        "min": [0], "max": [0.8]},
                       {"bufferView": v + 1, "componentType": 5126, "count": 3, "type": "VEC3"}]
    d["animations"] = [{"name": "slide", "samplers": [{"input": a, "output": a + 1}],
                        "channels": [{"sampler": 0, "target": {"node": cube,
                                                               "path": "translation"}}]}]
    d.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
    d.setdefault("extensions", {})["KHR_lights_punctual"] = {
        "lights": [{"type": "point", "intensity": 683 * 3}]}
    d["nodes"].append({"name": "bulb", "translation": [0, 1.7, 0],
                       "extensions": {"KHR_lights_punctual": {"light": 0}}})
    roots = d["scenes"][0]["nodes"]
    roots.remove(lamp)
    roots.append(len(d["nodes"]) - 1)
    with open(os.path.join(out, "reversal.gltf"), "w") as f:
        json.dump(d, f)
    s = {"fps": 25, "frames": {"start": 0, "end": FRAMES - 1}, "resolution": [96, 72],
         "scene": "reversal.gltf", "spp": 16, "path": {"max_bounces": 8},
         "output": {"preview": False, "pixel": "float"}}
    with open(os.path.join(out, "reversal.trc.json"), "w") as f:
        json.dump(s, f)


def render(trc, out, name, *flags):
    r = subprocess.run([trc, "render", os.path.join(out, "reversal.trc.json"), "--quiet",
                        "--output", os.path.join(out, name, "f.####.exr"), *flags],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("%s render failed (%d):\n%s" % (name, r.returncode, r.stderr))


def indirect(path):
    i = oiio.ImageInput.open(path)
    s = i.spec()
    a = np.array(i.read_image(format="float")).reshape(s.height, s.width, s.nchannels)
    i.close()
    c = [s.channelnames.index("indirect." + x) for x in "RGB"]
    return a[:, :, c].mean(axis=2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trc", default=os.path.join(ROOT, "build", "renderer", "trc"))
    ap.add_argument("--out", default="/tmp/trc_reversal")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    write_scene(args.out)
    if not os.path.exists(os.path.join(args.out, "ref", "f.%04d.exr" % (FRAMES - 1))):
        render(args.trc, args.out, "ref", "--integrator", "path", "--spp", "512")
    for name in ("ic", "trc"):
        render(args.trc, args.out, name, "--integrator", name)
    seq = {n: np.array([indirect(os.path.join(args.out, n, "f.%04d.exr" % f))
                        for f in range(FRAMES)]) for n in ("ref", "ic", "trc")}
    ref = seq["ref"]
    drop = (ref[0] - ref[10]) / np.maximum(ref[0], 1e-6)
    mask = drop >= np.sort(drop.ravel())[-int(0.015 * drop.size)]  # 1.5 % of the pixels
    print("where the reference changes most at the turn (%d pixels):" % mask.sum())
    print("| frame | reference | ic | trc |")
    print("|---|---|---|---|")
    for f in range(FRAMES):
        r = ref[f][mask].mean()
        print("| %d | %.4f | %+.1f %% | %+.1f %% |" % (
            f, r, 100 * (seq["ic"][f][mask].mean() / r - 1),
            100 * (seq["trc"][f][mask].mean() / r - 1)))
    for n in ("ic", "trc"):
        rmse = np.mean([np.sqrt(((seq[n][f] - ref[f]) ** 2).mean()) for f in range(FRAMES)])
        bias = np.mean([seq[n][f].mean() / ref[f].mean() - 1 for f in range(FRAMES)])
        print("%s: indirect RMSE %.5f, mean bias %+.2f %%" % (n, rmse, 100 * bias))


if __name__ == "__main__":
    sys.exit(main())
