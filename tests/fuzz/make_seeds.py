#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz harnesses (tests/fuzz/corpus/<harness>/): a few small,
valid inputs each, in the input formats the harnesses' comments describe. Run it again after
changing a format; the corpora are committed."""
import gzip
import json
import os
import shutil
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
MAGIC, VERSION = 0x54534342, 3


def frames(*fs):
    return b"".join(struct.pack("<H", len(f)) + f for f in fs)


def header(kind, body=b""):
    return struct.pack("<IHH", MAGIC, VERSION, kind) + body


def rect(x, y, w, h):
    return struct.pack("<iiii", x, y, w, h)


def ranges(rs):
    return b"".join(struct.pack("<ddB", lo, hi, flags) for lo, hi, flags in rs)


def histogram(h):
    lo, hi, counts = h
    return struct.pack("<dd", lo, hi) + struct.pack("<256Q", *counts)


def survey_result(id_, window, rs, hist=None, levels=None):
    """levels: each pyramid level's ranges (contract §13), level 1 first, in the third frame."""
    lo, hi = window if window else (0.0, 0.0)
    body = struct.pack("<IBBBddIB", id_, int(window is not None), int(rs is not None), int(hist is not None), lo, hi,
                       len(rs) if rs else 0, len(levels) if levels else 0)
    level_bytes = b"".join(ranges(level) for level in levels) if levels else b""
    return header(11, body), ranges(rs) if rs else b"", histogram(hist) if hist else b"", level_bytes


def protocol():
    hello = header(1, struct.pack("<BHHIB", 1, 8, 2, 4242, 8) + b"lavapipe")
    # A job: frame, brick, attempt, has_alpha, inline_voxels, rect, then its run (contract §5.2):
    # u8 axis, u16 length, u64 skip mask.
    job = header(4, struct.pack("<IIHBB", 3, 7, 1, 1, 0) + rect(0, 0, 2, 2) + struct.pack("<BHQ", 0, 1, 0))
    run_job = header(4, struct.pack("<IIHBB", 3, 7, 1, 0, 0) + rect(0, 0, 2, 2) + struct.pack("<BHQ", 2, 4, 0b0100))
    tile = header(5, struct.pack("<IIHBB", 3, 7, 1, 0, 0) + rect(0, 0, 2, 2) +
                  struct.pack("<QIIIQHH", 1000, 250, 30, 20, 4096, 2, 1))
    sr = survey_result(1, (0.0, 255.0), [(0.0, 10.0, 0), (float("inf"), float("-inf"), 1)])
    return {
        "hello": b"\x01" + frames(hello),
        "scene": b"\x00" + frames(header(2, struct.pack("<I", 3)), b'{"volume": {}}', b'{"data": "shared"}'),
        "scene_ready": b"\x01" + frames(header(3, struct.pack("<I", 3))),
        "job_alpha": b"\x00" + frames(job, struct.pack("<4f", 0, 0.5, 1, 0)),
        "job_run": b"\x00" + frames(run_job),
        "tile": b"\x01" + frames(tile, struct.pack("<16f", *([0.25] * 16))),
        "heartbeat": b"\x00" + frames(header(6)),
        "cancel": b"\x00" + frames(header(7, struct.pack("<IIH", 3, 7, 1))),
        "bye": b"\x01" + frames(header(8)),
        "failed": b"\x01" + frames(header(9, struct.pack("<IIH", 1, 0xFFFFFFFE, 0)), b"cannot read the volume"),
        "survey": b"\x00" + frames(header(10, struct.pack("<IBBBB", 1, 1, 1, 1, 2)), b'{"volume": {}}'),
        "survey_result": b"\x01" + frames(*sr),
    }


