# Light touches: how fast does each controller answer a fingertip push of 0.25 to 5 N, and from which
# force on? The torque sensor's noise (0.25 N m) and the admittance's deadband (3.3 N m) hide such
# pushes; the skin's noise floor (2 mV) sits below a 1 N touch's signal (5.8 mV RMS at 0.30 m).
# Three seeds: the sensors' noise differs per seed. 9 x 2 x 3 = 54 scenarios per controller.
name: light_touch
description: "light fingertip step pushes: delay against force"
scenario:
  duration: 3.0
  pushes:
    - {start: 0.5, duration: 1.5, peak: 1.0, profile: step, location: 0.38, direction: right, contact_radius: 0.008}
grid:
  pushes[0].peak: [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0]
  pushes[0].location: [0.25, 0.38]
  seed: {start: 0, stop: 2, step: 1}
