knowledge:
  n_init: lots
