"""sinew.robot_from_urdf: a URDF robot as an ordinary robot description that
the DMM and NEAT networks evolve, and a clear error naming each element it
cannot map."""

import math

import pytest

import sinew
from conftest import SOURCE, sinew_eval

DATA = SOURCE / "tests/python/data"
QUADRUPED = DATA / "quadruped.urdf"


def test_links_and_joints_become_bodies_and_joints():
    d = sinew.robot_from_urdf(QUADRUPED)
    bodies = {b["name"]: b for b in d["bodies"]}
    assert list(bodies) == ["torso", "fl_thigh", "fl_shin", "fr_thigh", "fr_shin", "hl_thigh",
                            "hl_shin", "hr_thigh", "hr_shin"]  # the hips' middle links are not
    assert d["torso"] == "torso"
    torso = bodies["torso"]
    assert torso["shape"] == "box" and torso["mass"] == 2
    assert torso["size"] == {"x": 0.4, "y": 0.2, "z": 0.05}
    # A cylinder of radius 0.015 and length 0.12: a capsule of the same overall length.
    shin = bodies["fl_shin"]
    assert shin["shape"] == "capsule" and shin["size"]["x"] == 0.015
    assert shin["size"]["z"] == pytest.approx(0.09, abs=1e-15)
    # The lowest point (the shins' ends, 0.27 m below the torso) on the ground.
    assert shin["position"]["z"] - shin["size"]["z"] / 2 - 0.015 == pytest.approx(0, abs=1e-12)
    assert torso["position"]["z"] == pytest.approx(0.27, abs=1e-12)
    # Feet (links without children) sense the ground.
    assert [n for n, b in bodies.items() if b.get("touch_sensor")] == \
           ["fl_shin", "fr_shin", "hl_shin", "hr_shin"]
    joints = {j["name"]: j for j in d["joints"]}
    hip = joints["fl_hip_pitch+fl_hip_roll"]  # two revolute joints at one point: a universal
    assert hip["type"] == "universal" and (hip["parent"], hip["child"]) == ("torso", "fl_thigh")
    assert (hip["lo1"], hip["hi1"], hip["lo2"], hip["hi2"]) == (-0.8, 0.8, -0.5, 0.5)
    assert hip["axis1"] == {"x": 0, "y": 1, "z": 0} and hip["axis2"] == {"x": 1, "y": 0, "z": 0}
    assert (hip["max_force"], hip["max_speed"]) == (4, 6)
    knee = joints["fl_knee"]
    assert knee["type"] == "hinge" and (knee["lo1"], knee["hi1"]) == (-1.2, 0.2)
    assert knee["max_force"] == 3 and knee["parent"] == "fl_thigh" and knee["child"] == "fl_shin"
    assert knee["anchor"]["z"] == pytest.approx(0.12, abs=1e-12)


def config(tmp_path, controller_config=None, **scenario):
    d = sinew.robot_from_urdf(QUADRUPED)
    if controller_config is None:
        c = {"name": "urdf", "generations": 3, "ga": {"population": 8}}
    else:
        c = sinew.load_config(controller_config)
        c["generations"] = 3
        c["neat"]["population"] = 8
    c.setdefault("scenario", {})
    c["scenario"].update({"duration": 1, "robot": {"description": d}, **scenario})
    return c


def test_the_dmm_evolves_it_and_evaluations_are_sinew_evals(tmp_path):
    run = sinew.run(config(tmp_path), workers=1, out=tmp_path / "dmm", bar=False)
    g = run.generations
    assert len(g) == 3 and (g["unstable"] == 0).all() and (g["invalid"] == 0).all()
    best = run.best
    assert len(best.genes) == 64  # 4 universal hips x 4 nodes x 4 parameters
    e = sinew.evaluate(run, best)
    assert e.ok and e.fitness == best.fitness and math.isfinite(e.fitness)
    cli = sinew_eval("--config", run.config_file, "--champion", best.path)
    assert cli["fitness"] == e.fitness and cli["metrics"] == e.metrics


def test_a_neat_network_evolves_it(tmp_path):
    run = sinew.run(config(tmp_path, SOURCE / "configs/chapter8/worm_ann.yaml"), workers=1,
                    out=tmp_path / "ann", bar=False)
    assert len(run.generations) == 3 and (run.generations["invalid"] == 0).all()
    assert "neat" in run.best.genome
    assert sinew.evaluate(run, run.best).fitness == run.best.fitness


def urdf(tmp_path, body):
    path = tmp_path / "robot.urdf"
    path.write_text(f'<robot name="r">{body}</robot>')
    return path


BOX = ('<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
       '</inertial><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>')


def two_links(joint):
    return f'<link name="a">{BOX}</link><link name="b">{BOX}</link>{joint}'


