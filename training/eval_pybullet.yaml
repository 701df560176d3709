name: training-pybullet
description: >-
  The nominal suite's wheelchair payload scenarios (seeds 0, 1) on PyBullet; eval_analytic.yaml
  is the same on the analytic backend the agents were trained on.
seeds: [0, 1]
scenarios:
  - name: wc-50kg
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, floor_friction: [0.7, 0.9], payload: {mass: 50.0}, sensor_noise: 0.005}
  - name: wc-75kg
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, floor_friction: [0.7, 0.9], payload: {mass: 75.0}, sensor_noise: 0.005}
  - name: wc-100kg-fwd15cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, floor_friction: [0.7, 0.9], payload: {mass: 100.0, offset_x: 0.15}, sensor_noise: 0.005}
  - name: wc-75kg-left15cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, floor_friction: [0.7, 0.9], payload: {mass: 75.0, offset_y: 0.15}, sensor_noise: 0.005}
  - name: wc-random-user
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, floor_friction: [0.7, 0.9], randomize: true, sensor_noise: 0.005}
