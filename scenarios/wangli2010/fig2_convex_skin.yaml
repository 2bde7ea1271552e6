# Wang and Li (2010) Fig. 2: the same normal force on a convex surface of human skin (the soft preset's body).
# The force is lost in our copy ("=N": only dropped digits); CHOSEN 5 N, Exp. I's. Radii ASSUMPTIONS: a convex
# back of the hand or forearm 40 mm, a concave palm 60 mm (it must exceed the 30 mm tip). The pad reads the
# patch: convex surfaces give the smallest patch and the largest voltages, concave the reverse; a rigid object
# does not indent, so its patch is the pad's own Hertz contact.
kind: contact
description: "Wang-Li Fig. 2: 5 N on a convex surface, skin"
robot: wangli2link
duration: 3.0
skin: {preset: soft, material: skin, surface: convex, radius_m: 0.04}
task:
  desired_force_n: 5.0
  approach_gap_m: 0.005
  path_length_m: 0.0

