lifting:
  paper:
    overrides:
    - ga.p_crossover=0.969707649578039
    - ga.p_hard=0.06653634917268353
    - ga.p_soft=0.7065541423116996
    - structure.alpha0=0.20269808542471265
    - structure.candidates=31
    value: 0.9577909145812907
    default_value: 0.9172658960581399
    trials: 6
  best_hybrid:
    overrides:
    - ga.p_crossover=0.554813522621817
    - ga.p_hard=0.05383600369854588
    - ga.p_soft=0.7958891946562281
    - structure.alpha0=0.25053379301689
    - structure.prior_weight=1.7853577686326938
    value: 1.1189033870800065
    default_value: 1.0867411057614498
    trials: 6
  evolve_fixed:
    overrides:
    - ga.p_crossover=0.730842830977656
    - ga.p_hard=0.0825508537218092
    - ga.p_soft=0.8808998948571105
    value: 1.1310291682018985
    default_value: 1.0932813593540955
    trials: 6
  evolve_evolve:
    overrides:
    - ga.p_crossover=0.601758341564677
    - ga.p_hard=0.05825363426140951
    - ga.p_soft=0.21818447042256822
    value: 1.1138304016207434
    default_value: 1.0137790048809412
    trials: 6
  joint_fixed:
    overrides:
    - ga.p_crossover=0.9834962494157284
    - ga.p_hard=0.3162775972796266
    - ga.p_soft=0.7464382362167402
    value: 1.134695812457468
    default_value: 1.1241007874102917
    trials: 6
  joint_learn:
    overrides:
    - ga.p_crossover=0.5020759831025348
    - ga.p_hard=0.3584992990297089
    - ga.p_soft=0.40257805827970716
    - structure.alpha0=0.04351976760472026
    - structure.candidates=32
    value: 1.0012249600340752
    default_value: 0.9267011352426808
    trials: 6
  joint_evolve:
    overrides:
    - ga.p_crossover=0.5076400404305073
    - ga.p_hard=0.30651408101843297
    - ga.p_soft=0.8907211516355933
    value: 1.0909784352836278
    default_value: 0.931837111355428
    trials: 6
  random_learn:
    overrides:
    - structure.alpha0=0.24924900093801697
    - structure.candidates=55
    value: -0.12379751698256278
    default_value: -0.19536338551518057
    trials: 6
  hand_learn:
    overrides:
    - structure.alpha0=0.0344737765373122
    - structure.candidates=58
    value: 0.9592678445981869
    default_value: 0.8028802867178039
    trials: 6
  hand_evolve:
    overrides:
    - ga.p_crossover=0.5445871770391705
    - ga.p_hard=0.13236126701211418
    value: 1.1240140744727962
    default_value: 1.0323946963630581
    trials: 6
  bandit_fixed:
    overrides:
    - behaviours.alpha=0.02629048375704362
    - behaviours.epsilon=0.016338590879586962
    - behaviours.epsilon_decay=0.8129852352553681
    value: 1.0291920250505158
    default_value: 0.12806645777392764
    trials: 6
  bandit_learn:
    overrides:
    - behaviours.alpha=0.020121246669444117
    - behaviours.epsilon=0.015529417456138657
    - behaviours.epsilon_decay=0.9079342176535383
    value: 0.856991966944606
    default_value: 0.033869549817423336
    trials: 6
  qlearn_fixed:
    overrides:
    - behaviours.alpha=0.05921430550190086
    - behaviours.discount=0.944261133337357
    - behaviours.epsilon=0.022137197371495578
    - behaviours.epsilon_decay=0.8061871628633436
    value: 1.1038342737060667
    default_value: 0.33385779826447853
    trials: 6
  team_bandit_fixed:
    overrides:
    - behaviours.alpha=0.02768356159125915
    - behaviours.epsilon=0.04217064156884387
    - behaviours.epsilon_decay=0.8508953957709989
    value: 1.0813122919972262
    default_value: 0.23638239144361725
    trials: 6
