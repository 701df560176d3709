<?xml version="1.0"?>
<!--
Lab differential-drive robot of thesis 4.5.2, generated to agree with
wheelchair_gym.robots.LAB_DDMR (every number below comes from there or is an
assumption stated next to it).

Frames: x forward, y left, z up. base_link origin = drive-axle midpoint at wheel-centre height,
so the floor is at z = -R = -0.06 m and the base pose PyBullet reports is the axle midpoint
(the base_link CoG sits there too, by symmetry of the drive unit).

Masses (params.chassis_mass = 2.5 kg = everything except the drive wheels and
the payload):
  drive unit (2 gearmotors)   0.5 kg
  body (0.20 m cube)          1.25 kg  (0.665675 kg aluminium sheet as a thin-walled
                                       cube + 0.584325 kg electronics as a solid cube)
  battery (12 V 6 Ah pack)    0.7 kg  (position solved so the chassis CoG is at params)
  caster fork + wheel         0.03 + 0.02 kg
  drive wheels                2 x 0.15 kg
  payload                     0 kg by default; wheelchair_gym.pybullet_sim.urdf_with_payload rewrites it
Chassis composite (casters trailing): CoG x = 0.03 m ahead of the axle,
0.1 m above the floor, yaw inertia about its CoG
0.015721 kg m^2 = params.chassis_inertia_zz - 2 x 0.000472812: the
drive wheels carry 0.000472812 kg m^2 each of yaw inertia beyond params' m r^2/4
(see the wheel links), and the sheet/electronics split above is solved so that the whole robot's
yaw inertia about the axle midpoint equals RobotParams.rigid_body().inertia_p.
Caster: contact 0.13 m ahead of the axle (params.caster_x), trail 0.02 m.
Drive wheels: r = 0.06 m, track 0.235 m (params). Load with
URDF_USE_IMPLICIT_CYLINDER and URDF_USE_INERTIA_FROM_FILE.
-->
<robot name="lab_ddmr">
  <material name="aluminium"><color rgba="0.75 0.77 0.8 1"/></material>
  <material name="rubber"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="motor"><color rgba="0.3 0.3 0.35 1"/></material>
  <material name="battery"><color rgba="0.15 0.35 0.7 1"/></material>
  <material name="steel"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="payload"><color rgba="0.85 0.45 0.1 1"/></material>
  <link name="base_link">
    <inertial>
      <!-- base_link = drive unit: two 12 V gearmotors (assumption) of 0.25 kg, cylinders r=0.0185 m, length 0.07 m along y at y = +-0.055 m; CoG on the axle midpoint by symmetry, so the base pose PyBullet reports IS the axle midpoint. ixx = izz = 2[m(3r^2+l^2)/12 + m y^2], iyy = 2 m r^2/2 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00175945" ixy="0" ixz="0" iyy="8.55625e-05" iyz="0" izz="0.00175945"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.055 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.0185" length="0.07"/></geometry>
      <material name="motor"/>
    </visual>
    <visual>
      <origin xyz="0 0.055 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.0185" length="0.07"/></geometry>
      <material name="motor"/>
    </visual>
  </link>

  <link name="wheel_right">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
    </contact>
    <inertial>
      <!-- params.wheel_mass = 0.15 kg on the axle. iyy (spin) = params.wheel_spin_inertia = 0.0012 kg m^2 (wheel + reflected rotor inertia, see params.py). ixx = izz = m(3r^2+w^2)/12 (disc r=0.06 m, w=0.025 m) + (iyy - m r^2/2)/2: the reflected rotor inertia beyond the disc's own m r^2/2 enters as an equivalent thin disc (transverse = half its spin inertia), because PyBullet zeroes a tensor that breaks the triangle inequality iyy <= ixx + izz -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.000607812" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.000607812"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.06" length="0.025"/></geometry>
      <material name="rubber"/>
    </visual>
    <!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.06" length="0.002"/></geometry>
    </collision>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <!-- drive wheel centre at y = -params.half_track = -0.1175 m; +rotation about +y drives forward -->
    <parent link="base_link"/>
    <child link="wheel_right"/>
    <origin xyz="0 -0.1175 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="wheel_left">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
    </contact>
    <inertial>
      <!-- params.wheel_mass = 0.15 kg on the axle. iyy (spin) = params.wheel_spin_inertia = 0.0012 kg m^2 (wheel + reflected rotor inertia, see params.py). ixx = izz = m(3r^2+w^2)/12 (disc r=0.06 m, w=0.025 m) + (iyy - m r^2/2)/2: the reflected rotor inertia beyond the disc's own m r^2/2 enters as an equivalent thin disc (transverse = half its spin inertia), because PyBullet zeroes a tensor that breaks the triangle inequality iyy <= ixx + izz -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.000607812" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.000607812"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.06" length="0.025"/></geometry>
      <material name="rubber"/>
    </visual>
    <!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.06" length="0.002"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <!-- drive wheel centre at y = +params.half_track = 0.1175 m; +rotation about +y drives forward -->
    <parent link="base_link"/>
    <child link="wheel_left"/>
    <origin xyz="0 0.1175 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="body_joint" type="fixed">
    <!-- body centre = payload reference point (params.payload_origin_x) -->
    <parent link="base_link"/>
    <child link="body"/>
    <origin xyz="0.03 0 0.08" rpy="0 0 0"/>
  </joint>

  <link name="body">
    <inertial>
      <!-- m = 1.25 kg: 0.665675 kg thin-walled closed cube, I = 5 m a^2/18 about each axis, + 0.584325 kg solid cube, I = m a^2/6; a = 0.2 m. Centre = payload reference point, params.payload_origin_x = 0.03 m; bottom 0.04 m above the floor -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.25"/>
      <inertia ixx="0.0112919" ixy="0" ixz="0" iyy="0.0112919" iyz="0" izz="0.0112919"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
      <material name="aluminium"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
    </collision>
  </link>

  <joint name="battery_joint" type="fixed">
    <!-- battery position solved so the chassis composite CoG matches params: centre 0.0438571 m ahead of the axle, 0.0623214 m above the floor -->
    <parent link="body"/>
    <child link="battery"/>
    <origin xyz="0.0138571 0 -0.0776786" rpy="0 0 0"/>
  </joint>

  <link name="battery">
    <inertial>
      <!-- solid box m=0.7 kg, 0.14 x 0.08 x 0.04 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000466667" ixy="0" ixz="0" iyy="0.00123667" iyz="0" izz="0.00151667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.08 0.04"/></geometry>
      <material name="battery"/>
    </visual>
  </link>

  <joint name="caster_front_swivel" type="continuous">
    <!-- swivel axis at x = 0.15 m, y = 0 m, 0.045 m above the floor; zero friction (docs/pybullet.md §2) -->
    <parent link="body"/>
    <child link="caster_front_fork"/>
    <origin xyz="0.12 0 -0.095" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="caster_front_fork">
    <inertial>
      <!-- solid box m=0.03 kg, 0.02 x 0.03 x 0.025 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 (fork + swivel bearing) -->
      <origin xyz="-0.01 0 -0.0125" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="3.8125e-06" ixy="0" ixz="0" iyy="2.5625e-06" iyz="0" izz="3.25e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.01 0 -0.0125" rpy="0 0 0"/>
      <geometry><box size="0.02 0.03 0.025"/></geometry>
      <material name="steel"/>
    </visual>
  </link>

  <joint name="caster_front_axle" type="continuous">
    <!-- trail 0.02 m: the contact point sits at x = 0.13 m = params.caster_x when the caster trails for forward motion -->
    <parent link="caster_front_fork"/>
    <child link="caster_front_wheel"/>
    <origin xyz="-0.02 0 -0.025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="caster_front_wheel">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
    </contact>
    <inertial>
      <!-- solid caster wheel m=0.02 kg, r=0.02 m, w=0.015 m: iyy = m r^2/2, ixx = izz = m(3r^2+w^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="2.375e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="2.375e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.02" length="0.015"/></geometry>
      <material name="rubber"/>
    </visual>
    <!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.02" length="0.002"/></geometry>
    </collision>
  </link>

  <joint name="payload_joint" type="fixed">
    <!-- rewritten by urdf_with_payload: origin = payload CoG = reference point + (offset_x, offset_y) at Payload.height above the floor (default 0.25 m, the spec's payload_range) -->
    <parent link="body"/>
    <child link="payload"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
  </joint>

  <link name="payload">
    <inertial>
      <!-- mass 0 by default; urdf_with_payload writes Payload.mass and inertia_zz (ixx = iyy = izz = inertia_zz, assumption) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 0.02"/></geometry>
      <material name="payload"/>
    </visual>
  </link>

</robot>
