# The paper's location question (Pugach et al. 2016, Fig. 10 and Exp. 3): how light a push, where along
# the link, still moves the arm? The admittance's deadband is a torque (3.3 N m), so its smallest
# responding force should grow as the push moves toward the joint; the skin senses the touch itself.
# Each run is one step push (a deadband measured by steps of force, not by a ramp's slope), held 2 s.
# `touchbench sweep scenarios/sweeps/location.sweep.yml` runs 7 x 12 x 2 = 168 scenarios per controller.
name: location
description: "smallest responding force against location: one step push per run"
scenario:
  duration: 3.5
  pushes:
    - {start: 0.5, duration: 2.0, peak: 10.0, profile: step, location: 0.41, direction: left}
grid:
  pushes[0].location: {start: 0.11, stop: 0.41, step: 0.05}
  pushes[0].peak: [1, 2, 4, 6, 8, 10, 13, 16, 20, 25, 30, 40]
  pushes[0].direction: [left, up]
