"""Per-frontier target probability :math:`P_f` from a relation prior (issue 15, item 1).

For a frontier :math:`f` (a goal point :math:`\\mathbf{p}_f` and its unit direction
:math:`\\mathbf{d}_f` from the free side into the unknown) the value is the probability that the
target :math:`t` lies in the unexplored space :math:`f` leads into:

.. math::

    P_f = \\sum_l p(l \\mid E_f)\\, p(t \\mid l)

with the evidence :math:`E_f = (A_f, B_f, g_f)` read from the agent's own memory:

* :math:`B_f` ("beyond"): the categories of the remembered objects within ``beyond_radius_m`` of
  :math:`\\mathbf{p}_f` on its unknown side, :math:`(\\mathbf{o} - \\mathbf{p}_f)\\cdot\\mathbf{d}_f > 0`
  (objects detected through the doorway / over the frontier);
* :math:`A_f` ("around"): the categories of the remembered objects within ``around_radius_m`` on
  its free side (the region the frontier opens from, the current / neighbouring region);
* :math:`g_f`: whether :math:`f` is a **door gap**: walking from :math:`\\mathbf{p}_f` along both
  perpendiculars :math:`\\pm\\mathbf{n}_f` the occupancy grid has an occupied cell on each side and
  the two are at most ``door_width_m`` apart.

The space beyond is a *new* region with probability :math:`\\pi_f` (= 1 for a door gap, else
``open_new_region``) and a continuation of the region it opens from otherwise:

.. math::

    p(l \\mid E_f) &= \\pi_f\\, p_{new}(l) + (1 - \\pi_f)\\, p_{same}(l) \\\\
    p_{same}(l) &= p(l \\mid A_f \\cup B_f) \\quad\\text{(the prior's region distribution)} \\\\
    p_{new}(l) &\\propto p_{next}(l \\mid A_f)\\, \\frac{p(l \\mid B_f)}{p(l \\mid \\emptyset)}
        \\quad\\text{(next-region distribution, updated by what is seen beyond; } B_f = \\emptyset
        \\Rightarrow p_{next}(l \\mid A_f))

:math:`p_{next}` is the prior's ``next_region_distribution([A_f])`` (``prior=revolt``: the
c-GraphRNN rollout on the GCN region embedding; ``prior=cooccurrence``: the door-transition
counts), :math:`p(l \\mid O)` its ``region_distribution(O)`` (dividing by
:math:`p(l \\mid \\emptyset)`, the label marginal, makes the second factor the likelihood of
:math:`B_f`, so the marginal is not counted twice). :math:`p(t \\mid l)` is the prior's own
label → target value (:func:`target_given_label`). A target category among :math:`B_f` gives
:math:`P_f = 1`.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from revolt.core.prior import Prior
from revolt.errors import ConfigError

__all__ = ["target_given_label", "door_gap", "frontier_evidence", "frontier_label_distribution", "frontier_value",
           "PriorFrontierValue"]


def target_given_label(prior: Prior, target: str) -> np.ndarray:
    """``(L,)`` :math:`p(t \\mid l)` over ``prior.region_labels``, the prior's own label value:

    * ``cooccurrence``: :math:`(N_{lt} + \\alpha) / (N_l + 2\\alpha)` (its ``p_cat_label``);
    * ``revolt``: :math:`\\sigma(\\mathbf{r}_l^\\top \\mathbf{z}_t)` (the label embedding against the
      target's, the factor of its ``rollout_value``);
    * ``uniform``: its constant ``value``.

    Raises ``KeyError`` for a target outside the prior's vocabulary and :class:`ConfigError`
    for a prior type that defines no label value.
    """
    from revolt.priors.cooccurrence import CooccurrencePrior
    from revolt.priors.revolt_prior import RevoltPrior
    from revolt.priors.uniform import UniformPrior

    prior.check_target(target)
    if isinstance(prior, CooccurrencePrior):
        return np.asarray(prior.tables.p_cat_label[:, prior.categories.index(target)], dtype=np.float64).copy()
    if isinstance(prior, RevoltPrior):
        z_t = prior.category_embedding(target)
        return 1.0 / (1.0 + np.exp(-(np.asarray(prior.r_l, dtype=np.float64) @ z_t)))
    if isinstance(prior, UniformPrior):
        return np.full(len(prior.region_labels), prior.value)
    raise ConfigError("defines no p(target | label) for the per-frontier value", field="prior.type",
                      value=type(prior).__name__)


def _dist(prior: Prior, d: dict[str, float]) -> np.ndarray:
    p = np.array([max(float(d.get(lab, 0.0)), 0.0) for lab in prior.region_labels], dtype=np.float64)
    s = p.sum()
    return p / s if s > 0 else np.full(len(p), 1.0 / max(len(p), 1))


def frontier_label_distribution(prior: Prior, around: Sequence[str], beyond: Sequence[str], new_region: float
                                ) -> np.ndarray:
    """``(L,)`` :math:`p(l \\mid E_f)` of the module docstring, ``new_region`` = :math:`\\pi_f`."""
    if not 0.0 <= new_region <= 1.0:
        raise ValueError(f"new_region must be in [0, 1], got {new_region!r}")
    around, beyond = sorted(set(around)), sorted(set(beyond))
    same = _dist(prior, prior.region_distribution(around + beyond))
    p_new = _dist(prior, prior.next_region_distribution([around]))
    if beyond:
        marginal = _dist(prior, prior.region_distribution([]))
        p_new = p_new * _dist(prior, prior.region_distribution(beyond)) / np.maximum(marginal, 1e-12)
        s = p_new.sum()
        p_new = p_new / s if s > 0 else _dist(prior, {})
    return new_region * p_new + (1.0 - new_region) * same


def frontier_value(prior: Prior, target: str, around: Sequence[str], beyond: Sequence[str], new_region: float,
                   p_t_given_l: np.ndarray | None = None) -> float:
    """:math:`P_f = \\sum_l p(l \\mid E_f)\\, p(t \\mid l)`; 1 if the target is among ``beyond``."""
    if target in set(beyond):
        return 1.0
    ptl = target_given_label(prior, target) if p_t_given_l is None else p_t_given_l
    return float(np.clip(frontier_label_distribution(prior, around, beyond, new_region) @ ptl, 0.0, 1.0))


def door_gap(occupied: np.ndarray, cell_of: Callable[[np.ndarray], np.ndarray], resolution_m: float,
             point: np.ndarray, direction: np.ndarray, door_width_m: float) -> bool:
    """Whether the frontier at ``point`` (direction ``direction``) is a door gap: an occupied cell
    on both sides along the perpendicular, at most ``door_width_m`` apart (module docstring).

    Args:
        occupied: ``(rows, cols)`` bool occupancy.
        cell_of: episode-frame ``(..., 2)`` points → ``(..., 2)`` int cells (row, col).
    """
    d = np.asarray(direction, dtype=np.float64)
    n = np.linalg.norm(d)
    if not n > 0:
        return False
    d = d / n
    perp = np.array([-d[1], d[0]])
    steps = np.arange(0.0, door_width_m + resolution_m, resolution_m / 2)
    rows, cols = occupied.shape
    p = np.asarray(point, dtype=np.float64)
    hits = []
    for side in (1.0, -1.0):
        # the samples outwards from the point, all at once (cell_of takes (..., 2) points); the
        # first occupied one counts if no sample before it left the grid
        rc = np.asarray(cell_of(p[None] + (side * steps)[:, None] * perp[None])).reshape(-1, 2)
        inside = (rc[:, 0] >= 0) & (rc[:, 0] < rows) & (rc[:, 1] >= 0) & (rc[:, 1] < cols)
        n_in = int(np.argmin(inside)) if not inside.all() else len(steps)
        occ = occupied[rc[:n_in, 0], rc[:n_in, 1]]
        if not occ.any():
            return False
        hits.append(float(steps[int(np.argmax(occ))]))
    return bool(hits[0] + hits[1] <= door_width_m)



def frontier_evidence(point: np.ndarray, direction: np.ndarray, objs: Sequence[tuple[str, np.ndarray]],
                      around_radius_m: float, beyond_radius_m: float) -> tuple[list[str], list[str]]:
    """``(A_f, B_f)`` of a frontier at ``point`` facing ``direction`` (into the unknown): the
    categories of the objects ``(category, xy)`` within ``beyond_radius_m`` on its unknown side
    (``(xy - point) · direction > 0``) and within ``around_radius_m`` on its free side."""
    around, beyond = [], []
    d = np.asarray(direction, dtype=np.float64)
    for cat, pos in objs:
        v = pos - point
        r = float(np.hypot(v[0], v[1]))
        if float(v @ d) > 0 and r <= beyond_radius_m:
            beyond.append(cat)
        elif float(v @ d) <= 0 and r <= around_radius_m:
            around.append(cat)
    return around, beyond
