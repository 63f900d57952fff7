"""The URDF of HUHR, generated from the one parameter file (huhr_description.urdf), and the
kinematic description it is built from (huhr_description.model), free of ROS and MuJoCo."""
