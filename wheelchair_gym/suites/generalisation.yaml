name: generalisation
description: >-
  Held out from every shipped training config (which all drive the 3 m figure-eight at 0.8 m/s)
  and from the other suites' paths and seeds: the power chair on the real plant (every drive and
  contact parameter drawn per seed) on reference families and speeds no agent was trained on: a
  clockwise circle at 1 m/s, a slow lemniscate with a heavy user leaning forward on a damp floor,
  a waypoint path through an office at 0.9 m/s, reversing and pivoting between two bays, a slow
  square of pivots, and a large, fast figure-eight up a 1:16 ramp. Scores what a learned policy
  carries over beyond its training paths; a controller's row here is its baseline. Seeds 200-202.
seeds: [200, 201, 202]
scenarios:
  - name: gen-circle-3m-cw-fast
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "85 kg on a 3 m circle driven clockwise at 1.0 m/s, dry floor"
    env:
      payload: {mass: 85.0}
      floor_friction: [0.7, 0.9]
      trajectory: circle
      trajectory_kwargs: {radius: 3.0, speed: 1.0, direction: -1}
  - name: gen-lemniscate-slow-heavy-damp
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "95 kg sitting 10 cm forward on a 2 m lemniscate at 0.5 m/s, damp floor 0.5-0.6"
    env:
      payload: {mass: 95.0, offset_x: 0.1}
      floor_friction: [0.5, 0.6]
      trajectory: lemniscate
      trajectory_kwargs: {size: 2.0, speed: 0.5}
  - name: gen-office-waypoints
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "a user drawn per seed through five office waypoints at 0.9 m/s, dry floor"
    env:
      floor_friction: [0.7, 0.9]
      trajectory: waypoints
      trajectory_kwargs: {points: [[0.0, 0.0], [3.0, 0.0], [4.5, 1.5], [3.0, 3.5], [0.5, 3.5]], speed: 0.9}
  - name: gen-bay-reverse-pivot
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      70 kg out of one bay backwards, a pivot, along, a pivot back and forwards into the next
      bay, at 0.6 m/s
    env:
      payload: {mass: 70.0}
      floor_friction: [0.7, 0.9]
      trajectory: moves
      trajectory_kwargs: {moves: [[-1.2, 0.0], [0.0, 1.5708], [2.0, 0.0], [0.0, -1.5708], [1.2, 0.0]], speed: 0.6, turn_rate: 0.8}
      episode_length: 22.0
  - name: gen-square-pivots-slow
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "55 kg sitting 8 cm left on a 2.5 m square of rounded turns at 0.3 m/s, wet floor"
    env:
      payload: {mass: 55.0, offset_y: 0.08}
      floor_friction: [0.35, 0.45]
      trajectory: square
      trajectory_kwargs: {side: 2.5, speed: 0.3, turn_rate: 0.6}
  - name: gen-figure-eight-4m-fast-ramp
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "65 kg on a 4 m figure-eight at 1.2 m/s across a 1:16 ramp, dry floor"
    env:
      payload: {mass: 65.0}
      slope: 0.0624
      floor_friction: [0.7, 0.9]
      trajectory: figure_eight
      trajectory_kwargs: {size: 4.0, speed: 1.2}
