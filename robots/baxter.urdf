<?xml version="1.0"?>
<!--
  Rethink Robotics Baxter - coactive built-in model.

  Written from the robot's published kinematic parameters (joint origins,
  axes and limits), with simplified primitive collision geometry (boxes,
  cylinders, spheres; no meshes, no visuals, no inertials).

  Frame conventions:
    * Right-handed frames, x forward, y left, z up (REP 103); metres, radians.
    * Joint <origin> is the child frame in the parent link frame:
      xyz translation, then rpy = fixed-axis roll/pitch/yaw,
      R = Rz(yaw) * Ry(pitch) * Rx(roll).
    * Joint <axis> is expressed in the child (joint) frame.
    * Root link `base` sits at the top of the pedestal; `torso` coincides
      with it. The pedestal hangs below (negative z).
    * Link and joint names match the vendor's description, so the frames
      of every link on the root -> `<side>_gripper` chains are identical.
    * `<side>_upper_elbow_visual` / `<side>_upper_forearm_visual` are fixed
      side branches whose cylinders run along the e0 / w0 twist axes, so
      they stay valid whatever the twist angle.

  Collision shapes follow the vendor's arm cylinders and torso mesh, trimmed
  at the joints: each shape stops short of its neighbours' swept volumes
  (gaps of 1-3 cm) so that links two joints apart never touch anywhere in
  the joint ranges (s1 over its full range, e1 folded to 2.62, w1 to 2.09,
  at any twist), and the torso keeps its chest and back behind the
  shoulders, as on the robot, so the upper arms move freely beside it.
