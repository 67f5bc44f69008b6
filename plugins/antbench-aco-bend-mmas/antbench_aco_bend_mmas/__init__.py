"""The improved grid colony of Winsleo/ant_colony_plan (improved_ant.m) as an antbench plugin."""

from antbench_aco_bend_mmas.colony import BendMaxMinColony, bend_table

__all__ = ["BendMaxMinColony", "bend_table"]