@pytest.mark.parametrize("body, message", [
    (two_links('<joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>'
               '<limit lower="0" upper="1" effort="1" velocity="1"/></joint>'),
     r"robot.urdf: joint slide: a prismatic joint; only revolute, continuous and fixed"),
    ('<link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" '
     'ixz="0" iyz="0"/></inertial><collision><geometry><mesh filename="a.stl"/></geometry>'
     '</collision></link>', r"link a: a mesh collision shape"),
    ('<link name="a"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>',
     r"link a: no <inertial> with a positive <mass>"),
    (two_links('<joint name="elbow" type="revolute"><parent link="a"/><child link="b"/>'
               '<limit lower="-3.14" upper="1" effort="1" velocity="1"/></joint>'),
     r"joint elbow: its limits must satisfy"),
    ('<link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" '
     'ixz="0" iyz="0"/></inertial><collision><origin rpy="0 0 0.7854"/><geometry>'
     '<box size="0.1 0.2 0.1"/></geometry></collision></link>',
     r"link a: its box is turned other than by quarter turns"),
    ('<link name="a"', r"robot.urdf: not a URDF robot"),
])
def test_what_it_cannot_map_is_an_error_naming_it(tmp_path, body, message):
    with pytest.raises(sinew.ConfigError, match=message):
        sinew.robot_from_urdf(urdf(tmp_path, body))


def test_a_missing_file(tmp_path):
    with pytest.raises(sinew.ConfigError, match=r"nothing.urdf: no such file"):
        sinew.robot_from_urdf(tmp_path / "nothing.urdf")


def test_quarter_turned_boxes_and_continuous_joints(tmp_path):
    d = sinew.robot_from_urdf(urdf(tmp_path, (
        '<link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" '
        'ixz="0" iyz="0"/></inertial><collision><origin rpy="0 0 1.5707963267948966"/>'
        '<geometry><box size="0.1 0.2 0.3"/></geometry></collision></link>'
        '<link name="b"><inertial><mass value="0.5"/><inertia ixx="1" iyy="1" izz="1" ixy="0" '
        'ixz="0" iyz="0"/></inertial><collision><geometry><sphere radius="0.05"/></geometry>'
        '</collision></link>'
        '<joint name="wheel" type="continuous"><parent link="a"/><child link="b"/>'
        '<origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit effort="2" velocity="5"/></joint>')))
    a, b = d["bodies"]
    assert a["size"] == {"x": 0.2, "y": 0.1, "z": 0.3}  # turned a quarter about z
    assert b["shape"] == "sphere" and b["size"]["x"] == 0.05 and b["touch_sensor"]
    (wheel,) = d["joints"]
    assert wheel["type"] == "hinge" and wheel["drive"] == "velocity"
    assert (wheel["max_force"], wheel["max_speed"]) == (2, 5)
    assert wheel["anchor"]["x"] == pytest.approx(0.2)


CHAPTER6 = SOURCE / "configs/chapter6/quadruped.urdf"
GOLDEN = DATA / "chapter6_golden.champion.json"


def described(d):
    """A description with proto2's defaults written out, for comparing."""
    out = {"torso": d["torso"], "self_collision": d.get("self_collision", True), "bodies": [],
           "joints": []}
    for b in d["bodies"]:
        b = dict(b)
        b.setdefault("touch_sensor", False)
        b["size"] = {k: b["size"].get(k, 0) for k in "xyz"}
        out["bodies"].append(b)
    for j in d["joints"]:
        j = dict(j)
        j.pop("name")  # a universal's name is its two revolute joints'
        out["joints"].append(j)
    return out


def test_the_chapter6_quadruped_as_urdf_is_the_built_in_one(tmp_path):
    built_in = sinew.describe_robot(SOURCE / "configs/chapter6/dmm_sinusoid.yaml")
    urdf_robot = sinew.robot_from_urdf(CHAPTER6, on_ground=False, self_collision=True)
    assert described(urdf_robot) == described(built_in)
    # So the golden chapter 6 evaluation, bit for bit (test_evaluate.py's GOLDEN_FITNESS).
    e = sinew.evaluate({"name": "urdf", "scenario": {"robot": {"description": urdf_robot}}}, GOLDEN)
    assert e.fitness == 0.09554021647745263
    # With the defaults, on the ground (1 mm lower) and without self-collision: another
    # evaluation (docs/python.md gives both).
    on_ground = sinew.robot_from_urdf(CHAPTER6)
    e = sinew.evaluate({"name": "urdf", "scenario": {"robot": {"description": on_ground}}}, GOLDEN)
    assert e.ok and e.fitness == 0.0880268578728493
    # The committed file is what scripts/urdf_from_description.py writes.
    import subprocess
    import sys
    out = tmp_path / "quadruped.urdf"
    subprocess.run([sys.executable, SOURCE / "scripts/urdf_from_description.py",
                    "configs/chapter6/dmm_sinusoid.yaml", out], check=True, cwd=SOURCE,
                   capture_output=True)
    assert out.read_bytes() == CHAPTER6.read_bytes()
