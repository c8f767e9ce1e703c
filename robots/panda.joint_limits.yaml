# Joint limits of coactive's built-in Panda (robots/panda.urdf), in MoveIt's
# joint_limits.yaml format: the arm's maximum joint velocities and accelerations
# as Franka Emika publishes them in the robot's interface specification
# (velocities as in the URDF; accelerations, which a URDF cannot hold, 15, 7.5,
# 10, 12.5, 15, 20 and 20 rad/s^2). A scene may override them (robot.joint_limits
# or its own robot.joint_limits_file, docs/scene-format.md).
joint_limits:
  panda_joint1:
    has_velocity_limits: true
    max_velocity: 2.1750
    has_acceleration_limits: true
    max_acceleration: 15.0
  panda_joint2:
    has_velocity_limits: true
    max_velocity: 2.1750
    has_acceleration_limits: true
    max_acceleration: 7.5
  panda_joint3:
    has_velocity_limits: true
    max_velocity: 2.1750
    has_acceleration_limits: true
    max_acceleration: 10.0
  panda_joint4:
    has_velocity_limits: true
    max_velocity: 2.1750
    has_acceleration_limits: true
    max_acceleration: 12.5
  panda_joint5:
    has_velocity_limits: true
    max_velocity: 2.6100
    has_acceleration_limits: true
    max_acceleration: 15.0
  panda_joint6:
    has_velocity_limits: true
    max_velocity: 2.6100
    has_acceleration_limits: true
    max_acceleration: 20.0
  panda_joint7:
    has_velocity_limits: true
    max_velocity: 2.6100
    has_acceleration_limits: true
    max_acceleration: 20.0
