"""Type stubs of the usbl extension module (python/src/*.cpp). Units are in the names."""

import os
from typing import Any, Literal, Optional, TypedDict, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]
FloatArray = npt.NDArray[np.float64]
StrArray = npt.NDArray[np.str_]
ConfigLike = Union["Config", dict[str, Any], PathLike]
NavigationLike = Union["NavigationDict", dict[str, npt.ArrayLike], PathLike]
FixesLike = Union["FixesDict", dict[str, npt.ArrayLike], PathLike]

class NavigationDict(TypedDict):
    """Navigation records: the navigation CSV's columns (docs/formats.md)."""

    time_s: FloatArray  # s on the recording clock
    east_m: FloatArray  # vessel (B origin) in the local frame G, m
    north_m: FloatArray
    up_m: FloatArray
    heading_deg: FloatArray  # attitude of the vessel, deg
    pitch_deg: FloatArray
    roll_deg: FloatArray

FixesDict = TypedDict(
    "FixesDict",
    {
        "ping": npt.NDArray[np.int64],
        "transponder": StrArray,
        "status": StrArray,  # ok, no_detection, low_snr, ambiguous, clipped, ...
        "t_tx_s": FloatArray,  # interrogation time, s
        "t_rx_s": FloatArray,  # reply arrival at the acoustic centre, s
        "snr_db": FloatArray,  # post-matched-filter SNR per element, dB
        "slant_range_m": FloatArray,
        "tdoa_13_s": FloatArray,  # t_1 - t_3, s
        "tdoa_24_s": FloatArray,
        "phase_13_rad": FloatArray,  # phi_1 - phi_3 unwrapped, rad
        "phase_24_rad": FloatArray,
        "cos_x": FloatArray,  # direction cosines in the array frame U
        "cos_y": FloatArray,
        "x_u_m": FloatArray,  # transponder in U, m
        "y_u_m": FloatArray,
        "z_u_m": FloatArray,
        "east_m": FloatArray,  # transponder in G (with navigation), m; NaN without
        "north_m": FloatArray,
        "up_m": FloatArray,
        "flags": StrArray,  # ';'-separated notes (dc_offset)
    },
)

class Config:
    """A checked system configuration (the YAML file of `usbl process`)."""

    @staticmethod
    def from_file(path: PathLike) -> Config:
        """Read a configuration file. Raises FileNotFoundError, or ValueError naming the line and key."""
    @staticmethod
    def from_yaml(text: str, name: str = "<yaml>", base_dir: PathLike = ".") -> Config:
        """Parse YAML text; `name` appears in messages, `base_dir` resolves relative paths."""
    @staticmethod
    def from_dict(config: dict[str, Any], name: str = "<dict>", base_dir: PathLike = ".") -> Config:
        """A configuration from a dict with the YAML file's keys (same parser, checks and messages)."""
    def to_yaml(self) -> str:
        """The configuration as YAML text."""
    @property
    def sound_speed_mps(self) -> float:
        """Sound speed used for ranges (m/s)."""
    @property
    def elements_array_m(self) -> FloatArray:
        """Element positions in U (m), shape (elements, 3); row k = recording channel k."""
    @property
    def transponder_ids(self) -> list[str]:
        """Transponder ids in configuration order."""
    @property
    def installation_angles_deg(self) -> dict[str, float]:
        """heading_deg, pitch_deg, roll_deg of the array relative to the vessel (deg)."""
    @property
    def lever_arm_vessel_m(self) -> FloatArray:
        """Acoustic centre in the vessel frame B (m), shape (3,)."""
    @property
    def warnings(self) -> list[str]:
        """Unknown keys and other non-fatal remarks."""
    @property
    def source(self) -> str:
        """Where the configuration came from (for messages)."""

def read_fixes(path: PathLike) -> FixesDict:
    """Read a fixes CSV as a dict of arrays (empty values NaN)."""

def write_fixes(path: PathLike, fixes: FixesLike) -> None:
    """Write fixes as the program's fixes CSV, atomically."""

def read_navigation(path: PathLike) -> NavigationDict:
    """Read a navigation CSV as a dict of arrays."""

def read_recording(recording: PathLike) -> tuple[npt.NDArray[np.float32], float]:
    """(samples of shape (samples, channels), full scale 1; sample_rate_hz in Hz)."""

