name: dir_mid_right
description: "A 30 N trapezoid push right at 0.22 m (mid of the link)."
duration: 5.0
pushes:
  - {start: 0.5, duration: 3.5, peak: 30.0, profile: trapezoid, location: 0.22, direction: right}
