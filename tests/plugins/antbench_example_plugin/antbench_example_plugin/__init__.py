"""An example antbench plugin: a breadth-first grid planner registered as `example-bfs`."""

from antbench_example_plugin.bfs import BreadthFirst

__all__ = ["BreadthFirst"]
