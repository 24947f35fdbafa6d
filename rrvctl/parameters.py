"""Physical parameters of the vehicle, the track and the wheel-rail contact.

Every value is in SI units and describes **one rail**: the pitch-plane model carries half of the
vehicle (one side), so masses and inertias are half-vehicle values and each spring or damper is the
one element on that side. Presets in ``rrvctl/presets/*.toml`` state where each number comes from.

All classes are frozen dataclasses validated on construction; make variations with
:func:`dataclasses.replace` (or :func:`replace_path` for a nested field).

Sign conventions used throughout the package: ``z`` is vertical displacement, positive **upward**;
pitch is positive **nose up**, so a point at longitudinal position ``x`` (positive forward, towards
the leading wheelset) of a rigid body moves by ``z + x * pitch``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import Any

from ._validation import integer as _integer
from ._validation import non_negative as _non_negative
from ._validation import number as _number
from ._validation import positive as _positive
from .exceptions import ParameterError

__all__ = [
    "ACTUATOR_ORDERS",
    "PHYSICAL_RANGES",
    "STANDARD_GRAVITY",
    "TRACK_STIFFNESSES",
    "ActuatorParameters",
    "Contact",
    "Parameters",
    "Rail",
    "RigidBody",
    "SpringDamper",
    "Track",
    "Vehicle",
    "from_dict",
    "hertz_constant",
    "replace_path",
    "scale_carbody_mass",
    "scale_track_stiffness",
    "to_dict",
    "track_from_dict",
]

STANDARD_GRAVITY = 9.81
"""Acceleration of gravity [m/s^2], the value of Zhai's vehicle-track papers."""


# --------------------------------------------------------------------------------------------
# validation helpers (the checks themselves live in rrvctl._validation)


PHYSICAL_RANGES: dict[str, tuple[float, float, str]] = {
    "kg": (
        1.0,
        1e6,
        "the bodies of a rail vehicle and its track weigh from ~50 kg (a half sleeper) to ~50 t "
        "(a loaded car body); a value outside is a unit slip, and gives modes at 0 or infinite Hz",
    ),
    "kg m^2": (
        1e-1,
        1e8,
        "a bogie's pitch inertia is ~1e2-1e3 kg m^2, a car body's ~1e5-1e6; a value outside is a "
        "unit slip",
    ),
    "kg/m": (1.0, 1e4, "a rail weighs 40-80 kg/m"),
    "N/m": (
        0.0,
        1e14,
        "1e5 times the wheel-rail Hertz stiffness (~1e9 N/m): stiffer is rigid, and the coupled "
        "matrices lose the vehicle's modes in round-off",
    ),
    "N s/m": (0.0, 1e12, "1e6 times a primary damper (~1e4-1e5 N s/m): more is a rigid link"),
}
"""Unit -> (lowest, highest nonzero value, why): every mass, inertia, stiffness and damping of a
parameter set must lie in its range. Zero stays allowed where the field allows it (no damper)."""


def _check_fields(obj: Any, prefix: str, rules: dict[str, tuple[str, str]]) -> None:
    """Validate the float fields of ``obj`` by ``rules``: name -> (kind, unit), and each value
    within its unit's :data:`PHYSICAL_RANGES`."""
    for name, (kind, unit) in rules.items():
        path = f"{prefix}{name}" if prefix else name
        check = _positive if kind == "positive" else _non_negative
        value = check(path, getattr(obj, name), unit)
        if unit in PHYSICAL_RANGES and value != 0.0:
            low, high, why = PHYSICAL_RANGES[unit]
            if not low <= value <= high:
                raise ParameterError(
                    f"`{path}` must be within [{low:g}, {high:g}] [{unit}]; got {value:g}: {why}"
                )
        object.__setattr__(obj, name, value)


# --------------------------------------------------------------------------------------------
# building blocks


@dataclass(frozen=True)
class RigidBody:
    """Mass and pitch inertia of a rigid body of the pitch-plane model.

    Parameters
    ----------
    mass : float
        Mass carried by one rail [kg].
    pitch_inertia : float
        Pitch moment of inertia about the centre of mass, one-rail share [kg m^2].
    """

    mass: float
    pitch_inertia: float

    def __post_init__(self) -> None:
        _check_fields(
            self, "", {"mass": ("positive", "kg"), "pitch_inertia": ("positive", "kg m^2")}
        )


