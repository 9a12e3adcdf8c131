"""The peer for the flattening benches: libigl's ARAP parameterisation of the same patches.

`python3 benches/peers/libigl_arap.py DIR` reads every `DIR/*.obj` (patches written by
`cargo run --release --example flatten_peer -- DIR`) and times, per patch, what libigl's
tutorial 503 does: the boundary mapped to a circle, a harmonic start, then ARAP with dynamic
regularisation and 100 iterations (arap_precomputation and arap_solve). Prints one line per
patch: file, vertices, the median milliseconds of the whole, and of the ARAP part alone.
Needs `pip install libigl` (its Python bindings wrap the C++ library). Not run by CI.
"""

import pathlib
import statistics
import sys
import time

import igl
import numpy as np


def arap(v, f):
    """libigl's ARAP parameterisation as in its tutorial; returns (uv, seconds of the ARAP part)."""
    bnd = igl.boundary_loop(f)
    bnd_uv = igl.map_vertices_to_circle(v, bnd)
    start = igl.harmonic(v, f, bnd, bnd_uv, 1)
    began = time.perf_counter()
    data = igl.ARAPData()
    # As the tutorial: dynamic regularisation instead of held vertices, 100 iterations.
    data.with_dynamics = True
    data.max_iter = 100
    igl.arap_precomputation(v, f, 2, np.zeros(0, dtype=np.int32), data)
    uv = igl.arap_solve(np.zeros((0, 2)), data, start)
    return uv, time.perf_counter() - began


def main():
    folder = pathlib.Path(sys.argv[1])
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    for path in sorted(folder.glob("*.obj")):
        v, _, _, f, _, _ = igl.readOBJ(str(path))
        v = np.ascontiguousarray(v, dtype=np.float64)
        f = np.ascontiguousarray(f, dtype=np.int64)
        whole, part = [], []
        for _ in range(runs):
            began = time.perf_counter()
            _, arap_seconds = arap(v, f)
            whole.append(time.perf_counter() - began)
            part.append(arap_seconds)
        print(
            f"{path.name} {len(v)} vertices: libigl ARAP {statistics.median(whole) * 1000:.2f} ms "
            f"(ARAP part {statistics.median(part) * 1000:.2f} ms)"
        )


if __name__ == "__main__":
    main()
