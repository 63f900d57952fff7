"""huhr_bench: benchmarks of the node set, the replays and the simulator against the DDS and MuJoCo floors."""
