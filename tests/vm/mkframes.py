#!/usr/bin/env python3
"""Writes the ground test's frame disk: the 8-bit frames back to back, a
raw Y8 stream as v4l2-ctl --stream-to writes a GREY capture (what
hal/linux/test/vivid_feeder.cpp plays into vivid in the VM and aarvis-replay
--raw plays on the host). Prints "WIDTH HEIGHT".

  mkframes.py SCENARIO_DIR OUT FIRST COUNT

Frames FIRST .. FIRST+COUNT-1 of SCENARIO_DIR/frames/NNNNNN.pgm (P5, maxval 255).
"""
import os
import sys


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1  # the single whitespace after maxval
    if fields[0] != b"P5" or int(fields[3]) != 255:
        sys.exit(f"mkframes: {path}: not an 8-bit P5 PGM")
    w, h = int(fields[1]), int(fields[2])
    pixels = data[pos:pos + w * h]
    if len(pixels) != w * h:
        sys.exit(f"mkframes: {path}: truncated ({len(pixels)} of {w * h} bytes)")
    return w, h, pixels


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    scen, out, first, count = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    size = None
    tmp = out + ".tmp"
    with open(tmp, "wb") as o:
        for k in range(first, first + count):
            path = os.path.join(scen, "frames", f"{k:06d}.pgm")
            if not os.path.exists(path):
                sys.exit(f"mkframes: {path} missing (scenario shorter than {first + count} frames)")
            w, h, px = read_pgm(path)
            if size is None:
                size = (w, h)
            elif size != (w, h):
                sys.exit(f"mkframes: {path}: {w}x{h}, the first frame is {size[0]}x{size[1]}")
            o.write(px)
    os.replace(tmp, out)
    print(size[0], size[1])


if __name__ == "__main__":
    main()
