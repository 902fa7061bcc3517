"""The three evaluation scenes of the paper as map_server maps (0.05 m cells).

Generated, not hand-drawn, so they can be regenerated and reviewed as code:
`rosrun rl2 generate_maps` (or `python3 scripts/generate_maps`) rewrites maps/*.{yaml,pgm}.
All lengths are metres in the map frame, origin at the lower-left corner.
"""

from __future__ import annotations

from typing import Callable, Dict

from rl2.sim.map_drawing import FREE, OCCUPIED, MapCanvas

WALL = 0.3  # [m] wall thickness


def corridor() -> MapCanvas:
    """A 60 m x 4 m corridor: alcoves, door recesses and pillars near both ends, and a
    20 m featureless middle stretch (where a scan matcher has little to hold on to)."""
    c = MapCanvas(64.0, 12.0)
    x0, x1, y0, y1 = 2.0, 62.0, 4.0, 8.0
    c.walls_around(x0, y0, x1, y1, WALL)
    # Side rooms at both ends, opened by doorways.
    for rx in (2.0, 56.0):
        c.walls_around(rx, 8.0 + WALL, rx + 6.0, 11.0, WALL)
        c.rect(rx + 2.0, 8.0 - 0.01, rx + 3.2, 8.0 + WALL + 0.01, FREE)  # doorway
    # Alcoves (1.2 m deep recesses) and door recesses (0.25 m) outside the middle stretch.
    for ax in (10.0, 16.0, 44.0, 50.0):
        c.rect(ax, y0 - 1.2, ax + 2.4, y0, FREE)
        c.rect(ax - WALL, y0 - 1.2 - WALL, ax + 2.4 + WALL, y0 - 1.2, OCCUPIED)
        c.rect(ax - WALL, y0 - 1.2, ax, y0, OCCUPIED)
        c.rect(ax + 2.4, y0 - 1.2, ax + 2.4 + WALL, y0, OCCUPIED)
    for dx in (13.0, 20.0, 40.0, 47.0):
        c.rect(dx, y1, dx + 1.0, y1 + 0.25, FREE)
    # Pillars half-embedded in the walls every 4 m, except along the middle stretch.
    for px in range(6, 62, 4):
        if 21 <= px <= 41:
            continue
        c.rect(px - 0.25, y0, px + 0.25, y0 + 0.35, OCCUPIED)
        c.rect(px - 0.25, y1 - 0.35, px + 0.25, y1, OCCUPIED)
    # A free-standing column pair mid-corridor at each end.
    c.circle(8.0, 6.0, 0.25)
    c.circle(56.0, 6.0, 0.25)
    return c


def supermarket() -> MapCanvas:
    """A 40 m x 30 m store: entrance, checkout lanes, shelf rows of varied length with
    end caps and a cross aisle with promotion stands, wall shelving and a produce area."""
    c = MapCanvas(42.0, 32.0)
    x0, x1, y0, y1 = 1.0, 41.0, 1.0, 31.0
    c.walls_around(x0, y0, x1, y1, WALL)
    c.rect(30.0, y0 - 0.15, 36.0, y0 + 0.01, FREE)  # closed entrance doors: a recess in the facade
    # Checkout lanes: counters 0.8 m x 3 m with 1.4 m lanes, and a packing shelf behind.
    for i in range(8):
        cx = 4.0 + i * 2.2
        c.rect(cx, 3.5, cx + 0.8, 6.5, OCCUPIED)
    c.rect(3.0, 1.0, 21.0, 1.6, OCCUPIED)  # windows / packing shelf along the front
    # Shelf rows: 1 m deep, 2.2 m aisles, broken by a 2.4 m cross aisle at y ~ 17. Real
    # stores are not perfectly regular: row lengths vary, some rows carry end-cap displays.
    for i in range(9):
        sx = 4.0 + i * 3.2
        low = 9.5 + 0.5 * (i % 3)
        high = 26.5 - 0.6 * ((2 * i) % 3)
        c.rect(sx, low, sx + 1.0, 16.0, OCCUPIED)
        c.rect(sx, 18.4, sx + 1.0, high, OCCUPIED)
        if i in (1, 4, 6):
            c.rect(sx + 0.1, low - 0.6, sx + 0.9, low, OCCUPIED)  # end cap at the front
        if i in (2, 7):
            c.rect(sx + 0.1, high, sx + 0.9, high + 0.6, OCCUPIED)  # end cap at the back
    # Promotion stands in the cross aisle.
    for px in (9.3, 25.3):
        c.rect(px - 0.4, 16.8, px + 0.4, 17.6, OCCUPIED)
    # Wall shelving along the back and the left wall.
    c.rect(x0, 29.8, x1, y1, OCCUPIED)
    c.rect(x0, 9.0, x0 + 0.8, 28.0, OCCUPIED)
    # Produce area on the right: display tables.
    for tx, ty in ((35.0, 10.0), (35.0, 14.5), (35.0, 19.0), (35.0, 23.5)):
        c.rect(tx, ty, tx + 3.0, ty + 2.0, OCCUPIED)
    c.rect(x1 - 0.8, 9.0, x1, 28.0, OCCUPIED)  # fridges along the right wall
    # Structural columns.
    for px, py in ((13.0, 8.0), (27.0, 8.0), (13.0, 28.2), (27.0, 28.2)):
        c.rect(px - 0.3, py - 0.3, px + 0.3, py + 0.3, OCCUPIED)
    return c


