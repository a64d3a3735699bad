#!/usr/bin/env python3
"""Python overhead of sylva.detector(...).detect(img): the wall time of the Python call against the
C++ detect() time it reports (VegetationDetection::milliseconds, measured inside the library), in
the same run, on a 640 x 480 image. Prints one JSON object.

    PYTHONPATH=build/python python3 bench/python_overhead.py [--spec spreading] [--repeat 30] [IMAGE LAYOUT]

Without IMAGE, a synthetic 640 x 480 red + green + blue + NIR scene (`sylva synth`) is used; with the
CWFID data: bench/python_overhead.py ../shared/data/cwfid/images/002_image.png cwfid (resized).
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import sylva


def load(image, layout):
    if image:
        img = sylva.read_image([image], layout)
    else:
        tmp = tempfile.mkdtemp(prefix="sylva_overhead_")
        cli = os.environ.get("SYLVA_CLI", "build/bin/sylva")
        subprocess.run([cli, "synth", "--count", "1", "--out", tmp, "-q"], check=True)
        img = sylva.read_image([f"{tmp}/good_001_rgb.png", f"{tmp}/good_001_nir.png"], "rgb+nir")
    # 640 x 480 by nearest sampling of the rows / columns (no resampling library in Python needed).
    rows = np.linspace(0, img.shape[0] - 1, 480).astype(int)
    cols = np.linspace(0, img.shape[1] - 1, 640).astype(int)
    bands = {b: img.band(b)[np.ix_(rows, cols)] for b in img.bands}
    return sylva.MultispectralImage.from_arrays(**bands, max=img.max)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("image", nargs="?")
    ap.add_argument("layout", nargs="?", default="cwfid")
    ap.add_argument("--spec", default="spreading")
    ap.add_argument("--repeat", type=int, default=30)
    a = ap.parse_args()
    img = load(a.image, a.layout)
    det = sylva.detector(a.spec)
    det.detect(img)  # warm-up: first-call allocations, thread pool start
    py_ms, cpp_ms = [], []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        r = det.detect(img)
        py_ms.append((time.perf_counter() - t0) * 1000.0)
        cpp_ms.append(r["milliseconds"])
    py, cpp = statistics.median(py_ms), statistics.median(cpp_ms)
    print(json.dumps({"spec": det.name, "width": 640, "height": 480, "repeat": a.repeat,
                      "python_median_ms": round(py, 3), "cpp_median_ms": round(cpp, 3),
                      "overhead_ratio": round(py / cpp, 4), "overhead_ms": round(py - cpp, 3)}))


if __name__ == "__main__":
    main()
