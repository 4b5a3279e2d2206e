#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""`render-bench peer` on a tiny volume (the built-in supernova at 32^3, a 64x48
frame, one timed render): the run must succeed, write volraysrc's image, each
VTK mapper's and the side-by-side PNG at the right sizes, and the images must
show the same thing - each VTK image about as much of the volume as
volraysrc's (share of non-background pixels within 0.05) and close to it
(PSNR >= 30 dB for the GPU mapper, >= 25 dB for the fixed-point mapper; 43 and
35 dB measured with Mesa 22.3 and VTK 9.1).  Skipped (77) where render-bench
says VTK (python3-vtk9) or xvfb-run is missing; tools/deps.sh installs both.
Times are not checked.

  check_render_peer.py RENDER_BENCH WORK_DIR
"""
import json
import os
import shutil
import struct
import subprocess
import sys

MIN_PSNR = {"gpu": 30.0, "fixed": 25.0}
W, H = 64, 48


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise AssertionError(f"{path} is not a PNG")
    return struct.unpack(">II", head[16:24])


def main():
    bench, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    result = os.path.join(work, "peer.json")
    cmd = [bench, "peer", "--volumes", "supernova", "--volume-size", "32", "--sizes", f"{W}x{H}", "--tfs", "sparse",
           "--repeat", "1", "--warmup", "0", "--out-dir", work, "--json", result]
    p = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(p.stdout)
    sys.stderr.write(p.stderr)
    if p.returncode == 77:
        print("skipped: render-bench peer has no VTK or no display (tools/deps.sh installs python3-vtk9, xvfb)")
        return 77
    assert p.returncode == 0, f"render-bench peer exited {p.returncode}"
    with open(result) as f:
        doc = json.load(f)
    (case,) = doc["cases"]
    assert case["refine_s"] > 0 and case["direct_s"] > 0, case
    assert case["nonblank"] > 0.05, f"volraysrc's image is nearly empty: {case['nonblank']}"
    prefix = os.path.join(work, f"supernova-sparse-{W}x{H}")
    assert png_size(prefix + "-volraysrc.png") == (W, H)
    peers = {r["mapper"]: r for r in case["peers"]}
    assert sorted(peers) == ["fixed", "gpu"], peers
    for name, r in peers.items():
        assert png_size(f"{prefix}-{name}.png") == (W, H), name
        assert r["seconds"] > 0, r
        assert abs(r["nonblank"] - case["nonblank"]) <= 0.05, f"{name} shows {r['nonblank']}, volraysrc {case['nonblank']}"
        assert r["psnr"] >= MIN_PSNR[name], f"{name}: PSNR {r['psnr']} dB against volraysrc's image"
    assert png_size(prefix + "-side.png") == (3 * W + 2 * 4, H)
    print("render-bench peer: images produced and alike:",
          ", ".join(f"{n} {r['psnr']:.1f} dB" for n, r in sorted(peers.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
