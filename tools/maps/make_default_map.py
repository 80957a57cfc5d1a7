#!/usr/bin/env python3
"""Writes deploy/maps/default.textproto, the default car park.

The map is data and is committed; this script is how it was drawn, kept so
that a change of layout (another row, wider aisles) stays one edit. Run:
    tools/maps/make_default_map.py > deploy/maps/default.textproto
then check it with avp_mapcheck.

Layout (60 x 40 m, entrance on the west side):
  y  0.3 -  5.3  row A, 15 places facing the south wall
  y  5.3 - 11.8  aisle 1, two-way (centre line y = 8.55)
  y 11.8 - 16.8  row B, served by aisle 1 (a parked car faces north)
  y 16.8 - 17.4  a gap with pillars between rows B and C
  y 17.4 - 22.4  row C, served by aisle 2
  y 22.4 - 28.9  aisle 2, one-way westbound (centre line y = 25.65)
  y 28.9 - 33.9  row D
  y 33.9 - 40    footpath with the lift and the stairs
  x 7.25 - 13.75 the west cross aisle (two-way), x 51.75 - 58.25 the east one
Traffic goes round counter-clockwise: in at the drop-off (south-west), east
along aisle 1, north up the east cross aisle, west along aisle 2 and out to
the pick-up (north-west). Cars from the drop-off may not turn straight north
into the west cross aisle, where the pick-up traffic is.
"""

COLUMNS = 15
PLACE_W, PLACE_L = 2.5, 5.0
ROW_X0 = 14.0
AISLE1_Y, AISLE2_Y = 8.55, 25.65
WEST_X, EAST_X = 10.5, 55.0
ROWS = [  # (name, centre y, heading, aisle)
    ("A", 2.8, -90, 1),
    ("B", 14.3, 90, 1),
    ("C", 19.9, -90, 2),
    ("D", 31.4, 90, 2),
]


def col_x(k):
    return ROW_X0 + PLACE_W * (k + 0.5)


def vec(name, x, y, indent):
    pad = " " * indent
    return f"{pad}{name} {{ x: {x:g} y: {y:g} }}\n"


def pose(name, x, y, heading, indent):
    pad = " " * indent
    return f"{pad}{name} {{ x: {x:g} y: {y:g} heading_deg: {heading:g} }}\n"


def box(name, x, y, heading, length, width, indent):
    pad = " " * indent
    return (f"{pad}{name} {{\n" + pose("pose", x, y, heading, indent + 2) +
            f"{pad}  length: {length:g}\n{pad}  width: {width:g}\n{pad}}}\n")


def polygon(name, points, indent):
    pad = " " * indent
    out = f"{pad}{name} {{\n"
    for x, y in points:
        out += vec("point", x, y, indent + 2)
    return out + f"{pad}}}\n"


