# Written by `wheelchair-gym tune --write-defaults`; see docs/baselines.md §4.
study:
  suite: tune
  trials: 30
  seed: 0
  objective: IQM rmse_pos (mm) + 0.05 IQM tv_torque (N m/s) + 100 (1 - success) +
    100 step_error + 1000 yaw_rate_std (rad/s) + 2 torque_std (N m) + 100 (line shortfall
    + step shortfall); the line the worst of three at the casters' friction range
  command: wheelchair-gym tune --controller 2tsm,pid,lsm,lsm-bl,ntsm,ntsm-bl --trials
    30 --seed 0 --suite tune --write-defaults --warm-start
  controllers:
    2tsm:
      best_trial: 23
      objective: 393.3256
      params:
        outer.kx: 2.795624847099089
        outer.ky: 9.717798160998436
        outer.kth: 10.40933681937056
        outer.dead_band: 0.05279874836971876
        yaw_friction: 20.617435739537036
        friction_band: 0.018156357506745623
        alpha: 0.7039514768432935
        t_conv: 1.2343325025039318
        switching_scale_v: 1.4348402139058234
        switching_scale_w: 1.7967735058631125
        lipschitz_scale: 9.17176656404474
        feedforward: 0.5470031751178112
        boundary_layer: 0.025271604629276048
      start:
        outer.kx: 4.49965128999329
        outer.ky: 7.096858345658189
        outer.kth: 8.10762070931417
        outer.dead_band: 0.0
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
      best_trial: 26
      objective: 360.049
      params:
        outer.kx: 1.8269144451452548
        outer.ky: 6.820383708993555
        outer.kth: 2.918461204945753
        outer.dead_band: 0.1805084332974482
        yaw_friction: 4.083213471249065
        friction_band: 0.013795264876821919
        kp: 23.863020404806452
        ki: 490.7411185722008
        kd: 1.128771921768314
        derivative_tau: 0.09771802482365387
      start:
        outer.kx: 2.709422602457638
        outer.ky: 2.7086590682427034
        outer.kth: 6.189117120846791
        outer.dead_band: 0.0
        yaw_friction: 22.47455448368412
        friction_band: 0.0430192934257762
        kp: 11.298166810774527
        ki: 48.873453587359045
        kd: 0.018490082180577076
        derivative_tau: 0.026713810936220633
    lsm:
      best_trial: 19
      objective: 276.0976
      params:
        outer.kx: 4.537210238387697
        outer.ky: 7.837836022072139
        outer.kth: 8.681940289486752
        outer.dead_band: 0.034556749458339385
        yaw_friction: 14.04501107323135
        friction_band: 0.019659599926931247
        gamma: 3.6494069615443867
        switching_scale_v: 0.12035908328614313
        switching_scale_w: 0.38061361519644576
      start:
        outer.kx: 3.9388745062639794
        outer.ky: 17.339744679961704
        outer.kth: 10.010666298580578
        outer.dead_band: 0.0
        yaw_friction: 10.698168997077957
        friction_band: 0.07109298739965805
        gamma: 1.9929577607949711
        switching_scale_v: 0.767314214899335
        switching_scale_w: 0.6646448213569381
    lsm-bl:
      best_trial: 18
      objective: 106.0575
      params:
        outer.kx: 5.456712732924066
        outer.ky: 3.712720991892316
        outer.kth: 9.477761089791276
        outer.dead_band: 0.20172887721794358
        yaw_friction: 8.156377149379413
        friction_band: 0.00996981313895964
        gamma: 5.546177653336789
        switching_scale_v: 0.9080015519712327
        switching_scale_w: 0.4931690518527363
        boundary_layer: 0.18553333054710353
      start:
        outer.kx: 1.1607972368885453
        outer.ky: 2.441137446898293
        outer.kth: 2.9171850172840306
        outer.dead_band: 0.0
        yaw_friction: 9.604434718338267
        friction_band: 0.02948926656147865
        gamma: 9.701597316690172
        switching_scale_v: 0.5276630313341003
        switching_scale_w: 1.3282171427054632
        boundary_layer: 0.40663132983084554
    ntsm:
      best_trial: 28
      objective: 117.2964
      params:
        outer.kx: 4.929819863978609
        outer.ky: 3.154629610756206
        outer.kth: 7.243560602792849
        outer.dead_band: 0.2866077267423914
        yaw_friction: 12.192690508304388
        friction_band: 0.005290455488221954
        gamma: 5.5165063503818725
        ratio: 1.3250722646798412
        switching_scale_v: 0.48169113614660175
        switching_scale_w: 0.20211050948253637
      start:
        outer.kx: 3.220920883256621
        outer.ky: 16.395696692605377
        outer.kth: 6.774737803108742
        outer.dead_band: 0.0
        yaw_friction: 0.5090137447098823
        friction_band: 0.01687055714415609
        gamma: 1.0078531030615585
        ratio: 1.3256336918723393
        switching_scale_v: 0.8493893196232356
        switching_scale_w: 1.1009887496823616
    ntsm-bl:
      best_trial: 14
      objective: 272.6836
      params:
        outer.kx: 3.9367105779966933
        outer.ky: 3.628853347610469
        outer.kth: 9.19232245116
        outer.dead_band: 0.03542205587486295
        yaw_friction: 23.79974692238326
        friction_band: 0.018032606737435463
        gamma: 1.2496403872918125
        ratio: 1.464135993900598
        switching_scale_v: 4.832325170436998
        switching_scale_w: 5.885786102468026
        boundary_layer: 0.3258097176679278
      start:
        outer.kx: 2.1507921980126534
        outer.ky: 3.9773286684453977
        outer.kth: 4.751788099300405
        outer.dead_band: 0.0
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
      kx: 2.795624847099089
      ky: 9.717798160998436
      kth: 10.40933681937056
      dead_band: 0.05279874836971876
    yaw_friction: 20.617435739537036
    friction_band: 0.018156357506745623
    alpha: 0.7039514768432935
    feedforward: 0.5470031751178112
    boundary_layer: 0.025271604629276048
    switching_scale:
    - 1.4348402139058234
    - 1.7967735058631125
    gamma1: 5.7203014762737325
    gamma2: 6.24110904414589
    lipschitz:
    - 45.8588328202237
    - 137.5764984606711
    switching_cap:
    - 0.6006970438630207
    - 3.3635999594460304
  pid:
    outer:
      kx: 1.8269144451452548
      ky: 6.820383708993555
      kth: 2.918461204945753
      dead_band: 0.1805084332974482
    yaw_friction: 4.083213471249065
    friction_band: 0.013795264876821919
    kp: 23.863020404806452
    ki: 490.7411185722008
    kd: 1.128771921768314
    derivative_tau: 0.09771802482365387
  lsm:
    outer:
      kx: 4.537210238387697
      ky: 7.837836022072139
      kth: 8.681940289486752
      dead_band: 0.034556749458339385
    yaw_friction: 14.04501107323135
    friction_band: 0.019659599926931247
    gamma: 3.6494069615443867
    switching_scale:
    - 0.12035908328614313
    - 0.38061361519644576
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  lsm-bl:
    outer:
      kx: 5.456712732924066
      ky: 3.712720991892316
      kth: 9.477761089791276
      dead_band: 0.20172887721794358
    yaw_friction: 8.156377149379413
    friction_band: 0.00996981313895964
    gamma: 5.546177653336789
    boundary_layer: 0.18553333054710353
    switching_scale:
    - 0.9080015519712327
    - 0.4931690518527363
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  ntsm:
    outer:
      kx: 4.929819863978609
      ky: 3.154629610756206
      kth: 7.243560602792849
      dead_band: 0.2866077267423914
    yaw_friction: 12.192690508304388
    friction_band: 0.005290455488221954
    gamma: 5.5165063503818725
    ratio: 1.3250722646798412
    switching_scale:
    - 0.48169113614660175
    - 0.20211050948253637
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  ntsm-bl:
    outer:
      kx: 3.9367105779966933
      ky: 3.628853347610469
      kth: 9.19232245116
      dead_band: 0.03542205587486295
    yaw_friction: 23.79974692238326
    friction_band: 0.018032606737435463
    gamma: 1.2496403872918125
    ratio: 1.464135993900598
    boundary_layer: 0.3258097176679278
    switching_scale:
    - 4.832325170436998
    - 5.885786102468026
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
