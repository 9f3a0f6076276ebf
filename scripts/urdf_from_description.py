#!/usr/bin/env python3
"""Writes a config's robot (as the master sends it: sinew.describe_robot) as a
URDF file that sinew.robot_from_urdf(FILE, on_ground=False,
self_collision=...) reads back into the same description, bit for bit:
configs/chapter6/quadruped.urdf is the chapter 6 quadruped so
(docs/python.md, "URDF robots"; tests/python/test_urdf.py checks it).

    PYTHONPATH=build/release/python /usr/bin/python3 scripts/urdf_from_description.py \\
        configs/chapter6/dmm_sinusoid.yaml configs/chapter6/quadruped.urdf

Boxes and capsules along z only, universal joints (two revolute joints through
a link without a collision shape) and hinges; every link frame is
world-aligned at its joint, and each offset is the double that gives the
description's coordinate back exactly when added to its frame's.
"""

import math
import sys

import sinew


def exact_offset(frame, target):
    """o such that frame + o == target in floating point."""
    o = target - frame
    for _ in range(64):
        if frame + o == target:
            return o
        o = math.nextafter(o, math.inf if frame + o < target else -math.inf)
    raise SystemExit(f"urdf_from_description: no double offset from {frame!r} to {target!r}")


def exact_length(cylinder, radius):
    """L such that L - 2 r == cylinder (the capsule's cylinder length)."""
    length = cylinder + 2 * radius
    for _ in range(64):
        if length - 2 * radius == cylinder:
            return length
        length = math.nextafter(length, math.inf if length - 2 * radius < cylinder else -math.inf)
    raise SystemExit("urdf_from_description: no exact cylinder length")


def xyz(v):
    return " ".join(repr(float(v.get(k, 0.0))) for k in "xyz")


def main():
    config, out = sys.argv[1], sys.argv[2]
    d = sinew.describe_robot(config)
    bodies = {b["name"]: b for b in d["bodies"]}
    frames = {d["torso"]: {"x": 0.0, "y": 0.0, "z": 0.0}}  # the root link's frame: the world's
    lines = ['<?xml version="1.0"?>',
             f"<!-- The robot of {config} as URDF, written by scripts/urdf_from_description.py:",
             "     sinew.robot_from_urdf(this, on_ground=False, self_collision="
             f"{d.get('self_collision', True)}) gives back its description bit for bit. -->",
             f'<robot name="{d["torso"]}_robot">']

    def link(name):
        b = bodies[name]
        if b.get("z_axis") or b.get("mass_offset"):
            raise SystemExit(f"urdf_from_description: {name}: turned bodies and mass offsets "
                             "are not written")
        f = frames[name]
        origin = {k: exact_offset(f[k], b["position"].get(k, 0.0)) for k in "xyz"}
        s = b["size"]
        m = b.get("mass", 1.0)
        if b["shape"] == "box":
            geometry = f'<box size="{xyz(s)}"/>'
            ixx = m / 12 * (s["y"] ** 2 + s["z"] ** 2)
            iyy = m / 12 * (s["x"] ** 2 + s["z"] ** 2)
            izz = m / 12 * (s["x"] ** 2 + s["y"] ** 2)
        elif b["shape"] == "capsule":
            r = s["x"]
            length = exact_length(s["z"], r)
            geometry = f'<cylinder radius="{r!r}" length="{length!r}"/>'
            ixx = iyy = m / 12 * (3 * r * r + length * length)
            izz = m / 2 * r * r
        else:
            r = s["x"]
            geometry = f'<sphere radius="{r!r}"/>'
            ixx = iyy = izz = 2 / 5 * m * r * r
        o = xyz(origin)
        lines.extend([
            f'  <link name="{name}">',
            f'    <inertial><origin xyz="{o}"/><mass value="{m!r}"/>'
            f'<inertia ixx="{ixx!r}" iyy="{iyy!r}" izz="{izz!r}" ixy="0" ixz="0" iyz="0"/>'
            '</inertial>',
            f'    <collision><origin xyz="{o}"/><geometry>{geometry}</geometry></collision>',
            "  </link>"])

    link(d["torso"])
    for j in d["joints"]:
        parent = frames[j["parent"]]
        a = j["anchor"]
        origin = xyz({k: exact_offset(parent[k], a.get(k, 0.0)) for k in "xyz"})
        frames[j["child"]] = {k: a.get(k, 0.0) for k in "xyz"}
        limit = (f'effort="{j.get("max_force", 10.0)!r}" velocity="{j.get("max_speed", 10.0)!r}"')
        if j.get("type", "universal") == "universal":
            middle = f'{j["name"]}_middle'
            lines.extend([
                f'  <joint name="{j["name"]}_1" type="revolute">',
                f'    <parent link="{j["parent"]}"/><child link="{middle}"/><origin xyz="{origin}"/>',
                f'    <axis xyz="{xyz(j["axis1"])}"/>'
                f'<limit lower="{j["lo1"]!r}" upper="{j["hi1"]!r}" {limit}/>',
                "  </joint>",
                f'  <link name="{middle}"/>',
                f'  <joint name="{j["name"]}_2" type="revolute">',
                f'    <parent link="{middle}"/><child link="{j["child"]}"/>',
                f'    <axis xyz="{xyz(j["axis2"])}"/>'
                f'<limit lower="{j["lo2"]!r}" upper="{j["hi2"]!r}" {limit}/>',
                "  </joint>"])
        elif j["type"] == "hinge" and j.get("drive", "position") == "position":
            lines.extend([
                f'  <joint name="{j["name"]}" type="revolute">',
                f'    <parent link="{j["parent"]}"/><child link="{j["child"]}"/><origin xyz="{origin}"/>',
                f'    <axis xyz="{xyz(j["axis1"])}"/>'
                f'<limit lower="{j["lo1"]!r}" upper="{j["hi1"]!r}" {limit}/>',
                "  </joint>"])
        else:
            raise SystemExit(f"urdf_from_description: joint {j['name']}: only universal joints "
                             "and position hinges are written")
        link(j["child"])
    lines.append("</robot>")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"urdf_from_description: wrote {out} ({len(bodies)} links, {len(d['joints'])} joints)")


if __name__ == "__main__":
    main()
