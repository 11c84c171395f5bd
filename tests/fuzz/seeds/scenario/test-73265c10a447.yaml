name: t
seed: 1
  duration_s: 10
