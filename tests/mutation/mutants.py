"""Deliberate errors in the physics and the control, and the tests that must catch them.

Each mutant replaces one exact snippet of one source file (it must occur exactly once: a snippet
that is missing or ambiguous makes the mutant *broken*, reported as such, never skipped). The
tests listed with it are the targeted subset the runner (``python tests/mutation/run.py``) runs
on the mutated copy of the package; the first failing test kills the mutant.
"""

from __future__ import annotations

from dataclasses import dataclass

A = "tests/validation/test_analytic_references.py"
POLES = f"{A}::test_passive_poles_are_the_hand_chains"
STATIC = f"{A}::test_static_gains_are_one_over_k2_and_k2_l1"
STEP = f"{A}::test_passive_step_overshoot_is_the_bounce_chain"
PID_POLES = f"{A}::test_pid_closed_loop_poles_are_the_hand_loops"
MARGINS = f"{A}::test_loop_margins_are_the_hand_crossover"
SAMPLED = (
    "tests/validation/test_sampled_loop_reference.py"
    "::test_sampled_margins_are_the_hand_z_domain_loop"
)
MODEL = "tests/unit/test_model.py"
TRACK = "tests/validation/test_track_receptance.py"
RAIL_DAMPING = "tests/validation/test_rail_damping.py"
EXCITATION = "tests/unit/test_excitation.py"
DELAYS = (
    "tests/unit/test_analysis.py::test_passive_is_the_plant_and_profile_input_applies_the_delays"
)
COMFORT = "tests/unit/test_comfort.py"
STABILITY = "tests/unit/test_stability.py"
MODAL = "tests/unit/test_modal.py"
METRICS = "tests/unit/test_metrics.py"
CONTROLLERS = "tests/unit/test_controllers.py"
LINEAR = "tests/unit/test_linear.py"
ENDS = "tests/unit/test_linear.py::test_carbody_end_accelerations_closed_form"
LENGTHS = "tests/unit/test_parameters.py::test_carbody_length_of_each_preset_overhangs_the_bogies"
AN = "tests/unit/test_analysis.py"
SAMPLED_RESPONSE = (
    f"{AN}::test_sampled_response_is_python_controls_feedback_of_the_discrete_systems"
)
HOLD = f"{AN}::test_sampled_passive_limit_is_the_continuous_plant_behind_the_hold"
LAG_20MS = f"{AN}::test_corner_gains_behind_a_20ms_lag_are_unstable_in_every_view"
DIGITAL_MARGINS = "tests/unit/test_digital.py::test_margins_match_python_control"
EXPORTED_MARGINS = (
    "tests/unit/test_engineering.py::test_exported_controller_margins_against_python_control_alone"
)
GRADIENT = (
    "tests/unit/test_engineering.py"
    "::test_gradient_stroke_of_a_loop_holding_an_absolute_height_is_unbounded"
)
RESUME = "tests/unit/test_checkpoints.py::test_engineering_resume_is_the_uninterrupted_run"
LQG_SEARCH = (
    "tests/unit/test_real_actuator_studies.py"
    "::test_the_default_lqg_exceeds_the_rating_and_the_search_meets_every_limit"
)
BASELINES = "tests/unit/test_baselines.py"
COMPLEMENTARY = (
    f"{BASELINES}::test_complementary_filter_paths_are_the_zoh_of_the_blend_at_its_corner"
)
COUPLED_MARGINS = (
    "tests/unit/test_digital.py::test_margins_of_cross_coupled_channels_match_python_control"
)
WORST_END = (
    "tests/unit/test_real_actuator_studies.py"
    "::test_worst_reduction_is_the_worst_end_at_the_worst_speed"
)
STOCHASTIC_20MS = "tests/unit/test_stochastic.py::test_corner_gains_behind_a_20ms_lag_are_rejected"
DIGITAL = "rrvctl/digital.py"

VEHICLE = "rrvctl/model/vehicle.py"
CONTACT = "rrvctl/model/contact.py"
COUPLED = "rrvctl/model/coupled.py"
INSIDE = "tests/consistency/test_load_inside_an_element.py"
INSIDE_STATIC = f"{INSIDE}::test_static_deflection_inside_an_element_is_the_all_nodes_mesh"
INSIDE_KERNELS = f"{INSIDE}::test_fixed_frame_kernels_carry_the_element_flexibility"
INSIDE_MOVING = (
    "tests/validation/test_moving_vehicle.py"
    "::test_sleeper_passing_at_low_speed_is_the_quasi_static_moving_load"
)


@dataclass(frozen=True)
class Mutant:
    """One deliberate error.

    Attributes
    ----------
    name : str
        Short identifier.
    file : str
        Source file, relative to the repository root.
    original, replacement : str
        The exact snippet and what replaces it.
    description : str
        The error in words.
    tests : tuple of str
        pytest node ids (or files) to run, most likely killer first.
    equivalent : str
        Why the mutant cannot change any result (an *equivalent* mutant, expected to survive
        and left out of the kill rate); empty for a real error.
    """

    name: str
    file: str
    original: str
    replacement: str
    description: str
    tests: tuple[str, ...]
    equivalent: str = ""


def _m(name, file, original, replacement, description, *tests, equivalent="") -> Mutant:
    return Mutant(name, file, original, replacement, description, tuple(tests), equivalent)


