#!/usr/bin/env python3
"""Share of pixels on which two silhouette masks agree (binary PGM/PPM, threshold at 128).
Usage: render_mask_compare.py A.pgm B.ppm MIN_PERCENT  -> exit 1 when below MIN_PERCENT."""
import sys


def read_pnm(path):
    data = open(path, "rb").read()
    tokens, i = [], 0
    while len(tokens) < 4:
        while data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            while data[i:i + 1] != b"\n":
                i += 1
            continue
        j = i
        while not data[j:j + 1].isspace():
            j += 1
        tokens.append(data[i:j])
        i = j
    i += 1  # the single whitespace after maxval
    magic, w, h = tokens[0], int(tokens[1]), int(tokens[2])
    if magic not in (b"P5", b"P6") or int(tokens[3]) > 255:
        sys.exit(f"{path}: not an 8-bit binary PGM/PPM")
    ch = 3 if magic == b"P6" else 1
    px = data[i:i + w * h * ch]
    if len(px) != w * h * ch:
        sys.exit(f"{path}: truncated")
    return w, h, [px[k * ch] >= 128 for k in range(w * h)]


def main():
    wa, ha, a = read_pnm(sys.argv[1])
    wb, hb, b = read_pnm(sys.argv[2])
    if (wa, ha) != (wb, hb):
        sys.exit(f"size mismatch {wa}x{ha} vs {wb}x{hb}")
    diff = sum(1 for x, y in zip(a, b) if x != y)
    pct = 100.0 * (1 - diff / len(a))
    print(f"agreement {pct:.3f}% ({diff} of {len(a)} pixels differ; object {sum(a)} vs {sum(b)})")
    if sum(a) == 0 or sum(a) == len(a):
        sys.exit("mask is empty or full: the comparison would prove nothing")
    sys.exit(0 if pct >= float(sys.argv[3]) else 1)


main()