@dataclass(frozen=True)
class SpringDamper:
    """A linear spring in parallel with a viscous damper.

    Parameters
    ----------
    stiffness : float
        Spring stiffness [N/m].
    damping : float
        Viscous damping coefficient [N s/m]; zero is allowed.
    """

    stiffness: float
    damping: float

    def __post_init__(self) -> None:
        _check_fields(
            self, "", {"stiffness": ("positive", "N/m"), "damping": ("non_negative", "N s/m")}
        )


BEAM_THEORIES = ("euler_bernoulli", "timoshenko")


@dataclass(frozen=True)
class Rail:
    """The rail of one side: an Euler-Bernoulli or a Timoshenko beam.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E [Pa].
    second_moment : float
        Second moment of area I about the horizontal axis [m^4].
    mass_per_length : float
        Mass per unit length [kg/m].
    rayleigh_beta : float, optional
        Stiffness-proportional (Rayleigh) damping of the rail bending, ``C_r = beta K_r``
        [s]: a rail mode of angular frequency ``omega`` gets the damping ratio
        ``beta omega / 2``. Default 0, as in Zhai's track model and the paper: the track's
        damping is in the pads, ballast and subgrade, and the pinned-pinned rail modes (nodes
        at the sleepers, so no pad moves) are undamped, classified marginal by
        :func:`rrvctl.stability.classify_stability`. A loss factor ``eta`` at the
        pinned-pinned frequency ``f_pp`` is ``beta = eta / (2 pi f_pp)``: ``eta = 0.02``
        at 1.45 kHz gives ``beta = 2.2e-6`` s.
    theory : {"euler_bernoulli", "timoshenko"}
        Beam theory of the rail elements. ``"timoshenko"`` adds the shear deformation and the
        rotary inertia (and needs the three section values below).
    shear_modulus : float, optional
        G [Pa].
    area : float, optional
        Cross-section area A [m^2]; with ``mass_per_length`` it gives the density
        ``rho = m / A`` and the rotary inertia ``rho I`` [kg m].
    shear_coefficient : float, optional
        Timoshenko's shear coefficient kappa [-] of the section (about 0.4 for a rail).
    """

    youngs_modulus: float
    second_moment: float
    mass_per_length: float
    rayleigh_beta: float = 0.0
    theory: str = "euler_bernoulli"
    shear_modulus: float | None = None
    area: float | None = None
    shear_coefficient: float | None = None

    def __post_init__(self) -> None:
        _check_fields(
            self,
            "",
            {
                "youngs_modulus": ("positive", "Pa"),
                "second_moment": ("positive", "m^4"),
                "mass_per_length": ("positive", "kg/m"),
                "rayleigh_beta": ("non_negative", "s"),
            },
        )
        if self.theory not in BEAM_THEORIES:
            raise ParameterError(
                f"`theory` must be one of {', '.join(BEAM_THEORIES)}; got {self.theory!r}"
            )
        units = {"shear_modulus": "Pa", "area": "m^2", "shear_coefficient": "-"}
        for name, unit in units.items():
            value = getattr(self, name)
            if value is None:
                if self.theory == "timoshenko":
                    raise ParameterError(
                        f"`{name}` [{unit}] is required with theory = 'timoshenko'; got none"
                    )
                continue
            object.__setattr__(self, name, _positive(name, value, unit))

    @property
    def shear_stiffness(self) -> float:
        """``kappa G A`` [N]; infinite for the Euler-Bernoulli rail (no shear deformation)."""
        if self.theory != "timoshenko":
            return math.inf
        return self.shear_coefficient * self.shear_modulus * self.area  # type: ignore[operator]

    @property
    def rotary_inertia(self) -> float:
        """``rho I = m I / A`` [kg m], the rotary inertia per length; 0 for Euler-Bernoulli."""
        if self.theory != "timoshenko":
            return 0.0
        return self.mass_per_length * self.second_moment / self.area  # type: ignore[operator]

    @property
    def bending_stiffness(self) -> float:
        """EI [N m^2]."""
        return self.youngs_modulus * self.second_moment


