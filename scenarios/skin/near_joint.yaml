name: near_joint
description: >
  20 N pushes on the skin near the joint (0.10-0.15 m): the joint torque (2-3 N m) stays inside the
  measured-torque admittance's deadband; the paper claims the skin controller still responds.
duration: 20.0
pushes:
  - {start: 1.0, duration: 2.0, peak: 20.0, location: 0.15, direction: left}
  - {start: 4.5, duration: 2.0, peak: 20.0, location: 0.12, direction: right}
  - {start: 8.0, duration: 2.0, peak: 20.0, location: 0.10, direction: up}
  - {start: 11.5, duration: 2.0, peak: 20.0, location: 0.15, direction: down}
  - {start: 15.0, duration: 2.0, peak: 20.0, location: 0.10, direction: left}
