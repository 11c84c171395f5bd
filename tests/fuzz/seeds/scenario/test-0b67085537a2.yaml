name: t
seed: 1
seed: 2
duration_s: 10
