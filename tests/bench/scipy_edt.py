#!/usr/bin/env python3
"""Times scipy.ndimage.distance_transform_edt on a raw uint8 volume (x fastest), the peer of the
K10 EDT benchmark. Usage: scipy_edt.py FILE.raw X Y Z SX SY SZ [REPEATS]. Prints one JSON line."""
import json
import sys
import time

import numpy as np
from scipy import ndimage

path, x, y, z = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
spacing = [float(s) for s in sys.argv[5:8]]
repeats = int(sys.argv[8]) if len(sys.argv) > 8 else 1
volume = np.fromfile(path, dtype=np.uint8).reshape((z, y, x))
# Pad with background so the border counts as background, as in K10.
volume = np.pad(volume, 1)
best = float("inf")
for _ in range(repeats):
    start = time.perf_counter()
    ndimage.distance_transform_edt(volume, sampling=(spacing[2], spacing[1], spacing[0]))
    best = min(best, time.perf_counter() - start)
print(json.dumps({"scipy_edt_ms": best * 1000.0, "voxels": x * y * z}))
