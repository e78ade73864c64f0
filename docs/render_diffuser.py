#!/usr/bin/env python3
"""Renders a pcbend diffuser STL (binary) to a PNG with a small z-buffer rasteriser: the
whole part at an angle, and a close-up of the housings around one hinge strip. Needs numpy
and matplotlib (pip install numpy matplotlib; matplotlib only writes the PNG).

    python3 docs/render_diffuser.py out/ico-diffuser.stl docs/diffuser-preview.png
"""

import struct
import sys

import numpy as np


def read_stl(path):
    data = open(path, "rb").read()
    (n,) = struct.unpack_from("<I", data, 80)
    rec = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    return np.frombuffer(data, dtype=rec, count=n, offset=84)["v"].astype(np.float64)


def without_lids(tris):
    """Drops every lid (an upward face at the top with the same triangle facing down below
    it, at the lid's underside), so the cavities and walls show from above."""
    z = tris[:, :, 2]
    top = z.max()
    flat = np.ptp(z, axis=1) < 1e-6
    nz = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])[:, 2]
    key = [tuple(sorted(map(tuple, np.round(t[:, :2], 5)))) for t in tris]
    under = {key[i] for i in np.nonzero(flat & (nz < 0) & (z[:, 0] < top - 1e-6) & (z[:, 0] > 0.7))[0]}
    drop = np.array([
        flat[i] and key[i] in under and (abs(z[i, 0] - top) < 1e-6 or z[i, 0] < top)
        for i in range(len(tris))
    ])
    return tris[~drop]


def view_matrix(azim):
    """Turns the part `azim` degrees about z (the camera then tilts down by the elevation)."""
    a = np.radians(azim)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def render(tris, size, elev, azim, window=None, light=(-0.4, -0.5, 0.77)):
    """Orthographic render; `window` = (cx, cy, half) in part coordinates crops the view."""
    w, h = size
    nrm = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True) + 1e-30
    li = np.array(light) / np.linalg.norm(light)
    lam = 0.30 + 0.70 * np.clip(nrm @ li, 0, 1)
    ztop = tris[:, :, 2].max()
    lid = (np.abs(tris[:, :, 2] - ztop).max(axis=1) < 1e-4) & (nrm[:, 2] > 0.99)
    base = np.where(lid[:, None], [1.0, 0.90, 0.70], [0.86, 0.87, 0.90])
    col = np.clip(base * lam[:, None], 0, 1)

    m = view_matrix(azim)
    # tilt: elev 90 looks straight down, 0 from the side (from -y)
    p = tris @ m.T
    t = np.radians(90 - elev)
    y = p[..., 1] * np.cos(t) + p[..., 2] * np.sin(t)
    d = -p[..., 1] * np.sin(t) + p[..., 2] * np.cos(t)  # towards the viewer
    x = p[..., 0]
    if window is not None:
        q = np.array([[window[0], window[1], 0.0]]) @ m.T
        x0, y0 = q[0, 0], q[0, 1] * np.cos(t) + q[0, 2] * np.sin(t)
        span = window[2]
    else:
        x0, y0 = (x.min() + x.max()) / 2, (y.min() + y.max()) / 2
        span = max(x.max() - x.min(), (y.max() - y.min()) * w / h) / 2 * 1.04
    s = (w / 2) / span
    sx = (x - x0) * s + w / 2
    sy = h / 2 - (y - y0) * s
    img = np.ones((h, w, 3))
    zbuf = np.full((h, w), -np.inf)
    for i in range(len(tris)):
        X, Y, D = sx[i], sy[i], d[i]
        xa, xb = int(max(np.floor(X.min()), 0)), int(min(np.ceil(X.max()), w - 1))
        ya, yb = int(max(np.floor(Y.min()), 0)), int(min(np.ceil(Y.max()), h - 1))
        if xa > xb or ya > yb:
            continue
        den = (Y[1] - Y[2]) * (X[0] - X[2]) + (X[2] - X[1]) * (Y[0] - Y[2])
        if abs(den) < 1e-12:
            continue
        gx, gy = np.meshgrid(np.arange(xa, xb + 1) + 0.5, np.arange(ya, yb + 1) + 0.5)
        l0 = ((Y[1] - Y[2]) * (gx - X[2]) + (X[2] - X[1]) * (gy - Y[2])) / den
        l1 = ((Y[2] - Y[0]) * (gx - X[2]) + (X[0] - X[2]) * (gy - Y[2])) / den
        l2 = 1 - l0 - l1
        inside = (l0 >= -1e-9) & (l1 >= -1e-9) & (l2 >= -1e-9)
        if not inside.any():
            continue
        z = l0 * D[0] + l1 * D[1] + l2 * D[2]
        sub = zbuf[ya : yb + 1, xa : xb + 1]
        win = inside & (z > sub)
        sub[win] = z[win]
        img[ya : yb + 1, xa : xb + 1][win] = col[i]
    # dark outlines where depth jumps (silhouettes and steps)
    zb = np.where(np.isfinite(zbuf), zbuf, zbuf[np.isfinite(zbuf)].min() - 10 if np.isfinite(zbuf).any() else 0)
    jump = np.zeros((h, w), bool)
    thr = 0.15 if window is not None else 0.4
    jump[1:, :] |= np.abs(np.diff(zb, axis=0)) > thr
    jump[:, 1:] |= np.abs(np.diff(zb, axis=1)) > thr
    img[jump] *= 0.45
    return img


def main():
    src, dst = sys.argv[1], sys.argv[2]
    tris = read_stl(src)
    whole = render(tris, (760, 620), 50, -25)
    # close-up: the strip nearest the part's centre (strips are the 0.4 mm-high tops)
    tops = tris[:, :, 2].max(axis=1)
    strip = tris[(np.abs(tops - 0.4) < 1e-3) & (np.abs(tris[:, :, 2].min(axis=1) - 0.4) < 1e-3)]
    centre = tris.reshape(-1, 3).mean(axis=0)
    if len(strip):
        c = strip.mean(axis=1)
        k = np.argmin(np.linalg.norm(c[:, :2] - centre[:2], axis=1))
        cx, cy = c[k, 0], c[k, 1]
    else:
        cx, cy = centre[0], centre[1]
    close = render(without_lids(tris), (620, 620), 50, -25, window=(cx, cy, 13.0))
    save_row(
        dst,
        [
            (whole, "the whole part, as printed (plates, folding strips, housings)"),
            (close, "close-up with the lids cut away: a cavity over every module, a hinge strip"),
        ],
        (13.8, 6.6),
    )


def save_row(dst, tiles, figsize):
    """Writes the rendered `(image, title)` tiles side by side (widths as the images')."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    widths = [im.shape[1] for im, _ in tiles]
    fig, axs = plt.subplots(1, len(tiles), figsize=figsize, dpi=90, gridspec_kw={"width_ratios": widths})
    for ax, (im, title) in zip(axs if len(tiles) > 1 else [axs], tiles):
        ax.imshow(im, interpolation="lanczos")
        ax.set_title(title, fontsize=10)
        ax.set_axis_off()
    fig.tight_layout(pad=1.5)
    fig.savefig(dst)


if __name__ == "__main__":
    main()
