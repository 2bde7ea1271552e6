# Descriptor of the jaco2dof arm: what touchbench needs beside the URDF. Geometry lives here and in the
# URDF (a test checks that the two agree), never in Python code.
name: jaco2dof
urdf: jaco2dof.urdf
description: "Pan-tilt stand-in for the two Jaco joints of Pugach et al. (2016), forearm wrapped in skin"
joints: [shoulder_yaw, shoulder_pitch]     # the movable joints, in q order
link: forearm                              # the link people push on
link_length_m: 0.41                        # paper's l
link_radius_m: 0.04                        # circumference ~0.25 m, the skin sheet's 250 mm side
skin_section_m: [0.09, 0.41]               # skin-covered part of the link, 320 mm (paper II-B)
initial_q: [0.0, 0.0]                      # rad
position_loop:                             # the firmware's position loop over motor speed (see README)
  gain: 1.0                                # ASSUMPTION: deadbeat, the reference is reached in 10 ms
sensors: [joint_torque, eit_skin, taxels]
