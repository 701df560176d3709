name: plant_effects
description: >-
  What each effect of the real chair costs (docs/pybullet.md §9): the power wheelchair on its
  3 m figure-eight at 0.8 m/s in PyBullet, users 50-100 kg with the CoG up to 15 cm off, on the
  ideal plant, with each stage of plant="real" alone (the others neutral: no latency, a
  million-count encoder, exact calibration, the true pose, free casters, a lossless drive that
  keeps only the motor's torque-speed limit), and with all of them (the real plant's defaults,
  every parameter drawn per episode). The neutral plant keeps the compliant tyres: four rigid
  contacts share the load in a way the solver picks, which can leave a drive wheel unloaded
  (the rigid-tyres row shows it).
seeds: [0, 1, 2]
scenarios:
  - name: ideal
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: ideal}
  - name: drive
    env_id: wheelchair_gym/WheelchairTrack-v0
    env:
      plant: real
      real_plant: &neutral
        latency: 0.0
        counts_per_rev: 1048576
        radius_error: 0.0
        track_error: 0.0
        localization: "true"
        caster_friction: 0.0
        caster_damping: 0.0
        caster_scrub: 0.0
        tyre_stiffness: 150000.0
        tyre_damping: 1500.0
        drive: {battery_resistance: 0.04, current_lag: 0.0075, backlash: 0.01745, coulomb_friction: 1.0, viscous_friction: 0.2}
  - name: motor-limit-only
    env_id: wheelchair_gym/WheelchairTrack-v0
    env:
      plant: real
      real_plant: &lossless
        <<: *neutral
        drive: {battery_resistance: 0.0, current_lag: 0.0, backlash: 0.0, coulomb_friction: 0.0, viscous_friction: 0.0}
  - name: latency
    env_id: wheelchair_gym/WheelchairTrack-v0
    env:
      plant: real
      real_plant: {<<: *lossless, latency: [0.02, 0.05]}
  - name: encoders
    env_id: wheelchair_gym/WheelchairTrack-v0
    env:
      plant: real
      real_plant: {<<: *lossless, counts_per_rev: 2048}
  - name: odometry-fix
    env_id: wheelchair_gym/WheelchairTrack-v0
    env:
      plant: real
      real_plant: {<<: *lossless, radius_error: 0.0075, track_error: 0.015, localization: odometry+fix}
  - name: casters
    env_id: wheelchair_gym/WheelchairTrack-v0
    env:
      plant: real
      real_plant: {<<: *lossless, caster_friction: 1.0, caster_damping: 0.05, caster_scrub: 0.0125}
  - name: rigid-tyres
    env_id: wheelchair_gym/WheelchairTrack-v0
    env:
      plant: real
      real_plant: {<<: *lossless, tyre_stiffness: 0.0, tyre_damping: 0.0}
  - name: all
    env_id: wheelchair_gym/WheelchairTrack-v0
    env: {plant: real}
