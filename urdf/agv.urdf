<?xml version="1.0"?>
<!-- AGV with a two-axis tilting deck. Base origin on the ground under the chassis centre,
     x forward. Deck: 0.58 x 0.58 m on a 0.18 m pedestal, pitch joint (about y) then roll
     joint (about x), pivot 0.58 m above the ground, so that the deck clears the chassis
     at 30 deg; the deck's top surface is 0.03 m above the pivot (0.61 m).
     The deck tag (tag36h11, 0.40 m black square, 0.50 m with its white border) lies on the
     deck on a UV-mapped quad, textured at load time. The upward camera sits on the rear of
     the chassis, looking backwards and 30 deg up. -->
<robot name="agv">
  <material name="body"><color rgba="0.95 0.75 0.1 1"/></material>
  <material name="dark"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="deck"><color rgba="0.6 0.6 0.6 1"/></material>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.25"/><mass value="150"/>
      <inertia ixx="9" ixy="0" ixz="0" iyy="14" iyz="0" izz="19"/></inertial>
    <visual><origin xyz="0 0 0.25"/><geometry><box size="1.0 0.7 0.3"/></geometry>
      <material name="body"/></visual>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="1.0 0.7 0.3"/></geometry></collision>
    <visual><origin xyz="0.35 0.38 0.12" rpy="1.5708 0 0"/><geometry><cylinder radius="0.12" length="0.08"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="0.35 -0.38 0.12" rpy="1.5708 0 0"/><geometry><cylinder radius="0.12" length="0.08"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="-0.35 0.38 0.12" rpy="1.5708 0 0"/><geometry><cylinder radius="0.12" length="0.08"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="-0.35 -0.38 0.12" rpy="1.5708 0 0"/><geometry><cylinder radius="0.12" length="0.08"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="0 0 0.49"/><geometry><cylinder radius="0.05" length="0.18"/></geometry><material name="dark"/></visual>
  </link>
  <link name="deck_gimbal">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="deck_pitch" type="revolute">
    <parent link="base_link"/><child link="deck_gimbal"/>
    <origin xyz="0 0 0.58"/><axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="0.7" effort="400" velocity="10"/>
  </joint>
  <link name="deck">
    <inertial><origin xyz="0 0 0.015"/><mass value="3.0"/>
      <inertia ixx="0.085" ixy="0" ixz="0" iyy="0.085" iyz="0" izz="0.17"/></inertial>
    <!-- contact coefficients: config/sim.yaml skid_friction, skid_restitution (sim/world.py) -->
    <visual><origin xyz="0 0 0.015"/><geometry><box size="0.58 0.58 0.03"/></geometry>
      <material name="deck"/></visual>
    <collision><origin xyz="0 0 0.015"/><geometry><box size="0.58 0.58 0.03"/></geometry></collision>
  </link>
  <joint name="deck_roll" type="revolute">
    <parent link="deck_gimbal"/><child link="deck"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.7" upper="0.7" effort="400" velocity="10"/>
  </joint>
  <link name="deck_tag">
    <inertial><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <visual><geometry><mesh filename="meshes/tag_quad.obj" scale="0.50 0.50 1"/></geometry></visual>
  </link>
  <joint name="deck_tag_joint" type="fixed">
    <parent link="deck"/><child link="deck_tag"/><origin xyz="0 0 0.0305"/>
  </joint>
  <link name="upward_camera">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <visual><geometry><box size="0.03 0.09 0.025"/></geometry><material name="dark"/></visual>
  </link>
  <!-- camera body frame: x along the optical axis (backwards, 30 deg up) -->
  <joint name="upward_camera_joint" type="fixed">
    <parent link="base_link"/><child link="upward_camera"/>
    <origin xyz="-0.48 0 0.43" rpy="0 -0.5236 3.14159265"/>
  </joint>
</robot>