# --------------------------------------------------------------------------------------------
# vehicle


@dataclass(frozen=True)
class Vehicle:
    """Pitch-plane vehicle: car body on two bogies, each on two wheelsets (one rail's share).

    Parameters
    ----------
    carbody : RigidBody
        Half car body: ``M_c`` [kg] and ``I_c`` [kg m^2].
    bogie : RigidBody
        Half bogie (both bogies alike): ``M_b`` [kg], ``I_b`` [kg m^2].
    wheelset_mass : float
        Half wheelset ``M_w`` [kg] (the unsprung mass on one wheel).
    primary : SpringDamper
        Primary suspension of one axle box: ``K_1`` [N/m], ``C_1`` [N s/m].
    secondary : SpringDamper
        Secondary suspension of one bogie side: ``K_2`` [N/m], ``C_2`` [N s/m].
    bogie_semi_spacing : float
        ``l_1``, half the distance between bogie centres [m].
    wheelset_semi_spacing : float
        ``l_2``, half the wheelbase of a bogie [m].
    wheel_radius : float
        Nominal rolling radius [m]; used by the Hertz constant and the wheel-flat geometry.
    carbody_length : float, optional
        ``L``, length of the car body [m], in ``[2 l_1, 6 l_1]`` (at least the bogie spacing,
        at most three times it); the body is
        taken symmetric about its centre of mass, so its ends lie at ``x = +-L/2`` and overhang
        the bogie centres by ``L/2 - l_1``. It places the car-body end accelerations
        (``carbody.acc_front_end``, ``carbody.acc_rear_end``), where ride comfort is worst.
        None (a parameter set that does not give it): the ends are taken above the bogie
        centres (no overhang), see :attr:`carbody_half_length`.
    """

    carbody: RigidBody
    bogie: RigidBody
    wheelset_mass: float
    primary: SpringDamper
    secondary: SpringDamper
    bogie_semi_spacing: float
    wheelset_semi_spacing: float
    wheel_radius: float
    carbody_length: float | None = None

    def __post_init__(self) -> None:
        _check_fields(
            self,
            "vehicle.",
            {
                "wheelset_mass": ("positive", "kg"),
                "bogie_semi_spacing": ("positive", "m"),
                "wheelset_semi_spacing": ("positive", "m"),
                "wheel_radius": ("positive", "m"),
            },
        )
        if self.wheelset_semi_spacing >= self.bogie_semi_spacing:
            raise ParameterError(
                "`vehicle.wheelset_semi_spacing` must be < `vehicle.bogie_semi_spacing` "
                f"(the bogies may not overlap) [m]; got {self.wheelset_semi_spacing:g} >= "
                f"{self.bogie_semi_spacing:g}"
            )
        if self.carbody_length is not None:
            length = _positive("vehicle.carbody_length", self.carbody_length, "m")
            spacing = 2.0 * self.bogie_semi_spacing
            if length < spacing:
                raise ParameterError(
                    "`vehicle.carbody_length` must be >= the bogie spacing 2 "
                    f"`vehicle.bogie_semi_spacing` = {spacing:g} (the bogies sit under the car "
                    f"body) [m]; got {length:g}"
                )
            if length > 3.0 * spacing:
                raise ParameterError(
                    f"`vehicle.carbody_length` must be <= 3 times the bogie spacing = "
                    f"{3.0 * spacing:g} [m]; got {length:g}: real car bodies overhang their bogie "
                    "centres by well under one bogie spacing (coaches ~1.4, short road-rail "
                    "vehicles ~1.7 times it over all): a longer one is a unit slip"
                )
            object.__setattr__(self, "carbody_length", length)

    @property
    def carbody_half_length(self) -> float:
        """``L/2``, the distance of each car-body end from the car-body centre [m]
        (``l_1`` when :attr:`carbody_length` is None)."""
        if self.carbody_length is None:
            return self.bogie_semi_spacing
        return self.carbody_length / 2.0

    @property
    def wheel_positions(self) -> tuple[float, float, float, float]:
        """Longitudinal positions of wheelsets 1-4 from the car-body centre [m], front first."""
        l1, l2 = self.bogie_semi_spacing, self.wheelset_semi_spacing
        return (l1 + l2, l1 - l2, -l1 + l2, -l1 - l2)

    @property
    def length_over_wheels(self) -> float:
        """Distance between the outermost wheelsets, ``2 (l_1 + l_2)`` [m]."""
        return 2.0 * (self.bogie_semi_spacing + self.wheelset_semi_spacing)


