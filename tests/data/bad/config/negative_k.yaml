knowledge:
  k_default: -1
