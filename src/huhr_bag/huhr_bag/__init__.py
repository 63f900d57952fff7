"""huhr_bag: the recorder, the rosbag2 MCAP writer, the scanner (doctor, recover, info) and the run-bag reader."""