def survey():
    # bits 0-1: want window / ranges; bits 2-3: brick size 2 << n of a 17^3 volume (16 cells); bit 4: histogram;
    # bit 5: level ranges.
    def brick_count(n):
        return (16 // (2 << n)) ** 3
    out = {}
    out["window"] = bytes([1]) + frames(*survey_result(1, (0.0, 255.0), None))
    rs = [(0.0, 1.0, 0)] * (brick_count(3) - 0)
    out["ranges_b16"] = bytes([2 | (3 << 2)]) + frames(*survey_result(1, None, rs))
    rs = [(float(i), float(i) + 0.5, 0) for i in range(brick_count(2))]
    rs[1] = (float("inf"), float("-inf"), 3)  # empty, with both infinities
    out["both_b8"] = bytes([3 | (2 << 2)]) + frames(*survey_result(1, (-1.0, 1.0), rs))
    # bit 4: the histogram (contract §2.1), here with the ranges it must agree with.
    rs = [(0.0, 1.0, 0)] * brick_count(3)
    counts = [0] * 256
    counts[0], counts[255] = 4000, 913
    out["histogram_b16"] = bytes([2 | (3 << 2) | 16]) + frames(*survey_result(1, None, rs, (0.0, 1.0, counts)))
    out["all_b8"] = bytes([3 | (2 << 2) | 16]) + frames(
        *survey_result(1, (0.0, 1.0), [(0.0, 1.0, 0)] * brick_count(2), (0.0, 1.0, counts)))
    # bit 5: with the ranges, those of 2 pyramid levels (contract §13).
    rs = [(0.0, 1.0, 0)] * brick_count(3)
    out["levels_b16"] = bytes([2 | (3 << 2) | 32]) + frames(*survey_result(1, None, rs, None, [rs, rs]))
    return out


def scene():
    base = {
        "volume": {"procedural": "shepp-logan", "dims": [16, 16, 16], "type": "uint8"},
        "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.5, 1, 0.5, 0.2, 0.3], [1, 1, 1, 1, 1]]},
        "camera": {"projection": "perspective", "eye": [40, -30, 30], "target": [8, 8, 8], "up": [0, 0, 1], "fov_y": 30},
        "image": {"width": 64, "height": 64, "background": [0, 0, 0]},
        "render": {"step": 0.5, "tau": 0.99, "brick_size": 8, "skip_empty": True},
    }
    raw = dict(base, volume={"raw": "v.raw", "dims": [4, 4, 4], "type": "uint16", "endian": "big", "header_bytes": 16,
                             "spacing": [1, 1, 2], "origin": [0, 0, -1]})
    ortho = dict(base, camera={"projection": "orthographic", "eye": [0, 0, 50], "target": [8, 8, 8], "height": 20},
                 window=[0, 0.5], shading={"enabled": True, "shininess": 16})
    text = lambda d: json.dumps(d).encode()
    return {
        "procedural": text(base),
        "raw_file": text(raw),
        "ortho_shading": text(ortho),
        "with_sets": text(base) + b"\0render.step=0.25\0camera.eye=[1,2,3]\0volume.file=x.nii\0render.interpolation=nearest",
        "file_set": text(dict(base, volume={"file": "a.nrrd"})) + b"\0volume.spacing=[1,1,1]\0shading.enabled=true",
    }


def range_cache():
    # "@STAMP@" stands for the fixture volume's stamp (range_cache.cpp); 8 bricks.
    rs = [[i * 7.0, i * 7.0 + 100, False, False] for i in range(8)]
    return {
        "valid": json.dumps({"stamp": "@STAMP@", "ranges": rs}).encode(),
        "flags": json.dumps({"stamp": "@STAMP@", "ranges": [[1e300, -1e300, True, True]] + rs[1:]}).encode(),
        "empty_brick": json.dumps({"stamp": "@STAMP@", "ranges": [[None, None, False, True]] + rs[1:]}).encode(),
        "stale": json.dumps({"stamp": {"size": 7}, "ranges": rs}).encode(),
    }


def nifti(dims, datatype, bitpix, data, magic=b"n+1\0"):
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
    struct.pack_into("<f", h, 108, 352.0)
    struct.pack_into("<ff", h, 112, 1.0, 0.0)
    h[344:348] = magic
    return bytes(h) + b"\0" * 4 + data


def volume_header():
    # kinds: 0 .nii, 1 .nii.gz, 2 .nrrd, 3 .nhdr, 4 .mhd, 5 .mha, 6 raw
    vox8 = bytes(range(8))
    vox16 = struct.pack("<8H", *range(0, 800, 100))
    nrrd = b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: 1 1 2\nencoding: raw\n\n" + vox8
    nrrd_gz = b"NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nendian: big\nencoding: gzip\n\n" + gzip.compress(
        struct.pack(">8h", *range(-4, 4)), mtime=0)
    nhdr = b"NRRD0004\ntype: uint16\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\nbyte skip: 0\ndata file: data.raw\n"
    mhd = (b"ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementSpacing = 1 1 1\nElementType = MET_FLOAT\n"
           b"BinaryDataByteOrderMSB = False\nElementDataFile = data.raw\n")
    mha = (b"ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nCompressedData = True\n"
           b"ElementDataFile = LOCAL\n") + zlib.compress(vox8)
    raw = struct.pack("<IIIBQ", 2, 2, 2, 1 | 4, 4) + b"\0" * 4 + struct.pack(">8H", *range(8))
    return {
        "nii_uint8": b"\x00" + nifti((2, 2, 2), 2, 8, vox8),
        "nii_gz_uint16": b"\x01" + gzip.compress(nifti((2, 2, 2), 512, 16, vox16), mtime=0),
        "nrrd_raw": b"\x02" + nrrd,
        "nrrd_gzip": b"\x02" + nrrd_gz,
        "nhdr_detached": b"\x03" + nhdr + b"\n@@DATA@@\n" + vox16,
        "mhd_detached": b"\x04" + mhd + b"\n@@DATA@@\n" + struct.pack("<8f", *range(8)),
        "mha_compressed": b"\x05" + mha,
        "raw_big_endian": b"\x06" + raw,
    }


def zarr_metadata():
    def zarray(dtype, compressor, shape=(3, 2, 2), chunks=(2, 2, 2), fill=0, extra=None):
        meta = {"zarr_format": 2, "shape": list(shape), "chunks": list(chunks), "dtype": dtype, "order": "C",
                "fill_value": fill, "filters": None, "compressor": compressor}
        meta.update(extra or {})
        return json.dumps(meta).encode()
    chunk8 = bytes(range(8))
    chunk16 = struct.pack(">8H", *range(8))
    attrs = {"multiscales": [{"version": "0.4", "axes": [{"name": n, "type": "space"} for n in "zyx"],
                              "datasets": [{"path": "0", "coordinateTransformations": [
                                  {"type": "scale", "scale": [2.0, 1.0, 0.5]},
                                  {"type": "translation", "translation": [1.0, 0.0, 0.0]}]}]}]}
    return {
        "raw_u1": b"\x00" + zarray("|u1", None) + b"\n@@CHUNK@@\n" + chunk8,
        "zlib_u2_big": b"\x00" + zarray(">u2", {"id": "zlib", "level": 1}) + b"\n@@CHUNK@@\n" + zlib.compress(chunk16),
        "gzip_f4_nan_fill": b"\x00" + zarray("<f4", {"id": "gzip", "level": 1}, fill="NaN"),
        "slash_5d": b"\x00" + zarray("<i2", None, shape=(1, 1, 3, 2, 2), chunks=(1, 1, 2, 2, 2),
                                     extra={"dimension_separator": "/"}),
        "ome_group": b"\x01" + json.dumps(attrs).encode() + b"\n@@CHUNK@@\n" + zlib.compress(bytes(64)),
    }


def main():
    for name, seeds in [("protocol", protocol()), ("survey_result", survey()), ("scene", scene()),
                        ("range_cache", range_cache()), ("volume_header", volume_header()),
                        ("zarr_metadata", zarr_metadata())]:
        d = os.path.join(HERE, "corpus", name)
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        for seed, data in seeds.items():
            with open(os.path.join(d, seed), "wb") as f:
                f.write(data)


if __name__ == "__main__":
    main()