-->
<robot name="baxter">

  <!-- ================================================================ -->
  <!-- Body: base, torso, pedestal, head                                -->
  <!-- ================================================================ -->

  <link name="base"/>

  <link name="torso">
    <!-- hips -->
    <collision>
      <origin xyz="-0.015 0 -0.006" rpy="0 0 0"/>
      <geometry><box size="0.39 0.44 0.112"/></geometry>
    </collision>
    <!-- lower chest between the shoulder mounts -->
    <collision>
      <origin xyz="-0.04 0 0.14" rpy="0 0 0"/>
      <geometry><box size="0.34 0.33 0.18"/></geometry>
    </collision>
    <!-- front of the lower chest -->
    <collision>
      <origin xyz="0.16 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.06 0.24 0.1"/></geometry>
    </collision>
    <!-- right s0 mount housing -->
    <collision>
      <origin xyz="0.064 -0.259 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.15"/></geometry>
    </collision>
    <!-- left s0 mount housing -->
    <collision>
      <origin xyz="0.064 0.259 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.15"/></geometry>
    </collision>
    <!-- back, set behind the shoulders -->
    <collision>
      <origin xyz="-0.11 0 0.395" rpy="0 0 0"/>
      <geometry><box size="0.2 0.38 0.33"/></geometry>
    </collision>
    <!-- handles on the sides of the back -->
    <collision>
      <origin xyz="-0.16 0 0.305" rpy="0 0 0"/>
      <geometry><box size="0.04 0.47 0.51"/></geometry>
    </collision>
    <!-- front spine up to the neck -->
    <collision>
      <origin xyz="0.06 0 0.415" rpy="0 0 0"/>
      <geometry><box size="0.14 0.11 0.37"/></geometry>
    </collision>
    <!-- upper back -->
    <collision>
      <origin xyz="-0.1 0 0.59" rpy="0 0 0"/>
      <geometry><box size="0.18 0.28 0.06"/></geometry>
    </collision>
    <!-- neck up to the head pan bearing -->
    <collision>
      <origin xyz="-0.095 0 0.655" rpy="0 0 0"/>
      <geometry><box size="0.17 0.1 0.07"/></geometry>
    </collision>
  </link>

  <link name="pedestal">
    <!-- column -->
    <collision>
      <origin xyz="0 0 -0.341" rpy="0 0 0"/>
      <geometry><box size="0.33 0.33 0.558"/></geometry>
    </collision>
    <!-- legs / footprint -->
    <collision>
      <origin xyz="-0.0425 0 -0.772" rpy="0 0 0"/>
      <geometry><box size="0.92 0.832 0.304"/></geometry>
    </collision>
  </link>

  <link name="head">
    <!-- pan post with sonar crown -->
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.19"/></geometry>
    </collision>
    <!-- face screen, tilted down like the display -->
    <collision>
      <origin xyz="0.0927 0 -0.0029" rpy="0 0.4416 0"/>
      <geometry><box size="0.06 0.29 0.21"/></geometry>
    </collision>
  </link>

  <joint name="torso_t0" type="fixed">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <limit lower="-3.01" upper="3.01" effort="50000" velocity="10000"/>
  </joint>

  <joint name="pedestal_fixed" type="fixed">
    <parent link="torso"/>
    <child link="pedestal"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
  </joint>

  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0.06 0 0.686" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079632679" upper="1.57079632679" effort="50000" velocity="10000"/>
  </joint>

  <!-- ================================================================ -->
  <!-- Right arm                                                        -->
  <!-- ================================================================ -->

  <link name="right_arm_mount"/>

  <link name="right_upper_shoulder">
    <!-- s0 column; stops below the s1 hub so the e0 housing clears it with the arm pointing down -->
    <collision>
      <origin xyz="0 0 0.0775" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.155"/></geometry>
    </collision>
    <!-- back half of the column, up to the s1 hub -->
    <collision>
      <origin xyz="-0.015 0 0.2025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.095"/></geometry>
    </collision>
  </link>

  <link name="right_lower_shoulder">
    <!-- s1 hub, along the s1 axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>

  <link name="right_upper_elbow">
    <!-- e0 twist housing, beyond the s1 hub -->
    <collision>
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.042"/></geometry>
    </collision>
    <!-- end of the upper arm behind the e1 hub (the side the forearm never folds to) -->
    <collision>
      <origin xyz="0 0 0.245" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>

  <!-- upper-arm tube, coaxial with e0 -->
  <link name="right_upper_elbow_visual">
    <!-- upper arm tube, coaxial with e0; ends 1.3 cm short of the e1 hub -->
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </collision>
  </link>

  <link name="right_lower_elbow">
    <!-- e1 hub, along the e1 axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </collision>
  </link>

  <link name="right_upper_forearm">
    <!-- w0 twist housing -->
    <collision>
      <origin xyz="0 0 0.0132" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.0336"/></geometry>
    </collision>
  </link>

  <!-- forearm tube, coaxial with w0 -->
  <link name="right_upper_forearm_visual">
    <!-- forearm tube, coaxial with w0; starts 10 cm past e1 so the elbow folds fully, ends 3 cm short of the w1 hub -->
    <collision>
      <origin xyz="0 0 0.1038" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1836"/></geometry>
    </collision>
  </link>

  <link name="right_lower_forearm">
    <!-- w1 hub, along the w1 axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </collision>
  </link>

  <link name="right_wrist">
    <!-- w2 wrist roll housing -->
    <collision>
      <origin xyz="0 0 0.0333" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.0985"/></geometry>
    </collision>
    <!-- narrower neck towards w1, so that the wrist bends fully (w1 2.09) clear of the forearm -->
    <collision>
      <origin xyz="0 0 -0.036" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.04"/></geometry>
    </collision>
  </link>

  <link name="right_hand">
    <!-- hand flange -->
    <collision>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.0464"/></geometry>
    </collision>
  </link>

  <link name="right_gripper_base">
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.025 0.075 0.035"/></geometry>
    </collision>
  </link>

  <!-- tool frame -->
  <link name="right_gripper"/>

  <joint name="right_torso_arm_mount" type="fixed">
    <parent link="torso"/>
    <child link="right_arm_mount"/>
    <origin xyz="0.024645 -0.219645 0.118588" rpy="0 0 -0.7854"/>
  </joint>

  <joint name="right_s0" type="revolute">
    <parent link="right_arm_mount"/>
    <child link="right_upper_shoulder"/>
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.70167993878" upper="1.70167993878" effort="50.0" velocity="1.5"/>
  </joint>

  <joint name="right_s1" type="revolute">
    <parent link="right_upper_shoulder"/>
    <child link="right_lower_shoulder"/>
    <origin xyz="0.069 0 0.27035" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.147" upper="1.047" effort="100.0" velocity="1.5"/>
  </joint>

  <joint name="right_e0" type="revolute">
    <parent link="right_lower_shoulder"/>
    <child link="right_upper_elbow"/>
    <origin xyz="0.102 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05417993878" upper="3.05417993878" effort="50.0" velocity="1.5"/>
  </joint>

  <joint name="right_e0_fixed" type="fixed">
    <parent link="right_lower_shoulder"/>
    <child link="right_upper_elbow_visual"/>
    <origin xyz="0.107 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="right_e1" type="revolute">
    <parent link="right_upper_elbow"/>
    <child link="right_lower_elbow"/>
    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.618" effort="50.0" velocity="1.5"/>
  </joint>

  <joint name="right_w0" type="revolute">
    <parent link="right_lower_elbow"/>
    <child link="right_upper_forearm"/>
    <origin xyz="0.10359 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>

  <joint name="right_w0_fixed" type="fixed">
    <parent link="right_lower_elbow"/>
    <child link="right_upper_forearm_visual"/>
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="right_w1" type="revolute">
    <parent link="right_upper_forearm"/>
    <child link="right_lower_forearm"/>
    <origin xyz="0.01 0 0.2707" rpy="-1.57079632679 -1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079632679" upper="2.094" effort="15.0" velocity="4.0"/>
  </joint>

  <joint name="right_w2" type="revolute">
    <parent link="right_lower_forearm"/>
    <child link="right_wrist"/>
    <origin xyz="0.115975 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>

  <joint name="right_hand" type="fixed">
    <parent link="right_wrist"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="right_gripper_base" type="fixed">
    <parent link="right_hand"/>
    <child link="right_gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="right_endpoint" type="fixed">
    <parent link="right_gripper_base"/>
    <child link="right_gripper"/>
    <origin xyz="0.0 0 0.025" rpy="0 0 0"/>
  </joint>

  <!-- ================================================================ -->
  <!-- Left arm (mirror of the right arm about the xz plane)            -->
  <!-- ================================================================ -->

  <link name="left_arm_mount"/>

  <link name="left_upper_shoulder">
    <!-- s0 column; stops below the s1 hub so the e0 housing clears it with the arm pointing down -->
    <collision>
      <origin xyz="0 0 0.0775" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.155"/></geometry>
    </collision>
    <!-- back half of the column, up to the s1 hub -->
    <collision>
      <origin xyz="-0.015 0 0.2025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.095"/></geometry>
    </collision>
  </link>

  <link name="left_lower_shoulder">
    <!-- s1 hub, along the s1 axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>

  <link name="left_upper_elbow">
    <!-- e0 twist housing, beyond the s1 hub -->
    <collision>
      <origin xyz="0 0 -0.021" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.042"/></geometry>
    </collision>
    <!-- end of the upper arm behind the e1 hub (the side the forearm never folds to) -->
    <collision>
      <origin xyz="0 0 0.245" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>

  <link name="left_upper_elbow_visual">
    <!-- upper arm tube, coaxial with e0; ends 1.3 cm short of the e1 hub -->
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </collision>
  </link>

  <link name="left_lower_elbow">
    <!-- e1 hub, along the e1 axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </collision>
  </link>

  <link name="left_upper_forearm">
    <!-- w0 twist housing -->
    <collision>
      <origin xyz="0 0 0.0132" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.0336"/></geometry>
    </collision>
  </link>

  <link name="left_upper_forearm_visual">
    <!-- forearm tube, coaxial with w0; starts 10 cm past e1 so the elbow folds fully, ends 3 cm short of the w1 hub -->
    <collision>
      <origin xyz="0 0 0.1038" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1836"/></geometry>
    </collision>
  </link>

  <link name="left_lower_forearm">
    <!-- w1 hub, along the w1 axis -->
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </collision>
  </link>

  <link name="left_wrist">
    <!-- w2 wrist roll housing -->
    <collision>
      <origin xyz="0 0 0.0333" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.0985"/></geometry>
    </collision>
    <!-- narrower neck towards w1, so that the wrist bends fully (w1 2.09) clear of the forearm -->
    <collision>
      <origin xyz="0 0 -0.036" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.04"/></geometry>
    </collision>
  </link>

  <link name="left_hand">
    <!-- hand flange -->
    <collision>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.0464"/></geometry>
    </collision>
  </link>

  <link name="left_gripper_base">
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.025 0.075 0.035"/></geometry>
    </collision>
  </link>

  <!-- tool frame -->
  <link name="left_gripper"/>

  <joint name="left_torso_arm_mount" type="fixed">
    <parent link="torso"/>
    <child link="left_arm_mount"/>
    <origin xyz="0.024645 0.219645 0.118588" rpy="0 0 0.7854"/>
  </joint>

  <joint name="left_s0" type="revolute">
    <parent link="left_arm_mount"/>
    <child link="left_upper_shoulder"/>
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.70167993878" upper="1.70167993878" effort="50.0" velocity="1.5"/>
  </joint>

  <joint name="left_s1" type="revolute">
    <parent link="left_upper_shoulder"/>
    <child link="left_lower_shoulder"/>
    <origin xyz="0.069 0 0.27035" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.147" upper="1.047" effort="100.0" velocity="1.5"/>
  </joint>

  <joint name="left_e0" type="revolute">
    <parent link="left_lower_shoulder"/>
    <child link="left_upper_elbow"/>
    <origin xyz="0.102 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05417993878" upper="3.05417993878" effort="50.0" velocity="1.5"/>
  </joint>

  <joint name="left_e0_fixed" type="fixed">
    <parent link="left_lower_shoulder"/>
    <child link="left_upper_elbow_visual"/>
    <origin xyz="0.107 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="left_e1" type="revolute">
    <parent link="left_upper_elbow"/>
    <child link="left_lower_elbow"/>
    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.618" effort="50.0" velocity="1.5"/>
  </joint>

  <joint name="left_w0" type="revolute">
    <parent link="left_lower_elbow"/>
    <child link="left_upper_forearm"/>
    <origin xyz="0.10359 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>

  <joint name="left_w0_fixed" type="fixed">
    <parent link="left_lower_elbow"/>
    <child link="left_upper_forearm_visual"/>
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="left_w1" type="revolute">
    <parent link="left_upper_forearm"/>
    <child link="left_lower_forearm"/>
    <origin xyz="0.01 0 0.2707" rpy="-1.57079632679 -1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079632679" upper="2.094" effort="15.0" velocity="4.0"/>
  </joint>

  <joint name="left_w2" type="revolute">
    <parent link="left_lower_forearm"/>
    <child link="left_wrist"/>
    <origin xyz="0.115975 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>

  <joint name="left_hand" type="fixed">
    <parent link="left_wrist"/>
    <child link="left_hand"/>
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="left_gripper_base" type="fixed">
    <parent link="left_hand"/>
    <child link="left_gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="left_endpoint" type="fixed">
    <parent link="left_gripper_base"/>
    <child link="left_gripper"/>
    <origin xyz="0.0 0 0.025" rpy="0 0 0"/>
  </joint>

</robot>
