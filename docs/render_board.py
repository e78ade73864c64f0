#!/usr/bin/env python3
"""Draws pcbend boards (.kicad_pcb as pcbend writes them) seen from the LED side, side by
side in one PNG: the board's outline (Edge.Cuts lines and arcs, hinge slots as holes), the
filled zones, tracks and vias of both copper layers, the footprints' pads and the front
silkscreen. No KiCad needed; needs matplotlib (pip install matplotlib).

    python3 docs/render_board.py OUT.png BOARD.kicad_pcb[=TITLE] ...

draws each board in a panel of its own, titled TITLE (default: the file name). The README's
docs/board-render.png is drawn from the two goldens with the command in docs/testing.md.
"""

import math
import sys
import textwrap


def parse(text):
    """The s-expression as nested lists of strings (quoted strings unquoted)."""
    stack, cur, i, n = [], [], 0, len(text)
    while i < n:
        c = text[i]
        if c == "(":
            stack.append(cur)
            cur = []
            i += 1
        elif c == ")":
            done = cur
            cur = stack.pop()
            cur.append(done)
            i += 1
        elif c == '"':
            j = i + 1
            buf = []
            while text[j] != '"':
                if text[j] == "\\":
                    j += 1
                buf.append(text[j])
                j += 1
            cur.append("".join(buf))
            i = j + 1
        elif c.isspace():
            i += 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in '()"':
                j += 1
            cur.append(text[i:j])
            i = j
    return cur[0]


def child(node, name):
    for x in node:
        if isinstance(x, list) and x and x[0] == name:
            return x
    return None


def children(node, name):
    return [x for x in node if isinstance(x, list) and x and x[0] == name]


def xy(node):
    return (float(node[1]), float(node[2]))


def layer(node):
    lay = child(node, "layer")
    return lay[1] if lay else None


def arc_points(a, m, b, steps=24):
    """Points of the circle arc from a through m to b."""
    (ax, ay), (mx, my), (bx, by) = a, m, b
    d = 2 * (ax * (my - by) + mx * (by - ay) + bx * (ay - my))
    if abs(d) < 1e-12:
        return [a, b]
    ux = ((ax**2 + ay**2) * (my - by) + (mx**2 + my**2) * (by - ay) + (bx**2 + by**2) * (ay - my)) / d
    uy = ((ax**2 + ay**2) * (bx - mx) + (mx**2 + my**2) * (ax - bx) + (bx**2 + by**2) * (mx - ax)) / d
    r = math.hypot(ax - ux, ay - uy)
    t0, tm, t1 = (math.atan2(p[1] - uy, p[0] - ux) for p in (a, m, b))

    def ccw(s, e):
        return (e - s) % (2 * math.pi)

    sweep = ccw(t0, t1)
    if ccw(t0, tm) > sweep:  # the mid point is on the other way round
        sweep -= 2 * math.pi
    inner = [(ux + r * math.cos(t0 + sweep * k / steps), uy + r * math.sin(t0 + sweep * k / steps)) for k in range(1, steps)]
    return [a] + inner + [b]


def loops(pieces):
    """Chains Edge.Cuts pieces (point lists) into closed loops. pcbend writes each contour's
    pieces one after the other, so a loop runs on until it is back at its start (an outline
    may touch itself at a vertex, so end points alone do not say which piece comes next)."""
    same = lambda p, q: abs(p[0] - q[0]) < 1e-5 and abs(p[1] - q[1]) < 1e-5
    out, loop = [], []
    for pts in pieces:
        if loop and not same(loop[-1], pts[0]) and same(loop[-1], pts[-1]):
            pts = pts[::-1]
        if loop and not same(loop[-1], pts[0]):
            out.append(loop)  # not closed: keep what there is
            loop = []
        loop = loop + list(pts[1:] if loop else pts)
        if len(loop) > 2 and same(loop[-1], loop[0]):
            out.append(loop[:-1])
            loop = []
    if loop:
        out.append(loop)
    return out


def area(loop):
    return sum(loop[i][0] * loop[i - 1][1] - loop[i - 1][0] * loop[i][1] for i in range(len(loop))) / 2


def inside(p, loop):
    x, y = p
    hit = False
    for i in range(len(loop)):
        (x1, y1), (x2, y2) = loop[i - 1], loop[i]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            hit = not hit
    return hit


def rot(px, py, deg):
    """KiCad's rotation of a footprint-local point (y down, positive angles counter-clockwise on screen)."""
    a = math.radians(deg)
    return (px * math.cos(a) + py * math.sin(a), -px * math.sin(a) + py * math.cos(a))


