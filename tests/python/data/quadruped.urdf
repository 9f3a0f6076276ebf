<?xml version="1.0"?>
<!-- A four-legged robot written for the Python package's tests (tests/python/test_urdf.py):
     a box torso, hips of two revolute joints through a link without a collision shape
     (a universal joint), cylinder thighs and shins, knees of one revolute joint. -->
<robot name="test_quadruped">
  <link name="torso">
    <inertial><mass value="2.0"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.4 0.2 0.05"/></geometry></collision>
  </link>
  <joint name="fl_hip_pitch" type="revolute">
    <parent link="torso"/><child link="fl_hip"/><origin xyz="0.15 0.1 -0.03"/>
    <axis xyz="0 1 0"/><limit lower="-0.8" upper="0.8" effort="4" velocity="6"/>
  </joint>
  <link name="fl_hip"/>
  <joint name="fl_hip_roll" type="revolute">
    <parent link="fl_hip"/><child link="fl_thigh"/>
    <axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="4" velocity="6"/>
  </joint>
  <link name="fl_thigh">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.02" length="0.12"/></geometry></collision>
  </link>
  <joint name="fl_knee" type="revolute">
    <parent link="fl_thigh"/><child link="fl_shin"/><origin xyz="0 0 -0.12"/>
    <axis xyz="0 1 0"/><limit lower="-1.2" upper="0.2" effort="3" velocity="6"/>
  </joint>
  <link name="fl_shin">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.015" length="0.12"/></geometry></collision>
  </link>
  <joint name="fr_hip_pitch" type="revolute">
    <parent link="torso"/><child link="fr_hip"/><origin xyz="0.15 -0.1 -0.03"/>
    <axis xyz="0 1 0"/><limit lower="-0.8" upper="0.8" effort="4" velocity="6"/>
  </joint>
  <link name="fr_hip"/>
  <joint name="fr_hip_roll" type="revolute">
    <parent link="fr_hip"/><child link="fr_thigh"/>
    <axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="4" velocity="6"/>
  </joint>
  <link name="fr_thigh">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.02" length="0.12"/></geometry></collision>
  </link>
  <joint name="fr_knee" type="revolute">
    <parent link="fr_thigh"/><child link="fr_shin"/><origin xyz="0 0 -0.12"/>
    <axis xyz="0 1 0"/><limit lower="-1.2" upper="0.2" effort="3" velocity="6"/>
  </joint>
  <link name="fr_shin">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.015" length="0.12"/></geometry></collision>
  </link>
  <joint name="hl_hip_pitch" type="revolute">
    <parent link="torso"/><child link="hl_hip"/><origin xyz="-0.15 0.1 -0.03"/>
    <axis xyz="0 1 0"/><limit lower="-0.8" upper="0.8" effort="4" velocity="6"/>
  </joint>
  <link name="hl_hip"/>
  <joint name="hl_hip_roll" type="revolute">
    <parent link="hl_hip"/><child link="hl_thigh"/>
    <axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="4" velocity="6"/>
  </joint>
  <link name="hl_thigh">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.02" length="0.12"/></geometry></collision>
  </link>
  <joint name="hl_knee" type="revolute">
    <parent link="hl_thigh"/><child link="hl_shin"/><origin xyz="0 0 -0.12"/>
    <axis xyz="0 1 0"/><limit lower="-1.2" upper="0.2" effort="3" velocity="6"/>
  </joint>
  <link name="hl_shin">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.015" length="0.12"/></geometry></collision>
  </link>
  <joint name="hr_hip_pitch" type="revolute">
    <parent link="torso"/><child link="hr_hip"/><origin xyz="-0.15 -0.1 -0.03"/>
    <axis xyz="0 1 0"/><limit lower="-0.8" upper="0.8" effort="4" velocity="6"/>
  </joint>
  <link name="hr_hip"/>
  <joint name="hr_hip_roll" type="revolute">
    <parent link="hr_hip"/><child link="hr_thigh"/>
    <axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="4" velocity="6"/>
  </joint>
  <link name="hr_thigh">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.02" length="0.12"/></geometry></collision>
  </link>
  <joint name="hr_knee" type="revolute">
    <parent link="hr_thigh"/><child link="hr_shin"/><origin xyz="0 0 -0.12"/>
    <axis xyz="0 1 0"/><limit lower="-1.2" upper="0.2" effort="3" velocity="6"/>
  </joint>
  <link name="hr_shin">
    <inertial><origin xyz="0 0 -0.06"/><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06"/><geometry><cylinder radius="0.015" length="0.12"/></geometry></collision>
  </link>
</robot>
