"""From raw snow measurements to a snow file: Snow Fork, plate-load, shear, friction and flow fits
(Ala-Ilomaki 2000, 3.3, 3.7, 4.1, 4.2; Eq. 30-37, 65-79);
the mobility rig's data reduction (3.4-3.7, ``rig``) and grains measured in photographs (3.3, 5.1, ``grains``). Plotting lives in ``plots``; nothing here prints."""
from ._fitting import FitError, FitResult, least_squares_fit
from .fit import LabFit, fit_folder
from .flow import FlowFit, fit_flow
from .friction import GeneralFrictionFit, fit_friction, fit_friction_general
from .plate import PlateFit, PressureSinkageFit, combine_plates, fit_plate, fit_wong
from .shear import ShearStrengthFit, fit_levels, fit_oida, fit_strength, oida_shear
from .snowfork import ForkReading, fork_reading, scale_density
from .rig import RigGeometry, RigReduction, reduce_rig_run, rig_geometry
from .grains import GrainMeasurement, measure_grains

__all__ = ["FitError", "FitResult", "least_squares_fit", "LabFit", "fit_folder", "FlowFit", "fit_flow",
           "GeneralFrictionFit", "fit_friction", "fit_friction_general", "PlateFit", "PressureSinkageFit",
           "combine_plates", "fit_plate", "fit_wong", "ShearStrengthFit", "fit_levels", "fit_oida", "fit_strength",
           "oida_shear", "ForkReading", "fork_reading", "scale_density", "RigGeometry", "RigReduction", "reduce_rig_run",
           "rig_geometry", "GrainMeasurement", "measure_grains"]