# --------------------------------------------------------------------------------------------
# track

BOUNDARY_CONDITIONS = ("pinned", "clamped", "free")


@dataclass(frozen=True)
class Track:
    """Discretely supported track of one rail: Zhai's five-parameter ballasted track, or a
    two-layer track (rail on pads, sleepers on an elastic support, no ballast mass).

    Parameters
    ----------
    rail : Rail
        The rail beam.
    pad : SpringDamper
        Rail pad and fastening at one support [N/m, N s/m].
    sleeper_mass : float
        Half sleeper (one rail's share) [kg].
    ballast : SpringDamper
        Ballast under one half sleeper [N/m, N s/m]; on a two-layer track, the whole support
        of the sleeper to the ground.
    ballast_mass : float
        Vibrating ballast mass under one half sleeper [kg]; 0 makes the two-layer track (no
        ballast degrees of freedom; then ``subgrade`` and ``ballast_shear`` must be omitted).
    sleeper_spacing : float
        Distance between sleepers ``d`` [m].
    ballast_shear : SpringDamper or None
        Shear coupling between adjacent ballast masses [N/m, N s/m]; None: none.
    subgrade : SpringDamper or None
        Subgrade under one ballast mass [N/m, N s/m]; required with a ballast mass.
    n_sleepers : int
        Number of sleepers ``N`` (the paper uses 40).
    boundary : {"pinned", "clamped", "free"}
        Condition at both rail ends: pinned (``w = 0``), clamped (also ``w' = 0``) or free.
    end_distance : float or None
        Distance from each outer sleeper to its rail end [m], >= 0; None: one sleeper spacing
        (the paper's mesh).
    elements_per_span : int
        Beam elements between adjacent supports (1 is the paper's sleeper-node mesh;
        2 resolves the rail deflection under a wheel standing between sleepers).
    """

    rail: Rail
    pad: SpringDamper
    sleeper_mass: float
    ballast: SpringDamper
    ballast_mass: float
    sleeper_spacing: float
    ballast_shear: SpringDamper | None = None
    subgrade: SpringDamper | None = None
    n_sleepers: int = 40
    boundary: str = "pinned"
    end_distance: float | None = None
    elements_per_span: int = 2

    def __post_init__(self) -> None:
        _check_fields(
            self,
            "track.",
            {
                "sleeper_mass": ("positive", "kg"),
                "ballast_mass": ("non_negative", "kg"),
                "sleeper_spacing": ("positive", "m"),
            },
        )
        for name, low in (("n_sleepers", 2), ("elements_per_span", 1)):
            value = _integer(f"track.{name}", getattr(self, name))  # numpy integers too
            if value < low:
                raise ParameterError(f"`track.{name}` must be >= {low}; got {value}")
            object.__setattr__(self, name, value)
        if self.elements_per_span > 8:
            raise ParameterError(
                f"`track.elements_per_span` must be <= 8; got {self.elements_per_span}"
            )
        if self.boundary not in BOUNDARY_CONDITIONS:
            raise ParameterError(
                f"`track.boundary` must be one of {', '.join(BOUNDARY_CONDITIONS)}; "
                f"got {self.boundary!r}"
            )
        if self.end_distance is None:
            object.__setattr__(self, "end_distance", self.sleeper_spacing)
        _check_fields(self, "track.", {"end_distance": ("non_negative", "m")})
        if self.ballast_mass > 0.0 and self.subgrade is None:
            raise ParameterError(
                "`track.subgrade` is required with a ballast mass (it carries the ballast "
                f"to the ground); got none with `track.ballast_mass` = {self.ballast_mass:g} kg"
            )
        if self.ballast_mass == 0.0:
            for name in ("subgrade", "ballast_shear"):
                if getattr(self, name) is not None:
                    raise ParameterError(
                        f"`track.{name}` must be omitted on a two-layer track "
                        "(`track.ballast_mass` = 0: the ballast spring is the whole support "
                        "of the sleeper, with no ballast mass to couple); got a value"
                    )

    @property
    def two_layer(self) -> bool:
        """True without a ballast mass: rail, pads, sleepers on their support."""
        return self.ballast_mass == 0.0

    @property
    def length(self) -> float:
        """Rail length, ``(N - 1) d + 2 e`` with ``e`` the end distance [m]."""
        return (self.n_sleepers - 1) * self.sleeper_spacing + 2.0 * self.end_distance

    @property
    def sleeper_positions(self) -> list[float]:
        """Positions of the sleepers along the rail, ``e + (k - 1) d`` for ``k = 1..N`` [m]."""
        e, d = self.end_distance, self.sleeper_spacing
        return [e + (k - 1) * d for k in range(1, self.n_sleepers + 1)]