navigation:
  paper:
    overrides:
    - ga.p_crossover=0.7180527913381963
    - ga.p_hard=0.2950836825366258
    - ga.p_soft=0.26326840633966586
    - structure.alpha0=0.05110884645028563
    - structure.candidates=60
    value: 0.874255787037037
    default_value: 0.6665585648148148
    trials: 6
  best_hybrid:
    overrides:
    - ga.p_crossover=0.6083597619836812
    - ga.p_hard=0.16661607137243847
    - ga.p_soft=0.3534583816348942
    - structure.alpha0=0.22655387995880472
    - structure.prior_weight=1.4251347347955197
    value: 0.9027777777777778
    default_value: 0.8565863425925926
    trials: 6
  evolve_fixed:
    overrides:
    - ga.p_crossover=0.9648383192726544
    - ga.p_hard=0.21663478807985131
    - ga.p_soft=0.3446264488644964
    value: 0.8952557870370371
    default_value: 0.8584456018518518
    trials: 6
  evolve_evolve:
    overrides:
    - ga.p_crossover=0.8562437573640964
    - ga.p_hard=0.297767768379904
    - ga.p_soft=0.10605434497895257
    value: 0.8646868055555553
    default_value: 0.6358909722222221
    trials: 6
  joint_fixed:
    overrides:
    - ga.p_crossover=0.8430122321119748
    - ga.p_hard=0.23834963585482427
    - ga.p_soft=0.7145576586985495
    value: 0.9011888888888889
    default_value: 0.9010717592592592
    trials: 6
  joint_learn:
    overrides:
    - ga.p_crossover=0.534382555677047
    - ga.p_hard=0.37353014975198234
    - ga.p_soft=0.5557339508278448
    - structure.alpha0=0.045821316768188076
    - structure.candidates=58
    value: 0.8921548611111111
    default_value: 0.6771578703703703
    trials: 6
  joint_evolve:
    overrides:
    - ga.p_crossover=0.5028582294675557
    - ga.p_hard=0.15691164455167134
    - ga.p_soft=0.6210164847541291
    value: 0.8892416666666666
    default_value: 0.7889638888888888
    trials: 6
  random_learn:
    overrides:
    - structure.alpha0=0.052318925171568616
    - structure.candidates=58
    value: -0.1056981481481481
    default_value: -0.11144930555555552
    trials: 6
  hand_learn:
    overrides:
    - structure.alpha0=0.052948091613525664
    - structure.candidates=53
    value: 0.868430787037037
    default_value: 0.6792141203703702
    trials: 6
  hand_evolve:
    overrides:
    - ga.p_crossover=0.5023142991343112
    - ga.p_hard=0.1637286846794533
    value: 0.909311574074074
    default_value: 0.887041898148148
    trials: 6
  bandit_fixed:
    overrides:
    - behaviours.alpha=0.1
    - behaviours.epsilon=0.1
    - behaviours.epsilon_decay=1.0
    value: 0.11846898148148154
    default_value: 0.11846898148148154
    trials: 6
  bandit_learn:
    overrides:
    - behaviours.alpha=0.03762758595181258
    - behaviours.epsilon=0.27291962139936504
    - behaviours.epsilon_decay=0.9551955061924087
    value: 0.36504236111111116
    default_value: 0.09386944444444445
    trials: 6
  qlearn_fixed:
    overrides:
    - behaviours.alpha=0.1
    - behaviours.discount=0.9
    - behaviours.epsilon=0.1
    - behaviours.epsilon_decay=1.0
    value: 0.6282395833333332
    default_value: 0.6282395833333332
    trials: 6
  team_bandit_fixed:
    overrides:
    - behaviours.alpha=0.020454245262102287
    - behaviours.epsilon=0.015639887877550274
    - behaviours.epsilon_decay=0.8708859649913664
    value: 0.23563263888888886
    default_value: 0.16017291666666666
    trials: 6
