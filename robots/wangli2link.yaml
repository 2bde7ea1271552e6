# Descriptor of the wangli2link arm (Wang and Li 2010, VI-A): what touchbench needs beside the URDF.
name: wangli2link
urdf: wangli2link.urdf
description: "Planar two-link PowerCube arm of Wang and Li (2010) with an F/T sensor and a tactile pad at the tip"
joints: [joint1, joint2]                   # the movable joints, in q order
link: link2                                # the link people could push on (no push sensor covers it)
link_length_m: 0.81                        # a2, CHOSEN reading of the paper's ".81 m" (see the URDF)
link_radius_m: 0.03                        # ASSUMPTION
initial_q: [0.0, 1.5708]                   # rad: link 1 horizontal, link 2 straight down at the skin
position_loop:
  gain: 1.0                                # unused by contact tasks (torque control); kept for pushes
sensors: [ft, taxels]
tool:
  link: tool
  ft_joint: ft_mount
  mass_kg: 0.10                            # ASSUMPTION: F/T sensor flange + pad (URDF inertial)
  tip_centre_m: [0.03, 0.0, 0.0]           # tool frame (its origin is the F/T sensor)
  tip_radius_m: 0.03                       # ASSUMPTION: the "arc-like" pad's radius of curvature
  approach_axis: [1.0, 0.0, 0.0]           # the tool's x axis points from the sensor to the tip
  pad:                                     # "dsa 91 ... 7 sensor cells" (II): 6 x 12 = 72 cells at 3.4 mm
    rows: 6                                #   CHOSEN: the count must contain a 7 (the DSA 9205's 84 would read
    cols: 12                               #   "8"), 6 rows keep the 20.4 mm width; docs/wangli.md
    pitch_m: 0.0034
