name: t
seed: 18446744073709551616
duration_s: 10
