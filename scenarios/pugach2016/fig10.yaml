name: fig10
description: >
  Pugach et al. (2016) Fig. 10: pushes of about equal force (20 N) away from, in the middle of and near
  the joint axis; the joint torque, and so the yield, falls as the touch nears the joint.
duration: 21.0
pushes:
  - {start: 1.0, duration: 4.0, peak: 20.0, profile: trapezoid, location: 0.39, direction: left}
  - {start: 8.0, duration: 4.0, peak: 20.0, profile: trapezoid, location: 0.25, direction: left}
  - {start: 15.0, duration: 4.0, peak: 20.0, profile: trapezoid, location: 0.11, direction: left}
