name: hard
description: >-
  The edge of the power chair's envelope on the real plant: near its top speed where traction
  allows, 2 m/s^2 of lateral acceleration, an emergency stop on a 1:12 downhill with a heavy
  forward-leaning user, a turn on a cross slope with the user on the downhill side, icy floors
  (friction 0.1-0.3), 60-80 ms of latency, heavy pushes, a 5 cm kerb taken with a run-up, and a
  brisk start up a 1:12 ramp without anti-tip rollers (a rear-heavy user: a controller that
  overshoots the acceleration goes over backwards). Every reference passes the real plant's
  feasibility check. Five seeds per scenario; per seed the floor friction is drawn from its range.
seeds: [0, 1, 2, 3, 4]
scenarios:
  - name: hard-top-speed
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "75 kg on the 3 m figure-eight at 1.5 m/s (peak lateral acceleration 1.7 m/s^2)"
    env:
      payload: {mass: 75.0}
      floor_friction: [0.7, 0.9]
      trajectory_kwargs: {size: 3.0, speed: 1.5}
  - name: hard-lateral-2ms2
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "100 kg round a 0.6 m circle at 1.1 m/s (2 m/s^2 lateral)"
    env:
      payload: {mass: 100.0}
      floor_friction: [0.7, 0.9]
      trajectory: circle
      trajectory_kwargs: {radius: 0.6, speed: 1.1, ramp_time: 3.0}
      episode_length: 12.0
  - name: hard-downhill-stop
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      a 100 kg user leaning 15 cm forward, 1.2 m/s down a 1:12 ramp, then a quick stop in 2.5 s
      (peak 0.9 m/s^2: braking moves load onto the casters, off the drive wheels)
    env:
      payload: {mass: 100.0, offset_x: 0.15}
      slope: 0.0831
      floor_friction: [0.7, 0.9]
      trajectory: line
      trajectory_kwargs: {length: 5.0, speed: 1.2, ramp_time: 2.0, stop_time: 2.5, heading: 3.1416}
      episode_length: 8.0
  - name: hard-cross-slope-turn
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      100 kg sitting 15 cm to the downhill side on a 1:12 cross slope, the figure-eight at 0.9 m/s
    env:
      payload: {mass: 100.0, offset_y: -0.15}
      cross_slope: 0.0831
      floor_friction: [0.7, 0.9]
      trajectory_kwargs: {size: 3.0, speed: 0.9}
  - name: hard-ice
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "75 kg on ice to wet tiles (friction 0.1-0.3), the figure-eight at 0.5 m/s"
    env:
      payload: {mass: 75.0}
      floor_friction: [0.1, 0.3]
      trajectory_kwargs: {size: 3.0, speed: 0.5, ramp_time: 4.0}
  - name: hard-latency-80ms
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "75 kg, 60-80 ms from command to torque (a slow bus or a remote joystick)"
    env:
      payload: {mass: 75.0}
      floor_friction: [0.7, 0.9]
      real_plant: {latency: [0.06, 0.08]}
  - name: hard-heavy-pushes
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "75 kg, shoved at the CoG once a second on average with 150-250 N for 0.3 s"
    env:
      payload: {mass: 75.0}
      floor_friction: [0.7, 0.9]
      push: {rate: 1.0, force: [150.0, 250.0], duration: 0.3}
  - name: hard-kerb-5cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      75 kg at 1 m/s up a 5 cm kerb whose edge is cut at 1:2 (10 cm), onto a 2 m platform: the
      casters need a run-up (a square 5 cm edge wants about 1 kN, twice what the drive gives)
    env:
      payload: {mass: 75.0}
      floor_friction: [0.7, 0.9]
      trajectory: line
      trajectory_kwargs: {length: 3.6, speed: 1.0, ramp_time: 2.0}
      episode_length: 7.0
      terrain:
        - {type: bump, x: 2.3, height: 0.05, depth: 2.0, bevel: 0.1}
  - name: hard-steep-start-no-rollers
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      a 100 kg user leaning 15 cm back, the rollers removed, pulling away up a 1:12 ramp to
      1 m/s in 2.2 s (peak 0.85 m/s^2; a torque overshoot lifts the casters)
    env:
      payload: {mass: 100.0, offset_x: -0.15}
      slope: 0.0831
      floor_friction: [0.7, 0.9]
      real_plant: {anti_tip: false}
      trajectory: line
      trajectory_kwargs: {length: 4.0, speed: 1.0, ramp_time: 2.2}
      episode_length: 6.0
