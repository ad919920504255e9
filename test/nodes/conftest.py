"""Node tests: skipped as a whole where rclpy is not installed; one factory for graphs.

``node_factory(cls, *args, **kwargs)`` builds a test graph or process (a ``RosGraph``
subclass, or anything with ``close()``), and closes every one it built at teardown, so a
failing test never leaves nodes, executors or processes behind.
"""

import pytest

pytest.importorskip("rclpy")


@pytest.fixture
def node_factory():
    made = []

    def make(cls, *args, **kwargs):
        made.append(cls(*args, **kwargs))
        return made[-1]

    yield make
    for item in reversed(made):
        item.close()
