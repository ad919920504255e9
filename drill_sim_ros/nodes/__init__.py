"""The ROS 2 nodes: thin glue (parameters, timers, publishers) around the pure core.

The seven nodes, each with its executable (``ros2 run drill_sim_ros NAME`` on the ament
route, ``drill-sim-NAME`` after ``pip install``; :mod:`.start`):

- :mod:`.rig` the simulated rig (``rig``)
- :mod:`.controller` the top-drive stick-slip controller and auto-driller (``controller``)
- :mod:`.recorder` record topics into a rosbag2 MCAP bag (``recorder``)
- :mod:`.replay` play a bag back (``replay``)
- :mod:`.foxglove` a Foxglove WebSocket bridge (``foxglove``)
- :mod:`.wits` the rig's data as a WITS level 0 feed over TCP (``wits``)
- :mod:`.policy` a learnt or hand-written policy driving the rig (``policy``)

Their shared parts:

- :mod:`.start` the console entry points (signals taken before anything is imported)
- :mod:`.main` how every executable starts, spins and stops
- :mod:`.watchdog` a node told to stop exits within a grace time, hung or not
- :mod:`.simulation_services` ROS 2's standard simulator services on the rig node
- :mod:`.params` ParameterDescriptors built from the parameter tables
- :mod:`.qos` QoS conversions and message-type lookup shared by recorder and replay
- :mod:`.hosts` host names of the servers the nodes run

The rig's parameter table, which ``drill-sim`` and the sweeps read too, is
:mod:`drill_sim_ros.rig_parameters`, outside this package so that the offline tools do not
depend on the node layer. Only this package and the demo import rclpy (this ``__init__``
does not), and no node imports another.
"""
