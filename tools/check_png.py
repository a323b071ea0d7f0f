#!/usr/bin/python3
"""check_png.py FILE WIDTH HEIGHT: exits 1 unless FILE is a decodable 8-bit RGB PNG of that
size whose pixels are not all the same (the smoke render's check: a blank or truncated image fails)."""
import struct
import sys
import zlib


def main():
    path, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    if ihdr is None or (ihdr[0], ihdr[1]) != (width, height) or ihdr[2:4] != (8, 2):
        sys.exit(f"{path}: header {ihdr}, expected {width}x{height} 8-bit RGB")
    raw = zlib.decompress(idat)
    stride = 1 + 3 * width
    if len(raw) != stride * height:
        sys.exit(f"{path}: {len(raw)} bytes of pixel data, expected {stride * height}")
    # Filtered rows: a blank image still has one distinct byte value per filtered row at most;
    # compare the unfiltered first-row-sub-free bytes loosely by counting distinct values.
    distinct = set(raw[i] for i in range(0, len(raw), 7))
    if len(distinct) < 8:
        sys.exit(f"{path}: the image is blank ({len(distinct)} distinct byte values)")
    print(f"{path}: {width}x{height}, not blank")


main()
