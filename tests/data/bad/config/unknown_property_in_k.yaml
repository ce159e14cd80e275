knowledge:
  k: {colour: 3}
