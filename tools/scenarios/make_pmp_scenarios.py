#!/usr/bin/env python3
"""Writes the planner evaluation's scenarios for the default map.

    tools/scenarios/make_pmp_scenarios.py deploy/scenarios/pmp [--per-family 35] [--seed 1]

Each file is a simulator scenario (simulator/proto/scenario.proto) with an
`ego` task: the AVP car's start and goal; bench/pmp_scenarios reads them.
Six families in aisle 1 (two-way, centre line y = 8.55, 6.5 m wide), the ego
eastbound in the south lane (rear axle y = 7.0):
  crossing     walkers crossing the aisle in front of the car
  hidden       a walker stepping out from between two parked cars
  oncoming     a car driving west, some drifting toward the middle
  backing_out  a car reversing out of a B-row place into the aisle
  blocked      a car standing in the ego's lane (some with an oncoming car waiting its turn)
  parking      parking into an A-row place between two parked cars
  followed_north, followed_south
               a group of walkers crossing ahead, and a car behind that does
               not stop (its driver looking for a place) on its way through
               the crossing into a place of the B row (north), or of the A
               row (south) beyond it, the others there taken
Timings are drawn so that the other actors meet the car where it will be
when driving at about 1.8 m/s: hard enough that a planner without the ICS
check collides. The two `followed` families are where that shows most: a
car waiting for the walkers is hit by the one behind unless it gets out of
its way, which a planner that judges a trajectory only over its own span
never sees coming (its trajectory ends standing, and standing is never
checked).
"""
import argparse
import os
import random

AISLE_Y = 8.55
EGO_Y = 7.0        # south (eastbound) lane, rear axle
NORTH_Y = 10.1     # north (westbound) lane
ROW_A_Y, ROW_B_Y = 2.8, 14.3
PLACE_W = 2.5
CRUISE = 1.8       # m/s: when the ego is expected where


def col_x(k):  # k = 1..15
    return 14.0 + PLACE_W * (k - 0.5)


def waypoint(t, x, y, heading=None):
    h = f" heading_deg: {heading:.1f}" if heading is not None else ""
    return f"  waypoint {{ t_s: {t:.2f} x: {x:.2f} y: {y:.2f}{h} }}\n"


def walker(ident, points, radius=0.25):
    out = f'actor {{\n  id: "{ident}"\n  kind: ACTOR_KIND_PEDESTRIAN\n  radius: {radius}\n'
    out += "".join(waypoint(*p) for p in points)
    return out + "}\n"


def car(ident, points):
    out = f'actor {{\n  id: "{ident}"\n  kind: ACTOR_KIND_CAR\n'
    out += "".join(waypoint(*p) for p in points)
    return out + "}\n"


def ego(description, x, goal, heading=0.0, speed=0.0, limit=45.0):
    out = f'ego {{\n  description: "{description}"\n  x: {x:.2f} y: {EGO_Y} heading_deg: {heading} speed: {speed}\n'
    if isinstance(goal, str):
        out += f'  goal_place: "{goal}"\n'
    else:
        out += f"  goal_x: {goal[0]:.2f} goal_y: {goal[1]:.2f} goal_heading_deg: {goal[2]:.1f}\n"
    return out + f"  time_limit_s: {limit}\n}}\n"


def when(x, x0, speed=0.0):
    """When the ego, from x0, is expected at x (accelerating at 1 m/s^2 to CRUISE)."""
    run_up = (CRUISE ** 2 - speed ** 2) / 2.0
    d = x - x0
    if d <= run_up:
        return ((speed ** 2 + 2 * d) ** 0.5 - speed)
    return (CRUISE - speed) + (d - run_up) / CRUISE


def crossing(r, i):
    x0 = r.uniform(11.5, 14.0)
    goal_x = r.uniform(44.0, 50.0)
    body = ego(f"crossing {i}", x0, (goal_x, EGO_Y, 0.0))
    for w in range(r.choice([1, 1, 2])):
        xc = r.uniform(20.0, 40.0)
        v = r.uniform(1.0, 1.6)
        north_to_south = r.random() < 0.5
        y_from, y_to = (12.3, 4.8) if north_to_south else (4.8, 12.3)
        # Reach the ego's lane when the car's front (3.6 m ahead of the rear axle) gets there.
        t_lane = when(xc - 3.6, x0) + r.uniform(-1.0, 0.6)
        t_from = max(0.5, t_lane - abs(EGO_Y - y_from) / v)
        t_to = t_from + abs(y_to - y_from) / v
        body += walker(f"walker-{w}", [(0.0, xc, y_from), (t_from, xc, y_from), (t_to, xc, y_to), (t_to + 20, xc + 8, y_to)])
    return body


