name: quick
description: >-
  The thesis comparison in PyBullet, under two minutes on 2 cores: the lab DDMR on its two
  trajectories (a 1 m circle and a 1 m square with rounded 90-degree turns) carrying the thesis'
  3.5 kg load at the centre and 5 cm to the left; the controllers assume it empty. Per seed: floor
  friction drawn from [0.7, 0.9] and encoder-level noise (0.005 rad/s std) on the measured wheel
  speeds, so that the seeds differ (friction alone does not change a non-slipping run). Plus one
  wheelchair scenario on the real plant (100 kg user 15 cm forward), where the pretrained agents
  are scored too.
seeds: [0, 1]
scenarios:
  - name: ddmr-circle-centre
    env_id: wheelchair_gym/DDMRTrack-v0
    env: &ddmr
      plant: ideal
      payload: {mass: 3.5}
      floor_friction: [0.7, 0.9]
      sensor_noise: 0.005
  - name: ddmr-circle-left5cm
    env_id: wheelchair_gym/DDMRTrack-v0
    env:
      plant: ideal
      payload: {mass: 3.5, offset_y: 0.05}
      floor_friction: [0.7, 0.9]
      sensor_noise: 0.005
  - name: ddmr-square-centre
    env_id: wheelchair_gym/DDMRTrack-v0
    env:
      plant: ideal
      <<: *ddmr
      trajectory: square
      trajectory_kwargs: {side: 1.0}
      episode_length: 30.0
  - name: ddmr-square-left5cm
    env_id: wheelchair_gym/DDMRTrack-v0
    env:
      plant: ideal
      payload: {mass: 3.5, offset_y: 0.05}
      floor_friction: [0.7, 0.9]
      sensor_noise: 0.005
      trajectory: square
      trajectory_kwargs: {side: 1.0}
      episode_length: 30.0
  - name: wc-100kg-fwd15cm
    env_id: wheelchair_gym/WheelchairTrack-v0
    description: >-
      The power wheelchair on the real plant (the standard tier's chair: motor drive, latency,
      encoders, odometry with a position fix, caster friction) with a 100 kg user leaning 15 cm
      forward (the controllers assume 75 kg centred), where the shipped agents, trained on the
      real plant, are scored beside the controllers.
    env:
      payload: {mass: 100.0, offset_x: 0.15}
      floor_friction: [0.7, 0.9]
