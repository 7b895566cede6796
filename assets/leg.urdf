<?xml version="1.0"?>
<!--
  softleg: one human leg carrying a payload, in the sagittal plane.

  Conventions (ROS REP 103): x forward, y to the wearer's left, z up; gravity is -z. Every joint
  turns about +y, so a positive angle tips a link's +z axis towards +x (forward).

  Joint coordinates and the paper's angles (Shi & Wijesundara 2026, Sec. 4.1):
    ankle  q = 90 deg - beta    beta: tibia to the horizontal (standing 86, deepest squat 60)
    knee   q = alpha - 180 deg  alpha: interior knee angle (standing 178.4, deepest squat 40)
    hip    q = trunk lean - (ankle q + knee q), set by the wearer to keep balance
  The flexion limits sit exactly at the deepest squat (ankle q upper limit 30 deg, knee q lower
  limit -140 deg) and act as one-sided stops.

  Segments: a 75 kg, 1.75 m adult from Winter, "Biomechanics and Motor Control of Human
  Movement", 4th ed. (2009), Table 4.1: shank 0.0465 of body mass, centre of mass 0.433 of its
  length from the knee, radius of gyration 0.302 of its length; thigh 0.100, 0.433 from the hip,
  0.323; foot 0.0145. The tibia length is the paper's L_T = 0.344 m (Hasegawa et al., its ref. 45);
  the thigh length is Winter's 0.245 of stature (0.429 m); the ankle is 0.07 m above the ground
  (Winter: 0.039 of stature). Long-axis inertias are those of solid cylinders of 45 mm and 70 mm
  radius.

  The payload link lumps the paper's load on one leg, W = 45 kg (the paper's closed-form loads
  use W alone), with its centre of mass 0.45 m above the hip along the link: the wearer leans it
  to put the whole centre of mass over the paper's line of gravity, x1 = 0.048 m in front of the
  ankle. Shapes are URDF's own primitives only (box, cylinder, sphere: `capsule` is not URDF, and
  urdfdom and yourdfpy refuse it), so every URDF reader loads the file; they are drawn, not
  simulated (no collision shapes). The dynamics tags are explicit (no damping, no friction).
-->
<robot name="softleg_leg">
  <link name="foot">
    <inertial>
      <origin xyz="0.08 0 0.035" rpy="0 0 0"/>
      <mass value="1.0875"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.0065" iyz="0" izz="0.0070"/>
    </inertial>
    <visual>
      <origin xyz="0.0825 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.265 0.10 0.07"/></geometry>
    </visual>
  </link>

  <link name="tibia">
    <inertial>
      <!-- 0.433 x 0.344 m below the knee = 0.195 m above the ankle -->
      <origin xyz="0 0 0.19505" rpy="0 0 0"/>
      <mass value="3.4875"/>
      <!-- 3.4875 kg x (0.302 x 0.344 m)^2; long axis: m r^2 / 2, r = 0.045 m -->
      <inertia ixx="0.037628" ixy="0" ixz="0" iyy="0.037628" iyz="0" izz="0.003531"/>
    </inertial>
    <!-- a rod from the ankle to the knee with rounded ends: a cylinder between two spheres -->
    <visual>
      <origin xyz="0 0 0.172" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.254"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.299" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </visual>
  </link>

  <link name="femur">
    <inertial>
      <!-- 0.433 x 0.42875 m below the hip = 0.24310 m above the knee -->
      <origin xyz="0 0 0.24310" rpy="0 0 0"/>
      <mass value="7.5"/>
      <!-- 7.5 kg x (0.323 x 0.42875 m)^2; long axis: m r^2 / 2, r = 0.07 m -->
      <inertia ixx="0.143834" ixy="0" ixz="0" iyy="0.143834" iyz="0" izz="0.018375"/>
    </inertial>
    <!-- a rod from the knee to the hip with rounded ends: a cylinder between two spheres -->
    <visual>
      <origin xyz="0 0 0.214375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.28875"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
    <visual>
      <origin xyz="0 0 0.35875" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </visual>
  </link>

  <link name="payload">
    <inertial>
      <origin xyz="0 0 0.45" rpy="0 0 0"/>
      <mass value="45.0"/>
      <!-- a 0.30 x 0.35 x 0.50 m block: m (b^2 + c^2) / 12 -->
      <inertia ixx="1.396875" ixy="0" ixz="0" iyy="1.275" iyz="0" izz="0.796875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.45" rpy="0 0 0"/>
      <geometry><box size="0.30 0.35 0.50"/></geometry>
    </visual>
    <!-- drawn only: the lower trunk joining the block to the hip (its mass is in the block's) -->
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.20"/></geometry>
    </visual>
  </link>

  <joint name="ankle" type="revolute">
    <parent link="foot"/>
    <child link="tibia"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- beta from 120 deg (q = -30) to the deepest squat, 60 deg (q = +30) -->
    <limit lower="-0.5235988" upper="0.5235988" effort="300" velocity="10"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <joint name="knee" type="revolute">
    <parent link="tibia"/>
    <child link="femur"/>
    <origin xyz="0 0 0.344" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- alpha from the deepest squat, 40 deg (q = -140), to straight, 180 deg (q = 0) -->
    <limit lower="-2.4434610" upper="0.0" effort="400" velocity="10"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <joint name="hip" type="revolute">
    <parent link="femur"/>
    <child link="payload"/>
    <origin xyz="0 0 0.42875" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5235988" upper="3.0543262" effort="500" velocity="10"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
</robot>
