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
      best_trial: 28
      objective: 103.2489
      params:
        outer.kx: 5.858627782866601
        outer.ky: 3.2660240750842875
        outer.kth: 2.1922465361398107
        alpha: 0.8709980508993487
        t_conv: 2.429949562149139
        switching_scale_v: 2.037955550167837
        switching_scale_w: 8.761738606106798
        lipschitz_scale: 1.7661018928197303
        feedforward: 0.8422696591457238
        boundary_layer: 1.4435647776567457
    pid:
      best_trial: 30
      objective: 125.5931
      params:
        outer.kx: 5.8289592998732696
        outer.ky: 3.4880675966741372
        outer.kth: 4.889727269579249
        kp: 38.912390049138146
        ki: 63.45595183484574
        kd: 0.19693082411927423
        derivative_tau: 0.03146435935098888
    lsm:
      best_trial: 17
      objective: 118.2824
      params:
        outer.kx: 1.9439222170409751
        outer.ky: 5.076521553172684
        outer.kth: 8.320387762245781
        gamma: 5.791509682215905
        switching_scale_v: 0.6115006917905961
        switching_scale_w: 0.7429299007265094
    lsm-bl:
      best_trial: 25
      objective: 105.8847
      params:
        outer.kx: 4.716862926736129
        outer.ky: 2.959063148352502
        outer.kth: 7.273672194242569
        gamma: 7.838205788231113
        switching_scale_v: 0.6601138133857888
        switching_scale_w: 0.6085571063095097
        boundary_layer: 0.1065940533730581
    ntsm:
      best_trial: 23
      objective: 155.1295
      params:
        outer.kx: 0.5827953556025182
        outer.ky: 5.648134188960605
        outer.kth: 7.152158250770206
        gamma: 2.9480895257456097
        ratio: 1.6480837704643343
        switching_scale_v: 0.6323703954773437
        switching_scale_w: 0.9944699235663523
    ntsm-bl:
      best_trial: 27
      objective: 113.0959
      params:
        outer.kx: 1.5907595713363298
        outer.ky: 14.594776203332554
        outer.kth: 10.822268430413454
        gamma: 2.4073115775023526
        ratio: 1.4285185153602027
        switching_scale_v: 2.5046800171547705
        switching_scale_w: 3.9573313867727946
        boundary_layer: 0.10442270277939897
controllers:
  2tsm:
    outer:
      kx: 5.858627782866601
      ky: 3.2660240750842875
      kth: 2.1922465361398107
    alpha: 0.8709980508993487
    feedforward: 0.8422696591457238
    boundary_layer: 1.4435647776567457
    switching_scale:
    - 2.037955550167837
    - 8.761738606106798
    gamma1: 6.42106500320091
    gamma2: 8.79956623275985
    lipschitz:
    - 8.830509464098652
    - 26.491528392295955
    switching_cap:
    - 0.6006970438630207
    - 3.3635999594460304
  pid:
    outer:
      kx: 5.8289592998732696
      ky: 3.4880675966741372
      kth: 4.889727269579249
    kp: 38.912390049138146
    ki: 63.45595183484574
    kd: 0.19693082411927423
    derivative_tau: 0.03146435935098888
  lsm:
    outer:
      kx: 1.9439222170409751
      ky: 5.076521553172684
      kth: 8.320387762245781
    gamma: 5.791509682215905
    switching_scale:
    - 0.6115006917905961
    - 0.7429299007265094
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  lsm-bl:
    outer:
      kx: 4.716862926736129
      ky: 2.959063148352502
      kth: 7.273672194242569
    gamma: 7.838205788231113
    boundary_layer: 0.1065940533730581
    switching_scale:
    - 0.6601138133857888
    - 0.6085571063095097
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  ntsm:
    outer:
      kx: 0.5827953556025182
      ky: 5.648134188960605
      kth: 7.152158250770206
    gamma: 2.9480895257456097
    ratio: 1.6480837704643343
    switching_scale:
    - 0.6323703954773437
    - 0.9944699235663523
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
  ntsm-bl:
    outer:
      kx: 1.5907595713363298
      ky: 14.594776203332554
      kth: 10.822268430413454
    gamma: 2.4073115775023526
    ratio: 1.4285185153602027
    boundary_layer: 0.10442270277939897
    switching_scale:
    - 2.5046800171547705
    - 3.9573313867727946
    switching_cap:
    - 0.5084049402572659
    - 2.3142158735490606
