# command_latency_ticks out of range (errors_file)
name: bad-latency
seed: 1
duration_s: 10
agents: [{id: 1, pose: [0, 0, 0, 0, 0, 0]}]
command_latency_ticks: 2
