"""Plain-Python reference of the map_server YAML + PGM rules, independent of the C++
loader it is used to check. Handles binary (P5) and ASCII (P2) 8-bit PGM only."""

import os

import numpy as np
import yaml


def read_pgm(path):
    """Returns the image as a [rows, cols] uint8 array, row 0 = top."""
    with open(path, "rb") as f:
        data = f.read()
    tokens = []
    pos = 0
    # header: magic, width, height, maxval, separated by whitespace, '#' comments allowed
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos])
    magic, w, h, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    assert maxval == 255, "reference reader handles 8-bit PGM only"
    if magic == b"P5":
        pixels = np.frombuffer(data[pos + 1:pos + 1 + w * h], dtype=np.uint8)
    elif magic == b"P2":
        pixels = np.array(data[pos:].split(), dtype=np.int64).astype(np.uint8)
    else:
        raise ValueError(f"not a PGM: {path}")
    return pixels.reshape(h, w)


def expected_grid(yaml_path):
    """(metadata dict, [height, width] int8 cells with row 0 at the bottom)."""
    with open(yaml_path) as f:
        meta = yaml.safe_load(f)
    image = meta["image"]
    if not os.path.isabs(image):
        image = os.path.join(os.path.dirname(yaml_path), image)
    img = read_pgm(image).astype(np.float64)
    if int(meta["negate"]):
        img = 255.0 - img
    p = (255.0 - img) / 255.0
    cells = np.full(img.shape, -1, dtype=np.int8)
    cells[p > meta["occupied_thresh"]] = 100
    cells[p < meta["free_thresh"]] = 0
    assert meta.get("mode", "trinary") == "trinary", "reference covers trinary mode only"
    return meta, cells[::-1].copy()
