<?xml version="1.0"?>
<!-- quadrotor_paper quadrotor: 1.86 kg, X frame with 0.225 m arms; body origin = centre of mass; landing
     skids with collision boxes whose bottom is 0.15 m below the origin (gear height). -->
<robot name="quadrotor_paper">
  <material name="carbon"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="prop"><color rgba="0.8 0.8 0.85 0.6"/></material>
  <material name="red"><color rgba="0.85 0.1 0.1 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.86"/>
      <inertia ixx="0.024" ixy="0" ixz="0" iyy="0.024" iyz="0" izz="0.043"/>
    </inertial>
    <!-- contact coefficients: config/sim.yaml skid_friction, skid_restitution (sim/world.py) -->
    <!-- body -->
    <visual><geometry><box size="0.18 0.12 0.07"/></geometry><material name="carbon"/></visual>
    <visual><origin xyz="0.08 0 0.04"/><geometry><box size="0.04 0.04 0.02"/></geometry>
      <material name="red"/></visual>
    <collision><geometry><box size="0.18 0.12 0.07"/></geometry></collision>
    <!-- arms (visual) at 45 deg, rotors at the ends -->
    <visual><origin rpy="0 0 0.7854"/><geometry><box size="0.45 0.025 0.015"/></geometry>
      <material name="carbon"/></visual>
    <visual><origin rpy="0 0 -0.7854"/><geometry><box size="0.45 0.025 0.015"/></geometry>
      <material name="carbon"/></visual>
    <visual><origin xyz="0.1591 0.1591 0.03"/><geometry><cylinder radius="0.12" length="0.005"/></geometry>
      <material name="prop"/></visual>
    <collision><origin xyz="0.1591 0.1591 0.02"/><geometry><cylinder radius="0.03" length="0.03"/></geometry></collision>
    <visual><origin xyz="0.1591 -0.1591 0.03"/><geometry><cylinder radius="0.12" length="0.005"/></geometry>
      <material name="prop"/></visual>
    <collision><origin xyz="0.1591 -0.1591 0.02"/><geometry><cylinder radius="0.03" length="0.03"/></geometry></collision>
    <visual><origin xyz="-0.1591 0.1591 0.03"/><geometry><cylinder radius="0.12" length="0.005"/></geometry>
      <material name="prop"/></visual>
    <collision><origin xyz="-0.1591 0.1591 0.02"/><geometry><cylinder radius="0.03" length="0.03"/></geometry></collision>
    <visual><origin xyz="-0.1591 -0.1591 0.03"/><geometry><cylinder radius="0.12" length="0.005"/></geometry>
      <material name="prop"/></visual>
    <collision><origin xyz="-0.1591 -0.1591 0.02"/><geometry><cylinder radius="0.03" length="0.03"/></geometry></collision>
    <!-- landing gear: struts (visual) and skids (collision, bottom at z = -0.15) -->
    <visual><origin xyz="0 0.11 -0.0825"/><geometry><box size="0.02 0.02 0.095"/></geometry>
      <material name="carbon"/></visual>
    <visual><origin xyz="0 -0.11 -0.0825"/><geometry><box size="0.02 0.02 0.095"/></geometry>
      <material name="carbon"/></visual>
    <visual><origin xyz="0 0.11 -0.14"/><geometry><box size="0.26 0.02 0.02"/></geometry>
      <material name="carbon"/></visual>
    <visual><origin xyz="0 -0.11 -0.14"/><geometry><box size="0.26 0.02 0.02"/></geometry>
      <material name="carbon"/></visual>
    <collision><origin xyz="0 0.11 -0.14"/><geometry><box size="0.26 0.02 0.02"/></geometry></collision>
    <collision><origin xyz="0 -0.11 -0.14"/><geometry><box size="0.26 0.02 0.02"/></geometry></collision>
  </link>
  <!-- tag under the body, facing down, for the platform's upward camera (textured at
       load time; 0.20 m outer size = 0.16 m black square) -->
  <link name="tag">
    <inertial><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
    <visual><geometry><mesh filename="meshes/tag_quad.obj" scale="0.20 0.20 1"/></geometry></visual>
  </link>
  <joint name="tag_joint" type="fixed">
    <parent link="base_link"/><child link="tag"/>
    <origin xyz="0 0 -0.0355" rpy="3.14159265 0 0"/>
  </joint>
</robot>