MUTANTS: tuple[Mutant, ...] = (
    # ---- vehicle equations of motion
    _m(
        "secondary-lever-sign",
        VEHICLE,
        'SuspensionElement("secondary1", "carbody", +l1, "bogie1", 0.0, k2, c2)',
        'SuspensionElement("secondary1", "carbody", -l1, "bogie1", 0.0, k2, c2)',
        "front secondary attached at -l1 (lever-arm sign)",
        POLES,
        STATIC,
    ),
    _m(
        "lever-arms-swapped",
        VEHICLE,
        "l1, l2 = vehicle.bogie_semi_spacing, vehicle.wheelset_semi_spacing",
        "l2, l1 = vehicle.bogie_semi_spacing, vehicle.wheelset_semi_spacing",
        "bogie and wheelset semi-spacings swapped",
        POLES,
        STATIC,
    ),
    _m(
        "secondary-damping-x2",
        VEHICLE,
        "k2, c2 = vehicle.secondary.stiffness, vehicle.secondary.damping",
        "k2, c2 = vehicle.secondary.stiffness, 2 * vehicle.secondary.damping",
        "secondary damping doubled",
        POLES,
        STEP,
    ),
    _m(
        "secondary-stiffness-x0.7",
        VEHICLE,
        "k2, c2 = vehicle.secondary.stiffness, vehicle.secondary.damping",
        "k2, c2 = 0.7 * vehicle.secondary.stiffness, vehicle.secondary.damping",
        "secondary stiffness x0.7",
        POLES,
        STATIC,
    ),
    _m(
        "primary-stiffness-x0.9",
        VEHICLE,
        "k1, c1 = vehicle.primary.stiffness, vehicle.primary.damping",
        "k1, c1 = 0.9 * vehicle.primary.stiffness, vehicle.primary.damping",
        "primary stiffness x0.9",
        POLES,
    ),
    _m(
        "carbody-mass-x0.9",
        VEHICLE,
        "mass = np.diag([m_c, i_c, m_b, i_b, m_b, i_b, m_w, m_w, m_w, m_w])",
        "mass = np.diag([0.9 * m_c, i_c, m_b, i_b, m_b, i_b, m_w, m_w, m_w, m_w])",
        "car-body mass x0.9 in the mass matrix",
        POLES,
    ),
    _m(
        "pitch-inertias-swapped",
        VEHICLE,
        "mass = np.diag([m_c, i_c, m_b, i_b, m_b, i_b, m_w, m_w, m_w, m_w])",
        "mass = np.diag([m_c, i_b, m_b, i_c, m_b, i_c, m_w, m_w, m_w, m_w])",
        "car-body and bogie pitch inertias swapped",
        POLES,
    ),
    _m(
        "extension-lower-sign",
        VEHICLE,
        "            g[iz] += sign\n",
        "            g[iz] += 1.0\n",
        "suspension extension adds the lower body's displacement (sign)",
        POLES,
        MODEL,
    ),
    _m(
        "lower-lever-arm-sign",
        VEHICLE,
        "                g[ip] += sign * x\n",
        "                g[ip] += x\n",
        "lever-arm term of the lower body with the upper body's sign",
        POLES,
        MODEL,
        equivalent="every element's lower attachment point is at its body's centre "
        "(lower_x = 0), so the lower body's lever-arm term is zero either way",
    ),
    _m(
        "gravity-sign",
        VEHICLE,
        "weight = -gravity * np.array(",
        "weight = gravity * np.array(",
        "weight acts upward",
        MODEL,
        POLES,
    ),
    _m(
        "actuators-front-rear-swapped",
        VEHICLE,
        'actuators = np.column_stack([strokes["secondary1.stroke"], strokes["secondary2.stroke"]])',
        'actuators = np.column_stack([strokes["secondary2.stroke"], strokes["secondary1.stroke"]])',
        "front and rear actuators swapped",
        STATIC,
    ),
    _m(
        "actuator-sign",
        VEHICLE,
        'actuators = np.column_stack([strokes["secondary1.stroke"], strokes["secondary2.stroke"]])',
        "actuators = -np.column_stack("
        '[strokes["secondary1.stroke"], strokes["secondary2.stroke"]])',
        "actuator pushes the car body down",
        STATIC,
    ),
    # ---- wheel-rail contact
    _m(
        "hertz-exponent",
        CONTACT,
        "np.abs(delta / hertz_constant) ** 1.5",
        "np.abs(delta / hertz_constant) ** 1.0",
        "Hertz exponent 3/2 -> 1",
        POLES,
        MODEL,
    ),
    _m(
        "hertz-stiffness-factor",
        CONTACT,
        "1.5 * np.sqrt(np.abs(delta)) / hertz_constant**1.5",
        "1.0 * np.sqrt(np.abs(delta)) / hertz_constant**1.5",
        "linearised Hertz stiffness without its 3/2",
        POLES,
        MODEL,
    ),
    _m(
        "contact-in-tension",
        CONTACT,
        "return np.where(delta > 0.0, np.abs(delta / hertz_constant) ** 1.5, 0.0)",
        "return np.where(delta < 0.0, np.abs(delta / hertz_constant) ** 1.5, 0.0)",
        "contact force where the wheel leaves the rail (compression sign)",
        POLES,
        MODEL,
    ),
    _m(
        "hertz-constant-exponent",
        "rrvctl/parameters.py",
        '"new": (4.57e-8, -0.149),',
        '"new": (4.57e-8, 0.149),',
        "Hertz constant R^+0.149 instead of R^-0.149",
        POLES,
        MODEL,
    ),
    _m(
        "contact-map-wheel-sign",
        COUPLED,
        "contact[np.arange(4), WHEELSET_DOFS] -= 1.0",
        "contact[np.arange(4), WHEELSET_DOFS] += 1.0",
        "compression = rail + wheel displacement (sign)",
        POLES,
        MODEL,
    ),
    _m(
        "irregularity-sign",
        COUPLED,
        "return -(self.contact_map.T @ sp.diags_array(k_h)).toarray()",
        "return (self.contact_map.T @ sp.diags_array(k_h)).toarray()",
        "rail irregularity enters with the wrong sign",
        STEP,
        LINEAR,
    ),
    _m(
        "contact-stiffness-x2",
        COUPLED,
        "return sp.csr_array(self.stiffness + b.T @ sp.diags_array(k_h) @ b)",
        "return sp.csr_array(self.stiffness + 2 * b.T @ sp.diags_array(k_h) @ b)",
        "linearised contact spring counted twice",
        POLES,
    ),
    # ---- track
    _m(
        "beam-stiffness-units",
        "rrvctl/model/track.py",
        "k = (bending_stiffness / h**3) * np.array(",
        "k = (bending_stiffness / h**2) * np.array(",
        "beam element stiffness EI/h^2 instead of EI/h^3",
        TRACK,
    ),
    _m(
        "rail-damping-x2",
        "rrvctl/model/track.py",
        'add("C", dofs, beta * k_e)',
        'add("C", dofs, 2 * beta * k_e)',
        "Rayleigh rail damping doubled",
        RAIL_DAMPING,
    ),
    # ---- wheelbase filtering and the excitation
    _m(
        "wheelbase-delay-sign-frequency",
        "rrvctl/frequency.py",
        "return (x[0] - x) / speed",
        "return (x - x[0]) / speed",
        "rear wheels lead in the frequency domain (delay sign)",
        DELAYS,
    ),
    _m(
        "wheelbase-delay-sign-time",
        "rrvctl/excitation.py",
        "offsets = (x - x[0]).reshape(",
        "offsets = (x[0] - x).reshape(",
        "rear wheels lead in the time domain (delay sign)",
        EXCITATION,
    ),
    _m(
        "exact-delays-sign",
        "rrvctl/excitation.py",
        "        return (x[0] - x) / v\n",
        "        return (x - x[0]) / v\n",
        "exact wheelbase delays with the wrong sign",
        EXCITATION,
    ),
    _m(
        "dip-mm",
        "rrvctl/excitation.py",
        "return CosineDip(length=1.0, depth=0.005, start=1.0)",
        "return CosineDip(length=1.0, depth=5.0, start=1.0)",
        "the paper's 5 mm dip given in mm instead of m",
        EXCITATION,
    ),
    _m(
        "dip-sign",
        "rrvctl/excitation.py",
        "return -self.depth * _raised_cosine(s, self.start, self.length)",
        "return self.depth * _raised_cosine(s, self.start, self.length)",
        "the dip is a bump",
        EXCITATION,
    ),
    # ---- controller
    _m(
        "error-sign-states",
        "rrvctl/controllers.py",
        "b = -_block_diag(b1, b2)  # e = 0 - y",
        "b = _block_diag(b1, b2)  # e = 0 - y",
        "controller error sign e = +y (integral and filter states)",
        PID_POLES,
        SAMPLED,
    ),
    _m(
        "error-sign-feedthrough",
        "rrvctl/controllers.py",
        "d = -MIXING @ _block_diag(d1, d2)",
        "d = MIXING @ _block_diag(d1, d2)",
        "controller error sign e = +y (proportional path)",
        PID_POLES,
        SAMPLED,
    ),
    _m(
        "derivative-filter-x10",
        "rrvctl/controllers.py",
        "a.append(-1.0 / tau)",
        "a.append(-10.0 / tau)",
        "derivative filter pole x10",
        PID_POLES,
        SAMPLED,
    ),
    _m(
        "kd-halved-state",
        "rrvctl/controllers.py",
        "c.append(-kd / tau)",
        "c.append(-0.5 * kd / tau)",
        "Kd halved in the filter state",
        PID_POLES,
        SAMPLED,
    ),
    _m(
        "kd-halved-feedthrough",
        "rrvctl/controllers.py",
        "np.array([[kp + kd / tau]]),",
        "np.array([[kp + 0.5 * kd / tau]]),",
        "Kd halved in the feedthrough",
        PID_POLES,
        SAMPLED,
    ),
    _m(
        "ki-x3",
        "rrvctl/controllers.py",
        "            c.append(ki)\n",
        "            c.append(3 * ki)\n",
        "Ki x3",
        PID_POLES,
        SAMPLED,
    ),
    _m(
        "controller-zoh-dt",
        "rrvctl/controllers.py",
        "phi = sla.expm(block * dt)",
        "phi = sla.expm(block * 1.1 * dt)",
        "controller discretised with a 10 % wrong sample time",
        SAMPLED,
    ),
    _m(
        "controller-euler",
        "rrvctl/controllers.py",
        "phi = sla.expm(block * dt)",
        "phi = np.eye(n + m) + block * dt",
        "controller discretised by forward Euler instead of the ZOH",
        SAMPLED,
    ),
    _m(
        "mixer-pitch-swapped",
        "rrvctl/linear.py",
        "MIXING = np.array([[1.0, 1.0], [1.0, -1.0]])",
        "MIXING = np.array([[1.0, -1.0], [1.0, 1.0]])",
        "pitch command applied rear-up instead of front-up (mixer)",
        PID_POLES,
        SAMPLED,
    ),
    # ---- sampled plant, actuator
    _m(
        "no-computation-delay",
        "rrvctl/digital.py",
        "n_d = 2 * actuator.computation_delay_samples",
        "n_d = 0 * actuator.computation_delay_samples",
        "computation delay dropped from the sampled loop",
        SAMPLED,
    ),
    _m(
        "plant-zoh-dt",
        "rrvctl/digital.py",
        "phi = sla.expm(block * dt)",
        "phi = sla.expm(block * 0.9 * dt)",
        "plant and actuator sampled with a 10 % wrong sample time",
        SAMPLED,
    ),
    _m(
        "actuator-bandwidth-hz",
        "rrvctl/actuator.py",
        "omega = 2.0 * np.pi * actuator.bandwidth_hz",
        "omega = np.pi * actuator.bandwidth_hz",
        "actuator bandwidth: Hz taken as half the rad/s (factor 2)",
        SAMPLED,
    ),
    # ---- comfort weighting filters
    _m(
        "wk-f5",
        "rrvctl/comfort.py",
        "f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91",
        "f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=3.37, q5=0.91",
        "Wk upward-step corner f5 2.37 -> 3.37 Hz",
        COMFORT,
    ),
    _m(
        "band-limit-q",
        "rrvctl/comfort.py",
        "([w2**2], [1.0, w2 / _BUTTERWORTH_Q, w2**2]),",
        "([w2**2], [1.0, w2 * _BUTTERWORTH_Q, w2**2]),",
        "band-limiting low pass with Q inverted",
        COMFORT,
    ),
    # ---- time-domain simulator
    _m(
        "newmark-gamma",
        "rrvctl/simulate/_kernels.py",
        "    beta, gamma = 0.25, 0.5\n",
        "    beta, gamma = 0.25, 0.6\n",
        "Newmark gamma 0.6 (both frames' kernel): first-order, numerically damped integrator",
        "tests/unit/test_simulate.py::test_linear_run_is_the_statespace",
    ),
    _m(
        "simulator-hertz-exponent",
        "rrvctl/simulate/_kernels.py",
        "            out_force[i] = r * r * r\n",
        "            out_force[i] = r * r\n",
        "Hertz exponent 3/2 -> 1 in the simulator's contact",
        "tests/consistency/test_linear_vs_nonlinear.py::test_small_irregularity_agrees",
        "tests/unit/test_simulate.py::test_zero_excitation_stays_at_equilibrium",
    ),
    _m(
        "divergence-nan-missed",
        "rrvctl/simulate/_kernels.py",
        "        bad |= not abs(y[i]) <= limit  # NaN compares false\n",
        "        bad |= abs(y[i]) > limit\n",
        "the divergence check blind to a displacement that is not a number",
        "tests/unit/test_simulate.py::test_the_divergence_check_finds_the_first_dof_beyond_the_limit_or_not_finite",
    ),
    # ---- the automatic step
    _m(
        "smooth-step-no-rerun",
        "rrvctl/simulate/core.py",
        'if step_rule == "smooth profile" and run.status != 0:',
        'if step_rule == "smooth profile" and run.status not in (0, CONTACT_LOST):',
        "a run that loses contact at the smooth-profile step is not made again",
        "tests/consistency/test_integrators.py::test_a_run_that_loses_contact_is_made_again_at_the_contact_resonance_step",
    ),
    _m(
        "triangular-joint-smooth",
        "rrvctl/excitation.py",
        '        return self.shape == "cosine"\n',
        "        return True\n",
        "the triangular joint's corners taken for a continuous slope",
        "tests/consistency/test_integrators.py::test_a_corner_in_the_profile_needs_the_contact_resonance_step",
    ),
    _m(
        "rms-record-from-zero",
        "rrvctl/metrics.py",
        "_trapezoid(y_arr**2, t_arr) / (t_arr[-1] - t_arr[0])",
        "_trapezoid(y_arr**2, t_arr) / t_arr[-1]",
        "r.m.s. over the time since t = 0, not over the record",
        "tests/unit/test_metrics.py::test_rms_of_a_record_that_starts_late",
    ),
    _m(
        "gaussian-shrink-one-generation-late",
        "rrvctl/tuning/ga.py",
        "1.0 - settings.mutation_shrink * generation / settings.generations",
        "1.0 - settings.mutation_shrink * (generation - 1) / settings.generations",
        "the Gaussian mutation's scale shrinks one generation late",
        "tests/unit/test_ga.py::test_gaussian_mutation_shrinks_linearly_to_the_last_generation",
    ),
    _m(
        "stall-window-one-short",
        "rrvctl/tuning/ga.py",
        "first, last = state.history[g - 1 - window], state.history[g - 1]",
        "first, last = state.history[g - window], state.history[g - 1]",
        "the stall test's window one generation short",
        "tests/unit/test_ga.py::test_stall_test_is_the_average_relative_change_over_the_window",
    ),
    _m(
        "stall-total-change",
        "rrvctl/tuning/ga.py",
        "change = abs(first - last) / (window * max(1.0, abs(last)))",
        "change = abs(first - last) / max(1.0, abs(last))",
        "the stall test takes the change over the window, not per generation",
        "tests/unit/test_ga.py::test_stall_test_is_the_average_relative_change_over_the_window",
    ),
    _m(
        "ga-inputs-at-sample-start",
        "rrvctl/tuning/tune.py",
        "times = (np.arange(n) + 0.5) * dt",
        "times = np.arange(n) * dt",
        "the GA's held wheel inputs taken at each sample's start (half a sample late)",
        "tests/unit/test_tuning.py::test_wheel_inputs_at_the_sample_midpoints_converge_at_second_order",
    ),
    _m(
        "random-profile-last-bin",
        "rrvctl/excitation.py",
        "last = math.floor(w_hi / step + 0.5)",
        "last = math.floor(w_hi / step - 0.5)",
        "the random profile's top spectral bin left out",
        "tests/unit/test_excitation.py::test_the_components_tile_the_band",
    ),
    _m(
        "nmv-p95-half-the-dof",
        "rrvctl/stochastic.py",
        'nu = 2.0 * self.statistical_bandwidth(COMFORT_OUTPUT, "wb") * t',
        'nu = self.statistical_bandwidth(COMFORT_OUTPUT, "wb") * t',
        "N_MV,p95 with B_e T degrees of freedom, not 2 B_e T",
        "tests/unit/test_stochastic.py::test_nmv_percentile_is_the_chi_square_percentile_of_5s_blocks",
    ),
    _m(
        "loss-counted-before-discard",
        "rrvctl/stochastic.py",
        "sum(max(0.0, end - max(begin, start)) for begin, end in wheel)",
        "sum(max(0.0, end - begin) for begin, end in wheel)",
        "contact loss of the discarded start-up counted",
        "tests/unit/test_stochastic.py::test_contact_loss_is_counted_after_the_discard_only",
    ),
    _m(
        "bandwidth-weighting-amplitude",
        "rrvctl/stochastic.py",
        "g = g * np.abs(sys(2j * np.pi * self.freq_hz)) ** 2",
        "g = g * np.abs(sys(2j * np.pi * self.freq_hz))",
        "the statistical bandwidth weighted by |W|, not |W|^2",
        "tests/unit/test_stochastic.py::test_statistical_bandwidth_of_white_noise_through_a_one_pole_low_pass",
    ),
    _m(
        "fft-weighting-circular",
        "rrvctl/comfort.py",
        "nfft = scipy.fft.next_fast_len(n + min(n_settle, 10 * n), real=True)",
        "nfft = scipy.fft.next_fast_len(n, real=True)",
        "the FFT weighting without zero padding: circular, the ring-down wraps to the start",
        "tests/unit/test_comfort.py::test_fft_weighting_filters_from_rest_not_circularly",
    ),
    _m(
        "nmv-one-block-refused",
        "rrvctl/comfort.py",
        "duration_ok = a.size >= round(_NMV_WINDOW / dt)",
        "duration_ok = a.size > round(_NMV_WINDOW / dt)",
        "a record of exactly one 5 s block gets no N_MV",
        "tests/unit/test_comfort.py::test_comfort_metrics_give_nmv_from_exactly_one_5s_block",
    ),
    _m(
        "quasi-static-gradient-without-speed",
        "rrvctl/ridecost.py",
        "return self.f1[:, self._output(name)] * self.geometry.gradient * v",
        "return self.f1[:, self._output(name)] * self.geometry.gradient",
        "the gradient's offset from the slope g, not the vertical speed g V",
        "tests/unit/test_ridecost.py::test_quasi_static_terms_of_pure_delays_closed_form",
    ),
    _m(
        "noise-levels-interleaved",
        "rrvctl/sensors.py",
        "return np.array([a, a, s, s])",
        "return np.array([a, s, a, s])",
        "the rear accelerometer given the stroke sensors' noise, the front stroke sensor the "
        "accelerometers'",
        "tests/unit/test_digital.py::test_each_sensor_noise_enters_its_own_measurement",
    ),
    _m(
        "adaptive-step-rule-one-early",
        "rrvctl/tuning/ga.py",
        "if generation <= 2:\n        return 1.0",
        "if generation <= 1:\n        return 1.0",
        "the adaptive-feasible step leaves the full step one generation early",
        "tests/unit/test_ga.py::test_adaptive_feasible_step_follows_matlabs_rule",
    ),
    _m(
        "crossover-one-parent",
        "rrvctl/tuning/ga.py",
        "_crossover_scattered(pop[parents[2 * i]], pop[parents[2 * i + 1]])",
        "_crossover_scattered(pop[parents[2 * i]], pop[parents[2 * i]])",
        "each crossover child is a copy of one parent",
        "tests/unit/test_ga.py::test_crossover_children_come_from_two_parents",
    ),
    _m(
        "elite-costs-misplaced",
        "rrvctl/tuning/ga.py",
        "elite_costs = state.costs[order[:n_elite]]",
        "elite_costs = state.costs[:n_elite]",
        "the elites carry other individuals' costs",
        "tests/unit/test_ga.py::test_every_recorded_cost_is_the_cost_of_its_individual",
    ),
    _m(
        "gain-margin-smallest-not-nearest",
        "rrvctl/digital.py",
        "i = int(np.argmin(np.abs(np.log(gm_arr))))",
        "i = int(np.argmin(gm_arr))",
        "the gain margin of a conditionally stable loop: the smallest, not the one nearest 0 dB",
        "tests/unit/test_digital.py::test_a_conditionally_stable_loop_reports_the_gain_margin_nearest_0_db",
    ),
    _m(
        "delay-margin-lead-side",
        "rrvctl/digital.py",
        "min(np.deg2rad(np.remainder(p, 360.0)) / w for p, w in zip(pms, wcs, strict=True))",
        "min(np.deg2rad(abs(p)) / w for p, w in zip(pms, wcs, strict=True))",
        "the delay margin of a lead-side crossover from |PM|, not the lag to the next -180 deg",
        "tests/unit/test_digital.py::test_a_crossover_on_the_lead_side_needs_the_lag_to_the_next_minus_180",
    ),
    _m(
        "ideal-command-mixing-inverted",
        "rrvctl/digital.py",
        "d_c = d_fr @ MIXING  # from",
        "d_c = d_fr @ np.linalg.inv(MIXING)  # from",
        "the ideal actuator's command mixed with the inverse of the mixing matrix",
        "tests/unit/test_digital.py::test_the_ideal_actuator_applies_the_mixed_command_at_once",
    ),
    _m(
        "bias-response-without-feedthrough",
        "rrvctl/digital.py",
        "return c @ np.linalg.solve(np.eye(a.shape[0]) - a, b_e) + d_e",
        "return c @ np.linalg.solve(np.eye(a.shape[0]) - a, b_e)",
        "a measurement bias's steady response without its direct path",
        "tests/unit/test_digital.py::test_an_accelerometer_bias_through_a_static_gain_is_held_by_the_actuators",
    ),
    _m(
        "dominant-pole-frequency-half",
        "rrvctl/digital.py",
        '"frequency_hz": float(abs(np.angle(z)) / (2 * np.pi * plant.dt)),',
        '"frequency_hz": float(abs(np.angle(z)) / (np.pi * plant.dt)),',
        "the dominant pole's frequency without its 2 pi (twice the value)",
        "tests/unit/test_digital.py::test_dominant_pole_frequency_is_that_of_the_pole",
    ),
    _m(
        "front-rear-controller-not-unmixed",
        "rrvctl/digital.py",
        '        if _dotted(sys.output_labels[0]) == "actuator.front":\n'
        "            inv = np.linalg.inv(MIXING)",
        '        if _dotted(sys.output_labels[0]) == "actuator.front":\n            inv = MIXING',
        "a front/rear discrete controller taken to the channels with the mixing matrix, not its "
        "inverse",
        "tests/unit/test_digital.py::test_a_front_rear_controller_is_kept_as_given_and_written_as_u1_u2",
    ),
    _m(
        "rate-measurement-without-j",
        "rrvctl/analysis.py",
        "h[:, i, :] *= 1j * omega[:, None]",
        "h[:, i, :] *= omega[:, None]",
        "a stroke-rate measurement of the ideal loop as omega times the stroke, not j omega",
        "tests/unit/test_analysis.py::test_ideal_closed_loop_response_equals_the_interconnected_statespace",
    ),
    _m(
        "servo-damping-halved",
        "rrvctl/actuator.py",
        "[-(omega**2), -2.0 * zeta * omega]",
        "[-(omega**2), -zeta * omega]",
        "the second-order servo's damping term without its factor 2",
        "tests/unit/test_digital.py::test_second_order_actuator_has_unit_dc_gain_and_its_damping",
    ),
    _m(
        "pad-damping-is-ballast",
        "rrvctl/model/track.py",
        "link(rail_w, sleeper, track.pad.stiffness, track.pad.damping)",
        "link(rail_w, sleeper, track.pad.stiffness, track.ballast.damping)",
        "the rail pads' dampers given the ballast's damping",
        "tests/unit/test_track.py::test_each_layer_damps_across_its_own_spring",
    ),
    _m(
        "initial-acceleration-sign",
        "rrvctl/simulate/core.py",
        "solve(-prepared.contact.T @ dp)",
        "solve(prepared.contact.T @ dp)",
        "a run starting on a raised rail accelerates the wheelsets down",
        "tests/unit/test_simulate.py::test_linear_run_from_a_raised_rail_is_the_statespace",
    ),
    _m(
        "static-start-without-rail-compliance",
        "rrvctl/model/coupled.py",
        "approach0 = compression(p0, g) + c * p0",
        "approach0 = compression(p0, g) - c * p0",
        "Newton's start of the static equilibrium with the rail's compliance under the wheel "
        "of the wrong sign",
        "tests/unit/test_model.py::test_static_equilibrium_starts_from_the_exact_solution",
    ),
    _m(
        "bounce-pitch-feedthrough-unmixed",
        "rrvctl/linear.py",
        "d_ss[:, 4:] = d_ss[:, 4:] @ MIXING",
        "d_ss[:, 4:] = d_ss[:, 4:]",
        "the (u1, u2) plant's feedthrough left on the front and rear forces",
        "tests/unit/test_engineering.py::test_exported_controller_margins_against_python_control_alone",
    ),
    _m(
        "stroke-rate-is-stroke",
        "rrvctl/simulate/core.py",
        'add(name.replace(".stroke", ".stroke_rate"), g, 1)',
        'add(name.replace(".stroke", ".stroke_rate"), g, 0)',
        "the simulator's stroke-rate signal reads the stroke",
        "tests/unit/test_controllers.py::test_lqr_runs_in_the_simulator",
    ),
    _m(
        "sparse-modes-modal-damping",
        "rrvctl/modal.py",
        "a[n_r:, n_r:] = -np.linalg.solve(m_r, phi.T @ (sp.csr_array(model.damping) @ phi))",
        "a[n_r:, n_r:] = -np.diag(np.diag(phi.T @ (sp.csr_array(model.damping) @ phi)))",
        "the sparse modal analysis keeps the modal (diagonal) damping only: the dampers' "
        "coupling of the modes lost",
        "tests/unit/test_modal.py::test_sparse_modes_agree_with_the_dense_damped_modes",
    ),
    _m(
        "energy-share-no-conjugate",
        "rrvctl/modal.py",
        "energies.append(np.real(np.sum(np.conj(part) * (block @ part), axis=0)))",
        "energies.append(np.real(np.sum(part * (block @ part), axis=0)))",
        "kinetic-energy shares of a complex mode shape without the conjugate (phi^T M phi)",
        "tests/unit/test_modal.py::test_energy_shares_are_fractions_of_the_kinetic_energy",
    ),
    _m(
        "ga-loop-band-neighbour",
        "rrvctl/tuning/problem.py",
        "x_new[i] += a_lo[i] * x_pad[i]",
        "x_new[i] += a_lo[i] * x_pad[i + 2]",
        "the GA's closed loop couples each mode's state to the wrong neighbour in the band",
        "tests/unit/test_tuning.py::test_reduced_loop_is_python_controls_sampled_feedback",
    ),
    _m(
        "ga-loop-wheel-input",
        "rrvctl/tuning/problem.py",
        "s += b_eta_t[2, i] * e2",
        "s += b_eta_t[2, i] * e1",
        "the GA's closed loop feeds the second wheel's profile where the third's belongs",
        "tests/unit/test_tuning.py::test_reduced_loop_is_python_controls_sampled_feedback",
    ),
    _m(
        "antialias-zero-order-hold",
        "rrvctl/simulate/_kernels.py",
        "xf[:] = aaf_phi @ xf + aaf_g0 @ raw_prev + aaf_g1 @ raw",
        "xf[:] = aaf_phi @ xf + aaf_g0 @ raw_prev + aaf_g0 @ raw_prev",
        "the anti-aliasing filters driven by the measurements held over each step (zero-order "
        "hold), not linear over it",
        "tests/consistency/test_sampled_loop.py"
        "::test_simulator_filters_the_measurements_as_the_sampled_plant",
    ),
    _m(
        "force-step-averaged",
        "rrvctl/simulate/_kernels.py",
        "                    a[i] += da[i]\n"
        "                    tmp[i] += a3 * da[i]\n"
        "                    tmp2[i] += a5 * da[i]\n",
        "                    pass\n",
        "the ideal actuator's steps of force averaged over the step, not applied at the sample",
        "tests/consistency/test_integrators.py::test_the_ideal_force_staircase_takes_the_smooth_profile_step",
    ),
    _m(
        "zhai-force-step-trend",
        "rrvctl/simulate/_kernels.py",
        "                    a_prev[i] += da[i]\n",
        "",
        "Zhai's previous acceleration left before an ideal force's step: the trend term sees it",
        "tests/consistency/test_integrators.py::test_zhai_restarts_the_ideal_force_staircase_too",
    ),
    _m(
        "smooth-step-x2",
        "rrvctl/simulate/core.py",
        "    return float(min(length / (50.0 * speed), 1.0 / (5.0 * f_p1)))\n",
        "    return float(min(length / (50.0 * speed), 1.0 / (2.5 * f_p1)))\n",
        "the smooth-profile step twice as long",
        "tests/consistency/test_integrators.py::test_the_smooth_profile_step_keeps_the_peaks_within_half_a_percent",
    ),
    # ---- the rail's point-load flexibility inside an element
    _m(
        "bubble-dropped",
        "rrvctl/model/track.py",
        "        return bubble_compliance(xi, h, self.bending_stiffness, phi)\n",
        "        return 0.0\n",
        "no point-load flexibility of the element under a wheel (the nodal interpolation only)",
        INSIDE_STATIC,
    ),
    _m(
        "bubble-scaled",
        "rrvctl/model/track.py",
        "return scale * p * (",
        "return 1.1 * scale * p * (",
        "the element's point-load flexibility 10 % too large (model and kernels)",
        INSIDE_STATIC,
        f"{INSIDE}::test_coupled_statics_and_linear_model_inside_elements_are_the_all_nodes_mesh",
    ),
    _m(
        "bubble-coupling",
        "rrvctl/model/track.py",
        "phi * (1.0 + phi + p))",
        "phi * (1.0 + phi))",
        "the shear-bending coupling term of the clamped Timoshenko element's flexibility lost",
        f"{INSIDE}::test_bubble_is_the_clamped_element_split_at_the_load",
    ),
    _m(
        "bubble-linear-model",
        COUPLED,
        "    return k_h / (1.0 + compliance * k_h)\n",
        "    return k_h / (1.0 + 1.1 * compliance * k_h)\n",
        "the linearised contact's series compliance 10 % too large",
        f"{INSIDE}::test_coupled_statics_and_linear_model_inside_elements_are_the_all_nodes_mesh",
    ),
    _m(
        "bubble-fixed-frame-newmark",
        "rrvctl/simulate/core.py",
        "s_inv = np.linalg.inv(0.5 * (s_mat + s_mat.T) + np.diag(prepared.compliance))",
        "s_inv = np.linalg.inv(0.5 * (s_mat + s_mat.T) + np.diag(1.1 * prepared.compliance))",
        "Newmark's fixed-frame contact: the rail's compliance under the wheel 10 % too large",
        INSIDE_KERNELS,
    ),
    _m(
        "bubble-zhai",
        "rrvctl/simulate/_kernels.py",
        "trial[i] + c * force[i]) / (1.0 + c * stiffness[i])",
        "trial[i] + 1.1 * c * force[i]) / (1.0 + c * stiffness[i])",
        "Zhai's (and the first record's) contact: the series compliance 10 % too large",
        INSIDE_KERNELS,
    ),
    _m(
        "bubble-moving-frame",
        "rrvctl/simulate/_kernels.py",
        "s_sym[w, w] += bubble[w]",
        "s_sym[w, w] += 1.1 * bubble[w]",
        "the moving frame's contact: the rail's compliance under the wheel 10 % too large",
        INSIDE_MOVING,
        f"{INSIDE}::test_no_element_passing_line_in_the_moving_frame",
    ),
    _m(
        "moving-contact-flexibility",
        "rrvctl/simulate/_kernels.py",
        "s += shape[w, j] * g_loc[j]",
        "s += 1.1 * shape[w, j] * g_loc[j]",
        "the moving frame's contact flexibility S = B G 10 % too large on the rail's part",
        INSIDE_MOVING,
    ),
    _m(
        "moving-column-cache",
        "rrvctl/simulate/_kernels.py",
        "                        cols[w, j] = unit_pad[k_w : k_w + n]\n",
        "                        cols[j, w] = unit_pad[k_w : k_w + n]\n",
        "the moving frame's column cache filed under the wrong wheel and DOF",
        INSIDE_MOVING,
    ),
    _m(
        "moving-position-start-of-step",
        "rrvctl/simulate/_kernels.py",
        "x_w = x0[w] + speed * t_next",
        "x_w = x0[w] + speed * step * dt",
        "the moving frame places each wheel where it stood at the start of the step",
        "tests/validation/test_moving_vehicle.py"
        "::test_moving_frame_converges_at_second_order_in_the_time_step",
    ),
    _m(
        "moving-contact-load",
        "rrvctl/simulate/_kernels.py",
        "g_sum += g * force[k]",
        "g_sum += 1.1 * g * force[k]",
        "the moving frame's contact forces 10 % too large on the track and the wheelsets",
        INSIDE_MOVING,
    ),
    # ---- car-body ends (rigid car body of length L)
    _m(
        "carbody-end-lever-sign",
        "rrvctl/linear.py",
        '("_end", vehicle.carbody_half_length)',
        '("_end", -vehicle.carbody_half_length)',
        "car-body end accelerations with the pitch lever's sign flipped (front and rear ends "
        "swapped)",
        ENDS,
    ),
    _m(
        "carbody-length-ignored",
        "rrvctl/parameters.py",
        "        return self.carbody_length / 2.0\n",
        "        return self.bogie_semi_spacing\n",
        "car-body length ignored: the ends taken above the bogie centres",
        ENDS,
        LENGTHS,
    ),
    # ---- sampled-loop frequency response and margins
    _m(
        "sampled-response-conjugate",
        DIGITAL,
        "    z = np.exp(1j * omega * plant.dt)\n",
        "    z = np.exp(-1j * omega * plant.dt)\n",
        "sampled closed-loop response at z = exp(-j omega dt)",
        SAMPLED_RESPONSE,
        HOLD,
    ),
    _m(
        "sampled-response-half-omega",
        DIGITAL,
        "    z = np.exp(1j * omega * plant.dt)\n",
        "    z = np.exp(1j * omega * plant.dt / 2)\n",
        "sampled closed-loop response at z = exp(j omega dt / 2)",
        SAMPLED_RESPONSE,
        HOLD,
    ),
    _m(
        "response-ideal-switch-inverted",
        "rrvctl/analysis.py",
        "    if controller is None or ideal:\n",
        "    if controller is None or not ideal:\n",
        "Bode of the continuous ideal loop by default (the sampled loop only with ideal=True)",
        SAMPLED_RESPONSE,
    ),
    _m(
        "margins-conjugate",
        DIGITAL,
        "z = np.exp(1j * np.atleast_1d(np.asarray(omega, dtype=float)) * self.dt)",
        "z = np.exp(-1j * np.atleast_1d(np.asarray(omega, dtype=float)) * self.dt)",
        "loop margins from L at z = exp(-j omega dt)",
        SAMPLED,
        DIGITAL_MARGINS,
    ),
    _m(
        "margins-delay-one-less",
        DIGITAL,
        "        self.delay = n_d // 2\n",
        "        self.delay = n_d // 2 - 1\n",
        "loop margins with one sample of computation delay less than the plant has",
        SAMPLED,
        DIGITAL_MARGINS,
    ),
    _m(
        "margins-wrong-channel",
        DIGITAL,
        "_margins_of(_Loop(response, CHANNELS.index(ch), grid))",
        "_margins_of(_Loop(response, 1 - CHANNELS.index(ch), grid))",
        "margins of u1 reported for u2 and back (the loop broken on the wrong channel)",
        SAMPLED,
    ),
    _m(
        "margins-other-channel-sign",
        DIGITAL,
        "g = t[:, j, j] + t[:, j, o] * t[:, o, j] / (1.0 - t[:, o, o])",
        "g = t[:, j, j] + t[:, j, o] * t[:, o, j] / (1.0 + t[:, o, o])",
        "broken loop with the other channel closed in positive feedback",
        COUPLED_MARGINS,
        EXPORTED_MARGINS,
    ),
    _m(
        "sampled-pitch-command-sign",
        DIGITAL,
        "g_eta, g_c = bd[:, :4], bd[:, 4:] @ MIXING",
        "g_eta, g_c = bd[:, :4], bd[:, 4:] @ (MIXING * [1.0, -1.0])",
        "sampled plant: the pitch command u2 applied with the wrong sign",
        SAMPLED,
    ),
    _m(
        "servo-bandwidth-x1.1",
        "rrvctl/actuator.py",
        "omega = 2.0 * np.pi * actuator.bandwidth_hz",
        "omega = 2.2 * np.pi * actuator.bandwidth_hz",
        "actuator servo bandwidth x1.1",
        SAMPLED,
    ),
    _m(
        "paper-lag-bandwidth",
        DIGITAL,
        "bandwidth_hz=1.0 / (2.0 * np.pi * float(tau)),",
        "bandwidth_hz=1.0 / (np.pi * float(tau)),",
        "the paper's first-order lag tau turned into a servo of twice its bandwidth",
        LAG_20MS,
    ),
    _m(
        "comfort-stability-ideal-loop",
        "rrvctl/stochastic.py",
        "    if not ideal:\n        from .analysis import _sampled_loop_plant",
        "    if ideal:\n        from .analysis import _sampled_loop_plant",
        "comfort's stability check judges the continuous ideal loop, not the sampled one",
        STOCHASTIC_20MS,
    ),
    _m(
        "simulator-end-lever-sign",
        "rrvctl/simulate/core.py",
        'for suffix, x in (("", l1), ("_end", half)):',
        'for suffix, x in (("", l1), ("_end", -half)):',
        "simulator: the car-body end accelerations with the pitch lever's sign flipped",
        "tests/unit/test_simulate.py::test_recorded_carbody_end_accelerations_are_the_rigid_body_points",
    ),
    _m(
        "comfort-above-the-bogies",
        "rrvctl/tuning/engineering.py",
        'COMFORT_SIGNALS = ("carbody.acc_front_end", "carbody.acc_rear_end")',
        'COMFORT_SIGNALS = ("carbody.acc_front", "carbody.acc_rear")',
        "engineering comfort judged above the bogie centres, not at the car-body ends",
        "tests/unit/test_engineering.py::test_design_is_judged_at_the_car_body_ends",
    ),
    # ---- engineering constraints, LQG weight search, GA checkpoints, baselines
    _m(
        "force-check-rms",
        "rrvctl/tuning/engineering.py",
        '"force_peak": bool(np.all(force_peak <= force_limit)),',
        '"force_peak": bool(np.all(force_rms <= force_limit)),',
        "force rating checked against the r.m.s. force instead of the peak",
        LQG_SEARCH,
    ),
    _m(
        "force-peak-without-quasi-static",
        "rrvctl/tuning/engineering.py",
        "\n    force_peak = np.max([3.0 * resp.rms(n) + qs.bound(n) for n in FORCES], axis=0)",
        "\n    force_peak = np.max([3.0 * resp.rms(n) for n in FORCES], axis=0)",
        "loop report: the force peak without the quasi-static force of a vertical curve",
        "tests/unit/test_engineering.py::test_evaluation_agrees_with_the_loop_report",
    ),
    _m(
        "holds-level-flipped",
        "rrvctl/ridecost.py",
        "self._output(name)]) >= 1.0 - tol))",
        "self._output(name)]) < 1.0 - tol))",
        "unbounded-gradient rule inverted (a loop following the track reported unbounded)",
        GRADIENT,
    ),
    _m(
        "resume-drops-rng-state",
        "rrvctl/tuning/ga.py",
        "            random.setstate(random_state)\n",
        "            pass\n",
        "GA resume without the checkpoint's random state",
        RESUME,
    ),
    _m(
        "checkpoint-hash-unchecked",
        "rrvctl/tuning/ga.py",
        "    if sealed != content_hash(payload):\n",
        "    if sealed is content_hash:\n",
        "a GA checkpoint's content hash not compared on resume (an edited one used)",
        "tests/unit/test_checkpoints.py::test_a_tampered_checkpoint_is_refused",
    ),
    _m(
        "checkpoint-best-cost-unchecked",
        "rrvctl/tuning/ga.py",
        "            _check_best_cost(path, state, mapper, wrapped)\n",
        "            pass\n",
        "a resumed checkpoint's best_x not evaluated again",
        "tests/unit/test_checkpoints.py::test_best_x_is_evaluated_again_on_resume",
    ),
    _m(
        "complementary-crossover-x10",
        "rrvctl/sensors.py",
        "    w = 2.0 * np.pi * sensors.highpass_hz\n    den = [1.0, 2.0 * w, w * w]",
        "    w = 20.0 * np.pi * sensors.highpass_hz\n    den = [1.0, 2.0 * w, w * w]",
        "complementary filter crossover x10",
        COMPLEMENTARY,
        BASELINES,
    ),
    _m(
        "worst-end-is-the-best",
        "rrvctl/reproduce/studies/_control.py",
        "return min(min(red[n]) for n in COMFORT_ENDS)",
        "return max(max(red[n]) for n in COMFORT_ENDS)",
        "studies: the best car-body end and speed reported as the worst comfort reduction",
        WORST_END,
        LQG_SEARCH,
    ),
    _m(
        "lqg-designed-without-the-servo",
        "rrvctl/reproduce/studies/_control.py",
        "loop.model, actuator=loop.plant.actuator, sensors=sensors, f_max=30.0",
        "loop.model, actuator=dataclasses.replace(loop.plant.actuator, order=0), "
        "sensors=sensors, f_max=30.0",
        "studies: the LQG designed without the actuator servo (delay kept), run behind it",
        LQG_SEARCH,
    ),
    # ---- the engineering design: one problem, refined, robust, infeasible said so
    _m(
        "tolerance-grid-dropped",
        "rrvctl/tuning/engineering.py",
        "        if self.tolerance and not any(v > 0.0 for v in violations.values()):\n",
        "        if False:\n",
        "engineering GA: the margins over the tolerance grid (mass, servo, delay) not required",
        "tests/unit/test_engineering.py::test_the_tolerance_grid_is_a_constraint",
    ),
    _m(
        "refinement-discarded",
        "rrvctl/tuning/engineering.py",
        "            x_k, cost_k = refined.x, refined.cost\n",
        "            pass\n",
        "engineering design: the refined gains computed but the GA's best kept",
        "tests/unit/test_engineering.py::test_both_channels_are_tuned_together_and_refined",
    ),
    _m(
        "infeasible-exits-0",
        "rrvctl/cli/_output.py",
        "                return EXIT_INFEASIBLE\n",
        "                pass\n",
        "rrvctl tune: an infeasible engineering design exits 0",
        "tests/unit/test_engineering.py::test_cli_tune_infeasible_exits_3_naming_what_to_change",
    ),
    _m(
        "disk-margin-unscaled",
        "rrvctl/digital.py",
        "    fro = np.abs(a) ** 2 + np.abs(e) ** 2 + 2.0 * np.abs(b) * np.abs(c)\n",
        "    fro = np.abs(a) ** 2 + np.abs(e) ** 2 + np.abs(b) ** 2 + np.abs(c) ** 2\n",
        "disk margin: mu bounded by the unscaled largest singular value (no D-scaling)",
        "tests/unit/test_digital.py"
        "::test_disk_margin_is_the_smallest_destabilising_pair_of_input_perturbations",
    ),
    # ---- the vertical curves in the time domain and the filter corner as a gene
    _m(
        "vertical-curves-dropped",
        "rrvctl/tuning/engineering.py",
        "            violations.update(self.alignment_violations(peaks))\n",
        "            pass\n",
        "engineering GA: the vertical-curve peaks computed but not constrained",
        "tests/unit/test_engineering.py::test_the_vertical_curves_are_a_constraint",
    ),
    _m(
        "curve-force-unrated",
        "rrvctl/tuning/engineering.py",
        '"curve_force": force / (settings.alignment_force_fraction * force_limit) - 1.0,',
        '"curve_force": force / (10.0 * force_limit) - 1.0,',
        "vertical curves: the peak force judged against ten times the rating",
        "tests/unit/test_engineering.py::test_the_vertical_curves_are_a_constraint",
    ),
    _m(
        "curve-carbody-unscaled",
        "rrvctl/tuning/engineering.py",
        '"curve_carbody": ratio / settings.alignment_carbody_ratio - 1.0,',
        '"curve_carbody": ratio - 1.1,',
        "vertical curves: the car-body limit fixed at 1.1 x passive, the setting ignored",
        "tests/unit/test_engineering.py::test_the_vertical_curves_are_a_constraint",
    ),
    _m(
        "curve-transient-sign",
        "rrvctl/alignment.py",
        "    y -= ((amp[seg] * table[grid.point_n]) @ r_s.T).real\n",
        "    y += ((amp[seg] * table[grid.point_n]) @ r_s.T).real\n",
        "vertical curves: the transient added to the quasi-static part with the wrong sign",
        "tests/unit/test_alignment.py::test_closed_form_peaks_are_the_time_stepped_ones",
    ),
    _m(
        "curve-radius-fixed",
        "rrvctl/alignment.py",
        "        return float(speed) ** 2 / self.vertical_acceleration\n",
        "        return 2000.0\n",
        "vertical curves: R = 2000 m at every speed, not the smallest the speed allows",
        "tests/unit/test_alignment.py::test_radius_scales_with_the_speed_and_the_hump_keeps_its_height",
    ),
    _m(
        "highpass-gene-ignored",
        "rrvctl/tuning/engineering.py",
        "        return self.problem.evaluate(*self.gains(x), self.highpass(x))\n",
        "        return self.problem.evaluate(*self.gains(x))\n",
        "engineering GA: the filter-corner gene searched but the sensors' corner evaluated",
        "tests/unit/test_engineering.py::test_the_filter_corner_is_the_seventh_gene",
    ),
    _m(
        "disk-margin-unconstrained",
        "rrvctl/tuning/engineering.py",
        '            violations["disk_margin"] = (disk_req - disk) / disk_req\n',
        '            violations["disk_margin"] = -1.0\n',
        "engineering GA: the simultaneous disk margin computed but not required",
        "tests/unit/test_engineering.py::test_the_disk_margin_is_a_constraint",
    ),
    _m(
        "staged-checks-unranked",
        "rrvctl/tuning/engineering.py",
        "    unreached = len(CHECK_STAGES) - 1 - failed_stage\n",
        "    unreached = 0\n",
        "engineering GA: a bare miss of an early check outranks a miss of the last check only",
        "tests/unit/test_engineering.py::test_a_candidate_that_passes_more_checks_ranks_better",
    ),
    _m(
        "bias-budget-unchecked-by-ga",
        "rrvctl/tuning/engineering.py",
        "        bias_on = s.bias_fraction is not None and s.accelerometer_bias > 0.0\n",
        "        bias_on = False\n",
        "engineering GA: a candidate whose accelerometer bias drives a steady force over the "
        "budget ranks as feasible",
        "tests/unit/test_engineering.py::test_sensor_bias_budget_fast_path_is_the_generic_one",
    ),
    _m(
        "design-band-stops-at-the-fit",
        "rrvctl/tuning/engineering.py",
        "    return RandomProfile.fra(4, seed=0, wavelength_min=DESIGN_WAVELENGTH_MIN)\n",
        "    return RandomProfile.fra(4, seed=0)\n",
        "engineering design: the comfort cost's track spectrum stops at the FRA fit's 1.524 m "
        "and cannot see where the loop amplifies",
        "tests/unit/test_engineering.py::"
        "test_cost_sees_the_band_down_to_half_a_metre_with_the_named_wb_set",
    ),
    _m(
        "bias-budget-unchecked-by-report",
        "rrvctl/tuning/engineering.py",
        '        checks["bias_force"] = bias["force_fraction_of_rating"] '
        "<= settings.bias_fraction\n",
        '        checks["bias_force"] = True\n',
        "loop report: a steady bias force over the budget passes",
        "tests/unit/test_engineering.py::test_sensor_bias_budget_fast_path_is_the_generic_one",
    ),
    _m(
        "margin-sign-for-size",
        "rrvctl/digital.py",
        "        pm, w_pm = abs(float(pm_arr[i])), float(wcs[i])\n",
        "        pm, w_pm = float(pm_arr[i]), float(wcs[i])\n",
        "margin requirements: a phase-lead crossover far from -1 fails on its sign",
        "tests/unit/test_real_actuator_studies.py::"
        "test_an_lqg_crossing_0db_with_phase_lead_meets_the_margins_by_their_size",
    ),
    _m(
        "fast-margin-sign-for-size",
        "rrvctl/tuning/engineering.py",
        "    np.minimum.at(pm, row, np.abs(np.remainder(ph, 360.0) - 180.0))\n",
        "    np.minimum.at(pm, row, np.remainder(ph, 360.0) - 180.0)\n",
        "GA margins: a phase-lead crossover far from -1 fails on its sign",
        "tests/unit/test_engineering.py::test_fast_margins_are_the_sizes_a_requirement_is_checked_on",
    ),
    _m(
        "refine-portfolio-first-member",
        "rrvctl/tuning/engineering.py",
        "    best = min(members, key=lambda m: m.cost)  # on a tie, the first\n",
        "    best = members[0]\n",
        "refinement portfolio: the first member kept whatever the others reach",
        "tests/unit/test_engineering.py::"
        "test_refine_portfolio_keeps_its_best_member_wherever_the_members_run",
    ),
    _m(
        "skyhook-structure-keeps-all-gains",
        "rrvctl/tuning/engineering.py",
        '        self.per_channel = 1 if problem.settings.structure == "skyhook" else 3\n',
        "        self.per_channel = 3\n",
        "the tuned skyhook baseline searches k_i and k_d too",
        "tests/unit/test_engineering.py::"
        "test_the_skyhook_structure_searches_k_p_alone_on_the_same_problem",
    ),
    _m(
        "noise-budget-dropped",
        "rrvctl/tuning/engineering.py",
        '            violations["noise_command"] = command / budget - 1.0\n',
        '            violations["noise_command"] = min(command / budget - 1.0, 0.0)\n',
        "engineering design: the command that the sensors' noise causes is not constrained",
        "tests/unit/test_engineering.py::test_the_sensor_noise_is_a_constraint",
    ),
    _m(
        "noise-covariance-one-doubling",
        "rrvctl/digital.py",
        "        if peak < 1e-18:\n",
        "        if True:\n",
        "the stationary covariance stops after one doubling (two terms of the sum)",
        "tests/unit/test_digital.py::test_stationary_covariance_against_closed_forms",
    ),
    _m(
        "lqg-track-model-gain",
        "rrvctl/baselines.py",
        "    b_t[n:, irr] = (1.0 - phi) * np.eye(n_t)\n",
        "    b_t[n:, irr] = np.eye(n_t)\n",
        "the LQG's track model is not a unit low-pass (its DC gain 1 / (1 - phi))",
        "tests/unit/test_lqg_tuning.py::test_the_track_model_is_a_unit_low_pass_ahead_of_the_plant",
    ),
    _m(
        "lqg-bias-states-zero-drift",
        "rrvctl/baselines.py",
        "    q_f[n:, n:] = drift**2 * np.eye(n_b)\n",
        "    q_f[n:, n:] = 0.0 * np.eye(n_b)\n",
        "the LQG's filter never learns an accelerometer offset (no drift of its bias states)",
        "tests/unit/test_lqg_tuning.py::"
        "test_bias_states_make_the_lqg_blind_to_a_constant_accelerometer_offset",
    ),
    _m(
        "lqg-genes-swapped",
        "rrvctl/tuning/lqg.py",
        '            recovery=g["recovery"],\n',
        '            recovery=g["track_noise"],\n',
        "the LQG's recovery gene reaches the design as the track noise",
        "tests/unit/test_lqg_tuning.py::test_the_genes_reach_the_lqg_design",
    ),
    _m(
        "bogie-acceleration-mass",
        "rrvctl/linear.py",
        "            cq=-k_l[[r], :].toarray().ravel() / m_r,\n",
        "            cq=-k_l[[r], :].toarray().ravel() / (1.1 * m_r),\n",
        "linear outputs: the bogie acceleration's stiffness row over 1.1 times its mass",
        "tests/unit/test_linear.py::test_bogie_acceleration_is_the_twice_differentiated_displacement",
    ),
    _m(
        "band-mean-square-shifted",
        "rrvctl/ridecost.py",
        '        band = np.searchsorted(edges, self.grid.freq_hz, side="right") - 1\n',
        '        band = np.searchsorted(edges, self.grid.freq_hz, side="right")\n',
        "ride cost: every point counted in the band above its own",
        "tests/unit/test_ridecost.py::test_band_mean_squares_of_a_one_pole_system_closed_form",
    ),
    # ---- stability, modes, metrics
    _m(
        "marginal-one-sided",
        "rrvctl/stability.py",
        "    on = np.abs(excess) <= tol\n",
        "    on = excess <= tol\n",
        "every damped pole classified marginal",
        STABILITY,
    ),
    _m(
        "damping-ratio-sign",
        "rrvctl/modal.py",
        "damping_ratio=float(-lam.real / magnitude) if magnitude > 0 else 1.0,",
        "damping_ratio=float(lam.real / magnitude) if magnitude > 0 else 1.0,",
        "damping ratio with the wrong sign",
        MODAL,
    ),
    _m(
        "settling-last-exit",
        "rrvctl/metrics.py",
        "    k = int(outside[-1])\n",
        "    k = int(outside[0])\n",
        "settling time at the first exit from the band, not the last",
        METRICS,
    ),
    # ---- the engineering design: checks a mutation search found untested
    _m(
        "noise-screen-one-sigma",
        "rrvctl/tuning/engineering.py",
        "command = 3.0 * float(np.max(self.noise_command_estimate(k)))",
        "command = float(np.max(self.noise_command_estimate(k)))",
        "noise screen: compares a one-sigma estimate with a three-sigma budget",
        "tests/unit/test_engineering.py::test_the_sensor_noise_is_a_constraint",
    ),
    _m(
        "phase-guard-subtracted",
        "rrvctl/tuning/engineering.py",
        "pm_req = s.phase_margin_deg + s.margin_guard_deg",
        "pm_req = s.phase_margin_deg - s.margin_guard_deg",
        "engineering GA: the phase-margin guard taken off the requirement (44 deg, not 46)",
        "tests/unit/test_engineering.py::test_violations_are_the_closed_forms_of_the_evaluation",
    ),
    _m(
        "quasi-static-stroke-over-force-limit",
        "rrvctl/tuning/engineering.py",
        "stroke_quasi_static=float(np.max(stroke_qs)) / self.stroke_limit - 1.0,",
        "stroke_quasi_static=float(np.max(stroke_qs)) / self.force_limit - 1.0,",
        "engineering GA: the quasi-static stroke divided by the force rating (it can never bind)",
        "tests/unit/test_engineering.py::test_violations_are_the_closed_forms_of_the_evaluation",
    ),
    _m(
        "tolerance-margins-at-nominal-level",
        "rrvctl/tuning/engineering.py",
        "gm_tol = s.tolerance_gain_margin_db + s.margin_guard_db",
        "gm_tol = s.gain_margin_db + s.margin_guard_db",
        "engineering GA: the tolerance set held to the nominal 6 dB, not its own 4 dB",
        "tests/unit/test_engineering.py::test_the_tolerance_grid_is_a_constraint",
    ),
    _m(
        "tolerance-stability-farthest-first",
        "rrvctl/tuning/engineering.py",
        "closest = sorted(nearest, key=nearest.__getitem__, reverse=True)",
        "closest = sorted(nearest, key=nearest.__getitem__)",
        "engineering GA: the stability checked on the tolerance points farthest from their margins",
        "tests/unit/test_engineering.py::test_the_tolerance_points_nearest_their_margins_are_checked_for_stability",
    ),
    _m(
        "tolerance-stability-unchecked",
        "rrvctl/tuning/engineering.py",
        "TOLERANCE_STABILITY_CHECKS = 4",
        "TOLERANCE_STABILITY_CHECKS = 0",
        "engineering GA: no tolerance point's closed loop checked for stability",
        "tests/unit/test_engineering.py::test_the_tolerance_points_nearest_their_margins_are_checked_for_stability",
    ),
    _m(
        "unstable-cost-nominal-radius",
        "rrvctl/tuning/engineering.py",
        "UNSTABLE + 1e3 * (worst - 1.0), scaled_margins,",
        "UNSTABLE + 1e3 * (radius - 1.0), scaled_margins,",
        "engineering GA: an unstable design costed by the nominal radius, not the worst car body's",
        "tests/unit/test_engineering.py::test_an_unstable_off_nominal_car_body_costs_by_the_worst_radius",
    ),
    _m(
        "refine-stops-at-a-tenth-of-a-decade",
        "rrvctl/tuning/engineering.py",
        "while count[0] < max_evaluations and size > 1e-2:",
        "while count[0] < max_evaluations and size > 1e-1:",
        "refinement: restarts stop at a simplex ten times too coarse",
        "tests/unit/test_engineering.py::test_refine_halves_its_simplex_until_a_hundredth_of_a_decade",
    ),
    _m(
        "joint-runs-same-seed",
        "rrvctl/tuning/engineering.py",
        "seed=_run_seed(seed, k), map=mapper,",
        "seed=_run_seed(seed, 0), map=mapper,",
        "engineering GA: every one of several GA runs on the same seed",
        "tests/unit/test_engineering.py::test_both_channels_are_tuned_together_and_refined",
    ),
    _m(
        "joint-keeps-worst-run",
        "rrvctl/tuning/engineering.py",
        "if best is None or cost_k < best[1]:",
        "if best is None or cost_k > best[1]:",
        "engineering GA: the worst of several GA runs becomes the design",
        "tests/unit/test_engineering.py::test_both_channels_are_tuned_together_and_refined",
    ),
    _m(
        "curve-stroke-fraction-dropped",
        "rrvctl/tuning/engineering.py",
        '"curve_stroke": stroke / (settings.alignment_stroke_fraction * stroke_limit) - 1.0,',
        '"curve_stroke": stroke / stroke_limit - 1.0,',
        "vertical curves: the stroke held to the whole limit, not its 80 %",
        "tests/unit/test_engineering.py::test_the_vertical_curves_are_a_constraint",
    ),
    _m(
        "passive-reference-is-the-design-plant",
        "rrvctl/tuning/engineering.py",
        "        ref = passive or plant\n        rows",
        "        ref = plant\n        rows",
        "engineering GA: comfort against the plant with softened dampers, not the passive vehicle",
        "tests/unit/test_engineering.py"
        "::test_the_passive_reference_is_the_passive_vehicle_with_a_softened_damper",
    ),
    _m(
        "bound-distance-lower-sign",
        "rrvctl/tuning/engineering.py",
        'out[name] = {"to_lower": lg - math.log10(lo),',
        'out[name] = {"to_lower": math.log10(lo) - lg,',
        "a gain's distance to its lower bound with the wrong sign",
        "tests/unit/test_engineering.py::test_bound_proximity_is_decades_to_each_bound",
    ),
    _m(
        "other-loop-closed-positive",
        "rrvctl/tuning/engineering.py",
        "/ (1.0 - g[..., i, i])))",
        "/ (1.0 + g[..., i, i])))",
        "engineering GA's margins: the other channel's loop closed in positive feedback",
        "tests/unit/test_engineering.py::test_fast_margins_of_cross_coupled_channels_are_the_exact_ones",
    ),
    # ---- the GA studies
    _m(
        "crossover-jobs-transposed",
        "rrvctl/tuning/studies.py",
        "setup.problem(channel, held), [(f, s) for f in fraction_list for s in seed_list]",
        "setup.problem(channel, held), [(f, s) for s in seed_list for f in fraction_list]",
        "crossover study: `runs[i][j]` labelled with the wrong fraction and seed (jobs transposed)",
        "tests/unit/test_studies.py::test_crossover_study_shapes_and_json",
    ),
    _m(
        "pareto-force-front-twice",
        "rrvctl/tuning/studies.py",
        'np.max(np.abs(out[_ROWS["actuator.rear"]])),',
        'np.max(np.abs(out[_ROWS["actuator.front"]])),',
        "Pareto effort: the rear actuator force ignored (front counted twice)",
        "tests/unit/test_studies.py"
        "::test_pareto_front_u2_objectives_are_peak_pitch_and_both_forces",
    ),
    _m(
        "pitch-comfort-is-bounce",
        "rrvctl/tuning/studies.py",
        'COMFORT_SIGNALS = {"u1": "carbody.acc_z", "u2": "carbody.acc_pitch"}',
        'COMFORT_SIGNALS = {"u1": "carbody.acc_z", "u2": "carbody.acc_z"}',
        "Pareto comfort of u2: bounce acceleration instead of pitch acceleration",
        "tests/unit/test_studies.py"
        "::test_pareto_front_u2_objectives_are_peak_pitch_and_both_forces",
    ),
    _m(
        "pareto-seed-dropped",
        "rrvctl/tuning/studies.py",
        "seed=seed,",
        "seed=0,",
        "Pareto front: NSGA-II always run with seed 0, whatever seed is requested",
        "tests/unit/test_studies.py::test_pareto_front_is_nsga2_with_the_requested_seed",
    ),
    _m(
        "seed-study-u2-without-u1",
        "rrvctl/tuning/studies.py",
        'setup.runs(setup.problem("u2", run.gains), [(fractions["u2"], seed)])[0]',
        'setup.runs(setup.problem("u2", None), [(fractions["u2"], seed)])[0]',
        "seed study (sequential): u2 tuned without its seed's u1 gains held",
        "tests/unit/test_studies.py::test_seed_study_tunes_u2_with_the_seeds_own_u1_gains_held",
        "tests/unit/test_studies.py::test_studies_repeat_the_runs_of_tune",
    ),
    _m(
        "fractions-exclude-zero",
        "rrvctl/tuning/studies.py",
        "if not ok or not 0.0 <= float(value) <= 1.0:",
        "if not ok or not 0.0 < float(value) <= 1.0:",
        "crossover fraction 0 (in Fig. 10's DEFAULT_FRACTIONS) rejected",
        "tests/unit/test_studies.py::test_crossover_study_accepts_fig10_fractions_zero_included",
    ),
    _m(
        "parallel-seed-study-u2-at-u1-fraction",
        "rrvctl/tuning/studies.py",
        'u2 = setup.runs(setup.problem("u2", None), [(fractions["u2"], s) for s in seed_list])',
        'u2 = setup.runs(setup.problem("u2", None), [(fractions["u1"], s) for s in seed_list])',
        "seed study (sequential=False): u2 runs at u1's crossover fraction",
        "tests/unit/test_studies.py::test_seed_study_not_sequential_runs_u2_at_its_own_fraction",
    ),
    # ---- the report's studies
    _m(
        "channel-cost-signed-integral-added",
        "rrvctl/reproduce/studies/_control.py",
        "return max_overshoot(y) - float(np.trapezoid(y, result.time))",
        "return max_overshoot(y) + float(np.trapezoid(y, result.time))",
        "studies: Eq. (11) signed integral of y instead of the error e = -y",
        "tests/unit/test_reproduce_control.py"
        "::test_channel_cost_with_the_signed_integral_counts_the_error_e_minus_y",
    ),
    _m(
        "pole-frequency-over-pi",
        "rrvctl/reproduce/studies/_control.py",
        '"freq_hz": float(magnitude / (2 * np.pi)),',
        '"freq_hz": float(magnitude / np.pi),',
        "studies: pole frequency converted from rad/s with pi instead of 2 pi",
        "tests/unit/test_reproduce_control.py"
        "::test_pole_data_is_the_natural_frequency_in_hz_and_the_damping_ratio",
    ),
    _m(
        "pole-damping-sign",
        "rrvctl/reproduce/studies/_control.py",
        "float(-p.real / magnitude) if magnitude > 0",
        "float(p.real / magnitude) if magnitude > 0",
        "studies: damping ratio of a pole with the wrong sign",
        "tests/unit/test_reproduce_control.py"
        "::test_pole_data_is_the_natural_frequency_in_hz_and_the_damping_ratio",
    ),
    _m(
        "unstable-pole-largest-abs-real",
        "rrvctl/reproduce/studies/_control.py",
        "int(np.argmax(upper.real))",
        "int(np.argmax(np.abs(upper.real)))",
        "studies: the most damped pole reported as the worst (unstable) one",
        "tests/unit/test_reproduce_control.py"
        "::test_the_unstable_pole_is_the_one_of_largest_real_part_not_largest_magnitude",
    ),
    _m(
        "curve-gap-signed-peak",
        "rrvctl/reproduce/studies/_control.py",
        "scale = float(np.max(np.abs(lin)))",
        "scale = float(np.max(lin))",
        "studies: linear/nonlinear curve gap relative to the signed peak, not its magnitude",
        "tests/unit/test_reproduce_control.py"
        "::test_curve_gap_is_relative_to_the_peak_magnitude_of_a_negative_curve",
    ),
    _m(
        "peak-stroke-front-twice",
        "rrvctl/reproduce/studies/_control.py",
        'max(result.peak["secondary1.stroke"], result.peak["secondary2.stroke"])',
        'max(result.peak["secondary1.stroke"], result.peak["secondary1.stroke"])',
        "studies: peak secondary stroke ignores the rear suspension",
        "tests/unit/test_reproduce_control.py::test_peak_stroke_and_force_take_the_larger_end",
    ),
    _m(
        "lost-time-on-linear",
        "rrvctl/reproduce/studies/_control.py",
        'if result.provenance["contact"] == "nonlinear" else 0.0',
        'if result.provenance["contact"] == "linear" else 0.0',
        "studies: contact loss counted on the linear contact instead of the nonlinear one",
        "tests/unit/test_reproduce_control.py::test_lost_time_counts_the_nonlinear_contact_only",
    ),
    _m(
        "wheelbase-first-axle-pair",
        "rrvctl/reproduce/studies/_control.py",
        "return float(x[0] - x[-1])",
        "return float(x[0] - x[1])",
        "studies: one bogie's axle spacing used as the leading-to-trailing wheelbase",
        "tests/unit/test_reproduce_control.py"
        "::test_the_wheelbase_is_the_length_over_the_outer_wheels",
    ),
    _m(
        "natural-frequency-is-the-damped",
        "rrvctl/reproduce/studies/closed_loop_poles.py",
        'abs(p) / (2 * np.pi) if what == "natural frequency" else -p.real / abs(p)',
        'p.imag / (2 * np.pi) if what == "natural frequency" else -p.real / abs(p)',
        "closed-loop poles: the damped frequency reported as the natural frequency",
        "tests/unit/test_reproduce_control.py"
        "::test_closed_loop_poles_study_judges_the_sampled_loop_too",
    ),
    _m(
        "gap-words-percent-as-fraction",
        "rrvctl/reproduce/studies/_common.py",
        'else f"within {100 * gap:.2g} %"',
        'else f"within {gap:.2g} %"',
        "studies: a relative curve gap printed as per cent without the factor 100",
        "tests/unit/test_reproduce_studies.py::test_gap_words_give_the_gap_in_per_cent_of_the_peak",
    ),
    _m(
        "converged-forward-scan",
        "rrvctl/reproduce/studies/fig3_sleepers.py",
        "zip(reversed(counts), reversed(deviations), strict=True)",
        "zip(counts, deviations, strict=True)",
        "Fig. 3: the converged sleeper count scanned from the smallest N",
        "tests/unit/test_reproduce_studies.py"
        "::test_the_sleeper_count_converges_where_every_larger_count_is_within_tolerance",
    ),
    _m(
        "dominant-period-signed-spectrum",
        "rrvctl/reproduce/studies/fig6_7_wheel_flat.py",
        "spectrum = np.abs(np.fft.rfft(seg, n_fft))",
        "spectrum = np.fft.rfft(seg, n_fft).real",
        "Figs. 6-7: the period from the real part of the spectrum, not its magnitude",
        "tests/unit/test_reproduce_studies.py"
        "::test_the_dominant_period_is_that_of_the_largest_spectral_magnitude",
    ),
    _m(
        "others-lost-includes-flat-wheel",
        "rrvctl/reproduce/studies/fig6_7_wheel_flat.py",
        '"others_lost": float(sum(run.contact_loss_s[1:])),',
        '"others_lost": float(sum(run.contact_loss_s)),',
        "Figs. 6-7: the flat wheel's contact loss counted among the other wheels'",
        "tests/unit/test_reproduce_studies.py"
        "::test_wheel_flat_compute_is_newton_and_clark_without_plots",
    ),
    _m(
        "ringing-over-the-whole-band",
        "rrvctl/reproduce/studies/fig6_7_wheel_flat.py",
        "1.0 / _dominant_period(force, impact, FLAT_DT, (300.0, 3000.0))",
        "1.0 / _dominant_period(force, impact, FLAT_DT, (20.0, 3000.0))",
        "Figs. 6-7: the ringing taken over the period's band (20 Hz up), not the kHz one",
        "tests/unit/test_reproduce_studies.py"
        "::test_wheel_flat_compute_is_newton_and_clark_without_plots",
    ),
    _m(
        "ringing-is-the-period",
        "rrvctl/reproduce/studies/fig6_7_wheel_flat.py",
        '"ringing": 1.0 / _dominant_period(',
        '"ringing": _dominant_period(',
        "Figs. 6-7: the ringing reported as a period [s] instead of a frequency [Hz]",
        "tests/unit/test_reproduce_studies.py"
        "::test_wheel_flat_compute_is_newton_and_clark_without_plots",
    ),
    # ---- excitation: spectra constants, random synthesis, limits, records, length scales
    _m(
        "fra-class3-digits",
        "rrvctl/excitation.py",
        "3: 0.6816,",
        "3: 0.6186,",
        "FRA class 3 A_v digits transposed (0.6186 for 0.6816)",
        f"{EXCITATION}::test_fra_spectrum_of_every_class_is_the_published_one",
    ),
    _m(
        "fra-class5-digits",
        "rrvctl/excitation.py",
        "5: 0.2095,",
        "5: 0.2059,",
        "FRA class 5 A_v digits transposed (0.2059 for 0.2095)",
        f"{EXCITATION}::test_fra_spectrum_of_every_class_is_the_published_one",
    ),
    _m(
        "random-first-bin-not-clipped",
        "rrvctl/excitation.py",
        "        lo[0] = w_lo\n",
        "",
        "the first harmonic's bin not extended down to a band edge below it",
        f"{EXCITATION}::test_the_first_harmonic_carries_the_band_below_it",
    ),
    _m(
        "random-step-n-minus-1",
        "rrvctl/excitation.py",
        "return (self.omega_max - self.omega_min) / self.n_components",
        "return (self.omega_max - self.omega_min) / (self.n_components - 1)",
        "the random profile's frequency spacing over n_components - 1 intervals",
        f"{EXCITATION}::test_period_is_n_components_over_the_band_in_cycles_per_metre",
    ),
    _m(
        "n-components-upper-strict",
        "rrvctl/excitation.py",
        "if not 16 <= n <= 65536:",
        "if not 16 <= n < 65536:",
        "65536 components rejected (the documented range's top excluded)",
        f"{EXCITATION}::test_n_components_bounds_16_and_65536_are_allowed",
    ),
    _m(
        "irregularity-bound-strict",
        "rrvctl/excitation.py",
        "if name in _AMPLITUDES and value > MAX_IRREGULARITY:",
        "if name in _AMPLITUDES and value >= MAX_IRREGULARITY:",
        "a 0.1 m depth, height or amplitude rejected (the limit made strict)",
        f"{EXCITATION}::test_irregularity_limit_is_0_1_m_inclusive",
    ),
    _m(
        "irregularity-bound-amplitude-unchecked",
        "rrvctl/excitation.py",
        '_AMPLITUDES = ("depth", "height", "amplitude")',
        '_AMPLITUDES = ("depth", "height")',
        "a sine's amplitude not limited to 0.1 m",
        f"{EXCITATION}::test_irregularity_limit_is_0_1_m_inclusive",
    ),
    _m(
        "flat-chord-bound-inclusive",
        "rrvctl/excitation.py",
        "if self.length >= 2.0 * self.wheel_radius:",
        "if self.length > 2.0 * self.wheel_radius:",
        "a flat as long as the wheel's diameter accepted",
        f"{EXCITATION}::test_flat_chord_must_be_shorter_than_the_wheel_diameter",
    ),
    _m(
        "measured-holds-last-value",
        "rrvctl/excitation.py",
        "np.interp(s, self.distance, self.height, left=0.0, right=0.0)",
        "np.interp(s, self.distance, self.height, left=0.0)",
        "measured profile holds its last height beyond the record",
        f"{EXCITATION}::test_measured_profile_is_zero_outside_a_record_that_ends_off_zero",
    ),
    _m(
        "measured-holds-first-value",
        "rrvctl/excitation.py",
        "np.interp(s, self.distance, self.height, left=0.0, right=0.0)",
        "np.interp(s, self.distance, self.height, right=0.0)",
        "measured profile holds its first height before the record",
        f"{EXCITATION}::test_measured_profile_is_zero_outside_a_record_that_ends_off_zero",
    ),
    _m(
        "measured-shortest-mean",
        "rrvctl/excitation.py",
        "return 4.0 * float(np.min(np.diff(self.distance)))",
        "return 4.0 * float(np.mean(np.diff(self.distance)))",
        "a measured record's length scale from its mean sample spacing, not the smallest",
        f"{EXCITATION}::test_measured_profile_length_scale_is_four_of_its_smallest_spacings",
    ),
    _m(
        "csv-header-any",
        "rrvctl/excitation.py",
        "if header_allowed and all(v is None for v in values):",
        "if header_allowed and any(v is None for v in values):",
        "a first line with one non-number taken for a header",
        f"{EXCITATION}::test_csv_first_line_with_a_number_is_data_not_a_header",
    ),
    _m(
        "hump-shortest-crest",
        "rrvctl/excitation.py",
        '        """The sag\'s length [m]."""\n        return self.arc_length',
        '        """The sag\'s length [m]."""\n        return 2.0 * self.arc_length',
        "hump length scale from the crest (2L), not the sag",
        f"{EXCITATION}::test_vertical_curve_length_scales_are_the_sag_and_the_curve",
    ),
    _m(
        "grade-shortest-half",
        "rrvctl/excitation.py",
        "        return self.change * self.radius\n",
        "        return 0.5 * self.change * self.radius\n",
        "the grade change's length scale half its curve (change R / 2)",
        f"{EXCITATION}::test_vertical_curve_length_scales_are_the_sag_and_the_curve",
    ),
    _m(
        "alignment-bound-strict",
        "rrvctl/excitation.py",
        "        if value > limit:\n",
        "        if value >= limit:\n",
        "a 0.5 m hump or a 0.1 grade change rejected (the limit made strict)",
        f"{EXCITATION}::test_alignment_limits_are_inclusive",
    ),
    _m(
        "window-source-node-one-short",
        "rrvctl/simulate/core.py",
        "                    ahead = j + p\n",
        "                    ahead = j + p - 1\n",
        "track window: each rail node takes the state of the node one element short of a bay ahead",
        "tests/validation/test_moving_vehicle.py::test_track_window_is_the_long_track",
    ),
    _m(
        "window-wheels-moved-forward",
        "rrvctl/simulate/core.py",
        "        self.x0 -= self.spacing",
        "        self.x0 += self.spacing",
        "track window: the wheels' start positions moved a bay forward instead of back",
        "tests/validation/test_moving_vehicle.py::test_track_window_is_the_long_track",
    ),
    _m(
        "window-velocities-not-shifted",
        "rrvctl/simulate/core.py",
        "        v[:] = np.where(fresh, 0.0, v[src])",
        "        v[:] = np.where(fresh, 0.0, v)",
        "track window: the velocities left where they were when the displacements move a bay back",
        "tests/validation/test_moving_vehicle.py::test_track_window_is_the_long_track",
    ),
    _m(
        "window-accelerations-not-shifted",
        "rrvctl/simulate/core.py",
        "        a[:] = np.where(fresh, 0.0, a[src])",
        "        a[:] = np.where(fresh, 0.0, a)",
        "track window: the accelerations left in place when the displacements move a bay back",
        "tests/validation/test_moving_vehicle.py"
        "::test_moving_frame_converges_at_second_order_in_the_time_step[window]",
    ),
    _m(
        "window-static-displacement-twice",
        "rrvctl/simulate/core.py",
        "        y[:] = np.where(fresh, 0.0, total[src]) - self.q0",
        "        y[:] = np.where(fresh, 0.0, total[src])",
        "track window: the moved states keep their total displacement as the increment",
        "tests/validation/test_moving_vehicle.py::test_track_window_is_the_long_track",
    ),
    _m(
        "window-ballast-not-shifted",
        "rrvctl/simulate/core.py",
        "        for group in (matrices.sleeper_dofs, matrices.ballast_dofs):",
        "        for group in (matrices.sleeper_dofs,):",
        "track window: the ballast masses not moved back with the rail and sleepers",
        "tests/validation/test_moving_vehicle.py::test_track_window_is_the_long_track",
    ),
    _m(
        "window-rail-rotations-not-shifted",
        "rrvctl/simulate/core.py",
        "            for c in range(2):",
        "            for c in range(1):",
        "track window: the rail's rotations not moved back with its displacements",
        "tests/validation/test_moving_vehicle.py::test_track_window_is_the_long_track",
    ),
    # ---- the command line's shared plumbing: option types, option names, gains, logging
    _m(
        "int-range-upper-bound-open",
        "rrvctl/cli/_options.py",
        'if high is not None and value > high:\n            reason = f" ({why})"',
        'if high is not None and value >= high:\n            reason = f" ({why})"',
        "CLI integer options: the upper end of the range refused (--seed 2**63-1, --n 100000)",
        "tests/unit/test_cli_parser.py::test_integer_options_accept_both_ends_of_their_range",
    ),
    _m(
        "sensor-noise-three-levels",
        "rrvctl/cli/_options.py",
        "if len(items) != 2 or not all(items):",
        "if len(items) < 2 or not all(items):",
        "CLI --sensor-noise: a third level accepted and silently dropped",
        "tests/unit/test_cli_parser.py::test_sensor_noise_takes_exactly_two_levels",
    ),
    _m(
        "rigid-track-accepts-track-preset",
        "rrvctl/cli/_options.py",
        '(("sleepers", "sleepers"), ("track-preset", "track_preset"))',
        '(("sleepers", "sleepers"),)',
        "CLI --track rigid: a --track-preset accepted and ignored",
        "tests/unit/test_cli_parser.py::test_rigid_track_refuses_the_options_of_the_elastic_track",
    ),
    _m(
        "option-names-replace-bare-words",
        "rrvctl/cli/_options.py",
        'message = message.replace(f"`{name}`", f"`{option}`")',
        "message = message.replace(name, option)",
        "CLI refusals: a parameter's name replaced by its option anywhere in the message, not "
        "only where quoted (zhai2004_ballasted_--track-preset)",
        "tests/unit/test_cli_parser.py"
        "::test_a_refusal_names_the_option_and_keeps_the_rest_of_the_message",
    ),
    _m(
        "sleepers-named-when-not-given",
        "rrvctl/cli/_options.py",
        '{"track.n_sleepers": "--sleepers"} if sleepers is not None else {}',
        '{"track.n_sleepers": "--sleepers"}',
        "CLI: a track file's n_sleepers refused as `--sleepers`, an option not given",
        "tests/unit/test_cli_parser.py"
        "::test_a_sleeper_count_from_a_track_file_is_named_as_the_files_key",
    ),
    _m(
        "gains-file-ki-kd-swapped",
        "rrvctl/cli/_control.py",
        'for k in ("kp", "ki", "kd"))',
        'for k in ("kp", "kd", "ki"))',
        "CLI --gains: a channel's ki and kd read into each other's place",
        "tests/unit/test_cli_package.py"
        "::test_a_gains_file_sets_kp_ki_kd_of_its_channels_and_zero_of_a_missing_one",
    ),
    _m(
        "gains-file-u2-from-u1",
        "rrvctl/cli/_control.py",
        'gains.get("u2", zero),',
        'gains.get("u1", zero),',
        "CLI --gains: the pitch PID given the u1 (bounce) gains",
        "tests/unit/test_cli_package.py"
        "::test_a_gains_file_sets_kp_ki_kd_of_its_channels_and_zero_of_a_missing_one",
    ),
    _m(
        "progress-log-level-left",
        "rrvctl/cli/_output.py",
        "            logger.setLevel(level)\n",
        "            pass\n",
        "CLI progress log: rrvctl's logger left at INFO after the command",
        "tests/unit/test_cli_package.py::test_a_run_leaves_the_loggers_as_it_found_them",
    ),
    _m(
        "gains-provenance-warning-dropped",
        "rrvctl/cli/_control.py",
        '    if warning:\n        _note(args, warning, kind="warning")',
        "    pass",
        "CLI --gains --force: gains for another preset applied without the warning",
        "tests/unit/test_cli_package.py"
        "::test_gains_for_another_preset_are_refused_and_with_force_warned_on_stderr",
    ),
    # ---- metrics, the paper's tuning and the frequency helpers: checks a mutation search found
    _m(
        "settle-edge-by-next-sample",
        "rrvctl/metrics.py",
        "edge = width if e[k] > 0.0 else -width",
        "edge = width if e[k + 1] > 0.0 else -width",
        "settling time: the band edge taken from the sign of the first sample back inside",
        "tests/unit/test_metrics.py::test_settling_time_crossing_when_the_next_sample_is_across_zero",
    ),
    _m(
        "settle-interp-abs",
        "rrvctl/metrics.py",
        "s = (e[k] - edge) / (e[k] - e[k + 1])",
        "s = (abs(e[k]) - width) / (abs(e[k]) - abs(e[k + 1]))",
        "settling time: the crossing interpolated on |e| (wrong if the next sample is across zero)",
        "tests/unit/test_metrics.py::test_settling_time_crossing_when_the_next_sample_is_across_zero",
    ),
    _m(
        "itae-without-time-weight",
        "rrvctl/metrics.py",
        "_trapezoid((t_arr - t_arr[0]) * np.abs(e_arr), t_arr)",
        "_trapezoid(np.abs(e_arr), t_arr)",
        "ITAE without its time weight (the IAE)",
        "tests/unit/test_metrics.py::test_itae_of_a_constant_magnitude_error_is_half_t_squared",
    ),
    _m(
        "metrics-number-accepts-bool",
        "rrvctl/metrics.py",
        "    if isinstance(value, bool) or not isinstance(",
        "    if not isinstance(",
        "metrics: a bool accepted as a number (band, reference, passive/active)",
        "tests/unit/test_metrics.py::test_numbers_refuse_booleans",
    ),
    _m(
        "rec-phase-radians",
        "rrvctl/frequency.py",
        "np.degrees(np.angle(self.receptance))",
        "np.angle(self.receptance)",
        "receptance JSON phase in radians, not degrees",
        "tests/unit/test_frequency.py::test_receptance_magnitude_and_phase_of_hand_values",
    ),
    _m(
        "rec-magnitude-real",
        "rrvctl/frequency.py",
        "return np.abs(self.receptance)",
        "return np.abs(self.receptance.real)",
        "receptance magnitude is |Re H|, not |H|",
        "tests/unit/test_frequency.py::test_receptance_magnitude_and_phase_of_hand_values",
    ),
    _m(
        "rec-damping-sign",
        "rrvctl/frequency.py",
        "k - w * w * m + 1j * w * c",
        "k - w * w * m - 1j * w * c",
        "receptance: the track damping with the wrong sign (an active track; |H| unchanged)",
        "tests/unit/test_frequency.py::test_receptance_of_the_damped_track_lags_the_force",
    ),
    _m(
        "refined-peak-smallest-first",
        "rrvctl/frequency.py",
        "np.argsort(mag[local])[::-1][:candidates]",
        "np.argsort(mag[local])[:candidates]",
        "refined peak: the smallest local maxima of the grid refined first",
        "tests/unit/test_frequency.py::test_refined_peak_with_one_candidate_refines_the_largest",
    ),
    _m(
        "refined-peak-zoom-right-only",
        "rrvctl/frequency.py",
        "a, b = f[max(i - 1, inside[0])], f[min(i + 1, inside[-1])]",
        "a, b = f[i], f[min(i + 1, inside[-1])]",
        "refined peak: the first zoom spans the largest grid point and its right neighbour only",
        "tests/unit/test_frequency.py::test_refined_peak_between_grid_points_on_either_side",
    ),
    _m(
        "refined-peak-zoom-below-band",
        "rrvctl/frequency.py",
        "f[max(i - 1, inside[0])]",
        "f[max(i - 1, 0)]",
        "refined peak: the zoom reaches below the band",
        "tests/unit/test_frequency.py::test_refined_peak_of_a_band_above_the_resonance_is_its_lowest_grid_point",
    ),
    _m(
        "refined-peak-first-point-never-local",
        "rrvctl/frequency.py",
        "left = np.concatenate(([True], m[1:] >= m[:-1]))",
        "left = np.concatenate(([False], m[1:] >= m[:-1]))",
        "refined peak: the band's first grid point never a local maximum",
        "tests/unit/test_frequency.py::test_refined_peak_of_a_band_above_the_resonance_is_its_lowest_grid_point",
    ),
    _m(
        "tune-settling-bands-swapped",
        "rrvctl/tuning/tune.py",
        'SETTLING_BANDS = {"carbody.acc_z": 0.02, "carbody.acc_pitch": 0.002}',
        'SETTLING_BANDS = {"carbody.acc_z": 0.002, "carbody.acc_pitch": 0.02}',
        "paper settling bands swapped between the vertical and the pitch accelerations",
        "tests/unit/test_tuning.py::test_passive_active_measures_of_hand_made_runs",
    ),
    _m(
        "tune-reduction-args-swapped",
        "rrvctl/tuning/tune.py",
        "percent_reduction(self.passive.peak[name], self.active.peak[name])",
        "percent_reduction(self.active.peak[name], self.passive.peak[name])",
        "peak reduction with passive and active swapped",
        "tests/unit/test_tuning.py::test_passive_active_measures_of_hand_made_runs",
    ),
    _m(
        "tune-actuator-peak-front-rear",
        "rrvctl/tuning/tune.py",
        '"front": self.active.peak["actuator.front"]',
        '"front": self.active.peak["actuator.rear"]',
        "the front actuator's force peak reported from the rear actuator",
        "tests/unit/test_tuning.py::test_passive_active_measures_of_hand_made_runs",
    ),
    _m(
        "tune-contact-loss-of-the-linear-run",
        "rrvctl/tuning/tune.py",
        'if self.active.provenance.get("contact") == "nonlinear"',
        'if self.active.provenance.get("contact") != "nonlinear"',
        "contact losses reported for the linear contact and not the nonlinear",
        "tests/unit/test_tuning.py::test_passive_active_measures_of_hand_made_runs",
    ),
    _m(
        "tune-active-settling-from-passive",
        "rrvctl/tuning/tune.py",
        "settling_time(getattr(self, run).time, getattr(self, run)[name], band)",
        "settling_time(self.passive.time, self.passive[name], band)",
        "the active run's settling times taken from the passive run",
        "tests/unit/test_tuning.py::test_passive_active_measures_of_hand_made_runs",
    ),
    _m(
        "tune-active-peaks-from-passive",
        "rrvctl/tuning/tune.py",
        "run: {name: getattr(self, run).peak[name] for name in ACC_SIGNALS}",
        "run: {name: self.passive.peak[name] for name in ACC_SIGNALS}",
        "the active run's peaks taken from the passive run",
        "tests/unit/test_tuning.py::test_passive_active_measures_of_hand_made_runs",
    ),
    _m(
        "tune-fixed-u1-not-held",
        "rrvctl/tuning/tune.py",
        "held = found.get(other) if (settings.sequential or other in (fixed or {})) else None",
        "held = found.get(other) if settings.sequential else None",
        "not sequential: the fixed u1 gains not held while u2 is tuned",
        "tests/unit/test_tuning.py::test_the_tuned_controller_holds_the_fixed_gains_not_sequential",
    ),
    _m(
        "tune-problem-integral-dropped",
        "rrvctl/tuning/tune.py",
        "        integral=settings.integral,\n",
        '        integral="absolute",\n',
        "the GA problem ignores the settings' integral form (always int |e| dt)",
        "tests/unit/test_tuning.py::test_build_problem_carries_the_settings",
    ),
    _m(
        "tune-problem-force-limit-dropped",
        "rrvctl/tuning/tune.py",
        "        force_limit=settings.force_limit,\n        penalty",
        "        force_limit=None,\n        penalty",
        "the GA problem ignores the settings' force limit",
        "tests/unit/test_tuning.py::test_build_problem_carries_the_settings",
    ),
    _m(
        "tune-problem-derivative-filter-dropped",
        "rrvctl/tuning/tune.py",
        "        derivative_time_constant=settings.derivative_time_constant,\n",
        "",
        "the GA problem ignores the settings' derivative filter time constant",
        "tests/unit/test_tuning.py::test_build_problem_carries_the_settings",
    ),
    _m(
        "tune-controller-channels-swapped",
        "rrvctl/tuning/tune.py",
        'bounce=PID(found.get("u1", zero), derivative_time_constant=tau),\n'
        '        pitch=PID(found.get("u2", zero)',
        'bounce=PID(found.get("u2", zero), derivative_time_constant=tau),\n'
        '        pitch=PID(found.get("u1", zero)',
        "the tuned controller puts the u1 gains on pitch and the u2 gains on bounce",
        "tests/unit/test_tuning.py::test_the_tuned_controller_holds_the_fixed_gains_not_sequential",
    ),
    _m(
        "tune-controller-force-limit-dropped",
        "rrvctl/tuning/tune.py",
        "        force_limit=settings.force_limit,\n    )\n    poles",
        "    )\n    poles",
        "the tuned controller loses the settings' force limit",
        "tests/unit/test_tuning.py::test_the_tuned_controller_holds_the_fixed_gains_not_sequential",
    ),
    _m(
        "tune-pole-freq-rad-per-s",
        "rrvctl/tuning/tune.py",
        '"freq_hz": abs(p) / (2 * np.pi),',
        '"freq_hz": abs(p),',
        "closed-loop pole table: freq_hz in rad/s",
        "tests/unit/test_tuning.py::test_pole_table_is_in_hertz_with_the_damping_ratio",
    ),
    _m(
        "tune-pole-damping-sign",
        "rrvctl/tuning/tune.py",
        '"damping_ratio": -p.real / abs(p) if abs(p) > 0 else 1.0,',
        '"damping_ratio": p.real / abs(p) if abs(p) > 0 else 1.0,',
        "closed-loop pole table: damping ratio with the wrong sign",
        "tests/unit/test_tuning.py::test_pole_table_is_in_hertz_with_the_damping_ratio",
    ),
    _m(
        "tune-resume-needs-every-checkpoint",
        "rrvctl/tuning/tune.py",
        "resume=resume and (channel == first or path.exists()),",
        "resume=resume,",
        "resume refuses a later channel whose checkpoint the interrupted run had not written",
        "tests/unit/test_tuning.py::test_resume_runs_a_channel_whose_checkpoint_is_missing",
    ),
)
