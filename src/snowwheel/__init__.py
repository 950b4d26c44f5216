"""snowwheel: a towed pneumatic wheel in snow (Ala-Ilomaki 2000), solved pass after pass."""
from .errors import EquilibriumError, InputError, SnowwheelError, UnknownNameError
from .materials import SnowType, resolve_snow, snow_types
from .passes import ContactProfile, PassesResult, contact_profile, PassResult, SnowState, SolverOptions, solve_pass, solve_passes
from .tyre import Tyre, resolve_tyre, tyre_from_size, tyres
from .snowpack import Snowpack, estimate_snow, make_snowpack, read_pit
from .measurements.rig import RigReduction, reduce_rig_run
from .measurements.grains import GrainMeasurement, measure_grains

__version__ = "0.1.0"

__all__ = ["SnowType", "snow_types", "resolve_snow", "Tyre", "tyres", "resolve_tyre", "tyre_from_size", "InputError",
           "EquilibriumError", "SnowwheelError", "UnknownNameError", "SnowState", "SolverOptions",
           "PassResult", "PassesResult", "solve_pass", "solve_passes", "contact_profile", "ContactProfile",
           "estimate_snow", "make_snowpack", "Snowpack", "read_pit", "reduce_rig_run", "RigReduction",
           "measure_grains", "GrainMeasurement", "__version__"]
