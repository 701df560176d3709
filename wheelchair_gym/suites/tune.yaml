name: tune
description: >-
  What the baselines' gains are tuned on (docs/baselines.md §4), kept apart from every test
  suite: its paths, users and seeds appear in no other shipped suite. The power chair on the real
  plant (every drive and contact parameter drawn per seed): a straight run at 1.2 m/s with a user
  sitting forward, a lemniscate with a user drawn per seed, a slow circle on a damp floor, and a
  line up a 1:16 ramp. Seeds 100 and 101.
seeds: [100, 101]
scenarios:
  - name: tune-line-90kg-fwd5cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "a 90 kg user 5 cm forward on a 10 m line at 1.2 m/s, dry floor"
    env:
      payload: {mass: 90.0, offset_x: 0.05}
      floor_friction: [0.7, 0.9]
      trajectory: line
      trajectory_kwargs: {length: 10.0, speed: 1.2, ramp_time: 2.0}
      episode_length: 11.0
  - name: tune-lemniscate-random-user
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "a user drawn per seed on a 2.5 m lemniscate at 0.7 m/s, dry floor"
    env:
      floor_friction: [0.7, 0.9]
      trajectory: lemniscate
      trajectory_kwargs: {size: 2.5, speed: 0.7}
      episode_length: 14.0
  - name: tune-circle-60kg-damp
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "a 60 kg user sitting 8 cm right on a 2 m circle at 0.6 m/s, damp floor 0.5-0.6"
    env:
      payload: {mass: 60.0, offset_y: -0.08}
      floor_friction: [0.5, 0.6]
      trajectory: circle
      trajectory_kwargs: {radius: 2.0, speed: 0.6}
      episode_length: 12.0
  - name: tune-ramp-1in16-85kg
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: "an 85 kg user up a 1:16 ramp on a 6 m line at 0.7 m/s"
    env:
      payload: {mass: 85.0}
      slope: 0.0624
      floor_friction: [0.7, 0.9]
      trajectory: line
      trajectory_kwargs: {length: 6.0, speed: 0.7, ramp_time: 2.0}
      episode_length: 10.0
