#!/usr/bin/python3
"""Writes the MuJoCo scenes scenes/{corridor,cupola,construction}.xml (and scenes/meshes/*.obj).

    /usr/bin/python3 scenes/tools/gen_scenes.py [out_dir]     # default: scenes/

Deterministic (fixed seeds). Textures come from gen_textures.py (scenes/textures/*.png).
Coordinates: metres, z up, floor/ground at z = 0. Every scene has a mocap body `rig` (no geoms)
and named lights `light_main`, ... that scenarios can dim. The free space the scenario
trajectories use is described next to each scene below and checked by
tests/sim/world/scene_test.cpp (>= 0.3 m from every geom).
"""
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scene_lib import Scene, arc_wall_mesh, cone_mesh, cylinder_mesh, dome_mesh  # noqa: E402

T = 0.15  # interior wall thickness


def corridor(out):
    """Rooms A (north) and B (south) with doorways at the west end of a corridor running along +x;
    x in [7, 40] is a 33-m straight stretch of constant cross-section (2.4 m wide, 2.8 m high,
    no openings: geometrically degenerate along x for a LiDAR, textured for cameras); at x = 40
    the corridor opens into hall C. Free space: corridor centre line y = 0, x in [-1, 39];
    door A at x in [1.0, 2.4] (room A, y in [1.35, 7.2]); door B at x in [3.5, 4.9] (room B)."""
    s = Scene("corridor", seed=11, extent=30.0, center=(20, 0, 1.5), out_dir=out)
    W, H = 1.2, 2.8  # corridor half width, height
    hw = W + T / 2
    # Floors and ceilings (planes face the free space).
    s.plane((19, 0, 0), (21, W), "floor_tiles", 2.0)
    s.plane((19, 0, H), (21, W), "concrete", 3.0, zaxis=(0, 0, -1))
    s.plane((2, 4.2, 0), (4, 3.0), "concrete", 2.5)
    s.plane((2, 4.2, H), (4, 3.0), "plaster_blobs", 3.0, zaxis=(0, 0, -1))
    s.plane((2.5, -4.2, 0), (4.5, 3.0), "wood", 1.5)
    s.plane((2.5, -4.2, H), (4.5, 3.0), "plaster_blobs", 3.0, zaxis=(0, 0, -1))
    s.plane((45, 0, 0), (5, 5), "gravel", 2.0)
    s.plane((45, 0, 4.0), (5, 5), "concrete", 3.0, zaxis=(0, 0, -1))
    # Corridor walls: textures change along x, geometry does not.
    door_a, door_b = (1.0, 2.4, 2.1), (3.5, 4.9, 2.1)
    s.wall((-2 - T / 2, hw), (6, hw), T, H, "plaster_blobs", 1.5, [(s0 + 2 + T / 2, s1 + 2 + T / 2, top)
                                                                     for s0, s1, top in [door_a]])
    s.wall((-2 - T / 2, -hw), (7, -hw), T, H, "brick", 1.5, [(s0 + 2 + T / 2, s1 + 2 + T / 2, top)
                                                               for s0, s1, top in [door_b]])
    sections = [(6, 14, "posters"), (14, 22, "plaster_blobs"), (22, 30, "brick"),
                (30, 36, "posters"), (36, 40, "concrete")]
    for x0, x1, tex in sections:
        s.wall((x0, hw), (x1, hw), T, H, tex, 1.5)
    for x0, x1, tex in [(7, 15, "brick"), (15, 23, "posters"), (23, 31, "plaster_blobs"),
                        (31, 40, "stone_blocks")]:
        s.wall((x0, -hw), (x1, -hw), T, H, tex, 1.5)
    s.wall((-2 - T / 2, -hw), (-2 - T / 2, hw), T, H, "posters", 1.5)  # west end
    # Room A: x in [-2, 6], y in [1.35, 7.2].
    s.wall((-2 - T / 2, hw), (-2 - T / 2, 7.2), T, H, "brick", 1.5)
    s.wall((6 + T / 2, hw), (6 + T / 2, 7.2), T, H, "posters", 1.5)
    s.wall((-2 - T, 7.2 + T / 2), (6 + T, 7.2 + T / 2), T, H, "plaster_blobs", 1.5)
    s.box_span((4.2, 5.6, 0), (5.8, 6.9, 0.75), "wood", 1.0)          # table
    s.box_span((-1.8, 5.8, 0), (-0.6, 7.1, 1.9), "container", 1.5)    # cabinet
    s.box_span((-1.8, 2.0, 0), (-1.3, 3.4, 1.2), "posters", 1.0)      # shelf
    s.box_span((4.6, 1.6, 0), (5.8, 2.4, 0.45), "container", 1.0)     # crate
    # Room B: x in [-2, 7], y in [-7.2, -1.35].
    s.wall((-2 - T / 2, -hw), (-2 - T / 2, -7.2), T, H, "plaster_blobs", 1.5)
    s.wall((7 + T / 2, -hw), (7 + T / 2, -7.2), T, H, "brick", 1.5)
    s.wall((-2 - T, -7.2 - T / 2), (7 + T, -7.2 - T / 2), T, H, "posters", 1.5)
    s.box_span((5.6, -6.9, 0), (6.8, -5.2, 1.1), "wood", 1.0)         # desk
    s.box_span((-1.8, -6.9, 0), (-0.2, -6.2, 2.0), "container", 1.5)  # locker
    s.box_span((1.6, -2.6, 0), (2.4, -1.8, 0.9), "stone_blocks", 1.0) # pedestal
    s.cylinder((-1.2, -2.2, 0.45), 0.3, 0.45, "concrete", 1.0)         # bin
    # Hall C: x in [40, 50], y in [-5, 5], 4 m high; the corridor enters through its west wall.
    HH = 4.0
    s.wall((40 + T / 2, -5 - T), (40 + T / 2, 5 + T), T, HH, "concrete", 2.0,
           [(5 + T - W, 5 + T + W, H)])
    s.wall((40, 5 + T / 2), (50 + T, 5 + T / 2), T, HH, "brick", 2.0)
    s.wall((40, -5 - T / 2), (50 + T, -5 - T / 2), T, HH, "posters", 2.0)
    s.wall((50 + T / 2, -5), (50 + T / 2, 5), T, HH, "stone_blocks", 2.0)
    for x, y in [(44, 2.5), (44, -2.5), (47.5, 2.5), (47.5, -2.5)]:
        s.box_span((x - 0.25, y - 0.25, 0), (x + 0.25, y + 0.25, HH), "concrete", 1.0)
    s.box_span((48.5, -1.0, 0), (49.7, 0.8, 1.2), "container", 1.5)
    s.cylinder((42.5, 3.8, 0.5), 0.4, 0.5, "container", 1.0)
    # Lights: one global, one per space.
    s.light("light_main", (20, 0, 10), 0.45, 0.45, True, (0.2, 0.3, -1))
    s.light("light_corridor_west", (10, 0, 2.6), 0.5, attenuation=(1, 0.03, 0.003))
    s.light("light_corridor_east", (30, 0, 2.6), 0.5, attenuation=(1, 0.03, 0.003))
    s.light("light_room_a", (2, 4.2, 2.6), 0.4, attenuation=(1, 0.05, 0.01))
    s.light("light_room_b", (2.5, -4.2, 2.6), 0.4, attenuation=(1, 0.05, 0.01))
    s.light("light_hall", (45, 0, 3.8), 0.45, attenuation=(1, 0.03, 0.005))
    return s.write((5, 0, 1.4), corridor.__doc__.split("\n")[0]), s