# --------------------------------------------------------------------------------------------
# contact

HERTZ_FORMULAS = {
    # name: (coefficient, exponent of R); G = coefficient * R**exponent [m/N^(2/3)] (Zhai)
    "new": (4.57e-8, -0.149),
    "worn": (3.86e-8, -0.115),
}


def hertz_constant(wheel_radius: float, tread: str = "new") -> float:
    """Zhai's Hertz contact constant ``G`` [m/N^(2/3)].

    Parameters
    ----------
    wheel_radius : float
        Wheel rolling radius R [m].
    tread : {"new", "worn"}
        ``"new"``: conical tread, ``G = 4.57 R^-0.149 1e-8``; ``"worn"``: worn tread,
        ``G = 3.86 R^-0.115 1e-8``.

    Returns
    -------
    float
        G such that the contact force is ``P = (delta / G)^(3/2)``.

    Notes
    -----
    Zhai, *Vehicle-Track Coupled Dynamics* (2020), Eq. (2.85); R = 0.42 m gives 5.20e-8.
    """
    if tread not in HERTZ_FORMULAS:
        raise ParameterError(
            f"`contact.formula` must be one of {', '.join(HERTZ_FORMULAS)}; got {tread!r}"
        )
    coefficient, exponent = HERTZ_FORMULAS[tread]
    return coefficient * _positive("vehicle.wheel_radius", wheel_radius, "m") ** exponent


@dataclass(frozen=True)
class Contact:
    """Nonlinear Hertz wheel-rail contact ``P = (delta/G)^(3/2)`` for ``delta > 0``, else 0.

    Parameters
    ----------
    formula : {"new", "worn"} or None
        Compute ``G`` from the wheel radius with Zhai's formula for this tread; ``None`` when
        ``hertz_constant`` is given.
    hertz_constant : float or None
        ``G`` given directly [m/N^(2/3)]; ``None`` when ``formula`` is given.
    """

    formula: str | None = "new"
    hertz_constant: float | None = None

    def __post_init__(self) -> None:
        if (self.formula is None) == (self.hertz_constant is None):
            raise ParameterError(
                "`contact` needs exactly one of `contact.formula` and `contact.hertz_constant`; "
                f"got formula={self.formula!r}, hertz_constant={self.hertz_constant!r}"
            )
        if self.formula is not None and self.formula not in HERTZ_FORMULAS:
            raise ParameterError(
                f"`contact.formula` must be one of {', '.join(HERTZ_FORMULAS)}; "
                f"got {self.formula!r}"
            )
        if self.hertz_constant is not None:
            value = _positive("contact.hertz_constant", self.hertz_constant, "m/N^(2/3)")
            object.__setattr__(self, "hertz_constant", value)

    def constant(self, wheel_radius: float) -> float:
        """The Hertz constant ``G`` [m/N^(2/3)] for a wheel of radius ``wheel_radius`` [m]."""
        if self.hertz_constant is not None:
            return self.hertz_constant
        return hertz_constant(wheel_radius, self.formula)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------------
# actuator

ACTUATOR_ORDERS = (0, 1, 2)
"""Actuator models: 0 an ideal force (the paper's assumption), 1 a first-order lag, 2 a
second-order servo."""


