"""The classic MATLAB grid colony (xuedidi/path_planning, yiqun2.m) as an antbench plugin."""

from antbench_aco_matlab.colony import MatlabColony

__all__ = ["MatlabColony"]
