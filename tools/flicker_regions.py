#!/usr/bin/python3
"""Where a run's flicker is: design/evaluation.md's flicker, split by surface.

    /usr/bin/python3 tools/flicker_regions.py REF REF2 FIRST LAST RUN [RUN ...]

REF and REF2 are two references of the same frames with different seeds (as
`trc bench` keeps them under bench/refs/<scene>/); each RUN a folder of
f.####.exr frames with the beauty, direct, indirect and normal AOVs. For each
run and each of beauty, direct and indirect it prints

    flicker = mean over pixels and t of |(x_t - x_{t-1}) - (r_t - r_{t-1})| / mean(r)

as a sum over regions, taken from the reference's normals (a pixel pair
counts in a region when both frames see that plane there): horizontal
planes (floor, ceiling), planes facing +-Z, planes facing +-X, and the rest
(curved surfaces, and pixels whose surface changed between the frames). The
first row is the reference's own: REF2 against REF over sqrt 2, what a
perfect result would score against REF.
"""
import os
import sys

import numpy as np
import OpenImageIO as oiio

REGIONS = ["horizontal", "facing z", "facing x", "rest"]


def load(folder, frame):
    path = os.path.join(folder, "f.%04d.exr" % frame)
    inp = oiio.ImageInput.open(path)
    if inp is None:
        sys.exit("%s: cannot be read (%s)" % (path, oiio.geterror()))
    spec = inp.spec()
    a = inp.read_image(oiio.FLOAT).reshape(spec.height, spec.width, spec.nchannels)
    inp.close()
    names = list(spec.channelnames)

    def group(prefix, suffixes):
        want = [prefix + c for c in suffixes]
        missing = [w for w in want if w not in names]
        if missing:
            sys.exit("%s: no channel %s" % (path, missing[0]))
        return a[..., [names.index(w) for w in want]]

    return {
        "beauty": group("", "RGB"),
        "direct": group("direct.", "RGB"),
        "indirect": group("indirect.", "RGB"),
        "normal": group("normal.", "XYZ"),
    }


def region(n):
    lab = np.full(n.shape[:-1], 3)
    lab[np.abs(n[..., 1]) > 0.999] = 0
    lab[np.abs(n[..., 2]) > 0.999] = 1
    lab[np.abs(n[..., 0]) > 0.999] = 2
    return lab


def main():
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    ref, ref2, first, last = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    frames = range(first, last + 1)
    r0 = [load(ref, f) for f in frames]
    lab = np.array([region(x["normal"]) for x in r0])
    pair = np.where(lab[1:] == lab[:-1], lab[1:], 3)
    mean_r = np.mean([x["beauty"].mean() for x in r0])

    def flicker(run, what):
        x = np.array([a[what] for a in run])
        y = np.array([a[what] for a in r0])
        d = np.abs(np.diff(x, axis=0) - np.diff(y, axis=0)).mean(-1)
        return [(d * (pair == k)).sum() / d.size / mean_r for k in range(4)]

    rows = [("reference's own", [load(ref2, f) for f in frames], 1 / np.sqrt(2))]
    rows += [(os.path.basename(os.path.normpath(d)), [load(d, f) for f in frames], 1.0) for d in sys.argv[5:]]
    print("share of pixel pairs: " + ", ".join("%s %.3f" % (n, (pair == k).mean()) for k, n in enumerate(REGIONS)))
    print("| run | AOV | " + " | ".join(REGIONS) + " | flicker |")
    print("|---|---|" + "---|" * (len(REGIONS) + 1))
    for name, run, scale in rows:
        for what in ("beauty", "direct", "indirect"):
            parts = [v * scale for v in flicker(run, what)]
            print("| %s | %s | %s | %.4f |" % (name, what, " | ".join("%.4f" % v for v in parts), sum(parts)))


if __name__ == "__main__":
    main()