@dataclass(frozen=True)
class ActuatorParameters:
    """The secondary actuator of one bogie side and the digital controller's timing.

    The force ``f`` follows the command ``u`` through a servo loop:

    - ``order = 1``: ``tau f' + f = u`` with ``tau = 1 / (2 pi bandwidth_hz)``;
    - ``order = 2``: ``f'' + 2 zeta omega f' + omega^2 f = omega^2 u``,
      ``omega = 2 pi bandwidth_hz``, ``zeta = damping_ratio``;
    - ``order = 0``: ``f = u`` (an ideal force: the paper's assumption, not a built part).

    The command is computed every ``sample_time`` from the measurements of that sample and
    applied ``computation_delay_samples`` samples later, held in between (zero-order hold).

    Parameters
    ----------
    order : {0, 1, 2}
        Servo model (see above).
    bandwidth_hz : float
        Corner frequency (order 1) or natural frequency (order 2, about the -3 dB bandwidth for
        ``damping_ratio`` near 0.7) of the force loop, > 0 [Hz].
    damping_ratio : float
        ``zeta`` of the second-order servo, > 0 [-].
    force_limit : float
        Saturation of each actuator's force command, > 0 [N].
    stroke_limit : float
        Free travel of the secondary suspension either way from its static position, > 0 [m];
        beyond it the bump stop engages.
    bump_stop_stiffness : float
        Stiffness of the bump stop, >= 0 [N/m]: in the nonlinear simulator a spring of this
        rate acts across the secondary suspension on the part of the stroke beyond
        ``stroke_limit`` (0: no bump stop).
    sample_time : float
        Controller sample time, > 0 [s].
    computation_delay_samples : int
        Samples between a measurement and the application of the command it produces, >= 0.

    Notes
    -----
    Secondary vertical actuators are electro-hydraulic or electro-mechanical (ball-screw)
    servos whose useful force bandwidth is of the order of 10 Hz: well above the car-body
    modes (1-2 Hz) that an active secondary suspension controls, below the bogie modes
    (Goodall & Mei, "Active suspensions", ch. 11 of Iwnicki (ed.), Handbook of Railway Vehicle
    Dynamics, CRC 2006; Fu et al., "Active suspension in railway vehicles: a literature
    survey", Railway Engineering Science 28, 2020). The values of a preset state the choice.
    """

    order: int = 2
    bandwidth_hz: float = 10.0
    damping_ratio: float = 0.7
    force_limit: float = 10.0e3
    stroke_limit: float = 0.05
    bump_stop_stiffness: float = 5.0e6
    sample_time: float = 1.0e-3
    computation_delay_samples: int = 1

    def __post_init__(self) -> None:
        order = _integer("actuator.order", self.order)
        if order not in ACTUATOR_ORDERS:
            raise ParameterError(f"`actuator.order` must be one of 0, 1, 2; got {order}")
        object.__setattr__(self, "order", order)
        _check_fields(
            self,
            "actuator.",
            {
                "bandwidth_hz": ("positive", "Hz"),
                "damping_ratio": ("positive", "-"),
                "force_limit": ("positive", "N"),
                "stroke_limit": ("positive", "m"),
                "bump_stop_stiffness": ("non_negative", "N/m"),
                "sample_time": ("positive", "s"),
            },
        )
        delay = _integer("actuator.computation_delay_samples", self.computation_delay_samples)
        if delay < 0:
            raise ParameterError(f"`actuator.computation_delay_samples` must be >= 0; got {delay}")
        object.__setattr__(self, "computation_delay_samples", delay)

    @property
    def time_constant(self) -> float:
        """``1 / (2 pi bandwidth_hz)`` [s] (the lag of the first-order model)."""
        return 1.0 / (2.0 * math.pi * self.bandwidth_hz)

    @property
    def delay(self) -> float:
        """Computation delay ``computation_delay_samples * sample_time`` [s]."""
        return self.computation_delay_samples * self.sample_time


# --------------------------------------------------------------------------------------------
# the whole set