def cupola(out):
    """A round hall (radius 10 m, wall 6 m high) under a dome with an oculus, a ring of 12
    columns at radius 7 m, a central fountain (radius 1.2 m), a flight of stairs up to a stage
    on the west side, and two doorways (east, north) with short vestibules.
    Free space: the annulus 2.0 m < r < 6.0 m (stairs occupy x < -6, |y| < 1.3)."""
    s = Scene("cupola", seed=12, extent=22.0, center=(0, 0, 5), out_dir=out)
    R, RW, H = 10.0, 10.4, 6.0
    s.skybox = ('<texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.85" '
                'rgb2="0.2 0.25 0.35" width="64" height="64"/>')
    s.plane((0, 0, 0), (RW + 4, RW + 4), "marble", 2.5)
    # Ring wall in arc pieces, leaving doorways (2 m wide, 3 m high) at 0 deg and 90 deg.
    door_half = 1.0 / R
    doors = [0.0, math.pi / 2]
    cuts = sorted([a - door_half for a in doors] + [a + door_half for a in doors])
    texs = ["stone_blocks", "plaster_blobs", "brick", "posters"]
    cuts = [c % (2 * math.pi) for c in cuts]
    cuts.sort()
    gaps = [(cuts[0], cuts[1]), (cuts[2], cuts[3])]  # wall between the doorways
    # Arc pieces between doors, split further every 45 deg for texture variety.
    k = 0
    for a0, a1 in gaps:
        n = max(1, int(round((a1 - a0) / (math.pi / 4))))
        for i in range(n):
            b0, b1 = a0 + (a1 - a0) * i / n, a0 + (a1 - a0) * (i + 1) / n
            s.add_mesh_geom(arc_wall_mesh(R, RW, 0, H, b0, b1, 2.0, s.rng), texs[k % 4], (0, 0, 0),
                            obj=True)
            k += 1
    for a in doors:  # lintels above the doorways and vestibules behind them
        s.add_mesh_geom(arc_wall_mesh(R, RW, 3.0, H, a - door_half, a + door_half, 2.0, s.rng),
                        "stone_blocks", (0, 0, 0), obj=True)
        c, sn = math.cos(a), math.sin(a)
        for side in (-1, 1):  # side walls of a 3-m deep vestibule
            x0 = (RW + 1.5) * c - side * 1.0 * sn - side * 0.1 * sn
            y0 = (RW + 1.5) * sn + side * 1.0 * c + side * 0.1 * c
            s.box((x0, y0, 1.5), (1.5, 0.1, 1.5), "brick", 2.0, a)
        s.box(((RW + 3.1) * c, (RW + 3.1) * sn, 1.5), (0.1, 1.2, 1.5), "posters", 2.0, a)
        s.plane(((RW + 1.5) * c, (RW + 1.5) * sn, 3.0), (1.6, 1.6), "concrete", 2.0, zaxis=(0, 0, -1))
    s.add_mesh_geom(dome_mesh(R, RW, math.radians(78), 2.5, s.rng), "stone_blocks", (0, 0, H),
                    obj=True)
    # Columns with bases and capitals; skip none: stairs fit between the two at 165/195 deg.
    for i in range(12):
        a = math.radians(15 + 30 * i)
        x, y = 7.0 * math.cos(a), 7.0 * math.sin(a)
        s.cylinder((x, y, 3.0), 0.35, 2.6, "marble", 1.0, segments=20)
        s.box((x, y, 0.2), (0.45, 0.45, 0.2), "stone_blocks", 1.0)
        s.box((x, y, 5.8), (0.45, 0.45, 0.2), "stone_blocks", 1.0)
    s.add_mesh_geom(arc_wall_mesh(6.55, 7.45, 6.0, 6.6, 0.0, 2 * math.pi, 2.0, s.rng), "brick",
                    (0, 0, 0), obj=True)  # ring beam on the columns
    # Fountain: basin, rim, and a central column with a top.
    s.cylinder((0, 0, 0.3), 1.2, 0.3, "stone_blocks", 1.0, segments=32)
    s.cylinder((0, 0, 1.3), 0.25, 0.7, "marble", 1.0)
    s.box((0, 0, 2.1), (0.4, 0.4, 0.1), "concrete", 1.0)
    # Stairs: 6 steps of 0.3 m x 0.15 m from x = -6 down to the stage (x < -7.8, 0.9 m high).
    for i in range(6):
        x0 = -6.0 - 0.3 * i
        s.box_span((x0 - 0.3, -1.3, 0), (x0, 1.3, 0.15 * (i + 1)), "concrete" if i % 2 else "wood",
                   1.0)
    s.box_span((-9.9, -1.3, 0), (-7.8, 1.3, 0.9), "stone_blocks", 1.5)
    s.box_span((-9.6, -0.5, 0.9), (-9.0, 0.5, 1.9), "posters", 1.0)  # lectern on the stage
    # Benches between columns.
    for a_deg in (60, 120, 240, 300):
        a = math.radians(a_deg)
        s.box((8.6 * math.cos(a), 8.6 * math.sin(a), 0.25), (0.9, 0.25, 0.25), "wood", 1.0,
              a + math.pi / 2)
    s.light("light_main", (0, 0, 20), 0.35, 0.4, True, (0.15, -0.1, -1))
    for i, a_deg in enumerate((45, 135, 225, 315)):
        a = math.radians(a_deg)
        s.light(f"light_ring_{i + 1}", (5 * math.cos(a), 5 * math.sin(a), 5.0), 0.3,
                attenuation=(1, 0.05, 0.01))
    s.light("light_stage", (-7.5, 0, 4.0), 0.3, attenuation=(1, 0.1, 0.03))
    return s.write((4.0, 0, 1.4), cupola.__doc__.split("\n")[0]), s


