# The coupled ride steered by torque (the paper's actuator mode "torque/force by
# motorcycle rider controller"; docs/road_and_control.md, "Steering by torque"): the
# controller's roll loop gives a desired steer, the rider's steering torque is
# 300 N m/rad (steer_d - steer) - 20 N m s/rad steer_rate (the steer-servo tuning of
# the controller defaults, now a torque), at most 60 N m; the rider body's arms apply
# it through the grips (rider.steer_torque); the arm PIDs follow the joint map at the
# measured steer (the posture on the turned bars). Runs set the track and speed, e.g.
#   cosim run configs/steer_torque.yaml --set speed=40 \
#     --set 'road.track="{segments: [{type: straight, length: 3000}], speed: 40}"'
# (the track parameter is a String: the inline YAML in quotes)
# The arms are a PD impedance about the posture on the turned bars (PID integral time
# 1e3 s instead of 0.5 s, holding torques preloaded): integrators that restore the arm
# angles would take up any steady steering torque within seconds (the torque a turn
# needs is held by the arms); with them the 10 m/s straight kept a +-1-6 deg roll
# oscillation and the 40 m/s turn a 6 s lateral one (docs/road_and_control.md).
extends: ride_base.yaml
description: coupled ride steered by torque (base)
fmus:
  rider:
    parameters: {integral_time: 1000.0}
  controller:
    parameters:
      steer_torque_mode: 1.0
      steer_torque_max: 60.0
      steer.kp: 300.0
      steer.kd: 20.0
      steer.u_max: 60.0
      # the roll loop: more rate damping than the controller defaults (1.0 / 0.2 / 0.3,
      # the steer-servo tuning on the motorcycle alone), with which the heavier riders
      # at strength 0.5 kept a 0.5 Hz roll limit cycle with their swaying upper body
      # (the 80 kg rider 4.6 deg, r.m.s. 0.34 m) and the 100 kg rider fell at 11.5 s
      # (the grid at kp 1.0-1.6 x kd 0.45-0.75 in docs/road_and_control.md)
      roll.kp: 1.3
      roll.ki: 0.2
      roll.kd: 0.55
      # the roll loop's output x (15 / v)^1.1: at 60 m/s the roll gain of the defaults
      # (x (15 / v)^1 kept a 1.1 Hz roll limit cycle of 0.7 deg after the hip shake)
      roll_speed_exponent: 1.1
      heading.kp: 0.9
      lateral.kp: 0.1
      lateral.ki: 0.02
      # above 20 m/s (outer_speed_ref): the lateral loop x (20 / v)^1, the heading loop
      # x (v / 20)^3 (the angle mode's x (20 / v)^3 and x (v / 20)^1.5 left the 40 m/s
      # turn on R = 400 m oscillating laterally, r.m.s. 1.3 m; docs/road_and_control.md)
      lateral_speed_exponent: 1.0
      heading_speed_exponent: 3.0