@dataclass(frozen=True)
class Parameters:
    """Everything the coupled model needs.

    Parameters
    ----------
    vehicle : Vehicle
    track : Track
    contact : Contact
    actuator : ActuatorParameters
        The secondary actuators and the controller's timing (the ``[actuator]`` table).
    name : str
        Preset name (provenance of results).
    citation : str
        Where the values come from.
    notes : str
        Free text: estimates, conversions (halving of whole-vehicle values), caveats.
    vehicle_offset : float
        Shift of the car-body centre from the track centre [m] (0: the paper's setup).
    gravity : float
        Acceleration of gravity [m/s^2].
    track_name : str
        Name of the track preset the track comes from (provenance of results, like ``name``
        for the vehicle); empty for a set built in code.
    """

    vehicle: Vehicle
    track: Track
    contact: Contact = field(default_factory=Contact)
    actuator: ActuatorParameters = field(default_factory=ActuatorParameters)
    name: str = "custom"
    citation: str = ""
    notes: str = ""
    vehicle_offset: float = 0.0
    gravity: float = STANDARD_GRAVITY
    track_name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "vehicle_offset", _number("vehicle_offset", self.vehicle_offset))
        _check_fields(self, "", {"gravity": ("positive", "m/s^2")})
        needed = minimum_sleepers(self.vehicle, self.track.sleeper_spacing, self.vehicle_offset)
        if self.track.n_sleepers < needed:
            raise ParameterError(
                f"`track.n_sleepers` must be >= {needed} to carry the vehicle "
                f"(length over wheels {self.vehicle.length_over_wheels:g} m, offset "
                f"{self.vehicle_offset:g} m, sleeper spacing {self.track.sleeper_spacing:g} m, "
                f"and {SUPPORT_MARGIN} sleeper beyond each outer wheel); "
                f"got {self.track.n_sleepers}"
            )

    @property
    def hertz_constant(self) -> float:
        """``G`` of the contact [m/N^(2/3)]."""
        return self.contact.constant(self.vehicle.wheel_radius)


SUPPORT_MARGIN = 1
"""Sleepers required between each outer wheel and the nearer rail end."""


def minimum_sleepers(vehicle: Vehicle, sleeper_spacing: float, offset: float = 0.0) -> int:
    """Smallest sleeper count with :data:`SUPPORT_MARGIN` sleepers beyond each outer wheel.

    The vehicle stands at the track centre (shifted by ``offset`` [m]); the outer sleepers are
    ``(N - 1) d / 2`` from it, whatever the distance from them to the rail ends.
    """
    reach = vehicle.length_over_wheels / 2.0 + abs(offset)
    # Need (N - 1) d / 2 >= reach + margin d  ->  N >= 2 reach / d + 2 margin + 1
    return max(2, math.ceil(2.0 * reach / sleeper_spacing - 1e-9) + 2 * SUPPORT_MARGIN + 1)


# --------------------------------------------------------------------------------------------
# dictionaries and TOML

_NESTED = {
    Parameters: {
        "vehicle": Vehicle,
        "track": Track,
        "contact": Contact,
        "actuator": ActuatorParameters,
    },
    Vehicle: {
        "carbody": RigidBody,
        "bogie": RigidBody,
        "primary": SpringDamper,
        "secondary": SpringDamper,
    },
    Track: {
        "rail": Rail,
        "pad": SpringDamper,
        "ballast": SpringDamper,
        "ballast_shear": SpringDamper,
        "subgrade": SpringDamper,
    },
}


