<?xml version="1.0"?>
<!--
  Willow Garage PR2 - coactive built-in model.

  Written from the robot's published kinematic parameters (joint origins,
  axes, limits and soft limits), with simplified primitive collision
  geometry (boxes, cylinders; no meshes, no visuals, no inertials).
  Casters, sensors, the tilting laser and the gripper's mimic finger
  joints are left out; the fingers are one rigid link, frozen half open.

  Collision shapes follow the vendor's collision meshes, trimmed at the
  joints: each shape stops short of its neighbours' swept volumes (gaps of
  1-3 cm) so that links two joints apart never touch anywhere in the joint
  ranges (shoulder lift over its full range at any upper arm roll, elbow
  flexed to -2.32 and wrist to -2.18 at any roll), and the torso is the
  vendor's wedge that narrows to the front, so the upper arm hanging beside
  it clears it over the whole shoulder pan range.

  Frame conventions:
    * Right-handed frames, x forward, y left, z up (REP 103); metres, radians.
    * Joint <origin> is the child frame in the parent link frame:
      xyz translation, then rpy = fixed-axis roll/pitch/yaw,
      R = Rz(yaw) * Ry(pitch) * Rx(roll).
    * Joint <axis> is expressed in the child (joint) frame.
    * Root link `base_footprint` lies on the floor under the base centre;
      `base_link` is 0.051 m above it.
    * Every arm link frame is aligned with the arm at zero angles: x along
      the arm (forward), y is the pitch axis, z up. The tool frame
      `<p>_gripper_tool_frame` sits 0.18 m ahead of the wrist.
    * Link and joint names match the vendor's description, so the frames
      of every link on the root -> `<p>_gripper_tool_frame` chains are
      identical. `<p>_gripper_fingers_link` is this model's own.
