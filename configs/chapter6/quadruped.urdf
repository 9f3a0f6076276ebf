<?xml version="1.0"?>
<!-- The robot of configs/chapter6/dmm_sinusoid.yaml as URDF, written by scripts/urdf_from_description.py:
     sinew.robot_from_urdf(this, on_ground=False, self_collision=True) gives back its description bit for bit. -->
<robot name="torso_robot">
  <link name="torso">
    <inertial><origin xyz="0.0 0.0 0.221"/><mass value="1"/><inertia ixx="0.005416666666666667" iyy="0.007708333333333333" izz="0.012708333333333332" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 0.221"/><geometry><box size="0.3 0.25 0.05"/></geometry></collision>
  </link>
  <joint name="front_left_hip_1" type="revolute">
    <parent link="torso"/><child link="front_left_hip_middle"/><origin xyz="0.13 0.145 0.221"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_left_hip_middle"/>
  <joint name="front_left_hip_2" type="revolute">
    <parent link="front_left_hip_middle"/><child link="front_left_upper"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_left_upper">
    <inertial><origin xyz="0.0 0.0 -0.05000000000000002"/><mass value="0.15"/><inertia ixx="0.00026000000000000003" iyy="0.00026000000000000003" izz="3e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05000000000000002"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
  <joint name="front_left_knee_1" type="revolute">
    <parent link="front_left_upper"/><child link="front_left_knee_middle"/><origin xyz="0.0 0.0 -0.1"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_left_knee_middle"/>
  <joint name="front_left_knee_2" type="revolute">
    <parent link="front_left_knee_middle"/><child link="front_left_lower"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_left_lower">
    <inertial><origin xyz="0.0 0.0 -0.05"/><mass value="0.1"/><inertia ixx="0.00017333333333333336" iyy="0.00017333333333333336" izz="2e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
  <joint name="front_right_hip_1" type="revolute">
    <parent link="torso"/><child link="front_right_hip_middle"/><origin xyz="0.13 -0.145 0.221"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_right_hip_middle"/>
  <joint name="front_right_hip_2" type="revolute">
    <parent link="front_right_hip_middle"/><child link="front_right_upper"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_right_upper">
    <inertial><origin xyz="0.0 0.0 -0.05000000000000002"/><mass value="0.15"/><inertia ixx="0.00026000000000000003" iyy="0.00026000000000000003" izz="3e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05000000000000002"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
  <joint name="front_right_knee_1" type="revolute">
    <parent link="front_right_upper"/><child link="front_right_knee_middle"/><origin xyz="0.0 0.0 -0.1"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_right_knee_middle"/>
  <joint name="front_right_knee_2" type="revolute">
    <parent link="front_right_knee_middle"/><child link="front_right_lower"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="front_right_lower">
    <inertial><origin xyz="0.0 0.0 -0.05"/><mass value="0.1"/><inertia ixx="0.00017333333333333336" iyy="0.00017333333333333336" izz="2e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
  <joint name="rear_left_hip_1" type="revolute">
    <parent link="torso"/><child link="rear_left_hip_middle"/><origin xyz="-0.13 0.145 0.221"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_left_hip_middle"/>
  <joint name="rear_left_hip_2" type="revolute">
    <parent link="rear_left_hip_middle"/><child link="rear_left_upper"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_left_upper">
    <inertial><origin xyz="0.0 0.0 -0.05000000000000002"/><mass value="0.15"/><inertia ixx="0.00026000000000000003" iyy="0.00026000000000000003" izz="3e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05000000000000002"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
  <joint name="rear_left_knee_1" type="revolute">
    <parent link="rear_left_upper"/><child link="rear_left_knee_middle"/><origin xyz="0.0 0.0 -0.1"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_left_knee_middle"/>
  <joint name="rear_left_knee_2" type="revolute">
    <parent link="rear_left_knee_middle"/><child link="rear_left_lower"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_left_lower">
    <inertial><origin xyz="0.0 0.0 -0.05"/><mass value="0.1"/><inertia ixx="0.00017333333333333336" iyy="0.00017333333333333336" izz="2e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
  <joint name="rear_right_hip_1" type="revolute">
    <parent link="torso"/><child link="rear_right_hip_middle"/><origin xyz="-0.13 -0.145 0.221"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_right_hip_middle"/>
  <joint name="rear_right_hip_2" type="revolute">
    <parent link="rear_right_hip_middle"/><child link="rear_right_upper"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_right_upper">
    <inertial><origin xyz="0.0 0.0 -0.05000000000000002"/><mass value="0.15"/><inertia ixx="0.00026000000000000003" iyy="0.00026000000000000003" izz="3e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05000000000000002"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
  <joint name="rear_right_knee_1" type="revolute">
    <parent link="rear_right_upper"/><child link="rear_right_knee_middle"/><origin xyz="0.0 0.0 -0.1"/>
    <axis xyz="0.0 1.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_right_knee_middle"/>
  <joint name="rear_right_knee_2" type="revolute">
    <parent link="rear_right_knee_middle"/><child link="rear_right_lower"/>
    <axis xyz="1.0 0.0 0.0"/><limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="0.7" velocity="6"/>
  </joint>
  <link name="rear_right_lower">
    <inertial><origin xyz="0.0 0.0 -0.05"/><mass value="0.1"/><inertia ixx="0.00017333333333333336" iyy="0.00017333333333333336" izz="2e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0 0.0 -0.05"/><geometry><cylinder radius="0.02" length="0.14"/></geometry></collision>
  </link>
</robot>