def construction(out):
    """An outdoor construction site: a 3-storey concrete frame with scaffolding on its south
    face, rows of shipping containers (some stacked), and ground clutter (pallets, pipes,
    blocks, barrels, a sand pile, barriers) on dirt with gravel roads.
    Free space: the loop road around the container yard, |x| <= 14, |y| <= 10 at 2 m from
    its edges (see scenes/scenarios/illumination.yaml for the path)."""
    s = Scene("construction", seed=13, extent=40.0, center=(0, 0, 3), out_dir=out)
    s.skybox = ('<texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.72 0.9" '
                'rgb2="0.85 0.88 0.95" width="64" height="64"/>')
    s.plane((0, 0, 0), (40, 40), "dirt", 4.0)
    # Gravel roads (planes 5 mm above the dirt) along the loop.
    for c, h in [((0, 12, 0.005), (18, 2)), ((0, -12, 0.005), (18, 2)),
                 ((16, 0, 0.005), (2, 10)), ((-16, 0, 0.005), (2, 10))]:
        s.plane(c, h, "gravel", 2.0)
    # Container yard inside the loop: two rows, some stacked, one rotated.
    cx, cy, cz = 3.03, 1.22, 1.295  # half sizes of a 20-ft container
    for i, (x, y, yaw, stack) in enumerate([(-8, 4, 0, 2), (-1.5, 4, 0, 1), (5, 4, 0, 2),
                                            (-8, -4, 0, 1), (-1.5, -4.5, 0.2, 1), (6, -4, 0, 2)]):
        tint = [(1, 1, 1, 1), (0.9, 0.6, 0.5, 1), (0.6, 0.9, 0.6, 1), (1, 0.9, 0.6, 1)][i % 4]
        for level in range(stack):
            s.box((x, y, cz + 2 * cz * level), (cx, cy, cz), "container", 2.0, yaw + 0.05 * level,
                  rgba=tint)
    # Building under construction north of the loop: 12 x 8 m, 3 slabs, columns on a 4 m grid.
    bx0, bx1, by0, by1 = -6.0, 6.0, 17.0, 25.0
    for x in (bx0, bx0 + 4, bx0 + 8, bx1):
        for y in (by0, by0 + 4, by1):
            s.box_span((x - 0.2, y - 0.2, 0), (x + 0.2, y + 0.2, 9.0), "concrete", 1.5)
    for z in (3.0, 6.0, 9.0):
        s.box_span((bx0 - 0.3, by0 - 0.3, z - 0.25), (bx1 + 0.3, by1 + 0.3, z), "concrete", 3.0)
    s.box_span((bx0, by1 - 0.1, 0), (bx1, by1 + 0.1, 3.0), "brick", 2.0)  # back wall, ground floor
    # Scaffolding on the south face (y = by0 - 1.2): standards, ledgers, planks.
    ys0, ys1 = by0 - 1.6, by0 - 0.6
    for x in [bx0 + 2.0 * i for i in range(7)]:
        for y in (ys0, ys1):
            s.cylinder((x, y, 4.5), 0.03, 4.5, "concrete", 0.5, segments=8)
    for z in (2.0, 4.0, 6.0, 8.0):
        for y in (ys0, ys1):
            s.cylinder((0, y, z), 0.03, 6.0, "concrete", 0.5, euler=(0, math.pi / 2, 0), segments=8)
        s.box_span((bx0, ys0, z), (bx1, ys1, z + 0.05), "wood", 1.0)
    # Ground clutter.
    for i, (x, y) in enumerate([(-12, 7), (-11, 7.9), (10, 7), (11.5, -7), (-3, -8)]):
        for level in range(1 + i % 3):  # pallet stacks
            s.box((x, y, 0.075 + 0.15 * level), (0.6, 0.4, 0.075), "wood", 0.8, 0.3 * i)
    for i in range(4):  # pipes lying on the ground
        s.cylinder((9.0, 8.2 + 0.42 * i, 0.2), 0.2, 2.5, "container", 1.0,
                   euler=(0, math.pi / 2, 0), rgba=(0.8, 0.8, 0.8, 1))
    for i, (x, y) in enumerate([(-12, -7), (-11.3, -7.5), (-11.8, -6.3), (12, 0.5)]):  # barrels
        s.cylinder((x, y, 0.45), 0.3, 0.45, "container", 1.0, rgba=(1, 0.7, 0.4, 1))
    for i in range(5):  # concrete barriers along the east road's outer edge
        s.box((19.5, -8 + 4 * i, 0.5), (1.5, 0.3, 0.5), "concrete", 1.5, math.pi / 2)
    for x in (-12.0, -10.8):  # block stacks
        s.box_span((x, 0, 0), (x + 1.0, 1.0, 0.8), "stone_blocks", 1.0)
    s.add_mesh_geom(cone_mesh(3.0, 2.2, 2.0, s.rng), "dirt", (-24, -2, 2.2 / 3))  # sand pile
    s.box_span((22, 5, 0), (24.4, 11, 2.6), "container", 2.0)  # site office (a container)
    for i in range(6):  # fence with banners along the south edge
        s.box((-15 + 6 * i, -17.5, 1.0), (2.9, 0.03, 1.0), "posters", 2.0)
    s.light("light_main", (0, 0, 30), 0.55, 0.3, True, (-0.4, -0.3, -0.85))
    s.light("light_fill", (0, 0, 30), 0.2, 0.0, True, (0.5, 0.4, -0.3))
    s.light("light_flood_1", (-7, 14, 6), 0.3, attenuation=(1, 0.02, 0.004))
    s.light("light_flood_2", (12, -10, 6), 0.3, attenuation=(1, 0.02, 0.004))
    return s.write((-14, -10, 1.4), construction.__doc__.split("\n")[0]), s


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..")
    for make in (corridor, cupola, construction):
        counts, scene = make(out_dir)
        print(scene.name, counts)
