lifting:
  paper:
    overrides:
    - ga.p_crossover=0.5972810606053018
    - ga.p_hard=0.18392843104085144
    - ga.p_soft=0.8344609281970415
    - structure.alpha0=0.19337683064916125
    value: 0.9510777861372383
    default_value: 0.9106463632904838
    trials: 4
  lifetime_credit:
    overrides:
    - ga.credit_weight=0.5
    - ga.p_crossover=0.8
    - ga.p_hard=0.2
    - ga.p_soft=0.5
    - structure.alpha0=0.1
    value: 1.035410598666754
    default_value: 1.035410598666754
    trials: 4
  optimistic_credit:
    overrides:
    - ga.p_crossover=0.5287982903866879
    - ga.p_hard=0.13027645812777022
    - ga.p_soft=0.694497834601755
    - structure.alpha0=0.25281512747704493
    value: 0.9610385952640187
    default_value: 0.9019071809191406
    trials: 4
  prior:
    overrides:
    - ga.p_crossover=0.5068294289921418
    - ga.p_hard=0.1602649268116732
    - ga.p_soft=0.6827446027518571
    - structure.alpha0=0.24588573436817207
    - structure.prior_weight=0.7286926796326714
    value: 1.1016821900197973
    default_value: 1.0501533537766692
    trials: 4
  exact:
    overrides:
    - ga.p_crossover=0.8
    - ga.p_hard=0.2
    - ga.p_soft=0.5
    - structure.alpha0=0.1
    value: 0.9951941807429708
    default_value: 0.9951941807429708
    trials: 4
  prior_exact:
    overrides:
    - ga.p_crossover=0.554147250668151
    - ga.p_hard=0.06132469886021212
    - ga.p_soft=0.6358170423287512
    - structure.alpha0=0.045868249921191054
    - structure.prior_weight=1.238900599424884
    value: 1.1215175148933865
    default_value: 1.0837140209539575
    trials: 4
  prior_exact_credit:
    overrides:
    - ga.credit_weight=0.6846826308657744
    - ga.p_crossover=0.8726472527265032
    - ga.p_hard=0.3243574445916553
    - ga.p_soft=0.4771349114951565
    - structure.alpha0=0.039307592099608143
    - structure.prior_weight=1.9391605179759657
    value: 1.1186269183383004
    default_value: 1.078635786765893
    trials: 4
  evolve_fixed:
    overrides:
    - ga.p_crossover=0.8
    - ga.p_hard=0.2
    - ga.p_soft=0.5
    value: 1.1137004972504256
    default_value: 1.1137004972504256
    trials: 4
  evolve_fixed_credit:
    overrides:
    - ga.credit_weight=0.19663344004258787
    - ga.p_crossover=0.6717648052078019
    - ga.p_hard=0.36622268749903425
    - ga.p_soft=0.4765285504166915
    value: 1.1116306227502564
    default_value: 1.1033691628780067
    trials: 4
  evolve_fixed_optimistic:
    overrides:
    - ga.p_crossover=0.5796133982038429
    - ga.p_hard=0.15341782638073181
    - ga.p_soft=0.1920237033659894
    value: 1.094376023307252
    default_value: 1.0752976049948864
    trials: 4
  hand_learn:
    overrides:
    - structure.alpha0=0.04628822211224428
    - structure.candidates=19
    value: 0.8489599949988663
    default_value: 0.834127519566415
    trials: 4
  hand_learn_prior:
    overrides:
    - structure.alpha0=0.24868255833196087
    - structure.prior_weight=1.37817229667295
    value: 1.1266379723059592
    default_value: 1.1255288849353604
    trials: 4
  hand_learn_exact:
    overrides:
    - structure.alpha0=0.050392154508974635
    value: 0.9980406883142043
    default_value: 0.9565271950887121
    trials: 4
navigation:
  paper:
    overrides:
    - ga.p_crossover=0.9063978210171213
    - ga.p_hard=0.2596414648419011
    - ga.p_soft=0.7615058795035133
    - structure.alpha0=0.05053579652661899
    value: 0.7305302469135802
    default_value: 0.7080129629629629
    trials: 4
  lifetime_credit:
    overrides:
    - ga.credit_weight=0.2290366569691728
    - ga.p_crossover=0.5540936576502089
    - ga.p_hard=0.2705687503448125
    - ga.p_soft=0.59617213660274
    - structure.alpha0=0.08305982962367005
    value: 0.7064385802469136
    default_value: 0.39310185185185187
    trials: 4
  optimistic_credit:
    overrides:
    - ga.p_crossover=0.5491631894512101
    - ga.p_hard=0.36024161396650495
    - ga.p_soft=0.8706930974834254
    - structure.alpha0=0.05282271512963762
    value: 0.7274456790123454
    default_value: 0.7143348765432099
    trials: 4
  prior:
    overrides:
    - ga.p_crossover=0.8
    - ga.p_hard=0.2
    - ga.p_soft=0.5
    - structure.alpha0=0.1
    - structure.prior_weight=1.0
    value: 0.9039293209876543
    default_value: 0.9039293209876543
    trials: 4
  exact:
    overrides:
    - ga.p_crossover=0.7388186140737785
    - ga.p_hard=0.1432088896178646
    - ga.p_soft=0.296680214654242
    - structure.alpha0=0.08072265884492927
    value: 0.8961422839506171
    default_value: 0.882391049382716
    trials: 4
  prior_exact:
    overrides:
    - ga.p_crossover=0.9571535951212495
    - ga.p_hard=0.12578410510112265
    - ga.p_soft=0.6859363416460585
    - structure.alpha0=0.23055403410614295
    - structure.prior_weight=1.2953145932630377
    value: 0.9092867283950617
    default_value: 0.9029311728395061
    trials: 4
  prior_exact_credit:
    overrides:
    - ga.credit_weight=0.4946142811524268
    - ga.p_crossover=0.6665502796799496
    - ga.p_hard=0.2169673380271986
    - ga.p_soft=0.8235766107305912
    - structure.alpha0=0.05459102251401931
    - structure.prior_weight=1.9404260001028701
    value: 0.6068783950617284
    default_value: 0.5448462962962962
    trials: 4
  evolve_fixed:
    overrides:
    - ga.p_crossover=0.8
    - ga.p_hard=0.2
    - ga.p_soft=0.5
    value: 0.9001540123456789
    default_value: 0.9001540123456789
    trials: 4
  evolve_fixed_credit:
    overrides:
    - ga.credit_weight=0.2654896581213951
    - ga.p_crossover=0.9085969792318094
    - ga.p_hard=0.13092067086366566
    - ga.p_soft=0.7416948104528364
    value: 0.9003101851851851
    default_value: 0.5448734567901234
    trials: 4
  evolve_fixed_optimistic:
    overrides:
    - ga.p_crossover=0.6427052633177237
    - ga.p_hard=0.11848678358059385
    - ga.p_soft=0.8334601263413437
    value: 0.8997058641975308
    default_value: 0.8939469135802468
    trials: 4
  hand_learn:
    overrides:
    - structure.alpha0=0.052948091613525664
    - structure.candidates=53
    value: 0.8698617283950618
    default_value: 0.7018407407407407
    trials: 4
  hand_learn_prior:
    overrides:
    - structure.alpha0=0.1
    - structure.prior_weight=1.0
    value: 0.9056743827160494
    default_value: 0.9056743827160494
    trials: 4
  hand_learn_exact:
    overrides:
    - structure.alpha0=0.25681747104430114
    value: 0.8883123456790122
    default_value: 0.8880901234567901
    trials: 4
