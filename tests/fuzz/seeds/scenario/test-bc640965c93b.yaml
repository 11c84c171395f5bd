name: t
seed: [1, 2
duration_s: 10
