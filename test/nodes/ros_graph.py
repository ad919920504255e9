"""A fresh rclpy context with one executor, the pattern rclpy's own tests use.

Every in-process node test builds its graph on ``RosGraph`` so that tests never share a
context; conditions are polled (``spin_until``), never timed. ``RosGraph.executor_kind``
chooses the executor (``events`` or ``single_threaded``, as the nodes' ``executor``
parameter does); the ``node_factory`` fixture runs every test on both.
"""

import time

import rclpy
from rclpy.context import Context
from rclpy.node import Node

from drill_sim_ros.nodes.main import make_executor

TIMEOUT = 30.0


class RosGraph:
    """Owns a Context, an executor and the nodes added to it; ``close()`` tears all down."""

    executor_kind = "single_threaded"

    def __init__(self, probe_name: str | None = None, timeout: float = TIMEOUT) -> None:
        self.timeout = timeout
        self.context = Context()
        rclpy.init(context=self.context)
        self.executor = make_executor(self.executor_kind, self.context)
        self._nodes: list[Node] = []
        self.node = self.create_node(probe_name) if probe_name else None

    def create_node(self, name: str) -> Node:
        """A plain node in this context, spun by this graph's executor."""
        return self.add(rclpy.create_node(name, context=self.context))

    def add(self, node: Node) -> Node:
        """Spin ``node`` here and destroy it on ``close()``."""
        self.executor.add_node(node)
        self._nodes.append(node)
        return node

    def spin_until(self, condition, timeout: float | None = None) -> bool:
        """Spin until ``condition()`` holds; False after ``timeout`` (default: the graph's)."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
            if condition():
                return True
        return False

    def spin_for(self, seconds: float) -> None:
        """Spin for a while (to let messages in flight arrive)."""
        self.spin_until(lambda: False, timeout=seconds)

    def call(self, client, request):
        """Call a service and return its response (asserts that it answers)."""
        assert self.spin_until(client.service_is_ready)
        future = client.call_async(request)
        assert self.spin_until(future.done)
        return future.result()

    def close(self) -> None:
        """Shut the executor down, destroy the nodes, shut the context down."""
        self.executor.shutdown()
        for node in reversed(self._nodes):
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)
