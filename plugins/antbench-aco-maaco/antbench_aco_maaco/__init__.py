"""MAACO as dvnam1605/MAACO-path-planing's MAACO.py runs it, as an antbench plugin."""

from antbench_aco_maaco.colony import MaacoColony, q0_schedule

__all__ = ["MaacoColony", "q0_schedule"]
