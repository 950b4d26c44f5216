"""Whole machines in snow: machine files, axles in the rut, the longitudinal equilibrium, go or no-go
(docs/machines.md)."""
from .machine import Axle, Machine, builtin_names, parse_grade, resolve_machine
from .drive import drive, drive_passes
from .results import AxleResult, DriveResult
from .uncertainty import DriveUncertainty, drive_samples

__all__ = ["Axle", "Machine", "builtin_names", "parse_grade", "resolve_machine", "AxleResult", "DriveResult", "drive",
           "drive_passes", "DriveUncertainty", "drive_samples"]
