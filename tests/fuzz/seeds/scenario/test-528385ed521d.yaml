name: t
seed: abc
duration_s: 10
