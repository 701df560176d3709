name: standard
description: >-
  The everyday power chair on the real plant (plant="real": motor drive, 20-50 ms latency,
  2048-count encoders, odometry fused with a 10 Hz fix, caster friction, compliant tyres, anti-tip
  rollers; every drive and contact parameter drawn per seed): users of 50-100 kg with CoG
  offsets up to 15 cm, dry and wet floors, a 1:12 ramp and cross slope, pushes, door thresholds,
  a ramp with its transitions, a corridor's 90-degree turn, a pivot turn in a doorway and
  reversing out of a lift. The controllers assume the nominal 75 kg centred user. Five seeds
  per scenario; per seed the floor friction is drawn from its range.
seeds: [0, 1, 2, 3, 4]
scenarios:
  - name: wc-50kg
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "a 50 kg user, centred, on the 3 m figure-eight at 0.8 m/s, dry floor"
    env: {payload: {mass: 50.0}, floor_friction: [0.7, 0.9]}
  - name: wc-100kg-fwd15cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "a 100 kg user leaning 15 cm forward"
    env: {payload: {mass: 100.0, offset_x: 0.15}, floor_friction: [0.7, 0.9]}
  - name: wc-random-user
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "a user drawn per seed: 50-100 kg, CoG up to 15 cm off in any direction"
    env: {floor_friction: [0.7, 0.9]}
  - name: wc-wet-floor
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "75 kg on a wet floor (friction 0.35-0.45)"
    env: {payload: {mass: 75.0}, floor_friction: [0.35, 0.45]}
  - name: wc-ramp-1in12
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "75 kg, the figure-eight across a 1:12 ramp (the ADA maximum)"
    env: {payload: {mass: 75.0}, slope: 0.0831, floor_friction: [0.7, 0.9]}
  - name: wc-cross-slope-1in12
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "100 kg sitting 10 cm to the left on a 1:12 cross slope"
    env: {payload: {mass: 100.0, offset_y: 0.1}, cross_slope: 0.0831, floor_friction: [0.7, 0.9]}
  - name: wc-push
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "75 kg, pushed at the CoG once a second on average with 60-120 N for 0.3 s"
    env:
      payload: {mass: 75.0}
      push: {rate: 1.0, force: [60.0, 120.0], duration: 0.3}
      floor_friction: [0.7, 0.9]
  - name: wc-thresholds
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      75 kg at 0.8 m/s over two door thresholds: a bevelled 13 mm one (the ADA limit) and an
      old square-edged 20 mm one
    env:
      payload: {mass: 75.0}
      floor_friction: [0.7, 0.9]
      trajectory: line
      trajectory_kwargs: {length: 4.5, speed: 0.8, ramp_time: 1.5}
      episode_length: 8.0
      terrain:
        - {type: bump, x: 1.5, height: 0.013, depth: 0.06, bevel: 0.026}
        - {type: bump, x: 3.2, height: 0.02, depth: 0.04}
  - name: wc-ramp-transitions
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      100 kg up a 1:12 ramp of 0.3 m rise with 0.6 m rounded transitions at foot and top, onto
      its landing, at 0.6 m/s
    env:
      payload: {mass: 100.0}
      floor_friction: [0.7, 0.9]
      trajectory: line
      trajectory_kwargs: {length: 7.0, speed: 0.6, ramp_time: 2.0}
      episode_length: 15.0
      terrain:
        - {type: ramp, x0: 1.5, length: 3.6, rise: 0.3, transition: 0.6, landing: 4.0, width: 3.0}
  - name: wc-corridor-turn
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      75 kg along a corridor and round its 90-degree corner on a 0.7 m radius at 0.6 m/s
    env:
      payload: {mass: 75.0}
      floor_friction: [0.7, 0.9]
      trajectory: waypoints
      trajectory_kwargs:
        points: [[0, 0], [1, 0], [2, 0], [2.35, 0.094], [2.606, 0.35], [2.7, 0.7], [2.7, 1.7],
                 [2.7, 2.7]]
        speed: 0.6
      episode_length: 12.0
  - name: wc-doorway-pivot
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      75 kg into a doorway's landing, a pivot turn of 90 degrees in place, then through the door
      over its 13 mm threshold
    env:
      payload: {mass: 75.0}
      floor_friction: [0.7, 0.9]
      trajectory: moves
      trajectory_kwargs: {moves: [[1.5, 0.0], [0.0, 1.5708], [1.5, 0.0]], speed: 0.5, turn_rate: 0.8}
      episode_length: 16.0
      terrain:
        - {type: bump, x: 1.5, y: 0.8, yaw: 1.5708, width: 0.9, height: 0.013, depth: 0.06, bevel: 0.026}
  - name: wc-lift-reverse
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      a 100 kg user reversing 1.8 m out of a lift over its 10 mm sill, then a pivot of 90 degrees
      and away forwards
    env:
      payload: {mass: 100.0}
      floor_friction: [0.7, 0.9]
      trajectory: moves
      trajectory_kwargs: {moves: [[-1.8, 0.0], [0.0, 1.5708], [1.5, 0.0]], speed: 0.4, turn_rate: 0.8}
      episode_length: 18.0
      terrain:
        - {type: bump, x: -0.85, yaw: 3.1416, width: 0.9, height: 0.01, depth: 0.03, bevel: 0.01}