def hidden(r, i):
    k = r.randint(3, 12)
    x0 = r.uniform(11.5, 13.0)
    parked = [f"A{k:02d}", f"A{k + 1:02d}"]
    xg = 0.5 * (col_x(k) + col_x(k + 1))  # between the two parked cars
    body = ego(f"hidden {i}", x0, (min(52.0, xg + r.uniform(12, 18)), EGO_Y, 0.0))
    body += "".join(f'parked_place: "{p}"\n' for p in parked)
    v = r.uniform(1.0, 1.5)
    t_lane = when(xg - 3.6, x0) + r.uniform(-0.9, 0.4)
    t_from = max(0.5, t_lane - (EGO_Y - 4.0) / v)
    body += walker("walker-0", [(0.0, xg, 3.0), (t_from, xg, 4.0), (t_from + (12.3 - 4.0) / v, xg, 12.3),
                                (t_from + 30, xg - 6, 12.3)])
    return body


def oncoming(r, i):
    x0 = r.uniform(11.5, 14.0)
    body = ego(f"oncoming {i}", x0, (r.uniform(44.0, 50.0), EGO_Y, 0.0))
    v = r.uniform(1.5, 2.2)
    x_start = r.uniform(45.0, 54.0)
    t_start = r.uniform(0.0, 4.0)
    drift = r.random() < 0.5
    y_mid = r.uniform(8.8, 9.4) if drift else NORTH_Y
    x_mid = r.uniform(25.0, 35.0)
    t_mid = t_start + (x_start - x_mid) / v
    pts = [(0.0, x_start, NORTH_Y, 180.0), (t_start + 0.01, x_start, NORTH_Y, 180.0),
           (t_mid - 2.0, x_mid + 2.0 * v, y_mid, 180.0), (t_mid + 2.0, x_mid - 2.0 * v, y_mid, 180.0),
           (t_mid + 2.0 + (x_mid - 2.0 * v - 11.0) / v, 11.0, NORTH_Y, 180.0)]
    body += car("car-0", pts)
    return body


def backing_out(r, i):
    k = r.randint(4, 12)
    x0 = r.uniform(11.5, 13.0)
    xk = col_x(k)
    body = ego(f"backing out {i}", x0, (min(52.0, xk + r.uniform(12, 20)), EGO_Y, 0.0))
    # The car's centre from the place (facing north) back into the aisle's north lane, then away west.
    t_out = max(0.5, when(xk - 6.0, x0) + r.uniform(-2.0, 1.0))
    v = 0.8
    y_out = r.uniform(9.6, 10.4)
    t_in_aisle = t_out + (ROW_B_Y - y_out) / v
    body += car("car-0", [(0.0, xk, ROW_B_Y, 90.0), (t_out, xk, ROW_B_Y, 90.0), (t_in_aisle, xk, y_out, 90.0),
                          (t_in_aisle + 3.0, xk - 3.0, y_out, 180.0), (t_in_aisle + 15.0, xk - 20.0, y_out, 180.0)])
    return body


def blocked(r, i):
    x0 = r.uniform(11.5, 13.0)
    xb = r.uniform(24.0, 36.0)
    body = ego(f"blocked {i}", x0, (r.uniform(45.0, 50.0), EGO_Y, 0.0), limit=50.0)
    # A van standing in the ego's lane (a car actor with one waypoint).
    body += car("van", [(0.0, xb, EGO_Y + r.uniform(-0.3, 0.3), 0.0)])
    if r.random() < 0.5:
        # An oncoming car that waits its turn beyond the van (25 s), then goes on.
        v = r.uniform(1.5, 2.0)
        t0 = r.uniform(0.0, 4.0)
        x_wait = xb + r.uniform(9.0, 12.0)
        t_wait = t0 + (54.0 - x_wait) / v
        body += car("car-0", [(0.0, 54.0, NORTH_Y, 180.0), (t0, 54.0, NORTH_Y, 180.0),
                              (t_wait, x_wait, NORTH_Y, 180.0), (t_wait + 25.0, x_wait, NORTH_Y, 180.0),
                              (t_wait + 25.0 + (x_wait - 11.0) / v, 11.0, NORTH_Y, 180.0)])
    return body


