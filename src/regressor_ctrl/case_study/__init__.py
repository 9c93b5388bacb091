"""The paper's experiment (Slotine & Li 1988, section 4) in simulation on the MIT arm.

Three controllers track the same 1 s run on a simulated MIT arm with the real arm's
imperfections (:meth:`regressor_ctrl.simulation.Imperfections.mit_arm`: 9 N.m saturation,
0.045 deg encoders, tachometer noise, viscous and Coulomb friction, 5 % actuator gain
errors; 200 Hz control; all seeded):

- **PD** ``tau = -K_D e_dot - K_P e`` with ``K_D = 2.0`` N.m.s/rad, ``K_P = [40, 30]``
  N.m/rad (paper, section 4.1);
- **computed torque** ``tau = H_hat (a_d - k1 e_dot - k2 e) + C_hat v`` with the paper's
  drawing parameters ``a = [0.11, 0.0285, 0.033, 0]`` kg.m^2 (section 4.2). The paper does
  not print ``k1, k2``; they are chosen so that, with exact parameters, the computed-torque
  error dynamics ``e_ddot + k1 e_dot + k2 e = 0`` have the same poles as the adaptive loop
  with exact estimates (``e`` decays at ``Lambda_i``, ``s`` at ``K_D / H_ii``):
  ``k1_i = Lambda_i + K_D / a_i``, ``k2_i = Lambda_i K_D / a_i`` with ``a_i`` the drawing
  ``a1``, ``a2`` -> ``k1 = [38.2, 85.2]`` 1/s, ``k2 = [363.6, 1052.6]`` 1/s^2.
  (The PD gains are the adaptive controller's feedback ``K_D s = K_D e_dot + K_D Lambda e``:
  ``K_P = K_D Lambda = [40, 30]``, so the three loops have matched bandwidths.)
- **Slotine-Li adaptive** (eqs. (6)-(8)) on the closed-form 4-parameter model,
  ``Lambda = diag(20, 15)``, ``K_D = 2.0``, ``Gamma = 0.2 I``, ``a_hat(0) = 0``.

Scenarios: ``no_load``; ``large_load`` (a point mass :data:`LARGE_LOAD_MASS` kg at the tip
of link 2, the ``end_effector`` frame 0.34 m from the elbow, chosen as the largest round
mass as heavy as link 2, keeping every controller's peak torque under the 9 N.m limit, see
:data:`LARGE_LOAD_MASS`); ``large_load_warm`` (the adaptive controller starts from the
estimates at the end of the ``large_load`` run, and the computed-torque controller uses
those estimates as its fixed parameters, the paper's conclusion that adaptation is a way
of obtaining parameters for fixed-parameter controllers; PD has no parameters, its entry
is the ``large_load`` run).

The run: a quintic from ``q_s = [20, 100]`` deg to ``q_e = [70, 160]`` deg in 0.5 s, then
0.5 s of regulation at ``q_e``. (The paper prints ``q_e = [70, 100]`` deg, which would put
the relative angle ``q2 - q1`` at 30 deg, outside the linkage's 39..139 deg range; see
``docs/derivations.md``, section 5. The chosen end point keeps ``q2 - q1`` at 80..90 deg
and moves both joints, so all four parameters are excited.)

The plant is the reduced closed-chain model of ``mit_arm.urdf`` (the four-bar closed
by constraint reduction); its true ``a`` (the values the adaptive estimates should reach)
is the exact linear map of the plant's parameters, checked against the plant's own
dynamics, by :func:`true_paper_parameters`.

Usage::

    results = run_case_study()
    print(results.table())
    results.save("results")          # results.json + figures
"""

from .config import (
    CONTROLLERS,
    LARGE_LOAD_MASS,
    SCENARIOS,
    CaseStudyConfig,
    computed_torque_gains,
)
from .report import CaseStudyResults, RunResult
from .runs import (
    admissible_states,
    build_plant,
    run_case_study,
    summarize_run,
    true_paper_parameters,
)

__all__ = [
    "CONTROLLERS",
    "LARGE_LOAD_MASS",
    "SCENARIOS",
    "CaseStudyConfig",
    "CaseStudyResults",
    "RunResult",
    "admissible_states",
    "build_plant",
    "computed_torque_gains",
    "run_case_study",
    "summarize_run",
    "true_paper_parameters",
]
