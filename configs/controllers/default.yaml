# hlrobot's default Eq. 9 gains for the LWR 4+ (tuned on the simulator; see README).
kind: cartesian_elbow
cartesian_elbow:
  ee_stiffness: [1500.0, 1500.0, 1500.0, 120.0, 120.0, 120.0]
  damping: ratio
  damping_ratio: 1.0
  elbow_stiffness: [100.0, 100.0, 100.0]
  elbow_damping: [10.0, 10.0, 10.0]
  projector: dynamic
  # joint-limit task in the EE null space, sharing the self-motion with the elbow task: acts
  # within 0.35 rad of a limit (hlrobot/control/joint_limit_task.py)
  joint_limit_zone_rad: 0.35
  joint_limit_stiffness_nm_rad: 60.0
  joint_limit_damping_nms_rad: 5.0
  feedforward: true
# the joint motion to a motion's start posture (hlrobot/app/execute.py): its peak speed is this
# fraction of the safety filter's joint speed limits and of its flange speed limit
approach:
  speed_fraction: 0.5
  min_duration_s: 1.0
  settle_s: 0.3
