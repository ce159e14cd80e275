acquisition:
  profiles: {odd: {classes: [unicorn], instances: 1, repetitions: 1}}
