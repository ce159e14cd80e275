# The household catalog of db9f60a (rocs.calibrate from the real medians), frozen for the twin reference test: tests/acquisition/twin_reference.py.
description: Twin of the 110 RoCS objects, identified from data/rocs-dataset by rocs/calibrate.py (pad stiffness 1000000.0
  N/m, effort limit 8.0 N m).
classes:
  ball:
    shape: ball
    color: [0.85, 0.25, 0.2]
    instances:
    - name: ball_1
      size: [0.22, 0.22, 0.22]
      mass: 0.096
      friction: 0.9
      rolling_friction: 0.01549
      stiffness: 670.7
    - name: ball_2
      size: [0.1511, 0.1511, 0.1511]
      mass: 0.058
      friction: 0.9
      rolling_friction: 0.00903
      stiffness: 670.8
    - name: ball_3
      size: [0.1167, 0.1167, 0.1167]
      mass: 0.05
      friction: 0.9
      rolling_friction: 0.0126
      stiffness: 587.8
    - name: ball_4
      size: [0.0822, 0.0822, 0.0822]
      mass: 0.014
      friction: 0.9
      rolling_friction: 0.00452
      stiffness: 718.1
    - name: ball_5
      size: [0.1856, 0.1856, 0.1856]
      mass: 0.059
      friction: 0.9
      rolling_friction: 0.01012
      stiffness: 445.9
    - name: ball_6
      size: [0.1683, 0.1683, 0.1683]
      mass: 0.058
      friction: 0.9
      rolling_friction: 0.01063
      stiffness: 642.9
    - name: ball_7
      size: [0.2028, 0.2028, 0.2028]
      mass: 0.069
      friction: 0.9
      rolling_friction: 0.01121
      stiffness: 1402.3
    - name: ball_8
      size: [0.1339, 0.1339, 0.1339]
      mass: 0.057
      friction: 0.9
      rolling_friction: 0.00921
      stiffness: 623.9
    - name: ball_9
      size: [0.065, 0.065, 0.065]
      mass: 0.012
      friction: 0.9
      rolling_friction: 0.0033
      stiffness: 1693.4
    - name: ball_10
      size: [0.0994, 0.0994, 0.0994]
      mass: 0.033
      friction: 0.9
      rolling_friction: 0.00475
      stiffness: 468.7
  book:
    shape: box
    color: [0.2, 0.35, 0.7]
    instances:
    - name: book_1
      size: [0.2333, 0.1599, 0.0528]
      mass: 0.589
      friction: 0.4084
      stiffness: 2201.1
    - name: book_2
      size: [0.26, 0.1807, 0.0513]
      mass: 0.617
      friction: 0.3509
      stiffness: 1513.6
    - name: book_3
      size: [0.2077, 0.3, 0.0482]
      mass: 1.043
      friction: 0.4312
      stiffness: 2384.0
    - name: book_4
      size: [0.1863, 0.2467, 0.0244]
      mass: 0.612
      friction: 0.4119
      stiffness: 2578.5
    - name: book_5
      size: [0.18, 0.1279, 0.0111]
      mass: 0.265
      friction: 0.3305
      stiffness: 2775.1
    - name: book_6
      size: [0.2047, 0.2867, 0.0365]
      mass: 0.896
      friction: 0.3461
      stiffness: 1652.7
    - name: book_7
      size: [0.1397, 0.2067, 0.0145]
      mass: 0.465
      friction: 0.3632
      stiffness: 3961.3
    - name: book_8
      size: [0.1454, 0.1933, 0.0209]
      mass: 0.317
      friction: 0.4251
      stiffness: 2126.9
    - name: book_9
      size: [0.1935, 0.2733, 0.0264]
      mass: 0.686
      friction: 0.4283
      stiffness: 2786.1
    - name: book_10
      size: [0.1616, 0.22, 0.0557]
      mass: 0.501
      friction: 0.4391
      stiffness: 1504.7
  bowl:
    shape: round_vessel
    color: [0.95, 0.95, 0.9]
    instances:
    - name: bowl_1
      size: [0.1756, 0.1756, 0.0786]
      mass: 0.264
      friction: 0.3259
      stiffness: 1526.0
      wall: 0.004
      floor: 0.0089
      bottom_ratio: 0.55
      handle: false
    - name: bowl_2
      size: [0.1978, 0.1978, 0.0922]
      mass: 0.343
      friction: 0.3449
      stiffness: 1790.7
      wall: 0.004
      floor: 0.0039
      bottom_ratio: 0.55
      handle: false
    - name: bowl_3
      size: [0.1533, 0.1533, 0.0804]
      mass: 0.222
      friction: 0.3448
      stiffness: 1630.9
      wall: 0.004
      floor: 0.0161
      bottom_ratio: 0.55
      handle: false
    - name: bowl_4
      size: [0.1867, 0.1867, 0.1061]
      mass: 0.282
      friction: 0.3069
      stiffness: 1839.8
      wall: 0.004
      floor: 0.0075
      bottom_ratio: 0.55
      handle: false
    - name: bowl_5
      size: [0.1311, 0.1311, 0.0562]
      mass: 0.035
      friction: 0.4607
      stiffness: 2135.0
      wall: 0.004
      floor: 0.0129
      bottom_ratio: 0.55
      handle: false
    - name: bowl_6
      size: [0.1422, 0.1422, 0.0724]
      mass: 0.05
      friction: 0.4107
      stiffness: 1779.9
      wall: 0.004
      floor: 0.0105
      bottom_ratio: 0.55
      handle: false
    - name: bowl_7
      size: [0.12, 0.12, 0.0877]
      mass: 0.028
      friction: 0.4405
      stiffness: 1774.1
      wall: 0.004
      floor: 0.0056
      bottom_ratio: 0.55
      handle: false
    - name: bowl_8
      size: [0.1644, 0.1644, 0.0715]
      mass: 0.244
      friction: 0.2872
      stiffness: 1333.9
      wall: 0.004
      floor: 0.0056
      bottom_ratio: 0.55
      handle: false
    - name: bowl_9
      size: [0.22, 0.22, 0.1303]
      mass: 0.548
      friction: 0.3347
      stiffness: 2046.5
      wall: 0.004
      floor: 0.009
      bottom_ratio: 0.55
      handle: false
    - name: bowl_10
      size: [0.2089, 0.2089, 0.1065]
      mass: 0.505
      friction: 0.3854
      stiffness: 1938.6
      wall: 0.004
      floor: 0.0319
      bottom_ratio: 0.55
      handle: false
  cup:
    shape: round_vessel
    color: [0.9, 0.85, 0.3]
    instances:
    - name: cup_1
      size: [0.075, 0.103, 0.1167]
      mass: 0.218
      friction: 0.4408
      stiffness: 2552.7
      wall: 0.005
      floor: 0.012
      bottom_ratio: 0.9
      handle: true
    - name: cup_2
      size: [0.0853, 0.1133, 0.0759]
      mass: 0.201
      friction: 0.4053
      stiffness: 2369.9
      wall: 0.005
      floor: 0.003
      bottom_ratio: 0.9
      handle: true
    - name: cup_3
      size: [0.075, 0.103, 0.1033]
      mass: 0.099
      friction: 0.3936
      stiffness: 3340.4
      wall: 0.005
      floor: 0.008
      bottom_ratio: 0.9
      handle: true
    - name: cup_4
      size: [0.075, 0.103, 0.1067]
      mass: 0.13
      friction: 0.3307
      stiffness: 2500.4
      wall: 0.005
      floor: 0.1027
      bottom_ratio: 0.9
      handle: true
    - name: cup_5
      size: [0.0987, 0.1267, 0.1066]
      mass: 0.318
      friction: 0.382
      stiffness: 1506.1
      wall: 0.005
      floor: 0.003
      bottom_ratio: 0.9
      handle: true
    - name: cup_6
      size: [0.0787, 0.1067, 0.1233]
      mass: 0.302
      friction: 0.3245
      stiffness: 2017.8
      wall: 0.005
      floor: 0.0126
      bottom_ratio: 0.9
      handle: true
    - name: cup_7
      size: [0.075, 0.103, 0.12]
      mass: 0.239
      friction: 0.2876
      stiffness: 2739.3
      wall: 0.005
      floor: 0.003
      bottom_ratio: 0.9
      handle: true
    - name: cup_8
      size: [0.075, 0.103, 0.11]
      mass: 0.166
      friction: 0.3614
      stiffness: 3494.5
      wall: 0.005
      floor: 0.0041
      bottom_ratio: 0.9
      handle: true
    - name: cup_9
      size: [0.102, 0.13, 0.1005]
      mass: 0.324
      friction: 0.4212
      stiffness: 2341.9
      wall: 0.005
      floor: 0.011
      bottom_ratio: 0.9
      handle: true
    - name: cup_10
      size: [0.075, 0.103, 0.0742]
      mass: 0.058
      friction: 0.4442
      stiffness: 2696.0
      wall: 0.005
      floor: 0.0085
      bottom_ratio: 0.9
      handle: true
  metal_box:
    shape: box
    color: [0.7, 0.72, 0.75]
    instances:
    - name: metal_box_1
      size: [0.0936, 0.1, 0.0787]
      mass: 0.041
      friction: 0.3202
      stiffness: 1661.7
    - name: metal_box_2
      size: [0.1562, 0.1667, 0.1174]
      mass: 0.098
      friction: 0.4164
      stiffness: 939.4
    - name: metal_box_3
      size: [0.1914, 0.2, 0.0668]
      mass: 0.146
      friction: 0.3828
      stiffness: 1967.6
    - name: metal_box_4
      size: [0.1441, 0.15, 0.0588]
      mass: 0.085
      friction: 0.3228
      stiffness: 2325.8
    - name: metal_box_5
      size: [0.25, 0.1895, 0.0959]
      mass: 0.232
      friction: 0.3513
      stiffness: 1259.0
    - name: metal_box_6
      size: [0.2088, 0.2167, 0.0488]
      mass: 0.152
      friction: 0.4488
      stiffness: 1291.2
    - name: metal_box_7
      size: [0.1048, 0.0915, 0.1333]
      mass: 0.076
      friction: 0.3757
      stiffness: 2486.2
    - name: metal_box_8
      size: [0.1684, 0.1833, 0.0827]
      mass: 0.101
      friction: 0.3427
      stiffness: 1286.8
    - name: metal_box_9
      size: [0.1471, 0.2333, 0.0735]
      mass: 0.167
      friction: 0.3654
      stiffness: 2215.4
    - name: metal_box_10
      size: [0.1094, 0.1167, 0.0351]
      mass: 0.058
      friction: 0.4528
      stiffness: 2519.3
  paper_box:
    shape: box
    color: [0.75, 0.6, 0.4]
    instances:
    - name: paper_box_1
      size: [0.1, 0.0772, 0.0261]
      mass: 0.011
      friction: 0.419
      stiffness: 1562.9
    - name: paper_box_2
      size: [0.0719, 0.1878, 0.2778]
      mass: 0.054
      friction: 0.3709
      stiffness: 3850.1
    - name: paper_box_3
      size: [0.0799, 0.1222, 0.0347]
      mass: 0.015
      friction: 0.4991
      stiffness: 2458.7
    - name: paper_box_4
      size: [0.1838, 0.2333, 0.0427]
      mass: 0.044
      friction: 0.4327
      stiffness: 2667.0
    - name: paper_box_5
      size: [0.0861, 0.1667, 0.0969]
      mass: 0.017
      friction: 0.3586
      stiffness: 1059.8
    - name: paper_box_6
      size: [0.0785, 0.1444, 0.0376]
      mass: 0.015
      friction: 0.3659
      stiffness: 1893.3
    - name: paper_box_7
      size: [0.1393, 0.2556, 0.031]
      mass: 0.044
      friction: 0.4355
      stiffness: 1809.7
    - name: paper_box_8
      size: [0.0731, 0.2111, 0.0511]
      mass: 0.02
      friction: 0.2184
      stiffness: 1448.9
    - name: paper_box_9
      size: [0.1026, 0.2041, 0.3]
      mass: 0.674
      friction: 0.3218
      stiffness: 3486.8
    - name: paper_box_10
      size: [0.1712, 0.1889, 0.0953]
      mass: 0.02
      friction: 0.3666
      stiffness: 1000.5
  plastic_box:
    shape: box
    color: [0.3, 0.7, 0.4]
    instances:
    - name: plastic_box_1
      size: [0.1667, 0.1664, 0.1018]
      mass: 0.048
      friction: 0.4537
      stiffness: 2045.4
    - name: plastic_box_2
      size: [0.0789, 0.1, 0.0487]
      mass: 0.012
      friction: 0.4214
      stiffness: 1950.3
    - name: plastic_box_3
      size: [0.0935, 0.1647, 0.2333]
      mass: 0.101
      friction: 0.3286
      stiffness: 2570.8
    - name: plastic_box_4
      size: [0.1346, 0.1387, 0.15]
      mass: 0.026
      friction: 0.3367
      stiffness: 849.3
    - name: plastic_box_5
      size: [0.1167, 0.1017, 0.0403]
      mass: 0.022
      friction: 0.4068
      stiffness: 2879.4
    - name: plastic_box_6
      size: [0.1833, 0.1747, 0.0739]
      mass: 0.055
      friction: 0.4566
      stiffness: 1609.8
    - name: plastic_box_7
      size: [0.2041, 0.2154, 0.25]
      mass: 0.109
      friction: 0.3643
      stiffness: 1008.9
    - name: plastic_box_8
      size: [0.1517, 0.2167, 0.0815]
      mass: 0.092
      friction: 0.4399
      stiffness: 1274.9
    - name: plastic_box_9
      size: [0.1776, 0.2, 0.1115]
      mass: 0.072
      friction: 0.4335
      stiffness: 1039.1
    - name: plastic_box_10
      size: [0.1038, 0.1333, 0.0527]
      mass: 0.026
      friction: 0.4213
      stiffness: 837.1
  plate:
    shape: round_vessel
    color: [0.96, 0.96, 0.96]
    instances:
    - name: plate_1
      size: [0.1911, 0.1911, 0.0233]
      mass: 0.17
      friction: 0.324
      stiffness: 1617.4
      wall: 0.004
      floor: 0.0037
      bottom_ratio: 0.6
      handle: false
    - name: plate_2
      size: [0.2133, 0.2133, 0.0272]
      mass: 0.331
      friction: 0.343
      stiffness: 2316.7
      wall: 0.004
      floor: 0.007
      bottom_ratio: 0.6
      handle: false
    - name: plate_3
      size: [0.28, 0.28, 0.0287]
      mass: 0.656
      friction: 0.3139
      stiffness: 1793.2
      wall: 0.004
      floor: 0.0072
      bottom_ratio: 0.6
      handle: false
    - name: plate_4
      size: [0.2244, 0.2244, 0.0331]
      mass: 0.343
      friction: 0.3313
      stiffness: 1960.8
      wall: 0.004
      floor: 0.0066
      bottom_ratio: 0.6
      handle: false
    - name: plate_5
      size: [0.2467, 0.2467, 0.0247]
      mass: 0.436
      friction: 0.3059
      stiffness: 1901.5
      wall: 0.004
      floor: 0.0048
      bottom_ratio: 0.6
      handle: false
    - name: plate_6
      size: [0.2689, 0.2689, 0.0289]
      mass: 0.61
      friction: 0.403
      stiffness: 2358.3
      wall: 0.004
      floor: 0.0123
      bottom_ratio: 0.6
      handle: false
    - name: plate_7
      size: [0.18, 0.18, 0.0182]
      mass: 0.019
      friction: 0.569
      stiffness: 1809.4
      wall: 0.004
      floor: 0.0065
      bottom_ratio: 0.6
      handle: false
    - name: plate_8
      size: [0.2578, 0.2578, 0.053]
      mass: 0.543
      friction: 0.3975
      stiffness: 1661.8
      wall: 0.004
      floor: 0.0065
      bottom_ratio: 0.6
      handle: false
    - name: plate_9
      size: [0.2022, 0.2022, 0.0367]
      mass: 0.177
      friction: 0.4035
      stiffness: 2544.0
      wall: 0.004
      floor: 0.003
      bottom_ratio: 0.6
      handle: false
    - name: plate_10
      size: [0.2356, 0.2356, 0.0265]
      mass: 0.389
      friction: 0.3229
      stiffness: 2531.0
      wall: 0.004
      floor: 0.0034
      bottom_ratio: 0.6
      handle: false
  sponge:
    shape: box
    color: [0.95, 0.8, 0.1]
    instances:
    - name: sponge_1
      size: [0.0584, 0.0867, 0.0214]
      mass: 0.005
      friction: 0.5726
      stiffness: 1190.6
    - name: sponge_2
      size: [0.0751, 0.1333, 0.0277]
      mass: 0.012
      friction: 0.7782
      stiffness: 1739.4
    - name: sponge_3
      size: [0.1, 0.0852, 0.0292]
      mass: 0.007
      friction: 1.1147
      stiffness: 1295.6
    - name: sponge_4
      size: [0.0667, 0.08, 0.0255]
      mass: 0.003
      friction: 1.0733
      stiffness: 1473.4
    - name: sponge_5
      size: [0.0854, 0.0933, 0.0332]
      mass: 0.005
      friction: 0.6174
      stiffness: 984.7
    - name: sponge_6
      size: [0.0745, 0.1067, 0.0458]
      mass: 0.008
      friction: 0.5989
      stiffness: 538.3
    - name: sponge_7
      size: [0.0905, 0.12, 0.0489]
      mass: 0.011
      friction: 0.4271
      stiffness: 565.5
    - name: sponge_8
      size: [0.0403, 0.1133, 0.0203]
      mass: 0.008
      friction: 0.6178
      stiffness: 2805.7
    - name: sponge_9
      size: [0.0842, 0.14, 0.0427]
      mass: 0.013
      friction: 0.6846
      stiffness: 1459.6
    - name: sponge_10
      size: [0.114, 0.1267, 0.0181]
      mass: 0.012
      friction: 0.5492
      stiffness: 1354.5
  to_go_cup:
    shape: round_vessel
    color: [0.9, 0.9, 0.85]
    instances:
    - name: to_go_cup_1
      size: [0.075, 0.075, 0.1056]
      mass: 0.013
      friction: 0.4408
      stiffness: 3737.5
      wall: 0.002
      floor: 0.0109
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_2
      size: [0.0934, 0.0934, 0.1133]
      mass: 0.014
      friction: 0.4617
      stiffness: 2792.0
      wall: 0.002
      floor: 0.0134
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_3
      size: [0.1313, 0.1313, 0.1522]
      mass: 0.046
      friction: 0.3936
      stiffness: 2311.0
      wall: 0.002
      floor: 0.0118
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_4
      size: [0.075, 0.075, 0.0978]
      mass: 0.01
      friction: 0.3464
      stiffness: 2723.5
      wall: 0.002
      floor: 0.0938
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_5
      size: [0.09, 0.09, 0.0757]
      mass: 0.007
      friction: 0.5179
      stiffness: 2101.9
      wall: 0.002
      floor: 0.003
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_6
      size: [0.1048, 0.1048, 0.1211]
      mass: 0.019
      friction: 0.3245
      stiffness: 2056.2
      wall: 0.002
      floor: 0.0124
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_7
      size: [0.1051, 0.1051, 0.1367]
      mass: 0.032
      friction: 0.3706
      stiffness: 3055.9
      wall: 0.002
      floor: 0.003
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_8
      size: [0.0761, 0.0761, 0.1289]
      mass: 0.03
      friction: 0.4033
      stiffness: 3003.1
      wall: 0.002
      floor: 0.0047
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_9
      size: [0.0897, 0.0897, 0.1444]
      mass: 0.037
      friction: 0.4212
      stiffness: 2136.1
      wall: 0.002
      floor: 0.003
      bottom_ratio: 0.78
      handle: false
    - name: to_go_cup_10
      size: [0.1439, 0.1439, 0.16]
      mass: 0.059
      friction: 0.3655
      stiffness: 1200.0
      wall: 0.002
      floor: 0.033
      bottom_ratio: 0.78
      handle: false
  tray:
    shape: rect_vessel
    color: [0.35, 0.25, 0.2]
    instances:
    - name: tray_1
      size: [0.4167, 0.4156, 0.043]
      mass: 0.446
      friction: 0.4403
      stiffness: 1224.9
      wall: 0.004
      floor: 0.037
    - name: tray_2
      size: [0.4411, 0.45, 0.044]
      mass: 0.554
      friction: 0.4025
      stiffness: 1156.3
      wall: 0.004
      floor: 0.038
    - name: tray_3
      size: [0.413, 0.4333, 0.0379]
      mass: 0.489
      friction: 0.4586
      stiffness: 1818.2
      wall: 0.004
      floor: 0.0319
    - name: tray_4
      size: [0.2353, 0.35, 0.0435]
      mass: 0.168
      friction: 0.3324
      stiffness: 1210.0
      wall: 0.004
      floor: 0.0375
    - name: tray_5
      size: [0.2359, 0.3333, 0.0383]
      mass: 0.167
      friction: 0.3497
      stiffness: 1443.1
      wall: 0.004
      floor: 0.0323
    - name: tray_6
      size: [0.3307, 0.4, 0.0338]
      mass: 0.312
      friction: 0.6146
      stiffness: 1369.7
      wall: 0.004
      floor: 0.0278
    - name: tray_7
      size: [0.171, 0.3, 0.0244]
      mass: 0.022
      friction: 0.3324
      stiffness: 2332.3
      wall: 0.004
      floor: 0.0184
    - name: tray_8
      size: [0.3115, 0.3167, 0.0381]
      mass: 0.072
      friction: 0.5918
      stiffness: 1137.8
      wall: 0.004
      floor: 0.0321
    - name: tray_9
      size: [0.2222, 0.3833, 0.0486]
      mass: 0.245
      friction: 0.3612
      stiffness: 1185.2
      wall: 0.004
      floor: 0.0426
    - name: tray_10
      size: [0.2283, 0.3667, 0.0349]
      mass: 0.187
      friction: 0.4014
      stiffness: 2507.5
      wall: 0.004
      floor: 0.0289
