"""The project's registries, one per component kind (mmengine's ``registry/root.py``).

Every registry lists its built-ins without the caller importing the kind package:
``"voronoi" in PLANNERS`` is true right after ``from revolt.registries import PLANNERS``,
and ``PLANNERS.get("voronoi")`` imports :mod:`revolt.planners.voronoi` on demand. The
``lazy`` tables below name each built-in's module; a name registered by another module
of the kind's package is found by importing the package on the first miss.
"""
from revolt.core import Agent, Controller, Detector, FrontierValueProvider, Planner, Prior, Reasoner, Simulator
from revolt.registry import Registry

#: Worlds the runner drives: ``prochouse`` (embedded), ``habitat`` (plugin).
SIMULATORS: Registry[Simulator] = Registry(
    "simulator", Simulator, package="revolt.simulators",
    lazy={"prochouse": "revolt.simulators.prochouse:ProcHouseSimulator"})
#: Frame → detections: ``semantic`` (semantic sensor + noise), ``yolo`` (OpenCV DNN).
DETECTORS: Registry[Detector] = Registry(
    "detector", Detector, package="revolt.detectors",
    lazy={"semantic": "revolt.detectors.semantic:SemanticDetector", "yolo": "revolt.detectors.yolo:YoloDetector"})
#: Relation priors ω: ``revolt`` (the three networks), ``cooccurrence``, ``uniform``.
PRIORS: Registry[Prior] = Registry(
    "prior", Prior, package="revolt.priors",
    lazy={"revolt": "revolt.priors.revolt_prior:RevoltPrior",
          "cooccurrence": "revolt.priors.cooccurrence:CooccurrencePrior",
          "uniform": "revolt.priors.uniform:UniformPrior"})
#: Topological-graph sub-goal choice: ``uct`` (and ablations), ``greedy``, ``random``.
REASONERS: Registry[Reasoner] = Registry(
    "reasoner", Reasoner, package="revolt.reasoners",
    lazy={"uct": "revolt.reasoners.uct:UCTReasoner", "greedy": "revolt.reasoners.greedy:GreedyReasoner",
          "random": "revolt.reasoners.random:RandomReasoner"})
#: Local graphs and sub-goals: ``voronoi`` (paper), ``grid`` (occupancy + frontiers).
PLANNERS: Registry[Planner] = Registry(
    "planner", Planner, package="revolt.planners",
    lazy={"voronoi": "revolt.planners.voronoi:VoronoiPlanner", "grid": "revolt.planners.grid:GridPlanner"})
#: Point goal → action: ``astar`` (local occupancy A*), ``oracle`` (simulator paths).
CONTROLLERS: Registry[Controller] = Registry(
    "controller", Controller, package="revolt.controllers",
    lazy={"astar": "revolt.controllers.astar:AStarController", "oracle": "revolt.controllers.oracle:OracleController"})
#: P(target beyond frontier f) and the expected extra cost to reach it: ``prior``, ``head``, and the
#: ground-truth ``room_oracle``, ``subtree_oracle``, ``category_oracle`` (docs/values.md).
VALUES: Registry[FrontierValueProvider] = Registry(
    "value", FrontierValueProvider, package="revolt.values",
    lazy={"prior": "revolt.values.prior:PriorFrontierValue", "head": "revolt.values.head:HeadFrontierValue",
          "room_oracle": "revolt.values.oracle:RoomOracleValue",
          "subtree_oracle": "revolt.values.oracle:SubtreeOracleValue",
          "category_oracle": "revolt.values.oracle:CategoryOracleValue"})
#: Whole policies: ``revolt``, ``frontier``, ``random``, ``oracle``, ``room_oracle``, ``subtree_oracle``,
#: ``category_oracle``, ``semantic_frontier``, ``ppo``.
AGENTS: Registry[Agent] = Registry(
    "agent", Agent, package="revolt.agents",
    lazy={"revolt": "revolt.agents.revolt:ReVoLTAgent", "frontier": "revolt.agents.frontier:FrontierAgent",
          "random": "revolt.agents.random:RandomAgent", "oracle": "revolt.agents.oracle:OracleAgent",
          "room_oracle": "revolt.agents.ceiling:RoomOracleAgent",
          "subtree_oracle": "revolt.agents.ceiling:SubtreeOracleAgent",
          "category_oracle": "revolt.agents.ceiling:CategoryOracleAgent",
          "semantic_frontier": "revolt.agents.semantic_frontier:SemanticFrontierAgent",
          "ppo": "revolt.agents.ppo:PPOAgent"})

ALL = {
    "simulator": SIMULATORS,
    "detector": DETECTORS,
    "prior": PRIORS,
    "reasoner": REASONERS,
    "planner": PLANNERS,
    "controller": CONTROLLERS,
    "value": VALUES,
    "agent": AGENTS,
}
