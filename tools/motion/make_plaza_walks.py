#!/usr/bin/env python3
"""Walks across a plaza that is not the AVP car park: a check of motion_eval
on trajectories the motion model was never tuned on.

    tools/motion/make_plaza_walks.py --walks 600 --seed 1 > plaza.csv
    build/bench/motion_eval --csv plaza.csv --json

Eight portals around a 50 m x 30 m plaza and three kiosks inside, joined by
a graph of walkways; a walker goes from one place to another (some pairs far
more often than others) along the walkway graph's shortest path, through
Catmull-Rom curves, at its own speed (1.0-1.7 m/s) that drifts by +-10 %,
sometimes pausing on the way; observed every 0.4 s (not the model's 0.5 s)
with 0.08 m of noise, in a frame far from the origin (x ~ 1250, y ~ -430).

    tools/motion/make_plaza_walks.py --goal-bound

prints the best goal accuracy any predictor can reach on these walks at 25,
50 and 75 % of their length without knowing their length: the most frequent
destination among those whose walkway path from the walker's origin begins
with the path walked so far.
"""
import argparse
import heapq
import math
import random

ORIGIN = (1250.0, -430.0)
NODES = {
    # portals
    "P0": (0, 0), "P1": (25, -2), "P2": (50, 0), "P3": (52, 15),
    "P4": (50, 30), "P5": (25, 32), "P6": (0, 30), "P7": (-2, 15),
    # kiosks
    "K0": (15, 10), "K1": (35, 20), "K2": (24, 16),
    # walkway junctions
    "J0": (12, 6), "J1": (38, 6), "J2": (38, 24), "J3": (12, 24), "J4": (25, 15),
}
EDGES = [
    ("P0", "J0"), ("P1", "J0"), ("P1", "J1"), ("P2", "J1"), ("P3", "J1"), ("P3", "J2"),
    ("P4", "J2"), ("P5", "J2"), ("P5", "J3"), ("P6", "J3"), ("P7", "J3"), ("P7", "J0"),
    ("J0", "K0"), ("K0", "J4"), ("J1", "J4"), ("J2", "K1"), ("K1", "J4"), ("J3", "J4"),
    ("J4", "K2"), ("J0", "J3"), ("J1", "J2"),
]
PLACES = ["P0", "P1", "P2", "P3", "P4", "P5", "P6", "P7", "K0", "K1", "K2"]


def shortest(a, b):
    graph = {n: [] for n in NODES}
    for u, v in EDGES:
        d = math.dist(NODES[u], NODES[v])
        graph[u].append((v, d))
        graph[v].append((u, d))
    queue, seen = [(0.0, a, [a])], set()
    while queue:
        d, n, path = heapq.heappop(queue)
        if n == b:
            return path
        if n in seen:
            continue
        seen.add(n)
        for m, w in graph[n]:
            if m not in seen:
                heapq.heappush(queue, (d + w, m, path + [m]))
    return None


def curve(points, rng):
    # Each walker's own line: the waypoints jittered by up to 1 m, then a
    # Catmull-Rom spline through them, sampled densely.
    pts = [points[0]] + [(x + rng.uniform(-1, 1), y + rng.uniform(-1, 1)) for x, y in points[1:-1]] + [points[-1]]
    pts = [pts[0]] + pts + [pts[-1]]
    out = []
    for i in range(1, len(pts) - 2):
        p0, p1, p2, p3 = pts[i - 1], pts[i], pts[i + 1], pts[i + 2]
        for k in range(20):
            t = k / 20
            out.append(tuple(0.5 * ((2 * p1[j]) + (-p0[j] + p2[j]) * t + (2 * p0[j] - 5 * p1[j] + 4 * p2[j] - p3[j]) * t * t
                                    + (-p0[j] + 3 * p1[j] - 3 * p2[j] + p3[j]) * t ** 3) for j in range(2)))
    out.append(pts[-2])
    return out


def length(path):
    return sum(math.dist(NODES[path[i]], NODES[path[i - 1]]) for i in range(1, len(path)))


def walked(path, fraction):
    """The walkway nodes passed, up to the end of the edge the walker is on."""
    s, acc = fraction * length(path), 0.0
    for i in range(1, len(path)):
        d = math.dist(NODES[path[i]], NODES[path[i - 1]])
        if acc + d >= s:
            return tuple(path[:i + 1])
        acc += d
    return tuple(path)


def goal_bound(weights):
    w = dict(zip(PLACES, weights))
    paths = {(a, b): shortest(a, b) for a in PLACES for b in PLACES if a != b}
    for fraction in (0.25, 0.5, 0.75):
        hit = total = 0.0
        for (a, b), path in paths.items():
            p = w[a] * w[b]
            so_far = walked(path, fraction)
            consistent = [c for c in PLACES if c != a and tuple(paths[(a, c)][:len(so_far)]) == so_far]
            guess = max(consistent, key=lambda c: w[c])
            total += p
            hit += p * (guess == b)
        print(f"goal accuracy bound at {int(fraction * 100)} %: {hit / total:.3f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--walks", type=int, default=600)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--goal-bound", action="store_true", help="print the best reachable goal accuracy and exit")
    args = ap.parse_args()
    weights = [1.0 / (1 + i) for i in range(len(PLACES))]
    if args.goal_bound:
        goal_bound(weights)
        return
    rng = random.Random(args.seed)
    print("object_id,t,x,y,end")
    t0 = 0.0
    made = 0
    while made < args.walks:
        a, b = rng.choices(PLACES, weights)[0], rng.choices(PLACES, weights)[0]
        if a == b:
            continue
        line = curve([NODES[n] for n in shortest(a, b)], rng)
        speed = rng.uniform(1.0, 1.7)
        phase = rng.uniform(0, 2 * math.pi)
        pause_at = rng.uniform(0.3, 0.7) if rng.random() < 0.1 else None
        pause_s = rng.uniform(2.0, 4.0)
        total = sum(math.dist(line[i], line[i - 1]) for i in range(1, len(line)))
        rows, s, t, seg, into, paused = [], 0.0, 0.0, 1, 0.0, False
        while True:
            while seg < len(line) and into > math.dist(line[seg], line[seg - 1]):
                into -= math.dist(line[seg], line[seg - 1])
                seg += 1
            if seg >= len(line):
                break
            a_, b_ = line[seg - 1], line[seg]
            f = into / max(1e-9, math.dist(a_, b_))
            x, y = a_[0] + f * (b_[0] - a_[0]), a_[1] + f * (b_[1] - a_[1])
            rows.append((t, x, y))
            dt = 0.4
            t += dt
            if pause_at is not None and not paused and s >= pause_at * total:
                paused = True
                t += pause_s - dt  # stands, still observed below
                for k in range(int(pause_s / 0.4)):
                    rows.append((rows[-1][0] + 0.4, x, y))
                t = rows[-1][0] + 0.4
            v = speed * (1 + 0.1 * math.sin(phase + 0.3 * t))
            s += v * dt
            into += v * dt
        if len(rows) < 8:
            continue
        for k, (t, x, y) in enumerate(rows):
            print(f"w{made},{t0 + t:.2f},{ORIGIN[0] + x + rng.gauss(0, 0.08):.3f},{ORIGIN[1] + y + rng.gauss(0, 0.08):.3f},"
                  f"{1 if k == len(rows) - 1 else 0}")
        t0 += rows[-1][0] + 1.0
        made += 1


if __name__ == "__main__":
    main()
