"""The registry of ``rrvctl reproduce``: every study, in report order.

The paper's model verification (Figs. 3-8) comes first, then the control studies (Figs.
10-14, Tables 2-3 and beyond), which build on the gains tuned by ``fig10_11_ga``. The runner
knows the studies only through :data:`STUDIES` (see :class:`rrvctl.reproduce.Study`).
"""

from __future__ import annotations

from ._study import Study
from .studies import (
    bode_passive_active,
    closed_loop_poles,
    comfort_speed_sweep,
    controller_comparison,
    engineering_design,
    fig3_sleepers,
    fig5_stiff_vs_rigid,
    fig6_7_wheel_flat,
    fig8_rigid_vs_coupled,
    fig10_11_ga,
    fig12_active_passive,
    fig13_14_table3,
)

__all__ = ["STUDIES"]

STUDIES: tuple[Study, ...] = (
    fig3_sleepers.STUDY,
    fig5_stiff_vs_rigid.STUDY,
    fig6_7_wheel_flat.STUDY,
    fig8_rigid_vs_coupled.STUDY,
    fig10_11_ga.STUDY,
    fig12_active_passive.STUDY,
    fig13_14_table3.STUDY,
    bode_passive_active.STUDY,
    closed_loop_poles.STUDY,
    engineering_design.STUDY,
    controller_comparison.STUDY,
    comfort_speed_sweep.STUDY,
)
"""Every study, in report order (a study after those it requires)."""
