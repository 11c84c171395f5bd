name: "my run"
seed: 1
duration_s: 10
