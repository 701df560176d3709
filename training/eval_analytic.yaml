name: training-analytic
description: >-
  The nominal suite's wheelchair payload scenarios (seeds 0, 1) on the analytic backend, the
  one the agents were trained on; eval_pybullet.yaml is the same on PyBullet (transfer).
seeds: [0, 1]
scenarios:
  - name: wc-50kg
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, backend: analytic, payload: {mass: 50.0}, sensor_noise: 0.005}
  - name: wc-75kg
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, backend: analytic, payload: {mass: 75.0}, sensor_noise: 0.005}
  - name: wc-100kg-fwd15cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, backend: analytic, payload: {mass: 100.0, offset_x: 0.15}, sensor_noise: 0.005}
  - name: wc-75kg-left15cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, backend: analytic, payload: {mass: 75.0, offset_y: 0.15}, sensor_noise: 0.005}
  - name: wc-random-user
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal, backend: analytic, randomize: true, sensor_noise: 0.005}
