# Multi-process tests: real world, agents and orchestrator processes on DDS.
# Each test gets its own DDS domain (and spawned runs their own discovery
# tag), so parallel ctest runs never see each other.
