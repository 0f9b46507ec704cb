"""A synthetic Manhattan world pose graph in g2o (as Olson's M3500 was made): a robot moves one
metre per step on a grid, turning ±90° at random, with noisy odometry; when it comes back to a grid
cell it visited before, it closes a loop to the earliest pose there. The initial guess is the
composed noisy odometry. Usage: grid_world.py POSES OUT.g2o [SEED]"""
import math, random, sys

n, out = int(sys.argv[1]), sys.argv[2]
rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 1)
side = int(math.sqrt(n) / 2) + 4          # the world grows with the graph, keeping loops frequent
sx, sy, sth = 0.01, 0.01, 0.001            # odometry noise (m, m, rad): small enough that the
                                           # composed guess stays in the optimum's basin at 10^5 poses
info = f"{1 / sx**2} 0 0 {1 / sy**2} 0 {1 / sth**2}"

def compose(a, b):
    x, y, t = a
    return (x + math.cos(t) * b[0] - math.sin(t) * b[1], y + math.sin(t) * b[0] + math.cos(t) * b[1], t + b[2])

def between(a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    c, s = math.cos(a[2]), math.sin(a[2])
    d = b[2] - a[2]
    return (c * dx + s * dy, -s * dx + c * dy, math.atan2(math.sin(d), math.cos(d)))

truth, guess, edges, seen = [(0.0, 0.0, 0.0)], [(0.0, 0.0, 0.0)], [], {(0, 0): 0}
for i in range(1, n):
    x, y, t = truth[-1]
    turn = rng.choice([0, 0, 0, 1, -1]) * math.pi / 2
    nt = t + turn
    nx, ny = round(x + math.cos(nt)), round(y + math.sin(nt))
    if abs(nx) > side or abs(ny) > side:   # turn back at the edge of the world
        nt = t + math.pi
        nx, ny = round(x + math.cos(nt)), round(y + math.sin(nt))
    p = (float(nx), float(ny), math.atan2(math.sin(nt), math.cos(nt)))
    odo = between(truth[-1], p)
    noisy = (odo[0] + rng.gauss(0, sx), odo[1] + rng.gauss(0, sy), odo[2] + rng.gauss(0, sth))
    edges.append((i - 1, i, noisy))
    guess.append(compose(guess[-1], noisy))
    truth.append(p)
    cell = (nx, ny)
    if cell in seen and seen[cell] < i - 10:
        j = seen[cell]
        m = between(truth[j], p)
        edges.append((j, i, (m[0] + rng.gauss(0, sx), m[1] + rng.gauss(0, sy), m[2] + rng.gauss(0, sth))))
    seen.setdefault(cell, i)

with open(out, "w") as f:
    for i, (x, y, t) in enumerate(guess):
        f.write(f"VERTEX_SE2 {i} {x:.9g} {y:.9g} {math.atan2(math.sin(t), math.cos(t)):.9g}\n")
    for a, b, (x, y, t) in edges:
        f.write(f"EDGE_SE2 {a} {b} {x:.9g} {y:.9g} {t:.9g} {info}\n")
print(f"{out}: {n} poses, {len(edges)} edges, {len(edges) - (n - 1)} loop closures", file=sys.stderr)
