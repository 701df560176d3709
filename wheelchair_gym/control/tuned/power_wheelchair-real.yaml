# Written by `wheelchair-gym tune --write-defaults`; see docs/baselines.md §4.
study:
  suite: tune
  trials: 30
  seed: 0
  objective: IQM rmse_pos (mm) + 0.05 IQM tv_torque (N m/s) + 100 (1 - success) +
    100 step_error + 1000 yaw_rate_std (rad/s) + 2 torque_std (N m)
  command: wheelchair-gym tune --controller 2tsm,pid,lsm,lsm-bl,ntsm,ntsm-bl --trials
    30 --seed 0 --suite tune --write-defaults
  controllers:
    2tsm:
      best_trial: 29
      objective: 109.9521
      params:
        outer.kx: 4.49965128999329
        outer.ky: 7.096858345658189
        outer.kth: 8.10762070931417
        yaw_friction: 17.74388106365388
        friction_band: 0.006890456262264105
        alpha: 0.841272330493178
        t_conv: 2.0917064918711246
        switching_scale_v: 0.8078993829065853
        switching_scale_w: 1.545382443345279
        lipschitz_scale: 8.99100656072642
        feedforward: 0.6418423600590466
        boundary_layer: 0.07844434179040961
    pid:
      best_trial: 33
      objective: 90.3169
      params:
        outer.kx: 2.709422602457638
        outer.ky: 2.7086590682427034
        outer.kth: 6.189117120846791
        yaw_friction: 22.47455448368412
        friction_band: 0.0430192934257762
        kp: 11.298166810774527
        ki: 48.873453587359045
        kd: 0.018490082180577076
        derivative_tau: 0.026713810936220633
    lsm:
      best_trial: 22
      objective: 117.4564
      params:
        outer.kx: 3.9388745062639794
        outer.ky: 17.339744679961704
        outer.kth: 10.010666298580578
        yaw_friction: 10.698168997077957
        friction_band: 0.07109298739965805
        gamma: 1.9929577607949711
        switching_scale_v: 0.767314214899335
        switching_scale_w: 0.6646448213569381
    lsm-bl:
      best_trial: 31
      objective: 100.3025
      params:
        outer.kx: 1.1607972368885453
        outer.ky: 2.441137446898293
        outer.kth: 2.9171850172840306
        yaw_friction: 9.604434718338267
        friction_band: 0.02948926656147865
        gamma: 9.701597316690172
        switching_scale_v: 0.5276630313341003
        switching_scale_w: 1.3282171427054632
        boundary_layer: 0.40663132983084554
    ntsm:
      best_trial: 26
      objective: 160.9208
      params:
        outer.kx: 3.220920883256621
        outer.ky: 16.395696692605377
        outer.kth: 6.774737803108742
        yaw_friction: 0.5090137447098823
        friction_band: 0.01687055714415609
        gamma: 1.0078531030615585
        ratio: 1.3256336918723393
        switching_scale_v: 0.8493893196232356
        switching_scale_w: 1.1009887496823616
    ntsm-bl:
      best_trial: 17
      objective: 81.886
      params:
        outer.kx: 2.1507921980126534
        outer.ky: 3.9773286684453977
        outer.kth: 4.751788099300405
        yaw_friction: 24.666568959575308
        friction_band: 0.010003416689757294
        gamma: 1.4578639053704718
        ratio: 1.3899492714285624
        switching_scale_v: 13.226019464078403
        switching_scale_w: 3.4290574357357793
        boundary_layer: 0.4363867434551716
controllers:
  2tsm:
    outer:
      kx: 4.49965128999329
      ky: 7.096858345658189
      kth: 8.10762070931417
    yaw_friction: 17.74388106365388
    friction_band: 0.006890456262264105
    alpha: 0.841272330493178
    feedforward: 0.6418423600590466
    boundary_layer: 0.07844434179040961
    switching_scale:
    - 0.8078993829065853
    - 1.545382443345279
    gamma1: 6.0586262086518605
    gamma2: 7.704606932568178
    lipschitz:
    - 44.9550328036321
    - 134.8650984108963
    switching_cap:
    - 0.6006970438630207
    - 3.3635999594460304
  pid:
    outer:
      kx: 2.709422602457638
      ky: 2.7086590682427034
      kth: 6.189117120846791
    yaw_friction: 22.47455448368412
    friction_band: 0.0430192934257762
    kp: 11.298166810774527
    ki: 48.873453587359045
    kd: 0.018490082180577076
    derivative_tau: 0.026713810936220633
  lsm:
    outer:
      kx: 3.9388745062639794
      ky: 17.339744679961704
      kth: 10.010666298580578
    yaw_friction: 10.698168997077957
    friction_band: 0.07109298739965805
    gamma: 1.9929577607949711
    switching_scale:
    - 0.767314214899335
    - 0.6646448213569381
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  lsm-bl:
    outer:
      kx: 1.1607972368885453
      ky: 2.441137446898293
      kth: 2.9171850172840306
    yaw_friction: 9.604434718338267
    friction_band: 0.02948926656147865
    gamma: 9.701597316690172
    boundary_layer: 0.40663132983084554
    switching_scale:
    - 0.5276630313341003
    - 1.3282171427054632
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  ntsm:
    outer:
      kx: 3.220920883256621
      ky: 16.395696692605377
      kth: 6.774737803108742
    yaw_friction: 0.5090137447098823
    friction_band: 0.01687055714415609
    gamma: 1.0078531030615585
    ratio: 1.3256336918723393
    switching_scale:
    - 0.8493893196232356
    - 1.1009887496823616
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  ntsm-bl:
    outer:
      kx: 2.1507921980126534
      ky: 3.9773286684453977
      kth: 4.751788099300405
    yaw_friction: 24.666568959575308
    friction_band: 0.010003416689757294
    gamma: 1.4578639053704718
    ratio: 1.3899492714285624
    boundary_layer: 0.4363867434551716
    switching_scale:
    - 13.226019464078403
    - 3.4290574357357793
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