def process(
    config: ConfigLike,
    samples: npt.NDArray[np.floating[Any]],
    sample_rate_hz: float,
    navigation: Optional[NavigationLike] = None,
    name: str = "<array>",
) -> FixesDict:
    """Front end of `usbl process` on samples of shape (samples, channels), any float dtype.

    sample_rate_hz in Hz; navigation adds east_m/north_m/up_m and motion correction. Raises
    ValueError with the program's message (bad configuration, wrong shape), TypeError for a
    non-float array. Releases the GIL.
    """

def process_file(config: ConfigLike, recording: PathLike, navigation: Optional[NavigationLike] = None) -> FixesDict:
    """Front end on a recording file, exactly as `usbl process`. Raises OSError for unreadable files."""

class CalibrationMethod(TypedDict, total=False):
    status: str  # ok, too_few_fixes, single_bearing, ..., not_converged
    message: str
    heading_deg: float
    pitch_deg: float
    roll_deg: float
    sigma_heading_deg: float  # 1 sigma, deg (NaN when unknown)
    sigma_pitch_deg: float
    sigma_roll_deg: float
    horizontal_error_after_rms_m: float
    fixes_used: int
    # paper: pairs_used, thresholds_deg, iterations (the report's Table 5 rows), increments (one array per angle, deg)
    # wahba: singular_values, C_array_from_vessel
    # lsq: parameter_names, covariance, correlation, posterior_variance_factor, inlier, lever_arm_m,
    #      range_scale, transponders, iterations, ...

class CalibrationResult(TypedDict, total=False):
    method: str
    heading_deg: float
    pitch_deg: float
    roll_deg: float
    sigma_heading_deg: float
    sigma_pitch_deg: float
    sigma_roll_deg: float
    fixes_used: int
    fixes_rejected: int
    horizontal_error_m: dict[str, Any]  # before_rms, after_rms (m), reference
    fixes_total: int
    fixes_not_ok: int
    fixes_outside_navigation: int
    note: str
    methods: dict[str, CalibrationMethod]  # paper, wahba, lsq

def calibrate(
    config: ConfigLike,
    fixes: FixesLike,
    navigation: NavigationLike,
    *,
    method: Literal["paper", "wahba", "lsq"] = "lsq",
    estimate_transponder: bool = False,
    estimate_range_scale: bool = False,
    estimate_lever_arm: bool = False,
    loss: Literal["huber", "cauchy", "none"] = "huber",
    direction_sigma: float = 2e-4,
    direction_noise: Literal["snr", "fixed"] = "snr",
    direction_sigma_floor: float = 1e-5,
    range_sigma_m: float = 0.01,
    rtk_horizontal_sigma_m: float = 0.01,
    rtk_vertical_sigma_m: float = 0.02,
    rtk_correlation_time_s: float = 0.0,
    rejection_sigmas: float = 5.0,
    max_nav_gap_s: Optional[float] = None,
    min_fixes: int = 10,
    estimate_noise: bool = True,
) -> CalibrationResult:
    """Installation angles by all three estimators, as `usbl calibrate` (its report as a dict).

    Raises ValueError with the program's message when the data or the chosen method fail.
    Releases the GIL.
    """

class Simulation(TypedDict):
    recording: npt.NDArray[np.float32]  # (samples, channels), full scale 1
    sample_rate_hz: float
    navigation: NavigationDict  # with the scenario's RTK and attitude errors
    navigation_true: NavigationDict
    truth: dict[str, npt.NDArray[Any]]  # truth.csv's columns
    config: Config  # installation angles zero
    installation_angles_deg: dict[str, float]  # the true ones
    warnings: list[str]

def simulate(scenario: Union[dict[str, Any], PathLike], *, with_noise: bool = True) -> Simulation:
    """Simulate a survey in memory (docs/simulator.md). Releases the GIL while rendering."""

def write_simulation(scenario: Union[dict[str, Any], PathLike], directory: PathLike) -> dict[str, Optional[str]]:
    """Write the files of `usbl simulate` into `directory`; returns their paths by name."""

class GeometryStudy(TypedDict):
    snr_db: FloatArray  # analytic SNR grid, dB
    monte_carlo_snr_db: FloatArray
    targets: dict[str, FloatArray]  # horizontal_m, depth_m, azimuth_deg, slant_range_m
    candidates: list[dict[str, Any]]  # analytic: arrays (targets, snr); at_design_snr; monte_carlo
    recommended: Optional[int]
    reason: str
    design_snr_db: float
    warnings: list[str]

def geometry_study(spec: Union[dict[str, Any], PathLike], *, monte_carlo: Optional[bool] = None) -> GeometryStudy:
    """The array-design study of `usbl geometry --design` with its tables as arrays. Releases the GIL."""