def airport() -> MapCanvas:
    """A 60 m x 40 m departure hall: check-in islands with serpentine queue aisles,
    an open concourse with columns, seating, shops and a security checkpoint."""
    c = MapCanvas(62.0, 42.0)
    x0, x1, y0, y1 = 1.0, 61.0, 1.0, 41.0
    c.walls_around(x0, y0, x1, y1, WALL)
    for ex in (8.0, 28.0, 48.0):  # closed entrance doors: recesses in the front facade
        c.rect(ex, y0 - 0.15, ex + 4.0, y0 + 0.01, FREE)
    # Check-in islands along the back (counters 12 m x 1.5 m, baggage belt behind).
    for ix in (4.0, 20.0, 36.0):
        c.rect(ix, 35.5, ix + 12.0, 37.0, OCCUPIED)
        c.rect(ix + 1.0, 38.5, ix + 11.0, 39.2, OCCUPIED)
        # Serpentine queue: stanchion belts 0.1 m thick, alternating openings.
        for k, qy in enumerate((33.8, 32.4, 31.0, 29.6)):
            if k % 2 == 0:
                c.rect(ix + 1.2, qy, ix + 12.0, qy + 0.1, OCCUPIED)
            else:
                c.rect(ix, qy, ix + 10.8, qy + 0.1, OCCUPIED)
    # Security checkpoint on the right: lanes between scanner blocks.
    for k in range(5):
        sy = 8.0 + k * 3.2
        c.rect(52.0, sy, 57.0, sy + 1.2, OCCUPIED)
    # Shops and a cafe along the front facade, open to the concourse.
    for sx in (14.0, 34.0):
        c.rect(sx, y0, sx + 10.0, y0 + 0.3 + 4.0, OCCUPIED)
        c.rect(sx + 0.3, y0 + 0.3, sx + 9.7, y0 + 4.0, FREE)
        c.rect(sx + 3.0, y0 + 4.0 - 0.01, sx + 7.0, y0 + 4.3 + 0.01, FREE)
    # Columns of the open concourse and rows of seats.
    for px in (10.0, 20.0, 30.0, 40.0):
        for py in (10.0, 20.0):
            c.rect(px - 0.5, py - 0.5, px + 0.5, py + 0.5, OCCUPIED)
    for bx, by in ((14.0, 14.5), (24.0, 14.5), (34.0, 14.5), (14.0, 24.5), (34.0, 24.5)):
        c.rect(bx, by, bx + 4.0, by + 0.5, OCCUPIED)
    return c


SCENES: Dict[str, Callable[[], MapCanvas]] = {
    "corridor": corridor,
    "supermarket": supermarket,
    "airport": airport,
}
