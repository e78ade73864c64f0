#!/usr/bin/env python3
"""Renders printed parts (binary STL, as `--max-print` writes them: on the bed, cut face
down) side by side into one PNG, with the z-buffer rasteriser of render_diffuser.py. A
negative elevation looks from below, at the face that lies on the bed. Needs numpy and
matplotlib (pip install numpy matplotlib).

    python3 docs/render_parts.py OUT.png PART.stl@ELEV,AZIM=TITLE ...
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from render_diffuser import read_stl, render, save_row  # noqa: E402


def main():
    dst, specs = sys.argv[1], sys.argv[2:]
    tiles = []
    for spec in specs:
        path_view, _, title = spec.partition("=")
        path, _, view = path_view.partition("@")
        elev, azim = (float(v) for v in (view or "30,-60").split(","))
        tiles.append((render(read_stl(path), (520, 520), elev, azim), title or os.path.basename(path)))
    save_row(dst, tiles, (4.6 * len(tiles), 4.9))


if __name__ == "__main__":
    main()