def board_items(path):
    b = parse(open(path, encoding="utf-8").read())
    edge, zones, tracks, vias, pads, silk = [], [], [], [], [], []
    for it in b:
        if not isinstance(it, list):
            continue
        kind = it[0]
        if kind in ("gr_line", "gr_arc") and layer(it) == "Edge.Cuts":
            a, e = xy(child(it, "start")), xy(child(it, "end"))
            edge.append(arc_points(a, xy(child(it, "mid")), e) if kind == "gr_arc" else [a, e])
        elif kind in ("segment", "arc"):
            a, e = xy(child(it, "start")), xy(child(it, "end"))
            pts = arc_points(a, xy(child(it, "mid")), e) if kind == "arc" else [a, e]
            tracks.append((layer(it), float(child(it, "width")[1]), pts))
        elif kind == "via":
            vias.append((xy(child(it, "at")), float(child(it, "size")[1]), float(child(it, "drill")[1])))
        elif kind == "zone":
            for fp in children(it, "filled_polygon"):
                pts = [xy(p) for p in child(fp, "pts") if isinstance(p, list) and p[0] == "xy"]
                zones.append((layer(fp), pts))
        elif kind == "footprint":
            at = child(it, "at")
            fx, fy = float(at[1]), float(at[2])
            fa = float(at[3]) if len(at) > 3 else 0.0
            place = lambda p: tuple(map(sum, zip((fx, fy), rot(p[0], p[1], fa))))
            for pad in children(it, "pad"):
                pat = child(pad, "at")
                px, py = place((float(pat[1]), float(pat[2])))
                pa = float(pat[3]) if len(pat) > 3 else 0.0  # absolute, as KiCad stores it
                w, h = map(float, child(pad, "size")[1:3])
                drill = child(pad, "drill")
                pads.append(((px, py), pa, w, h, pad[3], float(drill[1]) if drill else 0.0))
            for ln in children(it, "fp_line"):
                if layer(ln) == "F.SilkS":
                    silk.append([place(xy(child(ln, "start"))), place(xy(child(ln, "end")))])
    return edge, zones, tracks, vias, pads, silk


def draw(ax, path, title):
    from matplotlib.patches import Circle, PathPatch, Polygon
    from matplotlib.path import Path

    edge, zones, tracks, vias, pads, silk = board_items(path)
    # the board: every outline filled, hinge slots (loops inside another) cut out
    ls = loops(edge)
    verts, codes = [], []
    for lp in ls:
        hole = any(o is not lp and inside(lp[0], o) for o in ls)
        if (area(lp) > 0) == hole:
            lp = lp[::-1]
        verts += lp + [lp[0]]
        codes += [Path.MOVETO] + [Path.LINETO] * (len(lp) - 1) + [Path.CLOSEPOLY]
    board = Path(verts, codes)
    ax.add_patch(PathPatch(board, facecolor="#1f5e3a", edgecolor="#e8e0a0", lw=0.6, zorder=1))
    copper = {"F.Cu": "#c98a3c", "B.Cu": "#4f7d9a"}
    for lay, pts in zones:
        if lay == "F.Cu":
            ax.add_patch(Polygon(pts, closed=True, facecolor="#2f7a4c", edgecolor="none", zorder=2))
    for lay, w, pts in sorted(tracks, key=lambda t: t[0] != "B.Cu"):
        xs, ys = zip(*pts)
        ax.plot(xs, ys, color=copper.get(lay, "#888"), lw=w, solid_capstyle="round", zorder=3 if lay == "B.Cu" else 4)
    for lp in silk:
        xs, ys = zip(*lp)
        ax.plot(xs, ys, color="#f4f4f0", lw=0.12, zorder=5)
    for (x, y), a, w, h, shape, drill in pads:
        c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
        corners = [(x + dx * c + dy * s, y - dx * s + dy * c) for dx, dy in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))]
        if shape in ("circle", "oval") and abs(w - h) < 1e-9:
            ax.add_patch(Circle((x, y), w / 2, facecolor="#e0b050", edgecolor="none", zorder=6))
        else:
            ax.add_patch(Polygon(corners, closed=True, facecolor="#e0b050", edgecolor="none", zorder=6))
        if drill:
            ax.add_patch(Circle((x, y), drill / 2, facecolor="white", edgecolor="none", zorder=7))
    for (x, y), size, drill in vias:
        ax.add_patch(Circle((x, y), size / 2, facecolor="#c98a3c", edgecolor="none", zorder=6))
        ax.add_patch(Circle((x, y), drill / 2, facecolor="white", edgecolor="none", zorder=7))
    xs = [p[0] for p in verts]
    ys = [p[1] for p in verts]
    pad = 2.0
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(max(ys) + pad, min(ys) - pad)  # KiCad's y points down
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(textwrap.fill(title, 48), fontsize=10)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    dst, boards = sys.argv[1], sys.argv[2:]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    specs = [(b.split("=", 1) + [b.rsplit("/", 1)[-1]])[:2] for b in boards]
    spans = []
    for path, _ in specs:
        edge = board_items(path)[0]
        pts = [p for piece in edge for p in piece]
        spans.append(max(p[0] for p in pts) - min(p[0] for p in pts))
    fig, axs = plt.subplots(1, len(specs), figsize=(6.5 * len(specs), 5.6), dpi=110, gridspec_kw={"width_ratios": spans})
    if len(specs) == 1:
        axs = [axs]
    for ax, (path, title) in zip(axs, specs):
        draw(ax, path, title)
    fig.tight_layout(pad=1.0)
    fig.savefig(dst, facecolor="white")


if __name__ == "__main__":
    main()
