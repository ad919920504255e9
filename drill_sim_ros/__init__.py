"""drill_sim_ros: torsional stick-slip drill-string simulation for ROS 2 Jazzy."""

__version__ = "0.1.0"