def _build(cls: type, data: Any, path: str) -> Any:
    if isinstance(data, cls):  # built already (a track read from its own file)
        return data
    if not isinstance(data, dict):
        raise ParameterError(f"`{path or 'parameters'}` must be a table; got {data!r}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        where = f"{path}.{unknown[0]}" if path else unknown[0]
        raise ParameterError(f"unknown key `{where}`; valid keys here: {', '.join(sorted(known))}")
    required = {
        f.name
        for f in fields(cls)
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    }
    missing = sorted(required - set(data))
    if missing:
        where = f"{path}.{missing[0]}" if path else missing[0]
        raise ParameterError(f"missing key `{where}`")
    kwargs = {}
    for key, value in data.items():
        sub = _NESTED.get(cls, {}).get(key)
        sub_path = f"{path}.{key}" if path else key
        kwargs[key] = _build(sub, value, sub_path) if sub is not None else value
    try:
        return cls(**kwargs)
    except ParameterError as err:
        message = str(err)
        # Leaf classes report bare field names; prefix them with the path in the file.
        if path and message.startswith("`") and not message.startswith(f"`{path}"):
            leaf = message[1:].split("`", 1)[0]
            if "." not in leaf:
                message = f"`{path}.{leaf}`" + message[len(leaf) + 2 :]
        raise ParameterError(message) from None


def from_dict(data: dict[str, Any]) -> Parameters:
    """Build :class:`Parameters` from nested dictionaries (the TOML layout).

    Unknown keys raise :class:`~rrvctl.exceptions.ParameterError` naming the key path.
    """
    return _build(Parameters, data, "")


def track_from_dict(data: dict[str, Any]) -> Track:
    """Build a :class:`Track` from the ``[track]`` table of a TOML file (nested dictionaries).

    Errors name the key path from ``track``.
    """
    return _build(Track, data, "track")


def to_dict(params: Any) -> dict[str, Any]:
    """Nested dictionaries of plain values (JSON- and TOML-friendly; ``None`` dropped)."""
    out = {}
    for f in fields(params):
        value = getattr(params, f.name)
        if dataclasses.is_dataclass(value):
            out[f.name] = to_dict(value)
        elif value is not None:
            out[f.name] = value
    return out


def replace_path(params: Any, path: str, value: Any) -> Any:
    """Copy of a nested frozen dataclass with the field at dotted ``path`` replaced.

    Every level is rebuilt, so every level's validation runs again.

    Examples
    --------
    >>> stiff = replace_path(params, "track.pad.stiffness", 1e10)  # doctest: +SKIP
    """
    head, _, rest = path.partition(".")
    if not dataclasses.is_dataclass(params) or head not in {f.name for f in fields(params)}:
        raise ParameterError(f"unknown parameter `{path}`")
    if rest:
        try:
            value = replace_path(getattr(params, head), rest, value)
        except ParameterError as err:
            if str(err) == f"unknown parameter `{rest}`":
                raise ParameterError(f"unknown parameter `{path}`") from None
            raise
    return dataclasses.replace(params, **{head: value})


TRACK_STIFFNESSES = (
    "track.rail.youngs_modulus",
    "track.pad.stiffness",
    "track.ballast.stiffness",
    "track.ballast_shear.stiffness",
    "track.subgrade.stiffness",
)
"""Every stiffness of the track: rail bending (through ``E``), pad, ballast, shear, subgrade."""


def scale_carbody_mass(params: Parameters, factor: float) -> Parameters:
    """Copy of ``params`` with the car-body mass and pitch inertia times ``factor``.

    A change of payload: the load is spread along the car body like its own mass, so the pitch
    inertia scales with the mass (the radius of gyration is kept). Bogies, suspensions and
    the track are unchanged.

    Parameters
    ----------
    params : Parameters
    factor : float
        Multiplier of the car-body mass and pitch inertia, > 0 [-].

    Returns
    -------
    Parameters
    """
    factor = _positive("factor", factor, "-")
    body = params.vehicle.carbody
    scaled = dataclasses.replace(
        body, mass=body.mass * factor, pitch_inertia=body.pitch_inertia * factor
    )
    return replace_path(params, "vehicle.carbody", scaled)


def scale_track_stiffness(params: Parameters, factor: float) -> Parameters:
    """Copy of ``params`` with every track stiffness of :data:`TRACK_STIFFNESSES` times ``factor``.

    The paper's first verification (Section 4, Fig. 5) gives the track "a great number for the
    stiffness": as ``factor`` grows the coupled model tends to the rigid-track 10-DOF model,
    which keeps only the Hertz spring under each wheel. Masses and dampers are unchanged.

    Parameters
    ----------
    params : Parameters
    factor : float
        Multiplier of the stiffnesses, > 0 [-].

    Returns
    -------
    Parameters
    """
    factor = _positive("factor", factor, "-")
    for path in TRACK_STIFFNESSES:
        node: Any = params
        for key in path.split("."):
            node = getattr(node, key)
            if node is None:  # a layer the track does not have
                break
        else:
            params = replace_path(params, path, node * factor)
    return params
