<?xml version="1.0"?>
<!--
Power wheelchair (mid/rear-wheel-drive base, two front swivel casters), generated to agree with
wheelchair_gym.robots.POWER_WHEELCHAIR (every number below comes from there or is an
assumption stated next to it). Drive wheel radius and track after the RIC/NURIC wheelchair
URDF (docs/robots.md §3).

Frames: x forward, y left, z up. base_link origin = drive-axle midpoint at wheel-centre height,
so the floor is at z = -R = -0.17 m and the base pose PyBullet reports is the axle midpoint
(the base_link CoG sits there too, by symmetry of the drive unit).

Masses (params.chassis_mass = 70 kg = everything except the drive wheels and
the user; docs/robots.md §3: chassis + 2 x 12 V batteries ~70 kg):
  drive unit (2 motors + gearboxes)  12 kg  (assumption)
  battery box (2 x 12 V, 24 V)       24 kg  (docs/robots.md §3: batteries 20-27 kg; position
                                                  solved so the chassis CoG is at params)
  frame (perimeter tube frame)       12 kg  (remainder)
  seat (pan + cushion + mounting)    10 kg  (assumption)
  backrest                           6 kg  (assumption)
  footrest                           2 kg  (assumption)
  casters 2 x (fork + wheel)         2 x (0.8 + 1.2) kg (assumption: 8" caster)
  drive wheels                       2 x 3 kg (params.wheel_mass)
  user                               75 kg seated user by default (payload_range nominal);
                                     wheelchair_gym.pybullet_sim.urdf_with_payload rewrites it
Chassis composite (casters trailing): CoG x = 0.2 m ahead of the axle,
0.3 m above the floor (= params). Its yaw inertia about its CoG is
5.2357 kg m^2 from the parts below, and each drive wheel carries
0.05895 kg m^2 of yaw inertia beyond params' m r^2/4 (see the wheel links), so
the chassis + wheels contribute 5.3536 kg m^2, the value of
params.chassis_inertia_zz (5.3536 kg m^2), so both models agree.
Casters: radius 0.1 m, contact 0.58 m ahead of the drive axle (params.caster_x)
at y = +-0.24 m (params.caster_half_track), trail 0.05 m, swivel
axis 0.25 m above the floor.
Drive wheels: r = 0.17 m, track 0.54 m. Seat top 0.5
m above the floor, seat centre 0.22 m ahead of the axle
(params.payload_origin_x). Load with URDF_USE_IMPLICIT_CYLINDER and URDF_USE_INERTIA_FROM_FILE.
-->
<robot name="power_wheelchair">
  <material name="frame"><color rgba="0.2 0.2 0.22 1"/></material>
  <material name="rubber"><color rgba="0.08 0.08 0.08 1"/></material>
  <material name="motor"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="battery"><color rgba="0.15 0.35 0.7 1"/></material>
  <material name="steel"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="upholstery"><color rgba="0.1 0.12 0.2 1"/></material>
  <material name="user"><color rgba="0.85 0.6 0.45 1"/></material>
  <link name="base_link">
    <inertial>
      <!-- base_link = drive unit: two 24 V motor + gearbox units (assumption) of 6 kg, cylinders r=0.06 m, length 0.2 m along y at y = +-0.14 m; CoG on the axle midpoint by symmetry, so the base pose PyBullet reports IS the axle midpoint. ixx = izz = 2[m(3r^2+l^2)/12 + m y^2], iyy = 2 m r^2/2 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.286" ixy="0" ixz="0" iyy="0.0216" iyz="0" izz="0.286"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.14 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="motor"/>
    </visual>
    <visual>
      <origin xyz="0 0.14 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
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
      <!-- params.wheel_mass = 3 kg on the axle. iyy (spin) = params.wheel_spin_inertia = 0.16 kg m^2 (wheel + reflected rotor inertia, see params.py). ixx = izz = m(3r^2+w^2)/12 (disc r=0.17 m, w=0.05 m) + (iyy - m r^2/2)/2: the reflected rotor inertia beyond the disc's own m r^2/2 enters as an equivalent thin disc (transverse = half its spin inertia), because PyBullet zeroes a tensor that breaks the triangle inequality iyy <= ixx + izz -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.080625" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.080625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.17" length="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.17" length="0.002"/></geometry>
    </collision>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <!-- drive wheel centre at y = -params.half_track = -0.27 m; +rotation about +y drives forward -->
    <parent link="base_link"/>
    <child link="wheel_right"/>
    <origin xyz="0 -0.27 0" rpy="0 0 0"/>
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
      <!-- params.wheel_mass = 3 kg on the axle. iyy (spin) = params.wheel_spin_inertia = 0.16 kg m^2 (wheel + reflected rotor inertia, see params.py). ixx = izz = m(3r^2+w^2)/12 (disc r=0.17 m, w=0.05 m) + (iyy - m r^2/2)/2: the reflected rotor inertia beyond the disc's own m r^2/2 enters as an equivalent thin disc (transverse = half its spin inertia), because PyBullet zeroes a tensor that breaks the triangle inequality iyy <= ixx + izz -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.080625" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.080625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.17" length="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.17" length="0.002"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <!-- drive wheel centre at y = +params.half_track = 0.27 m; +rotation about +y drives forward -->
    <parent link="base_link"/>
    <child link="wheel_left"/>
    <origin xyz="0 0.27 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="frame_joint" type="fixed">
    <!-- deck 0.11-0.17 m above the floor -->
    <parent link="base_link"/>
    <child link="frame"/>
    <origin xyz="0.29 0 -0.03" rpy="0 0 0"/>
  </joint>

  <link name="frame">
    <inertial>
      <!-- perimeter tube frame m=12 kg, a=0.82 m long, b=0.46 m wide, as four slender rods (mass per length 4.6875 kg/m): ixx = 2 m_a b^2/4 + 2 m_b b^2/12, iyy = 2 m_a a^2/12 + 2 m_b a^2/4, izz = ixx + iyy (m_a = 3.84375, m_b = 2.15625 kg); collision/visual: the deck box -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.482712" ixy="0" ixz="0" iyy="1.15569" iyz="0" izz="1.6384"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.82 0.46 0.06"/></geometry>
      <material name="frame"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.82 0.46 0.06"/></geometry>
    </collision>
  </link>

  <joint name="battery_joint" type="fixed">
    <!-- battery box position solved so the chassis composite CoG matches params: centre 0.193333 m ahead of the axle, 0.209583-0.409583 m above the floor (on a tray above the deck, under the seat) -->
    <parent link="frame"/>
    <child link="battery"/>
    <origin xyz="-0.0966667 0 0.169583" rpy="0 0 0"/>
  </joint>

  <link name="battery">
    <inertial>
      <!-- solid box m=24 kg, 0.25 x 0.35 x 0.2 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="24"/>
      <inertia ixx="0.325" ixy="0" ixz="0" iyy="0.205" iyz="0" izz="0.37"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.35 0.2"/></geometry>
      <material name="battery"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.35 0.2"/></geometry>
    </collision>
  </link>

  <joint name="seat_joint" type="fixed">
    <!-- seat centre = payload reference point (params.payload_origin_x) -->
    <parent link="frame"/>
    <child link="seat"/>
    <origin xyz="-0.07 0 0.32" rpy="0 0 0"/>
  </joint>

  <link name="seat">
    <inertial>
      <!-- solid box m=10 kg, 0.46 x 0.46 x 0.08 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.181667" ixy="0" ixz="0" iyy="0.181667" iyz="0" izz="0.352667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.46 0.46 0.08"/></geometry>
      <material name="upholstery"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.46 0.46 0.08"/></geometry>
    </collision>
  </link>

  <joint name="backrest_joint" type="fixed">
    <parent link="seat"/>
    <child link="backrest"/>
    <origin xyz="-0.26 0 0.29" rpy="0 0 0"/>
  </joint>

  <link name="backrest">
    <inertial>
      <!-- solid box m=6 kg, 0.06 x 0.46 x 0.5 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.2308" ixy="0" ixz="0" iyy="0.1268" iyz="0" izz="0.1076"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.46 0.5"/></geometry>
      <material name="upholstery"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.46 0.5"/></geometry>
    </collision>
  </link>

  <joint name="footrest_joint" type="fixed">
    <parent link="frame"/>
    <child link="footrest"/>
    <origin xyz="0.49 0 -0.025" rpy="0 0 0"/>
  </joint>

  <link name="footrest">
    <inertial>
      <!-- solid box m=2 kg, 0.2 x 0.4 x 0.03 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0268167" ixy="0" ixz="0" iyy="0.00681667" iyz="0" izz="0.0333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.4 0.03"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.4 0.03"/></geometry>
    </collision>
  </link>

  <joint name="caster_right_swivel" type="continuous">
    <!-- swivel axis at x = 0.63 m, y = -0.24 m, 0.25 m above the floor; zero friction (docs/pybullet.md §2) -->
    <parent link="frame"/>
    <child link="caster_right_fork"/>
    <origin xyz="0.34 -0.24 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="caster_right_fork">
    <inertial>
      <!-- solid box m=0.8 kg, 0.07 x 0.06 x 0.16 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 (fork + swivel bearing) -->
      <origin xyz="-0.025 0 -0.075" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00194667" ixy="0" ixz="0" iyy="0.00203333" iyz="0" izz="0.000566667"/>
    </inertial>
    <visual>
      <origin xyz="-0.025 0 -0.075" rpy="0 0 0"/>
      <geometry><box size="0.07 0.06 0.16"/></geometry>
      <material name="steel"/>
    </visual>
  </link>

  <joint name="caster_right_axle" type="continuous">
    <!-- trail 0.05 m: the contact point sits at x = 0.58 m = params.caster_x when the caster trails for forward motion -->
    <parent link="caster_right_fork"/>
    <child link="caster_right_wheel"/>
    <origin xyz="-0.05 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="caster_right_wheel">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
    </contact>
    <inertial>
      <!-- solid caster wheel m=1.2 kg, r=0.1 m, w=0.05 m: iyy = m r^2/2, ixx = izz = m(3r^2+w^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00325" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.00325"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.1" length="0.002"/></geometry>
    </collision>
  </link>

  <joint name="caster_left_swivel" type="continuous">
    <!-- swivel axis at x = 0.63 m, y = 0.24 m, 0.25 m above the floor; zero friction (docs/pybullet.md §2) -->
    <parent link="frame"/>
    <child link="caster_left_fork"/>
    <origin xyz="0.34 0.24 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="caster_left_fork">
    <inertial>
      <!-- solid box m=0.8 kg, 0.07 x 0.06 x 0.16 m: ixx = m(ly^2+lz^2)/12, iyy = m(lx^2+lz^2)/12, izz = m(lx^2+ly^2)/12 (fork + swivel bearing) -->
      <origin xyz="-0.025 0 -0.075" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00194667" ixy="0" ixz="0" iyy="0.00203333" iyz="0" izz="0.000566667"/>
    </inertial>
    <visual>
      <origin xyz="-0.025 0 -0.075" rpy="0 0 0"/>
      <geometry><box size="0.07 0.06 0.16"/></geometry>
      <material name="steel"/>
    </visual>
  </link>

  <joint name="caster_left_axle" type="continuous">
    <!-- trail 0.05 m: the contact point sits at x = 0.58 m = params.caster_x when the caster trails for forward motion -->
    <parent link="caster_left_fork"/>
    <child link="caster_left_wheel"/>
    <origin xyz="-0.05 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="caster_left_wheel">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0"/>
      <spinning_friction value="0"/>
    </contact>
    <inertial>
      <!-- solid caster wheel m=1.2 kg, r=0.1 m, w=0.05 m: iyy = m r^2/2, ixx = izz = m(3r^2+w^2)/12 -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00325" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.00325"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <!-- collision: a 2 mm wide implicit cylinder in the wheel's mid-plane. PyBullet's implicit cylinder touches a plane at one END of its axis (the sign of a ~0 number picks which), which moved each contact by half the tyre width and made a straight run drift 28 deg in 3 s (lab DDMR); a thin disc keeps the contact in the mid-plane (drift < 1 deg) -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.1" length="0.002"/></geometry>
    </collision>
  </link>

  <joint name="user_joint" type="fixed">
    <!-- rewritten by urdf_with_payload: origin = user CoG = seat centre + (offset_x, offset_y) at Payload.height above the floor (default 0.75 m, USER_COG_HEIGHT) -->
    <parent link="seat"/>
    <child link="user"/>
    <origin xyz="0 0 0.29" rpy="0 0 0"/>
  </joint>

  <link name="user">
    <inertial>
      <!-- default: seated_user(75): inertia_zz = m (0.4^2+0.45^2)/12 = 2.26563 kg m^2 (robots.USER_INERTIA_PER_KG); ixx = iyy = izz (assumption; Payload carries only the yaw inertia) -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="75"/>
      <inertia ixx="2.26563" ixy="0" ixz="0" iyy="2.26563" iyz="0" izz="2.26563"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.45 0.5"/></geometry>
      <material name="user"/>
    </visual>
  </link>

</robot>
