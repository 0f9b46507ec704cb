"""Writes lake.pgm: the 500 x 500 m stand-in for the paper's Roadford Lake map (Fig. 13), 1 m cells.

Deterministic (no randomness): a wavy shore line around the lake's centre and five wavy islands, one
of them across the straight line from (310, 130) to (210, 260) as in the paper's Table 8. Dark (0) is
land, white (255) water; the image's top row is the north edge (y = 499 m).
Run: python3 make_lake.py  (from this folder)."""
import math

SIZE = 500
ISLANDS = [  # centre x, y (m), mean radius (m), wave amplitude (m), lobes, phase
    (255.0, 195.0, 26.0, 4.0, 3, 0.3),
    (150.0, 335.0, 20.0, 3.0, 4, 1.1),
    (385.0, 300.0, 28.0, 5.0, 3, 2.0),
    (160.0, 150.0, 16.0, 3.0, 5, 0.7),
    (365.0, 190.0, 12.0, 2.0, 4, 2.5),
]

def land(x, y):
    dx, dy = x - 250.0, y - 250.0
    r, a = math.hypot(dx, dy), math.atan2(dy, dx)
    if r > 212.0 + 16.0 * math.sin(3 * a) + 9.0 * math.cos(5 * a + 1.0) + 4.0 * math.sin(11 * a):
        return True
    for cx, cy, rad, amp, lobes, ph in ISLANDS:
        ex, ey = x - cx, y - cy
        if math.hypot(ex, ey) <= rad + amp * math.sin(lobes * math.atan2(ey, ex) + ph):
            return True
    return False

rows = bytearray()
for img_row in range(SIZE):
    y = SIZE - 1 - img_row
    rows.extend(0 if land(x, y) else 255 for x in range(SIZE))
with open("lake.pgm", "wb") as f:
    f.write(b"P5\n%d %d\n255\n" % (SIZE, SIZE))
    f.write(bytes(rows))