-->
<robot name="pr2">

  <!-- ================================================================ -->
  <!-- Body: base, torso, head                                          -->
  <!-- ================================================================ -->

  <link name="base_footprint"/>

  <link name="base_link">
    <!-- drive base, floor to deck -->
    <collision>
      <origin xyz="0 0 0.094" rpy="0 0 0"/>
      <geometry><box size="0.668 0.668 0.29"/></geometry>
    </collision>
    <!-- raised front of the deck -->
    <collision>
      <origin xyz="0.236 0 0.267" rpy="0 0 0"/>
      <geometry><box size="0.132 0.476 0.056"/></geometry>
    </collision>
    <!-- housing of the base laser at the front -->
    <collision>
      <origin xyz="0.252 0 0.28" rpy="0 0 0"/>
      <geometry><box size="0.1 0.092 0.08"/></geometry>
    </collision>
    <!-- fixed rear column that guides the torso lift -->
    <collision>
      <origin xyz="-0.2895 0 0.4475" rpy="0 0 0"/>
      <geometry><box size="0.089 0.44 0.417"/></geometry>
    </collision>
  </link>

  <link name="torso_lift_link">
    <!-- spine below the shoulders: a wedge narrowing to the front, clear of both shoulders -->
    <collision>
      <origin xyz="-0.155 0 -0.175" rpy="0 0 0.7853981633974483"/>
      <geometry><box size="0.198 0.198 0.662"/></geometry>
    </collision>
    <!-- lower back of the spine -->
    <collision>
      <origin xyz="-0.191 0 -0.288" rpy="0 0 0"/>
      <geometry><box size="0.042 0.33 0.436"/></geometry>
    </collision>
    <!-- upper back, between the shoulders -->
    <collision>
      <origin xyz="-0.239 0 0.044" rpy="0 0 0"/>
      <geometry><box size="0.098 0.416 0.228"/></geometry>
    </collision>
    <!-- top plate above both shoulders, carries the head -->
    <collision>
      <origin xyz="-0.0965 0 0.236" rpy="0 0 0"/>
      <geometry><box size="0.383 0.418 0.156"/></geometry>
    </collision>
    <!-- rounded front edge of the top plate -->
    <collision>
      <origin xyz="0.1035 0 0.236" rpy="0 0 0"/>
      <geometry><box size="0.017 0.26 0.156"/></geometry>
    </collision>
    <!-- right shoulder bearing cap -->
    <collision>
      <origin xyz="0 -0.188 0.158" rpy="0 0 0"/>
      <geometry><cylinder radius="0.086" length="0.01"/></geometry>
    </collision>
    <!-- left shoulder bearing cap -->
    <collision>
      <origin xyz="0 0.188 0.158" rpy="0 0 0"/>
      <geometry><cylinder radius="0.086" length="0.01"/></geometry>
    </collision>
  </link>

  <link name="head_pan_link">
    <collision>
      <origin xyz="0.016 0 0.014" rpy="0 0 0"/>
      <geometry><box size="0.26 0.32 0.16"/></geometry>
    </collision>
  </link>

  <link name="head_tilt_link">
    <!-- sensor head: stereo cameras, projector -->
    <collision>
      <origin xyz="-0.051 0 0.1005" rpy="0 0 0"/>
      <geometry><box size="0.264 0.294 0.109"/></geometry>
    </collision>
  </link>

  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.051" rpy="0 0 0"/>
  </joint>

  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.739675" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.33" effort="10000" velocity="0.013"/>
    <safety_controller soft_lower_limit="0.0115" soft_upper_limit="0.325" k_position="100" k_velocity="2000000"/>
  </joint>

  <joint name="head_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="head_pan_link"/>
    <origin xyz="-0.01707 0.0 0.38145" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.007" upper="3.007" effort="2.645" velocity="6"/>
    <safety_controller soft_lower_limit="-2.857" soft_upper_limit="2.857" k_position="100" k_velocity="1.5"/>
  </joint>

  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0.068 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.471238" upper="1.39626" effort="18" velocity="5"/>
    <safety_controller soft_lower_limit="-0.3712" soft_upper_limit="1.29626" k_position="100" k_velocity="3.0"/>
  </joint>

  <!-- ================================================================ -->
  <!-- Right arm                                                        -->
  <!-- ================================================================ -->

  <link name="r_shoulder_pan_link">
    <!-- counterbalance column below and behind the shoulder; its front face stays 1.5 cm behind the upper arm hanging at full shoulder lift, at any roll -->
    <collision>
      <origin xyz="-0.05 0 -0.175" rpy="0 0 0"/>
      <geometry><box size="0.14 0.24 0.63"/></geometry>
    </collision>
    <!-- yoke cheek beside the lift drum, outboard of the upper arm (|y| > 8.5 cm) -->
    <collision>
      <origin xyz="0.1 0.105 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.125" length="0.04"/></geometry>
    </collision>
    <!-- yoke cheek beside the lift drum, outboard of the upper arm (|y| > 8.5 cm) -->
    <collision>
      <origin xyz="0.1 -0.105 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.125" length="0.04"/></geometry>
    </collision>
  </link>

  <link name="r_shoulder_lift_link">
    <!-- lift drum, axis along y -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.125" length="0.152"/></geometry>
    </collision>
  </link>

  <link name="r_upper_arm_roll_link">
    <!-- roll bearing ring, axis along x -->
    <collision>
      <origin xyz="0.1275 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.072" length="0.025"/></geometry>
    </collision>
  </link>

  <link name="r_upper_arm_link">
    <!-- upper arm, shoulder end: round so that it clears the shoulder housing at any roll -->
    <collision>
      <origin xyz="0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.082" length="0.07"/></geometry>
    </collision>
    <!-- upper arm, top lowered where the forearm folds onto it -->
    <collision>
      <origin xyz="0.235 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.05 0.13 0.13"/></geometry>
    </collision>
    <!-- upper arm, recess in front of the elbow that takes the folded forearm (elbow flex -2.32) -->
    <collision>
      <origin xyz="0.2975 0 -0.0335" rpy="0 0 0"/>
      <geometry><box size="0.075 0.124 0.103"/></geometry>
    </collision>
  </link>

  <link name="r_elbow_flex_link">
    <!-- elbow hub and upper arm clevis, axis along y -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.14"/></geometry>
    </collision>
  </link>

  <link name="r_forearm_roll_link">
    <!-- forearm roll bearing -->
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.041" length="0.02"/></geometry>
    </collision>
  </link>

  <link name="r_forearm_link">
    <!-- forearm, elbow end: round, starts 10 cm out so the elbow folds fully at any forearm roll -->
    <collision>
      <origin xyz="0.135 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.065" length="0.06"/></geometry>
    </collision>
    <!-- forearm -->
    <collision>
      <origin xyz="0.1925 0 -0.008" rpy="0 0 0"/>
      <geometry><box size="0.055 0.116 0.076"/></geometry>
    </collision>
    <!-- forearm, recess behind the wrist clevis where the hand folds onto it (wrist flex -2.18) -->
    <collision>
      <origin xyz="0.245 0 -0.023" rpy="0 0 0"/>
      <geometry><box size="0.05 0.116 0.046"/></geometry>
    </collision>
  </link>

  <link name="r_wrist_flex_link">
    <!-- wrist hub and forearm clevis, axis along y -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.118"/></geometry>
    </collision>
  </link>

  <link name="r_wrist_roll_link">
    <!-- wrist roll flange and the narrow neck of the palm -->
    <collision>
      <origin xyz="0.035 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.022" length="0.03"/></geometry>
    </collision>
  </link>

  <link name="r_gripper_palm_link">
    <!-- palm, from where it widens -->
    <collision>
      <origin xyz="0.0875 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.1 0.048"/></geometry>
    </collision>
  </link>

  <!-- both fingers, frozen half open (about 5 cm between the pads) -->
  <link name="r_gripper_fingers_link">
    <collision>
      <origin xyz="0.16 0.0485 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.045 0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.16 -0.0485 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.045 0.03"/></geometry>
    </collision>
  </link>

  <!-- tool frame, between the fingertips -->
  <link name="r_gripper_tool_frame"/>

  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="r_shoulder_pan_link"/>
    <origin xyz="0.0 -0.188 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2853981633974483" upper="0.7146018366025517" effort="30" velocity="2.088"/>
    <safety_controller soft_lower_limit="-2.1353981633974484" soft_upper_limit="0.5646018366025517" k_position="100" k_velocity="10"/>
  </joint>

  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/>
    <child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
    <safety_controller soft_lower_limit="-0.3535999999999999" soft_upper_limit="1.2963" k_position="100" k_velocity="10"/>
  </joint>

  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/>
    <child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.9000000000000004" upper="0.8" effort="30" velocity="3.27"/>
    <safety_controller soft_lower_limit="-3.7500000000000004" soft_upper_limit="0.65" k_position="100" k_velocity="2"/>
  </joint>

  <joint name="r_upper_arm_joint" type="fixed">
    <parent link="r_upper_arm_roll_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.00" effort="30" velocity="3.3"/>
    <safety_controller soft_lower_limit="-2.1212999999999997" soft_upper_limit="-0.15" k_position="100" k_velocity="3"/>
  </joint>

  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/>
    <child link="r_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.5999999999999996"/>
    <safety_controller k_velocity="1"/>
  </joint>

  <joint name="r_forearm_joint" type="fixed">
    <parent link="r_forearm_roll_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_link"/>
    <child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0.0" effort="10" velocity="3.078"/>
    <safety_controller soft_lower_limit="-2" soft_upper_limit="-0.1" k_position="20" k_velocity="4"/>
  </joint>

  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/>
    <child link="r_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.5999999999999996"/>
    <safety_controller k_velocity="2"/>
  </joint>

  <joint name="r_gripper_palm_joint" type="fixed">
    <parent link="r_wrist_roll_link"/>
    <child link="r_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="r_gripper_fingers_joint" type="fixed">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_fingers_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ================================================================ -->
  <!-- Left arm (same geometry; only the shoulder offset, the pan and   -->
  <!-- upper-arm-roll limits are mirrored)                              -->
  <!-- ================================================================ -->

  <link name="l_shoulder_pan_link">
    <!-- counterbalance column below and behind the shoulder; its front face stays 1.5 cm behind the upper arm hanging at full shoulder lift, at any roll -->
    <collision>
      <origin xyz="-0.05 0 -0.175" rpy="0 0 0"/>
      <geometry><box size="0.14 0.24 0.63"/></geometry>
    </collision>
    <!-- yoke cheek beside the lift drum, outboard of the upper arm (|y| > 8.5 cm) -->
    <collision>
      <origin xyz="0.1 0.105 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.125" length="0.04"/></geometry>
    </collision>
    <!-- yoke cheek beside the lift drum, outboard of the upper arm (|y| > 8.5 cm) -->
    <collision>
      <origin xyz="0.1 -0.105 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.125" length="0.04"/></geometry>
    </collision>
  </link>

  <link name="l_shoulder_lift_link">
    <!-- lift drum, axis along y -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.125" length="0.152"/></geometry>
    </collision>
  </link>

  <link name="l_upper_arm_roll_link">
    <!-- roll bearing ring, axis along x -->
    <collision>
      <origin xyz="0.1275 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.072" length="0.025"/></geometry>
    </collision>
  </link>

  <link name="l_upper_arm_link">
    <!-- upper arm, shoulder end: round so that it clears the shoulder housing at any roll -->
    <collision>
      <origin xyz="0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.082" length="0.07"/></geometry>
    </collision>
    <!-- upper arm, top lowered where the forearm folds onto it -->
    <collision>
      <origin xyz="0.235 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.05 0.13 0.13"/></geometry>
    </collision>
    <!-- upper arm, recess in front of the elbow that takes the folded forearm (elbow flex -2.32) -->
    <collision>
      <origin xyz="0.2975 0 -0.0335" rpy="0 0 0"/>
      <geometry><box size="0.075 0.124 0.103"/></geometry>
    </collision>
  </link>

  <link name="l_elbow_flex_link">
    <!-- elbow hub and upper arm clevis, axis along y -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.14"/></geometry>
    </collision>
  </link>

  <link name="l_forearm_roll_link">
    <!-- forearm roll bearing -->
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.041" length="0.02"/></geometry>
    </collision>
  </link>

  <link name="l_forearm_link">
    <!-- forearm, elbow end: round, starts 10 cm out so the elbow folds fully at any forearm roll -->
    <collision>
      <origin xyz="0.135 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.065" length="0.06"/></geometry>
    </collision>
    <!-- forearm -->
    <collision>
      <origin xyz="0.1925 0 -0.008" rpy="0 0 0"/>
      <geometry><box size="0.055 0.116 0.076"/></geometry>
    </collision>
    <!-- forearm, recess behind the wrist clevis where the hand folds onto it (wrist flex -2.18) -->
    <collision>
      <origin xyz="0.245 0 -0.023" rpy="0 0 0"/>
      <geometry><box size="0.05 0.116 0.046"/></geometry>
    </collision>
  </link>

  <link name="l_wrist_flex_link">
    <!-- wrist hub and forearm clevis, axis along y -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.118"/></geometry>
    </collision>
  </link>

  <link name="l_wrist_roll_link">
    <!-- wrist roll flange and the narrow neck of the palm -->
    <collision>
      <origin xyz="0.035 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.022" length="0.03"/></geometry>
    </collision>
  </link>

  <link name="l_gripper_palm_link">
    <!-- palm, from where it widens -->
    <collision>
      <origin xyz="0.0875 0 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.1 0.048"/></geometry>
    </collision>
  </link>

  <link name="l_gripper_fingers_link">
    <collision>
      <origin xyz="0.16 0.0485 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.045 0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.16 -0.0485 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.045 0.03"/></geometry>
    </collision>
  </link>

  <link name="l_gripper_tool_frame"/>

  <joint name="l_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="l_shoulder_pan_link"/>
    <origin xyz="0.0 0.188 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7146018366025517" upper="2.2853981633974483" effort="30" velocity="2.088"/>
    <safety_controller soft_lower_limit="-0.5646018366025517" soft_upper_limit="2.1353981633974484" k_position="100" k_velocity="10"/>
  </joint>

  <joint name="l_shoulder_lift_joint" type="revolute">
    <parent link="l_shoulder_pan_link"/>
    <child link="l_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
    <safety_controller soft_lower_limit="-0.3535999999999999" soft_upper_limit="1.2963" k_position="100" k_velocity="10"/>
  </joint>

  <joint name="l_upper_arm_roll_joint" type="revolute">
    <parent link="l_shoulder_lift_link"/>
    <child link="l_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="3.9000000000000004" effort="30" velocity="3.27"/>
    <safety_controller soft_lower_limit="-0.65" soft_upper_limit="3.7500000000000004" k_position="100" k_velocity="2"/>
  </joint>

  <joint name="l_upper_arm_joint" type="fixed">
    <parent link="l_upper_arm_roll_link"/>
    <child link="l_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="l_elbow_flex_joint" type="revolute">
    <parent link="l_upper_arm_link"/>
    <child link="l_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.00" effort="30" velocity="3.3"/>
    <safety_controller soft_lower_limit="-2.1212999999999997" soft_upper_limit="-0.15" k_position="100" k_velocity="3"/>
  </joint>

  <joint name="l_forearm_roll_joint" type="continuous">
    <parent link="l_elbow_flex_link"/>
    <child link="l_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.5999999999999996"/>
    <safety_controller k_velocity="1"/>
  </joint>

  <joint name="l_forearm_joint" type="fixed">
    <parent link="l_forearm_roll_link"/>
    <child link="l_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="l_wrist_flex_joint" type="revolute">
    <parent link="l_forearm_link"/>
    <child link="l_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0.0" effort="10" velocity="3.078"/>
    <safety_controller soft_lower_limit="-2" soft_upper_limit="-0.1" k_position="20" k_velocity="4"/>
  </joint>

  <joint name="l_wrist_roll_joint" type="continuous">
    <parent link="l_wrist_flex_link"/>
    <child link="l_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.5999999999999996"/>
    <safety_controller k_velocity="2"/>
  </joint>

  <joint name="l_gripper_palm_joint" type="fixed">
    <parent link="l_wrist_roll_link"/>
    <child link="l_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="l_gripper_fingers_joint" type="fixed">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_fingers_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="l_gripper_tool_joint" type="fixed">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>

</robot>
