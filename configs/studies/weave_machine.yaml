# Weave at 60 m/s of the motorcycle alone (the machine of `cosim stability`: its lumped
# rigid rider, hands off), for the weave study (configs/studies/weave.yaml): straight
# running at ${speed} m/s, the drive torque that holds the speed (steady straight
# running of cosim.models.motorcycle.linear: 305.3 N m at 60 m/s), and a steering
# torque pulse (one sine period of ${pulse} N m at 3.5 Hz, at 0.5 s) that excites the
# weave; then the free transient. The weave identified from it is checked against the
# linear eigenvalue (docs/studies.md, "Weave at 60 m/s"). RK4 at 1 ms: semi-implicit Euler
# at 1 ms makes the weave 0.09 1/s less damped than the linear model (its tyres relax with
# sigma / v = 3.3 ms at 60 m/s), RK4 matches it to 1e-4 1/s.
#   cosim run configs/studies/weave_machine.yaml --set steering_damper=10
description: motorcycle alone at ${speed} m/s, steering torque pulse, steering damper ${steering_damper} N m s/rad
vars:
  speed: 60.0              # [m/s]
  steering_damper: 6.0     # [N m s/rad] (sport_touring: 6)
  drive: 305.28            # [N m] drive torque of steady straight running at 60 m/s
  pulse: 5.0               # [N m] steering torque pulse amplitude
fmus:
  motorcycle:
    fmu: motorcycle
    parameters: {parameter_set: sport_touring, lumped_rider: true, v0: "${speed}",
                 overrides: "{steering_damper: ${steering_damper}}", method: rk4,
                 substeps: 1}
  drive: {fmu: signal_source, parameters: {kind: constant, amplitude: "${drive}"}}
  pulse:
    fmu: signal_source
    parameters: {kind: chirp, f0: 3.5, f1: 3.5, duration: 0.285714, amplitude: "${pulse}",
                 start: 0.5}
connections:
  - {from: drive.y, to: motorcycle.drive_torque}
  - {from: pulse.y, to: motorcycle.steer_torque}
master: {algorithm: jacobi, step: 0.001, start: 0.0, stop: 8.0, output_interval: 0.005}
outputs: [pulse.y, motorcycle.speed, motorcycle.roll, motorcycle.yaw_rate, motorcycle.steer,
          motorcycle.steer_rate]
plot: [motorcycle.roll, motorcycle.yaw_rate, motorcycle.steer]
metrics:
  speed_end: {signal: motorcycle.speed, stat: final}            # [m/s]
  steer_max: {signal: motorcycle.steer, stat: maxabs}           # [rad]
sweep:
  vary: {steering_damper: [6.0, 10.0]}
