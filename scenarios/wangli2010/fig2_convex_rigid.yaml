# Wang and Li (2010) Fig. 2: the same normal force on a convex surface of a rigid object.
# The force is lost in our copy ("=N": only dropped digits); CHOSEN 5 N, Exp. I's. Radii ASSUMPTIONS: a convex
# back of the hand or forearm 40 mm, a concave palm 60 mm (it must exceed the 30 mm tip). The pad reads the
# patch: convex surfaces give the smallest patch and the largest voltages, concave the reverse; a rigid object
# does not indent, so its patch is the pad's own Hertz contact. The rigid object's body is 8x stiffer than the soft
# skin (1 mm at 5 N: ASSUMPTION); a stiffer one makes the 100 Hz force loop, with the F/T sensor's 10 ms delay,
# oscillate in the simulation (a run the contact task stops as diverged), so this is as rigid as the law allows.
kind: contact
description: "Wang-Li Fig. 2: 5 N on a convex surface, rigid"
robot: wangli2link
duration: 3.0
skin: {mass_kg: 0.3, damping_ns_m: 100.0, stiffness_n_m: 5000.0, material: rigid, surface: convex, radius_m: 0.04}
task:
  desired_force_n: 5.0
  approach_gap_m: 0.005
  path_length_m: 0.0
