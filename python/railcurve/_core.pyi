"""Type stubs of the extension module `railcurve._core` (JSON in, JSON out; see lib.rs)."""

from typing import List, Optional

__version__: str
STANDARD_RAIL_SPACING_M: float

class InputError(ValueError):
    """Bad input: the message names the field and the fix."""

class InternalError(RuntimeError):
    """A bug in railcurve (a Rust panic caught at the boundary)."""

def models() -> str: ...
def configure(setup_json: str) -> str: ...
def steady(setup_json: str, case_json: str) -> str: ...
def timed_steady(setup_json: str, case_json: str) -> str: ...
def critical_speed(setup_json: str, v_min: float, v_max: float, curve_json: Optional[str] = None) -> str: ...
def eigen(setup_json: str, speed_mps: float, curve_json: Optional[str] = None) -> str: ...
def simulate(setup_json: str, entry_json: str, fra_class: Optional[int] = None, irregularity_seed: int = 1) -> str: ...
def resolve_entry(entry_json: str) -> str: ...
def geometry(
    wheel: str,
    rail: str,
    gauge_mm: Optional[float] = None,
    flange_back_mm: Optional[float] = None,
    r0_mm: Optional[float] = None,
    rail_rotation_rad: Optional[float] = None,
    roll_kinematics: str = "auto",
    y_max_mm: Optional[float] = None,
    step_mm: Optional[float] = None,
) -> str: ...
def creep(
    a_mm: float,
    b_mm: float,
    normal_n: float,
    xi: float,
    eta: float,
    spin_per_m: float,
    mu: float,
    law: str = "she",
    poisson: float = 0.28,
    shear_modulus_pa: float = 8.2e10,
) -> str: ...
def sweep_plan(
    setup_json: str,
    vary: str,
    log: bool,
    curve_deg: List[float],
    superelevation_in: float,
    rail_spacing_m: float,
    cant_deficiency_in: float,
    speed_mps: Optional[float] = None,
) -> str: ...
def sweep_run(setup_json: str, vary_json: str, curves_json: str, tasks_json: Optional[str] = None) -> str: ...
def roughness_plan(setup_json: str, study_json: str) -> str: ...
def roughness_run(setup_json: str, study_json: str, indices: Optional[List[int]] = None) -> str: ...
def roughness_summary(study_json: str, realisations_json: str) -> str: ...
def shard_tasks(index: int, count: int, n_tasks: int) -> List[int]: ...
def _panic_for_tests() -> str: ...
