<?xml version="1.0"?>
<!--
  The thesis' Table 4.1 offset crank (K = 0.027 m, L = 0.13 m, O_t = +0.005 m), written by hand,
  NOT by `vengine urdf`, to prove the loader on frames the writer never uses:
  - the crank joint turns about +z (the writer uses -z), with its zero at crank angle 0, not at TDC;
  - the rod's frame has the rod along +x, and its inertial frame is rotated (rpy honoured);
  - the slider's coordinate is the pin's distance from the crank centre;
  - part of the crankshaft's inertia is a flywheel on a fixed joint;
  - the root link is called "ground".
  Masses as examples/engines/table-4-1.toml (assumed: piston 0.30 kg, rod 0.40 kg with its centre
  of mass 40 mm from the big end and 1.5e-3 kg m^2 about it, crankshaft 0.08 kg m^2 in all).
  Frame: x across the cylinder, y along it towards the head, z along the crankshaft.
  Verify it with vengine verify, engine examples/engines/table-4-1.toml and this file as the URDF.
-->
<robot name="table-4-1-handwritten">
  <link name="ground"/>

  <link name="crankshaft">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="crank" type="continuous">
    <parent link="ground"/>
    <child link="crankshaft"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="flywheel">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.025" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="flywheel_mount" type="fixed">
    <parent link="crankshaft"/>
    <child link="flywheel"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- The rod lies along its frame's +x: big end at the origin, small end at (0.13, 0, 0). Its
       inertial frame is turned a quarter turn about z, so the tensor below (slender along the
       inertial frame's y) is the rod's once rotated. -->
  <link name="rod_1">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 1.5707963267948966"/>
      <mass value="0.4"/>
      <inertia ixx="1.5e-3" ixy="0" ixz="0" iyy="7.5e-5" iyz="0" izz="1.5e-3"/>
    </inertial>
  </link>
  <joint name="big_end_1" type="continuous">
    <parent link="crankshaft"/>
    <child link="rod_1"/>
    <!-- crank pin at crank angle 0: straight up from the centre -->
    <origin xyz="0 0.027 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="piston_1">
    <inertial>
      <!-- the piston's centre of mass sits above its pin; it only translates, so this
           does not change its dynamics -->
      <origin xyz="0 0.012 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="2e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="2e-4"/>
    </inertial>
  </link>
  <joint name="slider_1" type="prismatic">
    <parent link="ground"/>
    <child link="piston_1"/>
    <!-- the pin line is x = -O_t -->
    <origin xyz="-0.005 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.09" upper="0.16" effort="1e6" velocity="100"/>
  </joint>

  <loop_joint name="small_end_1" type="revolute">
    <link1 link="rod_1" xyz="0.13 0 0" rpy="0 0 0"/>
    <link2 link="piston_1" xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </loop_joint>
</robot>
