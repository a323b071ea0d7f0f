#!/usr/bin/python3
"""formats.py [--size N] [--frames F] [--runs R] [--agents POOL] [--brick B] [--keep DIR]

Issue #14's format benchmark: one volume stored as raw, gzip NIfTI, OME-Zarr (blosc) and
chunked HDF5 (gzip), each written by an independent tool (numpy, nibabel, zarr + numcodecs,
h5py), rendered by `brickcast render --agents POOL --frames F` with the same scene. Per format
and run: the time to the first frame (the command's start to its first frame's end: header,
range survey, decoded copy where the format has one, agent start-up, the frame), the steady
frame time (median of the later frames), the peak RSS of the largest process, and whether the
image equals raw's bit for bit. Cold runs start with an empty cache folder (no brick ranges,
no decoded copy); the warm run after them keeps it. Then the same for the LOD study
(render.lod_max_level 0 against 3 on the raw copy, in process: time, samples, voxels read).

tools/bench/formats.sh installs the writers' Debian packages and runs this.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.environ.get("BRICKCAST", os.path.join(HERE, "..", "..", "build", "brickcast"))

# Kak and Slaney's 3-D Shepp-Logan head: (value, centre, semi-axes, rotation about z in degrees).
ELLIPSOIDS = [
    (1.0, (0, 0, 0), (0.69, 0.92, 0.81), 0),
    (-0.8, (0, -0.0184, 0), (0.6624, 0.874, 0.78), 0),
    (-0.2, (0.22, 0, 0), (0.11, 0.31, 0.22), -18),
    (-0.2, (-0.22, 0, 0), (0.16, 0.41, 0.28), 18),
    (0.1, (0, 0.35, -0.15), (0.21, 0.25, 0.41), 0),
    (0.1, (0, 0.1, 0.25), (0.046, 0.046, 0.05), 0),
    (0.1, (0, -0.1, 0.25), (0.046, 0.046, 0.05), 0),
    (0.1, (-0.08, -0.605, 0), (0.046, 0.023, 0.05), 0),
    (0.1, (0, -0.605, 0), (0.023, 0.023, 0.02), 0),
    (0.1, (0.06, -0.605, 0), (0.023, 0.046, 0.02), 0),
]


def phantom(n):
    """An n^3 uint16 head, indexed [z, y, x] (C order, x fastest), with 1 % noise inside it, so
    the chunked formats compress it as they would a scan rather than a cartoon."""
    rng = np.random.default_rng(1)
    axis = (np.arange(n, dtype=np.float32) + 0.5) / n * 2 - 1
    out = np.empty((n, n, n), dtype=np.uint16)
    y, x = np.meshgrid(axis, axis, indexing="ij")
    for k in range(n):
        z = axis[k]
        v = np.zeros((n, n), dtype=np.float32)
        for value, (cx, cy, cz), (a, b, c), deg in ELLIPSOIDS:
            t = np.radians(deg)
            xr = (x - cx) * np.cos(t) + (y - cy) * np.sin(t)
            yr = -(x - cx) * np.sin(t) + (y - cy) * np.cos(t)
            v += value * (((xr / a) ** 2 + (yr / b) ** 2 + ((z - cz) / c) ** 2) <= 1)
        inside = v > 0
        v = v + inside * rng.normal(0, 0.01, v.shape).astype(np.float32)
        out[k] = np.clip(v * 30000, 0, 65535).astype(np.uint16)
    return out


def write_formats(vol, folder, brick):
    import h5py
    import nibabel
    import numcodecs
    import zarr

    n = vol.shape[0]
    files = {}
    vol.tofile(os.path.join(folder, "v.raw"))
    files["raw"] = {"raw": "v.raw", "dims": [n, n, n], "type": "uint16"}
    # nibabel indexes [x, y, z] and writes x fastest, as NIfTI stores it.
    nibabel.save(nibabel.Nifti1Image(vol.transpose(2, 1, 0), np.eye(4)), os.path.join(folder, "v.nii.gz"))
    files["nifti-gz"] = {"file": "v.nii.gz"}
    group = zarr.open_group(os.path.join(folder, "v.ome.zarr"), mode="w")
    group.create_dataset("0", data=vol, chunks=(brick,) * 3,
                         compressor=numcodecs.Blosc(cname="lz4", clevel=5, shuffle=numcodecs.Blosc.SHUFFLE))
    group.attrs["multiscales"] = [{
        "version": "0.4",
        "axes": [{"name": a, "type": "space"} for a in "zyx"],
        "datasets": [{"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [1.0, 1.0, 1.0]}]}],
    }]
    files["ome-zarr-blosc"] = {"zarr": "v.ome.zarr"}
    with h5py.File(os.path.join(folder, "v.h5"), "w") as f:
        f.create_dataset("volume", data=vol, chunks=(brick,) * 3, compression="gzip", compression_opts=4)
    files["hdf5-gzip"] = {"hdf5": "v.h5", "dataset": "/volume"}
    return files


def size_on_disk(path):
    if os.path.isfile(path):
        return os.path.getsize(path)
    return sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(path) for f in fs)


def run(cmd, cache, cwd):
    """Runs cmd with XDG_CACHE_HOME=cache; returns (wall seconds, peak RSS in MiB of the largest
    process: the command or an agent it waited for, as GNU time reports it; this process's own
    RSS, which a child forked from it inherits in its count, is kept out that way)."""
    env = dict(os.environ, XDG_CACHE_HOME=cache)
    rss_file = os.path.join(cache + "-rss.txt")
    os.makedirs(cache, exist_ok=True)
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss_file] + cmd, cwd=cwd, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"formats: {' '.join(cmd)} failed ({p.returncode}):\n{p.stderr.decode(errors='replace')[-2000:]}")
    with open(rss_file) as f:
        return wall, int(f.read().split()[-1]) / 1024


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=384, help="voxels a side (uint16)")
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--runs", type=int, default=2, help="cold runs per format")
    ap.add_argument("--agents", default="local:2:cpu")
    ap.add_argument("--brick", type=int, default=64, help="brick size, and the chunk size of Zarr and HDF5")
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--keep", help="write the files here and keep them (default: a temporary folder)")
    args = ap.parse_args()
    if args.size < 16 or args.frames < 2 or args.runs < 1:
        sys.exit("formats: --size >= 16, --frames >= 2 and --runs >= 1")

    folder = args.keep or tempfile.mkdtemp(prefix="brickcast-formats-")
    os.makedirs(folder, exist_ok=True)
    try:
        t0 = time.perf_counter()
        vol = phantom(args.size)
        files = write_formats(vol, folder, args.brick)
        print(f"{args.size}^3 uint16 ({vol.nbytes / 2**20:.0f} MiB), written in {time.perf_counter() - t0:.1f} s; "
              f"{args.agents}, {args.width}^2, {args.frames} frames a run, bricks and chunks of {args.brick}")
        del vol
        rows, images = [], {}
        for name, volume in files.items():
            scene = {"volume": volume,
                     "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.2, 0.9, 0.7, 0.5, 0.02],
                                                      [0.35, 1, 0.9, 0.8, 0.3], [1, 1, 1, 1, 0.6]]},
                     "window": [0, 40000],
                     "camera": {"view": "iso"},
                     "image": {"width": args.width, "height": args.width},
                     "render": {"brick_size": args.brick}}
            scene_file = os.path.join(folder, f"{name}.json")
            with open(scene_file, "w") as f:
                json.dump(scene, f)
            cache = os.path.join(folder, f"cache-{name}")
            for r in range(args.runs + 1):
                warm = r == args.runs
                if not warm:
                    shutil.rmtree(cache, ignore_errors=True)
                png, stats = os.path.join(folder, f"{name}.png"), os.path.join(folder, f"{name}-stats.json")
                wall, rss = run([BIN, "render", scene_file, "--agents", args.agents, "--frames", str(args.frames),
                                 "-o", png, "--stats", stats], cache, folder)
                with open(stats) as f:
                    frames = json.load(f)["frame_seconds"]
                with open(png, "rb") as f:
                    images.setdefault(name, f.read())
                rows.append((name, "warm" if warm else f"cold {r + 1}", wall - sum(frames[1:]),
                             statistics.median(frames[1:]), rss))
        print(f"\n| format | on disk | run | to first frame | steady frame | peak RSS | image == raw |")
        print("|---|---:|---|---:|---:|---:|---|")
        sizes = {"raw": "v.raw", "nifti-gz": "v.nii.gz", "ome-zarr-blosc": "v.ome.zarr", "hdf5-gzip": "v.h5"}
        for name, run_name, first, steady, rss in rows:
            same = "yes" if images[name] == images["raw"] else "NO"
            disk = size_on_disk(os.path.join(folder, sizes[name])) / 2**20
            print(f"| {name} | {disk:.1f} MiB | {run_name} | {first:.2f} s | {steady * 1000:.0f} ms | {rss:.0f} MiB | {same} |")

        # Levels of detail (contract §13) on the raw copy, in process (where LOD is implemented).
        print("\n| LOD (raw, in process, cpu) | frame | samples | voxels read |")
        print("|---|---:|---:|---:|")
        for level in (0, 3):
            stats = os.path.join(folder, f"lod{level}.json")
            cache = os.path.join(folder, "cache-raw")
            run([BIN, "render", os.path.join(folder, "raw.json"), "--renderer", "cpu", "--frames", str(args.frames),
                 "--set", f"render.lod_max_level={level}", "-o", os.path.join(folder, f"lod{level}.png"),
                 "--stats", stats], cache, folder)
            with open(stats) as f:
                s = json.load(f)
            print(f"| lod_max_level {level} | {statistics.median(s['frame_seconds'][1:]) * 1000:.0f} ms | "
                  f"{s['samples'] / 1e6:.1f} M | {s.get('voxels_read', 0) / 1e6:.1f} M |")
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
