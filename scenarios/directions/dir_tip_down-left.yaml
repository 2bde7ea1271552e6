name: dir_tip_down-left
description: "A 30 N trapezoid push down-left at 0.38 m (tip of the link)."
duration: 5.0
pushes:
  - {start: 0.5, duration: 3.5, peak: 30.0, profile: trapezoid, location: 0.38, direction: down-left}
