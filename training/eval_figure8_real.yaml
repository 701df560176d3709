name: figure8-real
description: >-
  The chair's nominal figure-eight on the real plant in PyBullet: the 3 m figure-eight at 0.8 m/s
  (20 s) with the nominal user (75 kg, centred) on a dry floor (friction 0.7-0.9), every
  drive, sensing and contact parameter of the real plant drawn per seed. Ten seeds; the success
  target of PPO from scratch is scored here (training/NOTES.md).
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
scenarios:
  - name: wc-75kg-figure8
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {payload: {mass: 75.0}, floor_friction: [0.7, 0.9]}