def rect(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def main():
    out = []
    w = out.append
    w("# The default car park of the AVP demo: one level, 60 x 40 m, 60 places.\n")
    w("# Drawn by tools/maps/make_default_map.py (its docstring explains the layout).\n")
    w("# Format: common/proto/premises.proto; docs/map-format.md.\n\n")
    w('id: "inria-like-p1"\nname: "Default car park, level 1"\n')
    w("bounds { min_x: 0 min_y: 0 max_x: 60 max_y: 40 }\n\n")

    w("# ---------------------------------------------------------------- places\n")
    for row, y, heading, aisle in ROWS:
        for k in range(COLUMNS):
            kind = ""
            if row == "D" and k >= COLUMNS - 2:
                kind = "  kind: PLACE_KIND_EV\n"
            w(f'place {{\n  id: "{row}{k + 1:02d}"\n' + pose("pose", col_x(k), y, heading, 2) +
              f'{kind}  approach_node: "a{aisle}_{k + 1:02d}"\n}}\n')

    w("\n# ---------------------------------------------------------------- lane graph\n")
    nodes = [("dropoff", 3.5, AISLE1_Y), ("pickup", 3.5, AISLE2_Y),
             ("a1_w", WEST_X, AISLE1_Y), ("a1_e", EAST_X, AISLE1_Y),
             ("a2_w", WEST_X, AISLE2_Y), ("a2_e", EAST_X, AISLE2_Y),
             ("w_mid", WEST_X, 17.1), ("e_mid", EAST_X, 17.1)]
    for aisle, y in ((1, AISLE1_Y), (2, AISLE2_Y)):
        nodes += [(f"a{aisle}_{k + 1:02d}", col_x(k), y) for k in range(COLUMNS)]
    for name, x, y in nodes:
        w(f'lane_node {{ id: "{name}" position {{ x: {x:g} y: {y:g} }} }}\n')

    def edge(a, b, speed=2.0, bidirectional=False, width=6.5):
        extra = " bidirectional: true" if bidirectional else ""
        w(f'lane_edge {{ from: "{a}" to: "{b}" speed_limit_mps: {speed:g} width: {width:g}{extra} }}\n')

    w("# Entrance and exit, one-way.\n")
    edge("dropoff", "a1_w", speed=1.5, width=3.0)
    edge("a2_w", "pickup", speed=1.5, width=3.0)
    w("# Aisle 1, two-way, west to east.\n")
    chain1 = ["a1_w"] + [f"a1_{k + 1:02d}" for k in range(COLUMNS)] + ["a1_e"]
    for a, b in zip(chain1, chain1[1:]):
        edge(a, b, bidirectional=True)
    w("# Aisle 2, one-way westbound.\n")
    chain2 = ["a2_e"] + [f"a2_{k + 1:02d}" for k in reversed(range(COLUMNS))] + ["a2_w"]
    for a, b in zip(chain2, chain2[1:]):
        edge(a, b)
    w("# Cross aisles, two-way.\n")
    for a, b in (("a1_w", "w_mid"), ("w_mid", "a2_w"), ("a1_e", "e_mid"), ("e_mid", "a2_e")):
        edge(a, b, bidirectional=True)
    w("# From the drop-off, no turn north into the pick-up traffic.\n")
    w('turn_restriction { from: "dropoff" via: "a1_w" to: "w_mid" }\n')

    w("\n# ---------------------------------------------------------------- structure\n")
    pillar_xs = [ROW_X0 + 3 * PLACE_W * i for i in range(COLUMNS // 3 + 1)]
    for i, x in enumerate(pillar_xs):
        w(f'obstacle {{\n  id: "pillar-{i + 1}"\n  kind: OBSTACLE_KIND_PILLAR\n' +
          box("box", x, 17.1, 0, 0.5, 0.5, 2) + "}\n")
    for i, y in enumerate((14.0, 20.5)):
        w(f'obstacle {{\n  id: "pillar-island-{i + 1}"\n  kind: OBSTACLE_KIND_PILLAR\n' +
          box("box", 4.0, y, 0, 0.5, 0.5, 2) + "}\n")
    w('wall {\n  id: "perimeter"\n  line {\n')
    for x, y in ((0.1, 29.5), (0.1, 39.9), (59.9, 39.9), (59.9, 0.1), (0.1, 0.1), (0.1, 5.0)):
        w(vec("point", x, y, 4))
    w("  }\n  thickness: 0.2\n}\n")

    w("\n# ---------------------------------------------------------------- zones\n")
    w('drop_off {\n  id: "drop-off"\n' + box("area", 3.5, AISLE1_Y, 0, 6.0, 3.0, 2) +
      '  lane_node: "dropoff"\n}\n')
    w('pick_up {\n  id: "pick-up"\n' + box("area", 3.5, AISLE2_Y, 180, 6.0, 3.0, 2) +
      '  lane_node: "pickup"\n}\n')

    w("\n# ---------------------------------------------------------------- pedestrians\n")
    w('pedestrian_exit { id: "lift" kind: EXIT_KIND_LIFT position { x: 20 y: 38.5 } }\n')
    w('pedestrian_exit { id: "stairs" kind: EXIT_KIND_STAIRS position { x: 48 y: 38.5 } }\n')
    for name, r in (("north-footpath", rect(0.3, 34.0, 59.7, 39.7)),
                    ("west-island", rect(0.3, 10.3, 7.0, 23.9)),
                    ("west-walk", rect(0.3, 27.4, 7.0, 34.0))):
        w(f'walkable {{\n  id: "{name}"\n' + polygon("area", r, 2) + "}\n")
    for name, r in (("crossing-aisle-1", rect(32.75, 5.3, 34.75, 11.8)),
                    ("crossing-aisle-2", rect(32.75, 22.4, 34.75, 28.9)),
                    ("crossing-west", rect(7.25, 16.1, 13.75, 18.1))):
        w(f'crossing {{\n  id: "{name}"\n' + polygon("area", r, 2) + "}\n")

    w("\n# ---------------------------------------------------------------- sensors\n"
      "# Each aisle's two cameras both see the whole aisle and both rows of places\n"
      "# along it: a car standing next to one of them hides half of that camera's\n"
      "# view (cars block the line of sight), and the other one still sees there.\n")
    aisle_1, aisle_2 = rect(7.0, 0.3, 59.5, 17.0), rect(7.0, 17.2, 59.5, 34.0)
    sensors = [("cam-aisle-1-west", (20.5, 8.5), aisle_1),
               ("cam-aisle-1-east", (45.75, 8.5), aisle_1),
               ("cam-aisle-2-west", (20.5, 25.5), aisle_2),
               ("cam-aisle-2-east", (45.75, 25.5), aisle_2),
               ("cam-west-entrance", (7.25, 20.0), rect(0.5, 5.0, 14.0, 35.0)),
               ("cam-east-cross", (54.75, 17.5), rect(50.0, 5.0, 59.5, 30.0))]
    for name, (cx, cy), r in sensors:
        w(f'sensor {{\n  id: "{name}"\n' + pose("pose", cx, cy, 0, 2) + polygon("coverage", r, 2) +
          "  rate_hz: 10\n  position_sigma_m: 0.15\n  detection_probability: 0.95\n"
          "  false_alarm_rate_hz: 0.05\n  latency_s: 0.05\n}\n")
    print("".join(out), end="")


if __name__ == "__main__":
    main()
