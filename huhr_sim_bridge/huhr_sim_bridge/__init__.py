"""MuJoCo bridge node of HUHR: steps the MuJoCo model and exchanges hip efforts, thrusts and sensor data over ROS 2."""
