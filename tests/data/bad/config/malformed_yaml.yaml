knowledge:
  k_default: 4
  k: {size: 3
