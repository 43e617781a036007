# Contacts between the rider and the motorcycle ports (docs/interfaces.md).

# Grip (eq. 3): linear 6-component spring-damper between the hand grip point (the hand
# CoM, centre of the palm) and the grip port frame, per axis of the grip port frame.
# Translational values within the range of the palm/finger stiffness and damping of the
# hand-arm model of Dong et al. 2007 (J Biomech 40:2335; 1e4-1e5 N/m, 10-200 N s/m);
# rotational values: assumption (a firm power grip, comparable to the wrist impedance).
grip:
  C_t: 20000.0     # N/m
  D_t: 100.0       # N s/m
  C_r: 40.0        # N m/rad
  D_r: 0.5         # N m s/rad
  point: hand_com  # r_offset: the hand point sits on the port; rotational offset = the
                   # hand-to-grip orientation after the initial inverse kinematics

# Seat (eq. 4): sphere fixed in the pelvis on the saddle plane (port frame z = normal),
# one-sided, damping only while compressing and ramped in over the first l_dt of
# penetration, velocity-regularised Coulomb friction. C_z and D_z represent the buttock
# tissue on a rigid seat: about 50 kN/m and 1 kN s/m for the ~50 kg the seat carries
# (Wei & Griffin 1998, J Sound Vib 212:855: 1-2 DOF apparent-mass models, principal
# resonance 4-6 Hz, damping ratio 0.3-0.5); mu for clothing on a saddle: assumption.
seat:
  radius: 0.10            # m
  centre: [-0.02, 0.0, 0.0]  # m, in the pelvis frame (behind the hip joint centres)
  C_z: 50000.0            # N/m
  D_z: 1500.0             # N s/m
  l_dt: 0.005             # m
  mu: 0.6
  v_reg: 0.001            # m/s (only the creep at rest and the slip speed of the bristle anchor)
  # Friction in series with a tangential "bristle" (buttock tissue and seat cover in
  # shear, assumption: 0.4 C_z, damping ratio ~0.3 on the pelvis): the bristle spring is
  # anchored on the saddle; the anchor slips at the speed at which eq. 4's regularised
  # friction equals the bristle force, so steady sliding follows eq. 4 exactly, while at
  # rest the seat holds a tangential load below mu N without the creep that a purely
  # velocity-regularised law has (viscous near zero slip).
  C_t: 20000.0            # N/m
  D_t: 500.0              # N s/m
  # The buttocks rest on a patch, not a point: the normal stiffness and damping spread
  # over it resist the pelvis' roll and pitch relative to the saddle with C_z b^2, D_z b^2
  # (b the patch half-extent about that axis: two supports at +-b carrying C_z / 2 each),
  # limited to N b (the pressure cannot pull: the pelvis then tips onto the patch edge).
  # Lateral: the ischial tuberosities, 0.10-0.14 m apart in adults (intertuberous
  # distance; assumption from the range used in saddle fitting); fore-aft: the
  # tuberosities to the thighs on the saddle nose, assumption.
  patch_half_width: 0.06  # m (about x: roll, C_z b^2 = 180 N m/rad at strength 1)
  patch_half_length: 0.10 # m (about y: pitch, 500 N m/rad)

# Footpegs: the ball of the foot on the peg top. Normal (port z) one-sided spring-damper
# (shoe sole and peg rubber: assumption 30 kN/m, 300 N s/m); tangential x, y: linear
# spring-damper to an anchor point (the boot held by friction and the peg teeth), limited
# to mu times the normal force; beyond it the anchor slips (the boot slides).
peg:
  point_from_heel: 0.70   # fraction of foot length (ball of the foot), on the sole
  C_n: 30000.0
  D_n: 300.0
  C_t: 20000.0
  D_t: 200.0
  mu: 0.8
