<?xml version="1.0"?>
<!--
  Franka Emika Panda - coactive built-in model.

  Written from the robot's published kinematic parameters: the modified
  Denavit-Hartenberg table of the arm (a = 0, 0, 0, 0.0825, -0.0825, 0, 0.088;
  d = 0.333, 0, 0.316, 0, 0.384, 0, 0; alpha = 0, -pi/2, pi/2, pi/2, -pi/2,
  pi/2, pi/2; flange d = 0.107), the joint position and velocity limits and
  the hand's mounting (rotated -pi/4 about the flange axis, fingers 0.0584 m
  out, tool centre point 0.1034 m out). Link and joint names follow the
  vendor's description, so its MoveIt semantic description (SRDF) applies.

  Collision geometry is simplified primitives (cylinders and boxes, no
  meshes, no visuals, no inertials), each trimmed to stay inside the link's
  real outline.

  Frame conventions: right-handed, x forward, y left, z up (REP 103); metres,
  radians. Joint <origin> is the child frame in the parent link frame
  (xyz, then fixed-axis rpy); <axis> is in the child frame.

  The semantic description robots/panda.srdf goes with it: planning groups
  panda_arm (panda_link0 -> panda_link8), hand and panda_arm_hand; states
  ready and extended; the disabled collision pairs.
-->
<robot name="panda">

  <link name="panda_link0">
    <collision>
      <origin xyz="-0.03 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.14"/></geometry>
    </collision>
  </link>

  <link name="panda_link1">
    <!-- column from the base up to the shoulder -->
    <collision>
      <origin xyz="0 0 -0.115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.17"/></geometry>
    </collision>
    <!-- shoulder housing around the joint 2 axis -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>

  <link name="panda_link2">
    <!-- upper arm, lower half (link 3 carries the upper half) -->
    <collision>
      <origin xyz="0 -0.135 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>

  <link name="panda_link3">
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
    <!-- elbow housing around the joint 4 axis -->
    <collision>
      <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
    </collision>
  </link>

  <link name="panda_link4">
    <!-- start of the forearm, off the elbow -->
    <collision>
      <origin xyz="-0.0825 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.08"/></geometry>
    </collision>
  </link>

  <link name="panda_link5">
    <!-- forearm -->
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.24"/></geometry>
    </collision>
  </link>

  <link name="panda_link6">
    <!-- wrist housing around the joint 6 axis, and the arm to joint 7 -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.06 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </collision>
  </link>

  <link name="panda_link7">
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>

  <link name="panda_link8"/>

  <link name="panda_hand">
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.06 0.2 0.06"/></geometry>
    </collision>
  </link>

  <link name="panda_leftfinger">
    <collision>
      <origin xyz="0 0.01 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.05"/></geometry>
    </collision>
  </link>

  <link name="panda_rightfinger">
    <collision>
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.05"/></geometry>
    </collision>
  </link>

  <link name="panda_hand_tcp"/>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.1750" effort="87"/>
  </joint>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.1750" effort="87"/>
  </joint>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.6100" effort="12"/>
  </joint>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>

  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>

  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" velocity="0.2" effort="20"/>
  </joint>

  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" velocity="0.2" effort="20"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>

  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>

</robot>