def parking(r, i):
    k = r.randint(5, 14)
    x0 = col_x(k) - r.uniform(17.0, 22.0)
    body = ego(f"parking {i}", max(11.0, x0), f"A{k:02d}", limit=60.0)
    body += "".join(f'parked_place: "A{j:02d}"\n' for j in (k - 1, k + 1))
    if r.random() < 0.5:
        xw = col_x(k) + r.uniform(-4, 4)
        t0 = r.uniform(2.0, 10.0)
        body += walker("walker-0", [(0.0, xw, 12.3), (t0, xw, 12.3), (t0 + 6.0, xw + r.uniform(-3, 3), 5.0),
                                    (t0 + 14.0, xw + 8, 5.0)])
    return body


def followed(r, i, north):
    x0 = r.uniform(11.5, 14.0)
    side = "north" if north else "south"
    body = ego(f"followed, {side} {i}", x0, (r.uniform(44.0, 50.0), EGO_Y, 0.0), limit=60.0)
    # A group crossing one after the other: the car waits for them.
    xc = r.uniform(22.0, 32.0)
    t_lane = when(xc - 3.6, x0) + r.uniform(-1.0, 0.5)
    for w in range(r.choice([3, 4, 5])):
        v = r.uniform(0.9, 1.3)
        y_from, y_to = (12.3, 4.8) if r.random() < 0.5 else (4.8, 12.3)
        t_from = max(0.5, t_lane + w * r.uniform(1.5, 2.5) - abs(EGO_Y - y_from) / v)
        t_to = t_from + abs(y_to - y_from) / v
        x = xc + r.uniform(-1.0, 1.0)
        body += walker(f"walker-{w}", [(0.0, x, y_from), (t_from, x, y_from), (t_to, x, y_to), (t_to + 20, x + 8, y_to)])
    # The car behind, from the drop-off along the ego's lane at 1.8-2.5 m/s,
    # its front at the waiting car's rear bumper (about xc - 6) 1-4 s after
    # the walkers begin to pass; then on into a place 3-6 m beyond them.
    vf = r.uniform(1.8, 2.5)
    xf, yf = 3.0, EGO_Y + r.uniform(-0.2, 0.2)
    t_f = max(5.0, t_lane + r.uniform(1.0, 4.0) - (xc - 6.0 - 3.6 - xf) / vf)
    k = min(15, max(1, int(round((xc + r.uniform(3.0, 6.0) - 14.0) / PLACE_W + 0.5))))
    xp = col_x(k)
    t_turn = t_f + (xp - 4.0 - xf) / vf
    if north:
        into = [(t_turn + 6.0 / vf, xp, 10.5, 90.0), (t_turn + 6.0 / vf + 3.5 / 0.8, xp, ROW_B_Y, 90.0)]
    else:
        # Its place the only free one in that stretch of the A row: the way
        # out is north, across the aisle.
        body += "".join(f'parked_place: "A{j:02d}"\n' for j in range(max(1, k - 4), min(15, k + 2) + 1) if j != k)
        into = [(t_turn + 6.0 / vf, xp, 4.5, -90.0), (t_turn + 6.0 / vf + 1.7 / 0.8, xp, ROW_A_Y, -90.0)]
    body += car("car-0", [(0.0, xf, yf, 0.0), (t_f, xf, yf, 0.0), (t_turn, xp - 4.0, yf, 0.0)] + into)
    return body


def followed_north(r, i):
    return followed(r, i, True)


def followed_south(r, i):
    return followed(r, i, False)


FAMILIES = [crossing, hidden, oncoming, backing_out, blocked, parking, followed_north, followed_south]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out_dir")
    p.add_argument("--per-family", type=int, default=35)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)
    r = random.Random(a.seed)
    n = 0
    for family in FAMILIES:
        for i in range(a.per_family):
            n += 1
            name = os.path.join(a.out_dir, f"{n:03d}-{family.__name__}.textproto")
            with open(name, "w") as f:
                f.write(f"# Generated by tools/scenarios/make_pmp_scenarios.py (seed {a.seed}): {family.__name__} {i}\n")
                f.write(family(r, i))
    print(f"{n} scenarios in {a.out_dir}")


if __name__ == "__main__":
    main()
